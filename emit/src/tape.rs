//! The emitter's straight-line code, run without compiling it: a [`Program`] is the expression
//! graph of [`crate::dag`] for some polynomials (Horner block by block, as the generated functions
//! may be), pruned to what they need and flattened into a list of register operations.
//!
//! The CLI's inner loops (a free gimbal's integration evaluates its equations millions of times)
//! run it instead of the term-by-term [`gyrodyn_deriver::eval::Evaluator`]: the same exact
//! polynomials, rearranged by Horner with shared subexpressions, so a call costs what the
//! generated code's operation count says (within 0-11 %) plus the dispatch of each operation. A program does not
//! depend on parameter values: [`Program::constants`] computes its hoisted parameter-only
//! constants for one set of values, and [`Program::run`] evaluates at a state with them.
//!
//! The arithmetic is the generated code's, not the term-by-term evaluator's: within a few ulps of
//! the sum of the terms' magnitudes as it is (a review against 50-digit arithmetic on every shipped
//! spec: 6e-16 against its 3e-16), but its intermediate products differ, so a state near the
//! limits of f64 (rates of 1e155) may overflow where the terms did not, or the reverse; the CLI
//! refuses a torque that is not finite, naming the row.
//!
//! Registers: first the constants, then the state variables the polynomials use (sines and
//! cosines of angles, prismatic positions, rates, accelerations), then one per operation in
//! topological order.

use crate::dag::{Dag, Node};
use gyrodyn_deriver::eval::constant_value;
use gyrodyn_deriver::poly::{Poly, Var, VarKind};

/// One operation: its result goes to the next register.
#[derive(Clone, Copy, Debug)]
enum Op {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Neg(u32),
}

/// Polynomials compiled into register operations, independent of parameter values.
#[derive(Clone, Debug)]
pub struct Program {
    /// The hoisted parameter-only constants (registers `0..constants.len()`).
    constants: Vec<Poly>,
    /// The state variables loaded into the next registers, in order.
    loads: Vec<Var>,
    /// The operations, each writing the register after the previous one's.
    ops: Vec<Op>,
    /// The register holding each output (`None`: the polynomial is zero).
    outputs: Vec<Option<u32>>,
}

impl Program {
    /// Compiles `polys` (in the state variables of a model's coordinates and its constant
    /// parameters), block by block under the default heuristic: within 0-11 % of the operations
    /// of the cheapest arrangement the generated code searches for (head3_gyro's torques: 644
    /// against 609), in a fortieth of the time (1 ms against 51 ms), which a run pays once.
    pub fn new(polys: &[Poly]) -> Program {
        let mut dag = Dag::default();
        let roots: Vec<Option<usize>> = polys.iter().map(|p| dag.build_blocks(p)).collect();
        let live = dag.reachable(&roots.iter().flatten().copied().collect::<Vec<_>>());
        // Registers: the graph's constants as they are numbered, then loads, then operations.
        let mut constants: Vec<Poly> = Vec::new();
        let mut constant_reg = vec![u32::MAX; dag.constants.len()];
        let mut reg = vec![u32::MAX; dag.nodes.len()];
        for &i in &live {
            if let Node::K(j) = dag.nodes[i] {
                if constant_reg[j] == u32::MAX {
                    constant_reg[j] = constants.len() as u32;
                    constants.push(dag.constants[j].clone());
                }
                reg[i] = constant_reg[j];
            }
        }
        let mut loads = Vec::new();
        for &i in &live {
            if let Node::State(v) = dag.nodes[i] {
                reg[i] = (constants.len() + loads.len()) as u32;
                loads.push(v);
            }
        }
        let mut ops = Vec::new();
        for &i in &live {
            let op = match dag.nodes[i] {
                Node::K(_) | Node::State(_) => continue,
                Node::Add(a, b) => Op::Add(reg[a], reg[b]),
                Node::Sub(a, b) => Op::Sub(reg[a], reg[b]),
                Node::Mul(a, b) => Op::Mul(reg[a], reg[b]),
                Node::Neg(a) => Op::Neg(reg[a]),
            };
            reg[i] = (constants.len() + loads.len() + ops.len()) as u32;
            ops.push(op);
        }
        let outputs = roots.iter().map(|r| r.map(|i| reg[i])).collect();
        Program { constants, loads, ops, outputs }
    }

    /// How many polynomials the program evaluates.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// How many operations one run costs (additions, multiplications, negations; the sines and
    /// cosines of the loads come on top).
    pub fn operations(&self) -> usize {
        self.ops.len()
    }

    /// The hoisted constants at parameter values `params` (SI, indexed like the model's
    /// parameters), for [`Program::run`].
    pub fn constants(&self, params: &[f64]) -> Vec<f64> {
        self.constants.iter().map(|c| c.eval(&|v| constant_value(params, v))).collect()
    }

    /// The polynomials at the state `q`, `qd`, `qdd` (indexed like the model's coordinates),
    /// with `constants` from [`Program::constants`], into `out` (one entry per polynomial);
    /// `registers` is scratch space, reused between calls.
    pub fn run(
        &self,
        constants: &[f64],
        (q, qd, qdd): (&[f64], &[f64], &[f64]),
        registers: &mut Vec<f64>,
        out: &mut [f64],
    ) {
        registers.clear();
        registers.reserve(constants.len() + self.loads.len() + self.ops.len());
        registers.extend_from_slice(constants);
        registers.extend(self.loads.iter().map(|v| {
            let i = v.index();
            match v.kind() {
                VarKind::Sin => q[i].sin(),
                VarKind::Cos => q[i].cos(),
                VarKind::Vel => qd[i],
                VarKind::Acc => qdd[i],
                VarKind::Pos => q[i],
                // (Constants are hoisted, never loaded: NaN would make a misuse visible.)
                _ => f64::NAN,
            }
        }));
        for op in &self.ops {
            let r = registers.as_slice();
            let v = match *op {
                Op::Add(a, b) => r[a as usize] + r[b as usize],
                Op::Sub(a, b) => r[a as usize] - r[b as usize],
                Op::Mul(a, b) => r[a as usize] * r[b as usize],
                Op::Neg(a) => -r[a as usize],
            };
            registers.push(v);
        }
        for (o, r) in out.iter_mut().zip(&self.outputs) {
            *o = r.map_or(0.0, |r| registers[r as usize]);
        }
    }
}

/// The polynomials of the free rows of a system whose coordinates `free` are integrated: for each
/// free coordinate `a` (in the order of `free`) whose equation is the sum of the parts
/// `equations[a]` (one part, or a regressor form's `Y0, Y1, ...`), each part with every free
/// acceleration set to zero; then the upper triangle of the free mass matrix, row by row,
/// `d/d qdd_g` of each part of `a`'s equation for `g` in `free[a..]`. Part `p` of output `o` is
/// polynomial `o * parts + p`.
pub fn free_rows(equations: &[Vec<Poly>], free: &[usize]) -> Vec<Poly> {
    let free_acc = |v: Var| v.kind() == VarKind::Acc && free.contains(&v.index());
    let mut polys: Vec<Poly> = Vec::new();
    for eq in equations {
        polys.extend(eq.iter().map(|p| {
            Poly::from_terms(p.terms().iter().filter(|(m, _)| !m.factors().iter().any(|(v, _)| free_acc(*v))).cloned())
        }));
    }
    for (a, eq) in equations.iter().enumerate() {
        for &g in &free[a..] {
            polys.extend(eq.iter().map(|p| p.partial(Var::acc(g))));
        }
    }
    polys
}

/// Scratch space for [`Program::run_weighted`], reused between calls: the registers and the
/// polynomials' values.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    registers: Vec<f64>,
    values: Vec<f64>,
}

impl Program {
    /// [`Program::run`], then into `out` each output `o` as the weighted sum of its parts,
    /// `sum_p weights[p] * poly[o * weights.len() + p]` (one weight of 1: the polynomials
    /// themselves; a regressor form's `1, theta_1, ...`: `Y0 + sum_k theta_k Y_k`).
    pub fn run_weighted(
        &self,
        constants: &[f64],
        state: (&[f64], &[f64], &[f64]),
        weights: &[f64],
        scratch: &mut Scratch,
        out: &mut Vec<f64>,
    ) {
        let Scratch { registers, values } = scratch;
        values.resize(self.outputs(), 0.0);
        self.run(constants, state, registers, values);
        out.clear();
        out.extend(
            values.chunks(weights.len().max(1)).map(|parts| weights.iter().zip(parts).map(|(w, v)| w * v).sum::<f64>()),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gyrodyn_deriver::eval::{Evaluator, State};
    use gyrodyn_deriver::{Limits, derive_file};

    /// Every shipped spec's torques, compiled, agree with the term-by-term evaluator at
    /// pseudo-random states to rounding (1e-13 of the sum of the terms' magnitudes).
    #[test]
    fn programs_agree_with_the_term_by_term_evaluator() {
        let specs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        for entry in std::fs::read_dir(&specs).unwrap() {
            let path = entry.unwrap().path();
            let out = derive_file(&path, &Limits::default()).unwrap();
            let (m, tau) = (&out.derivation.model, &out.derivation.tau);
            let values: Vec<f64> = m.params.iter().map(|p| p.value).collect();
            let program = Program::new(tau);
            assert_eq!(program.outputs(), tau.len());
            let k = program.constants(&values);
            let ev = Evaluator::new(m, tau, &values);
            let n = m.coords.len();
            let (mut regs, mut got) = (Vec::new(), vec![0.0; n]);
            for _ in 0..50 {
                let s = State {
                    q: (0..n).map(|_| next()).collect(),
                    qd: (0..n).map(|_| 3.0 * next()).collect(),
                    qdd: (0..n).map(|_| 5.0 * next()).collect(),
                };
                program.run(&k, (&s.q, &s.qd, &s.qdd), &mut regs, &mut got);
                let (want, scale) = (ev.eval(&s).unwrap(), ev.magnitudes(&s).unwrap());
                for i in 0..n {
                    assert!(
                        (got[i] - want[i]).abs() <= 1e-13 * scale[i],
                        "{}: tau_{i} {} against {}",
                        path.display(),
                        got[i],
                        want[i]
                    );
                }
            }
        }
    }
}
