//! The small expression language of spec values.
//!
//! ```text
//! expr  := term (('+' | '-') term)*
//! term  := unary (('*' | '/') unary)*
//! unary := ('-' | '+') unary | power
//! power := atom ('^' integer)?
//! atom  := number ['deg' | 'rad'] | name | 'pi' | '(' expr ')'
//! ```
//!
//! Scalar fields (lengths, masses, inertias, damping, gravity) evaluate to a
//! [`Poly`] in the parameters; angle fields evaluate to an exact [`Angle`]:
//! an integer combination of angle names plus a whole number of quarter
//! turns (`alpha + pi/2`, `-90deg`, `tilt`).

use crate::angle::{Angle, AngleAtom};
use crate::diag::shorten;
use crate::poly::{Poly, Var};
use crate::rational::{DecimalError, MAX_DIGITS, Q};

/// Longest expression accepted by default, in characters ([`crate::Limits::max_expression_chars`]
/// raises it).
pub const MAX_EXPR_CHARS: usize = 2000;
/// The longest expression any `max_expression_chars` allows (a larger value reads as this). The
/// expression code recurses once per term of a flat sum or product; 20,000 characters is at most
/// 10,000 terms, which [`crate::on_large_stack`]'s stack holds even unoptimised with a wide
/// margin (an angle's sum of 30,000 terms had overflowed it in a debug-built `derive!()`), and
/// so does an 8 MiB main thread should no thread of its own start.
pub const MAX_EXPR_CHARS_CEILING: usize = 20_000;
/// Deepest nesting accepted: parentheses within parentheses, and signs (`--x`), counted together
/// (`-(-(x))` is 4 levels).
pub const MAX_EXPR_DEPTH: usize = 48;
/// Largest power accepted in `x^n`.
pub const MAX_POWER: i32 = 8;
/// Most terms an expression may expand to.
pub const MAX_EXPR_TERMS: usize = 10_000;

/// The most bits the numerator or the denominator of a number in an expression may reach while
/// it is evaluated exactly (about 1,230 digits: a literal has at most 100 significant digits).
pub const MAX_EXPR_BITS: u64 = 4096;

/// Refuses a number an expression reached that no double can hold, or whose exact form outgrew
/// [`MAX_EXPR_BITS`], as soon as it appears: exact arithmetic on it would take seconds to hours
/// (`(((1e300^8)^8)^8)^8` had taken 37 s), and its double would be infinite or zero.
fn check_number(q: &Q) -> Result<(), String> {
    if q.is_zero() {
        return Ok(());
    }
    let (n, d) = q.bits();
    // |q| is within a factor of two of 2^(n - d).
    let log2 = n as i64 - d as i64;
    if log2 > 1025 {
        return Err(format!(
            "the expression reaches a number of about 10^{}, beyond the range of a 64-bit float (1.8e308)",
            (log2 as f64 * std::f64::consts::LOG10_2) as i64
        ));
    }
    if log2 < -1075 {
        return Err(format!(
            "the expression reaches a number of about 10^{}, closer to zero than a 64-bit float can hold (4.9e-324)",
            (log2 as f64 * std::f64::consts::LOG10_2) as i64
        ));
    }
    if n > MAX_EXPR_BITS || d > MAX_EXPR_BITS {
        return Err(format!(
            "the expression's exact value needs more than {MAX_EXPR_BITS} bits (a product or quotient of many numbers?); write the number it comes to"
        ));
    }
    Ok(())
}

/// [`check_number`] on every coefficient of `p`.
fn checked(p: Poly) -> Result<Poly, ExprError> {
    for (_, q) in p.terms() {
        check_number(q)?;
    }
    Ok(p)
}

fn too_big() -> ExprError {
    ExprError::limit(
        0,
        format!(
            "the expression expands to more than {MAX_EXPR_TERMS} terms; introduce a parameter for a common factor"
        ),
    )
}

/// A parsed expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A number, optionally with an angle unit suffix.
    Num(Q, Option<AngleUnit>),
    /// A parameter or coordinate name.
    Name(String),
    /// The constant pi.
    Pi,
    /// Negation.
    Neg(Box<Expr>),
    /// Sum.
    Add(Box<Expr>, Box<Expr>),
    /// Difference.
    Sub(Box<Expr>, Box<Expr>),
    /// Product.
    Mul(Box<Expr>, Box<Expr>),
    /// Quotient.
    Div(Box<Expr>, Box<Expr>),
    /// Integer power.
    Pow(Box<Expr>, i32),
}

/// An angle unit written after a number.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum AngleUnit {
    /// Degrees.
    Deg,
    /// Radians.
    Rad,
}

/// The first number in an expression's text that is non-zero but far too small for an `f64`
/// (`1e-5000` in `"y_H + 1e-5000"`), which [`parse`] refuses as such: the spec reader reports it as
/// it reports `1e-320`, a number under 2.2e-308.
pub fn tiny_literal(text: &str) -> Option<String> {
    scan_literals(text, &|e| e == DecimalError::TooSmall).map(|(s, _)| s)
}

/// What is wrong with the number `text` (as [`Q::parse_decimal_checked`] refuses it), for a
/// message: too small or too large for an `f64`, or too many digits (shown in part).
pub fn literal_message(text: &str, e: DecimalError) -> String {
    // A number shown in part says how long it is.
    let shown = shorten(text);
    let size = if shown == text {
        String::new()
    } else {
        format!(" ({} digits)", text.chars().filter(char::is_ascii_digit).count())
    };
    match e {
        DecimalError::TooSmall => format!("`{shown}`{size} is too small for a 64-bit float (under 2.2e-308)"),
        DecimalError::TooLarge => format!("`{shown}`{size} is too large for a 64-bit float (over 1.8e308)"),
        DecimalError::TooManyDigits { digits } => format!(
            "the number `{shown}` has {digits} significant digits, more than the {MAX_DIGITS} a number in a spec may have"
        ),
        DecimalError::Invalid => format!("`{shown}` is not a number"),
    }
}

/// The help for a number refused as [`literal_message`] says.
pub fn literal_help(e: DecimalError) -> String {
    match e {
        DecimalError::TooSmall => "check the exponent and the unit; if the quantity is negligible write 0".into(),
        DecimalError::TooManyDigits { .. } => "no measurement has that many digits: round it to the digits measured (a double holds 17), or write an exact fraction as an expression such as `'1/3'`".into(),
        DecimalError::TooLarge | DecimalError::Invalid => "check the exponent and the unit".into(),
    }
}

/// The first number in an expression's text that [`Q::parse_decimal_checked`] refuses for its
/// size (too small or too large for an `f64`, or more than [`MAX_DIGITS`] digits), with why.
/// Linear in the text: no number is built.
pub fn bad_literal(text: &str) -> Option<(String, DecimalError)> {
    scan_literals(text, &|e| {
        matches!(e, DecimalError::TooSmall | DecimalError::TooLarge | DecimalError::TooManyDigits { .. })
    })
}

/// The first number in `text` that [`Q::parse_decimal_checked`] refuses for a reason `which`
/// selects.
fn scan_literals(text: &str, which: &dyn Fn(DecimalError) -> bool) -> Option<(String, DecimalError)> {
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let starts_name = c.is_alphabetic() || c == '_';
        if starts_name {
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            continue;
        }
        if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() {
                let ch = chars[i];
                let prev = if i > start { chars[i - 1] } else { ' ' };
                let exp_sign = (ch == '-' || ch == '+') && (prev == 'e' || prev == 'E');
                if ch.is_ascii_digit() || ch == '.' || ch == 'e' || ch == 'E' || exp_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            let s: String = chars[start..i].iter().collect();
            if let Err(e) = Q::parse_decimal_checked(&s)
                && which(e)
            {
                return Some((s, e));
            }
            continue;
        }
        i += 1;
    }
    None
}

/// A parse error with the character offset where it happened.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExprError {
    /// Character offset within the expression text.
    pub offset: usize,
    /// What went wrong.
    pub message: String,
    /// True when a fixed size limit (length, nesting, power, expansion) was hit
    /// rather than the text being wrong.
    pub limit: bool,
    /// Why a number in the text could not be read, when that is the error (too many digits,
    /// beyond a double; not `Invalid`, which is a malformed number).
    pub literal: Option<DecimalError>,
}

impl ExprError {
    /// The text is wrong at `offset`.
    pub fn input(offset: usize, message: impl Into<String>) -> ExprError {
        ExprError { offset, message: message.into(), limit: false, literal: None }
    }

    /// A fixed size limit was hit at `offset`.
    pub fn limit(offset: usize, message: impl Into<String>) -> ExprError {
        ExprError { offset, message: message.into(), limit: true, literal: None }
    }

    /// The diagnostic kind this error reports as.
    pub fn kind(&self) -> crate::diag::Kind {
        if self.limit { crate::diag::Kind::Limit } else { crate::diag::Kind::Input }
    }
}

impl From<String> for ExprError {
    /// An input error at offset 0 (used for evaluation errors, which have no offset).
    fn from(message: String) -> ExprError {
        ExprError::input(0, message)
    }
}

impl From<&str> for ExprError {
    /// An input error at offset 0.
    fn from(message: &str) -> ExprError {
        ExprError::input(0, message)
    }
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    depth: usize,
    text: &'a str,
}

impl Parser<'_> {
    fn err<T>(&self, message: impl Into<String>) -> Result<T, ExprError> {
        Err(ExprError::input(self.pos, message))
    }

    fn limit_err<T>(&self, message: impl Into<String>) -> Result<T, ExprError> {
        Err(ExprError::limit(self.pos, message))
    }

    fn skip_ws(&mut self) {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_ws();
        self.chars.get(self.pos).copied()
    }

    /// One more level of nesting (a parenthesis or a sign), refused beyond [`MAX_EXPR_DEPTH`];
    /// [`Parser::leave`] ends it. (The parser recurses a fixed number of frames per level.)
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_EXPR_DEPTH {
            return self.limit_err(format!(
                "expression nested deeper than {MAX_EXPR_DEPTH} levels (of parentheses and signs)"
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn expr(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.term()?;
        while let Some(c) = self.peek() {
            match c {
                '+' => {
                    self.pos += 1;
                    lhs = Expr::Add(Box::new(lhs), Box::new(self.term()?));
                }
                '-' => {
                    self.pos += 1;
                    lhs = Expr::Sub(Box::new(lhs), Box::new(self.term()?));
                }
                _ => break,
            }
        }
        Ok(lhs)
    }

    fn term(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.unary()?;
        while let Some(c) = self.peek() {
            match c {
                '*' => {
                    self.pos += 1;
                    lhs = Expr::Mul(Box::new(lhs), Box::new(self.unary()?));
                }
                '/' => {
                    self.pos += 1;
                    lhs = Expr::Div(Box::new(lhs), Box::new(self.unary()?));
                }
                _ => break,
            }
        }
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            Some(sign @ ('-' | '+')) => {
                self.enter()?;
                self.pos += 1;
                let operand = self.unary()?;
                self.leave();
                Ok(if sign == '-' { Expr::Neg(Box::new(operand)) } else { operand })
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.peek() == Some('^') {
            self.pos += 1;
            self.skip_ws();
            let start = self.pos;
            if self.chars.get(self.pos) == Some(&'-') {
                self.pos += 1;
            }
            while self.pos < self.chars.len() && self.chars[self.pos].is_ascii_digit() {
                self.pos += 1;
            }
            let s: String = self.chars[start..self.pos].iter().collect();
            let Ok(n) = s.parse::<i32>() else {
                self.pos = start;
                return self.err("expected an integer power after `^`");
            };
            if !(0..=MAX_POWER).contains(&n) {
                self.pos = start;
                let message = format!("power {n} is outside 0..={MAX_POWER}");
                return if n > MAX_POWER { self.limit_err(message) } else { self.err(message) };
            }
            return Ok(Expr::Pow(Box::new(base), n));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            None => self.err("expected a number, a name or `(`, found the end of the expression"),
            Some('(') => {
                self.enter()?;
                self.pos += 1;
                let e = self.expr()?;
                self.leave();
                if self.peek() != Some(')') {
                    return self.err("expected `)`");
                }
                self.pos += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => {
                let start = self.pos;
                while self.pos < self.chars.len() {
                    let ch = self.chars[self.pos];
                    let prev = if self.pos > start { self.chars[self.pos - 1] } else { ' ' };
                    let exp_sign = (ch == '-' || ch == '+') && (prev == 'e' || prev == 'E');
                    if ch.is_ascii_digit() || ch == '.' || ch == 'e' || ch == 'E' || exp_sign {
                        // Stop before `deg`'s `e`? `deg` starts with `d`, so no clash.
                        self.pos += 1;
                    } else {
                        break;
                    }
                }
                let s: String = self.chars[start..self.pos].iter().collect();
                let q = match Q::parse_decimal_checked(&s) {
                    Ok(q) => q,
                    Err(e) => {
                        let mut err = ExprError::input(start, literal_message(&s, e));
                        err.literal = Some(e).filter(|e| *e != DecimalError::Invalid);
                        return Err(err);
                    }
                };
                let unit = self.suffix();
                Ok(Expr::Num(q, unit))
            }
            Some(c) if c.is_alphabetic() || c == '_' => {
                let start = self.pos;
                while self.pos < self.chars.len()
                    && (self.chars[self.pos].is_alphanumeric() || self.chars[self.pos] == '_')
                {
                    self.pos += 1;
                }
                let s: String = self.chars[start..self.pos].iter().collect();
                Ok(if s == "pi" { Expr::Pi } else { Expr::Name(s) })
            }
            Some(c) => self.err(format!("unexpected `{c}`")),
        }
    }

    fn suffix(&mut self) -> Option<AngleUnit> {
        let rest: String = self.chars[self.pos..].iter().take(4).collect();
        for (word, unit) in [("deg", AngleUnit::Deg), ("rad", AngleUnit::Rad)] {
            if rest.starts_with(word) && !rest[word.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_') {
                self.pos += word.len();
                return Some(unit);
            }
        }
        None
    }
}

/// Parses an expression of at most [`MAX_EXPR_CHARS`] characters.
pub fn parse(text: &str) -> Result<Expr, ExprError> {
    parse_limited(text, MAX_EXPR_CHARS)
}

/// The longest expression a limit of `max_chars` admits: the limit, at most the ceiling.
pub fn char_limit(max_chars: usize) -> usize {
    max_chars.min(MAX_EXPR_CHARS_CEILING)
}

/// Parses an expression of at most [`char_limit`]`(max_chars)` characters.
pub fn parse_limited(text: &str, max_chars: usize) -> Result<Expr, ExprError> {
    let max_chars = char_limit(max_chars);
    if text.chars().count() > max_chars {
        return Err(ExprError::limit(
            0,
            format!("expression longer than {max_chars} characters (max_expression_chars)"),
        ));
    }
    let mut p = Parser { chars: text.chars().collect(), pos: 0, depth: 0, text };
    let e = p.expr()?;
    if p.peek().is_some() {
        let rest: String = p.chars[p.pos..].iter().take(20).collect();
        return p.err(format!("unexpected `{rest}` after the end of the expression in `{}`", p.text));
    }
    Ok(e)
}

impl Expr {
    /// Whether some number written in the expression is non-zero but too small for a normal
    /// `f64` (`1e-400` would be evaluated as 0).
    pub fn has_underflowing_number(&self) -> bool {
        match self {
            Expr::Num(q, _) => q.underflows_f64(),
            Expr::Name(_) | Expr::Pi => false,
            Expr::Neg(a) | Expr::Pow(a, _) => a.has_underflowing_number(),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.has_underflowing_number() || b.has_underflowing_number()
            }
        }
    }

    /// Every name used, in order of first appearance.
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    fn collect_names(&self, out: &mut Vec<String>) {
        match self {
            Expr::Name(n) => {
                if !out.contains(n) {
                    out.push(n.clone());
                }
            }
            Expr::Num(..) | Expr::Pi => {}
            Expr::Neg(a) | Expr::Pow(a, _) => a.collect_names(out),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.collect_names(out);
                b.collect_names(out);
            }
        }
    }

    /// A plain number that the expansion into a polynomial would multiply by a name: one inside a
    /// sum that is multiplied by something holding a name, or raised to a power (`k*(l + 10)`,
    /// `(l + 10)^2`). Its unit is not known, so a non-SI file cannot convert it (in `k*(l + 10)`
    /// the 10 becomes a multiple of `k`). Returns the first such number's text.
    pub fn number_in_product(&self) -> Option<String> {
        fn has_name(e: &Expr) -> bool {
            match e {
                Expr::Name(_) => true,
                Expr::Num(..) | Expr::Pi => false,
                Expr::Neg(a) | Expr::Pow(a, _) => has_name(a),
                Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => has_name(a) || has_name(b),
            }
        }
        /// A nonzero number added in `e` (at its top level of sums), with a name beside it.
        fn added_number(e: &Expr) -> Option<String> {
            fn go(e: &Expr) -> Option<String> {
                match e {
                    Expr::Num(q, _) if !q.is_zero() => Some(q.to_string()),
                    Expr::Neg(a) => go(a),
                    Expr::Add(a, b) | Expr::Sub(a, b) => go(a).or_else(|| go(b)),
                    _ => None,
                }
            }
            if has_name(e) { go(e) } else { None }
        }
        match self {
            Expr::Num(..) | Expr::Pi | Expr::Name(_) => None,
            Expr::Neg(a) => a.number_in_product(),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Div(a, b) => {
                a.number_in_product().or_else(|| b.number_in_product())
            }
            Expr::Mul(a, b) => {
                let inside = |x: &Expr, other: &Expr| if has_name(other) { added_number(x) } else { None };
                inside(a, b)
                    .or_else(|| inside(b, a))
                    .or_else(|| a.number_in_product())
                    .or_else(|| b.number_in_product())
            }
            Expr::Pow(a, n) => {
                if *n >= 2 {
                    added_number(a).or_else(|| a.number_in_product())
                } else {
                    a.number_in_product()
                }
            }
        }
    }

    /// Evaluates a scalar expression; `resolve` maps each name to a polynomial.
    /// Errors from `resolve` come back as input errors at offset 0.
    pub fn to_poly(&self, resolve: &dyn Fn(&str) -> Result<Poly, String>) -> Result<Poly, ExprError> {
        checked(match self {
            Expr::Num(q, None) => Poly::constant(q.clone()),
            Expr::Num(_, Some(_)) => {
                return Err("an angle unit (`deg`, `rad`) is not allowed in a non-angle value".into());
            }
            Expr::Pi => {
                return Err("`pi` is only allowed in angles (the engine keeps lengths and masses exact)".into());
            }
            Expr::Name(n) => resolve(n)?,
            Expr::Neg(a) => -&a.to_poly(resolve)?,
            Expr::Add(a, b) => &a.to_poly(resolve)? + &b.to_poly(resolve)?,
            Expr::Sub(a, b) => &a.to_poly(resolve)? - &b.to_poly(resolve)?,
            Expr::Mul(a, b) => {
                let (x, y) = (a.to_poly(resolve)?, b.to_poly(resolve)?);
                if x.len().saturating_mul(y.len()) > MAX_EXPR_TERMS {
                    return Err(too_big());
                }
                &x * &y
            }
            Expr::Div(a, b) => {
                let d = b.to_poly(resolve)?;
                let Some(k) = d.as_constant() else {
                    return Err("division is only allowed by a number".into());
                };
                let Some(inv) = k.recip() else {
                    return Err("division by zero".into());
                };
                a.to_poly(resolve)?.scale(&inv)
            }
            Expr::Pow(a, n) => {
                let x = a.to_poly(resolve)?;
                let mut acc = Poly::one();
                for _ in 0..*n {
                    if acc.len().saturating_mul(x.len()) > MAX_EXPR_TERMS {
                        return Err(too_big());
                    }
                    acc = checked(&acc * &x)?;
                }
                acc
            }
        })
    }

    /// Evaluates an angle expression exactly. `resolve` maps a name to an
    /// angle atom; plain numbers are degrees when `degrees` is set, else
    /// radians. Fails unless the constant part is a whole number of quarter
    /// turns and every name has an integer multiplier.
    pub fn to_angle(
        &self,
        resolve: &dyn Fn(&str) -> Result<AngleAtom, String>,
        degrees: bool,
    ) -> Result<Angle, String> {
        let lin = self.lin(resolve)?.into_angle_form(degrees);
        let mut angle = Angle::zero();
        for (atom, k) in &lin.atoms {
            if !k.is_integer() {
                return Err(format!("an angle name can only be multiplied by a whole number, found {k}"));
            }
            let n = k.numer().to_string().parse::<i64>().map_err(|_| "multiplier too large".to_string())?;
            if n.abs() > 16 {
                return Err(format!("multiplier {n} of an angle name is larger than 16"));
            }
            angle = angle.add(&Angle::atom(*atom).times(n));
        }
        // quarter turns = deg / 90 + 2 * (pi coefficient) + rad / (pi/2)
        if !lin.rad.is_zero() {
            return Err(format!(
                "{} rad is not an exact multiple of pi/2; write multiples of `pi` (e.g. `pi/2`), or give the angle a name under `parameters` so its sine stays exact",
                lin.rad.to_f64()
            ));
        }
        let quarters = &(&lin.deg * &Q::new(1, 90).unwrap_or(Q::ONE)) + &(&lin.pi * &Q::int(2));
        if !quarters.is_integer() {
            let deg = &lin.deg + &(&lin.pi * &Q::int(180));
            return Err(format!(
                "{deg} degrees is not a multiple of 90 degrees, so its sine is not exact; give the angle a name under `parameters` (e.g. `tilt: {{value: {deg}, unit: deg}}`) and use the name"
            ));
        }
        let k = quarters.numer().to_string().parse::<i64>().map_err(|_| "angle too large".to_string())?;
        Ok(angle.add(&Angle::quarter_turns(k.rem_euclid(4))))
    }

    /// Evaluates an angle expression as the angle itself, in radians, for a use in which it
    /// enters linearly (a spring's rest angle), not through its sine and cosine. `resolve` maps a
    /// name to an angle atom; a constant-angle atom becomes its parameter variable (whose value
    /// is in radians), with any rational multiplier. Plain numbers are degrees when `degrees` is
    /// set, else radians. Fails on a constant part that is not an exact number of radians
    /// (degrees other than 0, or a multiple of `pi`), since coefficients are exact rationals.
    pub fn to_angle_value(
        &self,
        resolve: &dyn Fn(&str) -> Result<AngleAtom, String>,
        degrees: bool,
    ) -> Result<Poly, String> {
        let lin = self.lin(resolve)?.into_angle_form(degrees);
        let irrational = &lin.deg + &(&lin.pi * &Q::int(180));
        if !irrational.is_zero() {
            // As written: degrees, or a multiple of pi (the shortest f64 form, not every digit).
            let short = |x: f64| {
                if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) { format!("{x:e}") } else { x.to_string() }
            };
            let deg = short(irrational.to_f64());
            let written =
                if lin.deg.is_zero() { format!("{} pi", short(lin.pi.to_f64())) } else { format!("{deg} degrees") };
            return Err(format!(
                "{written} is not an exact number of radians (its radians are irrational); give the angle a name under `parameters` (e.g. `rest_angle: {{value: {deg}, unit: deg}}`) and use the name"
            ));
        }
        let mut value = Poly::constant(lin.rad.clone());
        for (atom, k) in &lin.atoms {
            let AngleAtom::Const(i) = atom else {
                return Err("a coordinate cannot appear here".into());
            };
            value = &value + &Poly::var(Var::param(*i)).scale(k);
        }
        Ok(value)
    }

    fn lin(&self, resolve: &dyn Fn(&str) -> Result<AngleAtom, String>) -> Result<Lin, String> {
        let lin = self.lin_unchecked(resolve)?;
        for q in lin.atoms.iter().map(|(_, k)| k).chain([&lin.deg, &lin.rad, &lin.pi, &lin.plain]).chain(&lin.scalar) {
            check_number(q)?;
        }
        Ok(lin)
    }

    fn lin_unchecked(&self, resolve: &dyn Fn(&str) -> Result<AngleAtom, String>) -> Result<Lin, String> {
        Ok(match self {
            Expr::Num(q, None) => Lin::scalar(q.clone()),
            Expr::Num(q, Some(AngleUnit::Deg)) => Lin { deg: q.clone(), ..Lin::default() },
            Expr::Num(q, Some(AngleUnit::Rad)) => Lin { rad: q.clone(), ..Lin::default() },
            Expr::Pi => Lin { pi: Q::ONE, ..Lin::default() },
            Expr::Name(n) => Lin { atoms: vec![(resolve(n)?, Q::ONE)], ..Lin::default() },
            Expr::Neg(a) => a.lin(resolve)?.scale(&Q::int(-1)),
            Expr::Add(a, b) => a.lin(resolve)?.add(b.lin(resolve)?),
            Expr::Sub(a, b) => a.lin(resolve)?.add(b.lin(resolve)?.scale(&Q::int(-1))),
            Expr::Mul(a, b) => {
                let (x, y) = (a.lin(resolve)?, b.lin(resolve)?);
                match (x.scalar.clone(), y.scalar.clone()) {
                    (Some(k), _) => y.scale(&k),
                    (_, Some(k)) => x.scale(&k),
                    _ => return Err("an angle can only be multiplied by a number".into()),
                }
            }
            Expr::Div(a, b) => {
                let y = b.lin(resolve)?;
                let Some(k) = y.scalar else {
                    return Err("an angle can only be divided by a number".into());
                };
                let Some(inv) = k.recip() else {
                    return Err("division by zero".into());
                };
                a.lin(resolve)?.scale(&inv)
            }
            Expr::Pow(a, n) => {
                let x = a.lin(resolve)?;
                match x.scalar {
                    Some(k) => Lin::scalar(k.powi(*n).unwrap_or(Q::ZERO)),
                    None => return Err("an angle cannot be raised to a power".into()),
                }
            }
        })
    }
}

/// A linear form over angle atoms, degrees, radians, pi and plain numbers
/// (`plain`, in the file's default angle unit); `scalar` is set while the
/// value is still a bare number that may yet turn out to be a multiplier.
#[derive(Clone, Default)]
struct Lin {
    atoms: Vec<(AngleAtom, Q)>,
    deg: Q,
    rad: Q,
    pi: Q,
    plain: Q,
    scalar: Option<Q>,
}

impl Lin {
    fn scalar(q: Q) -> Lin {
        Lin { scalar: Some(q), ..Lin::default() }
    }

    fn scale(mut self, k: &Q) -> Lin {
        for (_, c) in &mut self.atoms {
            *c = &*c * k;
        }
        self.deg = &self.deg * k;
        self.rad = &self.rad * k;
        self.pi = &self.pi * k;
        self.plain = &self.plain * k;
        self.scalar = self.scalar.map(|s| &s * k);
        self
    }

    /// A bare number that ends up added to an angle, or standing alone, is an
    /// angle in the file's default unit.
    fn settle(mut self) -> Lin {
        if let Some(k) = self.scalar.take() {
            self.plain = &self.plain + &k;
        }
        self
    }

    fn add(self, o: Lin) -> Lin {
        if let (Some(a), Some(b)) = (&self.scalar, &o.scalar) {
            return Lin::scalar(a + b);
        }
        let (x, y) = (self.settle(), o.settle());
        let mut atoms = x.atoms;
        for (a, k) in y.atoms {
            match atoms.iter_mut().find(|(b, _)| *b == a) {
                Some(e) => e.1 = &e.1 + &k,
                None => atoms.push((a, k)),
            }
        }
        Lin {
            atoms,
            deg: &x.deg + &y.deg,
            rad: &x.rad + &y.rad,
            pi: &x.pi + &y.pi,
            plain: &x.plain + &y.plain,
            scalar: None,
        }
    }

    fn into_angle_form(self, degrees: bool) -> Lin {
        let mut me = self.settle();
        me.atoms.retain(|(_, k)| !k.is_zero());
        let plain = std::mem::take(&mut me.plain);
        if degrees {
            me.deg = &me.deg + &plain;
        } else {
            me.rad = &me.rad + &plain;
        }
        me
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::Var;

    fn params(n: &str) -> Result<Poly, String> {
        match n {
            "x_G" => Ok(Poly::var(Var::param(0))),
            "l" => Ok(Poly::var(Var::param(1))),
            _ => Err(format!("unknown `{n}`")),
        }
    }

    fn atoms(n: &str) -> Result<AngleAtom, String> {
        match n {
            "alpha" => Ok(AngleAtom::Coord(0)),
            "tilt" => Ok(AngleAtom::Const(3)),
            _ => Err(format!("unknown `{n}`")),
        }
    }

    #[test]
    fn scalar_expressions() {
        let p = parse("-x_G + 0.5*l^2 - 3/4").unwrap().to_poly(&params).unwrap();
        let x = Poly::var(Var::param(0));
        let l = Poly::var(Var::param(1));
        let expect = &(&(-&x) + &(&l * &l).scale(&Q::new(1, 2).unwrap())) - &Poly::constant(Q::new(3, 4).unwrap());
        assert_eq!(p, expect);
        assert!(parse("x_G/l").unwrap().to_poly(&params).unwrap_err().message.contains("only allowed by a number"));
        assert!(parse("pi*l").unwrap().to_poly(&params).unwrap_err().message.contains("pi"));
        assert!(parse("y").unwrap().to_poly(&params).unwrap_err().message.contains("unknown"));
    }

    /// The nesting limit counts what is written: 48 parentheses, 48 signs, or both mixed, pass;
    /// one more is refused as a limit, naming the number (each parenthesis had counted twice, so
    /// 24 were refused as "deeper than 48 levels": helper-64).
    #[test]
    fn nesting_is_counted_in_written_levels() {
        let parens = |n: usize| format!("{}x_G{}", "(".repeat(n), ")".repeat(n));
        let signs = |n: usize| format!("{}x_G", "-".repeat(n));
        let mixed = |n: usize| format!("{}x_G{}", "-(".repeat(n / 2), ")".repeat(n / 2));
        let x = Poly::var(Var::param(0));
        for (write, value) in [(&parens as &dyn Fn(usize) -> String, &x), (&signs, &x), (&mixed, &x)] {
            let text = write(MAX_EXPR_DEPTH);
            assert_eq!(&parse(&text).unwrap().to_poly(&params).unwrap(), value, "{text}");
            let e = parse(&write(MAX_EXPR_DEPTH + 2)).unwrap_err();
            assert!(e.limit && e.message.contains("nested deeper than 48 levels"), "{e:?}");
        }
        let e = parse(&parens(MAX_EXPR_DEPTH + 1)).unwrap_err();
        assert!(e.limit, "{e:?}");
        // A flat sum or product is not nesting.
        assert!(parse(&vec!["x_G"; 200].join(" + ")).is_ok() && parse(&vec!["-x_G"; 200].join(" * ")).is_ok());
    }

    #[test]
    fn angle_expressions() {
        let a = parse("alpha + pi/2").unwrap().to_angle(&atoms, false).unwrap();
        assert_eq!(a, Angle::coord(0).add(&Angle::quarter_turns(1)));
        let b = parse("-90").unwrap().to_angle(&atoms, true).unwrap();
        assert_eq!(b, Angle::quarter_turns(3));
        let c = parse("tilt - 180deg").unwrap().to_angle(&atoms, false).unwrap();
        assert_eq!(c, Angle::atom(AngleAtom::Const(3)).add(&Angle::quarter_turns(2)));
        let d = parse("2*alpha").unwrap().to_angle(&atoms, false).unwrap();
        assert_eq!(d, Angle::coord(0).times(2));
        assert!(parse("30").unwrap().to_angle(&atoms, true).unwrap_err().contains("not a multiple of 90"));
        assert!(parse("1.5708").unwrap().to_angle(&atoms, false).unwrap_err().contains("pi/2"));
        assert!(parse("alpha/2").unwrap().to_angle(&atoms, false).unwrap_err().contains("whole number"));
        assert!(parse("alpha*tilt").unwrap().to_angle(&atoms, false).unwrap_err().contains("multiplied by a number"));
    }

    #[test]
    fn parse_errors_point_at_the_problem() {
        let e = parse("x_G + * 2").unwrap_err();
        assert_eq!(e.offset, 6);
        assert!(parse("(x_G").unwrap_err().message.contains("`)`"));
        assert!(parse("x^99").unwrap_err().message.contains("outside"));
        assert!(parse("x y").unwrap_err().message.contains("unexpected"));
        let deep = "(".repeat(200) + "1" + &")".repeat(200);
        assert!(parse(&deep).unwrap_err().message.contains("nested"));
        assert_eq!(parse("1.5e-3deg").unwrap(), Expr::Num(Q::new(3, 2000).unwrap(), Some(AngleUnit::Deg)));
    }
}
