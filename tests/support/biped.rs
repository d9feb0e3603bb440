//! The wheeled biped as the tests load it: the frozen fixture
//! `tests/fixtures/wheeled_biped.toml` (never the user-editable `model/` copy),
//! derived, and helpers to evaluate normal-form entries numerically by symbol name.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use lagrangen::{Dynamics, Poly};

/// The root of the workspace.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The biped fixture, relative to the workspace root.
pub const FIXTURE: &str = "tests/fixtures/wheeled_biped.toml";

/// The fixture's text.
pub fn fixture_text() -> String {
    std::fs::read_to_string(root().join(FIXTURE)).expect("the biped fixture is readable")
}

/// Derives and builds the fixture.
pub fn generated() -> lagrangen::Generated {
    match lagrangen::generate(FIXTURE, fixture_text().as_bytes()) {
        Ok(g) => g,
        Err(e) => panic!("the biped fixture must derive:\n{e}"),
    }
}

/// Derives the fixture.
pub fn dynamics() -> Dynamics {
    generated().dynamics
}

/// Writes the fixture's C header (both precisions, library trigonometry) to
/// `dir/wheeled_biped.h` and returns `dir`, for `-I`.
pub fn header_dir(dir: &std::path::Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).expect("a scratch folder");
    std::fs::write(dir.join("wheeled_biped.h"), generated().c_header())
        .expect("the header is written");
    dir.to_path_buf()
}

/// Values for every symbol of a model, set by name.
pub struct Values<'a> {
    dynamics: &'a Dynamics,
    /// `values[id]` is the value of symbol `id`.
    pub values: Vec<f64>,
}

impl<'a> Values<'a> {
    /// All zero.
    pub fn new(dynamics: &'a Dynamics) -> Values<'a> {
        Values {
            dynamics,
            values: vec![0.0; dynamics.model.symbols.len()],
        }
    }

    /// Sets a symbol by name; panics on a name the model lacks (a test bug).
    pub fn set(&mut self, name: &str, value: f64) {
        let id = self
            .dynamics
            .model
            .symbols
            .lookup(name)
            .unwrap_or_else(|| panic!("no symbol `{name}`"));
        self.values[id.index()] = value;
    }

    /// Evaluates an entry.
    pub fn eval(&self, p: &Poly) -> f64 {
        p.eval(&self.values)
    }
}
