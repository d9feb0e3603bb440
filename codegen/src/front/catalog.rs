//! Model texts for families of robots, generated rather than written by hand:
//! the planar N-link chain used by the tests and the scaling benchmarks
//! (`cargo xtask chain N` prints one).

use std::fmt::Write;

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
    let mut s = String::new();
    let w = &mut s;
    writeln!(
        w,
        "# A planar {n}-link chain on a fixed base, written by `cargo xtask chain {n}`."
    )
    .unwrap();
    writeln!(
        w,
        "name = \"planar_chain_{n}\"\ntitle = \"Planar {n}-link chain on a fixed base\""
    )
    .unwrap();
    writeln!(w, "notes = \"Angles from the upward vertical, counter-clockwise positive; link k's absolute angle is q1 + … + qk.\"").unwrap();
    let qs: Vec<String> = (1..=n).map(|k| format!("\"q{k}\"")).collect();
    writeln!(
        w,
        "\n[coordinates]\ngeneralized = [{}]\n\n[parameters]",
        qs.join(", ")
    )
    .unwrap();
    for k in 1..=n {
        // Plausible, distinct values: links get shorter and lighter towards the tip,
        // and stay positive up to the longest chain (0.5 kg, 0.2 m at link 30).
        let (m, l) = (2.0 - 0.05 * k as f64, 0.5 - 0.01 * k as f64);
        let (m, l) = ((m * 100.0).round() / 100.0, (l * 100.0).round() / 100.0);
        let i = ((m * l * l / 12.0) * 1e5).round() / 1e5;
        writeln!(
            w,
            "m{k} = {{ value = {m:?}, unit = \"kg\", description = \"mass of link {k}\" }}"
        )
        .unwrap();
        writeln!(w, "I{k} = {{ value = {i:?}, unit = \"kg m^2\", description = \"inertia of link {k} about its centre of mass\" }}").unwrap();
        if k < n {
            writeln!(
                w,
                "l{k} = {{ value = {l:?}, unit = \"m\", description = \"length of link {k}\" }}"
            )
            .unwrap();
        }
        writeln!(w, "d{k} = {{ value = {:?}, unit = \"m\", description = \"distance from joint {k} to the centre of mass of link {k}\" }}", l / 2.0).unwrap();
    }
    writeln!(w, "\n[field]\n# Gravity (and any base acceleration): a1 = ẍ0, a2 = ÿ0 + g.\ncomponents = [\"a1\", \"a2\"]").unwrap();
    writeln!(w, "\n[dynamics]\ninputs = [\"a1\", \"a2\"]\n\n[chain]").unwrap();
    for k in 1..=n {
        writeln!(
            w,
            "\n[[chain.link]]\njoint = \"q{k}\"\nmass = \"m{k}\"\ninertia = \"I{k}\""
        )
        .unwrap();
        if k < n {
            writeln!(w, "length = \"l{k}\"").unwrap();
        }
        writeln!(w, "com = \"d{k}\"").unwrap();
    }
    Some(s)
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
