//! gyrodyn-tests: an independent numeric oracle for the gyrodyn engine.
//!
//! The symbolic engine (`gyrodyn-deriver`) derives exact equations of
//! motion by the Euler–Lagrange method. This crate recomputes the same
//! generalised forces a completely different way — recursive Newton–Euler
//! inverse dynamics in plain `f64` with `nalgebra` ([`oracle`]) — reading
//! only the resolved [`gyrodyn_deriver::model::Model`] and evaluating its
//! constant geometry numerically. The integration tests in `tests/`
//! compare the two at many random states for every tree-placed layout in
//! `specs/`, and check the oracle against itself (symmetric positive
//! definite mass matrix, `2K = qdᵀ M qd`, power balance) and against the
//! hand-derived equations of the single-gyroscope system. [`scratch`] gives
//! the workspace's tests directories that are removed when the test ends.

pub mod oracle;
pub mod random;
pub mod scratch;

/// `derive!()` of `tests/specs/markdown_notes.yaml`, whose notes are Markdown that rustdoc would
/// run as doctests or refuse as HTML had they been copied verbatim into the doc comments: the
/// README's test command (its doctests) and CI's `cargo doc -D warnings` check the escaping.
#[allow(missing_docs)]
pub mod markdown_notes {
    gyrodyn_codegen::derive!("specs/markdown_notes.yaml");
}
