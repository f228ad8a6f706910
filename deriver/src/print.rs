//! Printing polynomials and equations as plain text, LaTeX or Python.
//!
//! Printing is deterministic: terms come in the canonical order of
//! [`Poly`] (or of the grouped [`Equations`]), factors in variable order
//! (parameters, constant-angle sines/cosines, prismatic coordinates,
//! sin/cos of coordinates, velocities, accelerations).

use crate::equations::{Block, Equation, Equations, Factor, Term};
use crate::model::Model;
use crate::poly::{Mono, Poly, Var, VarKind};
use crate::rational::Q;

/// Output syntax.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Style {
    /// `m_H*y_H^2*sin(phi)*phi_dot`
    Text,
    /// `m_H y_H^{2} \sin\phi \dot{\phi}`
    Latex,
    /// Python/SymPy syntax: `m_H*y_H**2*sin(phi)*phi_dot`
    Python,
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu", "xi",
    "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi",
    "Pi", "Sigma", "Phi", "Psi", "Omega",
];

/// LaTeX for a name: greek letters become commands, `_` starts a subscript, and a base of
/// several letters is upright, so that it does not read as a product (`I_Hxx` -> `I_{Hxx}`,
/// `alpha_1` -> `\alpha_{1}`, `b_phi` -> `b_{\phi}`, `tilt` -> `\mathrm{tilt}`). Further `_`
/// separate subscripts (`x_a_b` -> `x_{a,b}`). A name with a leading, trailing or doubled `_`
/// (`_x`, `x_`, `a__b`) has no such reading and is printed upright whole with its underscores
/// escaped (`\mathrm{a\_\_b}`), so the result is always one well-formed symbol: at most one
/// subscript group, braces balanced, nothing that continues into the next token.
pub fn latex_name(name: &str) -> String {
    let greek = |s: &str| {
        if GREEK.contains(&s) { format!("\\{s}") } else { s.to_string() }
    };
    let base = |s: &str| {
        if !GREEK.contains(&s) && s.chars().filter(char::is_ascii_alphabetic).count() > 1 {
            format!("\\mathrm{{{s}}}")
        } else {
            greek(s)
        }
    };
    let parts: Vec<&str> = name.split('_').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return latex_upright(name);
    }
    match parts.split_first() {
        Some((b, subs)) if !subs.is_empty() => {
            let sub_parts: Vec<String> = subs.iter().map(|s| greek(s)).collect();
            format!("{}_{{{}}}", base(b), sub_parts.join(","))
        }
        _ => base(name),
    }
}

/// A name as one upright symbol, its underscores escaped: `crown_unit.cage` ->
/// `\mathrm{crown\_unit.cage}`.
fn latex_upright(name: &str) -> String {
    format!("\\mathrm{{{}}}", name.replace('_', "\\_"))
}

/// LaTeX for a body's name (`head`, `crown.cage`), to be used as a label (`K_{...}`). A name
/// without `_` prints as [`latex_name`] does; one with `_` (a gyroscope `crown_unit` gives the
/// bodies `crown_unit.cage` and `crown_unit.wheel`) upright whole with the underscores escaped,
/// `\mathrm{crown\_unit.cage}`, not as `crown` with a subscript `unit.cage`.
pub fn latex_label(name: &str) -> String {
    if name.contains('_') { latex_upright(name) } else { latex_name(name) }
}

/// Width, in characters of LaTeX source, beyond which a displayed sum is broken over several
/// lines (about half a line of A4 with 2 cm margins once rendered; a line of source is some three
/// times wider than what it renders).
pub const LATEX_LINE_CHARS: usize = 150;

/// Breaks a LaTeX expression (`a + b - c ...`, as [`Printer`] writes it) into lines of at most
/// `width` characters where it can: before a ` + ` or ` - ` outside every brace group and
/// environment (never inside `\frac{..}{..}`, a subscript or a matrix). Inside `\left( ..
/// \right)` a line ends with `\right.` and the next starts with `\left.`, so that every line is
/// balanced on its own (amsmath's `align` needs that of each row). The lines after the first begin
/// with their sign (`+ I_{Wzz} ...`); a sum with no break point, or one that fits, is one line.
pub fn latex_break(expr: &str, width: usize) -> Vec<String> {
    if expr.len() <= width {
        return vec![expr.to_string()];
    }
    // Break points (byte offsets of the space before the sign) with the `\left` depth there.
    let mut points: Vec<(usize, usize)> = Vec::new();
    let (mut braces, mut envs, mut lefts) = (0usize, 0usize, 0usize);
    let mut escaped = false;
    for (i, ch) in expr.char_indices() {
        if escaped {
            // The character after a backslash: `\{` and `\}` are not braces.
            escaped = false;
            continue;
        }
        let rest = &expr[i..];
        match ch {
            '\\' => {
                escaped = true;
                if rest.starts_with("\\begin{") {
                    envs += 1;
                } else if rest.starts_with("\\end{") {
                    envs = envs.saturating_sub(1);
                } else if rest.starts_with("\\left") && braces == 0 && envs == 0 {
                    lefts += 1;
                } else if rest.starts_with("\\right") && braces == 0 && envs == 0 {
                    lefts = lefts.saturating_sub(1);
                }
            }
            '{' => braces += 1,
            '}' => braces = braces.saturating_sub(1),
            ' ' if braces == 0 && envs == 0 && i > 0 && (rest.starts_with(" + ") || rest.starts_with(" - ")) => {
                points.push((i, lefts));
            }
            _ => {}
        }
    }
    let mut lines = Vec::new();
    let mut start = 0usize;
    let mut line = String::new();
    for (k, &(at, depth)) in points.iter().enumerate() {
        // Break here if the text up to the next break point would overflow the line.
        let next = points.get(k + 1).map_or(expr.len(), |p| p.0);
        if next - start > width {
            line += &expr[start..at];
            line += &"\\right.".repeat(depth);
            lines.push(std::mem::take(&mut line));
            line = "\\left. ".repeat(depth);
            start = at + 1;
        }
    }
    line += &expr[start..];
    lines.push(line);
    lines
}

/// Prints expressions of one model in one style.
pub struct Printer<'m> {
    /// The model (names of parameters and coordinates).
    pub model: &'m Model,
    /// Group names (for grouped equations).
    pub groups: Vec<String>,
    /// Syntax.
    pub style: Style,
}

impl<'m> Printer<'m> {
    /// A printer without group names.
    pub fn new(model: &'m Model, style: Style) -> Self {
        Printer { model, groups: Vec::new(), style }
    }

    /// A printer that knows the equations' group names.
    pub fn with_groups(model: &'m Model, eqs: &Equations, style: Style) -> Self {
        Printer { model, groups: eqs.groups.iter().map(|g| g.name.clone()).collect(), style }
    }

    fn coord_name(&self, i: usize) -> String {
        self.model.coords.get(i).map_or_else(|| format!("q{i}"), |c| c.name.clone())
    }

    fn param_name(&self, i: usize) -> String {
        self.model.params.get(i).map_or_else(|| format!("p{i}"), |p| p.name.clone())
    }

    /// A variable raised to a power.
    pub fn var_pow(&self, v: Var, e: u16) -> String {
        let latex = self.style == Style::Latex;
        let pow = |base: String| -> String {
            match (e, self.style) {
                (1, _) => base,
                (_, Style::Text) => format!("{base}^{e}"),
                (_, Style::Python) => format!("{base}**{e}"),
                (_, Style::Latex) => format!("{base}^{{{e}}}"),
            }
        };
        let trig = |f: &str, arg: String| -> String {
            if latex {
                let p = if e == 1 { String::new() } else { format!("^{{{e}}}") };
                format!("\\{f}{p}{{{arg}}}")
            } else {
                pow(format!("{f}({arg})"))
            }
        };
        let ln = |s: String| if latex { latex_name(&s) } else { s };
        match v.kind() {
            VarKind::Param => pow(ln(self.param_name(v.index()))),
            VarKind::SinConst => trig("sin", ln(self.param_name(v.index()))),
            VarKind::CosConst => trig("cos", ln(self.param_name(v.index()))),
            VarKind::Pos => pow(ln(self.coord_name(v.index()))),
            VarKind::Sin => trig("sin", ln(self.coord_name(v.index()))),
            VarKind::Cos => trig("cos", ln(self.coord_name(v.index()))),
            VarKind::Vel => {
                if latex {
                    pow(format!("\\dot{{{}}}", latex_name(&self.coord_name(v.index()))))
                } else {
                    pow(format!("{}_dot", self.coord_name(v.index())))
                }
            }
            VarKind::Acc => {
                if latex {
                    pow(format!("\\ddot{{{}}}", latex_name(&self.coord_name(v.index()))))
                } else {
                    pow(format!("{}_ddot", self.coord_name(v.index())))
                }
            }
        }
    }

    /// The factors of a monomial (empty for `1`).
    pub fn mono_factors(&self, m: &Mono) -> Vec<String> {
        m.factors().iter().map(|(v, e)| self.var_pow(*v, *e)).collect()
    }

    fn join(&self, parts: &[String]) -> String {
        parts.join(if self.style == Style::Latex { " " } else { "*" })
    }

    /// A signed term: `(" + " | " - " | "-" | ""), body` from a coefficient
    /// and factors.
    fn signed(&self, c: &Q, factors: &[String], first: bool) -> String {
        let neg = c.is_negative();
        let mag = c.abs();
        let mut parts: Vec<String> = Vec::new();
        if !mag.is_one() || factors.is_empty() {
            parts.push(self.number(&mag, !factors.is_empty()));
        }
        parts.extend(factors.iter().cloned());
        let body = self.join(&parts);
        match (first, neg) {
            (true, false) => body,
            (true, true) => format!("-{body}"),
            (false, false) => format!(" + {body}"),
            (false, true) => format!(" - {body}"),
        }
    }

    fn number(&self, q: &Q, as_factor: bool) -> String {
        if q.is_integer() {
            return q.to_string();
        }
        match self.style {
            Style::Latex => format!("\\frac{{{}}}{{{}}}", q.numer(), q.denom()),
            _ if as_factor => format!("{}/{}", q.numer(), q.denom()),
            _ => format!("({}/{})", q.numer(), q.denom()),
        }
    }

    /// A whole polynomial, terms in canonical order.
    pub fn poly(&self, p: &Poly) -> String {
        if p.is_zero() {
            return "0".into();
        }
        let mut out = String::new();
        for (i, (m, c)) in p.terms().iter().enumerate() {
            out += &self.signed(c, &self.mono_factors(m), i == 0);
        }
        out
    }

    /// A polynomial with its positive terms first (for group definitions).
    pub fn poly_positive_first(&self, p: &Poly) -> String {
        let mut terms: Vec<&(Mono, Q)> = p.terms().iter().collect();
        terms.sort_by_key(|(_, c)| c.is_negative());
        let mut out = String::new();
        for (i, (m, c)) in terms.iter().enumerate() {
            out += &self.signed(c, &self.mono_factors(m), i == 0);
        }
        if out.is_empty() { "0".into() } else { out }
    }

    /// A linear combination `sum c_k * name_k` of named quantities (`-2*a3 + I_Wzz`), in the
    /// given order; `0` when empty.
    pub fn combination(&self, terms: &[(String, Q)]) -> String {
        let mut out = String::new();
        for (name, c) in terms {
            out += &self.signed(c, std::slice::from_ref(name), out.is_empty());
        }
        if out.is_empty() { "0".into() } else { out }
    }

    /// A polynomial with common factors pulled out greedily, for reading:
    /// `g*(m_H*z_H + (m_G + m_W)*z_G)`. The result is a deterministic
    /// function of the canonical polynomial, so equal inputs print equally.
    pub fn poly_factored(&self, p: &Poly) -> String {
        self.factored(p, 0)
    }

    fn factored(&self, p: &Poly, depth: usize) -> String {
        self.factored_terms_text(&factored_terms(p, depth))
    }

    fn factored_terms_text(&self, terms: &[FactoredTerm]) -> String {
        let (l, r) = if self.style == Style::Latex { ("\\left(", "\\right)") } else { ("(", ")") };
        let mut out = String::new();
        for t in terms {
            let parts: Vec<String> = t
                .parts
                .iter()
                .map(|part| match part {
                    Part::Mono(m) => self.join(&self.mono_factors(m)),
                    Part::Paren(inner) => format!("{l}{}{r}", self.factored_terms_text(inner)),
                })
                .collect();
            out += &self.signed(&t.coeff, &parts, out.is_empty());
        }
        if out.is_empty() { "0".into() } else { out }
    }

    fn term_factors(&self, t: &Term) -> Vec<String> {
        let mut f = Vec::new();
        match &t.factor {
            Factor::One => {}
            Factor::Group(g) => f.push(self.group_name(*g)),
            Factor::Params(m) => f.extend(self.mono_factors(m)),
        }
        f.extend(self.mono_factors(&t.state));
        f
    }

    fn block(&self, b: &Block, first: bool) -> String {
        let key = self.mono_factors(&b.key);
        if b.terms.len() == 1 {
            let t = &b.terms[0];
            let mut f = self.term_factors(t);
            f.extend(key);
            return self.signed(&t.coeff, &f, first);
        }
        let mut inner = String::new();
        for (i, t) in b.terms.iter().enumerate() {
            inner += &self.signed(&t.coeff, &self.term_factors(t), i == 0);
        }
        let (l, r) = if self.style == Style::Latex { ("\\left(", "\\right)") } else { ("(", ")") };
        let body = self.join(&std::iter::once(format!("{l}{inner}{r}")).chain(key).collect::<Vec<_>>());
        if first { body } else { format!(" + {body}") }
    }

    /// The right-hand side of a grouped equation.
    pub fn equation_rhs(&self, eq: &Equation) -> String {
        if eq.blocks.is_empty() {
            return "0".into();
        }
        let mut out = String::new();
        for (i, b) in eq.blocks.iter().enumerate() {
            out += &self.block(b, i == 0);
        }
        out
    }

    /// `tau_phi` (or `\tau_{\phi}`).
    pub fn tau_name(&self, coord: usize) -> String {
        match self.style {
            Style::Latex => format!("\\tau_{{{}}}", latex_name(&self.coord_name(coord))),
            _ => format!("tau_{}", self.coord_name(coord)),
        }
    }

    /// Name of group `g` in this style.
    pub fn group_name(&self, g: usize) -> String {
        let n = self.groups.get(g).cloned().unwrap_or_else(|| format!("a{}", g + 1));
        if self.style == Style::Latex {
            // `a12` -> `a_{12}`; the prefix `grp_` (when `a`, `k`, `c` and `grp` are all taken by
            // parameters) loses its `_`, which would otherwise make a second subscript.
            let split = n.find(|c: char| c.is_ascii_digit()).unwrap_or(n.len());
            let prefix = n[..split].trim_end_matches('_');
            let prefix = if prefix.len() > 1 { latex_upright(prefix) } else { prefix.to_string() };
            if split == n.len() { prefix } else { format!("{prefix}_{{{}}}", &n[split..]) }
        } else {
            n
        }
    }
}

/// One term of a polynomial's greedily factored form ([`factored_terms`]): a rational
/// coefficient times its parts, a monomial or a parenthesised factored sum each.
#[derive(Clone, Debug, PartialEq)]
pub struct FactoredTerm {
    /// The term's coefficient.
    pub coeff: Q,
    /// Its factors, multiplied in order (none: the coefficient alone).
    pub parts: Vec<Part>,
}

/// A factor of a [`FactoredTerm`].
#[derive(Clone, Debug, PartialEq)]
pub enum Part {
    /// A monomial of parameters (and constant-angle sines/cosines).
    Mono(Mono),
    /// A sum, in factored form itself.
    Paren(Vec<FactoredTerm>),
}

/// `p` with common factors pulled out greedily, as a sum of terms: plain terms first (positive
/// before negative), then products of a factor and a parenthesised sum. It is what
/// [`Printer::poly_factored`] prints, and what the emitter computes a parameter group from,
/// so the code reads like the docs and a sum of parameters is written once per product it
/// enters instead of multiplied out. Deterministic in the canonical `p`; it re-expands to `p`.
pub fn factored_terms(p: &Poly, depth: usize) -> Vec<FactoredTerm> {
    let plain_terms = |terms: &[(Mono, Q)]| {
        let mut v: Vec<FactoredTerm> = terms
            .iter()
            .map(|(m, c)| FactoredTerm {
                coeff: c.clone(),
                parts: if m.is_one() { Vec::new() } else { vec![Part::Mono(m.clone())] },
            })
            .collect();
        v.sort_by_key(|t| t.coeff.is_negative());
        v
    };
    let pairs = factor_pairs(p, depth);
    if pairs.len() == 1 && pairs[0].1.as_constant().is_some_and(|c| c.is_one()) {
        return plain_terms(pairs[0].0.terms());
    }
    let mut plain: Vec<(Mono, Q)> = Vec::new();
    let mut products: Vec<(Poly, Poly)> = Vec::new();
    for (outer, inner) in pairs {
        if inner.as_constant().is_some_and(|c| c.is_one()) {
            plain.extend(outer.terms().iter().cloned());
        } else {
            products.push((outer, inner));
        }
    }
    let mut out = plain_terms(&plain);
    let part = |q: &Poly| {
        if q.len() == 1 { Part::Mono(q.terms()[0].0.clone()) } else { Part::Paren(factored_terms(q, depth + 1)) }
    };
    for (outer, inner) in products {
        let (k, outer) = if outer.len() == 1 {
            let (m, c) = &outer.terms()[0];
            (c.clone(), Poly::term(m.clone(), Q::ONE))
        } else {
            (Q::ONE, outer)
        };
        let coeff = if inner.len() == 1 { &k * &inner.terms()[0].1 } else { k };
        out.push(FactoredTerm { coeff, parts: vec![part(&outer), part(&inner)] });
    }
    out
}

/// The polynomial a factored form stands for: [`factored_terms`] re-expanded.
pub fn expand_factored(terms: &[FactoredTerm]) -> Poly {
    let mut sum = Poly::zero();
    for t in terms {
        let mut prod = Poly::constant(t.coeff.clone());
        for part in &t.parts {
            prod = match part {
                Part::Mono(m) => prod.mul_term(m, &Q::ONE),
                Part::Paren(inner) => prod.mul(&expand_factored(inner)),
            };
        }
        sum = &sum + &prod;
    }
    sum
}

/// The number of monomials written in a factored form (each term's, and its sums').
pub fn factored_size(terms: &[FactoredTerm]) -> usize {
    terms
        .iter()
        .map(|t| {
            1 + t.parts.iter().map(|p| if let Part::Paren(inner) = p { factored_size(inner) } else { 0 }).sum::<usize>()
        })
        .sum()
}

/// Greedy factoring: `p = sum outer_k * inner_k`. Repeatedly pulls the
/// variable shared by the most terms (at least two) out of the remaining
/// terms, then merges products whose inner factors are equal
/// (`m_G*C + m_W*C = (m_G + m_W)*C`).
fn factor_pairs(p: &Poly, depth: usize) -> Vec<(Poly, Poly)> {
    let mut rest = p.clone();
    let mut pairs: Vec<(Poly, Poly)> = Vec::new();
    while depth < 6 && rest.len() > 1 {
        let mut counts: Vec<(Var, usize)> = Vec::new();
        for (m, _) in rest.terms() {
            for (v, _) in m.factors() {
                match counts.iter_mut().find(|(w, _)| w == v) {
                    Some(c) => c.1 += 1,
                    None => counts.push((*v, 1)),
                }
            }
        }
        counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let Some(&(v, n)) = counts.first() else { break };
        if n < 2 {
            break;
        }
        let with: Vec<(Mono, Q)> = rest.terms().iter().filter(|(m, _)| m.exp(v) > 0).cloned().collect();
        let without: Vec<(Mono, Q)> = rest.terms().iter().filter(|(m, _)| m.exp(v) == 0).cloned().collect();
        let inner = Poly::from_terms(with.into_iter().map(|(m, c)| (m.with_exp(v, m.exp(v) - 1), c)));
        pairs.push((Poly::var(v), inner));
        rest = Poly::from_terms(without);
    }
    if !rest.is_zero() {
        pairs.insert(0, (rest, Poly::one()));
    }
    // Flatten `v*(w*X)` into `(v*w)*X` while the inner factor is a single
    // product, then merge products with equal inner factors.
    let pairs: Vec<(Poly, Poly)> = pairs
        .into_iter()
        .map(|(mut o, mut i)| {
            while i.len() > 1 {
                match common_factor(&i) {
                    Some((v, rest)) if rest.len() > 1 => {
                        o = o.mul_var(v);
                        i = rest;
                    }
                    _ => break,
                }
            }
            (o, i)
        })
        .collect();
    let mut merged: Vec<(Poly, Poly)> = Vec::new();
    for (o, i) in pairs {
        let (k, prim) = if i.as_constant().is_some() { (Q::ONE, i.clone()) } else { i.primitive() };
        match merged.iter_mut().find(|(_, j)| *j == prim) {
            Some(e) if !prim.as_constant().is_some_and(|c| c.is_one()) => e.0 = &e.0 + &o.scale(&k),
            _ => merged.push((o.scale(&k), prim)),
        }
    }
    merged
}

/// A variable dividing every term of `p`, with the quotient.
fn common_factor(p: &Poly) -> Option<(Var, Poly)> {
    let first = p.terms().first()?;
    let v = first.0.factors().iter().map(|(v, _)| *v).find(|v| p.terms().iter().all(|(m, _)| m.exp(*v) > 0))?;
    Some((v, Poly::from_terms(p.terms().iter().map(|(m, c)| (m.with_exp(v, m.exp(v) - 1), c.clone())))))
}

#[cfg(test)]
mod tests {
    use super::{latex_break, latex_label, latex_name};

    #[test]
    fn latex_names_read_as_one_symbol() {
        assert_eq!(latex_name("I_Hxx"), "I_{Hxx}");
        assert_eq!(latex_name("alpha_1"), "\\alpha_{1}");
        assert_eq!(latex_name("b_phi"), "b_{\\phi}");
        assert_eq!(latex_name("phi"), "\\phi");
        assert_eq!(latex_name("g"), "g");
        assert_eq!(latex_name("m2"), "m2");
        // Several letters would render as a product t i l t.
        assert_eq!(latex_name("tilt"), "\\mathrm{tilt}");
        assert_eq!(latex_name("tilt_L"), "\\mathrm{tilt}_{L}");
        assert_eq!(latex_name("x_a_b"), "x_{a,b}");
        // No reading as base and subscripts: one upright symbol, never a dangling `_`.
        assert_eq!(latex_name("_x"), "\\mathrm{\\_x}");
        assert_eq!(latex_name("x_"), "\\mathrm{x\\_}");
        assert_eq!(latex_name("a__b"), "\\mathrm{a\\_\\_b}");
    }

    #[test]
    fn long_sums_break_outside_groups_and_keep_each_line_balanced() {
        let terms: Vec<String> = (0..40).map(|k| format!("a_{{{k}}} \\frac{{1}}{{2}} \\sin{{x - y}}")).collect();
        let inner = terms.join(" + ");
        let expr = format!("b - \\left({inner}\\right) \\ddot{{q}} + c");
        let lines = latex_break(&expr, 150);
        assert!(lines.len() > 5, "{lines:?}");
        // Undoing the breaks gives the expression back.
        let undone: Vec<String> = lines.iter().map(|l| l.replace("\\right.", "").replace("\\left. ", "")).collect();
        assert_eq!(undone.join(" "), expr);
        for l in &lines {
            assert!(l.len() <= 150 + 40, "{l}");
            assert_eq!(l.matches("\\left").count(), l.matches("\\right").count(), "{l}");
            assert_eq!(l.matches('{').count(), l.matches('}').count(), "{l}");
        }
        assert!(lines[1..].iter().all(|l| l.trim_start_matches("\\left. ").starts_with(['+', '-'])));
        assert_eq!(latex_break("a + b", 150), vec!["a + b"]);
    }

    #[test]
    fn body_labels_with_underscores_are_one_upright_name() {
        assert_eq!(latex_label("crown.cage"), "\\mathrm{crown.cage}");
        assert_eq!(latex_label("crown_unit.cage"), "\\mathrm{crown\\_unit.cage}");
        assert_eq!(latex_label("H"), "H");
    }
}
