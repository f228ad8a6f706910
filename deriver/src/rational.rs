//! Exact rational numbers: the coefficient field of every polynomial.
//!
//! [`Q`] keeps small values as a reduced `i64` fraction and promotes to
//! arbitrary precision only when an operation would overflow, so the common
//! coefficients of dynamics (±1, ±2, 1/2, unit-conversion factors) cost no
//! allocation. Invariants: the denominator is positive, numerator and
//! denominator are coprime, and a value that fits the small form is never
//! stored in the big form — so derived `Eq` and `Hash` are value equality.

use num_bigint::{BigInt, Sign};
use num_integer::Integer;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt;

/// An exact rational number.
#[derive(Clone, PartialEq, Eq, Hash)]
pub enum Q {
    /// `n / d` with `d > 0` and `gcd(n, d) = 1`.
    Small(i64, i64),
    /// Arbitrary precision, used only when the value does not fit `Small`.
    Big(Box<(BigInt, BigInt)>),
}

impl Q {
    /// Zero.
    pub const ZERO: Q = Q::Small(0, 1);
    /// One.
    pub const ONE: Q = Q::Small(1, 1);

    /// The integer `n`.
    pub const fn int(n: i64) -> Q {
        Q::Small(n, 1)
    }

    /// `n / d`, reduced. Returns `None` when `d == 0`.
    pub fn new(n: i64, d: i64) -> Option<Q> {
        if d == 0 {
            return None;
        }
        Some(Self::from_i128(n as i128, d as i128))
    }

    fn from_i128(mut n: i128, mut d: i128) -> Q {
        if d < 0 {
            n = -n;
            d = -d;
        }
        let g = n.gcd(&d);
        if g > 1 {
            n /= g;
            d /= g;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Q::Small(n, d),
            _ => Q::Big(Box::new((BigInt::from(n), BigInt::from(d)))),
        }
    }

    fn from_big(mut n: BigInt, mut d: BigInt) -> Q {
        if d.is_negative() {
            n = -n;
            d = -d;
        }
        let g = n.gcd(&d);
        if !g.is_one() && !g.is_zero() {
            n /= &g;
            d /= &g;
        }
        match (n.to_i64(), d.to_i64()) {
            (Some(n), Some(d)) => Q::Small(n, d),
            _ => Q::Big(Box::new((n, d))),
        }
    }

    /// `n / d` from big integers, reduced; `None` when `d` is zero.
    pub fn from_bigints(n: BigInt, d: BigInt) -> Option<Q> {
        if d.is_zero() {
            return None;
        }
        Some(Self::from_big(n, d))
    }

    fn to_big(&self) -> (BigInt, BigInt) {
        match self {
            Q::Small(n, d) => (BigInt::from(*n), BigInt::from(*d)),
            Q::Big(b) => (b.0.clone(), b.1.clone()),
        }
    }

    /// True for zero.
    pub fn is_zero(&self) -> bool {
        matches!(self, Q::Small(0, _))
    }

    /// True for one.
    pub fn is_one(&self) -> bool {
        matches!(self, Q::Small(1, 1))
    }

    /// True for minus one.
    pub fn is_minus_one(&self) -> bool {
        matches!(self, Q::Small(-1, 1))
    }

    /// True when the value is an integer.
    pub fn is_integer(&self) -> bool {
        match self {
            Q::Small(_, d) => *d == 1,
            Q::Big(b) => b.1.is_one(),
        }
    }

    /// -1, 0 or 1.
    pub fn signum(&self) -> i32 {
        match self {
            Q::Small(n, _) => n.signum() as i32,
            Q::Big(b) => match b.0.sign() {
                Sign::Minus => -1,
                Sign::NoSign => 0,
                Sign::Plus => 1,
            },
        }
    }

    /// True when negative.
    pub fn is_negative(&self) -> bool {
        self.signum() < 0
    }

    /// Absolute value.
    pub fn abs(&self) -> Q {
        if self.is_negative() { -self } else { self.clone() }
    }

    /// The small form `(n, d)` if the value has one.
    pub fn as_small(&self) -> Option<(i64, i64)> {
        match self {
            Q::Small(n, d) => Some((*n, *d)),
            Q::Big(_) => None,
        }
    }

    /// The bit lengths of the numerator's magnitude and of the denominator.
    pub fn bits(&self) -> (u64, u64) {
        match self {
            Q::Small(n, d) => {
                (u64::from(64 - n.unsigned_abs().leading_zeros()), u64::from(64 - d.unsigned_abs().leading_zeros()))
            }
            Q::Big(b) => (b.0.bits(), b.1.bits()),
        }
    }

    /// Numerator as a big integer.
    pub fn numer(&self) -> BigInt {
        self.to_big().0
    }

    /// Denominator as a big integer (always positive).
    pub fn denom(&self) -> BigInt {
        self.to_big().1
    }

    /// Multiplicative inverse; `None` for zero.
    pub fn recip(&self) -> Option<Q> {
        if self.is_zero() {
            return None;
        }
        Some(match self {
            Q::Small(n, d) => Self::from_i128(*d as i128, *n as i128),
            Q::Big(b) => Self::from_big(b.1.clone(), b.0.clone()),
        })
    }

    /// Integer power (negative exponents invert); `None` for `0^negative`.
    pub fn powi(&self, e: i32) -> Option<Q> {
        let base = if e < 0 { self.recip()? } else { self.clone() };
        let mut acc = Q::ONE;
        for _ in 0..e.unsigned_abs() {
            acc = &acc * &base;
        }
        Some(acc)
    }

    /// Whether the value is non-zero but below the smallest normal `f64` (2.2e-308), so that
    /// as a double it is 0 or has lost digits.
    pub fn underflows_f64(&self) -> bool {
        !self.is_zero() && self.to_f64().abs() < f64::MIN_POSITIVE
    }

    /// Nearest `f64` (correctly rounded, ties to even).
    pub fn to_f64(&self) -> f64 {
        const EXACT: i64 = 1 << 53;
        if let Q::Small(n, d) = self
            && n.abs() <= EXACT
            && *d <= EXACT
        {
            // Both operands are exact in f64, so one IEEE division rounds correctly.
            return *n as f64 / *d as f64;
        }
        let (n, d) = self.to_big();
        big_ratio_to_f64(&n, &d)
    }

    /// Parses a decimal literal exactly: `12`, `-0.5`, `2384.53`, `1e-3`, `.5`, `+3.`. `None`
    /// for what [`Q::parse_decimal_checked`] refuses.
    pub fn parse_decimal(s: &str) -> Option<Q> {
        Q::parse_decimal_checked(s).ok()
    }

    /// Parses a decimal literal exactly, or says why not: not a decimal literal, more than
    /// [`MAX_DIGITS`] significant digits, or a non-zero value whose magnitude is beyond
    /// `10^±420` (far outside an `f64`, and too costly to build exactly: `1e-5000`,
    /// `1e99999999999`). A zero (`0e-5000`) is zero whatever its exponent. Both bounds are
    /// checked on the text, before any big-integer arithmetic.
    pub fn parse_decimal_checked(s: &str) -> Result<Q, DecimalError> {
        let s = s.trim();
        let (mantissa, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], parse_exponent(&s[i + 1..]).ok_or(DecimalError::Invalid)?),
            None => (s, 0),
        };
        let (neg, digits) = match mantissa.as_bytes().first().ok_or(DecimalError::Invalid)? {
            b'-' => (true, &mantissa[1..]),
            b'+' => (false, &mantissa[1..]),
            _ => (false, mantissa),
        };
        let (int_part, frac_part) = match digits.find('.') {
            Some(i) => (&digits[..i], &digits[i + 1..]),
            None => (digits, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return Err(DecimalError::Invalid);
        }
        let all = format!("{int_part}{frac_part}");
        if !all.bytes().all(|b| b.is_ascii_digit() || b == b'_') {
            return Err(DecimalError::Invalid);
        }
        let all: String = all.chars().filter(|c| *c != '_').collect();
        if all.is_empty() {
            return Err(DecimalError::Invalid);
        }
        // The digits from the first non-zero one to the last one written (trailing zeros count:
        // they are written, and cost as much to read exactly).
        let all = all.trim_start_matches('0');
        if all.is_empty() {
            return Ok(Q::ZERO);
        }
        if all.len() > MAX_DIGITS {
            return Err(DecimalError::TooManyDigits { digits: all.len() });
        }
        let significant = all.len() as i64;
        let scale = exp.saturating_sub(frac_part.chars().filter(|c| *c != '_').count() as i64);
        // The value is in [10^(order-1), 10^order).
        let order = significant.saturating_add(scale);
        if order > 420 {
            return Err(DecimalError::TooLarge);
        }
        if order < -420 {
            return Err(DecimalError::TooSmall);
        }
        let mut n: BigInt = all.parse().map_err(|_| DecimalError::Invalid)?;
        if neg {
            n = -n;
        }
        let ten = BigInt::from(10);
        let (n, d) = if scale >= 0 {
            (n * num_traits::pow(ten, scale as usize), BigInt::one())
        } else {
            (n, num_traits::pow(ten, scale.unsigned_abs() as usize))
        };
        Ok(Self::from_big(n, d))
    }

    /// The exact value of a finite `f64` (every finite double is a dyadic rational).
    pub fn from_f64_exact(x: f64) -> Option<Q> {
        if !x.is_finite() {
            return None;
        }
        if x == 0.0 {
            return Some(Q::ZERO);
        }
        let bits = x.to_bits();
        let sign = if bits >> 63 == 1 { -1 } else { 1 };
        let exp = ((bits >> 52) & 0x7ff) as i32;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if exp == 0 { (frac, -1074) } else { (frac | (1u64 << 52), exp - 1075) };
        let m = BigInt::from(m) * sign;
        Some(if e >= 0 {
            Self::from_big(m << e as usize, BigInt::one())
        } else {
            Self::from_big(m, BigInt::one() << (-e) as usize)
        })
    }
}

/// The most significant digits a decimal literal may have (from its first non-zero digit to its
/// last digit, trailing zeros included). No measurement has more than some 20 (a double holds
/// 17), so 100 leaves room for exact decimals written out by hand or by a program, while a number
/// of 200,000 digits, which had taken 5.8 s in `gyrodyn derive` and 110 s in `derive!()` (exact
/// arithmetic on it), is refused before it is read.
pub const MAX_DIGITS: usize = 100;

/// Why [`Q::parse_decimal_checked`] gives no value.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DecimalError {
    /// Not a decimal literal.
    Invalid,
    /// More than [`MAX_DIGITS`] significant digits.
    TooManyDigits {
        /// How many there are.
        digits: usize,
    },
    /// Non-zero but below `10^-420`: far under the smallest `f64` (2.2e-308).
    TooSmall,
    /// At least `10^420`: far over the largest `f64`.
    TooLarge,
}

/// An exponent `[+-]digits`, saturated (an exponent of 30 digits is as good as infinite here).
fn parse_exponent(s: &str) -> Option<i64> {
    let (neg, digits) = match s.as_bytes().first()? {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let e = digits.parse::<i64>().unwrap_or(i64::MAX / 2).min(i64::MAX / 2);
    Some(if neg { -e } else { e })
}

fn big_ratio_to_f64(n: &BigInt, d: &BigInt) -> f64 {
    if n.is_zero() {
        return 0.0;
    }
    let neg = n.is_negative();
    let a = n.abs();
    let b = d.abs();
    // Scale so the quotient has 54..=55 significant bits, then round by hand.
    let shift = a.bits() as i64 - b.bits() as i64 - 55;
    let (a2, b2) = if shift >= 0 { (a, b << shift as usize) } else { (a << (-shift) as usize, b) };
    let (q, r) = a2.div_rem(&b2);
    let mut q = q.to_u64().unwrap_or(u64::MAX);
    let mut sticky = !r.is_zero();
    let mut e = shift;
    while q >= (1u64 << 54) {
        sticky |= q & 1 == 1;
        q >>= 1;
        e += 1;
    }
    // q has 54 bits: 53 kept + 1 rounding bit.
    let round = q & 1 == 1;
    let mut m = q >> 1;
    e += 1;
    if round && (sticky || m & 1 == 1) {
        m += 1;
        if m == (1u64 << 53) {
            m >>= 1;
            e += 1;
        }
    }
    // Two steps: 2^e alone under- or overflows for |e| > 1023 (`powi(-1024)` is 1/inf = 0)
    // although m * 2^e is a normal double down to 2^-1022.
    let e = e.clamp(-1200, 1200) as i32;
    let v = (m as f64) * 2f64.powi(e / 2) * 2f64.powi(e - e / 2);
    if neg { -v } else { v }
}

impl Default for Q {
    fn default() -> Self {
        Q::ZERO
    }
}

impl From<i64> for Q {
    fn from(n: i64) -> Self {
        Q::Small(n, 1)
    }
}

impl std::ops::Add for &Q {
    type Output = Q;
    fn add(self, o: &Q) -> Q {
        if let (Q::Small(a, b), Q::Small(c, d)) = (self, o) {
            if *b == 1
                && *d == 1
                && let Some(s) = a.checked_add(*c)
            {
                return Q::Small(s, 1);
            }
            let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
            if let (Some(x), Some(y)) = (a.checked_mul(d), c.checked_mul(b))
                && let (Some(n), Some(den)) = (x.checked_add(y), b.checked_mul(d))
            {
                return Q::from_i128(n, den);
            }
        }
        let (a, b) = self.to_big();
        let (c, d) = o.to_big();
        Q::from_big(a * &d + c * &b, b * d)
    }
}

impl std::ops::Mul for &Q {
    type Output = Q;
    fn mul(self, o: &Q) -> Q {
        if let (Q::Small(a, b), Q::Small(c, d)) = (self, o) {
            if *b == 1
                && *d == 1
                && let Some(p) = a.checked_mul(*c)
            {
                return Q::Small(p, 1);
            }
            let (n, den) = (*a as i128 * *c as i128, *b as i128 * *d as i128);
            return Q::from_i128(n, den);
        }
        let (a, b) = self.to_big();
        let (c, d) = o.to_big();
        Q::from_big(a * c, b * d)
    }
}

impl std::ops::Neg for &Q {
    type Output = Q;
    fn neg(self) -> Q {
        match self {
            Q::Small(n, d) => match n.checked_neg() {
                Some(m) => Q::Small(m, *d),
                None => Q::from_i128(-(*n as i128), *d as i128),
            },
            Q::Big(b) => Q::from_big(-b.0.clone(), b.1.clone()),
        }
    }
}

impl std::ops::Neg for Q {
    type Output = Q;
    fn neg(self) -> Q {
        -&self
    }
}

impl std::ops::Sub for &Q {
    type Output = Q;
    fn sub(self, o: &Q) -> Q {
        self + &(-o)
    }
}

impl std::ops::Add for Q {
    type Output = Q;
    fn add(self, o: Q) -> Q {
        &self + &o
    }
}

impl std::ops::Sub for Q {
    type Output = Q;
    fn sub(self, o: Q) -> Q {
        &self - &o
    }
}

impl std::ops::Mul for Q {
    type Output = Q;
    fn mul(self, o: Q) -> Q {
        &self * &o
    }
}

impl PartialOrd for Q {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Q {
    fn cmp(&self, other: &Self) -> Ordering {
        (self - other).signum().cmp(&0)
    }
}

impl fmt::Display for Q {
    /// `3`, `-1/2`: integer or reduced fraction.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Q::Small(n, 1) => write!(f, "{n}"),
            Q::Small(n, d) => write!(f, "{n}/{d}"),
            Q::Big(b) if b.1.is_one() => write!(f, "{}", b.0),
            Q::Big(b) => write!(f, "{}/{}", b.0, b.1),
        }
    }
}

impl Q {
    /// For a message: exact (as [`fmt::Display`]) while numerator and denominator have at most 20
    /// digits, else the value in exponent form to six significant digits (`1e308`, `2e616`,
    /// `-3.33333e-401`), which a double may not even hold; a message is no place for a
    /// 309-digit integer.
    pub fn short_string(&self) -> String {
        let (n, d) = self.to_big();
        let (ns, ds) = (n.magnitude().to_string(), d.to_string());
        if ns.len() <= 20 && ds.len() <= 20 {
            return self.to_string();
        }
        // Leading digits of each, and the power of ten they stand for.
        let lead = |s: &str| -> f64 { s[..s.len().min(17)].parse::<f64>().unwrap_or(1.0) };
        let mut exp = (ns.len() as i64 - ns.len().min(17) as i64) - (ds.len() as i64 - ds.len().min(17) as i64);
        let mut m = lead(&ns) / lead(&ds);
        while m >= 10.0 {
            m /= 10.0;
            exp += 1;
        }
        while m > 0.0 && m < 1.0 {
            m *= 10.0;
            exp -= 1;
        }
        let mut digits = format!("{m:.5}");
        if digits.starts_with("10") {
            // 9.999996 rounded up.
            digits = "1.00000".into();
            exp += 1;
        }
        let digits = digits.trim_end_matches('0').trim_end_matches('.');
        let sign = if n.is_negative() { "-" } else { "" };
        format!("{sign}{digits}e{exp}")
    }
}

impl fmt::Debug for Q {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Q {
        Q::new(n, d).unwrap()
    }

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        assert_eq!(&q(1, 2) + &q(1, 3), q(5, 6));
        assert_eq!(&q(1, 2) - &q(1, 2), Q::ZERO);
        assert_eq!(&q(-2, 4) * &q(4, 3), q(-2, 3));
        assert_eq!(q(6, -4), q(-3, 2));
        assert_eq!(q(3, 7).recip().unwrap(), q(7, 3));
        assert!(Q::ZERO.recip().is_none());
        assert_eq!(q(2, 3).powi(-2).unwrap(), q(9, 4));
    }

    #[test]
    fn overflow_promotes_and_demotes() {
        let big = Q::int(i64::MAX);
        let p = &big * &big;
        assert!(matches!(p, Q::Big(_)));
        let back = &p * &big.recip().unwrap();
        assert_eq!(back, big);
        assert!(matches!(back, Q::Small(..)));
        assert_eq!(&(&big + &Q::ONE) - &Q::ONE, big);
        assert_eq!(-Q::int(i64::MIN), &Q::int(i64::MAX) + &Q::ONE);
    }

    #[test]
    fn decimal_parsing_is_exact() {
        assert_eq!(Q::parse_decimal("2384.53").unwrap(), q(238453, 100));
        assert_eq!(Q::parse_decimal("-0.08").unwrap(), q(-2, 25));
        assert_eq!(Q::parse_decimal("1e-3").unwrap(), q(1, 1000));
        assert_eq!(Q::parse_decimal("1.5E+2").unwrap(), Q::int(150));
        assert_eq!(Q::parse_decimal(".5").unwrap(), q(1, 2));
        assert_eq!(Q::parse_decimal("5.").unwrap(), Q::int(5));
        for bad in ["", "-", ".", "1e", "abc", "1.2.3", "--1", "1e99999"] {
            assert!(Q::parse_decimal(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn f64_conversion_rounds_correctly() {
        // Compare against Rust's correctly rounded decimal parser on values whose
        // exact rational form is known.
        for s in ["0.1", "2.38453", "9.81", "1.383529e-5", "0.000019582420", "1193.8052083641213"] {
            let exact = Q::parse_decimal(s).unwrap();
            assert_eq!(exact.to_f64(), s.parse::<f64>().unwrap(), "{s}");
        }
        let third = q(1, 3);
        assert_eq!(third.to_f64(), 1.0 / 3.0);
        // A value that needs the big path: (10^30 + 1) / 3
        let big = Q::parse_decimal("1000000000000000000000000000001").unwrap();
        let v = &big * &q(1, 3);
        assert_eq!(v.to_f64(), "333333333333333333333333333333.6667".parse::<f64>().unwrap());
        // A big-path value where dividing the two rounded operands is wrong by
        // one ulp: n > i64::MAX, d > 2^53, gcd(n, d) = 1. The expected value is
        // Python's `float(Fraction(n, d))`; naive `n as f64 / d as f64` gives
        // 26.1678721558635.
        let (n, d) = (15_190_200_933_143_598_459u64, 580_490_490_119_575_715u64);
        let v = Q::from_bigints(BigInt::from(n), BigInt::from(d)).unwrap();
        assert!(matches!(v, Q::Big(_)));
        let naive = n as f64 / d as f64;
        assert_eq!(naive, 26.1678721558635);
        assert_eq!(v.to_f64(), 26.167872155863495);
        assert_ne!(v.to_f64(), naive);
        assert_eq!((-v).to_f64(), -26.167872155863495);
        assert_eq!(Q::from_f64_exact(0.1).unwrap().to_f64(), 0.1);
        assert_eq!(Q::from_f64_exact(-3.5).unwrap(), q(-7, 2));
        // Near the ends of the double range (2^e alone would be 0 or inf there).
        for s in ["1e-291", "1e-300", "2.3e-308", "1e300", "1.7e308", "-4.5e-305"] {
            let exact = Q::parse_decimal(s).unwrap();
            assert_eq!(exact.to_f64(), s.parse::<f64>().unwrap(), "{s}");
        }
        for e in (-307..=307).step_by(5) {
            for mant in ["1", "2.2250738585072014", "9.87654321", "-3.3"] {
                let s = format!("{mant}e{e}");
                assert_eq!(Q::parse_decimal(&s).unwrap().to_f64(), s.parse::<f64>().unwrap(), "{s}");
            }
        }
        assert_eq!(Q::parse_decimal("1e-400").unwrap().to_f64(), 0.0);
        assert_eq!(Q::parse_decimal("1e400").unwrap().to_f64(), f64::INFINITY);
    }

    /// An exponent beyond the exact range is not "not a number" (which made the spec reader fall
    /// back to the double, 0 for `1e-5000`): it says which end it is past, and a zero mantissa is
    /// zero whatever its exponent.
    #[test]
    fn decimals_beyond_the_exact_range_say_which_end() {
        use super::DecimalError::*;
        for s in ["1e-5000", "-4e-5000", "0.001e-430", "1e-99999999999999999999999", "7E-1000"] {
            assert_eq!(Q::parse_decimal_checked(s), Err(TooSmall), "{s}");
        }
        for s in ["1e5000", "-2.5e900", "1e99999999999999999999999"] {
            assert_eq!(Q::parse_decimal_checked(s), Err(TooLarge), "{s}");
        }
        for s in ["0e-5000", "0.000e99999", "-0e-9000"] {
            assert_eq!(Q::parse_decimal_checked(s), Ok(Q::ZERO), "{s}");
        }
        for s in ["1e", "e5", "1e-", "1e+-3", "x"] {
            assert_eq!(Q::parse_decimal_checked(s), Err(Invalid), "{s}");
        }
        // Within the range, exactly as before, however the digits and exponent share the scale.
        assert_eq!(Q::parse_decimal_checked("1000e-403").unwrap(), Q::parse_decimal("1e-400").unwrap());
        assert!(Q::parse_decimal_checked("1e-400").unwrap().underflows_f64());
    }

    /// At most `MAX_DIGITS` significant digits, counted from the first non-zero digit to the
    /// last written (trailing zeros count, leading ones do not); beyond, refused from the text
    /// alone, before any big-integer arithmetic (200,000 digits had taken seconds).
    #[test]
    fn decimals_of_more_than_max_digits_are_refused_from_the_text() {
        use super::DecimalError::*;
        let hundred = "1".repeat(MAX_DIGITS);
        assert!(Q::parse_decimal_checked(&hundred).is_ok());
        assert_eq!(Q::parse_decimal_checked(&format!("{hundred}1")), Err(TooManyDigits { digits: 101 }));
        assert_eq!(Q::parse_decimal_checked(&format!("-0.{hundred}0")), Err(TooManyDigits { digits: 101 }));
        assert_eq!(Q::parse_decimal_checked(&format!("{hundred}0e-50")), Err(TooManyDigits { digits: 101 }));
        // Leading zeros are not significant, however many.
        assert_eq!(Q::parse_decimal_checked(&format!("0.{}12", "0".repeat(500))).unwrap_err(), TooSmall);
        assert_eq!(Q::parse_decimal_checked(&format!("{}7", "0".repeat(200_000))), Ok(Q::int(7)));
        assert_eq!(Q::parse_decimal_checked(&format!("0.{}", "0".repeat(200_000))), Ok(Q::ZERO));
        // The thesis's longest decimals are exact.
        assert_eq!(
            Q::parse_decimal("0.1234567890123456789").unwrap(),
            Q::from_bigints(BigInt::from(1_234_567_890_123_456_789u64), BigInt::from(10u64.pow(19))).unwrap()
        );
        let t = std::time::Instant::now();
        for s in [format!("2384.{}", "3".repeat(200_000)), format!("1{}", "0".repeat(200_000))] {
            assert_eq!(Q::parse_decimal_checked(&s), Err(TooManyDigits { digits: s.len() - s.matches('.').count() }));
        }
        assert!(t.elapsed().as_secs_f64() < 0.5, "{:?}", t.elapsed());
    }

    #[test]
    fn short_strings_are_exact_when_short() {
        assert_eq!(q(-3, 4).short_string(), "-3/4");
        assert_eq!(Q::int(11400).short_string(), "11400");
        let big = Q::parse_decimal("1e308").unwrap();
        assert_eq!(big.short_string(), "1e308");
        assert_eq!((&(&big * &big) + &(&big * &big)).short_string(), "2e616");
        assert_eq!(Q::parse_decimal("-1.5e-400").unwrap().short_string(), "-1.5e-400");
        assert_eq!(Q::parse_decimal("9.9999999e30").unwrap().short_string(), "1e31");
        assert_eq!(q(1, 3).short_string(), "1/3");
    }

    #[test]
    fn ordering_and_display() {
        assert!(q(1, 3) < q(1, 2));
        assert!(q(-1, 2) < Q::ZERO);
        assert_eq!(q(-3, 4).to_string(), "-3/4");
        assert_eq!(Q::int(5).to_string(), "5");
    }
}
