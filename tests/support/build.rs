//! Writes the Rust module of every model in `model/` and in `tests/fixtures/names/`,
//! as lagrangen emits it, to `OUT_DIR/modules/`, in both trigonometry modes, and
//! `OUT_DIR/modules.rs` declaring each through `include!`, so that
//! `tests/modules_compile.rs` compiles them all with every warning an error.
//! (Warnings in a proc-macro's expansion are not reported, so the macro alone
//! could not show an unused variable.) A model that does not derive is left out:
//! the freshness and every-model tests report it with its diagnostics.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    println!("cargo:rerun-if-changed=tests/support/build.rs");
    let out = Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("modules");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).expect("OUT_DIR is writable");
    let mut declarations = String::new();
    for (dir, prefix) in [("model", "model"), ("tests/fixtures/names", "names")] {
        println!("cargo:rerun-if-changed={dir}");
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .expect("the folder exists")
            .map(|e| e.expect("a readable folder").path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for path in files {
            println!("cargo:rerun-if-changed={}", path.display());
            let Ok(bytes) = std::fs::read(&path) else {
                continue;
            };
            let rel = path.display().to_string();
            let Ok(derived) = lagrangen::generate(&rel, &bytes) else {
                continue;
            };
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            for (trig, suffix) in [
                (lagrangen::TrigMode::Libm, "libm"),
                (lagrangen::TrigMode::Inline, "inline"),
            ] {
                let g = derived.clone().with_options(lagrangen::EmitOptions {
                    trig: Some(trig),
                    ..lagrangen::EmitOptions::default()
                });
                let module = format!("{prefix}_{stem}_{suffix}");
                std::fs::write(out.join(format!("{module}.rs")), g.rust_source())
                    .expect("OUT_DIR is writable");
                writeln!(
                    declarations,
                    "#[allow(non_snake_case)]\npub mod {module} {{\n    include!(concat!(env!(\"OUT_DIR\"), \"/modules/{module}.rs\"));\n}}"
                )
                .unwrap();
            }
        }
    }
    std::fs::write(out.with_extension("rs"), declarations).expect("OUT_DIR is writable");
}
