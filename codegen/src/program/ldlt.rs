//! The factorisation of `M̄` for the forward dynamics and the linearisation: an
//! unrolled block `LDLᵀ` without pivoting (`M̄` is positive definite for a physical
//! parameter set), specialised to its zero and constant entries, its diagonal
//! blocks of at most 3×3 inverted as adjugate over determinant, so that the only
//! divisions are one reciprocal per block. Which block sizes are tried is
//! [`partitions`]; which is kept, the cost model's (`choice::cost`), which weighs
//! a division by what it takes: one 3×3 block, one division, beats the scalar
//! `LDLᵀ`'s three chained ones on the biped.

use super::folded::{Folded, Ops};
use crate::algebra::rational::Rational;

/// `M̄ = L D Lᵀ` by blocks, unrolled: `D` block-diagonal with blocks of at most
/// 3×3, each inverted as its adjugate over its determinant, `L` unit lower
/// block-triangular. Blocks of one give the scalar `LDLᵀ`, whose `n` divisions
/// come one after another; one block of `n ≤ 3` gives `M̄⁻¹` itself, one division
/// and every entry independent. No pivoting: `M̄` is positive definite.
pub(crate) struct Factor {
    blocks: Vec<std::ops::Range<usize>>,
    /// `l[i][j]` for `i` in a later block than `j`.
    l: Vec<Vec<Folded>>,
    /// The inverse of each diagonal block, indexed from the block's start.
    dinv: Vec<Vec<Vec<Folded>>>,
}

impl Factor {
    /// Factors a symmetric matrix given by its entries (only `m[i][j]`, `i ≥ j`,
    /// are read) with diagonal blocks of the given sizes.
    pub(crate) fn new(ops: &mut Ops, m: &[Vec<Folded>], sizes: &[usize]) -> Factor {
        let n = m.len();
        let mut blocks = Vec::new();
        let mut at = 0;
        for &size in sizes {
            blocks.push(at..at + size);
            at += size;
        }
        debug_assert_eq!(at, n);
        // w[i][j] = (L D)[i][j]: an entry of L before the block's inverse.
        let mut w = vec![vec![Folded::ZERO; n]; n];
        let mut l = vec![vec![Folded::ZERO; n]; n];
        let mut dinv = Vec::new();
        for block in &blocks {
            let first = block.start;
            let mut d = vec![vec![Folded::ZERO; block.len()]; block.len()];
            for j in block.clone() {
                for i in j..n {
                    let mut s = m[i][j];
                    for k in 0..first {
                        let p = ops.mul(w[i][k], l[j][k]);
                        s = ops.sub(s, p);
                    }
                    if block.contains(&i) {
                        d[i - first][j - first] = s;
                    } else {
                        w[i][j] = s;
                    }
                }
            }
            let inv = adjugate_inverse(ops, &d);
            for i in block.end..n {
                for j in block.clone() {
                    let terms = block.clone().map(|c| (w[i][c], inv[c - first][j - first]));
                    l[i][j] = ops.dot(terms);
                }
            }
            dinv.push(inv);
        }
        Factor { blocks, l, dinv }
    }

    /// `x` with `M̄ x = b`.
    pub(crate) fn solve(&self, ops: &mut Ops, b: &[Folded]) -> Vec<Folded> {
        let mut y = b.to_vec();
        for block in &self.blocks {
            for i in block.clone() {
                for k in 0..block.start {
                    let p = ops.mul(self.l[i][k], y[k]);
                    y[i] = ops.sub(y[i], p);
                }
            }
        }
        let mut x = y.clone();
        for (block, inv) in self.blocks.iter().zip(&self.dinv) {
            for i in block.clone() {
                let terms = block
                    .clone()
                    .map(|c| (inv[i - block.start][c - block.start], y[c]));
                x[i] = ops.dot(terms);
            }
        }
        let n = b.len();
        for block in self.blocks.iter().rev() {
            for i in block.clone() {
                for k in block.end..n {
                    let p = ops.mul(self.l[k][i], x[k]);
                    x[i] = ops.sub(x[i], p);
                }
            }
        }
        x
    }
}

/// The inverse of a symmetric block of at most 3×3 as `adj / det`: one
/// division, and every entry independent of the others.
fn adjugate_inverse(ops: &mut Ops, m: &[Vec<Folded>]) -> Vec<Vec<Folded>> {
    let n = m.len();
    let e = |i: usize, j: usize| if i >= j { m[i][j] } else { m[j][i] };
    // Symmetric: adj[i][j] for i ≥ j, as 2×2 minors (or 1 for n = 1).
    let mut adj = vec![vec![Folded::ZERO; n]; n];
    let det = match n {
        1 => {
            adj[0][0] = Folded::Const(Rational::ONE);
            e(0, 0)
        }
        2 => {
            adj[0][0] = e(1, 1);
            adj[1][1] = e(0, 0);
            adj[1][0] = ops.neg(e(1, 0));
            let a = ops.mul(e(0, 0), e(1, 1));
            let b = ops.mul(e(1, 0), e(1, 0));
            ops.sub(a, b)
        }
        _ => {
            let minor = |ops: &mut Ops,
                         a: (usize, usize),
                         b: (usize, usize),
                         c: (usize, usize),
                         d: (usize, usize)| {
                let x = ops.mul(e(a.0, a.1), e(b.0, b.1));
                let y = ops.mul(e(c.0, c.1), e(d.0, d.1));
                ops.sub(x, y)
            };
            adj[0][0] = minor(ops, (1, 1), (2, 2), (2, 1), (2, 1));
            adj[1][1] = minor(ops, (0, 0), (2, 2), (2, 0), (2, 0));
            adj[2][2] = minor(ops, (0, 0), (1, 1), (1, 0), (1, 0));
            adj[1][0] = minor(ops, (2, 1), (2, 0), (1, 0), (2, 2));
            adj[2][0] = minor(ops, (1, 0), (2, 1), (1, 1), (2, 0));
            adj[2][1] = minor(ops, (1, 0), (2, 0), (0, 0), (2, 1));
            let a = ops.mul(e(0, 0), adj[0][0]);
            let b = ops.mul(e(1, 0), adj[1][0]);
            let c = ops.mul(e(2, 0), adj[2][0]);
            let ab = ops.add(a, b);
            ops.add(ab, c)
        }
    };
    let inv = ops.recip(det);
    let mut out = vec![vec![Folded::ZERO; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let x = ops.mul(adj[i][j], inv);
            out[i][j] = x;
            out[j][i] = x;
        }
    }
    out
}

/// The block sizes tried for the factorisation of an `n × n` `M̄`: every
/// composition of `n` into parts of at most 3 while there are few (`n ≤ 5`),
/// else the scalar `LDLᵀ`, blocks of two and blocks of three.
pub(crate) fn partitions(n: usize) -> Vec<Vec<usize>> {
    fn compositions(n: usize, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if n == 0 {
            out.push(prefix.clone());
            return;
        }
        for part in 1..=n.min(3) {
            prefix.push(part);
            compositions(n - part, prefix, out);
            prefix.pop();
        }
    }
    let mut out = Vec::new();
    if n <= 5 {
        compositions(n, &mut Vec::new(), &mut out);
    } else {
        for size in 1..=3 {
            let mut sizes = vec![size; n / size];
            if !n.is_multiple_of(size) {
                sizes.push(n % size);
            }
            out.push(sizes);
        }
    }
    out
}
