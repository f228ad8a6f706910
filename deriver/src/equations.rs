//! The equations of motion in grouped, reviewable form.
//!
//! Each `tau_i` is split into blocks: coefficient x acceleration, coefficient
//! x velocity product, damping (linear in one velocity), and position-only
//! terms (gravity). Every coefficient is a polynomial in the parameters; one
//! with several terms becomes a named constant group `a_k` (the thesis's
//! `a1..a6`, found automatically). Groups are normalised — integer content
//! and sign pulled out — so `P`, `-P` and `2P` share one name.

use crate::lagrange::Derivation;
use crate::model::Model;
use crate::poly::{Mono, Poly, Var, VarKind};
use crate::rational::Q;
use rustc_hash::FxHashMap;

/// A named parameter-only polynomial.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// `a1`, `a2`, ...
    pub name: String,
    /// Its definition (primitive: integer coefficients with gcd 1).
    pub poly: Poly,
}

/// The constant factor of a term.
#[derive(Clone, Debug, PartialEq)]
pub enum Factor {
    /// No parameter factor.
    One,
    /// A named group.
    Group(usize),
    /// A single parameter monomial (printed inline, e.g. `I_Wzz`).
    Params(Mono),
}

/// `coeff * factor * state`.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// Rational coefficient.
    pub coeff: Q,
    /// Constant factor.
    pub factor: Factor,
    /// State part beyond the block's key: sin/cos of coordinates and
    /// prismatic coordinates.
    pub state: Mono,
}

/// The kind of a block.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BlockKind {
    /// Coefficient x one acceleration.
    Acceleration,
    /// Coefficient x a product of two velocities.
    VelocityProduct,
    /// Coefficient x one velocity (damping).
    Velocity,
    /// Terms with no velocity or acceleration (gravity).
    Position,
}

/// Terms sharing one key (an acceleration, a velocity product, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// The kind.
    pub kind: BlockKind,
    /// The acceleration / velocity monomial (`1` for position terms).
    pub key: Mono,
    /// The terms; their sum times `key` is the block's value.
    pub terms: Vec<Term>,
}

/// One grouped equation.
#[derive(Clone, Debug, PartialEq)]
pub struct Equation {
    /// The coordinate.
    pub coord: usize,
    /// The blocks, in printing order.
    pub blocks: Vec<Block>,
}

/// All equations in grouped form.
#[derive(Clone, Debug, PartialEq)]
pub struct Equations {
    /// Named constant groups.
    pub groups: Vec<Group>,
    /// One per coordinate, in order.
    pub equations: Vec<Equation>,
}

fn kind_of(key: &Mono) -> BlockKind {
    let (acc, vel) = key.factors().iter().fold((0, 0), |(a, v), (x, e)| match x.kind() {
        VarKind::Acc => (a + e, v),
        VarKind::Vel => (a, v + e),
        _ => (a, v),
    });
    match (acc, vel) {
        (a, _) if a > 0 => BlockKind::Acceleration,
        (_, 0) => BlockKind::Position,
        (_, 1) => BlockKind::Velocity,
        _ => BlockKind::VelocityProduct,
    }
}

/// Sign normalisation for group names: most terms positive; on a tie, the
/// last term positive.
fn normalise(p: &Poly) -> (Q, Poly) {
    let (k, prim) = p.primitive();
    let pos = prim.terms().iter().filter(|(_, c)| !c.is_negative()).count();
    let neg = prim.len() - pos;
    let flip = neg > pos || (neg == pos && prim.terms().last().is_some_and(|(_, c)| c.is_negative()));
    if flip { (-k, prim.neg()) } else { (k, prim) }
}

/// The prefix of the group names `<prefix>1, <prefix>2, ...`: the first of `a`, `k`, `c`, `grp`,
/// `grp_`, `grp__`, ... that no parameter or coordinate name of that form uses (a coordinate `a1`
/// would otherwise print like the group `a1`). The last fallback, `grp_`, had been taken without
/// that check: parameters `a1`, `k1`, `c1`, `grp1` and `grp_1` made a group `grp_1` print like the
/// parameter (helper-58).
fn group_prefix(model: &Model) -> String {
    let names = || model.params.iter().map(|p| p.name.as_str()).chain(model.coords.iter().map(|c| c.name.as_str()));
    let taken = |pre: &str| {
        names().any(|n| {
            n.strip_prefix(pre).is_some_and(|rest| !rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit()))
        })
    };
    let fixed = ["a", "k", "c", "grp"].into_iter().map(String::from);
    // Each name rules out at most one of `grp_`, `grp__`, ...: one is free within names + 1.
    let underscores = (1..).map(|n| format!("grp{}", "_".repeat(n)));
    fixed.chain(underscores).find(|pre| !taken(pre)).unwrap_or_default()
}

/// Groups the torques of a derivation.
pub fn group(d: &Derivation) -> Equations {
    group_polys(&d.model, &d.tau)
}

/// Groups arbitrary torque polynomials of a model.
pub fn group_polys(model: &Model, tau: &[Poly]) -> Equations {
    let prefix = group_prefix(model);
    let mut groups: Vec<Group> = Vec::new();
    let mut index: FxHashMap<Poly, usize> = FxHashMap::default();
    let mut equations = Vec::new();
    for (i, t) in tau.iter().enumerate() {
        let mut blocks: Vec<Block> = Vec::new();
        let mut by_key: FxHashMap<Mono, usize> = FxHashMap::default();
        let mut collected = t.collect_by(|v| !v.is_constant());
        // Stable order: block kind, then key, then state.
        collected.sort_by(|(a, _), (b, _)| {
            let (ka, sa) = a.split(|v| matches!(v.kind(), VarKind::Acc | VarKind::Vel));
            let (kb, sb) = b.split(|v| matches!(v.kind(), VarKind::Acc | VarKind::Vel));
            (kind_of(&ka), key_order(&ka), sa).cmp(&(kind_of(&kb), key_order(&kb), sb))
        });
        for (state_mono, coeff) in collected {
            let (key, state) = state_mono.split(|v| matches!(v.kind(), VarKind::Acc | VarKind::Vel));
            let kind = kind_of(&key);
            let term = if coeff.len() == 1 {
                let (m, c) = &coeff.terms()[0];
                let factor = if m.is_one() { Factor::One } else { Factor::Params(m.clone()) };
                Term { coeff: c.clone(), factor, state }
            } else {
                let (k, prim) = normalise(&coeff);
                let gi = *index.entry(prim.clone()).or_insert_with(|| {
                    groups.push(Group { name: format!("{prefix}{}", groups.len() + 1), poly: prim });
                    groups.len() - 1
                });
                Term { coeff: k, factor: Factor::Group(gi), state }
            };
            let bkey = if kind == BlockKind::Position { Mono::one() } else { key };
            match by_key.get(&bkey) {
                Some(&b) if kind != BlockKind::Position => blocks[b].terms.push(term),
                _ => {
                    if kind == BlockKind::Position {
                        // Position terms each stand alone.
                        blocks.push(Block { kind, key: bkey, terms: vec![term] });
                    } else {
                        by_key.insert(bkey.clone(), blocks.len());
                        blocks.push(Block { kind, key: bkey, terms: vec![term] });
                    }
                }
            }
        }
        equations.push(Equation { coord: i, blocks });
    }
    Equations { groups, equations }
}

/// Orders keys by the coordinates of their acceleration/velocity factors.
fn key_order(key: &Mono) -> Vec<(usize, u16)> {
    key.factors().iter().map(|(v, e)| (v.index(), *e)).collect()
}

impl Equations {
    /// Re-expands the grouped form into polynomials (inverse of grouping;
    /// used to check that grouping loses nothing).
    pub fn expand(&self) -> Vec<Poly> {
        self.equations
            .iter()
            .map(|eq| {
                let parts: Vec<Poly> = eq
                    .blocks
                    .iter()
                    .flat_map(|b| {
                        b.terms.iter().map(move |t| {
                            let f = match &t.factor {
                                Factor::One => Poly::one(),
                                Factor::Group(g) => self.groups[*g].poly.clone(),
                                Factor::Params(m) => Poly::term(m.clone(), Q::ONE),
                            };
                            f.mul_term(&t.state.mul(&b.key), &t.coeff)
                        })
                    })
                    .collect();
                Poly::sum(parts.iter())
            })
            .collect()
    }

    /// Operations needed to evaluate the equations exactly as printed
    /// (group definitions included): a product of `n` factors (powers
    /// counted as repeated factors, a rational coefficient other than ±1 as
    /// one factor) costs `n - 1` multiplications, a sum of `n` terms `n - 1`
    /// additions, and each block's parenthesised coefficient is multiplied
    /// once by its key. Returns `(additions, multiplications)`.
    pub fn operation_count(&self) -> (usize, usize) {
        fn product(coeff: &Q, factors: usize) -> usize {
            let n = factors + usize::from(!(coeff.is_one() || coeff.is_minus_one()));
            n.saturating_sub(1)
        }
        let (mut add, mut mul) = (0usize, 0usize);
        for g in &self.groups {
            add += g.poly.len().saturating_sub(1);
            mul += g.poly.terms().iter().map(|(m, c)| product(c, m.degree() as usize)).sum::<usize>();
        }
        for eq in &self.equations {
            let mut terms = 0usize;
            for b in &eq.blocks {
                for t in &b.terms {
                    let factor = match &t.factor {
                        Factor::One => 0,
                        Factor::Group(_) => 1,
                        Factor::Params(m) => m.degree() as usize,
                    };
                    let key = if b.terms.len() == 1 { b.key.degree() as usize } else { 0 };
                    mul += product(&t.coeff, factor + t.state.degree() as usize + key);
                }
                if b.terms.len() > 1 {
                    add += b.terms.len() - 1;
                    mul += b.key.degree() as usize;
                }
                terms += 1;
            }
            add += terms.saturating_sub(1);
        }
        (add, mul)
    }

    /// Numeric values of the groups at the given parameter values.
    pub fn group_values(&self, value: &impl Fn(Var) -> f64) -> Vec<f64> {
        self.groups.iter().map(|g| g.poly.eval(value)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_prefers_positive() {
        let p = |i: usize| Poly::var(Var::param(i));
        // -I0 + I1 - I2 + I3: tie, last positive -> keep
        let a = Poly::sum([p(0).neg(), p(1), p(2).neg(), p(3)].iter());
        let (k, n) = normalise(&a);
        assert_eq!((k, n), (Q::ONE, a.clone()));
        // 2*I0 - 2*I1 - 2*I2: majority negative -> flip, content 2
        let b = Poly::sum([p(0), p(1).neg(), p(2).neg()].iter()).scale(&Q::int(2));
        let (k, n) = normalise(&b);
        assert_eq!(k, Q::int(-2));
        assert_eq!(n.scale(&k), b);
    }

    /// Group names never print like a parameter or a coordinate: a coordinate `a1` moves the
    /// groups to `k1, k2, ...`, and one named `k1` as well to `c1, ...`.
    #[test]
    fn group_names_avoid_coordinate_names() {
        let spec = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/single_gyro.yaml")).unwrap();
        let prefix = |src: &str| {
            let out = crate::derive_str(src, "t.yaml", &crate::Limits::default()).unwrap();
            out.equations.groups.iter().map(|g| g.name.chars().next().unwrap()).collect::<String>()
        };
        assert!(prefix(&spec).chars().all(|c| c == 'a'));
        let a1 = spec.replace("coordinate: phi", "coordinate: a1");
        assert_ne!(a1, spec);
        assert!(prefix(&a1).chars().all(|c| c == 'k'), "{}", prefix(&a1));
        let k1 = a1.replace("coordinate: alpha", "coordinate: k1");
        assert!(prefix(&k1).chars().all(|c| c == 'c'), "{}", prefix(&k1));
        // Parameters a1, k1, c1, grp1 and grp_1 (unused ones count too) leave `grp__`; the last
        // fallback, `grp_`, had been taken unchecked, and a group `grp_1` printed like the
        // parameter (helper-58).
        let names = |src: &str| {
            let out = crate::derive_str(src, "t.yaml", &crate::Limits::default()).unwrap();
            out.equations.groups.iter().map(|g| g.name.clone()).collect::<Vec<_>>()
        };
        let taken = spec.replace("parameters:\n", "parameters:\n  a1: 1\n  k1: 1\n  c1: 1\n  grp1: 1\n  grp_1: 1\n");
        assert_ne!(taken, spec);
        let groups = names(&taken);
        assert!(!groups.is_empty() && groups.iter().all(|g| g.starts_with("grp__")), "{groups:?}");
        let one_short = taken.replace("  grp_1: 1\n", "");
        assert!(names(&one_short).iter().all(|g| g.starts_with("grp_") && !g.starts_with("grp__")));
    }
}
