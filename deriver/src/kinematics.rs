//! Velocities of each body from its DH chain, by the geometric Jacobian.
//!
//! For joint `i` of a chain, with `z_{i-1}` and `O_{i-1}` the axis and
//! origin of the frame before the joint (from `T_{i-1}^0`) and `O_n` the
//! chain's end (the COM):
//!
//! * revolute: `J_v = z_{i-1} x (O_n - O_{i-1})`, `J_w = z_{i-1}`;
//! * prismatic: `J_v = z_{i-1}`, `J_w = 0`;
//!
//! `xi = J qd`. The linear velocity is rotated into N by the base rotation;
//! the angular velocity is moved to the last DH frame (the rotation block of
//! the velocity transformation matrix) and then to the body's principal axes.

use crate::chains::{Chain, link_products};
use crate::geom::{Transform, Vec3, cross, vadd, vscale, vsub, vzero};
use crate::model::{JointKind, Model};
use crate::poly::{Poly, Var};
use crate::rational::Q;

/// One column of a geometric Jacobian (in DH frame 0).
#[derive(Clone, Debug, PartialEq)]
pub struct JacobianColumn {
    /// The coordinate.
    pub coord: usize,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Linear part.
    pub jv: Vec3,
    /// Angular part.
    pub jw: Vec3,
}

/// Everything the derivation computes about one body's motion.
///
/// The velocities used for the energies are expressed in the chain's last
/// DH frame: the Jacobian column of joint `k` there is
/// `(R_n^{k-1})^T (z x p)` with `p` the end's position in frame `k-1`, both
/// from the backward product `A_k ... A_n`, so it involves only the joints
/// after `k`. `|v|^2` is the same in every frame, but in the last frame it
/// never contains the angles that cannot change it (a yaw about gravity,
/// say), so far fewer terms are formed and cancelled. The base-frame
/// Jacobian and `v^N` of the thesis's presentation are computed on demand by
/// [`base_frame`] for the `--steps` report.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyKinematics {
    /// The body.
    pub body: usize,
    /// `A_i^{i-1}` of every link.
    pub a: Vec<Transform>,
    /// `T_i^0` after every link.
    pub t: Vec<Transform>,
    /// The Jacobian in the last DH frame, one column per joint in chain order.
    pub jacobian_frame: Vec<JacobianColumn>,
    /// COM position in N.
    pub position: Vec3,
    /// COM velocity in the last DH frame.
    pub velocity_frame: Vec3,
    /// Angular velocity in the last DH frame.
    pub omega_frame: Vec3,
    /// Angular velocity in the body's principal axes.
    pub omega_body: Vec3,
}

/// The thesis's base-frame presentation of a body's motion.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseKinematics {
    /// The geometric Jacobian in DH frame 0, one column per joint.
    pub jacobian: Vec<JacobianColumn>,
    /// COM velocity in N (`R_0^N J_v qd`).
    pub velocity: Vec3,
    /// Angular velocity in DH frame 0 (`J_w qd`).
    pub omega0: Vec3,
}

fn sum_columns(cols: &[JacobianColumn]) -> (Vec3, Vec3) {
    let mut v = vzero();
    let mut w = vzero();
    for col in cols {
        let qd = Poly::var(Var::vel(col.coord));
        v = vadd(&v, &vscale(&col.jv, &qd));
        w = vadd(&w, &vscale(&col.jw, &qd));
    }
    (v, w)
}

/// Computes a body's kinematics from its chain.
pub fn kinematics(_model: &Model, chain: &Chain) -> BodyKinematics {
    let a: Vec<Transform> = chain.links.iter().map(|l| l.transform()).collect();
    let t = link_products(chain);
    let end = t.last().cloned().unwrap_or_else(Transform::identity);
    // Backward products: after[k] = A_k ... A_n maps frame k-1 to frame n.
    let mut after = vec![Transform::identity(); a.len() + 1];
    for k in (0..a.len()).rev() {
        after[k] = a[k].then(&after[k + 1]);
    }
    let mut jacobian_frame = Vec::new();
    for (k, link) in chain.links.iter().enumerate() {
        let Some((coord, kind, sign)) = link.joint() else {
            continue;
        };
        // In frame k-1 the joint axis is z and the end sits at after[k].pos;
        // rotate both into frame n with (R_n^{k-1})^T.
        let rt = after[k].rot.transpose();
        let z = rt.col(2);
        let s = Poly::constant(Q::int(sign));
        let (jv, jw) = match kind {
            JointKind::Revolute => {
                let zxp = cross(&[Poly::zero(), Poly::zero(), Poly::one()], &after[k].pos);
                (vscale(&rt.apply(&zxp), &s), vscale(&z, &s))
            }
            JointKind::Prismatic => (vscale(&z, &s), vzero()),
        };
        jacobian_frame.push(JacobianColumn { coord, kind, jv, jw });
    }
    let (velocity_frame, omega_frame) = sum_columns(&jacobian_frame);
    let position = chain.base.then(&end).pos;
    let omega_body = chain.to_body.apply(&omega_frame);
    BodyKinematics { body: chain.body, a, t, jacobian_frame, position, velocity_frame, omega_frame, omega_body }
}

/// The geometric Jacobian in DH frame 0 (`z_{i-1} x (O_n - O_{i-1})`, `z_{i-1}`),
/// `v^N` and `omega^0`, as the thesis presents them.
pub fn base_frame(chain: &Chain, kin: &BodyKinematics) -> BaseKinematics {
    let end = kin.t.last().cloned().unwrap_or_else(Transform::identity);
    let on = end.pos.clone();
    let mut jacobian = Vec::new();
    for (k, link) in chain.links.iter().enumerate() {
        let Some((coord, kind, sign)) = link.joint() else {
            continue;
        };
        let prev = if k == 0 { Transform::identity() } else { kin.t[k - 1].clone() };
        let z = prev.rot.col(2);
        let s = Poly::constant(Q::int(sign));
        let (jv, jw) = match kind {
            JointKind::Revolute => (vscale(&cross(&z, &vsub(&on, &prev.pos)), &s), vscale(&z, &s)),
            JointKind::Prismatic => (vscale(&z, &s), vzero()),
        };
        jacobian.push(JacobianColumn { coord, kind, jv, jw });
    }
    let (v0, omega0) = sum_columns(&jacobian);
    BaseKinematics { jacobian, velocity: chain.base.rot.apply(&v0), omega0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both Jacobians describe one motion: the base-frame velocity is the time
    /// derivative of the COM position, the frame velocity is its rotation, and
    /// the angular velocities agree.
    #[test]
    fn frame_and_base_jacobians_agree_with_the_position_rate() {
        let spec = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
        for name in ["single_gyro.yaml", "head3_gyro.yaml", "trunk_translation.yaml", "two_gyro_tilted.yaml"] {
            let m = crate::spec::load_spec(&spec.join(name), &crate::Limits::default()).unwrap();
            let revolute = m.revolute();
            for chain in crate::chains::build_chains(&m) {
                let k = kinematics(&m, &chain);
                let b = base_frame(&chain, &k);
                let rate: Vec3 = std::array::from_fn(|i| k.position[i].time_derivative(&revolute));
                assert_eq!(b.velocity, rate, "{name}: J_v qd is d/dt of the COM position");
                let end = k.t.last().cloned().unwrap_or_else(Transform::identity);
                let r = chain.base.rot.mul(&end.rot);
                assert_eq!(r.apply(&k.velocity_frame), rate, "{name}: frame velocity rotated into N");
                assert_eq!(end.rot.transpose().apply(&b.omega0), k.omega_frame, "{name}: angular velocities");
            }
        }
    }
}
