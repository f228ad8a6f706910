//! The recommended replay pipeline for the thesis rig: from one experiment's raw files to the
//! head and cage angles and their derivatives on the torque's time base, the regressors of the
//! neck-torque equation, the least-squares fit of the constant groups, and leave-one-experiment-out
//! validation.
//!
//! Every constant lives in [`PipelineConfig`]; nothing is tuned per experiment. The steps (see the
//! crate documentation for the reasons behind each constant):
//!
//! 1. Aurora dropouts (|v| > 1e20) are replaced by linear interpolation per channel and counted.
//! 2. phi: sensor1's coil axis about the board axis (fitted per recording from the data, see
//!    [`crate::kinematics`]), zero = its mean over the first `static_window_s` seconds (of the
//!    static start, or the last of the trailing period when there is no static start); zero-phase
//!    Butterworth (`phi_filter`); derivatives by central differences of the filtered angle.
//! 3. Sensor1's translational acceleration in the head frame (tangential and radial to the board
//!    axis): positions zero-phase filtered (`position_filter`), differentiated twice, projected on
//!    the head-fixed directions `R(n, phi) e_t`, `R(n, phi) e_r`.
//! 4. Cage roll relative to the skull: sensor2's coil axis about the board axis (`cage_filter`)
//!    minus phi, and its delayed share (the roll's first-order lag with time constant
//!    `cage_roll_lag_s`, minus the roll); alpha about the head's lateral axis (recorded with its
//!    observability). Without sensor2 these are zero, and the stand-ins [`CAGE_STAND_INS`]
//!    (functions of phi alone) model the cage's lean instead.
//! 5. Time base: the 40 Hz signals are evaluated at the 62.5 Hz torque sample times shifted by the
//!    lag, with not-a-knot cubic splines; the measured torque is never resampled.
//! 6. Lag: `a(t) ~ b(t - lag)` by cross-correlation within `±max_lag_s` of the `lag_filter`ed
//!    torque with `sin(phi)`, refined (`lag_refinements` times) against the model's own prediction.
//! 7. Groups: ordinary least squares over sets A and B of the training experiments, one nuisance
//!    intercept per experiment (each recording was zeroed at a different moment).
//! 8. Offset of a new experiment: mean of (measured - predicted) over its samples outside the two
//!    motion sets (the static start and the trailing period), using the fitted groups.

use nalgebra::{DMatrix, Vector3};

use crate::align::{Lag, Offset, estimate_lag, offset_of};
use crate::error::{Error, Result, check_len};
use crate::fit::{LsFit, least_squares};
use crate::kinematics::{
    AxisFit, CircleFit, angle_about_axis, fit_circle_about_axis, fit_rotation_axis, mean_vector, observability,
    relative_angle, rotate_about, sensor_axis,
};
use crate::metrics::{max_abs_error, nrmse, range_of, rmse};
use crate::rig::{Experiment, MotionSet};
use crate::series::{CubicSpline, fill_dropouts, grid_fits, linear_at};
use crate::signal::{Sos, butter_lowpass, derivative, first_order_lag};

/// A zero-phase Butterworth low-pass: order and cutoff.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSpec {
    /// Filter order (the forward–backward pass doubles it in effect).
    pub order: usize,
    /// -3 dB cutoff of one pass (Hz); the zero-phase result is -6 dB there.
    pub cutoff_hz: f64,
}

impl FilterSpec {
    /// Designs the filter for a sample rate.
    pub fn design(&self, fs: f64) -> Result<Sos> {
        butter_lowpass(self.order, self.cutoff_hz, fs)
    }

    /// [`FilterSpec::design`] with errors (a cutoff outside the band, or so low that the sections
    /// lose their precision) naming the setting (`name`, e.g. "the derivative filter (--order, --cutoff)"),
    /// its order and cutoff, and the sample rate.
    pub fn design_checked(&self, name: &str, fs: f64) -> Result<Sos> {
        self.design(fs).map_err(|e| Error::InvalidArgument(format!("{name} {}", self.described(fs, &e))))
    }

    /// [`FilterSpec::design_checked`] for the [`PipelineConfig`] field `setting`: the error is an
    /// [`Error::Setting`] naming it.
    pub fn design_setting(&self, setting: &str, fs: f64) -> Result<Sos> {
        self.design(fs).map_err(|e| Error::Setting { name: setting.to_string(), message: self.described(fs, &e) })
    }

    /// A design error with this filter's order and cutoff and the sample rate.
    fn described(&self, fs: f64, e: &Error) -> String {
        format!(
            "(order {}, cutoff {} Hz) at {} Hz sampling: {e}",
            self.order,
            crate::signal::short_number(self.cutoff_hz),
            crate::signal::short_number(fs)
        )
    }
}

/// Every constant of the pipeline. [`PipelineConfig::default`] is the recommended setting.
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineConfig {
    /// Length of the static window at the start of the recording (s): the zero of phi and of
    /// the cage angles. The protocol keeps the board level on books for several seconds; a
    /// shorter static start (`-init`) is used whole, down to [`MIN_STATIC_START_S`], and without
    /// one the window is the end of the trailing static period (`-lag`).
    pub static_window_s: f64,
    /// Filter for phi (before differentiation).
    pub phi_filter: FilterSpec,
    /// Filter for sensor1's position (before differentiating twice). The default matches
    /// `phi_filter`: the displacement is a second reading of the tilt, and equal filters keep the
    /// two readings from disagreeing at the band edge.
    pub position_filter: FilterSpec,
    /// Filter for the cage angles (sensor2).
    pub cage_filter: FilterSpec,
    /// Time constant (s) of the cage roll's delayed share ([`Kinematics::cage_roll_lag`]):
    /// chosen by nested cross-validation (every fold picks 1 s from 0.3, 1, 2, 3 and 5 s). The
    /// stand-ins for the cage without sensor2 ([`Kinematics::tilt_lag`],
    /// [`Kinematics::tilt_abs_lag`]) use the same time constant.
    pub cage_roll_lag_s: f64,
    /// Filter applied to torque and prediction for the lag search.
    pub lag_filter: FilterSpec,
    /// Filter of the `nrmse_2hz` metric (applied to both prediction and measurement).
    pub eval_filter: FilterSpec,
    /// Lag search window (s), symmetric. When the first search's maximum sits on its edge or
    /// correlates poorly, a search [`LAG_WIDENING`] times as wide is tried
    /// ([`Replay::lag_window_s`]), and then a coarse search confirmed within this window about
    /// its result ([`Replay::lag_center`]).
    pub max_lag_s: f64,
    /// How many times the lag is re-estimated against the model's prediction.
    pub lag_refinements: usize,
    /// Sign hint for the board axis in the tracker frame (the axis is signed so `axis . hint > 0`,
    /// and phi is right-handed about it). The default, tracker `-y`, gives phi the engine's sign:
    /// the measured `-Mx` then carries gravity as `-a3 sin(phi)` with `a3 > 0` (COM above the
    /// sensor), as in `tau_phi`. A rig constant (where the field generator stands), not a
    /// per-experiment one.
    pub axis_hint: [f64; 3],
    /// Wheel spin rate (rad/s) used by the gyroscopic regressor: 12 V x 950 rpm/V.
    pub spin_rate: f64,
}

impl Default for PipelineConfig {
    fn default() -> Self {
        PipelineConfig {
            static_window_s: 1.0,
            phi_filter: FilterSpec { order: 6, cutoff_hz: 4.0 },
            position_filter: FilterSpec { order: 6, cutoff_hz: 4.0 },
            cage_filter: FilterSpec { order: 6, cutoff_hz: 3.0 },
            cage_roll_lag_s: 1.0,
            lag_filter: FilterSpec { order: 6, cutoff_hz: 2.0 },
            eval_filter: FilterSpec { order: 6, cutoff_hz: 2.0 },
            max_lag_s: 1.0,
            lag_refinements: 1,
            axis_hint: [0.0, -1.0, 0.0],
            spin_rate: 12.0 * 950.0 * std::f64::consts::TAU / 60.0,
        }
    }
}

/// Joint angles and related signals at the tracker's (uniform) sample times. Angles in rad,
/// accelerations in m/s^2.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// Sample times (s, tracker clock).
    pub time: Vec<f64>,
    /// Sample rate (Hz).
    pub fs: f64,
    /// Head angle (lateral flexion, board rotation), filtered.
    pub phi: Vec<f64>,
    /// First derivative of `phi`.
    pub phi_dot: Vec<f64>,
    /// Second derivative of `phi`.
    pub phi_ddot: Vec<f64>,
    /// Sensor1's translational acceleration, head-fixed tangential component.
    pub accel_tangential: Vec<f64>,
    /// Sensor1's translational acceleration, head-fixed radial component (away from the axis).
    pub accel_radial: Vec<f64>,
    /// Sensor1's displacement (m) from its rest position along the rest tangential direction
    /// (horizontal when the rig rests level), filtered like the accelerations.
    pub disp_tangential: Vec<f64>,
    /// Sensor1's displacement (m) from its rest position along the rest radial direction.
    pub disp_radial: Vec<f64>,
    /// Cage roll relative to the skull about the board axis.
    pub cage_roll: Vec<f64>,
    /// The cage roll's causal first-order lag (time constant `cage_roll_lag_s`) minus the roll
    /// itself: zero while the cage holds still, it carries the part of the cage's lean that acts
    /// on the sensor only after a delay ([`crate::signal::first_order_lag`]).
    pub cage_roll_lag: Vec<f64>,
    /// Stand-in for the cage's lean when sensor2 is missing: `phi`'s first-order lag (time
    /// constant `cage_roll_lag_s`) minus `phi`. The cage leans on its strap as the skull tilts,
    /// partly at once (which the gravity columns in `phi` absorb) and partly after a delay.
    pub tilt_lag: Vec<f64>,
    /// Stand-in for the cage's lean when sensor2 is missing: `|phi|`. On this rig the cage leans
    /// further one way than the other (in exp1 it follows the skull's tilt almost one to one to
    /// one side and by a fifth to the other), a different stiffness each way.
    pub tilt_abs: Vec<f64>,
    /// Stand-in for the cage's lean when sensor2 is missing: the first-order lag of `|phi|`
    /// minus `|phi|` (the one-sided lean's delayed share).
    pub tilt_abs_lag: Vec<f64>,
    /// Cage precession about the head's lateral axis (see `alpha_observability`).
    pub alpha: Vec<f64>,
    /// Derivative of `alpha`.
    pub alpha_dot: Vec<f64>,
    /// The fitted board axis.
    pub axis: AxisFit,
    /// Sensor1's circle about the axis (the position check of phi).
    pub circle: CircleFit,
    /// The head-fixed lateral (gimbal) axis used for alpha.
    pub gimbal_axis: Vector3<f64>,
    /// `|u2 x g|` in the static window: how strongly a rotation about the gimbal axis shows in
    /// sensor2's coil axis (1 = fully, 0 = not at all).
    pub alpha_observability: f64,
    /// Dropped rows per sensor `(sensor1, sensor2)` over the whole recording (interpolated).
    pub dropouts: (usize, usize),
    /// What the caller should tell the user about this recording (e.g. a long sensor1 gap).
    pub warnings: Vec<String>,
    /// The tracker times whose signals are free of the filters' start-up at the recording's
    /// ends (the longest [`crate::signal::startup_s`] of the tracker's filters in from each end,
    /// 4 periods of the lowest cutoff up to order 6): motion-set samples outside are not scored
    /// or fitted.
    pub settled: (f64, f64),

    /// False when sensor2 never reported a valid sample, or was lost for more than
    /// [`MAX_SENSOR2_LOST_SHARE`] of a motion set's rows; the cage signals are then zero.
    pub sensor2_available: bool,
}

fn vec3(a: &[f64], b: &[f64], c: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(a[i], b[i], c[i])
}

/// Fewest tracker rows a motion set may have (0.5 s at 40 Hz): fewer give no meaningful metric.
pub const MIN_SET_ROWS: usize = 20;

/// A run of rows missing from the force recording.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ForceGap {
    /// The recorded row before it (index into the experiment's `force`).
    row: usize,
    /// How many rows are missing.
    missing: usize,
    /// The recorded samples' times around it (s).
    from: f64,
    to: f64,
}

/// The measured torque on an even time base ([`fill_force_gaps`]).
struct FilledTorque {
    time: Vec<f64>,
    torque: Vec<f64>,
    /// False where a sample was filled in.
    measured: Vec<bool>,
    gaps: Vec<ForceGap>,
}

/// Most rows a single gap of the force recording may miss (about 4.4 h at 62.5 Hz); a longer
/// one is refused rather than filled.
const MAX_FORCE_GAP_ROWS: usize = 1_000_000;

/// The measured torque on an even time base: where rows are missing from the force recording (a
/// step of `k` of its intervals `dt`, `k >= 2`, counted as [`crate::series::sample_interval`]
/// counts them), the `k - 1` samples are filled in on a straight line between the two recorded
/// ones and marked as not measured. Left out of every fit, offset and metric
/// ([`Replay::measured`]), they only keep the filters' samples evenly spaced: run across a gap as
/// if it were not there, a filter had shifted everything after it (ten rows missing from one
/// exp5 file had put its set B at 4.5 % and moved its lag by 47 ms, without a word: helper-60).
/// A recording without gaps is returned as it is.
fn fill_force_gaps(exp: &Experiment, dt: f64) -> Result<FilledTorque> {
    let time = &exp.force.time;
    let torque = exp.force.lateral_torque();
    let mut out = FilledTorque {
        time: Vec::with_capacity(time.len()),
        torque: Vec::with_capacity(time.len()),
        measured: Vec::with_capacity(time.len()),
        gaps: Vec::new(),
    };
    for i in 0..time.len() {
        if i > 0 {
            let step = time[i] - time[i - 1];
            let k = (step / dt + 0.25).floor().max(1.0);
            if k > MAX_FORCE_GAP_ROWS as f64 {
                return Err(Error::NotEnoughData(format!(
                    "{}: the force recording has no rows from {:.3} s to {:.3} s: more than {MAX_FORCE_GAP_ROWS} rows missing",
                    exp.force_file_of(i),
                    time[i - 1],
                    time[i]
                )));
            }
            let k = k as usize;
            if k > 1 {
                out.gaps.push(ForceGap { row: i - 1, missing: k - 1, from: time[i - 1], to: time[i] });
                for j in 1..k {
                    let f = j as f64 / k as f64;
                    out.time.push(time[i - 1] + f * step);
                    out.torque.push(torque[i - 1] + f * (torque[i] - torque[i - 1]));
                    out.measured.push(false);
                }
            }
        }
        out.time.push(time[i]);
        out.torque.push(torque[i]);
        out.measured.push(true);
    }
    Ok(out)
}

/// A motion set in which more than this share of the force recording's samples are missing
/// (filled in: [`Replay::measured`]) is refused: its metrics would describe too little of it.
pub const MAX_FORCE_LOST_SHARE: f64 = 0.5;

/// The warnings about rows missing from the force recording within each motion set (any is
/// reported: the published recordings miss none), or the error when more than
/// [`MAX_FORCE_LOST_SHARE`] of a set's samples are missing.
fn check_force_gaps(exp: &Experiment, f: &FilledTorque, fs: f64) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    for set in [MotionSet::A, MotionSet::B] {
        let (s0, s1) = exp.set_span(set);
        let inside = |t: f64| t >= s0 && t <= s1;
        let lost = (0..f.time.len()).filter(|&i| inside(f.time[i]) && !f.measured[i]).count();
        if lost == 0 {
            continue;
        }
        let total = f.time.iter().filter(|&&t| inside(t)).count();
        let gaps: Vec<&ForceGap> = f.gaps.iter().filter(|g| g.to > s0 && g.from < s1).collect();
        let longest = gaps.iter().max_by(|a, b| (a.to - a.from).total_cmp(&(b.to - b.from))).expect("a gap");
        let rows = |n: usize| if n == 1 { "1 row".to_string() } else { format!("{n} rows") };
        let what = format!(
            "the force recording misses {lost} of set {}'s {total} rows ({:.1} %), in {}{} from {:.3} s to {:.3} s ({}: {} missing)",
            set.label(),
            100.0 * lost as f64 / total as f64,
            if gaps.len() == 1 { "one gap".to_string() } else { format!("{} gaps", gaps.len()) },
            if gaps.len() == 1 { "" } else { ", the longest" },
            longest.from,
            longest.to,
            exp.force_file_of(longest.row + 1),
            rows(longest.missing)
        );
        if lost as f64 > MAX_FORCE_LOST_SHARE * total as f64 {
            return Err(Error::NotEnoughData(format!(
                "{what}: more than {:.0} % of the set at {} Hz",
                100.0 * MAX_FORCE_LOST_SHARE,
                crate::signal::short_number(fs)
            )));
        }
        warnings.push(format!(
            "{what}; they are filled in on a straight line for the filters and left out of the fit, the offset and the metrics"
        ));
    }
    Ok(warnings)
}

/// The share of the span `(lo, hi)` (tracker clock) that samples at `time` (force clock, rate
/// `fs`) cover at lag `lag`: their count over the count expected, at most 1.
fn coverage_of(time: &[f64], (lo, hi): (f64, f64), fs: f64, lag: f64) -> f64 {
    let covered = time.iter().filter(|&&t| t - lag >= lo && t - lag <= hi).count();
    (covered as f64 / ((hi - lo) * fs + 1.0)).min(1.0)
}

/// Checks that both motion sets are long enough and that the force recording has at least
/// [`MIN_SET_ROWS`] recorded samples inside each set's span and covers
/// [`MIN_SET_FORCE_COVERAGE`] of it (on the tracker clock; the lag is at most a second, the sets
/// last several), and that the torque is not constant over a set; errors name the files.
fn check_sets(exp: &Experiment, f: &FilledTorque, torque_fs: f64) -> Result<()> {
    let torque_time = &f.time;
    let (f0, f1) = (torque_time[0], torque_time[torque_time.len() - 1]);
    for set in [MotionSet::A, MotionSet::B] {
        let rows = exp.parts[set.part_index()].len();
        let file = format!("aurora-{}-raw-{}.csv", exp.name, set.label().to_ascii_lowercase());
        if rows < MIN_SET_ROWS {
            return Err(Error::NotEnoughData(format!(
                "{file} (set {}) has {rows} rows; a motion set needs at least {MIN_SET_ROWS}",
                set.label()
            )));
        }
        let (s0, s1) = exp.set_span(set);
        let within = |i: &usize| torque_time[*i] >= s0 && torque_time[*i] <= s1;
        let inside = (0..torque_time.len()).filter(within).filter(|&i| f.measured[i]).count();
        if inside < MIN_SET_ROWS {
            let why = if f1 < s0 || f0 > s1 { "the two clocks do not overlap" } else { "too few to compare" };
            return Err(Error::NotEnoughData(format!(
                "the force recording (force-{}-raw-init.csv, force-{}-raw.csv: {f0:.3}..{f1:.3} s) has {inside} samples inside set {} ({file}: {s0:.3}..{s1:.3} s): {why}",
                exp.name,
                exp.name,
                set.label()
            )));
        }
        // A set the force recording covers only in part is scored on that part alone: refused
        // when that is less than half of it (callers warn below FULL_SET_FORCE_COVERAGE). The
        // recording's span counts (rows missing inside it are `check_force_gaps`'s), with the
        // clocks taken as agreeing: the lag is not known yet.
        let coverage = coverage_of(torque_time, (s0, s1), torque_fs, 0.0);
        if coverage < MIN_SET_FORCE_COVERAGE {
            let expected = (s1 - s0) * torque_fs + 1.0;
            let covered = (0..torque_time.len()).filter(within).count();
            return Err(Error::NotEnoughData(format!(
                "the force recording (force-{}-raw-init.csv, force-{}-raw.csv: {f0:.3}..{f1:.3} s) covers {:.0} % of set {} ({file}: {s0:.3}..{s1:.3} s): {covered} samples where {expected:.0} are expected at {} Hz; a set needs at least {:.0} %",
                exp.name,
                exp.name,
                100.0 * covered as f64 / expected,
                set.label(),
                crate::signal::short_number(torque_fs),
                100.0 * MIN_SET_FORCE_COVERAGE
            )));
        }
        // A torque that does not move over a set (a channel stuck or not connected) has no range
        // to normalise by: the experiment is refused here, where it is read, rather than its
        // metrics failing after the fit it would have entered.
        let during: Vec<f64> =
            (0..torque_time.len()).filter(within).filter(|&i| f.measured[i]).map(|i| f.torque[i]).collect();
        let range = crate::metrics::range_of(&during);
        if range == 0.0 {
            return Err(Error::InvalidArgument(format!(
                "force-{}-raw.csv: the measured torque (-Mx) is the constant {} over set {} ({s0:.3}..{s1:.3} s): nothing to fit or compare; is `Mx` the sensor's torque about the board axis?",
                exp.name,
                during[0] + 0.0, // (a zero written `-0` is printed 0)
                set.label()
            )));
        }
        if range < MIN_SET_TORQUE_RANGE_NM {
            return Err(Error::InvalidArgument(format!(
                "force-{}-raw.csv: the measured torque (-Mx) moves by {} N m over set {} ({s0:.3}..{s1:.3} s), less than {MIN_SET_TORQUE_RANGE_NM:e} N m, below any force/torque sensor's resolution: a dead channel, or a torque not in N m; is `Mx` the sensor's torque about the board axis?",
                exp.name,
                crate::signal::short_number(range),
                set.label()
            )));
        }
    }
    Ok(())
}

/// The share of a motion set's span (in force samples at the force recording's rate) that
/// the force recording must cover; below it the set is refused (its metrics would describe less
/// than half of it).
pub const MIN_SET_FORCE_COVERAGE: f64 = 0.5;

/// Least range (N m) of the measured torque over a motion set: below it the channel is taken as
/// dead (or not in N m), since no force/torque sensor resolves it (one of the ATI Gamma's range
/// resolves about a thousandth of a N m; the published sets move by 0.3–0.5 N m). Its nRMSE
/// would be the prediction's error over a range of rounding.
pub const MIN_SET_TORQUE_RANGE_NM: f64 = 1e-6;
/// Below this share of a set covered by the force recording, the set is scored on the covered
/// part and callers warn ([`Replay::set_coverage`]). The published recordings cover every set.
pub const FULL_SET_FORCE_COVERAGE: f64 = 0.9;

/// Sensor1 (skull) gaps longer than this, in seconds between the valid samples around them, are
/// reported as warnings ([`Kinematics::warnings`]): phi drives the whole prediction, and across a
/// longer gap the straight line the interpolation draws is invented motion. At a motion peak of
/// exp5-1's set B, 7 dropped rows (0.2 s) already cost 0.4 points of the 2 Hz nRMSE and 10 rows
/// 1.7 points, while 2–5 rows cost under 0.1 (helper-23's variants): the bound passes five
/// dropped rows at 40 Hz (0.15 s between the valid samples) and warns from six. The published
/// recordings have none longer than one sample (0.05 s).
pub const MAX_SENSOR1_GAP_S: f64 = 0.16;
/// A motion set in which sensor1 is lost for more than this share of its span is refused: its
/// metrics would mostly score the interpolation.
pub const MAX_SENSOR1_LOST_SHARE: f64 = 0.5;

/// Sensor1's gaps in each motion set — runs of dropouts (which may begin or end outside the set)
/// and rows missing from the file, also at the boundary with the file before (and, for set B,
/// after) — refused when their time within the set exceeds [`MAX_SENSOR1_LOST_SHARE`] of it,
/// returned as warnings when one is longer than [`MAX_SENSOR1_GAP_S`].
fn check_sensor1_gaps(exp: &Experiment) -> Result<Vec<String>> {
    let a = &exp.aurora;
    let n = a.time.len();
    let dropped = |i: usize| a.s1.dropout_rows(i..i + 1) > 0;
    let file_of = |i: usize| exp.aurora_file_of(i);
    let mut warnings = Vec::new();
    for set in [MotionSet::A, MotionSet::B] {
        let range = exp.parts[set.part_index()].clone();
        let (s0, s1) = exp.set_span(set);
        // (first row, last row, the valid samples' times around the gap, what): rows missing
        // from the file (a long step in time) and runs of dropped rows.
        let mut gaps: Vec<(usize, usize, [f64; 2], String)> = Vec::new();
        // The steps between the set's rows, the one into its first row from the file before
        // (rows lost at a file boundary), and for set B, the last, the one out of its last row.
        let first_step = range.start.max(1);
        let last_step = if set == MotionSet::B { (range.end + 1).min(n) } else { range.end };
        for i in first_step..last_step {
            if a.time[i] - a.time[i - 1] > MAX_SENSOR1_GAP_S {
                gaps.push((i - 1, i, [a.time[i - 1], a.time[i]], "no rows in between".into()));
            }
        }
        let mut i = range.start;
        while i < range.end {
            if !dropped(i) {
                i += 1;
                continue;
            }
            // The run may have begun before the set.
            let mut first = i;
            while first > 0 && dropped(first - 1) {
                first -= 1;
            }
            while i < n && dropped(i) {
                i += 1;
            }
            // The interpolation spans from the valid sample before to the valid one after.
            let from = a.time[first.saturating_sub(1)];
            let to = a.time[i.min(n - 1)];
            gaps.push((first, i - 1, [from, to], format!("{} dropped rows", i - first)));
        }
        let describe = |&(from, to, _, ref what): &(usize, usize, [f64; 2], String)| {
            let (f0, f1) = (file_of(from), file_of(to));
            let files = if f0 == f1 { f0 } else { format!("{f0} to {f1}") };
            format!("from {:.3} s to {:.3} s ({files}: {what})", a.time[from], a.time[to])
        };
        // Lost: the gaps' time within the set (a gap at a file boundary lies before or after it).
        let within = |[t0, t1]: [f64; 2]| (t1.min(s1) - t0.max(s0)).max(0.0);
        let lost: f64 = gaps.iter().map(|g| within(g.2)).sum::<f64>().min(s1 - s0);
        let seconds = |g: &(usize, usize, [f64; 2], String)| g.2[1] - g.2[0];
        let Some(longest) = gaps.iter().max_by(|x, y| seconds(x).total_cmp(&seconds(y))) else { continue };
        if lost > MAX_SENSOR1_LOST_SHARE * (s1 - s0) {
            return Err(Error::NotEnoughData(format!(
                "sensor1 (the skull) is lost for {lost:.3} s of set {}'s {:.3} s, longest {}: more than {:.0} % of the set, whose numbers would score the interpolation",
                set.label(),
                s1 - s0,
                describe(longest),
                100.0 * MAX_SENSOR1_LOST_SHARE
            )));
        }
        if seconds(longest) > MAX_SENSOR1_GAP_S {
            warnings.push(format!(
                "sensor1 (the skull) is lost {} during set {}: longer than {} s, the interpolation invents the head's motion there",
                describe(longest),
                set.label(),
                MAX_SENSOR1_GAP_S
            ));
        }
    }
    Ok(warnings)
}

/// A recording in which sensor2 (the cage) is lost for more than this share of either motion
/// set's rows, while it reports elsewhere, is read as without sensor2
/// ([`Kinematics::sensor2_available`] false, so no cage signals), with a warning naming the file
/// ([`Kinematics::warnings`]). Across such a set the cage roll would be the interpolation's
/// straight line, or sensor2's last value held, not a measurement: exp1-1 A with every sensor2
/// row of the set lost had been predicted to 5.4 % (1.75 % read as without sensor2, with the
/// stand-ins [`CAGE_STAND_INS`]), and exp5 with sensor2 reporting in the static start only to
/// 7.5 % (0.91 %; the held angle makes the cage roll `const - phi`, nearly collinear with
/// `sin(phi)`: condition number 640). The published sets
/// lose up to 68 % of their rows in bursts (exp1-1 B; exp1-2, exp2-trigger-1 and -2 B 51–60 %)
/// and are read with their cage; the thesis's exp6 lost 19–33 % of set B (its Table 6.1).
pub const MAX_SENSOR2_LOST_SHARE: f64 = 0.9;

/// The warnings for sets in which sensor2 is lost for more than [`MAX_SENSOR2_LOST_SHARE`] of the
/// rows (any makes the recording read as without sensor2).
fn sensor2_losses(exp: &Experiment) -> Vec<String> {
    let mut warnings = Vec::new();
    for set in [MotionSet::A, MotionSet::B] {
        let rows = exp.parts[set.part_index()].len();
        let lost = exp.dropouts(set.part_index()).1;
        if rows > 0 && lost as f64 > MAX_SENSOR2_LOST_SHARE * rows as f64 {
            warnings.push(format!(
                "sensor2 (the cage) is lost in {lost} of set {}'s {rows} rows ({:.0} %, aurora-{}-raw-{}.csv): the recording is read as without sensor2 (no cage terms), since its cage roll there would be the interpolation's line across the gap",
                set.label(),
                100.0 * lost as f64 / rows as f64,
                exp.name,
                crate::rig::AURORA_PARTS[set.part_index()]
            ));
        }
    }
    warnings
}

/// Below this travel of sensor1's position (mm) and turn of its angles (degrees), both, the
/// recording has no motion to replay (the published recordings turn by 25–40°).
pub const MIN_SENSOR1_TRAVEL_MM: f64 = 1.0;
/// The shortest static period (`aurora-<exp>-raw-init.csv`, or `-lag.csv` without one, s) that
/// sets a rest pose: shorter than `static_window_s`, the rest pose is the mean over what there is
/// (with a warning), down to ten samples at 40 Hz. The published recordings' last 3.8-11.8 s, exp5's shrinking by about a
/// second per experiment (6.3, 4.6 and 3.8 s).
pub const MIN_STATIC_START_S: f64 = 0.25;
/// See [`MIN_SENSOR1_TRAVEL_MM`].
pub const MIN_SENSOR1_TURN_DEG: f64 = 0.5;

/// Computes the rig kinematics of an experiment (steps 1–4 of the module documentation).
/// Errors are attributed to the experiment ([`Error::InExperiment`]).
pub fn kinematics(exp: &Experiment, cfg: &PipelineConfig) -> Result<Kinematics> {
    kinematics_of(exp, cfg).map_err(|e| e.in_experiment(&exp.name))
}

fn kinematics_of(exp: &Experiment, cfg: &PipelineConfig) -> Result<Kinematics> {
    let a = &exp.aurora;
    let n = a.time.len();
    if n < 50 {
        return Err(Error::NotEnoughData(format!("only {n} tracker samples")));
    }
    let dropouts = (a.s1.dropout_rows(0..n), a.s2.dropout_rows(0..n));
    let mut warnings = check_sensor1_gaps(exp)?;
    // Tracker glitches, read as dropouts when the experiment was loaded.
    warnings.extend(exp.warnings.iter().cloned());
    // Fill dropouts per channel.
    // Sensor1 is required; a sensor2 that never reported (as in the thesis's exp2-3..exp4-3)
    // leaves the cage signals at zero instead of failing.
    let mut ch: Vec<Vec<f64>> = Vec::with_capacity(12);
    for (k, (c, name)) in a.s1.channels().into_iter().zip(crate::rig::AURORA_COLUMNS[1..7].iter()).enumerate() {
        let mut v = c.clone();
        if k < 3 {
            unwrap_degrees(&mut v);
        }
        fill_dropouts(&a.time, &mut v).map_err(|_| {
            Error::NotEnoughData(format!(
                "sensor1 (the skull) never reported: every `{name}` value in the aurora-{}-raw-*.csv files is a dropout",
                exp.name
            ))
        })?;
        ch.push(v);
    }
    let mut sensor2_available = true;
    for (k, c) in a.s2.channels().into_iter().enumerate() {
        let mut v = c.clone();
        if k < 3 {
            unwrap_degrees(&mut v);
        }
        if fill_dropouts(&a.time, &mut v).is_err() {
            sensor2_available = false;
        }
        ch.push(v);
    }
    if sensor2_available {
        let losses = sensor2_losses(exp);
        if !losses.is_empty() {
            sensor2_available = false;
        }
        warnings.extend(losses);
    }
    // Uniform grid at the median rate (the Aurora stamps are exact multiples of 25 ms; anything
    // else is linearly resampled).
    let mut dts: Vec<f64> = a.time.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let dt = dts[dts.len() / 2];
    let fs = 1.0 / dt;
    let t0 = a.time[0];
    let span_steps = ((a.time[n - 1] - t0) / dt).round();
    if !grid_fits(span_steps, n) {
        return Err(Error::NotEnoughData(format!(
            "the tracker's times span {} s at a median step of {dt} s: a gap far longer than the step",
            a.time[n - 1] - t0
        )));
    }
    let m = span_steps as usize + 1;
    let time: Vec<f64> = (0..m).map(|i| t0 + i as f64 * dt).collect();
    let uniform = m == n && a.time.iter().zip(&time).all(|(x, y)| (x - y).abs() < 0.01 * dt);
    if !uniform {
        for c in ch.iter_mut() {
            *c = time.iter().map(|&t| linear_at(&a.time, c, t)).collect();
        }
    }
    let u1: Vec<Vector3<f64>> = (0..m).map(|i| sensor_axis(ch[0][i], ch[1][i], ch[2][i])).collect();
    let p1: Vec<Vector3<f64>> = (0..m).map(|i| vec3(&ch[3], &ch[4], &ch[5], i) * 1e-3).collect();
    let u2: Vec<Vector3<f64>> = (0..m).map(|i| sensor_axis(ch[6][i], ch[7][i], ch[8][i])).collect();
    let p2: Vec<Vector3<f64>> = (0..m).map(|i| vec3(&ch[9], &ch[10], &ch[11], i) * 1e-3).collect();
    let rest = rest_window(exp, cfg, &time, dt, &mut warnings)?;
    // Sensor1 must move: a board that never turns has no axis to find.
    let spread = |v: &[f64]| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        hi - lo
    };
    let pos_range_mm = (3..6).map(|k| spread(&ch[k])).fold(0.0, f64::max);
    let ang_range_deg = (0..3).map(|k| spread(&ch[k])).fold(0.0, f64::max);
    if pos_range_mm < MIN_SENSOR1_TRAVEL_MM && ang_range_deg < MIN_SENSOR1_TURN_DEG {
        return Err(Error::NotEnoughData(format!(
            "sensor1 (the skull) does not move in the aurora-{}-raw-*.csv files (positions within {pos_range_mm:.3} mm, angles within {ang_range_deg:.3} deg): no motion to replay",
            exp.name
        )));
    }
    let hint = Vector3::from_column_slice(&cfg.axis_hint);
    let axis = fit_rotation_axis(&u1, &p1, &hint)?;
    let nax = axis.axis;
    let u1_ref = mean_vector(&u1[rest.clone()]).normalize();
    let mut phi_raw = angle_about_axis(&nax, &u1, &u1_ref)?;
    zero_at_rest(&mut phi_raw, &rest);
    let phi = cfg.phi_filter.design_setting("phi_filter", fs)?.filtfilt(&phi_raw)?;
    let phi_dot = derivative(&phi, dt)?;
    let phi_ddot = derivative(&phi_dot, dt)?;
    let circle = fit_circle_about_axis(&nax, &p1, &phi)?;
    if circle.rms * 1e3 > MAX_CIRCLE_RMS_MM {
        warnings.push(format!(
            "sensor1's positions stray from a circle about the board axis by {:.1} mm rms (radius {:.0} mm; the published recordings: 2.3-4.2 mm, radius 197-211 mm): is sensor1 the skull's sensor (the s1 and s2 columns swapped?), and is it fixed to the skull?",
            circle.rms * 1e3,
            circle.radius * 1e3
        ));
    }
    // Head-frame translational acceleration of sensor1.
    let psos = cfg.position_filter.design_setting("position_filter", fs)?;
    let mut acc: [Vec<f64>; 3] = Default::default();
    let mut pf: [Vec<f64>; 3] = Default::default();
    for (k, (out, pos)) in acc.iter_mut().zip(pf.iter_mut()).enumerate() {
        let comp: Vec<f64> = p1.iter().map(|p| p[k]).collect();
        *pos = psos.filtfilt(&comp)?;
        *out = derivative(&derivative(pos, dt)?, dt)?;
    }
    let pos_at = |i: usize| Vector3::new(pf[0][i], pf[1][i], pf[2][i]);
    let p_rest = mean_vector(&rest.clone().map(pos_at).collect::<Vec<_>>());
    let disp_tangential: Vec<f64> = (0..m).map(|i| (pos_at(i) - p_rest).dot(&circle.tangential)).collect();
    let disp_radial: Vec<f64> = (0..m).map(|i| (pos_at(i) - p_rest).dot(&circle.radial)).collect();
    let mut accel_tangential = Vec::with_capacity(m);
    let mut accel_radial = Vec::with_capacity(m);
    for i in 0..m {
        let av = Vector3::new(acc[0][i], acc[1][i], acc[2][i]);
        accel_tangential.push(av.dot(&rotate_about(&nax, phi[i], &circle.tangential)));
        accel_radial.push(av.dot(&rotate_about(&nax, phi[i], &circle.radial)));
    }
    // Without sensor2 the cage signals are zero (the fit then has no cage terms).
    let (cage_roll, alpha, gimbal_axis, alpha_observability) = if sensor2_available {
        // Cage roll about the board axis, relative to the skull.
        let csos = cfg.cage_filter.design_setting("cage_filter", fs)?;
        let u2_ref = mean_vector(&u2[rest.clone()]).normalize();
        let mut roll_raw = angle_about_axis(&nax, &u2, &u2_ref)?;
        zero_at_rest(&mut roll_raw, &rest);
        let roll = csos.filtfilt(&roll_raw)?;
        let cage_roll: Vec<f64> = roll.iter().zip(&phi).map(|(r, p)| r - p).collect();
        // Alpha about the head's lateral axis g = n x up, up = from the axis towards the cage.
        let p2_ref = mean_vector(&p2[rest.clone()]);
        let up_raw = p2_ref - circle.center;
        let up = up_raw - nax * nax.dot(&up_raw);
        let gimbal_axis = if up.norm() > 1e-9 { nax.cross(&up).normalize() } else { nax.cross(&u2_ref).normalize() };
        let alpha_observability = observability(&u2_ref, &gimbal_axis);
        let alpha = if alpha_observability > 1e-6 {
            let mut al = relative_angle(&nax, &phi, &u2, &gimbal_axis, &u2_ref)?;
            zero_at_rest(&mut al, &rest);
            csos.filtfilt(&al)?
        } else {
            vec![0.0; m]
        };
        (cage_roll, alpha, gimbal_axis, alpha_observability)
    } else {
        (vec![0.0; m], vec![0.0; m], Vector3::zeros(), 0.0)
    };
    let delayed_share = |x: &[f64]| -> Result<Vec<f64>> {
        let lagged = first_order_lag(x, dt, cfg.cage_roll_lag_s)
            .map_err(|e| Error::Setting { name: "cage_roll_lag_s".into(), message: e.to_string() })?;
        Ok(lagged.iter().zip(x).map(|(l, v)| l - v).collect())
    };
    let cage_roll_lag = delayed_share(&cage_roll)?;
    let tilt_lag = delayed_share(&phi)?;
    let tilt_abs: Vec<f64> = phi.iter().map(|v| v.abs()).collect();
    let tilt_abs_lag = delayed_share(&tilt_abs)?;
    let alpha_dot = derivative(&alpha, dt)?;
    // The filters' start-up at the recording's ends: a set that reaches into it (a trailing
    // period shorter than the start-up) is scored and fitted only where the signals settled.
    // (The longest start-up of the filters used: 4 periods of the lowest cutoff up to order 6.)
    let edge = [&cfg.phi_filter, &cfg.position_filter, &cfg.cage_filter]
        .iter()
        .filter(|f| !std::ptr::eq(**f, &cfg.cage_filter) || sensor2_available)
        .map(|f| crate::signal::startup_s(f.order, f.cutoff_hz))
        .fold(0.0, f64::max);
    let settled = (time[0] + edge, time[m - 1] - edge);
    for (k, set) in [MotionSet::A, MotionSet::B].into_iter().enumerate() {
        let (lo, hi) = exp.set_span(set);
        let name = ["A", "B"][k];
        let (head, tail) = ((settled.0 - lo).max(0.0).min(hi - lo), (hi - settled.1).max(0.0).min(hi - lo));
        if head + tail >= (hi - lo) - MIN_SETTLED_SET_S.min(hi - lo) + 1e-9 && head + tail > 0.0 {
            return Err(Error::NotEnoughData(format!(
                "set {name} ({:.3} s) lies within {edge:.2} s of the tracker recording's {} (the filters' start-up there), leaving under {MIN_SETTLED_SET_S} s of it to score: the recording needs a longer static period {} the motion",
                hi - lo,
                if tail > 0.0 { "end" } else { "start" },
                if tail > 0.0 { "after (`-lag.csv`)" } else { "before (`-init.csv`)" }
            )));
        }
        for (cut, at, end) in [(head, "first", "start"), (tail, "last", "end")] {
            if cut > 0.0 {
                warnings.push(format!(
                    "set {name}'s {at} {cut:.2} s lie within {edge:.2} s of the tracker recording's {end} (the filters' start-up there): left out of the scoring and the fit"
                ));
            }
        }
    }
    Ok(Kinematics {
        time,
        fs,
        phi,
        phi_dot,
        phi_ddot,
        accel_tangential,
        accel_radial,
        disp_tangential,
        disp_radial,
        cage_roll,
        cage_roll_lag,
        tilt_lag,
        tilt_abs,
        tilt_abs_lag,
        alpha,
        alpha_dot,
        axis,
        circle,
        gimbal_axis,
        alpha_observability,
        dropouts,
        warnings,
        settled,
        sensor2_available,
    })
}

/// Removes the full turns an Euler angle (degrees) jumps by between consecutive valid samples,
/// so that interpolation across dropouts and resampling go the short way: the tracker writes
/// each angle in ±180°, and an angle crossing ±180° next to a dropout had been interpolated
/// through 0 (the whole turn the other way), corrupting the cage angle there. The rotation of
/// every valid sample is unchanged (each angle is periodic in it).
fn unwrap_degrees(v: &mut [f64]) {
    let mut offset = 0.0;
    let mut previous: Option<f64> = None;
    for x in v.iter_mut().filter(|x| !crate::series::is_dropout(**x)) {
        if let Some(p) = previous {
            let d = *x - p;
            offset -= 360.0 * (d / 360.0).round();
        }
        previous = Some(*x);
        *x += offset;
    }
}

/// Above this rms deviation (mm) of sensor1's positions from a circle about the board axis, the
/// recording is warned about: sensor1 is then hardly the skull's sensor turning with the board
/// (the published recordings: 2.3–4.2 mm; with the s1 and s2 columns swapped, 7.0–8.7 mm).
pub const MAX_CIRCLE_RMS_MM: f64 = 6.0;

/// The least rest the force recording must hold outside the motion sets (s, where the tracker
/// recorded too): the offset of the zeroed sensor is its mean there. A force recording of the
/// motion alone had taken it from three samples at set A's onset, and that experiment's
/// leave-one-out fold, scored with it, had turned the whole session's column selection
/// (exp5 with exp5-2's force cut so: `a3` held at the spec's value, every set 1.3–1.7 %
/// against 0.7–1.0 %). The published recordings hold 4 s or more.
pub const MIN_STATIC_FORCE_S: f64 = 0.5;

/// The evaluation filter's start-up at the force recording's ends, in periods of its cutoff
/// (0.5 s at 2 Hz): a set the force recording stops in (or starts in) is scored and fitted only
/// up to that far from its end. Scored up to the last sample, exp5 with each force recording
/// ending 2 s early had put exp5-3's set B, covered to 93 %, at 1.50 % against 0.77 % (helper-60).
/// The published recordings end 1.0 s or more after set B (exp5-2) and start 3.8 s or more
/// before set A (exp5-3), so the bound leaves them alone; the tracker's filters have their own,
/// longer bound ([`crate::signal::startup_s`]), where every signal of the prediction is filtered.
pub const FORCE_EDGE_PERIODS: f64 = 1.0;

/// The least of a motion set (s) that must lie outside the filters' start-up: less is refused.
pub const MIN_SETTLED_SET_S: f64 = 0.5;

impl Kinematics {
    /// The tracker recording's first and last sample times (s).
    pub fn span(&self) -> (f64, f64) {
        (self.time[0], self.time[self.time.len() - 1])
    }
}

/// Shifts `x` so that its mean over the resting samples `rest` is zero.
fn zero_at_rest(x: &mut [f64], rest: &std::ops::Range<usize>) {
    let z = x[rest.clone()].iter().sum::<f64>() / rest.len() as f64;
    x.iter_mut().for_each(|v| *v -= z);
}

/// The samples of the uniform tracker grid `time` (step `dt`) that set the rest pose: the first
/// `static_window_s` of the static start (`init`), or all of a shorter one down to
/// [`MIN_STATIC_START_S`]; without a static start, or with one shorter than that while the
/// trailing static period (`lag`) is not, the last `static_window_s` (or all) of the trailing
/// period. A shortened or moved window is warned about.
fn rest_window(
    exp: &Experiment,
    cfg: &PipelineConfig,
    time: &[f64],
    dt: f64,
    warnings: &mut Vec<String>,
) -> Result<std::ops::Range<usize>> {
    let a = &exp.aurora;
    let (init, trailing) = (&exp.parts[0], &exp.parts[3]);
    let lasts = |p: &std::ops::Range<usize>| a.time[p.end - 1] - a.time[p.start] + dt;
    let long_enough = |p: &std::ops::Range<usize>| !p.is_empty() && lasts(p) >= MIN_STATIC_START_S - 1e-9;
    // A static start too short for a rest pose gives way to a trailing period that is not (a
    // 0.125 s static start had refused the experiment while a missing one did not: helper-60).
    let from_start = !init.is_empty() && (long_enough(init) || !long_enough(trailing));
    let (part, file) = if from_start { (init, "init") } else { (trailing, "lag") };
    if part.is_empty() {
        return Err(Error::NotEnoughData(format!(
            "experiment {} has neither a static start (aurora-{0}-raw-init.csv) nor a trailing static period (aurora-{0}-raw-lag.csv) to set the rest pose",
            exp.name
        )));
    }
    let last = a.time[part.end - 1];
    let init_lasts = if init.is_empty() { 0.0 } else { lasts(init) };
    let lasts = lasts(part);
    if lasts < MIN_STATIC_START_S - 1e-9 {
        return Err(Error::NotEnoughData(format!(
            "aurora-{}-raw-{file}.csv lasts {lasts:.3} s, shorter than the {MIN_STATIC_START_S} s of rest a rest pose needs (the static window is {} s, `static_window_s`)",
            exp.name, cfg.static_window_s
        )));
    }
    let window = cfg.static_window_s.min(lasts);
    if !from_start && !init.is_empty() {
        warnings.push(format!(
            "aurora-{}-raw-init.csv (the static start) lasts {:.3} s, shorter than the {MIN_STATIC_START_S} s of rest a rest pose needs: the rest pose is the mean over the last {window:.3} s of aurora-{0}-raw-lag.csv, the trailing static period",
            exp.name, init_lasts
        ));
    } else if !from_start {
        warnings.push(format!(
            "there is no aurora-{}-raw-init.csv (the static start): the rest pose is the mean over the last {window:.3} s of aurora-{0}-raw-lag.csv, the trailing static period, the offset comes from that period alone, and set A's start, inside the filters' start-up, is left out",
            exp.name
        ));
    } else if window < cfg.static_window_s - 1e-9 {
        warnings.push(format!(
            "aurora-{}-raw-init.csv lasts {lasts:.3} s, shorter than the static window of {} s (`static_window_s`): the rest pose is its mean over those {lasts:.3} s",
            exp.name,
            crate::signal::short_number(cfg.static_window_s)
        ));
    }
    let t0 = time[0];
    let rest = if from_start {
        0..time.iter().take_while(|&&t| t < t0 + window).count()
    } else {
        let end = time.iter().take_while(|&&t| t <= last + 1e-9 * dt).count();
        let start = time[..end].iter().take_while(|&&t| t <= last - window + 1e-9 * dt).count();
        start..end
    };
    if rest.len() < 2 {
        return Err(Error::NotEnoughData(format!("static window has {} samples", rest.len())));
    }
    Ok(rest)
}

/// One column of the neck-torque regression. The first seven are the engine's equation
/// (`gyrodyn derive specs/single_gyro.yaml`, `tau_phi`); the rest account for the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regressor {
    /// `phi_ddot`: group `a1` (inertia about the axis).
    PhiDdot,
    /// `sin(phi)`: group `-a3` (gravity, COM height).
    SinPhi,
    /// `cos(phi) - 1`: group `a4` (gravity, lateral COM offset); the `-1` because the sensor was
    /// zeroed, so a constant is never observable.
    CosPhiMinusOne,
    /// `phi_dot`: `b_phi` (damping between head and sensor).
    PhiDot,
    /// `sin(alpha)^2 phi_ddot`: group `a2`.
    SinSqAlphaPhiDdot,
    /// `2 sin(alpha) cos(alpha) phi_dot alpha_dot`: group `a2`.
    SinCosAlphaPhiDotAlphaDot,
    /// `cos(alpha) alpha_dot gamma_dot` with the nominal spin rate: group `I_Wzz`.
    Gyroscopic,
    /// `phi_dot^2`: centripetal moment when the sensor's origin is off the board axis (the offset
    /// is fixed in the board, so its coefficient is constant).
    PhiDotSq,
    /// Sensor1's head-frame tangential acceleration: the moment `-m h a` of the head's
    /// translational inertia about the sensor's origin (the board axis is not at the sensor, and
    /// the head rocks on its press fit); coefficient `~ -m h`, `h` the COM height over the sensor.
    AccelTangential,
    /// Sensor1's head-frame radial acceleration (the in-plane partner of the tangential term).
    AccelRadial,
    /// The cage's roll relative to the skull: the gravity moment of the gyroscope assembly leaning
    /// on its strap.
    CageRoll,
    /// Sensor1's displacement along the rest tangential (horizontal) direction: the gravity
    /// moment of the head's weight when the skull translates, not only rotates, on the sensor
    /// (coefficient `~ m g`).
    DispTangential,
    /// Sensor1's displacement along the rest radial direction (the partner of the tangential one
    /// when the rest radial is not exactly vertical).
    DispRadial,
    /// The cage roll's delayed share ([`Kinematics::cage_roll_lag`]): with [`Regressor::CageRoll`],
    /// the cage's lean acts on the sensor partly at once and partly through a first-order lag.
    CageRollLag,
    /// [`Kinematics::tilt_lag`], a stand-in for the cage's delayed lean without sensor2.
    TiltLag,
    /// [`Kinematics::tilt_abs`], a stand-in for the cage's one-sided lean without sensor2.
    TiltAbs,
    /// [`Kinematics::tilt_abs_lag`], a stand-in for the one-sided lean's delayed share.
    TiltAbsLag,
}

impl Regressor {
    /// A short column name.
    pub fn name(self) -> &'static str {
        match self {
            Regressor::PhiDdot => "phi_ddot",
            Regressor::SinPhi => "sin(phi)",
            Regressor::CosPhiMinusOne => "cos(phi)-1",
            Regressor::PhiDot => "phi_dot",
            Regressor::SinSqAlphaPhiDdot => "sin(alpha)^2*phi_ddot",
            Regressor::SinCosAlphaPhiDotAlphaDot => "2*sin(alpha)*cos(alpha)*phi_dot*alpha_dot",
            Regressor::Gyroscopic => "cos(alpha)*alpha_dot*gamma_dot",
            Regressor::PhiDotSq => "phi_dot^2",
            Regressor::AccelTangential => "a_tangential",
            Regressor::AccelRadial => "a_radial",
            Regressor::CageRoll => "cage_roll",
            Regressor::DispTangential => "d_tangential",
            Regressor::DispRadial => "d_radial",
            Regressor::CageRollLag => "cage_roll_lag",
            Regressor::TiltLag => "tilt_lag",
            Regressor::TiltAbs => "tilt_abs",
            Regressor::TiltAbsLag => "tilt_abs_lag",
        }
    }
}

/// The recommended regressors: the engine's gravity and inertia terms plus the rig's
/// translational-inertia, cage-roll (at once and delayed) and level-displacement terms.
pub const RECOMMENDED: [Regressor; 7] = [
    Regressor::PhiDdot,
    Regressor::SinPhi,
    Regressor::CosPhiMinusOne,
    Regressor::AccelTangential,
    Regressor::CageRoll,
    Regressor::DispTangential,
    Regressor::CageRollLag,
];

/// The stand-ins for the cage's lean in a recording without sensor2: with [`RECOMMENDED`]'s
/// columns that do not need sensor2, they model the lean as following the tilt, differently each
/// way, partly at once and partly through the cage's lag (see `docs/validation.md`, "Recordings
/// without sensor2"). Functions of `phi` only; `gyrodyn rig` fits them only for recordings
/// without sensor2 (where sensor2 measures the cage, its own terms do).
pub const CAGE_STAND_INS: [Regressor; 3] = [Regressor::TiltLag, Regressor::TiltAbs, Regressor::TiltAbsLag];

/// Indices of the kinematic signals kept as splines.
const SIG_PHI: usize = 0;
const SIG_PHID: usize = 1;
const SIG_PHIDD: usize = 2;
const SIG_AT: usize = 3;
const SIG_AR: usize = 4;
const SIG_ROLL: usize = 5;
const SIG_ALPHA: usize = 6;
const SIG_ALPHAD: usize = 7;
const SIG_DT: usize = 8;
const SIG_DR: usize = 9;
const SIG_ROLL_LAG: usize = 10;
const SIG_TILT_LAG: usize = 11;
const SIG_TILT_ABS: usize = 12;
const SIG_TILT_ABS_LAG: usize = 13;

/// Metrics of one motion set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetMetrics {
    /// nRMSE against the unfiltered measured torque (fraction).
    pub nrmse_raw: f64,
    /// nRMSE after the evaluation filter on both (fraction).
    pub nrmse_2hz: f64,
    /// RMSE against the raw torque (N m).
    pub rmse_raw: f64,
    /// Largest absolute error against the raw torque (N m).
    pub max_error: f64,
    /// Range (max - min) of the raw measured torque over the set (N m).
    pub range: f64,
    /// Number of torque samples in the set.
    pub samples: usize,
}

/// One experiment ready for replay: kinematics as splines, the measured torque on its own time
/// base, the motion-set spans and the lag.
#[derive(Debug, Clone)]
pub struct Replay {
    /// Experiment name.
    pub name: String,
    /// The kinematics at the tracker rate.
    pub kin: Kinematics,
    splines: Vec<CubicSpline>,
    /// Torque sample times (s, force-sensor clock).
    pub time: Vec<f64>,
    /// Torque sample rate (Hz, [`crate::series::sample_interval`]).
    pub fs: f64,
    /// Measured lateral-flexion torque `-Mx` (N m), raw, on an even time base: rows missing
    /// from the force recording are filled in on a straight line ([`Replay::measured`]).
    pub torque: Vec<f64>,
    /// False for the samples of `time` and `torque` that were filled in where the force
    /// recording misses rows: the filters run over them, but every fit, offset and metric leaves
    /// them out ([`Replay::set_mask`], [`Replay::static_mask`]).
    pub measured: Vec<bool>,
    /// Spans of set A and set B (tracker clock).
    pub sets: [(f64, f64); 2],
    /// Dropped rows `(sensor1, sensor2)` in set A and set B.
    pub set_dropouts: [(usize, usize); 2],
    /// The share of set A's and set B's span that the force recording covers at the initial lag
    /// (1 = all of it; at least [`MIN_SET_FORCE_COVERAGE`] with the clocks taken as agreeing).
    pub set_coverage: [f64; 2],
    /// The initial lag (torque against `sin(phi)`).
    pub initial_lag: Lag,
    /// The lag search window every lag of this experiment is found in (s): the pipeline's
    /// `max_lag_s`, or [`LAG_WIDENING`] times it when the first search ended on its edge and
    /// the wider one found a better, inner maximum.
    pub lag_window_s: f64,
    /// The lag (s) the later lag searches are centred on: 0, or where the coarse-to-fine search
    /// found it when the clocks disagree by more than the widened window (the searches then
    /// look within [`Replay::lag_window_s`] of it).
    pub lag_center: f64,
    /// The torque times (force clock) at least one period of the evaluation filter's cutoff
    /// ([`FORCE_EDGE_PERIODS`]) in from the force recording's ends: motion-set samples outside
    /// are not scored or fitted.
    pub force_settled: (f64, f64),
    /// What the caller should tell the user about the torque side: rows missing from the force
    /// recording, a set reaching into its filter start-up, a lag search that had to widen.
    pub warnings: Vec<String>,
    /// Filter for the lag search, designed for `fs`.
    lag_sos: Sos,
    /// `torque` through `lag_sos`: what every lag search compares with.
    lag_torque: Vec<f64>,
}

/// The lag of `a` behind `b` or behind `-b`, whichever correlates better. Gravity makes the
/// torque follow `+-sin(phi)`, the sign set by the axis convention; taking it from the
/// covariance at zero lag had failed when the clocks disagree by more than a quarter of the
/// motion's period (exp5-3 with its force stamps 1.2 s late: the search found +0.32 at -0.43 s
/// instead of the -0.98 at +1.25 s).
fn lag_either_sign(a: &[f64], b: &[f64], fs: f64, window_s: f64) -> Result<Lag> {
    let plus = estimate_lag(a, b, fs, window_s)?;
    let neg: Vec<f64> = b.iter().map(|v| -v).collect();
    let minus = estimate_lag(a, &neg, fs, window_s)?;
    Ok(if minus.correlation > plus.correlation { minus } else { plus })
}

/// How much wider the lag search becomes when its first maximum sits on the window's edge
/// (the true lag then lies outside): a recording whose clocks disagree by 1.2 s against a 1 s
/// window had gone from 0.7 % to 14 %, and spoiled its session's fit.
pub const LAG_WIDENING: f64 = 4.0;

/// Below this correlation of the first lag search's maximum (the torque against `+-sin(phi)`),
/// the search is widened as at the window's edge: an inner maximum can be a side lobe of a lag
/// outside the window. The published recordings' first searches correlate at 0.98-0.995, and
/// [`Lag::doubts`] warns below the same value.
pub const WIDEN_BELOW_CORRELATION: f64 = 0.95;

impl Replay {
    /// Builds the replay of an experiment: kinematics, splines, torque and initial lag. Errors
    /// are attributed to the experiment ([`Error::InExperiment`]).
    pub fn new(exp: &Experiment, cfg: &PipelineConfig) -> Result<Replay> {
        Replay::build(exp, cfg).map_err(|e| e.in_experiment(&exp.name))
    }

    fn build(exp: &Experiment, cfg: &PipelineConfig) -> Result<Replay> {
        let kin = kinematics(exp, cfg)?;
        let sigs = [
            &kin.phi,
            &kin.phi_dot,
            &kin.phi_ddot,
            &kin.accel_tangential,
            &kin.accel_radial,
            &kin.cage_roll,
            &kin.alpha,
            &kin.alpha_dot,
            &kin.disp_tangential,
            &kin.disp_radial,
            &kin.cage_roll_lag,
            &kin.tilt_lag,
            &kin.tilt_abs,
            &kin.tilt_abs_lag,
        ];
        let splines = sigs.iter().map(|s| CubicSpline::new(&kin.time, s)).collect::<Result<Vec<_>>>()?;
        if exp.force.time.len() < 50 {
            return Err(Error::NotEnoughData(format!("only {} torque samples", exp.force.time.len())));
        }
        // The force sensor's rate, also where its stamps were written coarser than its interval
        // (the median step of 62.5 Hz stamps rounded to 10 ms is 20 ms).
        let fs = 1.0
            / crate::series::sample_interval(&exp.force.time)
                .ok_or_else(|| Error::InvalidArgument("force time stamps must increase".into()))?;
        let filled = fill_force_gaps(exp, 1.0 / fs)?;
        let sets = [exp.set_span(MotionSet::A), exp.set_span(MotionSet::B)];
        check_sets(exp, &filled, fs)?;
        let gap_warnings = check_force_gaps(exp, &filled, fs)?;
        let FilledTorque { time, torque, measured, .. } = filled;
        let edge = FORCE_EDGE_PERIODS / cfg.eval_filter.cutoff_hz;
        let force_settled = (time[0] + edge, time[time.len() - 1] - edge);
        let set_dropouts = [exp.dropouts(1), exp.dropouts(2)];
        let lag_sos = cfg.lag_filter.design_setting("lag_filter", fs)?;
        cfg.eval_filter.design_setting("eval_filter", fs)?;
        let mut r = Replay {
            name: exp.name.clone(),
            kin,
            splines,
            time,
            fs,
            torque,
            measured,
            sets,
            set_dropouts,
            set_coverage: [1.0; 2],
            initial_lag: Lag::NONE,
            lag_window_s: cfg.max_lag_s,
            lag_center: 0.0,
            force_settled,
            warnings: gap_warnings,
            lag_sos,
            lag_torque: Vec::new(),
        };
        // Initial lag: filtered torque against sin(phi) (filtered alike), wherever the tracker
        // covers the torque samples.
        r.lag_torque = r.lag_sos.filtfilt(&r.torque)?;
        let (a, b) = r.against_sin_phi(0.0)?;
        r.initial_lag = lag_either_sign(&a, &b, fs, cfg.max_lag_s)?;
        let in_doubt = |l: &Lag| l.at_window_edge || l.correlation < WIDEN_BELOW_CORRELATION;
        if in_doubt(&r.initial_lag) {
            // The true lag may lie outside the window (the maximum inside is on its edge, or an
            // inner one that correlates poorly: a clock 2.5 s off had found 0.52 at -0.76 s):
            // look further (a window too wide for the recording is simply not tried), and keep
            // what is found only if it is an inner maximum that correlates better.
            let wide = LAG_WIDENING * cfg.max_lag_s;
            if let Ok(w) = lag_either_sign(&a, &b, fs, wide)
                && !w.at_window_edge
                && w.correlation > r.initial_lag.correlation
                && w.doubts(wide).is_empty()
            {
                let first = if r.initial_lag.at_window_edge { "ended on its edge" } else { "correlated poorly" };
                r.warnings.push(format!(
                    "the lag {:+.3} s lies outside the {} s search window (`max_lag_s`), where the first search {first} (correlation {:.4}): found by a search within +-{wide} s (correlation {:.4}); check the files' times",
                    w.seconds, cfg.max_lag_s, r.initial_lag.correlation, w.correlation
                ));
                r.initial_lag = w;
                r.lag_window_s = wide;
            }
        }
        if r.lag_window_s == cfg.max_lag_s && in_doubt(&r.initial_lag) {
            r.coarse_to_fine_lag(&a, &b, cfg)?;
        }
        // The offset window, at the lag found: a few samples at a motion's onset are no rest.
        let rest = r.static_mask(r.initial_lag.seconds).iter().filter(|&&m| m).count();
        if (rest as f64) < MIN_STATIC_FORCE_S * fs {
            let (n, secs) = (&exp.name, rest as f64 / fs);
            return Err(Error::NotEnoughData(format!(
                "force-{n}-raw-init.csv, force-{n}-raw.csv: the force recording holds {rest} samples ({secs:.3} s) of rest outside the motion sets where the tracker recorded too, fewer than the {MIN_STATIC_FORCE_S} s its zero offset needs (record a static period before or after the motion)"
            )));
        }
        // The share of each set the force recording covers, at the lag found (the check above
        // could only take the clocks as agreeing: a clock 6 s off had been said to cover 76 %).
        let lag = r.initial_lag.seconds;
        r.set_coverage = r.sets.map(|span| coverage_of(&r.time, span, fs, lag));
        // A set that reaches into the evaluation filter's start-up at the force recording's ends
        // (at the initial lag): scored only outside it (`set_mask`), and said.
        for (set, &(lo, hi)) in ["A", "B"].iter().zip(&r.sets) {
            let (lo, hi) = (lo + lag, hi + lag);
            let (f0, f1) = r.force_settled;
            let head = (f0 - lo).clamp(0.0, hi - lo);
            let tail = (hi - f1).clamp(0.0, hi - lo);
            for (cut, at, end, side) in [(head, "first", "start", "after"), (tail, "last", "end", "before")] {
                if cut > 0.0 {
                    r.warnings.push(format!(
                        "set {set} is scored and fitted only from {edge:.2} s {side} the force recording's {end} (the evaluation filter's start-up there): its {at} {cut:.2} s are left out"
                    ));
                }
            }
        }
        Ok(r)
    }

    /// Signal `k` at tracker times `tq` (from [`Replay::tracker_times`]).
    fn signal(&self, k: usize, tq: &[f64]) -> Vec<f64> {
        tq.iter().map(|&t| self.splines[k].eval(t)).collect()
    }

    /// Tracker-clock times of the torque samples for a lag, `t - lag`, held to the tracker's
    /// recording: beyond it every signal keeps its value at the end (a cubic spline's
    /// extrapolation grows without bound, and the 2 Hz metric filter smeared it back into a set
    /// when the force recording ran on past the tracker's).
    pub fn tracker_times(&self, lag: f64) -> Vec<f64> {
        let (t0, t1) = self.kin.span();
        self.time.iter().map(|t| (t - lag).clamp(t0, t1)).collect()
    }

    /// The torque samples whose tracker time at lag `center` the tracker covers.
    fn covered_at(&self, center: f64) -> Vec<usize> {
        let (t0, t1) = self.kin.span();
        (0..self.time.len()).filter(|&i| self.time[i] - center >= t0 && self.time[i] - center <= t1).collect()
    }

    /// The filtered torque and `sin(phi)` at lag `center` (filtered alike) over
    /// [`Replay::covered_at`]`(center)`: what the first lag search compares.
    fn against_sin_phi(&self, center: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        let x: Vec<f64> = self.signal(SIG_PHI, &self.tracker_times(center)).iter().map(|p| p.sin()).collect();
        let xf = self.lag_sos.filtfilt(&x)?;
        let idx = self.covered_at(center);
        Ok((idx.iter().map(|&i| self.lag_torque[i]).collect(), idx.iter().map(|&i| xf[i]).collect()))
    }

    /// When neither the first lag search nor the widened one finds the lag (the clocks disagree
    /// by more than [`LAG_WIDENING`] times `max_lag_s`, where a wider search scores too little
    /// of a recording to be trusted: helper-60's clocks 4.5 and 6 s apart had given 41 and 62 %),
    /// a search two and then four times as wide proposes a lag, which is kept only if a search
    /// within `max_lag_s` of it, over the samples the tracker covers there, finds an inner maximum
    /// with nothing to doubt and a better correlation. Every later search is then centred on it
    /// ([`Replay::lag_center`]).
    fn coarse_to_fine_lag(&mut self, a: &[f64], b: &[f64], cfg: &PipelineConfig) -> Result<()> {
        for wide in [2.0, 4.0].map(|f| f * LAG_WIDENING * cfg.max_lag_s) {
            let Ok(coarse) = lag_either_sign(a, b, self.fs, wide) else { continue };
            if coarse.at_window_edge {
                continue;
            }
            let (a2, b2) = self.against_sin_phi(coarse.seconds)?;
            let Ok(fine) = lag_either_sign(&a2, &b2, self.fs, cfg.max_lag_s) else { continue };
            if fine.at_window_edge
                || !fine.doubts(cfg.max_lag_s).is_empty()
                || fine.correlation <= self.initial_lag.correlation
            {
                continue;
            }
            let lag = Lag { seconds: coarse.seconds + fine.seconds, ..fine };
            let first = if self.initial_lag.at_window_edge { "ended on its edge" } else { "correlated poorly" };
            self.warnings.push(format!(
                "the lag {:+.3} s lies far outside the {} s search window (`max_lag_s`), where the first search {first} (correlation {:.4}): proposed by a search within +-{wide} s and found within {} s of it (correlation {:.4}); check the files' times",
                lag.seconds, cfg.max_lag_s, self.initial_lag.correlation, cfg.max_lag_s, lag.correlation
            ));
            self.initial_lag = lag;
            self.lag_center = coarse.seconds;
            return Ok(());
        }
        Ok(())
    }

    /// The lag of the measured torque behind `pred` (a prediction at every torque sample at lag
    /// [`Replay::lag_center`]), both through the lag filter, over the torque samples the tracker
    /// covers there, within [`Replay::lag_window_s`] of that centre.
    pub fn lag_against(&self, pred: &[f64]) -> Result<Lag> {
        self.check_prediction(pred)?;
        let pf = self.lag_sos.filtfilt(pred)?;
        let idx = self.covered_at(self.lag_center);
        let a: Vec<f64> = idx.iter().map(|&i| self.lag_torque[i]).collect();
        let b: Vec<f64> = idx.iter().map(|&i| pf[i]).collect();
        let l = estimate_lag(&a, &b, self.fs, self.lag_window_s)?;
        Ok(Lag { seconds: l.seconds + self.lag_center, ..l })
    }

    /// The regression matrix (one row per torque sample, one column per regressor) for a lag.
    pub fn regressors(&self, regs: &[Regressor], lag: f64, cfg: &PipelineConfig) -> DMatrix<f64> {
        let tq = self.tracker_times(lag);
        let n = tq.len();
        let mut x = DMatrix::<f64>::zeros(n, regs.len());
        let need = |k: usize| -> Vec<f64> { self.signal(k, &tq) };
        let phi = need(SIG_PHI);
        let mut cache: std::collections::HashMap<usize, Vec<f64>> = std::collections::HashMap::new();
        let mut get = |k: usize| -> Vec<f64> { cache.entry(k).or_insert_with(|| need(k)).clone() };
        for (j, reg) in regs.iter().enumerate() {
            let col: Vec<f64> = match reg {
                Regressor::PhiDdot => get(SIG_PHIDD),
                Regressor::SinPhi => phi.iter().map(|p| p.sin()).collect(),
                Regressor::CosPhiMinusOne => phi.iter().map(|p| p.cos() - 1.0).collect(),
                Regressor::PhiDot => get(SIG_PHID),
                Regressor::SinSqAlphaPhiDdot => {
                    let (al, dd) = (get(SIG_ALPHA), get(SIG_PHIDD));
                    al.iter().zip(&dd).map(|(a, d)| a.sin().powi(2) * d).collect()
                }
                Regressor::SinCosAlphaPhiDotAlphaDot => {
                    let (al, ad, pd) = (get(SIG_ALPHA), get(SIG_ALPHAD), get(SIG_PHID));
                    (0..n).map(|i| 2.0 * al[i].sin() * al[i].cos() * pd[i] * ad[i]).collect()
                }
                Regressor::Gyroscopic => {
                    let (al, ad) = (get(SIG_ALPHA), get(SIG_ALPHAD));
                    al.iter().zip(&ad).map(|(a, d)| a.cos() * d * cfg.spin_rate).collect()
                }
                Regressor::PhiDotSq => get(SIG_PHID).iter().map(|v| v * v).collect(),
                Regressor::AccelTangential => get(SIG_AT),
                Regressor::AccelRadial => get(SIG_AR),
                Regressor::CageRoll => get(SIG_ROLL),
                Regressor::DispTangential => get(SIG_DT),
                Regressor::DispRadial => get(SIG_DR),
                Regressor::CageRollLag => get(SIG_ROLL_LAG),
                Regressor::TiltLag => get(SIG_TILT_LAG),
                Regressor::TiltAbs => get(SIG_TILT_ABS),
                Regressor::TiltAbsLag => get(SIG_TILT_ABS_LAG),
            };
            x.column_mut(j).copy_from_slice(&col);
        }
        x
    }

    /// The times of the torque samples the force recording holds (without those filled in).
    pub fn recorded_times(&self) -> Vec<f64> {
        self.time.iter().zip(&self.measured).filter(|(_, m)| **m).map(|(t, _)| *t).collect()
    }

    /// Recorded torque samples inside a motion set for a lag (not those filled in: [`Replay::measured`]).
    pub fn set_mask(&self, set: MotionSet, lag: f64) -> Vec<bool> {
        let (lo, hi) = self.sets[set.part_index() - 1];
        let (lo, hi) = (lo.max(self.kin.settled.0), hi.min(self.kin.settled.1));
        let (f0, f1) = self.force_settled;
        self.time
            .iter()
            .zip(&self.measured)
            .map(|(&t, &m)| m && t >= f0 && t <= f1 && t - lag >= lo && t - lag <= hi)
            .collect()
    }

    /// Recorded torque samples inside the tracker's recording but outside both motion sets (the
    /// static start and the trailing period) for a lag: the offset window.
    pub fn static_mask(&self, lag: f64) -> Vec<bool> {
        let (t0, t1) = self.kin.span();
        let (a0, b1) = (self.sets[0].0, self.sets[1].1);
        self.time
            .iter()
            .zip(&self.measured)
            .map(|(t, &m)| {
                let s = t - lag;
                m && s >= t0 && s <= t1 && (s < a0 || s > b1)
            })
            .collect()
    }

    /// The model's torque (no offset) for coefficients `coef` (one per regressor).
    pub fn predict(&self, regs: &[Regressor], coef: &[f64], lag: f64, cfg: &PipelineConfig) -> Vec<f64> {
        let x = self.regressors(regs, lag, cfg);
        (0..x.nrows()).map(|i| (0..regs.len()).map(|j| x[(i, j)] * coef[j]).sum()).collect()
    }

    /// The constant offset: mean of (measured - `pred0`) over [`Replay::static_mask`].
    pub fn offset(&self, pred0: &[f64], lag: f64) -> Result<Offset> {
        let mask = self.static_mask(lag);
        let d: Vec<f64> = (0..self.time.len()).filter(|&i| mask[i]).map(|i| self.torque[i] - pred0[i]).collect();
        offset_of(&d).ok_or_else(|| Error::NotEnoughData(format!("{}: no static samples for the offset", self.name)))
    }

    /// Refuses a prediction (one value per torque sample) that is not finite, naming the first
    /// sample where it is not (the filters would otherwise fail on "index 0" of their padding).
    fn check_prediction(&self, pred: &[f64]) -> Result<()> {
        check_len("prediction", self.time.len(), pred.len())?;
        match pred.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(Error::InvalidArgument(format!(
                "{}: the prediction is {} at t = {:.3} s (force clock): too large for f64 arithmetic",
                self.name, pred[i], self.time[i]
            ))),
        }
    }

    /// Re-estimates the lag against the model's prediction (both through the lag filter).
    pub fn refine_lag(&self, regs: &[Regressor], coef: &[f64], cfg: &PipelineConfig) -> Result<Lag> {
        let pred = self.predict(regs, coef, self.lag_center, cfg);
        self.lag_against(&pred)
    }

    /// Metrics of a full-record prediction over one motion set.
    pub fn metrics(&self, pred: &[f64], set: MotionSet, lag: f64, cfg: &PipelineConfig) -> Result<SetMetrics> {
        self.check_prediction(pred)?;
        let mask = self.set_mask(set, lag);
        let sos = cfg.eval_filter.design(self.fs)?;
        let pf = sos.filtfilt(pred)?;
        let mf = sos.filtfilt(&self.torque)?;
        let pick = |v: &[f64]| -> Vec<f64> { (0..v.len()).filter(|&i| mask[i]).map(|i| v[i]).collect() };
        let (p, m, p2, m2) = (pick(pred), pick(&self.torque), pick(&pf), pick(&mf));
        if !m.is_empty() && range_of(&m) == 0.0 {
            return Err(Error::InvalidArgument(format!(
                "force-{}-raw.csv: the measured torque (-Mx) is the constant {} over set {}: its nRMSE (RMSE over the torque's range) is undefined; is `Mx` the sensor's torque about the board axis?",
                self.name,
                m[0],
                set.label()
            )));
        }
        Ok(SetMetrics {
            nrmse_raw: nrmse(&p, &m)?,
            nrmse_2hz: nrmse(&p2, &m2)?,
            rmse_raw: rmse(&p, &m)?,
            max_error: max_abs_error(&p, &m)?,
            range: range_of(&m),
            samples: m.len(),
        })
    }
}

/// A fit of the groups over several experiments.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupFit {
    /// The regressors, in column order.
    pub regressors: Vec<Regressor>,
    /// The least-squares result: one coefficient per regressor, then one intercept per
    /// experiment.
    pub ls: LsFit,
    /// The lags used, one per experiment.
    pub lags: Vec<f64>,
}

impl GroupFit {
    /// The coefficients of the regressors (without the per-experiment intercepts).
    pub fn groups(&self) -> &[f64] {
        &self.ls.coef[..self.regressors.len()]
    }
}

/// Least squares over sets A and B of `replays` (with the given lags), with one intercept per
/// experiment.
pub fn fit_groups(replays: &[&Replay], regs: &[Regressor], lags: &[f64], cfg: &PipelineConfig) -> Result<GroupFit> {
    crate::error::check_len("fit_groups lags", replays.len(), lags.len())?;
    let k = replays.len();
    let nr = regs.len();
    let mut blocks = Vec::with_capacity(k);
    let mut rows = 0usize;
    for (r, &lag) in replays.iter().zip(lags) {
        let x = r.regressors(regs, lag, cfg);
        let ma = r.set_mask(MotionSet::A, lag);
        let mb = r.set_mask(MotionSet::B, lag);
        let idx: Vec<usize> = (0..r.time.len()).filter(|&i| ma[i] || mb[i]).collect();
        rows += idx.len();
        blocks.push((x, idx));
    }
    let mut xx = DMatrix::<f64>::zeros(rows, nr + k);
    let mut yy = Vec::with_capacity(rows);
    let mut row = 0;
    for (e, ((x, idx), r)) in blocks.iter().zip(replays).enumerate() {
        for &i in idx {
            for j in 0..nr {
                xx[(row, j)] = x[(i, j)];
            }
            xx[(row, nr + e)] = 1.0;
            yy.push(r.torque[i]);
            row += 1;
        }
    }
    let ls = least_squares(&xx, &yy)?;
    Ok(GroupFit { regressors: regs.to_vec(), ls, lags: lags.to_vec() })
}

/// Fits the groups on `replays`, re-estimating every lag `cfg.lag_refinements` times against
/// the fitted model. Returns the fit (its `lags` are the final ones).
pub fn fit_with_lags(replays: &[&Replay], regs: &[Regressor], cfg: &PipelineConfig) -> Result<GroupFit> {
    let mut lags: Vec<f64> = replays.iter().map(|r| r.initial_lag.seconds).collect();
    let mut fit = fit_groups(replays, regs, &lags, cfg)?;
    for _ in 0..cfg.lag_refinements {
        lags =
            replays.iter().map(|r| r.refine_lag(regs, fit.groups(), cfg).map(|l| l.seconds)).collect::<Result<_>>()?;
        fit = fit_groups(replays, regs, &lags, cfg)?;
    }
    Ok(fit)
}

/// The result for one held-out experiment.
#[derive(Debug, Clone)]
pub struct FoldResult {
    /// The held-out experiment.
    pub name: String,
    /// Its lag (s): torque clock minus tracker clock.
    pub lag: f64,
    /// Its offset from the static samples.
    pub offset: Offset,
    /// Groups fitted on the other experiments.
    pub groups: Vec<f64>,
    /// Metrics of set A and set B.
    pub sets: [SetMetrics; 2],
    /// The prediction (offset included) at every torque sample.
    pub prediction: Vec<f64>,
}

/// Predicts a new experiment with groups fitted elsewhere: lag refinement against the model
/// (starting from the initial lag), offset from the static samples, metrics per set.
pub fn predict_experiment(
    r: &Replay,
    regs: &[Regressor],
    groups: &[f64],
    cfg: &PipelineConfig,
) -> Result<(f64, Offset, Vec<f64>, [SetMetrics; 2])> {
    let mut lag = r.initial_lag.seconds;
    for _ in 0..cfg.lag_refinements {
        lag = r.refine_lag(regs, groups, cfg)?.seconds;
    }
    let pred0 = r.predict(regs, groups, lag, cfg);
    let off = r.offset(&pred0, lag)?;
    let pred: Vec<f64> = pred0.iter().map(|p| p + off.mean).collect();
    let sets = [r.metrics(&pred, MotionSet::A, lag, cfg)?, r.metrics(&pred, MotionSet::B, lag, cfg)?];
    Ok((lag, off, pred, sets))
}

/// Leave-one-experiment-out validation: for each experiment, fit on all the others
/// ([`fit_with_lags`]) and predict it ([`predict_experiment`]).
pub fn leave_one_out(replays: &[Replay], regs: &[Regressor], cfg: &PipelineConfig) -> Result<Vec<FoldResult>> {
    let mut out = Vec::with_capacity(replays.len());
    for (i, r) in replays.iter().enumerate() {
        let train: Vec<&Replay> = replays.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, x)| x).collect();
        let fit = fit_with_lags(&train, regs, cfg)?;
        let (lag, offset, prediction, sets) = predict_experiment(r, regs, fit.groups(), cfg)?;
        out.push(FoldResult { name: r.name.clone(), lag, offset, groups: fit.groups().to_vec(), sets, prediction });
    }
    Ok(out)
}

/// The mean 2 Hz nRMSE over both sets of `folds` (a fraction): the score the nested choices
/// ([`nested_choice`]) and the data study rank settings by.
pub fn mean_nrmse_2hz(folds: &[FoldResult]) -> f64 {
    folds.iter().map(|f| f.sets[0].nrmse_2hz + f.sets[1].nrmse_2hz).sum::<f64>() / (2 * folds.len()) as f64
}

/// What [`nested_choice`] found.
#[derive(Debug, Clone)]
pub struct NestedChoice {
    /// Per candidate setting, its leave-one-out folds over every experiment.
    pub outer: Vec<Vec<FoldResult>>,
    /// Per experiment, the candidate whose leave-one-out score ([`mean_nrmse_2hz`]) on the other
    /// experiments alone is lowest (the first of equals).
    pub picked: Vec<usize>,
    /// Per experiment, its fold at the candidate picked for it: the nested estimate.
    pub folds: Vec<FoldResult>,
}

/// Nested cross-validation of a pipeline setting: every candidate's leave-one-out folds, and for
/// each held-out experiment the candidate chosen without it (by leave one out over the others
/// alone) with its fold there, which is then exactly "chosen and fitted on the others, predicted
/// here". The replays of one candidate at a time are kept.
pub fn nested_choice(exps: &[Experiment], candidates: &[PipelineConfig], regs: &[Regressor]) -> Result<NestedChoice> {
    if candidates.is_empty() || exps.len() < 3 {
        return Err(Error::InvalidArgument(format!(
            "a nested choice needs a candidate setting and at least three experiments ({} and {})",
            candidates.len(),
            exps.len()
        )));
    }
    let mut outer = Vec::with_capacity(candidates.len());
    let mut inner: Vec<Vec<f64>> = Vec::with_capacity(candidates.len());
    for c in candidates {
        let rs: Vec<Replay> = exps.iter().map(|e| Replay::new(e, c)).collect::<Result<_>>()?;
        outer.push(leave_one_out(&rs, regs, c)?);
        let mut scores = Vec::with_capacity(rs.len());
        for i in 0..rs.len() {
            let others: Vec<Replay> = rs.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r.clone()).collect();
            scores.push(mean_nrmse_2hz(&leave_one_out(&others, regs, c)?));
        }
        inner.push(scores);
    }
    let picked: Vec<usize> = (0..exps.len())
        .map(|i| (0..candidates.len()).min_by(|&a, &b| inner[a][i].total_cmp(&inner[b][i])).unwrap_or(0))
        .collect();
    let folds = picked.iter().enumerate().map(|(i, &k)| outer[k][i].clone()).collect();
    Ok(NestedChoice { outer, picked, folds })
}
