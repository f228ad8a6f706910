//! Reading a YAML layout into a validated [`Model`].
//!
//! Every error names the file, line, column and key path, says what was
//! expected and what was found, and suggests a fix where one is obvious.
//! All problems found in one pass are reported together. The format is
//! documented key by key in `docs/spec.md`.
//!
//! One reader, `Cx`, walks the document; this module holds it, its diagnostics and the
//! entry points, and each part of the document has its own file of `Cx` methods: `root` (the
//! top level, parameters, gravity, a joint's coordinate and coefficients), `values` (numbers,
//! expressions, angles, vectors, axes, rotations), `inertia`, `layout` (the tree form), `dh`
//! (the DH form), `dims` (the parameters' units and dimensions) and `checks` (the numeric
//! checks at the spec's values).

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

mod checks;
mod dh;
mod dims;
mod inertia;
mod layout;
mod root;
mod values;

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
pub(crate) mod tests;
