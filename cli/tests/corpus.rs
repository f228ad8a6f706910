//! The bad-input corpus (`tests/corpus/`, written by `make_corpus.py`): every
//! spec and CSV has exactly one defect. Each must make `gyrodyn` exit with a
//! non-zero code that is not a panic, within 5 s, with nothing on stdout and
//! an error naming the file and line; the full message is an insta
//! snapshot, so any change to a diagnostic is reviewed.

mod common;

use common::{root, tmpdir};
use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs gyrodyn with a 5 s watchdog; returns (exit code, stdout, stderr, seconds).
fn run(args: &[&str]) -> (i32, String, String, f64) {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_gyrodyn"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs gyrodyn");
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_t = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out_pipe.read_to_end(&mut s);
        s
    });
    let err_t = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err_pipe.read_to_end(&mut s);
        s
    });
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > Duration::from_secs(5) {
            let _ = child.kill();
            panic!("gyrodyn {args:?} ran longer than 5 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let out = String::from_utf8_lossy(&out_t.join().unwrap()).into_owned();
    let err = String::from_utf8_lossy(&err_t.join().unwrap()).into_owned();
    (status.code().unwrap_or(-1), out, err, start.elapsed().as_secs_f64())
}

fn check(code: i32, out: &str, err: &str, file: &str) {
    assert!(matches!(code, 1..=3), "{file}: exit code {code} (0 = accepted, 101 = panic)\n{err}");
    assert!(out.is_empty(), "{file}: stdout must be empty on failure, got {out}");
    let located =
        err.lines().any(|l| l.contains(file) && l.split(':').nth(1).is_some_and(|n| n.trim().parse::<u32>().is_ok()));
    assert!(located, "{file}: the error must name the file and line:\n{err}");
}

#[test]
fn every_bad_spec_is_refused_clearly() {
    insta::glob!("../../tests/corpus/specs", "*.yaml", |path| {
        let rel = format!("tests/corpus/specs/{}", path.file_name().unwrap().to_string_lossy());
        let (code, out, err, secs) = run(&["derive", &rel]);
        check(code, &out, &err, &rel);
        assert!(secs < 5.0, "{rel}: {secs} s");
        insta::assert_snapshot!(format!("exit code {code}\n{err}"));
    });
}

#[test]
fn every_bad_csv_is_refused_clearly() {
    insta::glob!("../../tests/corpus/csv", "*.csv", |path| {
        let rel = format!("tests/corpus/csv/{}", path.file_name().unwrap().to_string_lossy());
        let (code, out, err, _) = run(&["eval", "specs/single_gyro.yaml", "--input", &rel]);
        check(code, &out, &err, &rel);
        insta::assert_snapshot!(format!("exit code {code}\n{err}"));
    });
}

#[test]
fn an_oversized_spec_is_refused_before_parsing() {
    let dir = tmpdir("corpus", "oversized");
    let big = dir.join("big.yaml");
    std::fs::write(&big, "# padding\n".repeat(120_000)).unwrap();
    let p = big.display().to_string();
    let (code, out, err, secs) = run(&["derive", &p]);
    assert_eq!(code, 3, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("over the limit of 1048576 bytes (max_spec_bytes)") && err.contains("--max-spec-bytes"),
        "{err}"
    );
    assert!(secs < 1.0);
    let (code, _, err, _) = run(&["derive", &p, "--max-spec-bytes", "2000000"]);
    assert_eq!(code, 2, "raised limit: now the (comment-only) file is read and found empty of a layout: {err}");
}

/// Term growth in the derivation (after the spec is read) is reported like the spec's errors: at
/// the body whose energy grew, with its line, the limit and the flag that raises it (it had been
/// `specs/five_gyro.yaml: error: ...`, with no line or key), exit code 3; with `--timings` too.
#[test]
fn term_growth_names_the_body_and_the_flag() {
    for extra in [&[][..], &["--timings"][..]] {
        let mut args = vec!["derive", "specs/five_gyro.yaml", "--max-terms", "50"];
        args.extend_from_slice(extra);
        let (code, out, err, secs) = run(&args);
        assert_eq!(code, 3, "{err}");
        assert!(out.is_empty() && secs < 5.0, "{out}");
        assert!(
            err.contains("specs/five_gyro.yaml:62:5: error: at `gyroscopes[0].cage`: body `crown.cage`'s term d/dt(dK/dpsi_dot) of the equation of `psi` grew to 103 terms, over the limit of 50 terms (max_terms)"),
            "{err}"
        );
        assert!(err.contains("= help: raise the limit with `--max-terms N` if the layout is genuine"), "{err}");
    }
}

/// A YAML over the node budget is refused in words, naming the limit (it had been serde-saphyr's
/// Debug text, `budget breached: Nodes { nodes: 50001 }`).
#[test]
fn too_many_yaml_nodes_is_said_in_words() {
    let dir = tmpdir("corpus", "nodes");
    let spec = dir.join("nodes.yaml");
    std::fs::write(&spec, format!("a: [{}]\n", vec!["0"; 60_000].join(","))).unwrap();
    let p = spec.display().to_string();
    let (code, out, err, _) = run(&["derive", &p]);
    assert_eq!(code, 3, "{err}");
    assert!(out.is_empty());
    assert!(err.contains("the YAML has more than 50000 nodes") && err.contains("max_yaml_nodes"), "{err}");
    assert!(!err.contains("budget breached") && !err.contains("Nodes {"), "{err}");
    assert!(err.contains("raise it with `--max-yaml-nodes N`"), "{err}");
    // The flag the help names lets the same file past the budget: then it is not a layout.
    let (code, _, err, _) = run(&["derive", "--max-yaml-nodes", "100000", &p]);
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains("more than 50000 nodes"), "{err}");
}

/// `--max-yaml-depth` stops at the reader's ceiling (255): a file nested that deep is read with
/// the limit raised, deeper is refused as such, block or flow, and no depth overflows the stack
/// (2,000 levels had, with the limit raised to a million).
#[test]
fn yaml_depth_is_bounded_by_the_readers_ceiling() {
    let dir = tmpdir("corpus", "depth");
    let block =
        |n: usize| (0..n).map(|i| format!("{}k:\n", "  ".repeat(i))).collect::<String>() + &"  ".repeat(n) + "1\n";
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let (deep, deeper, flow) = (
        write("deep.yaml", block(254)),
        write("deeper.yaml", block(2000)),
        write("flow.yaml", format!("a: {}{}\n", "[".repeat(3000), "]".repeat(3000))),
    );
    let (code, _, err, _) = run(&["derive", "--max-yaml-depth", "255", "--max-spec-bytes", "10000000", &deep]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown key `k`"), "{err}");
    for p in [&deeper, &flow] {
        let (code, _, err, _) = run(&["derive", "--max-yaml-depth", "255", "--max-spec-bytes", "10000000", p]);
        assert_eq!(code, 3, "{err}");
        assert!(err.contains("the YAML is nested deeper than 255 levels (max_yaml_depth)"), "{err}");
        assert!(err.contains("255 levels is the most the reader takes"), "{err}");
    }
    let (code, _, err, _) = run(&["derive", "--max-yaml-depth", "256", &deep]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("expected a whole number from 0 to 255"), "{err}");
}

/// An expression longer than the limit is refused naming the flag that raises it; raised, the
/// same spec derives the same equations as without the padding.
#[test]
fn a_long_expression_is_refused_until_its_limit_is_raised() {
    let dir = tmpdir("corpus", "expr");
    let good = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap();
    let padded = format!("mass: 'm_G{}'", " + 0*m_G".repeat(300));
    let long = good.replacen("mass: m_G", &padded, 1);
    assert_ne!(long, good);
    let spec = dir.join("long.yaml");
    std::fs::write(&spec, long).unwrap();
    let p = spec.display().to_string();
    let (code, out, err, _) = run(&["derive", &p]);
    assert_eq!(code, 3, "{err}");
    assert!(out.is_empty());
    assert!(err.contains("expression longer than 2000 characters (max_expression_chars)"), "{err}");
    assert!(err.contains("raise the limit with `--max-expression-chars N`"), "{err}");
    let (code, out, err, _) = run(&["derive", "--max-expression-chars", "4000", &p]);
    assert_eq!(code, 0, "{err}");
    let (_, want, _, _) = run(&["derive", "specs/single_gyro.yaml"]);
    assert_eq!(out, want);
}

/// `emit` refuses a layout whose `Model::new` constants are over `--max-constant-terms`, at the
/// body with the largest energy, exit 3, naming the flag; the default lets tests/specs/long_sum.yaml
/// (7,542 terms: its groups factored, the constants combinations of them; 14,809 multiplied out) through.
#[test]
fn emit_bounds_the_constants_it_writes() {
    let spec = "tests/specs/long_sum.yaml";
    let (code, out, err, _) = run(&["emit", "--max-constant-terms", "5000", spec]);
    assert_eq!(code, 3, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("error: at `head`: the emitted code's parameter-only constants (Model::new) would have 7542 terms, over the limit of 5000 (max_constant_terms)"),
        "{err}"
    );
    assert!(err.contains("raise the limit with `--max-constant-terms N`"), "{err}");
    let (code, out, err, _) = run(&["emit", "--flops", "--max-constant-terms", "5000", spec]);
    assert_eq!(code, 3, "{err}");
    assert!(out.is_empty());
    let (code, out, err, _) = run(&["emit", spec]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("pub fn inverse_dynamics"));
    // `emit --all` reports a spec's refusal as `emit` does: the source line, and exit 3 for a
    // limit (it had been 2, without the line), 2 for invalid input.
    let dir = tmpdir("corpus", "all");
    std::fs::copy(root().join(spec), dir.join("long_sum.yaml")).unwrap();
    let (d, o) = (dir.display().to_string(), dir.join("out").display().to_string());
    for flag in [["--max-constant-terms", "5000"], ["--max-terms", "10"]] {
        let (code, _, err, _) = run(&["emit", "--all", "--specs", &d, "--out", &o, flag[0], flag[1]]);
        assert_eq!(code, 3, "{flag:?}: {err}");
        assert!(err.contains("long_sum.yaml:") && err.contains(&format!("`{} N`", flag[0])), "{err}");
        assert!(err.contains(" | "), "no source line: {err}");
    }
    let bad = std::fs::read_to_string(root().join("specs/single_gyro.yaml")).unwrap().replacen(
        "m_G: {value: 113.60",
        "m_G: {value: -113.60",
        1,
    );
    std::fs::write(dir.join("long_sum.yaml"), bad).unwrap();
    let (code, _, err, _) = run(&["emit", "--all", "--specs", &d, "--out", &o]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("mass must be positive") && err.contains(" | "), "{err}");
    assert!(!dir.join("out").exists(), "nothing is written when a spec is refused");
}
