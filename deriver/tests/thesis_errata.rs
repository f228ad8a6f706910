//! The thesis's printed single-gyroscope results (Devos 2024, Section 4.2),
//! typed in by hand from the text, compared term by term with the engine.
//!
//! Each assertion states the exact difference between the engine and the
//! thesis; every non-zero difference is an entry of `docs/thesis-errata.md`.

use gyrodyn_deriver::model::Model;
use gyrodyn_deriver::poly::{Poly, Var};
use gyrodyn_deriver::{Limits, Output, derive_file};
use std::path::Path;

struct Sym<'a>(&'a Model);

impl Sym<'_> {
    fn p(&self, n: &str) -> Poly {
        Poly::var(Var::param(self.0.param_index(n).unwrap_or_else(|| panic!("no parameter {n}"))))
    }
    fn q(&self, n: &str) -> usize {
        self.0.coord_index(n).unwrap_or_else(|| panic!("no coordinate {n}"))
    }
    fn s(&self, n: &str) -> Poly {
        Poly::var(Var::sin(self.q(n)))
    }
    fn c(&self, n: &str) -> Poly {
        Poly::var(Var::cos(self.q(n)))
    }
    fn d(&self, n: &str) -> Poly {
        Poly::var(Var::vel(self.q(n)))
    }
    fn dd(&self, n: &str) -> Poly {
        Poly::var(Var::acc(self.q(n)))
    }
}

fn prod(fs: &[&Poly]) -> Poly {
    fs.iter().fold(Poly::one(), |acc, f| &acc * f)
}

fn sum(fs: &[Poly]) -> Poly {
    Poly::sum(fs.iter())
}

fn load() -> Output {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml");
    derive_file(&spec, &Limits::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The body's Euler–Lagrange partials for a coordinate.
fn partials<'a>(o: &'a Output, body: &str, coord: &str) -> &'a gyrodyn_deriver::lagrange::Partials {
    let m = &o.derivation.model;
    let b = m.bodies.iter().position(|b| b.name == body).unwrap_or_else(|| panic!("no body {body}"));
    let c = m.coord_index(coord).unwrap_or_else(|| panic!("no coordinate {coord}"));
    let bl = o.derivation.lagrange.iter().find(|l| l.body == b).expect("body has partials");
    bl.partials.iter().find(|p| p.coord == c).expect("coordinate in chain")
}

#[test]
fn final_equations_4_146_differ_only_by_the_documented_errata() {
    let o = load();
    let x = Sym(&o.derivation.model);
    let two = Poly::int(2);
    let (m_h, y_h, z_h, i_hxx) = (x.p("m_H"), x.p("y_H"), x.p("z_H"), x.p("I_Hxx"));
    let (m_g, y_g, z_g) = (x.p("m_G"), x.p("y_G"), x.p("z_G"));
    let (i_gxx, i_gyy, i_gzz) = (x.p("I_Gxx"), x.p("I_Gyy"), x.p("I_Gzz"));
    let (m_w, i_wxx, i_wzz, g) = (x.p("m_W"), x.p("I_Wxx"), x.p("I_Wzz"), x.p("g"));
    let mgw = &m_g + &m_w;
    // Thesis constants a1..a6 (eq. 4.146).
    let a1 = sum(&[
        prod(&[&m_h, &(&prod(&[&z_h, &z_h]) + &prod(&[&y_h, &y_h]))]),
        prod(&[&mgw, &(&prod(&[&z_g, &z_g]) + &prod(&[&y_g, &y_g]))]),
        i_hxx.clone(),
    ]);
    let a2 = &i_gxx + &i_wxx;
    let a3 = &i_gzz + &i_wzz;
    let a4 = prod(&[&g, &(&prod(&[&m_h, &z_h]) + &prod(&[&mgw, &z_g]))]);
    let a5 = prod(&[&g, &(&prod(&[&m_h, &y_h]) + &prod(&[&mgw, &y_g]))]);
    let a6 = &i_gyy + &i_wxx;
    let (s_a, c_a, s_p, c_p) = (x.s("alpha"), x.c("alpha"), x.s("phi"), x.c("phi"));
    let (pd, ad, gd) = (x.d("phi"), x.d("alpha"), x.d("gamma"));
    let (pdd, add, gdd) = (x.dd("phi"), x.dd("alpha"), x.dd("gamma"));
    let a3m2 = &a3 - &a2;
    // tau_H, eq. 4.137 (4.146's "s^2 alpha-ddot phi-dot" read as in 4.137: s^2 alpha phi-ddot).
    let tau_h = sum(&[
        prod(&[&(&a1 + &a2), &pdd]),
        prod(&[&a3m2, &s_a, &s_a, &pdd]),
        prod(&[&a3m2, &two, &s_a, &c_a, &ad, &pd]),
        prod(&[&i_wxx, &gd, &c_a, &ad]),
        prod(&[&a4, &s_p]).neg(),
        prod(&[&a5, &c_p]),
    ]);
    // tau_G, eq. 4.141 (4.146 drops the dot on phi in the last term).
    let tau_g =
        sum(&[prod(&[&a6, &add]), prod(&[&a3m2, &s_a, &c_a, &pd, &pd]).neg(), prod(&[&i_wzz, &gd, &c_a, &pd]).neg()]);
    // tau_W, eq. 4.145.
    let tau_w = sum(&[prod(&[&i_wzz, &s_a, &pdd]), prod(&[&i_wzz, &c_a, &pd, &ad])]);

    let tau = &o.derivation.tau;
    let (b_phi, b_alpha, b_gamma) = (x.p("b_phi"), x.p("b_alpha"), x.p("b_gamma"));
    // Erratum 1: the gyroscopic coupling in tau_H carries I_Wzz, not I_Wxx.
    // Erratum 2: the thesis sets gamma_ddot = 0, dropping I_Wzz sin(alpha) gamma_ddot.
    // Damping: the thesis derives with R = 0.
    let expect_phi =
        sum(&[prod(&[&(&i_wzz - &i_wxx), &c_a, &ad, &gd]), prod(&[&i_wzz, &s_a, &gdd]), prod(&[&b_phi, &pd])]);
    assert_eq!(&tau[0] - &tau_h, expect_phi);
    assert_eq!(&tau[1] - &tau_g, prod(&[&b_alpha, &ad]));
    // Erratum 2 again: I_Wzz gamma_ddot in tau_W.
    assert_eq!(&tau[2] - &tau_w, &prod(&[&i_wzz, &gdd]) + &prod(&[&b_gamma, &gd]));

    // The printed equations violate power balance even at constant spin:
    // qd . tau_thesis - d/dt(K + P) = (I_Wxx - I_Wzz) cos(alpha) phi_dot alpha_dot gamma_dot.
    let d = &o.derivation;
    let energy = Poly::sum(d.energies.iter().flat_map(|e| [&e.kinetic, &e.potential]));
    let rate = energy.time_derivative(&d.model.revolute());
    let power = sum(&[&pd * &tau_h, &ad * &tau_g, &gd * &tau_w]);
    let excess = (&power - &rate).subst(Var::acc(x.q("gamma")), &Poly::zero());
    assert_eq!(excess, prod(&[&(&i_wxx - &i_wzz), &c_a, &pd, &ad, &gd]));
}

#[test]
fn intermediate_partials_match_except_eq_4_106() {
    let o = load();
    let x = Sym(&o.derivation.model);
    let (m_h, y_h, z_h, i_hxx) = (x.p("m_H"), x.p("y_H"), x.p("z_H"), x.p("I_Hxx"));
    let (m_g, y_g, z_g) = (x.p("m_G"), x.p("y_G"), x.p("z_G"));
    let (i_gxx, i_gyy, i_gzz) = (x.p("I_Gxx"), x.p("I_Gyy"), x.p("I_Gzz"));
    let (m_w, i_wxx, i_wzz, g) = (x.p("m_W"), x.p("I_Wxx"), x.p("I_Wzz"), x.p("g"));
    let (s_a, c_a, s_p, c_p) = (x.s("alpha"), x.c("alpha"), x.s("phi"), x.c("phi"));
    let (pd, ad, gd) = (x.d("phi"), x.d("alpha"), x.d("gamma"));
    let r2 = |a: &Poly, b: &Poly| &(a * a) + &(b * b);
    let c2 = &c_a * &c_a;
    let s2 = &s_a * &s_a;
    // 4.90
    assert_eq!(partials(&o, "head", "phi").dk_dqd, prod(&[&(&prod(&[&m_h, &r2(&z_h, &y_h)]) + &i_hxx), &pd]));
    // 4.98, 4.99, 4.102
    assert_eq!(
        partials(&o, "crown.cage", "phi").dk_dqd,
        &prod(&[&m_g, &r2(&z_g, &y_g), &pd]) + &prod(&[&(&(&i_gxx * &c2) + &(&i_gzz * &s2)), &pd])
    );
    assert_eq!(partials(&o, "crown.cage", "alpha").dk_dqd, &i_gyy * &ad);
    assert_eq!(partials(&o, "crown.cage", "alpha").dk_dq, prod(&[&(&i_gzz - &i_gxx), &s_a, &c_a, &pd, &pd]));
    // 4.106 as printed has I_Wxx gamma_dot sin(alpha); the engine (and the
    // wheel's energy 1/2 I_Wzz (phi_dot sin(alpha) + gamma_dot)^2) give I_Wzz.
    let thesis_4_106 = sum(&[
        prod(&[&m_w, &r2(&z_g, &y_g), &pd]),
        prod(&[&(&(&i_wxx * &c2) + &(&i_wzz * &s2)), &pd]),
        prod(&[&i_wxx, &gd, &s_a]),
    ]);
    assert_eq!(&partials(&o, "crown.wheel", "phi").dk_dqd - &thesis_4_106, prod(&[&(&i_wzz - &i_wxx), &gd, &s_a]));
    // 4.107, 4.108, 4.110
    assert_eq!(partials(&o, "crown.wheel", "alpha").dk_dqd, &i_wxx * &ad);
    assert_eq!(partials(&o, "crown.wheel", "gamma").dk_dqd, &(&i_wzz * &gd) + &prod(&[&i_wzz, &pd, &s_a]));
    assert_eq!(
        partials(&o, "crown.wheel", "alpha").dk_dq,
        &prod(&[&(&i_wzz - &i_wxx), &s_a, &c_a, &pd, &pd]) + &prod(&[&i_wzz, &gd, &pd, &c_a])
    );
    // 4.118, 4.125, 4.132 (wheel COM = cage COM, as the thesis assumes)
    let dp = |m: &Poly, y: &Poly, z: &Poly| prod(&[m, &g, &(&prod(&[z, &s_p]).neg() + &prod(&[y, &c_p]))]);
    assert_eq!(partials(&o, "head", "phi").dp_dq, dp(&m_h, &y_h, &z_h));
    assert_eq!(partials(&o, "crown.cage", "phi").dp_dq, dp(&m_g, &y_g, &z_g));
    assert_eq!(partials(&o, "crown.wheel", "phi").dp_dq, dp(&m_w, &y_g, &z_g));
    // No potential dependence on alpha when the COMs sit on the precession axis.
    assert!(partials(&o, "crown.cage", "alpha").dp_dq.is_zero());
}

#[test]
fn the_thesis_dh_tables_give_the_same_equations() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let a = derive_file(&root.join("single_gyro.yaml"), &Limits::default()).unwrap();
    let b = derive_file(&root.join("single_gyro_dh.yaml"), &Limits::default()).unwrap();
    // Same names in the same order, so the polynomials compare directly.
    assert_eq!(a.derivation.tau, b.derivation.tau);
}
