//! `gyrodyn replay`, `gyrodyn compare` and `gyrodyn identify`: measured
//! motion through the equations, predicted against measured torque, and the
//! least-squares fit of regressor columns (documented in `docs/validation.md`).

use crate::Failure;
use crate::numbers::{fixed, fixed_signed, plain, sig4, significant};
use crate::params::{ParamsFile, Resolved, Torques, resolve_optional};
use crate::table::Table;
use clap::{Args, ValueEnum};
use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_replay::align::{STEP_TOLERANCE, estimate_lag_where};
use gyrodyn_replay::fit::least_squares;
use gyrodyn_replay::metrics::{max_abs_error, nrmse};
use gyrodyn_replay::pipeline::FilterSpec;
use gyrodyn_replay::plot::TorquePlot;
use gyrodyn_replay::series::{CubicSpline, fill_dropouts, grid_fits, linear_at};
use gyrodyn_replay::signal::{butter_lowpass, derivative, savgol_filter};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How derivatives of the measured coordinates are computed.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Zero-phase Butterworth low-pass (forward-backward, `--order`,
    /// `--cutoff`), then central differences.
    Butterworth,
    /// Savitzky–Golay smoothing and derivatives (`--window` samples, `--poly`).
    Savgol,
    /// No smoothing: every `c_dot` and `c_ddot` column must be supplied.
    None,
}

/// The derivative options shared by `replay` and `identify`.
#[derive(Args, Clone, Debug)]
pub struct DerivArgs {
    /// How missing velocities and accelerations are computed (positions
    /// are smoothed by the same method).
    #[arg(long, value_enum, default_value = "butterworth")]
    pub derivatives: Method,
    /// Butterworth order of one pass (the forward-backward pass doubles it).
    #[arg(long, default_value_t = 6)]
    pub order: usize,
    /// Butterworth -3 dB cutoff of one pass (Hz).
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub cutoff: f64,
    /// Savitzky–Golay window (samples, odd).
    #[arg(long, default_value_t = 11)]
    pub window: usize,
    /// Savitzky–Golay polynomial degree.
    #[arg(long, default_value_t = 3)]
    pub poly: usize,
}

impl DerivArgs {
    /// How long (s) each end of a motion sampled every `dt` s carries the smoother's start-up, so
    /// that `identify` leaves it out of the fit: for the Butterworth its
    /// [`gyrodyn_replay::signal::startup_s`], 4 / cutoff up to order 6 (the forward-backward
    /// filter's edge transient, with the edge padding of scipy's `sosfiltfilt`, falls below 1e-4
    /// of the torque there; 1 s at the default 4 Hz) and longer above, half the window for
    /// Savitzky–Golay (where the edge polynomial takes over), nothing for `none`.
    pub fn edge_s(&self, dt: f64) -> f64 {
        match self.derivatives {
            Method::Butterworth => gyrodyn_replay::signal::startup_s(self.order, self.cutoff),
            Method::Savgol => (self.window / 2) as f64 * dt,
            Method::None => 0.0,
        }
    }

    /// The longest stretch (s) of a motion sampled every `dt` s without a value of a coordinate
    /// that passes without a warning: a quarter period of the Butterworth's cutoff (0.0625 s at
    /// the default 4 Hz: the filter follows the motion up to the cutoff, and across a longer gap
    /// the straight line drawn there is no longer that motion — a 0.3 s gap in a 0.5 and 1.3 Hz
    /// head roll at 100 Hz put `tau_phi` 8 % of its range off near the gap), half the
    /// Savitzky–Golay window, and [`MAX_MOTION_GAP_S`] with the derivatives given
    /// (`--derivatives none`, interpolated between the samples with them).
    pub fn quiet_gap_s(&self, dt: f64) -> f64 {
        match self.derivatives {
            Method::Butterworth => (0.25 / self.cutoff).min(MAX_MOTION_GAP_S),
            Method::Savgol => ((self.window / 2) as f64 * dt).min(MAX_MOTION_GAP_S),
            Method::None => MAX_MOTION_GAP_S,
        }
    }
}

/// The longest stretch (s) of a motion file without a value of a coordinate (missing cells, or
/// a step between rows) that passes without a warning whatever the smoother
/// ([`DerivArgs::quiet_gap_s`] is shorter for the filters): its derivatives there are a straight
/// line's (a quarter of a hand-driven head motion's ~4 s cycle). The rig warns sooner
/// ([`gyrodyn_replay::pipeline::MAX_SENSOR1_GAP_S`]): its sensor1 loses single samples only.
pub const MAX_MOTION_GAP_S: f64 = 1.0;

/// The share of a coordinate's cells that may be missing before a motion file is refused: beyond
/// it most of the motion would be interpolation. The rig's bound for sensor1
/// ([`gyrodyn_replay::pipeline::MAX_SENSOR1_LOST_SHARE`]).
pub const MAX_MISSING_SHARE: f64 = gyrodyn_replay::pipeline::MAX_SENSOR1_LOST_SHARE;

/// The longest stretch without a value in a column: (seconds between consecutive values, or from
/// the first row to the first value, or from the last value to the last row; the time it starts).
fn longest_gap(t: &[f64], present: &[bool]) -> (f64, f64) {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| present[i]).collect();
    let (Some(&first), Some(&last)) = (idx.first(), idx.last()) else { return (t[t.len() - 1] - t[0], t[0]) };
    let ends = [(t[first] - t[0], t[0]), (t[t.len() - 1] - t[last], t[last])];
    idx.windows(2)
        .map(|w| (t[w[1]] - t[w[0]], t[w[0]]))
        .chain(ends)
        .fold((0.0, t[0]), |b, x| if x.0 > b.0 { x } else { b })
}

/// Refuses a motion file in which a coordinate's column (or a given rate column) is missing for
/// more than [`MAX_MISSING_SHARE`] of the rows; returns a warning for each column with a stretch
/// longer than `quiet_gap` s (and than [`MAX_GAP_STEPS`] of the file's steps) without a value.
fn coverage_warnings(table: &Table, out: &Output, quiet_gap: f64) -> Result<Vec<String>, Failure> {
    let (t, n, file) = (&table.time, table.time.len(), &table.file);
    let mut warnings = Vec::new();
    for c in &out.derivation.model.coords {
        for name in ["", "_dot", "_ddot"].map(|x| format!("{}{x}", c.name)) {
            let Some(j) = table.index(&name) else { continue };
            let present = table.present(j)?;
            let lost = present.iter().filter(|&&p| !p).count();
            if lost as f64 > MAX_MISSING_SHARE * n as f64 {
                return Err(Failure::input(format!(
                    "{file}: error: {lost} of the {n} values of `{name}` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than {:.0} %: most of the motion would be interpolation",
                    100.0 * MAX_MISSING_SHARE
                )));
            }
            let (gap, after) = longest_gap(t, &present);
            // A file sampled slower than the bound has such stretches by design: only a gap of
            // several of its own steps is one.
            if gap > quiet_gap && gap > MAX_GAP_STEPS * sample_dt(t) * (1.0 + 1e-9) {
                warnings.push(format!(
                    "warning: {file}: `{name}` has no value for {} s after t = {} s (missing cells or rows), longer than {} s: it is a straight line there, and its derivatives and the torques there and within about {} s around are interpolation, not measurement",
                    fixed(gap, 3),
                    fixed(after, 3),
                    fixed(quiet_gap, 4),
                    fixed(gap, 2)
                ));
            }
        }
    }
    Ok(warnings)
}

/// The fewest measured values of one fitted torque that one recording must bring to `identify`.
pub const MIN_FIT_SAMPLES: usize = 10;

/// States of every coordinate at the motion file's sample times.
#[derive(Clone)]
pub struct Motion {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// `q[c][i]`, `qd[c][i]`, `qdd[c][i]`.
    pub q: Vec<Vec<f64>>,
    /// Velocities.
    pub qd: Vec<Vec<f64>>,
    /// Accelerations.
    pub qdd: Vec<Vec<f64>>,
    /// Notes for stderr (dropouts filled, nominal rates used, resampling).
    pub notes: Vec<String>,
    /// `(coordinate, index in notes)` of each note that a wheel the file does not give runs at
    /// its nominal rate (a caller that sets the rate itself leaves it out).
    pub nominal_rate_notes: Vec<(usize, usize)>,
}

impl Motion {
    /// The state at sample `i`.
    pub fn state(&self, i: usize) -> State {
        State {
            q: self.q.iter().map(|c| c[i]).collect(),
            qd: self.qd.iter().map(|c| c[i]).collect(),
            qdd: self.qdd.iter().map(|c| c[i]).collect(),
        }
    }
}

/// Points of a uniform grid at step `dt` over `t[0]..t[last]`, refused when
/// the times have a gap so long that the grid would dwarf the input
/// ([`grid_fits`]).
fn grid_len(t: &[f64], dt: f64, file: &str) -> Result<usize, Failure> {
    let span = t[t.len() - 1] - t[0];
    let k = (span / dt).floor();
    if !grid_fits(k, t.len()) {
        let (i, gap) = t
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, w[1] - w[0]))
            .fold((0, 0.0), |b, x| if x.1 > b.1 { x } else { b });
        return Err(Failure::input(format!(
            "{file}: error: the time column spans {} s at a sampling interval of {} s, which would need {} grid points for {} samples; the longest gap is {} s after data row {} (t = {} s): split the recording there",
            plain(span),
            plain(dt),
            plain(k),
            t.len(),
            plain(gap),
            i + 1,
            plain(t[i])
        )));
    }
    Ok(k as usize + 1)
}

/// Warns (stderr) when a measured file's stamps are too coarse for its sampling interval to be
/// read unambiguously ([`gyrodyn_replay::series::coarse_stamps`]).
fn warn_coarse_stamps(table: &Table) {
    if let Some(w) = gyrodyn_replay::series::coarse_stamps(&table.time, sample_dt(&table.time)) {
        eprintln!("warning: {}: {w}", table.file);
    }
}

/// The file's sampling interval ([`gyrodyn_replay::series::sample_interval`]: robust to missing
/// rows and to stamps written coarser than the interval); NaN for fewer than two samples.
pub(crate) fn sample_dt(t: &[f64]) -> f64 {
    gyrodyn_replay::series::sample_interval(t).unwrap_or(f64::NAN)
}

/// A smoother/differentiator on a uniform grid.
struct Smoother {
    method: Method,
    sos: Option<gyrodyn_replay::signal::Sos>,
    /// Samples at each end whose line sets the Butterworth's detrending (half a period of the
    /// cutoff).
    trend_len: usize,
    window: usize,
    poly: usize,
    dt: f64,
}

impl Smoother {
    /// `uniform`: whether the file's own rows are the grid (else the `n` points are a
    /// resampling, and messages say so).
    fn new(a: &DerivArgs, dt: f64, file: &str, n: usize, uniform: bool) -> Result<Smoother, Failure> {
        let has = if uniform {
            format!("{file} has {n} samples")
        } else {
            format!("{file}, resampled to a uniform grid, has {n} samples")
        };
        let fs = 1.0 / dt;
        let sos = match a.derivatives {
            Method::Butterworth => Some(
                FilterSpec { order: a.order, cutoff_hz: a.cutoff }
                    .design_checked("the derivative filter (--order, --cutoff)", fs)
                    .map_err(|e| Failure::input(format!("{file}: error: {}", e)))?,
            ),
            _ => None,
        };
        if let Some(sos) = &sos {
            let pad = sos.default_padlen();
            if n <= pad {
                return Err(Failure::input(format!(
                    "error: {has}; the zero-phase Butterworth of order {} needs more than {pad} \
                     (its edge padding, as in scipy's sosfiltfilt): record longer, or use --derivatives savgol",
                    a.order
                )));
            }
        }
        if a.derivatives == Method::Savgol {
            if n < a.window {
                return Err(Failure::input(format!(
                    "error: {has}, fewer than the Savitzky-Golay window of {}",
                    a.window
                )));
            }
            gyrodyn_replay::signal::savgol_weights(a.window, a.poly, 0, dt)
                .map_err(|e| Failure::input(format!("error: --window {} --poly {}: {e}", a.window, a.poly)))?;
        }
        if n < 4 && a.derivatives != Method::None {
            return Err(Failure::input(format!("error: {has}; at least 4 are needed for derivatives")));
        }
        let trend_len = (0.5 / (a.cutoff * dt)).round().max(2.0) as usize;
        Ok(Smoother { method: a.derivatives, sos, trend_len, window: a.window, poly: a.poly, dt })
    }

    fn fail(e: gyrodyn_replay::Error) -> Failure {
        Failure::input(format!("error: {e}"))
    }

    /// The smoothed signal (`deriv` = 0) or its derivative.
    fn apply(&self, x: &[f64], deriv: usize) -> Result<Vec<f64>, Failure> {
        match self.method {
            Method::None => match deriv {
                0 => Ok(x.to_vec()),
                _ => {
                    let mut v = x.to_vec();
                    for _ in 0..deriv {
                        v = derivative(&v, self.dt).map_err(Self::fail)?;
                    }
                    Ok(v)
                }
            },
            Method::Butterworth => {
                // The filter sees the signal less a quintic that matches its value and slope at
                // both ends, which is added back (a zero-phase Butterworth of order n passes
                // polynomials below degree 2n unchanged away from the ends): its start-up
                // transient scales with the slope at the ends (its initial state assumes a
                // constant), and a spin angle's ramp of 1200 rad/s left errors of 4 rad/s^2 in
                // the acceleration 1 s inside the ends. A single least-squares line instead
                // gives a motion at rest at two levels a slope at its ends.
                let trend = end_matched_trend(x, self.trend_len);
                let detrended: Vec<f64> = x.iter().enumerate().map(|(i, v)| v - trend(i)).collect();
                let mut v = self
                    .sos
                    .as_ref()
                    .map_or_else(|| Ok(detrended.clone()), |s| s.filtfilt(&detrended))
                    .map_err(Self::fail)?;
                v.iter_mut().enumerate().for_each(|(i, v)| *v += trend(i));
                for _ in 0..deriv {
                    v = derivative(&v, self.dt).map_err(Self::fail)?;
                }
                Ok(v)
            }
            Method::Savgol => savgol_filter(x, self.window, self.poly, deriv, self.dt).map_err(Self::fail),
        }
    }
}

/// Refuses an angle column with a step between two rows that is more than half a turn away from
/// what its local rate predicts (the median rate of the five steps either side, times the step's
/// duration): an angle wrapped to one turn (its derivatives would carry spikes of 2 pi / dt^2)
/// or a glitch. A spin-up, a coast-down or missing rows follow their local rate and pass.
fn check_angle_steps(file: &str, name: &str, t: &[f64], v: &[f64]) -> Result<(), Failure> {
    const SIDE: usize = 5;
    let n = v.len();
    if n < 3 {
        return Ok(());
    }
    let rate: Vec<f64> = (0..n - 1).map(|k| (v[k + 1] - v[k]) / (t[k + 1] - t[k])).collect();
    let mut near = Vec::with_capacity(2 * SIDE);
    for k in 0..n - 1 {
        near.clear();
        near.extend((k.saturating_sub(SIDE)..(k + SIDE + 1).min(n - 1)).filter(|&j| j != k).map(|j| rate[j]));
        near.sort_by(f64::total_cmp);
        let local = near[near.len() / 2];
        let (step, expected) = (v[k + 1] - v[k], local * (t[k + 1] - t[k]));
        if (step - expected).abs() > std::f64::consts::PI {
            return Err(Failure::input(format!(
                "{file}: error: `{name}` steps by {} rad from row {} to row {} (t = {} s) where its local rate gives {} rad, more than half a turn off: an angle wrapped to one turn or a glitch. Unwrap a wrapped angle (e.g. numpy.unwrap) if it moves less than half a turn per row; one that moves more (a fast wheel) cannot be unwrapped: leave it out and give its rate `{name}_dot`, or let the spec's nominal rate stand. Blank a glitch's cell (missing values are interpolated)",
                sig4(step),
                k + 1,
                k + 2,
                fixed(t[k + 1], 3),
                sig4(expected)
            )));
        }
    }
    Ok(())
}

/// Whether coordinate `i`'s value (for a revolute one, its sine or cosine) appears in any torque:
/// if not (a symmetric wheel's spin angle), its rate alone determines them.
pub(crate) fn position_enters(out: &Output, i: usize) -> bool {
    use gyrodyn_deriver::poly::VarKind;
    out.derivation.tau.iter().any(|p| {
        p.vars().iter().any(|v| matches!(v.kind(), VarKind::Pos | VarKind::Sin | VarKind::Cos) && v.index() == i)
    })
}

/// The least-squares line through `x[range]` against the sample index: (value at `at`, slope
/// per sample).
fn line_at(x: &[f64], range: std::ops::Range<usize>, at: f64) -> (f64, f64) {
    let n = range.len() as f64;
    let mi = (range.start + range.end - 1) as f64 / 2.0;
    let mx = x[range.clone()].iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for i in range {
        let di = i as f64 - mi;
        sxy += di * (x[i] - mx);
        sxx += di * di;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (mx + slope * (at - mi), slope)
}

/// The quintic (in the sample index) whose value and slope at each end are those of the
/// least-squares line through the first and the last `k` samples of `x` (`k` at most a third of
/// them, at least 2), with zero curvature at both ends: a straight line for a ramp, a smooth
/// step for a motion at rest at two levels. Less this trend, a signal keeps its own curvature at
/// the ends but has no slope there.
fn end_matched_trend(x: &[f64], k: usize) -> impl Fn(usize) -> f64 {
    let n = x.len();
    let k = k.min(n / 3).max(2).min(n);
    let last = (n - 1) as f64;
    let (y0, s0) = line_at(x, 0..k, 0.0);
    let (y1, s1) = line_at(x, n - k..n, last);
    let span = last.max(1.0);
    move |i| {
        let u = i as f64 / span;
        let (u3, u4, u5) = (u * u * u, u * u * u * u, u * u * u * u * u);
        let rise = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
        let slope0 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
        let slope1 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5;
        y0 + (y1 - y0) * rise + span * (s0 * slope0 + s1 * slope1)
    }
}

/// Builds the states of `out`'s coordinates from a motion table; the coordinates `free` (indices,
/// absent from the table) are left at rest for [`crate::free::integrate`] to fill.
pub fn motion_states(table: &Table, out: &Output, a: &DerivArgs, free: &[usize]) -> Result<Motion, Failure> {
    let m = &out.derivation.model;
    let t = &table.time;
    let n = t.len();
    let file = &table.file;
    let mut notes = Vec::new();
    let mut missing = Vec::new();
    for (i, c) in m.coords.iter().enumerate() {
        if free.contains(&i) {
            continue;
        }
        let rate_alone = table.index(&format!("{}_dot", c.name)).is_some() && !position_enters(out, i);
        if table.index(&c.name).is_none() && c.nominal_rate.is_none() && !rate_alone {
            missing.push(c.name.clone());
        }
        if a.derivatives == Method::None {
            for s in ["_dot", "_ddot"] {
                let name = format!("{}{s}", c.name);
                if (table.index(&c.name).is_some() || rate_alone) && table.index(&name).is_none() {
                    missing.push(name);
                }
            }
        }
    }
    if !missing.is_empty() {
        // What the file needs: the coordinates neither free nor wheels at their nominal speed
        // (the message had listed the wheels as needed, and not said that a coordinate the file
        // lacks can be integrated instead: helper-74).
        let (wheels, needed): (Vec<_>, Vec<_>) =
            m.coords.iter().enumerate().filter(|(i, _)| !free.contains(i)).partition(|(_, c)| c.nominal_rate.is_some());
        let ticked = |v: Vec<(usize, &gyrodyn_deriver::model::Coordinate)>| -> Vec<String> {
            v.into_iter().map(|(_, c)| format!("`{}`", c.name)).collect()
        };
        let (wheels, needed) = (ticked(wheels), ticked(needed));
        let mut what = if a.derivatives == Method::None {
            "with --derivatives none every coordinate needs `c`, `c_dot` and `c_ddot` (one given by its rate alone, `c_dot` and `c_ddot`)".to_string()
        } else {
            format!(
                "a motion file needs a column per coordinate ({}); `c_dot`, `c_ddot` are optional",
                needed.join(", ")
            )
        };
        if !wheels.is_empty() {
            what += &format!(
                "; {} may be left out (a wheel left out spins at the spec's nominal speed)",
                wheels.join(", ")
            );
        }
        let absent: Vec<&str> = m
            .coords
            .iter()
            .filter(|c| missing.contains(&c.name) && c.source.path.starts_with("gyroscopes"))
            .map(|c| c.name.as_str())
            .collect();
        if !absent.is_empty() && absent.len() < needed.len() {
            what += &format!(
                "; or integrate a gyroscope's coordinate the file does not give from the equations (a passive gimbal): {}",
                absent.iter().map(|c| format!("--free {c}")).collect::<Vec<_>>().join(" ")
            );
        }
        let valid: Vec<String> =
            m.coords.iter().flat_map(|c| ["", "_dot", "_ddot"].map(|s| format!("{}{s}", c.name))).collect();
        return Err(table.missing_except(&missing, &what, &valid));
    }
    // A rate column the file seems to mean but misspells (`phi_dott`) is not read, and the rate
    // is derived instead: said, since other columns are ignored on purpose.
    if a.derivatives != Method::None {
        let rates: Vec<String> = m
            .coords
            .iter()
            .filter(|c| table.index(&c.name).is_some())
            .flat_map(|c| ["_dot", "_ddot"].map(|s| format!("{}{s}", c.name)))
            .filter(|r| table.index(r).is_none())
            .collect();
        let method = if a.derivatives == Method::Savgol { "savgol" } else { "butterworth" };
        // (A header with a unit, `phi_dot (rad/s)`, had been ignored without a word: helper-68.)
        for r in &rates {
            if let Some(hint) = crate::table::unit_header(r, &table.headers) {
                notes.push(format!(
                    "warning: {file}: `{r}` is derived from the positions by --derivatives {method}, as the file has no column `{r}`{hint}"
                ));
            }
        }
        for (j, h) in table.headers.iter().enumerate() {
            let read = m.coords.iter().any(|c| ["", "_dot", "_ddot"].iter().any(|s| *h == format!("{}{s}", c.name)));
            let with_unit = rates.iter().any(|r| crate::table::unit_header(r, std::slice::from_ref(h)).is_some());
            if table.is_time_column(j) || read || with_unit {
                continue;
            }
            if let Some(r) = gyrodyn_deriver::diag::suggest(h, rates.iter().map(String::as_str)) {
                notes.push(format!(
                    "warning: {file}: column `{h}` is not read (`{r}`, a typo?): `{r}` is derived from the positions by --derivatives {method}"
                ));
            }
        }
    }
    notes.extend(coverage_warnings(table, out, a.quiet_gap_s(sample_dt(t)))?);
    // Uniform grid: the file's own samples when uniform to 1 %, else a resampling at the sampling
    // interval (the median step of 40 Hz stamps written to 10 ms would be 30 ms).
    let dt = sample_dt(t);
    if !(dt.is_finite() && dt > 0.0) || n < 2 {
        return Err(Failure::input(format!(
            "{file}: error: {n} sample(s); a motion needs at least two (its time step sets the filters and the lag search); for single states use `gyrodyn eval`"
        )));
    }
    if let Some(w) = gyrodyn_replay::series::coarse_stamps(t, dt) {
        notes.push(format!("warning: {file}: {w}"));
    }
    let uniform = t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= 0.01 * dt);
    let grid: Vec<f64> = if uniform {
        t.clone()
    } else {
        let k = grid_len(t, dt, file)?;
        notes.push(format!(
            "note: {file} is not uniformly sampled; derivatives are computed on a uniform {} s grid and interpolated back",
            fixed(dt, 6)
        ));
        (0..k).map(|i| t[0] + i as f64 * dt).collect()
    };
    let to_grid = |v: &[f64]| -> Vec<f64> {
        if uniform { v.to_vec() } else { grid.iter().map(|&x| linear_at(t, v, x)).collect() }
    };
    // The highest derivative the smoother must produce: 2 for a coordinate with neither rate
    // column, 1 with one of them, 0 with both.
    let need = m
        .coords
        .iter()
        .filter(|c| table.index(&c.name).is_some())
        .map(|c| ["_dot", "_ddot"].iter().filter(|s| table.index(&format!("{}{s}", c.name)).is_none()).count())
        .max()
        .unwrap_or(0);
    if a.derivatives == Method::Savgol && a.poly < need {
        return Err(Failure::input(format!(
            "error: --poly {}: a Savitzky-Golay polynomial of degree {} has a zero {} derivative, and {file} needs {}: use --poly {need} or more (default 3)",
            a.poly,
            a.poly,
            if need == 2 { "second" } else { "first" },
            if need == 2 { "accelerations" } else { "velocities" }
        )));
    }
    let sm = Smoother::new(a, dt, file, grid.len(), uniform)?;
    let from_grid = |v: Vec<f64>| -> Result<Vec<f64>, Failure> {
        if uniform {
            return Ok(v);
        }
        let s = CubicSpline::new(&grid, &v).map_err(|e| Failure::input(format!("{file}: error: {e}")))?;
        Ok(t.iter().map(|&x| s.eval(x)).collect())
    };
    let mut col = |name: &str| -> Result<Option<Vec<f64>>, Failure> {
        match table.column_named(name)? {
            None => Ok(None),
            Some((v, k)) => {
                if k > 0 {
                    notes
                        .push(format!("note: {file}: {k} missing value(s) of `{name}` filled by linear interpolation"));
                }
                Ok(Some(v))
            }
        }
    };
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    let (mut rate_notes, mut rate_warnings) = (Vec::new(), Vec::new());
    // The nominal-rate notes among `rate_notes`: (coordinate, index there).
    let mut nominal_at: Vec<(usize, usize)> = Vec::new();
    for (ci, c) in m.coords.iter().enumerate() {
        if free.contains(&ci) {
            // Filled by `free::integrate`; the file gives none of its columns (checked by the caller).
            q.push(vec![0.0; n]);
            qd.push(vec![0.0; n]);
            qdd.push(vec![0.0; n]);
            continue;
        }
        let Some(raw) = col(&c.name)? else {
            if let Some(v) = col(&format!("{}_dot", c.name))? {
                // A rate without its coordinate: the measured rate is what the torques use.
                if position_enters(out, ci) {
                    return Err(Failure::input(format!(
                        "{file}: error: `{0}_dot` is given without `{0}`, and the torques depend on `{0}` itself (its sine, cosine or value): add a `{0}` column",
                        c.name
                    )));
                }
                rate_notes.push(format!(
                    "note: `{0}` is not in {file}: its {1} does not enter the torques, so the given `{0}_dot` is used and `{0}` is its integral from 0",
                    c.name,
                    if c.is_revolute() { "angle" } else { "value" }
                ));
                let mut angle = vec![0.0; n];
                for k in 1..n {
                    angle[k] = angle[k - 1] + 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]);
                }
                let acc = match col(&format!("{}_ddot", c.name))? {
                    Some(x) => x,
                    None => from_grid(sm.apply(&to_grid(&v), 1)?)?,
                };
                q.push(angle);
                qd.push(v);
                qdd.push(acc);
                continue;
            }
            if table.index(&format!("{}_ddot", c.name)).is_some() {
                return Err(Failure::input(format!(
                    "{file}: error: `{0}_ddot` is given without `{0}` or `{0}_dot`: an acceleration alone does not say the rate, and `{0}` would run at the spec's nominal rate with the acceleration ignored; give `{0}_dot` (and `{0}`, if the torques depend on it) with it, or leave `{0}_ddot` out",
                    c.name
                )));
            }
            let rate = c.nominal_rate.unwrap_or(0.0);
            nominal_at.push((ci, rate_notes.len()));
            rate_notes.push(format!(
                "note: `{}` is not in {file}: it runs at the spec's nominal rate {} {}",
                c.name,
                fixed(rate, 4),
                if c.is_revolute() { "rad/s" } else { "m/s" }
            ));
            q.push(t.iter().map(|x| rate * (x - t[0])).collect());
            qd.push(vec![rate; n]);
            qdd.push(vec![0.0; n]);
            continue;
        };
        if c.is_revolute() {
            check_angle_steps(file, &c.name, t, &raw)?;
        }
        if let Some((k, note)) = crate::numbers::outside_limits(c, raw.iter().copied()) {
            rate_warnings.push(format!("warning: {file}: row {} (t = {} s): {note}", k + 1, fixed(t[k], 3)));
        }
        let given_d = col(&format!("{}_dot", c.name))?;
        let given_dd = col(&format!("{}_ddot", c.name))?;
        // A coordinate held constant has exactly zero derivatives (filters and differences
        // would leave rounding noise, which a fit would mistake for excitation).
        let (lo, hi) = raw.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
            // A given rate cannot be checked against a derivative that is zero: say when it moves.
            if let Some(v) = &given_d {
                let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
                if rms > 0.0 {
                    rate_warnings.push(format!(
                        "warning: {file}: `{0}` is constant ({1}) but the given `{0}_dot` is not (rms {2}): they disagree; the rate is used as given (if `{0}` is a placeholder and its value does not enter the torques, leave the column out and the rate alone is used)",
                        c.name,
                        sig4(lo),
                        sig4(rms)
                    ));
                }
            }
            q.push(raw.clone());
            qd.push(given_d.unwrap_or_else(|| vec![0.0; n]));
            qdd.push(given_dd.unwrap_or_else(|| vec![0.0; n]));
            continue;
        }
        let g = to_grid(&raw);
        q.push(from_grid(sm.apply(&g, 0)?)?);
        // A given rate column is used as it is, but checked against the derivative of the column
        // below it: a sign or a unit (deg/s for rad/s) that disagrees is warned about.
        let mut check = |name: String, given: &[f64], below: &[f64], below_name: String| -> Result<(), Failure> {
            let rate = RateCheck { file, name: &name, below: &below_name };
            if a.derivatives != Method::None {
                rate_warnings.extend(rate.run(&sm, &to_grid(given), below)?);
            } else {
                rate_warnings.extend(rate.differences(sm.dt, &to_grid(given), below));
            }
            Ok(())
        };
        let v = match &given_d {
            Some(v) => {
                check(format!("{}_dot", c.name), v, &g, format!("`{}`", c.name))?;
                v.clone()
            }
            None => from_grid(sm.apply(&g, 1)?)?,
        };
        let acc = match (&given_dd, &given_d) {
            (Some(x), gd) => {
                let (below, below_name) = match gd {
                    Some(v) => (to_grid(v), format!("the given `{}_dot`", c.name)),
                    None => (sm.apply(&g, 1)?, format!("`{}`'s derivative", c.name)),
                };
                check(format!("{}_ddot", c.name), x, &below, below_name)?;
                x.clone()
            }
            (None, Some(v)) => from_grid(sm.apply(&to_grid(v), 1)?)?,
            (None, None) => from_grid(sm.apply(&g, 2)?)?,
        };
        qd.push(v);
        qdd.push(acc);
    }
    let nominal_rate_notes = nominal_at.iter().map(|&(c, k)| (c, notes.len() + k)).collect();
    notes.extend(rate_notes);
    notes.extend(rate_warnings);
    Ok(Motion { time: t.clone(), q, qd, qdd, notes, nominal_rate_notes })
}

/// With `--derivatives none`, how many times larger (or smaller) than the differences of the
/// column below a given rate must be to draw a warning: a time column in ms is 1000 times off,
/// a rate in deg/s 57 times (which the smoothed check sees when derivatives are computed).
const RATE_UNIT_RATIO: f64 = 100.0;

/// The check of a given rate column `name` of `file` against the derivative of the column below
/// it (`below`, as named in the message).
struct RateCheck<'a> {
    file: &'a str,
    name: &'a str,
    below: &'a str,
}

impl RateCheck<'_> {
    /// With `--derivatives none`, nothing is smoothed: the warning when the given rate's rms is
    /// [`RATE_UNIT_RATIO`] times that of the column below's central differences, or that much
    /// smaller (times in ms: a motion file's times multiplied by 1000 had run 6 M steps with no
    /// word of it: helper-74). `dt` is the grid's step.
    fn differences(&self, dt: f64, given: &[f64], below: &[f64]) -> Option<String> {
        let n = below.len();
        if n < 3 {
            return None;
        }
        let slopes: Vec<f64> = (1..n - 1).map(|i| (below[i + 1] - below[i - 1]) / (2.0 * dt)).collect();
        let (rd, rg) = (gyrodyn_replay::metrics::rms(&slopes), gyrodyn_replay::metrics::rms(&given[1..n - 1]));
        let ratio = rg / rd;
        (rd > 0.0 && rg > 0.0 && ratio.is_finite() && !(1.0 / RATE_UNIT_RATIO..=RATE_UNIT_RATIO).contains(&ratio)).then(|| {
            format!(
                "warning: {}: the given `{}` is {} times the rate of change of {} (its differences over the time column; rms {} against {}): are the times in ms, or the rate in another unit? Times are seconds, rates SI",
                self.file,
                self.name,
                sig4(ratio),
                self.below,
                sig4(rg),
                sig4(rd)
            )
        })
    }

    /// The warning when the given rate (on the smoother's grid) and the derivative of the column
    /// below disagree, both smoothed alike: an uncentred correlation (the cosine of the two
    /// signals, which also sees a flipped constant rate) below [`RATE_MIN_CORRELATION`] (a sign,
    /// or another signal), or an rms ratio outside 1 / [`RATE_MAX_RATIO`] .. [`RATE_MAX_RATIO`]
    /// (a unit: deg/s is 57.3 times rad/s). `None` when they agree or either is zero. When the
    /// column below does not range over [`RATE_MIN_MOTION_TO_NOISE`] times its noise, its
    /// derivative is noise, which a given rate need not follow: only a given rate
    /// [`RATE_HELD_MAX_RATIO`] times larger is then warned about (it says the coordinate moves).
    fn run(&self, sm: &Smoother, given: &[f64], below: &[f64]) -> Result<Option<String>, Failure> {
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let level = sm.apply(below, 0)?;
        let noise = rms(&below.iter().zip(&level).map(|(x, y)| x - y).collect::<Vec<_>>());
        let (lo, hi) = level.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        let moving = hi - lo > RATE_MIN_MOTION_TO_NOISE * noise;
        let (given, derived) = (sm.apply(given, 0)?, sm.apply(below, 1)?);
        let (rg, rd) = (rms(&given), rms(&derived));
        if !(rd > 0.0 && rg > 0.0) {
            return Ok(None);
        }
        let corr = given.iter().zip(&derived).map(|(x, y)| x * y).sum::<f64>() / (given.len() as f64 * rg * rd);
        let ratio = rg / rd;
        let agree = if moving {
            corr >= RATE_MIN_CORRELATION && (1.0 / RATE_MAX_RATIO..RATE_MAX_RATIO).contains(&ratio)
        } else {
            ratio <= RATE_HELD_MAX_RATIO
        };
        Ok((!agree).then(|| {
            format!(
                "warning: {}: the given `{}` disagrees with the derivative of {}: correlation {corr:.2}, rms ratio {} (a flipped sign, or another unit: deg/s is 57.3 times rad/s); it is used as given",
                self.file,
                self.name,
                self.below,
                fixed(ratio, 3)
            )
        }))
    }
}

/// How far the column below a given rate column must range, in multiples of its noise (its rms
/// about its smoothed self), for the rate to be checked ([`RateCheck`]).
pub const RATE_MIN_MOTION_TO_NOISE: f64 = 20.0;

/// How many times the derivative of a held column (its noise) a given rate may be before it is
/// warned about ([`RateCheck`]).
pub const RATE_HELD_MAX_RATIO: f64 = 10.0;

/// The correlation below which a given rate column is warned about ([`RateCheck`]).
pub const RATE_MIN_CORRELATION: f64 = 0.5;

/// The rms ratio beyond which a given rate column is warned about ([`RateCheck`]).
pub const RATE_MAX_RATIO: f64 = 1.5;

fn fmt17(x: f64) -> String {
    format!("{x:.16e}")
}

/// `replay`'s free coordinates: which, their stops and their control laws.
pub struct FreeSettings<'a> {
    /// The `--free` coordinates' names.
    pub free: &'a [String],
    /// `--stops`, `--restitution`.
    pub stops: &'a crate::free::StopArgs,
    /// `--control`, `--control-limit`.
    pub control: &'a crate::control::ControlArgs,
}

/// `gyrodyn replay`.
pub fn replay(
    spec_out: &Output,
    motion: &Path,
    params: Option<&Path>,
    a: &DerivArgs,
    with_states: bool,
    run: &FreeSettings,
) -> Result<String, Failure> {
    let (resolved, _) = resolve_optional(spec_out, params)?;
    let table = Table::load(motion)?;
    let m = &spec_out.derivation.model;
    let free_idx = free_indices(m, &table, run.free, run.stops.stops)?;
    let control = crate::control::Control::parse(run.control, spec_out, &resolved.values, &free_idx)?;
    let mut mo = motion_states(&table, spec_out, a, &free_idx)?;
    for n in &mo.notes {
        eprintln!("{n}");
    }
    let torques = Torques::new(spec_out, &resolved);
    if !free_idx.is_empty() {
        for n in control.notes(spec_out) {
            eprintln!("{n}");
        }
        let program = crate::free::FreeProgram::new(spec_out, &free_idx, &torques);
        let rows = program.bind(&resolved.values, &torques);
        let dynamics = (&torques, &rows);
        for n in crate::free::integrate(&mut mo, &free_idx, dynamics, m, &table.file, run.stops, &control)?.notes {
            eprintln!("{n}");
        }
    }
    let (t0, t1, edge) = (mo.time[0], mo.time[mo.time.len() - 1], a.edge_s(sample_dt(&mo.time)));
    if edge > 0.0 && t1 - t0 > 2.0 * edge {
        // `--window=-9:9`: a value starting with `-` after a space is taken for a flag.
        let (w0, w1) = (t0 + edge, t1 - edge);
        let sep = if w0 < 0.0 { "=" } else { " " };
        eprintln!(
            "note: the first and last {} s of the prediction carry the smoother's start-up at the file's ends; to leave them out of `gyrodyn compare`, give it --window{sep}{}:{} and a --static window inside that span",
            fixed(edge, 3),
            fixed(w0, 3),
            fixed(w1, 3)
        );
    } else if edge > 0.0 {
        eprintln!(
            "warning: {}: the smoother's start-up at the file's ends ({} s at each) covers the whole motion ({} s): every torque carries it; record longer, or use a higher --cutoff (its start-up is 4 / cutoff s up to --order 6, longer above) or a shorter Savitzky-Golay --window",
            table.file,
            fixed(edge, 3),
            fixed(t1 - t0, 3)
        );
    }
    let names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
    let mut s = String::with_capacity(mo.time.len() * names.len() * 25 * if with_states { 4 } else { 1 } + 64);
    s += "time,";
    s += &names.iter().map(|n| format!("tau_{n}")).collect::<Vec<_>>().join(",");
    if with_states {
        for n in &names {
            let _ = write!(s, ",{n},{n}_dot,{n}_ddot");
        }
    }
    s.push('\n');
    let cause = |st: &State| crate::params::non_finite_cause(spec_out, st, params, &[]);
    let tau = sample_torques(&mo, &torques, m, &table.file, &cause)?;
    for i in 0..mo.time.len() {
        let _ = write!(s, "{}", crate::numbers::cell(mo.time[i]));
        for column in &tau {
            let _ = write!(s, ",{}", fmt17(column[i]));
        }
        if with_states {
            for c in 0..names.len() {
                let _ = write!(s, ",{},{},{}", fmt17(mo.q[c][i]), fmt17(mo.qd[c][i]), fmt17(mo.qdd[c][i]));
            }
        }
        s.push('\n');
    }
    Ok(s)
}

/// Every torque at every sample of `mo`, `tau[c][i]`; an error naming the sample (in `file`) at
/// the first that is not finite.
pub fn sample_torques(
    mo: &Motion,
    torques: &Torques,
    m: &gyrodyn_deriver::model::Model,
    file: &str,
    cause: &dyn Fn(&State) -> String,
) -> Result<Vec<Vec<f64>>, Failure> {
    let mut tau = vec![vec![0.0; mo.time.len()]; m.coords.len()];
    for i in 0..mo.time.len() {
        let st = mo.state(i);
        let t = torques.eval(&st).map_err(|e| Failure { code: 1, message: format!("internal error: {e}") })?;
        if let Some(k) = (0..t.len()).find(|&k| !t[k].is_finite()) {
            return Err(non_finite_torque(file, mo, i, &m.coords[k].name, t[k], &st, cause));
        }
        for (column, v) in tau.iter_mut().zip(t) {
            column[i] = v;
        }
    }
    Ok(tau)
}

/// The indices of the `--free` coordinates `free`, checked against the spec and the motion file
/// `table` (a free coordinate is computed, so the file must not give it; at least one coordinate
/// must stay prescribed; `--stops` needs a free coordinate).
pub fn free_indices(
    m: &gyrodyn_deriver::model::Model,
    table: &Table,
    free: &[String],
    stops: bool,
) -> Result<Vec<usize>, Failure> {
    let mut free_idx = Vec::new();
    for name in free {
        let Some(i) = m.coords.iter().position(|c| c.name == *name) else {
            let names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
            return Err(Failure::input(format!(
                "error: --free `{name}` is not a coordinate of the spec (its coordinates: {})",
                names.join(", ")
            )));
        };
        if free_idx.contains(&i) {
            return Err(Failure::input(format!("error: --free `{name}` is given twice")));
        }
        if let Some(col) = ["", "_dot", "_ddot"].iter().map(|s| format!("{name}{s}")).find(|c| table.index(c).is_some())
        {
            return Err(Failure::input(format!(
                "{}:1: error: --free `{name}`, but the file gives `{col}`: a free coordinate is computed, not read; leave the column out or do not free it",
                table.file
            )));
        }
        free_idx.push(i);
    }
    if stops && free_idx.is_empty() {
        return Err(Failure::input("error: --stops stops the --free coordinates at their limits: give --free too"));
    }
    if free_idx.len() == m.coords.len() {
        return Err(Failure::input("error: every coordinate is --free: at least one must come from the motion file"));
    }
    Ok(free_idx)
}

/// The error for a torque that is not finite at sample `i`: names the
/// sample's time and what is not finite (a state from the derivatives, or the
/// torque itself from too large a parameter or state).
fn non_finite_torque(
    file: &str,
    mo: &Motion,
    i: usize,
    coord: &str,
    v: f64,
    st: &State,
    cause: &dyn Fn(&State) -> String,
) -> Failure {
    let bad_state = st.q.iter().chain(&st.qd).chain(&st.qdd).any(|x| !x.is_finite());
    let why = if bad_state {
        "the derivatives are not finite there (a time step too small or a filter too narrow for the sample spacing?)"
            .into()
    } else {
        cause(st)
    };
    Failure::input(format!(
        "{file}: error: tau_{coord} is {v} at sample {} (t = {} s): {why}; nothing was written",
        i + 1,
        plain(mo.time[i])
    ))
}

/// `T0:T1` in seconds.
pub fn parse_span(s: &str, flag: &str) -> Result<(f64, f64), Failure> {
    let bad = || Failure::input(format!("error: {flag} `{s}`: expected START:END in seconds, e.g. {flag} 0:1.5"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    if b <= a {
        return Err(Failure::input(format!(
            "error: {flag} `{s}`: the end ({} s) must come after the start ({} s)",
            plain(b),
            plain(a)
        )));
    }
    Ok((a, b))
}

/// Options of `gyrodyn compare`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Predicted torque: a CSV with `time` and `tau_<c>` columns (the output of `gyrodyn replay`).
    #[arg(long)]
    pub predicted: PathBuf,
    /// Measured torque: a CSV with a time column and the torque column.
    #[arg(long)]
    pub measured: PathBuf,
    /// The predicted column (default: the first `tau_*` column).
    #[arg(long)]
    pub column: Option<String>,
    /// The measured column (default: the same name as the predicted one).
    #[arg(long)]
    pub measured_column: Option<String>,
    /// Factor applied to the measured column (e.g. -1 for an ATI sensor's `Mx`).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub scale: f64,
    /// Lag search window (s): the lag is searched within +-MAX_LAG; 0 disables the search.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub max_lag: f64,
    /// Static window START:END (s, measured clock) for the offset of a zeroed sensor (default: the first second of the common time span from its first scored sample).
    #[arg(long, allow_hyphen_values = true)]
    pub r#static: Option<String>,
    /// The measurement is absolute: no offset.
    #[arg(long, conflicts_with = "static")]
    pub no_offset: bool,
    /// Evaluate the metrics over START:END (s, measured clock) only (default: the whole common span); it must reach past the comparison filter's start-up at the span's ends (see --filter-hz).
    #[arg(long, allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Low-pass (Hz) of the filtered metric and of the lag search, applied to both signals (zero-phase Butterworth). Its start-up covers the first and last 4 / FILTER_HZ s of the common span (up to --filter-order 6, longer above): a --window with no scored sample outside it is refused, not scored.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub filter_hz: f64,
    /// Order of that filter (one pass).
    #[arg(long, default_value_t = 6)]
    pub filter_order: usize,
    /// Write an SVG plot (predicted vs measured, error below) to this file; with --window, of that span.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// The result of a comparison.
pub struct Comparison {
    /// Common time base (measured sample times inside the predicted span).
    pub time: Vec<f64>,
    /// Measured torque there (scaled).
    pub measured: Vec<f64>,
    /// Prediction there, shifted by the lag, offset added.
    pub predicted: Vec<f64>,
    /// Lag (s): `measured(t) ~ predicted(t - lag)`.
    pub lag: f64,
    /// Correlation at the lag (NaN without a lag search; written as an empty cell).
    pub correlation: f64,
    /// True when the lag sits on the edge of the search window.
    pub at_edge: bool,
    /// Why the lag may be wrong ([`gyrodyn_replay::align::Lag::doubts`]); empty without a search.
    pub lag_doubts: Vec<String>,
    /// Offset added to the prediction (measured - predicted over the static window).
    pub offset: f64,
    /// Static window used.
    pub static_span: Option<(f64, f64)>,
    /// Metrics over the evaluation window.
    pub nrmse_raw: f64,
    /// After the filter.
    pub nrmse_filtered: f64,
    /// Largest absolute error (raw).
    pub max_error: f64,
    /// Samples in the evaluation window that were scored.
    pub samples: usize,
    /// Common samples left out of the offset and the metrics: the measured value is missing, or
    /// the prediction is (a missing value, or a gap of more than [`MAX_GAP_STEPS`] steps).
    pub left_out: usize,
}

/// The longest step of the predicted series, in sampling intervals, across which a measured sample is
/// still scored: a prediction is interpolated between neighbouring samples, never across a gap.
pub const MAX_GAP_STEPS: f64 = 2.0;

/// Whether a series sampled at `pt` exists at each time of `at`: both its samples around it hold a
/// value (`present`) and are at most [`MAX_GAP_STEPS`] sampling intervals apart.
fn covered_at(pt: &[f64], present: &[bool], at: &[f64]) -> Vec<bool> {
    let max_step = MAX_GAP_STEPS * sample_dt(pt) * (1.0 + 1e-9);
    at.iter()
        .map(|&x| {
            let j = pt.partition_point(|&t| t <= x);
            match j {
                0 => false,
                _ if j == pt.len() => pt[j - 1] == x && present[j - 1],
                _ if pt[j - 1] == x => present[j - 1],
                _ => present[j - 1] && present[j] && pt[j] - pt[j - 1] <= max_step,
            }
        })
        .collect()
}

fn filter_name(hz: f64) -> String {
    format!("nrmse_{}hz", crate::numbers::cell(hz).replace('.', "p"))
}

/// Compares a predicted and a measured series (see [`CompareArgs`]). Missing values arrive
/// filled (for the lag search), with `p_present` and `m_present` saying which were measured: only
/// samples where both exist enter the offset and the metrics.
#[allow(clippy::too_many_arguments)]
pub fn compare_series(
    pt: &[f64],
    pv: &[f64],
    p_present: &[bool],
    mt: &[f64],
    mv: &[f64],
    m_present: &[bool],
    a: &CompareArgs,
    label: &str,
) -> Result<Comparison, Failure> {
    let input = |m: String| Failure::input(format!("error: {label}: {m}"));
    let spline = CubicSpline::new(pt, pv).map_err(|e| input(format!("predicted series: {e}")))?;
    // The prediction at times `at`: the spline where it is covered, a straight line across a gap
    // (a spline would overshoot there and spoil the lag search and the filtered neighbours).
    let bridged = |at: &[f64], covered: &[bool]| -> Vec<f64> {
        at.iter().zip(covered).map(|(&x, &c)| if c { spline.eval(x) } else { linear_at(pt, pv, x) }).collect()
    };
    let dt = sample_dt(mt);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(input("the measured series needs at least two samples".into()));
    }
    let fs = 1.0 / dt;
    let sos = FilterSpec { order: a.filter_order, cutoff_hz: a.filter_hz }
        .design_checked("the comparison filter (--filter-order, --filter-hz)", fs)
        .map_err(|e| input(e.to_string()))?;
    if !(a.max_lag.is_finite() && a.max_lag >= 0.0) {
        return Err(input(format!("--max-lag must be a non-negative number of seconds, got {}", plain(a.max_lag))));
    }
    check_max_lag(a.max_lag, dt, label)?;
    // Lag: on a uniform grid over the overlap, both filtered.
    let (lo, hi) = (pt[0].max(mt[0]), pt[pt.len() - 1].min(mt[mt.len() - 1]));
    if hi - lo < 2.0 * a.max_lag + 10.0 * dt {
        return Err(input(format!(
            "the predicted ({}..{} s) and measured ({}..{} s) series overlap by {} s, too little for a lag search of +-{} s",
            fixed(pt[0], 3),
            fixed(pt[pt.len() - 1], 3),
            fixed(mt[0], 3),
            fixed(mt[mt.len() - 1], 3),
            fixed((hi - lo).max(0.0), 3),
            plain(a.max_lag)
        )));
    }
    let (mut lag, mut correlation, mut at_edge, mut lag_doubts) = (0.0, f64::NAN, false, Vec::new());
    if a.max_lag > 0.0 {
        let steps = ((hi - lo) / dt).floor();
        let k = steps as usize + 1;
        if !grid_fits(steps, mt.len()) {
            return Err(input(format!(
                "the overlap {}..{} s at the measured series' sampling interval {} s would need {k} grid points for {} measured samples: the times have a gap far longer than the step",
                fixed(lo, 3),
                fixed(hi, 3),
                fixed(dt, 6),
                mt.len()
            )));
        }
        // The measured rows themselves when they are uniform but for the rounding of their
        // stamps: a grid of its own, off the rows by that rounding, had put a series compared
        // with itself through two interpolations (straight lines and the spline), 1e-16 apart,
        // enough to refine the perfect match off lag 0 (9e-6 N m of error: helper-71).
        let rows: Vec<usize> = (0..mt.len()).filter(|&i| mt[i] >= lo && mt[i] <= hi).collect();
        let on_rows = rows.len() >= 2
            && rows.windows(2).all(|w| w[1] == w[0] + 1 && ((mt[w[1]] - mt[w[0]]) - dt).abs() <= STEP_TOLERANCE * dt);
        let (grid, mut mg): (Vec<f64>, Vec<f64>) = if on_rows {
            rows.iter().map(|&i| (mt[i], mv[i])).unzip()
        } else {
            (0..k).map(|i| lo + i as f64 * dt).map(|x| (x, linear_at(mt, mv, x))).unzip()
        };
        let (p_on, m_on) = (covered_at(pt, p_present, &grid), covered_at(mt, m_present, &grid));
        let mut pg = bridged(&grid, &p_on);
        // Both series bridged by straight lines over the gaps of either, so that the filters
        // spread the same thing from a gap into its neighbours in both: a gap in one file alone
        // had drawn the lag of identical series to 3.7 ms (helper-68).
        let both: Vec<bool> = p_on.iter().zip(&m_on).map(|(p, m)| *p && *m).collect();
        if both.contains(&true) {
            for v in [&mut pg, &mut mg] {
                v.iter_mut().zip(&both).filter(|(_, on)| !**on).for_each(|(x, _)| *x = f64::NAN);
                fill_dropouts(&grid, v).map_err(|e| input(e.to_string()))?;
            }
        }
        let mf = sos.filtfilt(&mg).map_err(|e| input(e.to_string()))?;
        let pf = sos.filtfilt(&pg).map_err(|e| input(e.to_string()))?;
        // Scored where both series exist (the filled gaps carry the filters, not the score), each
        // centred on its mean over the same samples (over each one's own, a gap in one file had
        // put the means of identical series apart, and their lag at 3.7 ms: helper-68).
        let l = estimate_lag_where(&mf, &pf, Some((&both, &both)), fs, a.max_lag)
            .map_err(|e| input(format!("lag search: {}", with_lag_flag(e))))?;
        (lag, correlation, at_edge, lag_doubts) = (l.seconds, l.correlation, l.at_window_edge, l.doubts(a.max_lag));
        // A poor match (below the 0.95 that draws a doubt) that the prediction's negative matches
        // better and well: a flipped sign (a two-tone motion's flip had matched at 0.94 at a
        // wrong lag, and gone unnamed under a 0.9 bound).
        if l.correlation < 0.95 {
            let neg: Vec<f64> = pf.iter().map(|v| -v).collect();
            if let Ok(f) = estimate_lag_where(&mf, &neg, Some((&both, &both)), fs, a.max_lag)
                && f.correlation > 0.9_f64.max(l.correlation + 0.02)
            {
                lag_doubts.push(format!(
                    "the measured torque matches the prediction with its sign flipped (correlation {:.4} at a lag of {} s): give --scale -1 if the sensor's axis points the other way",
                    f.correlation,
                    fixed_signed(f.seconds, 4)
                ));
            }
        }
    }
    // Common time base: measured samples whose shifted time is inside the prediction.
    let idx: Vec<usize> = (0..mt.len()).filter(|&i| mt[i] - lag >= pt[0] && mt[i] - lag <= pt[pt.len() - 1]).collect();
    if idx.len() < 10 {
        return Err(input("fewer than 10 measured samples fall inside the predicted time span".into()));
    }
    let time: Vec<f64> = idx.iter().map(|&i| mt[i]).collect();
    let measured: Vec<f64> = idx.iter().map(|&i| mv[i]).collect();
    let shifted: Vec<f64> = time.iter().map(|&x| x - lag).collect();
    let covered = covered_at(pt, p_present, &shifted);
    let mut predicted = bridged(&shifted, &covered);
    let scored: Vec<bool> = covered.iter().zip(&idx).map(|(&p, &i)| p && m_present[i]).collect();
    let (mut offset, mut static_span) = (0.0, None);
    if !a.no_offset {
        let (s0, s1) = match &a.r#static {
            Some(s) => parse_span(s, "--static")?,
            None => {
                let first = (0..time.len()).find(|&i| scored[i]).map_or(time[0], |i| time[i]);
                (first, first + 1.0)
            }
        };
        let sel: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= s0 && time[i] <= s1 && scored[i]).collect();
        if sel.is_empty() {
            return Err(input(format!(
                "no common samples in the static window {}..{} s (the common span is {}..{} s; samples where either value is missing do not count)",
                plain(s0),
                plain(s1),
                fixed(time[0], 3),
                fixed(time[time.len() - 1], 3)
            )));
        }
        offset = sel.iter().map(|&i| measured[i] - predicted[i]).sum::<f64>() / sel.len() as f64;
        predicted.iter_mut().for_each(|p| *p += offset);
        static_span = Some((s0, s1));
    }
    let (w0, w1) = match &a.window {
        Some(s) => parse_span(s, "--window")?,
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let win: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= w0 && time[i] <= w1 && scored[i]).collect();
    if win.len() < 2 {
        return Err(input(format!(
            "fewer than 2 common samples with both values in the evaluation window {}..{} s",
            plain(w0),
            plain(w1)
        )));
    }
    // The comparison filter's start-up at the common span's ends: a window whose every scored
    // sample lies in it would be scored on that start-up alone (and the lag too, when the files
    // overlap by less). Refused, where it had been scored with a warning (helper-68).
    let startup = gyrodyn_replay::signal::startup_s(a.filter_order, a.filter_hz);
    let (first, last) = (time[0], time[time.len() - 1]);
    // How far each scored sample of the window is from the nearer end of the span.
    let best = win.iter().map(|&i| (time[i] - first).min(last - time[i])).fold(0.0, f64::max);
    // (Within rounding of the times: a sample at exactly the start-up's end is outside it.)
    if best < startup * (1.0 - 1e-9) {
        let lag_searched = a.max_lag > 0.0 && hi - lo < 2.0 * startup;
        // Samples of the window past the start-up that are not scored: missing values, not too
        // short a recording (which the message had said of a 6 s file with a gap: helper-78).
        let settled = |t: f64| t - first >= startup && last - t >= startup;
        let missing =
            (0..time.len()).filter(|&i| !scored[i] && time[i] >= w0 && time[i] <= w1 && settled(time[i])).count();
        return Err(input(startup_refusal(a, (first, last), startup, best, lag_searched, fs, missing)));
    }
    // The filter needs every sample. Where one is not scored, the measurement is the prediction
    // plus the error interpolated in time from the scored samples around it: the filter is
    // linear, so it filters the error, and this neither invents an error there (a filled
    // measurement against a prediction) nor pulls its neighbours' error towards zero.
    let mut error: Vec<f64> =
        (0..time.len()).map(|i| if scored[i] { measured[i] - predicted[i] } else { f64::NAN }).collect();
    fill_dropouts(&time, &mut error).map_err(|e| input(e.to_string()))?;
    // (The measurement itself where it is scored: `p + (m - p)` had rounded a measurement far
    // smaller than the prediction to a constant, reported as "a constant measurement".)
    let m_filled: Vec<f64> =
        (0..time.len()).map(|i| if scored[i] { measured[i] } else { predicted[i] + error[i] }).collect();
    let mf = sos.filtfilt(&m_filled).map_err(|e| input(e.to_string()))?;
    let pf = sos.filtfilt(&predicted).map_err(|e| input(e.to_string()))?;
    let pick = |v: &[f64]| -> Vec<f64> { win.iter().map(|&i| v[i]).collect() };
    let metric = |e: gyrodyn_replay::Error| input(e.to_string());
    let (p, mm, p2, m2) = (pick(&predicted), pick(&measured), pick(&pf), pick(&mf));
    Ok(Comparison {
        nrmse_raw: nrmse(&p, &mm).map_err(metric)?,
        nrmse_filtered: nrmse(&p2, &m2).map_err(metric)?,
        max_error: max_abs_error(&p, &mm).map_err(metric)?,
        samples: win.len(),
        left_out: scored.iter().filter(|&&k| !k).count(),
        time,
        measured,
        predicted,
        lag,
        correlation,
        at_edge,
        lag_doubts,
        offset,
        static_span,
    })
}

/// The error for a comparison whose evaluation window has no scored sample outside the
/// comparison filter's start-up (`startup` s, [`gyrodyn_replay::signal::startup_s`]) at the ends
/// of the common span `first..last` (s): what is too short, by how much, and what to do. `best`
/// is how far (s) the window's most central scored sample is from the nearer end, which sets the
/// cutoff that would fit; with `lag_searched`, the files overlap by less than the start-up at
/// both ends, so the lag (found on the same filter) would rest on it too. `fs` is the measured
/// series' sample rate (Hz); `missing` counts the window's samples past the start-up that have
/// no value in one of the files.
fn startup_refusal(
    a: &CompareArgs,
    (first, last): (f64, f64),
    startup: f64,
    best: f64,
    lag_searched: bool,
    fs: f64,
    missing: usize,
) -> String {
    let span = last - first;
    let setting = format!(
        "{} / --filter-hz {} at --filter-order {}{}",
        if a.filter_order > 6 { significant(startup * a.filter_hz, 4) } else { plain(startup * a.filter_hz) },
        plain(a.filter_hz),
        a.filter_order,
        if a.filter_order > 6 { ", longer above order 6" } else { "" }
    );
    let metric = filter_name(a.filter_hz);
    let lag = if lag_searched { ", and so would the lag, searched on the same filter" } else { "" };
    // The cutoff whose start-up (1 / cutoff) leaves the most central scored sample outside it.
    let need = startup * a.filter_hz / best;
    let raise = if need < fs / 2.0 {
        format!(
            "raise --filter-hz above {} (the start-up is 4 / cutoff s at each end up to order 6)",
            ceil_significant(need, 3)
        )
    } else {
        format!(
            "no --filter-hz below the measured series' Nyquist frequency ({} Hz) has a start-up that short",
            significant(fs / 2.0, 4)
        )
    };
    if span < 2.0 * startup {
        format!(
            "the common span, {} s ({}..{} s, measured clock), is shorter than the comparison filter's start-up at both ends, 2 x {} s ({setting}): {metric} would score that start-up alone{lag}, so nothing is scored; record longer (a common span of at least {} s), or {raise}",
            fixed(span, 3),
            fixed(first, 3),
            fixed(last, 3),
            fixed(startup, 3),
            fixed(2.0 * startup, 3)
        )
    } else {
        let window = match &a.window {
            Some(w) => format!("the evaluation window --window {w} holds no scored sample"),
            None => "no scored sample lies".to_string(),
        };
        let settled = format!("{}..{} s", fixed(first + startup, 3), fixed(last - startup, 3));
        let fix = if missing > 0 {
            // Values are there to score, but missing in one file: the gap, not the length.
            format!(
                "the {missing} samples past the start-up ({settled}) have no value in one of the files (empty cells or dropouts): fill them, or compare where both files have values"
            )
        } else if a.window.is_some() {
            format!("give a --window that reaches into {settled}")
        } else {
            // (Without --window, the whole span is the window: only a longer one or a shorter
            // start-up can help.)
            "record longer".to_string()
        };
        format!(
            "{window} outside the comparison filter's start-up at the ends of the common span {}..{} s, its first and last {} s ({setting}): {metric} would score that start-up alone, so nothing is scored; {fix}, or {raise}",
            fixed(first, 3),
            fixed(last, 3),
            fixed(startup, 3),
        )
    }
}

/// `v` (positive) rounded up to `digits` significant digits and printed so: a bound to exceed.
fn ceil_significant(v: f64, digits: i32) -> String {
    let step = 10f64.powi(v.log10().floor() as i32 - digits + 1);
    significant((v / step).ceil() * step, digits)
}

/// Why the files' times may be in different units (`None` when there is no reason to suspect
/// it): their sampling steps differ a hundredfold (times in ms in one of them). The steps, not
/// the spans: a short prediction inside a long log is ordinary.
fn time_unit_doubt(pt: &[f64], mt: &[f64]) -> Option<String> {
    let (sp, sm) = (sample_dt(pt), sample_dt(mt));
    (sp > 100.0 * sm || sm > 100.0 * sp).then(|| {
        format!(
            "the predicted file's samples are {} s apart and the measured's {} s: are one file's times in ms (or another unit)? times are seconds",
            significant(sp, 4),
            significant(sm, 4)
        )
    })
}

/// Why a comparison's numbers may be a unit slip (empty when there is none to suspect): the
/// measured torque follows the prediction closely (correlation above 0.9 over the common
/// samples) at a scale far from one — a factor 3 or more, or a negative one (N mm against N m is
/// 1000, a flipped sign -1): nRMSE and offset then measure the units, not the model.
fn scale_doubts(predicted: &[f64], measured: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    let n = predicted.len() as f64;
    let (mp, mm) = (predicted.iter().sum::<f64>() / n, measured.iter().sum::<f64>() / n);
    let (mut spm, mut spp, mut smm) = (0.0, 0.0, 0.0);
    for (p, m) in predicted.iter().zip(measured) {
        spm += (p - mp) * (m - mm);
        spp += (p - mp) * (p - mp);
        smm += (m - mm) * (m - mm);
    }
    if spp > 0.0 && smm > 0.0 {
        let (slope, r) = (spm / spp, spm / (spp * smm).sqrt());
        if r.abs() > 0.9 && !(1.0 / 3.0..=3.0).contains(&slope) {
            out.push(format!(
                "the measured torque follows the prediction (correlation {r:.4}) at {} times its size: a unit (N mm for N m is 1000, N cm 100), the sign (-1), or the model's scale? --scale multiplies the measured torque",
                significant(slope, 4)
            ));
        }
    }
    out
}

/// `gyrodyn compare`.
pub fn compare(a: &CompareArgs) -> Result<String, Failure> {
    let pt = Table::load(&a.predicted)?;
    let mt = Table::load(&a.measured)?;
    warn_coarse_stamps(&mt);
    let column =
        match &a.column {
            Some(c) => c.clone(),
            None => pt.headers.iter().find(|h| h.starts_with("tau_")).cloned().ok_or_else(|| {
                pt.missing(&["tau_<coordinate>".to_string()], "name the predicted column with --column")
            })?,
        };
    let pj = pt.index(&column).ok_or_else(|| pt.missing(std::slice::from_ref(&column), "choose it with --column"))?;
    let (pv, p_missing) = pt.column(pj)?;
    let mcol = a.measured_column.clone().unwrap_or_else(|| column.clone());
    let mj = mt
        .index(&mcol)
        .ok_or_else(|| mt.missing(std::slice::from_ref(&mcol), "choose the measured column with --measured-column"))?;
    let (mut mv, m_missing) = mt.column(mj)?;
    if pt.time.len() < 4 {
        return Err(Failure::input(format!(
            "{}: error: {} sample(s); a prediction needs at least 4 (it is interpolated by a cubic spline)",
            pt.file,
            pt.time.len()
        )));
    }
    for (table, col, j) in [(&pt, &column, pj), (&mt, &mcol, mj)] {
        if table.is_time_column(j) {
            return Err(Failure::input(format!(
                "{}:1: error: `{col}` is the time column; name a torque column (--column, --measured-column)",
                table.file
            )));
        }
    }
    for (table, col, k) in [(&pt, &column, p_missing), (&mt, &mcol, m_missing)] {
        let (file, n) = (&table.file, table.time.len());
        // As for motion files: beyond half missing, most of what is scored would be interpolation.
        if k as f64 > MAX_MISSING_SHARE * n as f64 {
            return Err(Failure::input(format!(
                "{file}: error: {k} of the {n} values of `{col}` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than {:.0} %: too few to compare",
                100.0 * MAX_MISSING_SHARE
            )));
        }
        if k > 0 {
            eprintln!(
                "note: {file}: {k} missing value(s) of `{col}` are left out of the offset and the metrics (filled by linear interpolation for the lag search only)"
            );
        }
    }
    if !a.scale.is_finite() || a.scale == 0.0 {
        return Err(Failure::input(format!("error: --scale must be a non-zero number, got {}", a.scale)));
    }
    mv.iter_mut().for_each(|v| *v *= a.scale);
    // A factor that takes measured values beyond ±1e20 would make them read as dropouts.
    let largest = mv.iter().filter(|v| !v.is_nan()).fold(0.0f64, |m, v| m.max(v.abs()));
    if largest > gyrodyn_replay::series::DROPOUT_THRESHOLD {
        return Err(Failure::input(format!(
            "error: --scale {:e}: it takes the measured `{mcol}` of {} to {largest:e}, beyond ±{:e} (a tracker's dropout mark): check the factor",
            a.scale,
            mt.file,
            gyrodyn_replay::series::DROPOUT_THRESHOLD
        )));
    }
    let label = format!("{} and {}, column `{column}`", pt.file, mt.file);
    // Before the comparison, which such files can make fail (a filter beyond their sampling).
    if let Some(w) = time_unit_doubt(&pt.time, &mt.time) {
        eprintln!("warning: {} and {}: {w}", pt.file, mt.file);
    }
    let c = compare_series(&pt.time, &pv, &pt.present(pj)?, &mt.time, &mv, &mt.present(mj)?, a, &label)?;
    if c.left_out > 0 {
        eprintln!(
            "note: {} of the {} common samples are left out of the offset and the metrics: a value is missing in one of the files, or the prediction has a gap of more than {MAX_GAP_STEPS} steps there",
            c.left_out,
            c.time.len()
        );
    }
    if c.at_edge {
        eprintln!("{}", lag_edge_warning(&format!("{} and {}", pt.file, mt.file), a.max_lag));
    }
    for d in &c.lag_doubts {
        eprintln!("warning: {} and {}: {d}", pt.file, mt.file);
    }
    for w in scale_doubts(&c.predicted, &c.measured) {
        eprintln!("warning: {} and {}: {w}", pt.file, mt.file);
    }
    let (first, last) = (c.time[0], c.time[c.time.len() - 1]);
    if let Some((s0, s1)) = c.static_span.filter(|(s0, s1)| *s0 <= first && *s1 >= last) {
        eprintln!(
            "warning: {} and {}: the static window {}..{} s holds the whole common span: the offset takes out the mean difference, and the metrics score only what varies about it",
            pt.file,
            mt.file,
            plain(s0),
            plain(s1)
        );
    }
    if let Some(path) = &a.plot {
        let err: Vec<f64> = c.predicted.iter().zip(&c.measured).map(|(p, m)| p - m).collect();
        let title = format!(
            "{column}: nRMSE {:.2} % raw, {:.2} % at {} Hz; lag {:+.3} s",
            c.nrmse_raw * 100.0,
            c.nrmse_filtered * 100.0,
            a.filter_hz,
            c.lag
        );
        // With --window the plot shows what the metrics score: the ends left out (a smoother's
        // start-up) would otherwise set the error panel's scale.
        let (w0, w1) = match &a.window {
            Some(w) => parse_span(w, "--window")?,
            None => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let keep: Vec<usize> = (0..c.time.len()).filter(|&i| c.time[i] >= w0 && c.time[i] <= w1).collect();
        let pick = |v: &[f64]| -> Vec<f64> { keep.iter().map(|&i| v[i]).collect() };
        let (time, measured, predicted, err) = (pick(&c.time), pick(&c.measured), pick(&c.predicted), pick(&err));
        let mut plot = TorquePlot::torque(&title, &time, &measured, &predicted, &err);
        if let Some((s0, s1)) = c.static_span {
            plot.spans.push((s0, s1, "static"));
        }
        plot.write(path).map_err(|e| Failure { code: 1, message: format!("error: cannot write the plot: {e}") })?;
    }
    let mut s = format!("column,nrmse_raw,{},max_error,lag_s,correlation,offset,samples\n", filter_name(a.filter_hz));
    // No lag search (--max-lag 0): no correlation, an empty cell rather than NaN.
    let corr = if c.correlation.is_finite() { format!("{:.4}", c.correlation) } else { String::new() };
    // Torques to 6 significant digits (a small column's 0.0000123 N m had printed as 0.000000);
    // a lag that rounds to zero without its sign.
    let lag = if (c.lag * 1e4).round() == 0.0 { 0.0 } else { c.lag };
    let _ = writeln!(
        s,
        "{column},{},{},{},{},{corr},{},{}",
        fixed(c.nrmse_raw, 6),
        fixed(c.nrmse_filtered, 6),
        significant(c.max_error, 6),
        fixed(lag, 4),
        significant(c.offset, 6),
        c.samples
    );
    Ok(s)
}

/// Refuses a lag window shorter than one sample step `dt` (s) of `what`: it would search nothing
/// while reading as a search.
fn check_max_lag(max_lag: f64, dt: f64, what: &str) -> Result<(), Failure> {
    // The step is estimated from differences of clock times: allow for its rounding.
    if max_lag > 0.0 && max_lag * (1.0 + gyrodyn_replay::align::STEP_TOLERANCE) < dt {
        return Err(Failure::input(format!(
            "error: {what}: --max-lag {} s is shorter than one sample step ({} s), so no lag would be searched: give 0 to trust the clocks, or at least {}",
            plain(max_lag),
            fixed(dt, 6),
            fixed(dt, 6)
        )));
    }
    Ok(())
}

/// The warning for a lag found on the edge of the `+-max_lag` s search window: the true lag may
/// lie outside it, and then the numbers compare unrelated samples.
fn lag_edge_warning(what: &str, max_lag: f64) -> String {
    format!(
        "warning: {what}: the lag sits on the edge of the +-{} s search window, so the clocks may disagree by more and the numbers compare unrelated samples: check the times, or widen the window with --max-lag",
        plain(max_lag)
    )
}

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
    let m = &out.derivation.model;
    let (resolved, _) = resolve_optional(out, a.params.as_deref())?;
    let reg = Regressor::new(m, &out.equations);
    let mut theta0 = reg.theta_values(&resolved.values);
    for (n, v) in &resolved.groups {
        if let Some(k) = reg.column_index(n) {
            theta0[k] = *v;
        }
    }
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
        for (_, measured) in &tables {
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
    // Columns.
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
    // Recordings.
    let mut recs = Vec::new();
    for (mtab, ttab) in &tables {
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
        for &c in &coords {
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
    let mut s = String::new();
    let eqs: Vec<&str> = coords.iter().map(|&i| m.coords[i].name.as_str()).collect();
    let _ = writeln!(s, "# gyrodyn identify: {} recording(s), equation(s) of {}", recs.len(), eqs.join(", "));
    if let Some(ls) = &result {
        let edge = recs.first().map_or(0.0, Recording::edge);
        if edge > 0.0 {
            let _ = writeln!(
                s,
                "# the first and last {edge:.3} s of each motion are left out (its derivatives' start-up at the file's ends)"
            );
        }
        let rms = match equation_rms[..] {
            [one] => format!("{one:.6e}"),
            _ => eqs.iter().zip(&equation_rms).map(|(c, r)| format!("tau_{c} {r:.6e}")).collect::<Vec<_>>().join(", "),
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
                        ls.coef[nf + ri * evs.len() + e]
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
    for c in &cols {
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
    if let Some(path) = &a.output {
        let mut y = String::new();
        let _ = writeln!(y, "# Written by `gyrodyn identify` from {} recording(s):", recs.len());
        for ((r, t), lag) in recs.iter().zip(&tables).zip(&lags) {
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
        if let Some(ls) = &result {
            let rms = match equation_rms[..] {
                [one] => format!("{one:e}"),
                _ => format!(
                    "{{{}}}",
                    eqs.iter()
                        .zip(&equation_rms)
                        .map(|(c, r)| format!("tau_{c}: {r:e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            let _ = writeln!(y, "fit:\n  condition: {:.4}\n  residual_rms: {rms}", ls.condition);
        }
        crate::write_outputs(&[(path, y)])?;
    }
    Ok(s)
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

/// A lag search's error, with the flag that sets its window where the window is the problem
/// (the library's words are the window's; `rig` sets it in the params file instead).
fn with_lag_flag(e: gyrodyn_replay::Error) -> String {
    match e {
        gyrodyn_replay::Error::NotEnoughData(_) => format!("{e} (the window is --max-lag; --max-lag 0 for none)"),
        other => other.to_string(),
    }
}
