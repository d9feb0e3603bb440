//! The result as `lagrangen identify` prints it: the data's size, the condition
//! number, the noise and the residual per coordinate, then one row per base
//! parameter with its estimate, standard error, the model file's value and what it
//! is in `k` and in the model's parameters.

use super::data::{Forces, list};
use super::solve::Identification;
use std::fmt;

impl Identification {
    /// The header's columns the model does not use, as a note for the user, if any.
    pub fn ignored_note(&self) -> Option<String> {
        let s = if self.ignored.len() == 1 { "" } else { "s" };
        (!self.ignored.is_empty()).then(|| {
            format!(
                "ignoring the column{s} {} of `{}`, which model `{}` does not use",
                list(&self.ignored),
                self.data,
                self.model
            )
        })
    }
}

impl fmt::Display for Identification {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let nq = self.residual_rms.len();
        let nb = self.parameters.len();
        let forces = match self.forces {
            Forces::Tau => "generalized forces",
            Forces::Actuators => "actuator inputs (tau = B u)",
        };
        writeln!(
            f,
            "{}: model `{}`, {} rows, {} equations ({nq} per row), {forces} from {}",
            self.data,
            self.model,
            self.rows,
            self.equations,
            self.force_columns.join(", ")
        )?;
        if let Some(d) = &self.derived {
            writeln!(f, "  made from the log: {d}")?;
        }
        writeln!(
            f,
            "  {nb} base parameters: the combinations of the {} lumped coefficients k that data can tell apart",
            self.lumped
        )?;
        writeln!(
            f,
            "  condition number of the stacked Yb: {:.2e} with its columns scaled to unit norm ({:.2e} unscaled); numerical rank {} of {nb}",
            self.condition, self.condition_unscaled, self.rank
        )?;
        if self.condition_excited != self.condition {
            writeln!(
                f,
                "  condition number over the columns this data excites (the others are zero in every row): {:.2e}",
                self.condition_excited
            )?;
        }
        let per = |v: &[(String, f64)]| {
            v.iter()
                .map(|(name, r)| format!("{name} {r:.3e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            f,
            "  fit: the residual's RMS is {} of the torque's",
            self.relative_residual
                .iter()
                .map(|(name, r)| format!("{:.2} % ({name})", 100.0 * r))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        writeln!(
            f,
            "  residual RMS per coordinate: {}; noise sigma = sqrt(RSS / (N - rank)) = {:.3e}",
            per(&self.residual_rms),
            self.sigma,
        )?;
        writeln!(
            f,
            "  standard errors with each coordinate's own noise, sigma_q = sqrt(RSS_q / (rows - leverage_q)): {}",
            per(&self.noise)
        )?;
        writeln!(f)?;
        let k_width = self
            .parameters
            .iter()
            .map(|p| p.formula.in_k.chars().count())
            .chain([4])
            .max()
            .unwrap_or(4);
        writeln!(
            f,
            "{:>4}  {:>17}  {:>9}  {:>17}  {:<k_width$}  formula in the parameters",
            "b", "estimate", "std error", "model value", "in k"
        )?;
        for p in &self.parameters {
            let (est, se) = match (p.estimate, p.standard_error) {
                // Ten digits: what the fit determines, for a tool reading the table.
                (Some(e), Some(s)) => (format!("{e:.10e}"), format!("{s:.2e}")),
                _ => ("not excited".to_string(), "-".to_string()),
            };
            writeln!(
                f,
                "{:>4}  {est:>17}  {se:>9}  {:>17}  {:<k_width$}  {}",
                p.index,
                format!("{:.10e}", p.model_value),
                p.formula.in_k,
                p.formula.in_parameters
            )?;
        }
        Ok(())
    }
}
