//! Agreement metrics between a prediction and a measurement.

use crate::error::{Error, Result, check_len};

fn check(pred: &[f64], meas: &[f64]) -> Result<()> {
    check_len("metric inputs", meas.len(), pred.len())?;
    if meas.is_empty() {
        return Err(Error::NotEnoughData("metric of empty signals".into()));
    }
    Ok(())
}

/// Root-mean-square error `sqrt(mean((pred - meas)^2))`.
pub fn rmse(pred: &[f64], meas: &[f64]) -> Result<f64> {
    check(pred, meas)?;
    let s: f64 = pred.iter().zip(meas).map(|(p, m)| (p - m) * (p - m)).sum();
    Ok((s / meas.len() as f64).sqrt())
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
