//! Free (passive) coordinates for `gyrodyn replay --free C`: a coordinate the motion file does not
//! give is integrated from the equations instead, with no torque applied to it (the spec's damping and spring
//! on it still act), while the file's coordinates are prescribed. This is how a passive gimbal
//! answers a measured or planned head motion — the question a prototype is sized by.
//!
//! At each instant the free accelerations solve the free rows of the equations with their torque
//! zero, `M_ff qdd_f = -(M_fp qdd_p + h_f)`. `M` and `h` come from the torques themselves (the
//! torque at zero free acceleration, and at a unit one per free coordinate), so every params-file
//! override applies; a mass matrix of the free coordinates that is not positive definite (a
//! params file's groups) is refused. The states `[q_f, qd_f]` are integrated by classical
//! Runge–Kutta (RK4) within each interval of the motion file, at steps of at most [`MAX_STEP_S`]
//! and at most [`STEP_PER_RATE`] over the fastest rate of the free dynamics there (damping over
//! inertia, the square root of stiffness over inertia: RK4 is unstable beyond 2.8 / rate, and a
//! strongly damped light gimbal has rates of thousands per second). The prescribed coordinates
//! are interpolated between the file's samples by cubic Hermite polynomials (positions from
//! their values and rates, rates from theirs and their accelerations; accelerations linearly).
//! The free coordinates start at rest at zero (a wheel at its nominal rate).

use crate::Failure;
use crate::params::Torques;
use crate::replay::Motion;
use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::model::Model;
use nalgebra::{DMatrix, DVector};

/// The largest integration step (s). Within each interval of the motion file the step is the
/// interval divided into equal parts no longer than this (and [`STEP_PER_RATE`]).
pub const MAX_STEP_S: f64 = 1e-3;

/// The step times the fastest rate of the free dynamics may not exceed (RK4's stability bound on
/// a decaying mode is 2.8; 0.5 keeps its error small).
pub const STEP_PER_RATE: f64 = 0.5;

/// The most integration steps one run may take: beyond, the free dynamics are too stiff for an
/// explicit integrator at any reasonable cost.
pub const MAX_STEPS: usize = 20_000_000;

/// The free rows' torques at `st` with the free accelerations zero, and the free coordinates'
/// mass matrix, factored (refused when not positive definite).
fn free_rows(
    torques: &Torques,
    free: &[usize],
    st: &mut State,
) -> Result<(Vec<f64>, nalgebra::Cholesky<f64, nalgebra::Dyn>), String> {
    if st.q.iter().chain(&st.qd).any(|v| !v.is_finite()) {
        return Err("the free motion diverged (a state is not finite)".into());
    }
    for &f in free {
        st.qdd[f] = 0.0;
    }
    let r = torques.eval(st)?;
    let n = free.len();
    let mut mff = DMatrix::zeros(n, n);
    for (j, &fj) in free.iter().enumerate() {
        st.qdd[fj] = 1.0;
        let c = torques.eval(st)?;
        st.qdd[fj] = 0.0;
        for (i, &fi) in free.iter().enumerate() {
            mff[(i, j)] = c[fi] - r[fi];
        }
    }
    let chol = mff.clone().cholesky().ok_or_else(|| {
        format!(
            "the mass matrix of the free coordinates is not positive definite (a params file's groups?): {}",
            compact(&mff)
        )
    })?;
    Ok((r, chol))
}

/// The accelerations of the free coordinates `free` at `q`, `qd` with the prescribed ones at
/// `qdd` (its free entries are ignored).
fn free_accelerations(
    torques: &Torques,
    free: &[usize],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>, String> {
    let mut st = State { q: q.to_vec(), qd: qd.to_vec(), qdd: qdd.to_vec() };
    let (r, chol) = free_rows(torques, free, &mut st)?;
    let rhs = DVector::from_iterator(free.len(), free.iter().map(|&f| -r[f]));
    let x = chol.solve(&rhs);
    if x.iter().any(|v| !v.is_finite()) {
        return Err("the free accelerations are not finite (a state or parameter too large for f64)".into());
    }
    Ok(x.iter().copied().collect())
}

/// A small matrix on one line: `[[a, b], [c, d]]`.
fn compact(a: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..a.nrows())
        .map(|i| format!("[{}]", a.row(i).iter().map(|v| format!("{v:.4e}")).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The fastest rate (1/s) of the free dynamics at a state: the spectral radius of
/// `M_ff^-1 d(tau_f)/d(qd_f)` (damping) and the square root of that of `M_ff^-1 d(tau_f)/d(q_f)`
/// (stiffness), bounded by the largest absolute row sums, from differences of the torques.
fn fastest_rate(torques: &Torques, free: &[usize], q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<f64, String> {
    let n = free.len();
    let mut st = State { q: q.to_vec(), qd: qd.to_vec(), qdd: qdd.to_vec() };
    let (r, chol) = free_rows(torques, free, &mut st)?;
    let mut jacobian = |velocity: bool| -> Result<DMatrix<f64>, String> {
        let mut d = DMatrix::zeros(n, n);
        for (j, &fj) in free.iter().enumerate() {
            let slot = if velocity { &mut st.qd[fj] } else { &mut st.q[fj] };
            let x = *slot;
            let e = 1e-6 * x.abs().max(1.0);
            *slot = x + e;
            let c = torques.eval(&st)?;
            if velocity {
                st.qd[fj] = x
            } else {
                st.q[fj] = x
            }
            for (i, &fi) in free.iter().enumerate() {
                d[(i, j)] = (c[fi] - r[fi]) / e;
            }
        }
        Ok(chol.solve(&d))
    };
    let radius = |a: &DMatrix<f64>| (0..n).map(|i| a.row(i).iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let damping = radius(&jacobian(true)?);
    let stiffness = radius(&jacobian(false)?).sqrt();
    Ok(damping.max(stiffness))
}

/// Replaces the motion of the coordinates `free` (indices) by their free response to the others;
/// returns notes and warnings for stderr. `file` names the motion file in messages.
pub fn integrate(
    mo: &mut Motion,
    free: &[usize],
    torques: &Torques,
    m: &Model,
    file: &str,
) -> Result<Vec<String>, Failure> {
    let fail = |t: f64, e: String| {
        Failure::input(format!("{file}: error: at t = {t} s, while integrating the free coordinates: {e}"))
    };
    let k = mo.time.len();
    let mut y: Vec<f64> =
        free.iter().map(|_| 0.0).chain(free.iter().map(|&f| m.coords[f].nominal_rate.unwrap_or(0.0))).collect();
    let nf = free.len();
    // The full state at weight `w` of interval `i` (0 at sample i, 1 at sample i + 1) with free
    // state `y`: prescribed positions and rates by cubic Hermite, accelerations linearly.
    let at = |i: usize, w: f64, y: &[f64]| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let j = (i + 1).min(k - 1);
        let span = mo.time[j] - mo.time[i];
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * w) * (1.0 - w) * (1.0 - w),
            w * (1.0 - w) * (1.0 - w),
            w * w * (3.0 - 2.0 * w),
            w * w * (w - 1.0),
        );
        let hermite = |v: &Vec<f64>, d: &Vec<f64>| h00 * v[i] + h10 * span * d[i] + h01 * v[j] + h11 * span * d[j];
        let mut q: Vec<f64> = mo.q.iter().zip(&mo.qd).map(|(v, d)| hermite(v, d)).collect();
        let mut qd: Vec<f64> = mo.qd.iter().zip(&mo.qdd).map(|(v, d)| hermite(v, d)).collect();
        let qdd: Vec<f64> = mo.qdd.iter().map(|v| v[i] + w * (v[j] - v[i])).collect();
        for (j, &f) in free.iter().enumerate() {
            q[f] = y[j];
            qd[f] = y[nf + j];
        }
        (q, qd, qdd)
    };
    let deriv = |i: usize, w: f64, y: &[f64]| -> Result<Vec<f64>, String> {
        let (q, qd, qdd) = at(i, w, y);
        let a = free_accelerations(torques, free, &q, &qd, &qdd)?;
        Ok(y[nf..].iter().copied().chain(a).collect())
    };
    let mut out_q = vec![vec![0.0; k]; nf];
    let mut out_qd = vec![vec![0.0; k]; nf];
    let mut out_qdd = vec![vec![0.0; k]; nf];
    let mut steps_total = 0usize;
    let mut fastest = 0.0f64;
    for i in 0..k {
        let a = deriv(i, 0.0, &y).map_err(|e| fail(mo.time[i], e))?;
        for j in 0..nf {
            out_q[j][i] = y[j];
            out_qd[j][i] = y[nf + j];
            out_qdd[j][i] = a[nf + j];
        }
        if i + 1 == k {
            break;
        }
        let span = mo.time[i + 1] - mo.time[i];
        let (q, qd, qdd) = at(i, 0.0, &y);
        let rate = fastest_rate(torques, free, &q, &qd, &qdd).map_err(|e| fail(mo.time[i], e))?;
        fastest = fastest.max(rate);
        let max_step = if rate > 0.0 { MAX_STEP_S.min(STEP_PER_RATE / rate) } else { MAX_STEP_S };
        // (The ratio's rounding must not add a step: 0.01 / 0.001 is 10.000000000000002.)
        let steps = (span / max_step * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        steps_total += steps;
        if steps_total > MAX_STEPS {
            return Err(fail(
                mo.time[i],
                format!(
                    "the free dynamics are too stiff for this integrator: their fastest rate is {rate:.3e} per second (damping or stiffness over inertia), which needs steps under {:.1e} s, over {MAX_STEPS} steps in all; check the free coordinates' damping and inertia",
                    STEP_PER_RATE / rate
                ),
            ));
        }
        let h = span / steps as f64;
        for s in 0..steps {
            let (w0, wh, w1) =
                (s as f64 / steps as f64, (s as f64 + 0.5) / steps as f64, (s + 1) as f64 / steps as f64);
            let t = mo.time[i] + s as f64 * h;
            let add = |y: &[f64], k: &[f64], c: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + c * b).collect() };
            let k1 = deriv(i, w0, &y).map_err(|e| fail(t, e))?;
            let k2 = deriv(i, wh, &add(&y, &k1, h / 2.0)).map_err(|e| fail(t, e))?;
            let k3 = deriv(i, wh, &add(&y, &k2, h / 2.0)).map_err(|e| fail(t, e))?;
            let k4 = deriv(i, w1, &add(&y, &k3, h)).map_err(|e| fail(t, e))?;
            for (j, v) in y.iter_mut().enumerate() {
                *v += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            if y.iter().any(|v| !v.is_finite()) {
                return Err(fail(t, "the free motion diverged (not finite)".into()));
            }
        }
    }
    let mut notes = Vec::new();
    for (j, &f) in free.iter().enumerate() {
        let c = &m.coords[f];
        mo.q[f] = std::mem::take(&mut out_q[j]);
        mo.qd[f] = std::mem::take(&mut out_qd[j]);
        mo.qdd[f] = std::mem::take(&mut out_qdd[j]);
        notes.push(format!(
            "note: `{}` is free: integrated from rest{} with no torque applied to it (the spec's damping and spring on it act), RK4 in {steps_total} steps of at most {} s (the free dynamics' fastest rate: {:.3e} per second)",
            c.name,
            if c.nominal_rate.is_some() { " at its nominal rate" } else { " at 0" },
            MAX_STEP_S,
            fastest
        ));
        // Stops are not modelled: say where the free motion leaves the spec's travel.
        if let Some((lo, hi)) = c.limits
            && let Some(i) = mo.q[f].iter().position(|v| *v < lo || *v > hi)
        {
            let span = if c.is_revolute() {
                format!("[{lo:.4}, {hi:.4}] rad ([{:.1}, {:.1}] deg)", lo.to_degrees(), hi.to_degrees())
            } else {
                format!("[{lo:.4}, {hi:.4}] m")
            };
            notes.push(format!(
                "warning: {file}: the free `{}` leaves its limits {span} at t = {:.3} s (at {:.4}); stops are not modelled, so from there on this is the motion without them",
                c.name, mo.time[i], mo.q[f][i]
            ));
        }
    }
    Ok(notes)
}
