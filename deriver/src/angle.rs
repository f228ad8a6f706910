//! Exact angles: integer combinations of coordinate angles and constant angle
//! parameters plus a whole number of quarter turns.
//!
//! `sin` and `cos` of an [`Angle`] expand angle sums and integer multiples
//! exactly into [`Poly`]; quarter turns give exact 0 and ±1, so a DH offset
//! such as `theta_2 = alpha + pi/2` becomes `cos(theta_2) = -sin(alpha)`
//! with no floating point anywhere.

use crate::poly::{Poly, Var};
use std::fmt;

/// One angle symbol.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum AngleAtom {
    /// A revolute coordinate (index into the model's coordinates).
    Coord(usize),
    /// A constant angle parameter (index into the parameter table).
    Const(usize),
}

impl AngleAtom {
    fn sin_var(self) -> Var {
        match self {
            AngleAtom::Coord(i) => Var::sin(i),
            AngleAtom::Const(i) => Var::sin_const(i),
        }
    }
    fn cos_var(self) -> Var {
        match self {
            AngleAtom::Coord(i) => Var::cos(i),
            AngleAtom::Const(i) => Var::cos_const(i),
        }
    }
}

/// `sum_k n_k * atom_k + quarter_turns * pi/2`, with integer `n_k`.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct Angle {
    atoms: Vec<(AngleAtom, i64)>,
    quarter_turns: i64,
}

impl Angle {
    /// The zero angle.
    pub fn zero() -> Angle {
        Angle::default()
    }

    /// `k * pi/2`.
    pub fn quarter_turns(k: i64) -> Angle {
        Angle { atoms: Vec::new(), quarter_turns: k.rem_euclid(4) }
    }

    /// A single atom.
    pub fn atom(a: AngleAtom) -> Angle {
        Angle { atoms: vec![(a, 1)], quarter_turns: 0 }
    }

    /// A revolute coordinate.
    pub fn coord(i: usize) -> Angle {
        Angle::atom(AngleAtom::Coord(i))
    }

    /// The atoms with their integer multipliers, sorted.
    pub fn atoms(&self) -> &[(AngleAtom, i64)] {
        &self.atoms
    }

    /// The number of quarter turns, in `0..4`.
    pub fn quarters(&self) -> i64 {
        self.quarter_turns
    }

    /// `Some(k)` when the angle is exactly `k * pi/2` (`k` in `0..4`).
    pub fn as_quarter_turns(&self) -> Option<i64> {
        self.atoms.is_empty().then_some(self.quarter_turns)
    }

    /// Multiplier of `atom` (0 when absent).
    pub fn multiplier(&self, atom: AngleAtom) -> i64 {
        self.atoms.iter().find(|(a, _)| *a == atom).map_or(0, |(_, n)| *n)
    }

    /// Sum of two angles.
    pub fn add(&self, o: &Angle) -> Angle {
        let mut atoms = self.atoms.clone();
        for &(a, n) in &o.atoms {
            match atoms.iter_mut().find(|(b, _)| *b == a) {
                Some(x) => x.1 += n,
                None => atoms.push((a, n)),
            }
        }
        atoms.retain(|(_, n)| *n != 0);
        atoms.sort();
        Angle { atoms, quarter_turns: (self.quarter_turns + o.quarter_turns).rem_euclid(4) }
    }

    /// Negation.
    pub fn neg(&self) -> Angle {
        Angle {
            atoms: self.atoms.iter().map(|&(a, n)| (a, -n)).collect(),
            quarter_turns: (-self.quarter_turns).rem_euclid(4),
        }
    }

    /// Integer multiple.
    pub fn times(&self, k: i64) -> Angle {
        let mut out = Angle::zero();
        for _ in 0..k.unsigned_abs() {
            out = out.add(self);
        }
        if k < 0 { out.neg() } else { out }
    }

    /// Exact `(sin, cos)` of the angle.
    pub fn sin_cos(&self) -> (Poly, Poly) {
        let (mut s, mut c) = match self.quarter_turns.rem_euclid(4) {
            0 => (Poly::zero(), Poly::one()),
            1 => (Poly::one(), Poly::zero()),
            2 => (Poly::zero(), Poly::int(-1)),
            _ => (Poly::int(-1), Poly::zero()),
        };
        for &(atom, n) in &self.atoms {
            let (sx, cx) = (Poly::var(atom.sin_var()), Poly::var(atom.cos_var()));
            // sin(n x), cos(n x) by repeated angle addition.
            let (mut sn, mut cn) = (Poly::zero(), Poly::one());
            for _ in 0..n.unsigned_abs() {
                let s2 = &(&sn * &cx) + &(&cn * &sx);
                let c2 = &(&cn * &cx) - &(&sn * &sx);
                sn = s2;
                cn = c2;
            }
            if n < 0 {
                sn = -&sn;
            }
            let s2 = &(&s * &cn) + &(&c * &sn);
            let c2 = &(&c * &cn) - &(&s * &sn);
            s = s2;
            c = c2;
        }
        (s, c)
    }

    /// Exact sine.
    pub fn sin(&self) -> Poly {
        self.sin_cos().0
    }

    /// Exact cosine.
    pub fn cos(&self) -> Poly {
        self.sin_cos().1
    }

    /// Renders the angle with the given atom names (`alpha + pi/2`).
    pub fn display<'a>(&'a self, name: &'a dyn Fn(AngleAtom) -> String) -> impl fmt::Display + 'a {
        AngleDisplay { angle: self, name, latex: false }
    }

    /// Renders the angle in LaTeX with the given atom names.
    pub fn display_latex<'a>(&'a self, name: &'a dyn Fn(AngleAtom) -> String) -> impl fmt::Display + 'a {
        AngleDisplay { angle: self, name, latex: true }
    }
}

struct AngleDisplay<'a> {
    angle: &'a Angle,
    name: &'a dyn Fn(AngleAtom) -> String,
    latex: bool,
}

impl fmt::Display for AngleDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for &(a, n) in &self.angle.atoms {
            let nm = (self.name)(a);
            let sign = if n < 0 { "-" } else { "+" };
            if first {
                if n < 0 {
                    write!(f, "-")?;
                }
            } else {
                write!(f, " {sign} ")?;
            }
            if n.abs() != 1 {
                write!(f, "{}{}", n.abs(), if self.latex { "" } else { "*" })?;
            }
            write!(f, "{nm}")?;
            first = false;
        }
        let pi = if self.latex { "\\pi" } else { "pi" };
        let q = self.angle.quarter_turns;
        // Print the constant part in (-pi, pi]: 3 quarter turns read as -pi/2.
        let (sign, text) = match q {
            0 => ("", String::new()),
            1 => ("+", if self.latex { format!("\\frac{{{pi}}}{{2}}") } else { format!("{pi}/2") }),
            2 => ("+", pi.to_string()),
            _ => ("-", if self.latex { format!("\\frac{{{pi}}}{{2}}") } else { format!("{pi}/2") }),
        };
        if q == 0 {
            if first {
                write!(f, "0")?;
            }
        } else if first {
            write!(f, "{}{text}", if sign == "-" { "-" } else { "" })?;
        } else {
            write!(f, " {sign} {text}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Angle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = |a: AngleAtom| format!("{a:?}");
        write!(f, "{}", self.display(&name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_are_exact() {
        for k in 0..8 {
            let a = Angle::quarter_turns(k);
            let expect = [(0, 1), (1, 0), (0, -1), (-1, 0)][(k % 4) as usize];
            assert_eq!(a.sin(), Poly::int(expect.0));
            assert_eq!(a.cos(), Poly::int(expect.1));
        }
    }

    #[test]
    fn offset_by_quarter_turn() {
        // theta = alpha + pi/2: cos(theta) = -sin(alpha), sin(theta) = cos(alpha)
        let th = Angle::coord(1).add(&Angle::quarter_turns(1));
        assert_eq!(th.cos(), -&Poly::var(Var::sin(1)));
        assert_eq!(th.sin(), Poly::var(Var::cos(1)));
    }

    #[test]
    fn sum_and_double_angle() {
        let a = Angle::coord(0);
        let b = Angle::coord(1);
        let (s0, c0) = (Poly::var(Var::sin(0)), Poly::var(Var::cos(0)));
        let (s1, c1) = (Poly::var(Var::sin(1)), Poly::var(Var::cos(1)));
        assert_eq!(a.add(&b).sin(), &(&s0 * &c1) + &(&c0 * &s1));
        // cos(2a) = cos^2 - sin^2 = 1 - 2 sin^2 in canonical form
        assert_eq!(a.times(2).cos(), &Poly::one() - &(&s0 * &s0).scale(&crate::Q::int(2)));
        // sin(a - a) = 0
        assert!(a.add(&a.neg()).sin().is_zero());
        // sin^2 + cos^2 of a compound angle is exactly 1
        let t = a.times(3).add(&b.neg()).add(&Angle::quarter_turns(3));
        let (s, c) = t.sin_cos();
        assert_eq!(&(&s * &s) + &(&c * &c), Poly::one());
    }

    #[test]
    fn display() {
        let name = |a: AngleAtom| match a {
            AngleAtom::Coord(0) => "alpha".to_string(),
            _ => "x".to_string(),
        };
        let th = Angle::coord(0).add(&Angle::quarter_turns(1));
        assert_eq!(th.display(&name).to_string(), "alpha + pi/2");
        assert_eq!(Angle::quarter_turns(3).display(&name).to_string(), "-pi/2");
        assert_eq!(Angle::zero().display(&name).to_string(), "0");
        assert_eq!(Angle::coord(0).neg().display(&name).to_string(), "-alpha");
    }
}
