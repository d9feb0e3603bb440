//! Which names a model file may use. One rule for every name it declares (the
//! model's own, parameters, coordinates, field components): the name becomes a C
//! struct field, a Rust struct field, part of C identifiers or text in comments,
//! and must be safe in all of them, in C99 to C23, in C++ and in Rust 2024.
//!
//! Refused, each with its own reason: names that do not start with a letter or
//! contain a double underscore (reserved to the implementation in C and C++); the
//! keywords of C, C++ and Rust (strict and reserved); the macros and type names the
//! header's includes define (`<math.h>`, `<stdint.h>`, `<string.h>`), and the few
//! macros GCC and Clang predefine in their default modes; the functions of the
//! expression grammar; names that start with the model's name and `_` (the prefix
//! of every macro, type and function the header defines); and the names of the
//! derivatives of coordinates. Everything else is emitted as written: a parameter
//! named `M`, `T`, `k` or `q` is a struct field like any other.

/// Keywords of C (C99 to C23) and GNU C's `asm`.
const C_KEYWORDS: &[&str] = &[
    "alignas",
    "alignof",
    "asm",
    "auto",
    "bool",
    "break",
    "case",
    "char",
    "const",
    "constexpr",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "false",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "nullptr",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "static_assert",
    "struct",
    "switch",
    "thread_local",
    "true",
    "typedef",
    "typeof",
    "typeof_unqual",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
];

/// Keywords and alternative tokens of C++ (C++20) that C lacks.
const CPP_KEYWORDS: &[&str] = &[
    "and",
    "and_eq",
    "bitand",
    "bitor",
    "catch",
    "char8_t",
    "char16_t",
    "char32_t",
    "class",
    "compl",
    "concept",
    "consteval",
    "constinit",
    "const_cast",
    "co_await",
    "co_return",
    "co_yield",
    "decltype",
    "delete",
    "dynamic_cast",
    "explicit",
    "export",
    "friend",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "reinterpret_cast",
    "requires",
    "static_cast",
    "template",
    "this",
    "throw",
    "try",
    "typeid",
    "typename",
    "using",
    "virtual",
    "wchar_t",
    "xor",
    "xor_eq",
];

/// Rust's strict and reserved keywords (edition 2024, so also `gen`).
const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "gen", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// Object-like macros and type names of `<math.h>` (besides the `M_` constants).
const MATH_H: &[&str] = &[
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "FP_NAN",
    "FP_INFINITE",
    "FP_ZERO",
    "FP_SUBNORMAL",
    "FP_NORMAL",
    "FP_FAST_FMA",
    "FP_FAST_FMAF",
    "FP_FAST_FMAL",
    "FP_ILOGB0",
    "FP_ILOGBNAN",
    "FP_INT_UPWARD",
    "FP_INT_DOWNWARD",
    "FP_INT_TOWARDZERO",
    "FP_INT_TONEARESTFROMZERO",
    "FP_INT_TONEAREST",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
    "float_t",
    "double_t",
];

/// The `<stdint.h>` families: type names (`int8_t`, `uint_fast16_t`, …) and the
/// limit and constant macros (`INT8_MAX`, `UINT64_C`, `SIZE_MAX`, …).
fn in_stdint(name: &str) -> bool {
    let types = ["int", "uint"];
    let is_type = name.ends_with("_t")
        && types.iter().any(|t| {
            name.strip_prefix(t).is_some_and(|rest| {
                let rest = rest.trim_end_matches("_t");
                rest.trim_start_matches("_least")
                    .trim_start_matches("_fast")
                    .chars()
                    .all(|c| c.is_ascii_digit())
                    || rest == "ptr"
                    || rest == "max"
            })
        });
    let macro_prefixes = [
        "INT",
        "UINT",
        "PTRDIFF",
        "SIG_ATOMIC",
        "SIZE",
        "WCHAR",
        "WINT",
    ];
    let is_macro = name
        .chars()
        .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
        && macro_prefixes.iter().any(|p| name.starts_with(p))
        && ["_MAX", "_MIN", "_WIDTH", "_C"]
            .iter()
            .any(|s| name.ends_with(s));
    is_type || is_macro
}

/// Macros that GCC and Clang predefine in their default (GNU) modes on common targets.
const PREDEFINED: &[&str] = &["linux", "unix", "i386", "sun", "sparc", "vax", "mips"];

/// The functions of the expression grammar.
const GRAMMAR: &[&str] = &["sin", "cos"];

/// Why a name may not be used (a phrase to follow the name), or `None` when it
/// may. `model` is the model's name, empty when that itself is being checked.
pub fn refusal(name: &str, model: &str) -> Option<String> {
    let valid = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid {
        return Some(
            "is not a valid name: use letters, digits and `_`, starting with a letter".into(),
        );
    }
    if name.contains("__") {
        return Some(
            "contains `__`, which C and C++ reserve for the compiler and its library".into(),
        );
    }
    if GRAMMAR.contains(&name) {
        return Some("is a function of the expression grammar".into());
    }
    if C_KEYWORDS.contains(&name) {
        return Some("is a keyword of C".into());
    }
    if CPP_KEYWORDS.contains(&name) {
        return Some("is a keyword of C++, which the header is meant to be used from".into());
    }
    if RUST_KEYWORDS.contains(&name) {
        return Some("is a keyword of Rust".into());
    }
    if MATH_H.contains(&name)
        || (name.starts_with("M_")
            && name[2..].starts_with(|c: char| c.is_ascii_uppercase() || c.is_ascii_digit()))
    {
        return Some("is defined by <math.h>, which the header includes".into());
    }
    if in_stdint(name) {
        return Some("is defined by <stdint.h>, which the header includes".into());
    }
    if name == "NULL" || name == "size_t" {
        return Some("is defined by <string.h>, which the header includes".into());
    }
    if PREDEFINED.contains(&name) {
        return Some("is a macro that GCC and Clang predefine in their default modes".into());
    }
    if !model.is_empty()
        && name.len() > model.len()
        && name[..model.len() + 1].eq_ignore_ascii_case(&format!("{model}_"))
    {
        return Some(format!(
            "starts with the model's name `{model}_`, which prefixes every name the header defines"
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_class_is_refused_and_natural_names_are_not() {
        for name in [
            "_",
            "_x",
            "_X",
            "1a",
            "a-b",
            "a__b",
            "sin",
            "for",
            "bool",
            "nullptr",
            "class",
            "new",
            "gen",
            "fn",
            "NAN",
            "HUGE_VAL",
            "M_PI",
            "float_t",
            "int8_t",
            "uint_fast32_t",
            "uintptr_t",
            "INT8_MAX",
            "UINT64_C",
            "SIZE_MAX",
            "NULL",
            "linux",
            "biped_NQ",
            "BIPED_H",
        ] {
            assert!(refusal(name, "biped").is_some(), "{name} is accepted");
        }
        for name in [
            "M", "T", "k", "q", "p", "tau", "t0", "y1", "isnan", "memcpy", "M_c", "Mass", "x1c",
            "integral", "INTEGRAL", "bipedal", "biped",
        ] {
            assert_eq!(refusal(name, "biped"), None, "{name}");
        }
    }
}
