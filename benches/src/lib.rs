//! Benchmark support for gyrodyn: a generator of scaling layouts.
//!
//! [`layout_yaml`] writes a spec with `n` gyroscopes on a head with 1
//! (roll), 3 (yaw, pitch, roll) or 6 (x, y, z translations + yaw, pitch,
//! roll) degrees of freedom. Gyroscopes cycle through five mount sites
//! (crown, forehead, back, left, right) with the axes of
//! `specs/five_gyro.yaml`, stacked upwards on later laps, and each has its
//! own parameter symbols, so nothing is shared that a real layout would not
//! share.

use std::fmt::Write;

/// Head degrees of freedom of a generated layout.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Head {
    /// Roll only (the thesis's lateral flexion).
    Roll,
    /// Yaw, pitch, roll.
    Rotations,
    /// Translations x, y, z of the neck pivot, then yaw, pitch, roll.
    Full,
}

impl Head {
    /// Number of head degrees of freedom.
    pub fn dof(self) -> usize {
        match self {
            Head::Roll => 1,
            Head::Rotations => 3,
            Head::Full => 6,
        }
    }
}

/// `(name, position [x, y, z] in mm, gimbal axis, spin axis)` of the five sites.
const SITES: [(&str, [f64; 3], &str, &str); 5] = [
    ("crown", [0.0, 0.0, 180.0], "y", "z"),
    ("forehead", [105.0, 0.0, 110.0], "x", "z"),
    ("back", [-110.0, 0.0, 110.0], "x", "-z"),
    ("left", [0.0, 85.0, 100.0], "x", "y"),
    ("right", [0.0, -85.0, 100.0], "x", "-y"),
];

/// A spec (YAML text) with `n` gyroscopes on the given head.
pub fn layout_yaml(head: Head, n: usize) -> String {
    let mut y = String::new();
    let _ = writeln!(y, "name: bench_{}dof_{n}g", head.dof());
    y += "units: {length: mm, mass: g}\ngravity: {magnitude: g, direction: -z}\nparameters:\n";
    y += "  g: {value: 9.81, unit: m/s^2}\n  m_H: 2384.53\n  x_H: 8\n  y_H: 0\n  z_H: 95\n";
    y += "  I_Hxx: {value: 6146383.34, unit: g mm^2}\n  I_Hyy: {value: 9719428.66, unit: g mm^2}\n  I_Hzz: {value: 8123580.47, unit: g mm^2}\n";
    for j in 1..=n {
        let (_, p, _, _) = SITES[(j - 1) % 5];
        let lap = ((j - 1) / 5) as f64;
        let _ = writeln!(y, "  x_{j}: {}\n  y_{j}: {}\n  z_{j}: {}", p[0], p[1], p[2] + 20.0 * lap);
        let _ = writeln!(y, "  m_G{j}: 113.6\n  m_W{j}: 55.47");
        for (n_, v) in [
            ("I_G{j}xx", 142392.58),
            ("I_G{j}yy", 68809.34),
            ("I_G{j}zz", 87013.14),
            ("I_W{j}xx", 19582.42),
            ("I_W{j}zz", 13835.29),
        ] {
            let _ = writeln!(y, "  {}: {{value: {v}, unit: g mm^2}}", n_.replace("{j}", &j.to_string()));
        }
    }
    y += "head:\n  dofs:\n";
    let dofs: &[(&str, &str)] = match head {
        Head::Roll => &[("phi", "roll")],
        Head::Rotations => &[("psi", "yaw"), ("theta", "pitch"), ("phi", "roll")],
        Head::Full => &[("x", "x"), ("y", "y"), ("z", "z"), ("psi", "yaw"), ("theta", "pitch"), ("phi", "roll")],
    };
    for (c, m) in dofs {
        let _ = writeln!(y, "    - {{coordinate: {c}, motion: {m}}}");
    }
    y += "  mass: m_H\n  com: [x_H, y_H, z_H]\n  inertia: [I_Hxx, I_Hyy, I_Hzz]\ngyroscopes:\n";
    for j in 1..=n {
        let (site, _, ga, sa) = SITES[(j - 1) % 5];
        // The wheel's polar moment lies along its spin axis.
        let win = if sa.ends_with('y') {
            format!("[I_W{j}xx, I_W{j}zz, I_W{j}xx]")
        } else {
            format!("[I_W{j}xx, I_W{j}xx, I_W{j}zz]")
        };
        let _ = writeln!(
            y,
            "  - name: {site}{j}\n    mount: {{position: [x_{j}, y_{j}, z_{j}]}}\n    gimbal: {{coordinate: alpha_{j}, axis: {ga}}}\n    spin: {{coordinate: gamma_{j}, axis: {sa}}}\n    cage: {{mass: m_G{j}, inertia: [I_G{j}xx, I_G{j}yy, I_G{j}zz]}}\n    wheel: {{mass: m_W{j}, inertia: {win}}}"
        );
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_layouts_derive() {
        for head in [Head::Roll, Head::Rotations, Head::Full] {
            for n in [1, 2, 6] {
                let y = layout_yaml(head, n);
                let out = gyrodyn_deriver::derive_str(&y, "bench.yaml", &Default::default())
                    .unwrap_or_else(|e| panic!("{e}\n{y}"));
                assert_eq!(out.derivation.model.coords.len(), head.dof() + 2 * n);
                assert!(out.derivation.model.warnings.is_empty(), "{:?}", out.derivation.model.warnings);
            }
        }
    }
}
