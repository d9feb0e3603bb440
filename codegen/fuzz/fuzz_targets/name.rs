//! Arbitrary text as a name: as a parameter (a quoted TOML key, so any string
//! reaches the name rules) and as a coordinate of a pendulum. Refused names must be
//! diagnostics; accepted ones must give a header and a Rust module (which `syn`
//! parses in `rust_module`, so an emitted name Rust cannot read panics here).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(name) = std::str::from_utf8(data) else { return };
    if name.contains(['"', '\\', '\n', '\r']) || name.len() > 64 {
        return;
    }
    let as_parameter = format!(
        "name = \"pend\"\n[coordinates]\ngeneralized = [\"phi\"]\n[parameters]\nm = {{ value = 1.0, unit = \"kg\", description = \"\" }}\n\"{name}\" = {{ value = 0.1, unit = \"m\", description = \"\" }}\n[dynamics]\ninputs = []\n[[body]]\nname = \"b\"\nmass = \"m\"\ninertia = \"0\"\nangle = \"phi\"\nposition = [\"-({name})*sin(phi)\", \"({name})*cos(phi)\"]\n"
    );
    let as_coordinate = format!(
        "name = \"pend\"\n[coordinates]\ngeneralized = [\"{name}\"]\n[parameters]\nm = {{ value = 1.0, unit = \"kg\", description = \"\" }}\n[dynamics]\ninputs = []\n[[body]]\nname = \"b\"\nmass = \"m\"\ninertia = \"0\"\nangle = \"{name}\"\nposition = [\"-sin({name})\", \"cos({name})\"]\n"
    );
    for text in [as_parameter, as_coordinate] {
        match lagrangen::generate("fuzz.toml", text.as_bytes()) {
            Ok(g) => {
                let _ = (g.c_header(), g.rust_module(), g.markdown());
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
