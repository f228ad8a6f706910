//! 3-D vectors, rotation matrices and homogeneous transforms whose entries
//! are exact polynomials ([`Poly`]).

use crate::angle::Angle;
use crate::poly::Poly;
use crate::rational::Q;

/// A column vector of polynomials.
pub type Vec3 = [Poly; 3];

/// The zero vector.
pub fn vzero() -> Vec3 {
    [Poly::zero(), Poly::zero(), Poly::zero()]
}

/// A vector of exact constants.
pub fn vconst(v: [Q; 3]) -> Vec3 {
    v.map(Poly::constant)
}

/// Sum.
pub fn vadd(a: &Vec3, b: &Vec3) -> Vec3 {
    [&a[0] + &b[0], &a[1] + &b[1], &a[2] + &b[2]]
}

/// Difference.
pub fn vsub(a: &Vec3, b: &Vec3) -> Vec3 {
    [&a[0] - &b[0], &a[1] - &b[1], &a[2] - &b[2]]
}

/// Product with a scalar polynomial.
pub fn vscale(a: &Vec3, k: &Poly) -> Vec3 {
    [&a[0] * k, &a[1] * k, &a[2] * k]
}

/// Dot product.
pub fn dot(a: &Vec3, b: &Vec3) -> Poly {
    Poly::sum([&a[0] * &b[0], &a[1] * &b[1], &a[2] * &b[2]].iter())
}

/// Cross product.
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [&(&a[1] * &b[2]) - &(&a[2] * &b[1]), &(&a[2] * &b[0]) - &(&a[0] * &b[2]), &(&a[0] * &b[1]) - &(&a[1] * &b[0])]
}

/// True when every component is exactly zero.
pub fn vis_zero(a: &Vec3) -> bool {
    a.iter().all(Poly::is_zero)
}

/// A 3x3 matrix of polynomials, row major.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Mat3(pub [[Poly; 3]; 3]);

impl Mat3 {
    /// The identity.
    pub fn identity() -> Mat3 {
        Mat3::from_fn(|i, j| if i == j { Poly::one() } else { Poly::zero() })
    }

    /// Builds a matrix entry by entry.
    pub fn from_fn(f: impl Fn(usize, usize) -> Poly) -> Mat3 {
        Mat3(std::array::from_fn(|i| std::array::from_fn(|j| f(i, j))))
    }

    /// A matrix of exact constants.
    pub fn constant(m: [[i64; 3]; 3]) -> Mat3 {
        Mat3::from_fn(|i, j| Poly::int(m[i][j]))
    }

    /// Rotation about x by an exact angle.
    pub fn rot_x(a: &Angle) -> Mat3 {
        let (s, c) = a.sin_cos();
        let (z, o) = (Poly::zero(), Poly::one());
        Mat3([[o, z.clone(), z.clone()], [z.clone(), c.clone(), -&s], [z, s, c]])
    }

    /// Rotation about y by an exact angle.
    pub fn rot_y(a: &Angle) -> Mat3 {
        let (s, c) = a.sin_cos();
        let (z, o) = (Poly::zero(), Poly::one());
        Mat3([[c.clone(), z.clone(), s.clone()], [z.clone(), o, z.clone()], [-&s, z, c]])
    }

    /// Rotation about z by an exact angle.
    pub fn rot_z(a: &Angle) -> Mat3 {
        let (s, c) = a.sin_cos();
        let (z, o) = (Poly::zero(), Poly::one());
        Mat3([[c.clone(), -&s, z.clone()], [s, c, z.clone()], [z.clone(), z, o]])
    }

    /// Rotation about a coordinate axis (0 = x, 1 = y, 2 = z).
    pub fn rot_axis(axis: usize, a: &Angle) -> Mat3 {
        match axis {
            0 => Mat3::rot_x(a),
            1 => Mat3::rot_y(a),
            _ => Mat3::rot_z(a),
        }
    }

    /// Rotation by `angle` about an exact unit axis `u` (Rodrigues' formula:
    /// `R = c I + s [u]x + (1 - c) u u^T`).
    pub fn rot_about(u: &[Q; 3], angle: &Angle) -> Mat3 {
        let (s, c) = angle.sin_cos();
        let one_minus_c = &Poly::one() - &c;
        let uu = |i: usize| Poly::constant(u[i].clone());
        let skew = [[Poly::zero(), -&uu(2), uu(1)], [uu(2), Poly::zero(), -&uu(0)], [-&uu(1), uu(0), Poly::zero()]];
        Mat3::from_fn(|i, j| {
            let diag = if i == j { c.clone() } else { Poly::zero() };
            let outer = one_minus_c.scale(&(&u[i] * &u[j]));
            Poly::sum([diag, &s * &skew[i][j], outer].iter())
        })
    }

    /// Transpose (the inverse of a rotation).
    pub fn transpose(&self) -> Mat3 {
        Mat3::from_fn(|i, j| self.0[j][i].clone())
    }

    /// Matrix product.
    pub fn mul(&self, o: &Mat3) -> Mat3 {
        Mat3::from_fn(|i, j| Poly::sum((0..3).map(|k| &self.0[i][k] * &o.0[k][j]).collect::<Vec<_>>().iter()))
    }

    /// Matrix-vector product.
    pub fn apply(&self, v: &Vec3) -> Vec3 {
        std::array::from_fn(|i| Poly::sum((0..3).map(|k| &self.0[i][k] * &v[k]).collect::<Vec<_>>().iter()))
    }

    /// Column `j`.
    pub fn col(&self, j: usize) -> Vec3 {
        std::array::from_fn(|i| self.0[i][j].clone())
    }

    /// True when every entry is a time-invariant constant.
    pub fn is_time_invariant(&self) -> bool {
        self.0.iter().flatten().all(Poly::is_time_invariant)
    }

    /// True when `R^T R = I` and `det R = 1` hold exactly.
    pub fn is_rotation(&self) -> bool {
        self.transpose().mul(self) == Mat3::identity() && self.det() == Poly::one()
    }

    /// Determinant.
    pub fn det(&self) -> Poly {
        let m = &self.0;
        let t1 = &m[0][0] * &(&(&m[1][1] * &m[2][2]) - &(&m[1][2] * &m[2][1]));
        let t2 = &m[0][1] * &(&(&m[1][0] * &m[2][2]) - &(&m[1][2] * &m[2][0]));
        let t3 = &m[0][2] * &(&(&m[1][0] * &m[2][1]) - &(&m[1][1] * &m[2][0]));
        &(&t1 - &t2) + &t3
    }

    /// The entries as exact constants, if they all are.
    pub fn as_constants(&self) -> Option<[[Q; 3]; 3]> {
        let mut out: [[Q; 3]; 3] = Default::default();
        for (row, src) in out.iter_mut().zip(&self.0) {
            for (cell, p) in row.iter_mut().zip(src) {
                *cell = p.as_constant()?;
            }
        }
        Some(out)
    }
}

/// A proper rotation with exact rational entries that maps `z` onto the
/// exact unit vector `u` (`R * [0,0,1] = u`).
///
/// For coordinate axes the result is a signed permutation chosen so that the
/// DH tables come out as in the thesis (for `+x` it is the thesis's
/// `R_0^N = [[0,0,1],[0,-1,0],[1,0,0]]`; `+y` is `Rx(-pi/2)`). For other
/// rational unit vectors it is a Householder reflection composed with a
/// reflection, which stays rational.
pub fn align_z_to(u: &[Q; 3]) -> Mat3 {
    match axis_index(u) {
        Some((2, 1)) => Mat3::identity(),
        Some((2, _)) => Mat3::constant([[1, 0, 0], [0, -1, 0], [0, 0, -1]]),
        Some((0, 1)) => Mat3::constant([[0, 0, 1], [0, -1, 0], [1, 0, 0]]),
        Some((0, _)) => Mat3::constant([[0, 0, -1], [0, 1, 0], [1, 0, 0]]),
        Some((1, 1)) => Mat3::constant([[1, 0, 0], [0, 0, 1], [0, -1, 0]]),
        Some((_, _)) => Mat3::constant([[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
        None => {
            // H = I - 2 v v^T / (v.v) with v = e_z - u maps e_z to u; H has
            // det -1, so flip the x column: R = H diag(-1, 1, 1).
            let v = [-u[0].clone(), -u[1].clone(), &Q::ONE - &u[2]];
            let vv = &(&(&v[0] * &v[0]) + &(&v[1] * &v[1])) + &(&v[2] * &v[2]);
            let k = &Q::int(2) * &vv.recip().unwrap_or(Q::ONE);
            Mat3::from_fn(|i, j| {
                let h = &(if i == j { Q::ONE } else { Q::ZERO }) - &(&k * &(&v[i] * &v[j]));
                Poly::constant(if j == 0 { -h } else { h })
            })
        }
    }
}

/// `Some((axis, sign))` when `u` is exactly `sign * e_axis`.
pub fn axis_index(u: &[Q; 3]) -> Option<(usize, i32)> {
    let nz: Vec<usize> = (0..3).filter(|&i| !u[i].is_zero()).collect();
    match nz.as_slice() {
        [i] if u[*i].is_one() => Some((*i, 1)),
        [i] if u[*i].is_minus_one() => Some((*i, -1)),
        _ => None,
    }
}

/// A rigid transform `x -> rot * x + pos`.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Transform {
    /// Rotation part.
    pub rot: Mat3,
    /// Translation part.
    pub pos: Vec3,
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Transform {
        Transform { rot: Mat3::identity(), pos: vzero() }
    }

    /// A pure rotation.
    pub fn rotation(rot: Mat3) -> Transform {
        Transform { rot, pos: vzero() }
    }

    /// A pure translation.
    pub fn translation(pos: Vec3) -> Transform {
        Transform { rot: Mat3::identity(), pos }
    }

    /// The standard DH link transform `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
    pub fn dh(theta: &Angle, d: &Poly, a: &Poly, alpha: &Angle) -> Transform {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = alpha.sin_cos();
        let rot = Mat3([
            [ct.clone(), -&(&st * &ca), &st * &sa],
            [st.clone(), &ct * &ca, -&(&ct * &sa)],
            [Poly::zero(), sa, ca],
        ]);
        let pos = [a * &ct, a * &st, d.clone()];
        Transform { rot, pos }
    }

    /// Composition `self * o` (apply `o` first, then `self`).
    pub fn then(&self, o: &Transform) -> Transform {
        Transform { rot: self.rot.mul(&o.rot), pos: vadd(&self.rot.apply(&o.pos), &self.pos) }
    }

    /// Inverse of a rigid transform.
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        let p = rt.apply(&self.pos);
        Transform { rot: rt, pos: [-&p[0], -&p[1], -&p[2]] }
    }

    /// True for the identity.
    pub fn is_identity(&self) -> bool {
        self.rot == Mat3::identity() && vis_zero(&self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(i: usize, s: i64) -> [Q; 3] {
        let mut u = [Q::ZERO, Q::ZERO, Q::ZERO];
        u[i] = Q::int(s);
        u
    }

    #[test]
    fn alignments_are_rotations_mapping_z() {
        let mut cases: Vec<[Q; 3]> = Vec::new();
        for i in 0..3 {
            cases.push(unit(i, 1));
            cases.push(unit(i, -1));
        }
        let r = |n, d| Q::new(n, d).unwrap();
        cases.push([r(3, 5), r(4, 5), Q::ZERO]);
        cases.push([r(2, 3), r(-1, 3), r(2, 3)]);
        for u in cases {
            let m = align_z_to(&u);
            assert!(m.is_rotation(), "{u:?}");
            let z = vconst([Q::ZERO, Q::ZERO, Q::ONE]);
            assert_eq!(m.apply(&z), vconst(u.clone()));
        }
    }

    #[test]
    fn rodrigues_matches_elementary_rotations() {
        let a = Angle::coord(0);
        assert_eq!(Mat3::rot_about(&unit(0, 1), &a), Mat3::rot_x(&a));
        assert_eq!(Mat3::rot_about(&unit(1, 1), &a), Mat3::rot_y(&a));
        assert_eq!(Mat3::rot_about(&unit(2, 1), &a), Mat3::rot_z(&a));
        assert_eq!(Mat3::rot_about(&unit(2, -1), &a), Mat3::rot_z(&a.neg()));
        assert!(Mat3::rot_about(&[Q::new(3, 5).unwrap(), Q::ZERO, Q::new(4, 5).unwrap()], &a).is_rotation());
    }

    #[test]
    fn dh_transform_and_inverse() {
        let t = Transform::dh(
            &Angle::coord(0).add(&Angle::quarter_turns(1)),
            &Poly::var(crate::poly::Var::param(0)),
            &Poly::var(crate::poly::Var::param(1)),
            &Angle::quarter_turns(1),
        );
        assert!(t.rot.is_rotation());
        assert!(t.then(&t.inverse()).is_identity());
    }
}
