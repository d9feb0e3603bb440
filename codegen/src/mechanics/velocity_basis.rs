//! `C = H(q) · w²`: solving for `H` in a velocity basis `w`, and choosing `w`
//! when the model file declares none.
//!
//! Each `C_i` is a quadratic form in the velocities `(q̇, ṙ)` whose coefficients
//! depend on the configuration, and so is each `w_k²`; matching the coefficient of
//! every velocity product gives a linear system with a rational matrix and
//! symbolic right-hand sides. `C = H w²` exists exactly when every quadratic form
//! that `C` uses lies in the span of the squares.
//!
//! Without a declared basis the choice starts from the bodies' absolute angular
//! velocities (a chain's `C` is already of that form, and the printed equations
//! keep the appendix's shape) and adds, only if the form is still missing, first
//! coordinate velocities `v_a` and then pairwise sums `v_a + v_b`, in coordinate
//! order, each only while its square is new; then drops every added entry that is
//! not needed. The family always suffices (`v_a v_b = ½((v_a + v_b)² − v_a² − v_b²)`),
//! so every valid Lagrangian gets its `H`, and no entry of the result can be left
//! out.

use crate::algebra::linear::Span;
use crate::algebra::normal::{Func, Key, Monomial, Poly};
use crate::algebra::rational::{Overflow, Rational};
use crate::algebra::symbols::{SymId, SymbolKind};
use crate::front::diag::{Diagnostic, Error, ErrorKind};
use crate::front::model::Model;
use std::collections::{BTreeMap, BTreeSet};

/// A product of two velocities, the smaller id first (`(a, a)` is a square).
pub type Pair = (SymId, SymId);

/// How the velocity basis `w` of `C = H w²` came about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BasisChoice {
    /// Declared in the model file (`[dynamics] velocity_basis`).
    Declared,
    /// Chosen by lagrangen: the bodies' absolute angular velocities (the first
    /// `angular` entries), then entries added because `C` has the velocity
    /// products `needs`, which the squares of the angular velocities cannot produce.
    Chosen {
        /// How many entries are the bodies' angular velocities.
        angular: usize,
        /// The products of `C` that made the added entries necessary (empty when none were added).
        needs: Vec<Pair>,
    },
}

impl BasisChoice {
    /// One sentence on the choice, for the headers and the Markdown, when entries were
    /// added (`None` otherwise: the basis is then as declared or the bodies' angular
    /// velocities); `quote` formats a name or a term (backticks in Markdown).
    pub fn explanation(&self, m: &Model, quote: &dyn Fn(&str) -> String) -> Option<String> {
        let BasisChoice::Chosen { angular, needs } = self else {
            return None;
        };
        if needs.is_empty() {
            return None;
        }
        let list = |ws: &[Poly]| {
            ws.iter()
                .map(|w| quote(&w.linear_text(&m.symbols)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let (start, added) = m.velocity_basis.split_at(*angular);
        let terms: Vec<String> = needs.iter().map(|&p| quote(&product(m, p))).collect();
        let from = if start.is_empty() {
            "no body rotates, so w is".to_string()
        } else {
            format!(
                "w is the bodies' angular velocities ({}), then",
                list(start)
            )
        };
        Some(format!(
            "lagrangen chose the basis: {from} {}, added because C has {} terms, which {} cannot produce.",
            list(added),
            terms.join(", "),
            if start.is_empty() {
                "no angular velocity"
            } else {
                "the squares of the angular velocities alone"
            }
        ))
    }
}

/// `th_dot·ext_dot` or `ext_dot²`.
pub fn product(m: &Model, (a, b): Pair) -> String {
    let s = &m.symbols;
    if a == b {
        format!("{}²", s.name(a))
    } else {
        format!("{}·{}", s.name(a), s.name(b))
    }
}

/// `C_i` split by velocity product: one polynomial in the configuration per pair.
pub(crate) type Split = BTreeMap<Pair, Poly>;

fn fail(m: &Model, kind: ErrorKind, message: String) -> Error {
    Diagnostic::at(kind, message, &m.source, m.spans.velocity_basis.clone()).into()
}

fn overflow(m: &Model) -> impl Fn(Overflow) -> Error + '_ {
    move |_| {
        fail(
            m,
            ErrorKind::Overflow,
            "rational overflow while expressing C in the velocity basis".into(),
        )
    }
}

/// Splits each `C_i` by velocity product; every term must be quadratic in the velocities.
pub(crate) fn split(m: &Model, coriolis: &[Poly]) -> Result<Vec<Split>, Error> {
    let s = &m.symbols;
    let is_velocity = |x: SymId| matches!(s.get(x).kind, SymbolKind::Velocity(_));
    coriolis
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut out: BTreeMap<Pair, Vec<(Key, Rational)>> = BTreeMap::new();
            for (k, c) in p.terms() {
                let mut vel = Vec::new();
                let mut rest = Vec::new();
                for &(x, e) in &k.mono.0 {
                    if is_velocity(x) {
                        vel.extend(std::iter::repeat_n(x, e as usize));
                    } else {
                        rest.push((x, e));
                    }
                }
                if vel.len() != 2 {
                    return Err(fail(
                        m,
                        ErrorKind::Mechanics,
                        format!(
                            "the row of `{}` of C has a term of degree {} in the velocities; C = H·w² needs every term quadratic",
                            s.name(m.generalized[i]),
                            vel.len()
                        ),
                    ));
                }
                let key = Key {
                    mono: Monomial(rest.into()),
                    func: k.func,
                    angle: k.angle.clone(),
                };
                out.entry((vel[0], vel[1])).or_default().push((key, c));
            }
            out.into_iter()
                .map(|(pair, terms)| {
                    let p = Poly::from_terms(terms).map_err(|_| overflow(m)(Overflow))?;
                    Ok((pair, p))
                })
                .collect()
        })
        .collect()
}

/// A basis entry as rational coefficients over velocities.
fn coefficients(w: &Poly) -> BTreeMap<SymId, Rational> {
    w.terms()
        .map(|(k, c)| {
            debug_assert_eq!(k.func, Func::One);
            (k.mono.0[0].0, c)
        })
        .collect()
}

/// The coefficient of the product `(a, b)` in `w²`.
fn square_coefficient(w: &BTreeMap<SymId, Rational>, (a, b): Pair) -> Result<Rational, Overflow> {
    let get = |x| w.get(&x).copied().unwrap_or(Rational::ZERO);
    let prod = get(a).checked_mul(get(b))?;
    if a == b {
        Ok(prod)
    } else {
        prod.checked_mul(Rational::int(2))
    }
}

/// Why `H` could not be solved for.
pub(crate) enum Unsolved {
    /// These `(row, product)` terms of `C` are no combination of the basis squares.
    Leftover(Vec<(usize, Pair)>),
    /// Anything else (a dependent basis, an overflow), already a diagnostic.
    Error(Error),
}

/// Solves `C_i = Σ_k H_ik w_k²` exactly by Gaussian elimination; equations left
/// over after elimination must hold with zero right-hand side, or a term remains.
pub(crate) fn solve(m: &Model, basis: &[Poly], rhs: &[Split]) -> Result<Vec<Vec<Poly>>, Unsolved> {
    let err = |kind, message: String| Unsolved::Error(fail(m, kind, message));
    let ovf = |_| {
        err(
            ErrorKind::Overflow,
            "rational overflow in the velocity basis".into(),
        )
    };
    let entries = basis;
    let basis: Vec<BTreeMap<SymId, Rational>> = basis.iter().map(coefficients).collect();
    let nw = basis.len();
    let mut pairs: Vec<Pair> = Vec::new();
    for w in &basis {
        for &a in w.keys() {
            for &b in w.keys() {
                if a <= b {
                    pairs.push((a, b));
                }
            }
        }
    }
    for r in rhs {
        pairs.extend(r.keys().copied());
    }
    pairs.sort_unstable();
    pairs.dedup();

    // Rows: one equation per velocity pair; columns: H_k; right-hand sides: one per joint.
    let mut a: Vec<Vec<Rational>> = Vec::new();
    let mut b: Vec<Vec<Poly>> = Vec::new();
    for &p in &pairs {
        let row = basis
            .iter()
            .map(|w| square_coefficient(w, p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(ovf)?;
        a.push(row);
        b.push(
            rhs.iter()
                .map(|r| r.get(&p).cloned().unwrap_or_default())
                .collect(),
        );
    }
    let pscale = |p: &Poly, c| p.scale(c).map_err(|_| ovf(Overflow));
    // Rows are swapped with their velocity pair, so a leftover row names its own term.
    let mut next = 0;
    for col in 0..nw {
        let Some(pr) = (next..a.len()).find(|&r| !a[r][col].is_zero()) else {
            return Err(err(
                ErrorKind::Model,
                format!(
                    "the velocity basis is not independent: the square of `{}` is a combination of the squares of the entries before it",
                    entries[col].linear_text(&m.symbols)
                ),
            ));
        };
        a.swap(next, pr);
        b.swap(next, pr);
        pairs.swap(next, pr);
        let inv = a[next][col].recip().map_err(ovf)?;
        for x in a[next].iter_mut() {
            *x = x.checked_mul(inv).map_err(ovf)?;
        }
        for x in b[next].iter_mut() {
            *x = pscale(x, inv)?;
        }
        let (pivot_a, pivot_b) = (a[next].clone(), b[next].clone());
        for r in 0..a.len() {
            if r == next || a[r][col].is_zero() {
                continue;
            }
            let f = a[r][col];
            for (x, p) in a[r].iter_mut().zip(&pivot_a) {
                *x = f
                    .checked_mul(*p)
                    .and_then(|fp| x.checked_sub(fp))
                    .map_err(ovf)?;
            }
            for (x, p) in b[r].iter_mut().zip(&pivot_b) {
                *x = x.sub(&pscale(p, f)?).map_err(|_| ovf(Overflow))?;
            }
        }
        next += 1;
    }
    let mut leftover = Vec::new();
    for r in next..a.len() {
        for (i, rest) in b[r].iter().enumerate() {
            if !rest.is_zero() {
                leftover.push((i, pairs[r]));
            }
        }
    }
    if !leftover.is_empty() {
        leftover.sort_unstable();
        return Err(Unsolved::Leftover(leftover));
    }
    Ok((0..rhs.len())
        .map(|i| (0..nw).map(|r| b[r][i].clone()).collect())
        .collect())
}

/// The quadratic forms `C` uses: for every row and every configuration factor,
/// its coefficients over the velocity products, as vectors over `pairs`.
fn needed(rhs: &[Split], pairs: &[Pair]) -> Vec<Vec<Rational>> {
    let mut out = Vec::new();
    for row in rhs {
        let mut by_key: BTreeMap<&Key, Vec<Rational>> = BTreeMap::new();
        for (pair, poly) in row {
            let col = pairs.binary_search(pair).expect("every pair is indexed");
            for (key, c) in poly.terms() {
                by_key
                    .entry(key)
                    .or_insert_with(|| vec![Rational::ZERO; pairs.len()])[col] = c;
            }
        }
        out.extend(by_key.into_values());
    }
    out
}

/// The smallest irredundant extension of `start` (within the family of the module
/// documentation) whose squares span every quadratic form of `C`: `(kept start
/// entries, added entries)`. Start entries whose square depends on earlier ones
/// are left out.
pub(crate) fn complete(
    m: &Model,
    start: &[Poly],
    rhs: &[Split],
) -> Result<(Vec<Poly>, Vec<Poly>), Error> {
    let ovf = overflow(m);
    // The velocities C involves, in coordinate order (generalized, then prescribed).
    let mut involved: BTreeSet<SymId> = BTreeSet::new();
    for row in rhs {
        for &(a, b) in row.keys() {
            involved.insert(a);
            involved.insert(b);
        }
    }
    let s = &m.symbols;
    let order: Vec<SymId> = m
        .generalized
        .iter()
        .chain(&m.prescribed)
        .map(|&c| s.velocity(c))
        .filter(|v| involved.contains(v))
        .collect();
    let mut candidates: Vec<Poly> = order.iter().map(|&v| Poly::symbol(v)).collect();
    for (i, &a) in order.iter().enumerate() {
        for &b in &order[i + 1..] {
            candidates.push(
                Poly::symbol(a)
                    .add(&Poly::symbol(b))
                    .map_err(|_| ovf(Overflow))?,
            );
        }
    }
    // Every product any entry can produce, indexed.
    let mut pairs: BTreeSet<Pair> = rhs.iter().flat_map(|r| r.keys().copied()).collect();
    for w in start.iter().chain(&candidates) {
        let c = coefficients(w);
        for &a in c.keys() {
            for &b in c.keys() {
                if a <= b {
                    pairs.insert((a, b));
                }
            }
        }
    }
    let pairs: Vec<Pair> = pairs.into_iter().collect();
    let square = |w: &Poly| -> Result<Vec<Rational>, Overflow> {
        let c = coefficients(w);
        pairs.iter().map(|&p| square_coefficient(&c, p)).collect()
    };
    let mut need = Span::new(pairs.len());
    for v in needed(rhs, &pairs) {
        need.insert(&v).map_err(&ovf)?;
    }
    let need: Vec<Vec<Rational>> = need.basis().map(<[Rational]>::to_vec).collect();
    let covers = |span: &Span| -> Result<bool, Overflow> {
        for v in &need {
            if !span.contains(v)? {
                return Ok(false);
            }
        }
        Ok(true)
    };
    let mut span = Span::new(pairs.len());
    let mut kept = Vec::new();
    for w in start {
        if span.insert(&square(w).map_err(&ovf)?).map_err(&ovf)? {
            kept.push(w.clone());
        }
    }
    let mut added = Vec::new();
    if !covers(&span).map_err(&ovf)? {
        for c in candidates {
            if span.insert(&square(&c).map_err(&ovf)?).map_err(&ovf)? {
                added.push(c);
                if covers(&span).map_err(&ovf)? {
                    break;
                }
            }
        }
        // Drop what the others make unnecessary, the last added first.
        for i in (0..added.len()).rev() {
            let mut without = Span::new(pairs.len());
            for w in kept.iter().chain(
                added
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, w)| w),
            ) {
                without.insert(&square(w).map_err(&ovf)?).map_err(&ovf)?;
            }
            if covers(&without).map_err(&ovf)? {
                added.remove(i);
            }
        }
    }
    Ok((kept, added))
}

/// The basis `w`, how it came about, and `H` (`nq × nw`) with `C = H w²`.
pub(crate) type Expressed = (Vec<Poly>, BasisChoice, Vec<Vec<Poly>>);

/// `H` for a model's `C`: in the declared basis (an error that names the missing
/// terms and suggests entries when it cannot express `C`), or in the basis chosen
/// as the module documentation says. Returns the basis with `H`.
pub(crate) fn express(m: &Model, coriolis: &[Poly]) -> Result<Expressed, Error> {
    let rhs = split(m, coriolis)?;
    if m.velocity_basis_declared {
        return match solve(m, &m.velocity_basis, &rhs) {
            Ok(h) => Ok((m.velocity_basis.clone(), BasisChoice::Declared, h)),
            Err(Unsolved::Error(e)) => Err(e),
            Err(Unsolved::Leftover(terms)) => {
                let (_, suggest) = complete(m, &m.velocity_basis, &rhs)?;
                Err(not_expressible(m, &terms, &suggest))
            }
        };
    }
    let (kept, added) = complete(m, &m.velocity_basis, &rhs)?;
    // The products that the angular velocities alone leave over, for the explanation.
    let needs = if added.is_empty() {
        Vec::new()
    } else {
        match solve(m, &kept, &rhs) {
            Err(Unsolved::Leftover(terms)) => {
                let mut p: Vec<Pair> = terms.into_iter().map(|(_, p)| p).collect();
                p.sort_unstable();
                p.dedup();
                p
            }
            _ => Vec::new(),
        }
    };
    let angular = kept.len();
    let basis: Vec<Poly> = kept.into_iter().chain(added).collect();
    match solve(m, &basis, &rhs) {
        Ok(h) => Ok((basis, BasisChoice::Chosen { angular, needs }, h)),
        Err(Unsolved::Error(e)) => Err(e),
        Err(Unsolved::Leftover(_)) => unreachable!("the chosen basis spans every form of C"),
    }
}

fn not_expressible(m: &Model, terms: &[(usize, Pair)], suggest: &[Poly]) -> Error {
    let s = &m.symbols;
    let mut products: Vec<Pair> = terms.iter().map(|&(_, p)| p).collect();
    products.sort_unstable();
    products.dedup();
    let mut rows: Vec<usize> = terms.iter().map(|&(i, _)| i).collect();
    rows.sort_unstable();
    rows.dedup();
    const SHOWN: usize = 6;
    let mut listed: Vec<String> = products
        .iter()
        .take(SHOWN)
        .map(|&p| format!("`{}`", product(m, p)))
        .collect();
    if products.len() > SHOWN {
        listed.push(format!("{} more", products.len() - SHOWN));
    }
    let rows: Vec<String> = rows
        .iter()
        .map(|&i| format!("`{}`", s.name(m.generalized[i])))
        .collect();
    let (them, are) = if products.len() == 1 {
        ("term", "is")
    } else {
        ("terms", "are")
    };
    let listed = format!(
        "its {} {them} (in the {} of {}) {are}",
        listed.join(", "),
        if rows.len() == 1 { "row" } else { "rows" },
        rows.join(", ")
    );
    let add: Vec<String> = suggest
        .iter()
        .map(|w| format!("\"{}\"", w.linear_text(s)))
        .collect();
    Error::from(
        Diagnostic::at(
            ErrorKind::Mechanics,
            format!(
                "C is not of the form H·w² in the declared velocity basis: {listed} no combination of the squares of its entries"
            ),
            &m.source,
            m.spans.velocity_basis.clone(),
        )
        .with_help(format!(
            "add {} to `velocity_basis`, or leave `velocity_basis` out and lagrangen chooses a basis that works",
            add.join(", ")
        )),
    )
}
