//! The core data structure: a sparse multivariate polynomial with exact
//! rational coefficients, in a canonical form.
//!
//! Every quantity in the dynamics of a head carrying gyroscopes is a polynomial
//! in named parameters, prismatic coordinates, velocities, accelerations, and
//! the sine and cosine of each angle (coordinate angles and constant angle
//! parameters). [`Poly`] represents exactly that, and keeps it canonical:
//!
//! * terms are sorted by [`Mono`] and no two terms share a monomial;
//! * no coefficient is zero;
//! * for every angle, `cos` appears with exponent at most 1 — each `cos^2 x`
//!   is rewritten as `1 - sin^2 x`.
//!
//! Every polynomial in `sin x`, `cos x` has exactly one representation
//! `p(sin x) + cos x * q(sin x)` modulo `sin^2 + cos^2 = 1`, so two equal
//! expressions always have identical term lists: equality is `==`, the zero
//! test is `is_empty`, and printing is deterministic.
//!
//! Angles enter only through [`crate::angle::Angle::sin`] / `cos`, which
//! expand sums and multiples of angles exactly; multiples of pi/2 become exact
//! 0 and ±1.

use crate::rational::Q;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use std::fmt;

/// What a [`Var`] stands for. The discriminant orders variables in storage.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
#[repr(u8)]
pub enum VarKind {
    /// A named constant parameter (mass, length, inertia, damping, gravity).
    Param = 0,
    /// Sine of a constant angle parameter.
    SinConst = 1,
    /// Cosine of a constant angle parameter.
    CosConst = 2,
    /// The value of a prismatic coordinate.
    Pos = 3,
    /// Sine of a revolute coordinate.
    Sin = 4,
    /// Cosine of a revolute coordinate.
    Cos = 5,
    /// First time derivative of a coordinate.
    Vel = 6,
    /// Second time derivative of a coordinate.
    Acc = 7,
}

/// A polynomial variable: a kind and an index (into the parameter table for
/// `Param`/`SinConst`/`CosConst`, into the coordinate list otherwise).
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Var(u32);

impl Var {
    const SHIFT: u32 = 24;

    /// Builds a variable from its kind and index.
    pub const fn new(kind: VarKind, index: usize) -> Var {
        Var(((kind as u32) << Self::SHIFT) | (index as u32 & 0x00ff_ffff))
    }
    /// Parameter `i`.
    pub const fn param(i: usize) -> Var {
        Var::new(VarKind::Param, i)
    }
    /// `sin` of coordinate `i`.
    pub const fn sin(i: usize) -> Var {
        Var::new(VarKind::Sin, i)
    }
    /// `cos` of coordinate `i`.
    pub const fn cos(i: usize) -> Var {
        Var::new(VarKind::Cos, i)
    }
    /// Value of prismatic coordinate `i`.
    pub const fn pos(i: usize) -> Var {
        Var::new(VarKind::Pos, i)
    }
    /// Velocity of coordinate `i`.
    pub const fn vel(i: usize) -> Var {
        Var::new(VarKind::Vel, i)
    }
    /// Acceleration of coordinate `i`.
    pub const fn acc(i: usize) -> Var {
        Var::new(VarKind::Acc, i)
    }
    /// `sin` of constant angle parameter `i`.
    pub const fn sin_const(i: usize) -> Var {
        Var::new(VarKind::SinConst, i)
    }
    /// `cos` of constant angle parameter `i`.
    pub const fn cos_const(i: usize) -> Var {
        Var::new(VarKind::CosConst, i)
    }

    /// The kind of the variable.
    pub fn kind(self) -> VarKind {
        match self.0 >> Self::SHIFT {
            0 => VarKind::Param,
            1 => VarKind::SinConst,
            2 => VarKind::CosConst,
            3 => VarKind::Pos,
            4 => VarKind::Sin,
            5 => VarKind::Cos,
            6 => VarKind::Vel,
            _ => VarKind::Acc,
        }
    }

    /// The index within its kind.
    pub fn index(self) -> usize {
        (self.0 & 0x00ff_ffff) as usize
    }

    /// True for parameters and trigonometric functions of constant angles:
    /// the variables that are constant in time.
    pub fn is_constant(self) -> bool {
        matches!(self.kind(), VarKind::Param | VarKind::SinConst | VarKind::CosConst)
    }

    /// For a cosine variable, the matching sine variable.
    fn sine_partner(self) -> Option<Var> {
        match self.kind() {
            VarKind::Cos => Some(Var::sin(self.index())),
            VarKind::CosConst => Some(Var::sin_const(self.index())),
            _ => None,
        }
    }
}

impl fmt::Debug for Var {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}({})", self.kind(), self.index())
    }
}

/// A monomial: variables with positive exponents, sorted by variable.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Mono(SmallVec<[(Var, u16); 8]>);

impl Mono {
    /// The monomial `1`.
    pub fn one() -> Mono {
        Mono(SmallVec::new())
    }

    /// A single variable to a power (`exp > 0`).
    pub fn var(v: Var, exp: u16) -> Mono {
        let mut s = SmallVec::new();
        if exp > 0 {
            s.push((v, exp));
        }
        Mono(s)
    }

    /// Builds a monomial from factors in any order (repeated variables add up).
    pub fn from_factors(factors: impl IntoIterator<Item = (Var, u16)>) -> Mono {
        let mut m = Mono::one();
        for (v, e) in factors {
            m = m.mul(&Mono::var(v, e));
        }
        m
    }

    /// The factors, sorted by variable.
    pub fn factors(&self) -> &[(Var, u16)] {
        &self.0
    }

    /// True for the monomial `1`.
    pub fn is_one(&self) -> bool {
        self.0.is_empty()
    }

    /// Exponent of `v` (0 when absent).
    pub fn exp(&self, v: Var) -> u16 {
        match self.0.binary_search_by(|(w, _)| w.cmp(&v)) {
            Ok(i) => self.0[i].1,
            Err(_) => 0,
        }
    }

    /// Total degree.
    pub fn degree(&self) -> u32 {
        self.0.iter().map(|(_, e)| *e as u32).sum()
    }

    /// Product of two monomials (no trigonometric reduction).
    pub fn mul(&self, o: &Mono) -> Mono {
        let (a, b) = (&self.0, &o.0);
        let mut out = SmallVec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    out.push(b[j]);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    out.push((a[i].0, a[i].1.saturating_add(b[j].1)));
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Mono(out)
    }

    /// Sets the exponent of `v` (removing it when `exp == 0`).
    pub fn with_exp(&self, v: Var, exp: u16) -> Mono {
        let mut s = self.0.clone();
        match s.binary_search_by(|(w, _)| w.cmp(&v)) {
            Ok(i) if exp == 0 => {
                s.remove(i);
            }
            Ok(i) => s[i].1 = exp,
            Err(i) if exp > 0 => s.insert(i, (v, exp)),
            Err(_) => {}
        }
        Mono(s)
    }

    /// Splits into the factors satisfying `pred` and the rest.
    pub fn split(&self, pred: impl Fn(Var) -> bool) -> (Mono, Mono) {
        let mut a = SmallVec::new();
        let mut b = SmallVec::new();
        for &(v, e) in &self.0 {
            if pred(v) {
                a.push((v, e));
            } else {
                b.push((v, e));
            }
        }
        (Mono(a), Mono(b))
    }

    /// First cosine factor with exponent >= 2, if any.
    fn reducible_cos(&self) -> Option<(Var, u16)> {
        self.0.iter().copied().find(|(v, e)| *e >= 2 && matches!(v.kind(), VarKind::Cos | VarKind::CosConst))
    }
}

impl fmt::Debug for Mono {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.0.iter()).finish()
    }
}

/// A polynomial in canonical form (see the module documentation).
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct Poly {
    terms: Vec<(Mono, Q)>,
}

/// Pushes `c * m` onto a list of raw terms, rewriting `cos^2 = 1 - sin^2`.
fn push_reduced(out: &mut Vec<(Mono, Q)>, m: Mono, c: Q) {
    if let Some((cv, e)) = m.reducible_cos() {
        let sv = cv.sine_partner().unwrap_or(cv);
        let base = m.with_exp(cv, e - 2);
        let with_sin = base.mul(&Mono::var(sv, 2));
        push_reduced(out, base, c.clone());
        push_reduced(out, with_sin, -c);
        return;
    }
    out.push((m, c));
}

/// Adds `c * m` to an accumulator, rewriting `cos^2 = 1 - sin^2` on the way.
fn accumulate_reduced(acc: &mut FxHashMap<Mono, Q>, m: Mono, c: Q) {
    if let Some((cv, e)) = m.reducible_cos() {
        // Safe: reducible_cos only returns cosine variables.
        let sv = cv.sine_partner().unwrap_or(cv);
        let base = m.with_exp(cv, e - 2);
        let with_sin = base.mul(&Mono::var(sv, 2));
        accumulate_reduced(acc, base, c.clone());
        accumulate_reduced(acc, with_sin, -c);
        return;
    }
    match acc.get_mut(&m) {
        Some(x) => *x = &*x + &c,
        None => {
            acc.insert(m, c);
        }
    }
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly { terms: Vec::new() }
    }

    /// A constant.
    pub fn constant(c: Q) -> Poly {
        if c.is_zero() { Poly::zero() } else { Poly { terms: vec![(Mono::one(), c)] } }
    }

    /// The constant 1.
    pub fn one() -> Poly {
        Poly::constant(Q::ONE)
    }

    /// An integer constant.
    pub fn int(n: i64) -> Poly {
        Poly::constant(Q::int(n))
    }

    /// A single variable.
    pub fn var(v: Var) -> Poly {
        Poly::term(Mono::var(v, 1), Q::ONE)
    }

    /// A single term `c * m` (reduced if `m` holds a squared cosine).
    pub fn term(m: Mono, c: Q) -> Poly {
        let mut acc = FxHashMap::default();
        accumulate_reduced(&mut acc, m, c);
        Poly::from_map(acc)
    }

    /// Builds a canonical polynomial from arbitrary (possibly repeated,
    /// unreduced) terms.
    pub fn from_terms(terms: impl IntoIterator<Item = (Mono, Q)>) -> Poly {
        let mut acc = FxHashMap::default();
        for (m, c) in terms {
            accumulate_reduced(&mut acc, m, c);
        }
        Poly::from_map(acc)
    }

    fn from_map(acc: FxHashMap<Mono, Q>) -> Poly {
        let mut terms: Vec<(Mono, Q)> = acc.into_iter().filter(|(_, c)| !c.is_zero()).collect();
        terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        Poly { terms }
    }

    /// The terms, sorted by monomial.
    pub fn terms(&self) -> &[(Mono, Q)] {
        &self.terms
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Exact zero test.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Alias of [`Poly::is_zero`] for clippy's `len`/`is_empty` convention.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if the polynomial is a constant.
    pub fn as_constant(&self) -> Option<Q> {
        match self.terms.as_slice() {
            [] => Some(Q::ZERO),
            [(m, c)] if m.is_one() => Some(c.clone()),
            _ => None,
        }
    }

    /// Coefficient of monomial `m` (zero when absent).
    pub fn coeff(&self, m: &Mono) -> Q {
        match self.terms.binary_search_by(|(w, _)| w.cmp(m)) {
            Ok(i) => self.terms[i].1.clone(),
            Err(_) => Q::ZERO,
        }
    }

    /// True when no variable other than constants appears.
    pub fn is_time_invariant(&self) -> bool {
        self.terms.iter().all(|(m, _)| m.factors().iter().all(|(v, _)| v.is_constant()))
    }

    /// All variables that appear, sorted.
    pub fn vars(&self) -> Vec<Var> {
        let mut v: Vec<Var> = self.terms.iter().flat_map(|(m, _)| m.factors().iter().map(|(v, _)| *v)).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// The indices of the parameters that appear (`VarKind::Param` variables), ascending.
    pub fn param_indices(&self) -> Vec<usize> {
        self.vars().into_iter().filter(|v| v.kind() == VarKind::Param).map(Var::index).collect()
    }

    /// Multiplies by a rational constant.
    pub fn scale(&self, c: &Q) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        Poly { terms: self.terms.iter().map(|(m, k)| (m.clone(), k * c)).collect() }
    }

    /// Product with a single variable.
    pub fn mul_var(&self, v: Var) -> Poly {
        let m = Mono::var(v, 1);
        // Multiplying by one variable is injective; only a cosine meeting a
        // cosine needs the reduction (and then merging).
        let cosine = matches!(v.kind(), VarKind::Cos | VarKind::CosConst);
        if cosine && self.terms.iter().any(|(t, _)| t.exp(v) > 0) {
            return Poly::from_terms(self.terms.iter().map(|(t, c)| (t.mul(&m), c.clone())));
        }
        let mut terms: Vec<(Mono, Q)> = self.terms.iter().map(|(t, c)| (t.mul(&m), c.clone())).collect();
        terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        Poly { terms }
    }

    /// Product with `c * m`.
    pub fn mul_term(&self, m: &Mono, c: &Q) -> Poly {
        Poly::from_terms(self.terms.iter().map(|(t, k)| (t.mul(m), k * c)))
    }

    /// Product of two polynomials.
    pub fn mul(&self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly::zero();
        }
        let mut raw: Vec<(Mono, Q)> = Vec::with_capacity(self.len() * o.len());
        for (ma, ca) in &self.terms {
            for (mb, cb) in &o.terms {
                push_reduced(&mut raw, ma.mul(mb), ca * cb);
            }
        }
        Poly::from_sorted_merge(raw)
    }

    /// Sorts raw (reduced) terms and merges equal monomials.
    fn from_sorted_merge(mut raw: Vec<(Mono, Q)>) -> Poly {
        raw.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        let mut terms: Vec<(Mono, Q)> = Vec::with_capacity(raw.len());
        for (m, c) in raw {
            match terms.last_mut() {
                Some(last) if last.0 == m => last.1 = &last.1 + &c,
                _ => {
                    if terms.last().is_some_and(|last| last.1.is_zero()) {
                        terms.pop();
                    }
                    terms.push((m, c));
                }
            }
        }
        if terms.last().is_some_and(|t| t.1.is_zero()) {
            terms.pop();
        }
        Poly { terms }
    }

    /// Sum of two polynomials (a linear merge).
    pub fn add(&self, o: &Poly) -> Poly {
        let (a, b) = (&self.terms, &o.terms);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    out.push(a[i].clone());
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    out.push(b[j].clone());
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    let c = &a[i].1 + &b[j].1;
                    if !c.is_zero() {
                        out.push((a[i].0.clone(), c));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Poly { terms: out }
    }

    /// Difference.
    pub fn sub(&self, o: &Poly) -> Poly {
        self.add(&o.neg())
    }

    /// Negation.
    pub fn neg(&self) -> Poly {
        Poly { terms: self.terms.iter().map(|(m, c)| (m.clone(), -c)).collect() }
    }

    /// Non-negative integer power.
    pub fn pow(&self, e: u32) -> Poly {
        let mut acc = Poly::one();
        for _ in 0..e {
            acc = acc.mul(self);
        }
        acc
    }

    /// Sum of many polynomials.
    pub fn sum<'a>(items: impl IntoIterator<Item = &'a Poly>) -> Poly {
        let mut acc = FxHashMap::default();
        for p in items {
            for (m, c) in &p.terms {
                match acc.get_mut(m) {
                    Some(x) => *x = &*x + c,
                    None => {
                        acc.insert(m.clone(), c.clone());
                    }
                }
            }
        }
        Poly::from_map(acc)
    }

    /// Partial derivative with respect to one variable, all others held fixed
    /// (sin and cos of the same angle count as independent here; see
    /// [`Poly::d_dangle`] for the derivative with respect to the angle).
    pub fn partial(&self, v: Var) -> Poly {
        // Lowering one exponent is injective on the monomials containing v
        // and never creates a squared cosine: no merging or reduction needed.
        let mut terms: Vec<(Mono, Q)> = self
            .terms
            .iter()
            .filter_map(|(m, c)| {
                let e = m.exp(v);
                (e > 0).then(|| (m.with_exp(v, e - 1), c * &Q::int(e as i64)))
            })
            .collect();
        terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        Poly { terms }
    }

    /// Derivative with respect to an angle given by its sine and cosine
    /// variables: `d/dx = cos x * d/d(sin x) - sin x * d/d(cos x)`.
    pub fn d_dangle(&self, sin: Var, cos: Var) -> Poly {
        self.partial(sin).mul_var(cos).sub(&self.partial(cos).mul_var(sin))
    }

    /// Partial derivative with respect to coordinate `i` (its value). A
    /// prismatic coordinate is a plain variable (`Var::pos`); a revolute one
    /// enters through its sin/cos and, where a spring acts on it, as the
    /// angle itself (`Var::pos` again), so both parts are differentiated.
    pub fn d_dq(&self, i: usize, revolute: bool) -> Poly {
        let plain = self.partial(Var::pos(i));
        if !revolute {
            return plain;
        }
        let angle = self.d_dangle(Var::sin(i), Var::cos(i));
        if plain.is_zero() { angle } else { &angle + &plain }
    }

    /// Total time derivative by the chain rule:
    /// `sum_i dP/dq_i * qd_i + dP/dqd_i * qdd_i`. Constants have zero rate.
    /// `revolute[i]` gives the kind of coordinate `i`. Accelerations must not
    /// appear in `self` (their derivative is not representable).
    pub fn time_derivative(&self, revolute: &[bool]) -> Poly {
        let mut coords: Vec<usize> = self
            .vars()
            .into_iter()
            .filter(|v| matches!(v.kind(), VarKind::Pos | VarKind::Sin | VarKind::Cos | VarKind::Vel))
            .map(|v| v.index())
            .collect();
        // vars() is sorted by kind first, so the same coordinate can appear
        // under several kinds: sort before removing duplicates.
        coords.sort_unstable();
        coords.dedup();
        let mut parts = Vec::new();
        for i in coords {
            let rev = revolute.get(i).copied().unwrap_or(true);
            let dq = self.d_dq(i, rev);
            if !dq.is_zero() {
                parts.push(dq.mul_var(Var::vel(i)));
            }
            let dqd = self.partial(Var::vel(i));
            if !dqd.is_zero() {
                parts.push(dqd.mul_var(Var::acc(i)));
            }
        }
        Poly::sum(parts.iter())
    }

    /// Replaces variable `v` by polynomial `p`.
    pub fn subst(&self, v: Var, p: &Poly) -> Poly {
        let mut powers: Vec<Poly> = vec![Poly::one()];
        let mut parts = Vec::with_capacity(self.len());
        for (m, c) in &self.terms {
            let e = m.exp(v) as usize;
            if e == 0 {
                parts.push(Poly::term(m.clone(), c.clone()));
                continue;
            }
            while powers.len() <= e {
                let next = powers[powers.len() - 1].mul(p);
                powers.push(next);
            }
            parts.push(powers[e].mul_term(&m.with_exp(v, 0), c));
        }
        Poly::sum(parts.iter())
    }

    /// Numeric value, given a value for every variable.
    pub fn eval(&self, value: &impl Fn(Var) -> f64) -> f64 {
        let mut sum = 0.0;
        let mut comp = 0.0;
        for (m, c) in &self.terms {
            let mut t = c.to_f64();
            for &(v, e) in m.factors() {
                t *= value(v).powi(e as i32);
            }
            // Neumaier summation: the result is accurate to a few ulps of the
            // sum of magnitudes, whatever the order of terms.
            let s = sum + t;
            if sum.abs() >= t.abs() {
                comp += (sum - s) + t;
            } else {
                comp += (t - s) + sum;
            }
            sum = s;
        }
        sum + comp
    }

    /// Groups the terms by the part of each monomial that satisfies `pred`:
    /// returns `(key monomial, coefficient polynomial in the other variables)`
    /// pairs sorted by key.
    pub fn collect_by(&self, pred: impl Fn(Var) -> bool) -> Vec<(Mono, Poly)> {
        let mut groups: FxHashMap<Mono, Vec<(Mono, Q)>> = FxHashMap::default();
        for (m, c) in &self.terms {
            let (key, rest) = m.split(&pred);
            groups.entry(key).or_default().push((rest, c.clone()));
        }
        let mut out: Vec<(Mono, Poly)> = groups
            .into_iter()
            .map(|(k, ts)| {
                let mut terms = ts;
                terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
                (k, Poly { terms })
            })
            .collect();
        out.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        out
    }

    /// The content-normalised form `self = scale * primitive`, where
    /// `primitive` has integer coefficients with gcd 1 and a positive
    /// leading (first-sorted) coefficient. Used to name parameter groups so
    /// that `P`, `-P` and `2P` share one name.
    pub fn primitive(&self) -> (Q, Poly) {
        use num_bigint::BigInt;
        use num_integer::Integer;
        use num_traits::{One, Zero};
        if self.is_zero() {
            return (Q::ZERO, Poly::zero());
        }
        let mut num_gcd = BigInt::zero();
        let mut den_lcm = BigInt::one();
        for (_, c) in &self.terms {
            num_gcd = num_gcd.gcd(&c.numer());
            den_lcm = den_lcm.lcm(&c.denom());
        }
        let mut scale = Q::from_bigints(num_gcd, den_lcm).unwrap_or(Q::ONE);
        if self.terms[0].1.is_negative() {
            scale = -scale;
        }
        let inv = scale.recip().unwrap_or(Q::ONE);
        (scale, self.scale(&inv))
    }
}

impl fmt::Debug for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        for (i, (m, c)) in self.terms.iter().enumerate() {
            if i > 0 {
                write!(f, " + ")?;
            }
            write!(f, "{c}")?;
            for (v, e) in m.factors() {
                write!(f, "*{v:?}^{e}")?;
            }
        }
        Ok(())
    }
}

impl std::ops::Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        Poly::add(self, o)
    }
}

impl std::ops::Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        Poly::sub(self, o)
    }
}

impl std::ops::Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        Poly::mul(self, o)
    }
}

impl std::ops::Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        Poly::neg(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(i: usize) -> Poly {
        Poly::var(Var::sin(i))
    }
    fn c(i: usize) -> Poly {
        Poly::var(Var::cos(i))
    }
    fn p(i: usize) -> Poly {
        Poly::var(Var::param(i))
    }

    #[test]
    fn pythagoras_reduces_to_one() {
        let one = &(&s(0) * &s(0)) + &(&c(0) * &c(0));
        assert_eq!(one, Poly::one());
        // (a s + b c)^2 + (a c - b s)^2 = a^2 + b^2 exactly
        let x = &(&p(0) * &s(1)) + &(&p(1) * &c(1));
        let y = &(&p(0) * &c(1)) - &(&p(1) * &s(1));
        let lhs = &(&x * &x) + &(&y * &y);
        let rhs = &(&p(0) * &p(0)) + &(&p(1) * &p(1));
        assert_eq!(lhs, rhs);
    }

    #[test]
    fn canonical_form_has_cos_degree_at_most_one() {
        let e = c(2).pow(5);
        for (m, _) in e.terms() {
            assert!(m.exp(Var::cos(2)) <= 1);
        }
        // cos^5 = cos (1 - sin^2)^2
        let expect = &c(2) * &(&Poly::one() - &(&s(2) * &s(2))).pow(2);
        assert_eq!(e, expect);
    }

    #[test]
    fn angle_derivatives() {
        // d/dx (sin x cos x) = cos^2 - sin^2 = 1 - 2 sin^2
        let f = &s(0) * &c(0);
        let d = f.d_dq(0, true);
        let expect = &Poly::one() - &(&s(0) * &s(0)).scale(&Q::int(2));
        assert_eq!(d, expect);
    }

    #[test]
    fn time_derivative_chain_rule() {
        // d/dt (p0 * sin(q0) * qd1) = p0 cos(q0) qd0 qd1 + p0 sin(q0) qdd1
        let f = &(&p(0) * &s(0)) * &Poly::var(Var::vel(1));
        let d = f.time_derivative(&[true, true]);
        let e1 = &(&(&p(0) * &c(0)) * &Poly::var(Var::vel(0))) * &Poly::var(Var::vel(1));
        let e2 = &(&p(0) * &s(0)) * &Poly::var(Var::acc(1));
        assert_eq!(d, &e1 + &e2);
        // a coordinate present under several kinds is differentiated once:
        // d/dt (sin(q0) cos(q0) qd0) = (1 - 2 sin^2 q0) qd0^2 + sin q0 cos q0 qdd0
        let g = &(&s(0) * &c(0)) * &Poly::var(Var::vel(0));
        let qd = Poly::var(Var::vel(0));
        let expect = &(&(&Poly::one() - &(&s(0) * &s(0)).scale(&Q::int(2))) * &(&qd * &qd))
            + &(&(&s(0) * &c(0)) * &Poly::var(Var::acc(0)));
        assert_eq!(g.time_derivative(&[true]), expect);
        // prismatic coordinate: d/dt (x^2) = 2 x xd
        let x = Poly::var(Var::pos(0));
        let d = (&x * &x).time_derivative(&[false]);
        assert_eq!(d, (&x * &Poly::var(Var::vel(0))).scale(&Q::int(2)));
    }

    #[test]
    fn substitution_and_eval() {
        let f = &(&p(0) * &p(0)) + &p(1);
        let g = f.subst(Var::param(0), &(&p(2) + &Poly::one()));
        let val = |v: Var| match (v.kind(), v.index()) {
            (VarKind::Param, 1) => 10.0,
            (VarKind::Param, 2) => 2.0,
            _ => 0.0,
        };
        assert_eq!(g.eval(&val), 19.0);
    }

    #[test]
    fn primitive_normalises_sign_and_content() {
        let f = (&p(0) - &p(1)).scale(&Q::new(-4, 3).unwrap());
        let (k, prim) = f.primitive();
        assert_eq!(prim, &p(0) - &p(1));
        assert_eq!(k, Q::new(-4, 3).unwrap());
        assert_eq!(prim.scale(&k), f);
    }

    #[test]
    fn collect_by_splits_state_and_parameters() {
        let f = &(&(&p(0) * &s(0)) * &Poly::var(Var::acc(0))) + &(&p(1) * &Poly::var(Var::acc(0)));
        let g = f.collect_by(|v| !v.is_constant());
        assert_eq!(g.len(), 2);
        let total: Poly = Poly::sum(g.iter().map(|(k, c)| c.mul_term(k, &Q::ONE)).collect::<Vec<_>>().iter());
        assert_eq!(total, f);
    }
}
