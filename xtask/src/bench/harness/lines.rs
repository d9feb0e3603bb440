//! What the benches read from the programs they run: the harnesses' timing lines
//! (one parser for all of them), the operation counts in a generated header's
//! comment, sums of operation counts, and medians.

use super::command::{Result, fail};
use std::collections::HashMap;

/// A harness program's output: its timings, and its other lines for the caller.
pub(crate) struct Printed<'a> {
    /// `time A B MEDIAN FASTEST`: (A, B) → (median, fastest round), in ns.
    pub(crate) ns: HashMap<(String, String), (f64, f64)>,
    /// Every other line, split into words, in order.
    pub(crate) other: Vec<Vec<&'a str>>,
}

/// Reads a harness's stdout; a `time` line whose numbers do not parse fails `step`.
pub(crate) fn printed<'a>(step: &'static str, stdout: &'a str) -> Result<Printed<'a>> {
    let mut ns = HashMap::new();
    let mut other = Vec::new();
    for line in stdout.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["time", a, b, med, min] => match (med.parse(), min.parse()) {
                (Ok(med), Ok(min)) => {
                    ns.insert((a.to_string(), b.to_string()), (med, min));
                }
                _ => return fail(step, format!("cannot read `{line}`")),
            },
            _ => other.push(w),
        }
    }
    Ok(Printed { ns, other })
}

/// The "Floating-point operations per call" entry `name` of the generated header.
pub(crate) fn header_ops(header: &str, name: &str) -> Option<String> {
    header.lines().find_map(|l| {
        let rest = l.trim_start().strip_prefix('*')?.trim_start();
        let rest = rest.strip_prefix(name)?;
        rest.starts_with(' ')
            .then(|| rest.trim().to_string())
            .filter(|r| r.contains(" add"))
    })
}

/// Adds operation counts written as "21 add, 25 mul, 3 neg, 0 sin, 0 cos".
pub(crate) fn add_ops(a: &str, b: &str) -> String {
    let mut order: Vec<String> = Vec::new();
    let mut sum: HashMap<String, u64> = HashMap::new();
    for part in a.split(',').chain(b.split(',')) {
        if let Some((n, name)) = part.trim().split_once(' ')
            && let Ok(n) = n.parse::<u64>()
        {
            if !sum.contains_key(name) {
                order.push(name.to_string());
            }
            *sum.entry(name.to_string()).or_default() += n;
        }
    }
    order
        .iter()
        .map(|name| format!("{} {name}", sum[name]))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_lines_are_read_and_the_rest_kept_in_order() {
        let out = "time f64 lagrangen 12.5 11.0\ncheck f64 sympy 1e-15\n\
                   time rnea pinocchio 300 280.5\ntol 1e-9 1e-6\n";
        let p = printed("harness", out).unwrap_or_else(|_| panic!("reads"));
        assert_eq!(p.ns.len(), 2);
        assert_eq!(
            p.ns[&("f64".to_string(), "lagrangen".to_string())],
            (12.5, 11.0)
        );
        assert_eq!(
            p.ns[&("rnea".to_string(), "pinocchio".to_string())],
            (300.0, 280.5)
        );
        assert_eq!(
            p.other,
            [
                vec!["check", "f64", "sympy", "1e-15"],
                vec!["tol", "1e-9", "1e-6"]
            ]
        );
        let bad = printed("harness", "time f64 lagrangen fast 1\n");
        assert!(bad.is_err_and(|f| f.step == "harness" && f.message.contains("fast")));
    }

    #[test]
    fn operation_counts_are_read_and_added() {
        let header =
            " * Floating-point operations per call:\n *   inverse_dynamics 21 add, 25 mul\n";
        assert_eq!(
            header_ops(header, "inverse_dynamics").as_deref(),
            Some("21 add, 25 mul")
        );
        assert_eq!(header_ops(header, "inverse"), None);
        assert_eq!(
            add_ops("21 add, 25 mul, 0 sin", "2 add, 3 div"),
            "23 add, 25 mul, 0 sin, 3 div"
        );
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }
}
