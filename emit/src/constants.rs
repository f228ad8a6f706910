//! `Model::new`'s constants, written through the parameter groups.
//!
//! The Horner form ([`crate::dag`]) hoists every parameter-only coefficient into a constant
//! `k[i]`. Each torque is linear in the regressor's columns `theta_j` (the groups `a_j` and
//! the single parameter monomials such as `I_Wzz`; [`gyrodyn_deriver::regressor`]), and the
//! groups are named so that `P`, `-P` and `2P` share one name; so a constant, the coefficient of
//! some state monomial, is a rational multiple of one column. A [`Plan`] finds that multiple
//! exactly, and `Model::new` then computes each group it needs once, in the factored form the
//! docs print, and each constant from its group:
//!
//! ```text
//! a2 = m_H*z_H + (m_G + m_W)*(z_C + 2*z_FB + 2*z_S)
//! k[0] = -a2
//! k[2] = 2*a2
//! ```
//!
//! instead of multiplying each constant out (`k[2] = 2*m_H*z_H + 2*m_G*z_C + ...`, every sum of
//! parameters expanded in every product it enters). A constant that is no multiple of a column
//! is written out, as before: of the shipped specs only passive_gimbal's spring energy at rest,
//! `k_alpha*alpha_0^2/2`, which no torque has (the kinetic energy's constants are multiples too).
//! So is one whose column a double cannot hold (coefficients 10^400 apart, where every constant
//! itself fits: tests/specs/wide_group.yaml), or whose factor rounds to no normal double.

use gyrodyn_deriver::poly::Poly;
use gyrodyn_deriver::print::{FactoredTerm, factored_size, factored_terms};
use gyrodyn_deriver::rational::Q;
use gyrodyn_deriver::regressor::{Column, ColumnKind};
use rustc_hash::FxHashMap;

/// How `Model::new` computes its constants.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The group columns (indices into the columns) some constant uses, in column order, with
    /// the factored form each is computed from.
    pub groups: Vec<(usize, Vec<FactoredTerm>)>,
    /// Per constant: the column it is a multiple of and the factor, or `None` when it is no
    /// multiple (or a plain number) and is written out.
    pub multiples: Vec<Option<(usize, Q)>>,
}

impl Plan {
    /// Finds each of `constants` as a multiple of one of `columns`' `theta`s.
    pub fn new(columns: &[Column], constants: &[Poly]) -> Plan {
        // The first column of each primitive polynomial (a repeated one adds nothing).
        // Only columns a double can compute: a group whose terms' coefficients are 10^400 apart
        // (a mass written `1e200*m_a + 1e-200*m_b`) has no form that fits, though every
        // torque's coefficient does, and had been written as `f64::NAN * p.m_a + p.m_b`
        // (helper-72); the constants that would use it are written out instead.
        let mut multiples: FxHashMap<Poly, (usize, Q)> = FxHashMap::default();
        for (j, c) in columns.iter().enumerate().filter(|(_, c)| fits_f64(&c.theta)) {
            let (scale, prim) = c.theta.primitive();
            multiples.entry(prim).or_insert((j, scale));
        }
        let of: Vec<Option<(usize, Q)>> = constants
            .iter()
            .map(|c| {
                if c.as_constant().is_some() {
                    return None;
                }
                let (scale, prim) = c.primitive();
                let (j, s) = multiples.get(&prim)?;
                let factor = &scale * &s.recip()?;
                // (A factor that is no normal double, 0 or infinite once rounded, is written out.)
                factor.to_f64().is_normal().then_some((*j, factor))
            })
            .collect();
        let used = used_columns(&of, columns.len());
        let groups = (0..columns.len())
            .filter(|&j| used[j] && matches!(columns[j].kind, ColumnKind::Group(_)))
            .map(|j| (j, factored_terms(&columns[j].theta, 0)))
            .collect();
        Plan { groups, multiples: of }
    }

    /// The polynomials `Model::new` computes from the parameters: the columns the multiples
    /// use (groups, and parameter monomials written inline), and the constants written out.
    pub fn written<'a>(&self, columns: &'a [Column], constants: &'a [Poly]) -> Vec<&'a Poly> {
        let used = used_columns(&self.multiples, columns.len());
        let cols = (0..columns.len()).filter(|&j| used[j]).map(|j| &columns[j].theta);
        let rest = self.multiples.iter().zip(constants).filter(|(c, _)| c.is_none()).map(|(_, k)| k);
        cols.chain(rest).collect()
    }

    /// Monomials the emitted `Model::new` writes: the groups' factored forms, one per multiple,
    /// and the written-out constants' terms.
    pub fn terms(&self, constants: &[Poly]) -> usize {
        let groups: usize = self.groups.iter().map(|(_, f)| factored_size(f)).sum();
        let rest: usize =
            self.multiples.iter().zip(constants).map(|(c, k)| if c.is_some() { 1 } else { k.len() }).sum();
        groups + rest
    }
}

/// Which of `n` columns some multiple uses.
fn used_columns(multiples: &[Option<(usize, Q)>], n: usize) -> Vec<bool> {
    let mut used = vec![false; n];
    for (j, _) in multiples.iter().flatten() {
        used[*j] = true;
    }
    used
}

/// True when every coefficient of `p` is a finite double.
fn fits_f64(p: &Poly) -> bool {
    p.terms().iter().all(|(_, c)| c.to_f64().is_finite())
}

#[cfg(test)]
mod tests {
    use super::Plan;
    use gyrodyn_deriver::poly::{Poly, Var};
    use gyrodyn_deriver::print::{expand_factored, factored_terms};
    use gyrodyn_deriver::rational::Q;
    use gyrodyn_deriver::regressor::{Column, ColumnKind, Regressor};
    use gyrodyn_deriver::{Limits, derive_file};
    use std::path::Path;

    /// Every shipped spec, and the long sum of parameters of the tests.
    fn specs() -> Vec<std::path::PathBuf> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut v: Vec<_> = std::fs::read_dir(root.join("specs"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .collect();
        v.sort();
        v.push(root.join("tests/specs/long_sum.yaml"));
        v
    }

    /// Every constant `Model::new` computes, and the coefficient of every state monomial of
    /// every torque, is found as a multiple of one column but the potential energy's constant
    /// part (a spring's `k alpha_0^2 / 2`, which no torque has); every multiple re-expands to
    /// its constant exactly, and every group's factored form to the group. (The emitted code
    /// computes the constants that way, so this is the exactness of `Model::new`; the
    /// generated-code tests check its numbers.)
    #[test]
    fn every_constant_is_an_exact_multiple_of_a_column() {
        let mut written_out = Vec::new();
        let mut found = 0;
        for spec in specs() {
            let out = derive_file(&spec, &Limits::default()).unwrap();
            let d = &out.derivation;
            let columns = Regressor::new(&d.model, &out.equations).columns;
            let dag = crate::hoist(d).dag;
            let constants: Vec<Poly> = d
                .tau
                .iter()
                .flat_map(|t| t.collect_by(|v| !v.is_constant()))
                .map(|(_, c)| c)
                .chain(dag.constants.iter().cloned())
                .filter(|c| c.as_constant().is_none())
                .collect();
            let plan = Plan::new(&columns, &constants);
            for (c, multiple) in constants.iter().zip(&plan.multiples) {
                match multiple {
                    Some((j, q)) => assert_eq!(&columns[*j].theta.scale(q), c, "{}", spec.display()),
                    None => written_out.push((spec.clone(), c.clone())),
                }
                found += usize::from(multiple.is_some());
            }
            for (j, f) in &plan.groups {
                assert_eq!(&expand_factored(f), &columns[*j].theta, "{}: {}", spec.display(), columns[*j].name);
            }
            for c in &columns {
                assert_eq!(expand_factored(&factored_terms(&c.theta, 0)), c.theta, "{}: {}", spec.display(), c.name);
            }
        }
        assert!(found > 1000, "{found}");
        assert_eq!(written_out.len(), 1, "{written_out:?}");
        assert!(written_out[0].0.ends_with("specs/passive_gimbal.yaml"), "{written_out:?}");
    }

    /// A multiple of a column is found whatever its sign and factor; a polynomial that is no
    /// multiple of one column (a sum of two, the square of a mass), or a plain number, is not.
    #[test]
    fn multiples_are_found_and_nothing_else() {
        let out = derive_file(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_gyro_6dof.yaml"),
            &Limits::default(),
        )
        .unwrap();
        let columns = Regressor::new(&out.derivation.model, &out.equations).columns;
        let q = Q::new(-3, 7).unwrap();
        let probe: Vec<Poly> = columns.iter().map(|c| c.theta.scale(&q)).collect();
        let plan = Plan::new(&columns, &probe);
        for (j, multiple) in plan.multiples.iter().enumerate() {
            assert_eq!(multiple.as_ref(), Some(&(j, q.clone())), "{}", columns[j].name);
        }
        let m = &out.derivation.model;
        let mass = Poly::var(Var::param(m.param_index("m_H").unwrap()));
        let sum = &columns[0].theta + &columns[1].theta;
        let plan = Plan::new(&columns, &[mass.mul(&mass), sum, Poly::int(2)]);
        assert!(plan.multiples.iter().all(Option::is_none), "{:?}", plan.multiples);
        assert!(plan.groups.is_empty());
        // A column whose coefficients have a common factor: `-3 m_H - 6 m_G` is -1/2 times
        // `6 m_H + 12 m_G` (the shipped layouts' groups all have content one).
        let m_g = Poly::var(Var::param(m.param_index("m_G").unwrap()));
        let theta = &mass.scale(&Q::from(6)) + &m_g.scale(&Q::from(12));
        let column = Column { name: "a1".into(), kind: ColumnKind::Group(0), theta, polys: Vec::new() };
        let k = &mass.scale(&Q::from(-3)) + &m_g.scale(&Q::from(-6));
        let plan = Plan::new(std::slice::from_ref(&column), &[k]);
        assert_eq!(plan.multiples, vec![Some((0, Q::new(-1, 2).unwrap()))]);
    }
}
