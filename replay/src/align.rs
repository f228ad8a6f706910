//! Aligning two recordings: time lag by bounded cross-correlation with sub-sample refinement, and
//! constant offsets from a static window.

use crate::error::{Error, Result, check_len, invalid};

/// A lag estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lag {
    /// The lag in seconds: `a(t) ~ b(t - seconds)`; positive when `a` lags behind `b`.
    pub seconds: f64,
    /// Normalised correlation coefficient at the best integer lag (-1..1): the largest in the
    /// window.
    pub correlation: f64,
    /// True when the maximum sits on the edge of the search window (the true lag may be outside).
    pub at_window_edge: bool,
    /// How much of `a` every lag was scored over (s): its length less the window at each end.
    pub scored_s: f64,
}

impl Lag {
    /// No lag search (the clocks agree): zero lag, nothing to warn about.
    pub const NONE: Lag = Lag { seconds: 0.0, correlation: 0.0, at_window_edge: false, scored_s: 0.0 };

    /// Why the lag found may be wrong, for a search within `±max_lag_s` (empty when there is no
    /// reason to doubt it): the window is wider than the part of the recording it leaves to
    /// score, or the correlation is poor at the lag found.
    pub fn doubts(&self, max_lag_s: f64) -> Vec<String> {
        let mut out = Vec::new();
        if self.scored_s < 2.0 * max_lag_s {
            out.push(format!(
                "the lag search scores only the central {:.3} s of the recording (the ±{} s window comes off each end), less than the window's width: it can lock onto a wrong peak; use a smaller --max-lag",
                self.scored_s,
                crate::signal::short_number(max_lag_s)
            ));
        }
        if self.correlation < 0.95 {
            out.push(format!(
                "prediction and measurement correlate poorly at the lag found (correlation {:.4}): the true lag may be outside ±{} s (--max-lag), or the model misses part of the torque",
                self.correlation,
                crate::signal::short_number(max_lag_s)
            ));
        }
        out
    }
}

/// The relative rounding allowed when a lag window is counted in sample steps: a window of
/// `k * (1 - STEP_TOLERANCE)` steps still searches `k` steps either way.
pub const STEP_TOLERANCE: f64 = 1e-6;

/// Estimates the lag between `a` and `b`, two signals on the same uniform grid (`fs` Hz), by
/// maximising their normalised cross-correlation over lags within `±max_lag_s` seconds, then
/// refining the peak by a parabola through the best lag and its two neighbours.
///
/// Both signals have their means removed first. Every lag is scored over the same samples of
/// `a`, the central part `a[K..n-K]` (`K` = the window in samples), against `b` shifted by the
/// lag, and the score is normalised by the energy of that part of the shifted `b`:
/// `sum a[i] b[i-k] / sqrt(sum a[i]^2 sum b[i-k]^2)`, the cosine between `a`'s fixed part and
/// the shifted `b`. It is the lag at which `b`, scaled by its best factor, fits `a` with the
/// least squared error, so it does not depend on the signals' scales, and a signal compared with
/// itself scores exactly 1 at lag 0, and is found there exactly (a perfect match is not refined
/// off its step). (The raw covariance, the previous estimate, has no such
/// peak: the energy of the shifted `b` in the window changes with the lag and moved the peak by
/// up to a percent of the lag; normalising by the varying overlap's length instead, as the usual
/// biased or unbiased estimates do, adds a trend in the lag that shifts the peak of slow, broad
/// correlations by tens of milliseconds.) The result satisfies `a(t) ~ b(t - lag)`.
///
/// Signals without variation (constant, or no valid pair) have nothing to align: every lag
/// scores 0, and the result is a correlation of 0 (at the window's edge unless the window is
/// empty, `max_lag_s` 0), which [`Lag::doubts`] reports; check it before using the lag.
pub fn estimate_lag(a: &[f64], b: &[f64], fs: f64, max_lag_s: f64) -> Result<Lag> {
    estimate_lag_where(a, b, None, fs, max_lag_s)
}

/// [`estimate_lag`] over the samples that exist: with `valid = Some((va, vb))`, a pair `a[i]`,
/// `b[i - k]` is scored only where `va[i]` and `vb[i - k]` are both true, and each lag's
/// normalisation is over the same pairs (so a gap filled for the filters, a straight line, does
/// not pull the peak: it had moved a lag by 1 ms on a 4 s gap). The means are removed over the
/// valid samples of each signal.
pub fn estimate_lag_where(
    a: &[f64],
    b: &[f64],
    valid: Option<(&[bool], &[bool])>,
    fs: f64,
    max_lag_s: f64,
) -> Result<Lag> {
    check_len("estimate_lag", a.len(), b.len())?;
    if let Some((va, vb)) = valid {
        check_len("estimate_lag validity", a.len(), va.len())?;
        check_len("estimate_lag validity", b.len(), vb.len())?;
    }
    if !(fs.is_finite() && fs > 0.0) {
        return invalid(format!("sample rate must be positive, got {fs}"));
    }
    if !(max_lag_s.is_finite() && max_lag_s >= 0.0) {
        return invalid(format!("lag window must be non-negative, got {max_lag_s}"));
    }
    let n = a.len();
    // A window of a whole number of steps is that many steps, though `fs` (one over a measured
    // step) rounds the product just below it.
    // (Compared as floats: a window of 1e300 s had overflowed `2 * kmax + 3`: helper-65.)
    let steps = (max_lag_s * fs * (1.0 + STEP_TOLERANCE)).floor();
    if n < 3 || 2.0 * steps + 3.0 > n as f64 {
        // (As typed below 1e15; beyond, 4 digits in exponent form, not hundreds of digits.)
        let (count, secs) = (
            |x: f64| if x < 1e15 { format!("{x:.0}") } else { format!("{x:.3e}") },
            |x: f64| if x < 1e15 { format!("{x}") } else { format!("{x:.3e}") },
        );
        let advice = "use a smaller lag window, or none if the clocks agree";
        // (A window of more samples than a double counts had read '±inf samples': helper-67.)
        if !steps.is_finite() {
            return Err(Error::NotEnoughData(format!(
                "{n} samples are too few for a lag search within ±{} s, more samples each way than a double counts: {advice}",
                secs(max_lag_s)
            )));
        }
        return Err(Error::NotEnoughData(format!(
            "{n} samples are too few for a lag search within ±{} samples (±{} s), which needs {}: {advice}",
            count(steps),
            secs(max_lag_s),
            count(2.0 * steps + 3.0)
        )));
    }
    let kmax = steps as usize;
    if a.iter().chain(b).any(|v| !v.is_finite()) {
        return invalid("estimate_lag input has a non-finite value");
    }
    let all = vec![true; n];
    let (va, vb) = valid.unwrap_or((&all, &all));
    // Each signal scaled by a power of two first (exact, and the correlation is scale-free), so
    // that neither its mean nor its energies can overflow for finite samples; then centred on
    // the mean of its valid samples. Invalid samples are zero: they add nothing to a sum, and
    // the pair's other half is left out of the energies below.
    let centred = |x: &[f64], v: &[bool]| -> Vec<f64> {
        let f = crate::metrics::scale_of(x.iter().zip(v).filter(|(_, v)| **v).map(|(x, _)| x));
        let (s, c) = x.iter().zip(v).filter(|(_, v)| **v).fold((0.0, 0usize), |(s, c), (x, _)| (s + x * f, c + 1));
        let m = if c > 0 { s / c as f64 } else { 0.0 };
        x.iter().zip(v).map(|(x, v)| if *v { x * f - m } else { 0.0 }).collect()
    };
    let (a, b) = (centred(a, va), centred(b, vb));
    let k = kmax as isize;
    let (start, end) = (kmax, n - kmax);
    // r(k) = sum over i in K..n-K of a[i] b[i - k], over the root of both parts' energies, over
    // the pairs where both exist.
    let score = |lag: isize| -> f64 {
        let (mut s, mut ea, mut eb) = (0.0, 0.0, 0.0);
        for i in start..end {
            let j = (i as isize - lag) as usize;
            if va[i] && vb[j] {
                let (ai, bj) = (a[i], b[j]);
                s += ai * bj;
                ea += ai * ai;
                eb += bj * bj;
            }
        }
        let norm = (ea * eb).sqrt();
        if norm > 0.0 { (s / norm).clamp(-1.0, 1.0) } else { 0.0 }
    };
    let values: Vec<f64> = (-k..=k).map(score).collect();
    let (best, &cbest) = values
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(y.1))
        .ok_or_else(|| Error::NotEnoughData("empty lag window".into()))?;
    let mut delta = 0.0;
    let at_edge = best == 0 || best + 1 == values.len();
    // A perfect match at a whole step is that step: the parabola through the peak refines an
    // imperfect one, and its neighbours, summed over ranges one sample apart, are not quite
    // symmetric even for a signal against itself (the lag had come out 1e-7 s: helper-68).
    if !at_edge && cbest < 1.0 {
        let (y0, y1, y2) = (values[best - 1], values[best], values[best + 1]);
        let den = y0 - 2.0 * y1 + y2;
        if den < 0.0 {
            delta = (0.5 * (y0 - y2) / den).clamp(-0.5, 0.5);
        }
    }
    Ok(Lag {
        seconds: (best as f64 - k as f64 + delta) / fs,
        correlation: cbest,
        at_window_edge: at_edge && kmax > 0,
        scored_s: (end - start) as f64 / fs,
    })
}

/// Mean, standard deviation and count of a signal over a time window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    /// Mean value in the window.
    pub mean: f64,
    /// Sample standard deviation in the window (0 for one sample).
    pub std: f64,
    /// Number of samples in the window.
    pub count: usize,
}

/// The constant offset of `v(t)` over the static window `start <= t < end` (seconds): its mean,
/// with the spread and sample count so a caller can judge whether the window was really static.
pub fn static_offset(t: &[f64], v: &[f64], start: f64, end: f64) -> Result<Offset> {
    check_len("static_offset", t.len(), v.len())?;
    let sel: Vec<f64> = t.iter().zip(v).filter(|(ti, _)| **ti >= start && **ti < end).map(|(_, x)| *x).collect();
    offset_of(&sel).ok_or_else(|| Error::NotEnoughData(format!("no samples in the static window [{start}, {end}) s")))
}

/// Mean / standard deviation / count of a set of samples (`None` when empty).
pub fn offset_of(values: &[f64]) -> Option<Offset> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    // Summed scaled by a power of two (exact: the same result for any values whose sums do not
    // overflow, and a finite one for those whose sums would).
    let f = crate::metrics::scale_of(values);
    let mean = values.iter().map(|x| x * f).sum::<f64>() / n;
    let std = if values.len() > 1 {
        (values.iter().map(|x| (x * f - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / f
    } else {
        0.0
    };
    Some(Offset { mean: mean / f, std, count: values.len() })
}
