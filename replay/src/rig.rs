//! Readers for the thesis rig's recordings (NDI Aurora electromagnetic tracker and ATI Gamma
//! force/torque sensor CSV exports) and loading of one experiment's files.
//!
//! File formats (see `shared/thesis-data/README.md`):
//! - Aurora, 40 Hz: `Time,s1Rz,s1Ry,s1Rx,s1Tx,s1Ty,s1Tz,s2Rz,s2Ry,s2Rx,s2Tx,s2Ty,s2Tz`; time as
//!   `hh:mm:ss.fff`; Euler angles in degrees with `R = Rz(Rz) * Ry(Ry) * Rx(Rx)`; positions in mm
//!   in the tracker's frame; a dropped sample is any |v| > 1e20 (the published files write
//!   -3.697e28, their README says about -3.7e20); an empty or `nan` field is also a dropout, and
//!   so is a sample whose six values are all exactly zero (the field generator's own origin,
//!   where no sensor can be: an export that writes a lost sensor as zeros). A
//!   file without any of the six `s2` columns is a recording in which sensor2 was never
//!   recognised (the thesis's exp2-3 to exp4-3): sensor2 reads as all dropouts. A tracker
//!   glitch (a sample far off its neighbours, or a value no sample can have: [`GlitchBounds`])
//!   is read as a dropout when the experiment is loaded, with a warning naming its line.
//! - ATI, 62.5 Hz: `Time,Fx,Fy,Fz,Mx,My,Mz` in N and N m, zeroed just before recording.
//!
//! Columns are found by header name (any order, surrounding spaces ignored). Every error names
//! the file, the 1-based row (the header is row 1) and the column. A value must be a number a
//! 64-bit float holds ([`crate::series::out_of_range`]): a literal that is not zero but below
//! 4.9e-324 (`1e-400`, which would read as 0) is an error in either file, and one beyond
//! 1.8e308 is an error in a force file and a dropout in a tracker file; subnormals are read as
//! they parse.

use nalgebra::Vector3;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::series::{is_dropout, parse_hms};

/// The six channels of one Aurora sensor, as recorded (degrees, millimetres, dropouts kept).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorTrack {
    /// Euler angle about z (deg).
    pub rz: Vec<f64>,
    /// Euler angle about y (deg).
    pub ry: Vec<f64>,
    /// Euler angle about x (deg).
    pub rx: Vec<f64>,
    /// Position x (mm).
    pub tx: Vec<f64>,
    /// Position y (mm).
    pub ty: Vec<f64>,
    /// Position z (mm).
    pub tz: Vec<f64>,
}

impl SensorTrack {
    /// The channels in file order `[rz, ry, rx, tx, ty, tz]`.
    pub fn channels(&self) -> [&Vec<f64>; 6] {
        [&self.rz, &self.ry, &self.rx, &self.tx, &self.ty, &self.tz]
    }

    /// Reads every sample whose six values are all exactly zero as a dropout (`NaN`): the
    /// position and orientation of the field generator's own origin, where no sensor can be, as
    /// an export writes a sensor it lost (they had been read as a pose, and the dropouts column
    /// undercounted them: helper-60).
    fn drop_all_zero_samples(&mut self) {
        let zero: Vec<usize> = (0..self.rz.len()).filter(|&i| self.channels().iter().all(|c| c[i] == 0.0)).collect();
        for c in self.channels_mut() {
            zero.iter().for_each(|&i| c[i] = f64::NAN);
        }
    }

    /// Mutable channels in file order.
    pub fn channels_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [&mut self.rz, &mut self.ry, &mut self.rx, &mut self.tx, &mut self.ty, &mut self.tz]
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.rz.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.rz.is_empty()
    }

    /// Number of rows (samples) in `range` where any of the six channels is a dropout.
    pub fn dropout_rows(&self, range: std::ops::Range<usize>) -> usize {
        let ch = self.channels();
        range.filter(|&i| ch.iter().any(|c| c.get(i).is_some_and(|v| is_dropout(*v)))).count()
    }
}

/// One Aurora recording: time (s) and the two sensors (sensor1 = skull, sensor2 = cage).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AuroraRecord {
    /// Sample times (s), strictly increasing.
    pub time: Vec<f64>,
    /// Sensor 1 (skull).
    pub s1: SensorTrack,
    /// Sensor 2 (gyroscope cage).
    pub s2: SensorTrack,
    /// The line of each sample in its file (1 is the header), for messages about a sample.
    pub line: Vec<usize>,
    /// What reading left out, for a warning (a last row cut short).
    pub notes: Vec<String>,
}

/// One ATI force/torque recording (N, N m, as recorded: sensor frame, zeroed before recording).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceRecord {
    /// Sample times (s), strictly increasing.
    pub time: Vec<f64>,
    /// Force x (N).
    pub fx: Vec<f64>,
    /// Force y (N).
    pub fy: Vec<f64>,
    /// Force z (N).
    pub fz: Vec<f64>,
    /// Moment x (N m). The lateral-flexion torque is `-mx` (thesis Section 6.2.3).
    pub mx: Vec<f64>,
    /// Moment y (N m).
    pub my: Vec<f64>,
    /// Moment z (N m).
    pub mz: Vec<f64>,
    /// What reading left out, for a warning (a last row cut short).
    pub notes: Vec<String>,
}

impl ForceRecord {
    /// The torque about the lateral-flexion axis in the model's sign convention: `-Mx`.
    pub fn lateral_torque(&self) -> Vec<f64> {
        self.mx.iter().map(|v| -v).collect()
    }
}

/// The columns of an Aurora export, in the order read.
pub(crate) const AURORA_COLUMNS: [&str; 13] =
    ["Time", "s1Rz", "s1Ry", "s1Rx", "s1Tx", "s1Ty", "s1Tz", "s2Rz", "s2Ry", "s2Rx", "s2Tx", "s2Ty", "s2Tz"];
const ATI_COLUMNS: [&str; 7] = ["Time", "Fx", "Fy", "Fz", "Mx", "My", "Mz"];

fn csv_err(path: &Path, row: usize, column: &str, message: impl Into<String>) -> Error {
    Error::Csv { path: path.to_path_buf(), row, column: column.to_string(), message: message.into() }
}

/// The message when a file's first time does not follow the previous file's last (the parts
/// of one recording are joined in order: init, a, b, lag; raw-init, raw).
fn overlap_message(e: Error, previous: Option<&str>) -> String {
    match previous {
        Some(p) => format!("{} (the last time of {p}): the files are joined in order and their times must continue", e),
        None => e.to_string(),
    }
}

/// The message for a row (or the header) the CSV reader cannot read.
fn unreadable(what: &str, e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::Utf8 { .. } => crate::csv_hints::NOT_UTF8.to_string(),
        _ => format!("unreadable {what}: {e}"),
    }
}

/// Reads a CSV with the given columns; returns one column vector per requested name (time parsed
/// as `hh:mm:ss.fff`, the rest as numbers). `lenient_missing` turns empty and `nan` fields into
/// NaN (a dropout) instead of an error. The names from index `optional_from` on form one
/// all-or-nothing group: when the header has none of them, their columns come back as NaN (never
/// reported); when it has only some, the first missing one is an error.
/// Also returns the line of each row read, and a note when the last row was cut short (fewer
/// fields than the header: a recording stopped mid-write) and left out; such a row anywhere else
/// is an error.
fn read_table(path: &Path, names: &[&str], optional_from: usize, lenient_missing: bool) -> Result<Table> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    let mut lines = crate::csv_hints::LineCounter::new(&bytes);
    let mut line = |p: Option<&csv::Position>| p.map_or(0, |p| lines.line_at(p.byte()) as usize);
    let mut rdr =
        csv::ReaderBuilder::new().has_headers(false).flexible(true).trim(csv::Trim::All).from_reader(&bytes[..]);
    let mut records = rdr.records();
    let header = match records.next() {
        None => return Err(csv_err(path, 1, "-", "empty file (no header)")),
        Some(Err(e)) => return Err(csv_err(path, 1, "-", unreadable("header", &e))),
        Some(Ok(h)) => h,
    };
    let fields: Vec<&str> = header.iter().map(|h| h.trim_start_matches('\u{feff}')).collect();
    // Absent only if no header field is an optional name even ignoring case: `S2Rz` is a
    // misspelt column (refused below), not a sensor that never reported.
    let optional_from = optional_from.min(names.len());
    let group_absent = names[optional_from..].iter().all(|name| !fields.iter().any(|h| h.eq_ignore_ascii_case(name)));
    let requested = names.len();
    let names = if group_absent { &names[..optional_from] } else { names };
    let mut idx = Vec::with_capacity(names.len());
    for name in names {
        if fields.iter().filter(|h| *h == name).count() > 1 {
            return Err(csv_err(path, 1, name, "the column appears twice in the header"));
        }
        match fields.iter().position(|h| h == name) {
            Some(i) => idx.push(i),
            None => {
                let quoted: Vec<&str> = header.iter().collect();
                return Err(csv_err(
                    path,
                    1,
                    name,
                    format!(
                        "missing column (header is `{}`){}",
                        crate::csv_hints::quote_header(&quoted),
                        crate::csv_hints::separator_hint(&quoted)
                    ),
                ));
            }
        }
    }
    let ncols = header.len();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut rows = Vec::new();
    let mut last_time = f64::NEG_INFINITY;
    let mut previous: Option<csv::StringRecord> = None;
    // A row cut short, held until the next row (which makes it an error) or the end (where it is
    // left out): its line, the column of the error, the error, and what the note says of it.
    let mut cut_short: Option<(usize, String, String, String)> = None;
    for rec in records {
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                return Err(csv_err(path, line(e.position()), "-", unreadable("row", &e)));
            }
        };
        let row = line(rec.position());
        if rec.iter().all(|f| f.is_empty()) {
            continue; // blank line
        }
        if let Some((line, column, message, _)) = cut_short {
            return Err(csv_err(path, line, &column, message));
        }
        // Left out if it is the last row; the next row, if any, makes it an error above. A force
        // row whose last field is empty was cut right after a comma (an empty field is a
        // dropout only in a tracker file).
        if rec.len() < ncols && !rec.is_empty() {
            let (n, message) = (rec.len(), format!("expected {ncols} fields, found {}", rec.len()));
            cut_short = Some((row, "-".into(), message, format!("has {n} of the header's {ncols} fields")));
            continue;
        }
        if !lenient_missing && rec.len() == ncols && rec.get(ncols - 1) == Some("") && idx.contains(&(ncols - 1)) {
            let column = fields.get(ncols - 1).map_or("-", |c| c).to_string();
            let note = format!("ends in an empty `{column}`");
            cut_short = Some((row, column, "`` is not a number".into(), note));
            continue;
        }
        if rec.len() != ncols {
            let hint = if rec.len() == ncols + 1 && rec.get(ncols).is_some_and(str::is_empty) {
                " (a trailing comma on the data rows but not on the header?)"
            } else {
                ""
            };
            return Err(csv_err(path, row, "-", format!("expected {ncols} fields, found {}{hint}", rec.len())));
        }
        // A row repeated exactly (an export that wrote a sample twice) carries nothing new.
        if previous.as_ref() == Some(&rec) {
            continue;
        }
        for (k, (&i, name)) in idx.iter().zip(names).enumerate() {
            let field = &rec[i];
            let v = if k == 0 {
                let t = parse_hms(field)
                    .ok_or_else(|| csv_err(path, row, name, format!("`{field}` is not a time hh:mm:ss.fff")))?;
                if t <= last_time {
                    let hint = crate::series::midnight_hint(last_time, t);
                    return Err(csv_err(path, row, name, format!("time {field} does not increase{hint}")));
                }
                last_time = t;
                t
            } else if lenient_missing && (field.is_empty() || field.eq_ignore_ascii_case("nan")) {
                f64::NAN
            } else {
                match field.parse::<f64>() {
                    // A literal below the smallest double, not zero as written but read as 0 (it
                    // had been, without a word); one beyond the largest is a dropout in a
                    // tracker file, like any magnitude above the dropout threshold.
                    Ok(v) if crate::series::underflows_to_zero(field, v) => {
                        return Err(csv_err(
                            path,
                            row,
                            name,
                            crate::series::out_of_range(field, v).unwrap_or_default(),
                        ));
                    }
                    Ok(v) if lenient_missing => v,
                    Ok(v) if !v.is_finite() => {
                        let why = crate::series::out_of_range(field, v)
                            .unwrap_or_else(|| format!("`{field}` is not a number"));
                        return Err(csv_err(path, row, name, why));
                    }
                    Ok(v) if v.abs() <= crate::series::DROPOUT_THRESHOLD => v,
                    Ok(_) => {
                        return Err(csv_err(
                            path,
                            row,
                            name,
                            format!(
                                "`{field}` is not a measured value (|v| > {:e}, the tracker's dropout marker; this file has no dropouts to interpolate)",
                                crate::series::DROPOUT_THRESHOLD
                            ),
                        ));
                    }
                    Err(_) => return Err(csv_err(path, row, name, format!("`{field}` is not a number"))),
                }
            };
            cols[k].push(v);
        }
        rows.push(row);
        previous = Some(rec);
    }
    if cols[0].is_empty() {
        return Err(csv_err(path, cut_short.as_ref().map_or(2, |c| c.0), "-", "no data rows"));
    }
    // An absent optional group (a sensor that never reported) reads as all dropouts.
    let n = cols[0].len();
    cols.resize(requested, vec![f64::NAN; n]);
    let note = cut_short.map(|(line, _, _, what)| {
        format!("{}:{line}: the last row {what} (a recording stopped mid-write?): left out", path.display())
    });
    Ok(Table { cols, rows, note })
}

/// What [`read_table`] read: one vector per requested column, the line of each row, and the
/// note of a last row cut short and left out.
struct Table {
    cols: Vec<Vec<f64>>,
    rows: Vec<usize>,
    note: Option<String>,
}

/// Reads an NDI Aurora CSV export (see the module documentation).
pub fn read_aurora(path: impl AsRef<Path>) -> Result<AuroraRecord> {
    let path = path.as_ref();
    let Table { cols, rows: line, note } = read_table(path, &AURORA_COLUMNS, 7, true)?;
    let mut cols = cols.into_iter();
    let mut next = || cols.next().unwrap_or_default();
    let time = next();
    let mut s1 = SensorTrack { rz: next(), ry: next(), rx: next(), tx: next(), ty: next(), tz: next() };
    let mut s2 = SensorTrack { rz: next(), ry: next(), rx: next(), tx: next(), ty: next(), tz: next() };
    s1.drop_all_zero_samples();
    s2.drop_all_zero_samples();
    Ok(AuroraRecord { time, s1, s2, line, notes: note.into_iter().collect() })
}

/// Reads an ATI force/torque CSV export (see the module documentation).
pub fn read_ati(path: impl AsRef<Path>) -> Result<ForceRecord> {
    let path = path.as_ref();
    let Table { cols, note, .. } = read_table(path, &ATI_COLUMNS, ATI_COLUMNS.len(), false)?;
    let mut cols = cols.into_iter();
    let mut next = || cols.next().unwrap_or_default();
    Ok(ForceRecord {
        time: next(),
        fx: next(),
        fy: next(),
        fz: next(),
        mx: next(),
        my: next(),
        mz: next(),
        notes: note.into_iter().collect(),
    })
}

impl AuroraRecord {
    /// Appends another recording whose times continue after this one's (errors if they overlap).
    pub fn append(&mut self, other: AuroraRecord) -> Result<()> {
        let at = |r: &AuroraRecord, i: usize| -> Vec<f64> {
            r.s1.channels().into_iter().chain(r.s2.channels()).filter_map(|c| c.get(i).copied()).collect()
        };
        let last = self.time.len().saturating_sub(1);
        let skip = continuation(&self.time, &other.time, &at(self, last), &at(&other, 0))?;
        self.time.extend(other.time.iter().skip(skip));
        self.line.extend(other.line.iter().skip(skip));
        self.notes.extend(other.notes);
        for (d, s) in self.s1.channels_mut().into_iter().zip(other.s1.channels()) {
            d.extend(s.iter().skip(skip));
        }
        for (d, s) in self.s2.channels_mut().into_iter().zip(other.s2.channels()) {
            d.extend(s.iter().skip(skip));
        }
        Ok(())
    }
}

impl ForceRecord {
    /// Appends another recording whose times continue after this one's.
    pub fn append(&mut self, other: ForceRecord) -> Result<()> {
        let at =
            |r: &ForceRecord, i: usize| -> Vec<f64> { r.channels().iter().filter_map(|c| c.get(i).copied()).collect() };
        let last = self.time.len().saturating_sub(1);
        let skip = continuation(&self.time, &other.time, &at(self, last), &at(&other, 0))?;
        self.time.extend(other.time.iter().skip(skip));
        for (d, s) in self.channels_mut().into_iter().zip(other.channels()) {
            d.extend(s.iter().skip(skip));
        }
        self.notes.extend(other.notes);
        Ok(())
    }

    /// The six channels in file order (`Fx` ... `Mz`).
    fn channels(&self) -> [&Vec<f64>; 6] {
        [&self.fx, &self.fy, &self.fz, &self.mx, &self.my, &self.mz]
    }

    fn channels_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [&mut self.fx, &mut self.fy, &mut self.fz, &mut self.mx, &mut self.my, &mut self.mz]
    }
}

/// Whether `path` is a file with a line after its header (an optional static period that is
/// absent, empty or a header alone is read as absent). Reads only as far as that line: it is
/// asked of each optional file several times before the file is read.
pub fn has_rows(path: &Path) -> bool {
    use std::io::BufRead;
    std::fs::File::open(path).is_ok_and(|f| {
        std::io::BufReader::new(f)
            .split(b'\n')
            .map_while(std::result::Result::ok)
            .filter(|l| l.iter().any(|c| !c.is_ascii_whitespace() && *c != 0 && *c != b','))
            .nth(1)
            .is_some()
    })
}

/// How closely the boundary sample written into two files must agree, relative to its magnitude
/// (at least 1), to be read as one sample ([`continuation`]): files written to different numbers
/// of decimals (3.702276 and 3.7023) had been refused as overlapping times (helper-60).
const BOUNDARY_TOLERANCE: f64 = 1e-3;

/// Where a recording with times `time_b` continues one with times `time_a`, given the values of
/// `a`'s last sample and `b`'s first (channels alike, in order): after `b`'s first sample when
/// it repeats `a`'s last (at the same time, every value within [`BOUNDARY_TOLERANCE`]: the
/// boundary sample written into both files by an export that split at it, read once, as a row
/// repeated within a file is), else from its start; an error when its times do not follow
/// `a`'s.
fn continuation(time_a: &[f64], time_b: &[f64], a_last: &[f64], b_first: &[f64]) -> Result<usize> {
    // Equal to the precision written, a dropout (NaN) equal to a dropout.
    let same = |x: &f64, y: &f64| {
        (x - y).abs() <= BOUNDARY_TOLERANCE * x.abs().max(y.abs()).max(1.0) || (x.is_nan() && y.is_nan())
    };
    let skip = usize::from(match (time_a.last(), time_b.first()) {
        (Some(s), Some(t)) if s == t => {
            a_last.len() == b_first.len() && a_last.iter().zip(b_first).all(|(x, y)| same(x, y))
        }
        _ => false,
    });
    if let (Some(s), Some(t)) = (time_a.last(), time_b.get(skip))
        && t <= s
    {
        return Err(Error::InvalidArgument(format!("times overlap: {t} s follows {s} s")));
    }
    Ok(skip)
}

/// The four parts of an Aurora recording, in time order.
pub const AURORA_PARTS: [&str; 4] = ["init", "a", "b", "lag"];

/// One experiment of the thesis's validation: both recordings joined on their own clocks, with
/// the sample ranges of the static start (`init`), the two motion sets and the trailing period.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Experiment name, e.g. `exp1-1`.
    pub name: String,
    /// Aurora data (init, a, b, lag concatenated), dropouts kept.
    pub aurora: AuroraRecord,
    /// Sample index ranges of `init`, set A, set B and `lag` in `aurora`.
    pub parts: [std::ops::Range<usize>; 4],
    /// ATI data (`raw-init` then `raw`).
    pub force: ForceRecord,
    /// How many of `force`'s rows came from `force-<name>-raw-init.csv` (0 without it); the
    /// rest are `force-<name>-raw.csv`'s.
    pub force_init_rows: usize,
    /// The files read, in order.
    pub files: Vec<PathBuf>,
    /// What loading found and repaired: a last row cut short, left out; tracker glitches read as
    /// dropouts ([`GlitchBounds`]).
    pub warnings: Vec<String>,
}

/// Which motion set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionSet {
    /// Set A: three motions one way (the first half).
    A,
    /// Set B: three motions the other way.
    B,
}

impl MotionSet {
    /// Index into [`Experiment::parts`].
    pub fn part_index(self) -> usize {
        match self {
            MotionSet::A => 1,
            MotionSet::B => 2,
        }
    }

    /// `"A"` or `"B"`.
    pub fn label(self) -> &'static str {
        match self {
            MotionSet::A => "A",
            MotionSet::B => "B",
        }
    }
}

impl Experiment {
    /// The six files of experiment `name` in `dir`, in load order.
    pub fn file_names(name: &str) -> Vec<String> {
        AURORA_PARTS
            .iter()
            .map(|part| format!("aurora-{name}-raw-{part}.csv"))
            .chain(["raw-init", "raw"].map(|s| format!("force-{name}-{s}.csv")))
            .collect()
    }

    /// The files of experiment `name` that `dir` lacks and that it needs (empty when it can be
    /// loaded): the two motion sets and the force recording, and one of the static periods
    /// (`aurora-<name>-raw-init.csv` or `-lag.csv`; the static start's force file,
    /// `force-<name>-raw-init.csv`, is optional too).
    pub fn missing_files(dir: impl AsRef<Path>, name: &str) -> Vec<String> {
        let dir = dir.as_ref();
        let has = |f: &str| dir.join(f).is_file();
        let optional_has = |f: &str| has_rows(&dir.join(f));
        let (init, lag) = (format!("aurora-{name}-raw-init.csv"), format!("aurora-{name}-raw-lag.csv"));
        let optional = [lag.clone(), format!("force-{name}-raw-init.csv"), init.clone()];
        let mut missing: Vec<String> =
            Experiment::file_names(name).into_iter().filter(|f| !optional.contains(f) && !has(f)).collect();
        if !optional_has(&init) && !optional_has(&lag) {
            missing.insert(0, format!("{init} or {lag} (a static period)"));
        }
        missing
    }

    /// Whether `dir` lacks experiment `name`'s trailing static period (`-lag.csv`, optional).
    pub fn lacks_trailing_period(dir: impl AsRef<Path>, name: &str) -> bool {
        !has_rows(&dir.as_ref().join(format!("aurora-{name}-raw-lag.csv")))
    }

    /// Whether `dir` lacks experiment `name`'s static start (`aurora-<name>-raw-init.csv`,
    /// optional when the trailing period is there: the rest pose then comes from that).
    pub fn lacks_static_start(dir: impl AsRef<Path>, name: &str) -> bool {
        !has_rows(&dir.as_ref().join(format!("aurora-{name}-raw-init.csv")))
    }

    /// Whether `dir` lacks experiment `name`'s force recording of the static start
    /// (`force-<name>-raw-init.csv`, optional).
    pub fn lacks_force_static_start(dir: impl AsRef<Path>, name: &str) -> bool {
        !has_rows(&dir.as_ref().join(format!("force-{name}-raw-init.csv")))
    }

    /// Loads `aurora-<name>-raw-{init,a,b,lag}.csv` and `force-<name>-raw-init.csv`,
    /// `force-<name>-raw.csv` from `dir`; either static period (`-init.csv`, `-lag.csv`) may be
    /// missing (an empty part), as may the force recording's static start.
    pub fn load(dir: impl AsRef<Path>, name: &str) -> Result<Experiment> {
        let dir = dir.as_ref();
        let mut aurora = AuroraRecord::default();
        let mut parts: [std::ops::Range<usize>; 4] = Default::default();
        let mut files = Vec::new();
        for (k, part) in AURORA_PARTS.iter().enumerate() {
            let path = dir.join(format!("aurora-{name}-raw-{part}.csv"));
            // Without a trailing static period the offset comes from the initial one alone, and
            // without a static start the rest pose and the offset come from the trailing one.
            if (*part == "lag" || *part == "init") && !has_rows(&path) {
                parts[k] = aurora.time.len()..aurora.time.len();
                continue;
            }
            let rec = read_aurora(&path)?;
            let start = aurora.time.len();
            let previous = files.last().map(|p: &PathBuf| p.display().to_string());
            aurora.append(rec).map_err(|e| csv_err(&path, 2, "Time", overlap_message(e, previous.as_deref())))?;
            parts[k] = start..aurora.time.len();
            files.push(path);
        }
        let mut force = ForceRecord::default();
        let mut force_init_rows = 0;
        for suffix in ["raw-init", "raw"] {
            let path = dir.join(format!("force-{name}-{suffix}.csv"));
            if suffix == "raw-init" && !has_rows(&path) {
                continue;
            }
            let rec = read_ati(&path)?;
            let previous =
                (suffix == "raw").then(|| dir.join(format!("force-{name}-raw-init.csv")).display().to_string());
            force.append(rec).map_err(|e| csv_err(&path, 2, "Time", overlap_message(e, previous.as_deref())))?;
            if suffix == "raw-init" {
                force_init_rows = force.time.len();
            }
            files.push(path);
        }
        let warnings = aurora.notes.iter().chain(&force.notes).cloned().collect();
        let mut exp = Experiment { name: name.to_string(), aurora, parts, force, force_init_rows, files, warnings };
        exp.drop_glitches();
        Ok(exp)
    }

    /// Reads each sensor's tracker glitches ([`GlitchBounds`]) as dropouts, all six channels of
    /// the sample, with a warning naming them.
    fn drop_glitches(&mut self) {
        let names = |s: usize| -> [&str; 6] { std::array::from_fn(|k| AURORA_COLUMNS[1 + 6 * (s - 1) + k]) };
        let found = [
            tracker_glitches(&self.aurora.time, &self.aurora.s1, names(1), SENSOR1_GLITCH),
            tracker_glitches(&self.aurora.time, &self.aurora.s2, names(2), SENSOR2_GLITCH),
        ];
        for (s, glitches) in found.iter().enumerate() {
            self.warnings.extend(glitch_warning(self, s + 1, glitches));
            let track = if s == 0 { &mut self.aurora.s1 } else { &mut self.aurora.s2 };
            for c in track.channels_mut() {
                glitches.iter().for_each(|g| c[g.0] = f64::NAN);
            }
        }
    }

    /// The force file (`force-<name>-raw-init.csv` or `force-<name>-raw.csv`) that row `i` of
    /// [`Experiment::force`] was read from.
    pub fn force_file_of(&self, i: usize) -> String {
        let suffix = if i < self.force_init_rows { "raw-init" } else { "raw" };
        format!("force-{}-{suffix}.csv", self.name)
    }

    /// The Aurora file (`aurora-<name>-raw-<part>.csv`) that sample `i` of [`Experiment::aurora`]
    /// was read from.
    pub fn aurora_file_of(&self, i: usize) -> String {
        let part = self.parts.iter().position(|r| r.contains(&i)).unwrap_or(0);
        format!("aurora-{}-raw-{}.csv", self.name, AURORA_PARTS[part])
    }

    /// Time span `(first, last)` (s, Aurora clock) of a motion set.
    pub fn set_span(&self, set: MotionSet) -> (f64, f64) {
        let r = &self.parts[set.part_index()];
        (self.aurora.time[r.start], self.aurora.time[r.end - 1])
    }

    /// Dropped rows `(sensor1, sensor2)` in a part (0 = init, 1 = A, 2 = B, 3 = lag).
    pub fn dropouts(&self, part: usize) -> (usize, usize) {
        let r = self.parts.get(part).cloned().unwrap_or(0..0);
        (self.aurora.s1.dropout_rows(r.clone()), self.aurora.s2.dropout_rows(r))
    }
}

/// How far one Aurora sample may stray from the median of its neighbours (the three valid
/// samples before it and the three after, within [`GLITCH_WINDOW_S`]) before it is read as a
/// tracker glitch, a dropout: a position (mm) and its coil axis's direction (degrees). No motion
/// of the rig does that within 0.15 s; the published recordings stray by at most 10.5 mm and 5.9° (sensor1) and 66 mm and
/// 15° (sensor2, by the gimbal motor), so the bounds are 5 and 3 times those, and flag nothing
/// there. A single sample 5 m off (a tracker glitch typed into exp1-1) had failed the board
/// axis's fit without naming the sample, and an angle field of 5000° had put set A at 3.9 %.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlitchBounds {
    /// The largest distance from the neighbours' median position (mm).
    pub position_mm: f64,
    /// The largest angle of the coil axis from the neighbours' median axis (degrees).
    pub angle_deg: f64,
}

/// How far in time (s) a sample's neighbours may be for [`GlitchBounds`] (six samples at 40 Hz):
/// with fewer than three valid ones that near, a sample is not judged by them.
pub const GLITCH_WINDOW_S: f64 = 0.15;

/// [`GlitchBounds`] of sensor1 (the skull).
pub const SENSOR1_GLITCH: GlitchBounds = GlitchBounds { position_mm: 50.0, angle_deg: 30.0 };
/// [`GlitchBounds`] of sensor2 (the cage, noisier by the gimbal motor).
pub const SENSOR2_GLITCH: GlitchBounds = GlitchBounds { position_mm: 200.0, angle_deg: 45.0 };
/// Values no Aurora sample of this rig can have, each one a glitch whatever its neighbours: an
/// Euler angle beyond ±1e5° (the tracker writes them within ±180°; an exporter that unwrapped
/// them would stay within a few turns on a board turned by tens of degrees, and a full turn more
/// is the same rotation: `euler_angles_a_full_turn_apart_describe_the_same_motion`) and a position
/// coordinate beyond ±2000 mm (its field generators measure within about 0.7 m).
pub const IMPOSSIBLE_ANGLE_DEG: f64 = 1e5;
/// See [`IMPOSSIBLE_ANGLE_DEG`].
pub const IMPOSSIBLE_POSITION_MM: f64 = 2000.0;

/// The rows of `track` that are tracker glitches ([`GlitchBounds`], [`IMPOSSIBLE_ANGLE_DEG`]),
/// with what is wrong with each; dropouts are not looked at.
fn tracker_glitches(time: &[f64], track: &SensorTrack, names: [&str; 6], bounds: GlitchBounds) -> Vec<(usize, String)> {
    let ch = track.channels();
    let valid: Vec<usize> = (0..track.len()).filter(|&i| ch.iter().all(|c| !is_dropout(c[i]))).collect();
    let mut glitches = Vec::new();
    let mut plausible = Vec::new();
    for &i in &valid {
        let impossible =
            (0..6).find(|&k| ch[k][i].abs() > if k < 3 { IMPOSSIBLE_ANGLE_DEG } else { IMPOSSIBLE_POSITION_MM });
        match impossible {
            Some(k) => glitches.push((i, format!("`{}` is {}", names[k], ch[k][i]))),
            None => plausible.push(i),
        }
    }
    let u: Vec<Vector3<f64>> =
        plausible.iter().map(|&i| crate::kinematics::sensor_axis(ch[0][i], ch[1][i], ch[2][i])).collect();
    let p: Vec<Vector3<f64>> = plausible.iter().map(|&i| Vector3::new(ch[3][i], ch[4][i], ch[5][i])).collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let m = v.len() / 2;
        if v.len().is_multiple_of(2) { 0.5 * (v[m - 1] + v[m]) } else { v[m] }
    };
    let centre = |x: &[Vector3<f64>], around: &[usize]| {
        Vector3::from_fn(|r, _| median(around.iter().map(|&j| x[j][r]).collect()))
    };
    for k in 0..plausible.len() {
        // Its neighbours are near it in time: across a long dropout burst the samples on the
        // far side have moved on (helper-50: two samples beside a 2 s gap had been flagged).
        let near = |j: &usize| (time[plausible[*j]] - time[plausible[k]]).abs() <= GLITCH_WINDOW_S;
        let around: Vec<usize> =
            (k.saturating_sub(3)..k).chain(k + 1..(k + 4).min(plausible.len())).filter(near).collect();
        if around.len() < 3 {
            continue;
        }
        let (mp, mu) = (centre(&p, &around), centre(&u, &around));
        let dist = (p[k] - mp).norm();
        let angle = if mu.norm() > 0.0 { u[k].dot(&mu.normalize()).clamp(-1.0, 1.0).acos().to_degrees() } else { 0.0 };
        if dist > bounds.position_mm || angle > bounds.angle_deg {
            glitches.push((plausible[k], format!("{dist:.1} mm and {angle:.1}° off the median of its neighbours")));
        }
    }
    glitches.sort_by_key(|g| g.0);
    glitches
}

/// Sensor `which`'s glitches ([`tracker_glitches`]) in `exp`, as one warning naming each file and
/// line (the first five), or none.
fn glitch_warning(exp: &Experiment, which: usize, glitches: &[(usize, String)]) -> Option<String> {
    let a = &exp.aurora;
    let shown: Vec<String> = glitches
        .iter()
        .take(5)
        .map(|(i, why)| format!("{}:{} ({why})", exp.aurora_file_of(*i), a.line.get(*i).copied().unwrap_or(0)))
        .collect();
    let more = if glitches.len() > 5 { format!(" and {} more", glitches.len() - 5) } else { String::new() };
    let sensor = if which == 1 { "sensor1 (the skull)" } else { "sensor2 (the cage)" };
    (!glitches.is_empty()).then(|| {
        format!(
            "{sensor}: {} sample(s) read as dropouts, tracker glitches no motion of the rig makes: {}{more}",
            glitches.len(),
            shown.join(", ")
        )
    })
}

/// The experiments published with the thesis (`shared/thesis-data`).
pub const THESIS_EXPERIMENTS: [&str; 8] =
    ["exp1-1", "exp1-2", "exp1-3", "exp2-trigger-1", "exp2-trigger-2", "exp5-1", "exp5-2", "exp5-3"];
