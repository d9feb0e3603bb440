//! Arbitrary bytes as a model file: loading, deriving and emitting must never panic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    match lagrangen::generate("fuzz.toml", data) {
        Ok(g) => {
            let _ = (g.c_header(), g.rust_module(), g.markdown());
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
