//! Writes the Rust module of every model in `tests/fixtures/names/`, as lagrangen
//! emits it, to `OUT_DIR/names/`, in both trigonometry modes, so that
//! `tests/names_compile.rs` compiles them through `include!` with every warning an
//! error. (Warnings in a proc-macro's expansion are not reported, so the macro
//! alone could not show an unused variable.)

use std::path::Path;

fn main() {
    let dir = Path::new("tests/fixtures/names");
    println!("cargo:rerun-if-changed=tests/support/build.rs");
    println!("cargo:rerun-if-changed={}", dir.display());
    let out = Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("names");
    std::fs::create_dir_all(&out).expect("OUT_DIR is writable");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("tests/fixtures/names exists")
        .map(|e| e.expect("a readable folder").path())
        .collect();
    files.sort();
    for path in files {
        println!("cargo:rerun-if-changed={}", path.display());
        let bytes = std::fs::read(&path).expect("a readable fixture");
        let rel = path.display().to_string();
        let mut g = lagrangen::generate(&rel, &bytes).unwrap_or_else(|e| panic!("{e}"));
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        for (trig, suffix) in [
            (lagrangen::trig::TrigMode::Libm, ""),
            (lagrangen::trig::TrigMode::Inline, "_inline"),
        ] {
            g.trig = trig;
            std::fs::write(out.join(format!("{stem}{suffix}.rs")), g.rust_source())
                .expect("OUT_DIR is writable");
        }
    }
}
