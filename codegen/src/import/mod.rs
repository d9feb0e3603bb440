//! `lagrangen import`: a planar model file from a URDF.
//!
//! ```text
//! URDF text --urdf--> Robot --planar--> model file text --pipeline--> checked
//! ```
//!
//! The URDF is read with roxmltree (every element keeps its byte range, so each
//! refusal points at the text), projected onto a plane of the URDF's frame, and
//! written in today's model format: a `[chain]` when the robot is one, explicit
//! `[[body]]` tables otherwise, every number a named parameter with the URDF's
//! value and unit. The text is derived before it is returned, so an import that
//! would not derive is an error, not a file.

mod planar;
mod urdf;

use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile};

/// The URDF plane the model lies in.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Plane {
    /// x to the right, z up; the normal is −y.
    Xz,
    /// y to the right, z up; the normal is +x.
    Yz,
    /// x to the right, y up; the normal is +z (gravity, along −z, is not in the plane).
    Xy,
}

impl Plane {
    /// `xz`, `yz` or `xy`.
    pub fn name(self) -> &'static str {
        match self {
            Plane::Xz => "xz",
            Plane::Yz => "yz",
            Plane::Xy => "xy",
        }
    }

    /// Reads `xz`, `yz` or `xy` (also `zx`, `zy`, `yx`).
    pub fn parse(text: &str) -> Result<Plane, String> {
        match text {
            "xz" | "zx" => Ok(Plane::Xz),
            "yz" | "zy" => Ok(Plane::Yz),
            "xy" | "yx" => Ok(Plane::Xy),
            _ => Err(format!("`{text}` is not a plane: use xz, yz or xy")),
        }
    }
}

/// What the field `(a1, a2)` of the imported model stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Field {
    /// No field: nothing pulls in the plane.
    None,
    /// Gravity: `a = (0, g)`.
    Gravity,
    /// The base's acceleration minus gravity, as in the biped: `a = (ẍ0, ÿ0 + g)`.
    Base,
}

impl Field {
    /// `none`, `gravity` or `base`.
    pub fn name(self) -> &'static str {
        match self {
            Field::None => "none",
            Field::Gravity => "gravity",
            Field::Base => "base",
        }
    }

    /// Reads `none`, `gravity` or `base`.
    pub fn parse(text: &str) -> Result<Field, String> {
        match text {
            "none" => Ok(Field::None),
            "gravity" => Ok(Field::Gravity),
            "base" => Ok(Field::Base),
            _ => Err(format!(
                "`{text}` is not a field: use gravity, base or none"
            )),
        }
    }
}

/// How to import.
#[derive(Clone, Debug)]
pub struct Options {
    /// The plane of the model.
    pub plane: Plane,
    /// The link that is the base frame (default: the URDF's root link).
    pub base: Option<String>,
    /// Joints whose motion is given (their coordinates become prescribed).
    pub prescribed: Vec<String>,
    /// The field's meaning.
    pub field: Field,
    /// Largest product of inertia coupling the plane to its normal that is
    /// dropped, relative to the largest diagonal entry of the inertia.
    pub tolerance: f64,
}

impl Options {
    /// The plane given, no base or prescribed joints, gravity in the plane unless it
    /// is `xy`, and a tolerance of 1e-6.
    pub fn new(plane: Plane) -> Options {
        Options {
            plane,
            base: None,
            prescribed: Vec::new(),
            field: if plane == Plane::Xy {
                Field::None
            } else {
                Field::Gravity
            },
            tolerance: 1e-6,
        }
    }
}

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
    let model = planar::model_file(&source, &robot, options, command)?;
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
