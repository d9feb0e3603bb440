//! Arbitrary text in an expression slot of the biped (its frozen test fixture), so that the
//! fuzzer reaches derivation, program building and emission, not only the parser.
#![no_main]

const BIPED: &str = include_str!("../../../tests/fixtures/wheeled_biped.toml");

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if text.contains(['"', '\\', '\n']) {
        return;
    }
    let model = BIPED.replacen("com = \"x2c\"", &format!("com = \"{text}\""), 1);
    match lagrangen::generate("fuzz.toml", model.as_bytes()) {
        Ok(g) => {
            let _ = (g.c_header(), g.rust_module(), g.markdown());
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
