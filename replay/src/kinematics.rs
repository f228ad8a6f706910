//! Joint angles of the rig from the tracker's sensor orientations and positions.
//!
//! # The sensors are 5-DOF
//! The Aurora sensors on this rig report a full Euler triple, but the roll about each sensor's own
//! coil axis is not measured (with the motor off the coil axis, the third column of
//! `R = Rz Ry Rx`, is stable to 2e-5 while the other two columns wander by 1e-3 and jump from
//! one experiment to the next). Only the coil axis `u` ([`sensor_axis`]) and the position are
//! used.
//!
//! # Head angle phi
//! The board turns about a fixed axis `n`. A unit vector fixed in the skull (sensor1's coil
//! axis) then turns about `n`, and sensor1's position moves on a circle about `n`: both move
//! tangentially, perpendicular to `n`. [`fit_rotation_axis`] takes `n` as the normalised cross
//! product of the principal directions of motion of the two (they are ~50 degrees apart on this
//! rig, so the cross product is well conditioned), signed by a hint. `phi` is then the angle of
//! `u1`'s projection on the plane perpendicular to `n`, measured from its direction in the static
//! window ([`angle_about_axis`]); it does not need the landmark distances, and it is exact for
//! any tilt of `u1` against `n` (only the projection's length, here ~0.95, scales the noise).
//!
//! The check against the positions is [`fit_circle_about_axis`]: given `phi`, sensor1's position
//! must be `c + R(n, phi) (p0 - c)` for a fixed centre `c` and start point `p0`, a linear
//! least-squares problem; its residual and the radius show whether orientation and position agree
//! (on the thesis data: radius 197–211 mm, the same centre in every experiment to a few mm, rms
//! residual 1.6–2.9 mm, which is the motor's electromagnetic noise).
//!
//! # Cage angles
//! Sensor2's coil axis is rotated back into the head frame (`R(n, -phi) u2`); its angle about any
//! head-fixed axis `g` relative to the static window is [`relative_angle`]. About `g = n` it is
//! the cage's roll relative to the skull. About the model's gimbal axis (the head's lateral axis)
//! it would be the precession alpha, but only when the coil axis is not parallel to `g`;
//! [`observability`] returns `|u x g|`, the factor by which the angle's signal is scaled (0 =
//! unobservable).

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result, check_len};

/// Iteration cap of the eigen- and singular-value decompositions (nalgebra's default loops until
/// convergence, which never comes on degenerate input).
pub const MAX_ITERATIONS: usize = 10_000;
/// Rotation matrix `Rz(rz) * Ry(ry) * Rx(rx)` from Euler angles in degrees (the Aurora export's
/// convention).
pub fn euler_zyx_deg(rz: f64, ry: f64, rx: f64) -> Matrix3<f64> {
    let (sz, cz) = rz.to_radians().sin_cos();
    let (sy, cy) = ry.to_radians().sin_cos();
    let (sx, cx) = rx.to_radians().sin_cos();
    let mz = Matrix3::new(cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0);
    let my = Matrix3::new(cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy);
    let mx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx);
    mz * my * mx
}

/// The sensor's coil axis in the tracker frame: the third column of [`euler_zyx_deg`].
pub fn sensor_axis(rz: f64, ry: f64, rx: f64) -> Vector3<f64> {
    euler_zyx_deg(rz, ry, rx).column(2).into_owned()
}

/// Rodrigues rotation of `v` by `angle` (rad) about the unit vector `axis`.
pub fn rotate_about(axis: &Vector3<f64>, angle: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// Mean of a set of vectors (zero vector if empty).
pub fn mean_vector(v: &[Vector3<f64>]) -> Vector3<f64> {
    if v.is_empty() {
        return Vector3::zeros();
    }
    v.iter().sum::<Vector3<f64>>() / v.len() as f64
}

/// Unit direction of largest spread of a point cloud (principal eigenvector of its covariance),
/// with its standard deviations along the three principal directions (descending).
pub fn principal_direction(points: &[Vector3<f64>]) -> Result<(Vector3<f64>, [f64; 3])> {
    if points.len() < 3 {
        return Err(Error::NotEnoughData("principal direction needs at least 3 points".into()));
    }
    if points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite())) {
        return Err(Error::InvalidArgument("principal direction: a point is not finite".into()));
    }
    let m = mean_vector(points);
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p - m;
        cov += d * d.transpose();
    }
    cov /= points.len() as f64;
    let eig = cov
        .try_symmetric_eigen(f64::EPSILON, MAX_ITERATIONS)
        .ok_or_else(|| Error::Singular("principal direction: the eigen-decomposition did not converge".into()))?;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let dir = eig.eigenvectors.column(order[0]).into_owned();
    let sd = [
        eig.eigenvalues[order[0]].max(0.0).sqrt(),
        eig.eigenvalues[order[1]].max(0.0).sqrt(),
        eig.eigenvalues[order[2]].max(0.0).sqrt(),
    ];
    Ok((dir.normalize(), sd))
}

/// A fitted rotation axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFit {
    /// Unit axis direction, signed so that `axis . hint > 0`.
    pub axis: Vector3<f64>,
    /// Angle (deg) between the two tangent directions used; near 0 the fit is ill-conditioned.
    pub tangent_angle_deg: f64,
}

/// Fits the fixed rotation axis of a body from a body-fixed unit vector `u(t)` and a body-fixed
/// point `p(t)`: `n = normalise(t_u x t_p)`, the cross product of their principal directions of
/// motion (both perpendicular to `n`), signed so that `n . hint > 0`. Errors if the two tangents
/// are within 10 degrees of each other.
pub fn fit_rotation_axis(u: &[Vector3<f64>], p: &[Vector3<f64>], hint: &Vector3<f64>) -> Result<AxisFit> {
    check_len("fit_rotation_axis", u.len(), p.len())?;
    let (tu, _) = principal_direction(u)?;
    let (tp, _) = principal_direction(p)?;
    let c = tu.cross(&tp);
    let s = c.norm().min(1.0);
    let angle = s.asin().to_degrees();
    if angle < 10.0 {
        return Err(Error::Singular(format!(
            "rotation axis: orientation and position move along nearly the same direction ({angle:.1} deg apart)"
        )));
    }
    let mut n = c / c.norm();
    if n.dot(hint) < 0.0 {
        n = -n;
    }
    Ok(AxisFit { axis: n, tangent_angle_deg: angle })
}

/// An orthonormal basis `(e1, e2)` of the plane perpendicular to unit `axis`, with `e1` along the
/// projection of `reference` and `e2 = axis x e1`. Errors if `reference` is parallel to `axis`.
pub fn plane_basis(axis: &Vector3<f64>, reference: &Vector3<f64>) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let proj = reference - axis * axis.dot(reference);
    let len = proj.norm();
    if len < 1e-9 * reference.norm().max(1e-300) {
        return Err(Error::Singular("reference vector is parallel to the axis".into()));
    }
    let e1 = proj / len;
    Ok((e1, axis.cross(&e1)))
}

/// Angle (rad, unwrapped, right-handed about `axis`) of each `u[i]` projected on the plane
/// perpendicular to `axis`, measured from the projection of `reference`.
pub fn angle_about_axis(axis: &Vector3<f64>, u: &[Vector3<f64>], reference: &Vector3<f64>) -> Result<Vec<f64>> {
    let (e1, e2) = plane_basis(axis, reference)?;
    let raw: Vec<f64> = u.iter().map(|v| v.dot(&e2).atan2(v.dot(&e1))).collect();
    Ok(unwrap(&raw))
}

/// Removes 2 pi jumps from a sequence of angles.
pub fn unwrap(a: &[f64]) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut out = Vec::with_capacity(a.len());
    let mut offset = 0.0;
    for (i, &v) in a.iter().enumerate() {
        if i > 0 {
            let d = v - a[i - 1];
            if d > std::f64::consts::PI {
                offset -= tau;
            } else if d < -std::f64::consts::PI {
                offset += tau;
            }
        }
        out.push(v + offset);
    }
    out
}

/// A circle about a known axis fitted to positions given the rotation angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleFit {
    /// A point on the rotation axis (in the tracker frame, in the plane through the mean position).
    pub center: Vector3<f64>,
    /// Distance of the tracked point from the axis.
    pub radius: f64,
    /// Unit radial direction (axis to point) at `phi = 0`, perpendicular to the axis.
    pub radial: Vector3<f64>,
    /// Unit tangential direction at `phi = 0`: `axis x radial`.
    pub tangential: Vector3<f64>,
    /// RMS distance between the positions and the fitted circle motion (in-plane).
    pub rms: f64,
    /// RMS of the positions' spread along the axis (ideally zero).
    pub axial_rms: f64,
}

/// Fits `p(t) = c + R(axis, phi(t)) (p0 - c)` in the plane perpendicular to `axis` by linear least
/// squares in the centre `c` and the start point `p0` (4 unknowns), given the rotation angles
/// `phi` from the orientation. The residual checks that orientation and position tell the same
/// story.
pub fn fit_circle_about_axis(axis: &Vector3<f64>, p: &[Vector3<f64>], phi: &[f64]) -> Result<CircleFit> {
    check_len("fit_circle_about_axis", p.len(), phi.len())?;
    if p.len() < 4 {
        return Err(Error::NotEnoughData("circle fit needs at least 4 points".into()));
    }
    let mean = mean_vector(p);
    // Any in-plane reference direction works.
    let any = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let (e1, e2) = plane_basis(axis, &any)?;
    let n = p.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(2 * n, 4);
    let mut b = nalgebra::DVector::<f64>::zeros(2 * n);
    for i in 0..n {
        let d = p[i] - mean;
        let (x, y) = (d.dot(&e1), d.dot(&e2));
        let (s, c) = phi[i].sin_cos();
        // [x; y] = (I - R) cc + R p0, R = [[c, -s], [s, c]]
        a[(i, 0)] = 1.0 - c;
        a[(i, 1)] = s;
        a[(i, 2)] = c;
        a[(i, 3)] = -s;
        a[(n + i, 0)] = -s;
        a[(n + i, 1)] = 1.0 - c;
        a[(n + i, 2)] = s;
        a[(n + i, 3)] = c;
        b[i] = x;
        b[n + i] = y;
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(Error::InvalidArgument("circle fit: a position or an angle is not finite".into()));
    }
    let svd = a
        .clone()
        .try_svd(true, true, f64::EPSILON, MAX_ITERATIONS)
        .ok_or_else(|| Error::Singular("circle fit: the SVD did not converge".into()))?;
    let sol = svd.solve(&b, 1e-12).map_err(|e| Error::Singular(format!("circle fit: {e}")))?;
    let r = &b - &a * &sol;
    let rms = (r.norm_squared() / n as f64).sqrt();
    let (cx, cy, px, py) = (sol[0], sol[1], sol[2], sol[3]);
    let center = mean + e1 * cx + e2 * cy;
    let rvec = e1 * (px - cx) + e2 * (py - cy);
    let radius = rvec.norm();
    if radius.is_nan() || radius <= 0.0 {
        return Err(Error::Singular("circle fit: zero radius".into()));
    }
    let radial = rvec / radius;
    let axial: Vec<f64> = p.iter().map(|q| (q - mean).dot(axis)).collect();
    let axial_rms = (axial.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    Ok(CircleFit { center, radius, radial, tangential: axis.cross(&radial), rms, axial_rms })
}

/// Angle (rad) of a second sensor's coil axis `u2[i]` relative to the head, about the
/// head-fixed axis `g`: `u2` is first rotated back by `-phi[i]` about the board axis `n` (into
/// the head frame at `phi = 0`), then its angle about `g` is measured from `reference` (the
/// static-window direction, in the same frame).
pub fn relative_angle(
    n: &Vector3<f64>,
    phi: &[f64],
    u2: &[Vector3<f64>],
    g: &Vector3<f64>,
    reference: &Vector3<f64>,
) -> Result<Vec<f64>> {
    check_len("relative_angle", phi.len(), u2.len())?;
    let head: Vec<Vector3<f64>> = u2.iter().zip(phi).map(|(u, a)| rotate_about(n, -a, u)).collect();
    angle_about_axis(g, &head, reference)
}

/// `|u x g|` for unit vectors: the sine of the angle between a coil axis and a rotation axis,
/// i.e. the factor by which a rotation about `g` shows in the coil axis (0 = unobservable).
pub fn observability(u: &Vector3<f64>, g: &Vector3<f64>) -> f64 {
    u.normalize().cross(&g.normalize()).norm()
}
