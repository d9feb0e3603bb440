//! The lumped coefficients `k`: the parameter polynomials the hot functions
//! multiply by, and the program of `coeffs(params)` that computes them once per
//! parameter set.

use super::arena::{Arg, FxMap, Id, Node, Output, Program, Signed};
use crate::algebra::normal::Poly;
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymId;
use crate::front::model::Model;

/// The lumped coefficients: parameter polynomials, each with a canonical sign
/// (first term positive), numbered in order of first use.
#[derive(Clone, Debug, Default)]
pub struct Coefficients {
    /// `k[i]` as a polynomial in the parameters.
    pub polys: Vec<Poly>,
    index: FxMap<Poly, usize>,
    negations: FxMap<usize, usize>,
    /// [`Coefficients::lump_numbered`]'s answers by the caller's number.
    by_number: Vec<Option<usize>>,
}

impl Coefficients {
    /// The index of a coefficient equal to `−k[i]`, added on first use: an entry
    /// whose every term is negative uses these instead of a negation at run time.
    pub(crate) fn negated(&mut self, i: usize) -> usize {
        if let Some(&j) = self.negations.get(&i) {
            return j;
        }
        let p = self.polys[i]
            .neg()
            .expect("negating a reduced coefficient cannot overflow");
        self.polys.push(p);
        self.negations.insert(i, self.polys.len() - 1);
        self.polys.len() - 1
    }

    /// The index of `p` (whose first term is positive), added on first use.
    pub(crate) fn lump(&mut self, p: &Poly) -> usize {
        if let Some(&i) = self.index.get(p) {
            return i;
        }
        self.polys.push(p.clone());
        self.index.insert(p.clone(), self.polys.len() - 1);
        self.polys.len() - 1
    }

    /// [`Coefficients::lump`] of `p`, which the caller numbers (the builder's
    /// interned parameter polynomials): remembered by that number, so that a
    /// polynomial many entries share is hashed once rather than per use.
    pub(crate) fn lump_numbered(&mut self, number: u32, p: &Poly) -> usize {
        let number = number as usize;
        if let Some(&Some(i)) = self.by_number.get(number) {
            return i;
        }
        let i = self.lump(p);
        if self.by_number.len() <= number {
            self.by_number.resize(number + 1, None);
        }
        self.by_number[number] = Some(i);
        i
    }

    /// Where the table stands: what [`Coefficients::take_since`] goes back to
    /// when a function is built in several forms and only one is kept (see
    /// `choice::Candidate`).
    pub(crate) fn mark(&self) -> usize {
        self.polys.len()
    }

    /// Removes and returns the coefficients added since `mark`, leaving the
    /// table as it was then (cheaper than a copy of the whole table per form).
    pub(crate) fn take_since(&mut self, mark: usize) -> Added {
        let polys: Vec<(Poly, bool)> = self
            .polys
            .split_off(mark)
            .into_iter()
            .enumerate()
            .map(|(offset, p)| {
                let indexed = self.index.get(&p) == Some(&(mark + offset));
                if indexed {
                    self.index.remove(&p);
                }
                (p, indexed)
            })
            .collect();
        // Remembered indices from the mark on no longer name these polynomials
        // (until they are put back).
        let mut numbered = Vec::new();
        for (number, slot) in self.by_number.iter_mut().enumerate() {
            if let Some(i) = *slot
                && i >= mark
            {
                numbered.push((number, i));
                *slot = None;
            }
        }
        let mut negations: Vec<(usize, usize)> = Vec::new();
        self.negations.retain(|&i, &mut j| {
            let kept = j < mark;
            if !kept {
                negations.push((i, j));
            }
            kept
        });
        Added {
            from: mark,
            polys,
            negations,
            numbered,
        }
    }

    /// Puts back coefficients taken by [`Coefficients::take_since`] from the
    /// table's present length, with every index they had and what the numbered
    /// lumps remembered of them: the table is as if they had never been taken.
    pub(crate) fn put_back(&mut self, added: Added) {
        assert_eq!(
            self.polys.len(),
            added.from,
            "coefficients are put back where they were taken"
        );
        for (p, indexed) in added.polys {
            if indexed {
                self.index.insert(p.clone(), self.polys.len());
            }
            self.polys.push(p);
        }
        self.negations.extend(added.negations);
        // Every index from the mark was taken since, so these slots are empty.
        for (number, i) in added.numbered {
            self.by_number[number] = Some(i);
        }
    }
}

impl Coefficients {
    /// `k = coeffs(params)`: every lumped coefficient from the physical parameters.
    /// Call it after building the hot functions, which define the coefficients.
    pub(crate) fn program(&self, m: &Model) -> Program {
        let mut prog = Program::default();
        let params = &m.parameters;
        let index: FxMap<SymId, usize> = params
            .iter()
            .enumerate()
            .map(|(i, p)| (p.symbol, i))
            .collect();
        // 1 / Σ m, for the centre of mass: the one division, once per parameter set.
        let mut inverse_mass = None;
        let mut values = Vec::new();
        for poly in &self.polys {
            let mut parts = Vec::new();
            for (k, c) in poly.terms() {
                let mut factors: Vec<Id> = Vec::new();
                for &(s, e) in &k.mono.0 {
                    let x = if s == m.inverse_mass {
                        *inverse_mass
                            .get_or_insert_with(|| total_mass_reciprocal(&mut prog, m, &index))
                    } else {
                        prog.input(Arg::Param, index[&s])
                    };
                    factors.extend(std::iter::repeat_n(x, e as usize));
                }
                parts.push(product(&mut prog, factors, c));
            }
            let s = prog.sum(parts);
            values.push(prog.materialize(s));
        }
        prog.outputs = vec![Output {
            name: "k",
            shape: (values.len(), 1),
            values,
        }];
        prog
    }
}

/// `±c · Π factors` of one term of a parameter polynomial.
fn product(prog: &mut Program, mut factors: Vec<Id>, c: Rational) -> Signed {
    let mag = c.checked_abs().expect("reduced coefficients");
    if mag != Rational::ONE || factors.is_empty() {
        factors.insert(0, prog.constant(mag));
    }
    let id = factors
        .into_iter()
        .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
        .expect("at least one factor");
    Signed {
        id,
        negative: c.is_negative(),
    }
}

/// `1 / Σ m` over the bodies, each mass a parameter polynomial.
fn total_mass_reciprocal(prog: &mut Program, m: &Model, index: &FxMap<SymId, usize>) -> Id {
    let mut parts = Vec::new();
    for body in &m.bodies {
        for (k, c) in body.mass.terms() {
            let mut factors: Vec<Id> = Vec::new();
            for &(s, e) in &k.mono.0 {
                let x = prog.input(Arg::Param, index[&s]);
                factors.extend(std::iter::repeat_n(x, e as usize));
            }
            parts.push(product(prog, factors, c));
        }
    }
    let s = prog.sum(parts);
    let total = prog.materialize(s);
    let one = prog.constant(Rational::ONE);
    prog.add_node(Node::Div(one, total))
}

/// Coefficients taken out of the table, to be put back if their form is kept.
#[derive(Debug)]
pub(crate) struct Added {
    from: usize,
    polys: Vec<(Poly, bool)>,
    negations: Vec<(usize, usize)>,
    /// `(number, index)` of the numbered lumps that named them.
    numbered: Vec<(usize, usize)>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::rational::Rational;

    /// Taking the coefficients of a rejected form leaves the table as a fresh
    /// one that never saw them; putting them back restores their indices.
    #[test]
    fn taken_coefficients_leave_no_trace_and_come_back_in_place() {
        let p = |n: i128| Poly::constant(Rational::int(n));
        let mut table = Coefficients::default();
        assert_eq!(table.lump(&p(2)), 0);
        let mark = table.mark();
        assert_eq!(table.lump(&p(3)), 1);
        assert_eq!(table.negated(0), 2);
        let taken = table.take_since(mark);
        assert_eq!(table.polys, vec![p(2)]);
        // A second form numbers its coefficients from the mark, as from scratch.
        assert_eq!(table.lump(&p(5)), 1);
        assert_eq!(table.lump(&p(3)), 2);
        assert_eq!(table.negated(0), 3);
        drop(table.take_since(mark));
        assert_eq!(table.polys, vec![p(2)]);
        table.put_back(taken);
        assert_eq!(table.polys, vec![p(2), p(3), p(-2)]);
        assert_eq!(table.lump(&p(3)), 1);
        assert_eq!(table.negated(0), 2);
        assert_eq!(table.lump(&p(5)), 3);
    }

    /// A numbered lump answers as `lump` does, also after the coefficients it
    /// remembered were taken away and others took their places.
    #[test]
    fn numbered_lumps_forget_what_was_taken() {
        let p = |n: i128| Poly::constant(Rational::int(n));
        let mut table = Coefficients::default();
        assert_eq!(table.lump_numbered(4, &p(2)), 0);
        let mark = table.mark();
        assert_eq!(table.lump_numbered(0, &p(3)), 1);
        assert_eq!(table.lump_numbered(0, &p(3)), 1);
        let taken = table.take_since(mark);
        // Index 1 is now another polynomial's; number 0 must not still say 1.
        assert_eq!(table.lump(&p(7)), 1);
        assert_eq!(table.lump_numbered(0, &p(3)), 2);
        assert_eq!(table.lump_numbered(4, &p(2)), 0);
        drop(table.take_since(mark));
        table.put_back(taken);
        assert_eq!(table.lump_numbered(0, &p(3)), 1);
        assert_eq!(table.polys, vec![p(2), p(3)]);
    }

    /// Taking coefficients out and putting them back (a candidate kept) leaves
    /// the table as it was built, the numbered lumps' answers included, even
    /// after another candidate was built and taken out in between.
    #[test]
    fn a_kept_candidate_leaves_the_table_as_built() {
        let p = |n: i128| Poly::constant(Rational::int(n));
        let mut table = Coefficients::default();
        table.lump_numbered(0, &p(2));
        let mark = table.mark();
        table.lump_numbered(1, &p(3));
        table.negated(1);
        table.lump_numbered(2, &p(5));
        let built = (table.polys.clone(), table.by_number.clone());
        let first = table.take_since(mark);
        table.lump_numbered(2, &p(7));
        drop(table.take_since(mark));
        table.put_back(first);
        assert_eq!((table.polys.clone(), table.by_number.clone()), built);
        assert_eq!(table.negated(1), 2);
        assert_eq!(table.lump(&p(5)), 3);
    }
}
