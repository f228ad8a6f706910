//! Reading the layout (tree) form: the head, the cages and the gyroscopes placed by
//! position and axes, with the warnings on a gyroscope's geometry.

use super::*;

/// The layout form's result: coordinates, frames, bodies and gyroscopes, in the model's order.
type TreeForm = (Vec<Coordinate>, Vec<Frame>, Vec<Body>, Vec<Gyroscope>);

/// A head degree of freedom whose coordinate is declared: the coordinate's index (of
/// `Cx::coords`), its motion, its joint kind and its mapping.
struct HeadDof<'n> {
    coord: usize,
    motion: HeadMotion,
    kind: JointKind,
    m: MapView<'n>,
}

/// A gyroscope whose coordinates are declared: its name, its mapping, its gimbal's and spin's
/// mappings, and its gimbal and spin coordinates (indices of `Cx::coords`).
struct GyroDecl<'n> {
    name: String,
    m: MapView<'n>,
    gimbal: MapView<'n>,
    spin: MapView<'n>,
    ga: usize,
    sa: usize,
}

impl Cx<'_> {
    /// Reads the layout (tree) form: the head's degrees of freedom and body, then each
    /// gyroscope's cage and wheel on their frames. The coordinates are declared first, the head's
    /// and then each gyroscope's (gimbal, spin), so that expressions can name any of them.
    pub(super) fn read_layout(&mut self, top: &MapView) -> Option<TreeForm> {
        let head_node = self.required(top, "head", "the head: its degrees of freedom, mass, COM and inertia")?;
        let h = self.map(head_node, "head", "the head", &["dofs", "mass", "com", "inertia", "axes"])?;
        // Coordinates first (names must be known before expressions).
        let dofs = self.declare_head_dofs(&h);
        // Gyroscope coordinates.
        let gyro_nodes = self.gyroscope_nodes(top)?;
        let gyro_decls = self.declare_gyroscopes(&gyro_nodes);
        if self.diags.iter().any(|d| d.severity == Severity::Error) && dofs.is_empty() {
            return None;
        }

        // Head body.
        let (mut coords, head_steps) = self.head_coordinates(&dofs);
        let head = self.head_body(head_node, &h);
        let mut frames = vec![Frame { name: "head".into(), parent: None, steps: head_steps }];
        let mut bodies: Vec<Body> = head.into_iter().collect();

        // Gyroscopes.
        let mut gyros = Vec::new();
        for g in gyro_decls {
            self.read_gyroscope(g, &mut coords, &mut frames, &mut bodies, &mut gyros);
        }
        // Coordinates were declared in reading order; the model's order is
        // head DOFs then (gimbal, spin) per gyroscope — the same order.
        if coords.len() != self.coords.len() {
            return None;
        }
        Some((coords, frames, bodies, gyros))
    }

    /// Declares the coordinates of `head.dofs` (at most six, translations first, then rotations
    /// in the order yaw, pitch, roll, none twice) and returns each with its motion and mapping.
    fn declare_head_dofs<'n>(&mut self, h: &MapView<'n>) -> Vec<HeadDof<'n>> {
        let dofs_node =
            self.required(h, "dofs", "the head's degrees of freedom, e.g. [{coordinate: phi, motion: roll}]");
        let mut last_motion: Option<(HeadMotion, String)> = None;
        let mut dofs = Vec::new();
        if let Some(dn) = dofs_node {
            match &dn.value {
                Value::Seq(items) if !items.is_empty() && items.len() <= 6 => {
                    for (i, it) in items.iter().enumerate() {
                        let p = index("head.dofs", i);
                        let Some(m) = self.map(
                            it,
                            &p,
                            "a head degree of freedom",
                            &["coordinate", "motion", "damping", "stiffness", "rest", "limits"],
                        ) else {
                            continue;
                        };
                        let motion = self.required(&m, "motion", "x, y, z, yaw, pitch or roll").and_then(|n| {
                            let s = self.string(n, &m.sub("motion"), "a motion")?;
                            let all = [HeadMotion::X, HeadMotion::Y, HeadMotion::Z, HeadMotion::Yaw, HeadMotion::Pitch, HeadMotion::Roll];
                            match all.iter().find(|h| h.keyword() == s) {
                                Some(h) => Some((*h, n.loc)),
                                None => {
                                    let hint = suggest(&s, all.iter().map(|h| h.keyword()))
                                        .map_or(String::new(), |x| format!("did you mean `{x}`? "));
                                    self.err(n.loc, &m.sub("motion"), format!("unknown head motion `{s}`")).help =
                                        Some(format!("{hint}the motions are x, y, z (neck-pivot translations along N) and yaw, pitch, roll (z-y'-x'' rotations)"));
                                    None
                                }
                            }
                        });
                        let Some((motion, mloc)) = motion else {
                            continue;
                        };
                        if let Some((prev, ppath)) = &last_motion {
                            if motion == *prev {
                                self.err(
                                    mloc,
                                    &m.sub("motion"),
                                    format!("head motion `{}` is listed twice (also at `{ppath}`)", motion.keyword()),
                                );
                                continue;
                            }
                            if motion < *prev && !(motion.is_translation() && prev.is_translation()) {
                                self.err(mloc, &m.sub("motion"), format!("head motion `{}` comes after `{}`", motion.keyword(), prev.keyword())).help =
                                    Some("list translations (x, y, z) first, then rotations in the z-y'-x'' order yaw, pitch, roll".into());
                                continue;
                            }
                        }
                        last_motion = Some((motion, m.sub("motion")));
                        let kind = if motion.is_translation() { JointKind::Prismatic } else { JointKind::Revolute };
                        let Some(cn) = self.required(&m, "coordinate", "the coordinate's name, e.g. `phi`") else {
                            continue;
                        };
                        let Some(ci) = self.declare_coord(cn, &m.sub("coordinate"), kind) else {
                            continue;
                        };
                        dofs.push(HeadDof { coord: ci, motion, kind, m });
                    }
                }
                Value::Seq(items) if items.is_empty() => {
                    self.err(dn.loc, "head.dofs", "the head needs at least one degree of freedom");
                }
                Value::Seq(items) => {
                    self.err(
                        dn.loc,
                        "head.dofs",
                        format!(
                            "the head has at most 6 degrees of freedom (3 translations, 3 rotations), found {}",
                            items.len()
                        ),
                    );
                }
                v => {
                    let found = v.describe();
                    self.err(dn.loc, "head.dofs", format!("expected a list of degrees of freedom, found {found}"));
                }
            }
        }
        dofs
    }

    /// The `gyroscopes` list's entries (none when the key is absent or null); `None` when there
    /// are more than [`Limits::max_gyroscopes`], a limit that stops the reading.
    fn gyroscope_nodes<'n>(&mut self, top: &MapView<'n>) -> Option<Vec<&'n Node>> {
        Some(match top.get("gyroscopes") {
            None => Vec::new(),
            Some(g) => match &g.value {
                Value::Seq(items) => {
                    if items.len() > self.limits.max_gyroscopes {
                        let d = self.err(
                            g.loc,
                            "gyroscopes",
                            format!(
                                "{} gyroscope{} is over the limit of {} (max_gyroscopes)",
                                items.len(),
                                if items.len() == 1 { "" } else { "s" },
                                self.limits.max_gyroscopes
                            ),
                        );
                        d.help = Some("raise it with `--max-gyroscopes N` if the layout is genuine".into());
                        d.kind = Kind::Limit;
                        return None;
                    }
                    items.iter().collect()
                }
                Value::Null => Vec::new(),
                v => {
                    let found = v.describe();
                    self.err(g.loc, "gyroscopes", format!("expected a list of gyroscopes, found {found}"));
                    Vec::new()
                }
            },
        })
    }

    /// Declares each gyroscope's gimbal and spin coordinates, in order, and returns those whose
    /// name, gimbal and spin could be read (the others have their errors queued).
    fn declare_gyroscopes<'n>(&mut self, nodes: &[&'n Node]) -> Vec<GyroDecl<'n>> {
        const GYRO_KEYS: &[&str] = &["name", "mount", "gimbal", "spin", "cage", "wheel"];
        let mut decls = Vec::new();
        let mut gyro_names: HashMap<String, (u32, String)> = HashMap::new();
        for (j, g) in nodes.iter().enumerate() {
            let p = index("gyroscopes", j);
            let Some(m) = self.map(g, &p, "a gyroscope", GYRO_KEYS) else {
                continue;
            };
            let name = match m.get("name") {
                Some(n) => self.name(n, &m.sub("name"), "a gyroscope"),
                None => Some(format!("g{}", j + 1)),
            };
            let Some(name) = name else { continue };
            if let Some((line, first)) = gyro_names.get(&name) {
                let loc = m.get("name").map_or(m.node.loc, |n| n.loc);
                self.err(
                    loc,
                    &m.sub("name"),
                    format!("gyroscope name `{name}` is already used at `{first}` (line {line})"),
                );
                continue;
            }
            gyro_names.insert(name.clone(), (m.node.loc.line, p.clone()));
            let gm = self.required(&m, "gimbal", "the gimbal (precession) joint").and_then(|n| {
                self.map(
                    n,
                    &m.sub("gimbal"),
                    "a gimbal joint",
                    &["coordinate", "axis", "damping", "stiffness", "rest", "limits"],
                )
            });
            let sm = self
                .required(&m, "spin", "the wheel's spin joint")
                .and_then(|n| self.map(n, &m.sub("spin"), "a spin joint", &["coordinate", "axis", "damping", "speed"]));
            let (Some(gm), Some(sm)) = (gm, sm) else {
                continue;
            };
            let ga = self
                .required(&gm, "coordinate", "the precession angle's name, e.g. `alpha`")
                .and_then(|n| self.declare_coord(n, &gm.sub("coordinate"), JointKind::Revolute));
            let sa = self
                .required(&sm, "coordinate", "the spin angle's name, e.g. `gamma`")
                .and_then(|n| self.declare_coord(n, &sm.sub("coordinate"), JointKind::Revolute));
            let (Some(ga), Some(sa)) = (ga, sa) else {
                continue;
            };
            decls.push(GyroDecl { name, m, gimbal: gm, spin: sm, ga, sa });
        }
        decls
    }

    /// The head's coordinates with their damping, stiffness, rest and limits, and the joint
    /// steps of the head's frame, one per degree of freedom.
    fn head_coordinates(&mut self, dofs: &[HeadDof]) -> (Vec<Coordinate>, Vec<Step>) {
        let mut coords = Vec::new();
        let mut head_steps = Vec::new();
        for HeadDof { coord: ci, motion, kind, m } in dofs {
            coords.push(self.joint_coordinate(*ci, *kind, CoordRole::Head(*motion), m));
            let mut axis = [Q::ZERO, Q::ZERO, Q::ZERO];
            axis[motion.axis()] = Q::ONE;
            head_steps.push(Step::Joint { coord: *ci, axis });
        }
        (coords, head_steps)
    }

    /// The head's body (mass, COM, inertia, axes) on frame 0; `None` when one of them could not
    /// be read (its error queued).
    fn head_body(&mut self, head_node: &Node, h: &MapView) -> Option<Body> {
        let mass = self.required(h, "mass", "the head's mass").and_then(|n| self.mass(n, "head.mass"));
        let com = self
            .required(h, "com", "the head's centre of mass [x, y, z] from the neck pivot")
            .and_then(|n| self.vec3(n, "head.com", "the centre of mass", Dim::LENGTH));
        if let (Some(c), Some(n)) = (&com, h.get("com")) {
            self.near_pivot("the head's centre of mass", c, n.loc, "head.com");
        }
        let inertia = self
            .required(h, "inertia", "the head's inertia about its COM")
            .and_then(|n| self.inertia(n, "head.inertia", true));
        self.gyration(
            "the head",
            mass.as_ref(),
            inertia.as_ref().map(|(d, p)| (d, Some(p))),
            h.get("inertia"),
            "head.inertia",
        );
        let axes = match h.get("axes") {
            Some(n) => self.rotation(n, "head.axes", "the head's principal axes"),
            None => Some(Mat3::identity()),
        };
        let (Some(mass), Some(com), Some((inertia, products)), Some(axes)) = (mass, com, inertia, axes) else {
            return None;
        };
        Some(Body {
            name: "head".into(),
            mass,
            inertia,
            products,
            placement: Placement::Tree { frame: 0, com, axes },
            source: key_source(head_node, "head"),
        })
    }

    /// Reads one gyroscope (its mount, gimbal and spin joints, cage and wheel) and appends its
    /// two coordinates, two frames (cage, wheel), two bodies and the gyroscope; appends nothing
    /// when a part could not be read (its error queued).
    fn read_gyroscope(
        &mut self,
        g: GyroDecl,
        coords: &mut Vec<Coordinate>,
        frames: &mut Vec<Frame>,
        bodies: &mut Vec<Body>,
        gyros: &mut Vec<Gyroscope>,
    ) {
        let GyroDecl { name, m, gimbal: gm, spin: sm, ga, sa } = g;
        let mount = self
            .required(&m, "mount", "where the gimbal is mounted on the head")
            .and_then(|n| self.map(n, &m.sub("mount"), "a mount", &["position", "rotation"]));
        let Some(mount) = mount else { return };
        let pos = self
            .required(&mount, "position", "the gimbal pivot [x, y, z] in the head frame")
            .and_then(|n| self.vec3(n, &mount.sub("position"), "the mount position", Dim::LENGTH));
        if let (Some(p), Some(n)) = (&pos, mount.get("position")) {
            self.near_pivot("the mount position", p, n.loc, &mount.sub("position"));
        }
        let rot = match mount.get("rotation") {
            Some(n) => self.rotation(n, &mount.sub("rotation"), "the mount rotation"),
            None => Some(Mat3::identity()),
        };
        let gaxis = self
            .required(&gm, "axis", "the precession axis in the mount frame")
            .and_then(|n| self.axis(n, &gm.sub("axis"), "the gimbal axis"));
        let saxis = self
            .required(&sm, "axis", "the spin axis in the cage frame")
            .and_then(|n| self.axis(n, &sm.sub("axis"), "the spin axis"));
        let gdamp = self.damping(&gm, JointKind::Revolute);
        let gstiff = self.stiffness(&gm, JointKind::Revolute);
        let grest = self.rest(&gm, JointKind::Revolute);
        let sdamp = self.damping(&sm, JointKind::Revolute);
        let glim = self.limits(&gm, JointKind::Revolute);
        let speed = sm.get("speed").and_then(|n| self.speed(n, &sm.sub("speed")));
        let cage = self
            .required(&m, "cage", "the cage (gimbal) body")
            .and_then(|n| self.map(n, &m.sub("cage"), "the cage", &["mass", "com", "inertia", "axes"]));
        let wheel = self
            .required(&m, "wheel", "the wheel (rotor) body")
            .and_then(|n| self.map(n, &m.sub("wheel"), "the wheel", &["mass", "com", "inertia"]));
        let (Some(cage), Some(wheel)) = (cage, wheel) else {
            return;
        };
        let cmass = self.required(&cage, "mass", "the cage mass").and_then(|n| self.mass(n, &cage.sub("mass")));
        let ccom = match cage.get("com") {
            Some(n) => self.vec3(n, &cage.sub("com"), "the cage COM", Dim::LENGTH),
            None => Some(vzero()),
        };
        let cin = self
            .required(&cage, "inertia", "the cage's inertia about its COM")
            .and_then(|n| self.inertia(n, &cage.sub("inertia"), true));
        self.gyration(
            "the cage",
            cmass.as_ref(),
            cin.as_ref().map(|(d, p)| (d, Some(p))),
            cage.get("inertia"),
            &cage.sub("inertia"),
        );
        let caxes = match cage.get("axes") {
            Some(n) => self.rotation(n, &cage.sub("axes"), "the cage's principal axes"),
            None => Some(Mat3::identity()),
        };
        let wmass = self.required(&wheel, "mass", "the wheel mass").and_then(|n| self.mass(n, &wheel.sub("mass")));
        let wcom = match wheel.get("com") {
            Some(n) => self.vec3(n, &wheel.sub("com"), "the wheel COM (on the spin axis)", Dim::LENGTH),
            None => Some(vzero()),
        };
        let win = self
            .required(&wheel, "inertia", "the wheel's principal moments")
            .and_then(|n| self.inertia(n, &wheel.sub("inertia"), false))
            .map(|(diag, _)| diag);
        self.gyration(
            "the wheel",
            wmass.as_ref(),
            win.as_ref().map(|w| (w, None)),
            wheel.get("inertia"),
            &wheel.sub("inertia"),
        );
        let (Some(pos), Some(rot), Some(gaxis), Some(saxis), Some(gdamp), Some(gstiff), Some(grest), Some(sdamp)) =
            (pos, rot, gaxis, saxis, gdamp, gstiff, grest, sdamp)
        else {
            return;
        };
        let (Some(cmass), Some(ccom), Some(cin), Some(caxes), Some(wmass), Some(wcom), Some(win)) =
            (cmass, ccom, cin, caxes, wmass, wcom, win)
        else {
            return;
        };
        self.gyro_geometry_warnings(&sm, &gaxis, &saxis, &win, &wheel);
        let j = gyros.len();
        coords.push(Coordinate {
            name: self.coords[ga].name.clone(),
            kind: JointKind::Revolute,
            role: CoordRole::Gimbal(j),
            damping: gdamp,
            stiffness: gstiff,
            rest: grest,
            limits: glim,
            nominal_rate: None,
            source: self.coord_source(ga),
        });
        coords.push(Coordinate {
            name: self.coords[sa].name.clone(),
            kind: JointKind::Revolute,
            role: CoordRole::Spin(j),
            damping: sdamp,
            stiffness: None,
            rest: None,
            limits: None,
            nominal_rate: speed,
            source: self.coord_source(sa),
        });
        let mut steps = vec![Step::Translate(pos)];
        if rot != Mat3::identity() {
            steps.push(Step::Rotate(rot));
        }
        steps.push(Step::Joint { coord: ga, axis: gaxis });
        frames.push(Frame { name: format!("{name}.cage"), parent: Some(0), steps });
        let cage_frame = frames.len() - 1;
        frames.push(Frame {
            name: format!("{name}.wheel"),
            parent: Some(cage_frame),
            steps: vec![Step::Translate(wcom), Step::Joint { coord: sa, axis: saxis }],
        });
        let wheel_frame = frames.len() - 1;
        bodies.push(Body {
            name: format!("{name}.cage"),
            mass: cmass,
            inertia: cin.0,
            products: cin.1,
            placement: Placement::Tree { frame: cage_frame, com: ccom, axes: caxes },
            source: key_source(cage.node, &cage.path),
        });
        bodies.push(Body {
            name: format!("{name}.wheel"),
            mass: wmass,
            inertia: win,
            products: [Poly::zero(), Poly::zero(), Poly::zero()],
            placement: Placement::Tree { frame: wheel_frame, com: vzero(), axes: Mat3::identity() },
            source: key_source(wheel.node, &wheel.path),
        });
        gyros.push(Gyroscope {
            name,
            gimbal: coords.len() - 2,
            spin: coords.len() - 1,
            cage: bodies.len() - 2,
            wheel: bodies.len() - 1,
        });
    }

    pub(super) fn speed(&mut self, node: &Node, path: &str) -> Option<f64> {
        match &node.value {
            Value::Map(_) => {
                let m = self.map(node, path, "a speed", &["value", "unit"])?;
                let v = self.required(&m, "value", "the speed")?;
                let q = self.number(v, &m.sub("value"), "a speed")?;
                let u = match m.get("unit") {
                    Some(u) => {
                        let s = self.string(u, &m.sub("unit"), "a unit")?;
                        match parse_unit(&s) {
                            Ok(unit) if unit.dim == Dim::RATE => unit,
                            Ok(unit) => {
                                self.err(
                                    u.loc,
                                    &m.sub("unit"),
                                    format!("`{s}` is not a unit of angular speed (it is {})", unit.dim.name()),
                                )
                                .help = Some("use rpm or rad/s".into());
                                return None;
                            }
                            Err(e) => {
                                self.err(u.loc, &m.sub("unit"), e);
                                return None;
                            }
                        }
                    }
                    None => parse_unit("rad/s").ok()?,
                };
                Some(q.to_f64() * u.scale)
            }
            _ => {
                let q = self.number(node, path, "a speed in rad/s")?;
                let v = q.to_f64();
                if v.abs() > MAX_PLAUSIBLE_SPEED && !self.units_failed() {
                    let rpm = v * 30.0 / std::f64::consts::PI;
                    let rpm = match rpm {
                        r if r.abs() < 1e15 => format!(" ({r:.0} rpm)"),
                        r if r.is_finite() => format!(" ({} rpm)", show_number(r)),
                        _ => String::new(),
                    };
                    let shown = show_number(v);
                    self.warn(node.loc, path, format!("a wheel speed of {shown} rad/s{rpm} is implausible")).help =
                        Some(format!("a plain speed is in rad/s; for rpm write `{{value: {shown}, unit: rpm}}`"));
                }
                Some(v)
            }
        }
    }

    pub(super) fn gyro_geometry_warnings(
        &mut self,
        sm: &MapView,
        g: &[Q; 3],
        s: &[Q; 3],
        win: &[Poly; 3],
        wheel: &MapView,
    ) {
        let d = &(&(&g[0] * &s[0]) + &(&g[1] * &s[1])) + &(&g[2] * &s[2]);
        let sloc = sm.get("axis").map_or(sm.node.loc, |n| n.loc);
        if d.abs().is_one() {
            self.err(sloc, &sm.sub("axis"), "the spin axis is parallel to the gimbal axis, so the gyroscope produces no precession torque")
                .help = Some("the spin axis must not be parallel to the gimbal axis; make it perpendicular for the full precession torque (e.g. gimbal `y`, spin `z`; an oblique axis is allowed, with a warning)".into());
            // The wheel's moments are judged about the spin axis: with the wrong axis their
            // warning would only echo this error (the usual `[I_Wxx, I_Wxx, I_Wzz]` about `y`).
            return;
        } else if !d.is_zero() {
            self.warn(sloc, &sm.sub("axis"), "the spin axis is not perpendicular to the gimbal axis; the precession torque is reduced by the sine of the angle between them");
        }
        // The wheel should be symmetric about its spin axis.
        if let Some((i, _)) = crate::geom::axis_index(s) {
            let others: Vec<usize> = (0..3).filter(|&k| k != i).collect();
            if win[others[0]] != win[others[1]] {
                let loc = wheel.get("inertia").map_or(wheel.node.loc, |n| n.loc);
                self.warn(loc, &wheel.sub("inertia"), "the wheel's two moments across the spin axis differ, so the equations depend on the spin angle")
                    .help = Some("a balanced rotor has equal transverse moments; use the same name for both (e.g. [I_Wxx, I_Wxx, I_Wzz])".into());
            }
        } else if !(win[0] == win[1] && win[1] == win[2]) {
            // The moments lie along the cage axes; about an oblique spin axis such a wheel is
            // symmetric only if all three are equal.
            let loc = wheel.get("inertia").map_or(wheel.node.loc, |n| n.loc);
            self.warn(loc, &wheel.sub("inertia"), "the wheel's moments are along the cage axes and the spin axis is oblique to them, so the wheel is not symmetric about its spin axis and the equations depend on the spin angle")
                .help = Some("make the spin axis a cage axis (`x`, `y` or `z`) and tilt the mount with `mount.rotation` instead".into());
        }
    }
}
