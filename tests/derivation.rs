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

/// Every printed entry reads back to the same normal form, for every model, so
/// what the Markdown shows is exactly what was derived.
#[test]
fn printed_entries_read_back_exactly() {
    let dir = biped::root().join("model");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let d = lagrangen::generate("m.toml", text.as_bytes())
            .unwrap()
            .dynamics;
        reads_back(&d);
    }
}

fn reads_back(d: &lagrangen::Dynamics) {
    let (tau, coriolis) = (d.tau(), d.coriolis());
    let printer = Printer::new(&d.model.symbols);
    let mut reader = Reader::new(&d.model.symbols);
    let all = d
        .mass_matrix
        .iter()
        .chain(&d.centrifugal)
        .chain(&d.input_matrix)
        .flatten()
        .chain(&tau)
        .chain(&coriolis);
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
