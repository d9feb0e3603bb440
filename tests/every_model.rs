//! What holds for every model in `model/`, whatever a user put there: each derives,
//! agrees with the independent oracle, has `M` as the Hessian of `T`, gives the same
//! normal form on both derivation routes, prints LaTeX that reads back exactly, and
//! its committed header compiles warning-free and computes what the oracle does.
//! (That `generated/` is fresh is `tests/freshness.rs`.) No test here pins a value or
//! a text of a file in `model/`: those are pinned on the fixtures in `tests/fixtures/`.

#[path = "support/model_checks.rs"]
mod model_checks;

use model_checks::{Subject, model_files};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn subjects() -> Vec<Subject> {
    model_files(root())
        .iter()
        .map(|rel| Subject::load(root(), rel))
        .collect()
}

#[test]
fn every_model_agrees_with_the_oracle() {
    for s in subjects() {
        s.check_against_the_oracle();
    }
}

#[test]
fn every_mass_matrix_is_the_velocity_hessian_of_the_kinetic_energy() {
    for s in subjects() {
        s.check_mass_matrix_is_the_hessian_of_t();
    }
}

#[test]
fn every_model_gives_the_same_normal_form_on_both_routes() {
    for s in subjects() {
        s.check_both_routes_agree();
    }
}

#[test]
fn every_model_prints_latex_that_reads_back_exactly() {
    for s in subjects() {
        s.check_latex_round_trips();
    }
}

#[test]
fn every_committed_header_compiles_and_agrees_with_the_oracle() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("every_model");
    for s in subjects() {
        if !s.check_header(root(), &scratch) {
            return;
        }
    }
}
