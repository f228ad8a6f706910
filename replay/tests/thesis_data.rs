//! The thesis's raw data (`../shared/thesis-data` next to the workspace): the readers on real
//! files, the geometry check, and the accuracy targets of the recommended pipeline under
//! leave-one-experiment-out validation. Skips with a message when the folder is absent.

use gyrodyn_tests::scratch::Scratch;
use std::path::PathBuf;

use gyrodyn_replay::pipeline::{
    PipelineConfig, RECOMMENDED, Regressor, Replay, leave_one_out, mean_nrmse_2hz, nested_choice,
};
use gyrodyn_replay::rig::{Experiment, THESIS_EXPERIMENTS};

#[path = "support/rig_files.rs"]
#[allow(dead_code)]
mod rig_files;

fn data_dir() -> Option<PathBuf> {
    rig_files::thesis_data(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".."))
}

#[test]
fn reads_the_published_files() {
    let Some(dir) = data_dir() else { return };
    let e = Experiment::load(&dir, "exp1-1").unwrap();
    assert_eq!(e.parts.iter().map(|r| r.len()).collect::<Vec<_>>(), vec![283, 615, 504, 143]);
    assert_eq!(e.force.time.len(), 426 + 1926);
    // Sensor1 (skull) never drops out; sensor2 (cage, next to the motor) does, mostly in set B.
    assert_eq!(e.dropouts(1), (0, 10));
    assert_eq!(e.dropouts(2), (0, 342));
    assert!((e.aurora.time[1] - 0.025).abs() < 1e-12);
}

#[test]
fn geometry_is_consistent_across_experiments() {
    let Some(dir) = data_dir() else { return };
    let cfg = PipelineConfig::default();
    for name in THESIS_EXPERIMENTS {
        let e = Experiment::load(&dir, name).unwrap();
        let k = gyrodyn_replay::pipeline::kinematics(&e, &cfg).unwrap();
        // The board axis is the tracker's y axis to within ~10 degrees, sensor1 moves on a circle
        // of ~0.2 m about it, and the orientation-derived angle explains the positions to the
        // tracker's noise level.
        assert!(k.axis.axis.y < -0.98, "{name}: axis {:?}", k.axis.axis);
        assert!(k.axis.tangent_angle_deg > 40.0, "{name}");
        assert!((0.19..0.22).contains(&k.circle.radius), "{name}: radius {}", k.circle.radius);
        assert!(k.circle.rms < 0.005, "{name}: circle rms {}", k.circle.rms);
        let range = k.phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - k.phi.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((0.3..0.8).contains(&range), "{name}: phi range {range} rad");
    }
}

#[test]
fn leave_one_out_meets_the_accuracy_targets() {
    let Some(dir) = data_dir() else { return };
    let cfg = PipelineConfig::default();
    let replays: Vec<Replay> =
        THESIS_EXPERIMENTS.iter().map(|n| Replay::new(&Experiment::load(&dir, n).unwrap(), &cfg).unwrap()).collect();
    let folds = leave_one_out(&replays, &RECOMMENDED, &cfg).unwrap();
    let n = folds.len() as f64;
    let mean_a = folds.iter().map(|f| f.sets[0].nrmse_2hz).sum::<f64>() / n;
    let mean_b = folds.iter().map(|f| f.sets[1].nrmse_2hz).sum::<f64>() / n;
    let worst = folds.iter().flat_map(|f| [f.sets[0].nrmse_2hz, f.sets[1].nrmse_2hz]).fold(0.0, f64::max);
    let raw = folds.iter().map(|f| f.sets[0].nrmse_raw + f.sets[1].nrmse_raw).sum::<f64>() / (2.0 * n);
    eprintln!(
        "LOO: A {:.2}%, B {:.2}%, worst {:.2}%, raw {:.2}%",
        mean_a * 100.0,
        mean_b * 100.0,
        worst * 100.0,
        raw * 100.0
    );
    assert!(mean_a <= 0.020, "mean nrmse_2hz set A {mean_a}");
    assert!(mean_b <= 0.020, "mean nrmse_2hz set B {mean_b}");
    assert!(worst <= 0.05, "worst set {worst}");
    assert!(raw <= 0.05, "mean nrmse_raw {raw}");
    // The gravity stiffness is stable across folds to 4 %: the sin(phi) group (-a3, the engine's
    // sign) plus the share of the tilt seen in sensor1's level displacement (d_tangential times the
    // radius, since the displacement is radius * sin(phi) when the head only rotates).
    let radius = replays.iter().map(|r| r.kin.circle.radius).sum::<f64>() / n;
    assert_eq!(RECOMMENDED[1], Regressor::SinPhi);
    assert_eq!(RECOMMENDED[5], Regressor::DispTangential);
    let g: Vec<f64> = folds.iter().map(|f| f.groups[1] + f.groups[5] * radius).collect();
    assert!(g.iter().all(|v| *v < -2.5), "gravity stiffness has the engine's sign: {g:?}");
    let (lo, hi) = g.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!((hi - lo) / hi.abs() < 0.04, "sin(phi) group across folds: {g:?}");
}

/// The time constant of the cage roll's delayed share is what nested cross-validation picks:
/// each held-out experiment's choice from 0.3, 1, 2, 3 and 5 s, made by the leave-one-out score
/// on the other seven alone, is the default (`thesis_study`'s table); and the term earns its
/// place, the mean over both sets below the 1.14 % of the pipeline without it.
#[test]
fn the_cage_roll_lag_time_constant_is_the_nested_choice() {
    let Some(dir) = data_dir() else { return };
    let exps: Vec<Experiment> = THESIS_EXPERIMENTS.iter().map(|n| Experiment::load(&dir, n).unwrap()).collect();
    let default = PipelineConfig::default().cage_roll_lag_s;
    let grid = [0.3, 1.0, 2.0, 3.0, 5.0];
    assert!(grid.contains(&default));
    let candidates: Vec<PipelineConfig> =
        grid.iter().map(|&tau| PipelineConfig { cage_roll_lag_s: tau, ..PipelineConfig::default() }).collect();
    let choice = nested_choice(&exps, &candidates, &RECOMMENDED).unwrap();
    for (name, &k) in THESIS_EXPERIMENTS.iter().zip(&choice.picked) {
        assert_eq!(grid[k], default, "held out {name}: picked {} s", grid[k]);
    }
    let k = grid.iter().position(|&t| t == default).unwrap();
    let both = mean_nrmse_2hz(&choice.outer[k]);
    let without: Vec<Regressor> = RECOMMENDED.iter().copied().filter(|r| *r != Regressor::CageRollLag).collect();
    let rs: Vec<Replay> = exps.iter().map(|e| Replay::new(e, &candidates[k]).unwrap()).collect();
    let before = mean_nrmse_2hz(&leave_one_out(&rs, &without, &candidates[k]).unwrap());
    assert!(both < 0.0105 && before > 0.011, "mean 2 Hz nRMSE {both} with cage_roll_lag, {before} without");
}

/// A set that reaches into the filters' start-up at the tracker's end (a trailing period cut to
/// 20 rows, 0.5 s) is scored only where the signals settled: its mask stops 4 / 3 Hz = 1.33 s
/// before the tracker's last sample; with the whole trailing period (2 s and more) it covers the
/// set.
#[test]
fn set_samples_within_the_filters_start_up_are_left_out() {
    let Some(dir) = data_dir() else { return };
    let cfg = PipelineConfig::default();
    let tmp = Scratch::new("settled");
    for f in Experiment::file_names("exp5-1") {
        std::fs::copy(dir.join(&f), tmp.join(&f)).unwrap();
    }
    let lag_file = tmp.join("aurora-exp5-1-raw-lag.csv");
    let text = std::fs::read_to_string(&lag_file).unwrap();
    std::fs::write(&lag_file, text.lines().take(21).collect::<Vec<_>>().join("\n") + "\n").unwrap();
    let last_scored = |r: &Replay| -> f64 {
        let lag = r.initial_lag.seconds;
        let mask = r.set_mask(gyrodyn_replay::rig::MotionSet::B, lag);
        (0..r.time.len()).filter(|&i| mask[i]).map(|i| r.time[i] - lag).fold(f64::NEG_INFINITY, f64::max)
    };
    let full = Replay::new(&Experiment::load(&dir, "exp5-1").unwrap(), &cfg).unwrap();
    let cut = Replay::new(&Experiment::load(&tmp, "exp5-1").unwrap(), &cfg).unwrap();
    let set_end = full.sets[1].1;
    assert!(set_end - last_scored(&full) < 0.02, "the whole set B is scored: {} of {set_end}", last_scored(&full));
    let t_end = *cut.kin.time.last().unwrap();
    let limit = t_end - 4.0 / cfg.cage_filter.cutoff_hz;
    assert!(
        last_scored(&cut) <= limit + 1e-9 && last_scored(&cut) > limit - 0.02,
        "{} against {limit}",
        last_scored(&cut)
    );
    assert!(cut.kin.warnings.iter().any(|w| w.contains("set B's last")), "{:?}", cut.kin.warnings);
}
