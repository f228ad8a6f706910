//! The outputs of `gyrodyn derive`: the grouped equations, the full
//! step-by-step derivation (`--steps`), and JSON.

use crate::chains::{Link, atom_name};
use crate::equations::Equations;
use crate::geom::{Mat3, Transform, Vec3};
use crate::lagrange::Derivation;
use crate::model::{CoordRole, JointKind, Model};
use crate::print::{LATEX_LINE_CHARS, Printer, Style, latex_break, latex_label, latex_name};
use crate::units::Dim;
use serde_json::{Map, Value, json};
use std::fmt::Write;

/// Output format of `derive`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    /// Plain text, one equation per line.
    Text,
    /// LaTeX `align` environments.
    Latex,
    /// Machine-readable JSON (expressions in Python/SymPy syntax).
    Json,
}

/// The SI unit of parameter `i` as a reader writes it: `rad` for an angle, else
/// [`Dim::readable_unit`] (`N m s/rad` for rotational damping, `kg m^2` for an inertia).
pub fn si_unit(model: &Model, i: usize) -> String {
    let p = &model.params[i];
    if p.angle {
        return "rad".into();
    }
    p.dim.map_or_else(|| "1".into(), Dim::readable_unit)
}

/// The grouped equations and their group definitions.
pub fn equations_text(d: &Derivation, eqs: &Equations, style: Style) -> String {
    let m = &d.model;
    let pr = Printer::with_groups(m, eqs, style);
    let mut out = String::new();
    if style == Style::Latex {
        let rows: Vec<String> = eqs
            .equations
            .iter()
            .flat_map(|eq| latex_rows(&pr.tau_name(eq.coord), &pr.equation_rhs(eq), true))
            .collect();
        out += &latex_align("align", &rows);
        if !eqs.groups.is_empty() {
            let rows: Vec<String> = (0..eqs.groups.len())
                .flat_map(|i| latex_rows(&pr.group_name(i), &pr.poly_factored(&eqs.groups[i].poly), true))
                .collect();
            out += "where\n";
            out += &latex_align("align", &rows);
        }
        return out;
    }
    // (A description of several lines stays a comment, each line.)
    let head = format!("{}{}", m.name, m.description.as_ref().map_or(String::new(), |s| format!(": {s}")));
    for line in head.lines() {
        let _ = writeln!(out, "{}", format!("# {line}").trim_end());
    }
    let names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
    let _ = writeln!(out, "# q = [{}]; tau in N m (revolute) or N (prismatic); SI units throughout", names.join(", "));
    for eq in &eqs.equations {
        let _ = writeln!(out, "{} = {}", pr.tau_name(eq.coord), pr.equation_rhs(eq));
    }
    if !eqs.groups.is_empty() {
        out += "\nwhere\n";
        for (i, g) in eqs.groups.iter().enumerate() {
            let _ = writeln!(out, "  {} = {}", pr.group_name(i), pr.poly_factored(&g.poly));
        }
    }
    out
}

/// The rows of `lhs = rhs` in an `align`: `lhs &= ...` and, when the sum is longer than
/// [`LATEX_LINE_CHARS`], continuation rows `&\quad + ...`. With `numbered`, every row but the last
/// carries `\nonumber`, so that the equation has one number, on its last line.
fn latex_rows(lhs: &str, rhs: &str, numbered: bool) -> Vec<String> {
    let lines = latex_break(rhs, LATEX_LINE_CHARS);
    let n = lines.len();
    lines
        .into_iter()
        .enumerate()
        .map(|(k, l)| {
            let tag = if numbered && k + 1 < n { " \\nonumber" } else { "" };
            if k == 0 { format!("{lhs} &= {l}{tag}") } else { format!("&\\quad {l}{tag}") }
        })
        .collect()
}

/// An amsmath environment of rows, one per source line, separated by `\\` (not after the last
/// row, where it would add an empty numbered line).
fn latex_align(env: &str, rows: &[String]) -> String {
    format!("\\begin{{{env}}}\n{}\n\\end{{{env}}}\n", rows.join(" \\\\\n"))
}

fn mat(pr: &Printer, m: &Mat3, indent: &str) -> String {
    let rows: Vec<Vec<String>> = m.0.iter().map(|r| r.iter().map(|p| pr.poly(p)).collect()).collect();
    matrix_rows(&rows, indent, pr.style)
}

fn transform(pr: &Printer, t: &Transform, indent: &str) -> String {
    let mut rows: Vec<Vec<String>> = (0..3)
        .map(|i| (0..3).map(|j| pr.poly(&t.rot.0[i][j])).chain(std::iter::once(pr.poly(&t.pos[i]))).collect())
        .collect();
    rows.push(vec!["0".into(), "0".into(), "0".into(), "1".into()]);
    matrix_rows(&rows, indent, pr.style)
}

fn vector(pr: &Printer, v: &Vec3) -> String {
    let parts: Vec<String> = v.iter().map(|p| pr.poly(p)).collect();
    if pr.style == Style::Latex {
        let parts: Vec<String> = parts.iter().map(|p| latex_cell(p, LATEX_LINE_CHARS)).collect();
        format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}", parts.join(" \\\\ "))
    } else {
        format!("[{}]", parts.join(", "))
    }
}

/// A matrix entry in LaTeX: as it is when it fits in `width` characters of source, else its sum
/// broken over lines ([`latex_break`]) in an `aligned` block within the cell, so that a matrix of
/// long entries (five_gyro's transforms: sums of eight products of four sines and cosines) stays
/// within the page.
fn latex_cell(entry: &str, width: usize) -> String {
    let lines = latex_break(entry, width);
    if lines.len() == 1 {
        return entry.to_string();
    }
    let rows: Vec<String> =
        lines.iter().enumerate().map(|(k, l)| if k == 0 { format!("&{l}") } else { format!("&\\quad {l}") }).collect();
    format!("\\begin{{aligned}}{}\\end{{aligned}}", rows.join(" \\\\ "))
}

fn matrix_rows(rows: &[Vec<String>], indent: &str, style: Style) -> String {
    if style == Style::Latex {
        // Each entry within its share of a rendered line (some twice LATEX_LINE_CHARS of
        // source), at least a term or two, at most a displayed sum's line.
        let cols = rows.iter().map(Vec::len).max().unwrap_or(1).max(1);
        let width = (2 * LATEX_LINE_CHARS / cols).clamp(40, LATEX_LINE_CHARS);
        let body: Vec<String> =
            rows.iter().map(|r| r.iter().map(|e| latex_cell(e, width)).collect::<Vec<_>>().join(" & ")).collect();
        return format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}", body.join(" \\\\ "));
    }
    let cols = rows.iter().map(|r| r.len()).max().unwrap_or(0);
    let widths: Vec<usize> =
        (0..cols).map(|j| rows.iter().map(|r| r.get(j).map_or(0, |s| s.chars().count())).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for (i, r) in rows.iter().enumerate() {
        let cells: Vec<String> = r.iter().enumerate().map(|(j, s)| format!("{s:>w$}", w = widths[j])).collect();
        let (l, rr) = match (i, rows.len()) {
            (0, 1) => ("[", "]"),
            (0, _) => ("⎡", "⎤"),
            (k, n) if k == n - 1 => ("⎣", "⎦"),
            _ => ("⎢", "⎥"),
        };
        let _ = write!(out, "\n{indent}{l} {} {rr}", cells.join("  "));
    }
    out
}

/// Text for a LaTeX document: the characters LaTeX treats specially escaped, and `` `name` ``
/// (a spec's names) in typewriter.
fn latex_text(s: &str) -> String {
    let mut out = String::new();
    let mut code = false;
    for c in s.chars() {
        match c {
            '`' => {
                out += if code { "}" } else { "\\texttt{" };
                code = !code;
            }
            '\\' => out += "\\textbackslash{}",
            '_' | '%' | '$' | '#' | '&' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out += "\\^{}",
            '~' => out += "\\~{}",
            c => out.push(c),
        }
    }
    if code {
        out.push('}');
    }
    out
}

/// An SI unit (`kg m^2`, `m s^-2`, `N m s/rad`) in math mode.
fn latex_unit(u: &str) -> String {
    let mut out = String::new();
    let mut chars = u.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            ' ' => out += "\\,",
            '^' => {
                let mut e = String::new();
                while let Some(&d) = chars.peek() {
                    if d == '-' || d.is_ascii_digit() {
                        e.push(d);
                        chars.next();
                    } else {
                        break;
                    }
                }
                out += &format!("^{{{e}}}");
            }
            c => out.push(c),
        }
    }
    format!("\\mathrm{{{out}}}")
}

/// The whole derivation, step by step, as the thesis's Section 4.2 does it. In LaTeX, a complete
/// document (`pdflatex` with amsmath): text lines escaped, every expression in math mode.
pub fn steps_text(d: &Derivation, eqs: &Equations, style: Style) -> String {
    let m = &d.model;
    let pr = Printer::new(m, style);
    let latex = style == Style::Latex;
    // A line of prose with inline math: each `{}` of `text` is the next of `math` (`$math$` in
    // escaped text in LaTeX).
    let line = |text: &str, math: &[String]| -> String {
        let mut out = String::from(if latex { "\\noindent " } else { "  " });
        for (k, part) in text.split("{}").enumerate() {
            out += &if latex { latex_text(part) } else { part.to_string() };
            if let Some(x) = math.get(k) {
                let _ = if latex { write!(out, "${x}$") } else { write!(out, "{x}") };
            }
        }
        out + if latex { "\\par\n" } else { "\n" }
    };
    // A displayed equation; in LaTeX a long sum is broken over the lines of an `align*`.
    let eq = |lhs: String, rhs: String| {
        if !latex {
            format!("  {lhs} = {rhs}\n")
        } else if rhs.len() <= LATEX_LINE_CHARS || latex_break(&rhs, LATEX_LINE_CHARS).len() == 1 {
            format!("\\[ {lhs} = {rhs} \\]\n")
        } else {
            latex_align("align*", &latex_rows(&lhs, &rhs, false))
        }
    };
    let sec = |n: usize, title: &str| {
        if latex { format!("\n\\section*{{{n}. {}}}\n", latex_text(title)) } else { format!("\n== {n}. {title}\n") }
    };
    let sub = |title: String| {
        if latex { format!("\n\\subsection*{{{}}}\n", latex_text(&title)) } else { format!("\n-- {title}\n") }
    };
    let nm = |s: &str| if latex { latex_name(s) } else { s.to_string() };
    // A body's name as a subscript: one brace group in LaTeX (`K_{\mathrm{crown\_unit.cage}}`).
    let body_sub = |s: &str| if latex { format!("{{{}}}", latex_label(s)) } else { s.to_string() };
    // A word after a symbol in an equation's left side: upright text in LaTeX.
    let note = |w: &str| if latex { format!("\\ \\text{{({w})}}") } else { format!(" ({w})") };
    let unit = |u: String| if latex { latex_unit(&u) } else { u };
    let names = atom_name(m);
    let mut out = String::new();
    if latex {
        // A name is one line of a comment here (a newline in it would start TeX code).
        let _ = writeln!(out, "% {}: gyrodyn derive --steps --format latex", m.name.replace(['\n', '\r'], " "));
        out += "\\documentclass{article}\n\\usepackage{amsmath}\n\\usepackage[margin=2cm]{geometry}\n";
        let _ = writeln!(out, "\\begin{{document}}\n\\section*{{{}}}", latex_text(&m.name));
    } else {
        let _ = writeln!(out, "# {}", m.name);
    }

    out += &sec(1, "Coordinates and parameters");
    let qs: Vec<String> = m.coords.iter().map(|c| nm(&c.name)).collect();
    out += &eq("q".into(), format!("[{}]", qs.join(", ")));
    for c in &m.coords {
        let role = match &c.role {
            CoordRole::Head(h) => format!("head {}", h.keyword()),
            CoordRole::Gimbal(g) => format!("precession of `{}`", m.gyroscopes[*g].name),
            CoordRole::Spin(g) => format!("spin of `{}`", m.gyroscopes[*g].name),
            CoordRole::Joint => "joint".into(),
        };
        let kind = if c.kind == JointKind::Revolute { "revolute" } else { "prismatic" };
        let mut text = format!("{{}}: {kind}, {role}");
        let mut args = vec![nm(&c.name)];
        for (what, coefficient) in [("damping", &c.damping), ("stiffness", &c.stiffness), ("rest", &c.rest)] {
            if let Some(x) = coefficient {
                text += &format!(", {what} {{}}");
                args.push(pr.poly(x));
            }
        }
        out += &line(&text, &args);
    }
    for (i, p) in m.params.iter().enumerate() {
        let est = if p.estimate { " (estimate)" } else { "" };
        let sep = if latex { "\\ " } else { " " };
        out += &line(&format!("{{}}{est}"), &[format!("{} = {}{sep}{}", nm(&p.name), p.value, unit(si_unit(m, i)))]);
    }
    out += &line(
        "gravity {}",
        &[format!("{} = {}", if latex { "g_\\mathrm{vec}" } else { "g_vec" }, vector(&pr, &m.gravity))],
    );

    out += &sec(2, "DH chains, transforms and Jacobians (one chain per body)");
    for (c, k) in d.chains.iter().zip(&d.kinematics) {
        let body = &m.bodies[c.body];
        out += &sub(format!("body `{}`", body.name));
        if latex {
            out += &eq(
                format!("R_0^N \\text{{ (base rotation, origin }} {} \\text{{)}}", vector(&pr, &c.base.pos)),
                mat(&pr, &c.base.rot, ""),
            );
        } else {
            let _ = writeln!(
                out,
                "  R_0^N (base rotation), origin {}:{}",
                vector(&pr, &c.base.pos),
                mat(&pr, &c.base.rot, "    ")
            );
        }
        out += &line("DH table (joint variables starred):", &[]);
        let mut rows = vec![vec!["i".to_string(), "theta".into(), "d".into(), "a".into(), "alpha".into()]];
        for (i, l) in c.links.iter().enumerate() {
            match l {
                Link::Row(r) => {
                    let star = |s: String, yes: bool| if yes { format!("{s} *") } else { s };
                    let rev = matches!(r.joint, Some((_, JointKind::Revolute, _)));
                    let pri = matches!(r.joint, Some((_, JointKind::Prismatic, _)));
                    rows.push(vec![
                        (i + 1).to_string(),
                        star(r.theta.display(&names).to_string(), rev),
                        star(pr.poly(&r.d), pri),
                        pr.poly(&r.a),
                        r.alpha.display(&names).to_string(),
                    ]);
                }
                Link::Fixed(_) => rows.push(vec![
                    (i + 1).to_string(),
                    "(fixed transform, below)".into(),
                    String::new(),
                    String::new(),
                    String::new(),
                ]),
            }
        }
        if latex {
            // The angle columns are the chains' own notation (plain text), the others expressions.
            out += "\\begin{tabular}{lllll}\n";
            for (i, r) in rows.iter().enumerate() {
                let cells: Vec<String> = r
                    .iter()
                    .enumerate()
                    .map(|(j, s)| {
                        if i == 0 || j == 0 || j == 1 || j == 4 || s.starts_with('(') || s.is_empty() {
                            format!("\\texttt{{{}}}", latex_text(s))
                        } else {
                            format!("${s}$")
                        }
                    })
                    .collect();
                let _ = writeln!(out, "{} \\\\", cells.join(" & "));
            }
            out += "\\end{tabular}\n";
        } else {
            let widths: Vec<usize> =
                (0..5).map(|j| rows.iter().map(|r| r[j].chars().count()).max().unwrap_or(0)).collect();
            for r in &rows {
                let cells: Vec<String> = r.iter().enumerate().map(|(j, s)| format!("{s:<w$}", w = widths[j])).collect();
                let _ = writeln!(out, "    | {} |", cells.join(" | "));
            }
        }
        for (i, a) in k.a.iter().enumerate() {
            if latex {
                out += &eq(format!("A_{{{}}}^{{{}}}", i + 1, i), transform(&pr, a, ""));
            } else {
                let _ = writeln!(out, "  A_{}^{} ={}", i + 1, i, transform(&pr, a, "    "));
            }
        }
        if let Some(t) = k.t.last() {
            let n = k.t.len();
            if latex {
                out += &eq(format!("T_{{{n}}}^{{0}} = A_{{1}} \\cdots A_{{{n}}}"), transform(&pr, t, ""));
            } else {
                let _ = writeln!(out, "  T_{n}^0 = A_1 ... A_{n} ={}", transform(&pr, t, "    "));
            }
        }
        let base = crate::kinematics::base_frame(c, k);
        for col in &base.jacobian {
            let cn = nm(&m.coords[col.coord].name);
            let rule = match (col.kind == JointKind::Revolute, latex) {
                (true, true) => "z \\times (O_n - O)",
                (true, false) => "z x (O_n - O)",
                (false, _) => "z",
            };
            out += &eq(format!("J_v[{cn}] = {rule}"), vector(&pr, &col.jv));
            out += &eq(format!("J_w[{cn}]"), vector(&pr, &col.jw));
        }
        out += &eq(format!("r_{}^N", body_sub(&body.name)), vector(&pr, &k.position));
        out += &eq(format!("v_{}^N = R_0^N J_v qd", body_sub(&body.name)), vector(&pr, &base.velocity));
        out += &eq(format!("w_{}^0 = J_w qd", body_sub(&body.name)), vector(&pr, &base.omega0));
        out += &eq(format!("w_{}^n = (R_n^0)^T w^0", body_sub(&body.name)), vector(&pr, &k.omega_frame));
        // A body given a tensor has its own axes, not principal ones.
        let axes = if body.products.iter().all(crate::poly::Poly::is_zero) { "principal axes" } else { "body axes" };
        if latex {
            out += &eq(format!("R_\\text{{to {axes}}}"), mat(&pr, &c.to_body, ""));
        } else {
            let _ = writeln!(out, "  to {axes}:{}", mat(&pr, &c.to_body, "    "));
        }
        out += &eq(format!("w_{}^B{}", body_sub(&body.name), note(&format!("{axes} B"))), vector(&pr, &k.omega_body));
    }

    out += &sec(3, "Energies");
    for e in &d.energies {
        let b = body_sub(&m.bodies[e.body].name);
        out += &eq(format!("K_{b}{}", note("translational")), pr.poly(&e.translational));
        out += &eq(format!("K_{b}{}", note("rotational")), pr.poly(&e.rotational));
        out += &eq(format!("P_{b}"), pr.poly(&e.potential));
    }
    out += &eq(format!("R{}", note("Rayleigh")), pr.poly(&d.dissipation));
    if !d.elastic.is_zero() {
        out += &eq(format!("P_s{}", note("springs")), pr.poly(&d.elastic));
    }

    out += &sec(4, "Partial derivatives, body by body");
    for bl in &d.lagrange {
        let b = if latex { latex_label(&m.bodies[bl.body].name) } else { m.bodies[bl.body].name.clone() };
        out += &sub(format!("body `{}`", m.bodies[bl.body].name));
        for p in &bl.partials {
            let c = nm(&m.coords[p.coord].name);
            let labels = if latex {
                [
                    format!("\\partial K_{{{b}}} / \\partial \\dot{{{c}}}"),
                    format!("\\frac{{d}}{{dt}} \\left( \\partial K_{{{b}}} / \\partial \\dot{{{c}}} \\right)"),
                    format!("\\partial K_{{{b}}} / \\partial {c}"),
                    format!("\\partial P_{{{b}}} / \\partial {c}"),
                ]
            } else {
                [
                    format!("dK_{b}/d{c}_dot"),
                    format!("d/dt(dK_{b}/d{c}_dot)"),
                    format!("dK_{b}/d{c}"),
                    format!("dP_{b}/d{c}"),
                ]
            };
            for (label, poly) in labels.into_iter().zip([&p.dk_dqd, &p.ddt_dk_dqd, &p.dk_dq, &p.dp_dq]) {
                out += &eq(label, pr.poly(poly));
            }
        }
    }

    let springs = if d.elastic.is_zero() { "" } else { " + dP_s/dq_i" };
    out += &sec(
        5,
        &format!("Euler-Lagrange: tau_i = sum_b [d/dt(dK_b/dqd_i) - dK_b/dq_i + dP_b/dq_i] + dR/dqd_i{springs}"),
    );
    for (i, t) in d.tau.iter().enumerate() {
        out += &eq(pr.tau_name(i), pr.poly(t));
    }

    out += &sec(6, "Grouped equations");
    out += &equations_text(d, eqs, style);
    if latex {
        out += "\\end{document}\n";
    }
    out
}

/// The JSON form: coordinates, SI parameter values, groups, equations.
pub fn json(d: &Derivation, eqs: &Equations, spec_file: &str, steps: bool) -> Value {
    let m = &d.model;
    let py = Printer::with_groups(m, eqs, Style::Python);
    let mut params = Map::new();
    let mut info = Vec::new();
    for (i, p) in m.params.iter().enumerate() {
        params.insert(p.name.clone(), json!(p.value));
        info.push(json!({
            "name": p.name, "value": p.value, "unit": si_unit(m, i), "angle": p.angle,
            "estimate": p.estimate, "note": p.note,
        }));
    }
    let coords: Vec<Value> = m
        .coords
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "kind": if c.kind == JointKind::Revolute { "revolute" } else { "prismatic" },
                "role": match &c.role {
                    CoordRole::Head(h) => format!("head:{}", h.keyword()),
                    CoordRole::Gimbal(g) => format!("gimbal:{}", m.gyroscopes[*g].name),
                    CoordRole::Spin(g) => format!("spin:{}", m.gyroscopes[*g].name),
                    CoordRole::Joint => "joint".into(),
                },
                "damping": c.damping.as_ref().map(|b| py.poly(b)),
                "stiffness": c.stiffness.as_ref().map(|k| py.poly(k)),
                "rest": c.rest.as_ref().map(|r| py.poly(r)),
                "limits": c.limits.map(|(a, b)| vec![a, b]),
                "nominal_rate": c.nominal_rate,
            })
        })
        .collect();
    let mut groups = Map::new();
    for (i, g) in eqs.groups.iter().enumerate() {
        groups.insert(py.group_name(i), json!(py.poly(&g.poly)));
    }
    let equations: Vec<Value> = eqs
        .equations
        .iter()
        .map(|e| {
            json!({
                "coordinate": m.coords[e.coord].name,
                "lhs": py.tau_name(e.coord),
                "rhs": py.equation_rhs(e),
                "expanded": py.poly(&d.tau[e.coord]),
            })
        })
        .collect();
    let mut v = json!({
        "name": m.name,
        "description": m.description,
        "spec": spec_file,
        "syntax": "Python/SymPy: sin(x), cos(x), x**n; q_dot and q_ddot are the first and second time derivatives of q",
        "units": "SI: coordinates in rad or m, velocities in rad/s or m/s, accelerations in rad/s^2 or m/s^2, torques in N m, forces in N",
        "coordinates": m.coords.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "coordinate_info": coords,
        "parameters": params,
        "parameter_info": info,
        "gravity": m.gravity.iter().map(|p| py.poly(p)).collect::<Vec<_>>(),
        "groups": groups,
        "equations": equations,
        "warnings": m.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    });
    v["model"] = model_json(m, &py);
    if steps {
        v["steps"] = json!(steps_text(d, eqs, Style::Text));
    }
    v
}

/// The resolved geometry (frame tree and bodies) with every quantity as a
/// Python expression in the parameters, so that another tool (e.g.
/// `benches/sympy_compare.py`) can build exactly the same system. `null`
/// for DH-form specs.
fn model_json(m: &Model, py: &Printer) -> Value {
    use crate::model::{Placement, Step};
    if m.frames.is_empty() {
        return Value::Null;
    }
    let vec3 = |v: &crate::geom::Vec3| v.iter().map(|p| py.poly(p)).collect::<Vec<_>>();
    let mat3 = |r: &Mat3| r.0.iter().map(|row| row.iter().map(|p| py.poly(p)).collect::<Vec<_>>()).collect::<Vec<_>>();
    let frames: Vec<Value> = m
        .frames
        .iter()
        .map(|f| {
            let steps: Vec<Value> = f
                .steps
                .iter()
                .map(|s| match s {
                    Step::Translate(v) => json!({"translate": vec3(v)}),
                    Step::Rotate(r) => json!({"rotate": mat3(r)}),
                    Step::Joint { coord, axis } => json!({
                        "joint": m.coords[*coord].name,
                        "kind": if m.coords[*coord].kind == JointKind::Revolute { "revolute" } else { "prismatic" },
                        "axis": axis.iter().map(|q| q.to_string()).collect::<Vec<_>>(),
                    }),
                })
                .collect();
            json!({"name": f.name, "parent": f.parent, "steps": steps})
        })
        .collect();
    let bodies: Vec<Value> = m
        .bodies
        .iter()
        .filter_map(|b| match &b.placement {
            Placement::Tree { frame, com, axes } => Some(json!({
                "name": b.name, "frame": frame, "com": vec3(com), "axes": mat3(axes),
                "mass": py.poly(&b.mass), "inertia": b.inertia.iter().map(|p| py.poly(p)).collect::<Vec<_>>(),
                "products": b.products.iter().map(|p| py.poly(p)).collect::<Vec<_>>(),
            })),
            Placement::Dh(_) => None,
        })
        .collect();
    json!({
        "conventions": "pose(frame) = pose(parent) * steps in order; translate: origin += R * v; rotate: R = R * M (columns of M are the new axes in the old); revolute joint: R = R * Rot(axis, q); prismatic: origin += R * (q * axis). Body COM at `com` in its frame; body axes = columns of `axes`; inertia = [Ixx, Iyy, Izz] and products = [Ixy, Ixz, Iyz], the entries of the inertia tensor about the COM in the body axes (Ixy = -integral of x y dm; products all 0: principal moments). P = -m * gravity . r_com. Damping b: tau_i += b_i * q_i_dot. Stiffness k: P += k_i * (q_i - rest_i)^2 / 2 (q_i the angle in rad or the length in m; rest_i the spring's rest position, 0 when null), tau_i += k_i * (q_i - rest_i).",
        "frames": frames,
        "bodies": bodies,
    })
}
