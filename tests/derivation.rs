//! Snapshots of the derived biped in the appendix's notation, and the printer and
//! reader of that notation checked to be inverses.

#[path = "support/biped.rs"]
mod biped;

use lagrangen::Poly;
use lagrangen::internal::emit::latex::Notation;

fn entries(name: &str, matrix: &[Vec<Poly>], printer: &Notation) -> String {
    let mut out = String::new();
    for (i, row) in matrix.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            out.push_str(&format!(
                "{name}_{{{}{}}} = {}\n",
                i + 1,
                j + 1,
                printer.poly(e)
            ));
        }
    }
    out
}

#[test]
fn mass_matrix_in_appendix_notation() {
    let d = biped::dynamics();
    insta::assert_snapshot!(
        "mass_matrix",
        entries(
            "m",
            d.mass_matrix().unwrap(),
            &Notation::new(&d.model.symbols)
        )
    );
}

#[test]
fn centrifugal_matrix_in_appendix_notation() {
    let d = biped::dynamics();
    insta::assert_snapshot!(
        "centrifugal_matrix",
        entries(
            "h",
            d.centrifugal().unwrap(),
            &Notation::new(&d.model.symbols)
        )
    );
}

#[test]
fn input_matrix_in_appendix_notation() {
    let d = biped::dynamics();
    insta::assert_snapshot!(
        "input_matrix",
        entries("G", &d.input_matrix, &Notation::new(&d.model.symbols))
    );
}

#[path = "support/model_checks.rs"]
mod model_checks;

/// Every kind of name the model grammar accepts prints unambiguously and reads
/// back: multi-letter names with digits (`lc1`), underscores (`l_c1`), names that
/// differ only in case (`lc1`, `Lc1`, `lC1`), pairs that the appendix style would
/// print alike (`th` and `theta`, `x1c` and `x_1c`, `mc` and `m_c`), parameters
/// that look like the trigonometric shorthand (`c2`, `s12`) and like the entries
/// (`m11`, `H1`).
#[test]
fn names_of_every_form_print_unambiguously_and_read_back() {
    let text = r#"
name = "names"
[coordinates]
generalized = ["th", "theta", "x_1"]
[parameters]
lc1 = { value = 0.3, unit = "m", description = "" }
l_c1 = { value = 0.4, unit = "m", description = "" }
Lc1 = { value = 0.5, unit = "m", description = "" }
lC1 = { value = 0.6, unit = "m", description = "" }
x1c = { value = 0.7, unit = "m", description = "" }
x_1c = { value = 0.8, unit = "m", description = "" }
mc = { value = 1.1, unit = "kg", description = "" }
m_c = { value = 1.2, unit = "kg", description = "" }
c2 = { value = 1.3, unit = "kg", description = "" }
s12 = { value = 1.4, unit = "kg m^2", description = "" }
m11 = { value = 1.5, unit = "kg", description = "" }
H1 = { value = 1.6, unit = "kg m^2", description = "" }
[field]
components = ["g_x", "g_y"]
[dynamics]
inputs = ["g_x", "g_y"]
[chain]
[[chain.link]]
joint = "th"
mass = "mc + m11"
inertia = "s12"
length = "lc1 + Lc1"
com = "l_c1"
[[chain.link]]
joint = "theta"
mass = "m_c"
inertia = "H1"
com = "lC1 + x1c*x_1c"
[[body]]
name = "slider"
mass = "c2"
inertia = "0"
angle = "0"
position = ["x_1", "x1c"]
"#;
    let s = model_checks::Subject::from_text("names.toml", text.to_string());
    s.check_latex_round_trips();
    s.check_against_the_oracle();
    let md = s.generated.markdown();
    for name in [
        "\\mathtt{th}",
        "\\mathtt{theta}",
        "\\mathtt{x1c}",
        "\\mathtt{x\\_1c}",
        "\\mathtt{mc}",
        "\\mathtt{m\\_c}",
        "\\mathrm{lc}_1",
        "\\mathrm{Lc}_1",
        "\\mathrm{lC}_1",
        "l_{c1}",
        "c_2",
        "s_{12}",
    ] {
        assert!(md.contains(name), "`{name}` is not in the Markdown:\n{md}");
    }
    // `c2` prints as `c_2`, so no cosine is abbreviated.
    assert!(!md.contains("abbreviated"), "{md}");
    assert!(md.contains("\\cos(\\mathtt{theta})"), "{md}");
}
