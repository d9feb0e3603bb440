//! Model texts for families of robots, generated rather than written by hand:
//! the planar N-link chain used by the tests and the scaling benchmarks
//! (`cargo xtask chain N` prints one).

use super::writer::ModelWriter;

/// The largest chain [`planar_chain`] writes.
pub const MAX_CHAIN_LINKS: usize = 30;

/// The model file of a planar chain of `n` revolute links on a fixed base, in a
/// uniform field `(a1, a2)`: joint angles `q1 … qn` (link k's absolute angle is
/// `q1 + … + qk`), parameters `mk Ik lk dk` per link (mass, inertia about the
/// centre of mass, length (not for the last link), joint-to-centre-of-mass distance). `None` for `n` = 0
/// or more than [`MAX_CHAIN_LINKS`].
pub fn planar_chain(n: usize) -> Option<String> {
    if n == 0 || n > MAX_CHAIN_LINKS {
        return None;
    }
    let mut w = ModelWriter::new();
    w.comment(&format!(
        "A planar {n}-link chain on a fixed base, written by `cargo xtask chain {n}`."
    ));
    w.string("name", &format!("planar_chain_{n}"));
    w.string("title", &format!("Planar {n}-link chain on a fixed base"));
    w.string(
        "notes",
        "Angles from the upward vertical, counter-clockwise positive; link k's absolute angle is q1 + … + qk.",
    );
    w.blank();
    w.table("coordinates");
    let qs: Vec<String> = (1..=n).map(|k| format!("q{k}")).collect();
    w.strings("generalized", &qs);
    w.blank();
    w.table("parameters");
    for k in 1..=n {
        // Plausible, distinct values: links get shorter and lighter towards the tip,
        // and stay positive up to the longest chain (0.5 kg, 0.2 m at link 30).
        let (m, l) = (2.0 - 0.05 * k as f64, 0.5 - 0.01 * k as f64);
        let (m, l) = ((m * 100.0).round() / 100.0, (l * 100.0).round() / 100.0);
        let i = ((m * l * l / 12.0) * 1e5).round() / 1e5;
        w.parameter(&format!("m{k}"), m, "kg", &format!("mass of link {k}"));
        w.parameter(
            &format!("I{k}"),
            i,
            "kg m^2",
            &format!("inertia of link {k} about its centre of mass"),
        );
        if k < n {
            w.parameter(&format!("l{k}"), l, "m", &format!("length of link {k}"));
        }
        w.parameter(
            &format!("d{k}"),
            l / 2.0,
            "m",
            &format!("distance from joint {k} to the centre of mass of link {k}"),
        );
    }
    w.blank();
    w.table("field");
    w.comment("Gravity (and any base acceleration): a1 = ẍ0, a2 = ÿ0 + g.");
    w.strings("components", &["a1", "a2"]);
    w.blank();
    w.table("dynamics");
    w.strings("inputs", &["a1", "a2"]);
    w.blank();
    w.table("chain");
    for k in 1..=n {
        w.blank();
        w.array_table("chain.link");
        w.string("joint", &format!("q{k}"));
        w.string("mass", &format!("m{k}"));
        w.string("inertia", &format!("I{k}"));
        if k < n {
            w.string("length", &format!("l{k}"));
        }
        w.string("com", &format!("d{k}"));
    }
    Some(w.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_load() {
        for n in 1..=MAX_CHAIN_LINKS {
            let text = planar_chain(n).unwrap();
            let m = crate::load("chain.toml", text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                (m.generalized.len(), m.parameters.len(), m.bodies.len()),
                (n, 4 * n - 1, n)
            );
        }
        assert_eq!(planar_chain(0), None);
        assert_eq!(planar_chain(MAX_CHAIN_LINKS + 1), None);
    }
}
