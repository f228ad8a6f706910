//! # gyrodyn-replay
//!
//! Replaying measured head motion through the neck-torque equation and validating it against
//! measured torque, for the thesis's validation rig (Devos 2024, Chapter 6): a 3D-printed skull on
//! a C1 vertebra on an ATI Gamma force/torque sensor on a board turned by hand in lateral flexion,
//! one gyroscope on the crown, tracked by an NDI Aurora (sensor1 on the skull, sensor2 on the
//! cage).
//!
//! The crate is a library of small, tested pieces, and one pipeline that assembles them:
//!
//! - [`signal`]: Butterworth low-pass design (second-order sections, identical to scipy's),
//!   causal and zero-phase filtering, Savitzky–Golay smoothing and derivatives, central
//!   differences.
//! - [`series`]: time series, `hh:mm:ss.fff` parsing, units, dropout detection and interpolation,
//!   linear and cubic-spline interpolation, uniform resampling.
//! - [`align`]: lag between two recordings by bounded cross-correlation with sub-sample
//!   refinement; constant offset from a static window.
//! - [`metrics`]: RMSE, nRMSE (RMSE over the measured range), maximum error.
//! - [`rig`]: readers for the Aurora and ATI CSV exports and one experiment's files
//!   ([`csv_hints`]: the wording of their problems, shared with the CLI's tables).
//! - [`kinematics`]: the head angle phi and the cage angles from the 5-DOF sensors' coil axes,
//!   the board axis from the data, the position check.
//! - [`fit`]: ordinary least squares with standard errors and a scaled condition number.
//! - [`pipeline`]: the recommended pipeline (every constant in [`pipeline::PipelineConfig`]),
//!   the regressors of the neck-torque equation plus the rig's terms, group fitting, and
//!   leave-one-experiment-out validation.
//! - [`plot`]: an SVG of predicted vs measured torque with the error below.
//!
//! The pipeline's defaults, and why (the data study is `examples/thesis_study.rs`):
//! phi from sensor1's coil axis about the fitted board axis, zero over the first 1 s, 6th-order
//! zero-phase Butterworth at 4 Hz (the motor's electromagnetic interference sits above ~6 Hz in
//! the tracker data, the head's rocking mode near 2–2.5 Hz must pass), derivatives by central
//! differences; sensor1's head-frame translational acceleration and level displacement from
//! positions filtered like phi, at 4 Hz (chosen by nested cross-validation,
//! `examples/filter_nested_cv.rs`);
//! the cage's roll relative to the skull from sensor2's coil axis at 3 Hz, and its share that acts
//! late through a 1 s first-order lag (chosen by nested cross-validation); 40 Hz signals evaluated
//! at the torque's 62.5 Hz sample times by not-a-knot splines; the lag by cross-correlation
//! (2 Hz, ±1 s) of the torque with sin(phi), refined once against the model; the torque offset
//! from the samples outside the two motion sets. The study and its results are in the crate's `README.md`.
//!
//! A first use: low-pass a signal without phase shift, and read one experiment of the rig.
//!
//! ```
//! use gyrodyn_replay::{rig::Experiment, signal};
//! // 6th-order Butterworth at 2 Hz, forward and backward, on a signal sampled at 62.5 Hz.
//! let x: Vec<f64> = (0..500).map(|i| (i as f64 / 62.5).sin() + 0.1 * (i as f64).sin()).collect();
//! let smooth = signal::lowpass_zero_phase(&x, 6, 2.0, 62.5)?;
//! assert_eq!(smooth.len(), x.len());
//! // One experiment's six files (`aurora-<exp>-raw-{init,a,b,lag}.csv`, `force-<exp>-raw{-init,}.csv`).
//! let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/thesis-data");
//! if dir.join("aurora-exp1-1-raw-a.csv").exists() {
//!     let exp = Experiment::load(&dir, "exp1-1")?;
//!     assert!(!exp.force.lateral_torque().is_empty()); // N m about the flexion axis (-Mx)
//! }
//! # Ok::<(), gyrodyn_replay::Error>(())
//! ```

pub mod align;
pub mod csv_hints;
pub mod error;
pub mod fit;
pub mod kinematics;
pub mod metrics;
pub mod pipeline;
pub mod plot;
pub mod rig;
pub mod series;
pub mod signal;

pub use error::{Error, Result};
/// The linear-algebra crate of this crate's API (`fit::least_squares` takes a `DMatrix`, the
/// kinematics `Vector3`s): use it through this path to get the matching version.
pub use nalgebra;
