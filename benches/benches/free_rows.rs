//! Speed of the free rows `replay --free` and `size` integrate:
//! `cargo bench -p gyrodyn-benches --bench free_rows`.
//!
//! Each step of a free gimbal's integration needs, at a state, the free coordinates' torques with
//! their accelerations zero and their mass matrix. Two ways, on the same 256 pseudo-random states
//! per iteration, in the same run:
//!
//! - `term_by_term`: the previous build's way, the compensated term-by-term
//!   [`Evaluator`] of every torque at zero free acceleration and once more at a unit
//!   acceleration per free coordinate (the mass matrix as differences);
//! - `compiled`: the free rows and the mass matrix's upper triangle as one
//!   [`Program`] (the emitter's Horner form with shared subexpressions), one run per state.
//!
//! On head3_gyro's cage (1 free of 5 coordinates) and five_gyro's five gimbals (5 of 13).
//!
//! Criterion times the two ways separately, for indicative absolute times only: the compiled
//! way is seen to switch between two speeds (about 0.4 and 1.0 us per state) every few hundred
//! milliseconds on this machine, so the ratio of two separate measurements is a draw. The
//! ratio to quote is the interleaved one printed after each group ([`interleave`]): many
//! rounds of a few milliseconds, each timing both ways back to back on the same 16 states,
//! the median and quartiles of the per-round ratios.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyrodyn_benches::interleave;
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

fn layout(c: &mut Criterion, spec: &str, gimbals: &[&str], rounds: usize) {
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
    // The term-by-term way, at one state: the free torques at zero free
    // acceleration, then once more per free coordinate at a unit acceleration.
    // `unit` is one buffer reused from state to state (no allocation timed).
    let mut unit = states[0].clone();
    let mut term_by_term = |s: &State| {
        let r = ev.eval(black_box(s)).unwrap();
        unit.q.copy_from_slice(&s.q);
        unit.qd.copy_from_slice(&s.qd);
        unit.qdd.copy_from_slice(&s.qdd);
        for &f in &free {
            unit.qdd[f] = 1.0;
            let c = ev.eval(&unit).unwrap();
            unit.qdd[f] = 0.0;
            black_box((&r, c));
        }
    };
    let (mut regs, mut y) = (Vec::new(), vec![0.0; program.outputs()]);
    let mut compiled = |s: &State| {
        program.run(&k, (black_box(&s.q), &s.qd, &s.qdd), &mut regs, &mut y);
        black_box(&y);
    };
    let name = format!("free_rows_{}", spec.trim_end_matches(".yaml"));
    let mut g = c.benchmark_group(&name);
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("term_by_term", |b| {
        b.iter(|| {
            for s in &states {
                term_by_term(s);
            }
        })
    });
    g.bench_function("compiled", |b| {
        b.iter(|| {
            for s in &states {
                compiled(s);
            }
        })
    });
    g.finish();

    // The ratio, interleaved: each round takes the next CHUNK of the states
    // and times both ways on it back to back (the compiled one REPS times
    // over, so that its side is not a few microseconds), alternating which
    // goes first. Rounds are a few milliseconds, shorter than the periods
    // in which this machine's speed is seen to change.
    const CHUNK: usize = 16;
    const REPS: usize = 8;
    let chunk = |r: usize| &states[(r * CHUNK) % N..][..CHUNK];
    let r = interleave(
        rounds,
        rounds / 10,
        |r| {
            for _ in 0..REPS {
                for s in chunk(r) {
                    compiled(s);
                }
            }
            REPS * CHUNK
        },
        |r| {
            for s in chunk(r) {
                term_by_term(s);
            }
            CHUNK
        },
    );
    let [q1, q2, q3] = r.ratio;
    println!(
        "{name}/interleaved: term by term {:.2} us, compiled {:.3} us per state (medians of {} rounds); \
         term by term / compiled per round: median {q2:.1}, quartiles {q1:.1}-{q3:.1}",
        r.b * 1e6,
        r.a * 1e6,
        r.rounds
    );
}

fn head3(c: &mut Criterion) {
    layout(c, "head3_gyro.yaml", &["alpha"], 4001);
}

fn five(c: &mut Criterion) {
    layout(c, "five_gyro.yaml", &["alpha_C", "alpha_F", "alpha_B", "alpha_L", "alpha_R"], 1001);
}

criterion_group!(benches, head3, five);
criterion_main!(benches);
