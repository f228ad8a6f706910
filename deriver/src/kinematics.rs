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
#[derive(Clone, Debug, PartialEq)]
pub struct BodyKinematics {
    /// The body.
    pub body: usize,
    /// `A_i^{i-1}` of every link.
    pub a: Vec<Transform>,
    /// `T_i^0` after every link.
    pub t: Vec<Transform>,
    /// The Jacobian, one column per joint in chain order.
    pub jacobian: Vec<JacobianColumn>,
    /// COM position in N.
    pub position: Vec3,
    /// COM velocity in N.
    pub velocity: Vec3,
    /// Angular velocity in DH frame 0.
    pub omega0: Vec3,
    /// Angular velocity in the last DH frame.
    pub omega_frame: Vec3,
    /// Angular velocity in the body's principal axes.
    pub omega_body: Vec3,
}

/// Computes a body's kinematics from its chain.
pub fn kinematics(_model: &Model, chain: &Chain) -> BodyKinematics {
    let a: Vec<Transform> = chain.links.iter().map(|l| l.transform()).collect();
    let t = link_products(chain);
    let end = t.last().cloned().unwrap_or_else(Transform::identity);
    let on = end.pos.clone();
    let mut jacobian = Vec::new();
    for (k, link) in chain.links.iter().enumerate() {
        let Some((coord, kind, sign)) = link.joint() else {
            continue;
        };
        let prev = if k == 0 { Transform::identity() } else { t[k - 1].clone() };
        let z = prev.rot.col(2);
        let s = Poly::constant(Q::int(sign));
        let (jv, jw) = match kind {
            JointKind::Revolute => (vscale(&cross(&z, &vsub(&on, &prev.pos)), &s), vscale(&z, &s)),
            JointKind::Prismatic => (vscale(&z, &s), vzero()),
        };
        jacobian.push(JacobianColumn { coord, kind, jv, jw });
    }
    let mut v0 = vzero();
    let mut w0 = vzero();
    for col in &jacobian {
        let qd = Poly::var(Var::vel(col.coord));
        v0 = vadd(&v0, &vscale(&col.jv, &qd));
        w0 = vadd(&w0, &vscale(&col.jw, &qd));
    }
    let position = chain.base.then(&end).pos;
    let velocity = chain.base.rot.apply(&v0);
    let omega_frame = end.rot.transpose().apply(&w0);
    let omega_body = chain.to_body.apply(&omega_frame);
    BodyKinematics { body: chain.body, a, t, jacobian, position, velocity, omega0: w0, omega_frame, omega_body }
}
