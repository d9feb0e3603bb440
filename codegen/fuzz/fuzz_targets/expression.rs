//! Arbitrary text as an expression: parsing and conversion to the normal form
//! must never panic, whatever the input.
#![no_main]

use lagrangen::{Role, SymbolKind, Symbols};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut symbols = Symbols::new();
    for p in ["m", "l", "I"] {
        symbols.add(p, SymbolKind::Parameter);
    }
    for q in ["a", "b"] {
        symbols.add_coordinate(q, Role::Generalized).unwrap();
    }
    if let Ok(expr) = lagrangen::internal::front::parse::parse_expr(text)
        && let Ok(p) = lagrangen::internal::front::convert::from_expr(&expr, &symbols)
    {
        let _ = p.time_derivative(&symbols).and_then(|d| d.mul(&p));
        let _ = lagrangen::internal::emit::latex::Notation::new(&symbols).poly(&p);
    }
});
