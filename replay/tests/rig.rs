//! Tests of the rig readers (good and bad files), the kinematics on synthetic rigid motion, the
//! SVG plot, and the whole pipeline on a synthetic experiment written in the rig's file formats.

use std::path::{Path, PathBuf};

use gyrodyn_replay::Error;
use gyrodyn_replay::kinematics::{
    angle_about_axis, euler_zyx_deg, fit_circle_about_axis, fit_rotation_axis, observability, relative_angle,
    rotate_about, sensor_axis, unwrap,
};
use gyrodyn_replay::pipeline::{PipelineConfig, Regressor, Replay, fit_with_lags, kinematics, predict_experiment};
use gyrodyn_replay::plot::{TorquePlot, ticks};
use gyrodyn_replay::rig::{Experiment, MotionSet, read_ati, read_aurora};
use gyrodyn_tests::scratch::Scratch;
use nalgebra::{Matrix3, Vector3};

#[path = "support/rig_files.rs"]
#[allow(dead_code)]
mod rig_files;
use rig_files::{ATI_HEADER, AURORA_HEADER, euler_of, frame_with_axis, hms};

/// A fresh scratch directory `gyrodyn-replay-<name>-XXXXXX`, removed when dropped.
fn tmpdir(name: &str) -> Scratch {
    Scratch::new(&format!("replay-{name}"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn csv_error(e: Error) -> (usize, String, String) {
    match e {
        Error::Csv { row, column, message, .. } => (row, column, message),
        other => panic!("expected a CSV error, got {other}"),
    }
}

#[test]
fn reads_aurora_and_counts_dropouts() {
    let d = tmpdir("aurora-ok");
    let text = format!(
        "{AURORA_HEADER}\n00:00:00.000,1,2,3,4,5,6,7,8,9,10,11,12\n00:00:00.025,1,2,3,4,5,6,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20\n00:00:00.050,1,2,3,4,5,,7,8,9,10,11,12\n"
    );
    let r = read_aurora(write(&d, "a.csv", &text)).unwrap();
    assert_eq!(r.time, vec![0.0, 0.025, 0.05]);
    assert_eq!(r.s1.tx, vec![4.0, 4.0, 4.0]);
    assert_eq!(r.s2.dropout_rows(0..3), 1);
    assert_eq!(r.s1.dropout_rows(0..3), 1, "an empty field is a dropout");
    // Columns in another order are found by name.
    let swapped =
        "s1Ry,Time,s1Rz,s1Rx,s1Tx,s1Ty,s1Tz,s2Rz,s2Ry,s2Rx,s2Tx,s2Ty,s2Tz\n2,00:00:01.000,1,3,4,5,6,7,8,9,10,11,12\n";
    let r = read_aurora(write(&d, "b.csv", swapped)).unwrap();
    assert_eq!((r.time[0], r.s1.rz[0], r.s1.ry[0]), (1.0, 1.0, 2.0));
}

#[test]
fn an_aurora_file_without_sensor2_columns_reads_sensor2_as_never_reported() {
    let d = tmpdir("aurora-no-s2");
    let text = "Time,s1Rz,s1Ry,s1Rx,s1Tx,s1Ty,s1Tz\n00:00:00.000,1,2,3,4,5,6\n00:00:00.025,1,2,3,4,5,7\n";
    let r = read_aurora(write(&d, "a.csv", text)).unwrap();
    assert_eq!(r.s1.tz, vec![6.0, 7.0]);
    assert_eq!(r.s2.len(), 2);
    assert_eq!(r.s2.dropout_rows(0..2), 2, "every sensor2 sample is a dropout");
    // Only some of sensor2's columns: the first missing one is named.
    let (row, col, msg) = csv_error(
        read_aurora(write(&d, "b.csv", "Time,s1Rz,s1Ry,s1Rx,s1Tx,s1Ty,s1Tz,s2Rz,s2Ry\n00:00:00.000,1,2,3,4,5,6,7,8\n"))
            .unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (1, "s2Rx"), "{msg}");
    // Sensor2's columns in the wrong case are a misspelling, not an absent sensor.
    let (row, col, _) = csv_error(
        read_aurora(write(
            &d,
            "d.csv",
            "Time,s1Rz,s1Ry,s1Rx,s1Tx,s1Ty,s1Tz,S2Rz,S2Ry,S2Rx,S2Tx,S2Ty,S2Tz\n00:00:00.000,1,2,3,4,5,6,7,8,9,10,11,12\n",
        ))
        .unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (1, "s2Rz"));
    // Sensor1's columns are never optional.
    let (row, col, _) = csv_error(
        read_aurora(write(&d, "c.csv", "Time,s2Rz,s2Ry,s2Rx,s2Tx,s2Ty,s2Tz\n00:00:00.000,1,2,3,4,5,6\n")).unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (1, "s1Rz"));
}

#[test]
fn bad_aurora_files_name_file_row_and_column() {
    let d = tmpdir("aurora-bad");
    let (row, col, msg) = csv_error(
        read_aurora(write(
            &d,
            "x.csv",
            &format!(
                "{AURORA_HEADER}\n00:00:00.000,1,2,3,4,5,6,7,8,9,10,11,12\n00:00:00.025,1,2,3,4,abc,6,7,8,9,10,11,12\n"
            ),
        ))
        .unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (3, "s1Ty"), "{msg}");
    let (row, col, _) = csv_error(read_aurora(write(&d, "y.csv", "Time,s1Rz\n00:00:00.000,1\n")).unwrap_err());
    assert_eq!((row, col.as_str()), (1, "s1Ry"));
    let (row, col, _) = csv_error(
        read_aurora(write(
            &d,
            "z.csv",
            &format!(
                "{AURORA_HEADER}\n00:00:01.000,1,2,3,4,5,6,7,8,9,10,11,12\n00:00:00.500,1,2,3,4,5,6,7,8,9,10,11,12\n"
            ),
        ))
        .unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (3, "Time"));
    let (row, _, msg) =
        csv_error(read_aurora(write(&d, "w.csv", &format!("{AURORA_HEADER}\n00:00:01.000,1,2,3\n"))).unwrap_err());
    assert_eq!(row, 2, "{msg}");
    let (row, col, _) = csv_error(
        read_aurora(write(&d, "t.csv", &format!("{AURORA_HEADER}\nnoon,1,2,3,4,5,6,7,8,9,10,11,12\n"))).unwrap_err(),
    );
    assert_eq!((row, col.as_str()), (2, "Time"));
    // What a spreadsheet may save: semicolons, UTF-16, a stray Latin-1 byte.
    let (row, _, msg) =
        csv_error(read_ati(write(&d, "semi.csv", "Time;Fx;Fy;Fz;Mx;My;Mz\n00:00:00.0000;1;2;3;4;5;6\n")).unwrap_err());
    assert!(row == 1 && msg.contains("the file looks semicolon-separated"), "{msg}");
    let utf16 = d.join("utf16.csv");
    std::fs::write(&utf16, b"\xff\xfeT\x00i\x00m\x00e\x00").unwrap();
    let (_, _, msg) = csv_error(read_ati(&utf16).unwrap_err());
    assert!(msg.contains("not valid UTF-8 text"), "{msg}");
    let latin1 = d.join("latin1.csv");
    let mut bytes = format!("{ATI_HEADER}\n00:00:00.0000,1,2,3,4,5,6\n00:00:00.0160,1,2,3,4,5,6 ").into_bytes();
    bytes.extend_from_slice(b"\xb0\n"); // a degree sign in Latin-1
    std::fs::write(&latin1, bytes).unwrap();
    let (row, _, msg) = csv_error(read_ati(&latin1).unwrap_err());
    assert!(row == 3 && msg.contains("not valid UTF-8 text"), "row {row}: {msg}");
    assert!(matches!(read_aurora(write(&d, "e.csv", "")), Err(Error::Csv { row: 1, .. })));
    assert!(matches!(read_aurora(write(&d, "h.csv", &format!("{AURORA_HEADER}\n"))), Err(Error::Csv { .. })));
    assert!(matches!(read_aurora(d.join("missing.csv")), Err(Error::Io { .. })));
    let msg = read_aurora(write(&d, "v.csv", &format!("{AURORA_HEADER}\n00:00:00.000,1,2,3,4,x,6,7,8,9,10,11,12\n")))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("v.csv") && msg.contains("row 2") && msg.contains("s1Ty"), "{msg}");
}

#[test]
fn reads_ati_and_rejects_bad_values() {
    let d = tmpdir("ati");
    let r = read_ati(write(
        &d,
        "f.csv",
        &format!("{ATI_HEADER}\n00:00:00.0000,1,2,3,0.5,5,6\n00:00:00.0160,1,2,3,-0.25,5,6\n"),
    ))
    .unwrap();
    assert_eq!(r.time, vec![0.0, 0.016]);
    assert_eq!(r.lateral_torque(), vec![-0.5, 0.25]);
    let (row, col, _) =
        csv_error(read_ati(write(&d, "g.csv", &format!("{ATI_HEADER}\n00:00:00.0000,1,2,3,,5,6\n"))).unwrap_err());
    assert_eq!((row, col.as_str()), (2, "Mx"), "an empty force value is an error");
    let (row, col, _) =
        csv_error(read_ati(write(&d, "h.csv", &format!("{ATI_HEADER}\n00:00:00.0000,1,2,3,nan,5,6\n"))).unwrap_err());
    assert_eq!((row, col.as_str()), (2, "Mx"));
}

/// A value written non-zero but below the smallest double (`1e-400`) is an error in either rig
/// file, naming the file, row and column, not read as 0; one beyond the largest is an error in a
/// force file and a dropout in a tracker file; a subnormal reads as itself.
#[test]
fn rig_values_beyond_a_double_are_refused_or_dropouts() {
    let d = tmpdir("rig-range");
    let aurora = |v: &str| {
        format!("{AURORA_HEADER}\n00:00:00.000,1,2,3,4,5,6,7,8,9,10,11,12\n00:00:00.025,1,2,3,{v},5,6,7,8,9,10,11,12\n")
    };
    let e = read_aurora(write(&d, "a.csv", &aurora("-1e-400"))).unwrap_err().to_string();
    assert!(e.contains("a.csv") && e.contains("row 3, column s1Tx"), "{e}");
    assert!(e.contains("`-1e-400` is not zero but is below the smallest 64-bit float (4.9e-324"), "{e}");
    let ati = |v: &str| format!("{ATI_HEADER}\n00:00:00.0000,1,2,3,0.5,5,6\n00:00:00.0160,1,2,3,{v},5,6\n");
    let (row, col, msg) = csv_error(read_ati(write(&d, "f.csv", &ati("3e-330"))).unwrap_err());
    assert_eq!((row, col.as_str()), (3, "Mx"));
    assert!(
        msg.contains("`3e-330` is not zero but is below the smallest 64-bit float") && msg.contains("units"),
        "{msg}"
    );
    let (row, col, msg) = csv_error(read_ati(write(&d, "g.csv", &ati("1e400"))).unwrap_err());
    assert_eq!((row, col.as_str()), (3, "Mx"));
    assert!(msg.contains("`1e400` is beyond the largest 64-bit float (1.8e308)"), "{msg}");
    // A subnormal is read as it parses, a zero as zero; in a tracker file 1e400 is a dropout.
    assert_eq!(read_ati(write(&d, "h.csv", &ati("-1e-320"))).unwrap().lateral_torque()[1], 1e-320);
    assert_eq!(read_ati(write(&d, "i.csv", &ati("0e-400"))).unwrap().lateral_torque()[1], 0.0);
    let r = read_aurora(write(&d, "b.csv", &aurora("1e400"))).unwrap();
    assert_eq!(r.s1.dropout_rows(0..2), 1);
}

#[test]
fn euler_angles_and_coil_axis() {
    let r = euler_zyx_deg(30.0, -20.0, 110.0);
    assert!((r.determinant() - 1.0).abs() < 1e-12);
    assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
    let (a, b, c) = euler_of(&r);
    assert!((a - 30.0).abs() < 1e-9 && (b + 20.0).abs() < 1e-9 && (c - 110.0).abs() < 1e-9);
    let u = sensor_axis(30.0, -20.0, 110.0);
    assert!((u - r.column(2)).norm() < 1e-15);
    // Rz alone does not move the z axis.
    assert!((sensor_axis(77.0, 0.0, 0.0) - Vector3::z()).norm() < 1e-15);
}

#[test]
fn rigid_rotation_gives_axis_angle_and_circle() {
    let n = Vector3::new(0.05, 1.0, -0.08).normalize();
    let c = Vector3::new(0.3, 0.0, -0.2);
    let radial = (Vector3::new(-1.0, 0.0, 0.1) - n * n.dot(&Vector3::new(-1.0, 0.0, 0.1))).normalize();
    let p0 = c + radial * 0.2;
    let u0 = Vector3::new(-0.2, 0.27, -0.93).normalize();
    let phi: Vec<f64> = (0..400).map(|i| 0.25 * (i as f64 * 0.03).sin()).collect();
    let u: Vec<_> = phi.iter().map(|a| rotate_about(&n, *a, &u0)).collect();
    let p: Vec<_> = phi.iter().map(|a| c + rotate_about(&n, *a, &(p0 - c))).collect();
    let fit = fit_rotation_axis(&u, &p, &Vector3::y()).unwrap();
    assert!(fit.axis.dot(&n) > 1.0 - 1e-12, "axis {:?}", fit.axis);
    let got = angle_about_axis(&fit.axis, &u, &u0).unwrap();
    for (g, w) in got.iter().zip(&phi) {
        assert!((g - w).abs() < 1e-9);
    }
    let circle = fit_circle_about_axis(&fit.axis, &p, &got).unwrap();
    assert!((circle.radius - 0.2).abs() < 1e-9);
    assert!(circle.rms < 1e-9 && circle.axial_rms < 1e-9);
    assert!(circle.radial.dot(&radial) > 1.0 - 1e-9);
    // The centre lies on the axis line through c.
    let off = circle.center - c;
    assert!((off - n * n.dot(&off)).norm() < 1e-9);
    // Opposite hint, opposite axis and angles.
    let fit2 = fit_rotation_axis(&u, &p, &-Vector3::y()).unwrap();
    assert!(fit2.axis.dot(&n) < -1.0 + 1e-12);
    // Parallel tangents are refused.
    assert!(fit_rotation_axis(&p, &p, &Vector3::y()).is_err());
}

#[test]
fn relative_angle_recovers_a_second_joint() {
    let n = Vector3::new(0.0, 1.0, 0.0);
    let g = Vector3::new(0.0, 0.0, 1.0); // head-fixed axis, perpendicular to n
    let u2_0 = Vector3::new(0.6, 0.3, 0.2).normalize();
    let phi: Vec<f64> = (0..200).map(|i| 0.2 * (i as f64 * 0.05).sin()).collect();
    let alpha: Vec<f64> = (0..200).map(|i| 0.1 * (i as f64 * 0.11).cos() - 0.1).collect();
    let u2: Vec<_> = phi.iter().zip(&alpha).map(|(p, a)| rotate_about(&n, *p, &rotate_about(&g, *a, &u2_0))).collect();
    let got = relative_angle(&n, &phi, &u2, &g, &u2_0).unwrap();
    for (x, w) in got.iter().zip(&alpha) {
        assert!((x - w).abs() < 1e-9);
    }
    assert!((observability(&g, &g)).abs() < 1e-15);
    assert!((observability(&Vector3::x(), &g) - 1.0).abs() < 1e-15);
    let w = unwrap(&[3.0, -3.0, 3.1]);
    assert!((w[1] - (-3.0 + std::f64::consts::TAU)).abs() < 1e-12 && (w[2] - 3.1).abs() < 1e-12);
}

#[test]
fn svg_plot_has_panels_lines_and_escaped_title() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let m: Vec<f64> = t.iter().map(|x| x.sin()).collect();
    let p: Vec<f64> = t.iter().map(|x| 1.1 * x.sin()).collect();
    let e: Vec<f64> = p.iter().zip(&m).map(|(a, b)| a - b).collect();
    let mut plot = TorquePlot::torque("exp <1> & co", &t, &m, &p, &e);
    plot.spans = vec![(1.0, 4.0, "set A")];
    let svg = plot.to_svg().unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<path").count(), 3);
    assert!(svg.contains("exp &lt;1&gt; &amp; co"));
    assert!(svg.contains("set A") && svg.contains("time (s)") && svg.contains("torque (N m)"));
    let short = [0.0];
    assert!(TorquePlot::torque("x", &t, &m, &p, &short).to_svg().is_err());
    assert_eq!(ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
    assert!(ticks(1.0, 1.0, 5).is_empty());
}

/// The synthetic head angle: static, three positive bumps (set A), three negative (set B).
fn synthetic_phi(t: f64) -> f64 {
    let bump = |s: f64| (std::f64::consts::PI * s / (10.0 / 3.0)).sin().powi(2);
    if (6.0..16.0).contains(&t) {
        0.2 * bump(t - 6.0)
    } else if (16.0..26.0).contains(&t) {
        -0.15 * bump(t - 16.0)
    } else {
        0.0
    }
}

fn synthetic_phi_ddot(t: f64) -> f64 {
    // phi = A sin^2(w s) = A (1 - cos 2ws)/2 -> phi_ddot = 2 A w^2 cos(2 w s)
    let w = std::f64::consts::PI / (10.0 / 3.0);
    if (6.0..16.0).contains(&t) {
        2.0 * 0.2 * w * w * (2.0 * w * (t - 6.0)).cos()
    } else if (16.0..26.0).contains(&t) {
        -2.0 * 0.15 * w * w * (2.0 * w * (t - 16.0)).cos()
    } else {
        0.0
    }
}

/// Writes a synthetic experiment `syn` in the rig's formats; the torque is
/// `3 sin(phi) - 0.05 phi_ddot + 0.02`, delayed by `lag` on the force clock.
fn write_synthetic(dir: &Path, lag: f64, sensor2: bool) {
    let n = Vector3::new(0.05, 1.0, -0.08).normalize();
    let c = Vector3::new(0.3, 0.0, -0.2);
    let radial = (Vector3::new(-1.0, 0.0, 0.1) - n * n.dot(&Vector3::new(-1.0, 0.0, 0.1))).normalize();
    let p1 = c + radial * 0.2;
    let p2 = c + radial * 0.4 + Vector3::new(0.0, 0.06, 0.0);
    let r1 = frame_with_axis(&Vector3::new(-0.2, 0.27, -0.93));
    let r2 = frame_with_axis(&Vector3::new(0.14, -0.04, 0.97));
    let parts = [("init", 0.0, 6.0), ("a", 6.0, 16.0), ("b", 16.0, 26.0), ("lag", 26.0, 30.0)];
    let mut k = 0usize;
    for (name, t0, t1) in parts {
        let mut s = format!("{AURORA_HEADER}\n");
        while (k as f64) * 0.025 < t1 - 1e-9 {
            let t = k as f64 * 0.025;
            if t >= t0 - 1e-9 {
                let ph = synthetic_phi(t);
                let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(n), ph);
                let (a1, b1, c1) = euler_of(&(rot.matrix() * r1));
                let (a2, b2, c2) = euler_of(&(rot.matrix() * r2));
                let q1 = (c + rot * (p1 - c)) * 1e3;
                let q2 = (c + rot * (p2 - c)) * 1e3;
                let drop = !sensor2 || (name == "b" && k.is_multiple_of(20));
                let s2 = if drop {
                    "-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20,-3.7E+20".to_string()
                } else {
                    format!("{a2},{b2},{c2},{},{},{}", q2.x, q2.y, q2.z)
                };
                s.push_str(&format!("{},{a1},{b1},{c1},{},{},{},{s2}\n", hms(t, 3), q1.x, q1.y, q1.z));
            }
            k += 1;
        }
        std::fs::write(dir.join(format!("aurora-syn-raw-{name}.csv")), s).unwrap();
    }
    for (name, t0, t1) in [("raw-init", 0.0, 5.0), ("raw", 5.0, 30.5)] {
        let mut s = format!("{ATI_HEADER}\n");
        let mut i = (t0 / 0.016f64).round() as usize;
        while (i as f64) * 0.016 < t1 - 1e-9 {
            let t = i as f64 * 0.016;
            let tm = t - lag;
            let tau = 3.0 * synthetic_phi(tm).sin() - 0.05 * synthetic_phi_ddot(tm) + 0.02;
            s.push_str(&format!("{},0,0,0,{},0,0\n", hms(t, 4), -tau));
            i += 1;
        }
        std::fs::write(dir.join(format!("force-syn-{name}.csv")), s).unwrap();
    }
}

#[test]
fn pipeline_recovers_a_synthetic_experiment() {
    let d = tmpdir("synthetic");
    let lag = 0.23;
    write_synthetic(&d, lag, true);
    let exp = Experiment::load(&d, "syn").unwrap();
    assert_eq!(exp.parts[1].len(), 400);
    assert_eq!(exp.dropouts(2), (0, 20));
    assert_eq!(exp.set_span(MotionSet::A), (6.0, 15.975));
    // The synthetic board axis points along +y; sign phi accordingly.
    let cfg = PipelineConfig { axis_hint: [0.0, 1.0, 0.0], ..PipelineConfig::default() };
    let kin = kinematics(&exp, &cfg).unwrap();
    let n = Vector3::new(0.05, 1.0, -0.08).normalize();
    assert!(kin.axis.axis.dot(&n) > 0.99999, "axis {:?}", kin.axis.axis);
    assert!((kin.circle.radius - 0.2).abs() < 2e-4, "radius {}", kin.circle.radius);
    assert!(kin.cage_roll.iter().all(|v| v.abs() < 2e-3), "the cage is rigid here");
    for (i, t) in kin.time.iter().enumerate().filter(|(i, _)| i % 7 == 0) {
        assert!((kin.phi[i] - synthetic_phi(*t)).abs() < 2e-3, "phi at {t}");
    }
    let replay = Replay::new(&exp, &cfg).unwrap();
    assert!((replay.initial_lag.seconds - lag).abs() < 0.01, "initial lag {}", replay.initial_lag.seconds);
    let regs = [Regressor::SinPhi, Regressor::PhiDdot];
    let fit = fit_with_lags(&[&replay], &regs, &cfg).unwrap();
    assert!((fit.lags[0] - lag).abs() < 0.005, "refined lag {}", fit.lags[0]);
    assert!((fit.groups()[0] - 3.0).abs() < 0.02, "sin coefficient {}", fit.groups()[0]);
    assert!((fit.groups()[1] + 0.05).abs() < 0.005, "phi_ddot coefficient {}", fit.groups()[1]);
    let (l, off, _pred, sets) = predict_experiment(&replay, &regs, &[3.0, -0.05], &cfg).unwrap();
    assert!((l - lag).abs() < 0.005);
    assert!((off.mean - 0.02).abs() < 2e-3, "offset {}", off.mean);
    for s in sets {
        assert!(s.nrmse_2hz < 0.01 && s.nrmse_raw < 0.01, "{s:?}");
    }
}

#[test]
fn a_missing_cage_sensor_leaves_the_cage_signals_at_zero() {
    let d = tmpdir("synthetic-no-s2");
    write_synthetic(&d, 0.1, false);
    let exp = Experiment::load(&d, "syn").unwrap();
    let cfg = PipelineConfig { axis_hint: [0.0, 1.0, 0.0], ..PipelineConfig::default() };
    let kin = kinematics(&exp, &cfg).unwrap();
    assert!(!kin.sensor2_available);
    assert!(kin.cage_roll.iter().chain(&kin.cage_roll_lag).chain(&kin.alpha).all(|v| *v == 0.0));
    assert_eq!(kin.dropouts.1, exp.aurora.time.len());
    let replay = Replay::new(&exp, &cfg).unwrap();
    assert!((replay.initial_lag.seconds - 0.1).abs() < 0.01);
    // The same recording exported without sensor2's columns gives the same kinematics.
    for part in ["init", "a", "b", "lag"] {
        let path = d.join(format!("aurora-syn-raw-{part}.csv"));
        let text = std::fs::read_to_string(&path).unwrap();
        let cut: String = text.lines().map(|l| l.split(',').take(7).collect::<Vec<_>>().join(",") + "\n").collect();
        std::fs::write(&path, cut).unwrap();
    }
    let cut = Experiment::load(&d, "syn").unwrap();
    assert_eq!(cut.aurora.s2.dropout_rows(0..cut.aurora.time.len()), exp.aurora.time.len());
    let kin_cut = kinematics(&cut, &cfg).unwrap();
    assert!(!kin_cut.sensor2_available);
    assert_eq!((kin_cut.phi, kin_cut.dropouts), (kin.phi, kin.dropouts));
}
