//! Snapshots of the derived biped in the appendix's notation, and the printer and
//! reader of that notation checked to be inverses.

#[path = "support/biped.rs"]
mod biped;

use lagrangen::Poly;
use lagrangen::appendix::Reader;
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

/// Every printed entry reads back to the same normal form, so what the Markdown
/// shows is exactly what was derived.
#[test]
fn printed_entries_read_back_exactly() {
    let d = biped::dynamics();
    let printer = Printer::new(&d.model.symbols);
    let mut reader = Reader::new(&d.model.symbols);
    let all = d
        .mass_matrix
        .iter()
        .chain(&d.centrifugal)
        .chain(&d.input_matrix)
        .flatten()
        .chain(&d.tau)
        .chain(&d.coriolis);
    for p in all {
        let text = printer.poly(p);
        assert_eq!(&reader.read(&text).unwrap(), p, "{text}");
    }
    assert_eq!(
        reader.symbols().len(),
        d.model.symbols.len(),
        "no free symbols were needed"
    );
}

/// M = ∂tau/∂q̈ and the affine split are consistent: tau = M q̈ + C + G a exactly.
#[test]
fn tau_is_exactly_the_sum_of_its_parts() {
    let d = biped::dynamics();
    let s = &d.model.symbols;
    for i in 0..d.nq() {
        let mut sum = d.coriolis[i].clone();
        for (j, &q) in d.model.generalized.iter().enumerate() {
            sum = sum
                .add(
                    &d.mass_matrix[i][j]
                        .mul(&Poly::symbol(s.acceleration(q)))
                        .unwrap(),
                )
                .unwrap();
        }
        for (k, &a) in d.model.inputs.iter().enumerate() {
            sum = sum
                .add(&d.input_matrix[i][k].mul(&Poly::symbol(a)).unwrap())
                .unwrap();
        }
        assert_eq!(sum, d.tau[i]);
    }
}
