//! Tests of `series`, `align`, `metrics` and `fit` with synthetic data and known answers.

use gyrodyn_replay::align::{estimate_lag, estimate_lag_where, offset_of, static_offset};
use gyrodyn_replay::fit::least_squares;
use gyrodyn_replay::metrics::{max_abs_error, nrmse, range_of, rmse};
use gyrodyn_replay::series::{
    CubicSpline, Interp, TimeSeries, Unit, fill_dropouts, is_dropout, out_of_range, parse_hms, underflows_to_zero,
};
use nalgebra::DMatrix;

#[test]
fn parses_times() {
    assert_eq!(parse_hms("00:00:07.075"), Some(7.075));
    assert_eq!(parse_hms("01:02:03.5"), Some(3723.5));
    assert_eq!(parse_hms("00:00:06.8159"), Some(6.8159));
    assert_eq!(parse_hms("02:03"), Some(123.0));
    assert_eq!(parse_hms(" 4.25 "), Some(4.25));
    for bad in ["", "a:b:c", "00:61:00", "00:00:60.1", "1:2:3:4", "00:-1:00", "00::01", "00:00:1.2.3", "1e3"] {
        assert_eq!(parse_hms(bad), None, "{bad}");
    }
}

/// A CSV cell whose literal is not zero but reads as 0.0 (below 4.9e-324) is out of range, as is
/// one beyond 1.8e308; zeros in any form, subnormals that read as themselves, ordinary numbers
/// and the words `inf` and `nan` (the callers' to judge) are not.
#[test]
fn literals_beyond_a_double_are_out_of_range() {
    let read = |t: &str| out_of_range(t, t.trim().parse::<f64>().unwrap());
    for tiny in ["1e-400", "-1e-400", "-1e-325", "2.5E-330", "0.001e-322", " 7e-99999 ", "+3e-400"] {
        let m = read(tiny).unwrap_or_else(|| panic!("{tiny} was accepted"));
        assert!(m.contains("below the smallest 64-bit float (4.9e-324") && m.contains("units"), "{tiny}: {m}");
        assert!(m.starts_with(&format!("`{}`", tiny.trim())), "{m}");
        assert!(underflows_to_zero(tiny, 0.0), "{tiny}");
    }
    for huge in ["1e400", "-1e400", "1.8e308", "2E+308"] {
        let m = read(huge).unwrap_or_else(|| panic!("{huge} was accepted"));
        assert!(m.contains("beyond the largest 64-bit float (1.8e308)"), "{huge}: {m}");
    }
    // Subnormals parse non-zero and are accepted as they read; zero is zero however written.
    for ok in [
        "1e-310",
        "-1e-320",
        "4.9e-324",
        "5e-324",
        "2.2e-308",
        "0",
        "-0",
        "0.0",
        "0e-400",
        "-0.000e-999",
        "1.5",
        "-3.697E+28",
    ] {
        assert_eq!(read(ok), None, "{ok}");
    }
    assert!(read("-1e-320").is_none() && "-1e-320".parse::<f64>().unwrap() != 0.0);
    for word in ["inf", "-inf", "infinity", "nan", "NaN"] {
        assert_eq!(read(word), None, "{word}");
    }
}

#[test]
fn dropouts_are_detected_interpolated_and_counted() {
    assert!(is_dropout(-3.7e20) && is_dropout(f64::NAN) && is_dropout(f64::INFINITY) && !is_dropout(1e19));
    let t: Vec<f64> = (0..10).map(|i| i as f64 * 0.025).collect();
    let mut v = vec![-3.7e20, 1.0, 2.0, -3.7e20, -3.7e20, 5.0, 6.0, f64::NAN, 8.0, -3.7e20];
    let n = fill_dropouts(&t, &mut v).unwrap();
    assert_eq!(n, 5);
    let want = [1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 8.0];
    for (a, b) in v.iter().zip(&want) {
        assert!((a - b).abs() < 1e-12, "{v:?}");
    }
    // Uneven spacing: interpolation is in time, not in index.
    let t2 = [0.0, 1.0, 3.0];
    let mut v2 = [0.0, -3.7e20, 3.0];
    fill_dropouts(&t2, &mut v2).unwrap();
    assert!((v2[1] - 1.0).abs() < 1e-12);
    let mut all = [-3.7e20, f64::NAN];
    assert!(fill_dropouts(&[0.0, 1.0], &mut all).is_err());
    let mut s =
        TimeSeries::new(t.clone(), vec![1.0, -3.7e20, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0], Unit::Millimetre)
            .unwrap();
    assert_eq!(s.dropout_count(), 1);
    assert!(s.sample(&[0.01], Interp::Linear).is_err(), "sampling with dropouts must fail");
    assert_eq!(s.fill_dropouts().unwrap(), 1);
    assert!((s.value[1] - 2.0).abs() < 1e-12);
}

#[test]
fn units_convert_to_si() {
    let s = TimeSeries::new(vec![0.0, 1.0], vec![180.0, -3.7e20], Unit::Degree).unwrap();
    let si = s.to_si();
    assert_eq!(si.unit, Unit::Radian);
    assert!((si.value[0] - std::f64::consts::PI).abs() < 1e-15);
    assert!(is_dropout(si.value[1]), "a dropout stays a dropout");
    assert_eq!(Unit::Millimetre.si_factor(), 1e-3);
    assert_eq!(Unit::NewtonMetre.si(), Unit::NewtonMetre);
    assert_eq!(Unit::Degree.symbol(), "deg");
}

#[test]
fn series_rejects_bad_times() {
    assert!(TimeSeries::new(vec![0.0, 0.0], vec![1.0, 2.0], Unit::Second).is_err());
    assert!(TimeSeries::new(vec![0.0, 1.0], vec![1.0], Unit::Second).is_err());
    assert!(TimeSeries::new(vec![0.0, f64::NAN], vec![1.0, 2.0], Unit::Second).is_err());
    assert!(TimeSeries::uniform(0.0, 0.0, vec![1.0], Unit::Second).is_err());
}

#[test]
fn cubic_spline_reproduces_cubics_and_resamples() {
    // Not-a-knot splines are exact for cubics, also on uneven knots.
    let t = [0.0, 0.3, 0.5, 1.1, 1.4, 2.0, 2.2];
    let f = |x: f64| 2.0 - x + 0.5 * x * x - 0.75 * x * x * x;
    let df = |x: f64| -1.0 + x - 2.25 * x * x;
    let y: Vec<f64> = t.iter().map(|&x| f(x)).collect();
    let s = CubicSpline::new(&t, &y).unwrap();
    for k in 0..=100 {
        let x = -0.2 + 2.6 * k as f64 / 100.0;
        assert!((s.eval(x) - f(x)).abs() < 1e-10, "at {x}");
        assert!((s.eval_derivative(x) - df(x)).abs() < 1e-9, "derivative at {x}");
    }
    assert!(CubicSpline::new(&t[..3], &y[..3]).is_err());
    // Linear interpolation and uniform resampling of a series.
    let ts = TimeSeries::uniform(0.0, 40.0, (0..41).map(|i| f(i as f64 / 40.0)).collect(), Unit::Metre).unwrap();
    assert!((ts.median_dt().unwrap() - 0.025).abs() < 1e-15);
    let r = ts.resample_uniform(0.1, 62.5, 50, Interp::Cubic).unwrap();
    for (tt, v) in r.time.iter().zip(&r.value) {
        assert!((v - f(*tt)).abs() < 1e-10);
    }
    let l = ts.sample(&[0.0125, -1.0, 5.0], Interp::Linear).unwrap();
    assert!((l[0] - 0.5 * (f(0.0) + f(0.025))).abs() < 1e-12);
    assert_eq!(l[1], f(0.0));
    assert_eq!(l[2], f(1.0));
}

/// A smooth band-limited test signal.
fn wiggle(t: f64) -> f64 {
    (2.0 * std::f64::consts::PI * 0.31 * t).sin()
        + 0.6 * (2.0 * std::f64::consts::PI * 0.77 * t + 0.4).sin()
        + 0.3 * (2.0 * std::f64::consts::PI * 1.3 * t + 1.1).cos()
}

#[test]
fn known_lag_is_recovered_to_a_fraction_of_a_sample() {
    let fs = 62.5;
    for true_lag in [0.3123, -0.2071, 0.0, 0.008] {
        let t: Vec<f64> = (0..2000).map(|i| i as f64 / fs).collect();
        let b: Vec<f64> = t.iter().map(|&x| wiggle(x)).collect();
        let a: Vec<f64> = t.iter().map(|&x| 2.5 * wiggle(x - true_lag) + 0.7).collect();
        let lag = estimate_lag(&a, &b, fs, 1.0).unwrap();
        assert!((lag.seconds - true_lag).abs() < 0.2 / fs, "lag {true_lag}: got {}", lag.seconds);
        assert!(lag.correlation > 0.99 && lag.correlation <= 1.0, "correlation {}", lag.correlation);
        assert!(!lag.at_window_edge);
    }
    // A lag outside the window is flagged.
    let t: Vec<f64> = (0..2000).map(|i| i as f64 / fs).collect();
    let b: Vec<f64> = t.iter().map(|&x| wiggle(x)).collect();
    let a: Vec<f64> = t.iter().map(|&x| wiggle(x - 0.8)).collect();
    assert!(estimate_lag(&a, &b, fs, 0.3).unwrap().at_window_edge);
    assert!(estimate_lag(&a[..10], &b[..10], fs, 1.0).is_err());
    assert!(estimate_lag(&a, &b[..5], fs, 1.0).is_err());
}

/// The lag search's inputs at their bounds: a sample rate or a window that is not a positive
/// (non-negative) finite number is refused; `2 K + 3` samples are the fewest a window of `K`
/// steps takes (and 3 with no window); a window of none is never "at its edge"; signals without
/// variation score a correlation of 0, as documented (cargo-mutants had found each of these
/// unpinned).
#[test]
fn the_lag_search_at_its_bounds() {
    let fs = 10.0;
    let a: Vec<f64> = (0..40).map(|i| wiggle(i as f64 / fs)).collect();
    for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        assert!(estimate_lag(&a, &a, bad, 0.1).is_err(), "fs {bad}");
        assert!(estimate_lag(&a, &a, fs, if bad == 0.0 { -0.1 } else { bad }).is_err(), "window {bad}");
    }
    // One step either way (0.1 s at 10 Hz) needs 5 samples; no window needs 3.
    assert!(estimate_lag(&a[..5], &a[..5], fs, 0.1).is_ok());
    assert!(estimate_lag(&a[..4], &a[..4], fs, 0.1).is_err());
    let none = estimate_lag(&a[..3], &a[..3], fs, 0.0).unwrap();
    assert!(!none.at_window_edge && none.seconds == 0.0, "{none:?}");
    assert!(estimate_lag(&a[..2], &a[..2], fs, 0.0).is_err());
    let flat = [2.0; 40];
    let l = estimate_lag(&flat, &a, fs, 0.5).unwrap();
    assert_eq!(l.correlation, 0.0);
    assert!(l.at_window_edge);
    assert_eq!(estimate_lag(&flat, &flat, fs, 0.0).unwrap().correlation, 0.0);
}

/// Signals of any finite size give the lag and correlation they give at unit size: to the bit
/// when scaled by a power of two (the search scales by one itself, which changes no rounding),
/// to rounding otherwise. At 1e200 their energies had overflowed, every score had been NaN and
/// the lag meaningless; at 1e306 over 2000 samples their means would.
#[test]
fn the_lag_of_huge_or_tiny_signals_is_that_of_unit_ones() {
    let fs = 62.5;
    let t: Vec<f64> = (0..2000).map(|i| i as f64 / fs).collect();
    let b: Vec<f64> = t.iter().map(|&x| wiggle(x) + 0.3).collect();
    let a: Vec<f64> = t.iter().map(|&x| wiggle(x - 0.3123) - 0.2).collect();
    let unit = estimate_lag(&a, &b, fs, 1.0).unwrap();
    assert!((unit.seconds - 0.3123).abs() < 0.2 / fs, "{}", unit.seconds);
    let scaled = |x: &[f64], s: f64| -> Vec<f64> { x.iter().map(|v| v * s).collect() };
    for (ea, eb) in [(600, 0), (0, -600), (1000, 990), (-990, -1000), (1016, 1016)] {
        let l = estimate_lag(&scaled(&a, 2f64.powi(ea)), &scaled(&b, 2f64.powi(eb)), fs, 1.0).unwrap();
        assert_eq!((l.seconds, l.correlation), (unit.seconds, unit.correlation), "2^{ea}, 2^{eb}");
    }
    for (sa, sb) in [(1e200, 1.0), (1.0, 1e-200), (3e300, 7e290), (1e-300, 5e-301), (1e306, 1e306)] {
        let l = estimate_lag(&scaled(&a, sa), &scaled(&b, sb), fs, 1.0).unwrap();
        assert!(
            (l.seconds - unit.seconds).abs() < 1e-12,
            "scales {sa:e}, {sb:e}: {} against {}",
            l.seconds,
            unit.seconds
        );
        assert!((l.correlation - unit.correlation).abs() < 1e-12 && !l.at_window_edge, "{l:?}");
    }
    // The static offset too: the mean of values near the largest double is theirs, not inf.
    let near_max: Vec<f64> = (0..1000).map(|i| 1.5e308 + i as f64 * 1e304).collect();
    let o = offset_of(&near_max).unwrap();
    assert!((o.mean / 1.54995e308 - 1.0).abs() < 1e-12 && o.std.is_finite(), "{o:?}");
    let ordinary: Vec<f64> = (0..1000).map(|i| 0.1 * wiggle(i as f64 * 0.01)).collect();
    let n = ordinary.len() as f64;
    let mean = ordinary.iter().sum::<f64>() / n;
    let std = (ordinary.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert_eq!((offset_of(&ordinary).unwrap().mean, offset_of(&ordinary).unwrap().std), (mean, std));
}

/// The lag maximises the normalised correlation, not the raw covariance: a signal whose energy
/// changes along the recording (a motion fading in) shifted by 0.5 s is found at 0.5 s to a tenth
/// of a sample (the covariance's peak sat at 0.4951 s, the shifted signal's energy in the window
/// pulling it), and a signal compared with itself at lag 0 exactly with correlation 1.
#[test]
fn the_lag_does_not_depend_on_where_the_signal_has_its_energy() {
    let fs = 230.0;
    let fade_in = |t: f64| {
        let w = ((t - 2.0) / 2.0).clamp(0.0, 1.0);
        let w = w * w * (3.0 - 2.0 * w);
        w * (1.2 * (2.0 * std::f64::consts::PI * 0.5 * (t - 2.0)).sin()
            + 0.4 * (2.0 * std::f64::consts::PI * 1.3 * (t - 2.0) + 0.5).sin())
    };
    let t: Vec<f64> = (0..4577).map(|i| i as f64 / fs).collect();
    let b: Vec<f64> = t.iter().map(|&x| fade_in(x)).collect();
    let a: Vec<f64> = t.iter().map(|&x| 3.0 * fade_in(x - 0.5) + 0.25).collect();
    let lag = estimate_lag(&a, &b, fs, 1.0).unwrap();
    assert!((lag.seconds - 0.5).abs() < 0.1 / fs, "{lag:?}");
    let own = estimate_lag(&b, &b, fs, 1.0).unwrap();
    // Exactly: a perfect match is not refined off its step (it had been 1e-7 s: helper-68).
    assert!(own.seconds == 0.0 && own.correlation == 1.0, "{own:?}");
}

/// Pairs where a series is missing are left out of the score and its normalisation: a 4 s
/// straight line standing in for a gap (as a caller fills one for its filters) does not pull
/// the lag, where scored as data it moves the peak and lowers the correlation.
#[test]
fn a_filled_gap_left_out_of_the_lag_search_does_not_move_it() {
    let fs = 62.5;
    let t: Vec<f64> = (0..1875).map(|i| i as f64 / fs).collect(); // 30 s
    let a: Vec<f64> = t.iter().map(|&x| wiggle(x - 0.2)).collect();
    let gap = |x: f64| (12.0..16.0).contains(&x);
    let (i0, i1) = (t.iter().position(|&x| gap(x)).unwrap(), t.iter().rposition(|&x| gap(x)).unwrap());
    let b: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            if gap(x) {
                let w = (i - i0 + 1) as f64 / (i1 - i0 + 2) as f64;
                (1.0 - w) * wiggle(t[i0 - 1]) + w * wiggle(t[i1 + 1])
            } else {
                wiggle(x)
            }
        })
        .collect();
    let (va, vb): (Vec<bool>, Vec<bool>) = (vec![true; t.len()], t.iter().map(|&x| !gap(x)).collect());
    let masked = estimate_lag_where(&a, &b, Some((&va, &vb)), fs, 1.0).unwrap();
    assert!((masked.seconds - 0.2).abs() < 0.05 / fs && masked.correlation > 0.995, "{masked:?}");
    let filled = estimate_lag(&a, &b, fs, 1.0).unwrap();
    assert!(filled.correlation < masked.correlation - 0.01, "{filled:?} against {masked:?}");
    assert!((filled.seconds - 0.2).abs() > 2.0 * (masked.seconds - 0.2).abs(), "{filled:?} against {masked:?}");
}

/// The lag search says when its answer is in doubt: a window wider than the part it scores, a
/// poor correlation; and stays quiet on a clean case.
#[test]
fn lag_doubts_are_reported_and_only_then() {
    let fs = 62.5;
    let t: Vec<f64> = (0..1250).map(|i| i as f64 / fs).collect(); // 20 s
    let sig = wiggle;
    let b: Vec<f64> = t.iter().map(|&x| sig(x)).collect();
    let a: Vec<f64> = t.iter().map(|&x| sig(x - 0.12)).collect();
    let good = estimate_lag(&a, &b, fs, 1.0).unwrap();
    assert!((good.seconds - 0.12).abs() < 0.5 / fs, "{good:?}");
    assert!(good.doubts(1.0).is_empty(), "{:?}", good.doubts(1.0));
    let wide = estimate_lag(&a, &b, fs, 8.0).unwrap();
    let doubts = wide.doubts(8.0);
    assert!(doubts.iter().any(|d| d.contains("scores only the central 4.000 s")), "{doubts:?}");
    assert!((wide.seconds - 0.12).abs() < 0.5 / fs, "{wide:?}");
    // The true lag (1.2 s) outside a 1 s window: the best inside correlates poorly.
    let far: Vec<f64> = t.iter().map(|&x| sig(x - 1.2)).collect();
    let out = estimate_lag(&far, &b, fs, 1.0).unwrap();
    let doubts = out.doubts(1.0);
    assert!(!out.at_window_edge || !doubts.is_empty());
    assert!(doubts.iter().any(|d| d.contains("correlat")), "{out:?} {doubts:?}");
}

#[test]
fn static_offset_is_the_window_mean() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.016).collect();
    let v: Vec<f64> =
        (0..100).map(|i| if t[i] < 0.5 { 0.07 + if i % 2 == 0 { 0.01 } else { -0.01 } } else { 1.0 }).collect();
    let o = static_offset(&t, &v, 0.0, 0.5).unwrap();
    assert_eq!(o.count, 32);
    assert!((o.mean - 0.07).abs() < 1e-12);
    assert!(o.std > 0.005 && o.std < 0.011);
    assert!(static_offset(&t, &v, 10.0, 11.0).is_err());
    assert!(offset_of(&[]).is_none());
    assert_eq!(offset_of(&[2.0]).unwrap().std, 0.0);
}

#[test]
fn metrics_have_known_values() {
    let meas = [0.0, 1.0, 2.0, 3.0];
    let pred = [0.5, 1.0, 1.5, 3.0];
    assert!((rmse(&pred, &meas).unwrap() - (0.125f64).sqrt()).abs() < 1e-15);
    assert!((nrmse(&pred, &meas).unwrap() - (0.125f64).sqrt() / 3.0).abs() < 1e-15);
    assert_eq!(max_abs_error(&pred, &meas).unwrap(), 0.5);
    assert_eq!(range_of(&meas), 3.0);
    assert!(nrmse(&[1.0, 1.0], &[2.0, 2.0]).is_err(), "constant measurement");
    assert!(rmse(&[1.0], &[1.0, 2.0]).is_err());
    assert!(rmse(&[], &[]).is_err());
    // Errors whose squares overflow f64 still give their finite RMSE (they had given inf), and
    // the scaling changes nothing at ordinary sizes.
    let big: Vec<f64> = pred.iter().map(|p| p * 1e300).collect();
    let big_meas: Vec<f64> = meas.iter().map(|m| m * 1e300).collect();
    let r = rmse(&big, &big_meas).unwrap();
    assert!((r / 1e300 - (0.125f64).sqrt()).abs() < 1e-15, "{r:e}");
    // Opposite signs near the largest double: their difference alone would overflow.
    let r = rmse(&[1.5e308, -1.5e308], &[-1.5e308, 1.5e308]).unwrap();
    assert!(r.is_infinite(), "the true RMSE, 3e308, is beyond 64-bit floats: {r:e}");
    let r = rmse(&[0.8e308, -0.8e308], &[-0.8e308, 0.8e308]).unwrap();
    assert_eq!(r, 1.6e308);
    let p: Vec<f64> = (0..500).map(|i| 0.3 * wiggle(i as f64 / 62.5)).collect();
    let m: Vec<f64> = p.iter().enumerate().map(|(i, x)| x + 3e-3 * wiggle(i as f64 * 0.37)).collect();
    let naive = (p.iter().zip(&m).map(|(p, m)| (p - m) * (p - m)).sum::<f64>() / 500.0).sqrt();
    assert_eq!(rmse(&p, &m).unwrap(), naive);
}

#[test]
fn least_squares_recovers_coefficients_and_standard_errors() {
    // Exact data: exact coefficients.
    let n = 200;
    let x = DMatrix::from_fn(n, 3, |i, j| match j {
        0 => 1.0,
        1 => i as f64 / n as f64,
        _ => ((i as f64) * 0.1).sin(),
    });
    let y: Vec<f64> = (0..n).map(|i| 0.5 - 2.0 * x[(i, 1)] + 0.25 * x[(i, 2)]).collect();
    let f = least_squares(&x, &y).unwrap();
    for (c, w) in f.coef.iter().zip([0.5, -2.0, 0.25]) {
        assert!((c - w).abs() < 1e-12);
    }
    assert!(f.residual_rms < 1e-12);
    assert_eq!(f.dof, n - 3);
    // Straight line with +-e alternating noise: the slope's standard error is s / sqrt(Sxx).
    let m = 100;
    let xl = DMatrix::from_fn(m, 2, |i, j| if j == 0 { 1.0 } else { i as f64 });
    let yl: Vec<f64> = (0..m).map(|i| 1.0 + 0.1 * i as f64 + if i % 2 == 0 { 0.05 } else { -0.05 }).collect();
    let fl = least_squares(&xl, &yl).unwrap();
    let xm = (m as f64 - 1.0) / 2.0;
    let sxx: f64 = (0..m).map(|i| (i as f64 - xm).powi(2)).sum();
    let rss: f64 = (0..m).map(|i| (yl[i] - fl.coef[0] - fl.coef[1] * i as f64).powi(2)).sum();
    let s = (rss / (m - 2) as f64).sqrt();
    assert!((fl.std_err[1] - s / sxx.sqrt()).abs() < 1e-12 * (1.0 + s));
    // Orthogonal unit columns: condition 1. Duplicate columns: rank deficient.
    let o = DMatrix::from_fn(4, 2, |i, j| if i == j { 1.0 } else { 0.0 });
    assert!((least_squares(&o, &[1.0, 2.0, 0.0, 0.0]).unwrap().condition - 1.0).abs() < 1e-12);
    let d = DMatrix::from_fn(10, 2, |i, _| i as f64);
    assert!(least_squares(&d, &[0.0; 10]).is_err());
    assert!(least_squares(&o, &[1.0]).is_err());
    let z = DMatrix::from_fn(10, 2, |i, j| if j == 0 { i as f64 } else { 0.0 });
    assert!(least_squares(&z, &[0.0; 10]).is_err());
}

#[test]
fn sample_interval_survives_rounded_stamps_and_missing_rows() {
    use gyrodyn_replay::series::sample_interval;
    let round = |x: f64, d: i32| (x * 10f64.powi(d)).round() / 10f64.powi(d);
    // 62.5 Hz for 20 s from an odd start, stamps written with 4, 3 or 2 decimals.
    let exact: Vec<f64> = (0..1250).map(|i| 5.9681 + i as f64 * 0.016).collect();
    for d in [4, 3, 2] {
        let t: Vec<f64> = exact.iter().map(|&x| round(x, d)).collect();
        let dt = sample_interval(&t).unwrap();
        assert!((dt - 0.016).abs() < 1e-5, "{d} decimals: {dt}");
    }
    // Missing single rows, a run of ten and a 1 s gap count as whole intervals.
    let kept: Vec<f64> = exact
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 37 != 5 && !(400..410).contains(i) && !(800..862).contains(i))
        .map(|(_, &x)| x)
        .collect();
    assert!((sample_interval(&kept).unwrap() - 0.016).abs() < 1e-12);
    // Jitter of +-30 % of the interval on every stamp (steps of 0.4 to 1.6 intervals).
    let mut seed = 7u64;
    let mut jitter = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6 * 0.016
    };
    let shaky: Vec<f64> = exact.iter().map(|&x| x + jitter()).collect();
    assert!((sample_interval(&shaky).unwrap() - 0.016).abs() < 1e-5);
    // The Aurora's exact 25 ms stamps.
    let aurora: Vec<f64> = (0..1600).map(|i| round(i as f64 * 0.025, 3)).collect();
    assert!((sample_interval(&aurora).unwrap() - 0.025).abs() < 1e-12);
    assert_eq!(sample_interval(&[1.0]), None);
    assert_eq!(sample_interval(&[1.0, 1.0, 1.1]), None);
}

#[test]
fn stamps_too_coarse_for_their_interval_are_recognised() {
    use gyrodyn_replay::series::{coarse_stamps, sample_interval, stamp_resolution};
    // Stamps from an odd start (a clock's time of day), written with `decimals` decimals.
    let written = |hz: f64, decimals: i32| -> Vec<f64> {
        let q = 10f64.powi(decimals);
        (0..2000).map(|i| ((3605.96813 + i as f64 / hz) * q).round() / q).collect()
    };
    assert_eq!(stamp_resolution(&written(62.5, 4)), 1e-4);
    assert_eq!(stamp_resolution(&written(40.0, 3)), 1e-3);
    assert_eq!(stamp_resolution(&written(62.5, 2)), 1e-2);
    assert_eq!(stamp_resolution(&[0.5, 1.0, 2.0]), 0.1);
    // Warned: 80 Hz to 10 ms. Not: 62.5 Hz or 40 Hz to 10 ms (read right), 100 Hz to 10 ms (exact).
    let cases =
        [(62.5, 4, false), (40.0, 3, false), (62.5, 2, false), (80.0, 2, true), (40.0, 2, false), (100.0, 2, false)];
    for (hz, decimals, coarse) in cases {
        let t = written(hz, decimals);
        let note = coarse_stamps(&t, sample_interval(&t).unwrap());
        assert_eq!(note.is_some(), coarse, "{hz} Hz to {decimals} decimals: {note:?}");
    }
    // 80 Hz to 10 ms (steps of 10 and 20 ms) reads as 100 Hz with rows missing: the documented
    // limit, which the warning names.
    let t = written(80.0, 2);
    assert!((sample_interval(&t).unwrap() - 0.01).abs() < 1e-9);
    assert!(coarse_stamps(&t, 0.01).unwrap().contains("written to 0.01 s and 25 % of their steps"));
}

/// Edge inputs a library caller can pass give a value or an error, never a panic (helper-65): a
/// NaN time interpolates to NaN on both paths, `linear_at` takes only the pairs `t` and `v` both
/// have, a lag window of 1e300 s is too wide for the data, and the rms of nothing is +0.
#[test]
fn edge_inputs_give_values_or_errors_not_panics() {
    use gyrodyn_replay::metrics::rms;
    use gyrodyn_replay::series::linear_at;
    assert!(linear_at(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], f64::NAN).is_nan());
    assert_eq!(linear_at(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0], 0.5), 2.0);
    assert_eq!(linear_at(&[0.0, 1.0, 2.0], &[1.0], 1.5), 1.0);
    assert_eq!(linear_at(&[0.0, 1.0], &[1.0, 3.0, 5.0], 2.0), 3.0);
    assert!(linear_at(&[], &[1.0], 0.0).is_nan());
    // Times out of order or NaN are meaningless, but no panic (a NaN first time had panicked).
    let v = [0.0, 1.0, 2.0, 3.0];
    for t in [[f64::NAN, 10.0, 10.0, 20.0], [0.0, 5.0, 1.0, 2.0], [3.0, 2.0, 1.0, 0.0], [0.0, f64::NAN, f64::NAN, 1.0]]
    {
        for x in [-1.0, 0.5, 1.5, 5.0, 15.0, 25.0] {
            let y = linear_at(&t, &v, x);
            assert!(y.is_nan() || (-3.0..=6.0).contains(&y), "{t:?} at {x}: {y}");
        }
    }
    for interp in [Interp::Linear, Interp::Cubic] {
        for n in [3, 6] {
            let t: Vec<f64> = (0..n).map(f64::from).collect();
            let s = TimeSeries::new(t.clone(), t, Unit::Dimensionless).unwrap();
            let got = s.sample(&[f64::NAN, 1.5], interp).unwrap();
            assert!(got[0].is_nan() && (got[1] - 1.5).abs() < 1e-12, "{interp:?}, {n} samples: {got:?}");
        }
    }
    let flat = vec![0.0; 50];
    let e = estimate_lag(&flat, &flat, 10.0, 1e300).unwrap_err().to_string();
    assert!(
        e.contains(
            "50 samples are too few for a lag search within ±1.000e301 samples (±1.000e300 s), which needs 2.000e301"
        ),
        "{e}"
    );
    // More samples than a double holds (it had read "±inf samples": helper-67).
    let e = estimate_lag(&flat, &flat, 1e300, 1e300).unwrap_err().to_string();
    assert!(e.contains("within ±1.000e300 s, more samples each way than a double counts: use a smaller"), "{e}");
    let e = estimate_lag(&flat, &flat, 10.0, 3.0).unwrap_err().to_string();
    assert!(e.contains("within ±30 samples (±3 s), which needs 63"), "{e}");
    assert!(rms(&[]).to_bits() == 0.0f64.to_bits());
}
