//! `gyrodyn`: derive, evaluate and emit the equations of motion of a head
//! carrying gyroscopes, from a YAML layout.
//!
//! Exit codes: 0 success; 1 a file could not be read or written; 2 invalid
//! input (spec, CSV or arguments); 3 a resource limit was exceeded.

use clap::{Args, Parser, Subcommand, ValueEnum};
use gyrodyn_deriver::diag::{Kind, SpecError};
use gyrodyn_deriver::{Error, Limits};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `eprintln!` that ignores a failed write: a message to a closed stderr (a pipe whose reader has
/// exited, as in `gyrodyn derive x.yaml 2>&1 >/dev/null | true`) must not panic the command, whose
/// exit code still says how it went. Shadows the standard macro in every module of the crate.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod compare;
mod control;
mod coupling;
mod free;
mod identify;
mod numbers;
mod params;
mod replay;
mod rig;
mod rigfit;
mod sine;
mod size;
mod states;
mod table;

#[derive(Parser)]
#[command(name = "gyrodyn", version, about = "Exact equations of motion for gyroscopes worn on a moving head", long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
struct LimitArgs {
    /// Largest spec file accepted, in bytes.
    #[arg(long, default_value_t = Limits::default().max_spec_bytes)]
    max_spec_bytes: usize,
    /// Most gyroscopes accepted in one layout.
    #[arg(long, default_value_t = Limits::default().max_gyroscopes)]
    max_gyroscopes: usize,
    /// Most terms a derived expression may reach.
    #[arg(long, default_value_t = Limits::default().max_terms)]
    max_terms: usize,
    /// Most YAML nodes (values, lists and mappings, aliases expanded).
    #[arg(long, default_value_t = Limits::default().max_yaml_nodes)]
    max_yaml_nodes: usize,
    /// Deepest nesting of YAML lists and mappings (at most 255).
    #[arg(long, default_value_t = Limits::default().max_yaml_depth, value_parser = yaml_depth)]
    max_yaml_depth: usize,
    /// Most YAML alias uses (`*name`).
    #[arg(long, default_value_t = Limits::default().max_yaml_aliases)]
    max_yaml_aliases: usize,
    /// Longest expression in a spec value, in characters (at most 20000).
    #[arg(long, default_value_t = Limits::default().max_expression_chars, value_parser = expression_chars)]
    max_expression_chars: usize,
}

/// A value of the flag for limit `name`: a whole number up to its ceiling ([`Limits::ceiling`]).
fn up_to(text: &str, name: &str) -> Result<usize, String> {
    let (ceiling, why) = Limits::ceiling(name).unwrap_or((usize::MAX, ""));
    match text.parse::<usize>() {
        Ok(n) if n <= ceiling => Ok(n),
        _ => Err(format!("expected a whole number from 0 to {ceiling} ({why})")),
    }
}

/// `--max-yaml-depth`: at most the reader's ceiling.
fn yaml_depth(text: &str) -> Result<usize, String> {
    up_to(text, "max_yaml_depth")
}

/// `--max-expression-chars`: at most the expression code's ceiling.
fn expression_chars(text: &str) -> Result<usize, String> {
    up_to(text, "max_expression_chars")
}

impl LimitArgs {
    fn limits(&self) -> Limits {
        Limits {
            max_spec_bytes: self.max_spec_bytes,
            max_gyroscopes: self.max_gyroscopes,
            max_terms: self.max_terms,
            max_yaml_nodes: self.max_yaml_nodes,
            max_yaml_depth: self.max_yaml_depth,
            max_yaml_aliases: self.max_yaml_aliases,
            max_expression_chars: self.max_expression_chars,
            ..Limits::default()
        }
    }
}

#[derive(Copy, Clone, ValueEnum)]
enum Fmt {
    Text,
    Latex,
    Json,
}

#[derive(Copy, Clone, ValueEnum)]
enum MathArg {
    Std,
    Libm,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print the equations of motion (one `tau_<q> = ...` per coordinate).
    Derive {
        /// The YAML layout; several are printed one after the other (JSON: an array), each
        /// that fails reported on stderr without stopping the others.
        #[arg(required = true, num_args = 1..)]
        spec: Vec<PathBuf>,
        /// Print the whole derivation: DH tables, transforms, Jacobians,
        /// velocities, energies, partial derivatives and torques.
        #[arg(long)]
        steps: bool,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Fmt,
        /// Print the time of each stage (read + validate, derive, group,
        /// print) to stderr.
        #[arg(long)]
        timings: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Emit Rust code (the `derive!()` expansion) for a spec, or refresh the
    /// checked-in `generated/` crate with `--all`.
    Emit {
        /// The YAML layout (not with `--all`).
        spec: Option<PathBuf>,
        /// Regenerate `generated/src/` from every spec in `specs/`.
        #[arg(long, conflicts_with = "spec")]
        all: bool,
        /// With `--all`: the specs directory [default: specs].
        #[arg(long)]
        specs: Option<PathBuf>,
        /// With `--all`: the output directory, created if missing [default: generated/src].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Math functions of the emitted code.
        #[arg(long, value_enum, default_value = "std")]
        math: MathArg,
        /// Print the operation count of each generated function instead of code.
        #[arg(long)]
        flops: bool,
        /// Most terms, in total, of the parameter-only constants `Model::new` computes.
        #[arg(long, default_value_t = Limits::default().max_constant_terms)]
        max_constant_terms: usize,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Evaluate the torques at states read from a CSV file.
    Eval {
        /// The YAML layout.
        spec: PathBuf,
        /// CSV with columns `c`, `c_dot`, `c_ddot` for every coordinate `c` (SI).
        #[arg(long)]
        input: PathBuf,
        /// Override a parameter: `name=value` in SI units (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// A params file: parameter and regressor-column overrides (`--set` wins).
        #[arg(long)]
        params: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Replay measured motion: `tau_<c>` at every sample of a motion CSV
    /// (derivatives by a zero-phase Butterworth or Savitzky-Golay filter).
    Replay {
        /// The YAML layout.
        spec: PathBuf,
        /// CSV with `time` and a column per coordinate (`c_dot`, `c_ddot` optional).
        #[arg(long)]
        motion: PathBuf,
        /// A params file: parameter and regressor-column overrides.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Also write the states used (`c`, `c_dot`, `c_ddot`).
        #[arg(long)]
        with_states: bool,
        /// A coordinate the file does not give, integrated from the equations with no torque on
        /// it (a passive gimbal) or its --control law's; repeat for several. Without it every
        /// coordinate but a wheel (which may run at its nominal speed) must come from the file.
        #[arg(long, value_name = "COORDINATE")]
        free: Vec<String>,
        #[command(flatten)]
        stops: free::StopArgs,
        #[command(flatten)]
        control: control::ControlArgs,
        #[command(flatten)]
        deriv: replay::DerivArgs,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Size a layout for a head motion: replay it design by design (a grid of parameter values,
    /// a wheel's speed), the wheels spinning and stopped; report the free gimbals' swing and
    /// stop contacts and what the gyroscope adds to the head's torque (rms, damping, apparent
    /// inertia, power).
    Size {
        /// The YAML layout.
        spec: PathBuf,
        #[command(flatten)]
        args: size::SizeArgs,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Write a planned exercise as a motion file: sinusoidal coordinates with their exact rates
    /// and accelerations (for `replay` and `size` with `--derivatives none`).
    Sine {
        /// A coordinate's motion: `NAME=AMPLITUDE,FREQUENCY[,PHASE]` (rad or m, Hz, degrees);
        /// repeat for several coordinates, and for one coordinate to sum several sines.
        #[arg(long = "sine", value_name = "NAME=A,F[,P]", required = true)]
        sines: Vec<String>,
        /// How long (s).
        #[arg(long)]
        duration: f64,
        /// Samples per second.
        #[arg(long, default_value_t = 500.0)]
        rate: f64,
    },
    /// Compare predicted with measured torque: lag by cross-correlation,
    /// offset from a static window, nRMSE, maximum error, plot.
    ///
    /// A comparison whose scored samples all lie within the comparison
    /// filter's start-up at the common span's ends (a span shorter than
    /// 2 x 4 / --filter-hz s, or a --window inside those ends) is refused
    /// (exit 2), saying how long each is and what to do: nothing would be
    /// scored but that start-up.
    Compare(compare::CompareArgs),
    /// Fit regressor columns (the constant groups) to measured motion and
    /// torque by least squares; report standard errors and identifiability.
    Identify {
        /// The YAML layout.
        spec: PathBuf,
        #[command(flatten)]
        args: identify::IdentifyArgs,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// The thesis's validation rig (NDI Aurora + ATI recordings): identify
    /// the groups, validate against the measured torque.
    Rig {
        #[command(subcommand)]
        cmd: RigCmd,
    },
}

#[derive(Subcommand)]
enum RigCmd {
    /// Fit the identifiable groups and the rig terms on every experiment in DIR; write a params file.
    Identify {
        /// The YAML layout (one head rotation, at most one gyroscope).
        spec: PathBuf,
        /// Directory with `aurora-<exp>-raw-{init,a,b,lag}.csv` (`-lag` optional) and `force-<exp>-raw{-init,}.csv`; an incomplete experiment is left out with a warning, and one that cannot be read is left out with its error (the outputs are written from the others, then exit code 2).
        #[arg(long)]
        data: PathBuf,
        /// The params file to write.
        #[arg(long)]
        output: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// One experiment's joint angles (phi, alpha, their derivatives, the rig signals) as a motion CSV for `replay`.
    Motion {
        /// Directory with the recordings.
        #[arg(long)]
        data: PathBuf,
        /// The experiment (`<exp>` of `aurora-<exp>-raw-a.csv`).
        #[arg(long)]
        experiment: String,
        /// The motion CSV to write.
        #[arg(long)]
        output: PathBuf,
        /// Also write the measured torque `time,tau_phi` (-Mx) here.
        #[arg(long)]
        torque: Option<PathBuf>,
    },
    /// Predict every experiment in DIR and compare with the measured torque, per motion set.
    Validate {
        /// The YAML layout.
        spec: PathBuf,
        /// Directory with the recordings; an experiment that cannot be read or predicted is left out with its error (the table holds the others, then exit code 2).
        #[arg(long)]
        data: PathBuf,
        /// Fitted params file (from `rig identify`); without it, leave one experiment out over DIR.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Write the table `experiment,set,nrmse_raw,nrmse_2hz,max_error_nm,lag_s,dropouts` here.
        #[arg(long)]
        table: PathBuf,
        /// Write one SVG per experiment into this directory.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Write one CSV per experiment into this directory (`<exp>.csv`): the measured and the
        /// predicted torque at every force sample, raw and at 2 Hz, with the samples each set
        /// scores and the offset window marked, to recompute or plot the table's numbers.
        #[arg(long)]
        series: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
    },
}

/// A failure with its exit code and message (already rendered).
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(message: impl Into<String>) -> Failure {
        Failure { code: 2, message: message.into() }
    }

    /// A resource limit exceeded (exit code 3): too many samples, too long a run.
    fn limit(message: impl Into<String>) -> Failure {
        Failure { code: 3, message: message.into() }
    }
}

/// Largest CSV accepted (`eval` states, time series).
const MAX_CSV_BYTES: u64 = 512 << 20;

/// Reads a whole text file of at most `max_bytes`: exit code 1 when it cannot
/// be read, 3 when it is too large, 2 when it is not UTF-8 (naming the line).
fn read_text(path: &Path, max_bytes: u64) -> Result<String, Failure> {
    let file = path.display().to_string();
    let cannot = |e: std::io::Error| Failure { code: 1, message: format!("error: cannot read {file}: {e}") };
    // (`size`: "536870913 bytes, over" from the metadata, or "over" for what was read.)
    let too_large = |size: String| Failure {
        code: 3,
        // (A CSV can be split; a params file's limit is far above any real one.)
        message: if max_bytes == MAX_CSV_BYTES {
            format!(
                "error: {file} is {size} the limit of {max_bytes} bytes: split it into files under that size and run each"
            )
        } else {
            format!("error: {file} is {size} the limit of {max_bytes} bytes")
        },
    };
    let len = std::fs::metadata(path).map_err(cannot)?.len();
    if len > max_bytes {
        return Err(too_large(format!("{len} bytes, over")));
    }
    // At most one byte past the limit, whatever the metadata said: a pipe or a device has no
    // length there (`<(cat ...)` of 600 MB had been read whole, /dev/zero without end: helper-68).
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(std::fs::File::open(path).map_err(cannot)?, max_bytes + 1),
        &mut bytes,
    )
    .map_err(cannot)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large("over".to_string()));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        // (A lone `\r` ends a line too, as the CSV reader counts them.)
        let line = gyrodyn_replay::csv_hints::line_at(e.as_bytes(), good as u64);
        Failure::input(format!(
            "{file}:{line}: error: the file is not valid UTF-8 text (invalid byte at offset {good})"
        ))
    })
}

/// The spec's text to render its diagnostics against, read as the spec was (a device or a pipe
/// named as the spec had been read again here without end): empty when it cannot be.
fn spec_source(path: &Path) -> String {
    gyrodyn_deriver::spec::read_spec_text(path, &Limits { max_spec_bytes: usize::MAX / 2, ..Limits::default() })
        .unwrap_or_default()
}

fn spec_failure(e: &SpecError, path: &Path) -> Failure {
    Failure { code: exit_code(e.kind()), message: e.render(&spec_source(path)) }
}

/// The exit code of a failure of class `kind`: 1 a file error, 2 invalid input, 3 a limit.
fn exit_code(kind: Kind) -> u8 {
    match kind {
        Kind::Io => 1,
        Kind::Input => 2,
        Kind::Limit => 3,
    }
}

fn derive(path: &Path, limits: &Limits) -> Result<gyrodyn_deriver::Output, Failure> {
    match gyrodyn_deriver::derive_file(path, limits) {
        Ok(o) => {
            if !o.derivation.model.warnings.is_empty() {
                let src = spec_source(path);
                let w = SpecError { diagnostics: o.derivation.model.warnings.clone() };
                eprintln!("{}", w.render(&src));
            }
            Ok(o)
        }
        Err(Error::Spec(e)) => Err(spec_failure(&e, path)),
        Err(e) => Err(Failure { code: 2, message: format!("{}: error: {e}", path.display()) }),
    }
}

/// `derive` with the time of each stage on stderr (on the derivation's large stack, as
/// `derive_file` runs).
fn derive_timed(path: &Path, limits: &Limits) -> Result<gyrodyn_deriver::Output, Failure> {
    gyrodyn_deriver::on_large_stack(|| derive_timed_here(path, limits))
}

fn derive_timed_here(path: &Path, limits: &Limits) -> Result<gyrodyn_deriver::Output, Failure> {
    use gyrodyn_deriver::{equations, lagrange, spec};
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let t = std::time::Instant::now();
    let model = spec::load_spec(path, limits).map_err(|e| spec_failure(&e, path))?;
    let t_read = t.elapsed();
    let t = std::time::Instant::now();
    let file = path.display().to_string();
    let derivation = lagrange::derive(model, limits.max_terms)
        .map_err(|e| spec_failure(&SpecError::single(e.diagnostic(&file)), path))?;
    gyrodyn_deriver::check_range(&derivation, &file).map_err(|e| spec_failure(&e, path))?;
    let t_derive = t.elapsed();
    let t = std::time::Instant::now();
    let eqs = equations::group(&derivation);
    let t_group = t.elapsed();
    eprintln!(
        "timings: read + parse + validate {:.3} ms; derive {:.3} ms; group {:.3} ms",
        ms(t_read),
        ms(t_derive),
        ms(t_group)
    );
    Ok(gyrodyn_deriver::Output { derivation, equations: eqs })
}

/// A path in a comparable form: canonical when it exists, else its canonical parent joined with
/// its name (an output not written yet), else as given.
fn comparable(path: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(path) {
        return c;
    }
    // A path that does not exist yet (an output in a directory still to be created): its deepest
    // existing ancestor canonical, the rest lexically (`.` dropped, `..` popped), so that `d/x`,
    // `./d/x` and an absolute spelling compare equal.
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| path.to_path_buf(), |d| d.join(path))
    };
    let parts: Vec<std::path::Component> = abs.components().collect();
    for k in (1..=parts.len()).rev() {
        let head: PathBuf = parts[..k].iter().collect();
        if let Ok(mut out) = std::fs::canonicalize(&head) {
            for c in &parts[k..] {
                match c {
                    std::path::Component::CurDir => {}
                    std::path::Component::ParentDir => {
                        out.pop();
                    }
                    other => out.push(other.as_os_str()),
                }
            }
            return out;
        }
    }
    abs
}

/// Refuses (exit code 2, before any work) an output directory that cannot be one: an existing
/// file, or a path under a file.
fn check_output_dir(flag: &str, dir: &Path) -> Result<(), Failure> {
    let abs = comparable(dir);
    let mut cur = Some(abs.as_path());
    while let Some(p) = cur {
        if let Ok(m) = std::fs::metadata(p) {
            if m.is_dir() {
                return Ok(());
            }
            let what = if p == abs.as_path() {
                "is a file, not a directory".to_string()
            } else {
                format!("is under the file {}", p.display())
            };
            return Err(Failure::input(format!("error: {flag} {} {what}", dir.display())));
        }
        cur = p.parent();
    }
    Ok(())
}

/// True when `path` exists and is not a regular file (`/dev/null`, a FIFO): writing to it
/// cannot destroy anything, and several outputs may share it.
fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// True when `a` and `b` name the same file: the same canonical path, or (Unix) the same device
/// and inode (a hard link).
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    if comparable(a) == comparable(b) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// The recordings `gyrodyn rig` reads from `data`: the six files of every experiment there.
fn rig_inputs(data: &Path) -> Vec<PathBuf> {
    let Ok(names) = rig::discover(data) else { return Vec::new() };
    names
        .iter()
        .flat_map(|n| {
            let aurora = gyrodyn_replay::rig::AURORA_PARTS.map(|p| data.join(format!("aurora-{n}-raw-{p}.csv")));
            let force = ["raw-init", "raw"].map(|p| data.join(format!("force-{n}-{p}.csv")));
            aurora.into_iter().chain(force)
        })
        .collect()
}

/// Writes every file, or none: each regular file is written to a temporary file beside it and
/// renamed into place only when all writes succeeded, so a failure leaves every existing file as
/// it was. A symlink is written through (its target is replaced); a special file (`/dev/null`) is
/// written directly.
pub(crate) fn write_outputs(files: &[(&Path, String)]) -> Result<(), Failure> {
    let cannot =
        |p: &Path, e: String| Failure { code: 1, message: format!("error: cannot write {}: {e}", p.display()) };
    let discard = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    // (temporary, target) of each regular file; special files are written after these are staged.
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(files.len());
    let mut special = Vec::new();
    for (path, text) in files {
        if path.is_dir() {
            discard(&staged);
            return Err(cannot(path, "it is a directory; nothing was written".into()));
        }
        if is_special(path) {
            special.push((path, text));
            continue;
        }
        let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            discard(&staged);
            return Err(cannot(path, format!("the directory {} does not exist", dir.display())));
        }
        let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
        let tmp = dir.join(format!(".{name}.gyrodyn-{}.tmp", std::process::id()));
        if let Err(e) = std::fs::write(&tmp, text) {
            let _ = std::fs::remove_file(&tmp);
            discard(&staged);
            return Err(cannot(path, e.to_string()));
        }
        staged.push((tmp, target));
    }
    for (path, text) in special {
        std::fs::write(path, text).map_err(|e| {
            discard(&staged);
            cannot(path, e.to_string())
        })?;
    }
    for (k, (tmp, target)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, target) {
            discard(&staged[k..]);
            return Err(cannot(target, e.to_string()));
        }
    }
    Ok(())
}

/// [`check_outputs`] for a `gyrodyn rig` command: `inputs` plus the recordings in `data`.
fn check_rig_outputs(inputs: &[(&str, &Path)], data: &Path, outputs: &[(&str, &Path)]) -> Result<(), Failure> {
    let recordings = rig_inputs(data);
    let mut all = inputs.to_vec();
    all.extend(recordings.iter().map(|p| ("recording", p.as_path())));
    check_outputs(&all, outputs)
}

/// Refuses (exit code 2, nothing written) an output that is one of the command's inputs or
/// another of its outputs: `rig identify --output spec.yaml` would replace the spec. Outputs that
/// are special files (`/dev/null`) are never a collision.
fn check_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<(), Failure> {
    for (k, (oname, out)) in outputs.iter().enumerate() {
        if is_special(out) {
            continue;
        }
        let clash = inputs
            .iter()
            .map(|(n, p)| (n, p, "input"))
            .chain(outputs[..k].iter().map(|(n, p)| (n, p, "output")))
            .find(|(_, p, _)| same_file(p, out));
        if let Some((iname, ipath, what)) = clash {
            return Err(Failure::input(format!(
                "error: {oname} {} is also the {what} {iname} ({}): refusing to overwrite it",
                out.display(),
                ipath.display()
            )));
        }
    }
    Ok(())
}

fn run(cli: Cli) -> Result<String, Failure> {
    use gyrodyn_deriver::print::Style;
    use gyrodyn_deriver::report;
    match cli.cmd {
        Cmd::Derive { spec, steps, format, timings, limits } => {
            let one = |spec: &Path| -> Result<String, Failure> {
                let t0 = std::time::Instant::now();
                let out = if timings { derive_timed(spec, &limits.limits())? } else { derive(spec, &limits.limits())? };
                let t_print = std::time::Instant::now();
                let (d, e) = (&out.derivation, &out.equations);
                let text = match (format, steps) {
                    (Fmt::Json, _) => {
                        let v = report::json(d, e, &spec.display().to_string(), steps);
                        serde_json::to_string_pretty(&v).map_err(|e| Failure { code: 1, message: e.to_string() })?
                            + "\n"
                    }
                    (Fmt::Text, false) => report::equations_text(d, e, Style::Text),
                    (Fmt::Latex, false) => report::equations_text(d, e, Style::Latex),
                    (Fmt::Text, true) => report::steps_text(d, e, Style::Text),
                    (Fmt::Latex, true) => report::steps_text(d, e, Style::Latex),
                };
                if timings {
                    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
                    eprintln!(
                        "timings: print {:.3} ms; total in process {:.3} ms",
                        ms(t_print.elapsed()),
                        ms(t0.elapsed())
                    );
                }
                Ok(text)
            };
            if let [spec] = &spec[..] {
                return one(spec);
            }
            if steps && matches!(format, Fmt::Latex) {
                return Err(Failure::input(
                    "error: --steps --format latex writes a whole LaTeX document: give one spec per call",
                ));
            }
            // Several specs: every one is derived; the failures are reported after the others'
            // output, with the worst exit code.
            let (mut texts, mut failures) = (Vec::new(), Vec::<Failure>::new());
            for p in &spec {
                match one(p) {
                    Ok(t) => texts.push(t),
                    Err(f) => failures.push(f),
                }
            }
            let text = match format {
                // One JSON document: an array of the specs' objects.
                Fmt::Json => {
                    format!("[\n{}]\n", texts.iter().map(|t| t.trim_end()).collect::<Vec<_>>().join(",\n") + "\n")
                }
                _ => texts.join("\n"),
            };
            let summary = format!("error: {} of {} specs failed; the others were printed", failures.len(), spec.len());
            if texts.is_empty() {
                return Err(join_failures(failures, summary));
            }
            after_others(text, failures, summary)
        }
        Cmd::Emit { spec, all, specs, out, math, flops, max_constant_terms, limits } => {
            // (clap's `requires` counts a flag's default `false` as given.)
            if !all && let Some(flag) = [("--specs", &specs), ("--out", &out)].iter().find(|(_, v)| v.is_some()) {
                return Err(Failure::input(format!(
                    "error: {} goes with --all (emit of one spec prints to stdout: redirect it to a file)",
                    flag.0
                )));
            }
            let specs = specs.unwrap_or_else(|| PathBuf::from("specs"));
            let out = out.unwrap_or_else(|| PathBuf::from("generated/src"));
            emit(spec, all, &specs, &out, math, flops, &Limits { max_constant_terms, ..limits.limits() })
        }
        Cmd::Eval { spec, input, set, params, limits } => {
            let out = derive(&spec, &limits.limits())?;
            states::eval_csv(&out, &input, &set, params.as_deref())
        }
        Cmd::Replay { spec, motion, params, with_states, free, stops, control, deriv, limits } => {
            let out = derive(&spec, &limits.limits())?;
            stops.check()?;
            let run = replay::FreeSettings { free: &free, stops: &stops, control: &control };
            replay::replay(&out, &motion, params.as_deref(), &deriv, with_states, &run)
        }
        Cmd::Size { spec, args, limits } => {
            args.stops.check()?;
            let out = derive(&spec, &limits.limits())?;
            size::size(&out, &args)
        }
        Cmd::Sine { sines, duration, rate } => sine::sine(&sines, duration, rate),
        Cmd::Compare(args) => {
            if let Some(plot) = &args.plot {
                check_outputs(
                    &[("--predicted", &args.predicted), ("--measured", &args.measured)],
                    &[("--plot", plot)],
                )?;
            }
            compare::compare(&args)
        }
        Cmd::Identify { spec, args, limits } => {
            if let Some(output) = &args.output {
                let mut inputs: Vec<(&str, &Path)> = vec![("spec", &spec)];
                inputs.extend(args.motion.iter().map(|p| ("--motion", p.as_path())));
                inputs.extend(args.measured.iter().map(|p| ("--measured", p.as_path())));
                inputs.extend(args.params.iter().map(|p| ("--params", p.as_path())));
                check_outputs(&inputs, &[("--output", output)])?;
            }
            let out = derive(&spec, &limits.limits())?;
            identify::identify(&out, &args)
        }
        Cmd::Rig { cmd: RigCmd::Identify { spec, data, output, limits } } => {
            check_rig_outputs(&[("spec", &spec)], &data, &[("--output", &output)])?;
            let out = derive(&spec, &limits.limits())?;
            rig::identify(&out, &spec, &data, &output)
        }
        Cmd::Rig { cmd: RigCmd::Motion { data, experiment, output, torque } } => {
            let mut outputs: Vec<(&str, &Path)> = vec![("--output", &output)];
            outputs.extend(torque.iter().map(|p| ("--torque", p.as_path())));
            check_rig_outputs(&[], &data, &outputs)?;
            rig::motion(&data, &experiment, &output, torque.as_deref())
        }
        Cmd::Rig { cmd: RigCmd::Validate { spec, data, params, table, plots, series, limits } } => {
            let mut inputs: Vec<(&str, &Path)> = vec![("spec", &spec)];
            inputs.extend(params.iter().map(|p| ("--params", p.as_path())));
            let names = rig::discover(&data).unwrap_or_default();
            let mut dir_files: Vec<(&str, PathBuf)> = Vec::new();
            for (flag, dir, file) in [
                ("--plots", &plots, rig::plot_path as fn(&Path, &str) -> PathBuf),
                ("--series", &series, rig::series_path),
            ] {
                if let Some(dir) = dir {
                    check_output_dir(flag, dir)?;
                    dir_files.extend(names.iter().map(|n| (flag, file(dir, n))));
                }
            }
            let mut outputs: Vec<(&str, &Path)> = vec![("--table", &table)];
            outputs.extend(dir_files.iter().map(|(f, p)| (*f, p.as_path())));
            check_rig_outputs(&inputs, &data, &outputs)?;
            let out = derive(&spec, &limits.limits())?;
            rig::validate(&out, &spec, &data, params.as_deref(), &table, plots.as_deref(), series.as_deref())
        }
    }
}

/// Warnings for derivative options given on the command line that the chosen `--derivatives`
/// method does not use (`--cutoff` with `savgol`, `--window` with `butterworth`): they would
/// otherwise be ignored without a word.
fn unused_derivative_flags(m: &clap::ArgMatches) -> Vec<String> {
    use clap::parser::ValueSource;
    let Some((_, sub)) = m.subcommand() else { return Vec::new() };
    let given = |id: &str| {
        sub.try_get_raw(id).ok().flatten().is_some() && sub.value_source(id) == Some(ValueSource::CommandLine)
    };
    let Ok(Some(method)) = sub.try_get_one::<replay::Method>("derivatives") else { return Vec::new() };
    let (used, name): (&[&str], &str) = match method {
        replay::Method::Butterworth => (&["order", "cutoff"], "butterworth"),
        replay::Method::Savgol => (&["window", "poly"], "savgol"),
        replay::Method::None => (&[], "none"),
    };
    ["order", "cutoff", "window", "poly"]
        .into_iter()
        .filter(|id| !used.contains(id) && given(id))
        .map(|id| format!("warning: --{id} is not used by --derivatives {name}; it is ignored"))
        .collect()
}

fn main() -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let parsed = Cli::command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m).map(|c| (c, m)));
    let cli = match parsed {
        Ok((c, m)) => {
            for w in unused_derivative_flags(&m) {
                eprintln!("{w}");
            }
            c
        }
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(text) => match write_stdout(&text) {
            Ok(()) => ExitCode::SUCCESS,
            Err(f) => {
                eprintln!("{}", f.message);
                ExitCode::from(f.code)
            }
        },
        Err(f) => {
            eprintln!("{}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// Several failures as one: their messages in order, then `summary`, with the worst exit code.
fn join_failures(failures: Vec<Failure>, summary: String) -> Failure {
    let code = failures.iter().map(|f| f.code).max().unwrap_or(2);
    let mut message = failures.into_iter().map(|f| f.message).collect::<Vec<_>>().join("\n");
    message += &format!("\n{summary}");
    Failure { code, message }
}

/// The result of a command that went on past some failures: `text` alone when there were none;
/// otherwise `text` is written to stdout now and the failures, joined with `summary`
/// ([`join_failures`]), are the error, so the exit code says that something was left out.
fn after_others(text: String, failures: Vec<Failure>, summary: String) -> Result<String, Failure> {
    if failures.is_empty() {
        return Ok(text);
    }
    write_stdout(&text)?;
    Err(join_failures(failures, summary))
}

/// Writes a command's output to stdout; a reader that has gone (a closed pipe) is not an error.
fn write_stdout(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut so = std::io::stdout().lock();
    match so.write_all(text.as_bytes()).and_then(|_| so.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure { code: 1, message: format!("error: cannot write the output: {e}") })
        }
        _ => Ok(()),
    }
}

fn emit(
    spec: Option<PathBuf>,
    all: bool,
    specs: &Path,
    out: &Path,
    math: MathArg,
    flops: bool,
    limits: &Limits,
) -> Result<String, Failure> {
    if all {
        // A directory that cannot be read is a file error (1); a spec in it that is wrong, invalid input (2).
        std::fs::read_dir(specs).map_err(|e| Failure {
            code: 1,
            message: format!("error: cannot read the specs directory {}: {e}", specs.display()),
        })?;
        let files = gyrodyn_emit::generated_sources(specs, limits)
            .map_err(|e| Failure { code: exit_code(e.kind), message: e.message })?;
        std::fs::create_dir_all(out)
            .map_err(|e| Failure { code: 1, message: format!("error: cannot create {}: {e}", out.display()) })?;
        // Every file, or none (helper-55: lib.rs had been replaced, naming modules that were not).
        let paths: Vec<PathBuf> = files.iter().map(|(name, _)| out.join(name)).collect();
        let outputs: Vec<(&Path, String)> = paths.iter().zip(files).map(|(p, (_, text))| (p.as_path(), text)).collect();
        write_outputs(&outputs)?;
        let mut report: String = paths.iter().map(|p| format!("wrote {}\n", p.display())).collect();
        // A file generated from a spec since deleted or renamed goes too, or the sync test would
        // go on failing after its own refresh command (helper-72). Files without the mark stay.
        let names: Vec<&std::ffi::OsStr> = paths.iter().filter_map(|p| p.file_name()).collect();
        let stale = std::fs::read_dir(out)
            .map_err(|e| Failure { code: 1, message: format!("error: cannot read {}: {e}", out.display()) })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "rs") && p.file_name().is_some_and(|n| !names.contains(&n)))
            .filter(|p| p.is_file() && std::fs::read_to_string(p).is_ok_and(|t| gyrodyn_emit::is_generated(&t)));
        let mut stale: Vec<PathBuf> = stale.collect();
        stale.sort();
        for p in stale {
            std::fs::remove_file(&p)
                .map_err(|e| Failure { code: 1, message: format!("error: cannot remove {}: {e}", p.display()) })?;
            report +=
                &format!("removed {} (generated from a spec that is no longer in {})\n", p.display(), specs.display());
        }
        return Ok(report);
    }
    let Some(spec) = spec else {
        return Err(Failure::input("error: `gyrodyn emit` needs a SPEC, or --all to refresh generated/"));
    };
    let o = derive(&spec, limits)?;
    let math = match math {
        MathArg::Std => gyrodyn_emit::Math::Std,
        MathArg::Libm => gyrodyn_emit::Math::Libm,
    };
    let opts = gyrodyn_emit::Options { math, track_path: None, max_constant_terms: limits.max_constant_terms };
    let refused = |e: &gyrodyn_emit::ConstantsError| {
        spec_failure(&SpecError::single(e.diagnostic(&spec.display().to_string())), &spec)
    };
    if flops {
        let e = gyrodyn_emit::emit(&o, &opts).map_err(|e| refused(&e))?;
        let mut s = format!("# {}: operations per call of the generated functions\n", o.derivation.model.name);
        s += "function,add,mul,div,trig,total\n";
        for (name, f) in &e.report.functions {
            s += &format!("{name},{},{},{},{},{}\n", f.add, f.mul, f.div, f.trig, f.total());
        }
        s += &format!(
            "# {} parameter-only constants are computed once in Model::new, from {} parameter groups ({} written out)\n",
            e.report.constants, e.report.groups, e.report.constants_written_out
        );
        return Ok(s);
    }
    // Plain comments only, so the output also works under include!().
    let preamble = format!(
        "@generated by `gyrodyn emit {}`; do not edit by hand.\nEquations of motion of `{}`.",
        spec.display(),
        spec.display()
    );
    gyrodyn_emit::emit_file(&o, &opts, &preamble, "").map_err(|e| match e {
        gyrodyn_emit::FileError::Constants(c) => refused(&c),
        gyrodyn_emit::FileError::Internal(m) => {
            Failure { code: 1, message: format!("{}: internal error: {m}", spec.display()) }
        }
    })
}
