//! Reading TOML values with serde's messages: the pieces of [`super::schema`]
//! (and of the loops' tables, `super::loop_schema`) that every table uses, so
//! that each problem is reported where it is, in serde's words.

use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A schema problem: serde's message and where it is.
pub(crate) struct SchemaError {
    pub(crate) message: String,
    pub(crate) span: Range<usize>,
}

/// Every problem found, in document order (at least one).
pub(super) type Result<T> = std::result::Result<T, Vec<SchemaError>>;

pub(super) fn error<T>(message: String, span: Range<usize>) -> Result<T> {
    Err(vec![SchemaError { message, span }])
}

/// The items' values, or the problems of every item that has one (not only the
/// first item's), so that a mistake in the third `[[body]]` is not hidden by one in
/// the first.
pub(super) fn all_or_problems<T>(items: impl Iterator<Item = Result<T>>) -> Result<Vec<T>> {
    let mut values = Vec::new();
    let mut problems = Vec::new();
    for item in items {
        match item {
            Ok(v) => values.push(v),
            Err(e) => problems.extend(e),
        }
    }
    if problems.is_empty() {
        Ok(values)
    } else {
        Err(problems)
    }
}

/// What a struct is expected to be in "invalid type" messages.
pub(super) const TABLE: &str = "a table";

/// A TOML value as serde's `Unexpected` names it in "invalid type" messages (a
/// datetime by its own name, which serde would not show).
fn unexpected(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("string {:?}", s.as_ref()),
        DeValue::Integer(i) => format!("integer `{}`", i.as_str()),
        DeValue::Float(f) => format!("floating point `{}`", f.as_str()),
        DeValue::Boolean(b) => format!("boolean `{b}`"),
        DeValue::Datetime(d) => format!("datetime `{d}`"),
        DeValue::Table(_) => "map".to_string(),
        DeValue::Array(_) => "sequence".to_string(),
    }
}

pub(super) fn invalid<T>(v: &Spanned<DeValue<'_>>, expected: &str) -> Result<T> {
    error(
        format!(
            "invalid type: {}, expected {expected}",
            unexpected(v.get_ref())
        ),
        v.span(),
    )
}

pub(super) fn string(v: &Spanned<DeValue<'_>>) -> Result<Spanned<String>> {
    match v.get_ref() {
        DeValue::String(s) => Ok(Spanned::new(v.span(), s.to_string())),
        _ => invalid(v, "a string"),
    }
}

pub(super) fn strings(v: &Spanned<DeValue<'_>>) -> Result<Spanned<Vec<Spanned<String>>>> {
    match v.get_ref() {
        DeValue::Array(items) => {
            let out = all_or_problems(items.iter().map(string))?;
            Ok(Spanned::new(v.span(), out))
        }
        _ => invalid(v, "a sequence"),
    }
}

/// A number: an integer or a float, as serde's `f64` takes either. Out of range is
/// `toml`'s own message.
pub(super) fn number(v: &Spanned<DeValue<'_>>) -> Result<Spanned<f64>> {
    let overflow = |what: &str| error(format!("{what} number overflowed"), v.span());
    let x = match v.get_ref() {
        DeValue::Integer(i) => {
            let text = i.as_str();
            let radix = i.radix();
            match i128::from_str_radix(text, radix) {
                Ok(n) => n as f64,
                Err(_) => match u128::from_str_radix(text, radix) {
                    Ok(n) => n as f64,
                    Err(_) => return overflow("integer"),
                },
            }
        }
        DeValue::Float(f) => {
            let x: f64 = f.as_str().parse().unwrap_or(f64::INFINITY);
            // `1e400` is not infinity: only `inf` is.
            if x.is_infinite() && !f.as_str().contains("inf") {
                return overflow("floating-point");
            }
            x
        }
        _ => return invalid(v, "f64"),
    };
    Ok(Spanned::new(v.span(), x))
}

/// The entries of a table as a struct with these `fields` sees them: each key must
/// be one of them (serde's `deny_unknown_fields`); `read` takes each known entry in
/// document order.
pub(super) struct Fields<'t, 'i> {
    pub(super) table: &'t DeTable<'i>,
    pub(super) span: Range<usize>,
    pub(super) names: &'static [&'static str],
}

impl<'t, 'i> Fields<'t, 'i> {
    /// A table value with these fields, or serde's "invalid type" for another value.
    pub(super) fn of(
        v: &'t Spanned<DeValue<'i>>,
        names: &'static [&'static str],
        what: &str,
    ) -> Result<Self> {
        match v.get_ref() {
            DeValue::Table(table) => Fields::new(table, v.span(), names),
            _ => invalid(v, what),
        }
    }

    pub(super) fn new(
        table: &'t DeTable<'i>,
        span: Range<usize>,
        names: &'static [&'static str],
    ) -> Result<Self> {
        Ok(Fields { table, span, names })
    }

    pub(super) fn get(&self, name: &str) -> Option<&'t Spanned<DeValue<'i>>> {
        debug_assert!(self.names.contains(&name), "`{name}` is a field");
        self.table
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == name)
            .map(|(_, v)| v)
    }

    pub(super) fn optional<T>(
        &self,
        name: &str,
        read: impl Fn(&'t Spanned<DeValue<'i>>) -> Result<T>,
    ) -> Result<Option<T>> {
        self.get(name).map(read).transpose()
    }

    pub(super) fn required<T>(
        &self,
        name: &str,
        read: impl Fn(&'t Spanned<DeValue<'i>>) -> Result<T>,
    ) -> Result<T> {
        match self.get(name) {
            Some(v) => read(v),
            None => error(format!("missing field `{name}`"), self.span.clone()),
        }
    }
}

/// serde's list of expected fields: "`a`", "`a` or `b`", "one of `a`, `b`, `c`".
pub(super) fn one_of(names: &[&str]) -> String {
    match names {
        [] => "there are no fields".into(),
        [a] => format!("`{a}`"),
        [a, b] => format!("`{a}` or `{b}`"),
        _ => format!(
            "one of {}",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads the fields of a table in document order and reports every problem in it,
/// in that order: each key that is no field (serde's `deny_unknown_fields`) and
/// each field's value that `each` rejects. Only when there is none does the caller
/// go on to report the first missing field, in the order of its fields.
pub(super) fn in_order<'t, 'i>(
    f: &Fields<'t, 'i>,
    mut each: impl FnMut(&str) -> Result<()>,
) -> Result<()> {
    let mut problems = Vec::new();
    for (key, _) in f.table.iter() {
        let name: &str = key.get_ref();
        if !f.names.contains(&name) {
            problems.push(SchemaError {
                message: format!("unknown field `{name}`, expected {}", one_of(f.names)),
                span: key.span(),
            });
        } else if let Err(e) = each(name) {
            problems.extend(e);
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// An array of tables (`[[chain.link]]`, `[[body]]`), each read by `read`.
pub(super) fn read_array<T>(
    v: &Spanned<DeValue<'_>>,
    read: impl Fn(&Spanned<DeValue<'_>>) -> Result<T>,
) -> Result<Vec<Spanned<T>>> {
    match v.get_ref() {
        DeValue::Array(items) => all_or_problems(
            items
                .iter()
                .map(|item| Ok(Spanned::new(item.span(), read(item)?))),
        ),
        _ => invalid(v, "a sequence"),
    }
}
