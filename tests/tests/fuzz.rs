//! A structure-aware mutation fuzzer over the whole pipeline: spec parsing,
//! validation, derivation, grouping, printing and code emission.
//!
//! Seeds are every shipped spec and every corpus spec. Each input is a seed
//! mutated at the byte, line or token level (numbers and names swapped for
//! hostile values — NaN, huge exponents, zero vectors, irrational angles,
//! keywords, other seeds' lines). An input passes when the pipeline returns
//! (success or a diagnostic that names a line) without panicking, within
//! the time limit. Failing inputs are written to `target/fuzz-failures/`.
//!
//! The normal test run uses a fixed budget (deterministic seed); set
//! `GYRODYN_FUZZ_SECONDS=600` (and optionally `GYRODYN_FUZZ_SEED`) for a
//! long campaign:
//!
//! ```text
//! GYRODYN_FUZZ_SECONDS=600 cargo test --release -p gyrodyn-tests --test fuzz -- --nocapture
//! ```

use gyrodyn_deriver::{Error, Limits, derive_str};
use gyrodyn_tests::random::Rng;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Hostile replacements for scalars.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "1e308",
    "-1e308",
    "1e-320",
    "1e999",
    ".nan",
    ".inf",
    "-.inf",
    "''",
    "~",
    "[]",
    "{}",
    "pi",
    "-pi/2",
    "x_H*x_H",
    "(z_G+z_H)^8",
    "1/0",
    "0x10",
    "1_000",
    "180",
    "90deg",
    "30deg",
    "1.5708",
    "y",
    "-z",
    "w",
    "[0, 0, 0]",
    "[1, 1, 0]",
    "[0, 0.6, 0.8]",
    "[0, 1]",
    "[[1,0,0],[0,1,0],[0,0,-1]]",
    "{xx: 1, yy: 1, zz: 1, xy: 2}",
    "{xx: 1, yx: 0}",
    "[[1, 0.5, 0], [0.5, 1, 0], [0, 0, 1]]",
    "[[1, 2], [3]]",
    "type",
    "phi",
    "alpha",
    "gamma",
    "phi_dot",
    "true",
    "null",
    "'a b'",
    "\"\\u0000\"",
    "&a x",
    "*a",
    "!tag x",
    "- x",
    "{value: -3}",
    "{value: 1, unit: furlong}",
    "{value: 1, unit: m/s^2}",
    "-0.0",
    "1e-5",
    "0.0000000001",
    "123456789012345678901234567890",
];

/// Hostile replacements for keys.
const KEYS: &[&str] = &[
    "mass",
    "com",
    "inertia",
    "axes",
    "dofs",
    "mount",
    "gimbal",
    "spin",
    "cage",
    "wheel",
    "position",
    "rotation",
    "axis",
    "angle",
    "coordinate",
    "motion",
    "damping",
    "limits",
    "speed",
    "value",
    "unit",
    "magnitude",
    "direction",
    "units",
    "parameters",
    "head",
    "gyroscopes",
    "coordinates",
    "bodies",
    "dh",
    "theta",
    "d",
    "a",
    "alpha",
    "base",
    "to_body",
    "intertia",
    "mas",
    "type",
    "name",
    "<<",
];

fn seeds() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for dir in [root.join("specs"), root.join("tests/corpus/specs")] {
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok().map(|e| e.path())).collect();
        files.sort();
        for f in files {
            if let Ok(text) = std::fs::read_to_string(&f) {
                out.push((f.file_name().unwrap().to_string_lossy().into_owned(), text));
            }
        }
    }
    out
}

fn pick<'a>(rng: &mut Rng, xs: &'a [&'a str]) -> &'a str {
    xs[(rng.next_u64() % xs.len() as u64) as usize]
}

fn idx(rng: &mut Rng, n: usize) -> usize {
    if n == 0 { 0 } else { (rng.next_u64() % n as u64) as usize }
}

/// Token boundaries: runs of identifier characters or number characters.
fn tokens(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let is_tok = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'.' || c == b'-';
        if is_tok(b[i]) {
            let start = i;
            while i < b.len() && is_tok(b[i]) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(rng: &mut Rng, seed: &str, other: &str) -> String {
    let mut s = seed.to_string();
    // Mostly one mutation, so that many inputs stay valid layouts and reach
    // derivation and code emission; sometimes several.
    let rounds = if idx(rng, 10) < 6 { 1 } else { 2 + idx(rng, 3) };
    for _ in 0..rounds {
        match idx(rng, 11) {
            9..=10 => {
                // Perturb a number: sign, scale, zero, tiny, huge.
                let toks: Vec<(usize, usize)> =
                    tokens(&s).into_iter().filter(|&(a, b)| s[a..b].parse::<f64>().is_ok()).collect();
                if toks.is_empty() {
                    continue;
                }
                let (a, b) = toks[idx(rng, toks.len())];
                let x: f64 = s[a..b].parse().unwrap_or(1.0);
                let y = match idx(rng, 6) {
                    0 => -x,
                    1 => x * 1000.0,
                    2 => x / 1000.0,
                    3 => 0.0,
                    4 => x * (0.5 + rng.unit()),
                    _ => x + 90.0,
                };
                s.replace_range(a..b, &format!("{y}"));
            }
            0..=2 => {
                // Replace a token with a hostile value.
                let toks = tokens(&s);
                if toks.is_empty() {
                    continue;
                }
                let (a, b) = toks[idx(rng, toks.len())];
                let v = pick(rng, VALUES);
                s.replace_range(a..b, v);
            }
            3 => {
                // Replace a key (token followed by ':') with another key.
                let toks: Vec<(usize, usize)> =
                    tokens(&s).into_iter().filter(|&(_, b)| s[b..].starts_with(':')).collect();
                if toks.is_empty() {
                    continue;
                }
                let (a, b) = toks[idx(rng, toks.len())];
                let k = pick(rng, KEYS);
                s.replace_range(a..b, k);
            }
            4 => {
                // Delete, duplicate or swap lines.
                let mut lines: Vec<String> = s.lines().map(String::from).collect();
                if lines.is_empty() {
                    continue;
                }
                let i = idx(rng, lines.len());
                match idx(rng, 3) {
                    0 => {
                        lines.remove(i);
                    }
                    1 => {
                        let l = lines[i].clone();
                        lines.insert(i, l);
                    }
                    _ => {
                        let j = idx(rng, lines.len());
                        lines.swap(i, j);
                    }
                }
                s = lines.join("\n") + "\n";
            }
            5 => {
                // Indent or dedent a line.
                let mut lines: Vec<String> = s.lines().map(String::from).collect();
                if lines.is_empty() {
                    continue;
                }
                let i = idx(rng, lines.len());
                if idx(rng, 2) == 0 {
                    lines[i] = format!("  {}", lines[i]);
                } else {
                    lines[i] = lines[i].trim_start().to_string();
                }
                s = lines.join("\n") + "\n";
            }
            6 => {
                // Splice a line from another seed.
                let theirs: Vec<&str> = other.lines().collect();
                if theirs.is_empty() {
                    continue;
                }
                let l = theirs[idx(rng, theirs.len())];
                let mut lines: Vec<String> = s.lines().map(String::from).collect();
                let i = idx(rng, lines.len() + 1);
                lines.insert(i.min(lines.len()), l.to_string());
                s = lines.join("\n") + "\n";
            }
            7 => {
                // Raw byte edits (kept as valid UTF-8).
                if s.is_empty() {
                    continue;
                }
                let mut bytes = s.into_bytes();
                let i = idx(rng, bytes.len());
                const BYTES: &[u8] = b"[]{}:,-&*!|>'\"#%@` \t\n0aZ";
                bytes[i] = BYTES[idx(rng, BYTES.len())];
                s = String::from_utf8_lossy(&bytes).into_owned();
            }
            _ => {
                // Truncate.
                let cut = idx(rng, s.len() + 1);
                let cut = (0..=cut).rev().find(|&c| s.is_char_boundary(c)).unwrap_or(0);
                s.truncate(cut);
            }
        }
    }
    s
}

/// Runs the whole pipeline on one input; `Err` describes a failure.
fn exercise(src: &str, limits: &Limits) -> Result<(), String> {
    let outcome = catch_unwind(AssertUnwindSafe(|| match derive_str(src, "fuzz.yaml", limits) {
        Ok(out) => {
            let text = gyrodyn_deriver::report::equations_text(
                &out.derivation,
                &out.equations,
                gyrodyn_deriver::print::Style::Text,
            );
            let json = gyrodyn_deriver::report::json(&out.derivation, &out.equations, "fuzz.yaml", false);
            // A layout whose constants are over the emitter's limit is refused with a located
            // diagnostic, like the engine's own limits.
            let code = match gyrodyn_emit::emit_file(&out, &gyrodyn_emit::Options::default(), "fuzz", "") {
                Ok(code) => code,
                Err(gyrodyn_emit::FileError::Constants(c)) => c.diagnostic("fuzz.yaml").to_string(),
                Err(gyrodyn_emit::FileError::Internal(m)) => return Err(format!("emitted code does not parse: {m}")),
            };
            if text.is_empty() || json.is_null() || code.is_empty() {
                return Err("empty output".to_string());
            }
            Ok(())
        }
        Err(Error::Spec(e)) => {
            if e.diagnostics.iter().any(|d| d.line == 0) {
                return Err(format!("a diagnostic without a line: {e}"));
            }
            let _ = e.render(src);
            Ok(())
        }
        Err(e) => Err(format!("an error that is not a diagnostic: {e}")),
    }));
    match outcome {
        Ok(r) => r,
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
    }
}

#[test]
fn mutated_specs_never_panic_or_hang() {
    let budget_secs: f64 = std::env::var("GYRODYN_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let fixed_iterations = 800usize;
    let seed: u64 = std::env::var("GYRODYN_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0xF022);
    let limits = Limits { max_terms: 200_000, ..Limits::default() };
    let seeds = seeds();
    assert!(seeds.len() > 50);
    let shipped = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")).unwrap().count();
    let mut rng = Rng::new(seed);
    let start = Instant::now();
    let (mut runs, mut accepted, mut slowest) = (0usize, 0usize, Duration::ZERO);
    let mut failures = Vec::new();
    loop {
        if budget_secs > 0.0 {
            if start.elapsed().as_secs_f64() > budget_secs {
                break;
            }
        } else if runs >= fixed_iterations {
            break;
        }
        // Shipped (valid) specs come first in `seeds`: prefer them.
        let a = if idx(&mut rng, 10) < 7 { idx(&mut rng, shipped) } else { idx(&mut rng, seeds.len()) };
        let b = idx(&mut rng, seeds.len());
        let input = mutate(&mut rng, &seeds[a].1, &seeds[b].1);
        let t = Instant::now();
        // Quiet while panics are caught and recorded; the default hook is back
        // for everything else (including this test's own assertions).
        std::panic::set_hook(Box::new(|_| {}));
        let r = exercise(&input, &limits);
        let _ = std::panic::take_hook();
        let dt = t.elapsed();
        slowest = slowest.max(dt);
        runs += 1;
        if r.is_ok() && gyrodyn_deriver::spec::parse_spec(&input, "f.yaml", &limits).is_ok() {
            accepted += 1;
        }
        let problem = match r {
            Err(e) => Some(e),
            Ok(()) if dt > Duration::from_secs(2) => Some(format!("slow: {dt:?}")),
            Ok(()) => None,
        };
        if let Some(p) = problem {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fuzz-failures");
            let _ = std::fs::create_dir_all(&dir);
            let f = dir.join(format!("failure-{runs}.yaml"));
            let _ = std::fs::write(&f, &input);
            failures.push(format!("{} (from {}): {p}", f.display(), seeds[a].0));
        }
    }
    println!(
        "fuzz: {runs} inputs in {:.1} s ({accepted} valid layouts), slowest {:.1} ms, {} failures",
        start.elapsed().as_secs_f64(),
        slowest.as_secs_f64() * 1e3,
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Mutations that break every input would test only the parser's first
    // error: in the fixed-budget run, at least 10% of the inputs must pass
    // validation and reach derivation (17% with the default seed, 17-18%
    // with seeds 1-3, when this bound was set).
    if budget_secs <= 0.0 {
        assert!(
            accepted * 10 >= runs,
            "only {accepted} of {runs} mutated inputs reached derivation (expected at least 10%)"
        );
    }
}
