//! The symbolic engine against the Newton–Euler oracle, and the oracle
//! against itself.
//!
//! Every layout in `specs/` whose bodies are all tree-placed is derived
//! with `derive_file`; its torques are evaluated by the engine's
//! `Evaluator` and by `gyrodyn_tests::oracle` at many random states (fixed
//! seed) and must agree to 1e-9 relative per component. The oracle is
//! checked independently: its mass matrix is symmetric positive definite,
//! `2K = qdᵀ M qd`, the power balance `d/dt (K + P) = qd · tau` holds
//! along random trajectories (and, with damping, its damping forces are the
//! spec's `b qd`, dissipating `2R = sum(b qd^2)`), and on the
//! single-gyroscope layout it matches the hand-derived equations of thesis
//! Section 4.2.

// Index loops read like the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::model::{Model, Placement};
use gyrodyn_deriver::poly::{Var, VarKind};
use gyrodyn_deriver::units::Dim;
use gyrodyn_deriver::{Limits, Output, derive_file};
use gyrodyn_tests::oracle::{self, Options};
use gyrodyn_tests::random::{Rng, random_state, seed};
use nalgebra::DMatrix;

/// Tolerance of the engine/oracle comparison.
const TOL: f64 = 1e-9;
/// States per spec in the main comparison.
const STATES: usize = 2000;
/// The layouts that must be covered.
const REQUIRED: [&str; 4] = ["single_gyro.yaml", "two_gyro_tilted.yaml", "head3_gyro.yaml", "trunk_translation.yaml"];

/// One derived layout.
struct Case {
    file: String,
    out: Output,
    params: Vec<f64>,
}

impl Case {
    fn model(&self) -> &Model {
        &self.out.derivation.model
    }

    fn evaluator(&self, params: &[f64]) -> Evaluator {
        Evaluator::new(self.model(), &self.out.derivation.tau, params)
    }
}

fn specs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

/// Every spec in `specs/`, derived once per test binary.
fn all_specs() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let mut files: Vec<PathBuf> = std::fs::read_dir(specs_dir())
            .expect("specs/ is readable")
            .map(|e| e.expect("a directory entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "yml"))
            .collect();
        files.sort();
        files
            .into_iter()
            .map(|path| {
                let file = path.file_name().unwrap().to_string_lossy().into_owned();
                let out =
                    derive_file(&path, &Limits::default()).unwrap_or_else(|e| panic!("{file} does not derive: {e}"));
                let params = out.derivation.model.param_values();
                Case { file, out, params }
            })
            .collect()
    })
}

/// True when every body of the model hangs off the frame tree.
fn tree_placed(model: &Model) -> bool {
    model.bodies.iter().all(|b| matches!(b.placement, Placement::Tree { .. }))
}

/// The specs the oracle can compute: all bodies tree-placed.
fn cases() -> Vec<&'static Case> {
    let out: Vec<&Case> = all_specs().iter().filter(|c| tree_placed(c.model())).collect();
    for r in REQUIRED {
        assert!(out.iter().any(|c| c.file == r), "required layout {r} is missing or not tree-placed");
    }
    out
}

/// Random parameter values near the spec's (zeros become small random
/// offsets, dampings and lengths included), to exercise every term.
fn perturbed_params(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .params
        .iter()
        .map(|p| {
            if p.angle {
                rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
            } else if p.value != 0.0 {
                p.value * rng.uniform(0.5, 1.5)
            } else {
                match p.dim {
                    Some(d) if d == Dim::LENGTH => rng.uniform(-0.05, 0.05),
                    Some(d) if d == Dim::ROT_DAMPING => rng.uniform(0.0, 0.05),
                    Some(d) if d == Dim::LIN_DAMPING => rng.uniform(0.0, 3.0),
                    Some(d) if d == Dim::MASS => rng.uniform(0.01, 0.2),
                    Some(d) if d == Dim::INERTIA => rng.uniform(1e-5, 1e-3),
                    _ => 0.0,
                }
            }
        })
        .collect()
}

/// Value of a constant variable: a parameter, or sin/cos of an angle one.
fn constant(params: &[f64], v: Var) -> f64 {
    match v.kind() {
        VarKind::Param => params[v.index()],
        VarKind::SinConst => params[v.index()].sin(),
        VarKind::CosConst => params[v.index()].cos(),
        _ => f64::NAN,
    }
}

/// Worst component error `|sym - oracle| / max(|oracle_i|, 1e-6 max_j |oracle_j|)`
/// and its component index.
fn rel_error(sym: &[f64], ora: &[f64]) -> (f64, usize) {
    let scale = ora.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst = (0.0, 0);
    for (i, (s, o)) in sym.iter().zip(ora).enumerate() {
        let den = o.abs().max(1e-6 * scale);
        let e = if den > 0.0 { (s - o).abs() / den } else { (s - o).abs() };
        if e > worst.0 || e.is_nan() {
            worst = (e, i);
        }
    }
    worst
}

/// Worst-case record of one comparison.
#[derive(Default)]
struct Worst {
    err: f64,
    coord: usize,
    state: Option<State>,
    sym: Vec<f64>,
    ora: Vec<f64>,
}

impl Worst {
    fn update(&mut self, s: &State, sym: Vec<f64>, ora: Vec<f64>) {
        let (e, i) = rel_error(&sym, &ora);
        if e > self.err || e.is_nan() || self.state.is_none() {
            *self = Worst { err: e, coord: i, state: Some(s.clone()), sym, ora };
        }
    }

    fn describe(&self, model: &Model) -> String {
        let c = &model.coords[self.coord];
        format!(
            "coordinate {} (tau_{}): sym = {:e}, oracle = {:e}\n  state = {:?}\n  sym = {:?}\n  oracle = {:?}",
            self.coord, c.name, self.sym[self.coord], self.ora[self.coord], self.state, self.sym, self.ora
        )
    }
}

#[test]
fn symbolic_torques_match_oracle() {
    let mut failures = Vec::new();
    for case in cases() {
        let model = case.model();
        let ev = case.evaluator(&case.params);
        let mut rng = Rng::new(seed(&case.file, 0x5EED_0000));
        let mut worst = Worst::default();
        for _ in 0..STATES {
            let s = random_state(model, &mut rng);
            let sym = ev.eval(&s).expect("state has the model's length");
            let ora = oracle::inverse_dynamics(model, &case.params, &s.q, &s.qd, &s.qdd)
                .unwrap_or_else(|e| panic!("{}: {e}", case.file));
            worst.update(&s, sym, ora);
        }
        println!(
            "{:<24} dof {}  {} states  max rel error {:.3e}  (worst tau_{})",
            case.file,
            model.coords.len(),
            STATES,
            worst.err,
            model.coords[worst.coord].name
        );
        if worst.err.is_nan() || worst.err > TOL {
            failures.push(format!("{}: {}", case.file, worst.describe(model)));
        }
    }
    assert!(failures.is_empty(), "engine and oracle disagree:\n{}", failures.join("\n"));
}

#[test]
fn symbolic_torques_match_oracle_at_perturbed_parameters() {
    let mut failures = Vec::new();
    for case in cases() {
        let model = case.model();
        let mut rng = Rng::new(seed(&case.file, 0xBA5E_0000));
        let mut worst = Worst::default();
        for _ in 0..20 {
            let params = perturbed_params(model, &mut rng);
            let ev = case.evaluator(&params);
            for _ in 0..100 {
                let s = random_state(model, &mut rng);
                let sym = ev.eval(&s).expect("state has the model's length");
                let ora = oracle::inverse_dynamics(model, &params, &s.q, &s.qd, &s.qdd)
                    .unwrap_or_else(|e| panic!("{}: {e}", case.file));
                worst.update(&s, sym, ora);
            }
        }
        println!("{:<24} perturbed parameters: 2000 states  max rel error {:.3e}", case.file, worst.err);
        if worst.err.is_nan() || worst.err > TOL {
            failures.push(format!("{}: {}", case.file, worst.describe(model)));
        }
    }
    assert!(failures.is_empty(), "engine and oracle disagree:\n{}", failures.join("\n"));
}

/// The engine's mass matrix, column `j` = `(tau(q, 0, k e_j) - tau(q, 0, 0)) / k`,
/// against the oracle's.
#[test]
fn symbolic_mass_matrix_matches_oracle() {
    const BIG: f64 = 1e6;
    for case in cases() {
        let model = case.model();
        let n = model.coords.len();
        let ev = case.evaluator(&case.params);
        let mut rng = Rng::new(seed(&case.file, 0x3A55_0000));
        let mut worst = 0.0f64;
        for _ in 0..300 {
            let s = random_state(model, &mut rng);
            let zero = vec![0.0; n];
            let base = ev.eval(&State { q: s.q.clone(), qd: zero.clone(), qdd: zero.clone() }).expect("state length");
            let m = oracle::mass_matrix(model, &case.params, &s.q).unwrap();
            let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            for j in 0..n {
                // tau is affine in qdd: a large unit acceleration keeps the
                // subtraction of the gravity part from costing digits.
                let mut e = zero.clone();
                e[j] = BIG;
                let col = ev.eval(&State { q: s.q.clone(), qd: zero.clone(), qdd: e }).expect("state length");
                for i in 0..n {
                    let sym = (col[i] - base[i]) / BIG;
                    let err = (sym - m[i][j]).abs() / m[i][j].abs().max(1e-6 * scale);
                    assert!(err <= TOL, "{}: M[{i}][{j}] sym {sym:e} oracle {:e} at q = {:?}", case.file, m[i][j], s.q);
                    worst = worst.max(err);
                }
            }
        }
        println!("{:<24} mass matrix: 300 states  max rel error {worst:.3e}", case.file);
    }
}

#[test]
fn oracle_mass_matrix_is_spd_and_gives_kinetic_energy() {
    for case in cases() {
        let model = case.model();
        let n = model.coords.len();
        let mut rng = Rng::new(seed(&case.file, 0x0DD5_0000));
        let (mut worst_sym, mut worst_ke) = (0.0f64, 0.0f64);
        for _ in 0..1000 {
            let s = random_state(model, &mut rng);
            let m = oracle::mass_matrix(model, &case.params, &s.q).unwrap();
            let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            for i in 0..n {
                for j in 0..i {
                    let e = (m[i][j] - m[j][i]).abs() / scale;
                    assert!(
                        e <= 1e-12,
                        "{}: M not symmetric: M[{i}][{j}] = {:e}, M[{j}][{i}] = {:e}",
                        case.file,
                        m[i][j],
                        m[j][i]
                    );
                    worst_sym = worst_sym.max(e);
                }
            }
            let dm = DMatrix::from_fn(n, n, |i, j| 0.5 * (m[i][j] + m[j][i]));
            let chol = dm.clone().cholesky();
            assert!(chol.is_some(), "{}: M not positive definite at q = {:?}: {dm}", case.file, s.q);
            let ke = oracle::kinetic_energy(model, &case.params, &s.q, &s.qd).unwrap();
            let mut qmq = 0.0;
            for i in 0..n {
                for j in 0..n {
                    qmq += s.qd[i] * m[i][j] * s.qd[j];
                }
            }
            let e = (2.0 * ke - qmq).abs() / (2.0 * ke);
            assert!(e <= 1e-10, "{}: 2K = {:e} but qd M qd = {qmq:e} at {s:?}", case.file, 2.0 * ke);
            worst_ke = worst_ke.max(e);
        }
        println!("{:<24} oracle M: symmetric to {worst_sym:.1e}, SPD; 2K vs qd M qd {worst_ke:.1e}", case.file);
    }
}

/// The value of `key: VALUE` in a one-line YAML flow mapping (`VALUE` ends at
/// `,` or `}`), or `None`.
fn flow_value<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let pat = format!("{key}:");
    let at = line
        .match_indices(&pat)
        .map(|(i, _)| i)
        .find(|&i| i == 0 || matches!(line.as_bytes()[i - 1], b'{' | b' ' | b','))?;
    let rest = &line[at + pat.len()..];
    Some(rest[..rest.find([',', '}']).unwrap_or(rest.len())].trim())
}

/// The damping coefficient (SI) of every coordinate, read from the spec's
/// text by name — `{coordinate: NAME, ..., damping: B}` and the parameter
/// `B: {value: V, unit: N m s/rad}` (or `B: V` in a `units: SI` spec) —
/// without the engine's parser, so it is independent of the model's
/// `Coordinate::damping`. Coordinates without `damping:` get 0.
fn spec_dampings(file: &str) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(specs_dir().join(file)).expect("spec is readable");
    let si = text.lines().any(|l| l.trim() == "units: SI");
    let param = |name: &str| -> f64 {
        let line = text
            .lines()
            .map(str::trim)
            .find(|l| l.strip_prefix(name).is_some_and(|r| r.starts_with(':')))
            .unwrap_or_else(|| panic!("{file}: no parameter line `{name}: ...`"));
        let rhs = line[name.len() + 1..].split(" #").next().unwrap_or_default().trim();
        let (value, unit) =
            if rhs.starts_with('{') { (flow_value(rhs, "value"), flow_value(rhs, "unit")) } else { (Some(rhs), None) };
        let v: f64 =
            value.and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("{file}: `{line}` has no numeric value"));
        let unit_is_si = match unit {
            Some(u) => u == "N m s/rad" || u == "N s/m",
            None => si,
        };
        assert!(unit_is_si || v == 0.0, "{file}: `{line}`: this test reads only SI dampings");
        v
    };
    text.lines()
        .filter_map(|l| {
            let name = flow_value(l, "coordinate")?;
            let b = flow_value(l, "damping").map_or(0.0, |b| b.parse().unwrap_or_else(|_| param(b)));
            Some((name.to_string(), b))
        })
        .collect()
}

/// Power balance of the oracle, and its damping against the spec's text.
///
/// Along `q(t) = q0 + qd0 t + qdd0 t^2 / 2` (checked at `t = 0` by a
/// fourth-order central difference of the oracle's energies):
/// - without damping, `d/dt (K + P) = qd · tau`;
/// - with damping, the oracle's damping forces `tau - tau_undamped` are
///   `b_i qd_i` with each `b_i` read from the spec's text by name
///   ([`spec_dampings`], not the model's `Coordinate::damping` that the
///   oracle uses), so `d/dt (K + P) = qd · tau - sum(b_i qd_i^2)` with the
///   dissipation `sum(b_i qd_i^2) >= 0` taken from the spec.
///
/// At least one layout must have non-zero dampings, or the damped half would
/// check nothing.
#[test]
fn oracle_power_balance() {
    let h = 1e-5;
    let mut dissipating = Vec::new();
    for case in cases() {
        let model = case.model();
        let n = model.coords.len();
        let p = &case.params;
        let from_text = spec_dampings(&case.file);
        let b: Vec<f64> = model
            .coords
            .iter()
            .map(|c| {
                let found: Vec<f64> = from_text.iter().filter(|(name, _)| *name == c.name).map(|(_, b)| *b).collect();
                assert_eq!(found.len(), 1, "{}: coordinate {} in the spec text", case.file, c.name);
                found[0]
            })
            .collect();
        assert_eq!(from_text.len(), n, "{}: coordinates in the spec text", case.file);
        if b.iter().any(|&b| b > 0.0) {
            dissipating.push(case.file.clone());
        }
        let energy = |s: &State, t: f64| {
            let q: Vec<f64> = (0..n).map(|i| s.q[i] + s.qd[i] * t + 0.5 * s.qdd[i] * t * t).collect();
            let qd: Vec<f64> = (0..n).map(|i| s.qd[i] + s.qdd[i] * t).collect();
            oracle::kinetic_energy(model, p, &q, &qd).unwrap() + oracle::potential_energy(model, p, &q).unwrap()
        };
        let mut rng = Rng::new(seed(&case.file, 0xE4E4_0000));
        let mut worst = 0.0f64;
        for trial in 0..300 {
            let s = random_state(model, &mut rng);
            let de =
                (-energy(&s, 2.0 * h) + 8.0 * energy(&s, h) - 8.0 * energy(&s, -h) + energy(&s, -2.0 * h)) / (12.0 * h);
            let damped = trial % 2 == 1;
            let opts = Options { gravity: true, damping: damped, springs: true };
            let tau = oracle::inverse_dynamics_with(model, p, &s.q, &s.qd, &s.qdd, opts).unwrap();
            let mut power = 0.0;
            let mut scale = 0.0;
            for i in 0..n {
                power += s.qd[i] * tau[i];
                scale += (s.qd[i] * tau[i]).abs();
            }
            if damped {
                let undamped = oracle::inverse_dynamics_with(
                    model,
                    p,
                    &s.q,
                    &s.qd,
                    &s.qdd,
                    Options { gravity: true, damping: false, springs: true },
                )
                .unwrap();
                let mut dissipation = 0.0;
                for (i, c) in model.coords.iter().enumerate() {
                    let d = tau[i] - undamped[i];
                    assert!(
                        (d - b[i] * s.qd[i]).abs() <= 1e-12 * (1.0 + tau[i].abs()),
                        "{}: damping force on {} is {d:e}, the spec's b = {} gives {:e}",
                        case.file,
                        c.name,
                        b[i],
                        b[i] * s.qd[i]
                    );
                    dissipation += b[i] * s.qd[i] * s.qd[i];
                }
                assert!(dissipation >= 0.0);
                power -= dissipation;
            }
            let e = (de - power).abs() / scale.max(1e-12);
            assert!(e <= 1e-6, "{}: dE/dt = {de:e} but qd.tau - 2R = {power:e} at {s:?}", case.file);
            worst = worst.max(e);
        }
        println!("{:<24} oracle power balance: 300 trajectories  max rel error {worst:.2e}", case.file);
    }
    println!("non-zero dampings (from the spec text) in {dissipating:?}");
    assert!(!dissipating.is_empty(), "no layout has a non-zero damping: the damped check is vacuous");
}

/// The oracle against the hand-derived equations of the thesis's
/// single-gyroscope system (Section 4.2), at the spec's parameters and at
/// perturbed ones (so `y_H`, `y_G` and the dampings are non-zero).
#[test]
fn oracle_matches_hand_derived_single_gyro() {
    let case = cases().into_iter().find(|c| c.file == "single_gyro.yaml").expect("single_gyro.yaml");
    let model = case.model();
    let idx = |name: &str| model.param_index(name).unwrap_or_else(|| panic!("single_gyro has no parameter {name}"));
    let (phi, alpha, gamma) =
        (model.coord_index("phi").unwrap(), model.coord_index("alpha").unwrap(), model.coord_index("gamma").unwrap());
    let mut rng = Rng::new(0x7E57);
    let mut worst = 0.0f64;
    for set in 0..10 {
        let params = if set == 0 { case.params.clone() } else { perturbed_params(model, &mut rng) };
        let v = |name: &str| params[idx(name)];
        let (i_hxx, i_gxx, i_gyy, i_gzz) = (v("I_Hxx"), v("I_Gxx"), v("I_Gyy"), v("I_Gzz"));
        let (i_wxx, i_wzz) = (v("I_Wxx"), v("I_Wzz"));
        let (m_h, y_h, z_h) = (v("m_H"), v("y_H"), v("z_H"));
        let (m_g, m_w, y_g, z_g, g) = (v("m_G"), v("m_W"), v("y_G"), v("z_G"), v("g"));
        let (b_phi, b_alpha, b_gamma) = (v("b_phi"), v("b_alpha"), v("b_gamma"));
        let a1 = i_hxx + i_gxx + i_wxx + m_h * (y_h * y_h + z_h * z_h) + (m_g + m_w) * (y_g * y_g + z_g * z_g);
        let a2 = i_gzz + i_wzz - i_gxx - i_wxx;
        let a3 = g * (m_h * z_h + (m_g + m_w) * z_g);
        let a4 = g * (m_h * y_h + (m_g + m_w) * y_g);
        let a5 = i_gyy + i_wxx;
        for _ in 0..200 {
            let s = random_state(model, &mut rng);
            let (ph, al) = (s.q[phi], s.q[alpha]);
            let (phd, ald, gad) = (s.qd[phi], s.qd[alpha], s.qd[gamma]);
            let (phdd, aldd, gadd) = (s.qdd[phi], s.qdd[alpha], s.qdd[gamma]);
            let (sa, ca) = al.sin_cos();
            let mut hand = vec![0.0; 3];
            hand[phi] = (a1 + a2 * sa * sa) * phdd
                + i_wzz * sa * gadd
                + 2.0 * a2 * sa * ca * phd * ald
                + i_wzz * ca * ald * gad
                + b_phi * phd
                - a3 * ph.sin()
                + a4 * ph.cos();
            hand[alpha] = a5 * aldd - i_wzz * ca * phd * gad - a2 * sa * ca * phd * phd + b_alpha * ald;
            hand[gamma] = i_wzz * (sa * phdd + gadd + ca * phd * ald) + b_gamma * gad;
            let ora = oracle::inverse_dynamics(model, &params, &s.q, &s.qd, &s.qdd).unwrap();
            let (e, i) = rel_error(&hand, &ora);
            assert!(
                e <= 1e-9,
                "tau_{}: hand {:e}, oracle {:e} at {s:?} (params {params:?})",
                model.coords[i].name,
                hand[i],
                ora[i]
            );
            worst = worst.max(e);
        }
    }
    println!("single_gyro.yaml oracle vs hand-derived equations: max rel error {worst:.3e}");
}

/// The oracle refuses what it cannot compute instead of guessing.
#[test]
fn oracle_rejects_bad_input() {
    let case = cases()[0];
    let model = case.model();
    let n = model.coords.len();
    let z = vec![0.0; n];
    assert!(oracle::inverse_dynamics(model, &case.params, &z[1..], &z, &z).is_err());
    assert!(oracle::inverse_dynamics(model, &case.params[1..], &z, &z, &z).is_err());
    let mut dh = model.clone();
    if let Some(b) = dh.bodies.first_mut() {
        b.placement = Placement::Dh(gyrodyn_deriver::model::DhChainSpec {
            base: gyrodyn_deriver::geom::Transform::identity(),
            rows: Vec::new(),
            to_body: gyrodyn_deriver::geom::Mat3::identity(),
        });
    }
    assert!(oracle::inverse_dynamics(&dh, &case.params, &z, &z, &z).is_err());
}

/// The comparison has teeth: every single term of every derived `tau_i`
/// is large enough, at some of the random states, that dropping it (or
/// getting its coefficient wrong by a fraction) would exceed the tolerance.
#[test]
fn every_symbolic_term_is_visible_to_the_comparison() {
    for case in cases() {
        let model = case.model();
        let p = &case.params;
        let mut rng = Rng::new(seed(&case.file, 0x7EE7_0000));
        let states: Vec<State> = (0..200).map(|_| random_state(model, &mut rng)).collect();
        let oracles: Vec<Vec<f64>> =
            states.iter().map(|s| oracle::inverse_dynamics(model, p, &s.q, &s.qd, &s.qdd).unwrap()).collect();
        let (mut terms, mut weakest) = (0usize, f64::INFINITY);
        for (i, tau) in case.out.derivation.tau.iter().enumerate() {
            for (m, c) in tau.terms() {
                let term = gyrodyn_deriver::poly::Poly::term(m.clone(), c.clone());
                let mut seen = 0.0f64;
                for (s, ora) in states.iter().zip(&oracles) {
                    let value = |v: Var| match v.kind() {
                        VarKind::Pos => s.q[v.index()],
                        VarKind::Sin => s.q[v.index()].sin(),
                        VarKind::Cos => s.q[v.index()].cos(),
                        VarKind::Vel => s.qd[v.index()],
                        VarKind::Acc => s.qdd[v.index()],
                        _ => constant(p, v),
                    };
                    let scale = ora.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                    let den = ora[i].abs().max(1e-6 * scale);
                    seen = seen.max(term.eval(&value).abs() / den);
                }
                // a parameter that is zero in the spec hides its terms
                if seen == 0.0 {
                    continue;
                }
                terms += 1;
                weakest = weakest.min(seen);
                assert!(
                    seen > 1e3 * TOL,
                    "{}: term {m:?} * {c:?} of tau_{} is at most {seen:e} of the component",
                    case.file,
                    model.coords[i].name
                );
            }
        }
        println!("{:<24} {terms} non-zero terms, the weakest reaches {weakest:.1e} of its component", case.file);
    }
}

/// The oracle and the engine read the same [`Model`], so a mistake made
/// while resolving a spec into a model would be shared. This pins the
/// documented layout conventions independently: body COMs in N, computed by
/// the oracle, against rotation matrices written out from the specs' text
/// (z-y'-x'' head rotations, translations along N, mount rotations, gimbal
/// and spin axes).
#[test]
fn layouts_follow_the_documented_conventions() {
    use nalgebra::{Rotation3, Vector3};
    let rx = |a: f64| Rotation3::from_axis_angle(&Vector3::x_axis(), a);
    let ry = |a: f64| Rotation3::from_axis_angle(&Vector3::y_axis(), a);
    let rz = |a: f64| Rotation3::from_axis_angle(&Vector3::z_axis(), a);
    let find = |file: &str| cases().into_iter().find(|c| c.file == file).unwrap();
    let mut rng = Rng::new(0xC0DE);
    let mut checked = 0;
    for file in ["head3_gyro.yaml", "two_gyro_tilted.yaml", "trunk_translation.yaml"] {
        let case = find(file);
        let model = case.model();
        let p = &case.params;
        let v = |name: &str| p[model.param_index(name).unwrap()];
        let body = |name: &str| {
            model.bodies.iter().position(|b| b.name == name).unwrap_or_else(|| panic!("{file} has no body {name}"))
        };
        let vec = |a: &str, b: &str, c: &str| Vector3::new(v(a), v(b), v(c));
        for _ in 0..100 {
            let s = random_state(model, &mut rng);
            let q = |name: &str| s.q[model.coord_index(name).unwrap()];
            let got = oracle::body_positions(model, p, &s.q).unwrap();
            let mut expect: Vec<(usize, Vector3<f64>)> = Vec::new();
            match file {
                "head3_gyro.yaml" => {
                    let r = rz(q("psi")) * ry(q("theta")) * rx(q("phi"));
                    let mount = vec("x_G", "y_G", "z_G");
                    let gimbal = ry(q("alpha"));
                    expect.push((body("head"), r * vec("x_H", "y_H", "z_H")));
                    expect.push((body("crown.cage"), r * (mount + gimbal * Vector3::new(0.0, 0.0, -v("c_G")))));
                    expect.push((body("crown.wheel"), r * (mount + gimbal * Vector3::new(0.0, 0.0, v("c_W")))));
                }
                "two_gyro_tilted.yaml" => {
                    let r = ry(q("theta")) * rx(q("phi"));
                    expect.push((body("head"), r * vec("x_H", "y_H", "z_H")));
                    let crown = ry(q("alpha_C"));
                    expect.push((body("crown.cage"), r * vec("x_C", "y_C", "z_C")));
                    expect.push((
                        body("crown.wheel"),
                        r * (vec("x_C", "y_C", "z_C") + crown * Vector3::new(0.0, 0.0, v("d_WC"))),
                    ));
                    let mount = rx(v("tilt_R")) * rz(std::f64::consts::FRAC_PI_2);
                    expect.push((
                        body("right.cage"),
                        r * (vec("x_R", "y_R", "z_R") + mount * ry(q("alpha_R")) * Vector3::new(0.0, 0.0, -v("c_GR"))),
                    ));
                    expect.push((body("right.wheel"), r * vec("x_R", "y_R", "z_R")));
                }
                _ => {
                    let base = Vector3::new(q("x"), q("y"), q("z"));
                    let r = ry(q("theta")) * rx(q("phi"));
                    let mount = vec("x_G", "y_G", "z_G");
                    expect.push((body("head"), base + r * vec("x_H", "y_H", "z_H")));
                    expect.push((body("back.cage"), base + r * mount));
                    expect.push((
                        body("back.wheel"),
                        base + r * (mount + rx(q("alpha")) * Vector3::new(v("e_W"), 0.0, 0.0)),
                    ));
                }
            }
            for (b, e) in expect {
                let g = Vector3::from(got[b]);
                assert!(
                    (g - e).norm() <= 1e-12,
                    "{file}: body {} at {g:?}, expected {e:?} (q = {:?})",
                    model.bodies[b].name,
                    s.q
                );
                checked += 1;
            }
        }
    }
    println!("layout conventions: {checked} body positions as documented");
}

/// A DH-form spec `NAME_dh.yaml` (which the oracle cannot read) describes
/// the same system as the tree-form `NAME.yaml`: the engine's torques from
/// the DH form must match the oracle run on the tree form, with parameters
/// and coordinates matched by name — at the spec's values and at perturbed
/// ones (non-zero COM offsets and dampings).
#[test]
fn dh_form_specs_match_oracle_of_their_tree_form() {
    let mut compared = Vec::new();
    for dh in all_specs().iter().filter(|c| !tree_placed(c.model())) {
        let Some(stem) = dh.file.strip_suffix("_dh.yaml") else {
            println!("{}: DH form without a tree-form twin, not compared", dh.file);
            continue;
        };
        let twin_file = format!("{stem}.yaml");
        let Some(tree) = cases().into_iter().find(|c| c.file == twin_file) else {
            println!("{}: no tree-form {twin_file}, not compared", dh.file);
            continue;
        };
        let (dm, tm) = (dh.model(), tree.model());
        assert_eq!(dm.coords.len(), tm.coords.len(), "{}: coordinates", dh.file);
        let coord_map: Vec<usize> = tm
            .coords
            .iter()
            .map(|c| dm.coord_index(&c.name).unwrap_or_else(|| panic!("{} lacks coordinate {}", dh.file, c.name)))
            .collect();
        let mut rng = Rng::new(0xD4D4);
        let mut worst = Worst::default();
        for set in 0..10 {
            let tp = if set == 0 { tree.params.clone() } else { perturbed_params(tm, &mut rng) };
            // the DH form's parameters by name (missing ones keep their values)
            let mut dp = dh.params.clone();
            for (i, p) in tm.params.iter().enumerate() {
                if let Some(j) = dm.param_index(&p.name) {
                    dp[j] = tp[i];
                }
            }
            let ev = dh.evaluator(&dp);
            for _ in 0..200 {
                let s = random_state(tm, &mut rng);
                let mut ds = s.clone();
                for (i, &j) in coord_map.iter().enumerate() {
                    ds.q[j] = s.q[i];
                    ds.qd[j] = s.qd[i];
                    ds.qdd[j] = s.qdd[i];
                }
                let sym_dh = ev.eval(&ds).expect("state length");
                let sym: Vec<f64> = coord_map.iter().map(|&j| sym_dh[j]).collect();
                let ora = oracle::inverse_dynamics(tm, &tp, &s.q, &s.qd, &s.qdd).unwrap();
                worst.update(&s, sym, ora);
            }
        }
        println!("{:<24} (DH form) vs oracle on {twin_file}: 2000 states  max rel error {:.3e}", dh.file, worst.err);
        assert!(
            !(worst.err.is_nan() || worst.err > TOL),
            "{} disagrees with the oracle on {twin_file}: {}",
            dh.file,
            worst.describe(tm)
        );
        compared.push(dh.file.clone());
    }
    println!("{} DH-form specs compared: {compared:?}", compared.len());
    assert!(
        compared.iter().any(|f| f == "single_gyro_dh.yaml"),
        "single_gyro_dh.yaml was not compared with the oracle on single_gyro.yaml (compared: {compared:?})"
    );
}
