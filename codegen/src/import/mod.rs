//! `lagrangen import`: a planar model file from a URDF.
//!
//! ```text
//! URDF text --urdf--> Robot --tree--> Tree --projection--> Projected --write--> model file text
//!                                                              \--chain--> [chain], or why not
//! ```
//!
//! The URDF is read with roxmltree (`urdf`: every element keeps its byte range,
//! so each refusal points at the text), checked to be one tree (`tree`),
//! projected onto a plane of the URDF's frame (`projection`, its links with mass
//! made bodies in `bodies`, with the 3-D geometry in `spatial`, the expressions
//! it builds in `expr` and the parameters' names in `names`), recognised as a
//! serial chain when it is one (`chain`), and written in today's model format
//! (`write`, through `front::writer`): a `[chain]` when the robot is one,
//! explicit `[[body]]` tables otherwise, every number a named parameter with the
//! URDF's value and unit. The text is derived before it is returned, so an
//! import that would not derive is an error, not a file.

mod bodies;
mod chain;
mod expr;
mod names;
mod options;
mod projection;
mod spatial;
mod tree;
mod urdf;
mod write;

pub use options::{Field, Options, Plane};

use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile};

/// Imports the URDF text read from `path` as a model file's text; `command` is
/// quoted in its header comment as the way to import it again. The result derives.
pub fn urdf_to_model(
    path: &str,
    text: &str,
    options: &Options,
    command: &str,
) -> Result<String, Error> {
    let source = SourceFile::new(path, text);
    if !(options.tolerance >= 0.0 && options.tolerance.is_finite()) {
        return Err(Diagnostic::new(
            ErrorKind::InvalidValue,
            format!(
                "--tolerance must be a finite number ≥ 0, not {}",
                options.tolerance
            ),
        )
        .into());
    }
    let robot = urdf::read(&source)?;
    for name in &options.prescribed {
        let movable = robot
            .joints
            .iter()
            .any(|j| j.name == *name && !matches!(j.kind, urdf::JointType::Fixed));
        if !movable {
            let known: Vec<&str> = robot
                .joints
                .iter()
                .filter(|j| !matches!(j.kind, urdf::JointType::Fixed))
                .map(|j| j.name.as_str())
                .collect();
            return Err(Diagnostic::new(
                ErrorKind::UnknownSymbol,
                format!(
                    "--prescribed `{name}` is not a movable joint of the URDF (its movable joints: {})",
                    known.join(", ")
                ),
            )
            .into());
        }
    }
    let tree = tree::Tree::new(&source, &robot, options)?;
    let projected = projection::project(&source, &tree, options)?;
    let chain = chain::chain_form(&tree, &projected);
    let model = write::model_file(&source, &robot, options, command, &projected, &chain);
    let out_name = format!("{}.toml", path.trim_end_matches(".urdf"));
    crate::pipeline::generate(&out_name, model.as_bytes()).map_err(|e| {
        let mut e = e;
        e.diagnostics.insert(
            0,
            Diagnostic::new(
                ErrorKind::Model,
                format!("the model imported from {path} does not derive; what the derivation says follows"),
            ),
        );
        e
    })?;
    Ok(model)
}
