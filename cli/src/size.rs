//! `gyrodyn size`: how a layout answers a head motion, design by design — the numbers a
//! prototype is sized by.
//!
//! For each design (the spec's values with some parameters, or a wheel's spin rate, replaced:
//! `--sweep` makes a grid, `--design` adds single rows) the motion file is replayed twice, as
//! `gyrodyn replay` does (with `--free` coordinates integrated, stopped at their limits with
//! `--stops`): once as given and once with every wheel stopped (spin angle, rate and acceleration
//! zero; the free coordinates integrated again). Over the analysed window `--from`..`--to` it
//! reports, per free coordinate, its largest swing and its contacts with the stops; and per
//! prescribed coordinate other than a wheel (a head degree of freedom, or a gimbal driven by a
//! motor; one held still too, whose torque is what holds it), the torque `tau` it needs, the part
//! of it the spinning wheel adds (`g = tau - tau with the wheels stopped`, what the user feels of
//! the gyroscope), the least-squares fit `g ~ c q_dot + J q_ddot` (a damping `c`, dissipating, and
//! an apparent inertia `J`, storing; the `unexplained` share of `g`'s sum of squares is what that
//! linear description misses: stop impacts, other coordinates' motion), and the mean power
//! `<g q_dot>` the wheel takes from that coordinate's motion (positive: the gyroscope resists).
//! With `--coupling` the fit is on every analysed coordinate's rate and acceleration (the damping
//! and inertia matrices, [`crate::coupling`]).
//!
//! Every design is checked as `--set` would check it (an unknown name, a value that is not a
//! finite number, values that no longer describe a physical system are errors naming the flag);
//! nothing is written unless every design runs.

use crate::Failure;
use crate::control::Control;
use crate::coupling::Regressors;
use crate::free::{FreeProgram, FreeRows, FreeRun};
use crate::numbers::{fixed, plain, sig4, significant};
use crate::params::{Resolved, Torques, resolve_optional};
use crate::replay::{DerivArgs, Motion, free_indices, motion_states};
use crate::table::Table;
use clap::{Args, ValueEnum};
use gyrodyn_deriver::Output;
use gyrodyn_deriver::model::{CoordRole, Coordinate, Model};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The most designs one run evaluates (each costs two replays).
pub const MAX_DESIGNS: usize = 10_000;

/// The gyroscopic torque, relative to the coordinate's whole torque (rms), below which it is
/// rounding and reported as zero; so are a fitted coefficient (times its regressor's rms) and
/// the fit's residual below it.
pub const ROUNDING: f64 = 1e-10;

/// The options of `gyrodyn size`.
#[derive(Args, Clone, Debug)]
pub struct SizeArgs {
    /// CSV with `time` and a column per prescribed coordinate (`c_dot`, `c_ddot` optional), as
    /// for `replay`.
    #[arg(long)]
    pub motion: PathBuf,
    /// A params file applied before the designs' values.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// A coordinate integrated from the equations with no torque on it (a passive gimbal) or its
    /// --control law's (each design's parameter values in the law), as for `replay --free`;
    /// repeat for several.
    #[arg(long, value_name = "COORDINATE")]
    pub free: Vec<String>,
    #[command(flatten)]
    pub stops: crate::free::StopArgs,
    #[command(flatten)]
    pub control: crate::control::ControlArgs,
    /// A grid axis: `NAME=V1,V2,...` (SI), NAME a parameter, a wheel's spin rate (`gamma_dot`) or
    /// a --gain of the control laws;
    /// several --sweep make the grid of every combination (the first varies slowest).
    #[arg(long, value_name = "NAME=V1,V2,...")]
    pub sweep: Vec<String>,
    /// One more design: `NAME=V,NAME=V,...` (SI; NAME as for --sweep), after the grid's; repeat
    /// for several.
    #[arg(long, value_name = "NAME=V,...")]
    pub design: Vec<String>,
    /// Start of the analysed window (s, the file's time) [default: the first sample]. Free
    /// coordinates start at rest (or at --start), so their first swing carries a transient.
    #[arg(long, allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// End of the analysed window (s) [default: the last sample].
    #[arg(long, allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Fit each prescribed coordinate's gyroscopic torque on the rates and accelerations of
    /// every prescribed coordinate (the damping and inertia matrices, the cross-axis coupling
    /// included) instead of on its own rate and acceleration alone.
    #[arg(long)]
    pub coupling: bool,
    /// Output format: a CSV row per design, or a Markdown table (units in the header).
    #[arg(long, value_enum, default_value = "csv")]
    pub format: SizeFormat,
    #[command(flatten)]
    pub deriv: DerivArgs,
}

/// The output format of `gyrodyn size`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SizeFormat {
    /// One row per design, SI values at full precision. A cell is empty where there is nothing
    /// to report: no contact (its speed and load), no stop load at a sample (each contact
    /// released before the next sample), a fit column that is zero throughout (`damping` of a
    /// coordinate held still, `inertia` of one at a constant rate; with `--coupling`, whose
    /// `damping_<p>_from_<j>` and `inertia_<p>_from_<j>` replace `damping_<p>` and `inertia_<p>`,
    /// also a rate or acceleration that is a combination of others), `unexplained` with no
    /// gyroscopic torque or (without `--coupling`) a coordinate held still; and for a spin rate
    /// the motion file gives.
    Csv,
    /// A Markdown table, headers with the coordinate and the unit, 4 significant digits (the
    /// unexplained share in % to 3), revolute swings in degrees; `—` where the CSV is empty,
    /// "between samples" for a stop load when the coordinate was never held at a sample, `file`
    /// for a spin rate the motion file gives. With `--coupling`, the damping and inertia
    /// matrices follow the table, per design.
    Markdown,
}

/// What a design replaces: a parameter, or a wheel's spin rate.
#[derive(Clone, Debug, PartialEq)]
enum Setting {
    /// Parameter index in the model.
    Param(usize),
    /// A spin coordinate (index), run at a constant rate.
    SpinRate(usize),
    /// A `--gain` of the control laws (index).
    Gain(usize),
}

/// One design: the values it sets, by column of the output (`None`: the base value), and the flag
/// that made it (for messages).
struct Design {
    values: Vec<Option<f64>>,
    flag: &'static str,
}

/// The names a design may set, in output order, what each replaces, and its value in a design
/// that does not set it (`None`: a spin rate the motion file gives).
struct Settings {
    names: Vec<String>,
    what: Vec<Setting>,
    base: Vec<Option<f64>>,
}

impl Settings {
    /// Whether every design sets wheel `c`'s spin rate (`None`: no design can).
    fn sets_everywhere(&self, rows: &[Design], c: usize) -> Option<bool> {
        let k = self.what.iter().position(|w| *w == Setting::SpinRate(c))?;
        Some(rows.iter().all(|r| r.values[k].is_some()))
    }

    /// The column of `name` (given by `flag` in `arg`), added if new: a parameter, or a wheel's
    /// spin rate `<spin>_dot`; any other name is an error.
    fn column(
        &mut self,
        (out, base, laws): (&Output, &Resolved, &Control),
        table: &Table,
        name: &str,
        flag: &str,
        arg: &str,
    ) -> Result<usize, Failure> {
        if let Some(k) = self.names.iter().position(|n| n == name) {
            return Ok(k);
        }
        let m = &out.derivation.model;
        let spin = |c: &Coordinate| matches!(c.role, CoordRole::Spin(_));
        let spins: Vec<String> = m.coords.iter().filter(|c| spin(c)).map(|c| format!("`{}_dot`", c.name)).collect();
        let spins = if spins.is_empty() { "this spec has none".to_string() } else { spins.join(", ") };
        if name.is_empty() {
            return Err(Failure::input(format!("error: {flag} `{arg}`: no name before `=`")));
        }
        let (what, value) = if let Some(i) = m.param_index(name) {
            (Setting::Param(i), Some(base.values[i]))
        } else if let Some(k) = laws.gain_index(name) {
            (Setting::Gain(k), Some(laws.gain_value(k)))
        } else if let Some(c) = m.coords.iter().position(|c| spin(c) && format!("{}_dot", c.name) == name) {
            let n = &m.coords[c].name;
            let from_file = [n.clone(), format!("{n}_dot")].iter().any(|col| table.index(col).is_some());
            (Setting::SpinRate(c), if from_file { None } else { Some(m.coords[c].nominal_rate.unwrap_or(0.0)) })
        } else if let Some(c) = m.coords.iter().find(|c| {
            [c.name.clone(), format!("{}_dot", c.name), format!("{}_ddot", c.name)].contains(&name.to_string())
        }) {
            return Err(Failure::input(format!(
                "error: {flag} `{arg}`: `{name}` is coordinate `{}`'s motion, which comes from the motion file (or is free); of the coordinates only a wheel's spin rate can be set ({spins})",
                c.name
            )));
        } else if name.ends_with("_dot") {
            return Err(Failure::input(format!(
                "error: {flag} `{arg}`: {}; a wheel's spin rate is set by its coordinate's rate ({spins})",
                crate::states::no_parameter(out, name)
            )));
        } else {
            return Err(Failure::input(format!("error: {flag} `{arg}`: {}", crate::states::no_parameter(out, name))));
        };
        self.names.push(name.to_string());
        self.what.push(what);
        self.base.push(value);
        Ok(self.names.len() - 1)
    }
}

/// The designs of `--sweep` (their grid) and `--design`, and the names they set. No flag: the
/// base design alone.
fn designs(
    (out, base, laws): (&Output, &Resolved, &Control),
    a: &SizeArgs,
    table: &Table,
) -> Result<(Settings, Vec<Design>), Failure> {
    let mut st = Settings { names: Vec::new(), what: Vec::new(), base: Vec::new() };
    let mut axes: Vec<(usize, Vec<f64>)> = Vec::new();
    for arg in &a.sweep {
        let Some((name, values)) = arg.split_once('=') else {
            return Err(Failure::input(format!(
                "error: --sweep `{arg}`: expected NAME=V1,V2,..., e.g. --sweep k_alpha=0.01,0.03,0.1"
            )));
        };
        let k = st.column((out, base, laws), table, name.trim(), "--sweep", arg)?;
        if axes.iter().any(|(j, _)| *j == k) {
            return Err(Failure::input(format!("error: --sweep `{arg}`: `{}` is swept twice", name.trim())));
        }
        let v = values
            .split(',')
            .map(|v| crate::states::override_number("--sweep", arg, v))
            .collect::<Result<Vec<f64>, _>>()?;
        axes.push((k, v));
    }
    let mut singles: Vec<Vec<(usize, f64)>> = Vec::new();
    for arg in &a.design {
        let mut d: Vec<(usize, f64)> = Vec::new();
        for pair in arg.split(',') {
            let Some((name, v)) = pair.split_once('=') else {
                return Err(Failure::input(format!(
                    "error: --design `{arg}`: expected NAME=V,NAME=V,..., e.g. --design k_alpha=0.03,b_alpha=0.002"
                )));
            };
            let k = st.column((out, base, laws), table, name.trim(), "--design", arg)?;
            if d.iter().any(|(j, _)| *j == k) {
                return Err(Failure::input(format!("error: --design `{arg}`: `{}` is given twice", name.trim())));
            }
            d.push((k, crate::states::override_number("--design", arg, v)?));
        }
        singles.push(d);
    }
    // (Checked: 16 sweeps of 16 values are 2^64 designs, which wraps to 0.)
    let grid: Option<usize> =
        if axes.is_empty() { Some(0) } else { axes.iter().try_fold(1usize, |n, (_, v)| n.checked_mul(v.len())) };
    let total = grid.and_then(|g| g.checked_add(singles.len())).filter(|&t| t <= MAX_DESIGNS);
    let Some(total) = total else {
        let sizes: Vec<String> = axes.iter().map(|(_, v)| v.len().to_string()).collect();
        // (A resource limit, exit code 3, as a run too long for the integrator is.)
        return Err(Failure::limit(format!(
            "error: the grid of --sweep has {} designs (plus {} --design): at most {MAX_DESIGNS} per run; split the sweep",
            grid.map_or_else(
                || format!("{} (more than 2^64)", sizes.join(" x ")),
                |g| if sizes.len() == 1 { g.to_string() } else { format!("{} = {g}", sizes.join(" x ")) }
            ),
            singles.len()
        )));
    };
    let grid = total - singles.len();
    let n = st.names.len();
    let mut rows: Vec<Design> = Vec::with_capacity(total.max(1));
    for g in 0..grid {
        let mut values = vec![None; n];
        let mut rest = g;
        for (k, v) in axes.iter().rev() {
            values[*k] = Some(v[rest % v.len()]);
            rest /= v.len();
        }
        rows.push(Design { values, flag: "--sweep" });
    }
    for d in &singles {
        let mut values = vec![None; n];
        for (k, v) in d {
            values[*k] = Some(*v);
        }
        rows.push(Design { values, flag: "--design" });
    }
    if rows.is_empty() {
        rows.push(Design { values: Vec::new(), flag: "" });
    }
    Ok((st, rows))
}

/// The outcome of one design over the window.
struct Outcome {
    /// Per free coordinate: largest |q|, contacts, fastest contact, largest stop load.
    free: Vec<FreeOutcome>,
    /// Per analysed prescribed coordinate.
    head: Vec<HeadOutcome>,
}

struct FreeOutcome {
    peak: f64,
    contacts: usize,
    fastest: Option<f64>,
    /// The largest stop load at the samples where the coordinate is held (`None`: never held at
    /// a sample in the window, as when each contact is released before the next sample).
    load: Option<f64>,
    /// With a `--control` law on it: the rms of the torque the law applies and the mean power
    /// it gives the joint, `<tau_c q_dot>` (W), over the window.
    control: Option<(f64, f64)>,
}

struct HeadOutcome {
    torque_rms: f64,
    gyro_rms: f64,
    /// The fitted damping: on the coordinate's own rate (one entry), or with `--coupling` on
    /// every analysed coordinate's (one per coordinate of `head`); `None` for a regressor left
    /// out (zero throughout the window, or, with `--coupling`, a combination of others).
    damping: Vec<Option<f64>>,
    /// The fitted apparent inertia, as `damping`, on the accelerations.
    inertia: Vec<Option<f64>>,
    unexplained: Option<f64>,
    power: f64,
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    gyrodyn_replay::metrics::rms(&x.collect::<Vec<f64>>())
}

/// Replays `mo` with `torques` (their free rows compiled in `rows`; the free coordinates
/// integrated into it, driven by `control`), and every torque at every sample (`tau[c][i]`).
fn run(
    mo: &mut Motion,
    free: &[usize],
    (torques, rows, control): (&Torques, &FreeRows, &Control),
    m: &Model,
    file: &str,
    stops: &crate::free::StopArgs,
) -> Result<(FreeRun, Vec<Vec<f64>>), Failure> {
    let fr = if free.is_empty() {
        FreeRun::default()
    } else {
        crate::free::integrate(mo, free, (torques, rows), m, file, stops, control)?
    };
    // (A design's values are named by the caller's `[in the design ...]`.)
    let cause = |_: &gyrodyn_deriver::eval::State| crate::params::NON_FINITE_CAUSE.to_string();
    let tau = crate::replay::sample_torques(mo, torques, m, file, &cause)?;
    Ok((fr, tau))
}

/// Sets spin coordinate `c` of `mo` to a constant `rate` from the first sample.
fn spin_at(mo: &mut Motion, c: usize, rate: f64) {
    let t0 = mo.time[0];
    mo.q[c] = mo.time.iter().map(|t| rate * (t - t0)).collect();
    mo.qd[c] = vec![rate; mo.time.len()];
    mo.qdd[c] = vec![0.0; mo.time.len()];
}

/// `gyrodyn size`: the table, one row per design.
pub fn size(out: &Output, a: &SizeArgs) -> Result<String, Failure> {
    let m = &out.derivation.model;
    let (base, _) = resolve_optional(out, a.params.as_deref())?;
    let table = Table::load(&a.motion)?;
    let file = table.file.clone();
    let free = free_indices(m, &table, &a.free, a.stops.stops)?;
    // The laws are read once here, so that a wrong one fails before anything runs.
    let laws = Control::parse(&a.control, out, &base.values, &free)?;
    let controlled: Vec<bool> = free.iter().map(|&f| laws.drives(f)).collect();
    let spins: Vec<usize> = (0..m.coords.len()).filter(|&c| matches!(m.coords[c].role, CoordRole::Spin(_))).collect();
    if spins.is_empty() {
        return Err(Failure::input(
            "error: the spec has no wheel (no spin coordinate): `gyrodyn size` reports what the spinning wheels add to the head's torque; use `gyrodyn replay` for this layout",
        ));
    }
    if let Some(&f) = free.iter().find(|f| spins.contains(f)) {
        return Err(Failure::input(format!(
            "error: --free `{}`: `gyrodyn size` compares the wheels spinning with them stopped, so a wheel's spin is prescribed (from the file, the spec's nominal rate, or --sweep {}_dot=...)",
            m.coords[f].name, m.coords[f].name
        )));
    }
    let (settings, rows) = designs((out, &base, &laws), a, &table)?;
    let (values, mut notes) = design_values(out, &settings, &rows, &base)?;
    let standin = wheel_stand_ins(m, &table, &spins, &settings, &rows)?;
    notes.extend(rpm_slips(m, &settings, &rows));
    for n in &notes {
        eprintln!("{n}");
    }
    let skipped: Vec<usize> = free.iter().chain(&standin).copied().collect();
    let mut mo = motion_states(&table, out, &a.deriv, &skipped)?;
    for n in laws.notes(out) {
        eprintln!("{n}");
    }
    let motion_notes = std::mem::take(&mut mo.notes);
    print_spin_notes(m, &table, (&motion_notes, &mo.nominal_rate_notes), &spins, &settings, &rows);
    let (from, to, window) = analysis_window(&mo, a, &file, !free.is_empty())?;
    // The prescribed coordinates analysed: every one but the wheels (one held still still
    // carries the wheel's torque, which its motor or the neck must hold).
    let head: Vec<usize> = (0..m.coords.len()).filter(|c| !free.contains(c) && !spins.contains(c)).collect();
    if head.is_empty() {
        return Err(Failure::input(
            "error: every coordinate but the wheels is --free: `gyrodyn size` reports the torque the wheels add to a prescribed coordinate; prescribe one",
        ));
    }
    let duration = mo.time[window[window.len() - 1]] - mo.time[window[0]];
    // The fits' regressors, the same in every design: with --coupling every analysed
    // coordinate's rate and acceleration, for each; without, each coordinate's own.
    let over = |cs: &[usize], x: &[Vec<f64>]| -> Vec<Vec<f64>> {
        cs.iter().map(|&p| window.iter().map(|&i| x[p][i]).collect()).collect()
    };
    let groups: Vec<Vec<usize>> = if a.coupling { vec![head.clone()] } else { head.iter().map(|&p| vec![p]).collect() };
    let fits: Vec<Regressors> = groups
        .iter()
        .map(|cs| {
            let names: Vec<String> = cs.iter().map(|&p| m.coords[p].name.clone()).collect();
            let what = if a.coupling {
                "--coupling".to_string()
            } else {
                format!("the damping and inertia fit of `{}`", names[0])
            };
            let (r, warnings) =
                Regressors::new(&names, (&over(cs, &mo.q), &over(cs, &mo.qd), &over(cs, &mo.qdd)), duration, &what);
            for w in warnings {
                eprintln!("{w}");
            }
            r
        })
        .collect();
    // Warnings of the free integration, each with the designs it came from.
    let mut warnings: Vec<(String, Vec<String>)> = Vec::new();
    let mut outcomes = Vec::with_capacity(rows.len());
    // The torques and the free rows compiled once; each design binds its values.
    let compiled = Torques::new(out, &base);
    let program = FreeProgram::new(out, &free, &compiled);
    for (row, values) in rows.iter().zip(values) {
        // Each design's laws see its own parameter values and gains.
        let gains: Vec<Option<f64>> = (0..laws.gains())
            .map(|g| {
                settings
                    .what
                    .iter()
                    .position(|w| *w == Setting::Gain(g))
                    .and_then(|k| row.values.get(k).copied().flatten())
            })
            .collect();
        let control = laws.with_values(&values, &gains);
        let torques = compiled.with_values(&Resolved { values: values.clone(), groups: base.groups.clone() });
        let free_rows = program.bind(&values, &torques);
        let mut spun = mo.clone();
        for (k, v) in row.values.iter().enumerate() {
            if let (Some(v), Setting::SpinRate(c)) = (v, &settings.what[k]) {
                spin_at(&mut spun, *c, *v);
            }
        }
        let mut stopped = spun.clone();
        for &c in &spins {
            spin_at(&mut stopped, c, 0.0);
        }
        let d = describe(&settings, row);
        let in_design = |which: &str| {
            let d = &d;
            let flag = row.flag;
            let which = which.to_string();
            move |e: Failure| {
                let of = if flag.is_empty() { String::new() } else { format!(" ({flag})") };
                Failure { code: e.code, message: format!("{} [in the design {d}{of}, the wheels {which}]", e.message) }
            }
        };
        let law = (&torques, &free_rows, &control);
        let (mut fr, tau) = run(&mut spun, &free, law, m, &file, &a.stops).map_err(in_design("spinning"))?;
        let (fr_stopped, tau_stopped) =
            run(&mut stopped, &free, law, m, &file, &a.stops).map_err(in_design("stopped"))?;
        let stopped_notes = fr_stopped.notes.into_iter().map(|n| format!("{n} [the wheels stopped]"));
        for n in std::mem::take(&mut fr.notes).into_iter().chain(stopped_notes).filter(|n| n.starts_with("warning")) {
            match warnings.iter_mut().find(|(w, _)| *w == n) {
                Some((_, ds)) => ds.push(d.clone()),
                None => warnings.push((n, vec![d.clone()])),
            }
        }
        let free_out = (0..free.len())
            .map(|j| free_outcome(&fr, (j, free[j]), controlled[j], &spun, &tau, &window, (from, to)))
            .collect();
        let head_out = head
            .iter()
            .enumerate()
            .map(|(k, &p)| head_outcome(p, &spun, (&tau, &tau_stopped), &window, &fits[if a.coupling { 0 } else { k }]))
            .collect();
        outcomes.push(Outcome { free: free_out, head: head_out });
    }
    for (w, ds) in &warnings {
        if rows.len() == 1 {
            eprintln!("{w}");
        } else if ds.len() == rows.len() {
            eprintln!("{w} (every design)");
        } else {
            eprintln!("{w} (design{} {})", if ds.len() == 1 { "" } else { "s" }, ds.join("; "));
        }
    }
    let report = Report {
        out,
        settings: &settings,
        rows: &rows,
        free: &free,
        controlled: &controlled,
        head: &head,
        stops: a.stops.stops,
        coupling: a.coupling,
    };
    Ok(match a.format {
        SizeFormat::Csv => report.csv(&outcomes),
        SizeFormat::Markdown => report.markdown(&outcomes),
    })
}

/// Every design's parameter values, checked as `--set` checks them (before any run), and the
/// notes and warnings of those checks, each once.
fn design_values(
    out: &Output,
    settings: &Settings,
    rows: &[Design],
    base: &Resolved,
) -> Result<(Vec<Vec<f64>>, Vec<String>), Failure> {
    let mut notes: Vec<String> = Vec::new();
    let mut values = Vec::with_capacity(rows.len());
    for row in rows {
        let set: Vec<String> = row
            .values
            .iter()
            .enumerate()
            .filter_map(|(k, v)| match (v, &settings.what[k]) {
                (Some(v), Setting::Param(_)) => Some(format!("{}={}", settings.names[k], crate::numbers::cell(*v))),
                _ => None,
            })
            .collect();
        let (v, n) = crate::states::overrides(out, base.values.clone(), &base.groups, &set, row.flag)?;
        for n in n {
            if !notes.contains(&n) {
                notes.push(n);
            }
        }
        values.push(v);
    }
    Ok((values, notes))
}

/// The wheels with no column in the motion file and no nominal speed, which run at the designs'
/// rates; an error when a design does not set one.
fn wheel_stand_ins(
    m: &Model,
    table: &Table,
    spins: &[usize],
    settings: &Settings,
    rows: &[Design],
) -> Result<Vec<usize>, Failure> {
    let mut standin = Vec::new();
    for &c in spins {
        let n = &m.coords[c].name;
        let in_file = [n.clone(), format!("{n}_dot")].iter().any(|col| table.index(col).is_some());
        if in_file || m.coords[c].nominal_rate.is_some() {
            continue;
        }
        match settings.sets_everywhere(rows, c) {
            Some(true) => standin.push(c),
            Some(false) => {
                let k = settings.what.iter().position(|w| *w == Setting::SpinRate(c)).unwrap_or(0);
                let row = rows.iter().find(|r| r.values[k].is_none()).map_or(String::new(), |r| describe(settings, r));
                return Err(Failure::input(format!(
                    "error: the design {row} does not set `{n}_dot`, and neither {} (no `{n}` or `{n}_dot` column) nor the spec (no `speed`) gives the wheel's rate: set it in every --design",
                    table.file
                )));
            }
            None => {}
        }
    }
    Ok(standin)
}

/// Warnings for spin rates more than 5 times the spec's speed: the rpm a spec gives its speed
/// in, typed as a rate (rad/s).
fn rpm_slips(m: &Model, settings: &Settings, rows: &[Design]) -> Vec<String> {
    let mut notes = Vec::new();
    for (k, w) in settings.what.iter().enumerate() {
        let Setting::SpinRate(c) = *w else { continue };
        let Some(nominal) = m.coords[c].nominal_rate.filter(|r| *r != 0.0) else { continue };
        for r in rows {
            if let Some(v) = r.values[k].filter(|v| v.abs() > 5.0 * nominal.abs()) {
                notes.push(format!(
                    "warning: {} `{}={}` is {} times the spec's speed {} rad/s: spin rates are rad/s ({} rpm would be {} rad/s)",
                    r.flag,
                    settings.names[k],
                    plain(v),
                    sig4(v / nominal),
                    sig4(nominal),
                    plain(v),
                    sig4(v * std::f64::consts::PI / 30.0)
                ));
            }
        }
    }
    notes
}

/// Prints the motion's notes (but "runs at the spec's nominal rate" for a wheel every design
/// runs at its own rate), and a note for each spin rate the designs set over the file's.
fn print_spin_notes(
    m: &Model,
    table: &Table,
    (motion_notes, nominal): (&[String], &[(usize, usize)]),
    spins: &[usize],
    settings: &Settings,
    rows: &[Design],
) {
    // A wheel every design sets the rate of does not run at its nominal rate: no note of it.
    let replaced = |k: usize| {
        nominal.iter().any(|&(c, at)| at == k && spins.contains(&c) && settings.sets_everywhere(rows, c) == Some(true))
    };
    for (k, n) in motion_notes.iter().enumerate() {
        if !replaced(k) {
            eprintln!("{n}");
        }
    }
    for (k, w) in settings.what.iter().enumerate() {
        let Setting::SpinRate(c) = *w else { continue };
        let n = &m.coords[c].name;
        let Some(col) = [n.clone(), format!("{n}_dot")].into_iter().find(|col| table.index(col).is_some()) else {
            continue;
        };
        let which = if settings.sets_everywhere(rows, c) == Some(true) {
            "the wheel runs at each design's constant rate".to_string()
        } else {
            "the designs that set it run the wheel at that constant rate, the others as the file gives".to_string()
        };
        eprintln!("note: {}: `{}` replaces the file's `{col}`: {which}", table.file, settings.names[k]);
    }
}

/// The analysed window `--from`..`--to` (the whole motion by default): its ends and its
/// samples, checked (inside the motion, at least 3 samples); warnings when it holds the
/// smoother's start-up, and a note on the free coordinates' start transient.
fn analysis_window(mo: &Motion, a: &SizeArgs, file: &str, has_free: bool) -> Result<(f64, f64, Vec<usize>), Failure> {
    let (t0, t1) = (mo.time[0], mo.time[mo.time.len() - 1]);
    let (from, to) = (a.from.unwrap_or(t0), a.to.unwrap_or(t1));
    for (flag, v) in [("--from", from), ("--to", to)] {
        if !v.is_finite() || v < t0 - 1e-9 || v > t1 + 1e-9 {
            return Err(Failure::input(format!(
                "error: {flag} {}: outside the motion, which runs from {} to {} s ({file})",
                plain(v),
                plain(t0),
                plain(t1)
            )));
        }
    }
    let window: Vec<usize> =
        (0..mo.time.len()).filter(|&i| mo.time[i] >= from - 1e-9 && mo.time[i] <= to + 1e-9).collect();
    if from >= to || window.len() < 3 {
        let what = if a.from.is_none() && a.to.is_none() {
            format!("{file} holds {} sample(s)", window.len())
        } else {
            format!("--from {} --to {}: the window holds {} sample(s) of {file}", plain(from), plain(to), window.len())
        };
        return Err(Failure::input(format!("error: {what}; the analysis needs at least 3 (and --from before --to)")));
    }
    let edge = a.deriv.edge_s(crate::replay::sample_dt(&mo.time));
    if edge > 0.0 && t1 - t0 <= 2.0 * edge {
        eprintln!(
            "warning: {file}: the smoother's start-up at the file's ends ({} s at each) covers the whole motion ({} s): every torque carries it; record longer, or use a higher --cutoff (its start-up is 4 / cutoff s up to --order 6, longer above) or a shorter Savitzky-Golay --window",
            fixed(edge, 3),
            fixed(t1 - t0, 3)
        );
    } else if edge > 0.0 && (from < t0 + edge - 1e-9 || to > t1 - edge + 1e-9) {
        eprintln!(
            "warning: the window {}..{} s includes the smoother's start-up at the file's ends (the first and last {} s): give --from and --to inside {}..{} s, or motion with its derivatives (--derivatives none)",
            plain(from),
            plain(to),
            fixed(edge, 3),
            fixed(t0 + edge, 3),
            fixed(t1 - edge, 3)
        );
    }
    if has_free && a.from.is_none() {
        eprintln!(
            "note: the free coordinates start at rest, so their first swing carries a start transient; to judge the steady swing, start the window later (--from)"
        );
    }
    Ok((from, to, window))
}

/// A free coordinate's outcome over the window: its largest swing and, with stops, its
/// contacts in the window (`from`, `to`), the fastest, and the largest load while held; when
/// `controlled`, its law's torque rms and power.
fn free_outcome(
    fr: &FreeRun,
    (j, f): (usize, usize),
    controlled: bool,
    spun: &Motion,
    tau: &[Vec<f64>],
    window: &[usize],
    (from, to): (f64, f64),
) -> FreeOutcome {
    let peak = window.iter().map(|&i| spun.q[f][i].abs()).fold(0.0, f64::max);
    let applied = |i: usize| fr.applied.get(j).map_or(0.0, |a| a[i]);
    let (contacts, fastest, load) = if fr.held.is_empty() {
        (0, None, None)
    } else {
        let cs: Vec<_> = fr.contacts[j].iter().filter(|c| c.time >= from - 1e-9 && c.time <= to + 1e-9).collect();
        let fastest = cs.iter().map(|c| c.speed).reduce(f64::max);
        // The joint's torque while held is the stop's load plus what a control law applies.
        let load = window.iter().filter(|&&i| fr.held[j][i]).map(|&i| (tau[f][i] - applied(i)).abs()).reduce(f64::max);
        (cs.len(), fastest, load)
    };
    let control = controlled.then(|| {
        let power = window.iter().map(|&i| applied(i) * spun.qd[f][i]).sum::<f64>() / window.len().max(1) as f64;
        (rms(window.iter().map(|&i| applied(i))), power)
    });
    FreeOutcome { peak, contacts, fastest, load, control }
}

/// Prescribed coordinate `p`'s outcome over the window: its torque, the wheels' part of it
/// (`tau - tau_stopped`), that part's damping/inertia fit on the regressors of `fit` (`p`'s own
/// rate and acceleration, or with `--coupling` every analysed coordinate's) and the mean power it
/// takes.
fn head_outcome(
    p: usize,
    spun: &Motion,
    (tau, tau_stopped): (&[Vec<f64>], &[Vec<f64>]),
    window: &[usize],
    fit: &Regressors,
) -> HeadOutcome {
    let mut g: Vec<f64> = window.iter().map(|&i| tau[p][i] - tau_stopped[p][i]).collect();
    // A difference at rounding level is no gyroscopic torque (one about the gimbal's own axis,
    // say): zero, not 1e-17 N m with a fit to its noise.
    let torque_rms = rms(window.iter().map(|&i| tau[p][i]));
    let scale = torque_rms.max(rms(window.iter().map(|&i| tau_stopped[p][i])));
    if rms(g.iter().copied()) <= ROUNDING * scale {
        g.iter_mut().for_each(|x| *x = 0.0);
    }
    let f = fit.fit(&g);
    // A coefficient, or a residual, whose share of the torque is at rounding level is zero, as
    // the gyroscopic torque itself is (not 1e-19 kg m^2 fitted to rounding).
    let floor = ROUNDING * scale;
    let gyro_rms = rms(g.iter().copied());
    let (rates, accelerations) = fit.rms();
    let clean = |c: Vec<Option<f64>>, x: &[f64]| -> Vec<Option<f64>> {
        c.into_iter().zip(x).map(|(c, x)| c.map(|c| if c.abs() * x <= floor { 0.0 } else { c })).collect()
    };
    let qd: Vec<f64> = window.iter().map(|&i| spun.qd[p][i]).collect();
    HeadOutcome {
        torque_rms,
        gyro_rms,
        damping: clean(f.damping, rates),
        inertia: clean(f.inertia, accelerations),
        unexplained: f.unexplained.map(|u| if u.sqrt() * gyro_rms <= floor { 0.0 } else { u }),
        power: g.iter().zip(&qd).map(|(g, v)| g * v).sum::<f64>() / g.len() as f64,
    }
}

/// A design as `name=value, ...` for messages.
fn describe(st: &Settings, row: &Design) -> String {
    let parts: Vec<String> = row
        .values
        .iter()
        .enumerate()
        .filter_map(|(k, v)| v.map(|v| format!("{}={}", st.names[k], crate::numbers::cell(v))))
        .collect();
    if parts.is_empty() { "the base values".into() } else { parts.join(", ") }
}

/// A setting's value in `row`, or its base value (`None`: the motion file's spin).
fn value(st: &Settings, row: &Design, k: usize) -> Option<f64> {
    row.values.get(k).copied().flatten().or(st.base[k])
}

/// Whether the free coordinate `f` gets the stop columns.
fn has_stops(m: &Model, f: usize, stops: bool) -> bool {
    stops && m.coords[f].limits.is_some()
}

/// A CSV cell: the shortest text that reads back as the same number, in exponent form outside
/// 1e-3..1e6.
fn number_cell(x: f64) -> String {
    // (`-0` is 0: a product with a zero, not a sign worth printing.)
    if x == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// What the output tables are made of: the designs, the free coordinates and the analysed
/// prescribed ones.
struct Report<'a> {
    out: &'a Output,
    settings: &'a Settings,
    rows: &'a [Design],
    free: &'a [usize],
    /// Per free coordinate: driven by a `--control` law.
    controlled: &'a [bool],
    head: &'a [usize],
    stops: bool,
    /// `--coupling`: the fits are matrices, an entry per pair of analysed coordinates.
    coupling: bool,
}

impl Report<'_> {
    /// The CSV table: SI values at full precision, empty cells where there is nothing.
    fn csv(&self, outcomes: &[Outcome]) -> String {
        let Report { out, settings: st, rows, free, controlled, head, stops, coupling } = *self;
        let m = &out.derivation.model;
        let mut cols: Vec<String> = st.names.clone();
        for (j, &f) in free.iter().enumerate() {
            let n = &m.coords[f].name;
            cols.push(format!("peak_{n}"));
            if has_stops(m, f, stops) {
                cols.extend([
                    format!("contacts_{n}"),
                    format!("fastest_contact_{n}"),
                    format!("largest_stop_load_{n}"),
                ]);
            }
            if controlled[j] {
                cols.extend([format!("control_rms_{n}"), format!("control_power_{n}")]);
            }
        }
        for &p in head {
            let n = &m.coords[p].name;
            cols.extend(["torque_rms", "gyro_rms"].map(|c| format!("{c}_{n}")));
            for c in ["damping", "inertia"] {
                if coupling {
                    cols.extend(head.iter().map(|&j| format!("{c}_{n}_from_{}", m.coords[j].name)));
                } else {
                    cols.push(format!("{c}_{n}"));
                }
            }
            cols.extend(["unexplained", "power"].map(|c| format!("{c}_{n}")));
        }
        let mut s = cols.join(",") + "\n";
        let opt = |v: Option<f64>| v.map_or(String::new(), number_cell);
        for (row, o) in rows.iter().zip(outcomes) {
            let mut cells: Vec<String> = (0..st.names.len()).map(|k| opt(value(st, row, k))).collect();
            for (fo, &f) in o.free.iter().zip(free) {
                cells.push(number_cell(fo.peak));
                if has_stops(m, f, stops) {
                    cells.extend([fo.contacts.to_string(), opt(fo.fastest), opt(fo.load)]);
                }
                if let Some((r, p)) = fo.control {
                    cells.extend([number_cell(r), number_cell(p)]);
                }
            }
            for h in &o.head {
                cells.extend([number_cell(h.torque_rms), number_cell(h.gyro_rms)]);
                cells.extend(h.damping.iter().chain(&h.inertia).map(|v| opt(*v)));
                cells.extend([opt(h.unexplained), number_cell(h.power)]);
            }
            let _ = writeln!(s, "{}", cells.join(","));
        }
        s
    }

    /// The Markdown table: units in the headers, 4 significant digits.
    fn markdown(&self, outcomes: &[Outcome]) -> String {
        let Report { out, settings: st, rows, free, controlled, head, stops, coupling } = *self;
        let m = &out.derivation.model;
        let units = |c: usize| -> [&str; 5] {
            // position, rate, force, damping, inertia
            if m.coords[c].is_revolute() {
                ["deg", "rad/s", "N m", "N m s/rad", "kg m^2"]
            } else {
                ["m", "m/s", "N", "N s/m", "kg"]
            }
        };
        let mut cols: Vec<String> = Vec::new();
        for (k, name) in st.names.iter().enumerate() {
            let unit = match st.what[k] {
                Setting::Param(i) => gyrodyn_deriver::report::si_unit(m, i),
                Setting::SpinRate(c) => units(c)[1].to_string(),
                Setting::Gain(_) => "SI".to_string(),
            };
            cols.push(format!("{name} ({unit})"));
        }
        for (j, &f) in free.iter().enumerate() {
            let (n, u) = (&m.coords[f].name, units(f));
            cols.push(format!("{n}: peak ({})", u[0]));
            if has_stops(m, f, stops) {
                cols.extend([
                    format!("{n}: stop contacts"),
                    format!("{n}: fastest contact ({})", u[1]),
                    format!("{n}: largest stop load ({})", u[2]),
                ]);
            }
            if controlled[j] {
                cols.extend([format!("{n}: control tau rms ({})", u[2]), format!("{n}: control power given (W)")]);
            }
        }
        for &p in head {
            let (n, u) = (&m.coords[p].name, units(p));
            cols.extend([format!("{n}: tau rms ({})", u[2]), format!("{n}: gyroscopic tau rms ({})", u[2])]);
            if !coupling {
                cols.extend([format!("{n}: damping c ({})", u[3]), format!("{n}: apparent inertia J ({})", u[4])]);
            }
            cols.extend([format!("{n}: unexplained"), format!("{n}: power taken (W)")]);
        }
        let mut s = format!("| {} |\n|{}\n", cols.join(" | "), "---|".repeat(cols.len()));
        let opt = |v: Option<f64>| v.map_or("—".to_string(), sig4);
        for (row, o) in rows.iter().zip(outcomes) {
            let mut cells: Vec<String> = (0..st.names.len())
                .map(|k| value(st, row, k).map_or("file".to_string(), crate::numbers::cell))
                .collect();
            for (fo, &f) in o.free.iter().zip(free) {
                cells.push(if m.coords[f].is_revolute() {
                    format!("{:.1}", fo.peak.to_degrees())
                } else {
                    sig4(fo.peak)
                });
                if has_stops(m, f, stops) {
                    cells.extend([
                        fo.contacts.to_string(),
                        opt(fo.fastest),
                        match fo.load {
                            None if fo.contacts > 0 => "between samples".to_string(),
                            l => opt(l),
                        },
                    ]);
                }
                if let Some((r, p)) = fo.control {
                    cells.extend([sig4(r), sig4(p)]);
                }
            }
            for h in &o.head {
                cells.extend([sig4(h.torque_rms), sig4(h.gyro_rms)]);
                if !coupling {
                    cells.extend(h.damping.iter().chain(&h.inertia).map(|v| opt(*v)));
                }
                cells.extend([
                    h.unexplained.map_or("—".to_string(), |u| format!("{} %", significant(100.0 * u, 3))),
                    sig4(h.power),
                ]);
            }
            let _ = writeln!(s, "| {} |", cells.join(" | "));
        }
        if coupling {
            for (row, o) in rows.iter().zip(outcomes) {
                s.push_str(&self.matrices(row, o));
            }
        }
        s
    }

    /// `--coupling`'s Markdown for one design: the damping and apparent-inertia matrices, a row
    /// per torque and a column per rate (acceleration), units in the headers (an entry's unit is
    /// its row's over its column's).
    fn matrices(&self, row: &Design, o: &Outcome) -> String {
        let m = &self.out.derivation.model;
        let revolute = |c: usize| m.coords[c].is_revolute();
        let mut s = format!(
            "\nThe wheels' damping and apparent inertia, design {} (an entry's unit is its row's over its column's):\n",
            describe(self.settings, row)
        );
        for (what, suffix, rate_units, inertia) in
            [("damping C", "dot", ["rad/s", "m/s"], false), ("apparent inertia J", "ddot", ["rad/s^2", "m/s^2"], true)]
        {
            let cols: Vec<String> = self
                .head
                .iter()
                .map(|&j| format!("{}_{suffix} ({})", m.coords[j].name, rate_units[usize::from(!revolute(j))]))
                .collect();
            let _ = writeln!(s, "\n| {what} | {} |\n|{}", cols.join(" | "), "---|".repeat(cols.len() + 1));
            for (h, &p) in o.head.iter().zip(self.head) {
                let entries = if inertia { &h.inertia } else { &h.damping };
                let cells: Vec<String> = entries.iter().map(|v| v.map_or("—".to_string(), sig4)).collect();
                let unit = if revolute(p) { "N m" } else { "N" };
                let _ = writeln!(s, "| tau_{} ({unit}) | {} |", m.coords[p].name, cells.join(" | "));
            }
        }
        s
    }
}
