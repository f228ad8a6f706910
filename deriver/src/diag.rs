//! Diagnostics for bad input: every error names the file, the line and
//! column, and the key path (`gyroscopes[1].wheel.inertia`), says what was
//! expected and what was found, and where useful suggests the fix.

use serde::Serialize;
use std::fmt;

/// A number for a message: as Rust prints it (`0.05`, `11400`), except that a magnitude of 1e15
/// or more, or under 1e-9, is in exponent form (`1e300`, not a 1 and 300 zeros).
pub fn show_number(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() >= 1e15 || x.abs() < 1e-9) { format!("{x:e}") } else { format!("{x}") }
}

/// A value for a message: as written when it is at most 80 characters, else its first 60 and
/// `...` (the source line shown under the message has the rest; a 200,000-digit number had been
/// printed whole).
pub fn shorten(s: &str) -> String {
    if s.chars().count() > 80 { format!("{}...", s.chars().take(60).collect::<String>()) } else { s.to_string() }
}

/// How serious a diagnostic is.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The input is rejected.
    Error,
    /// The input is accepted, but probably not what was meant.
    Warning,
}

/// What kind of failure a diagnostic reports; the CLI's exit code follows it
/// (1 for [`Kind::Io`], 3 for [`Kind::Limit`], 2 otherwise).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Kind {
    /// The input itself is wrong (the default).
    #[default]
    Input,
    /// The file could not be read.
    Io,
    /// A resource limit (size, nesting, aliases, gyroscope count) was reached.
    Limit,
}

/// A source location: 1-based line and column plus the byte range.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    /// 1-based line (0 when unknown).
    pub line: u32,
    /// 1-based column (0 when unknown).
    pub column: u32,
    /// Byte offset of the start.
    pub start: usize,
    /// Byte length.
    pub len: usize,
}

/// One problem found in an input file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The file as the user named it.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// Key path inside the document, e.g. `gyroscopes[1].wheel.inertia`
    /// (empty for the document itself).
    pub path: String,
    /// What is wrong: what was expected and what was found.
    pub message: String,
    /// How to fix it, when there is an obvious fix.
    pub help: Option<String>,
    /// Byte range of the offending text, for source rendering.
    #[serde(skip)]
    pub span: Option<(usize, usize)>,
    /// Input error, unreadable file or resource limit.
    #[serde(skip)]
    pub kind: Kind,
}

impl Diagnostic {
    /// A new error at `loc`.
    pub fn error(file: &str, loc: Loc, path: &str, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            file: file.to_string(),
            line: loc.line,
            column: loc.column,
            path: path.to_string(),
            message: message.into(),
            help: None,
            span: (loc.line > 0).then_some((loc.start, loc.len)),
            kind: Kind::Input,
        }
    }

    /// A new warning at `loc`.
    pub fn warning(file: &str, loc: Loc, path: &str, message: impl Into<String>) -> Diagnostic {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(file, loc, path, message) }
    }

    /// Marks the diagnostic as a [`Kind`] other than plain bad input.
    pub fn of_kind(mut self, kind: Kind) -> Diagnostic {
        self.kind = kind;
        self
    }

    /// Adds a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }
}

impl Diagnostic {
    /// The first line: `file:line:col: error: at `path`: message` (`file: error: ...` when the
    /// diagnostic has no position, as for a file that cannot be read).
    pub fn headline(&self) -> String {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let at = if self.path.is_empty() { String::new() } else { format!("at `{}`: ", self.path) };
        if self.line == 0 {
            // No position (the file could not be read at all): no made-up line 0.
            return format!("{}: {sev}: {at}{}", self.file, self.message);
        }
        format!("{}:{}:{}: {sev}: {at}{}", self.file, self.line, self.column, self.message)
    }
}

impl fmt::Display for Diagnostic {
    /// The headline and, when there is one, an indented help line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.headline())?;
        if let Some(h) = &self.help {
            write!(f, "\n  help: {h}")?;
        }
        Ok(())
    }
}

/// A rejected input: one or more diagnostics (errors first, then warnings).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecError {
    /// Everything found, in source order within each severity.
    pub diagnostics: Vec<Diagnostic>,
}

impl SpecError {
    /// A single-error failure.
    pub fn single(d: Diagnostic) -> SpecError {
        SpecError { diagnostics: vec![d] }
    }

    /// The errors only.
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Error)
    }

    /// The class of the failure, for an exit code: [`Kind::Io`] when every error is one, else
    /// [`Kind::Limit`] when some error is one, else [`Kind::Input`].
    pub fn kind(&self) -> Kind {
        if self.errors().next().is_some() && self.errors().all(|d| d.kind == Kind::Io) {
            Kind::Io
        } else if self.errors().any(|d| d.kind == Kind::Limit) {
            Kind::Limit
        } else {
            Kind::Input
        }
    }

    /// Renders every diagnostic with the offending source line and a caret
    /// under the location, compiler style.
    pub fn render(&self, source: &str) -> String {
        self.diagnostics.iter().map(|d| render_one(d, source)).collect::<Vec<_>>().join("\n")
    }
}

/// Renders one diagnostic with its source line and a caret under the span.
pub fn render_one(d: &Diagnostic, source: &str) -> String {
    let mut out = d.headline();
    let line = (d.line > 0).then(|| source.lines().nth(d.line as usize - 1)).flatten();
    let gutter = " ".repeat(d.line.to_string().len());
    if let Some(text) = line {
        let shown: String = text.chars().take(200).collect();
        let n = shown.chars().count();
        let col = (d.column.max(1) as usize - 1).min(n);
        // The span is in bytes; the caret is as wide as its characters (`ζ` is two bytes).
        let chars = |(start, len): (usize, usize)| source.get(start..start + len).map_or(len, |t| t.chars().count());
        let width = d.span.map_or(1, |sp| chars(sp).clamp(1, n.saturating_sub(col).max(1))).min(80);
        let lead: String = shown.chars().take(col).map(|c| if c == '\t' { '\t' } else { ' ' }).collect();
        out += &format!("\n{gutter} |\n{} | {shown}\n{gutter} | {lead}{}", d.line, "^".repeat(width));
    }
    if let Some(h) = &d.help {
        out += &format!("\n{gutter} = help: {h}");
    }
    out
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

/// Levenshtein distance, for "did you mean" suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest candidate to `word`, if one is close enough to be a typo.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lw = word.to_lowercase();
    let lw_len = lw.chars().count();
    // The largest distance that still counts as a typo of `c`: a third of its length (at least
    // one), or two for names longer than three bytes.
    let allowed = |c: &str| {
        let n = c.chars().count();
        ((n / 3).max(1)).max(if c.len() > 3 { 2 } else { 0 })
    };
    // The distance is at least the difference in length, so a candidate that cannot be within
    // `allowed` is skipped before the edit distance, whose time and memory grow with the
    // candidate's length (a 300 MB one-line "header" took minutes and 7.6 GB).
    // The distance is taken on the lowercase forms, whose length can differ (`İ` lowercases to
    // two chars): count those, without building them.
    let lower_len = |c: &str| c.chars().map(|ch| ch.to_lowercase().count()).sum::<usize>();
    candidates
        .into_iter()
        .filter(|c| lower_len(c).abs_diff(lw_len) <= allowed(c))
        .map(|c| (edit_distance(&lw, &c.to_lowercase()), c))
        .filter(|(d, c)| *d <= allowed(c))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(show_number(1e300), "1e300");
        assert_eq!(show_number(-1e308), "-1e308");
        assert_eq!(show_number(1e-300), "1e-300");
        // Ordinary numbers as Rust prints them.
        for (x, s) in
            [(0.05, "0.05"), (11400.0, "11400"), (0.0, "0"), (1.383529e-5, "0.00001383529"), (1e14, "100000000000000")]
        {
            assert_eq!(show_number(x), s);
        }
    }

    #[test]
    fn suggestions_find_typos() {
        assert_eq!(suggest("intertia", ["mass", "com", "inertia"]), Some("inertia"));
        assert_eq!(suggest("mas", ["mass", "com", "inertia"]), Some("mass"));
        assert_eq!(suggest("zzzzzz", ["mass", "com"]), None);
    }

    /// `suggest` without the length pre-filter: the definition the pre-filter must not change.
    fn suggest_by_distance<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
        let lw = word.to_lowercase();
        candidates
            .iter()
            .map(|c| (edit_distance(&lw, &c.to_lowercase()), *c))
            .filter(|(d, c)| *d <= (c.chars().count() / 3).max(1) || (*d <= 2 && c.len() > 3))
            .min_by_key(|(d, _)| *d)
            .map(|(_, c)| c)
    }

    #[test]
    fn the_length_pre_filter_changes_no_suggestion() {
        let huge = "x".repeat(1 << 16);
        // `İ` lowercases to two chars: the candidate `İİİİİİ` is 6 chars, its lowercase form 12.
        let dotted = "İİİİİİ".to_lowercase();
        let words = ["tau_phi", "inertia", "i", "İİİ", "iii", "mass", "phi_ddot", "a", "", dotted.as_str()];
        let candidates = [
            "tau_ph",
            "tau_phi_dot",
            "inertia_of_the_head",
            "in",
            "İİİİİİ",
            "ii",
            "masses",
            "m",
            "phi_dot",
            "phi_dott",
            "",
            huge.as_str(),
        ];
        for w in words {
            for c in candidates {
                assert_eq!(suggest(w, [c]), suggest_by_distance(w, &[c]), "word {w:?}, candidate {c:?}");
            }
            assert_eq!(suggest(w, candidates), suggest_by_distance(w, &candidates), "word {w:?}");
        }
    }

    #[test]
    fn render_shows_line_and_caret() {
        let src = "a: 1\nmass: -3\n";
        let d = Diagnostic::error("f.yaml", Loc { line: 2, column: 7, start: 11, len: 2 }, "mass", "must be positive")
            .with_help("use a positive number");
        let r = render_one(&d, src);
        assert!(r.contains("f.yaml:2:7: error: at `mass`: must be positive"), "{r}");
        assert!(r.contains("2 | mass: -3"), "{r}");
        assert!(r.contains("|       ^^"), "{r}");
        assert!(r.ends_with("= help: use a positive number"), "{r}");
        // A two-byte character gets one caret.
        let src = "p:\n  ζ: 1\n";
        let d = Diagnostic::error("f.yaml", Loc { line: 2, column: 3, start: 5, len: 2 }, "p.ζ", "bad name");
        let r = render_one(&d, src);
        assert!(r.ends_with("2 |   ζ: 1\n  |   ^"), "{r}");
    }
}
