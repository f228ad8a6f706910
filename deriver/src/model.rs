//! The resolved physical model: what a spec means, independent of YAML.
//!
//! A [`Model`] lists the parameters (named constants with SI values), the
//! generalised coordinates in order, gravity, and the rigid bodies. Bodies
//! hang off a tree of [`Frame`]s, each reached from its parent by a list of
//! [`Step`]s (fixed translations, fixed rotations, joints). Every geometric
//! quantity is an exact [`Poly`] in the parameters, so the same model yields
//! symbolic equations (the deriver) and numbers (the oracle in `tests/`).
//!
//! Experts may instead give each body its own DH chain ([`Placement::Dh`]).

use crate::chains::DhRow;
use crate::diag::show_number;
use crate::diag::{Diagnostic, Loc};
use crate::geom::{Mat3, Transform, Vec3};
use crate::poly::{Poly, Var};
use crate::rational::Q;
use crate::units::Dim;

/// A named constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The name used in expressions and in the printed equations.
    pub name: String,
    /// Value in SI units (radians for angles).
    pub value: f64,
    /// The exact SI value, when the conversion was rational.
    pub exact: Option<Q>,
    /// The dimension inferred from use (or from an explicit unit).
    pub dim: Option<Dim>,
    /// True when the parameter is an angle (it enters only through sin/cos).
    pub angle: bool,
    /// True when the value is an estimate rather than a measurement.
    pub estimate: bool,
    /// Free-text note from the spec.
    pub note: Option<String>,
}

/// Revolute or prismatic.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation; the coordinate is an angle in radians.
    Revolute,
    /// Translation; the coordinate is a length in metres.
    Prismatic,
}

/// A head motion of the high-level form.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum HeadMotion {
    /// Translation of the neck pivot along N's x.
    X,
    /// Translation along N's y.
    Y,
    /// Translation along N's z.
    Z,
    /// Rotation about N's z (first of z-y'-x'').
    Yaw,
    /// Rotation about the yawed y'.
    Pitch,
    /// Rotation about x''.
    Roll,
}

impl HeadMotion {
    /// The spec keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            HeadMotion::X => "x",
            HeadMotion::Y => "y",
            HeadMotion::Z => "z",
            HeadMotion::Yaw => "yaw",
            HeadMotion::Pitch => "pitch",
            HeadMotion::Roll => "roll",
        }
    }

    /// The axis index (0 = x, 1 = y, 2 = z) of the motion in its own frame.
    pub fn axis(self) -> usize {
        match self {
            HeadMotion::X | HeadMotion::Roll => 0,
            HeadMotion::Y | HeadMotion::Pitch => 1,
            HeadMotion::Z | HeadMotion::Yaw => 2,
        }
    }

    /// True for the translations.
    pub fn is_translation(self) -> bool {
        matches!(self, HeadMotion::X | HeadMotion::Y | HeadMotion::Z)
    }
}

/// What a coordinate is for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CoordRole {
    /// A head degree of freedom.
    Head(HeadMotion),
    /// Precession (gimbal) angle of gyroscope `i`.
    Gimbal(usize),
    /// Spin angle of the wheel of gyroscope `i`.
    Spin(usize),
    /// A joint of an explicit DH spec.
    Joint,
}

/// A generalised coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Name (`phi`); CSV columns are `name`, `name_dot`, `name_ddot`.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Its role in the layout.
    pub role: CoordRole,
    /// Rayleigh damping coefficient `b` (dissipation `b * qd^2 / 2`).
    pub damping: Option<Poly>,
    /// Spring stiffness `k` (elastic potential `k * (q - q_rest)^2 / 2`, so
    /// `k * (q - q_rest)` in `tau_q`): a gimbal's return spring, a neck's
    /// passive stiffness.
    pub stiffness: Option<Poly>,
    /// The spring's rest position `q_rest` in SI (rad or m), where it exerts
    /// no torque or force; `None` is the coordinate's zero. Only with a
    /// [`stiffness`](Self::stiffness).
    pub rest: Option<Poly>,
    /// Travel limits in SI (used by simulation and sizing, not by the equations).
    pub limits: Option<(f64, f64)>,
    /// Nominal rate in SI (e.g. the wheel speed), if given.
    pub nominal_rate: Option<f64>,
    /// Where the coordinate is named in the spec (for errors of the derivation, which come after
    /// the spec is read).
    pub source: Source,
}

/// Where something of the model is declared in its spec: the key path and its location.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Source {
    /// The key path, e.g. `gyroscopes[0].cage` or `head.dofs[0].coordinate`.
    pub path: String,
    /// Where the key is.
    pub loc: Loc,
}

impl Coordinate {
    /// True for revolute coordinates.
    pub fn is_revolute(&self) -> bool {
        self.kind == JointKind::Revolute
    }
}

/// One step from a frame's parent to the frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Move the origin by a vector given in the current axes.
    Translate(Vec3),
    /// Rotate the axes by a constant rotation (columns: new axes in old).
    Rotate(Mat3),
    /// A joint about (revolute) or along (prismatic) an exact unit axis
    /// through the current origin, in the current axes.
    Joint {
        /// The coordinate.
        coord: usize,
        /// Exact unit axis.
        axis: [Q; 3],
    },
}

/// A frame of the body tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Name, e.g. `head`, `crown.cage`.
    pub name: String,
    /// Parent frame (`None` = the world frame N).
    pub parent: Option<usize>,
    /// Steps from the parent to this frame.
    pub steps: Vec<Step>,
}

/// An explicit DH chain from N to a body (expert form).
#[derive(Clone, Debug, PartialEq)]
pub struct DhChainSpec {
    /// N -> frame 0.
    pub base: Transform,
    /// The DH rows; the last frame's origin is the body's COM.
    pub rows: Vec<DhRow>,
    /// Rotation taking last-frame components to body (principal) components:
    /// `omega_body = to_body * omega_n`.
    pub to_body: Mat3,
}

/// Where a body is.
#[derive(Clone, Debug, PartialEq)]
// Built once per model; boxing would only add indirection.
#[allow(clippy::large_enum_variant)]
pub enum Placement {
    /// Attached to a frame of the tree.
    Tree {
        /// The frame.
        frame: usize,
        /// COM in frame coordinates.
        com: Vec3,
        /// Principal axes in frame coordinates (columns).
        axes: Mat3,
    },
    /// Given by an explicit DH chain.
    Dh(DhChainSpec),
}

/// A rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name: `head`, `<gyro>.cage`, `<gyro>.wheel`, or the expert's name.
    pub name: String,
    /// Mass.
    pub mass: Poly,
    /// The diagonal `[I_xx, I_yy, I_zz]` of the inertia tensor about the COM, in the body's
    /// axes (a tree body's `axes`, a DH body's `to_body`): its principal moments when
    /// `products` are zero.
    pub inertia: [Poly; 3],
    /// The tensor's off-diagonal entries `[I_xy, I_xz, I_yz]` in the same axes, each the
    /// tensor's own entry (`I_xy = -integral of x y dm`); all zero when the spec gives principal
    /// moments.
    pub products: [Poly; 3],
    /// Where the body is.
    pub placement: Placement,
    /// Where the body is declared in the spec (`head`, `gyroscopes[0].cage`, `bodies[1]`).
    pub source: Source,
}

/// A gyroscope of the high-level form (for reports and sizing).
#[derive(Clone, Debug, PartialEq)]
pub struct Gyroscope {
    /// Its name.
    pub name: String,
    /// Precession coordinate.
    pub gimbal: usize,
    /// Spin coordinate.
    pub spin: usize,
    /// Cage body.
    pub cage: usize,
    /// Wheel body.
    pub wheel: usize,
}

/// A complete, validated layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Layout name.
    pub name: String,
    /// Free-text description.
    pub description: Option<String>,
    /// Parameters in declaration order (`Var::param(i)` is `params[i]`).
    pub params: Vec<Param>,
    /// Coordinates in order (`q`).
    pub coords: Vec<Coordinate>,
    /// Gravitational acceleration vector in N.
    pub gravity: Vec3,
    /// Frames of the body tree (empty for the DH form).
    pub frames: Vec<Frame>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Gyroscopes (empty for the DH form).
    pub gyroscopes: Vec<Gyroscope>,
    /// Warnings found while reading the spec.
    pub warnings: Vec<Diagnostic>,
    /// The physical requirements on parameter values (positive masses,
    /// valid inertias, ...), checked at the spec's values when it was read
    /// and kept so that overridden values can be checked again
    /// ([`Model::check_values`]).
    pub constraints: Vec<Constraint>,
}

/// A physical requirement on the parameter values, tied to the spec key it
/// comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// What is required of which expressions.
    pub kind: ConstraintKind,
    /// Where the key is in the spec.
    pub loc: Loc,
    /// The key path, e.g. `gyroscopes[0].cage.mass`.
    pub path: String,
}

/// The kinds of [`Constraint`].
#[derive(Clone, Debug, PartialEq)]
pub enum ConstraintKind {
    /// Every component finite in SI units.
    Finite {
        /// What the values are, for messages.
        what: &'static str,
        /// The expressions.
        polys: Vec<Poly>,
    },
    /// Strictly positive (masses).
    Positive {
        /// What the value is, for messages.
        what: &'static str,
        /// The expression.
        poly: Poly,
        /// Its dimension, whose SI unit messages name.
        dim: Dim,
    },
    /// Not negative (damping, gravity's magnitude).
    NonNegative {
        /// What the value is, for messages.
        what: &'static str,
        /// The expression.
        poly: Poly,
        /// Its dimension, whose SI unit messages name.
        dim: Dim,
    },
    /// An inertia tensor about the COM: its principal moments (the eigenvalues; the diagonal
    /// itself when there are no products) not negative, and each at most the sum of the other
    /// two (the triangle inequality of a rigid body).
    Inertia {
        /// The diagonal `[Ixx, Iyy, Izz]`.
        polys: [Poly; 3],
        /// The products `[Ixy, Ixz, Iyz]` (tensor entries; zero for principal moments).
        products: [Poly; 3],
    },
}

/// A parameter-only polynomial at SI parameter values `vals` (indexed like
/// `Model::params`).
fn eval_at(p: &Poly, vals: &[f64]) -> f64 {
    p.eval(&|v: Var| crate::eval::constant_value(vals, v))
}

/// A violated [`Constraint`] (see [`Model::check_values`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The spec key the constraint comes from.
    pub path: String,
    /// Its line in the spec.
    pub line: u32,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when known.
    pub help: Option<String>,
    /// Indices of the parameters involved.
    pub params: Vec<usize>,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the spec's `{}` (line {}): {}", self.path, self.line, self.message)?;
        if let Some(h) = &self.help {
            write!(f, "; {h}")?;
        }
        Ok(())
    }
}

/// A number as a message shows it: plain between 1e-3 and 1e6, else in scientific notation (a
/// stiffness of -1 in a mm-g file is -1e-9 N m/rad, not -0.000000001).
fn readable(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

impl Constraint {
    /// Indices of the parameters the constraint involves.
    pub fn params(&self) -> Vec<usize> {
        let mut v: Vec<usize> =
            self.polys().iter().flat_map(|p| p.vars()).filter(|v| v.is_constant()).map(|v| v.index()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// The expressions the constraint is about.
    pub fn polys(&self) -> Vec<&Poly> {
        match &self.kind {
            ConstraintKind::Finite { polys, .. } => polys.iter().collect(),
            ConstraintKind::Positive { poly, .. } | ConstraintKind::NonNegative { poly, .. } => vec![poly],
            ConstraintKind::Inertia { polys, products } => polys.iter().chain(products).collect(),
        }
    }

    /// `None` when the values satisfy the constraint; otherwise the message
    /// and an optional hint. `vals` are SI values indexed like `params`.
    pub fn violation(&self, vals: &[f64], params: &[Param]) -> Option<(String, Option<String>)> {
        self.violation_at(vals, params, &|_| None)
    }

    /// [`Constraint::violation`], naming the parameters it comes from with the line `line_of`
    /// gives each, by index, when it gives one (a spec's own values: the line they are on).
    pub fn violation_at(
        &self,
        vals: &[f64],
        params: &[Param],
        line_of: &dyn Fn(usize) -> Option<u32>,
    ) -> Option<(String, Option<String>)> {
        let names = |p: &Poly| -> String {
            let ns: Vec<String> = p
                .param_indices()
                .into_iter()
                .filter_map(|i| {
                    let p = params.get(i)?;
                    Some(line_of(i).map_or(format!("`{}`", p.name), |l| format!("`{}` at line {l}", p.name)))
                })
                .collect();
            if ns.is_empty() { String::new() } else { format!(" (from {})", ns.join(", ")) }
        };
        match &self.kind {
            ConstraintKind::Finite { what, polys } => {
                let v: Vec<f64> = polys.iter().map(|p| eval_at(p, vals)).collect();
                v.iter().any(|x| !x.is_finite()).then(|| (format!("{what} is not finite in SI units: {v:?}"), None))
            }
            // (In the SI unit, named: a mass in a mm-g file had read `found -2.38453 (SI)`.)
            ConstraintKind::Positive { what, poly, dim } => {
                let v = eval_at(poly, vals);
                (!v.is_finite() || v <= 0.0).then(|| {
                    let unit = dim.readable_unit();
                    (format!("{what} must be positive, found {} {unit}{}", readable(v), names(poly)), None)
                })
            }
            ConstraintKind::NonNegative { what, poly, dim } => {
                let v = eval_at(poly, vals);
                (v < 0.0 || !v.is_finite()).then(|| {
                    let unit = dim.readable_unit();
                    (format!("{what} must not be negative, found {} {unit}{}", readable(v), names(poly)), None)
                })
            }
            ConstraintKind::Inertia { polys, products } => {
                let d = polys.each_ref().map(|p| eval_at(p, vals));
                let o = products.each_ref().map(|p| eval_at(p, vals));
                if o.iter().all(|x| *x == 0.0) {
                    return principal_violation(&d);
                }
                tensor_violation(d, o)
            }
        }
    }
}

/// How far (a fraction of the moments' size: three times the largest entry) principal moments
/// may break the triangle inequality, or a tensor's smallest one fall below zero, and still be
/// taken as a rigid body's: the rounding of values exported to five or six digits. A thin
/// ring's or disc's moments `[I, I, 2I]` are at the inequality's edge, and a CAD tensor of one,
/// rounded to six digits, broke it by 1.7e-7 of its trace (under the old bound of 1e-12,
/// refused); a violation this small moves no torque.
pub const INERTIA_ROUNDING: f64 = 1e-5;

/// The tensor entries `(row, column)` that [`Body::products`] holds, in its order `[xy, xz, yz]`.
pub const PRODUCT_INDICES: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The inertia tensor, as a matrix, of the diagonal `d` and the products `o` (in
/// [`PRODUCT_INDICES`] order).
pub fn inertia_matrix(d: [f64; 3], o: [f64; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (k, x) in d.into_iter().enumerate() {
        m[k][k] = x;
    }
    for (&(i, j), x) in PRODUCT_INDICES.iter().zip(o) {
        (m[i][j], m[j][i]) = (x, x);
    }
    m
}

/// [`INERTIA_ROUNDING`] of the moments' size: three times the largest entry of `v`, which unlike
/// the trace cannot overflow (a trace of infinity had let any tensor of 1e308 pass).
fn rounding_tolerance(v: &[f64]) -> f64 {
    INERTIA_ROUNDING * 3.0 * v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// A violation of principal moments `v` (SI): negative, or breaking the triangle inequality.
fn principal_violation(v: &[f64]) -> Option<(String, Option<String>)> {
    if v.iter().any(|x| *x < 0.0 || !x.is_finite()) {
        return Some((
            format!(
                "principal moments of inertia must not be negative, found [{}, {}, {}] kg m^2",
                show_number(v[0]),
                show_number(v[1]),
                show_number(v[2])
            ),
            None,
        ));
    }
    let tol = rounding_tolerance(v);
    (0..3).find_map(|i| {
        let (a, b) = (v[(i + 1) % 3], v[(i + 2) % 3]);
        (v[i] > a + b + tol).then(|| {
            let axis = ["xx", "yy", "zz"][i];
            (
                format!(
                    "the moments [{}, {}, {}] kg m^2 violate the triangle inequality: I{axis} = {} exceeds the sum of the other two ({}) by {}",
                    show_number(v[0]),
                    show_number(v[1]),
                    show_number(v[2]),
                    show_number(v[i]),
                    show_number(a + b),
                    show_number(v[i] - a - b)
                ),
                Some(inertia_help(v)),
            )
        })
    })
}

/// A violation of the tensor with diagonal `d` and products `o` (`[xy, xz, yz]`, SI): its
/// principal moments (eigenvalues) negative or breaking the triangle inequality. Both say that
/// the products are the tensor's entries, since a product typed with the other sign (some CAD
/// tools list `+integral of x y dm`) is the usual way to get here.
fn tensor_violation(d: [f64; 3], o: [f64; 3]) -> Option<(String, Option<String>)> {
    // Computed values, shown to six digits (a rounding error would read as data).
    let six = |x: f64| show_number(format!("{x:.5e}").parse().unwrap_or(x));
    let shown = |v: &[f64]| v.iter().map(|x| six(*x)).collect::<Vec<_>>().join(", ");
    // (Not a word on signs alone: a diagonal entry in the wrong unit gets here too: helper-77.)
    let sign_help = "check the entries and their units; the products are the tensor's own entries, I_xy = -integral of x y dm (a CAD tool that lists products of inertia as +integral of x y dm needs their signs flipped)";
    if d.iter().chain(&o).any(|x| !x.is_finite()) {
        return Some(("the inertia tensor is not finite in SI units".to_string(), None));
    }
    let mut e = symmetric_eigenvalues(inertia_matrix(d, o));
    e.sort_by(f64::total_cmp);
    if !e.iter().all(|x| x.is_finite()) {
        return Some((
            "the inertia tensor's principal moments (eigenvalues) are beyond a 64-bit float".to_string(),
            Some("check the entries and their units".to_string()),
        ));
    }
    let tol = rounding_tolerance(&[d, o].concat());
    if e[0] < -tol {
        return Some((
            format!(
                "the inertia tensor must be positive semidefinite, but its principal moments (eigenvalues) are [{}] kg m^2",
                shown(&e)
            ),
            Some(sign_help.to_string()),
        ));
    }
    (e[2] > e[0] + e[1] + tol).then(|| {
        (
            format!(
                "the inertia tensor's principal moments (eigenvalues) [{}] kg m^2 violate the triangle inequality: {} exceeds the sum of the other two ({}) by {}",
                shown(&e),
                six(e[2]),
                six(e[0] + e[1]),
                six(e[2] - e[0] - e[1])
            ),
            Some(format!("no rigid body has this tensor: {sign_help}")),
        )
    })
}

/// The eigenvalues of the symmetric 3x3 matrix `a`, by cyclic Jacobi rotations: accurate to
/// rounding also for repeated eigenvalues (a rod's `[0, I, I]`), where the closed-form cubic
/// loses half the digits. Unordered; exact for a diagonal matrix. A matrix with an entry that
/// is not finite gives its diagonal back, unrotated (callers refuse such a tensor first).
pub fn symmetric_eigenvalues(a: [[f64; 3]; 3]) -> [f64; 3] {
    // Scaled by a power of two to entries of about 1, so that no step overflows (`2 a_pq` for an
    // entry near 1e308) or underflows; exact, and undone at the end.
    let big = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if !big.is_finite() || big == 0.0 {
        return [a[0][0], a[1][1], a[2][2]];
    }
    let scale = 2f64.powi((big.log2().floor() as i32).clamp(-1022, 1023));
    let mut a = a.map(|row| row.map(|x| x / scale));
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation in the (p, q) plane that zeroes a[p][q] (Numerical Recipes' form).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A <- J^T A J: the columns p and q, then the rows.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            a[p][q] = 0.0;
            a[q][p] = 0.0;
        }
    }
    [a[0][0] * scale, a[1][1] * scale, a[2][2] * scale]
}

/// The help for principal moments `v` (SI) that violate the triangle inequality: with one of
/// them a thousand times off the others, a value in another unit (a plain number in a mm-g file
/// is g mm^2, 1e-9 kg m^2: one moment typed in SI had drawn only "check the values": helper-74).
fn inertia_help(v: &[f64]) -> String {
    let (lo, hi) = v.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    let mut help =
        "no rigid body has these principal moments; check the values and their order [Ixx, Iyy, Izz]".to_string();
    if lo > 0.0 && hi / lo >= 1e3 {
        help += &format!(
            "; one is about 10^{} times another: a value in another unit? A plain number is in the file's units (g mm^2 in a mm-g file, 1e-9 kg m^2); give a unit to write it in others (`{{value: 0.02, unit: kg m^2}}`)",
            (hi / lo).log10().round()
        );
    }
    help
}

impl Model {
    /// Which coordinates are revolute, indexed by coordinate.
    pub fn revolute(&self) -> Vec<bool> {
        self.coords.iter().map(Coordinate::is_revolute).collect()
    }

    /// Index of a coordinate by name.
    pub fn coord_index(&self, name: &str) -> Option<usize> {
        self.coords.iter().position(|c| c.name == name)
    }

    /// Index of a parameter by name.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }

    /// Checks parameter values other than the spec's own (after `--set` or
    /// a params file) against the spec's physical constraints: one
    /// [`Violation`] per violated constraint. Empty when every constraint
    /// holds.
    pub fn check_values(&self, vals: &[f64]) -> Vec<Violation> {
        self.constraints
            .iter()
            .filter_map(|c| {
                c.violation(vals, &self.params).map(|(message, help)| Violation {
                    path: c.path.clone(),
                    line: c.loc.line,
                    message,
                    help,
                    params: c.params(),
                })
            })
            .collect()
    }

    /// SI parameter values, indexed like `params`.
    pub fn param_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.value).collect()
    }

    /// The printable name of a variable (`m_H`, `sin(phi)`, `phi_dot`).
    pub fn var_name(&self, v: Var) -> String {
        use crate::poly::VarKind::*;
        let p = |i: usize| self.params.get(i).map_or_else(|| format!("p{i}"), |p| p.name.clone());
        let c = |i: usize| self.coords.get(i).map_or_else(|| format!("q{i}"), |c| c.name.clone());
        match v.kind() {
            Param => p(v.index()),
            SinConst => format!("sin({})", p(v.index())),
            CosConst => format!("cos({})", p(v.index())),
            Pos => c(v.index()),
            Sin => format!("sin({})", c(v.index())),
            Cos => format!("cos({})", c(v.index())),
            Vel => format!("{}_dot", c(v.index())),
            Acc => format!("{}_ddot", c(v.index())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `R diag(e) R^T` for the exact rotation `R = [[2, -1, 2], [2, 2, -1], [-1, 2, 2]] / 3`.
    fn rotated(e: [f64; 3], scale: f64) -> [[f64; 3]; 3] {
        let r = [[2.0, -1.0, 2.0], [2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]].map(|row| row.map(|x: f64| x / 3.0));
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * e[k] * r[j][k]).sum::<f64>() * scale))
    }

    fn sorted(mut e: [f64; 3]) -> [f64; 3] {
        e.sort_by(f64::total_cmp);
        e
    }

    /// The eigenvalues of matrices with known ones, distinct, repeated (a rod's `[0, I, I]`, a
    /// sphere's) and at the ends of the double's range (the power-of-two scaling), to rounding;
    /// a diagonal matrix exactly, the zero matrix, and a non-finite one's diagonal. (cargo-mutants:
    /// a sweep's convergence test `|a01| + |a02| - |a12|` or `|a01| + |a02| * |a12|` for the sum,
    /// which stops on these matrices unrotated, had passed every other test.)
    #[test]
    fn symmetric_eigenvalues_are_accurate_to_rounding() {
        for e in [[1.0, 2.0, 4.0], [0.0, 1.0, 1.0], [3.0, 3.0, 3.0], [1.0, 1.0, 2.0], [1e-6, 0.5, 0.5000001]] {
            for scale in [1.0, 1e-300, 1e300, 1e-4] {
                let got = sorted(symmetric_eigenvalues(rotated(e, scale)));
                for (g, w) in got.iter().zip(e) {
                    assert!((g / scale - w).abs() <= 1e-14 * e[2], "{e:?} x {scale}: {got:?}");
                }
            }
        }
        // One product alone (`yz`), and two equal ones, whose sum a sweep's convergence test must
        // not take for zero: eigenvalues 1 -+ 1/2, 2 and 1 -+ sqrt(2)/2, 1.
        let one = sorted(symmetric_eigenvalues([[2.0, 0.0, 0.0], [0.0, 1.0, 0.5], [0.0, 0.5, 1.0]]));
        assert!(one.iter().zip([0.5, 1.5, 2.0]).all(|(g, w)| (g - w).abs() <= 1e-14), "{one:?}");
        let chain = sorted(symmetric_eigenvalues([[1.0, 0.5, 0.0], [0.5, 1.0, 0.5], [0.0, 0.5, 1.0]]));
        let h = 0.5f64.sqrt();
        assert!(chain.iter().zip([1.0 - h, 1.0, 1.0 + h]).all(|(g, w)| (g - w).abs() <= 1e-14), "{chain:?}");
        let inf = f64::INFINITY;
        assert_eq!(symmetric_eigenvalues([[1.0, inf, 0.0], [inf, 2.0, 0.0], [0.0, 0.0, 3.0]]), [1.0, 2.0, 3.0]);
        let d = [[0.25, 0.0, 0.0], [0.0, -3.0, 0.0], [0.0, 0.0, 1e-9]];
        assert_eq!(symmetric_eigenvalues(d), [0.25, -3.0, 1e-9]);
        assert_eq!(symmetric_eigenvalues([[0.0; 3]; 3]), [0.0; 3]);
    }

    /// A translation of the head is a prismatic coordinate, a rotation a revolute one, each
    /// about its own axis (the CLI's units, `m` or `rad`, and the rig's one revolute coordinate
    /// come from this).
    #[test]
    fn head_motions_give_their_joint_kind_and_axis() {
        let src = crate::spec::tests::MINIMAL.replace(
            "dofs: [{coordinate: phi, motion: roll}]",
            "dofs: [{coordinate: x, motion: x}, {coordinate: z, motion: z}, {coordinate: psi, motion: yaw}, {coordinate: theta, motion: pitch}, {coordinate: phi, motion: roll}]",
        );
        let m = crate::spec::parse_spec(&src, "t.yaml", &crate::yaml::Limits::default()).unwrap();
        assert_eq!(m.revolute(), [false, false, true, true, true]);
        let axes: Vec<usize> = m
            .coords
            .iter()
            .map(|c| match c.role {
                CoordRole::Head(h) => h.axis(),
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(axes, [0, 2, 2, 1, 0]);
    }

    /// The help on principal moments that break the triangle inequality asks about units only
    /// when every moment is positive and one is a thousand times another.
    #[test]
    fn the_triangle_help_suspects_a_unit_only_between_positive_moments() {
        assert!(inertia_help(&[1e-3, 1e-3, 1.0]).contains("about 10^3 times another"));
        assert!(!inertia_help(&[1e-3, 1e-3, 0.5]).contains("times another"));
        assert!(!inertia_help(&[0.0, 0.0, 1.0]).contains("times another"));
    }
}
