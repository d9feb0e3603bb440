//! `lagrangen_macros::model!("model/robot.toml")` expands to a module, named after
//! the model, with the same API as `generated/src/<model>.rs` (`Params`, `PARAMS`,
//! `Coeffs`, `coeffs`, and every function of the model). The path is relative to
//! the calling crate's `CARGO_MANIFEST_DIR`; the crate is rebuilt when the model
//! file changes. This crate is plumbing only: read the literal arguments, call
//! `lagrangen::generate`, and turn errors into `compile_error!` pointing at the
//! literal.
//!
//! It depends on nothing but `lagrangen` (built without its formatting and CLI
//! features): the arguments are two string literals, read here from the token
//! stream, and the expansion is source text handed to the compiler's lexer in one
//! call. So a downstream crate's cold build compiles no `syn`, `quote` or
//! `proc-macro2` for it (BENCHMARKS.md, "The proc-macro in a downstream build").

use proc_macro::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use std::path::PathBuf;
use std::str::FromStr;

/// Expands to `pub mod <model name> { … }` for the model file at the given path;
/// `model!("path", trig = "inline")` emits the branch-free inline sine/cosine
/// instead of `T::sin`/`T::cos` (overriding the model file's `[emit] trig`).
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let args = match arguments(input) {
        Ok(a) => a,
        Err((message, span)) => return compile_error(&message, span),
    };
    let trig = match &args.trig {
        None => None,
        Some((value, span)) => match lagrangen::TrigMode::parse(value) {
            Some(t) => Some(t),
            None => return compile_error("`trig` is `\"libm\"` or `\"inline\"`", *span),
        },
    };
    let dir = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
    match expand(dir, &args.path, trig) {
        // The items in one call into the compiler's lexer: building them token
        // by token would cross the proc-macro bridge per token. The emitter's
        // source is valid Rust (`generated/` is the same text through `syn`).
        Ok(text) => TokenStream::from_str(&text).expect("the emitter writes valid Rust tokens"),
        Err(message) => compile_error(&message, args.path_span),
    }
}

/// The macro's arguments: the model file's path and the optional `trig = "…"`.
struct Args {
    path: String,
    path_span: Span,
    trig: Option<(String, Span)>,
}

type ArgError = (String, Span);

/// Reads `"path"` or `"path", trig = "inline"` (a trailing comma allowed).
fn arguments(input: TokenStream) -> Result<Args, ArgError> {
    let mut tokens = input.into_iter().peekable();
    let usage =
        "expected `model!(\"path/to/model.toml\")` or `model!(\"path\", trig = \"inline\")`";
    let (path, path_span) = match tokens.next() {
        Some(TokenTree::Literal(l)) => {
            let span = l.span();
            (
                string_literal(&l.to_string()).ok_or((usage.to_string(), span))?,
                span,
            )
        }
        Some(t) => return Err((usage.into(), t.span())),
        None => return Err((usage.into(), Span::call_site())),
    };
    let mut trig = None;
    if let Some(TokenTree::Punct(p)) = tokens.peek()
        && p.as_char() == ','
    {
        tokens.next();
        if let Some(t) = tokens.next() {
            match t {
                TokenTree::Ident(key) if key.to_string() == "trig" => {}
                other => {
                    return Err((
                        "unknown option: the only option is `trig = \"libm\" | \"inline\"`".into(),
                        other.span(),
                    ));
                }
            }
            match tokens.next() {
                Some(TokenTree::Punct(eq)) if eq.as_char() == '=' => {}
                other => return Err(("expected `=` after `trig`".into(), span_of(other))),
            }
            match tokens.next() {
                Some(TokenTree::Literal(l)) => {
                    let value = string_literal(&l.to_string())
                        .ok_or(("`trig` is `\"libm\"` or `\"inline\"`".to_string(), l.span()))?;
                    trig = Some((value, l.span()));
                }
                other => {
                    return Err((
                        "`trig` is `\"libm\"` or `\"inline\"`".into(),
                        span_of(other),
                    ));
                }
            }
            if let Some(TokenTree::Punct(p)) = tokens.peek()
                && p.as_char() == ','
            {
                tokens.next();
            }
        }
    }
    if let Some(extra) = tokens.next() {
        return Err((usage.into(), extra.span()));
    }
    Ok(Args {
        path,
        path_span,
        trig,
    })
}

fn span_of(t: Option<TokenTree>) -> Span {
    t.map_or_else(Span::call_site, |t| t.span())
}

/// The value of a string literal as the compiler prints it: `"…"` with the escapes
/// `\\`, `\"`, `\n`, `\t`, `\r`, `\0`, `\'`, `\u{…}`, or a raw string `r#"…"#`.
/// `None` for anything else (a number, a byte string).
fn string_literal(text: &str) -> Option<String> {
    if let Some(raw) = text.strip_prefix('r') {
        let hashes = raw.len() - raw.trim_start_matches('#').len();
        let inner = raw.get(hashes..raw.len().checked_sub(hashes)?)?;
        return inner
            .strip_prefix('"')?
            .strip_suffix('"')
            .map(str::to_string);
    }
    let inner = text.strip_prefix('"')?.strip_suffix('"')?;
    let mut out = String::new();
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next()? {
            'n' => out.push('\n'),
            't' => out.push('\t'),
            'r' => out.push('\r'),
            '0' => out.push('\0'),
            '\\' => out.push('\\'),
            '"' => out.push('"'),
            '\'' => out.push('\''),
            'u' => {
                let rest: String = chars.by_ref().take_while(|&c| c != '}').collect();
                let hex = rest.strip_prefix('{')?;
                out.push(char::from_u32(u32::from_str_radix(hex, 16).ok()?)?);
            }
            // A line continuation: the newline and the leading whitespace go.
            '\n' => {
                let rest: String = chars.clone().collect();
                let trimmed = rest.trim_start();
                chars = inner[inner.len() - trimmed.len()..].chars();
            }
            _ => return None,
        }
    }
    Some(out)
}

/// `compile_error!("message")` at `span`, so the compiler points at the user's literal.
fn compile_error(message: &str, span: Span) -> TokenStream {
    let mut lit = Literal::string(message);
    lit.set_span(span);
    let mut group = Group::new(Delimiter::Parenthesis, TokenTree::Literal(lit).into());
    group.set_span(span);
    let mut bang = Punct::new('!', Spacing::Alone);
    bang.set_span(span);
    let mut semi = Punct::new(';', Spacing::Alone);
    semi.set_span(span);
    [
        TokenTree::Ident(Ident::new("compile_error", span)),
        TokenTree::Punct(bang),
        TokenTree::Group(group),
        TokenTree::Punct(semi),
    ]
    .into_iter()
    .collect()
}

/// The expansion as source text, or the message of the compile error: the module
/// with its documentation, its items, and an `include_bytes!` of the model file,
/// which makes Cargo rebuild the calling crate when the file changes.
fn expand(
    manifest_dir: Option<PathBuf>,
    rel: &str,
    trig: Option<lagrangen::TrigMode>,
) -> Result<String, String> {
    let dir =
        manifest_dir.ok_or("CARGO_MANIFEST_DIR is not set; call the macro from a Cargo build")?;
    let path = dir.join(rel);
    let bytes = std::fs::read(&path)
        .map_err(|e| format!("cannot read model file `{}`: {e}", path.display()))?;
    let options = lagrangen::EmitOptions {
        trig,
        ..lagrangen::EmitOptions::default()
    };
    let generated = lagrangen::generate_with(rel, &bytes, options).map_err(|e| {
        // Every diagnostic, each with the model file's line and column.
        let lines: Vec<String> = e
            .diagnostics
            .iter()
            .map(lagrangen::Diagnostic::one_line)
            .collect();
        format!("the model is wrong:\n{}", lines.join("\n"))
    })?;
    let mut out = String::new();
    for line in generated.rust_module_doc() {
        let line = format!(" {line}");
        out.push_str(&format!("#[doc = {:?}]\n", line.trim_end()));
    }
    out.push_str(&format!(
        "#[allow(non_snake_case, clippy::approx_constant, clippy::excessive_precision)]\npub mod {} {{\n{}\nconst _: &[u8] = include_bytes!({:?});\n}}\n",
        generated.dynamics.model.name,
        generated.rust_source(),
        path.to_string_lossy()
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expand_file(name: &str, text: &str) -> Result<String, String> {
        let path =
            std::env::temp_dir().join(format!("lagrangen-macros-{}-{name}", std::process::id()));
        std::fs::write(&path, text).unwrap();
        // An absolute path replaces CARGO_MANIFEST_DIR when joined to it.
        let out = expand(
            Some(PathBuf::from("/nowhere")),
            &path.to_string_lossy(),
            None,
        );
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
    fn a_bad_model_is_an_error_with_line_and_column() {
        let bad = biped().replacen("com = \"x1c\"", "com = \"x3c\"", 1);
        let err = expand_file("bad.toml", &bad).unwrap_err();
        assert!(
            err.contains("bad.toml:60:8: unknown symbol `x3c` (did you mean `x1c`?)"),
            "{err}"
        );
    }

    /// A refused name gives the CLI's diagnostic: the same message at the same line and column.
    #[test]
    fn a_refused_name_is_the_same_diagnostic_as_the_cli() {
        let bad = biped()
            .replacen("x2c = {", "NAN = {", 1)
            .replace("\"x2c\"", "\"NAN\"");
        let err = expand_file("refused.toml", &bad).unwrap_err();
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
        let text = expand_file("good.toml", &biped()).unwrap();
        assert!(text.contains("pub mod wheeled_biped {"), "{text}");
        assert!(text.contains("pub fn inverse_dynamics"));
        assert!(text.contains("include_bytes!("));
    }

    #[test]
    fn a_missing_file_is_an_error_naming_it() {
        let err = expand(Some(PathBuf::from("/nowhere")), "model/nope.toml", None).unwrap_err();
        assert!(
            err.contains("cannot read model file") && err.contains("nope.toml"),
            "{err}"
        );
        let err = expand(None, "model/nope.toml", None).unwrap_err();
        assert!(err.contains("CARGO_MANIFEST_DIR"), "{err}");
    }

    /// String literals as the compiler prints them, escapes and raw strings included.
    #[test]
    fn string_literals_are_read_exactly() {
        let cases = [
            (r#""model/a.toml""#, Some("model/a.toml")),
            (r#""a\"b\\c\n""#, Some("a\"b\\c\n")),
            (r#""caf\u{e9}""#, Some("café")),
            (r##"r#"x"y"#"##, Some("x\"y")),
            (r#"r"plain""#, Some("plain")),
            ("42", None),
            (r#"b"bytes""#, None),
        ];
        for (text, want) in cases {
            assert_eq!(string_literal(text).as_deref(), want, "{text}");
        }
    }
}
