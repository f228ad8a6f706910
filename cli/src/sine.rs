//! `gyrodyn sine`: a planned exercise as a motion file — sinusoidal coordinates (each a sum of
//! sines when given several times) with their exact rates and accelerations, for `replay
//! --derivatives none` and `size` (no smoothing, no start-up at the ends).

use crate::Failure;
use crate::numbers::plain;
use std::fmt::Write as _;

/// The most samples one motion file may have.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The fewest samples per period of a sine that pass without a warning: between samples the free
/// integration interpolates the motion, its accelerations linearly.
pub const MIN_SAMPLES_PER_PERIOD: f64 = 20.0;

/// One `--sine NAME=AMPLITUDE,FREQUENCY[,PHASE]` term.
struct Sine {
    name: String,
    amplitude: f64,
    /// As typed (Hz), for messages.
    frequency: f64,
    phase: f64,
}

impl Sine {
    /// The angular frequency (rad/s).
    fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency
    }
}

fn parse(arg: &str) -> Result<Sine, Failure> {
    let bad = |why: &str| {
        Failure::input(format!(
            "error: --sine `{arg}`: {why}; expected NAME=AMPLITUDE,FREQUENCY[,PHASE], e.g. --sine phi=0.3,0.5 (0.3 rad at 0.5 Hz; PHASE in degrees)"
        ))
    };
    let (name, rest) = arg.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let name = name.trim();
    if !gyrodyn_deriver::spec::is_identifier(name) {
        return Err(bad(&format!("`{name}` is not a coordinate name")));
    }
    if name == "time" {
        return Err(bad("`time` is the file's time column, not a coordinate"));
    }
    if let Some(c) = name.strip_suffix("_ddot").or_else(|| name.strip_suffix("_dot")) {
        return Err(bad(&format!(
            "`{name}` is a column the sine of `{c}` writes itself (its exact rates); give the coordinate, `{c}`"
        )));
    }
    let nums: Vec<&str> = rest.split(',').map(str::trim).collect();
    if !(2..=3).contains(&nums.len()) {
        return Err(bad(&format!("{} number(s) after `=`", nums.len())));
    }
    let num = |s: &str, what: &str| -> Result<f64, Failure> {
        let x: f64 = s.parse().map_err(|_| bad(&format!("the {what} `{s}` is not a number")))?;
        if x.is_finite() { Ok(x) } else { Err(bad(&format!("the {what} must be finite"))) }
    };
    let amplitude = num(nums[0], "amplitude")?;
    let frequency = num(nums[1], "frequency")?;
    if frequency <= 0.0 {
        return Err(bad("the frequency (Hz) must be positive"));
    }
    let phase = if nums.len() == 3 { num(nums[2], "phase")?.to_radians() } else { 0.0 };
    Ok(Sine { name: name.to_string(), amplitude, frequency, phase })
}

/// The motion file: `time` from 0 to `duration` s at `rate` Hz, and per coordinate the sum of
/// its `--sine` terms `A sin(w t + p)`, its rate and its acceleration (SI: rad or m).
pub fn sine(sines: &[String], duration: f64, rate: f64) -> Result<String, Failure> {
    if sines.is_empty() {
        return Err(Failure::input("error: give at least one --sine NAME=AMPLITUDE,FREQUENCY"));
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Failure::input(format!(
            "error: --duration {}: must be a positive number of seconds",
            plain(duration)
        )));
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Failure::input(format!("error: --rate {}: must be a positive sampling rate (Hz)", plain(rate))));
    }
    let n = (duration * rate * (1.0 + 1e-12)).floor() + 1.0;
    if n > MAX_SAMPLES as f64 {
        return Err(Failure::limit(format!(
            "error: --duration {} at --rate {} is {} samples: at most {MAX_SAMPLES}; shorten --duration or lower --rate",
            plain(duration),
            plain(rate),
            // (The count itself while it is one: `1.000e7` had read as the limit.)
            if n < 1e16 { format!("{n}") } else { crate::numbers::sig4(n) }
        )));
    }
    let terms = sines.iter().map(|a| parse(a)).collect::<Result<Vec<_>, _>>()?;
    for (t, arg) in terms.iter().zip(sines) {
        let per_period = rate / t.frequency;
        if per_period <= 2.0 {
            return Err(Failure::input(format!(
                "error: --sine `{arg}`: {} Hz is at or above half the sampling rate (--rate {}: {} Hz): the samples cannot show it (it aliases to a slower motion); raise --rate above {}",
                crate::numbers::plain(t.frequency),
                plain(rate),
                crate::numbers::plain(rate / 2.0),
                crate::numbers::sig4(2.0 * t.frequency)
            )));
        }
        if per_period < MIN_SAMPLES_PER_PERIOD {
            eprintln!(
                "warning: --sine `{arg}`: {} samples per period at --rate {}: `replay --free` and `size` interpolate the motion between samples (positions by cubic Hermite, accelerations linearly), which this coarse a sampling makes approximate; give --rate {} or more",
                crate::numbers::sig4(per_period),
                plain(rate),
                crate::numbers::sig4(MIN_SAMPLES_PER_PERIOD * t.frequency)
            );
        }
    }
    // The coordinates in order of first appearance, each with its terms (a sum of sines).
    let mut coords: Vec<(&str, Vec<&Sine>)> = Vec::new();
    for t in &terms {
        match coords.iter_mut().find(|(n, _)| *n == t.name) {
            Some((_, ts)) => ts.push(t),
            None => coords.push((&t.name, vec![t])),
        }
    }
    // Every value is bounded by the sum of its terms' amplitudes (times w, times w^2): finite
    // bounds, finite file.
    for (name, ts) in &coords {
        let bound = |k: i32| ts.iter().map(|t| t.amplitude.abs() * t.omega().powi(k)).sum::<f64>();
        if let Some((k, suffix)) =
            [(0, ""), (1, "_dot"), (2, "_ddot")].into_iter().find(|(k, _)| !bound(*k).is_finite())
        {
            let args: Vec<&str> =
                sines.iter().zip(&terms).filter(|(_, t)| t.name == *name).map(|(a, _)| a.as_str()).collect();
            let what = match k {
                0 => "(the sum of its amplitudes) is too large for 64-bit floats: lower the amplitudes".to_string(),
                _ => format!(
                    "(amplitude times (2 pi frequency)^{k}, summed) is too large for 64-bit floats: lower the amplitude or the frequency"
                ),
            };
            return Err(Failure::input(format!(
                "error: --sine `{}`: `{name}{suffix}` {what}",
                args.join("` --sine `")
            )));
        }
    }
    let mut s = String::from("time");
    for (name, _) in &coords {
        let _ = write!(s, ",{name},{name}_dot,{name}_ddot");
    }
    s.push('\n');
    for i in 0..n as usize {
        let time = i as f64 / rate;
        s += &crate::numbers::cell(time);
        for (_, ts) in &coords {
            let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
            for t in ts {
                let omega = t.omega();
                let (sn, cs) = (omega * time + t.phase).sin_cos();
                q += t.amplitude * sn;
                qd += t.amplitude * omega * cs;
                qdd -= t.amplitude * omega * omega * sn;
            }
            // (`+ 0.0`: no `-0` in the file.)
            let _ = write!(s, ",{:.16e},{:.16e},{:.16e}", q + 0.0, qd + 0.0, qdd + 0.0);
        }
        s.push('\n');
    }
    Ok(s)
}
