//! `gyrodyn size`: what the spinning wheel adds to the head's torque, design by design, against
//! the textbook gyroscopic torque and the linear theory of a passive cage (both computed here from
//! the spec's values, not from gyrodyn's equations); the grid's order and output formats; and
//! clear errors that write nothing.

mod common;
use common::*;
use gyrodyn_deriver::{Limits, derive_file};
use std::f64::consts::PI;

/// A spec's parameter value (SI) and a coordinate's nominal rate.
fn spec_value(spec: &str, name: &str) -> f64 {
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    m.coords
        .iter()
        .find(|c| format!("{}_dot", c.name) == name)
        .and_then(|c| c.nominal_rate)
        .unwrap_or_else(|| m.params[m.param_index(name).unwrap()].value)
}

/// `gyrodyn size ARGS`, its CSV parsed; fails the test on a non-zero exit.
fn size(args: &[&str]) -> (Csv, String) {
    let o = gyrodyn(&[&["size"], args].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    (Csv::parse(&stdout(&o)), stderr(&o))
}

/// A motion file: `phi = B sin(pi t)` and, if `alpha_amp` is given, `alpha = A sin(pi t)`, with
/// their derivatives, 4 s at 500 Hz.
fn head_and_cage(dir: &std::path::Path, b: f64, alpha_amp: Option<f64>) -> String {
    let mut csv = String::from("time,phi,phi_dot,phi_ddot");
    if alpha_amp.is_some() {
        csv += ",alpha,alpha_dot,alpha_ddot";
    }
    csv.push('\n');
    for i in 0..2001 {
        let t = i as f64 * 0.002;
        let (p, pd, pdd) = head_roll(b, t);
        csv += &format!("{t:.3},{p:.15e},{pd:.15e},{pdd:.15e}");
        if let Some(a) = alpha_amp {
            let (q, qd, qdd) = head_roll(a, t);
            csv += &format!(",{q:.15e},{qd:.15e},{qdd:.15e}");
        }
        csv.push('\n');
    }
    let path = dir.join(format!("motion-{b}-{alpha_amp:?}.csv"));
    std::fs::write(&path, csv).unwrap();
    s(&path)
}

/// A prescribed cage precessing at `alpha_dot` under a wheel of spin momentum `H` turns the head
/// with the gyroscopic torque `H cos(alpha) alpha_dot` (single_gyro's axes), whatever the head does.
/// With the cage in phase with the head (`alpha = (A / B) phi`) that torque is a damping of about
/// `H A / B`, falling short by the cosine of the cage's swing; the cage's motor meets the
/// reaction `-H cos(alpha) phi_dot`.
#[test]
fn size_reports_the_textbook_gyroscopic_torque_of_a_prescribed_cage() {
    let dir = tmpdir("size", "prescribed");
    let (b, a) = (0.3, 0.2);
    let motion = head_and_cage(&dir, b, Some(a));
    let (out, _) = size(&["specs/single_gyro.yaml", "--motion", &motion, "--derivatives", "none"]);
    // Both prescribed coordinates that move are analysed: the head, and the driven cage (what
    // its motor must supply).
    let cols = ["torque_rms", "gyro_rms", "damping", "inertia", "unexplained", "power"];
    let expected: Vec<String> = ["phi", "alpha"].iter().flat_map(|c| cols.map(|k| format!("{k}_{c}"))).collect();
    assert_eq!(out.head, expected);
    let h = spec_value("specs/single_gyro.yaml", "I_Wzz") * spec_value("specs/single_gyro.yaml", "gamma_dot");
    let g: Vec<f64> = (0..2001)
        .map(|i| {
            let (q, qd, _) = head_roll(a, i as f64 * 0.002);
            h * q.cos() * qd
        })
        .collect();
    let rms = (g.iter().map(|x| x * x).sum::<f64>() / g.len() as f64).sqrt();
    let row = &out.rows[0];
    assert!((row[out.index("gyro_rms_phi")] / rms - 1.0).abs() < 1e-9, "{} against {rms}", row[1]);
    // The mean power: <H cos(alpha) alpha_dot phi_dot> over whole periods.
    let power: f64 = (0..2001).map(|i| head_roll(b, i as f64 * 0.002).1 * g[i]).sum::<f64>() / g.len() as f64;
    assert!((row[out.index("power_phi")] / power - 1.0).abs() < 1e-9);
    let c = row[out.index("damping_phi")];
    assert!(c < h * a / b && c > 0.98 * h * a / b, "damping {c} against H A / B = {}", h * a / b);
    // cos(alpha) makes the torque's shape differ a little from phi_dot's: a small unexplained share.
    let u = row[out.index("unexplained_phi")];
    assert!(u > 0.0 && u < 1e-3, "{u}");
    // The cage's motor meets the reaction, -H cos(alpha) phi_dot: the same rms as a head swing
    // of B at the cage's A.
    let reaction: Vec<f64> = (0..2001)
        .map(|i| {
            let t = i as f64 * 0.002;
            -h * head_roll(a, t).0.cos() * head_roll(b, t).1
        })
        .collect();
    let rms_r = (reaction.iter().map(|x| x * x).sum::<f64>() / reaction.len() as f64).sqrt();
    assert!((row[out.index("gyro_rms_alpha")] / rms_r - 1.0).abs() < 1e-9);
    // Gyroscopic torques do no work: what the wheel takes from the head it gives to the cage's
    // motor, at every instant and so on average.
    assert!((row[out.index("power_alpha")] + power).abs() < 1e-9 * power.abs());
}

/// A passive cage on a stiff spring (swing a few degrees, no stops): the head feels the linear
/// theory's damping and inertia, `c = w^2 H^2 b / D`, `J = H^2 (k - a5 w^2) / D`; both grow as
/// the square of the wheel's speed (a `gamma_dot` sweep), and a stiffer spring lowers them.
#[test]
fn size_sweeps_follow_the_linear_theory_of_a_passive_cage() {
    let dir = tmpdir("size", "linear");
    let motion = head_and_cage(&dir, 0.3, None);
    let spec = "specs/passive_gimbal.yaml";
    let nominal = spec_value(spec, "gamma_dot");
    let speeds = format!("gamma_dot={},{}", nominal / 2.0, nominal);
    let args =
        [spec, "--motion", &motion, "--derivatives", "none", "--free", "alpha", "--from", "2", "--sweep", &speeds];
    let (out, _) = size(&[&args[..], &["--sweep", "k_alpha=0.3,0.6"]].concat());
    assert_eq!(out.rows.len(), 4);
    let (gd, k) = (out.col("gamma_dot"), out.col("k_alpha"));
    // The first sweep varies slowest.
    assert_eq!((gd[0], gd[1], gd[2], k[0], k[1], k[2]), (nominal / 2.0, nominal / 2.0, nominal, 0.3, 0.6, 0.3));
    let (i_wzz, a5, b) =
        (spec_value(spec, "I_Wzz"), spec_value(spec, "I_Gyy") + spec_value(spec, "I_Wxx"), spec_value(spec, "b_alpha"));
    let w = PI;
    for (r, row) in out.rows.iter().enumerate() {
        let (h, k) = (i_wzz * gd[r], k[r]);
        let d = (k - a5 * w * w).powi(2) + (b * w).powi(2);
        let (c, j) = (w * w * h * h * b / d, h * h * (k - a5 * w * w) / d);
        let (cr, jr) = (row[out.index("damping_phi")], row[out.index("inertia_phi")]);
        assert!((cr / c - 1.0).abs() < 0.02, "row {r}: c {cr} against {c}");
        assert!((jr / j - 1.0).abs() < 0.02, "row {r}: J {jr} against {j}");
        assert!(row[out.index("unexplained_phi")] < 1e-3);
        // No stops asked for: no stop columns; the swing is the linear theory's too.
        let swing = h * w * 0.3 / d.sqrt();
        assert!((row[out.index("peak_alpha")] / swing - 1.0).abs() < 0.02, "row {r}");
    }
    let c = out.col("damping_phi");
    assert!((c[2] / c[0] - 4.0).abs() < 0.05 && (c[3] / c[1] - 4.0).abs() < 0.05, "{c:?}");
    assert!(c[1] < c[0] && c[3] < c[2]);
    assert!(!out.head.iter().any(|h| h.starts_with("contacts")));
}

/// `size` is `replay` run twice: its numbers for a design that uses its stops equal those computed
/// here from two `replay` runs (the wheel spinning, and stopped), and its Markdown table says the
/// same in its units.
#[test]
fn size_agrees_with_two_replays_and_prints_markdown() {
    let dir = tmpdir("size", "replays");
    std::fs::write(dir.join("head.csv"), head_roll_text(0.3, 2001, false)).unwrap();
    std::fs::write(dir.join("stopped.csv"), head_roll_text(0.3, 2001, true)).unwrap();
    std::fs::write(dir.join("k.yaml"), "parameters: {k_alpha: 0.01}\n").unwrap();
    let (m, k) = (s(&dir.join("head.csv")), s(&dir.join("k.yaml")));
    let common = ["specs/passive_gimbal.yaml", "--derivatives", "none", "--free", "alpha", "--stops"];
    let replay = |motion: &str| {
        let o = gyrodyn(&[&["replay"], &common[..], &["--motion", motion, "--params", &k, "--with-states"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        Csv::parse(&stdout(&o))
    };
    let (spun, still) = (replay(&m), replay(&s(&dir.join("stopped.csv"))));
    let (out, _) = size(&[&common[..], &["--motion", &m, "--params", &k, "--from", "2"]].concat());
    assert_eq!(out.rows.len(), 1);
    let row = &out.rows[0];
    let t = spun.col("time");
    let win: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 2.0 - 1e-9).collect();
    let (alpha, alpha_dot, tau_alpha) = (spun.col("alpha"), spun.col("alpha_dot"), spun.col("tau_alpha"));
    let limit = 30f64.to_radians();
    let held = |i: usize| (alpha[i].abs() - limit).abs() < 1e-12 && alpha_dot[i] == 0.0;
    let contacts: Vec<usize> = win.iter().copied().filter(|&i| held(i) && !held(i - 1)).collect();
    assert_eq!(row[out.index("contacts_alpha")], contacts.len() as f64);
    assert!(!contacts.is_empty());
    let peak = win.iter().map(|&i| alpha[i].abs()).fold(0.0, f64::max);
    assert_eq!(row[out.index("peak_alpha")], peak);
    let load = win.iter().filter(|&&i| held(i)).map(|&i| tau_alpha[i].abs()).fold(0.0, f64::max);
    assert!((row[out.index("largest_stop_load_alpha")] / load - 1.0).abs() < 1e-12);
    // The contact speed is interpolated to the contact, within the last 2 ms before it.
    let before = contacts.iter().map(|&i| alpha_dot[i - 1].abs()).fold(0.0, f64::max);
    assert!((row[out.index("fastest_contact_alpha")] / before - 1.0).abs() < 0.02);
    let g: Vec<f64> = win.iter().map(|&i| spun.col("tau_phi")[i] - still.col("tau_phi")[i]).collect();
    let rms = (g.iter().map(|x| x * x).sum::<f64>() / g.len() as f64).sqrt();
    assert!((row[out.index("gyro_rms_phi")] / rms - 1.0).abs() < 1e-12);
    // With stops the cage's response is not a damping and an inertia: a large unexplained share.
    assert!(row[out.index("unexplained_phi")] > 0.1);

    let o = gyrodyn(
        &[&["size"], &common[..], &["--motion", &m, "--params", &k, "--from", "2", "--format", "markdown"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let md = stdout(&o);
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(lines.len(), 3, "{md}");
    assert!(lines[0].starts_with("| alpha: peak (deg) | alpha: stop contacts | alpha: fastest contact (rad/s) | alpha: largest stop load (N m) | phi: tau rms (N m) |"), "{md}");
    assert!(lines[0].contains(
        "| phi: damping c (N m s/rad) | phi: apparent inertia J (kg m^2) | phi: unexplained | phi: power taken (W) |"
    ));
    assert!(lines[2].starts_with(&format!("| {:.1} | {} |", peak.to_degrees(), contacts.len())), "{md}");
}

/// Bad input: an error naming the flag and what is wrong, exit 2, nothing on stdout.
#[test]
fn size_rejects_bad_designs_clearly_and_writes_nothing() {
    let dir = tmpdir("size", "errors");
    let motion = head_and_cage(&dir, 0.3, None);
    let base = ["size", "specs/passive_gimbal.yaml", "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
    for (args, expected) in [
        (
            &["--sweep", "k_alfa=1"][..],
            "error: --sweep `k_alfa=1`: the spec has no parameter `k_alfa` (did you mean `k_alpha`?)",
        ),
        (&["--sweep", "k_alpha"], "error: --sweep `k_alpha`: expected NAME=V1,V2,..."),
        (&["--sweep", "k_alpha=0.1,x"], "error: --sweep `k_alpha=0.1,x`: `x` is not a number"),
        (&["--sweep", "k_alpha=0.1,inf"], "the value must be finite"),
        (&["--sweep", "k_alpha=0.1", "--sweep", "k_alpha=0.2"], "`k_alpha` is swept twice"),
        (&["--design", "k_alpha=1,k_alpha=2"], "error: --design `k_alpha=1,k_alpha=2`: `k_alpha` is given twice"),
        (&["--design", "k_alpha=1;b_alpha=2"], "is not a number"),
        (
            &["--sweep", "phi_dot=1"],
            "`phi_dot` is coordinate `phi`'s motion, which comes from the motion file (or is free); of the coordinates only a wheel's spin rate can be set (`gamma_dot`)",
        ),
        (
            &["--sweep", "k_alpha=0.1,-1"],
            "error: --sweep `k_alpha=-1`: the spec's `gyroscopes[0].gimbal.stiffness` (line 77): stiffness must not be negative",
        ),
        (&["--design", "m_W=-1"], "error: --design `m_W=-1`:"),
        (&["--from", "5"], "error: --from 5: outside the motion, which runs from 0 to 4 s"),
        (&["--from", "3", "--to", "2"], "error: --from 3 --to 2: the window holds 0 sample(s)"),
        (&["--free", "gamma"], "error: --free `gamma`: `gyrodyn size` compares the wheels spinning with them stopped"),
        (&["--free", "phi"], "--free `phi`, but the file gives `phi`"),
        (&["--sweep", "=1,2"], "error: --sweep `=1,2`: no name before `=`"),
        (&["--restitution", "0.5"], "error: --restitution is the stops' bounce: give --stops too"),
        (&["--stops", "--restitution", "1.5"], "error: --restitution 1.5: a coefficient of restitution is from 0"),
        (&["--stops", "--restitution", "NaN"], "error: --restitution NaN"),
        (&["--sweep", "omega_dot=1"], "a wheel's spin rate is set by its coordinate's rate (`gamma_dot`)"),
    ] {
        let o = gyrodyn(&[&base[..], args].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    // A layout without a wheel has no gyroscopic torque to size.
    let spec = dir.join("no_wheel.yaml");
    std::fs::write(
        &spec,
        "name: no_wheel\nunits: {length: m, mass: kg}\ngravity: {magnitude: 9.81, direction: -z}\nparameters: {m: 1, z: 0.1, I: 0.01}\nhead:\n  dofs:\n    - {coordinate: phi, motion: roll}\n  mass: m\n  com: [0, 0, z]\n  inertia: [I, I, I]\n",
    )
    .unwrap();
    let o = gyrodyn(&["size", &s(&spec), "--motion", &motion, "--derivatives", "none"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the spec has no wheel (no spin coordinate)"), "{}", stderr(&o));
}

/// Designs far beyond any rig's: a torque whose square overflows is still its finite rms (had
/// been an `inf` cell, exit 0), a torque 64-bit floats cannot hold is an error naming the design,
/// and a tiny design value is printed in exponent form (had been 300 digits in the markdown
/// table).
#[test]
fn size_keeps_extreme_designs_finite_or_refuses_them() {
    let dir = tmpdir("size", "extreme");
    let motion = head_and_cage(&dir, 0.3, None);
    let base =
        ["specs/passive_gimbal.yaml", "--motion", &motion, "--derivatives", "none", "--free", "alpha", "--stops"];
    let (ordinary, _) = size(&[&base[..], &["--sweep", "m_H=1"]].concat());
    let (huge, _) = size(&[&base[..], &["--sweep", "m_H=1e160"]].concat());
    let rms = |c: &Csv| c.rows[0][c.index("torque_rms_phi")];
    // The head's gravity and inertia scale with m_H; at 1e160 they are all the torque.
    assert!(rms(&huge).is_finite() && rms(&huge) > 1e158 * rms(&ordinary), "{} against {}", rms(&huge), rms(&ordinary));
    // (b_phi times a head rate of 0.7 pi rad/s.)
    let fast = head_and_cage(&dir, 0.7, None);
    let fast_base =
        ["specs/passive_gimbal.yaml", "--motion", &fast, "--derivatives", "none", "--free", "alpha", "--stops"];
    let o = gyrodyn(&[&["size"], &fast_base[..], &["--sweep", "b_phi=1.7e308"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("error: tau_phi is inf at sample 1 (t = 0 s): the state or a parameter is too large for f64 arithmetic; nothing was written [in the design b_phi=1.7e308 (--sweep)"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
    let o = gyrodyn(&[&["size"], &base[..], &["--sweep", "k_alpha=1e-300", "--format", "markdown"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).lines().nth(2).unwrap().starts_with("| 1e-300 | "), "{}", stdout(&o));
}

/// Warnings of the free integration are printed once, with the designs they concern.
#[test]
fn size_names_the_designs_a_warning_concerns() {
    let dir = tmpdir("size", "warnings");
    let motion = head_and_cage(&dir, 0.3, None);
    let args = ["specs/passive_gimbal.yaml", "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
    let (out, err) = size(&[&args[..], &["--sweep", "k_alpha=0,0.3"]].concat());
    assert_eq!(out.rows.len(), 2);
    let leaves: Vec<&str> = err.lines().filter(|l| l.contains("leaves its limits")).collect();
    assert_eq!(leaves.len(), 1, "{err}");
    assert!(leaves[0].ends_with("(design k_alpha=0)"), "{err}");
    assert!(err.contains("start the window later (--from)"), "{err}");
}

/// A grid too large to run, even one whose size overflows a machine word, is refused up front.
#[test]
fn size_refuses_a_grid_too_large_to_run() {
    let dir = tmpdir("size", "grid");
    let motion = head_and_cage(&dir, 0.3, None);
    let values = (1..=16).map(|v| (v as f64 * 1e-3).to_string()).collect::<Vec<_>>().join(",");
    let names = ["x_H", "y_H", "z_H", "x_G", "y_G", "z_G", "m_H", "m_G", "m_W", "I_Hxx", "I_Hyy", "I_Hzz"];
    let names = [&names[..], &["I_Gxx", "I_Gyy", "I_Gzz", "I_Wxx"]].concat();
    let mut args = vec!["size", "specs/passive_gimbal.yaml", "--motion", &motion, "--derivatives", "none"];
    let sweeps: Vec<String> = names.iter().map(|n| format!("{n}={values}")).collect();
    for sw in &sweeps {
        args.extend(["--sweep", sw]);
    }
    // 16^16 = 2^64 designs: wraps to 0 in a plain product.
    let o = gyrodyn(&args);
    assert_eq!(o.status.code(), Some(3), "a resource limit: {}", stderr(&o));
    assert!(stderr(&o).contains("(more than 2^64)") && stderr(&o).contains("at most 10000 per run"), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let o = gyrodyn(&args[..6 + 2 * 4]);
    assert!(stderr(&o).contains("16 x 16 x 16 x 16 = 65536 designs"), "{}", stderr(&o));
}

/// An error in one design's run names the design, its flag and which replay failed.
#[test]
fn size_names_the_design_whose_run_fails() {
    let dir = tmpdir("size", "failing");
    let motion = head_and_cage(&dir, 0.3, None);
    let args = ["size", "specs/passive_gimbal.yaml", "--motion", &motion, "--derivatives", "none", "--free", "alpha"];
    let o = gyrodyn(&[&args[..], &["--stops", "--sweep", "k_alpha=0.03,1e9"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("too stiff") && e.contains("[in the design k_alpha=1000000000 (--sweep), the wheels spinning]"),
        "{e}"
    );
    assert!(o.stdout.is_empty());
    // A wheel a million times too fast, with stops: not blamed on a missing --stops.
    let o = gyrodyn(&[&args[..], &["--stops", "--design", "gamma_dot=1e12"]].concat());
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("[in the design gamma_dot=1000000000000 (--design), the wheels spinning]")
            && !e.contains("without --stops"),
        "{e}"
    );
    assert!(e.contains("`gamma_dot=1000000000000` is 8.377e8 times the spec's speed"), "{e}");
}

/// A wheel the spec gives no speed and the file no column runs at the designs' rates when every
/// design sets one; a design that does not is refused. A rate typed in rpm is warned about.
#[test]
fn size_runs_a_wheel_without_a_speed_at_the_designs_rates() {
    let dir = tmpdir("size", "standin");
    let spec = dir.join("no_speed.yaml");
    let text = std::fs::read_to_string(root().join("specs/passive_gimbal.yaml")).unwrap();
    let text = text.replace(", speed: {value: 11400, unit: rpm}", "");
    assert!(!text.contains("speed:"));
    std::fs::write(&spec, text).unwrap();
    let motion = head_and_cage(&dir, 0.3, None);
    let nominal = spec_value("specs/passive_gimbal.yaml", "gamma_dot");
    let args = ["size", &s(&spec), "--motion", &motion, "--derivatives", "none", "--free", "alpha", "--from", "2"];
    let sweep = format!("gamma_dot={nominal}");
    let o = gyrodyn(&[&args[..], &["--sweep", &sweep]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("nominal rate"), "{}", stderr(&o));
    // The same as the spec with its speed.
    let with_speed = gyrodyn(&[&["size", "specs/passive_gimbal.yaml"], &args[2..], &["--sweep", &sweep]].concat());
    assert_eq!(stdout(&o), stdout(&with_speed));
    let o = gyrodyn(&[&args[..], &["--sweep", &sweep, "--design", "k_alpha=0.1"]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the design k_alpha=0.1 does not set `gamma_dot`"), "{}", stderr(&o));
    let rpm = gyrodyn(&[&["size", "specs/passive_gimbal.yaml"], &args[2..], &["--sweep", "gamma_dot=11400"]].concat());
    assert!(rpm.status.success(), "{}", stderr(&rpm));
    assert!(stderr(&rpm).contains("spin rates are rad/s (11400 rpm would be 1194 rad/s)"), "{}", stderr(&rpm));
}

/// A gimbal held still by its motor is reported too: the torque that holds it is the textbook
/// reaction `-H phi_dot` (at alpha = 0), with no fit (it does not move). A torque at rounding
/// level is reported as zero.
#[test]
fn size_reports_a_held_gimbal_and_zero_for_rounding() {
    let dir = tmpdir("size", "held");
    let (b, motion) = (0.3, head_and_cage(&dir, 0.3, Some(0.0)));
    let (out, _) = size(&["specs/single_gyro.yaml", "--motion", &motion, "--derivatives", "none"]);
    let row = &out.rows[0];
    let h = spec_value("specs/single_gyro.yaml", "I_Wzz") * spec_value("specs/single_gyro.yaml", "gamma_dot");
    let rms = (0..2001).map(|i| (h * head_roll(b, i as f64 * 0.002).1).powi(2)).sum::<f64>() / 2001.0;
    assert!((row[out.index("gyro_rms_alpha")] / rms.sqrt() - 1.0).abs() < 1e-9);
    for col in ["damping_alpha", "inertia_alpha", "unexplained_alpha"] {
        assert!(row[out.index(col)].is_nan(), "{col} is empty for a coordinate held still");
    }
    assert_eq!(row[out.index("power_alpha")], 0.0);
    // The cage held upright: the head feels nothing of the wheel (exactly zero in the equations;
    // the subtraction leaves rounding, reported as zero).
    assert_eq!(row[out.index("gyro_rms_phi")], 0.0);
    assert_eq!(row[out.index("damping_phi")], 0.0);
    assert!(row[out.index("unexplained_phi")].is_nan());
}

/// `gyrodyn sine ARGS` written to `dir/name`; its path.
fn sine_file(dir: &std::path::Path, name: &str, args: &[&str]) -> String {
    let o = gyrodyn(&[&["sine"], args].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let path = dir.join(name);
    std::fs::write(&path, stdout(&o)).unwrap();
    s(&path)
}

/// `--coupling` against the textbook: a wheel of spin momentum `H` along the head's `z` (head3_gyro,
/// its cage held upright) answers small head rates `omega` with the torque `omega x H` the neck
/// must supply, so a pitch rate needs a roll torque `H theta_dot` and a roll rate a pitch torque
/// `-H phi_dot` (and the cage's holding torque `-H phi_dot` about its axis, y): the damping matrix
/// is antisymmetric, `C_phi,theta = H = -C_theta,phi`, with nothing on its diagonal and no
/// inertia, and the coupling does no work (the power taken from the pitch is given to the roll).
/// The one-coordinate fit sees none of it: the pitch torque is all "unexplained".
#[test]
fn size_coupling_recovers_the_textbook_gyroscopic_coupling_matrix() {
    let dir = tmpdir("size", "coupling");
    let spec = "specs/head3_gyro.yaml";
    // Pitch and roll at different frequencies (5 and 7 whole periods in 10 s), 0.01 rad: the
    // nonlinear terms are 1e-4 of the linear ones.
    let motion = sine_file(
        &dir,
        "small.csv",
        &[
            "--sine",
            "phi=0.01,0.5",
            "--sine",
            "theta=0.01,0.7",
            "--sine",
            "psi=0,0.5",
            "--sine",
            "alpha=0,0.5",
            "--duration",
            "10",
        ],
    );
    let (out, err) = size(&[spec, "--motion", &motion, "--derivatives", "none", "--coupling"]);
    assert!(!err.contains("warning"), "{err}");
    let h = spec_value(spec, "I_Wzz") * spec_value(spec, "gamma_dot");
    let row = &out.rows[0];
    let at = |c: &str| row[out.index(c)];
    for (col, expected) in
        [("damping_phi_from_theta", h), ("damping_theta_from_phi", -h), ("damping_alpha_from_phi", -h)]
    {
        assert!((at(col) / expected - 1.0).abs() < 1e-4, "{col}: {} against {expected}", at(col));
    }
    for col in ["damping_phi_from_phi", "damping_theta_from_theta", "damping_alpha_from_theta"] {
        assert!(at(col).abs() < 1e-6 * h, "{col}: {}", at(col));
    }
    // No inertia: against the wheel's own inertia I_Wzz (kg m^2).
    for p in ["theta", "phi"] {
        for j in ["theta", "phi"] {
            let col = format!("inertia_{p}_from_{j}");
            assert!(at(&col).abs() < 1e-6 * spec_value(spec, "I_Wzz"), "{col}: {}", at(&col));
        }
        assert!(at(&format!("unexplained_{p}")) < 1e-6, "{p}");
    }
    // Coordinates held still give no regressor: their columns are empty.
    for col in ["damping_phi_from_psi", "inertia_theta_from_alpha", "damping_alpha_from_alpha"] {
        assert!(at(col).is_nan(), "{col}");
    }
    // Workless: the two powers cancel (each is 1e-9 W of 1e-7 W products here).
    let (pt, pp) = (at("power_theta"), at("power_phi"));
    assert!(pt != 0.0 && (pt + pp).abs() < 1e-9 * pt.abs().max(1e-12) + 1e-15, "{pt} {pp}");
    // Without --coupling the pitch torque, all of it from the roll rate, is left unexplained.
    let (own, _) = size(&[spec, "--motion", &motion, "--derivatives", "none"]);
    assert!(own.rows[0][own.index("unexplained_theta")] > 0.99);
    let c = own.rows[0][own.index("damping_theta")];
    assert!(c.abs() < 1e-2 * h, "{c}");
}

/// With one coordinate moving, `--coupling` is the one-coordinate fit: the same damping,
/// inertia and unexplained share (passive_gimbal's free cage hitting its stops), the other
/// columns identical; and its Markdown prints the matrices.
#[test]
fn size_coupling_with_one_coordinate_moving_is_the_own_fit() {
    let dir = tmpdir("size", "coupling-one");
    std::fs::write(dir.join("head.csv"), head_roll_text(0.3, 2001, false)).unwrap();
    let m = s(&dir.join("head.csv"));
    let args = ["specs/passive_gimbal.yaml", "--motion", &m, "--derivatives", "none", "--free", "alpha", "--stops"];
    let sweep = ["--from", "2", "--sweep", "k_alpha=0,0.01,0.1"];
    let (own, _) = size(&[&args[..], &sweep[..]].concat());
    let (coupled, _) = size(&[&args[..], &sweep[..], &["--coupling"]].concat());
    let renamed = |c: &str| match c {
        "damping_phi" => "damping_phi_from_phi".to_string(),
        "inertia_phi" => "inertia_phi_from_phi".to_string(),
        c => c.to_string(),
    };
    assert_eq!(coupled.head, own.head.iter().map(|c| renamed(c)).collect::<Vec<_>>());
    for (a, b) in own.rows.iter().zip(&coupled.rows) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let same = (x - y).abs() <= 1e-9 * x.abs() || (x.is_nan() && y.is_nan());
            assert!(same, "{}: {x} against {y}", own.head[k]);
        }
    }
    let o = gyrodyn(&[&["size"], &args[..], &sweep[..], &["--coupling", "--format", "markdown"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let md = stdout(&o);
    assert!(!md.lines().next().unwrap().contains("damping c"), "{md}");
    assert!(
        md.contains("The wheels' damping and apparent inertia, design k_alpha=0.01 (an entry's unit is its row's over its column's):"),
        "{md}"
    );
    assert!(md.contains("| damping C | phi_dot (rad/s) |\n|---|---|\n| tau_phi (N m) | "), "{md}");
    assert!(md.contains("| apparent inertia J | phi_ddot (rad/s^2) |"), "{md}");
    // The second design's damping, to the table's 4 significant digits.
    let block = md.split("design k_alpha=0.01 (").nth(1).unwrap();
    let cell = block.split("| tau_phi (N m) | ").nth(1).unwrap().split(' ').next().unwrap();
    let c = own.rows[1][own.index("damping_phi")];
    assert!((cell.parse::<f64>().unwrap() / c - 1.0).abs() < 5e-4, "{cell} against {c}");
}

/// A circular head motion (roll and pitch a quarter period apart at one frequency) makes each
/// coordinate's acceleration a multiple of the other's rate: the fit cannot tell them apart, says
/// so naming the regressor it leaves out and the combination, and leaves its cells empty. Two
/// coordinates moving alike: the kept one's entries carry the other's share, and the warning
/// says so. Frequencies 0.02 % apart: kept, with a warning that their entries are poorly
/// separated. A window too short for its regressors is warned about.
#[test]
fn size_coupling_names_a_regressor_it_cannot_separate() {
    let dir = tmpdir("size", "coupling-dependent");
    let head3 = |name: &str, phi: &str, theta: &str, window: &[&str]| {
        let sines = ["--sine", phi, "--sine", theta, "--sine", "psi=0,0.5", "--sine", "alpha=0,0.5", "--duration", "4"];
        let motion = sine_file(&dir, name, &sines);
        size(
            &[&["specs/head3_gyro.yaml", "--motion", &motion, "--derivatives", "none", "--coupling"][..], window]
                .concat(),
        )
    };
    let (out, err) = head3("circle.csv", "phi=0.1,0.5", "theta=0.1,0.5,90", &[]);
    for (r, combination) in [("`theta_ddot`", "`phi_dot`"), ("`phi_ddot`", "`theta_dot`")] {
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("warning: --coupling: {r} is, over the window, ")))
            .unwrap_or_else(|| panic!("{err}"));
        assert!(line.contains(combination) && line.contains("it is left out (its cells empty)"), "{line}");
    }
    let row = &out.rows[0];
    assert!(row[out.index("inertia_phi_from_theta")].is_nan());
    assert!(row[out.index("inertia_theta_from_phi")].is_nan());
    // The rates are kept, and with them the pitch-roll coupling.
    assert!(row[out.index("damping_phi_from_theta")] > 0.0);

    let (out, err) = head3("alike.csv", "phi=0.1,0.5", "theta=0.1,0.5", &[]);
    assert!(err.contains("warning: --coupling: `phi_dot` is, over the window, 1.0000 `theta_dot` (to "), "{err}");
    assert!(err.contains("the entries of `theta_dot` each carry its share too"), "{err}");
    // theta's own entry is its damping (none) plus phi's share: the cross term -H.
    let h = spec_value("specs/head3_gyro.yaml", "I_Wzz") * spec_value("specs/head3_gyro.yaml", "gamma_dot");
    let c = out.rows[0][out.index("damping_theta_from_theta")];
    assert!((c / -h - 1.0).abs() < 0.02, "{c} against -H = {}", -h);

    let (_, err) = head3("near.csv", "phi=0.3,0.5", "theta=0.2,0.505,90", &[]);
    assert!(err.contains("warning: --coupling: `theta_ddot` is, over the window, "), "{err}");
    assert!(err.contains("so the fit separates their shares poorly"), "{err}");
    let (_, err) = head3("clear.csv", "phi=0.3,0.5", "theta=0.2,0.7", &[]);
    assert!(!err.contains("warning"), "{err}");

    let (_, err) = head3("short.csv", "phi=0.3,0.5", "theta=0.2,0.7", &["--from", "2", "--to", "2.004"]);
    assert!(err.contains("warning: --coupling: the window holds 3 samples for 4 regressors"), "{err}");
    assert!(!err.contains("is, over the window,"), "a short window is not the motion's fault: {err}");
}

/// A coordinate at a constant rate whose accelerations come from the smoother (rounding, 1e-10
/// rad/s^2 for 0.3 rad/s) has no acceleration to fit: empty inertia cells, with `--coupling` and
/// without, not -100 kg m^2 fitted to rounding.
#[test]
fn size_leaves_out_a_smoothers_rounding_at_a_constant_rate() {
    let dir = tmpdir("size", "constant-rate");
    let mut csv = String::from("time,psi,theta,phi,alpha\n");
    for i in 0..6001 {
        let t = i as f64 * 0.002;
        let (phi, theta) = (0.3 * (PI * t).sin(), 0.2 * (1.4 * PI * t).cos());
        csv += &format!("{t:.3},{:.15e},{theta:.15e},{phi:.15e},0\n", 0.3 * t);
    }
    let path = dir.join("ramp.csv");
    std::fs::write(&path, csv).unwrap();
    let m = s(&path);
    let args = ["specs/head3_gyro.yaml", "--motion", &m, "--from", "2", "--to", "10"];
    let (coupled, _) = size(&[&args[..], &["--coupling"]].concat());
    for p in ["psi", "theta", "phi", "alpha"] {
        let col = format!("inertia_{p}_from_psi");
        assert!(coupled.rows[0][coupled.index(&col)].is_nan(), "{col}: {}", coupled.rows[0][coupled.index(&col)]);
    }
    assert!(coupled.rows[0][coupled.index("damping_psi_from_psi")].is_finite());
    let (own, _) = size(&args);
    assert!(own.rows[0][own.index("inertia_psi")].is_nan(), "{}", own.rows[0][own.index("inertia_psi")]);
}
