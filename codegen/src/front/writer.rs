//! Model-file text written by the program rather than by hand: the catalogue's
//! chains ([`super::catalog`]) and the URDF importer both build their files here,
//! so that the two agree on quoting, number form and layout.
//!
//! The writer is line-based: every call appends whole lines, in the order the
//! file shows them, and blank lines are the caller's to place (a file reads best
//! when sections are separated as its author chose).

use std::fmt::Write as _;

/// Model-file (TOML) text, built line by line.
#[derive(Clone, Debug, Default)]
pub struct ModelWriter {
    text: String,
}

impl ModelWriter {
    /// An empty file.
    pub fn new() -> ModelWriter {
        ModelWriter::default()
    }

    /// `# …` for each line of `text`; an empty line is a lone `#`.
    pub fn comment(&mut self, text: &str) {
        for line in text.split('\n') {
            if line.is_empty() {
                self.text.push_str("#\n");
            } else {
                writeln!(self.text, "# {line}").unwrap();
            }
        }
    }

    /// An empty line.
    pub fn blank(&mut self) {
        self.text.push('\n');
    }

    /// A table header, `[name]`.
    pub fn table(&mut self, name: &str) {
        writeln!(self.text, "[{}]", dotted(name)).unwrap();
    }

    /// An array-of-tables header, `[[name]]`: one more entry of the array.
    pub fn array_table(&mut self, name: &str) {
        writeln!(self.text, "[[{}]]", dotted(name)).unwrap();
    }

    /// `key = "value"`.
    pub fn string(&mut self, key: &str, value: &str) {
        writeln!(self.text, "{} = {}", bare_or_quoted(key), quoted(value)).unwrap();
    }

    /// `key = """` and the text on the lines after it, for prose longer than a line.
    pub fn text(&mut self, key: &str, value: &str) {
        writeln!(self.text, "{} = {}", bare_or_quoted(key), multiline(value)).unwrap();
    }

    /// `key = ["a", "b", …]` on one line.
    pub fn strings<S: AsRef<str>>(&mut self, key: &str, items: &[S]) {
        let items: Vec<String> = items.iter().map(|s| quoted(s.as_ref())).collect();
        writeln!(
            self.text,
            "{} = [{}]",
            bare_or_quoted(key),
            items.join(", ")
        )
        .unwrap();
    }

    /// A named parameter of `[parameters]`:
    /// `name = { value = …, unit = "…", description = "…" }`.
    pub fn parameter(&mut self, name: &str, value: f64, unit: &str, description: &str) {
        writeln!(
            self.text,
            "{} = {{ value = {}, unit = {}, description = {} }}",
            bare_or_quoted(name),
            number(value),
            quoted(unit),
            quoted(description)
        )
        .unwrap();
    }

    /// The text written so far.
    pub fn finish(self) -> String {
        self.text
    }
}

/// A number as TOML and the model's expression grammar both read it: the shortest
/// digits that read back as `x`, always with a decimal point (a TOML integer would
/// not be a float, and `2` and `2.0` must not differ between files), never with an
/// exponent. Non-finite values are TOML's `inf` and `nan`, which the model's loader
/// refuses with its own message.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_string();
    }
    if x.is_infinite() {
        return if x < 0.0 { "-inf" } else { "inf" }.to_string();
    }
    // Rust's `Display` of an f64 is the shortest round-trip form without exponent.
    let s = format!("{x}");
    if s.contains('.') { s } else { format!("{s}.0") }
}

/// `text` as a TOML basic string: quotation marks, backslashes and the control
/// characters TOML forbids are escaped; everything else (tabs, any Unicode) is
/// written as is, so that ordinary text stays readable.
pub fn quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    escape_into(&mut out, text, false);
    out.push('"');
    out
}

/// `text` as a TOML multi-line basic string opened on its own line (TOML drops
/// that first newline), the closing quotes after the last character.
fn multiline(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 7);
    out.push_str("\"\"\"\n");
    escape_into(&mut out, text, true);
    out.push_str("\"\"\"");
    out
}

/// Appends `text` escaped for a basic string, keeping newlines when `multiline`.
fn escape_into(out: &mut String, text: &str, multiline: bool) {
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' if multiline => out.push('\n'),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push('\t'),
            c if c.is_control() && (c as u32) < 0x80 => {
                write!(out, "\\u{:04X}", c as u32).unwrap();
            }
            c => out.push(c),
        }
    }
}

/// Whether `key` may stand bare: ASCII letters, digits, `_` and `-`.
fn is_bare(key: &str) -> bool {
    !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn bare_or_quoted(key: &str) -> String {
    if is_bare(key) {
        key.to_string()
    } else {
        quoted(key)
    }
}

/// A table's dotted name (`chain.link`), each part bare or quoted.
fn dotted(name: &str) -> String {
    name.split('.')
        .map(bare_or_quoted)
        .collect::<Vec<_>>()
        .join(".")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_escape_what_toml_requires_and_nothing_else() {
        assert_eq!(quoted("plain … ẍ0"), "\"plain … ẍ0\"");
        assert_eq!(quoted(r#"say "hi""#), r#""say \"hi\"""#);
        assert_eq!(quoted(r"C:\robots\r.urdf"), r#""C:\\robots\\r.urdf""#);
        assert_eq!(quoted("two\nlines\r"), r#""two\nlines\r""#);
        assert_eq!(quoted("tab\there"), "\"tab\there\"");
        assert_eq!(quoted("bell\u{7}del\u{7f}"), r#""bell\u0007del\u007F""#);
        assert_eq!(
            multiline("a \"b\"\nc\\"),
            "\"\"\"\na \\\"b\\\"\nc\\\\\"\"\""
        );
    }

    #[test]
    fn numbers_are_the_shortest_round_trip_with_a_decimal_point() {
        for (x, text) in [
            (2.0, "2.0"),
            (-3.0, "-3.0"),
            (0.1, "0.1"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e-7, "0.0000001"),
            (1e20, "100000000000000000000.0"),
            (123456789.125, "123456789.125"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ] {
            assert_eq!(number(x), text, "{x:?}");
        }
        for x in [0.1, 1.0 / 3.0, 2.5e-300, 1.7976931348623157e308, -4.9e-324] {
            assert_eq!(number(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn keys_and_tables_are_bare_when_they_can_be() {
        let mut w = ModelWriter::new();
        w.table("chain");
        w.array_table("chain.link");
        w.string("joint", "q1");
        w.string("odd key", "x");
        assert_eq!(
            w.finish(),
            "[chain]\n[[chain.link]]\njoint = \"q1\"\n\"odd key\" = \"x\"\n"
        );
    }

    /// What the writer writes, the model's loader reads back: strings with
    /// quotes, backslashes and newlines, numbers to the bit.
    #[test]
    fn a_written_model_loads_back() {
        let title = "A \"quoted\" title with a \\ backslash";
        let notes = "Two lines,\nthe second with \"\"\" quotes and a \\.";
        let values = [0.1 + 0.2, 1e-7, 1e20, 2.0, 0.00167];
        let mut w = ModelWriter::new();
        w.comment("Written by the writer's test.\n\nAfter an empty comment line.");
        w.string("name", "round_trip");
        w.string("title", title);
        w.text("notes", notes);
        w.blank();
        w.table("coordinates");
        w.strings("generalized", &["q1"]);
        w.blank();
        w.table("parameters");
        for (i, v) in values.iter().enumerate() {
            w.parameter(
                &format!("p{i}"),
                *v,
                "kg",
                &format!("value {i}: \"{v}\"\n\\"),
            );
        }
        w.parameter("m", 1.5, "kg", "mass");
        w.parameter("I", 0.25, "kg m^2", "inertia");
        w.blank();
        w.table("dynamics");
        w.strings::<&str>("inputs", &[]);
        w.blank();
        w.array_table("body");
        w.string("name", "b");
        w.string("mass", "m");
        w.string("inertia", "I");
        w.string("angle", "q1");
        w.strings("position", &["p0*sin(q1)", "p1*cos(q1)"]);
        let text = w.finish();
        let model = crate::load("round_trip.toml", text.as_bytes())
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(model.title, title);
        assert_eq!(model.notes.as_deref(), Some(notes));
        for (i, v) in values.iter().enumerate() {
            let p = &model.parameters[i];
            assert_eq!(p.value.to_bits(), v.to_bits(), "{text}");
            assert_eq!(p.description, format!("value {i}: \"{v}\"\n\\"));
        }
        assert!(text.starts_with("# Written by the writer's test.\n#\n# After"));
    }
}
