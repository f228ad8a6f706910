//! The numeric checks at the spec's values (masses, inertias, lengths, gyration) and the
//! physical constraints they leave on the model for overrides.

use super::*;

impl Cx<'_> {
    /// Runs the numeric checks at the spec's values; returns the physical
    /// constraints for the model (see [`Model::check_values`]).
    pub(super) fn run_checks(&mut self, params: &[Param]) -> Vec<Constraint> {
        let vals: Vec<f64> = params.iter().map(|p| p.value).collect();
        let invalid: Vec<usize> = self.params.iter().enumerate().filter(|(_, p)| p.invalid).map(|(i, _)| i).collect();
        let uses_invalid = |polys: &[&Poly]| {
            polys.iter().any(|p| p.vars().iter().any(|v| v.is_constant() && invalid.contains(&v.index())))
        };
        let checks: Vec<Check> = std::mem::take(&mut self.checks)
            .into_iter()
            .filter(|c| {
                let polys: Vec<&Poly> = match c {
                    Check::Plausible { polys, .. } => polys.iter().collect(),
                    Check::Gyration { mass, inertia, .. } => std::iter::once(mass).chain(inertia).collect(),
                    Check::NearPivot { polys, .. } => polys.iter().collect(),
                    Check::SmallProducts { diag, products, .. } => {
                        diag.iter().chain(products.iter().map(|p| &p.0)).collect()
                    }
                    Check::Physical(c) => c.polys(),
                };
                !uses_invalid(&polys)
            })
            .collect();
        let units_failed = self.units_failed();
        let mut constraints = Vec::new();
        // The parameters implausible values came from: a parameter used in several places (a
        // length as a centre of mass and as a mount position) is warned about once, at its
        // first use.
        let mut warned: Vec<Vec<usize>> = Vec::new();
        for c in checks {
            match c {
                // With the file's units unreadable, every magnitude would be judged in the wrong ones.
                Check::Plausible { .. } if units_failed => {}
                Check::Plausible { what, polys, min, max, unit, hint, locs, path } => {
                    let v: Vec<f64> =
                        polys.iter().map(|p| p.eval(&|v| crate::eval::constant_value(&vals, v))).collect();
                    let too_big = v.iter().enumerate().filter(|(_, x)| x.is_finite() && x.abs() > max);
                    let too_small = v.iter().enumerate().filter(|(_, x)| x.is_finite() && **x != 0.0 && x.abs() < min);
                    // The worst offender: the largest too big, else the smallest too small.
                    let worst = too_big
                        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                        .or_else(|| too_small.min_by(|a, b| a.1.abs().total_cmp(&b.1.abs())));
                    if let Some((k, big)) = worst {
                        let from = self.params_in(&polys[k]);
                        if !from.is_empty() {
                            if warned.contains(&from) {
                                continue;
                            }
                            warned.push(from.clone());
                        }
                        let mut notes = Vec::new();
                        if v.len() == 3 {
                            notes.push(format!("its {} component", ["x", "y", "z"][k]));
                        }
                        if !from.is_empty() {
                            // A few names locate the value; a sum of hundreds would make the line unreadable.
                            const SHOWN: usize = 5;
                            let mut names: Vec<String> = from
                                .iter()
                                .take(SHOWN)
                                .map(|&i| format!("`{}` at line {}", self.params[i].name, self.params[i].loc.line))
                                .collect();
                            match from.len().saturating_sub(SHOWN) {
                                0 => {}
                                1 => names.push("and 1 more parameter".to_string()),
                                more => names.push(format!("and {more} more parameters")),
                            }
                            notes.push(format!("from {}", names.join(", ")));
                        }
                        let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join(", ")) };
                        let (l, m, _) = &self.units.names;
                        let loc = locs.get(k).or(locs.first()).copied().unwrap_or_default();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what} of {} {unit}{notes} is implausible for a head-worn device",
                                show_number(*big)
                            ),
                        )
                        .help = Some(format!(
                            "check the units: this file's lengths are in {l} and masses in {m} (see `units`){hint}"
                        ));
                    }
                }
                Check::NearPivot { .. } if units_failed => {}
                Check::NearPivot { what, polys, loc, path } => {
                    let v: Vec<f64> =
                        polys.iter().map(|p| p.eval(&|v| crate::eval::constant_value(&vals, v))).collect();
                    let r = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    let from: Vec<usize> = polys.iter().flat_map(|p| self.params_in(p)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    if r.is_finite() && r > 0.0 && r < NEAR_PIVOT_M && !echoed {
                        let (l, _, _) = self.units.names.clone();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what} is {r:.3e} m from the neck pivot, less than a millimetre: implausible for a head-worn device"
                            ),
                        )
                        .help = Some(format!(
                            "check the units: this file's lengths are in {l} (see `units`), and a head's centre of mass or a gimbal's mount is centimetres from the pivot (exactly at it, all zeros, is not warned about)"
                        ));
                    }
                }
                Check::SmallProducts { .. } if units_failed => {}
                Check::SmallProducts { diag, products, path } => {
                    let eval = |p: &Poly| p.eval(&|v| crate::eval::constant_value(&vals, v));
                    let trace: f64 = diag.iter().map(|p| eval(p).abs()).sum();
                    let from: Vec<usize> = products.iter().flat_map(|p| self.params_in(&p.0)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    let small = products.iter().map(|(p, loc)| (eval(p), *loc)).find(|(v, _)| {
                        *v != 0.0 && v.is_finite() && trace.is_finite() && v.abs() < SMALL_PRODUCT * trace
                    });
                    if let (Some((v, loc)), false) = (small, echoed) {
                        let (l, mu, _) = self.units.names.clone();
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "a product of inertia of {} kg m^2 is {} of the tensor's trace ({} kg m^2): negligible as it stands, and implausible for a product typed as meant",
                                four_digits(v),
                                four_digits(v.abs() / trace),
                                four_digits(trace)
                            ),
                        )
                        .help = Some(format!(
                            "a value in kg m^2 in this file, whose inertias are in {mu} {l}^2 (see `units`)? give it an explicit `unit: kg m^2`; or write 0 if it is a CAD tool's rounding noise"
                        ));
                    }
                }
                Check::Gyration { .. } if units_failed => {}
                Check::Gyration { what, mass, inertia, loc, path } => {
                    let eval = |p: &Poly| p.eval(&|v| crate::eval::constant_value(&vals, v));
                    let m = eval(&mass);
                    let v: Vec<f64> = inertia.iter().map(eval).collect();
                    let moments = match v[..] {
                        [xx, yy, zz, xy, xz, yz] => {
                            let m = crate::model::inertia_matrix([xx, yy, zz], [xy, xz, yz]);
                            crate::model::symmetric_eigenvalues(m).to_vec()
                        }
                        _ => v,
                    };
                    let i_max = moments.into_iter().fold(0.0, f64::max);
                    // A value the magnitude checks already named is not warned about again.
                    let from: Vec<usize> =
                        std::iter::once(&mass).chain(&inertia).flat_map(|p| self.params_in(p)).collect();
                    let echoed = warned.iter().flatten().any(|i| from.contains(i));
                    if !(m.is_finite() && m > 0.0 && i_max.is_finite() && i_max > 0.0) || echoed {
                        continue;
                    }
                    let r = (i_max / m).sqrt();
                    let (lo, hi) = GYRATION_RANGE_M;
                    if r < lo || r > hi {
                        let (l, mu, _) = &self.units.names;
                        self.warn(
                            loc,
                            &path,
                            format!(
                                "{what}: its radius of gyration sqrt(I/m) is {} m (largest moment {} kg m^2 over a mass of {} kg), implausible for a part of a head-worn device ({lo} to {hi} m)",
                                four_digits(r),
                                four_digits(i_max),
                                four_digits(m)
                            ),
                        )
                        .help = Some(format!(
                            "the mass and the moments are probably in different units: this file's lengths are in {l} and masses in {mu} (see `units`); give either an explicit `unit`{}",
                            if r < lo { "; a part modelled as a point mass can have zero moments" } else { "" }
                        ));
                    }
                }
                Check::Physical(c) => {
                    let line_of = |i: usize| self.params.get(i).map(|p| p.loc.line);
                    if let Some((message, help)) = c.violation_at(&vals, params, &line_of) {
                        self.err(c.loc, &c.path, message).help = help;
                    }
                    constraints.push(c);
                }
            }
        }
        constraints
    }
}

impl Cx<'_> {
    /// The declared parameters a value depends on, by index, in order.
    pub(super) fn params_in(&self, poly: &Poly) -> Vec<usize> {
        poly.param_indices().into_iter().filter(|&i| i < self.params.len()).collect()
    }
}

/// A number to four significant digits, in scientific notation outside [1e-3, 1e4).
fn four_digits(x: f64) -> String {
    if (1e-3..1e4).contains(&x.abs()) {
        let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.3e}")
    }
}
