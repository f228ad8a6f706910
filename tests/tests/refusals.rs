//! Bad input through the library and the macro's expansion function: every
//! corpus spec is refused with a message naming the file and line, and the
//! resource limits refuse quickly, naming the limit and how to raise it.

use gyrodyn_deriver::{Error, Limits, derive_file};
use gyrodyn_tests::scratch::Scratch;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/specs");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().filter_map(|e| e.ok().map(|e| e.path())).collect();
    v.sort();
    assert!(v.len() >= 60, "the corpus has {} specs", v.len());
    v
}

#[test]
fn the_macro_refuses_every_corpus_spec_with_file_and_line() {
    for spec in corpus() {
        let dir = spec.parent().unwrap();
        let name = spec.file_name().unwrap().to_string_lossy().into_owned();
        let err = gyrodyn_emit::expand_macro(
            &name,
            dir,
            gyrodyn_emit::Math::Std,
            &Default::default(),
            proc_macro2::Span::call_site(),
        )
        .err()
        .unwrap_or_else(|| panic!("{name} was accepted by derive!()"));
        let located = err.lines().any(|l| {
            l.contains(&name) && l.split(':').nth(1).is_some_and(|n| n.trim().parse::<u32>().is_ok_and(|n| n > 0))
        });
        assert!(located, "{name}: the compile error must name the file and line:\n{err}");
    }
}

#[test]
fn the_library_returns_typed_errors() {
    for spec in corpus() {
        match derive_file(&spec, &Limits::default()) {
            Err(Error::Spec(e)) => {
                assert!(e.errors().count() >= 1);
                assert!(e.diagnostics.iter().all(|d| d.line > 0 && !d.file.is_empty()), "{e}");
            }
            Err(e) => panic!("{}: unexpected {e}", spec.display()),
            Ok(_) => panic!("{} was accepted", spec.display()),
        }
    }
}

#[test]
fn limits_refuse_quickly_and_say_how_to_raise_them() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/specs");
    for (file, needle) in [
        ("yaml_alias_bomb.yaml", "alias"),
        ("yaml_deep_nesting.yaml", "max_yaml_depth"),
        ("yaml_deeper_nesting.yaml", "max_yaml_depth"),
        ("gyro_too_many.yaml", "--max-gyroscopes"),
        ("expr_too_many_terms.yaml", "more than 10000 terms"),
    ] {
        let t = Instant::now();
        let err = derive_file(&dir.join(file), &Limits::default()).expect_err("refused");
        let secs = t.elapsed().as_secs_f64();
        assert!(secs < 1.0, "{file} took {secs} s");
        assert!(err.to_string().contains(needle), "{file}: {err}");
    }
    // Expression growth in the derivation itself.
    let five = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_gyro_6dof.yaml");
    let t = Instant::now();
    let err = derive_file(&five, &Limits { max_terms: 500, ..Limits::default() }).expect_err("refused");
    assert!(t.elapsed().as_secs_f64() < 1.0);
    // A diagnostic like the spec's own: at the coordinate whose torque grew (or the body whose
    // energy did), with its line (it had been `file: error: ...`, and `file:1:` in `derive!()`),
    // a limit's kind (exit code 3).
    match err {
        Error::Spec(e) => {
            let d = &e.diagnostics[0];
            assert_eq!(d.kind, gyrodyn_deriver::diag::Kind::Limit, "{e}");
            assert_eq!((d.path.as_str(), d.line), ("head.dofs[3].coordinate", 62), "{e}");
            assert!(d.message.starts_with("the torque tau_psi of coordinate `psi` grew to"), "{e}");
            assert!(d.message.contains("over the limit of 500 terms (max_terms)"), "{e}");
            assert!(d.help.as_deref().is_some_and(|h| h.contains("`--max-terms N`")), "{e}");
        }
        e => panic!("expected a growth error, got {e}"),
    }
    // A big but legal layout derives within the default limits, quickly.
    let t = Instant::now();
    derive_file(&five, &Limits::default()).unwrap();
    assert!(t.elapsed().as_secs_f64() < 1.0);
}

/// Through `derive!()`'s expansion, the derivation's own refusals name the spec key and its line,
/// as the spec's errors do (they had been `gyrodyn: FILE:1: ...`), and a 200,000-digit number is
/// refused at once (it had taken 110 s to expand).
#[test]
fn the_macro_locates_the_derivations_refusals() {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let tight = Limits { max_terms: 50, ..Limits::default() };
    let err = gyrodyn_emit::expand_macro(
        "five_gyro.yaml",
        &specs,
        gyrodyn_emit::Math::Std,
        &tight,
        proc_macro2::Span::call_site(),
    )
    .expect_err("over the limit");
    assert!(err.contains("five_gyro.yaml:62:5: error: at `gyroscopes[0].cage`: body `crown.cage`"), "{err}");
    assert!(err.contains("over the limit of 50 terms (max_terms)") && err.contains("max_terms = N"), "{err}");
    assert!(!err.contains(".yaml:1:") && !err.contains("--max-terms"), "{err}");
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/specs");
    let expand = |name: &str| {
        gyrodyn_emit::expand_macro(
            name,
            &corpus,
            gyrodyn_emit::Math::Std,
            &Limits::default(),
            proc_macro2::Span::call_site(),
        )
        .expect_err(name)
    };
    let err = expand("derive_coefficient_too_large.yaml");
    assert!(
        err.contains("derive_coefficient_too_large.yaml:18:8: error: at `head.com`: a coefficient of tau_phi"),
        "{err}"
    );
    // The number of absurd length, as the user's file had it: 200,000 digits.
    let dir = Scratch::new("refusals-long-number");
    let src = std::fs::read_to_string(corpus.join("param_too_many_digits.yaml")).unwrap();
    let long = src.replacen(&format!("2.4{}", "3".repeat(401)), &format!("2384.{}", "3".repeat(200_000)), 1);
    assert!(long.len() > 200_000);
    std::fs::write(dir.join("longnum.yaml"), long).unwrap();
    let t = Instant::now();
    let err = gyrodyn_emit::expand_macro(
        "longnum.yaml",
        &dir,
        gyrodyn_emit::Math::Std,
        &Limits::default(),
        proc_macro2::Span::call_site(),
    )
    .expect_err("refused");
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    assert!(err.contains("longnum.yaml:5:16: error: at `parameters.m_H.value`: the number `2384.333"), "{err}");
    assert!(err.contains("has 200004 significant digits, more than the 100") && err.len() < 2000, "{err}");
}
