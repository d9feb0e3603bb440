//! Deriving in the velocity basis: when the basis `w = B_q q̇ + B_r ṙ` is the time
//! derivative of a linear change of coordinates `φ = B_q q + B_r r` (a chain's
//! absolute angles), the bodies are rewritten in `φ`, Euler–Lagrange runs there,
//! and the result is mapped back exactly:
//!
//! ```text
//! M = B_qᵀ M̃ B_q,   H = B_qᵀ H̃,   G = B_qᵀ G̃ (+ B_qᵀ M̃ B_r for r̈ inputs),   C = H w²
//! ```
//!
//! In `φ` the kinetic energy of a chain has one term per pair of links instead of
//! one per pair of joint-velocity products, so this is much cheaper; the result
//! is the same normal form as the derivation in the model's coordinates (tested).

use crate::algebra::normal::{Angle, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{Role, SymId, SymbolKind};
use crate::front::model::{Body, Model};
use crate::mechanics::lagrange::{Parts, check_shape, lagrangian_parts};
use std::collections::HashMap;

/// The change of coordinates, with integer matrices so angles stay integer.
struct Change {
    /// `B_q` (`nq × nq`) and `B_r` (`nq × nr`), and `B_q⁻¹`.
    bq: Vec<Vec<Rational>>,
    br: Vec<Vec<Rational>>,
    binv: Vec<Vec<Rational>>,
    /// The new coordinates `φ`, in the extended symbol table.
    phi: Vec<SymId>,
}

/// A rational matrix, row by row.
pub(crate) type Matrix = Vec<Vec<Rational>>;

/// `(B_q, B_r)` with `w = B_q q̇ + B_r ṙ` for the model's velocity basis, when it
/// has one entry per generalized coordinate.
pub(crate) fn basis_matrices(m: &Model) -> Option<(Matrix, Matrix)> {
    let (nq, nr) = (m.generalized.len(), m.prescribed.len());
    if m.velocity_basis.len() != nq {
        return None;
    }
    let mut bq = vec![vec![Rational::ZERO; nq]; nq];
    let mut br = vec![vec![Rational::ZERO; nr]; nq];
    for (k, w) in m.velocity_basis.iter().enumerate() {
        for (key, c) in w.terms() {
            let SymbolKind::Velocity(coord) = m.symbols.get(key.mono.0[0].0).kind else {
                return None;
            };
            match m.generalized.iter().position(|&x| x == coord) {
                Some(j) => bq[k][j] = c,
                None => br[k][m.prescribed.iter().position(|&x| x == coord)?] = c,
            }
        }
    }
    Some((bq, br))
}

/// What the basis route derives: `G` in the model's coordinates, and `M̃`, `G̃`,
/// `H̃` in the basis (angles in the model's coordinates); `M` and `H` are mapped
/// back on demand by [`to_model_coordinates`].
pub(crate) struct Derived {
    pub input_matrix: Vec<Vec<Poly>>,
    pub in_basis: [Vec<Vec<Poly>>; 3],
}

/// `M` and `H` in the model's coordinates.
#[derive(Clone, Debug)]
pub(crate) struct Joint {
    pub(crate) mass_matrix: Vec<Vec<Poly>>,
    pub(crate) centrifugal: Vec<Vec<Poly>>,
}

/// `Σ_a B_q[a][i] X[a][col]`: the transpose of the basis map applied to rows.
/// Each sum of many entries is one `Poly::sum` (one sort), not a chain of merges
/// into a growing polynomial: O(terms · log) instead of O(N · terms).
fn transposed_rows(bq: &Matrix, x: &[Vec<Poly>], i: usize, col: usize) -> Result<Poly, OpError> {
    let parts = (0..bq.len())
        .filter(|&a| !bq[a][i].is_zero())
        .map(|a| x[a][col].scale(bq[a][i]))
        .collect::<Result<Vec<_>, _>>()?;
    Poly::sum(parts)
}

/// `M = B_qᵀ M̃ B_q` and `H = B_qᵀ H̃` in the model's coordinates, from `M̃`, `H̃`
/// whose angles are in the model's coordinates already.
pub(crate) fn to_model_coordinates(
    m: &Model,
    mt: &[Vec<Poly>],
    ht: &[Vec<Poly>],
) -> Result<Joint, OpError> {
    let nq = m.generalized.len();
    let (bq, _) = basis_matrices(m).expect("derived in the basis, so it has one");
    let bt_rows = |x: &[Vec<Poly>], i, col| transposed_rows(&bq, x, i, col);
    // M = B_qᵀ (M̃ B_q).
    let mtb: Vec<Vec<Poly>> = (0..nq)
        .map(|a| {
            (0..nq)
                .map(|j| {
                    let parts = (0..nq)
                        .filter(|&b| !bq[b][j].is_zero())
                        .map(|b| mt[a][b].scale(bq[b][j]))
                        .collect::<Result<Vec<_>, _>>()?;
                    Poly::sum(parts)
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    let mass_matrix = (0..nq)
        .map(|i| (0..nq).map(|j| bt_rows(&mtb, i, j)).collect())
        .collect::<Result<_, _>>()?;
    let nw = ht.first().map_or(0, Vec::len);
    let centrifugal = (0..nq)
        .map(|i| (0..nw).map(|k| bt_rows(ht, i, k)).collect())
        .collect::<Result<_, _>>()?;
    Ok(Joint {
        mass_matrix,
        centrifugal,
    })
}

/// The dynamics derived in the basis and mapped back, or `None` when the basis is not
/// such a change of coordinates or anything on this route fails (the caller
/// then derives in the model's coordinates, which reports errors by name).
pub(crate) fn derive(m: &Model) -> Option<Derived> {
    let nq = m.generalized.len();
    let (bq, br) = basis_matrices(m)?;
    if bq.iter().chain(&br).flatten().any(|c| !c.is_integer()) {
        return None;
    }
    // A prescribed acceleration the basis involves must be an input, or its
    // contribution M̃ B_r r̈ would have nowhere to go (the model's coordinates then
    // report the missing input).
    for (l, &r) in m.prescribed.iter().enumerate() {
        if (0..nq).any(|k| !br[k][l].is_zero()) && !m.inputs.contains(&m.symbols.acceleration(r)) {
            return None;
        }
    }
    let binv = crate::algebra::linear::invert(&bq)?;
    if binv.iter().flatten().any(|c| !c.is_integer()) {
        return None;
    }
    // Coordinates may only appear inside sin/cos of the bodies' positions.
    let coordinate = |s: SymId| matches!(m.symbols.get(s).kind, SymbolKind::Coordinate(_));
    if m.bodies.iter().any(|b| {
        b.position.iter().any(|p| {
            p.terms()
                .any(|(k, _)| k.mono.0.iter().any(|&(s, _)| coordinate(s)))
        })
    }) {
        return None;
    }

    let mut symbols = m.symbols.clone();
    let phi: Vec<SymId> = (1..=nq)
        .map(|k| {
            symbols
                .add_coordinate(&format!("φ{k}"), Role::Generalized)
                .ok()
        })
        .collect::<Option<_>>()?;
    let change = Change { bq, br, binv, phi };

    // The bodies in φ.
    let to_phi = |a: &Angle| change.to_phi(m, a);
    let mut linear: HashMap<SymId, Poly> = HashMap::new();
    for (j, &q) in m.generalized.iter().enumerate() {
        // q_j = Σ_k B_q⁻¹[j][k] (φ_k − Σ_l B_r[k][l] r_l)
        let mut p = Poly::zero();
        for k in 0..nq {
            let c = change.binv[j][k];
            if c.is_zero() {
                continue;
            }
            p = p.add(&Poly::symbol(change.phi[k]).scale(c).ok()?).ok()?;
            for (l, &r) in m.prescribed.iter().enumerate() {
                p = p
                    .sub(
                        &Poly::symbol(r)
                            .scale(c.checked_mul(change.br[k][l]).ok()?)
                            .ok()?,
                    )
                    .ok()?;
            }
        }
        linear.insert(q, p);
    }
    let mut bodies = Vec::new();
    for b in &m.bodies {
        let [x, y] = &b.position;
        bodies.push(Body {
            name: b.name.clone(),
            mass: b.mass.clone(),
            inertia: b.inertia.clone(),
            angle: b
                .angle
                .substitute(&linear)
                .ok()?
                .map_angles(&to_phi)
                .ok()??,
            position: [x.map_angles(&to_phi).ok()??, y.map_angles(&to_phi).ok()??],
            // The basis route reads positions only; the frame is the model's.
            origin: b.origin.clone(),
        });
    }
    let transformed = Model {
        symbols: symbols.clone(),
        generalized: change.phi.clone(),
        velocity_basis: change
            .phi
            .iter()
            .map(|&p| Poly::symbol(symbols.velocity(p)))
            .collect(),
        bodies,
        chain: None,
        ..m.clone()
    };
    // A chain in its absolute angles: M, C, G from the Jacobians, with no
    // expansion of the Lagrangian (the same normal form, tested).
    let parts = match super::jacobian::parts(&transformed) {
        Some(p) => p,
        None => lagrangian_parts(&transformed).ok()?,
    };
    // The shape is checked in φ, where it is equivalent; any failure falls back
    // to the model's coordinates, which name the problem.
    check_shape(&transformed, &parts).ok()?;
    let rhs = crate::mechanics::velocity_basis::split(&transformed, &parts.coriolis).ok()?;
    let h =
        crate::mechanics::velocity_basis::solve(&transformed, &transformed.velocity_basis, &rhs)
            .ok()?;
    change.back(m, parts, h).ok()
}

impl Change {
    /// An angle over (q, r) as an angle over (φ, r); `None` if not integer.
    fn to_phi(&self, m: &Model, a: &Angle) -> Option<Angle> {
        let nq = self.phi.len();
        let mut out: Vec<(SymId, i64)> = Vec::new();
        let coef = |s: SymId| a.coefficient(s);
        for k in 0..nq {
            let mut c = Rational::ZERO;
            for (j, &q) in m.generalized.iter().enumerate() {
                c = c
                    .checked_add(
                        Rational::int(coef(q).into())
                            .checked_mul(self.binv[j][k])
                            .ok()?,
                    )
                    .ok()?;
            }
            push(&mut out, self.phi[k], c)?;
        }
        for (l, &r) in m.prescribed.iter().enumerate() {
            let mut c = Rational::int(coef(r).into());
            for (j, &q) in m.generalized.iter().enumerate() {
                for k in 0..nq {
                    let t = Rational::int(coef(q).into())
                        .checked_mul(self.binv[j][k])
                        .ok()?
                        .checked_mul(self.br[k][l])
                        .ok()?;
                    c = c.checked_sub(t).ok()?;
                }
            }
            push(&mut out, r, c)?;
        }
        out.sort_unstable();
        Some(Angle(out.into()))
    }

    /// An angle over (φ, r) back over (q, r), in integer arithmetic (`B` is integer).
    fn back_from_phi(&self, m: &Model, a: &Angle) -> Option<Angle> {
        let int = |c: Rational| i64::try_from(c.numer()).ok();
        let mut out: Vec<(SymId, i64)> = Vec::new();
        let phi: Vec<(usize, i64)> = self
            .phi
            .iter()
            .enumerate()
            .map(|(k, &p)| (k, a.coefficient(p)))
            .filter(|&(_, n)| n != 0)
            .collect();
        for (j, &q) in m.generalized.iter().enumerate() {
            let mut c: i64 = 0;
            for &(k, n) in &phi {
                c = c.checked_add(n.checked_mul(int(self.bq[k][j])?)?)?;
            }
            if c != 0 {
                out.push((q, c));
            }
        }
        for (l, &r) in m.prescribed.iter().enumerate() {
            let mut c = a.coefficient(r);
            for &(k, n) in &phi {
                c = c.checked_add(n.checked_mul(int(self.br[k][l])?)?)?;
            }
            if c != 0 {
                out.push((r, c));
            }
        }
        out.sort_unstable();
        Some(Angle(out.into()))
    }

    /// Maps the parts derived in φ to the model's coordinates' angles, and `G` back.
    fn back(&self, m: &Model, p: Parts, h: Vec<Vec<Poly>>) -> Result<Derived, OpError> {
        let nq = self.phi.len();
        // The same few angles recur in thousands of terms.
        let memo: std::cell::RefCell<rustc_hash::FxHashMap<Angle, Option<Angle>>> =
            Default::default();
        let from_phi = |a: &Angle| {
            if let Some(x) = memo.borrow().get(a) {
                return x.clone();
            }
            let x = self.back_from_phi(m, a);
            memo.borrow_mut().insert(a.clone(), x.clone());
            x
        };
        let map = |x: &Poly| -> Result<Poly, OpError> {
            x.map_angles(&from_phi)?.ok_or(OpError::Overflow)
        };
        let map_matrix = |x: &[Vec<Poly>]| -> Result<Vec<Vec<Poly>>, OpError> {
            x.iter().map(|row| row.iter().map(map).collect()).collect()
        };
        let (mt, gt, ht) = (
            map_matrix(&p.mass_matrix)?,
            map_matrix(&p.input_matrix)?,
            map_matrix(&h)?,
        );
        let bt_rows = |x: &[Vec<Poly>], i, col| transposed_rows(&self.bq, x, i, col);
        let na = m.inputs.len();
        let mut input_matrix = vec![vec![Poly::zero(); na]; nq];
        for (c, &input) in m.inputs.iter().enumerate() {
            // A prescribed acceleration enters through φ̈ = B_q q̈ + B_r r̈ as well.
            let prescribed = m
                .prescribed
                .iter()
                .position(|&r| m.symbols.acceleration(r) == input);
            let mut column: Vec<Vec<Poly>> = gt.iter().map(|row| vec![row[c].clone()]).collect();
            if let Some(l) = prescribed {
                for (entry, mt_row) in column.iter_mut().zip(&mt) {
                    for (coef, x) in self.br.iter().map(|row| row[l]).zip(mt_row) {
                        if !coef.is_zero() {
                            entry[0] = entry[0].add(&x.scale(coef)?)?;
                        }
                    }
                }
            }
            for (i, row) in input_matrix.iter_mut().enumerate() {
                row[c] = bt_rows(&column, i, 0)?;
            }
        }
        Ok(Derived {
            input_matrix,
            in_basis: [mt, gt, ht],
        })
    }
}

/// Appends `(s, c)` to an angle when `c` is a non-zero integer; `None` if it is
/// not an integer or too large.
fn push(out: &mut Vec<(SymId, i64)>, s: SymId, c: Rational) -> Option<()> {
    if !c.is_integer() {
        return None;
    }
    let n = i64::try_from(c.numer()).ok()?;
    if n != 0 {
        out.push((s, n));
    }
    Some(())
}
