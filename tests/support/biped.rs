//! The wheeled biped as the tests load it: the model file derived once, and
//! helpers to evaluate normal-form entries numerically by symbol name.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use lagrangen::{Dynamics, Poly};

/// The root of the workspace.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Derives `model/wheeled_biped.toml`.
pub fn dynamics() -> Dynamics {
    let path = "model/wheeled_biped.toml";
    let bytes = std::fs::read(root().join(path)).expect("the biped model is readable");
    match lagrangen::generate(path, &bytes) {
        Ok(g) => g.dynamics,
        Err(e) => panic!("the biped model must derive:\n{e}"),
    }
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
