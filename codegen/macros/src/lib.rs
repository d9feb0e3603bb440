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

/// Expands to `pub mod <model name> { … }` for the model file at the given path;
/// `model!("path", trig = "inline")` emits the branch-free inline sine/cosine
/// instead of `T::sin`/`T::cos` (overriding the model file's `[emit] trig`).
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let args = match syn::parse::<Args>(input) {
        Ok(a) => a,
        Err(e) => return e.to_compile_error().into(),
    };
    let e = match expand(&args.path, args.trig) {
        Ok(e) => e,
        Err(e) => return e.to_compile_error().into(),
    };
    // The items in one call into the compiler's lexer: `proc_macro2`'s
    // `from_str` would first lex them all again with its own lexer as a check,
    // and building them token by token crosses the proc-macro bridge per token.
    // The emitter's source is valid Rust (`generated/` is the same text through `syn`).
    let items: proc_macro2::TokenStream = e
        .items
        .parse::<TokenStream>()
        .expect("the emitter writes valid Rust tokens")
        .into();
    let (name, tracked, doc) = (format_ident!("{}", e.name), e.tracked, e.doc);
    quote! {
        #(#[doc = #doc])*
        #[allow(non_snake_case, clippy::approx_constant, clippy::excessive_precision)]
        pub mod #name {
            #items
            // Makes Cargo rebuild the calling crate when the model file changes.
            const _: &[u8] = include_bytes!(#tracked);
        }
    }
    .into()
}

/// What `model!` expands to, before it becomes tokens.
#[derive(Debug)]
struct Expansion {
    /// The module's name (the model's name, an identifier).
    name: String,
    /// The module's items as Rust source.
    items: String,
    /// The module's documentation, one line each.
    doc: Vec<String>,
    /// The model file, for `include_bytes!`.
    tracked: String,
}

/// `"path"` or `"path", trig = "inline"`.
struct Args {
    path: LitStr,
    trig: Option<lagrangen::TrigMode>,
}

impl syn::parse::Parse for Args {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<Args> {
        let path: LitStr = input.parse()?;
        let mut trig = None;
        if input.peek(syn::Token![,]) {
            input.parse::<syn::Token![,]>()?;
            if !input.is_empty() {
                let key: syn::Ident = input.parse()?;
                if key != "trig" {
                    return Err(syn::Error::new(
                        key.span(),
                        "unknown option: the only option is `trig = \"libm\" | \"inline\"`",
                    ));
                }
                input.parse::<syn::Token![=]>()?;
                let value: LitStr = input.parse()?;
                trig = Some(lagrangen::TrigMode::parse(&value.value()).ok_or_else(|| {
                    syn::Error::new(value.span(), "`trig` is `\"libm\"` or `\"inline\"`")
                })?);
                let _ = input.parse::<Option<syn::Token![,]>>()?;
            }
        }
        Ok(Args { path, trig })
    }
}

fn expand(lit: &LitStr, trig: Option<lagrangen::TrigMode>) -> Result<Expansion, syn::Error> {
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
    let mut generated = lagrangen::generate(&rel, &bytes).map_err(|e| {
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
    if let Some(t) = trig {
        generated.trig = t;
    }
    Ok(Expansion {
        name: generated.dynamics.model.name.clone(),
        items: generated.rust_source(),
        doc: generated
            .rust_module_doc()
            .into_iter()
            .map(|l| format!(" {l}").trim_end().to_string())
            .collect(),
        tracked: path.to_string_lossy().into_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expand_file(name: &str, text: &str) -> Result<Expansion, syn::Error> {
        let path =
            std::env::temp_dir().join(format!("lagrangen-macros-{}-{name}", std::process::id()));
        std::fs::write(&path, text).unwrap();
        // An absolute path replaces CARGO_MANIFEST_DIR when joined to it.
        let lit = LitStr::new(&path.to_string_lossy(), proc_macro2::Span::call_site());
        let out = expand(&lit, None);
        std::fs::remove_file(&path).unwrap();
        out
    }

    fn biped() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/fixtures/wheeled_biped.toml"
        ))
        .unwrap()
    }

    #[test]
    fn a_bad_model_is_a_compile_error_with_line_and_column() {
        let bad = biped().replacen("com = \"x1c\"", "com = \"x3c\"", 1);
        let err = expand_file("bad.toml", &bad).unwrap_err().to_string();
        assert!(
            err.contains("bad.toml:60:8: unknown symbol `x3c` (did you mean `x1c`?)"),
            "{err}"
        );
        let tokens = expand_file("bad2.toml", &bad)
            .unwrap_err()
            .to_compile_error()
            .to_string();
        assert!(tokens.contains("compile_error"), "{tokens}");
    }

    /// A refused name gives the CLI's diagnostic: the same message at the same line and column.
    #[test]
    fn a_refused_name_is_the_same_diagnostic_as_the_cli() {
        let bad = biped()
            .replacen("x2c = {", "NAN = {", 1)
            .replace("\"x2c\"", "\"NAN\"");
        let err = expand_file("refused.toml", &bad).unwrap_err().to_string();
        let path = std::env::temp_dir().join(format!(
            "lagrangen-macros-{}-refused.toml",
            std::process::id()
        ));
        let cli = lagrangen::generate(&path.to_string_lossy(), bad.as_bytes()).unwrap_err();
        assert_eq!(cli.diagnostics.len(), 1);
        let line = cli.diagnostics[0].one_line();
        assert!(
            line.contains("parameter `NAN` is defined by <math.h>") && err.contains(&line),
            "{err}\nvs the CLI's\n{line}"
        );
    }

    #[test]
    fn a_good_model_expands_to_its_module() {
        let e = expand_file("good.toml", &biped()).unwrap();
        assert_eq!(e.name, "wheeled_biped");
        // Valid Rust, which the proc-macro hands to the compiler unchecked.
        let items = e.items.parse::<proc_macro2::TokenStream>().unwrap();
        assert!(items.to_string().contains("pub fn inverse_dynamics"));
    }

    #[test]
    fn a_missing_file_is_a_compile_error_naming_it() {
        let lit = LitStr::new("model/nope.toml", proc_macro2::Span::call_site());
        let err = expand(&lit, None).unwrap_err().to_string();
        assert!(
            err.contains("cannot read model file") && err.contains("nope.toml"),
            "{err}"
        );
    }
}
