//! `--control C=EXPR` on `replay --free` and `size`: a free coordinate driven by a feedback law.
//! Checked three independent ways: a law equal to a spring and a damper gives the passive
//! spring-damper gimbal's motion; the Newton–Euler oracle at the written states needs exactly the
//! law's torque on the controlled joint (and the written torque on the others); and a saturated
//! law, a law pushing into a stop, and the size table's control columns against their
//! definitions. Bad laws are refused naming the flag and its argument.

mod common;

use common::*;
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::oracle;

const SPEC: &str = "specs/passive_gimbal.yaml";

/// A motion file `name` in `dir` of a still head (phi at 0) for 2 s at 500 Hz.
fn still_head(dir: &Scratch, name: &str) -> String {
    let mut still = String::from("time,phi,phi_dot,phi_ddot\n");
    for i in 0..=1000 {
        still += &format!("{:.3},0,0,0\n", i as f64 * 0.002);
    }
    s(&dir.file(name, &still))
}

/// `replay SPEC --motion M --derivatives none --free alpha --with-states EXTRA`, parsed.
fn replay(motion: &str, extra: &[&str]) -> (Csv, String) {
    let mut args =
        vec!["replay", SPEC, "--motion", motion, "--derivatives", "none", "--free", "alpha", "--with-states"];
    args.extend(extra);
    let o = gyrodyn(&args);
    assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    (Csv::parse(&stdout(&o)), stderr(&o))
}

#[test]
fn a_law_equal_to_a_spring_and_damper_moves_the_gimbal_as_they_do() {
    let dir = tmpdir("control", "a_law_equal_to_a_spring_and_damper_moves_the_gimbal_as_they_do");
    let motion = s(&dir.file("roll-spring.csv", head_roll_text(0.3, 1001, false)));
    let (passive, _) = replay(&motion, &[]);
    let zero = s(&dir.file("zero.yaml", "parameters: {k_alpha: 0, b_alpha: 0}\n"));
    // The spec's own spring and damper, as a law of its parameters (k_alpha = 0.03, b_alpha = 0.002
    // from the spec, not the params file's zeros, so the law is written with numbers).
    let law = "alpha=-0.03*alpha - 0.002*alpha_dot";
    let (driven, err) = replay(&motion, &["--params", &zero, "--control", law]);
    assert!(err.contains("`alpha` is driven by `-0.03*alpha - 0.002*alpha_dot`"), "{err}");
    let (a0, a1) = (passive.col("alpha"), driven.col("alpha"));
    let swing = a0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(swing > 0.3, "{swing}");
    for (i, (x, y)) in a0.iter().zip(&a1).enumerate() {
        assert!((x - y).abs() < 1e-12, "sample {i}: {x} against {y}");
    }
    // Its torque column is the law's (the passive one's is zero); the head's is unchanged.
    let (al, ad, tau) = (driven.col("alpha"), driven.col("alpha_dot"), driven.col("tau_alpha"));
    for i in 0..tau.len() {
        assert!((tau[i] - (-0.03 * al[i] - 0.002 * ad[i])).abs() < 1e-15, "sample {i}: {}", tau[i]);
        assert!(passive.col("tau_alpha")[i].abs() < 1e-15);
    }
    let (p0, p1) = (passive.col("tau_phi"), driven.col("tau_phi"));
    assert!(p0.iter().zip(&p1).all(|(x, y)| (x - y).abs() < 1e-12 * x.abs().max(1e-3)));
}

#[test]
fn the_oracle_needs_exactly_the_laws_torque_at_the_written_states() {
    let dir = tmpdir("control", "the_oracle_needs_exactly_the_laws_torque_at_the_written_states");
    let motion = s(&dir.file("roll-oracle.csv", head_roll_text(0.3, 1001, false)));
    // A law of the head's rate and the spec's parameters: feedforward of phi_dot against the
    // gyroscopic torque, a PD on the cage; then the same saturated at 2 mN m.
    let law = "alpha=-0.5*I_Wzz*gamma_dot*phi_dot - 0.05*alpha - 0.004*alpha_dot";
    let out = derive_file(&root().join(SPEC), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let params = m.param_values();
    let v = |n: &str| params[m.param_index(n).unwrap()];
    for limit in [None, Some(0.002)] {
        let lim = limit.map(|l| format!("alpha={l}"));
        let mut extra = vec!["--control", law];
        if let Some(l) = &lim {
            extra.extend(["--control-limit", l.as_str()]);
        }
        let (csv, err) = replay(&motion, &extra);
        assert!(!err.contains("warning"), "{err}");
        let names = ["phi", "alpha", "gamma"];
        let mut saturated = 0;
        for i in (0..csv.rows.len()).step_by(10) {
            let (q, qd, qdd) = (csv.pick(i, &names, ""), csv.pick(i, &names, "_dot"), csv.pick(i, &names, "_ddot"));
            let want = oracle::inverse_dynamics(m, &params, &q, &qd, &qdd).unwrap();
            let raw = -0.5 * v("I_Wzz") * qd[2] * qd[0] - 0.05 * q[1] - 0.004 * qd[1];
            let applied = limit.map_or(raw, |l| raw.clamp(-l, l));
            saturated += (applied != raw) as usize;
            let scale = want.iter().fold(1e-3f64, |s, x| s.max(x.abs()));
            assert!((want[1] - applied).abs() < 1e-9 * scale, "{limit:?} at {i}: oracle {} law {applied}", want[1]);
            for (k, n) in names.iter().enumerate() {
                let got = csv.rows[i][csv.index(&format!("tau_{n}"))];
                assert!((want[k] - got).abs() < 1e-9 * scale, "{limit:?} {n} at {i}: {} vs {got}", want[k]);
            }
        }
        assert_eq!(saturated > 0, limit.is_some(), "{limit:?}: {saturated} saturated samples");
    }
}

#[test]
fn a_law_pushing_into_a_stop_is_held_there_and_the_load_is_the_stops() {
    let dir = tmpdir("control", "a_law_pushing_into_a_stop_is_held_there_and_the_load_is_the_stops");
    // The head still and the cage's spring and damper off: a constant 5 mN m pushes the cage to
    // its +30 degree stop, where it stays; the joint's torque is then the law's plus the stop's
    // (which is all of it: -5 mN m).
    let motion = still_head(&dir, "still.csv");
    let zero = s(&dir.file("zero-stop.yaml", "parameters: {k_alpha: 0, b_alpha: 0}\n"));
    let (csv, err) = replay(&motion, &["--params", &zero, "--stops", "--control", "alpha=0.005"]);
    assert!(err.contains("while held, `tau_alpha` is the stop's load plus its law's torque"), "{err}");
    assert!(err.contains("load up to 5.0000e-3 N m"), "{err}");
    let (alpha, tau) = (csv.col("alpha"), csv.col("tau_alpha"));
    assert!((alpha[alpha.len() - 1] - 30f64.to_radians()).abs() < 1e-12);
    assert!(tau[tau.len() - 1].abs() < 1e-12, "law + stop = the torque at rest: {}", tau[tau.len() - 1]);
    // size reports the stop's load, not the joint's torque, and the law's rms and power.
    let o = gyrodyn(&[
        "size",
        SPEC,
        "--motion",
        &motion,
        "--derivatives",
        "none",
        "--free",
        "alpha",
        "--stops",
        "--params",
        &zero,
        "--control",
        "alpha=0.005",
        "--from",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = Csv::parse(&stdout(&o));
    assert!((t.col("largest_stop_load_alpha")[0] - 0.005).abs() < 1e-12, "{}", stdout(&o));
    assert!((t.col("control_rms_alpha")[0] - 0.005).abs() < 1e-15, "{}", stdout(&o));
    assert_eq!(t.col("control_power_alpha")[0], 0.0, "held still: no power");
}

#[test]
fn sizes_control_columns_follow_their_definitions() {
    let dir = tmpdir("control", "sizes_control_columns_follow_their_definitions");
    let motion = s(&dir.file("roll-size.csv", head_roll_text(0.3, 2001, false)));
    let args = ["--derivatives", "none", "--free", "alpha", "--from", "2"];
    let law = "alpha=-b_alpha*alpha_dot*10";
    // A damping law swept through the damper parameter it is written with: each design's law
    // sees its own value.
    let o = gyrodyn(
        &[&["size", SPEC, "--motion", &motion][..], &args, &["--control", law, "--sweep", "b_alpha=0.001,0.002"]]
            .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let t = Csv::parse(&stdout(&o));
    for (row, b) in [0.001, 0.002].iter().enumerate() {
        let set = format!("b_alpha={b}");
        let (csv, _) = replay(
            &motion,
            &[
                "--control",
                law,
                "--params",
                &s(&dir.file("b.yaml", format!("parameters: {{{}}}\n", set.replace('=', ": ")))),
            ],
        );
        let window: Vec<usize> = (0..csv.rows.len()).filter(|&i| csv.rows[i][0] >= 2.0 - 1e-9).collect();
        let (tau, ad) = (csv.col("tau_alpha"), csv.col("alpha_dot"));
        let rms = (window.iter().map(|&i| tau[i] * tau[i]).sum::<f64>() / window.len() as f64).sqrt();
        let power = window.iter().map(|&i| tau[i] * ad[i]).sum::<f64>() / window.len() as f64;
        assert!((t.col("control_rms_alpha")[row] / rms - 1.0).abs() < 1e-12, "{b}: {rms}\n{}", stdout(&o));
        assert!((t.col("control_power_alpha")[row] / power - 1.0).abs() < 1e-12, "{b}: {power}");
        // A damper only takes power.
        assert!(
            power < 0.0
                && (power + 10.0 * b * window.iter().map(|&i| ad[i] * ad[i]).sum::<f64>() / window.len() as f64).abs()
                    < 1e-15
        );
    }
    // Without a law the columns are not there.
    let o = gyrodyn(&[&["size", SPEC, "--motion", &motion][..], &args].concat());
    assert!(!stdout(&o).contains("control_"), "{}", stdout(&o));
}

#[test]
fn bad_laws_are_refused_naming_the_flag() {
    let dir = tmpdir("control", "bad_laws_are_refused_naming_the_flag");
    let motion = s(&dir.file("roll-bad.csv", head_roll_text(0.3, 101, false)));
    let base = ["replay", SPEC, "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
    for (extra, want) in [
        (&["--control", "phi=0.1"][..], "error: --control `phi=0.1`: `phi` is not --free"),
        (&["--control", "beta=0.1"], "`beta` is not a coordinate of the spec (its coordinates: phi, alpha, gamma)"),
        (&["--control", "alpha"], "error: --control `alpha`: expected C=EXPR"),
        (&["--control", "alpha="], "expected C=EXPR"),
        (
            &["--control", "alpha=-k_alph*alpha"],
            "unknown name `k_alph`: not a coordinate, a coordinate's `_dot`, a parameter of the spec or a --gain (did you mean `k_alpha`?)",
        ),
        (&["--control", "alpha=-0.1*alpha_ddot"], "`alpha_ddot` is an acceleration"),
        (&["--control", "alpha=0.1*(alpha"], "error: --control `alpha=0.1*(alpha`:"),
        (&["--control", "alpha=0.1", "--control", "alpha=0.2"], "`alpha` has a law already"),
        (&["--control-limit", "alpha=0.1"], "`alpha` has no --control law to limit"),
        (&["--control", "alpha=0.1", "--control-limit", "alpha=0"], "the limit is a largest |torque|, so positive"),
        (&["--control", "alpha=0.1", "--control-limit", "alpha=x"], "`x` is not a number"),
        (&["--control", "alpha=0.1", "--control-limit", "alpha=0.1", "--control-limit", "alpha=0.2"], "limited twice"),
        (&["--control", "alpha=0.1", "--control-limit", "alpha="], "expected C=TAU"),
        (&["--control", "alpha=pi*alpha"], "`pi` is not allowed in a law: write its value"),
        (&["--control", "alpha=1e400*alpha"], "beyond the range of a 64-bit float"),
        (&["--control", "alpha=0.1*t"], "`t`: a law is of the state (positions and rates), not of time"),
        (&["--control", "alpha=1e-400*alpha"], "below the smallest 64-bit float"),
        (&["--start", "phi=0.1"], "`phi` is not --free; a start is a free coordinate's"),
        // (A start beyond the divergence bound had been reported as a run-away, "a negative
        // stiffness": helper-49.)
        (&["--start", "alpha=0,2e5"], "the free `alpha` starts at 2.000e5 per second (--start), beyond the 1e5 rad/s"),
        // With stops too: a stop had caught a start of 1e300 rad/s at once, and the run had
        // gone on with torques of 1e298 N m (helper-61).
        (
            &["--start", "alpha=0,1e300", "--stops"],
            "the free `alpha` starts at 1.000e300 per second (--start), beyond the 1e5 rad/s",
        ),
        // Rates beyond 64-bit floats are named as such (had been "steps under 0.0e0 s", or a
        // hint at stops and laws from the implicit step: helper-61).
        (
            &["--params", &s(&dir.file("free-huge-damping.yaml", "groups: {b_alpha: 1.7e308}\n"))],
            "the free dynamics' rates are not finite here (damping or stiffness over inertia beyond 64-bit floats)",
        ),
        (&["--gain", "K=1"], "error: --gain `K=1`: no --control law uses it (there is no --control law)"),
        (&["--gain", "K=1", "--control", "alpha=0.1*alpha"], "error: --gain `K=1`: no --control law uses it"),
        (&["--gain", "a3=1", "--control", "alpha=a3*alpha"], "`a3` is a constant group of the equations"),
        (&["--gain", "K", "--control", "alpha=K*alpha"], "error: --gain `K`: expected NAME=V"),
        (&["--gain", "K=x", "--control", "alpha=K*alpha"], "`x` is not a number"),
        (&["--gain", "k_alpha=1", "--control", "alpha=k_alpha*alpha"], "`k_alpha` is a parameter of the spec already"),
        (&["--gain", "alpha_dot=1", "--control", "alpha=0.1*alpha"], "`alpha_dot` is coordinate `alpha`'s"),
        (&["--gain", "2K=1", "--control", "alpha=0.1*alpha"], "a gain's name is a letter or `_`"),
        (&["--gain", "t=1", "--control", "alpha=0.1*alpha"], "`t` is reserved"),
        (&["--gain", "K=1", "--gain", "K=2", "--control", "alpha=K*alpha"], "`K` is given twice"),
    ] {
        let o = gyrodyn(&[&base[..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{extra:?}");
    }
    // A law without --free: nothing to drive (size too, before it reads the motion's columns).
    for cmd in ["replay", "size"] {
        let o = gyrodyn(&[cmd, SPEC, "--motion", &motion, "--derivatives", "none", "--control", "alpha=0.1"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("`alpha` is not --free"), "{cmd}: {}", stderr(&o));
    }
    // A law that feeds energy in: the divergence names it.
    let o = gyrodyn(
        &[
            &base[..],
            &["--params", &s(&dir.file("free-bad.yaml", "parameters: {k_alpha: 0}\n")), "--control", "alpha=1*alpha"],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("its --control law drives it away"), "{}", stderr(&o));
}

/// The step is sized for every free coordinate, a held one as if released, and for a law's
/// unsaturated gain: a stiff law (0.5 N m s/rad on the 8.8e-5 kg m^2 cage, 5,700 per second)
/// released from a stop within a sampling interval is integrated at its own rate, so the same
/// roll sampled at 500 Hz and at 20 kHz gives the same motion (it had been 1 ms steps, h r = 5.7:
/// a wrong rate and torque at every release sample).
#[test]
fn a_stiff_law_released_from_a_stop_is_integrated_at_its_own_rate() {
    let dir = tmpdir("control", "a_stiff_law_released_from_a_stop_is_integrated_at_its_own_rate");
    let run = |rate: &str| -> Csv {
        let sine = gyrodyn(&["sine", "--sine", "phi=0.6,0.5", "--duration", "2", "--rate", rate]);
        let motion = s(&dir.file(&format!("stiff-{rate}.csv"), stdout(&sine)));
        let args =
            ["replay", "specs/single_gyro.yaml", "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
        let o = gyrodyn(
            &[&args[..], &["--stops", "--with-states", "--control", "alpha=-0.5*alpha_dot+0.5*phi_dot"]].concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("reaches its stops"), "{}", stderr(&o));
        Csv::parse(&stdout(&o))
    };
    let (coarse, fine) = (run("500"), run("20000"));
    let (ca, ct, fa, ft) = (coarse.col("alpha"), coarse.col("tau_alpha"), fine.col("alpha"), fine.col("tau_alpha"));
    for i in 0..ca.len() {
        assert!((ca[i] - fa[40 * i]).abs() < 1e-9, "sample {i}: {} against {}", ca[i], fa[40 * i]);
        assert!((ct[i] - ft[40 * i]).abs() < 1e-9, "sample {i}: tau {} against {}", ct[i], ft[40 * i]);
    }
}

/// `--start C=Q[,QD]`: a free coordinate starts where it is told instead of at rest at 0. With the
/// head still the cage of passive_gimbal is a damped oscillator, `a5 alpha'' + b alpha' + k alpha
/// = 0`, whose solution from any start is known in closed form: the run follows it to 1e-9 rad.
/// Started at its spring's rest angle it stays there exactly.
#[test]
fn a_free_coordinate_starts_where_start_says() {
    let dir = tmpdir("control", "a_free_coordinate_starts_where_start_says");
    let motion = still_head(&dir, "start-still.csv");
    let out = derive_file(&root().join(SPEC), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (a5, b, k) = (v("I_Gyy") + v("I_Wxx"), v("b_alpha"), v("k_alpha"));
    let (w0, zeta) = ((k / a5).sqrt(), b / (2.0 * (k * a5).sqrt()));
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    for (q0, qd0) in [(0.2, None), (-0.1, Some(0.5))] {
        let arg = match qd0 {
            Some(r) => format!("alpha={q0},{r}"),
            None => format!("alpha={q0}"),
        };
        let (csv, err) = replay(&motion, &["--start", &arg]);
        assert!(err.contains(&format!("integrated from {q0} rad at {} rad/s (--start)", qd0.unwrap_or(0.0))), "{err}");
        let v0 = qd0.unwrap_or(0.0);
        // alpha(t) = e^(-zeta w0 t) (A cos(wd t) + B sin(wd t)), A = q0, B = (v0 + zeta w0 q0) / wd.
        let (ca, cb) = (q0, (v0 + zeta * w0 * q0) / wd);
        let (t, a, ad) = (csv.col("time"), csv.col("alpha"), csv.col("alpha_dot"));
        for i in 0..t.len() {
            let e = (-zeta * w0 * t[i]).exp();
            let (c, sn) = ((wd * t[i]).cos(), (wd * t[i]).sin());
            let want = e * (ca * c + cb * sn);
            let want_d = e * ((cb * wd - zeta * w0 * ca) * c - (ca * wd + zeta * w0 * cb) * sn);
            assert!((a[i] - want).abs() < 1e-9, "{arg} at {}: {} against {want}", t[i], a[i]);
            assert!((ad[i] - want_d).abs() < 1e-7, "{arg} at {}: rate {} against {want_d}", t[i], ad[i]);
        }
    }
    // At its spring's rest angle, at rest: nothing moves.
    let rest = s(&dir.file("start-rest.yaml", "parameters: {alpha_0: 0.25}\n"));
    let (csv, _) = replay(&motion, &["--params", &rest, "--start", "alpha=0.25"]);
    assert!(csv.col("alpha").iter().all(|a| (a - 0.25).abs() < 1e-15), "{:?}", &csv.col("alpha")[..5]);
    // Started at rest on its stop and pushed onto it (its spring at rest beyond it): held from the
    // start, not a contact.
    let beyond = s(&dir.file("start-beyond.yaml", "parameters: {alpha_0: 1}\n"));
    let stop = 30f64.to_radians().to_string();
    let (csv, err) = replay(&motion, &["--params", &beyond, "--stops", "--start", &format!("alpha={stop}")]);
    assert!(csv.col("alpha").iter().all(|a| *a == 30f64.to_radians()), "held at the stop throughout");
    assert!(
        !err.contains("reaches its stops") && err.contains("starts on a stop") && err.contains("held there 2.000 s"),
        "{err}"
    );
    // Refused: twice, not free, malformed, outside the stops.
    let base = ["replay", SPEC, "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
    for (extra, want) in [
        (&["--start", "alpha=0.1", "--start", "alpha=0.2"][..], "`alpha` starts twice"),
        (&["--start", "phi=0.1"], "`phi` is not --free"),
        (&["--start", "alpha=0.1,2,3"], "expected C=Q or C=Q,QD"),
        (&["--start", "alpha"], "expected C=Q or C=Q,QD"),
        (&["--start", "alpha=x"], "`x` is not a number"),
        (&["--stops", "--start", "alpha=1"], "starts at 1 (--start), outside its limits"),
    ] {
        let o = gyrodyn(&[&base[..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
    }
}

/// `--gain` names a law's gain: the law with the gain is the law with its value written in
/// (replay), and `size` sweeps it as it sweeps a parameter (`--sweep` and `--design`), each row the
/// run with that value.
#[test]
fn a_gain_is_its_value_in_the_law_and_size_sweeps_it() {
    let dir = tmpdir("control", "a_gain_is_its_value_in_the_law_and_size_sweeps_it");
    let motion = s(&dir.file("roll-gain.csv", head_roll_text(0.3, 1001, false)));
    let zero = s(&dir.file("zero-gain.yaml", "parameters: {k_alpha: 0, b_alpha: 0}\n"));
    let (numbers, _) = replay(&motion, &["--params", &zero, "--control", "alpha=-0.03*alpha - 0.002*alpha_dot"]);
    let (gains, err) = replay(
        &motion,
        &["--params", &zero, "--gain", "K=0.03", "--gain", "B=0.002", "--control", "alpha=-K*alpha - B*alpha_dot"],
    );
    assert!(err.contains("note: --gain: K = 0.03, B = 0.002 (SI)"), "{err}");
    for (x, y) in numbers.col("alpha").iter().zip(gains.col("alpha")) {
        assert!((x - y).abs() < 1e-12, "{x} against {y}");
    }
    let base = ["size", SPEC, "--motion", &motion, "--derivatives", "none", "--free", "alpha", "--params", &zero];
    let law = ["--gain", "K=0.03", "--control", "alpha=-K*alpha - 0.002*alpha_dot"];
    let o = gyrodyn(&[&base[..], &law, &["--sweep", "K=0.01,0.1", "--design", "K=0.05"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let swept = Csv::parse(&stdout(&o));
    assert_eq!(swept.col("K"), vec![0.01, 0.1, 0.05]);
    for (r, k) in [0.01, 0.1, 0.05].iter().enumerate() {
        let one = gyrodyn(&[&base[..], &["--control", &format!("alpha=-{k}*alpha - 0.002*alpha_dot")]].concat());
        let one = Csv::parse(&stdout(&one));
        for (j, name) in one.head.iter().enumerate() {
            let (x, y) = (one.rows[0][j], swept.rows[r][swept.index(name)]);
            assert!(x == y || (x - y).abs() <= 1e-12 * x.abs(), "K={k}, {name}: {x} against {y}");
        }
    }
    let md = gyrodyn(&[&base[..], &law, &["--sweep", "K=0.01", "--format", "markdown"]].concat());
    assert!(stdout(&md).starts_with("| K (SI) | alpha: peak (deg) |"), "{}", stdout(&md));
}
