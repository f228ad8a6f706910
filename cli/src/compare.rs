//! `gyrodyn compare`: a predicted torque (the output of `gyrodyn replay`) against a measured
//! one — the lag between their clocks, the offset of a zeroed sensor, and nRMSE raw and filtered
//! over an evaluation window (documented in `docs/validation.md`).

use crate::Failure;
use crate::numbers::{fixed, fixed_signed, plain, significant};
use crate::replay::{MAX_MISSING_SHARE, sample_dt, warn_coarse_stamps};
use crate::table::Table;
use clap::Args;
use gyrodyn_replay::align::{STEP_TOLERANCE, estimate_lag_where};
use gyrodyn_replay::metrics::{max_abs_error, nrmse};
use gyrodyn_replay::pipeline::FilterSpec;
use gyrodyn_replay::plot::TorquePlot;
use gyrodyn_replay::series::{CubicSpline, fill_dropouts, grid_fits, linear_at};
use std::fmt::Write as _;
use std::path::PathBuf;

/// `T0:T1` in seconds.
pub fn parse_span(s: &str, flag: &str) -> Result<(f64, f64), Failure> {
    let bad = || Failure::input(format!("error: {flag} `{s}`: expected START:END in seconds, e.g. {flag} 0:1.5"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    if b <= a {
        return Err(Failure::input(format!(
            "error: {flag} `{s}`: the end ({} s) must come after the start ({} s)",
            plain(b),
            plain(a)
        )));
    }
    Ok((a, b))
}

/// Options of `gyrodyn compare`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Predicted torque: a CSV with `time` and `tau_<c>` columns (the output of `gyrodyn replay`).
    #[arg(long)]
    pub predicted: PathBuf,
    /// Measured torque: a CSV with a time column and the torque column.
    #[arg(long)]
    pub measured: PathBuf,
    /// The predicted column (default: the first `tau_*` column).
    #[arg(long)]
    pub column: Option<String>,
    /// The measured column (default: the same name as the predicted one).
    #[arg(long)]
    pub measured_column: Option<String>,
    /// Factor applied to the measured column (e.g. -1 for an ATI sensor's `Mx`).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub scale: f64,
    /// Lag search window (s): the lag is searched within +-MAX_LAG; 0 disables the search.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub max_lag: f64,
    /// Static window START:END (s, measured clock) for the offset of a zeroed sensor (default: the first second of the common time span from its first scored sample).
    #[arg(long, allow_hyphen_values = true)]
    pub r#static: Option<String>,
    /// The measurement is absolute: no offset.
    #[arg(long, conflicts_with = "static")]
    pub no_offset: bool,
    /// Evaluate the metrics over START:END (s, measured clock) only (default: the whole common span); it must reach past the comparison filter's start-up at the span's ends (see --filter-hz).
    #[arg(long, allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Low-pass (Hz) of the filtered metric and of the lag search, applied to both signals (zero-phase Butterworth). Its start-up covers the first and last 4 / FILTER_HZ s of the common span (up to --filter-order 6, longer above): a --window with no scored sample outside it is refused, not scored.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub filter_hz: f64,
    /// Order of that filter (one pass).
    #[arg(long, default_value_t = 6)]
    pub filter_order: usize,
    /// Write an SVG plot (predicted vs measured, error below) to this file; with --window, of that span.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// The result of a comparison.
pub struct Comparison {
    /// Common time base (measured sample times inside the predicted span).
    pub time: Vec<f64>,
    /// Measured torque there (scaled).
    pub measured: Vec<f64>,
    /// Prediction there, shifted by the lag, offset added.
    pub predicted: Vec<f64>,
    /// Lag (s): `measured(t) ~ predicted(t - lag)`.
    pub lag: f64,
    /// Correlation at the lag (NaN without a lag search; written as an empty cell).
    pub correlation: f64,
    /// True when the lag sits on the edge of the search window.
    pub at_edge: bool,
    /// Why the lag may be wrong ([`gyrodyn_replay::align::Lag::doubts`]); empty without a search.
    pub lag_doubts: Vec<String>,
    /// Offset added to the prediction (measured - predicted over the static window).
    pub offset: f64,
    /// Static window used.
    pub static_span: Option<(f64, f64)>,
    /// Metrics over the evaluation window.
    pub nrmse_raw: f64,
    /// After the filter.
    pub nrmse_filtered: f64,
    /// Largest absolute error (raw).
    pub max_error: f64,
    /// Samples in the evaluation window that were scored.
    pub samples: usize,
    /// Common samples left out of the offset and the metrics: the measured value is missing, or
    /// the prediction is (a missing value, or a gap of more than [`MAX_GAP_STEPS`] steps).
    pub left_out: usize,
}

/// The longest step of the predicted series, in sampling intervals, across which a measured sample is
/// still scored: a prediction is interpolated between neighbouring samples, never across a gap.
pub const MAX_GAP_STEPS: f64 = 2.0;

/// Whether a series sampled at `pt` exists at each time of `at`: both its samples around it hold a
/// value (`present`) and are at most [`MAX_GAP_STEPS`] sampling intervals apart.
fn covered_at(pt: &[f64], present: &[bool], at: &[f64]) -> Vec<bool> {
    let max_step = MAX_GAP_STEPS * sample_dt(pt) * (1.0 + 1e-9);
    at.iter()
        .map(|&x| {
            let j = pt.partition_point(|&t| t <= x);
            match j {
                0 => false,
                _ if j == pt.len() => pt[j - 1] == x && present[j - 1],
                _ if pt[j - 1] == x => present[j - 1],
                _ => present[j - 1] && present[j] && pt[j] - pt[j - 1] <= max_step,
            }
        })
        .collect()
}

fn filter_name(hz: f64) -> String {
    format!("nrmse_{}hz", crate::numbers::cell(hz).replace('.', "p"))
}

/// Compares a predicted and a measured series (see [`CompareArgs`]). Missing values arrive
/// filled (for the lag search), with `p_present` and `m_present` saying which were measured: only
/// samples where both exist enter the offset and the metrics.
#[allow(clippy::too_many_arguments)]
pub fn compare_series(
    pt: &[f64],
    pv: &[f64],
    p_present: &[bool],
    mt: &[f64],
    mv: &[f64],
    m_present: &[bool],
    a: &CompareArgs,
    label: &str,
) -> Result<Comparison, Failure> {
    let input = |m: String| Failure::input(format!("error: {label}: {m}"));
    let spline = CubicSpline::new(pt, pv).map_err(|e| input(format!("predicted series: {e}")))?;
    // The prediction at times `at`: the spline where it is covered, a straight line across a gap
    // (a spline would overshoot there and spoil the lag search and the filtered neighbours).
    let bridged = |at: &[f64], covered: &[bool]| -> Vec<f64> {
        at.iter().zip(covered).map(|(&x, &c)| if c { spline.eval(x) } else { linear_at(pt, pv, x) }).collect()
    };
    let dt = sample_dt(mt);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(input("the measured series needs at least two samples".into()));
    }
    let fs = 1.0 / dt;
    let sos = FilterSpec { order: a.filter_order, cutoff_hz: a.filter_hz }
        .design_checked("the comparison filter (--filter-order, --filter-hz)", fs)
        .map_err(|e| input(e.to_string()))?;
    if !(a.max_lag.is_finite() && a.max_lag >= 0.0) {
        return Err(input(format!("--max-lag must be a non-negative number of seconds, got {}", plain(a.max_lag))));
    }
    check_max_lag(a.max_lag, dt, label)?;
    // Lag: on a uniform grid over the overlap, both filtered.
    let (lo, hi) = (pt[0].max(mt[0]), pt[pt.len() - 1].min(mt[mt.len() - 1]));
    if hi - lo < 2.0 * a.max_lag + 10.0 * dt {
        return Err(input(format!(
            "the predicted ({}..{} s) and measured ({}..{} s) series overlap by {} s, too little for a lag search of +-{} s",
            fixed(pt[0], 3),
            fixed(pt[pt.len() - 1], 3),
            fixed(mt[0], 3),
            fixed(mt[mt.len() - 1], 3),
            fixed((hi - lo).max(0.0), 3),
            plain(a.max_lag)
        )));
    }
    let (mut lag, mut correlation, mut at_edge, mut lag_doubts) = (0.0, f64::NAN, false, Vec::new());
    if a.max_lag > 0.0 {
        let steps = ((hi - lo) / dt).floor();
        let k = steps as usize + 1;
        if !grid_fits(steps, mt.len()) {
            return Err(input(format!(
                "the overlap {}..{} s at the measured series' sampling interval {} s would need {k} grid points for {} measured samples: the times have a gap far longer than the step",
                fixed(lo, 3),
                fixed(hi, 3),
                fixed(dt, 6),
                mt.len()
            )));
        }
        // The measured rows themselves when they are uniform but for the rounding of their
        // stamps: a grid of its own, off the rows by that rounding, had put a series compared
        // with itself through two interpolations (straight lines and the spline), 1e-16 apart,
        // enough to refine the perfect match off lag 0 (9e-6 N m of error: helper-71).
        let rows: Vec<usize> = (0..mt.len()).filter(|&i| mt[i] >= lo && mt[i] <= hi).collect();
        let on_rows = rows.len() >= 2
            && rows.windows(2).all(|w| w[1] == w[0] + 1 && ((mt[w[1]] - mt[w[0]]) - dt).abs() <= STEP_TOLERANCE * dt);
        let (grid, mut mg): (Vec<f64>, Vec<f64>) = if on_rows {
            rows.iter().map(|&i| (mt[i], mv[i])).unzip()
        } else {
            (0..k).map(|i| lo + i as f64 * dt).map(|x| (x, linear_at(mt, mv, x))).unzip()
        };
        let (p_on, m_on) = (covered_at(pt, p_present, &grid), covered_at(mt, m_present, &grid));
        let mut pg = bridged(&grid, &p_on);
        // Both series bridged by straight lines over the gaps of either, so that the filters
        // spread the same thing from a gap into its neighbours in both: a gap in one file alone
        // had drawn the lag of identical series to 3.7 ms (helper-68).
        let both: Vec<bool> = p_on.iter().zip(&m_on).map(|(p, m)| *p && *m).collect();
        if both.contains(&true) {
            for v in [&mut pg, &mut mg] {
                v.iter_mut().zip(&both).filter(|(_, on)| !**on).for_each(|(x, _)| *x = f64::NAN);
                fill_dropouts(&grid, v).map_err(|e| input(e.to_string()))?;
            }
        }
        let mf = sos.filtfilt(&mg).map_err(|e| input(e.to_string()))?;
        let pf = sos.filtfilt(&pg).map_err(|e| input(e.to_string()))?;
        // Scored where both series exist (the filled gaps carry the filters, not the score), each
        // centred on its mean over the same samples (over each one's own, a gap in one file had
        // put the means of identical series apart, and their lag at 3.7 ms: helper-68).
        let l = estimate_lag_where(&mf, &pf, Some((&both, &both)), fs, a.max_lag)
            .map_err(|e| input(format!("lag search: {}", with_lag_flag(e))))?;
        (lag, correlation, at_edge, lag_doubts) = (l.seconds, l.correlation, l.at_window_edge, l.doubts(a.max_lag));
        // A poor match (below the 0.95 that draws a doubt) that the prediction's negative matches
        // better and well: a flipped sign (a two-tone motion's flip had matched at 0.94 at a
        // wrong lag, and gone unnamed under a 0.9 bound).
        if l.correlation < 0.95 {
            let neg: Vec<f64> = pf.iter().map(|v| -v).collect();
            if let Ok(f) = estimate_lag_where(&mf, &neg, Some((&both, &both)), fs, a.max_lag)
                && f.correlation > 0.9_f64.max(l.correlation + 0.02)
            {
                lag_doubts.push(format!(
                    "the measured torque matches the prediction with its sign flipped (correlation {:.4} at a lag of {} s): give --scale -1 if the sensor's axis points the other way",
                    f.correlation,
                    fixed_signed(f.seconds, 4)
                ));
            }
        }
    }
    // Common time base: measured samples whose shifted time is inside the prediction.
    let idx: Vec<usize> = (0..mt.len()).filter(|&i| mt[i] - lag >= pt[0] && mt[i] - lag <= pt[pt.len() - 1]).collect();
    if idx.len() < 10 {
        return Err(input("fewer than 10 measured samples fall inside the predicted time span".into()));
    }
    let time: Vec<f64> = idx.iter().map(|&i| mt[i]).collect();
    let measured: Vec<f64> = idx.iter().map(|&i| mv[i]).collect();
    let shifted: Vec<f64> = time.iter().map(|&x| x - lag).collect();
    let covered = covered_at(pt, p_present, &shifted);
    let mut predicted = bridged(&shifted, &covered);
    let scored: Vec<bool> = covered.iter().zip(&idx).map(|(&p, &i)| p && m_present[i]).collect();
    let (mut offset, mut static_span) = (0.0, None);
    if !a.no_offset {
        let (s0, s1) = match &a.r#static {
            Some(s) => parse_span(s, "--static")?,
            None => {
                let first = (0..time.len()).find(|&i| scored[i]).map_or(time[0], |i| time[i]);
                (first, first + 1.0)
            }
        };
        let sel: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= s0 && time[i] <= s1 && scored[i]).collect();
        if sel.is_empty() {
            return Err(input(format!(
                "no common samples in the static window {}..{} s (the common span is {}..{} s; samples where either value is missing do not count)",
                plain(s0),
                plain(s1),
                fixed(time[0], 3),
                fixed(time[time.len() - 1], 3)
            )));
        }
        offset = sel.iter().map(|&i| measured[i] - predicted[i]).sum::<f64>() / sel.len() as f64;
        predicted.iter_mut().for_each(|p| *p += offset);
        static_span = Some((s0, s1));
    }
    let (w0, w1) = match &a.window {
        Some(s) => parse_span(s, "--window")?,
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let win: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= w0 && time[i] <= w1 && scored[i]).collect();
    if win.len() < 2 {
        return Err(input(format!(
            "fewer than 2 common samples with both values in the evaluation window {}..{} s",
            plain(w0),
            plain(w1)
        )));
    }
    // The comparison filter's start-up at the common span's ends: a window whose every scored
    // sample lies in it would be scored on that start-up alone (and the lag too, when the files
    // overlap by less). Refused, where it had been scored with a warning (helper-68).
    let startup = gyrodyn_replay::signal::startup_s(a.filter_order, a.filter_hz);
    let (first, last) = (time[0], time[time.len() - 1]);
    // How far each scored sample of the window is from the nearer end of the span.
    let best = win.iter().map(|&i| (time[i] - first).min(last - time[i])).fold(0.0, f64::max);
    // (Within rounding of the times: a sample at exactly the start-up's end is outside it.)
    if best < startup * (1.0 - 1e-9) {
        let lag_searched = a.max_lag > 0.0 && hi - lo < 2.0 * startup;
        // Samples of the window past the start-up that are not scored: missing values, not too
        // short a recording (which the message had said of a 6 s file with a gap: helper-78).
        let settled = |t: f64| t - first >= startup && last - t >= startup;
        let missing =
            (0..time.len()).filter(|&i| !scored[i] && time[i] >= w0 && time[i] <= w1 && settled(time[i])).count();
        return Err(input(startup_refusal(a, (first, last), startup, best, lag_searched, fs, missing)));
    }
    // The filter needs every sample. Where one is not scored, the measurement is the prediction
    // plus the error interpolated in time from the scored samples around it: the filter is
    // linear, so it filters the error, and this neither invents an error there (a filled
    // measurement against a prediction) nor pulls its neighbours' error towards zero.
    let mut error: Vec<f64> =
        (0..time.len()).map(|i| if scored[i] { measured[i] - predicted[i] } else { f64::NAN }).collect();
    fill_dropouts(&time, &mut error).map_err(|e| input(e.to_string()))?;
    // (The measurement itself where it is scored: `p + (m - p)` had rounded a measurement far
    // smaller than the prediction to a constant, reported as "a constant measurement".)
    let m_filled: Vec<f64> =
        (0..time.len()).map(|i| if scored[i] { measured[i] } else { predicted[i] + error[i] }).collect();
    let mf = sos.filtfilt(&m_filled).map_err(|e| input(e.to_string()))?;
    let pf = sos.filtfilt(&predicted).map_err(|e| input(e.to_string()))?;
    let pick = |v: &[f64]| -> Vec<f64> { win.iter().map(|&i| v[i]).collect() };
    let metric = |e: gyrodyn_replay::Error| input(e.to_string());
    let (p, mm, p2, m2) = (pick(&predicted), pick(&measured), pick(&pf), pick(&mf));
    Ok(Comparison {
        nrmse_raw: nrmse(&p, &mm).map_err(metric)?,
        nrmse_filtered: nrmse(&p2, &m2).map_err(metric)?,
        max_error: max_abs_error(&p, &mm).map_err(metric)?,
        samples: win.len(),
        left_out: scored.iter().filter(|&&k| !k).count(),
        time,
        measured,
        predicted,
        lag,
        correlation,
        at_edge,
        lag_doubts,
        offset,
        static_span,
    })
}

/// The error for a comparison whose evaluation window has no scored sample outside the
/// comparison filter's start-up (`startup` s, [`gyrodyn_replay::signal::startup_s`]) at the ends
/// of the common span `first..last` (s): what is too short, by how much, and what to do. `best`
/// is how far (s) the window's most central scored sample is from the nearer end, which sets the
/// cutoff that would fit; with `lag_searched`, the files overlap by less than the start-up at
/// both ends, so the lag (found on the same filter) would rest on it too. `fs` is the measured
/// series' sample rate (Hz); `missing` counts the window's samples past the start-up that have
/// no value in one of the files.
fn startup_refusal(
    a: &CompareArgs,
    (first, last): (f64, f64),
    startup: f64,
    best: f64,
    lag_searched: bool,
    fs: f64,
    missing: usize,
) -> String {
    let span = last - first;
    let setting = format!(
        "{} / --filter-hz {} at --filter-order {}{}",
        if a.filter_order > 6 { significant(startup * a.filter_hz, 4) } else { plain(startup * a.filter_hz) },
        plain(a.filter_hz),
        a.filter_order,
        if a.filter_order > 6 { ", longer above order 6" } else { "" }
    );
    let metric = filter_name(a.filter_hz);
    let lag = if lag_searched { ", and so would the lag, searched on the same filter" } else { "" };
    // The cutoff whose start-up (1 / cutoff) leaves the most central scored sample outside it.
    let need = startup * a.filter_hz / best;
    let raise = if need < fs / 2.0 {
        format!(
            "raise --filter-hz above {} (the start-up is 4 / cutoff s at each end up to order 6)",
            ceil_significant(need, 3)
        )
    } else {
        format!(
            "no --filter-hz below the measured series' Nyquist frequency ({} Hz) has a start-up that short",
            significant(fs / 2.0, 4)
        )
    };
    if span < 2.0 * startup {
        format!(
            "the common span, {} s ({}..{} s, measured clock), is shorter than the comparison filter's start-up at both ends, 2 x {} s ({setting}): {metric} would score that start-up alone{lag}, so nothing is scored; record longer (a common span of at least {} s), or {raise}",
            fixed(span, 3),
            fixed(first, 3),
            fixed(last, 3),
            fixed(startup, 3),
            fixed(2.0 * startup, 3)
        )
    } else {
        let window = match &a.window {
            Some(w) => format!("the evaluation window --window {w} holds no scored sample"),
            None => "no scored sample lies".to_string(),
        };
        let settled = format!("{}..{} s", fixed(first + startup, 3), fixed(last - startup, 3));
        let fix = if missing > 0 {
            // Values are there to score, but missing in one file: the gap, not the length.
            format!(
                "the {missing} samples past the start-up ({settled}) have no value in one of the files (empty cells or dropouts): fill them, or compare where both files have values"
            )
        } else if a.window.is_some() {
            format!("give a --window that reaches into {settled}")
        } else {
            // (Without --window, the whole span is the window: only a longer one or a shorter
            // start-up can help.)
            "record longer".to_string()
        };
        format!(
            "{window} outside the comparison filter's start-up at the ends of the common span {}..{} s, its first and last {} s ({setting}): {metric} would score that start-up alone, so nothing is scored; {fix}, or {raise}",
            fixed(first, 3),
            fixed(last, 3),
            fixed(startup, 3),
        )
    }
}

/// `v` (positive) rounded up to `digits` significant digits and printed so: a bound to exceed.
fn ceil_significant(v: f64, digits: i32) -> String {
    let step = 10f64.powi(v.log10().floor() as i32 - digits + 1);
    significant((v / step).ceil() * step, digits)
}

/// Why the files' times may be in different units (`None` when there is no reason to suspect
/// it): their sampling steps differ a hundredfold (times in ms in one of them). The steps, not
/// the spans: a short prediction inside a long log is ordinary.
fn time_unit_doubt(pt: &[f64], mt: &[f64]) -> Option<String> {
    let (sp, sm) = (sample_dt(pt), sample_dt(mt));
    (sp > 100.0 * sm || sm > 100.0 * sp).then(|| {
        format!(
            "the predicted file's samples are {} s apart and the measured's {} s: are one file's times in ms (or another unit)? times are seconds",
            significant(sp, 4),
            significant(sm, 4)
        )
    })
}

/// Why a comparison's numbers may be a unit slip (empty when there is none to suspect): the
/// measured torque follows the prediction closely (correlation above 0.9 over the common
/// samples) at a scale far from one — a factor 3 or more, or a negative one (N mm against N m is
/// 1000, a flipped sign -1): nRMSE and offset then measure the units, not the model.
fn scale_doubts(predicted: &[f64], measured: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    let n = predicted.len() as f64;
    let (mp, mm) = (predicted.iter().sum::<f64>() / n, measured.iter().sum::<f64>() / n);
    let (mut spm, mut spp, mut smm) = (0.0, 0.0, 0.0);
    for (p, m) in predicted.iter().zip(measured) {
        spm += (p - mp) * (m - mm);
        spp += (p - mp) * (p - mp);
        smm += (m - mm) * (m - mm);
    }
    if spp > 0.0 && smm > 0.0 {
        let (slope, r) = (spm / spp, spm / (spp * smm).sqrt());
        if r.abs() > 0.9 && !(1.0 / 3.0..=3.0).contains(&slope) {
            out.push(format!(
                "the measured torque follows the prediction (correlation {r:.4}) at {} times its size: a unit (N mm for N m is 1000, N cm 100), the sign (-1), or the model's scale? --scale multiplies the measured torque",
                significant(slope, 4)
            ));
        }
    }
    out
}

/// `gyrodyn compare`.
pub fn compare(a: &CompareArgs) -> Result<String, Failure> {
    let pt = Table::load(&a.predicted)?;
    let mt = Table::load(&a.measured)?;
    warn_coarse_stamps(&mt);
    let column =
        match &a.column {
            Some(c) => c.clone(),
            None => pt.headers.iter().find(|h| h.starts_with("tau_")).cloned().ok_or_else(|| {
                pt.missing(&["tau_<coordinate>".to_string()], "name the predicted column with --column")
            })?,
        };
    let pj = pt.index(&column).ok_or_else(|| pt.missing(std::slice::from_ref(&column), "choose it with --column"))?;
    let (pv, p_missing) = pt.column(pj)?;
    let mcol = a.measured_column.clone().unwrap_or_else(|| column.clone());
    let mj = mt
        .index(&mcol)
        .ok_or_else(|| mt.missing(std::slice::from_ref(&mcol), "choose the measured column with --measured-column"))?;
    let (mut mv, m_missing) = mt.column(mj)?;
    if pt.time.len() < 4 {
        return Err(Failure::input(format!(
            "{}: error: {} sample(s); a prediction needs at least 4 (it is interpolated by a cubic spline)",
            pt.file,
            pt.time.len()
        )));
    }
    for (table, col, j) in [(&pt, &column, pj), (&mt, &mcol, mj)] {
        if table.is_time_column(j) {
            return Err(Failure::input(format!(
                "{}:1: error: `{col}` is the time column; name a torque column (--column, --measured-column)",
                table.file
            )));
        }
    }
    for (table, col, k) in [(&pt, &column, p_missing), (&mt, &mcol, m_missing)] {
        let (file, n) = (&table.file, table.time.len());
        // As for motion files: beyond half missing, most of what is scored would be interpolation.
        if k as f64 > MAX_MISSING_SHARE * n as f64 {
            return Err(Failure::input(format!(
                "{file}: error: {k} of the {n} values of `{col}` are missing (empty, `nan`, or beyond ±1e20: a tracker's dropout mark), more than {:.0} %: too few to compare",
                100.0 * MAX_MISSING_SHARE
            )));
        }
        if k > 0 {
            eprintln!(
                "note: {file}: {k} missing value(s) of `{col}` are left out of the offset and the metrics (filled by linear interpolation for the lag search only)"
            );
        }
    }
    if !a.scale.is_finite() || a.scale == 0.0 {
        return Err(Failure::input(format!("error: --scale must be a non-zero number, got {}", a.scale)));
    }
    mv.iter_mut().for_each(|v| *v *= a.scale);
    // A factor that takes measured values beyond ±1e20 would make them read as dropouts.
    let largest = mv.iter().filter(|v| !v.is_nan()).fold(0.0f64, |m, v| m.max(v.abs()));
    if largest > gyrodyn_replay::series::DROPOUT_THRESHOLD {
        return Err(Failure::input(format!(
            "error: --scale {:e}: it takes the measured `{mcol}` of {} to {largest:e}, beyond ±{:e} (a tracker's dropout mark): check the factor",
            a.scale,
            mt.file,
            gyrodyn_replay::series::DROPOUT_THRESHOLD
        )));
    }
    let label = format!("{} and {}, column `{column}`", pt.file, mt.file);
    // Before the comparison, which such files can make fail (a filter beyond their sampling).
    if let Some(w) = time_unit_doubt(&pt.time, &mt.time) {
        eprintln!("warning: {} and {}: {w}", pt.file, mt.file);
    }
    let c = compare_series(&pt.time, &pv, &pt.present(pj)?, &mt.time, &mv, &mt.present(mj)?, a, &label)?;
    if c.left_out > 0 {
        eprintln!(
            "note: {} of the {} common samples are left out of the offset and the metrics: a value is missing in one of the files, or the prediction has a gap of more than {MAX_GAP_STEPS} steps there",
            c.left_out,
            c.time.len()
        );
    }
    if c.at_edge {
        eprintln!("{}", lag_edge_warning(&format!("{} and {}", pt.file, mt.file), a.max_lag));
    }
    for d in &c.lag_doubts {
        eprintln!("warning: {} and {}: {d}", pt.file, mt.file);
    }
    for w in scale_doubts(&c.predicted, &c.measured) {
        eprintln!("warning: {} and {}: {w}", pt.file, mt.file);
    }
    let (first, last) = (c.time[0], c.time[c.time.len() - 1]);
    if let Some((s0, s1)) = c.static_span.filter(|(s0, s1)| *s0 <= first && *s1 >= last) {
        eprintln!(
            "warning: {} and {}: the static window {}..{} s holds the whole common span: the offset takes out the mean difference, and the metrics score only what varies about it",
            pt.file,
            mt.file,
            plain(s0),
            plain(s1)
        );
    }
    if let Some(path) = &a.plot {
        let err: Vec<f64> = c.predicted.iter().zip(&c.measured).map(|(p, m)| p - m).collect();
        let title = format!(
            "{column}: nRMSE {:.2} % raw, {:.2} % at {} Hz; lag {:+.3} s",
            c.nrmse_raw * 100.0,
            c.nrmse_filtered * 100.0,
            a.filter_hz,
            c.lag
        );
        // With --window the plot shows what the metrics score: the ends left out (a smoother's
        // start-up) would otherwise set the error panel's scale.
        let (w0, w1) = match &a.window {
            Some(w) => parse_span(w, "--window")?,
            None => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let keep: Vec<usize> = (0..c.time.len()).filter(|&i| c.time[i] >= w0 && c.time[i] <= w1).collect();
        let pick = |v: &[f64]| -> Vec<f64> { keep.iter().map(|&i| v[i]).collect() };
        let (time, measured, predicted, err) = (pick(&c.time), pick(&c.measured), pick(&c.predicted), pick(&err));
        let mut plot = TorquePlot::torque(&title, &time, &measured, &predicted, &err);
        if let Some((s0, s1)) = c.static_span {
            plot.spans.push((s0, s1, "static"));
        }
        plot.write(path).map_err(|e| Failure { code: 1, message: format!("error: cannot write the plot: {e}") })?;
    }
    let mut s = format!("column,nrmse_raw,{},max_error,lag_s,correlation,offset,samples\n", filter_name(a.filter_hz));
    // No lag search (--max-lag 0): no correlation, an empty cell rather than NaN.
    let corr = if c.correlation.is_finite() { format!("{:.4}", c.correlation) } else { String::new() };
    // Torques to 6 significant digits (a small column's 0.0000123 N m had printed as 0.000000);
    // a lag that rounds to zero without its sign.
    let lag = if (c.lag * 1e4).round() == 0.0 { 0.0 } else { c.lag };
    let _ = writeln!(
        s,
        "{column},{},{},{},{},{corr},{},{}",
        fixed(c.nrmse_raw, 6),
        fixed(c.nrmse_filtered, 6),
        significant(c.max_error, 6),
        fixed(lag, 4),
        significant(c.offset, 6),
        c.samples
    );
    Ok(s)
}

/// Refuses a lag window shorter than one sample step `dt` (s) of `what`: it would search nothing
/// while reading as a search.
pub(crate) fn check_max_lag(max_lag: f64, dt: f64, what: &str) -> Result<(), Failure> {
    // The step is estimated from differences of clock times: allow for its rounding.
    if max_lag > 0.0 && max_lag * (1.0 + gyrodyn_replay::align::STEP_TOLERANCE) < dt {
        return Err(Failure::input(format!(
            "error: {what}: --max-lag {} s is shorter than one sample step ({} s), so no lag would be searched: give 0 to trust the clocks, or at least {}",
            plain(max_lag),
            fixed(dt, 6),
            fixed(dt, 6)
        )));
    }
    Ok(())
}

/// The warning for a lag found on the edge of the `+-max_lag` s search window: the true lag may
/// lie outside it, and then the numbers compare unrelated samples.
pub(crate) fn lag_edge_warning(what: &str, max_lag: f64) -> String {
    format!(
        "warning: {what}: the lag sits on the edge of the +-{} s search window, so the clocks may disagree by more and the numbers compare unrelated samples: check the times, or widen the window with --max-lag",
        plain(max_lag)
    )
}

/// A lag search's error, with the flag that sets its window where the window is the problem
/// (the library's words are the window's; `rig` sets it in the params file instead).
pub(crate) fn with_lag_flag(e: gyrodyn_replay::Error) -> String {
    match e {
        gyrodyn_replay::Error::NotEnoughData(_) => format!("{e} (the window is --max-lag; --max-lag 0 for none)"),
        other => other.to_string(),
    }
}
