//! `gyrodyn replay`, `compare` and `identify` on a synthetic recording with
//! known truth: a motion simulated with the generated model's equations
//! (true parameters differ from the spec's), noise, dropouts, a clock lag and
//! a zeroed-sensor offset; and the error messages of the new inputs.

mod common;

use common::*;
use gyrodyn_deriver::eval::{Evaluator, State};
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_deriver::{Limits, derive_file};
use gyrodyn_tests::random::Rng;
use std::path::PathBuf;

/// C2 ramp from 0 (t <= a) to 1 (t >= b).
fn envelope(t: f64, a: f64, b: f64) -> f64 {
    let x = ((t - a) / (b - a)).clamp(0.0, 1.0);
    x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

/// The true head angle: at rest for 3 s, then two sines.
fn phi(t: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    envelope(t, 3.0, 5.0) * (0.3 * (tau * 0.3 * (t - 3.0)).sin() + 0.08 * (tau * 0.9 * (t - 3.0) + 1.0).sin())
}

/// The true gimbal angle.
fn alpha(t: f64) -> f64 {
    envelope(t, 3.0, 5.0) * 0.2 * (std::f64::consts::TAU * 0.5 * (t - 3.0)).sin()
}

fn d1(f: fn(f64) -> f64, t: f64) -> f64 {
    let h = 1e-4;
    (f(t + h) - f(t - h)) / (2.0 * h)
}

fn d2(f: fn(f64) -> f64, t: f64) -> f64 {
    let h = 1e-3;
    (f(t + h) - 2.0 * f(t) + f(t - h)) / (h * h)
}

const TRUTH: &str = "parameters:\n  z_H: 0.08\n  y_H: 0.004\n  b_phi: 0.01\n";
const LAG: f64 = 0.2;
const OFFSET: f64 = 0.05;

struct Synthetic {
    /// The scratch directory the files are in (removed when the value is dropped).
    dir: Scratch,
    motion: PathBuf,
    measured: PathBuf,
    truth: PathBuf,
    /// True theta of every column (by name) at the true parameters.
    theta: Vec<(String, f64)>,
}

impl Synthetic {
    /// `gyrodyn identify specs/single_gyro.yaml --motion MOTION --measured MEASURED [EXTRA...]`.
    fn identify(&self, extra: &[&str]) -> std::process::Output {
        self.identify_measured(&self.measured, extra)
    }

    /// [`Synthetic::identify`] against another measured file (a damaged copy).
    fn identify_measured(&self, measured: &std::path::Path, extra: &[&str]) -> std::process::Output {
        let (motion, measured) = (s(&self.motion), s(measured));
        let mut args = vec!["identify", "specs/single_gyro.yaml", "--motion", &motion, "--measured", &measured];
        args.extend_from_slice(extra);
        gyrodyn(&args)
    }
}

/// Writes motion.csv (100 Hz, phi and alpha only, noise, dropouts) and
/// measured.csv (62.5 Hz, tau_phi delayed by LAG, offset, noise).
fn synthetic(name: &str) -> Synthetic {
    synthetic_seeded(name, 0x5EED)
}

/// [`synthetic`] with the noise of seed `seed` (independent recordings of the same truth).
fn synthetic_seeded(name: &str, seed: u64) -> Synthetic {
    let dir = tmpdir("replay-cli", name);
    let truth = dir.join("truth.yaml");
    std::fs::write(&truth, TRUTH).unwrap();
    let out = derive_file(&root().join("specs/single_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let mut p = m.param_values();
    for (n, v) in [("z_H", 0.08), ("y_H", 0.004), ("b_phi", 0.01)] {
        p[m.param_index(n).unwrap()] = v;
    }
    let reg = Regressor::new(m, &out.equations);
    let theta: Vec<(String, f64)> = reg.columns.iter().map(|c| c.name.clone()).zip(reg.theta_values(&p)).collect();
    let ev = Evaluator::new(m, &out.derivation.tau, &p);
    let rate = m.coords[2].nominal_rate.unwrap();
    let tau = |t: f64| -> f64 {
        let st = State {
            q: vec![phi(t), alpha(t), rate * t],
            qd: vec![d1(phi, t), d1(alpha, t), rate],
            qdd: vec![d2(phi, t), d2(alpha, t), 0.0],
        };
        ev.eval(&st).unwrap()[0]
    };
    let mut rng = Rng::new(seed);
    let mut motion = String::from("time,phi,alpha\n");
    for i in 0..3000 {
        let t = i as f64 * 0.01;
        let np = rng.uniform(-1.0, 1.0) * 2e-4;
        let na = rng.uniform(-1.0, 1.0) * 2e-4;
        let ph = if i % 97 == 50 { String::new() } else { format!("{:.7}", phi(t) + np) };
        let al = if i % 31 == 7 { "-3.7E+20".to_string() } else { format!("{:.7}", alpha(t) + na) };
        motion += &format!("{t:.2},{ph},{al}\n");
    }
    let mpath = dir.join("motion.csv");
    std::fs::write(&mpath, motion).unwrap();
    let mut meas = String::from("time,tau_phi\n");
    let mut i = 0;
    loop {
        let t = i as f64 * 0.016;
        if t > 29.5 {
            break;
        }
        let v = if t - LAG < 0.0 { tau(0.0) } else { tau(t - LAG) };
        meas += &format!("{t:.3},{:.6}\n", v + OFFSET + rng.uniform(-1.0, 1.0) * 3e-3);
        i += 1;
    }
    let tpath = dir.join("measured.csv");
    std::fs::write(&tpath, meas).unwrap();
    Synthetic { dir, motion: mpath, measured: tpath, truth, theta }
}

/// `tau_phi` from `eval` with the params file `params` at rest at phi = 0.1 rad (only the
/// gravity columns act there).
fn static_tau_phi(dir: &std::path::Path, params: &std::path::Path) -> f64 {
    let states = dir.join("states.csv");
    std::fs::write(
        &states,
        "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0.1,0,0,0,0,0,0,0,0\n",
    )
    .unwrap();
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &s(&states), "--params", &s(params)]);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o).lines().nth(1).unwrap().split(',').next().unwrap().parse().unwrap()
}

fn table(text: &str) -> Vec<Vec<String>> {
    text.lines().filter(|l| !l.starts_with('#')).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

#[test]
fn replay_compare_recover_the_torque_and_the_lag() {
    let syn = synthetic("recover");
    for method in [
        vec!["--derivatives", "butterworth", "--order", "6", "--cutoff", "4"],
        vec!["--derivatives", "savgol", "--window", "41", "--poly", "4"],
    ] {
        let mut args = vec!["replay", "specs/single_gyro.yaml"];
        let (m, t) = (s(&syn.motion), s(&syn.truth));
        args.extend(["--motion", &m, "--params", &t]);
        args.extend(method.iter().copied());
        let o = gyrodyn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("missing value(s) of `phi`"), "dropouts are reported: {}", stderr(&o));
        assert!(stderr(&o).contains("nominal rate"), "{}", stderr(&o));
        // The ends that carry the smoother's start-up, as a window for compare: 4 / cutoff s for
        // the Butterworth, half the 41-sample window for Savitzky-Golay.
        let window = if method[1] == "butterworth" { "--window 1.000:28.990" } else { "--window 0.200:29.790" };
        assert!(stderr(&o).contains(window), "{}", stderr(&o));
        let pred = syn.dir.join(format!("pred-{}.csv", method[1]));
        std::fs::write(&pred, stdout(&o)).unwrap();
        let rows = table(&stdout(&o));
        assert_eq!(rows[0], ["time", "tau_phi", "tau_alpha", "tau_gamma"]);
        assert_eq!(rows.len(), 3001);
        let o = gyrodyn(&[
            "compare",
            "--predicted",
            &s(&pred),
            "--measured",
            &s(&syn.measured),
            "--column",
            "tau_phi",
            "--static",
            "0:2.5",
            "--plot",
            &s(&syn.dir.join("cmp.svg")),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let rows = table(&stdout(&o));
        assert_eq!(
            rows[0],
            ["column", "nrmse_raw", "nrmse_2hz", "max_error", "lag_s", "correlation", "offset", "samples"]
        );
        let v: Vec<f64> = rows[1][1..].iter().map(|x| x.parse().unwrap()).collect();
        let (raw, f2, lag, offset) = (v[0], v[1], v[3], v[5]);
        assert!((lag - LAG).abs() < 0.01, "{method:?}: lag {lag}");
        assert!((offset - OFFSET).abs() < 0.01, "{method:?}: offset {offset}");
        assert!(f2 < 0.01, "{method:?}: nrmse_2hz {f2}");
        assert!(raw < 0.02, "{method:?}: nrmse_raw {raw}");
        let svg = std::fs::read_to_string(syn.dir.join("cmp.svg")).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("lag"));
        // With --window the plot shows that span: a sixth of the points for 5 s of 29.5.
        let points =
            |svg: &str| svg.split("<path d=\"M").nth(1).unwrap().split('"').next().unwrap().matches('L').count();
        let windowed = syn.dir.join("cmp-window.svg");
        let (pr, me, wp) = (s(&pred), s(&syn.measured), s(&windowed));
        let o = gyrodyn(&["compare", "--predicted", &pr, "--measured", &me, "--window", "5:10", "--plot", &wp]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (all, part) = (points(&svg), points(&std::fs::read_to_string(&windowed).unwrap()));
        assert!((part as f64 / all as f64 - 5.0 / 29.5).abs() < 0.02, "{part} of {all} points");
    }
}

/// A measured spin angle (a ramp of 1194 rad/s, 35,800 rad over the file) gives the same
/// torques as the spec's nominal rate inside the window `replay` recommends: the derivative
/// filter's start-up scales with the slope at the ends, so the filter sees the signal less its
/// line (before, the ramp left 4 rad/s^2 in gamma_ddot 1 s inside the ends, and tau_gamma was
/// wrong by 2.5 times its size).
#[test]
fn a_measured_spin_ramp_is_differentiated_without_start_up_error() {
    let syn = synthetic("spin-ramp");
    let out = derive_file(&root().join("specs/single_gyro.yaml"), &Limits::default()).unwrap();
    let rate = out.derivation.model.coords[2].nominal_rate.unwrap();
    let text = std::fs::read_to_string(&syn.motion).unwrap();
    let mut with = String::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 {
            with += &format!("{l},gamma\n");
        } else {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap();
            with += &format!("{l},{:.6}\n", rate * t);
        }
    }
    let spin = syn.dir.join("spin.csv");
    std::fs::write(&spin, with).unwrap();
    let run = |motion: &PathBuf| -> Vec<Vec<f64>> {
        let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(motion)]);
        assert!(o.status.success(), "{}", stderr(&o));
        table(&stdout(&o))[1..].iter().map(|r| r.iter().map(|x| x.parse().unwrap()).collect()).collect()
    };
    let (a, b) = (run(&spin), run(&syn.motion));
    let inside = |r: &&Vec<f64>| r[0] >= 1.0 && r[0] <= 28.99;
    let peak = b.iter().filter(inside).map(|r| r[3].abs()).fold(0.0, f64::max);
    let worst = a.iter().zip(&b).filter(|(r, _)| inside(r)).map(|(x, y)| (x[3] - y[3]).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-3 * peak, "tau_gamma differs by {worst:e} against a peak of {peak:e}");
}

/// A motion at rest at two levels keeps its ends at rest: the detrending matches value and slope
/// at each end (a single least-squares line had given the rest a slope, 0.016 N m of error in the
/// last second where there had been none).
#[test]
fn a_motion_at_rest_at_both_ends_stays_at_rest_there() {
    let dir = tmpdir("replay-cli", "rest-ends");
    let mut text = String::from("time,phi,alpha\n");
    for i in 0..1000 {
        let t = i as f64 * 0.01;
        text += &format!("{t:.2},{:.10},0\n", 0.3 * envelope(t, 2.0, 4.0));
    }
    let p = dir.join("step.csv");
    std::fs::write(&p, text).unwrap();
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&p)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = derive_file(&root().join("specs/single_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let ev = Evaluator::new(m, &out.derivation.tau, &m.param_values());
    let rate = m.coords[2].nominal_rate.unwrap();
    let at_rest = ev.eval(&State { q: vec![0.3, 0.0, 0.0], qd: vec![0.0, 0.0, rate], qdd: vec![0.0; 3] }).unwrap()[0];
    let rows = table(&stdout(&o));
    let worst = rows[1..]
        .iter()
        .map(|r| (r[0].parse::<f64>().unwrap(), r[1].parse::<f64>().unwrap()))
        .filter(|(t, _)| *t >= 9.0)
        .map(|(_, tau)| (tau - at_rest).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "tau_phi off by {worst:e} in the last second (at rest: {at_rest})");
}

/// A rate column without its coordinate is used when the coordinate's value does not enter the
/// torques (a symmetric wheel's spin angle; it had been replaced by the spec's nominal rate
/// without a word) and refused when it does (the head angle, through gravity).
#[test]
fn a_rate_without_its_coordinate_is_used_only_where_the_angle_does_not_matter() {
    let dir = tmpdir("replay-cli", "rate-alone");
    let (mut spin, mut head) = (String::from("time,phi,alpha,gamma_dot\n"), String::from("time,phi_dot,alpha\n"));
    for i in 0..500 {
        let t = i as f64 * 0.01;
        spin += &format!("{t:.2},{:.6},{:.6},1000\n", phi(t + 4.0), alpha(t + 4.0));
        head += &format!("{t:.2},{:.6},{:.6}\n", d1(phi, t + 4.0), alpha(t + 4.0));
    }
    let (sp, hp) = (dir.join("spin.csv"), dir.join("head.csv"));
    std::fs::write(&sp, spin).unwrap();
    std::fs::write(&hp, head).unwrap();
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&sp), "--with-states"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("the given `gamma_dot` is used"), "{}", stderr(&o));
    let rows = table(&stdout(&o));
    let k = rows[0].iter().position(|c| c == "gamma_dot").unwrap();
    assert!(rows[1..].iter().all(|r| r[k].parse::<f64>().unwrap() == 1000.0), "{:?}", &rows[1]);
    // Without smoothing, its acceleration must be given too (raw differences of a measured rate
    // would be noise).
    fails(
        &["replay", "specs/single_gyro.yaml", "--motion", &s(&sp), "--derivatives", "none"],
        2,
        &["missing columns `phi_dot`, `phi_ddot`, `alpha_dot`, `alpha_ddot`, `gamma_ddot`"],
    );
    // A constant placeholder angle next to a moving rate: the two disagree, said.
    let text = std::fs::read_to_string(&sp).unwrap().replace("alpha,gamma_dot", "alpha,gamma_dot,gamma");
    let zeros: String =
        text.lines().enumerate().map(|(i, l)| if i == 0 { format!("{l}\n") } else { format!("{l},0\n") }).collect();
    let zp = dir.join("zeros.csv");
    std::fs::write(&zp, zeros).unwrap();
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&zp)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`gamma` is constant (0) but the given `gamma_dot` is not (rms 1000)"),
        "{}",
        stderr(&o)
    );
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&hp)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing column `phi`"), "{}", stderr(&o));
}

/// Motions that would replay into nonsense are refused or warned about: an angle wrapped to one
/// turn or with a glitch (a jump over half a turn, several times its typical step), values
/// outside the spec's limits (degrees given as rad), a file shorter than the smoother's start-up.
/// A steady spin ramp (11.9 rad a step) is none of these.
#[test]
fn wrapped_angles_limits_and_too_short_files_are_reported() {
    let dir = tmpdir("replay-cli", "wrapped");
    let spec = "specs/single_gyro.yaml";
    let write = |name: &str, f: &dyn Fn(f64) -> (f64, f64, f64), rows: usize| -> String {
        let mut text = String::from("time,phi,alpha,gamma\n");
        for i in 0..rows {
            let t = i as f64 * 0.01;
            let (p, a, g) = f(t);
            text += &format!("{t:.2},{p},{a},{g}\n");
        }
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let rate = 1193.8;
    let i_at = |t: f64| (t * 100.0).round() as usize;
    let ramp = write("ramp.csv", &|t| (phi(t + 4.0), alpha(t + 4.0), rate * t), 600);
    let o = gyrodyn(&["replay", spec, "--motion", &ramp]);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
    let tau = std::f64::consts::TAU;
    let wrapped = write("wrapped.csv", &|t| (phi(t + 4.0), alpha(t + 4.0), (rate * t).rem_euclid(tau)), 600);
    fails(
        &["replay", spec, "--motion", &wrapped],
        2,
        &["wrapped.csv: error: `gamma` steps by 5.655 rad from row 1 to row 2", "cannot be unwrapped"],
    );
    // A glitch under the dropout bound (1e19) is refused at its row.
    let glitch =
        write("glitch.csv", &|t| (if i_at(t) == 300 { 1e19 } else { phi(t + 4.0) }, alpha(t + 4.0), rate * t), 600);
    fails(
        &["replay", spec, "--motion", &glitch],
        2,
        &["glitch.csv: error: `phi` steps by 1.000e19 rad from row 300 to row 301"],
    );
    // A spin-up from rest (600 rad/s^2) and rows missing from a fast ramp follow their local rate.
    let spin_up = write("spinup.csv", &|t| (phi(t + 4.0), alpha(t + 4.0), 300.0 * (t - 2.0).max(0.0).powi(2)), 600);
    let o = gyrodyn(&["replay", spec, "--motion", &spin_up]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("ramp.csv")).unwrap();
    let holes: String =
        text.lines().enumerate().filter(|(i, _)| !(200..205).contains(i)).map(|(_, l)| format!("{l}\n")).collect();
    let p = dir.join("holes.csv");
    std::fs::write(&p, holes).unwrap();
    let o = gyrodyn(&["replay", spec, "--motion", &s(&p)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let degrees = write("degrees.csv", &|t| (phi(t + 4.0).to_degrees(), alpha(t + 4.0), rate * t), 600);
    let o = gyrodyn(&["replay", spec, "--motion", &degrees]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`phi` reaches")
            && stderr(&o).contains("outside the spec's limits -0.7854..0.7854 rad (degrees given as rad?"),
        "{}",
        stderr(&o)
    );
    let short = write("short.csv", &|t| (phi(t + 4.0), alpha(t + 4.0), rate * t), 40);
    let o = gyrodyn(&["replay", spec, "--motion", &short]);
    assert!(stderr(&o).contains("covers the whole motion (0.390 s)"), "{}", stderr(&o));
}

/// Negative values reach the flags that take them (`--window -9:9` had been read as a flag
/// `-9`), wrong ones get the command's own message, and compare's errors name both files.
#[test]
fn compare_flags_take_negative_values_and_errors_name_the_files() {
    let syn = synthetic("negative-flags");
    let pred = syn.dir.join("pred.csv");
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&syn.motion)]);
    std::fs::write(&pred, stdout(&o)).unwrap();
    let (p, m) = (s(&pred), s(&syn.measured));
    let base = ["compare", "--predicted", p.as_str(), "--measured", m.as_str()];
    let o = gyrodyn(&[&base[..], &["--window", "-1:20", "--static", "-1:2.5"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    // The time column as the torque, and a torque mostly missing, are refused.
    fails(&[&base[..], &["--column", "time"]].concat(), 2, &["`time` is the time column"]);
    let text = std::fs::read_to_string(&syn.measured).unwrap();
    let holes: String = text
        .lines()
        .enumerate()
        .map(
            |(i, l)| {
                if i > 0 && i % 3 != 0 { format!("{},\n", l.split(',').next().unwrap()) } else { format!("{l}\n") }
            },
        )
        .collect();
    let mp = syn.dir.join("holes.csv");
    std::fs::write(&mp, holes).unwrap();
    fails(
        &["compare", "--predicted", &p, "--measured", &s(&mp)],
        2,
        &[
            "holes.csv: error:",
            "values of `tau_phi` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than 50 %",
        ],
    );
    let o = gyrodyn(&[&base[..], &["--max-lag", "-1"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("pred.csv and ") && e.contains("measured.csv, column `tau_phi`: --max-lag must be"), "{e}");
    let o = gyrodyn(&[&base[..], &["--max-lag", "1e300"]].concat());
    assert!(stderr(&o).contains("too little for a lag search of +-1e300 s"), "{}", stderr(&o));
    // A unit slip: the shapes agree, the scale does not. N mm for N m, and a flipped sign, are
    // named; --scale puts it right, and the recording as it is draws no such warning.
    for (name, factor) in [("nmm.csv", 1000.0), ("flipped.csv", -1.0), ("flipped-nmm.csv", -1000.0)] {
        let scaled = syn.dir.join(name);
        rewrite(&syn.measured, &scaled, |_, l| {
            let (t, v) = l.split_once(',').unwrap();
            Some(format!("{t},{}", v.parse::<f64>().unwrap() * factor))
        });
        let m = s(&scaled);
        let o = gyrodyn(&["compare", "--predicted", &p, "--measured", &m]);
        assert!(o.status.success(), "{}", stderr(&o));
        // (The prediction is at the spec's values, the recording at other ones: 0.82 of its size.)
        // A flipped sign spoils the lag search itself: the prediction's negative is what matches.
        let err = stderr(&o);
        if factor < 0.0 {
            assert!(
                err.contains("matches the prediction with its sign flipped") && err.contains("--scale -1"),
                "{err}"
            );
        } else {
            let at: f64 = err.split(") at ").nth(1).and_then(|x| x.split(' ').next()).unwrap().parse().unwrap();
            assert!((at / factor - 0.82).abs() < 0.01 && err.contains("times its size"), "{err}");
        }
        let fixed = gyrodyn(&["compare", "--predicted", &p, "--measured", &m, "--scale", &format!("{}", 1.0 / factor)]);
        assert!(!stderr(&fixed).contains("warning"), "{}", stderr(&fixed));
    }
    assert!(!stderr(&gyrodyn(&base)).contains("times its size"));
    // A measurement 1e-300 times the prediction's size is scored as such: the filtered
    // measurement had been rounded to a constant against the prediction and refused as "a
    // constant measurement" (helper-61).
    let tiny = syn.dir.join("tiny.csv");
    rewrite(&syn.measured, &tiny, |_, l| {
        let (t, v) = l.split_once(',').unwrap();
        Some(format!("{t},{:e}", v.parse::<f64>().unwrap() * 1e-300))
    });
    let o = gyrodyn(&["compare", "--predicted", &p, "--measured", &s(&tiny), "--max-lag", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let row: Vec<f64> =
        stdout(&o).lines().nth(1).unwrap().split(',').skip(1).take(2).map(|v| v.parse().unwrap()).collect();
    assert!(row.iter().all(|v| v.is_finite() && *v > 1e280), "{}", stdout(&o));
    // A factor that takes the measured values beyond the dropout mark is refused as such (it had
    // said "every sample is a dropout").
    let o = gyrodyn(&[&base[..], &["--scale", "1e308"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("error: --scale 1e308: it takes the measured `tau_phi` of"), "{}", stderr(&o));
    // (The measured column named as the measured file has it, `Mx` here: helper-50.)
    let text = std::fs::read_to_string(&syn.measured).unwrap();
    let (head, rest) = text.split_once('\n').unwrap();
    let mx = syn.dir.join("measured-mx.csv");
    std::fs::write(&mx, format!("{}\n{rest}", head.replace("tau_phi", "Mx"))).unwrap();
    let o =
        gyrodyn(&["compare", "--predicted", &p, "--measured", &s(&mx), "--measured-column", "Mx", "--scale", "1e308"]);
    assert!(stderr(&o).contains("it takes the measured `Mx` of"), "{}", stderr(&o));
    assert!(stderr(&o).contains("(a tracker's dropout mark): check the factor"), "{}", stderr(&o));
}

#[test]
fn identify_recovers_the_groups_and_writes_a_params_file() {
    let syn = synthetic("identify");
    let fit = syn.dir.join("fit.yaml");
    let o = syn.identify(&["--groups", "a1,a3,a4,b_phi,a1", "--output", &s(&fit), "--window", "21"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A repeated group and a Savitzky-Golay option with the Butterworth are said, not ignored.
    assert!(stderr(&o).contains("note: --groups: `a1` is named twice; it is fitted once"), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: --window is not used by --derivatives butterworth"), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("scaled condition number"), "{text}");
    let lag: f64 = text.split("lag ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    assert!((lag - LAG).abs() < 0.005, "the lag is found: {text}");
    let rows = table(&text);
    let get = |name: &str| rows.iter().find(|r| r[0] == name).unwrap_or_else(|| panic!("{name} in {text}")).clone();
    let truth = |name: &str| syn.theta.iter().find(|(n, _)| n == name).unwrap().1;
    for (name, tol) in [("a3", 0.005), ("a1", 0.05)] {
        let r = get(name);
        let v: f64 = r[1].parse().unwrap();
        assert!((v - truth(name)).abs() < tol * truth(name).abs(), "{name}: {v} vs {}: {text}", truth(name));
        assert!(r[4].contains("fitted"), "{text}");
    }
    let a4: f64 = get("a4")[1].parse().unwrap();
    assert!((a4 - truth("a4")).abs() < 0.1 * truth("a4").abs(), "a4 {a4} vs {}", truth("a4"));
    let b: f64 = get("b_phi")[1].parse().unwrap();
    assert!((b - 0.01).abs() < 0.003, "b_phi {b}");
    // The params file is accepted by eval and replay.
    let y = std::fs::read_to_string(&fit).unwrap();
    assert!(y.contains("groups:") && y.contains("a3:"), "{y}");
    let tau = static_tau_phi(&syn.dir, &fit);
    let a3: f64 = get("a3")[1].parse().unwrap();
    let expect = -a3 * 0.1f64.sin() + a4 * 0.1f64.cos();
    assert!((tau - expect).abs() < 1e-9, "{tau} vs {expect}");
    // A torque whose header is not the bare name is said to be left out, not dropped silently
    // (helper-68: `tau_phi [N m]` or `Tau_phi` beside another torque had fitted that one alone).
    let text = std::fs::read_to_string(&syn.measured).unwrap();
    let mut lines = text.lines();
    let mut decorated = format!("{},tau_alpha [N m]\n", lines.next().unwrap());
    lines.for_each(|l| decorated += &format!("{l},0\n"));
    let path = syn.dir.join("measured-unit.csv");
    std::fs::write(&path, decorated).unwrap();
    let o = syn.identify_measured(&path, &["--groups", "a3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!(
            "warning: {}: `tau_alpha` is not fitted, as the file has no column `tau_alpha` (the header has `tau_alpha [N m]`: headers are bare names",
            s(&path)
        )),
        "{}",
        stderr(&o)
    );
    assert!(!syn.identify(&["--groups", "a3"]).stderr.windows(8).any(|w| w == b"warning:"), "no warning without it");
}

/// The lag is fitted with the columns (the residual's minimum over it), not taken from the
/// cross-correlation with the starting model, whose bias a damping column would absorb
/// (`b_phi * phi_dot` looks like a time shift of the gravity torque); the standard errors
/// include the lag's uncertainty, so the truth is within a few of them.
#[test]
fn identify_fits_the_lag_with_the_columns_and_its_errors_cover_the_truth() {
    let syn = synthetic("lag-fit");
    let o = syn.identify(&["--groups", "a1,a3,a4,b_phi"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows = table(&text);
    let get = |name: &str| -> (f64, f64) {
        let r = rows.iter().find(|r| r[0] == name).unwrap_or_else(|| panic!("{name} in {text}"));
        (r[1].parse().unwrap(), r[2].parse().unwrap())
    };
    let (b, se) = get("b_phi");
    assert!((b - 0.01).abs() < 3.0 * se, "b_phi {b} +- {se} against 0.01: {text}");
    let (a3, se3) = get("a3");
    let truth = syn.theta.iter().find(|(n, _)| n == "a3").unwrap().1;
    assert!((a3 - truth).abs() < 4.0 * se3, "a3 {a3} +- {se3} against {truth}: {text}");
    let after = text.split("lag ").nth(1).unwrap();
    let lag: f64 = after.split(' ').next().unwrap().parse().unwrap();
    let lag_se: f64 = after.split("(+- ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(lag_se > 0.0 && (lag - LAG).abs() < 3.0 * lag_se, "lag {lag} +- {lag_se} against {LAG}: {text}");
}

/// With several recordings the lags are fitted together with the columns: a lag common to all
/// of them and a damping column are nearly the same direction, and fitting one lag at a time
/// (the first version) stopped short (b_phi 0.028 +- 0.0005 for a true 0.05 on two
/// recordings that alone each gave 0.050).
#[test]
fn identify_fits_the_lags_of_several_recordings_together() {
    let (a, b) = (synthetic_seeded("lags-a", 1), synthetic_seeded("lags-b", 2));
    let (ma, ta, mb, tb) = (s(&a.motion), s(&a.measured), s(&b.motion), s(&b.measured));
    let o = gyrodyn(&[
        "identify",
        "specs/single_gyro.yaml",
        "--motion",
        &ma,
        "--measured",
        &ta,
        "--motion",
        &mb,
        "--measured",
        &tb,
        "--groups",
        "a1,a3,a4,b_phi",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let r = table(&text).into_iter().find(|r| r[0] == "b_phi").unwrap();
    let (v, se): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
    assert!((v - 0.01).abs() < 3.0 * se, "b_phi {v} +- {se} against 0.01: {text}");
    for part in text.split(" lag ").skip(1) {
        let lag: f64 = part.split(' ').next().unwrap().parse().unwrap();
        assert!((lag - LAG).abs() < 0.002, "{lag}: {text}");
    }
}

/// identify refuses what it cannot use: a negative lag window (it had been taken as 0), a
/// torque column more than half missing; and ignores text in a column it does not read.
#[test]
fn identify_refuses_a_negative_window_and_a_mostly_missing_torque() {
    let syn = synthetic("identify-refusals");
    fails(
        &[
            "identify",
            "specs/single_gyro.yaml",
            "--motion",
            &s(&syn.motion),
            "--measured",
            &s(&syn.measured),
            "--max-lag",
            "-1",
        ],
        2,
        &["--max-lag must be a non-negative number of seconds"],
    );
    let text = std::fs::read_to_string(&syn.measured).unwrap();
    let edit = |f: &dyn Fn(usize, &str) -> String| -> String {
        text.lines().enumerate().map(|(i, l)| f(i, l) + "\n").collect()
    };
    let holes = syn.dir.join("holes.csv");
    std::fs::write(
        &holes,
        edit(&|i, l| if i > 0 && i % 3 != 0 { format!("{},", l.split(',').next().unwrap()) } else { l.to_string() }),
    )
    .unwrap();
    fails(
        &["identify", "specs/single_gyro.yaml", "--motion", &s(&syn.motion), "--measured", &s(&holes)],
        2,
        &[
            "holes.csv: error:",
            "values of `tau_phi` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than 50 %: too few to fit",
        ],
    );
    // Parameters whose torques f64 arithmetic cannot carry are refused, naming why; they had
    // been fitted to `residual rms inf` and `+- inf`, with exit 0 and the params file written.
    for (yaml, extra, why) in [
        (
            "groups:\n  a1: 1e160\n",
            &["--groups", "a3", "--max-lag", "0"][..],
            "error: identify: the fit's standard errors are beyond 64-bit floats",
        ),
        ("groups:\n  a1: 1.7e308\n", &[][..], "the model's tau_phi is inf at t = "),
    ] {
        let p = syn.dir.join("huge.yaml");
        std::fs::write(&p, yaml).unwrap();
        let out = syn.dir.join("huge-fit.yaml");
        let _ = std::fs::remove_file(&out);
        let o = syn.identify(&[&["--params", &s(&p), "--output", &s(&out)], extra].concat());
        failed(o, yaml, 2, &[why, "too large for"]);
        assert!(!out.exists(), "{yaml}: nothing written");
    }
    let noted = syn.dir.join("noted.csv");
    std::fs::write(&noted, edit(&|i, l| if i == 0 { format!("{l},note") } else { format!("{l},ok") })).unwrap();
    let o = syn.identify_measured(&noted, &["--groups", "a3"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A column the start params file sets and the fit does not change (not chosen, or held as not
/// identifiable) stays in the written file: reloaded, the file gives the fitted model.
#[test]
fn identify_output_keeps_the_start_files_columns() {
    let syn = synthetic("keeps-start");
    let start = syn.dir.join("start.yaml");
    // a3, a4 and b_gamma (not in tau_phi's equation) set by hand and not fitted.
    std::fs::write(&start, "parameters:\n  b_phi: 0.01\ngroups:\n  a3: 2.5\n  a4: 0.125\n  b_gamma: 0.001\n").unwrap();
    let fit = syn.dir.join("fit.yaml");
    let o = syn.identify(&["--groups", "a1", "--params", &s(&start), "--output", &s(&fit)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let y = std::fs::read_to_string(&fit).unwrap();
    for entry in ["  b_phi: 1e-2", "  a3: 2.5e0", "  a4: 1.25e-1", "  b_gamma: 1e-3"] {
        assert!(y.lines().any(|l| l.starts_with(entry)), "{entry} in {y}");
    }
    // At a static tilt only the gravity columns act: eval with the written file uses the start's.
    let tau = static_tau_phi(&syn.dir, &fit);
    let expect = -2.5 * 0.1f64.sin() + 0.125 * 0.1f64.cos();
    assert!((tau - expect).abs() < 1e-12, "{tau} vs {expect}");
}

#[test]
fn identify_names_the_groups_it_cannot_identify() {
    let syn = synthetic("unidentifiable");
    let o = syn.identify(&["--coordinate", "phi"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("group,value,std_error,start_value,status"), "{text}");
    for g in ["a1", "a2", "I_Wzz", "b_phi", "a3", "a4"] {
        assert!(text.lines().any(|l| l.starts_with(&format!("{g},"))), "{g}: {text}");
    }
    // With the gimbal angle measured, the gyroscopic column is identified.
    let iw: f64 = table(&text).iter().find(|r| r[0] == "I_Wzz").unwrap()[1].parse().unwrap();
    let truth = syn.theta.iter().find(|(n, _)| n == "I_Wzz").unwrap().1;
    assert!((iw - truth).abs() < 0.01 * truth, "I_Wzz {iw} vs {truth}");
    // A gimbal held at 0.3 rad: the gyroscopic column vanishes (not excited) and a2's column
    // becomes sin(0.3)^2 * phi_ddot, proportional to a1's (a combination).
    let text = std::fs::read_to_string(&syn.motion).unwrap();
    let held: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let c: Vec<&str> = l.split(',').collect();
            format!("{},{},0.3\n", c[0], c[1])
        })
        .collect();
    let fixed = syn.dir.join("fixed-gimbal.csv");
    std::fs::write(&fixed, held).unwrap();
    let o = gyrodyn(&["identify", "specs/single_gyro.yaml", "--motion", &s(&fixed), "--measured", &s(&syn.measured)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let status = |g: &str| table(&text).iter().find(|r| r[0] == g).map(|r| r[4..].join(",")).unwrap_or_default();
    assert!(status("I_Wzz").contains("not excited"), "{text}");
    let a2 = status("a2");
    let a1 = status("a1");
    assert!(
        (a2.contains("not identifiable") && a2.contains("`a1`"))
            || (a1.contains("not identifiable") && a1.contains("`a2`")),
        "{text}"
    );
    assert!(status("a3").contains("fitted"), "{text}");
    let o = syn.identify(&["--groups", "a5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("column `a5` does not appear"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    // A recording without motion excites only the gravity columns at the rest pose, which the
    // offset absorbs: nothing can be fitted, and that is an error, not a report of held columns.
    let still = syn.dir.join("still.csv");
    rewrite(&syn.motion, &still, |t, _| Some(format!("{t:.2},0,0")));
    let o = gyrodyn(&["identify", "specs/single_gyro.yaml", "--motion", &s(&still), "--measured", &s(&syn.measured)]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("error: identify: no column can be fitted on these recordings: `a1` not excited"),
        "{}",
        stderr(&o)
    );
    // A second recording shorter than the two ends left out of the fit is named, not allowed to
    // make every column look like a combination of its (undetermined) offset.
    let short = syn.dir.join("short.csv");
    rewrite(&syn.motion, &short, |t, l| (t < 1.8).then(|| l.to_string()));
    let (m, t, sh) = (s(&syn.motion), s(&syn.measured), s(&short));
    let o = gyrodyn(&[
        "identify",
        "specs/single_gyro.yaml",
        "--motion",
        &m,
        "--measured",
        &t,
        "--motion",
        &sh,
        "--measured",
        &t,
        "--max-lag",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("short.csv with ")
            && stderr(&o).contains("measured.csv: 0 measured value(s) of `tau_phi` in the fitted span (its motion (1.790 s) is shorter than the first and last 1.000 s"),
        "{}",
        stderr(&o)
    );
    // A lag window shorter than one sample step searches nothing: refused.
    let o = syn.identify(&["--max-lag", "1e-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--max-lag 1e-9 s is shorter than one sample step (0.016000 s)"), "{}", stderr(&o));
}

/// Rewrites the data lines of a CSV with `f(time, line)` (`None` drops the line).
fn rewrite(src: &std::path::Path, dst: &std::path::Path, f: impl Fn(f64, &str) -> Option<String>) {
    let text = std::fs::read_to_string(src).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let t: f64 = l.split(',').next().unwrap().parse().unwrap();
        if let Some(l) = f(t, l) {
            out += &format!("{l}\n");
        }
    }
    std::fs::write(dst, out).unwrap();
}

/// The value of a `compare` table's column `name`.
fn compare_value(text: &str, name: &str) -> f64 {
    let rows = table(text);
    let j = rows[0].iter().position(|h| h == name).unwrap();
    rows[1][j].parse().unwrap()
}

#[test]
fn missing_torque_is_left_out_and_a_lag_on_the_window_edge_is_reported() {
    let syn = synthetic("missing");
    let truth = |name: &str| syn.theta.iter().find(|(n, _)| n == name).unwrap().1;
    // 4 s of the measured torque missing, inside the motion (5-9 s): left out of the fit, not
    // fitted as the straight line the filling draws (which had put a3 many standard errors off).
    let gappy = syn.dir.join("gappy.csv");
    rewrite(&syn.measured, &gappy, |t, l| {
        Some(if (5.0..9.0).contains(&t) { format!("{},", l.split(',').next().unwrap()) } else { l.to_string() })
    });
    let o = syn.identify_measured(&gappy, &["--groups", "a1,a3,a4,b_phi"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("250 missing value(s) of `tau_phi` are left out of the fit"), "{}", stderr(&o));
    let text = stdout(&o);
    // The samples inside the motion less its 1 s edges (4 / the 4 Hz cutoff), less the 250.
    assert!(text.contains("# the first and last 1.000 s of each motion are left out"), "{text}");
    let full = syn.identify(&["--groups", "a1,a3,a4,b_phi"]);
    let n = |t: &str| -> usize { t.split(" samples").next().unwrap().rsplit("# ").next().unwrap().parse().unwrap() };
    assert_eq!(n(&text) + 250, n(&stdout(&full)), "{text}");
    let a3: f64 = table(&text).iter().find(|r| r[0] == "a3").unwrap()[1].parse().unwrap();
    assert!((a3 - truth("a3")).abs() < 0.005 * truth("a3"), "a3 {a3} vs {}: {text}", truth("a3"));
    // compare: the missing samples are not scored; nor is a stretch where the prediction has a
    // gap (rows removed) instead of a spline drawn across it.
    let pred = syn.dir.join("pred.csv");
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&syn.motion), "--params", &s(&syn.truth)]);
    std::fs::write(&pred, stdout(&o)).unwrap();
    let cmp = |p: &std::path::Path, m: &std::path::Path| {
        gyrodyn(&["compare", "--predicted", &s(p), "--measured", &s(m), "--static", "0:2.5"])
    };
    let clean = cmp(&pred, &syn.measured);
    let o = cmp(&pred, &gappy);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("250 of the"), "{}", stderr(&o));
    let (nc, ng) = (compare_value(&stdout(&clean), "samples"), compare_value(&stdout(&o), "samples"));
    assert_eq!(ng + 250.0, nc);
    let holed = syn.dir.join("pred-holed.csv");
    rewrite(&pred, &holed, |t, l| (!(12.0..16.0).contains(&t)).then(|| l.to_string()));
    let o = cmp(&holed, &syn.measured);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("the prediction has a gap"), "{}", stderr(&o));
    let (raw_clean, raw_holed) = (compare_value(&stdout(&clean), "nrmse_raw"), compare_value(&stdout(&o), "nrmse_raw"));
    assert!(raw_holed < 1.1 * raw_clean, "{raw_holed} vs {raw_clean}: the gap is not scored");
    assert!(compare_value(&stdout(&o), "samples") < nc - 240.0);
    // The prediction compared with itself, a stretch of it missing in the "measured" copy: no
    // error at all, in either metric (the filter smears nothing invented into the neighbours).
    let self_gappy = syn.dir.join("pred-missing.csv");
    rewrite(&pred, &self_gappy, |t, l| {
        Some(if (12.0..14.0).contains(&t) { format!("{},,,", l.split(',').next().unwrap()) } else { l.to_string() })
    });
    let o =
        gyrodyn(&["compare", "--predicted", &s(&pred), "--measured", &s(&self_gappy), "--max-lag", "0", "--no-offset"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!((compare_value(&stdout(&o), "nrmse_raw"), compare_value(&stdout(&o), "nrmse_2hz")), (0.0, 0.0));
    assert_eq!(compare_value(&stdout(&o), "samples"), 2800.0);
    // A lag window of exactly one step is a one-step search, not refused for the step's rounding
    // nor reduced to no search (the 62.5 Hz step, 0.016 s, is not exactly 0.016 as the interval
    // of the clock's stamps): the true lag, 0.2 s, is outside it, which both commands say.
    let o = gyrodyn(&["compare", "--predicted", &s(&pred), "--measured", &s(&syn.measured), "--max-lag", "0.016"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("the lag sits on the edge of the +-0.016 s search window"), "{}", stderr(&o));
    assert!((compare_value(&stdout(&o), "lag_s") - 0.016).abs() < 1e-9, "{}", stdout(&o));
    let o = syn.identify(&["--max-lag", "0.016"]);
    assert!(stderr(&o).contains("the lag sits on the edge of the +-0.016 s search window"), "{}", stderr(&o));
    // Scattered gaps (a third of the measured samples, in bursts of 5) do not flatter the
    // filtered metric: the error is interpolated across them, not set to zero (which would take a
    // third of its mean square away). The metric here is the measurement noise passed by the 2 Hz
    // filter, and a straight line across five noisy samples puts more of it below 2 Hz than the
    // samples did (1.6 times the clean value here), so it is bounded on both sides, not equal.
    let bursts = syn.dir.join("bursts.csv");
    let text = std::fs::read_to_string(&syn.measured).unwrap();
    let mut out = String::new();
    for (row, l) in text.lines().enumerate() {
        let keep = row == 0 || ((row - 1) / 5) % 3 != 0;
        out += &if keep { format!("{l}\n") } else { format!("{},\n", l.split(',').next().unwrap()) };
    }
    std::fs::write(&bursts, out).unwrap();
    let o = cmp(&pred, &bursts);
    let (f_clean, f_bursts) = (compare_value(&stdout(&clean), "nrmse_2hz"), compare_value(&stdout(&o), "nrmse_2hz"));
    assert!(f_bursts > 0.9 * f_clean && f_bursts < 2.0 * f_clean, "2 Hz nRMSE {f_bursts} with gaps, {f_clean} without");
    // Clocks 15 s apart: the lag lands on the edge of the 1 s window; both commands say so.
    let late = syn.dir.join("late.csv");
    rewrite(&syn.measured, &late, |t, l| Some(format!("{:.3},{}", t + 15.0, l.split_once(',').unwrap().1)));
    let o = gyrodyn(&["identify", "specs/single_gyro.yaml", "--motion", &s(&syn.motion), "--measured", &s(&late)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("motion.csv: the lag sits on the edge of the +-1 s search window"), "{}", stderr(&o));
    let o = gyrodyn(&["compare", "--predicted", &s(&pred), "--measured", &s(&late)]);
    assert!(stderr(&o).contains("the lag sits on the edge of the +-1 s search window"), "{}", stderr(&o));
    // Neither warns on the recording as it is.
    assert!(!stderr(&clean).contains("warning") && !stderr(&full).contains("warning"), "{}", stderr(&clean));
}

/// A cell written non-zero but below the smallest 64-bit float (`1e-400`) is refused, naming the
/// file, line, row, column and text and asking about units, in a motion file (a value or a time),
/// in compare's measured and predicted files and in eval's states; it had been read as 0 without
/// a word. A subnormal (`-1e-320`) is read as it parses, and a column no command reads is
/// ignored whatever it holds.
#[test]
fn a_number_below_the_smallest_double_is_refused_not_read_as_zero() {
    let d = tmpdir("replay-cli", "underflow");
    let spec = "specs/single_gyro.yaml";
    let motion = |phi: &str, time: &str, notes: &str| {
        let mut text = String::from("time,phi,alpha,notes\n");
        for i in 0..400 {
            let t = if i == 2 { time.to_string() } else { format!("{}", i as f64 * 0.01) };
            let v = if i == 2 { phi.to_string() } else { format!("{}", 0.1 * (i as f64 * 0.01).sin()) };
            text += &format!("{t},{v},0,{notes}\n");
        }
        text
    };
    let why = "is not zero but is below the smallest 64-bit float (4.9e-324; normal floats start at 2.2e-308), so it would be read as 0: check the column's units and the exponent, or write 0 if the value is negligible";
    let p = d.file("tiny.csv", motion("1e-400", "0.02", "1"));
    fails(
        &["replay", spec, "--motion", &s(&p)],
        2,
        &[&format!("tiny.csv:4: error: row 3, column `phi`: `1e-400` {why}")],
    );
    fails(
        &["replay", spec, "--motion", &s(&p), "--derivatives", "savgol"],
        2,
        &["tiny.csv:4: error: row 3, column `phi`: `1e-400` is not zero"],
    );
    let p = d.file("tiny-time.csv", motion("0", "-2.5e-330", "1"));
    fails(
        &["replay", spec, "--motion", &s(&p)],
        2,
        &[&format!("tiny-time.csv:4: error: row 3, column `time`: `-2.5e-330` {why}")],
    );
    // Read as it parses: a subnormal, a zero with any exponent, and anything in an unread column.
    for (name, text) in [("sub.csv", motion("-1e-320", "0.02", "1")), ("zero.csv", motion("0e-400", "0.02", "1e-400"))]
    {
        let p = d.file(name, text);
        let o = gyrodyn(&["replay", spec, "--motion", &s(&p)]);
        assert!(o.status.success() && !stderr(&o).contains("warning"), "{name}: {}", stderr(&o));
    }
    // compare's measured and predicted files alike.
    let torque = |tiny: &str| {
        let mut text = String::from("time,tau_phi\n");
        for i in 0..1000 {
            let t = i as f64 * 0.01;
            let v = if i == 5 { tiny.to_string() } else { format!("{}", (t * 1.3).sin()) };
            text += &format!("{t},{v}\n");
        }
        text
    };
    let (good, bad) = (d.file("good.csv", torque("0")), d.file("tiny-torque.csv", torque("-7e-999")));
    for (p, m) in [(&good, &bad), (&bad, &good)] {
        fails(
            &["compare", "--predicted", &s(p), "--measured", &s(m)],
            2,
            &[&format!("tiny-torque.csv:7: error: row 6, column `tau_phi`: `-7e-999` {why}")],
        );
    }
    // eval's states.
    let states = d.file(
        "states.csv",
        "phi,alpha,gamma,phi_dot,alpha_dot,gamma_dot,phi_ddot,alpha_ddot,gamma_ddot\n0.1,0.2,0,0.3,0,1000,0,0,0\n0.1,0.2,0,0.3,1e-400,1000,0,0,0\n",
    );
    fails(
        &["eval", spec, "--input", &s(&states)],
        2,
        &[&format!("states.csv:3: error: row 2, column `alpha_dot`: `1e-400` {why}")],
    );
}

fn fails(args: &[&str], code: i32, msgs: &[&str]) {
    failed(gyrodyn(args), &format!("{args:?}"), code, msgs);
}

/// The exit code, an empty stdout and every message in stderr of a run that must fail.
fn failed(o: std::process::Output, what: &str, code: i32, msgs: &[&str]) {
    assert_eq!(o.status.code(), Some(code), "{what}: {}", stderr(&o));
    assert!(stdout(&o).is_empty(), "stdout must stay empty on failure: {}", stdout(&o));
    for m in msgs {
        assert!(stderr(&o).contains(m), "expected `{m}` in: {}", stderr(&o));
    }
}

#[test]
fn bad_motion_files_name_the_row_and_column() {
    let d = tmpdir("replay-cli", "bad-motion");
    let w = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let spec = "specs/single_gyro.yaml";
    let p = w("nophi.csv", "time,ph,alpha\n0,0,0\n0.01,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["nophi.csv:1: error: missing column `phi`", "(the header has `ph`: a typo?)"],
    );
    // A misspelled rate column is not read when the rates are derived: warned (it had been
    // ignored silently), the run goes on; a column that looks like no rate is not.
    let mut text = String::from("time,phi,phi_dott,alpha,notes\n");
    for i in 0..200 {
        let t = i as f64 * 0.01;
        text += &format!("{t},{},{},0,7\n", 0.1 * t.sin(), 0.1 * t.cos());
    }
    let p = w("dott.csv", &text);
    let o = gyrodyn(&["replay", spec, "--motion", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = "dott.csv: column `phi_dott` is not read (`phi_dot`, a typo?): `phi_dot` is derived from the positions by --derivatives butterworth";
    assert!(stderr(&o).contains(expected), "{}", stderr(&o));
    assert!(!stderr(&o).contains("`notes`"), "{}", stderr(&o));
    // An unclosed quote is named (it had read as a field count alone: helper-68).
    let p = w("quote.csv", "time,phi,alpha\n0,0,0\n0.01,\"0,0\n0.02,0,0\n0.03,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["quote.csv:3: error: row 2 has 2 fields but the header has 3 (a `\"` opened in this row is not closed"],
    );
    // A closed quoted field over two lines draws no such hint (helper-70).
    let p = w("multiline.csv", "time,phi,alpha\n0,0,\"0\n\",x\n0.01,0,0\n");
    let o = gyrodyn(&["replay", spec, "--motion", &p]);
    assert!(
        stderr(&o).contains("row 1 has 4 fields but the header has 3") && !stderr(&o).contains("not closed"),
        "{}",
        stderr(&o)
    );
    // More fields than the header: a decimal comma is named (helper-74); fewer: not.
    let p = w("comma.csv", "time,phi,alpha\n0,0.1,0.2\n0.01,0,2,0.3\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &[
            "comma.csv:3: error: row 2 has 4 fields but the header has 3 (a decimal comma? `0,2` for 0.2 splits a number in two: write decimal points)",
        ],
    );
    // Two time columns are refused, not read as the first (helper-68).
    let p = w("two-times.csv", "time,phi,Time,alpha\n0,0,0,0\n0.01,0,0.01,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["two-times.csv:1: error: columns `time` and `Time` are both a time column (any case): keep one"],
    );
    // So is a rate column with a unit in its header (it had been ignored silently: helper-68).
    let p = w("unit-rate.csv", &text.replace("phi_dott", "phi_dot (rad/s)"));
    let o = gyrodyn(&["replay", spec, "--motion", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = "unit-rate.csv: `phi_dot` is derived from the positions by --derivatives butterworth, as the file has no column `phi_dot` (the header has `phi_dot (rad/s)`: headers are bare names";
    assert!(stderr(&o).contains(expected) && !stderr(&o).contains("a typo"), "{}", stderr(&o));
    // A column the command reads as itself is never offered as the typo of a missing one.
    let p = w("noddot.csv", "time,phi,phi_dot,phi_ddot,alpha,alpha_dot\n0,0,0,0,0,0\n0.01,0,0,0,0,0\n");
    let o = gyrodyn(&["replay", spec, "--motion", &p, "--derivatives", "none"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing column `alpha_ddot`") && !stderr(&o).contains("a typo"), "{}", stderr(&o));
    // A wheel's acceleration without its rate is refused (it had been dropped: the wheel ran at
    // its nominal rate with no acceleration, tau_gamma 7.1e-6 N m for 1.38e-3).
    let gddot: String = std::iter::once("time,phi,alpha,gamma_ddot\n".to_string())
        .chain((0..40).map(|i| format!("{},0,0,100\n", i as f64 * 0.01)))
        .collect();
    let p = w("gddot.csv", &gddot);
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["gddot.csv: error: `gamma_ddot` is given without `gamma` or `gamma_dot`", "give `gamma_dot`"],
    );
    let p = w("semicolons.csv", "time;phi;alpha\n0;0;0\n");
    fails(&["replay", spec, "--motion", &p], 2, &["no time column", "the file looks semicolon-separated"]);
    let p = w("notime.csv", "phi,alpha\n0,0\n");
    fails(&["replay", spec, "--motion", &p], 2, &["notime.csv:1: error: no time column"]);
    let p = w("bad.csv", "time,phi,alpha\n0,0,0\n0.01,x,0\n");
    fails(&["replay", spec, "--motion", &p], 2, &["bad.csv:3: error: row 2, column `phi`: `x` is not a number"]);
    // Units in headers and decimal commas get a hint.
    let p = w("units.csv", "time [s],phi,alpha\n0,0,0\n0.01,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["no time column", "the header has `time [s]`: headers are bare names"],
    );
    let p = w("units2.csv", "time,phi (rad),alpha\n0,0,0\n0.01,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["missing column `phi` (the header has `phi (rad)`: headers are bare names"],
    );
    let p = w("comma.csv", "time,phi,alpha\n0,\"0,5\",0\n0.01,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["comma.csv:2: error: row 1, column `phi`: `0,5` is not a number (a decimal comma?"],
    );
    // Non-finite cells are named as such, with no comma hint; `-nan` is missing as `nan` is
    // (`inf` and `1e400` had been asked about a decimal comma, `-nan` refused: helper-68).
    // A number beyond the largest double says so.
    for cell in ["inf", "-Infinity", "1e400"] {
        let p = w("inf.csv", &format!("time,phi,alpha\n0,{cell},0\n0.01,0,0\n"));
        let o = gyrodyn(&["replay", spec, "--motion", &p]);
        assert_eq!(o.status.code(), Some(2), "{cell}: {}", stderr(&o));
        let e = stderr(&o);
        let why = if cell == "1e400" {
            "is beyond the largest 64-bit float (1.8e308): check the column's units and the exponent"
        } else {
            "is not a finite number (leave the cell empty or write nan"
        };
        assert!(e.contains(&format!("inf.csv:2: error: row 1, column `phi`: `{cell}` {why}")), "{e}");
        assert!(!e.contains("comma"), "{e}");
    }
    let text = |nan: &str| {
        let mut t = String::from("time,phi,alpha\n");
        for i in 0..200 {
            let phi = if i == 50 { nan.to_string() } else { format!("{}", 0.1 * (i as f64 * 0.05).sin()) };
            t += &format!("{},{phi},0\n", i as f64 * 0.01);
        }
        t
    };
    let (plus, minus) = (w("nan.csv", &text("nan")), w("minus-nan.csv", &text("-nan")));
    let (a, b) = (gyrodyn(&["replay", spec, "--motion", &plus]), gyrodyn(&["replay", spec, "--motion", &minus]));
    assert!(a.status.success() && b.status.success(), "{}{}", stderr(&a), stderr(&b));
    assert_eq!(stdout(&a), stdout(&b));
    // A column the command does not read is ignored, text and all (it had been refused).
    let mut extra = String::from("time,phi,alpha,note\n");
    for i in 0..200 {
        extra +=
            &format!("{},{},0,{}\n", i as f64 * 0.01, 0.1 * (i as f64 * 0.05).sin(), if i == 3 { "bump" } else { "" });
    }
    let p = w("extra.csv", &extra);
    let o = gyrodyn(&["replay", spec, "--motion", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Windows (CRLF) and old Mac (CR) line ends: the same line (the csv crate's count is off).
    let p = w("bad-crlf.csv", "time,phi,alpha\r\n0,0,0\r\n0.01,0,0\r\n0.02,x,0\r\n");
    fails(&["replay", spec, "--motion", &p], 2, &["bad-crlf.csv:4: error: row 3, column `phi`"]);
    let p = w("bad-cr.csv", "time,phi,alpha\r0,0,0\r0.01,0,0\r0.02,x,0\r");
    fails(&["replay", spec, "--motion", &p], 2, &["bad-cr.csv:4: error: row 3, column `phi`"]);
    let p = w("back.csv", "time,phi,alpha\n0,0,0\n0.01,0,0\n0.005,0,0\n");
    fails(&["replay", spec, "--motion", &p], 2, &["back.csv:4: error: row 3, column `time`", "does not increase"]);
    let p = w("midnight.csv", "time,phi,alpha\n23:59:59.980,0,0\n23:59:59.990,0,0\n00:00:00.000,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["midnight.csv:4:", "does not increase", "the clock passed midnight?"],
    );
    let p = w("short.csv", "time,phi,alpha\n0,0,0\n0.01,0\n");
    fails(&["replay", spec, "--motion", &p], 2, &["short.csv:3: error: row 2 has 2 fields but the header has 3"]);
    let mut ok = String::from("time,phi,alpha\n");
    for i in 0..100 {
        ok += &format!("{},0,0\n", i as f64 * 0.01);
    }
    // A coordinate missing for more than half of the rows is refused; a stretch over 1 s without
    // a value (missing cells, or rows) is a warning.
    let motion = |skip: &dyn Fn(usize) -> bool, gap_rows: bool| -> String {
        let mut m = String::from("time,phi,alpha\n");
        for i in (0..400).filter(|&i| !(gap_rows && skip(i))) {
            let t = i as f64 * 0.01;
            let phi = if skip(i) { String::new() } else { format!("{}", (t * 3.0).sin() * 0.2) };
            m += &format!("{t},{phi},0\n");
        }
        m
    };
    // Given rates are used as given, but one that disagrees with the derivative of the column
    // below it (deg/s for rad/s, a flipped sign) is warned about; consistent ones are not.
    let rates = |scale: f64| -> String {
        let mut m = String::from("time,phi,phi_dot,alpha\n");
        for i in 0..400 {
            let t = i as f64 * 0.01;
            m += &format!("{t},{},{},0\n", (t * 3.0).sin() * 0.2, scale * (t * 3.0).cos() * 0.6);
        }
        m
    };
    for (name, scale, expected) in [
        ("deg-per-s.csv", 180.0 / std::f64::consts::PI, Some("rms ratio 57.")),
        ("flipped.csv", -1.0, Some("correlation -1.00")),
        ("consistent.csv", 1.0, None),
    ] {
        let o = gyrodyn(&["replay", spec, "--motion", &w(name, &rates(scale))]);
        assert!(o.status.success(), "{}", stderr(&o));
        let warned = stderr(&o).contains("the given `phi_dot` disagrees with the derivative of `phi`");
        match expected {
            Some(e) => assert!(warned && stderr(&o).contains(e), "{name}: {}", stderr(&o)),
            None => assert!(!stderr(&o).contains("warning"), "{name}: {}", stderr(&o)),
        }
    }
    // A held coordinate with sensor noise and a rate that is noise too: nothing to check.
    let mut rng = Rng::new(7);
    let mut held = String::from("time,phi,phi_dot,alpha\n");
    for i in 0..400 {
        held += &format!("{},{},{},0\n", i as f64 * 0.01, 0.1 + rng.uniform(-1e-4, 1e-4), rng.uniform(-1e-3, 1e-3));
    }
    let o = gyrodyn(&["replay", spec, "--motion", &w("held-noisy.csv", &held)]);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
    // But a rate that says the held coordinate moves is warned about.
    let moving_rate: String = held
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let c: Vec<&str> = l.split(',').collect();
            if i == 0 { format!("{l}\n") } else { format!("{},{},0.5,{}\n", c[0], c[1], c[3]) }
        })
        .collect();
    let o = gyrodyn(&["replay", spec, "--motion", &w("held-moving-rate.csv", &moving_rate)]);
    assert!(stderr(&o).contains("the given `phi_dot` disagrees with the derivative of `phi`"), "{}", stderr(&o));
    // A file sampled every 2 s has 2 s between values by design: no gap warning.
    let slow: String = std::iter::once("time,phi,alpha\n".to_string())
        .chain((0..200).map(|i| format!("{},{},0\n", 2 * i, (i as f64 * 0.05).sin() * 0.2)))
        .collect();
    let o = gyrodyn(&["replay", spec, "--motion", &w("slow.csv", &slow), "--cutoff", "0.1"]);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
    let p = w("mostly-missing.csv", &motion(&|i| i > 150, false));
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &[
            "249 of the 400 values of `phi` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than 50 %",
        ],
    );
    for (name, rows) in [("lost-cells.csv", false), ("lost-rows.csv", true)] {
        let p = w(name, &motion(&|i| (100..250).contains(&i), rows));
        let o = gyrodyn(&["replay", spec, "--motion", &p]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("`phi` has no value for 1.510 s after t = 0.990 s"), "{name}: {}", stderr(&o));
        assert!(!stderr(&o).contains("`alpha` has no value") || rows, "{}", stderr(&o));
    }
    // Shorter gaps warn once they outlast a quarter period of the filter's cutoff (0.0625 s at
    // 4 Hz): 30 missing rows at 100 Hz do (they had passed silently under a 1 s bound), 4 do not.
    let o = gyrodyn(&["replay", spec, "--motion", &w("gap-30.csv", &motion(&|i| (100..130).contains(&i), true))]);
    assert!(stderr(&o).contains("`phi` has no value for 0.310 s after t = 0.990 s"), "{}", stderr(&o));
    assert!(stderr(&o).contains("longer than 0.0625 s"), "{}", stderr(&o));
    let o = gyrodyn(&["replay", spec, "--motion", &w("gap-4.csv", &motion(&|i| (100..104).contains(&i), true))]);
    assert!(o.status.success() && !stderr(&o).contains("has no value"), "{}", stderr(&o));
    let p = w("ok.csv", &ok);
    fails(
        &["replay", spec, "--motion", &p, "--cutoff", "80"],
        2,
        &[
            "ok.csv: error: the derivative filter (--order, --cutoff) (order 6, cutoff 80 Hz)",
            "cutoff must be in (0, fs/2)",
        ],
    );
    fails(&["replay", spec, "--motion", &p, "--derivatives", "none"], 2, &["missing columns `phi_dot`, `phi_ddot`"]);
    fails(&["replay", spec, "--motion", &s(&d.join("absent.csv"))], 1, &["cannot read"]);
    let o = gyrodyn(&["replay", spec, "--motion", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    // compare: missing column, no overlap.
    let pred = w("pred.csv", &stdout(&o));
    fails(
        &["compare", "--predicted", &pred, "--measured", &p, "--column", "tau_phi"],
        2,
        &["ok.csv:1: error: missing column `tau_phi`"],
    );
    fails(
        &["compare", "--predicted", &pred, "--measured", &p, "--column", "tau_ph"],
        2,
        &["missing column `tau_ph` (the header has `tau_phi`: a typo?)"],
    );
    fails(
        &["compare", "--predicted", &pred, "--measured", &pred, "--max-lag", "0", "--static", "0.5:0.2"],
        2,
        &["--static `0.5:0.2`: the end (0.2 s) must come after the start (0.5 s)"],
    );
    // An output that is an input is refused before anything is written.
    fails(&["compare", "--predicted", &pred, "--measured", &p, "--plot", &p], 2, &["is also the input --measured"]);
    fails(
        &["identify", spec, "--motion", &p, "--measured", &pred, "--output", &pred],
        2,
        &["--output", "is also the input --measured"],
    );
    assert!(std::fs::read_to_string(&p).unwrap() == ok, "the motion file is untouched");
    assert!(std::fs::read_to_string(&pred).unwrap() == stdout(&o), "the measured file is untouched");
    // Derivatives that are not finite (a cutoff far too low, a Savitzky-Golay fit that is
    // numerically singular) are refused, not written as NaN.
    fails(
        &["replay", spec, "--motion", &p, "--cutoff", "1e-8"],
        2,
        &[
            "ok.csv: error: the derivative filter (--order, --cutoff) (order 6, cutoff 1e-8 Hz) at 100 Hz sampling: cutoff 1e-8 Hz at 100 Hz sampling is too low for order 6",
        ],
    );
    // A polynomial whose derivative the motion needs is zero: refused, not written as zeros.
    fails(
        &["replay", spec, "--motion", &p, "--derivatives", "savgol", "--window", "5", "--poly", "1"],
        2,
        &["error: --poly 1: a Savitzky-Golay polynomial of degree 1 has a zero second derivative, and", "--poly 2"],
    );
    fails(
        &["replay", spec, "--motion", &p, "--cutoff", "50"],
        2,
        &["cutoff must be in (0, fs/2) = (0, 50) Hz, got 50"],
    );
    fails(
        &["replay", spec, "--motion", &p, "--derivatives", "savgol", "--window", "99", "--poly", "30"],
        2,
        &["Savitzky-Golay fit of order 30 over 99 samples is numerically singular"],
    );
    // Beyond any sound order, refused before the fit is tried (--poly 1000 took seconds).
    fails(
        &["replay", spec, "--motion", &p, "--derivatives", "savgol", "--window", "99", "--poly", "60"],
        2,
        &[
            "--window 99 --poly 60: Savitzky-Golay polynomial order 60 is above 32, beyond any fit that is numerically sound in f64",
        ],
    );
    fails(
        &["replay", spec, "--motion", &p, "--derivatives", "savgol", "--window", "99999999999"],
        2,
        &["ok.csv has 100 samples, fewer than the Savitzky-Golay window of 99999999999"],
    );
    // Too short for the Butterworth's edge padding: refused, not differentiated wrongly (four
    // rows of phi = 0.4 t gave phi_dot 0.007-0.11).
    let short = w("four_rows.csv", "time,phi,alpha\n0,0,0\n0.01,0.004,0\n0.02,0.008,0\n0.03,0.012,0\n");
    fails(
        &["replay", spec, "--motion", &short],
        2,
        &["four_rows.csv has 4 samples; the zero-phase Butterworth of order 6 needs more than 21"],
    );
    // One gap far longer than the step: no uniform grid of a hundred million points.
    let p = w("gap.csv", "time,phi,alpha\n0,0,0\n0.001,0,0\n0.002,0,0\n100000,0,0\n100000.001,0,0\n");
    fails(
        &["replay", spec, "--motion", &p],
        2,
        &["gap.csv: error: the time column spans", "the longest gap is 99999.998 s after data row 3"],
    );
    fails(
        &["compare", "--predicted", &p, "--measured", &p, "--column", "phi"],
        2,
        &["would need", "the times have a gap far longer than the step"],
    );
}

/// A torque beyond f64 (`a2 sin(alpha) cos(alpha) phi_dot^2` with phi_dot = 1e200) is refused,
/// naming its row.
#[test]
fn torques_too_large_for_f64_and_repeated_equations_are_refused() {
    let d = tmpdir("replay-cli", "overflow");
    let spec = "specs/single_gyro.yaml";
    let input = d.join("states.csv");
    let header = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n";
    std::fs::write(&input, format!("{header}0.1,0,0,0,0,0,0,1000,0\n0.1,1e200,0,0.5,0,0,0,1000,0\n")).unwrap();
    fails(&["eval", spec, "--input", &s(&input)], 2, &["states.csv:3: error: row 2: tau_alpha is "]);
    fails(&["eval", spec, "--input", &s(&input), "--set", "z_H=1e300"], 2, &["states.csv:2: error: row 1: tau_phi is"]);
    let syn = synthetic("repeat");
    // A lag window wider than the recording names the flag that sets it (the hint had been put
    // on the filter's error instead of the lag search's).
    failed(
        syn.identify(&["--max-lag", "1000"]),
        "identify --max-lag 1000",
        2,
        &["samples are too few for a lag search within", "(the window is --max-lag; --max-lag 0 for none)"],
    );
    failed(
        syn.identify(&["--coordinate", "phi", "--coordinate", "phi"]),
        "identify --coordinate phi --coordinate phi",
        2,
        &["--coordinate `phi` is given twice"],
    );
    // The same recording twice, its measured file by name or through a symlink (its samples had
    // doubled silently).
    #[allow(unused_mut)]
    let mut again = vec![syn.measured.clone()];
    #[cfg(unix)]
    {
        let link = d.join("measured-link.csv");
        std::os::unix::fs::symlink(&syn.measured, &link).unwrap();
        again.push(link);
    }
    for again in again {
        let (m, t) = (s(&syn.motion), s(&syn.measured));
        fails(
            &["identify", spec, "--motion", &m, "--measured", &t, "--motion", &m, "--measured", &s(&again)],
            2,
            &["is given twice (as --motion", "each recording enters the fit once"],
        );
    }
    // Torques on a clock that never meets the motion's.
    let mut shifted = String::new();
    for (i, l) in std::fs::read_to_string(&syn.measured).unwrap().lines().enumerate() {
        let (t, rest) = l.split_once(',').unwrap();
        shifted += &if i == 0 { format!("{l}\n") } else { format!("{},{rest}\n", t.parse::<f64>().unwrap() + 1000.0) };
    }
    let late = d.join("late.csv");
    std::fs::write(&late, shifted).unwrap();
    fails(
        &["identify", spec, "--motion", &s(&syn.motion), "--measured", &s(&late)],
        2,
        &["late.csv: error: 0 of its samples", "the two files' clocks do not overlap"],
    );
}

#[test]
fn bad_params_files_name_line_and_key() {
    let d = tmpdir("replay-cli", "bad-params");
    let states = d.join("s.csv");
    std::fs::write(
        &states,
        "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0,0,0,0,0,0,0,0,0\n",
    )
    .unwrap();
    let cases = [
        (
            "p1.yaml",
            "parameters:\n  z_h: 0.1\n",
            "p1.yaml:2:3: error: at `parameters.z_h`: the spec has no parameter `z_h`",
            "did you mean `z_H`?",
        ),
        (
            "p2.yaml",
            "groups:\n  a3: 3.1\n  a33: 1\n",
            "p2.yaml:3:3: error: at `groups.a33`: the spec has no regressor column `a33`",
            "did you mean",
        ),
        (
            "p3.yaml",
            "parameters:\n  z_H: high\n",
            "p3.yaml:2:8: error: at `parameters.z_H`: expected a number (SI units), found the text `high`",
            "",
        ),
        (
            "p4.yaml",
            "paramters:\n  z_H: 1\n",
            "p4.yaml:1:1: error: at `paramters`: unknown key `paramters`",
            "did you mean `parameters`?",
        ),
        ("p5.yaml", "groups: [a1, a2]\n", "p5.yaml:1:9: error: at `groups`: expected a mapping `name: value`", ""),
        ("p6.yaml", "parameters: {z_H: 1\n", "p6.yaml:", "invalid YAML"),
        ("p7.yaml", "", "p7.yaml:1:1: error: the file is empty", ""),
        (
            "p8.yaml",
            "rig:\n  terms: {a_tangental: 1}\n",
            "p8.yaml:2:11: error: at `rig.terms.a_tangental`: unknown key",
            "did you mean `a_tangential`?",
        ),
        (
            // (Read as 0 without a word until helper-61; the groups' numbers were refused.)
            "p12.yaml",
            "rig:\n  terms: {cage_roll: 1e-400}\n",
            "p12.yaml:2:22: error: at `rig.terms.cage_roll`: `1e-400` is below the smallest 64-bit float",
            "write 0 if you mean it",
        ),
        (
            // Nor with a spec that is not a rig layout (two head coordinates).
            "p11.yaml",
            "rig:\n  coordinate: phi\n  foo: 1\n",
            "p11.yaml:3:3: error: at `rig.foo`: unknown key `foo`",
            "",
        ),
        (
            // eval does not apply the rig section but does not ignore a broken one either.
            "p10.yaml",
            "rig:\n  foo: 1\n",
            "p10.yaml:2:3: error: at `rig.foo`: unknown key `foo`",
            "the keys here are coordinate, terms, without_sensor2, pipeline",
        ),
        (
            "p9.yaml",
            "rig:\n  coordinate: alpha\n",
            "p9.yaml:2:15: error: at `rig.coordinate`: the file was fitted for the coordinate `alpha`, but the spec's head coordinate is `phi`",
            "",
        ),
    ];
    let st = s(&states);
    let tilted_states = d.join("tilted.csv");
    let names = ["theta", "phi", "alpha", "gamma"];
    let header: Vec<String> = names.iter().flat_map(|c| ["", "_dot", "_ddot"].map(|x| format!("{c}{x}"))).collect();
    std::fs::write(&tilted_states, format!("{}\n{}\n", header.join(","), vec!["0"; header.len()].join(","))).unwrap();
    for (name, text, msg, help) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let ps = s(&p);
        let tilted = s(&tilted_states);
        let args: Vec<&str> = if name == "p11.yaml" {
            vec!["eval", "specs/tilted_mount.yaml", "--input", &tilted, "--params", &ps]
        } else if name == "p8.yaml" || name == "p9.yaml" {
            vec![
                "rig",
                "validate",
                "specs/single_gyro.yaml",
                "--data",
                "/nonexistent-dir",
                "--params",
                &ps,
                "--table",
                "/dev/null",
            ]
        } else {
            vec!["eval", "specs/single_gyro.yaml", "--input", &st, "--params", &ps]
        };
        fails(&args, 2, &[msg, help]);
    }
    // A length in mm in a file that is SI: used (it may be meant) but warned about at its line.
    let p = d.join("mm.yaml");
    std::fs::write(&p, "parameters:\n  m_H: 4.2\n  z_H: 100\n").unwrap();
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &st, "--params", &s(&p)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: ")
            && err.contains("mm.yaml:3: parameters.z_H = 1e2 is 1.000e3 times the spec's 1e-1 (SI)"),
        "{err}"
    );
    assert!(!err.contains("m_H"), "{err}");
    // As far the other way (a mass in tonnes).
    std::fs::write(&p, "parameters:\n  m_H: 0.00238453\n").unwrap();
    let o = gyrodyn(&["eval", "specs/single_gyro.yaml", "--input", &st, "--params", &s(&p)]);
    assert!(stderr(&o).contains("mm.yaml:2: parameters.m_H = 2.38453e-3 is 1.000e-3 times"), "{}", stderr(&o));
    // Angles by the full turn only: degrees are warned about, a small angle is not.
    let tilted = d.join("tilted.csv");
    std::fs::write(&tilted, "theta,theta_dot,theta_ddot,phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot\n0,0,0,0,0,0,0,0,0,0,0,0\n").unwrap();
    for (tilt, warned) in [("20", true), ("0.001", false)] {
        std::fs::write(&p, format!("parameters:\n  tilt: {tilt}\n")).unwrap();
        let o = gyrodyn(&["eval", "specs/tilted_mount.yaml", "--input", &s(&tilted), "--params", &s(&p)]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(stderr(&o).contains("parameters.tilt = 20 rad is more than a full turn"), warned, "{}", stderr(&o));
        assert_eq!(stderr(&o).contains("warning"), warned, "{}", stderr(&o));
    }
}

/// Time stamps written coarser than the sampling interval (62.5 Hz to 10 ms: steps of 10 and 20
/// ms, median 20 ms): the uniform grid the derivatives are computed on has the recorder's 16 ms
/// (it had the median's 20 ms), and the torques match those from exact stamps to the stamps' own
/// rounding error.
#[test]
fn stamps_rounded_coarser_than_the_interval_keep_the_recorders_grid() {
    let dir = tmpdir("replay-cli", "coarse-stamps");
    let write = |name: &str, decimals: usize| {
        let mut text = String::from("time,phi,alpha\n");
        for i in 0..1500 {
            let t = i as f64 * 0.016;
            text += &format!("{t:.decimals$},{:.9},{:.9}\n", phi(t), alpha(t));
        }
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let replay = |path: &std::path::Path| {
        let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(path)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let rows = table(&stdout(&o));
        let tau: Vec<f64> = rows[1..].iter().map(|r| r[1].parse().unwrap()).collect();
        (tau, stderr(&o))
    };
    let (exact, _) = replay(&write("exact.csv", 3));
    let (coarse, notes) = replay(&write("coarse.csv", 2));
    let grid: f64 = notes
        .split("derivatives are computed on a uniform ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no grid note in {notes}"));
    assert!((grid - 0.016).abs() < 2e-5, "grid {grid} s");
    // Inside the smoother's start-up at both ends.
    let inner = 100..1400;
    let range = exact[inner.clone()].iter().cloned().fold(f64::MIN, f64::max)
        - exact[inner.clone()].iter().cloned().fold(f64::MAX, f64::min);
    let rms = (inner.clone().map(|i| (coarse[i] - exact[i]).powi(2)).sum::<f64>() / inner.len() as f64).sqrt();
    assert!(rms < 0.005 * range, "rms {rms} of a range {range}");
}

/// Equations of very different noise fitted together are weighted by their residuals, so the
/// reported standard errors are the estimates' spread: over 60 noise seeds each column's standard
/// error is within 0.75–1.33 of the estimates' standard deviation, with `tau_phi` 10 times noisier
/// than `tau_alpha` and the clocks trusted (`--max-lag 0`; one variance for both had put the ratio
/// at 0.57–0.60 for `tau_phi`'s columns and 1.8 and 7.0 for `a5` and `b_alpha`, helper-42's Monte
/// Carlo), and with `tau_phi` 1000 times more precise and the lag fitted (weights taken at the
/// cross-correlation's lag and never again had put `tau_phi`'s columns at 5–14 times their spread,
/// helper-46's). Exact motion (`sine`, `--derivatives none`), torques from `replay` at changed
/// values.
#[test]
fn identify_weights_equations_by_their_noise_so_standard_errors_are_the_spread() {
    let dir = tmpdir("replay-cli", "weighted");
    let sine = gyrodyn(&[
        "sine",
        "--sine",
        "phi=0.3,0.5",
        "--sine",
        "phi=0.1,1.3",
        "--sine",
        "alpha=0.2,0.7",
        "--duration",
        "20",
        "--rate",
        "100",
    ]);
    assert!(sine.status.success(), "{}", stderr(&sine));
    let motion = dir.join("motion.csv");
    std::fs::write(&motion, stdout(&sine)).unwrap();
    let truth = dir.join("truth.yaml");
    std::fs::write(&truth, "parameters:\n  z_H: 0.09\n  b_phi: 0.02\n  b_alpha: 0.001\n").unwrap();
    let exact = gyrodyn(&[
        "replay",
        "specs/single_gyro.yaml",
        "--motion",
        &s(&motion),
        "--derivatives",
        "none",
        "--params",
        &s(&truth),
    ]);
    assert!(exact.status.success(), "{}", stderr(&exact));
    let csv = Csv::parse(&stdout(&exact));
    let (time, phi, alpha) = (csv.col("time"), csv.col("tau_phi"), csv.col("tau_alpha"));
    let groups = ["a1", "b_phi", "a3", "a5", "b_alpha"];
    for (sd_phi, sd_alpha, max_lag, rms) in [(5e-3, 5e-4, "0", "tau_phi 5.0"), (5e-6, 5e-3, "1", "tau_phi 5.0")] {
        let (mut values, mut errors) = (vec![Vec::new(); groups.len()], vec![Vec::new(); groups.len()]);
        let mut rng = Rng::new(0x3E16);
        for seed in 0..60 {
            // Uniform noise of rms `sd`.
            let mut noise = |sd: f64| (rng.unit() * 2.0 - 1.0) * sd * 3f64.sqrt();
            let mut text = String::from("time,tau_phi,tau_alpha\n");
            for i in 0..time.len() {
                text += &format!("{},{:.17e},{:.17e}\n", time[i], phi[i] + noise(sd_phi), alpha[i] + noise(sd_alpha));
            }
            let measured = dir.join(format!("measured-{max_lag}-{seed}.csv"));
            std::fs::write(&measured, text).unwrap();
            let o = gyrodyn(&[
                "identify",
                "specs/single_gyro.yaml",
                "--motion",
                &s(&motion),
                "--measured",
                &s(&measured),
                "--derivatives",
                "none",
                "--max-lag",
                max_lag,
                "--groups",
                &groups.join(","),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            if seed == 0 {
                assert!(stdout(&o).contains("# weighted least squares"), "{}", stdout(&o));
                assert!(stdout(&o).contains(&format!("residual rms {rms}")), "{}", stdout(&o));
            }
            for row in table(&stdout(&o)) {
                if let Some(g) = groups.iter().position(|g| *g == row[0]) {
                    values[g].push(row[1].parse::<f64>().unwrap());
                    errors[g].push(row[2].parse::<f64>().unwrap());
                }
            }
        }
        for (g, name) in groups.iter().enumerate() {
            let n = values[g].len() as f64;
            assert_eq!(n, 60.0, "{name}");
            let mean = values[g].iter().sum::<f64>() / n;
            let spread = (values[g].iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let reported = errors[g].iter().sum::<f64>() / n;
            let ratio = reported / spread;
            assert!(
                (0.75..1.33).contains(&ratio),
                "--max-lag {max_lag}, {name}: standard error {reported:e} against a spread of {spread:e} ({ratio:.2})"
            );
        }
    }
}

/// Times of any size keep their value in the output and print in exponent form when tiny or huge
/// (a spacing of 1e-300 s had printed 300 zeros per row; helper-61).
#[test]
fn replay_prints_tiny_and_huge_times_in_exponent_form() {
    let dir = tmpdir("replay-cli", "time-scales");
    for scale in [1e-300, 1e100] {
        let mut csv = String::from("time,phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot\n");
        for i in 0..50 {
            let x = i as f64 * 0.01;
            csv += &format!("{},{},0.1,0,{},0.2,0\n", i as f64 * scale, 0.1 * x, 0.2 * x);
        }
        let motion = dir.join("motion.csv");
        std::fs::write(&motion, csv).unwrap();
        let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&motion), "--derivatives", "none"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        let rows: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
        let second = rows[2].split(',').next().unwrap();
        assert_eq!(second, format!("{scale:e}"), "{}", rows[2]);
        assert!(rows.iter().all(|r| r.len() < 120), "{rows:?}");
    }
}

/// A torque that is not finite because of the params file's values says so and names the file
/// (it had said "the state or a parameter"): with the spec's own values the torques are finite.
#[test]
fn replay_blames_the_params_file_for_a_torque_its_values_overflow() {
    let syn = synthetic("replay-overflow");
    let p = syn.dir.join("huge.yaml");
    std::fs::write(&p, "groups:\n  a1: 1.7e308\n").unwrap();
    let o = gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", &s(&syn.motion), "--params", &s(&p)]);
    failed(
        o,
        "replay --params huge.yaml",
        2,
        &[
            "motion.csv: error: tau_phi is ",
            &format!(
                "the parameter values are too large for f64 arithmetic: with the spec's own values the torques here are finite; check --params {}; nothing was written",
                p.display()
            ),
        ],
    );
}

/// Identical series compare as identical: lag 0, correlation 1, no error, with a gap in either
/// file (the lag search had centred each on its own samples, and a 0.5 s gap in one had drawn
/// the lag to -3.7 ms, nRMSE 0.4 %) and against itself (the sub-sample refinement of a perfect
/// match had moved the lag by 1e-7 s: helper-68), also with stamps that carry their rounding
/// (helper-71).
#[test]
fn identical_series_compare_as_identical_with_a_gap_in_either() {
    let scratch = tmpdir("replay", "identical_series_compare_as_identical");
    let sine = stdout(&gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "6", "--rate", "100"]));
    let mut whole = String::from("time,tau_phi\n");
    let mut gapped = whole.clone();
    for (i, line) in sine.lines().skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        whole += &format!("{},{}\n", f[0], f[1]);
        gapped += &if (250..300).contains(&i) { format!("{},\n", f[0]) } else { format!("{},{}\n", f[0], f[1]) };
    }
    // Stamps that are uniform but for their rounding, as a clock's offset taken off writes them
    // ((1236.0478 + 0.025 i) - 1236.0478), and a rough signal: the lag search had resampled the
    // series onto a grid of its own, off the rows by that rounding, in two ways (straight lines
    // and the spline), and refined the near-perfect match off lag 0 (lag -1e-4 s, 4.9e-5 N m of
    // error, one sample not scored: helper-71).
    let mut rounded = String::from("time,tau_phi\n");
    let (base, mut x) = (1234.5678 + 4.0 * 0.37, 4_u64);
    for i in 0..400 {
        x = (x * 1103515245 + 12345) % (1 << 31);
        let t = (base + i as f64 * 0.025) - base;
        let v = 0.1 * (std::f64::consts::TAU * 0.4 * t + 4.0).sin()
            + 0.03 * (std::f64::consts::TAU * 1.7 * t).sin()
            + 0.01 * (x as f64 / (1u64 << 31) as f64 - 0.5);
        rounded += &format!("{t},{v}\n");
    }
    assert!(!rounded.contains("\n0.025,"), "the stamps carry their rounding");
    let (w, g) = (scratch.file("whole.csv", &whole), scratch.file("gapped.csv", gapped));
    let u = scratch.file("rounded.csv", rounded);
    for (p, m) in [(&w, &g), (&g, &w), (&w, &w), (&u, &u)] {
        let o = gyrodyn(&["compare", "--predicted", &s(p), "--measured", &s(m)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let row: Vec<String> = stdout(&o).lines().nth(1).unwrap().split(',').map(str::to_string).collect();
        // column,nrmse_raw,nrmse_2hz,max_error,lag_s,correlation,offset,samples
        assert_eq!(&row[1..6], ["0.000000", "0.000000", "0", "0.0000", "1.0000"], "{} against {}: {row:?}", s(p), s(m));
        assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    }
    // A common span too short for what is scored on it had been scored, and said to be
    // (helper-68): every sample of it lies in the comparison filter's start-up, so nothing is
    // scored, with or without a lag search, and the message says how long each is and what to do.
    let short: String = whole.lines().take(51).map(|l| format!("{l}\n")).collect(); // 50 samples, 0.49 s
    let short = s(&scratch.file("short.csv", short));
    let cmp = |p: &str, extra: &[&str]| {
        let mut args = vec!["compare", "--predicted", p, "--measured", p];
        args.extend_from_slice(extra);
        gyrodyn(&args)
    };
    failed(
        cmp(&short, &["--max-lag", "0"]),
        "short span",
        2,
        &[
            "short.csv, column `tau_phi`: the common span, 0.490 s (0.000..0.490 s, measured clock), is shorter than the comparison filter's start-up at both ends, 2 x 2.000 s (4 / --filter-hz 2 at --filter-order 6): nrmse_2hz would score that start-up alone, so nothing is scored; record longer (a common span of at least 4.000 s), or raise --filter-hz above 16.7 (the start-up is 4 / cutoff s at each end up to order 6)",
        ],
    );
    // Above order 6 the start-up is longer, and said so, to four digits.
    failed(
        cmp(&short, &["--max-lag", "0", "--filter-order", "8"]),
        "order 8",
        2,
        &["2 x 2.653 s (5.307 / --filter-hz 2 at --filter-order 8, longer above order 6)"],
    );
    // 3 s with the default lag search: the lag rests on that start-up too.
    let three: String = whole.lines().take(301).map(|l| format!("{l}\n")).collect();
    let three = s(&scratch.file("three.csv", three));
    failed(
        cmp(&three, &[]),
        "3 s span",
        2,
        &[
            "the common span, 2.990 s",
            "nrmse_2hz would score that start-up alone, and so would the lag, searched on the same filter",
            "raise --filter-hz above 2.69",
        ],
    );
    // A window inside the start-up of a long enough span is refused the same way, naming the
    // span outside it; the cutoffs the messages give are enough.
    failed(
        cmp(&s(&w), &["--window", "0:1.5"]),
        "window in the start-up",
        2,
        &[
            "the evaluation window --window 0:1.5 holds no scored sample outside the comparison filter's start-up at the ends of the common span 0.000..6.000 s, its first and last 2.000 s (4 / --filter-hz 2 at --filter-order 6): nrmse_2hz would score that start-up alone, so nothing is scored; give a --window that reaches into 2.000..4.000 s, or raise --filter-hz above 2.67",
        ],
    );
    // A span long enough whose values past the start-up are missing in one file is told so,
    // not to record longer (helper-78: the 6 s file had been).
    let holed: String = whole
        .lines()
        .map(|l| match l.split_once(',') {
            Some((t, _)) if t.parse::<f64>().is_ok_and(|t| t > 1.99 && t < 4.01) => format!("{t},\n"),
            _ => format!("{l}\n"),
        })
        .collect();
    let holed = s(&scratch.file("holed.csv", holed));
    let o = gyrodyn(&["compare", "--predicted", &s(&w), "--measured", &holed]);
    failed(
        o,
        "values missing past the start-up",
        2,
        &[
            "the 201 samples past the start-up (2.000..4.000 s) have no value in one of the files (empty cells or dropouts): fill them, or compare where both files have values",
        ],
    );
    for (p, extra) in [
        (&short, &["--max-lag", "0", "--filter-hz", "16.7"][..]),
        (&three, &["--filter-hz", "2.69"][..]),
        (&s(&w), &["--window", "0:1.5", "--filter-hz", "2.67"][..]),
        (&s(&w), &["--window", "0:2"][..]),
    ] {
        let o = cmp(p, extra);
        assert!(o.status.success(), "{p} {extra:?}: {}", stderr(&o));
    }
    // A static window holding the whole common span is scored, with a warning.
    let o = cmp(&s(&w), &["--static", "0:6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("the static window 0..6 s holds the whole common span: the offset takes out the mean difference"),
        "{}",
        stderr(&o)
    );
}

/// A motion file without a gimbal's column is told what it needs: the coordinates that are
/// neither wheels at their nominal speed (which may be left out) nor free, and that the gimbal
/// can be integrated instead (the message had listed the wheel as needed and not named --free:
/// helper-74).
#[test]
fn a_missing_gimbal_column_names_what_is_needed_and_free() {
    let scratch = tmpdir("replay", "missing-gimbal");
    let head = stdout(&gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--duration", "2"]));
    let head = s(&scratch.file("head.csv", head));
    for extra in [&[][..], &["--derivatives", "none"][..]] {
        let mut args = vec!["replay", "specs/single_gyro.yaml", "--motion", &head];
        args.extend(extra);
        let need = if extra.is_empty() {
            "a motion file needs a column per coordinate (`phi`, `alpha`); `c_dot`, `c_ddot` are optional"
        } else {
            "with --derivatives none every coordinate needs `c`, `c_dot` and `c_ddot`"
        };
        failed(
            gyrodyn(&args),
            &format!("replay {extra:?}"),
            2,
            &[
                "head.csv:1: error: missing column `alpha`; ",
                need,
                "`gamma` may be left out (a wheel left out spins at the spec's nominal speed); or integrate a gyroscope's coordinate the file does not give from the equations (a passive gimbal): --free alpha (the header is `time,phi,phi_dot,phi_ddot`)",
            ],
        );
    }
}

/// With `--derivatives none` a given rate a hundred times off the differences of its column is
/// warned about (a time column in ms had been read as seconds with no word of it: helper-74);
/// the file as `sine` writes it draws no such warning.
#[test]
fn given_rates_far_from_their_columns_differences_are_warned_about() {
    let scratch = tmpdir("replay", "rates-in-ms");
    let sine = stdout(&gyrodyn(&["sine", "--sine", "phi=0.3,0.5", "--sine", "alpha=0.1,1", "--duration", "4"]));
    let mut ms = String::new();
    for (i, line) in sine.lines().enumerate() {
        match line.split_once(',') {
            Some((t, rest)) if i > 0 => ms += &format!("{},{rest}\n", t.parse::<f64>().unwrap() * 1000.0),
            _ => ms += &format!("{line}\n"),
        }
    }
    let (good, ms) = (s(&scratch.file("s.csv", sine)), s(&scratch.file("ms.csv", ms)));
    let run = |f: &str| gyrodyn(&["replay", "specs/single_gyro.yaml", "--motion", f, "--derivatives", "none"]);
    let o = run(&good);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = run(&ms);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("ms.csv: the given `phi_dot` is 1000 times the rate of change of `phi` (its differences over the time column; rms 0.6663 against 6.663e-4): are the times in ms, or the rate in another unit?"),
        "{}",
        stderr(&o)
    );
}
