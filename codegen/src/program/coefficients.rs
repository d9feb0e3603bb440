//! The lumped coefficients `k`: the parameter polynomials the hot functions
//! multiply by, computed once per parameter set by `coeffs(params)`.

use super::arena::FxMap;
use crate::algebra::normal::Poly;
use std::collections::HashMap;

/// The lumped coefficients: parameter polynomials, each with a canonical sign
/// (first term positive), numbered in order of first use.
#[derive(Clone, Debug, Default)]
pub struct Coefficients {
    /// `k[i]` as a polynomial in the parameters.
    pub polys: Vec<Poly>,
    index: FxMap<Poly, usize>,
    negations: HashMap<usize, usize>,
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
}
