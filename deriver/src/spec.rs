//! Reading a YAML layout into a validated [`Model`].
//!
//! Every error names the file, line, column and key path, says what was
//! expected and what was found, and suggests a fix where one is obvious.
//! All problems found in one pass are reported together. The format is
//! documented key by key in `docs/spec.md`.

use crate::angle::{Angle, AngleAtom};
use crate::chains::DhRow;
use crate::diag::{Diagnostic, Kind, Loc, Severity, SpecError, shorten, show_number, suggest};
use crate::expr::{self, ExprError};
use crate::geom::{Mat3, Transform, Vec3, vzero};
use crate::model::*;
use crate::poly::{Poly, Var, VarKind};
use crate::rational::{DecimalError, Q};
use crate::units::{Dim, Unit, UnitSystem, beyond_full_turn, parse_unit};
use crate::yaml::{self, Key, Limits, Node, Value};
use std::collections::HashMap;
use std::fmt;

/// Reads a layout from YAML source. `file` is the name used in diagnostics.
pub fn parse_spec(src: &str, file: &str, limits: &Limits) -> Result<Model, SpecError> {
    let root = yaml::parse(src, file, limits)?;
    let mut cx = Cx::new(src, file, limits);
    let model = cx.read_root(&root);
    let mut diags = cx.diags;
    diags.sort_by_key(|d| (d.severity == Severity::Warning, d.line, d.column));
    match model {
        Some(mut m) if !diags.iter().any(|d| d.severity == Severity::Error) => {
            m.warnings = diags;
            Ok(m)
        }
        _ => {
            if !diags.iter().any(|d| d.severity == Severity::Error) {
                diags.insert(0, Diagnostic::error(file, root.loc, "", "the layout could not be read"));
            }
            Err(SpecError { diagnostics: diags })
        }
    }
}

/// Reads a layout from a file.
pub fn load_spec(path: &std::path::Path, limits: &Limits) -> Result<Model, SpecError> {
    let src = read_spec_text(path, limits)?;
    parse_spec(&src, &path.display().to_string(), limits)
}

/// A spec file's text: refused when unreadable, over `limits.max_spec_bytes`, or not UTF-8
/// (naming the first bad byte's line and column).
pub fn read_spec_text(path: &std::path::Path, limits: &Limits) -> Result<String, SpecError> {
    let file = path.display().to_string();
    let loc = Loc { line: 0, column: 0, start: 0, len: 0 };
    let unreadable = |e: std::io::Error| {
        SpecError::single(Diagnostic::error(&file, loc, "", format!("cannot read the spec: {e}")).of_kind(Kind::Io))
    };
    let meta = std::fs::metadata(path).map_err(unreadable)?;
    if meta.len() > limits.max_spec_bytes as u64 {
        return Err(SpecError::single(yaml::too_large(&file, loc, meta.len(), limits)));
    }
    // A device or a pipe has no length to check (`/dev/zero` had been read without end, a FIFO
    // waited forever): only a regular file is a spec, and the reading stops past the limit.
    if !meta.is_file() {
        return Err(SpecError::single(
            Diagnostic::error(
                &file,
                loc,
                "",
                if meta.is_dir() {
                    "the spec is a directory, not a YAML file".to_string()
                } else {
                    "the spec is not a regular file (a device, a pipe?)".to_string()
                },
            )
            .of_kind(Kind::Io),
        ));
    }
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(
            std::fs::File::open(path).map_err(unreadable)?,
            (limits.max_spec_bytes as u64).saturating_add(1),
        ),
        &mut bytes,
    )
    .map_err(unreadable)?;
    if bytes.len() > limits.max_spec_bytes {
        return Err(SpecError::single(yaml::too_large(&file, loc, bytes.len() as u64, limits)));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..good];
        let line = 1 + before.iter().filter(|&&b| b == b'\n').count() as u32;
        let column = 1 + (good - before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1)) as u32;
        let at = Loc { line, column, start: good, len: 1 };
        SpecError::single(
            Diagnostic::error(
                &file,
                at,
                "",
                format!("the spec is not valid UTF-8 text (invalid byte at offset {good})"),
            )
            .with_help("save the file as UTF-8"),
        )
    })
}

/// A plain-number wheel speed above this (rad/s, about 48,000 rpm) is warned about: likely rpm
/// typed as rad/s (the thesis's wheel turns at 11,400 rpm, 1194 rad/s).
const MAX_PLAUSIBLE_SPEED: f64 = 5000.0;

/// The dimensions of a joint's damping and stiffness coefficients (`N m s/rad`, `N s/m`, `N m/rad`,
/// `N/m`): in a mm-g file a plain number of them is a factor 1e-9 (or 1e-3) from those units.
const DAMPING_OR_STIFFNESS: [Dim; 4] = [Dim::ROT_DAMPING, Dim::LIN_DAMPING, Dim::ROT_STIFFNESS, Dim::LIN_STIFFNESS];

/// Names the expressions use themselves, and `_` (no identifier in the generated Rust).
const RESERVED: &[&str] = &["pi", "sin", "cos", "deg", "rad", "g0", "_"];

/// Keywords of Rust (the generated code uses names as identifiers) and of
/// Python (the JSON expressions use Python/SymPy syntax).
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self",
    "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "abstract",
    "become", "box", "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try",
    "union", "False", "None", "True", "and", "assert", "class", "def", "del", "elif", "except", "finally", "from",
    "global", "import", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "with",
];

/// Why a well-formed identifier cannot be used as a name, if it cannot.
fn name_problem(s: &str, what: &str) -> Option<(String, String)> {
    if RESERVED.contains(&s) {
        return Some((format!("`{s}` is reserved and cannot name {what}"), format!("rename it, e.g. `{s}_1`")));
    }
    if KEYWORDS.contains(&s) {
        return Some((
            format!("`{s}` is a keyword of Rust or Python and cannot name {what}"),
            format!("the generated code and the JSON output use names as identifiers; rename it, e.g. `{s}_1`"),
        ));
    }
    None
}

/// What a parameter was used as.
#[derive(Clone, Debug, PartialEq)]
enum UseKind {
    /// Appears linearly in a field of this dimension.
    Scalar(Dim),
    /// Appears inside a product, so the field says nothing about its unit.
    Nonlinear,
    /// Appears in an angle.
    Angle,
}

/// Maps a name in an angle expression to its angle atom (a coordinate or a constant angle).
type AtomResolver<'a> = dyn Fn(&str) -> Result<AngleAtom, String> + 'a;

struct ParamDecl {
    /// The value could not be read; the name stays declared so that uses do
    /// not cascade into "unknown name" errors.
    invalid: bool,
    name: String,
    loc: Loc,
    path: String,
    value: Option<Q>,
    unit: Option<(Unit, String)>,
    estimate: bool,
    note: Option<String>,
    uses: Vec<(UseKind, Loc, String)>,
}

/// A term of a scalar field that is a product of parameters (and prismatic coordinates, sines and
/// cosines): `m*r^2` in an inertia. Its factors' dimensions must multiply to the field's; a
/// parameter used only in such terms takes the dimension that makes one of them right (when that
/// is a named physical dimension: a length, a mass, ...).
struct ProductUse {
    factors: Vec<(Var, u16)>,
    dim: Dim,
    what: String,
    loc: Loc,
    path: String,
}

/// A dimension with wide exponents, for products whose powers would overflow [`Dim`]'s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct WideDim([i64; 3]);

impl WideDim {
    fn of(d: Dim) -> WideDim {
        WideDim([d.m as i64, d.l as i64, d.t as i64])
    }
    fn plus(self, o: WideDim) -> WideDim {
        WideDim([0, 1, 2].map(|k| self.0[k].saturating_add(o.0[k])))
    }
    fn minus(self, o: WideDim) -> WideDim {
        WideDim([0, 1, 2].map(|k| self.0[k].saturating_sub(o.0[k])))
    }
    fn times(self, e: i64) -> WideDim {
        WideDim(self.0.map(|x| x.saturating_mul(e)))
    }
    /// `self / e` when every exponent divides by `e`.
    fn divided(self, e: i64) -> Option<WideDim> {
        (e != 0 && self.0.iter().all(|x| x % e == 0)).then(|| WideDim(self.0.map(|x| x / e)))
    }
    /// As a [`Dim`], when its exponents fit.
    fn narrow(self) -> Option<Dim> {
        let [m, l, t] = self.0.map(|x| i8::try_from(x).ok());
        Some(Dim { m: m?, l: l?, t: t? })
    }
}

impl fmt::Display for WideDim {
    /// The SI unit, as [`Dim`]'s.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(d) = self.narrow() {
            return write!(f, "{d}");
        }
        let parts: Vec<String> = ["kg", "m", "s"]
            .iter()
            .zip(self.0)
            .filter(|(_, e)| *e != 0)
            .map(|(s, e)| if e == 1 { s.to_string() } else { format!("{s}^{e}") })
            .collect();
        write!(f, "{}", parts.join(" "))
    }
}

/// `a length`, `an acceleration`.
fn with_article(noun: &str) -> String {
    let vowel = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if vowel { "an" } else { "a" })
}

struct CoordDecl {
    name: String,
    kind: JointKind,
    loc: Loc,
    path: String,
}

/// Numeric checks that need parameter values: run after parameters resolve.
enum Check {
    /// A physical requirement, kept in the model for re-checking overrides.
    Physical(Constraint),
    /// A warning when |value| exceeds `max`, or is non-zero and below `min` (SI): probably the
    /// wrong units.
    Plausible {
        what: &'static str,
        polys: Vec<Poly>,
        min: f64,
        max: f64,
        unit: &'static str,
        /// Added to the help.
        hint: &'static str,
        /// Where each component is written (one per poly); the warning points at the worst.
        locs: Vec<Loc>,
        path: String,
    },
    /// A warning when a position that cannot sit at the neck pivot (the head's COM, a gimbal's
    /// mount) is nonzero but within [`NEAR_PIVOT_M`] of it: metres typed into a mm file (`com:
    /// [0, 0, 0.15]` is 0.15 mm there), which the per-component magnitude check passes.
    NearPivot { what: &'static str, polys: Vec<Poly>, loc: Loc, path: String },
    /// A warning when a body's radius of gyration `sqrt(max I / m)` is outside
    /// [`GYRATION_RANGE_M`]: a mass and an inertia in inconsistent units (a 4.5 g head in a gram
    /// file with its inertia in kg m^2), which the magnitude checks alone pass.
    /// A warning when a non-zero product of inertia is under [`SMALL_PRODUCT`] of its tensor's
    /// trace in a file whose units are not SI: a product typed in kg m^2 in a g mm^2 file, read
    /// 1e9 too small, which no magnitude check sees (the diagonal's slips the gyration check
    /// finds).
    SmallProducts {
        /// The diagonal.
        diag: Vec<Poly>,
        /// The products, and where each is written.
        products: Vec<(Poly, Loc)>,
        path: String,
    },
    Gyration {
        /// The body (`head`, `gyroscopes[0].cage`, ...).
        what: String,
        mass: Poly,
        inertia: Vec<Poly>,
        loc: Loc,
        path: String,
    },
}

/// The keys of an inertia tensor's mapping form: the diagonal, then the products.
const TENSOR_KEYS: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];

/// The mapping form of an inertia tensor as messages show it.
const TENSOR_MAPPING: &str = "`{xx: .., yy: .., zz: .., xy: .., xz: .., yz: ..}`";

/// The help for a wheel's inertia given as a tensor: a wheel is symmetric about its spin axis.
const WHEEL_INERTIA_HELP: &str = "a wheel's inertia is its principal moments, the spin axis one of them (`[I_Wxx, I_Wxx, I_Wzz]` for a spin about z)";

/// The fraction of its tensor's trace under which a non-zero product of inertia is warned about
/// in a non-SI file ([`Check::SmallProducts`]): a real product is a percent or more of the
/// moments, the same typed in kg m^2 in a g mm^2 file some 1e-11.
const SMALL_PRODUCT: f64 = 1e-8;

/// The smallest non-zero component of a position (COM, mount) not warned about, in m: half a
/// millimetre, below what a head-worn device is built to, above a length in metres typed into a
/// mm file (0.02 for 20 mm reads as 2e-5 m).
const MIN_LENGTH_M: f64 = 5e-4;

/// The distance (m) from the neck pivot within which a head's centre of mass or a gimbal's mount
/// is implausible, unless exactly at it (a warning).
pub const NEAR_PIVOT_M: f64 = 1e-3;

/// The radii of gyration (m) a part of a head-worn device can have: a wheel of a few millimetres
/// to a head (about 5 cm) with a margin of ten.
pub const GYRATION_RANGE_M: (f64, f64) = (1e-3, 0.5);

struct Cx<'a> {
    /// The spec's text, for locating a character inside a value ([`yaml::char_loc`]).
    src: &'a str,
    file: &'a str,
    limits: &'a Limits,
    diags: Vec<Diagnostic>,
    units: UnitSystem,
    params: Vec<ParamDecl>,
    param_index: HashMap<String, usize>,
    coords: Vec<CoordDecl>,
    coord_index: HashMap<String, usize>,
    checks: Vec<Check>,
    /// The non-linear terms of scalar fields, checked against their field's dimension once the
    /// parameters' dimensions are known ([`ProductUse`]).
    products: Vec<ProductUse>,
    /// `parameters:` was present but not a mapping: its names are unknown, so
    /// "unknown name" errors would only repeat that one error.
    parameters_unreadable: bool,
}

/// A mapping being read: checks for unknown keys up front.
struct MapView<'n> {
    node: &'n Node,
    entries: &'n [(Key, Node)],
    path: String,
    /// Allowed keys suggested for unknown ones (typos); a "missing key"
    /// error for one of these would only repeat the "did you mean".
    suggested: Vec<&'static str>,
}

impl<'n> MapView<'n> {
    fn get(&self, key: &str) -> Option<&'n Node> {
        self.entries.iter().find(|(k, _)| k.name == key).map(|(_, v)| v)
    }
    fn sub(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_string() } else { format!("{path}.{key}") }
}

/// Where `node`, at key path `path`, is declared: its key (`cage:`), or the node itself for a
/// list item.
fn key_source(node: &Node, path: &str) -> Source {
    Source { path: path.to_string(), loc: node.key_loc.unwrap_or(node.loc) }
}

fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

/// For a text such as `4500 g`, `20deg` or `-40 deg`: a number followed by a unit. Returns the
/// number's and the unit's text.
fn number_with_unit(s: &str) -> Option<(&str, &str)> {
    let s = s.trim();
    let end = s
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit() || c == '.' || ((c == '-' || c == '+') && (i == 0 || s[..i].ends_with(['e', 'E']))))
                && !((c == 'e' || c == 'E')
                    && s[i + 1..].starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '+'))
        })
        .map(|(i, _)| i)?;
    let (num, unit) = (s[..end].trim(), s[end..].trim());
    (num.parse::<f64>().is_ok() && !unit.is_empty() && parse_unit(unit).is_ok()).then_some((num, unit))
}

/// The help for a number written with a unit where a plain number belongs (`path` is where):
/// for a parameter or a speed, the `{value, unit}` form; for limits, the file's units; in an
/// expression, the file's units or a parameter with a unit.
fn unit_in_value_help(s: &str, path: &str, units: &UnitSystem) -> Option<String> {
    let (num, unit) = number_with_unit(s)?;
    let param = path.strip_prefix("parameters.").map(|p| p.strip_suffix(".value").unwrap_or(p));
    Some(match param {
        Some(name) if !name.contains(['.', '[']) => {
            format!("a unit goes in the mapping form: `{name}: {{value: {num}, unit: {unit}}}`")
        }
        _ if path.ends_with(".speed") => {
            format!("a unit goes in the mapping form: `speed: {{value: {num}, unit: {unit}}}`")
        }
        _ if path.contains(".limits") => {
            let (length, _, angle) = &units.names;
            if unit == angle || unit == length {
                format!("limits are plain numbers in the file's units ({angle}, {length}): write `{num}`")
            } else {
                format!(
                    "limits are plain numbers in the file's units: convert `{num} {unit}` to {angle} (angles) or {length} (lengths), or change `units`"
                )
            }
        }
        _ => format!(
            "plain numbers here are in the file's units (see `units`); or name a parameter `x: {{value: {num}, unit: {unit}}}` and use `x`"
        ),
    })
}

/// The unit to show in an example value of dimension `dim`, in a file whose plain numbers are not
/// SI (there a plain number is in the file's units, rarely what a damping or a stiffness is quoted
/// in): the SI unit as a reader writes it (`N m s/rad`, `kg m^2`), when it reads back as a unit of
/// that dimension. `None` in an SI file and for a dimensionless value.
fn example_unit(units: &UnitSystem, dim: Dim) -> Option<String> {
    if units.is_si() || dim == Dim::NONE {
        return None;
    }
    let u = dim.readable_unit();
    parse_unit(&u).is_ok_and(|p| p.dim == dim).then_some(u)
}

/// Whether `s` is a name a spec may give: a letter or `_`, then letters, digits and `_`.
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

impl<'a> Cx<'a> {
    fn new(src: &'a str, file: &'a str, limits: &'a Limits) -> Self {
        Cx {
            src,
            file,
            limits,
            diags: Vec::new(),
            units: UnitSystem::default(),
            params: Vec::new(),
            param_index: HashMap::new(),
            coords: Vec::new(),
            coord_index: HashMap::new(),
            checks: Vec::new(),
            products: Vec::new(),
            parameters_unreadable: false,
        }
    }

    fn error_count(&self) -> usize {
        self.diags.iter().filter(|d| d.severity == Severity::Error).count()
    }

    fn err(&mut self, loc: Loc, path: &str, msg: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::error(self.file, loc, path, msg));
        self.diags.last_mut().expect("just pushed")
    }

    fn warn(&mut self, loc: Loc, path: &str, msg: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::warning(self.file, loc, path, msg));
        self.diags.last_mut().expect("just pushed")
    }

    /// Views `node` as a mapping with the allowed keys; reports unknown keys.
    fn map<'n>(&mut self, node: &'n Node, path: &str, what: &str, allowed: &[&'static str]) -> Option<MapView<'n>> {
        let Value::Map(entries) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected {what} (a mapping with keys {}), found {found}", list(allowed)));
            return None;
        };
        let mut suggested = Vec::new();
        for (k, _) in entries {
            if !allowed.contains(&k.name.as_str()) {
                let p = join(path, &k.name);
                let msg = format!("unknown key `{}` in {what}", k.name);
                let hint = match suggest(&k.name, allowed.iter().copied()) {
                    Some(s) => {
                        if !entries.iter().any(|(other, _)| other.name == s) {
                            suggested.push(s);
                        }
                        format!("did you mean `{s}`? allowed keys: {}", list(allowed))
                    }
                    None => format!("allowed keys: {}", list(allowed)),
                };
                self.err(k.loc, &p, msg).help = Some(hint);
            }
        }
        Some(MapView { node, entries, path: path.to_string(), suggested })
    }

    fn required<'n>(&mut self, m: &MapView<'n>, key: &str, what: &str) -> Option<&'n Node> {
        let v = m.get(key);
        if v.is_none() && !m.suggested.contains(&key) {
            let at = if m.path.is_empty() { "the document".to_string() } else { format!("`{}`", m.path) };
            let loc = m.node.key_loc.unwrap_or(m.node.loc);
            self.err(loc, &m.path, format!("missing key `{key}` ({what}) in {at}"));
        }
        v
    }

    fn string(&mut self, node: &Node, path: &str, what: &str) -> Option<String> {
        match &node.value {
            Value::Str(s) => Some(s.clone()),
            Value::Num { text, .. } => Some(text.clone()),
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected {what} (text), found {found}"));
                None
            }
        }
    }

    fn name(&mut self, node: &Node, path: &str, what: &str) -> Option<String> {
        let s = self.string(node, path, what)?;
        if !is_identifier(&s) {
            self.err(node.loc, path, format!("`{s}` is not a valid name for {what}")).help = Some(
                "names start with a letter or `_` and contain only letters, digits and `_` (e.g. `alpha_1`)".into(),
            );
            return None;
        }
        if let Some((msg, help)) = name_problem(&s, what) {
            self.err(node.loc, path, msg).help = Some(help);
            return None;
        }
        Some(s)
    }

    fn bool(&mut self, node: &Node, path: &str) -> Option<bool> {
        match &node.value {
            Value::Bool(b) => Some(*b),
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected `true` or `false`, found {found}"));
                None
            }
        }
    }

    /// `q`, unless it is a non-zero number too small for an `f64` (`1e-400` would be evaluated
    /// as 0, and `1e-310` loses digits): that is an error naming the text.
    fn refuse_underflow(&mut self, q: Option<Q>, text: &str, loc: Loc, path: &str) -> Option<Q> {
        let q = q?;
        if q.underflows_f64() {
            self.underflow_error(format!("`{text}` is"), loc, path);
            return None;
        }
        Some(q)
    }

    /// Whether the file's `units` could not be read: plausibility warnings would then judge its
    /// numbers in the wrong units, so they are left out.
    fn units_failed(&self) -> bool {
        self.diags.iter().any(|d| d.severity == Severity::Error && d.path.starts_with("units"))
    }

    /// The error for a number too small for an `f64`; `what` says which ("`1e-400` is").
    fn underflow_error(&mut self, what: String, loc: Loc, path: &str) {
        self.err(loc, path, format!("{what} too small for a 64-bit float (under 2.2e-308)")).help =
            Some("check the exponent and the unit; if the quantity is negligible write 0".into());
    }

    /// The error for a number `text` written with more significant digits than
    /// [`MAX_DIGITS`](crate::rational::MAX_DIGITS), or too large for an `f64`: true when there
    /// was one (the number is then not read at all, not even as its double).
    fn refuse_literal(&mut self, text: &str, loc: Loc, path: &str) -> bool {
        match Q::parse_decimal_checked(text) {
            Err(e @ (DecimalError::TooManyDigits { .. } | DecimalError::TooLarge)) => {
                self.err(loc, path, expr::literal_message(text, e)).help = Some(expr::literal_help(e));
                true
            }
            _ => false,
        }
    }

    /// An exact number as written, before any unit conversion: a YAML number or a constant
    /// expression such as `"-1/2"` (no names).
    fn number(&mut self, node: &Node, path: &str, what: &str) -> Option<Q> {
        match &node.value {
            Value::Num { text, value } => {
                if Q::parse_decimal_checked(text) == Err(DecimalError::TooSmall) {
                    self.underflow_error(format!("`{}` is", shorten(text)), node.loc, path);
                    return None;
                }
                // (Not the double's exact value instead: that is not the number written.)
                if self.refuse_literal(text, node.loc, path) {
                    return None;
                }
                let q = Q::parse_decimal(text).or_else(|| Q::from_f64_exact(*value));
                if q.is_none() {
                    self.err(node.loc, path, format!("{what} must be a finite number, found `{text}`"));
                }
                self.refuse_underflow(q, text, node.loc, path)
            }
            Value::Str(s) if expr::tiny_literal(s).is_some() => {
                self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                None
            }
            Value::Str(s) if expr::bad_literal(s).is_some() => {
                let (lit, e) = expr::bad_literal(s)?;
                self.err(node.loc, path, expr::literal_message(&lit, e)).help = Some(expr::literal_help(e));
                None
            }
            Value::Str(s) => match expr::parse_limited(s, self.limits.max_expression_chars)
                .ok()
                .and_then(|e| e.to_poly(&|_| Err(String::new())).ok())
                .and_then(|p| p.as_constant())
            {
                Some(q) => self.refuse_underflow(Some(q), s, node.loc, path),
                None => {
                    self.err(node.loc, path, format!("expected {what} (a number), found the text `{}`", shorten(s)))
                        .help = unit_in_value_help(s, path, &self.units);
                    None
                }
            },
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected {what} (a number), found {found}"));
                None
            }
        }
    }

    // ----- expressions -----

    fn expr_of(&mut self, node: &Node, path: &str, what: &str) -> Option<ExprSrc> {
        match &node.value {
            Value::Num { text, .. } if Q::parse_decimal_checked(text) == Err(DecimalError::TooSmall) => {
                self.underflow_error(format!("`{}` is", shorten(text)), node.loc, path);
                None
            }
            Value::Num { text, .. } if self.refuse_literal(text, node.loc, path) => None,
            Value::Num { text, value } => match Q::parse_decimal(text).or_else(|| Q::from_f64_exact(*value)) {
                Some(q) => {
                    let q = self.refuse_underflow(Some(q), text, node.loc, path)?;
                    Some(ExprSrc { expr: expr::Expr::Num(q, None), loc: node.loc })
                }
                None => {
                    self.err(node.loc, path, format!("{what} must be a finite number, found `{text}`")).help =
                        Some("NaN and infinity are not physical values".into());
                    None
                }
            },
            Value::Str(s) => match expr::parse_limited(s, self.limits.max_expression_chars) {
                Ok(e) if e.has_underflowing_number() => {
                    self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                    None
                }
                Err(_) if expr::tiny_literal(s).is_some() => {
                    self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                    None
                }
                Ok(e) => Some(ExprSrc { expr: e, loc: node.loc }),
                Err(e) => {
                    // At the character at fault where the source shows it (the whole value where
                    // it cannot: a value continued over lines, an alias).
                    let loc = yaml::char_loc(self.src, node, e.offset).unwrap_or(node.loc);
                    let max_chars = expr::char_limit(self.limits.max_expression_chars);
                    let too_long = s.chars().count() > max_chars;
                    let help = if too_long && max_chars == expr::MAX_EXPR_CHARS_CEILING {
                        Some(format!(
                            "give part of it a parameter of its own ({} characters is the most an expression may have)",
                            expr::MAX_EXPR_CHARS_CEILING
                        ))
                    } else if too_long {
                        Some("give part of it a parameter of its own, or raise the limit with `--max-expression-chars N` if the expression is genuine".to_string())
                    } else {
                        unit_in_value_help(s, path, &self.units).or_else(|| e.literal.map(expr::literal_help))
                    };
                    // The source line is shown below the message: a long expression once is enough,
                    // and a refused number is named by the message already.
                    let msg = if e.literal.is_some() {
                        format!("in {what}: {}", e.message)
                    } else {
                        format!("cannot read {what} `{}`: {}", shorten(s), e.message)
                    };
                    let d = self.err(loc, path, msg);
                    d.kind = e.kind();
                    d.help = help;
                    None
                }
            },
            v => {
                let found = v.describe();
                self.err(
                    node.loc,
                    path,
                    format!("expected {what} (a number, a parameter name or an expression), found {found}"),
                );
                None
            }
        }
    }

    /// The help for an unknown `name`: the closest declared name, else how to declare it (an
    /// angle with an explicit unit, so that the example means the same in every file).
    /// `dim` is the field's dimension: in a file whose numbers are not SI the example gives the
    /// value a unit (`b_phi: {value: 0.1, unit: N m s/rad}`), since a plain `0.1` there is in the
    /// file's units (1e-10 N m s/rad in a mm-g file).
    fn lookup_hint(&self, name: &str, coords_ok: bool, angle: bool, dim: Dim) -> String {
        // `phi_dot`: a coordinate's rate, which no constant field can use (and no parameter may be
        // named so).
        let stem = name.strip_suffix("_ddot").or_else(|| name.strip_suffix("_dot"));
        if let Some(c) = stem.filter(|c| self.coord_index.contains_key(*c)) {
            return format!(
                "`{name}` is a rate of coordinate `{c}`: the spec's fields are constants (the equations bring the rates in)"
            );
        }
        let mut cands: Vec<&str> = self.params.iter().map(|p| p.name.as_str()).collect();
        if coords_ok {
            cands.extend(self.coords.iter().map(|c| c.name.as_str()));
        }
        let declare = if coords_ok {
            "declare it under `parameters` (or as a coordinate)".to_string()
        } else if angle {
            format!("declare it under `parameters`, e.g. `{name}: {{value: 20, unit: deg}}`")
        } else {
            match example_unit(&self.units, dim) {
                Some(u) => {
                    format!("declare it under `parameters` with its unit, e.g. `{name}: {{value: 0.1, unit: {u}}}`")
                }
                None => format!("declare it under `parameters`, e.g. `{name}: 0.1`"),
            }
        };
        // A near name may be another body's quantity (a deleted `I_Wzz` is one letter from the
        // head's `I_Hzz`), so the way to declare it comes with the suggestion (helper-74).
        match suggest(name, cands.iter().copied()) {
            Some(s) => format!("did you mean `{s}`? or, if `{name}` is meant, {declare}"),
            None => declare,
        }
    }

    /// A scalar value of dimension `dim`. `coords` allows prismatic
    /// coordinates (for DH `d`).
    fn scalar(&mut self, node: &Node, path: &str, what: &str, dim: Dim, coords: bool) -> Option<Poly> {
        let src = self.expr_of(node, path, what)?;
        let mut failures = Vec::new();
        let poly = {
            let params = &self.param_index;
            let cidx = &self.coord_index;
            let cdecl = &self.coords;
            let resolve = |n: &str| -> Result<Poly, String> {
                if let Some(&i) = params.get(n) {
                    return Ok(Poly::var(Var::param(i)));
                }
                if let Some(&i) = cidx.get(n) {
                    if coords && cdecl[i].kind == JointKind::Prismatic {
                        return Ok(Poly::var(Var::pos(i)));
                    }
                    if coords {
                        return Err(format!(
                            "`{n}` is a revolute coordinate, not a length: it goes in `theta`, or declare it `type: prismatic` for a sliding joint"
                        ));
                    }
                    return Err(format!("coordinate `{n}` cannot appear in {what}"));
                }
                Err(format!("unknown name `{n}`"))
            };
            match src.expr.to_poly(&resolve) {
                Ok(p) => Some(p),
                Err(m) => {
                    failures.push(m);
                    None
                }
            }
        };
        let Some(mut poly) = poly else {
            let e = failures.pop().unwrap_or_else(|| ExprError::input(0, ""));
            let m = &e.message;
            let name = m.strip_prefix("unknown name `").and_then(|r| r.strip_suffix('`')).map(str::to_string);
            if name.is_some() && self.parameters_unreadable {
                return None;
            }
            let hint = name.map(|n| self.lookup_hint(&n, coords, false, dim));
            let d = self.err(src.loc, path, format!("in {what}: {m}"));
            d.help = hint;
            d.kind = e.kind();
            return None;
        };
        // A number the expansion multiplies by a name has no known unit: a non-SI file cannot
        // convert it (in `k*(l + 10)` the 10 would become a multiple of `k`).
        if !self.units.is_si()
            && let Some(n) = src.expr.number_in_product()
        {
            let (l, mass, _) = self.units.names.clone();
            self.err(
                src.loc,
                path,
                format!(
                    "in {what}: the plain number `{n}` is added inside a product or a power, where this file's units ({mass}, {l}) cannot be applied to it: it is not known what it measures"
                ),
            )
            .help = Some(format!(
                "name it as a parameter with its unit, e.g. `c0: {{value: {n}, unit: {l}}}` (or the unit it has), and write `c0` in its place"
            ));
            return None;
        }
        // Plain numbers are in file units of the field's dimension.
        let c0 = poly.coeff(&crate::poly::Mono::one());
        if !c0.is_zero() {
            let f = self.units.factor(dim);
            poly = &(&poly - &Poly::constant(c0.clone())) + &Poly::constant(&c0 * &f);
        }
        // Record each parameter's use: a term `k * p` says `p` has this dimension.
        for (m, _) in poly.terms() {
            if let [(v, 1)] = m.factors() {
                if v.kind() == VarKind::Param {
                    self.params[v.index()].uses.push((UseKind::Scalar(dim), src.loc, path.to_string()));
                }
            } else {
                for (v, _) in m.factors() {
                    if v.kind() == VarKind::Param {
                        let p = &mut self.params[v.index()];
                        if !p.uses.iter().any(|u| u.2 == path) {
                            p.uses.push((UseKind::Nonlinear, src.loc, path.to_string()));
                        }
                    }
                }
                // (A term with a coordinate is the DH `d` check's to refuse.)
                let coordinate = m.factors().iter().any(|(v, _)| v.kind() == VarKind::Pos);
                if !coordinate && m.factors().iter().any(|(v, _)| v.kind() == VarKind::Param) {
                    self.products.push(ProductUse {
                        factors: m.factors().to_vec(),
                        dim,
                        what: what.to_string(),
                        loc: src.loc,
                        path: path.to_string(),
                    });
                }
            }
        }
        Some(poly)
    }

    /// An exact angle; `coords` allows revolute coordinates.
    fn angle(&mut self, node: &Node, path: &str, what: &str, coords: bool) -> Option<Angle> {
        self.angle_expr(node, path, what, coords, &|e, resolve, degrees| e.to_angle(resolve, degrees))
    }

    /// An angle that enters linearly, as itself in radians (a spring's rest angle): a parameter
    /// variable (an angle parameter's value is in radians) plus an exact number of radians.
    fn angle_value(&mut self, node: &Node, path: &str, what: &str) -> Option<Poly> {
        self.angle_expr(node, path, what, false, &|e, resolve, degrees| e.to_angle_value(resolve, degrees))
    }

    /// Reads an angle expression with `eval` (exact sine and cosine, or the angle's value):
    /// names resolve to revolute coordinates (when `coords`) or constant-angle parameters, whose
    /// use as an angle is recorded.
    fn angle_expr<T>(
        &mut self,
        node: &Node,
        path: &str,
        what: &str,
        coords: bool,
        eval: &dyn Fn(&expr::Expr, &AtomResolver, bool) -> Result<T, String>,
    ) -> Option<T> {
        let src = match &node.value {
            Value::Num { .. } | Value::Str(_) => self.expr_of(node, path, what)?,
            v => {
                let found = v.describe();
                self.err(
                    node.loc,
                    path,
                    format!(
                        "expected {what} (an angle such as `90`, `pi/2`, `-90deg` or a parameter name), found {found}"
                    ),
                );
                return None;
            }
        };
        let names = src.expr.names();
        let degrees = self.units.degrees;
        let res = {
            let params = &self.param_index;
            let cidx = &self.coord_index;
            let cdecl = &self.coords;
            let resolve = |n: &str| -> Result<AngleAtom, String> {
                if let Some(&i) = cidx.get(n) {
                    if coords && cdecl[i].kind == JointKind::Revolute {
                        return Ok(AngleAtom::Coord(i));
                    }
                    return Err(format!("coordinate `{n}` cannot appear in {what}"));
                }
                if let Some(&i) = params.get(n) {
                    return Ok(AngleAtom::Const(i));
                }
                Err(format!("unknown name `{n}`"))
            };
            eval(&src.expr, &resolve, degrees)
        };
        match res {
            Ok(a) => {
                for n in names {
                    if let Some(&i) = self.param_index.get(&n) {
                        self.params[i].uses.push((UseKind::Angle, src.loc, path.to_string()));
                    }
                }
                Some(a)
            }
            Err(m) => {
                let name = m.strip_prefix("unknown name `").and_then(|r| r.strip_suffix('`')).map(str::to_string);
                if name.is_some() && self.parameters_unreadable {
                    return None;
                }
                let hint = name.map(|n| self.lookup_hint(&n, coords, true, Dim::NONE));
                self.err(src.loc, path, format!("in {what}: {m}")).help = hint;
                None
            }
        }
    }

    fn vec3(&mut self, node: &Node, path: &str, what: &'static str, dim: Dim) -> Option<Vec3> {
        // (`what` may show its own components, `[Ixx, Iyy, Izz]`: not `[x, y, z]` again.)
        let shape = if what.contains('[') { "" } else { " [x, y, z]" };
        let inertia = dim == Dim::INERTIA;
        // Six or nine values are a tensor written flat, whose order is not certain: the rows or
        // the mapping form say which entry is which (a wheel takes principal moments only).
        let tensor_help = || {
            if path.contains("wheel") {
                WHEEL_INERTIA_HELP.to_string()
            } else {
                format!(
                    "for an inertia tensor with products of inertia (a CAD export), write its rows `[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]` or a mapping {TENSOR_MAPPING} (docs/spec.md, Inertia)"
                )
            }
        };
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected {what} as a list of 3 values{shape}, found {found}"));
            return None;
        };
        if items.len() != 3 || (inertia && items.iter().any(|i| matches!(i.value, Value::Seq(_)))) {
            let found = if items.len() == 3 { "a list of rows".to_string() } else { format!("{} values", items.len()) };
            let d = self.err(node.loc, path, format!("expected {what} as a list of 3 values{shape}, found {found}"));
            if inertia && (matches!(items.len(), 3 | 6 | 9) || items.iter().any(|i| matches!(i.value, Value::Seq(_)))) {
                d.help = Some(tensor_help());
            }
            return None;
        }
        let xs: Vec<Option<Poly>> =
            items.iter().enumerate().map(|(i, n)| self.scalar(n, &index(path, i), what, dim, false)).collect();
        let [Some(x), Some(y), Some(z)] = <[Option<Poly>; 3]>::try_from(xs).ok()? else {
            return None;
        };
        let polys = vec![x.clone(), y.clone(), z.clone()];
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Finite { what, polys: polys.clone() },
            loc: node.loc,
            path: path.to_string(),
        }));
        if dim == Dim::LENGTH {
            // A non-zero component under half a millimetre: a length in metres in a mm file (one
            // component, `x_T: 0.02`, had passed silently: helper-74).
            self.checks.push(Check::Plausible {
                what,
                polys,
                min: MIN_LENGTH_M,
                max: 2.0,
                unit: "m",
                hint: "",
                locs: component_locs(node),
                path: path.to_string(),
            });
        }
        Some([x, y, z])
    }

    /// Adds the [`Check::NearPivot`] warning for position `v`.
    fn near_pivot(&mut self, what: &'static str, v: &Vec3, loc: Loc, path: &str) {
        self.checks.push(Check::NearPivot { what, polys: v.to_vec(), loc, path: path.to_string() });
    }

    /// An exact unit axis: `x`, `-y`, `+z`, or `[a, b, c]` with rational length.
    fn axis(&mut self, node: &Node, path: &str, what: &str) -> Option<[Q; 3]> {
        let help = if path == "gravity.direction" {
            // A named angle goes in `gravity.rotation`; and exact directions are dense: every angle
            // has one arbitrarily close (the rational parametrisation of the circle).
            "write `-z` (down), another signed axis, or a vector with a rational length such as [0, 0.6, -0.8]; or, for any angle, keep `-z` and turn it with `gravity.rotation: [{axis: y, angle: recline}]` (`recline` a parameter: gravity along [-sin(recline), 0, -cos(recline)]); an exact direction also lies as close as you like to any angle a: [2t/(1+t^2), 0, -(1-t^2)/(1+t^2)] for a fraction t near tan(a/2), e.g. t = 1/5 gives [5/13, 0, -12/13] (22.6 degrees from down)"
        } else if path.starts_with("gravity.") {
            "write `x`, `y`, `z` (optionally signed, e.g. `-y`) or a vector with a rational length such as [0, 0.6, 0.8]; for other axes chain rotations about x, y and z by named angles"
        } else {
            "write `x`, `y`, `z` (optionally signed, e.g. `-y`) or a vector with a rational length such as [0, 0.6, 0.8]; for other directions rotate the mount with `mount.rotation` by a named angle"
        };
        match &node.value {
            Value::Str(s) => {
                let t = s.trim();
                let (sign, rest) = match t.strip_prefix('-') {
                    Some(r) => (-1, r),
                    None => (1, t.strip_prefix('+').unwrap_or(t)),
                };
                let i = match rest {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    _ => {
                        self.err(node.loc, path, format!("`{s}` is not an axis for {what}")).help = Some(help.into());
                        return None;
                    }
                };
                let mut u = [Q::ZERO, Q::ZERO, Q::ZERO];
                u[i] = Q::int(sign);
                Some(u)
            }
            Value::Seq(items) if items.len() == 3 => {
                let mut v = Vec::new();
                for (i, n) in items.iter().enumerate() {
                    v.push(self.number(n, &index(path, i), "an axis component")?);
                }
                let n2 = &(&(&v[0] * &v[0]) + &(&v[1] * &v[1])) + &(&v[2] * &v[2]);
                if n2.is_zero() {
                    self.err(node.loc, path, format!("{what} is the zero vector, which has no direction")).help =
                        Some(help.into());
                    return None;
                }
                let Some(len) = rational_sqrt(&n2) else {
                    self.err(
                        node.loc,
                        path,
                        format!(
                            "{what} [{}, {}, {}] has an irrational length (sqrt({})), so its unit vector is not exact",
                            v[0].short_string(),
                            v[1].short_string(),
                            v[2].short_string(),
                            n2.short_string()
                        ),
                    )
                    .help = Some(help.into());
                    return None;
                };
                let inv = len.recip()?;
                Some([&v[0] * &inv, &v[1] * &inv, &v[2] * &inv])
            }
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected {what} (an axis), found {found}")).help = Some(help.into());
                None
            }
        }
    }

    /// A rotation: `[]`, a list of `{axis, angle}` steps (intrinsic, applied
    /// in order), or a 3x3 matrix of exact numbers.
    fn rotation(&mut self, node: &Node, path: &str, what: &str) -> Option<Mat3> {
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected {what} as a list of rotations [{{axis: z, angle: 90}}, ...] or a 3x3 matrix, found {found}"));
            return None;
        };
        if items.is_empty() {
            return Some(Mat3::identity());
        }
        if items.iter().all(|n| matches!(n.value, Value::Seq(_))) {
            if items.len() != 3 {
                self.err(node.loc, path, format!("a rotation matrix for {what} needs 3 rows, found {}", items.len()));
                return None;
            }
            let mut rows = Vec::new();
            for (i, r) in items.iter().enumerate() {
                let p = index(path, i);
                let Value::Seq(cells) = &r.value else {
                    return None;
                };
                if cells.len() != 3 {
                    self.err(r.loc, &p, format!("a rotation matrix row needs 3 numbers, found {}", cells.len()));
                    return None;
                }
                let mut row = Vec::new();
                for (j, c) in cells.iter().enumerate() {
                    row.push(Poly::constant(self.number(c, &index(&p, j), "a rotation matrix entry")?));
                }
                rows.push(row);
            }
            let m = Mat3::from_fn(|i, j| rows[i][j].clone());
            if !m.is_rotation() {
                let det = m.det().as_constant().unwrap_or(Q::ZERO);
                let orth = m.transpose().mul(&m) == Mat3::identity();
                let steps = "or write the rotation as steps: [{axis: x, angle: tilt}] with `tilt` under `parameters`";
                let (msg, help) = if orth && det.is_negative() {
                    (
                        format!("the matrix for {what} is a reflection (determinant -1), not a rotation"),
                        format!(
                            "a reflection makes a right-handed frame left-handed: one axis has the wrong sign; negate the entries of the axis whose direction was guessed (negating any one row or column makes the determinant +1), {steps}"
                        ),
                    )
                } else {
                    (
                        format!(
                            "the matrix for {what} is not exactly orthonormal (R^T R must equal I with determinant 1; determinant here is {})",
                            det.to_f64()
                        ),
                        format!("use exact entries (0, 1, -1, 0.6, 0.8, ...) {steps}"),
                    )
                };
                self.err(node.loc, path, msg).help = Some(help);
                return None;
            }
            return Some(m);
        }
        let mut r = Mat3::identity();
        for (i, step) in items.iter().enumerate() {
            let p = index(path, i);
            let m = self.map(step, &p, "a rotation step", &["axis", "angle"])?;
            let (Some(a), Some(t)) =
                (self.required(&m, "axis", "the rotation axis"), self.required(&m, "angle", "the rotation angle"))
            else {
                return None;
            };
            let u = self.axis(a, &m.sub("axis"), "the rotation axis");
            let ang = self.angle(t, &m.sub("angle"), "the rotation angle", false);
            let (Some(u), Some(ang)) = (u, ang) else {
                return None;
            };
            r = r.mul(&Mat3::rot_about(&u, &ang));
        }
        Some(r)
    }

    // ----- document -----

    fn read_root(&mut self, root: &Node) -> Option<Model> {
        const TOP: &[&str] = &[
            "name",
            "description",
            "notes",
            "units",
            "gravity",
            "parameters",
            "head",
            "gyroscopes",
            "coordinates",
            "bodies",
        ];
        let m = self.map(root, "", "a layout", TOP)?;
        let name = match m.get("name") {
            Some(n) => self.string(n, "name", "the layout name").unwrap_or_default(),
            None => std::path::Path::new(self.file)
                .file_stem()
                .map_or("layout".into(), |s| s.to_string_lossy().into_owned()),
        };
        // The name heads every output on one line (a `#` comment, a doc line): no line breaks.
        if let Some(n) = m.get("name")
            && name.chars().any(char::is_control)
        {
            self.err(n.loc, "name", "the layout name has a line break or another control character").help =
                Some("a name is one line; a longer text belongs in `description`".into());
        }
        let description = m.get("description").and_then(|n| self.string(n, "description", "a description"));
        if let Some(n) = m.get("notes")
            && !matches!(n.value, Value::Str(_) | Value::Seq(_) | Value::Map(_))
        {
            let found = n.value.describe();
            self.err(n.loc, "notes", format!("expected free text, found {found}"));
        }
        if let Some(u) = m.get("units") {
            self.read_units(u);
        }
        if let Some(p) = m.get("parameters") {
            self.read_parameters(p);
        }
        let high = m.get("head").is_some() || m.get("gyroscopes").is_some();
        let expert = m.get("coordinates").is_some() || m.get("bodies").is_some();
        let layout = match (high, expert) {
            (true, true) => {
                self.err(root.loc, "", "a layout uses either `head` + `gyroscopes` (the layout form) or `coordinates` + `bodies` (the DH form), not both");
                None
            }
            (false, false) => {
                self.err(
                    root.loc,
                    "",
                    "missing `head` (with optional `gyroscopes`), or `coordinates` + `bodies` for explicit DH chains",
                )
                .help = Some("see docs/spec.md; specs/single_gyro.yaml is a complete example".into());
                None
            }
            (true, false) => self.read_layout(&m),
            (false, true) => self.read_dh_form(&m),
        };
        let gravity = match self.required(&m, "gravity", "gravity, e.g. `{magnitude: g, direction: -z}`") {
            Some(g) => self.read_gravity(g),
            None => None,
        };
        let (coords, frames, bodies, gyros) = layout?;
        let gravity = gravity?;
        let params = self.finish_params()?;
        let constraints = self.run_checks(&params);
        Some(Model {
            name,
            description,
            params,
            coords,
            gravity,
            frames,
            bodies,
            gyroscopes: gyros,
            warnings: Vec::new(),
            constraints,
        })
    }

    fn read_units(&mut self, node: &Node) {
        if let Value::Str(s) = &node.value {
            match s.as_str() {
                "SI" | "si" => return,
                "mm-g-s" => {
                    self.units = UnitSystem {
                        length: Q::new(1, 1000).unwrap_or(Q::ONE),
                        mass: Q::new(1, 1000).unwrap_or(Q::ONE),
                        degrees: false,
                        names: ("mm".into(), "g".into(), "rad".into()),
                    };
                    return;
                }
                _ => {
                    self.err(node.loc, "units", format!("unknown unit system `{s}`")).help =
                        Some("write `SI`, `mm-g-s`, or a mapping such as `{length: mm, mass: g, angle: deg}`".into());
                    return;
                }
            }
        }
        let Some(m) = self.map(node, "units", "the unit system", &["length", "mass", "angle", "time"]) else {
            return;
        };
        if let Some(n) = m.get("length")
            && let Some(s) = self.string(n, "units.length", "a length unit")
        {
            match UnitSystem::length_unit(&s) {
                Some(f) => {
                    self.units.length = f;
                    self.units.names.0 = s;
                }
                None => {
                    self.err(n.loc, "units.length", format!("unknown length unit `{s}`")).help =
                        Some("use m, cm or mm".into())
                }
            }
        }
        if let Some(n) = m.get("mass")
            && let Some(s) = self.string(n, "units.mass", "a mass unit")
        {
            match UnitSystem::mass_unit(&s) {
                Some(f) => {
                    self.units.mass = f;
                    self.units.names.1 = s;
                }
                None => {
                    self.err(n.loc, "units.mass", format!("unknown mass unit `{s}`")).help = Some("use kg or g".into())
                }
            }
        }
        if let Some(n) = m.get("angle")
            && let Some(s) = self.string(n, "units.angle", "an angle unit")
        {
            match s.as_str() {
                "rad" => self.units.degrees = false,
                "deg" => self.units.degrees = true,
                _ => {
                    self.err(n.loc, "units.angle", format!("unknown angle unit `{s}`")).help =
                        Some("use rad or deg".into())
                }
            }
            self.units.names.2 = s;
        }
        if let Some(n) = m.get("time")
            && self.string(n, "units.time", "a time unit").as_deref() != Some("s")
        {
            self.err(n.loc, "units.time", "time is always in seconds").help =
                Some("remove `time` or write `time: s`".into());
        }
    }

    /// Declares a parameter whose name was refused, so that its uses are not reported again.
    fn declare_invalid_param(&mut self, name: &str, loc: Loc, path: &str) {
        let decl = ParamDecl {
            invalid: true,
            name: name.to_string(),
            loc,
            path: path.to_string(),
            value: Some(Q::ONE),
            unit: None,
            estimate: false,
            note: None,
            uses: Vec::new(),
        };
        self.param_index.insert(decl.name.clone(), self.params.len());
        self.params.push(decl);
    }

    fn read_parameters(&mut self, node: &Node) {
        let Value::Map(entries) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, "parameters", format!("expected a mapping of parameter names to values, found {found}"));
            self.parameters_unreadable = true;
            return;
        };
        for (k, v) in entries {
            let path = join("parameters", &k.name);
            // A refused name stays declared (invalid) so that its uses do not cascade into
            // "unknown name" errors (the expressions read `pi` as the constant, never as a name).
            if !is_identifier(&k.name) {
                self.err(k.loc, &path, format!("`{}` is not a valid parameter name", k.name)).help = Some(
                    "names start with an ASCII letter or `_` and contain only ASCII letters, digits and `_`".into(),
                );
                self.declare_invalid_param(&k.name, k.loc, &path);
                continue;
            }
            if let Some((msg, help)) = name_problem(&k.name, "a parameter") {
                self.err(k.loc, &path, msg).help = Some(help);
                self.declare_invalid_param(&k.name, k.loc, &path);
                continue;
            }
            let mut decl = ParamDecl {
                invalid: false,
                name: k.name.clone(),
                loc: k.loc,
                path: path.clone(),
                value: None,
                unit: None,
                estimate: false,
                note: None,
                uses: Vec::new(),
            };
            match &v.value {
                Value::Map(_) => {
                    let Some(m) = self.map(v, &path, "a parameter", &["value", "unit", "estimate", "note"]) else {
                        continue;
                    };
                    if let Some(val) = self.required(&m, "value", "the parameter's value") {
                        decl.value = self.number(val, &m.sub("value"), "a parameter value");
                    }
                    if let Some(u) = m.get("unit")
                        && let Some(s) = self.string(u, &m.sub("unit"), "a unit")
                    {
                        match parse_unit(&s) {
                            Ok(unit) => decl.unit = Some((unit, s)),
                            Err(e) => {
                                self.err(u.loc, &m.sub("unit"), e);
                                // Its value in unknown units: no check may judge it (it would
                                // read the number in the file's units and report a false error).
                                decl.invalid = true;
                            }
                        }
                    }
                    if let Some(e) = m.get("estimate") {
                        decl.estimate = self.bool(e, &m.sub("estimate")).unwrap_or(false);
                    }
                    if let Some(n) = m.get("note") {
                        decl.note = self.string(n, &m.sub("note"), "a note");
                    }
                }
                _ => decl.value = self.number(v, &path, "a parameter value"),
            }
            if decl.value.is_none() {
                decl.invalid = true;
                decl.value = Some(Q::ONE);
            }
            self.param_index.insert(decl.name.clone(), self.params.len());
            self.params.push(decl);
        }
    }

    /// Where coordinate `i` (of [`Cx::coords`]) is named.
    fn coord_source(&self, i: usize) -> Source {
        Source { path: self.coords[i].path.clone(), loc: self.coords[i].loc }
    }

    fn declare_coord(&mut self, node: &Node, path: &str, kind: JointKind) -> Option<usize> {
        let name = self.name(node, path, "a coordinate")?;
        if let Some(&i) = self.coord_index.get(&name) {
            let first = self.coords[i].path.clone();
            let line = self.coords[i].loc.line;
            self.err(node.loc, path, format!("coordinate `{name}` is already used at `{first}` (line {line})")).help =
                Some("every coordinate needs its own name".into());
            return None;
        }
        if let Some(&i) = self.param_index.get(&name) {
            let line = self.params[i].loc.line;
            self.err(node.loc, path, format!("`{name}` names both a coordinate and a parameter (line {line})"));
            return None;
        }
        // The equations name the coordinate's rates `<name>_dot` and `<name>_ddot`: a parameter
        // of that name would print identically to the rate.
        if let Some((&i, rate)) =
            ["_dot", "_ddot"].iter().find_map(|s| self.param_index.get(&format!("{name}{s}")).map(|i| (i, s)))
        {
            let line = self.params[i].loc.line;
            self.err(
                node.loc,
                path,
                format!("the parameter `{name}{rate}` (line {line}) would print like coordinate `{name}`'s rate"),
            )
            .help = Some(format!("the equations name the rates `{name}_dot` and `{name}_ddot`: rename the parameter"));
        } else if name.ends_with("_dot") || name.ends_with("_ddot") {
            self.err(
                node.loc,
                path,
                format!("coordinate name `{name}` ends in `_dot`/`_ddot`, which is reserved for its derivatives"),
            );
        } else if name.eq_ignore_ascii_case("time") || name == "t" || name.starts_with("tau_") {
            // The CSV files `replay`, `eval` and `size` read and write have a `time` column and a
            // `tau_<coordinate>` column per coordinate, beside one column per coordinate.
            let column = if name.starts_with("tau_") {
                "the torque columns (`tau_<coordinate>`)"
            } else {
                "the time column (`time` in any case, or `t`)"
            };
            self.err(
                node.loc,
                path,
                format!("coordinate name `{name}` clashes with {column} of the CSV files `replay`, `eval` and `size` read and write"),
            )
            .help = Some("those files have a `time` column, one per coordinate and `tau_<coordinate>` ones: rename the coordinate".into());
        }
        // Declared even when refused just above (the file fails anyway), so that its uses do not
        // cascade into "unknown name" errors.
        self.coord_index.insert(name.clone(), self.coords.len());
        self.coords.push(CoordDecl { name, kind, loc: node.loc, path: path.to_string() });
        Some(self.coords.len() - 1)
    }

    fn read_gravity(&mut self, node: &Node) -> Option<Vec3> {
        let m = self.map(node, "gravity", "gravity", &["magnitude", "direction", "rotation"])?;
        let mag = self.required(&m, "magnitude", "the gravitational acceleration, e.g. `g`")?;
        let g = self.scalar(mag, "gravity.magnitude", "the gravitational acceleration", Dim::ACCELERATION, false)?;
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::NonNegative { what: "gravity.magnitude", poly: g.clone(), dim: Dim::ACCELERATION },
            loc: mag.loc,
            path: "gravity.magnitude".into(),
        }));
        // Earth's 9.81 m/s^2 within a few per cent (zero, no gravity, is allowed): 0.00981 m/s^2
        // is `g: 9.81` typed into a file whose lengths are mm.
        self.checks.push(Check::Plausible {
            what: "gravity",
            polys: vec![g.clone()],
            min: 9.5,
            max: 10.1,
            unit: "m/s^2",
            hint: "; in a mm file Earth's gravity is `9810` or `{value: 9.81, unit: m/s^2}`; a deliberately reduced gravity (a tilted rig) may ignore this",
            locs: vec![mag.loc],
            path: "gravity.magnitude".into(),
        });
        let dir = match m.get("direction") {
            Some(d) => self.axis(d, "gravity.direction", "the direction of gravity")?,
            None => [Q::ZERO, Q::ZERO, Q::int(-1)],
        };
        let vec = dir.map(|c| g.scale(&c));
        // A rotation of the direction by named angles: a reclined or tilted subject, exactly, with
        // the angle a parameter to sweep.
        match m.get("rotation") {
            Some(r) => Some(self.rotation(r, "gravity.rotation", "the rotation of gravity's direction")?.apply(&vec)),
            None => Some(vec),
        }
    }

    fn damping(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let dim = if kind == JointKind::Revolute { Dim::ROT_DAMPING } else { Dim::LIN_DAMPING };
        self.joint_coefficient(m, "damping", "a damping coefficient", dim)
    }

    fn stiffness(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let dim = if kind == JointKind::Revolute { Dim::ROT_STIFFNESS } else { Dim::LIN_STIFFNESS };
        self.joint_coefficient(m, "stiffness", "a spring stiffness", dim)
    }

    /// A joint spring's optional rest position (`rest`): an angle for a revolute joint (a
    /// parameter with an angle unit, or an exact number of radians), a length for a prismatic
    /// one. `Some(None)` when the key is absent, `None` when it is unreadable or given without a
    /// `stiffness`.
    fn rest(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let Some(n) = m.get("rest") else {
            return Some(None);
        };
        let path = m.sub("rest");
        if m.get("stiffness").is_none() {
            self.err(n.loc, &path, "a rest position is given but the joint has no spring (`stiffness`)").help =
                Some("add `stiffness: k` (the spring the rest position belongs to), or remove `rest`".into());
            return None;
        }
        let rest = match kind {
            JointKind::Revolute => self.angle_value(n, &path, "a spring's rest angle")?,
            JointKind::Prismatic => self.scalar(n, &path, "a spring's rest length", Dim::LENGTH, false)?,
        };
        // The number in it (alone or added to names) is in the file's angle unit, rad here.
        let number = rest.coeff(&crate::poly::Mono::one()).to_f64();
        if kind == JointKind::Revolute && beyond_full_turn(number) && !self.units_failed() {
            let shown = if number.abs() < 1e6 { number.to_string() } else { format!("{number:e}") };
            self.warn(n.loc, &path, format!("a rest angle with {shown} rad in it goes beyond a full turn")).help =
                Some("this file's angles are in rad: for degrees set `units: {..., angle: deg}` and name the angle as a parameter (`a_0: {value: 10, unit: deg}`)".into());
        }
        if m.get("stiffness").is_some_and(|k| matches!(&k.value, Value::Num { value, .. } if *value == 0.0)) {
            self.warn(n.loc, &path, "a rest position for a spring of zero stiffness changes nothing").help =
                Some("give the spring its stiffness, or remove `rest`".into());
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Finite { what: "the spring's rest position", polys: vec![rest.clone()] },
            loc: n.loc,
            path,
        }));
        Some(Some(rest))
    }

    /// A joint's optional non-negative coefficient (`damping`, `stiffness`): `Some(None)` when
    /// the key is absent, `None` when it is given but unreadable.
    fn joint_coefficient(&mut self, m: &MapView, key: &'static str, what: &str, dim: Dim) -> Option<Option<Poly>> {
        let Some(n) = m.get(key) else {
            return Some(None);
        };
        let p = self.scalar(n, &m.sub(key), what, dim, false)?;
        // A plain number is in the file's units, which for a damping or a stiffness in a mm-g file
        // is a factor 1e-9 from the N m units it is usually quoted in; so is a number added to a
        // parameter (`k + 0.01`).
        let c = p.coeff(&crate::poly::Mono::one());
        if c.to_f64() > 0.0 && !self.units.is_si() {
            let si = c.to_f64();
            let file = show_number(self.units.factor(dim).recip().map_or(f64::NAN, |r| (&c * &r).to_f64()));
            let (l, mass, _) = &self.units.names;
            let unit = dim.readable_unit();
            let number = if p.as_constant().is_some() { "a plain number for" } else { "a plain number added in" };
            self.warn(
                n.loc,
                &m.sub(key),
                format!("{number} {what} is in the file's units ({mass}, {l}, s): {file} here is {si:e} {unit}"),
            )
            .help = Some(format!(
                "if you meant {file} {unit}, declare a parameter with its unit, e.g. `{}: {{value: {file}, unit: {unit}}}`",
                if key == "damping" { "b" } else { "k" }
            ));
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::NonNegative { what: key, poly: p.clone(), dim },
            loc: n.loc,
            path: m.sub(key),
        }));
        Some(Some(p))
    }

    fn limits(&mut self, m: &MapView, kind: JointKind) -> Option<(f64, f64)> {
        let n = m.get("limits")?;
        let path = m.sub("limits");
        let Value::Seq(items) = &n.value else {
            let found = n.value.describe();
            self.err(n.loc, &path, format!("expected limits as [lower, upper], found {found}"));
            return None;
        };
        if items.len() != 2 {
            self.err(n.loc, &path, format!("expected limits as [lower, upper], found {} values", items.len()));
            return None;
        }
        let lo = self.number(&items[0], &index(&path, 0), "a lower limit")?;
        let hi = self.number(&items[1], &index(&path, 1), "an upper limit")?;
        let f = |q: &Q, cx: &Cx| match kind {
            JointKind::Revolute if cx.units.degrees => q.to_f64().to_radians(),
            JointKind::Revolute => q.to_f64(),
            JointKind::Prismatic => (q * &cx.units.factor(Dim::LENGTH)).to_f64(),
        };
        let written = (lo.to_f64(), hi.to_f64());
        let (lo, hi) = (f(&lo, self), f(&hi, self));
        if kind == JointKind::Revolute
            && (beyond_full_turn(lo) || beyond_full_turn(hi))
            && !self.units.degrees
            && !self.units_failed()
        {
            let (a, b) = (show_number(lo), show_number(hi));
            self.warn(n.loc, &path, format!("limits of [{a}, {b}] rad go beyond a full turn")).help =
                Some("this file's angles are in rad (`mm-g-s` too): for degrees set `units: {..., angle: deg}`".into());
        }
        if lo >= hi {
            let unit = match kind {
                JointKind::Revolute if self.units.degrees => "deg",
                JointKind::Revolute => "rad",
                JointKind::Prismatic => self.units.names.0.as_str(),
            };
            let (a, b) = written;
            self.err(n.loc, &path, format!("the lower limit must be below the upper limit, found [{a}, {b}] {unit}"));
            return None;
        }
        Some((lo, hi))
    }

    /// A body's inertia about its COM: principal moments `[Ixx, Iyy, Izz]`, or, where `tensor`
    /// allows it (every body but a wheel), the full tensor as rows (symmetric) or as a mapping
    /// of its six entries. Returns the diagonal and the products `[Ixy, Ixz, Iyz]` (zero for
    /// principal moments) and queues their checks.
    fn inertia(&mut self, node: &Node, path: &str, tensor: bool) -> Option<([Poly; 3], [Poly; 3])> {
        let rows = matches!(&node.value, Value::Seq(items) if items.iter().any(|i| matches!(i.value, Value::Seq(_))));
        if !tensor && (rows || matches!(node.value, Value::Map(_))) {
            let found = if rows { "a tensor's rows" } else { "a mapping" };
            self.err(
                node.loc,
                path,
                format!("expected the principal moments of inertia [Ixx, Iyy, Izz], found {found}"),
            )
            .help = Some(WHEEL_INERTIA_HELP.to_string());
            return None;
        }
        let (diag, products, locs) = match &node.value {
            Value::Map(_) if tensor => self.tensor_map(node, path)?,
            Value::Seq(_) if tensor && rows => self.tensor_rows(node, path)?,
            _ => {
                let v = self.vec3(node, path, "the principal moments of inertia [Ixx, Iyy, Izz]", Dim::INERTIA)?;
                (v, [Poly::zero(), Poly::zero(), Poly::zero()], component_locs(node))
            }
        };
        if locs.len() == 6 {
            self.checks.push(Check::Physical(Constraint {
                kind: ConstraintKind::Finite {
                    what: "the inertia tensor [xx, yy, zz, xy, xz, yz]",
                    polys: diag.iter().chain(&products).cloned().collect(),
                },
                loc: node.loc,
                path: path.to_string(),
            }));
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Inertia { polys: diag.clone(), products: products.clone() },
            loc: node.loc,
            path: path.to_string(),
        }));
        let (diag_locs, product_locs) = locs.split_at(3);
        if !product_locs.is_empty() && !self.units.is_si() {
            self.checks.push(Check::SmallProducts {
                diag: diag.to_vec(),
                products: products.iter().cloned().zip(product_locs.iter().copied()).collect(),
                path: path.to_string(),
            });
        }
        for (what, polys, locs) in
            [("a moment of inertia", &diag, diag_locs), ("a product of inertia", &products, product_locs)]
        {
            if !locs.is_empty() {
                self.checks.push(Check::Plausible {
                    what,
                    polys: polys.to_vec(),
                    min: 0.0,
                    max: 5.0,
                    unit: "kg m^2",
                    hint: "",
                    locs: locs.to_vec(),
                    path: path.to_string(),
                });
            }
        }
        Some((diag, products))
    }

    /// An inertia tensor as a mapping `{xx, yy, zz, xy, xz, yz}`: the diagonal required, the
    /// products zero when left out. Returns the diagonal, the products and where each of the six
    /// is written.
    fn tensor_map(&mut self, node: &Node, path: &str) -> Option<([Poly; 3], [Poly; 3], Vec<Loc>)> {
        let first_new = self.diags.len();
        let m = self.map(node, path, "an inertia tensor", &TENSOR_KEYS)?;
        // An unknown key that names an entry another way (`yx`, its transpose; `Ixy`, `I_zy`, a
        // CAD tool's name) is told the key to write: the nearest-name suggestion had offered
        // `xx` for `yx` (helper-77) and, once `yx` was allowed for its own error, `zy` for `Izy`.
        let mut renamed = false;
        for d in &mut self.diags[first_new..] {
            let Some(name) = d.path.strip_prefix(path).and_then(|r| r.strip_prefix('.')) else { continue };
            if let Some(key) = tensor_key(name) {
                renamed = true;
                let why = if name.len() == 2 && name.chars().all(|c| c.is_ascii_lowercase()) {
                    "the tensor is symmetric and the mapping takes each product once"
                } else {
                    "the mapping's keys are the entries' indices"
                };
                d.help = Some(format!("{why}: write `{key}` (keys {})", list(&TENSOR_KEYS)));
            }
        }
        if renamed {
            return None;
        }
        let mut vals = Vec::new();
        let mut locs = Vec::new();
        for (i, key) in TENSOR_KEYS.iter().enumerate() {
            let entry =
                if i < 3 { self.required(&m, key, "a diagonal entry of the inertia tensor") } else { m.get(key) };
            let what = if i < 3 { "a moment of inertia" } else { "a product of inertia" };
            vals.push(match entry {
                Some(n) => self.scalar(n, &m.sub(key), what, Dim::INERTIA, false),
                None if i >= 3 => Some(Poly::zero()),
                None => None,
            });
            locs.push(entry.map_or(node.loc, |n| n.loc));
        }
        let vals: Vec<Poly> = vals.into_iter().collect::<Option<_>>()?;
        let [xx, yy, zz, xy, xz, yz] = <[Poly; 6]>::try_from(vals).ok()?;
        Some(([xx, yy, zz], [xy, xz, yz], locs))
    }

    /// An inertia tensor as three rows of three, which must be symmetric (each product written
    /// twice, equal). Returns the diagonal, the products and where each of the six is written.
    fn tensor_rows(&mut self, node: &Node, path: &str) -> Option<([Poly; 3], [Poly; 3], Vec<Loc>)> {
        let shape = "the inertia tensor as rows [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]";
        let Value::Seq(rows) = &node.value else { return None };
        let cells: Option<Vec<&Node>> = (rows.len() == 3)
            .then(|| {
                rows.iter()
                    .map(|r| match &r.value {
                        Value::Seq(c) if c.len() == 3 => Some(c.iter()),
                        _ => None,
                    })
                    .collect::<Option<Vec<_>>>()
                    .map(|rs| rs.into_iter().flatten().collect())
            })
            .flatten();
        let Some(cells) = cells else {
            let found = rows.iter().map(|r| r.value.describe()).collect::<Vec<_>>().join(", ");
            self.err(node.loc, path, format!("expected {shape}, found [{found}]")).help =
                Some(format!("or write the six entries as a mapping {TENSOR_MAPPING}"));
            return None;
        };
        let at = |i: usize, j: usize| format!("{path}[{i}][{j}]");
        let polys: Vec<Option<Poly>> = (0..9)
            .map(|k| {
                let what = if k % 4 == 0 { "a moment of inertia" } else { "a product of inertia" };
                self.scalar(cells[k], &at(k / 3, k % 3), what, Dim::INERTIA, false)
            })
            .collect();
        let polys: Vec<Poly> = polys.into_iter().collect::<Option<_>>()?;
        let mut symmetric = true;
        for (i, j) in crate::model::PRODUCT_INDICES {
            if polys[3 * i + j] != polys[3 * j + i] {
                symmetric = false;
                let (a, b) = (&cells[3 * i + j], &cells[3 * j + i]);
                let text = |n: &Node| match &n.value {
                    Value::Num { text, .. } => text.clone(),
                    Value::Str(s) => s.clone(),
                    v => v.describe(),
                };
                self.err(
                    b.loc,
                    &at(j, i),
                    format!(
                        "an inertia tensor is symmetric, but row {} column {} is `{}` where row {} column {} is `{}`",
                        j + 1,
                        i + 1,
                        text(b),
                        i + 1,
                        j + 1,
                        text(a)
                    ),
                )
                .help = Some(format!(
                    "write each product twice, equal; or give the six entries as a mapping {TENSOR_MAPPING}"
                ));
            }
        }
        if !symmetric {
            return None;
        }
        // The diagonal (cells 0, 4, 8), then the products `[xy, xz, yz]` (cells 1, 2, 5).
        let locs = [0, 4, 8, 1, 2, 5].iter().map(|&k| cells[k].loc).collect();
        let p = |k: usize| polys[k].clone();
        Some(([p(0), p(4), p(8)], [p(1), p(2), p(5)], locs))
    }

    /// Queues the radius-of-gyration check of a body whose mass and inertia were read: its
    /// diagonal, and its products when it has them (a tensor's largest moment is its largest
    /// eigenvalue, not its largest diagonal entry).
    fn gyration(
        &mut self,
        what: &str,
        mass: Option<&Poly>,
        inertia: Option<(&[Poly; 3], Option<&[Poly; 3]>)>,
        node: Option<&Node>,
        path: &str,
    ) {
        if let (Some(m), Some((diag, products)), Some(n)) = (mass, inertia, node) {
            self.checks.push(Check::Gyration {
                what: what.to_string(),
                mass: m.clone(),
                inertia: diag.iter().chain(products.into_iter().flatten()).cloned().collect(),
                loc: n.loc,
                path: path.to_string(),
            });
        }
    }

    fn mass(&mut self, node: &Node, path: &str) -> Option<Poly> {
        let p = self.scalar(node, path, "a mass", Dim::MASS, false)?;
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Positive { what: "a mass", poly: p.clone(), dim: Dim::MASS },
            loc: node.loc,
            path: path.to_string(),
        }));
        self.checks.push(Check::Plausible {
            what: "a mass",
            polys: vec![p.clone()],
            min: 1e-3,
            max: 50.0,
            unit: "kg",
            hint: "",
            locs: vec![node.loc],
            path: path.to_string(),
        });
        Some(p)
    }

    // ----- the layout form -----

    #[allow(clippy::type_complexity)]
    fn read_layout(&mut self, top: &MapView) -> Option<(Vec<Coordinate>, Vec<Frame>, Vec<Body>, Vec<Gyroscope>)> {
        let head_node = self.required(top, "head", "the head: its degrees of freedom, mass, COM and inertia")?;
        let h = self.map(head_node, "head", "the head", &["dofs", "mass", "com", "inertia", "axes"])?;
        // Coordinates first (names must be known before expressions).
        let mut coords = Vec::new();
        let mut head_steps = Vec::new();
        let dofs_node =
            self.required(&h, "dofs", "the head's degrees of freedom, e.g. [{coordinate: phi, motion: roll}]");
        let mut last_motion: Option<(HeadMotion, String)> = None;
        let mut dof_maps = Vec::new();
        if let Some(dn) = dofs_node {
            match &dn.value {
                Value::Seq(items) if !items.is_empty() && items.len() <= 6 => {
                    for (i, it) in items.iter().enumerate() {
                        let p = index("head.dofs", i);
                        let Some(m) = self.map(
                            it,
                            &p,
                            "a head degree of freedom",
                            &["coordinate", "motion", "damping", "stiffness", "rest", "limits"],
                        ) else {
                            continue;
                        };
                        let motion = self.required(&m, "motion", "x, y, z, yaw, pitch or roll").and_then(|n| {
                            let s = self.string(n, &m.sub("motion"), "a motion")?;
                            let all = [HeadMotion::X, HeadMotion::Y, HeadMotion::Z, HeadMotion::Yaw, HeadMotion::Pitch, HeadMotion::Roll];
                            match all.iter().find(|h| h.keyword() == s) {
                                Some(h) => Some((*h, n.loc)),
                                None => {
                                    let hint = suggest(&s, all.iter().map(|h| h.keyword()))
                                        .map_or(String::new(), |x| format!("did you mean `{x}`? "));
                                    self.err(n.loc, &m.sub("motion"), format!("unknown head motion `{s}`")).help =
                                        Some(format!("{hint}the motions are x, y, z (neck-pivot translations along N) and yaw, pitch, roll (z-y'-x'' rotations)"));
                                    None
                                }
                            }
                        });
                        let Some((motion, mloc)) = motion else {
                            continue;
                        };
                        if let Some((prev, ppath)) = &last_motion {
                            if motion == *prev {
                                self.err(
                                    mloc,
                                    &m.sub("motion"),
                                    format!("head motion `{}` is listed twice (also at `{ppath}`)", motion.keyword()),
                                );
                                continue;
                            }
                            if motion < *prev && !(motion.is_translation() && prev.is_translation()) {
                                self.err(mloc, &m.sub("motion"), format!("head motion `{}` comes after `{}`", motion.keyword(), prev.keyword())).help =
                                    Some("list translations (x, y, z) first, then rotations in the z-y'-x'' order yaw, pitch, roll".into());
                                continue;
                            }
                        }
                        last_motion = Some((motion, m.sub("motion")));
                        let kind = if motion.is_translation() { JointKind::Prismatic } else { JointKind::Revolute };
                        let Some(cn) = self.required(&m, "coordinate", "the coordinate's name, e.g. `phi`") else {
                            continue;
                        };
                        let Some(ci) = self.declare_coord(cn, &m.sub("coordinate"), kind) else {
                            continue;
                        };
                        dof_maps.push((ci, motion, kind, m));
                    }
                }
                Value::Seq(items) if items.is_empty() => {
                    self.err(dn.loc, "head.dofs", "the head needs at least one degree of freedom");
                }
                Value::Seq(items) => {
                    self.err(
                        dn.loc,
                        "head.dofs",
                        format!(
                            "the head has at most 6 degrees of freedom (3 translations, 3 rotations), found {}",
                            items.len()
                        ),
                    );
                }
                v => {
                    let found = v.describe();
                    self.err(dn.loc, "head.dofs", format!("expected a list of degrees of freedom, found {found}"));
                }
            }
        }
        // Gyroscope coordinates.
        let gyro_list: Vec<&Node> = match top.get("gyroscopes") {
            None => Vec::new(),
            Some(g) => match &g.value {
                Value::Seq(items) => {
                    if items.len() > self.limits.max_gyroscopes {
                        let d = self.err(
                            g.loc,
                            "gyroscopes",
                            format!(
                                "{} gyroscope{} is over the limit of {} (max_gyroscopes)",
                                items.len(),
                                if items.len() == 1 { "" } else { "s" },
                                self.limits.max_gyroscopes
                            ),
                        );
                        d.help = Some("raise it with `--max-gyroscopes N` if the layout is genuine".into());
                        d.kind = Kind::Limit;
                        return None;
                    }
                    items.iter().collect()
                }
                Value::Null => Vec::new(),
                v => {
                    let found = v.describe();
                    self.err(g.loc, "gyroscopes", format!("expected a list of gyroscopes, found {found}"));
                    Vec::new()
                }
            },
        };
        const GYRO_KEYS: &[&str] = &["name", "mount", "gimbal", "spin", "cage", "wheel"];
        let mut gyro_views = Vec::new();
        let mut gyro_names: HashMap<String, (u32, String)> = HashMap::new();
        for (j, g) in gyro_list.iter().enumerate() {
            let p = index("gyroscopes", j);
            let Some(m) = self.map(g, &p, "a gyroscope", GYRO_KEYS) else {
                continue;
            };
            let name = match m.get("name") {
                Some(n) => self.name(n, &m.sub("name"), "a gyroscope"),
                None => Some(format!("g{}", j + 1)),
            };
            let Some(name) = name else { continue };
            if let Some((line, first)) = gyro_names.get(&name) {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                self.err(
                    loc,
                    &m.sub("name"),
                    format!("gyroscope name `{name}` is already used at `{first}` (line {line})"),
                );
                continue;
            }
            gyro_names.insert(name.clone(), (m.node.loc.line, p.clone()));
            let gm = self.required(&m, "gimbal", "the gimbal (precession) joint").and_then(|n| {
                self.map(
                    n,
                    &m.sub("gimbal"),
                    "a gimbal joint",
                    &["coordinate", "axis", "damping", "stiffness", "rest", "limits"],
                )
            });
            let sm = self
                .required(&m, "spin", "the wheel's spin joint")
                .and_then(|n| self.map(n, &m.sub("spin"), "a spin joint", &["coordinate", "axis", "damping", "speed"]));
            let (Some(gm), Some(sm)) = (gm, sm) else {
                continue;
            };
            let ga = self
                .required(&gm, "coordinate", "the precession angle's name, e.g. `alpha`")
                .and_then(|n| self.declare_coord(n, &gm.sub("coordinate"), JointKind::Revolute));
            let sa = self
                .required(&sm, "coordinate", "the spin angle's name, e.g. `gamma`")
                .and_then(|n| self.declare_coord(n, &sm.sub("coordinate"), JointKind::Revolute));
            let (Some(ga), Some(sa)) = (ga, sa) else {
                continue;
            };
            gyro_views.push((name, m, gm, sm, ga, sa));
        }
        if self.diags.iter().any(|d| d.severity == Severity::Error) && dof_maps.is_empty() {
            return None;
        }

        // Head body.
        for (ci, motion, kind, m) in &dof_maps {
            let damping = self.damping(m, *kind);
            let stiffness = self.stiffness(m, *kind);
            let rest = self.rest(m, *kind);
            let limits = self.limits(m, *kind);
            let mut axis = [Q::ZERO, Q::ZERO, Q::ZERO];
            axis[motion.axis()] = Q::ONE;
            head_steps.push(Step::Joint { coord: *ci, axis });
            coords.push(Coordinate {
                name: self.coords[*ci].name.clone(),
                kind: *kind,
                role: CoordRole::Head(*motion),
                damping: damping.flatten(),
                stiffness: stiffness.flatten(),
                rest: rest.flatten(),
                limits,
                nominal_rate: None,
                source: self.coord_source(*ci),
            });
        }
        let mass = self.required(&h, "mass", "the head's mass").and_then(|n| self.mass(n, "head.mass"));
        let com = self
            .required(&h, "com", "the head's centre of mass [x, y, z] from the neck pivot")
            .and_then(|n| self.vec3(n, "head.com", "the centre of mass", Dim::LENGTH));
        if let (Some(c), Some(n)) = (&com, h.get("com")) {
            self.near_pivot("the head's centre of mass", c, n.loc, "head.com");
        }
        let inertia = self
            .required(&h, "inertia", "the head's inertia about its COM")
            .and_then(|n| self.inertia(n, "head.inertia", true));
        self.gyration(
            "the head",
            mass.as_ref(),
            inertia.as_ref().map(|(d, p)| (d, Some(p))),
            h.get("inertia"),
            "head.inertia",
        );
        let axes = match h.get("axes") {
            Some(n) => self.rotation(n, "head.axes", "the head's principal axes"),
            None => Some(Mat3::identity()),
        };
        let mut frames = vec![Frame { name: "head".into(), parent: None, steps: head_steps }];
        let mut bodies = Vec::new();
        if let (Some(mass), Some(com), Some((inertia, products)), Some(axes)) = (mass, com, inertia, axes) {
            bodies.push(Body {
                name: "head".into(),
                mass,
                inertia,
                products,
                placement: Placement::Tree { frame: 0, com, axes },
                source: key_source(head_node, "head"),
            });
        }

        // Gyroscopes.
        let mut gyros = Vec::new();
        for (name, m, gm, sm, ga, sa) in gyro_views {
            let mount = self
                .required(&m, "mount", "where the gimbal is mounted on the head")
                .and_then(|n| self.map(n, &m.sub("mount"), "a mount", &["position", "rotation"]));
            let Some(mount) = mount else { continue };
            let pos = self
                .required(&mount, "position", "the gimbal pivot [x, y, z] in the head frame")
                .and_then(|n| self.vec3(n, &mount.sub("position"), "the mount position", Dim::LENGTH));
            if let (Some(p), Some(n)) = (&pos, mount.get("position")) {
                self.near_pivot("the mount position", p, n.loc, &mount.sub("position"));
            }
            let rot = match mount.get("rotation") {
                Some(n) => self.rotation(n, &mount.sub("rotation"), "the mount rotation"),
                None => Some(Mat3::identity()),
            };
            let gaxis = self
                .required(&gm, "axis", "the precession axis in the mount frame")
                .and_then(|n| self.axis(n, &gm.sub("axis"), "the gimbal axis"));
            let saxis = self
                .required(&sm, "axis", "the spin axis in the cage frame")
                .and_then(|n| self.axis(n, &sm.sub("axis"), "the spin axis"));
            let gdamp = self.damping(&gm, JointKind::Revolute);
            let gstiff = self.stiffness(&gm, JointKind::Revolute);
            let grest = self.rest(&gm, JointKind::Revolute);
            let sdamp = self.damping(&sm, JointKind::Revolute);
            let glim = self.limits(&gm, JointKind::Revolute);
            let speed = sm.get("speed").and_then(|n| self.speed(n, &sm.sub("speed")));
            let cage = self
                .required(&m, "cage", "the cage (gimbal) body")
                .and_then(|n| self.map(n, &m.sub("cage"), "the cage", &["mass", "com", "inertia", "axes"]));
            let wheel = self
                .required(&m, "wheel", "the wheel (rotor) body")
                .and_then(|n| self.map(n, &m.sub("wheel"), "the wheel", &["mass", "com", "inertia"]));
            let (Some(cage), Some(wheel)) = (cage, wheel) else {
                continue;
            };
            let cmass = self.required(&cage, "mass", "the cage mass").and_then(|n| self.mass(n, &cage.sub("mass")));
            let ccom = match cage.get("com") {
                Some(n) => self.vec3(n, &cage.sub("com"), "the cage COM", Dim::LENGTH),
                None => Some(vzero()),
            };
            let cin = self
                .required(&cage, "inertia", "the cage's inertia about its COM")
                .and_then(|n| self.inertia(n, &cage.sub("inertia"), true));
            self.gyration(
                "the cage",
                cmass.as_ref(),
                cin.as_ref().map(|(d, p)| (d, Some(p))),
                cage.get("inertia"),
                &cage.sub("inertia"),
            );
            let caxes = match cage.get("axes") {
                Some(n) => self.rotation(n, &cage.sub("axes"), "the cage's principal axes"),
                None => Some(Mat3::identity()),
            };
            let wmass = self.required(&wheel, "mass", "the wheel mass").and_then(|n| self.mass(n, &wheel.sub("mass")));
            let wcom = match wheel.get("com") {
                Some(n) => self.vec3(n, &wheel.sub("com"), "the wheel COM (on the spin axis)", Dim::LENGTH),
                None => Some(vzero()),
            };
            let win = self
                .required(&wheel, "inertia", "the wheel's principal moments")
                .and_then(|n| self.inertia(n, &wheel.sub("inertia"), false))
                .map(|(diag, _)| diag);
            self.gyration(
                "the wheel",
                wmass.as_ref(),
                win.as_ref().map(|w| (w, None)),
                wheel.get("inertia"),
                &wheel.sub("inertia"),
            );
            let (Some(pos), Some(rot), Some(gaxis), Some(saxis), Some(gdamp), Some(gstiff), Some(grest), Some(sdamp)) =
                (pos, rot, gaxis, saxis, gdamp, gstiff, grest, sdamp)
            else {
                continue;
            };
            let (Some(cmass), Some(ccom), Some(cin), Some(caxes), Some(wmass), Some(wcom), Some(win)) =
                (cmass, ccom, cin, caxes, wmass, wcom, win)
            else {
                continue;
            };
            self.gyro_geometry_warnings(&sm, &gaxis, &saxis, &win, &wheel);
            let j = gyros.len();
            coords.push(Coordinate {
                name: self.coords[ga].name.clone(),
                kind: JointKind::Revolute,
                role: CoordRole::Gimbal(j),
                damping: gdamp,
                stiffness: gstiff,
                rest: grest,
                limits: glim,
                nominal_rate: None,
                source: self.coord_source(ga),
            });
            coords.push(Coordinate {
                name: self.coords[sa].name.clone(),
                kind: JointKind::Revolute,
                role: CoordRole::Spin(j),
                damping: sdamp,
                stiffness: None,
                rest: None,
                limits: None,
                nominal_rate: speed,
                source: self.coord_source(sa),
            });
            let mut steps = vec![Step::Translate(pos)];
            if rot != Mat3::identity() {
                steps.push(Step::Rotate(rot));
            }
            steps.push(Step::Joint { coord: ga, axis: gaxis });
            frames.push(Frame { name: format!("{name}.cage"), parent: Some(0), steps });
            let cage_frame = frames.len() - 1;
            frames.push(Frame {
                name: format!("{name}.wheel"),
                parent: Some(cage_frame),
                steps: vec![Step::Translate(wcom), Step::Joint { coord: sa, axis: saxis }],
            });
            let wheel_frame = frames.len() - 1;
            bodies.push(Body {
                name: format!("{name}.cage"),
                mass: cmass,
                inertia: cin.0,
                products: cin.1,
                placement: Placement::Tree { frame: cage_frame, com: ccom, axes: caxes },
                source: key_source(cage.node, &cage.path),
            });
            bodies.push(Body {
                name: format!("{name}.wheel"),
                mass: wmass,
                inertia: win,
                products: [Poly::zero(), Poly::zero(), Poly::zero()],
                placement: Placement::Tree { frame: wheel_frame, com: vzero(), axes: Mat3::identity() },
                source: key_source(wheel.node, &wheel.path),
            });
            gyros.push(Gyroscope {
                name,
                gimbal: coords.len() - 2,
                spin: coords.len() - 1,
                cage: bodies.len() - 2,
                wheel: bodies.len() - 1,
            });
        }
        // Coordinates were declared in reading order; the model's order is
        // head DOFs then (gimbal, spin) per gyroscope — the same order.
        if coords.len() != self.coords.len() {
            return None;
        }
        Some((coords, frames, bodies, gyros))
    }

    fn speed(&mut self, node: &Node, path: &str) -> Option<f64> {
        match &node.value {
            Value::Map(_) => {
                let m = self.map(node, path, "a speed", &["value", "unit"])?;
                let v = self.required(&m, "value", "the speed")?;
                let q = self.number(v, &m.sub("value"), "a speed")?;
                let u = match m.get("unit") {
                    Some(u) => {
                        let s = self.string(u, &m.sub("unit"), "a unit")?;
                        match parse_unit(&s) {
                            Ok(unit) if unit.dim == Dim::RATE => unit,
                            Ok(unit) => {
                                self.err(
                                    u.loc,
                                    &m.sub("unit"),
                                    format!("`{s}` is not a unit of angular speed (it is {})", unit.dim.name()),
                                )
                                .help = Some("use rpm or rad/s".into());
                                return None;
                            }
                            Err(e) => {
                                self.err(u.loc, &m.sub("unit"), e);
                                return None;
                            }
                        }
                    }
                    None => parse_unit("rad/s").ok()?,
                };
                Some(q.to_f64() * u.scale)
            }
            _ => {
                let q = self.number(node, path, "a speed in rad/s")?;
                let v = q.to_f64();
                if v.abs() > MAX_PLAUSIBLE_SPEED && !self.units_failed() {
                    let rpm = v * 30.0 / std::f64::consts::PI;
                    let rpm = match rpm {
                        r if r.abs() < 1e15 => format!(" ({r:.0} rpm)"),
                        r if r.is_finite() => format!(" ({} rpm)", show_number(r)),
                        _ => String::new(),
                    };
                    let shown = show_number(v);
                    self.warn(node.loc, path, format!("a wheel speed of {shown} rad/s{rpm} is implausible")).help =
                        Some(format!("a plain speed is in rad/s; for rpm write `{{value: {shown}, unit: rpm}}`"));
                }
                Some(v)
            }
        }
    }

    fn gyro_geometry_warnings(&mut self, sm: &MapView, g: &[Q; 3], s: &[Q; 3], win: &[Poly; 3], wheel: &MapView) {
        let d = &(&(&g[0] * &s[0]) + &(&g[1] * &s[1])) + &(&g[2] * &s[2]);
        let sloc = sm.get("axis").map_or(sm.node.loc, |n| n.loc);
        if d.abs().is_one() {
            self.err(sloc, &sm.sub("axis"), "the spin axis is parallel to the gimbal axis, so the gyroscope produces no precession torque")
                .help = Some("the spin axis must not be parallel to the gimbal axis; make it perpendicular for the full precession torque (e.g. gimbal `y`, spin `z`; an oblique axis is allowed, with a warning)".into());
            // The wheel's moments are judged about the spin axis: with the wrong axis their
            // warning would only echo this error (the usual `[I_Wxx, I_Wxx, I_Wzz]` about `y`).
            return;
        } else if !d.is_zero() {
            self.warn(sloc, &sm.sub("axis"), "the spin axis is not perpendicular to the gimbal axis; the precession torque is reduced by the sine of the angle between them");
        }
        // The wheel should be symmetric about its spin axis.
        if let Some((i, _)) = crate::geom::axis_index(s) {
            let others: Vec<usize> = (0..3).filter(|&k| k != i).collect();
            if win[others[0]] != win[others[1]] {
                let loc = wheel.get("inertia").map_or(wheel.node.loc, |n| n.loc);
                self.warn(loc, &wheel.sub("inertia"), "the wheel's two moments across the spin axis differ, so the equations depend on the spin angle")
                    .help = Some("a balanced rotor has equal transverse moments; use the same name for both (e.g. [I_Wxx, I_Wxx, I_Wzz])".into());
            }
        } else if !(win[0] == win[1] && win[1] == win[2]) {
            // The moments lie along the cage axes; about an oblique spin axis such a wheel is
            // symmetric only if all three are equal.
            let loc = wheel.get("inertia").map_or(wheel.node.loc, |n| n.loc);
            self.warn(loc, &wheel.sub("inertia"), "the wheel's moments are along the cage axes and the spin axis is oblique to them, so the wheel is not symmetric about its spin axis and the equations depend on the spin angle")
                .help = Some("make the spin axis a cage axis (`x`, `y` or `z`) and tilt the mount with `mount.rotation` instead".into());
        }
    }

    // ----- the DH form -----

    #[allow(clippy::type_complexity)]
    fn read_dh_form(&mut self, top: &MapView) -> Option<(Vec<Coordinate>, Vec<Frame>, Vec<Body>, Vec<Gyroscope>)> {
        let cn = self.required(top, "coordinates", "the generalised coordinates")?;
        let Value::Seq(items) = &cn.value else {
            let found = cn.value.describe();
            self.err(cn.loc, "coordinates", format!("expected a list of coordinates, found {found}"));
            return None;
        };
        // (As the layout form's head needs a degree of freedom: with none, there are no
        // equations, and the emitted code had not compiled, `let qd = [];`: helper-72.)
        if items.is_empty() {
            self.err(
                cn.loc,
                "coordinates",
                "a DH layout needs at least one coordinate: without one it has no equations of motion",
            );
        }
        let mut coord_maps = Vec::new();
        for (i, it) in items.iter().enumerate() {
            let p = index("coordinates", i);
            let Some(m) = self.map(it, &p, "a coordinate", &["name", "type", "damping", "stiffness", "rest", "limits"])
            else {
                continue;
            };
            let kind = match m.get("type") {
                None => JointKind::Revolute,
                Some(t) => match self.string(t, &m.sub("type"), "a joint type").as_deref() {
                    Some("revolute") => JointKind::Revolute,
                    Some("prismatic") => JointKind::Prismatic,
                    Some(other) => {
                        self.err(t.loc, &m.sub("type"), format!("unknown joint type `{other}`")).help =
                            Some("use `revolute` or `prismatic`".into());
                        JointKind::Revolute
                    }
                    None => JointKind::Revolute,
                },
            };
            let Some(n) = self.required(&m, "name", "the coordinate's name") else {
                continue;
            };
            let Some(ci) = self.declare_coord(n, &m.sub("name"), kind) else {
                continue;
            };
            coord_maps.push((ci, kind, m));
        }
        let mut coords = Vec::new();
        for (ci, kind, m) in &coord_maps {
            let damping = self.damping(m, *kind);
            let stiffness = self.stiffness(m, *kind);
            let rest = self.rest(m, *kind);
            let limits = self.limits(m, *kind);
            coords.push(Coordinate {
                name: self.coords[*ci].name.clone(),
                kind: *kind,
                role: CoordRole::Joint,
                damping: damping.flatten(),
                stiffness: stiffness.flatten(),
                rest: rest.flatten(),
                limits,
                nominal_rate: None,
                source: self.coord_source(*ci),
            });
        }
        let bn = self.required(top, "bodies", "the bodies with their DH chains")?;
        let Value::Seq(bitems) = &bn.value else {
            let found = bn.value.describe();
            self.err(bn.loc, "bodies", format!("expected a list of bodies, found {found}"));
            return None;
        };
        let mut bodies = Vec::new();
        let mut names: HashMap<String, String> = HashMap::new();
        let mut moved = vec![false; self.coords.len()];
        let errors_before_bodies = self.error_count();
        for (i, it) in bitems.iter().enumerate() {
            let p = index("bodies", i);
            let Some(m) = self.map(it, &p, "a body", &["name", "mass", "inertia", "base", "dh", "to_body"]) else {
                continue;
            };
            let name = match m.get("name") {
                Some(n) => self.name(n, &m.sub("name"), "a body"),
                None => Some(format!("body{}", i + 1)),
            };
            let Some(name) = name else { continue };
            if let Some(first) = names.get(&name) {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                self.err(loc, &m.sub("name"), format!("body name `{name}` is already used at `{first}`"));
                continue;
            }
            names.insert(name.clone(), p.clone());
            let mass = self.required(&m, "mass", "the body's mass").and_then(|n| self.mass(n, &m.sub("mass")));
            let inertia = self
                .required(&m, "inertia", "the inertia about the COM")
                .and_then(|n| self.inertia(n, &m.sub("inertia"), true));
            self.gyration(
                &format!("body `{name}`"),
                mass.as_ref(),
                inertia.as_ref().map(|(d, p)| (d, Some(p))),
                m.get("inertia"),
                &m.sub("inertia"),
            );
            let base = match m.get("base") {
                None => Some(Transform::identity()),
                Some(n) => self.base(n, &m.sub("base")),
            };
            let to_body = match m.get("to_body") {
                None => Some(Mat3::identity()),
                Some(n) => self.rotation(
                    n,
                    &m.sub("to_body"),
                    "the rotation from the last DH frame to the body's principal axes",
                ),
            };
            let rows = self
                .required(&m, "dh", "the DH rows from the base to the COM")
                .and_then(|n| self.dh_rows(n, &m.sub("dh"), &mut moved));
            if let (Some(mass), Some((inertia, products)), Some(base), Some(to_body), Some(rows)) =
                (mass, inertia, base, to_body, rows)
            {
                bodies.push(Body {
                    name,
                    mass,
                    inertia,
                    products,
                    placement: Placement::Dh(DhChainSpec { base, rows, to_body }),
                    source: key_source(m.node, &p),
                });
            }
        }
        // Only when every body read cleanly: otherwise the coordinate's row is
        // probably the one that failed, and this would repeat that error.
        let bodies_clean = bodies.len() == bitems.len() && self.error_count() == errors_before_bodies;
        for (ci, _, m) in &coord_maps {
            if bodies_clean && !moved[*ci] {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                let nm = self.coords[*ci].name.clone();
                self.err(loc, &m.sub("name"), format!("coordinate `{nm}` does not appear in any body's DH rows"))
                    .help = Some("use it as `theta` (revolute) or in `d` (prismatic) of a row, or remove it".into());
            }
        }
        Some((coords, Vec::new(), bodies, Vec::new()))
    }

    fn base(&mut self, node: &Node, path: &str) -> Option<Transform> {
        let m = self.map(node, path, "the chain's base transform", &["rotation", "position"])?;
        let rot = match m.get("rotation") {
            Some(n) => self.rotation(n, &m.sub("rotation"), "the base rotation R_0^N")?,
            None => Mat3::identity(),
        };
        let pos = match m.get("position") {
            Some(n) => self.vec3(n, &m.sub("position"), "the base position", Dim::LENGTH)?,
            None => vzero(),
        };
        Some(Transform { rot, pos })
    }

    fn dh_rows(&mut self, node: &Node, path: &str, moved: &mut [bool]) -> Option<Vec<DhRow>> {
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected a list of DH rows {{theta, d, a, alpha}}, found {found}"));
            return None;
        };
        let mut rows = Vec::new();
        let mut seen: Vec<usize> = Vec::new();
        let mut ok = true;
        for (i, it) in items.iter().enumerate() {
            let p = index(path, i);
            let Some(m) = self.map(it, &p, "a DH row", &["theta", "d", "a", "alpha"]) else {
                ok = false;
                continue;
            };
            let zero = Node { value: Value::Num { text: "0".into(), value: 0.0 }, loc: m.node.loc, key_loc: None };
            let theta = self.angle(m.get("theta").unwrap_or(&zero), &m.sub("theta"), "theta", true);
            let d = self.scalar(m.get("d").unwrap_or(&zero), &m.sub("d"), "d", Dim::LENGTH, true);
            let a = self.scalar(m.get("a").unwrap_or(&zero), &m.sub("a"), "a", Dim::LENGTH, false);
            let alpha = self.angle(m.get("alpha").unwrap_or(&zero), &m.sub("alpha"), "alpha", false);
            let (Some(theta), Some(d), Some(a), Some(alpha)) = (theta, d, a, alpha) else {
                ok = false;
                continue;
            };
            let mut joints = Vec::new();
            for (atom, k) in theta.atoms() {
                if let AngleAtom::Coord(c) = atom {
                    if k.abs() != 1 {
                        self.err(
                            m.get("theta").map_or(m.node.loc, |n| n.loc),
                            &m.sub("theta"),
                            "a joint angle must enter theta as +q or -q",
                        );
                        ok = false;
                    }
                    joints.push((*c, JointKind::Revolute, *k));
                }
            }
            for v in d.vars() {
                if v.kind() == VarKind::Pos {
                    let k = d.coeff(&crate::poly::Mono::var(v, 1));
                    let linear = d.terms().iter().filter(|(mm, _)| mm.exp(v) > 0).count() == 1;
                    if !(k.abs().is_one() && linear) {
                        self.err(
                            m.get("d").map_or(m.node.loc, |n| n.loc),
                            &m.sub("d"),
                            "a prismatic coordinate must enter d as +q or -q plus constants",
                        );
                        ok = false;
                    }
                    joints.push((v.index(), JointKind::Prismatic, k.signum() as i64));
                }
            }
            if joints.len() > 1 {
                self.err(m.node.loc, &p, "a DH row can carry at most one joint variable");
                ok = false;
                continue;
            }
            if let Some((c, _, _)) = joints.first() {
                if seen.contains(c) {
                    let nm = self.coords[*c].name.clone();
                    self.err(m.node.loc, &p, format!("coordinate `{nm}` appears in two rows of the same chain"));
                    ok = false;
                }
                seen.push(*c);
                moved[*c] = true;
            }
            rows.push(DhRow { theta, d, a, alpha, joint: joints.first().copied() });
        }
        ok.then_some(rows)
    }

    // ----- parameters: units, dimensions, values -----

    fn finish_params(&mut self) -> Option<Vec<Param>> {
        let mut out = Vec::new();
        let mut ok = true;
        let decls = std::mem::take(&mut self.params);
        let units_failed = self.units_failed();
        let (inferred, inferred_from) = self.product_dims(&decls);
        // The first few unused parameters are warned about one by one, the rest in one warning
        // (a generated spec with thousands of them would otherwise print thousands).
        const UNUSED_SHOWN: usize = 10;
        let unused: Vec<usize> = decls.iter().enumerate().filter(|(_, p)| p.uses.is_empty()).map(|(i, _)| i).collect();
        let mut unused_rank = vec![0usize; decls.len()];
        for (rank, &i) in unused.iter().enumerate() {
            unused_rank[i] = rank;
        }
        for (index, p) in decls.iter().enumerate() {
            if p.invalid {
                ok = false;
                out.push(Param {
                    name: p.name.clone(),
                    value: 1.0,
                    exact: None,
                    dim: None,
                    angle: false,
                    estimate: false,
                    note: None,
                });
                continue;
            }
            let scalar_dims: Vec<(Dim, Loc, String)> = p
                .uses
                .iter()
                .filter_map(|(u, l, path)| match u {
                    UseKind::Scalar(d) => Some((*d, *l, path.clone())),
                    _ => None,
                })
                .collect();
            let angle_use = p.uses.iter().find(|u| u.0 == UseKind::Angle);
            if let (Some(a), Some(s)) = (angle_use, scalar_dims.first()) {
                self.err(
                    a.1,
                    &a.2,
                    format!(
                        "parameter `{}` is used as an angle here and as a {} at `{}` (line {})",
                        p.name,
                        s.0.name(),
                        s.2,
                        s.1.line
                    ),
                );
                ok = false;
                continue;
            }
            let mut dim: Option<Dim> = None;
            for (d, l, path) in &scalar_dims {
                match dim {
                    None => dim = Some(*d),
                    Some(prev) if prev != *d => {
                        let first = &scalar_dims[0];
                        self.err(
                            *l,
                            path,
                            format!(
                                "parameter `{}` is used as a {} here but as a {} at `{}` (line {})",
                                p.name,
                                d.name(),
                                prev.name(),
                                first.2,
                                first.1.line
                            ),
                        );
                        ok = false;
                    }
                    _ => {}
                }
            }
            let value = p.value.clone().unwrap_or(Q::ZERO);
            let is_angle = angle_use.is_some();
            // Used only in products: the dimension one of them requires, if any.
            if dim.is_none() && p.unit.is_none() && !is_angle {
                dim = inferred[index];
            }
            let (si, exact) = match &p.unit {
                Some((u, text)) => {
                    if is_angle {
                        if !u.angular || u.dim != Dim::NONE {
                            self.err(
                                p.loc,
                                &p.path,
                                format!("parameter `{}` is used as an angle but has unit `{text}`", p.name),
                            )
                            .help = Some("use `deg` or `rad`".into());
                            ok = false;
                        }
                    } else if let Some(d) = dim {
                        if u.dim != d {
                            let (ul, up) = scalar_dims.first().map_or((0, String::new()), |s| (s.1.line, s.2.clone()));
                            self.err(
                                p.loc,
                                &p.path,
                                format!(
                                    "parameter `{}` has unit `{text}` ({}) but is used as a {} at `{up}` (line {ul})",
                                    p.name,
                                    u.dim.name(),
                                    d.name()
                                ),
                            )
                            .help = Some(format!("give it a unit of {} such as `{}`", d.name(), d.readable_unit()));
                            ok = false;
                        }
                    } else {
                        dim = Some(u.dim);
                    }
                    match &u.exact {
                        Some(f) => {
                            let e = &value * f;
                            (e.to_f64(), Some(e))
                        }
                        None => (value.to_f64() * u.scale, None),
                    }
                }
                None if is_angle => {
                    if self.units.degrees {
                        (value.to_f64().to_radians(), None)
                    } else {
                        (value.to_f64(), Some(value.clone()))
                    }
                }
                None => match dim {
                    Some(d) => {
                        let e = &value * &self.units.factor(d);
                        (e.to_f64(), Some(e))
                    }
                    None if self.units.is_si() || value.is_zero() || p.uses.is_empty() => {
                        (value.to_f64(), Some(value.clone()))
                    }
                    // No dimension makes one of its products right (`r^2` as a length): that is
                    // the error, which `check_products` reports as in an SI file; a unit would not
                    // mend it.
                    None if self.no_dimension_fits(index, &inferred) => (value.to_f64(), None),
                    None => {
                        self.err(p.loc, &p.path, format!(
                            "cannot tell the unit of parameter `{}`: it is only used inside products, and this file's numbers are not SI",
                            p.name
                        ))
                        .help = Some(format!("give it an explicit unit, e.g. `{}: {{value: {}, unit: mm}}`", p.name, value));
                        ok = false;
                        (value.to_f64(), None)
                    }
                },
            };
            // A damping or a stiffness declared without a unit in a non-SI file is in the file's
            // units, a factor 1e-9 from the N m units it is usually quoted in: warned about as the
            // same number written inline is.
            if let Some(d) = dim.filter(|d| DAMPING_OR_STIFFNESS.contains(d))
                && p.unit.is_none()
                && !value.is_zero()
                && !self.units.is_si()
                && !units_failed
                && si.is_finite()
            {
                let (l, mass, _) = &self.units.names;
                let unit = d.readable_unit();
                let written = show_number(value.to_f64());
                let what = if d == Dim::ROT_DAMPING || d == Dim::LIN_DAMPING {
                    "a damping coefficient"
                } else {
                    "a spring stiffness"
                };
                let used = scalar_dims
                    .iter()
                    .find(|u| u.0 == d)
                    .map_or(String::new(), |u| format!(" at `{}` (line {})", u.2, u.1.line));
                self.warn(
                    p.loc,
                    &p.path,
                    format!(
                        "parameter `{}` has no unit, so as {what}{used} it is in the file's units ({mass}, {l}, s): {written} here is {si:e} {unit}",
                        p.name
                    ),
                )
                .help = Some(format!(
                    "if you meant {written} {unit}, give it its unit: `{}: {{value: {written}, unit: {unit}}}`",
                    p.name
                ));
            }
            if !si.is_finite() {
                self.err(p.loc, &p.path, format!("parameter `{}` is not finite in SI units", p.name));
                ok = false;
            } else if !value.is_zero() && si.abs() < f64::MIN_POSITIVE {
                self.underflow_error(format!("parameter `{}` is {si:e} in SI units,", p.name), p.loc, &p.path);
                ok = false;
            }
            // With errors present, "never used" is usually their echo (a
            // misspelt key leaves its value unread), so stay quiet then.
            if p.uses.is_empty() && !self.diags.iter().any(|d| d.severity == Severity::Error) {
                let rank = unused_rank[index];
                let more = unused.len() - rank - 1;
                if rank < UNUSED_SHOWN || unused.len() == UNUSED_SHOWN + 1 {
                    self.warn(p.loc, &p.path, format!("parameter `{}` is never used", p.name));
                } else if rank == UNUSED_SHOWN {
                    let last = &decls[unused[unused.len() - 1]];
                    self.warn(
                        p.loc,
                        &p.path,
                        format!(
                            "parameter `{}` is never used, nor {} declared after it (the last `{}` at line {})",
                            p.name,
                            if more == 1 { "is 1 more".to_string() } else { format!("are {more} more") },
                            last.name,
                            last.loc.line
                        ),
                    );
                }
            }
            // Degrees typed into a file whose plain angles are rad (an explicit unit is meant).
            if is_angle && beyond_full_turn(si) && !self.units.degrees && p.unit.is_none() && !units_failed {
                self.warn(
                    p.loc,
                    &p.path,
                    format!("angle `{}` is {} rad, more than a full turn", p.name, show_number(si)),
                )
                .help = Some(format!("in degrees? write `{}: {{value: {}, unit: deg}}`", p.name, value.short_string()));
            }
            out.push(Param {
                name: p.name.clone(),
                value: si,
                exact,
                dim,
                angle: is_angle,
                estimate: p.estimate,
                note: p.note.clone(),
            });
        }
        self.params = decls;
        if ok {
            ok = self.check_products(&out, &inferred_from);
        }
        ok.then_some(out)
    }

    /// Whether parameter `i` is the one factor of unknown dimension in a product that no
    /// dimension of it makes right (`r^2` as a length: `r` would have to be `m^(1/2)`).
    fn no_dimension_fits(&self, i: usize, dims: &[Option<Dim>]) -> bool {
        self.products.iter().any(|pr| {
            let (known, unknown) = Self::product_dim(pr, dims);
            matches!(unknown[..], [(Some(j), e)] if j == i && WideDim::of(pr.dim).minus(known).divided(e).is_none())
        })
    }

    /// The dimension of `v` in a product with parameter dimensions `dims`: `Err(Some(i))` for
    /// parameter `i` of unknown dimension, `Err(None)` for a variable without one.
    fn var_dim(v: Var, dims: &[Option<Dim>]) -> Result<Dim, Option<usize>> {
        match v.kind() {
            VarKind::Param => dims[v.index()].ok_or(Some(v.index())),
            VarKind::SinConst | VarKind::CosConst | VarKind::Sin | VarKind::Cos => Ok(Dim::NONE),
            VarKind::Pos => Ok(Dim::LENGTH),
            VarKind::Vel | VarKind::Acc => Err(None),
        }
    }

    /// A product's dimension from its known factors, in wide exponents (`r^300` must not wrap an
    /// `i8`), and its factors of unknown dimension with their powers.
    fn product_dim(pr: &ProductUse, dims: &[Option<Dim>]) -> (WideDim, Vec<(Option<usize>, i64)>) {
        let mut known = WideDim::default();
        let mut unknown = Vec::new();
        for &(v, e) in &pr.factors {
            match Self::var_dim(v, dims) {
                Ok(d) => known = known.plus(WideDim::of(d).times(e as i64)),
                Err(u) => unknown.push((u, e as i64)),
            }
        }
        (known, unknown)
    }

    /// Each parameter's dimension as the products imply it, and for an inferred one the product
    /// it was inferred from: known from its unit, a linear use or an angle (dimensionless), else
    /// inferred from a product in which it is the one factor of unknown dimension, when the
    /// dimension that makes the product right is a named one (a length, a mass, ...; `m*r^2` in
    /// an inertia makes `r` a length). Repeated until nothing changes.
    fn product_dims(&self, decls: &[ParamDecl]) -> (Vec<Option<Dim>>, Vec<Option<usize>>) {
        let mut dims: Vec<Option<Dim>> = decls
            .iter()
            .map(|p| {
                if p.invalid {
                    None
                } else if p.uses.iter().any(|u| u.0 == UseKind::Angle) {
                    Some(Dim::NONE)
                } else if let Some((u, _)) = &p.unit {
                    Some(u.dim)
                } else {
                    p.uses.iter().find_map(|u| match u.0 {
                        UseKind::Scalar(d) => Some(d),
                        _ => None,
                    })
                }
            })
            .collect();
        let mut from = vec![None; decls.len()];
        loop {
            let mut changed = false;
            for (k, pr) in self.products.iter().enumerate() {
                let (known, unknown) = Self::product_dim(pr, &dims);
                let [(Some(i), e)] = unknown[..] else { continue };
                if decls[i].invalid {
                    continue;
                }
                if let Some(d) = WideDim::of(pr.dim).minus(known).divided(e).and_then(WideDim::narrow)
                    && d.is_named()
                {
                    dims[i] = Some(d);
                    from[i] = Some(k);
                    changed = true;
                }
            }
            if !changed {
                return (dims, from);
            }
        }
    }

    /// A product term as a reader reads it: `m*r^2`.
    fn term_text(&self, pr: &ProductUse, params: &[Param]) -> String {
        let name = |v: Var| -> String {
            match v.kind() {
                VarKind::Param => params[v.index()].name.clone(),
                VarKind::SinConst => format!("sin({})", params[v.index()].name),
                VarKind::CosConst => format!("cos({})", params[v.index()].name),
                VarKind::Sin => format!("sin({})", self.coords[v.index()].name),
                VarKind::Cos => format!("cos({})", self.coords[v.index()].name),
                _ => self.coords[v.index()].name.clone(),
            }
        };
        let parts: Vec<String> =
            pr.factors.iter().map(|&(v, e)| if e == 1 { name(v) } else { format!("{}^{e}", name(v)) }).collect();
        parts.join("*")
    }

    /// Checks every product term of a scalar field against the field's dimension, with the
    /// parameters' final dimensions (`from`: the product each inferred one came from); false
    /// (with an error per wrong term) when one does not match, or when no dimension of its one
    /// unknown factor could make it right (`r^2` as a length). Terms that disagree only through
    /// one inferred parameter are reported once, naming the product it was inferred from.
    fn check_products(&mut self, params: &[Param], from: &[Option<usize>]) -> bool {
        let dims: Vec<Option<Dim>> = params.iter().map(|p| if p.angle { Some(Dim::NONE) } else { p.dim }).collect();
        let mut ok = true;
        let mut reported: Vec<(String, String)> = Vec::new();
        let mut blamed: Vec<usize> = Vec::new();
        for k in 0..self.products.len() {
            let pr = &self.products[k];
            let (got, unknown) = Self::product_dim(pr, &dims);
            let want = WideDim::of(pr.dim);
            let term = self.term_text(pr, params);
            let (loc, path, what) = (pr.loc, pr.path.clone(), pr.what.clone());
            let message = match unknown[..] {
                [] if got == want => continue,
                [] => {
                    // The parameters whose dimension another product gave: blamed once.
                    let inferred: Vec<usize> = pr
                        .factors
                        .iter()
                        .filter(|(v, _)| v.kind() == VarKind::Param)
                        .map(|(v, _)| v.index())
                        .filter(|&i| from[i].is_some_and(|f| f != k))
                        .collect();
                    if !inferred.is_empty() && inferred.iter().all(|i| blamed.contains(i)) {
                        continue;
                    }
                    blamed.extend(&inferred);
                    let units: Vec<String> = pr
                        .factors
                        .iter()
                        .filter(|(v, _)| v.kind() == VarKind::Param && !params[v.index()].angle)
                        .map(|&(v, _)| {
                            let i = v.index();
                            let d = dims[i].unwrap_or(Dim::NONE);
                            match from[i].filter(|&f| f != k).map(|f| &self.products[f]) {
                                Some(src) => format!(
                                    "`{}` is {d}, as `{}` in `{}` (line {}) requires",
                                    params[i].name,
                                    self.term_text(src, params),
                                    src.path,
                                    src.loc.line
                                ),
                                None => format!("`{}` is {d}", params[i].name),
                            }
                        })
                        .collect();
                    (
                        format!(
                            "in {what}: the term `{term}` is in {got}, but this must be {} ({})",
                            with_article(&pr.dim.name()),
                            pr.dim.readable_unit()
                        ),
                        format!(
                            "{}; check the expression (a factor or a power missing?) or the parameters' units",
                            units.join(", ")
                        ),
                    )
                }
                [(Some(i), e)] if WideDim::of(pr.dim).minus(got).divided(e).is_none() => (
                    format!(
                        "in {what}: no dimension of `{}` makes the term `{term}` {} ({})",
                        params[i].name,
                        with_article(&pr.dim.name()),
                        pr.dim.readable_unit()
                    ),
                    "check the expression (a power too many?)".to_string(),
                ),
                _ => continue,
            };
            if reported.contains(&(path.clone(), term.clone())) {
                continue;
            }
            reported.push((path.clone(), term));
            self.err(loc, &path, message.0).help = Some(message.1);
            ok = false;
        }
        ok
    }

    /// Runs the numeric checks at the spec's values; returns the physical
    /// constraints for the model (see [`Model::check_values`]).
    fn run_checks(&mut self, params: &[Param]) -> Vec<Constraint> {
        let vals: Vec<f64> = params.iter().map(|p| p.value).collect();
        let invalid: Vec<usize> = self.params.iter().enumerate().filter(|(_, p)| p.invalid).map(|(i, _)| i).collect();
        let uses_invalid = |polys: &[&Poly]| {
            polys.iter().any(|p| p.vars().iter().any(|v| v.is_constant() && invalid.contains(&v.index())))
        };
        let checks: Vec<Check> = std::mem::take(&mut self.checks)
            .into_iter()
            .filter(|c| {
                let polys: Vec<&Poly> = match c {
                    Check::Plausible { polys, .. } => polys.iter().collect(),
                    Check::Gyration { mass, inertia, .. } => std::iter::once(mass).chain(inertia).collect(),
                    Check::NearPivot { polys, .. } => polys.iter().collect(),
                    Check::SmallProducts { diag, products, .. } => {
                        diag.iter().chain(products.iter().map(|p| &p.0)).collect()
                    }
                    Check::Physical(c) => c.polys(),
                };
                !uses_invalid(&polys)
            })
            .collect();
        let units_failed = self.units_failed();
        let mut constraints = Vec::new();
        // The parameters implausible values came from: a parameter used in several places (a
        // length as a centre of mass and as a mount position) is warned about once, at its
        // first use.
        let mut warned: Vec<Vec<usize>> = Vec::new();
        for c in checks {
            match c {
                // With the file's units unreadable, every magnitude would be judged in the wrong ones.
                Check::Plausible { .. } if units_failed => {}
                Check::Plausible { what, polys, min, max, unit, hint, locs, path } => {
                    let v: Vec<f64> =
                        polys.iter().map(|p| p.eval(&|v| crate::eval::constant_value(&vals, v))).collect();
                    let too_big = v.iter().enumerate().filter(|(_, x)| x.is_finite() && x.abs() > max);
                    let too_small = v.iter().enumerate().filter(|(_, x)| x.is_finite() && **x != 0.0 && x.abs() < min);
                    // The worst offender: the largest too big, else the smallest too small.
                    let worst = too_big
                        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                        .or_else(|| too_small.min_by(|a, b| a.1.abs().total_cmp(&b.1.abs())));
                    if let Some((k, big)) = worst {
                        let from = self.params_in(&polys[k]);
                        if !from.is_empty() {
                            if warned.contains(&from) {
                                continue;
                            }
                            warned.push(from.clone());
                        }
                        let mut notes = Vec::new();
                        if v.len() == 3 {
                            notes.push(format!("its {} component", ["x", "y", "z"][k]));
                        }
                        if !from.is_empty() {
                            // A few names locate the value; a sum of hundreds would make the line unreadable.
                            const SHOWN: usize = 5;
                            let mut names: Vec<String> = from
                                .iter()
                                .take(SHOWN)
                                .map(|&i| format!("`{}` at line {}", self.params[i].name, self.params[i].loc.line))
                                .collect();
                            match from.len().saturating_sub(SHOWN) {
                                0 => {}
                                1 => names.push("and 1 more parameter".to_string()),
                                more => names.push(format!("and {more} more parameters")),
                            }
                            notes.push(format!("from {}", names.join(", ")));
                        }
                        let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join(", ")) };
                        let (l, m, _) = &self.units.names;
                        let loc = locs.get(k).or(locs.first()).copied().unwrap_or_default();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what} of {} {unit}{notes} is implausible for a head-worn device",
                                show_number(*big)
                            ),
                        )
                        .help = Some(format!(
                            "check the units: this file's lengths are in {l} and masses in {m} (see `units`){hint}"
                        ));
                    }
                }
                Check::NearPivot { .. } if units_failed => {}
                Check::NearPivot { what, polys, loc, path } => {
                    let v: Vec<f64> =
                        polys.iter().map(|p| p.eval(&|v| crate::eval::constant_value(&vals, v))).collect();
                    let r = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    let from: Vec<usize> = polys.iter().flat_map(|p| self.params_in(p)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    if r.is_finite() && r > 0.0 && r < NEAR_PIVOT_M && !echoed {
                        let (l, _, _) = self.units.names.clone();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what} is {r:.3e} m from the neck pivot, less than a millimetre: implausible for a head-worn device"
                            ),
                        )
                        .help = Some(format!(
                            "check the units: this file's lengths are in {l} (see `units`), and a head's centre of mass or a gimbal's mount is centimetres from the pivot (exactly at it, all zeros, is not warned about)"
                        ));
                    }
                }
                Check::SmallProducts { .. } if units_failed => {}
                Check::SmallProducts { diag, products, path } => {
                    let eval = |p: &Poly| p.eval(&|v| crate::eval::constant_value(&vals, v));
                    let trace: f64 = diag.iter().map(|p| eval(p).abs()).sum();
                    let from: Vec<usize> = products.iter().flat_map(|p| self.params_in(&p.0)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    let small = products.iter().map(|(p, loc)| (eval(p), *loc)).find(|(v, _)| {
                        *v != 0.0 && v.is_finite() && trace.is_finite() && v.abs() < SMALL_PRODUCT * trace
                    });
                    if let (Some((v, loc)), false) = (small, echoed) {
                        let (l, mu, _) = self.units.names.clone();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "a product of inertia of {} kg m^2 is {} of the tensor's trace ({} kg m^2): negligible as it stands, and implausible for a product typed as meant",
                                four_digits(v),
                                four_digits(v.abs() / trace),
                                four_digits(trace)
                            ),
                        )
                        .help = Some(format!(
                            "a value in kg m^2 in this file, whose inertias are in {mu} {l}^2 (see `units`)? give it an explicit `unit: kg m^2`; or write 0 if it is a CAD tool's rounding noise"
                        ));
                    }
                }
                Check::Gyration { .. } if units_failed => {}
                Check::Gyration { what, mass, inertia, loc, path } => {
                    let eval = |p: &Poly| p.eval(&|v| crate::eval::constant_value(&vals, v));
                    let m = eval(&mass);
                    let v: Vec<f64> = inertia.iter().map(eval).collect();
                    let moments = match v[..] {
                        [xx, yy, zz, xy, xz, yz] => {
                            let m = crate::model::inertia_matrix([xx, yy, zz], [xy, xz, yz]);
                            crate::model::symmetric_eigenvalues(m).to_vec()
                        }
                        _ => v,
                    };
                    let i_max = moments.into_iter().fold(0.0, f64::max);
                    // A value the magnitude checks already named is not warned about again.
                    let from: Vec<usize> =
                        std::iter::once(&mass).chain(&inertia).flat_map(|p| self.params_in(p)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    if !(m.is_finite() && m > 0.0 && i_max.is_finite() && i_max > 0.0) || echoed {
                        continue;
                    }
                    let r = (i_max / m).sqrt();
                    let (lo, hi) = GYRATION_RANGE_M;
                    if r < lo || r > hi {
                        let (l, mu, _) = &self.units.names;
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what}: its radius of gyration sqrt(I/m) is {} m (largest moment {} kg m^2 over a mass of {} kg), implausible for a part of a head-worn device ({lo} to {hi} m)",
                                four_digits(r),
                                four_digits(i_max),
                                four_digits(m)
                            ),
                        )
                        .help = Some(format!(
                            "the mass and the moments are probably in different units: this file's lengths are in {l} and masses in {mu} (see `units`); give either an explicit `unit`{}",
                            if r < lo { "; a part modelled as a point mass can have zero moments" } else { "" }
                        ));
                    }
                }
                Check::Physical(c) => {
                    let line_of = |i: usize| self.params.get(i).map(|p| p.loc.line);
                    if let Some((message, help)) = c.violation_at(&vals, params, &line_of) {
                        self.err(c.loc, &c.path, message).help = help;
                    }
                    constraints.push(c);
                }
            }
        }
        constraints
    }
}

impl Cx<'_> {
    /// The declared parameters a value depends on, by index, in order.
    fn params_in(&self, poly: &Poly) -> Vec<usize> {
        poly.param_indices().into_iter().filter(|&i| i < self.params.len()).collect()
    }
}

/// A number to four significant digits, in scientific notation outside [1e-3, 1e4).
fn four_digits(x: f64) -> String {
    if (1e-3..1e4).contains(&x.abs()) {
        let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Where the three components of a `[x, y, z]` list are written (the list's own location for
/// each when it is not such a list).
fn component_locs(node: &Node) -> Vec<Loc> {
    match &node.value {
        Value::Seq(items) if items.len() == 3 => items.iter().map(|n| n.loc).collect(),
        _ => vec![node.loc; 3],
    }
}

struct ExprSrc {
    expr: expr::Expr,
    loc: Loc,
}

/// The key of the inertia tensor's mapping an unknown key `name` means, if it names an entry
/// another way: the transpose of a product (`yx`), or with an `I` before the indices (`Ixy`,
/// `I_zy`, `Izz`).
fn tensor_key(name: &str) -> Option<&'static str> {
    let n = name.strip_prefix("I_").or_else(|| name.strip_prefix(['I', 'i'])).unwrap_or(name).to_ascii_lowercase();
    let mut c: Vec<char> = n.chars().collect();
    if c.len() != 2 || !c.iter().all(|x| matches!(x, 'x' | 'y' | 'z')) {
        return None;
    }
    c.sort_unstable();
    TENSOR_KEYS.into_iter().find(|k| k.chars().eq(c.iter().copied()))
}

fn list(keys: &[&str]) -> String {
    keys.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
}

/// Exact square root of a non-negative rational, when it is rational.
fn rational_sqrt(q: &Q) -> Option<Q> {
    if q.is_negative() {
        return None;
    }
    let (n, d) = (q.numer(), q.denom());
    let (rn, rd) = (n.sqrt(), d.sqrt());
    if &rn * &rn == n && &rd * &rd == d { Q::from_bigints(rn, rd) } else { None }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn parse(src: &str) -> Result<Model, SpecError> {
        parse_spec(src, "t.yaml", &Limits::default())
    }

    /// A one-DOF head and nothing else.
    pub(crate) const MINIMAL: &str = "
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";

    /// A name near a declared one is suggested with the way to declare it, since the near name
    /// may be another body's quantity (a deleted `I_Wzz` had been offered the head's `I_Hzz`
    /// alone: helper-74); an inertia tensor is told how to give products of inertia.
    #[test]
    fn help_for_an_undeclared_name_and_an_inertia_tensor() {
        let first_help = |src: &str| parse(src).unwrap_err().errors().next().unwrap().help.clone().unwrap_or_default();
        let undeclared = MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I, Iz]");
        assert_eq!(
            first_help(&undeclared),
            "did you mean `I`? or, if `Iz` is meant, declare it under `parameters`, e.g. `Iz: 0.1`"
        );
        for flat in ["[I, I, I, 0, 0, 0]", "[I, 0, 0, 0, I, 0, 0, 0, I]"] {
            let h = first_help(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {flat}")));
            assert!(
                h.contains("[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]") && h.contains("{xx: .."),
                "{flat}: {h}"
            );
        }
        assert_eq!(first_help(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I]")), "");
    }

    /// The first error of `src`, as `path: message (help)`.
    fn first_error(src: &str) -> String {
        let e = parse(src).unwrap_err();
        let d = e.errors().next().unwrap();
        format!("{}: {} ({})", d.path, d.message, d.help.clone().unwrap_or_default())
    }

    /// A tensor as rows or as a mapping reads into the diagonal and the products `[xy, xz,
    /// yz]`; principal moments have none.
    #[test]
    fn an_inertia_tensor_reads_as_rows_or_a_mapping() {
        let with =
            |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}"))).unwrap();
        let i = Poly::var(Var::param(3));
        let rows = with("[[I, 0.001, -0.002], [0.001, I, 0.003], [-0.002, 0.003, I]]");
        let map = with("{xx: I, yy: I, zz: I, xy: 0.001, xz: -0.002, yz: 0.003}");
        let c = |x: &str| Poly::constant(Q::parse_decimal(x).unwrap());
        assert_eq!(rows.bodies[0].inertia, [i.clone(), i.clone(), i.clone()]);
        assert_eq!(rows.bodies[0].products, [c("0.001"), c("-0.002"), c("0.003")]);
        assert_eq!(map.bodies[0], rows.bodies[0]);
        // Products left out of the mapping are zero, as are a list's.
        let partial = with("{xx: I, yy: I, zz: I, yz: 0.003}");
        assert_eq!(partial.bodies[0].products, [Poly::zero(), Poly::zero(), c("0.003")]);
        assert!(parse(MINIMAL).unwrap().bodies[0].products.iter().all(Poly::is_zero));
    }

    /// Rows that are not symmetric, a mapping without a diagonal entry or with a wrong key, and a
    /// wheel given a tensor are refused at their key.
    #[test]
    fn a_malformed_inertia_tensor_is_refused_at_its_key() {
        let with = |inertia: &str| first_error(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
        assert_eq!(
            with("[[I, 0.001, 0], [0.002, I, 0], [0, 0, I]]"),
            "head.inertia[1][0]: an inertia tensor is symmetric, but row 2 column 1 is `0.002` where row 1 column 2 is `0.001` (write each product twice, equal; or give the six entries as a mapping `{xx: .., yy: .., zz: .., xy: .., xz: .., yz: ..}`)"
        );
        assert!(with("[[I, 0], [0, I], [0, 0, I]]").starts_with("head.inertia: expected the inertia tensor as rows"));
        assert_eq!(
            with("{xx: I, zz: I}"),
            "head.inertia: missing key `yy` (a diagonal entry of the inertia tensor) in `head.inertia` ()"
        );
        assert_eq!(
            with("{xx: I, yy: I, zz: I, zy: 0}"),
            "head.inertia.zy: unknown key `zy` in an inertia tensor (the tensor is symmetric and the mapping takes each product once: write `yz` (keys `xx`, `yy`, `zz`, `xy`, `xz`, `yz`))"
        );
        let cad = with("{xx: I, yy: I, zz: I, I_zy: 0}");
        assert!(cad.contains("write `yz`"), "{cad}");
        assert!(with("{xx: I, yy: I, zz: I, xyz: 0}").contains("did you mean"));
        let urdf = with("{xx: I, yy: I, zz: I, Ixy: 0}");
        assert!(
            urdf.starts_with("head.inertia.Ixy: unknown key `Ixy` in an inertia tensor (the mapping's keys are the entries' indices: write `xy`"),
            "{urdf}"
        );
        let wheel = MINIMAL.to_string()
            + "gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [[I, 0, 0], [0, I, 0], [0, 0, I]]}
    wheel: {mass: m, inertia: [[I, 0, 0], [0, I, 0], [0, 0, I]]}
";
        let e = first_error(&wheel);
        assert!(e.contains("wheel.inertia") && e.contains("a wheel's inertia is its principal moments"), "{e}");
    }

    /// A tensor no body has is refused at the spec's values and at overridden ones, with its
    /// principal moments (the eigenvalues) and a word on the products' sign.
    #[test]
    fn an_impossible_inertia_tensor_is_refused() {
        let with = |inertia: &str| first_error(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
        // Eigenvalues -0.01, 0.01, 0.03: not positive semidefinite.
        let e = with("{xx: 0.01, yy: 0.01, zz: 0.01, xy: 0.02}");
        assert!(e.starts_with("head.inertia: the inertia tensor must be positive semidefinite, but its principal moments (eigenvalues) are [-0.01, 0.01, 0.03] kg m^2"), "{e}");
        assert!(e.contains("I_xy = -integral of x y dm"), "{e}");
        // Eigenvalues 0.001, 0.001, 0.019: positive, but no rigid body's.
        let e = with("{xx: 0.01, yy: 0.01, zz: 0.001, xy: 0.009}");
        assert!(e.contains("violate the triangle inequality: 0.019 exceeds the sum of the other two (0.002)"), "{e}");
        // Its excess is named: the two sides can agree to six digits.
        assert!(e.contains("(0.002) by 0.017"), "{e}");
        // A tensor near a double's range, whose trace overflows, is judged all the same (an
        // infinite tolerance had let it pass).
        let e = with("{xx: 9e307, yy: 9e307, zz: 9e307, xy: 8.9e307}");
        assert!(e.contains("violate the triangle inequality"), "{e}");
        // Finite entries whose principal moments are beyond a double are refused as such.
        let e = with("{xx: 1e308, yy: 1e308, zz: 1e308, xy: 1e308}");
        assert!(e.contains("principal moments (eigenvalues) are beyond a 64-bit float"), "{e}");
        // The same check for an overridden product.
        let m = parse(
            &MINIMAL
                .replace("inertia: [I, I, I]", "inertia: {xx: I, yy: I, zz: I, xy: Ixy}")
                .replace("I: 0.01}", "I: 0.01, Ixy: 0.001}"),
        )
        .unwrap();
        let mut vals = m.param_values();
        assert!(m.check_values(&vals).is_empty());
        vals[4] = 0.02;
        let v = m.check_values(&vals);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(v[0].message.contains("positive semidefinite"), "{}", v[0]);
    }

    /// A thin ring's tensor as a CAD tool exports it, six digits, is at the triangle
    /// inequality's edge and broken by rounding alone (1.7e-7 of its trace): accepted, as are its
    /// principal moments rounded so; a real violation is still refused.
    #[test]
    fn a_rounded_tensor_at_the_triangle_edge_is_accepted() {
        // R diag(1, 1, 2) R^T * 1e-4, R = [[2, -1, 2], [2, 2, -1], [-1, 2, 2]] / 3, to six digits.
        let ring = "[[1.44444e-4, -0.222222e-4, 0.444444e-4], [-0.222222e-4, 1.11111e-4, -0.222222e-4], [0.444444e-4, -0.222222e-4, 1.44444e-4]]";
        let with = |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
        assert!(with(ring).is_ok(), "{:?}", with(ring).err());
        assert!(with("[1.23457e-4, 1.23457e-4, 2.46915e-4]").is_ok());
        assert!(with("[1.2e-4, 1.2e-4, 2.41e-4]").is_err());
    }

    /// A product typed in kg m^2 in a g mm^2 file is read 1e9 too small and warned about at its
    /// entry; a real product, one with its unit, and a product in an SI file are not.
    #[test]
    fn a_product_far_below_the_moments_in_a_non_si_file_is_warned_about() {
        let spec = |units: &str, product: &str| {
            format!(
                "{units}gravity: {{magnitude: g}}
parameters: {{g: {{value: 9.81, unit: m/s^2}}, m: 4500, l: 100, I: 2e7, P: {product}}}
head:
  dofs: [{{coordinate: theta, motion: pitch}}, {{coordinate: phi, motion: roll}}]
  mass: m
  com: [0, 0, l]
  inertia: {{xx: I, yy: I, zz: I, yz: P}}
"
            )
        };
        let small = |units: &str, product: &str| {
            let m = parse(&spec(units, product)).unwrap_or_else(|e| panic!("{e}"));
            m.warnings
                .iter()
                .filter(|w| w.message.contains("a product of inertia of"))
                .map(|w| (w.line, w.column))
                .collect::<Vec<_>>()
        };
        let mm_g = "units: {length: mm, mass: g}\n";
        assert_eq!(small(mm_g, "2.1e-6"), vec![(8, 38)]);
        assert!(small(mm_g, "3e5").is_empty());
        assert!(small(mm_g, "{value: 2.1e-6, unit: kg m^2}").is_empty());
        assert!(small("", "2.1e-6").is_empty());
    }

    /// A tensor's radius of gyration is judged by its largest principal moment, not its
    /// largest diagonal entry: principal moments [5.5, 5.5, 11] 1e-7 kg m^2 of 1 kg (1.05 mm) in
    /// rotated axes have a largest diagonal entry of 7.9e-7 (0.89 mm, under the 1 mm bound).
    #[test]
    fn a_tensor_radius_of_gyration_uses_its_largest_principal_moment() {
        let r = [[2.0, -1.0, 2.0], [2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]].map(|row: [f64; 3]| row.map(|x| x / 3.0));
        let d = [5.5e-7, 5.5e-7, 1.1e-6];
        let t: Vec<String> = (0..3)
            .map(|i| {
                let row: Vec<String> =
                    (0..3).map(|j| format!("{:e}", (0..3).map(|k| r[i][k] * r[j][k] * d[k]).sum::<f64>())).collect();
                format!("[{}]", row.join(", "))
            })
            .collect();
        let warned = |inertia: &str| {
            let src = MINIMAL.replace("m: 2,", "m: 1,").replace("inertia: [I, I, I]", &format!("inertia: {inertia}"));
            parse(&src).unwrap().warnings.iter().any(|w| w.message.contains("radius of gyration"))
        };
        assert!(!warned(&format!("[{}]", t.join(", "))));
        assert!(warned("[7.9e-7, 7.9e-7, 7.9e-7]"));
    }

    /// The Jacobi eigenvalues against a tensor built from known ones, also near a double's
    /// range.
    #[test]
    fn symmetric_eigenvalues_recover_a_rotated_diagonal() {
        let r = [[2.0, -1.0, 2.0], [2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]].map(|row: [f64; 3]| row.map(|x| x / 3.0));
        let d = [1.0, 2.5, 3.0];
        let a: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * r[j][k] * d[k]).sum()));
        let mut e = crate::model::symmetric_eigenvalues(a);
        e.sort_by(f64::total_cmp);
        for (x, y) in e.iter().zip(&d) {
            assert!((x - y).abs() < 1e-14, "{e:?}");
        }
        assert_eq!(
            crate::model::symmetric_eigenvalues([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 2.0]]),
            [1.0, 3.0, 2.0]
        );
        // A thin rod's [0, I, I] in rotated axes: the zero stays zero to rounding (the closed-form
        // cubic had given 3 -+ 1.4e-8 for the double root below, and so a negative moment here).
        let rod = [0.0, 2.0, 2.0];
        let a: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * r[j][k] * rod[k]).sum()));
        let mut e = crate::model::symmetric_eigenvalues(a);
        e.sort_by(f64::total_cmp);
        assert!(e[0].abs() < 1e-15 && (e[1] - 2.0).abs() < 1e-15 && (e[2] - 2.0).abs() < 1e-15, "{e:?}");
        // Near the top of a double's range (2 a_pq overflows unscaled) and at subnormal sizes.
        for size in [1e307, 1e-310] {
            let mut e = crate::model::symmetric_eigenvalues(a.map(|row| row.map(|x| x * size)));
            e.sort_by(f64::total_cmp);
            assert!((e[2] / size - 2.0).abs() < 1e-9 && (e[0] / size).abs() < 1e-9, "{size}: {e:?}");
        }
        // Two equal eigenvalues (the cubic's double root).
        let mut e = crate::model::symmetric_eigenvalues([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 3.0]]);
        e.sort_by(f64::total_cmp);
        assert!((e[0] - 1.0).abs() < 1e-14 && (e[1] - 3.0).abs() < 1e-14 && (e[2] - 3.0).abs() < 1e-14, "{e:?}");
    }

    #[test]
    fn minimal_layout_reads() {
        let m = parse(MINIMAL).unwrap();
        assert_eq!(m.coords.len(), 1);
        assert_eq!(m.bodies.len(), 1);
        assert_eq!(m.params[0].dim, Some(Dim::ACCELERATION));
        assert_eq!(m.params[2].dim, Some(Dim::LENGTH));
    }

    /// An expression's error points at the character at fault as the source shows it, in every
    /// scalar style on one line (a quoted value had been one column early, and each escape had
    /// moved it by its length), and at the whole value where the source does not show it
    /// character by character (a folded or block scalar).
    #[test]
    fn an_expression_error_points_at_its_character_in_the_source() {
        let at = |value: &str| {
            let src = MINIMAL.replace("mass: m\n", &format!("mass: {value}\n"));
            let e = parse(&src).unwrap_err();
            let d = e.errors().next().unwrap().clone();
            assert_eq!(d.path, "head.mass", "{value}: {d:?}");
            let line = src.lines().nth(d.line as usize - 1).unwrap();
            let shown: String = line.chars().skip(d.column as usize - 1).collect();
            let caret = d.span.map(|(start, len)| &src[start..start + len]);
            (shown, caret.unwrap_or_default().to_string())
        };
        // (value as written, the source from the error's column on, the text the span covers)
        for (value, shown, span) in [
            ("m * * 2", "* 2", "*"),
            ("'m * * 2'", "* 2'", "*"),
            ("\"m * * 2\"", "* 2\"", "*"),
            // (`''` is one quote of the value, where the expression fails: at the pair.)
            ("'m * '''", "'''", "''"),
            ("\"\\t m * ) 2\"", ") 2\"", ")"),
            ("\"\\x41 * ) 2\"", ") 2\"", ")"),
            // (An escape the expression cannot read: the escape.)
            ("\"m * \\u0021\"", "\\u0021\"", "\\u0021"),
            ("\"é * ) 2\"", ") 2\"", ")"),
            ("\"m ζ\"", "ζ\"", "ζ"),
            ("m *", "", "\n"),
            ("'m *'", "'", "'"),
        ] {
            assert_eq!(at(value), (shown.to_string(), span.to_string()), "{value}");
        }
        // A block scalar's line is shown as it is; over two lines, folded or block, the error is
        // at the whole value, from its start.
        assert_eq!(at("|\n    m * * 2"), ("* 2".to_string(), "*".to_string()), "block");
        assert_eq!(at("m *\n    * 2").0, "m *", "folded");
        assert_eq!(at("|\n    m *\n    * 2").0, "m *", "block over two lines");
        // A double-quoted value continued by a backslash at the line's end (helper-70: the caret
        // had been under the backslash).
        assert_eq!(at("\"m *\\\n    * 2\"").0, "\"m *\\", "continued");
    }

    /// A file of comments alone is refused as an empty one is, at its first line (it had been
    /// "found nothing (null)" at line 2 of a one-line file: helper-69).
    #[test]
    fn a_file_of_comments_alone_is_refused_as_empty() {
        for (src, what) in [("", "the file is empty"), ("  \n\n", "the file is empty")].into_iter().chain([
            ("# only a comment", "the file holds only comments"),
            ("# a\n\n  # b\n", "the file holds only comments"),
            ("# a\r# b\r", "the file holds only comments"),
        ]) {
            let e = parse(src).unwrap_err();
            let d = e.errors().next().unwrap();
            assert_eq!(
                (d.line, d.message.as_str()),
                (1, &*format!("{what}: expected a YAML mapping describing a layout"))
            );
            assert!(d.help.as_deref().unwrap().contains("gyrodyn's specs/single_gyro.yaml"), "{d:?}");
        }
    }

    /// Lone-CR line endings are line breaks for the empty-file check too: a layout whose first
    /// line is a comment reads (helper-70: it had been "the file holds only comments").
    #[test]
    fn a_layout_with_lone_cr_line_endings_reads() {
        let src = format!("# a comment first\n{MINIMAL}").replace('\n', "\r");
        assert_eq!(parse(&src).unwrap().coords.len(), 1);
    }

    #[test]
    fn unknown_key_gets_suggestion_and_location() {
        let e = parse(&MINIMAL.replace("inertia: [I", "intertia: [I")).unwrap_err();
        let d = e.errors().find(|d| d.message.contains("unknown key")).unwrap();
        assert_eq!(d.path, "head.intertia");
        assert_eq!(d.line, 8);
        assert!(d.help.as_deref().unwrap().contains("did you mean `inertia`"));
    }

    #[test]
    fn mm_g_units_convert_exactly() {
        let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2384.53, l: 100, I: {value: 6146383.34, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
        let m = parse(src).unwrap();
        assert_eq!(m.params[1].exact, Q::new(238453, 100000));
        assert_eq!(m.params[2].value, 0.1);
        assert_eq!(m.params[3].value, 0.00614638334);
        assert_eq!(m.params[0].value, 9.81);
    }

    /// A non-zero number too small for a double is refused however far its exponent goes: `1e-320`
    /// was, but `1e-5000` (beyond the exact reader's range) fell back to the double 0 and was
    /// accepted as 0, and `m_H: 4e-5000` was "a mass must be positive, found 0".
    #[test]
    fn a_tiny_literal_is_refused_not_read_as_zero() {
        let underflow = |src: &str, path: &str| {
            let e = parse(src).expect_err(src);
            let d = e.errors().find(|d| d.path == path).unwrap_or_else(|| panic!("{path}: {e}"));
            assert!(d.message.contains("too small for a 64-bit float (under 2.2e-308)"), "{}", d.message);
            assert!(!e.to_string().contains("must be positive"), "{e}");
        };
        underflow(&MINIMAL.replace("I: 0.01}", "I: 0.01, c_W: 1e-5000}"), "parameters.c_W");
        underflow(&MINIMAL.replace("m: 2,", "m: 4e-5000,"), "parameters.m");
        underflow(&MINIMAL.replace("m: 2,", "m: -4e-5000,"), "parameters.m");
        underflow(&MINIMAL.replace("m: 2,", "m: {value: 4e-5000, unit: g},"), "parameters.m.value");
        underflow(&MINIMAL.replace("m: 2,", "m: \"2*1e-5000\","), "parameters.m");
        underflow(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, \"l + 1e-5000\"]"), "head.com[2]");
        underflow(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, 1e-99999999999999999999]"), "head.com[2]");
        // As `1e-320` always was.
        underflow(&MINIMAL.replace("m: 2,", "m: 1e-320,"), "parameters.m");
        // A zero is zero, whatever its exponent.
        let m = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [0e-5000, 0, l]")).unwrap();
        assert_eq!(m.bodies.len(), 1);
    }

    /// A number of more significant digits than `MAX_DIGITS` (100) is refused, before any exact
    /// arithmetic on it, naming its key; so is one too large for a double, shown in part. A
    /// 200,000-digit value had been read (5.8 s in `gyrodyn derive`, 110 s in `derive!()`), and a
    /// 200,000-digit integer refused as "invalid YAML" with the whole number and no key.
    #[test]
    fn numbers_of_absurd_length_are_refused_quickly_by_key() {
        let refused = |src: &str, path: &str, needle: &str| {
            let t = std::time::Instant::now();
            let e = parse(src).expect_err(path);
            let secs = t.elapsed().as_secs_f64();
            assert!(secs < 0.5, "{path}: {secs} s");
            let d = e.errors().find(|d| d.path == path).unwrap_or_else(|| panic!("{path}: {e}"));
            assert!(d.message.contains(needle), "{path}: {}", d.message);
            assert!(d.message.len() < 300 && d.help.is_some(), "{path}: {d}");
            assert!(d.line > 0 && d.column > 0, "{d}");
            d.clone()
        };
        let many = |n: usize| format!("2384.{}", "3".repeat(n));
        let digits = "significant digits, more than the 100 a number in a spec may have";
        for n in [97, 1000, 200_000] {
            let src = MINIMAL.replace("m: 2,", &format!("m: {{value: {}, unit: kg}},", many(n)));
            let d = refused(&src, "parameters.m.value", &format!("has {} {digits}", n + 4));
            assert_eq!(d.line, 3, "{d}");
            assert!(d.help.as_deref().unwrap_or_default().contains("round it"), "{d}");
        }
        refused(&MINIMAL.replace("m: 2,", &format!("m: {},", many(300))), "parameters.m", digits);
        refused(&MINIMAL.replace("m: 2,", &format!("m: '{}',", many(300))), "parameters.m", digits);
        refused(&MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, {}]", many(300))), "head.com[2]", digits);
        // In an expression (at most 2000 characters), the number is named, not the whole text.
        let d = refused(
            &MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, '{}*l']", many(1900))),
            "head.com[2]",
            "in the centre of mass: the number `2384.3333",
        );
        assert!(d.message.contains(&format!("has 1904 {digits}")), "{d}");
        // Too large for a double: shown in part, with its length; a huge exponent alike.
        let big = format!("1{}", "0".repeat(200_000));
        let d = refused(
            &MINIMAL.replace("m: 2,", &format!("m: {{value: {big}}},")),
            "parameters.m.value",
            "(200001 digits) is too large for a 64-bit float (over 1.8e308)",
        );
        assert!(!d.message.contains("invalid YAML"), "{d}");
        for (value, path) in [
            ("m: 1e999999999,", "parameters.m"),
            ("m: '1e999999999',", "parameters.m"),
            ("m: -1e999999999,", "parameters.m"),
        ] {
            refused(&MINIMAL.replace("m: 2,", value), path, "is too large for a 64-bit float (over 1.8e308)");
        }
        refused(
            &MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, '1e999999999*l']"),
            "head.com[2]",
            "in the centre of mass: `1e999999999` is too large for a 64-bit float",
        );
        refused(&MINIMAL.replace("m: 2,", "m: 1e-999999999,"), "parameters.m", "too small for a 64-bit float");
        refused(
            &MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, '1e-999999999*l']"),
            "head.com[2]",
            "too small for a 64-bit float",
        );
        // Not a number at all: NaN and infinities, each named (all of them, not the first only).
        let e = parse(&MINIMAL.replace("m: 2, l: 0.1", "m: .nan, l: -.inf")).unwrap_err();
        let named: Vec<(&str, &str)> = e.errors().map(|d| (d.path.as_str(), d.message.as_str())).collect();
        assert_eq!(
            named,
            [("parameters.m", "`.nan` is not a finite number"), ("parameters.l", "`-.inf` is not a finite number")]
        );
        // Up to the bound, and the thesis's long decimals, read exactly.
        let m = parse(&MINIMAL.replace("m: 2,", &format!("m: {},", many(96)))).unwrap();
        assert_eq!(m.params[1].exact, Q::parse_decimal(&many(96)));
        let m = parse(&MINIMAL.replace("m: 2,", "m: 0.1234567890123456789,")).unwrap();
        assert_eq!(
            m.params[1].exact,
            Some(Q::from_bigints(1234567890123456789u64.into(), 10u64.pow(19).into()).unwrap())
        );
    }

    /// A damping or a stiffness declared without a unit in a mm-g file is in g mm^2/s (1e-9 N m s)
    /// and g mm^2/s^2: the same number written inline was warned about, the declared one was
    /// silently scaled (`b_phi: 0.1` became 1e-10 N m s/rad). Now it is warned about at its own
    /// line, with the SI value and the unit to give; an explicit unit or an SI file is quiet.
    #[test]
    fn a_unitless_damping_or_stiffness_parameter_in_a_mm_g_file_is_warned_about() {
        let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m: 2384.53
  l: 100
  I: {value: 6146383.34, unit: g mm^2}
  b_phi: 0.1
  k_phi: 0.03
head:
  dofs: [{coordinate: phi, motion: roll, damping: b_phi, stiffness: k_phi}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
        let m = parse(src).unwrap();
        let b = m.params.iter().find(|p| p.name == "b_phi").unwrap();
        assert!((b.value - 1e-10).abs() < 1e-24, "{}", b.value);
        let w = |name: &str| {
            m.warnings
                .iter()
                .find(|w| w.path == format!("parameters.{name}"))
                .unwrap_or_else(|| panic!("no warning for `{name}`: {:?}", m.warnings))
        };
        let wb = w("b_phi");
        assert_eq!(wb.line, 9);
        assert!(wb.message.contains("parameter `b_phi` has no unit"), "{}", wb.message);
        assert!(wb.message.contains("head.dofs[0].damping"), "{}", wb.message);
        assert!(wb.message.contains("0.1 here is 1e-10 N m s/rad"), "{}", wb.message);
        assert!(wb.help.as_deref().unwrap().contains("`b_phi: {value: 0.1, unit: N m s/rad}`"), "{:?}", wb.help);
        let wk = w("k_phi");
        assert_eq!(wk.line, 10);
        assert!(wk.message.contains("0.03 here is 3e-11 N m/rad"), "{}", wk.message);
        assert!(wk.help.as_deref().unwrap().contains("unit: N m/rad}"), "{:?}", wk.help);
        // With a unit, or in an SI file, nothing to warn about.
        let with_unit = src
            .replace("b_phi: 0.1", "b_phi: {value: 0.1, unit: N m s/rad}")
            .replace("k_phi: 0.03", "k_phi: {value: 0.03, unit: N m/rad}");
        let m = parse(&with_unit).unwrap();
        assert!(!m.warnings.iter().any(|w| w.path.starts_with("parameters.")), "{:?}", m.warnings);
        let m = parse(
            &MINIMAL.replace("I: 0.01}", "I: 0.01, b: 0.1}").replace("motion: roll}", "motion: roll, damping: b}"),
        )
        .unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    /// The help for an undeclared name shows a unit in a non-SI file, where a plain `0.1` would be
    /// in the file's units; in an SI file it stays a plain number.
    #[test]
    fn declaring_a_missing_name_is_shown_with_a_unit_in_a_non_si_file() {
        let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2384.53, l: 100, I: {value: 6146383.34, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll, damping: zzz}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
        let help = |src: &str| {
            let e = parse(src).unwrap_err();
            e.errors().find(|d| d.message.contains("unknown name `zzz`")).unwrap().help.clone().unwrap()
        };
        assert!(help(src).contains("`zzz: {value: 0.1, unit: N m s/rad}`"), "{}", help(src));
        let si = MINIMAL.replace("motion: roll}", "motion: roll, damping: zzz}");
        assert!(help(&si).contains("`zzz: 0.1`"), "{}", help(&si));
    }

    /// A parameter whose unit cannot be read is reported once: no check judges its number in the
    /// file's units (a `kg m2` typo in a mm-g file had added a false triangle-inequality error,
    /// `kilogram` a false implausible-mass warning).
    #[test]
    fn an_unknown_unit_is_the_only_diagnostic() {
        let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: 9810, m: 4500, l: 100, I: 22000000, K: 15000000, J: {value: 0.020, unit: kg m2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [J, I, K]
";
        let e = parse(src).unwrap_err();
        let msgs: Vec<String> = e.diagnostics.iter().map(|d| d.message.clone()).collect();
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        assert!(msgs[0].contains("unknown unit `m2`"), "{msgs:?}");
        let e = parse(&src.replace("J: {value: 0.020, unit: kg m2}", "J: {value: 0.020, unit: kg m^2}")).map(|_| ());
        assert!(e.is_ok(), "the corrected spec parses: {e:?}");
    }

    /// A mass and moments in inconsistent units pass each magnitude check but not the radius
    /// of gyration: a 4.5 g head (4.5 typed for 4500 in a gram file) with a 0.02 kg m^2 moment.
    #[test]
    fn an_implausible_radius_of_gyration_is_warned_about() {
        let gyr = |src: &str| -> Vec<String> {
            parse(src)
                .unwrap()
                .warnings
                .iter()
                .filter(|w| w.message.contains("radius of gyration"))
                .map(|w| format!("{}: {}", w.path, w.message))
                .collect()
        };
        assert!(gyr(MINIMAL).is_empty(), "{:?}", gyr(MINIMAL));
        let light = gyr(&MINIMAL.replace("m: 2,", "m: 0.0045,"));
        assert_eq!(light.len(), 1, "{light:?}");
        assert!(
            light[0].starts_with("head.inertia: the head: its radius of gyration sqrt(I/m) is 1.491 m"),
            "{light:?}"
        );
        let tiny = gyr(&MINIMAL.replace("I: 0.01", "I: 1e-13"));
        assert!(tiny.len() == 1 && tiny[0].contains("2.236e-7 m"), "{tiny:?}");
        // Not on top of a magnitude warning about the same parameter (a 0.5 g mass).
        let both = parse(&MINIMAL.replace("m: 2,", "m: 0.0005,")).unwrap();
        let msgs: Vec<&str> = both.warnings.iter().map(|w| w.message.as_str()).collect();
        assert!(
            msgs.iter().any(|m| m.contains("a mass of")) && !msgs.iter().any(|m| m.contains("gyration")),
            "{msgs:?}"
        );
    }

    /// An expression too long to read is quoted in part: the source line under the message shows
    /// it (the whole 4,000-character expression had been repeated in the message).
    #[test]
    fn a_long_bad_expression_is_quoted_in_part() {
        let long = vec!["l"; 1200].join("+");
        let e = parse(&MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, \"{long}\"]"))).unwrap_err();
        let msg = &e.diagnostics[0].message;
        assert!(msg.contains("expression longer than") && msg.contains("l+l+l+") && msg.contains("...`"), "{msg}");
        assert!(msg.len() < 200, "{} characters: {msg}", msg.len());
    }

    #[test]
    fn physical_checks() {
        let e = parse(&MINIMAL.replace("m: 2,", "m: -2,")).unwrap_err();
        assert!(e.to_string().contains("mass must be positive"), "{e}");
        let e = parse(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I, 0.05]")).unwrap_err();
        assert!(e.to_string().contains("triangle inequality"), "{e}");
        let help = |e: &SpecError| e.errors().next().and_then(|d| d.help.clone()).unwrap_or_default();
        assert!(!help(&e).contains("another unit"), "{}", help(&e));
        // One moment a thousand times off the others: a unit is asked about (helper-74).
        let e = parse(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [2e-11, 0.022, 0.015]")).unwrap_err();
        assert!(help(&e).contains("one is about 10^9 times another: a value in another unit?"), "{}", help(&e));
        let e = parse(&MINIMAL.replace("mass: m", "mass: m_typo")).unwrap_err();
        assert!(e.to_string().contains("unknown name `m_typo`"), "{e}");
        let e = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, m]")).unwrap_err();
        assert!(e.to_string().contains("used as a length here but as a mass"), "{e}");
    }

    #[test]
    fn numbers_written_with_units_are_recognised() {
        assert_eq!(number_with_unit("4500 g"), Some(("4500", "g")));
        assert_eq!(number_with_unit("20deg"), Some(("20", "deg")));
        assert_eq!(number_with_unit(" -40 deg"), Some(("-40", "deg")));
        assert_eq!(number_with_unit("2e3kg"), Some(("2e3", "kg")));
        assert_eq!(number_with_unit("1e-3 m/s^2"), Some(("1e-3", "m/s^2")));
        for not in ["heavy", "2*x", "20 degrees", "5", "", "e5 m", "1.5.2 mm"] {
            assert_eq!(number_with_unit(not), None, "{not}");
        }
        assert!(
            unit_in_value_help("4500 g", "parameters.m_H", &UnitSystem::default())
                .unwrap()
                .contains("`m_H: {value: 4500, unit: g}`")
        );
        let deg = UnitSystem { degrees: true, names: ("m".into(), "kg".into(), "deg".into()), ..UnitSystem::default() };
        assert!(unit_in_value_help("40deg", "head.dofs[0].limits[1]", &deg).unwrap().contains("write `40`"));
        // Not the file's unit: the number alone would be wrong, so convert.
        let help = unit_in_value_help("-0.5 rad", "head.dofs[0].limits[0]", &deg).unwrap();
        assert!(help.contains("convert `-0.5 rad` to deg") && !help.contains("write"), "{help}");
        let help = unit_in_value_help("-10 mm", "head.dofs[3].limits[0]", &UnitSystem::default()).unwrap();
        assert!(help.contains("convert `-10 mm`"), "{help}");
        assert_eq!(number_with_unit("1.5e+3 g"), Some(("1.5e+3", "g")));
    }

    /// The implausible-magnitude warning names the worst component, not the first.
    #[test]
    fn implausible_magnitudes_name_the_worst_component() {
        let m = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [3, 0, -4]")).unwrap();
        let w: Vec<&str> = m.warnings.iter().map(|w| w.message.as_str()).collect();
        assert!(w.iter().any(|w| w.contains("of -4 m (its z component)")), "{w:?}");
    }

    /// A non-zero position component under half a millimetre is warned about (metres typed into
    /// a mm file; one component had passed silently: helper-74); half a millimetre and zero are not.
    #[test]
    fn a_position_component_under_half_a_millimetre_is_warned_about() {
        let warnings = |com: &str| -> Vec<String> {
            let m = parse(&MINIMAL.replace("com: [0, 0, l]", com)).unwrap();
            m.warnings.iter().map(|w| w.message.clone()).collect()
        };
        let w = warnings("com: [0, 0.00002, l]");
        assert!(w.iter().any(|w| w.contains("of 0.00002 m (its y component) is implausible")), "{w:?}");
        assert!(warnings("com: [0, 0.0005, l]").is_empty(), "{:?}", warnings("com: [0, 0.0005, l]"));
    }

    /// An implausible value from a sum of many parameters names the first few, then counts the
    /// rest (a sum of three hundred had printed three hundred names on one line).
    #[test]
    fn implausible_sums_name_a_few_parameters() {
        let names: Vec<String> = (0..8).map(|i| format!("z{i}")).collect();
        let decls: String = names.iter().map(|n| format!(", {n}: 20")).collect();
        let src = MINIMAL
            .replace("I: 0.01}", &format!("I: 0.01{decls}}}"))
            .replace("com: [0, 0, l]", &format!("com: [0, 0, '{}']", names.join("+")));
        let m = parse(&src).unwrap();
        let w: Vec<_> = m.warnings.iter().filter(|w| w.message.contains("implausible")).collect();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].message.contains("from `z0` at line 3, `z1` at line 3, `z2` at line 3, `z3` at line 3, `z4` at line 3, and 3 more parameters)"), "{}", w[0].message);
        assert!(!w[0].message.contains("`z5`"), "{}", w[0].message);
    }

    /// Ten unused parameters are warned about one by one; past ten, the rest in one warning that
    /// counts them and names the last.
    #[test]
    fn many_unused_parameters_are_one_warning() {
        let unused = |n: usize| {
            let decls: String = (0..n).map(|i| format!("\n  u{i}: 1")).collect();
            let m = parse(&MINIMAL.replace(
                "parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}",
                &format!("parameters:\n  g: 9.81\n  m: 2\n  l: 0.1\n  I: 0.01{decls}"),
            ))
            .unwrap();
            m.warnings
                .iter()
                .filter(|w| w.message.contains("never used"))
                .map(|w| w.message.clone())
                .collect::<Vec<_>>()
        };
        let w = unused(11);
        assert_eq!(w.len(), 11, "{w:?}");
        assert!(w.iter().all(|w| w.ends_with("is never used")), "{w:?}");
        let w = unused(3000);
        assert_eq!(w.len(), 11, "{:?}", &w[10..]);
        assert_eq!(w[9], "parameter `u9` is never used");
        assert_eq!(
            w[10],
            "parameter `u10` is never used, nor are 2989 more declared after it (the last `u2999` at line 3007)"
        );
    }

    /// An implausible value from a parameter names the parameter and its line, points at the
    /// component that uses it, and is warned about once however often the parameter is used.
    #[test]
    fn implausible_parameter_is_named_once_at_its_first_use() {
        let src = MINIMAL.replace("l: 0.1", "l: 0.1, d: 150").replace("com: [0, 0, l]", "com: [0, d, l]")
            + "gyroscopes:
  - mount: {position: [0, d, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m, inertia: [I, I, I]}
";
        let m = parse(&src).unwrap();
        let w: Vec<_> = m.warnings.iter().filter(|w| w.message.contains("implausible")).collect();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(
            w[0].message,
            "the centre of mass of 150 m (its y component, from `d` at line 3) is implausible for a head-worn device"
        );
        assert_eq!((w[0].path.as_str(), w[0].line, w[0].column), ("head.com", 7, 12));
    }

    /// The unit slips for angles and speeds: warned in rad files, not with an explicit unit, in
    /// degree files, or once the `units` failed to read (then every magnitude is in doubt).
    #[test]
    fn angle_and_speed_slips_warn_only_where_they_are_slips() {
        let spec = |units: &str, tilt: &str| {
            format!(
                "{units}gravity: {{magnitude: g}}
parameters: {{g: 9.81, m: 0.1, l: 0.1, I: 0.0001, tilt: {tilt}}}
head:
  dofs: [{{coordinate: phi, motion: roll, limits: [-45, 45]}}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {{position: [0, 0, l], rotation: [{{axis: y, angle: tilt}}]}}
    gimbal: {{coordinate: alpha, axis: y}}
    spin: {{coordinate: gamma, axis: z, speed: 11400}}
    cage: {{mass: m, inertia: [I, I, I]}}
    wheel: {{mass: m, inertia: [I, I, I]}}
"
            )
        };
        let paths = |src: String| -> Vec<String> {
            match parse(&src) {
                Ok(m) => m.warnings.iter().map(|w| w.path.clone()).collect(),
                Err(e) => e.diagnostics.iter().map(|d| format!("{:?} {}", d.severity, d.path)).collect(),
            }
        };
        let rad = paths(spec("", "20"));
        for p in ["parameters.tilt", "head.dofs[0].limits", "gyroscopes[0].spin.speed"] {
            assert!(rad.iter().any(|w| w == p), "{p} in {rad:?}");
        }
        let explicit = paths(spec("", "{value: 20, unit: rad}"));
        assert!(!explicit.iter().any(|w| w == "parameters.tilt"), "{explicit:?}");
        let deg = paths(spec("units: {angle: deg}\n", "400"));
        assert!(!deg.iter().any(|w| w == "parameters.tilt" || w == "head.dofs[0].limits"), "{deg:?}");
        let typo = paths(spec("units: {angle: degree}\n", "20"));
        assert!(typo.iter().any(|d| d == "Error units.angle"), "{typo:?}");
        assert!(!typo.iter().any(|d| d.starts_with("Warning")), "no warnings once units failed: {typo:?}");
    }

    /// Huge magnitudes in messages are in exponent form: `z_H: {value: 1e300}` in a mm file had
    /// printed "centre of mass of 1000000…" with 297 zeros; so had a mass, an axis and a speed.
    #[test]
    fn huge_numbers_in_messages_are_in_exponent_form() {
        let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, I: {value: 6000000, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m, inertia: [I, I, I]}
";
        let long_digits = |t: &str| {
            let mut run = 0;
            t.chars().any(|c| {
                run = if c.is_ascii_digit() { run + 1 } else { 0 };
                run > 20
            })
        };
        let all = |src: &str| -> Vec<String> {
            let diags = match parse(src) {
                Ok(m) => m.warnings,
                Err(e) => e.diagnostics,
            };
            diags.iter().map(|d| format!("{} {}", d.message, d.help.as_deref().unwrap_or(""))).collect()
        };
        let com = mm.replace("l: 100,", "l: 100, z: {value: 1e300},").replace("com: [0, 0, l]", "com: [0, 0, z]");
        for (src, expect) in [
            (com, "centre of mass of 1e297 m"),
            (mm.replace("m: 2000,", "m: 1e308,"), "a mass of 1e305 kg"),
            (
                mm.replace("axis: y}", "axis: [1e308, 1e308, 0]}"),
                "[1e308, 1e308, 0] has an irrational length (sqrt(2e616))",
            ),
            (mm.replace("axis: z}", "axis: z, speed: 1e308}"), "a wheel speed of 1e308 rad/s"),
        ] {
            let msgs = all(&src);
            assert!(msgs.iter().any(|m| m.contains(expect)), "{expect}: {msgs:?}");
            assert!(!msgs.iter().any(|m| long_digits(m)), "{msgs:?}");
        }
        // Ordinary numbers print as they did.
        let msgs = all(&mm.replace("axis: z}", "axis: z, speed: 11400}"));
        assert!(msgs.iter().any(|m| m.contains("a wheel speed of 11400 rad/s (108862 rpm)")), "{msgs:?}");
    }

    /// A spin axis parallel to the gimbal axis is one error: no wheel-moment warning echoing it
    /// (the moments are judged about the wrong axis), and the help states the rule as it is
    /// (parallel refused; perpendicular for the full torque; oblique allowed with a warning).
    #[test]
    fn a_parallel_spin_axis_is_one_error_without_echoes() {
        let base = "
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01, m_W: 0.05, I_Wt: 0.00002, I_Ws: 0.000014}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: SPIN}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
";
        for axis in ["-y", "y", "[0, 2, 0]"] {
            let e = parse(&base.replace("SPIN", axis)).unwrap_err();
            assert_eq!(e.diagnostics.len(), 1, "{axis}: {e}");
            let d = &e.diagnostics[0];
            assert_eq!(d.path, "gyroscopes[0].spin.axis");
            assert!(d.message.contains("parallel to the gimbal axis"), "{}", d.message);
            let help = d.help.as_deref().unwrap();
            assert!(help.contains("must not be parallel") && !help.contains("must be perpendicular"), "{help}");
        }
        // An oblique axis is accepted with its warning, as the help says.
        let m = parse(&base.replace("SPIN", "[0, 3, 4]").replace("[I_Wt, I_Wt, I_Ws]", "[I_Wt, I_Wt, I_Wt]")).unwrap();
        assert!(m.warnings.iter().any(|w| w.message.contains("not perpendicular")), "{:?}", m.warnings);
    }

    /// The unbalanced-wheel warning: about a cage axis the two transverse moments must agree;
    /// about an oblique axis (the moments are along the cage axes) all three must.
    #[test]
    fn unbalanced_wheels_warn_for_cage_and_oblique_spin_axes() {
        let gyro = |axis: &str, inertia: &str| {
            let src = format!(
                "{MINIMAL}gyroscopes:\n  - mount: {{position: [0, 0, l]}}\n    gimbal: {{coordinate: alpha, axis: y}}\n    \
                 spin: {{coordinate: gamma, axis: {axis}}}\n    cage: {{mass: m, inertia: [I, I, I]}}\n    \
                 wheel: {{mass: m, inertia: {inertia}}}\n"
            );
            let m = parse(&src.replace("parameters: {", "parameters: {J: 0.02, ")).unwrap();
            m.warnings.iter().any(|w| w.path == "gyroscopes[0].wheel.inertia")
        };
        assert!(!gyro("z", "[I, I, J]"));
        assert!(gyro("z", "[I, J, J]"));
        assert!(gyro("[0.6, 0, 0.8]", "[I, I, J]"));
        assert!(gyro("[0.6, 0, 0.8]", "[J, I, J]"), "x and z equal, y across the spin axis differs");
        assert!(!gyro("[0.6, 0, 0.8]", "[J, J, J]"));
    }

    /// A product term is checked against its field's dimension: `m*r` is no moment of inertia
    /// (an SI file had taken it silently); `r` is a length from its linear use in the COM.
    #[test]
    fn product_terms_must_have_their_fields_dimension() {
        let spec = MINIMAL
            .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
            .replace("inertia: [I, I, I]", "inertia: [m*l, m*l^2, m*l^2]");
        let e = parse(&spec).unwrap_err();
        let d = e.errors().next().unwrap();
        assert_eq!(d.path, "head.inertia[0]");
        assert_eq!(d.line, 8, "the inertia line");
        assert!(
            d.message.contains("the term `m*l` is in kg m, but this must be a moment of inertia (kg m^2)"),
            "{}",
            d.message
        );
        assert!(d.help.as_deref().unwrap().starts_with("`m` is kg, `l` is m"), "{:?}", d.help);
        assert_eq!(e.errors().count(), 1, "one error per wrong term");
        // Right products, with numbers and sums, pass (a cylinder of radius r and length l).
        let ok = MINIMAL
            .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
            .replace("inertia: [I, I, I]", "inertia: [m*r^2/4 + m*l^2/12, m*r^2/4 + m*l^2/12, m*r^2/2]");
        parse(&ok).unwrap();
    }

    /// A parameter used only in products takes the dimension one of them requires, so a mm file
    /// converts it (it had been refused: "cannot tell the unit"); when two products disagree, or
    /// a product leaves two factors unknown, the file is refused as before.
    #[test]
    fn product_only_parameters_get_their_dimension_from_the_product() {
        let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, r: 50}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [m*r^2/2, m*r^2/2, m*r^2]
";
        let m = parse(mm).unwrap();
        let r = &m.params[m.param_index("r").unwrap()];
        assert_eq!((r.dim, r.value), (Some(Dim::LENGTH), 0.05));
        // `r` a length from the inertia, but `r^3` in another inertia: the second is wrong.
        let e = parse(&mm.replace("m*r^2]", "m*r^3]")).unwrap_err();
        let d = e.errors().next().unwrap();
        assert_eq!(d.path, "head.inertia[2]");
        assert!(d.message.contains("the term `m*r^3` is in kg m^3"), "{}", d.message);
        // Two unknown factors in every use: no dimension to take.
        let e =
            parse(&mm.replace("m: 2000", "m: 2000, s: 2").replace("m*r^2/2, m*r^2/2, m*r^2", "m*r*s, m*r*s, m*r*s"))
                .unwrap_err();
        assert!(e.errors().any(|d| d.message.contains("cannot tell the unit of parameter `r`")), "{e:?}");
    }

    /// Powers beyond an `i8` exponent do not wrap into a right dimension (`r^258` had passed as
    /// `r^2`, and overflowed in a debug build); a term no dimension of its one unknown factor
    /// can make right is refused in an SI file too.
    #[test]
    fn product_dimensions_use_wide_exponents_and_refuse_impossible_powers() {
        let big = MINIMAL
            .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
            .replace("inertia: [I, I, I]", "inertia: ['m*r^2 + m*((r^8)^8)^4*r^2', m*r^2, m*r^2]");
        let e = parse(&big).unwrap_err();
        assert!(e.errors().any(|d| d.message.contains("the term `m*r^258` is in kg m^258")), "{e:?}");
        let sq = MINIMAL
            .replace("l: 0.1, I: 0.01}", "l: 0.1, I: 0.01, r: 0.3}")
            .replace("com: [0, 0, l]", "com: [0, l, r^2]");
        let e = parse(&sq).unwrap_err();
        let d = e.errors().next().unwrap();
        assert!(d.message.contains("no dimension of `r` makes the term `r^2` a length (m)"), "{}", d.message);
        // The same in a mm file: it had said "cannot tell the unit of parameter `r`" with the help
        // to give it a unit, which only led to "the term `r^2` is in m^2".
        let mm = format!("units: {{length: mm, mass: g}}\n{}", sq.replace("r: 0.3}", "r: 50}"));
        let e = parse(&mm).unwrap_err();
        assert_eq!(e.errors().count(), 1, "{e}");
        let d = e.errors().next().unwrap();
        assert_eq!(d.path, "head.com[2]");
        assert!(d.message.contains("no dimension of `r` makes the term `r^2` a length (m)"), "{}", d.message);
        assert!(!e.to_string().contains("cannot tell the unit"), "{e}");
    }

    /// A number the expansion would multiply by a name (`k*(l + 10)`: the 10 becomes a multiple
    /// of `k`) cannot be converted from a mm file, and is refused saying so; in an SI file it
    /// needs no conversion.
    #[test]
    fn a_number_inside_a_product_is_refused_where_it_needs_converting() {
        let si = MINIMAL
            .replace("l: 0.1, I: 0.01}", "l: 0.1, I: 0.01, k: 0.5}")
            .replace("com: [0, 0, l]", "com: [0, 0, k*(l + 0.01)]");
        let m = parse(&si).unwrap();
        assert!(m.params.iter().all(|p| p.value.is_finite()));
        let mm = format!("units: {{length: mm, mass: g}}\n{}", si.replace("0.01)]", "10)]"));
        let e = parse(&mm).unwrap_err();
        let d = e.errors().next().unwrap();
        assert_eq!(d.path, "head.com[2]");
        assert!(d.message.contains("the plain number `10` is added inside a product or a power"), "{}", d.message);
        let pow = mm.replace("k*(l + 10)", "(l + 10)^2/100");
        assert!(parse(&pow).is_err_and(|e| e.errors().any(|d| d.message.contains("plain number `10`"))));
        // A number as a factor, or divided, is a plain coefficient.
        parse(&mm.replace("k*(l + 10)", "2*k*l/3 + l/2 + 10")).unwrap();
    }

    /// Two products that need different dimensions of one parameter are reported once, at the
    /// term that conflicts, naming the product the dimension came from.
    #[test]
    fn a_conflict_through_an_inferred_dimension_names_both_products() {
        let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, r: 50, b: {value: 0.01, unit: N m s/rad}}
head:
  dofs: [{coordinate: phi, motion: roll, damping: b*r^2}]
  mass: m
  com: [0, 0, l]
  inertia: [m*r^2, m*r^2, m*r^2]
";
        let e = parse(mm).unwrap_err();
        assert_eq!(e.errors().count(), 1, "{e:?}");
        let d = e.errors().next().unwrap();
        assert_eq!(d.path, "head.inertia[0]");
        assert!(
            d.help.as_deref().unwrap().contains("`r` is 1, as `r^2*b` in `head.dofs[0].damping` (line 6) requires"),
            "{:?}",
            d.help
        );
    }

    /// Metres typed into a mm file put the head's centre of mass or a mount within a millimetre
    /// of the neck pivot, which the per-component magnitude check passes: warned, unless the
    /// position is exactly at the pivot or only one component is small.
    #[test]
    fn a_position_within_a_millimetre_of_the_pivot_is_warned_about() {
        let mm = |com: &str, mount: &str| {
            format!(
                "units: {{length: mm, mass: g}}\n{}gyroscopes:
  - mount: {{position: {mount}}}
    gimbal: {{coordinate: alpha, axis: y}}
    spin: {{coordinate: gamma, axis: z}}
    cage: {{mass: m, inertia: [I, I, I]}}
    wheel: {{mass: m, inertia: [I, I, I]}}
",
                MINIMAL
                    .replace(
                        "parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}",
                        "parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, I: {value: 0.01, unit: kg m^2}}"
                    )
                    .replace("com: [0, 0, l]", &format!("com: {com}"))
            )
        };
        let near = |src: &str| -> Vec<String> {
            parse(src)
                .unwrap()
                .warnings
                .iter()
                .filter(|w| w.message.contains("from the neck pivot"))
                .map(|w| w.path.clone())
                .collect()
        };
        assert_eq!(near(&mm("[0, 0, 0.15]", "[0, 0, 0.18]")), ["head.com", "gyroscopes[0].mount.position"]);
        let w = parse(&mm("[0, 0, 0.15]", "[0, 0, l]")).unwrap().warnings;
        let w = w.iter().find(|w| w.path == "head.com").unwrap();
        assert_eq!(
            w.message,
            "the head's centre of mass is 1.500e-4 m from the neck pivot, less than a millimetre: implausible for a head-worn device"
        );
        assert!(near(&mm("[0, 0, 0]", "[0, 0.15, l]")).is_empty(), "at the pivot, or one small component");
        assert!(near(&mm("[0, 0, l]", "[0, 0, 180]")).is_empty());
    }
}
