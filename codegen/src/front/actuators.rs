//! The actuators of a model file: each drives a quantity `d(q, r)` of the
//! coordinates, and its column of `B` is `∂d/∂q` (virtual work: the actuator's
//! force `u` does work `u δd = u ∂d/∂q δq`). Checked here: the quantity depends
//! on the configuration only and changes with a generalized coordinate, no two
//! actuators drive the same quantity, there are no more actuators than
//! generalized coordinates, and the columns are independent at the model's values.

use super::diag::ErrorKind;
use super::model::Actuator;
use super::schema::RawActuator;
use super::validate::Validator;
use crate::algebra::normal::Poly;
use crate::algebra::symbols::{SymId, SymbolKind};
use toml::Spanned;

/// Configurations at which the columns' independence is tested: some are enough,
/// since a dependence that holds at all of them holds generically.
const PROBES: usize = 4;

impl Validator<'_> {
    /// Validates the `[[actuator]]` tables; `generalized` are the open tree's
    /// coordinates, of which `dependent` are fixed by loops (no motor drives those).
    pub(super) fn actuators(
        &mut self,
        raw: &[Spanned<RawActuator>],
        generalized: &[SymId],
        dependent: &[SymId],
    ) -> Vec<Actuator> {
        let independent = &generalized[..generalized.len() - dependent.len()];
        let mut out: Vec<(Actuator, std::ops::Range<usize>)> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for (i, a) in raw.iter().enumerate() {
            let a = a.get_ref();
            let name = a.name.get_ref().clone();
            self.check_name(&a.name, "actuator");
            if names.contains(&name) {
                let span = self.content_span(&a.name);
                self.error(
                    ErrorKind::Duplicate,
                    format!("actuator `{name}` is declared twice"),
                    span,
                );
            }
            names.push(name.clone());
            let span = self.content_span(&a.drives);
            if i == independent.len() {
                self.error(
                    ErrorKind::Model,
                    format!(
                        "the model has {} actuators but {} generalized coordinates: at most one actuator per coordinate",
                        raw.len(),
                        independent.len()
                    ),
                    span.clone(),
                );
            }
            let Some(drives) = self.expr(&a.drives) else {
                continue;
            };
            if let Some(bad) = drives.symbols().into_iter().find(|&x| {
                !matches!(
                    self.symbols.get(x).kind,
                    SymbolKind::Parameter | SymbolKind::Coordinate(_)
                )
            }) {
                let bad = self.symbols.name(bad).to_string();
                self.error(
                    ErrorKind::Model,
                    format!(
                        "the quantity actuator `{name}` drives depends on `{bad}`; it may only use coordinates and parameters"
                    ),
                    span,
                );
                continue;
            }
            if let Some(&q) = dependent.iter().find(|&&q| drives.contains(q)) {
                let q = self.symbols.name(q).to_string();
                self.error(
                    ErrorKind::Model,
                    format!(
                        "actuator `{name}` drives a quantity of `{q}`, a dependent coordinate that a loop fixes; motors drive independent coordinates (list `{q}` under `generalized` and make another coordinate dependent)"
                    ),
                    span,
                );
                continue;
            }
            let column: Option<Vec<Poly>> =
                generalized.iter().map(|&q| drives.diff(q).ok()).collect();
            let Some(column) = column else {
                self.error(
                    ErrorKind::Overflow,
                    format!(
                        "rational overflow while differentiating what actuator `{name}` drives"
                    ),
                    span,
                );
                continue;
            };
            if column.iter().all(Poly::is_zero) {
                self.error(
                    ErrorKind::Model,
                    format!(
                        "actuator `{name}` drives `{}`, which no generalized coordinate changes, so its column of B is zero",
                        a.drives.get_ref()
                    ),
                    span,
                );
                continue;
            }
            let negated = drives.neg().ok();
            if let Some((other, _)) = out
                .iter()
                .find(|(o, _)| o.drives == drives || Some(&o.drives) == negated.as_ref())
            {
                self.error(
                    ErrorKind::Duplicate,
                    format!(
                        "actuators `{}` and `{name}` drive the same quantity",
                        other.name
                    ),
                    span,
                );
                continue;
            }
            out.push((
                Actuator {
                    name,
                    drives,
                    drives_text: a.drives.get_ref().trim().to_string(),
                    column,
                },
                span,
            ));
        }
        self.check_independent(&out, independent);
        out.into_iter().map(|(a, _)| a).collect()
    }

    /// The columns of `B`, evaluated at the model's parameter values and a few fixed
    /// configurations, must be independent at one of them at least.
    fn check_independent(&mut self, acts: &[(Actuator, std::ops::Range<usize>)], q: &[SymId]) {
        if acts.len() < 2 || acts.len() > q.len() {
            return;
        }
        let mut values = vec![0.0; self.symbols.len()];
        for (id, v) in &self.values {
            values[id.index()] = *v;
        }
        // The first actuator whose column depends on the earlier ones, at every probe.
        let mut first_dependent: Option<usize> = None;
        for probe in 0..PROBES {
            for (i, (id, s)) in self.symbols.iter().enumerate() {
                if matches!(s.kind, SymbolKind::Coordinate(_)) {
                    // Fixed, irregular values: (0.3, -0.7, 1.1, …), shifted per probe.
                    values[id.index()] = ((i * 7 + probe * 13) % 19) as f64 / 6.0 - 1.5;
                }
            }
            let columns: Vec<Vec<f64>> = acts
                .iter()
                .map(|(a, _)| a.column.iter().map(|p| p.eval(&values)).collect())
                .collect();
            match dependent(&columns) {
                None => return,
                Some(i) => first_dependent = Some(first_dependent.map_or(i, |j: usize| j.max(i))),
            }
        }
        if let Some(i) = first_dependent {
            let (a, span) = &acts[i];
            self.error(
                ErrorKind::Model,
                format!(
                    "the direction actuator `{}` drives (its column of B) is a combination of the earlier actuators' at the model's values, so they cannot be told apart",
                    a.name
                ),
                span.clone(),
            );
        }
    }
}

/// The index of the first vector that depends on the earlier ones (Gram–Schmidt
/// with a relative tolerance), or `None` when all are independent.
fn dependent(columns: &[Vec<f64>]) -> Option<usize> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for (i, c) in columns.iter().enumerate() {
        let norm = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut r = c.clone();
        for b in &basis {
            let dot: f64 = r.iter().zip(b).map(|(x, y)| x * y).sum();
            for (x, y) in r.iter_mut().zip(b) {
                *x -= dot * y;
            }
        }
        let rest = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        if rest <= 1e-9 * norm.max(1e-300) {
            return Some(i);
        }
        basis.push(r.iter().map(|x| x / rest).collect());
    }
    None
}
