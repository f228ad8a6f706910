//! Speed of the free rows `replay --free` and `size` integrate:
//! `cargo bench -p gyrodyn-benches --bench free_rows`.
//!
//! Each step of a free gimbal's integration needs, at a state, the free coordinates' torques with
//! their accelerations zero and their mass matrix. Two ways, on the same 256 pseudo-random states
//! per iteration, in the same run (so their ratio is meaningful on a noisy machine):
//!
//! - `term_by_term`: the previous build's way, the compensated term-by-term
//!   [`Evaluator`] of every torque at zero free acceleration and once more at a unit
//!   acceleration per free coordinate (the mass matrix as differences);
//! - `compiled`: the free rows and the mass matrix's upper triangle as one
//!   [`Program`] (the emitter's Horner form with shared subexpressions), one run per state.
//!
//! On head3_gyro's cage (1 free of 5 coordinates) and five_gyro's five gimbals (5 of 13).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_emit::tape::{Program, free_rows};
use std::hint::black_box;

const N: usize = 256;

/// xorshift64, in [-1, 1).
fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn layout(c: &mut Criterion, spec: &str, gimbals: &[&str]) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs").join(spec);
    let out = derive_file(&path, &Limits::default()).expect("a shipped spec");
    let (m, tau) = (&out.derivation.model, &out.derivation.tau);
    let n = m.coords.len();
    let free: Vec<usize> = gimbals.iter().map(|g| m.coords.iter().position(|c| c.name == *g).unwrap()).collect();
    let values: Vec<f64> = m.params.iter().map(|p| p.value).collect();
    let ev = Evaluator::new(m, tau, &values);
    let eqs: Vec<_> = free.iter().map(|&f| vec![tau[f].clone()]).collect();
    let program = Program::new(&free_rows(&eqs, &free));
    let k = program.constants(&values);
    let mut seed = 7u64;
    let states: Vec<State> = (0..N)
        .map(|_| {
            let mut s = State {
                q: (0..n).map(|_| 3.0 * rng(&mut seed)).collect(),
                qd: (0..n).map(|_| 3.0 * rng(&mut seed)).collect(),
                qdd: (0..n).map(|_| 10.0 * rng(&mut seed)).collect(),
            };
            for (i, c) in m.coords.iter().enumerate() {
                if let Some(r) = c.nominal_rate {
                    s.qd[i] = r;
                }
            }
            for &f in &free {
                s.qdd[f] = 0.0;
            }
            s
        })
        .collect();
    let mut g = c.benchmark_group(format!("free_rows_{}", spec.trim_end_matches(".yaml")));
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("term_by_term", |b| {
        b.iter(|| {
            for s in &states {
                let r = ev.eval(black_box(s)).unwrap();
                let mut unit = s.clone();
                for &f in &free {
                    unit.qdd[f] = 1.0;
                    let c = ev.eval(&unit).unwrap();
                    unit.qdd[f] = 0.0;
                    black_box((&r, c));
                }
            }
        })
    });
    let (mut regs, mut y) = (Vec::new(), vec![0.0; program.outputs()]);
    g.bench_function("compiled", |b| {
        b.iter(|| {
            for s in &states {
                program.run(&k, (black_box(&s.q), &s.qd, &s.qdd), &mut regs, &mut y);
                black_box(&y);
            }
        })
    });
    g.finish();
}

fn head3(c: &mut Criterion) {
    layout(c, "head3_gyro.yaml", &["alpha"]);
}

fn five(c: &mut Criterion) {
    layout(c, "five_gyro.yaml", &["alpha_C", "alpha_F", "alpha_B", "alpha_L", "alpha_R"]);
}

criterion_group!(benches, head3, five);
criterion_main!(benches);
