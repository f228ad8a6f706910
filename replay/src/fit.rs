//! Ordinary linear least squares with standard errors and a condition number (for studying which
//! parameter groups the data identify; the engine's identification API is separate).

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result, check_len};

/// Result of [`least_squares`].
#[derive(Debug, Clone, PartialEq)]
pub struct LsFit {
    /// Fitted coefficients, one per column.
    pub coef: Vec<f64>,
    /// Standard errors `sqrt(s^2 diag((X^T X)^-1))` with `s^2 = RSS / (rows - cols)`. They assume
    /// independent residuals; with coloured residuals (as here) they are optimistic.
    pub std_err: Vec<f64>,
    /// RMS of the residual.
    pub residual_rms: f64,
    /// Condition number of `X` after scaling every column to unit norm (the identifiability of
    /// the groups independent of their units).
    pub condition: f64,
    /// Degrees of freedom `rows - cols`.
    pub dof: usize,
}

/// Solves `min |X b - y|` by SVD of the column-scaled matrix. Errors if `X` has fewer rows than
/// columns, a zero column, or is numerically rank deficient (scaled condition number above 1e12).
pub fn least_squares(x: &DMatrix<f64>, y: &[f64]) -> Result<LsFit> {
    let (rows, cols) = x.shape();
    check_len("least squares rows", rows, y.len())?;
    if cols == 0 || rows <= cols {
        return Err(Error::NotEnoughData(format!("least squares with {rows} rows and {cols} columns")));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(Error::InvalidArgument("least squares input has a non-finite value".into()));
    }
    let scale: Vec<f64> = (0..cols).map(|j| x.column(j).norm()).collect();
    if let Some(j) = scale.iter().position(|s| *s == 0.0) {
        return Err(Error::Singular(format!("column {j} is identically zero")));
    }
    let mut xs = x.clone();
    for (j, s) in scale.iter().enumerate() {
        xs.column_mut(j).scale_mut(1.0 / s);
    }
    let svd = xs
        .clone()
        .try_svd(true, true, f64::EPSILON, crate::kinematics::MAX_ITERATIONS)
        .ok_or_else(|| Error::Singular("least squares: the SVD did not converge".into()))?;
    let sv = &svd.singular_values;
    let smax = sv.max();
    let smin = sv.min();
    let condition = if smin > 0.0 { smax / smin } else { f64::INFINITY };
    if condition.is_nan() || condition >= 1e12 {
        return Err(Error::Singular(format!("design matrix is rank deficient (condition {condition:.3e})")));
    }
    let yv = DVector::from_column_slice(y);
    let bs = svd.solve(&yv, 0.0).map_err(|e| Error::Singular(e.to_string()))?;
    let resid = &yv - &xs * &bs;
    let rss = resid.norm_squared();
    let dof = rows - cols;
    let s2 = rss / dof as f64;
    // (Xs^T Xs)^-1 = V S^-2 V^T
    let v_t = svd.v_t.as_ref().ok_or_else(|| Error::Singular("SVD without V".into()))?;
    let coef: Vec<f64> = (0..cols).map(|j| bs[j] / scale[j]).collect();
    let std_err: Vec<f64> = (0..cols)
        .map(|j| {
            let var: f64 = (0..sv.len()).map(|k| (v_t[(k, j)] / sv[k]).powi(2)).sum();
            (s2 * var).sqrt() / scale[j]
        })
        .collect();
    Ok(LsFit { coef, std_err, residual_rms: (rss / rows as f64).sqrt(), condition, dof })
}
