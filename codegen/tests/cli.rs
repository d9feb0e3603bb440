//! The `lagrangen` command as a user runs it: every hostile input gives a clean
//! error with the right exit code and the file's name, and no existing output
//! file changes.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_lagrangen");

/// The frozen biped fixture (not `model/`, which users edit).
fn biped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/wheeled_biped.toml")
}

/// A scratch folder per test, with three existing output files.
struct Scratch {
    dir: PathBuf,
}

const OLD: &str = "the previous output\n";

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("cli")
            .join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for f in ["out.h", "out.rs", "out.md"] {
            std::fs::write(dir.join(f), OLD).unwrap();
        }
        Scratch { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Runs `lagrangen generate MODEL --c out.h --rust out.rs --markdown out.md`.
    fn generate(&self, model: &Path) -> (i32, String) {
        let out = Command::new(BIN)
            .arg("generate")
            .arg(model)
            .args(["--c", "out.h", "--rust", "out.rs", "--markdown", "out.md"])
            .current_dir(&self.dir)
            .output()
            .unwrap();
        (
            out.status.code().expect("exits, not killed"),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    /// The outputs are exactly as before and no temporary file is left behind.
    fn assert_untouched(&self) {
        for f in ["out.h", "out.rs", "out.md"] {
            assert_eq!(
                std::fs::read_to_string(self.path(f)).unwrap(),
                OLD,
                "{f} changed"
            );
        }
        let stray: Vec<_> = std::fs::read_dir(&self.dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(stray.is_empty(), "temporary files left: {stray:?}");
    }
}

/// One hostile input: its bytes (or `None` to make the path a folder), the exit
/// code, and a phrase the message must contain.
fn check_hostile(name: &str, bytes: Option<Vec<u8>>, code: i32, phrase: &str) {
    let s = Scratch::new(name);
    let model = s.path("model.toml");
    match bytes {
        Some(b) => std::fs::write(&model, b).unwrap(),
        None => std::fs::create_dir_all(&model).unwrap(),
    }
    let (got, stderr) = s.generate(&model);
    assert_eq!(got, code, "{name}: exit code; stderr:\n{stderr}");
    assert!(
        stderr.contains("model.toml"),
        "{name}: the message names the file:\n{stderr}"
    );
    assert!(
        stderr.contains(phrase),
        "{name}: expected `{phrase}` in:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{name}: panicked:\n{stderr}");
    s.assert_untouched();
}

fn biped_with(from: &str, to: &str) -> Vec<u8> {
    let text = std::fs::read_to_string(biped()).unwrap();
    assert_eq!(
        text.matches(from).count(),
        1,
        "`{from}` occurs once in the biped"
    );
    text.replacen(from, to, 1).into_bytes()
}

#[test]
fn missing_file() {
    let s = Scratch::new("missing");
    let (code, stderr) = s.generate(&s.path("no_such_model.toml"));
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("no_such_model.toml") && stderr.contains("cannot read"),
        "{stderr}"
    );
    s.assert_untouched();
}

#[test]
fn a_folder() {
    check_hostile("folder", None, 2, "it is a folder");
}

#[test]
fn empty_file() {
    check_hostile("empty", Some(Vec::new()), 1, "the model file is empty");
}

#[test]
fn binary_file() {
    let bytes: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    check_hostile("binary", Some(bytes), 1, "not UTF-8");
}

#[test]
fn invalid_utf8() {
    let mut bytes = std::fs::read(biped()).unwrap();
    bytes.splice(200..200, [0xff, 0xfe]);
    check_hostile("invalid_utf8", Some(bytes), 1, "not UTF-8");
}

#[test]
fn absurdly_deep_nesting() {
    let deep = format!("com = \"{}x1c{}\"", "(".repeat(1000), ")".repeat(1000));
    check_hostile(
        "deep_expression",
        Some(biped_with("com = \"x1c\"", &deep)),
        1,
        "deeper than 256 levels",
    );
    // A flat sum is a tree as deep as it is long.
    let sum = format!("mass = \"m1{}\"", " + 1".repeat(1000));
    check_hostile(
        "long_sum",
        Some(biped_with("mass = \"m1\"", &sum)),
        1,
        "deeper than 256 levels",
    );
    let toml = format!("name = {}1{}\n", "[".repeat(100_000), "]".repeat(100_000));
    check_hostile(
        "deep_toml",
        Some(toml.into_bytes()),
        1,
        "max recursion depth met",
    );
}

#[test]
fn multi_megabyte_file() {
    let mut bytes = std::fs::read(biped()).unwrap();
    bytes.extend(std::iter::repeat_n(b'#', 3 * 1024 * 1024));
    check_hostile("huge", Some(bytes), 1, "larger than the limit");
}

#[test]
fn five_thousand_digit_number() {
    let digits = "9".repeat(5000);
    check_hostile(
        "digits_in_toml",
        Some(biped_with("value = 0.35,", &format!("value = {digits},"))),
        1,
        "integer number overflowed",
    );
    check_hostile(
        "digits_in_expression",
        Some(biped_with(
            "mass = \"m1\"",
            &format!("mass = \"m1 * {digits}\""),
        )),
        1,
        "limit",
    );
}

#[test]
fn a_wrong_model_reports_every_mistake_and_writes_nothing() {
    let bytes = biped_with("com = \"x1c\"", "com = \"x3c\"");
    let text =
        String::from_utf8(bytes)
            .unwrap()
            .replacen("mass = \"m2\"", "mass = \"sqrt(m2)\"", 1);
    let s = Scratch::new("wrong_model");
    std::fs::write(s.path("model.toml"), text).unwrap();
    let (code, stderr) = s.generate(&s.path("model.toml"));
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("unknown symbol `x3c` (did you mean `x1c`?)"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the function `sqrt` is not supported"),
        "{stderr}"
    );
    assert!(stderr.contains("model.toml:60:8"), "{stderr}");
    assert!(stderr.contains("2 problems found"), "{stderr}");
    s.assert_untouched();
}

#[test]
fn an_unwritable_output_changes_no_other_output() {
    let s = Scratch::new("unwritable");
    std::fs::create_dir_all(s.path("out.md.d")).unwrap();
    let out = Command::new(BIN)
        .arg("generate")
        .arg(biped())
        .args(["--c", "out.h", "--rust", "out.rs", "--markdown", "out.md.d"])
        .current_dir(&s.dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("out.md.d") && stderr.contains("no output file was changed"),
        "{stderr}"
    );
    s.assert_untouched();
}

#[test]
fn one_file_for_two_outputs_is_refused() {
    let s = Scratch::new("same_file");
    let out = Command::new(BIN)
        .arg("generate")
        .arg(biped())
        .args(["--c", "out.h", "--markdown", "./out.h"])
        .current_dir(&s.dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("two outputs") && stderr.contains("no output file was changed"),
        "{stderr}"
    );
    s.assert_untouched();
}

#[test]
fn generate_writes_every_output() {
    let s = Scratch::new("success");
    let (code, stderr) = s.generate(&biped());
    assert_eq!(code, 0, "{stderr}");
    let header = std::fs::read_to_string(s.path("out.h")).unwrap();
    assert!(
        header.contains("static inline void wheeled_biped_inverse_dynamics_f32("),
        "{header}"
    );
    // A user's own outputs name the command that made them, not this repository's xtask.
    for f in ["out.h", "out.rs", "out.md"] {
        let text = std::fs::read_to_string(s.path(f)).unwrap();
        assert!(
            text.contains("run `lagrangen generate`") && !text.contains("xtask"),
            "{f}:\n{text}"
        );
    }
    assert!(
        std::fs::read_to_string(s.path("out.rs"))
            .unwrap()
            .contains("pub fn inverse_dynamics")
    );
    assert!(
        std::fs::read_to_string(s.path("out.md"))
            .unwrap()
            .contains("M_{1,1} =")
    );
    // --f32-only leaves out the double set.
    let out = Command::new(BIN)
        .arg("generate")
        .arg(biped())
        .args(["--c", "f32.h", "--f32-only"])
        .current_dir(&s.dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    let f32_only = std::fs::read_to_string(s.path("f32.h")).unwrap();
    assert!(
        f32_only.contains("wheeled_biped_inverse_dynamics_f32(")
            && !f32_only.contains("wheeled_biped_inverse_dynamics(")
    );
}

#[test]
fn check_reports_sizes_counts_and_timings() {
    let out = Command::new(BIN)
        .arg("check")
        .arg(biped())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    for phrase in [
        "M 3×3",
        "G 3×3 (joints × field components), B 3×3",
        "3 field components (a), no actuators (B = I, u = tau), ",
        "forward_dynamics",
        "linearize",
        "inverse_dynamics",
        "stages: parse",
    ] {
        assert!(stdout.contains(phrase), "`{phrase}` in:\n{stdout}");
    }
}

#[test]
fn usage_errors_exit_with_two() {
    for args in [
        &["frobnicate"][..],
        &["generate"],
        &["generate", "x.toml", "--bogus"],
    ] {
        let out = Command::new(BIN).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
    let out = Command::new(BIN)
        .arg("generate")
        .arg(biped())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "nothing to write is a usage error"
    );
    let help = Command::new(BIN).arg("--help").output().unwrap();
    assert!(help.status.success());
    for sub in ["generate", "check"] {
        let out = Command::new(BIN).args([sub, "--help"]).output().unwrap();
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Example:"),
            "{sub} --help shows an example"
        );
    }
}

/// `--trig inline` calls no library sine or cosine, and means the same as the
/// model file's `[emit] trig = "inline"`; `--trig` overrides the file.
#[test]
fn trig_inline_from_the_flag_or_the_model_file() {
    let s = Scratch::new("trig");
    let header = |model: &Path, flag: Option<&str>, out: &str| -> String {
        let mut cmd = Command::new(BIN);
        cmd.arg("generate").arg(model).args(["--c", out]);
        if let Some(t) = flag {
            cmd.args(["--trig", t]);
        }
        let run = cmd.current_dir(&s.dir).output().unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        std::fs::read_to_string(s.path(out)).unwrap()
    };
    let libm = header(&biped(), None, "libm.h");
    let inline = header(&biped(), Some("inline"), "inline.h");
    let calls_libm =
        |h: &str| h.contains("= sin(") || h.contains("= sinf(") || h.contains("= cos(");
    assert!(calls_libm(&libm) && !libm.contains("_sincos("));
    assert!(!calls_libm(&inline) && inline.contains("_sincos("));
    let text = std::fs::read_to_string(biped()).unwrap();
    let in_file = text.replacen(
        "\n[dynamics]\n",
        "\n[emit]\ntrig = \"inline\"\n\n[dynamics]\n",
        1,
    );
    assert_ne!(in_file, text);
    let model = s.path("inline.toml");
    std::fs::write(&model, in_file).unwrap();
    let from_file = header(&model, None, "file.h");
    // Only the provenance line (model path and hash) differs.
    let body = |h: &str| h.lines().skip(2).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&from_file), body(&inline));
    assert_eq!(
        body(&header(&model, Some("libm"), "override.h")),
        body(&libm)
    );
}

/// `lagrangen check m.toml | head -0`: a reader that went away before anything was
/// written is not a crash (it was "failed printing to stdout: Broken pipe", exit 101).
#[test]
fn a_closed_stdout_is_not_a_panic() {
    for args in [vec!["check".to_string()], vec!["generate".to_string()]] {
        let s = Scratch::new(&format!("pipe-{}", args[0]));
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut cmd = Command::new(BIN);
        cmd.args(&args).arg(biped());
        if args[0] == "generate" {
            cmd.args(["--c", "out.h"]);
        }
        let out = cmd.current_dir(&s.dir).stdout(writer).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}

/// A refused name is a model error (exit 1) with its reason, and nothing is written.
#[test]
fn a_refused_name_is_a_model_error() {
    let text = String::from_utf8(biped_with("x2c = {", "NAN = {")).unwrap();
    check_hostile(
        "refused_name",
        Some(text.replace("\"x2c\"", "\"NAN\"").into_bytes()),
        1,
        "parameter `NAN` is defined by <math.h>, which the header includes",
    );
}
