//! Digital filters and numerical derivatives for uniformly sampled signals.
//!
//! - [`butter_lowpass`]: Butterworth low-pass of any order as second-order sections, designed
//!   exactly as `scipy.signal.butter(N, fc, fs=fs, output="sos")` does (analog prototype, bilinear
//!   transform with pre-warping, sections ordered and scaled like scipy's `zpk2sos`), so the
//!   coefficients agree with scipy to rounding.
//! - [`Sos::filter`] (causal, zero initial state, like `scipy.signal.sosfilt`) and
//!   [`Sos::filtfilt`] (zero phase, like `scipy.signal.sosfiltfilt` with its defaults).
//! - [`savgol_filter`]: Savitzky–Golay smoothing and derivatives (`scipy.signal.savgol_filter`,
//!   `mode="interp"`).
//! - [`derivative`] and [`second_derivative`]: central differences.
//!
//! # Edge handling of `filtfilt`
//! Like scipy's `sosfiltfilt` (defaults `padtype="odd"`, `padlen=None`): the signal is extended at
//! each end by `padlen = 3 * (2 * n_sections + 1 - k)` samples (`k` = 1 when the sections carry a
//! first-order section, i.e. odd filter orders, else 0) of *odd* extension, `2 x[0] - x[i]` on the
//! left and `2 x[n-1] - x[n-1-i]` on the right, so the signal's value and slope continue through
//! the ends. Each pass starts from the filter's steady state for a constant input equal to the
//! first sample of that pass (`sosfilt_zi * x0`), so a constant or ramp passes through without a
//! start-up transient. The padding is removed afterwards. Where scipy refuses a signal not longer
//! than `padlen`, this implementation shortens the padding to `n - 1` samples instead (and needs
//! at least 2 samples).

use crate::error::{Error, Result, check_len, invalid};

/// A cascade of second-order sections (biquads), each `[b0, b1, b2, a0, a1, a2]` with `a0 = 1`
/// (scipy's `sos` layout).
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    /// The sections in the order they are applied.
    pub sections: Vec<[f64; 6]>,
}

/// A number for a message: ten significant digits when of ordinary size, exponent form when
/// tiny or huge (so a sample rate of 1e-300 Hz does not print as three hundred zeros).
pub fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if (1e-4..1e9).contains(&v.abs()) {
        // Ten significant digits: a typed 50.0000001 stays, a computed 40.00000000000085 is 40.
        let decimals = (9 - v.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        format!("{v:e}")
    }
}

/// Designs an order-`order` Butterworth low-pass with -3 dB cutoff `cutoff_hz` for sample rate
/// `fs_hz`, as second-order sections identical (to rounding) to
/// `scipy.signal.butter(order, cutoff_hz, fs=fs_hz, output="sos")`.
///
/// Errors unless `1 <= order <= 40` and `0 < cutoff_hz < fs_hz / 2`.
pub fn butter_lowpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Result<Sos> {
    if order == 0 || order > 40 {
        return invalid(format!("Butterworth order must be 1..=40, got {order}"));
    }
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return invalid(format!("sample rate must be positive, got {fs_hz}"));
    }
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < fs_hz / 2.0) {
        return invalid(format!(
            "cutoff must be in (0, fs/2) = (0, {}) Hz, got {}",
            short_number(fs_hz / 2.0),
            short_number(cutoff_hz)
        ));
    }
    let n = order;
    let fs2 = 2.0 * fs_hz;
    // Pre-warped analog cutoff (rad/s).
    let warped = fs2 * (std::f64::consts::PI * cutoff_hz / fs_hz).tan();
    // Analog prototype poles (scipy.signal.buttap): p = -exp(i*pi*m/(2N)), m = -N+1, -N+3, ..., N-1.
    let mut pairs: Vec<(f64, f64)> = Vec::new(); // digital poles with Im > 0: (re, im)
    let mut real_pole: Option<f64> = None;
    let mut dc_num = 1.0_f64; // prod over poles of (1 - p_d), complex product kept real by pairing
    for i in 0..n {
        let m = -(n as f64) + 1.0 + 2.0 * i as f64;
        let theta = std::f64::consts::PI * m / (2.0 * n as f64);
        let (pa_re, pa_im) = (-theta.cos() * warped, -theta.sin() * warped);
        // Bilinear transform: z = (2fs + p) / (2fs - p).
        let (nr, ni) = (fs2 + pa_re, pa_im);
        let (dr, di) = (fs2 - pa_re, -pa_im);
        let den = dr * dr + di * di;
        let (zr, zi) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
        if pa_im.abs() < 1e-12 * warped {
            real_pole = Some(zr);
            dc_num *= 1.0 - zr;
        } else if zi > 0.0 {
            pairs.push((zr, zi));
            // (1 - p)(1 - conj p) = (1 - re)^2 + im^2
            dc_num *= (1.0 - zr) * (1.0 - zr) + zi * zi;
        }
    }
    // Overall gain: unit gain at DC, H(1) = k * 2^N / prod(1 - p) = 1.
    let k = dc_num / 2f64.powi(n as i32);
    // scipy's zpk2sos ("nearest" pairing) puts the poles farthest from the unit circle first.
    pairs.sort_by(|a, b| {
        let ra = a.0 * a.0 + a.1 * a.1;
        let rb = b.0 * b.0 + b.1 * b.1;
        ra.partial_cmp(&rb).unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut sections = Vec::with_capacity(n.div_ceil(2));
    if let Some(p) = real_pole {
        if pairs.is_empty() {
            sections.push([1.0, 1.0, 0.0, 1.0, -p, 0.0]);
        } else {
            sections.push([1.0, 2.0, 1.0, 1.0, -p, 0.0]);
        }
    }
    let npairs = pairs.len();
    for (i, (re, im)) in pairs.into_iter().enumerate() {
        let a = [1.0, -2.0 * re, re * re + im * im];
        // For odd orders the last section carries the single remaining zero at z = -1.
        let b = if real_pole.is_some() && i + 1 == npairs { [1.0, 1.0, 0.0] } else { [1.0, 2.0, 1.0] };
        sections.push([b[0], b[1], b[2], a[0], a[1], a[2]]);
    }
    if let Some(first) = sections.first_mut() {
        first[0] *= k;
        first[1] *= k;
        first[2] *= k;
    }
    // At a cutoff far below the sample rate the poles crowd z = 1 and the sections lose their
    // precision: unit DC gain and stable sections are what a usable design keeps.
    let dc: f64 = sections.iter().map(|c| (c[0] + c[1] + c[2]) / (c[3] + c[4] + c[5])).product();
    let stable = sections.iter().all(|c| c[5].abs() < 1.0 && c[4].abs() < 1.0 + c[5]);
    if !(stable && (dc - 1.0).abs() < 1e-6) {
        let gain = if stable { format!("DC gain {dc:.9} instead of 1") } else { "unstable sections".to_string() };
        // The same loss of precision at a cutoff within rounding of fs/2 (tan(pi fc / fs) explodes).
        return invalid(if cutoff_hz > fs_hz / 4.0 {
            format!(
                "cutoff {} Hz at {} Hz sampling is too close to fs/2 = {} Hz for order {order} ({gain}); use a cutoff below fs/2",
                short_number(cutoff_hz),
                short_number(fs_hz),
                short_number(fs_hz / 2.0)
            )
        } else {
            format!(
                "cutoff {} Hz at {} Hz sampling is too low for order {order}: the sections lose their precision ({gain}); use a higher cutoff or resample the signal",
                short_number(cutoff_hz),
                short_number(fs_hz)
            )
        });
    }
    Ok(Sos { sections })
}

impl Sos {
    /// Number of second-order sections.
    pub fn len(&self) -> usize {
        self.sections.len()
    }

    /// True when there are no sections (the identity filter).
    pub fn is_empty(&self) -> bool {
        self.sections.is_empty()
    }

    /// Complex frequency response magnitude `|H(e^{i 2 pi f / fs})|` at `freq_hz`.
    pub fn gain(&self, freq_hz: f64, fs_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * freq_hz / fs_hz;
        let mut g = 1.0;
        for s in &self.sections {
            let num = eval_quad(s[0], s[1], s[2], w);
            let den = eval_quad(s[3], s[4], s[5], w);
            g *= num / den;
        }
        g
    }

    /// Steady-state section states for a unit constant input (`scipy.signal.sosfilt_zi`).
    pub fn steady_state(&self) -> Vec<[f64; 2]> {
        let mut scale = 1.0;
        let mut zi = Vec::with_capacity(self.sections.len());
        for s in &self.sections {
            let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
            let yss = (b0 + b1 + b2) / (1.0 + a1 + a2);
            zi.push([scale * (yss - b0), scale * (b2 - a2 * yss)]);
            scale *= yss;
        }
        zi
    }

    /// Causal filtering from zero initial state (`scipy.signal.sosfilt`), direct form II
    /// transposed.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut state = vec![[0.0; 2]; self.sections.len()];
        self.filter_with_state(x, &mut state)
    }

    fn filter_with_state(&self, x: &[f64], state: &mut [[f64; 2]]) -> Vec<f64> {
        let mut y = x.to_vec();
        for (s, z) in self.sections.iter().zip(state.iter_mut()) {
            let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
            for v in y.iter_mut() {
                let xi = *v;
                let yi = b0 * xi + z[0];
                z[0] = b1 * xi - a1 * yi + z[1];
                z[1] = b2 * xi - a2 * yi;
                *v = yi;
            }
        }
        y
    }

    /// The default padding length of `scipy.signal.sosfiltfilt`.
    pub fn default_padlen(&self) -> usize {
        let nb = self.sections.iter().filter(|s| s[2] == 0.0).count();
        let na = self.sections.iter().filter(|s| s[5] == 0.0).count();
        3 * (2 * self.sections.len() + 1 - nb.min(na))
    }

    /// Zero-phase forward–backward filtering with odd-extension padding and steady-state initial
    /// conditions (see the module documentation); equals `scipy.signal.sosfiltfilt(sos, x)` for
    /// inputs longer than [`Sos::default_padlen`]. A shorter input is padded by `len - 1`
    /// samples instead (scipy refuses it), so its ends carry more of the filter's start-up.
    /// The magnitude response is `|H|^2` and the phase is zero.
    ///
    /// Errors if `x` has fewer than 2 samples or contains a non-finite value, or if the output is
    /// not finite (an input too large for f64 arithmetic; [`butter_lowpass`] refuses unstable
    /// designs).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>> {
        let n = x.len();
        if n < 2 {
            return Err(Error::NotEnoughData(format!("filtfilt needs at least 2 samples, got {n}")));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return invalid(format!("filtfilt input has a non-finite value at index {i}"));
        }
        let pad = self.default_padlen().min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        for i in (1..=pad).rev() {
            ext.push(2.0 * x[0] - x[i]);
        }
        ext.extend_from_slice(x);
        for i in 1..=pad {
            ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
        }
        let zi = self.steady_state();
        let mut state: Vec<[f64; 2]> = zi.iter().map(|z| [z[0] * ext[0], z[1] * ext[0]]).collect();
        let mut y = self.filter_with_state(&ext, &mut state);
        y.reverse();
        let mut state: Vec<[f64; 2]> = zi.iter().map(|z| [z[0] * y[0], z[1] * y[0]]).collect();
        let mut y = self.filter_with_state(&y, &mut state);
        y.reverse();
        if y.iter().any(|v| !v.is_finite()) {
            return invalid(
                "the zero-phase filter's output is not finite: the input is too large for f64 arithmetic".to_string(),
            );
        }
        Ok(y[pad..pad + n].to_vec())
    }
}

fn eval_quad(c0: f64, c1: f64, c2: f64, w: f64) -> f64 {
    // |c0 + c1 e^{-iw} + c2 e^{-2iw}|
    let re = c0 + c1 * w.cos() + c2 * (2.0 * w).cos();
    let im = -(c1 * w.sin() + c2 * (2.0 * w).sin());
    (re * re + im * im).sqrt()
}

/// How long (s) the zero-phase Butterworth of `order` at `cutoff_hz` carries its start-up in
/// from each end of a signal ([`Sos::filtfilt`], odd-extension padding): [`STARTUP_PERIODS`] of
/// the cutoff up to order 6 (the edge transient is about 1e-4 of the signal's range there), and
/// above in the ratio of the slowest pole's decay time, whose damping is `sin(pi / (2 order))`:
/// `4 / cutoff * sin(pi / 12) / sin(pi / (2 order))`, 1.33 times as long at order 8, 3.3 at 20,
/// where the transient left is then no larger than at order 6 (tested to order 24). (At
/// 4 / cutoff an order-20 filter of a 0.15 Hz motion at 0.5 Hz had put the second derivative 15 %
/// of its range off inside the window: helper-68; 0.03 % at order 6, 0.03-0.06 % at orders 8 and
/// 10 with this rule.)
pub fn startup_s(order: usize, cutoff_hz: f64) -> f64 {
    let slower = (std::f64::consts::PI / 12.0).sin() / (std::f64::consts::PI / (2.0 * order.max(1) as f64)).sin();
    STARTUP_PERIODS * slower.max(1.0) / cutoff_hz
}

/// The start-up of a zero-phase Butterworth up to order 6, in periods of its cutoff
/// ([`startup_s`]).
pub const STARTUP_PERIODS: f64 = 4.0;

/// Zero-phase Butterworth low-pass in one call: `butter_lowpass(order, cutoff_hz, fs_hz)` then
/// [`Sos::filtfilt`].
pub fn lowpass_zero_phase(x: &[f64], order: usize, cutoff_hz: f64, fs_hz: f64) -> Result<Vec<f64>> {
    butter_lowpass(order, cutoff_hz, fs_hz)?.filtfilt(x)
}

/// Savitzky–Golay weights: the `deriv`-th derivative at the window's centre of the degree-`poly`
/// least-squares polynomial through `window` samples spaced `delta`, as dot-product weights
/// (`y[i] = sum_k w[k] * x[i - window/2 + k]`; scipy's `savgol_coeffs` lists the same numbers in
/// reverse, for convolution).
pub fn savgol_weights(window: usize, poly: usize, deriv: usize, delta: f64) -> Result<Vec<f64>> {
    check_savgol(window, poly, deriv, delta)?;
    Ok(centre_weights(&centred_fitter(window, poly)?, deriv, delta))
}

/// The least-squares polynomial fitter of a window on centred offsets `k - window / 2`.
fn centred_fitter(window: usize, poly: usize) -> Result<nalgebra::DMatrix<f64>> {
    let half = (window / 2) as f64;
    let offsets: Vec<f64> = (0..window).map(|k| k as f64 - half).collect();
    poly_fitter(&offsets, poly)
}

/// The `deriv`-th derivative weights at the window's centre from its centred fitter.
fn centre_weights(fitter: &nalgebra::DMatrix<f64>, deriv: usize, delta: f64) -> Vec<f64> {
    let window = fitter.ncols();
    if deriv >= fitter.nrows() {
        return vec![0.0; window];
    }
    // Derivative of sum_j c_j k^j at k = 0 is deriv! * c_deriv.
    let fact: f64 = (1..=deriv).map(|v| v as f64).product();
    (0..window).map(|k| fitter[(deriv, k)] * fact / delta.powi(deriv as i32)).collect()
}

/// Longest Savitzky–Golay window taken (samples): the fitter holds `window x (poly + 1)` values
/// (`usize::MAX` had overflowed the allocation; helper-65).
pub const MAX_SAVGOL_WINDOW: usize = 100_001;

/// Highest Savitzky–Golay polynomial order taken: beyond about 25 no window's fit recovers its
/// polynomials in f64 (order 30 over 401 samples only to 1.7e-5), and the fitter's SVD of a
/// high order is slow (order 1000 over 2001 samples took seconds to be found singular).
pub const MAX_SAVGOL_POLY: usize = 32;

fn check_savgol(window: usize, poly: usize, deriv: usize, delta: f64) -> Result<()> {
    if window.is_multiple_of(2) || window < 3 {
        return invalid(format!("Savitzky-Golay window must be odd and >= 3, got {window}"));
    }
    if window > MAX_SAVGOL_WINDOW {
        return invalid(format!("Savitzky-Golay window {window} is longer than {MAX_SAVGOL_WINDOW} samples"));
    }
    if poly > MAX_SAVGOL_POLY {
        return invalid(format!(
            "Savitzky-Golay polynomial order {poly} is above {MAX_SAVGOL_POLY}, beyond any fit that is numerically sound in f64: lower the order"
        ));
    }
    if poly >= window {
        return invalid(format!("Savitzky-Golay polynomial order {poly} must be less than the window {window}"));
    }
    if deriv > 2 + poly {
        return invalid(format!("Savitzky-Golay derivative order {deriv} is unreasonably high"));
    }
    if !(delta.is_finite() && delta > 0.0) {
        return invalid(format!("sample spacing must be positive, got {delta}"));
    }
    Ok(())
}

/// Rows of the least-squares polynomial fitter: `coef = F * y` for samples at `offsets`.
/// The powers are taken of the offsets scaled to `[-1, 1]` (the coefficients scaled back) and the
/// least-squares problem is solved by SVD, which keeps high orders usable; a fitter that no
/// longer recovers the polynomials of its order is refused rather than returning wrong weights.
fn poly_fitter(offsets: &[f64], poly: usize) -> Result<nalgebra::DMatrix<f64>> {
    let m = offsets.len();
    let scale = offsets.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    let v = nalgebra::DMatrix::from_fn(m, poly + 1, |i, j| (offsets[i] / scale).powi(j as i32));
    // Pseudo-inverse by SVD (the normal equations would square the monomials' condition number).
    let svd = v
        .clone()
        .try_svd(true, true, f64::EPSILON, crate::kinematics::MAX_ITERATIONS)
        .ok_or_else(|| Error::Singular("Savitzky-Golay fit: the SVD did not converge".to_string()))?;
    let mut f = svd.pseudo_inverse(0.0).map_err(|e| Error::Singular(format!("Savitzky-Golay fit: {e}")))?;
    // The fitter must recover every polynomial of its order: F V = I.
    let recovery = (&f * &v - nalgebra::DMatrix::<f64>::identity(poly + 1, poly + 1)).amax();
    if !(recovery.is_finite() && recovery < 1e-6) {
        return invalid(format!(
            "Savitzky-Golay fit of order {poly} over {m} samples is numerically singular (it recovers polynomials only to {recovery:.1e}): lower the order"
        ));
    }
    for j in 0..=poly {
        f.row_mut(j).scale_mut(scale.powi(-(j as i32)));
    }
    Ok(f)
}

/// Savitzky–Golay smoothing (`deriv = 0`) or derivative (`deriv` = 1, 2, ...) of uniformly
/// sampled `x` with spacing `delta`, equal to `scipy.signal.savgol_filter(x, window, poly, deriv,
/// delta, mode="interp")`: interior points use the centred window; the first and last
/// `window / 2` points are taken from the polynomial fitted to the first (last) `window` samples.
/// (Equal where scipy is accurate, polynomial orders up to about 8; the fit here is by SVD on
/// centred, scaled offsets and stays exact at higher orders, or refuses an order it cannot fit.)
pub fn savgol_filter(x: &[f64], window: usize, poly: usize, deriv: usize, delta: f64) -> Result<Vec<f64>> {
    check_savgol(window, poly, deriv, delta)?;
    let n = x.len();
    if n < window {
        return Err(Error::NotEnoughData(format!("Savitzky-Golay window {window} is longer than the signal ({n})")));
    }
    // One fitter on centred offsets serves the interior weights and the edge polynomials (offsets
    // 0..window would condition the powers ~1e5 times worse at order 15).
    let fitter = centred_fitter(window, poly)?;
    let w = centre_weights(&fitter, deriv, delta);
    let half = window / 2;
    let mut y = vec![0.0; n];
    for i in half..n - half {
        y[i] = w.iter().zip(&x[i - half..=i + half]).map(|(a, b)| a * b).sum();
    }
    // Edges: polynomial through the first / last window, evaluated at the edge positions.
    let edge = |seg: &[f64], positions: std::ops::Range<usize>, start: usize, y: &mut [f64]| {
        let coef: Vec<f64> = (0..=poly).map(|j| (0..window).map(|k| fitter[(j, k)] * seg[k]).sum::<f64>()).collect();
        for pos in positions {
            let t = pos as f64 - half as f64;
            let mut v = 0.0;
            for (j, c) in coef.iter().enumerate().skip(deriv) {
                // d^deriv/dt^deriv t^j = j!/(j-deriv)! t^(j-deriv)
                let f: f64 = ((j - deriv + 1)..=j).map(|q| q as f64).product();
                v += c * f * t.powi((j - deriv) as i32);
            }
            y[start + pos] = v / delta.powi(deriv as i32);
        }
    };
    edge(&x[..window], 0..half, 0, &mut y);
    edge(&x[n - window..], window - half..window, n - window, &mut y);
    Ok(y)
}

/// First derivative by central differences, `(x[i+1] - x[i-1]) / (2 dt)`, with second-order
/// one-sided differences at the two ends (`(-3 x0 + 4 x1 - x2) / (2 dt)`), so it is exact for
/// quadratics everywhere (numpy's `gradient(x, dt, edge_order=2)`). Needs 3 samples.
pub fn derivative(x: &[f64], dt: f64) -> Result<Vec<f64>> {
    let n = x.len();
    if n < 3 {
        return Err(Error::NotEnoughData(format!("derivative needs at least 3 samples, got {n}")));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return invalid(format!("sample spacing must be positive, got {dt}"));
    }
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        d[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
    }
    d[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * dt);
    d[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * dt);
    Ok(d)
}

/// The causal first-order lag of `x` with time constant `tau` (s): the response of
/// `tau y' + y = x`, started at rest at `x[0]`, with `x` held at each sample's value over the
/// interval that ends there, so that `y[k] = a y[k-1] + (1 - a) x[k]`, `a = exp(-dt / tau)` (exact
/// for such a held input: a step gives `1 - exp(-t / tau)` at every sample). A relaxation, not a
/// smoothing filter: it delays by about `tau` what it passes. Any length is taken, none too (a
/// recursion needs no neighbours, unlike [`derivative`]'s differences): the output has `x`'s.
pub fn first_order_lag(x: &[f64], dt: f64, tau: f64) -> Result<Vec<f64>> {
    if !(dt.is_finite() && dt > 0.0) {
        return invalid(format!("sample spacing must be positive, got {dt}"));
    }
    if !(tau.is_finite() && tau > 0.0) {
        return invalid(format!("the time constant must be positive, got {tau}"));
    }
    let a = (-dt / tau).exp();
    let mut y = x.first().copied().unwrap_or(0.0);
    Ok(x.iter()
        .map(|&v| {
            y = a * y + (1.0 - a) * v;
            y
        })
        .collect())
}

/// Second derivative by the three-point central difference `(x[i+1] - 2 x[i] + x[i-1]) / dt^2`,
/// with four-point one-sided differences at the ends (`(2 x0 - 5 x1 + 4 x2 - x3) / dt^2`), exact
/// for cubics everywhere. Needs 4 samples.
pub fn second_derivative(x: &[f64], dt: f64) -> Result<Vec<f64>> {
    let n = x.len();
    if n < 4 {
        return Err(Error::NotEnoughData(format!("second derivative needs at least 4 samples, got {n}")));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return invalid(format!("sample spacing must be positive, got {dt}"));
    }
    let h2 = dt * dt;
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        d[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / h2;
    }
    d[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / h2;
    d[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / h2;
    Ok(d)
}

/// Applies [`Sos::filtfilt`] to every column of a list of equally long signals.
pub fn filtfilt_columns(sos: &Sos, cols: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    if let Some(first) = cols.first() {
        for c in cols {
            check_len("filtfilt columns", first.len(), c.len())?;
        }
    }
    cols.iter().map(|c| sos.filtfilt(c)).collect()
}
