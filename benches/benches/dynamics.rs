//! Speed of the generated torque functions:
//! `cargo bench -p gyrodyn-benches --bench dynamics`.
//!
//! Each benchmark evaluates `inverse_dynamics` on the same 256 random states
//! (angles in [-pi, pi], rates up to 3 rad/s, wheel speed ~1200 rad/s) per
//! iteration; criterion's time divided by 256 is the time per call. The
//! hand-written closed form runs in the same process and the same run, so
//! the ratio is meaningful on a noisy machine.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyrodyn_benches::{five_gyro, hand::Hand, interleave, single_gyro};
use std::hint::black_box;

const N: usize = 256;

/// SplitMix64.
fn rng(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

fn states<const D: usize>(spin: &[usize]) -> Vec<([f64; D], [f64; D], [f64; D])> {
    let mut seed = 42u64;
    (0..N)
        .map(|_| {
            let q = std::array::from_fn(|_| std::f64::consts::PI * rng(&mut seed));
            let qd = std::array::from_fn(|i| {
                if spin.contains(&i) { 1193.8 + 10.0 * rng(&mut seed) } else { 3.0 * rng(&mut seed) }
            });
            let qdd = std::array::from_fn(|_| 10.0 * rng(&mut seed));
            (q, qd, qdd)
        })
        .collect()
}

fn single(c: &mut Criterion) {
    let generated = single_gyro::Model::new(single_gyro::Params::default());
    let hand = Hand::new(&single_gyro::Params::default());
    let s = states::<3>(&[2]);
    let mut g = c.benchmark_group("single_gyro_inverse_dynamics");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("hand_written", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &s {
                black_box(hand.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        })
    });
    g.bench_function("generated", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &s {
                black_box(generated.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        })
    });
    g.finish();
}

fn five(c: &mut Criterion) {
    let m = five_gyro::Model::new(five_gyro::Params::default());
    let spins: Vec<usize> =
        five_gyro::COORDINATES.iter().enumerate().filter(|(_, n)| n.starts_with("gamma")).map(|(i, _)| i).collect();
    let s = states::<{ five_gyro::DOF }>(&spins);
    let mut g = c.benchmark_group("five_gyro_13dof");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &s {
                black_box(m.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| {
            for (q, _, _) in &s {
                black_box(m.mass_matrix(black_box(q)));
            }
        })
    });
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &s {
                black_box(m.forward_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        })
    });
    g.finish();
}

/// The single-gyroscope ratio again, measured so that machine noise cancels
/// ([`interleave`]): 601 short rounds, each timing the hand-written and the
/// generated function back to back (alternating which goes first); the ratio
/// of each round, then the median and quartiles over the rounds. Criterion's
/// separate measurements above can be minutes apart, and on a shared machine
/// a burst of load during one of them moves their ratio by +-30 %.
fn interleaved(_: &mut Criterion) {
    let generated = single_gyro::Model::new(single_gyro::Params::default());
    let hand = Hand::new(&single_gyro::Params::default());
    let s = states::<3>(&[2]);
    const REPS: usize = 16;
    const ROUNDS: usize = 601;
    let h = |_| {
        for _ in 0..REPS {
            for (q, qd, qdd) in &s {
                black_box(hand.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        }
        REPS * N
    };
    let g = |_| {
        for _ in 0..REPS {
            for (q, qd, qdd) in &s {
                black_box(generated.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)));
            }
        }
        REPS * N
    };
    let r = interleave(ROUNDS, 50, h, g);
    let [q1, q2, q3] = r.ratio;
    println!(
        "single_gyro_inverse_dynamics/interleaved: hand-written {:.1} ns, generated {:.1} ns (medians of {} rounds); \
         generated / hand-written per round: median {q2:.3}, quartiles {q1:.3}-{q3:.3}",
        r.a * 1e9,
        r.b * 1e9,
        r.rounds
    );
}

criterion_group!(benches, single, interleaved, five);
criterion_main!(benches);
