//! Reading a body's mass and inertia: principal moments, or a full tensor as symmetric rows
//! or as a mapping of its six entries, and the checks queued on them.

use super::*;

impl Cx<'_> {
    /// A body's inertia about its COM: principal moments `[Ixx, Iyy, Izz]`, or, where `tensor`
    /// allows it (every body but a wheel), the full tensor as rows (symmetric) or as a mapping
    /// of its six entries. Returns the diagonal and the products `[Ixy, Ixz, Iyz]` (zero for
    /// principal moments) and queues their checks.
    pub(super) fn inertia(&mut self, node: &Node, path: &str, tensor: bool) -> Option<([Poly; 3], [Poly; 3])> {
        let rows = matches!(&node.value, Value::Seq(items) if items.iter().any(|i| matches!(i.value, Value::Seq(_))));
        if !tensor && (rows || matches!(node.value, Value::Map(_))) {
            let found = if rows { "a tensor's rows" } else { "a mapping" };
            self.err(
                node.loc,
                path,
                format!("expected the principal moments of inertia [Ixx, Iyy, Izz], found {found}"),
            )
            .help = Some(WHEEL_INERTIA_HELP.to_string());
            return None;
        }
        let (diag, products, locs) = match &node.value {
            Value::Map(_) if tensor => self.tensor_map(node, path)?,
            Value::Seq(_) if tensor && rows => self.tensor_rows(node, path)?,
            _ => {
                let v = self.vec3(node, path, "the principal moments of inertia [Ixx, Iyy, Izz]", Dim::INERTIA)?;
                (v, [Poly::zero(), Poly::zero(), Poly::zero()], component_locs(node))
            }
        };
        if locs.len() == 6 {
            self.checks.push(Check::Physical(Constraint {
                kind: ConstraintKind::Finite {
                    what: "the inertia tensor [xx, yy, zz, xy, xz, yz]",
                    polys: diag.iter().chain(&products).cloned().collect(),
                },
                loc: node.loc,
                path: path.to_string(),
            }));
        }
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Inertia { polys: diag.clone(), products: products.clone() },
            loc: node.loc,
            path: path.to_string(),
        }));
        let (diag_locs, product_locs) = locs.split_at(3);
        if !product_locs.is_empty() && !self.units.is_si() {
            self.checks.push(Check::SmallProducts {
                diag: diag.to_vec(),
                products: products.iter().cloned().zip(product_locs.iter().copied()).collect(),
                path: path.to_string(),
            });
        }
        for (what, polys, locs) in
            [("a moment of inertia", &diag, diag_locs), ("a product of inertia", &products, product_locs)]
        {
            if !locs.is_empty() {
                self.checks.push(Check::Plausible {
                    what,
                    polys: polys.to_vec(),
                    min: 0.0,
                    max: 5.0,
                    unit: "kg m^2",
                    hint: "",
                    locs: locs.to_vec(),
                    path: path.to_string(),
                });
            }
        }
        Some((diag, products))
    }

    /// An inertia tensor as a mapping `{xx, yy, zz, xy, xz, yz}`: the diagonal required, the
    /// products zero when left out. Returns the diagonal, the products and where each of the six
    /// is written.
    pub(super) fn tensor_map(&mut self, node: &Node, path: &str) -> Option<([Poly; 3], [Poly; 3], Vec<Loc>)> {
        let first_new = self.diags.len();
        let m = self.map(node, path, "an inertia tensor", &TENSOR_KEYS)?;
        // An unknown key that names an entry another way (`yx`, its transpose; `Ixy`, `I_zy`, a
        // CAD tool's name) is told the key to write: the nearest-name suggestion had offered
        // `xx` for `yx` (helper-77) and, once `yx` was allowed for its own error, `zy` for `Izy`.
        let mut renamed = false;
        for d in &mut self.diags[first_new..] {
            let Some(name) = d.path.strip_prefix(path).and_then(|r| r.strip_prefix('.')) else { continue };
            if let Some(key) = tensor_key(name) {
                renamed = true;
                let why = if name.len() == 2 && name.chars().all(|c| c.is_ascii_lowercase()) {
                    "the tensor is symmetric and the mapping takes each product once"
                } else {
                    "the mapping's keys are the entries' indices"
                };
                d.help = Some(format!("{why}: write `{key}` (keys {})", list(&TENSOR_KEYS)));
            }
        }
        if renamed {
            return None;
        }
        let mut vals = Vec::new();
        let mut locs = Vec::new();
        for (i, key) in TENSOR_KEYS.iter().enumerate() {
            let entry =
                if i < 3 { self.required(&m, key, "a diagonal entry of the inertia tensor") } else { m.get(key) };
            let what = if i < 3 { "a moment of inertia" } else { "a product of inertia" };
            vals.push(match entry {
                Some(n) => self.scalar(n, &m.sub(key), what, Dim::INERTIA, false),
                None if i >= 3 => Some(Poly::zero()),
                None => None,
            });
            locs.push(entry.map_or(node.loc, |n| n.loc));
        }
        let vals: Vec<Poly> = vals.into_iter().collect::<Option<_>>()?;
        let [xx, yy, zz, xy, xz, yz] = <[Poly; 6]>::try_from(vals).ok()?;
        Some(([xx, yy, zz], [xy, xz, yz], locs))
    }

    /// An inertia tensor as three rows of three, which must be symmetric (each product written
    /// twice, equal). Returns the diagonal, the products and where each of the six is written.
    pub(super) fn tensor_rows(&mut self, node: &Node, path: &str) -> Option<([Poly; 3], [Poly; 3], Vec<Loc>)> {
        let shape = "the inertia tensor as rows [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]";
        let Value::Seq(rows) = &node.value else { return None };
        let cells: Option<Vec<&Node>> = (rows.len() == 3)
            .then(|| {
                rows.iter()
                    .map(|r| match &r.value {
                        Value::Seq(c) if c.len() == 3 => Some(c.iter()),
                        _ => None,
                    })
                    .collect::<Option<Vec<_>>>()
                    .map(|rs| rs.into_iter().flatten().collect())
            })
            .flatten();
        let Some(cells) = cells else {
            let found = rows.iter().map(|r| r.value.describe()).collect::<Vec<_>>().join(", ");
            self.err(node.loc, path, format!("expected {shape}, found [{found}]")).help =
                Some(format!("or write the six entries as a mapping {TENSOR_MAPPING}"));
            return None;
        };
        let at = |i: usize, j: usize| format!("{path}[{i}][{j}]");
        let polys: Vec<Option<Poly>> = (0..9)
            .map(|k| {
                let what = if k % 4 == 0 { "a moment of inertia" } else { "a product of inertia" };
                self.scalar(cells[k], &at(k / 3, k % 3), what, Dim::INERTIA, false)
            })
            .collect();
        let polys: Vec<Poly> = polys.into_iter().collect::<Option<_>>()?;
        let mut symmetric = true;
        for (i, j) in crate::model::PRODUCT_INDICES {
            if polys[3 * i + j] != polys[3 * j + i] {
                symmetric = false;
                let (a, b) = (&cells[3 * i + j], &cells[3 * j + i]);
                let text = |n: &Node| match &n.value {
                    Value::Num { text, .. } => text.clone(),
                    Value::Str(s) => s.clone(),
                    v => v.describe(),
                };
                self.err(
                    b.loc,
                    &at(j, i),
                    format!(
                        "an inertia tensor is symmetric, but row {} column {} is `{}` where row {} column {} is `{}`",
                        j + 1,
                        i + 1,
                        text(b),
                        i + 1,
                        j + 1,
                        text(a)
                    ),
                )
                .help = Some(format!(
                    "write each product twice, equal; or give the six entries as a mapping {TENSOR_MAPPING}"
                ));
            }
        }
        if !symmetric {
            return None;
        }
        // The diagonal (cells 0, 4, 8), then the products `[xy, xz, yz]` (cells 1, 2, 5).
        let locs = [0, 4, 8, 1, 2, 5].iter().map(|&k| cells[k].loc).collect();
        let p = |k: usize| polys[k].clone();
        Some(([p(0), p(4), p(8)], [p(1), p(2), p(5)], locs))
    }

    /// Queues the radius-of-gyration check of a body whose mass and inertia were read: its
    /// diagonal, and its products when it has them (a tensor's largest moment is its largest
    /// eigenvalue, not its largest diagonal entry).
    pub(super) fn gyration(
        &mut self,
        what: &str,
        mass: Option<&Poly>,
        inertia: Option<(&[Poly; 3], Option<&[Poly; 3]>)>,
        node: Option<&Node>,
        path: &str,
    ) {
        if let (Some(m), Some((diag, products)), Some(n)) = (mass, inertia, node) {
            self.checks.push(Check::Gyration {
                what: what.to_string(),
                mass: m.clone(),
                inertia: diag.iter().chain(products.into_iter().flatten()).cloned().collect(),
                loc: n.loc,
                path: path.to_string(),
            });
        }
    }

    pub(super) fn mass(&mut self, node: &Node, path: &str) -> Option<Poly> {
        let p = self.scalar(node, path, "a mass", Dim::MASS, false)?;
        self.checks.push(Check::Physical(Constraint {
            kind: ConstraintKind::Positive { what: "a mass", poly: p.clone(), dim: Dim::MASS },
            loc: node.loc,
            path: path.to_string(),
        }));
        self.checks.push(Check::Plausible {
            what: "a mass",
            polys: vec![p.clone()],
            min: 1e-3,
            max: 50.0,
            unit: "kg",
            hint: "",
            locs: vec![node.loc],
            path: path.to_string(),
        });
        Some(p)
    }
}

/// The key of the inertia tensor's mapping an unknown key `name` means, if it names an entry
/// another way: the transpose of a product (`yx`), or with an `I` before the indices (`Ixy`,
/// `I_zy`, `Izz`).
fn tensor_key(name: &str) -> Option<&'static str> {
    let n = name.strip_prefix("I_").or_else(|| name.strip_prefix(['I', 'i'])).unwrap_or(name).to_ascii_lowercase();
    let mut c: Vec<char> = n.chars().collect();
    if c.len() != 2 || !c.iter().all(|x| matches!(x, 'x' | 'y' | 'z')) {
        return None;
    }
    c.sort_unstable();
    TENSOR_KEYS.into_iter().find(|k| k.chars().eq(c.iter().copied()))
}
