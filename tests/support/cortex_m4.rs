//! Compiling a C function for a Cortex-M4F and reading its machine code back, for
//! the instruction-count and no-branch tests.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The flags of the Cortex-M4F target with a hardware single-precision FPU.
pub const FLAGS: &[&str] = &[
    "-std=c99",
    "-O2",
    "-mcpu=cortex-m4",
    "-mthumb",
    "-mfloat-abi=hard",
    "-mfpu=fpv4-sp-d16",
];

/// Compiles `source` (which includes headers from `include`) in `dir` and returns
/// the disassembled instructions of `function`, one line each. `None` when
/// `arm-none-eabi-gcc` cannot be run outside CI (the caller skips with a note);
/// in CI, which installs it (`.ci/run`), that is a failure.
pub fn instructions(
    dir: &Path,
    include: &Path,
    source: &str,
    function: &str,
) -> Option<Vec<String>> {
    std::fs::create_dir_all(dir).unwrap();
    let (src, obj) = (
        dir.join(format!("{function}.c")),
        dir.join(format!("{function}.o")),
    );
    std::fs::write(&src, source).unwrap();
    let compiled = Command::new("arm-none-eabi-gcc")
        .args(FLAGS)
        .args([
            "-Wall",
            "-Wextra",
            "-Wconversion",
            "-Wdouble-promotion",
            "-Werror",
            "-c",
        ])
        .arg("-I")
        .arg(include)
        .arg(&src)
        .arg("-o")
        .arg(&obj)
        .output();
    let compiled = match compiled {
        Ok(out) => out,
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!(
                "note: skipped: arm-none-eabi-gcc cannot be run ({e}); `.ci/run` installs gcc-arm-none-eabi"
            );
            return None;
        }
        Err(e) => panic!("arm-none-eabi-gcc is required in CI: {e}"),
    };
    assert!(
        compiled.status.success(),
        "{}",
        String::from_utf8_lossy(&compiled.stderr)
    );
    let dump = Command::new("arm-none-eabi-objdump")
        .arg("-d")
        .arg(&obj)
        .output()
        .expect("objdump comes with the compiler");
    let text = String::from_utf8_lossy(&dump.stdout);
    Some(
        text.lines()
            .skip_while(|l| !l.ends_with(&format!("<{function}>:")))
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .filter(|l| l.contains(":\t"))
            .map(str::to_string)
            .collect(),
    )
}

/// A wrapper that makes `wheeled_biped_inverse_dynamics_f32` an out-of-line function.
pub const INVERSE_DYNAMICS: &str = "#include \"wheeled_biped.h\"\n\
    void inverse_dynamics(const wheeled_biped_coeffs_f32_t *k, const float q[3], const float qd[3],\n\
        const float qdd[3], const float r[1], const float rd[1], const float a[3], float tau[3]) {\n\
        wheeled_biped_inverse_dynamics_f32(k, q, qd, qdd, r, rd, a, tau);\n}\n";
