//! `gyrodyn replay`: measured motion through the equations — the torques at every sample of a
//! motion file, with `--free` coordinates integrated — and the reading of motion files into
//! states (smoothing, derivatives, rate checks) that `size` and `identify` share (documented in
//! `docs/validation.md`).

use crate::Failure;
use crate::compare::MAX_GAP_STEPS;
use crate::numbers::{fixed, plain, sig4};
use crate::params::{Torques, resolve_optional};
use crate::table::Table;
use clap::{Args, ValueEnum};
use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::State;
use gyrodyn_replay::pipeline::FilterSpec;
use gyrodyn_replay::series::{CubicSpline, grid_fits, linear_at};
use gyrodyn_replay::signal::{derivative, savgol_filter};
use std::fmt::Write as _;
use std::path::Path;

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
pub(crate) fn warn_coarse_stamps(table: &Table) {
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

/// Refuses a motion table that lacks a column the states need: a coordinate neither free nor a
/// wheel at its nominal speed (nor given by its rate alone, where its position does not enter the
/// torques), and with `--derivatives none` each given coordinate's `_dot` and `_ddot`. The message
/// lists what the file needs and what may be left out.
fn check_columns(table: &Table, out: &Output, a: &DerivArgs, free: &[usize]) -> Result<(), Failure> {
    let m = &out.derivation.model;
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
    Ok(())
}

/// Warnings on rate columns the table seems to mean but does not name as read (a unit in the
/// header, `phi_dot (rad/s)`, or a typo, `phi_dott`): those rates are derived from the positions
/// instead. None with `--derivatives none`, where every rate column is required.
fn misspelled_rate_warnings(table: &Table, out: &Output, a: &DerivArgs) -> Vec<String> {
    let (m, file) = (&out.derivation.model, &table.file);
    // A rate column the file seems to mean but misspells (`phi_dott`) is not read, and the rate
    // is derived instead: said, since other columns are ignored on purpose.
    let mut notes = Vec::new();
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
    notes
}

/// Builds the states of `out`'s coordinates from a motion table; the coordinates `free` (indices,
/// absent from the table) are left at rest for [`crate::free::integrate`] to fill.
pub fn motion_states(table: &Table, out: &Output, a: &DerivArgs, free: &[usize]) -> Result<Motion, Failure> {
    let m = &out.derivation.model;
    let t = &table.time;
    let n = t.len();
    let file = &table.file;
    check_columns(table, out, a, free)?;
    let mut notes = misspelled_rate_warnings(table, out, a);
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
