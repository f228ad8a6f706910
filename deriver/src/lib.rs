//! gyrodyn-deriver: exact equations of motion for a head carrying gyroscopes.
//!
//! The pipeline (see `ARCHITECTURE.md`): spec -> model -> chains ->
//! kinematics -> energies -> Euler–Lagrange -> equations -> emit.

pub mod angle;
pub mod geom;
pub mod poly;
pub mod rational;

pub use rational::Q;
pub mod chains;
pub mod diag;
pub mod energy;
pub mod expr;
pub mod kinematics;
pub mod lagrange;
pub mod model;
pub mod spec;
pub mod units;
pub mod yaml;
