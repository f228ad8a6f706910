//! gyrodyn-codegen: the `derive!()` proc-macro.
//!
//! ```ignore
//! mod single_gyro {
//!     gyrodyn_codegen::derive!("specs/single_gyro.yaml");
//! }
//! let model = single_gyro::Model::new(single_gyro::Params::default());
//! let tau = model.inverse_dynamics(&[0.1, 0.2, 0.0], &[0.3, -0.4, 1193.8], &[0.0; 3]);
//! ```
//!
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`. The
//! macro expands, in the calling module, to `Params`, `DOF`,
//! `COORDINATES` and `Model` (see `gyrodyn-emit` for what they contain).
//! Cargo rebuilds the calling crate when the YAML changes. A bad spec is a
//! `compile_error!` at the macro call naming the file, line and key; the
//! spec's warnings are compiler warnings there (deprecation notes, the one
//! warning mechanism stable Rust gives a proc-macro).
//!
//! This crate is deliberately thin: it parses the string literal and calls
//! `gyrodyn_emit::expand_macro`, an ordinary function shared with the CLI
//! and the tests. Call the macro by its path (`gyrodyn_codegen::derive!`)
//! rather than importing it, since `derive` also names the built-in
//! attribute.

use proc_macro::TokenStream;

/// Expands to the equations of motion of the spec at the given path.
#[proc_macro]
pub fn derive(input: TokenStream) -> TokenStream {
    let lit = match syn::parse::<syn::LitStr>(input) {
        Ok(l) => l,
        Err(e) => {
            return syn::Error::new(
                e.span(),
                "expected the spec's path as a string literal: derive!(\"specs/x.yaml\")",
            )
            .into_compile_error()
            .into();
        }
    };
    let math = if cfg!(feature = "libm") { gyrodyn_emit::Math::Libm } else { gyrodyn_emit::Math::Std };
    let Ok(dir) = std::env::var("CARGO_MANIFEST_DIR") else {
        return syn::Error::new(lit.span(), "CARGO_MANIFEST_DIR is not set; derive!() must be expanded by cargo")
            .into_compile_error()
            .into();
    };
    let path = lit.value();
    // The engine never panics on input; should a bug make it, report it
    // as a compile error rather than a crashed compiler.
    let result =
        std::panic::catch_unwind(|| gyrodyn_emit::expand_macro(&path, std::path::Path::new(&dir), math, lit.span()));
    match result {
        Ok(Ok(tokens)) => tokens.into(),
        Ok(Err(msg)) => syn::Error::new(lit.span(), msg).into_compile_error().into(),
        Err(_) => {
            syn::Error::new(lit.span(), format!("gyrodyn: internal error while expanding `{path}`; please report it"))
                .into_compile_error()
                .into()
        }
    }
}
