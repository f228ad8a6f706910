//! gyrodyn-deriver: exact equations of motion for a head carrying gyroscopes.
//!
//! The pipeline (see `ARCHITECTURE.md`): spec -> model -> chains ->
//! kinematics -> energies -> Euler–Lagrange -> equations -> emit.

pub mod angle;
pub mod geom;
pub mod poly;
pub mod rational;

pub use rational::Q;
