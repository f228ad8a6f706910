//! Power balance, exactly: for every shipped layout,
//! `d/dt (K + P + P_s) = sum_i qd_i (tau_i - b_i qd_i)` as a polynomial identity
//! (`P_s` the joints' springs' `k (q - rest)^2 / 2`).
//! This checks the Euler–Lagrange stage against the energies by a different
//! route (the chain rule on the total energy instead of the per-coordinate
//! equations).

use gyrodyn_deriver::poly::{Poly, Var};
use gyrodyn_deriver::{Limits, derive_file};
use std::path::Path;

#[test]
fn total_energy_rate_equals_power_of_the_conservative_torques() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut specs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 5, "expected the shipped specs in {}", dir.display());
    for spec in specs {
        let o = derive_file(&spec, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
        let d = &o.derivation;
        let revolute = d.model.revolute();
        let energy = &Poly::sum(d.energies.iter().flat_map(|e| [&e.kinetic, &e.potential])) + &d.elastic;
        let rate = energy.time_derivative(&revolute);
        let power: Vec<Poly> = d
            .tau
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let qd = Poly::var(Var::vel(i));
                let damping = d.model.coords[i].damping.as_ref().map_or(Poly::zero(), |b| b * &qd);
                &(t - &damping) * &qd
            })
            .collect();
        assert_eq!(rate, Poly::sum(power.iter()), "power balance fails for {}", spec.display());
    }
}
