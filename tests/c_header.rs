//! The C header of the biped, emitted from the frozen fixture
//! `tests/fixtures/wheeled_biped.toml` (what `generated/include/wheeled_biped.h` is for
//! the model in `model/`), compiled and run:
//!
//! - it compiles warning-free as C99 and as C++17 with every function called;
//! - its `_f32` set compiles warning-free for a Cortex-M4F and calls no double-precision code;
//! - a C harness built from it agrees bit for bit with the generated Rust module
//!   (expanded by the proc-macro from the same fixture), in `f64` and `f32`, at 100 seeded random states, and with the
//!   Newton–Euler oracle (`tests/support/newton_euler.rs`);
//! - the documents' C examples compile, run and print what they should: the README's
//!   model file and C call against the independent oracle, docs/firmware.md's first call
//!   and points example and docs/control.md's control step (on the committed wheel-legged
//!   header and gain table) against the Rust modules.
//!
//! The C sources are in `tests/c/`; every build artifact goes to a directory under
//! `CARGO_TARGET_TMPDIR`.

#[path = "support/closure_oracle.rs"]
mod closure_oracle;
#[path = "support/cortex_m4.rs"]
mod cortex_m4;
#[path = "support/markdown.rs"]
mod markdown;
#[path = "support/newton_euler.rs"]
mod newton_euler;

// The closure oracle brings the open-tree oracle with it.
use closure_oracle::oracle as model_oracle;

lagrangen_macros::model!("tests/fixtures/wheeled_biped.toml");

#[path = "support/biped.rs"]
mod fixture;

use nalgebra::{RealField, SMatrix, SVector};
use newton_euler::{BaseMotion, Link, SplitMix64};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use wheeled_biped as biped;

/// The warning flags every C and C++ compile of the header uses.
const STRICT: &[&str] = &[
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wconversion",
    "-Wdouble-promotion",
    "-Werror",
];

/// Random states compared in the harness test (one harness process for all of them).
const STATES: usize = 100;

/// Gravity for the Newton–Euler oracle; the model's input a2 is ÿ0 + g.
const GRAVITY: f64 = 9.81;

/// Agreement of the C `f64` functions with the Newton–Euler oracle, relative with an absolute
/// floor of 1 (as in `tests/newton_euler.rs`).
const ORACLE_TOL_F64: f64 = 1e-12;

/// Agreement of the C `f32` functions with the Newton–Euler oracle evaluated at the same
/// (f32-rounded) inputs, relative with an absolute floor of 1. Measured: the worst error over
/// these 100 states is 3.8e-6 (about 32 f32 ε, in a Coriolis entry), and at most 2.4e-5 over
/// 20 other seeds; 5e-5 is 13 times the former and twice the latter, room for another libm's
/// `sinf`/`cosf`, while a wrong term would be off by far more.
const ORACLE_TOL_F32: f64 = 5e-5;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The folder holding the fixture's header, written once per test run.
fn include_dir() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        fixture::header_dir(&Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_header/include"))
    })
    .clone()
}

fn c_source(name: &str) -> PathBuf {
    root().join("tests/c").join(name)
}

/// A fresh scratch directory for one test's build artifacts.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("c_header")
        .join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)
            .unwrap_or_else(|e| panic!("cannot clear {}: {e}", dir.display()));
    }
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

fn exe(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

fn failure(what: &str, cmd: &Command, output: &Output) -> String {
    format!(
        "{what} failed ({}):\n  {cmd:?}\n--- stderr ---\n{}\n--- stdout ---\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr),
        String::from_utf8_lossy(&output.stdout)
    )
}

/// Runs `cmd` to completion; panics with the command line, its stderr and stdout unless it
/// exits 0.
fn run(what: &str, cmd: &mut Command) -> Output {
    let output = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run {cmd:?}: {e}"));
    assert!(output.status.success(), "{}", failure(what, cmd, &output));
    output
}

/// Runs `cmd` with `input` on its stdin (written from a thread, so a child that prints
/// while it reads cannot deadlock against us); panics unless it exits 0.
fn run_with_input(what: &str, cmd: &mut Command, input: String) -> Output {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: cannot run {cmd:?}: {e}"));
    let mut stdin = child.stdin.take().expect("stdin is piped");
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let output = child
        .wait_with_output()
        .unwrap_or_else(|e| panic!("{what}: waiting for {cmd:?}: {e}"));
    let written = writer.join().expect("the stdin writer does not panic");
    assert!(output.status.success(), "{}", failure(what, cmd, &output));
    written.unwrap_or_else(|e| panic!("{what}: writing its stdin: {e}"));
    output
}

/// Whether `program` can be started (it is on PATH).
fn available(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

// ---------------------------------------------------------------------------------------------
// 1. C99 and C++17

#[test]
fn header_compiles_without_warnings_as_c99_and_cpp17() {
    let dir = scratch("strict");
    let calls = c_source("calls.c");
    run(
        "compiling tests/c/calls.c (every function of the header) as C99",
        Command::new("cc")
            .args(["-std=c99", "-O2"])
            .args(STRICT)
            .arg("-I")
            .arg(include_dir())
            .arg("-c")
            .arg(&calls)
            .arg("-o")
            .arg(dir.join("calls_c99.o")),
    );
    run(
        "compiling tests/c/calls.c (every function of the header) as C++17",
        Command::new("c++")
            .args(["-std=c++17", "-O2"])
            .args(STRICT)
            .arg("-I")
            .arg(include_dir())
            .args(["-x", "c++"])
            .arg("-c")
            .arg(&calls)
            .arg("-o")
            .arg(dir.join("calls_cpp17.o")),
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Cortex-M4F

/// The wrappers `tests/c/cortex_m4.c` defines, one per `_f32` function.
const M4_WRAPPERS: &[&str] = &[
    "biped_default_params",
    "biped_coeffs",
    "biped_mass_matrix",
    "biped_coriolis",
    "biped_gravity",
    "biped_dynamics",
    "biped_inverse_dynamics",
    "biped_actuation",
    "biped_forward_dynamics",
    "biped_linearize",
];

/// Whether an undefined symbol of the ARM object is double-precision code: the `double` libm
/// functions, or libgcc's software double arithmetic and conversions (`__aeabi_dadd`,
/// `__aeabi_f2d`, `__muldf3`, `__extendsfdf2`, …), which the single-precision FPU would need.
fn is_double_precision(symbol: &str) -> bool {
    matches!(symbol, "sin" | "cos" | "sincos" | "tan" | "sqrt")
        || symbol.starts_with("__aeabi_d")
        || symbol == "__aeabi_f2d"
        || (symbol.starts_with("__") && symbol.contains("df"))
}

#[test]
fn f32_functions_compile_for_cortex_m4f_without_double_precision() {
    let gcc = "arm-none-eabi-gcc";
    if !available(gcc) {
        assert!(
            std::env::var_os("CI").is_none(),
            "{gcc} is not on PATH and CI is set: the Cortex-M4F check of the C header must run \
             in CI (.ci/run installs it with `apt-get install gcc-arm-none-eabi`)"
        );
        eprintln!(
            "note: skipped the Cortex-M4F check of the C header: {gcc} is not on PATH \
             (install it, e.g. `apt-get install gcc-arm-none-eabi`; CI installs it in .ci/run)"
        );
        return;
    }
    let dir = scratch("cortex_m4");
    let object = dir.join("cortex_m4.o");
    run(
        "compiling tests/c/cortex_m4.c (the _f32 functions) for a Cortex-M4F",
        Command::new(gcc)
            .args(cortex_m4::FLAGS)
            .args(STRICT)
            .arg("-I")
            .arg(include_dir())
            .arg("-c")
            .arg(c_source("cortex_m4.c"))
            .arg("-o")
            .arg(&object),
    );

    // The warnings catch implicit float → double promotions, but not e.g. `(float)sin(x)`;
    // the object's symbols show what it really calls.
    let nm = "arm-none-eabi-nm";
    let defined = run(
        "listing the ARM object's symbols",
        Command::new(nm).args(["-g", "--defined-only"]).arg(&object),
    );
    let defined = String::from_utf8_lossy(&defined.stdout);
    let defined: Vec<&str> = defined
        .lines()
        .filter_map(|l| l.split_whitespace().last())
        .collect();
    for wrapper in M4_WRAPPERS {
        assert!(
            defined.contains(wrapper),
            "the ARM object does not define `{wrapper}`; it defines {defined:?}"
        );
    }
    let undefined = run(
        "listing the ARM object's undefined symbols",
        Command::new(nm).arg("-u").arg(&object),
    );
    let undefined = String::from_utf8_lossy(&undefined.stdout);
    let undefined: Vec<&str> = undefined
        .lines()
        .filter_map(|l| l.split_whitespace().last())
        .collect();
    let double: Vec<&&str> = undefined
        .iter()
        .filter(|s| is_double_precision(s))
        .collect();
    assert!(
        double.is_empty(),
        "the _f32 functions call double-precision code on the Cortex-M4F: {double:?} \
         (all undefined symbols: {undefined:?})"
    );
    assert!(
        undefined.contains(&"sinf") && undefined.contains(&"cosf"),
        "the _f32 functions should call sinf and cosf; the object needs {undefined:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// 3. The C functions against the Rust module and the Newton–Euler oracle

/// One parameter set and state, in the harness's input order.
#[derive(Clone, Copy, Debug)]
struct Sample {
    /// (m1, m2, m3, I1, I2, I3, l1, l2, l3, x1c, x2c)
    p: [f64; 11],
    q: [f64; 3],
    qd: [f64; 3],
    qdd: [f64; 3],
    /// th0
    r: [f64; 1],
    /// th0_dot
    rd: [f64; 1],
    /// (a1, a2, th0_ddot) = (ẍ0, ÿ0 + g, θ̈0)
    a: [f64; 3],
}

impl Sample {
    fn random(rng: &mut SplitMix64) -> Sample {
        let mut u =
            |lo, hi, n: usize| -> Vec<f64> { (0..n).map(|_| rng.uniform(lo, hi)).collect() };
        let masses = u(0.1, 5.0, 3);
        let inertias = u(0.001, 0.5, 3);
        let lengths = u(0.05, 1.0, 3);
        let coms = u(0.01, 1.0, 2);
        let q = u(-3.2, 3.2, 3);
        let qd = u(-6.0, 6.0, 3);
        let qdd = u(-20.0, 20.0, 3);
        let r = u(-3.2, 3.2, 1);
        let rd = u(-6.0, 6.0, 1);
        let a = u(-15.0, 15.0, 3);
        let mut p = [0.0; 11];
        p[..3].copy_from_slice(&masses);
        p[3..6].copy_from_slice(&inertias);
        p[6..9].copy_from_slice(&lengths);
        p[9..].copy_from_slice(&coms);
        let v3 = |v: &[f64]| [v[0], v[1], v[2]];
        Sample {
            p,
            q: v3(&q),
            qd: v3(&qd),
            qdd: v3(&qdd),
            r: [r[0]],
            rd: [rd[0]],
            a: v3(&a),
        }
    }

    /// The 25 numbers of the harness's input record.
    fn numbers(&self) -> impl Iterator<Item = f64> + '_ {
        self.p
            .iter()
            .chain(&self.q)
            .chain(&self.qd)
            .chain(&self.qdd)
            .chain(&self.r)
            .chain(&self.rd)
            .chain(&self.a)
            .copied()
    }

    /// Every number rounded to `f32` (as the harness's `(float)` does), back in `f64`.
    fn rounded_to_f32(&self) -> Sample {
        let r = |v: &mut [f64]| v.iter_mut().for_each(|x| *x = f64::from(*x as f32));
        let mut s = *self;
        r(&mut s.p);
        r(&mut s.q);
        r(&mut s.qd);
        r(&mut s.qdd);
        r(&mut s.r);
        r(&mut s.rd);
        r(&mut s.a);
        s
    }

    fn params(&self) -> biped::Params<f64> {
        let p = &self.p;
        biped::Params {
            m1: p[0],
            m2: p[1],
            m3: p[2],
            I1: p[3],
            I2: p[4],
            I3: p[5],
            l1: p[6],
            l2: p[7],
            l3: p[8],
            x1c: p[9],
            x2c: p[10],
        }
    }

    /// The chain for the oracle: link 3's centre of mass is at l3 from joint 3 (its length
    /// does not enter).
    fn links(&self) -> [Link; 3] {
        let p = &self.p;
        let link = |mass, inertia, length, com| Link {
            mass,
            inertia,
            length,
            com,
        };
        [
            link(p[0], p[3], p[6], p[9]),
            link(p[1], p[4], p[7], p[10]),
            link(p[2], p[5], p[8], p[8]),
        ]
    }
}

/// The labels of a harness record's output lines, in order; the `f32` run appends `_f32`.
const LABELS: [&str; 8] = ["k", "M", "C", "G", "dyn_M", "dyn_C", "dyn_G", "tau"];

fn params_values<T: Into<f64> + Copy>(p: &biped::Params<T>) -> Vec<f64> {
    [
        p.m1, p.m2, p.m3, p.I1, p.I2, p.I3, p.l1, p.l2, p.l3, p.x1c, p.x2c,
    ]
    .iter()
    .map(|&x| x.into())
    .collect()
}

fn row_major<T: RealField + Copy + Into<f64>, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
) -> Vec<f64> {
    (0..R)
        .flat_map(|i| (0..C).map(move |j| m[(i, j)].into()))
        .collect()
}

fn entries<T: RealField + Copy + Into<f64>, const N: usize>(v: &SVector<T, N>) -> Vec<f64> {
    v.iter().map(|&x| x.into()).collect()
}

/// The Rust module's outputs for `s` in precision `T`, in the order of [`LABELS`].
fn rust_outputs<T: RealField + Copy + Into<f64>>(s: &Sample) -> Vec<Vec<f64>> {
    let c = |x: f64| nalgebra::convert::<f64, T>(x);
    let v3 = |v: [f64; 3]| SVector::<T, 3>::new(c(v[0]), c(v[1]), c(v[2]));
    let (q, qd, qdd, a) = (v3(s.q), v3(s.qd), v3(s.qdd), v3(s.a));
    let r = SVector::<T, 1>::new(c(s.r[0]));
    let rd = SVector::<T, 1>::new(c(s.rd[0]));
    let k = biped::coeffs(&biped::Params::<T>::from_f64(&s.params()));
    let (dm, dc, dg) = biped::dynamics(&k, &q, &qd, &r, &rd);
    vec![
        k.k.iter().map(|&x| x.into()).collect(),
        row_major(&biped::mass_matrix(&k, &q, &r)),
        entries(&biped::coriolis(&k, &q, &qd, &r, &rd)),
        row_major(&biped::gravity(&k, &q, &r)),
        row_major(&dm),
        entries(&dc),
        row_major(&dg),
        entries(&biped::inverse_dynamics(&k, &q, &qd, &qdd, &r, &rd, &a)),
    ]
}

/// The harness's output: its default parameters, then per state the `f64` and `f32` outputs
/// in the order of [`LABELS`].
struct HarnessOutput {
    default_f64: Vec<f64>,
    default_f32: Vec<f64>,
    f64: Vec<Vec<Vec<f64>>>,
    f32: Vec<Vec<Vec<f64>>>,
}

fn parse_harness_output(stdout: &str, states: usize) -> HarnessOutput {
    let mut lines = stdout.lines().enumerate();
    let mut line = |expected: &str, n: usize| -> Vec<f64> {
        let (i, text) = lines.next().unwrap_or_else(|| {
            panic!("the harness's output ends before line `{expected}`:\n{stdout}")
        });
        let mut words = text.split_whitespace();
        let label = words.next().unwrap_or("");
        assert_eq!(
            label,
            expected,
            "harness output line {}: expected label `{expected}`: {text}",
            i + 1
        );
        let values: Vec<f64> = words
            .map(|w| {
                w.parse()
                    .unwrap_or_else(|e| panic!("harness output line {}: `{w}`: {e}", i + 1))
            })
            .collect();
        assert_eq!(
            values.len(),
            n,
            "harness output line {}: expected {n} values: {text}",
            i + 1
        );
        values
    };
    let sizes = [biped::NK, 9, 3, 9, 9, 3, 9, 3];
    let default_f64 = line("default", 11);
    let default_f32 = line("default_f32", 11);
    let (mut f64s, mut f32s) = (Vec::new(), Vec::new());
    for _ in 0..states {
        f64s.push(LABELS.iter().zip(sizes).map(|(l, n)| line(l, n)).collect());
        f32s.push(
            LABELS
                .iter()
                .zip(sizes)
                .map(|(l, n)| line(&format!("{l}_f32"), n))
                .collect(),
        );
    }
    assert!(
        lines.next().is_none(),
        "the harness printed more lines than expected"
    );
    HarnessOutput {
        default_f64,
        default_f32,
        f64: f64s,
        f32: f32s,
    }
}

/// Bitwise differences between C and Rust values, described for a failure message; `eps` is
/// the machine epsilon of the precision compared.
fn bitwise_differences(what: &str, c: &[f64], rust: &[f64], eps: f64, out: &mut Vec<String>) {
    for (i, (&x, &y)) in c.iter().zip(rust).enumerate() {
        if x.to_bits() != y.to_bits() {
            let scale = x.abs().max(y.abs()).max(1.0);
            out.push(format!(
                "{what}[{i}]: C {x:e}, Rust {y:e}, difference {:.2} ε·max(1,|a|,|b|)",
                (x - y).abs() / (eps * scale)
            ));
        }
    }
}

/// The Newton–Euler torques of `s`'s chain with the given velocities, accelerations and inputs.
fn newton_euler(s: &Sample, qd: [f64; 3], th0_dot: f64, qdd: [f64; 3], a: [f64; 3]) -> Vec<f64> {
    let base = BaseMotion {
        th0: s.r[0],
        th0_dot,
        th0_ddot: a[2],
        ax: a[0],
        ay: a[1] - GRAVITY,
        g: GRAVITY,
    };
    newton_euler::inverse_dynamics(&s.links(), &base, &s.q, &qd, &qdd)
}

/// The oracle's M, C, G (row-major) and tau for `s`, in the order of `LABELS[1..]`.
fn oracle(s: &Sample) -> [Vec<f64>; 4] {
    let zero = [0.0; 3];
    let (mut m, mut g) = (vec![0.0; 9], vec![0.0; 9]);
    for j in 0..3 {
        let mut e = zero;
        e[j] = 1.0;
        // Column j of M: unit joint acceleration, at rest, no field. Of G: unit input j.
        let m_col = newton_euler(s, zero, 0.0, e, zero);
        let g_col = newton_euler(s, zero, 0.0, zero, e);
        for i in 0..3 {
            m[3 * i + j] = m_col[i];
            g[3 * i + j] = g_col[i];
        }
    }
    let c = newton_euler(s, s.qd, s.rd[0], zero, zero);
    let tau = newton_euler(s, s.qd, s.rd[0], s.qdd, s.a);
    [m, c, g, tau]
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1.0)
}

/// The C outputs of one state against the oracle: the worst relative error and where.
fn worst_against_oracle(outputs: &[Vec<f64>], oracle: &[Vec<f64>; 4]) -> (f64, String) {
    // (label index in LABELS, oracle index): M, C, G, dyn_M, dyn_C, dyn_G, tau.
    let pairs = [(1, 0), (2, 1), (3, 2), (4, 0), (5, 1), (6, 2), (7, 3)];
    let mut worst = (0.0, String::new());
    for (l, o) in pairs {
        for (i, (&c, &e)) in outputs[l].iter().zip(&oracle[o]).enumerate() {
            let err = relative_error(c, e);
            if err > worst.0 || err.is_nan() {
                worst = (
                    err,
                    format!("{}[{i}]: C {c:e}, Newton–Euler {e:e}", LABELS[l]),
                );
            }
        }
    }
    worst
}

#[test]
fn c_functions_match_the_rust_module_and_newton_euler() {
    let dir = scratch("harness");
    let harness = exe(&dir, "harness");
    // -ffp-contract=off: no a*b+c fused into fma, so C runs the operation sequence of the
    // Rust module exactly and, with the same libm sin/cos, gives the same bits.
    run(
        "compiling tests/c/harness.c",
        Command::new("cc")
            .args(["-std=c99", "-O2", "-ffp-contract=off"])
            .args(STRICT)
            .arg("-I")
            .arg(include_dir())
            .arg(c_source("harness.c"))
            .arg("-o")
            .arg(&harness)
            .arg("-lm"),
    );

    let mut rng = SplitMix64::new(0xc0de_b1ed);
    let samples: Vec<Sample> = (0..STATES).map(|_| Sample::random(&mut rng)).collect();
    // `{:e}` prints the shortest decimal that reads back as the same f64, so C's scanf sees
    // exactly the numbers the Rust side uses.
    let mut input = format!("{STATES}\n");
    for s in &samples {
        let record: Vec<String> = s.numbers().map(|x| format!("{x:e}")).collect();
        input.push_str(&record.join(" "));
        input.push('\n');
    }
    let output = run_with_input("running the C harness", &mut Command::new(&harness), input);
    let stdout = String::from_utf8(output.stdout).expect("the harness prints ASCII");
    let c = parse_harness_output(&stdout, STATES);

    // The default parameters: the model file's values, in f64 and rounded to f32.
    let mut differences = Vec::new();
    bitwise_differences(
        "default",
        &c.default_f64,
        &params_values(&biped::PARAMS),
        f64::EPSILON,
        &mut differences,
    );
    bitwise_differences(
        "default_f32",
        &c.default_f32,
        &params_values(&biped::Params::<f32>::from_f64(&biped::PARAMS)),
        f64::from(f32::EPSILON),
        &mut differences,
    );

    // Against the Rust module: the same operation sequence, so exactly the same bits.
    for (n, s) in samples.iter().enumerate() {
        let rust64 = rust_outputs::<f64>(s);
        let rust32 = rust_outputs::<f32>(s);
        for (l, label) in LABELS.iter().enumerate() {
            bitwise_differences(
                &format!("state {n}: {label}"),
                &c.f64[n][l],
                &rust64[l],
                f64::EPSILON,
                &mut differences,
            );
            bitwise_differences(
                &format!("state {n}: {label}_f32"),
                &c.f32[n][l],
                &rust32[l],
                f64::from(f32::EPSILON),
                &mut differences,
            );
        }
    }
    assert!(
        differences.is_empty(),
        "{} C outputs differ from the Rust module's (expected bit-identical: same operations, \
         no fma contraction, same libm); the first ones:\n  {}",
        differences.len(),
        differences[..differences.len().min(20)].join("\n  ")
    );

    // Against the Newton–Euler oracle. The f32 run is compared with the oracle at its own
    // f32-rounded inputs, so the bound measures the f32 arithmetic, not the input rounding.
    let (mut worst64, mut worst32) = ((0.0, String::new()), (0.0, String::new()));
    for (n, s) in samples.iter().enumerate() {
        let (e, at) = worst_against_oracle(&c.f64[n], &oracle(s));
        if e > worst64.0 || e.is_nan() {
            worst64 = (e, format!("state {n}: {at}"));
        }
        let (e, at) = worst_against_oracle(&c.f32[n], &oracle(&s.rounded_to_f32()));
        if e > worst32.0 || e.is_nan() {
            worst32 = (e, format!("state {n}: {at}"));
        }
    }
    eprintln!(
        "C against Newton–Euler, worst relative error over {STATES} states: \
         f64 {:.2e} ({}), f32 {:.2e} ({})",
        worst64.0, worst64.1, worst32.0, worst32.1
    );
    assert!(
        worst64.0 <= ORACLE_TOL_F64,
        "the C f64 functions differ from Newton–Euler by {:e} relative (bound {ORACLE_TOL_F64:e}) \
         at {}",
        worst64.0,
        worst64.1
    );
    assert!(
        worst32.0 <= ORACLE_TOL_F32,
        "the C f32 functions differ from Newton–Euler by {:e} relative (bound {ORACLE_TOL_F32:e}) \
         at {}",
        worst32.0,
        worst32.1
    );
}

// ---------------------------------------------------------------------------------------------
// 4. The documents' C examples: the README's model file and its call, docs/firmware.md's and
//    docs/control.md's examples

/// The README's model file, derived by `lagrangen::generate`, its header written to a scratch
/// folder, and the README's C call compiled against it warning-free and run: the `q̈` it prints
/// is the independent oracle's forward dynamics of the same model file at the call's inputs.
#[test]
fn readme_model_file_and_c_call_compile_run_and_agree_with_the_oracle() {
    let heading = "a model file and the c it gives";
    let model = markdown::example("README.md", heading, "toml");
    let example = markdown::example("README.md", heading, "c");
    let generated = lagrangen::generate("README.md", model.as_bytes())
        .unwrap_or_else(|e| panic!("the README's model file does not derive:\n{e}\n{model}"));
    let name = model
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("name")?.as_str().map(str::to_string))
        .expect("the README's model file has a name");
    let dir = scratch("readme_model");
    std::fs::write(dir.join(format!("{name}.h")), generated.c_header()).unwrap();
    let source = dir.join("step.c");
    std::fs::write(&source, &example).unwrap();
    let program = exe(&dir, "step");
    run(
        &format!("compiling the README's C call\n--- example ---\n{example}---"),
        Command::new("cc")
            .args(["-std=c99"])
            .args(STRICT)
            .arg("-I")
            .arg(&dir)
            .arg(&source)
            .arg("-o")
            .arg(&program)
            .arg("-lm"),
    );
    let output = run("running the README's C call", &mut Command::new(&program));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let qdd: Vec<f64> = stdout
        .trim()
        .strip_prefix("qdd = ")
        .unwrap_or_else(|| panic!("the README's C call printed `{stdout}`"))
        .split_whitespace()
        .map(|x| x.parse().unwrap_or_else(|_| panic!("not a number: `{x}`")))
        .collect();
    // The call's inputs, from its text.
    let oracle = model_oracle::Oracle::new(&model);
    let state = model_oracle::State {
        params: oracle.values(),
        q: vec![0.3, -0.2],
        qd: vec![0.0, 0.5],
        qdd: vec![0.0, 0.0],
        r: vec![],
        rd: vec![],
        a: vec![0.0, 9.81],
    };
    let want = oracle.forward_dynamics(&state, &[1.5]);
    assert_eq!(qdd.len(), want.len(), "{stdout}");
    for (got, w) in qdd.iter().zip(&want) {
        assert!(
            (got - w).abs() <= 1e-5 * w.abs().max(1e-3),
            "the README's C call printed q̈ = {qdd:?}, the oracle gives {want:?} (the inputs \
             here are the README's)\n--- example ---\n{example}---"
        );
    }
}

/// The README's parallel-leg control tick, compiled warning-free against the committed
/// `five_bar_leg.h` and run in `float`: the closure, the leg and the motor torques it
/// prints are the closure oracle's (Newton on the open tree, not the closed form) for
/// `model/five_bar_leg.toml` at the tick's encoder angles.
#[test]
fn readme_parallel_leg_tick_compiles_runs_and_agrees_with_the_closure_oracle() {
    let example = markdown::example("README.md", "parallel legs", "c");
    let dir = scratch("readme_parallel_leg");
    let source = dir.join("tick.c");
    std::fs::write(&source, &example).unwrap();
    let program = exe(&dir, "tick");
    run(
        &format!("compiling the README's parallel-leg tick\n--- example ---\n{example}---"),
        Command::new("cc")
            .args(["-std=c99"])
            .args(STRICT)
            .arg("-I")
            .arg(root().join("generated/include"))
            .arg(&source)
            .arg("-o")
            .arg(&program)
            .arg("-lm"),
    );
    let output = run(
        "running the README's parallel-leg tick",
        &mut Command::new(&program),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    let numbers = |prefix: &str| -> Vec<f64> {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in:\n{stdout}"))
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let (qdep, leg, u) = (numbers("qdep = "), numbers("leg = "), numbers("u = "));
    let text = std::fs::read_to_string(root().join("model/five_bar_leg.toml")).unwrap();
    let o = closure_oracle::ClosureOracle::new(&text);
    // The tick's inputs, from its text.
    let (q, a) = ([1.85, -1.75], [0.0, 9.81]);
    let s = closure_oracle::State {
        params: o.values(),
        q: q.to_vec(),
        qd: vec![0.0; 2],
        qdd: vec![0.0; 2],
        r: vec![],
        rd: vec![],
        a: a.to_vec(),
    };
    let want_dep: Vec<f64> = o.closure(&s.params, &q, &[]);
    let [[l, phi]] = <[[f64; 2]; 1]>::try_from(o.legs(&s.params, &q, &[])).unwrap();
    let j = o.leg_jacobians_exact(&s.params, &q, &[]);
    let (_, _, g) = o.parts(&s);
    let (f, tp) = (200.0 * (0.22 - l), -5.0 * phi);
    let want_u: Vec<f64> = (0..2)
        .map(|i| j[i] * f + j[2 + i] * tp + g[i * 2] * a[0] + g[i * 2 + 1] * a[1])
        .collect();
    let close = |got: &[f64], want: &[f64], what: &str| {
        assert_eq!(got.len(), want.len(), "{what}: {stdout}");
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 1e-4 * w.abs().max(1.0),
                "the README's parallel-leg tick printed {what} = {got:?}, the closure oracle gives {want:?}"
            );
        }
    };
    close(&qdep, &want_dep, "qdep");
    close(&leg, &[l, phi], "leg");
    close(&u, &want_u, "u");
}

/// docs/firmware.md's first call, on the biped fixture's header: it compiles warning-free and
/// prints the Rust module's `tau` at its inputs.
#[test]
fn firmware_guide_first_call_compiles_and_runs() {
    let example = markdown::example("docs/firmware.md", "a first call", "c");
    let dir = scratch("firmware_first_call");
    let source = dir.join("example.c");
    std::fs::write(&source, &example)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", source.display()));
    let program = exe(&dir, "example");
    let what = format!("compiling docs/firmware.md's first call\n--- example ---\n{example}---");
    run(
        &what,
        Command::new("cc")
            .args(["-std=c99", "-Wall", "-Wextra", "-Werror"])
            .arg("-I")
            .arg(include_dir())
            .arg(&source)
            .arg("-o")
            .arg(&program)
            .arg("-lm"),
    );
    let output = run(
        &format!("running docs/firmware.md's first call\n--- example ---\n{example}---"),
        &mut Command::new(&program),
    );
    // What it prints is the Rust module's tau at the example's inputs (`%g`: six digits).
    let stdout = String::from_utf8_lossy(&output.stdout);
    let printed: Vec<f64> = stdout
        .trim()
        .strip_prefix("tau = ")
        .unwrap_or_else(|| panic!("docs/firmware.md's first call printed `{stdout}`"))
        .split_whitespace()
        .map(|x| x.parse().unwrap_or_else(|_| panic!("not a number: `{x}`")))
        .collect();
    let k = biped::coeffs(&biped::PARAMS);
    let want = biped::inverse_dynamics(
        &k,
        &SVector::from([0.1, -0.4, 0.3]),
        &SVector::from([0.5, 0.0, -0.2]),
        &SVector::zeros(),
        &SVector::from([0.05]),
        &SVector::zeros(),
        &SVector::from([0.0, 9.81, 0.0]),
    );
    assert_eq!(printed.len(), 3, "{stdout}");
    for (got, want) in printed.iter().zip(want.iter()) {
        assert!(
            (got - want).abs() <= 1e-5 * want.abs().max(1e-3),
            "docs/firmware.md's first call printed {got}, the Rust module gives {want} (the \
             inputs here are the example's)\n--- example ---\n{example}---"
        );
    }
}

/// docs/control.md's control step: the committed `wheel_legged.h` and `wheel_legged_lqr.h`,
/// one control step in `float`; its `q̈` against the committed Rust module at the `u` it
/// printed.
#[test]
fn control_guide_step_compiles_and_runs() {
    use lagrangen_generated::wheel_legged as wl;
    let example = markdown::example("docs/control.md", "one control step", "c");
    let dir = scratch("control_step");
    let source = dir.join("step.c");
    std::fs::write(&source, &example).unwrap();
    let program = exe(&dir, "step");
    run(
        &format!("compiling docs/control.md's control step\n--- example ---\n{example}---"),
        Command::new("cc")
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Wconversion",
                "-Wdouble-promotion",
                "-Werror",
            ])
            .arg("-I")
            .arg(root().join("generated/include"))
            .arg("-I")
            .arg(root().join("generated/control"))
            .arg(&source)
            .arg("-o")
            .arg(&program)
            .arg("-lm"),
    );
    let output = run(
        "running docs/control.md's control step",
        &mut Command::new(&program),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    let numbers = |prefix: &str| -> Vec<f64> {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in:\n{stdout}"))
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let (u, qdd) = (numbers("u = "), numbers("qdd = "));
    assert_eq!((u.len(), qdd.len()), (3, 4), "{stdout}");
    // The example's state, from its text.
    let want = wl::forward_dynamics(
        &wl::coeffs(&wl::PARAMS),
        &SVector::from([0.01, -0.6265, 1.3455, -0.6690]),
        &SVector::from([0.2, 0.0, 0.1, -0.3]),
        &SVector::from([u[0], u[1], u[2]]),
        &SVector::zeros(),
        &SVector::zeros(),
        &SVector::from([0.0, 9.81]),
    );
    let scale = want.amax().max(1.0);
    for (got, want) in qdd.iter().zip(want.iter()) {
        assert!(
            (got - want).abs() <= 1e-3 * scale,
            "the control step printed q̈ = {qdd:?}, the Rust module gives {want} at its u = {u:?}"
        );
    }
}

/// docs/firmware.md's points example compiles warning-free, and the hip and `Jᵀ F` it
/// prints are what the Rust module's `points` and `point_jacobians` give at its state.
#[test]
fn firmware_guide_points_example_compiles_and_runs() {
    use lagrangen_generated::wheel_legged as wl;
    let example = markdown::example("docs/firmware.md", "points, jacobians", "c");
    let dir = scratch("firmware_points");
    let source = dir.join("leg.c");
    std::fs::write(&source, &example).unwrap();
    let program = exe(&dir, "leg");
    run(
        &format!("compiling docs/firmware.md's points example\n--- example ---\n{example}---"),
        Command::new("cc")
            .args(["-std=c99", "-Wall", "-Wextra", "-Wconversion", "-Werror"])
            .arg("-I")
            .arg(root().join("generated/include"))
            .arg(&source)
            .arg("-o")
            .arg(&program)
            .arg("-lm"),
    );
    let output = run(
        "running docs/firmware.md's points example",
        &mut Command::new(&program),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    let numbers = |prefix: &str| -> Vec<f64> {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in:\n{stdout}"))
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let (hip, tau) = (numbers("hip = "), numbers("tau = J^T F ="));
    // The example's state and force, from its text.
    let k = wl::coeffs(&wl::PARAMS);
    let q = SVector::from([0.0, -0.6265, 1.3455, -0.719]);
    let pos = wl::points(&k, &q, &SVector::zeros());
    let j = wl::point_jacobians(&k, &q, &SVector::zeros());
    let want_tau: Vec<f64> = (0..wl::NQ)
        .map(|i| -40.0 * j[(2 * wl::POINT_HIP + 1, i)])
        .collect();
    for (c, got) in hip.iter().enumerate() {
        let want = pos[(wl::POINT_HIP, c)];
        assert!(
            (got - want).abs() <= 1e-6,
            "the example printed hip = {hip:?}, the Rust module gives {want} for coordinate {c}"
        );
    }
    assert_eq!(tau.len(), wl::NQ, "{stdout}");
    for (got, want) in tau.iter().zip(&want_tau) {
        assert!(
            (got - want).abs() <= 1e-6,
            "the example printed tau = {tau:?}, the Rust module's J^T F is {want_tau:?}"
        );
    }
}
