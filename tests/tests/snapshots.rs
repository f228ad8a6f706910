//! Snapshots of the printed equations: what a reviewer sees in a diff.
//!
//! Every spec's grouped equations, and for the thesis's system also the
//! LaTeX form and the whole `--steps` report, are pinned here. These were
//! accepted only after the equations were checked against the independent
//! oracle (`oracle_agreement.rs`) and against the thesis term by term
//! (`deriver/tests/thesis_errata.rs`). When one changes, review the diff
//! like code: `cargo insta review` (or `INSTA_UPDATE=always` and `git diff`).

use gyrodyn_deriver::print::Style;
use gyrodyn_deriver::report::{equations_text, steps_text};
use gyrodyn_deriver::{Limits, derive_file};
use std::path::Path;

fn spec(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs").join(name)
}

#[test]
fn equations_of_every_spec() {
    insta::glob!("../../specs", "*.yaml", |path| {
        let out = derive_file(path, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
        insta::assert_snapshot!(equations_text(&out.derivation, &out.equations, Style::Text));
    });
}

#[test]
fn single_gyro_latex() {
    let out = derive_file(&spec("single_gyro.yaml"), &Limits::default()).unwrap();
    insta::assert_snapshot!(equations_text(&out.derivation, &out.equations, Style::Latex));
}

#[test]
fn single_gyro_steps() {
    let out = derive_file(&spec("single_gyro.yaml"), &Limits::default()).unwrap();
    insta::assert_snapshot!(steps_text(&out.derivation, &out.equations, Style::Text));
}

#[test]
fn single_gyro_steps_latex() {
    let out = derive_file(&spec("single_gyro.yaml"), &Limits::default()).unwrap();
    insta::assert_snapshot!(steps_text(&out.derivation, &out.equations, Style::Latex));
}

/// `derive --steps --format latex` is a complete document for every spec: environments balanced,
/// no LaTeX special character left raw in the prose (a `_` or `^` outside math stops pdflatex),
/// no double subscript in the math (`\alpha_{C}_dot` did).
#[test]
fn steps_latex_is_a_complete_document() {
    insta::glob!("../../specs", "*.yaml", |path| {
        let out = derive_file(path, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
        let t = steps_text(&out.derivation, &out.equations, Style::Latex);
        let name = path.display();
        assert!(t.contains("\\documentclass{article}") && t.trim_end().ends_with("\\end{document}"), "{name}");
        for env in ["document", "tabular", "align", "bmatrix"] {
            let (b, e) =
                (t.matches(&format!("\\begin{{{env}}}")).count(), t.matches(&format!("\\end{{{env}}}")).count());
            assert_eq!(b, e, "{name}: \\begin{{{env}}} {b} times, \\end {e}");
        }
        // Remove display math, inline math and align blocks; what is left is prose.
        let mut prose = String::new();
        let mut rest = t.as_str();
        let mut math = false;
        while !rest.is_empty() {
            let next = if math {
                ["\\]", "$", "\\end{align}"].iter().filter_map(|m| rest.find(m).map(|i| (i, m.len()))).min()
            } else {
                ["\\[", "$", "\\begin{align}"].iter().filter_map(|m| rest.find(m).map(|i| (i, m.len()))).min()
            };
            let Some((i, len)) = next else {
                if !math {
                    prose += rest;
                }
                break;
            };
            if !math {
                prose += &rest[..i];
            } else {
                let m = &rest[..i];
                let double =
                    m.match_indices("}_").any(|(k, _)| m[..k].rfind("_{").is_some_and(|j| !m[j..k].contains('}')));
                assert!(!double, "{name}: double subscript in {m}");
            }
            rest = &rest[i + len..];
            math = !math;
        }
        for line in prose.lines().filter(|l| !l.starts_with('%')) {
            let raw = |c: char| line.match_indices(c).any(|(k, _)| !line[..k].ends_with('\\'));
            assert!(!raw('_') && !raw('^') && !line.contains('`'), "{name}: raw special character in `{line}`");
        }
    });
}
