//! The schema of a model file: its TOML, parsed by `toml`'s span-keeping parser
//! ([`DeTable`]), read into plain types (strings for expressions, spans kept)
//! before validation.
//!
//! This is what `#[derive(Deserialize)]` with `deny_unknown_fields` would do, written
//! out so that lagrangen (and with it the proc-macro) builds without serde's derive
//! and a second `syn`. The messages are serde's, so a user reads the same words
//! (`unknown field `colour`, expected one of …`, `missing field `inertia``,
//! `invalid type: string "heavy", expected a number`), each at the same place:
//! an unknown key at the key, a wrong value at the value, a missing field at its
//! table. Unlike serde, every table is read even after a problem in another, so
//! that every unknown key and every wrong value in the file is reported at once, in
//! document order; a table that has a problem of its own is not also said to miss
//! a field (a misspelt `mas` would otherwise report `mass` missing too).

use super::toml_values::{
    Fields, Result, SchemaError, TABLE, all_or_problems, error, in_order, invalid, number,
    read_array, string, strings,
};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

pub(crate) struct RawModel {
    pub(crate) name: Spanned<String>,
    pub(crate) title: Option<String>,
    pub(crate) notes: Option<String>,
    pub(crate) coordinates: RawCoordinates,
    pub(crate) parameters: Vec<(Spanned<String>, Spanned<RawParameter>)>,
    pub(crate) field: Option<RawField>,
    pub(crate) dynamics: Spanned<RawDynamics>,
    pub(crate) chain: Option<Spanned<RawChain>>,
    pub(crate) body: Vec<Spanned<RawBody>>,
    pub(crate) actuator: Vec<Spanned<RawActuator>>,
    pub(crate) point: Vec<Spanned<RawPoint>>,
    pub(crate) loops: Vec<Spanned<super::loop_schema::RawLoop>>,
    pub(crate) legs: Vec<Spanned<super::loop_schema::RawLeg>>,
    pub(crate) picture: Option<RawPicture>,
    pub(crate) emit: Option<RawEmit>,
}

/// A named point: `position = [x, y]` in the base frame, or `body` and `offset`
/// in that body's frame.
pub(crate) struct RawPoint {
    pub(crate) name: Spanned<String>,
    pub(crate) position: Option<Spanned<Vec<Spanned<String>>>>,
    pub(crate) body: Option<Spanned<String>>,
    pub(crate) offset: Option<Spanned<Vec<Spanned<String>>>>,
}

/// `[picture]`: the configuration the model's picture shows.
pub(crate) struct RawPicture {
    /// `pose = { th1 = 0.3, … }`: coordinate values, the others zero.
    pub(crate) pose: Vec<(Spanned<String>, Spanned<f64>)>,
}

pub(crate) struct RawActuator {
    pub(crate) name: Spanned<String>,
    /// The quantity it drives, an expression of the coordinates.
    pub(crate) drives: Spanned<String>,
}

pub(crate) struct RawEmit {
    /// `"libm"` (the default) or `"inline"`.
    pub(crate) trig: Option<Spanned<String>>,
}

pub(crate) struct RawCoordinates {
    pub(crate) generalized: Spanned<Vec<Spanned<String>>>,
    pub(crate) prescribed: Vec<Spanned<String>>,
    /// Fixed by the loops (`[[loop]]`).
    pub(crate) dependent: Vec<Spanned<String>>,
}

pub(crate) struct RawParameter {
    pub(crate) value: Spanned<f64>,
    pub(crate) unit: String,
    pub(crate) description: String,
}

pub(crate) struct RawField {
    pub(crate) components: Spanned<Vec<Spanned<String>>>,
}

pub(crate) struct RawDynamics {
    pub(crate) inputs: Spanned<Vec<Spanned<String>>>,
    pub(crate) velocity_basis: Option<Spanned<Vec<Spanned<String>>>>,
}

pub(crate) struct RawChain {
    pub(crate) base_angle: Option<Spanned<String>>,
    /// Where the first joint is, `[x, y]` (the origin when absent).
    pub(crate) base_position: Option<Spanned<Vec<Spanned<String>>>>,
    /// Empty when absent, so that a chain without links gets the "chain is empty" message.
    pub(crate) link: Vec<Spanned<RawLink>>,
}

pub(crate) struct RawLink {
    pub(crate) name: Option<String>,
    pub(crate) joint: Spanned<String>,
    pub(crate) mass: Spanned<String>,
    pub(crate) inertia: Spanned<String>,
    pub(crate) length: Option<Spanned<String>>,
    pub(crate) com: Spanned<String>,
}

pub(crate) struct RawBody {
    pub(crate) name: String,
    pub(crate) mass: Spanned<String>,
    pub(crate) inertia: Spanned<String>,
    pub(crate) angle: Spanned<String>,
    pub(crate) position: Spanned<Vec<Spanned<String>>>,
}

/// Reads a model file's TOML (already parsed) into its raw parts.
pub(crate) fn read(doc: &Spanned<DeTable<'_>>) -> Result<RawModel> {
    const FIELDS: &[&str] = &[
        "name",
        "title",
        "notes",
        "coordinates",
        "parameters",
        "field",
        "dynamics",
        "chain",
        "body",
        "actuator",
        "point",
        "loop",
        "leg",
        "picture",
        "emit",
    ];
    let f = Fields::new(doc.get_ref(), doc.span(), FIELDS)?;
    // Each field is read once, where it stands in the document, so that a type
    // error early in the file is reported before one further down.
    let mut name = None;
    let mut title = None;
    let mut notes = None;
    let mut coordinates = None;
    let mut parameters = None;
    let mut field = None;
    let mut dynamics = None;
    let mut chain = None;
    let mut body = None;
    let mut actuator = None;
    let mut point = None;
    let mut loops = None;
    let mut legs = None;
    let mut picture = None;
    let mut emit = None;
    in_order(&f, |key| {
        let v = f.get(key).expect("a key of the table");
        match key {
            "name" => name = Some(string(v)?),
            "title" => title = Some(string(v)?.into_inner()),
            "notes" => notes = Some(string(v)?.into_inner()),
            "coordinates" => coordinates = Some(read_coordinates(v)?),
            "parameters" => parameters = Some(read_parameters(v)?),
            "field" => field = Some(read_field(v)?),
            "dynamics" => dynamics = Some(read_dynamics(v)?),
            "chain" => chain = Some(read_chain(v)?),
            "body" => body = Some(read_bodies(v)?),
            "actuator" => actuator = Some(read_array(v, read_actuator)?),
            "point" => point = Some(read_array(v, read_point)?),
            "loop" => loops = Some(read_array(v, super::loop_schema::read_loop)?),
            "leg" => legs = Some(read_array(v, super::loop_schema::read_leg)?),
            "picture" => picture = Some(read_picture(v)?),
            _ => emit = Some(read_emit(v)?),
        }
        Ok(())
    })?;
    let missing = |name: &str| -> Vec<SchemaError> {
        vec![SchemaError {
            message: format!("missing field `{name}`"),
            span: doc.span(),
        }]
    };
    Ok(RawModel {
        name: name.ok_or_else(|| missing("name"))?,
        title,
        notes,
        coordinates: coordinates.ok_or_else(|| missing("coordinates"))?,
        parameters: parameters.ok_or_else(|| missing("parameters"))?,
        field,
        dynamics: dynamics.ok_or_else(|| missing("dynamics"))?,
        chain,
        body: body.unwrap_or_default(),
        actuator: actuator.unwrap_or_default(),
        point: point.unwrap_or_default(),
        loops: loops.unwrap_or_default(),
        legs: legs.unwrap_or_default(),
        picture,
        emit,
    })
}

fn read_coordinates(v: &Spanned<DeValue<'_>>) -> Result<RawCoordinates> {
    let f = Fields::of(v, &["generalized", "prescribed", "dependent"], TABLE)?;
    let mut prescribed = Vec::new();
    let mut dependent = Vec::new();
    let mut generalized = None;
    in_order(&f, |key| {
        match key {
            "generalized" => generalized = Some(f.required("generalized", strings)?),
            "dependent" => dependent = f.required("dependent", strings)?.into_inner(),
            _ => prescribed = f.required("prescribed", strings)?.into_inner(),
        }
        Ok(())
    })?;
    Ok(RawCoordinates {
        generalized: match generalized {
            Some(g) => g,
            None => f.required("generalized", strings)?,
        },
        prescribed,
        dependent,
    })
}

fn read_parameters(
    v: &Spanned<DeValue<'_>>,
) -> Result<Vec<(Spanned<String>, Spanned<RawParameter>)>> {
    let DeValue::Table(table) = v.get_ref() else {
        return invalid(v, "a table");
    };
    all_or_problems(table.iter().map(|(key, value)| {
        let f = Fields::of(
            value,
            &["value", "unit", "description"],
            "a table with `value`, `unit` and `description`",
        )?;
        let (mut number_, mut unit, mut description) = (None, None, None);
        in_order(&f, |k| {
            let v = f.get(k).expect("a key of the table");
            match k {
                "value" => number_ = Some(number(v)?),
                "unit" => unit = Some(string(v)?.into_inner()),
                _ => description = Some(string(v)?.into_inner()),
            }
            Ok(())
        })?;
        let p = RawParameter {
            value: match number_ {
                Some(n) => n,
                None => f.required("value", number)?,
            },
            unit: match unit {
                Some(u) => u,
                None => f.required("unit", |v| string(v).map(Spanned::into_inner))?,
            },
            description: match description {
                Some(d) => d,
                None => f.required("description", |v| string(v).map(Spanned::into_inner))?,
            },
        };
        Ok((
            Spanned::new(key.span(), key.get_ref().to_string()),
            Spanned::new(value.span(), p),
        ))
    }))
}

fn read_field(v: &Spanned<DeValue<'_>>) -> Result<RawField> {
    let f = Fields::of(v, &["components"], TABLE)?;
    in_order(&f, |_| f.required("components", strings).map(drop))?;
    Ok(RawField {
        components: f.required("components", strings)?,
    })
}

fn read_dynamics(v: &Spanned<DeValue<'_>>) -> Result<Spanned<RawDynamics>> {
    let f = Fields::of(v, &["inputs", "velocity_basis"], TABLE)?;
    let (mut inputs, mut velocity_basis) = (None, None);
    in_order(&f, |key| {
        let v = f.get(key).expect("a key of the table");
        match key {
            "inputs" => inputs = Some(strings(v)?),
            _ => velocity_basis = Some(strings(v)?),
        }
        Ok(())
    })?;
    let inputs = match inputs {
        Some(i) => i,
        None => f.required("inputs", strings)?,
    };
    Ok(Spanned::new(
        v.span(),
        RawDynamics {
            inputs,
            velocity_basis,
        },
    ))
}

fn read_chain(v: &Spanned<DeValue<'_>>) -> Result<Spanned<RawChain>> {
    let f = Fields::of(v, &["base_angle", "base_position", "link"], TABLE)?;
    let (mut base_angle, mut base_position, mut link) = (None, None, Vec::new());
    in_order(&f, |key| {
        let v = f.get(key).expect("a key of the table");
        match key {
            "base_angle" => base_angle = Some(string(v)?),
            "base_position" => base_position = Some(strings(v)?),
            _ => link = read_array(v, read_link)?,
        }
        Ok(())
    })?;
    Ok(Spanned::new(
        v.span(),
        RawChain {
            base_angle,
            base_position,
            link,
        },
    ))
}

fn read_link(v: &Spanned<DeValue<'_>>) -> Result<RawLink> {
    const FIELDS: &[&str] = &["name", "joint", "mass", "inertia", "length", "com"];
    let f = Fields::of(v, FIELDS, TABLE)?;
    let mut seen: Vec<(&str, Spanned<String>)> = Vec::new();
    in_order(&f, |key| {
        seen.push((
            FIELDS.iter().find(|n| **n == key).expect("a known field"),
            string(f.get(key).expect("a key of the table"))?,
        ));
        Ok(())
    })?;
    let take = |name: &str| {
        seen.iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.clone())
    };
    let required = |name: &str| match take(name) {
        Some(v) => Ok(v),
        None => error(format!("missing field `{name}`"), f.span.clone()),
    };
    Ok(RawLink {
        name: take("name").map(Spanned::into_inner),
        joint: required("joint")?,
        mass: required("mass")?,
        inertia: required("inertia")?,
        length: take("length"),
        com: required("com")?,
    })
}

fn read_bodies(v: &Spanned<DeValue<'_>>) -> Result<Vec<Spanned<RawBody>>> {
    read_array(v, |item| {
        const FIELDS: &[&str] = &["name", "mass", "inertia", "angle", "position"];
        let f = Fields::of(item, FIELDS, TABLE)?;
        let mut seen: Vec<(&str, Spanned<String>)> = Vec::new();
        let mut position = None;
        in_order(&f, |key| {
            let v = f.get(key).expect("a key of the table");
            if key == "position" {
                position = Some(strings(v)?);
            } else {
                seen.push((
                    FIELDS.iter().find(|n| **n == key).expect("known"),
                    string(v)?,
                ));
            }
            Ok(())
        })?;
        let required = |name: &str| match seen.iter().find(|(n, _)| *n == name) {
            Some((_, v)) => Ok(v.clone()),
            None => error(format!("missing field `{name}`"), f.span.clone()),
        };
        Ok(RawBody {
            name: required("name")?.into_inner(),
            mass: required("mass")?,
            inertia: required("inertia")?,
            angle: required("angle")?,
            position: match position {
                Some(p) => p,
                None => f.required("position", strings)?,
            },
        })
    })
}

fn read_actuator(v: &Spanned<DeValue<'_>>) -> Result<RawActuator> {
    let f = Fields::of(v, &["name", "drives"], TABLE)?;
    let (mut name, mut drives) = (None, None);
    in_order(&f, |key| {
        let value = string(f.get(key).expect("a key of the table"))?;
        match key {
            "name" => name = Some(value),
            _ => drives = Some(value),
        }
        Ok(())
    })?;
    Ok(RawActuator {
        name: match name {
            Some(n) => n,
            None => f.required("name", string)?,
        },
        drives: match drives {
            Some(d) => d,
            None => f.required("drives", string)?,
        },
    })
}

fn read_point(v: &Spanned<DeValue<'_>>) -> Result<RawPoint> {
    let f = Fields::of(v, &["name", "position", "body", "offset"], TABLE)?;
    let (mut name, mut position, mut body, mut offset) = (None, None, None, None);
    in_order(&f, |key| {
        let value = f.get(key).expect("a key of the table");
        match key {
            "name" => name = Some(string(value)?),
            "position" => position = Some(strings(value)?),
            "body" => body = Some(string(value)?),
            _ => offset = Some(strings(value)?),
        }
        Ok(())
    })?;
    Ok(RawPoint {
        name: match name {
            Some(n) => n,
            None => f.required("name", string)?,
        },
        position,
        body,
        offset,
    })
}

fn read_picture(v: &Spanned<DeValue<'_>>) -> Result<RawPicture> {
    let f = Fields::of(v, &["pose"], TABLE)?;
    in_order(&f, |_| Ok(()))?;
    let mut pose = Vec::new();
    if let Some(p) = f.get("pose") {
        let DeValue::Table(table) = p.get_ref() else {
            return invalid(p, "a table of coordinate values");
        };
        for (key, value) in table.iter() {
            pose.push((
                Spanned::new(key.span(), key.get_ref().to_string()),
                number(value)?,
            ));
        }
    }
    Ok(RawPicture { pose })
}

fn read_emit(v: &Spanned<DeValue<'_>>) -> Result<RawEmit> {
    let f = Fields::of(v, &["trig"], TABLE)?;
    in_order(&f, |_| f.required("trig", string).map(drop))?;
    Ok(RawEmit {
        trig: f.optional("trig", string)?,
    })
}
