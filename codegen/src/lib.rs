//! gyrodyn-codegen: the `derive!()` proc-macro.
//!
//! ```
//! mod single_gyro {
//!     // (In your crate: "specs/single_gyro.yaml", relative to your Cargo.toml.)
//!     gyrodyn_codegen::derive!("../specs/single_gyro.yaml");
//! }
//! use single_gyro::{Model, Params};
//! let model = Model::new(Params { z_H: 0.08, ..Params::default() });
//! // phi, alpha, gamma (rad); their rates (the wheel at 11,400 rpm); accelerations.
//! let (q, qd, qdd) = ([0.1, 0.2, 0.0], [0.3, -0.4, 1193.8], [0.5, -1.0, 0.0]);
//! let tau = model.inverse_dynamics(&q, &qd, &qdd); // [tau_phi, tau_alpha, tau_gamma], N m
//! // M(q) qdd + h(q, qd) is the same torque, and forward dynamics gives qdd back.
//! let (m, h) = (model.mass_matrix(&q), model.bias_forces(&q, &qd));
//! for i in 0..3 {
//!     let split = (0..3).map(|j| m[i][j] * qdd[j]).sum::<f64>() + h[i];
//!     assert!((split - tau[i]).abs() < 1e-12);
//! }
//! let back = model.forward_dynamics(&q, &qd, &tau);
//! assert!(back.iter().zip(&qdd).all(|(a, b)| (a - b).abs() < 1e-9));
//! ```
//!
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`. The
//! macro expands, in the calling module, to `Params`, `DOF`, `COORDINATES`,
//! `LIMITS`, `NOMINAL_RATES` and `Model` (see `gyrodyn-emit` for what they
//! contain). A layout beyond the default resource limits (64 gyroscopes,
//! 2,000,000 terms per expression, 20,000 terms in `Model::new`'s constants, 1 MiB of YAML...)
//! names the limit it needs: `derive!("specs/big.yaml", max_gyroscopes = 100, max_terms =
//! 5_000_000)`. In a `#![no_std]` crate, `derive!("specs/x.yaml", math = libm)` calls `libm`
//! (which the crate then depends on: if its `Cargo.toml` does not name `libm`, the macro's error
//! at `math` says to add it) instead of `std`'s `f64::sin_cos` (the default math in a library
//! whose `src/lib.rs` is `#![no_std]` is an error saying to write `math = libm`; `math = std`
//! written out skips that check); the choice is per call,
//! so crates that differ in it can share a build.
//! Cargo rebuilds the calling crate when the YAML changes (it compares the file's
//! modification time with the last build's: a spec that is a symlink retargeted to an older
//! file, or a file replaced by an older copy, is not seen as changed; `touch` it). A bad spec is a
//! `compile_error!` at the macro call naming the file, line and key; the
//! spec's warnings are compiler warnings there (deprecation notes, the one
//! warning mechanism stable Rust gives a proc-macro).
//!
//! Call it once per module, best a module of its own: the items it defines have fixed names
//! (the public ones above, the private functions `sin_cos`, `sin` and `cos`, and the hidden
//! constant `GYRODYN_DERIVE_IS_CALLED_ONCE_PER_MODULE`), so a second call in the same module, or
//! an item of one of those names beside it, is a "defined multiple times" error, the first of
//! which names that constant:
//!
//! ```compile_fail,E0428
//! mod twice {
//!     gyrodyn_codegen::derive!("../specs/single_gyro.yaml");
//!     // error[E0428]: the name `GYRODYN_DERIVE_IS_CALLED_ONCE_PER_MODULE` is defined multiple times
//!     gyrodyn_codegen::derive!("../specs/passive_gimbal.yaml");
//! }
//! ```
//!
//! The expansion uses the prelude's `Option`, `Some`,
//! `None`, `Default`, `Clone`, `Copy`, `Debug`, `PartialEq` and the primitive `f64`, `usize`,
//! `bool` and `str`; a module that defines items of those names itself should call the macro in a
//! child module. Its items `#[allow]` `non_snake_case` (the spec's names, `I_Wzz`), `dead_code`
//! and clippy's groups, so a module under `#[forbid(...)]` of one of those cannot hold the call
//! (rustc's E0453); `deny` works. Large layouts expand to code rustc compiles: no expression nests deeper than
//! `gyrodyn_emit::MAX_EXPRESSION_DEPTH` operations (longer ones are bound to `let`s or accumulated
//! in statements), no function binds more than `gyrodyn_emit::MAX_LETS` temporaries with `let`
//! (more are elements of one array), and a `Params` of more fields than 64 compares field by
//! field. A layout of dozens of gyroscopes takes the macro a minute or more to expand, because
//! cargo builds proc-macros unoptimised: set `[profile.dev.package.gyrodyn-codegen] opt-level = 3`
//! and `[profile.release.build-override] opt-level = 3` in your workspace's Cargo.toml (about
//! 8-10 times faster), and keep such a layout in a crate of its own so that other edits do not
//! expand it again.
//!
//! This crate is deliberately thin: it parses the string literal and calls
//! `gyrodyn_emit::expand_macro`, an ordinary function shared with the CLI
//! and the tests. Call the macro by its path (`gyrodyn_codegen::derive!`)
//! rather than importing it, since `derive` also names the built-in
//! attribute.

use proc_macro::TokenStream;
/// Expands to the equations of motion of the spec at the given path. Options: the resource
/// limits (`max_gyroscopes`, `max_terms`, `max_constant_terms`, `max_spec_bytes`,
/// `max_yaml_nodes`, `max_yaml_depth`, `max_yaml_aliases`, `max_expression_chars`: `derive!("big.yaml",
/// max_terms = 5_000_000)`), as the CLI's `--max-...` flags; and `math = libm` for `#![no_std]`.
#[proc_macro]
pub fn derive(input: TokenStream) -> TokenStream {
    let args = match syn::parse::<gyrodyn_emit::MacroArgs>(input) {
        Ok(a) => a,
        Err(e) => return e.into_compile_error().into(),
    };
    let (lit, limits, math, math_span) = (&args.path, &args.limits, args.math, args.math_span);
    let Some(dir) = std::env::var_os("CARGO_MANIFEST_DIR") else {
        return syn::Error::new(lit.span(), "CARGO_MANIFEST_DIR is not set; derive!() must be expanded by cargo")
            .into_compile_error()
            .into();
    };
    let var = |k: &str| std::env::var(k).ok();
    if let Err(msg) = gyrodyn_emit::check_math_for_crate(math, math_span.is_some(), std::path::Path::new(&dir), var) {
        return syn::Error::new(math_span.unwrap_or_else(|| lit.span()), msg).into_compile_error().into();
    }
    let path = lit.value();
    // The engine never panics on input; should a bug make it, report it
    // as a compile error rather than a crashed compiler.
    let result = std::panic::catch_unwind(|| {
        gyrodyn_emit::expand_macro(&path, std::path::Path::new(&dir), math, limits, lit.span())
    });
    match result {
        Ok(Ok(tokens)) => tokens.into(),
        // (At the option the error names when it was written: `max_gyroscopes = 0`.)
        Ok(Err(msg)) => syn::Error::new(args.error_span(&msg), msg).into_compile_error().into(),
        Err(_) => {
            syn::Error::new(lit.span(), format!("gyrodyn: internal error while expanding `{path}`; please report it"))
                .into_compile_error()
                .into()
        }
    }
}
