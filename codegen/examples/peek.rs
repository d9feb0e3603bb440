fn main() {
    let path = "model/wheeled_biped.toml";
    let bytes = std::fs::read(path).unwrap();
    let g = lagrangen::generate(path, &bytes).unwrap();
    let p = lagrangen::program::build(&g.dynamics);
    print!(
        "{}",
        lagrangen::emit_c::render(&g.dynamics, &p, &g.provenance, false)
    );
}
