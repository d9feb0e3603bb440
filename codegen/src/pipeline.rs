//! The pipeline: the one library call every front end (xtask, CLI, proc-macro)
//! makes. Model bytes in, [`Generated`] out (the dynamics, the programs, the
//! provenance and each stage's time), with the emitters as methods on it.

use crate::emit::provenance::{CLI_COMMAND, Provenance, model_hash};
use crate::front::diag::Error;
use crate::front::load::load;
use crate::front::model::TrigMode;
use crate::mechanics::{Dynamics, derive};
use crate::program::Programs;
use std::time::{Duration, Instant};

/// Stage timings as one line: `parse 0.10 ms, derive 0.24 ms, program 0.27 ms`.
pub fn format_timings(timings: &[(&'static str, Duration)]) -> String {
    timings
        .iter()
        .map(|(name, t)| format!("{name} {:.2} ms", t.as_secs_f64() * 1e3))
        .collect::<Vec<_>>()
        .join(", ")
}

/// How [`generate_with`]'s outputs are written: what a front end chooses, handed
/// in once (SymForce's per-backend config) rather than patched on the result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EmitOptions {
    /// How the emitted code computes sines and cosines; `None` takes the model
    /// file's `[emit] trig`.
    pub trig: Option<TrigMode>,
    /// The C header holds only the `float` set (no `double` functions).
    pub float_only: bool,
    /// The command every output names for writing it again, in its "do not edit"
    /// line: `lagrangen generate` unless the front end says otherwise
    /// (`cargo xtask regenerate` exists only in lagrangen's own repository).
    pub regenerate: &'static str,
}

impl Default for EmitOptions {
    fn default() -> EmitOptions {
        EmitOptions {
            trig: None,
            float_only: false,
            regenerate: CLI_COMMAND,
        }
    }
}

/// Everything derived from one model, ready to be emitted.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The derived dynamics.
    pub dynamics: Dynamics,
    /// The straight-line programs of the emitted functions.
    pub programs: Programs,
    /// Each stage's name and wall time, in order.
    pub timings: Vec<(&'static str, Duration)>,
    /// The model file as named, and the hash of its bytes (the provenance
    /// lines without the command, which comes from the options).
    model_path: String,
    model_hash: u64,
    options: EmitOptions,
}

impl Generated {
    /// The same derivation, emitted with other options (no second derivation:
    /// the tests emit one model in every trig mode and C set).
    pub fn with_options(mut self, options: EmitOptions) -> Generated {
        self.options = options;
        self
    }

    /// The options the outputs are written with.
    pub fn options(&self) -> EmitOptions {
        self.options
    }

    /// Where the outputs come from: the lines every generated file starts with.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            model_path: self.model_path.clone(),
            hash: self.model_hash,
            regenerate: self.options.regenerate,
        }
    }

    /// How the emitted code computes sines and cosines: the options' choice, else
    /// the model file's.
    pub fn trig(&self) -> TrigMode {
        self.options.trig.unwrap_or(self.dynamics.model.trig)
    }

    /// The derived equations and the geometry in the appendix's notation, as
    /// Markdown with no link to a picture.
    #[cfg(feature = "markdown")]
    pub fn markdown(&self) -> String {
        self.markdown_with_picture(None)
    }

    /// The Markdown showing the model's picture ([`Generated::svg`]) from `link`,
    /// relative to the Markdown file: `generated/<model>.md` links `<model>.svg`.
    #[cfg(feature = "markdown")]
    pub fn markdown_with_picture(&self, link: Option<&str>) -> String {
        crate::emit::markdown::render(&self.dynamics, &self.provenance().markdown(), link)
    }

    /// `generated/<model>.svg`: the model drawn at its `[picture] pose`.
    #[cfg(feature = "markdown")]
    pub fn svg(&self) -> String {
        crate::emit::picture::render(&self.dynamics.model, &self.provenance())
    }

    /// The C header: the `double` and the `float` set, or only the `float` set
    /// ([`EmitOptions::float_only`]).
    #[cfg(feature = "c")]
    pub fn c_header(&self) -> String {
        crate::emit::c::render(
            &self.dynamics,
            &self.programs,
            &self.provenance(),
            self.options.float_only,
            self.trig(),
        )
    }

    /// The Rust module's items as unformatted source text (what the proc-macro
    /// expands to, inside the module it declares).
    pub fn rust_source(&self) -> String {
        crate::emit::rust::source(&self.dynamics, &self.programs, self.trig())
    }

    /// Each emitted function's name and operation count, `coeffs` first, in the
    /// order of [`crate::FUNCTIONS`].
    pub fn operation_counts(&self) -> Vec<(&'static str, crate::program::OpCount)> {
        crate::emit::operation_counts(&self.programs)
    }

    /// The Rust module's documentation lines (conventions and operation counts), for
    /// whoever declares the module: `generated/src/lib.rs`, the proc-macro.
    pub fn rust_module_doc(&self) -> Vec<String> {
        crate::emit::rust::module_doc(&self.dynamics, &self.programs)
    }

    /// The formatted Rust module for `generated/src/`.
    #[cfg(feature = "render")]
    pub fn rust_module(&self) -> String {
        crate::emit::rust::render(
            &self.dynamics,
            &self.programs,
            &self.provenance(),
            self.trig(),
        )
    }
}

/// Loads, validates and derives a model and builds its programs, to be emitted
/// with the default [`EmitOptions`].
pub fn generate(model_path: &str, bytes: &[u8]) -> Result<Generated, Error> {
    generate_with(model_path, bytes, EmitOptions::default())
}

/// [`generate`] with the outputs' options: the one call every front end makes.
pub fn generate_with(
    model_path: &str,
    bytes: &[u8],
    options: EmitOptions,
) -> Result<Generated, Error> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name, timings: &mut Vec<(&'static str, Duration)>| {
        let now = Instant::now();
        timings.push((name, now - clock));
        clock = now;
    };
    let model = load(model_path, bytes)?;
    lap("parse", &mut timings);
    let dynamics = derive(model)?;
    lap("derive", &mut timings);
    let programs = crate::program::build(&dynamics).map_err(|e| {
        crate::mechanics::op_error(
            &dynamics.model,
            "building the emitted functions (M in the model's coordinates, the linearisation's derivatives)",
            e,
        )
    })?;
    lap("program", &mut timings);
    Ok(Generated {
        dynamics,
        programs,
        timings,
        model_path: model_path.to_string(),
        model_hash: model_hash(bytes),
        options,
    })
}
