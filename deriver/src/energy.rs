//! Kinetic and potential energy of each body, and Rayleigh dissipation.
//!
//! `K_b = 1/2 m v.v + 1/2 w^T I w` with `v` the COM velocity, `w` the angular velocity in the
//! body's axes and `I` its inertia tensor about the COM in those axes (`1/2 (I_xx w_x^2 + I_yy
//! w_y^2 + I_zz w_z^2) + I_xy w_x w_y + I_xz w_x w_z + I_yz w_y w_z`, only the squares for
//! principal moments);
//! `P_b = -m g.r` with `g` the gravity vector and `r` the COM position in N
//! (so `P = m g h` for gravity along `-z`);
//! `R = 1/2 sum_i b_i qd_i^2`; the joints' springs store
//! `P_s = 1/2 sum_i k_i (q_i - r_i)^2` (`r_i` the spring's rest position, zero unless
//! given).

use crate::geom::dot;
use crate::kinematics::BodyKinematics;
use crate::model::{Coordinate, Model, PRODUCT_INDICES};
use crate::poly::{Poly, Var};
use crate::rational::Q;

/// One body's energies.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyEnergy {
    /// The body.
    pub body: usize,
    /// `1/2 m v.v`.
    pub translational: Poly,
    /// `1/2 w^T I w`.
    pub rotational: Poly,
    /// Total kinetic energy.
    pub kinetic: Poly,
    /// Gravitational potential energy.
    pub potential: Poly,
}

/// Computes a body's energies from its kinematics.
pub fn energies(model: &Model, kin: &BodyKinematics) -> BodyEnergy {
    let body = &model.bodies[kin.body];
    let half = Q::new(1, 2).unwrap_or(Q::ONE);
    let translational = (&body.mass * &dot(&kin.velocity_frame, &kin.velocity_frame)).scale(&half);
    let w = &kin.omega_body;
    // 1/2 w^T I w: the diagonal's squares halved, each product once (it stands twice in I).
    let squares: Vec<Poly> = (0..3).map(|i| (&body.inertia[i] * &(&w[i] * &w[i])).scale(&half)).collect();
    let cross: Vec<Poly> =
        PRODUCT_INDICES.iter().zip(&body.products).map(|(&(i, j), p)| p * &(&w[i] * &w[j])).collect();
    let rotational = Poly::sum(squares.iter().chain(&cross));
    let kinetic = &translational + &rotational;
    let potential = -&(&body.mass * &dot(&model.gravity, &kin.position));
    BodyEnergy { body: kin.body, translational, rotational, kinetic, potential }
}

/// The Rayleigh dissipation function `R = 1/2 sum b_i qd_i^2`.
pub fn rayleigh(model: &Model) -> Poly {
    half_weighted_squares(model, |c| c.damping.as_ref(), |i, _| Poly::var(Var::vel(i)))
}

/// The joints' elastic potential `P_s = 1/2 sum k_i (q_i - r_i)^2`, each spring at rest at
/// its rest position `r_i` (the coordinate's zero unless the spec gives one). A revolute
/// coordinate enters here as its angle itself (`Var::pos`), not through sin/cos: the spring
/// torque `k (q - r)` is linear in the angle.
pub fn elastic(model: &Model) -> Poly {
    half_weighted_squares(
        model,
        |c| c.stiffness.as_ref(),
        |i, c| {
            let q = Poly::var(Var::pos(i));
            match &c.rest {
                Some(r) => &q - r,
                None => q,
            }
        },
    )
}

/// `1/2 sum_i w_i x_i^2` over the coordinates with a weight `w_i` (`weight`), `x_i = var(i, c_i)`.
fn half_weighted_squares(
    model: &Model,
    weight: impl Fn(&Coordinate) -> Option<&Poly>,
    var: impl Fn(usize, &Coordinate) -> Poly,
) -> Poly {
    let half = Q::new(1, 2).unwrap_or(Q::ONE);
    let parts: Vec<Poly> = model
        .coords
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let w = weight(c)?;
            let x = var(i, c);
            Some((&(w * &x) * &x).scale(&half))
        })
        .collect();
    Poly::sum(parts.iter())
}
