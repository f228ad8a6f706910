//! Tests of reading specs: accepted layouts, and every refusal's message and location.

use super::*;

fn parse(src: &str) -> Result<Model, SpecError> {
    parse_spec(src, "t.yaml", &Limits::default())
}

/// A one-DOF head and nothing else.
pub(crate) const MINIMAL: &str = "
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";

/// A name near a declared one is suggested with the way to declare it, since the near name
/// may be another body's quantity (a deleted `I_Wzz` had been offered the head's `I_Hzz`
/// alone: helper-74); an inertia tensor is told how to give products of inertia.
#[test]
fn help_for_an_undeclared_name_and_an_inertia_tensor() {
    let first_help = |src: &str| parse(src).unwrap_err().errors().next().unwrap().help.clone().unwrap_or_default();
    let undeclared = MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I, Iz]");
    assert_eq!(
        first_help(&undeclared),
        "did you mean `I`? or, if `Iz` is meant, declare it under `parameters`, e.g. `Iz: 0.1`"
    );
    for flat in ["[I, I, I, 0, 0, 0]", "[I, 0, 0, 0, I, 0, 0, 0, I]"] {
        let h = first_help(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {flat}")));
        assert!(
            h.contains("[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]") && h.contains("{xx: .."),
            "{flat}: {h}"
        );
    }
    assert_eq!(first_help(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I]")), "");
}

/// The first error of `src`, as `path: message (help)`.
fn first_error(src: &str) -> String {
    let e = parse(src).unwrap_err();
    let d = e.errors().next().unwrap();
    format!("{}: {} ({})", d.path, d.message, d.help.clone().unwrap_or_default())
}

/// A tensor as rows or as a mapping reads into the diagonal and the products `[xy, xz,
/// yz]`; principal moments have none.
#[test]
fn an_inertia_tensor_reads_as_rows_or_a_mapping() {
    let with = |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}"))).unwrap();
    let i = Poly::var(Var::param(3));
    let rows = with("[[I, 0.001, -0.002], [0.001, I, 0.003], [-0.002, 0.003, I]]");
    let map = with("{xx: I, yy: I, zz: I, xy: 0.001, xz: -0.002, yz: 0.003}");
    let c = |x: &str| Poly::constant(Q::parse_decimal(x).unwrap());
    assert_eq!(rows.bodies[0].inertia, [i.clone(), i.clone(), i.clone()]);
    assert_eq!(rows.bodies[0].products, [c("0.001"), c("-0.002"), c("0.003")]);
    assert_eq!(map.bodies[0], rows.bodies[0]);
    // Products left out of the mapping are zero, as are a list's.
    let partial = with("{xx: I, yy: I, zz: I, yz: 0.003}");
    assert_eq!(partial.bodies[0].products, [Poly::zero(), Poly::zero(), c("0.003")]);
    assert!(parse(MINIMAL).unwrap().bodies[0].products.iter().all(Poly::is_zero));
}

/// Rows that are not symmetric, a mapping without a diagonal entry or with a wrong key, and a
/// wheel given a tensor are refused at their key.
#[test]
fn a_malformed_inertia_tensor_is_refused_at_its_key() {
    let with = |inertia: &str| first_error(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
    assert_eq!(
        with("[[I, 0.001, 0], [0.002, I, 0], [0, 0, I]]"),
        "head.inertia[1][0]: an inertia tensor is symmetric, but row 2 column 1 is `0.002` where row 1 column 2 is `0.001` (write each product twice, equal; or give the six entries as a mapping `{xx: .., yy: .., zz: .., xy: .., xz: .., yz: ..}`)"
    );
    assert!(with("[[I, 0], [0, I], [0, 0, I]]").starts_with("head.inertia: expected the inertia tensor as rows"));
    assert_eq!(
        with("{xx: I, zz: I}"),
        "head.inertia: missing key `yy` (a diagonal entry of the inertia tensor) in `head.inertia` ()"
    );
    assert_eq!(
        with("{xx: I, yy: I, zz: I, zy: 0}"),
        "head.inertia.zy: unknown key `zy` in an inertia tensor (the tensor is symmetric and the mapping takes each product once: write `yz` (keys `xx`, `yy`, `zz`, `xy`, `xz`, `yz`))"
    );
    let cad = with("{xx: I, yy: I, zz: I, I_zy: 0}");
    assert!(cad.contains("write `yz`"), "{cad}");
    assert!(with("{xx: I, yy: I, zz: I, xyz: 0}").contains("did you mean"));
    let urdf = with("{xx: I, yy: I, zz: I, Ixy: 0}");
    assert!(
            urdf.starts_with("head.inertia.Ixy: unknown key `Ixy` in an inertia tensor (the mapping's keys are the entries' indices: write `xy`"),
            "{urdf}"
        );
    let wheel = MINIMAL.to_string()
        + "gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [[I, 0, 0], [0, I, 0], [0, 0, I]]}
    wheel: {mass: m, inertia: [[I, 0, 0], [0, I, 0], [0, 0, I]]}
";
    let e = first_error(&wheel);
    assert!(e.contains("wheel.inertia") && e.contains("a wheel's inertia is its principal moments"), "{e}");
}

/// A tensor no body has is refused at the spec's values and at overridden ones, with its
/// principal moments (the eigenvalues) and a word on the products' sign.
#[test]
fn an_impossible_inertia_tensor_is_refused() {
    let with = |inertia: &str| first_error(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
    // Eigenvalues -0.01, 0.01, 0.03: not positive semidefinite.
    let e = with("{xx: 0.01, yy: 0.01, zz: 0.01, xy: 0.02}");
    assert!(e.starts_with("head.inertia: the inertia tensor must be positive semidefinite, but its principal moments (eigenvalues) are [-0.01, 0.01, 0.03] kg m^2"), "{e}");
    assert!(e.contains("I_xy = -integral of x y dm"), "{e}");
    // Eigenvalues 0.001, 0.001, 0.019: positive, but no rigid body's.
    let e = with("{xx: 0.01, yy: 0.01, zz: 0.001, xy: 0.009}");
    assert!(e.contains("violate the triangle inequality: 0.019 exceeds the sum of the other two (0.002)"), "{e}");
    // Its excess is named: the two sides can agree to six digits.
    assert!(e.contains("(0.002) by 0.017"), "{e}");
    // A tensor near a double's range, whose trace overflows, is judged all the same (an
    // infinite tolerance had let it pass).
    let e = with("{xx: 9e307, yy: 9e307, zz: 9e307, xy: 8.9e307}");
    assert!(e.contains("violate the triangle inequality"), "{e}");
    // Finite entries whose principal moments are beyond a double are refused as such.
    let e = with("{xx: 1e308, yy: 1e308, zz: 1e308, xy: 1e308}");
    assert!(e.contains("principal moments (eigenvalues) are beyond a 64-bit float"), "{e}");
    // The same check for an overridden product.
    let m = parse(
        &MINIMAL
            .replace("inertia: [I, I, I]", "inertia: {xx: I, yy: I, zz: I, xy: Ixy}")
            .replace("I: 0.01}", "I: 0.01, Ixy: 0.001}"),
    )
    .unwrap();
    let mut vals = m.param_values();
    assert!(m.check_values(&vals).is_empty());
    vals[4] = 0.02;
    let v = m.check_values(&vals);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].message.contains("positive semidefinite"), "{}", v[0]);
}

/// A thin ring's tensor as a CAD tool exports it, six digits, is at the triangle
/// inequality's edge and broken by rounding alone (1.7e-7 of its trace): accepted, as are its
/// principal moments rounded so; a real violation is still refused.
#[test]
fn a_rounded_tensor_at_the_triangle_edge_is_accepted() {
    // R diag(1, 1, 2) R^T * 1e-4, R = [[2, -1, 2], [2, 2, -1], [-1, 2, 2]] / 3, to six digits.
    let ring = "[[1.44444e-4, -0.222222e-4, 0.444444e-4], [-0.222222e-4, 1.11111e-4, -0.222222e-4], [0.444444e-4, -0.222222e-4, 1.44444e-4]]";
    let with = |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
    assert!(with(ring).is_ok(), "{:?}", with(ring).err());
    assert!(with("[1.23457e-4, 1.23457e-4, 2.46915e-4]").is_ok());
    assert!(with("[1.2e-4, 1.2e-4, 2.41e-4]").is_err());
}

/// A product typed in kg m^2 in a g mm^2 file is read 1e9 too small and warned about at its
/// entry; a real product, one with its unit, and a product in an SI file are not.
#[test]
fn a_product_far_below_the_moments_in_a_non_si_file_is_warned_about() {
    let spec = |units: &str, product: &str| {
        format!(
            "{units}gravity: {{magnitude: g}}
parameters: {{g: {{value: 9.81, unit: m/s^2}}, m: 4500, l: 100, I: 2e7, P: {product}}}
head:
  dofs: [{{coordinate: theta, motion: pitch}}, {{coordinate: phi, motion: roll}}]
  mass: m
  com: [0, 0, l]
  inertia: {{xx: I, yy: I, zz: I, yz: P}}
"
        )
    };
    let small = |units: &str, product: &str| {
        let m = parse(&spec(units, product)).unwrap_or_else(|e| panic!("{e}"));
        m.warnings
            .iter()
            .filter(|w| w.message.contains("a product of inertia of"))
            .map(|w| (w.line, w.column))
            .collect::<Vec<_>>()
    };
    let mm_g = "units: {length: mm, mass: g}\n";
    assert_eq!(small(mm_g, "2.1e-6"), vec![(8, 38)]);
    assert!(small(mm_g, "3e5").is_empty());
    assert!(small(mm_g, "{value: 2.1e-6, unit: kg m^2}").is_empty());
    assert!(small("", "2.1e-6").is_empty());
}

/// A tensor's radius of gyration is judged by its largest principal moment, not its
/// largest diagonal entry: principal moments [5.5, 5.5, 11] 1e-7 kg m^2 of 1 kg (1.05 mm) in
/// rotated axes have a largest diagonal entry of 7.9e-7 (0.89 mm, under the 1 mm bound).
#[test]
fn a_tensor_radius_of_gyration_uses_its_largest_principal_moment() {
    let r = [[2.0, -1.0, 2.0], [2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]].map(|row: [f64; 3]| row.map(|x| x / 3.0));
    let d = [5.5e-7, 5.5e-7, 1.1e-6];
    let t: Vec<String> = (0..3)
        .map(|i| {
            let row: Vec<String> =
                (0..3).map(|j| format!("{:e}", (0..3).map(|k| r[i][k] * r[j][k] * d[k]).sum::<f64>())).collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let warned = |inertia: &str| {
        let src = MINIMAL.replace("m: 2,", "m: 1,").replace("inertia: [I, I, I]", &format!("inertia: {inertia}"));
        parse(&src).unwrap().warnings.iter().any(|w| w.message.contains("radius of gyration"))
    };
    assert!(!warned(&format!("[{}]", t.join(", "))));
    assert!(warned("[7.9e-7, 7.9e-7, 7.9e-7]"));
}

/// The Jacobi eigenvalues against a tensor built from known ones, also near a double's
/// range.
#[test]
fn symmetric_eigenvalues_recover_a_rotated_diagonal() {
    let r = [[2.0, -1.0, 2.0], [2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]].map(|row: [f64; 3]| row.map(|x| x / 3.0));
    let d = [1.0, 2.5, 3.0];
    let a: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * r[j][k] * d[k]).sum()));
    let mut e = crate::model::symmetric_eigenvalues(a);
    e.sort_by(f64::total_cmp);
    for (x, y) in e.iter().zip(&d) {
        assert!((x - y).abs() < 1e-14, "{e:?}");
    }
    assert_eq!(
        crate::model::symmetric_eigenvalues([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 2.0]]),
        [1.0, 3.0, 2.0]
    );
    // A thin rod's [0, I, I] in rotated axes: the zero stays zero to rounding (the closed-form
    // cubic had given 3 -+ 1.4e-8 for the double root below, and so a negative moment here).
    let rod = [0.0, 2.0, 2.0];
    let a: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| r[i][k] * r[j][k] * rod[k]).sum()));
    let mut e = crate::model::symmetric_eigenvalues(a);
    e.sort_by(f64::total_cmp);
    assert!(e[0].abs() < 1e-15 && (e[1] - 2.0).abs() < 1e-15 && (e[2] - 2.0).abs() < 1e-15, "{e:?}");
    // Near the top of a double's range (2 a_pq overflows unscaled) and at subnormal sizes.
    for size in [1e307, 1e-310] {
        let mut e = crate::model::symmetric_eigenvalues(a.map(|row| row.map(|x| x * size)));
        e.sort_by(f64::total_cmp);
        assert!((e[2] / size - 2.0).abs() < 1e-9 && (e[0] / size).abs() < 1e-9, "{size}: {e:?}");
    }
    // Two equal eigenvalues (the cubic's double root).
    let mut e = crate::model::symmetric_eigenvalues([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 3.0]]);
    e.sort_by(f64::total_cmp);
    assert!((e[0] - 1.0).abs() < 1e-14 && (e[1] - 3.0).abs() < 1e-14 && (e[2] - 3.0).abs() < 1e-14, "{e:?}");
}

#[test]
fn minimal_layout_reads() {
    let m = parse(MINIMAL).unwrap();
    assert_eq!(m.coords.len(), 1);
    assert_eq!(m.bodies.len(), 1);
    assert_eq!(m.params[0].dim, Some(Dim::ACCELERATION));
    assert_eq!(m.params[2].dim, Some(Dim::LENGTH));
}

/// An expression's error points at the character at fault as the source shows it, in every
/// scalar style on one line (a quoted value had been one column early, and each escape had
/// moved it by its length), and at the whole value where the source does not show it
/// character by character (a folded or block scalar).
#[test]
fn an_expression_error_points_at_its_character_in_the_source() {
    let at = |value: &str| {
        let src = MINIMAL.replace("mass: m\n", &format!("mass: {value}\n"));
        let e = parse(&src).unwrap_err();
        let d = e.errors().next().unwrap().clone();
        assert_eq!(d.path, "head.mass", "{value}: {d:?}");
        let line = src.lines().nth(d.line as usize - 1).unwrap();
        let shown: String = line.chars().skip(d.column as usize - 1).collect();
        let caret = d.span.map(|(start, len)| &src[start..start + len]);
        (shown, caret.unwrap_or_default().to_string())
    };
    // (value as written, the source from the error's column on, the text the span covers)
    for (value, shown, span) in [
        ("m * * 2", "* 2", "*"),
        ("'m * * 2'", "* 2'", "*"),
        ("\"m * * 2\"", "* 2\"", "*"),
        // (`''` is one quote of the value, where the expression fails: at the pair.)
        ("'m * '''", "'''", "''"),
        ("\"\\t m * ) 2\"", ") 2\"", ")"),
        ("\"\\x41 * ) 2\"", ") 2\"", ")"),
        // (An escape the expression cannot read: the escape.)
        ("\"m * \\u0021\"", "\\u0021\"", "\\u0021"),
        ("\"é * ) 2\"", ") 2\"", ")"),
        ("\"m ζ\"", "ζ\"", "ζ"),
        ("m *", "", "\n"),
        ("'m *'", "'", "'"),
    ] {
        assert_eq!(at(value), (shown.to_string(), span.to_string()), "{value}");
    }
    // A block scalar's line is shown as it is; over two lines, folded or block, the error is
    // at the whole value, from its start.
    assert_eq!(at("|\n    m * * 2"), ("* 2".to_string(), "*".to_string()), "block");
    assert_eq!(at("m *\n    * 2").0, "m *", "folded");
    assert_eq!(at("|\n    m *\n    * 2").0, "m *", "block over two lines");
    // A double-quoted value continued by a backslash at the line's end (helper-70: the caret
    // had been under the backslash).
    assert_eq!(at("\"m *\\\n    * 2\"").0, "\"m *\\", "continued");
}

/// A file of comments alone is refused as an empty one is, at its first line (it had been
/// "found nothing (null)" at line 2 of a one-line file: helper-69).
#[test]
fn a_file_of_comments_alone_is_refused_as_empty() {
    for (src, what) in [("", "the file is empty"), ("  \n\n", "the file is empty")].into_iter().chain([
        ("# only a comment", "the file holds only comments"),
        ("# a\n\n  # b\n", "the file holds only comments"),
        ("# a\r# b\r", "the file holds only comments"),
    ]) {
        let e = parse(src).unwrap_err();
        let d = e.errors().next().unwrap();
        assert_eq!((d.line, d.message.as_str()), (1, &*format!("{what}: expected a YAML mapping describing a layout")));
        assert!(d.help.as_deref().unwrap().contains("gyrodyn's specs/single_gyro.yaml"), "{d:?}");
    }
}

/// Lone-CR line endings are line breaks for the empty-file check too: a layout whose first
/// line is a comment reads (helper-70: it had been "the file holds only comments").
#[test]
fn a_layout_with_lone_cr_line_endings_reads() {
    let src = format!("# a comment first\n{MINIMAL}").replace('\n', "\r");
    assert_eq!(parse(&src).unwrap().coords.len(), 1);
}

#[test]
fn unknown_key_gets_suggestion_and_location() {
    let e = parse(&MINIMAL.replace("inertia: [I", "intertia: [I")).unwrap_err();
    let d = e.errors().find(|d| d.message.contains("unknown key")).unwrap();
    assert_eq!(d.path, "head.intertia");
    assert_eq!(d.line, 8);
    assert!(d.help.as_deref().unwrap().contains("did you mean `inertia`"));
}

#[test]
fn mm_g_units_convert_exactly() {
    let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2384.53, l: 100, I: {value: 6146383.34, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
    let m = parse(src).unwrap();
    assert_eq!(m.params[1].exact, Q::new(238453, 100000));
    assert_eq!(m.params[2].value, 0.1);
    assert_eq!(m.params[3].value, 0.00614638334);
    assert_eq!(m.params[0].value, 9.81);
}

/// A non-zero number too small for a double is refused however far its exponent goes: `1e-320`
/// was, but `1e-5000` (beyond the exact reader's range) fell back to the double 0 and was
/// accepted as 0, and `m_H: 4e-5000` was "a mass must be positive, found 0".
#[test]
fn a_tiny_literal_is_refused_not_read_as_zero() {
    let underflow = |src: &str, path: &str| {
        let e = parse(src).expect_err(src);
        let d = e.errors().find(|d| d.path == path).unwrap_or_else(|| panic!("{path}: {e}"));
        assert!(d.message.contains("too small for a 64-bit float (under 2.2e-308)"), "{}", d.message);
        assert!(!e.to_string().contains("must be positive"), "{e}");
    };
    underflow(&MINIMAL.replace("I: 0.01}", "I: 0.01, c_W: 1e-5000}"), "parameters.c_W");
    underflow(&MINIMAL.replace("m: 2,", "m: 4e-5000,"), "parameters.m");
    underflow(&MINIMAL.replace("m: 2,", "m: -4e-5000,"), "parameters.m");
    underflow(&MINIMAL.replace("m: 2,", "m: {value: 4e-5000, unit: g},"), "parameters.m.value");
    underflow(&MINIMAL.replace("m: 2,", "m: \"2*1e-5000\","), "parameters.m");
    underflow(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, \"l + 1e-5000\"]"), "head.com[2]");
    underflow(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, 1e-99999999999999999999]"), "head.com[2]");
    // As `1e-320` always was.
    underflow(&MINIMAL.replace("m: 2,", "m: 1e-320,"), "parameters.m");
    // A zero is zero, whatever its exponent.
    let m = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [0e-5000, 0, l]")).unwrap();
    assert_eq!(m.bodies.len(), 1);
}

/// A number of more significant digits than `MAX_DIGITS` (100) is refused, before any exact
/// arithmetic on it, naming its key; so is one too large for a double, shown in part. A
/// 200,000-digit value had been read (5.8 s in `gyrodyn derive`, 110 s in `derive!()`), and a
/// 200,000-digit integer refused as "invalid YAML" with the whole number and no key.
#[test]
fn numbers_of_absurd_length_are_refused_quickly_by_key() {
    let refused = |src: &str, path: &str, needle: &str| {
        let t = std::time::Instant::now();
        let e = parse(src).expect_err(path);
        let secs = t.elapsed().as_secs_f64();
        assert!(secs < 0.5, "{path}: {secs} s");
        let d = e.errors().find(|d| d.path == path).unwrap_or_else(|| panic!("{path}: {e}"));
        assert!(d.message.contains(needle), "{path}: {}", d.message);
        assert!(d.message.len() < 300 && d.help.is_some(), "{path}: {d}");
        assert!(d.line > 0 && d.column > 0, "{d}");
        d.clone()
    };
    let many = |n: usize| format!("2384.{}", "3".repeat(n));
    let digits = "significant digits, more than the 100 a number in a spec may have";
    for n in [97, 1000, 200_000] {
        let src = MINIMAL.replace("m: 2,", &format!("m: {{value: {}, unit: kg}},", many(n)));
        let d = refused(&src, "parameters.m.value", &format!("has {} {digits}", n + 4));
        assert_eq!(d.line, 3, "{d}");
        assert!(d.help.as_deref().unwrap_or_default().contains("round it"), "{d}");
    }
    refused(&MINIMAL.replace("m: 2,", &format!("m: {},", many(300))), "parameters.m", digits);
    refused(&MINIMAL.replace("m: 2,", &format!("m: '{}',", many(300))), "parameters.m", digits);
    refused(&MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, {}]", many(300))), "head.com[2]", digits);
    // In an expression (at most 2000 characters), the number is named, not the whole text.
    let d = refused(
        &MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, '{}*l']", many(1900))),
        "head.com[2]",
        "in the centre of mass: the number `2384.3333",
    );
    assert!(d.message.contains(&format!("has 1904 {digits}")), "{d}");
    // Too large for a double: shown in part, with its length; a huge exponent alike.
    let big = format!("1{}", "0".repeat(200_000));
    let d = refused(
        &MINIMAL.replace("m: 2,", &format!("m: {{value: {big}}},")),
        "parameters.m.value",
        "(200001 digits) is too large for a 64-bit float (over 1.8e308)",
    );
    assert!(!d.message.contains("invalid YAML"), "{d}");
    for (value, path) in [
        ("m: 1e999999999,", "parameters.m"),
        ("m: '1e999999999',", "parameters.m"),
        ("m: -1e999999999,", "parameters.m"),
    ] {
        refused(&MINIMAL.replace("m: 2,", value), path, "is too large for a 64-bit float (over 1.8e308)");
    }
    refused(
        &MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, '1e999999999*l']"),
        "head.com[2]",
        "in the centre of mass: `1e999999999` is too large for a 64-bit float",
    );
    refused(&MINIMAL.replace("m: 2,", "m: 1e-999999999,"), "parameters.m", "too small for a 64-bit float");
    refused(
        &MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, '1e-999999999*l']"),
        "head.com[2]",
        "too small for a 64-bit float",
    );
    // Not a number at all: NaN and infinities, each named (all of them, not the first only).
    let e = parse(&MINIMAL.replace("m: 2, l: 0.1", "m: .nan, l: -.inf")).unwrap_err();
    let named: Vec<(&str, &str)> = e.errors().map(|d| (d.path.as_str(), d.message.as_str())).collect();
    assert_eq!(
        named,
        [("parameters.m", "`.nan` is not a finite number"), ("parameters.l", "`-.inf` is not a finite number")]
    );
    // Up to the bound, and the thesis's long decimals, read exactly.
    let m = parse(&MINIMAL.replace("m: 2,", &format!("m: {},", many(96)))).unwrap();
    assert_eq!(m.params[1].exact, Q::parse_decimal(&many(96)));
    let m = parse(&MINIMAL.replace("m: 2,", "m: 0.1234567890123456789,")).unwrap();
    assert_eq!(m.params[1].exact, Some(Q::from_bigints(1234567890123456789u64.into(), 10u64.pow(19).into()).unwrap()));
}

/// A damping or a stiffness declared without a unit in a mm-g file is in g mm^2/s (1e-9 N m s)
/// and g mm^2/s^2: the same number written inline was warned about, the declared one was
/// silently scaled (`b_phi: 0.1` became 1e-10 N m s/rad). Now it is warned about at its own
/// line, with the SI value and the unit to give; an explicit unit or an SI file is quiet.
#[test]
fn a_unitless_damping_or_stiffness_parameter_in_a_mm_g_file_is_warned_about() {
    let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m: 2384.53
  l: 100
  I: {value: 6146383.34, unit: g mm^2}
  b_phi: 0.1
  k_phi: 0.03
head:
  dofs: [{coordinate: phi, motion: roll, damping: b_phi, stiffness: k_phi}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
    let m = parse(src).unwrap();
    let b = m.params.iter().find(|p| p.name == "b_phi").unwrap();
    assert!((b.value - 1e-10).abs() < 1e-24, "{}", b.value);
    let w = |name: &str| {
        m.warnings
            .iter()
            .find(|w| w.path == format!("parameters.{name}"))
            .unwrap_or_else(|| panic!("no warning for `{name}`: {:?}", m.warnings))
    };
    let wb = w("b_phi");
    assert_eq!(wb.line, 9);
    assert!(wb.message.contains("parameter `b_phi` has no unit"), "{}", wb.message);
    assert!(wb.message.contains("head.dofs[0].damping"), "{}", wb.message);
    assert!(wb.message.contains("0.1 here is 1e-10 N m s/rad"), "{}", wb.message);
    assert!(wb.help.as_deref().unwrap().contains("`b_phi: {value: 0.1, unit: N m s/rad}`"), "{:?}", wb.help);
    let wk = w("k_phi");
    assert_eq!(wk.line, 10);
    assert!(wk.message.contains("0.03 here is 3e-11 N m/rad"), "{}", wk.message);
    assert!(wk.help.as_deref().unwrap().contains("unit: N m/rad}"), "{:?}", wk.help);
    // With a unit, or in an SI file, nothing to warn about.
    let with_unit = src
        .replace("b_phi: 0.1", "b_phi: {value: 0.1, unit: N m s/rad}")
        .replace("k_phi: 0.03", "k_phi: {value: 0.03, unit: N m/rad}");
    let m = parse(&with_unit).unwrap();
    assert!(!m.warnings.iter().any(|w| w.path.starts_with("parameters.")), "{:?}", m.warnings);
    let m =
        parse(&MINIMAL.replace("I: 0.01}", "I: 0.01, b: 0.1}").replace("motion: roll}", "motion: roll, damping: b}"))
            .unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

/// The help for an undeclared name shows a unit in a non-SI file, where a plain `0.1` would be
/// in the file's units; in an SI file it stays a plain number.
#[test]
fn declaring_a_missing_name_is_shown_with_a_unit_in_a_non_si_file() {
    let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2384.53, l: 100, I: {value: 6146383.34, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll, damping: zzz}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
";
    let help = |src: &str| {
        let e = parse(src).unwrap_err();
        e.errors().find(|d| d.message.contains("unknown name `zzz`")).unwrap().help.clone().unwrap()
    };
    assert!(help(src).contains("`zzz: {value: 0.1, unit: N m s/rad}`"), "{}", help(src));
    let si = MINIMAL.replace("motion: roll}", "motion: roll, damping: zzz}");
    assert!(help(&si).contains("`zzz: 0.1`"), "{}", help(&si));
}

/// A parameter whose unit cannot be read is reported once: no check judges its number in the
/// file's units (a `kg m2` typo in a mm-g file had added a false triangle-inequality error,
/// `kilogram` a false implausible-mass warning).
#[test]
fn an_unknown_unit_is_the_only_diagnostic() {
    let src = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: 9810, m: 4500, l: 100, I: 22000000, K: 15000000, J: {value: 0.020, unit: kg m2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [J, I, K]
";
    let e = parse(src).unwrap_err();
    let msgs: Vec<String> = e.diagnostics.iter().map(|d| d.message.clone()).collect();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(msgs[0].contains("unknown unit `m2`"), "{msgs:?}");
    let e = parse(&src.replace("J: {value: 0.020, unit: kg m2}", "J: {value: 0.020, unit: kg m^2}")).map(|_| ());
    assert!(e.is_ok(), "the corrected spec parses: {e:?}");
}

/// A mass and moments in inconsistent units pass each magnitude check but not the radius
/// of gyration: a 4.5 g head (4.5 typed for 4500 in a gram file) with a 0.02 kg m^2 moment.
#[test]
fn an_implausible_radius_of_gyration_is_warned_about() {
    let gyr = |src: &str| -> Vec<String> {
        parse(src)
            .unwrap()
            .warnings
            .iter()
            .filter(|w| w.message.contains("radius of gyration"))
            .map(|w| format!("{}: {}", w.path, w.message))
            .collect()
    };
    assert!(gyr(MINIMAL).is_empty(), "{:?}", gyr(MINIMAL));
    let light = gyr(&MINIMAL.replace("m: 2,", "m: 0.0045,"));
    assert_eq!(light.len(), 1, "{light:?}");
    assert!(light[0].starts_with("head.inertia: the head: its radius of gyration sqrt(I/m) is 1.491 m"), "{light:?}");
    let tiny = gyr(&MINIMAL.replace("I: 0.01", "I: 1e-13"));
    assert!(tiny.len() == 1 && tiny[0].contains("2.236e-7 m"), "{tiny:?}");
    // Not on top of a magnitude warning about the same parameter (a 0.5 g mass).
    let both = parse(&MINIMAL.replace("m: 2,", "m: 0.0005,")).unwrap();
    let msgs: Vec<&str> = both.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(msgs.iter().any(|m| m.contains("a mass of")) && !msgs.iter().any(|m| m.contains("gyration")), "{msgs:?}");
}

/// An expression too long to read is quoted in part: the source line under the message shows
/// it (the whole 4,000-character expression had been repeated in the message).
#[test]
fn a_long_bad_expression_is_quoted_in_part() {
    let long = vec!["l"; 1200].join("+");
    let e = parse(&MINIMAL.replace("com: [0, 0, l]", &format!("com: [0, 0, \"{long}\"]"))).unwrap_err();
    let msg = &e.diagnostics[0].message;
    assert!(msg.contains("expression longer than") && msg.contains("l+l+l+") && msg.contains("...`"), "{msg}");
    assert!(msg.len() < 200, "{} characters: {msg}", msg.len());
}

#[test]
fn physical_checks() {
    let e = parse(&MINIMAL.replace("m: 2,", "m: -2,")).unwrap_err();
    assert!(e.to_string().contains("mass must be positive"), "{e}");
    let e = parse(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [I, I, 0.05]")).unwrap_err();
    assert!(e.to_string().contains("triangle inequality"), "{e}");
    let help = |e: &SpecError| e.errors().next().and_then(|d| d.help.clone()).unwrap_or_default();
    assert!(!help(&e).contains("another unit"), "{}", help(&e));
    // One moment a thousand times off the others: a unit is asked about (helper-74).
    let e = parse(&MINIMAL.replace("inertia: [I, I, I]", "inertia: [2e-11, 0.022, 0.015]")).unwrap_err();
    assert!(help(&e).contains("one is about 10^9 times another: a value in another unit?"), "{}", help(&e));
    let e = parse(&MINIMAL.replace("mass: m", "mass: m_typo")).unwrap_err();
    assert!(e.to_string().contains("unknown name `m_typo`"), "{e}");
    let e = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [0, 0, m]")).unwrap_err();
    assert!(e.to_string().contains("used as a length here but as a mass"), "{e}");
}

#[test]
fn numbers_written_with_units_are_recognised() {
    assert_eq!(number_with_unit("4500 g"), Some(("4500", "g")));
    assert_eq!(number_with_unit("20deg"), Some(("20", "deg")));
    assert_eq!(number_with_unit(" -40 deg"), Some(("-40", "deg")));
    assert_eq!(number_with_unit("2e3kg"), Some(("2e3", "kg")));
    assert_eq!(number_with_unit("1e-3 m/s^2"), Some(("1e-3", "m/s^2")));
    for not in ["heavy", "2*x", "20 degrees", "5", "", "e5 m", "1.5.2 mm"] {
        assert_eq!(number_with_unit(not), None, "{not}");
    }
    assert!(
        unit_in_value_help("4500 g", "parameters.m_H", &UnitSystem::default())
            .unwrap()
            .contains("`m_H: {value: 4500, unit: g}`")
    );
    let deg = UnitSystem { degrees: true, names: ("m".into(), "kg".into(), "deg".into()), ..UnitSystem::default() };
    assert!(unit_in_value_help("40deg", "head.dofs[0].limits[1]", &deg).unwrap().contains("write `40`"));
    // Not the file's unit: the number alone would be wrong, so convert.
    let help = unit_in_value_help("-0.5 rad", "head.dofs[0].limits[0]", &deg).unwrap();
    assert!(help.contains("convert `-0.5 rad` to deg") && !help.contains("write"), "{help}");
    let help = unit_in_value_help("-10 mm", "head.dofs[3].limits[0]", &UnitSystem::default()).unwrap();
    assert!(help.contains("convert `-10 mm`"), "{help}");
    assert_eq!(number_with_unit("1.5e+3 g"), Some(("1.5e+3", "g")));
}

/// The implausible-magnitude warning names the worst component, not the first.
#[test]
fn implausible_magnitudes_name_the_worst_component() {
    let m = parse(&MINIMAL.replace("com: [0, 0, l]", "com: [3, 0, -4]")).unwrap();
    let w: Vec<&str> = m.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(w.iter().any(|w| w.contains("of -4 m (its z component)")), "{w:?}");
}

/// A non-zero position component under half a millimetre is warned about (metres typed into
/// a mm file; one component had passed silently: helper-74); half a millimetre and zero are not.
#[test]
fn a_position_component_under_half_a_millimetre_is_warned_about() {
    let warnings = |com: &str| -> Vec<String> {
        let m = parse(&MINIMAL.replace("com: [0, 0, l]", com)).unwrap();
        m.warnings.iter().map(|w| w.message.clone()).collect()
    };
    let w = warnings("com: [0, 0.00002, l]");
    assert!(w.iter().any(|w| w.contains("of 0.00002 m (its y component) is implausible")), "{w:?}");
    assert!(warnings("com: [0, 0.0005, l]").is_empty(), "{:?}", warnings("com: [0, 0.0005, l]"));
}

/// An implausible value from a sum of many parameters names the first few, then counts the
/// rest (a sum of three hundred had printed three hundred names on one line).
#[test]
fn implausible_sums_name_a_few_parameters() {
    let names: Vec<String> = (0..8).map(|i| format!("z{i}")).collect();
    let decls: String = names.iter().map(|n| format!(", {n}: 20")).collect();
    let src = MINIMAL
        .replace("I: 0.01}", &format!("I: 0.01{decls}}}"))
        .replace("com: [0, 0, l]", &format!("com: [0, 0, '{}']", names.join("+")));
    let m = parse(&src).unwrap();
    let w: Vec<_> = m.warnings.iter().filter(|w| w.message.contains("implausible")).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].message.contains("from `z0` at line 3, `z1` at line 3, `z2` at line 3, `z3` at line 3, `z4` at line 3, and 3 more parameters)"), "{}", w[0].message);
    assert!(!w[0].message.contains("`z5`"), "{}", w[0].message);
}

/// Ten unused parameters are warned about one by one; past ten, the rest in one warning that
/// counts them and names the last.
#[test]
fn many_unused_parameters_are_one_warning() {
    let unused = |n: usize| {
        let decls: String = (0..n).map(|i| format!("\n  u{i}: 1")).collect();
        let m = parse(&MINIMAL.replace(
            "parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}",
            &format!("parameters:\n  g: 9.81\n  m: 2\n  l: 0.1\n  I: 0.01{decls}"),
        ))
        .unwrap();
        m.warnings.iter().filter(|w| w.message.contains("never used")).map(|w| w.message.clone()).collect::<Vec<_>>()
    };
    let w = unused(11);
    assert_eq!(w.len(), 11, "{w:?}");
    assert!(w.iter().all(|w| w.ends_with("is never used")), "{w:?}");
    let w = unused(3000);
    assert_eq!(w.len(), 11, "{:?}", &w[10..]);
    assert_eq!(w[9], "parameter `u9` is never used");
    assert_eq!(
        w[10],
        "parameter `u10` is never used, nor are 2989 more declared after it (the last `u2999` at line 3007)"
    );
}

/// An implausible value from a parameter names the parameter and its line, points at the
/// component that uses it, and is warned about once however often the parameter is used.
#[test]
fn implausible_parameter_is_named_once_at_its_first_use() {
    let src = MINIMAL.replace("l: 0.1", "l: 0.1, d: 150").replace("com: [0, 0, l]", "com: [0, d, l]")
        + "gyroscopes:
  - mount: {position: [0, d, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m, inertia: [I, I, I]}
";
    let m = parse(&src).unwrap();
    let w: Vec<_> = m.warnings.iter().filter(|w| w.message.contains("implausible")).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(
        w[0].message,
        "the centre of mass of 150 m (its y component, from `d` at line 3) is implausible for a head-worn device"
    );
    assert_eq!((w[0].path.as_str(), w[0].line, w[0].column), ("head.com", 7, 12));
}

/// The unit slips for angles and speeds: warned in rad files, not with an explicit unit, in
/// degree files, or once the `units` failed to read (then every magnitude is in doubt).
#[test]
fn angle_and_speed_slips_warn_only_where_they_are_slips() {
    let spec = |units: &str, tilt: &str| {
        format!(
            "{units}gravity: {{magnitude: g}}
parameters: {{g: 9.81, m: 0.1, l: 0.1, I: 0.0001, tilt: {tilt}}}
head:
  dofs: [{{coordinate: phi, motion: roll, limits: [-45, 45]}}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {{position: [0, 0, l], rotation: [{{axis: y, angle: tilt}}]}}
    gimbal: {{coordinate: alpha, axis: y}}
    spin: {{coordinate: gamma, axis: z, speed: 11400}}
    cage: {{mass: m, inertia: [I, I, I]}}
    wheel: {{mass: m, inertia: [I, I, I]}}
"
        )
    };
    let paths = |src: String| -> Vec<String> {
        match parse(&src) {
            Ok(m) => m.warnings.iter().map(|w| w.path.clone()).collect(),
            Err(e) => e.diagnostics.iter().map(|d| format!("{:?} {}", d.severity, d.path)).collect(),
        }
    };
    let rad = paths(spec("", "20"));
    for p in ["parameters.tilt", "head.dofs[0].limits", "gyroscopes[0].spin.speed"] {
        assert!(rad.iter().any(|w| w == p), "{p} in {rad:?}");
    }
    let explicit = paths(spec("", "{value: 20, unit: rad}"));
    assert!(!explicit.iter().any(|w| w == "parameters.tilt"), "{explicit:?}");
    let deg = paths(spec("units: {angle: deg}\n", "400"));
    assert!(!deg.iter().any(|w| w == "parameters.tilt" || w == "head.dofs[0].limits"), "{deg:?}");
    let typo = paths(spec("units: {angle: degree}\n", "20"));
    assert!(typo.iter().any(|d| d == "Error units.angle"), "{typo:?}");
    assert!(!typo.iter().any(|d| d.starts_with("Warning")), "no warnings once units failed: {typo:?}");
}

/// Huge magnitudes in messages are in exponent form: `z_H: {value: 1e300}` in a mm file had
/// printed "centre of mass of 1000000…" with 297 zeros; so had a mass, an axis and a speed.
#[test]
fn huge_numbers_in_messages_are_in_exponent_form() {
    let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, I: {value: 6000000, unit: g mm^2}}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m, inertia: [I, I, I]}
";
    let long_digits = |t: &str| {
        let mut run = 0;
        t.chars().any(|c| {
            run = if c.is_ascii_digit() { run + 1 } else { 0 };
            run > 20
        })
    };
    let all = |src: &str| -> Vec<String> {
        let diags = match parse(src) {
            Ok(m) => m.warnings,
            Err(e) => e.diagnostics,
        };
        diags.iter().map(|d| format!("{} {}", d.message, d.help.as_deref().unwrap_or(""))).collect()
    };
    let com = mm.replace("l: 100,", "l: 100, z: {value: 1e300},").replace("com: [0, 0, l]", "com: [0, 0, z]");
    for (src, expect) in [
        (com, "centre of mass of 1e297 m"),
        (mm.replace("m: 2000,", "m: 1e308,"), "a mass of 1e305 kg"),
        (
            mm.replace("axis: y}", "axis: [1e308, 1e308, 0]}"),
            "[1e308, 1e308, 0] has an irrational length (sqrt(2e616))",
        ),
        (mm.replace("axis: z}", "axis: z, speed: 1e308}"), "a wheel speed of 1e308 rad/s"),
    ] {
        let msgs = all(&src);
        assert!(msgs.iter().any(|m| m.contains(expect)), "{expect}: {msgs:?}");
        assert!(!msgs.iter().any(|m| long_digits(m)), "{msgs:?}");
    }
    // Ordinary numbers print as they did.
    let msgs = all(&mm.replace("axis: z}", "axis: z, speed: 11400}"));
    assert!(msgs.iter().any(|m| m.contains("a wheel speed of 11400 rad/s (108862 rpm)")), "{msgs:?}");
}

/// A spin axis parallel to the gimbal axis is one error: no wheel-moment warning echoing it
/// (the moments are judged about the wrong axis), and the help states the rule as it is
/// (parallel refused; perpendicular for the full torque; oblique allowed with a warning).
#[test]
fn a_parallel_spin_axis_is_one_error_without_echoes() {
    let base = "
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01, m_W: 0.05, I_Wt: 0.00002, I_Ws: 0.000014}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [I, I, I]
gyroscopes:
  - mount: {position: [0, 0, l]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: SPIN}
    cage: {mass: m, inertia: [I, I, I]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
";
    for axis in ["-y", "y", "[0, 2, 0]"] {
        let e = parse(&base.replace("SPIN", axis)).unwrap_err();
        assert_eq!(e.diagnostics.len(), 1, "{axis}: {e}");
        let d = &e.diagnostics[0];
        assert_eq!(d.path, "gyroscopes[0].spin.axis");
        assert!(d.message.contains("parallel to the gimbal axis"), "{}", d.message);
        let help = d.help.as_deref().unwrap();
        assert!(help.contains("must not be parallel") && !help.contains("must be perpendicular"), "{help}");
    }
    // An oblique axis is accepted with its warning, as the help says.
    let m = parse(&base.replace("SPIN", "[0, 3, 4]").replace("[I_Wt, I_Wt, I_Ws]", "[I_Wt, I_Wt, I_Wt]")).unwrap();
    assert!(m.warnings.iter().any(|w| w.message.contains("not perpendicular")), "{:?}", m.warnings);
}

/// The unbalanced-wheel warning: about a cage axis the two transverse moments must agree;
/// about an oblique axis (the moments are along the cage axes) all three must.
#[test]
fn unbalanced_wheels_warn_for_cage_and_oblique_spin_axes() {
    let gyro = |axis: &str, inertia: &str| {
        let src = format!(
            "{MINIMAL}gyroscopes:\n  - mount: {{position: [0, 0, l]}}\n    gimbal: {{coordinate: alpha, axis: y}}\n    \
                 spin: {{coordinate: gamma, axis: {axis}}}\n    cage: {{mass: m, inertia: [I, I, I]}}\n    \
                 wheel: {{mass: m, inertia: {inertia}}}\n"
        );
        let m = parse(&src.replace("parameters: {", "parameters: {J: 0.02, ")).unwrap();
        m.warnings.iter().any(|w| w.path == "gyroscopes[0].wheel.inertia")
    };
    assert!(!gyro("z", "[I, I, J]"));
    assert!(gyro("z", "[I, J, J]"));
    assert!(gyro("[0.6, 0, 0.8]", "[I, I, J]"));
    assert!(gyro("[0.6, 0, 0.8]", "[J, I, J]"), "x and z equal, y across the spin axis differs");
    assert!(!gyro("[0.6, 0, 0.8]", "[J, J, J]"));
}

/// A product term is checked against its field's dimension: `m*r` is no moment of inertia
/// (an SI file had taken it silently); `r` is a length from its linear use in the COM.
#[test]
fn product_terms_must_have_their_fields_dimension() {
    let spec = MINIMAL
        .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
        .replace("inertia: [I, I, I]", "inertia: [m*l, m*l^2, m*l^2]");
    let e = parse(&spec).unwrap_err();
    let d = e.errors().next().unwrap();
    assert_eq!(d.path, "head.inertia[0]");
    assert_eq!(d.line, 8, "the inertia line");
    assert!(
        d.message.contains("the term `m*l` is in kg m, but this must be a moment of inertia (kg m^2)"),
        "{}",
        d.message
    );
    assert!(d.help.as_deref().unwrap().starts_with("`m` is kg, `l` is m"), "{:?}", d.help);
    assert_eq!(e.errors().count(), 1, "one error per wrong term");
    // Right products, with numbers and sums, pass (a cylinder of radius r and length l).
    let ok = MINIMAL
        .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
        .replace("inertia: [I, I, I]", "inertia: [m*r^2/4 + m*l^2/12, m*r^2/4 + m*l^2/12, m*r^2/2]");
    parse(&ok).unwrap();
}

/// A parameter used only in products takes the dimension one of them requires, so a mm file
/// converts it (it had been refused: "cannot tell the unit"); when two products disagree, or
/// a product leaves two factors unknown, the file is refused as before.
#[test]
fn product_only_parameters_get_their_dimension_from_the_product() {
    let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, r: 50}
head:
  dofs: [{coordinate: phi, motion: roll}]
  mass: m
  com: [0, 0, l]
  inertia: [m*r^2/2, m*r^2/2, m*r^2]
";
    let m = parse(mm).unwrap();
    let r = &m.params[m.param_index("r").unwrap()];
    assert_eq!((r.dim, r.value), (Some(Dim::LENGTH), 0.05));
    // `r` a length from the inertia, but `r^3` in another inertia: the second is wrong.
    let e = parse(&mm.replace("m*r^2]", "m*r^3]")).unwrap_err();
    let d = e.errors().next().unwrap();
    assert_eq!(d.path, "head.inertia[2]");
    assert!(d.message.contains("the term `m*r^3` is in kg m^3"), "{}", d.message);
    // Two unknown factors in every use: no dimension to take.
    let e = parse(&mm.replace("m: 2000", "m: 2000, s: 2").replace("m*r^2/2, m*r^2/2, m*r^2", "m*r*s, m*r*s, m*r*s"))
        .unwrap_err();
    assert!(e.errors().any(|d| d.message.contains("cannot tell the unit of parameter `r`")), "{e:?}");
}

/// Powers beyond an `i8` exponent do not wrap into a right dimension (`r^258` had passed as
/// `r^2`, and overflowed in a debug build); a term no dimension of its one unknown factor
/// can make right is refused in an SI file too.
#[test]
fn product_dimensions_use_wide_exponents_and_refuse_impossible_powers() {
    let big = MINIMAL
        .replace("l: 0.1, I: 0.01}", "l: 0.1, r: 0.05}")
        .replace("inertia: [I, I, I]", "inertia: ['m*r^2 + m*((r^8)^8)^4*r^2', m*r^2, m*r^2]");
    let e = parse(&big).unwrap_err();
    assert!(e.errors().any(|d| d.message.contains("the term `m*r^258` is in kg m^258")), "{e:?}");
    let sq =
        MINIMAL.replace("l: 0.1, I: 0.01}", "l: 0.1, I: 0.01, r: 0.3}").replace("com: [0, 0, l]", "com: [0, l, r^2]");
    let e = parse(&sq).unwrap_err();
    let d = e.errors().next().unwrap();
    assert!(d.message.contains("no dimension of `r` makes the term `r^2` a length (m)"), "{}", d.message);
    // The same in a mm file: it had said "cannot tell the unit of parameter `r`" with the help
    // to give it a unit, which only led to "the term `r^2` is in m^2".
    let mm = format!("units: {{length: mm, mass: g}}\n{}", sq.replace("r: 0.3}", "r: 50}"));
    let e = parse(&mm).unwrap_err();
    assert_eq!(e.errors().count(), 1, "{e}");
    let d = e.errors().next().unwrap();
    assert_eq!(d.path, "head.com[2]");
    assert!(d.message.contains("no dimension of `r` makes the term `r^2` a length (m)"), "{}", d.message);
    assert!(!e.to_string().contains("cannot tell the unit"), "{e}");
}

/// A number the expansion would multiply by a name (`k*(l + 10)`: the 10 becomes a multiple
/// of `k`) cannot be converted from a mm file, and is refused saying so; in an SI file it
/// needs no conversion.
#[test]
fn a_number_inside_a_product_is_refused_where_it_needs_converting() {
    let si = MINIMAL
        .replace("l: 0.1, I: 0.01}", "l: 0.1, I: 0.01, k: 0.5}")
        .replace("com: [0, 0, l]", "com: [0, 0, k*(l + 0.01)]");
    let m = parse(&si).unwrap();
    assert!(m.params.iter().all(|p| p.value.is_finite()));
    let mm = format!("units: {{length: mm, mass: g}}\n{}", si.replace("0.01)]", "10)]"));
    let e = parse(&mm).unwrap_err();
    let d = e.errors().next().unwrap();
    assert_eq!(d.path, "head.com[2]");
    assert!(d.message.contains("the plain number `10` is added inside a product or a power"), "{}", d.message);
    let pow = mm.replace("k*(l + 10)", "(l + 10)^2/100");
    assert!(parse(&pow).is_err_and(|e| e.errors().any(|d| d.message.contains("plain number `10`"))));
    // A number as a factor, or divided, is a plain coefficient.
    parse(&mm.replace("k*(l + 10)", "2*k*l/3 + l/2 + 10")).unwrap();
}

/// Two products that need different dimensions of one parameter are reported once, at the
/// term that conflicts, naming the product the dimension came from.
#[test]
fn a_conflict_through_an_inferred_dimension_names_both_products() {
    let mm = "
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, r: 50, b: {value: 0.01, unit: N m s/rad}}
head:
  dofs: [{coordinate: phi, motion: roll, damping: b*r^2}]
  mass: m
  com: [0, 0, l]
  inertia: [m*r^2, m*r^2, m*r^2]
";
    let e = parse(mm).unwrap_err();
    assert_eq!(e.errors().count(), 1, "{e:?}");
    let d = e.errors().next().unwrap();
    assert_eq!(d.path, "head.inertia[0]");
    assert!(
        d.help.as_deref().unwrap().contains("`r` is 1, as `r^2*b` in `head.dofs[0].damping` (line 6) requires"),
        "{:?}",
        d.help
    );
}

/// Metres typed into a mm file put the head's centre of mass or a mount within a millimetre
/// of the neck pivot, which the per-component magnitude check passes: warned, unless the
/// position is exactly at the pivot or only one component is small.
#[test]
fn a_position_within_a_millimetre_of_the_pivot_is_warned_about() {
    let mm = |com: &str, mount: &str| {
        format!(
            "units: {{length: mm, mass: g}}\n{}gyroscopes:
  - mount: {{position: {mount}}}
    gimbal: {{coordinate: alpha, axis: y}}
    spin: {{coordinate: gamma, axis: z}}
    cage: {{mass: m, inertia: [I, I, I]}}
    wheel: {{mass: m, inertia: [I, I, I]}}
",
            MINIMAL
                .replace(
                    "parameters: {g: 9.81, m: 2, l: 0.1, I: 0.01}",
                    "parameters: {g: {value: 9.81, unit: m/s^2}, m: 2000, l: 100, I: {value: 0.01, unit: kg m^2}}"
                )
                .replace("com: [0, 0, l]", &format!("com: {com}"))
        )
    };
    let near = |src: &str| -> Vec<String> {
        parse(src)
            .unwrap()
            .warnings
            .iter()
            .filter(|w| w.message.contains("from the neck pivot"))
            .map(|w| w.path.clone())
            .collect()
    };
    assert_eq!(near(&mm("[0, 0, 0.15]", "[0, 0, 0.18]")), ["head.com", "gyroscopes[0].mount.position"]);
    let w = parse(&mm("[0, 0, 0.15]", "[0, 0, l]")).unwrap().warnings;
    let w = w.iter().find(|w| w.path == "head.com").unwrap();
    assert_eq!(
        w.message,
        "the head's centre of mass is 1.500e-4 m from the neck pivot, less than a millimetre: implausible for a head-worn device"
    );
    assert!(near(&mm("[0, 0, 0]", "[0, 0.15, l]")).is_empty(), "at the pivot, or one small component");
    assert!(near(&mm("[0, 0, l]", "[0, 0, 180]")).is_empty());
}

/// The physical checks of overridden values name what is wrong: a negative moment as negative
/// (not as the triangle inequality it also breaks), the moment that breaks the inequality by its
/// axis, a mass of zero or below in plain numbers, and the parameters involved (cargo-mutants on
/// model.rs had found each of these unpinned by the deriver's own tests).
#[test]
fn overridden_values_that_break_the_physics_are_named() {
    let src = MINIMAL
        .replace("I: 0.01}", "Ia: 0.01, Ib: 0.01, Ic: 0.01}")
        .replace("inertia: [I, I, I]", "inertia: [Ia, Ib, Ic]");
    let m = parse(&src).unwrap();
    let base = m.param_values();
    let (im, ia) = (m.param_index("m").unwrap(), m.param_index("Ia").unwrap());
    let check = |set: &[(usize, f64)]| {
        let mut vals = base.clone();
        for &(i, v) in set {
            vals[i] = v;
        }
        m.check_values(&vals)
    };
    assert!(check(&[]).is_empty());
    for (k, axis) in ["xx", "yy", "zz"].iter().enumerate() {
        let v = check(&[(ia + k, 0.03)]);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(v[0].message.contains(&format!("I{axis} = 0.03 exceeds the sum of the other two (0.02)")), "{}", v[0]);
        assert_eq!(v[0].params, vec![ia, ia + 1, ia + 2]);
        let help = v[0].help.as_deref().unwrap();
        assert_eq!(v[0].to_string(), format!("the spec's `head.inertia` (line 8): {}; {help}", v[0].message));
    }
    let v = check(&[(ia, -0.001)]);
    assert!(v[0].message.starts_with("principal moments of inertia must not be negative"), "{}", v[0]);
    for (mass, shown) in [(0.0, "found 0 kg"), (-2.0, "found -2 kg"), (-1e-9, "found -1e-9 kg")] {
        let v = check(&[(im, mass)]);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(v[0].message.contains(&format!("{shown} (from `m`)")), "{}", v[0]);
        assert_eq!(v[0].params, vec![im]);
        assert_eq!(v[0].to_string(), format!("the spec's `head.mass` (line 6): {}", v[0].message));
    }
}

/// A thin rod along an oblique axis has a principal moment of zero and its other two equal, at
/// both edges of the check (positive semidefinite, triangle inequality) at once: accepted, as the
/// same rod along z is; a product a little larger breaks it and is refused.
#[test]
fn a_thin_rods_tensor_on_an_oblique_axis_is_accepted() {
    let with = |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
    // I (E - n n^T) with n = (1, 1, 0) / sqrt(2) and I = 0.01: principal moments [0, I, I].
    let rod = with("{xx: 0.005, yy: 0.005, zz: 0.01, xy: -0.005}");
    assert!(rod.is_ok(), "{:?}", rod.err());
    assert!(with("[0.01, 0.01, 0]").is_ok());
    let e = with("{xx: 0.005, yy: 0.005, zz: 0.01, xy: -0.0051}").unwrap_err().to_string();
    assert!(e.contains("must be positive semidefinite"), "{e}");
}

/// Where and how an inertia tensor's input errors are reported: each cell of the rows by its own
/// key path and as a moment or a product, an asymmetric pair at the second entry with both texts,
/// a mapping's missing diagonal entry (and its products zero when left out), a CAD-style key told
/// the key to write, a wheel given a tensor, and a tensor's values checked finite as one
/// (cargo-mutants on spec/inertia.rs had found these pinned only by the CLI's corpus snapshots).
#[test]
fn inertia_tensor_input_errors_name_the_entry() {
    let with = |inertia: &str| parse(&MINIMAL.replace("inertia: [I, I, I]", &format!("inertia: {inertia}")));
    let first = |inertia: &str| with(inertia).unwrap_err().errors().next().unwrap().clone();
    // A cell of the rows, by its key path: a product at [0][2], a moment at [2][2].
    let d = first("[[I, 0, x], [0, I, 0], [x, 0, I]]");
    assert_eq!(d.path, "head.inertia[0][2]", "{d}");
    assert!(d.message.contains("a product of inertia"), "{d}");
    let d = first("[[I, 0, 0], [0, I, 0], [0, 0, q]]");
    assert_eq!(d.path, "head.inertia[2][2]", "{d}");
    assert!(d.message.contains("a moment of inertia"), "{d}");
    // An asymmetric pair is reported at the entry below the diagonal, naming both.
    for (rows, path, text) in [
        (
            "[[I, 0.001, 0], [0.002, I, 0], [0, 0, I]]",
            "head.inertia[1][0]",
            "row 2 column 1 is `0.002` where row 1 column 2 is `0.001`",
        ),
        (
            "[[I, 0, 0.001], [0, I, 0], [0.002, 0, I]]",
            "head.inertia[2][0]",
            "row 3 column 1 is `0.002` where row 1 column 3 is `0.001`",
        ),
        (
            "[[I, 0, 0], [0, I, 0.001], [0, 0.002, I]]",
            "head.inertia[2][1]",
            "row 3 column 2 is `0.002` where row 2 column 3 is `0.001`",
        ),
    ] {
        let e = with(rows).unwrap_err();
        let d: Vec<_> = e.errors().collect();
        assert_eq!(d.len(), 1, "{e}");
        assert_eq!(d[0].path, path, "{}", d[0]);
        assert!(d[0].message.contains(text), "{}", d[0]);
    }
    // A mapping needs its diagonal; a product left out is zero.
    let d = first("{xx: I, yy: I, xy: 0.001}");
    assert!(d.path == "head.inertia" && d.message.contains("zz"), "{d}");
    let m = with("{xx: I, yy: I, zz: I}").unwrap();
    assert!(m.bodies[0].products.iter().all(|p| p.is_zero()));
    assert_eq!(m.bodies[0].inertia, with("[I, I, I]").unwrap().bodies[0].inertia);
    // Keys a CAD tool would write are told the key to write, and why.
    let help = |k: &str| first(&format!("{{xx: I, yy: I, zz: I, {k}: 0.001}}")).help.unwrap_or_default();
    assert_eq!(
        help("yx"),
        "the tensor is symmetric and the mapping takes each product once: write `xy` (keys `xx`, `yy`, `zz`, `xy`, `xz`, `yz`)"
    );
    assert!(help("Izy").starts_with("the mapping's keys are the entries' indices: write `yz`"), "{}", help("Izy"));
    assert!(help("izy").starts_with("the mapping's keys are the entries' indices"), "{}", help("izy"));
    // A mapping's entry that is not a value is named as a moment or a product.
    assert!(first("{xx: q, yy: I, zz: I}").message.contains("a moment of inertia"));
    assert!(first("{xx: I, yy: I, zz: I, xy: q}").message.contains("a product of inertia"));
    // Implausible sizes warn, moments and products each under their own name.
    let warned =
        |inertia: &str| -> Vec<String> { with(inertia).unwrap().warnings.iter().map(|w| w.message.clone()).collect() };
    let w = warned("[6, 6, 6]");
    assert!(w.iter().any(|m| m.starts_with("a moment of inertia of 6 kg m^2") && m.contains("implausible")), "{w:?}");
    let w = warned("{xx: 14, yy: 14, zz: 14, xy: 6}");
    assert!(w.iter().any(|m| m.starts_with("a product of inertia of 6 kg m^2") && m.contains("implausible")), "{w:?}");
    // A wheel takes principal moments only.
    let wheel = |inertia: &str| {
        let src = MINIMAL.to_string()
            + &format!(
                "gyroscopes:\n  - mount: {{position: [0, 0, l]}}\n    gimbal: {{coordinate: a, axis: y}}\n    spin: {{coordinate: w, axis: z}}\n    cage: {{mass: m, inertia: [I, I, I]}}\n    wheel: {{mass: m, inertia: {inertia}}}\n"
            );
        parse(&src).unwrap_err().errors().next().unwrap().clone()
    };
    for (inertia, found) in
        [("{xx: I, yy: I, zz: I}", "found a mapping"), ("[[I, 0, 0], [0, I, 0], [0, 0, I]]", "found a tensor's rows")]
    {
        let d = wheel(inertia);
        assert_eq!(d.path, "gyroscopes[0].wheel.inertia", "{d}");
        assert!(d.message.contains(found), "{d}");
    }
    // A tensor's six values are checked finite together, under the tensor's name.
    let m = with("{xx: I, yy: I, zz: I, xy: P}").map(|_| ()).unwrap_err().to_string();
    assert!(m.contains("`P`"), "{m}");
    let m = parse(
        &MINIMAL
            .replace("inertia: [I, I, I]", "inertia: {xx: I, yy: I, zz: I, xy: P}")
            .replace("I: 0.01}", "I: 0.01, P: 0}"),
    )
    .unwrap();
    let mut vals = m.param_values();
    vals[m.param_index("P").unwrap()] = f64::INFINITY;
    let v = m.check_values(&vals);
    assert!(v.iter().any(|v| v.message.contains("the inertia tensor [xx, yy, zz, xy, xz, yz] is not finite")), "{v:?}");
}
