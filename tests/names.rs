//! Every class of name a model could use (`tests/support/names.rs`), as a parameter
//! and as a coordinate: a refused name gives exactly one diagnostic, at the name,
//! saying why (the CLI's exit code 1 is in `codegen/tests/cli.rs`); an accepted one derives,
//! and the models using every accepted name (`tests/fixtures/names/`, which must be
//! what the generator writes) compile warning-free as C99, C11 and C++17 in every
//! header variant and agree with the oracle. Their Rust modules are compiled with
//! warnings denied in `tests/modules_compile.rs`.

#[path = "support/model_checks.rs"]
mod model_checks;
#[path = "support/names.rs"]
mod names;

use model_checks::Subject;
use names::{CLASSES, fixtures, pendulum_with};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn refused_names_give_one_diagnostic_at_the_name() {
    for class in CLASSES {
        let Some(phrase) = class.refused else {
            continue;
        };
        for name in class.names {
            for as_parameter in [true, false] {
                let text = pendulum_with(name, as_parameter);
                let role = if as_parameter {
                    "parameter"
                } else {
                    "coordinate"
                };
                let e = match lagrangen::load("pend.toml", text.as_bytes()) {
                    Err(e) => e,
                    Ok(_) => panic!("{} `{name}` as a {role} is accepted", class.what),
                };
                let rendered = e.to_string();
                assert_eq!(
                    e.diagnostics.len(),
                    1,
                    "`{name}` as a {role}: one mistake, one error:\n{rendered}"
                );
                let d = &e.diagnostics[0];
                assert_eq!(d.kind, lagrangen::ErrorKind::Model, "{rendered}");
                assert!(
                    d.message.contains(&format!("{role} `{name}`")) && d.message.contains(phrase),
                    "`{name}` as a {role}: expected `{phrase}` in:\n{rendered}"
                );
                // The caret is under the declaration: the first quoted or bare occurrence.
                let line = d.location.as_ref().expect("a location").line;
                let declared = text
                    .lines()
                    .position(|l| {
                        if as_parameter {
                            l.starts_with(&format!("{name} = "))
                        } else {
                            l.starts_with("generalized = ")
                        }
                    })
                    .unwrap()
                    + 1;
                assert_eq!(line, declared, "`{name}` as a {role}:\n{rendered}");
            }
        }
    }
}

#[test]
fn accepted_names_derive_as_parameters_and_as_coordinates() {
    for class in CLASSES.iter().filter(|c| c.refused.is_none()) {
        for name in class.names {
            for as_parameter in [true, false] {
                let s =
                    Subject::from_text(&format!("{name}.toml"), pendulum_with(name, as_parameter));
                let field = format!("    double {name};");
                if as_parameter {
                    assert!(
                        s.generated.c_header().contains(&field),
                        "`{name}` is a field of the parameters"
                    );
                }
            }
        }
    }
}

/// The committed fixtures are exactly what `tests/support/names.rs` writes; with
/// `LAGRANGEN_WRITE_FIXTURES=1` this test writes them.
#[test]
fn name_fixtures_are_what_the_generator_writes() {
    let dir = root().join("tests/fixtures/names");
    let write = std::env::var_os("LAGRANGEN_WRITE_FIXTURES").is_some();
    let mut expected: Vec<String> = Vec::new();
    for (file, text) in fixtures() {
        let path = dir.join(&file);
        if write {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &text).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == text,
            "tests/fixtures/names/{file} is not what tests/support/names.rs writes; run \
             `LAGRANGEN_WRITE_FIXTURES=1 cargo test --test names` and commit the result"
        );
        expected.push(file);
    }
    let mut present: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    expected.sort();
    assert_eq!(
        present, expected,
        "tests/fixtures/names/ holds exactly the generated models"
    );
}

/// Every model of accepted names, and the ones with constant outputs or empty
/// arguments, agree with the oracle and compile warning-free in every variant.
#[test]
fn accepted_name_models_compile_cleanly_and_agree_with_the_oracle() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("names");
    for (file, text) in fixtures() {
        let s = Subject::from_text(&format!("tests/fixtures/names/{file}"), text);
        s.check_against_the_oracle();
        s.check_latex_round_trips();
        let include = scratch.join(format!("include-{file}"));
        std::fs::create_dir_all(&include).unwrap();
        let name = &s.generated.dynamics.model.name;
        std::fs::write(include.join(format!("{name}.h")), s.generated.c_header()).unwrap();
        if !s.check_header_in(&include, &scratch.join(&file)) {
            return;
        }
        if !s.check_header_variants(&scratch.join(format!("variants-{file}"))) {
            return;
        }
    }
}
