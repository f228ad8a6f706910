//! `gyrodyn rig identify` and `gyrodyn rig validate`: synthetic rig
//! recordings with known truth (written in the NDI Aurora + ATI formats,
//! with noise, dropouts, lags and offsets; the torque from the engine's
//! equation plus the rig's translational, displacement and cage terms), and the published thesis
//! recordings (`../shared/thesis-data`; skipped with a message when absent),
//! where leave-one-experiment-out validation must meet the accuracy targets.

mod common;
#[path = "../../replay/tests/support/rig_files.rs"]
#[allow(dead_code)]
mod rig_files;

use rig_files::{ATI_HEADER, AURORA_HEADER, euler_of, frame_with_axis, hms};

use common::*;
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::random::Rng;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::path::Path;

const DROP: &str = "-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20";

/// `gyrodyn rig identify specs/single_gyro.yaml --data DATA --output OUT`.
fn rig_identify(data: &Path, out: &Path) -> std::process::Output {
    gyrodyn(&["rig", "identify", "specs/single_gyro.yaml", "--data", &s(data), "--output", &s(out)])
}

/// `gyrodyn rig validate specs/single_gyro.yaml --data DATA --table TABLE [EXTRA...]`.
fn rig_validate(data: &Path, table: &Path, extra: &[&str]) -> std::process::Output {
    let (data, table) = (s(data), s(table));
    let mut args = vec!["rig", "validate", "specs/single_gyro.yaml", "--data", &data, "--table", &table];
    args.extend_from_slice(extra);
    gyrodyn(&args)
}

fn ramp(t: f64, a: f64, b: f64) -> f64 {
    let x = ((t - a) / (b - a)).clamp(0.0, 1.0);
    x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

/// One synthetic experiment: amplitudes, the cage's roll on its strap (a sway of its own, and a
/// lean that follows the tilt: `lean` times phi plus `one_sided` times |phi|), the sensor clock's
/// lag and offset, sensor2 present or not.
#[derive(Clone, Copy)]
struct Case {
    amp_a: f64,
    amp_b: f64,
    cage: f64,
    lean: f64,
    one_sided: f64,
    lag: f64,
    offset: f64,
    sensor2: bool,
    seed: u64,
}

impl Case {
    /// Head angle: static, three positive sin^4 bumps (set A, 6-16 s), three negative (set B, 16-26 s).
    fn phi(&self, t: f64) -> f64 {
        let bump = |s: f64| (std::f64::consts::PI * s / (10.0 / 3.0)).sin().powi(4);
        if (6.0..16.0).contains(&t) {
            self.amp_a * bump(t - 6.0)
        } else if (16.0..26.0).contains(&t) {
            -self.amp_b * bump(t - 16.0)
        } else {
            0.0
        }
    }

    /// The cage's roll relative to the skull (rad): a sway of its own during the motion, and the
    /// lean that follows the tilt.
    fn roll(&self, t: f64) -> f64 {
        let sway = (std::f64::consts::TAU * 0.45 * t + self.seed as f64).sin();
        let phi = self.phi(t);
        self.cage * sway * ramp(t, 6.5, 8.0) * (1.0 - ramp(t, 24.0, 25.5))
            + self.lean * phi
            + self.one_sided * phi.abs()
    }

    /// The board axis slides along `e` (a translation independent of phi; two frequencies, so
    /// that the displacement and the acceleration it causes are not proportional).
    fn slide(&self, t: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let wave = 0.006 * (tau * 1.1 * t).sin() + 0.006 * (tau * 0.4 * t + 0.5).sin();
        wave * ramp(t, 6.5, 8.0) * (1.0 - ramp(t, 24.0, 25.5))
    }
}

struct Geometry {
    n: Vector3<f64>,
    e: Vector3<f64>,
    c0: Vector3<f64>,
    p1: Vector3<f64>,
    p2: Vector3<f64>,
    r1: Matrix3<f64>,
    r2: Matrix3<f64>,
}

fn geometry() -> Geometry {
    // The board axis points along tracker -y (the pipeline's default sign hint).
    let n = Vector3::new(0.05, -1.0, -0.08).normalize();
    let c0 = Vector3::new(0.3, 0.0, -0.2);
    let radial = (Vector3::new(-1.0, 0.0, 0.1) - n * n.dot(&Vector3::new(-1.0, 0.0, 0.1))).normalize();
    let e = n.cross(&radial);
    Geometry {
        n,
        e,
        c0,
        p1: c0 + radial * 0.2,
        p2: c0 + radial * 0.4 + Vector3::new(0.0, 0.06, 0.0),
        r1: frame_with_axis(&Vector3::new(-0.2, 0.27, -0.93)),
        r2: frame_with_axis(&Vector3::new(0.14, -0.04, 0.97)),
    }
}

/// Sensor1's position at `t`.
fn p1_at(g: &Geometry, c: &Case, t: f64) -> Vector3<f64> {
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(g.n), c.phi(t));
    g.c0 + g.e * c.slide(t) + rot * (g.p1 - g.c0)
}

/// The true parameters (SI) and the rig's coefficients: translational inertia (kg m), the
/// weight's moment per metre of sensor1's level displacement (N), and the cage's lean (N m/rad),
/// which acts at once (`C_R`) and through a first-order lag of time constant `TAU_L` (`C_L`
/// times the lag minus the roll).
const TRUTH: [(&str, f64); 2] = [("z_H", 0.085), ("y_H", 0.003)];
const C_T: f64 = 0.25;
const C_D: f64 = -4.0;
const C_R: f64 = -0.2;
const C_L: f64 = -0.12;
const TAU_L: f64 = 1.0;

/// The first-order lag of the case's cage roll, `TAU_L y' + y = roll`, from rest, by the exact
/// exponential update at 0.1 ms steps, at `times` (linear between steps).
fn roll_lags(c: &Case, times: &[f64]) -> Vec<f64> {
    let h = 1e-4;
    let end = times.iter().fold(0.0f64, |a, &t| a.max(t)) + 2.0 * h;
    let a = (-h / TAU_L).exp();
    let mut y = vec![0.0];
    let mut t = 0.0;
    while t < end {
        // The roll is zero before 6.5 s (the window), so rest at t = 0 is exact.
        let mid = c.roll(t + 0.5 * h);
        let last = *y.last().unwrap();
        y.push(a * last + (1.0 - a) * mid);
        t += h;
    }
    times
        .iter()
        .map(|&t| {
            let k = (t.max(0.0) / h).floor() as usize;
            let f = t.max(0.0) / h - k as f64;
            y[k] * (1.0 - f) + y[k + 1] * f
        })
        .collect()
}

/// The measured torque of a case at tracker times `times`, before the lag, offset and noise: the
/// engine's tau_phi (alpha = 0, nominal spin) with the true parameters plus the translational,
/// displacement and cage terms.
fn true_torques(c: &Case, times: &[f64]) -> Vec<f64> {
    let g = geometry();
    let out = derive_file(&root().join("specs/single_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let mut p = m.param_values();
    for (k, v) in TRUTH {
        p[m.param_index(k).unwrap()] = v;
    }
    let ev = Evaluator::new(m, &out.derivation.tau, &p);
    let rate = m.coords[2].nominal_rate.unwrap();
    let h = 1e-3;
    let radial = (g.p1 - g.c0).normalize();
    let lags = roll_lags(c, times);
    times
        .iter()
        .zip(lags)
        .map(|(&t, lag)| {
            let (f0, fp, fm) = (c.phi(t), c.phi(t + h), c.phi(t - h));
            let st = State {
                q: vec![f0, 0.0, 0.0],
                qd: vec![(fp - fm) / (2.0 * h), 0.0, rate],
                qdd: vec![(fp - 2.0 * f0 + fm) / (h * h), 0.0, 0.0],
            };
            let acc = (p1_at(&g, c, t + h) - p1_at(&g, c, t) * 2.0 + p1_at(&g, c, t - h)) / (h * h);
            let rot = Rotation3::from_axis_angle(&Unit::new_normalize(g.n), f0);
            let tangential = rot * g.n.cross(&radial);
            let disp = (p1_at(&g, c, t) - g.p1).dot(&g.e);
            let roll = c.roll(t);
            ev.eval(&st).unwrap()[0] + C_T * acc.dot(&tangential) + C_D * disp + C_R * roll + C_L * (lag - roll)
        })
        .collect()
}

/// Writes `aurora-<name>-raw-*.csv` and `force-<name>-raw*.csv`; returns the dropped rows in sets A and B.
fn write_case(dir: &Path, name: &str, c: &Case) -> (usize, usize) {
    let g = geometry();
    let mut rng = Rng::new(c.seed);
    let mut noise = |a: f64| rng.uniform(-a, a);
    let parts = [("init", 0.0, 6.0), ("a", 6.0, 16.0), ("b", 16.0, 26.0), ("lag", 26.0, 30.0)];
    let mut k = 0usize;
    let mut drops = (0, 0);
    for (part, t0, t1) in parts {
        let mut text = format!("{AURORA_HEADER}\n");
        while (k as f64) * 0.025 < t1 - 1e-9 {
            let t = k as f64 * 0.025;
            if t >= t0 - 1e-9 {
                let rot = Rotation3::from_axis_angle(&Unit::new_normalize(g.n), c.phi(t));
                let shift = g.e * c.slide(t);
                let (a1, b1, c1) = euler_of(&(rot.matrix() * g.r1));
                let cage = Rotation3::from_axis_angle(&Unit::new_normalize(g.n), c.phi(t) + c.roll(t));
                let (a2, b2, c2) = euler_of(&(cage.matrix() * g.r2));
                let q1 = (g.c0 + shift + rot * (g.p1 - g.c0)) * 1e3;
                let q2 = (g.c0 + shift + rot * (g.p2 - g.c0)) * 1e3;
                let drop1 = part == "a" && k % 150 == 3;
                let drop2 = !c.sensor2 || (part == "b" && k.is_multiple_of(20));
                // The table counts the rows of the sensors the prediction uses.
                let counted = drop1 || (c.sensor2 && drop2);
                if part == "a" && counted {
                    drops.0 += 1;
                }
                if part == "b" && counted {
                    drops.1 += 1;
                }
                let s1 = if drop1 {
                    DROP.to_string()
                } else {
                    format!(
                        "{:.4},{:.4},{:.4},{:.3},{:.3},{:.3}",
                        a1 + noise(0.01),
                        b1 + noise(0.01),
                        c1 + noise(0.01),
                        q1.x + noise(0.05),
                        q1.y + noise(0.05),
                        q1.z + noise(0.05)
                    )
                };
                let s2 = if drop2 {
                    DROP.to_string()
                } else {
                    format!(
                        "{:.4},{:.4},{:.4},{:.3},{:.3},{:.3}",
                        a2 + noise(0.01),
                        b2 + noise(0.01),
                        c2 + noise(0.01),
                        q2.x + noise(0.05),
                        q2.y + noise(0.05),
                        q2.z + noise(0.05)
                    )
                };
                text.push_str(&format!("{},{s1},{s2}\n", hms(t, 3)));
            }
            k += 1;
        }
        std::fs::write(dir.join(format!("aurora-{name}-raw-{part}.csv")), text).unwrap();
    }
    for (part, t0, t1) in [("raw-init", 0.0, 5.0), ("raw", 5.0, 30.5)] {
        let first = (t0 / 0.016f64).round() as usize;
        let times: Vec<f64> = (first..).map(|i| i as f64 * 0.016).take_while(|t| *t < t1 - 1e-9).collect();
        let lagged: Vec<f64> = times.iter().map(|t| t - c.lag).collect();
        let mut text = format!("{ATI_HEADER}\n");
        for (t, truth) in times.iter().zip(true_torques(c, &lagged)) {
            let tau = truth + c.offset + noise(0.004);
            text.push_str(&format!("{},0,0,0,{:.5},0,0\n", hms(*t, 4), -tau));
        }
        std::fs::write(dir.join(format!("force-{name}-{part}.csv")), text).unwrap();
    }
    drops
}

const CASES: [(&str, Case); 3] = [
    (
        "syn-a",
        Case {
            amp_a: 0.2,
            amp_b: 0.15,
            cage: 0.08,
            lean: 0.0,
            one_sided: 0.0,
            lag: 0.23,
            offset: 0.02,
            sensor2: true,
            seed: 1,
        },
    ),
    (
        "syn-b",
        Case {
            amp_a: 0.25,
            amp_b: 0.2,
            cage: 0.06,
            lean: 0.0,
            one_sided: 0.0,
            lag: -0.12,
            offset: -0.05,
            sensor2: true,
            seed: 2,
        },
    ),
    (
        "syn-c",
        Case {
            amp_a: 0.15,
            amp_b: 0.25,
            cage: 0.1,
            lean: 0.0,
            one_sided: 0.0,
            lag: 0.05,
            offset: 0.08,
            sensor2: true,
            seed: 3,
        },
    ),
];

/// `rig validate --series` against the table rows it came from and the case's truth: the
/// measured column is the force file's `-Mx`; the table's numbers follow from the columns by
/// the definitions (recomputed here); each set scores exactly its span shifted by the lag; the
/// prediction's offset makes the static samples' mean error zero; the prediction is the true torque.
fn check_series(path: &Path, table: &[Vec<String>], force: &Path, c: &Case) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time_s,measured_nm,predicted_nm,measured_2hz_nm,predicted_2hz_nm,set,static");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let col = |k: usize| -> Vec<f64> { rows.iter().map(|r| r[k].parse().unwrap()).collect() };
    let (t, m, p, m2, p2) = (col(0), col(1), col(2), col(3), col(4));
    // The raw file's rows, at their times on the series' clock (which starts at the init file's first row).
    let raw = std::fs::read_to_string(force).unwrap();
    for line in raw.lines().skip(1).step_by(97) {
        let f: Vec<&str> = line.split(',').collect();
        let hms: Vec<f64> = f[0].split(':').map(|x| x.parse().unwrap()).collect();
        let tf = hms[0] * 3600.0 + hms[1] * 60.0 + hms[2];
        let i = t.iter().position(|x| (x - tf).abs() < 1e-6).unwrap_or_else(|| panic!("{tf} not in the series"));
        assert!((m[i] + f[4].parse::<f64>().unwrap()).abs() < 1e-12, "row at {tf}");
    }
    let lag: f64 = table[0][5].parse().unwrap();
    let nrmse = |a: &[f64], b: &[f64]| {
        let range = b.iter().cloned().fold(f64::MIN, f64::max) - b.iter().cloned().fold(f64::MAX, f64::min);
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt() / range
    };
    // The sets' spans: their tracker files' first and last rows (40 Hz).
    for (row, (set, lo, hi)) in table.iter().zip([("A", 6.0, 15.975), ("B", 16.0, 25.975)]) {
        let k: Vec<usize> = (0..rows.len()).filter(|&i| rows[i][5] == set).collect();
        let pick = |v: &[f64]| -> Vec<f64> { k.iter().map(|&i| v[i]).collect() };
        let v: Vec<f64> = row[2..5].iter().map(|x| x.parse().unwrap()).collect();
        assert!((nrmse(&pick(&p), &pick(&m)) - v[0]).abs() < 1e-6, "{set} raw {row:?}");
        assert!((nrmse(&pick(&p2), &pick(&m2)) - v[1]).abs() < 1e-6, "{set} 2 Hz {row:?}");
        let max = k.iter().map(|&i| (p[i] - m[i]).abs()).fold(0.0, f64::max);
        assert!((max - v[2]).abs() < 1e-6, "{set} max {row:?}");
        // (The table's lag has 4 decimals: a sample within 1 ms of an end may fall either way.)
        let within = |i: usize, margin: f64| t[i] - lag >= lo + margin && t[i] - lag <= hi - margin;
        assert!(k.iter().all(|&i| within(i, -1e-3)), "set {set} scores a sample outside its span (lag {lag})");
        let inner = (0..t.len()).filter(|&i| within(i, 1e-3)).count();
        assert!(k.len() >= inner && k.len() <= inner + 2, "set {set}: {} samples, {inner} inside its span", k.len());
        let truth = true_torques(c, &pick(&t).iter().map(|x| x - c.lag).collect::<Vec<_>>());
        let truth: Vec<f64> = truth.iter().map(|x| x + c.offset).collect();
        assert!(nrmse(&pick(&p), &truth) < 0.01, "{set}: prediction against the truth {}", nrmse(&pick(&p), &truth));
    }
    let st: Vec<usize> = (0..rows.len()).filter(|&i| rows[i][6] == "1").collect();
    assert!(st.len() > 300, "{} static samples", st.len());
    assert!(st.iter().all(|&i| rows[i][5].is_empty()), "a static sample inside a set");
    let bias = st.iter().map(|&i| m[i] - p[i]).sum::<f64>() / st.len() as f64;
    assert!(bias.abs() < 1e-12, "mean error over the offset window {bias}");
}

fn read_table(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p).unwrap().lines().map(|l| l.split(',').map(str::to_string).collect()).collect()
}

fn yaml_value(y: &str, key: &str) -> f64 {
    let line =
        y.lines().find(|l| l.trim_start().starts_with(&format!("{key}:"))).unwrap_or_else(|| panic!("{key} in {y}"));
    line.split(':').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()
}

#[test]
fn synthetic_rig_recordings_recover_lags_groups_and_torque() {
    let dir = tmpdir("rig-cli", "synthetic");
    let mut drops = Vec::new();
    for (name, c) in &CASES {
        drops.push(write_case(&dir, name, c));
    }
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = stdout(&o);
    let y = std::fs::read_to_string(&fitted).unwrap();
    // The truth, in the regressor form.
    let out = derive_file(&root().join("specs/single_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let mut p = m.param_values();
    for (k, v) in TRUTH {
        p[m.param_index(k).unwrap()] = v;
    }
    let reg = Regressor::new(m, &out.equations);
    let theta = reg.theta_values(&p);
    let truth = |n: &str| theta[reg.column_index(n).unwrap()];
    for (name, tol) in [("a3", 0.01), ("a1", 0.1)] {
        let v = yaml_value(&y, name);
        assert!((v - truth(name)).abs() < tol * truth(name).abs(), "{name}: {v} vs {}\n{report}", truth(name));
    }
    let a4 = yaml_value(&y, "a4");
    assert!((a4 - truth("a4")).abs() < 0.15 * truth("a4").abs(), "a4: {a4} vs {}\n{report}", truth("a4"));
    let ct = yaml_value(&y, "a_tangential");
    assert!((ct - C_T).abs() < 0.05 * C_T, "a_tangential {ct}\n{report}");
    let cd = yaml_value(&y, "d_tangential");
    assert!((cd - C_D).abs() < 0.05 * C_D.abs(), "d_tangential {cd}\n{report}");
    let cr = yaml_value(&y, "cage_roll");
    assert!((cr - C_R).abs() < 0.03 * C_R.abs(), "cage_roll {cr}\n{report}");
    let cl = yaml_value(&y, "cage_roll_lag");
    assert!((cl - C_L).abs() < 0.06 * C_L.abs(), "cage_roll_lag {cl}\n{report}");
    assert!(y.contains(&format!("cage_roll_lag_s: {TAU_L:e}")), "the time constant the truth uses\n{y}");
    let lags = y.lines().find(|l| l.trim_start().starts_with("lags:")).unwrap();
    for (name, c) in &CASES {
        let lag: f64 =
            lags.split(&format!("{name}: ")).nth(1).unwrap().split([',', '}']).next().unwrap().parse().unwrap();
        assert!((lag - c.lag).abs() < 0.005, "{name}: lag {lag} vs {}\n{y}", c.lag);
    }
    assert!(report.contains("scaled condition number"), "{report}");
    assert!(report.contains("not identifiable from these recordings"), "{report}");
    assert!(!report.contains("column selection skipped"), "{report}");

    // A fourth experiment, never fitted, and one without sensor2: predicted with the fitted file.
    let held = tmpdir("rig-cli", "synthetic-held");
    let new = Case {
        amp_a: 0.22,
        amp_b: 0.18,
        cage: 0.07,
        lean: 0.0,
        one_sided: 0.0,
        lag: 0.31,
        offset: -0.03,
        sensor2: true,
        seed: 4,
    };
    // Without sensor2 the cage's lean cannot be predicted: this cage holds still.
    let no_s2 = Case { sensor2: false, seed: 5, cage: 0.0, ..new };
    let d_new = write_case(&held, "fresh", &new);
    let d_no_s2 = write_case(&held, "nos2", &no_s2);
    let table = held.join("table.csv");
    let plots = held.join("plots");
    let series = held.join("series");
    let o = rig_validate(&held, &table, &["--params", &s(&fitted), "--plots", &s(&plots), "--series", &s(&series)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = read_table(&table);
    assert_eq!(rows[0], ["experiment", "set", "nrmse_raw", "nrmse_2hz", "max_error_nm", "lag_s", "dropouts"]);
    assert_eq!(rows.len(), 5, "{rows:?}");
    assert_eq!(rows[1][..2], ["fresh", "A"]);
    assert_eq!(rows[3][..2], ["nos2", "A"]);
    for r in &rows[1..] {
        let v: Vec<f64> = r[2..].iter().map(|x| x.parse().unwrap()).collect();
        assert!(v[1] < 0.01 && v[0] < 0.02, "{r:?}");
        let lag = if r[0] == "fresh" { new.lag } else { no_s2.lag };
        assert!((v[3] - lag).abs() < 0.005, "{r:?}");
    }
    assert_eq!(rows[1][6].parse::<usize>().unwrap(), d_new.0);
    assert_eq!(rows[2][6].parse::<usize>().unwrap(), d_new.1);
    // Without sensor2 only sensor1's dropped rows count (sensor2's are not interpolated, not used).
    assert_eq!((rows[3][6].parse::<usize>().unwrap(), rows[4][6].parse::<usize>().unwrap()), d_no_s2);
    assert!(d_no_s2.0 > 0 && d_no_s2.1 == 0, "{d_no_s2:?}");
    assert!(stdout(&o).contains("no sensor2"), "{}", stdout(&o));
    assert!(std::fs::read_to_string(plots.join("fresh.svg")).unwrap().starts_with("<svg"));
    check_series(&series.join("fresh.csv"), &rows[1..3], &held.join("force-fresh-raw.csv"), &new);

    // The cage's time constant is read from the file: the truth's 1 s predicts the fresh
    // experiment, 3 s does not as well.
    let fresh_2hz = |t: &[Vec<String>]| -> f64 { t[1][3].parse().unwrap() };
    let slow = held.join("slow.yaml");
    let tau_line = format!("cage_roll_lag_s: {TAU_L:e}");
    std::fs::write(&slow, y.replace(&tau_line, "cage_roll_lag_s: 3e0")).unwrap();
    let slow_table = held.join("slow.csv");
    let o = rig_validate(&held, &slow_table, &["--params", &s(&slow)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (at_1s, at_3s) = (fresh_2hz(&rows), fresh_2hz(&read_table(&slow_table)));
    assert!(at_3s > 1.5 * at_1s, "set A of the fresh experiment: {at_1s} with 1 s, {at_3s} with 3 s");
    // A file written before cage_roll_lag (neither key) predicts as one with the term at 0.
    let without: Vec<&str> = y.lines().filter(|l| !l.trim_start().starts_with("cage_roll_lag")).collect();
    let zeroed: Vec<String> = y
        .lines()
        .map(|l| match l.trim_start().strip_prefix("cage_roll_lag:") {
            Some(_) => l.split(':').next().unwrap().to_string() + ": 0",
            None => l.to_string(),
        })
        .collect();
    let mut tables = Vec::new();
    for (name, lines) in [("old", without.join("\n")), ("zeroed", zeroed.join("\n"))] {
        let (file, table) = (held.join(format!("{name}.yaml")), held.join(format!("{name}.csv")));
        std::fs::write(&file, lines + "\n").unwrap();
        let o = rig_validate(&held, &table, &["--params", &s(&file)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        tables.push(read_table(&table));
    }
    assert_eq!(tables[0], tables[1], "a file without the cage_roll_lag keys");
    assert_ne!(tables[0], rows, "the term is used when the file has it");

    // The recording without sensor2, exported without its columns at all: the same rows.
    let cut = tmpdir("rig-cli", "synthetic-no-s2-columns");
    write_case(&cut, "nos2", &no_s2);
    for part in ["init", "a", "b", "lag"] {
        cut_sensor2_columns(&cut.join(format!("aurora-nos2-raw-{part}.csv")));
    }
    let cut_table = cut.join("table.csv");
    let o = rig_validate(&cut, &cut_table, &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_table(&cut_table)[1..], rows[3..], "sensor2's columns absent or all dropped");

    // One experiment of each kind is too few to cross-validate either fit's column selection
    // (each kind is fitted on its own): the report says so for both.
    let o = rig_identify(&held, &held.join("two.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    let report = stdout(&o);
    assert!(report.contains("column selection skipped: 1 experiment(s), it needs at least 3"), "{report}");
    assert!(report.contains("column selection skipped (1 experiment(s), it needs 3)"), "{report}");
    assert!(report.contains("on the 1 recording(s) without sensor2 alone (nos2)"), "{report}");

    // Leave one out over the three fitted experiments (no --params).
    let loo = dir.join("loo.csv");
    let o = rig_validate(&dir, &loo, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = read_table(&loo);
    assert_eq!(rows.len(), 7);
    for (i, r) in rows[1..].iter().enumerate() {
        let v: Vec<f64> = r[2..].iter().map(|x| x.parse().unwrap()).collect();
        assert!(v[1] < 0.015 && v[0] < 0.02, "{r:?}");
        assert_eq!(r[6].parse::<usize>().unwrap(), if i % 2 == 0 { drops[i / 2].0 } else { drops[i / 2].1 });
    }
}

/// Recordings without sensor2 whose cage leans with the tilt, further one way than the other (as
/// on the thesis's rig, whose cage follows the skull's tilt almost one to one to one side in
/// exp1), beside recordings with sensor2 whose cage does not lean (only sways): the no-sensor2
/// fit is made on the former alone and its stand-ins recover the lean's shares, the file lists
/// them only for recordings without sensor2, and a fresh recording is predicted with them (and
/// not without).
#[test]
fn synthetic_rig_recordings_without_sensor2_fit_the_cage_stand_ins() {
    let dir = tmpdir("rig-cli", "synthetic-stand-ins");
    // Distinct shares, so that a swap of two columns cannot pass.
    let (lean, one_sided) = (0.5, 0.2);
    let base =
        Case { amp_a: 0.2, amp_b: 0.15, cage: 0.0, lean, one_sided, lag: 0.1, offset: 0.02, sensor2: false, seed: 11 };
    let cases = [
        base,
        Case { amp_a: 0.25, amp_b: 0.2, lag: -0.12, offset: -0.05, seed: 12, ..base },
        Case { amp_a: 0.15, amp_b: 0.25, lag: 0.05, offset: 0.08, seed: 13, ..base },
    ];
    for (i, c) in cases.iter().enumerate() {
        write_case(&dir, &format!("lean-{i}"), c);
    }
    for (name, c) in &CASES {
        write_case(&dir, name, c);
    }
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("on the 3 recording(s) without sensor2 alone (lean-0, lean-1, lean-2)"),
        "{}",
        stdout(&o)
    );
    let y = std::fs::read_to_string(&fitted).unwrap();
    assert!(y.contains("without_sensor2_fitted_on: [lean-0, lean-1, lean-2]"), "{y}");
    // The recordings with sensor2 keep their own fit: the cage's terms, no stand-ins.
    let cr = yaml_value(&y, "cage_roll");
    assert!((cr - C_R).abs() < 0.03 * C_R.abs(), "cage_roll {cr}\n{y}");
    let (with_s2, rest) = y.split_once("without_sensor2:").unwrap_or_else(|| panic!("{y}"));
    let without = rest.split("  pipeline:").next().unwrap();
    assert!(!with_s2.contains("tilt_"), "the stand-ins are listed only for recordings without sensor2\n{y}");
    assert!(!without.contains("cage_roll"), "the cage's own terms need sensor2\n{y}");
    // The truth's torque has C_R roll + C_L (lag - roll), roll = lean phi + one_sided |phi|; the
    // share C_R lean phi goes into the gravity column `sin(phi)`, which leaves C_R lean (phi -
    // sin(phi)) to the others (found: 5.1, 4.1 and 2.0 % off).
    for (name, truth) in [("tilt_lag", C_L * lean), ("tilt_abs", C_R * one_sided), ("tilt_abs_lag", C_L * one_sided)] {
        let v = yaml_value(without, name);
        assert!((v - truth).abs() < 0.08 * truth.abs(), "{name}: {v} vs {truth}\n{y}");
    }
    // A fresh recording, predicted with the file, and with the stand-ins zeroed.
    let held = tmpdir("rig-cli", "synthetic-stand-ins-held");
    write_case(&held, "fresh", &Case { amp_a: 0.22, amp_b: 0.18, lag: 0.31, offset: -0.03, seed: 14, ..base });
    let zeroed: String = y
        .lines()
        .map(|l| match l.trim_start().starts_with("tilt_") {
            true => l.split(':').next().unwrap().to_string() + ": 0\n",
            false => l.to_string() + "\n",
        })
        .collect();
    let zeroed_file = held.join("zeroed.yaml");
    std::fs::write(&zeroed_file, zeroed).unwrap();
    let mut worst = Vec::new();
    for (name, file) in [("fitted", &fitted), ("zeroed", &zeroed_file)] {
        let table = held.join(format!("{name}.csv"));
        let o = rig_validate(&held, &table, &["--params", &s(file)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stdout(&o).contains("no sensor2"), "{}", stdout(&o));
        let rows = read_table(&table);
        worst.push(rows[1..].iter().map(|r| r[3].parse::<f64>().unwrap()).fold(0.0, f64::max));
    }
    assert!(worst[0] < 0.003, "the fresh recording with the stand-ins: {worst:?}");
    assert!(worst[1] > 3.0 * worst[0], "the stand-ins are what predicts the lean: {worst:?}");
    // The without_sensor2 section is self-contained: a column its groups do not list keeps the
    // spec's value, whatever the top-level groups say (which the recordings with sensor2 use).
    // With b_phi taken out of the section, changing the top-level b_phi changes nothing.
    assert!(without.contains("      b_phi:") && with_s2.contains("\n  b_phi:"), "{y}");
    let unlisted: String = y.lines().filter(|l| !l.starts_with("      b_phi:")).map(|l| l.to_string() + "\n").collect();
    let changed: String = unlisted
        .lines()
        .map(|l| if l.starts_with("  b_phi:") { "  b_phi: 0.5\n".to_string() } else { l.to_string() + "\n" })
        .collect();
    assert_ne!(changed, unlisted);
    let mut tables = Vec::new();
    for (name, text) in [("unlisted", unlisted), ("changed", changed)] {
        let (file, table) = (held.join(format!("{name}.yaml")), held.join(format!("{name}.csv")));
        std::fs::write(&file, text).unwrap();
        let o = rig_validate(&held, &table, &["--params", &s(&file)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        tables.push(read_table(&table));
    }
    assert_eq!(tables[0], tables[1], "the top-level b_phi changed the prediction without sensor2");

    // One recording with sensor2 beside two without: each kind is fitted on its own (the one
    // with sensor2 alone), in-sample and in every fold of leave one out. (A directory of three
    // or more with exactly one recording with sensor2 had been refused, its jackknife unable to
    // fit the cage's terms without it, and its leave-one-out folds had held every group.)
    let one = tmpdir("rig-cli", "synthetic-one-with-sensor2");
    write_case(&one, "syn-a", &CASES[0].1);
    for (i, c) in cases[..2].iter().enumerate() {
        write_case(&one, &format!("lean-{i}"), c);
    }
    let o = rig_identify(&one, &one.join("fitted.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    let report = stdout(&o);
    assert!(report.contains("fitted on the 1 recording(s) with sensor2 alone"), "{report}");
    assert!(report.contains("on the 2 recording(s) without sensor2 alone (lean-0, lean-1)"), "{report}");
    let table = one.join("loo.csv");
    let o = rig_validate(&one, &table, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = read_table(&table);
    assert_eq!(rows.len(), 7, "{rows:?}");
    // Every fold fits the groups: a1 is fitted, not held at the spec's value.
    let text = stdout(&o);
    let labels: Vec<&str> = text.lines().filter(|l| l.contains("[fitted: ")).collect();
    assert_eq!(labels.len(), 3, "{text}");
    assert!(labels.iter().all(|l| l.contains("[fitted: a1+")), "{text}");
    assert!(labels.iter().filter(|l| l.contains("tilt_lag")).count() == 2, "the two without sensor2: {text}");
}

#[test]
fn rig_errors_name_the_file() {
    let dir = tmpdir("rig-cli", "errors");
    let o = rig_validate(&dir, &dir.join("t.csv"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no experiments in"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    // An incomplete experiment is left out with a warning naming what it lacks; with nothing
    // complete left, that is an error.
    write_case(&dir, "one", &CASES[0].1);
    std::fs::remove_file(dir.join("force-one-raw.csv")).unwrap();
    let o = rig_identify(&dir, &dir.join("f.yaml"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("experiment `one` in") && err.contains("is incomplete and left out: force-one-raw.csv missing"),
        "{err}"
    );
    assert!(err.contains("error: no complete experiment in"), "{err}");
    write_case(&dir, "two", &CASES[1].1);
    let o = rig_identify(&dir, &dir.join("f.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("is incomplete and left out"), "{}", stderr(&o));
    for f in EXPERIMENT_FILES {
        let _ = std::fs::remove_file(dir.join(f.replace("{}", "two")));
    }
    let _ = std::fs::remove_file(dir.join("f.yaml"));
    write_case(&dir, "one", &CASES[0].1);
    edit_rows(&dir.join("aurora-one-raw-a.csv"), |i, c| {
        if i == 4 {
            c[4] = "1.2.3".into();
        }
    });
    let o = rig_identify(&dir, &dir.join("f.yaml"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("aurora-one-raw-a.csv:6: error: column `s1Tx`: `1.2.3` is not a number"), "{err}");
    // The same line in a Windows (CRLF) export.
    let a = dir.join("aurora-one-raw-a.csv");
    std::fs::write(&a, std::fs::read_to_string(&a).unwrap().replace('\n', "\r\n")).unwrap();
    let err = stderr(&rig_identify(&dir, &dir.join("f.yaml")));
    assert!(err.contains("aurora-one-raw-a.csv:6: error: column `s1Tx`"), "{err}");
    assert!(!dir.join("f.yaml").exists());
    // A last row cut short (a recording stopped mid-write) is left out with a warning naming
    // its line; a row cut short anywhere else is refused at its line.
    write_case(&dir, "one", &CASES[0].1);
    let (lag, force) = (dir.join("aurora-one-raw-lag.csv"), dir.join("force-one-raw.csv"));
    let lines = |p: &Path| std::fs::read_to_string(p).unwrap().lines().count();
    let (lag_rows, force_rows) = (lines(&lag), lines(&force));
    // The force sensor's static start cut right after a comma: a copy of its last row with the
    // last field empty (left out before its time is read).
    let force_init = dir.join("force-one-raw-init.csv");
    let init_rows = lines(&force_init);
    let mut t = std::fs::read_to_string(&force_init).unwrap();
    let last = t.lines().last().unwrap().to_string();
    t.push_str(&format!("{}\n", &last[..=last.rfind(',').unwrap()]));
    std::fs::write(&force_init, t).unwrap();
    for (p, cut) in [(&lag, "00:01:59.100,1.2,3\n"), (&force, "00:01:59.1000,0.1\n")] {
        let mut t = std::fs::read_to_string(p).unwrap();
        t.push_str(cut);
        std::fs::write(p, t).unwrap();
    }
    let o = rig_identify(&dir, &dir.join("f.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    for (file, line, fields, of) in
        [("aurora-one-raw-lag.csv", lag_rows + 1, 3, 13), ("force-one-raw.csv", force_rows + 1, 2, 7)]
    {
        let w = format!(
            "{file}:{line}: the last row has {fields} of the header's {of} fields (a recording stopped mid-write?): left out"
        );
        assert!(err.contains(&w), "{w}\n{err}");
    }
    let w = format!(
        "force-one-raw-init.csv:{}: the last row ends in an empty `Mz` (a recording stopped mid-write?): left out",
        init_rows + 1
    );
    assert!(err.contains(&w), "{w}\n{err}");
    edit_rows(&dir.join("aurora-one-raw-a.csv"), |i, c| {
        if i == 4 {
            c.truncate(5);
        }
    });
    let o = rig_identify(&dir, &dir.join("f2.yaml"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("aurora-one-raw-a.csv:6: error: expected 13 fields, found 5"), "{}", stderr(&o));
    // A spec the rig cannot replay.
    let o =
        gyrodyn(&["rig", "identify", "specs/head3_gyro.yaml", "--data", &s(&dir), "--output", &s(&dir.join("f.yaml"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("head3_gyro.yaml: error: the rig turns the head about one axis"), "{}", stderr(&o));
}

#[test]
fn thesis_data_leave_one_out_meets_the_targets() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = tmpdir("rig-cli", "thesis-loo");
    let table = dir.join("table.csv");
    let plots = dir.join("plots");
    let o = rig_validate(&data, &table, &["--plots", &s(&plots)]);
    assert!(o.status.success(), "{}", stderr(&o));
    eprintln!("{}", stdout(&o));
    // docs/validation.md shows these plots: the checked-in files are this run's, byte for byte.
    for name in gyrodyn_replay::rig::THESIS_EXPERIMENTS {
        let file = format!("{name}.svg");
        let fresh = std::fs::read_to_string(plots.join(&file)).unwrap();
        let shipped = std::fs::read_to_string(root().join("docs/validation").join(&file)).unwrap_or_default();
        assert!(
            fresh == shipped,
            "docs/validation/{file} is out of date; refresh the plots with\n  cargo run --release -p gyrodyn -- rig validate specs/single_gyro.yaml --data ../shared/thesis-data --table /tmp/loo.csv --plots docs/validation"
        );
    }
    let rows = read_table(&table);
    assert_eq!(rows.len(), 17, "8 experiments x 2 sets");
    let val = |r: &Vec<String>, j: usize| -> f64 { r[j].parse().unwrap() };
    let mean = |set: &str, j: usize| {
        let v: Vec<f64> = rows[1..].iter().filter(|r| r[1] == set).map(|r| val(r, j)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let worst = rows[1..].iter().map(|r| val(r, 3)).fold(0.0, f64::max);
    let raw = rows[1..].iter().map(|r| val(r, 2)).sum::<f64>() / 16.0;
    assert!(mean("A", 3) <= 0.020, "mean nrmse_2hz set A {}", mean("A", 3));
    assert!(mean("B", 3) <= 0.020, "mean nrmse_2hz set B {}", mean("B", 3));
    assert!(worst <= 0.05, "worst set {worst}");
    assert!(raw <= 0.05, "mean nrmse_raw {raw}");
    // The held-back data's mean target (1.5 %), met here out of sample: 1.02 % (1.14 % without
    // cage_roll_lag, 1.26 % without it and with the positions filtered at 3 Hz, 1.58 % without
    // d_tangential either); pinned below the result without cage_roll_lag.
    let both = (mean("A", 3) + mean("B", 3)) / 2.0;
    assert!(both <= 0.0110, "mean nrmse_2hz over both sets {both}");
    // Dropouts as in the published files (exp1-1: 10 rows in set A, 342 in set B, all sensor2).
    assert_eq!(rows[1][..2], ["exp1-1", "A"]);
    assert_eq!(rows[1][6], "10");
    assert_eq!(rows[2][6], "342");
}

#[test]
fn thesis_data_identify_then_validate_an_unlisted_experiment() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = tmpdir("rig-cli", "thesis-fit");
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&data, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = stdout(&o);
    eprintln!("{report}");
    let y = std::fs::read_to_string(&fitted).unwrap();
    // The gravity stiffness about the board axis, m g h: a3 from the coil axis's tilt plus the
    // share the tilt seen in sensor1's level displacement carries (d_tangential times the
    // radius, sin(phi) ~ displacement / radius): 3.08 N m (3.10 with positions filtered at 3 Hz).
    let radii: Vec<f64> = report
        .lines()
        .skip_while(|l| !l.starts_with("experiment,axis_x"))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .map(|l| l.split(',').nth(5).unwrap().parse::<f64>().unwrap() * 1e-3)
        .collect();
    assert_eq!(radii.len(), 8, "{report}");
    let radius = radii.iter().sum::<f64>() / radii.len() as f64;
    let a3 = yaml_value(&y, "a3");
    let cd = yaml_value(&y, "d_tangential");
    assert!(cd < 0.0 && a3 > 0.0, "a3 {a3}, d_tangential {cd}");
    let k = a3 - cd * radius;
    assert!((3.0..3.25).contains(&k), "gravity stiffness {k} (a3 {a3}, d_tangential {cd}, radius {radius})");
    // The translational term m h (0.22 kg m) and phi_ddot's a1 share the rotation's signal
    // (sensor1's tangential acceleration is r phi_ddot under a pure rotation), so the split
    // between them moves with the position filter (0.287 and 0.003 kg m^2 at 3 Hz, 0.220 and
    // 0.012 at 4 Hz) while the rotational inertia about the board axis, a1 + m h r, stays
    // 0.057-0.062 kg m^2. m h stays below the gravity's k / g = 0.31 kg m and positive.
    let ct = yaml_value(&y, "a_tangential");
    assert!((0.18..k / 9.81).contains(&ct), "a_tangential {ct}, k/g {}", k / 9.81);
    let inertia = yaml_value(&y, "a1") + ct * radius;
    assert!((0.05..0.07).contains(&inertia), "a1 + m h r = {inertia}");
    assert!(report.contains("held at the spec's value: "), "{report}");
    assert!(y.contains("without_sensor2:") && y.contains("pipeline:"), "{y}");
    // An experiment under a name the thesis never used, in a directory of its own.
    let held = tmpdir("rig-cli", "thesis-unlisted");
    for f in EXPERIMENT_FILES {
        std::fs::copy(data.join(f.replace("{}", "exp5-2")), held.join(f.replace("{}", "session2-run7"))).unwrap();
    }
    let table = held.join("table.csv");
    let o = rig_validate(&held, &table, &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = read_table(&table);
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[1][0], "session2-run7");
    for r in &rows[1..] {
        let v: Vec<f64> = r[2..6].iter().map(|x| x.parse().unwrap()).collect();
        assert!(v[1] < 0.02 && v[0] < 0.05, "{r:?}");
    }
}

/// The files of one thesis experiment, `{}` standing for its name.
const EXPERIMENT_FILES: [&str; 6] = [
    "aurora-{}-raw-init.csv",
    "aurora-{}-raw-a.csv",
    "aurora-{}-raw-b.csv",
    "aurora-{}-raw-lag.csv",
    "force-{}-raw-init.csv",
    "force-{}-raw.csv",
];

/// Copies the files of `experiments` from `data` into a fresh directory named after `tag`,
/// calling `edit` with each copy's path; returns the directory.
fn copy_experiments(data: &Path, tag: &str, experiments: &[&str], mut edit: impl FnMut(&Path)) -> Scratch {
    let dir = tmpdir("rig-cli", tag);
    for e in experiments {
        for f in EXPERIMENT_FILES {
            let name = f.replace("{}", e);
            std::fs::copy(data.join(&name), dir.join(&name)).unwrap();
            edit(&dir.join(&name));
        }
    }
    dir
}

/// [`copy_experiments`] of experiments 1 to 3 of `session` (`exp1` for exp1-1..exp1-3).
fn copy_session(data: &Path, tag: &str, session: &str, edit: impl FnMut(&Path)) -> Scratch {
    let names: Vec<String> = (1..=3).map(|e| format!("{session}-{e}")).collect();
    copy_experiments(data, tag, &names.iter().map(String::as_str).collect::<Vec<_>>(), edit)
}

/// Cuts sensor2's six columns from an Aurora file (the export of a sensor never recognised);
/// leaves any other file as it is.
fn cut_sensor2_columns(path: &Path) {
    if path.file_name().unwrap().to_string_lossy().starts_with("aurora") {
        let text = std::fs::read_to_string(path).unwrap();
        let kept: String = text.lines().map(|l| l.split(',').take(7).collect::<Vec<_>>().join(",") + "\n").collect();
        std::fs::write(path, kept).unwrap();
    }
}

/// Marks sensor2's samples in `path` (an Aurora file) as dropped within `grow` rows of an
/// already-dropped one, until at least `share` of the rows are dropped; returns that count.
/// The tracker loses sensor2 under the motor's interference, in bursts around the motion's peaks,
/// so growing the published bursts keeps them where they happen.
fn grow_sensor2_dropouts(path: &Path, share: f64) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let rows = text.lines().count() - 1;
    let seed: Vec<bool> =
        text.lines().skip(1).map(|l| l.split(',').nth(7).unwrap().parse::<f64>().unwrap() < -1e19).collect();
    assert!(seed.iter().any(|&d| d), "{}: no dropouts to grow", path.display());
    let grown = |k: usize| -> Vec<bool> {
        (0..rows).map(|i| seed[i.saturating_sub(k)..(i + k + 1).min(rows)].iter().any(|&d| d)).collect()
    };
    let k = (0..rows).find(|&k| grown(k).iter().filter(|&&d| d).count() as f64 >= share * rows as f64).unwrap();
    let mask = grown(k);
    edit_rows(path, |i, cells| {
        if mask[i] {
            cells[7..13].iter_mut().for_each(|c| *c = "-3.697314e+28".into());
        }
    });
    mask.iter().filter(|&&d| d).count()
}

/// The held-back check's two commands (`rig identify`, then `rig validate --params` with its
/// output) on `dir` alone: the table's rows, each checked against the held-back acceptance
/// (every set `nrmse_2hz` <= 2 % and `nrmse_raw` <= 5 %, mean `nrmse_2hz` <= 1.5 %).
fn held_back_check(dir: &Path) -> Vec<Vec<String>> {
    let fitted = dir.join("fitted.yaml");
    let table = dir.join("table.csv");
    let o = rig_identify(dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = rig_validate(dir, &table, &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    eprintln!("{}", stdout(&o));
    let rows = read_table(&table);
    let val = |r: &Vec<String>, j: usize| -> f64 { r[j].parse().unwrap() };
    for r in &rows[1..] {
        assert!(val(r, 3) <= 0.02 && val(r, 2) <= 0.05, "{}: {r:?}", dir.display());
    }
    let mean = rows[1..].iter().map(|r| val(r, 3)).sum::<f64>() / (rows.len() - 1) as f64;
    assert!(mean <= 0.015, "{}: mean nrmse_2hz {mean}", dir.display());
    rows
}

#[test]
fn thesis_data_held_back_commands_on_one_session_meet_the_held_back_targets() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    // The two three-experiment sessions as published (exp1: worst set 0.98 %, mean 0.87 %;
    // exp5: 0.97 %, 0.74 %). exp2, two experiments, fails through exp2-trigger-1 B (2.11 %):
    // docs/validation.md, "Where the remaining error comes from".
    for session in ["exp1", "exp5"] {
        let dir = copy_session(&data, &format!("thesis-session-{session}"), session, |_| ());
        assert_eq!(held_back_check(&dir).len(), 7);
    }
    // The session the thesis recorded after exp5 (exp6, Table 6.1) lost sensor2 in 19-33 % of
    // set B's rows and never in set A, as exp5 did in 6-17 %. exp5 with sensor2's set-B bursts
    // grown to half of the rows: worst set 0.89 % (0.97 % as published).
    let mut grown = Vec::new();
    let dir = copy_session(&data, "thesis-session-exp5-dropouts", "exp5", |p| {
        if p.to_string_lossy().ends_with("-raw-b.csv") {
            grown.push(grow_sensor2_dropouts(p, 0.5));
        }
    });
    let rows = held_back_check(&dir);
    let reported: Vec<usize> = rows[1..].iter().filter(|r| r[1] == "B").map(|r| r[6].parse().unwrap()).collect();
    assert_eq!(reported, grown, "dropouts reported in set B");
    assert!(grown.iter().zip([347, 377, 371]).all(|(&g, n)| 2 * g >= n), "{grown:?}");
    // exp5 with the tracker stopped 1 s after set B while the force recording runs on (a short
    // `-lag.csv`): within the targets (the splines' extrapolation beyond the tracker had put
    // exp5-1 B at 2.26 % and the mean at 1.42 %).
    let dir = copy_session(&data, "thesis-session-exp5-short-lag", "exp5", |p| {
        let name = p.file_name().unwrap().to_string_lossy();
        if name.starts_with("aurora") && name.ends_with("-raw-lag.csv") {
            keep_lines(p, 41);
        }
    });
    assert_eq!(held_back_check(&dir).len(), 7);
}

/// Keeps the header and the last `rows` data rows of a file (a recording started later).
fn keep_last_rows(path: &Path, rows: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let kept: Vec<&str> = std::iter::once(lines[0]).chain(lines[1.max(lines.len() - rows)..].iter().copied()).collect();
    std::fs::write(path, kept.join("\n") + "\n").unwrap();
}

/// exp5's static starts shrink by about a second per experiment (6.3, 4.6 and 3.8 s of
/// `-raw-init.csv`), so a later one may fall short of the 1 s static window that sets the rest
/// pose: such a recording had been refused, and with it the whole command. exp5 with every
/// static start cut to its last 0.8 s (tracker and force sensor, as a recording started later)
/// meets the held-back targets, each experiment warned about (worst set 1.04 %, mean 0.73 %;
/// 0.97 % and 0.74 % as published).
#[test]
fn thesis_data_a_short_static_start_sets_the_rest_pose_over_what_it_has() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_session(&data, "thesis-session-exp5-short-init", "exp5", |p| {
        let name = p.file_name().unwrap().to_string_lossy();
        if name.ends_with("-raw-init.csv") {
            keep_last_rows(p, if name.starts_with("aurora") { 32 } else { 50 });
        }
    });
    assert_eq!(held_back_check(&dir).len(), 7);
    let o = rig_identify(&dir, &dir.join("again.yaml"));
    let err = stderr(&o);
    for e in ["exp5-1", "exp5-2", "exp5-3"] {
        let warning = format!(
            "aurora-{e}-raw-init.csv lasts 0.800 s, shorter than the static window of 1 s (`static_window_s`): the rest pose is its mean over those 0.800 s"
        );
        assert!(err.contains(&warning), "{err}");
    }
}

/// A recording without its static start (`aurora-<exp>-raw-init.csv`, and the force sensor's)
/// takes its rest pose and offset from the trailing static period: exp5 with exp5-3's two
/// `-raw-init.csv` files deleted meets the held-back targets (exp5-3 0.63 / 0.69 %, worst set
/// 0.97 %); it had been left out as incomplete. Without the force sensor's alone, the offset
/// comes from the trailing period. Without both static periods the recording is left out,
/// saying that it needs one.
#[test]
fn thesis_data_a_recording_without_its_static_start_rests_on_its_trailing_period() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let drop = |tag: &str, files: &'static [&'static str]| {
        let dir = copy_session(&data, tag, "exp5", |_| ());
        for f in files {
            std::fs::remove_file(dir.join(f)).unwrap();
        }
        dir
    };
    let dir = drop("thesis-session-exp5-no-init", &["aurora-exp5-3-raw-init.csv", "force-exp5-3-raw-init.csv"]);
    assert_eq!(held_back_check(&dir).len(), 7);
    let err = stderr(&rig_identify(&dir, &dir.join("again.yaml")));
    assert!(
        err.contains("there is no aurora-exp5-3-raw-init.csv (the static start): the rest pose is the mean over the last 1.000 s of aurora-exp5-3-raw-lag.csv"),
        "{err}"
    );
    let dir = drop("thesis-session-exp5-no-force-init", &["force-exp5-3-raw-init.csv"]);
    assert_eq!(held_back_check(&dir).len(), 7);
    let err = stderr(&rig_identify(&dir, &dir.join("again.yaml")));
    assert!(
        err.contains(
            "has no force-exp5-3-raw-init.csv: its offset comes from the force recording's trailing static period alone"
        ),
        "{err}"
    );
    // A static period written as a header alone (or an empty file) is read as absent; it had
    // been refused ("no data rows"), and with it the whole command (helper-59).
    let dir = copy_session(&data, "thesis-session-exp5-header-only", "exp5", |p| {
        let name = p.file_name().unwrap().to_string_lossy();
        if name == "aurora-exp5-3-raw-init.csv" || name == "force-exp5-3-raw-init.csv" {
            keep_lines(p, 1);
        } else if name == "aurora-exp5-2-raw-lag.csv" {
            std::fs::write(p, "").unwrap();
        }
    });
    assert_eq!(held_back_check(&dir).len(), 7);
    let err = stderr(&rig_identify(&dir, &dir.join("again.yaml")));
    assert!(err.contains("there is no aurora-exp5-3-raw-init.csv (the static start)"), "{err}");
    assert!(err.contains("experiment `exp5-2` has no aurora-exp5-2-raw-lag.csv"), "{err}");
    let dir = drop("thesis-session-exp5-no-static", &["aurora-exp5-3-raw-init.csv", "aurora-exp5-3-raw-lag.csv"]);
    let rows = held_back_check(&dir);
    assert_eq!(rows.len(), 5, "exp5-3 left out: {rows:?}");
    let err = stderr(&rig_identify(&dir, &dir.join("again.yaml")));
    assert!(
        err.contains("is incomplete and left out: aurora-exp5-3-raw-init.csv or aurora-exp5-3-raw-lag.csv (a static period) missing"),
        "{err}"
    );
}

/// The sample at a file boundary written into both files (the last of one part repeated as the
/// first of the next) is read once, as a row repeated within a file is: it had been refused as
/// overlapping times (helper-59), also when the second copy is written to fewer decimals. A
/// different sample at the same time is still refused.
#[test]
fn thesis_data_a_boundary_sample_written_twice_is_read_once() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let repeat_boundary = |dir: &Path, first: &str, second: &str, edit: &dyn Fn(String) -> String| {
        let last = std::fs::read_to_string(dir.join(first)).unwrap().lines().last().unwrap().to_string();
        let text = std::fs::read_to_string(dir.join(second)).unwrap();
        let (header, rows) = text.split_once('\n').unwrap();
        std::fs::write(dir.join(second), format!("{header}\n{}\n{rows}", edit(last))).unwrap();
    };
    let dir = copy_session(&data, "thesis-session-exp5-boundary-twice", "exp5", |_| ());
    let published = held_back_check(&dir);
    for e in ["exp5-1", "exp5-2", "exp5-3"] {
        repeat_boundary(&dir, &format!("aurora-{e}-raw-a.csv"), &format!("aurora-{e}-raw-b.csv"), &|l| l);
        repeat_boundary(&dir, &format!("force-{e}-raw-init.csv"), &format!("force-{e}-raw.csv"), &|l| l);
    }
    assert_eq!(held_back_check(&dir), published);
    // The copy in the second file written to three decimals (helper-60: it had been refused).
    let rounded = |l: String| {
        let fields = l.split(',').enumerate();
        let round = |(k, v): (usize, &str)| match v.parse::<f64>() {
            Ok(x) if k > 0 => format!("{x:.3}"),
            _ => v.to_string(),
        };
        fields.map(round).collect::<Vec<_>>().join(",")
    };
    for e in ["exp5-2", "exp5-3"] {
        repeat_boundary(&dir, &format!("aurora-{e}-raw-b.csv"), &format!("aurora-{e}-raw-lag.csv"), &rounded);
    }
    assert_eq!(held_back_check(&dir), published);
    let (e, other) = ("exp5-1", |l: String| l.rsplit_once(',').unwrap().0.to_string() + ",1.0");
    repeat_boundary(&dir, &format!("aurora-{e}-raw-b.csv"), &format!("aurora-{e}-raw-lag.csv"), &other);
    let o = rig_identify(&dir, &dir.join("again.yaml"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("aurora-exp5-1-raw-lag.csv:2: error: column `Time`: times overlap"), "{}", stderr(&o));
}

/// One experiment that cannot be read does not take the others with it: exp5 with a tracker
/// row of exp5-2 that is not a number. Both held-back commands report its error (file and line)
/// after their outputs and exit with 2, and the outputs hold exactly what the two other
/// experiments give alone (a directory without exp5-2). The whole command had been refused.
#[test]
fn thesis_data_an_unreadable_experiment_leaves_the_others_their_numbers() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_session(&data, "thesis-session-exp5-one-unreadable", "exp5", |p| {
        if p.file_name().unwrap() == "aurora-exp5-2-raw-a.csv" {
            edit_rows(p, |i, c| {
                if i == 38 {
                    c[1] = "xyz".into();
                }
            });
        }
    });
    let alone = copy_experiments(&data, "thesis-session-exp5-without-2", &["exp5-1", "exp5-3"], |_| ());
    let expected = held_back_check(&alone);
    let error = "aurora-exp5-2-raw-a.csv:40: error: column `s1Rz`: `xyz` is not a number";
    let summary = "error: 1 of 3 experiments could not be used and are left out; the outputs hold the other 2";
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert_left_out(&o, error, summary);
    assert!(stdout(&o).contains(&format!("wrote {}", fitted.display())), "{}", stdout(&o));
    let strip = |y: String| y.lines().filter(|l| !l.contains("thesis-session-exp5")).collect::<Vec<_>>().join("\n");
    let fitted_alone = std::fs::read_to_string(alone.join("fitted.yaml")).unwrap();
    assert_eq!(strip(std::fs::read_to_string(&fitted).unwrap()), strip(fitted_alone));
    let table = dir.join("table.csv");
    let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
    assert_left_out(&o, error, summary);
    assert_eq!(read_table(&table), expected);
}

/// An experiment that is read but cannot be predicted is left out like one that cannot be read:
/// exp5 with exp5-3's sensor2 cut, validated with a params file whose `without_sensor2` gravity
/// group is edited to 1.7e308 (a value f64 arithmetic cannot carry through the prediction). Its
/// error names it, and exp5-1 and exp5-2, predicted with the coefficients for recordings with
/// sensor2, keep exactly the rows they have with the params file as fitted. Before, the table had
/// held `inf` for such a prediction, with exit 0. A huge but computable prediction (`cage_roll`
/// at 1e300) is scored, with a warning that it is no model of the rig.
#[test]
fn thesis_data_an_experiment_that_cannot_be_predicted_leaves_the_others_their_numbers() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_session(&data, "thesis-session-exp5-3-unpredictable", "exp5", |p| {
        if p.file_name().unwrap().to_string_lossy().contains("exp5-3") {
            cut_sensor2_columns(p);
        }
    });
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = dir.join("table.csv");
    let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let as_fitted = read_table(&table);
    assert_eq!(as_fitted.len(), 7, "{as_fitted:?}");
    let yaml = std::fs::read_to_string(&fitted).unwrap();
    let (with, without) = yaml.split_once("without_sensor2:").unwrap();
    let a3 = without.lines().find(|l| l.trim_start().starts_with("a3:")).unwrap();
    let edited = dir.join("edited.yaml");
    std::fs::write(&edited, format!("{with}without_sensor2:{}", without.replacen(a3, "      a3: 1.7e308", 1))).unwrap();
    let o = rig_validate(&dir, &table, &["--params", &s(&edited)]);
    assert_left_out(
        &o,
        &format!("too large for f64 arithmetic; check the values in {}", edited.display()),
        "error: 1 of 3 experiments could not be used and are left out; the outputs hold the other 2",
    );
    assert!(stderr(&o).contains("error: exp5-3: the predicted torque"), "{}", stderr(&o));
    let others: Vec<Vec<String>> = as_fitted.iter().filter(|r| r[0] != "exp5-3").cloned().collect();
    assert_eq!(read_table(&table), others);
    assert!(!std::fs::read_to_string(&table).unwrap().contains("inf"));
    // Huge but finite: every row is written, finite, with the warning.
    let c = with.lines().find(|l| l.trim_start().starts_with("cage_roll:")).unwrap();
    std::fs::write(&edited, yaml.replacen(c, "    cage_roll: 1e300", 1)).unwrap();
    let o = rig_validate(&dir, &table, &["--params", &s(&edited)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = read_table(&table);
    assert_eq!(rows.len(), 7);
    for r in rows.iter().skip(1).filter(|r| r[0] != "exp5-3") {
        let v: f64 = r[3].parse().unwrap();
        assert!(v.is_finite() && v > 1e290, "{r:?}");
        // In exponent form: the cell had been three hundred digits.
        assert!(r[3].contains('e') && r[3].len() < 20, "{r:?}");
    }
    assert!(
        stderr(&o).contains("warning: exp5-1: set A is predicted off by more than the measured torque's range"),
        "{}",
        stderr(&o)
    );
    // An nRMSE finite but beyond what the tables' percent and means can carry (cage_roll at
    // 3e307) is refused as well: the text had shown `inf%` and the plots `inf %`.
    std::fs::write(&edited, yaml.replacen(c, "    cage_roll: 3e307", 1)).unwrap();
    let plots = dir.join("plots");
    let o = rig_validate(&dir, &table, &["--params", &s(&edited), "--plots", &s(&plots)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("overflows the tables (their percent and means)"), "{}", stderr(&o));
    assert!(!stdout(&o).contains("inf") && !stderr(&o).contains("inf%"), "{}{}", stdout(&o), stderr(&o));
}

/// A command that left an experiment out: exit code 2, the experiment's `error` and the
/// `summary` of how many were left out on stderr.
fn assert_left_out(o: &std::process::Output, error: &str, summary: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(error) && stderr(o).contains(summary), "{}", stderr(o));
}

/// A force recording of the motion alone (exp5-2 without its static start, its force file cut
/// to 0.2 s before set A's start to 0.1 s before set B's end) holds three samples of rest: its
/// offset had been taken from them and its fold had turned the session's column selection (every
/// set 1.3–1.7 %); now the experiment is left out, and the other two keep their numbers alone.
#[test]
fn thesis_data_a_force_recording_without_rest_is_left_out() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let secs = |l: &str| gyrodyn_replay::series::parse_hms(l.split(',').next().unwrap()).unwrap();
    let first_and_last = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        (secs(rows[0]), secs(rows[rows.len() - 1]))
    };
    let (a0, _) = first_and_last(&data.join("aurora-exp5-2-raw-a.csv"));
    let (_, b1) = first_and_last(&data.join("aurora-exp5-2-raw-b.csv"));
    let dir = copy_session(&data, "thesis-session-exp5-2-no-rest", "exp5", |p| {
        let name = p.file_name().unwrap().to_string_lossy();
        if name == "force-exp5-2-raw-init.csv" {
            std::fs::remove_file(p).unwrap();
        } else if name == "force-exp5-2-raw.csv" {
            let text = std::fs::read_to_string(p).unwrap();
            let (header, rows) = text.split_once('\n').unwrap();
            let kept: Vec<&str> = rows.lines().filter(|l| (a0 - 0.2..=b1 - 0.1).contains(&secs(l))).collect();
            std::fs::write(p, format!("{header}\n{}\n", kept.join("\n"))).unwrap();
        }
    });
    let alone = copy_experiments(&data, "thesis-session-exp5-no-rest-alone", &["exp5-1", "exp5-3"], |_| ());
    let expected = held_back_check(&alone);
    let error = "error: exp5-2: not enough data: force-exp5-2-raw-init.csv, force-exp5-2-raw.csv: the force recording holds 3 samples (0.048 s) of rest outside the motion sets";
    let summary = "error: 1 of 3 experiments could not be used and are left out; the outputs hold the other 2";
    let fitted = dir.join("fitted.yaml");
    assert_left_out(&rig_identify(&dir, &fitted), error, summary);
    let table = dir.join("table.csv");
    assert_left_out(&rig_validate(&dir, &table, &["--params", &s(&fitted)]), error, summary);
    assert_eq!(read_table(&table), expected);
}

/// Moves every time stamp of a recording by `dt` seconds (its recorder started later).
fn shift_stamps(path: &Path, dt: f64) {
    edit_rows(path, |_, c| {
        let decimals = c[0].split('.').nth(1).map_or(0, str::len);
        c[0] = hms(gyrodyn_replay::series::parse_hms(&c[0]).unwrap() + dt, decimals);
    });
}

/// A recording whose clocks disagree by more than the 1 s lag window: exp5 with exp5-3's
/// force stamps 1.2 s late (its lag +0.05 s becomes +1.25 s), and again with its tracker's
/// stamps 1.2 s late (-1.15 s). Its first search had ended on the window's edge at 0.32
/// correlation (the sign of `sin(phi)` taken at zero lag, where it was wrong): exp5-3 at 14 %
/// and 11 %, and its session's file had been written with a bare `groups:` that `rig validate`
/// refused. Now the search widens to 4 s, says so, and finds the lag: 0.70 / 0.84 % and
/// 0.70 / 0.82 % (0.72 / 1.04 % left out as published). At 2.5 s late the first search's
/// maximum is an inner one that correlates poorly (0.52 at -0.76 s), which widens the search
/// too (it had spoiled the whole session: worst set 33 %, helper-59).
#[test]
fn thesis_data_clocks_a_second_apart_are_found_by_a_wider_lag_search() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    for (recorder, late, lag) in [("force", 1.2, 1.25), ("aurora", 1.2, -1.15), ("force", 2.5, 2.55)] {
        let dir = copy_session(&data, &format!("thesis-session-exp5-late-{recorder}-{late}"), "exp5", |p| {
            let name = p.file_name().unwrap().to_string_lossy();
            if name.starts_with(&format!("{recorder}-exp5-3-")) {
                shift_stamps(p, late);
            }
        });
        let rows = held_back_check(&dir);
        let found: f64 = rows.iter().find(|r| r[0] == "exp5-3").unwrap()[5].parse().unwrap();
        assert!((found - lag).abs() < 0.02, "{recorder}: lag {found}");
        let o = rig_identify(&dir, &dir.join("again.yaml"));
        assert!(stderr(&o).contains("lies outside the 1 s search window (`max_lag_s`)"), "{}", stderr(&o));
        assert!(stderr(&o).contains("found by a search within +-4 s"), "{}", stderr(&o));
    }
}

/// Clocks several seconds apart, beyond what the widened search can score (its window would
/// leave too little of the recording): exp5 with every force stamp 4.5 or 6 s late, or every
/// tracker stamp 5 s late, had put the session at 41 % and 62 % (helper-60). A search within +-8 s now proposes the
/// lag, one within the 1 s window about it confirms it, and the table is the published one with
/// the lags moved by the offset.
#[test]
fn thesis_data_clocks_seconds_apart_are_found_coarse_to_fine() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let published = held_back_check(&copy_session(&data, "thesis-session-exp5-clocks-published", "exp5", |_| ()));
    for (recorder, late) in [("force", 4.5), ("force", 6.0), ("aurora", 5.0)] {
        let dir = copy_session(&data, &format!("thesis-session-exp5-clocks-{recorder}-{late}"), "exp5", |p| {
            if p.file_name().unwrap().to_string_lossy().starts_with(&format!("{recorder}-")) {
                shift_stamps(p, late);
            }
        });
        // The lag is the torque's clock minus the tracker's.
        let late = if recorder == "force" { late } else { -late };
        let rows = held_back_check(&dir);
        for (p, r) in published[1..].iter().zip(&rows[1..]) {
            let num = |v: &Vec<String>, j: usize| v[j].parse::<f64>().unwrap();
            assert!((num(p, 3) - num(r, 3)).abs() < 5e-4, "{late}: {p:?} against {r:?}");
            assert!((num(p, 5) + late - num(r, 5)).abs() < 0.01, "{late}: {p:?} against {r:?}");
        }
        let o = rig_identify(&dir, &dir.join("again.yaml"));
        assert!(stderr(&o).contains("lies far outside the 1 s search window"), "{}", stderr(&o));
        assert!(stderr(&o).contains("proposed by a search within +-8 s and found within 1 s of it"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("covers"), "{}", stderr(&o));
    }
}

/// A params file whose `groups` are empty (a fit that holds every group) is read as holding
/// every column at the spec's value, at the top level and for recordings without sensor2: a
/// bare `groups:` (null, as files written before 2026-12-24 had it) as `groups: {}`.
#[test]
fn thesis_data_empty_groups_read_back_as_the_specs_values() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_session(&data, "thesis-session-exp5-empty-groups", "exp5", |_| ());
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let y = std::fs::read_to_string(&fitted).unwrap();
    // Drop every group value, keeping the two `groups` keys: the lines indented two more than
    // a `groups:` key, below it.
    let indent = |l: &str| l.len() - l.trim_start().len();
    let mut block: Option<usize> = None;
    let mut emptied = Vec::new();
    for l in y.lines() {
        if block.is_some_and(|k| indent(l) == k + 2) {
            continue;
        }
        block = l.trim_start().starts_with("groups:").then(|| indent(l));
        emptied.push(l);
    }
    let bare = emptied.join("\n") + "\n";
    assert_eq!(bare.matches("groups:\n").count(), 2, "{bare}");
    let braces = bare.replace("groups:\n", "groups: {}\n");
    let mut tables = Vec::new();
    for (name, text) in [("bare", &bare), ("braces", &braces)] {
        let (file, table) = (dir.join(format!("{name}.yaml")), dir.join(format!("{name}.csv")));
        std::fs::write(&file, text).unwrap();
        let o = rig_validate(&dir, &table, &["--params", &s(&file)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        tables.push(read_table(&table));
    }
    assert_eq!(tables[0], tables[1]);
    // Holding the groups at the spec's values changes the prediction.
    let o = rig_validate(&dir, &dir.join("fitted.csv"), &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(read_table(&dir.join("fitted.csv")), tables[0]);
}

/// The held-back check on sessions recorded without sensor2, as the thesis's exp2-3 to exp4-3
/// were (the tracker never recognised it): exp1's and exp5's recordings with sensor2's six
/// columns cut from every Aurora file. The cage's lean is then modelled by the stand-ins (worst
/// set exp1 1.47 %, mean 1.24 %; exp5 0.91 %, 0.74 %); without them exp1's worst set was
/// 2.45 % and four of its six sets were above 2 % (docs/validation.md, "Recordings without
/// sensor2").
#[test]
fn thesis_data_held_back_commands_on_a_session_without_sensor2_meet_the_held_back_targets() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    for session in ["exp1", "exp5"] {
        let dir = copy_session(&data, &format!("thesis-session-{session}-no-sensor2"), session, cut_sensor2_columns);
        let rows = held_back_check(&dir);
        assert_eq!(rows.len(), 7);
        let fitted = std::fs::read_to_string(dir.join("fitted.yaml")).unwrap();
        let without = fitted.split_once("without_sensor2:").unwrap().1;
        assert!(yaml_value(without, "tilt_lag") < 0.0, "{fitted}");
    }
}

/// Sensor1's and sensor2's columns swapped (a tracker that recognised the sensors in the other
/// order) are warned about: sensor1's positions then stray from a circle about the board axis
/// (7 mm rms and more, against 2.3–4.2 mm), and the run had gone through without a word.
#[test]
fn thesis_data_swapped_sensors_are_warned_about() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_experiments(&data, "thesis-swapped", &["exp5-1", "exp5-2"], |_| ());
    for part in ["init", "a", "b", "lag"] {
        let p = dir.join(format!("aurora-exp5-1-raw-{part}.csv"));
        let text = std::fs::read_to_string(&p).unwrap();
        let (head, rest) = text.split_once('\n').unwrap();
        let swapped = head.replace("s1", "sX").replace("s2", "s1").replace("sX", "s2");
        std::fs::write(&p, format!("{swapped}\n{rest}")).unwrap();
    }
    let o = rig_identify(&dir, &dir.join("fitted.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("warning: exp5-1: sensor1's positions stray from a circle about the board axis"), "{err}");
    assert!(!err.contains("exp5-2: sensor1's positions stray"), "{err}");
}

/// A set in which sensor2 is lost for (nearly) all its rows while it reports elsewhere makes the
/// recording read as without sensor2, with a warning naming the file (helper-49: exp1-1 A went
/// from 1.3 % to 5.1 % without a word, its cage roll the interpolation's line across the set);
/// the published sets, which lose up to 68 % in bursts, keep their cage.
#[test]
fn thesis_data_a_set_without_sensor2_is_read_as_without_sensor2() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_experiments(&data, "thesis-set-without-sensor2", &["exp1-1", "exp1-2"], |_| ());
    edit_rows(&dir.join("aurora-exp1-1-raw-a.csv"), |_, cells| cells[7..13].iter_mut().for_each(|c| *c = "nan".into()));
    let o = rig_identify(&dir, &dir.join("fitted.yaml"));
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let expected = "warning: exp1-1: sensor2 (the cage) is lost in 615 of set A's 615 rows (100 %, aurora-exp1-1-raw-a.csv): the recording is read as without sensor2";
    assert!(err.contains(expected), "{err}");
    // exp1-1 B (68 % lost) and exp1-2 B (57 %) as published: no warning.
    assert_eq!(err.matches("sensor2 (the cage) is lost").count(), 1, "{err}");
    // The geometry table says so, and the prediction uses the file's coefficients without the cage.
    assert!(stdout(&o).lines().any(|l| l.starts_with("exp1-1,") && l.contains(",no,")), "{}", stdout(&o));
    let o = rig_validate(&dir, &dir.join("table.csv"), &["--params", &s(&dir.join("fitted.yaml"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let notes: Vec<&str> = out.lines().filter(|l| l.contains("(no sensor2")).collect();
    assert!(notes.len() == 1 && notes[0].starts_with("exp1-1 "), "{out}");
}

/// Rewrites every data line of `path` (the header kept) with `f(line index from 0, cells)`.
fn edit_rows(path: &Path, mut f: impl FnMut(usize, &mut Vec<String>)) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().map(str::to_string);
    let mut out = vec![lines.next().unwrap()];
    for (i, l) in lines.enumerate() {
        let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
        f(i, &mut cells);
        out.push(cells.join(","));
    }
    std::fs::write(path, out.join("\n") + "\n").unwrap();
}

/// `rig identify` on a directory holding one damaged synthetic experiment: exit code and stderr.
fn identify_damaged(tag: &str, damage: impl FnOnce(&Path)) -> (Option<i32>, String) {
    let dir = tmpdir("rig-cli", &format!("damaged-{tag}"));
    write_case(&dir, "one", &CASES[0].1);
    damage(&dir);
    let out = dir.join("f.yaml");
    let o = rig_identify(&dir, &out);
    if o.status.code() != Some(0) {
        assert!(stdout(&o).is_empty() && !out.exists(), "{tag}: output on failure");
    }
    (o.status.code(), stderr(&o))
}

/// [`identify_damaged`] must refuse with exit code 2 and a message containing `expected`.
fn assert_refused(tag: &str, damage: impl FnOnce(&Path), expected: &str) {
    let (code, err) = identify_damaged(tag, damage);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(expected), "{tag}: expected `{expected}` in: {err}");
}

/// Force time stamps written with two decimals (10 ms steps for a 16 ms interval: steps of 10 and
/// 20 ms, whose median had been taken for the sensor's interval, i.e. 50 Hz instead of 62.5 Hz:
/// every filter of the force path was designed for the wrong rate, exp5's worst set went from
/// 0.96 % to 8.7 %). The rate now comes from the stamps' total span, and the table stays within
/// 0.05 points of the published files' on every set.
#[test]
fn thesis_data_force_stamps_rounded_to_10_ms_give_the_published_numbers() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let copy = |tag: &str, round: bool| {
        copy_session(&data, &format!("force-stamps-{tag}"), "exp5", |p| {
            if round && p.file_name().unwrap().to_string_lossy().starts_with("force-") {
                edit_rows(p, |_, cells| {
                    let t = gyrodyn_replay::series::parse_hms(&cells[0]).unwrap();
                    cells[0] = rig_files::hms((t * 100.0).round() / 100.0, 2);
                });
            }
        })
    };
    let published = held_back_check(&copy("published", false));
    let rounded_dir = copy("rounded", true);
    let first = std::fs::read_to_string(rounded_dir.join("force-exp5-1-raw.csv")).unwrap();
    assert!(first.lines().nth(1).unwrap().starts_with("00:00:05.97,"), "{}", first.lines().nth(1).unwrap());
    let rounded = held_back_check(&rounded_dir);
    for (p, r) in published[1..].iter().zip(&rounded[1..]) {
        let (a, b): (f64, f64) = (p[3].parse().unwrap(), r[3].parse().unwrap());
        assert!((a - b).abs() < 5e-4, "{p:?} against {r:?}");
    }
}

/// Drops the data rows whose 0-based index satisfies `drop` from a file (the header stays).
fn drop_rows(path: &Path, drop: impl Fn(usize) -> bool) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut out = vec![lines.next().unwrap()];
    out.extend(lines.enumerate().filter(|(i, _)| !drop(*i)).map(|(_, l)| l));
    std::fs::write(path, out.join("\n") + "\n").unwrap();
}

/// Rows missing from the force recording are filled in for the filters and left out of the fit
/// and the metrics, with a warning. Ten rows (0.16 s) cut from exp5-1's set B, where the motion
/// turns, had been spliced over: every filter shifted what followed by ten samples, exp5-1's lag
/// moved by 47 ms, its set B went to 4.46 % and the fit moved the whole session's numbers, all
/// without a word (helper-60); every tenth row missing had given 3.31 %. Now each set stays within
/// 0.15 points of the published recordings' (measured: 0.10 points at most, exp5-1 B, whose
/// missing rows were among its worst predicted; every tenth row, 0.06).
#[test]
fn thesis_data_rows_missing_from_the_force_recording_leave_the_numbers_as_they_were() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let published = held_back_check(&copy_session(&data, "force-rows-published", "exp5", |_| ()));
    type Rows = fn(usize) -> bool;
    let cases: [(&str, Rows, &str); 2] = [
        (
            "ten-in-set-b",
            |i| (834..844).contains(&i),
            "warning: exp5-1: the force recording misses 10 of set B's 541 rows (1.8 %), in one gap from 19.296 s to 19.472 s (force-exp5-1-raw.csv: 10 rows missing)",
        ),
        (
            "every-tenth",
            |i| i % 10 == 5,
            "warning: exp5-2: the force recording misses 61 of set A's 611 rows (10.0 %), in 62 gaps",
        ),
    ];
    for (tag, drop, warning) in cases {
        let dir = copy_session(&data, &format!("force-rows-{tag}"), "exp5", |p| {
            let name = p.file_name().unwrap().to_string_lossy();
            if name == "force-exp5-1-raw.csv"
                || (tag == "every-tenth" && name.ends_with("-raw.csv") && name.starts_with("force-"))
            {
                drop_rows(p, drop);
            }
        });
        let o = rig_identify(&dir, &dir.join("fitted.yaml"));
        assert!(stderr(&o).contains(warning), "{tag}: {}", stderr(&o));
        let cut = held_back_check(&dir);
        let moved =
            |p: &Vec<String>, c: &Vec<String>| (p[3].parse::<f64>().unwrap() - c[3].parse::<f64>().unwrap()).abs();
        for (p, c) in published[1..].iter().zip(&cut[1..]) {
            assert!(moved(p, c) < 1.5e-3, "{tag}: {p:?} against {c:?}");
        }
    }
}

/// A force recording that stops inside set B is scored and fitted only up to one period of the
/// 2 Hz filter before its end, with a warning: exp5 with each force file's last 2 s cut (exp5-3's
/// set B then covered to 93 %, exp5-2's to 88 %) had put exp5-3 B at 1.50 % against 0.77 %, the
/// filter's start-up at the recording's end scored as the model's error (helper-60); now the
/// worst set is 1.07 % (0.97 % as published).
#[test]
fn thesis_data_a_force_recording_that_stops_early_is_scored_where_its_filter_settled() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let dir = copy_session(&data, "force-stops-early", "exp5", |p| {
        let name = p.file_name().unwrap().to_string_lossy();
        if name.starts_with("force-") && name.ends_with("-raw.csv") {
            let lines = std::fs::read_to_string(p).unwrap().lines().count();
            keep_lines(p, lines - 125);
        }
    });
    let o = rig_identify(&dir, &dir.join("fitted.yaml"));
    let warning = "warning: exp5-3: set B is scored and fitted only from 0.50 s before the force recording's end (the evaluation filter's start-up there): its last 1.2";
    assert!(stderr(&o).contains(warning), "{}", stderr(&o));
    let rows = held_back_check(&dir);
    let worst = rows[1..].iter().map(|r| r[3].parse::<f64>().unwrap()).fold(0.0, f64::max);
    assert!(worst < 0.012, "worst set {worst}");
}

/// A lost sensor written as six zeros (the field generator's own origin, where no sensor can be)
/// reads as the dropout marker does: exp5 with every dropped sample written `0` gives the
/// published table byte for byte, its dropouts column included (they had been read as a pose
/// and the column undercounted them, exp5-2 B 8 for 23: helper-60).
#[test]
fn thesis_data_a_lost_sensor_written_as_zeros_reads_as_dropped() {
    let Some(data) = rig_files::thesis_data(&root()) else { return };
    let published = held_back_check(&copy_session(&data, "zeros-published", "exp5", |_| ()));
    let zeros = copy_session(&data, "zeros-written", "exp5", |p| {
        if p.file_name().unwrap().to_string_lossy().starts_with("aurora-") {
            edit_rows(p, |_, c| {
                for v in &mut c[1..] {
                    if v.parse::<f64>().is_ok_and(|x| x.abs() > 1e20) {
                        *v = "0".into();
                    }
                }
            });
        }
    });
    let text = std::fs::read_to_string(zeros.join("aurora-exp5-2-raw-b.csv")).unwrap();
    assert!(!text.contains("e28") && text.contains(",0,0,0,0,0,0"), "the copy has no zeros");
    assert_eq!(held_back_check(&zeros), published);
}

/// Keeps the first `lines` lines of a file (the header and `lines - 1` data rows).
fn keep_lines(path: &Path, lines: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, text.lines().take(lines).collect::<Vec<_>>().join("\n") + "\n").unwrap();
}

/// A tracker recording that stops soon after set B while the force recording runs on: the
/// prediction beyond the tracker holds its last value (the splines' extrapolation had grown
/// without bound and the 2 Hz filter smeared it into set B: exp6-like data went from 0.80 % to
/// 2.26 %), and the part of set B inside the filters' start-up is left out, with a warning.
#[test]
fn a_short_trailing_period_does_not_spoil_set_b() {
    let run = |tag: &str, lag_rows: Option<usize>| -> (Vec<Vec<String>>, String) {
        let dir = tmpdir("rig-cli", &format!("short-lag-{tag}"));
        write_case(&dir, "one", &CASES[0].1);
        match lag_rows {
            Some(0) => std::fs::remove_file(dir.join("aurora-one-raw-lag.csv")).unwrap(),
            Some(n) => keep_lines(&dir.join("aurora-one-raw-lag.csv"), n + 1),
            None => {}
        }
        let (fitted, table) = (dir.join("fitted.yaml"), dir.join("table.csv"));
        let o = rig_identify(&dir, &fitted);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
        assert!(o.status.success(), "{}", stderr(&o));
        (read_table(&table), stderr(&o))
    };
    let (full, _) = run("full", None);
    let (short, err) = run("short", Some(20));
    assert!(
        err.contains("set B's last 0.83 s lie within 1.33 s of the tracker recording's end")
            && err.contains("left out of the scoring and the fit"),
        "{err}"
    );
    for (f, s) in full[1..].iter().zip(&short[1..]) {
        let (a, b): (f64, f64) = (f[3].parse().unwrap(), s[3].parse().unwrap());
        assert!((a - b).abs() < 0.002, "set {}: nrmse_2hz {a} with the whole trailing period, {b} with 0.5 s", f[1]);
    }
    // No trailing period at all (no `-lag.csv`): the offset from the initial one, said. The
    // tracker then stops as set B's last bump ends, and the lag search (over the whole tracker
    // span) sees the filters' start-up on that bump's tail: worse (0.7 % against 0.08 %; the lag
    // 0.216 s for 0.230, damping absorbing the rest), within the targets.
    let (none, err) = run("none", Some(0));
    assert!(err.contains("has no aurora-one-raw-lag.csv"), "{err}");
    for s in &none[1..] {
        let b: f64 = s[3].parse().unwrap();
        assert!(b < 0.01, "set {}: nrmse_2hz {b} without a trailing period", s[1]);
    }
}

/// The same rotations written with different Euler branches give the same results: the tracker
/// writes each angle in ±180°, and an angle crossing ±180° next to a dropout had been
/// interpolated the long way round (through 0), corrupting the cage angle (0.47 rad where its
/// whole range was 0.19). Here every other row of sensor2's Rz is written a full turn higher,
/// with sensor2 dropouts in between.
#[test]
fn euler_angles_a_full_turn_apart_describe_the_same_motion() {
    let run = |tag: &str, shift: bool| -> (String, String) {
        let dir = tmpdir("rig-cli", &format!("branch-{tag}"));
        write_case(&dir, "one", &CASES[0].1);
        for part in ["init", "a", "b", "lag"] {
            edit_rows(&dir.join(format!("aurora-one-raw-{part}.csv")), |i, c| {
                if i % 7 == 3 {
                    c[7..13].iter_mut().for_each(|x| *x = "-3.697314e+28".into());
                } else if shift && i % 2 == 0 {
                    let v: f64 = c[7].parse().unwrap();
                    c[7] = format!("{}", v + 360.0);
                }
            });
        }
        let (fitted, table) = (dir.join("fitted.yaml"), dir.join("table.csv"));
        let o = rig_identify(&dir, &fitted);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let groups: String = std::fs::read_to_string(&fitted)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                // The fitted values to 9 digits (the two runs differ in rounding only).
                l.split_whitespace()
                    .map(|w| w.parse::<f64>().map_or(w.to_string(), |v| format!("{v:.9e}")))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        (groups, std::fs::read_to_string(&table).unwrap())
    };
    let (plain, shifted) = (run("plain", false), run("shifted", true));
    assert_eq!(plain.1, shifted.1);
    assert_eq!(plain.0, shifted.0);
}

/// A tracker glitch (one sample far off its neighbours, or a value no sample can have) is read
/// as a dropout, with a warning naming its file and line, and counted with the dropouts (a
/// position 5 m off had failed the board axis's fit naming no sample; an angle of 5000°, 40°
/// from its neighbours' branch, had been taken, putting exp1-1 A at 3.9 %). The published recordings have none: their tables are
/// unchanged (`thesis_data_leave_one_out_meets_the_targets`).
#[test]
fn tracker_glitches_are_read_as_dropouts_naming_the_line() {
    let (code, clean) = identify_damaged("glitch-none", |_| {});
    assert_eq!(code, Some(0), "{clean}");
    assert!(!clean.contains("glitch"), "{clean}");
    let cases: [(usize, &str, &str); 5] = [
        (
            4,
            "5000",
            "sensor1 (the skull): 1 sample(s) read as dropouts, tracker glitches no motion of the rig makes: aurora-one-raw-a.csv:62 (`s1Tx` is 5000)",
        ),
        (3, "5000", "aurora-one-raw-a.csv:62 ("),
        (3, "1e19", "aurora-one-raw-a.csv:62 (`s1Rx` is 10000000000000000000)"),
        (4, "-500", "aurora-one-raw-a.csv:62 ("),
        (
            10,
            "1e19",
            "sensor2 (the cage): 1 sample(s) read as dropouts, tracker glitches no motion of the rig makes: aurora-one-raw-a.csv:62 (`s2Tx` is 10000000000000000000)",
        ),
    ];
    for (column, value, expected) in cases {
        let (code, err) = identify_damaged(&format!("glitch-{column}-{value}"), |d| {
            edit_rows(&d.join("aurora-one-raw-a.csv"), |i, c| {
                if i == 60 {
                    c[column] = value.into();
                }
            })
        });
        assert_eq!(code, Some(0), "{err}");
        assert!(err.contains(expected), "column {column} = {value}: expected `{expected}` in: {err}");
    }
    // Beside a long dropout burst the samples on its far side are no neighbours: the skull has
    // moved on meanwhile (helper-50: the two samples around a 2 s burst of a wide turn had been
    // flagged). Sensor1 lost for 2.5 s of set A, its travel scaled up fourfold about the start.
    let (code, err) = identify_damaged("glitch-burst", |d| {
        let p = d.join("aurora-one-raw-a.csv");
        let first: Vec<f64> = std::fs::read_to_string(&p)
            .unwrap()
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .skip(4)
            .take(3)
            .map(|v| v.parse().unwrap())
            .collect();
        edit_rows(&p, |i, c| {
            for k in 0..3 {
                let v: f64 = c[4 + k].parse().unwrap();
                c[4 + k] = format!("{}", first[k] + 4.0 * (v - first[k]));
            }
            if (100..200).contains(&i) {
                c[1..7].iter_mut().for_each(|x| *x = "nan".into());
            }
        })
    });
    assert!(!err.contains("tracker glitches"), "{err}");
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("sensor1 (the skull) is lost from"), "{err}");
}

/// A measured torque that is constant over a set (a dead channel, the wrong column) is refused
/// naming the file (it had said only "nRMSE of a constant measurement is undefined": helper-49),
/// by both commands; beside a good experiment, it is left out and the good one keeps exactly its
/// numbers alone (it had been read, entered the fit, and then failed the whole command when its
/// metrics were computed).
#[test]
fn a_constant_measured_torque_is_refused_naming_the_file() {
    let dir = tmpdir("rig-cli", "constant-torque");
    write_case(&dir, "one", &CASES[0].1);
    let fitted = dir.join("fitted.yaml");
    let o = rig_identify(&dir, &fitted);
    assert!(o.status.success(), "{}", stderr(&o));
    let alone = dir.join("table-one.csv");
    let o = rig_validate(&dir, &alone, &["--params", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same recording twice, as "one" and "dead", the copy's torque channel stuck.
    for f in ["aurora-one-raw-init.csv", "aurora-one-raw-a.csv", "aurora-one-raw-b.csv", "aurora-one-raw-lag.csv"] {
        std::fs::copy(dir.join(f), dir.join(f.replace("one", "dead"))).unwrap();
    }
    for f in ["force-one-raw-init.csv", "force-one-raw.csv"] {
        std::fs::copy(dir.join(f), dir.join(f.replace("one", "dead"))).unwrap();
    }
    edit_rows(&dir.join("force-dead-raw.csv"), |_, c| c[4] = "0.5".into());
    let expected = "error: dead: force-dead-raw.csv: the measured torque (-Mx) is the constant -0.5 over set A";
    let summary = "error: 1 of 2 experiments could not be used and are left out; the outputs hold the other 1";
    let refit = dir.join("refitted.yaml");
    let o = rig_identify(&dir, &refit);
    assert_left_out(&o, expected, summary);
    let strip = |p: &Path| {
        std::fs::read_to_string(p).unwrap().lines().filter(|l| !l.contains("--data")).collect::<Vec<_>>().join("\n")
    };
    assert_eq!(strip(&refit), strip(&fitted));
    let table = dir.join("table.csv");
    let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
    assert_left_out(&o, expected, summary);
    assert_eq!(read_table(&table), read_table(&alone));
    // A channel that moves by rounding only (the torque scaled by 1e-300) is as dead: its set
    // had been scored against a range of 1e-301 N m, nRMSE 3e301 (helper-61).
    std::fs::copy(dir.join("force-one-raw.csv"), dir.join("force-dead-raw.csv")).unwrap();
    edit_rows(&dir.join("force-dead-raw.csv"), |_, c| c[4] = format!("{:e}", c[4].parse::<f64>().unwrap() * 1e-300));
    let tiny = "error: dead: force-dead-raw.csv: the measured torque (-Mx) moves by ";
    let o = rig_validate(&dir, &table, &["--params", &s(&fitted)]);
    assert_left_out(&o, tiny, summary);
    assert!(stderr(&o).contains("less than 1e-6 N m, below any force/torque sensor's resolution"), "{}", stderr(&o));
    assert_eq!(read_table(&table), read_table(&alone));
    edit_rows(&dir.join("force-dead-raw.csv"), |_, c| c[4] = "0.5".into());
    // Alone, it is the command's one error.
    for f in ["one-raw-init", "one-raw-a", "one-raw-b", "one-raw-lag"] {
        std::fs::remove_file(dir.join(format!("aurora-{f}.csv"))).unwrap();
    }
    std::fs::remove_file(dir.join("force-one-raw-init.csv")).unwrap();
    std::fs::remove_file(dir.join("force-one-raw.csv")).unwrap();
    for o in [rig_identify(&dir, &refit), rig_validate(&dir, &table, &["--params", &s(&fitted)])] {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(expected) && !stderr(&o).contains("left out"), "{}", stderr(&o));
    }
}

#[test]
fn rig_recordings_that_cannot_be_right_are_refused_naming_the_file() {
    // A force value the sensor cannot have (the tracker's dropout marker).
    assert_refused(
        "force-marker",
        |d| {
            edit_rows(&d.join("force-one-raw.csv"), |i, c| {
                if i == 100 {
                    c[4] = "-3.7e20".into();
                }
            })
        },
        "force-one-raw.csv:102: error: column `Mx`: `-3.7e20` is not a measured value",
    );
    // A motion set of three rows.
    assert_refused(
        "short-set",
        |d| keep_lines(&d.join("aurora-one-raw-a.csv"), 4),
        "aurora-one-raw-a.csv (set A) has 3 rows; a motion set needs at least 20",
    );
    // A column twice in the header.
    assert_refused(
        "dup-column",
        |d| {
            let p = d.join("aurora-one-raw-init.csv");
            let text = std::fs::read_to_string(&p).unwrap();
            let fixed: Vec<String> =
                text.lines().enumerate().map(|(i, l)| format!("{l},{}", if i == 0 { "s1Rz" } else { "0" })).collect();
            std::fs::write(&p, fixed.join("\n") + "\n").unwrap();
        },
        "aurora-one-raw-init.csv:1: error: column `s1Rz`: the column appears twice",
    );
    // A set B of 0.7 s with no trailing period lies inside the filters' start-up: refused, named.
    assert_refused(
        "set-in-start-up",
        |d| {
            std::fs::remove_file(d.join("aurora-one-raw-lag.csv")).unwrap();
            keep_lines(&d.join("aurora-one-raw-b.csv"), 31);
        },
        "set B (0.725 s) lies within 1.33 s of the tracker recording's end (the filters' start-up there), leaving under 0.5 s of it to score",
    );
    // A trailing comma on the data rows only: the extra field is explained.
    assert_refused(
        "trailing-comma",
        |d| edit_rows(&d.join("aurora-one-raw-init.csv"), |_, c| c.push(String::new())),
        "aurora-one-raw-init.csv:2: error: expected 13 fields, found 14 (a trailing comma on the data rows but not on the header?)",
    );
    // A row written twice, identical, is skipped (the same time with other values is refused).
    let (code, err) = identify_damaged("duplicate-row", |d| {
        let p = d.join("aurora-one-raw-a.csv");
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let doubled: Vec<&str> = lines[..50].iter().chain(&lines[49..]).copied().collect();
        std::fs::write(&p, doubled.join("\n") + "\n").unwrap();
    });
    assert_eq!(code, Some(0), "{err}");
    assert_refused(
        "same-time-other-values",
        |d| {
            edit_rows(&d.join("aurora-one-raw-a.csv"), |i, c| {
                if i == 49 {
                    c[0] = hms(6.0 + 48.0 * 0.025, 3);
                }
            })
        },
        "does not increase",
    );
    // A static start too short for a rest pose (shorter than the static window but not than
    // MIN_STATIC_START_S, the rest pose is its mean: thesis_data_a_short_static_start_...), and
    // no trailing static period to take it from instead.
    assert_refused(
        "short-init",
        |d| {
            keep_lines(&d.join("aurora-one-raw-init.csv"), 3);
            std::fs::remove_file(d.join("aurora-one-raw-lag.csv")).unwrap();
        },
        "aurora-one-raw-init.csv lasts 0.050 s, shorter than the 0.25 s of rest a rest pose needs",
    );
    // With a trailing static period, the rest pose is taken from it, as without a static start
    // (the experiment had been refused: helper-60).
    let (code, err) = identify_damaged("short-init-with-lag", |d| keep_lines(&d.join("aurora-one-raw-init.csv"), 3));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: one: aurora-one-raw-init.csv (the static start) lasts 0.050 s, shorter than the 0.25 s of rest a rest pose needs: the rest pose is the mean over the last 1.000 s of aurora-one-raw-lag.csv"),
        "{err}"
    );
    // A skull sensor that never moves.
    assert_refused(
        "still",
        |d| {
            for part in ["init", "a", "b", "lag"] {
                edit_rows(&d.join(format!("aurora-one-raw-{part}.csv")), |_, c| {
                    for v in &mut c[1..7] {
                        *v = "1.0".into();
                    }
                });
            }
        },
        "sensor1 (the skull) does not move in the aurora-one-raw-*.csv files",
    );
    // Sensor1 lost within set A (6..16 s): for the whole set, refused; for 1.5 s (across a file
    // boundary too, or as rows missing from the file), a warning; for 0.5 s, interpolated quietly.
    let drop_s1 = |d: &Path, part: &str, rows: std::ops::Range<usize>| {
        edit_rows(&d.join(format!("aurora-one-raw-{part}.csv")), |i, c| {
            if rows.contains(&i) {
                for v in &mut c[1..7] {
                    *v = "-3.7e20".into();
                }
            }
        })
    };
    assert_refused(
        "s1-lost-in-a",
        |d| drop_s1(d, "a", 0..400),
        "sensor1 (the skull) is lost for 9.975 s of set A's 9.975 s, longest from 6.000 s to 15.975 s (aurora-one-raw-a.csv: 400 dropped rows): more than 50 % of the set",
    );
    // Force rows missing from most of set B (16..26 s; row i of force-one-raw.csv is at
    // 5.008 + 0.016 i s): two rows of every three from 16.2 to 25.8 s.
    assert_refused(
        "force-rows-mostly-missing",
        |d| drop_rows(&d.join("force-one-raw.csv"), |i| (700..1300).contains(&i) && i % 3 != 0),
        "more than 50 % of the set at 62.5 Hz",
    );
    type Damage = Box<dyn Fn(&Path)>;
    let cases: [(&str, Damage, &str); 9] = [
        (
            "s1-gap-long",
            Box::new(move |d: &Path| drop_s1(d, "a", 100..160)),
            "warning: one: sensor1 (the skull) is lost from 8.500 s to 9.975 s (aurora-one-raw-a.csv: 60 dropped rows) during set A",
        ),
        (
            "s1-gap-from-init",
            Box::new(move |d: &Path| {
                drop_s1(d, "init", 220..240);
                drop_s1(d, "a", 0..30);
            }),
            "warning: one: sensor1 (the skull) is lost from 5.500 s to 6.725 s (aurora-one-raw-init.csv to aurora-one-raw-a.csv: 50 dropped rows) during set A",
        ),
        (
            "s1-rows-missing",
            Box::new(|d: &Path| {
                let path = d.join("aurora-one-raw-a.csv");
                let text = std::fs::read_to_string(&path).unwrap();
                let kept: Vec<&str> =
                    text.lines().enumerate().filter(|(i, _)| !(101..161).contains(i)).map(|(_, l)| l).collect();
                std::fs::write(&path, kept.join("\n") + "\n").unwrap();
            }),
            "warning: one: sensor1 (the skull) is lost from 8.475 s to 10.000 s (aurora-one-raw-a.csv: no rows in between) during set A",
        ),
        // Rows lost where one file ends and the next begins (had passed without a word).
        (
            "s1-rows-missing-at-a-boundary",
            Box::new(|d: &Path| keep_lines(&d.join("aurora-one-raw-a.csv"), 391)),
            "warning: one: sensor1 (the skull) is lost from 15.725 s to 16.000 s (aurora-one-raw-a.csv to aurora-one-raw-b.csv: no rows in between) during set B",
        ),
        // The force clock 2 s behind, outside the ±1 s lag window: the best lag inside it sits
        // on its edge and correlates poorly (which had gone through without a word, then was
        // warned about); the search widens to ±4 s and finds it, and says so.
        (
            "clock-offset",
            Box::new(|d: &Path| {
                for f in ["force-one-raw-init.csv", "force-one-raw.csv"] {
                    edit_rows(&d.join(f), |_, c| {
                        c[0] = hms(gyrodyn_replay::series::parse_hms(&c[0]).unwrap() + 2.0, 4);
                    });
                }
            }),
            "warning: one: the lag +2.229 s lies outside the 1 s search window (`max_lag_s`), where the first search ended on its edge (correlation 0.4888): found by a search within +-4 s (correlation 0.9722)",
        ),
        // Ten force rows missing in set A: filled in, left out of the metrics, and said.
        (
            "force-rows-missing",
            Box::new(|d: &Path| drop_rows(&d.join("force-one-raw.csv"), |i| (100..110).contains(&i))),
            "warning: one: the force recording misses 10 of set A's 624 rows (1.6 %), in one gap from 6.592 s to 6.768 s (force-one-raw.csv: 10 rows missing)",
        ),
        // The force recording stopping 0.5 s before set B's end (16..26 s): set B is scored up to
        // half a second before it stops (the 2 Hz filter's start-up), and that is said.
        (
            "force-stops-in-set-b",
            Box::new(|d: &Path| keep_lines(&d.join("force-one-raw.csv"), 1282)),
            "warning: one: set B is scored and fitted only from 0.50 s before the force recording's end (the evaluation filter's start-up there)",
        ),
        // Five dropped rows pass; twenty (0.5 s, which at a motion peak cost points) are warned.
        ("s1-gap-short", Box::new(move |d: &Path| drop_s1(d, "a", 100..105)), ""),
        (
            "s1-gap-half-second",
            Box::new(move |d: &Path| drop_s1(d, "a", 100..120)),
            "sensor1 (the skull) is lost from 8.500 s to 8.975 s (aurora-one-raw-a.csv: 20 dropped rows) during set A: longer than 0.16 s",
        ),
    ];
    for (tag, damage, expected) in cases {
        let (code, err) = identify_damaged(tag, |d| damage(d));
        assert_eq!(code, Some(0), "{tag}: {err}");
        if expected.is_empty() {
            assert!(!err.contains("sensor1"), "{tag}: {err}");
        } else {
            assert!(err.contains(expected), "{tag}: expected `{expected}` in {err}");
        }
    }
    // Sets A and B swapped: the joined times go backwards; both files are named.
    assert_refused(
        "swapped-sets",
        |d| {
            let (a, b) = (d.join("aurora-one-raw-a.csv"), d.join("aurora-one-raw-b.csv"));
            let (ta, tb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
            std::fs::write(&a, tb).unwrap();
            std::fs::write(&b, ta).unwrap();
        },
        "aurora-one-raw-b.csv:2: error: column `Time`: times overlap: 6 s follows 25.975 s (the last time of ",
    );
    // A force recording that stops inside set B (16..26 s): the set would be scored on its first
    // four seconds alone.
    assert_refused(
        "force-ends-in-b",
        |d| keep_lines(&d.join("force-one-raw.csv"), 938),
        "covers 40 % of set B (aurora-one-raw-b.csv: 16.000..25.975 s)",
    );
    // One that stops three quarters into set B: scored on the covered part, with a warning (73 %
    // at the lag found, 0.23 s; 75 % with the clocks taken as agreeing).
    let (code, err) = identify_damaged("force-ends-late-in-b", |d| keep_lines(&d.join("force-one-raw.csv"), 1158));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: one: the force recording covers 73 % of set B; that set is scored on the covered part"),
        "{err}"
    );
    // Force clock an hour late: no overlap. 1.5 s late: outside the +-1 s window, found by the
    // wider search (it had pinned at the window's edge). 5 s late: beyond that too, proposed
    // by a search within +-8 s and confirmed within 1 s of it (it had pinned at the edge, warned
    // about, with every number wrong).
    for (tag, hour, seconds) in [("clock-1h", "01", 0.0), ("clock-1.5s", "00", 1.5), ("clock-5s", "00", 5.0)] {
        let (code, err) = identify_damaged(tag, |d| {
            for f in ["force-one-raw-init.csv", "force-one-raw.csv"] {
                edit_rows(&d.join(f), |_, c| {
                    let t: Vec<&str> = c[0].split(':').collect();
                    let sec: f64 = t[2].parse::<f64>().unwrap() + seconds;
                    let min: u32 = t[1].parse::<u32>().unwrap() + (sec / 60.0).floor() as u32;
                    c[0] = format!("{hour}:{min:02}:{:06.3}", sec % 60.0);
                })
            }
        });
        if hour == "01" {
            assert_eq!(code, Some(2), "{err}");
            assert!(err.contains("the two clocks do not overlap") && err.contains("force-one-raw.csv"), "{err}");
        } else if seconds < 4.0 {
            assert_eq!(code, Some(0), "{err}");
            assert!(err.contains("warning: one: the lag +1.730 s lies outside the 1 s search window"), "{err}");
            assert!(!err.contains("sits at the edge"), "{err}");
        } else {
            assert_eq!(code, Some(0), "{err}");
            assert!(err.contains("warning: one: the lag +5.226 s lies far outside the 1 s search window"), "{err}");
            assert!(!err.contains("sits at the edge"), "{err}");
        }
    }
}

#[test]
fn outputs_never_overwrite_inputs_and_a_failed_command_leaves_no_partial_output() {
    let d = tmpdir("rig-cli", "clobber");
    write_case(&d, "one", &CASES[0].1);
    let spec = d.join("spec.yaml");
    let spec_text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/single_gyro.yaml")).unwrap();
    std::fs::write(&spec, &spec_text).unwrap();
    let refused = |args: &[&str], expected: &str| {
        let o = gyrodyn(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: expected `{expected}` in {}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{args:?}");
    };
    let (ds, specs) = (s(&d), s(&spec));
    // `gyrodyn rig motion --data D --experiment one EXTRA...`
    let motion = |extra: &[&str]| {
        let mut args = vec!["rig", "motion", "--data", ds.as_str(), "--experiment", "one"];
        args.extend_from_slice(extra);
        gyrodyn(&args)
    };
    // The spec as the params output.
    refused(
        &["rig", "identify", &specs, "--data", &ds, "--output", &specs],
        &format!("error: --output {specs} is also the input spec ({specs}): refusing to overwrite it"),
    );
    assert_eq!(std::fs::read_to_string(&spec).unwrap(), spec_text, "the spec is untouched");
    // A recording as the output, named another way (through `.`).
    let rec = d.join("aurora-one-raw-a.csv");
    let rec_text = std::fs::read_to_string(&rec).unwrap();
    let dotted = s(&d.join(".").join("aurora-one-raw-a.csv"));
    refused(&["rig", "identify", &specs, "--data", &ds, "--output", &dotted], "is also the input recording");
    assert_eq!(std::fs::read_to_string(&rec).unwrap(), rec_text);
    // The params file as the table.
    let fitted = d.join("fitted.yaml");
    let o = gyrodyn(&["rig", "identify", &specs, "--data", &ds, "--output", &s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fitted_text = std::fs::read_to_string(&fitted).unwrap();
    let f = s(&fitted);
    refused(&["rig", "validate", &specs, "--data", &ds, "--params", &f, "--table", &f], "is also the input --params");
    assert_eq!(std::fs::read_to_string(&fitted).unwrap(), fitted_text);
    // The params file as a series file (`--series DIR` writes DIR/<exp>.csv), and a file as --series.
    let sdir = d.join("series");
    std::fs::create_dir_all(&sdir).unwrap();
    let as_series = sdir.join("one.csv");
    std::fs::write(&as_series, &fitted_text).unwrap();
    let (t, ps, ss, recs) = (s(&d.join("t.csv")), s(&as_series), s(&sdir), s(&rec));
    let series_args = [&specs, "--data", &ds, "--table", &t, "--series"];
    refused(&[&["rig", "validate"][..], &series_args, &[&ss, "--params", &ps]].concat(), "error: --series");
    assert_eq!(std::fs::read_to_string(&as_series).unwrap(), fitted_text);
    refused(&[&["rig", "validate"][..], &series_args, &[&recs, "--params", &f]].concat(), "is a file, not a directory");
    // Checked before any work: with --plots too, no plot is written; a directory under a file.
    let pl = s(&d.join("pl"));
    refused(
        &[&["rig", "validate"][..], &series_args, &[&recs, "--params", &f, "--plots", &pl]].concat(),
        "is a file, not a directory",
    );
    assert!(!d.join("pl").exists(), "plots written before the refusal");
    let under = s(&rec.join("sub"));
    refused(&[&["rig", "validate"][..], &series_args, &[&under, "--params", &f]].concat(), "is under the file");
    // The table inside a series directory that does not exist yet, spelled two ways.
    let fresh = d.join("fresh");
    let (fresh_dotted, fresh_table) = (s(&d.join(".").join("fresh")), s(&fresh.join("one.csv")));
    refused(
        &["rig", "validate", &specs, "--data", &ds, "--params", &f, "--table", &fresh_table, "--series", &fresh_dotted],
        "is also the output --table",
    );
    assert!(!fresh.exists());
    assert!(!d.join("t.csv").exists(), "no table when the series cannot be written");
    // A filter the recordings' rate cannot carry is reported at its key in the params file.
    let bad = d.join("bad-filter.yaml");
    let line = fitted_text.lines().position(|l| l.trim_start().starts_with("phi_filter:")).unwrap() + 1;
    let edited: String = fitted_text
        .lines()
        .map(
            |l| if l.trim_start().starts_with("phi_filter:") { "    phi_filter: {order: 6, cutoff_hz: 30}" } else { l },
        )
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&bad, edited).unwrap();
    refused(
        &["rig", "validate", &specs, "--data", &ds, "--params", &s(&bad), "--table", &s(&d.join("t.csv"))],
        &format!(
            "bad-filter.yaml:{line}:17: error: at `rig.pipeline.phi_filter`: pipeline setting `phi_filter` (order 6, cutoff 30 Hz) at 40 Hz sampling: cutoff must be in (0, fs/2) = (0, 20) Hz, got 30 (in experiment one)"
        ),
    );
    // Two outputs on one path.
    let m = s(&d.join("m.csv"));
    refused(
        &["rig", "motion", "--data", &ds, "--experiment", "one", "--output", &m, "--torque", &m],
        "error: --torque",
    );
    // A torque output in a missing directory: neither file is written.
    let missing = s(&d.join("no-such-dir").join("t.csv"));
    let o = motion(&["--output", &m, "--torque", &missing]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert!(!d.join("m.csv").exists(), "no partial output");
    // The second output fails (a directory) after the first was staged: the first file's old
    // content stays, through a symlink too, and no temporary file is left behind.
    std::fs::write(d.join("old.csv"), "keep\n").unwrap();
    std::os::unix::fs::symlink(d.join("old.csv"), d.join("link.csv")).unwrap();
    std::fs::create_dir_all(d.join("adir")).unwrap();
    for out in ["old.csv", "link.csv"] {
        let o = motion(&["--output", &s(&d.join(out)), "--torque", &s(&d.join("adir"))]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(d.join("old.csv")).unwrap(), "keep\n", "{out}");
        assert!(d.join("link.csv").is_symlink());
    }
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Written through the symlink when everything succeeds.
    let o = motion(&["--output", &s(&d.join("link.csv"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("link.csv").is_symlink());
    assert!(std::fs::read_to_string(d.join("old.csv")).unwrap().starts_with("time,phi"));
    // Special files are no collision; a hard link to a recording is.
    let o = motion(&["--output", "/dev/null", "--torque", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::hard_link(d.join("aurora-one-raw-b.csv"), d.join("hard.csv")).unwrap();
    refused(
        &["rig", "motion", "--data", &ds, "--experiment", "one", "--output", &s(&d.join("hard.csv"))],
        "is also the input recording",
    );
    // A file in --data that is not a recording may be rewritten on every run.
    for _ in 0..2 {
        let o = motion(&["--output", &s(&d.join("force-one-motion.csv"))]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
}
