//! The regressor form of the equations of motion.
//!
//! Every `tau_i` is linear in its constant factors: the named groups `a_k`
//! and the single parameter monomials printed inline (`I_Wzz`, `b_phi`,
//! `g*m*l`, ...). Collecting the grouped [`Equations`] by factor gives
//!
//! ```text
//! tau_i = Y0_i(state) + sum_k theta_k * Y_ik(state)
//! ```
//!
//! with one column `k` per distinct constant factor (shared by every
//! equation it appears in), `theta_k` its value (a polynomial in the
//! parameters: the group's definition, or the monomial), and `Y_ik` and
//! `Y0_i` polynomials in the state only (sin/cos of the coordinates,
//! prismatic coordinates, velocities, accelerations) with exact rational
//! coefficients. `Y0` holds the terms without a parameter factor (usually
//! none). Because the columns are [`Poly`]s, [`crate::eval::Evaluator`]
//! evaluates them at measured states like any torque.
//!
//! The form is exact: `Y0 + sum theta_k Y_k` re-expands to `tau`
//! ([`Regressor::recombine`]), which the tests check for every spec in
//! `specs/`. It is the starting point for identification: the `theta_k`
//! are what least squares can fit from measured motion and torque (a
//! column that is zero on the data, or proportional to another, cannot be
//! identified).

use crate::equations::{Equations, Factor};
use crate::eval::constant_value;
use crate::model::Model;
use crate::poly::{Mono, Poly};
use crate::print::{Printer, Style};
use crate::rational::Q;

/// What a column's constant factor is.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnKind {
    /// The named group `Equations::groups[k]`.
    Group(usize),
    /// A single parameter monomial (e.g. `I_Wzz`, `b_phi`).
    Params(Mono),
}

/// One regressor column: a constant factor `theta` and its state
/// polynomial in every equation.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// The factor's printed name: the group name (`a3`) or the monomial
    /// (`I_Wzz`, `g*m*l`).
    pub name: String,
    /// Which factor.
    pub kind: ColumnKind,
    /// `theta` as a polynomial in the parameters (constant variables only).
    pub theta: Poly,
    /// `Y_ik` for every equation `i` (zero where the factor does not
    /// appear).
    pub polys: Vec<Poly>,
}

impl Column {
    /// Indices of the equations in which the column is not zero.
    pub fn equations(&self) -> Vec<usize> {
        (0..self.polys.len()).filter(|&i| !self.polys[i].is_zero()).collect()
    }
}

/// The regressor form of a model's equations (see the module
/// documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Regressor {
    /// `Y0_i`: the terms with no constant factor, one per equation.
    pub base: Vec<Poly>,
    /// The columns, in order of first appearance in the grouped equations
    /// (equation by equation, block by block).
    pub columns: Vec<Column>,
}

impl Regressor {
    /// Builds the regressor form from grouped equations of `model`.
    pub fn new(model: &Model, eqs: &Equations) -> Regressor {
        let n = eqs.equations.len();
        let printer = Printer::new(model, Style::Text);
        let mut columns: Vec<Column> = Vec::new();
        let mut base_terms: Vec<Vec<(Mono, Q)>> = vec![Vec::new(); n];
        let mut col_terms: Vec<Vec<Vec<(Mono, Q)>>> = Vec::new();
        for (i, eq) in eqs.equations.iter().enumerate() {
            for block in &eq.blocks {
                for term in &block.terms {
                    let state = term.state.mul(&block.key);
                    let kind = match &term.factor {
                        Factor::One => {
                            base_terms[i].push((state, term.coeff.clone()));
                            continue;
                        }
                        Factor::Group(g) => ColumnKind::Group(*g),
                        Factor::Params(m) => ColumnKind::Params(m.clone()),
                    };
                    let k = match columns.iter().position(|c| c.kind == kind) {
                        Some(k) => k,
                        None => {
                            let (name, theta) = match &kind {
                                ColumnKind::Group(g) => (
                                    eqs.groups.get(*g).map_or_else(|| format!("group{g}"), |x| x.name.clone()),
                                    eqs.groups.get(*g).map_or_else(Poly::zero, |x| x.poly.clone()),
                                ),
                                ColumnKind::Params(m) => {
                                    (printer.mono_factors(m).join("*"), Poly::term(m.clone(), Q::ONE))
                                }
                            };
                            columns.push(Column { name, kind, theta, polys: Vec::new() });
                            col_terms.push(vec![Vec::new(); n]);
                            columns.len() - 1
                        }
                    };
                    col_terms[k][i].push((state, term.coeff.clone()));
                }
            }
        }
        for (c, terms) in columns.iter_mut().zip(col_terms) {
            c.polys = terms.into_iter().map(Poly::from_terms).collect();
        }
        Regressor { base: base_terms.into_iter().map(Poly::from_terms).collect(), columns }
    }

    /// Number of equations.
    pub fn equations(&self) -> usize {
        self.base.len()
    }

    /// The index of the column named `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// The numeric value of every `theta_k` at the parameter values
    /// `params` (SI, indexed like `model.params`).
    pub fn theta_values(&self, params: &[f64]) -> Vec<f64> {
        self.columns.iter().map(|c| c.theta.eval(&|v| constant_value(params, v))).collect()
    }

    /// For equation `i`: `[Y0_i, Y_i1, ..., Y_iK]`, ready for
    /// [`crate::eval::Evaluator::new`] (which then returns the base value and
    /// every column at a state in one pass).
    pub fn equation_polys(&self, i: usize) -> Vec<Poly> {
        let mut v = Vec::with_capacity(self.columns.len() + 1);
        v.push(self.base.get(i).cloned().unwrap_or_default());
        v.extend(self.columns.iter().map(|c| c.polys.get(i).cloned().unwrap_or_default()));
        v
    }

    /// `Y0_i + sum_k theta_k Y_ik` as exact polynomials (in parameters and
    /// state), one per equation: equals the derivation's `tau`.
    pub fn recombine(&self) -> Vec<Poly> {
        (0..self.equations())
            .map(|i| {
                let parts: Vec<Poly> = self.columns.iter().map(|c| c.theta.mul(&c.polys[i])).collect();
                self.base[i].add(&Poly::sum(parts.iter()))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{Evaluator, State};
    use crate::{Limits, derive_file, derive_str};

    fn specs() -> Vec<std::path::PathBuf> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
        let mut v: Vec<_> = std::fs::read_dir(&dir)
            .expect("specs/ exists")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .collect();
        v.sort();
        assert!(!v.is_empty());
        v
    }

    #[test]
    fn recombines_to_tau_exactly_for_every_spec() {
        for path in specs() {
            let out = derive_file(&path, &Limits::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let r = Regressor::new(&out.derivation.model, &out.equations);
            assert_eq!(r.recombine(), out.derivation.tau, "{}", path.display());
            for c in &r.columns {
                assert!(c.theta.is_time_invariant(), "{}: theta {}", path.display(), c.name);
                for p in c.polys.iter().chain(&r.base) {
                    assert!(p.vars().iter().all(|v| !v.is_constant()), "{}: column {}", path.display(), c.name);
                }
                assert!(!c.equations().is_empty());
            }
            // Distinct columns have distinct factors.
            for (i, a) in r.columns.iter().enumerate() {
                assert!(r.columns[i + 1..].iter().all(|b| b.kind != a.kind && b.name != a.name));
            }
        }
    }

    #[test]
    fn numeric_regressor_equals_tau() {
        for path in specs() {
            let out = derive_file(&path, &Limits::default()).unwrap();
            let m = &out.derivation.model;
            let r = Regressor::new(m, &out.equations);
            let p = m.param_values();
            let theta = r.theta_values(&p);
            let ev = Evaluator::new(m, &out.derivation.tau, &p);
            let cols: Vec<Evaluator> =
                (0..r.equations()).map(|i| Evaluator::new(m, &r.equation_polys(i), &p)).collect();
            let n = m.coords.len();
            for k in 0..20 {
                let f = |j: usize, s: f64| ((k * 7 + j * 3) as f64 * 0.37 + s).sin();
                let st = State {
                    q: (0..n).map(|j| f(j, 0.1)).collect(),
                    qd: (0..n).map(|j| 2.0 * f(j, 0.5)).collect(),
                    qdd: (0..n).map(|j| 3.0 * f(j, 0.9)).collect(),
                };
                let tau = ev.eval(&st).unwrap();
                let mag = ev.magnitudes(&st).unwrap();
                for i in 0..n {
                    let y = cols[i].eval(&st).unwrap();
                    let v = y[0] + theta.iter().zip(&y[1..]).map(|(t, c)| t * c).sum::<f64>();
                    assert!((v - tau[i]).abs() <= 1e-12 * mag[i].max(1e-300), "{}: {v} vs {}", path.display(), tau[i]);
                }
            }
        }
    }

    #[test]
    fn single_gyro_columns_are_the_groups_and_inline_parameters() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml");
        let out = derive_file(&path, &Limits::default()).unwrap();
        let r = Regressor::new(&out.derivation.model, &out.equations);
        let mut names: Vec<&str> = r.columns.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        assert_eq!(names, ["I_Wzz", "a1", "a2", "a3", "a4", "a5", "b_alpha", "b_gamma", "b_phi"]);
        assert!(r.base.iter().all(Poly::is_zero));
        let m = &out.derivation.model;
        let pr = Printer::new(m, Style::Text);
        let a3 = r.column_index("a3").unwrap();
        assert_eq!(pr.poly(&r.columns[a3].polys[0]), "-sin(phi)");
        assert_eq!(r.columns[a3].equations(), [0]);
        let iw = r.column_index("I_Wzz").unwrap();
        assert_eq!(r.columns[iw].equations(), [0, 1, 2]);
        let a2 = r.column_index("a2").unwrap();
        assert_eq!(r.columns[a2].equations(), [0, 1]);
        // theta of a group is its definition.
        let p = m.param_values();
        let v = r.theta_values(&p)[a3];
        let val = |n: &str| p[m.param_index(n).unwrap()];
        let expect = val("g") * (val("m_H") * val("z_H") + val("z_G") * (val("m_G") + val("m_W")));
        assert!((v - expect).abs() < 1e-12 * expect.abs());
    }

    #[test]
    fn constant_terms_without_factor_go_to_the_base() {
        // Unit mass and inertia: the coefficient of phi_ddot has no parameter.
        let spec = "
gravity: {magnitude: g}
parameters: {g: 9.81}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: 1
  com: [0, 0, 100]
  inertia: [1, 1, 1]
";
        let out = derive_str(spec, "unit.yaml", &Limits::default()).unwrap();
        let r = Regressor::new(&out.derivation.model, &out.equations);
        assert!(!r.base[0].is_zero());
        assert_eq!(r.recombine(), out.derivation.tau);
        let names: Vec<&str> = r.columns.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["g"]);
    }
}
