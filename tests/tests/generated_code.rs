//! The generated torque functions (the checked-in `generated/` crate, which is
//! what `derive!()` expands to) against the deriver's own evaluation of the
//! symbolic equations, and against physics.

use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::random::{Rng, random_state, seed};
use gyrodyn_tests::scratch::Scratch;
use std::path::Path;

/// The larger of two error measures, NaN-propagating: `f64::max` drops a NaN
/// operand, so a NaN error would otherwise pass every `<= bound` check.
fn worse(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// Largest relative difference per component, with the floor
/// `1e-9 * max |component|` for components that cancel to nearly zero.
/// Panics on a non-finite value, so a NaN or infinity from the generated
/// functions (or the reference) cannot pass the bound checks.
fn rel(got: &[f64], want: &[f64]) -> f64 {
    assert_finite("got", got);
    assert_finite("want", want);
    let scale = want.iter().fold(0.0f64, |m, x| worse(m, x.abs()));
    got.iter().zip(want).map(|(g, w)| (g - w).abs() / w.abs().max(1e-9 * scale).max(1e-300)).fold(0.0, worse)
}

/// Panics unless every value is finite.
#[track_caller]
fn assert_finite(what: &str, values: &[f64]) {
    assert!(values.iter().all(|x| x.is_finite()), "{what}: non-finite value in {values:?}");
}

/// Largest difference per component relative to that component's term
/// magnitude `sum_t |term_t|`: the accuracy any summation order can promise
/// (the symbolic side sums with compensation, the generated side by Horner).
fn rel_terms(got: &[f64], want: &[f64], magnitude: &[f64]) -> f64 {
    assert_finite("got", got);
    assert_finite("want", want);
    assert_finite("magnitude", magnitude);
    got.iter().zip(want).zip(magnitude).map(|((g, w), m)| (g - w).abs() / m.max(1e-300)).fold(0.0, worse)
}

/// Runs the checks on one generated module: one of `gyrodyn_generated`'s, from `specs/`, or a
/// module of this file (`local`) with its spec's path below `tests/`.
macro_rules! check_module {
    ($m:ident, $spec:literal) => {
        check_module!(@ gyrodyn_generated::$m, concat!("../specs/", $spec), $spec)
    };
    (local $m:ident, $spec:literal) => {
        check_module!(@ $m, $spec, $spec)
    };
    (@ $m:path, $path:expr, $spec:expr) => {{
        use $m as g;
        const D: usize = g::DOF;
        let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join($path);
        let out = derive_file(&spec, &Limits::default()).unwrap();
        let model = &out.derivation.model;
        assert_eq!(g::COORDINATES.to_vec(), model.coords.iter().map(|c| c.name.as_str()).collect::<Vec<_>>());
        let ev = Evaluator::new(model, &out.derivation.tau, &model.param_values());
        let gm = g::Model::new(g::Params::default());
        let mut rng = Rng::new(seed($spec, 7));
        let (mut worst_tau, mut worst_plain, mut worst_split, mut worst_fd) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..10_000 {
            let s = random_state(model, &mut rng);
            let q: [f64; D] = s.q.clone().try_into().unwrap();
            let qd: [f64; D] = s.qd.clone().try_into().unwrap();
            let qdd: [f64; D] = s.qdd.clone().try_into().unwrap();
            let want = ev.eval(&s).unwrap();
            let got = gm.inverse_dynamics(&q, &qd, &qdd);
            let mag = ev.magnitudes(&s).unwrap();
            worst_tau = worse(worst_tau, rel_terms(&got, &want, &mag));
            worst_plain = worse(worst_plain, rel(&got, &want));
            // tau = M qdd + h
            let mm = gm.mass_matrix(&q);
            let h = gm.bias_forces(&q, &qd);
            assert_finite("mass_matrix", mm.as_flattened());
            assert_finite("bias_forces", &h);
            let split: Vec<f64> = (0..D).map(|i| h[i] + (0..D).map(|j| mm[i][j] * qdd[j]).sum::<f64>()).collect();
            worst_split = worse(worst_split, rel_terms(&split, &want, &mag));
            // forward dynamics inverts inverse dynamics. At wheel speeds of
            // ~1500 rad/s, tau - h cancels by orders of magnitude, so judge
            // the solve by its backward error (the residual of M x = tau - h
            // relative to |M| |x| + |tau - h|), which is what a solver
            // controls; the forward error is checked below on states without
            // that cancellation.
            let back = gm.forward_dynamics(&q, &qd, &got);
            assert_finite("forward_dynamics", &back);
            let rhs: Vec<f64> = (0..D).map(|i| got[i] - h[i]).collect();
            let norm_m = mm.iter().map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, worse);
            let norm_x = back.iter().fold(0.0f64, |a, x| worse(a, x.abs()));
            let norm_b = rhs.iter().fold(0.0f64, |a, x| worse(a, x.abs()));
            let resid = (0..D).map(|i| ((0..D).map(|j| mm[i][j] * back[j]).sum::<f64>() - rhs[i]).abs()).fold(0.0, worse);
            worst_fd = worse(worst_fd, resid / (norm_m * norm_x + norm_b));
        }
        // Energies: the generated functions against the symbolic energies.
        let ke = gyrodyn_deriver::poly::Poly::sum(out.derivation.energies.iter().map(|e| &e.kinetic));
        let pe = &gyrodyn_deriver::poly::Poly::sum(out.derivation.energies.iter().map(|e| &e.potential))
            + &out.derivation.elastic;
        let kev = Evaluator::new(model, &[ke, pe], &model.param_values());
        let mut worst_e = 0.0f64;
        for _ in 0..1000 {
            let s = random_state(model, &mut rng);
            let q: [f64; D] = s.q.clone().try_into().unwrap();
            let qd: [f64; D] = s.qd.clone().try_into().unwrap();
            let want = kev.eval(&State { q: s.q.clone(), qd: s.qd.clone(), qdd: vec![0.0; D] }).unwrap();
            worst_e = worse(worst_e, rel(&[gm.kinetic_energy(&q, &qd), gm.potential_energy(&q)], &want));
        }
        println!(
            "{}: inverse_dynamics {worst_tau:.1e} of the term magnitude ({worst_plain:.1e} of the value), M qdd + h {worst_split:.1e}, forward-dynamics backward error {worst_fd:.1e}, energies {worst_e:.1e}",
            $spec
        );
        assert!(worst_tau <= 1e-12, "{}: generated vs symbolic {worst_tau:e}", $spec);
        assert!(worst_plain <= 1e-9, "{}: generated vs symbolic, plain relative {worst_plain:e}", $spec);
        assert!(worst_split <= 1e-12, "{}: M qdd + h vs tau {worst_split:e}", $spec);
        assert!(worst_fd <= 1e-14, "{}: forward dynamics backward error {worst_fd:e}", $spec);
        // Forward error where tau does not cancel: wheels at rest, unit-scale rates.
        let mut worst_fwd = 0.0f64;
        for _ in 0..1000 {
            let q: [f64; D] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let qd: [f64; D] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let qdd: [f64; D] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
            let tau = gm.inverse_dynamics(&q, &qd, &qdd);
            worst_fwd = worse(worst_fwd, rel(&gm.forward_dynamics(&q, &qd, &tau), &qdd));
        }
        println!("{}: forward(inverse(qdd)) at moderate states {worst_fwd:.1e}", $spec);
        // The forward error is bounded by eps * cond(M); cond(M) reaches ~1e6
        // when a 2.6 kg trunk translation shares M with 1e-5 kg m^2 gimbals.
        assert!(worst_fwd <= 1e-7, "{}: forward(inverse(qdd)) vs qdd {worst_fwd:e}", $spec);
        assert!(worst_e <= 1e-12, "{}: energies {worst_e:e}", $spec);
    }};
}

#[test]
fn generated_functions_equal_the_symbolic_equations() {
    check_module!(single_gyro, "single_gyro.yaml");
    check_module!(single_gyro_dh, "single_gyro_dh.yaml");
    check_module!(single_gyro_offset, "single_gyro_offset.yaml");
    check_module!(two_gyro_tilted, "two_gyro_tilted.yaml");
    check_module!(head3_gyro, "head3_gyro.yaml");
    check_module!(trunk_translation, "trunk_translation.yaml");
    check_module!(five_gyro, "five_gyro.yaml");
    check_module!(tilted_mount, "tilted_mount.yaml");
    check_module!(five_gyro_6dof, "five_gyro_6dof.yaml");
    check_module!(passive_gimbal, "passive_gimbal.yaml");
    check_module!(local wide_group, "specs/wide_group.yaml");
    check_module!(local translation_only, "specs/translation_only.yaml");
}

/// A parameter group no double can hold (tests/specs/wide_group.yaml: a mass of two terms 10^400
/// apart): the constants that would be computed from it are written out, so the functions are
/// finite and exact (`Model::new` had computed `f64::NAN * p.m_a + p.m_b`: helper-72).
mod wide_group {
    gyrodyn_codegen::derive!("specs/wide_group.yaml");
}

/// A head that only translates (tests/specs/translation_only.yaml): no angle in the equations.
mod translation_only {
    gyrodyn_codegen::derive!("specs/translation_only.yaml");
}

/// A file `gyrodyn emit` writes for a layout without angles compiles with warnings denied: its
/// unused sine and cosine helpers are allowed to be unused (`sin_cos` had drawn a dead-code
/// warning, an error under `-D warnings`: helper-72).
#[test]
fn an_emitted_file_without_angles_compiles_with_warnings_denied() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/translation_only.yaml");
    let out = derive_file(&spec, &Limits::default()).unwrap();
    let dir = Scratch::new("rustc");
    for math in [gyrodyn_emit::Math::Std, gyrodyn_emit::Math::Libm] {
        let opts = gyrodyn_emit::Options { math, ..Default::default() };
        let text = gyrodyn_emit::emit_file(&out, &opts, "test", "").unwrap_or_else(|e| panic!("{e:?}"));
        assert!(text.contains("fn sin_cos") && !text.contains("= sin_cos("), "the layout has no angle:\n{text}");
        let file = dir.join("translation_only.rs");
        // (libm's calls are in the helpers only: an extern crate stands in for it.)
        let text = if math == gyrodyn_emit::Math::Libm {
            format!("#[allow(dead_code)]\nmod libm {{ pub fn sin(x: f64) -> f64 {{ x }} pub fn cos(x: f64) -> f64 {{ x }} }}\n{text}").replace("::libm::", "crate::libm::")
        } else {
            text
        };
        std::fs::write(&file, &text).unwrap();
        let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
        let o = std::process::Command::new(&rustc)
            .args(["--edition", "2021", "--crate-type", "lib", "-D", "warnings", "--emit", "metadata", "-o"])
            .arg(dir.join("out.rmeta"))
            .arg(&file)
            .output()
            .expect("runs rustc (installed with the toolchain)");
        assert!(o.status.success(), "{math:?}: rustc -D warnings failed:\n{}", String::from_utf8_lossy(&o.stderr));
    }
}

/// Classic RK4 on `x = (q, qd)` with `qdd = forward_dynamics(q, qd, 0)`.
fn simulate<const D: usize>(
    fd: impl Fn(&[f64; D], &[f64; D]) -> [f64; D],
    energy: impl Fn(&[f64; D], &[f64; D]) -> f64,
    mut q: [f64; D],
    mut qd: [f64; D],
    t_end: f64,
    dt: f64,
) -> (f64, f64) {
    let e0 = energy(&q, &qd);
    assert!(e0.is_finite() && e0 != 0.0, "initial energy {e0}");
    let mut worst = 0.0f64;
    let steps = (t_end / dt).round() as usize;
    let add = |a: &[f64; D], b: &[f64; D], h: f64| -> [f64; D] { std::array::from_fn(|i| a[i] + h * b[i]) };
    for _ in 0..steps {
        let k1q = qd;
        let k1v = fd(&q, &qd);
        let (q2, v2) = (add(&q, &k1q, dt / 2.0), add(&qd, &k1v, dt / 2.0));
        let k2q = v2;
        let k2v = fd(&q2, &v2);
        let (q3, v3) = (add(&q, &k2q, dt / 2.0), add(&qd, &k2v, dt / 2.0));
        let k3q = v3;
        let k3v = fd(&q3, &v3);
        let (q4, v4) = (add(&q, &k3q, dt), add(&qd, &k3v, dt));
        let k4q = v4;
        let k4v = fd(&q4, &v4);
        for i in 0..D {
            q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
            qd[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
        let e = energy(&q, &qd);
        assert!(
            e.is_finite() && q.iter().chain(&qd).all(|x| x.is_finite()),
            "simulation went non-finite: E = {e}, q = {q:?}, qd = {qd:?}"
        );
        worst = worse(worst, ((e - e0) / e0).abs());
    }
    (e0, worst)
}

#[test]
fn free_motion_conserves_energy_for_ten_seconds() {
    // Single gyroscope, damping off (the spec's default), wheel at 11,400 rpm,
    // head and gimbal free: tau = 0 on every coordinate.
    {
        use gyrodyn_generated::single_gyro as g;
        let m = g::Model::new(g::Params { b_phi: 0.0, b_alpha: 0.0, b_gamma: 0.0, ..Default::default() });
        let (e0, worst) = simulate(
            |q, qd| m.forward_dynamics(q, qd, &[0.0; g::DOF]),
            |q, qd| m.kinetic_energy(q, qd) + m.potential_energy(q),
            [0.3, 0.1, 0.0],
            [0.8, -0.5, 1193.8],
            10.0,
            2e-4,
        );
        println!("single_gyro: E0 = {e0:.6} J, max |dE/E| over 10 s = {worst:.2e}");
        assert!(worst < 1e-9, "{worst:e}");
    }
    // The same unit on a compliant neck with a spring-centred gimbal, dampers off: the
    // springs' k q^2 / 2 is part of the conserved energy (without it, or without the springs'
    // k q in the torques, the total would swing by the springs' share of it).
    {
        use gyrodyn_generated::passive_gimbal as g;
        let m = g::Model::new(g::Params { b_phi: 0.0, b_alpha: 0.0, b_gamma: 0.0, ..Default::default() });
        let (e0, worst) = simulate(
            |q, qd| m.forward_dynamics(q, qd, &[0.0; g::DOF]),
            |q, qd| m.kinetic_energy(q, qd) + m.potential_energy(q),
            [0.3, 0.1, 0.0],
            [0.8, -0.5, 1193.8],
            10.0,
            2e-4,
        );
        println!("passive_gimbal: E0 = {e0:.6} J, max |dE/E| over 10 s = {worst:.2e}");
        assert!(worst < 1e-9, "{worst:e}");
    }
    // Five gyroscopes on a 3-DOF head: every wheel spinning, head and gimbals free.
    {
        use gyrodyn_generated::five_gyro as g;
        let m = g::Model::new(g::Params { b_psi: 0.0, b_theta: 0.0, b_phi: 0.0, ..Default::default() });
        let mut qd = [0.0; g::DOF];
        let mut q = [0.0; g::DOF];
        for (i, name) in g::COORDINATES.iter().enumerate() {
            if name.starts_with("gamma") {
                qd[i] = 1193.8;
            } else {
                q[i] = 0.05 * (i as f64 + 1.0);
                qd[i] = 0.3 * if i % 2 == 0 { 1.0 } else { -1.0 };
            }
        }
        let (e0, worst) = simulate(
            |q, qd| m.forward_dynamics(q, qd, &[0.0; g::DOF]),
            |q, qd| m.kinetic_energy(q, qd) + m.potential_energy(q),
            q,
            qd,
            10.0,
            2.5e-5,
        );
        println!("five_gyro: E0 = {e0:.6} J, max |dE/E| over 10 s = {worst:.2e}");
        assert!(worst < 1e-9, "{worst:e}");
    }
}

#[test]
fn the_macro_expands_like_the_generated_crate() {
    mod via_macro {
        gyrodyn_codegen::derive!("../specs/single_gyro.yaml");
    }
    let a = via_macro::Model::new(via_macro::Params::default());
    let b = gyrodyn_generated::single_gyro::Model::default();
    let (q, qd, qdd) = ([0.2, -0.3, 1.0], [0.5, 0.7, 1193.8], [1.0, -2.0, 0.5]);
    assert_eq!(a.inverse_dynamics(&q, &qd, &qdd), b.inverse_dynamics(&q, &qd, &qdd));
    assert_eq!(via_macro::COORDINATES, ["phi", "alpha", "gamma"]);
    // The spec's limits (deg in the file) and wheel speed (rpm) reach Rust in SI.
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml");
    let out = gyrodyn_deriver::derive_file(&spec, &gyrodyn_deriver::Limits::default()).unwrap();
    let coords = &out.derivation.model.coords;
    assert_eq!(via_macro::LIMITS.to_vec(), coords.iter().map(|c| c.limits).collect::<Vec<_>>());
    assert_eq!(via_macro::NOMINAL_RATES.to_vec(), coords.iter().map(|c| c.nominal_rate).collect::<Vec<_>>());
    assert_eq!(gyrodyn_generated::single_gyro::LIMITS, via_macro::LIMITS);
    let (lo, hi) = via_macro::LIMITS[0].expect("the head's roll limits");
    assert!((lo + 45f64.to_radians()).abs() < 1e-15 && (hi - 45f64.to_radians()).abs() < 1e-15);
    let rate = via_macro::NOMINAL_RATES[2].expect("the wheel's speed");
    assert!((rate - 11400.0 * std::f64::consts::PI / 30.0).abs() < 1e-9, "{rate}");
}

/// `derive!(name)`'s expansion (as text) for a spec in `dir`, with std math and `limits`.
fn expand(name: &str, dir: &Path, limits: &gyrodyn_emit::Limits) -> Result<String, String> {
    expand_with(name, dir, gyrodyn_emit::Math::Std, limits)
}

/// The same with the math backend `math`.
fn expand_with(
    name: &str,
    dir: &Path,
    math: gyrodyn_emit::Math,
    limits: &gyrodyn_emit::Limits,
) -> Result<String, String> {
    gyrodyn_emit::expand_macro(name, dir, math, limits, proc_macro2::Span::call_site()).map(|t| t.to_string())
}

#[test]
fn macro_errors_name_file_line_and_key() {
    let dir = Scratch::new("macro");
    let good =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml")).unwrap();
    std::fs::write(dir.join("bad.yaml"), good.replace("m_G: {value: 113.60", "m_G: {value: -113.60")).unwrap();
    let err = expand("bad.yaml", &dir, &Default::default()).unwrap_err();
    assert!(err.contains("bad.yaml:") && err.contains("cage.mass") && err.contains("mass must be positive"), "{err}");
    let err = expand("missing.yaml", &dir, &Default::default()).unwrap_err();
    assert!(err.contains("missing.yaml") && err.contains("cannot read"), "{err}");
    // The expansion's first item names the rule a second call in the module breaks: it is the
    // first "defined multiple times" error then (the codegen crate's compile_fail example).
    std::fs::write(dir.join("good.yaml"), &good).unwrap();
    let tokens = expand("good.yaml", &dir, &Default::default()).unwrap();
    let first_item = tokens.split(" ; ").next().unwrap();
    assert!(first_item.ends_with("const GYRODYN_DERIVE_IS_CALLED_ONCE_PER_MODULE : () = ()"), "{first_item}");
}

/// A spec's warnings reach the user of `derive!()` as compiler warnings (the deprecation note
/// of an item the expansion uses); a spec without warnings expands without that item.
#[test]
fn macro_turns_spec_warnings_into_compiler_warnings() {
    let dir = Scratch::new("macro-warn");
    let good =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml")).unwrap();
    let with_unused = good.replacen("parameters:\n", "parameters:\n  k_unused: 3\n", 1);
    assert_ne!(with_unused, good);
    std::fs::write(dir.join("warn.yaml"), with_unused).unwrap();
    let tokens = expand("warn.yaml", &dir, &Default::default()).unwrap();
    let at = tokens.find("deprecated").expect("a #[deprecated] item carrying the warning");
    let note = &tokens[at..at + tokens[at..].find(")]").unwrap()];
    assert!(note.contains("warn.yaml:") && note.contains("parameter `k_unused` is never used"), "{note}");
    assert!(tokens.contains("let _ = GyrodynSpecWarning"), "the item must be used to warn: {tokens}");
    std::fs::write(dir.join("clean.yaml"), &good).unwrap();
    let tokens = expand("clean.yaml", &dir, &Default::default()).unwrap();
    assert!(!tokens.contains("GyrodynSpecWarning"), "no warning item for a clean spec");
    assert!(tokens.contains("include_str ! ("), "a spec at a UTF-8 path is tracked");
    // A spec at a path that is not UTF-8 is derived, but include_str! cannot name it: said, not
    // tracked through a lossy path that does not exist (helper-53).
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let odd = dir.join(std::ffi::OsStr::from_bytes(b"bad\xffdir"));
        std::fs::create_dir_all(&odd).unwrap();
        std::fs::write(odd.join("clean.yaml"), &good).unwrap();
        let tokens = expand("clean.yaml", &odd, &Default::default()).unwrap();
        assert!(!tokens.contains("include_str ! ("), "{tokens}");
        assert!(tokens.contains("is not UTF-8") && tokens.contains("will not rebuild"), "{tokens}");
    }
}

#[test]
fn error_measures_do_not_hide_nan() {
    assert!(worse(0.0, f64::NAN).is_nan() && worse(f64::NAN, 1.0).is_nan());
    assert_eq!([0.5, 2.0, 1.0].into_iter().fold(0.0, worse), 2.0);
    assert!(std::panic::catch_unwind(|| rel(&[f64::NAN], &[1.0])).is_err());
    assert!(std::panic::catch_unwind(|| rel_terms(&[1.0], &[1.0], &[f64::INFINITY])).is_err());
}

/// `derive!()`'s resource limits are its options: a layout over one is refused with the option
/// to raise (not the CLI's flag, which a macro user cannot pass), and raising it expands.
#[test]
fn macro_limits_are_options_named_in_the_refusal() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let tight = gyrodyn_emit::Limits { max_gyroscopes: 0, ..Default::default() };
    let err = expand("single_gyro.yaml", &dir, &tight).unwrap_err();
    assert!(err.contains("derive!(\"single_gyro.yaml\", max_gyroscopes = N)"), "{err}");
    assert!(!err.contains("--max-gyroscopes"), "{err}");
    let tight = gyrodyn_emit::Limits { max_terms: 10, ..Default::default() };
    let err = expand("single_gyro.yaml", &dir, &tight).unwrap_err();
    assert!(err.contains("max_terms = N") && !err.contains("--max-terms"), "{err}");
    let ok = gyrodyn_emit::Limits { max_gyroscopes: 1, ..Default::default() };
    assert!(expand("single_gyro.yaml", &dir, &ok).is_ok());
    // Each limit the spec reader and the emitter check names its option when it refuses.
    for (limits, option) in [
        (gyrodyn_emit::Limits { max_constant_terms: 5, ..Default::default() }, "max_constant_terms"),
        (gyrodyn_emit::Limits { max_yaml_nodes: 50, ..Default::default() }, "max_yaml_nodes"),
        (gyrodyn_emit::Limits { max_yaml_depth: 2, ..Default::default() }, "max_yaml_depth"),
        (gyrodyn_emit::Limits { max_expression_chars: 2, ..Default::default() }, "max_expression_chars"),
        (gyrodyn_emit::Limits { max_spec_bytes: 50, ..Default::default() }, "max_spec_bytes"),
    ] {
        let err = expand("single_gyro.yaml", &dir, &limits).unwrap_err();
        let flag = format!("--{}", option.replace('_', "-"));
        assert!(err.contains(&format!("derive!(\"single_gyro.yaml\", {option} = N)")), "{option}: {err}");
        assert!(!err.contains(&flag), "{option}: {err}");
    }
    // The options as written in a call (a trailing comma too) expand to the same model.
    mod with_options {
        gyrodyn_codegen::derive!("../specs/single_gyro.yaml", max_gyroscopes = 1, max_terms = 5_000_000,);
    }
    let a = with_options::Model::new(with_options::Params::default());
    let b = gyrodyn_generated::single_gyro::Model::default();
    let (q, qd, qdd) = ([0.2, -0.3, 1.0], [0.5, 0.7, 1193.8], [1.0, -2.0, 0.5]);
    assert_eq!(a.inverse_dynamics(&q, &qd, &qdd), b.inverse_dynamics(&q, &qd, &qdd));
}

/// Where `derive!()`'s argument errors point: at the token at fault, so the compiler underlines
/// it (the messages are checked in `macro_arguments_are_checked`). proc-macro2's
/// `span-locations` gives a span's column outside a macro; in a real build the same spans reach
/// rustc. An error at the end of the input points at the option's key (syn's own span there
/// would cover the whole call).
#[test]
fn macro_argument_errors_point_at_the_token_at_fault() {
    let cases = [
        // (arguments, the token the error starts at: its last occurrence)
        ("3", "3"),
        (r#"concat!(env!("CARGO_MANIFEST_DIR"), "/x.yaml")"#, "concat"),
        (r#""x.yaml" max_terms = 3"#, "max_terms"),
        (r#""x.yaml", "y.yaml""#, r#""y.yaml""#),
        (r#""x.yaml", 3"#, "3"),
        (r#""x.yaml", max_gyroscope = 3"#, "max_gyroscope"),
        (r#""x.yaml", max_terms = 1, max_terms = 2"#, "max_terms"),
        (r#""x.yaml", max_terms 3"#, "3"),
        (r#""x.yaml", max_terms"#, "max_terms"),
        (r#""x.yaml", max_terms ="#, "max_terms"),
        (r#""x.yaml", max_terms = 300u8"#, "300u8"),
        (r#""x.yaml", max_terms = -1"#, "-1"),
        (r#""x.yaml", max_terms = "3""#, r#""3""#),
        (r#""x.yaml", max_terms = 3.5"#, "3.5"),
        (r#""x.yaml", max_terms = 99999999999999999999999"#, "99999999999999999999999"),
        (r#""x.yaml", math = fast"#, "fast"),
        (r#""x.yaml", math"#, "math"),
        (r#""x.yaml", math = "#, "math"),
    ];
    for (src, at) in cases {
        let e = syn::parse2::<gyrodyn_emit::MacroArgs>(src.parse().unwrap()).err().unwrap_or_else(|| panic!("{src}"));
        let start = e.span().start();
        let expected = src.rfind(at).unwrap();
        assert_eq!((start.line, start.column), (1, expected), "{src}: the error `{e}` is not at `{at}`");
    }
}

/// A derivation refused at a limit the call sets points at that option's value, where the user
/// can raise it (it had pointed at the path: helper-69); any other error at the path.
#[test]
fn a_limit_error_points_at_the_option_that_set_it() {
    let dir = Scratch::new("macro-limit-span");
    let good =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml")).unwrap();
    dir.file("g.yaml", good);
    let src = r#""g.yaml", max_terms = 5_000_000, max_gyroscopes = 0"#;
    let args = syn::parse2::<gyrodyn_emit::MacroArgs>(src.parse().unwrap()).unwrap();
    let msg = gyrodyn_emit::expand_macro("g.yaml", &dir, args.math, &args.limits, args.path.span()).unwrap_err();
    assert!(msg.contains("1 gyroscope is over the limit of 0 (max_gyroscopes)"), "{msg}");
    let at = args.error_span(&msg).start();
    assert_eq!((at.line, at.column), (1, src.rfind('0').unwrap()), "{msg}");
    let at = args.error_span("gyrodyn: /x/g.yaml: cannot read").start();
    assert_eq!((at.line, at.column), (1, 0));
}

/// `derive!()`'s arguments: the path, then options; anything else is a compile error saying what
/// the macro takes.
#[test]
fn macro_arguments_are_checked() {
    let parse = |src: &str| syn::parse2::<gyrodyn_emit::MacroArgs>(src.parse().unwrap());
    let a = parse(r#""specs/x.yaml", max_gyroscopes = 100, max_terms = 5_000_000"#).unwrap();
    assert_eq!(
        (a.path.value().as_str(), a.limits.max_gyroscopes, a.limits.max_terms),
        ("specs/x.yaml", 100, 5_000_000)
    );
    assert_eq!(parse(r#""x.yaml""#).unwrap().limits.max_gyroscopes, gyrodyn_emit::Limits::default().max_gyroscopes);
    let err = |src: &str| parse(src).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(err("3").contains("expected the spec's path as a string literal"), "{}", err("3"));
    assert!(
        err(r#""x.yaml", 3"#).contains("expected an option such as `max_gyroscopes = 100`"),
        "{}",
        err(r#""x.yaml", 3"#)
    );
    assert!(err(r#""x.yaml" max_terms = 3"#).contains("expected `,` after the spec's path or an option"));
    assert!(err(r#""x.yaml", "y.yaml""#).contains("derive!() takes one spec path"), "{}", err(r#""x.yaml", "y.yaml""#));
    assert!(err(r#""x.yaml", max_terms 3"#).contains("expected `=` and a whole number after `max_terms`"));
    let whole = "`max_terms` takes a whole number of 0 or more, in digits without a suffix: `max_terms = 100`";
    for bad in ["-1", "300u8", "3.5", "\"3\"", "1e3"] {
        assert!(
            err(&format!(r#""x.yaml", max_terms = {bad}"#)).contains(whole),
            "{bad}: {}",
            err(&format!(r#""x.yaml", max_terms = {bad}"#))
        );
    }
    assert!(
        err(r#""x.yaml", max_terms = 99999999999999999999999"#).contains("is beyond this machine's usize"),
        "{}",
        err(r#""x.yaml", max_terms = 99999999999999999999999"#)
    );
    assert!(
        err(r#""x.yaml", max_gyro = 3"#).contains(
            "unknown option `max_gyro`: derive!() takes max_gyroscopes, max_terms, max_constant_terms, max_spec_bytes, max_yaml_nodes, max_yaml_depth, max_yaml_aliases, max_expression_chars, math"
        ),
        "{}",
        err(r#""x.yaml", max_gyro = 3"#)
    );
    // A macro in place of the path is not expanded, and need not be (helper-65).
    let e = err(r#"concat!(env!("CARGO_MANIFEST_DIR"), "/x.yaml")"#);
    assert!(e.contains("a macro such as `concat!` is not expanded here, and a relative path is already taken from your crate's root"), "{e}");
    assert!(!err("x").contains("concat!"), "{}", err("x"));
    // A typo of an option is named as such, as a spec's keys are (helper-65).
    let e = err(r#""x.yaml", max_gyroscope = 3"#);
    assert!(e.contains("unknown option `max_gyroscope`: did you mean `max_gyroscopes`? derive!() takes"), "{e}");
    let e = err(r#""x.yaml", max_terms"#);
    assert!(e.contains("expected `=` and a whole number after `max_terms`"), "{e}");
    assert!(err(r#""x.yaml", max_terms = 1, max_terms = 2"#).contains("option `max_terms` is given twice"));
    // Every limit is an option, each setting its own field.
    let all = parse(
        r#""x.yaml", max_gyroscopes = 1, max_terms = 2, max_constant_terms = 3, max_spec_bytes = 4, max_yaml_nodes = 5, max_yaml_depth = 6, max_yaml_aliases = 7, max_expression_chars = 8"#,
    )
    .unwrap()
    .limits;
    assert_eq!(
        [
            all.max_gyroscopes,
            all.max_terms,
            all.max_constant_terms,
            all.max_spec_bytes,
            all.max_yaml_nodes,
            all.max_yaml_depth,
            all.max_yaml_aliases,
            all.max_expression_chars
        ],
        [1, 2, 3, 4, 5, 6, 7, 8]
    );
    // The math backend is a per-call option (a cargo feature was not additive).
    assert_eq!(parse(r#""x.yaml""#).unwrap().math, gyrodyn_emit::Math::Std);
    assert_eq!(parse(r#""x.yaml", math = libm"#).unwrap().math, gyrodyn_emit::Math::Libm);
    assert_eq!(parse(r#""x.yaml", max_terms = 9, math = std,"#).unwrap().math, gyrodyn_emit::Math::Std);
    let math = "`math` is `std` (the default) or `libm`";
    for bad in [r#"math = "libm""#, "math = fast", "math libm", "math ="] {
        let e = err(&format!(r#""x.yaml", {bad}"#));
        assert!(e.contains(math), "{bad}: {e}");
    }
    assert!(err(r#""x.yaml", math = libm, math = std"#).contains("option `math` is given twice"));
    // 0 is a limit as the CLI takes it (`max_yaml_aliases = 0`: no alias).
    assert_eq!(parse(r#""x.yaml", max_yaml_aliases = 0"#).unwrap().limits.max_yaml_aliases, 0);
    // Two limits have a ceiling: beyond it the reader's recursion would overflow its stack.
    assert!(parse(r#""x.yaml", max_yaml_depth = 255, max_expression_chars = 20000"#).is_ok());
    for (bad, says) in [
        ("max_yaml_depth = 256", "`max_yaml_depth` is at most 255"),
        ("max_expression_chars = 20001", "`max_expression_chars` is at most 20000"),
    ] {
        let e = err(&format!(r#""x.yaml", {bad}"#));
        assert!(e.contains(says), "{bad}: {e}");
    }
}

/// `math = libm` in a crate whose manifest does not depend on `libm` is derive!()'s own error,
/// saying what to add (rustc's had been "cannot find `libm` in the crate root"); any key or
/// table named `libm` outside a comment passes (rustc then judges the rest).
#[test]
fn math_libm_needs_a_libm_dependency() {
    let check = |text: &str| gyrodyn_emit::check_libm_dependency(text, "x/Cargo.toml");
    for ok in [
        "[dependencies]\nlibm = \"0.2\"\n",
        "[dependencies]\nlibm.workspace = true\n",
        "[dependencies]\n  libm={ version = \"0.2\", default-features = false }\n",
        "[dependencies.libm]\nversion = \"0.2\"\n",
        "[target.'cfg(not(feature = \"std\"))'.dependencies]\nlibm = \"0.2\"\n",
        "[dependencies]\n\"libm\" = \"0.2\"\n",
    ] {
        assert!(check(ok).is_ok(), "{ok}");
    }
    for missing in [
        "[package]\nname = \"user\"\n[dependencies]\ngyrodyn-codegen = \"0.1\"\n",
        "[dependencies]\n# libm = \"0.2\"\n",
        "[dependencies]\nlibmx = \"1\"\nmylibm_helpers = \"1\"\n",
    ] {
        let e = check(missing).unwrap_err();
        assert!(
            e.contains("x/Cargo.toml does not depend on it") && e.contains("add `libm = \"0.2\"`"),
            "{missing}: {e}"
        );
    }
    // A dev-dependency counts: enough for a test or an example, which cargo does not let the
    // macro tell from the library or a binary (refusing it had refused examples: helper-70).
    assert!(check("[dev-dependencies]\nlibm = \"0.2\"\n").is_ok());
}

/// The default math in a library that is `#![no_std]` is derive!()'s own error, saying to write
/// `math = libm` (rustc's had been "no method named `sin_cos` found for type `f64`"); a crate
/// that is `no_std` only under a `cfg_attr` is left to rustc (the macro cannot see features).
#[test]
fn default_math_in_a_no_std_library_says_to_write_math_libm() {
    let check = |text: &str| gyrodyn_emit::check_std_math(text, "x/src/lib.rs");
    for no_std in ["#![no_std]\npub mod m {}\n", "//! Docs.\n#![ no_std ]\n", "#![no_std] // embedded\n"] {
        let e = check(no_std).unwrap_err();
        assert!(e.contains("x/src/lib.rs is `#![no_std]`") && e.contains("write `math = libm`"), "{no_std}: {e}");
    }
    for std in ["pub mod m {}\n", "#![cfg_attr(not(feature = \"std\"), no_std)]\n", "// #![no_std]\n"] {
        assert!(check(std).is_ok(), "{std}");
    }
}

/// What derive!() reads of the calling crate for those two checks: its manifest for
/// `math = libm`; for the default math its `src/lib.rs`, only when cargo compiles the package's
/// library (a binary, test or example beside a `#![no_std]` library has std), and not when
/// `math = std` is written out; nothing it cannot read.
#[test]
fn math_checks_read_the_calling_crate() {
    use gyrodyn_emit::{Math, check_math_for_crate};
    let dir = Scratch::new("math-checks");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let lib = |name: &'static str, bin: bool| {
        move |k: &str| match k {
            "CARGO_PKG_NAME" => Some("my-crate".to_string()),
            "CARGO_CRATE_NAME" => Some(name.to_string()),
            "CARGO_BIN_NAME" if bin => Some(name.to_string()),
            _ => None,
        }
    };
    // Nothing to read: no check.
    assert!(check_math_for_crate(Math::Libm, true, &dir, lib("my_crate", false)).is_ok());
    assert!(check_math_for_crate(Math::Std, false, &dir, lib("my_crate", false)).is_ok());
    std::fs::write(dir.join("Cargo.toml"), "[package]\nname = \"my-crate\"\n[dependencies]\n").unwrap();
    std::fs::write(dir.join("src/lib.rs"), "#![no_std]\n").unwrap();
    let e = check_math_for_crate(Math::Libm, true, &dir, lib("my_crate", false)).unwrap_err();
    assert!(e.contains("Cargo.toml does not depend on it"), "{e}");
    let e = check_math_for_crate(Math::Std, false, &dir, lib("my_crate", false)).unwrap_err();
    assert!(e.contains("lib.rs is `#![no_std]`"), "{e}");
    // A binary of the package, an integration test (its own crate name), math = std written out.
    assert!(check_math_for_crate(Math::Std, false, &dir, lib("my_crate", true)).is_ok());
    assert!(check_math_for_crate(Math::Std, false, &dir, lib("some_test", false)).is_ok());
    assert!(check_math_for_crate(Math::Std, true, &dir, lib("my_crate", false)).is_ok());
    std::fs::write(dir.join("Cargo.toml"), "[dependencies]\nlibm = \"0.2\"\n").unwrap();
    assert!(check_math_for_crate(Math::Libm, true, &dir, lib("my_crate", false)).is_ok());
}

/// `math = libm` expands to calls of `libm`, in a crate where another call uses `std`: the
/// same torques to rounding (libm's and std's sine may differ in the last bit).
#[test]
fn the_math_option_is_per_call() {
    mod via_libm {
        gyrodyn_codegen::derive!("../specs/single_gyro.yaml", math = libm);
    }
    mod via_std {
        gyrodyn_codegen::derive!("../specs/single_gyro.yaml", math = std);
    }
    let (a, b) = (via_libm::Model::default(), via_std::Model::default());
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let model = derive_file(&dir.join("single_gyro.yaml"), &Limits::default()).unwrap().derivation.model;
    let mut rng = Rng::new(seed("single_gyro.yaml", 11));
    for _ in 0..100 {
        let s = random_state(&model, &mut rng);
        let arr = |v: &[f64]| -> [f64; 3] { v.try_into().unwrap() };
        let (q, qd, qdd) = (arr(&s.q), arr(&s.qd), arr(&s.qdd));
        let (x, y) = (a.inverse_dynamics(&q, &qd, &qdd), b.inverse_dynamics(&q, &qd, &qdd));
        assert!(rel(&x, &y) < 1e-12, "{x:?} vs {y:?}");
    }
    let lib = expand_with("single_gyro.yaml", &dir, gyrodyn_emit::Math::Libm, &Default::default()).unwrap();
    assert!(lib.contains(":: libm :: sin") && !lib.contains(". sin_cos ()"), "{lib}");
}

/// A file `gyrodyn emit` writes passes rustdoc with `-D warnings` and holds no doctest, though
/// the spec's notes are Markdown with HTML, code fences and a bare web address
/// (tests/specs/markdown_notes.yaml). Through `derive!()` rustdoc does not lint the expansion, so
/// only an emitted file shows a `rustdoc::bare_urls` or `invalid_html_tags` warning.
#[test]
fn emitted_files_pass_rustdoc_with_warnings_denied() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/markdown_notes.yaml");
    let out = derive_file(&spec, &Limits::default()).unwrap();
    let text = gyrodyn_emit::emit_file(&out, &gyrodyn_emit::Options::default(), "test", "")
        .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(text.contains("<https://example.invalid>"), "the note's address is not an autolink");
    let dir = Scratch::new("rustdoc");
    let file = dir.join("markdown_notes.rs");
    std::fs::write(&file, &text).unwrap();
    let rustdoc = std::env::var_os("RUSTDOC").unwrap_or_else(|| "rustdoc".into());
    let run = |extra: &[&str]| {
        let o = std::process::Command::new(&rustdoc)
            .args(["--edition", "2021", "--crate-type", "lib", "-D", "warnings", "-o"])
            .arg(dir.join("doc"))
            .args(extra)
            .arg(&file)
            .output()
            .expect("runs rustdoc (installed with the toolchain)");
        let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
        assert!(o.status.success(), "rustdoc {extra:?} failed:\n{text}");
        text
    };
    run(&[]);
    let tests = run(&["--test"]);
    assert!(tests.contains("running 0 tests"), "a note became a doctest:\n{tests}");
}
