//! Reading the document's top level: `units`, `parameters`, `gravity`, and the
//! coordinates, coefficients (damping, stiffness, rest) and limits of a joint.

use super::*;

impl Cx<'_> {
    pub(super) fn read_root(&mut self, root: &Node) -> Option<Model> {
        const TOP: &[&str] = &[
            "name",
            "description",
            "notes",
            "units",
            "gravity",
            "parameters",
            "head",
            "gyroscopes",
            "coordinates",
            "bodies",
        ];
        let m = self.map(root, "", "a layout", TOP)?;
        let name = match m.get("name") {
            Some(n) => self.string(n, "name", "the layout name").unwrap_or_default(),
            None => std::path::Path::new(self.file)
                .file_stem()
                .map_or("layout".into(), |s| s.to_string_lossy().into_owned()),
        };
        // The name heads every output on one line (a `#` comment, a doc line): no line breaks.
        if let Some(n) = m.get("name")
            && name.chars().any(char::is_control)
        {
            self.err(n.loc, "name", "the layout name has a line break or another control character").help =
                Some("a name is one line; a longer text belongs in `description`".into());
        }
        let description = m.get("description").and_then(|n| self.string(n, "description", "a description"));
        if let Some(n) = m.get("notes")
            && !matches!(n.value, Value::Str(_) | Value::Seq(_) | Value::Map(_))
        {
            let found = n.value.describe();
            self.err(n.loc, "notes", format!("expected free text, found {found}"));
        }
        if let Some(u) = m.get("units") {
            self.read_units(u);
        }
        if let Some(p) = m.get("parameters") {
            self.read_parameters(p);
        }
        let high = m.get("head").is_some() || m.get("gyroscopes").is_some();
        let expert = m.get("coordinates").is_some() || m.get("bodies").is_some();
        let layout = match (high, expert) {
            (true, true) => {
                self.err(root.loc, "", "a layout uses either `head` + `gyroscopes` (the layout form) or `coordinates` + `bodies` (the DH form), not both");
                None
            }
            (false, false) => {
                self.err(
                    root.loc,
                    "",
                    "missing `head` (with optional `gyroscopes`), or `coordinates` + `bodies` for explicit DH chains",
                )
                .help = Some("see docs/spec.md; specs/single_gyro.yaml is a complete example".into());
                None
            }
            (true, false) => self.read_layout(&m),
            (false, true) => self.read_dh_form(&m),
        };
        let gravity = match self.required(&m, "gravity", "gravity, e.g. `{magnitude: g, direction: -z}`") {
            Some(g) => self.read_gravity(g),
            None => None,
        };
        let (coords, frames, bodies, gyros) = layout?;
        let gravity = gravity?;
        let params = self.finish_params()?;
        let constraints = self.run_checks(&params);
        Some(Model {
            name,
            description,
            params,
            coords,
            gravity,
            frames,
            bodies,
            gyroscopes: gyros,
            warnings: Vec::new(),
            constraints,
        })
    }

    pub(super) fn read_units(&mut self, node: &Node) {
        if let Value::Str(s) = &node.value {
            match s.as_str() {
                "SI" | "si" => return,
                "mm-g-s" => {
                    self.units = UnitSystem {
                        length: Q::new(1, 1000).unwrap_or(Q::ONE),
                        mass: Q::new(1, 1000).unwrap_or(Q::ONE),
                        degrees: false,
                        names: ("mm".into(), "g".into(), "rad".into()),
                    };
                    return;
                }
                _ => {
                    self.err(node.loc, "units", format!("unknown unit system `{s}`")).help =
                        Some("write `SI`, `mm-g-s`, or a mapping such as `{length: mm, mass: g, angle: deg}`".into());
                    return;
                }
            }
        }
        let Some(m) = self.map(node, "units", "the unit system", &["length", "mass", "angle", "time"]) else {
            return;
        };
        if let Some(n) = m.get("length")
            && let Some(s) = self.string(n, "units.length", "a length unit")
        {
            match UnitSystem::length_unit(&s) {
                Some(f) => {
                    self.units.length = f;
                    self.units.names.0 = s;
                }
                None => {
                    self.err(n.loc, "units.length", format!("unknown length unit `{s}`")).help =
                        Some("use m, cm or mm".into())
                }
            }
        }
        if let Some(n) = m.get("mass")
            && let Some(s) = self.string(n, "units.mass", "a mass unit")
        {
            match UnitSystem::mass_unit(&s) {
                Some(f) => {
                    self.units.mass = f;
                    self.units.names.1 = s;
                }
                None => {
                    self.err(n.loc, "units.mass", format!("unknown mass unit `{s}`")).help = Some("use kg or g".into())
                }
            }
        }
        if let Some(n) = m.get("angle")
            && let Some(s) = self.string(n, "units.angle", "an angle unit")
        {
            match s.as_str() {
                "rad" => self.units.degrees = false,
                "deg" => self.units.degrees = true,
                _ => {
                    self.err(n.loc, "units.angle", format!("unknown angle unit `{s}`")).help =
                        Some("use rad or deg".into())
                }
            }
            self.units.names.2 = s;
        }
        if let Some(n) = m.get("time")
            && self.string(n, "units.time", "a time unit").as_deref() != Some("s")
        {
            self.err(n.loc, "units.time", "time is always in seconds").help =
                Some("remove `time` or write `time: s`".into());
        }
    }

    /// Declares a parameter whose name was refused, so that its uses are not reported again.
    pub(super) fn declare_invalid_param(&mut self, name: &str, loc: Loc, path: &str) {
        let decl = ParamDecl {
            invalid: true,
            name: name.to_string(),
            loc,
            path: path.to_string(),
            value: Some(Q::ONE),
            unit: None,
            estimate: false,
            note: None,
            uses: Vec::new(),
        };
        self.param_index.insert(decl.name.clone(), self.params.len());
        self.params.push(decl);
    }

    pub(super) fn read_parameters(&mut self, node: &Node) {
        let Value::Map(entries) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, "parameters", format!("expected a mapping of parameter names to values, found {found}"));
            self.parameters_unreadable = true;
            return;
        };
        for (k, v) in entries {
            let path = join("parameters", &k.name);
            // A refused name stays declared (invalid) so that its uses do not cascade into
            // "unknown name" errors (the expressions read `pi` as the constant, never as a name).
            if !is_identifier(&k.name) {
                self.err(k.loc, &path, format!("`{}` is not a valid parameter name", k.name)).help = Some(
                    "names start with an ASCII letter or `_` and contain only ASCII letters, digits and `_`".into(),
                );
                self.declare_invalid_param(&k.name, k.loc, &path);
                continue;
            }
            if let Some((msg, help)) = name_problem(&k.name, "a parameter") {
                self.err(k.loc, &path, msg).help = Some(help);
                self.declare_invalid_param(&k.name, k.loc, &path);
                continue;
            }
            let mut decl = ParamDecl {
                invalid: false,
                name: k.name.clone(),
                loc: k.loc,
                path: path.clone(),
                value: None,
                unit: None,
                estimate: false,
                note: None,
                uses: Vec::new(),
            };
            match &v.value {
                Value::Map(_) => {
                    let Some(m) = self.map(v, &path, "a parameter", &["value", "unit", "estimate", "note"]) else {
                        continue;
                    };
                    if let Some(val) = self.required(&m, "value", "the parameter's value") {
                        decl.value = self.number(val, &m.sub("value"), "a parameter value");
                    }
                    if let Some(u) = m.get("unit")
                        && let Some(s) = self.string(u, &m.sub("unit"), "a unit")
                    {
                        match parse_unit(&s) {
                            Ok(unit) => decl.unit = Some((unit, s)),
                            Err(e) => {
                                self.err(u.loc, &m.sub("unit"), e);
                                // Its value in unknown units: no check may judge it (it would
                                // read the number in the file's units and report a false error).
                                decl.invalid = true;
                            }
                        }
                    }
                    if let Some(e) = m.get("estimate") {
                        decl.estimate = self.bool(e, &m.sub("estimate")).unwrap_or(false);
                    }
                    if let Some(n) = m.get("note") {
                        decl.note = self.string(n, &m.sub("note"), "a note");
                    }
                }
                _ => decl.value = self.number(v, &path, "a parameter value"),
            }
            if decl.value.is_none() {
                decl.invalid = true;
                decl.value = Some(Q::ONE);
            }
            self.param_index.insert(decl.name.clone(), self.params.len());
            self.params.push(decl);
        }
    }

    /// Where coordinate `i` (of [`Cx::coords`]) is named.
    pub(super) fn coord_source(&self, i: usize) -> Source {
        Source { path: self.coords[i].path.clone(), loc: self.coords[i].loc }
    }

    pub(super) fn declare_coord(&mut self, node: &Node, path: &str, kind: JointKind) -> Option<usize> {
        let name = self.name(node, path, "a coordinate")?;
        if let Some(&i) = self.coord_index.get(&name) {
            let first = self.coords[i].path.clone();
            let line = self.coords[i].loc.line;
            self.err(node.loc, path, format!("coordinate `{name}` is already used at `{first}` (line {line})")).help =
                Some("every coordinate needs its own name".into());
            return None;
        }
        if let Some(&i) = self.param_index.get(&name) {
            let line = self.params[i].loc.line;
            self.err(node.loc, path, format!("`{name}` names both a coordinate and a parameter (line {line})"));
            return None;
        }
        // The equations name the coordinate's rates `<name>_dot` and `<name>_ddot`: a parameter
        // of that name would print identically to the rate.
        if let Some((&i, rate)) =
            ["_dot", "_ddot"].iter().find_map(|s| self.param_index.get(&format!("{name}{s}")).map(|i| (i, s)))
        {
            let line = self.params[i].loc.line;
            self.err(
                node.loc,
                path,
                format!("the parameter `{name}{rate}` (line {line}) would print like coordinate `{name}`'s rate"),
            )
            .help = Some(format!("the equations name the rates `{name}_dot` and `{name}_ddot`: rename the parameter"));
        } else if name.ends_with("_dot") || name.ends_with("_ddot") {
            self.err(
                node.loc,
                path,
                format!("coordinate name `{name}` ends in `_dot`/`_ddot`, which is reserved for its derivatives"),
            );
        } else if name.eq_ignore_ascii_case("time") || name == "t" || name.starts_with("tau_") {
            // The CSV files `replay`, `eval` and `size` read and write have a `time` column and a
            // `tau_<coordinate>` column per coordinate, beside one column per coordinate.
            let column = if name.starts_with("tau_") {
                "the torque columns (`tau_<coordinate>`)"
            } else {
                "the time column (`time` in any case, or `t`)"
            };
            self.err(
                node.loc,
                path,
                format!("coordinate name `{name}` clashes with {column} of the CSV files `replay`, `eval` and `size` read and write"),
            )
            .help = Some("those files have a `time` column, one per coordinate and `tau_<coordinate>` ones: rename the coordinate".into());
        }
        // Declared even when refused just above (the file fails anyway), so that its uses do not
        // cascade into "unknown name" errors.
        self.coord_index.insert(name.clone(), self.coords.len());
        self.coords.push(CoordDecl { name, kind, loc: node.loc, path: path.to_string() });
        Some(self.coords.len() - 1)
    }

    pub(super) fn read_gravity(&mut self, node: &Node) -> Option<Vec3> {
        let m = self.map(node, "gravity", "gravity", &["magnitude", "direction", "rotation"])?;
        let mag = self.required(&m, "magnitude", "the gravitational acceleration, e.g. `g`")?;
        let g = self.scalar(mag, "gravity.magnitude", "the gravitational acceleration", Dim::ACCELERATION, false)?;
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::NonNegative { what: "gravity.magnitude", poly: g.clone(), dim: Dim::ACCELERATION },
            loc: mag.loc,
            path: "gravity.magnitude".into(),
        }));
        // Earth's 9.81 m/s^2 within a few per cent (zero, no gravity, is allowed): 0.00981 m/s^2
        // is `g: 9.81` typed into a file whose lengths are mm.
        self.checks.push(Check::Plausible {
            what: "gravity",
            polys: vec![g.clone()],
            min: 9.5,
            max: 10.1,
            unit: "m/s^2",
            hint: "; in a mm file Earth's gravity is `9810` or `{value: 9.81, unit: m/s^2}`; a deliberately reduced gravity (a tilted rig) may ignore this",
            locs: vec![mag.loc],
            path: "gravity.magnitude".into(),
        });
        let dir = match m.get("direction") {
            Some(d) => self.axis(d, "gravity.direction", "the direction of gravity")?,
            None => [Q::ZERO, Q::ZERO, Q::int(-1)],
        };
        let vec = dir.map(|c| g.scale(&c));
        // A rotation of the direction by named angles: a reclined or tilted subject, exactly, with
        // the angle a parameter to sweep.
        match m.get("rotation") {
            Some(r) => Some(self.rotation(r, "gravity.rotation", "the rotation of gravity's direction")?.apply(&vec)),
            None => Some(vec),
        }
    }

    pub(super) fn damping(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let dim = if kind == JointKind::Revolute { Dim::ROT_DAMPING } else { Dim::LIN_DAMPING };
        self.joint_coefficient(m, "damping", "a damping coefficient", dim)
    }

    pub(super) fn stiffness(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let dim = if kind == JointKind::Revolute { Dim::ROT_STIFFNESS } else { Dim::LIN_STIFFNESS };
        self.joint_coefficient(m, "stiffness", "a spring stiffness", dim)
    }

    /// A joint spring's optional rest position (`rest`): an angle for a revolute joint (a
    /// parameter with an angle unit, or an exact number of radians), a length for a prismatic
    /// one. `Some(None)` when the key is absent, `None` when it is unreadable or given without a
    /// `stiffness`.
    pub(super) fn rest(&mut self, m: &MapView, kind: JointKind) -> Option<Option<Poly>> {
        let Some(n) = m.get("rest") else {
            return Some(None);
        };
        let path = m.sub("rest");
        if m.get("stiffness").is_none() {
            self.err(n.loc, &path, "a rest position is given but the joint has no spring (`stiffness`)").help =
                Some("add `stiffness: k` (the spring the rest position belongs to), or remove `rest`".into());
            return None;
        }
        let rest = match kind {
            JointKind::Revolute => self.angle_value(n, &path, "a spring's rest angle")?,
            JointKind::Prismatic => self.scalar(n, &path, "a spring's rest length", Dim::LENGTH, false)?,
        };
        // The number in it (alone or added to names) is in the file's angle unit, rad here.
        let number = rest.coeff(&crate::poly::Mono::one()).to_f64();
        if kind == JointKind::Revolute && beyond_full_turn(number) && !self.units_failed() {
            let shown = if number.abs() < 1e6 { number.to_string() } else { format!("{number:e}") };
            self.warn(n.loc, &path, format!("a rest angle with {shown} rad in it goes beyond a full turn")).help =
                Some("this file's angles are in rad: for degrees set `units: {..., angle: deg}` and name the angle as a parameter (`a_0: {value: 10, unit: deg}`)".into());
        }
        if m.get("stiffness").is_some_and(|k| matches!(&k.value, Value::Num { value, .. } if *value == 0.0)) {
            self.warn(n.loc, &path, "a rest position for a spring of zero stiffness changes nothing").help =
                Some("give the spring its stiffness, or remove `rest`".into());
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Finite { what: "the spring's rest position", polys: vec![rest.clone()] },
            loc: n.loc,
            path,
        }));
        Some(Some(rest))
    }

    /// A joint's optional non-negative coefficient (`damping`, `stiffness`): `Some(None)` when
    /// the key is absent, `None` when it is given but unreadable.
    pub(super) fn joint_coefficient(
        &mut self,
        m: &MapView,
        key: &'static str,
        what: &str,
        dim: Dim,
    ) -> Option<Option<Poly>> {
        let Some(n) = m.get(key) else {
            return Some(None);
        };
        let p = self.scalar(n, &m.sub(key), what, dim, false)?;
        // A plain number is in the file's units, which for a damping or a stiffness in a mm-g file
        // is a factor 1e-9 from the N m units it is usually quoted in; so is a number added to a
        // parameter (`k + 0.01`).
        let c = p.coeff(&crate::poly::Mono::one());
        if c.to_f64() > 0.0 && !self.units.is_si() {
            let si = c.to_f64();
            let file = show_number(self.units.factor(dim).recip().map_or(f64::NAN, |r| (&c * &r).to_f64()));
            let (l, mass, _) = &self.units.names;
            let unit = dim.readable_unit();
            let number = if p.as_constant().is_some() { "a plain number for" } else { "a plain number added in" };
            self.warn(
                n.loc,
                &m.sub(key),
                format!("{number} {what} is in the file's units ({mass}, {l}, s): {file} here is {si:e} {unit}"),
            )
            .help = Some(format!(
                "if you meant {file} {unit}, declare a parameter with its unit, e.g. `{}: {{value: {file}, unit: {unit}}}`",
                if key == "damping" { "b" } else { "k" }
            ));
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::NonNegative { what: key, poly: p.clone(), dim },
            loc: n.loc,
            path: m.sub(key),
        }));
        Some(Some(p))
    }

    pub(super) fn limits(&mut self, m: &MapView, kind: JointKind) -> Option<(f64, f64)> {
        let n = m.get("limits")?;
        let path = m.sub("limits");
        let Value::Seq(items) = &n.value else {
            let found = n.value.describe();
            self.err(n.loc, &path, format!("expected limits as [lower, upper], found {found}"));
            return None;
        };
        if items.len() != 2 {
            self.err(n.loc, &path, format!("expected limits as [lower, upper], found {} values", items.len()));
            return None;
        }
        let lo = self.number(&items[0], &index(&path, 0), "a lower limit")?;
        let hi = self.number(&items[1], &index(&path, 1), "an upper limit")?;
        let f = |q: &Q, cx: &Cx| match kind {
            JointKind::Revolute if cx.units.degrees => q.to_f64().to_radians(),
            JointKind::Revolute => q.to_f64(),
            JointKind::Prismatic => (q * &cx.units.factor(Dim::LENGTH)).to_f64(),
        };
        let written = (lo.to_f64(), hi.to_f64());
        let (lo, hi) = (f(&lo, self), f(&hi, self));
        if kind == JointKind::Revolute
            && (beyond_full_turn(lo) || beyond_full_turn(hi))
            && !self.units.degrees
            && !self.units_failed()
        {
            let (a, b) = (show_number(lo), show_number(hi));
            self.warn(n.loc, &path, format!("limits of [{a}, {b}] rad go beyond a full turn")).help =
                Some("this file's angles are in rad (`mm-g-s` too): for degrees set `units: {..., angle: deg}`".into());
        }
        if lo >= hi {
            let unit = match kind {
                JointKind::Revolute if self.units.degrees => "deg",
                JointKind::Revolute => "rad",
                JointKind::Prismatic => self.units.names.0.as_str(),
            };
            let (a, b) = written;
            self.err(n.loc, &path, format!("the lower limit must be below the upper limit, found [{a}, {b}] {unit}"));
            return None;
        }
        Some((lo, hi))
    }

    /// The coordinate `ci` (of [`Cx::coords`]) of a joint of `kind` and `role`, with the
    /// damping, stiffness, rest position and limits its mapping `m` gives (each error queued).
    pub(super) fn joint_coordinate(&mut self, ci: usize, kind: JointKind, role: CoordRole, m: &MapView) -> Coordinate {
        let damping = self.damping(m, kind);
        let stiffness = self.stiffness(m, kind);
        let rest = self.rest(m, kind);
        let limits = self.limits(m, kind);
        Coordinate {
            name: self.coords[ci].name.clone(),
            kind,
            role,
            damping: damping.flatten(),
            stiffness: stiffness.flatten(),
            rest: rest.flatten(),
            limits,
            nominal_rate: None,
            source: self.coord_source(ci),
        }
    }
}
