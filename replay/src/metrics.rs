//! Agreement metrics between a prediction and a measurement.

use crate::error::{Error, Result, check_len};

fn check(pred: &[f64], meas: &[f64]) -> Result<()> {
    check_len("metric inputs", meas.len(), pred.len())?;
    if meas.is_empty() {
        return Err(Error::NotEnoughData("metric of empty signals".into()));
    }
    Ok(())
}

/// Root-mean-square error `sqrt(mean((pred - meas)^2))`. The signals are scaled by a power of two
/// before the difference (which changes no rounding), so that the result is finite for any finite
/// signals whose RMSE is: the squares of errors above 1e154 would overflow, and a difference of
/// values of opposite sign near the largest double.
pub fn rmse(pred: &[f64], meas: &[f64]) -> Result<f64> {
    check(pred, meas)?;
    let f = scale_of(pred.iter().chain(meas));
    let s: f64 = pred.iter().zip(meas).map(|(p, m)| (p * f - m * f) * (p * f - m * f)).sum();
    Ok((s / meas.len() as f64).sqrt() / f)
}

/// Root mean square of `x` (0 for none), finite whenever `x` is (scaled as [`rmse`] is).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0; // (an empty sum is -0.0)
    }
    let f = scale_of(x);
    let s: f64 = x.iter().map(|v| (v * f) * (v * f)).sum();
    (s / x.len() as f64).sqrt() / f
}

/// [`power_of_two_scale`] of the largest magnitude among `values`: the factor by which to scale
/// them all before summing.
pub fn scale_of<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    power_of_two_scale(values.into_iter().fold(0.0, |m: f64, v| m.max(v.abs())))
}

/// The power of two `f` that brings a magnitude `m` into [0.5, 1) (`m * f`; as close as a normal
/// `f` can at the ends of the range), or 1 when `m` is zero or not finite. Multiplying by it is
/// exact, and sums, products and square roots of scaled values round exactly as the unscaled
/// ones would (as long as neither underflows below the normal numbers, where the terms are far
/// below any sum's rounding), so scaling by it changes no result but one that would overflow.
pub fn power_of_two_scale(m: f64) -> f64 {
    if !(m.is_finite() && m > 0.0) {
        return 1.0;
    }
    // `m` is in [2^(e-1), 2^e) for its biased exponent bits E (e = E - 1022), read exactly;
    // clamped so that `f` is a normal number (beyond, and for a subnormal `m`, `m * f` is merely
    // not in [0.5, 1)).
    let biased = ((m.to_bits() >> 52) & 0x7ff) as i32;
    let e = if biased == 0 { -1021 } else { (biased - 1022).clamp(-1021, 1021) };
    f64::from_bits(((1023 - e) as u64) << 52)
}

/// Normalised RMSE: `rmse / (max(meas) - min(meas))` (a fraction; multiply by 100 for percent),
/// the thesis's Section 6.4 definition. Errors if the measurement is constant.
pub fn nrmse(pred: &[f64], meas: &[f64]) -> Result<f64> {
    let r = rmse(pred, meas)?;
    let range = range_of(meas);
    if range.is_nan() || range <= 0.0 {
        return Err(Error::InvalidArgument("nRMSE of a constant measurement is undefined".into()));
    }
    Ok(r / range)
}

/// Largest absolute error `max |pred - meas|`.
pub fn max_abs_error(pred: &[f64], meas: &[f64]) -> Result<f64> {
    check(pred, meas)?;
    Ok(pred.iter().zip(meas).map(|(p, m)| (p - m).abs()).fold(0.0, f64::max))
}

/// `max - min` of a signal (0 for an empty one).
pub fn range_of(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    hi - lo
}
