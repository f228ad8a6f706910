//! `gyrodyn identify`: the least-squares fit of regressor columns to measured torques over one
//! or more recordings, with a lag per recording, an offset per recording and equation, and (with
//! several of these blocks) each recording's equation weighted by one over its residual rms
//! (documented in `docs/validation.md`).

use crate::Failure;
use crate::compare::{check_max_lag, lag_edge_warning, with_lag_flag};
use crate::numbers::{fixed, fixed_signed, plain, significant};
use crate::params::{ParamsFile, Resolved, resolve_optional};
use crate::replay::{DerivArgs, MAX_MISSING_SHARE, motion_states, sample_dt, warn_coarse_stamps};
use crate::table::Table;
use clap::Args;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_replay::align::estimate_lag_where;
use gyrodyn_replay::fit::least_squares;
use gyrodyn_replay::series::CubicSpline;
use gyrodyn_replay::signal::butter_lowpass;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `gyrodyn identify`.
#[derive(Args, Clone, Debug)]
pub struct IdentifyArgs {
    /// Motion CSV of a recording (repeatable; paired in order with --measured).
    #[arg(long, required = true)]
    pub motion: Vec<PathBuf>,
    /// Measured torque CSV of the same recording: `time` and `tau_<c>` per fitted coordinate.
    #[arg(long, required = true)]
    pub measured: Vec<PathBuf>,
    /// Fit the equation of this coordinate (repeatable; default: every coordinate with a `tau_<c>` column in the first measured file).
    #[arg(long)]
    pub coordinate: Vec<String>,
    /// Regressor columns to fit, comma-separated (default: every column of the fitted equations).
    #[arg(long, value_delimiter = ',')]
    pub groups: Vec<String>,
    /// Starting parameter and column values (a params file).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Write the fitted columns as a params file.
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Lag search window (s) per recording; 0 = the clocks agree.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub max_lag: f64,
    /// The measured torques are absolute (otherwise one offset per recording and equation is fitted).
    #[arg(long)]
    pub no_offset: bool,
    #[command(flatten)]
    pub deriv: DerivArgs,
}

/// The fewest measured values of one fitted torque that one recording must bring to `identify`.
pub const MIN_FIT_SAMPLES: usize = 10;

struct Recording {
    /// The motion file.
    name: String,
    /// The measured-torque file.
    measured_name: String,
    splines: Vec<[CubicSpline; 3]>,
    t0: f64,
    t1: f64,
    /// The motion's span less its edges ([`DerivArgs::edge_s`]): the samples the fit uses.
    fit_span: (f64, f64),
    mtime: Vec<f64>,
    /// Measured torque per fitted coordinate (missing values filled, for the lag search).
    meas: Vec<Vec<f64>>,
    /// Which of those values were measured: only these enter the fit.
    present: Vec<Vec<bool>>,
}

impl Recording {
    fn state(&self, t: f64) -> State {
        State {
            q: self.splines.iter().map(|s| s[0].eval(t)).collect(),
            qd: self.splines.iter().map(|s| s[1].eval(t)).collect(),
            qdd: self.splines.iter().map(|s| s[2].eval(t)).collect(),
        }
    }

    /// How much of each end of the motion the fit leaves out (s).
    fn edge(&self) -> f64 {
        self.fit_span.0 - self.t0
    }

    /// The measured samples the fit uses at `lag`: inside the motion's span less its edges.
    fn rows(&self, lag: f64) -> Vec<usize> {
        self.rows_for_lags(lag, lag)
    }

    /// The measured samples the fit can use at every lag in `lo..=hi`: a fixed set, so that fits
    /// at different lags compare the same samples.
    fn rows_for_lags(&self, lo: f64, hi: f64) -> Vec<usize> {
        let (a, b) = self.fit_span;
        (0..self.mtime.len()).filter(|&i| self.mtime[i] - hi >= a && self.mtime[i] - lo <= b).collect()
    }
}

/// Most Gauss-Newton steps of identify's lag fit (it settles in two to four from the
/// cross-correlation's lag).
const MAX_LAG_ITERATIONS: usize = 10;

/// One fitted column in the report.
pub struct ColumnFit {
    /// Column name.
    pub name: String,
    /// Fitted value, or the held value.
    pub value: f64,
    /// Standard error (NaN when held).
    pub std_err: f64,
    /// The starting (spec or params-file) value.
    pub start: f64,
    /// `None` when fitted, else why it is held.
    pub held: Option<String>,
}

/// `gyrodyn identify`.
pub fn identify(out: &Output, a: &IdentifyArgs) -> Result<String, Failure> {
    check_arguments(a)?;
    let m = &out.derivation.model;
    let (resolved, _) = resolve_optional(out, a.params.as_deref())?;
    let reg = Regressor::new(m, &out.equations);
    let tables: Vec<(Table, Table)> = a
        .motion
        .iter()
        .zip(&a.measured)
        .map(|(x, y)| Ok((Table::load(x)?, Table::load(y)?)))
        .collect::<Result<_, Failure>>()?;
    for (_, measured) in &tables {
        warn_coarse_stamps(measured);
    }
    // Coordinates.
    let coords = fitted_coordinates(a, m, &tables)?;
    // Columns.
    let chosen = chosen_columns(a, m, &reg, &coords)?;
    // Recordings.
    let recs = read_recordings(out, a, &tables, &coords)?;
    warn_zero_torques(m, &coords, &recs);
    let fit = fit_columns(a, m, &reg, &resolved, &coords, &recs, chosen)?;
    let eqs: Vec<&str> = coords.iter().map(|&i| m.coords[i].name.as_str()).collect();
    let s = report(&eqs, &recs, &fit);
    if let Some(path) = &a.output {
        let y = params_file(out, a, &resolved, &tables, &recs, &eqs, &fit)?;
        crate::write_outputs(&[(path, y)])?;
    }
    Ok(s)
}

/// Refuses `--motion` and `--measured` files that do not pair up, a recording given twice, and
/// a `--max-lag` that is not a non-negative number of seconds.
fn check_arguments(a: &IdentifyArgs) -> Result<(), Failure> {
    if a.motion.len() != a.measured.len() {
        return Err(Failure::input(format!(
            "error: {} --motion file(s) but {} --measured file(s); give them in pairs, one pair per recording",
            a.motion.len(),
            a.measured.len()
        )));
    }
    // A recording given twice (the same motion and measured files) enters the fit twice: its
    // samples doubled, the standard errors understated by sqrt(2), as a repeated --coordinate
    // would. (One measured file with several motion files, the parts of one recording, is not.)
    for j in 0..a.measured.len() {
        let same =
            |k: usize| crate::same_file(&a.motion[k], &a.motion[j]) && crate::same_file(&a.measured[k], &a.measured[j]);
        if let Some(k) = (0..j).find(|&k| same(k)) {
            return Err(Failure::input(format!(
                "error: the recording --motion {} --measured {} is given twice (as --motion {} --measured {}): each recording enters the fit once (a repeat would double its samples and understate the standard errors)",
                a.motion[j].display(),
                a.measured[j].display(),
                a.motion[k].display(),
                a.measured[k].display()
            )));
        }
    }
    if !(a.max_lag.is_finite() && a.max_lag >= 0.0) {
        return Err(Failure::input(format!(
            "error: --max-lag must be a non-negative number of seconds (0 trusts the clocks), got {}",
            plain(a.max_lag)
        )));
    }
    Ok(())
}

/// The coordinates whose equations are fitted: `--coordinate`, or every coordinate with a
/// `tau_<c>` column in the first measured file (warning of a torque column whose header only
/// resembles one).
fn fitted_coordinates(
    a: &IdentifyArgs,
    m: &gyrodyn_deriver::model::Model,
    tables: &[(Table, Table)],
) -> Result<Vec<usize>, Failure> {
    let coords: Vec<usize> = if a.coordinate.is_empty() {
        let v: Vec<usize> = (0..m.coords.len())
            .filter(|&i| tables[0].1.index(&format!("tau_{}", m.coords[i].name)).is_some())
            .collect();
        if v.is_empty() {
            let names: Vec<String> = m.coords.iter().map(|c| format!("tau_{}", c.name)).collect();
            return Err(tables[0]
                .1
                .missing(&names, "a measured file names its torques `tau_<coordinate>` (at least one)"));
        }
        // A torque left out because its header is not the bare name is said, not dropped
        // silently (`tau_phi [N m]`, `Tau_phi` had fitted the other equations alone: helper-68).
        for (_, measured) in tables {
            let read: Vec<String> = v.iter().map(|&i| format!("tau_{}", m.coords[i].name)).collect();
            let valid: Vec<&str> = read.iter().map(String::as_str).chain(["time", "t"]).collect();
            for c in (0..m.coords.len()).filter(|i| !v.contains(i)) {
                let name = format!("tau_{}", m.coords[c].name);
                let hint = crate::table::typo_hint(&[&name], &measured.headers, &valid);
                if !hint.is_empty() {
                    eprintln!(
                        "warning: {}: `{name}` is not fitted, as the file has no column `{name}`{hint}",
                        measured.file
                    );
                }
            }
        }
        v
    } else {
        if let Some(c) = a.coordinate.iter().enumerate().find_map(|(i, c)| a.coordinate[..i].contains(c).then_some(c)) {
            return Err(Failure::input(format!(
                "error: --coordinate `{c}` is given twice: each equation enters the fit once (a repeat would double its samples and understate the standard errors)"
            )));
        }
        a.coordinate
            .iter()
            .map(|c| {
                m.coord_index(c).ok_or_else(|| {
                    let hint = gyrodyn_deriver::diag::suggest(c, m.coords.iter().map(|x| x.name.as_str()))
                        .map_or(String::new(), |s| format!(" (did you mean `{s}`?)"));
                    Failure::input(format!("error: --coordinate `{c}`: the spec has no coordinate `{c}`{hint}"))
                })
            })
            .collect::<Result<_, _>>()?
    };
    Ok(coords)
}

/// The regressor columns to fit: `--groups` (each in a fitted equation, a repeat noted and
/// fitted once), or every column of the fitted equations.
fn chosen_columns(
    a: &IdentifyArgs,
    m: &gyrodyn_deriver::model::Model,
    reg: &Regressor,
    coords: &[usize],
) -> Result<Vec<usize>, Failure> {
    let in_eqs = |k: usize| coords.iter().any(|&i| !reg.columns[k].polys[i].is_zero());
    let mut chosen: Vec<usize> = Vec::new();
    if a.groups.is_empty() {
        chosen = (0..reg.columns.len()).filter(|&k| in_eqs(k)).collect();
    } else {
        for g in &a.groups {
            let g = g.trim();
            let Some(k) = reg.column_index(g) else {
                let names: Vec<&str> = reg.columns.iter().map(|c| c.name.as_str()).collect();
                let hint = gyrodyn_deriver::diag::suggest(g, names.iter().copied()).map_or_else(
                    || format!("; the columns are {}", names.join(", ")),
                    |s| format!(" (did you mean `{s}`?)"),
                );
                return Err(Failure::input(format!("error: --groups: the spec has no regressor column `{g}`{hint}")));
            };
            if !in_eqs(k) {
                return Err(Failure::input(format!(
                    "error: --groups: column `{g}` does not appear in the fitted equation(s) of {}",
                    coords.iter().map(|&i| m.coords[i].name.as_str()).collect::<Vec<_>>().join(", ")
                )));
            }
            if chosen.contains(&k) {
                eprintln!("note: --groups: `{g}` is named twice; it is fitted once");
            } else {
                chosen.push(k);
            }
        }
    }
    Ok(chosen)
}

/// Each recording's motion as splines of its states and its measured torques of the fitted
/// equations `coords`, refusing a torque column mostly missing and a measured file with too few
/// samples inside its motion's span.
fn read_recordings(
    out: &Output,
    a: &IdentifyArgs,
    tables: &[(Table, Table)],
    coords: &[usize],
) -> Result<Vec<Recording>, Failure> {
    let m = &out.derivation.model;
    let mut recs = Vec::new();
    for (mtab, ttab) in tables {
        let mo = motion_states(mtab, out, &a.deriv, &[])?;
        for n in &mo.notes {
            eprintln!("{n}");
        }
        let sp =
            |v: &[f64]| CubicSpline::new(&mo.time, v).map_err(|e| Failure::input(format!("{}: error: {e}", mtab.file)));
        let splines = (0..m.coords.len())
            .map(|c| Ok([sp(&mo.q[c])?, sp(&mo.qd[c])?, sp(&mo.qdd[c])?]))
            .collect::<Result<Vec<_>, Failure>>()?;
        let (mut meas, mut present) = (Vec::new(), Vec::new());
        for &c in coords {
            let name = format!("tau_{}", m.coords[c].name);
            let j = ttab.index(&name).ok_or_else(|| {
                ttab.missing(std::slice::from_ref(&name), "every measured file needs the fitted torques")
            })?;
            let (v, k) = ttab.column(j)?;
            if k as f64 > MAX_MISSING_SHARE * v.len() as f64 {
                return Err(Failure::input(format!(
                    "{}: error: {k} of the {} values of `{name}` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than {:.0} %: too few to fit",
                    ttab.file,
                    v.len(),
                    100.0 * MAX_MISSING_SHARE
                )));
            }
            if k > 0 {
                eprintln!(
                    "note: {}: {k} missing value(s) of `{name}` are left out of the fit (filled by linear interpolation for the lag search only)",
                    ttab.file
                );
            }
            meas.push(v);
            present.push(ttab.present(j)?);
        }
        let (t0, t1) = (mo.time[0], mo.time[mo.time.len() - 1]);
        let inside = ttab.time.iter().filter(|&&t| t >= t0 && t <= t1).count();
        if inside < MIN_FIT_SAMPLES {
            let (m0, m1) = (ttab.time[0], ttab.time[ttab.time.len() - 1]);
            let why = if m1 < t0 || m0 > t1 { "the two files' clocks do not overlap" } else { "too few to fit" };
            return Err(Failure::input(format!(
                "{}: error: {inside} of its samples ({}..{} s) fall inside the motion's time span {}..{} s of {}: {why} (at least 10 are needed)",
                ttab.file,
                fixed(m0, 3),
                fixed(m1, 3),
                fixed(t0, 3),
                fixed(t1, 3),
                mtab.file
            )));
        }
        let edge = a.deriv.edge_s(sample_dt(&mo.time));
        recs.push(Recording {
            name: mtab.file.clone(),
            measured_name: ttab.file.clone(),
            splines,
            t0,
            t1,
            fit_span: (t0 + edge, t1 - edge),
            mtime: ttab.time.clone(),
            meas,
            present,
        });
    }
    Ok(recs)
}

/// Warns (stderr) of each fitted equation whose torque is zero in every measured file.
fn warn_zero_torques(m: &gyrodyn_deriver::model::Model, coords: &[usize], recs: &[Recording]) {
    // A passive coordinate's torque is zero throughout (to 1e-9 N m or N: a simulation's rounding,
    // never a sensor's reading): its equation is homogeneous in its columns, so alone it fixes only
    // their ratios, the scale coming from whatever the fit holds.
    for (e, &c) in coords.iter().enumerate() {
        if recs.iter().all(|r| r.meas[e].iter().all(|v| v.abs() <= 1e-9 || v.is_nan())) {
            let name = &m.coords[c].name;
            let alone = if coords.len() == 1 {
                "it is the only equation fitted, so every fitted column is determined only relative to the columns held at their values: check those (or fit together with an equation whose torque was measured)"
            } else {
                "its columns' scale comes from the other equations"
            };
            eprintln!(
                "warning: `tau_{name}` is zero in every measured file (a passive coordinate): its equation fixes only the ratios of its columns; {alone}"
            );
        }
    }
}

/// What [`fit_columns`] leaves for the report and the params file.
struct Fit {
    /// Every chosen column, fitted or held, in the order chosen.
    cols: Vec<ColumnFit>,
    /// The fitted columns (indices into the regressor's), in the order of the fit's coefficients;
    /// the offsets, if any, follow them.
    fitted: Vec<usize>,
    /// The least-squares fit.
    result: Option<gyrodyn_replay::fit::LsFit>,
    /// Each recording's lag (s).
    lags: Vec<f64>,
    /// Each recording's lag's standard error (s), where the lag was fitted.
    lag_se: Vec<Option<f64>>,
    /// Each fitted equation's residual rms (unweighted, in its torque's unit) over every recording.
    equation_rms: Vec<f64>,
    /// Whether an offset is fitted per recording and equation (no `--no-offset`).
    centre: bool,
    /// How many blocks of rows the fit has, one per recording and fitted equation (each weighted
    /// by its residuals when there are several).
    blocks: usize,
}

/// The fit of the `chosen` columns on the equations of `coords` over the recordings `recs`:
/// rounds that hold the columns not excited or not identifiable and fit the rest by least
/// squares, first at the cross-correlation's lags, unweighted, then at lags searched against that
/// fit and (with several blocks) weighted by its residuals; then, with a lag search (`--max-lag`
/// above 0), the lags fitted together with the columns (Gauss-Newton). Refuses a fit of no column
/// or one beyond 64-bit floats; warns (stderr) of a lag on its window's edge or in doubt.
fn fit_columns(
    a: &IdentifyArgs,
    m: &gyrodyn_deriver::model::Model,
    reg: &Regressor,
    resolved: &Resolved,
    coords: &[usize],
    recs: &[Recording],
    chosen: Vec<usize>,
) -> Result<Fit, Failure> {
    let mut theta0 = reg.theta_values(&resolved.values);
    for (n, v) in &resolved.groups {
        if let Some(k) = reg.column_index(n) {
            theta0[k] = *v;
        }
    }
    let evs: Vec<Evaluator> =
        coords.iter().map(|&i| Evaluator::new(m, &reg.equation_polys(i), &resolved.values)).collect();
    let zero = State { q: vec![0.0; m.coords.len()], qd: vec![0.0; m.coords.len()], qdd: vec![0.0; m.coords.len()] };
    let rest: Vec<Vec<f64>> =
        evs.iter().map(|e| e.eval(&zero)).collect::<Result<_, _>>().map_err(|e| Failure { code: 1, message: e })?;
    let centre = !a.no_offset;
    // Prediction of one recording at a lag with given theta (for the lag search), on its measured samples.
    let predict = |r: &Recording, theta: &[f64], lag: f64, eq: usize| -> Result<Vec<f64>, Failure> {
        r.mtime
            .iter()
            .map(|&t| {
                let y =
                    evs[eq].eval(&r.state((t - lag).clamp(r.t0, r.t1))).map_err(|e| Failure { code: 1, message: e })?;
                let v = y[0] + theta.iter().zip(&y[1..]).map(|(t, c)| t * c).sum::<f64>();
                if !v.is_finite() {
                    return Err(Failure::input(format!(
                        "error: {}: the model's tau_{} is {v} at t = {} s (the motion's clock): the motion or the start values (the spec's, --params, --set) are too large for 64-bit floats",
                        r.name,
                        m.coords[coords[eq]].name,
                        crate::numbers::sig4(t - lag)
                    )));
                }
                Ok(v)
            })
            .collect()
    };
    // The lag, and whether it sits on the edge of the search window.
    let lag_of = |r: &Recording, theta: &[f64]| -> Result<(f64, bool, Vec<String>), Failure> {
        if a.max_lag <= 0.0 {
            return Ok((0.0, false, Vec::new()));
        }
        let p = predict(r, theta, 0.0, 0)?;
        let inside: Vec<usize> = (0..r.mtime.len()).filter(|&i| r.mtime[i] >= r.t0 && r.mtime[i] <= r.t1).collect();
        let dt = sample_dt(&r.mtime);
        check_max_lag(a.max_lag, dt, &r.name)?;
        let sos = butter_lowpass(6, 2.0f64.min(0.2 / dt), 1.0 / dt)
            .map_err(|e| Failure::input(format!("error: {}: {e}", r.name)))?;
        let mf = sos
            .filtfilt(&inside.iter().map(|&i| r.meas[0][i]).collect::<Vec<_>>())
            .map_err(|e| Failure::input(format!("error: {}: lag search: {e}", r.name)))?;
        let pf = sos
            .filtfilt(&inside.iter().map(|&i| p[i]).collect::<Vec<_>>())
            .map_err(|e| Failure::input(format!("error: {}: lag search: {e}", r.name)))?;
        // Scored where the torque was measured (its gaps are filled for the filter only).
        let measured: Vec<bool> = inside.iter().map(|&i| r.present[0][i]).collect();
        let predicted = vec![true; inside.len()];
        estimate_lag_where(&mf, &pf, Some((&measured, &predicted)), 1.0 / dt, a.max_lag)
            .map(|l| (l.seconds, l.at_window_edge, l.doubts(a.max_lag)))
            .map_err(|e| Failure::input(format!("error: {}: lag search: {}", r.name, with_lag_flag(e))))
    };
    let unzip3 = |v: Vec<(f64, bool, Vec<String>)>| -> (Vec<f64>, Vec<bool>, Vec<Vec<String>>) {
        let mut out = (Vec::new(), Vec::new(), Vec::new());
        for (l, e, d) in v {
            out.0.push(l);
            out.1.push(e);
            out.2.push(d);
        }
        out
    };
    let (mut lags, mut at_edge, mut lag_doubts) =
        unzip3(recs.iter().map(|r| lag_of(r, &theta0)).collect::<Result<Vec<_>, _>>()?);
    let mut fitted = chosen.clone();
    let mut held: Vec<(usize, String)> = Vec::new();
    let mut result = None;
    // The design at given lags over given measured samples (per recording).
    // The design rows of recording `ri` at `lag` over its measured samples `samples`: (fitted
    // columns, offset index, measured less the held columns), one per sample and present equation.
    type Row = (Vec<f64>, usize, f64);
    let rows_of = |fitted: &[usize], ri: usize, lag: f64, samples: &[usize]| -> Result<Vec<Row>, Failure> {
        let r = &recs[ri];
        let mut rows = Vec::with_capacity(samples.len() * evs.len());
        for &i in samples {
            let st = r.state(r.mtime[i] - lag);
            for (e, ev) in evs.iter().enumerate() {
                if !r.present[e][i] {
                    continue;
                }
                let y = ev.eval(&st).map_err(|x| Failure { code: 1, message: x })?;
                let c = |k: usize| y[k + 1] - if centre { rest[e][k + 1] } else { 0.0 };
                let mut known = y[0] - if centre { rest[e][0] } else { 0.0 };
                for (k, th) in theta0.iter().enumerate() {
                    if !fitted.contains(&k) {
                        known += th * c(k);
                    }
                }
                rows.push((fitted.iter().map(|&k| c(k)).collect(), ri * evs.len() + e, r.meas[e][i] - known));
            }
        }
        Ok(rows)
    };
    // The design, each row scaled by its block's weight (one block per recording and equation),
    // and each row's block.
    type Design = (nalgebra::DMatrix<f64>, Vec<f64>, Vec<usize>);
    let build = |fitted: &[usize], lags: &[f64], samples: &[Vec<usize>], weights: &[f64]| -> Result<Design, Failure> {
        let mut rows: Vec<Row> = Vec::new();
        for (ri, &lag) in lags.iter().enumerate() {
            rows.extend(rows_of(fitted, ri, lag, &samples[ri])?);
        }
        // With offsets, every recording and equation must contribute (its offset is otherwise
        // undetermined and would make every column look like a combination of the offsets).
        for (ri, r) in recs.iter().enumerate().filter(|_| centre) {
            for (e, &c) in coords.iter().enumerate() {
                let n = rows.iter().filter(|row| row.1 == ri * evs.len() + e).count();
                if n < MIN_FIT_SAMPLES {
                    let ((a0, a1), edge) = (r.fit_span, r.edge());
                    let span = if a1 > a0 {
                        format!(
                            "{}..{} s, its motion less the first and last {} s (the derivatives' start-up), at lag {} s",
                            fixed(a0, 3),
                            fixed(a1, 3),
                            fixed(edge, 3),
                            fixed_signed(lags[ri], 4)
                        )
                    } else {
                        format!(
                            "its motion ({} s) is shorter than the first and last {} s that are left out (the derivatives' start-up)",
                            fixed(r.t1 - r.t0, 3),
                            fixed(edge, 3)
                        )
                    };
                    return Err(Failure::input(format!(
                        "error: {} with {}: {n} measured value(s) of `tau_{}` in the fitted span ({span}), fewer than {MIN_FIT_SAMPLES} for its offset: give a longer recording, leave this one out, or choose the fitted equations with --coordinate",
                        r.name, r.measured_name, m.coords[c].name,
                    )));
                }
            }
        }
        let nf = fitted.len();
        let ni = if centre { recs.len() * evs.len() } else { 0 };
        let mut x = nalgebra::DMatrix::<f64>::zeros(rows.len(), nf + ni);
        let mut y = Vec::with_capacity(rows.len());
        for (i, (r, g, v)) in rows.iter().enumerate() {
            let w = weights[*g];
            for (j, val) in r.iter().enumerate() {
                x[(i, j)] = val * w;
            }
            if centre {
                x[(i, nf + g)] = w;
            }
            y.push(v * w);
        }
        Ok((x, y, rows.iter().map(|r| r.1).collect()))
    };
    // Several blocks (recordings, equations) are weighted by their residuals, so an equation
    // measured 100 times more precisely than another counts as such: one variance for all had made
    // the standard errors up to 2900 times too large or 2 times too small (a 50-seed Monte Carlo,
    // three equations of very different noise), and a short recording's estimates poor.
    let blocks = recs.len() * evs.len();
    let mut weights = vec![1.0; blocks];
    // The unweighted residual rms of each block at the fit `coef` of the weighted design.
    let block_rms = |(x, y, groups): &Design, coef: &[f64], weights: &[f64]| -> Vec<(f64, usize)> {
        let (mut ss, mut n) = (vec![0.0; blocks], vec![0usize; blocks]);
        for (i, &g) in groups.iter().enumerate() {
            let fit: f64 = (0..x.ncols()).map(|j| x[(i, j)] * coef[j]).sum();
            ss[g] += ((y[i] - fit) / weights[g]).powi(2);
            n[g] += 1;
        }
        ss.iter().zip(n).map(|(s, n)| (if n > 0 { (s / n as f64).sqrt() } else { f64::NAN }, n)).collect()
    };
    // Weights one over each block's residual rms, the smallest at a millionth of the largest
    // (a block fitted exactly, a simulation's rounding, would otherwise take all the weight).
    let weights_of = |rms: &[(f64, usize)]| -> Vec<f64> {
        let top = rms.iter().filter(|r| r.1 > 0).fold(0.0f64, |m, r| m.max(r.0));
        if !(top > 0.0 && top.is_finite()) {
            return vec![1.0; rms.len()];
        }
        rms.iter().map(|r| if r.1 > 0 { 1.0 / r.0.max(1e-6 * top) } else { 1.0 / top }).collect()
    };
    let samples_at = |lags: &[f64]| -> Vec<Vec<usize>> { recs.iter().zip(lags).map(|(r, &l)| r.rows(l)).collect() };
    // Round 0 fits at the cross-correlation lags, unweighted; then the lags are refined against
    // it and, with several blocks, the weights taken from its residuals; round 1 refits, and with
    // several blocks round 2 refits once more with the weights of round 1.
    let mut design = None;
    for round in 0..3 {
        // Unexcited and collinear columns are held.
        loop {
            let (x, y, groups) = build(&fitted, &lags, &samples_at(&lags), &weights)?;
            if x.nrows() <= x.ncols() {
                let edge = recs.first().map_or(0.0, Recording::edge);
                return Err(Failure::input(format!(
                    "error: {} samples for {} unknowns: the recordings are too short (the first and last {} s of each motion are left out, its derivatives' start-up; or the lag pushes them outside the motion)",
                    x.nrows(),
                    x.ncols(),
                    fixed(edge, 3)
                )));
            }
            if let Some(j) = (0..fitted.len()).find(|&j| x.column(j).amax() == 0.0) {
                // Offsets are fitted against the columns less their value at rest, so a constant
                // column (a spring's preload) is zero here: the offsets take it.
                let constant = centre && rest.iter().any(|r| r[fitted[j] + 1] != 0.0);
                let why = if constant {
                    "not separable from the offsets: its column is a constant, which each recording's fitted offset takes (give --no-offset to fit it)"
                } else {
                    "not excited: its column is zero on every recording"
                };
                held.push((fitted[j], why.into()));
                fitted.remove(j);
                continue;
            }
            if fitted.is_empty() {
                break;
            }
            let mut xs = x.clone();
            let scale: Vec<f64> = (0..xs.ncols()).map(|j| xs.column(j).norm()).collect();
            for (j, s) in scale.iter().enumerate() {
                if *s > 0.0 {
                    xs.column_mut(j).scale_mut(1.0 / s);
                }
            }
            let svd = xs
                .try_svd(false, true, f64::EPSILON, gyrodyn_replay::kinematics::MAX_ITERATIONS)
                .ok_or_else(|| Failure::input("error: identify: the SVD of the design did not converge"))?;
            let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
            let cond = if smin > 0.0 { smax / smin } else { f64::INFINITY };
            if cond > 1e8 {
                let vt = svd.v_t.as_ref().ok_or_else(|| Failure { code: 1, message: "internal error: SVD".into() })?;
                let kmin = (0..svd.singular_values.len())
                    .min_by(|&p, &q| svd.singular_values[p].total_cmp(&svd.singular_values[q]))
                    .unwrap_or(0);
                let j =
                    (0..fitted.len()).max_by(|&p, &q| vt[(kmin, p)].abs().total_cmp(&vt[(kmin, q)].abs())).unwrap_or(0);
                let partners: Vec<String> = (0..fitted.len())
                    .filter(|&p| p != j && vt[(kmin, p)].abs() > 0.1)
                    .map(|p| format!("`{}`", reg.columns[fitted[p]].name))
                    .chain(
                        (fitted.len()..vt.ncols())
                            .any(|p| vt[(kmin, p)].abs() > 0.1)
                            .then(|| "the offsets".to_string()),
                    )
                    .collect();
                held.push((
                    fitted[j],
                    format!(
                        "not identifiable: on these recordings its column is a combination of {} (scaled condition number {cond:.2e})",
                        if partners.is_empty() { "the other columns".to_string() } else { partners.join(", ") }
                    ),
                ));
                fitted.remove(j);
                continue;
            }
            let ls = least_squares(&x, &y).map_err(|e| Failure::input(format!("error: {e}")))?;
            result = Some(ls);
            design = Some((x, y, groups));
            break;
        }
        let (Some(ls), Some(d)) = (&result, &design) else { break };
        let relag = round == 0 && a.max_lag > 0.0;
        let reweight = round < 2 && blocks > 1;
        if !relag && !reweight {
            break;
        }
        if reweight {
            weights = weights_of(&block_rms(d, &ls.coef, &weights));
        }
        if relag {
            let mut theta = theta0.clone();
            for (j, &k) in fitted.iter().enumerate() {
                theta[k] = ls.coef[j];
            }
            (lags, at_edge, lag_doubts) =
                unzip3(recs.iter().map(|r| lag_of(r, &theta)).collect::<Result<Vec<_>, _>>()?);
        }
        // Refit at the refined lags and weights with every chosen column again.
        fitted = chosen.clone();
        held.clear();
        result = None;
    }
    if result.is_none() {
        let why: Vec<String> = held.iter().map(|(k, w)| format!("`{}` {w}", reg.columns[*k].name)).collect();
        return Err(Failure::input(format!(
            "error: identify: no column can be fitted on these recordings: {}",
            if why.is_empty() { "none was chosen".to_string() } else { why.join("; ") }
        )));
    }
    // With weights estimated block by block the weighted residual's variance is one by
    // construction: the standard errors are those of the weights, not rescaled by a pooled
    // variance (which a block fitted exactly, its rows counted but its residual nil, pulls down:
    // the other blocks' columns had come out at 0.65-0.75 of their spread).
    if blocks > 1
        && a.max_lag <= 0.0
        && let Some(ls) = &mut result
    {
        let unit = unit_variance(ls);
        ls.std_err.iter_mut().for_each(|se| *se /= unit);
    }
    // The lags that minimise the fit's residual. The cross-correlation lag is biased where a
    // column mimics a time shift (damping: b * phi_dot against -lag * d(tau)/dt), and the fit
    // then absorbs the bias into that column. The fit is nonlinear in the lags: Gauss-Newton on
    // the columns and the lags together (a column d(misfit)/d(lag) per recording, by central
    // differences), whose last step's covariance gives standard errors that include the lags'
    // uncertainty.
    let mut lag_se: Vec<Option<f64>> = vec![None; recs.len()];
    if a.max_lag > 0.0 && !fitted.is_empty() {
        let dts: Vec<f64> = recs.iter().map(|r| sample_dt(&r.mtime)).collect();
        let h: Vec<f64> = dts.iter().map(|dt| 0.05 * dt).collect();
        let fit_err = |e: gyrodyn_replay::Error| Failure::input(format!("error: {e}"));
        let mut converged = false;
        // With several blocks, passes with the weights of the residuals at the lags the last
        // pass fitted, until they settle (within 5 %): the first pass's came from the
        // cross-correlation's lags, whose error can dominate a precise block's residual, and a
        // lag fitted under them leans on the noisier blocks (the standard errors had come out
        // 5-14 times the estimates' spread).
        let passes = if blocks > 1 { MAX_WEIGHT_PASSES } else { 1 };
        for pass in 0..passes {
            if pass > 0 {
                let Some(ls) = &result else { break };
                let design = build(&fitted, &lags, &samples_at(&lags), &weights)?;
                let next = weights_of(&block_rms(&design, &ls.coef, &weights));
                let settled = next.iter().zip(&weights).all(|(n, w)| (n / w - 1.0).abs() < 0.05);
                weights = next;
                if settled && converged {
                    break;
                }
                converged = false;
            }
            for iteration in 0..MAX_LAG_ITERATIONS {
                // The samples valid at the lag and at the difference steps either side of it.
                let samples: Vec<Vec<usize>> =
                    recs.iter().zip(&lags).zip(&h).map(|((r, &l), &h)| r.rows_for_lags(l - h, l + h)).collect();
                let (x, y, _) = build(&fitted, &lags, &samples, &weights)?;
                let ls = least_squares(&x, &y).map_err(fit_err)?;
                // d(misfit)/d(lag) of each recording, on its block of rows (the offset cancels).
                let mut xa = x.clone().resize_horizontally(x.ncols() + recs.len(), 0.0);
                let mut first = 0;
                for ri in 0..recs.len() {
                    let up = rows_of(&fitted, ri, lags[ri] + h[ri], &samples[ri])?;
                    let down = rows_of(&fitted, ri, lags[ri] - h[ri], &samples[ri])?;
                    for (k, (u, d)) in up.iter().zip(&down).enumerate() {
                        let du: f64 = u.0.iter().zip(&d.0).zip(&ls.coef).map(|((a, b), c)| (a - b) * c).sum();
                        xa[(first + k, x.ncols() + ri)] = weights[u.1] * (du - (u.2 - d.2)) / (2.0 * h[ri]);
                    }
                    first += up.len();
                }
                let Ok(joint) = least_squares(&xa, &y) else {
                    eprintln!(
                        "warning: identify: a lag cannot be told apart from the fitted columns on these recordings (their joint design is singular); the lags stay at the cross-correlation's and the standard errors treat them as exact"
                    );
                    result = Some(ls);
                    converged = true;
                    break;
                };
                // The step X b + J d = y, limited to two samples per iteration and to the window.
                let steps: Vec<f64> = (0..recs.len()).map(|ri| joint.coef[x.ncols() + ri]).collect();
                let mut ls = ls;
                let unit = if blocks > 1 { unit_variance(&joint) } else { 1.0 };
                for (se, j) in ls.std_err.iter_mut().zip(&joint.std_err) {
                    *se = j / unit;
                }
                for (ri, se) in lag_se.iter_mut().enumerate() {
                    *se = Some(joint.std_err[x.ncols() + ri] / unit);
                }
                result = Some(ls);
                // Settled once the step is a millionth of a sample (at 1e-3, exact torques had been
                // left a few microseconds off their lag, 8e-6 N m of residual).
                if steps.iter().zip(&dts).all(|(d, dt)| d.abs() < 1e-6 * dt) {
                    converged = true;
                    break;
                }
                if iteration + 1 == MAX_LAG_ITERATIONS {
                    break; // the result stays the one at these lags
                }
                for ri in 0..recs.len() {
                    let d = steps[ri].clamp(-2.0 * dts[ri], 2.0 * dts[ri]);
                    lags[ri] = (lags[ri] + d).clamp(-a.max_lag, a.max_lag);
                }
            }
        }
        if !converged {
            eprintln!(
                "warning: identify: the lag fit did not settle in {MAX_LAG_ITERATIONS} steps; the lags and standard errors are those of the last step"
            );
        }
        // The window's edge is judged at the fitted lags.
        for (ri, e) in at_edge.iter_mut().enumerate() {
            *e = a.max_lag - lags[ri].abs() < 0.5 * dts[ri];
        }
    }
    // Each fitted equation's residual rms (unweighted, in its torque's unit) over every recording.
    let equation_rms: Vec<f64> = match &result {
        Some(ls) => {
            let per_block = block_rms(&build(&fitted, &lags, &samples_at(&lags), &weights)?, &ls.coef, &weights);
            (0..evs.len())
                .map(|e| {
                    let (ss, n) = per_block
                        .iter()
                        .skip(e)
                        .step_by(evs.len())
                        .filter(|b| b.1 > 0)
                        .fold((0.0, 0usize), |(ss, n), b| (ss + b.0 * b.0 * b.1 as f64, n + b.1));
                    if n > 0 { (ss / n as f64).sqrt() } else { f64::NAN }
                })
                .collect()
        }
        None => Vec::new(),
    };
    // Torques whose squares overflow (parameters or a measurement far beyond a rig's) leave the
    // fit's values, standard errors or residual inf or NaN: an error, not a report of them.
    if let Some(ls) = &result {
        let bad = |v: &[f64]| v.iter().any(|x| !x.is_finite());
        if let Some(what) = [
            (bad(&ls.coef), "fitted values are"),
            (bad(&ls.std_err), "standard errors are"),
            (bad(&equation_rms), "residual rms is"),
        ]
        .iter()
        .find_map(|(b, w)| b.then_some(*w))
        {
            return Err(Failure::input(format!(
                "error: identify: the fit's {what} beyond 64-bit floats (inf or NaN): the torques of these recordings are too large for its arithmetic; check the values of --params and --set, and the measured torque's unit"
            )));
        }
    }
    for (r, _) in recs.iter().zip(&at_edge).filter(|(_, e)| **e) {
        eprintln!("{}", lag_edge_warning(&r.name, a.max_lag));
    }
    for (r, ds) in recs.iter().zip(&lag_doubts) {
        for d in ds {
            eprintln!("warning: {} with {}: the lag search before the fit: {d}", r.name, r.measured_name);
        }
    }
    let mut cols = Vec::new();
    for &k in &chosen {
        let name = reg.columns[k].name.clone();
        if let (Some(j), Some(ls)) = (fitted.iter().position(|&f| f == k), &result) {
            cols.push(ColumnFit { name, value: ls.coef[j], std_err: ls.std_err[j], start: theta0[k], held: None });
        } else {
            let why = held.iter().find(|(h, _)| *h == k).map_or("held".to_string(), |(_, w)| w.clone());
            cols.push(ColumnFit { name, value: theta0[k], std_err: f64::NAN, start: theta0[k], held: Some(why) });
        }
    }
    Ok(Fit { cols, fitted, result, lags, lag_se, equation_rms, centre, blocks })
}

/// The report (stdout): comment lines on the fit (the recordings, the samples, each equation's
/// residual rms, the condition number, each recording's lag and offsets), then one CSV row per
/// chosen column.
fn report(eqs: &[&str], recs: &[Recording], fit: &Fit) -> String {
    let Fit { cols, fitted, result, lags, lag_se, equation_rms, centre, blocks } = fit;
    let (centre, blocks) = (*centre, *blocks);
    let mut s = String::new();
    let _ = writeln!(s, "# gyrodyn identify: {} recording(s), equation(s) of {}", recs.len(), eqs.join(", "));
    if let Some(ls) = result {
        let edge = recs.first().map_or(0.0, Recording::edge);
        if edge > 0.0 {
            let _ = writeln!(
                s,
                "# the first and last {edge:.3} s of each motion are left out (its derivatives' start-up at the file's ends)"
            );
        }
        let rms = match equation_rms[..] {
            [one] => format!("{one:.6e}"),
            _ => eqs.iter().zip(equation_rms).map(|(c, r)| format!("tau_{c} {r:.6e}")).collect::<Vec<_>>().join(", "),
        };
        let _ = writeln!(
            s,
            "# {} samples, residual rms {rms}, scaled condition number {:.3}{}",
            ls.dof + ls.coef.len(),
            ls.condition,
            if centre { " (with one offset per recording and equation)" } else { "" }
        );
        if blocks > 1 {
            let _ = writeln!(
                s,
                "# weighted least squares: each recording's equation weighted by one over its residual rms (the condition number is the weighted design's)"
            );
        }
        if centre {
            let nf = fitted.len();
            for (ri, r) in recs.iter().enumerate() {
                for (e, c) in eqs.iter().enumerate() {
                    let _ = writeln!(
                        s,
                        "# {} with {}: lag {} s{}, offset of tau_{c} {:+.6e}",
                        r.name,
                        r.measured_name,
                        fixed_signed(lags[ri], 4),
                        lag_note(lag_se[ri]),
                        ls.coef[nf + ri * eqs.len() + e]
                    );
                }
            }
        } else {
            for (ri, r) in recs.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "# {} with {}: lag {} s{}",
                    r.name,
                    r.measured_name,
                    fixed_signed(lags[ri], 4),
                    lag_note(lag_se[ri])
                );
            }
        }
    }
    s += "group,value,std_error,start_value,status\n";
    for c in cols {
        let status = match &c.held {
            None if c.std_err > c.value.abs() => {
                "fitted (poorly determined: the standard error exceeds the value)".to_string()
            }
            None => "fitted".to_string(),
            Some(w) => format!("held at the start value: {w}"),
        };
        let se = if c.std_err.is_nan() { String::new() } else { format!("{:.6e}", c.std_err) };
        let _ = writeln!(s, "{},{:.9e},{se},{:.9e},\"{status}\"", c.name, c.value, c.start);
    }
    s
}

/// The `--output` params file: the recordings it was fitted on, the start file's parameters,
/// the fitted columns with their standard errors, the held ones, and the fit's condition number
/// and residual rms.
fn params_file(
    out: &Output,
    a: &IdentifyArgs,
    resolved: &Resolved,
    tables: &[(Table, Table)],
    recs: &[Recording],
    eqs: &[&str],
    fit: &Fit,
) -> Result<String, Failure> {
    let Fit { cols, result, lags, equation_rms, .. } = fit;
    let mut y = String::new();
    let _ = writeln!(y, "# Written by `gyrodyn identify` from {} recording(s):", recs.len());
    for ((r, t), lag) in recs.iter().zip(tables).zip(lags) {
        let _ = writeln!(y, "#   --motion {} --measured {} (lag {} s)", r.name, t.1.file, fixed_signed(*lag, 4));
    }
    let _ = writeln!(y, "# Read by `gyrodyn eval/replay --params`; see docs/validation.md.");
    write_parameters(&mut y, out, a.params.as_deref())?;
    y += "groups:\n";
    for c in cols.iter().filter(|c| c.held.is_none()) {
        let _ = writeln!(y, "  {}: {:e}   # +- {:.3e} (standard error)", c.name, c.value, c.std_err);
    }
    // A column held at a value the start file set must stay set, or the file would not
    // reproduce the fitted prediction (reloaded, the column would fall back to the spec's value).
    let from_start = |name: &str| resolved.groups.iter().any(|(n, _)| n == name);
    for c in cols.iter().filter(|c| c.held.is_some()) {
        let why = c.held.as_deref().unwrap_or("");
        if from_start(&c.name) {
            let _ = writeln!(y, "  {}: {:e}   # held at the start params file's value: {why}", c.name, c.value);
        } else {
            let _ = writeln!(y, "  # {} held at {:e}: {why}", c.name, c.value);
        }
    }
    for (n, v) in resolved.groups.iter().filter(|(n, _)| !cols.iter().any(|c| &c.name == n)) {
        let _ = writeln!(y, "  {n}: {v:e}   # not fitted: copied from the start params file");
    }
    if let Some(ls) = result {
        let rms = match equation_rms[..] {
            [one] => format!("{one:e}"),
            _ => format!(
                "{{{}}}",
                eqs.iter().zip(equation_rms).map(|(c, r)| format!("tau_{c}: {r:e}")).collect::<Vec<_>>().join(", ")
            ),
        };
        let _ = writeln!(y, "fit:\n  condition: {:.4}\n  residual_rms: {rms}", ls.condition);
    }
    Ok(y)
}

/// The most passes of `identify`'s lag fit with re-estimated weights (several blocks).
const MAX_WEIGHT_PASSES: usize = 6;

/// The root of a fit's residual variance, `RSS / (rows - columns)`, which its standard errors
/// carry (1 when nothing is left over).
fn unit_variance(ls: &gyrodyn_replay::fit::LsFit) -> f64 {
    let rows = (ls.dof + ls.coef.len()) as f64;
    let s = ls.residual_rms * (rows / ls.dof as f64).sqrt();
    if s > 0.0 && s.is_finite() { s } else { 1.0 }
}

/// ` (+- SE s)` after a fitted lag, nothing for one that was not fitted.
fn lag_note(se: Option<f64>) -> String {
    se.map_or(String::new(), |se| format!(" (+- {} s)", significant(se, 2)))
}

/// Copies the `parameters:` overrides of a starting params file into a new one.
pub fn write_parameters(y: &mut String, out: &Output, params: Option<&Path>) -> Result<(), Failure> {
    let Some(p) = params else { return Ok(()) };
    let pf = ParamsFile::load(p)?;
    let reg = Regressor::new(&out.derivation.model, &out.equations);
    let _: Resolved = pf.resolve(out, &reg)?;
    if !pf.parameters.is_empty() {
        *y += "parameters:\n";
        for e in &pf.parameters {
            let _ = writeln!(y, "  {}: {:e}", e.name, e.value);
        }
    }
    Ok(())
}
