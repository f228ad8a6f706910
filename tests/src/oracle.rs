//! An independent numeric oracle for the equations of motion of a
//! [`Model`]: recursive Newton–Euler inverse dynamics in plain `f64`.
//!
//! The symbolic engine builds exact energies and differentiates them
//! (Euler–Lagrange). This module never forms an energy derivative, a
//! Lagrangian or a symbolic expression in the state; it reads only the
//! resolved model (frames, steps, bodies), evaluates the constant geometry
//! numerically, and then runs the textbook algorithm:
//!
//! 1. **Links.** The frame tree is flattened into a list of *links*, one
//!    per [`Step::Joint`]. Constant steps ([`Step::Translate`],
//!    [`Step::Rotate`]) between two joints are folded into the fixed
//!    transform that places a joint in its parent link; a frame with several
//!    joint steps becomes a chain of massless intermediate links. Every
//!    frame ends on a link (or on the world frame N) plus a constant
//!    transform, and every body is attached there.
//! 2. **Outward pass.** Starting from N at rest with base acceleration
//!    `-gravity` (so gravity needs no separate force term), each link's
//!    angular velocity `w`, angular acceleration `dw`, origin velocity `v`
//!    and origin acceleration `a` are propagated from its parent, all
//!    expressed in the link's own axes: for a revolute joint with unit axis
//!    `s`, `w = Rᵀ w_p + s qd`, `dw = Rᵀ dw_p + (Rᵀ w_p) × s qd + s qdd`; for
//!    a prismatic one the origin gets the extra `s qd` and
//!    `2 w × s qd + s qdd` (Coriolis) terms.
//! 3. **Bodies.** The COM acceleration follows from the link's motion, the
//!    force is `f = m a_c`, and the moment about the COM is the Euler
//!    equation `n = I dw + w × I w`, evaluated in the body's axes with its
//!    full inertia tensor there (products of inertia included).
//! 4. **Inward pass.** Each link's wrench (force and moment about its
//!    origin) is the sum of its bodies' wrenches and its children's wrenches
//!    carried to its origin; the joint force is the projection on the joint
//!    axis — the moment for a revolute joint, the force for a prismatic one.
//!    Rayleigh damping `b qd` and the joints' springs `k (q - rest)` are added last.
//!
//! The mass matrix is assembled column by column from unit accelerations
//! at zero velocity with gravity, damping and springs switched off; the
//! kinetic and potential energies are computed directly from the body
//! velocities and positions of the outward pass, plus the springs'
//! `k (q - rest)^2 / 2` (they are used only to check the oracle itself).

use gyrodyn_deriver::model::{JointKind, Model, Placement, Step};
use gyrodyn_deriver::poly::{Poly, Var, VarKind};
use nalgebra::{Matrix3, Vector3};

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

/// Which parts of the generalised force to include.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// Include gravity (as a base acceleration of N).
    pub gravity: bool,
    /// Include the Rayleigh damping forces `b_i qd_i`.
    pub damping: bool,
    /// Include the joints' spring forces `k_i (q_i - rest_i)`.
    pub springs: bool,
}

impl Default for Options {
    /// Everything on: the full `tau` of the model.
    fn default() -> Self {
        Options { gravity: true, damping: true, springs: true }
    }
}

/// One joint of the flattened tree.
#[derive(Clone, Debug)]
struct Link {
    /// Parent link (`None` = the world frame N).
    parent: Option<usize>,
    /// Constant rotation from the parent link's axes to the joint's axes
    /// (columns: joint axes in parent axes).
    rot: M3,
    /// Joint origin in the parent link's axes.
    pos: V3,
    /// Unit joint axis in the joint's axes.
    axis: V3,
    /// Coordinate index.
    coord: usize,
    /// Revolute or prismatic.
    kind: JointKind,
}

/// A place fixed to a link: link plus a constant transform.
#[derive(Clone, Debug)]
struct Anchor {
    link: Option<usize>,
    rot: M3,
    pos: V3,
}

impl Anchor {
    fn world() -> Anchor {
        Anchor { link: None, rot: M3::identity(), pos: V3::zeros() }
    }
}

/// A body attached to a link, in that link's axes.
#[derive(Clone, Debug)]
struct RigidBody {
    link: Option<usize>,
    /// COM in the link's axes.
    com: V3,
    /// The body's axes in the link's axes (columns).
    axes: M3,
    mass: f64,
    /// The inertia tensor about the COM in the body's axes.
    inertia: M3,
}

/// The numeric tree built from a model at given parameter values.
#[derive(Clone, Debug)]
struct Tree {
    links: Vec<Link>,
    bodies: Vec<RigidBody>,
    gravity: V3,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    /// Each spring's rest position (zero where the spec gives none).
    rest: Vec<f64>,
    n: usize,
}

/// Motion of one link, in its own axes, plus its pose in N.
#[derive(Clone, Debug)]
struct LinkMotion {
    /// Rotation link -> N (columns: link axes in N).
    rot_n: M3,
    /// Origin in N.
    pos_n: V3,
    /// Rotation parent -> link actually applied (constant part times joint).
    rot_rel: M3,
    /// Link origin in the parent's axes.
    pos_rel: V3,
    w: V3,
    dw: V3,
    v: V3,
    a: V3,
}

impl LinkMotion {
    fn world(base_acc: V3) -> LinkMotion {
        LinkMotion {
            rot_n: M3::identity(),
            pos_n: V3::zeros(),
            rot_rel: M3::identity(),
            pos_rel: V3::zeros(),
            w: V3::zeros(),
            dw: V3::zeros(),
            v: V3::zeros(),
            a: base_acc,
        }
    }
}

/// Kinematics of one body.
#[derive(Clone, Debug)]
struct BodyMotion {
    /// COM in N.
    com_n: V3,
    /// COM velocity (link axes).
    v_c: V3,
    /// COM acceleration including the base acceleration (link axes).
    a_c: V3,
    /// Angular velocity in principal axes.
    w_b: V3,
    /// Angular acceleration in principal axes.
    dw_b: V3,
}

fn constant_value(params: &[f64], v: Var) -> f64 {
    let p = |i: usize| params.get(i).copied().unwrap_or(f64::NAN);
    match v.kind() {
        VarKind::Param => p(v.index()),
        VarKind::SinConst => p(v.index()).sin(),
        VarKind::CosConst => p(v.index()).cos(),
        _ => f64::NAN,
    }
}

fn num(p: &Poly, params: &[f64], what: &dyn Fn() -> String) -> Result<f64, String> {
    let x = p.eval(&|v| constant_value(params, v));
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{} is not a finite constant (it depends on the state or on an unknown parameter)", what()))
    }
}

fn vec3(v: &[Poly; 3], params: &[f64], what: &dyn Fn() -> String) -> Result<V3, String> {
    Ok(V3::new(num(&v[0], params, what)?, num(&v[1], params, what)?, num(&v[2], params, what)?))
}

fn mat3(m: &[[Poly; 3]; 3], params: &[f64], what: &dyn Fn() -> String) -> Result<M3, String> {
    let mut out = M3::zeros();
    for (i, row) in m.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            out[(i, j)] = num(e, params, what)?;
        }
    }
    let err = (out.transpose() * out - M3::identity()).abs().max();
    if err > 1e-12 || out.determinant() < 0.0 {
        return Err(format!("{} is not a proper rotation: {out}", what()));
    }
    Ok(out)
}

/// Rotation by `angle` about the unit axis `u` (Rodrigues, right hand).
fn rodrigues(u: &V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let k = u.cross_matrix();
    M3::identity() * c + k * s + (u * u.transpose()) * (1.0 - c)
}

impl Tree {
    fn build(model: &Model, params: &[f64]) -> Result<Tree, String> {
        if params.len() != model.params.len() {
            return Err(format!("{} parameter values given, the model has {}", params.len(), model.params.len()));
        }
        let n = model.coords.len();
        let mut links: Vec<Link> = Vec::new();
        // Where each frame ends, resolved parents first.
        let mut ends: Vec<Option<Anchor>> = vec![None; model.frames.len()];
        for f in 0..model.frames.len() {
            resolve_frame(model, params, f, &mut ends, &mut links, &mut Vec::new())?;
        }
        let mut bodies = Vec::new();
        for b in &model.bodies {
            let Placement::Tree { frame, com, axes } = &b.placement else {
                return Err(format!(
                    "body `{}` is placed by a DH chain; the oracle supports tree placements only",
                    b.name
                ));
            };
            let end = ends
                .get(*frame)
                .cloned()
                .flatten()
                .ok_or_else(|| format!("body `{}` refers to unknown frame {frame}", b.name))?;
            let com = vec3(com, params, &|| format!("the COM of `{}`", b.name))?;
            let axes = mat3(&axes.0, params, &|| format!("the axes of `{}`", b.name))?;
            let mass = num(&b.mass, params, &|| format!("the mass of `{}`", b.name))?;
            let what = || format!("the inertia of `{}`", b.name);
            let (d, p) = (vec3(&b.inertia, params, &what)?, vec3(&b.products, params, &what)?);
            let inertia = M3::new(d.x, p.x, p.y, p.x, d.y, p.z, p.y, p.z, d.z);
            bodies.push(RigidBody {
                link: end.link,
                com: end.pos + end.rot * com,
                axes: end.rot * axes,
                mass,
                inertia,
            });
        }
        let gravity = vec3(&model.gravity, params, &|| "gravity".to_string())?;
        // Each coordinate's damping and stiffness (zero where the spec gives none).
        let coefficient = |what: &str, pick: &dyn Fn(&gyrodyn_deriver::model::Coordinate) -> Option<&Poly>| {
            model
                .coords
                .iter()
                .map(|c| match pick(c) {
                    Some(x) => num(x, params, &|| format!("the {what} of `{}`", c.name)),
                    None => Ok(0.0),
                })
                .collect::<Result<Vec<_>, _>>()
        };
        let damping = coefficient("damping", &|c| c.damping.as_ref())?;
        let stiffness = coefficient("stiffness", &|c| c.stiffness.as_ref())?;
        let rest = coefficient("rest position", &|c| c.rest.as_ref())?;
        Ok(Tree { links, bodies, gravity, damping, stiffness, rest, n })
    }

    fn check_state(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), String> {
        for (name, x) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if x.len() != self.n {
                return Err(format!("{name} has {} entries, the model has {} coordinates", x.len(), self.n));
            }
        }
        Ok(())
    }

    /// Outward pass: motion of every link.
    fn outward(&self, q: &[f64], qd: &[f64], qdd: &[f64], gravity: bool) -> Vec<LinkMotion> {
        let base = if gravity { -self.gravity } else { V3::zeros() };
        let world = LinkMotion::world(base);
        let mut out: Vec<LinkMotion> = Vec::with_capacity(self.links.len());
        for l in &self.links {
            let p = match l.parent {
                Some(i) => &out[i],
                None => &world,
            };
            let (x, xd, xdd) = (q[l.coord], qd[l.coord], qdd[l.coord]);
            let s = l.axis;
            let m = match l.kind {
                JointKind::Revolute => {
                    let rot_rel = l.rot * rodrigues(&s, x);
                    let r = l.pos;
                    let rt = rot_rel.transpose();
                    let wp = rt * p.w;
                    LinkMotion {
                        rot_n: p.rot_n * rot_rel,
                        pos_n: p.pos_n + p.rot_n * r,
                        rot_rel,
                        pos_rel: r,
                        w: wp + s * xd,
                        dw: rt * p.dw + wp.cross(&s) * xd + s * xdd,
                        v: rt * (p.v + p.w.cross(&r)),
                        a: rt * (p.a + p.dw.cross(&r) + p.w.cross(&p.w.cross(&r))),
                    }
                }
                JointKind::Prismatic => {
                    let rot_rel = l.rot;
                    let r = l.pos + rot_rel * (s * x);
                    let rt = rot_rel.transpose();
                    let wp = rt * p.w;
                    LinkMotion {
                        rot_n: p.rot_n * rot_rel,
                        pos_n: p.pos_n + p.rot_n * r,
                        rot_rel,
                        pos_rel: r,
                        w: wp,
                        dw: rt * p.dw,
                        v: rt * (p.v + p.w.cross(&r)) + s * xd,
                        a: rt * (p.a + p.dw.cross(&r) + p.w.cross(&p.w.cross(&r)))
                            + wp.cross(&s) * (2.0 * xd)
                            + s * xdd,
                    }
                }
            };
            out.push(m);
        }
        out
    }

    fn body_motion(&self, links: &[LinkMotion], b: &RigidBody, base_acc: V3) -> BodyMotion {
        let world = LinkMotion::world(base_acc);
        let l = match b.link {
            Some(i) => &links[i],
            None => &world,
        };
        let c = b.com;
        let bt = b.axes.transpose();
        BodyMotion {
            com_n: l.pos_n + l.rot_n * c,
            v_c: l.v + l.w.cross(&c),
            a_c: l.a + l.dw.cross(&c) + l.w.cross(&l.w.cross(&c)),
            w_b: bt * l.w,
            dw_b: bt * l.dw,
        }
    }

    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], opts: Options) -> Result<Vec<f64>, String> {
        self.check_state(q, qd, qdd)?;
        let base = if opts.gravity { -self.gravity } else { V3::zeros() };
        let motion = self.outward(q, qd, qdd, opts.gravity);
        // Wrench of each link about its origin, in its own axes.
        let mut force = vec![V3::zeros(); self.links.len()];
        let mut moment = vec![V3::zeros(); self.links.len()];
        for b in &self.bodies {
            let Some(li) = b.link else { continue };
            let bm = self.body_motion(&motion, b, base);
            let f = bm.a_c * b.mass;
            let i = b.inertia;
            let iw = i * bm.w_b;
            let n_b = i * bm.dw_b + bm.w_b.cross(&iw);
            force[li] += f;
            moment[li] += b.axes * n_b + b.com.cross(&f);
        }
        let mut tau = vec![0.0; self.n];
        for (j, l) in self.links.iter().enumerate().rev() {
            tau[l.coord] += match l.kind {
                JointKind::Revolute => l.axis.dot(&moment[j]),
                JointKind::Prismatic => l.axis.dot(&force[j]),
            };
            if let Some(p) = l.parent {
                let m = &motion[j];
                let f = m.rot_rel * force[j];
                let n = m.rot_rel * moment[j] + m.pos_rel.cross(&f);
                force[p] += f;
                moment[p] += n;
            }
        }
        if opts.damping {
            for (t, (b, v)) in tau.iter_mut().zip(self.damping.iter().zip(qd)) {
                *t += b * v;
            }
        }
        if opts.springs {
            for ((t, k), (x, r)) in tau.iter_mut().zip(&self.stiffness).zip(q.iter().zip(&self.rest)) {
                *t += k * (x - r);
            }
        }
        Ok(tau)
    }
}

/// Resolves where frame `f` ends, creating its joint links.
fn resolve_frame(
    model: &Model,
    params: &[f64],
    f: usize,
    ends: &mut Vec<Option<Anchor>>,
    links: &mut Vec<Link>,
    visiting: &mut Vec<usize>,
) -> Result<Anchor, String> {
    if let Some(a) = &ends[f] {
        return Ok(a.clone());
    }
    if visiting.contains(&f) {
        return Err(format!("frame `{}` is its own ancestor", model.frames[f].name));
    }
    visiting.push(f);
    let frame = &model.frames[f];
    let mut cur = match frame.parent {
        None => Anchor::world(),
        Some(p) if p < model.frames.len() => resolve_frame(model, params, p, ends, links, visiting)?,
        Some(p) => return Err(format!("frame `{}` has unknown parent {p}", frame.name)),
    };
    for (k, step) in frame.steps.iter().enumerate() {
        let what = || format!("step {k} of frame `{}`", frame.name);
        match step {
            Step::Translate(v) => cur.pos += cur.rot * vec3(v, params, &what)?,
            Step::Rotate(m) => cur.rot *= mat3(&m.0, params, &what)?,
            Step::Joint { coord, axis } => {
                let c =
                    model.coords.get(*coord).ok_or_else(|| format!("{} uses unknown coordinate {coord}", what()))?;
                let axis = V3::new(axis[0].to_f64(), axis[1].to_f64(), axis[2].to_f64());
                if (axis.norm() - 1.0).abs() > 1e-12 {
                    return Err(format!("{}: joint axis {axis} is not a unit vector", what()));
                }
                links.push(Link { parent: cur.link, rot: cur.rot, pos: cur.pos, axis, coord: *coord, kind: c.kind });
                cur = Anchor { link: Some(links.len() - 1), rot: M3::identity(), pos: V3::zeros() };
            }
        }
    }
    visiting.pop();
    ends[f] = Some(cur.clone());
    Ok(cur)
}

/// The generalised forces `tau` (N m for revolute coordinates, N for
/// prismatic ones) that produce accelerations `qdd` at state `(q, qd)`:
/// `tau = M(q) qdd + h(q, qd)`, with `h` holding the Coriolis, centrifugal
/// and gyroscopic terms, gravity, the Rayleigh damping `b_i qd_i` and the
/// joints' springs `k_i (q_i - rest_i)`.
///
/// `params` are SI values indexed like `model.params`; `q`, `qd`, `qdd`
/// are indexed like `model.coords`. Fails for bodies placed by DH chains,
/// for geometry that is not constant, and on mismatched lengths.
pub fn inverse_dynamics(model: &Model, params: &[f64], q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Vec<f64>, String> {
    inverse_dynamics_with(model, params, q, qd, qdd, Options::default())
}

/// [`inverse_dynamics`] with gravity, damping and springs optionally switched off.
pub fn inverse_dynamics_with(
    model: &Model,
    params: &[f64],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    opts: Options,
) -> Result<Vec<f64>, String> {
    Tree::build(model, params)?.inverse_dynamics(q, qd, qdd, opts)
}

/// The mass matrix `M(q)` (row-major `n x n`): column `j` is the inverse
/// dynamics at zero velocity, unit acceleration of coordinate `j`, without
/// gravity, damping and springs.
pub fn mass_matrix(model: &Model, params: &[f64], q: &[f64]) -> Result<Vec<Vec<f64>>, String> {
    let tree = Tree::build(model, params)?;
    let n = tree.n;
    let zero = vec![0.0; n];
    let opts = Options { gravity: false, damping: false, springs: false };
    let mut m = vec![vec![0.0; n]; n];
    for j in 0..n {
        let mut e = zero.clone();
        e[j] = 1.0;
        let col = tree.inverse_dynamics(q, &zero, &e, opts)?;
        for (i, x) in col.into_iter().enumerate() {
            m[i][j] = x;
        }
    }
    Ok(m)
}

/// Kinetic energy `sum(m v_c^2 / 2 + w . I w / 2)` over all bodies, from the
/// COM velocities and angular velocities of the outward pass.
pub fn kinetic_energy(model: &Model, params: &[f64], q: &[f64], qd: &[f64]) -> Result<f64, String> {
    let tree = Tree::build(model, params)?;
    let zero = vec![0.0; tree.n];
    tree.check_state(q, qd, &zero)?;
    let motion = tree.outward(q, qd, &zero, false);
    Ok(tree
        .bodies
        .iter()
        .map(|b| {
            let bm = tree.body_motion(&motion, b, V3::zeros());
            0.5 * b.mass * bm.v_c.norm_squared() + 0.5 * bm.w_b.dot(&(b.inertia * bm.w_b))
        })
        .sum())
}

/// Potential energy `-sum(m g . r_c)` over all bodies, `r_c` the COM
/// position in N, plus the joints' springs' `sum k_i (q_i - rest_i)^2 / 2`.
pub fn potential_energy(model: &Model, params: &[f64], q: &[f64]) -> Result<f64, String> {
    let tree = Tree::build(model, params)?;
    let zero = vec![0.0; tree.n];
    tree.check_state(q, &zero, &zero)?;
    let motion = tree.outward(q, &zero, &zero, false);
    Ok(tree
        .bodies
        .iter()
        .map(|b| {
            let bm = tree.body_motion(&motion, b, V3::zeros());
            -b.mass * tree.gravity.dot(&bm.com_n)
        })
        .sum::<f64>()
        + tree
            .stiffness
            .iter()
            .zip(q.iter().zip(&tree.rest))
            .map(|(k, (x, r))| 0.5 * k * (x - r) * (x - r))
            .sum::<f64>())
}

/// COM positions in N of every body, in model order (for diagnostics).
pub fn body_positions(model: &Model, params: &[f64], q: &[f64]) -> Result<Vec<[f64; 3]>, String> {
    let tree = Tree::build(model, params)?;
    let zero = vec![0.0; tree.n];
    tree.check_state(q, &zero, &zero)?;
    let motion = tree.outward(q, &zero, &zero, false);
    Ok(tree
        .bodies
        .iter()
        .map(|b| {
            let c = tree.body_motion(&motion, b, V3::zeros()).com_n;
            [c.x, c.y, c.z]
        })
        .collect())
}
