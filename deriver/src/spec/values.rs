//! Reading values: exact numbers, expressions in the declared parameters and coordinates,
//! angles, vectors, axes and rotations, each checked against the dimension its key needs.

use super::*;

impl Cx<'_> {
    /// An exact number as written, before any unit conversion: a YAML number or a constant
    /// expression such as `"-1/2"` (no names).
    pub(super) fn number(&mut self, node: &Node, path: &str, what: &str) -> Option<Q> {
        match &node.value {
            Value::Num { text, value } => {
                if Q::parse_decimal_checked(text) == Err(DecimalError::TooSmall) {
                    self.underflow_error(format!("`{}` is", shorten(text)), node.loc, path);
                    return None;
                }
                // (Not the double's exact value instead: that is not the number written.)
                if self.refuse_literal(text, node.loc, path) {
                    return None;
                }
                let q = Q::parse_decimal(text).or_else(|| Q::from_f64_exact(*value));
                if q.is_none() {
                    self.err(node.loc, path, format!("{what} must be a finite number, found `{text}`"));
                }
                self.refuse_underflow(q, text, node.loc, path)
            }
            Value::Str(s) if expr::tiny_literal(s).is_some() => {
                self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                None
            }
            Value::Str(s) if expr::bad_literal(s).is_some() => {
                let (lit, e) = expr::bad_literal(s)?;
                self.err(node.loc, path, expr::literal_message(&lit, e)).help = Some(expr::literal_help(e));
                None
            }
            Value::Str(s) => match expr::parse_limited(s, self.limits.max_expression_chars)
                .ok()
                .and_then(|e| e.to_poly(&|_| Err(String::new())).ok())
                .and_then(|p| p.as_constant())
            {
                Some(q) => self.refuse_underflow(Some(q), s, node.loc, path),
                None => {
                    self.err(node.loc, path, format!("expected {what} (a number), found the text `{}`", shorten(s)))
                        .help = unit_in_value_help(s, path, &self.units);
                    None
                }
            },
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected {what} (a number), found {found}"));
                None
            }
        }
    }

    pub(super) fn expr_of(&mut self, node: &Node, path: &str, what: &str) -> Option<ExprSrc> {
        match &node.value {
            Value::Num { text, .. } if Q::parse_decimal_checked(text) == Err(DecimalError::TooSmall) => {
                self.underflow_error(format!("`{}` is", shorten(text)), node.loc, path);
                None
            }
            Value::Num { text, .. } if self.refuse_literal(text, node.loc, path) => None,
            Value::Num { text, value } => match Q::parse_decimal(text).or_else(|| Q::from_f64_exact(*value)) {
                Some(q) => {
                    let q = self.refuse_underflow(Some(q), text, node.loc, path)?;
                    Some(ExprSrc { expr: expr::Expr::Num(q, None), loc: node.loc })
                }
                None => {
                    self.err(node.loc, path, format!("{what} must be a finite number, found `{text}`")).help =
                        Some("NaN and infinity are not physical values".into());
                    None
                }
            },
            Value::Str(s) => match expr::parse_limited(s, self.limits.max_expression_chars) {
                Ok(e) if e.has_underflowing_number() => {
                    self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                    None
                }
                Err(_) if expr::tiny_literal(s).is_some() => {
                    self.underflow_error(format!("`{}` holds a number", shorten(s)), node.loc, path);
                    None
                }
                Ok(e) => Some(ExprSrc { expr: e, loc: node.loc }),
                Err(e) => {
                    // At the character at fault where the source shows it (the whole value where
                    // it cannot: a value continued over lines, an alias).
                    let loc = yaml::char_loc(self.src, node, e.offset).unwrap_or(node.loc);
                    let max_chars = expr::char_limit(self.limits.max_expression_chars);
                    let too_long = s.chars().count() > max_chars;
                    let help = if too_long && max_chars == expr::MAX_EXPR_CHARS_CEILING {
                        Some(format!(
                            "give part of it a parameter of its own ({} characters is the most an expression may have)",
                            expr::MAX_EXPR_CHARS_CEILING
                        ))
                    } else if too_long {
                        Some("give part of it a parameter of its own, or raise the limit with `--max-expression-chars N` if the expression is genuine".to_string())
                    } else {
                        unit_in_value_help(s, path, &self.units).or_else(|| e.literal.map(expr::literal_help))
                    };
                    // The source line is shown below the message: a long expression once is enough,
                    // and a refused number is named by the message already.
                    let msg = if e.literal.is_some() {
                        format!("in {what}: {}", e.message)
                    } else {
                        format!("cannot read {what} `{}`: {}", shorten(s), e.message)
                    };
                    let d = self.err(loc, path, msg);
                    d.kind = e.kind();
                    d.help = help;
                    None
                }
            },
            v => {
                let found = v.describe();
                self.err(
                    node.loc,
                    path,
                    format!("expected {what} (a number, a parameter name or an expression), found {found}"),
                );
                None
            }
        }
    }

    /// The help for an unknown `name`: the closest declared name, else how to declare it (an
    /// angle with an explicit unit, so that the example means the same in every file).
    /// `dim` is the field's dimension: in a file whose numbers are not SI the example gives the
    /// value a unit (`b_phi: {value: 0.1, unit: N m s/rad}`), since a plain `0.1` there is in the
    /// file's units (1e-10 N m s/rad in a mm-g file).
    pub(super) fn lookup_hint(&self, name: &str, coords_ok: bool, angle: bool, dim: Dim) -> String {
        // `phi_dot`: a coordinate's rate, which no constant field can use (and no parameter may be
        // named so).
        let stem = name.strip_suffix("_ddot").or_else(|| name.strip_suffix("_dot"));
        if let Some(c) = stem.filter(|c| self.coord_index.contains_key(*c)) {
            return format!(
                "`{name}` is a rate of coordinate `{c}`: the spec's fields are constants (the equations bring the rates in)"
            );
        }
        let mut cands: Vec<&str> = self.params.iter().map(|p| p.name.as_str()).collect();
        if coords_ok {
            cands.extend(self.coords.iter().map(|c| c.name.as_str()));
        }
        let declare = if coords_ok {
            "declare it under `parameters` (or as a coordinate)".to_string()
        } else if angle {
            format!("declare it under `parameters`, e.g. `{name}: {{value: 20, unit: deg}}`")
        } else {
            match example_unit(&self.units, dim) {
                Some(u) => {
                    format!("declare it under `parameters` with its unit, e.g. `{name}: {{value: 0.1, unit: {u}}}`")
                }
                None => format!("declare it under `parameters`, e.g. `{name}: 0.1`"),
            }
        };
        // A near name may be another body's quantity (a deleted `I_Wzz` is one letter from the
        // head's `I_Hzz`), so the way to declare it comes with the suggestion (helper-74).
        match suggest(name, cands.iter().copied()) {
            Some(s) => format!("did you mean `{s}`? or, if `{name}` is meant, {declare}"),
            None => declare,
        }
    }

    /// A scalar value of dimension `dim`. `coords` allows prismatic
    /// coordinates (for DH `d`).
    pub(super) fn scalar(&mut self, node: &Node, path: &str, what: &str, dim: Dim, coords: bool) -> Option<Poly> {
        let src = self.expr_of(node, path, what)?;
        let mut failures = Vec::new();
        let poly = {
            let params = &self.param_index;
            let cidx = &self.coord_index;
            let cdecl = &self.coords;
            let resolve = |n: &str| -> Result<Poly, String> {
                if let Some(&i) = params.get(n) {
                    return Ok(Poly::var(Var::param(i)));
                }
                if let Some(&i) = cidx.get(n) {
                    if coords && cdecl[i].kind == JointKind::Prismatic {
                        return Ok(Poly::var(Var::pos(i)));
                    }
                    if coords {
                        return Err(format!(
                            "`{n}` is a revolute coordinate, not a length: it goes in `theta`, or declare it `type: prismatic` for a sliding joint"
                        ));
                    }
                    return Err(format!("coordinate `{n}` cannot appear in {what}"));
                }
                Err(format!("unknown name `{n}`"))
            };
            match src.expr.to_poly(&resolve) {
                Ok(p) => Some(p),
                Err(m) => {
                    failures.push(m);
                    None
                }
            }
        };
        let Some(mut poly) = poly else {
            let e = failures.pop().unwrap_or_else(|| ExprError::input(0, ""));
            let m = &e.message;
            let name = m.strip_prefix("unknown name `").and_then(|r| r.strip_suffix('`')).map(str::to_string);
            if name.is_some() && self.parameters_unreadable {
                return None;
            }
            let hint = name.map(|n| self.lookup_hint(&n, coords, false, dim));
            let d = self.err(src.loc, path, format!("in {what}: {m}"));
            d.help = hint;
            d.kind = e.kind();
            return None;
        };
        // A number the expansion multiplies by a name has no known unit: a non-SI file cannot
        // convert it (in `k*(l + 10)` the 10 would become a multiple of `k`).
        if !self.units.is_si()
            && let Some(n) = src.expr.number_in_product()
        {
            let (l, mass, _) = self.units.names.clone();
            self.err(
                src.loc,
                path,
                format!(
                    "in {what}: the plain number `{n}` is added inside a product or a power, where this file's units ({mass}, {l}) cannot be applied to it: it is not known what it measures"
                ),
            )
            .help = Some(format!(
                "name it as a parameter with its unit, e.g. `c0: {{value: {n}, unit: {l}}}` (or the unit it has), and write `c0` in its place"
            ));
            return None;
        }
        // Plain numbers are in file units of the field's dimension.
        let c0 = poly.coeff(&crate::poly::Mono::one());
        if !c0.is_zero() {
            let f = self.units.factor(dim);
            poly = &(&poly - &Poly::constant(c0.clone())) + &Poly::constant(&c0 * &f);
        }
        // Record each parameter's use: a term `k * p` says `p` has this dimension.
        for (m, _) in poly.terms() {
            if let [(v, 1)] = m.factors() {
                if v.kind() == VarKind::Param {
                    self.params[v.index()].uses.push((UseKind::Scalar(dim), src.loc, path.to_string()));
                }
            } else {
                for (v, _) in m.factors() {
                    if v.kind() == VarKind::Param {
                        let p = &mut self.params[v.index()];
                        if !p.uses.iter().any(|u| u.2 == path) {
                            p.uses.push((UseKind::Nonlinear, src.loc, path.to_string()));
                        }
                    }
                }
                // (A term with a coordinate is the DH `d` check's to refuse.)
                let coordinate = m.factors().iter().any(|(v, _)| v.kind() == VarKind::Pos);
                if !coordinate && m.factors().iter().any(|(v, _)| v.kind() == VarKind::Param) {
                    self.products.push(ProductUse {
                        factors: m.factors().to_vec(),
                        dim,
                        what: what.to_string(),
                        loc: src.loc,
                        path: path.to_string(),
                    });
                }
            }
        }
        Some(poly)
    }

    /// An exact angle; `coords` allows revolute coordinates.
    pub(super) fn angle(&mut self, node: &Node, path: &str, what: &str, coords: bool) -> Option<Angle> {
        self.angle_expr(node, path, what, coords, &|e, resolve, degrees| e.to_angle(resolve, degrees))
    }

    /// An angle that enters linearly, as itself in radians (a spring's rest angle): a parameter
    /// variable (an angle parameter's value is in radians) plus an exact number of radians.
    pub(super) fn angle_value(&mut self, node: &Node, path: &str, what: &str) -> Option<Poly> {
        self.angle_expr(node, path, what, false, &|e, resolve, degrees| e.to_angle_value(resolve, degrees))
    }

    /// Reads an angle expression with `eval` (exact sine and cosine, or the angle's value):
    /// names resolve to revolute coordinates (when `coords`) or constant-angle parameters, whose
    /// use as an angle is recorded.
    pub(super) fn angle_expr<T>(
        &mut self,
        node: &Node,
        path: &str,
        what: &str,
        coords: bool,
        eval: &dyn Fn(&expr::Expr, &AtomResolver, bool) -> Result<T, String>,
    ) -> Option<T> {
        let src = match &node.value {
            Value::Num { .. } | Value::Str(_) => self.expr_of(node, path, what)?,
            v => {
                let found = v.describe();
                self.err(
                    node.loc,
                    path,
                    format!(
                        "expected {what} (an angle such as `90`, `pi/2`, `-90deg` or a parameter name), found {found}"
                    ),
                );
                return None;
            }
        };
        let names = src.expr.names();
        let degrees = self.units.degrees;
        let res = {
            let params = &self.param_index;
            let cidx = &self.coord_index;
            let cdecl = &self.coords;
            let resolve = |n: &str| -> Result<AngleAtom, String> {
                if let Some(&i) = cidx.get(n) {
                    if coords && cdecl[i].kind == JointKind::Revolute {
                        return Ok(AngleAtom::Coord(i));
                    }
                    return Err(format!("coordinate `{n}` cannot appear in {what}"));
                }
                if let Some(&i) = params.get(n) {
                    return Ok(AngleAtom::Const(i));
                }
                Err(format!("unknown name `{n}`"))
            };
            eval(&src.expr, &resolve, degrees)
        };
        match res {
            Ok(a) => {
                for n in names {
                    if let Some(&i) = self.param_index.get(&n) {
                        self.params[i].uses.push((UseKind::Angle, src.loc, path.to_string()));
                    }
                }
                Some(a)
            }
            Err(m) => {
                let name = m.strip_prefix("unknown name `").and_then(|r| r.strip_suffix('`')).map(str::to_string);
                if name.is_some() && self.parameters_unreadable {
                    return None;
                }
                let hint = name.map(|n| self.lookup_hint(&n, coords, true, Dim::NONE));
                self.err(src.loc, path, format!("in {what}: {m}")).help = hint;
                None
            }
        }
    }

    pub(super) fn vec3(&mut self, node: &Node, path: &str, what: &'static str, dim: Dim) -> Option<Vec3> {
        // (`what` may show its own components, `[Ixx, Iyy, Izz]`: not `[x, y, z]` again.)
        let shape = if what.contains('[') { "" } else { " [x, y, z]" };
        let inertia = dim == Dim::INERTIA;
        // Six or nine values are a tensor written flat, whose order is not certain: the rows or
        // the mapping form say which entry is which (a wheel takes principal moments only).
        let tensor_help = || {
            if path.contains("wheel") {
                WHEEL_INERTIA_HELP.to_string()
            } else {
                format!(
                    "for an inertia tensor with products of inertia (a CAD export), write its rows `[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]` or a mapping {TENSOR_MAPPING} (docs/spec.md, Inertia)"
                )
            }
        };
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected {what} as a list of 3 values{shape}, found {found}"));
            return None;
        };
        if items.len() != 3 || (inertia && items.iter().any(|i| matches!(i.value, Value::Seq(_)))) {
            let found = if items.len() == 3 { "a list of rows".to_string() } else { format!("{} values", items.len()) };
            let d = self.err(node.loc, path, format!("expected {what} as a list of 3 values{shape}, found {found}"));
            if inertia && (matches!(items.len(), 3 | 6 | 9) || items.iter().any(|i| matches!(i.value, Value::Seq(_)))) {
                d.help = Some(tensor_help());
            }
            return None;
        }
        let xs: Vec<Option<Poly>> =
            items.iter().enumerate().map(|(i, n)| self.scalar(n, &index(path, i), what, dim, false)).collect();
        let [Some(x), Some(y), Some(z)] = <[Option<Poly>; 3]>::try_from(xs).ok()? else {
            return None;
        };
        let polys = vec![x.clone(), y.clone(), z.clone()];
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Finite { what, polys: polys.clone() },
            loc: node.loc,
            path: path.to_string(),
        }));
        if dim == Dim::LENGTH {
            // A non-zero component under half a millimetre: a length in metres in a mm file (one
            // component, `x_T: 0.02`, had passed silently: helper-74).
            self.checks.push(Check::Plausible {
                what,
                polys,
                min: MIN_LENGTH_M,
                max: 2.0,
                unit: "m",
                hint: "",
                locs: component_locs(node),
                path: path.to_string(),
            });
        }
        Some([x, y, z])
    }

    /// Adds the [`Check::NearPivot`] warning for position `v`.
    pub(super) fn near_pivot(&mut self, what: &'static str, v: &Vec3, loc: Loc, path: &str) {
        self.checks.push(Check::NearPivot { what, polys: v.to_vec(), loc, path: path.to_string() });
    }

    /// An exact unit axis: `x`, `-y`, `+z`, or `[a, b, c]` with rational length.
    pub(super) fn axis(&mut self, node: &Node, path: &str, what: &str) -> Option<[Q; 3]> {
        let help = if path == "gravity.direction" {
            // A named angle goes in `gravity.rotation`; and exact directions are dense: every angle
            // has one arbitrarily close (the rational parametrisation of the circle).
            "write `-z` (down), another signed axis, or a vector with a rational length such as [0, 0.6, -0.8]; or, for any angle, keep `-z` and turn it with `gravity.rotation: [{axis: y, angle: recline}]` (`recline` a parameter: gravity along [-sin(recline), 0, -cos(recline)]); an exact direction also lies as close as you like to any angle a: [2t/(1+t^2), 0, -(1-t^2)/(1+t^2)] for a fraction t near tan(a/2), e.g. t = 1/5 gives [5/13, 0, -12/13] (22.6 degrees from down)"
        } else if path.starts_with("gravity.") {
            "write `x`, `y`, `z` (optionally signed, e.g. `-y`) or a vector with a rational length such as [0, 0.6, 0.8]; for other axes chain rotations about x, y and z by named angles"
        } else {
            "write `x`, `y`, `z` (optionally signed, e.g. `-y`) or a vector with a rational length such as [0, 0.6, 0.8]; for other directions rotate the mount with `mount.rotation` by a named angle"
        };
        match &node.value {
            Value::Str(s) => {
                let t = s.trim();
                let (sign, rest) = match t.strip_prefix('-') {
                    Some(r) => (-1, r),
                    None => (1, t.strip_prefix('+').unwrap_or(t)),
                };
                let i = match rest {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    _ => {
                        self.err(node.loc, path, format!("`{s}` is not an axis for {what}")).help = Some(help.into());
                        return None;
                    }
                };
                let mut u = [Q::ZERO, Q::ZERO, Q::ZERO];
                u[i] = Q::int(sign);
                Some(u)
            }
            Value::Seq(items) if items.len() == 3 => {
                let mut v = Vec::new();
                for (i, n) in items.iter().enumerate() {
                    v.push(self.number(n, &index(path, i), "an axis component")?);
                }
                let n2 = &(&(&v[0] * &v[0]) + &(&v[1] * &v[1])) + &(&v[2] * &v[2]);
                if n2.is_zero() {
                    self.err(node.loc, path, format!("{what} is the zero vector, which has no direction")).help =
                        Some(help.into());
                    return None;
                }
                let Some(len) = rational_sqrt(&n2) else {
                    self.err(
                        node.loc,
                        path,
                        format!(
                            "{what} [{}, {}, {}] has an irrational length (sqrt({})), so its unit vector is not exact",
                            v[0].short_string(),
                            v[1].short_string(),
                            v[2].short_string(),
                            n2.short_string()
                        ),
                    )
                    .help = Some(help.into());
                    return None;
                };
                let inv = len.recip()?;
                Some([&v[0] * &inv, &v[1] * &inv, &v[2] * &inv])
            }
            v => {
                let found = v.describe();
                self.err(node.loc, path, format!("expected {what} (an axis), found {found}")).help = Some(help.into());
                None
            }
        }
    }

    /// A rotation: `[]`, a list of `{axis, angle}` steps (intrinsic, applied
    /// in order), or a 3x3 matrix of exact numbers.
    pub(super) fn rotation(&mut self, node: &Node, path: &str, what: &str) -> Option<Mat3> {
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected {what} as a list of rotations [{{axis: z, angle: 90}}, ...] or a 3x3 matrix, found {found}"));
            return None;
        };
        if items.is_empty() {
            return Some(Mat3::identity());
        }
        if items.iter().all(|n| matches!(n.value, Value::Seq(_))) {
            if items.len() != 3 {
                self.err(node.loc, path, format!("a rotation matrix for {what} needs 3 rows, found {}", items.len()));
                return None;
            }
            let mut rows = Vec::new();
            for (i, r) in items.iter().enumerate() {
                let p = index(path, i);
                let Value::Seq(cells) = &r.value else {
                    return None;
                };
                if cells.len() != 3 {
                    self.err(r.loc, &p, format!("a rotation matrix row needs 3 numbers, found {}", cells.len()));
                    return None;
                }
                let mut row = Vec::new();
                for (j, c) in cells.iter().enumerate() {
                    row.push(Poly::constant(self.number(c, &index(&p, j), "a rotation matrix entry")?));
                }
                rows.push(row);
            }
            let m = Mat3::from_fn(|i, j| rows[i][j].clone());
            if !m.is_rotation() {
                let det = m.det().as_constant().unwrap_or(Q::ZERO);
                let orth = m.transpose().mul(&m) == Mat3::identity();
                let steps = "or write the rotation as steps: [{axis: x, angle: tilt}] with `tilt` under `parameters`";
                let (msg, help) = if orth && det.is_negative() {
                    (
                        format!("the matrix for {what} is a reflection (determinant -1), not a rotation"),
                        format!(
                            "a reflection makes a right-handed frame left-handed: one axis has the wrong sign; negate the entries of the axis whose direction was guessed (negating any one row or column makes the determinant +1), {steps}"
                        ),
                    )
                } else {
                    (
                        format!(
                            "the matrix for {what} is not exactly orthonormal (R^T R must equal I with determinant 1; determinant here is {})",
                            det.to_f64()
                        ),
                        format!("use exact entries (0, 1, -1, 0.6, 0.8, ...) {steps}"),
                    )
                };
                self.err(node.loc, path, msg).help = Some(help);
                return None;
            }
            return Some(m);
        }
        let mut r = Mat3::identity();
        for (i, step) in items.iter().enumerate() {
            let p = index(path, i);
            let m = self.map(step, &p, "a rotation step", &["axis", "angle"])?;
            let (Some(a), Some(t)) =
                (self.required(&m, "axis", "the rotation axis"), self.required(&m, "angle", "the rotation angle"))
            else {
                return None;
            };
            let u = self.axis(a, &m.sub("axis"), "the rotation axis");
            let ang = self.angle(t, &m.sub("angle"), "the rotation angle", false);
            let (Some(u), Some(ang)) = (u, ang) else {
                return None;
            };
            r = r.mul(&Mat3::rot_about(&u, &ang));
        }
        Some(r)
    }
}
