//! The numerical core of `gyrodyn rig ...`: the spec's regressor columns for
//! the head coordinate evaluated on the rig's measured kinematics, the rig
//! terms of `gyrodyn-replay`, least squares over experiments with lag
//! refinement, prediction of a new experiment and leave-one-experiment-out
//! validation. No file formats and no printing here (see `rig.rs`).
//!
//! The prediction of the measured torque (`-Mx`) at the torque sample times
//! `t`, with the tracker signals taken at `t - lag`, is
//!
//! ```text
//! tau(t) = sum_k theta_k [Y_k(s(t - lag)) - Y_k(rest)]
//!          + c_t a_t(t - lag) + c_r roll(t - lag) + c_d d_t(t - lag)
//!          + c_l [L roll - roll](t - lag)
//!          + c_p [L phi - phi](t - lag) + c_a |phi|(t - lag) + c_b [L|phi| - |phi|](t - lag)
//!          + offset
//! ```
//!
//! where `Y_k` are the engine's columns of `tau_<head>` ([`gyrodyn_deriver::regressor`]),
//! `s` the rig state (head angle, gimbal angle, nominal spin rate), `rest`
//! the state with every coordinate, velocity and acceleration zero except
//! the spin rate (a zeroed sensor cannot see a constant, so every column is
//! measured from its rest value and the constant goes into the offset), and
//! `a_t`, `roll`, `d_t` and `L roll - roll` (the roll's first-order lag minus the
//! roll) the rig terms. The last three (`tilt_lag`, `tilt_abs`, `tilt_abs_lag`)
//! stand in for the cage's lean in a recording without sensor2 and are zero in
//! the coefficients of a recording with it (where `roll` measures the lean).
//! Fitting uses one nuisance intercept per experiment; predicting takes the
//! offset from the experiment's static samples.

use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::model::CoordRole;
use gyrodyn_deriver::regressor::Regressor as EngineRegressor;
use gyrodyn_replay::align::Offset;
use gyrodyn_replay::fit::{LsFit, least_squares};
use gyrodyn_replay::pipeline::{PipelineConfig, Replay, SetMetrics};
use gyrodyn_replay::rig::{Experiment, MotionSet};
use gyrodyn_replay::series::CubicSpline;
use gyrodyn_replay::signal::derivative;
use nalgebra::DMatrix;

/// A term of the rig that the rigid model lacks (see `docs/validation.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RigTerm {
    /// Sensor1's head-frame tangential acceleration (kg m): the head's
    /// translational inertia about the sensor's origin.
    AccelTangential,
    /// The cage's roll relative to the skull (N m/rad): the gyroscope
    /// assembly leaning on its strap.
    CageRoll,
    /// Sensor1's displacement from rest along the rest tangential (level)
    /// direction (N): the weight's moment when the skull moves on the sensor
    /// other than by the rotation the coil axis reports.
    DispTangential,
    /// The cage roll's delayed share (N m/rad): its first-order lag
    /// (`cage_roll_lag_s`) minus the roll, so that the cage's lean acts
    /// partly at once ([`RigTerm::CageRoll`]) and partly after a delay.
    CageRollLag,
    /// Stand-in for the cage's delayed lean without sensor2 (N m/rad):
    /// `phi`'s first-order lag (`cage_roll_lag_s`) minus `phi`.
    TiltLag,
    /// Stand-in for the cage's one-sided lean without sensor2 (N m/rad): `|phi|`.
    TiltAbs,
    /// Stand-in for the one-sided lean's delayed share (N m/rad): the lag of
    /// `|phi|` minus `|phi|`.
    TiltAbsLag,
}

/// Number of rig terms.
pub const NTERMS: usize = 7;

impl RigTerm {
    /// Every term, in column order.
    pub const ALL: [RigTerm; NTERMS] = [
        RigTerm::AccelTangential,
        RigTerm::CageRoll,
        RigTerm::DispTangential,
        RigTerm::CageRollLag,
        RigTerm::TiltLag,
        RigTerm::TiltAbs,
        RigTerm::TiltAbsLag,
    ];

    /// The name used in tables and params files.
    pub fn name(self) -> &'static str {
        match self {
            RigTerm::AccelTangential => "a_tangential",
            RigTerm::CageRoll => "cage_roll",
            RigTerm::DispTangential => "d_tangential",
            RigTerm::CageRollLag => "cage_roll_lag",
            RigTerm::TiltLag => "tilt_lag",
            RigTerm::TiltAbs => "tilt_abs",
            RigTerm::TiltAbsLag => "tilt_abs_lag",
        }
    }

    /// Index into [`Coefs::terms`].
    pub fn index(self) -> usize {
        match self {
            RigTerm::AccelTangential => 0,
            RigTerm::CageRoll => 1,
            RigTerm::DispTangential => 2,
            RigTerm::CageRollLag => 3,
            RigTerm::TiltLag => 4,
            RigTerm::TiltAbs => 5,
            RigTerm::TiltAbsLag => 6,
        }
    }

    /// Index of the term's signal in [`RigExp`]'s splines.
    fn spline(self) -> usize {
        match self {
            RigTerm::AccelTangential => S_AT,
            RigTerm::CageRoll => S_ROLL,
            RigTerm::DispTangential => S_DT,
            RigTerm::CageRollLag => S_ROLL_LAG,
            RigTerm::TiltLag => S_TILT_LAG,
            RigTerm::TiltAbs => S_TILT_ABS,
            RigTerm::TiltAbsLag => S_TILT_ABS_LAG,
        }
    }

    /// True for the cage's terms, which a recording without sensor2 lacks.
    pub fn needs_sensor2(self) -> bool {
        matches!(self, RigTerm::CageRoll | RigTerm::CageRollLag)
    }

    /// True for the stand-ins for the cage's lean, fitted only for recordings without sensor2
    /// (where sensor2 measures the cage, its own terms do).
    pub fn stands_in_for_cage(self) -> bool {
        matches!(self, RigTerm::TiltLag | RigTerm::TiltAbs | RigTerm::TiltAbsLag)
    }

    /// Looks a term up by name.
    pub fn by_name(name: &str) -> Option<RigTerm> {
        RigTerm::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The spec's equation for the head coordinate, as regressor columns, and
/// how the rig's signals map to the spec's coordinates.
pub struct HeadModel {
    /// Index of the head coordinate.
    pub coord: usize,
    /// Its name.
    pub coord_name: String,
    /// Number of coordinates of the spec.
    pub ncoords: usize,
    /// The gimbal coordinate, if the spec has a gyroscope.
    pub gimbal: Option<usize>,
    /// The spin coordinate and its nominal rate (rad/s).
    pub spin: Option<(usize, f64)>,
    /// Names of the columns that appear in `tau_<head>`.
    pub columns: Vec<String>,
    /// Their values at the spec's (possibly overridden) parameters.
    pub theta_spec: Vec<f64>,
    /// `[Y0, Y_1, ..., Y_K]` of `tau_<head>`.
    evaluator: Evaluator,
    /// The same at rest.
    rest: Vec<f64>,
}

impl HeadModel {
    /// Builds the head model of a derived spec at parameter values `params`,
    /// with `theta` overrides by column name (already checked by the caller).
    pub fn new(out: &Output, params: &[f64], overrides: &[(String, f64)]) -> Result<HeadModel, String> {
        let m = &out.derivation.model;
        let heads: Vec<usize> =
            (0..m.coords.len()).filter(|&i| matches!(m.coords[i].role, CoordRole::Head(_))).collect();
        if m.coords.iter().any(|c| c.role == CoordRole::Joint) {
            return Err(
                "the rig commands need a spec in the layout form (`head:` with `dofs:`), not explicit DH chains".into(),
            );
        }
        let [coord] = heads[..] else {
            return Err(format!(
                "the rig turns the head about one axis, but the spec has {} head coordinates ({}); use a spec with one head rotation (like specs/single_gyro.yaml)",
                heads.len(),
                heads.iter().map(|&i| m.coords[i].name.as_str()).collect::<Vec<_>>().join(", ")
            ));
        };
        if !m.coords[coord].is_revolute() {
            return Err(format!(
                "the rig's head coordinate is a rotation, but `{}` is a translation",
                m.coords[coord].name
            ));
        }
        let gimbals: Vec<usize> =
            (0..m.coords.len()).filter(|&i| matches!(m.coords[i].role, CoordRole::Gimbal(_))).collect();
        let spins: Vec<usize> =
            (0..m.coords.len()).filter(|&i| matches!(m.coords[i].role, CoordRole::Spin(_))).collect();
        if gimbals.len() > 1 || spins.len() > 1 {
            return Err(format!(
                "the rig carries one gyroscope, but the spec has {}; use a spec with at most one gyroscope",
                gimbals.len().max(spins.len())
            ));
        }
        let reg = EngineRegressor::new(m, &out.equations);
        let all_theta = reg.theta_values(params);
        let polys = reg.equation_polys(coord);
        let mut keep = vec![0usize]; // Y0
        let mut columns = Vec::new();
        let mut theta_spec = Vec::new();
        for (k, c) in reg.columns.iter().enumerate() {
            if c.polys[coord].is_zero() {
                continue;
            }
            keep.push(k + 1);
            columns.push(c.name.clone());
            let v = overrides.iter().find(|(n, _)| *n == c.name).map_or(all_theta[k], |(_, v)| *v);
            theta_spec.push(v);
        }
        let kept: Vec<_> = keep.iter().map(|&j| polys[j].clone()).collect();
        let evaluator = Evaluator::new(m, &kept, params);
        let n = m.coords.len();
        let spin = spins.first().map(|&i| (i, m.coords[i].nominal_rate.unwrap_or(0.0)));
        let mut hm = HeadModel {
            coord,
            coord_name: m.coords[coord].name.clone(),
            ncoords: n,
            gimbal: gimbals.first().copied(),
            spin,
            columns,
            theta_spec,
            evaluator,
            rest: Vec::new(),
        };
        hm.rest = hm.eval(&RigState::default())?;
        Ok(hm)
    }

    /// `[Y0, Y_1..Y_K]` at a rig state.
    fn eval(&self, s: &RigState) -> Result<Vec<f64>, String> {
        let n = self.ncoords;
        let mut st = State { q: vec![0.0; n], qd: vec![0.0; n], qdd: vec![0.0; n] };
        st.q[self.coord] = s.phi;
        st.qd[self.coord] = s.phi_dot;
        st.qdd[self.coord] = s.phi_ddot;
        if let Some(g) = self.gimbal {
            st.q[g] = s.alpha;
            st.qd[g] = s.alpha_dot;
            st.qdd[g] = s.alpha_ddot;
        }
        if let Some((i, rate)) = self.spin {
            st.qd[i] = rate;
        }
        self.evaluator.eval(&st)
    }
}

/// The rig's state in the spec's conventions.
#[derive(Clone, Copy, Debug, Default)]
struct RigState {
    phi: f64,
    phi_dot: f64,
    phi_ddot: f64,
    alpha: f64,
    alpha_dot: f64,
    alpha_ddot: f64,
}

/// Coefficients of a prediction: every engine column of the head equation
/// and every rig term.
#[derive(Clone, Debug, PartialEq)]
pub struct Coefs {
    /// One per [`HeadModel::columns`].
    pub theta: Vec<f64>,
    /// Indexed by [`RigTerm::index`].
    pub terms: [f64; NTERMS],
}

/// One experiment ready for the rig model.
pub struct RigExp {
    /// Experiment name.
    pub name: String,
    /// The pipeline's replay (kinematics, torque, sets, initial lag).
    pub replay: Replay,
    /// phi, phi_dot, phi_ddot, alpha, alpha_dot, alpha_ddot (spec sign), a_t, roll, d_t, roll lag,
    /// tilt lag, |tilt|, |tilt| lag.
    splines: Vec<CubicSpline>,
    /// Tracker rows with a dropout (interpolated) of a sensor the prediction uses, in set A and
    /// set B: sensor1's and, when the recording is read with sensor2, sensor2's.
    pub set_dropouts: [usize; 2],
    /// The same over the whole recording.
    pub dropouts: usize,
}

const S_ALPHA: usize = 3;
const S_AT: usize = 6;
const S_ROLL: usize = 7;
const S_DT: usize = 8;
const S_ROLL_LAG: usize = 9;
const S_TILT_LAG: usize = 10;
const S_TILT_ABS: usize = 11;
const S_TILT_ABS_LAG: usize = 12;
/// The splines of the signals that come from sensor2: alpha and its derivatives, the cage terms.
const S_SENSOR2: [usize; 5] = [S_ALPHA, S_ALPHA + 1, S_ALPHA + 2, S_ROLL, S_ROLL_LAG];

impl RigExp {
    /// Runs the replay pipeline on an experiment (errors are attributed to it).
    pub fn new(exp: &Experiment, cfg: &PipelineConfig) -> Result<RigExp, gyrodyn_replay::Error> {
        let replay = Replay::new(exp, cfg)?;
        let k = &replay.kin;
        let dt = 1.0 / k.fs;
        // The pipeline measures alpha about n x up = -y_H; the engine's gimbal angle is about +y_H.
        let alpha: Vec<f64> = k.alpha.iter().map(|v| -v).collect();
        let alpha_dot: Vec<f64> = k.alpha_dot.iter().map(|v| -v).collect();
        let alpha_ddot = derivative(&alpha_dot, dt).map_err(|e| e.in_experiment(&exp.name))?;
        let sigs = [
            &k.phi,
            &k.phi_dot,
            &k.phi_ddot,
            &alpha,
            &alpha_dot,
            &alpha_ddot,
            &k.accel_tangential,
            &k.cage_roll,
            &k.disp_tangential,
            &k.cage_roll_lag,
            &k.tilt_lag,
            &k.tilt_abs,
            &k.tilt_abs_lag,
        ];
        let splines = sigs
            .iter()
            .map(|s| CubicSpline::new(&k.time, s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.in_experiment(&exp.name))?;
        let a = &exp.aurora;
        let with_s2 = k.sensor2_available;
        let rows = |r: std::ops::Range<usize>| {
            r.filter(|&i| {
                let bad = |s: &gyrodyn_replay::rig::SensorTrack| s.dropout_rows(i..i + 1) > 0;
                bad(&a.s1) || (with_s2 && bad(&a.s2))
            })
            .count()
        };
        let set_dropouts = [rows(exp.parts[1].clone()), rows(exp.parts[2].clone())];
        let dropouts = rows(0..a.time.len());
        Ok(RigExp { name: exp.name.clone(), replay, splines, set_dropouts, dropouts })
    }

    /// True when sensor2 (the cage) reported at least one sample.
    pub fn has_sensor2(&self) -> bool {
        self.replay.kin.sensor2_available
    }

    /// The design at a lag: `base` (Y0, centred) and the engine columns
    /// (centred) and the rig terms, at every torque sample.
    pub fn design(&self, m: &HeadModel, lag: f64) -> Result<Design, String> {
        // Held to the tracker's recording (`Replay::tracker_times`).
        let tq = self.replay.tracker_times(lag);
        let nk = m.columns.len();
        let mut base = Vec::with_capacity(tq.len());
        let mut cols = vec![Vec::with_capacity(tq.len()); nk];
        let mut terms: [Vec<f64>; NTERMS] = std::array::from_fn(|_| Vec::with_capacity(tq.len()));
        for &t in &tq {
            let v = |k: usize| self.splines[k].eval(t);
            let s =
                RigState { phi: v(0), phi_dot: v(1), phi_ddot: v(2), alpha: v(3), alpha_dot: v(4), alpha_ddot: v(5) };
            let y = m.eval(&s)?;
            base.push(y[0] - m.rest[0]);
            for k in 0..nk {
                cols[k].push(y[k + 1] - m.rest[k + 1]);
            }
            for term in RigTerm::ALL {
                terms[term.index()].push(v(term.spline()));
            }
        }
        Ok(Design { base, cols, terms })
    }

    /// The prediction without offset at a lag; an error naming the first sample where it is not
    /// finite (coefficients too large for f64 arithmetic, as a hand-edited params file can hold),
    /// so that no `inf` or `NaN` reaches a lag, an offset or a table.
    pub fn predict0(&self, m: &HeadModel, c: &Coefs, lag: f64) -> Result<Vec<f64>, String> {
        let pred = self.design(m, lag)?.predict(c);
        match pred.iter().position(|v| !v.is_finite()) {
            None => Ok(pred),
            Some(i) => Err(self.overflow(&format!(
                "is {} at t = {} s (force clock)",
                pred[i],
                crate::numbers::fixed(self.replay.time[i], 3)
            ))),
        }
    }

    /// The error for a prediction f64 arithmetic cannot score: `what` it does. It ends in
    /// [`OVERFLOW_HINT`], which a caller that knows the params file replaces with its name.
    fn overflow(&self, what: &str) -> String {
        format!(
            "{}: the predicted torque {what}: the coefficients are too large for f64 arithmetic; {OVERFLOW_HINT}",
            self.name
        )
    }

    /// Re-estimates the lag against a prediction (both through the lag filter), where the tracker covers the torque.
    pub fn refine_lag(&self, m: &HeadModel, c: &Coefs) -> Result<f64, String> {
        let r = &self.replay;
        let pred = self.predict0(m, c, r.lag_center)?;
        r.lag_against(&pred).map(|l| l.seconds).map_err(|e| format!("{}: lag: {e}", self.name))
    }
}

/// Columns of one experiment at one lag.
pub struct Design {
    /// `Y0 - Y0(rest)`.
    pub base: Vec<f64>,
    /// `Y_k - Y_k(rest)`, one per engine column.
    pub cols: Vec<Vec<f64>>,
    /// The rig terms, indexed by [`RigTerm::index`].
    pub terms: [Vec<f64>; NTERMS],
}

impl Design {
    /// `base + sum theta_k Y_k + sum c_j term_j`.
    pub fn predict(&self, c: &Coefs) -> Vec<f64> {
        (0..self.base.len())
            .map(|i| {
                self.base[i]
                    + self.cols.iter().zip(&c.theta).map(|(col, t)| t * col[i]).sum::<f64>()
                    + self.terms.iter().zip(&c.terms).map(|(col, t)| t * col[i]).sum::<f64>()
            })
            .collect()
    }
}

/// Which coefficients a fit estimates: a subset of the engine columns (the
/// rest are held at [`HeadModel::theta_spec`]) and of the rig terms (the
/// rest are zero).
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// Fitted engine columns (indices into [`HeadModel::columns`]).
    pub fitted: Vec<usize>,
    /// Fitted rig terms.
    pub terms: Vec<RigTerm>,
}

impl Selection {
    /// Column names in the fit's order: engine columns, then rig terms.
    pub fn names(&self, m: &HeadModel) -> Vec<String> {
        self.fitted
            .iter()
            .map(|&k| m.columns[k].clone())
            .chain(self.terms.iter().map(|t| t.name().to_string()))
            .collect()
    }
}

/// The result of a fit over experiments.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// What was fitted.
    pub selection: Selection,
    /// The full coefficients (fitted values, held columns at the spec's values).
    pub coefs: Coefs,
    /// Least squares: fitted columns, rig terms, then one intercept per experiment.
    pub ls: LsFit,
    /// The final lag of every experiment.
    pub lags: Vec<f64>,
    /// Number of samples used.
    pub rows: usize,
}

/// Least squares over sets A and B of `exps` with the given lags.
fn fit_at(exps: &[&RigExp], m: &HeadModel, sel: &Selection, lags: &[f64]) -> Result<(Coefs, LsFit, usize), String> {
    let nf = sel.fitted.len() + sel.terms.len();
    let held: Vec<usize> = (0..m.columns.len()).filter(|k| !sel.fitted.contains(k)).collect();
    let mut rows: Vec<(Vec<f64>, usize, f64)> = Vec::new();
    for (e, (x, &lag)) in exps.iter().zip(lags).enumerate() {
        let d = x.design(m, lag)?;
        let ma = x.replay.set_mask(MotionSet::A, lag);
        let mb = x.replay.set_mask(MotionSet::B, lag);
        for i in (0..d.base.len()).filter(|&i| ma[i] || mb[i]) {
            let mut known = d.base[i];
            for &k in &held {
                known += m.theta_spec[k] * d.cols[k][i];
            }
            let mut r: Vec<f64> = sel.fitted.iter().map(|&k| d.cols[k][i]).collect();
            r.extend(sel.terms.iter().map(|t| d.terms[t.index()][i]));
            rows.push((r, e, x.replay.torque[i] - known));
        }
    }
    let ne = exps.len();
    let mut xx = DMatrix::<f64>::zeros(rows.len(), nf + ne);
    let mut yy = Vec::with_capacity(rows.len());
    for (i, (r, e, y)) in rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate() {
            xx[(i, j)] = *v;
        }
        xx[(i, nf + e)] = 1.0;
        yy.push(*y);
    }
    let ls = least_squares(&xx, &yy)
        .map_err(|e| format!("fitting {} on {} experiment(s): {e}", sel.names(m).join(", "), exps.len()))?;
    let mut coefs = Coefs { theta: m.theta_spec.clone(), terms: [0.0; NTERMS] };
    for (j, &k) in sel.fitted.iter().enumerate() {
        coefs.theta[k] = ls.coef[j];
    }
    for (j, t) in sel.terms.iter().enumerate() {
        coefs.terms[t.index()] = ls.coef[sel.fitted.len() + j];
    }
    Ok((coefs, ls, rows.len()))
}

/// Fits on `exps`, re-estimating every lag `cfg.lag_refinements` times
/// against the fitted model (the pipeline's procedure).
pub fn fit(exps: &[&RigExp], m: &HeadModel, sel: &Selection, cfg: &PipelineConfig) -> Result<FitResult, String> {
    if exps.is_empty() {
        return Err("no experiments to fit".into());
    }
    let mut lags: Vec<f64> = exps.iter().map(|e| e.replay.initial_lag.seconds).collect();
    let (mut coefs, mut ls, mut rows) = fit_at(exps, m, sel, &lags)?;
    for _ in 0..cfg.lag_refinements {
        lags = exps.iter().map(|e| e.refine_lag(m, &coefs)).collect::<Result<_, _>>()?;
        (coefs, ls, rows) = fit_at(exps, m, sel, &lags)?;
    }
    Ok(FitResult { selection: sel.clone(), coefs, ls, lags, rows })
}

/// The end of the error of a prediction too large for f64 arithmetic (`RigExp::overflow`).
pub const OVERFLOW_HINT: &str =
    "check the coefficients' source (a params file's values, or the units of the recordings they were fitted on)";

/// A prediction of one experiment.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// Lag (s): torque clock minus tracker clock.
    pub lag: f64,
    /// Offset from the static samples.
    pub offset: Offset,
    /// Prediction with offset at every torque sample.
    pub torque: Vec<f64>,
    /// Metrics of set A and set B.
    pub sets: [SetMetrics; 2],
}

/// Predicts an experiment with given coefficients: lag refinement from the
/// initial lag, offset from the static samples, metrics per set.
pub fn predict(e: &RigExp, m: &HeadModel, c: &Coefs, cfg: &PipelineConfig) -> Result<Prediction, String> {
    let mut lag = e.replay.initial_lag.seconds;
    for _ in 0..cfg.lag_refinements {
        lag = e.refine_lag(m, c)?;
    }
    let pred0 = e.predict0(m, c, lag)?;
    let offset = e.replay.offset(&pred0, lag).map_err(|x| x.to_string())?;
    let torque: Vec<f64> = pred0.iter().map(|p| p + offset.mean).collect();
    let peak = || pred0.iter().fold(0.0, |s: f64, p| s.max(p.abs()));
    if !torque.iter().all(|v| v.is_finite()) {
        return Err(e.overflow(&format!(
            "reaches {:.3e} N m, and with its offset from the static samples it overflows",
            peak()
        )));
    }
    let metric = |s: MotionSet| {
        let x = e.replay.metrics(&torque, s, lag, cfg).map_err(|x| format!("{}: {x}", e.name))?;
        // (Finite with room to spare: the tables print it in percent and average it over the
        // experiments, which an nRMSE of 3e307 had overflowed to `inf`.)
        if [x.nrmse_raw, x.nrmse_2hz, x.max_error].iter().all(|v| (v * 1e6).is_finite()) {
            Ok(x)
        } else {
            Err(e.overflow(&format!(
                "reaches {:.3e} N m, and its nRMSE over set {} overflows the tables (their percent and means)",
                peak(),
                s.label()
            )))
        }
    };
    let sets = [metric(MotionSet::A)?, metric(MotionSet::B)?];
    Ok(Prediction { lag, offset, torque, sets })
}

/// The rig terms a fit on `exps` can use: the cage's only when some experiment has sensor2.
pub fn usable_terms(exps: &[&RigExp], terms: &[RigTerm]) -> Vec<RigTerm> {
    let any_s2 = exps.iter().any(|e| e.has_sensor2());
    terms.iter().copied().filter(|t| !t.needs_sensor2() || any_s2).collect()
}

/// Leave-one-experiment-out: fit on all the others, predict the one.
pub fn leave_one_out(
    exps: &[&RigExp],
    m: &HeadModel,
    sel: &Selection,
    cfg: &PipelineConfig,
) -> Result<Vec<(FitResult, Prediction)>, String> {
    if exps.len() < 2 {
        return Err("leave-one-out needs at least two experiments".into());
    }
    (0..exps.len())
        .map(|i| {
            let train: Vec<&RigExp> = exps.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, e)| *e).collect();
            let f = fit(&train, m, sel, cfg)?;
            let p = predict(exps[i], m, &f.coefs, cfg)?;
            Ok((f, p))
        })
        .collect()
}

impl RigExp {
    /// The same experiment as if sensor2 had never reported: gimbal angle and cage roll zero.
    pub fn without_sensor2(&self) -> Result<RigExp, String> {
        let mut replay = self.replay.clone();
        replay.kin.sensor2_available = false;
        let t = &replay.kin.time;
        let zero = CubicSpline::new(t, &vec![0.0; t.len()]).map_err(|e| e.to_string())?;
        let mut splines = self.splines.clone();
        for k in S_SENSOR2 {
            splines[k] = zero.clone();
        }
        Ok(RigExp {
            name: self.name.clone(),
            replay,
            splines,
            set_dropouts: self.set_dropouts,
            dropouts: self.dropouts,
        })
    }
}

/// Fewest experiments [`select`] cross-validates over; with fewer, every
/// excited column is fitted. (Leaving out one motion set at a time instead
/// was measured on one- and two-experiment directories and predicted the
/// other published experiments no better: docs/validation.md, "How
/// identifiable is decided".)
pub const MIN_SELECTION_EXPERIMENTS: usize = 3;

/// Relative worsening of the leave-one-out score below which a column is
/// held at the spec's value rather than fitted (see [`select`]).
pub const SELECTION_TOLERANCE: f64 = 0.01;

/// Per-experiment cross products at fixed lags, for fast leave-one-out
/// scoring of many selections.
struct Gram {
    /// Centred cross products of `[cols (K), terms (NTERMS), torque - base]` over sets A and B.
    c: Vec<DMatrix<f64>>,
    designs: Vec<Design>,
    lags: Vec<f64>,
}

impl Gram {
    fn new(exps: &[&RigExp], m: &HeadModel, lags: &[f64]) -> Result<Gram, String> {
        let k = m.columns.len();
        let w = k + NTERMS + 1;
        let mut c = Vec::with_capacity(exps.len());
        let mut designs = Vec::with_capacity(exps.len());
        for (x, &lag) in exps.iter().zip(lags) {
            let d = x.design(m, lag)?;
            let ma = x.replay.set_mask(MotionSet::A, lag);
            let mb = x.replay.set_mask(MotionSet::B, lag);
            let idx: Vec<usize> = (0..d.base.len()).filter(|&i| ma[i] || mb[i]).collect();
            let row = |i: usize| -> Vec<f64> {
                let mut r: Vec<f64> = (0..k).map(|j| d.cols[j][i]).collect();
                r.extend(d.terms.iter().map(|col| col[i]));
                r.push(x.replay.torque[i] - d.base[i]);
                r
            };
            let mut mean = vec![0.0; w];
            for &i in &idx {
                for (a, v) in mean.iter_mut().zip(row(i)) {
                    *a += v / idx.len().max(1) as f64;
                }
            }
            let mut g = DMatrix::<f64>::zeros(w, w);
            for &i in &idx {
                let r: Vec<f64> = row(i).iter().zip(&mean).map(|(v, mu)| v - mu).collect();
                for p in 0..w {
                    for q in p..w {
                        g[(p, q)] += r[p] * r[q];
                    }
                }
            }
            for p in 0..w {
                for q in 0..p {
                    g[(p, q)] = g[(q, p)];
                }
            }
            c.push(g);
            designs.push(d);
        }
        Ok(Gram { c, designs, lags: lags.to_vec() })
    }

    /// Coefficients fitted on every experiment except `skip` (normal equations). A column that
    /// is zero at every sample of the experiments used (the cage's terms, when the one
    /// recording with sensor2 is the one left out) is not fitted: its coefficient is 0.
    fn solve(&self, m: &HeadModel, sel: &Selection, skip: Option<usize>) -> Option<Coefs> {
        let k = m.columns.len();
        let used = |v: usize| self.c.iter().enumerate().any(|(e, g)| Some(e) != skip && g[(v, v)] > 0.0);
        let vars: Vec<usize> =
            sel.fitted.iter().copied().chain(sel.terms.iter().map(|t| k + t.index())).filter(|&v| used(v)).collect();
        let held: Vec<usize> = (0..k).filter(|j| !sel.fitted.contains(j)).collect();
        let n = vars.len();
        let mut a = DMatrix::<f64>::zeros(n, n);
        let mut b = nalgebra::DVector::<f64>::zeros(n);
        for (e, g) in self.c.iter().enumerate() {
            if Some(e) == skip {
                continue;
            }
            for (p, &vp) in vars.iter().enumerate() {
                for (q, &vq) in vars.iter().enumerate() {
                    a[(p, q)] += g[(vp, vq)];
                }
                let mut y = g[(vp, k + NTERMS)];
                for &h in &held {
                    y -= m.theta_spec[h] * g[(vp, h)];
                }
                b[p] += y;
            }
        }
        let sol = a.cholesky()?.solve(&b);
        let mut coefs = Coefs { theta: m.theta_spec.clone(), terms: [0.0; NTERMS] };
        for (p, &v) in vars.iter().enumerate() {
            if v < k {
                coefs.theta[v] = sol[p];
            } else {
                coefs.terms[v - k] = sol[p];
            }
        }
        Some(coefs)
    }

    /// Mean leave-one-out nRMSE (2 Hz, both sets) of a selection at the fixed lags.
    fn score(&self, exps: &[&RigExp], m: &HeadModel, sel: &Selection, cfg: &PipelineConfig) -> Result<f64, String> {
        let mut total = 0.0;
        for (i, x) in exps.iter().enumerate() {
            let Some(c) = self.solve(m, sel, Some(i)) else { return Ok(f64::INFINITY) };
            let lag = self.lags[i];
            let pred0 = self.designs[i].predict(&c);
            let off = x.replay.offset(&pred0, lag).map_err(|e| e.to_string())?;
            let pred: Vec<f64> = pred0.iter().map(|p| p + off.mean).collect();
            for s in [MotionSet::A, MotionSet::B] {
                total += x.replay.metrics(&pred, s, lag, cfg).map_err(|e| format!("{}: {e}", x.name))?.nrmse_2hz;
            }
        }
        Ok(total / (2 * exps.len()) as f64)
    }
}

/// One step of the column selection, for the report.
#[derive(Clone, Debug)]
pub struct SelectionStep {
    /// The column held at the spec's value in this step.
    pub column: String,
    /// Leave-one-out score with it fitted.
    pub fitted_score: f64,
    /// Leave-one-out score with it held.
    pub held_score: f64,
}

/// The outcome of [`select`].
#[derive(Clone, Debug)]
pub struct SelectionReport {
    /// The chosen selection.
    pub selection: Selection,
    /// Columns whose design column is zero on the data.
    pub not_excited: Vec<usize>,
    /// The columns held, in order, with the scores that decided it.
    pub steps: Vec<SelectionStep>,
    /// For every excited column still fitted: the score if it alone were held.
    pub kept: Vec<SelectionStep>,
    /// The fit with every excited column free (its values are the "free fit" of held columns).
    pub free: FitResult,
}

/// Chooses which engine columns the data inform: every column the rig
/// excites starts free; repeatedly, the column whose holding at the spec's
/// value worsens the leave-one-experiment-out score (mean nRMSE at 2 Hz
/// over both sets, lags fixed at those of the all-free fit) the least is
/// held, as long as that worsening is below [`SELECTION_TOLERANCE`]
/// (relative). The rig terms are always fitted.
pub fn select(
    exps: &[&RigExp],
    m: &HeadModel,
    terms: &[RigTerm],
    cfg: &PipelineConfig,
) -> Result<SelectionReport, String> {
    let terms = usable_terms(exps, terms);
    // Excitation: a column that is zero at every sample of every motion set cannot be fitted.
    let mut not_excited = Vec::new();
    let mut excited = Vec::new();
    for k in 0..m.columns.len() {
        let mut big = 0.0f64;
        for x in exps {
            let lag = x.replay.initial_lag.seconds;
            let d = x.design(m, lag)?;
            big = big.max(d.cols[k].iter().fold(0.0, |a, v| a.max(v.abs())));
        }
        if big > 0.0 { excited.push(k) } else { not_excited.push(k) }
    }
    let all = Selection { fitted: excited, terms: terms.clone() };
    let free = fit(exps, m, &all, cfg)?;
    if exps.len() < MIN_SELECTION_EXPERIMENTS {
        // Too few experiments to cross-validate within: keep every excited column.
        return Ok(SelectionReport { selection: all, not_excited, steps: Vec::new(), kept: Vec::new(), free });
    }
    let gram = Gram::new(exps, m, &free.lags)?;
    let mut sel = all;
    let mut steps = Vec::new();
    let mut current = gram.score(exps, m, &sel, cfg)?;
    loop {
        let mut best: Option<(usize, f64)> = None;
        for (j, _) in sel.fitted.iter().enumerate() {
            let mut s = sel.clone();
            s.fitted.remove(j);
            let v = gram.score(exps, m, &s, cfg)?;
            if best.is_none_or(|(_, b)| v < b) {
                best = Some((j, v));
            }
        }
        match best {
            Some((j, v)) if v <= current * (1.0 + SELECTION_TOLERANCE) => {
                steps.push(SelectionStep {
                    column: m.columns[sel.fitted[j]].clone(),
                    fitted_score: current,
                    held_score: v,
                });
                sel.fitted.remove(j);
                current = v;
            }
            _ => break,
        }
    }
    let mut kept = Vec::new();
    for (j, &k) in sel.fitted.iter().enumerate() {
        let mut s = sel.clone();
        s.fitted.remove(j);
        kept.push(SelectionStep {
            column: m.columns[k].clone(),
            fitted_score: current,
            held_score: gram.score(exps, m, &s, cfg)?,
        });
    }
    Ok(SelectionReport { selection: sel, not_excited, steps, kept, free })
}

/// Everything `rig identify` determines from a set of experiments.
#[derive(Clone, Debug)]
pub struct Identified {
    /// The column selection and how it was reached.
    pub report: SelectionReport,
    /// The final fit (lags refined), used for experiments with sensor2.
    pub fit: FitResult,
    /// The experiments [`Identified::fit`] is made on (its lags and intercepts are theirs, in
    /// order): those with sensor2 ([`fit_basis`]).
    pub basis: Vec<String>,
    /// The fit used for experiments without sensor2: no cage terms, gimbal angle zero, the
    /// stand-ins for the cage's lean ([`RigTerm::stands_in_for_cage`]) fitted instead, with a
    /// column selection of its own; or why it could not be fitted.
    pub without_sensor2: Result<FitResult, String>,
    /// The experiments that fit is made on (its lags are theirs, in order): those without
    /// sensor2, or all with sensor2's signals ignored when every one has it ([`fit_basis`]).
    pub without_sensor2_basis: Vec<String>,
    /// That fit's own column selection, when it could be made.
    pub without_sensor2_selection: Option<SelectionReport>,
}

impl Identified {
    /// The experiments of `exps` that [`Identified::fit`] is made on, in its order.
    pub fn basis_of<'a>(&self, exps: &'a [RigExp]) -> Vec<&'a RigExp> {
        exps.iter().filter(|e| self.basis.contains(&e.name)).collect()
    }
}

/// The experiments each kind of coefficients is fitted on: those of its kind (`with_sensor2`
/// or without) if there is any, else all (the coefficients for recordings without sensor2 then
/// ignore sensor2's signals; those for recordings with it then lack the cage's terms).
///
/// The recordings the tracker lost sensor2 in are of their own session(s), and the cage's lean
/// differs between sessions (how lopsided it hangs changed from exp1 to exp2), which the fit
/// with sensor2 measures and the one without it cannot; fitted together, each kind is
/// predicted with the other's. With one published session as recorded and another's with
/// sensor2's columns cut in one directory, fitting every recording together had given the sets
/// without sensor2 worst sets of 1.05–2.95 % (0.91–2.14 % apart) and those with it up to 2.83 %
/// (exp2 beside exp1; 2.11 % apart). A kind of one recording is fitted on it alone too: exp1-1
/// with sensor2 beside exp1-2 and exp1-3 without, 1.22 / 1.94 % fitted together against
/// 1.00 / 1.32 % alone; exp2-trigger-1 left out beside exp1 without sensor2 (its fit then has
/// the one recording with sensor2, exp2-trigger-2), 2.71 / 3.98 % against 0.91 / 2.47 %
/// (docs/validation.md, "Recordings without sensor2").
pub fn fit_basis<'a>(exps: &[&'a RigExp], with_sensor2: bool) -> Vec<&'a RigExp> {
    let own: Vec<&RigExp> = exps.iter().copied().filter(|e| e.has_sensor2() == with_sensor2).collect();
    if own.is_empty() { exps.to_vec() } else { own }
}

/// Selects and fits the coefficients for recordings with sensor2 and, separately, those for
/// recordings without it (each on its [`fit_basis`]).
pub fn identify(exps: &[&RigExp], m: &HeadModel, cfg: &PipelineConfig) -> Result<Identified, String> {
    let basis = fit_basis(exps, true);
    let measured: Vec<RigTerm> = RigTerm::ALL.into_iter().filter(|t| !t.stands_in_for_cage()).collect();
    let report = select(&basis, m, &measured, cfg)?;
    let fit_all = fit(&basis, m, &report.selection, cfg)?;
    let basis2 = fit_basis(exps, false);
    let masked: Vec<RigExp> = basis2.iter().map(|e| e.without_sensor2()).collect::<Result<_, _>>()?;
    let mrefs: Vec<&RigExp> = masked.iter().collect();
    // Its own column selection: which groups the recordings inform without the cage's signals
    // and with the stand-ins.
    let terms: Vec<RigTerm> = RigTerm::ALL.into_iter().filter(|t| !t.needs_sensor2()).collect();
    let (without_sensor2, without_sensor2_selection) = match select(&mrefs, m, &terms, cfg) {
        Ok(r) => (fit(&mrefs, m, &r.selection, cfg), Some(r)),
        Err(e) => (Err(e), None),
    };
    let names = |v: &[&RigExp]| v.iter().map(|e| e.name.clone()).collect();
    Ok(Identified {
        report,
        fit: fit_all,
        basis: names(&basis),
        without_sensor2,
        without_sensor2_basis: names(&basis2),
        without_sensor2_selection,
    })
}
