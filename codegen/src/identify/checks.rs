//! Logs that are not what the model reads, caught before they are fitted: a
//! file separated by semicolons or tabs, columns named for coordinates the model
//! does not have (another model's log), and angles that look like degrees.

use super::error::{DataError, DataErrorKind};
use crate::front::diag::SourceFile;
use std::ops::Range;

/// A header that is one cell holding `;` or a tab: another separator.
pub(crate) fn separator(
    header: &str,
    span: Range<usize>,
    source: &SourceFile,
) -> Result<(), DataError> {
    if header.contains(',') {
        return Ok(());
    }
    let (name, sep) = if header.contains(';') {
        ("semicolons", ';')
    } else if header.contains('\t') {
        ("tabs", '\t')
    } else {
        return Ok(());
    };
    let cells = header.split(sep).count();
    Err(DataError::at(
        DataErrorKind::Separator,
        format!(
            "the header is separated by {name} ({cells} names), but lagrangen reads comma-separated values: replace the {name} with commas (and decimal commas with points)"
        ),
        source,
        span,
    ))
}

/// The coordinate a column is named after (`q3` of `q3_dot`, `q3_ddot`,
/// `tau_q3`), and whether the name says so by a suffix or prefix.
fn coordinate_of(name: &str) -> (&str, bool) {
    if let Some(base) = name
        .strip_suffix("_ddot")
        .or_else(|| name.strip_suffix("_dot"))
    {
        return (base, true);
    }
    if let Some(base) = name.strip_prefix("tau_") {
        return (base, true);
    }
    (name, false)
}

/// `(letters, number)` of a name like `q3` or `th12`.
fn numbered(name: &str) -> Option<(&str, u32)> {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (stem, number) = name.split_at(name.len() - digits);
    (!stem.is_empty() && digits > 0 && stem.chars().all(|c| c.is_ascii_alphabetic() || c == '_'))
        .then(|| number.parse().ok().map(|n| (stem, n)))
        .flatten()
}

/// Columns named like the model's coordinates but for one it does not have
/// (`q3`, `q3_dot` or `tau_q3` for a model of `q1`, `q2`): an error at the first,
/// for such a file is most likely another model's log. `columns` are the
/// header's unused names with their spans; `coordinates` the model's.
pub(crate) fn foreign_columns(
    columns: &[(String, Range<usize>)],
    coordinates: &[String],
    model: &str,
    source: &SourceFile,
) -> Result<(), DataError> {
    let stems: Vec<&str> = coordinates
        .iter()
        .filter_map(|c| numbered(c).map(|(s, _)| s))
        .collect();
    for (name, span) in columns {
        // `q3`, `q3_dot`, `tau_q3` alike: the coordinate it names.
        let (base, _) = coordinate_of(name);
        if coordinates.iter().any(|c| c == base) {
            continue;
        }
        let like = match numbered(base) {
            Some((stem, _)) => stems.contains(&stem),
            None => false,
        };
        if like {
            return Err(DataError::at(
                DataErrorKind::ForeignColumn {
                    column: name.clone(),
                },
                format!(
                    "column `{name}` is named for a coordinate `{base}`, which model `{model}` does not have (its coordinates: {}): is this another model's log?",
                    super::error::list(coordinates)
                ),
                source,
                span.clone(),
            ));
        }
    }
    Ok(())
}

/// A warning when an angle column, its linear trend removed (a wheel may turn
/// on and on), still swings over more than [`SWING`] rad: degrees, most likely,
/// where radians are read.
pub(crate) fn degrees(name: &str, values: impl Iterator<Item = f64>) -> Option<String> {
    let x: Vec<f64> = values.collect();
    if x.len() < 2 {
        return None;
    }
    let (lo, hi) = super::signal::detrended(&x)
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r), hi.max(r))
        });
    (hi - lo > SWING).then(|| {
        format!(
            "column `{name}` swings over {:.0} (its trend removed): angles are read in radians, and these look like degrees",
            hi - lo
        )
    })
}

/// Radians an angle may swing over, its trend removed, before it looks like degrees.
pub const SWING: f64 = 20.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_read_as_coordinates() {
        assert_eq!(coordinate_of("q3_ddot"), ("q3", true));
        assert_eq!(coordinate_of("tau_th2"), ("th2", true));
        assert_eq!(numbered("th12"), Some(("th", 12)));
        assert_eq!(numbered("current"), None);
        assert_eq!(numbered("3"), None);
    }

    #[test]
    fn degrees_are_told_from_radians() {
        let deg = (0..1000).map(|i| 90.0 * (i as f64 / 50.0).sin());
        assert!(degrees("q1", deg).is_some());
        let rad = (0..1000).map(|i| 1.5 * (i as f64 / 50.0).sin());
        assert!(degrees("q1", rad).is_none());
        // A wheel turning on and on is radians all the same.
        let wheel = (0..100000).map(|i| i as f64 * 0.01 + (i as f64 / 500.0).sin());
        assert!(degrees("phi_w", wheel).is_none());
    }
}
