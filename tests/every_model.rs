//! What holds for every model in `model/`, whatever a user put there: each derives,
//! agrees with the independent oracle, has `M` as the Hessian of `T`, gives the same
//! normal form on both derivation routes, prints LaTeX that reads back exactly, and
//! its committed header compiles warning-free and computes what the oracle does.
//! (That `generated/` is fresh is `tests/freshness.rs`.) No test here pins a value or
//! a text of a file in `model/`: those are pinned on the fixtures in `tests/fixtures/`.

#[path = "support/loop_checks.rs"]
mod loop_checks;
#[path = "support/model_checks.rs"]
mod model_checks;

use model_checks::{Subject, loop_model_files, model_files, serial_model_files};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The models without loops (those with loops are checked below by the loop checks).
fn subjects() -> Vec<Subject> {
    serial_model_files(root())
        .iter()
        .map(|rel| Subject::load(root(), rel))
        .collect()
}

/// The models with loops: their functions agree with each other, with central
/// differences and the Hessian of `T`, the regressors with `tau` at full rank,
/// the unactuated robot conserves energy (`support/loop_checks.rs`).
#[test]
fn every_loop_model_passes_the_loop_checks() {
    for rel in loop_model_files(root()) {
        loop_checks::Subject::load(root(), &rel).check_all();
    }
}

/// Each loop model's committed header: compiled with strict warnings as C99 and
/// C++17 and run against the programs in `double` and `float`; and its other
/// variants compiled.
#[test]
fn every_committed_loop_header_compiles_and_computes_what_the_programs_do() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("every_loop_model");
    for rel in loop_model_files(root()) {
        let s = loop_checks::Subject::load(root(), &rel);
        if !s.check_header(&root().join("generated/include"), &scratch) {
            return;
        }
        if !Subject::load(root(), &rel).check_header_variants(&scratch) {
            return;
        }
    }
}

#[test]
fn every_model_agrees_with_the_oracle() {
    for s in subjects() {
        s.check_against_the_oracle();
    }
}

#[test]
fn every_forward_dynamics_inverts_the_inverse_dynamics() {
    for s in subjects() {
        s.check_forward_dynamics();
    }
}

#[test]
fn every_linearization_matches_central_differences() {
    for s in subjects() {
        s.check_linearization();
    }
}

#[test]
fn every_models_points_jacobians_and_bias_match_the_oracle_and_differences() {
    for s in subjects() {
        s.check_points();
    }
}

#[test]
fn every_models_energy_matches_the_oracle_its_hessian_and_the_power_balance() {
    for s in subjects() {
        s.check_energy();
    }
}

#[test]
fn every_regressor_times_k_is_the_inverse_dynamics_and_has_rank_nb() {
    for s in subjects() {
        s.check_regressor();
    }
}

#[test]
fn every_mass_matrix_is_the_velocity_hessian_of_the_kinetic_energy() {
    for s in subjects() {
        s.check_mass_matrix_is_the_hessian_of_t();
    }
}

#[test]
fn every_model_gives_the_same_normal_form_on_both_routes() {
    for s in subjects() {
        s.check_both_routes_agree();
    }
}

#[test]
fn every_model_prints_latex_that_reads_back_exactly() {
    for s in subjects() {
        s.check_latex_round_trips();
    }
}

#[test]
fn every_committed_header_compiles_and_agrees_with_the_oracle() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("every_model");
    for s in subjects() {
        if !s.check_header(root(), &scratch) {
            return;
        }
    }
}

/// And every other variant of each header: inline trigonometry, `--f32-only`, as C99,
/// C11 and C++17, with every warning an error.
#[test]
fn every_header_variant_compiles_without_a_warning() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("every_model_variants");
    for s in subjects() {
        if !s.check_header_variants(&scratch) {
            return;
        }
    }
}

/// The README's change-the-model loop, as a user runs it, in a copy of the workspace: every
/// parameter value of every model in `model/` edited, five models of the user's own
/// added (a renamed cart-pole, a two-link arm with `lc1`/`lc2`, a wheeled inverted
/// pendulum written as explicit bodies, a leg on a prescribed moving hip and a
/// telescoping pendulum), then regenerated through the library call `cargo xtask
/// regenerate` makes; `generated/` is then fresh, and every check above holds for
/// every model of the copy.
#[test]
fn a_users_edited_values_and_own_models_keep_every_check_green() {
    let copy = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user_workspace");
    let _ = std::fs::remove_dir_all(&copy);
    for dir in ["model", "generated", "tests/reference"] {
        copy_dir(&root().join(dir), &copy.join(dir));
    }
    for rel in model_files(&copy) {
        let path = copy.join(&rel);
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = scale_values(&text, 1.1);
        assert_ne!(text, edited, "{rel} has parameter values to edit");
        std::fs::write(&path, edited).unwrap();
    }
    for (name, text) in USER_MODELS {
        std::fs::write(copy.join(format!("model/{name}.toml")), text).unwrap();
    }
    let rendered =
        lagrangen_control::render_workspace(&copy, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let changes = rendered.write(&copy).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        changes
            .iter()
            .any(|c| c.path == "generated/include/two_link.h"
                && c.action == lagrangen::internal::files::project::Action::Wrote)
    );
    let again = lagrangen_control::render_workspace(&copy, &|_| {}).unwrap();
    assert_eq!(
        again.stale(&copy),
        [],
        "regenerating leaves generated/ fresh"
    );
    let scratch = copy.join("build");
    let files = model_files(&copy);
    assert_eq!(files.len(), model_files(root()).len() + USER_MODELS.len());
    for rel in loop_model_files(&copy) {
        let s = loop_checks::Subject::load(&copy, &rel);
        s.check_all();
        s.check_header(&copy.join("generated/include"), &scratch);
    }
    for rel in serial_model_files(&copy) {
        let s = Subject::load(&copy, &rel);
        s.check_against_the_oracle();
        s.check_mass_matrix_is_the_hessian_of_t();
        s.check_both_routes_agree();
        s.check_latex_round_trips();
        s.check_points();
        s.check_energy();
        s.check_regressor();
        s.check_header(&copy, &scratch);
    }
    let stray: Vec<String> = walk(&copy.join("generated"))
        .into_iter()
        .filter(|p| p.ends_with(".tmp"))
        .collect();
    assert_eq!(stray, Vec::<String>::new(), "temporary files left behind");
}

/// Every `value = X` of a `[parameters]` entry multiplied by `factor`.
fn scale_values(text: &str, factor: f64) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let edited = line.find("{ value = ").and_then(|at| {
            let start = at + "{ value = ".len();
            let end = start + line[start..].find(',')?;
            let value: f64 = line[start..end].trim().parse().ok()?;
            Some(format!(
                "{}{:?}{}",
                &line[..start],
                value * factor,
                &line[end..]
            ))
        });
        out.push_str(edited.as_deref().unwrap_or(line));
        out.push('\n');
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

fn walk(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else {
            out.push(path.display().to_string());
        }
    }
    out
}

/// Models a user might add, each written the way docs/model-format.md describes.
const USER_MODELS: &[(&str, &str)] = &[
    (
        "sled_pole",
        r#"# The cart-pole with every name changed.
name = "sled_pole"
title = "Sled with a pole"

[coordinates]
generalized = ["s", "phi"]

[parameters]
msled = { value = 2.0, unit = "kg", description = "mass of the sled" }
mbob = { value = 0.3, unit = "kg", description = "mass of the pole" }
Ibob = { value = 0.01, unit = "kg m^2", description = "inertia of the pole" }
lbob = { value = 0.4, unit = "m", description = "pivot to the pole's centre of mass" }

[field]
components = ["gx", "gy"]

[dynamics]
inputs = ["gx", "gy"]

[[body]]
name = "sled"
mass = "msled"
inertia = "0"
angle = "0"
position = ["s", "0"]

[[body]]
name = "pole"
mass = "mbob"
inertia = "Ibob"
angle = "phi"
position = ["s - lbob*sin(phi)", "lbob*cos(phi)"]
"#,
    ),
    (
        "two_link",
        r#"name = "two_link"
title = "Two links with lc1 and lc2"

[coordinates]
generalized = ["q1", "q2"]

[parameters]
m1 = { value = 1.0, unit = "kg", description = "mass of link 1" }
m2 = { value = 1.0, unit = "kg", description = "mass of link 2" }
I1 = { value = 0.083, unit = "kg m^2", description = "inertia of link 1" }
I2 = { value = 0.33, unit = "kg m^2", description = "inertia of link 2" }
l1 = { value = 1.0, unit = "m", description = "length of link 1" }
lc1 = { value = 0.5, unit = "m", description = "joint 1 to the centre of mass of link 1" }
lc2 = { value = 1.0, unit = "m", description = "joint 2 to the centre of mass of link 2" }

[field]
components = ["a1", "a2"]

[dynamics]
inputs = ["a1", "a2"]

[chain]

[[chain.link]]
joint = "q1"
mass = "m1"
inertia = "I1"
length = "l1"
com = "lc1"

[[chain.link]]
joint = "q2"
mass = "m2"
inertia = "I2"
com = "lc2"
"#,
    ),
    (
        "wheeled_pendulum",
        r#"# A wheeled inverted pendulum: a wheel rolling without slipping and a body on its axle.
name = "wheeled_pendulum"
title = "Wheeled inverted pendulum"

[coordinates]
generalized = ["phi", "th"]

[parameters]
mw = { value = 0.5, unit = "kg", description = "mass of the wheel" }
Iw = { value = 0.002, unit = "kg m^2", description = "inertia of the wheel" }
R = { value = 0.08, unit = "m", description = "wheel radius" }
mb = { value = 4.0, unit = "kg", description = "mass of the body" }
Ib = { value = 0.05, unit = "kg m^2", description = "inertia of the body" }
L = { value = 0.2, unit = "m", description = "axle to the body's centre of mass" }

[field]
components = ["a1", "a2"]

[dynamics]
inputs = ["a1", "a2"]

[[body]]
name = "wheel"
mass = "mw"
inertia = "Iw"
angle = "-phi"
position = ["R*phi", "R"]

[[body]]
name = "body"
mass = "mb"
inertia = "Ib"
angle = "th"
position = ["R*phi - L*sin(th)", "R + L*cos(th)"]
"#,
    ),
    (
        "hip_leg",
        r#"# A two-link leg hanging from a hip whose position is prescribed.
name = "hip_leg"
title = "Leg on a moving hip"

[coordinates]
generalized = ["hip", "knee"]
prescribed = ["hx", "hy"]

[parameters]
mt = { value = 2.0, unit = "kg", description = "mass of the thigh" }
It = { value = 0.02, unit = "kg m^2", description = "inertia of the thigh" }
lt = { value = 0.3, unit = "m", description = "length of the thigh" }
dt = { value = 0.15, unit = "m", description = "hip to the thigh's centre of mass" }
ms = { value = 1.0, unit = "kg", description = "mass of the shank" }
Is = { value = 0.01, unit = "kg m^2", description = "inertia of the shank" }
ds = { value = 0.12, unit = "m", description = "knee to the shank's centre of mass" }

[field]
components = ["a1", "a2"]

[dynamics]
inputs = ["a1", "a2", "hx_ddot", "hy_ddot"]

[[body]]
name = "thigh"
mass = "mt"
inertia = "It"
angle = "hip"
position = ["hx + dt*sin(hip)", "hy - dt*cos(hip)"]

[[body]]
name = "shank"
mass = "ms"
inertia = "Is"
angle = "hip + knee"
position = ["hx + lt*sin(hip) + ds*sin(hip + knee)", "hy - lt*cos(hip) - ds*cos(hip + knee)"]
"#,
    ),
    (
        "telescope",
        r#"# A pendulum whose length is a coordinate (a prismatic joint along the link).
name = "telescope"
title = "Telescoping pendulum"

[coordinates]
generalized = ["th", "ext"]

[parameters]
m = { value = 1.5, unit = "kg", description = "mass at the tip" }
I = { value = 0.02, unit = "kg m^2", description = "inertia of the tip" }

[field]
components = ["a1", "a2"]

[dynamics]
inputs = ["a1", "a2"]

[[body]]
name = "tip"
mass = "m"
inertia = "I"
angle = "th"
position = ["-ext*sin(th)", "ext*cos(th)"]
"#,
    ),
];
