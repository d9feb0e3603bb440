//! Model-file names for the URDF's: identifiers made from its link and joint
//! names, and the named parameters that carry its numbers, each name given once.

use std::collections::BTreeSet;

/// A URDF name as a model-file name: letters, digits and `_`, starting with a letter.
pub(super) fn identifier(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    while out.contains("__") {
        out = out.replace("__", "_");
    }
    let out = out.trim_matches('_').to_string();
    if out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out
    } else {
        format!("j{out}")
    }
}

/// A named parameter of the model file.
pub(super) struct Parameter {
    pub(super) name: String,
    pub(super) value: f64,
    pub(super) unit: &'static str,
    pub(super) description: String,
}

/// The parameters in the order they are declared, their names unique.
#[derive(Default)]
pub(super) struct Parameters {
    pub(super) list: Vec<Parameter>,
    used: BTreeSet<String>,
}

impl Parameters {
    /// Declares a parameter named `wanted`, or `wanted_2`, `wanted_3`, … when an
    /// earlier one has that name (two URDF names can make one identifier); returns
    /// the name given.
    pub(super) fn add(
        &mut self,
        wanted: String,
        value: f64,
        unit: &'static str,
        description: String,
    ) -> String {
        let mut name = wanted.clone();
        let mut n = 2;
        while !self.used.insert(name.clone()) {
            name = format!("{wanted}_{n}");
            n += 1;
        }
        self.list.push(Parameter {
            name: name.clone(),
            value,
            unit,
            description,
        });
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_keep_letters_and_digits_and_start_with_a_letter() {
        for (urdf, model) in [
            ("shank", "shank"),
            ("j--a", "j_a"),
            ("_j_b_", "j_b"),
            ("j.c", "j_c"),
            ("1st-link", "j1st_link"),
            ("", "j"),
            ("ünï", "n"),
        ] {
            assert_eq!(identifier(urdf), model, "{urdf}");
        }
    }

    #[test]
    fn a_name_taken_gets_the_next_free_suffix() {
        let mut p = Parameters::default();
        let names: Vec<String> = ["a_x", "a_x", "a_x_2", "a_x"]
            .iter()
            .map(|w| p.add(w.to_string(), 1.0, "m", String::new()))
            .collect();
        assert_eq!(names, ["a_x", "a_x_2", "a_x_2_2", "a_x_3"]);
        assert_eq!(p.list.len(), 4);
    }
}
