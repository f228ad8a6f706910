//! `gyrodyn size --coupling`: the gyroscopic torque on each prescribed coordinate fitted on the
//! rates and accelerations of all of them, `g_p ~ sum_j C_pj q_dot_j + J_pj q_ddot_j` — the
//! damping matrix `C` and the apparent-inertia matrix `J` the wheels add at the neck.
//!
//! Without `--coupling`, `size` fits `g_p` on coordinate `p`'s own rate and acceleration, which
//! is all there is when one coordinate moves. With several moving, a gyroscope's torque is mostly
//! across axes (a wheel spinning about `z` answers a pitch rate with a roll torque), and the
//! matrices say how much: `C`'s symmetric part dissipates (`q_dot^T C q_dot` is the power taken),
//! its antisymmetric part is the workless gyroscopic coupling.
//!
//! The prescribed coordinates' motion is the motion file's in every design, so the regressors are
//! chosen and factored once ([`Regressors::new`]) and each design only solves against them
//! ([`Regressors::fit`]). A regressor zero throughout the window (a coordinate held still, one at
//! a constant rate) is left out silently, as the one-coordinate fit leaves it out; one that is a
//! combination of those before it (rates first, then accelerations, in the coordinates' order)
//! is left out with a warning naming it, since the data cannot tell its share from theirs.

use nalgebra::{DMatrix, DVector, Dyn, SVD};

/// A regressor whose part outside the span of the ones before it is below this fraction of its
/// norm is a combination of them (0.1 %: at that point the fitted entries would be ratios of
/// rounding and model error).
pub const DEPENDENT: f64 = 1e-3;

/// The regressors of the coupled fit over the analysed window, chosen and factored once.
pub struct Regressors {
    /// How many analysed coordinates there are (the matrices' size).
    n: usize,
    /// The regressors kept, as (position among the analysed coordinates, 0 for its rate or 1 for
    /// its acceleration).
    kept: Vec<(usize, usize)>,
    /// The kept regressors' norms (each column is scaled to unit norm before the SVD).
    norms: Vec<f64>,
    /// The scaled kept regressors, a column each, and their SVD (`None` when none is kept).
    svd: Option<(DMatrix<f64>, SVD<f64, Dyn, Dyn>)>,
}

/// What [`Regressors::fit`] finds for one coordinate's gyroscopic torque.
pub struct Fit {
    /// `C_pj` per analysed coordinate `j` (`None`: its rate left out).
    pub damping: Vec<Option<f64>>,
    /// `J_pj` per analysed coordinate `j` (`None`: its acceleration left out).
    pub inertia: Vec<Option<f64>>,
    /// The share of the torque's sum of squares the fit leaves (`None`: no torque, or nothing to
    /// fit it on).
    pub unexplained: Option<f64>,
}

impl Regressors {
    /// The regressors of coordinates named `names`, whose rates `qd[j]` and accelerations
    /// `qdd[j]` are sampled over the window; and a warning per regressor left out as a
    /// combination of others.
    pub fn new(names: &[String], qd: &[Vec<f64>], qdd: &[Vec<f64>]) -> (Regressors, Vec<String>) {
        let n = names.len();
        let label = |(j, k): (usize, usize)| format!("`{}_{}`", names[j], ["dot", "ddot"][k]);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut kept: Vec<(usize, usize)> = Vec::new();
        let mut norms = Vec::new();
        // An orthonormal basis of the kept regressors' span (modified Gram-Schmidt, twice).
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let mut warnings = Vec::new();
        for which in (0..2).flat_map(|k| (0..n).map(move |j| (j, k))) {
            let x = if which.1 == 0 { &qd[which.0] } else { &qdd[which.0] };
            let norm = dot(x, x).sqrt();
            if norm == 0.0 {
                continue;
            }
            let mut r: Vec<f64> = x.iter().map(|v| v / norm).collect();
            for _ in 0..2 {
                for b in &basis {
                    let p = dot(&r, b);
                    r.iter_mut().zip(b).for_each(|(r, b)| *r -= p * b);
                }
            }
            let rest = dot(&r, &r).sqrt();
            if rest < DEPENDENT {
                let before: Vec<String> = kept.iter().map(|&w| label(w)).collect();
                warnings.push(format!(
                    "warning: --coupling: {} is, over the window, a combination of {} (to {} %), so the fit cannot tell its share from theirs: it is left out (its cells empty); give the coordinates motions that differ (of two at one frequency a quarter period apart, one's rate is the other's acceleration, to a factor)",
                    label(which),
                    before.join(", "),
                    100.0 * DEPENDENT
                ));
                continue;
            }
            basis.push(r.iter().map(|v| v / rest).collect());
            kept.push(which);
            norms.push(norm);
        }
        let svd = (!kept.is_empty()).then(|| {
            let rows = qd.first().map_or(0, Vec::len);
            let x = DMatrix::from_fn(rows, kept.len(), |i, c| {
                let (j, k) = kept[c];
                (if k == 0 { qd[j][i] } else { qdd[j][i] }) / norms[c]
            });
            let svd = x.clone().svd(true, true);
            (x, svd)
        });
        (Regressors { n, kept, norms, svd }, warnings)
    }

    /// The least-squares fit of `g` (sampled as the regressors are) on the kept regressors.
    pub fn fit(&self, g: &[f64]) -> Fit {
        let mut damping = vec![None; self.n];
        let mut inertia = vec![None; self.n];
        let gg: f64 = g.iter().map(|v| v * v).sum();
        let Some((x, svd)) = &self.svd else {
            return Fit { damping, inertia, unexplained: None };
        };
        let b = DVector::from_column_slice(g);
        // The kept columns are independent to DEPENDENT, so no singular value is below ~1e-3.
        let Ok(beta) = svd.solve(&b, 1e-12) else {
            return Fit { damping, inertia, unexplained: None };
        };
        for (c, &(j, k)) in self.kept.iter().enumerate() {
            let v = Some(beta[c] / self.norms[c]);
            if k == 0 {
                damping[j] = v;
            } else {
                inertia[j] = v;
            }
        }
        let unexplained = (gg > 0.0).then(|| {
            let fitted = x * &beta;
            let res: f64 = g.iter().zip(fitted.iter()).map(|(g, f)| (g - f) * (g - f)).sum();
            res / gg
        });
        Fit { damping, inertia, unexplained }
    }
}
