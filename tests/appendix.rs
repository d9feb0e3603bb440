//! The published appendix, parsed from its LaTeX, against the derivation of the
//! frozen biped fixture `tests/fixtures/wheeled_biped.toml`.
//!
//! The set of differing entries is a reviewed snapshot: a new difference (or a
//! fixed one) fails until the snapshot is reviewed and the README explains it.
//! Editing a value in `model/wheeled_biped.toml` cannot change what is compared;
//! a test here fails, saying so, if that file stops having the fixture's structure.

#[path = "support/biped.rs"]
mod biped;

use lagrangen::internal::paper::appendix::{self, Verdict};

const REFERENCE: &str = "tests/reference/wheeled_biped.appendix.md";

fn appendix_text() -> String {
    std::fs::read_to_string(biped::root().join(REFERENCE))
        .expect("the verbatim appendix is in tests/reference")
}

#[test]
fn reference_is_a_verbatim_copy_of_the_seed() {
    // The seed lives beside the repository on development machines and in CI.
    let seed = biped::root().join("../shared/seed/appendix.md");
    match std::fs::read(&seed) {
        Ok(original) => assert!(
            original == appendix_text().into_bytes(),
            "{REFERENCE} differs from {}; copy it again, do not retype it",
            seed.display()
        ),
        // A clone on its own has no seed; CI has it, and must not skip the check.
        Err(e) => assert!(
            std::env::var_os("CI").is_none(),
            "{}: {e} (CI is set, so the seed must be beside the repository)",
            seed.display()
        ),
    }
}

#[test]
fn appendix_comparison_report() {
    let d = biped::dynamics();
    let comparison = appendix::compare(&d, &appendix_text()).unwrap();
    insta::assert_snapshot!(
        "appendix_check",
        appendix::render(&comparison, &d, "", REFERENCE)
    );
}

/// By hand (README, "The appendix's typos"): `m_{21}` uses an undeclared `x_{3c}`
/// for `l_3`; `C_{12}` has `m_1 x_{1c} l_2 s_2` where `m_3 l_2 l_1 s_2` belongs;
/// `C_{23}` has `l_3 l_3` where `l_2 l_3` belongs. Everything else matches, and
/// the printed `G` is the transpose of the joints × inputs `G`.
#[test]
fn exactly_the_hand_checked_entries_differ() {
    let d = biped::dynamics();
    let c = appendix::compare(&d, &appendix_text()).unwrap();
    assert_eq!(
        c.rows.len(),
        27,
        "one row per printed entry of M, of the C matrix and of G"
    );
    assert_eq!(c.differing(), ["m_{21}", "C_{12}", "C_{23}"]);
    assert!(c.g_transposed);
    assert_eq!(c.g_matches, (9, 3));
    assert_eq!(c.velocity_vector_matches, [true, true, true]);
}

/// The comparison can fail: one changed symbol in a printed entry is found.
#[test]
fn a_new_typo_is_detected() {
    let d = biped::dynamics();
    let text = appendix_text();
    let typo = text.replacen(
        "$$m_{33} = I_3 + m_3 l_3^2$$",
        "$$m_{33} = I_3 + m_3 l_2^2$$",
        1,
    );
    assert_ne!(text, typo, "the replacement must apply");
    let c = appendix::compare(&d, &typo).unwrap();
    assert_eq!(c.differing(), ["m_{21}", "m_{33}", "C_{12}", "C_{23}"]);
    let m33 = c.rows.iter().find(|r| r.name == "m_{33}").unwrap();
    assert_eq!(m33.verdict, Verdict::Differs);
    assert_eq!(m33.difference, "m_3 l_2^2 - m_3 l_3^2");
}

#[test]
fn unreadable_latex_is_an_error_with_its_line() {
    let d = biped::dynamics();
    let text = appendix_text().replacen(
        "$$m_{33} = I_3 + m_3 l_3^2$$",
        "$$m_{33} = I_3 + m_3 l_3^2 + ?$$",
        1,
    );
    let e = appendix::compare(&d, &text).unwrap_err();
    let line = text.lines().position(|l| l.contains("m_{33} =")).unwrap() + 1;
    assert_eq!(e.line, line);
    assert!(e.message.contains("m_{33}"), "{e}");
}

/// `model/wheeled_biped.toml` is the robot the appendix describes as long as it has
/// the fixture's structure: the same symbols and the same `M`, `H`, `G` in normal
/// form (values, units and descriptions may differ).
#[test]
fn the_model_file_keeps_the_structure_of_the_appendix_fixture() {
    let path = "model/wheeled_biped.toml";
    let bytes = std::fs::read(biped::root().join(path)).expect("the biped model is readable");
    let model = lagrangen::generate(path, &bytes)
        .unwrap_or_else(|e| panic!("{path} must derive:\n{e}"))
        .dynamics;
    let fixture = biped::dynamics();
    let symbols = |d: &lagrangen::Dynamics| -> Vec<(String, lagrangen::SymbolKind)> {
        d.model
            .symbols
            .iter()
            .map(|(_, s)| (s.name.clone(), s.kind))
            .collect()
    };
    let mut diverged = Vec::new();
    if symbols(&model) != symbols(&fixture) {
        diverged.push("its symbols (parameters, coordinates, field, in order)".to_string());
    }
    for (what, a, b) in [
        (
            "M",
            model.mass_matrix().unwrap(),
            fixture.mass_matrix().unwrap(),
        ),
        (
            "H",
            model.centrifugal().unwrap(),
            fixture.centrifugal().unwrap(),
        ),
        ("G", &model.input_matrix[..], &fixture.input_matrix[..]),
    ] {
        if a != b {
            diverged.push(format!("its {what}"));
        }
    }
    assert!(
        diverged.is_empty(),
        "{path} no longer has the structure of {} ({} differ), so the appendix comparison \
         (which uses the fixture) no longer describes it. If the change is meant, \
         generated/wheeled_biped.appendix-check.md shows how the new model compares with the \
         appendix; rename the model, or move tests/reference/wheeled_biped.appendix.md \
         aside, so that it is no longer presented as the appendix's robot.",
        biped::FIXTURE,
        diverged.join(", ")
    );
}
