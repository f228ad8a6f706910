//! `gyrodyn sine`: a planned exercise as a motion file — sinusoidal coordinates with their exact
//! rates and accelerations, for `replay --derivatives none` and `size` (no smoothing, no start-up
//! at the ends).

use crate::Failure;
use std::fmt::Write as _;

/// The most samples one motion file may have.
pub const MAX_SAMPLES: usize = 10_000_000;

/// One `--sine NAME=AMPLITUDE,FREQUENCY[,PHASE]` term.
struct Sine {
    name: String,
    amplitude: f64,
    omega: f64,
    phase: f64,
}

fn parse(arg: &str) -> Result<Sine, Failure> {
    let bad = |why: &str| {
        Failure::input(format!(
            "error: --sine `{arg}`: {why}; expected NAME=AMPLITUDE,FREQUENCY[,PHASE], e.g. --sine phi=0.3,0.5 (0.3 rad at 0.5 Hz; PHASE in degrees)"
        ))
    };
    let (name, rest) = arg.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let name = name.trim();
    let ok_name = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok_name {
        return Err(bad(&format!("`{name}` is not a coordinate name")));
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
    Ok(Sine { name: name.to_string(), amplitude, omega: 2.0 * std::f64::consts::PI * frequency, phase })
}

/// The motion file: `time` from 0 to `duration` s at `rate` Hz, and per `--sine` its
/// coordinate `A sin(w t + p)`, rate and acceleration (SI: rad or m).
pub fn sine(sines: &[String], duration: f64, rate: f64) -> Result<String, Failure> {
    if sines.is_empty() {
        return Err(Failure::input("error: give at least one --sine NAME=AMPLITUDE,FREQUENCY"));
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Failure::input(format!("error: --duration {duration}: must be a positive number of seconds")));
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Failure::input(format!("error: --rate {rate}: must be a positive sampling rate (Hz)")));
    }
    let n = (duration * rate * (1.0 + 1e-12)).floor() + 1.0;
    if n > MAX_SAMPLES as f64 {
        return Err(Failure::input(format!(
            "error: --duration {duration} at --rate {rate} is {n} samples: at most {MAX_SAMPLES}"
        )));
    }
    let terms = sines.iter().map(|a| parse(a)).collect::<Result<Vec<_>, _>>()?;
    if let Some((i, t)) = terms.iter().enumerate().find(|(i, t)| terms[..*i].iter().any(|u| u.name == t.name)) {
        return Err(Failure::input(format!("error: --sine `{}`: `{}` is given twice", sines[i], t.name)));
    }
    let mut s = String::from("time");
    for t in &terms {
        let _ = write!(s, ",{0},{0}_dot,{0}_ddot", t.name);
    }
    s.push('\n');
    for i in 0..n as usize {
        let time = i as f64 / rate;
        s += &time.to_string();
        for t in &terms {
            let (sn, cs) = (t.omega * time + t.phase).sin_cos();
            // (`+ 0.0`: no `-0` in the file.)
            let (q, qd, qdd) =
                (t.amplitude * sn + 0.0, t.amplitude * t.omega * cs + 0.0, -t.amplitude * t.omega * t.omega * sn + 0.0);
            let _ = write!(s, ",{q:.16e},{qd:.16e},{qdd:.16e}");
        }
        s.push('\n');
    }
    Ok(s)
}
