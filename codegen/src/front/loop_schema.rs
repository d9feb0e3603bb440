//! The schema of the loops' and legs' tables (`[[loop]]`, `[[leg]]`), read
//! like the rest of the model file (`super::schema`).

use super::toml_values::{Fields, Result, TABLE, in_order, invalid, number, string, strings};
use toml::Spanned;
use toml::de::DeValue;

/// `near = { phi2 = -2.65, … }`: dependent coordinates and their values.
pub(crate) type Near = Spanned<Vec<(Spanned<String>, Spanned<f64>)>>;

pub(crate) struct RawLoop {
    pub(crate) name: Spanned<String>,
    pub(crate) a: Spanned<RawLoopPoint>,
    pub(crate) b: Spanned<RawLoopPoint>,
    pub(crate) near: Near,
}

pub(crate) struct RawLoopPoint {
    pub(crate) body: Spanned<String>,
    pub(crate) offset: Spanned<Vec<Spanned<String>>>,
}

pub(crate) struct RawLeg {
    pub(crate) name: Spanned<String>,
    pub(crate) from: Spanned<String>,
    pub(crate) to: Spanned<String>,
}

pub(crate) fn read_loop(v: &Spanned<DeValue<'_>>) -> Result<RawLoop> {
    let f = Fields::of(v, &["name", "a", "b", "near"], TABLE)?;
    let (mut name, mut a, mut b, mut near) = (None, None, None, None);
    in_order(&f, |key| {
        let value = f.get(key).expect("a key of the table");
        match key {
            "name" => name = Some(string(value)?),
            "a" => a = Some(read_loop_point(value)?),
            "b" => b = Some(read_loop_point(value)?),
            _ => near = Some(read_near(value)?),
        }
        Ok(())
    })?;
    Ok(RawLoop {
        name: match name {
            Some(n) => n,
            None => f.required("name", string)?,
        },
        a: match a {
            Some(a) => a,
            None => f.required("a", read_loop_point)?,
        },
        b: match b {
            Some(b) => b,
            None => f.required("b", read_loop_point)?,
        },
        near: match near {
            Some(n) => n,
            None => f.required("near", read_near)?,
        },
    })
}

fn read_loop_point(v: &Spanned<DeValue<'_>>) -> Result<Spanned<RawLoopPoint>> {
    let f = Fields::of(v, &["body", "offset"], "a table with `body` and `offset`")?;
    in_order(&f, |key| match key {
        "body" => f.required("body", string).map(drop),
        _ => f.required("offset", strings).map(drop),
    })?;
    Ok(Spanned::new(
        v.span(),
        RawLoopPoint {
            body: f.required("body", string)?,
            offset: f.required("offset", strings)?,
        },
    ))
}

fn read_near(v: &Spanned<DeValue<'_>>) -> Result<Near> {
    let DeValue::Table(table) = v.get_ref() else {
        return invalid(v, "a table of dependent coordinates' values");
    };
    let mut out = Vec::new();
    for (key, value) in table.iter() {
        out.push((
            Spanned::new(key.span(), key.get_ref().to_string()),
            number(value)?,
        ));
    }
    Ok(Spanned::new(v.span(), out))
}

pub(crate) fn read_leg(v: &Spanned<DeValue<'_>>) -> Result<RawLeg> {
    let f = Fields::of(v, &["name", "from", "to"], TABLE)?;
    in_order(&f, |key| f.required(key, string).map(drop))?;
    Ok(RawLeg {
        name: f.required("name", string)?,
        from: f.required("from", string)?,
        to: f.required("to", string)?,
    })
}
