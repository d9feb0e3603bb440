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

/// Whether a base parameter's formula (`m1*x1c^2 + m2*l1^2 + I1`) is positive
/// for every physical set of parameters, as far as their units show: a sum of
/// terms with positive numbers, each a product of masses (`kg`) and inertias
/// (`kg m^2`) and of other parameters to even powers. A negative estimate of
/// such a parameter implies a negative mass or inertia.
pub(crate) fn positive_by_units(formula: &str, units: &[(&str, &str)]) -> bool {
    if formula.contains(" - ") || formula.trim_start().starts_with('-') {
        return false;
    }
    let positive_unit = |u: &str| {
        let u = u.trim();
        u == "kg" || u == "kg m^2" || u == "kg*m^2" || u == "kg m2"
    };
    let mut any_mass = false;
    for term in formula.split(" + ") {
        let mut mass_like = false;
        for factor in term.split('*') {
            let factor = factor.trim();
            if factor.parse::<f64>().is_ok_and(|c| c > 0.0) {
                continue;
            }
            let (name, power) = match factor.split_once('^') {
                Some((n, p)) => match p.parse::<u32>() {
                    Ok(p) => (n, p),
                    Err(_) => return false,
                },
                None => (factor, 1),
            };
            let Some(&(_, unit)) = units.iter().find(|(n, _)| *n == name) else {
                return false;
            };
            if positive_unit(unit) {
                mass_like = true;
            } else if power % 2 == 1 {
                return false;
            }
        }
        if !mass_like {
            return false;
        }
        any_mass = true;
    }
    any_mass
}

#[cfg(test)]
mod positivity {
    use super::positive_by_units;

    #[test]
    fn sums_of_masses_and_inertias_are_positive() {
        let units = [("m1", "kg"), ("I1", "kg m^2"), ("l1", "m"), ("x1c", "m")];
        assert!(positive_by_units("m1*x1c^2 + m1*l1^2 + I1", &units));
        assert!(positive_by_units("I1", &units));
        assert!(
            !positive_by_units("m1*l1", &units),
            "a length to an odd power"
        );
        assert!(!positive_by_units("m1*l1^2 - I1", &units));
        assert!(!positive_by_units("q*m1", &units), "an unknown name");
    }
}
