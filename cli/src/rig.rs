//! `gyrodyn rig identify` and `gyrodyn rig validate`: the thesis rig's
//! recordings (NDI Aurora + ATI Gamma, `docs/validation.md`) through the
//! replay pipeline and the spec's regressor form. The numerical work is in
//! `rigfit.rs`; this module reads directories and params files and writes
//! tables, plots and params files.

use crate::Failure;
use crate::numbers::{cell, fixed, fixed_signed, plain};
use crate::params::ParamsFile;
use crate::rigfit::{self, Coefs, HeadModel, Identified, NTERMS, Prediction, RigExp, RigTerm};
use gyrodyn_deriver::Output;
use gyrodyn_deriver::diag::suggest;
use gyrodyn_deriver::regressor::Regressor;
use gyrodyn_deriver::yaml::{Node, Value};
use gyrodyn_replay::pipeline::{FilterSpec, PipelineConfig};
use gyrodyn_replay::plot::{Line, TorquePlot};
use gyrodyn_replay::rig::{Experiment, MotionSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Experiments in a directory: every `aurora-<exp>-raw-a.csv`, in natural order (numbers as numbers).
pub fn discover(dir: &Path) -> Result<Vec<String>, Failure> {
    let rd = std::fs::read_dir(dir).map_err(|e| Failure {
        code: 1,
        message: format!("error: cannot read the directory {}: {e}", dir.display()),
    })?;
    let mut names: Vec<String> = rd
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter_map(|f| f.strip_prefix("aurora-").and_then(|r| r.strip_suffix("-raw-a.csv")).map(str::to_string))
        .filter(|n| !n.is_empty())
        .collect();
    names.sort_by(|a, b| natural_order(a, b));
    if names.is_empty() {
        return Err(Failure::input(format!(
            "error: no experiments in {}: expected files aurora-<exp>-raw-{{init,a,b,lag}}.csv and force-<exp>-raw{{-init,}}.csv (see docs/validation.md)",
            dir.display()
        )));
    }
    Ok(names)
}

/// Names compared with their digit runs as numbers (`exp2-1` before `exp10-1`), then as text.
fn natural_order(a: &str, b: &str) -> std::cmp::Ordering {
    fn chunks(s: &str) -> Vec<(bool, &str)> {
        let mut out = Vec::new();
        let mut start = 0;
        let bytes = s.as_bytes();
        for i in 1..=bytes.len() {
            if i == bytes.len() || bytes[i].is_ascii_digit() != bytes[start].is_ascii_digit() {
                out.push((bytes[start].is_ascii_digit(), &s[start..i]));
                start = i;
            }
        }
        out
    }
    let (ca, cb) = (chunks(a), chunks(b));
    for ((da, x), (db, y)) in ca.iter().zip(&cb) {
        let o = if *da && *db {
            let (tx, ty) = (x.trim_start_matches('0'), y.trim_start_matches('0'));
            tx.len().cmp(&ty.len()).then_with(|| tx.cmp(ty))
        } else {
            x.cmp(y)
        };
        if o != std::cmp::Ordering::Equal {
            return o;
        }
    }
    ca.len().cmp(&cb.len()).then_with(|| a.cmp(b))
}

fn replay_failure(e: gyrodyn_replay::Error) -> Failure {
    match e {
        gyrodyn_replay::Error::Io { .. } => Failure { code: 1, message: format!("error: {e}") },
        gyrodyn_replay::Error::Csv { ref path, row, ref column, ref message } => {
            let at = if column == "-" { String::new() } else { format!("column `{column}`: ") };
            Failure::input(format!("{}:{row}: error: {at}{message}", path.display()))
        }
        other => Failure::input(format!("error: {other}")),
    }
}

/// What [`load_dir`] read: the experiments the pipeline took, and the errors of those it could
/// not (each naming its file and line, or the experiment), which the command reports after its
/// outputs ([`Loaded::finish`]).
pub struct Loaded {
    /// The experiments read, in the directory's order.
    pub exps: Vec<RigExp>,
    /// One failure per experiment that could not be read or replayed.
    pub failures: Vec<Failure>,
}

impl Loaded {
    /// The command's result once its outputs are written: `text` when every experiment was
    /// used; otherwise `text` goes to stdout and the failures follow as the error, with the
    /// worst exit code, so that one bad recording neither stops the others nor passes unnoticed.
    pub fn finish(self, text: String) -> Result<String, Failure> {
        let total = self.exps.len() + self.failures.len();
        finish_leaving_out(text, self.failures, total)
    }
}

/// [`Loaded::finish`] with `failures` of `total` experiments (those that could not be read and
/// those that could not be predicted): `text` when there are none; otherwise `text` on stdout,
/// then the failures and how many of how many were left out, as the error.
pub fn finish_leaving_out(text: String, failures: Vec<Failure>, total: usize) -> Result<String, Failure> {
    let n = failures.len();
    crate::after_others(
        text,
        failures,
        format!(
            "error: {n} of {total} experiments could not be used and are left out; the outputs hold the other {}",
            total - n
        ),
    )
}

/// The error when no experiment of `dir` could be used: its one failure itself, or all of them
/// followed by how many.
fn none_used(mut failures: Vec<Failure>, dir: &Path) -> Failure {
    let n = failures.len();
    if n == 1 {
        return failures.remove(0);
    }
    crate::join_failures(failures, format!("error: none of the {n} experiments in {} could be used", dir.display()))
}

/// An experiment that could not be predicted, as a failure naming it.
fn experiment_failure(e: &RigExp, m: &str) -> Failure {
    if m.starts_with(&format!("{}:", e.name)) {
        Failure::input(format!("error: {m}"))
    } else {
        Failure::input(format!("error: {}: {m}", e.name))
    }
}

/// Loads every experiment of a directory through the pipeline; `from` is the params file the
/// settings in `cfg` came from, to point at a setting the recordings cannot use.
///
/// An experiment that cannot be read (a row that is not a number, times that go back, a set
/// with too little of the skull's motion, ...) is left out and its error kept in
/// [`Loaded::failures`]; only when none can be used is it an error here. A setting of the params
/// file that a recording cannot use stops the command at once: it is the file's error, not the
/// recording's.
pub fn load_dir(dir: &Path, cfg: &PipelineConfig, from: Option<(&RigParams, &ParamsFile)>) -> Result<Loaded, Failure> {
    let names = discover(dir)?;
    // An incomplete experiment (a file missing) is left out with a warning, so that one partial
    // trial does not stop the others; nothing complete is an error.
    let mut complete = Vec::with_capacity(names.len());
    let mut skipped = Vec::new();
    for n in &names {
        let missing = Experiment::missing_files(dir, n);
        if missing.is_empty() {
            if Experiment::lacks_trailing_period(dir, n) {
                eprintln!(
                    "warning: experiment `{n}` has no aurora-{n}-raw-lag.csv: its offset comes from the initial static period alone, and set B's end, inside the filters' start-up, is left out"
                );
            }
            // A missing aurora static start is warned about by the pipeline, which says where
            // the rest pose comes from instead.
            if !Experiment::lacks_static_start(dir, n) && Experiment::lacks_force_static_start(dir, n) {
                eprintln!(
                    "warning: experiment `{n}` has no force-{n}-raw-init.csv: its offset comes from the force recording's trailing static period alone"
                );
            }
            complete.push(n.clone());
        } else {
            eprintln!(
                "warning: experiment `{n}` in {} is incomplete and left out: {} missing (an experiment needs aurora-{n}-raw-a.csv, aurora-{n}-raw-b.csv, force-{n}-raw.csv and a static period, aurora-{n}-raw-init.csv or aurora-{n}-raw-lag.csv; force-{n}-raw-init.csv goes with the first)",
                dir.display(),
                missing.join(", "),
            );
            skipped.push(n.clone());
        }
    }
    if complete.is_empty() {
        return Err(Failure::input(format!(
            "error: no complete experiment in {}: {} each lack files (see the warnings above)",
            dir.display(),
            skipped.join(", ")
        )));
    }
    let mut exps = Vec::with_capacity(complete.len());
    let mut failures = Vec::new();
    for n in &complete {
        let x = match Experiment::load(dir, n) {
            Err(e) => Err((false, replay_failure(e))),
            Ok(e) => RigExp::new(&e, cfg).map_err(|e| {
                let setting = matches!(e.experiment().0, gyrodyn_replay::Error::Setting { .. });
                (setting, pipeline_failure(&e, from))
            }),
        };
        match x {
            Ok(x) => {
                warn_about_recording(&x);
                exps.push(x);
            }
            Err((true, f)) => return Err(f),
            Err((false, f)) => failures.push(f),
        }
    }
    if exps.is_empty() {
        return Err(none_used(failures, dir));
    }
    Ok(Loaded { exps, failures })
}

/// Warns (stderr) about what makes part of a recording's numbers less trustworthy: a long
/// sensor1 gap, a set the force recording covers only in part.
fn warn_about_recording(x: &RigExp) {
    let n = &x.name;
    for w in x.replay.kin.warnings.iter().chain(&x.replay.warnings) {
        eprintln!("warning: {n}: {w}");
    }
    // The rig's window is the pipeline's `max_lag_s` (a params file's `rig.pipeline`), not a flag.
    for d in x.replay.initial_lag.doubts(x.replay.lag_window_s) {
        let d = d
            .replace("--max-lag", "`rig.pipeline.max_lag_s`")
            .replace("prediction and measurement", "the torque and sin(phi)");
        eprintln!("warning: {n}: the first lag search (the torque against sin(phi), before the fit): {d}");
    }
    if let Some(w) = gyrodyn_replay::series::coarse_stamps(&x.replay.recorded_times(), 1.0 / x.replay.fs) {
        eprintln!("warning: {n}: force-{n}-raw-init.csv, force-{n}-raw.csv: {w}");
    }
    for (k, c) in x.replay.set_coverage.iter().enumerate() {
        if *c < gyrodyn_replay::pipeline::FULL_SET_FORCE_COVERAGE {
            eprintln!(
                "warning: {n}: the force recording covers {:.0} % of set {}; that set is scored on the covered part",
                100.0 * c,
                ["A", "B"][k]
            );
        }
    }
}

/// Column overrides and rig-term coefficients.
pub type CoefOverrides = (Vec<(String, f64)>, [f64; NTERMS]);

/// What a params file's `rig:` section holds.
pub struct RigParams {
    /// Rig-term coefficients.
    pub terms: [f64; NTERMS],
    /// Fallback for experiments without sensor2: column overrides and terms.
    pub without_sensor2: Option<CoefOverrides>,
    /// Pipeline settings.
    pub cfg: PipelineConfig,
    /// Where each filter of `rig.pipeline` was set (`phi_filter`, ...), to point at it when the
    /// recordings' sample rate turns out to be too low for it.
    pub filter_locs: Vec<(String, gyrodyn_deriver::diag::Loc)>,
}

/// A pipeline error as a failure; one about a setting that the params file `from` set
/// ([`gyrodyn_replay::Error::Setting`]) is reported at that key (file, line, column).
fn pipeline_failure(e: &gyrodyn_replay::Error, from: Option<(&RigParams, &ParamsFile)>) -> Failure {
    let (inner, exp) = e.experiment();
    if let (gyrodyn_replay::Error::Setting { name, .. }, Some((rp, pf))) = (inner, from)
        && let Some((_, loc)) = rp.filter_locs.iter().find(|(n, _)| n == name)
    {
        let msg = match exp {
            Some(exp) => format!("{inner} (in experiment {exp})"),
            None => inner.to_string(),
        };
        return pf.error(*loc, &format!("rig.pipeline.{name}"), msg, None);
    }
    Failure::input(format!("error: {e}"))
}

fn num(pf: &ParamsFile, n: &Node, path: &str) -> Result<f64, Failure> {
    match &n.value {
        // (As the params file's own numbers are: `1e-400` had been read as 0 without a word.)
        Value::Num { text, value } if gyrodyn_replay::series::underflows_to_zero(text, *value) => Err(pf.error(
            n.loc,
            path,
            format!("`{text}` is below the smallest 64-bit float and would be read as 0"),
            Some("write 0 if you mean it".into()),
        )),
        Value::Num { value, .. } if value.is_finite() => Ok(*value),
        other => Err(pf.error(n.loc, path, format!("expected a number, found {}", other.describe()), None)),
    }
}

fn map<'a>(pf: &ParamsFile, n: &'a Node, path: &str) -> Result<&'a [(gyrodyn_deriver::yaml::Key, Node)], Failure> {
    match &n.value {
        Value::Map(m) => Ok(m),
        other => Err(pf.error(n.loc, path, format!("expected a mapping, found {}", other.describe()), None)),
    }
}

fn unknown(pf: &ParamsFile, k: &gyrodyn_deriver::yaml::Key, path: &str, keys: &[&str]) -> Failure {
    let hint = suggest(&k.name, keys.iter().copied())
        .map_or_else(|| format!("the keys here are {}", keys.join(", ")), |s| format!("did you mean `{s}`?"));
    pf.error(k.loc, path, format!("unknown key `{}`", k.name), Some(hint))
}

fn terms_of(pf: &ParamsFile, n: &Node, path: &str) -> Result<[f64; NTERMS], Failure> {
    let mut t = [0.0; NTERMS];
    for (k, v) in map(pf, n, path)? {
        let p = format!("{path}.{}", k.name);
        let Some(term) = RigTerm::by_name(&k.name) else {
            return Err(unknown(pf, k, &p, &RigTerm::ALL.map(|t| t.name())));
        };
        t[term.index()] = num(pf, v, &p)?;
    }
    Ok(t)
}

fn filter_of(pf: &ParamsFile, n: &Node, path: &str, base: FilterSpec) -> Result<FilterSpec, Failure> {
    let mut f = base;
    for (k, v) in map(pf, n, path)? {
        let p = format!("{path}.{}", k.name);
        match k.name.as_str() {
            "order" => {
                let x = num(pf, v, &p)?;
                if x.fract() != 0.0 || !(1.0..=40.0).contains(&x) {
                    return Err(pf.error(
                        v.loc,
                        &p,
                        format!("the order must be a whole number 1..=40, got {}", plain(x)),
                        None,
                    ));
                }
                f.order = x as usize;
            }
            "cutoff_hz" => {
                let x = num(pf, v, &p)?;
                if x <= 0.0 {
                    return Err(pf.error(v.loc, &p, format!("the cutoff must be positive, got {}", plain(x)), None));
                }
                f.cutoff_hz = x;
            }
            _ => return Err(unknown(pf, k, &p, &["order", "cutoff_hz"])),
        }
    }
    Ok(f)
}

const PIPELINE_KEYS: [&str; 11] = [
    "static_window_s",
    "phi_filter",
    "position_filter",
    "cage_filter",
    "cage_roll_lag_s",
    "lag_filter",
    "eval_filter",
    "max_lag_s",
    "lag_refinements",
    "axis_hint",
    "spin_rate",
];

fn pipeline_of(
    pf: &ParamsFile,
    n: &Node,
) -> Result<(PipelineConfig, Vec<(String, gyrodyn_deriver::diag::Loc)>), Failure> {
    let mut c = PipelineConfig::default();
    let mut locs = Vec::new();
    for (k, v) in map(pf, n, "rig.pipeline")? {
        let p = format!("rig.pipeline.{}", k.name);
        if k.name.ends_with("_filter") {
            locs.push((k.name.clone(), v.loc));
        }
        let positive = |x: f64| -> Result<f64, Failure> {
            if x > 0.0 { Ok(x) } else { Err(pf.error(v.loc, &p, format!("must be positive, got {}", plain(x)), None)) }
        };
        match k.name.as_str() {
            "static_window_s" => c.static_window_s = positive(num(pf, v, &p)?)?,
            "max_lag_s" => c.max_lag_s = positive(num(pf, v, &p)?)?,
            "cage_roll_lag_s" => c.cage_roll_lag_s = positive(num(pf, v, &p)?)?,
            "spin_rate" => c.spin_rate = num(pf, v, &p)?,
            "lag_refinements" => {
                let x = num(pf, v, &p)?;
                if x.fract() != 0.0 || !(0.0..=10.0).contains(&x) {
                    return Err(pf.error(v.loc, &p, format!("expected a whole number 0..=10, got {}", plain(x)), None));
                }
                c.lag_refinements = x as usize;
            }
            "phi_filter" => c.phi_filter = filter_of(pf, v, &p, c.phi_filter)?,
            "position_filter" => c.position_filter = filter_of(pf, v, &p, c.position_filter)?,
            "cage_filter" => c.cage_filter = filter_of(pf, v, &p, c.cage_filter)?,
            "lag_filter" => c.lag_filter = filter_of(pf, v, &p, c.lag_filter)?,
            "eval_filter" => c.eval_filter = filter_of(pf, v, &p, c.eval_filter)?,
            "axis_hint" => {
                let Value::Seq(items) = &v.value else {
                    return Err(pf.error(v.loc, &p, format!("expected [x, y, z], found {}", v.value.describe()), None));
                };
                if items.len() != 3 {
                    return Err(pf.error(
                        v.loc,
                        &p,
                        format!("expected 3 numbers [x, y, z], found {}", items.len()),
                        None,
                    ));
                }
                for (i, it) in items.iter().enumerate() {
                    c.axis_hint[i] = num(pf, it, &format!("{p}[{i}]"))?;
                }
                if c.axis_hint.iter().all(|x| *x == 0.0) {
                    return Err(pf.error(v.loc, &p, "the axis hint must not be zero", None));
                }
            }
            _ => return Err(unknown(pf, k, &p, &PIPELINE_KEYS)),
        }
    }
    Ok((c, locs))
}

/// Reads the `rig:` section of a params file (absent: no rig terms, default pipeline).
/// `head` is the spec's head coordinate, which `rig.coordinate` must name; `None` checks the
/// section's keys and values only (a spec that is not a rig layout, as for `eval`).
pub fn rig_params(pf: &ParamsFile, head: Option<&str>, reg: &Regressor) -> Result<RigParams, Failure> {
    let mut rp = RigParams {
        terms: [0.0; NTERMS],
        without_sensor2: None,
        cfg: PipelineConfig::default(),
        filter_locs: Vec::new(),
    };
    let Some(node) = &pf.rig else { return Ok(rp) };
    const KEYS: [&str; 4] = ["coordinate", "terms", "without_sensor2", "pipeline"];
    for (k, v) in map(pf, node, "rig")? {
        let p = format!("rig.{}", k.name);
        match k.name.as_str() {
            "coordinate" => {
                let message = match (&v.value, head) {
                    (Value::Str(s), Some(head)) if s != head => {
                        format!(
                            "the file was fitted for the coordinate `{s}`, but the spec's head coordinate is `{head}`"
                        )
                    }
                    (Value::Str(_), _) => continue,
                    (other, _) => format!("expected the head coordinate's name, found {}", other.describe()),
                };
                return Err(pf.error(v.loc, &p, message, None));
            }
            "terms" => rp.terms = terms_of(pf, v, &p)?,
            "pipeline" => (rp.cfg, rp.filter_locs) = pipeline_of(pf, v)?,
            "without_sensor2" => {
                let mut groups = Vec::new();
                let mut terms = [0.0; NTERMS];
                for (k2, v2) in map(pf, v, &p)? {
                    let p2 = format!("{p}.{}", k2.name);
                    match k2.name.as_str() {
                        "terms" => terms = terms_of(pf, v2, &p2)?,
                        // Empty (null) as the top-level `groups` may be: files written before
                        // 2026-12-24 wrote a fit that holds every group as a bare `groups:`.
                        "groups" if matches!(v2.value, Value::Null) => {}
                        "groups" => {
                            for (k3, v3) in map(pf, v2, &p2)? {
                                let p3 = format!("{p2}.{}", k3.name);
                                if reg.column_index(&k3.name).is_none() {
                                    let names: Vec<&str> = reg.columns.iter().map(|c| c.name.as_str()).collect();
                                    return Err(unknown(pf, k3, &p3, &names));
                                }
                                groups.push((k3.name.clone(), num(pf, v3, &p3)?));
                            }
                        }
                        _ => return Err(unknown(pf, k2, &p2, &["groups", "terms"])),
                    }
                }
                rp.without_sensor2 = Some((groups, terms));
            }
            _ => return Err(unknown(pf, k, &p, &KEYS)),
        }
    }
    Ok(rp)
}

fn spec_failure(spec: &Path, m: String) -> Failure {
    Failure::input(format!("{}: error: {m}", spec.display()))
}

/// The geometry check and dropouts of every experiment, as CSV comment-free lines.
fn geometry_table(exps: &[RigExp]) -> String {
    let mut s = String::from(
        "experiment,axis_x,axis_y,axis_z,tangent_angle_deg,radius_mm,circle_rms_mm,alpha_observability,sensor2,dropouts_a,dropouts_b,dropouts_total\n",
    );
    for e in exps {
        let k = &e.replay.kin;
        let a = k.axis.axis;
        let _ = writeln!(
            s,
            "{},{:+.4},{:+.4},{:+.4},{:.1},{:.1},{:.2},{:.2},{},{},{},{}",
            e.name,
            a.x,
            a.y,
            a.z,
            k.axis.tangent_angle_deg,
            k.circle.radius * 1e3,
            k.circle.rms * 1e3,
            k.alpha_observability,
            if e.has_sensor2() { "yes" } else { "no" },
            e.set_dropouts[0],
            e.set_dropouts[1],
            e.dropouts
        );
    }
    s
}

/// Full precision (files).
fn fe(x: f64) -> String {
    format!("{x:e}")
}

/// Five significant digits (reports).
fn f5(x: f64) -> String {
    format!("{x:.4e}")
}

/// `gyrodyn rig identify`.
pub fn identify(out: &Output, spec: &Path, data: &Path, output: &Path) -> Result<String, Failure> {
    let cfg = PipelineConfig::default();
    let params = out.derivation.model.param_values();
    let hm = HeadModel::new(out, &params, &[]).map_err(|m| spec_failure(spec, m))?;
    let loaded = load_dir(data, &cfg, None)?;
    let exps = &loaded.exps;
    let refs: Vec<&RigExp> = exps.iter().collect();
    let id = rigfit::identify(&refs, &hm, &cfg).map_err(|m| Failure::input(format!("error: {m}")))?;
    let basis = id.basis_of(exps);
    // Jackknife over experiments for the final selection: every fold must fit every column (a
    // fold without the one recording with sensor2 cannot fit the cage's terms).
    let mut jack_note = None;
    let jack = if basis.len() >= 3 {
        match rigfit::leave_one_out(&basis, &hm, &id.fit.selection, &cfg) {
            Ok(folds) => {
                let k = folds.len() as f64;
                let nc = id.fit.selection.fitted.len() + id.fit.selection.terms.len();
                Some(
                    (0..nc)
                        .map(|j| {
                            let v: Vec<f64> = folds.iter().map(|(f, _)| f.ls.coef[j]).collect();
                            let mean = v.iter().sum::<f64>() / k;
                            ((k - 1.0) / k * v.iter().map(|x| (x - mean).powi(2)).sum::<f64>()).sqrt()
                        })
                        .collect::<Vec<f64>>(),
                )
            }
            Err(m) => {
                jack_note = Some(format!(
                    "no jackknife standard errors: leaving an experiment out, the others cannot fit every column ({m})"
                ));
                None
            }
        }
    } else {
        None
    };
    for (e, &lag) in basis.iter().zip(&id.fit.lags) {
        warn_lag_at_edge(&e.name, lag, &e.replay);
    }
    if let Ok(w) = &id.without_sensor2 {
        for (name, &lag) in id.without_sensor2_basis.iter().zip(&w.lags) {
            if !id.basis.contains(name)
                && let Some(x) = exps.iter().find(|x| x.name == *name)
            {
                warn_lag_at_edge(name, lag, &x.replay);
            }
        }
    }
    let mut text = identify_report(out, spec, data, exps, &hm, &id, jack.as_deref(), &cfg);
    if let Some(n) = jack_note {
        text += &format!("{n}\n");
    }
    let yaml = fitted_yaml(spec, exps, &hm, &id, jack.as_deref(), &cfg);
    crate::write_outputs(&[(output, yaml)])?;
    let text = text + &format!("wrote {}\n", output.display());
    loaded.finish(text)
}

/// A fraction as a percentage for the text table, 9 characters wide: with two decimals, or in
/// scientific notation from a million percent (a prediction that is no model of the rig).
fn percent(x: f64) -> String {
    let p = x * 100.0;
    if p.abs() < 1e6 { format!("{p:8.2}%") } else { format!("{p:8.2e}%") }
}

/// Warns (stderr) when an experiment's lag sits at the edge of its search
/// window ([`gyrodyn_replay::pipeline::Replay::lag_window_s`] about
/// [`gyrodyn_replay::pipeline::Replay::lag_center`]): the two recorders' clocks
/// then disagree by more than the window and the experiment's metrics compare
/// unrelated samples.
fn warn_lag_at_edge(name: &str, lag: f64, r: &gyrodyn_replay::pipeline::Replay) {
    let (center, window_s) = (r.lag_center, r.lag_window_s);
    if (lag - center).abs() >= 0.98 * window_s {
        let window = if center == 0.0 {
            format!("+-{} s", plain(window_s))
        } else {
            format!("{} +- {} s", fixed_signed(center, 3), plain(window_s))
        };
        eprintln!(
            "warning: {name}: the lag {} s sits at the edge of the {window} search window: the tracker's and the force sensor's clocks may disagree by more than that, so this experiment's numbers are not trustworthy (check the files' times)",
            fixed_signed(lag, 3)
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn identify_report(
    _out: &Output,
    spec: &Path,
    data: &Path,
    exps: &[RigExp],
    hm: &HeadModel,
    id: &Identified,
    jack: Option<&[f64]>,
    _cfg: &PipelineConfig,
) -> String {
    let mut s = format!(
        "# gyrodyn rig identify {} --data {}: {} experiment(s)\n\n## Geometry and dropouts (phi from sensor1's coil axis about the fitted board axis; circle = the position check)\n",
        spec.display(),
        data.display(),
        exps.len()
    );
    s += &geometry_table(exps);
    let f = &id.fit;
    let sel = &f.selection;
    // The experiments of the fit (its lags and intercepts are theirs).
    let basis = id.basis_of(exps);
    let _ = writeln!(
        s,
        "\n## Fit of tau_{} on sets A and B ({} samples, one offset per experiment)",
        hm.coord_name, f.rows
    );
    s += "column,status,value,ols_std_error,jackknife_std_error,spec_value,free_fit_value,free_fit_std_error,loo_nrmse_2hz_if_fitted,loo_nrmse_2hz_if_held\n";
    let free = &id.report.free;
    let free_of = |k: usize| -> (String, String) {
        match free.selection.fitted.iter().position(|&x| x == k) {
            Some(j) => (f5(free.ls.coef[j]), f5(free.ls.std_err[j])),
            None => (String::new(), String::new()),
        }
    };
    for (k, name) in hm.columns.iter().enumerate() {
        let (fv, fse) = free_of(k);
        let (status, value, se, jk) = match sel.fitted.iter().position(|&x| x == k) {
            Some(j) => ("fitted", f.coefs.theta[k], f5(f.ls.std_err[j]), jack.map_or(String::new(), |v| f5(v[j]))),
            None if id.report.not_excited.contains(&k) => {
                ("held (not excited)", hm.theta_spec[k], String::new(), String::new())
            }
            None => ("held (not identifiable)", hm.theta_spec[k], String::new(), String::new()),
        };
        let scores = id
            .report
            .steps
            .iter()
            .chain(&id.report.kept)
            .find(|st| st.column == *name)
            .map_or(",".to_string(), |st| format!("{:.5},{:.5}", st.fitted_score, st.held_score));
        let _ = writeln!(s, "{name},{status},{},{se},{jk},{},{fv},{fse},{scores}", f5(value), f5(hm.theta_spec[k]));
    }
    for (j, t) in sel.terms.iter().enumerate() {
        let jj = sel.fitted.len() + j;
        let _ = writeln!(
            s,
            "{},fitted (rig term),{},{},{},,,,,",
            t.name(),
            f5(f.coefs.terms[t.index()]),
            f5(f.ls.std_err[jj]),
            jack.map_or(String::new(), |v| f5(v[jj]))
        );
    }
    let nf = sel.fitted.len() + sel.terms.len();
    let _ = writeln!(
        s,
        "\nscaled condition number {:.3} (with the {} offsets); residual rms {:.5} N m; free fit (every excited column) condition {:.3}",
        f.ls.condition,
        basis.len(),
        f.ls.residual_rms,
        free.ls.condition
    );
    let _ = writeln!(
        s,
        "lags (s): {}",
        by_experiment(basis.iter().map(|e| e.name.as_str()), &f.lags, |e, l| format!("{e} {l:+.3}"))
    );
    let _ = writeln!(
        s,
        "offsets (N m): {}",
        by_experiment(basis.iter().map(|e| e.name.as_str()), &f.ls.coef[nf..], |e, o| format!("{e} {o:+.4}"))
    );
    let held = held_columns(&id.report, hm, "leave-one-out nRMSE ", "its column is zero on this rig");
    if exps.iter().all(|e| !e.has_sensor2()) {
        let _ = writeln!(
            s,
            "no recording here has sensor2: the fit above is the one for recordings with sensor2 (without the cage's terms), and predicts none of these; they are predicted with the coefficients for recordings without sensor2, below"
        );
    } else if basis.len() < exps.len() {
        let _ = writeln!(
            s,
            "fitted on the {} recording(s) with sensor2 alone, for recordings with sensor2 (the {} without it have coefficients of their own, below)",
            basis.len(),
            exps.len() - basis.len()
        );
    }
    if basis.len() < rigfit::MIN_SELECTION_EXPERIMENTS {
        let _ = writeln!(
            s,
            "column selection skipped: {} experiment(s), it needs at least {} to cross-validate; every excited column is fitted, so check the values against the spec's before trusting them",
            basis.len(),
            rigfit::MIN_SELECTION_EXPERIMENTS
        );
    }
    let _ = writeln!(
        s,
        "not identifiable from these recordings, held at the spec's value: {}",
        if held.is_empty() { "none".to_string() } else { held.join("; ") }
    );
    match &id.without_sensor2 {
        Ok(w) => {
            let vals: Vec<String> = w
                .selection
                .fitted
                .iter()
                .map(|&k| format!("{} = {}", hm.columns[k], f5(w.coefs.theta[k])))
                .chain(w.selection.terms.iter().map(|t| format!("{} = {}", t.name(), f5(w.coefs.terms[t.index()]))))
                .collect();
            let _ = writeln!(
                s,
                "for recordings without sensor2 (no cage signals; fitted {}): {}",
                no_sensor2_basis(exps, &id.without_sensor2_basis),
                vals.join(", ")
            );
            if let Some(r) = &id.without_sensor2_selection {
                let _ = writeln!(s, "  {}", selection_summary(r, hm, id.without_sensor2_basis.len()));
            }
            if id.without_sensor2_basis != id.basis {
                let _ = writeln!(
                    s,
                    "  lags of that fit (s): {}",
                    by_experiment(id.without_sensor2_basis.iter().map(String::as_str), &w.lags, |e, l| format!(
                        "{e} {l:+.3}"
                    ))
                );
            }
        }
        Err(e) => {
            let _ = writeln!(
                s,
                "no coefficients for recordings without sensor2 ({e}): such a recording would be predicted with the coefficients above, its cage signals zero"
            );
        }
    }
    s
}

/// The columns a selection held, each with the scores that decided it (`score` before them), and
/// those that are zero (`zero` after them).
fn held_columns(r: &rigfit::SelectionReport, hm: &HeadModel, score: &str, zero: &str) -> Vec<String> {
    r.steps
        .iter()
        .map(|st| {
            format!(
                "{} ({score}{:.3} % held, {:.3} % fitted)",
                st.column,
                st.held_score * 100.0,
                st.fitted_score * 100.0
            )
        })
        .chain(r.not_excited.iter().map(|&k| format!("{} ({zero})", hm.columns[k])))
        .collect()
}

/// The columns a selection held (with the scores that decided it) or that are zero, and whether
/// it was skipped for too few experiments, in one line.
fn selection_summary(r: &rigfit::SelectionReport, hm: &HeadModel, experiments: usize) -> String {
    let held = held_columns(r, hm, "", "zero");
    let skipped = if experiments < rigfit::MIN_SELECTION_EXPERIMENTS {
        format!(
            "column selection skipped ({experiments} experiment(s), it needs {}): every excited column fitted, so check the values; ",
            rigfit::MIN_SELECTION_EXPERIMENTS
        )
    } else {
        String::new()
    };
    format!("{skipped}held at the spec's value: {}", if held.is_empty() { "none".to_string() } else { held.join("; ") })
}

/// One value per experiment, `name` with `value` as `show` writes them, joined by `, `.
fn by_experiment<'a>(
    names: impl Iterator<Item = &'a str>,
    values: &[f64],
    show: impl Fn(&str, f64) -> String,
) -> String {
    names.zip(values).map(|(e, &v)| show(e, v)).collect::<Vec<_>>().join(", ")
}

/// A lag as the params file's `fit:` report writes it.
fn yaml_lag(e: &str, l: f64) -> String {
    format!("{e}: {l:.4}")
}

/// Which recordings the no-sensor2 coefficients were fitted on, in words.
fn no_sensor2_basis(exps: &[RigExp], basis: &[String]) -> String {
    let without = exps.iter().filter(|e| !e.has_sensor2()).count();
    if without == exps.len() {
        format!("on all {} recording(s), none with sensor2", exps.len())
    } else if without == 0 {
        format!("on all {} recordings, sensor2's signals ignored (none is without sensor2)", exps.len())
    } else {
        format!("on the {} recording(s) without sensor2 alone ({})", basis.len(), basis.join(", "))
    }
}

fn pipeline_yaml(c: &PipelineConfig) -> String {
    let f = |x: &FilterSpec| format!("{{order: {}, cutoff_hz: {}}}", x.order, fe(x.cutoff_hz));
    format!(
        "  pipeline:\n    static_window_s: {}\n    phi_filter: {}\n    position_filter: {}\n    cage_filter: {}\n    cage_roll_lag_s: {}\n    lag_filter: {}\n    eval_filter: {}\n    max_lag_s: {}\n    lag_refinements: {}\n    axis_hint: [{}, {}, {}]\n",
        fe(c.static_window_s),
        f(&c.phi_filter),
        f(&c.position_filter),
        f(&c.cage_filter),
        fe(c.cage_roll_lag_s),
        f(&c.lag_filter),
        f(&c.eval_filter),
        fe(c.max_lag_s),
        c.lag_refinements,
        fe(c.axis_hint[0]),
        fe(c.axis_hint[1]),
        fe(c.axis_hint[2]),
    )
}

fn fitted_yaml(
    spec: &Path,
    exps: &[RigExp],
    hm: &HeadModel,
    id: &Identified,
    jack: Option<&[f64]>,
    cfg: &PipelineConfig,
) -> String {
    let f = &id.fit;
    let sel = &f.selection;
    let mut y = String::new();
    let _ = writeln!(y, "# Written by `gyrodyn rig identify {}` from {} experiment(s).", spec.display(), exps.len());
    y += "# `groups` are the rig's effective values of the columns of the head equation (sensor frame,\n";
    y += "# together with the rig terms below); columns not listed keep the spec's values.\n";
    y += "# Read by `gyrodyn rig validate --params`; eval/replay/compare read `groups` only. See docs/validation.md.\n";
    let _ = writeln!(y, "spec: {:?}", spec.display().to_string());
    // An empty mapping is written `{}`: a bare `groups:` reads back as null, which the reader
    // refuses (a fit that holds every group at the spec's value had written a file that
    // `rig validate` could not read).
    y += if sel.fitted.is_empty() { "groups: {}\n" } else { "groups:\n" };
    for (j, &k) in sel.fitted.iter().enumerate() {
        let _ = writeln!(
            y,
            "  {}: {}   # +- {:.3e} (OLS){}",
            hm.columns[k],
            fe(f.coefs.theta[k]),
            f.ls.std_err[j],
            jack.map_or(String::new(), |v| format!(", +- {:.3e} (jackknife)", v[j]))
        );
    }
    y += "rig:\n";
    let _ = writeln!(y, "  coordinate: {}", hm.coord_name);
    y += "  terms:\n";
    // The stand-ins for the cage are fitted only for recordings without sensor2, and the cage's
    // own terms only for recordings with it: each section lists the terms it uses.
    for t in RigTerm::ALL.into_iter().filter(|t| !t.stands_in_for_cage()) {
        let _ = writeln!(y, "    {}: {}", t.name(), fe(f.coefs.terms[t.index()]));
    }
    if let Ok(w) = &id.without_sensor2 {
        y +=
            "  without_sensor2:   # used for a recording without sensor2 (never reported, or lost for most of a set)\n";
        y += if w.selection.fitted.is_empty() { "    groups: {}\n" } else { "    groups:\n" };
        for &k in &w.selection.fitted {
            let _ = writeln!(y, "      {}: {}", hm.columns[k], fe(w.coefs.theta[k]));
        }
        y += "    terms:\n";
        for t in RigTerm::ALL.into_iter().filter(|t| !t.needs_sensor2()) {
            let _ = writeln!(y, "      {}: {}", t.name(), fe(w.coefs.terms[t.index()]));
        }
    }
    y += &pipeline_yaml(cfg);
    y += "fit:   # the report of this fit (not read back)\n";
    let _ = writeln!(y, "  experiments: [{}]", id.basis.join(", "));
    if let Ok(w) = &id.without_sensor2 {
        let _ = writeln!(y, "  without_sensor2_fitted_on: [{}]", id.without_sensor2_basis.join(", "));
        let lags = by_experiment(id.without_sensor2_basis.iter().map(String::as_str), &w.lags, yaml_lag);
        let _ = writeln!(y, "  without_sensor2_lags: {{{lags}}}");
    }
    let _ = writeln!(y, "  condition: {:.4}", f.ls.condition);
    let _ = writeln!(y, "  residual_rms: {}", fe(f.ls.residual_rms));
    y += "  held:\n";
    for st in &id.report.steps {
        let _ = writeln!(
            y,
            "    {}: \"not identifiable: freeing it does not improve the leave-one-out prediction ({:.3} % held, {:.3} % free)\"",
            st.column,
            st.held_score * 100.0,
            st.fitted_score * 100.0
        );
    }
    for &k in &id.report.not_excited {
        let _ = writeln!(y, "    {}: \"not excited on this rig\"", hm.columns[k]);
    }
    y += "  lags: {";
    y += &by_experiment(id.basis.iter().map(String::as_str), &f.lags, yaml_lag);
    y += "}\n";
    y
}

/// `gyrodyn rig validate`.
pub fn validate(
    out: &Output,
    spec: &Path,
    data: &Path,
    params: Option<&Path>,
    table: &Path,
    plots: Option<&Path>,
    series: Option<&Path>,
) -> Result<String, Failure> {
    let reg = Regressor::new(&out.derivation.model, &out.equations);
    let pf = params.map(ParamsFile::load).transpose()?;
    let (values, groups) = match &pf {
        Some(pf) => {
            // The unit warnings first: they explain an override that `resolve` refuses.
            for w in pf.unit_warnings(out) {
                eprintln!("{w}");
            }
            let r = pf.resolve(out, &reg)?;
            (r.values, r.groups)
        }
        None => (out.derivation.model.param_values(), Vec::new()),
    };
    let hm0 = HeadModel::new(out, &values, &[]).map_err(|m| spec_failure(spec, m))?;
    let rp = match &pf {
        Some(pf) => Some(rig_params(pf, Some(&hm0.coord_name), &reg)?),
        None => None,
    };
    let cfg = rp.as_ref().map_or_else(PipelineConfig::default, |r| r.cfg.clone());
    let Loaded { exps, mut failures } = load_dir(data, &cfg, rp.as_ref().zip(pf.as_ref()))?;
    let total = exps.len() + failures.len();
    let exps = &exps;
    let refs: Vec<&RigExp> = exps.iter().collect();
    // Every experiment's prediction (or why there is none) and its note.
    let mut outcomes: Vec<(&RigExp, Result<Prediction, String>, String)> = Vec::with_capacity(exps.len());
    let mode;
    match &rp {
        Some(rp) => {
            mode = format!("parameters from {}", params.map_or(String::new(), |p| p.display().to_string()));
            let hm = HeadModel::new(out, &values, &groups).map_err(|m| spec_failure(spec, m))?;
            let coefs = Coefs { theta: hm.theta_spec.clone(), terms: rp.terms };
            // Self-contained: the columns it does not list keep the spec's values, as the fit
            // that wrote it held them (its own column selection), not the top-level `groups`'.
            let fallback = rp.without_sensor2.as_ref().map(|(g, t)| (g.clone(), *t));
            for e in exps {
                let (p, note) = if e.has_sensor2() {
                    (rigfit::predict(e, &hm, &coefs, &cfg), String::new())
                } else {
                    match &fallback {
                        Some((g, t)) => {
                            let hm2 = HeadModel::new(out, &values, g).map_err(|m| spec_failure(spec, m))?;
                            let c2 = Coefs { theta: hm2.theta_spec.clone(), terms: *t };
                            (
                                rigfit::predict(e, &hm2, &c2, &cfg),
                                " (no sensor2: the without_sensor2 coefficients)".into(),
                            )
                        }
                        None => (rigfit::predict(e, &hm, &coefs, &cfg), " (no sensor2)".into()),
                    }
                };
                // An overflow names the file whose values caused it.
                let p = p.map_err(|m| match (m.strip_suffix(rigfit::OVERFLOW_HINT), params) {
                    (Some(head), Some(file)) => format!("{head}check the values in {}", file.display()),
                    _ => m,
                });
                outcomes.push((e, p, note));
            }
        }
        None => {
            mode = if exps.len() - 1 < rigfit::MIN_SELECTION_EXPERIMENTS {
                format!(
                    "leave one experiment out (fitted on the other experiments of the directory; with {} training experiment(s) per fold the column selection is skipped and every excited column is fitted)",
                    exps.len() - 1
                )
            } else {
                "leave one experiment out (fitted on the other experiments of the directory)".into()
            };
            if refs.len() < 2 {
                return Err(Failure::input(format!(
                    "error: {} holds one experiment; leave-one-out needs at least two (or pass --params fitted.yaml)",
                    data.display()
                )));
            }
            for i in 0..refs.len() {
                let train: Vec<&RigExp> = refs.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, e)| *e).collect();
                let e = refs[i];
                let id = match rigfit::identify(&train, &hm0, &cfg) {
                    Ok(id) => id,
                    Err(m) => {
                        outcomes.push((
                            e,
                            Err(format!("the fit on the other experiments (its fold): {m}")),
                            String::new(),
                        ));
                        continue;
                    }
                };
                let (p, fitted, note) = match (&id.without_sensor2, e.has_sensor2()) {
                    (_, true) => (rigfit::predict(e, &hm0, &id.fit.coefs, &cfg), &id.fit.selection, String::new()),
                    (Ok(w), false) => (rigfit::predict(e, &hm0, &w.coefs, &cfg), &w.selection, " (no sensor2)".into()),
                    (Err(m), false) => (
                        rigfit::predict(e, &hm0, &id.fit.coefs, &cfg),
                        &id.fit.selection,
                        format!(
                            " (no sensor2, and no coefficients for recordings without it: {m}; predicted with the others', its cage signals zero)"
                        ),
                    ),
                };
                let fitted = fitted.names(&hm0).join("+");
                outcomes.push((e, p, format!(" [fitted: {fitted}]{note}")));
            }
        }
    }
    // An experiment that cannot be predicted (its fold's fit or its own prediction fails) is left
    // out like one that cannot be read.
    let mut used: Vec<&RigExp> = Vec::with_capacity(outcomes.len());
    let mut results: Vec<(Prediction, String)> = Vec::with_capacity(outcomes.len());
    for (e, p, note) in outcomes {
        match p {
            Ok(p) => {
                used.push(e);
                results.push((p, note));
            }
            Err(m) => failures.push(experiment_failure(e, &m)),
        }
    }
    if used.is_empty() {
        return Err(none_used(failures, data));
    }
    for (e, (p, _)) in used.iter().zip(&results) {
        warn_lag_at_edge(&e.name, p.lag, &e.replay);
        for (m, label) in p.sets.iter().zip(["A", "B"]) {
            if m.nrmse_2hz > 1.0 {
                eprintln!(
                    "warning: {}: set {label} is predicted off by more than the measured torque's range (nRMSE at 2 Hz {}): these coefficients do not describe this rig (a params file of another spec or rig, or an edited value?)",
                    e.name,
                    percent(m.nrmse_2hz).trim()
                );
            }
        }
    }
    // Table.
    let mut csv = String::from("experiment,set,nrmse_raw,nrmse_2hz,max_error_nm,lag_s,dropouts\n");
    let mut text = format!("# gyrodyn rig validate {} --data {}: {mode}\n", spec.display(), data.display());
    let ef = &cfg.eval_filter;
    let _ = writeln!(
        text,
        "# nRMSE = RMSE / (max - min of the measured torque) over the set, as a fraction; 2 Hz = both signals through a zero-phase Butterworth of order {} at {} Hz{}",
        ef.order,
        ef.cutoff_hz,
        if (ef.order, ef.cutoff_hz) == (6, 2.0) {
            ""
        } else {
            " (the params file's rig.pipeline.eval_filter; the column names keep `2hz`)"
        }
    );
    let _ = writeln!(
        text,
        "{:16} {:>3} {:>9} {:>9} {:>10} {:>8} {:>11} {:>8}",
        "experiment", "set", "raw", "2 Hz", "max (N m)", "lag (s)", "offset (Nm)", "dropouts"
    );
    for (e, (p, note)) in used.iter().zip(&results) {
        for (k, label) in ["A", "B"].iter().enumerate() {
            let m = &p.sets[k];
            let _ = writeln!(
                csv,
                "{},{label},{},{},{},{:.4},{}",
                e.name,
                fixed(m.nrmse_raw, 6),
                fixed(m.nrmse_2hz, 6),
                fixed(m.max_error, 6),
                p.lag,
                e.set_dropouts[k]
            );
            let _ = writeln!(
                text,
                "{:16} {label:>3} {} {} {:>10} {:+8.3} {:>11} {:8}{}",
                e.name,
                percent(m.nrmse_raw),
                percent(m.nrmse_2hz),
                fixed(m.max_error, 3),
                p.lag,
                fixed_signed(p.offset.mean, 4),
                e.set_dropouts[k],
                if k == 0 { note.as_str() } else { "" }
            );
        }
    }
    let n = results.len() as f64;
    let mean = |k: usize, raw: bool| {
        results.iter().map(|(p, _)| if raw { p.sets[k].nrmse_raw } else { p.sets[k].nrmse_2hz }).sum::<f64>() / n
            * 100.0
    };
    let worst =
        results.iter().flat_map(|(p, _)| [p.sets[0].nrmse_2hz, p.sets[1].nrmse_2hz]).fold(0.0, f64::max) * 100.0;
    let _ = writeln!(
        text,
        "mean nrmse_2hz: set A {} %, set B {} %, both {} %; worst set {} %; mean nrmse_raw {} % (A {} %, B {} %)",
        fixed(mean(0, false), 2),
        fixed(mean(1, false), 2),
        fixed((mean(0, false) + mean(1, false)) / 2.0, 2),
        fixed(worst, 2),
        fixed((mean(0, true) + mean(1, true)) / 2.0, 2),
        fixed(mean(0, true), 2),
        fixed(mean(1, true), 2)
    );
    // Every output is rendered first and written together (all or none, `write_outputs`); the
    // directories were checked before any work (`main`'s `check_output_dir`).
    let mut files: Vec<(PathBuf, String)> = vec![(table.to_path_buf(), csv)];
    let mut series_files = Vec::new();
    if plots.is_some() || series.is_some() {
        for (e, (p, _)) in used.iter().zip(&results) {
            let filtered = through_metric_filter(e, p, &cfg)?;
            if let Some(dir) = plots {
                files.push((plot_path(dir, &e.name), plot_svg(e, p, &filtered)?));
            }
            if let Some(dir) = series {
                series_files.push((series_path(dir, &e.name), series_csv(e, p, &filtered)));
            }
        }
    }
    if let Some(dir) = plots {
        let _ = writeln!(text, "plots: {}", dir.display());
    }
    files.extend(series_files);
    for dir in [plots, series].into_iter().flatten() {
        std::fs::create_dir_all(dir)
            .map_err(|e| Failure { code: 1, message: format!("error: cannot create {}: {e}", dir.display()) })?;
    }
    let (paths, texts): (Vec<PathBuf>, Vec<String>) = files.into_iter().unzip();
    let files: Vec<(&Path, String)> = paths.iter().map(PathBuf::as_path).zip(texts).collect();
    crate::write_outputs(&files)?;
    let _ = writeln!(text, "wrote {}", table.display());
    if let Some(dir) = series {
        let _ = writeln!(text, "wrote {} series into {}", used.len(), dir.display());
    }
    finish_leaving_out(text, failures, total)
}

/// The file `rig validate --plots DIR` writes for experiment `name`.
pub fn plot_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.svg"))
}

/// The file `rig validate --series DIR` writes for experiment `name`.
pub fn series_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.csv"))
}

/// One experiment's series for `rig validate --series`: at every force sample (its stamp in s, as
/// the force files write it; the tracker's time is this minus the table's lag) the measured torque (`-Mx`)
/// and the prediction (offset included), raw and through the metric filter, the set the sample is
/// scored in (`A`, `B` or empty: the table's rows use exactly these samples) and whether it is in
/// the offset window (`1`/`0`).
fn series_csv(e: &RigExp, p: &Prediction, (mf, pf): &(Vec<f64>, Vec<f64>)) -> String {
    let r = &e.replay;
    let (a, b) = (r.set_mask(MotionSet::A, p.lag), r.set_mask(MotionSet::B, p.lag));
    let stat = r.static_mask(p.lag);
    let mut s = String::new();
    s += "time_s,measured_nm,predicted_nm,measured_2hz_nm,predicted_2hz_nm,set,static\n";
    for i in 0..r.time.len() {
        let set = if a[i] {
            "A"
        } else if b[i] {
            "B"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{set},{}",
            cell(r.time[i]),
            cell(r.torque[i]),
            cell(p.torque[i]),
            cell(mf[i]),
            cell(pf[i]),
            u8::from(stat[i])
        );
    }
    s
}

/// The measured torque and the prediction through the metric's filter (the 2 Hz columns of the
/// table), shared by an experiment's plot and series.
fn through_metric_filter(e: &RigExp, p: &Prediction, cfg: &PipelineConfig) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    let fail =
        |x: gyrodyn_replay::Error| Failure { code: 1, message: format!("error: the metric filter of {}: {x}", e.name) };
    let sos = cfg.eval_filter.design(e.replay.fs).map_err(fail)?;
    Ok((sos.filtfilt(&e.replay.torque).map_err(fail)?, sos.filtfilt(&p.torque).map_err(fail)?))
}

/// One experiment's plot (SVG): measured (raw and 2 Hz) and predicted torque over the whole recording, error below.
fn plot_svg(e: &RigExp, p: &Prediction, (mf, pf): &(Vec<f64>, Vec<f64>)) -> Result<String, Failure> {
    let r = &e.replay;
    let fail = |x: gyrodyn_replay::Error| Failure { code: 1, message: format!("error: plot of {}: {x}", e.name) };
    // Thin the raw traces to every second sample to keep the files small.
    let keep: Vec<usize> = (0..r.time.len()).step_by(2).collect();
    let pick = |v: &[f64]| -> Vec<f64> { keep.iter().map(|&i| v[i]).collect() };
    let (t, m, pr, m2, p2) = (pick(&r.time), pick(&r.torque), pick(&p.torque), pick(mf), pick(pf));
    let err: Vec<f64> = pr.iter().zip(&m).map(|(a, b)| a - b).collect();
    let err2: Vec<f64> = p2.iter().zip(&m2).map(|(a, b)| a - b).collect();
    let title = format!(
        "{}: set A {} % / set B {} % nRMSE (2 Hz), {} % / {} % raw; lag {:+.3} s",
        e.name,
        fixed(p.sets[0].nrmse_2hz * 100.0, 2),
        fixed(p.sets[1].nrmse_2hz * 100.0, 2),
        fixed(p.sets[0].nrmse_raw * 100.0, 2),
        fixed(p.sets[1].nrmse_raw * 100.0, 2),
        p.lag
    );
    let mut plot = TorquePlot::torque(&title, &t, &m, &pr, &err);
    plot.top[0].color = "#aaaaaa";
    plot.top[0].label = "measured -Mx";
    plot.top.push(Line { label: "measured (2 Hz)", values: &m2, color: "#000000", width: 1.2 });
    plot.bottom[0].color = "#9ecae1";
    plot.bottom.push(Line { label: "error (2 Hz)", values: &err2, color: "#d62728", width: 1.2 });
    plot.spans =
        vec![(r.sets[0].0 + p.lag, r.sets[0].1 + p.lag, "set A"), (r.sets[1].0 + p.lag, r.sets[1].1 + p.lag, "set B")];
    plot.to_svg().map_err(fail)
}

/// `gyrodyn rig motion`: one experiment's joint angles (and optionally its
/// measured torque) as CSV files that `replay` and `compare` read.
pub fn motion(data: &Path, experiment: &str, output: &Path, torque: Option<&Path>) -> Result<String, Failure> {
    let cfg = PipelineConfig::default();
    let names = discover(data)?;
    if !names.iter().any(|n| n == experiment) {
        let hint = suggest(experiment, names.iter().map(String::as_str))
            .map_or(String::new(), |s| format!(" (did you mean `{s}`?)"));
        return Err(Failure::input(format!(
            "error: --experiment `{experiment}`: {} has no aurora-{experiment}-raw-a.csv{hint}; it holds {}",
            data.display(),
            names.join(", ")
        )));
    }
    let e = Experiment::load(data, experiment).map_err(replay_failure)?;
    let x = RigExp::new(&e, &cfg).map_err(|e| pipeline_failure(&e, None))?;
    warn_about_recording(&x);
    let k = &x.replay.kin;
    let mut csv = String::from(
        "time,phi,phi_dot,phi_ddot,alpha,alpha_dot,cage_roll,a_tangential,d_tangential,cage_roll_lag,tilt_lag,tilt_abs,tilt_abs_lag\n",
    );
    for i in 0..k.time.len() {
        let _ = writeln!(
            csv,
            "{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
            k.time[i],
            k.phi[i],
            k.phi_dot[i],
            k.phi_ddot[i],
            -k.alpha[i],
            -k.alpha_dot[i],
            k.cage_roll[i],
            k.accel_tangential[i],
            k.disp_tangential[i],
            k.cage_roll_lag[i],
            k.tilt_lag[i],
            k.tilt_abs[i],
            k.tilt_abs_lag[i]
        );
    }
    let mut files = vec![(output, csv)];
    let mut s = geometry_table(std::slice::from_ref(&x));
    let _ = writeln!(s, "wrote {} ({} samples at {:.2} Hz, tracker clock)", output.display(), k.time.len(), k.fs);
    if let Some(tp) = torque {
        let r = &x.replay;
        let mut t = String::from("time,tau_phi\n");
        for (ti, v) in r.time.iter().zip(&r.torque) {
            let _ = writeln!(t, "{ti},{v:.9e}");
        }
        files.push((tp, t));
        let _ = writeln!(s, "wrote {} (-Mx, {} samples, force-sensor clock)", tp.display(), r.time.len());
    }
    crate::write_outputs(&files)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::natural_order;

    /// Experiments sort with their numbers as numbers (`exp10-1` had come before `exp2-1`).
    #[test]
    fn experiment_names_sort_naturally() {
        let mut v = vec!["exp10-1", "exp2-trigger-3", "exp3-1", "exp2-1", "exp1-10", "exp1-2"];
        v.sort_by(|a, b| natural_order(a, b));
        assert_eq!(v, ["exp1-2", "exp1-10", "exp2-1", "exp2-trigger-3", "exp3-1", "exp10-1"]);
    }
}
