//! gyrodyn-deriver: exact equations of motion for a head carrying gyroscopes.
//!
//! A YAML layout (a head with 1–6 degrees of freedom and any number of
//! single-gimbal gyroscopes) becomes exact Euler–Lagrange equations by the
//! thesis's blended DH/Lagrange method. The pipeline, one module per stage
//! (see `ARCHITECTURE.md`):
//!
//! spec ([`spec`]) -> model ([`model`]) -> chains ([`chains`]) ->
//! kinematics ([`kinematics`]) -> energies ([`energy`]) ->
//! Euler–Lagrange ([`lagrange`]) -> equations ([`equations`]) ->
//! emit ([`print`](mod@print), [`report`], [`eval`]).
//!
//! Everything symbolic is a [`poly::Poly`]: a canonical polynomial with
//! exact rational coefficients in parameters, sin/cos of each angle,
//! velocities and accelerations.
//!
//! ```
//! let spec = "
//! gravity: {magnitude: g}
//! parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}
//! head:
//!   dofs: [{coordinate: phi, motion: roll}]
//!   mass: m
//!   com: [0, 0, l]
//!   inertia: [I, I, I]
//! ";
//! let out = gyrodyn_deriver::derive_str(spec, "pendulum.yaml", &Default::default()).unwrap();
//! let text = gyrodyn_deriver::report::equations_text(&out.derivation, &out.equations, gyrodyn_deriver::print::Style::Text);
//! assert!(text.contains("tau_phi = a1*phi_ddot - g*m*l*sin(phi)"), "{text}");
//! ```

pub mod angle;
pub mod chains;
pub mod diag;
pub mod energy;
pub mod equations;
pub mod eval;
pub mod expr;
pub mod geom;
pub mod kinematics;
pub mod lagrange;
pub mod model;
pub mod poly;
pub mod print;
pub mod rational;
pub mod regressor;
pub mod report;
pub mod spec;
pub mod units;
pub mod yaml;

pub use rational::Q;
pub use yaml::Limits;

/// Why a derivation failed.
///
/// Every failure is a [`diag::SpecError`]: those of the derivation itself (an expression over
/// [`Limits::max_terms`], a coefficient beyond a double's range) are diagnostics too, at the spec
/// key they come from (the body whose energy grew, the number that is too large), so that the
/// CLI and `derive!()` show them as they show the spec's errors. Non-exhaustive: match with a
/// catch-all arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The spec is invalid, or its derivation hit a limit
    /// ([`Kind::Limit`](diag::Kind::Limit)) or a number too large for a double.
    #[error("{0}")]
    Spec(#[from] diag::SpecError),
}

/// A finished derivation with its grouped equations.
#[derive(Clone, Debug)]
pub struct Output {
    /// Every intermediate result.
    pub derivation: lagrange::Derivation,
    /// The grouped equations.
    pub equations: equations::Equations,
}

fn finish(model: model::Model, file: &str, limits: &Limits) -> Result<Output, Error> {
    let derivation =
        lagrange::derive(model, limits.max_terms).map_err(|e| diag::SpecError::single(e.diagnostic(file)))?;
    check_range(&derivation, file)?;
    let equations = equations::group(&derivation);
    Ok(Output { derivation, equations })
}

/// Refuses a derivation of spec `file` with a coefficient beyond a double's range: exact
/// rationals can be arbitrarily large, but code, CSV and JSON need doubles. The torques and both
/// energies are checked (the emitted code computes the energies too: a spring's `k rest^2 / 2`
/// overflows where its torque's `k rest` does not, helper-72).
pub fn check_range(derivation: &lagrange::Derivation, file: &str) -> Result<(), diag::SpecError> {
    let beyond = |p: &poly::Poly| p.terms().iter().find(|(_, c)| !c.to_f64().is_finite()).cloned();
    for (i, tau) in derivation.tau.iter().enumerate() {
        if let Some((m, c)) = beyond(tau) {
            let what = format!("tau_{}", derivation.model.coords[i].name);
            return Err(diag::SpecError::single(out_of_range(derivation, file, &what, i, &m, &c)));
        }
    }
    for (what, energy) in
        [("the kinetic energy", derivation.kinetic_energy()), ("the potential energy", derivation.potential_energy())]
    {
        if let Some((m, c)) = beyond(&energy) {
            return Err(diag::SpecError::single(out_of_range(derivation, file, what, 0, &m, &c)));
        }
    }
    Ok(())
}

/// The error for the coefficient `c` of term `m` of `what` (a torque or an energy), beyond a
/// double's range: at the spec key holding the largest number among the model's values (masses,
/// positions, inertias, damping, springs' rest positions, gravity), which is what made it so
/// large, else at coordinate `i`.
fn out_of_range(d: &lagrange::Derivation, file: &str, what: &str, i: usize, m: &poly::Mono, c: &Q) -> diag::Diagnostic {
    let model = &d.model;
    let factors: Vec<String> = m.factors().iter().map(|(v, _)| model.var_name(*v)).collect();
    let term = if factors.is_empty() { "1".to_string() } else { factors.join("*") };
    let magnitude = c.numer().to_string().trim_start_matches('-').len() as i64 - c.denom().to_string().len() as i64;
    let message = format!(
        "a coefficient of {what} (the term in {term}) is about 10^{magnitude}, beyond the range of a 64-bit float (1.8e308): some number in the spec is far too large"
    );
    // The largest coefficient of any value the spec gave, with its key.
    let largest = model
        .constraints
        .iter()
        .flat_map(|k| {
            k.polys().into_iter().flat_map(|p| p.terms().iter().map(|(_, q)| q.to_f64().abs())).map(move |x| (x, k))
        })
        .filter(|(x, _)| x.is_finite() && *x > 0.0)
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match largest {
        Some((x, k)) => diag::Diagnostic::error(file, k.loc, &k.path, message).with_help(format!(
            "the largest number among the spec's values is here ({} in SI units): check its exponent and its unit",
            diag::show_number(x)
        )),
        None => {
            let (loc, path) =
                model.coords.get(i).map_or((diag::Loc::default(), ""), |c| (c.source.loc, &c.source.path));
            diag::Diagnostic::error(file, loc, path, message)
                .with_help("check the exponents and the units of the spec's numbers")
        }
    }
}

/// Reads and derives a spec given as text (`file` names it in diagnostics), on a large stack
/// ([`on_large_stack`]). The spec's warnings are in the output's `derivation.model.warnings`
/// (render one with `diag::render_one(warning, src)`); an error's
/// [`diag::SpecError::render`] shows it with the source line. Numbers from the output:
/// [`eval::Evaluator`].
pub fn derive_str(src: &str, file: &str, limits: &Limits) -> Result<Output, Error> {
    on_large_stack(|| finish(spec::parse_spec(src, file, limits)?, file, limits))
}

/// Reads and derives a spec file, on a large stack ([`on_large_stack`]).
pub fn derive_file(path: &std::path::Path, limits: &Limits) -> Result<Output, Error> {
    on_large_stack(|| finish(spec::load_spec(path, limits)?, &path.display().to_string(), limits))
}

/// The stack [`on_large_stack`] gives the reader and the derivation: 256 MiB, reserved, not
/// committed, so a spec costs only the pages its recursion touches.
pub const LARGE_STACK_BYTES: usize = 256 << 20;

/// Runs `f` on a thread of its own with a [`LARGE_STACK_BYTES`] stack and returns its result
/// (inline if no thread can be started). The YAML reader (serde's deserializer) recurses once per
/// nesting level and the expression code once per term of a flat sum: within the limits
/// (`max_yaml_depth` at most [`yaml::MAX_YAML_DEPTH_CEILING`], `max_expression_chars` at most
/// [`expr::MAX_EXPR_CHARS_CEILING`]) that fits here, but not always on a caller's stack: 300 levels
/// overflowed rustc's, under an unoptimised `derive!()`. A panic in `f` is resumed on the caller.
pub fn on_large_stack<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    let mut f = Some(f);
    let slot = &mut f;
    let spawned = std::thread::scope(|scope| {
        let builder = std::thread::Builder::new().name("gyrodyn-derive".into()).stack_size(LARGE_STACK_BYTES);
        builder
            .spawn_scoped(scope, || slot.take().map(|f| f()))
            .ok()
            .map(|handle| handle.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    });
    match (spawned.flatten(), f) {
        (Some(out), _) => out,
        // No thread could be started: on this stack, then.
        (None, Some(f)) => f(),
        (None, None) => unreachable!("the thread ran `f` and returned its result"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use diag::Kind;

    /// spec/tests.rs's minimal layout with one gyroscope on the crown.
    fn spec() -> String {
        spec::tests::MINIMAL.to_string()
            + "gyroscopes:
  - name: crown
    mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m, inertia: [I, I, I]}
"
    }

    /// The reader and the expression code recurse; at their ceilings they run on
    /// `on_large_stack`'s stack, not the caller's (a test thread's is 2 MiB: a 50,000-term sum and
    /// 254 nested lists had overflowed it).
    #[test]
    fn the_limits_ceilings_fit_the_derivations_stack() {
        let limits = Limits {
            max_yaml_depth: yaml::MAX_YAML_DEPTH_CEILING,
            max_expression_chars: expr::MAX_EXPR_CHARS_CEILING,
            ..Limits::default()
        };
        let long = format!("'m{}'", "+0".repeat(expr::MAX_EXPR_CHARS_CEILING / 2 - 2));
        assert!(long.len() <= expr::MAX_EXPR_CHARS_CEILING);
        let out = derive_str(&spec().replace("mass: m,", &format!("mass: {long},")), "t.yaml", &limits).unwrap();
        assert_eq!(out.derivation.tau, derive_str(&spec(), "t.yaml", &Limits::default()).unwrap().derivation.tau);
        // An angle's expression recurses through fatter frames (helper-55: 30,000 terms in a
        // debug-built derive!() overflowed the large stack, before the ceiling was lowered).
        let zeros = format!("'0{}'", "+0".repeat(expr::MAX_EXPR_CHARS_CEILING / 2 - 2));
        let sprung = spec().replace(
            "gimbal: {coordinate: alpha, axis: y}",
            &format!("gimbal: {{coordinate: alpha, axis: y, stiffness: 1, rest: {zeros}}}"),
        );
        assert!(derive_str(&sprung, "t.yaml", &limits).is_ok());
        let deep = format!("{}x_deep:\n{}1\n", spec(), "- ".repeat(yaml::MAX_YAML_DEPTH_CEILING - 1));
        let d = refusal(&deep, &limits);
        assert!(d.message.contains("unknown key `x_deep`"), "{d}");
        let d = refusal(&format!("{}x_deep:\n{}1\n", spec(), "- ".repeat(3000)), &limits);
        assert!(d.message.contains("nested deeper than 255 levels"), "{d}");
    }

    /// A number an expression reaches beyond a double's range is refused as soon as it appears,
    /// in milliseconds: `(((1e300^8)^8)^8)^8` had taken 37 s of exact arithmetic, `1e200*1e200*m`
    /// had read as a NaN mass and `1e-200*1e-200*l` as a 1e-400 COM (helper-55).
    #[test]
    fn expressions_stay_within_a_doubles_range() {
        let t = std::time::Instant::now();
        for (from, to, says) in [
            ("mass: m,", "mass: 'm*(((1e300^8)^8)^8)^8',", "beyond the range of a 64-bit float"),
            ("mass: m,", "mass: '1e200*1e200*m',", "about 10^399, beyond the range of a 64-bit float"),
            ("mass: m,", "mass: 'm/1e200/1e200',", "closer to zero than a 64-bit float can hold"),
            ("com: [0, 0, l]", "com: [0, 0, '1e-200*1e-200*l']", "closer to zero than a 64-bit float can hold"),
        ] {
            let src = spec().replacen(from, to, 1);
            assert_ne!(src, spec(), "{to}");
            let d = refusal(&src, &Limits::default());
            assert!(d.message.contains(says) && !d.path.is_empty(), "{to}: {d}");
        }
        assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
        // Within the range, exact as before: 1e300 * 1e-300 is one.
        let exact = spec().replacen("mass: m,", "mass: 'm*1e300*1e-300',", 1);
        assert_eq!(
            derive_str(&exact, "t.yaml", &Limits::default()).unwrap().derivation.tau,
            derive_str(&spec(), "t.yaml", &Limits::default()).unwrap().derivation.tau
        );
    }

    /// Sixty gyroscopes sharing one anchored cage and wheel are a layout, not an alias bomb
    /// (serde-saphyr's rule of at most ten aliases per anchor had refused it).
    #[test]
    fn gyroscopes_may_share_anchors() {
        let mut src = spec::tests::MINIMAL.to_string() + "gyroscopes:\n";
        for i in 0..60 {
            let (cage, wheel) = if i == 0 {
                ("&cage {mass: m, inertia: [I, I, I]}", "&wheel {mass: m, inertia: [I, I, I]}")
            } else {
                ("*cage", "*wheel")
            };
            src += &format!(
                "  - name: gyro{i}\n    mount: {{position: [0, 0, l]}}\n    gimbal: {{coordinate: a{i}, axis: y}}\n    spin: {{coordinate: w{i}, axis: z}}\n    cage: {cage}\n    wheel: {wheel}\n"
            );
        }
        let model =
            spec::parse_spec(&src, "t.yaml", &Limits::default()).unwrap_or_else(|e| panic!("{}", e.render(&src)));
        assert_eq!(model.coords.len(), 121);
    }

    fn refusal(src: &str, limits: &Limits) -> diag::Diagnostic {
        match derive_str(src, "t.yaml", limits) {
            Err(Error::Spec(e)) => {
                assert_eq!(e.diagnostics.len(), 1, "{e}");
                e.diagnostics[0].clone()
            }
            Ok(_) => panic!("accepted"),
        }
    }

    /// Term growth in the derivation is a diagnostic at the body whose energy grew, with its line
    /// and the flag that raises the limit (it had been `t.yaml: error: ...`, and `t.yaml:1:` in
    /// `derive!()`).
    #[test]
    fn growth_names_the_body_and_the_limit() {
        let d = refusal(&spec(), &Limits { max_terms: 3, ..Limits::default() });
        assert_eq!((d.path.as_str(), d.line, d.kind), ("gyroscopes[0].wheel", 15, Kind::Limit), "{d}");
        assert!(
            d.message.contains("of body `crown.wheel` grew to")
                && d.message.contains("over the limit of 3 terms (max_terms)"),
            "{d}"
        );
        assert_eq!(d.help.as_deref(), Some("raise the limit with `--max-terms N` if the layout is genuine"));
        // Each body, head and gyroscope parts alike, and each coordinate, knows its key.
        let m = spec::parse_spec(&spec(), "t.yaml", &Limits::default()).unwrap();
        let keys: Vec<(&str, u32)> = m.bodies.iter().map(|b| (b.source.path.as_str(), b.source.loc.line)).collect();
        assert_eq!(keys, [("head", 4), ("gyroscopes[0].cage", 14), ("gyroscopes[0].wheel", 15)]);
        let keys: Vec<(&str, u32)> = m.coords.iter().map(|c| (c.source.path.as_str(), c.source.loc.line)).collect();
        assert_eq!(
            keys,
            [
                ("head.dofs[0].coordinate", 5),
                ("gyroscopes[0].gimbal.coordinate", 12),
                ("gyroscopes[0].spin.coordinate", 13)
            ]
        );
    }

    /// A coefficient beyond a double is a diagnostic at the key of the number behind it (it had
    /// been `t.yaml: error: ...` with no key).
    #[test]
    fn a_coefficient_beyond_a_double_names_the_number_behind_it() {
        let d = refusal(&spec().replace("position: [0, 0, l]", "position: [0, 0, 3e200]"), &Limits::default());
        assert_eq!((d.path.as_str(), d.line, d.kind), ("gyroscopes[0].mount.position", 11, Kind::Input), "{d}");
        assert!(d.message.contains("is about 10^401, beyond the range of a 64-bit float"), "{d}");
        assert!(d.help.as_deref().is_some_and(|h| h.contains("(3e200 in SI units)")), "{d}");
    }
}
