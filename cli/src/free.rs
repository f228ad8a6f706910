//! Free (passive) coordinates for `gyrodyn replay --free C`: a coordinate the motion file does not
//! give is integrated from the equations instead, with no torque applied to it, or its `--control`
//! law's ([`crate::control`]; the spec's damping and spring on it still act), while the file's
//! coordinates are prescribed. This is how a passive gimbal
//! answers a measured or planned head motion — the question a prototype is sized by.
//!
//! At each instant the free accelerations solve the free rows of the equations with their torque
//! zero, `M_ff qdd_f = -(M_fp qdd_p + h_f)`. `M_ff` and `M_fp qdd_p + h_f` are the free rows of
//! the equations themselves (in the regressor form when a params file sets groups, so every
//! override applies), compiled once per run into straight-line code ([`FreeProgram`], the
//! emitter's Horner form with shared subexpressions; the mass matrix from its exact polynomials,
//! where the previous build took torque differences at a unit acceleration); a mass matrix of
//! the free coordinates that is not positive definite (a params file's groups) is refused. The states `[q_f, qd_f]` are integrated by classical
//! Runge–Kutta (RK4) within each interval of the motion file, at steps of at most [`MAX_STEP_S`]
//! and, for the fastest rate `r` of the free dynamics there (damping over inertia, the square root
//! of stiffness over inertia), at most [`step_per_rate`]`/ r`: stable (RK4 is unstable beyond
//! 2.8 / r, and a strongly damped light gimbal has rates of thousands per second) and accurate
//! (RK4 commits about `(h r)^5 / 120` per step on that mode, so the step is chosen for the whole
//! run's error to stay within [`PHASE_BUDGET`]: a stiff, lightly damped spring had drifted in
//! phase, 36 % of its swing over 6 s, at a fixed `h r` = 0.5). Where the fastest mode is a decay
//! (a real eigenvalue of the linearised free dynamics: a heavily damped cage, a servo stiff in
//! the rate) and RK4's step would be under a quarter of the implicit one ([`implicit_step`]),
//! the stretch is integrated by Radau IIA ([`radau_iia`]: order 5, L-stable, its steps checked
//! against their halves) instead — the decay need not be resolved, while an oscillation (a
//! stiff spring) still is. A saturating `--control-limit` law's kinks (where it enters or
//! leaves its limit) are located within their step by bisection on sub-steps and the step
//! integrated on from just past each, so that neither integrator steps across one (RK4 had been
//! 1e-4 rad/s off at each, Radau IIA 4e-4). The prescribed coordinates
//! are interpolated between the file's samples by cubic Hermite polynomials (positions from
//! their values and rates, rates from theirs and their accelerations; accelerations linearly).
//! The free coordinates start at rest at zero (a wheel at its nominal rate), also where a spring's
//! `rest` is elsewhere (the swing toward it is part of the run), unless `--start C=Q[,QD]` says
//! where. With `--stops` a free
//! coordinate that passes one of the spec's limits comes to rest at it (a perfectly inelastic
//! stop: the contact located within its step by bisection on sub-steps, the rest of the step
//! integrated from it) and is held there, as a prescribed coordinate, while its acceleration at
//! rest there would point outward; its torque is then the stop's load. Pushed back inward at the
//! contact (a spring already pulling it back), it leaves the stop at once from rest (it had been
//! held to the step's end: up to 4.5e-3 rad off after one such contact). The release is located within its step by
//! bisection on sub-steps (the step integrated held up to it, free from it), so a hold is not
//! rounded to whole steps (it had been, checked at step starts only: 6e-5 rad off over a 4 s roll
//! with 1 ms steps, now 1e-10). With `--restitution e` a contact is a bounce
//! instead: the step is integrated up to the earliest contact it passes (located by bisection on
//! sub-steps, so coordinates that touch in the same step are resolved in turn), the velocity
//! is reversed and scaled by `e` there, and the rest of the step is integrated from it; when the
//! push toward the stop would end all the bounces that follow within [`BOUNCE_REST_S`] the
//! coordinate comes to rest there at once, as at an inelastic contact.

use crate::Failure;
use crate::control::{Control, Saturation};
use crate::numbers::{fixed, plain};
use crate::params::Torques;
use crate::replay::Motion;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::model::Model;
use gyrodyn_deriver::poly::Poly;
use gyrodyn_emit::tape::{Program, Scratch};
use nalgebra::{DMatrix, DVector};

/// The largest integration step (s). Within each interval of the motion file the step is the
/// interval divided into equal parts no longer than this (and [`STEP_PER_RATE`]).
pub const MAX_STEP_S: f64 = 1e-3;

/// The step times the fastest rate of the free dynamics may never exceed (RK4's stability bound
/// on a decaying mode is 2.8).
pub const STEP_PER_RATE: f64 = 0.5;

/// The error RK4 may accumulate over a whole run on the fastest mode of the free dynamics: its
/// phase (an oscillation) or relative amplitude (a decay), in rad or as a fraction.
pub const PHASE_BUDGET: f64 = 1e-3;

/// The largest free rate (1/s or rad/s of a free coordinate) taken for a motion: beyond it the
/// free motion has diverged (an unstable free coordinate without stops).
pub const MAX_FREE_RATE: f64 = 1e5;

/// The step times the fastest rate `rate` for a run of `duration` s: RK4's error on that mode,
/// `duration rate (h rate)^4 / 120`, within [`PHASE_BUDGET`], and never beyond [`STEP_PER_RATE`].
pub fn step_per_rate(rate: f64, duration: f64) -> f64 {
    STEP_PER_RATE.min((120.0 * PHASE_BUDGET / (duration * rate).max(1e-300)).powf(0.25))
}

/// With `--restitution e < 1`, a coordinate whose remaining bounces against the push toward its
/// stop would all be over within this time (s) comes to rest at once (the bounces' total time,
/// `2 e v / (a (1 - e))`, a geometric series, is finite: an inelastic limit).
pub const BOUNCE_REST_S: f64 = 1e-3;

/// With `--restitution`, the most contacts one integration step resolves: beyond, the coordinate
/// comes to rest at its stop (bounces that fast are a coordinate at rest to the step's resolution).
pub const MAX_BOUNCES_PER_STEP: usize = 64;

/// With `--control-limit`, the most kinks (a law entering or leaving its limit) one integration
/// step locates per saturating law: beyond, the rest of the step is integrated across them, with
/// a warning (a law chattering at its limit faster than the step). Kinks are seen where the
/// regime differs between the ends of a step or of a part of it, or, in RK4's steps, at one of
/// [`HIDDEN_PROBES`] points between: a saturation shorter than that is not seen.
pub const MAX_KINKS_PER_STEP: usize = 8;

/// With `--control-limit`, how many equal parts the regime of each RK4 step (or part of a step
/// left after a kink) is checked at, on the step's cubic Hermite interpolant, besides its ends:
/// a saturation that begins and ends within the step is found where it spans one of the points
/// (an eighth of a step: 0.125 ms at the longest steps). Not in Radau IIA's steps, which step
/// over a stiff decay their interpolant would overshoot.
pub const HIDDEN_PROBES: usize = 8;

/// How far beyond a limit (rad or m) a `--start` may be and still be taken as at it, with a note:
/// a typed value's rounding (0.5236 for a 30 degree stop, 0.52359878 rad).
pub const START_ROUNDING: f64 = 1e-4;

/// The most integration steps one run may take: beyond, the free dynamics are too stiff for an
/// explicit integrator at any reasonable cost.
pub const MAX_STEPS: usize = 20_000_000;

/// The part of a motion (s) a run over [`MAX_STEPS`] is judged by: if the motion is longer and
/// that much of it fits within the budget at its steps (with one more per sample interval), the
/// motion is too long (a resource limit: replay it in parts, exit 3); otherwise the free dynamics
/// are too stiff (a model to fix, exit 2). The warning of a slow run (over [`SLOW_STEPS`]) names
/// a long motion or stiff dynamics by the same rule, against its own count. A spring of 100 N m/rad on the passive gimbal fits for 6 s and not for 1500 s, which had
/// been called too stiff (helper-64); one of 1e9 does not fit for 2 s.
pub const JUDGED_PART_S: f64 = 10.0;

/// Past this many projected integration steps a run says at once, on stderr, that it will take a
/// while (once per process: `size` runs design after design), rather than only after it ends:
/// at 2-10 us a step (one free gimbal to several), seconds to a minute.
pub const SLOW_STEPS: usize = 2_000_000;

/// Whether this process has said that a run will be slow ([`SLOW_STEPS`]).
static SLOW_SAID: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The free rows of the equations, compiled ([`Program`]): for each free coordinate `f` its
/// torque with every free acceleration zero, and its row of the free mass matrix,
/// `d tau_f / d qdd_g`, as exact polynomials (so the mass matrix is not a difference of torques).
/// In the form `torques` evaluate in (with a params file that sets groups, the regressor form's
/// `Y0 + sum_k theta_k Y_k`, its parts compiled one by one). A program does not depend on
/// parameter values: `size` compiles one per run and binds it to each design's values
/// ([`FreeProgram::bind`]).
pub struct FreeProgram {
    free: Vec<usize>,
    program: Program,
}

impl FreeProgram {
    /// Compiles the rows of the coordinates `free` of `out`'s equations, in the form of `torques`.
    pub fn new(out: &Output, free: &[usize], torques: &Torques) -> FreeProgram {
        let per_equation: Vec<Vec<Poly>> = match torques.regressor() {
            Some(reg) => free.iter().map(|&f| reg.equation_polys(f)).collect(),
            None => free.iter().map(|&f| vec![out.derivation.tau[f].clone()]).collect(),
        };
        let polys = gyrodyn_emit::tape::free_rows(&per_equation, free);
        FreeProgram { free: free.to_vec(), program: Program::new(&polys) }
    }

    /// The program at one design's parameter `values` and its `torques` (of the form the program
    /// was compiled in: their weights weigh its parts).
    pub fn bind<'a>(&'a self, values: &[f64], torques: &'a Torques) -> FreeRows<'a> {
        FreeRows {
            program: self,
            constants: self.program.constants(values),
            weights: torques.weights(),
            scratch: Default::default(),
        }
    }
}

/// A [`FreeProgram`] bound to one design's parameter values.
pub struct FreeRows<'a> {
    program: &'a FreeProgram,
    constants: Vec<f64>,
    /// Per part of an output: 1, and each regressor column's `theta_k` (the torques').
    weights: &'a [f64],
    /// The program's scratch space, reused between calls (an evaluation is never re-entered).
    scratch: std::cell::RefCell<Scratch>,
}

impl FreeRows<'_> {
    /// At `st`: every free coordinate's torque with the free accelerations zero, and the free mass
    /// matrix, in the order of the program's free coordinates.
    fn eval(&self, st: &State) -> (Vec<f64>, DMatrix<f64>) {
        let p = self.program;
        let n = p.free.len();
        let mut r = Vec::with_capacity(p.program.outputs());
        let state = (&st.q[..], &st.qd[..], &st.qdd[..]);
        p.program.run_weighted(&self.constants, state, self.weights, &mut self.scratch.borrow_mut(), &mut r);
        // After the torques, the mass matrix's upper triangle row by row.
        let mut mass = DMatrix::zeros(n, n);
        let mut upper = r[n..].iter();
        for a in 0..n {
            for b in a..n {
                let v = upper.next().copied().unwrap_or(0.0);
                (mass[(a, b)], mass[(b, a)]) = (v, v);
            }
        }
        r.truncate(n);
        (r, mass)
    }
}

/// The torques the free rows balance: the equations' less what the control laws apply (with
/// their saturation, without it for the step size, or on one side of their kinks for a
/// Jacobian); `rows` computes the free rows of `torques`.
#[derive(Clone, Copy)]
struct Net<'a> {
    torques: &'a Torques,
    rows: &'a FreeRows<'a>,
    control: &'a Control,
    saturation: Saturation<'a>,
}

impl Net<'_> {
    fn eval(&self, st: &State) -> Result<Vec<f64>, String> {
        let mut t = self.torques.eval(st)?;
        if !self.control.is_empty() {
            for (a, c) in t.iter_mut().zip(self.control.torques(st, self.saturation)?) {
                *a -= c;
            }
        }
        Ok(t)
    }
}

/// The free rows' torques at `st` with the free accelerations zero (less the control laws') and
/// the mass matrix, of the coordinates `free` (a subset of the program's: those not held), in
/// that order.
fn row_torques(torques: &Net, free: &[usize], st: &State) -> Result<(Vec<f64>, DMatrix<f64>), String> {
    let (mut r, all) = torques.rows.eval(st);
    let order = &torques.rows.program.free;
    if !torques.control.is_empty() {
        torques.control.each_torque(st, torques.saturation, |c, law| {
            if let Some(k) = order.iter().position(|&f| f == c) {
                r[k] -= law;
            }
        })?;
    }
    // Nothing held: the program's own rows and matrix, as they are (the common case, and
    // allocation-free beyond the program's outputs).
    if free == &order[..] {
        return Ok((r, all));
    }
    // (Every coordinate of `free` is one of the program's: the held ones are left out of its list.)
    let at: Vec<usize> = free.iter().filter_map(|f| order.iter().position(|g| g == f)).collect();
    let mff = DMatrix::from_fn(free.len(), free.len(), |i, j| all[(at[i], at[j])]);
    Ok((at.iter().map(|&a| r[a]).collect(), mff))
}

/// [`row_torques`] with the mass matrix factored (refused when not positive definite), at `st`
/// with its free accelerations set to zero.
fn free_rows(
    torques: &Net,
    free: &[usize],
    st: &mut State,
) -> Result<(Vec<f64>, nalgebra::Cholesky<f64, nalgebra::Dyn>), String> {
    if st.q.iter().chain(&st.qd).any(|v| !v.is_finite()) {
        return Err("the free motion diverged (a state is not finite)".into());
    }
    for &f in free {
        st.qdd[f] = 0.0;
    }
    let (r, mff) = row_torques(torques, free, st)?;
    match mff.cholesky() {
        Some(chol) => Ok((r, chol)),
        // (The factorisation consumed the matrix: computed again for the message.)
        None => Err(format!(
            "the mass matrix of the free coordinates is not positive definite (a params file's groups?): {}",
            compact(&row_torques(torques, free, st)?.1)
        )),
    }
}

/// The accelerations of the free coordinates `free` at the state `st` (its free accelerations
/// are ignored: set to zero).
fn free_accelerations(torques: &Net, free: &[usize], st: &mut State) -> Result<Vec<f64>, String> {
    let (mut r, chol) = free_rows(torques, free, st)?;
    r.iter_mut().for_each(|v| *v = -*v);
    let mut x = DVector::from_vec(r);
    chol.solve_mut(&mut x);
    if x.iter().any(|v| !v.is_finite()) {
        return Err("the free accelerations are not finite (a state or parameter too large for f64)".into());
    }
    Ok(x.data.into())
}

/// The smallest fraction `f` of (0, 1] at which `pred` holds, to 52 halvings (`pred(1)` is
/// taken to hold): a contact or a release within an integration step.
fn bisect<E>(mut pred: impl FnMut(f64) -> Result<bool, E>) -> Result<f64, E> {
    let (mut a, mut b) = (0.0, 1.0);
    for _ in 0..52 {
        let mid = 0.5 * (a + b);
        if pred(mid)? {
            b = mid;
        } else {
            a = mid;
        }
    }
    Ok(b)
}

/// The cubic Hermite basis at `w` in 0..=1: the weights of the start value, start slope (times
/// the span), end value and end slope (times the span).
fn hermite_basis(w: f64) -> (f64, f64, f64, f64) {
    ((1.0 + 2.0 * w) * (1.0 - w) * (1.0 - w), w * (1.0 - w) * (1.0 - w), w * w * (3.0 - 2.0 * w), w * w * (w - 1.0))
}

/// A small matrix on one line: `[[a, b], [c, d]]`.
fn compact(a: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..a.nrows())
        .map(|i| format!("[{}]", a.row(i).iter().map(|v| format!("{v:.4e}")).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The free dynamics linearised at a state, from differences of the torques.
struct Linearised {
    /// The fastest rate (1/s): the spectral radius of `M_ff^-1 d(tau_f)/d(qd_f)` (damping) and
    /// the square root of that of `M_ff^-1 d(tau_f)/d(q_f)` (stiffness), each bounded by the
    /// largest absolute row sum.
    rate: f64,
    /// `d(q_f, qd_f)/dt` by `(q_f, qd_f)`: `[[0, I], [-M^-1 dtau/dq, -M^-1 dtau/dqd]]` (the mass
    /// matrix's own change left out).
    system: DMatrix<f64>,
}

/// The free dynamics at a state, linearised ([`Linearised`]).
fn linearise(torques: &Net, free: &[usize], q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Linearised, String> {
    let n = free.len();
    let mut st = State { q: q.to_vec(), qd: qd.to_vec(), qdd: qdd.to_vec() };
    let (r, chol) = free_rows(torques, free, &mut st)?;
    let mut jacobian = |velocity: bool| -> Result<DMatrix<f64>, String> {
        let mut d = DMatrix::zeros(n, n);
        for (j, &fj) in free.iter().enumerate() {
            let slot = if velocity { &mut st.qd[fj] } else { &mut st.q[fj] };
            let x = *slot;
            let e = 1e-6 * x.abs().max(1.0);
            *slot = x + e;
            let c = row_torques(torques, free, &st)?.0;
            if velocity {
                st.qd[fj] = x
            } else {
                st.q[fj] = x
            }
            for i in 0..n {
                d[(i, j)] = (c[i] - r[i]) / e;
            }
        }
        Ok(chol.solve(&d))
    };
    let radius = |a: &DMatrix<f64>| (0..n).map(|i| a.row(i).iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let (jd, jq) = (jacobian(true)?, jacobian(false)?);
    let (damping, stiffness) = (radius(&jd), radius(&jq).sqrt());
    let mut system = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        system[(i, n + i)] = 1.0;
        for j in 0..n {
            system[(n + i, j)] = -jq[(i, j)];
            system[(n + i, n + j)] = -jd[(i, j)];
        }
    }
    Ok(Linearised { rate: damping.max(stiffness), system })
}

/// Radau IIA's error constant (3 stages, order 5): its local error on a mode `lambda` is about
/// this times `(h lambda)^6`.
pub const RADAU_ERROR: f64 = 1.4e-4;

/// How much longer than RK4's a Radau IIA step must be to be taken instead (a step costs about
/// three times RK4's: its Jacobian, and Newton's iterations over three stages).
pub const IMPLICIT_GAIN: f64 = 4.0;

/// The step (s) of Radau IIA on a stretch of free dynamics linearised by `system`, for a run of
/// `duration` s, when it is the better integrator there: the fastest mode is a decay (a real
/// eigenvalue, or nearly: the imaginary part within 1 % of the real), which the L-stable method
/// need not resolve — it is over within the step, as the mode's physics has it (a heavily
/// damped gimbal) — while RK4 must, or go unstable. The step keeps the modes that do not decay
/// that way (oscillations) within [`PHASE_BUDGET`] over the run by Radau's error
/// ([`RADAU_ERROR`]), and is at most [`MAX_STEP_S`]. `None` when the fastest mode oscillates (a
/// stiff spring's oscillation is physics to resolve, which damping it numerically would not be).
fn implicit_step(system: &DMatrix<f64>, duration: f64) -> Option<f64> {
    let eig = nalgebra::Schur::try_new(system.clone(), f64::EPSILON, 10_000)?.complex_eigenvalues();
    let decays = |l: &nalgebra::Complex<f64>| l.re < 0.0 && l.im.abs() <= 0.01 * l.re.abs();
    let fastest = eig.iter().max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    if !decays(fastest) {
        return None;
    }
    let resolved = eig.iter().filter(|l| !decays(l)).map(|l| l.norm()).fold(0.0, f64::max);
    let h = if resolved > 0.0 {
        (PHASE_BUDGET / (duration.max(1e-300) * RADAU_ERROR * resolved)).powf(0.2) / resolved
    } else {
        MAX_STEP_S
    };
    Some(h.min(MAX_STEP_S))
}

/// `dy/dt` of the free state at an interval weight (0 at the interval's first sample, 1 at its
/// last) and a state, or why it cannot be computed.
type Rates<'a> = dyn Fn(f64, &[f64]) -> Result<Vec<f64>, String> + 'a;

/// The local error (relative to each component's size) a Radau IIA step may commit: a step whose
/// two halves end further than this from it is taken as its halves, each judged the same way.
pub const RADAU_TOLERANCE: f64 = 1e-10;

/// `h` s of `dy/dt = f(w, y)` from `y` at interval weight `wa` to `wb` by Radau IIA
/// ([`radau_once`]), with the step halved where its two halves end more than
/// [`RADAU_TOLERANCE`] from it (step doubling; the halves' result is kept). So the start of a
/// stiff stretch, where the state is not yet on the slow motion the fast decay leads to (the
/// cage at rest while the head already moves), is resolved, and the rest goes at full steps.
/// A step whose iterations do not settle is halved up to [`SETTLE_HALVINGS`] times
/// ([`radau_once`]). `lin` gives the rates and their Jacobian at a state ([`linearised_rates`]
/// of `f`, or of the smooth branch of `f` the state is on).
fn radau_iia(f: &Rates, lin: &Lin, y: &[f64], w: (f64, f64), h: f64) -> Result<Vec<f64>, String> {
    radau_checked((f, lin), y, w, h, 0, &lin(w.0, y)?)
}

/// [`radau_iia`] from `y` whose rates and Jacobian there are `start` (a step and its first half
/// begin at the same state, and share them).
fn radau_checked(
    (f, lin): (&Rates, &Lin),
    y: &[f64],
    (wa, wb): (f64, f64),
    h: f64,
    depth: u32,
    start: &Linearisation,
) -> Result<Vec<f64>, String> {
    let wm = 0.5 * (wa + wb);
    let (full, whole) = radau_once((f, lin), y, (wa, wb), h, SETTLE_HALVINGS, start)?;
    // A step whose iterations did not settle was itself taken as its halves: comparing it with
    // them would compare a result with itself, so it is judged by its halves instead.
    if whole || depth >= 30 {
        let (first, _) = radau_once((f, lin), y, (wa, wm), 0.5 * h, SETTLE_HALVINGS, start)?;
        let at_first = lin(wm, &first)?;
        let (halves, _) = radau_once((f, lin), &first, (wm, wb), 0.5 * h, SETTLE_HALVINGS, &at_first)?;
        let sizes = floored((0..y.len()).map(|k| y[k].abs().max(halves[k].abs())).collect());
        let off = (0..y.len()).map(|k| (halves[k] - full[k]).abs() / sizes[k]).fold(0.0, f64::max);
        if off <= RADAU_TOLERANCE || depth >= 30 {
            return Ok(halves);
        }
    }
    let first = radau_checked((f, lin), y, (wa, wm), 0.5 * h, depth + 1, start)?;
    radau_checked((f, lin), &first, (wm, wb), 0.5 * h, depth + 1, &lin(wm, &first)?)
}

/// The rates at a state and their Jacobian by the state there ([`linearised_rates`]).
type Linearisation = (Vec<f64>, DMatrix<f64>);

/// The [`Linearisation`] at an interval weight and a state.
type Lin<'a> = dyn Fn(f64, &[f64]) -> Result<Linearisation, String> + 'a;

/// `f(w, y)` and its Jacobian by `y`, by forward differences.
fn linearised_rates(f: &Rates, w: f64, y: &[f64]) -> Result<Linearisation, String> {
    let n = y.len();
    let f0 = f(w, y)?;
    let mut jac = DMatrix::zeros(n, n);
    let mut yp = y.to_vec();
    for k in 0..n {
        let e = 1e-7 * y[k].abs().max(1.0);
        yp[k] = y[k] + e;
        let fk = f(w, &yp)?;
        yp[k] = y[k];
        for r in 0..n {
            jac[(r, k)] = (fk[r] - f0[r]) / e;
        }
    }
    Ok((f0, jac))
}

/// Component sizes raised to at least 1e-12 of the largest (and above zero): a component at
/// zero is measured against the others, for the relative tests of the Radau steps.
fn floored(mut sizes: Vec<f64>) -> Vec<f64> {
    let top = sizes.iter().fold(0.0f64, |m, v| m.max(*v));
    sizes.iter_mut().for_each(|v| *v = v.max(1e-12 * top).max(1e-300));
    sizes
}

/// One step of the 3-stage Radau IIA method (order 5, L-stable, stiffly accurate) of `h` s for
/// `dy/dt = f(w, y)` from `y` at interval weight `wa` to `wb`: the stages by simplified Newton
/// iterations on `(I - h A (x) J) dZ = -Z + h (A (x) I) F(Z)`, `f0` and `J` the rates and their
/// Jacobian at the start (`start`, [`linearised_rates`]). A step whose iterations do not
/// settle (to 1e-12 of each component's size within [`NEWTON_ITERATIONS`]) is taken as two
/// halves, each the same way, at most `halvings` times deep ([`SETTLE_HALVINGS`] in a run: down
/// to a 1024th; [`TRIAL_HALVINGS`] in a kink search). The halves' Jacobians come from `lin`.
/// Returns the state at the step's end and whether the step was taken whole (not as halves).
fn radau_once(
    (f, lin): (&Rates, &Lin),
    y: &[f64],
    (wa, wb): (f64, f64),
    h: f64,
    halvings: u32,
    start: &Linearisation,
) -> Result<(Vec<f64>, bool), String> {
    let (f0, jac) = start;
    let s6 = 6f64.sqrt();
    let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
    let a = [
        [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
        [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ];
    let n = y.len();
    let mut g = DMatrix::identity(3 * n, 3 * n);
    for i in 0..3 {
        for j in 0..3 {
            for r in 0..n {
                for k in 0..n {
                    g[(i * n + r, j * n + k)] -= h * a[i][j] * jac[(r, k)];
                }
            }
        }
    }
    let lu = g.lu();
    let mut z = vec![0.0; 3 * n];
    // The size of each component: its value, its stages' changes, a step at its start rate.
    let scales = |z: &[f64]| -> Vec<f64> {
        floored(
            (0..n)
                .map(|k| y[k].abs() + h * f0[k].abs() + (0..3).map(|i| z[i * n + k].abs()).fold(0.0, f64::max))
                .collect(),
        )
    };
    let mut previous = f64::INFINITY;
    for iteration in 0..NEWTON_ITERATIONS {
        let mut fz = Vec::with_capacity(3 * n);
        for (i, ci) in c.iter().enumerate() {
            let yi: Vec<f64> = (0..n).map(|k| y[k] + z[i * n + k]).collect();
            fz.extend(f(wa + ci * (wb - wa), &yi)?);
        }
        let rhs = DVector::from_iterator(
            3 * n,
            (0..3 * n).map(|m| {
                let (i, k) = (m / n, m % n);
                -z[m] + h * (0..3).map(|j| a[i][j] * fz[j * n + k]).sum::<f64>()
            }),
        );
        let Some(dz) = lu.solve(&rhs) else { break };
        for m in 0..3 * n {
            z[m] += dz[m];
        }
        if !z.iter().all(|v| v.is_finite()) {
            break;
        }
        // The correction relative to each component's size: settled at 1e-12, or at the
        // rounding floor (1e-9 and no longer shrinking: a stiff step's Newton matrix is
        // ill-conditioned by its h lambda).
        let sc = scales(&z);
        let size = (0..3 * n).map(|m| dz[m].abs() / sc[m % n]).fold(0.0, f64::max);
        if size <= 1e-12 || (iteration > 0 && size <= 1e-9 && size > 0.5 * previous) {
            return Ok(((0..n).map(|k| y[k] + z[2 * n + k]).collect(), true));
        }
        previous = size;
    }
    if halvings == 0 {
        return Err(format!(
            "the implicit (Radau IIA) step did not settle even {h:.3e} s long: the free dynamics change too abruptly there (a stop, a law chattering at its --control-limit?)"
        ));
    }
    let wm = 0.5 * (wa + wb);
    let (mid, _) = radau_once((f, lin), y, (wa, wm), 0.5 * h, halvings - 1, start)?;
    let (end, _) = radau_once((f, lin), &mid, (wm, wb), 0.5 * h, halvings - 1, &lin(wm, &mid)?)?;
    Ok((end, false))
}

/// The most simplified-Newton iterations of one Radau IIA step before it is halved.
pub const NEWTON_ITERATIONS: usize = 12;

/// How many times a Radau IIA step whose iterations do not settle is halved before the run is
/// refused (down to a 1024th of the step).
pub const SETTLE_HALVINGS: u32 = 10;

/// The same for the trial sub-steps that locate a saturating law's kink (each a single step, not
/// checked against its halves): one that does not settle within these is taken as past the kink
/// (its iterations are across it), at a small part of the cost of settling it.
pub const TRIAL_HALVINGS: u32 = 2;

/// The stops of `--free` coordinates (`replay`, `size`).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct StopArgs {
    /// With --free: stop the free coordinates at the spec's limits (by default perfectly
    /// inelastic: a coordinate comes to rest at its stop and is held while the motion pushes it
    /// outward; its torque column is then the stop's load, plus its --control law's torque if it
    /// has one).
    #[arg(long)]
    pub stops: bool,
    /// With --stops: the stops' coefficient of restitution, from 0 (perfectly inelastic: at rest
    /// at the stop) to 1 (elastic: the coordinate bounces back at its contact speed). Each
    /// contact is located within its step; a coordinate comes to rest at its stop once the push
    /// toward it would end all the following bounces within 1 ms.
    #[arg(long, default_value_t = 0.0, value_name = "E", allow_negative_numbers = true)]
    pub restitution: f64,
}

impl StopArgs {
    /// Refuses a restitution outside 0..=1, or one given without `--stops`.
    pub fn check(&self) -> Result<(), Failure> {
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(Failure::input(format!(
                "error: --restitution {}: a coefficient of restitution is from 0 (inelastic) to 1 (elastic)",
                plain(self.restitution)
            )));
        }
        if self.restitution > 0.0 && !self.stops {
            return Err(Failure::input("error: --restitution is the stops' bounce: give --stops too"));
        }
        Ok(())
    }
}

/// What [`integrate`] found besides the free motion itself (which it writes into the [`Motion`]);
/// empty (the default) when nothing is free.
#[derive(Default)]
pub struct FreeRun {
    /// Notes and warnings for stderr.
    pub notes: Vec<String>,
    /// `held[j][i]`: free coordinate `j` (in the order of `free`) is held at a stop at sample `i`
    /// (its torque there is the stop's load).
    pub held: Vec<Vec<bool>>,
    /// Per free coordinate, its contacts with its stops in time order.
    pub contacts: Vec<Vec<Contact>>,
    /// `applied[j][i]`: the torque free coordinate `j`'s control law applies at sample `i` (zero
    /// without `--control`); its `tau_` there less this is the stop's load.
    pub applied: Vec<Vec<f64>>,
}

/// One contact of a free coordinate with a stop.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// When (s), located within the integration step that passed the stop (bisection on the
    /// integrator's sub-steps).
    pub time: f64,
    /// The coordinate's speed at the contact (rad/s or m/s, absolute), there.
    pub speed: f64,
}

/// Replaces the motion of the coordinates `free` (indices) by their free response to the others;
/// returns notes and warnings for stderr. `file` names the motion file in messages. With `stops`,
/// a free coordinate that reaches one of the spec's `limits` stops there (perfectly inelastic: it
/// comes to rest at the contact, located within its step) and is held while the motion pushes it
/// outward; it is released, within its step, when its acceleration at rest there points back
/// inward (at once when it does at the contact).
/// While held its torque is the stop's (replay writes it in its `tau_` column).
pub fn integrate(
    mo: &mut Motion,
    free: &[usize],
    (torques, rows): (&Torques, &FreeRows),
    m: &Model,
    file: &str,
    stop_args: &StopArgs,
    control: &Control,
) -> Result<FreeRun, Failure> {
    let d = Dynamics::new(mo, free, (torques, rows), m, file, stop_args, control);
    let k = d.k;
    let Start { mut y, mut held, notes: start_notes } = d.initial_state()?;
    let mut tally = Tally::new(d.nf, k);
    for i in 0..k {
        d.record_sample(i, &y, &mut held, &mut tally)?;
        if i + 1 == k {
            break;
        }
        let span = d.mo.time[i + 1] - d.mo.time[i];
        let (steps, implicit, rate) = d.interval_steps(i, &y, &held, span, tally.steps_total)?;
        tally.fastest = tally.fastest.max(rate);
        tally.steps_total += steps;
        if implicit {
            tally.implicit_steps += steps;
        }
        let interval = Interval { d: &d, i, implicit };
        let h = span / steps as f64;
        for s in 0..steps {
            let (w0, wh, w1) =
                (s as f64 / steps as f64, (s as f64 + 0.5) / steps as f64, (s + 1) as f64 / steps as f64);
            let t = d.mo.time[i] + s as f64 * h;
            if s > 0 && held.iter().any(Option::is_some) {
                d.release(i, w0, &y, &mut held).map_err(|e| d.fail(t, e))?;
            }
            interval.step(Step { w0, wh, w1, t, h }, &mut y, &mut held, &mut tally)?;
        }
    }
    let notes = d.notes(start_notes, &tally);
    for (j, &f) in free.iter().enumerate() {
        mo.q[f] = std::mem::take(&mut tally.out_q[j]);
        mo.qd[f] = std::mem::take(&mut tally.out_qd[j]);
        mo.qdd[f] = std::mem::take(&mut tally.out_qdd[j]);
    }
    Ok(FreeRun { notes, held: tally.held_at, contacts: tally.contacts, applied: tally.applied })
}

/// The refusal of a run of the motion file `file` at `t` s, for `e`.
fn failure(file: &str, t: f64, e: String) -> Failure {
    Failure::input(format!("{file}: error: at t = {} s, while integrating the free coordinates: {e}", plain(t)))
}

/// What [`integrate`]'s stages share: the motion the free coordinates answer, the torques their
/// rows balance, their stops, and the state the rates are evaluated at.
struct Dynamics<'a> {
    /// The motion (its free coordinates' columns are filled from the run at its end).
    mo: &'a Motion,
    /// The free coordinates (indices).
    free: &'a [usize],
    m: &'a Model,
    /// The motion file's name, for messages.
    file: &'a str,
    control: &'a Control,
    /// The torques the free rows balance, the laws saturated (as applied).
    net: Net<'a>,
    /// How many free coordinates.
    nf: usize,
    /// How many coordinates.
    n: usize,
    /// How many samples the motion has.
    k: usize,
    /// The motion's duration (s).
    duration: f64,
    /// The stops in effect: the spec's limits of each free coordinate, with --stops.
    limits: Vec<Option<(f64, f64)>>,
    /// `--stops`.
    stops: bool,
    /// `--restitution`.
    restitution: f64,
    /// The state the rates are evaluated at, reused from call to call (never re-entered).
    scratch: std::cell::RefCell<State>,
    /// Steps (or sub-steps) that crossed kinks beyond MAX_KINKS_PER_STEP, unlocated.
    kinks_unlocated: std::cell::Cell<usize>,
}

/// Where a run of [`integrate`] starts ([`Dynamics::initial_state`]).
struct Start {
    /// The free state `[q_f, qd_f]`.
    y: Vec<f64>,
    /// Per free coordinate, the stop it is held at (its position), if any.
    held: Vec<Option<f64>>,
    /// Notes of starts a rounding beyond a limit, taken as at it.
    notes: Vec<String>,
}

/// What [`integrate`] records as it goes: the free coordinates' motion at the samples, which
/// are held there and their laws' torques there; per free coordinate its contacts, time held,
/// fastest contact speed and largest stop torque; the steps and the fastest rate.
struct Tally {
    /// Per free coordinate, its position at each sample.
    out_q: Vec<Vec<f64>>,
    /// Its rate at each sample.
    out_qd: Vec<Vec<f64>>,
    /// Its acceleration at each sample.
    out_qdd: Vec<Vec<f64>>,
    /// Whether it is held at a stop at each sample ([`FreeRun::held`]).
    held_at: Vec<Vec<bool>>,
    /// Its law's torque at each sample ([`FreeRun::applied`]).
    applied: Vec<Vec<f64>>,
    steps_total: usize,
    /// Of them, the implicit (Radau IIA) steps.
    implicit_steps: usize,
    fastest: f64,
    // Per free coordinate: contacts, time held, fastest contact speed, largest stop torque.
    impacts: Vec<usize>,
    held_s: Vec<f64>,
    impact_speed: Vec<f64>,
    stop_torque: Vec<f64>,
    contacts: Vec<Vec<Contact>>,
}

impl Tally {
    /// Nothing recorded yet, for `nf` free coordinates over `k` samples.
    fn new(nf: usize, k: usize) -> Tally {
        Tally {
            out_q: vec![vec![0.0; k]; nf],
            out_qd: vec![vec![0.0; k]; nf],
            out_qdd: vec![vec![0.0; k]; nf],
            held_at: vec![vec![false; k]; nf],
            applied: vec![vec![0.0; k]; nf],
            steps_total: 0usize,
            implicit_steps: 0usize,
            fastest: 0.0f64,
            impacts: vec![0usize; nf],
            held_s: vec![0.0f64; nf],
            impact_speed: vec![0.0f64; nf],
            stop_torque: vec![0.0f64; nf],
            contacts: vec![Vec::new(); nf],
        }
    }
}

impl<'a> Dynamics<'a> {
    /// The shared state of a run of [`integrate`] (its arguments).
    fn new(
        mo: &'a Motion,
        free: &'a [usize],
        (torques, rows): (&'a Torques, &'a FreeRows),
        m: &'a Model,
        file: &'a str,
        stop_args: &StopArgs,
        control: &'a Control,
    ) -> Dynamics<'a> {
        let stops = stop_args.stops;
        let k = mo.time.len();
        let n = mo.q.len();
        Dynamics {
            mo,
            free,
            m,
            file,
            control,
            net: Net { torques, rows, control, saturation: Saturation::Clamped },
            nf: free.len(),
            n,
            k,
            duration: (mo.time[k - 1] - mo.time[0]).max(0.0),
            limits: free.iter().map(|&f| if stops { m.coords[f].limits } else { None }).collect(),
            stops,
            restitution: stop_args.restitution,
            scratch: std::cell::RefCell::new(State { q: vec![0.0; n], qd: vec![0.0; n], qdd: vec![0.0; n] }),
            kinks_unlocated: std::cell::Cell::new(0usize),
        }
    }

    /// The refusal of the run at `t` s, for `e` ([`failure`]).
    fn fail(&self, t: f64, e: String) -> Failure {
        failure(self.file, t, e)
    }

    /// Where the run starts ([`Start`]): the free state `[q_f, qd_f]`, per free coordinate the
    /// stop it is held at from the start (its position), if any, and notes of starts taken as at
    /// a limit. Refuses a start outside the stops' limits or beyond [`MAX_FREE_RATE`].
    fn initial_state(&self) -> Result<Start, Failure> {
        let (mo, free, m, nf, limits) = (self.mo, self.free, self.m, self.nf, &self.limits);
        // At rest at 0 (a wheel at its nominal rate), or where --start says.
        let start = |f: usize| self.control.start_of(f);
        let mut y: Vec<f64> = free
            .iter()
            .map(|&f| start(f).map_or(0.0, |s| s.0))
            .chain(free.iter().map(|&f| start(f).and_then(|s| s.1).unwrap_or(m.coords[f].nominal_rate.unwrap_or(0.0))))
            .collect();
        // Per free coordinate, the stop it is held at (its position), if any.
        let mut held: Vec<Option<f64>> = vec![None; nf];
        // A start a rounding beyond a limit (`--start alpha=0.5236` for a 30 degree stop) is at it.
        let mut start_notes = Vec::new();
        for j in 0..nf {
            let Some((lo, hi)) = limits[j] else { continue };
            let limit = if y[j] > hi { hi } else { lo };
            if !(lo..=hi).contains(&y[j]) && (y[j] - limit).abs() <= START_ROUNDING {
                start_notes.push(format!(
                    "note: --stops: the free `{}` starts at {}, {} beyond its limit {} (within {START_ROUNDING}, a typed value's rounding): taken as at the limit",
                    m.coords[free[j]].name,
                    plain(y[j]),
                    crate::numbers::sig4((y[j] - limit).abs()),
                    plain(limit)
                ));
                y[j] = limit;
            }
        }
        if let Some(j) = (0..nf).find(|&j| limits[j].is_some_and(|(lo, hi)| !(lo..=hi).contains(&y[j]))) {
            let (lo, hi) = limits[j].unwrap_or_default();
            return Err(self.fail(
                mo.time[0],
                format!(
                    "--stops: the free `{}` starts at {}{}, outside its limits [{}, {}]: its stops cannot hold it from there",
                    m.coords[free[j]].name,
                    plain(y[j]),
                    if start(free[j]).is_some() { " (--start)" } else { " (at rest)" },
                    plain(lo),
                    plain(hi)
                ),
            ));
        }
        // A start beyond the divergence bound is refused before the run, with or without stops (a
        // stop had caught a rate of 1e300 at once, and the run had gone on with torques of 1e298).
        if let Some(j) = (0..nf).find(|&j| !y[nf + j].is_finite() || y[nf + j].abs() > MAX_FREE_RATE) {
            return Err(self.fail(
                mo.time[0],
                format!(
                    "the free `{}` starts at {:.3e} per second{}, beyond the {MAX_FREE_RATE:e} rad/s (or m/s) taken as diverged; a rate is in rad/s (a wheel at 11,400 rpm is 1193.8 rad/s)",
                    m.coords[free[j]].name,
                    y[nf + j],
                    if start(free[j]).is_some() { " (--start)" } else { " (its nominal rate)" }
                ),
            ));
        }
        // Started at rest on a stop (`--start` at a limit): held there from the start, not a contact
        // (the release check at the first sample frees it at once if it is pushed inward).
        for j in 0..nf {
            if let Some((lo, hi)) = limits[j]
                && y[nf + j] == 0.0
                && (y[j] == lo || y[j] == hi)
            {
                held[j] = Some(y[j]);
            }
        }
        Ok(Start { y, held, notes: start_notes })
    }

    /// The full state at weight `w` of interval `i` (0 at sample i, 1 at sample i + 1) with free
    /// state `y`: prescribed positions and rates by cubic Hermite, accelerations linearly; a held
    /// coordinate at rest at its stop.
    /// (`at_into` writes it into `st`, whose vectors have a slot per coordinate.)
    fn at_into(&self, st: &mut State, i: usize, w: f64, y: &[f64], held: &[Option<f64>]) {
        let (mo, free, nf, k) = (self.mo, self.free, self.nf, self.k);
        let j = (i + 1).min(k - 1);
        let span = mo.time[j] - mo.time[i];
        let (h00, h10, h01, h11) = hermite_basis(w);
        let hermite = |v: &Vec<f64>, d: &Vec<f64>| h00 * v[i] + h10 * span * d[i] + h01 * v[j] + h11 * span * d[j];
        for (c, ((v, d), dd)) in mo.q.iter().zip(&mo.qd).zip(&mo.qdd).enumerate() {
            (st.q[c], st.qd[c], st.qdd[c]) = (hermite(v, d), hermite(d, dd), dd[i] + w * (dd[j] - dd[i]));
        }
        for (j, &f) in free.iter().enumerate() {
            st.q[f] = held[j].unwrap_or(y[j]);
            st.qd[f] = if held[j].is_some() { 0.0 } else { y[nf + j] };
            st.qdd[f] = 0.0;
        }
    }

    /// [`Dynamics::at_into`] into a new state: its positions, rates and accelerations.
    fn at(&self, i: usize, w: f64, y: &[f64], held: &[Option<f64>]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.n;
        let mut st = State { q: vec![0.0; n], qd: vec![0.0; n], qdd: vec![0.0; n] };
        self.at_into(&mut st, i, w, y, held);
        (st.q, st.qd, st.qdd)
    }

    /// The free coordinates not held (their positions in `free`).
    fn active(&self, held: &[Option<f64>]) -> Vec<usize> {
        (0..self.nf).filter(|&j| held[j].is_none()).collect()
    }

    /// d/dt of the free state; a held coordinate does not move.
    /// (`deriv_on` with the torques `net`: the laws saturated as `net` says.)
    fn deriv_on(&self, net: &Net, i: usize, w: f64, y: &[f64], held: &[Option<f64>]) -> Result<Vec<f64>, String> {
        let (free, nf) = (self.free, self.nf);
        let st = &mut *self.scratch.borrow_mut();
        self.at_into(st, i, w, y, held);
        let mut d = vec![0.0; 2 * nf];
        // (Nothing held, the usual case: every free coordinate, without a list of them.)
        let act = if held.iter().all(Option::is_none) { None } else { Some(self.active(held)) };
        if act.as_ref().is_some_and(Vec::is_empty) {
            return Ok(d);
        }
        let idx = act.as_ref().map(|act| act.iter().map(|&j| free[j]).collect::<Vec<usize>>());
        let a = free_accelerations(net, idx.as_deref().unwrap_or(free), st)?;
        // (A moving coordinate's rate is its state's.)
        let mut set = |j: usize, aj: f64| (d[j], d[nf + j]) = (y[nf + j], aj);
        match &act {
            None => a.into_iter().enumerate().for_each(|(j, aj)| set(j, aj)),
            Some(act) => act.iter().zip(a).for_each(|(&j, aj)| set(j, aj)),
        }
        Ok(d)
    }

    /// [`Dynamics::deriv_on`] the torques as applied (the laws saturated).
    fn deriv(&self, i: usize, w: f64, y: &[f64], held: &[Option<f64>]) -> Result<Vec<f64>, String> {
        self.deriv_on(&self.net, i, w, y, held)
    }

    /// Releases a held coordinate whose acceleration at rest at its stop, were it free, points
    /// back inside its travel.
    fn release(&self, i: usize, w: f64, y: &[f64], held: &mut [Option<f64>]) -> Result<(), String> {
        let (nf, limits) = (self.nf, &self.limits);
        for j in 0..nf {
            let Some(at_stop) = held[j] else { continue };
            let mut trial = held.to_vec();
            trial[j] = None;
            let mut y0 = y.to_vec();
            (y0[j], y0[nf + j]) = (at_stop, 0.0);
            let a = self.deriv(i, w, &y0, &trial)?[nf + j];
            let upper = limits[j].is_some_and(|(_, hi)| at_stop == hi);
            if (upper && a < 0.0) || (!upper && a > 0.0) {
                held[j] = None;
            }
        }
        Ok(())
    }

    /// Each law's saturation (`Control::regimes`) at weight `w` of interval `i` with free state `y`.
    fn regimes(&self, i: usize, w: f64, y: &[f64], held: &[Option<f64>]) -> Result<Vec<i8>, String> {
        let (q, qd, qdd) = self.at(i, w, y, held);
        self.control.regimes(&State { q, qd, qdd })
    }

    /// Records sample `i` in `tally`, the free state there `y`: releases the held coordinates
    /// pushed back inward there (in `held`), then records the free coordinates' positions, rates
    /// and accelerations, which are held, their laws' torques, and the held ones' stop torques.
    fn record_sample(&self, i: usize, y: &[f64], held: &mut [Option<f64>], tally: &mut Tally) -> Result<(), Failure> {
        let (mo, free, nf, control) = (self.mo, self.free, self.nf, self.control);
        self.release(i, 0.0, y, held).map_err(|e| self.fail(mo.time[i], e))?;
        let a = self.deriv(i, 0.0, y, held).map_err(|e| self.fail(mo.time[i], e))?;
        for j in 0..nf {
            tally.held_at[j][i] = held[j].is_some();
            tally.out_q[j][i] = held[j].unwrap_or(y[j]);
            tally.out_qd[j][i] = y[nf + j];
            tally.out_qdd[j][i] = a[nf + j];
        }
        if !control.is_empty() {
            let (q, qd, qdd) = self.at(i, 0.0, y, held);
            let c =
                control.torques(&State { q, qd, qdd }, Saturation::Clamped).map_err(|e| self.fail(mo.time[i], e))?;
            for (j, &f) in free.iter().enumerate() {
                tally.applied[j][i] = c[f];
            }
        }
        if held.iter().any(Option::is_some) {
            let (q, qd, qdd) = self.at(i, 0.0, y, held);
            let tau = self.net.eval(&State { q, qd, qdd }).map_err(|e| self.fail(mo.time[i], e))?;
            for j in (0..nf).filter(|&j| held[j].is_some()) {
                tally.stop_torque[j] = tally.stop_torque[j].max(tau[free[j]].abs());
            }
        }
        Ok(())
    }

    /// The steps of interval `i`, `span` s long, from the free state `y` with `held` at its start
    /// and `steps_before` steps taken before it: how many, whether they are Radau IIA's (else
    /// RK4's), and the free dynamics' fastest rate there. Refused where that rate is not finite,
    /// or the run would take too many steps ([`Dynamics::check_budget`]).
    fn interval_steps(
        &self,
        i: usize,
        y: &[f64],
        held: &[Option<f64>],
        span: f64,
        steps_before: usize,
    ) -> Result<(usize, bool, f64), Failure> {
        let (mo, k, duration) = (self.mo, self.k, self.duration);
        // Over every free coordinate, a held one as if released (it may be within the interval),
        // and with any control law unsaturated (its gain inside the band it saturates outside).
        let lin = {
            let (q, qd, qdd) = self.at(i, 0.0, y, held);
            let linear = Net { saturation: Saturation::Linear, ..self.net };
            linearise(&linear, self.free, &q, &qd, &qdd).map_err(|e| self.fail(mo.time[i], e))?
        };
        let rate = lin.rate;
        if !rate.is_finite() {
            // (Had been "steps under 0.0e0 s", or a hint at stops and laws from the implicit step.)
            return Err(self.fail(
                mo.time[i],
                "the free dynamics' rates are not finite here (damping or stiffness over inertia beyond 64-bit floats): check the free coordinates' damping, stiffness and inertia, and the params file's groups".into(),
            ));
        }
        // The longest step for a run of `d` s here, and whether it is Radau IIA's: Radau IIA where
        // the fastest mode is a decay RK4 would have to resolve (a heavily damped gimbal, a stiff
        // servo), RK4 elsewhere. Both shorten as the run lengthens (their error over the whole run
        // stays within PHASE_BUDGET).
        // (A saturating law's kinks are located within the step, `Interval::advance`, so its long
        // steps do not span them. Its step is at most MAX_STEP_S, so it is looked for only where
        // that could win.)
        let step_for = |d: f64| -> (f64, bool) {
            let explicit = if rate > 0.0 { MAX_STEP_S.min(step_per_rate(rate, d) / rate) } else { MAX_STEP_S };
            let candidate = IMPLICIT_GAIN * explicit <= MAX_STEP_S;
            match candidate.then(|| implicit_step(&lin.system, d)).flatten() {
                Some(h) if h >= IMPLICIT_GAIN * explicit => (h, true),
                _ => (explicit, false),
            }
        };
        let (max_step, implicit) = step_for(duration);
        // (The ratio's rounding must not add a step: 0.01 / 0.001 is 10.000000000000002.)
        let steps = (span / max_step * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        let steps_total = steps_before + steps;
        // The steps so far and the rest of the run at this interval's step, with one more for
        // each interval left (its steps are rounded up): a run that would exceed the budget is
        // refused when its dynamics get that stiff, not after spending it (a 4 s motion sampled
        // every 80 us had been refused at 3.4 s: helper-67).
        let projected = steps_total
            .saturating_add(((mo.time[k - 1] - mo.time[i + 1]) / max_step) as usize)
            .saturating_add(k - 2 - i);
        self.check_budget(i, rate, (max_step, implicit), projected, &step_for)?;
        Ok((steps, implicit, rate))
    }

    /// Refuses a run whose `projected` steps (from interval `i` on at its steps of `max_step` s,
    /// Radau IIA's where `implicit`; `rate` the fastest rate there, `step_for` the step and
    /// integrator for a run of so many s) exceed [`MAX_STEPS`]: too long a motion (exit 3) or too
    /// stiff dynamics (exit 2). Past [`SLOW_STEPS`] says on stderr, once per process, that the
    /// run will take a while.
    fn check_budget(
        &self,
        i: usize,
        rate: f64,
        (max_step, implicit): (f64, bool),
        projected: usize,
        step_for: &dyn Fn(f64) -> (f64, bool),
    ) -> Result<(), Failure> {
        let (mo, k, duration) = (self.mo, self.k, self.duration);
        // Steps a run of `d` s of this motion would take at this interval's dynamics (one more
        // per sample interval, as in the projection).
        let intervals_per_s = if duration > 0.0 { (k - 1) as f64 / duration } else { 0.0 };
        let steps_for = |d: f64| d / step_for(d).0 + intervals_per_s * d;
        // A run longer than [`JUDGED_PART_S`] whose first JUDGED_PART_S would stay within
        // `steps`, at the steps a run that long takes, is long, not stiff: its length (its steps,
        // or the accuracy over its whole duration) makes the run long. (Judged at this run's
        // shorter steps, 300 s of a stiff spring had been "too stiff" where 20 s was "too long":
        // helper-66.) One no longer that does not fit is stiff, whatever its dynamics at this
        // instant: parts of it would be no shorter.
        let long_motion = |steps: usize| duration > JUDGED_PART_S && steps_for(JUDGED_PART_S) <= steps as f64;
        // How the step is bounded, for the messages (made only for one: this runs every interval).
        let bound = || {
            if implicit {
                format!(
                    "Radau IIA's, shorter the longer the run, for its error over the whole run to stay within {PHASE_BUDGET} of the free dynamics' modes; their fastest rate is {rate:.3e} per second"
                )
            } else {
                format!(
                    "at most {MAX_STEP_S} s, and shorter the longer the run, for RK4's error over the whole run to stay within {PHASE_BUDGET} of the free dynamics' fastest mode, {rate:.3e} per second"
                )
            }
        };
        if projected > MAX_STEPS {
            let too_long = long_motion(MAX_STEPS);
            let why = if too_long {
                // The longest part within half the budget (the steps lengthen as the part
                // shortens; the half leaves room for dynamics stiffer elsewhere in the motion).
                let fits = |d: f64| steps_for(d) <= MAX_STEPS as f64 / 2.0;
                let (mut lo, mut hi) = (0.0, duration);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if fits(mid) { lo = mid } else { hi = mid }
                }
                let part = crate::numbers::significant_floor(lo, 2);
                format!(
                    "the motion is too long for this integrator: {} s at steps of {max_step:.1e} s ({bound}) is over {MAX_STEPS} steps; replay it in parts of at most {part} s (each part's free coordinates start at rest unless --start gives them the previous part's end state)",
                    crate::numbers::plain(duration),
                    bound = bound(),
                )
            } else {
                format!(
                    "the free dynamics are too stiff for this integrator: their fastest rate is {rate:.3e} per second (damping or stiffness over inertia), which needs steps under {max_step:.1e} s, over {MAX_STEPS} steps in all for this {} s motion; check the free coordinates' damping, stiffness and inertia",
                    crate::numbers::sig4(duration)
                )
            };
            // A long motion is a resource limit (replay it in parts); stiff dynamics, a model to fix.
            let code = if too_long { 3 } else { 2 };
            return Err(Failure { code, ..self.fail(mo.time[i], why) });
        }
        if projected > SLOW_STEPS && !SLOW_SAID.swap(true, std::sync::atomic::Ordering::Relaxed) {
            let why = if long_motion(SLOW_STEPS) {
                format!("this {} s motion is long: the steps are {}", crate::numbers::plain(duration), bound())
            } else {
                format!(
                    "from t = {} s the free dynamics' fastest rate is {rate:.3e} per second (a stiff spring or damper, a high --control gain, a law feeding back positively: if that is not intended, check the free coordinates' stiffness, damping and laws)",
                    crate::numbers::plain(mo.time[i])
                )
            };
            eprintln!(
                "warning: {why}: {} steps of {max_step:.1e} s, about {projected} in all, which take a while (seconds to minutes)",
                if implicit { "Radau IIA" } else { "RK4" }
            );
        }
        Ok(())
    }

    /// Refuses a free state `y` at the end of the step from `t` s that is not finite or moves
    /// faster than [`MAX_FREE_RATE`]: the free motion diverged (the message says how it may have).
    fn check_diverged(&self, t: f64, y: &[f64]) -> Result<(), Failure> {
        let (free, nf, m, control, stops) = (self.free, self.nf, self.m, self.control, self.stops);
        if y.iter().any(|v| !v.is_finite()) {
            return Err(self.fail(t, "the free motion diverged (not finite)".into()));
        }
        if let Some(j) = (0..nf).find(|&j| y[nf + j].abs() > MAX_FREE_RATE) {
            return Err(self.fail(
                t,
                format!(
                    "the free motion diverged: `{}` moves at {:.3e} per second; {}",
                    m.coords[free[j]].name,
                    y[nf + j],
                    if control.drives(free[j]) {
                        "its --control law drives it away (a law that pushes along the rate or the displacement, `+b*alpha_dot` or `+k*alpha`, adds energy without bound; laws resist with negative gains)"
                    } else if stops {
                        "the torques on it are far beyond what its inertia can follow (check the parameters and the rates: a wheel speed in rpm given as rad/s, a spike in the motion file near this time?)"
                    } else {
                        "an unstable free coordinate (a negative stiffness, from the spec's gravity or a params file's groups) runs away without --stops, or the torques on it are far beyond what its inertia can follow (check the parameters and the motion file's rates near this time: a spike?)"
                    }
                ),
            ));
        }
        Ok(())
    }

    /// The run's notes and warnings for stderr: `notes` (the start's), then a warning of kinks
    /// left unlocated, then per free coordinate how it was integrated ([`Dynamics::free_note`])
    /// and what it met at its limits ([`Dynamics::limits_note`]), from `tally`.
    fn notes(&self, mut notes: Vec<String>, tally: &Tally) -> Vec<String> {
        let control = self.control;
        let kinks_unlocated = &self.kinks_unlocated;
        if kinks_unlocated.get() > 0 {
            notes.push(format!(
                "warning: --control-limit: {} integration step(s) had more than {} kinks (a law entering or leaving its limit: {MAX_KINKS_PER_STEP} per saturating law), a law chattering at its limit faster than the steps; {} of each were located and the rest of the step integrated across the others, less accurately there",
                kinks_unlocated.get(),
                MAX_KINKS_PER_STEP * control.saturating(),
                MAX_KINKS_PER_STEP * control.saturating()
            ));
        }
        for (j, &f) in self.free.iter().enumerate() {
            let driven = tally.applied[j].iter().any(|v| *v != 0.0) || control.drives(f);
            notes.push(self.free_note(j, driven, tally));
            notes.extend(self.limits_note(j, driven, tally));
        }
        notes
    }

    /// The note that free coordinate `j` (in the order of `free`; `driven` by a law) is free:
    /// where from, what acts on it, and by which integrator in how many steps.
    fn free_note(&self, j: usize, driven: bool, tally: &Tally) -> String {
        let f = self.free[j];
        let c = &self.m.coords[f];
        let (steps_total, implicit_steps, fastest) = (tally.steps_total, tally.implicit_steps, tally.fastest);
        format!(
            "note: `{}` is free: integrated from {} with {} ({}), {} in {steps_total} steps of at most {} s (the free dynamics' fastest rate: {:.3e} per second)",
            c.name,
            match self.control.start_of(f) {
                Some((q, qd)) => format!(
                    "{} {} at {} {} (--start)",
                    plain(q),
                    if c.is_revolute() { "rad" } else { "m" },
                    plain(qd.unwrap_or(c.nominal_rate.unwrap_or(0.0))),
                    if c.is_revolute() { "rad/s" } else { "m/s" }
                ),
                None if c.nominal_rate.is_some() => "rest at its nominal rate".to_string(),
                None => "rest at 0".to_string(),
            },
            if driven { "its --control law's torque applied to it" } else { "no torque applied to it" },
            // (Said only of what the spec gives it: the note had named a damping and a spring on
            // a gimbal that has neither: helper-74.)
            match (c.damping.is_some(), c.stiffness.is_some()) {
                (true, true) => "the spec's damping and spring on it act",
                (true, false) => "the spec's damping on it acts; it has no spring",
                (false, true) => "the spec's spring on it acts; it has no damping",
                (false, false) => "the spec gives it no damping and no spring",
            },
            match implicit_steps {
                0 => "RK4".to_string(),
                k if k == steps_total =>
                    "Radau IIA (implicit, order 5: the free dynamics are stiff, their fastest mode a decay)".to_string(),
                k => format!(
                    "RK4 and, in {k} of them where the free dynamics are stiff (their fastest mode a decay), Radau IIA (implicit, order 5),"
                ),
            },
            MAX_STEP_S,
            fastest
        )
    }

    /// The note or warning of free coordinate `j` (in the order of `free`; `driven` by a law) and
    /// its limits, from `tally`: with --stops its contacts and time held (or that it has no
    /// limits), without them where it leaves its limits; `None` when there is nothing to say.
    fn limits_note(&self, j: usize, driven: bool, tally: &Tally) -> Option<String> {
        let (mo, file, stops) = (self.mo, self.file, self.stops);
        let (impacts, held_s, impact_speed, stop_torque) =
            (&tally.impacts, &tally.held_s, &tally.impact_speed, &tally.stop_torque);
        let c = &self.m.coords[self.free[j]];
        let Some((lo, hi)) = c.limits else {
            // A wheel spins without stops by design.
            if stops && c.nominal_rate.is_none() {
                return Some(format!(
                    "warning: --stops: the free `{}` has no limits in the spec, so no stops: give it `limits: [lower, upper]`",
                    c.name
                ));
            }
            return None;
        };
        let span = if c.is_revolute() {
            format!(
                "[{}, {}] rad ([{}, {}] deg)",
                fixed(lo, 4),
                fixed(hi, 4),
                fixed(lo.to_degrees(), 1),
                fixed(hi.to_degrees(), 1)
            )
        } else {
            format!("[{}, {}] m", fixed(lo, 4), fixed(hi, 4))
        };
        let (rate, torque) = if c.is_revolute() { ("rad/s", "N m") } else { ("m/s", "N") };
        if stops {
            if impacts[j] == 0 && held_s[j] == 0.0 {
                Some(format!("note: --stops: the free `{}` stays within its limits {span}", c.name))
            } else if impacts[j] == 0 {
                Some(format!(
                    "note: --stops: the free `{}` starts on a stop of its limits {span}, is held there {} s in all, with no contact after; while held, `tau_{}` is the stop's load (up to {:.4e} {torque} at the samples)",
                    c.name,
                    fixed(held_s[j], 3),
                    c.name,
                    stop_torque[j]
                ))
            } else {
                let bounce = if self.restitution > 0.0 {
                    format!(
                        " (with --restitution {}: a bounce each, at rest once the bounces would die out within 1 ms)",
                        crate::numbers::sig4(self.restitution)
                    )
                } else {
                    String::new()
                };
                let held = if held_s[j] > 0.0 {
                    let load = if driven { "load plus its law's torque (the load " } else { "load (" };
                    format!(
                        "is held there {} s in all; while held, `tau_{}` is the stop's {load}up to {:.4e} {torque} at the samples)",
                        fixed(held_s[j], 3),
                        c.name,
                        stop_torque[j]
                    )
                } else if self.restitution == 0.0 {
                    "leaves them at once each time (pushed back inward at the contact: at rest there for no time)"
                        .to_string()
                } else {
                    "never comes to rest there".to_string()
                };
                Some(format!(
                    "note: --stops: the free `{}` reaches its stops {span} {} time(s){bounce}, at up to {} {rate}, and {held}",
                    c.name,
                    impacts[j],
                    fixed(impact_speed[j], 4)
                ))
            }
        } else {
            // Stops are not modelled without --stops: say where the free motion leaves the travel.
            // (`out_q[j]` is the free motion `integrate` writes into the motion.)
            tally.out_q[j].iter().position(|v| *v < lo || *v > hi).map(|i| {
                format!(
                    "warning: {file}: the free `{}` leaves its limits {span} at t = {} s (at {}); stops are not modelled (give --stops to stop it there), so from there on this is the motion without them",
                    c.name,
                    fixed(mo.time[i], 3),
                    fixed(tally.out_q[j][i], 4)
                )
            })
        }
    }
}

/// One integration step of an interval: its weights in the interval at its start, middle and end
/// (`w0`, `wh`, `w1`), its start time `t` (s) and its length `h` (s).
#[derive(Clone, Copy)]
struct Step {
    w0: f64,
    wh: f64,
    w1: f64,
    t: f64,
    h: f64,
}

impl Step {
    /// The weights of the rest of the step as integrated (from `wa`, `left` s of it, with the
    /// restitution `e`): the midpoint as the interval's division has it while the step is whole
    /// and inelastic.
    fn rest_weights(&self, e: f64, wa: f64, left: f64) -> (f64, f64, f64) {
        let Step { wh, w1, h, .. } = *self;
        if e == 0.0 && left == h { (wa, wh, w1) } else { (wa, 0.5 * (wa + w1), w1) }
    }
}

/// The part of an integration step left to integrate once the releases within it are resolved
/// ([`Interval::release_within`]).
struct Rest {
    /// The weight in the interval it starts at.
    wa: f64,
    /// The time it starts at (s).
    ta: f64,
    /// Its length (s).
    left: f64,
    /// The rest of the step with nothing released, when the release check computed it.
    unreleased: Option<Vec<f64>>,
}

/// The integrator of interval `i` of the motion (from sample `i` to `i + 1`): RK4, or Radau IIA
/// where `implicit`, with a saturating law's kinks located within its steps, and its stops.
struct Interval<'a> {
    d: &'a Dynamics<'a>,
    i: usize,
    implicit: bool,
}

impl Interval<'_> {
    /// One RK4 step of `dt` s from `y` at weight `wa` of the interval, through `wm` to `wb`.
    fn rk4(&self, y: &[f64], (wa, wm, wb): (f64, f64, f64), dt: f64, held: &[Option<f64>]) -> Result<Vec<f64>, String> {
        let (d, i) = (self.d, self.i);
        let add = |y: &[f64], k: &[f64], c: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + c * b).collect() };
        let k1 = d.deriv(i, wa, y, held)?;
        let k2 = d.deriv(i, wm, &add(y, &k1, dt / 2.0), held)?;
        let k3 = d.deriv(i, wm, &add(y, &k2, dt / 2.0), held)?;
        let k4 = d.deriv(i, wb, &add(y, &k3, dt), held)?;
        let mut y = y.to_vec();
        for (j, v) in y.iter_mut().enumerate() {
            *v += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        Ok::<Vec<f64>, String>(y)
    }

    /// The step of this stretch's integrator: RK4, or Radau IIA where the dynamics are stiff; `dt`
    /// s from `y` at the weights `w` (start, middle, end). Returns the state at its end.
    /// (With `trial`, a kink search's trial sub-step: Radau IIA's step taken once, not
    /// checked against its halves, and halved at most TRIAL_HALVINGS times to settle.)
    fn smooth_within(
        &self,
        y: &[f64],
        w: (f64, f64, f64),
        dt: f64,
        held: &[Option<f64>],
        trial: bool,
    ) -> Result<Vec<f64>, String> {
        let (d, i, control) = (self.d, self.i, self.d.control);
        if self.implicit {
            let rate = |wt: f64, y: &[f64]| d.deriv(i, wt, y, held);
            // The Jacobian with each saturating law on the side of its kinks the state
            // is on (differences across a narrow band had mixed both sides).
            let lin = |wt: f64, y: &[f64]| {
                if !control.saturates() {
                    return linearised_rates(&rate, wt, y);
                }
                let sides = d.regimes(i, wt, y, held)?;
                let net = Net { saturation: Saturation::Frozen(&sides), ..d.net };
                // (At the state itself the branch's rates are the law's.)
                linearised_rates(&|wt: f64, y: &[f64]| d.deriv_on(&net, i, wt, y, held), wt, y)
            };
            if trial {
                radau_once((&rate, &lin), y, (w.0, w.2), dt, TRIAL_HALVINGS, &lin(w.0, y)?).map(|(y, _)| y)
            } else {
                radau_iia(&rate, &lin, y, (w.0, w.2), dt)
            }
        } else {
            self.rk4(y, w, dt, held)
        }
    }

    /// [`Interval::smooth_within`], not a trial.
    fn smooth(&self, y: &[f64], w: (f64, f64, f64), dt: f64, held: &[Option<f64>]) -> Result<Vec<f64>, String> {
        self.smooth_within(y, w, dt, held, false)
    }

    /// Where, on the cubic Hermite interpolant of a part of a step from `y` at weight `wa` to
    /// `end` at `wb` (`left` s, both ends in the regime `before`), the regime first differs at
    /// one of HIDDEN_PROBES points (the fraction of the part), if it does: a saturation that
    /// begins and ends within it.
    fn hidden_saturation(
        &self,
        (y, wa): (&[f64], f64),
        (end, wb): (&[f64], f64),
        left: f64,
        before: &[i8],
        held: &[Option<f64>],
    ) -> Result<Option<f64>, String> {
        let (d, i) = (self.d, self.i);
        let (d0, d1) = (d.deriv(i, wa, y, held)?, d.deriv(i, wb, end, held)?);
        for k in 1..HIDDEN_PROBES {
            let s = k as f64 / HIDDEN_PROBES as f64;
            let (h00, h10, h01, h11) = hermite_basis(s);
            let ys: Vec<f64> =
                (0..y.len()).map(|c| h00 * y[c] + h10 * left * d0[c] + h01 * end[c] + h11 * left * d1[c]).collect();
            if d.regimes(i, wa + s * (wb - wa), &ys, held)? != before {
                return Ok::<_, String>(Some(s));
            }
        }
        Ok(None)
    }

    /// The step, integrated up to each kink of a saturating law it crosses in turn (where a
    /// law enters or leaves its limit, found by bisection on sub-steps) and on from just
    /// past it, so that no step spans a kink: across one, RK4 and Radau IIA lose their
    /// order (RK4 had been 1e-4 rad/s off at each kink). `dt` s from `y` at the weights `w`
    /// (start, middle, end); returns the state at its end.
    fn advance(&self, y: &[f64], w: (f64, f64, f64), dt: f64, held: &[Option<f64>]) -> Result<Vec<f64>, String> {
        let (d, i, control, implicit) = (self.d, self.i, self.d.control, self.implicit);
        if !control.saturates() {
            return self.smooth(y, w, dt, held);
        }
        let (mut y, mut wa, mut left, mut mid) = (y.to_vec(), w.0, dt, w.1);
        for _ in 0..MAX_KINKS_PER_STEP * control.saturating() {
            let before = d.regimes(i, wa, &y, held)?;
            // A step that does not settle (Radau IIA's iterations across a kink, where
            // its Jacobian is the other side's) may have a kink within it too.
            // How far into the rest of the step the kink search looks (less where a
            // saturation begins and ends within it).
            let mut reach = 1.0;
            let failure = match self.smooth(&y, (wa, mid, w.2), left, held) {
                // (Probed in RK4's steps, which resolve the fastest mode, not in Radau
                // IIA's, whose interpolant overshoots across a stiff decay they step over.)
                Ok(end) if d.regimes(i, w.2, &end, held)? == before => {
                    let probed = if implicit {
                        None
                    } else {
                        self.hidden_saturation((&y, wa), (&end, w.2), left, &before, held)?
                    };
                    match probed {
                        None => return Ok(end),
                        Some(s) => {
                            reach = s;
                            None
                        }
                    }
                }
                Ok(_) => None,
                Err(e) => Some(e),
            };
            let part = |f: f64, trial: bool| {
                let wf = wa + f * (w.2 - wa);
                self.smooth_within(&y, (wa, 0.5 * (wa + wf), wf), f * left, held, trial)
            };
            // Where the first sub-step ends past a kink (or does not settle; trial
            // sub-steps with `trial`), and the state there.
            let locate = |trial: bool| {
                let f = reach
                    * bisect(|g| match part(g * reach, trial) {
                        Ok(yf) => Ok::<bool, String>(d.regimes(i, wa + g * reach * (w.2 - wa), &yf, held)? != before),
                        Err(_) => Ok(true),
                    })?;
                let past = part(f, false)?;
                Ok::<_, String>((f, d.regimes(i, wa + f * (w.2 - wa), &past, held)? != before, past))
            };
            // Trial sub-steps that are not let settle are the cheap search; where one
            // before the kink needs more halvings than a trial's (a law's band narrower
            // than the Jacobian's differences), the search is made again with them.
            let (mut f, mut kink, mut past) = locate(true)?;
            if !kink {
                (f, kink, past) = locate(false)?;
            }
            if let Some(e) = failure
                && !kink
            {
                // Not a kink: the step fails on its own.
                return Err(e);
            }
            (y, wa, left) = (past, wa + f * (w.2 - wa), left * (1.0 - f));
            mid = 0.5 * (wa + w.2);
        }
        let end = self.smooth(&y, (wa, mid, w.2), left, held)?;
        if d.regimes(i, w.2, &end, held)? != d.regimes(i, wa, &y, held)? {
            d.kinks_unlocated.set(d.kinks_unlocated.get() + 1);
        }
        Ok(end)
    }

    /// The sub-step (RK4 or Radau IIA, as the stretch's steps) from `y` at weight `wa` over
    /// the fraction `f` of `left` s, of a step that ends at weight `w1`.
    fn sub_step(
        &self,
        w1: f64,
        y: &[f64],
        wa: f64,
        left: f64,
        f: f64,
        held: &[Option<f64>],
    ) -> Result<Vec<f64>, String> {
        let wf = wa + f * (w1 - wa);
        self.advance(y, (wa, 0.5 * (wa + wf), wf), f * left, held)
    }

    /// Integrates one step from the free state `y` (with `held`), updating both, and counting its
    /// contacts and time held in `tally`: the releases within it ([`Interval::release_within`]),
    /// then the rest of it, through the contacts with the stops ([`Interval::contacts_within`])
    /// with --stops. Refuses a free motion that diverged ([`Dynamics::check_diverged`]).
    fn step(
        &self,
        step: Step,
        y: &mut Vec<f64>,
        held: &mut Vec<Option<f64>>,
        tally: &mut Tally,
    ) -> Result<(), Failure> {
        let d = self.d;
        // From when in this step each coordinate is held (for the time held).
        let mut since = vec![step.t; d.nf];
        let rest = self.release_within(step, y, held, &since, &mut tally.held_s)?;
        if rest.left <= 0.0 {
            // Released at the step's very end: nothing left to integrate.
        } else if d.stops {
            *y = self.contacts_within(step, y, rest, held, &mut since, tally)?;
        } else {
            *y = match rest.unreleased {
                Some(end) => end,
                None => self
                    .advance(y, step.rest_weights(d.restitution, rest.wa, rest.left), rest.left, held)
                    .map_err(|e| d.fail(rest.ta, e))?,
            };
        }
        d.check_diverged(step.t, y)?;
        for j in (0..d.nf).filter(|&j| held[j].is_some()) {
            tally.held_s[j] += step.t + step.h - since[j];
        }
        Ok(())
    }

    /// A held coordinate whose release comes within the step: the step is integrated
    /// held up to the release (found by bisection on sub-steps, as a contact is), and
    /// from there free. The rest of the step, from `(y, wa, ta, left)`, is as any step.
    /// Updates `y` and `held` to the rest's start, and the time each released coordinate was
    /// held (from `since`) in `held_s`; returns the rest ([`Rest`]).
    fn release_within(
        &self,
        step: Step,
        y: &mut Vec<f64>,
        held: &mut Vec<Option<f64>>,
        since: &[f64],
        held_s: &mut [f64],
    ) -> Result<Rest, Failure> {
        let (d, i, nf) = (self.d, self.i, self.d.nf);
        let Step { w0, w1, t, h, .. } = step;
        let (mut wa, mut ta, mut left) = (w0, t, h);
        let e = d.restitution;
        // The rest of the step with nothing released, when the release check computed it.
        let mut unreleased: Option<Vec<f64>> = None;
        while held.iter().any(Option::is_some) {
            let released = |f: f64, y: &[f64]| -> Result<bool, Failure> {
                let yf = self.sub_step(w1, y, wa, left, f, held).map_err(|e| d.fail(ta, e))?;
                let mut trial = held.clone();
                d.release(i, wa + f * (w1 - wa), &yf, &mut trial).map_err(|e| d.fail(ta, e))?;
                Ok(trial != *held)
            };
            let end = self.advance(y, step.rest_weights(e, wa, left), left, held).map_err(|e| d.fail(ta, e))?;
            let mut trial = held.clone();
            d.release(i, w1, &end, &mut trial).map_err(|e| d.fail(ta, e))?;
            if trial == *held {
                unreleased = Some(end);
                break;
            }
            let b = bisect(|f| released(f, y))?;
            *y = self.sub_step(w1, y, wa, left, b, held).map_err(|e| d.fail(ta, e))?;
            let wb = wa + b * (w1 - wa);
            let was = held.clone();
            d.release(i, wb, y, held).map_err(|e| d.fail(ta, e))?;
            for j in (0..nf).filter(|&j| was[j].is_some() && held[j].is_none()) {
                held_s[j] += ta + b * left - since[j];
                // Free from here, at rest at the stop.
                (y[j], y[nf + j]) = (was[j].unwrap_or(y[j]), 0.0);
            }
            (wa, ta, left) = (wb, ta + b * left, left * (1.0 - b));
            if left <= 0.0 {
                break;
            }
        }
        Ok(Rest { wa, ta, left, unreleased })
    }

    /// Stops: the step is integrated up to each contact in turn (the earliest of those
    /// the step passes, found by bisection on sub-steps), the velocity reversed
    /// and scaled by `e` there (inelastic, `e` = 0: at rest), and the rest of the step
    /// integrated from it. A coordinate comes to rest at its stop, held there, when the
    /// push toward it would end all the bounces that follow within BOUNCE_REST_S (they
    /// take 2 e v / (a (1 - e)) in all; at once when inelastic), when one flight would
    /// be shorter than a nanosecond, or after MAX_BOUNCES_PER_STEP contacts in one
    /// step; pushed back inward at the contact, it leaves the stop from rest there.
    /// From `y` over the `rest` of the step; comes to rest updates `held` and `since`, the
    /// contacts go into `tally`. Returns the free state at the step's end.
    fn contacts_within(
        &self,
        step: Step,
        y: &[f64],
        rest: Rest,
        held: &mut [Option<f64>],
        since: &mut [f64],
        tally: &mut Tally,
    ) -> Result<Vec<f64>, Failure> {
        let (d, i, nf, limits) = (self.d, self.i, self.d.nf, &self.d.limits);
        let (w1, e) = (step.w1, d.restitution);
        let Rest { mut wa, ta, mut left, mut unreleased } = rest;
        let past = |y: &[f64], j: usize, held: &[Option<f64>]| {
            held[j].is_none() && limits[j].is_some_and(|(lo, hi)| y[j] > hi || y[j] < lo)
        };
        let (mut ys, mut ts, mut events) = (y.to_vec(), ta, 0usize);
        let y = loop {
            let end = match unreleased.take() {
                Some(end) => end,
                None => self.advance(&ys, step.rest_weights(e, wa, left), left, held).map_err(|e| d.fail(ts, e))?,
            };
            let crossing: Vec<usize> = (0..nf).filter(|&j| past(&end, j, held)).collect();
            if crossing.is_empty() || !end.iter().all(|v| v.is_finite()) {
                break end;
            }
            let at = |f: f64| self.sub_step(w1, &ys, wa, left, f, held);
            let mut first = (crossing[0], 1.0);
            for &j in &crossing {
                let b = bisect(|f| Ok::<bool, Failure>(past(&at(f).map_err(|e| d.fail(ts, e))?, j, held)))?;
                if b < first.1 {
                    first = (j, b);
                }
            }
            let (j, f) = first;
            let mut yc = at(f).map_err(|e| d.fail(ts, e))?;
            let (lo, hi) = limits[j].unwrap_or_default();
            let (stop, out) = if (yc[j] - hi).abs() <= (yc[j] - lo).abs() { (hi, 1.0) } else { (lo, -1.0) };
            let speed = yc[nf + j];
            let time = ts + f * left;
            tally.impacts[j] += 1;
            tally.impact_speed[j] = tally.impact_speed[j].max(speed.abs());
            tally.contacts[j].push(Contact { time, speed: speed.abs() });
            events += 1;
            (yc[j], yc[nf + j]) = (stop, -e * speed);
            let wc = wa + f * (w1 - wa);
            let toward = d.deriv(i, wc, &yc, held).map_err(|e| d.fail(time, e))?[nf + j] * out;
            let flight = if toward > 0.0 { 2.0 * e * speed.abs() / toward } else { f64::INFINITY };
            if flight <= 1e-9 || (e < 1.0 && flight <= BOUNCE_REST_S * (1.0 - e)) || events >= MAX_BOUNCES_PER_STEP {
                held[j] = Some(stop);
                since[j] = time;
                yc[nf + j] = 0.0;
            }
            (ys, wa, ts, left) = (yc, wc, time, left * (1.0 - f));
            if left <= 0.0 {
                break ys;
            }
        };
        Ok(y)
    }
}
