//! Euler–Lagrange for every coordinate, body by body.
//!
//! `tau_i = sum_b [ d/dt(dK_b/dqd_i) - dK_b/dq_i + dP_b/dq_i ] + dR/dqd_i`.
//!
//! Each body's energy involves only the coordinates of its own chain, so the
//! partial derivatives are taken per body (small polynomials) and summed at
//! the end; the whole Lagrangian is never expanded and differentiated. That
//! keeps the work linear in the number of gyroscopes.

use crate::chains::{Chain, build_chains};
use crate::diag::{Diagnostic, Kind};
use crate::energy::{BodyEnergy, elastic, energies, rayleigh};
use crate::kinematics::{BodyKinematics, kinematics};
use crate::model::{Model, Source};
use crate::poly::{Poly, Var};

/// The Euler–Lagrange pieces of one body for one coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Partials {
    /// The coordinate.
    pub coord: usize,
    /// `dK_b/dqd_i` (the body's share of the generalised momentum).
    pub dk_dqd: Poly,
    /// `d/dt (dK_b/dqd_i)`.
    pub ddt_dk_dqd: Poly,
    /// `dK_b/dq_i`.
    pub dk_dq: Poly,
    /// `dP_b/dq_i`.
    pub dp_dq: Poly,
}

/// One body's contribution.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyLagrange {
    /// The body.
    pub body: usize,
    /// One entry per coordinate of the body's chain, in coordinate order.
    pub partials: Vec<Partials>,
}

/// A derivation stopped because an expression outgrew the term limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{what} grew to {terms} terms, over the limit of {limit} (max_terms); raise it with `--max-terms N` if the layout is genuine"
)]
pub struct GrowthError {
    /// Which quantity.
    pub what: String,
    /// Its size.
    pub terms: usize,
    /// The limit.
    pub limit: usize,
    /// The spec key it comes from: the body whose energy grew, or the coordinate whose torque did.
    pub key: Source,
}

impl GrowthError {
    /// The error as a diagnostic of spec `file`, at the key it comes from ([`Kind::Limit`]).
    pub fn diagnostic(&self, file: &str) -> Diagnostic {
        Diagnostic::error(
            file,
            self.key.loc,
            &self.key.path,
            format!("{} grew to {} terms, over the limit of {} terms (max_terms)", self.what, self.terms, self.limit),
        )
        .with_help("raise the limit with `--max-terms N` if the layout is genuine")
        .of_kind(Kind::Limit)
    }
}

/// The whole derivation: every intermediate result, kept for `--steps`.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// The model.
    pub model: Model,
    /// One chain per body.
    pub chains: Vec<Chain>,
    /// One kinematics record per body.
    pub kinematics: Vec<BodyKinematics>,
    /// One energy record per body.
    pub energies: Vec<BodyEnergy>,
    /// Per-body Euler–Lagrange partials.
    pub lagrange: Vec<BodyLagrange>,
    /// The Rayleigh dissipation function.
    pub dissipation: Poly,
    /// The joints' springs' elastic potential `1/2 sum k_i (q_i - rest_i)^2` (zero without springs).
    pub elastic: Poly,
    /// `tau_i` for every coordinate, in order.
    pub tau: Vec<Poly>,
}

impl Derivation {
    /// The total kinetic energy `T`, summed over the bodies.
    pub fn kinetic_energy(&self) -> Poly {
        Poly::sum(self.energies.iter().map(|e| &e.kinetic))
    }

    /// The total potential energy `V`: gravity's, summed over the bodies, plus the springs'.
    pub fn potential_energy(&self) -> Poly {
        &Poly::sum(self.energies.iter().map(|e| &e.potential)) + &self.elastic
    }
}

/// Derives the equations of motion of a model.
pub fn derive(model: Model, max_terms: usize) -> Result<Derivation, GrowthError> {
    let chains = build_chains(&model);
    let revolute = model.revolute();
    let check = |what: &dyn Fn() -> String, source: &Source, p: &Poly| {
        if p.len() > max_terms {
            Err(GrowthError { what: what(), terms: p.len(), limit: max_terms, key: source.clone() })
        } else {
            Ok(())
        }
    };
    let mut kin = Vec::with_capacity(chains.len());
    let mut en = Vec::with_capacity(chains.len());
    let mut lag = Vec::with_capacity(chains.len());
    let n = model.coords.len();
    let mut contributions: Vec<Vec<Poly>> = vec![Vec::new(); n];
    for chain in &chains {
        let k = kinematics(&model, chain);
        let e = energies(&model, &k);
        let body = &model.bodies[chain.body];
        let name = &body.name;
        check(&|| format!("the kinetic energy of body `{name}`"), &body.source, &e.kinetic)?;
        let mut coords = chain.coords();
        coords.sort_unstable();
        coords.dedup();
        let mut partials = Vec::with_capacity(coords.len());
        for &i in &coords {
            let dk_dqd = e.kinetic.partial(Var::vel(i));
            let ddt_dk_dqd = dk_dqd.time_derivative(&revolute);
            let dk_dq = e.kinetic.d_dq(i, revolute[i]);
            let dp_dq = e.potential.d_dq(i, revolute[i]);
            check(
                &|| format!("body `{name}`'s term d/dt(dK/d{}_dot) of the equation of `{0}`", model.coords[i].name),
                &body.source,
                &ddt_dk_dqd,
            )?;
            contributions[i].push(ddt_dk_dqd.clone());
            contributions[i].push(-&dk_dq);
            contributions[i].push(dp_dq.clone());
            partials.push(Partials { coord: i, dk_dqd, ddt_dk_dqd, dk_dq, dp_dq });
        }
        kin.push(k);
        en.push(e);
        lag.push(BodyLagrange { body: chain.body, partials });
    }
    let dissipation = rayleigh(&model);
    let springs = elastic(&model);
    let mut tau = Vec::with_capacity(n);
    for (i, parts) in contributions.iter_mut().enumerate() {
        parts.push(dissipation.partial(Var::vel(i)));
        parts.push(springs.d_dq(i, revolute[i]));
        let t = Poly::sum(parts.iter());
        let c = &model.coords[i];
        check(&|| format!("the torque tau_{} of coordinate `{0}`", c.name), &c.source, &t)?;
        tau.push(t);
    }
    Ok(Derivation { model, chains, kinematics: kin, energies: en, lagrange: lag, dissipation, elastic: springs, tau })
}
