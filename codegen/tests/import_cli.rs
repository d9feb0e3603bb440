//! `lagrangen import` as a user runs it: the biped's URDF becomes a model file
//! that `lagrangen check` derives; a URDF it refuses leaves the output file as it
//! was, with exit code 1 and the URDF's name, line and column on stderr.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_lagrangen");

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("import_cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/wheeled_biped.urdf")
}

fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().expect("exits, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_biped_urdf_imports_and_the_model_checks() {
    let dir = scratch("biped");
    std::fs::copy(fixture_urdf(), dir.join("biped.urdf")).unwrap();
    let (code, _, err) = run(
        &dir,
        &[
            "import",
            "biped.urdf",
            "--plane",
            "xz",
            "--prescribed",
            "th0",
            "--field",
            "base",
            "--out",
            "biped.toml",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let model = std::fs::read_to_string(dir.join("biped.toml")).unwrap();
    assert!(
        model.starts_with("# Imported from biped.urdf by `lagrangen import biped.urdf --plane xz --prescribed th0 --field base`."),
        "{model}"
    );
    let (code, out, err) = run(&dir, &["check", "biped.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("3 generalized and 1 prescribed coordinates"),
        "{out}"
    );
    // Without --out the model goes to standard output, the same text.
    let (code, out, err) = run(
        &dir,
        &[
            "import",
            "biped.urdf",
            "--plane",
            "xz",
            "--prescribed",
            "th0",
            "--field",
            "base",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, model);
}

#[test]
fn a_refused_urdf_writes_nothing_and_says_where() {
    let dir = scratch("refused");
    let urdf = std::fs::read_to_string(fixture_urdf()).unwrap().replacen(
        "<axis xyz=\"0 -1 0\"/>",
        "<axis xyz=\"0 0 1\"/>",
        2,
    );
    std::fs::write(dir.join("bent.urdf"), urdf).unwrap();
    std::fs::write(dir.join("bent.toml"), "the previous output\n").unwrap();
    let (code, _, err) = run(
        &dir,
        &["import", "bent.urdf", "--plane", "xz", "--out", "bent.toml"],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--> bent.urdf:"), "{err}");
    assert!(err.contains("the axis of joint `th0` is (0 0 1)"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("bent.toml")).unwrap(),
        "the previous output\n"
    );
    let (code, _, err) = run(&dir, &["import", "missing.urdf", "--plane", "xz"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot read `missing.urdf`"), "{err}");
    let (code, _, err) = run(&dir, &["import", "bent.urdf", "--plane", "xw"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`xw` is not a plane"), "{err}");
}
