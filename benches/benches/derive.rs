//! Derivation time: `cargo bench -p gyrodyn-benches --bench derive`.
//!
//! * `pipeline/<spec>`: everything `gyrodyn derive SPEC` does in-process —
//!   read the file, parse and validate, derive, group, print the text.
//! * `derivation/<spec>`: the derivation alone (model -> chains ->
//!   kinematics -> energies -> Euler–Lagrange -> grouped equations); the
//!   model it consumes is cloned outside the timed routine (`iter_batched`).
//! * `share/<spec>`: derivation / pipeline, interleaved (printed; the ratio
//!   to quote, as the two criterion measurements above are minutes apart).
//! * `scaling/<dof>dof/<n>`: generated layouts with n gyroscopes.

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use gyrodyn_benches::{Head, interleave, layout_yaml};
use gyrodyn_deriver::print::Style;
use gyrodyn_deriver::report::equations_text;
use gyrodyn_deriver::{Limits, equations, lagrange, spec};
use std::hint::black_box;
use std::path::Path;

/// Times the derivation alone (model -> grouped equations) of `model`, its clone untimed.
fn derivation(b: &mut criterion::Bencher, model: &gyrodyn_deriver::model::Model, max_terms: usize) {
    b.iter_batched(
        || model.clone(),
        |m| {
            let d = lagrange::derive(black_box(m), max_terms).unwrap();
            black_box(equations::group(&d))
        },
        BatchSize::SmallInput,
    )
}

fn shipped(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let limits = Limits::default();
    let mut g = c.benchmark_group("pipeline");
    for name in ["single_gyro", "head3_gyro", "five_gyro"] {
        let path = root.join(format!("{name}.yaml"));
        g.bench_function(name, |b| {
            b.iter(|| {
                let out = gyrodyn_deriver::derive_file(black_box(&path), &limits).unwrap();
                black_box(equations_text(&out.derivation, &out.equations, Style::Text))
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("derivation");
    for name in ["single_gyro", "head3_gyro", "five_gyro"] {
        let model = spec::load_spec(&root.join(format!("{name}.yaml")), &limits).unwrap();
        g.bench_function(name, |b| derivation(b, &model, limits.max_terms));
    }
    g.finish();
}

/// The derivation's share of the pipeline, measured so that machine noise
/// cancels ([`interleave`]): rounds each running the whole pipeline and the
/// derivation alone back to back (alternating which goes first), the median
/// and quartiles of the per-round ratio. Criterion's two separate
/// measurements above can land in different load, and had once put a spec's
/// derivation above its whole pipeline. The models the derivation consumes
/// are cloned before the rounds, outside the timing.
fn share(_: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let limits = Limits::default();
    for (name, rounds) in [("single_gyro", 801), ("head3_gyro", 201), ("five_gyro", 101)] {
        let path = root.join(format!("{name}.yaml"));
        let model = spec::load_spec(&path, &limits).unwrap();
        let warmup = rounds / 10;
        let mut pool: Vec<_> = (0..rounds + warmup).map(|_| model.clone()).collect();
        let r = interleave(
            rounds,
            warmup,
            |_| {
                let out = gyrodyn_deriver::derive_file(black_box(&path), &limits).unwrap();
                black_box(equations_text(&out.derivation, &out.equations, Style::Text));
                1
            },
            |_| {
                let d = lagrange::derive(black_box(pool.pop().unwrap()), limits.max_terms).unwrap();
                black_box(equations::group(&d));
                1
            },
        );
        let [q1, q2, q3] = r.ratio;
        println!(
            "share/{name}: pipeline {:.3} ms, derivation {:.3} ms (medians of {} rounds); \
             derivation / pipeline per round: median {q2:.3}, quartiles {q1:.3}-{q3:.3}",
            r.a * 1e3,
            r.b * 1e3,
            r.rounds
        );
    }
}

/// Prints the size of every scaling case once: operations of the printed
/// equations (`Equations::operation_count`) and of the generated
/// `inverse_dynamics` after CSE (per call; parameter-only constants hoisted).
fn print_sizes() {
    let limits = Limits::default();
    eprintln!(
        "| head | n | DOF | printed equations: add + mul | generated inverse_dynamics: add + mul (+ trig) | hoisted constants |"
    );
    eprintln!("|---|---|---|---|---|---|");
    for head in [Head::Roll, Head::Rotations, Head::Full] {
        for n in [1, 2, 5, 10, 20] {
            let out = gyrodyn_deriver::derive_str(&layout_yaml(head, n), "bench.yaml", &limits).unwrap();
            let (a, m) = out.equations.operation_count();
            let e = gyrodyn_emit::emit(&out, &gyrodyn_emit::Options::default()).unwrap();
            let f = e.report.functions[0].1;
            eprintln!(
                "| {} DOF | {n} | {} | {} + {} = {} | {} + {} = {} (+ {}) | {} |",
                head.dof(),
                head.dof() + 2 * n,
                a,
                m,
                a + m,
                f.add,
                f.mul,
                f.add + f.mul,
                f.trig,
                e.report.constants
            );
        }
    }
}

fn scaling(c: &mut Criterion) {
    print_sizes();
    let limits = Limits::default();
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    for head in [Head::Roll, Head::Rotations, Head::Full] {
        for n in [1, 2, 5, 10, 20] {
            let y = layout_yaml(head, n);
            let model = spec::parse_spec(&y, "bench.yaml", &limits).unwrap();
            g.bench_with_input(BenchmarkId::new(format!("{}dof", head.dof()), n), &model, |b, model| {
                derivation(b, model, limits.max_terms)
            });
        }
    }
    g.finish();
}

criterion_group!(benches, shipped, share, scaling);
criterion_main!(benches);
