//! `gravity.rotation`: gravity's direction turned by named angles (a reclined subject). Checked
//! two ways: at the angle whose sine and cosine are the rational 5/13 and 12/13 it gives the same
//! torques as the exact direction `[5/13, 0, -12/13]` at every random state; and with a tilted
//! gyroscope on a pitching and rolling head it agrees with the Newton–Euler oracle.

use gyrodyn_deriver::eval::Evaluator;
use gyrodyn_deriver::{Limits, derive_str};
use gyrodyn_tests::oracle;
use gyrodyn_tests::random::{Rng, random_state};

const LAYOUT: &str = "
gravity: {magnitude: g GRAVITY}
parameters:
  g: 9.81
  m: 2
  l: 0.1
  I: 0.01
  recline: {value: RECLINE, unit: rad}
  tilt: {value: 20, unit: deg}
head:
  dofs: [{coordinate: theta, motion: pitch}, {coordinate: phi, motion: roll}]
  mass: m
  com: [0.01, 0.02, l]
  inertia: [I, 0.012, 0.008]
gyroscopes:
  - mount: {position: [0.02, 0, 0.18], rotation: [{axis: x, angle: tilt}]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: 0.11, com: [0.005, 0, 0.01], inertia: [1.4e-4, 7e-5, 9e-5]}
    wheel: {mass: 0.055, com: [0, 0, 0.017], inertia: [2e-5, 2e-5, 1.4e-5]}
";

fn layout(gravity: &str, recline: f64) -> String {
    LAYOUT.replace(" GRAVITY", gravity).replace("RECLINE", &format!("{recline:e}"))
}

#[test]
fn a_rotated_gravity_equals_the_exact_direction_at_the_same_angle() {
    // Turning -z about y by r gives [-sin r, 0, -cos r]: [5/13, 0, -12/13] is r = -asin(5/13).
    let r = -(5.0f64 / 13.0).asin();
    let rotated = derive_str(&layout(", rotation: [{axis: y, angle: recline}]", r), "r.yaml", &Limits::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let exact = derive_str(&layout(", direction: [5/13, 0, -12/13]", r), "e.yaml", &Limits::default()).unwrap();
    let (mr, me) = (&rotated.derivation.model, &exact.derivation.model);
    // The angle enters exactly, as sin/cos of the parameter.
    let text = gyrodyn_deriver::report::equations_text(
        &rotated.derivation,
        &rotated.equations,
        gyrodyn_deriver::print::Style::Text,
    );
    assert!(text.contains("sin(recline)") && text.contains("cos(recline)"), "{text}");
    let er = Evaluator::new(mr, &rotated.derivation.tau, &mr.param_values());
    let ee = Evaluator::new(me, &exact.derivation.tau, &me.param_values());
    let mut rng = Rng::new(0x6A5_0001);
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let s = random_state(mr, &mut rng);
        let (a, b) = (er.eval(&s).unwrap(), ee.eval(&s).unwrap());
        let scale = b.iter().map(|x| x.abs()).fold(1e-9, f64::max);
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    assert!(worst < 1e-12, "rotated gravity against the exact direction: {worst:e}");
    // Rotating by nothing changes nothing; a quarter turn about x sends gravity along +y (the
    // rotation is applied, not silently dropped).
    let none = derive_str(&layout(", rotation: []", r), "n.yaml", &Limits::default()).unwrap();
    let plain = derive_str(&layout("", r), "p.yaml", &Limits::default()).unwrap();
    assert_eq!(none.derivation.tau, plain.derivation.tau);
    let quarter =
        derive_str(&layout(", rotation: [{axis: x, angle: 90deg}]", r), "q.yaml", &Limits::default()).unwrap();
    let gy = &quarter.derivation.model.gravity;
    let g = gyrodyn_deriver::poly::Poly::var(gyrodyn_deriver::poly::Var::param(0));
    assert!(gy[0].is_zero() && gy[1] == g && gy[2].is_zero(), "{gy:?}");
}

#[test]
fn a_rotated_gravity_agrees_with_the_oracle() {
    for r in [0.3f64, -1.1, 2.0] {
        let out = derive_str(
            &layout(", rotation: [{axis: y, angle: recline}, {axis: x, angle: tilt}]", r),
            "r.yaml",
            &Limits::default(),
        )
        .unwrap();
        let m = &out.derivation.model;
        let p = m.param_values();
        let ev = Evaluator::new(m, &out.derivation.tau, &p);
        let mut rng = Rng::new(0x6A5_0002);
        let mut worst = 0.0f64;
        for _ in 0..500 {
            let s = random_state(m, &mut rng);
            let got = ev.eval(&s).unwrap();
            let want = oracle::inverse_dynamics(m, &p, &s.q, &s.qd, &s.qdd).unwrap();
            let scale = want.iter().map(|x| x.abs()).fold(1e-9, f64::max);
            for (x, y) in got.iter().zip(&want) {
                worst = worst.max((x - y).abs() / scale);
            }
        }
        assert!(worst < 1e-9, "recline {r}: {worst:e}");
    }
}
