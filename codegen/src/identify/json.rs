//! The result as JSON (`lagrangen identify --json OUT.json`), for tools: every
//! base parameter with its expression, estimate, standard error and the model
//! file's value; the fit's quality per channel; the condition numbers; which
//! parameters the data excite; the warnings; how missing columns were made.
//! Written by hand (the library has no serde): numbers in Rust's shortest
//! round-trip form, `null` for what has no value.

use super::solve::Identification;
use std::fmt::Write;

/// A JSON string literal.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON number, or `null` when it is not finite (JSON has no infinity).
fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".into()
    }
}

impl Identification {
    /// The result as a JSON object (see the module's documentation and
    /// `docs/identification.md`).
    pub fn to_json(&self) -> String {
        let mut o = String::from("{\n");
        let _ = writeln!(o, "  \"model\": {},", string(&self.model));
        let _ = writeln!(o, "  \"data\": {},", string(&self.data));
        let _ = writeln!(o, "  \"rows\": {},", self.rows);
        let _ = writeln!(o, "  \"equations\": {},", self.equations);
        let _ = writeln!(o, "  \"rank\": {},", self.rank);
        let _ = writeln!(o, "  \"condition\": {},", number(self.condition));
        let _ = writeln!(
            o,
            "  \"condition_excited\": {},",
            number(self.condition_excited)
        );
        let channels = |v: &[(String, f64)]| {
            let items: Vec<String> = v
                .iter()
                .map(|(n, x)| format!("{}: {}", string(n), number(*x)))
                .collect();
            format!("{{{}}}", items.join(", "))
        };
        let _ = writeln!(
            o,
            "  \"relative_residual\": {},",
            channels(&self.relative_residual)
        );
        let _ = writeln!(o, "  \"residual_rms\": {},", channels(&self.residual_rms));
        let _ = writeln!(o, "  \"noise\": {},", channels(&self.noise));
        let derived = match &self.derived {
            None => "null".to_string(),
            Some(d) => format!(
                "{{\"rate\": {}, \"cutoff\": {}, \"cutoff_chosen\": {}, \"trimmed\": {}, \"differentiated\": [{}]}}",
                number(d.rate),
                d.cutoff.map_or("null".into(), |(c, _)| number(c)),
                d.cutoff.is_some_and(|(_, chosen)| chosen),
                d.trimmed,
                d.differentiated
                    .iter()
                    .map(|c| string(c))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let _ = writeln!(o, "  \"derived\": {derived},");
        let warnings: Vec<String> = self
            .warnings
            .iter()
            .map(|w| format!("    {}", string(w)))
            .collect();
        let _ = writeln!(o, "  \"warnings\": [\n{}\n  ],", warnings.join(",\n"));
        let parameters: Vec<String> = self
            .parameters
            .iter()
            .map(|p| {
                format!(
                    "    {{\"index\": {}, \"in_k\": {}, \"formula\": {}, \"excited\": {}, \"estimate\": {}, \"standard_error\": {}, \"model_value\": {}}}",
                    p.index,
                    string(&p.formula.in_k),
                    string(&p.formula.in_parameters),
                    p.estimate.is_some(),
                    p.estimate.map_or("null".into(), number),
                    p.standard_error.map_or("null".into(), number),
                    number(p.model_value)
                )
            })
            .collect();
        let _ = writeln!(o, "  \"parameters\": [\n{}\n  ]", parameters.join(",\n"));
        o.push_str("}\n");
        o
    }
}
