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
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The spec is invalid.
    #[error("{0}")]
    Spec(#[from] diag::SpecError),
    /// An expression outgrew the term limit.
    #[error("{0}")]
    Growth(#[from] lagrange::GrowthError),
    /// A coefficient of the equations does not fit in a double (the spec's
    /// numbers are too large for numeric evaluation).
    #[error("{0}")]
    Range(String),
}

/// A finished derivation with its grouped equations.
#[derive(Clone, Debug)]
pub struct Output {
    /// Every intermediate result.
    pub derivation: lagrange::Derivation,
    /// The grouped equations.
    pub equations: equations::Equations,
}

fn finish(model: model::Model, limits: &Limits) -> Result<Output, Error> {
    let derivation = lagrange::derive(model, limits.max_terms)?;
    // Exact rationals can be arbitrarily large; code, CSV and JSON need doubles.
    for (i, tau) in derivation.tau.iter().enumerate() {
        if let Some((m, c)) = tau.terms().iter().find(|(_, c)| !c.to_f64().is_finite()) {
            let name = &derivation.model.coords[i].name;
            let factors: Vec<String> = m.factors().iter().map(|(v, _)| derivation.model.var_name(*v)).collect();
            return Err(Error::Range(format!(
                "a coefficient of tau_{name} (the term in {}) is about 10^{} and does not fit in a double; some number in the spec is far too large",
                if factors.is_empty() { "1".to_string() } else { factors.join("*") },
                c.numer().to_string().len() as i64 - c.denom().to_string().len() as i64
            )));
        }
    }
    let equations = equations::group(&derivation);
    Ok(Output { derivation, equations })
}

/// Reads and derives a spec given as text (`file` names it in diagnostics).
pub fn derive_str(src: &str, file: &str, limits: &Limits) -> Result<Output, Error> {
    finish(spec::parse_spec(src, file, limits)?, limits)
}

/// Reads and derives a spec file.
pub fn derive_file(path: &std::path::Path, limits: &Limits) -> Result<Output, Error> {
    finish(spec::load_spec(path, limits)?, limits)
}
