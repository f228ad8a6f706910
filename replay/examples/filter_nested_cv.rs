//! Would choosing the filter cutoffs by cross-validation generalise? Nested leave-one-out over
//! the thesis's recordings: for each held-out experiment, the cutoffs (phi and positions) are
//! chosen by the leave-one-out score on the other seven only, and the held-out experiment is
//! then predicted with them. Compared with the fixed defaults on the same folds.
//!
//! ```sh
//! cargo run --release -p gyrodyn-replay --example filter_nested_cv [-- DATA_DIR]
//! ```

use std::path::PathBuf;

use gyrodyn_replay::pipeline::{FoldResult, PipelineConfig, RECOMMENDED, mean_nrmse_2hz, nested_choice};
use gyrodyn_replay::rig::{Experiment, THESIS_EXPERIMENTS};

/// Mean 2 Hz nRMSE over both sets (%).
fn mean_2hz(folds: &[FoldResult]) -> f64 {
    mean_nrmse_2hz(folds) * 100.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let data = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| root.join("../shared/thesis-data"));
    let exps: Vec<Experiment> =
        THESIS_EXPERIMENTS.iter().map(|e| Experiment::load(&data, e)).collect::<Result<_, _>>()?;
    let defaults = PipelineConfig::default();
    let mut grid = Vec::new();
    for fphi in [3.0, 4.0, 5.0, 6.0] {
        for fpos in [2.0, 3.0, 4.0, 5.0, 6.0] {
            for fcage in [2.0, 3.0, 4.0] {
                let mut c = PipelineConfig::default();
                c.phi_filter.cutoff_hz = fphi;
                c.position_filter.cutoff_hz = fpos;
                c.cage_filter.cutoff_hz = fcage;
                grid.push(((fphi, fpos, fcage), c));
            }
        }
    }
    // For every setting the outer folds (fit on 7, predict 1); per held-out experiment, the
    // setting whose leave-one-out score on the other seven is lowest.
    let configs: Vec<PipelineConfig> = grid.iter().map(|(_, c)| c.clone()).collect();
    let choice = nested_choice(&exps, &configs, &RECOMMENDED)?;
    let worst = |f: &[FoldResult]| {
        f.iter().flat_map(|x| [x.sets[0].nrmse_2hz, x.sets[1].nrmse_2hz]).fold(0.0, f64::max) * 100.0
    };
    for ((label, _), folds) in grid.iter().zip(&choice.outer) {
        println!(
            "phi {} Hz, positions {} Hz, cage {} Hz: leave-one-out {:.3} % (worst set {:.2} %)",
            label.0,
            label.1,
            label.2,
            mean_2hz(folds),
            worst(folds)
        );
    }
    let default_index = grid
        .iter()
        .position(|(_, c)| {
            c.phi_filter.cutoff_hz == defaults.phi_filter.cutoff_hz
                && c.position_filter.cutoff_hz == defaults.position_filter.cutoff_hz
                && c.cage_filter.cutoff_hz == defaults.cage_filter.cutoff_hz
        })
        .ok_or("the defaults are not in the grid")?;
    println!("\nheld out        chosen (phi, pos, cage)   nested A / B        defaults A / B");
    let fixed: Vec<FoldResult> = choice.outer[default_index].clone();
    for (i, name) in THESIS_EXPERIMENTS.iter().enumerate() {
        let best = choice.picked[i];
        let (n, d) = (&choice.folds[i], &fixed[i]);
        println!(
            "{name:15} ({}, {}, {})              {:.2} / {:.2} %       {:.2} / {:.2} %",
            grid[best].0.0,
            grid[best].0.1,
            grid[best].0.2,
            n.sets[0].nrmse_2hz * 100.0,
            n.sets[1].nrmse_2hz * 100.0,
            d.sets[0].nrmse_2hz * 100.0,
            d.sets[1].nrmse_2hz * 100.0
        );
    }
    println!(
        "\nmean 2 Hz nRMSE: nested choice {:.3} % (worst set {:.2} %), defaults {:.3} % (worst set {:.2} %)",
        mean_2hz(&choice.folds),
        worst(&choice.folds),
        mean_2hz(&fixed),
        worst(&fixed)
    );
    Ok(())
}
