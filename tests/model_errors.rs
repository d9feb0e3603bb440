//! Diagnostics for broken model files.
//!
//! Each case takes the biped fixture `tests/fixtures/wheeled_biped.toml` (a frozen
//! copy of the real model, so that editing `model/` cannot break these cases),
//! applies textual edits (each `from` text must occur exactly once, so a case
//! breaks loudly when the fixture changes), loads the result under the fixture's
//! relative path, derives it if loading succeeded, and snapshots the rendered error.
//!
//! The expected locations are written independently of the code under test:
//! each is a snippet of the edited file with the underlined text between `«`
//! and `»`. The snippet must occur exactly once in the edited file; the line and
//! column are counted here from the snippet's position, and the width of the
//! caret must be the marked text's length.

use lagrangen::{Error, ErrorKind, derive, load};

const PATH: &str = "tests/fixtures/wheeled_biped.toml";

/// Where a diagnostic is expected to point.
#[derive(Clone, Copy, Debug)]
enum Loc {
    /// About the file as a whole: no location, the message names the path.
    File,
    /// A snippet of the edited file with the underlined text in `«…»`.
    At(&'static str),
}
use Loc::{At, File};

fn model_text() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/wheeled_biped.toml"
    );
    std::fs::read_to_string(path).expect("the biped fixture is readable")
}

/// Applies each edit, checking that its `from` text occurs exactly once.
fn edit(mut text: String, edits: &[(&str, &str)]) -> String {
    for &(from, to) in edits {
        let n = text.matches(from).count();
        assert_eq!(
            n, 1,
            "the edit's `from` text {from:?} occurs {n} times in the model, not once"
        );
        text = text.replacen(from, to, 1);
    }
    text
}

/// Loads and derives, expecting an error.
fn run(bytes: &[u8]) -> Error {
    match load(PATH, bytes) {
        Err(e) => e,
        Ok(model) => match derive(model) {
            Err(e) => e,
            Ok(_) => panic!("the edited model loaded and derived without an error"),
        },
    }
}

/// `(line, column, width)` of a `«…»`-marked snippet in `text`, counted here.
fn expected_location(text: &str, snippet: &str) -> (usize, usize, usize) {
    let open = snippet
        .find('«')
        .expect("the snippet marks the underline with «…»");
    let close = snippet
        .find('»')
        .expect("the snippet marks the underline with «…»");
    let marked = &snippet[open + '«'.len_utf8()..close];
    assert!(
        !marked.contains('\n'),
        "mark at most one line in {snippet:?}"
    );
    let plain = snippet.replace(['«', '»'], "");
    let hits: Vec<usize> = text.match_indices(&plain).map(|(i, _)| i).collect();
    assert_eq!(
        hits.len(),
        1,
        "the snippet {plain:?} occurs {} times in the edited file, not once",
        hits.len()
    );
    let pos = hits[0] + open;
    let line = text[..pos].matches('\n').count() + 1;
    let line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..pos].chars().count() + 1;
    (line, column, marked.chars().count().max(1))
}

/// Checks the error against the expected kind and locations and snapshots it.
fn check_bytes(name: &str, bytes: &[u8], kind: ErrorKind, locs: &[Loc]) {
    let err = run(bytes);
    let rendered = err.to_string();
    assert_eq!(err.kind(), kind, "first diagnostic's kind\n{rendered}");
    assert_eq!(
        err.diagnostics.len(),
        locs.len(),
        "number of diagnostics\n{rendered}"
    );
    let text = String::from_utf8_lossy(bytes);
    for (d, loc) in err.diagnostics.iter().zip(locs) {
        let shown = d.to_string();
        assert!(
            rendered.contains(&shown),
            "every diagnostic is rendered\n{rendered}"
        );
        match *loc {
            File => {
                assert!(d.location.is_none(), "{shown}");
                assert!(
                    d.message.starts_with(&format!("{PATH}: ")),
                    "the message names the file\n{shown}"
                );
            }
            At(snippet) => {
                let (line, column, width) = expected_location(&text, snippet);
                let l = d
                    .location
                    .as_ref()
                    .unwrap_or_else(|| panic!("no location\n{shown}"));
                assert_eq!(
                    (l.line, l.column, l.width),
                    (line, column, width),
                    "line, column, width\n{shown}"
                );
                assert!(
                    rendered.contains(&format!("{PATH}:{line}:{column}")),
                    "{rendered}"
                );
                // The caret sits under the marked text of the quoted line.
                let line_text = text.lines().nth(line - 1).expect("the line exists");
                let pad = " ".repeat(line.to_string().len());
                if line_text.chars().count() <= 100 {
                    let quote = format!(
                        "\n{line} | {line_text}\n{pad} | {}{}\n",
                        " ".repeat(column - 1),
                        "^".repeat(width)
                    );
                    assert!(
                        shown.contains(&quote),
                        "quoted line and caret\n{shown}\nexpected{quote}"
                    );
                } else {
                    // Long lines are quoted as a window around the caret: the caret
                    // must still sit under the first marked character.
                    let lines: Vec<&str> = rendered.lines().collect();
                    let q = lines
                        .iter()
                        .position(|l| l.starts_with(&format!("{line} | ")))
                        .expect("quoted line");
                    let quoted: Vec<char> = lines[q].chars().collect();
                    let caret = lines[q + 1].chars().position(|c| c == '^').expect("caret");
                    let marked = line_text.chars().nth(column - 1);
                    assert_eq!(
                        quoted.get(caret).copied(),
                        marked,
                        "caret position\n{rendered}"
                    );
                }
            }
        }
    }
    if err.diagnostics.len() > 1 {
        assert!(
            rendered.ends_with(&format!(
                "error: {} problems found\n",
                err.diagnostics.len()
            )),
            "{rendered}"
        );
    }
    insta::assert_snapshot!(name, rendered);
}

fn check(name: &str, edits: &[(&str, &str)], kind: ErrorKind, locs: &[Loc]) {
    check_bytes(name, edit(model_text(), edits).as_bytes(), kind, locs);
}

/// `case!(name, [from => to, …], Kind, [location, …])`: one test per line.
macro_rules! case {
    ($name:ident, [$($from:expr => $to:expr),* $(,)?], $kind:ident, [$($loc:expr),* $(,)?]) => {
        #[test]
        fn $name() {
            check(stringify!($name), &[$(($from, $to)),*], ErrorKind::$kind, &[$($loc),*]);
        }
    };
}

// ---- Unknown symbols ----
case!(unknown_symbol_with_suggestion, [r#"com = "x1c""# => r#"com = "x3c""#], UnknownSymbol, [At(r#"com = "«x3c»""#)]);
case!(unknown_symbol_without_suggestion, [r#"mass = "m2""# => r#"mass = "m_thigh""#], UnknownSymbol, [At(r#"mass = "«m_thigh»""#)]);
case!(unknown_symbol_in_a_sum, [r#"com = "x2c""# => r#"com = "x2c + l2 - zeta""#], UnknownSymbol, [At(r#"com = "x2c + l2 - «zeta»""#)]);
case!(two_unknown_symbols_in_two_links, [r#"com = "x1c""# => r#"com = "y1c""#, r#"mass = "m3""# => r#"mass = "m3 + heavy""#], UnknownSymbol, [At(r#"com = "«y1c»""#), At(r#"mass = "m3 + «heavy»""#)]);

// ---- Schema: missing, unknown and mistyped fields ----
case!(missing_field, ["inertia = \"I2\"\n" => ""], Schema, [At("«[[chain.link]]»\nname = \"thigh\"")]);
case!(unknown_field, ["name = \"thigh\"\n" => "name = \"thigh\"\ncolour = \"red\"\n"], Schema, [At("«colour» = \"red\"")]);
case!(wrong_type, ["value = 0.35," => "value = \"heavy\","], Schema, [At(r#"value = «"heavy"»"#)]);
// Every unknown key and wrong value is reported at once, in document order, and a
// table with a problem is not also said to miss the field a typo stands for.
case!(two_misspelt_keys_in_two_links, [r#"mass = "m1""# => r#"mas = "m1""#, r#"inertia = "I2""# => r#"inertai = "I2""#], Schema, [At(r#"«mas» = "m1""#), At(r#"«inertai» = "I2""#)]);
case!(a_wrong_value_and_an_unknown_key, ["value = 0.35," => "value = \"heavy\",", "name = \"thigh\"\n" => "name = \"thigh\"\ncolour = \"red\"\n"], Schema, [At(r#"value = «"heavy"»"#), At("«colour» = \"red\"")]);
// A point on a link whose own table has an error is not reported again.
case!(point_on_a_link_with_an_error, [r#"mass = "m2""# => r#"mass = "m_thigh""#, "\n[chain]\n" => "\n[[point]]\nname = \"knee\"\nbody = \"thigh\"\noffset = [\"0\", \"-x2c\"]\n\n[chain]\n"], UnknownSymbol, [At(r#"mass = "«m_thigh»""#)]);
case!(point_on_a_misspelt_body, ["\n[chain]\n" => "\n[[point]]\nname = \"knee\"\nbody = \"thigt\"\noffset = [\"0\", \"-x2c\"]\n\n[chain]\n"], UnknownSymbol, [At("body = \"«thigt»\"")]);
case!(unknown_trig_mode, ["\n[dynamics]\n" => "\n[emit]\ntrig = \"fast\"\n\n[dynamics]\n"], Schema, [At("trig = \"«fast»\"")]);
case!(wrong_type_of_an_expression, [r#"mass = "m1""# => "mass = 1"], Schema, [At("mass = «1»")]);

// ---- TOML syntax ----
case!(toml_unclosed_string, [r#"title = "Wheeled-foot biped, sagittal plane""# => r#"title = "Wheeled-foot biped, sagittal plane"#], Toml, [At("title = \"Wheeled-foot biped, sagittal plane«»\n")]);
case!(toml_unclosed_inline_table, [r#"m1  = { value = 0.35,   unit = "kg",    description = "mass of link 1 (shank)" }"# => "m1 = {"], Toml, [At("«m»3  = { value = 3.2,")]);
case!(toml_duplicate_parameter, ["[parameters]\n" => "[parameters]\nm2 = { value = 1.0, unit = \"kg\", description = \"again\" }\n"], Toml, [At("«m2»  = { value = 0.45")]);

// ---- Expression syntax ----
case!(syntax_trailing_operator, [r#"mass = "m1""# => r#"mass = "m1 +""#], Syntax, [At(r#"mass = "m1 +«"»"#)]);
case!(syntax_unclosed_parenthesis, [r#"mass = "m1""# => r#"mass = "m1 * (l1""#], Syntax, [At(r#"mass = "m1 * «(»l1""#)]);
case!(syntax_unexpected_character, [r#"mass = "m1""# => r#"mass = "m1 $ 2""#], Syntax, [At(r#"mass = "m1 «$» 2""#)]);
case!(syntax_empty_expression, [r#"inertia = "I3""# => r#"inertia = "  ""#], Syntax, [At(r#"inertia = "« » ""#)]);

// ---- What the normal form cannot hold ----
case!(unsupported_function, [r#"mass = "m1""# => r#"mass = "sqrt(m1)""#], Unsupported, [At(r#"mass = "«sqrt»(m1)""#)]);
case!(unsupported_division_by_a_symbol, [r#"mass = "m1""# => r#"mass = "m1 / l1""#], Unsupported, [At(r#"mass = "m1 / «l1»""#)]);
case!(unsupported_division_by_zero, [r#"com = "x2c""# => r#"com = "x2c / (l1 - l1)""#], Unsupported, [At(r#"com = "x2c / «(l1 - l1)»""#)]);
case!(unsupported_fractional_base_angle, [r#"base_angle = "th0""# => r#"base_angle = "th0/2""#], Unsupported, [At(r#"base_angle = "«th0/2»""#)]);
case!(unsupported_sin_of_a_parameter, [r#"com = "x1c""# => r#"com = "x1c * sin(l1)""#], Unsupported, [At(r#"com = "x1c * sin(«l1»)""#)]);
case!(unsupported_symbolic_exponent, [r#"com = "l3""# => r#"com = "l3^l2""#], Unsupported, [At(r#"com = "l3^«l2»""#)]);

// ---- Rational overflow ----
case!(overflow_number_literal, [r#"mass = "m1""# => r#"mass = "m1 * 1e40""#], Overflow, [At(r#"mass = "m1 * «1e40»""#)]);
case!(overflow_product, [r#"mass = "m1""# => r#"mass = "m1 * 1e20 * 1e20""#], Overflow, [At(r#"mass = "«m1 * 1e20 * 1e20»""#)]);
// 2^18 distinct monomials, more than the 200 000-term limit.
case!(too_many_terms, [r#"com = "l3""# => r#"com = "(1+m1)*(1+m2)*(1+m3)*(1+I1)*(1+I2)*(1+I3)*(1+l1)*(1+l2)*(1+l3)*(1+x1c)*(1+x2c)*(1+th0)*(1+th1)*(1+th2)*(1+th3)*(1+th0_dot)*(1+th1_dot)*(1+th2_dot)""#], Limit, [At(r#"com = "«(1+m1)*(1+m2)*(1+m3)*(1+I1)*(1+I2)*(1+I3)*(1+l1)*(1+l2)*(1+l3)*(1+x1c)*(1+x2c)*(1+th0)*(1+th1)*(1+th2)*(1+th3)*(1+th0_dot)*(1+th1_dot)*(1+th2_dot)»""#)]);

// ---- Duplicate and conflicting names ----
case!(coordinate_also_a_parameter, ["[parameters]\n" => "[parameters]\nth1 = { value = 1.0, unit = \"rad\", description = \"clash\" }\n"], Duplicate, [At("«th1» = { value")]);
case!(duplicate_coordinate, [r#"prescribed = ["th0"]"# => r#"prescribed = ["th0", "th2"]"#], Duplicate, [At(r#"generalized = ["th1", "«th2»""#)]);
case!(duplicate_input, [r#"inputs = ["a1", "a2", "th0_ddot"]"# => r#"inputs = ["a1", "a2", "a1"]"#], Duplicate, [At(r#""a2", "«a1»"]"#)]);

// ---- Values ----
case!(nan_value, ["value = 0.35," => "value = nan,"], InvalidValue, [At("value = «nan»,")]);
case!(infinite_value, ["value = 0.45," => "value = inf,"], InvalidValue, [At("value = «inf»,")]);
case!(value_too_large_for_f64, ["value = 0.45," => "value = 1e400,"], Toml, [At("value = «1e400»,")]);
case!(negative_mass_value, ["value = 0.35," => "value = -0.35,"], InvalidValue, [At(r#"mass = "«m1»""#)]);
case!(zero_mass_expression, [r#"mass = "m1""# => r#"mass = "0""#], InvalidValue, [At(r#"mass = "«0»""#)]);
case!(negative_inertia, ["value = 0.0018," => "value = -0.0018,"], InvalidValue, [At(r#"inertia = "«I1»""#)]);
// Found by review of what fuzzing could reach: these once panicked or wrapped.
case!(angle_coefficient_too_large, [r#"base_angle = "th0""# => r#"base_angle = "2000*th0""#], Unsupported, [At(r#"base_angle = "«2000*th0»""#)]);
case!(coefficient_at_the_edge_of_i128, [r#"com = "x1c""# => r#"com = "x1c - x1c*9223372036854775808*18446744073709551616""#], Overflow, [At(r#"com = "x1c - «x1c*9223372036854775808*18446744073709551616»""#)]);
case!(velocity_basis_with_a_huge_coefficient, [r#""th0_dot + th1_dot","# => r#""1e6*th0_dot + th1_dot","#], Model, [At(r#""«1e6*th0_dot + th1_dot»","#)]);
case!(geometry_depends_on_a_velocity, [r#"com = "x1c""# => r#"com = "x1c * th1_dot""#], Model, [At(r#"com = "«x1c * th1_dot»""#)]);
case!(geometry_depends_on_the_field, [r#"com = "x2c""# => r#"com = "x2c + a1""#], Model, [At(r#"com = "«x2c + a1»""#)]);
case!(mass_depends_on_a_coordinate, [r#"mass = "m2""# => r#"mass = "m2 * th1""#], Model, [At(r#"mass = "«m2 * th1»""#)]);

// ---- Structure ----
case!(chain_without_base_angle, ["base_angle = \"th0\"\n" => ""], Mechanics, [At("velocity_basis = «[»")]);
case!(link_without_length_not_last, ["length = \"l1\"\n" => ""], Schema, [At("«[[chain.link]]»\nname = \"shank\"")]);
case!(joint_not_a_coordinate, [r#"joint = "th2""# => r#"joint = "m2""#], Model, [At(r#"joint = "«m2»""#)]);
case!(joint_unknown, [r#"joint = "th2""# => r#"joint = "th5""#], UnknownSymbol, [At(r#"joint = "«th5»""#)]);
case!(joint_drives_two_links, [r#"joint = "th2""# => r#"joint = "th1""#], Duplicate, [At("joint = \"«th1»\"\nmass = \"m2\"")]);
case!(input_not_a_field_component, [r#"inputs = ["a1", "a2", "th0_ddot"]"# => r#"inputs = ["a1", "a2", "th1_ddot"]"#], Model, [At(r#""a2", "«th1_ddot»"]"#)]);
case!(input_unknown, [r#"inputs = ["a1", "a2", "th0_ddot"]"# => r#"inputs = ["a1", "a2", "th0_dddot"]"#], UnknownSymbol, [At(r#""a2", "«th0_dddot»"]"#)]);
case!(velocity_basis_not_linear, [r#""th0_dot + th1_dot","# => r#""th0_dot * th1_dot","#], Model, [At(r#""«th0_dot * th1_dot»","#)]);
case!(velocity_basis_with_a_constant, [r#""th0_dot + th1_dot","# => r#""th0_dot + th1_dot + 1","#], Model, [At(r#""«th0_dot + th1_dot + 1»","#)]);
case!(velocity_basis_not_independent, [r#""th0_dot + th1_dot + th2_dot","# => r#""2*th0_dot + 2*th1_dot","#], Model, [At("velocity_basis = «[»")]);
case!(input_missing, [r#"inputs = ["a1", "a2", "th0_ddot"]"# => r#"inputs = ["a1", "a2"]"#], Mechanics, [At(r#"inputs = «["a1", "a2"]»"#)]);
case!(invalid_parameter_name, ["x2c = {" => "x-2 = {"], Model, [At("«x-2» = {"), At(r#"com = "«x2c»""#)]);
case!(refused_name_is_one_error, ["x2c = {" => "NAN = {", r#"com = "x2c""# => r#"com = "NAN""#], Model, [At("«NAN» = {")]);
case!(unused_generalized_coordinate, [r#"generalized = ["th1", "th2", "th3"]"# => r#"generalized = ["th1", "th2", "th3", "th4"]"#], Mechanics, [At(r#""th3", "«th4»"]"#)]);
case!(base_angle_uses_a_joint, [r#"base_angle = "th0""# => r#"base_angle = "th0 + th1""#], Model, [At(r#"base_angle = "«th0 + th1»""#)]);
case!(field_with_one_component_is_one_error, [r#"components = ["a1", "a2"]"# => r#"components = ["a1"]"#], Model, [At(r#"components = «["a1"]»"#)]);

/// The model text with every `[[chain.link]]` table cut off (they end the file).
fn without_links() -> String {
    let text = model_text();
    let start = text
        .find("\n\n[[chain.link]]")
        .expect("the model has links");
    assert!(
        text[start..].trim_end().ends_with("com = \"l3\""),
        "the links end the file"
    );
    format!("{}\n", &text[..start])
}

#[test]
fn no_links() {
    let text = without_links();
    check_bytes(
        "no_links",
        text.as_bytes(),
        ErrorKind::Model,
        &[At("«[chain]»")],
    );
}

#[test]
fn empty_chain() {
    let text = edit(without_links(), &[("[chain]\n", "[chain]\nlink = []\n")]);
    check_bytes(
        "empty_chain",
        text.as_bytes(),
        ErrorKind::Model,
        &[At("«[chain]»")],
    );
}

#[test]
fn no_bodies() {
    let text = edit(without_links(), &[("[chain]\nbase_angle = \"th0\"\n", "")]);
    check_bytes("no_bodies", text.as_bytes(), ErrorKind::Model, &[File]);
}

// ---- Whole-file problems ----
#[test]
fn empty_file() {
    check_bytes("empty_file", b"", ErrorKind::Schema, &[File]);
}

#[test]
fn blank_file() {
    check_bytes("blank_file", b"\n  \n\t\n", ErrorKind::Schema, &[File]);
}

#[test]
fn invalid_utf8() {
    let mut bytes = model_text().into_bytes();
    let at = bytes
        .windows(10)
        .position(|w| w == b"[dynamics]")
        .expect("[dynamics] occurs");
    bytes.insert(at + 1, 0xff);
    check_bytes("invalid_utf8", &bytes, ErrorKind::Encoding, &[File]);
}

#[test]
fn file_over_one_mib() {
    let mut text = model_text();
    text.push_str(&"# padding\n".repeat(1024 * 1024 / 10 + 1));
    assert!(text.len() > 1024 * 1024);
    check_bytes(
        "file_over_one_mib",
        text.as_bytes(),
        ErrorKind::Limit,
        &[File],
    );
}

#[test]
fn deep_parentheses_in_an_expression() {
    let deep = format!(r#"mass = "{}m1{}""#, "(".repeat(1000), ")".repeat(1000));
    let text = edit(model_text(), &[(r#"mass = "m1""#, &deep)]);
    // The limit is 256 levels: the caret is under the 257th `(`.
    let snippet: &'static str =
        format!(r#"mass = "{}«(»{}m1"#, "(".repeat(256), "(".repeat(743)).leak();
    check_bytes(
        "deep_parentheses_in_an_expression",
        text.as_bytes(),
        ErrorKind::Limit,
        &[At(snippet)],
    );
}

#[test]
fn deep_unary_minus_in_an_expression() {
    let deep = format!(r#"mass = "{}m1""#, "-".repeat(1000));
    let text = edit(model_text(), &[(r#"mass = "m1""#, &deep)]);
    let snippet: &'static str =
        format!(r#"mass = "{}«-»{}m1"#, "-".repeat(256), "-".repeat(743)).leak();
    check_bytes(
        "deep_unary_minus_in_an_expression",
        text.as_bytes(),
        ErrorKind::Limit,
        &[At(snippet)],
    );
}

#[test]
fn five_thousand_digit_number() {
    let long = format!(r#"mass = "{}""#, "9".repeat(5000));
    let text = edit(model_text(), &[(r#"mass = "m1""#, &long)]);
    let snippet: &'static str = format!(r#"mass = "«9»{}""#, "9".repeat(4999)).leak();
    check_bytes(
        "five_thousand_digit_number",
        text.as_bytes(),
        ErrorKind::Limit,
        &[At(snippet)],
    );
}

#[test]
fn forty_digit_number() {
    let long = format!(r#"mass = "m1 * {}""#, "9".repeat(40));
    let text = edit(model_text(), &[(r#"mass = "m1""#, &long)]);
    let snippet: &'static str = format!(r#"mass = "m1 * «{}»""#, "9".repeat(40)).leak();
    check_bytes(
        "forty_digit_number",
        text.as_bytes(),
        ErrorKind::Overflow,
        &[At(snippet)],
    );
}

#[test]
fn five_thousand_digit_toml_value() {
    let long = format!("value = {},", "9".repeat(5000));
    let text = edit(model_text(), &[("value = 0.35,", &long)]);
    let snippet: &'static str = format!("value = «{}»,", "9".repeat(5000)).leak();
    check_bytes(
        "five_thousand_digit_toml_value",
        text.as_bytes(),
        ErrorKind::Toml,
        &[At(snippet)],
    );
}

/// TOML nesting is bounded by the TOML parser; the exact limit is its own, so
/// only the kind and the line are checked, and there is no snapshot.
#[test]
fn deep_toml_nesting() {
    for deep in [
        format!("value = {}1{},", "[".repeat(5000), "]".repeat(5000)),
        format!("value = {}1{},", "{a=".repeat(5000), "}".repeat(5000)),
    ] {
        let text = edit(model_text(), &[("value = 0.35,", &deep)]);
        let err = run(text.as_bytes());
        assert_eq!(err.kind(), ErrorKind::Toml, "{err}");
        let line = text[..text.find(&deep).unwrap()].matches('\n').count() + 1;
        assert!(
            err.to_string().contains(&format!("{PATH}:{line}:")),
            "{err}"
        );
    }
}

/// A kinetic energy that is not quadratic in the velocities cannot come from a
/// validated model file (geometry depends on the configuration only, see
/// `geometry_depends_on_a_velocity`), so the derivation's own check is exercised
/// on a model changed after validation: an inertia that depends on a velocity
/// makes `M` depend on it.
#[test]
fn kinetic_energy_not_quadratic_in_the_velocities() {
    let mut model = lagrangen::load(PATH, model_text().as_bytes()).unwrap();
    let th1_dot = model.symbols.lookup("th1_dot").unwrap();
    model.bodies[2].inertia = lagrangen::Poly::symbol(th1_dot);
    let err = lagrangen::derive(model).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Mechanics);
    insta::assert_snapshot!(
        "kinetic_energy_not_quadratic_in_the_velocities",
        err.to_string()
    );
}

// Every joint prescribed: nothing left to compute a torque for.
case!(
    no_generalized_coordinates,
    [r#"generalized = ["th1", "th2", "th3"]"# => r#"generalized = []"#, r#"prescribed = ["th0"]"# => r#"prescribed = ["th0", "th1", "th2", "th3"]"#],
    Model,
    [At(r#"generalized = «[]»"#)]
);

// ---- Actuators (placed before `[dynamics]`, whose header occurs once) ----
case!(actuator_drives_a_velocity, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th2_dot\"\n\n[dynamics]\n"], Model, [At("drives = \"«th2_dot»\"")]);
case!(actuator_drives_a_parameter_only, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"2*l1\"\n\n[dynamics]\n"], Model, [At("drives = \"«2*l1»\"")]);
case!(actuator_drives_the_field, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th2 + a1\"\n\n[dynamics]\n"], Model, [At("drives = \"«th2 + a1»\"")]);
case!(actuator_drives_only_the_prescribed_base, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"base\"\ndrives = \"th0\"\n\n[dynamics]\n"], Model, [At("drives = \"«th0»\"")]);
case!(actuator_unknown_symbol, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th7\"\n\n[dynamics]\n"], UnknownSymbol, [At("drives = \"«th7»\"")]);
case!(actuator_declared_twice, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th2\"\n\n[[actuator]]\nname = \"knee\"\ndrives = \"th3\"\n\n[dynamics]\n"], Duplicate, [At("name = \"«knee»\"\ndrives = \"th3\"")]);
case!(two_actuators_drive_the_same_quantity, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th2\"\n\n[[actuator]]\nname = \"knee2\"\ndrives = \"th2\"\n\n[dynamics]\n"], Duplicate, [At("name = \"knee2\"\ndrives = \"«th2»\"")]);
case!(more_actuators_than_coordinates, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"a\"\ndrives = \"th1\"\n\n[[actuator]]\nname = \"b\"\ndrives = \"th2\"\n\n[[actuator]]\nname = \"c\"\ndrives = \"th3\"\n\n[[actuator]]\nname = \"d\"\ndrives = \"th1 + th2\"\n\n[dynamics]\n"], Model, [At("drives = \"«th1 + th2»\"")]);
case!(actuator_columns_dependent, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = \"th2\"\n\n[[actuator]]\nname = \"hip\"\ndrives = \"th3\"\n\n[[actuator]]\nname = \"both\"\ndrives = \"th2 - 2*th3\"\n\n[dynamics]\n"], Model, [At("drives = \"«th2 - 2*th3»\"")]);
case!(actuator_name_refused, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee motor\"\ndrives = \"th2\"\n\n[dynamics]\n"], Model, [At("name = \"«knee motor»\"")]);
case!(actuator_wrong_type, ["\n[dynamics]\n" => "\n[[actuator]]\nname = \"knee\"\ndrives = 2\n\n[dynamics]\n"], Schema, [At("drives = «2»")]);

// ---- A mass matrix singular at the model's values ----
// The body's mass at the hip and no inertia: th3 moves nothing.
case!(mass_matrix_singular_at_the_values, ["value = 0.021," => "value = 0.0,", "value = 0.12," => "value = 0.0,"], Mechanics, [At(r#"generalized = ["th1", "th2", "«th3»"]"#)]);
