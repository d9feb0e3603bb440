//! `inverse_dynamics_f32` of the biped on a Cortex-M4F: compiled with
//! `arm-none-eabi-gcc -O2 -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16`, its
//! machine code has at most 120 instructions besides the `sinf`/`cosf` calls
//! (counted from `arm-none-eabi-objdump`). Skipped with a note when the cross
//! compiler is missing, except in CI, which installs it (`.ci/run`).

#[path = "support/biped.rs"]
mod biped;
#[path = "support/cortex_m4.rs"]
mod cortex_m4;

use std::path::Path;

const LIMIT: usize = 120;

#[test]
fn inverse_dynamics_f32_fits_the_instruction_budget() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cortex_m4");
    let include = biped::header_dir(&dir.join("include"));
    let Some(body) = cortex_m4::instructions(
        &dir,
        &include,
        cortex_m4::INVERSE_DYNAMICS,
        "inverse_dynamics",
    ) else {
        return;
    };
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
