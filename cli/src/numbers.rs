//! Numbers in messages and the checks of values against a spec's limits, shared by the
//! commands that read time series (`replay`, `identify`) and states (`eval`).

use gyrodyn_deriver::model::Coordinate;

/// A number to 4 significant digits, for messages.
pub fn sig4(v: f64) -> String {
    significant(v, 4)
}

/// A number to `digits` significant digits: fixed-point from 1e-3 to 1e6, else exponent form.
pub fn significant(v: f64, digits: i32) -> String {
    if v != 0.0 && v.is_finite() && (1e-3..1e6).contains(&v.abs()) {
        let decimals = (digits - 1 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.prec$e}", prec = (digits - 1).max(0) as usize)
    }
}

/// A positive number rounded down to `digits` significant digits and printed so (`155.3` to 2
/// digits is `150`): a bound that must not be exceeded, as a message suggests it.
pub fn significant_floor(v: f64, digits: i32) -> String {
    if !(v.is_finite() && v > 0.0 && digits > 0) {
        return significant(v, digits);
    }
    // The shortest decimal that reads back as `v`, cut to `digits` digits: exact, where scaling by
    // a power of ten had rounded 9.999999999999 up to 10 and 1e-309 to NaN (helper-67).
    let text = format!("{v:e}");
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let kept: String = mantissa.chars().filter(char::is_ascii_digit).take(digits as usize).collect();
    let exponent = exponent.parse::<i32>().unwrap_or(0) - kept.len() as i32 + 1;
    significant(format!("{kept}e{exponent}").parse().unwrap_or(v), digits)
}

/// A number as typed (Rust's shortest round-trip form) unless that would be a long string of
/// digits (magnitudes of 1e16 and more, or below 1e-5): then in exponent form (`1e300`, not 301
/// digits).
pub fn plain(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// A number with `decimals` decimals, as `{:.N}` prints it, unless its integer part would be a
/// long string of digits (1e16 and more): then in exponent form with as many decimals (1e300 is
/// not three hundred digits; a clock's 1.7e9 s stays a time stamp).
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e16 { format!("{v:.decimals$e}") } else { format!("{v:.decimals$}") }
}

/// A number for a data file's cell: Rust's shortest round-trip form (`{}`), which every ordinary
/// value keeps, unless that is longer than 32 characters (1e300, 1e-300: hundreds of zeros), then
/// the same digits in exponent form. Either reads back as the same number.
pub fn cell(v: f64) -> String {
    let s = v.to_string();
    if s.len() > 32 { format!("{v:e}") } else { s }
}

/// [`fixed`] with a sign, `+` or `-`, as `{:+.N}` prints it.
pub fn fixed_signed(v: f64, decimals: usize) -> String {
    let s = fixed(v, decimals);
    if s.starts_with('-') { s } else { format!("+{s}") }
}

/// The value of `values` furthest outside coordinate `c`'s limits, by index, with a note saying
/// so (and, where it is far out, the likely unit slip: degrees given as rad, mm as m); `None`
/// when every value is inside or the coordinate has no limits.
pub fn outside_limits(c: &Coordinate, values: impl Iterator<Item = f64>) -> Option<(usize, String)> {
    let (lo, hi) = c.limits?;
    let beyond = |x: f64| {
        if x < lo {
            lo - x
        } else if x > hi {
            x - hi
        } else {
            0.0
        }
    };
    let (k, x) = values.enumerate().max_by(|a, b| beyond(a.1).total_cmp(&beyond(b.1)))?;
    if beyond(x) <= 0.0 {
        return None;
    }
    let unit = if c.is_revolute() { "rad" } else { "m" };
    let hint = if c.is_revolute() && x.abs() > std::f64::consts::PI {
        " (degrees given as rad? values are SI)"
    } else if !c.is_revolute() && x.abs() > 2.0 {
        " (mm given as m? values are SI)"
    } else {
        ""
    };
    Some((
        k,
        format!(
            "`{}` reaches {} {unit}, outside the spec's limits {}..{} {unit}{hint}",
            c.name,
            sig4(x),
            sig4(lo),
            sig4(hi)
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::{significant, significant_floor};

    /// Small torques keep their digits (0.0000123 N m had printed as 0.000000), large and tiny
    /// ones switch to exponent form, and zero has no sign.
    #[test]
    fn significant_digits_for_any_magnitude() {
        assert_eq!(significant(0.416725, 6), "0.416725");
        assert_eq!(significant(0.0391098, 6), "0.0391098");
        assert_eq!(significant(-1.23e-5, 6), "-1.23000e-5");
        assert_eq!(significant(2.5e7, 4), "2.500e7");
        assert_eq!(significant(-0.0, 6), "0");
        assert_eq!(significant(23.319522, 4), "23.32");
    }

    /// Rounded down, never up: a bound stays a bound.
    #[test]
    fn significant_floor_rounds_down() {
        assert_eq!(significant_floor(155.3, 2), "150");
        assert_eq!(significant_floor(159.99, 2), "150");
        assert_eq!(significant_floor(150.0, 2), "150");
        assert_eq!(significant_floor(0.01239, 2), "0.012");
        assert_eq!(significant_floor(0.012, 2), "0.012");
        assert_eq!(significant_floor(2.5e7, 2), "2.5e7");
        // Just below a unit or a power of ten, and at the ends of the range (helper-67).
        assert_eq!(significant_floor(9.999999999999, 2), "9.9");
        assert_eq!(significant_floor(14.999999999995, 2), "14");
        assert_eq!(significant_floor(99.99999999999999, 2), "99");
        assert_eq!(significant_floor(999999.999999999, 2), "990000");
        assert_eq!(significant_floor(9.99, 2), "9.9");
        assert_eq!(significant_floor(1e-300, 2), "1.0e-300");
        assert_eq!(significant_floor(1.5e-309, 2), "1.5e-309");
        assert_eq!(significant_floor(5e-324, 2), "4.9e-324");
        assert_eq!(significant_floor(f64::MAX, 2), "1.7e308");
    }
}
