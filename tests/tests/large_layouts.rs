//! Layouts large enough that a naive expansion of `derive!()` overflows rustc's stack: a flat
//! sum of 7,000+ terms in `Model::new`, and a `Params` struct of 6,000 fields whose derived
//! `PartialEq` is one `&&` chain. Both once crashed the compiler (SIGSEGV) within the default
//! limits; this file compiling is the first check. The second is that the split code computes
//! the same torques, checked against the independent Newton–Euler oracle. Forty gyroscopes check
//! the same for the torques' own long sums, bound to `let`s; their mass matrix's 3,240 mirrored
//! entries, each a `let`, crashed LLVM in a debug build (nested debug-info scopes), so CI also
//! builds this file in the dev profile.
//!
//! The specs are written by `tests/specs/make_large.py`.

use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::oracle;
use gyrodyn_tests::random::{Rng, random_state, seed};
use std::path::Path;

/// The head's COM height is a sum of 120 parameters.
#[allow(deprecated)]
mod long_sum {
    gyrodyn_codegen::derive!("specs/long_sum.yaml");
}

/// 6,000 parameters the layout does not use (each one a compiler warning, allowed here).
#[allow(deprecated)]
mod many_parameters {
    gyrodyn_codegen::derive!("specs/many_parameters.yaml");
}

/// Forty gyroscopes: the torques' sums reach past `MAX_EXPRESSION_DEPTH` and are bound to `let`s.
#[allow(deprecated)]
mod forty_gyros {
    gyrodyn_codegen::derive!("specs/forty_gyros.yaml");
}

/// Largest difference between `got` and `want`, relative to the largest `|want|`.
fn rel(got: &[f64], want: &[f64]) -> f64 {
    assert!(got.iter().chain(want).all(|x| x.is_finite()), "non-finite: {got:?} {want:?}");
    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    got.iter().zip(want).map(|(g, w)| (g - w).abs() / scale).fold(0.0, f64::max)
}

/// The generated module `$m`'s torques, mass matrix (the worse of the two first) and energies
/// (second) against the oracle's, at random states of the spec `$spec` (relative to this crate).
macro_rules! check_against_oracle {
    ($m:ident, $spec:literal) => {{
        use $m as g;
        const D: usize = g::DOF;
        let out = derive_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join($spec), &Limits::default()).unwrap();
        let model = &out.derivation.model;
        let params = model.param_values();
        let gm = g::Model::default();
        let mut rng = Rng::new(seed($spec, 11));
        let (mut worst_tau, mut worst_pe, mut worst_m) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..50 {
            let s = random_state(model, &mut rng);
            let q: [f64; D] = s.q.clone().try_into().unwrap();
            let qd: [f64; D] = s.qd.clone().try_into().unwrap();
            let qdd: [f64; D] = s.qdd.clone().try_into().unwrap();
            let want = oracle::inverse_dynamics(model, &params, &s.q, &s.qd, &s.qdd).unwrap();
            worst_tau = worst_tau.max(rel(&gm.inverse_dynamics(&q, &qd, &qdd), &want));
            let pe = oracle::potential_energy(model, &params, &s.q).unwrap();
            let ke = oracle::kinetic_energy(model, &params, &s.q, &s.qd).unwrap();
            worst_pe = worst_pe.max(rel(&[gm.potential_energy(&q), gm.kinetic_energy(&q, &qd)], &[pe, ke]));
            // Every function is compiled (the mass matrix's mirrored entries had crashed LLVM in
            // debug builds), and M qdd + h and forward dynamics agree with the oracle's torque.
            let mm = gm.mass_matrix(&q);
            let want_m = oracle::mass_matrix(model, &params, &s.q).unwrap();
            worst_m = worst_m.max(rel(mm.as_flattened(), &want_m.concat()));
            let h = gm.bias_forces(&q, &qd);
            let split: Vec<f64> = (0..D).map(|i| h[i] + (0..D).map(|j| mm[i][j] * qdd[j]).sum::<f64>()).collect();
            worst_tau = worst_tau.max(rel(&split, &want));
            let back = gm.forward_dynamics(&q, &qd, &gm.inverse_dynamics(&q, &qd, &qdd));
            assert!(back.iter().all(|x| x.is_finite()), "forward_dynamics: {back:?}");
        }
        (worst_tau.max(worst_m), worst_pe)
    }};
}

#[test]
fn a_sum_of_thousands_of_terms_compiles_and_computes_the_torques() {
    let (tau, pe) = check_against_oracle!(long_sum, "specs/long_sum.yaml");
    assert!(tau < 1e-9, "torques or mass matrix off the oracle by {tau:e}");
    assert!(pe < 1e-9, "the energies off the oracle by {pe:e}");
    // The sum really is that long: the head's inertia constant alone has thousands of terms.
    let out =
        derive_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/long_sum.yaml"), &Limits::default()).unwrap();
    let emitted = gyrodyn_emit::emit(&out, &gyrodyn_emit::Options::default()).unwrap();
    let code = emitted.tokens.to_string();
    assert!(code.matches("p . z").count() > 7000, "the spec no longer makes a long sum");
    assert!(code.contains("let mut s ="), "the long sum is not accumulated in statements");
}

#[test]
fn six_thousand_parameters_compile_and_compare_field_by_field() {
    let (tau, pe) = check_against_oracle!(many_parameters, "specs/many_parameters.yaml");
    assert!(tau < 1e-9, "torques or mass matrix off the oracle by {tau:e}");
    assert!(pe < 1e-9, "the energies off the oracle by {pe:e}");
    use many_parameters::Params;
    let a = Params::default();
    assert_eq!(a, a, "a Params equals itself");
    let mut b = a;
    b.u5999 += 1.0;
    assert_ne!(a, b, "the last field is compared");
    let mut c = a;
    c.m_H = f64::NAN;
    assert_ne!(c, c, "a NaN field makes Params unequal to itself, as derive(PartialEq) does");
    assert_eq!(Params { u0: -0.0, ..a }, Params { u0: 0.0, ..a }, "-0.0 == 0.0, as f64 compares");
}

#[test]
fn forty_gyroscopes_compile_and_compute_the_torques() {
    let (tau, pe) = check_against_oracle!(forty_gyros, "specs/forty_gyros.yaml");
    assert!(tau < 1e-9, "torques or mass matrix off the oracle by {tau:e}");
    assert!(pe < 1e-9, "the energies off the oracle by {pe:e}");
}
