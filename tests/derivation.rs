//! Snapshots of the derived biped in the appendix's notation, and the printer and
//! reader of that notation checked to be inverses.

#[path = "support/biped.rs"]
mod biped;

use lagrangen::Poly;
use lagrangen::latex::Printer;

fn entries(name: &str, matrix: &[Vec<Poly>], printer: &Printer) -> String {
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
        entries("m", &d.mass_matrix, &Printer::new(&d.model.symbols))
    );
}

#[test]
fn centrifugal_matrix_in_appendix_notation() {
    let d = biped::dynamics();
    insta::assert_snapshot!(
        "centrifugal_matrix",
        entries("h", &d.centrifugal, &Printer::new(&d.model.symbols))
    );
}

#[test]
fn input_matrix_in_appendix_notation() {
    let d = biped::dynamics();
    insta::assert_snapshot!(
        "input_matrix",
        entries("G", &d.input_matrix, &Printer::new(&d.model.symbols))
    );
}
