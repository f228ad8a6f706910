//! Params files (`--params p.yaml`): parameter and regressor-column
//! overrides, read by `eval`, `replay`, `compare`, `identify` and the `rig`
//! commands, written by `identify` and `rig identify`.
//!
//! ```yaml
//! parameters:          # optional: spec parameters, SI values
//!   z_H: 0.085
//! groups:              # optional: regressor columns (theta), SI values
//!   a3: 3.112
//! rig: {...}           # optional: read by the `rig` commands only
//! fit: {...}           # optional: the report of the fit that wrote the file (ignored)
//! spec: specs/x.yaml   # optional: informational
//! ```
//!
//! The torque is `Y0 + sum_k theta_k Y_k` (the regressor form): `parameters`
//! change the spec's values, every `theta_k` is then computed from them, and
//! `groups` finally replace individual `theta_k`. Errors name the file, line,
//! column and key, like spec errors. `parameters` must still describe a
//! physical system (the spec's checks: positive masses, inertias satisfying
//! the triangle inequality, damping not negative), and one 100 times or more
//! from the spec's value is warned about as a unit slip ([`UNIT_SLIP_FACTOR`]).
//! `groups` are effective coefficients, as a fit returns them, and are not
//! checked against physics: a fit may legitimately give a negative one.

use crate::Failure;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::diag::{Diagnostic, Loc, SpecError, suggest};
use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::poly::Poly;
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_deriver::yaml::{Node, Value};
use gyrodyn_emit::tape::{Program, Scratch};
use std::path::Path;

/// How far (a factor either way) a `parameters:` override may be from the spec's value before it
/// is warned about as a likely unit slip: 100 is more than any real design change of one
/// prototype's masses or lengths, and less than a mm-for-m (1000) or g-for-kg slip.
pub const UNIT_SLIP_FACTOR: f64 = 100.0;

/// An SI override that looks typed in another unit (see [`unit_slip`]).
pub enum UnitSlip {
    /// An angle beyond a full turn: degrees typed as rad.
    FullTurn,
    /// `|value / spec|`, [`UNIT_SLIP_FACTOR`] or more either way: mm for m, g for kg.
    Ratio(f64),
}

/// How many times the spec's value an override is, for the [`UnitSlip::Ratio`] warnings:
/// `1.000e3 times`, or, where the ratio is beyond 64-bit floats (`1.7e308` over a spec's 2.4),
/// `far more than` (or, below them, `far less than`).
pub fn times(ratio: f64) -> String {
    if ratio == 0.0 {
        "far less than".into()
    } else if !ratio.is_finite() {
        "far more than".into()
    } else {
        format!("{ratio:.3e} times")
    }
}

/// Whether an override `value` (SI) of the spec parameter `p` looks typed in another unit. An
/// angle is judged by the full turn alone: its slip, degrees for rad, is 57x (under the factor),
/// and a small angle is not one. Damping and stiffness are not judged: they are swept over
/// decades when sizing, and nobody writes them in mm or g. Nor is a product of inertia (a
/// parameter found only in bodies' `products`): it passes through zero and changes sign in
/// ordinary design changes (`I_Gxy=1e-9` had drawn a warning), and one typed in g mm^2 breaks
/// the tensor's own check, which asks about units. Other values by the factor from the spec's
/// value (neither zero). `i` indexes `m.params`.
pub fn unit_slip(value: f64, m: &gyrodyn_deriver::model::Model, i: usize) -> Option<UnitSlip> {
    use gyrodyn_deriver::units::Dim;
    let p = &m.params[i];
    if is_product_only(m, i) {
        return None;
    }
    if p.angle {
        return gyrodyn_deriver::units::beyond_full_turn(value).then_some(UnitSlip::FullTurn);
    }
    if matches!(p.dim, Some(Dim::ROT_DAMPING | Dim::LIN_DAMPING | Dim::ROT_STIFFNESS | Dim::LIN_STIFFNESS)) {
        return None;
    }
    let ratio = (value / p.value).abs();
    (p.value != 0.0 && value != 0.0 && (ratio >= UNIT_SLIP_FACTOR || ratio <= 1.0 / UNIT_SLIP_FACTOR))
        .then_some(UnitSlip::Ratio(ratio))
}

/// Whether parameter `i` of `m` enters only bodies' products of inertia (not a diagonal, a
/// mass, ...), as far as the bodies go: its index is in a product and in no diagonal entry.
fn is_product_only(m: &gyrodyn_deriver::model::Model, i: usize) -> bool {
    let uses = |polys: &[gyrodyn_deriver::poly::Poly]| polys.iter().any(|p| p.param_indices().contains(&i));
    m.bodies.iter().any(|b| uses(&b.products))
        && !m.bodies.iter().any(|b| uses(&b.inertia) || uses(std::slice::from_ref(&b.mass)))
}

/// Largest params file accepted.
const MAX_PARAMS_BYTES: u64 = 1 << 20;

/// One `name: value` entry.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The key.
    pub name: String,
    /// The SI value.
    pub value: f64,
    /// Where the key is.
    pub loc: Loc,
}

/// A parsed params file.
pub struct ParamsFile {
    /// The file as the user named it.
    pub file: String,
    /// Its text (for rendering errors).
    pub src: String,
    /// `parameters:` overrides.
    pub parameters: Vec<Entry>,
    /// `groups:` overrides.
    pub groups: Vec<Entry>,
    /// The `rig:` section, unparsed.
    pub rig: Option<Node>,
}

impl ParamsFile {
    /// A rendered error at a location of this file (exit code 2).
    pub fn error(&self, loc: Loc, path: &str, message: impl Into<String>, help: Option<String>) -> Failure {
        let mut d = Diagnostic::error(&self.file, loc, path, message);
        if let Some(h) = help {
            d = d.with_help(h);
        }
        Failure::input(SpecError::single(d).render(&self.src))
    }

    /// Loads and checks the structure of a params file.
    pub fn load(path: &Path) -> Result<ParamsFile, Failure> {
        let file = path.display().to_string();
        let src = crate::read_text(path, MAX_PARAMS_BYTES)?;
        Self::parse(&src, &file)
    }

    /// Parses params-file text (`file` names it in errors).
    pub fn parse(src: &str, file: &str) -> Result<ParamsFile, Failure> {
        let mut pf = ParamsFile {
            file: file.to_string(),
            src: src.to_string(),
            parameters: Vec::new(),
            groups: Vec::new(),
            rig: None,
        };
        let limits = gyrodyn_deriver::Limits::default();
        let root = gyrodyn_deriver::yaml::parse(src, file, &limits).map_err(|e| {
            // An empty file is a valid (empty) params file only if it says so; name the format.
            let mut e = e;
            for d in e.diagnostics.iter_mut() {
                if d.message.contains("expected a YAML mapping describing a layout") {
                    d.message = d
                        .message
                        .replace("a YAML mapping describing a layout", "a mapping with `parameters:` and/or `groups:`");
                    d.help = Some("see docs/validation.md, section \"Params files\"".into());
                }
            }
            Failure::input(e.render(src))
        })?;
        let Value::Map(entries) = &root.value else {
            return Err(pf.error(
                root.loc,
                "",
                format!("expected a mapping with `parameters:` and/or `groups:`, found {}", root.value.describe()),
                None,
            ));
        };
        const KEYS: [&str; 5] = ["parameters", "groups", "rig", "fit", "spec"];
        for (k, v) in entries {
            match k.name.as_str() {
                "parameters" => pf.parameters = pf.numbers(v, "parameters")?,
                "groups" => pf.groups = pf.numbers(v, "groups")?,
                "rig" => pf.rig = Some(v.clone()),
                "fit" | "spec" => {}
                other => {
                    let hint = suggest(other, KEYS).map(|s| format!("did you mean `{s}`?"));
                    return Err(pf.error(
                        k.loc,
                        other,
                        format!("unknown key `{other}`"),
                        Some(hint.unwrap_or_else(|| format!("the keys of a params file are {}", KEYS.join(", ")))),
                    ));
                }
            }
        }
        Ok(pf)
    }

    /// A mapping of names to finite numbers.
    fn numbers(&self, node: &Node, what: &str) -> Result<Vec<Entry>, Failure> {
        if let Value::Null = node.value {
            return Ok(Vec::new());
        }
        let Value::Map(entries) = &node.value else {
            return Err(self.error(
                node.loc,
                what,
                format!("expected a mapping `name: value`, found {}", node.value.describe()),
                None,
            ));
        };
        let mut out = Vec::new();
        for (k, v) in entries {
            let path = format!("{what}.{}", k.name);
            let value = match &v.value {
                Value::Num { text, value } if gyrodyn_replay::series::underflows_to_zero(text, *value) => {
                    return Err(self.error(
                        v.loc,
                        &path,
                        format!("`{text}` is below the smallest 64-bit float and would be read as 0"),
                        Some("write 0 if you mean it".into()),
                    ));
                }
                Value::Num { value, .. } if value.is_finite() => *value,
                other => {
                    return Err(self.error(
                        v.loc,
                        &path,
                        format!("expected a number (SI units), found {}", other.describe()),
                        Some(
                            "a params file takes plain SI numbers (m, kg, kg m^2, rad, N m s/rad), without units: \
                             4.6 for a mass of 4600 g"
                                .into(),
                        ),
                    ));
                }
            };
            out.push(Entry { name: k.name.clone(), value, loc: k.loc });
        }
        Ok(out)
    }

    /// Warnings for `parameters:` overrides [`UNIT_SLIP_FACTOR`] times or more larger or smaller
    /// than the spec's value: a value in the spec's units (mm, g) in a file that is SI; and for
    /// angles beyond a full turn (degrees).
    pub fn unit_warnings(&self, out: &Output) -> Vec<String> {
        let m = &out.derivation.model;
        self.parameters
            .iter()
            .filter_map(|e| {
                let i = m.param_index(&e.name)?;
                let p = &m.params[i];
                Some(match unit_slip(e.value, m, i)? {
                    UnitSlip::FullTurn => format!(
                        "warning: {}:{}: parameters.{} = {} rad is more than a full turn: params files are SI (rad), not degrees",
                        self.file,
                        e.loc.line,
                        e.name,
                        crate::numbers::plain(e.value)
                    ),
                    UnitSlip::Ratio(ratio) => format!(
                        "warning: {}:{}: parameters.{} = {:e} is {} the spec's {:e} (SI): params files are SI (m, kg, kg m^2, N m s/rad, N m/rad), not the spec's units",
                        self.file,
                        e.loc.line,
                        e.name,
                        e.value,
                        times(ratio),
                        p.value
                    ),
                })
            })
            .collect()
    }

    /// Applies the file to a derived spec: parameter values (SI, indexed
    /// like the model's parameters) and the `groups` overrides, every name
    /// checked against the spec.
    pub fn resolve(&self, out: &Output, reg: &Regressor) -> Result<Resolved, Failure> {
        let m = &out.derivation.model;
        let mut values = m.param_values();
        for e in &self.parameters {
            let Some(i) = m.param_index(&e.name) else {
                let hint = suggest(&e.name, m.params.iter().map(|p| p.name.as_str()))
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| "the names are the spec's `parameters:`".into());
                return Err(self.error(
                    e.loc,
                    &format!("parameters.{}", e.name),
                    format!("the spec has no parameter `{}`", e.name),
                    Some(hint),
                ));
            };
            values[i] = e.value;
        }
        // The overridden values must still describe a physical system.
        for v in m.check_values(&values) {
            if let Some(e) =
                self.parameters.iter().rev().find(|e| m.param_index(&e.name).is_some_and(|i| v.params.contains(&i)))
            {
                return Err(self.error(
                    e.loc,
                    &format!("parameters.{}", e.name),
                    format!("this value violates {v}"),
                    None,
                ));
            }
        }
        let mut groups = Vec::new();
        for e in &self.groups {
            if reg.column_index(&e.name).is_none() {
                let names: Vec<&str> = reg.columns.iter().map(|c| c.name.as_str()).collect();
                let hint = suggest(&e.name, names.iter().copied())
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| format!("the spec's regressor columns are {}", names.join(", ")));
                return Err(self.error(
                    e.loc,
                    &format!("groups.{}", e.name),
                    format!("the spec has no regressor column `{}`", e.name),
                    Some(hint),
                ));
            }
            groups.push((e.name.clone(), e.value));
        }
        Ok(Resolved { values, groups })
    }
}

/// A params file applied to a spec.
#[derive(Clone, Debug)]
pub struct Resolved {
    /// Parameter values (SI).
    pub values: Vec<f64>,
    /// Column overrides `(name, theta)`.
    pub groups: Vec<(String, f64)>,
}

impl Resolved {
    /// The spec's own values, no overrides.
    pub fn spec(out: &Output) -> Resolved {
        Resolved { values: out.derivation.model.param_values(), groups: Vec::new() }
    }
}

/// Loads `--params` if given and applies it; the spec's values otherwise.
pub fn resolve_optional(out: &Output, params: Option<&Path>) -> Result<(Resolved, Option<ParamsFile>), Failure> {
    match params {
        None => Ok((Resolved::spec(out), None)),
        Some(p) => {
            let pf = ParamsFile::load(p)?;
            if pf.rig.is_some() && !pf.groups.is_empty() {
                // A `rig identify` file: its groups are the rig's effective
                // values, fitted on the head equation together with rig terms
                // this command does not apply.
                eprintln!(
                    "warning: {}: `groups` were fitted by `gyrodyn rig identify` on the head equation together \
                     with rig terms that this command does not apply; they are the rig's effective values and \
                     also replace those columns in the other coordinates' equations (see docs/validation.md)",
                    pf.file
                );
            }
            let reg = Regressor::new(&out.derivation.model, &out.equations);
            // The unit warnings first: they explain an override that `resolve` refuses.
            for w in pf.unit_warnings(out) {
                eprintln!("{w}");
            }
            let resolved = pf.resolve(out, &reg)?;
            // This command does not apply the `rig:` section, but a broken one is still an error
            // (as in `gyrodyn rig`), not silently ignored. Its coordinate is checked when the spec
            // is a rig layout (one head coordinate).
            if pf.rig.is_some() {
                let hm = crate::rigfit::HeadModel::new(out, &resolved.values, &[]).ok();
                crate::rig::rig_params(&pf, hm.as_ref().map(|h| h.coord_name.as_str()), &reg)?;
            }
            Ok((resolved, Some(pf)))
        }
    }
}

/// Why a torque at state `st` is not finite, for the error that names the row: the parameter
/// values, when the spec's own values give finite torques there (named by where they came from:
/// the params file `params`, the `--set` overrides `set`); else the state or a parameter.
pub fn non_finite_cause(out: &Output, st: &State, params: Option<&std::path::Path>, set: &[String]) -> String {
    let overrides: Vec<String> = params
        .map(|p| format!("--params {}", p.display()))
        .into_iter()
        .chain(set.iter().map(|s| format!("--set {s}")))
        .collect();
    let spec_finite =
        || Torques::new(out, &Resolved::spec(out)).eval(st).is_ok_and(|t| t.iter().all(|x| x.is_finite()));
    if !overrides.is_empty() && spec_finite() {
        format!(
            "the parameter values are too large for f64 arithmetic: with the spec's own values the torques here are finite; check {}",
            overrides.join(" and ")
        )
    } else {
        NON_FINITE_CAUSE.into()
    }
}

/// The cause of a torque that is not finite when nothing narrows it down ([`non_finite_cause`]).
pub const NON_FINITE_CAUSE: &str = "the state or a parameter is too large for f64 arithmetic";

/// Evaluates every `tau_i` at states, honouring column overrides: the plain equations when
/// there are none, the regressor form `Y0 + sum_k theta_k Y_k` otherwise. The polynomials are
/// compiled once into straight-line code ([`Program`], the emitter's Horner form with shared
/// subexpressions; it does not depend on parameter values), which [`Torques::with_values`]
/// shares between designs.
pub struct Torques {
    compiled: std::sync::Arc<Compiled>,
    constants: Vec<f64>,
    /// Per part of an equation: 1, and with overrides each regressor column's `theta_k` (the
    /// params file's where it sets one).
    weights: Vec<f64>,
    /// The program's scratch space, reused between calls (an evaluation is never re-entered).
    scratch: std::cell::RefCell<Scratch>,
}

/// The compiled torques: per coordinate one polynomial, or the regressor's `Y0, Y1, ...` (as many
/// as [`Torques::weights`]).
struct Compiled {
    program: Program,
    coords: usize,
    /// With overrides: the regressor form (its columns' `theta_k` for each design's values).
    regressor: Option<Regressor>,
}

/// Indices of the parameters the torques depend on when the regressor columns named in
/// `groups` are set by a params file: without overrides, those in the plain torques; with them,
/// those in the regressor's remainder and columns and in the coefficient of every column not set.
pub fn params_the_torques_use(out: &Output, groups: &[(String, f64)]) -> std::collections::BTreeSet<usize> {
    let consts = |p: &gyrodyn_deriver::poly::Poly| -> Vec<usize> {
        p.vars().into_iter().filter(|v| v.is_constant()).map(|v| v.index()).collect()
    };
    if groups.is_empty() {
        return out.derivation.tau.iter().flat_map(consts).collect();
    }
    let reg = Regressor::new(&out.derivation.model, &out.equations);
    let mut used: std::collections::BTreeSet<usize> = reg.base.iter().flat_map(consts).collect();
    for c in &reg.columns {
        used.extend(c.polys.iter().flat_map(consts));
        if !groups.iter().any(|(name, _)| *name == c.name) {
            used.extend(consts(&c.theta));
        }
    }
    used
}

impl Torques {
    /// Prepares the evaluation of `out`'s torques with `r` applied.
    pub fn new(out: &Output, r: &Resolved) -> Torques {
        let m = &out.derivation.model;
        let (polys, regressor) = if r.groups.is_empty() {
            (out.derivation.tau.clone(), None)
        } else {
            let reg = Regressor::new(m, &out.equations);
            let polys: Vec<Poly> = (0..reg.equations()).flat_map(|i| reg.equation_polys(i)).collect();
            (polys, Some(reg))
        };
        let compiled = Compiled { program: Program::new(&polys), coords: m.coords.len(), regressor };
        Torques::bound(std::sync::Arc::new(compiled), r)
    }

    /// The same torques at other values `r` (whose groups set the same columns, as each design
    /// of `size` does), sharing the compiled program.
    pub fn with_values(&self, r: &Resolved) -> Torques {
        debug_assert_eq!(r.groups.is_empty(), self.compiled.regressor.is_none(), "torques of another form");
        Torques::bound(self.compiled.clone(), r)
    }

    fn bound(compiled: std::sync::Arc<Compiled>, r: &Resolved) -> Torques {
        let weights = match &compiled.regressor {
            None => vec![1.0],
            Some(reg) => {
                let mut theta = reg.theta_values(&r.values);
                for (name, v) in &r.groups {
                    if let Some(k) = reg.column_index(name) {
                        theta[k] = *v;
                    }
                }
                std::iter::once(1.0).chain(theta).collect()
            }
        };
        Torques { constants: compiled.program.constants(&r.values), compiled, weights, scratch: Default::default() }
    }

    /// The weight of each part of an equation: `[1]` for the plain torques; with a params file
    /// that sets groups, 1 and every regressor column's `theta_k` (the file's where it sets one).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The regressor form the torques are evaluated in, when a params file sets groups.
    pub fn regressor(&self) -> Option<&Regressor> {
        self.compiled.regressor.as_ref()
    }

    /// `tau` at a state; fails when a state vector's length is not the number of coordinates.
    pub fn eval(&self, s: &State) -> Result<Vec<f64>, String> {
        let c = &*self.compiled;
        for (name, v) in [("q", &s.q), ("qd", &s.qd), ("qdd", &s.qdd)] {
            if v.len() != c.coords {
                return Err(format!("{name} has {} entries, the model has {} coordinates", v.len(), c.coords));
            }
        }
        let mut tau = Vec::with_capacity(c.coords);
        let state = (&s.q[..], &s.qd[..], &s.qdd[..]);
        c.program.run_weighted(&self.constants, state, &self.weights, &mut self.scratch.borrow_mut(), &mut tau);
        Ok(tau)
    }
}
