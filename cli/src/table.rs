//! Time-series CSV files for `replay`, `compare` and `identify`: a header
//! row naming the columns, a time column, numeric cells. Everything is read
//! and checked before anything is written; errors name the file, the line,
//! the data row and the column.
//!
//! - The time column is `time` (any case; also `t`), in seconds, or as
//!   `hh:mm:ss.fff` clock time; it must increase strictly.
//! - A cell that is empty, `nan`, or has a magnitude above 1e20 (the NDI
//!   Aurora marks a dropped sample with such a number, -3.697e28 in the
//!   thesis data) is *missing*: [`Table::column`] fills it by linear
//!   interpolation in time (before the first or after the last value: that
//!   value) and counts it, and [`Table::present`] says which cells were
//!   measured, so that commands can leave filled values out of what they score.
//! - Other cells must be numbers, in the columns a command reads: a column it does not read
//!   (a note, a label) is ignored, whatever it holds.
//! - A number must be one a 64-bit float holds ([`out_of_range`]): `1e400` (beyond 1.8e308) and a
//!   literal that is not zero but below 4.9e-324 (`1e-400`, which would read as 0) are errors,
//!   in the time column too; subnormals (4.9e-324 to 2.2e-308) are read as they parse.

use crate::{Failure, MAX_CSV_BYTES, read_text};
use gyrodyn_replay::csv_hints::LineCounter;
use gyrodyn_replay::series::{fill_dropouts, is_dropout, out_of_range, parse_hms};
use std::path::Path;

/// A parsed time-series table (missing cells still NaN until [`Table::column`]).
pub struct Table {
    /// The file as the user named it.
    pub file: String,
    /// Column names, in file order (the time column included).
    pub headers: Vec<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Columns (NaN = missing), indexed like `headers`.
    cols: Vec<Vec<f64>>,
    /// The index of the time column.
    time_col: usize,
    /// Per column, the error for its first cell that is not a number: raised when the column is
    /// used, so columns a command does not read (notes, labels) are ignored.
    bad: Vec<Option<String>>,
}

/// A time cell: seconds, or `hh:mm:ss.fff`.
fn parse_time(cell: &str) -> Option<f64> {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Some(v),
        Ok(_) => None,
        Err(_) => parse_hms(cell),
    }
}

impl Table {
    /// Reads a table from a file.
    pub fn load(path: &Path) -> Result<Table, Failure> {
        let text = read_text(path, MAX_CSV_BYTES)?;
        Table::parse(&text, &path.display().to_string())
    }

    /// Parses a table (`file` names it in messages).
    pub fn parse(text: &str, file: &str) -> Result<Table, Failure> {
        let err = |line: u64, msg: String| Failure::input(format!("{file}:{line}: error: {msg}"));
        if text.trim().is_empty() {
            return Err(err(1, "the file is empty: expected a header row with a `time` column".into()));
        }
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(text.as_bytes());
        let headers: Vec<String> = rdr
            .headers()
            .map_err(|e| err(1, format!("cannot read the header row: {e}")))?
            .iter()
            .map(|h| h.trim_start_matches('\u{feff}').to_string())
            .collect();
        // (A set: the scan of the columns before each had taken 39 s for 100,000: helper-68.)
        let mut seen = std::collections::HashSet::with_capacity(headers.len());
        for (j, h) in headers.iter().enumerate() {
            if h.is_empty() {
                return Err(err(1, format!("column {} has an empty name", j + 1)));
            }
            if !seen.insert(h.as_str()) {
                return Err(err(1, format!("column `{h}` appears twice in the header")));
            }
        }
        // (Two of them had been read as the first, silently: helper-68.)
        let times: Vec<&String> = headers.iter().filter(|h| h.eq_ignore_ascii_case("time")).collect();
        if times.len() > 1 {
            return Err(err(
                1,
                format!("columns `{}` and `{}` are both a time column (any case): keep one", times[0], times[1]),
            ));
        }
        let time_col = headers
            .iter()
            .position(|h| h.eq_ignore_ascii_case("time"))
            .or_else(|| headers.iter().position(|h| h == "t"))
            .ok_or_else(|| {
                err(
                    1,
                    format!(
                        "no time column: the header (`{}`) must name a column `time` (seconds or hh:mm:ss.fff){}{}",
                        gyrodyn_replay::csv_hints::quote_header(&headers),
                        unit_header("time", &headers).or_else(|| unit_header("t", &headers)).unwrap_or_default(),
                        gyrodyn_replay::csv_hints::separator_hint(&headers)
                    ),
                )
            })?;
        let mut cols = vec![Vec::new(); headers.len()];
        let mut bad: Vec<Option<String>> = vec![None; headers.len()];
        let mut time = Vec::new();
        let mut lines = LineCounter::new(text.as_bytes());
        for (r, rec) in rdr.records().enumerate() {
            let row = r + 1;
            let rec = rec.map_err(|e| record_failure(text, file, &e, row))?;
            let line = record_line(&mut lines, rec.position(), row);
            for (j, cell) in rec.iter().enumerate() {
                if j == time_col {
                    // (A time of `1e-400` had been read as 0 s.)
                    if let Some(why) = cell.parse::<f64>().ok().and_then(|t| out_of_range(cell, t)) {
                        return Err(err(line, format!("row {row}, column `{}`: {why}", headers[j])));
                    }
                    let t = parse_time(cell).ok_or_else(|| {
                        err(
                            line,
                            format!(
                                "row {row}, column `{}`: `{cell}` is not a time (seconds or hh:mm:ss.fff)",
                                headers[j]
                            ),
                        )
                    })?;
                    if let Some(&prev) = time.last()
                        && t <= prev
                    {
                        return Err(err(
                            line,
                            format!(
                                "row {row}, column `{}`: time {cell} does not increase (previous row: {} s){}",
                                headers[j],
                                crate::numbers::plain(prev),
                                gyrodyn_replay::series::midnight_hint(prev, t)
                            ),
                        ));
                    }
                    time.push(t);
                    cols[j].push(t);
                    continue;
                }
                let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                    f64::NAN
                } else {
                    let parsed = cell.parse::<f64>();
                    // A literal beyond a double: `1e400` read as infinity, or `1e-400` as 0 (which
                    // had been read so without a word).
                    let range = parsed.as_ref().ok().and_then(|&v| out_of_range(cell, v));
                    match (parsed, range) {
                        (_, Some(why)) => {
                            if bad[j].is_none() {
                                bad[j] =
                                    Some(format!("{file}:{line}: error: row {row}, column `{}`: {why}", headers[j]));
                            }
                            f64::NAN
                        }
                        (Ok(v), None) if v.is_finite() => {
                            if is_dropout(v) {
                                f64::NAN
                            } else {
                                v
                            }
                        }
                        // (`-nan` is missing as `nan` is.)
                        (Ok(v), None) if v.is_nan() => f64::NAN,
                        (parsed, None) => {
                            if bad[j].is_none() {
                                // (The comma hint only where a comma is: `inf` and `1e400` had
                                // been asked about a decimal comma: helper-68.)
                                let why = if parsed.is_ok() {
                                    " is not a finite number (leave the cell empty or write nan for a missing value)"
                                } else if cell.contains(',')
                                    && cell.replacen(',', ".", 1).parse::<f64>().is_ok_and(f64::is_finite)
                                {
                                    " is not a number (a decimal comma? write a decimal point)"
                                } else {
                                    " is not a number"
                                };
                                bad[j] = Some(format!(
                                    "{file}:{line}: error: row {row}, column `{}`: `{cell}`{why}",
                                    headers[j]
                                ));
                            }
                            f64::NAN
                        }
                    }
                };
                cols[j].push(v);
            }
        }
        if time.is_empty() {
            return Err(err(2, "no data rows after the header".into()));
        }
        Ok(Table { file: file.to_string(), headers, time, cols, time_col, bad })
    }

    /// Whether column `j` is the time column.
    pub fn is_time_column(&self, j: usize) -> bool {
        j == self.time_col
    }

    /// The index of a column by exact name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    /// A column with its missing cells filled by linear interpolation, and
    /// how many there were. Errors if every cell is missing.
    pub fn column(&self, j: usize) -> Result<(Vec<f64>, usize), Failure> {
        self.check_numbers(j)?;
        let mut v = self.cols[j].clone();
        let n = fill_dropouts(&self.time, &mut v).map_err(|_| {
            Failure::input(format!("{}: error: column `{}` has no valid value", self.file, self.headers[j]))
        })?;
        Ok((v, n))
    }

    /// Which cells of column `j` hold a value (false where missing: empty, `nan` or a dropout
    /// marker; [`Table::column`] fills those).
    pub fn present(&self, j: usize) -> Result<Vec<bool>, Failure> {
        self.check_numbers(j)?;
        Ok(self.cols[j].iter().map(|v| !v.is_nan()).collect())
    }

    /// The error for column `j`'s first cell that is not a number, if it has one.
    fn check_numbers(&self, j: usize) -> Result<(), Failure> {
        match &self.bad[j] {
            Some(msg) => Err(Failure::input(msg.clone())),
            None => Ok(()),
        }
    }

    /// A column by name, filled; `Ok(None)` if absent.
    pub fn column_named(&self, name: &str) -> Result<Option<(Vec<f64>, usize)>, Failure> {
        match self.index(name) {
            Some(j) => self.column(j).map(Some),
            None => Ok(None),
        }
    }

    /// The error for a missing required column, with a suggestion.
    pub fn missing(&self, names: &[String], what: &str) -> Failure {
        self.missing_except(names, what, &[])
    }

    /// [`Table::missing`], never suggesting a header in `valid` (a column the command reads as
    /// itself, such as `alpha_dot` when `alpha_ddot` is missing).
    pub fn missing_except(&self, names: &[String], what: &str, valid: &[String]) -> Failure {
        let hint = typo_hint(names, &self.headers, valid);
        let list: Vec<String> = names.iter().map(|m| format!("`{m}`")).collect();
        Failure::input(format!(
            "{}:1: error: missing column{} {}{hint}; {what} (the header is `{}`){}",
            self.file,
            if names.len() == 1 { "" } else { "s" },
            list.join(", "),
            gyrodyn_replay::csv_hints::quote_header(&self.headers),
            gyrodyn_replay::csv_hints::separator_hint(&self.headers)
        ))
    }
}

/// The hint for missing columns `missing`: the first header that looks like a typo of one,
/// never one in `valid` (a column the command reads as itself), or empty.
pub fn typo_hint(missing: &[impl AsRef<str>], headers: &[impl AsRef<str>], valid: &[impl AsRef<str>]) -> String {
    if let Some(h) = missing.iter().find_map(|m| unit_header(m.as_ref(), headers)) {
        return h;
    }
    let candidates = || headers.iter().map(AsRef::as_ref).filter(|h| !valid.iter().any(|v| v.as_ref() == *h));
    missing
        .iter()
        .find_map(|m| gyrodyn_deriver::diag::suggest(m.as_ref(), candidates()))
        .map(|s| format!(" (the header has `{s}`: a typo?)"))
        .unwrap_or_default()
}

/// The hint for a column `name` whose header carries a unit (`phi [rad]`, `phi (rad)`,
/// `phi/rad`, any case): headers are bare names, values SI.
pub fn unit_header(name: &str, headers: &[impl AsRef<str>]) -> Option<String> {
    headers.iter().map(AsRef::as_ref).find_map(|h| {
        let head = h.get(..name.len()).filter(|p| p.eq_ignore_ascii_case(name))?;
        let rest = h[head.len()..].trim_start();
        (rest.starts_with('[') || rest.starts_with('(') || rest.starts_with('/')).then(|| {
            format!(" (the header has `{h}`: headers are bare names, without units; name it `{name}`, with its values in SI)")
        })
    })
}

/// The line of data row `row` (1-based) that the CSV reader found at `position`, counted by
/// `lines` over the file's text.
pub fn record_line(lines: &mut LineCounter, position: Option<&csv::Position>, row: usize) -> u64 {
    position.map_or(row as u64 + 1, |p| lines.line_at(p.byte()))
}

/// The failure for an unreadable CSV record of `text` (data row `row`, 1-based): file, line, and
/// a field-count mismatch spelled out.
pub fn record_failure(text: &str, file: &str, e: &csv::Error, row: usize) -> Failure {
    let line = record_line(&mut LineCounter::new(text.as_bytes()), e.position(), row);
    // An odd number of quotes from the row to the end of the file: one of them is not closed,
    // and the reader ran a field on into the rows after it (it had read as a field count alone:
    // helper-68; counted on the row's first line only, a closed multi-line field had drawn it:
    // helper-70).
    let rest = e.position().and_then(|p| text.get(p.byte() as usize..)).unwrap_or("");
    let unclosed = if rest.matches('"').count() % 2 == 1 {
        " (a `\"` opened in this row is not closed: the quoted field runs on to the next quote)"
    } else {
        ""
    };
    let msg = match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            // More fields than the header: a decimal comma splits one number into two (`0,2`
            // for 0.2 had read as a field count alone: helper-74).
            let comma = if *len > *expected_len && unclosed.is_empty() {
                " (a decimal comma? `0,2` for 0.2 splits a number in two: write decimal points)"
            } else {
                ""
            };
            format!("row {row} has {len} fields but the header has {expected_len}{unclosed}{comma}")
        }
        _ => format!("row {row}: {e}"),
    };
    Failure::input(format!("{file}:{line}: error: {msg}"))
}
