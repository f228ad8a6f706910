//! The `gyrodyn` binary, used exactly as the README documents it.

mod common;

use common::*;
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::oracle;
use gyrodyn_tests::random::{Rng, random_state};
use std::path::{Path, PathBuf};

#[test]
fn derive_prints_one_grouped_equation_per_coordinate() {
    let scratch = tmpdir("cli", "derive_prints_one_grouped_equation_per_coordinate");
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for c in ["phi", "alpha", "gamma"] {
        assert_eq!(out.lines().filter(|l| l.starts_with(&format!("tau_{c} = "))).count(), 1, "{out}");
    }
    assert!(out.contains("\nwhere\n  a1 = "), "{out}");
    // A description of several lines stays a comment, line by line (its second line had been
    // printed bare, as if it were an equation: helper-49).
    let text = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap();
    let text = text.lines().map(|l| if l.starts_with("description:") { "description: \"first\\nsecond\"" } else { l });
    let spec = scratch.file("two-line-description.yaml", &(text.collect::<Vec<_>>().join("\n") + "\n"));
    let o = gyrodyn(&["derive", &s(&spec)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("# single_gyro: first\n# second\n# q = "), "{}", stdout(&o));
}

/// `derive` of several specs prints each one's equations (JSON: an array of the one-spec
/// objects); one that fails is reported on stderr with the worst exit code, and the others are
/// still printed.
#[test]
fn derive_takes_several_specs_and_reports_each_failure() {
    let scratch = tmpdir("cli", "derive_takes_several_specs_and_reports_each_failure");
    let one = |spec: &str, fmt: &str| stdout(&gyrodyn(&["derive", spec, "--format", fmt]));
    let (a, b) = ("specs/single_gyro.yaml", "specs/passive_gimbal.yaml");
    let o = gyrodyn(&["derive", a, b]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), format!("{}\n{}", one(a, "text"), one(b, "text")));
    let o = gyrodyn(&["derive", a, b, "--format", "json"]);
    let all: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let each: Vec<serde_json::Value> = [a, b].iter().map(|s| serde_json::from_str(&one(s, "json")).unwrap()).collect();
    assert_eq!(all, serde_json::Value::Array(each));
    let bad = scratch.file("derive-bad.yaml", "name: bad\nhead: {}\n");
    let o = gyrodyn(&["derive", a, &s(&bad), "/nonexistent/spec.yaml", b]);
    assert_eq!(o.status.code(), Some(2), "the worst of 2 (a bad spec) and 1 (an unreadable file)");
    assert_eq!(stdout(&o), format!("{}\n{}", one(a, "text"), one(b, "text")));
    let err = stderr(&o);
    assert!(
        err.contains("derive-bad.yaml") && err.contains("/nonexistent/spec.yaml: error: cannot read the spec"),
        "{err}"
    );
    assert!(err.ends_with("error: 2 of 4 specs failed; the others were printed\n"), "{err}");
    // A whole LaTeX document per spec cannot be concatenated.
    let o = gyrodyn(&["derive", a, b, "--steps", "--format", "latex"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("writes a whole LaTeX document: give one spec per call") && o.stdout.is_empty());
}

/// Two gimbals that touch their stops in the same integration steps (five_gyro's forehead and
/// back units under a pure pitch mirror each other) bounce each in turn: equal and opposite
/// throughout and never past their limits (the second's bounce had undone the first's).
#[test]
fn bouncing_stops_resolve_gimbals_that_touch_together() {
    let scratch = tmpdir("cli", "bouncing_stops_resolve_gimbals_that_touch_together");
    let mut text = String::from("time,psi,psi_dot,psi_ddot,theta,theta_dot,theta_ddot,phi,phi_dot,phi_ddot");
    for c in ["alpha_C", "alpha_L", "alpha_R"] {
        text += &format!(",{c},{c}_dot,{c}_ddot");
    }
    text.push('\n');
    for i in 0..1001 {
        let t = i as f64 * 0.002;
        let (p, pd, pdd) = head_roll(0.3, t);
        text += &format!("{t:.3},0,0,0,{p:.15e},{pd:.15e},{pdd:.15e},0,0,0{}\n", ",0,0,0".repeat(3));
    }
    let motion = s(&scratch.file("pitch-fb.csv", &text));
    let limit = 30f64.to_radians();
    for e in ["0.5", "1"] {
        let o = gyrodyn(&[
            "replay",
            "specs/five_gyro.yaml",
            "--motion",
            &motion,
            "--derivatives",
            "none",
            "--free",
            "alpha_F",
            "--free",
            "alpha_B",
            "--stops",
            "--restitution",
            e,
            "--with-states",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = Csv::parse(&stdout(&o));
        let (f, b) = (csv.col("alpha_F"), csv.col("alpha_B"));
        assert!(f.iter().zip(&b).all(|(f, b)| (f + b).abs() < 1e-12), "e {e}: the mirrored gimbals differ");
        assert!(f.iter().all(|x| x.abs() <= limit + 1e-12), "e {e}: past the stop");
        let err = stderr(&o);
        let counts: Vec<&str> = err.lines().filter(|l| l.contains("reaches its stops")).collect();
        assert_eq!(counts.len(), 2, "{}", stderr(&o));
        let n = |l: &str| l.split(" time(s)").next().unwrap().rsplit(' ').next().unwrap().to_string();
        assert!(n(counts[0]) == n(counts[1]) && n(counts[0]) != "0", "{counts:?}");
    }
}

/// `sine` writes `A sin(2 pi f t + p)` with its exact derivatives (checked here by central
/// differences of the written angle), and refuses what it cannot write.
#[test]
fn sine_writes_an_exercise_with_exact_derivatives() {
    let o =
        gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--sine", "theta=0.1,1.5,90", "--duration", "2", "--rate", "1000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = Csv::parse(&stdout(&o));
    assert_eq!(csv.head, ["time", "phi", "phi_dot", "phi_ddot", "theta", "theta_dot", "theta_ddot"]);
    assert_eq!(csv.rows.len(), 2001);
    let (t, th) = (csv.col("time"), csv.col("theta"));
    assert_eq!((t[1], t[2000]), (0.001, 2.0));
    assert!((th[0] - 0.1).abs() < 1e-15, "a 90 degree phase starts at the crest");
    for c in ["phi", "theta"] {
        let (q, qd, qdd) = (csv.col(c), csv.col(&format!("{c}_dot")), csv.col(&format!("{c}_ddot")));
        for i in 1..2000 {
            let d = (q[i + 1] - q[i - 1]) / 0.002;
            let dd = (q[i + 1] - 2.0 * q[i] + q[i - 1]) / 1e-6;
            assert!((d - qd[i]).abs() < 1e-4 && (dd - qdd[i]).abs() < 1e-2, "{c} at {}", t[i]);
        }
    }
    for (args, why) in [
        (&["--sine", "phi=0.3"][..], "1 number(s) after `=`"),
        (&["--sine", "phi=0.3,0"], "the frequency (Hz) must be positive"),
        (&["--sine", "phi=x,1"], "the amplitude `x` is not a number"),
        (&["--sine", "2phi=0.3,1"], "`2phi` is not a coordinate name"),
        (&["--sine", "phi=0.3,1", "--rate", "0"], "--rate 0: must be a positive sampling rate"),
        // Files replay refuses (a repeated column) and motions the samples cannot show.
        (&["--sine", "time=0.3,1"], "`time` is the file's time column"),
        (&["--sine", "phi=0.3,1", "--sine", "phi_dot=1,1"], "`phi_dot` is a column the sine of `phi` writes itself"),
        (&["--sine", "phi=0.3,1e9"], "1000000000 Hz is at or above half the sampling rate (--rate 500: 250 Hz)"),
        // Values no 64-bit float holds, which had been written as inf and NaN with exit 0.
        (
            &["--sine", "phi=1.7e308,0.5"],
            "--sine `phi=1.7e308,0.5`: `phi_dot` (amplitude times (2 pi frequency)^1, summed) is too large",
        ),
        (
            &["--sine", "phi=1e308,0.5", "--sine", "theta=1,1", "--sine", "phi=1e308,0.5"],
            "--sine `phi=1e308,0.5` --sine `phi=1e308,0.5`: `phi` (the sum of its amplitudes) is too large for 64-bit floats: lower the amplitudes",
        ),
    ] {
        let duration = ["--duration", "1"];
        let o = gyrodyn(&[&["sine"], &duration[..], args].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(why) && o.stdout.is_empty(), "{args:?}: {}", stderr(&o));
    }
    let o = gyrodyn(&["sine", "--sine", "phi=0.3,1e160", "--duration", "1e-158", "--rate", "1e161"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`phi_ddot` (amplitude times (2 pi frequency)^2, summed) is too large"),
        "{}",
        stderr(&o)
    );
    // Too many samples is a resource limit (exit code 3), its numbers short.
    let o = gyrodyn(&["sine", "--sine", "phi=0.3,1", "--duration", "1", "--rate", "1e300"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--duration 1 at --rate 1e300 is 1.000e300 samples: at most 10000000"),
        "{}",
        stderr(&o)
    );
    let o = gyrodyn(&["sine", "--sine", "phi=0.3,1", "--duration", "20000", "--rate", "500"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "--duration 20000 at --rate 500 is 10000001 samples: at most 10000000; shorten --duration or lower --rate"
        ),
        "{}",
        stderr(&o)
    );
    // Times of a tiny step in exponent form, not forty zeros.
    let o = gyrodyn(&["sine", "--sine", "phi=0.3,1e39", "--duration", "1e-40", "--rate", "1e41"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(Csv::parse(&stdout(&o)).col("time")[1], 1e-41);
    assert!(stdout(&o).lines().nth(2).unwrap().starts_with("1e-41,"), "{}", stdout(&o));
    // Under 20 samples per period: written, with a warning (the free integration interpolates).
    let o = gyrodyn(&["sine", "--sine", "phi=0.3,40", "--duration", "1"]);
    assert!(o.status.success() && stderr(&o).contains("12.50 samples per period at --rate 500"), "{}", stderr(&o));
    assert!(stderr(&gyrodyn(&["sine", "--sine", "phi=0.3,20", "--duration", "1"])).is_empty());
}

/// A coordinate given twice is the sum of its sines: each column is the sum of the two
/// single-sine files' (the other coordinates unmoved and in first-appearance order).
#[test]
fn sine_sums_the_terms_of_a_coordinate_given_twice() {
    let run = |args: &[&str]| {
        let o = gyrodyn(&[&["sine"], args, &["--duration", "2", "--rate", "100"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        Csv::parse(&stdout(&o))
    };
    let sum = run(&["--sine", "phi=0.3,0.5", "--sine", "theta=0.1,0.7", "--sine", "phi=0.05,1.3,30"]);
    assert_eq!(sum.head, ["time", "phi", "phi_dot", "phi_ddot", "theta", "theta_dot", "theta_ddot"]);
    let (a, b) = (run(&["--sine", "phi=0.3,0.5"]), run(&["--sine", "phi=0.05,1.3,30"]));
    for c in ["phi", "phi_dot", "phi_ddot"] {
        for ((x, y), z) in a.col(c).iter().zip(b.col(c)).zip(sum.col(c)) {
            assert!((x + y - z).abs() <= 1e-15 * (x.abs() + y.abs()).max(1e-300), "{c}: {x} + {y} against {z}");
        }
    }
    assert_eq!(sum.col("theta"), run(&["--sine", "theta=0.1,0.7"]).col("theta"));
}

/// The README's quick start shows the main job's whole output; it must be what the command prints.
#[test]
fn the_readme_quick_start_shows_what_derive_prints() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let cmd = "```sh\ncargo run --release -p gyrodyn -- derive specs/single_gyro.yaml\n```\n\n```text\n";
    let start = readme.find(cmd).expect("the README's quick start command and its output block") + cmd.len();
    let shown = &readme[start..start + readme[start..].find("```").expect("the output block's end")];
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(shown, stdout(&o), "update the README's quick start output");
}

/// docs/thesis-errata.md shows gyrodyn's equations as `derive` prints them: each line of its block
/// is a line of the output, and its table's group definitions are the output's (the block had
/// been hand-wrapped and aligned, `tau_phi   =`, unlike the output).
#[test]
fn the_thesis_errata_show_what_derive_prints() {
    let doc = std::fs::read_to_string(root().join("docs/thesis-errata.md")).unwrap();
    let intro = "gyrodyn (the equation lines `gyrodyn derive specs/single_gyro.yaml` prints";
    let start = doc.find(intro).expect("the errata's gyrodyn block");
    let block_start = start + doc[start..].find("```text\n").unwrap() + "```text\n".len();
    let block = &doc[block_start..block_start + doc[block_start..].find("```").unwrap()];
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let taus: Vec<&str> = out.lines().filter(|l| l.starts_with("tau_")).collect();
    assert_eq!(block.lines().collect::<Vec<_>>(), taus, "update docs/thesis-errata.md's gyrodyn block");
    for row in doc.lines().filter(|l| l.starts_with("| `a")) {
        let def = row.split('`').nth(1).unwrap();
        assert!(out.lines().any(|l| l.trim() == def), "`{def}` is not a line of derive's output");
    }
}

/// docs/spec.md's DH example reads in an SI file as it stands (its `theta: -90` was degrees only
/// in a file declaring `angle: deg`, and refused in an SI one).
#[test]
fn the_spec_docs_dh_example_reads_in_an_si_file() {
    let doc = std::fs::read_to_string(root().join("docs/spec.md")).unwrap();
    let start = doc.find("## The DH form").unwrap();
    let block_start = start + doc[start..].find("```yaml\n").unwrap() + "```yaml\n".len();
    let block = &doc[block_start..block_start + doc[block_start..].find("```").unwrap()];
    let params = "gravity: {magnitude: g}\nparameters: {g: 9.81, b_phi: 0, m_H: 2.4, I_Hxx: 0.006, I_Hyy: 0.0097, \
                  I_Hzz: 0.008, x_H: 0, y_H: 0, z_H: 0.1}\n";
    let out = gyrodyn_deriver::derive_str(&format!("{params}{block}"), "dh.yaml", &Limits::default());
    assert!(out.is_ok(), "{}", out.err().map(|e| e.to_string()).unwrap_or_default());
}

#[test]
fn derive_formats() {
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml", "--format", "latex"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("\\tau_{\\phi} &= "));
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml", "--format", "json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("valid JSON");
    assert_eq!(v["coordinates"], serde_json::json!(["phi", "alpha", "gamma"]));
    assert_eq!(v["parameters"]["m_H"], serde_json::json!(2.38453));
    assert_eq!(v["parameters"]["I_Wzz"], serde_json::json!(1.383529e-5));
    assert_eq!(v["equations"].as_array().unwrap().len(), 3);
    assert_eq!(v["equations"][0]["lhs"], "tau_phi");
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml", "--steps"]);
    assert!(o.status.success());
    let s = stdout(&o);
    for part in [
        "DH table",
        "A_1^0",
        "T_2^0",
        "J_v[phi]",
        "v_head^N",
        "K_head (rotational)",
        "dK_crown.wheel/dphi_dot",
        "d/dt(dK_head/dphi_dot)",
        "tau_gamma = ",
    ] {
        assert!(s.contains(part), "--steps lacks `{part}`");
    }
    let o = gyrodyn(&["derive", "specs/single_gyro.yaml", "--steps", "--format", "latex"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for part in [
        "\\section*{1. Coordinates and parameters}",
        "\\section*{3. Energies}",
        "\\begin{bmatrix}",
        "\\dot{\\phi}",
        "\\frac{1}{2} I_{Hxx} \\dot{\\phi}^{2}",
        "\\begin{align}",
        "\\tau_{\\gamma} &= ",
        "\\end{align}",
    ] {
        assert!(s.contains(part), "--steps --format latex lacks `{part}`");
    }
    assert!(!s.contains("== 3. Energies"), "--steps --format latex prints the text headings");
}

/// `eval` on random states (columns shuffled) against the Newton–Euler oracle.
fn eval_matches_oracle(spec: &str, set: &[(&str, f64)]) -> f64 {
    let scratch = tmpdir("cli", "eval_matches_oracle");
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let model = &out.derivation.model;
    let mut params = model.param_values();
    for (n, v) in set {
        params[model.param_index(n).unwrap()] = *v;
    }
    let mut rng = Rng::new(0xE7A1 ^ spec.len() as u64);
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    // Header in a scrambled order, plus an extra column that must be ignored.
    let mut cols: Vec<String> = vec!["time".into()];
    for n in names.iter().rev() {
        cols.push(format!("{n}_ddot"));
        cols.push(n.clone());
        cols.push(format!("{n}_dot"));
    }
    let mut csv = cols.join(",") + "\n";
    let mut states = Vec::new();
    for r in 0..1000 {
        let s = random_state(model, &mut rng);
        let mut row = vec![format!("{}", r as f64 * 0.01)];
        for (i, _) in names.iter().enumerate().rev() {
            row.push(format!("{:e}", s.qdd[i]));
            row.push(format!("{:e}", s.q[i]));
            row.push(format!("{:e}", s.qd[i]));
        }
        csv += &(row.join(",") + "\n");
        states.push(s);
    }
    let input = scratch.file(&format!("{}.csv", spec.replace('/', "_")), &csv);
    let mut args = vec!["eval".to_string(), spec.to_string(), "--input".into(), input.display().to_string()];
    for (n, v) in set {
        args.push("--set".into());
        args.push(format!("{n}={v:e}"));
    }
    let o = gyrodyn(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    let header: Vec<String> = names.iter().map(|n| format!("tau_{n}")).collect();
    assert_eq!(lines.next().unwrap(), header.join(","));
    let mut worst = 0.0f64;
    for (row, s) in lines.zip(&states) {
        let got: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        // 17 significant digits.
        assert!(row.split(',').all(|x| x.split('e').next().unwrap().trim_start_matches('-').len() == 18), "{row}");
        let want = oracle::inverse_dynamics(model, &params, &s.q, &s.qd, &s.qdd).unwrap();
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (g, w) in got.iter().zip(&want) {
            worst = worst.max((g - w).abs() / w.abs().max(1e-6 * scale));
        }
    }
    assert_eq!(text.lines().count(), states.len() + 1);
    worst
}

#[test]
fn eval_agrees_with_the_oracle() {
    for spec in [
        "specs/single_gyro.yaml",
        "specs/two_gyro_tilted.yaml",
        "specs/head3_gyro.yaml",
        "specs/trunk_translation.yaml",
    ] {
        let worst = eval_matches_oracle(spec, &[]);
        println!("{spec}: max relative difference {worst:.2e}");
        assert!(worst < 1e-10, "{spec}: {worst:e}");
    }
}

#[test]
fn eval_set_overrides_parameters() {
    let worst = eval_matches_oracle("specs/single_gyro.yaml", &[("z_H", 0.0731), ("b_phi", 0.02), ("y_G", -0.004)]);
    assert!(worst < 1e-10, "{worst:e}");
}

/// A parameter the spec uses but the torques do not (the head COM's x for a head that only rolls
/// about x) changes nothing, and eval says so; one the torques use draws no note.
#[test]
fn eval_notes_an_override_the_torques_do_not_depend_on() {
    let scratch = tmpdir("cli", "eval_notes_an_override_the_torques_do_not_depend_on");
    let row = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0.2,0.3,0.05,0.5,0,0,1193.8,0\n";
    let (code, base, err) = eval_error(row, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("note:"), "{err}");
    let (code, out, err) = eval_error(row, &["x_H=1"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, base, "x_H cancels from this layout's torques");
    assert!(err.contains("note: --set `x_H=1`: the torques do not depend on `x_H`"), "{err}");
    let (code, out, err) = eval_error(row, &["z_H=0.2"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(out, base);
    assert!(!err.contains("note:"), "{err}");
    // With a params file setting the columns z_H enters (a1, a3), z_H no longer matters.
    let p = scratch.file("columns.yaml", "groups: {a1: 0.02, a3: 1.5}\n");
    let input = scratch.file("row.csv", row);
    let args = |set: &'static str| {
        let mut a = vec!["eval".to_string(), "specs/single_gyro.yaml".into(), "--input".into(), s(&input)];
        a.extend(["--params".into(), s(&p), "--set".into(), set.into()]);
        a
    };
    let run = |set| {
        let a = args(set);
        gyrodyn(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let (with, without) = (run("z_H=0.3"), run("z_H=0.1"));
    assert!(with.status.success(), "{}", stderr(&with));
    assert_eq!(stdout(&with), stdout(&without));
    assert!(
        stderr(&with).contains("the torques depend on `z_H` only through columns the params file sets"),
        "{}",
        stderr(&with)
    );
    let other = run("I_Wzz=2e-5");
    assert_ne!(stdout(&other), stdout(&without));
    assert!(!stderr(&other).contains("note:"), "{}", stderr(&other));
    // With only a3 set, z_H still changes a1 but not a3: said, as the command line does not win there.
    let p3 = scratch.file("a3.yaml", "groups: {a3: 1.5}\n");
    let o =
        gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&input), "--params", &s(&p3), "--set", "z_H=0.3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "note: --set `z_H=0.3`: the params file sets `a3`, which `z_H` also enters; the file's value stays"
        ),
        "{}",
        stderr(&o)
    );
}

/// `--set` values are SI, like params files: one in the spec's units (mm for m) or an angle in
/// degrees is warned about, and still applied.
#[test]
fn eval_warns_about_set_values_in_other_units() {
    let scratch = tmpdir("cli", "eval_warns_about_set_values_in_other_units");
    let row = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0.2,0.3,0.05,0.5,0,0,1193.8,0\n";
    let (code, _, err) = eval_error(row, &["z_H=100"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: --set `z_H=100` is 1.000e3 times the spec's") && err.contains("SI"), "{err}");
    let (code, _, err) = eval_error(row, &["z_H=0.12"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "a real design change is not a slip: {err}");
    // Damping and stiffness are swept over decades when sizing: never judged a slip.
    let input = scratch.file("passive.csv", row);
    for set in ["k_alpha=100", "b_alpha=1e-6", "b_phi=50"] {
        let o = gyrodyn(&["eval", "specs/passive_gimbal.yaml", "--input", &s(&input), "--set", set]);
        assert!(o.status.success() && !stderr(&o).contains("warning"), "{set}: {}", stderr(&o));
    }
    // One parameter set twice is refused (the last had won silently), naming both.
    let (code, _, err) = eval_error(row, &["m_H=1", "m_H=2"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--set `m_H=2`: `m_H` is already set by --set `m_H=1`"), "{err}");
    // An angle in degrees: 20 rad for a 20 degree tilt (tilted_mount's tilt is 20 deg).
    let row2 = "theta,theta_dot,theta_ddot,phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0,0,0,0,0,0,0,0,0,0,0,0\n";
    let input = scratch.file("tilted.csv", row2);
    let o = gyrodyn(&["eval", "specs/tilted_mount.yaml", "--input", &s(&input), "--set", "tilt=20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: --set `tilt=20`: 20 rad is more than a full turn"), "{}", stderr(&o));
    for small in ["tilt=0.35", "tilt=0.001"] {
        let o = gyrodyn(&["eval", "specs/tilted_mount.yaml", "--input", &s(&input), "--set", small]);
        assert!(!stderr(&o).contains("warning"), "{small}: {}", stderr(&o));
    }
    // A state outside the spec's limits (phi in degrees): warned at its line, still evaluated.
    let row3 = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0,0,0,0,0,0,0,0\n20,0,0,0,0,0,0,0,0\n";
    let (code, out, err) = eval_error(row3, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 3, "{out}");
    assert!(err.contains(":3: row 2: `phi` reaches 20.00 rad, outside the spec's limits -0.7854..0.7854 rad"), "{err}");
}

fn eval_error(csv: &str, set: &[&str]) -> (i32, String, String) {
    let scratch = tmpdir("cli", "eval_error");
    let input = scratch.file(&format!("bad{}.csv", csv.len()), csv);
    let mut args = vec!["eval", "specs/single_gyro.yaml", "--input"];
    let p = input.display().to_string();
    args.push(&p);
    for s in set {
        args.push("--set");
        args.push(s);
    }
    let o = gyrodyn(&args);
    (o.status.code().unwrap_or(-1), stdout(&o), stderr(&o))
}

#[test]
fn eval_rejects_bad_csv_clearly_and_writes_nothing() {
    let good = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n";
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "the file is empty"),
        (
            "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dott,gamma_ddot\n0,0,0,0,0,0,0,0,0\n".into(),
            "missing column `gamma_dot`",
        ),
        (format!("{good}0,0,0,0,0,0,0,0,0\n0,0,x1,0,0,0,0,0,0\n"), "row 2, column `phi_ddot`: `x1` is not a number"),
        (format!("{good}0,0,0,0,0,0,0,0,NaN\n"), "row 1, column `gamma_ddot`: `NaN` is not finite"),
        (format!("{good}0,0,0,0,0,0,0,0,0\n0,0,0\n"), "row 2 has 3 fields but the header has 9"),
        (format!("phi,phi,{}", &good[4..]), "appears twice"),
    ];
    for (csv, msg) in cases {
        let (code, out, err) = eval_error(&csv, &[]);
        assert_eq!(code, 2, "{err}");
        assert!(out.is_empty(), "stdout must stay empty on failure: {out}");
        assert!(err.contains(msg), "expected `{msg}` in: {err}");
    }
    let (code, out, err) = eval_error(&format!("{good}0,0,0,0,0,0,0,0,0\n"), &["z_h=0.1"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(err.contains("no parameter `z_h`") && err.contains("did you mean `z_H`"), "{err}");
    let (code, _, err) = eval_error(&format!("{good}0,0,0,0,0,0,0,0,0\n"), &["a1=3"]);
    assert_eq!(code, 2);
    assert!(err.contains("`a1` is a group: set it under `groups:`"), "{err}");
    let (code, _, err) = eval_error(&format!("{good}0,0,0,0,0,0,0,0,0\n"), &["alpha=1"]);
    assert_eq!(code, 2);
    assert!(err.contains("`alpha` is a coordinate"), "{err}");
    let (code, _, err) = eval_error(&format!("{good}0,0,0,0,0,0,0,0,0\n"), &["alpha_dot=1"]);
    assert_eq!(code, 2);
    assert!(err.contains("`alpha_dot` is coordinate `alpha`'s rate"), "{err}");
    let (code, _, err) = eval_error(&format!("{good}0,0,0,0,0,0,0,0,0\n"), &["z_H"]);
    assert_eq!(code, 2);
    assert!(err.contains("expected NAME=VALUE"), "{err}");
    // A torque that is not finite names its row and what made it so: an override whose torque
    // the spec's own values keep finite (had said only "the state or a parameter"), or else the
    // state.
    let state = format!("{good}0.1,0.2,0.3,0.1,0.2,0.3,0,1000,0\n");
    let (code, out, err) = eval_error(&state, &["z_H=1e154"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains(":2: error: row 1: tau_phi is NaN (the parameter values are too large for f64 arithmetic: with the spec's own values the torques here are finite; check --set z_H=1e154)"),
        "{err}"
    );
    let (code, _, err) = eval_error(&format!("{good}0.1,1e200,1e200,0.1,0.2,0.3,0,1000,0\n"), &["z_H=0.1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("row 1: tau_alpha is inf (the state or a parameter is too large for f64 arithmetic)"),
        "{err}"
    );
}

#[test]
fn overrides_that_break_the_physics_are_refused() {
    let scratch = tmpdir("cli", "overrides_that_break_the_physics_are_refused");
    let row = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0,0,0,0,0,0,0,0,0\n";
    let cases = [
        ("m_H=-1", "--set `m_H=-1`: the spec's `head.mass`", "a mass must be positive, found -1 kg (from `m_H`)"),
        ("b_phi=-0.1", "--set `b_phi=-0.1`: the spec's `head.dofs[0].damping`", "damping must not be negative"),
        ("I_Gxx=1", "--set `I_Gxx=1`: the spec's `gyroscopes[0].cage.inertia`", "violate the triangle inequality"),
    ];
    for (set, place, what) in cases {
        let (code, out, err) = eval_error(row, &[set]);
        assert_eq!(code, 2, "{err}");
        assert!(out.is_empty(), "{out}");
        assert!(err.contains(place) && err.contains("(line ") && err.contains(what), "{set}: {err}");
    }
    // An override refused because it is in the spec's units (g mm^2 typed as SI) says so with
    // the refusal: the unit warning had been dropped when the override was refused (helper-77).
    let (code, _, err) = eval_error(row, &["I_Gxx=142392.58"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.starts_with("warning: --set `I_Gxx=142392.58` is 1.000e9 times the spec's")
            && err.contains("--set values are SI")
            && err.contains("error: --set `I_Gxx=142392.58`: the spec's `gyroscopes[0].cage.inertia`"),
        "{err}"
    );
    // A harmless override of the same parameter passes.
    let (code, _, err) = eval_error(row, &["m_H=2"]);
    assert_eq!(code, 0, "{err}");
    // The same check for a params file, at the file's key.
    let p = scratch.file("negative-mass.yaml", "parameters:\n  z_H: 0.08\n  m_G: 0\n");
    let input = scratch.file("row.csv", row);
    let eval_with = |params: &std::path::Path| {
        let (input, params) = (input.display().to_string(), params.display().to_string());
        gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &input, "--params", &params])
    };
    let o = eval_with(&p);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(stdout(&o).is_empty());
    assert!(
        err.contains("negative-mass.yaml:3:3: error: at `parameters.m_G`")
            && err.contains("`gyroscopes[0].cage.mass`")
            && err.contains("must be positive"),
        "{err}"
    );
    // And a params file's value in the spec's units is warned about before it is refused.
    let o = eval_with(&scratch.file("gmm2.yaml", "parameters:\n  I_Gxx: 142392.58\n"));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let (warning, error) =
        (err.find("gmm2.yaml:2: parameters.I_Gxx = 1.4239258e5 is"), err.find("error: at `parameters.I_Gxx`"));
    assert!(warning.is_some() && error.is_some() && warning < error, "{err}");
}

/// A product of inertia moved toward zero or across it is an ordinary design change, not a unit
/// slip (`I_Gxy=1e-9` had drawn "--set values are SI"); one in the spec's units breaks the
/// tensor's check, which asks about units.
#[test]
fn a_product_of_inertia_override_is_not_judged_by_its_spec_value() {
    let scratch = tmpdir("cli", "a_product_of_inertia_override_is_not_judged_by_its_spec_value");
    let header = ["psi", "theta", "phi", "alpha"]
        .iter()
        .flat_map(|c| [c.to_string(), format!("{c}_dot"), format!("{c}_ddot")])
        .collect::<Vec<_>>()
        .join(",");
    let input = scratch.file("states.csv", format!("{header}\n0.1,0.2,0.3,0.1,0.2,0.3,0.1,0.2,0.3,0.1,0.2,0.3\n"));
    let run =
        |set: &str| gyrodyn(&["eval", "specs/cad_tensor.yaml", "--input", &input.display().to_string(), "--set", set]);
    for set in ["I_Gxy=1e-9", "I_Gxy=-2e-6", "I_Hxz=0"] {
        let o = run(set);
        assert!(o.status.success(), "{set}: {}", stderr(&o));
        assert!(!stderr(&o).contains("warning"), "{set}: {}", stderr(&o));
    }
    let o = run("I_Hxz=512034.9");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("must be positive semidefinite")
            && stderr(&o).contains("check the entries and their units"),
        "{}",
        stderr(&o)
    );
    // A diagonal moment is still judged: 1e9 times the spec's is a slip.
    let o = run("I_Gxx=142392.58");
    assert!(stderr(&o).contains("warning: --set `I_Gxx=142392.58` is 1.000e9 times"), "{}", stderr(&o));
}

/// Zero states in, zero rows out (a batch of states may be empty; `replay` refuses such a file
/// because a motion needs two samples for its time step).
#[test]
fn header_only_csv_gives_header_only_output() {
    let scratch = tmpdir("cli", "header_only_csv_gives_header_only_output");
    let input =
        scratch.file("header.csv", "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n");
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &input.display().to_string()]);
    assert!(o.status.success());
    assert_eq!(stdout(&o), "tau_phi,tau_alpha,tau_gamma\n");
}

#[test]
fn bad_spec_names_file_line_and_key_with_exit_code_2() {
    let scratch = tmpdir("cli", "bad_spec_names_file_line_and_key_with_exit_code_2");
    let text = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap().replace("mass: m_H", "mas: m_H");
    let line = text.lines().position(|l| l.trim_start().starts_with("mas: m_H")).unwrap() + 1;
    let spec = scratch.file("typo.yaml", &text);
    let o = gyrodyn(&["derive", &spec.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains(&format!("typo.yaml:{line}:3: error: at `head.mas`: unknown key `mas`")), "{err}");
    assert!(!err.contains("never used"), "no echo warnings: {err}");
    assert!(err.contains("did you mean `mass`"), "{err}");
    assert!(stdout(&o).is_empty());
    let o = gyrodyn(&["derive", "specs/does_not_exist.yaml"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("specs/does_not_exist.yaml") && err.contains("cannot read the spec"), "{err}");
    assert!(stdout(&o).is_empty());
    let o = gyrodyn(&["derive"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("required arguments were not provided") && err.contains("<SPEC>"), "{err}");
    assert!(stdout(&o).is_empty());
}

/// A closed stderr (`gyrodyn derive x.yaml 2>&1 >/dev/null | true`) is not a panic: the message
/// is lost, the exit code still says what happened.
#[test]
fn a_closed_stderr_does_not_panic() {
    let scratch = tmpdir("cli", "a_closed_stderr_does_not_panic");
    let spec = scratch.file("bad-for-closed-stderr.yaml", "gyroscopes: 1\n");
    for (args, code) in
        [(vec!["derive", spec.to_str().unwrap()], 2), (vec!["eval", "specs/single_gyro.yaml", "--set", "nosuch=1"], 2)]
    {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_gyrodyn"))
            .args(&args)
            .current_dir(root())
            .stdout(std::process::Stdio::null())
            .stderr(writer)
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(code), "{args:?}: {status:?} (101 is a panic)");
    }
}

/// `emit` options that only `--all` reads are refused without it (they were ignored), and a specs
/// directory that cannot be read is a file error (exit 1), not invalid input.
#[test]
fn emit_refuses_options_it_would_ignore() {
    for flag in ["--out", "--specs"] {
        let o = gyrodyn(&["emit", "specs/single_gyro.yaml", flag, "/tmp/nowhere"]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
        assert!(stderr(&o).contains(&format!("error: {flag} goes with --all")), "{}", stderr(&o));
        assert!(stdout(&o).is_empty());
    }
    let o = gyrodyn(&["emit", "--all", "--specs", "/nonexistent-specs", "--out", "/tmp/gyrodyn-never-written"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error: cannot read the specs directory /nonexistent-specs"), "{}", stderr(&o));
    assert!(!std::path::Path::new("/tmp/gyrodyn-never-written").exists());
}

/// `emit --all` replaces the crate's files only once every one is written: a file it cannot
/// write (here a directory in its place) leaves the output as it was, with no staged file left
/// behind (helper-55: lib.rs had been replaced, naming modules that were not).
#[test]
fn emit_all_writes_every_file_or_none() {
    let out = tmpdir("cli", "emit-all-none");
    std::fs::create_dir_all(out.join("single_gyro.rs")).unwrap();
    let o = gyrodyn(&["emit", "--all", "--out", &out.display().to_string()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("single_gyro.rs: it is a directory; nothing was written"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("single_gyro.rs")], "{left:?}");
    std::fs::remove_dir(out.join("single_gyro.rs")).unwrap();
    let o = gyrodyn(&["emit", "--all", "--out", &out.display().to_string()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("lib.rs").is_file() && out.join("single_gyro.rs").is_file());
    assert!(
        !std::fs::read_dir(&out).unwrap().any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".gyrodyn-new"))
    );
}

/// `emit --all` removes the files it generated from a spec that is gone (deleted or renamed),
/// and keeps the others: the sync test had gone on failing after its own refresh command, which
/// left `tilted_mount.rs` behind once its spec was deleted (helper-72).
#[test]
fn emit_all_removes_what_a_deleted_spec_generated() {
    let out = tmpdir("cli", "emit-all-stale");
    let o = gyrodyn(&["emit", "--all", "--out", &s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let kept = std::fs::read_to_string(out.join("single_gyro.rs")).unwrap();
    std::fs::write(out.join("deleted_spec.rs"), kept.replace("specs/single_gyro.yaml", "specs/deleted_spec.yaml"))
        .unwrap();
    std::fs::write(out.join("mine.rs"), "//! hand-written\n").unwrap();
    std::fs::write(out.join("notes.txt"), gyrodyn_emit::GENERATED_MARK).unwrap();
    let o = gyrodyn(&["emit", "--all", "--out", &s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let said = format!("{}{}", stdout(&o), stderr(&o));
    assert!(said.contains("deleted_spec.rs (generated from a spec that is no longer in specs)"), "{said}");
    assert!(!out.join("deleted_spec.rs").exists());
    assert!(out.join("mine.rs").is_file() && out.join("notes.txt").is_file() && out.join("single_gyro.rs").is_file());
    assert!(!said.contains("mine.rs"), "{said}");
}

/// A spec that is no regular file (a device, a pipe) is refused at once: `/dev/zero` had been
/// read without end (7.8 GB in 20 s under the macro), a FIFO waited forever (helper-51).
#[cfg(unix)]
#[test]
fn a_spec_that_is_not_a_regular_file_is_refused() {
    for dev in ["/dev/zero", "/dev/null"] {
        let o = gyrodyn(&["derive", dev]);
        assert_eq!(o.status.code(), Some(1), "{dev}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{dev}: error: the spec is not a regular file")), "{}", stderr(&o));
    }
    // A directory is said to be one (helper-53: it had been "a device, a pipe?").
    let o = gyrodyn(&["derive", &s(&root().join("specs"))]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("specs: error: the spec is a directory, not a YAML file"), "{}", stderr(&o));
}

/// A coordinate may not be read as the CSV files' time column, which is `time` in any case or,
/// without one, `t` (helper-50: `Time` and `t` had been taken from the time column silently).
#[test]
fn a_coordinate_named_like_the_time_column_is_refused() {
    let scratch = tmpdir("cli", "a_coordinate_named_like_the_time_column_is_refused");
    let text = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap();
    for name in ["time", "Time", "TIME", "t"] {
        let spec = scratch
            .file(&format!("coord-{name}.yaml"), text.replace("coordinate: alpha", &format!("coordinate: {name}")));
        let o = gyrodyn(&["derive", &s(&spec)]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("coordinate name `{name}` clashes with the time column")),
            "{}",
            stderr(&o)
        );
    }
    for name in ["tau", "time_x", "times", "t2"] {
        let spec = scratch
            .file(&format!("coord-{name}.yaml"), text.replace("coordinate: alpha", &format!("coordinate: {name}")));
        let o = gyrodyn(&["derive", &s(&spec)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
}

/// `emit --all` refuses a specs directory it would turn into a crate that does not compile, and
/// writes nothing: no spec at all (an empty lib.rs over the crate's), a file name that is no
/// module name, two files that make the same module (helper-49: all had been written, exit 0).
#[test]
fn emit_all_refuses_specs_that_make_no_crate() {
    let spec = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap();
    let cases: [(&[&str], &str); 7] = [
        (&[], "holds no `*.yaml` spec: nothing to generate"),
        (&["fn.yaml"], "fn.yaml: its name `fn` cannot be a module of the generated crate"),
        (&["gen.yaml"], "gen.yaml: its name `gen` cannot be a module"),
        (&["1abc.yaml"], "1abc.yaml: its name `1abc` cannot be a module"),
        (&["my spec.yaml"], "my spec.yaml: its name `my spec` cannot be a module"),
        (&["lib.yaml"], "lib.yaml: its name `lib` is the generated crate's own lib.rs"),
        (&["a-b.yaml", "a_b.yaml"], "would both be module `a_b` (a_b.rs) of the generated crate"),
    ];
    for (n, (names, expected)) in cases.iter().enumerate() {
        let scratch = tmpdir("cli", &format!("emit-all-refused-{n}"));
        let dir = &scratch.join("specs");
        std::fs::create_dir_all(dir).unwrap();
        for name in *names {
            std::fs::write(dir.join(name), &spec).unwrap();
        }
        let out = dir.parent().unwrap().join("generated");
        let o = gyrodyn(&["emit", "--all", "--specs", &s(dir), "--out", &s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{names:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{names:?}: {}", stderr(&o));
        if names.len() == 2 {
            // Both files named where they are (the first had been said to be in `specs/`, the
            // default directory, whatever `--specs` was).
            let (a, b) = (dir.join("a_b.yaml"), dir.join("a-b.yaml"));
            assert!(stderr(&o).contains(&format!("{} and {} would both", s(&a), s(&b))), "{}", stderr(&o));
        }
        assert!(!out.exists(), "{names:?}: {} was written", out.display());
    }
}

/// A CSV over 512 MiB is refused before it is read, as a resource limit (exit 3), saying what to
/// do (a sparse file: nothing is written to disk).
#[test]
fn a_csv_over_the_size_limit_is_refused_before_it_is_read() {
    let scratch = tmpdir("cli", "csv-size-limit");
    let big = scratch.join("big.csv");
    std::fs::File::create(&big).unwrap().set_len((512 << 20) + 1).unwrap();
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&big)]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "big.csv is 536870913 bytes, over the limit of 536870912 bytes: split it into files under that size and run each"
        ),
        "{}",
        stderr(&o)
    );
    // A device or a pipe has no size to check first: read up to the limit, not without end
    // (/dev/zero had grown until memory ran out: helper-68).
    if Path::new("/dev/zero").exists() {
        let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", "/dev/zero"]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        assert!(stderr(&o).contains("/dev/zero is over the limit of 536870912 bytes: split it"), "{}", stderr(&o));
    }
    // Invalid UTF-8 is located on its line however the lines end (a lone \r had not counted).
    let cr = scratch.file("cr.csv", b"phi,phi_dot\r0,0\r0,\xff\r".as_slice());
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&cr)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cr.csv:3: error: the file is not valid UTF-8 text"), "{}", stderr(&o));
}

/// A wheel left out of eval's file spins at the spec's nominal rate (as in replay): the same
/// torques as its columns written out with that rate, and a note; it may be given by its rate
/// alone; its angle alone is still an error, and a coordinate without a nominal rate cannot be
/// left out.
#[test]
fn eval_runs_an_omitted_wheel_at_its_nominal_rate() {
    let rate = 11400.0 * std::f64::consts::PI / 30.0;
    let full = format!(
        "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0.2,0.3,0.05,0.5,-1,0,{rate},0\n"
    );
    let (code, with, err) = eval_error(&full, &[]);
    assert_eq!(code, 0, "{err}");
    let (code, without, err) =
        eval_error("phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot\n0.1,0.2,0.3,0.05,0.5,-1\n", &[]);
    assert_eq!(code, 0, "{err}");
    // (The nominal rate is the spec's exact rpm in rad/s; the written one rounds it.)
    let nums = |t: &str| -> Vec<f64> { t.lines().nth(1).unwrap().split(',').map(|x| x.parse().unwrap()).collect() };
    for (a, b) in nums(&without).iter().zip(nums(&with)) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{without} against {with}");
    }
    assert!(err.contains("`gamma` spins at the spec's nominal rate 1193.8052 rad/s"), "{err}");
    // Given by its rate alone, as replay takes it (its acceleration 0 unless given: helper-74).
    let (code, by_rate, err) = eval_error(
        &format!("phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma_dot\n0.1,0.2,0.3,0.05,0.5,-1,{rate}\n"),
        &[],
    );
    assert_eq!((code, &by_rate), (0, &with), "{err}");
    let (code, accelerating, err) = eval_error(
        &format!(
            "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma_dot,gamma_ddot\n0.1,0.2,0.3,0.05,0.5,-1,{rate},5\n"
        ),
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert_ne!(nums(&accelerating)[2], nums(&with)[2], "gamma_ddot is read");
    // Its angle without its rate and acceleration is still an error.
    let (code, _, err) =
        eval_error("phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma\n0.1,0.2,0.3,0.05,0.5,-1,0\n", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing columns `gamma_dot`, `gamma_ddot`"), "{err}");
    assert!(err.contains("(or `gamma_dot` alone, or none of them: the nominal speed)"), "{err}");
    let (code, _, err) = eval_error("phi,phi_dot,phi_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0.2,0.3,0,1,0\n", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`alpha`"), "{err}");
}

/// Writes `head_roll` as a motion file `name` in `dir`: `rows` samples 2 ms apart.
fn head_roll_csv(dir: &Scratch, name: &str, amplitude: f64, rows: usize) -> PathBuf {
    dir.file(name, head_roll_text(amplitude, rows, false))
}

/// Runs `replay SPEC --free alpha --with-states` (extra arguments appended) and checks the
/// written gimbal angle against the single gyroscope's gimbal equation as printed in the README
/// plus a return spring, `a5 alpha_ddot - I_Wzz cos(alpha) phi_dot gamma_dot - a2 sin(alpha)
/// cos(alpha) phi_dot^2 + b_alpha alpha_dot + k_alpha (alpha - rest) = 0` with the exact head
/// motion, integrated here by a fine RK4 (`b`, `k`, `rest` as given; the inertias from the spec). With `--stops`
/// among `extra`, the reference stops at the spec's gimbal limits by its own rule: at rest at the
/// stop while the equation's acceleration there points outward, and the written `tau_alpha` while
/// held is the torque that holds it, `-(I_Wzz cos(alpha) phi_dot gamma_dot + a2 sin(alpha)
/// cos(alpha) phi_dot^2 - k (alpha - rest))` (free, it is zero). Returns the peak angle and the command's
/// stderr.
fn check_free_gimbal(
    spec: &str,
    input: &Path,
    extra: &[&str],
    amplitude: f64,
    b: f64,
    k: f64,
    rest: f64,
) -> (f64, String) {
    let inp = s(input);
    let mut args = vec!["replay", spec, "--motion", &inp, "--derivatives", "none", "--free", "alpha", "--with-states"];
    args.extend(extra);
    let o = gyrodyn(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("`alpha` is free"), "{}", stderr(&o));
    let csv = Csv::parse(&stdout(&o));
    let (rows, col) = (&csv.rows, |n: &str| csv.index(n));
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    // The note says what acts on it: the spec's damping, and its spring where it has one (it had
    // named a spring on every free gimbal: helper-74).
    let acts = if m.coords[1].stiffness.is_some() {
        "(the spec's damping and spring on it act)"
    } else {
        "(the spec's damping on it acts; it has no spring)"
    };
    assert!(m.coords[1].damping.is_some() && stderr(&o).contains(acts), "{spec}: {}", stderr(&o));
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let a2 = v("I_Gzz") + v("I_Wzz") - v("I_Gxx") - v("I_Wxx");
    let a5 = v("I_Gyy") + v("I_Wxx");
    let (iw, rate) = (v("I_Wzz"), m.coords[2].nominal_rate.unwrap());
    let drive = |t: f64, a: f64| {
        let (_, pd, _) = head_roll(amplitude, t);
        iw * a.cos() * pd * rate + a2 * a.sin() * a.cos() * pd * pd
    };
    let f = |t: f64, a: f64, ad: f64| (ad, (drive(t, a) - b * ad - k * (a - rest)) / a5);
    let stops = extra.contains(&"--stops");
    let e: f64 = extra.iter().position(|a| *a == "--restitution").map_or(0.0, |i| extra[i + 1].parse().unwrap());
    let (lo, hi) = if stops { m.coords[1].limits.unwrap() } else { (f64::NEG_INFINITY, f64::INFINITY) };
    let (mut a, mut ad, h) = (0.0f64, 0.0f64, 1e-5);
    let (mut worst, mut peak, mut held_samples) = (0.0f64, 0.0f64, 0usize);
    let mut held = false;
    for i in 0..=(rows.len() - 1) * 200 {
        let t = i as f64 * h;
        if held && f(t, a, 0.0).1 * a.signum() < 0.0 {
            held = false;
        }
        if i % 200 == 0 {
            let r = &rows[i / 200];
            assert!((r[col("time")] - t).abs() < 1e-9);
            worst = worst.max((r[col("alpha")] - a).abs());
            peak = peak.max(a.abs());
            let stop_load = if held { -(drive(t, a) - k * (a - rest)) } else { 0.0 };
            let tau = r[col("tau_alpha")];
            let scale = drive(t, hi.min(1.0)).abs().max(1e-3);
            // (Bouncing stops: where the bounces die out, within a milli-radian of the stop, one
            // side may be at rest while the other still bounces; the angles agree, the torque -
            // the stop's load, or none in flight - need not.)
            let settling = e > 0.0 && (a > hi - 1e-3 || a < lo + 1e-3);
            assert!(settling || (tau - stop_load).abs() < 1e-6 * scale, "at {t}: tau_alpha {tau} against {stop_load}");
            held_samples += held as usize;
        }
        if held {
            continue;
        }
        let step = |t: f64, a: f64, ad: f64, h: f64| {
            let k1 = f(t, a, ad);
            let k2 = f(t + h / 2.0, a + h / 2.0 * k1.0, ad + h / 2.0 * k1.1);
            let k3 = f(t + h / 2.0, a + h / 2.0 * k2.0, ad + h / 2.0 * k2.1);
            let k4 = f(t + h, a + h * k3.0, ad + h * k3.1);
            (
                a + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
                ad + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
            )
        };
        let (a0, ad0) = (a, ad);
        (a, ad) = step(t, a, ad, h);
        if a > hi || a < lo {
            let stop = a.clamp(lo, hi);
            if e == 0.0 {
                (a, ad, held) = (stop, 0.0, true);
                continue;
            }
            // A bounce: the contact found by bisection on the step's length, the velocity
            // there reversed and scaled by the restitution, the rest of the step from there; or
            // at rest when the push toward the stop ends the bounces that follow within 1 ms
            // (their total time is 2 e v / (a (1 - e))).
            let (mut lo_h, mut hi_h) = (0.0, h);
            for _ in 0..60 {
                let mid = 0.5 * (lo_h + hi_h);
                if (step(t, a0, ad0, mid).0 - stop) * stop.signum() > 0.0 {
                    hi_h = mid;
                } else {
                    lo_h = mid;
                }
            }
            let vc = step(t, a0, ad0, hi_h).1;
            let tc = t + hi_h;
            let toward = f(tc, stop, -e * vc).1 * stop.signum();
            let settles = toward > 0.0 && e < 1.0 && 2.0 * e * vc.abs() <= 1e-3 * toward * (1.0 - e);
            if settles {
                (a, ad, held) = (stop, 0.0, true);
            } else {
                (a, ad) = step(tc, stop, -e * vc, h - hi_h);
            }
        }
    }
    // (Bounces never reset the error as a hold does: the integrator's budget, 1e-3 of the run's
    // phase, is the bound there; scipy's DOP853 with stop events puts 0.5 within 5e-6 rad of its
    // answer and elastic stops, 35 bounces in 2 s, within 2e-4.)
    let tol = 1e-4;
    assert!(
        worst < tol * (peak + 1e-3),
        "{spec} {extra:?}: gimbal angle against the gimbal equation: {worst:e} of {peak}"
    );
    assert!(!stops || held_samples > 0 || e > 0.0, "the reference never reached a stop");
    (peak, stderr(&o))
}

/// `replay --free` on a spring-centred, damped gimbal on a compliant neck
/// (specs/passive_gimbal.yaml): the gimbal angle follows the gimbal equation with the spec's
/// `b_alpha` and `k_alpha` over 2 s (six periods of its 2.9 Hz natural frequency); the spring
/// holds the cage near its quasi-static deflection `I_Wzz gamma_dot phi_dot / k_alpha` (0.35 rad)
/// and within its stops, and with `k_alpha = 0` the same motion swings it several times as far;
/// the written torques are the Newton–Euler oracle's (which adds `k q` itself), the head's
/// including the neck's `k_phi phi`.
#[test]
fn replay_free_integrates_a_spring_centred_gimbal() {
    let scratch = tmpdir("cli", "replay_free_integrates_a_spring_centred_gimbal");
    let spec = "specs/passive_gimbal.yaml";
    let input = head_roll_csv(&scratch, "free-spring.csv", 0.2, 1001);
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (peak, err) = check_free_gimbal(spec, &input, &[], 0.2, v("b_alpha"), v("k_alpha"), 0.0);
    let quasi_static = v("I_Wzz") * m.coords[2].nominal_rate.unwrap() * 0.2 * std::f64::consts::PI / v("k_alpha");
    assert!((peak / quasi_static - 1.0).abs() < 0.25, "peak {peak} against the quasi-static {quasi_static}");
    assert!(!err.contains("leaves its limits"), "{err}");
    let pf = s(&scratch.file("free-nospring.yaml", "parameters: {k_alpha: 0}\n"));
    let (loose, _) = check_free_gimbal(spec, &input, &["--params", &pf], 0.2, v("b_alpha"), 0.0, 0.0);
    assert!(loose > 3.0 * peak, "without its spring the gimbal swings further: {loose} against {peak}");
    // A stiff, undamped spring (1,064 rad/s): the steps are sized for accuracy over the run, not
    // only stability (at h r = 0.5 its phase had drifted by a third of its swing over 6 s).
    let stiff = s(&scratch.file("free-stiff.yaml", "parameters: {k_alpha: 100, b_alpha: 0}\n"));
    let (peak, err) = check_free_gimbal(spec, &input, &["--params", &stiff], 0.2, 0.0, 100.0, 0.0);
    assert!(peak > 1e-4 && !err.contains("warning"), "{peak}: {err}");
    // A heavily damped cage (b_alpha 1, a decay at 1.1e4 per second): integrated by Radau IIA at
    // the motion's steps where RK4 had needed 4 M steps for 2 s, and it follows the equation as
    // closely (the reference's RK4 at 10 us steps resolves the decay).
    let damped = s(&scratch.file("free-damped.yaml", "parameters: {b_alpha: 1}\n"));
    let (peak, err) = check_free_gimbal(spec, &input, &["--params", &damped], 0.2, 1.0, v("k_alpha"), 0.0);
    assert!(peak > 1e-3 && err.contains("Radau IIA") && !err.contains("warning"), "{peak}: {err}");
    // A spring at rest away from upright (`alpha_0`, rad in a params file): the cage swings about
    // its rest angle; at rest beyond the +30° stop the spring preloads it against the stop, and
    // the gyroscopic torque of the head's swing pulls it off and back by the reference's rule.
    let preload = s(&scratch.file("free-rest.yaml", "parameters: {alpha_0: 0.15}\n"));
    let (peak, err) = check_free_gimbal(spec, &input, &["--params", &preload], 0.2, v("b_alpha"), v("k_alpha"), 0.15);
    assert!(peak > 0.35 && !err.contains("warning"), "{peak}: {err}");
    // Far too stiff is refused at once; a runaway (a negative spring from a params file's groups)
    // is an error, not a written motion.
    for (name, text, why) in [
        ("free-rigid.yaml", "parameters: {k_alpha: 1e9}\n", "too stiff for this integrator"),
        ("free-negative.yaml", "groups: {k_alpha: -1}\n", "the free motion diverged: `alpha` moves at"),
    ] {
        let p = s(&scratch.file(name, text));
        let o = gyrodyn(&[
            "replay",
            spec,
            "--motion",
            &s(&input),
            "--derivatives",
            "none",
            "--free",
            "alpha",
            "--params",
            &p,
        ]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(why) && stdout(&o).is_empty(), "{name}: {}", stderr(&o));
    }
    // A faster head swing (0.45 rad: quasi-static 0.78 rad) drives it into its ±30° stops, where
    // the spring's pull decides, with the gyroscopic torque, when it leaves them.
    let fast = head_roll_csv(&scratch, "free-spring-stops.csv", 0.45, 1001);
    let against = s(&scratch.file("free-rest-stop.yaml", "parameters: {alpha_0: 0.7}\n"));
    let extra = ["--params", &against, "--stops"];
    let (peak, err) = check_free_gimbal(spec, &fast, &extra, 0.45, v("b_alpha"), v("k_alpha"), 0.7);
    assert!((peak - 30f64.to_radians()).abs() < 1e-12 && err.contains("reaches its stops"), "{peak}: {err}");
    let (peak, err) = check_free_gimbal(spec, &fast, &["--stops"], 0.45, v("b_alpha"), v("k_alpha"), 0.0);
    assert!((peak - 30f64.to_radians()).abs() < 1e-12 && err.contains("reaches its stops"), "{peak}: {err}");
    // Stops that give back half the contact speed, and elastic ones: the reference bounces by
    // the same rule.
    for e in ["0.5", "1"] {
        let extra = ["--stops", "--restitution", e];
        let (peak, err) = check_free_gimbal(spec, &fast, &extra, 0.45, v("b_alpha"), v("k_alpha"), 0.0);
        assert!(peak <= 30f64.to_radians() + 1e-12 && err.contains("a bounce each"), "{e}: {peak}: {err}");
    }
    let o =
        gyrodyn(&["replay", spec, "--motion", &s(&input), "--derivatives", "none", "--free", "alpha", "--with-states"]);
    let text = stdout(&o);
    let csv = Csv::parse(&text);
    let col = |n: &str| csv.index(n);
    let names = ["phi", "alpha", "gamma"];
    let params = m.param_values();
    let mut spring_share = 0.0f64;
    for i in (0..csv.rows.len()).step_by(50) {
        let r = &csv.rows[i];
        let (q, qd, qdd) = (csv.pick(i, &names, ""), csv.pick(i, &names, "_dot"), csv.pick(i, &names, "_ddot"));
        let want = oracle::inverse_dynamics(m, &params, &q, &qd, &qdd).unwrap();
        let scale = want.iter().map(|x| x.abs()).fold(1e-3, f64::max);
        for (k, n) in names.iter().enumerate() {
            let got = r[col(&format!("tau_{n}"))];
            assert!((want[k] - got).abs() < 1e-9 * scale, "{n} at t = {}: oracle {} vs {got}", r[0], want[k]);
        }
        assert!(r[col("tau_alpha")].abs() < 1e-9 * scale, "the free gimbal carries no torque: {r:?}");
        spring_share = spring_share.max((v("k_phi") * q[0]).abs() / scale);
    }
    assert!(spring_share > 0.1, "the neck's spring is a visible part of tau_phi: {spring_share}");
    // Identification from that run: the free gimbal's measured torque is zero, so its equation
    // alone fixes only its columns' ratios, and identify says so; with the head's equation the
    // springs come back (noise-free data: to 1e-6).
    let pick = |cols: &[&str]| -> String {
        let mut t = cols.join(",") + "\n";
        for line in text.lines().skip(1) {
            let r: Vec<&str> = line.split(',').collect();
            t += &(cols.iter().map(|c| r[col(c)]).collect::<Vec<_>>().join(",") + "\n");
        }
        t
    };
    let motion = scratch
        .file("ident-motion.csv", pick(&["time", "phi", "phi_dot", "phi_ddot", "alpha", "alpha_dot", "alpha_ddot"]));
    let measured = scratch.file("ident-measured.csv", pick(&["time", "tau_phi", "tau_alpha"]));
    let (mo, me) = (s(&motion), s(&measured));
    let ident = [
        "identify",
        spec,
        "--motion",
        &mo,
        "--measured",
        &me,
        "--derivatives",
        "none",
        "--max-lag",
        "0",
        "--no-offset",
    ];
    let o = gyrodyn(&[&ident[..], &["--coordinate", "alpha"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`tau_alpha` is zero in every measured file")
            && stderr(&o).contains("only equation fitted"),
        "{}",
        stderr(&o)
    );
    let out_file = scratch.file("ident-fitted.yaml", "");
    let of = s(&out_file);
    let o = gyrodyn(&[&ident[..], &["--output", &of]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("its columns' scale comes from the other equations"), "{}", stderr(&o));
    let fitted = std::fs::read_to_string(&out_file).unwrap();
    let entry = |name: &str| -> Option<f64> {
        let line = fitted.lines().find(|l| l.trim_start().starts_with(&format!("{name}:")))?;
        Some(line.split(':').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap())
    };
    let got = entry("k_alpha").unwrap_or_else(|| panic!("k_alpha in {fitted}"));
    assert!((got / v("k_alpha") - 1.0).abs() < 1e-6, "k_alpha: {got}\n{fitted}");
    // The spring's preload (zero at the spec's upright rest angle) is a group of its own.
    let preload = entry("k_alpha*alpha_0").unwrap_or_else(|| panic!("k_alpha*alpha_0 in {fitted}"));
    assert!(preload.abs() < 1e-9 * v("k_alpha"), "{preload}\n{fitted}");
    // The head's pure sine makes `phi_ddot = -pi^2 phi`: the neck's spring and the head's inertia
    // `a1` are one column there, so one is held (at its true value) and said so, the other fitted.
    let a1 = out.equations.groups.iter().position(|g| g.name == "a1").unwrap();
    let a1_value = out.equations.groups[a1].poly.eval(&|x| gyrodyn_deriver::eval::constant_value(&params, x));
    let (fit, held) = match entry("k_phi") {
        Some(k) => ((k, v("k_phi")), "a1"),
        None => ((entry("a1").unwrap(), a1_value), "k_phi"),
    };
    assert!((fit.0 / fit.1 - 1.0).abs() < 1e-6, "{fit:?} ({held} held)\n{fitted}");
    assert!(fitted.contains(&format!("# {held} held at")) && fitted.contains("not identifiable"), "{fitted}");
}

/// `replay --free`: a passive gimbal's answer to a prescribed head motion, checked two
/// independent ways. (1) The gimbal equation (`check_free_gimbal`) gives the same gimbal angle.
/// (2) The Newton–Euler oracle at the written states: no torque on the free coordinates (five
/// free gimbals on a three-axis head), the written torque on the others.
#[test]
fn replay_free_integrates_a_passive_gimbal() {
    let scratch = tmpdir("cli", "replay_free_integrates_a_passive_gimbal");
    let input = head_roll_csv(&scratch, "free-head.csv", 0.3, 301);
    // The spec's (zero) gimbal damping, and a strong one: b / a5 = 11,300 per second, beyond which
    // a fixed 1 ms RK4 step diverges (it is stable below 2.8 / rate).
    let (peak, err) = check_free_gimbal("specs/single_gyro.yaml", &input, &[], 0.3, 0.0, 0.0, 0.0);
    assert!(peak > 1.0, "the gimbal moves: {peak}");
    assert!(err.contains("leaves its limits"), "a free gimbal runs into its stops: {err}");
    // With --stops the same gimbal stops at ±30° and is held there while the head's rate pushes it.
    let (peak, err) = check_free_gimbal("specs/single_gyro.yaml", &input, &["--stops"], 0.3, 0.0, 0.0, 0.0);
    assert!((peak - 30f64.to_radians()).abs() < 1e-12, "held at the stop: {peak}");
    assert!(err.contains("reaches its stops") && !err.contains("leaves its limits"), "{err}");
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&input), "--stops"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--stops stops the --free coordinates") && stdout(&o).is_empty(), "{}", stderr(&o));
    // A free coordinate that starts (at rest at 0) outside its travel cannot be held by its stops.
    let spec = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap();
    let off = scratch.file("free-off.yaml", spec.replace("limits: [-30, 30]", "limits: [10, 30]"));
    let o = gyrodyn(&["replay", &s(&off), "--motion", &s(&input), "--free", "alpha", "--stops"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("starts at 0 (at rest), outside its limits") && stdout(&o).is_empty(),
        "{}",
        stderr(&o)
    );
    let pf = s(&scratch.file("free-b.yaml", "parameters: {b_alpha: 1.0}\n"));
    let (peak, _) = check_free_gimbal("specs/single_gyro.yaml", &input, &["--params", &pf], 0.3, 1.0, 0.0, 0.0);
    assert!(peak > 1e-3, "the damped gimbal moves: {peak}");
    // A params file that makes the free inertia negative is refused, not integrated.
    let neg = scratch.file("free-neg.yaml", "groups: {a5: -8.8e-5}\n");
    let o = gyrodyn(&[
        "replay",
        "specs/single_gyro.yaml",
        "--motion",
        &s(&input),
        "--derivatives",
        "none",
        "--free",
        "alpha",
        "--params",
        &s(&neg),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not positive definite"), "{}", stderr(&o));
    // (2) The five free gimbals of five_gyro under a prescribed three-axis head motion, against the oracle.
    let out = derive_file(&root().join("specs/five_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
    let free: Vec<&str> = names.iter().copied().filter(|n| n.starts_with("alpha")).collect();
    let prescribed: Vec<&str> =
        names.iter().copied().filter(|n| !n.starts_with("alpha") && !n.starts_with("gamma")).collect();
    assert!(free.len() >= 2 && !prescribed.is_empty(), "{names:?}");
    let mut csv =
        format!("time,{}\n", prescribed.iter().map(|n| format!("{n},{n}_dot,{n}_ddot")).collect::<Vec<_>>().join(","));
    for i in 0..=200 {
        let t = i as f64 * 0.005;
        let mut cells = vec![format!("{t:.3}")];
        for (k, _) in prescribed.iter().enumerate() {
            let (a, wk) = (0.2 / (k + 1) as f64, 2.0 + k as f64);
            cells.extend(
                [a * (wk * t).sin(), a * wk * (wk * t).cos(), -a * wk * wk * (wk * t).sin()]
                    .map(|x| format!("{x:.15e}")),
            );
        }
        csv += &(cells.join(",") + "\n");
    }
    let input = scratch.file("free-head3.csv", &csv);
    let p = s(&input);
    // Without and with --stops: with them, a gimbal held at its ±30° stop is prescribed (at rest
    // there) while the others stay free, and its torque is the stop's load.
    for stops in [false, true] {
        let mut args = vec!["replay", "specs/five_gyro.yaml", "--motion"];
        args.extend([p.as_str(), "--derivatives", "none", "--with-states"]);
        for f in &free {
            args.extend(["--free", f]);
        }
        if stops {
            args.push("--stops");
        }
        let o = gyrodyn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(stops, stderr(&o).contains("reaches its stops"), "{}", stderr(&o));
        let csv = Csv::parse(&stdout(&o));
        let col = |n: &str| csv.index(n);
        let params = m.param_values();
        let limit = 30f64.to_radians();
        let (mut held_and_free, mut held_rows) = (0usize, 0usize);
        for (i, r) in csv.rows.iter().enumerate() {
            let (q, qd, qdd) = (csv.pick(i, &names, ""), csv.pick(i, &names, "_dot"), csv.pick(i, &names, "_ddot"));
            let want = oracle::inverse_dynamics(m, &params, &q, &qd, &qdd).unwrap();
            let scale = want.iter().map(|x| x.abs()).fold(1e-3, f64::max);
            let held = |k: usize| stops && (q[k].abs() - limit).abs() < 1e-12 && qd[k] == 0.0;
            let n_held = (0..names.len()).filter(|&k| free.contains(&names[k]) && held(k)).count();
            held_rows += (n_held > 0) as usize;
            held_and_free += (n_held > 0 && n_held < free.len()) as usize;
            for (k, n) in names.iter().enumerate() {
                let got = r[col(&format!("tau_{n}"))];
                let expect = if free.contains(n) && !held(k) { 0.0 } else { want[k] };
                assert!((got - expect).abs() < 1e-9 * scale, "{n} at t = {}: {got} vs {expect}", r[0]);
                assert!((want[k] - got).abs() < 1e-9 * scale, "{n}: oracle {} vs {got}", want[k]);
                assert!(q[k].abs() <= limit + 1e-12 || !stops || !free.contains(n), "{n} beyond its stop: {}", q[k]);
            }
        }
        assert_eq!(
            stops,
            held_and_free > 0,
            "rows with some gimbals held and others free: {held_and_free} of {held_rows}"
        );
    }
}

/// An inelastic stop's hold is located within its step, at both ends: the contact (the time held
/// counts from it) and the release (found by bisection, as a bouncing stop's contact is). So the
/// same head roll sampled at 200 Hz (5 ms intervals, 1 ms steps) and at 20 kHz (0.05 ms) gives
/// single_gyro's held gimbal the same motion to 1e-8 rad and the same time held; with the release
/// checked only at each step's start the coarse run had been 6e-5 rad off and held 2 ms longer.
#[test]
fn a_stops_hold_is_resolved_within_the_step() {
    let scratch = tmpdir("cli", "a_stops_hold_is_resolved_within_the_step");
    let run = |rate: &str| -> (Vec<(f64, f64)>, String) {
        let sine = gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "4", "--rate", rate]);
        assert!(sine.status.success(), "{}", stderr(&sine));
        let motion = scratch.file(&format!("hold-{rate}.csv"), stdout(&sine));
        let o = replay_single_gyro_free(&motion, &["--stops", "--with-states"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = Csv::parse(&stdout(&o));
        let held = stderr(&o).split("held there ").nth(1).unwrap().split(" s").next().unwrap().to_string();
        (csv.col("time").into_iter().zip(csv.col("alpha")).collect(), held)
    };
    let (coarse, held_coarse) = run("200");
    let (fine, held_fine) = run("20000");
    let mut compared = 0;
    for (t, a) in &coarse {
        let k = (t * 20000.0).round() as usize;
        assert!((fine[k].0 - t).abs() < 1e-9);
        assert!((fine[k].1 - a).abs() < 1e-8, "at {t}: {a} against {}", fine[k].1);
        compared += 1;
    }
    assert_eq!(compared, 801);
    assert_eq!(held_coarse, held_fine);
    assert!(coarse.iter().filter(|(_, a)| (a.abs() - 30f64.to_radians()).abs() < 1e-12).count() > 300);
}

/// A spring's preload `-k rest` is a constant column: identify's per-recording offsets take any
/// constant, so with them it is held and said why (not "not excited"), and with --no-offset it is
/// fitted (noise-free torques of a cage at rest 0.2 rad: to 1e-9).
#[test]
fn identify_fits_a_preload_without_offsets_and_says_why_it_cannot_with_them() {
    let scratch = tmpdir("cli", "identify_fits_a_preload_without_offsets_and_says_why_it_cannot_with_them");
    let motion = head_roll_csv(&scratch, "preload-motion.csv", 0.3, 1001);
    let rest = s(&scratch.file("preload.yaml", "parameters: {alpha_0: 0.2}\n"));
    let spec = "specs/passive_gimbal.yaml";
    // The cage prescribed on a motion of its own, so its equation carries a torque.
    let mut text = String::from("time,phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot\n");
    for line in std::fs::read_to_string(&motion).unwrap().lines().skip(1) {
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        let (s3, c3, s7, c7) = ((3.0 * t).sin(), (3.0 * t).cos(), (7.1 * t).sin(), (7.1 * t).cos());
        let (a, ad, add) = (0.2 * s3 + 0.05 * s7, 0.6 * c3 + 0.355 * c7, -1.8 * s3 - 2.5205 * s7);
        text += &format!("{line},{a:.15e},{ad:.15e},{add:.15e}\n");
    }
    let states = scratch.file("preload-states.csv", &text);
    let o = gyrodyn(&["replay", spec, "--motion", &s(&states), "--derivatives", "none", "--params", &rest]);
    assert!(o.status.success(), "{}", stderr(&o));
    let measured = scratch.file("preload-measured.csv", stdout(&o));
    let base = [
        "identify",
        spec,
        "--motion",
        &s(&states),
        "--measured",
        &s(&measured),
        "--derivatives",
        "none",
        "--coordinate",
        "alpha",
        "--max-lag",
        "0",
    ];
    let o = gyrodyn(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = stdout(&o).lines().find(|l| l.starts_with("k_alpha*alpha_0,")).map(String::from);
    assert!(
        line.as_ref().is_some_and(|l| l.contains("held") && l.contains("not separable from the offsets")),
        "{line:?}"
    );
    assert!(stdout(&o).contains("offset of tau_alpha -6.000000e-3"), "the offset took the preload: {}", stdout(&o));
    let out = s(&scratch.file("preload-fitted.yaml", ""));
    let o = gyrodyn(&[&base[..], &["--no-offset", "--output", &out]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let fitted = std::fs::read_to_string(&out).unwrap();
    let line =
        fitted.lines().find(|l| l.trim_start().starts_with("k_alpha*alpha_0:")).unwrap_or_else(|| panic!("{fitted}"));
    let got: f64 = line.split(':').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap();
    assert!((got - 0.03 * 0.2).abs() < 1e-9, "{got}\n{fitted}");
}

/// A number below the smallest 64-bit float is refused on the command line and in a params file,
/// as in a spec, not silently taken as 0.
#[test]
fn underflowing_override_values_are_refused() {
    let scratch = tmpdir("cli", "underflowing_override_values_are_refused");
    let input = scratch.file(
        "underflow-states.csv",
        "phi,alpha,gamma,phi_dot,alpha_dot,gamma_dot,phi_ddot,alpha_ddot,gamma_ddot\n0.1,0.2,0,0.3,0,1000,0,0,0\n",
    );
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&input), "--set", "z_H=1e-400"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`1e-400` is below the smallest 64-bit float"), "{}", stderr(&o));
    let p = scratch.file("underflow.yaml", "parameters:\n  z_H: 1e-400\n");
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&input), "--params", &s(&p)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(":2:") && stderr(&o).contains("parameters.z_H"), "{}", stderr(&o));
    assert!(stderr(&o).contains("below the smallest 64-bit float"), "{}", stderr(&o));
    // Zero written as zero, in any form, is zero.
    for zero in ["0", "0.0", "0e-400", "-0"] {
        let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&input), "--set", &format!("y_H={zero}")]);
        assert!(o.status.success(), "{zero}: {}", stderr(&o));
    }
}

/// `replay --free` in the regressor form: a params file setting the cage's inertia group `a5`
/// (`I_Gyy + I_Wxx`, in no other group of single_gyro) moves the free cage exactly as setting
/// `I_Gyy` to the same effect does, through the plain equations (to rounding); and differently
/// from the spec's value, so the group is not ignored.
#[test]
fn replay_free_applies_a_params_files_groups_as_its_parameters() {
    let scratch = tmpdir("cli", "replay_free_applies_a_params_files_groups_as_its_parameters");
    let spec = "specs/single_gyro.yaml";
    let input = head_roll_csv(&scratch, "free-groups.csv", 0.3, 1001);
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let a5 = 1.5 * (v("I_Gyy") + v("I_Wxx"));
    let group = scratch.file("free-group-a5.yaml", format!("groups: {{a5: {a5:e}}}\n"));
    let param = scratch.file("free-param-igyy.yaml", format!("parameters: {{I_Gyy: {:e}}}\n", a5 - v("I_Wxx")));
    let run = |params: Option<&Path>| {
        let inp = s(&input);
        let mut args =
            vec!["replay", spec, "--motion", &inp, "--derivatives", "none", "--free", "alpha", "--with-states"];
        let p = params.map(s);
        if let Some(p) = &p {
            args.extend(["--params", p]);
        }
        let o = gyrodyn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        Csv::parse(&stdout(&o))
    };
    let (by_group, by_param, spec_run) = (run(Some(&group)), run(Some(&param)), run(None));
    let (a, b, c) = (by_group.col("alpha"), by_param.col("alpha"), spec_run.col("alpha"));
    let peak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-12 * peak, "{worst:e} of {peak}");
    let moved = a.iter().zip(&c).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(moved > 1e-3 * peak, "the group changes the motion: {moved:e} of {peak}");
}

/// `replay specs/single_gyro.yaml --motion MOTION --derivatives none --free alpha EXTRA`.
fn replay_single_gyro_free(motion: &Path, extra: &[&str]) -> std::process::Output {
    let m = s(motion);
    let args = ["replay", "specs/single_gyro.yaml", "--motion", &m, "--derivatives", "none", "--free", "alpha"];
    gyrodyn(&[&args[..], extra].concat())
}

/// A rate spike in the motion file (1e19 rad/s at one sample) throws the free cage beyond any
/// rate: refused, the message pointing at the motion file's rates near that time as well as at an
/// unstable spec.
#[test]
fn replay_free_names_a_motion_spike_among_the_causes_of_a_divergence() {
    let scratch = tmpdir("cli", "replay_free_names_a_motion_spike_among_the_causes_of_a_divergence");
    let mut text = String::new();
    for (i, line) in head_roll_text(0.3, 1001, false).lines().enumerate() {
        let mut cells: Vec<String> = line.split(',').map(String::from).collect();
        if i == 501 {
            cells[2] = "1e19".into();
        }
        text += &(cells.join(",") + "\n");
    }
    let motion = scratch.file("free-spike.csv", &text);
    let o = replay_single_gyro_free(&motion, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the free motion diverged"), "{}", stderr(&o));
    assert!(stderr(&o).contains("the motion file's rates near this time: a spike?"), "{}", stderr(&o));
}

/// An inelastic stop reached while the spring already pulls the cage back (the push at the
/// contact points inward) is left at once, from rest there: the contact is located within its
/// integration step and nothing is held (the cage had been parked at the stop to the step's end,
/// up to 4.5e-3 rad off). With the head still, specs/passive_gimbal.yaml's gimbal equation is the
/// damped oscillator `a5 alpha'' + b_alpha alpha' + k_alpha (alpha - alpha_0) = 0`, whose closed
/// form before the contact (from the start rate) and after it (from rest at the stop) is the
/// reference here.
#[test]
fn an_inelastic_contact_pushed_back_inward_leaves_the_stop_at_once() {
    let scratch = tmpdir("cli", "an_inelastic_contact_pushed_back_inward_leaves_the_stop_at_once");
    let spec = "specs/passive_gimbal.yaml";
    let sine = gyrodyn(&["sine", "--sine", "phi=0,0.5", "--duration", "1"]);
    assert!(sine.status.success(), "{}", stderr(&sine));
    let motion = scratch.file("inward-contact.csv", stdout(&sine));
    let mo = s(&motion);
    let args = ["replay", spec, "--motion", &mo, "--derivatives", "none", "--free", "alpha", "--stops"];
    let o = gyrodyn(&[&args[..], &["--start", "alpha=0,36", "--with-states"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("1 time(s)") && err.contains("leaves them at once each time"), "{err}");
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (a5, b, k, rest) = (v("I_Gyy") + v("I_Wxx"), v("b_alpha"), v("k_alpha"), v("alpha_0"));
    let (lo, hi) = m.coords[1].limits.unwrap();
    let (sigma, wd) = (b / (2.0 * a5), (k / a5 - (b / (2.0 * a5)).powi(2)).sqrt());
    // The oscillator from `alpha(0) = x0`, `alpha'(0) = v0`, at `t`.
    let free = |x0: f64, v0: f64, t: f64| {
        let x0 = x0 - rest;
        rest + (-sigma * t).exp() * (x0 * (wd * t).cos() + (v0 + sigma * x0) / wd * (wd * t).sin())
    };
    // The contact: the first time the swing from the start reaches the upper stop.
    let mut t1 = 1e-6;
    while free(0.0, 36.0, t1) < hi {
        t1 += 1e-6;
    }
    let (mut ta, mut tb) = (t1 - 1e-6, t1);
    for _ in 0..60 {
        let mid = 0.5 * (ta + tb);
        if free(0.0, 36.0, mid) < hi { ta = mid } else { tb = mid }
    }
    let contact = tb;
    let csv = Csv::parse(&stdout(&o));
    let (mut worst, mut after) = (0.0f64, 0);
    for (t, a) in csv.col("time").into_iter().zip(csv.col("alpha")) {
        let reference = if t < contact { free(0.0, 36.0, t) } else { free(hi, 0.0, t - contact) };
        assert!(reference > lo, "the reference reaches the other stop at {t}");
        worst = worst.max((a - reference).abs());
        after += (t > contact) as usize;
    }
    assert!(contact > 0.01 && after > 400, "contact at {contact} s");
    assert!(worst < 1e-8, "the gimbal angle is {worst:e} rad off the closed form");
}

/// `--free` edge cases a user meets: a `--start` typed to four decimals at a 30 degree stop is at
/// the stop (with a note), one clearly beyond is refused with the limits in full (they had printed
/// as `0.5236`, the typed value); a free wheel draws no "give it limits" warning under --stops;
/// a motion too long for the step budget says so, not that the dynamics are too stiff.
#[test]
fn free_starts_at_a_rounded_limit_wheels_without_stops_and_long_motions_are_reported_as_such() {
    let scratch =
        tmpdir("cli", "free_starts_at_a_rounded_limit_wheels_without_stops_and_long_motions_are_reported_as_such");
    let sine = gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "1"]);
    let motion = scratch.file("free-edges.csv", stdout(&sine));
    let mo = s(&motion);
    let spec = "specs/passive_gimbal.yaml";
    let run = |extra: &[&str]| {
        let args = ["replay", spec, "--motion", &mo, "--derivatives", "none", "--free", "alpha", "--stops"];
        gyrodyn(&[&args[..], extra].concat())
    };
    let o = run(&["--start", "alpha=0.5236"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("starts at 0.5236, 1.224e-6 beyond its limit 0.5235987755982988"), "{}", stderr(&o));
    let o = run(&["--start", "alpha=0.53"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("starts at 0.53 (--start), outside its limits [-0.5235987755982988, 0.5235987755982988]"),
        "{}",
        stderr(&o)
    );
    let o = replay_single_gyro_free(&motion, &["--free", "gamma", "--stops"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("`gamma` has no limits"), "{}", stderr(&o));
    let long = scratch.file("free-long.csv", "time,phi,phi_dot,phi_ddot\n0,0,0,0\n1000000,0,0,0\n");
    let o = gyrodyn(&["replay", spec, "--motion", &s(&long), "--derivatives", "none", "--free", "alpha"]);
    // (A resource limit, exit code 3: it had been 2, invalid input.)
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("the motion is too long for this integrator: 1000000 s at steps of"), "{}", stderr(&o));
    // A stiff spring (100 N m/rad: a mode at 1.064e3 per second, which bounds the step below
    // 1 ms) over a long motion is also a long motion, with the parts to replay it in: 6 s of it
    // replay, and it had been "too stiff ... check the damping, stiffness and inertia", exit 2
    // (helper-64). 1e9 N m/rad stays too stiff (the test of the spring-centred gimbal).
    let stiff = scratch.file("free-k100.yaml", "parameters: {k_alpha: 100}\n");
    let long = scratch.file("free-long-k100.csv", "time,phi,phi_dot,phi_ddot\n0,0,0,0\n1500,0,0,0\n");
    let free_replay = |motion: &Path, params: &Path| {
        gyrodyn(&[
            "replay",
            spec,
            "--motion",
            &s(motion),
            "--derivatives",
            "none",
            "--free",
            "alpha",
            "--params",
            &s(params),
        ])
    };
    let o = free_replay(&long, &stiff);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("the motion is too long for this integrator: 1500 s at steps of 1.6e-5 s")
            && err.contains("1.064e3 per second"),
        "{err}"
    );
    let part: f64 =
        err.split("replay it in parts of at most ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    assert!(part == 240.0 && err.contains("unless --start gives them the previous part's end state"), "{err}");
    // The verdict does not flip with the motion's length (at 300 s the whole run's shorter steps
    // had made 10 s look too stiff, at 20 s not: helper-66): 5e4 N m/rad fits 10 s, so every
    // longer motion is a long motion, with parts of 10 s.
    let stiffer = scratch.file("free-k5e4.yaml", "parameters: {k_alpha: 5e4}\n");
    for d in [20, 300, 3000] {
        let long =
            scratch.file(&format!("free-long-{d}.csv"), format!("time,phi,phi_dot,phi_ddot\n0,0,0,0\n{d},0,0,0\n"));
        let o = free_replay(&long, &stiffer);
        assert_eq!(o.status.code(), Some(3), "{d} s: {}", stderr(&o));
        assert!(stderr(&o).contains("replay it in parts of at most 10 s"), "{d} s: {}", stderr(&o));
    }
    // Where 10 s take more than half the budget the parts are shorter: within half, as said
    // (1.5e5 N m/rad had been told 10 s, which take 17.7 M of the 20 M steps: helper-67).
    let k15 = scratch.file("free-k1.5e5.yaml", "parameters: {k_alpha: 1.5e5}\n");
    let twenty = scratch.file("free-long-20b.csv", "time,phi,phi_dot,phi_ddot\n0,0,0,0\n20,0,0,0\n");
    let o = free_replay(&twenty, &k15);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("replay it in parts of at most 6.3 s"), "{}", stderr(&o));
    // A motion no longer than 10 s that does not fit is too stiff, and refused at once (t = 0),
    // its samples' intervals counted (4 s sampled every 80 us had been refused at 3.4 s, after 22 s
    // of work, as too long, to be replayed in parts of at most 4.0 s: helper-67).
    let mut dense = String::from("time,phi,phi_dot,phi_ddot\n");
    for i in 0..50_021 {
        dense += &format!("{},0,0,0\n", 4.0 * i as f64 / 50_020.0);
    }
    let dense = scratch.file("free-dense-4s.csv", dense);
    let k = scratch.file("free-k1.133e6.yaml", "parameters: {k_alpha: 1.133e6}\n");
    let o = free_replay(&dense, &k);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at t = 0 s, while integrating the free coordinates: the free dynamics are too stiff")
            && !stderr(&o).contains("in parts"),
        "{}",
        stderr(&o)
    );
}

/// A servo of high gain with a small limit (`-1000*alpha_dot` at 5e-5 N m: a band of 5e-8 rad/s,
/// narrower than the implicit step's Jacobian differences) under a head motion too small to
/// saturate it runs as the same law without its limit does: the Jacobian is taken with the law on
/// the state's side of its kinks (differenced across the band it had mixed both sides, and the
/// run had failed at t = 0).
#[test]
fn a_narrow_saturation_band_does_not_disturb_the_implicit_steps() {
    let scratch = tmpdir("cli", "a_narrow_saturation_band_does_not_disturb_the_implicit_steps");
    let spec = "specs/single_gyro.yaml";
    let motion =
        scratch.file("narrow-band.csv", stdout(&gyrodyn(&["sine", "--sine", "phi=0.0001,1.2", "--duration", "1"])));
    let args = ["replay", spec, "--motion", &s(&motion), "--derivatives", "none", "--free", "alpha", "--with-states"];
    let law = ["--control", "alpha=-1000*alpha_dot"];
    let limited = gyrodyn(&[&args[..], &law[..], &["--control-limit", "alpha=0.00005"]].concat());
    assert!(limited.status.success() && stderr(&limited).contains("Radau IIA"), "{}", stderr(&limited));
    let free = gyrodyn(&[&args[..], &law[..]].concat());
    assert!(free.status.success(), "{}", stderr(&free));
    let (a, b) = (Csv::parse(&stdout(&limited)), Csv::parse(&stdout(&free)));
    // The law's largest torque stays under its limit, so the limit never acts.
    let peak = b.col("alpha_dot").iter().map(|v| (1000.0 * v).abs()).fold(0.0, f64::max);
    assert!(peak > 1e-6 && peak < 5e-5, "{peak}");
    for c in ["alpha", "alpha_dot"] {
        let off = a.col(c).iter().zip(b.col(c)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(off <= 1e-15, "{c}: {off:e} from the unlimited law");
    }
}

/// The largest differences of a `replay --with-states` run's `alpha` and `alpha_dot` from
/// `closed(t)` (its angle and rate) at the samples.
fn off_closed_form(o: &std::process::Output, closed: impl Fn(f64) -> (f64, f64)) -> (f64, f64) {
    let csv = Csv::parse(&stdout(o));
    let (mut worst, mut worst_rate) = (0.0f64, 0.0f64);
    for ((t, a), r) in csv.col("time").into_iter().zip(csv.col("alpha")).zip(csv.col("alpha_dot")) {
        let (x, xd) = closed(t);
        worst = worst.max((a - x).abs());
        worst_rate = worst_rate.max((r - xd).abs());
    }
    (worst, worst_rate)
}

/// A run that will take long says so at once, before its integration (helper-49: stiff free
/// dynamics ran for a minute or more with nothing on stderr): a cage spring of 1e6 N m/rad on
/// specs/passive_gimbal.yaml needs 18 M RK4 steps, about a minute. The test reads the warning
/// and stops the run.
#[test]
fn a_slow_free_run_warns_before_it_integrates() {
    let scratch = tmpdir("cli", "a_slow_free_run_warns_before_it_integrates");
    use std::io::BufRead;
    let sine = gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "4"]);
    let motion = scratch.file("slow.csv", stdout(&sine));
    let p = scratch.file("slow.yaml", "parameters: {k_alpha: 1e6}\n");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gyrodyn"))
        .args(["replay", "specs/passive_gimbal.yaml", "--motion", &s(&motion), "--derivatives", "none"])
        .args(["--free", "alpha", "--params", &s(&p)])
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let mut warning = None;
    for line in std::io::BufReader::new(child.stderr.take().unwrap()).lines() {
        let line = line.unwrap();
        if line.starts_with("warning: from t = 0 s the free dynamics' fastest rate is 1.064e5 per second") {
            warning = Some((line, started.elapsed()));
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    let (line, after) = warning.expect("no warning of a slow run");
    assert!(line.contains("RK4 steps of 2.2e-7 s, about 18463725 in all"), "{line}");
    assert!(after.as_secs_f64() < 20.0, "the warning came after {after:?}");
    // A long motion (35 min at 1 ms steps) is named as such, not as stiff dynamics (helper-50).
    let long = gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "2100", "--rate", "50"]);
    let motion = scratch.file("long.csv", stdout(&long));
    let o = gyrodyn(&[
        "replay",
        "specs/single_gyro.yaml",
        "--motion",
        &s(&motion),
        "--derivatives",
        "none",
        "--free",
        "alpha",
        "--stops",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: this 2100 s motion is long: the steps are at most 0.001 s"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("stiff spring"), "{}", stderr(&o));
}

/// A saturation that begins and ends within one RK4 step is found by the step's interior probes
/// and located (`HIDDEN_PROBES`). On specs/passive_gimbal.yaml with the head still, the cage
/// obeys `a5 alpha'' + b alpha' + k alpha = u` whatever the wheel does, so a law in the wheel's
/// prescribed rate is a torque known in time: `u = clamp(gamma_dot, ±L)` with `gamma_dot` a
/// parabola in time (interpolated exactly between the motion's samples) whose peak pokes above
/// L for 0.6 ms in the middle of one 1 ms step, both of the step's ends below it. The closed
/// form is the oscillator's, piece by piece between the law's four kinks. Measured: 1.4e-8
/// rad/s off (RK4's own error on the parabola's curvature); with the probes taken out (both
/// ends of the step unsaturated, so the step was integrated across the saturation) 4.3e-5.
#[test]
fn a_saturation_within_one_step_is_found_inside_it() {
    let scratch = tmpdir("cli", "a_saturation_within_one_step_is_found_inside_it");
    let spec = "specs/passive_gimbal.yaml";
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (a5, k, b) = (v("I_Gyy") + v("I_Wxx"), v("k_alpha"), v("b_alpha"));
    assert_eq!(v("alpha_0"), 0.0);
    // gamma_dot = peak - q (t - tp)^2: above L from tp - half to tp + half, below -L outside
    // tp ± sqrt((peak + L) / q) (5 ms off the peak).
    let (limit, q, tp, half, step) = (0.002, 160.0, 0.2505, 0.3e-3, 1e-3);
    let peak = limit + q * half * half;
    let mut motion = String::from("time,phi,phi_dot,phi_ddot,gamma,gamma_dot,gamma_ddot\n");
    for i in 0..=300 {
        let t = i as f64 * step;
        let d = t - tp;
        let (g, gd, gdd) = (peak * d - q * d * d * d / 3.0, peak - q * d * d, -2.0 * q * d);
        motion.push_str(&format!("{t},0,0,0,{g:e},{gd:e},{gdd:e}\n"));
    }
    let motion = scratch.file("short-saturation.csv", &motion);
    let args = ["replay", spec, "--motion", &s(&motion), "--derivatives", "none", "--free", "alpha", "--with-states"];
    let law = ["--control", "alpha=gamma_dot", "--control-limit", "alpha=0.002"];
    let o = gyrodyn(&[&args[..], &law[..]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("RK4 in 300 steps of at most 0.001 s"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let (t1, t2) = (tp - half, tp + half);
    assert_eq!((t1 / step).floor(), (t2 / step).floor(), "the saturation spans a step's end");
    // The oscillator from (t0, x0, v0) under the torque A + C (t - tp)^2: the parabola's
    // particular solution plus the damped oscillation that matches the state at t0.
    let sigma = b / (2.0 * a5);
    let wd = (k / a5 - sigma * sigma).sqrt();
    let piece = |(a, c): (f64, f64), (t0, x0, v0): (f64, f64, f64), t: f64| {
        let p2 = c / k;
        let p1 = -2.0 * b * p2 / k;
        let p0 = (a - b * p1 - 2.0 * a5 * p2) / k;
        let particular = |t: f64| (p0 + p1 * (t - tp) + p2 * (t - tp) * (t - tp), p1 + 2.0 * p2 * (t - tp));
        let (xp, vp) = particular(t0);
        let (ca, cb) = (x0 - xp, (v0 - vp + sigma * (x0 - xp)) / wd);
        let (e, (sn, cs)) = ((-sigma * (t - t0)).exp(), (wd * (t - t0)).sin_cos());
        let (xp, vp) = particular(t);
        (xp + e * (ca * cs + cb * sn), vp + e * ((-sigma * ca + wd * cb) * cs + (-sigma * cb - wd * ca) * sn))
    };
    let outer = ((peak + limit) / q).sqrt();
    let (lower, parabola, upper) = ((-limit, 0.0), (peak, -q), (limit, 0.0));
    let pieces = [(tp - outer, lower), (t1, parabola), (t2, upper), (tp + outer, parabola), (f64::INFINITY, lower)];
    let mut starts = vec![(0.0, 0.0, 0.0)];
    for (end, torque) in &pieces[..4] {
        let (x, xd) = piece(*torque, *starts.last().unwrap(), *end);
        starts.push((*end, x, xd));
    }
    let closed = |t: f64| {
        let n = pieces.iter().position(|(end, _)| t <= *end).unwrap();
        piece(pieces[n].1, starts[n], t)
    };
    let (worst, worst_rate) = off_closed_form(&o, closed);
    assert!(
        worst < 1e-8 && worst_rate < 1e-7,
        "a saturation within a step: {worst:e} rad, {worst_rate:e} rad/s off the closed form"
    );
}

/// A cage so heavily damped that its free decay is over in microseconds (b_alpha 10 and 1e4 N m
/// s/rad on specs/passive_gimbal.yaml's 8.8e-5 kg m^2: rates of 1.1e5 and 1.1e8 per second) is
/// integrated by the implicit Radau IIA at the motion's steps, in a fraction of a second (RK4
/// had needed 20 M steps, 64 s, for the first and refused the second), and follows the closed
/// form of the overdamped oscillator `a5 alpha'' + b alpha' + k (alpha - alpha_0) = 0` from
/// `--start alpha=0.2` with the head still: the fast mode gone at once, the slow one creeping
/// back at `k / b` per second. And a stiff servo saturating at its limit follows its closed form
/// piece by piece (the kinks located within the steps).
#[test]
fn a_heavily_damped_cage_is_integrated_implicitly_and_follows_the_closed_form() {
    let scratch = tmpdir("cli", "a_heavily_damped_cage_is_integrated_implicitly_and_follows_the_closed_form");
    let spec = "specs/passive_gimbal.yaml";
    let sine = gyrodyn(&["sine", "--sine", "phi=0,0.5", "--duration", "2"]);
    let motion = scratch.file("overdamped.csv", stdout(&sine));
    let out = derive_file(&root().join(spec), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (a5, k, rest) = (v("I_Gyy") + v("I_Wxx"), v("k_alpha"), v("alpha_0"));
    for b in [10.0, 1e4] {
        let p = scratch.file(&format!("overdamped-{b}.yaml"), format!("parameters: {{b_alpha: {b}}}\n"));
        let args = ["replay", spec, "--motion", &s(&motion), "--derivatives", "none", "--free", "alpha"];
        let o = gyrodyn(&[&args[..], &["--params", &s(&p), "--start", "alpha=0.2", "--with-states"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("Radau IIA (implicit, order 5"), "{}", stderr(&o));
        // The roots of a5 r^2 + b r + k (the slow one from their product, not a difference of
        // nearly equal numbers), and the solution from 0.2 at rest.
        let r2 = (-b - (b * b - 4.0 * a5 * k).sqrt()) / (2.0 * a5);
        let r1 = k / (a5 * r2);
        let x0 = 0.2 - rest;
        let (c1, c2) = (x0 * r2 / (r2 - r1), -x0 * r1 / (r2 - r1));
        let csv = Csv::parse(&stdout(&o));
        let mut worst = 0.0f64;
        for (t, a) in csv.col("time").into_iter().zip(csv.col("alpha")) {
            let reference = rest + c1 * (r1 * t).exp() + c2 * (r2 * t).exp();
            worst = worst.max((a - reference).abs());
        }
        assert!(worst < 1e-10, "b_alpha {b}: {worst:e} rad off the closed form");
    }
    // A stiff servo saturating at a motor's limit: `u = clamp(-c alpha', ±L)` with c = 1 N m s/rad
    // and L = 0.002 N m, from 0.2 rad at rest. Its closed form, piece by piece: overdamped
    // (damping b + c) until `-c alpha'` reaches L, microseconds in; saturated (damping b, a
    // constant torque L: a damped oscillation about L / k) until the rate comes back up to
    // -L / c near its turnaround; overdamped again from there, creeping back to rest. The kinks
    // are located by bisection on the closed forms here, within the integration step there
    // (now 5e-15 rad and 2e-13 rad/s off; the previous build, RK4 across the kinks unlocated,
    // 8.6e-9 rad and 3.1e-7 rad/s).
    let (b, c, limit) = (v("b_alpha"), 1.0, 0.002);
    assert_eq!(rest, 0.0);
    // From (x0, v0) at t0 under damping `damp` with no torque, or with the constant torque L.
    let overdamped = |damp: f64, (t0, x0, v0): (f64, f64, f64), t: f64| {
        let r2 = (-damp - (damp * damp - 4.0 * a5 * k).sqrt()) / (2.0 * a5);
        let r1 = k / (a5 * r2);
        let c1 = (v0 - r2 * x0) / (r1 - r2);
        let c2 = x0 - c1;
        let (e1, e2) = ((r1 * (t - t0)).exp(), (r2 * (t - t0)).exp());
        (c1 * e1 + c2 * e2, r1 * c1 * e1 + r2 * c2 * e2)
    };
    let saturated = |(t0, x0, v0): (f64, f64, f64), t: f64| {
        let (sigma, centre) = (b / (2.0 * a5), limit / k);
        let wd = (k / a5 - sigma * sigma).sqrt();
        let (ca, cb) = (x0 - centre, (v0 + sigma * (x0 - centre)) / wd);
        let (e, (sn, cs)) = ((-sigma * (t - t0)).exp(), (wd * (t - t0)).sin_cos());
        (centre + e * (ca * cs + cb * sn), e * ((-sigma * ca + wd * cb) * cs + (-sigma * cb - wd * ca) * sn))
    };
    // The first time after t0 (on a 1 us grid, then by bisection) where `g` changes sign.
    let root = |g: &dyn Fn(f64) -> f64, t0: f64| {
        let mut a = t0;
        while g(a + 1e-6).signum() == g(t0 + 1e-12).signum() {
            a += 1e-6;
            assert!(a < 2.0, "no kink within the motion");
        }
        let mut hi = a + 1e-6;
        for _ in 0..200 {
            let mid = 0.5 * (a + hi);
            if g(mid).signum() == g(t0 + 1e-12).signum() { a = mid } else { hi = mid }
        }
        hi
    };
    let start = (0.0, 0.2, 0.0);
    let t1 = root(&|t| overdamped(b + c, start, t).1 + limit / c, 0.0);
    let (x1, v1) = overdamped(b + c, start, t1);
    let t2 = root(&|t| saturated((t1, x1, v1), t).1 + limit / c, t1);
    let (x2, v2) = saturated((t1, x1, v1), t2);
    assert!(t1 < 1e-3 && t2 > 0.05 && t2 < 1.0, "kinks at {t1} s and {t2} s");
    let closed = |t: f64| {
        if t <= t1 {
            overdamped(b + c, start, t)
        } else if t <= t2 {
            saturated((t1, x1, v1), t)
        } else {
            overdamped(b + c, (t2, x2, v2), t)
        }
    };
    let args = ["replay", spec, "--motion", &s(&motion), "--derivatives", "none", "--free", "alpha"];
    let law = ["--control", "alpha=-1*alpha_dot", "--control-limit", "alpha=0.002", "--start", "alpha=0.2"];
    let o = gyrodyn(&[&args[..], &law[..], &["--with-states"]].concat());
    assert!(o.status.success() && stderr(&o).contains("Radau IIA (implicit"), "{}", stderr(&o));
    let (worst, worst_rate) = off_closed_form(&o, closed);
    assert!(
        worst < 1e-10 && worst_rate < 1e-9,
        "saturated servo: {worst:e} rad, {worst_rate:e} rad/s off the closed form"
    );
}
