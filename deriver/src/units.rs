//! Physical dimensions and unit conversion.
//!
//! A spec's plain numbers are in the file's unit system (`units:`; SI by
//! default; the thesis's mm-g-s is allowed); a parameter may instead carry
//! an explicit unit such as `g mm^2` or `m/s^2`. Every number is converted
//! to SI on load — exactly, as a rational, whenever the factor is rational.

use crate::rational::Q;
use std::fmt;

/// A dimension `M^m L^l T^t`. Angles are dimensionless; whether a quantity
/// is an angle is tracked separately by the spec reader.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, Default)]
pub struct Dim {
    /// Mass exponent.
    pub m: i8,
    /// Length exponent.
    pub l: i8,
    /// Time exponent.
    pub t: i8,
}

impl Dim {
    /// Dimensionless.
    pub const NONE: Dim = Dim { m: 0, l: 0, t: 0 };
    /// Mass.
    pub const MASS: Dim = Dim { m: 1, l: 0, t: 0 };
    /// Length.
    pub const LENGTH: Dim = Dim { m: 0, l: 1, t: 0 };
    /// Moment of inertia, kg m^2.
    pub const INERTIA: Dim = Dim { m: 1, l: 2, t: 0 };
    /// Acceleration, m/s^2 (gravity).
    pub const ACCELERATION: Dim = Dim { m: 0, l: 1, t: -2 };
    /// Rotational damping, N m s/rad = kg m^2 / s.
    pub const ROT_DAMPING: Dim = Dim { m: 1, l: 2, t: -1 };
    /// Linear damping, N s/m = kg / s.
    pub const LIN_DAMPING: Dim = Dim { m: 1, l: 0, t: -1 };
    /// Rotational stiffness, N m/rad = kg m^2 / s^2 (the dimension of a torque).
    pub const ROT_STIFFNESS: Dim = Dim { m: 1, l: 2, t: -2 };
    /// Linear stiffness, N/m = kg / s^2.
    pub const LIN_STIFFNESS: Dim = Dim { m: 1, l: 0, t: -2 };
    /// Rate, 1/s (rad/s for angles).
    pub const RATE: Dim = Dim { m: 0, l: 0, t: -1 };

    /// Product of dimensions (saturating: a power beyond ±127, from a unit like `m^9` written
    /// fifteen times, had overflowed; [`parse_unit`] refuses a total power beyond ±20).
    pub fn times(self, o: Dim) -> Dim {
        Dim { m: self.m.saturating_add(o.m), l: self.l.saturating_add(o.l), t: self.t.saturating_add(o.t) }
    }

    /// Integer power (saturating, as [`Dim::times`]).
    pub fn pow(self, k: i8) -> Dim {
        Dim { m: self.m.saturating_mul(k), l: self.l.saturating_mul(k), t: self.t.saturating_mul(k) }
    }

    /// The SI unit as a reader writes it: `N m s/rad` and `N s/m` for damping, `N m/rad` and
    /// `N/m` for stiffness, else the base units (`kg m^2`, `m s^-2`).
    pub fn readable_unit(self) -> String {
        match self {
            Dim::ROT_DAMPING => "N m s/rad".into(),
            Dim::LIN_DAMPING => "N s/m".into(),
            Dim::ROT_STIFFNESS => "N m/rad".into(),
            Dim::LIN_STIFFNESS => "N/m".into(),
            d => d.to_string(),
        }
    }

    /// True for the dimensions [`Dim::name`] has a name for (dimensionless, mass, length, ...).
    pub fn is_named(self) -> bool {
        !self.name().starts_with('[')
    }

    /// A readable name: `mass`, `length`, `moment of inertia`, or the SI unit.
    pub fn name(self) -> String {
        match self {
            Dim::NONE => "dimensionless".into(),
            Dim::MASS => "mass".into(),
            Dim::LENGTH => "length".into(),
            Dim::INERTIA => "moment of inertia".into(),
            Dim::ACCELERATION => "acceleration".into(),
            Dim::ROT_DAMPING => "rotational damping".into(),
            Dim::LIN_DAMPING => "linear damping".into(),
            Dim::ROT_STIFFNESS => "rotational stiffness".into(),
            Dim::LIN_STIFFNESS => "linear stiffness".into(),
            Dim::RATE => "rate".into(),
            d => format!("[{d}]"),
        }
    }
}

impl fmt::Display for Dim {
    /// The SI unit of the dimension, e.g. `kg m^2 s^-1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (sym, e) in [("kg", self.m), ("m", self.l), ("s", self.t)] {
            match e {
                0 => {}
                1 => parts.push(sym.to_string()),
                e => parts.push(format!("{sym}^{e}")),
            }
        }
        if parts.is_empty() { write!(f, "1") } else { write!(f, "{}", parts.join(" ")) }
    }
}

/// The unit system for a file's plain numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnitSystem {
    /// Metres per file length unit.
    pub length: Q,
    /// Kilograms per file mass unit.
    pub mass: Q,
    /// True when plain angle numbers are degrees (else radians).
    pub degrees: bool,
    /// The names, for messages: `(length, mass, angle)`.
    pub names: (String, String, String),
}

impl Default for UnitSystem {
    fn default() -> Self {
        UnitSystem { length: Q::ONE, mass: Q::ONE, degrees: false, names: ("m".into(), "kg".into(), "rad".into()) }
    }
}

impl UnitSystem {
    /// True for plain SI (m, kg, rad).
    pub fn is_si(&self) -> bool {
        self.length.is_one() && self.mass.is_one()
    }

    /// Exact factor converting a file number of dimension `d` to SI.
    pub fn factor(&self, d: Dim) -> Q {
        let pow = |q: &Q, e: i8| q.powi(e as i32).unwrap_or(Q::ONE);
        &pow(&self.mass, d.m) * &pow(&self.length, d.l)
    }

    /// Length unit by name.
    pub fn length_unit(name: &str) -> Option<Q> {
        Some(match name {
            "m" => Q::ONE,
            "cm" => Q::new(1, 100)?,
            "mm" => Q::new(1, 1000)?,
            _ => return None,
        })
    }

    /// Mass unit by name.
    pub fn mass_unit(name: &str) -> Option<Q> {
        Some(match name {
            "kg" => Q::ONE,
            "g" => Q::new(1, 1000)?,
            _ => return None,
        })
    }
}

/// A parsed unit expression: SI scale and dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// SI value of one unit, exactly when rational.
    pub exact: Option<Q>,
    /// SI value of one unit.
    pub scale: f64,
    /// Dimension.
    pub dim: Dim,
    /// True when the unit measures an angle (rad, deg, rev) possibly per time.
    pub angular: bool,
}

/// Whether an angle of `rad` radians is beyond a full turn: in a file or override whose angles
/// are rad, most likely degrees typed as rad (the unit-slip warnings for angles use this).
pub fn beyond_full_turn(rad: f64) -> bool {
    rad.abs() > std::f64::consts::TAU
}

/// The unit atoms understood in explicit units.
pub const UNIT_ATOMS: &[&str] = &["kg", "g", "m", "cm", "mm", "s", "ms", "min", "N", "rad", "deg", "rev", "rpm", "1"];

fn atom(name: &str) -> Option<Unit> {
    let r = |n: i64, d: i64| Q::new(n, d);
    let u = |exact: Option<Q>, dim: Dim| {
        let scale = exact.as_ref().map_or(1.0, Q::to_f64);
        Unit { exact, scale, dim, angular: false }
    };
    let ang = |scale: f64, dim: Dim| Unit { exact: None, scale, dim, angular: true };
    Some(match name {
        "1" => u(Some(Q::ONE), Dim::NONE),
        "kg" => u(Some(Q::ONE), Dim::MASS),
        "g" => u(r(1, 1000), Dim::MASS),
        "m" => u(Some(Q::ONE), Dim::LENGTH),
        "cm" => u(r(1, 100), Dim::LENGTH),
        "mm" => u(r(1, 1000), Dim::LENGTH),
        "s" => u(Some(Q::ONE), Dim { m: 0, l: 0, t: 1 }),
        "ms" => u(r(1, 1000), Dim { m: 0, l: 0, t: 1 }),
        "min" => u(Some(Q::int(60)), Dim { m: 0, l: 0, t: 1 }),
        "N" => u(Some(Q::ONE), Dim { m: 1, l: 1, t: -2 }),
        "rad" => Unit { exact: Some(Q::ONE), scale: 1.0, dim: Dim::NONE, angular: true },
        "deg" => ang(std::f64::consts::PI / 180.0, Dim::NONE),
        "rev" => ang(2.0 * std::f64::consts::PI, Dim::NONE),
        "rpm" => ang(2.0 * std::f64::consts::PI / 60.0, Dim::RATE),
        _ => return None,
    })
}

/// Parses a unit expression: atoms joined by spaces or `*`, one optional
/// `/` (everything after it is in the denominator), and integer powers with
/// `^`: `g mm^2`, `kg*m^2`, `m/s^2`, `N m s/rad`. Every `*` and `/` stands between two units and
/// every `^` is followed by its power: `kg/`, `kg*`, `/kg`, `kg**m`, `kg^` are refused (`kg/` had
/// been read as `kg`, `/kg` as `1/kg`).
pub fn parse_unit(text: &str) -> Result<Unit, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("empty unit".into());
    }
    let shown = crate::diag::shorten(text);
    let mut total = Unit { exact: Some(Q::ONE), scale: 1.0, dim: Dim::NONE, angular: false };
    let mut denom = false;
    // The operator (`*` or `/`) read since the last unit, if any; `None` before the first unit too.
    let mut pending: Option<char> = None;
    let mut seen_unit = false;
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        let Some(c) = rest.chars().next() else { break };
        if c == '*' || c == '/' {
            if !seen_unit {
                let fix = if c == '/' { format!(" (write `1{shown}` for a reciprocal)") } else { String::new() };
                return Err(format!("unit `{shown}` starts with `{c}`: a unit must come before it{fix}"));
            }
            if let Some(p) = pending {
                return Err(format!("unit `{shown}` has `{c}` right after `{p}`: a unit must come between them"));
            }
            if c == '/' {
                if denom {
                    return Err(format!("unit `{shown}` has more than one `/`"));
                }
                denom = true;
            }
            pending = Some(c);
            rest = &rest[1..];
            continue;
        }
        // A factor: an atom, then optionally `^` and an integer power.
        let end = rest.find(|ch: char| ch.is_whitespace() || ch == '*' || ch == '/').unwrap_or(rest.len());
        let tok = &rest[..end];
        rest = &rest[end..];
        let (name, pow) = match tok.split_once('^') {
            Some(("", _)) => {
                return Err(format!("unit `{shown}` has `^` without a unit before it"));
            }
            Some((n, "" | "-" | "+")) => {
                return Err(format!("unit `{shown}` has `^` without an integer power after `{n}` (e.g. `{n}^2`)"));
            }
            Some((n, p)) => (
                n,
                p.parse::<i8>().map_err(|_| format!("bad power `{}` in unit `{shown}`", crate::diag::shorten(p)))?,
            ),
            None => (tok, 1),
        };
        if !(-9..=9).contains(&pow) {
            return Err(format!("power {pow} in unit `{shown}` is out of range"));
        }
        let a = atom(name).ok_or_else(|| {
            let hint = crate::diag::suggest(name, UNIT_ATOMS.iter().copied())
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            format!(
                "unknown unit `{}` in `{shown}`{hint}; known units: {}",
                crate::diag::shorten(name),
                UNIT_ATOMS.join(", ")
            )
        })?;
        seen_unit = true;
        pending = None;
        let p = if denom { -pow } else { pow };
        total.dim = total.dim.times(a.dim.pow(p));
        total.scale *= a.scale.powi(p as i32);
        total.exact = match (total.exact, a.exact) {
            (Some(x), Some(y)) => y.powi(p as i32).map(|yp| &x * &yp),
            _ => None,
        };
        total.angular |= a.angular;
        // (Each power is within ±9, their sum need not be: `m^9` fifteen times.)
        let d = total.dim;
        if [d.m, d.l, d.t].iter().any(|e| e.unsigned_abs() > 20) {
            return Err(format!("unit `{shown}` has a power beyond ±20 of kg, m or s: no physical parameter has"));
        }
    }
    if let Some(p) = pending {
        return Err(format!("unit `{shown}` ends with `{p}`: a unit must follow it"));
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_units_convert_exactly() {
        let u = parse_unit("g mm^2").unwrap();
        assert_eq!(u.dim, Dim::INERTIA);
        assert_eq!(u.exact.unwrap(), Q::new(1, 1_000_000_000).unwrap());
        let g = parse_unit("m/s^2").unwrap();
        assert_eq!(g.dim, Dim::ACCELERATION);
        let b = parse_unit("N m s/rad").unwrap();
        assert_eq!(b.dim, Dim::ROT_DAMPING);
        assert!(b.angular);
        let k = parse_unit("N m/rad").unwrap();
        assert_eq!((k.dim, k.exact), (Dim::ROT_STIFFNESS, Some(Q::ONE)));
        let kdeg = parse_unit("N m/deg").unwrap();
        assert_eq!(kdeg.dim, Dim::ROT_STIFFNESS);
        assert!((kdeg.scale - 180.0 / std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(parse_unit("N/m").unwrap().dim, Dim::LIN_STIFFNESS);
        let rpm = parse_unit("rpm").unwrap();
        assert_eq!(rpm.dim, Dim::RATE);
        assert!((rpm.scale * 11400.0 - 1_193.805_208_364_121_3).abs() < 1e-9);
    }

    #[test]
    fn unit_errors_are_clear() {
        assert!(parse_unit("furlong").unwrap_err().contains("unknown unit `furlong`"));
        assert!(parse_unit("gm").unwrap_err().contains("did you mean"));
        assert!(parse_unit("m/s/s").unwrap_err().contains("more than one"));
        assert!(parse_unit("m^x").unwrap_err().contains("bad power"));
        // Fifteen `m^9` had overflowed the dimension's i8 (a panic in debug builds).
        assert!(parse_unit(&["m^9"; 15].join(" ")).unwrap_err().contains("a power beyond ±20"));
        assert!(parse_unit(&["min^9"; 15].join(" ")).unwrap_err().contains("a power beyond ±20"));
    }

    /// A `*` or `/` with no unit on one side, or a `^` without its power, is refused, naming the
    /// unit's text (`kg/` had been read as `kg`, `kg*` as `kg`, `/kg` as `1/kg`).
    #[test]
    fn dangling_operators_are_refused() {
        for (text, why) in [
            ("kg/", "ends with `/`"),
            ("kg*", "ends with `*`"),
            ("m/s*", "ends with `*`"),
            ("kg//m", "`/` right after `/`"),
            ("kg**m", "`*` right after `*`"),
            ("kg*/m", "`/` right after `*`"),
            ("kg/*m", "`*` right after `/`"),
            ("/kg", "starts with `/`"),
            ("*kg", "starts with `*`"),
            ("kg^", "`^` without an integer power after `kg`"),
            ("kg^-", "`^` without an integer power after `kg`"),
            ("^2", "`^` without a unit before it"),
            ("kg ^2", "`^` without a unit before it"),
        ] {
            let e = parse_unit(text).expect_err(text);
            assert!(e.contains(&format!("unit `{text}`")) && e.contains(why), "{text}: {e}");
        }
        assert!(parse_unit("/kg").unwrap_err().contains("write `1/kg`"));
        // What was accepted before still is, and means the same.
        for (text, dim) in [
            ("kg m^2", Dim::INERTIA),
            ("kg*m^2", Dim::INERTIA),
            ("kg * m^2", Dim::INERTIA),
            (" g  mm^2 ", Dim::INERTIA),
            ("m/s^2", Dim::ACCELERATION),
            ("m / s^2", Dim::ACCELERATION),
            ("m s^-2", Dim::ACCELERATION),
            ("N m s/rad", Dim::ROT_DAMPING),
            ("1/s", Dim::RATE),
            ("1", Dim::NONE),
            ("kg m^+2", Dim::INERTIA),
        ] {
            assert_eq!(parse_unit(text).map(|u| u.dim), Ok(dim), "{text}");
        }
        // A long unit text is shown in part.
        let long = format!("kg{}/", " 1".repeat(100));
        let e = parse_unit(&long).unwrap_err();
        assert!(e.len() < 200 && e.contains("...` ends with `/`"), "{e}");
    }

    #[test]
    fn file_unit_factors() {
        let us = UnitSystem {
            length: UnitSystem::length_unit("mm").unwrap(),
            mass: UnitSystem::mass_unit("g").unwrap(),
            degrees: true,
            names: ("mm".into(), "g".into(), "deg".into()),
        };
        assert_eq!(us.factor(Dim::INERTIA), Q::new(1, 1_000_000_000).unwrap());
        assert_eq!(us.factor(Dim::ACCELERATION), Q::new(1, 1000).unwrap());
    }
}
