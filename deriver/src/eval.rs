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
    /// (SI, indexed like `model.params`).
    pub fn new(model: &Model, tau: &[Poly], params: &[f64]) -> Evaluator {
        let n = model.coords.len();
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
                                k *= constant_value(params, v).powi(e as i32);
                            } else {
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
        Evaluator { n, eqs }
    }

    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The state's factor values by slot (`q`, `sin q`, `cos q`, `qd`,
    /// `qdd`), their magnitudes when `abs`; fails when a state vector's
    /// length is not the number of coordinates.
    fn slots(&self, s: &State, abs: bool) -> Result<Vec<f64>, String> {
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
