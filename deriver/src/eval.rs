//! Numeric evaluation of the derived torques at many states.
//!
//! [`Evaluator`] flattens each `tau_i` into terms `k * prod(state^e)` with
//! the parameter part already multiplied into `k`, so each state costs one
//! pass over the terms. Sums use compensated (Neumaier) summation, so the
//! result is accurate to a few ulps of the sum of term magnitudes.

use crate::model::Model;
use crate::poly::{Poly, Var, VarKind};

/// A state: value, velocity and acceleration of every coordinate (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// `q`.
    pub q: Vec<f64>,
    /// `qd`.
    pub qd: Vec<f64>,
    /// `qdd`.
    pub qdd: Vec<f64>,
}

#[derive(Clone, Debug)]
struct FlatTerm {
    k: f64,
    /// (slot, exponent): slot = kind * n + index for state variables.
    factors: Vec<(usize, i32)>,
}

/// Evaluates the torques of one model at given parameter values.
#[derive(Clone, Debug)]
pub struct Evaluator {
    n: usize,
    eqs: Vec<Vec<FlatTerm>>,
    /// Why it cannot evaluate (parameter values or torques that are not the model's), said by
    /// every evaluation.
    mismatch: Option<String>,
}

/// Value of a constant variable (parameter or sin/cos of an angle parameter).
pub fn constant_value(params: &[f64], v: Var) -> f64 {
    // An index outside the table is a caller's bug: NaN makes it visible.
    let p = |i: usize| params.get(i).copied().unwrap_or(f64::NAN);
    match v.kind() {
        VarKind::Param => p(v.index()),
        VarKind::SinConst => p(v.index()).sin(),
        VarKind::CosConst => p(v.index()).cos(),
        _ => f64::NAN,
    }
}

impl Evaluator {
    /// Prepares the torques `tau` of `model` at parameter values `params`
    /// (SI, indexed like `model.params`: the spec's own are `model.param_values()`).
    ///
    /// `tau` must be polynomials of this model (its `derivation.tau`, or a regressor's
    /// equations). What can be seen of a mismatch makes every [`Evaluator::eval`] an error saying
    /// so: parameter values of another length than the model's parameters, or torques in a
    /// coordinate or parameter the model does not have. Another model's torques in no more
    /// coordinates and parameters than this one's cannot be told apart: they evaluate, wrongly.
    ///
    /// ```
    /// use gyrodyn_deriver::eval::{Evaluator, State};
    /// let spec = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/single_gyro.yaml")).unwrap();
    /// let out = gyrodyn_deriver::derive_str(&spec, "single_gyro.yaml", &Default::default()).unwrap();
    /// let model = &out.derivation.model;
    /// let ev = Evaluator::new(model, &out.derivation.tau, &model.param_values());
    /// // phi, alpha, gamma; their rates (the wheel at its nominal 11,400 rpm); accelerations.
    /// let state = State { q: vec![0.1, 0.2, 0.0], qd: vec![0.5, 0.0, 1193.8], qdd: vec![0.0; 3] };
    /// let tau = ev.eval(&state).unwrap(); // [tau_phi, tau_alpha, tau_gamma], N m
    /// assert_eq!(tau.len(), 3);
    /// // The same torque from the regressor form, Y0 + sum over columns of theta_k Y_k(state),
    /// // to rounding (against the sum of its terms' magnitudes, which `magnitudes` gives).
    /// let reg = gyrodyn_deriver::regressor::Regressor::new(model, &out.equations);
    /// let theta = reg.theta_values(&model.param_values());
    /// let y = Evaluator::new(model, &reg.equation_polys(0), &model.param_values()).eval(&state).unwrap();
    /// let tau_phi = y[0] + theta.iter().zip(&y[1..]).map(|(t, y)| t * y).sum::<f64>();
    /// assert!((tau_phi - tau[0]).abs() <= 1e-12 * ev.magnitudes(&state).unwrap()[0]);
    /// // Values that are not the model's are an error, not a panic.
    /// assert!(Evaluator::new(model, &out.derivation.tau, &[1.0]).eval(&state).is_err());
    /// ```
    pub fn new(model: &Model, tau: &[Poly], params: &[f64]) -> Evaluator {
        let n = model.coords.len();
        let mut mismatch = (params.len() != model.params.len())
            .then(|| format!("{} parameter values for a model of {} parameters", params.len(), model.params.len()));
        let eqs = tau
            .iter()
            .map(|t| {
                t.terms()
                    .iter()
                    .map(|(m, c)| {
                        let mut k = c.to_f64();
                        let mut factors = Vec::new();
                        for &(v, e) in m.factors() {
                            if v.is_constant() {
                                if v.index() >= model.params.len() && mismatch.is_none() {
                                    mismatch = Some(format!(
                                        "the torques use parameter {} and the model has {}: not this model's torques",
                                        v.index() + 1,
                                        model.params.len()
                                    ));
                                }
                                k *= constant_value(params, v).powi(e as i32);
                            } else {
                                if v.index() >= n && mismatch.is_none() {
                                    mismatch = Some(format!(
                                        "the torques are in coordinate {} and the model has {n} coordinates: not this model's torques",
                                        v.index() + 1
                                    ));
                                }
                                let kind = match v.kind() {
                                    VarKind::Pos => 0,
                                    VarKind::Sin => 1,
                                    VarKind::Cos => 2,
                                    VarKind::Vel => 3,
                                    _ => 4,
                                };
                                factors.push((kind * n + v.index(), e as i32));
                            }
                        }
                        FlatTerm { k, factors }
                    })
                    .collect()
            })
            .collect();
        Evaluator { n, eqs, mismatch }
    }

    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The state's factor values by slot (`q`, `sin q`, `cos q`, `qd`,
    /// `qdd`), their magnitudes when `abs`; fails when a state vector's
    /// length is not the number of coordinates.
    fn slots(&self, s: &State, abs: bool) -> Result<Vec<f64>, String> {
        if let Some(m) = &self.mismatch {
            return Err(m.clone());
        }
        for (name, v) in [("q", &s.q), ("qd", &s.qd), ("qdd", &s.qdd)] {
            if v.len() != self.n {
                return Err(format!("{name} has {} entries, the model has {} coordinates", v.len(), self.n));
            }
        }
        let n = self.n;
        let f = |x: f64| if abs { x.abs() } else { x };
        let mut slots = vec![0.0; 5 * n];
        for i in 0..n {
            slots[i] = f(s.q[i]);
            slots[n + i] = f(s.q[i].sin());
            slots[2 * n + i] = f(s.q[i].cos());
            slots[3 * n + i] = f(s.qd[i]);
            slots[4 * n + i] = f(s.qdd[i]);
        }
        Ok(slots)
    }

    /// `tau` at one state; fails when a state vector's length is not the
    /// number of coordinates.
    pub fn eval(&self, s: &State) -> Result<Vec<f64>, String> {
        let slots = self.slots(s, false)?;
        Ok(self
            .eqs
            .iter()
            .map(|terms| {
                let (mut sum, mut comp) = (0.0f64, 0.0f64);
                for t in terms {
                    let mut x = t.k;
                    for &(slot, e) in &t.factors {
                        x *= if e == 1 { slots[slot] } else { slots[slot].powi(e) };
                    }
                    let s2 = sum + x;
                    comp += if sum.abs() >= x.abs() { (sum - s2) + x } else { (x - s2) + sum };
                    sum = s2;
                }
                sum + comp
            })
            .collect())
    }

    /// For each equation, the sum of the absolute values of its terms at the
    /// state: the scale against which any summation of the equation is
    /// accurate (a result that cancels to nearly zero is only known to a few
    /// ulps of this).
    pub fn magnitudes(&self, s: &State) -> Result<Vec<f64>, String> {
        let slots = self.slots(s, true)?;
        Ok(self
            .eqs
            .iter()
            .map(|terms| {
                terms.iter().map(|t| t.factors.iter().fold(t.k.abs(), |x, &(slot, e)| x * slots[slot].powi(e))).sum()
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::{Evaluator, State};
    use crate::{Limits, derive_file};

    /// Torques of another model, or parameter values of another length, are an error at every
    /// evaluation, naming the mismatch (another model's torques had panicked on an index, and
    /// too few values had given NaN silently: helper-65).
    #[test]
    fn values_or_torques_of_another_model_are_an_error() {
        let spec = |name: &str| {
            derive_file(
                &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs").join(name),
                &Limits::default(),
            )
            .unwrap()
        };
        let (one, five) = (spec("single_gyro.yaml"), spec("five_gyro.yaml"));
        let m = &one.derivation.model;
        let st = State { q: vec![0.1; 3], qd: vec![0.2; 3], qdd: vec![0.3; 3] };
        assert!(Evaluator::new(m, &one.derivation.tau, &m.param_values()).eval(&st).is_ok());
        let e = Evaluator::new(m, &five.derivation.tau, &m.param_values()).eval(&st).unwrap_err();
        assert!(e.contains("not this model's torques"), "{e}");
        // Three coordinates too, but more parameters (it had given NaN: helper-66).
        let gimbal = spec("passive_gimbal.yaml");
        assert!(gimbal.derivation.model.params.len() > m.params.len());
        let e = Evaluator::new(m, &gimbal.derivation.tau, &m.param_values()).eval(&st).unwrap_err();
        assert!(e.contains("not this model's torques"), "{e}");
        let few = &m.param_values()[..3];
        let e = Evaluator::new(m, &one.derivation.tau, few).magnitudes(&st).unwrap_err();
        assert_eq!(e, format!("3 parameter values for a model of {} parameters", m.params.len()));
    }
}
