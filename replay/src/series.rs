//! Time series: `hh:mm:ss.fff` time stamps, units, dropout detection and repair, interpolation
//! (linear and not-a-knot cubic spline) and uniform resampling.

use crate::error::{Error, Result, check_len, invalid};

/// Parses a time stamp `hh:mm:ss.fff` (also `mm:ss.fff` or plain seconds `ss.fff`; any number of
/// fraction digits) into seconds. Returns `None` for anything else (empty fields, letters,
/// negative or out-of-range minutes/seconds).
pub fn parse_hms(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        return None;
    }
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() > 3 {
        return None;
    }
    let mut total = 0.0;
    let last = parts.len() - 1;
    for (i, p) in parts.iter().enumerate() {
        if p.is_empty() || !p.chars().all(|c| c.is_ascii_digit() || (i == last && c == '.')) {
            return None;
        }
        let v: f64 = p.parse().ok()?;
        if i > 0 && v >= 60.0 {
            return None;
        }
        total = total * 60.0 + v;
    }
    Some(total)
}

/// Why the number `value`, parsed from a CSV cell written `text`, cannot stand for what the
/// text says, if it cannot; `None` otherwise. Two cases, both of a decimal literal (a text with
/// a digit; `inf` and `nan` are the caller's to judge, as a missing value or not):
///
/// - A literal that is not zero as written (a non-zero digit before its exponent) but parses to
///   0.0, because it is below the smallest 64-bit float, 4.9e-324 (`1e-400`, `-3e-330`): read
///   as 0 it would be a different number, so it is an error, which asks about the column's
///   units. A zero written in any form (`0`, `-0.0`, `0e-400`) is zero.
/// - A literal beyond the largest 64-bit float, 1.8e308 (`1e400`), which parses to infinity.
///
/// Subnormal numbers (from 4.9e-324 up to the smallest normal float, 2.2e-308: `1e-310`,
/// `-1e-320`) are accepted as they parse, silently: they are not zero, every double a program
/// writes reads back as itself, and at such magnitudes the digits they lose do not matter to any
/// measured signal. (A spec's numbers are exact and refuse them; data are not.)
pub fn out_of_range(text: &str, value: f64) -> Option<String> {
    let text = text.trim();
    if !text.chars().any(|c| c.is_ascii_digit()) {
        return None;
    }
    if value.is_infinite() {
        return Some(format!(
            "`{text}` is beyond the largest 64-bit float (1.8e308): check the column's units and the exponent"
        ));
    }
    if underflows_to_zero(text, value) {
        return Some(format!(
            "`{text}` is not zero but is below the smallest 64-bit float (4.9e-324; normal floats start at 2.2e-308), so it would be read as 0: check the column's units and the exponent, or write 0 if the value is negligible"
        ));
    }
    None
}

/// Whether the decimal literal `text` was parsed as `value` = 0 only because it is below the
/// smallest 64-bit float (`1e-400`): it has a non-zero digit before its exponent. See
/// [`out_of_range`].
pub fn underflows_to_zero(text: &str, value: f64) -> bool {
    value == 0.0 && text.trim().split(['e', 'E']).next().is_some_and(|m| m.chars().any(|c| ('1'..='9').contains(&c)))
}

/// The hint for a clock time that goes back by more than 12 h from `previous` to `t` (s): the
/// clock passed midnight, which `hh:mm:ss.fff` times cannot say. Empty otherwise.
pub fn midnight_hint(previous: f64, t: f64) -> &'static str {
    if previous - t > 12.0 * 3600.0 {
        " (the clock passed midnight? give such a recording's times in seconds, or as hours past 24)"
    } else {
        ""
    }
}

/// Physical unit of a series, with conversion to SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// No unit.
    Dimensionless,
    /// Seconds.
    Second,
    /// Degrees (converted to radians).
    Degree,
    /// Radians (SI).
    Radian,
    /// Millimetres (converted to metres).
    Millimetre,
    /// Metres (SI).
    Metre,
    /// Newtons (SI).
    Newton,
    /// Newton metres (SI).
    NewtonMetre,
}

impl Unit {
    /// The SI unit this unit converts to.
    pub fn si(self) -> Unit {
        match self {
            Unit::Degree => Unit::Radian,
            Unit::Millimetre => Unit::Metre,
            u => u,
        }
    }

    /// The factor that converts a value in this unit to [`Unit::si`].
    pub fn si_factor(self) -> f64 {
        match self {
            Unit::Degree => std::f64::consts::PI / 180.0,
            Unit::Millimetre => 1e-3,
            _ => 1.0,
        }
    }

    /// A short symbol (`"deg"`, `"mm"`, `"N m"`, ...).
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Dimensionless => "1",
            Unit::Second => "s",
            Unit::Degree => "deg",
            Unit::Radian => "rad",
            Unit::Millimetre => "mm",
            Unit::Metre => "m",
            Unit::Newton => "N",
            Unit::NewtonMetre => "N m",
        }
    }
}

/// Threshold above which a magnitude is a dropped sample (the published Aurora files write
/// -3.697e28; the data's README says about -3.7e20).
pub const DROPOUT_THRESHOLD: f64 = 1e20;

/// A uniform resampling grid may hold at most this many times the input's samples (plus
/// [`MAX_GRID_SLACK`]): more means one gap far longer than the sampling interval, which a uniform grid
/// would fill with interpolated points.
pub const MAX_GRID_FACTOR: usize = 100;
/// See [`MAX_GRID_FACTOR`].
pub const MAX_GRID_SLACK: usize = 10_000;

/// True when a uniform grid of `steps` steps (span / step) is acceptable for `samples` input
/// samples ([`MAX_GRID_FACTOR`]).
pub fn grid_fits(steps: f64, samples: usize) -> bool {
    steps.is_finite() && steps < (MAX_GRID_FACTOR * samples + MAX_GRID_SLACK) as f64
}

/// The sampling interval of increasing time stamps, robust to missing rows, to jitter and to
/// stamps rounded coarser than the interval: each step counts as `max(1, floor(step / dt + 1/4))`
/// intervals (a step of 1.75 intervals or more holds missing rows) and `dt` is the total time over
/// the total count, iterated from the median step. A recorder at 62.5 Hz whose stamps were written
/// to 10 ms, i.e. in steps of 10 and 20 ms (median 20 ms: 50 Hz), gives 16 ms; a missing row (one
/// 32 ms step) counts as two intervals; jitter of up to +-35 % of the interval on each stamp
/// counts as none where no row is missing.
///
/// Limits (where missing rows and rounding look alike): stamps written to a resolution `q` of
/// more than 2/3 of the interval (80 Hz to 10 ms: steps of 10 and 20 ms, all multiples of the
/// median) read as a faster recorder with rows missing, here 100 Hz; stamps jittered by more than
/// +-35 %, or jittered and missing rows, drift by a few per cent; a file recorded at two rates
/// gets one interval between them. [`coarse_stamps`] warns where the first may apply. `None` for
/// fewer than two stamps or a non-positive step.
pub fn sample_interval(t: &[f64]) -> Option<f64> {
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() || steps.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return None;
    }
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let mut dt = sorted[sorted.len() / 2];
    let total: f64 = steps.iter().sum();
    // Each pass can only re-count the steps near a threshold; a few passes settle.
    for _ in 0..20 {
        let count: f64 = steps.iter().map(|d| (d / dt + 0.25).floor().max(1.0)).sum();
        let next = total / count;
        if next == dt {
            break;
        }
        dt = next;
    }
    Some(dt)
}

/// The resolution the stamps are written to: the coarsest power of ten (1 s down to 1 ns) that
/// every stamp is a multiple of (to 1e-9 of its magnitude).
pub fn stamp_resolution(t: &[f64]) -> f64 {
    (0..=9)
        .map(|k| 10f64.powi(-k))
        .find(|&q| t.iter().all(|&x| ((x / q).round() * q - x).abs() <= 1e-9 * x.abs().max(1.0)))
        .unwrap_or(0.0)
}

/// A warning's text when the interval `dt` found for stamps `t` may be [`sample_interval`]'s first
/// limit: stamps written to more than half the interval, and more than 5 % of the steps counted
/// as several intervals. Then those rows are missing, or the stamps were rounded from a slower
/// recorder (80 Hz written to 10 ms reads as 100 Hz with a fifth of the rows missing); the two
/// look alike. Stamps exactly on their resolution (100 Hz written to 10 ms) or rounded from a rate
/// the rule does read (62.5 Hz to 10 ms) are not warned about.
pub fn coarse_stamps(t: &[f64], dt: f64) -> Option<String> {
    let q = stamp_resolution(t);
    let steps = t.len().saturating_sub(1);
    if q <= 0.5 * dt || steps == 0 {
        return None;
    }
    let multi = t.windows(2).filter(|w| ((w[1] - w[0]) / dt + 0.25).floor() >= 2.0).count();
    let share = multi as f64 / steps as f64;
    (share > 0.05).then(|| {
        format!(
            "the time stamps are written to {q} s and {:.0} % of their steps span several sampling intervals of {dt:.6} s: either that many rows are missing, or the stamps are rounded from a slower recorder (80 Hz written to 0.01 s reads as 100 Hz with a fifth of its rows missing), so the rate ({:.4} Hz) may be wrong; write the stamps with more decimals",
            100.0 * share,
            1.0 / dt
        )
    })
}

/// True for a dropped sample: non-finite or `|v| > 1e20`.
pub fn is_dropout(v: f64) -> bool {
    !v.is_finite() || v.abs() > DROPOUT_THRESHOLD
}

/// Interpolation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Piecewise linear; held constant outside the data.
    Linear,
    /// Not-a-knot cubic spline (scipy's `CubicSpline` default); extrapolated with the end cubic
    /// outside the data. Falls back to linear for fewer than 4 points.
    Cubic,
}

/// A sampled signal: strictly increasing times (s) and values in `unit`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Sample times in seconds, strictly increasing.
    pub time: Vec<f64>,
    /// Values (may contain dropouts until [`TimeSeries::fill_dropouts`] is called).
    pub value: Vec<f64>,
    /// Unit of `value`.
    pub unit: Unit,
}

impl TimeSeries {
    /// Builds a series, checking equal lengths and strictly increasing finite times.
    pub fn new(time: Vec<f64>, value: Vec<f64>, unit: Unit) -> Result<Self> {
        check_len("time series", time.len(), value.len())?;
        check_times(&time)?;
        Ok(TimeSeries { time, value, unit })
    }

    /// A series sampled at `t0 + i / fs`.
    pub fn uniform(t0: f64, fs: f64, value: Vec<f64>, unit: Unit) -> Result<Self> {
        if !(fs.is_finite() && fs > 0.0) {
            return invalid(format!("sample rate must be positive, got {fs}"));
        }
        let time = (0..value.len()).map(|i| t0 + i as f64 / fs).collect();
        TimeSeries::new(time, value, unit)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Number of dropped samples (see [`is_dropout`]).
    pub fn dropout_count(&self) -> usize {
        self.value.iter().filter(|v| is_dropout(**v)).count()
    }

    /// Replaces dropped samples by linear interpolation in time between the nearest valid
    /// neighbours (a leading or trailing run takes the nearest valid value) and returns how many
    /// were replaced. Errors if no sample is valid.
    pub fn fill_dropouts(&mut self) -> Result<usize> {
        fill_dropouts(&self.time, &mut self.value)
    }

    /// The same series converted to SI units (degrees to radians, millimetres to metres).
    pub fn to_si(&self) -> TimeSeries {
        let f = self.unit.si_factor();
        TimeSeries {
            time: self.time.clone(),
            value: self.value.iter().map(|v| if is_dropout(*v) { *v } else { v * f }).collect(),
            unit: self.unit.si(),
        }
    }

    /// Values at arbitrary times.
    pub fn sample(&self, at: &[f64], interp: Interp) -> Result<Vec<f64>> {
        if self.is_empty() {
            return Err(Error::NotEnoughData("cannot sample an empty series".into()));
        }
        if self.value.iter().any(|v| is_dropout(*v)) {
            return invalid("series still contains dropouts; call fill_dropouts first");
        }
        match interp {
            Interp::Linear => Ok(at.iter().map(|&t| linear_at(&self.time, &self.value, t)).collect()),
            Interp::Cubic => {
                if self.len() < 4 {
                    return Ok(at.iter().map(|&t| linear_at(&self.time, &self.value, t)).collect());
                }
                let s = CubicSpline::new(&self.time, &self.value)?;
                Ok(at.iter().map(|&t| s.eval(t)).collect())
            }
        }
    }

    /// Resamples onto `t0 + i / fs` for `i` in `0..n`.
    pub fn resample_uniform(&self, t0: f64, fs: f64, n: usize, interp: Interp) -> Result<TimeSeries> {
        if !(fs.is_finite() && fs > 0.0) {
            return invalid(format!("sample rate must be positive, got {fs}"));
        }
        let time: Vec<f64> = (0..n).map(|i| t0 + i as f64 / fs).collect();
        let value = self.sample(&time, interp)?;
        Ok(TimeSeries { time, value, unit: self.unit })
    }

    /// The median sample interval (robust to a few irregular stamps).
    pub fn median_dt(&self) -> Option<f64> {
        if self.len() < 2 {
            return None;
        }
        let mut d: Vec<f64> = self.time.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        Some(d[d.len() / 2])
    }
}

fn check_times(t: &[f64]) -> Result<()> {
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return invalid(format!("time {i} is not finite"));
    }
    if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
        return invalid(format!("times must increase strictly: t[{}] = {} >= t[{}] = {}", i, t[i], i + 1, t[i + 1]));
    }
    Ok(())
}

/// Replaces dropouts in `v` (sampled at `t`) by linear interpolation; returns the count.
/// Leading and trailing runs take the nearest valid value. Errors if nothing is valid.
pub fn fill_dropouts(t: &[f64], v: &mut [f64]) -> Result<usize> {
    check_len("fill_dropouts", t.len(), v.len())?;
    let valid: Vec<usize> = (0..v.len()).filter(|&i| !is_dropout(v[i])).collect();
    let count = v.len() - valid.len();
    if count == 0 {
        return Ok(0);
    }
    if valid.is_empty() {
        return Err(Error::NotEnoughData("every sample is a dropout".into()));
    }
    let mut next = 0usize; // index into `valid` of the first valid sample at or after i
    for i in 0..v.len() {
        while next < valid.len() && valid[next] < i {
            next += 1;
        }
        if next < valid.len() && valid[next] == i {
            continue;
        }
        let after = valid.get(next).copied();
        let before = if next > 0 { Some(valid[next - 1]) } else { None };
        v[i] = match (before, after) {
            (Some(a), Some(b)) => {
                let w = (t[i] - t[a]) / (t[b] - t[a]);
                v[a] + w * (v[b] - v[a])
            }
            (Some(a), None) => v[a],
            (None, Some(b)) => v[b],
            (None, None) => unreachable!("at least one valid sample exists"),
        };
    }
    Ok(count)
}

/// Linear interpolation of `(t, v)` at `x` (held constant outside; `t` ascending). NaN at a NaN
/// `x` or for no samples; of a `t` and `v` of different lengths, only the pairs both have count.
/// Times that are not ascending (or NaN) give one of the samples' interpolations, meaningless,
/// but never a panic.
pub fn linear_at(t: &[f64], v: &[f64], x: f64) -> f64 {
    let n = t.len().min(v.len());
    let (t, v) = (&t[..n], &v[..n]);
    if n == 0 || x.is_nan() {
        // (A NaN time had reached `partition_point`'s 0 and panicked at `j - 1`: helper-65.)
        return f64::NAN;
    }
    if x <= t[0] || n == 1 {
        return v[0];
    }
    if x >= t[n - 1] {
        return v[n - 1];
    }
    // t[j-1] <= x < t[j] for ascending times. (Kept within the samples: a NaN or unsorted time
    // had put `j` at 0, and `j - 1` had panicked: helper-67.)
    let j = t.partition_point(|&ti| ti <= x).clamp(1, n - 1);
    let (a, b) = (j - 1, j);
    v[a] + (x - t[a]) / (t[b] - t[a]) * (v[b] - v[a])
}

/// A not-a-knot cubic spline through `(t_i, y_i)` (the default of scipy's `CubicSpline`): the
/// third derivative is continuous at the second and the second-to-last knots, so any cubic is
/// reproduced exactly.
#[derive(Debug, Clone)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Fits the spline. Needs at least 4 strictly increasing knots.
    pub fn new(t: &[f64], y: &[f64]) -> Result<Self> {
        check_len("cubic spline", t.len(), y.len())?;
        let n = t.len();
        if n < 4 {
            return Err(Error::NotEnoughData(format!("cubic spline needs at least 4 points, got {n}")));
        }
        check_times(t)?;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return invalid(format!("spline value {i} is not finite"));
        }
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let r: Vec<f64> = (1..n - 1).map(|i| 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])).collect();
        // Tridiagonal system for M_1..M_{n-2} after eliminating M_0 and M_{n-1} with the
        // not-a-knot conditions (M1 - M0)/h0 = (M2 - M1)/h1 and the mirror at the end.
        let k = n - 2;
        let mut lo = vec![0.0; k];
        let mut di = vec![0.0; k];
        let mut up = vec![0.0; k];
        for j in 0..k {
            let i = j + 1;
            lo[j] = h[i - 1];
            di[j] = 2.0 * (h[i - 1] + h[i]);
            up[j] = h[i];
        }
        // First row: M0 = M1 (1 + h0/h1) - M2 h0/h1.
        let (h0, h1) = (h[0], h[1]);
        di[0] += h0 * (1.0 + h0 / h1);
        if k > 1 {
            up[0] -= h0 * h0 / h1;
        }
        // Last row: M_{n-1} = M_{n-2} (1 + h_{n-2}/h_{n-3}) - M_{n-3} h_{n-2}/h_{n-3}.
        let (ha, hb) = (h[n - 2], h[n - 3]);
        di[k - 1] += ha * (1.0 + ha / hb);
        if k > 1 {
            lo[k - 1] -= ha * ha / hb;
        }
        let inner = solve_tridiagonal(&lo, &di, &up, &r)?;
        let mut m = vec![0.0; n];
        m[1..n - 1].copy_from_slice(&inner);
        m[0] = m[1] * (1.0 + h0 / h1) - m[2] * h0 / h1;
        m[n - 1] = m[n - 2] * (1.0 + ha / hb) - m[n - 3] * ha / hb;
        Ok(CubicSpline { t: t.to_vec(), y: y.to_vec(), m })
    }

    fn segment(&self, x: f64) -> usize {
        let n = self.t.len();
        let j = self.t.partition_point(|&ti| ti <= x);
        j.clamp(1, n - 1) - 1
    }

    /// Value at `x` (the end cubics extrapolate).
    pub fn eval(&self, x: f64) -> f64 {
        let i = self.segment(x);
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - x) / h;
        let b = (x - self.t[i]) / h;
        a * self.y[i]
            + b * self.y[i + 1]
            + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * h * h / 6.0
    }

    /// First derivative at `x`.
    pub fn eval_derivative(&self, x: f64) -> f64 {
        let i = self.segment(x);
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - x) / h;
        let b = (x - self.t[i]) / h;
        (self.y[i + 1] - self.y[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * self.m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * self.m[i + 1]
    }
}

/// Thomas algorithm for a tridiagonal system (`lo[0]` and `up[n-1]` are ignored).
fn solve_tridiagonal(lo: &[f64], di: &[f64], up: &[f64], r: &[f64]) -> Result<Vec<f64>> {
    let n = di.len();
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut beta = di[0];
    if beta.abs() < 1e-300 {
        return Err(Error::Singular("tridiagonal pivot is zero".into()));
    }
    c[0] = if n > 1 { up[0] / beta } else { 0.0 };
    d[0] = r[0] / beta;
    for i in 1..n {
        beta = di[i] - lo[i] * c[i - 1];
        if beta.abs() < 1e-300 {
            return Err(Error::Singular("tridiagonal pivot is zero".into()));
        }
        c[i] = if i + 1 < n { up[i] / beta } else { 0.0 };
        d[i] = (r[i] - lo[i] * d[i - 1]) / beta;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = d[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = d[i] - c[i] * x[i + 1];
    }
    Ok(x)
}
