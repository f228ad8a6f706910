//! The data study behind the pipeline's defaults: leave-one-experiment-out validation of the
//! neck-torque model on the thesis's raw recordings.
//!
//! ```sh
//! cargo run --release -p gyrodyn-replay --example thesis_study [-- DATA_DIR [OUT_DIR]]
//! ```
//!
//! `DATA_DIR` defaults to `../shared/thesis-data` next to the workspace; SVG plots go to
//! `OUT_DIR` (default `target/replay-study`). Prints the geometry check, the dropouts, the
//! leave-one-out table of the recommended pipeline, a comparison of regressor sets, filter
//! settings and tracker-outlier rules, and the groups fitted on all experiments with their
//! standard errors.

use std::path::PathBuf;

use gyrodyn_replay::kinematics::sensor_axis;
use gyrodyn_replay::pipeline::{
    CAGE_STAND_INS, FoldResult, PipelineConfig, RECOMMENDED, Regressor, Replay, fit_with_lags, leave_one_out,
    nested_choice,
};
use gyrodyn_replay::plot::{Line, TorquePlot};
use gyrodyn_replay::rig::{Experiment, THESIS_EXPERIMENTS};
use gyrodyn_replay::series::is_dropout;

fn summary(folds: &[FoldResult]) -> (f64, f64, f64, f64, f64) {
    let n = folds.len() as f64;
    let mean = |f: &dyn Fn(&FoldResult) -> f64| folds.iter().map(f).sum::<f64>() / n;
    let a2 = mean(&|f| f.sets[0].nrmse_2hz);
    let b2 = mean(&|f| f.sets[1].nrmse_2hz);
    let raw = (mean(&|f| f.sets[0].nrmse_raw) + mean(&|f| f.sets[1].nrmse_raw)) / 2.0;
    let worst = folds.iter().flat_map(|f| [f.sets[0].nrmse_2hz, f.sets[1].nrmse_2hz]).fold(0.0, f64::max);
    let rawa = mean(&|f| f.sets[0].nrmse_raw);
    (a2 * 100.0, b2 * 100.0, worst * 100.0, raw * 100.0, rawa * 100.0)
}

/// Least-squares slope of the cage roll against phi over set A (tracker samples).
fn roll_slope(r: &Replay) -> f64 {
    let k = &r.kin;
    let (lo, hi) = r.sets[0];
    let idx: Vec<usize> = (0..k.time.len()).filter(|&i| k.time[i] >= lo && k.time[i] <= hi).collect();
    let sxy: f64 = idx.iter().map(|&i| k.phi[i] * k.cage_roll[i]).sum();
    let sxx: f64 = idx.iter().map(|&i| k.phi[i] * k.phi[i]).sum();
    sxy / sxx
}

/// How tracker outliers are told apart from noise in [`reject_outliers`].
#[derive(Clone, Copy)]
enum OutlierRule {
    /// Hampel: a feature further than `t` x 1.4826 x its MAD within `half` valid samples either side
    /// from that window's median (the local scale).
    Hampel { half: usize, t: f64 },
    /// The 3-D deviation of position (mm) or coil axis (deg) from the median of the valid samples
    /// within `window_s`, against `k` x the median deviation over the recording (a global scale).
    GlobalScale { window_s: f64, k: f64 },
}

/// Marks tracker samples that disagree with their neighbours as dropouts (all six channels), so
/// that the pipeline interpolates across them; returns how many were marked.
fn reject_outliers(exp: &mut Experiment, rule: OutlierRule) -> usize {
    let time = exp.aurora.time.clone();
    let mut marked = 0;
    for track in [&mut exp.aurora.s1, &mut exp.aurora.s2] {
        let valid: Vec<usize> =
            (0..track.len()).filter(|&i| track.channels().iter().all(|c| !is_dropout(c[i]))).collect();
        let feature = |i: usize| -> [f64; 6] {
            let u = sensor_axis(track.rz[i], track.ry[i], track.rx[i]) * 180.0 / std::f64::consts::PI;
            [track.tx[i], track.ty[i], track.tz[i], u.x, u.y, u.z]
        };
        let f: Vec<[f64; 6]> = valid.iter().map(|&i| feature(i)).collect();
        let median = |mut v: Vec<f64>| -> f64 {
            v.sort_by(f64::total_cmp);
            if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
        };
        let flagged: Vec<usize> = match rule {
            OutlierRule::Hampel { half, t } => (0..valid.len())
                .filter(|&j| {
                    let w = j.saturating_sub(half)..(j + half + 1).min(valid.len());
                    (0..6).any(|c| {
                        let m = median(f[w.clone()].iter().map(|x| x[c]).collect());
                        let mad = 1.4826 * median(f[w.clone()].iter().map(|x| (x[c] - m).abs()).collect());
                        mad > 0.0 && (f[j][c] - m).abs() > t * mad
                    })
                })
                .collect(),
            OutlierRule::GlobalScale { window_s, k } => {
                let dev: Vec<Option<(f64, f64)>> = (0..valid.len())
                    .map(|j| {
                        let nb: Vec<usize> = (0..valid.len())
                            .filter(|&q| q != j && (time[valid[q]] - time[valid[j]]).abs() <= window_s)
                            .collect();
                        if nb.len() < 2 {
                            return None;
                        }
                        let m: Vec<f64> = (0..6).map(|c| median(nb.iter().map(|&q| f[q][c]).collect())).collect();
                        let d = |r: std::ops::Range<usize>| r.map(|c| (f[j][c] - m[c]).powi(2)).sum::<f64>().sqrt();
                        Some((d(0..3), d(3..6)))
                    })
                    .collect();
                let sp = median(dev.iter().flatten().map(|d| d.0).collect());
                let su = median(dev.iter().flatten().map(|d| d.1).collect());
                (0..valid.len()).filter(|&j| dev[j].is_some_and(|(p, u)| p > k * sp || u > k * su)).collect()
            }
        };
        for &j in &flagged {
            for c in track.channels_mut() {
                c[valid[j]] = f64::NAN;
            }
        }
        marked += flagged.len();
    }
    marked
}

fn k_len(f: &[FoldResult]) -> f64 {
    f.len() as f64
}

fn names(regs: &[Regressor]) -> String {
    regs.iter().map(|r| r.name()).collect::<Vec<_>>().join(" + ")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut args = std::env::args().skip(1);
    let data = args.next().map(PathBuf::from).unwrap_or_else(|| root.join("../shared/thesis-data"));
    let out = args.next().map(PathBuf::from).unwrap_or_else(|| root.join("target/replay-study"));
    std::fs::create_dir_all(&out)?;
    let cfg = PipelineConfig::default();
    let exps: Vec<Experiment> =
        THESIS_EXPERIMENTS.iter().map(|e| Experiment::load(&data, e)).collect::<Result<_, _>>()?;
    let replays: Vec<Replay> = exps.iter().map(|e| Replay::new(e, &cfg)).collect::<Result<_, _>>()?;

    println!("== Geometry (board axis from sensor1's coil axis x position tangents; circle check)");
    println!(
        "{:16} {:>24} {:>8} {:>9} {:>8} {:>8} {:>9} {:>13} {:>13} {:>10} {:>9}",
        "experiment",
        "axis (tracker frame)",
        "tangent",
        "radius",
        "rms",
        "axial",
        "alpha obs",
        "dropA s1/s2",
        "dropB s1/s2",
        "roll/phi A",
        "phi range"
    );
    for r in &replays {
        let k = &r.kin;
        let a = k.axis.axis;
        println!(
            "{:16} ({:+.3},{:+.3},{:+.3}) {:7.1}° {:7.1}mm {:6.2}mm {:6.2}mm {:9.3} {:>13} {:>13} {:10.2} {:6.3}rad",
            r.name,
            a.x,
            a.y,
            a.z,
            k.axis.tangent_angle_deg,
            k.circle.radius * 1e3,
            k.circle.rms * 1e3,
            k.circle.axial_rms * 1e3,
            k.alpha_observability,
            format!("{}/{}", r.set_dropouts[0].0, r.set_dropouts[0].1),
            format!("{}/{}", r.set_dropouts[1].0, r.set_dropouts[1].1),
            roll_slope(r),
            k.phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - k.phi.iter().cloned().fold(f64::INFINITY, f64::min),
        );
    }

    println!("\n== Regressor sets (leave one experiment out; mean nRMSE %)");
    let sets: Vec<(&str, Vec<Regressor>)> = vec![
        ("engine: inertia + gravity", vec![Regressor::PhiDdot, Regressor::SinPhi, Regressor::CosPhiMinusOne]),
        (
            "engine + damping + gyro",
            vec![
                Regressor::PhiDdot,
                Regressor::SinPhi,
                Regressor::CosPhiMinusOne,
                Regressor::PhiDot,
                Regressor::Gyroscopic,
            ],
        ),
        (
            "engine + centripetal",
            vec![Regressor::PhiDdot, Regressor::SinPhi, Regressor::CosPhiMinusOne, Regressor::PhiDotSq],
        ),
        (
            "engine + a_tangential",
            vec![Regressor::PhiDdot, Regressor::SinPhi, Regressor::CosPhiMinusOne, Regressor::AccelTangential],
        ),
        ("engine + a_tangential + cage_roll", RECOMMENDED[..5].to_vec()),
        ("+ d_tangential (recommended without cage_roll_lag)", RECOMMENDED[..6].to_vec()),
        ("recommended", RECOMMENDED.to_vec()),
        ("recommended + d_radial", [&RECOMMENDED[..], &[Regressor::DispRadial]].concat()),
        (
            "recommended without the cage terms (as without sensor2)",
            RECOMMENDED
                .iter()
                .copied()
                .filter(|r| !matches!(r, Regressor::CageRoll | Regressor::CageRollLag))
                .collect(),
        ),
        (
            "the same + the cage's stand-ins (tilt_*, no sensor2)",
            RECOMMENDED
                .iter()
                .copied()
                .filter(|r| !matches!(r, Regressor::CageRoll | Regressor::CageRollLag))
                .chain(CAGE_STAND_INS)
                .collect(),
        ),
        (
            "recommended + a_radial + phi_dot^2 + phi_dot + gyro",
            [
                &RECOMMENDED[..],
                &[Regressor::AccelRadial, Regressor::PhiDotSq, Regressor::PhiDot, Regressor::Gyroscopic],
            ]
            .concat(),
        ),
    ];
    println!("{:55} {:>8} {:>8} {:>8} {:>8}", "regressors", "A 2Hz", "B 2Hz", "max 2Hz", "raw");
    for (label, regs) in &sets {
        let folds = leave_one_out(&replays, regs, &cfg)?;
        let (a, b, w, raw, _) = summary(&folds);
        println!("{label:55} {a:8.2} {b:8.2} {w:8.2} {raw:8.2}");
    }

    println!("\n== Filter settings, recommended regressors (mean nRMSE %)");
    println!("{:55} {:>8} {:>8} {:>8} {:>8}", "setting", "A 2Hz", "B 2Hz", "max 2Hz", "raw");
    let variants: Vec<(String, PipelineConfig)> = {
        let mut v = Vec::new();
        for (fphi, fpos) in [(3.0, 3.0), (4.0, 4.0), (4.0, 3.0), (5.0, 3.0), (6.0, 3.0), (4.0, 2.0)] {
            let mut c = PipelineConfig::default();
            c.phi_filter.cutoff_hz = fphi;
            c.position_filter.cutoff_hz = fpos;
            v.push((format!("phi {fphi} Hz, position {fpos} Hz (order 6)"), c));
        }
        for order in [4, 8] {
            let mut c = PipelineConfig::default();
            c.phi_filter.order = order;
            c.position_filter.order = order;
            c.cage_filter.order = order;
            v.push((format!("order {order}"), c));
        }
        let c = PipelineConfig { lag_refinements: 0, ..PipelineConfig::default() };
        v.push(("no lag refinement (xcorr with sin(phi) only)".into(), c));
        let c = PipelineConfig { static_window_s: 2.0, ..PipelineConfig::default() };
        v.push(("static window 2 s".into(), c));
        v
    };
    for (label, c) in &variants {
        let rs: Vec<Replay> = exps.iter().map(|e| Replay::new(e, c)).collect::<Result<_, _>>()?;
        let folds = leave_one_out(&rs, &RECOMMENDED, c)?;
        let (a, b, w, raw, _) = summary(&folds);
        println!("{label:55} {a:8.2} {b:8.2} {w:8.2} {raw:8.2}");
    }

    println!("\n== The cage roll's delayed share: its time constant cage_roll_lag_s (recommended; mean nRMSE %)");
    println!("{:55} {:>8} {:>8} {:>8} {:>8}", "time constant", "A 2Hz", "B 2Hz", "max 2Hz", "raw");
    let taus = [0.3, 1.0, 2.0, 3.0, 5.0];
    let candidates: Vec<PipelineConfig> =
        taus.iter().map(|&tau| PipelineConfig { cage_roll_lag_s: tau, ..PipelineConfig::default() }).collect();
    let choice = nested_choice(&exps, &candidates, &RECOMMENDED)?;
    for (tau, folds) in taus.iter().zip(&choice.outer) {
        let (a, b, w, raw, _) = summary(folds);
        println!("{:55} {a:8.2} {b:8.2} {w:8.2} {raw:8.2}", format!("{tau} s"));
    }
    let (a, b, w, raw, _) = summary(&choice.folds);
    println!("{:55} {a:8.2} {b:8.2} {w:8.2} {raw:8.2}", "nested (each fold picks on the others alone)");
    let picked: Vec<String> = choice.picked.iter().map(|&k| format!("{} s", taus[k])).collect();
    println!("picked per held-out experiment: {}", picked.join(", "));

    println!("\n== Tracker outliers marked as dropouts before interpolation (recommended; mean nRMSE %)");
    println!("{:55} {:>8} {:>8} {:>8} {:>8} {:>8}", "rule", "A 2Hz", "B 2Hz", "max 2Hz", "raw", "exp2-1 B");
    let rules = [
        ("Hampel +-3 samples, 3 sigma", OutlierRule::Hampel { half: 3, t: 3.0 }),
        ("Hampel +-5 samples, 3 sigma", OutlierRule::Hampel { half: 5, t: 3.0 }),
        ("Hampel +-5 samples, 4 sigma", OutlierRule::Hampel { half: 5, t: 4.0 }),
        ("0.15 s window, 4 x median deviation", OutlierRule::GlobalScale { window_s: 0.15, k: 4.0 }),
        ("0.15 s window, 5 x median deviation", OutlierRule::GlobalScale { window_s: 0.15, k: 5.0 }),
        ("0.15 s window, 6 x median deviation", OutlierRule::GlobalScale { window_s: 0.15, k: 6.0 }),
        ("0.15 s window, 8 x median deviation", OutlierRule::GlobalScale { window_s: 0.15, k: 8.0 }),
    ];
    for (label, rule) in rules {
        let mut marked = 0;
        let mut rs = Vec::with_capacity(exps.len());
        for e in &exps {
            let mut e = e.clone();
            marked += reject_outliers(&mut e, rule);
            rs.push(Replay::new(&e, &cfg)?);
        }
        let folds = leave_one_out(&rs, &RECOMMENDED, &cfg)?;
        let (a, b, w, raw, _) = summary(&folds);
        let e21 = folds.iter().find(|f| f.name == "exp2-trigger-1").map_or(f64::NAN, |f| f.sets[1].nrmse_2hz * 100.0);
        println!("{:55} {a:8.2} {b:8.2} {w:8.2} {raw:8.2} {e21:8.2}", format!("{label} ({marked} samples)"));
    }

    println!("\n== Recommended pipeline, leave one experiment out: {}", names(&RECOMMENDED));
    let folds = leave_one_out(&replays, &RECOMMENDED, &cfg)?;
    println!(
        "{:16} {:>3} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>8} {:>9}",
        "experiment", "set", "nrmse_raw", "nrmse_2hz", "max_err", "range", "lag", "offset", "drop s1", "drop s2"
    );
    for (f, r) in folds.iter().zip(&replays) {
        for (k, label) in ["A", "B"].iter().enumerate() {
            let m = &f.sets[k];
            println!(
                "{:16} {:>3} {:8.2}% {:8.2}% {:7.3}Nm {:7.3}Nm {:+7.3}s {:+8.4}Nm {:8} {:9}",
                f.name,
                label,
                m.nrmse_raw * 100.0,
                m.nrmse_2hz * 100.0,
                m.max_error,
                m.range,
                f.lag,
                f.offset.mean,
                r.set_dropouts[k].0,
                r.set_dropouts[k].1
            );
        }
    }
    let (a, b, w, raw, rawa) = summary(&folds);
    println!(
        "mean nrmse_2hz: set A {a:.2}%, set B {b:.2}%; worst set {w:.2}%; mean nrmse_raw {raw:.2}% (A {rawa:.2}%)"
    );

    println!("\n== Groups fitted on all experiments (lags refined), recommended regressors");
    let all: Vec<&Replay> = replays.iter().collect();
    let fit = fit_with_lags(&all, &RECOMMENDED, &cfg)?;
    let nr = RECOMMENDED.len();
    let k = folds.len() as f64;
    println!("{:12} {:>12} {:>12} {:>14}", "regressor", "coef", "OLS s.e.", "jackknife s.e.");
    for (j, reg) in RECOMMENDED.iter().enumerate() {
        let mean_f = folds.iter().map(|f| f.groups[j]).sum::<f64>() / k;
        let jack = ((k - 1.0) / k * folds.iter().map(|f| (f.groups[j] - mean_f).powi(2)).sum::<f64>()).sqrt();
        println!("{:12} {:+12.5} {:12.5} {:14.5}", reg.name(), fit.ls.coef[j], fit.ls.std_err[j], jack);
    }
    println!(
        "per-experiment intercepts: {:?}",
        fit.ls.coef[nr..].iter().map(|v| (v * 1e4).round() / 1e4).collect::<Vec<_>>()
    );
    println!(
        "scaled condition number (with intercepts): {:.2}; residual rms {:.4} N m",
        fit.ls.condition, fit.ls.residual_rms
    );

    println!("\n== Is the gyroscopic term observable? Full fit with the engine's alpha terms added");
    let regs_g =
        [&RECOMMENDED[..], &[Regressor::Gyroscopic, Regressor::PhiDot, Regressor::PhiDotSq, Regressor::AccelRadial]]
            .concat();
    let fitg = fit_with_lags(&all, &regs_g, &cfg)?;
    for (j, reg) in regs_g.iter().enumerate() {
        println!("{:34} {:+12.4e} ± {:.2e}", reg.name(), fitg.ls.coef[j], fitg.ls.std_err[j]);
    }
    println!(
        "nominal I_Wzz = 1.38353e-5 kg m^2 (gamma_dot = {:.1} rad/s); condition {:.1}",
        cfg.spin_rate, fitg.ls.condition
    );

    println!(
        "\n== The gyroscopic term with the prototype's I_Wzz fixed (not fitted), added to the recommended prediction"
    );
    let i_wzz = 13835.29e-9;
    for sign in [1.0, -1.0] {
        let mut acc = [0.0f64; 2];
        let mut base = [0.0f64; 2];
        let mut gyro_rms = 0.0;
        for (f, r) in folds.iter().zip(&replays) {
            let g = r.regressors(&[Regressor::Gyroscopic], f.lag, &cfg);
            let extra: Vec<f64> = (0..g.nrows()).map(|i| sign * i_wzz * g[(i, 0)]).collect();
            let pred0: Vec<f64> = f.prediction.iter().zip(&extra).map(|(p, e)| p - f.offset.mean + e).collect();
            let off = r.offset(&pred0, f.lag)?;
            let pred: Vec<f64> = pred0.iter().map(|p| p + off.mean).collect();
            for (k, set) in [gyrodyn_replay::rig::MotionSet::A, gyrodyn_replay::rig::MotionSet::B].iter().enumerate() {
                acc[k] += r.metrics(&pred, *set, f.lag, &cfg)?.nrmse_2hz * 100.0 / k_len(&folds);
                base[k] += f.sets[k].nrmse_2hz * 100.0 / k_len(&folds);
            }
            let mask = r.set_mask(gyrodyn_replay::rig::MotionSet::A, f.lag);
            let sel: Vec<f64> = (0..extra.len()).filter(|&i| mask[i]).map(|i| extra[i]).collect();
            gyro_rms += (sel.iter().map(|v| v * v).sum::<f64>() / sel.len() as f64).sqrt() / k_len(&folds);
        }
        println!(
            "sign {sign:+}: mean nrmse_2hz A {:.2}% (without: {:.2}%), B {:.2}% (without: {:.2}%); rms of the term in set A {:.4} N m",
            acc[0], base[0], acc[1], base[1], gyro_rms
        );
    }

    // Plots.
    for (f, r) in folds.iter().zip(&replays) {
        let err: Vec<f64> = f.prediction.iter().zip(&r.torque).map(|(p, m)| p - m).collect();
        let sos = cfg.eval_filter.design(r.fs)?;
        let mf = sos.filtfilt(&r.torque)?;
        let pf = sos.filtfilt(&f.prediction)?;
        let ef: Vec<f64> = pf.iter().zip(&mf).map(|(p, m)| p - m).collect();
        let title = format!(
            "{}: leave-one-out prediction (A {:.2}% / B {:.2}% nRMSE 2 Hz)",
            r.name,
            f.sets[0].nrmse_2hz * 100.0,
            f.sets[1].nrmse_2hz * 100.0
        );
        let mut plot = TorquePlot::torque(&title, &r.time, &r.torque, &f.prediction, &err);
        plot.top[0].color = "#aaaaaa";
        plot.top.push(Line { label: "measured (2 Hz)", values: &mf, color: "#000000", width: 1.2 });
        plot.bottom.push(Line { label: "error (2 Hz)", values: &ef, color: "#d62728", width: 1.2 });
        let sa = (r.sets[0].0 + f.lag, r.sets[0].1 + f.lag, "set A");
        let sb = (r.sets[1].0 + f.lag, r.sets[1].1 + f.lag, "set B");
        plot.spans = vec![sa, sb];
        plot.write(out.join(format!("{}.svg", r.name)))?;
    }
    println!("\nplots: {}", out.display());
    Ok(())
}
