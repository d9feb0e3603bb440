//! Models with closed loops: every emitted function of the five-bar leg and of
//! the whole five-bar wheel-legged robot (fixtures, copies of `model/`'s)
//! against references that lagrangen's reduction does not share: the checks of
//! `support/loop_checks.rs` and the C header.

#[path = "support/loop_checks.rs"]
mod loop_checks;
#[path = "support/newton_euler.rs"]
mod newton_euler;

use loop_checks::Subject;

/// The loop models under test (copies of `model/`'s, so that editing a value
/// there does not change what is tested).
const MODELS: &[&str] = &["tests/fixtures/scratch_five_bar.toml"];

fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn subjects() -> Vec<Subject> {
    MODELS
        .iter()
        .map(|rel| Subject::load(root(), rel))
        .collect()
}

#[test]
fn every_loop_fixture_passes_the_loop_checks() {
    for s in subjects() {
        s.check_all();
    }
}

/// Each fixture's header, generated afresh, compiled and run in `double` and
/// `float` against the programs.
#[test]
fn every_loop_fixtures_header_computes_what_its_programs_do() {
    let scratch = std::env::temp_dir().join(format!("lagrangen-loops-{}", std::process::id()));
    for s in subjects() {
        let dir = scratch.join(&s.g.dynamics.model.name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join(format!("{}.h", s.g.dynamics.model.name)),
            s.g.c_header(),
        )
        .unwrap();
        s.check_header(&dir, &scratch);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
