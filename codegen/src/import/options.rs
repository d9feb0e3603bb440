//! How to import: the plane, the base, the prescribed joints, the field's meaning
//! and the inertia tolerance.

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
