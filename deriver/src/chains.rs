//! Serial DH chains, one per body: the thesis's "each COM is the end
//! effector of its own chain from the neck".
//!
//! A [`Chain`] is a base transform (N to DH frame 0), a list of [`Link`]s —
//! standard DH rows `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)`, with a joint
//! variable in `theta` (revolute) or `d` (prismatic), or fixed transforms
//! where no single DH row exists — and the rotation from the last DH frame
//! to the body's principal axes. The last frame's origin is the body's COM.
//!
//! [`build_chains`] constructs the tables from the model's body tree by the
//! DH rules: each row's `x` axis runs along the common normal of consecutive
//! joint axes, so `a` and `d` are the distances the thesis writes by hand
//! (for the single gyroscope it reproduces Tables 4.3 and 4.4 exactly).
//! Where a joint axis is oblique (a tilted mount given by an angle
//! parameter) the constant part is kept as a fixed transform instead.

use crate::angle::{Angle, AngleAtom};
use crate::geom::{Mat3, Transform, Vec3, align_z_to, axis_index, cross, dot, vconst, vsub, vzero};
use crate::model::{Body, JointKind, Model, Placement, Step};
use crate::poly::{Poly, Var};
use crate::rational::Q;

/// One standard DH row.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    /// Angle about `z_{i-1}` (holds the joint variable of a revolute row).
    pub theta: Angle,
    /// Offset along `z_{i-1}` (holds the joint variable of a prismatic row).
    pub d: Poly,
    /// Length along `x_i`.
    pub a: Poly,
    /// Twist about `x_i`.
    pub alpha: Angle,
    /// The joint of this row: coordinate, kind, and the sign with which the
    /// coordinate enters (`theta = +phi + ...` or `theta = -phi + ...`).
    pub joint: Option<(usize, JointKind, i64)>,
}

impl DhRow {
    /// A row without a joint variable.
    pub fn fixed(theta: Angle, d: Poly, a: Poly, alpha: Angle) -> DhRow {
        DhRow { theta, d, a, alpha, joint: None }
    }

    /// The homogeneous transform `A_i^{i-1}` of the row.
    pub fn transform(&self) -> Transform {
        Transform::dh(&self.theta, &self.d, &self.a, &self.alpha)
    }
}

/// A link of a chain.
#[derive(Clone, Debug, PartialEq)]
pub enum Link {
    /// A DH row (with or without a joint variable).
    Row(DhRow),
    /// A constant transform that is not a single DH row.
    Fixed(Transform),
}

impl Link {
    /// The link's transform.
    pub fn transform(&self) -> Transform {
        match self {
            Link::Row(r) => r.transform(),
            Link::Fixed(t) => t.clone(),
        }
    }

    /// The joint carried by the link, if any.
    pub fn joint(&self) -> Option<(usize, JointKind, i64)> {
        match self {
            Link::Row(r) => r.joint,
            Link::Fixed(_) => None,
        }
    }
}

/// The chain from the neck to one body's COM.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The body (index into `Model::bodies`).
    pub body: usize,
    /// N -> DH frame 0.
    pub base: Transform,
    /// The links, in order from the base.
    pub links: Vec<Link>,
    /// `omega_body = to_body * omega_last_frame`.
    pub to_body: Mat3,
}

impl Chain {
    /// The coordinates the chain moves, in chain order.
    pub fn coords(&self) -> Vec<usize> {
        self.links.iter().filter_map(|l| l.joint().map(|j| j.0)).collect()
    }
}

/// Builds every body's chain.
pub fn build_chains(model: &Model) -> Vec<Chain> {
    model.bodies.iter().enumerate().map(|(i, b)| chain_for(model, i, b)).collect()
}

fn chain_for(model: &Model, index: usize, body: &Body) -> Chain {
    match &body.placement {
        Placement::Dh(spec) => Chain {
            body: index,
            base: spec.base.clone(),
            links: spec.rows.iter().cloned().map(Link::Row).collect(),
            to_body: spec.to_body.clone(),
        },
        Placement::Tree { frame, com, axes } => {
            let mut path = Vec::new();
            let mut f = Some(*frame);
            while let Some(i) = f {
                path.push(i);
                f = model.frames[i].parent;
            }
            let steps: Vec<&Step> = path.iter().rev().flat_map(|&i| model.frames[i].steps.iter()).collect();
            let mut b = Builder::new(model);
            for s in steps {
                b.step(s);
            }
            b.finish(index, com, axes)
        }
    }
}

/// Incremental DH construction (see the module docs).
///
/// Invariant: `pending` is the transform from frame `G` — the last DH frame
/// moved by the open row's joint variable but not yet by its constant tail —
/// to the current physical frame.
struct Builder<'m> {
    model: &'m Model,
    base: Option<Transform>,
    links: Vec<Link>,
    open: Option<DhRow>,
    pending: Transform,
}

impl<'m> Builder<'m> {
    fn new(model: &'m Model) -> Self {
        Builder { model, base: None, links: Vec::new(), open: None, pending: Transform::identity() }
    }

    fn step(&mut self, s: &Step) {
        match s {
            Step::Translate(v) => self.pending = self.pending.then(&Transform::translation(v.clone())),
            Step::Rotate(r) => self.pending = self.pending.then(&Transform::rotation(r.clone())),
            Step::Joint { coord, axis } => self.joint(*coord, axis),
        }
    }

    fn joint(&mut self, coord: usize, u: &[Q; 3]) {
        let w = self.pending.rot.apply(&vconst(u.clone()));
        let p = self.pending.pos.clone();
        let align = align_z_to(u);
        // R' (physical frame -> new DH frame, maps u to z) and delta.
        let (r_prime, delta) = match self.open.take() {
            None => {
                self.base = Some(Transform { rot: self.pending.rot.mul(&align), pos: p });
                (align.transpose(), Poly::zero())
            }
            Some(mut row) => match common_normal(&w, &p) {
                Some(tail) => {
                    row.theta = row.theta.add(&tail.theta);
                    row.d = &row.d + &tail.d;
                    row.a = tail.a.clone();
                    row.alpha = tail.alpha.clone();
                    let f = Transform::dh(&tail.theta, &tail.d, &tail.a, &tail.alpha);
                    let rel = f.inverse().then(&self.pending);
                    self.links.push(Link::Row(row));
                    // rel = Tz(delta) R' by construction of the common normal.
                    (rel.rot, rel.pos[2].clone())
                }
                None => {
                    self.links.push(Link::Row(row));
                    self.links.push(Link::Fixed(Transform { rot: self.pending.rot.mul(&align), pos: p }));
                    (align.transpose(), Poly::zero())
                }
            },
        };
        let kind = self.model.coords[coord].kind;
        let row = match kind {
            JointKind::Revolute => DhRow {
                theta: Angle::coord(coord),
                d: delta,
                a: Poly::zero(),
                alpha: Angle::zero(),
                joint: Some((coord, kind, 1)),
            },
            JointKind::Prismatic => DhRow {
                theta: Angle::zero(),
                d: &Poly::var(Var::pos(coord)) + &delta,
                a: Poly::zero(),
                alpha: Angle::zero(),
                joint: Some((coord, kind, 1)),
            },
        };
        self.open = Some(row);
        self.pending = Transform::rotation(r_prime);
    }

    fn finish(mut self, body: usize, com: &Vec3, axes: &Mat3) -> Chain {
        let tool = self.pending.rot.apply(com);
        let tool = [&tool[0] + &self.pending.pos[0], &tool[1] + &self.pending.pos[1], &tool[2] + &self.pending.pos[2]];
        let body_rot = self.pending.rot.mul(axes);
        let Some(mut row) = self.open.take() else {
            return Chain {
                body,
                base: Transform { rot: body_rot, pos: tool },
                links: Vec::new(),
                to_body: Mat3::identity(),
            };
        };
        row.d = &row.d + &tool[2];
        row.a = tool[0].clone();
        self.links.push(Link::Row(row));
        let mut last = Mat3::identity();
        if !tool[1].is_zero() {
            // Reach the y offset with a tool row; pick the sign that keeps
            // `a` reading positively (the thesis's `theta = -pi/2, a = y_H`).
            let (q, a) = if tool[1].terms()[0].1.is_negative() { (3, -&tool[1]) } else { (1, tool[1].clone()) };
            let t = Angle::quarter_turns(q);
            last = Mat3::rot_z(&t);
            self.links.push(Link::Row(DhRow::fixed(t, Poly::zero(), a, Angle::zero())));
        }
        Chain {
            body,
            base: self.base.unwrap_or_else(Transform::identity),
            links: self.links,
            to_body: body_rot.transpose().mul(&last),
        }
    }
}

/// The constant tail `Rz(theta) Tz(d) Tx(a) Rx(alpha)` of a DH row whose
/// next joint axis has exact direction `w` through point `p` (both in the
/// frame whose z axis is the current joint axis through the origin), when
/// one exists with exact angles.
fn common_normal(w: &Vec3, p: &Vec3) -> Option<Tail> {
    let wc: [Q; 3] = [w[0].as_constant()?, w[1].as_constant()?, w[2].as_constant()?];
    match axis_index(&wc) {
        Some((2, s)) => {
            // Parallel axes: the normal runs along p's perpendicular part.
            let alpha = Angle::quarter_turns(if s > 0 { 0 } else { 2 });
            let (theta, a) = match (p[0].is_zero(), p[1].is_zero()) {
                (true, true) => (0, Poly::zero()),
                (_, true) => (0, p[0].clone()),
                (true, _) => (1, p[1].clone()),
                _ => return None,
            };
            Some(Tail { theta: Angle::quarter_turns(theta), d: p[2].clone(), a, alpha })
        }
        Some((axis, _)) => {
            // Perpendicular axes: x_i = z_{i-1} x w.
            let n = cross(&vconst([Q::ZERO, Q::ZERO, Q::ONE]), w);
            let nc = [n[0].as_constant()?, n[1].as_constant()?, Q::ZERO];
            let theta = match axis_index(&nc)? {
                (0, 1) => 0,
                (1, 1) => 1,
                (0, _) => 2,
                _ => 3,
            };
            debug_assert!(axis < 2);
            Some(Tail {
                theta: Angle::quarter_turns(theta),
                d: p[2].clone(),
                a: dot(p, &n),
                alpha: Angle::quarter_turns(1),
            })
        }
        None => None,
    }
}

struct Tail {
    theta: Angle,
    d: Poly,
    a: Poly,
    alpha: Angle,
}

/// `T_i^0` for every link (index `i` holds the product of the first `i + 1`
/// link transforms).
pub fn link_products(chain: &Chain) -> Vec<Transform> {
    let mut out = Vec::with_capacity(chain.links.len());
    let mut t = Transform::identity();
    for l in &chain.links {
        t = t.then(&l.transform());
        out.push(t.clone());
    }
    out
}

/// Position of the chain's end (the COM) in N.
pub fn end_position(chain: &Chain) -> Vec3 {
    let t = link_products(chain).last().cloned().unwrap_or_else(Transform::identity);
    chain.base.then(&t).pos
}

/// Name of a row's angle atoms for printing.
pub fn atom_name(model: &Model) -> impl Fn(AngleAtom) -> String + '_ {
    move |a| match a {
        AngleAtom::Coord(i) => model.coords.get(i).map_or_else(|| format!("q{i}"), |c| c.name.clone()),
        AngleAtom::Const(i) => model.params.get(i).map_or_else(|| format!("p{i}"), |p| p.name.clone()),
    }
}

/// Checks the chain's geometry against the body tree: the DH end position
/// must equal the tree's COM position exactly. Used by tests and debug builds.
pub fn tree_com_position(model: &Model, body: usize) -> Option<Vec3> {
    let Placement::Tree { frame, com, .. } = &model.bodies.get(body)?.placement else {
        return None;
    };
    let mut path = Vec::new();
    let mut f = Some(*frame);
    while let Some(i) = f {
        path.push(i);
        f = model.frames[i].parent;
    }
    let mut t = Transform::identity();
    for &i in path.iter().rev() {
        for s in &model.frames[i].steps {
            let step = match s {
                Step::Translate(v) => Transform::translation(v.clone()),
                Step::Rotate(r) => Transform::rotation(r.clone()),
                Step::Joint { coord, axis } => match model.coords[*coord].kind {
                    JointKind::Revolute => Transform::rotation(Mat3::rot_about(axis, &Angle::coord(*coord))),
                    JointKind::Prismatic => {
                        let q = Poly::var(Var::pos(*coord));
                        Transform::translation(axis.clone().map(|c| q.scale(&c)))
                    }
                },
            };
            t = t.then(&step);
        }
    }
    let p = t.then(&Transform::translation(com.clone())).pos;
    Some(vsub(&p, &vzero()))
}
