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
//! The same machinery fits one coordinate on its own rate and acceleration (`size` without
//! `--coupling`: one [`Regressors`] per coordinate).
//!
//! The prescribed coordinates' motion is the motion file's in every design, so the regressors are
//! chosen and factored once ([`Regressors::new`]) and each design only solves against them
//! ([`Regressors::fit`]). A regressor that does not vary ([`varies`]: a coordinate held still,
//! one at a constant rate, also when the smoother leaves rounding in its derivatives) is left out
//! silently, as the one-coordinate fit leaves it out. One that is a combination of those before
//! it (rates first, then accelerations, in the coordinates' order) is left out with a warning
//! naming the combination, whose regressors' entries then carry its share; one nearly so is kept
//! with a warning that its entries are poorly separated. A window with few samples per regressor
//! is warned about.

use nalgebra::{DMatrix, DVector, Dyn, SVD};

/// A regressor whose part outside the span of the ones before it is below this fraction of its
/// norm is a combination of them, and left out.
pub const DEPENDENT: f64 = 1e-3;

/// A regressor whose independent part is below this fraction of its norm is nearly a combination
/// of the ones before it: whatever the linear fit misses (a cosine of the swing, a stop) is
/// amplified up to the inverse of that fraction in its entries and theirs, so it is warned about
/// (at one head frequency against 0.5001, 0.5005 and 0.502 Hz of another, its fraction 0.2 %,
/// 0.9 % and 3.6 %, a cross damping came out 51 %, 9 % and 1.4 % off).
pub const NEARLY_DEPENDENT: f64 = 0.1;

/// The fewest samples per regressor the fit is not warned about (fewer make it nearly an
/// interpolation, its unexplained share meaningless).
pub const SAMPLES_PER_REGRESSOR: usize = 10;

/// Whether a derivative whose rms over a window of `duration` s is `rms` varies its integral,
/// whose rms is `integral_rms`: by more than 1e-8 of it over the window (less is a constant, or
/// rounding from a smoother: a rate of 0.3 rad/s leaves 1e-10 rad/s^2 of Butterworth noise).
pub fn varies(integral_rms: f64, rms: f64, duration: f64) -> bool {
    rms > 0.0 && rms * duration > 1e-8 * integral_rms
}

/// Per analysed coordinate, a quantity sampled over the window.
type Series<'a> = &'a [Vec<f64>];

/// The regressors of the coupled fit over the analysed window, chosen and factored once.
pub struct Regressors {
    /// How many analysed coordinates there are (the matrices' size).
    n: usize,
    /// The regressors kept, as (position among the analysed coordinates, 0 for its rate or 1 for
    /// its acceleration).
    kept: Vec<(usize, usize)>,
    /// The kept regressors' norms (each column is scaled to unit norm before the SVD).
    norms: Vec<f64>,
    /// The rms over the window of every coordinate's rate and of its acceleration.
    rms: (Vec<f64>, Vec<f64>),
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
    /// The regressors of coordinates named `names`, whose positions `q[j]`, rates `qd[j]` and
    /// accelerations `qdd[j]` are sampled over the window of `duration` s; and the warnings of
    /// their choice (regressors left out or poorly separated, a short window), each starting
    /// with `what` (the flag, or the fit they concern).
    pub fn new(
        names: &[String],
        (q, qd, qdd): (Series, Series, Series),
        duration: f64,
        what: &str,
    ) -> (Regressors, Vec<String>) {
        let n = names.len();
        let label = |(j, k): (usize, usize)| format!("`{}_{}`", names[j], ["dot", "ddot"][k]);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let rms_of =
            |x: &[Vec<f64>]| -> Vec<f64> { x.iter().map(|c| (dot(c, c) / c.len().max(1) as f64).sqrt()).collect() };
        let (rq, rqd, rqdd) = (rms_of(q), rms_of(qd), rms_of(qdd));
        let column = |(j, k): (usize, usize)| if k == 0 { &qd[j] } else { &qdd[j] };
        let candidates: Vec<(usize, usize)> = (0..2)
            .flat_map(|k| (0..n).map(move |j| (j, k)))
            .filter(|&(j, k)| {
                let rate = varies(rq[j], rqd[j], duration);
                if k == 0 { rate } else { rate && varies(rqd[j], rqdd[j], duration) }
            })
            .collect();
        let samples = qd.first().map_or(0, Vec::len);
        let mut warnings = Vec::new();
        let short = samples <= candidates.len();
        if samples < SAMPLES_PER_REGRESSOR * candidates.len() {
            warnings.push(format!(
                "warning: {what}: the window holds {samples} samples for {} regressors (the moving coordinates' rates and accelerations): the fit is nearly an interpolation{}; give a longer window (at least {SAMPLES_PER_REGRESSOR} samples per regressor)",
                candidates.len(),
                if short { ", some regressors are left out for want of samples, and its unexplained shares say nothing" } else { " and its unexplained shares say little" }
            ));
        }
        let mut kept: Vec<(usize, usize)> = Vec::new();
        let mut norms: Vec<f64> = Vec::new();
        // An orthonormal basis of the kept regressors' span (modified Gram-Schmidt, twice).
        let mut basis: Vec<Vec<f64>> = Vec::new();
        for which in candidates {
            let x = column(which);
            let norm = dot(x, x).sqrt();
            let mut r: Vec<f64> = x.iter().map(|v| v / norm).collect();
            for _ in 0..2 {
                for b in &basis {
                    let p = dot(&r, b);
                    r.iter_mut().zip(b).for_each(|(r, b)| *r -= p * b);
                }
            }
            let rest = dot(&r, &r).sqrt();
            if rest < NEARLY_DEPENDENT && !short {
                // The combination of the kept regressors closest to it, its significant terms.
                let a = DMatrix::from_fn(samples, kept.len(), |i, c| column(kept[c])[i]);
                let coef: Vec<f64> = a
                    .svd(true, true)
                    .solve(&DVector::from_column_slice(x), 1e-12)
                    .map_or_else(|_| vec![0.0; kept.len()], |c| c.iter().copied().collect());
                let involved: Vec<(f64, String)> = coef
                    .iter()
                    .zip(&norms)
                    .zip(&kept)
                    .filter(|((v, xn), _)| (**v * **xn).abs() >= 1e-3 * norm)
                    .map(|((v, _), &w)| (*v, label(w)))
                    .collect();
                let combination = involved
                    .iter()
                    .map(|(v, l)| format!("{} {l}", crate::numbers::sig4(*v)))
                    .collect::<Vec<_>>()
                    .join(" + ");
                let names = involved.iter().map(|(_, l)| l.as_str()).collect::<Vec<_>>().join(", ");
                let change = "give the coordinates motions at clearly different frequencies (at one frequency, any phase makes the accelerations combinations of the rates)";
                if rest < DEPENDENT {
                    warnings.push(format!(
                        "warning: {what}: {} is, over the window, {combination} (to {} %), so the fit cannot tell its share from theirs: it is left out (its cells empty), and the entries of {} each carry its share too (each plus its coefficient here times the entry {} would have had); {change}",
                        label(which),
                        crate::numbers::sig4(100.0 * rest),
                        names,
                        label(which),
                    ));
                    continue;
                }
                warnings.push(format!(
                    "warning: {what}: {} is, over the window, {combination} but for {} % of it, so the fit separates their shares poorly: whatever the linear fit misses (see the unexplained shares) is amplified up to {} times in their entries, which may be far off; {change}",
                    label(which),
                    crate::numbers::sig4(100.0 * rest),
                    crate::numbers::sig4(1.0 / rest),
                ));
            } else if rest < DEPENDENT {
                continue;
            }
            basis.push(r.iter().map(|v| v / rest).collect());
            kept.push(which);
            norms.push(norm);
        }
        let svd = (!kept.is_empty()).then(|| {
            let x = DMatrix::from_fn(samples, kept.len(), |i, c| column(kept[c])[i] / norms[c]);
            let svd = x.clone().svd(true, true);
            (x, svd)
        });
        (Regressors { n, kept, norms, rms: (rqd, rqdd), svd }, warnings)
    }

    /// The rms over the window of every coordinate's rate, and of its acceleration.
    pub fn rms(&self) -> (&[f64], &[f64]) {
        (&self.rms.0, &self.rms.1)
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
