//! gyrodyn-emit: Rust code for the equations of motion of a gyrodyn layout.
//!
//! The emitter is an ordinary library so the same code serves the
//! `derive!()` proc-macro (`gyrodyn-codegen`), the CLI's `gyrodyn emit`, and
//! the checked-in `generated/` crate. It takes a finished derivation and
//! returns a `proc_macro2::TokenStream` with, for the layout:
//!
//! * `Params` — one `pub f64` field per spec parameter (SI) and `Default`
//!   with the spec's values;
//! * `DOF`, `COORDINATES`, and the spec's `LIMITS` and `NOMINAL_RATES` per
//!   coordinate (metadata for simulation; the equations do not use them);
//! * `Model` — built by `Model::new(params)`, which computes every
//!   parameter-only quantity once (the parameter groups, then each constant
//!   as a multiple of one: [`constants`]); then `inverse_dynamics`, `mass_matrix`,
//!   `bias_forces`, `forward_dynamics`, `kinetic_energy`,
//!   `potential_energy`, `params`.
//!
//! The functions evaluate exactly the polynomials that `gyrodyn derive`
//! prints, rearranged by multivariate Horner with shared subexpressions
//! ([`dag`]); sin and cos of each angle are computed once; nothing
//! allocates or panics, and the code needs only `core` when emitted with
//! [`Math::Libm`]. The same graph also runs without compiling it ([`tape`]), for the CLI's inner
//! loops.

pub mod constants;
pub mod dag;
pub mod tape;

use constants::Plan;
use dag::{Dag, Flops, Node};
/// Resource limits of a derivation (re-exported for `derive!()`'s options).
pub use gyrodyn_deriver::Limits;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::model::Model as SpecModel;
use gyrodyn_deriver::poly::{Mono, Poly, Var, VarKind};
use gyrodyn_deriver::print::Style;
use gyrodyn_deriver::print::{FactoredTerm, Part};
use gyrodyn_deriver::rational::Q;
use gyrodyn_deriver::regressor::{Column, ColumnKind};
use gyrodyn_deriver::report::equations_text;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

/// Which math functions the generated code calls.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Math {
    /// `f64::sin_cos` etc. from `std`.
    #[default]
    Std,
    /// `libm::sin`, `libm::cos` (for `#![no_std]`; the user crate depends on `libm`).
    Libm,
    /// `std` when the *emitting crate's* feature `std` is on, else `libm`
    /// (used by the checked-in `generated/` crate).
    CfgStd,
}

/// Emitter options.
#[derive(Clone, Debug)]
pub struct Options {
    /// Math backend.
    pub math: Math,
    /// Path expression (Rust source, e.g. `concat!(env!("CARGO_MANIFEST_DIR"), "/specs/x.yaml")`)
    /// of the spec, emitted as `include_str!` so that cargo rebuilds the
    /// user crate when the YAML changes. `None` emits nothing.
    pub track_path: Option<TokenStream>,
    /// Most terms, in total, of the constants `Model::new` computes ([`Limits::max_constant_terms`]).
    pub max_constant_terms: usize,
}

impl Default for Options {
    /// `std` math, no tracked path, the default [`Limits::max_constant_terms`].
    fn default() -> Self {
        Options { math: Math::Std, track_path: None, max_constant_terms: Limits::default().max_constant_terms }
    }
}

/// The emitter refused a layout whose parameter-only constants (computed in `Model::new`) would
/// have more terms in total than [`Options::max_constant_terms`]: the code would take minutes
/// or hours to compile. Located at the body whose energy has the most terms, where a long sum
/// of parameters (a COM written as `a + b + ...`) usually is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConstantsError {
    /// Terms of the constants, in total.
    pub terms: usize,
    /// The limit.
    pub limit: usize,
    /// The body whose energy has the most terms, and that count.
    pub body: String,
    /// Terms of that body's energy (kinetic and potential).
    pub body_terms: usize,
    /// That body's spec key.
    pub key: gyrodyn_deriver::model::Source,
}

impl ConstantsError {
    /// The error as a diagnostic of spec `file`, at the body ([`Kind::Limit`](gyrodyn_deriver::diag::Kind::Limit)).
    pub fn diagnostic(&self, file: &str) -> gyrodyn_deriver::diag::Diagnostic {
        gyrodyn_deriver::diag::Diagnostic::error(
            file,
            self.key.loc,
            &self.key.path,
            format!(
                "the emitted code's parameter-only constants (Model::new) would have {} terms, over the limit of {} (max_constant_terms); the largest energy is body `{}`'s, {} terms (its mass, COM, inertia and position, with its mount's, enter it)",
                self.terms, self.limit, self.body, self.body_terms
            ),
        )
        .with_help(
            "a sum of parameters (a COM written as `z1 + z2 + ...`) multiplies out where it enters squared (an inertia group has the COM's height squared): give the sum a parameter of its own; or raise the limit with `--max-constant-terms N` if the layout is genuine (the code may take many minutes to compile)",
        )
        .of_kind(gyrodyn_deriver::diag::Kind::Limit)
    }
}

/// Operation counts of the emitted functions.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Per function: name and operation count per call.
    pub functions: Vec<(String, Flops)>,
    /// Number of hoisted constants computed in `Model::new`.
    pub constants: usize,
    /// Parameter groups `Model::new` computes (in factored form) for the constants.
    pub groups: usize,
    /// Constants with parameters that are no multiple of a group or parameter monomial, so
    /// written out multiplied out (see [`constants`]; a plain number is not counted).
    pub constants_written_out: usize,
}

/// The emitted code and its operation counts.
pub struct Emitted {
    /// The items, ready to splice into a module.
    pub tokens: TokenStream,
    /// Operation counts.
    pub report: Report,
}

/// Names used in the generated code for state variables.
fn state_ident(m: &SpecModel, v: Var) -> Ident {
    let c = &m.coords[v.index()].name;
    match v.kind() {
        VarKind::Sin => format_ident!("s_{}", c),
        VarKind::Cos => format_ident!("c_{}", c),
        VarKind::Pos => format_ident!("q_{}", c),
        VarKind::Vel => format_ident!("qd_{}", c),
        _ => format_ident!("qdd_{}", c),
    }
}

/// A float literal; `Literal::f64_unsuffixed` asserts finiteness, so a non-finite value would
/// become NaN through an expression rather than a panic. None arrives: the engine refuses a
/// torque or energy coefficient beyond a double's range (`check_range`), and the constants'
/// [`Plan`] computes no constant from a group that has one (tests/specs/wide_group.yaml).
/// A magnitude of 1e16 and more, or under 1e-5, is written in exponent form (`1e300`, not three
/// hundred digits); the others as `Literal::f64_unsuffixed` writes them.
fn lit(x: f64) -> TokenStream {
    if !x.is_finite() {
        return quote! { f64::NAN };
    }
    if x != 0.0
        && !(1e-5..1e16).contains(&x.abs())
        && let Ok(l) = format!("{:e}", x.abs()).parse::<Literal>()
    {
        return if x < 0.0 {
            quote! { -#l }
        } else {
            quote! { #l }
        };
    }
    let l = Literal::f64_unsuffixed(x);
    quote! { #l }
}

fn idx(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// The most temporaries a function binds with `let` (one per shared subexpression); past it,
/// they are the elements of an array `t`. Each `let` opens a debug-info scope nested in the
/// previous one, and LLVM overflows its stack on a few thousand of them in a debug build (the
/// mass matrix of forty gyroscopes did). No shipped spec comes near.
pub const MAX_LETS: usize = 1000;

/// The most operations one emitted expression nests before its value is bound to a `let` (or,
/// in `Model::new`, accumulated in statements). rustc (and prettyplease) recurse once per nesting
/// level, and overflow their stacks on a few thousand: a flat sum of 7,268 terms did, and a
/// large layout's sums reach that. In `Model::new` the accumulation keeps the order of
/// operations; in the functions, binding a subexpression evaluates it as the graph groups it
/// (`a + (b + c)`), where the unbound text reads `a + b + c`: a difference of rounding. No
/// shipped spec comes near this depth, so their code reads as one expression per quantity.
pub const MAX_EXPRESSION_DEPTH: usize = 64;

/// Emits straight-line code computing the roots; returns statements and
/// the expressions (identifiers or literals) of each root.
fn lower(m: &SpecModel, dag: &Dag, roots: &[Option<usize>]) -> (TokenStream, Vec<TokenStream>, Flops) {
    let live: Vec<usize> = roots.iter().flatten().copied().collect();
    let order = dag.reachable(&live);
    let mut uses = vec![0usize; dag.nodes.len()];
    for &i in &order {
        match dag.nodes[i] {
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                uses[a] += 1;
                uses[b] += 1;
            }
            Node::Neg(a) => uses[a] += 1,
            _ => {}
        }
    }
    for &r in &live {
        uses[r] += 1;
    }
    // Trigonometric and state loads first.
    let mut body = TokenStream::new();
    let mut trig = 0usize;
    let mut states: Vec<Var> = order
        .iter()
        .filter_map(|&i| match dag.nodes[i] {
            Node::State(v) => Some(v),
            _ => None,
        })
        .collect();
    states.sort();
    let mut angles: Vec<usize> =
        states.iter().filter(|v| matches!(v.kind(), VarKind::Sin | VarKind::Cos)).map(|v| v.index()).collect();
    // Sines sort before cosines, so an angle appears twice apart: sort first.
    angles.sort_unstable();
    angles.dedup();
    for a in angles {
        let has_s = states.contains(&Var::sin(a));
        let has_c = states.contains(&Var::cos(a));
        let (s, c) = (state_ident(m, Var::sin(a)), state_ident(m, Var::cos(a)));
        let ai = idx(a);
        body.extend(match (has_s, has_c) {
            (true, true) => {
                trig += 2;
                quote! { let (#s, #c) = sin_cos(q[#ai]); }
            }
            (true, false) => {
                trig += 1;
                quote! { let #s = sin(q[#ai]); }
            }
            _ => {
                trig += 1;
                quote! { let #c = cos(q[#ai]); }
            }
        });
    }
    for v in &states {
        let id = state_ident(m, *v);
        let i = idx(v.index());
        match v.kind() {
            VarKind::Pos => body.extend(quote! { let #id = q[#i]; }),
            VarKind::Vel => body.extend(quote! { let #id = qd[#i]; }),
            VarKind::Acc => body.extend(quote! { let #id = qdd[#i]; }),
            _ => {}
        }
    }
    // Each interior node used more than once (or a root), or nested deeper than
    // MAX_EXPRESSION_DEPTH, gets a `let`.
    let interior = |i: usize| matches!(dag.nodes[i], Node::Add(..) | Node::Sub(..) | Node::Mul(..) | Node::Neg(..));
    let mut depth = vec![0usize; dag.nodes.len()];
    let mut bound = vec![false; dag.nodes.len()];
    for &i in &order {
        depth[i] = match dag.nodes[i] {
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => 1 + depth[a].max(depth[b]),
            Node::Neg(a) => 1 + depth[a],
            _ => 0,
        };
        if interior(i) && (uses[i] > 1 || depth[i] >= MAX_EXPRESSION_DEPTH) {
            bound[i] = true;
            depth[i] = 0;
        }
    }
    // Past MAX_LETS temporaries, they are the elements of one array (see MAX_LETS for why).
    let n_bound = bound.iter().filter(|b| **b).count();
    let in_array = n_bound > MAX_LETS;
    if in_array {
        let n = idx(n_bound);
        body.extend(quote! { let mut t = [0.0f64; #n]; });
    }
    let mut expr: Vec<Option<TokenStream>> = vec![None; dag.nodes.len()];
    let mut n_tmp = 0usize;
    for &i in &order {
        // Operand `j` of node `i`, in parentheses if it is written out (not bound) and of one of
        // the kinds `wrap`.
        let operand = |j: usize, wrap: &[Shape]| {
            let e = &expr[j];
            let kind = match dag.nodes[j] {
                Node::Add(..) | Node::Sub(..) => Some(Shape::Sum),
                Node::Mul(..) => Some(Shape::Product),
                Node::Neg(..) => Some(Shape::Neg),
                Node::K(_) | Node::State(_) => None,
            };
            if !bound[j] && kind.is_some_and(|k| wrap.contains(&k)) {
                quote! { (#e) }
            } else {
                quote! { #e }
            }
        };
        let e = match &dag.nodes[i] {
            Node::K(j) => {
                let j = idx(*j);
                quote! { k[#j] }
            }
            Node::State(v) => {
                let id = state_ident(m, *v);
                quote! { #id }
            }
            // Parentheses where precedence needs them, none around a temporary or a leaf. The
            // right operand of `+` and `*` is not parenthesised: a chain the graph groups to the
            // right (`x + (a + b)`) reads, and is evaluated, left to right (`x + a + b`), which
            // keeps the code readable; the difference is one of rounding (see
            // MAX_EXPRESSION_DEPTH).
            Node::Add(a, b) => {
                let (x, y) = (&expr[*a], &expr[*b]);
                quote! { #x + #y }
            }
            Node::Sub(a, b) => {
                let (x, y) = (&expr[*a], operand(*b, &[Shape::Sum, Shape::Neg]));
                quote! { #x - #y }
            }
            Node::Mul(a, b) => {
                let (x, y) = (operand(*a, &[Shape::Sum]), operand(*b, &[Shape::Sum]));
                quote! { #x * #y }
            }
            Node::Neg(a) => {
                let x = operand(*a, &[Shape::Sum, Shape::Product, Shape::Neg]);
                quote! { -#x }
            }
        };
        if bound[i] {
            let t = if in_array {
                let j = idx(n_tmp);
                body.extend(quote! { t[#j] = #e; });
                quote! { t[#j] }
            } else {
                let t = format_ident!("t{}", n_tmp);
                body.extend(quote! { let #t = #e; });
                quote! { #t }
            };
            n_tmp += 1;
            expr[i] = Some(t);
        } else {
            expr[i] = Some(e);
        }
    }
    let outs = roots.iter().map(|r| r.and_then(|r| expr[r].clone()).unwrap_or_else(|| quote! { 0.0 })).collect();
    let mut flops = dag.flops(&live);
    flops.trig = trig;
    (body, outs, flops)
}

/// What an operand of [`lower`]'s output is written as, for its parentheses.
#[derive(Copy, Clone, PartialEq, Eq)]
enum Shape {
    /// `a + b` or `a - b`.
    Sum,
    /// `a * b`.
    Product,
    /// `-a`.
    Neg,
}

/// `first op1 x1 op2 x2 ...`, evaluated left to right. A chain longer than
/// [`MAX_EXPRESSION_DEPTH`] is accumulated in `let mut #acc` over statements appended to
/// `stmts` (same order of operations, so the same value) and the expression is `#acc`.
fn chain(
    first: TokenStream,
    rest: Vec<(TokenStream, TokenStream)>,
    acc: &Ident,
    stmts: &mut TokenStream,
) -> TokenStream {
    let fold = |e, part: &[(TokenStream, TokenStream)]| part.iter().fold(e, |e, (op, x)| quote! { #e #op #x });
    let (head, tail) = rest.split_at(rest.len().min(MAX_EXPRESSION_DEPTH - 1));
    let head = fold(first, head);
    if tail.is_empty() {
        return head;
    }
    stmts.extend(quote! { let mut #acc = #head; });
    for part in tail.chunks(MAX_EXPRESSION_DEPTH - 1) {
        let e = fold(quote! { #acc }, part);
        stmts.extend(quote! { #acc = #e; });
    }
    quote! { #acc }
}

/// The factors of a parameter monomial: `p.<name>` per parameter, `sin_<name>` /
/// `cos_<name>` per sine or cosine of an angle parameter (precomputed), repeated by exponent.
fn mono_tokens(m: &SpecModel, mono: &Mono) -> Vec<TokenStream> {
    let mut factors = Vec::new();
    for &(v, e) in mono.factors() {
        let name = &m.params[v.index()].name;
        let id = match v.kind() {
            VarKind::Param => {
                let f = format_ident!("{}", name);
                quote! { p.#f }
            }
            VarKind::SinConst => {
                let f = format_ident!("sin_{}", name);
                quote! { #f }
            }
            _ => {
                let f = format_ident!("cos_{}", name);
                quote! { #f }
            }
        };
        for _ in 0..e {
            factors.push(id.clone());
        }
    }
    factors
}

/// One signed product of a sum: `|c|` (left out when it is one and there are factors), then
/// `factors`; negative when `c` is.
fn signed_product(c: &Q, mut factors: Vec<TokenStream>) -> (bool, Vec<TokenStream>) {
    if !(c.is_one() || c.is_minus_one()) || factors.is_empty() {
        let l = lit(c.to_f64().abs());
        factors.insert(0, quote! { #l });
    }
    (c.is_negative(), factors)
}

/// The expression `±t0 ± t1 ...` of signed products, evaluated left to right; a sum or
/// product longer than [`MAX_EXPRESSION_DEPTH`] is computed in a block of statements (see
/// [`chain`]).
fn signed_sum(terms: Vec<(bool, Vec<TokenStream>)>) -> TokenStream {
    let mut stmts = TokenStream::new();
    let mut products = Vec::new();
    for (t, (neg, factors)) in terms.into_iter().enumerate() {
        let mut it = factors.into_iter();
        let first = it.next().unwrap_or_else(|| quote! { 1.0 });
        let prod = chain(first, it.map(|f| (quote! { * }, f)).collect(), &format_ident!("f{}", t), &mut stmts);
        products.push((neg, prod));
    }
    let mut it = products.into_iter();
    let (neg, first) = it.next().unwrap_or((false, quote! { 0.0 }));
    // `-a * b` is `(-a) * b`, the same double as `-(a * b)` (negation is exact).
    let start = if neg {
        quote! { -#first }
    } else {
        first
    };
    let rest = it.map(|(neg, t)| if neg { (quote! { - }, t) } else { (quote! { + }, t) }).collect();
    let sum = chain(start, rest, &format_ident!("s"), &mut stmts);
    if stmts.is_empty() {
        sum
    } else {
        quote! { { #stmts #sum } }
    }
}

/// The statement `#target = <poly>;` computing a parameter-only polynomial, multiplied out,
/// from `p: &Params` and the precomputed sines/cosines of angle parameters.
fn param_assign(m: &SpecModel, poly: &Poly, target: TokenStream) -> TokenStream {
    if poly.is_zero() {
        return quote! { #target = 0.0; };
    }
    let terms = poly.terms().iter().map(|(mono, c)| signed_product(c, mono_tokens(m, mono))).collect();
    let sum = signed_sum(terms);
    quote! { #target = #sum; }
}

/// A parameter-only polynomial in its factored form
/// ([`factored_terms`](gyrodyn_deriver::print::factored_terms)), as an expression.
fn factored_expr(m: &SpecModel, terms: &[FactoredTerm]) -> TokenStream {
    let products = terms
        .iter()
        .map(|t| {
            let mut factors = Vec::new();
            for part in &t.parts {
                match part {
                    Part::Mono(mono) => factors.extend(mono_tokens(m, mono)),
                    Part::Paren(inner) => {
                        let e = factored_expr(m, inner);
                        factors.push(quote! { (#e) });
                    }
                }
            }
            signed_product(&t.coeff, factors)
        })
        .collect();
    signed_sum(products)
}

/// `Model::new`'s statements after the angle parameters' sines and cosines: each group the
/// [`Plan`] uses (`let a2 = ...;`, factored), then every constant, as a multiple of a group or
/// a parameter monomial (`k[4] = -2.0 * a2;`) or written out; and the matching text for the docs.
fn constants_code(m: &SpecModel, columns: &[Column], plan: &Plan, constants: &[Poly]) -> (TokenStream, String) {
    let pr = gyrodyn_deriver::print::Printer::new(m, Style::Text);
    let mut code = TokenStream::new();
    let mut doc = String::new();
    for (j, f) in &plan.groups {
        let id = format_ident!("{}", columns[*j].name);
        let e = factored_expr(m, f);
        code.extend(quote! { let #id = #e; });
        doc += &format!("{} = {}\n", columns[*j].name, pr.poly_factored(&columns[*j].theta));
    }
    let nk = idx(constants.len());
    code.extend(quote! { let mut k = [0.0f64; #nk]; });
    for (i, (c, multiple)) in constants.iter().zip(&plan.multiples).enumerate() {
        let target = {
            let li = idx(i);
            quote! { k[#li] }
        };
        match multiple {
            Some((j, q)) => {
                let factors = match &columns[*j].kind {
                    ColumnKind::Group(_) => {
                        let id = format_ident!("{}", columns[*j].name);
                        vec![quote! { #id }]
                    }
                    ColumnKind::Params(mono) => mono_tokens(m, mono),
                };
                let sum = signed_sum(vec![signed_product(q, factors)]);
                code.extend(quote! { #target = #sum; });
                doc += &format!("k[{i}] = {}\n", pr.combination(&[(columns[*j].name.clone(), q.clone())]));
            }
            None => {
                code.extend(param_assign(m, c, target));
                doc += &format!("k[{i}] = {}\n", pr.poly_factored(c));
            }
        }
    }
    (code, doc)
}

/// The expression graph of every emitted function, with its hoisted constants.
struct Hoisted {
    dag: Dag,
    tau_nodes: Vec<Option<usize>>,
    /// The upper triangle of the mass matrix, row by row.
    mass_flat: Vec<Option<usize>>,
    bias_nodes: Vec<Option<usize>>,
    ke_node: Option<usize>,
    pe_node: Option<usize>,
}

/// Builds [`Hoisted`] for a derivation: the torques, the mass matrix (`M_ij`, the coefficient
/// of `qdd_j` in `tau_i`), the bias forces (the torques without their acceleration terms), and
/// the kinetic and potential energies, sharing nodes and constants.
fn hoist(d: &gyrodyn_deriver::lagrange::Derivation) -> Hoisted {
    let n = d.model.coords.len();
    let mut dag = Dag::default();
    let tau_nodes = dag.build_cheapest(&d.tau);
    let mut mass_flat: Vec<Option<usize>> = Vec::with_capacity(n * (n + 1) / 2);
    for (i, tau_i) in d.tau.iter().enumerate() {
        for j in i..n {
            mass_flat.push(dag.build(&tau_i.partial(Var::acc(j))));
        }
    }
    let bias_polys: Vec<Poly> = d
        .tau
        .iter()
        .map(|t| {
            Poly::from_terms(
                t.terms().iter().filter(|(mo, _)| !mo.factors().iter().any(|(v, _)| v.kind() == VarKind::Acc)).cloned(),
            )
        })
        .collect();
    let bias_nodes = dag.build_cheapest(&bias_polys);
    let (ke, pe) = (d.kinetic_energy(), d.potential_energy());
    let ke_node = dag.build(&ke);
    let pe_node = dag.build(&pe);
    Hoisted { dag, tau_nodes, mass_flat, bias_nodes, ke_node, pe_node }
}

/// Emits the code for a derivation, or refuses it when its constants are over
/// [`Options::max_constant_terms`] (checked before the costly part of the emission).
pub fn emit(out: &Output, opts: &Options) -> Result<Emitted, ConstantsError> {
    let d = &out.derivation;
    let m = &d.model;
    let n = m.coords.len();
    // The lint groups the generated items allow: generated code, not the user's to restyle
    // (clippy::all, and pedantic and nursery for users who deny those; a 6,000-parameter `Params`
    // trips `large_stack_arrays`).
    let quiet = quote! { clippy::all, clippy::pedantic, clippy::nursery };
    let Hoisted { dag, tau_nodes, mass_flat, bias_nodes, ke_node, pe_node } = hoist(d);
    // The two doc lines that depend on whether the layout has springs.
    let (bias_doc, pe_doc) = if d.elastic.is_zero() {
        (
            " gyroscopic terms, gravity and damping.",
            " Gravitational potential energy (J), zero with every COM at the neck pivot's height.",
        )
    } else {
        (
            " gyroscopic terms, gravity, damping and the joints' springs.",
            " Potential energy (J): gravity's, zero with every COM at the neck pivot's height, plus the joints' springs' `k (q - rest)^2 / 2`.",
        )
    };
    let columns = gyrodyn_deriver::regressor::Regressor::new(m, &out.equations).columns;
    let plan = Plan::new(&columns, &dag.constants);
    check_constants(out, plan.terms(&dag.constants), opts.max_constant_terms)?;

    let (tau_body, tau_out, tau_f) = lower(m, &dag, &tau_nodes);
    let (mass_body, mass_out, mass_f) = lower(m, &dag, &mass_flat);
    let (bias_body, bias_out, bias_f) = lower(m, &dag, &bias_nodes);
    let (ke_body, ke_out, ke_f) = lower(m, &dag, &[ke_node]);
    let (pe_body, pe_out, pe_f) = lower(m, &dag, &[pe_node]);

    // Mass matrix entries, mirrored.
    let mut mass_assign = TokenStream::new();
    let mut at = 0;
    for i in 0..n {
        for j in i..n {
            let e = &mass_out[at];
            at += 1;
            let (li, lj) = (idx(i), idx(j));
            if i == j {
                mass_assign.extend(quote! { m[#li][#li] = #e; });
            } else {
                mass_assign.extend(quote! { m[#li][#lj] = #e; m[#lj][#li] = m[#li][#lj]; });
            }
        }
    }

    // Params.
    let fields: Vec<TokenStream> = m
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let id = format_ident!("{}", p.name);
            let unit = gyrodyn_deriver::report::si_unit(m, i);
            let mut doc =
                if p.estimate { format!("`{}` ({unit}, estimate)", p.name) } else { format!("`{}` ({unit})", p.name) };
            if let Some(note) = &p.note {
                doc += &format!(": {}", doc_text(note));
            }
            let doc = doc_attrs(&doc);
            quote! { #doc pub #id: f64, }
        })
        .collect();
    // `derive(PartialEq)` chains every field's comparison with `&&` in one expression, which
    // rustc overflows its stack on with thousands of parameters: past MAX_EXPRESSION_DEPTH the
    // comparison is written out, one statement per field (the same result: f64's `!=` is the
    // negation of its `==`).
    let (params_derive, params_eq) = if m.params.len() <= MAX_EXPRESSION_DEPTH {
        (quote! { #[derive(Clone, Copy, Debug, PartialEq)] }, TokenStream::new())
    } else {
        let ids = m.params.iter().map(|p| format_ident!("{}", p.name));
        (
            quote! { #[derive(Clone, Copy, Debug)] },
            quote! {
                #[allow(#quiet)]
                impl PartialEq for Params {
                    #[allow(non_snake_case)]
                    fn eq(&self, other: &Self) -> bool {
                        #(if self.#ids != other.#ids { return false; })*
                        true
                    }
                }
            },
        )
    };
    let defaults: Vec<TokenStream> = m
        .params
        .iter()
        .map(|p| {
            let id = format_ident!("{}", p.name);
            let v = lit(p.value);
            quote! { #id: #v, }
        })
        .collect();
    // The sines and cosines the constants use (an angle parameter may enter only as itself: a
    // spring's rest angle).
    let trig_used: std::collections::BTreeSet<usize> = plan
        .written(&columns, &dag.constants)
        .into_iter()
        .flat_map(Poly::vars)
        .filter(|v| matches!(v.kind(), VarKind::SinConst | VarKind::CosConst))
        .map(|v| v.index())
        .collect();
    let angle_params: Vec<TokenStream> = m
        .params
        .iter()
        .enumerate()
        .filter(|(i, p)| p.angle && trig_used.contains(i))
        .map(|(_, p)| {
            let id = format_ident!("{}", p.name);
            let (s, c) = (format_ident!("sin_{}", p.name), format_ident!("cos_{}", p.name));
            quote! { let (#s, #c) = sin_cos(p.#id); }
        })
        .collect();
    let nk = dag.constants.len();
    let (consts, const_doc) = constants_code(m, &columns, &plan, &dag.constants);
    let new_doc = format!(
        "Computes every parameter-only quantity once: the parameter groups the functions below use, then from them the constant coefficients `k` of the functions' Horner form (a constant that is no combination of groups and parameters, multiplied out).\n\n```text\n{const_doc}```"
    );
    let new_doc = doc_attrs(&new_doc);
    let coord_names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
    let limits = m.coords.iter().map(|c| match c.limits {
        Some((lo, hi)) => {
            let (lo, hi) = (lit(lo), lit(hi));
            quote! { Some((#lo, #hi)) }
        }
        None => quote! { None },
    });
    let rates = m.coords.iter().map(|c| match c.nominal_rate {
        Some(r) => {
            let r = lit(r);
            quote! { Some(#r) }
        }
        None => quote! { None },
    });
    let eq_text = equations_text(d, &out.equations, Style::Text);
    let tau_doc = format!(
        "Generalised forces `tau = M(q) qdd + h(q, qd)` for the state `(q, qd, qdd)` (SI; coordinates in the order of [`COORDINATES`]).\n\nImplements exactly:\n\n```text\n{eq_text}```"
    );
    let tau_doc = doc_attrs(&tau_doc);
    let n_lit = idx(n);
    let nk_lit = idx(nk);
    let math = match opts.math {
        Math::Std => quote! {
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin_cos(x: f64) -> (f64, f64) { x.sin_cos() }
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin(x: f64) -> f64 { x.sin() }
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn cos(x: f64) -> f64 { x.cos() }
        },
        Math::Libm => quote! {
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin_cos(x: f64) -> (f64, f64) { (::libm::sin(x), ::libm::cos(x)) }
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin(x: f64) -> f64 { ::libm::sin(x) }
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn cos(x: f64) -> f64 { ::libm::cos(x) }
        },
        Math::CfgStd => quote! {
            #[cfg(feature = "std")]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin_cos(x: f64) -> (f64, f64) { x.sin_cos() }
            #[cfg(feature = "std")]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin(x: f64) -> f64 { x.sin() }
            #[cfg(feature = "std")]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn cos(x: f64) -> f64 { x.cos() }
            #[cfg(not(feature = "std"))]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin_cos(x: f64) -> (f64, f64) { (::libm::sin(x), ::libm::cos(x)) }
            #[cfg(not(feature = "std"))]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn sin(x: f64) -> f64 { ::libm::sin(x) }
            #[cfg(not(feature = "std"))]
            #[inline(always)]
            #[allow(dead_code, clippy::inline_always)]
            fn cos(x: f64) -> f64 { ::libm::cos(x) }
        },
    };
    let track = opts.track_path.as_ref().map(|p| quote! { const _: &str = include_str!(#p); });
    let name = &m.name;
    // The layout's name in a code span, unless a backtick in it would end the span: then as
    // plain text (doc_text), so that no name puts Markdown or HTML into the docs.
    let name = if name.contains('`') { doc_text(name) } else { format!("`{name}`") };
    let params_doc = format!("Parameters of the {name} layout, in SI units.");
    let params_doc = doc_attrs(&params_doc);
    let model_doc = format!("The {name} equations of motion with the parameter groups precomputed.");
    let model_doc = doc_attrs(&model_doc);
    let zero_state = (0..n).map(|_| quote! { 0.0 });
    let zero_state2 = zero_state.clone();
    let tokens = quote! {
        #track
        #math

        #params_doc
        #params_derive
        #[allow(non_snake_case, #quiet)]
        pub struct Params { #(#fields)* }
        #params_eq

        #[allow(#quiet)]
        impl Default for Params {
            /// The values given in the spec.
            fn default() -> Self { Params { #(#defaults)* } }
        }

        /// Number of generalised coordinates.
        pub const DOF: usize = #n_lit;

        /// Coordinate names, in order.
        pub const COORDINATES: [&str; DOF] = [#(#coord_names),*];

        /// The spec's travel limits `(lower, upper)` per coordinate (SI: rad or m), `None`
        /// where it gives none. The equations do not use them; they are for simulation.
        #[allow(clippy::approx_constant, clippy::unreadable_literal)]
        pub const LIMITS: [Option<(f64, f64)>; DOF] = [#(#limits),*];

        /// The spec's nominal rate per coordinate (rad/s; a wheel's `spin.speed`), `None`
        /// where it gives none.
        #[allow(clippy::approx_constant, clippy::unreadable_literal)]
        pub const NOMINAL_RATES: [Option<f64>; DOF] = [#(#rates),*];

        #model_doc
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[allow(#quiet)]
        pub struct Model {
            params: Params,
            k: [f64; #nk_lit],
        }

        impl Model {
            #new_doc
            #[allow(non_snake_case, #quiet)]
            pub fn new(params: Params) -> Self {
                let p = &params;
                #(#angle_params)*
                #consts
                Model { params, k }
            }

            /// The parameters the model was built with.
            #[must_use]
            #[allow(#quiet)]
            pub fn params(&self) -> &Params { &self.params }

            #tau_doc
            #[allow(unused_variables, non_snake_case, #quiet)]
            #[inline]
            pub fn inverse_dynamics(&self, q: &[f64; DOF], qd: &[f64; DOF], qdd: &[f64; DOF]) -> [f64; DOF] {
                let k = &self.k;
                #tau_body
                [#(#tau_out),*]
            }

            /// The mass matrix `M(q)` (symmetric positive definite): `M[i][j]` is the
            /// coefficient of `qdd[j]` in `tau[i]`.
            #[allow(unused_variables, non_snake_case, #quiet)]
            pub fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
                let k = &self.k;
                let mut m = [[0.0f64; DOF]; DOF];
                #mass_body
                #mass_assign
                m
            }

            /// Everything in `tau` except `M(q) qdd`: Coriolis, centrifugal and
            #[doc = #bias_doc]
            #[allow(unused_variables, non_snake_case, #quiet)]
            pub fn bias_forces(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> [f64; DOF] {
                let k = &self.k;
                #bias_body
                [#(#bias_out),*]
            }

            /// Accelerations from `M(q) qdd = tau - h(q, qd)`, solved by an in-place
            /// LDL^T factorisation (no allocation). Returns NaN entries if `M` is
            /// not positive definite, which only unphysical parameters can cause.
            #[allow(clippy::needless_range_loop, clippy::suboptimal_flops, clippy::many_single_char_names)]
            #[must_use]
            pub fn forward_dynamics(&self, q: &[f64; DOF], qd: &[f64; DOF], tau: &[f64; DOF]) -> [f64; DOF] {
                let mut m = self.mass_matrix(q);
                let h = self.bias_forces(q, qd);
                let mut x = [0.0f64; DOF];
                for i in 0..DOF {
                    x[i] = tau[i] - h[i];
                }
                for j in 0..DOF {
                    let mut dj = m[j][j];
                    for l in 0..j {
                        dj -= m[j][l] * m[j][l] * m[l][l];
                    }
                    m[j][j] = dj;
                    for i in (j + 1)..DOF {
                        let mut s = m[i][j];
                        for l in 0..j {
                            s -= m[i][l] * m[j][l] * m[l][l];
                        }
                        m[i][j] = s / dj;
                    }
                }
                for i in 0..DOF {
                    for l in 0..i {
                        x[i] -= m[i][l] * x[l];
                    }
                }
                for i in 0..DOF {
                    x[i] /= m[i][i];
                }
                for i in (0..DOF).rev() {
                    for l in (i + 1)..DOF {
                        x[i] -= m[l][i] * x[l];
                    }
                }
                x
            }

            /// Kinetic energy (J).
            #[allow(unused_variables, non_snake_case, #quiet)]
            pub fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64 {
                let k = &self.k;
                let qdd = [#(#zero_state),*];
                #ke_body
                #(#ke_out)*
            }

            #[doc = #pe_doc]
            #[allow(unused_variables, non_snake_case, #quiet)]
            pub fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
                let k = &self.k;
                let qd = [#(#zero_state2),*];
                #pe_body
                #(#pe_out)*
            }
        }

        #[allow(#quiet)]
        impl Default for Model {
            /// The model at the spec's parameter values.
            fn default() -> Self { Model::new(Params::default()) }
        }
    };
    let report = Report {
        functions: vec![
            ("inverse_dynamics".into(), tau_f),
            ("mass_matrix".into(), mass_f),
            ("bias_forces".into(), bias_f),
            ("kinetic_energy".into(), ke_f),
            ("potential_energy".into(), pe_f),
        ],
        constants: nk,
        groups: plan.groups.len(),
        constants_written_out: plan
            .multiples
            .iter()
            .zip(&dag.constants)
            .filter(|(c, k)| c.is_none() && k.as_constant().is_none())
            .count(),
    };
    Ok(Emitted { tokens, report })
}

/// Refuses a graph whose constants have more than `limit` terms in total (see [`ConstantsError`]).
fn check_constants(out: &Output, terms: usize, limit: usize) -> Result<(), ConstantsError> {
    if terms <= limit {
        return Ok(());
    }
    let m = &out.derivation.model;
    let size = |e: &gyrodyn_deriver::energy::BodyEnergy| e.kinetic.len() + e.potential.len();
    let largest = out.derivation.energies.iter().max_by_key(|e| size(e));
    let (body, body_terms, key) = match largest {
        Some(e) => (m.bodies[e.body].name.clone(), size(e), m.bodies[e.body].source.clone()),
        None => (String::new(), 0, gyrodyn_deriver::model::Source::default()),
    };
    Err(ConstantsError { terms, limit, body, body_terms, key })
}

/// Why [`emit_file`] wrote no file.
#[derive(Clone, Debug)]
pub enum FileError {
    /// The layout's constants are over the limit.
    Constants(ConstantsError),
    /// The emitted code does not parse: a bug in the emitter.
    Internal(String),
}

/// A whole generated source file: `//` preamble lines, `//!` module docs,
/// then the items, formatted by prettyplease.
pub fn emit_file(out: &Output, opts: &Options, preamble: &str, module_doc: &str) -> Result<String, FileError> {
    let e = emit(out, opts).map_err(FileError::Constants)?;
    let file: syn::File =
        syn::parse2(e.tokens).map_err(|err| FileError::Internal(format!("emitted code does not parse: {err}")))?;
    let mut text = String::new();
    for line in preamble.lines() {
        text += &format!("// {line}\n");
    }
    for line in module_doc.lines() {
        text += format!("//! {line}").trim_end();
        text += "\n";
    }
    if !text.is_empty() {
        text += "\n";
    }
    text += &prettyplease::unparse(&file);
    Ok(text)
}

/// The module of the generated crate a spec file's stem becomes (`-` as `_`), or why it cannot be
/// one: not a Rust identifier (`1abc`, `my spec`), a keyword (`fn`), or `lib` (the crate's own
/// `lib.rs`).
fn module_name(stem: &str) -> Result<String, String> {
    let module = stem.replace('-', "_");
    let identifier = module.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && module.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && module != "_";
    // (`gen` is a keyword of edition 2024 that syn takes as an identifier.)
    if !identifier || module == "gen" || syn::parse_str::<syn::Ident>(&module).is_err() {
        return Err(format!(
            "its name `{stem}` cannot be a module of the generated crate (letters, digits, `_` and `-`, not first a digit, and no Rust keyword): rename the file"
        ));
    }
    if module == "lib" {
        return Err("its name `lib` is the generated crate's own lib.rs: rename the file".into());
    }
    Ok(module)
}

/// The command that refreshes `generated/`.
pub const REFRESH_COMMAND: &str = "cargo run --release -p gyrodyn -- emit --all";

/// How every file [`generated_sources`] writes begins, so that `emit --all` can tell the files
/// it wrote from a spec that is gone (which it removes) from the user's own (which it keeps).
pub const GENERATED_MARK: &str = "// @generated by `gyrodyn emit --all`";

/// True when `text` is a file [`generated_sources`] wrote (it starts with [`GENERATED_MARK`]).
pub fn is_generated(text: &str) -> bool {
    text.starts_with(GENERATED_MARK)
}

/// Why [`generated_sources`] wrote nothing: the message (rendered like the CLI's, with the
/// source line) and its class, for an exit code.
#[derive(Clone, Debug)]
pub struct SourcesError {
    /// The complete message.
    pub message: String,
    /// Unreadable file, invalid input or a limit.
    pub kind: gyrodyn_deriver::diag::Kind,
}

/// Every file of the `generated/` crate's `src/` (each spec derived and emitted within `limits`): `lib.rs` and one module per
/// spec in `specs_dir`, as `(file name, contents)` sorted by name.
pub fn generated_sources(specs_dir: &std::path::Path, limits: &Limits) -> Result<Vec<(String, String)>, SourcesError> {
    use gyrodyn_deriver::diag::{Kind, SpecError};
    let input = |message: String| SourcesError { message, kind: Kind::Input };
    let mut specs: Vec<std::path::PathBuf> = std::fs::read_dir(specs_dir)
        .map_err(|e| SourcesError { message: format!("cannot read {}: {e}", specs_dir.display()), kind: Kind::Io })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    specs.sort();
    if specs.is_empty() {
        return Err(input(format!(
            "error: {} holds no `*.yaml` spec: nothing to generate (an empty lib.rs would replace the crate's)",
            specs_dir.display()
        )));
    }
    let mut files = Vec::new();
    // (module, its spec as `specs/<file>` for the generated text, its path as given for messages)
    let mut mods: Vec<(String, String, &std::path::PathBuf)> = Vec::new();
    for spec in &specs {
        let stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let module = module_name(&stem).map_err(|why| input(format!("error: {}: {why}", spec.display())))?;
        if let Some((_, _, other)) = mods.iter().find(|(m, _, _)| *m == module) {
            return Err(input(format!(
                "error: {} and {} would both be module `{module}` ({module}.rs) of the generated crate: rename one",
                spec.display(),
                other.display()
            )));
        }
        // A refusal reads as the CLI's: with the source line, its class kept for the exit code.
        let refused = |e: SpecError| SourcesError {
            message: e.render(&std::fs::read_to_string(spec).unwrap_or_default()),
            kind: e.kind(),
        };
        let out = gyrodyn_deriver::derive_file(spec, limits).map_err(|e| match e {
            gyrodyn_deriver::Error::Spec(e) => refused(e),
            other => input(format!("error: {}: {other}", spec.display())),
        })?;
        let rel = format!("specs/{}", spec.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
        // (The file's first line is the preamble as a `// ` comment: it starts with GENERATED_MARK.)
        let preamble = format!(
            "{} from {rel}; do not edit by hand.\nRefresh every generated file with: {REFRESH_COMMAND}",
            GENERATED_MARK.trim_start_matches("// ")
        );
        let desc = out.derivation.model.description.clone().unwrap_or_default();
        let doc = format!(
            "Equations of motion of `{rel}`: {}\n\nCoordinates: {}.",
            doc_text(&desc),
            out.derivation.model.coords.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", ")
        );
        let opts = Options { math: Math::CfgStd, track_path: None, max_constant_terms: limits.max_constant_terms };
        let text = emit_file(&out, &opts, &preamble, &doc).map_err(|e| match e {
            FileError::Constants(c) => refused(SpecError::single(c.diagnostic(&spec.display().to_string()))),
            FileError::Internal(m) => input(format!("error: {}: internal error: {m}", spec.display())),
        })?;
        files.push((format!("{module}.rs"), text));
        mods.push((module, rel, spec));
    }
    let mut lib =
        format!("{GENERATED_MARK}; do not edit by hand.\n// Refresh every generated file with: {REFRESH_COMMAND}\n");
    lib += "//! gyrodyn-generated: the equations of motion of every layout in `specs/`,\n";
    lib += "//! generated by the same emitter as `derive!()` and checked in so that changes\n";
    lib += "//! are reviewed as diffs. A test regenerates them and fails on any difference.\n";
    lib += "//!\n//! `#![no_std]` without the default `std` feature (math from `libm`).\n\n";
    lib += "#![cfg_attr(not(feature = \"std\"), no_std)]\n\n";
    // prettyplease formats the modules; keep rustfmt from reformatting them.
    for (m, rel, _) in &mods {
        lib += &format!("#[rustfmt::skip]\npub mod {m}; // {rel}\n");
    }
    files.insert(0, ("lib.rs".to_string(), lib));
    Ok(files)
}

/// What `derive!("path")` expands to: reads the spec at `path` relative to
/// `manifest_dir` (the calling crate's `CARGO_MANIFEST_DIR`), derives it and
/// emits the code, with an `include_str!` of the spec so that cargo
/// rebuilds the calling crate when the YAML changes. Errors are complete
/// messages (file, line, column, key) ready for `compile_error!`.
///
/// The spec's warnings (an unused parameter, an implausible magnitude...)
/// become compiler warnings at `span` (the macro's string literal): stable
/// Rust has no warning API for proc-macros, so each one is the deprecation
/// note of an item the expansion uses (see [`warning_tokens`]).
pub fn expand_macro(
    path: &str,
    manifest_dir: &std::path::Path,
    math: Math,
    limits: &Limits,
    span: proc_macro2::Span,
) -> Result<TokenStream, String> {
    let full = manifest_dir.join(path);
    // Read once: the text serves the derivation and the rendering of its errors and warnings.
    let invalid = |se: gyrodyn_deriver::diag::SpecError, src: &str| {
        macro_help(&format!("gyrodyn: invalid spec\n{}", se.render(src)), path)
    };
    let src = gyrodyn_deriver::spec::read_spec_text(&full, limits).map_err(|se| invalid(se, ""))?;
    let out = gyrodyn_deriver::derive_str(&src, &full.display().to_string(), limits).map_err(|e| match e {
        gyrodyn_deriver::Error::Spec(se) => invalid(se, &src),
        other => macro_help(&format!("gyrodyn: {}: {other}", full.display()), path),
    })?;
    // `include_str!` takes a UTF-8 path: a spec at any other path is derived but not tracked.
    let track = full.to_str().map(|p| quote! { #p });
    let opts = Options { math, track_path: track.clone(), max_constant_terms: limits.max_constant_terms };
    let file = full.display().to_string();
    let mut tokens = emit(&out, &opts)
        .map_err(|e| invalid(gyrodyn_deriver::diag::SpecError::single(e.diagnostic(&file)), &src))?
        .tokens;
    let mut text: Vec<String> =
        out.derivation.model.warnings.iter().map(|d| gyrodyn_deriver::diag::render_one(d, &src)).collect();
    if track.is_none() {
        text.push(format!(
            "the spec's path `{}` is not UTF-8, which include_str! cannot name: cargo will not rebuild this crate when the spec changes",
            full.display()
        ));
    }
    if !text.is_empty() {
        tokens.extend(warning_tokens(&text, span));
    }
    // First, an item named to explain the error a second call in the same module gets first,
    // of the forty or so its fixed names then collide on (the first had named the private
    // `sin_cos`: helper-69). At the call's literal.
    let mut all = quote::quote_spanned! {span=>
        /// `derive!()` is called once per module: its items have fixed names.
        #[doc(hidden)]
        #[allow(dead_code)]
        const GYRODYN_DERIVE_IS_CALLED_ONCE_PER_MODULE: () = ();
    };
    all.extend(tokens);
    Ok(all)
}

/// The arguments of `derive!("path", option = N, ..., math = libm)`: the spec's path, the
/// resource limits ([`MACRO_LIMITS`]) raised from their defaults, and the math backend. Parsed
/// here, not in the proc-macro crate, so that the tests reach it.
pub struct MacroArgs {
    /// The spec's path, relative to the calling crate's `CARGO_MANIFEST_DIR`.
    pub path: syn::LitStr,
    /// The limits of the derivation.
    pub limits: Limits,
    /// The math functions the expansion calls: `math = std` (the default) or `math = libm` (for
    /// `#![no_std]`; the calling crate depends on `libm`).
    pub math: Math,
    /// Where `math = ...` was written, if it was.
    pub math_span: Option<proc_macro2::Span>,
    /// The limit options written, each with its value's span, in order.
    pub limit_spans: Vec<(String, proc_macro2::Span)>,
}

impl MacroArgs {
    /// Where the expansion's error `message` belongs: at the value of a limit option written in
    /// the call that the message names as its limit (`... over the limit of 0 (max_gyroscopes)`),
    /// else at the spec's path (a limit set too low had been reported at the path: helper-69).
    pub fn error_span(&self, message: &str) -> proc_macro2::Span {
        self.limit_spans
            .iter()
            .find(|(name, _)| message.contains(&format!("({name})")))
            .map_or_else(|| self.path.span(), |(_, span)| *span)
    }
}

/// The checks `derive!()` makes of the calling crate (its manifest directory, and cargo's
/// environment through `var`) before expanding with `math`: for `math = libm`, that its
/// `Cargo.toml` names `libm` ([`check_libm_dependency`]); for the default math (`math` not
/// written), when cargo compiles the package's library under its default name (not a binary,
/// a test, a bench or an example, which have std even beside a `#![no_std]` library), that its
/// `src/lib.rs` is not `#![no_std]` ([`check_std_math`]). A file that cannot be read is not
/// checked.
pub fn check_math_for_crate(
    math: Math,
    math_written: bool,
    manifest_dir: &std::path::Path,
    var: impl Fn(&str) -> Option<String>,
) -> Result<(), String> {
    let read = |rel: &str| {
        let path = manifest_dir.join(rel);
        std::fs::read_to_string(&path).ok().map(|text| (text, path.display().to_string()))
    };
    match math {
        Math::Libm => read("Cargo.toml").map_or(Ok(()), |(text, path)| check_libm_dependency(&text, &path)),
        // (Not a macro option: the checked-in crate's own feature decides.)
        Math::CfgStd => Ok(()),
        Math::Std => {
            let library = var("CARGO_BIN_NAME").is_none()
                && matches!((var("CARGO_CRATE_NAME"), var("CARGO_PKG_NAME")), (Some(c), Some(p)) if c == p.replace('-', "_"));
            if math_written || !library {
                return Ok(());
            }
            read("src/lib.rs").map_or(Ok(()), |(text, path)| check_std_math(&text, &path))
        }
    }
}

/// Checks, for the default math (`math` not written), that the calling crate's root (`src/lib.rs`
/// text, `root` naming it) is not unconditionally `#![no_std]`: there the expansion's
/// `f64::sin_cos` calls fail with rustc's "no method named `sin_cos` found for type `f64`",
/// which does not say that `math = libm` is the cure. Only a line that is `#![no_std]` itself
/// counts (not `#![cfg_attr(.., no_std)]`, whose features the macro cannot see); writing
/// `math = std` explicitly skips the check (a `no_std` crate that links `std` itself).
pub fn check_std_math(text: &str, root: &str) -> Result<(), String> {
    let no_std = text.lines().any(|l| {
        let code = l.split("//").next().unwrap_or("").trim();
        code.replace(' ', "") == "#![no_std]"
    });
    if no_std {
        Err(format!(
            "gyrodyn: {root} is `#![no_std]`, and the expansion's default math calls std's `f64::sin_cos`: write `math = libm` (`derive!(\"...\", math = libm)`) and depend on `libm`, or `math = std` if the crate links std itself"
        ))
    } else {
        Ok(())
    }
}

/// Checks, for `math = libm`, that the calling crate's manifest (`Cargo.toml` text) names
/// `libm`: without the dependency the expansion's `::libm::sin` calls fail with rustc's "cannot
/// find `libm` in the crate root", which does not say what to add. Conservative: any key or
/// table named `libm` outside a comment counts (`libm = "0.2"`, `libm.workspace = true`,
/// `[dependencies.libm]`, under any `[target....dependencies]`), so a manifest that names it
/// but does not depend on it is left to rustc. A `[dev-dependencies]` entry counts too: it is
/// enough for a test or an example, and cargo tells a proc-macro no reliable way to know that it
/// is expanding one (an example has `CARGO_BIN_NAME`, as a binary does; a test named like the
/// package has the library's crate name), so refusing it elsewhere had refused those (helper-70).
/// `manifest` names the file in the message.
pub fn check_libm_dependency(text: &str, manifest: &str) -> Result<(), String> {
    let names_libm = text.lines().any(|line| {
        let code = line.split('#').next().unwrap_or("");
        let b = code.as_bytes();
        code.match_indices("libm").any(|(i, _)| {
            let before = i.checked_sub(1).map(|j| b[j]);
            let after = b.get(i + 4).copied();
            matches!(before, None | Some(b' ' | b'\t' | b'[' | b'.' | b'{' | b',' | b'"' | b'\''))
                && matches!(after, None | Some(b' ' | b'\t' | b'=' | b'.' | b']' | b'"' | b'\''))
        })
    });
    if names_libm {
        Ok(())
    } else {
        Err(format!(
            "gyrodyn: `math = libm` makes the expansion call the `libm` crate, and {manifest} does not depend on it: add `libm = \"0.2\"` under `[dependencies]` (or leave `math` at its default, `std`, in a crate with std)"
        ))
    }
}

impl syn::parse::Parse for MacroArgs {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<MacroArgs> {
        let usage = "expected the spec's path as a string literal: derive!(\"specs/x.yaml\"), optionally followed by options such as `max_gyroscopes = 100` or `math = libm`";
        // (`concat!(env!("CARGO_MANIFEST_DIR"), ...)` is the usual way to name a file elsewhere.)
        let not_expanded = "; a macro such as `concat!` is not expanded here, and a relative path is already taken from your crate's root (its CARGO_MANIFEST_DIR)";
        let path: syn::LitStr = input.parse().map_err(|e| {
            let is_macro = input.peek(syn::Ident) && input.peek2(syn::Token![!]);
            syn::Error::new(e.span(), if is_macro { format!("{usage}{not_expanded}") } else { usage.to_string() })
        })?;
        let mut limits = Limits::default();
        let mut math = Math::Std;
        let mut math_span = None;
        let mut limit_spans = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        let names = macro_options();
        let options = format!("expected an option such as `max_gyroscopes = 100` (derive!() takes {names})");
        while !input.is_empty() {
            input.parse::<syn::Token![,]>().map_err(|e| {
                syn::Error::new(e.span(), format!("expected `,` after the spec's path or an option: {options}"))
            })?;
            if input.is_empty() {
                break;
            }
            if input.peek(syn::LitStr) {
                let second: syn::LitStr = input.parse()?;
                return Err(syn::Error::new(
                    second.span(),
                    "derive!() takes one spec path; derive each layout in its own module with its own derive!()",
                ));
            }
            let key: syn::Ident = input.parse().map_err(|e| syn::Error::new(e.span(), &options))?;
            let name = key.to_string();
            if seen.contains(&name) {
                return Err(syn::Error::new(key.span(), format!("option `{key}` is given twice")));
            }
            seen.push(name.clone());
            if name == "math" {
                math = parse_math(input, &key)?;
                math_span = Some(key.span());
                continue;
            }
            let Some(field) = limit_field(&mut limits, &name) else {
                let all = MACRO_LIMITS.iter().map(|(o, _)| *o).chain(["math"]);
                let hint = gyrodyn_deriver::diag::suggest(&name, all)
                    .map(|s| format!("did you mean `{s}`? "))
                    .unwrap_or_default();
                return Err(syn::Error::new(
                    key.span(),
                    format!("unknown option `{name}`: {hint}derive!() takes {names}"),
                ));
            };
            let equals = format!("expected `=` and a whole number after `{key}`: `{key} = 100`");
            parse_after_key::<syn::Token![=]>(input, &key, &equals)?;
            let whole = format!("`{key}` takes a whole number of 0 or more, in digits without a suffix: `{key} = 100`");
            let value: syn::LitInt = parse_after_key(input, &key, &whole)?;
            if !value.suffix().is_empty() || value.base10_digits().starts_with('-') {
                return Err(syn::Error::new(value.span(), &whole));
            }
            let n: usize = value.base10_parse().map_err(|_| {
                syn::Error::new(
                    value.span(),
                    format!("`{key} = {value}` is beyond this machine's usize ({})", usize::MAX),
                )
            })?;
            if let Some((ceiling, why)) = Limits::ceiling(&name).filter(|(c, _)| n > *c) {
                return Err(syn::Error::new(value.span(), format!("`{key}` is at most {ceiling} ({why})")));
            }
            *field = n;
            limit_spans.push((name, value.span()));
        }
        Ok(MacroArgs { path, limits, math, math_span, limit_spans })
    }
}

/// The next `T` of an option `key`'s `= value`, or the error `message` at the token that is not
/// one, or at `key` when the input ends there (syn's span at the end covers the whole call).
/// (Whether it ends is read before parsing: a token of the wrong kind is consumed by the failed
/// parse, so `max_terms = 3.5` had pointed at `max_terms`.)
fn parse_after_key<T: syn::parse::Parse>(
    input: syn::parse::ParseStream,
    key: &syn::Ident,
    message: &str,
) -> syn::Result<T> {
    let at_end = input.is_empty();
    input.parse().map_err(|e: syn::Error| syn::Error::new(if at_end { key.span() } else { e.span() }, message))
}

/// `= std` or `= libm`, after `derive!()`'s option `math`.
fn parse_math(input: syn::parse::ParseStream, key: &syn::Ident) -> syn::Result<Math> {
    let what =
        "`math` is `std` (the default) or `libm` (for #![no_std]; your crate then depends on `libm`): `math = libm`";
    parse_after_key::<syn::Token![=]>(input, key, what)?;
    let value: syn::Ident = parse_after_key(input, key, what)?;
    match value.to_string().as_str() {
        "std" => Ok(Math::Std),
        "libm" => Ok(Math::Libm),
        _ => Err(syn::Error::new(value.span(), what)),
    }
}

/// The limit field `derive!()`'s option `name` sets, if it names one.
fn limit_field<'a>(limits: &'a mut Limits, name: &str) -> Option<&'a mut usize> {
    Some(match name {
        "max_gyroscopes" => &mut limits.max_gyroscopes,
        "max_terms" => &mut limits.max_terms,
        "max_constant_terms" => &mut limits.max_constant_terms,
        "max_spec_bytes" => &mut limits.max_spec_bytes,
        "max_yaml_nodes" => &mut limits.max_yaml_nodes,
        "max_yaml_depth" => &mut limits.max_yaml_depth,
        "max_yaml_aliases" => &mut limits.max_yaml_aliases,
        "max_expression_chars" => &mut limits.max_expression_chars,
        _ => return None,
    })
}

/// The options `derive!()` takes, in words (`max_gyroscopes, ..., math`).
fn macro_options() -> String {
    let mut names: Vec<&str> = MACRO_LIMITS.iter().map(|(o, _)| *o).collect();
    names.push("math");
    names.join(", ")
}

/// The limits `derive!()` takes as options (`derive!("x.yaml", max_gyroscopes = 100)`), with the
/// CLI flag that sets each; [`expand_macro`]'s messages name the option, not the flag.
pub const MACRO_LIMITS: [(&str, &str); 8] = [
    ("max_gyroscopes", "--max-gyroscopes"),
    ("max_terms", "--max-terms"),
    ("max_constant_terms", "--max-constant-terms"),
    ("max_spec_bytes", "--max-spec-bytes"),
    ("max_yaml_nodes", "--max-yaml-nodes"),
    ("max_yaml_depth", "--max-yaml-depth"),
    ("max_yaml_aliases", "--max-yaml-aliases"),
    ("max_expression_chars", "--max-expression-chars"),
];

/// A message for `derive!()`: the engine's help names the CLI's limit flags (`--max-terms N`);
/// the macro's options are `max_terms = N`.
fn macro_help(msg: &str, path: &str) -> String {
    MACRO_LIMITS.iter().fold(msg.to_string(), |m, (opt, flag)| {
        m.replace(&format!("`{flag} N`"), &format!("`derive!(\"{path}\", {opt} = N)`"))
    })
}

/// A compiler warning at `span` for each of `warnings`: the use of a
/// `#[deprecated]` unit struct whose note is the warning (the stable-Rust way
/// a proc-macro warns, as the `proc-macro-warning` crate does). The
/// compiler prints `use of deprecated unit struct ... : <warning>`; a caller
/// silences them with `#[allow(deprecated)]` on the macro's module.
pub fn warning_tokens(warnings: &[String], span: proc_macro2::Span) -> TokenStream {
    let uses = warnings.iter().map(|w| {
        let note = format!("gyrodyn: {w}");
        let name = proc_macro2::Ident::new("GyrodynSpecWarning", span);
        quote::quote_spanned! {span=>
            const _: () = {
                #[deprecated(note = #note)]
                struct GyrodynSpecWarning;
                let _ = #name;
            };
        }
    });
    quote! { #(#uses)* }
}

/// `#[doc = " line"]` for every line of `text`, so the formatted output reads
/// as `/// line` comments (one attribute per line, a space after `///`).
/// Every control character but the line break, and the bidirectional controls rustc refuses in
/// a doc comment (`text_direction_codepoint_in_literal`), become spaces: a bare carriage return
/// in a spec's description had made `gyrodyn emit` write a file rustc refuses.
fn doc_attrs(text: &str) -> TokenStream {
    let text: String = text.chars().map(|c| if is_unprintable(c) { ' ' } else { c }).collect();
    let lines = text.lines().map(|l| if l.is_empty() { String::new() } else { format!(" {l}") });
    quote! { #(#[doc = #lines])* }
}

/// A control character other than `\n`, or a bidirectional embedding, override or isolate.
fn is_unprintable(c: char) -> bool {
    (c.is_control() && c != '\n') || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// User text (spec notes and descriptions) made plain text in a doc comment, so that rustdoc
/// shows it as written and nothing in it is compiled: a fenced or indented code block, or one
/// inside a list item, would be a doctest `cargo test` compiles and runs; an HTML tag or a bare
/// URL fails `-D warnings` rustdoc. So:
/// - control characters (a lone carriage return, a tab) and bidirectional controls become
///   spaces ([`doc_attrs`] does so for every doc line), and each line's leading
///   spaces are dropped (no indented block);
/// - a line's first character is escaped if it could open a block (`#`, `-`, `+`, `*`, `=`, `|`,
///   and the `.` or `)` after leading digits: a heading, list, rule or table), and trailing
///   spaces dropped (no hard line break);
/// - `` ` ``, `~`, `[`, `]`, `<`, `>`, `\`, `*`, `&` and `|` are escaped everywhere, `_` where it
///   could emphasise (not between two ASCII letters or digits, as in `m_H`);
/// - a web address (`http://` or `https://` up to the next space) becomes an autolink `<...>`.
///
/// rustdoc's typographic punctuation still applies (`--` may show as a dash, quotes as curly).
fn doc_text(text: &str) -> String {
    let text: String = text.chars().map(|c| if is_unprintable(c) { ' ' } else { c }).collect();
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.lines().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        // (Trailing spaces would be a hard line break.)
        let line = line.trim();
        let digits = line.len() - line.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        // The character that would open a block: the first, or the list marker after digits.
        let opener = match line.as_bytes().get(digits) {
            // (An ordered list's marker is followed by a space or ends the line: `1.5 kg` is text.)
            Some(b'.' | b')') if digits > 0 && matches!(line.as_bytes().get(digits + 1), None | Some(b' ')) => {
                Some(digits)
            }
            Some(b'#' | b'-' | b'+' | b'*' | b'=' | b'|') if digits == 0 => Some(0),
            _ => None,
        };
        let mut prev: Option<char> = None;
        let mut at = 0;
        while at < line.len() {
            let rest = &line[at..];
            if let Some(n) = url_len(rest) {
                out.push('<');
                out.push_str(&rest[..n]);
                out.push('>');
                at += n;
                prev = rest[..n].chars().last();
                continue;
            }
            let Some(ch) = rest.chars().next() else { break };
            let next = rest[ch.len_utf8()..].chars().next();
            // (ASCII only: rustdoc's Markdown takes some Unicode letters, such as `Ⓐ`, as punctuation.)
            let intraword =
                prev.is_some_and(|c| c.is_ascii_alphanumeric()) && next.is_some_and(|c| c.is_ascii_alphanumeric());
            let escape = opener == Some(at)
                || matches!(ch, '[' | ']' | '`' | '<' | '>' | '~' | '\\' | '*' | '&' | '|')
                || (ch == '_' && !intraword);
            if escape {
                out.push('\\');
            }
            out.push(ch);
            prev = Some(ch);
            at += ch.len_utf8();
        }
    }
    out
}

/// The length of the web address `text` starts with, if it starts with one: `http://` or
/// `https://` and at least one character, up to a space or a character an autolink cannot
/// hold (`<`, `>`, `` ` ``, `"`), without trailing punctuation (`.`, `,`, `;`, `:`, `!`, `?`, `'`,
/// and the `*` or `_` of emphasis around it)
/// or an unbalanced closing `)`/`]`.
fn url_len(text: &str) -> Option<usize> {
    let scheme = ["https://", "http://"].into_iter().find(|s| text.starts_with(s))?;
    let mut n = text.find(|c: char| c.is_whitespace() || matches!(c, '<' | '>' | '`' | '"')).unwrap_or(text.len());
    loop {
        let url = &text[..n];
        let unbalanced = |open: char, close: char| url.matches(close).count() > url.matches(open).count();
        match url.chars().last() {
            Some('.' | ',' | ';' | ':' | '!' | '?' | '\'' | '*' | '_') => n -= 1,
            Some(')') if unbalanced('(', ')') => n -= 1,
            Some(']') if unbalanced('[', ']') => n -= 1,
            _ => break,
        }
    }
    (n > scheme.len()).then_some(n)
}

#[cfg(test)]
mod tests {
    use super::{doc_text, lit, url_len};

    /// Literals read back as the same number; huge and tiny ones are in exponent form (a value
    /// of 1e300 had been written as three hundred digits), the ordinary ones as before.
    #[test]
    fn float_literals_are_exact_and_short() {
        for (x, text) in [
            (1e300, "1e300"),
            (-2.5e-7, "- 2.5e-7"),
            (1.7976931348623157e308, "1.7976931348623157e308"),
            (5e-324, "5e-324"),
            (0.05, "0.05"),
            (2384.53, "2384.53"),
            (1e15, "1000000000000000.0"),
            (0.0, "0.0"),
        ] {
            let t = lit(x).to_string();
            assert_eq!(t, text);
            assert_eq!(t.replace(' ', "").parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn notes_are_plain_text_with_web_addresses_as_autolinks() {
        assert_eq!(doc_text("see https://doi.org/10.1/x."), "see <https://doi.org/10.1/x>.");
        assert_eq!(doc_text("[ref](http://a.b/c)"), "\\[ref\\](<http://a.b/c>)");
        assert_eq!(doc_text("(https://en.wikipedia.org/wiki/Gyro_(x))"), "(<https://en.wikipedia.org/wiki/Gyro_(x)>)");
        assert_eq!(doc_text("`x` <b> ~~~ a\\b"), "\\`x\\` \\<b\\> \\~\\~\\~ a\\\\b");
        assert_eq!(doc_text("   indented\n  ```"), "indented\n\\`\\`\\`");
        // Not an address: a bare scheme, or one that ends at a character an autolink cannot hold.
        assert_eq!(doc_text("https:// x"), "https:// x");
        assert_eq!(url_len("https://a<b>"), Some(9));
        assert_eq!(url_len("http://"), None);
        assert_eq!(url_len("ftp://a"), None);
        assert_eq!(doc_text("é https://a.b/é"), "é <https://a.b/é>");
        // Emphasis around an address stays outside it.
        assert_eq!(doc_text("**bold https://a.b/c**"), "\\*\\*bold <https://a.b/c>\\*\\*");
        assert_eq!(doc_text("_it https://a.b/c_"), "\\_it <https://a.b/c>\\_");
    }

    /// Anything that opens a block at a line's start is escaped (a list item indented five
    /// spaces holds a code block: a doctest), so is inline emphasis, an entity and a table pipe;
    /// an underscore inside a name is left alone, and control characters become spaces.
    #[test]
    fn notes_open_no_block_and_no_emphasis() {
        assert_eq!(doc_text("a\n-     panic!()"), "a\n\\-     panic!()");
        assert_eq!(doc_text("+ x\n* y\n12. z\n3) w"), "\\+ x\n\\* y\n12\\. z\n3\\) w");
        assert_eq!(doc_text("Mass\n---\n==="), "Mass\n\\---\n\\===");
        assert_eq!(doc_text("# h"), "\\# h");
        assert_eq!(doc_text("| a | b |"), "\\| a \\| b \\|");
        assert_eq!(doc_text("*e* _e_ m_H x_1 &amp; 2*r"), "\\*e\\* \\_e\\_ m_H x_1 \\&amp; 2\\*r");
        assert_eq!(doc_text("cr a\rb\tc\u{1}d"), "cr a b c d");
        // Bidirectional controls (rustc refuses them in doc comments), a hard break's trailing
        // spaces, and an underscore beside a letter Markdown takes as punctuation (helper-55).
        assert_eq!(doc_text("bidi \u{202e}x\u{2066}"), "bidi  x");
        assert_eq!(doc_text("line one  \nline two"), "line one\nline two");
        assert_eq!(doc_text("Ⓐ_x_Ⓑ é_x"), "Ⓐ\\_x\\_Ⓑ é\\_x");
        // Digits not followed by a marker, and markers not at the start, stay as they are.
        assert_eq!(doc_text("2024 - 2025 #3"), "2024 - 2025 #3");
        assert_eq!(doc_text("1.5 kg"), "1.5 kg");
    }
}
