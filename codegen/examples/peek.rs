use std::time::Instant;
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("model/wheeled_biped.toml".into());
    let bytes = std::fs::read(&path).unwrap();
    let n = 50;
    let mut best = [f64::MAX; 6];
    for _ in 0..n {
        let t0 = Instant::now();
        let m = lagrangen::load(&path, &bytes).unwrap();
        let t1 = Instant::now();
        let d = lagrangen::derive(m).unwrap();
        let t2 = Instant::now();
        let p = lagrangen::program::build(&d);
        let t3 = Instant::now();
        let prov = lagrangen::Provenance {
            model_path: path.clone(),
            hash: 0,
        };
        let c = lagrangen::emit_c::render(&d, &p, &prov, false);
        let t4 = Instant::now();
        let toks = lagrangen::emit_rust::tokens(&d, &p);
        let t5 = Instant::now();
        let r = lagrangen::emit_rust::render(&d, &p, &prov);
        let t6 = Instant::now();
        std::hint::black_box((c, toks, r));
        let ts = [t0, t1, t2, t3, t4, t5, t6];
        for i in 0..6 {
            best[i] = best[i].min((ts[i + 1] - ts[i]).as_secs_f64() * 1e3);
        }
    }
    println!(
        "load {:.3} derive {:.3} program {:.3} c {:.3} tokens {:.3} rust(render) {:.3} ms",
        best[0], best[1], best[2], best[3], best[4], best[5]
    );
}
