//! Finishing the parameters: their units and dimensions, inferred from where they are used
//! where not declared, and the check that every product of parameters has the dimension its
//! key needs.

use super::*;

impl Cx<'_> {
    pub(super) fn finish_params(&mut self) -> Option<Vec<Param>> {
        let mut out = Vec::new();
        let mut ok = true;
        let decls = std::mem::take(&mut self.params);
        let units_failed = self.units_failed();
        let (inferred, inferred_from) = self.product_dims(&decls);
        // The first few unused parameters are warned about one by one, the rest in one warning
        // (a generated spec with thousands of them would otherwise print thousands).
        const UNUSED_SHOWN: usize = 10;
        let unused: Vec<usize> = decls.iter().enumerate().filter(|(_, p)| p.uses.is_empty()).map(|(i, _)| i).collect();
        let mut unused_rank = vec![0usize; decls.len()];
        for (rank, &i) in unused.iter().enumerate() {
            unused_rank[i] = rank;
        }
        for (index, p) in decls.iter().enumerate() {
            if p.invalid {
                ok = false;
                out.push(Param {
                    name: p.name.clone(),
                    value: 1.0,
                    exact: None,
                    dim: None,
                    angle: false,
                    estimate: false,
                    note: None,
                });
                continue;
            }
            let scalar_dims: Vec<(Dim, Loc, String)> = p
                .uses
                .iter()
                .filter_map(|(u, l, path)| match u {
                    UseKind::Scalar(d) => Some((*d, *l, path.clone())),
                    _ => None,
                })
                .collect();
            let angle_use = p.uses.iter().find(|u| u.0 == UseKind::Angle);
            if let (Some(a), Some(s)) = (angle_use, scalar_dims.first()) {
                self.err(
                    a.1,
                    &a.2,
                    format!(
                        "parameter `{}` is used as an angle here and as a {} at `{}` (line {})",
                        p.name,
                        s.0.name(),
                        s.2,
                        s.1.line
                    ),
                );
                ok = false;
                continue;
            }
            let mut dim: Option<Dim> = None;
            for (d, l, path) in &scalar_dims {
                match dim {
                    None => dim = Some(*d),
                    Some(prev) if prev != *d => {
                        let first = &scalar_dims[0];
                        self.err(
                            *l,
                            path,
                            format!(
                                "parameter `{}` is used as a {} here but as a {} at `{}` (line {})",
                                p.name,
                                d.name(),
                                prev.name(),
                                first.2,
                                first.1.line
                            ),
                        );
                        ok = false;
                    }
                    _ => {}
                }
            }
            let value = p.value.clone().unwrap_or(Q::ZERO);
            let is_angle = angle_use.is_some();
            // Used only in products: the dimension one of them requires, if any.
            if dim.is_none() && p.unit.is_none() && !is_angle {
                dim = inferred[index];
            }
            let (si, exact) = match &p.unit {
                Some((u, text)) => {
                    if is_angle {
                        if !u.angular || u.dim != Dim::NONE {
                            self.err(
                                p.loc,
                                &p.path,
                                format!("parameter `{}` is used as an angle but has unit `{text}`", p.name),
                            )
                            .help = Some("use `deg` or `rad`".into());
                            ok = false;
                        }
                    } else if let Some(d) = dim {
                        if u.dim != d {
                            let (ul, up) = scalar_dims.first().map_or((0, String::new()), |s| (s.1.line, s.2.clone()));
                            self.err(
                                p.loc,
                                &p.path,
                                format!(
                                    "parameter `{}` has unit `{text}` ({}) but is used as a {} at `{up}` (line {ul})",
                                    p.name,
                                    u.dim.name(),
                                    d.name()
                                ),
                            )
                            .help = Some(format!("give it a unit of {} such as `{}`", d.name(), d.readable_unit()));
                            ok = false;
                        }
                    } else {
                        dim = Some(u.dim);
                    }
                    match &u.exact {
                        Some(f) => {
                            let e = &value * f;
                            (e.to_f64(), Some(e))
                        }
                        None => (value.to_f64() * u.scale, None),
                    }
                }
                None if is_angle => {
                    if self.units.degrees {
                        (value.to_f64().to_radians(), None)
                    } else {
                        (value.to_f64(), Some(value.clone()))
                    }
                }
                None => match dim {
                    Some(d) => {
                        let e = &value * &self.units.factor(d);
                        (e.to_f64(), Some(e))
                    }
                    None if self.units.is_si() || value.is_zero() || p.uses.is_empty() => {
                        (value.to_f64(), Some(value.clone()))
                    }
                    // No dimension makes one of its products right (`r^2` as a length): that is
                    // the error, which `check_products` reports as in an SI file; a unit would not
                    // mend it.
                    None if self.no_dimension_fits(index, &inferred) => (value.to_f64(), None),
                    None => {
                        self.err(p.loc, &p.path, format!(
                            "cannot tell the unit of parameter `{}`: it is only used inside products, and this file's numbers are not SI",
                            p.name
                        ))
                        .help = Some(format!("give it an explicit unit, e.g. `{}: {{value: {}, unit: mm}}`", p.name, value));
                        ok = false;
                        (value.to_f64(), None)
                    }
                },
            };
            // A damping or a stiffness declared without a unit in a non-SI file is in the file's
            // units, a factor 1e-9 from the N m units it is usually quoted in: warned about as the
            // same number written inline is.
            if let Some(d) = dim.filter(|d| DAMPING_OR_STIFFNESS.contains(d))
                && p.unit.is_none()
                && !value.is_zero()
                && !self.units.is_si()
                && !units_failed
                && si.is_finite()
            {
                let (l, mass, _) = &self.units.names;
                let unit = d.readable_unit();
                let written = show_number(value.to_f64());
                let what = if d == Dim::ROT_DAMPING || d == Dim::LIN_DAMPING {
                    "a damping coefficient"
                } else {
                    "a spring stiffness"
                };
                let used = scalar_dims
                    .iter()
                    .find(|u| u.0 == d)
                    .map_or(String::new(), |u| format!(" at `{}` (line {})", u.2, u.1.line));
                self.warn(
                    p.loc,
                    &p.path,
                    format!(
                        "parameter `{}` has no unit, so as {what}{used} it is in the file's units ({mass}, {l}, s): {written} here is {si:e} {unit}",
                        p.name
                    ),
                )
                .help = Some(format!(
                    "if you meant {written} {unit}, give it its unit: `{}: {{value: {written}, unit: {unit}}}`",
                    p.name
                ));
            }
            if !si.is_finite() {
                self.err(p.loc, &p.path, format!("parameter `{}` is not finite in SI units", p.name));
                ok = false;
            } else if !value.is_zero() && si.abs() < f64::MIN_POSITIVE {
                self.underflow_error(format!("parameter `{}` is {si:e} in SI units,", p.name), p.loc, &p.path);
                ok = false;
            }
            // With errors present, "never used" is usually their echo (a
            // misspelt key leaves its value unread), so stay quiet then.
            if p.uses.is_empty() && !self.diags.iter().any(|d| d.severity == Severity::Error) {
                let rank = unused_rank[index];
                let more = unused.len() - rank - 1;
                if rank < UNUSED_SHOWN || unused.len() == UNUSED_SHOWN + 1 {
                    self.warn(p.loc, &p.path, format!("parameter `{}` is never used", p.name));
                } else if rank == UNUSED_SHOWN {
                    let last = &decls[unused[unused.len() - 1]];
                    self.warn(
                        p.loc,
                        &p.path,
                        format!(
                            "parameter `{}` is never used, nor {} declared after it (the last `{}` at line {})",
                            p.name,
                            if more == 1 { "is 1 more".to_string() } else { format!("are {more} more") },
                            last.name,
                            last.loc.line
                        ),
                    );
                }
            }
            // Degrees typed into a file whose plain angles are rad (an explicit unit is meant).
            if is_angle && beyond_full_turn(si) && !self.units.degrees && p.unit.is_none() && !units_failed {
                self.warn(
                    p.loc,
                    &p.path,
                    format!("angle `{}` is {} rad, more than a full turn", p.name, show_number(si)),
                )
                .help = Some(format!("in degrees? write `{}: {{value: {}, unit: deg}}`", p.name, value.short_string()));
            }
            out.push(Param {
                name: p.name.clone(),
                value: si,
                exact,
                dim,
                angle: is_angle,
                estimate: p.estimate,
                note: p.note.clone(),
            });
        }
        self.params = decls;
        if ok {
            ok = self.check_products(&out, &inferred_from);
        }
        ok.then_some(out)
    }

    /// Whether parameter `i` is the one factor of unknown dimension in a product that no
    /// dimension of it makes right (`r^2` as a length: `r` would have to be `m^(1/2)`).
    pub(super) fn no_dimension_fits(&self, i: usize, dims: &[Option<Dim>]) -> bool {
        self.products.iter().any(|pr| {
            let (known, unknown) = Self::product_dim(pr, dims);
            matches!(unknown[..], [(Some(j), e)] if j == i && WideDim::of(pr.dim).minus(known).divided(e).is_none())
        })
    }

    /// The dimension of `v` in a product with parameter dimensions `dims`: `Err(Some(i))` for
    /// parameter `i` of unknown dimension, `Err(None)` for a variable without one.
    pub(super) fn var_dim(v: Var, dims: &[Option<Dim>]) -> Result<Dim, Option<usize>> {
        match v.kind() {
            VarKind::Param => dims[v.index()].ok_or(Some(v.index())),
            VarKind::SinConst | VarKind::CosConst | VarKind::Sin | VarKind::Cos => Ok(Dim::NONE),
            VarKind::Pos => Ok(Dim::LENGTH),
            VarKind::Vel | VarKind::Acc => Err(None),
        }
    }

    /// A product's dimension from its known factors, in wide exponents (`r^300` must not wrap an
    /// `i8`), and its factors of unknown dimension with their powers.
    pub(super) fn product_dim(pr: &ProductUse, dims: &[Option<Dim>]) -> (WideDim, Vec<(Option<usize>, i64)>) {
        let mut known = WideDim::default();
        let mut unknown = Vec::new();
        for &(v, e) in &pr.factors {
            match Self::var_dim(v, dims) {
                Ok(d) => known = known.plus(WideDim::of(d).times(e as i64)),
                Err(u) => unknown.push((u, e as i64)),
            }
        }
        (known, unknown)
    }

    /// Each parameter's dimension as the products imply it, and for an inferred one the product
    /// it was inferred from: known from its unit, a linear use or an angle (dimensionless), else
    /// inferred from a product in which it is the one factor of unknown dimension, when the
    /// dimension that makes the product right is a named one (a length, a mass, ...; `m*r^2` in
    /// an inertia makes `r` a length). Repeated until nothing changes.
    pub(super) fn product_dims(&self, decls: &[ParamDecl]) -> (Vec<Option<Dim>>, Vec<Option<usize>>) {
        let mut dims: Vec<Option<Dim>> = decls
            .iter()
            .map(|p| {
                if p.invalid {
                    None
                } else if p.uses.iter().any(|u| u.0 == UseKind::Angle) {
                    Some(Dim::NONE)
                } else if let Some((u, _)) = &p.unit {
                    Some(u.dim)
                } else {
                    p.uses.iter().find_map(|u| match u.0 {
                        UseKind::Scalar(d) => Some(d),
                        _ => None,
                    })
                }
            })
            .collect();
        let mut from = vec![None; decls.len()];
        loop {
            let mut changed = false;
            for (k, pr) in self.products.iter().enumerate() {
                let (known, unknown) = Self::product_dim(pr, &dims);
                let [(Some(i), e)] = unknown[..] else { continue };
                if decls[i].invalid {
                    continue;
                }
                if let Some(d) = WideDim::of(pr.dim).minus(known).divided(e).and_then(WideDim::narrow)
                    && d.is_named()
                {
                    dims[i] = Some(d);
                    from[i] = Some(k);
                    changed = true;
                }
            }
            if !changed {
                return (dims, from);
            }
        }
    }

    /// A product term as a reader reads it: `m*r^2`.
    pub(super) fn term_text(&self, pr: &ProductUse, params: &[Param]) -> String {
        let name = |v: Var| -> String {
            match v.kind() {
                VarKind::Param => params[v.index()].name.clone(),
                VarKind::SinConst => format!("sin({})", params[v.index()].name),
                VarKind::CosConst => format!("cos({})", params[v.index()].name),
                VarKind::Sin => format!("sin({})", self.coords[v.index()].name),
                VarKind::Cos => format!("cos({})", self.coords[v.index()].name),
                _ => self.coords[v.index()].name.clone(),
            }
        };
        let parts: Vec<String> =
            pr.factors.iter().map(|&(v, e)| if e == 1 { name(v) } else { format!("{}^{e}", name(v)) }).collect();
        parts.join("*")
    }

    /// Checks every product term of a scalar field against the field's dimension, with the
    /// parameters' final dimensions (`from`: the product each inferred one came from); false
    /// (with an error per wrong term) when one does not match, or when no dimension of its one
    /// unknown factor could make it right (`r^2` as a length). Terms that disagree only through
    /// one inferred parameter are reported once, naming the product it was inferred from.
    pub(super) fn check_products(&mut self, params: &[Param], from: &[Option<usize>]) -> bool {
        let dims: Vec<Option<Dim>> = params.iter().map(|p| if p.angle { Some(Dim::NONE) } else { p.dim }).collect();
        let mut ok = true;
        let mut reported: Vec<(String, String)> = Vec::new();
        let mut blamed: Vec<usize> = Vec::new();
        for k in 0..self.products.len() {
            let pr = &self.products[k];
            let (got, unknown) = Self::product_dim(pr, &dims);
            let want = WideDim::of(pr.dim);
            let term = self.term_text(pr, params);
            let (loc, path, what) = (pr.loc, pr.path.clone(), pr.what.clone());
            let message = match unknown[..] {
                [] if got == want => continue,
                [] => {
                    // The parameters whose dimension another product gave: blamed once.
                    let inferred: Vec<usize> = pr
                        .factors
                        .iter()
                        .filter(|(v, _)| v.kind() == VarKind::Param)
                        .map(|(v, _)| v.index())
                        .filter(|&i| from[i].is_some_and(|f| f != k))
                        .collect();
                    if !inferred.is_empty() && inferred.iter().all(|i| blamed.contains(i)) {
                        continue;
                    }
                    blamed.extend(&inferred);
                    let units: Vec<String> = pr
                        .factors
                        .iter()
                        .filter(|(v, _)| v.kind() == VarKind::Param && !params[v.index()].angle)
                        .map(|&(v, _)| {
                            let i = v.index();
                            let d = dims[i].unwrap_or(Dim::NONE);
                            match from[i].filter(|&f| f != k).map(|f| &self.products[f]) {
                                Some(src) => format!(
                                    "`{}` is {d}, as `{}` in `{}` (line {}) requires",
                                    params[i].name,
                                    self.term_text(src, params),
                                    src.path,
                                    src.loc.line
                                ),
                                None => format!("`{}` is {d}", params[i].name),
                            }
                        })
                        .collect();
                    (
                        format!(
                            "in {what}: the term `{term}` is in {got}, but this must be {} ({})",
                            with_article(&pr.dim.name()),
                            pr.dim.readable_unit()
                        ),
                        format!(
                            "{}; check the expression (a factor or a power missing?) or the parameters' units",
                            units.join(", ")
                        ),
                    )
                }
                [(Some(i), e)] if WideDim::of(pr.dim).minus(got).divided(e).is_none() => (
                    format!(
                        "in {what}: no dimension of `{}` makes the term `{term}` {} ({})",
                        params[i].name,
                        with_article(&pr.dim.name()),
                        pr.dim.readable_unit()
                    ),
                    "check the expression (a power too many?)".to_string(),
                ),
                _ => continue,
            };
            if reported.contains(&(path.clone(), term.clone())) {
                continue;
            }
            reported.push((path.clone(), term));
            self.err(loc, &path, message.0).help = Some(message.1);
            ok = false;
        }
        ok
    }
}
