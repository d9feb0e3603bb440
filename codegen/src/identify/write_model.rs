//! `lagrangen identify --write-model OUT.toml`: the model file with the values
//! the fit determines. A base parameter that is one physical parameter times a
//! number (`m`, `2*J`) gives that parameter; the others are combinations,
//! which a comment at the end lists with their estimates, since no one value of
//! their parameters is what the data say.

use super::solve::Identification;
use std::fmt::Write;

/// `(parameter, factor)` when a formula is a single parameter times a number.
fn single(formula: &str, parameters: &[&str]) -> Option<(String, f64)> {
    let f = formula.trim();
    let (factor, name) = match f.split_once('*') {
        Some((c, n)) => (c.trim().parse::<f64>().ok()?, n.trim()),
        None => (1.0, f),
    };
    (parameters.contains(&name) && factor != 0.0).then(|| (name.to_string(), factor))
}

impl Identification {
    /// The model file's `text` with each parameter the fit determines on its own
    /// set to its estimate, and a comment with every base parameter's estimate.
    pub fn write_model(&self, text: &str, parameters: &[&str]) -> String {
        let mut set: Vec<(String, f64)> = Vec::new();
        for p in &self.parameters {
            if let (Some(e), Some((name, factor))) =
                (p.estimate, single(&p.formula.in_parameters, parameters))
            {
                set.push((name, e / factor));
            }
        }
        let mut out = String::with_capacity(text.len() + 1024);
        for line in text.lines() {
            let edited = set.iter().find_map(|(name, value)| {
                let rest = line.trim_start().strip_prefix(name.as_str())?;
                let rest = rest.trim_start().strip_prefix('=')?;
                let at = line.find("value =")? + "value =".len();
                let end = at + line[at..].find(',')?;
                (rest.trim_start().starts_with('{'))
                    .then(|| format!("{} {value:?}{}", &line[..at], &line[end..]))
            });
            out.push_str(edited.as_deref().unwrap_or(line));
            out.push('\n');
        }
        let _ = writeln!(
            out,
            "\n# Identified by `lagrangen identify` from {} ({} rows).",
            self.data, self.rows
        );
        if set.is_empty() {
            out.push_str(
                "# No base parameter is one parameter alone, so no value above was changed.\n",
            );
        } else {
            let names: Vec<&str> = set.iter().map(|(n, _)| n.as_str()).collect();
            let _ = writeln!(out, "# Set from the data: {}.", names.join(", "));
        }
        out.push_str("# The base parameters (the combinations the data determine), estimate +- standard error:\n");
        for p in &self.parameters {
            let value = match (p.estimate, p.standard_error) {
                (Some(e), Some(s)) => format!("{e:.10e} +- {s:.2e}"),
                _ => "not excited by the data".to_string(),
            };
            let _ = writeln!(
                out,
                "#   beta{} = {} = {value} (the file had {:.10e})",
                p.index, p.formula.in_parameters, p.model_value
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_parameters_are_read_off_the_formula() {
        let names = ["m", "J", "l"];
        assert_eq!(single("m", &names), Some(("m".into(), 1.0)));
        assert_eq!(single("2*J", &names), Some(("J".into(), 2.0)));
        assert_eq!(single("m*l", &names), None);
        assert_eq!(single("m + J", &names), None);
    }
}
