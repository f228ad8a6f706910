//! Straight-line code for polynomials: multivariate Horner over the state
//! variables, with every parameter-only coefficient hoisted into a constant
//! computed once per parameter set, and common subexpressions shared
//! (hash-consing) across all outputs of a function.
//!
//! A polynomial `P` in state variables (sin/cos of coordinates, prismatic
//! positions, velocities, accelerations) with parameter-polynomial
//! coefficients is split as `P = v * Q + R`, where `v` is the state variable
//! appearing in the most terms, and `Q`, `R` are split recursively. A part
//! with no state variables left is a parameter-only polynomial: it becomes
//! a named constant `k[i]` of `Model`, so at run time it costs one load.

use gyrodyn_deriver::poly::{Mono, Poly, Var};
use rustc_hash::FxHashMap;

/// A node of the expression graph.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant from the per-parameter-set table.
    K(usize),
    /// A state variable.
    State(Var),
    /// Sum of two nodes.
    Add(usize, usize),
    /// Difference of two nodes.
    Sub(usize, usize),
    /// Product of two nodes.
    Mul(usize, usize),
    /// Negation.
    Neg(usize),
}

/// Choices of the Horner heuristic. Every choice is deterministic; the
/// emitter tries several and keeps the cheapest per function.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Config {
    /// Break ties between equally frequent atoms towards the newest node
    /// (default: the oldest).
    pub tie_newest: bool,
    /// Treat a term's whole velocity/acceleration monomial (e.g.
    /// `phi_dot*alpha_dot`) as one atom instead of one atom per factor.
    pub velocity_monomials: bool,
    /// Pull trigonometric atoms before velocity atoms when both occur.
    pub trig_first: bool,
    /// Factor out a constant coefficient shared by more terms than any atom.
    pub factor_constants: bool,
}

impl Config {
    /// Every configuration the emitter tries.
    pub fn all() -> Vec<Config> {
        let mut v = Vec::new();
        for tie_newest in [false, true] {
            for velocity_monomials in [false, true] {
                for trig_first in [false, true] {
                    for factor_constants in [false, true] {
                        v.push(Config { tie_newest, velocity_monomials, trig_first, factor_constants });
                    }
                }
            }
        }
        v
    }
}

/// An expression graph with shared nodes, plus the table of hoisted
/// parameter-only constants.
#[derive(Default, Debug)]
pub struct Dag {
    /// The heuristic's choices.
    pub config: Config,
    /// Atoms that are trigonometric (for `Config::trig_first`).
    trig_atoms: rustc_hash::FxHashSet<usize>,
    /// Nodes in creation order (children before parents).
    pub nodes: Vec<Node>,
    index: FxHashMap<Node, usize>,
    /// Hoisted constants: parameter-only polynomials, deduplicated.
    pub constants: Vec<Poly>,
    const_index: FxHashMap<Poly, usize>,
}

/// Counts of floating-point operations.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Flops {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Calls to sin/cos (a `sin_cos` pair counts as 2).
    pub trig: usize,
}

impl Flops {
    /// Total of all operations.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.trig
    }
}

impl Dag {
    /// An empty graph using the given heuristic configuration.
    pub fn with_config(config: Config) -> Dag {
        Dag { config, ..Dag::default() }
    }

    fn intern(&mut self, n: Node) -> usize {
        if let Some(&i) = self.index.get(&n) {
            return i;
        }
        self.nodes.push(n.clone());
        self.index.insert(n, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    /// A hoisted constant for a parameter-only polynomial.
    pub fn constant(&mut self, p: Poly) -> usize {
        let i = match self.const_index.get(&p) {
            Some(&i) => i,
            None => {
                self.constants.push(p.clone());
                self.const_index.insert(p, self.constants.len() - 1);
                self.constants.len() - 1
            }
        };
        self.intern(Node::K(i))
    }

    fn state(&mut self, v: Var) -> usize {
        self.intern(Node::State(v))
    }

    fn add(&mut self, a: usize, b: usize) -> usize {
        let (a, b) = (a.min(b), a.max(b));
        self.intern(Node::Add(a, b))
    }

    fn mul(&mut self, a: usize, b: usize) -> usize {
        let (a, b) = (a.min(b), a.max(b));
        self.intern(Node::Mul(a, b))
    }

    /// Builds nodes for `polys` (`None` for a zero one) in the cheapest of several deterministic
    /// arrangements: plain Horner or block by block (so that mass-matrix entries are shared),
    /// under each heuristic configuration; each is measured in a scratch graph and the cheapest
    /// built here, under this graph's configuration from then on.
    pub fn build_cheapest(&mut self, polys: &[Poly]) -> Vec<Option<usize>> {
        let mut best: Option<(usize, Config, bool)> = None;
        for config in Config::all() {
            for blocks in [false, true] {
                let mut scratch = Dag::with_config(config);
                let roots: Vec<usize> = polys
                    .iter()
                    .filter_map(|t| if blocks { scratch.build_blocks(t) } else { scratch.build(t) })
                    .collect();
                let cost = scratch.flops(&roots).total();
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, config, blocks));
                }
            }
        }
        let (config, blocks) = best.map_or((Config::default(), false), |(_, c, b)| (c, b));
        self.config = config;
        polys.iter().map(|t| if blocks { self.build_blocks(t) } else { self.build(t) }).collect()
    }

    /// Builds a node for a polynomial (`None` when it is zero).
    ///
    /// Each state monomial is first split into *atoms*: the trigonometric
    /// part of one angle (`sin^2 a`, `sin a cos a`, ...) is one atom, and
    /// each velocity, acceleration or prismatic coordinate is one. Atoms are
    /// computed once and shared; Horner then runs over atoms, so a product
    /// such as `sin^2 a` is never rebuilt in a different association.
    pub fn build(&mut self, p: &Poly) -> Option<usize> {
        if p.is_zero() {
            return None;
        }
        let terms: Vec<(Vec<(usize, u16)>, Poly)> =
            p.collect_by(|v| !v.is_constant()).into_iter().map(|(m, c)| (self.atomize(&m), c)).collect();
        self.horner(terms)
    }

    /// The atoms of a state monomial, as `(atom node, exponent)` sorted.
    fn atomize(&mut self, m: &Mono) -> Vec<(usize, u16)> {
        use gyrodyn_deriver::poly::VarKind;
        let mut out: Vec<(usize, u16)> = Vec::new();
        let mut trig: Vec<(usize, Vec<(Var, u16)>)> = Vec::new();
        let mut rates: Vec<(Var, u16)> = Vec::new();
        for &(v, e) in m.factors() {
            match v.kind() {
                VarKind::Sin | VarKind::Cos => match trig.iter_mut().find(|(i, _)| *i == v.index()) {
                    Some(t) => t.1.push((v, e)),
                    None => trig.push((v.index(), vec![(v, e)])),
                },
                VarKind::Vel | VarKind::Acc if self.config.velocity_monomials => rates.push((v, e)),
                _ => {
                    let n = self.state(v);
                    out.push((n, e));
                }
            }
        }
        if !rates.is_empty() {
            let n = self.monomial(&Mono::from_factors(rates));
            out.push((n, 1));
        }
        for (_, factors) in trig {
            let mono = Mono::from_factors(factors);
            let n = self.monomial(&mono);
            self.trig_atoms.insert(n);
            out.push((n, 1));
        }
        out.sort_unstable();
        out
    }

    /// Builds a torque polynomial block by block: `sum_j qdd_j * M_j +
    /// sum_{jk} qd_j qd_k * C_jk + sum_j qd_j * D_j + G`, each coefficient by
    /// Horner. Mass-matrix entries `M_ij` appear in `tau_i` and `tau_j` and in
    /// `mass_matrix`; building them as separate polynomials lets hash-consing
    /// share them.
    pub fn build_blocks(&mut self, p: &Poly) -> Option<usize> {
        use gyrodyn_deriver::poly::VarKind;
        let keyed = p.collect_by(|v| matches!(v.kind(), VarKind::Acc | VarKind::Vel));
        let mut acc: Option<usize> = None;
        for (key, coeff) in keyed {
            let Some(c) = self.build(&coeff) else { continue };
            let term = if key.is_one() {
                c
            } else {
                let k = self.monomial(&key);
                self.mul(k, c)
            };
            acc = Some(match acc {
                Some(a) => self.add(a, term),
                None => term,
            });
        }
        acc
    }

    /// Horner over atoms. Recursion happens only into quotients (depth at
    /// most the largest monomial degree); the remainder is handled by the
    /// loop, so even a polynomial with a huge number of terms cannot
    /// exhaust the stack.
    fn horner(&mut self, terms: Vec<(Vec<(usize, u16)>, Poly)>) -> Option<usize> {
        // Terms without state atoms form one hoisted constant.
        let (consts, mut rest): (Vec<_>, Vec<_>) = terms.into_iter().partition(|(m, _)| m.is_empty());
        let c = (!consts.is_empty()).then(|| Poly::sum(consts.iter().map(|(_, c)| c)));
        let mut parts: Vec<usize> = c.filter(|p| !p.is_zero()).map(|p| self.constant(p)).into_iter().collect();
        let c_present = !parts.is_empty();
        while !rest.is_empty() {
            // A single remaining term: product of its atoms times its constant.
            if rest.len() == 1 {
                let (m, coeff) = &rest[0];
                let mut acc = self.atom_product(m);
                if !coeff.as_constant().is_some_and(|q| q.is_one()) {
                    let k = self.constant(coeff.clone());
                    acc = self.mul(k, acc);
                }
                parts.push(acc);
                break;
            }
            // A sum of single atoms with shared constants: k*(a + b) + ...
            if rest.iter().all(|(m, _)| m.len() == 1 && m[0].1 == 1) {
                let mut by_const: Vec<(Poly, Vec<usize>)> = Vec::new();
                for (m, c) in &rest {
                    match by_const.iter_mut().find(|(k, _)| k == c) {
                        Some(e) => e.1.push(m[0].0),
                        None => by_const.push((c.clone(), vec![m[0].0])),
                    }
                }
                if by_const.len() < rest.len() {
                    for (k, atoms) in by_const {
                        let mut sum = atoms[0];
                        for &a in &atoms[1..] {
                            sum = self.add(sum, a);
                        }
                        let term = if k.as_constant().is_some_and(|q| q.is_one()) {
                            sum
                        } else {
                            let kn = self.constant(k);
                            self.mul(kn, sum)
                        };
                        parts.push(term);
                    }
                    break;
                }
            }
            // A constant shared by more terms than any atom: factor it out,
            // k*(m1 + m2 + ...), so it is multiplied once.
            let mut by_const: FxHashMap<&Poly, usize> = FxHashMap::default();
            for (_, c) in &rest {
                if !c.as_constant().is_some_and(|q| q.is_one()) {
                    *by_const.entry(c).or_insert(0) += 1;
                }
            }
            let best_const = by_const
                .iter()
                .max_by(|x, y| x.1.cmp(y.1).then_with(|| y.0.len().cmp(&x.0.len())))
                .map(|(k, n)| ((*k).clone(), *n));
            let mut atom_counts: FxHashMap<usize, usize> = FxHashMap::default();
            for (m, _) in &rest {
                for (a, _) in m {
                    *atom_counts.entry(*a).or_insert(0) += 1;
                }
            }
            let best_atom = atom_counts.values().copied().max().unwrap_or(0);
            if self.config.factor_constants
                && let Some((k, n)) = best_const
                && n >= 2
                && n > best_atom
            {
                let (with, without): (Vec<_>, Vec<_>) = rest.into_iter().partition(|(_, c)| *c == k);
                let inner: Vec<(Vec<(usize, u16)>, Poly)> = with.into_iter().map(|(m, _)| (m, Poly::one())).collect();
                if let Some(q) = self.horner(inner) {
                    let kn = self.constant(k);
                    let p = self.mul(kn, q);
                    parts.push(p);
                }
                rest = without;
                continue;
            }
            // Pull out the atom appearing in the most terms (ties: the smallest node).
            let mut counts: FxHashMap<usize, usize> = FxHashMap::default();
            for (m, _) in &rest {
                for (a, _) in m {
                    *counts.entry(*a).or_insert(0) += 1;
                }
            }
            let cfg = self.config;
            let trig_atoms = &self.trig_atoms;
            let rank = |a: usize, n: usize| (cfg.trig_first && trig_atoms.contains(&a), n);
            let Some(a) = counts
                .iter()
                .max_by(|x, y| {
                    let by = rank(*x.0, *x.1).cmp(&rank(*y.0, *y.1));
                    by.then(if cfg.tie_newest { x.0.cmp(y.0) } else { y.0.cmp(x.0) })
                })
                .map(|(a, _)| *a)
            else {
                break;
            };
            let (with, without): (Vec<_>, Vec<_>) = rest.into_iter().partition(|(m, _)| m.iter().any(|(b, _)| *b == a));
            let quotient: Vec<(Vec<(usize, u16)>, Poly)> = with
                .into_iter()
                .map(|(m, c)| {
                    let m = m
                        .into_iter()
                        .filter_map(|(b, e)| match (b == a, e) {
                            (true, 1) => None,
                            (true, e) => Some((b, e - 1)),
                            (false, e) => Some((b, e)),
                        })
                        .collect();
                    (m, c)
                })
                .collect();
            if let Some(q) = self.horner(quotient) {
                let p = self.mul(a, q);
                parts.push(p);
            }
            rest = without;
        }
        // Associate as the recursive form would, p1 + (p2 + (... + pn)) + c,
        // so that equal tails of different polynomials share nodes.
        let c_node = if c_present { Some(parts.remove(0)) } else { None };
        let mut it = parts.into_iter().rev();
        let last = it.next();
        let sum = last.map(|l| it.fold(l, |acc, p| self.add(p, acc)));
        match (sum, c_node) {
            (Some(x), Some(y)) => Some(self.add(x, y)),
            (x, y) => x.or(y),
        }
    }

    /// Product of atoms with exponents.
    fn atom_product(&mut self, m: &[(usize, u16)]) -> usize {
        let mut acc: Option<usize> = None;
        for &(a, e) in m {
            let mut p = a;
            for _ in 1..e {
                p = self.mul(p, a);
            }
            acc = Some(match acc {
                Some(x) => self.mul(x, p),
                None => p,
            });
        }
        acc.unwrap_or_else(|| self.constant(Poly::one()))
    }

    /// The product of a monomial's factors, sharing sub-products.
    fn monomial(&mut self, m: &Mono) -> usize {
        let atoms: Vec<(usize, u16)> = m.factors().iter().map(|&(v, e)| (self.state(v), e)).collect();
        self.atom_product(&atoms)
    }

    /// Operation count of the nodes reachable from `roots`.
    pub fn flops(&self, roots: &[usize]) -> Flops {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = roots.to_vec();
        let mut f = Flops::default();
        while let Some(i) = stack.pop() {
            if seen[i] {
                continue;
            }
            seen[i] = true;
            match self.nodes[i] {
                Node::K(_) | Node::State(_) => {}
                Node::Add(a, b) | Node::Sub(a, b) => {
                    f.add += 1;
                    stack.extend([a, b]);
                }
                Node::Mul(a, b) => {
                    f.mul += 1;
                    stack.extend([a, b]);
                }
                Node::Neg(a) => stack.push(a),
            }
        }
        f
    }

    /// The nodes reachable from `roots`, in creation (topological) order.
    pub fn reachable(&self, roots: &[usize]) -> Vec<usize> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = roots.to_vec();
        while let Some(i) = stack.pop() {
            if seen[i] {
                continue;
            }
            seen[i] = true;
            match self.nodes[i] {
                Node::K(_) | Node::State(_) => {}
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => stack.extend([a, b]),
                Node::Neg(a) => stack.push(a),
            }
        }
        (0..self.nodes.len()).filter(|&i| seen[i]).collect()
    }

    /// Numeric value of a node (for tests): `k` gives the constants, `state`
    /// the state variables.
    pub fn eval(&self, root: usize, k: &[f64], state: &impl Fn(Var) -> f64) -> f64 {
        let mut vals = vec![0.0; root + 1];
        for i in 0..=root {
            vals[i] = match self.nodes[i] {
                Node::K(j) => k[j],
                Node::State(v) => state(v),
                Node::Add(a, b) => vals[a] + vals[b],
                Node::Sub(a, b) => vals[a] - vals[b],
                Node::Mul(a, b) => vals[a] * vals[b],
                Node::Neg(a) => -vals[a],
            };
        }
        vals[root]
    }
}
