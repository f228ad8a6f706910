//! Tests of `gyrodyn_replay::signal`: Butterworth design and zero-phase filtering against
//! scipy.signal reference values, synthetic signals with known answers, Savitzky–Golay and
//! central differences on polynomials.

#[path = "reference/scipy.rs"]
#[allow(dead_code)]
mod scipy;

use gyrodyn_replay::signal::{
    butter_lowpass, derivative, first_order_lag, lowpass_zero_phase, savgol_filter, savgol_weights, second_derivative,
};

/// The input of the scipy reference vectors.
fn input() -> Vec<f64> {
    (0..60)
        .map(|i| {
            let t = i as f64 / 40.0;
            (2.0 * std::f64::consts::PI * 0.7 * t).sin() + 0.5 * (2.0 * std::f64::consts::PI * 6.0 * t).cos() + 0.3 * t
        })
        .collect()
}

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * (1.0 + w.abs()), "{what}[{i}]: got {g}, scipy {w}");
    }
}

#[test]
fn butterworth_sections_match_scipy() {
    for (order, fc, fs, want) in scipy::BUTTER_SOS {
        let sos = butter_lowpass(order, fc, fs).unwrap();
        assert_eq!(sos.sections.len(), want.len(), "order {order}: section count");
        for (k, (s, w)) in sos.sections.iter().zip(want).enumerate() {
            assert_close(s, w, 1e-11, &format!("butter({order}, {fc}, fs={fs}) section {k}"));
        }
    }
}

#[test]
fn butterworth_gain_is_one_at_dc_and_half_power_at_cutoff() {
    for order in [1, 2, 3, 6, 9] {
        let sos = butter_lowpass(order, 3.0, 40.0).unwrap();
        assert!((sos.gain(0.0, 40.0) - 1.0).abs() < 1e-12);
        assert!((sos.gain(3.0, 40.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-10, "order {order}");
        assert!(sos.gain(19.9, 40.0) < 0.02, "order {order}");
    }
}

#[test]
fn filtfilt_matches_scipy_sosfiltfilt() {
    let x = input();
    let y4 = butter_lowpass(4, 4.0, 40.0).unwrap().filtfilt(&x).unwrap();
    assert_close(&y4, &scipy::FILTFILT_BUTTER4_4HZ, 1e-11, "sosfiltfilt order 4");
    // Odd order: a first-order section and a shorter default padding.
    let y3 = butter_lowpass(3, 5.0, 40.0).unwrap().filtfilt(&x).unwrap();
    assert_close(&y3, &scipy::FILTFILT_BUTTER3_5HZ, 1e-11, "sosfiltfilt order 3");
}

#[test]
fn causal_filter_matches_scipy_sosfilt() {
    let x = input();
    let y = butter_lowpass(4, 4.0, 40.0).unwrap().filter(&x);
    assert_close(&y[..10], &scipy::SOSFILT_BUTTER4_4HZ_HEAD, 1e-12, "sosfilt");
}

#[test]
fn default_padding_is_scipys() {
    assert_eq!(butter_lowpass(6, 2.0, 62.5).unwrap().default_padlen(), 21);
    assert_eq!(butter_lowpass(3, 5.0, 40.0).unwrap().default_padlen(), 12);
    assert_eq!(butter_lowpass(1, 5.0, 40.0).unwrap().default_padlen(), 6);
}

#[test]
fn sine_through_zero_phase_filter_keeps_phase_and_has_squared_gain() {
    let fs = 40.0;
    let sos = butter_lowpass(6, 4.0, fs).unwrap();
    for f in [0.5, 3.0, 4.0, 5.0] {
        let x: Vec<f64> = (0..4000).map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin()).collect();
        let y = sos.filtfilt(&x).unwrap();
        let g = sos.gain(f, fs).powi(2);
        // Away from the ends the output is exactly g times the input: zero phase.
        for i in 1000..3000 {
            assert!((y[i] - g * x[i]).abs() < 2e-4, "f = {f} Hz at {i}: {} vs {}", y[i], g * x[i]);
        }
    }
    // At the cutoff the zero-phase gain is 1/2 (-6 dB).
    assert!((sos.gain(4.0, fs).powi(2) - 0.5).abs() < 1e-10);
}

#[test]
fn constant_and_ramp_pass_without_edge_transient() {
    let sos = butter_lowpass(6, 2.0, 62.5).unwrap();
    let c = vec![3.25; 200];
    let y = sos.filtfilt(&c).unwrap();
    assert!(y.iter().all(|v| (v - 3.25).abs() < 1e-10));
    let r: Vec<f64> = (0..200).map(|i| 0.1 + 0.02 * i as f64).collect();
    let y = sos.filtfilt(&r).unwrap();
    // The odd extension continues the ramp, but the steady state is that of a constant, so a
    // small start-up transient reaches into the signal, exactly as in scipy (sosfiltfilt of this
    // ramp with scipy.signal 1.17.1: at most 1.03e-3 over indices 60..140 and 0.0211 overall).
    for (a, b) in y.iter().zip(&r).skip(60).take(80) {
        assert!((a - b).abs() < 1.1e-3, "{a} vs {b}");
    }
    let worst = y.iter().zip(&r).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!((worst - 0.02109).abs() < 1e-4, "{worst}");
}

#[test]
fn short_signals_shorten_the_padding_and_tiny_ones_fail() {
    let sos = butter_lowpass(6, 2.0, 62.5).unwrap();
    let y = sos.filtfilt(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    assert_eq!(y.len(), 5);
    assert!(y.iter().all(|v| v.is_finite()));
    // Two samples are the fewest it takes (the padding shrinks to one sample): a constant pair
    // comes through as it is, the filter starting in its steady state.
    let y = sos.filtfilt(&[2.5, 2.5]).unwrap();
    assert!(y.iter().all(|v| (v - 2.5).abs() < 1e-12), "{y:?}");
    assert!(sos.filtfilt(&[1.0, 2.0]).unwrap().iter().all(|v| v.is_finite()));
    assert!(sos.filtfilt(&[1.0]).is_err());
    assert!(sos.filtfilt(&[]).is_err());
    assert!(sos.filtfilt(&[1.0, f64::NAN, 2.0]).is_err());
}

#[test]
fn invalid_designs_are_errors() {
    assert!(butter_lowpass(0, 2.0, 40.0).is_err());
    assert!(butter_lowpass(4, 20.0, 40.0).is_err());
    assert!(butter_lowpass(4, 0.0, 40.0).is_err());
    assert!(butter_lowpass(4, 2.0, f64::NAN).is_err());
    assert!(lowpass_zero_phase(&[1.0; 10], 4, 25.0, 40.0).is_err());
}

#[test]
fn savitzky_golay_matches_scipy() {
    let x = input();
    let s0 = savgol_filter(&x[..20], 7, 3, 0, 0.025).unwrap();
    assert_close(&s0, &scipy::SAVGOL_7_3, 1e-10, "savgol smoothing");
    let s1 = savgol_filter(&x[..20], 7, 3, 1, 0.025).unwrap();
    assert_close(&s1, &scipy::SAVGOL_7_3_D1, 1e-10, "savgol first derivative");
    let s2 = savgol_filter(&x[..20], 9, 4, 2, 0.025).unwrap();
    assert_close(&s2, &scipy::SAVGOL_9_4_D2, 1e-9, "savgol second derivative");
}

#[test]
fn savitzky_golay_is_exact_on_polynomials() {
    let dt = 0.025;
    let p = |t: f64| 1.0 - 2.0 * t + 3.0 * t * t - 0.5 * t * t * t;
    let dp = |t: f64| -2.0 + 6.0 * t - 1.5 * t * t;
    let ddp = |t: f64| 6.0 - 3.0 * t;
    let x: Vec<f64> = (0..50).map(|i| p(i as f64 * dt)).collect();
    let s = savgol_filter(&x, 9, 3, 0, dt).unwrap();
    let d = savgol_filter(&x, 9, 3, 1, dt).unwrap();
    let dd = savgol_filter(&x, 9, 3, 2, dt).unwrap();
    for i in 0..50 {
        let t = i as f64 * dt;
        assert!((s[i] - p(t)).abs() < 1e-10);
        assert!((d[i] - dp(t)).abs() < 1e-8, "{i}: {} vs {}", d[i], dp(t));
        assert!((dd[i] - ddp(t)).abs() < 1e-6, "{i}: {} vs {}", dd[i], ddp(t));
    }
    let w = savgol_weights(7, 2, 0, 1.0).unwrap();
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(savgol_filter(&x, 8, 3, 0, dt).is_err());
    assert!(savgol_filter(&x, 5, 5, 0, dt).is_err());
    assert!(savgol_filter(&x[..5], 7, 3, 0, dt).is_err());
}

/// High orders stay usable (SVD on centred, scaled offsets at the edges as in the interior), and
/// an order too high to recover its own polynomials is refused instead of returning wrong weights.
#[test]
fn savitzky_golay_high_orders_are_exact_or_refused() {
    // A degree-16 polynomial in t on [-1, 1], sampled at 301 points, through a 101-sample window
    // of order 16: smoothing returns it, the first derivative its derivative, edges included.
    let n = 301;
    let dt = 2.0 / (n - 1) as f64;
    let c: Vec<f64> = (0..=16).map(|j| if j % 3 == 0 { 1.0 } else { -0.5 } / (j + 1) as f64).collect();
    let p = |t: f64| c.iter().rev().fold(0.0, |a, cj| a * t + cj);
    let dp = |t: f64| (1..=16).rev().fold(0.0, |a, j| a * t + j as f64 * c[j]);
    let x: Vec<f64> = (0..n).map(|i| p(-1.0 + i as f64 * dt)).collect();
    let s = savgol_filter(&x, 101, 16, 0, dt).unwrap();
    let d = savgol_filter(&x, 101, 16, 1, dt).unwrap();
    for i in 0..n {
        let t = -1.0 + i as f64 * dt;
        assert!((s[i] - p(t)).abs() < 1e-8, "{i}: {} vs {}", s[i], p(t));
        assert!((d[i] - dp(t)).abs() < 1e-5, "{i}: {} vs {}", d[i], dp(t));
    }
    let e = savgol_filter(&x, 99, 30, 0, dt).unwrap_err().to_string();
    assert!(e.contains("order 30 over 99 samples is numerically singular"), "{e}");
    // Orders beyond any sound fit, and windows beyond what the fitter should hold, are refused
    // before the fitter is built (usize::MAX had overflowed its allocation: helper-65).
    let e = savgol_filter(&x, 99, 60, 0, dt).unwrap_err().to_string();
    assert!(e.contains("order 60 is above 32, beyond any fit that is numerically sound"), "{e}");
    let e = savgol_weights(usize::MAX, 2, 0, 1.0).unwrap_err().to_string();
    assert!(e.contains("is longer than 100001 samples"), "{e}");
}

/// A cutoff so far below the sample rate that the sections lose their precision is refused.
#[test]
fn butterworth_refuses_cutoffs_it_cannot_represent() {
    assert!(butter_lowpass(6, 1e-4, 40.0).is_ok());
    let e = butter_lowpass(6, 1e-6, 40.0).unwrap_err().to_string();
    assert!(e.contains("too low for order 6") && e.contains("DC gain"), "{e}");
    // Within rounding of fs/2 (a file's rate measured as 100.000000001 Hz, cutoff 50 Hz).
    let e = butter_lowpass(6, 50.0, 100.0 * (1.0 + 1e-12)).unwrap_err().to_string();
    assert!(e.contains("too close to fs/2 = 50 Hz for order 6"), "{e}");
}

#[test]
fn central_differences_are_exact_on_polynomials() {
    let dt = 0.1;
    let x: Vec<f64> = (0..20).map(|i| 2.0 + 0.5 * i as f64 * dt - 1.5 * (i as f64 * dt).powi(2)).collect();
    let d = derivative(&x, dt).unwrap();
    for (i, v) in d.iter().enumerate() {
        let t = i as f64 * dt;
        assert!((v - (0.5 - 3.0 * t)).abs() < 1e-10, "{i}: {v}");
    }
    let c: Vec<f64> = (0..20).map(|i| (i as f64 * dt).powi(3) - (i as f64 * dt)).collect();
    let dd = second_derivative(&c, dt).unwrap();
    for (i, v) in dd.iter().enumerate() {
        assert!((v - 6.0 * i as f64 * dt).abs() < 1e-9, "{i}: {v}");
    }
    // The derivative applied twice is exact for quadratics away from the ends.
    let d2 = derivative(&d, dt).unwrap();
    assert!(d2[2..18].iter().all(|v| (v + 3.0).abs() < 1e-9));
    assert!(derivative(&[1.0, 2.0], dt).is_err());
    assert!(second_derivative(&[1.0, 2.0, 3.0], dt).is_err());
    assert!(derivative(&x, 0.0).is_err());
}

#[test]
fn first_order_lag_follows_the_differential_equation() {
    // A step from rest at the first sample after t = 0: exactly 1 - exp(-t / tau) at every sample.
    let (dt, tau) = (0.025, 1.0);
    let step: Vec<f64> = (0..200).map(|i| if i == 0 { 0.0 } else { 1.0 }).collect();
    let y = first_order_lag(&step, dt, tau).unwrap();
    for (i, v) in y.iter().enumerate() {
        let want = 1.0 - (-(i as f64) * dt / tau).exp();
        assert!((v - want).abs() < 1e-12, "step response at sample {i}: {v}, want {want}");
    }
    // A sine from rest against the closed-form solution of tau y' + y = sin(w t), y(0) = 0:
    // (sin wt - w tau cos wt + w tau exp(-t / tau)) / (1 + (w tau)^2); the held input costs O(dt)
    // (it leads by half a sample: 7.6e-5 here; the step response above pins the exact form).
    let (dt, tau, w) = (1e-4, 0.7, 2.0 * std::f64::consts::PI * 1.3);
    let x: Vec<f64> = (0..60_000).map(|i| (w * i as f64 * dt).sin()).collect();
    let y = first_order_lag(&x, dt, tau).unwrap();
    let wt = w * tau;
    let mut worst = 0.0f64;
    for (i, v) in y.iter().enumerate() {
        let t = i as f64 * dt;
        let want = ((w * t).sin() - wt * (w * t).cos() + wt * (-t / tau).exp()) / (1.0 + wt * wt);
        worst = worst.max((v - want).abs());
    }
    assert!(worst < 1e-4, "sine response off the closed form by {worst}");
    assert!(worst > 0.0, "the discrete lag cannot equal the continuous one exactly");
    // A constant passes unchanged, one sample or none are taken as they are (as documented);
    // bad time constants are refused.
    assert_eq!(first_order_lag(&[2.5], dt, tau).unwrap(), [2.5]);
    assert!(first_order_lag(&[], dt, tau).unwrap().is_empty());
    assert!(first_order_lag(&[0.3; 50], dt, tau).unwrap().iter().all(|v| (v - 0.3).abs() < 1e-15));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = first_order_lag(&x, dt, bad).unwrap_err().to_string();
        assert!(e.contains("time constant must be positive"), "{e}");
    }
}

/// The start-up `startup_s` gives: beyond it from each end, a zero-phase Butterworth's output is
/// its steady-state response (each sine scaled by the squared gain) to 1.5e-4 of the range at
/// every order from 1 to 24 (measured: 1.2e-4 at order 6, where the rule is set, 2e-5 to 8e-5
/// above, less below); the 4 periods of the cutoff that order 6 needs leave 4e-3 at order 20
/// (helper-68: they had put a derived acceleration 15 % of its range off).
#[test]
fn the_start_up_grows_with_the_order_as_startup_s_says() {
    use gyrodyn_replay::signal::startup_s;
    let (fs, cutoff) = (100.0, 0.5);
    let n = 20_000; // 200 s
    let sines = [(0.3, 0.1, 0.0), (0.2, 0.15, 1.0)];
    let at = |i: usize, gain: &dyn Fn(f64) -> f64| {
        let t = i as f64 / fs;
        sines.iter().map(|&(a, f, p)| a * gain(f) * (std::f64::consts::TAU * f * t + p).sin()).sum::<f64>()
    };
    let x: Vec<f64> = (0..n).map(|i| at(i, &|_| 1.0)).collect();
    let range = x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min);
    for order in 1..=24 {
        let sos = butter_lowpass(order, cutoff, fs).unwrap();
        let y = sos.filtfilt(&x).unwrap();
        let steady = |i: usize| at(i, &|f| sos.gain(f, fs).powi(2));
        let off_beyond = |edge: f64| {
            let k = (edge * fs).ceil() as usize;
            (k..n - k).map(|i| (y[i] - steady(i)).abs()).fold(0.0, f64::max) / range
        };
        let edge = startup_s(order, cutoff);
        let off = off_beyond(edge);
        assert!(off < 1.5e-4, "order {order}: {off:e} of the range beyond {edge} s");
        if order <= 6 {
            assert_eq!(edge, 4.0 / cutoff);
        }
        if order == 20 {
            let early = off_beyond(4.0 / cutoff);
            assert!(early > 10.0 * off && early > 1e-4, "order 20 at 4 / cutoff: {early:e} against {off:e}");
        }
    }
}
