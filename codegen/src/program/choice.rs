//! How a builder chooses between ways of building one function: one cost model
//! for every choice ([`cost`]), the cheapest of some candidates ([`cheapest`]),
//! and candidates whose lumped coefficients stay in the table only if they are
//! chosen ([`Candidate`]).

use super::arena::{OpCount, Program};
use super::builder::Built;
use super::builder::{Builder, ChainForm};
use super::coefficients::Added;

/// What a program is taken to cost, to choose between ways of building it: an
/// operation each, a division or a sine or cosine as twenty. A division's
/// latency is three to four multiplications' and it does not pipeline, so the
/// pivots of a scalar `LDLᵀ`, each waiting for the one before, cost far more than
/// their count: on the biped one 3×3 block (103 operations, one division) runs
/// in 0.94 × the time of 1 + 2 blocks (88, two) and 0.87 × the scalar `LDLᵀ`
/// (85, three), which a weight of twenty orders rightly (BENCHMARKS.md).
pub(crate) fn cost(c: &OpCount) -> usize {
    c.arithmetic() + 20 * (c.div + c.sin + c.cos + c.sqrt + c.atan2)
}

/// The index of the cheapest candidate by [`cost`] of its operations, the
/// first of equals: callers list their candidates in the order they prefer on a
/// tie. A lone candidate is not counted (counting a long chain's linearisation
/// takes a pass over it).
pub(crate) fn cheapest<T>(candidates: &[T], count: impl Fn(&T) -> OpCount) -> usize {
    if candidates.len() == 1 {
        return 0;
    }
    candidates
        .iter()
        .map(|c| cost(&count(c)))
        .enumerate()
        .min_by_key(|&(_, c)| c)
        .map(|(i, _)| i)
        .expect("at least one candidate")
}

/// Operations as the notes on a chosen form state them. Divisions are named
/// only where the forms compared can have any (the solves), so that the notes
/// on `inverse_dynamics`, whose forms have none, read as they always have.
pub(crate) fn cost_text(c: &OpCount, divisions: bool) -> String {
    let div = if divisions {
        format!("{} div, ", c.div)
    } else {
        String::new()
    };
    format!(
        "{} add, {} mul, {div}{} sine/cosine pairs",
        c.add + c.neg,
        c.mul,
        c.sin
    )
}

/// One way of building a function, built with the coefficient table as it
/// stood and with what it added taken out again: a candidate that is not chosen
/// leaves no coefficient behind, and the chosen one's come back numbered as when
/// it was built ([`Builder::keep`]). Candidates compared with each other are
/// all built from the same table.
pub(crate) struct Candidate<T> {
    pub(crate) value: T,
    added: Added,
}

impl<T> Candidate<Option<T>> {
    /// The candidate when there is one (a pass that does not apply is none, and
    /// whatever it added is dropped with it).
    pub(crate) fn transpose(self) -> Option<Candidate<T>> {
        let added = self.added;
        self.value.map(|value| Candidate { value, added })
    }
}

impl<T, E> Candidate<Result<T, E>> {
    /// The candidate, or the error that stopped its build.
    pub(crate) fn transpose(self) -> Result<Candidate<T>, E> {
        let added = self.added;
        self.value.map(|value| Candidate { value, added })
    }
}

impl Builder<'_> {
    /// Builds a [`Candidate`].
    pub(crate) fn candidate<T>(&mut self, build: impl FnOnce(&mut Self) -> T) -> Candidate<T> {
        let mark = self.coefficients.mark();
        let value = build(self);
        let added = self.coefficients.take_since(mark);
        Candidate { value, added }
    }

    /// Keeps a candidate: its coefficients go back into the table.
    pub(crate) fn keep<T>(&mut self, chosen: Candidate<T>) -> T {
        self.coefficients.put_back(chosen.added);
        chosen.value
    }

    /// A chain's function in its closed form or as its recursive pass, the
    /// cheaper (the closed form on a tie) unless the build asks for the pass,
    /// with the note that says which was taken and what the other costs.
    pub(crate) fn closed_or_recursive(
        &mut self,
        closed: Program,
        recursive: Candidate<Program>,
        names: &FormNames,
    ) -> Built {
        let counts = [closed.count(), recursive.value.count()];
        let chosen = match self.chain_form {
            ChainForm::Recursive => 1,
            _ => cheapest(&counts, |&c| c),
        };
        let (program, taken, other, other_count) = if chosen == 1 {
            let program = self.keep(recursive);
            (program, names.recursive.0, names.closed.1, &counts[0])
        } else {
            (closed, names.closed.0, names.recursive.1, &counts[1])
        };
        let note = format!(
            "{taken} ({other} would take {})",
            cost_text(other_count, names.divisions)
        );
        Built {
            program,
            note: Some(note),
        }
    }
}

/// How a note names a function's two forms: each as the form taken, then as the
/// other one; and whether the count it states names divisions ([`cost_text`]).
pub(crate) struct FormNames {
    pub(crate) closed: (&'static str, &'static str),
    pub(crate) recursive: (&'static str, &'static str),
    pub(crate) divisions: bool,
}
