//! Reading the Denavit-Hartenberg form: the base transform, the DH rows and their bodies.

use super::*;

impl Cx<'_> {
    #[allow(clippy::type_complexity)]
    pub(super) fn read_dh_form(
        &mut self,
        top: &MapView,
    ) -> Option<(Vec<Coordinate>, Vec<Frame>, Vec<Body>, Vec<Gyroscope>)> {
        let cn = self.required(top, "coordinates", "the generalised coordinates")?;
        let Value::Seq(items) = &cn.value else {
            let found = cn.value.describe();
            self.err(cn.loc, "coordinates", format!("expected a list of coordinates, found {found}"));
            return None;
        };
        // (As the layout form's head needs a degree of freedom: with none, there are no
        // equations, and the emitted code had not compiled, `let qd = [];`: helper-72.)
        if items.is_empty() {
            self.err(
                cn.loc,
                "coordinates",
                "a DH layout needs at least one coordinate: without one it has no equations of motion",
            );
        }
        let mut coord_maps = Vec::new();
        for (i, it) in items.iter().enumerate() {
            let p = index("coordinates", i);
            let Some(m) = self.map(it, &p, "a coordinate", &["name", "type", "damping", "stiffness", "rest", "limits"])
            else {
                continue;
            };
            let kind = match m.get("type") {
                None => JointKind::Revolute,
                Some(t) => match self.string(t, &m.sub("type"), "a joint type").as_deref() {
                    Some("revolute") => JointKind::Revolute,
                    Some("prismatic") => JointKind::Prismatic,
                    Some(other) => {
                        self.err(t.loc, &m.sub("type"), format!("unknown joint type `{other}`")).help =
                            Some("use `revolute` or `prismatic`".into());
                        JointKind::Revolute
                    }
                    None => JointKind::Revolute,
                },
            };
            let Some(n) = self.required(&m, "name", "the coordinate's name") else {
                continue;
            };
            let Some(ci) = self.declare_coord(n, &m.sub("name"), kind) else {
                continue;
            };
            coord_maps.push((ci, kind, m));
        }
        let mut coords = Vec::new();
        for (ci, kind, m) in &coord_maps {
            coords.push(self.joint_coordinate(*ci, *kind, CoordRole::Joint, m));
        }
        let bn = self.required(top, "bodies", "the bodies with their DH chains")?;
        let Value::Seq(bitems) = &bn.value else {
            let found = bn.value.describe();
            self.err(bn.loc, "bodies", format!("expected a list of bodies, found {found}"));
            return None;
        };
        let mut bodies = Vec::new();
        let mut names: HashMap<String, String> = HashMap::new();
        let mut moved = vec![false; self.coords.len()];
        let errors_before_bodies = self.error_count();
        for (i, it) in bitems.iter().enumerate() {
            let p = index("bodies", i);
            let Some(m) = self.map(it, &p, "a body", &["name", "mass", "inertia", "base", "dh", "to_body"]) else {
                continue;
            };
            let name = match m.get("name") {
                Some(n) => self.name(n, &m.sub("name"), "a body"),
                None => Some(format!("body{}", i + 1)),
            };
            let Some(name) = name else { continue };
            if let Some(first) = names.get(&name) {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                self.err(loc, &m.sub("name"), format!("body name `{name}` is already used at `{first}`"));
                continue;
            }
            names.insert(name.clone(), p.clone());
            let mass = self.required(&m, "mass", "the body's mass").and_then(|n| self.mass(n, &m.sub("mass")));
            let inertia = self
                .required(&m, "inertia", "the inertia about the COM")
                .and_then(|n| self.inertia(n, &m.sub("inertia"), true));
            self.gyration(
                &format!("body `{name}`"),
                mass.as_ref(),
                inertia.as_ref().map(|(d, p)| (d, Some(p))),
                m.get("inertia"),
                &m.sub("inertia"),
            );
            let base = match m.get("base") {
                None => Some(Transform::identity()),
                Some(n) => self.base(n, &m.sub("base")),
            };
            let to_body = match m.get("to_body") {
                None => Some(Mat3::identity()),
                Some(n) => self.rotation(
                    n,
                    &m.sub("to_body"),
                    "the rotation from the last DH frame to the body's principal axes",
                ),
            };
            let rows = self
                .required(&m, "dh", "the DH rows from the base to the COM")
                .and_then(|n| self.dh_rows(n, &m.sub("dh"), &mut moved));
            if let (Some(mass), Some((inertia, products)), Some(base), Some(to_body), Some(rows)) =
                (mass, inertia, base, to_body, rows)
            {
                bodies.push(Body {
                    name,
                    mass,
                    inertia,
                    products,
                    placement: Placement::Dh(DhChainSpec { base, rows, to_body }),
                    source: key_source(m.node, &p),
                });
            }
        }
        // Only when every body read cleanly: otherwise the coordinate's row is
        // probably the one that failed, and this would repeat that error.
        let bodies_clean = bodies.len() == bitems.len() && self.error_count() == errors_before_bodies;
        for (ci, _, m) in &coord_maps {
            if bodies_clean && !moved[*ci] {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                let nm = self.coords[*ci].name.clone();
                self.err(loc, &m.sub("name"), format!("coordinate `{nm}` does not appear in any body's DH rows"))
                    .help = Some("use it as `theta` (revolute) or in `d` (prismatic) of a row, or remove it".into());
            }
        }
        Some((coords, Vec::new(), bodies, Vec::new()))
    }

    pub(super) fn base(&mut self, node: &Node, path: &str) -> Option<Transform> {
        let m = self.map(node, path, "the chain's base transform", &["rotation", "position"])?;
        let rot = match m.get("rotation") {
            Some(n) => self.rotation(n, &m.sub("rotation"), "the base rotation R_0^N")?,
            None => Mat3::identity(),
        };
        let pos = match m.get("position") {
            Some(n) => self.vec3(n, &m.sub("position"), "the base position", Dim::LENGTH)?,
            None => vzero(),
        };
        Some(Transform { rot, pos })
    }

    pub(super) fn dh_rows(&mut self, node: &Node, path: &str, moved: &mut [bool]) -> Option<Vec<DhRow>> {
        let Value::Seq(items) = &node.value else {
            let found = node.value.describe();
            self.err(node.loc, path, format!("expected a list of DH rows {{theta, d, a, alpha}}, found {found}"));
            return None;
        };
        let mut rows = Vec::new();
        let mut seen: Vec<usize> = Vec::new();
        let mut ok = true;
        for (i, it) in items.iter().enumerate() {
            let p = index(path, i);
            let Some(m) = self.map(it, &p, "a DH row", &["theta", "d", "a", "alpha"]) else {
                ok = false;
                continue;
            };
            let zero = Node { value: Value::Num { text: "0".into(), value: 0.0 }, loc: m.node.loc, key_loc: None };
            let theta = self.angle(m.get("theta").unwrap_or(&zero), &m.sub("theta"), "theta", true);
            let d = self.scalar(m.get("d").unwrap_or(&zero), &m.sub("d"), "d", Dim::LENGTH, true);
            let a = self.scalar(m.get("a").unwrap_or(&zero), &m.sub("a"), "a", Dim::LENGTH, false);
            let alpha = self.angle(m.get("alpha").unwrap_or(&zero), &m.sub("alpha"), "alpha", false);
            let (Some(theta), Some(d), Some(a), Some(alpha)) = (theta, d, a, alpha) else {
                ok = false;
                continue;
            };
            let mut joints = Vec::new();
            for (atom, k) in theta.atoms() {
                if let AngleAtom::Coord(c) = atom {
                    if k.abs() != 1 {
                        self.err(
                            m.get("theta").map_or(m.node.loc, |n| n.loc),
                            &m.sub("theta"),
                            "a joint angle must enter theta as +q or -q",
                        );
                        ok = false;
                    }
                    joints.push((*c, JointKind::Revolute, *k));
                }
            }
            for v in d.vars() {
                if v.kind() == VarKind::Pos {
                    let k = d.coeff(&crate::poly::Mono::var(v, 1));
                    let linear = d.terms().iter().filter(|(mm, _)| mm.exp(v) > 0).count() == 1;
                    if !(k.abs().is_one() && linear) {
                        self.err(
                            m.get("d").map_or(m.node.loc, |n| n.loc),
                            &m.sub("d"),
                            "a prismatic coordinate must enter d as +q or -q plus constants",
                        );
                        ok = false;
                    }
                    joints.push((v.index(), JointKind::Prismatic, k.signum() as i64));
                }
            }
            if joints.len() > 1 {
                self.err(m.node.loc, &p, "a DH row can carry at most one joint variable");
                ok = false;
                continue;
            }
            if let Some((c, _, _)) = joints.first() {
                if seen.contains(c) {
                    let nm = self.coords[*c].name.clone();
                    self.err(m.node.loc, &p, format!("coordinate `{nm}` appears in two rows of the same chain"));
                    ok = false;
                }
                seen.push(*c);
                moved[*c] = true;
            }
            rows.push(DhRow { theta, d, a, alpha, joint: joints.first().copied() });
        }
        ok.then_some(rows)
    }
}
