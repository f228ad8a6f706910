//! A YAML document as a tree of located nodes.
//!
//! serde-saphyr parses (safe, panic-free, duplicate keys rejected, resource
//! budgets enforced); this module keeps every node's line, column and byte
//! range, and the raw source text of numbers so that `0.1` becomes exactly
//! 1/10 rather than the nearest double.

use crate::diag::{Diagnostic, Kind, Loc, SpecError};
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;

/// Resource limits of reading, deriving and emitting a spec. Every limit names itself in the
/// error that reports it, with the way to raise it: the CLI's `--max-...` flag of the same name
/// (`max_yaml_nodes` is `--max-yaml-nodes N`) or `derive!()`'s option (`max_yaml_nodes = N`).
#[derive(Clone, Debug)]
pub struct Limits {
    /// Largest spec file accepted, in bytes.
    pub max_spec_bytes: usize,
    /// Most YAML nodes (after alias expansion).
    pub max_yaml_nodes: usize,
    /// Deepest nesting of YAML collections; at most [`MAX_YAML_DEPTH_CEILING`] (a larger value
    /// reads as the ceiling).
    pub max_yaml_depth: usize,
    /// Most alias uses (`*name`).
    pub max_yaml_aliases: usize,
    /// Longest expression in a spec value, in characters.
    pub max_expression_chars: usize,
    /// Most gyroscopes in one layout.
    pub max_gyroscopes: usize,
    /// Most terms any derived polynomial may reach before the derivation
    /// stops with an error.
    pub max_terms: usize,
    /// Most terms, in total, of the parameter-only constants the emitted `Model::new` computes
    /// (checked by the emitter, not by a derivation): a long sum of parameters multiplies out
    /// into every product it enters, and the code's compile time grows faster than its size
    /// (release builds: 15,000 terms 11 s, 40,000 terms 71 s, 91,000 terms 18 minutes).
    pub max_constant_terms: usize,
}

/// The deepest YAML nesting any `max_yaml_depth` allows. The reader recurses once per level, and
/// a few thousand levels overflow an 8 MiB stack (2,000 did, with the limit raised); the YAML
/// scanner stops flow nesting (`[[[...`) at 255 levels anyway. A layout needs about six.
pub const MAX_YAML_DEPTH_CEILING: usize = 255;

impl Limits {
    /// The ceiling of the limit named `name` (`max_yaml_depth`, `max_expression_chars`) whatever
    /// it is raised to, with why, for the CLI's flags and `derive!()`'s options to refuse beyond
    /// it; `None` for a limit without one.
    pub fn ceiling(name: &str) -> Option<(usize, &'static str)> {
        match name {
            "max_yaml_depth" => Some((
                MAX_YAML_DEPTH_CEILING,
                "deeper YAML would overflow the reader's stack; a layout needs about six levels",
            )),
            "max_expression_chars" => {
                Some((crate::expr::MAX_EXPR_CHARS_CEILING, "give part of a longer expression a parameter of its own"))
            }
            _ => None,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_spec_bytes: 1 << 20,
            max_yaml_nodes: 50_000,
            max_yaml_depth: 32,
            max_yaml_aliases: 1_000,
            max_expression_chars: crate::expr::MAX_EXPR_CHARS,
            max_gyroscopes: 64,
            max_terms: 2_000_000,
            max_constant_terms: 20_000,
        }
    }
}

/// A located YAML node.
#[derive(Clone, Debug)]
pub struct Node {
    /// The content.
    pub value: Value,
    /// Where it is.
    pub loc: Loc,
    /// Where the mapping key that introduced it is (for "missing key"
    /// errors, which point at the parent key rather than at its first child).
    pub key_loc: Option<Loc>,
}

/// The content of a node.
#[derive(Clone, Debug)]
pub enum Value {
    /// A mapping, in document order.
    Map(Vec<(Key, Node)>),
    /// A sequence.
    Seq(Vec<Node>),
    /// A string (plain or quoted) that YAML does not read as a number.
    Str(String),
    /// A number: its source text and YAML's reading of it.
    Num {
        /// The text as written (`2384.53`).
        text: String,
        /// YAML's value.
        value: f64,
    },
    /// `true` / `false`.
    Bool(bool),
    /// `~`, `null` or an empty value.
    Null,
}

/// A mapping key with its location.
#[derive(Clone, Debug)]
pub struct Key {
    /// The key text.
    pub name: String,
    /// Where it is.
    pub loc: Loc,
}

impl Value {
    /// A short description for "expected X, found Y" messages.
    pub fn describe(&self) -> String {
        match self {
            Value::Map(_) => "a mapping".into(),
            Value::Seq(v) => format!("a list of {} item{}", v.len(), if v.len() == 1 { "" } else { "s" }),
            Value::Str(s) => format!("the text `{}`", truncate(s, 40)),
            Value::Num { text, .. } => format!("the number {}", truncate(text, 40)),
            Value::Bool(b) => format!("`{b}`"),
            Value::Null => "nothing (null)".into(),
        }
    }
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n { s.to_string() } else { format!("{}…", s.chars().take(n).collect::<String>()) }
}

/// What serde-saphyr hands us: the same tree with serde-saphyr's spans.
enum Raw {
    Map(Vec<(Spanned<String>, Spanned<Raw>)>),
    Seq(Vec<Spanned<Raw>>),
    Str(String),
    Float(f64),
    Int(i128),
    Bool(bool),
    Null,
}

impl<'de> Deserialize<'de> for Raw {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Raw;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a YAML value")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Raw, E> {
                Ok(Raw::Str(v.into()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Raw, E> {
                Ok(Raw::Str(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Raw, E> {
                Ok(Raw::Float(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Raw, E> {
                Ok(Raw::Int(v as i128))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Raw, E> {
                Ok(Raw::Int(v as i128))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<Raw, E> {
                Ok(Raw::Int(v))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<Raw, E> {
                Ok(Raw::Float(v as f64))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Raw, E> {
                Ok(Raw::Bool(v))
            }
            fn visit_unit<E: de::Error>(self) -> Result<Raw, E> {
                Ok(Raw::Null)
            }
            fn visit_none<E: de::Error>(self) -> Result<Raw, E> {
                Ok(Raw::Null)
            }
            fn visit_some<D2: Deserializer<'de>>(self, d: D2) -> Result<Raw, D2::Error> {
                Raw::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Raw, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element()? {
                    v.push(x);
                }
                Ok(Raw::Seq(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Raw, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = a.next_key()? {
                    let val = a.next_value()?;
                    v.push((k, val));
                }
                Ok(Raw::Map(v))
            }
        }
        d.deserialize_any(V)
    }
}

fn loc_of(l: &serde_saphyr::Location) -> Loc {
    let span = l.span();
    let (start, len) = match (span.byte_offset(), span.byte_len()) {
        (Some(s), Some(n)) => (s as usize, n as usize),
        _ => (0, 0),
    };
    Loc { line: l.line() as u32, column: l.column() as u32, start, len }
}

fn convert(src: &str, raw: Spanned<Raw>) -> Node {
    let loc = loc_of(&raw.referenced);
    let text_at = |loc: &Loc| src.get(loc.start..loc.start + loc.len).map(str::to_string);
    let value = match raw.value {
        Raw::Map(entries) => Value::Map(
            entries
                .into_iter()
                .map(|(k, v)| {
                    let kl = loc_of(&k.referenced);
                    let mut n = convert(src, v);
                    n.key_loc = Some(kl);
                    (Key { name: k.value, loc: kl }, n)
                })
                .collect(),
        ),
        Raw::Seq(items) => Value::Seq(items.into_iter().map(|v| convert(src, v)).collect()),
        Raw::Str(s) => Value::Str(s),
        Raw::Bool(b) => Value::Bool(b),
        Raw::Null => Value::Null,
        // The number's source text (read exactly as a decimal later). A node reached through an
        // alias points at the alias (`*c`), not at a number: then the shortest decimal that reads
        // back as the same f64, which is the decimal the anchor wrote (0.1, not 0.1000000000000000055...)
        // whenever that has at most 17 significant digits.
        Raw::Float(v) => Value::Num {
            text: text_at(&loc).filter(|t| t.trim().parse::<f64>() == Ok(v)).unwrap_or_else(|| format!("{v:?}")),
            value: v,
        },
        Raw::Int(v) => Value::Num {
            text: text_at(&loc).filter(|t| t.trim().parse::<f64>() == Ok(v as f64)).unwrap_or_else(|| v.to_string()),
            value: v as f64,
        },
    };
    Node { value, loc, key_loc: None }
}

/// Where the character `index` (counted in characters) of a string node's value is in `src`, the
/// spec's text: one character, its line and column, for an error inside an expression. `index`
/// may be the value's length (the end of the expression). Plain, `'single'` and `"double"`
/// quoted scalars and a block scalar's first line are read through `''` and backslash escapes
/// (`\t`, `\x41`, `\u00e9`; the span covers what stands for the character); `None` where the
/// source does not show the value character by character up to `index` (a value continued
/// over lines, an alias): point at the whole value then. (Errors had been reported one column
/// early in a quoted value and off by each escape.)
pub fn char_loc(src: &str, node: &Node, index: usize) -> Option<Loc> {
    let Value::Str(value) = &node.value else { return None };
    let mut want = value.chars();
    let text = src.get(node.loc.start..)?;
    let quote = text.chars().next().filter(|c| matches!(c, '\'' | '"'));
    let mut chars = text.char_indices().skip(usize::from(quote.is_some())).peekable();
    let (mut decoded, mut column) = (0, node.loc.column + u32::from(quote.is_some()));
    while let Some((at, c)) = chars.next() {
        // What stands in the source for the value's next character: its bytes, its columns, the
        // character it shows (`None` for an escape, whatever it decodes to), and whether it ends
        // the value instead (a line's end, the closing quote: the error can be there, no further).
        let (bytes, width, shows, ends) = match (quote, c) {
            (_, '\n' | '\r') => (c.len_utf8(), 1, None, true),
            (Some('"'), '\\') => {
                // (A backslash that ends a line continues the string on the next line and stands
                // for no character: the error is past it, on a line of its own: helper-70.)
                let (_, e) = chars.next().filter(|&(_, e)| !matches!(e, '\n' | '\r'))?;
                let hex = match e {
                    'x' => 2,
                    'u' => 4,
                    'U' => 8,
                    _ => 0,
                };
                let digits = (0..hex).take_while(|_| chars.next().is_some()).count();
                if digits < hex && decoded != index {
                    return None;
                }
                ((1 + e.len_utf8() + hex).min(text.len() - at), 2 + hex as u32, None, false)
            }
            (Some('\''), '\'') if chars.next_if(|&(_, n)| n == '\'').is_some() => (2, 2, Some('\''), false),
            (Some(q), c) if c == q => (c.len_utf8(), 1, None, true),
            _ => (c.len_utf8(), 1, Some(c), false),
        };
        if decoded == index {
            // The span covers what stands for the character: `''`, an escape, or the character.
            return Some(Loc { start: node.loc.start + at, column, len: bytes, line: node.loc.line });
        }
        if ends {
            return None;
        }
        // The source's characters, each one of the value's, until the one at `index`.
        match shows {
            Some(shown) if want.next() != Some(shown) => return None,
            None if want.next().is_none() => return None,
            _ => {}
        }
        decoded += 1;
        column += width;
    }
    // The end of a plain value that ends the file.
    (decoded == index && quote.is_none()).then(|| Loc {
        start: node.loc.start + text.len(),
        column,
        len: 1,
        line: node.loc.line,
    })
}

/// Refuses every non-finite number under `node` (at key path `path`): NaN, an infinity, or a
/// literal beyond the largest `f64` (`1e999`, a 1 and 400 zeros), each named with its key path.
fn non_finite(node: &Node, path: &str, src: &str, file: &str, out: &mut Vec<Diagnostic>) {
    match &node.value {
        Value::Map(entries) => {
            for (k, v) in entries {
                let p = if path.is_empty() { k.name.clone() } else { format!("{path}.{}", k.name) };
                non_finite(v, &p, src, file, out);
            }
        }
        Value::Seq(items) => {
            for (i, v) in items.iter().enumerate() {
                non_finite(v, &format!("{path}[{i}]"), src, file, out);
            }
        }
        Value::Num { value, .. } if !value.is_finite() => {
            // The text as written (the converted node's text may be Rust's `inf`), unless the node
            // is an alias (`*c`).
            let written = src.get(node.loc.start..node.loc.start + node.loc.len).map(str::trim);
            let text = written
                .filter(|t| !t.is_empty() && !t.starts_with('*'))
                .map_or_else(|| value.to_string(), str::to_string);
            let d = if value.is_nan() || text.contains(['i', 'I', 'n', 'N']) {
                Diagnostic::error(
                    file,
                    node.loc,
                    path,
                    format!("`{}` is not a finite number", crate::diag::shorten(&text)),
                )
                .with_help("NaN and infinity are not physical values")
            } else {
                let e = crate::rational::DecimalError::TooLarge;
                Diagnostic::error(file, node.loc, path, crate::expr::literal_message(&text, e))
                    .with_help(crate::expr::literal_help(e))
            };
            out.push(d);
        }
        _ => {}
    }
}

/// A YAML budget breach in words (serde-saphyr's own message is its `Debug` form, `budget
/// breached: Nodes { nodes: 50001 }`).
fn budget_message(breach: Option<&serde_saphyr::budget::BudgetBreach>, limits: &Limits) -> String {
    use serde_saphyr::budget::BudgetBreach as B;
    match breach {
        Some(B::Nodes { .. }) => format!(
            "the YAML has more than {} nodes (values, lists and mappings, aliases expanded; max_yaml_nodes)",
            limits.max_yaml_nodes
        ),
        Some(B::Events { .. }) => "the YAML is too large for a layout (too many parser events)".to_string(),
        Some(B::ScalarBytes { .. }) => {
            "the YAML is too large for a layout (its values are too long in total)".to_string()
        }
        _ => "the YAML is too large for a layout".to_string(),
    }
}

/// The refusal of a spec of `len` bytes, over `limits.max_spec_bytes`.
pub fn too_large(file: &str, loc: Loc, len: u64, limits: &Limits) -> Diagnostic {
    Diagnostic::error(
        file,
        loc,
        "",
        format!("the file is {len} bytes, over the limit of {} bytes (max_spec_bytes)", limits.max_spec_bytes),
    )
    .with_help("raise the limit with `--max-spec-bytes N` if the file is genuine")
    .of_kind(Kind::Limit)
}

/// Parses YAML source into a located tree, enforcing `limits`.
pub fn parse(src: &str, file: &str, limits: &Limits) -> Result<Node, SpecError> {
    let whole = Loc { line: 1, column: 1, start: 0, len: 0 };
    if src.len() > limits.max_spec_bytes {
        return Err(SpecError::single(too_large(file, whole, src.len() as u64, limits)));
    }
    // (Comments alone had been "found nothing (null)" at a line past the file's end: helper-69.)
    // (Lines end at `\n`, `\r\n` or a lone `\r`, which YAML reads as line breaks too: a file of
    // lone-CR lines that started with a comment had been taken for one comment: helper-70.)
    let only_comments = src.split(['\n', '\r']).all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'));
    if only_comments {
        let what = if src.trim().is_empty() { "the file is empty" } else { "the file holds only comments" };
        return Err(SpecError::single(
            Diagnostic::error(file, whole, "", format!("{what}: expected a YAML mapping describing a layout"))
                .with_help(
                    "start from gyrodyn's specs/single_gyro.yaml; every key is described in gyrodyn's docs/spec.md",
                ),
        ));
    }
    let depth = limits.max_yaml_depth.min(MAX_YAML_DEPTH_CEILING);
    let options = serde_saphyr::options! {
        budget: serde_saphyr::budget! {
            max_nodes: limits.max_yaml_nodes,
            max_depth: depth,
            // (The scanner counts flow levels only and runs ahead of the budget's count of all
            // levels, so in a flow list under a mapping it refuses the bracket after the first
            // one too deep.)
            flow_nesting_limit: depth,
            // The budgets below follow the node count, so that raising it is enough for a large
            // file: a node is at most two events (a collection's start and end), an anchor names
            // a node, and the scalars are no longer than the file (aliases replay at most as many
            // events as there are nodes, below).
            max_events: limits.max_yaml_nodes.saturating_mul(2).saturating_add(16).max(1_000_000),
            max_anchors: limits.max_yaml_nodes,
            max_recorded_anchor_events: limits.max_yaml_nodes.max(1_000_000),
            max_total_scalar_bytes: limits.max_spec_bytes.max(64 << 20),
            // serde-saphyr also refuses more than ten aliases per anchor (from 100 aliases on):
            // sixty gyroscopes sharing one `&cage` are a layout, not a bomb, and the replayed
            // events are bounded by the node count below.
            enforce_alias_anchor_ratio: false,
            max_aliases: limits.max_yaml_aliases,
            max_documents: 1,
        },
        alias_limits: serde_saphyr::alias_limits! {
            max_total_replayed_events: limits.max_yaml_nodes,
            max_replay_stack_depth: depth,
        },
        with_snippet: false,
        strict_booleans: true,
        // Non-finite numbers (`.nan`, `.inf`, `1e999`) come through, to be refused below with their
        // key path: serde-saphyr's own refusal named only the line (and printed a 200,000-digit
        // number whole).
        non_finite_float_policy: serde_saphyr::NonFiniteFloatPolicy::PassThrough,
    };
    match serde_saphyr::from_str_with_options::<Spanned<Raw>>(src, options) {
        Ok(raw) => {
            let root = convert(src, raw);
            let mut bad = Vec::new();
            non_finite(&root, "", src, file, &mut bad);
            if bad.is_empty() { Ok(root) } else { Err(SpecError { diagnostics: bad }) }
        }
        Err(e) => {
            let breach = match e.without_snippet() {
                serde_saphyr::Error::Budget { breach, .. } => Some(breach.clone()),
                _ => None,
            };
            let loc = e.location().map(|l| loc_of(&l)).unwrap_or(whole);
            let msg = e.to_string();
            let first = msg.lines().next().unwrap_or("invalid YAML").to_string();
            // serde-saphyr prefixes "error: line L column C: "; keep the reason.
            let reason = match first.find(": ") {
                Some(_) if first.starts_with("error: line") => {
                    first.splitn(3, ": ").nth(2).unwrap_or(&first).to_string()
                }
                _ => first.trim_start_matches("error: ").to_string(),
            };
            let limits_text = format!(
                "limits: {} nodes, nesting depth {}, {} aliases, one document",
                limits.max_yaml_nodes, depth, limits.max_yaml_aliases
            );
            let (reason, help, kind) = if reason.contains("Documents") {
                (
                    "the file holds more than one YAML document".to_string(),
                    Some("a spec is one document; remove the `---` separator".to_string()),
                    Kind::Input,
                )
            } else if reason.contains("Depth") || reason.contains("recursion limit exceeded") {
                // The YAML scanner stops flow nesting (`[[[...`) at `flow_nesting_limit`, before the
                // budget sees the events: the same limit to the reader.
                let raise = if depth < MAX_YAML_DEPTH_CEILING {
                    "raise it with `--max-yaml-depth N` if the file is genuine".to_string()
                } else {
                    format!("{MAX_YAML_DEPTH_CEILING} levels is the most the reader takes")
                };
                (
                    format!("the YAML is nested deeper than {depth} levels (max_yaml_depth)"),
                    Some(format!("a layout needs only a few levels; {limits_text}; {raise}")),
                    Kind::Limit,
                )
            } else if reason.contains("alias replay limit") || reason.contains("Aliases") || reason.contains("Anchors")
            {
                let (message, which) = if reason.contains("Aliases") {
                    (
                        format!("the YAML uses more than {} aliases (max_yaml_aliases)", limits.max_yaml_aliases),
                        "raise `--max-yaml-aliases N`",
                    )
                } else {
                    (
                        "alias expansion is too large (a \"billion laughs\" alias bomb?)".to_string(),
                        "raise `--max-yaml-nodes N` (expanded aliases count as nodes)",
                    )
                };
                (
                    message,
                    Some(format!(
                        "aliases are allowed but their expansion is bounded; {limits_text}; if the file is genuine, {which}"
                    )),
                    Kind::Limit,
                )
            } else if reason.contains("budget breached") {
                (
                    budget_message(breach.as_ref(), limits),
                    Some(format!(
                        "a layout needs a few hundred nodes; {limits_text}; raise it with `--max-yaml-nodes N` if the file is genuine"
                    )),
                    Kind::Limit,
                )
            } else if reason.contains("non-finite float") {
                let what = reason.split('`').nth(1).unwrap_or("the value").to_string();
                (
                    format!("`{what}` is not a finite number"),
                    Some("NaN and infinity are not physical values".to_string()),
                    Kind::Input,
                )
            } else if reason.contains("duplicate mapping key") {
                let key =
                    reason.split("duplicate mapping key: ").nth(1).and_then(|r| r.split(',').next()).unwrap_or("?");
                (
                    format!("the key `{key}` appears twice in the same mapping"),
                    Some("each key may appear only once in a mapping; remove or rename the repeated one".to_string()),
                    Kind::Input,
                )
            } else {
                (reason.split(" at line ").next().unwrap_or(&reason).to_string(), None, Kind::Input)
            };
            // The scanner reports a tab at the token before it (the value on the previous line):
            // point at the tab itself, and say what to do.
            // The first tab in a line's indentation, from the reported line on (a tab inside a
            // value is legal).
            let from = src.split_inclusive('\n').take(loc.line.saturating_sub(1) as usize).map(str::len).sum::<usize>();
            let indent_tab = src.get(from..).and_then(|rest| {
                let mut start = from;
                rest.split_inclusive('\n').find_map(|l| {
                    let k = l.find(|c: char| c != ' ' && c != '\t').unwrap_or(l.len());
                    let found = l[..k].find('\t').map(|j| start + j);
                    start += l.len();
                    found
                })
            });
            let (loc, help) = match indent_tab {
                Some(at) if reason.contains("tab") => {
                    let line_start = src[..at].rfind('\n').map_or(0, |i| i + 1);
                    let line = src[..at].matches('\n').count() as u32 + 1;
                    let column = src[line_start..at].chars().count() as u32 + 1;
                    let tab = Loc { line, column, start: at, len: 1 };
                    (tab, Some(help.unwrap_or_else(|| "YAML indents with spaces, never tabs".to_string())))
                }
                _ => (loc, help),
            };
            // A syntax error right after a line that left a `[` or `{` open is usually that
            // bracket's missing closer (the parser only notices on the next line).
            let help = match (help, kind) {
                (None, Kind::Input) => unclosed_flow_before(src, offset_of(src, loc.line, loc.column))
                    .filter(|open| open.line < loc.line)
                    .map(|open| {
                        let close = if open.bracket == '[' { ']' } else { '}' };
                        let text = src.lines().nth(open.line as usize - 1).unwrap_or("").trim();
                        let shown = if text.chars().count() <= 60 { format!(" (`{text}`)") } else { String::new() };
                        format!(
                            "the `{}` at line {}, column {}{shown} is not closed before line {}: is a `{close}` missing at the end of line {}?",
                            open.bracket, open.line, open.column, loc.line, open.line
                        )
                    }),
                (help, _) => help,
            };
            // A key indented off its siblings (one space too many or too few) reads as a bare
            // parser message at it or at the key after it: name the line (helper-74).
            let help = match help {
                None if reason.contains("mapping values are not allowed") || reason.contains("did not find expected key") => {
                    odd_indent(src, loc.line).map(|(indent, open)| {
                        let at: Vec<String> = open.iter().map(|(n, i)| format!("{i} (line {n})")).collect();
                        format!(
                            "line {} is indented {indent} space{}, but the keys open above it are at {}: the keys of one mapping line up at the same indentation",
                            loc.line,
                            if indent == 1 { "" } else { "s" },
                            at.join(", ")
                        )
                    })
                }
                help => help,
            };
            let mut d = Diagnostic::error(file, loc, "", format!("invalid YAML: {reason}")).of_kind(kind);
            d.span = Some((loc.start, 1));
            if let Some(h) = help {
                d = d.with_help(h);
            }
            Err(SpecError::single(d))
        }
    }
}

/// The byte offset of 1-based `line` and `column` (in characters) in `src`, clamped to its end (a
/// parser error's location need not carry a byte offset).
fn offset_of(src: &str, line: u32, column: u32) -> usize {
    let start: usize = src.split_inclusive('\n').take(line.saturating_sub(1) as usize).map(str::len).sum();
    let rest = src.get(start..).unwrap_or("");
    start + rest.char_indices().nth(column.saturating_sub(1) as usize).map_or(rest.len(), |(i, _)| i)
}

/// A flow bracket left open.
struct OpenBracket {
    line: u32,
    column: u32,
    bracket: char,
}

/// The innermost flow bracket (`[` or `{`) still open at byte `end` of `src`. Quoted scalars and
/// comments are skipped; outside brackets a `[` or `{` counts only where a value starts (after
/// `key: `, `- `, or at the start of a line), since inside a plain scalar (`note: a [b`) it is
/// just a character.
fn unclosed_flow_before(src: &str, end: usize) -> Option<OpenBracket> {
    let mut stack: Vec<OpenBracket> = Vec::new();
    let (mut single, mut double) = (false, false);
    let mut offset = 0;
    for (n, line) in src.split_inclusive('\n').enumerate() {
        if offset >= end {
            break;
        }
        // The last character that was not a space on this line, and whether a space followed it.
        let (mut prev, mut spaced): (Option<char>, bool) = (None, false);
        let mut chars = line.char_indices().peekable();
        let mut column = 0u32;
        while let Some((i, c)) = chars.next() {
            column += 1;
            if offset + i >= end {
                break;
            }
            if double {
                match c {
                    '\\' => {
                        chars.next();
                        column += 1;
                    }
                    '"' => double = false,
                    _ => {}
                }
                continue;
            }
            if single {
                if c == '\'' {
                    if chars.peek().is_some_and(|(_, d)| *d == '\'') {
                        chars.next();
                        column += 1;
                    } else {
                        single = false;
                    }
                }
                continue;
            }
            if c == '#' && (prev.is_none() || spaced) {
                break;
            }
            if c == ' ' || c == '\t' || c == '\n' || c == '\r' {
                spaced = true;
                continue;
            }
            let value_start = match prev {
                None => true,
                Some(':' | '-' | '?') => spaced,
                Some('[' | '{' | ',') => !stack.is_empty(),
                _ => false,
            };
            match c {
                '"' | '\'' if value_start => {
                    if c == '"' {
                        double = true;
                    } else {
                        single = true;
                    }
                }
                '[' | '{' if value_start || !stack.is_empty() => {
                    stack.push(OpenBracket { line: n as u32 + 1, column, bracket: c });
                }
                ']' | '}' if !stack.is_empty() => {
                    stack.pop();
                }
                _ => {}
            }
            prev = Some(c);
            spaced = false;
        }
        offset += line.len();
    }
    stack.pop()
}

/// Key line `line` (1-based) when its indentation lines up with no mapping open before it (the
/// chain of keys above it, each less indented than the one after it, unless the line before it
/// opens a block): its indentation, and the open keys' (line, indentation), nearest first. Blank
/// lines, comments and list items are passed over.
fn odd_indent(src: &str, line: u32) -> Option<(usize, Vec<(u32, usize)>)> {
    let keys: Vec<(u32, usize, bool)> = src
        .lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let body = l.trim_start_matches(' ');
            let key = !body.is_empty() && !body.starts_with('#') && !body.starts_with('-') && body.contains(':');
            key.then(|| (i as u32 + 1, l.len() - body.len(), body.trim_end().ends_with(':')))
        })
        .collect();
    let at = keys.iter().position(|(n, ..)| *n == line)?;
    let indent = keys[at].1;
    let (_, prev, opens) = *keys.get(at.checked_sub(1)?)?;
    if opens && indent > prev {
        return None;
    }
    // The open keys: walking up, each less indented than the last.
    let mut open: Vec<(u32, usize)> = Vec::new();
    for &(n, i, _) in keys[..at].iter().rev() {
        if open.last().is_none_or(|&(_, last)| i < last) {
            open.push((n, i));
        }
    }
    (!open.iter().any(|&(_, i)| i == indent)).then_some((indent, open))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `[` left open is named when the parser fails on the next line (it had reported only
    /// "illegal placement of ':' indicator" there); brackets in quotes, comments and plain
    /// scalars do not count.
    #[test]
    fn an_unclosed_bracket_is_named() {
        let src = "head:\n  note: 'a [b' # c [d\n  t: a [b\n  com: [x_H, y_H, z_H\n  inertia: [I_Hxx, I_Hyy, I_Hzz]\n";
        let e = parse(src, "t.yaml", &Limits::default()).unwrap_err();
        let d = e.errors().next().unwrap();
        assert_eq!(d.line, 5, "{d}");
        let help = d.help.as_deref().unwrap_or_default();
        assert!(
            help.contains("the `[` at line 4, column 8 (`com: [x_H, y_H, z_H`) is not closed before line 5"),
            "{help}"
        );
        let e = parse("a: {b: 1\nc: 2\n", "t.yaml", &Limits::default()).unwrap_err();
        let d = e.errors().next().unwrap();
        assert!(d.help.as_deref().is_some_and(|h| h.contains("the `{` at line 1")), "{d}");
        // Balanced brackets over several lines are fine, and another error gets no such hint.
        parse("a: [1,\n  2]\nb: {c: 1,\n  d: 2}\n", "t.yaml", &Limits::default()).unwrap();
        let e = parse("a: [1, 2]\n  b: 3\n", "t.yaml", &Limits::default()).unwrap_err();
        assert!(e.errors().all(|d| !d.help.as_deref().unwrap_or_default().contains("not closed")), "{e}");
    }

    /// Nesting beyond the limit is the limit's error at any depth: past some 256 flow levels the
    /// scanner's own ceiling had answered first, as invalid YAML ("recursion limit exceeded",
    /// exit 2) that named no limit.
    #[test]
    fn any_depth_beyond_the_limit_is_the_depth_limit() {
        for (n, open, close) in [(40, "[", "]"), (300, "[", "]"), (5000, "[", "]"), (300, "{a: ", "}")] {
            let src = format!("a: {}1{}\n", open.repeat(n), close.repeat(n));
            let e = parse(&src, "t.yaml", &Limits::default()).unwrap_err();
            let d = e.errors().next().unwrap();
            assert_eq!(d.kind, Kind::Limit, "{n}: {d}");
            assert!(d.message.contains("nested deeper than 32 levels (max_yaml_depth)"), "{n}: {}", d.message);
        }
    }

    /// A number reached through an alias keeps the decimal its anchor wrote (the spec reads
    /// numbers exactly from their text).
    #[test]
    fn aliased_numbers_keep_their_decimal() {
        let n = parse("a: &c [0, 0.1, 3]\nb: *c\n", "t.yaml", &Limits::default()).unwrap();
        let Value::Map(m) = &n.value else { panic!("not a map") };
        let Value::Seq(items) = &m[1].1.value else { panic!("not a list") };
        let texts: Vec<&str> = items
            .iter()
            .map(|i| match &i.value {
                Value::Num { text, .. } => text.as_str(),
                v => panic!("{v:?}"),
            })
            .collect();
        assert_eq!(texts, ["0", "0.1", "3"]);
    }

    /// A key indented off its siblings is named with the indentation of the keys open above it
    /// (the parser's message alone had not said so: helper-74), one space too far or not far
    /// enough, after a value or as a block's first key.
    #[test]
    fn a_key_indented_off_its_siblings_is_named() {
        for (src, help) in [
            (
                "p:\n  a: 1\n   b: 2\n",
                "line 3 is indented 3 spaces, but the keys open above it are at 2 (line 2), 0 (line 1)",
            ),
            (
                "p:\n   a: 1\n  b: 2\n",
                "line 3 is indented 2 spaces, but the keys open above it are at 3 (line 2), 0 (line 1)",
            ),
            (
                "p:\n a: 1\n  b: 2\n",
                "line 3 is indented 2 spaces, but the keys open above it are at 1 (line 2), 0 (line 1)",
            ),
        ] {
            let e = parse(src, "t.yaml", &Limits::default()).unwrap_err();
            assert!(e.render(src).contains(help), "{src:?}: {}", e.render(src));
        }
        // Valid nesting draws no such help, whatever else is wrong.
        let src = "p:\n  a:\n      b: 1\n  c: [1\n";
        let e = parse(src, "t.yaml", &Limits::default()).unwrap_err();
        assert!(!e.render(src).contains("is indented"), "{}", e.render(src));
    }

    #[test]
    fn a_tab_is_pointed_at_itself() {
        for (src, line) in [
            ("a:\n\tb: 1\n", 2),
            ("a:\n  b: 1\n\tc: 2\n", 3),
            ("a: \"x\ty\"\nb: 1\n\tc: 2\n", 3),
            ("a:\n  b: x\ty\n\tc: 2\n", 3),
        ] {
            let e = parse(src, "t.yaml", &Limits::default()).unwrap_err();
            let d = &e.diagnostics[0];
            assert_eq!((d.line, d.column), (line, 1), "{src:?}: {}", e.render(src));
            assert!(e.render(src).contains("YAML indents with spaces, never tabs"), "{}", e.render(src));
        }
    }

    #[test]
    fn keeps_locations_and_number_text() {
        let n = parse("a: 1.50\nb: [0.1, x_G]\n", "t.yaml", &Limits::default()).unwrap();
        let Value::Map(m) = &n.value else { panic!("not a map") };
        assert_eq!(m[0].0.name, "a");
        match &m[0].1.value {
            Value::Num { text, .. } => assert_eq!(text, "1.50"),
            v => panic!("{v:?}"),
        }
        assert_eq!((m[1].1.loc.line, m[1].1.loc.column), (2, 4));
    }

    #[test]
    fn refuses_alias_bombs_quickly() {
        let mut s = String::from("a: &a [x,x,x,x,x,x,x,x,x,x]\n");
        for (i, c) in "bcdefghij".chars().enumerate() {
            let prev = (b'a' + i as u8) as char;
            s += &format!(
                "{c}: &{c} [*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev}]\n"
            );
        }
        let t = std::time::Instant::now();
        let e = parse(&s, "bomb.yaml", &Limits::default()).unwrap_err();
        assert!(t.elapsed().as_secs_f64() < 2.0);
        assert!(e.to_string().contains("limit"), "{e}");
        assert_eq!(e.diagnostics[0].kind, Kind::Limit);
    }

    /// The node budget's refusal is in words, naming the limit (it had been serde-saphyr's Debug
    /// text, `budget breached: Nodes { nodes: 50001 }`).
    #[test]
    fn too_many_nodes_is_said_in_words() {
        let src: String = (0..30_000).map(|i| format!("p{i}: {i}\n")).collect();
        let e = parse(&src, "t.yaml", &Limits::default()).unwrap_err();
        let d = &e.diagnostics[0];
        assert_eq!(d.kind, Kind::Limit);
        assert!(
            d.message.contains("the YAML has more than 50000 nodes") && d.message.contains("max_yaml_nodes"),
            "{d}"
        );
        assert!(!d.message.contains('{') && !d.message.contains("budget breached"), "{d}");
        assert!(d.line > 1, "{d}");
    }

    /// Non-finite numbers are refused with their key paths, all of them; a long one in part (a
    /// 200,000-digit integer had been printed whole, and no key named).
    #[test]
    fn non_finite_numbers_are_named_by_key() {
        let big = format!("1{}", "0".repeat(5000));
        let src = format!("a: {{b: [1, .inf]}}\nc: .NaN\nd: {big}\ne: [-1e999]\n");
        let e = parse(&src, "t.yaml", &Limits::default()).unwrap_err();
        let got: Vec<(&str, u32, &str)> =
            e.diagnostics.iter().map(|d| (d.path.as_str(), d.line, d.message.as_str())).collect();
        let shown = format!("`{}...` (5001 digits) is too large for a 64-bit float (over 1.8e308)", &big[..60]);
        assert_eq!(
            got,
            [
                ("a.b[1]", 1, "`.inf` is not a finite number"),
                ("c", 2, "`.NaN` is not a finite number"),
                ("d", 3, shown.as_str()),
                ("e[0]", 4, "`-1e999` is too large for a 64-bit float (over 1.8e308)"),
            ]
        );
        assert!(e.diagnostics.iter().all(|d| d.kind == Kind::Input && d.help.is_some()), "{e}");
    }

    #[test]
    fn limits_and_syntax_errors_are_told_apart() {
        let deep = format!("a: {}{}\n", "[".repeat(40), "]".repeat(40));
        assert_eq!(parse(&deep, "deep.yaml", &Limits::default()).unwrap_err().diagnostics[0].kind, Kind::Limit);
        let big = Limits { max_spec_bytes: 4, ..Limits::default() };
        assert_eq!(parse("a: 1\n", "big.yaml", &big).unwrap_err().diagnostics[0].kind, Kind::Limit);
        let two = parse("a: 1\n---\nb: 2\n", "two.yaml", &Limits::default()).unwrap_err();
        assert_eq!(two.diagnostics[0].kind, Kind::Input, "{two}");
        let bad = parse("a: [1, 2\nb: 3\n", "bad.yaml", &Limits::default()).unwrap_err();
        assert_eq!(bad.diagnostics[0].kind, Kind::Input);
    }

    #[test]
    fn reports_syntax_errors_with_line() {
        let e = parse("a: [1, 2\nb: 3\n", "bad.yaml", &Limits::default()).unwrap_err();
        assert_eq!(e.diagnostics[0].line, 2);
        let e = parse("a: 1\na: 2\n", "dup.yaml", &Limits::default()).unwrap_err();
        assert!(e.to_string().contains("appears twice"), "{e}");
    }
}
