//! Free (passive) coordinates for `gyrodyn replay --free C`: a coordinate the motion file does not
//! give is integrated from the equations instead, with no torque applied to it (the spec's damping
//! on it still acts), while the file's coordinates are prescribed. This is how a passive gimbal
//! answers a measured or planned head motion — the question a prototype is sized by.
//!
//! At each instant the free accelerations solve the free rows of the equations with their torque
//! zero, `M_ff qdd_f = -(M_fp qdd_p + h_f)`. `M` and `h` come from the torques themselves (the
//! torque at zero free acceleration, and at a unit one per free coordinate), so every params-file
//! override applies. The states `[q_f, qd_f]` are integrated by classical Runge–Kutta (RK4) at
//! steps of at most [`MAX_STEP_S`] within each interval of the motion file, the prescribed
//! coordinates interpolated linearly between its samples; the free coordinates start at rest at
//! zero (a wheel at its nominal rate).

use crate::Failure;
use crate::params::Torques;
use crate::replay::Motion;
use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::model::Model;
use nalgebra::{DMatrix, DVector};

/// The largest integration step (s). Within each interval of the motion file the step is the
/// interval divided into equal parts no longer than this.
pub const MAX_STEP_S: f64 = 1e-3;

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
    for &f in free {
        st.qdd[f] = 0.0;
    }
    let r = torques.eval(&st)?;
    let n = free.len();
    let mut mff = DMatrix::zeros(n, n);
    for (j, &fj) in free.iter().enumerate() {
        st.qdd[fj] = 1.0;
        let c = torques.eval(&st)?;
        st.qdd[fj] = 0.0;
        for (i, &fi) in free.iter().enumerate() {
            mff[(i, j)] = c[fi] - r[fi];
        }
    }
    let rhs = DVector::from_iterator(n, free.iter().map(|&f| -r[f]));
    let x = mff
        .clone()
        .lu()
        .solve(&rhs)
        .ok_or_else(|| format!("the mass matrix of the free coordinates is singular: {mff}"))?;
    if x.iter().any(|v| !v.is_finite()) {
        return Err("the free accelerations are not finite (a state or parameter too large for f64)".into());
    }
    Ok(x.iter().copied().collect())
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
    // The full state at time `t` in interval `i` (weight `w` of sample i + 1) with free state `y`.
    let at = |i: usize, w: f64, y: &[f64]| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let lerp = |v: &Vec<f64>| if i + 1 < v.len() { v[i] + w * (v[i + 1] - v[i]) } else { v[i] };
        let mut q: Vec<f64> = mo.q.iter().map(lerp).collect();
        let mut qd: Vec<f64> = mo.qd.iter().map(lerp).collect();
        let qdd: Vec<f64> = mo.qdd.iter().map(lerp).collect();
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
        // (The ratio's rounding must not add a step: 0.01 / 0.001 is 10.000000000000002.)
        let steps = (span / MAX_STEP_S * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        steps_total += steps;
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
            "note: `{}` is free: integrated from rest{} with no torque applied to it (its damping in the spec acts), RK4 at steps of at most {} s ({steps_total} steps)",
            c.name,
            if c.nominal_rate.is_some() { " at its nominal rate" } else { " at 0" },
            MAX_STEP_S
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
