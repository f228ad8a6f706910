//! The LaTeX outputs (`derive --format latex`, `derive --steps --format latex`) are checked
//! structurally, since pdflatex is not at hand: a small TeX reader follows text and math mode,
//! brace groups, environments, `\left`/`\right` pairs and the sub- and superscripts of each
//! nucleus, and refuses what stops pdflatex (a double subscript, a `_` outside math, a `_` with no
//! argument, an unbalanced brace or environment, a `\left` closed in another row) or what amsmath
//! renders wrongly (a `\\` ending the last row of an `align`: an empty numbered line). Rows of
//! sums must be broken: no line of a display longer than 300 characters outside a matrix.
//!
//! Every spec is checked, and variants of the thesis's layouts whose names use `_` in every
//! position an identifier allows (leading, trailing, doubled), digits and greek letters.

use gyrodyn_deriver::print::Style;
use gyrodyn_deriver::report::{equations_text, steps_text};
use gyrodyn_deriver::{Limits, derive_file, derive_str};
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    /// A control word or symbol, without its backslash (`mathrm`, `\`, `_`, `[`).
    Cs(String),
    Open,
    Close,
    Sub,
    Sup,
    Dollar,
    Amp,
    Space,
    Char(char),
}

fn tokenize(s: &str) -> Vec<Tok> {
    let c: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        match c[i] {
            '%' => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
                continue;
            }
            '\\' => {
                let mut j = i + 1;
                while j < c.len() && c[j].is_ascii_alphabetic() {
                    j += 1;
                }
                if j == i + 1 {
                    j = (i + 2).min(c.len());
                }
                out.push(Tok::Cs(c[i + 1..j].iter().collect()));
                i = j;
                continue;
            }
            '{' => out.push(Tok::Open),
            '}' => out.push(Tok::Close),
            '_' => out.push(Tok::Sub),
            '^' => out.push(Tok::Sup),
            '$' => out.push(Tok::Dollar),
            '&' => out.push(Tok::Amp),
            ch if ch.is_whitespace() => out.push(Tok::Space),
            ch => out.push(Tok::Char(ch)),
        }
        i += 1;
    }
    out
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Mode {
    Text,
    Math,
}

/// What ends the list being read.
#[derive(Clone, Debug, PartialEq)]
enum End {
    Eof,
    Close,
    Dollar,
    Display,
    Env(String),
}

struct Reader {
    t: Vec<Tok>,
    i: usize,
}

/// Environments whose body is math, entered from text.
const DISPLAY_ENVS: &[&str] = &["align", "align*", "equation", "equation*", "multline", "multline*", "gather"];
/// Environments inside math.
const MATH_ENVS: &[&str] = &["bmatrix", "split", "aligned"];

impl Reader {
    fn err(&self, msg: &str) -> String {
        let from = self.i.saturating_sub(12);
        let around: String = self.t[from..(self.i + 4).min(self.t.len())]
            .iter()
            .map(|t| match t {
                Tok::Cs(s) => format!("\\{s}"),
                Tok::Open => "{".into(),
                Tok::Close => "}".into(),
                Tok::Sub => "_".into(),
                Tok::Sup => "^".into(),
                Tok::Dollar => "$".into(),
                Tok::Amp => "&".into(),
                Tok::Space => " ".into(),
                Tok::Char(c) => c.to_string(),
            })
            .collect();
        format!("{msg} near `{around}`")
    }

    fn next(&mut self) -> Option<Tok> {
        let t = self.t.get(self.i).cloned();
        self.i += 1;
        t
    }

    fn skip_space(&mut self) {
        while self.t.get(self.i) == Some(&Tok::Space) {
            self.i += 1;
        }
    }

    /// The raw characters of a `{...}` argument (an environment's name, a package).
    fn raw_group(&mut self) -> Result<String, String> {
        self.skip_space();
        if self.next() != Some(Tok::Open) {
            return Err(self.err("expected `{`"));
        }
        let mut s = String::new();
        loop {
            match self.next() {
                Some(Tok::Close) => return Ok(s),
                Some(Tok::Char(c)) => s.push(c),
                Some(Tok::Space) => s.push(' '),
                _ => return Err(self.err("unexpected token in a name argument")),
            }
        }
    }

    /// An argument: a brace group read in `mode`, or a single token.
    fn argument(&mut self, mode: Mode, env: Option<&str>) -> Result<(), String> {
        self.skip_space();
        match self.next() {
            Some(Tok::Open) => self.list(mode, End::Close, env),
            Some(Tok::Char(_)) => Ok(()),
            Some(Tok::Cs(name)) => self.control(&name, mode, env, &mut None, &mut 0, false).map(|_| ()),
            _ => Err(self.err("missing argument")),
        }
    }

    /// Reads one control sequence (its name already taken); returns whether it made a nucleus.
    fn control(
        &mut self,
        name: &str,
        mode: Mode,
        env: Option<&str>,
        nucleus: &mut Option<(bool, bool)>,
        lefts: &mut usize,
        in_list: bool,
    ) -> Result<bool, String> {
        match (mode, name) {
            (_, "begin") => {
                let e = self.raw_group()?;
                let envs = if mode == Mode::Text { DISPLAY_ENVS } else { MATH_ENVS };
                if envs.contains(&e.as_str()) {
                    self.list(Mode::Math, End::Env(e.clone()), Some(&e))?;
                } else if mode == Mode::Text && e == "tabular" {
                    self.raw_group()?;
                    self.list(Mode::Text, End::Env(e.clone()), Some(&e))?;
                } else if mode == Mode::Text && e == "document" {
                    self.list(Mode::Text, End::Env(e.clone()), Some(&e))?;
                } else {
                    return Err(self.err(&format!("environment `{e}` not allowed in {mode:?} mode")));
                }
                Ok(true)
            }
            (_, "end") => Err(self.err("`\\end` without its `\\begin`")),
            (Mode::Text, "[") => {
                self.list(Mode::Math, End::Display, None)?;
                Ok(false)
            }
            (Mode::Text, "section" | "subsection") => {
                self.skip_space();
                if self.t.get(self.i) == Some(&Tok::Char('*')) {
                    self.i += 1;
                }
                self.argument(Mode::Text, env)?;
                Ok(false)
            }
            (Mode::Text, "texttt" | "textbf" | "emph") => {
                self.argument(Mode::Text, env)?;
                Ok(false)
            }
            (Mode::Text, "documentclass" | "usepackage") => {
                self.skip_space();
                if self.t.get(self.i) == Some(&Tok::Char('[')) {
                    while self.next() != Some(Tok::Char(']')) {
                        if self.i >= self.t.len() {
                            return Err(self.err("unclosed `[`"));
                        }
                    }
                }
                self.raw_group()?;
                Ok(false)
            }
            (Mode::Text, "^" | "~") => {
                // Text accents: `\^{}`.
                self.argument(Mode::Text, env)?;
                Ok(false)
            }
            (Mode::Text, "noindent" | "par" | "textbackslash" | "_" | "%" | "$" | "#" | "&" | "{" | "}" | "\\") => {
                Ok(false)
            }
            (Mode::Math, "text") => {
                self.argument(Mode::Text, None)?;
                Ok(true)
            }
            (Mode::Math, "mathrm") => {
                self.argument(Mode::Math, env)?;
                Ok(true)
            }
            (Mode::Math, "frac") => {
                self.argument(Mode::Math, env)?;
                self.argument(Mode::Math, env)?;
                Ok(true)
            }
            (Mode::Math, "dot" | "ddot") => {
                self.argument(Mode::Math, env)?;
                Ok(true)
            }
            (Mode::Math, "left" | "right") => {
                if !in_list {
                    return Err(self.err("`\\left`/`\\right` as a script"));
                }
                self.skip_space();
                match self.next() {
                    Some(Tok::Char(_) | Tok::Cs(_)) => {}
                    _ => return Err(self.err("missing delimiter")),
                }
                if name == "left" {
                    *lefts += 1;
                } else if *lefts == 0 {
                    return Err(self.err("`\\right` without `\\left` in this row"));
                } else {
                    *lefts -= 1;
                }
                Ok(true)
            }
            (Mode::Math, "," | "quad" | "qquad" | " " | ";" | "!") => {
                *nucleus = None;
                Ok(false)
            }
            (Mode::Math, "nonumber") => Ok(false),
            (Mode::Math, "\\") => {
                if !env.is_some_and(|e| DISPLAY_ENVS.contains(&e) || MATH_ENVS.contains(&e)) {
                    return Err(self.err("`\\\\` outside an alignment"));
                }
                if *lefts != 0 {
                    return Err(self.err("row ends inside `\\left`"));
                }
                *nucleus = None;
                Ok(false)
            }
            (Mode::Math, n) if n.chars().all(|c| c.is_ascii_alphabetic()) || n == "_" => Ok(true),
            (m, n) => Err(self.err(&format!("control sequence `\\{n}` not expected in {m:?} mode"))),
        }
    }

    /// Reads a list up to `end`.
    fn list(&mut self, mode: Mode, end: End, env: Option<&str>) -> Result<(), String> {
        let mut nucleus: Option<(bool, bool)> = None;
        let mut lefts = 0usize;
        let mut last_was_row_end = false;
        loop {
            let Some(tok) = self.next() else {
                return if end == End::Eof { Ok(()) } else { Err(self.err(&format!("unclosed {end:?}"))) };
            };
            let row_end = tok == Tok::Cs("\\".into());
            match tok {
                Tok::Space => continue,
                Tok::Close => {
                    if end != End::Close {
                        return Err(self.err("unbalanced `}`"));
                    }
                    break;
                }
                Tok::Dollar if mode == Mode::Math => {
                    if end != End::Dollar {
                        return Err(self.err("`$` inside display math"));
                    }
                    break;
                }
                Tok::Dollar => self.list(Mode::Math, End::Dollar, None)?,
                Tok::Cs(ref n) if n == "]" && mode == Mode::Math => {
                    if end != End::Display {
                        return Err(self.err("`\\]` without `\\[`"));
                    }
                    break;
                }
                Tok::Cs(ref n) if n == "end" => {
                    let e = self.raw_group()?;
                    if end != End::Env(e.clone()) {
                        return Err(self.err(&format!("`\\end{{{e}}}` closes {end:?}")));
                    }
                    if e.starts_with("align") && last_was_row_end {
                        return Err(self.err("the last row of an `align` ends with `\\\\` (an empty numbered line)"));
                    }
                    break;
                }
                Tok::Cs(n) => {
                    if self.control(&n, mode, env, &mut nucleus, &mut lefts, true)? && mode == Mode::Math {
                        nucleus = Some((false, false));
                    }
                }
                Tok::Sub | Tok::Sup if mode == Mode::Text => {
                    return Err(self.err("`_` or `^` outside math"));
                }
                Tok::Sub | Tok::Sup => {
                    let sub = tok == Tok::Sub;
                    let (has_sub, has_sup) = nucleus.unwrap_or((false, false));
                    if (sub && has_sub) || (!sub && has_sup) {
                        return Err(self.err(if sub { "double subscript" } else { "double superscript" }));
                    }
                    self.argument(Mode::Math, env)?;
                    nucleus = Some((has_sub || sub, has_sup || !sub));
                }
                Tok::Amp => {
                    let allowed = env.is_some_and(|e| e != "document");
                    if !allowed {
                        return Err(self.err("`&` outside an alignment"));
                    }
                    if mode == Mode::Math && lefts != 0 {
                        return Err(self.err("cell ends inside `\\left`"));
                    }
                    nucleus = None;
                }
                Tok::Open => {
                    self.list(mode, End::Close, env)?;
                    nucleus = Some((false, false));
                }
                Tok::Char('#') => return Err(self.err("raw `#`")),
                Tok::Char('`') if mode == Mode::Text => return Err(self.err("raw backquote")),
                Tok::Char(_) => nucleus = Some((false, false)),
            }
            last_was_row_end = row_end;
        }
        if lefts != 0 {
            return Err(self.err("`\\left` without `\\right`"));
        }
        Ok(())
    }
}

/// Checks a LaTeX document or fragment; the error names the first problem and where it is.
fn check_latex(s: &str) -> Result<(), String> {
    let mut r = Reader { t: tokenize(s), i: 0 };
    r.list(Mode::Text, End::Eof, None)?;
    for (n, line) in s.lines().enumerate() {
        if line.len() > 300 && !line.contains("bmatrix") {
            return Err(format!("line {} is {} characters long: a sum not broken", n + 1, line.len()));
        }
        // A matrix's entries, and the lines of an entry broken within its cell.
        if let Some(cell) = line
            .split("\\begin{bmatrix}")
            .skip(1)
            .flat_map(|m| m.split('&'))
            .flat_map(|c| c.split(" \\\\ "))
            .find(|c| c.len() > 200)
        {
            return Err(format!("line {}: a matrix entry of {} characters, not broken: {cell}", n + 1, cell.len()));
        }
    }
    Ok(())
}

/// Both LaTeX outputs of a spec, checked.
fn check_both(text: &str, what: &str) {
    let out = derive_str(text, "variant.yaml", &Limits::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
    for (kind, t) in [
        ("--format latex", equations_text(&out.derivation, &out.equations, Style::Latex)),
        ("--steps --format latex", steps_text(&out.derivation, &out.equations, Style::Latex)),
    ] {
        if let Err(e) = check_latex(&t) {
            panic!("{what}, {kind}: {e}");
        }
    }
}

/// `text` with whole identifiers renamed.
fn rename(text: &str, map: &[(&str, &str)]) -> String {
    let mut out = String::new();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        let w = std::mem::take(word);
        *out += map.iter().find(|(a, _)| *a == w).map_or(w.as_str(), |(_, b)| b);
    };
    for c in text.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

fn spec_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs").join(name)).unwrap()
}

/// The reader itself refuses what the outputs had before they were fixed.
#[test]
fn the_reader_refuses_what_stops_pdflatex() {
    for (bad, why) in [
        ("$K_\\mathrm{crown}_{unit.cage}$", "double subscript"),
        ("\\[ r_\\mathrm{crown}_{unit.wheel}^N = 0 \\]", "double subscript"),
        ("$a_{1}^{2}^{3}$", "double superscript"),
        ("$x_a_b$", "double subscript"),
        ("$a_}$", "missing argument"),
        ("\\begin{align}\na &= b \\\\\nc &= d \\\\\n\\end{align}\n", "last row"),
        ("\\begin{align}\na &= \\left(b \\\\\n&\\quad + c\\right)\n\\end{align}\n", "inside `\\left`"),
        ("text_with_underscore", "outside math"),
        ("\\begin{align}\na &= b\n\\end{align*}", "closes"),
        ("$\\frac{1}{2$", "`$`"),
        ("\\[ x = 1", "unclosed"),
    ] {
        let e = check_latex(bad).expect_err(bad);
        assert!(e.contains(why), "`{bad}`: {e}");
    }
    let long = format!("\\[ x = {} \\]", vec!["a"; 200].join(" + "));
    assert!(check_latex(&long).unwrap_err().contains("not broken"));
    let wide = format!("\\[ T = \\begin{{bmatrix}} {} & 1 \\end{{bmatrix}} \\]", vec!["a"; 200].join(" + "));
    assert!(check_latex(&wide).unwrap_err().contains("matrix entry"));
    // And accepts the constructs the outputs use.
    for good in [
        "\\section*{a\\_b} \\noindent $\\mathrm{crown\\_unit}$\\par",
        "\\[ K_{\\mathrm{crown\\_unit.cage}}\\ \\text{(rotational)} = \\frac{1}{2} I_{Gxx} \\sin^{2}{\\alpha} \\dot{\\phi}^{2} \\]",
        "\\begin{align}\na &= \\left(b\\right. \\nonumber \\\\\n&\\quad \\left. + c\\right) \\ddot{\\phi}\n\\end{align}\n",
        "\\[ T_{2}^{0} = \\begin{bmatrix} 1 & 0 \\\\ 0 & 1 \\end{bmatrix} \\]",
        "\\[ T = \\begin{bmatrix} \\begin{aligned}&a \\\\ &\\quad + b\\end{aligned} & 0 \\end{bmatrix} \\]",
        "\\begin{tabular}{ll}\n\\texttt{i} & $x_{H}$ \\\\\n\\end{tabular}\n",
    ] {
        check_latex(good).unwrap_or_else(|e| panic!("`{good}`: {e}"));
    }
}

/// `derive --steps --format latex` and `--format latex` of every spec.
#[test]
fn latex_of_every_spec_is_well_formed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "yaml") {
            let out = derive_file(&path, &Limits::default()).unwrap();
            let steps = steps_text(&out.derivation, &out.equations, Style::Latex);
            assert!(
                steps.contains("\\documentclass{article}") && steps.trim_end().ends_with("\\end{document}"),
                "{}: not a whole document",
                path.display()
            );
            for t in [equations_text(&out.derivation, &out.equations, Style::Latex), steps] {
                if let Err(e) = check_latex(&t) {
                    panic!("{}: {e}", path.display());
                }
            }
            n += 1;
        }
    }
    assert!(n >= 10);
}

/// Gyroscope, body, coordinate and parameter names with `_` anywhere an identifier allows it,
/// digits and greek letters: the README's `--steps --format latex > steps.tex && pdflatex
/// steps.tex` must hold for any valid spec.
#[test]
fn latex_of_names_with_underscores_and_digits_is_well_formed() {
    let layout = spec_text("single_gyro.yaml");
    for gyro in ["crown_unit", "g2", "_g", "g_", "a__b", "G_7x", "crown_unit_2"] {
        check_both(&rename(&layout, &[("crown", gyro)]), &format!("gyroscope `{gyro}`"));
    }
    let renamed = [
        ("crown", "crown_unit"),
        ("phi", "phi_1"),
        ("alpha", "alpha_"),
        ("gamma", "_gamma2"),
        ("m_H", "m__H"),
        ("z_G", "z_G_2"),
        ("I_Wzz", "I_Wzz_"),
        ("b_phi", "b_phi_psi"),
        ("m_W", "mW3"),
    ];
    check_both(&rename(&layout, &renamed), "renamed coordinates and parameters");
    // Parameters `a1`, `k1`, `c1`, `grp1` push the group names to `grp_1, grp_2, ...`.
    let crowded = layout.replace("parameters:\n", "parameters:\n  a1: 1\n  k1: 1\n  c1: 1\n  grp1: 1\n");
    assert_ne!(crowded, layout);
    check_both(&crowded, "group names `grp_k`");
    let dh = spec_text("single_gyro_dh.yaml");
    let dh_renamed = [("head", "head_1"), ("cage", "cage__x"), ("wheel", "_wheel"), ("gamma", "gamma_C_")];
    check_both(&rename(&dh, &dh_renamed), "DH bodies named with `_`");
    // Several gyroscopes with such names, and a longer chain.
    let five = spec_text("five_gyro.yaml");
    check_both(&rename(&five, &[("forehead", "fore_head"), ("back", "back_"), ("left", "_l")]), "five gyroscopes");
}
