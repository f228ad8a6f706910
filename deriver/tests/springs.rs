//! Joint springs (`stiffness:`, `rest:`): exactly `k q` (`k (q - rest)`) more in `tau_q` and nothing anywhere else, for
//! revolute and prismatic coordinates, head, gimbal and DH joints alike; refused where it has no
//! meaning (a wheel's spin), negative, or in a unit that is not a stiffness; a plain number in a
//! mm-g file is warned about (it is read in g mm^2/s^2).

use gyrodyn_deriver::poly::{Poly, Var};
use gyrodyn_deriver::{Limits, derive_str};

const LAYOUT: &str = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m: 2000
  l: 100
  I: {value: 6e6, unit: g mm^2}
  k_x: {value: 800, unit: N/m}
  k_phi: {value: 5, unit: N m/rad}
  k_a: {value: 0.03, unit: N m/rad}
  b_a: {value: 0.002, unit: N m s/rad}
head:
  dofs: [{coordinate: x, motion: x STIFF_X}, {coordinate: phi, motion: roll STIFF_PHI}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {position: [0, 0, 180]}
    gimbal: {coordinate: alpha, axis: y, damping: b_a STIFF_A}
    spin: {coordinate: gamma, axis: z SPIN}
    cage: {mass: 100, inertia: [1e5, 7e4, 9e4]}
    wheel: {mass: 50, inertia: [2e4, 2e4, 1.4e4]}
";

fn layout(x: &str, phi: &str, a: &str, spin: &str) -> String {
    LAYOUT.replace(" STIFF_X", x).replace(" STIFF_PHI", phi).replace(" STIFF_A", a).replace(" SPIN", spin)
}

#[test]
fn a_spring_adds_exactly_k_q_to_its_own_torque() {
    let plain = derive_str(&layout("", "", "", ""), "t.yaml", &Limits::default()).unwrap();
    let sprung = derive_str(
        &layout(", stiffness: k_x", ", stiffness: k_phi", ", stiffness: k_a", ""),
        "t.yaml",
        &Limits::default(),
    )
    .unwrap();
    assert!(sprung.derivation.model.warnings.is_empty(), "{:?}", sprung.derivation.model.warnings);
    let m = &sprung.derivation.model;
    let k = |name: &str| Poly::var(Var::param(m.param_index(name).unwrap()));
    let q = |i: usize| Poly::var(Var::pos(i));
    // Coordinates: x, phi, alpha, gamma.
    let want = [&k("k_x") * &q(0), &k("k_phi") * &q(1), &k("k_a") * &q(2), Poly::zero()];
    for (i, w) in want.iter().enumerate() {
        let diff = &sprung.derivation.tau[i] - &plain.derivation.tau[i];
        assert_eq!(diff, *w, "tau_{} changed by {diff:?}", m.coords[i].name);
    }
    // The elastic potential holds the three springs, at rest at zero.
    let half = gyrodyn_deriver::Q::new(1, 2).unwrap();
    let pe = Poly::sum(
        [(&k("k_x") * &(&q(0) * &q(0))), (&k("k_phi") * &(&q(1) * &q(1))), (&k("k_a") * &(&q(2) * &q(2)))].iter(),
    )
    .scale(&half);
    assert_eq!(sprung.derivation.elastic, pe);
    assert!(plain.derivation.elastic.is_zero());
    // SI values: 800 N/m, 5 N m/rad exactly (rational units), whatever the file's units.
    assert_eq!(m.params[m.param_index("k_x").unwrap()].value, 800.0);
    assert_eq!(m.params[m.param_index("k_phi").unwrap()].value, 5.0);
}

#[test]
fn springs_are_refused_where_they_mean_nothing_or_are_unphysical() {
    let err = |src: String| -> String {
        match derive_str(&src, "t.yaml", &Limits::default()) {
            Ok(_) => panic!("accepted:\n{src}"),
            Err(e) => e.to_string(),
        }
    };
    let e = err(layout("", "", "", ", stiffness: k_a"));
    assert!(e.contains("gyroscopes[0].spin.stiffness") && e.contains("unknown key `stiffness`"), "{e}");
    let e = err(layout("", "", ", stiffness: k_a", "").replace("k_a: {value: 0.03", "k_a: {value: -0.03"));
    assert!(e.contains("gyroscopes[0].gimbal.stiffness") && e.contains("stiffness must not be negative"), "{e}");
    // A stiffness in damping's unit: the help names a stiffness unit a reader writes.
    let e = err(layout("", ", stiffness: b_a", "", ""));
    assert!(e.contains("used as a rotational stiffness") && e.contains("such as `N m/rad`"), "{e}");
    // A linear spring's unit on a rotation.
    let e = err(layout("", ", stiffness: k_x", "", ""));
    assert!(e.contains("`k_x` has unit `N/m` (linear stiffness)"), "{e}");
    let e = err(layout("", ", stiffness: phi", "", ""));
    assert!(e.contains("coordinate `phi` cannot appear in a spring stiffness"), "{e}");
    let e = err(layout("", ", stiffness: phi_dot", "", ""));
    assert!(e.contains("`phi_dot` is a rate of coordinate `phi`") && !e.contains("declare it"), "{e}");
    // A negative number in the file's units: the SI value in a readable form.
    let e = err(layout("", "", ", stiffness: -1", ""));
    assert!(e.contains("stiffness must not be negative, found -1e-9 N m/rad"), "{e}");
}

#[test]
fn a_plain_number_stiffness_in_a_mm_g_file_is_warned_about() {
    let o = derive_str(&layout("", "", ", stiffness: 0.03", ""), "t.yaml", &Limits::default()).unwrap();
    let plain_number = |o: &gyrodyn_deriver::Output| -> Vec<String> {
        let w = o.derivation.model.warnings.iter().filter(|d| d.message.contains("plain number"));
        w.map(|d| format!("{}: {} / {:?}", d.path, d.message, d.help)).collect()
    };
    let w = plain_number(&o);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("gyroscopes[0].gimbal.stiffness: a plain number for a spring stiffness"), "{w:?}");
    assert!(w[0].contains("0.03 here is 3e-11 N m/rad") && w[0].contains("unit: N m/rad"), "{w:?}");
    // A number added to a parameter is read the same way.
    let o = derive_str(&layout("", "", ", stiffness: \"k_a + 0.01\"", ""), "t.yaml", &Limits::default()).unwrap();
    let w = plain_number(&o);
    assert!(
        w.len() == 1
            && w[0].contains("a plain number added in a spring stiffness")
            && w[0].contains("0.01 here is 1e-11"),
        "{w:?}"
    );
    // The same number in an SI file is what it says.
    let si = layout("", "", ", stiffness: 0.03", "")
        .replace("units: {length: mm, mass: g}\n", "")
        .replace("m: 2000", "m: 2")
        .replace("l: 100", "l: 0.1")
        .replace("[0, 0, 180]", "[0, 0, 0.18]")
        .replace("mass: 100, inertia: [1e5, 7e4, 9e4]", "mass: 0.1, inertia: [1e-4, 7e-5, 9e-5]")
        .replace("mass: 50, inertia: [2e4, 2e4, 1.4e4]", "mass: 0.05, inertia: [2e-5, 2e-5, 1.4e-5]");
    let o = derive_str(&si, "t.yaml", &Limits::default()).unwrap();
    assert!(plain_number(&o).is_empty(), "{:?}", plain_number(&o));
    assert!(
        o.derivation.model.warnings.iter().all(|d| d.message.contains("never used")),
        "{:?}",
        o.derivation.model.warnings
    );
}

/// The expert DH form takes `stiffness` on its coordinates the same way.
#[test]
fn a_dh_coordinates_spring_adds_k_q() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro_dh.yaml");
    let src = std::fs::read_to_string(path).unwrap();
    // k_alpha declared in both (unused in one), so the parameters' indices agree.
    let src = src.replace("parameters:\n", "parameters:\n  k_alpha: {value: 0.03, unit: N m/rad}\n");
    let plain = derive_str(&src, "dh.yaml", &Limits::default()).unwrap();
    let sprung_src = src.replace(
        "{name: alpha, type: revolute, damping: b_alpha}",
        "{name: alpha, type: revolute, damping: b_alpha, stiffness: k_alpha}",
    );
    assert_ne!(sprung_src, src);
    let sprung = derive_str(&sprung_src, "dh.yaml", &Limits::default()).unwrap();
    let m = &sprung.derivation.model;
    let k = Poly::var(Var::param(m.param_index("k_alpha").unwrap()));
    for i in 0..3 {
        let diff = &sprung.derivation.tau[i] - &plain.derivation.tau[i];
        let want = if i == 1 { &k * &Poly::var(Var::pos(1)) } else { Poly::zero() };
        assert_eq!(diff, want, "tau_{}", m.coords[i].name);
    }
}

/// `rest:` moves a spring's rest position: `k (q - rest)` in `tau_q` instead of `k q`, so the
/// difference from the spring at zero is the constant preload `-k rest` and nothing else; an angle
/// parameter in degrees is used in radians, a prismatic rest length in the file's length unit.
#[test]
fn a_rest_position_shifts_the_spring_torque_by_minus_k_rest() {
    let extra = "  a_0: {value: 10, unit: deg}\n  x_0: 5\n  phi_0: {value: -0.05, unit: rad}\n";
    let with = |x: &str, phi: &str, a: &str| layout(x, phi, a, "").replace("  b_a:", &format!("{extra}  b_a:"));
    let at_zero =
        derive_str(&with(", stiffness: k_x", ", stiffness: k_phi", ", stiffness: k_a"), "t.yaml", &Limits::default())
            .unwrap();
    let src = with(", stiffness: k_x, rest: x_0", ", stiffness: k_phi, rest: phi_0", ", stiffness: k_a, rest: 2*a_0");
    let moved = derive_str(&src, "t.yaml", &Limits::default()).unwrap();
    let m = &moved.derivation.model;
    let unused: Vec<_> = m.warnings.iter().filter(|d| !d.message.contains("never used")).collect();
    assert!(unused.is_empty(), "{unused:?}");
    let p = |name: &str| Poly::var(Var::param(m.param_index(name).unwrap()));
    let want = [
        -&(&p("k_x") * &p("x_0")),
        -&(&p("k_phi") * &p("phi_0")),
        -&(&p("k_a") * &p("a_0")).scale(&gyrodyn_deriver::Q::int(2)),
        Poly::zero(),
    ];
    for (i, w) in want.iter().enumerate() {
        let diff = &moved.derivation.tau[i] - &at_zero.derivation.tau[i];
        assert_eq!(diff, *w, "tau_{} changed by {diff:?}", m.coords[i].name);
    }
    // The values the preloads are computed from, in SI: 5 mm, -0.05 rad, 10 degrees in radians.
    let value = |name: &str| m.params[m.param_index(name).unwrap()].value;
    assert_eq!(value("x_0"), 0.005);
    assert_eq!(value("phi_0"), -0.05);
    assert!((value("a_0") - 10f64.to_radians()).abs() < 1e-15);
    assert!(m.params[m.param_index("a_0").unwrap()].angle);
    // At the rest positions the springs store nothing.
    let at_rest = |v: gyrodyn_deriver::poly::Var| match v.kind() {
        gyrodyn_deriver::poly::VarKind::Pos => [0.005, -0.05, 20f64.to_radians(), 0.0][v.index()],
        _ => gyrodyn_deriver::eval::constant_value(&m.params.iter().map(|p| p.value).collect::<Vec<_>>(), v),
    };
    let stored = moved.derivation.elastic.eval(&at_rest);
    assert!(stored.abs() < 1e-15, "{stored}");
    // An exact number of radians in a file whose angles are radians (the default) is taken as it
    // is; beyond a full turn it is warned about (degrees typed into a rad file).
    let o = derive_str(&with("", "", ", stiffness: k_a, rest: 0.25"), "t.yaml", &Limits::default()).unwrap();
    let m = &o.derivation.model;
    assert_eq!(m.coords[2].rest, Some(Poly::constant(gyrodyn_deriver::Q::new(1, 4).unwrap())));
    assert!(!m.warnings.iter().any(|d| d.path.ends_with(".rest")), "{:?}", m.warnings);
    let o = derive_str(&with("", "", ", stiffness: k_a, rest: 10"), "t.yaml", &Limits::default()).unwrap();
    let w: Vec<_> = o.derivation.model.warnings.iter().filter(|d| d.path == "gyroscopes[0].gimbal.rest").collect();
    assert!(w.len() == 1 && w[0].message.contains("a rest angle with 10 rad in it goes beyond a full turn"), "{w:?}");
    // So is a number added to a name; a rest for a spring of zero stiffness changes nothing.
    let o = derive_str(&with("", "", ", stiffness: k_a, rest: a_0 + 7"), "t.yaml", &Limits::default()).unwrap();
    assert!(o.derivation.model.warnings.iter().any(|d| d.message.contains("with 7 rad in it")));
    let o = derive_str(&with("", "", ", stiffness: 0, rest: a_0"), "t.yaml", &Limits::default()).unwrap();
    assert!(
        o.derivation
            .model
            .warnings
            .iter()
            .any(|d| d.path == "gyroscopes[0].gimbal.rest" && d.message.contains("zero stiffness changes nothing"))
    );
}

#[test]
fn a_rest_position_is_refused_without_a_spring_or_in_the_wrong_kind() {
    let err = |src: String| -> String {
        match derive_str(&src, "t.yaml", &Limits::default()) {
            Ok(_) => panic!("accepted:\n{src}"),
            Err(e) => e.to_string(),
        }
    };
    let with = |a: &str| {
        layout("", "", a, "")
            .replace("  b_a:", "  a_0: {value: 10, unit: deg}\n  b_a:")
            .replace("units: {length: mm, mass: g}", "units: {length: mm, mass: g, angle: deg}")
    };
    let e = err(with(", rest: a_0"));
    assert!(e.contains("gyroscopes[0].gimbal.rest") && e.contains("the joint has no spring (`stiffness`)"), "{e}");
    // Degrees are not an exact number of radians: a named parameter keeps the equations exact.
    let e = err(with(", stiffness: k_a, rest: 10"));
    assert!(e.contains("10 degrees is not an exact number of radians") && e.contains("unit: deg"), "{e}");
    let e = err(with(", stiffness: k_a, rest: pi/4"));
    assert!(e.contains("0.25 pi is not an exact number of radians"), "{e}");
    let e = err(with(", stiffness: k_a, rest: 1e308"));
    assert!(e.contains("1e308 degrees is not") && e.len() < 600, "{e}");
    // A length is not an angle, nor an angle a length.
    let e = err(with(", stiffness: k_a, rest: l"));
    assert!(e.contains("`l`") && e.contains("angle"), "{e}");
    let e =
        err(layout(", stiffness: k_x, rest: a_0", "", "", "")
            .replace("  b_a:", "  a_0: {value: 10, unit: deg}\n  b_a:"));
    assert!(e.contains("`a_0`"), "{e}");
    // A coordinate cannot be a rest position.
    let e = err(with(", stiffness: k_a, rest: phi"));
    assert!(e.contains("coordinate `phi` cannot appear in a spring's rest angle"), "{e}");
    // A spin joint has no spring, so no rest.
    let e = err(layout("", "", "", ", rest: 1"));
    assert!(e.contains("gyroscopes[0].spin.rest") && e.contains("unknown key `rest`"), "{e}");
}
