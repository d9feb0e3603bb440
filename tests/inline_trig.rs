//! The inline branch-free sine/cosine (`trig = "inline"`) against the C library:
//! densely over ±4π and at random points up to ±1e4, in `f64` and `f32`; and the
//! biped's functions emitted with it against those emitted with library calls.

lagrangen_macros::model!("tests/fixtures/wheeled_biped.toml", trig = "inline");

/// The same fixture with library sine and cosine.
mod libm {
    lagrangen_macros::model!("tests/fixtures/wheeled_biped.toml");
}

#[path = "support/cortex_m4.rs"]
mod cortex_m4;
#[path = "support/newton_euler.rs"]
mod newton_euler;

use newton_euler::SplitMix64;
use wheeled_biped::InlineTrig;

/// Largest absolute errors measured against the C library (docs/firmware.md, "Inline sine
/// and cosine"), with a margin of about 2: `f64` 1.1e-16 over ±4π and 2.2e-16 at
/// random points up to ±1e4 (the three-part π/2 keeps the reduction exact);
/// `f32` 9.0e-8 and 9.2e-8 against the exact sine of the `f32` argument.
const F64_NEAR: f64 = 2.5e-16;
const F64_FAR: f64 = 4.5e-16;
const F32_NEAR: f64 = 2e-7;
const F32_FAR: f64 = 2e-7;

fn worst(points: impl Iterator<Item = f64>, f: impl Fn(f64) -> (f64, f64)) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0);
    for x in points {
        let (s, c) = f(x);
        let err = (s - x.sin()).abs().max((c - x.cos()).abs());
        if err > worst.0 {
            worst = (err, x);
        }
    }
    worst
}

fn dense() -> impl Iterator<Item = f64> {
    let n = 400_000;
    (0..=n).map(move |i| {
        -4.0 * std::f64::consts::PI + 8.0 * std::f64::consts::PI * i as f64 / n as f64
    })
}

fn random(seed: u64) -> impl Iterator<Item = f64> {
    let mut rng = SplitMix64::new(seed);
    (0..400_000).map(move |_| rng.uniform(-1e4, 1e4))
}

#[test]
fn f64_matches_libm() {
    let near = worst(dense(), |x| x.sin_cos_inline());
    let far = worst(random(1), |x| x.sin_cos_inline());
    println!(
        "f64 inline sin/cos: worst |error| {:.2e} at {} over ±4π, {:.2e} at {} up to ±1e4",
        near.0, near.1, far.0, far.1
    );
    assert!(near.0 <= F64_NEAR, "{near:?}");
    assert!(far.0 <= F64_FAR, "{far:?}");
}

#[test]
fn f32_matches_libm() {
    // Against the exact (f64) sine of the f32 argument.
    let f = |x: f64| {
        let (s, c) = (x as f32).sin_cos_inline();
        (f64::from(s), f64::from(c))
    };
    let near = worst(dense().map(|x| f64::from(x as f32)), f);
    let far = worst(random(2).map(|x| f64::from(x as f32)), f);
    println!(
        "f32 inline sin/cos: worst |error| {:.2e} at {} over ±4π, {:.2e} at {} up to ±1e4",
        near.0, near.1, far.0, far.1
    );
    assert!(near.0 <= F32_NEAR, "{near:?}");
    assert!(far.0 <= F32_FAR, "{far:?}");
}

#[test]
fn exact_at_quadrant_points() {
    for k in -8i32..=8 {
        let x = f64::from(k) * std::f64::consts::FRAC_PI_2;
        let (s, c) = x.sin_cos_inline();
        assert!(
            (s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15,
            "{k}: {s} {c}"
        );
    }
}

#[test]
fn inverse_dynamics_with_inline_trig_matches_the_library_version() {
    use libm::wheeled_biped as libm;
    use nalgebra::{SVector, Vector3};
    let (k, ki) = (
        libm::coeffs(&libm::PARAMS),
        wheeled_biped::coeffs(&wheeled_biped::PARAMS),
    );
    assert_eq!(k.k, ki.k);
    let mut rng = SplitMix64::new(3);
    for _ in 0..1000 {
        let mut v =
            |s: f64| Vector3::new(rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-s, s));
        let (q, qd, qdd, a) = (v(3.2), v(6.0), v(20.0), v(15.0));
        let (r, rd) = (
            SVector::<f64, 1>::new(rng.uniform(-3.2, 3.2)),
            SVector::<f64, 1>::new(rng.uniform(-6.0, 6.0)),
        );
        let (t, ti) = (
            libm::inverse_dynamics(&k, &q, &qd, &qdd, &r, &rd, &a),
            wheeled_biped::inverse_dynamics(&ki, &q, &qd, &qdd, &r, &rd, &a),
        );
        for i in 0..3 {
            assert!(
                (t[i] - ti[i]).abs() <= 1e-13 * t[i].abs().max(1.0),
                "{} vs {}",
                t[i],
                ti[i]
            );
        }
    }
}

/// The C helper in the header emitted with `--trig inline`: compiled strictly, run
/// over the same points, same bounds; and for the Cortex-M4F, `inverse_dynamics_f32`
/// has no call and no branch at all.
#[test]
fn c_inline_trig_matches_libm_and_has_no_call_or_branch() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("inline_trig");
    std::fs::create_dir_all(&dir).unwrap();
    let bytes = std::fs::read(root.join("tests/fixtures/wheeled_biped.toml")).unwrap();
    let options = lagrangen::EmitOptions {
        trig: Some(lagrangen::TrigMode::Inline),
        ..lagrangen::EmitOptions::default()
    };
    let g = lagrangen::generate_with("tests/fixtures/wheeled_biped.toml", &bytes, options).unwrap();
    let header = g.c_header();
    let mut code = String::new();
    let mut rest = header.as_str();
    while let Some(start) = rest.find("/*") {
        code.push_str(&rest[..start]);
        rest = &rest[start + 2 + rest[start + 2..].find("*/").unwrap() + 2..];
    }
    code.push_str(rest);
    let words: Vec<&str> = code
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .collect();
    for call in ["sin", "cos", "sinf", "cosf", "math"] {
        assert!(!words.contains(&call), "the inline header uses `{call}`");
    }
    std::fs::write(dir.join("wheeled_biped.h"), &header).unwrap();
    let harness = r#"
#include <math.h>
#include <stdio.h>
#include "wheeled_biped.h"
int main(void) {
    double w64 = 0.0, w32 = 0.0;
    for (long i = 0; i <= 400000; i++) {
        double x = -4.0 * M_PI + 8.0 * M_PI * (double)i / 400000.0;
        double s, c; float sf, cf; float xf = (float)x;
        wheeled_biped_sincos(x, &s, &c);
        wheeled_biped_sincos_f32(xf, &sf, &cf);
        w64 = fmax(w64, fmax(fabs(s - sin(x)), fabs(c - cos(x))));
        w32 = fmax(w32, fmax(fabs((double)sf - sin((double)xf)), fabs((double)cf - cos((double)xf))));
    }
    printf("%.17g %.17g\n", w64, w32);
    return 0;
}
"#;
    std::fs::write(dir.join("harness.c"), harness).unwrap();
    let exe = dir.join("harness");
    let out = std::process::Command::new("cc")
        .args([
            "-std=c99",
            "-D_DEFAULT_SOURCE",
            "-O2",
            "-ffp-contract=off",
            "-Wall",
            "-Wextra",
            "-Wconversion",
            "-Werror",
        ])
        .arg("-I")
        .arg(&dir)
        .arg(dir.join("harness.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    let w: Vec<f64> = text
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    println!(
        "C inline sin/cos over ±4π: f64 {:.2e}, f32 {:.2e}",
        w[0], w[1]
    );
    assert!(w[0] <= F64_NEAR && w[1] <= F32_NEAR, "{text}");

    // Cortex-M4F: no call and no branch in inverse_dynamics_f32.
    let Some(body) =
        cortex_m4::instructions(&dir, &dir, cortex_m4::INVERSE_DYNAMICS, "inverse_dynamics")
    else {
        return;
    };
    let mnemonic = |l: &&String| l.split('\t').nth(2).unwrap_or("").trim().to_string();
    let branches: Vec<&String> = body
        .iter()
        .filter(|l| {
            let m = mnemonic(l);
            (m.starts_with('b')
                && !m.starts_with("bic")
                && !m.starts_with("bfi")
                && !m.starts_with("bfc"))
                || m.starts_with("cb")
                || m.starts_with("tb")
        })
        .collect();
    println!(
        "inverse_dynamics_f32 with inline trig on a Cortex-M4F: {} instructions",
        body.len()
    );
    // The return (`bx lr`) is the only branch.
    assert!(
        branches.iter().all(|l| mnemonic(l).starts_with("bx")),
        "branches or calls: {branches:#?}"
    );
}
