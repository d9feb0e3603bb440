//! `inverse_dynamics_f32` of the biped on a Cortex-M4F: compiled with
//! `arm-none-eabi-gcc -O2 -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16`, its
//! machine code has at most 120 instructions besides the `sinf`/`cosf` calls
//! (counted from `arm-none-eabi-objdump`). Skipped with a note when the cross
//! compiler is missing, except in CI, which installs it (`.ci/run`).

use std::path::Path;
use std::process::Command;

const LIMIT: usize = 120;

#[test]
fn inverse_dynamics_f32_fits_the_instruction_budget() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cortex_m4");
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("inverse_dynamics.c");
    std::fs::write(
        &src,
        "#include \"wheeled_biped.h\"\n\
         void inverse_dynamics(const wheeled_biped_coeffs_f32_t *k, const float q[3], const float qd[3],\n\
             const float qdd[3], const float r[1], const float rd[1], const float a[3], float tau[3]) {\n\
             wheeled_biped_inverse_dynamics_f32(k, q, qd, qdd, r, rd, a, tau);\n}\n",
    )
    .unwrap();
    let obj = dir.join("inverse_dynamics.o");
    let compiled = Command::new("arm-none-eabi-gcc")
        .args([
            "-std=c99",
            "-O2",
            "-mcpu=cortex-m4",
            "-mthumb",
            "-mfloat-abi=hard",
            "-mfpu=fpv4-sp-d16",
            "-c",
        ])
        .arg("-I")
        .arg(root.join("generated/include"))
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
            return;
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
    let body: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.ends_with("<inverse_dynamics>:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.contains(":\t"))
        .collect();
    let calls = body
        .iter()
        .filter(|l| l.contains("<sinf>") || l.contains("<cosf>"))
        .count();
    let instructions = body.len() - calls;
    println!(
        "inverse_dynamics_f32 on a Cortex-M4F: {instructions} instructions besides {calls} sinf/cosf calls"
    );
    assert_eq!(calls, 6, "three sine/cosine pairs:\n{}", body.join("\n"));
    assert!(
        instructions <= LIMIT,
        "{instructions} instructions (limit {LIMIT}):\n{}",
        body.join("\n")
    );
}
