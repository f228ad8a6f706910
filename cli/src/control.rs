//! Control laws on `--free` coordinates (`gyrodyn replay`, `gyrodyn size`): `--control
//! alpha=EXPR` drives a free coordinate with the torque (or force) `EXPR` of the state, in SI,
//! instead of none — a motor on a gimbal running a feedback law (a control-moment gyroscope),
//! the thesis's future work on an actively controlled precession. `--start alpha=Q[,QD]` starts a
//! free coordinate from a given state instead of at rest at 0.
//!
//! `EXPR` is a polynomial expression (`+ - * / ^`, numbers, parentheses) in the coordinates'
//! positions (`alpha`: rad or m), their rates (`phi_dot`), the spec's parameters (their values
//! after `--params`, in SI) and the `--gain`s: division by numbers only, each `^` a whole power up to 8, no
//! functions, `pi` or angle units; an acceleration would make the law implicit and is refused.
//! While a controlled coordinate is held at a stop its law sees its rate as 0.
//! `--gain K=V` declares a gain the laws use by name, a parameter of the laws alone (`size` sweeps
//! it as a spec parameter). `--control-limit alpha=TAU` saturates the law at `±TAU` (a motor's
//! torque limit). The law is
//! evaluated at every stage of every integration step, and a step in which a saturating law
//! enters or leaves its limit is split there (the kink located by bisection: `free.rs`); a
//! controlled coordinate's `tau_` column is
//! then the torque on its joint, the law's plus, while it is held at a stop, the stop's.

use crate::Failure;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::poly::{Poly, Var, VarKind};

/// The flags of how free coordinates are driven and where they start, shared by `replay` and
/// `size`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ControlArgs {
    /// With --free: drive free coordinate C with the torque (N m; N for a translation) EXPR, a
    /// polynomial in the coordinates (rad, m), their rates (`C_dot`), the spec's parameters and
    /// the --gains, in SI: e.g. `alpha=-0.05*alpha-0.002*alpha_dot+0.01*phi_dot`. Repeat for several.
    #[arg(long, value_name = "C=EXPR", allow_hyphen_values = true)]
    pub control: Vec<String>,
    /// With --control: saturate C's control law at ±TAU (a motor's torque limit, N m or N).
    #[arg(long, value_name = "C=TAU")]
    pub control_limit: Vec<String>,
    /// With --free: start free coordinate C at Q (rad or m, SI) with rate QD (default 0; a
    /// wheel's default is its nominal rate) instead of at rest at 0, e.g. at its spring's rest.
    #[arg(long, value_name = "C=Q[,QD]", allow_hyphen_values = true)]
    pub start: Vec<String>,
    /// With --control: a gain NAME=V (SI) the laws use by name, as a spec parameter (`size` can
    /// --sweep or --design it), e.g. `--gain c=1.5 --control "alpha=-0.05*(alpha_dot -
    /// c*phi_dot)"`. Repeat for several.
    #[arg(long, value_name = "NAME=V", allow_hyphen_values = true)]
    pub gain: Vec<String>,
}

/// How [`Control::torques`] takes the laws' `--control-limit`s.
#[derive(Clone, Copy, Debug)]
pub enum Saturation<'a> {
    /// Each law saturated at its limit: the torque applied.
    Clamped,
    /// Each law's linear part, its limit left out (its gain, for the step size).
    Linear,
    /// Each saturating law on one side of its kinks, `sides[k]` for the `k`-th of them (as
    /// [`Control::regimes`] gives): at its lower or upper limit (−1, +1) or linear (0) whatever
    /// the state. The smooth branch an implicit step's Jacobian is differenced on: a law's band
    /// can be narrower than the differences (a high gain, a small limit), which would straddle it.
    Frozen(&'a [i8]),
}

/// One law: the free coordinate it drives, its polynomial, its saturation, and its text.
#[derive(Clone, Debug)]
struct Law {
    coord: usize,
    poly: Poly,
    limit: Option<f64>,
    text: String,
}

/// How a run's free coordinates are driven and where they start: the control laws, with the
/// parameter values they are evaluated at, and the `--start` states.
#[derive(Clone, Debug, Default)]
pub struct Control {
    laws: Vec<Law>,
    /// The spec's parameter values, then the `--gain` values (a gain is a parameter of the laws
    /// numbered after the spec's).
    values: Vec<f64>,
    /// The `--gain` names, in order.
    gains: Vec<String>,
    /// `(coordinate, q, qd)` of each `--start`.
    starts: Vec<(usize, f64, Option<f64>)>,
}

impl Control {
    /// Reads `--control`, `--control-limit` and `--start` for the free coordinates `free` of
    /// `out`'s model, with the parameter values `values` (SI). An error names the flag and its
    /// argument.
    pub fn parse(args: &ControlArgs, out: &Output, values: &[f64], free: &[usize]) -> Result<Control, Failure> {
        let m = &out.derivation.model;
        let coord_of = |flag: &str, arg: &str, name: &str| -> Result<usize, Failure> {
            let Some(i) = m.coords.iter().position(|c| c.name == name) else {
                let names: Vec<&str> = m.coords.iter().map(|c| c.name.as_str()).collect();
                return Err(Failure::input(format!(
                    "error: {flag} `{arg}`: `{name}` is not a coordinate of the spec (its coordinates: {})",
                    names.join(", ")
                )));
            };
            if !free.contains(&i) {
                let why = if flag == "--start" {
                    format!(
                        "a start is a free coordinate's (give --free {name}); a prescribed one follows the motion file"
                    )
                } else {
                    format!(
                        "a law drives a free coordinate (give --free {name}), a prescribed one's torque is what the run computes"
                    )
                };
                return Err(Failure::input(format!("error: {flag} `{arg}`: `{name}` is not --free; {why}")));
            }
            Ok(i)
        };
        let split = |flag: &str, arg: &str| -> Result<(String, String), Failure> {
            let form = match flag {
                "--control" => "C=EXPR (a free coordinate, `=`, its law)",
                "--start" => "C=Q or C=Q,QD (a free coordinate, `=`, its starting position and rate)",
                _ => "C=TAU (a free coordinate, `=`, the largest |torque| of its law)",
            };
            match arg.split_once('=') {
                Some((n, e)) if !n.trim().is_empty() && !e.trim().is_empty() => {
                    Ok((n.trim().to_string(), e.trim().to_string()))
                }
                _ => Err(Failure::input(format!("error: {flag} `{arg}`: expected {form}"))),
            }
        };
        let mut gains: Vec<String> = Vec::new();
        let mut gain_values: Vec<f64> = Vec::new();
        let mut gain_args: Vec<&str> = Vec::new();
        for arg in &args.gain {
            let Some((name, v)) = arg.split_once('=').map(|(n, v)| (n.trim(), v.trim())) else {
                return Err(Failure::input(format!(
                    "error: --gain `{arg}`: expected NAME=V (a gain's name, `=`, its value in SI)"
                )));
            };
            let clash = m.coords.iter().find(|c| {
                [c.name.clone(), format!("{}_dot", c.name), format!("{}_ddot", c.name)].contains(&name.to_string())
            });
            let why = if !gyrodyn_deriver::spec::is_identifier(name) {
                Some("a gain's name is a letter or `_` followed by letters, digits and `_`".to_string())
            } else if let Some(c) = clash {
                Some(format!("`{name}` is coordinate `{}`'s", c.name))
            } else if m.param_index(name).is_some() {
                Some(format!(
                    "`{name}` is a parameter of the spec already (a law uses it by name; --params or, in `size`, --sweep sets it)"
                ))
            } else if out.equations.groups.iter().any(|g| g.name == name) {
                Some(format!("`{name}` is a constant group of the equations (a law uses parameters, not groups)"))
            } else if ["t", "time", "pi"].contains(&name) {
                Some(format!("`{name}` is reserved"))
            } else if gains.iter().any(|g| g == name) {
                Some(format!("`{name}` is given twice"))
            } else {
                None
            };
            if let Some(why) = why {
                return Err(Failure::input(format!("error: --gain `{arg}`: {why}")));
            }
            gain_values.push(crate::states::override_number("--gain", arg, v)?);
            gains.push(name.to_string());
            gain_args.push(arg.as_str());
        }
        let mut laws: Vec<Law> = Vec::new();
        for arg in &args.control {
            let (name, text) = split("--control", arg)?;
            let coord = coord_of("--control", arg, &name)?;
            if laws.iter().any(|l| l.coord == coord) {
                return Err(Failure::input(format!("error: --control `{arg}`: `{name}` has a law already")));
            }
            let poly =
                law_poly(out, &gains, &text).map_err(|e| Failure::input(format!("error: --control `{arg}`: {e}")))?;
            laws.push(Law { coord, poly, limit: None, text });
        }
        let n = m.params.len();
        for (k, g) in gain_args.iter().enumerate() {
            if !laws.iter().any(|l| l.poly.vars().contains(&Var::param(n + k))) {
                return Err(Failure::input(format!(
                    "error: --gain `{g}`: no --control law uses it{}",
                    if laws.is_empty() { " (there is no --control law)" } else { "" }
                )));
            }
        }
        for arg in &args.control_limit {
            let (name, text) = split("--control-limit", arg)?;
            let coord = coord_of("--control-limit", arg, &name)?;
            let Some(law) = laws.iter_mut().find(|l| l.coord == coord) else {
                return Err(Failure::input(format!(
                    "error: --control-limit `{arg}`: `{name}` has no --control law to limit"
                )));
            };
            if law.limit.is_some() {
                return Err(Failure::input(format!("error: --control-limit `{arg}`: `{name}` is limited twice")));
            }
            let v = crate::states::override_number("--control-limit", arg, &text)?;
            if v <= 0.0 {
                return Err(Failure::input(format!(
                    "error: --control-limit `{arg}`: the limit is a largest |torque|, so positive"
                )));
            }
            law.limit = Some(v);
        }
        let mut starts: Vec<(usize, f64, Option<f64>)> = Vec::new();
        for arg in &args.start {
            let (name, text) = split("--start", arg)?;
            let coord = coord_of("--start", arg, &name)?;
            if starts.iter().any(|s| s.0 == coord) {
                return Err(Failure::input(format!("error: --start `{arg}`: `{name}` starts twice")));
            }
            let parts: Vec<&str> = text.split(',').collect();
            if parts.len() > 2 {
                return Err(Failure::input(format!(
                    "error: --start `{arg}`: expected C=Q or C=Q,QD (a position and a rate)"
                )));
            }
            let q = crate::states::override_number("--start", arg, parts[0])?;
            let qd = parts.get(1).map(|v| crate::states::override_number("--start", arg, v)).transpose()?;
            starts.push((coord, q, qd));
        }
        let values = values.iter().copied().chain(gain_values).collect();
        Ok(Control { laws, values, gains, starts })
    }

    /// How many `--gain`s there are.
    pub fn gains(&self) -> usize {
        self.gains.len()
    }

    /// The index of the `--gain` named `name`.
    pub fn gain_index(&self, name: &str) -> Option<usize> {
        self.gains.iter().position(|g| g == name)
    }

    /// The value of `--gain` `k`.
    pub fn gain_value(&self, k: usize) -> f64 {
        self.values[self.values.len() - self.gains.len() + k]
    }

    /// Where free coordinate `c` starts, `(q, qd)`, when `--start` sets it (a rate not given is
    /// `None`: the default's).
    pub fn start_of(&self, c: usize) -> Option<(f64, Option<f64>)> {
        self.starts.iter().find(|s| s.0 == c).map(|s| (s.1, s.2))
    }

    /// The same laws and starts evaluated at other parameter values (a design's) and gains
    /// (`None`: the `--gain` value).
    pub fn with_values(&self, values: &[f64], gains: &[Option<f64>]) -> Control {
        let gains = (0..self.gains.len()).map(|k| gains.get(k).copied().flatten().unwrap_or(self.gain_value(k)));
        Control {
            laws: self.laws.clone(),
            values: values.iter().copied().chain(gains).collect(),
            gains: self.gains.clone(),
            starts: self.starts.clone(),
        }
    }

    /// True when no coordinate has a law.
    pub fn is_empty(&self) -> bool {
        self.laws.is_empty()
    }

    /// True when some law saturates (`--control-limit`): its torque has kinks where it enters and
    /// leaves its limit.
    pub fn saturates(&self) -> bool {
        self.saturating() > 0
    }

    /// How many laws saturate (have a `--control-limit`).
    pub fn saturating(&self) -> usize {
        self.laws.iter().filter(|l| l.limit.is_some()).count()
    }

    /// True when coordinate `c` has a law.
    pub fn drives(&self, c: usize) -> bool {
        self.laws.iter().any(|l| l.coord == c)
    }

    /// The torque the laws apply to each coordinate at `st` (zero where none does), their
    /// `--control-limit`s taken as `saturation` says.
    pub fn torques(&self, st: &State, saturation: Saturation) -> Result<Vec<f64>, String> {
        let mut t = vec![0.0; st.q.len()];
        self.each_torque(st, saturation, |c, v| t[c] = v)?;
        Ok(t)
    }

    /// [`Control::torques`] law by law, as `(coordinate, torque)` to `f`, without a vector of
    /// every coordinate (the free integration's inner loop).
    pub fn each_torque(&self, st: &State, saturation: Saturation, mut f: impl FnMut(usize, f64)) -> Result<(), String> {
        // The saturating laws' positions among them (the order of `regimes`).
        let mut limited = 0;
        for law in &self.laws {
            let v = self.unsaturated(law, st)?;
            f(
                law.coord,
                match (law.limit, saturation) {
                    (Some(l), Saturation::Clamped) => v.clamp(-l, l),
                    (Some(l), Saturation::Frozen(sides)) => match sides[limited] {
                        0 => v,
                        side => f64::from(side) * l,
                    },
                    _ => v,
                },
            );
            limited += usize::from(law.limit.is_some());
        }
        Ok(())
    }

    /// Where each saturating law stands at `st`: −1 at its lower limit, 0 inside its band, +1 at
    /// its upper limit (laws without a limit left out). Its torque is smooth while this stays the
    /// same and has a kink where it changes, which the free integration locates.
    pub fn regimes(&self, st: &State) -> Result<Vec<i8>, String> {
        let mut r = Vec::new();
        for law in &self.laws {
            let Some(l) = law.limit else { continue };
            let v = self.unsaturated(law, st)?;
            r.push(if v > l {
                1
            } else if v < -l {
                -1
            } else {
                0
            });
        }
        Ok(r)
    }

    /// `law`'s torque at `st` before its saturation; an error if it is not finite.
    fn unsaturated(&self, law: &Law, st: &State) -> Result<f64, String> {
        let v = law.poly.eval(&|x: Var| match x.kind() {
            VarKind::Pos => st.q[x.index()],
            VarKind::Vel => st.qd[x.index()],
            _ => gyrodyn_deriver::eval::constant_value(&self.values, x),
        });
        if !v.is_finite() {
            return Err(format!("the control law `{}` is not finite ({v})", law.text));
        }
        Ok(v)
    }

    /// One line per law for stderr: what drives which coordinate; and one for the gains.
    pub fn notes(&self, out: &Output) -> Vec<String> {
        let m = &out.derivation.model;
        let gains = (!self.gains.is_empty()).then(|| {
            let number =
                |v: f64| if v == 0.0 || (1e-3..1e6).contains(&v.abs()) { v.to_string() } else { format!("{v:e}") };
            let values: Vec<String> =
                self.gains.iter().enumerate().map(|(k, g)| format!("{g} = {}", number(self.gain_value(k)))).collect();
            format!("note: --gain: {} (SI)", values.join(", "))
        });
        self.laws
            .iter()
            .map(|l| {
                let c = &m.coords[l.coord];
                let unit = if c.is_revolute() { "N m" } else { "N" };
                let limit = l.limit.map_or(String::new(), |v| format!(", saturated at ±{} {unit}", crate::numbers::plain(v)));
                format!(
                    "note: --control: `{}` is driven by `{}` ({unit}{limit}); its `tau_{}` column is the torque on its joint",
                    c.name, l.text, c.name
                )
            })
            .chain(gains)
            .collect()
    }
}

/// A law's text as a polynomial in the coordinates (`Var::pos`: an angle itself, or a length),
/// their rates, the parameters and the `gains` (parameters numbered after the spec's).
fn law_poly(out: &Output, gains: &[String], text: &str) -> Result<Poly, String> {
    let m = &out.derivation.model;
    let e = gyrodyn_deriver::expr::parse(text).map_err(|e| e.message)?;
    if e.has_underflowing_number() {
        return Err("a number in the law is below the smallest 64-bit float and would be read as 0".into());
    }
    let resolve = |n: &str| -> Result<Poly, String> {
        if let Some(i) = m.coords.iter().position(|c| c.name == n) {
            return Ok(Poly::var(Var::pos(i)));
        }
        if let Some(base) = n.strip_suffix("_dot")
            && let Some(i) = m.coords.iter().position(|c| c.name == base)
        {
            return Ok(Poly::var(Var::vel(i)));
        }
        if let Some(base) = n.strip_suffix("_ddot")
            && m.coords.iter().any(|c| c.name == base)
        {
            return Err(format!(
                "`{n}` is an acceleration: a law of the accelerations would be implicit; use positions and rates"
            ));
        }
        if let Some(i) = m.param_index(n) {
            return Ok(Poly::var(Var::param(i)));
        }
        if let Some(k) = gains.iter().position(|g| g == n) {
            return Ok(Poly::var(Var::param(m.params.len() + k)));
        }
        if n == "t" || n == "time" {
            return Err(format!("`{n}`: a law is of the state (positions and rates), not of time"));
        }
        let names = m.coords.iter().map(|c| c.name.as_str()).chain(m.params.iter().map(|p| p.name.as_str()));
        // (A one- or two-letter name has a near neighbour in every spec: no hint then.)
        let hint = gyrodyn_deriver::diag::suggest(n, names)
            .filter(|_| n.chars().count() > 2)
            .map_or(String::new(), |s| format!(" (did you mean `{s}`?)"));
        Err(format!(
            "unknown name `{n}`: not a coordinate, a coordinate's `_dot`, a parameter of the spec or a --gain{hint}"
        ))
    };
    let poly = e.to_poly(&resolve).map_err(|e| {
        if e.message.starts_with("`pi` is only allowed") {
            "`pi` is not allowed in a law: write its value (3.141592653589793)".to_string()
        } else {
            e.message
        }
    })?;
    // Every number must be a 64-bit float (`1e400` is not).
    if let Some((_, c)) = poly.terms().iter().find(|(_, c)| !c.to_f64().is_finite()) {
        return Err(format!("a coefficient of the law, {:e}, is beyond the range of a 64-bit float", c.to_f64()));
    }
    Ok(poly)
}
