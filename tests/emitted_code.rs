//! The emitted Rust and C, read as code: no branches, loops or divisions in the
//! hot functions, operation counts within the targets, parameter values only in
//! the default parameters, and snapshots so every change in emitted code is reviewed.
//! What is pinned is the frozen biped fixture, never the user-editable `model/`.

use lagrangen::OpCount;
use proc_macro2::{TokenStream, TokenTree};

const MODEL: &str = "tests/fixtures/wheeled_biped.toml";

fn model_text() -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(MODEL)).unwrap()
}

/// The Rust module's items as the proc-macro hands them to the compiler: lexed.
fn tokens(g: &lagrangen::Generated) -> proc_macro2::TokenStream {
    g.rust_source()
        .parse()
        .expect("the emitter writes valid Rust tokens")
}

fn generate(text: &str) -> lagrangen::Generated {
    lagrangen::generate(MODEL, text.as_bytes()).unwrap_or_else(|e| panic!("{e}"))
}

/// Every identifier and punctuation character in a token stream, recursing into groups.
fn walk(tokens: TokenStream, out: &mut Vec<String>) {
    for t in tokens {
        match t {
            TokenTree::Group(g) => walk(g.stream(), out),
            TokenTree::Ident(i) => out.push(i.to_string()),
            TokenTree::Punct(p) => out.push(p.as_char().to_string()),
            TokenTree::Literal(_) => {}
        }
    }
}

/// The bodies of the emitted functions: `(name, tokens)`.
fn rust_functions(tokens: TokenStream) -> Vec<(String, TokenStream)> {
    let mut out = Vec::new();
    let mut name = None;
    for t in tokens {
        match t {
            TokenTree::Ident(i) if name == Some(String::new()) => name = Some(i.to_string()),
            TokenTree::Ident(i) if i == "fn" => name = Some(String::new()),
            TokenTree::Group(g)
                if g.delimiter() == proc_macro2::Delimiter::Brace && name.is_some() =>
            {
                out.push((name.take().unwrap(), g.stream()));
            }
            _ => {}
        }
    }
    out
}

/// How many divisions a function of the biped may perform: the reciprocal of the
/// determinant of `M` (factored as one 3×3 block) in the two functions that solve
/// with it, none anywhere else.
fn divisions_allowed(name: &str) -> usize {
    // The pivots of the solve, and `coeffs`' one reciprocal of the total mass (for `com`).
    if name.contains("forward_dynamics") || name.contains("linearize") || name.contains("coeffs") {
        1
    } else {
        0
    }
}

#[test]
fn rust_has_no_branch_loop_or_division_but_the_pivots() {
    let g = generate(&model_text());
    let functions = rust_functions(tokens(&g));
    let names: Vec<&str> = functions.iter().map(|(n, _)| n.as_str()).collect();
    // `coeffs`, then every function of the table that the model has (the biped has
    // no loops and no legs), in its order.
    let expected: Vec<&str> = std::iter::once("coeffs")
        .chain(
            lagrangen::FUNCTIONS
                .iter()
                .filter(|f| !["closure", "leg", "leg_jacobian"].contains(&f.name))
                .map(|f| f.name),
        )
        .collect();
    assert_eq!(
        g.programs
            .functions
            .iter()
            .map(|f| f.spec.name)
            .collect::<Vec<_>>(),
        expected[1..]
    );
    assert_eq!(names, expected);
    for (name, body) in functions {
        let mut tokens = Vec::new();
        walk(body, &mut tokens);
        assert!(
            tokens.len() > 20 || name == "actuation",
            "`{name}` has a body"
        );
        for bad in ["if", "match", "while", "for", "loop"] {
            assert!(
                !tokens.iter().any(|t| t == bad),
                "`{name}` contains `{bad}`"
            );
        }
        let divisions = tokens.iter().filter(|t| *t == "/").count();
        assert_eq!(divisions, divisions_allowed(&name), "`{name}` divisions");
    }
}

/// The C functions' bodies with comments removed: `(name, body)`.
fn c_functions(header: &str) -> Vec<(String, String)> {
    let mut text = String::new();
    let mut rest = header;
    while let Some(start) = rest.find("/*") {
        text.push_str(&rest[..start]);
        rest = &rest[start + 2 + rest[start + 2..].find("*/").expect("closed comment") + 2..];
    }
    text.push_str(rest);
    let mut out = Vec::new();
    for chunk in text.split("static inline ").skip(1) {
        let name = chunk
            .split('(')
            .next()
            .unwrap()
            .split_whitespace()
            .last()
            .unwrap()
            .to_string();
        let body = &chunk[chunk.find('{').unwrap()..];
        out.push((name, body.to_string()));
    }
    out
}

#[test]
fn c_has_no_branch_loop_or_division_but_the_pivots() {
    let functions = c_functions(&generate(&model_text()).c_header());
    assert_eq!(
        functions.len(),
        2 * (2 + lagrangen::FUNCTIONS.len() - 3),
        "params, coeffs and every hot function but the loops' and legs', in double and float"
    );
    for (name, body) in &functions {
        let words: Vec<&str> = body
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .collect();
        for bad in ["if", "else", "switch", "case", "for", "while", "do", "goto"] {
            assert!(!words.contains(&bad), "`{name}` contains `{bad}`");
        }
        assert!(
            !body.contains('?'),
            "`{name}` contains a conditional expression"
        );
        assert_eq!(
            body.matches('/').count(),
            divisions_allowed(name),
            "`{name}` divisions"
        );
        // Each division is a reciprocal of a pivot: `1.0 / x` (`1.0f / x` in float).
        assert_eq!(
            body.matches("1.0 / ").count() + body.matches("1.0f / ").count(),
            divisions_allowed(name),
            "`{name}`: only reciprocals"
        );
    }
}

/// The operation-count targets for the biped: `inverse_dynamics` at most 72
/// additions and multiplications, `dynamics` (M, C, G) at most 80, each with at
/// most three sine/cosine pairs and no negation or division.
#[test]
fn operation_counts_are_within_the_targets() {
    let g = generate(&model_text());
    let within = |name: &str, c: OpCount, limit: usize| {
        assert!(
            c.add + c.mul <= limit && c.neg == 0,
            "{name}: {c}, limit {limit}"
        );
        assert!(c.sin <= 3 && c.cos <= 3, "{name}: {c}");
    };
    within(
        "inverse_dynamics",
        g.programs.program("inverse_dynamics").unwrap().count(),
        72,
    );
    within(
        "dynamics",
        g.programs.program("dynamics").unwrap().count(),
        80,
    );
    // The header states the counts it was generated with.
    let header = g.c_header();
    for name in ["inverse_dynamics", "forward_dynamics", "linearize"] {
        assert!(
            header.contains(&format!(
                "{name:<18} {}",
                g.programs.program(name).unwrap().count()
            )),
            "{name}: {header}"
        );
    }
}

/// The forward dynamics and the linearisation of the biped (`B = I`): at most
/// the counts the factorisation reached when it was written (a ratchet: lower
/// them when the code gets better), one division and no more trigonometry than
/// `inverse_dynamics`; a model without actuators has `B = I` as literals.
#[test]
fn forward_dynamics_and_linearize_counts_are_within_the_targets() {
    let g = generate(&model_text());
    let count = |name: &str| g.programs.program(name).unwrap().count();
    let fd = count("forward_dynamics");
    assert!(
        fd.add + fd.mul <= 103 && fd.neg == 0 && fd.div == 1,
        "forward_dynamics: {fd}"
    );
    assert!(fd.sin <= 3 && fd.cos <= 3, "forward_dynamics: {fd}");
    let lin = count("linearize");
    assert!(
        lin.add + lin.mul + lin.neg <= 271 && lin.div == 1,
        "linearize: {lin}"
    );
    assert!(lin.sin <= 3 && lin.cos <= 3, "linearize: {lin}");
    let b = count("actuation");
    assert_eq!(
        b.arithmetic() + b.sin + b.cos,
        0,
        "actuation of a model without actuators: {b}"
    );
}

/// Changing a parameter's value changes its default value and the model hash,
/// and nothing else in either output.
#[test]
fn a_parameter_value_only_changes_the_defaults() {
    let text = model_text();
    let edited = text.replacen("value = 3.2,", "value = 3.45,", 1);
    assert_ne!(text, edited, "the biped's m3 is 3.2");
    let (before, after) = (generate(&text), generate(&edited));
    let changed = |a: &str, b: &str| -> Vec<String> {
        assert_eq!(a.lines().count(), b.lines().count());
        a.lines()
            .zip(b.lines())
            .filter(|(x, y)| x != y)
            .map(|(_, y)| y.trim().to_string())
            .collect()
    };
    let hash = |g: &lagrangen::Generated| format!("{:016x}", g.provenance().hash);
    let h = hash(&after);
    let c = changed(&before.c_header(), &after.c_header());
    assert_eq!(c.len(), 3, "{c:#?}");
    assert!(c[0].contains(&h));
    assert_eq!(c[1..], ["p.m3 = 3.45;", "p.m3 = 3.45f;"]);
    let r = changed(&before.rust_module(), &after.rust_module());
    assert_eq!(r.len(), 2, "{r:#?}");
    assert!(r[0].contains(&h));
    assert_eq!(r[1], "m3: 3.45f64,");
}

#[test]
fn c_header_snapshot() {
    insta::assert_snapshot!("wheeled_biped_h", generate(&model_text()).c_header());
}

#[test]
fn rust_module_snapshot() {
    insta::assert_snapshot!("wheeled_biped_rs", generate(&model_text()).rust_module());
}

/// Emission is deterministic: two runs give the same bytes.
#[test]
fn output_is_deterministic() {
    let (a, b) = (generate(&model_text()), generate(&model_text()));
    assert_eq!(a.c_header(), b.c_header());
    assert_eq!(a.rust_module(), b.rust_module());
    assert_eq!(a.markdown(), b.markdown());
}

/// Every temporary an emitted Rust function defines is read, for every model and
/// both trigonometry modes (an unread one is a warning in the user's crate).
#[test]
fn every_rust_temporary_is_read() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("model");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue; // the biped's URDF lives beside the model files
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let derived = generate(&text);
        for trig in [lagrangen::TrigMode::Libm, lagrangen::TrigMode::Inline] {
            let g = derived.clone().with_options(lagrangen::EmitOptions {
                trig: Some(trig),
                ..lagrangen::EmitOptions::default()
            });
            for (name, body) in rust_functions(tokens(&g)) {
                let mut words = Vec::new();
                walk(body, &mut words);
                let is_temp = |w: &str| {
                    w.len() > 1 && w.starts_with('t') && w[1..].bytes().all(|b| b.is_ascii_digit())
                };
                for w in words.iter().filter(|w| is_temp(w)) {
                    let n = words.iter().filter(|x| *x == w).count();
                    assert!(
                        n >= 2,
                        "{}: {name} ({trig:?}) never reads `{w}`",
                        path.display()
                    );
                }
            }
        }
    }
}

/// A loop model's functions are straight-line code too: no branch, no loop, no
/// conditional expression in C or Rust (the closure's square root and `atan2` are
/// calls, the reduction's solves are unrolled).
#[test]
fn a_loop_models_functions_have_no_branch_or_loop() {
    let rel = "tests/fixtures/five_bar_leg.toml";
    let text = std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let g = lagrangen::generate(rel, text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    let c = c_functions(&g.c_header());
    assert_eq!(c.len(), 2 * (2 + g.programs.functions.len()));
    for (name, body) in &c {
        let words: Vec<&str> = body
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .collect();
        for bad in ["if", "else", "switch", "case", "for", "while", "do", "goto"] {
            assert!(!words.contains(&bad), "`{name}` contains `{bad}`");
        }
        assert!(
            !body.contains('?'),
            "`{name}` contains a conditional expression"
        );
    }
    for (name, body) in rust_functions(tokens(&g)) {
        let mut tokens = Vec::new();
        walk(body, &mut tokens);
        for bad in ["if", "match", "while", "for", "loop"] {
            assert!(
                !tokens.iter().any(|t| t == bad),
                "`{name}` contains `{bad}`"
            );
        }
    }
}
