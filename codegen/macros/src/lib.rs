//! `lagrangen_macros::model!("model/robot.toml")` expands to a module, named after
//! the model, with the same API as `generated/src/<model>.rs` (`Params`, `PARAMS`,
//! `Coeffs`, `coeffs`, `mass_matrix`, `coriolis`, `gravity`, `dynamics`,
//! `inverse_dynamics`). The path is relative to the calling crate's
//! `CARGO_MANIFEST_DIR`; the crate is rebuilt when the model file changes. This
//! crate is plumbing only: parse the literal, call `lagrangen::generate`, and turn
//! errors into `compile_error!` pointing at the literal.

use proc_macro::TokenStream;
use quote::{format_ident, quote};
use std::path::PathBuf;
use syn::LitStr;

/// Expands to `pub mod <model name> { … }` for the model file at the given path.
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let lit = match syn::parse::<LitStr>(input) {
        Ok(l) => l,
        Err(e) => return e.to_compile_error().into(),
    };
    expand(&lit).unwrap_or_else(|e| e.to_compile_error()).into()
}

fn expand(lit: &LitStr) -> Result<proc_macro2::TokenStream, syn::Error> {
    let rel = lit.value();
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .ok_or_else(|| {
            syn::Error::new(
                lit.span(),
                "CARGO_MANIFEST_DIR is not set; call the macro from a Cargo build",
            )
        })?;
    let path = dir.join(&rel);
    let bytes = std::fs::read(&path).map_err(|e| {
        syn::Error::new(
            lit.span(),
            format!("cannot read model file `{}`: {e}", path.display()),
        )
    })?;
    let generated = lagrangen::generate(&rel, &bytes).map_err(|e| {
        // Every diagnostic, each with the model file's line and column.
        let lines: Vec<String> = e
            .diagnostics
            .iter()
            .map(lagrangen::Diagnostic::one_line)
            .collect();
        syn::Error::new(
            lit.span(),
            format!("the model is wrong:\n{}", lines.join("\n")),
        )
    })?;
    let name = format_ident!("{}", generated.dynamics.model.name);
    let body = generated.rust_tokens();
    let tracked = path.to_string_lossy().into_owned();
    Ok(quote! {
        pub mod #name {
            #body
            // Makes Cargo rebuild the calling crate when the model file changes.
            const _: &[u8] = include_bytes!(#tracked);
        }
    })
}
