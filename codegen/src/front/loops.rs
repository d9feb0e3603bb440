//! Closed loops (`[[loop]]`) and virtual legs (`[[leg]]`).
//!
//! A loop says that a point of one body coincides with a point of another. It is
//! solved in closed form when it closes a dyad: each point is turned by one
//! dependent coordinate `φ` about a pivot that the independent coordinates
//! place, `point = pivot + R(±φ) arm`, which the normal form shows exactly
//! ([`Poly::split_by_angle`]). The two points then meet where two circles do, and
//! `near` picks one of the two intersections (the assembly mode) at the
//! picture's pose. Everything that can be decided at the text is checked here:
//! the dyad, that its ends can meet, that `near` tells the modes apart and that
//! the dyad is not stretched straight there.

use super::diag::{ErrorKind, nearest};
use super::loop_schema::{RawLeg, RawLoop, RawLoopPoint};
use super::model::{Body, DyadSide, Leg, Loop, Point};
use super::points::COM;
use super::validate::Validator;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rotation::SplitError;
use crate::algebra::symbols::{SymId, SymbolKind};
use std::f64::consts::PI;
use toml::Spanned;

/// `x` wrapped into `(−π, π]`.
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// The dyad's numbers at one configuration: pivots, arms, reaches.
struct Numbers {
    pivot: [[f64; 2]; 2],
    arm: [[f64; 2]; 2],
    reach: [f64; 2],
}

/// The dependent coordinates `(φ_a, φ_b)` of a dyad in mode `s`, or `None` when
/// its ends cannot meet. The same construction as the emitted `P_closure`
/// (`program::closure`), in `f64`.
fn solve(n: &Numbers, turn: [i8; 2], s: f64) -> Option<[f64; 2]> {
    let d = [n.pivot[1][0] - n.pivot[0][0], n.pivot[1][1] - n.pivot[0][1]];
    let d2 = d[0] * d[0] + d[1] * d[1];
    let alpha = 0.5 * (d2 + n.reach[0] - n.reach[1]);
    let h2 = n.reach[0] * d2 - alpha * alpha;
    if h2 < 0.0 || d2 == 0.0 {
        return None;
    }
    let root = h2.sqrt();
    // (P − O_a)·d², and (P − O_b)·d² = that − d²·D.
    let wa = [
        alpha * d[0] - s * root * d[1],
        alpha * d[1] + s * root * d[0],
    ];
    let wb = [wa[0] - d2 * d[0], wa[1] - d2 * d[1]];
    let angle = |arm: [f64; 2], w: [f64; 2], turn: i8| {
        let cross = arm[0] * w[1] - arm[1] * w[0];
        let dot = arm[0] * w[0] + arm[1] * w[1];
        (f64::from(turn) * cross).atan2(dot)
    };
    Some([angle(n.arm[0], wa, turn[0]), angle(n.arm[1], wb, turn[1])])
}

/// Sets the dependent coordinates in `values` (by symbol id, the others set)
/// to the loops' closure there, in each loop's assembly mode: the emitted
/// `closure` in `f64`, for the picture and the documentation. `false` when a
/// loop does not close at these values.
pub fn close_loops(m: &super::model::Model, values: &mut [f64]) -> bool {
    for l in &m.loops {
        let eval = |p: &[Poly; 2], values: &[f64]| [p[0].eval(values), p[1].eval(values)];
        let numbers = Numbers {
            pivot: [
                eval(&l.sides[0].pivot, values),
                eval(&l.sides[1].pivot, values),
            ],
            arm: [eval(&l.sides[0].arm, values), eval(&l.sides[1].arm, values)],
            reach: [l.sides[0].reach.eval(values), l.sides[1].reach.eval(values)],
        };
        let Some(angles) = solve(
            &numbers,
            [l.sides[0].turn, l.sides[1].turn],
            f64::from(l.mode),
        ) else {
            return false;
        };
        for (side, angle) in l.sides.iter().zip(angles) {
            values[side.coordinate.index()] = angle;
        }
    }
    true
}

impl Validator<'_> {
    /// Validates the `[[loop]]` tables: each closes a dyad of two of the
    /// `dependent` coordinates, every dependent coordinate in exactly one loop.
    pub(super) fn loops(
        &mut self,
        raw: &[Spanned<RawLoop>],
        bodies: &[Body],
        declared: &[String],
        dependent: &[SymId],
        pose: &[(SymId, f64)],
        dependent_span: std::ops::Range<usize>,
    ) -> Vec<Loop> {
        if raw.len() * 2 != dependent.len() {
            let span = match raw.first() {
                Some(l) if dependent.is_empty() => l.span(),
                _ => dependent_span.clone(),
            };
            self.error(
                ErrorKind::Model,
                format!(
                    "the model has {} dependent coordinate{} and {} loop{}: each loop fixes two dependent coordinates (its two equations), so there must be twice as many dependent coordinates as loops",
                    dependent.len(),
                    if dependent.len() == 1 { "" } else { "s" },
                    raw.len(),
                    if raw.len() == 1 { "" } else { "s" },
                ),
                span,
            );
            return Vec::new();
        }
        let mut out: Vec<Loop> = Vec::new();
        let mut used: Vec<SymId> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for l in raw {
            let r = l.get_ref();
            let name = r.name.get_ref().clone();
            self.check_name(&r.name, "loop");
            if names.contains(&name) {
                let span = self.content_span(&r.name);
                self.error(
                    ErrorKind::Duplicate,
                    format!("loop `{name}` is declared twice"),
                    span,
                );
                continue;
            }
            names.push(name.clone());
            let sides = [("a", &r.a), ("b", &r.b)]
                .map(|(which, p)| self.side(&name, which, p, bodies, declared, dependent));
            let [Some(a), Some(b)] = sides else { continue };
            if a.coordinate == b.coordinate {
                let q = self.symbols.name(a.coordinate).to_string();
                self.error(ErrorKind::Model, format!("loop `{name}`: both of its points are turned by `{q}`; a dyad has two links, each turned by its own dependent coordinate"), l.span());
                continue;
            }
            if let Some(&q) = [a.coordinate, b.coordinate]
                .iter()
                .find(|q| used.contains(q))
            {
                let q = self.symbols.name(q).to_string();
                self.error(ErrorKind::Model, format!("loop `{name}` is closed by `{q}`, which an earlier loop fixes already: each dependent coordinate belongs to one loop"), l.span());
                continue;
            }
            used.extend([a.coordinate, b.coordinate]);
            if let Some(mode) = self.assembly_mode(&name, r, [&a, &b], pose) {
                out.push(Loop {
                    name,
                    sides: [a, b],
                    mode,
                });
            }
        }
        out
    }

    /// One side of a loop: its point, and how one dependent coordinate turns it.
    fn side(
        &mut self,
        name: &str,
        which: &str,
        p: &Spanned<RawLoopPoint>,
        bodies: &[Body],
        declared: &[String],
        dependent: &[SymId],
    ) -> Option<DyadSide> {
        let r = p.get_ref();
        let label = format!("{name}.{which}");
        let point: Point = self.attached(&label, &r.body, &r.offset, bodies, declared)?;
        let span = p.span();
        let turning: Vec<SymId> = dependent
            .iter()
            .copied()
            .filter(|&q| point.position.iter().any(|x| x.contains(q)))
            .collect();
        let body = &r.body.get_ref();
        let [coordinate] = turning[..] else {
            let what = if turning.is_empty() {
                "no dependent coordinate moves it".to_string()
            } else {
                format!(
                    "it moves with {} dependent coordinates ({})",
                    turning.len(),
                    self.names(&turning)
                )
            };
            self.error(ErrorKind::Model, format!("loop `{name}`: point `{which}` (on `{body}`) cannot close a dyad: {what}; each point of a loop must be turned by exactly one dependent coordinate about a pivot that the independent coordinates place"), span);
            return None;
        };
        let q = self.symbols.name(coordinate).to_string();
        let refuse = |this: &mut Self, why: &str| {
            this.error(ErrorKind::Model, format!("loop `{name}`: point `{which}` (on `{body}`) is not turned by `{q}` about a fixed pivot ({why}), so the loop is not a dyad that lagrangen solves in closed form (two links, three revolute joints, meeting at the loop point)"), span.clone());
        };
        let split: std::result::Result<Vec<_>, SplitError> = point
            .position
            .iter()
            .map(|x| x.split_by_angle(coordinate))
            .collect();
        let split = match split {
            Ok(s) => s,
            Err(SplitError::Polynomial) => {
                refuse(
                    self,
                    &format!("its distance from the pivot changes with `{q}`"),
                );
                return None;
            }
            Err(SplitError::Multiple) => {
                refuse(self, &format!("it turns by a multiple of `{q}`"));
                return None;
            }
            Err(SplitError::Op(_)) => {
                self.error(
                    ErrorKind::Overflow,
                    format!("rational overflow while reading loop `{name}`"),
                    span,
                );
                return None;
            }
        };
        let [x, y] = [&split[0], &split[1]];
        let arm = [x.cos.clone(), y.cos.clone()];
        let turns = |t: i8| -> std::result::Result<bool, OpError> {
            let t = crate::algebra::rational::Rational::int(i128::from(t));
            Ok(x.sin == y.cos.scale(t.checked_neg()?)? && y.sin == x.cos.scale(t)?)
        };
        let turn = match (turns(1), turns(-1)) {
            _ if arm.iter().all(Poly::is_zero) => {
                refuse(self, "it is on the pivot");
                return None;
            }
            (Ok(true), _) => 1,
            (_, Ok(true)) => -1,
            _ => {
                refuse(self, "it does not move on a circle");
                return None;
            }
        };
        let pivot = [x.free.clone(), y.free.clone()];
        if let Some(other) = dependent
            .iter()
            .find(|&&d| pivot.iter().chain(&arm).any(|p| p.contains(d)))
        {
            let other = self.symbols.name(*other).to_string();
            refuse(
                self,
                &format!("its pivot moves with `{other}`, another dependent coordinate"),
            );
            return None;
        }
        let reach = match arm[0]
            .mul(&arm[0])
            .and_then(|xx| xx.add(&arm[1].mul(&arm[1])?))
        {
            Ok(r) => r,
            Err(_) => {
                self.error(
                    ErrorKind::Overflow,
                    format!("rational overflow while reading loop `{name}`"),
                    span,
                );
                return None;
            }
        };
        if reach
            .symbols()
            .iter()
            .any(|&s| self.symbols.get(s).kind != SymbolKind::Parameter)
        {
            refuse(
                self,
                "its distance from the pivot changes with the configuration",
            );
            return None;
        }
        Some(DyadSide {
            body: point.body.expect("a loop's point is on a body"),
            coordinate,
            point: point.position,
            pivot,
            arm,
            turn,
            reach,
        })
    }

    fn names(&self, ids: &[SymId]) -> String {
        ids.iter()
            .map(|&q| format!("`{}`", self.symbols.name(q)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The mode whose solution at the picture's pose is nearest `near`, after
    /// checking that the ends meet there and that `near` tells the two apart.
    fn assembly_mode(
        &mut self,
        name: &str,
        raw: &RawLoop,
        sides: [&DyadSide; 2],
        pose: &[(SymId, f64)],
    ) -> Option<i8> {
        let coordinates = sides.map(|s| s.coordinate);
        let mut wanted: [Option<f64>; 2] = [None, None];
        let mut ok = true;
        for (key, value) in raw.near.get_ref() {
            let span = self.content_span(key);
            let found = self.symbols.lookup(key.get_ref());
            match coordinates.iter().position(|&q| Some(q) == found) {
                Some(i) if wanted[i].is_some() => {
                    self.error(
                        ErrorKind::Duplicate,
                        format!("`{}` is given twice in `near`", key.get_ref()),
                        span,
                    );
                    ok = false;
                }
                Some(i) if value.get_ref().is_finite() => wanted[i] = Some(*value.get_ref()),
                Some(_) => {
                    self.error(
                        ErrorKind::InvalidValue,
                        format!("`near` of `{}` must be a finite number", key.get_ref()),
                        value.span(),
                    );
                    ok = false;
                }
                None => {
                    let own = self.names(&coordinates);
                    let hint = nearest(
                        key.get_ref(),
                        coordinates.iter().map(|&q| self.symbols.name(q)),
                    )
                    .map(|g| format!(" (did you mean `{g}`?)"))
                    .unwrap_or_default();
                    self.error(ErrorKind::Model, format!("`near` of loop `{name}` names `{}`, which is not one of the loop's dependent coordinates ({own}){hint}", key.get_ref()), span);
                    ok = false;
                }
            }
        }
        if ok && wanted.iter().all(Option::is_none) {
            self.error(ErrorKind::Model, format!("`near` of loop `{name}` names none of its dependent coordinates ({}): it picks the assembly mode", self.names(&coordinates)), raw.near.span());
            ok = false;
        }
        if !ok {
            return None;
        }
        let mut values = vec![0.0; self.symbols.len()];
        for &(s, v) in self.values.iter().chain(pose) {
            values[s.index()] = v;
        }
        let eval = |p: &[Poly; 2]| [p[0].eval(&values), p[1].eval(&values)];
        let numbers = Numbers {
            pivot: sides.map(|s| eval(&s.pivot)),
            arm: sides.map(|s| eval(&s.arm)),
            reach: sides.map(|s| s.reach.eval(&values)),
        };
        let at = if pose.is_empty() {
            "at q = 0 (the model has no [picture] pose)".to_string()
        } else {
            "at the [picture] pose".to_string()
        };
        let d = (numbers.pivot[1][0] - numbers.pivot[0][0])
            .hypot(numbers.pivot[1][1] - numbers.pivot[0][1]);
        let [ra, rb] = numbers.reach.map(f64::sqrt);
        let turn = sides.map(|s| s.turn);
        // In line to within rounding (the links stretched straight or folded
        // flat): singular, whichever side of zero the rounding put `h²`.
        let in_line = (d - (ra + rb)).abs() <= 1e-9 * (ra + rb)
            || (d - (ra - rb).abs()).abs() <= 1e-9 * (ra + rb);
        let solutions = if in_line {
            (None, None)
        } else {
            (solve(&numbers, turn, 1.0), solve(&numbers, turn, -1.0))
        };
        let (Some(plus), Some(minus)) = solutions else {
            if in_line {
                self.error(ErrorKind::Model, format!("loop `{name}` is singular {at}: its two links are in line (the pivots are {d:.6} apart, the links {ra:.6} and {rb:.6}), so the two assembly modes coincide and the closure has no unique derivative; pose the model where the links make an angle"), raw.a.span().start..raw.b.span().end);
                return None;
            }
            let why = if d > ra + rb {
                format!(
                    "the pivots are {d:.6} apart, more than the links reach together ({ra:.6} + {rb:.6})"
                )
            } else {
                format!(
                    "the pivots are {d:.6} apart, less than the difference of the links ({ra:.6} and {rb:.6})"
                )
            };
            self.error(
                ErrorKind::Model,
                format!("loop `{name}` cannot close {at} with the model's parameter values: {why}"),
                raw.a.span().start..raw.b.span().end,
            );
            return None;
        };
        // The dyad stretched straight (or folded flat): the two modes meet and
        // the closure's Jacobian is singular.
        let spread = [0, 1]
            .map(|i| wrap_angle(plus[i] - minus[i]).abs())
            .into_iter()
            .fold(0.0, f64::max);
        if spread < 1e-6 {
            self.error(ErrorKind::Model, format!("loop `{name}` is singular {at}: its two links are in line (the pivots are {d:.6} apart, the links {ra:.6} and {rb:.6}), so the two assembly modes coincide and the closure has no unique derivative; pose the model where the links make an angle"), raw.a.span().start..raw.b.span().end);
            return None;
        }
        let distance = |sol: [f64; 2]| -> f64 {
            (0..2)
                .filter_map(|i| wanted[i].map(|w| wrap_angle(sol[i] - w).powi(2)))
                .sum()
        };
        let (dp, dm) = (distance(plus), distance(minus));
        if (dp - dm).abs() <= 1e-9 * dp.max(dm).max(1e-12) {
            let show = |sol: [f64; 2]| {
                format!(
                    "{} = {:.4}, {} = {:.4}",
                    self.symbols.name(coordinates[0]),
                    sol[0],
                    self.symbols.name(coordinates[1]),
                    sol[1]
                )
            };
            self.error(ErrorKind::Model, format!("`near` of loop `{name}` is equally far from its two assembly modes {at} ({} and {}): move it towards the one you mean", show(plus), show(minus)), raw.near.span());
            return None;
        }
        Some(if dp < dm { 1 } else { -1 })
    }

    /// Validates the `[[leg]]` tables against the points (`com` is row 0).
    pub(super) fn legs(
        &mut self,
        raw: &[Spanned<RawLeg>],
        points: &[Point],
        declared: &[String],
    ) -> Vec<Leg> {
        let mut out: Vec<Leg> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for l in raw {
            let r = l.get_ref();
            let name = r.name.get_ref().clone();
            self.check_name(&r.name, "leg");
            if names.iter().any(|n| n.eq_ignore_ascii_case(&name)) {
                let span = self.content_span(&r.name);
                self.error(ErrorKind::Duplicate, format!("leg `{name}` is declared twice (leg names are compared without case: each becomes `P_LEG_{}`)", name.to_uppercase()), span);
                continue;
            }
            names.push(name.clone());
            let row = |this: &mut Self, end: &Spanned<String>| -> Option<usize> {
                let n = end.get_ref();
                if n == COM {
                    return Some(0);
                }
                if let Some(i) = points.iter().position(|p| p.name == *n) {
                    return Some(i + 1);
                }
                if declared.contains(n) {
                    return None; // a point with an error of its own, reported already
                }
                let span = this.content_span(end);
                let all: Vec<&str> = std::iter::once(COM)
                    .chain(points.iter().map(|p| p.name.as_str()))
                    .collect();
                let hint = match nearest(n, all.iter().copied()) {
                    Some(g) => format!(" (did you mean `{g}`?)"),
                    None => format!(" (its points: {})", all.join(", ")),
                };
                this.error(ErrorKind::UnknownSymbol, format!("leg `{name}` reaches from or to `{n}`, which is not a point of the model{hint}"), span);
                None
            };
            let (from, to) = (row(self, &r.from), row(self, &r.to));
            let (Some(from), Some(to)) = (from, to) else {
                continue;
            };
            if from == to {
                self.error(ErrorKind::Model, format!("leg `{name}` goes from `{}` to itself: a leg is the line between two points", r.from.get_ref()), l.span());
                continue;
            }
            out.push(Leg { name, from, to });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_into_the_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
    }

    /// Two unit links from pivots 1 apart meet at the apex of an equilateral
    /// triangle, above or below the line of the pivots by the mode.
    #[test]
    fn the_dyad_meets_where_the_circles_do() {
        let n = Numbers {
            pivot: [[0.0, 0.0], [1.0, 0.0]],
            arm: [[1.0, 0.0], [1.0, 0.0]],
            reach: [1.0, 1.0],
        };
        let [a, b] = solve(&n, [1, 1], 1.0).unwrap();
        assert!((a - PI / 3.0).abs() < 1e-15, "{a}");
        assert!((b - 2.0 * PI / 3.0).abs() < 1e-15, "{b}");
        let [a, b] = solve(&n, [1, -1], -1.0).unwrap();
        assert!((a + PI / 3.0).abs() < 1e-15, "{a}");
        assert!((b - 2.0 * PI / 3.0).abs() < 1e-15, "{b}");
        let far = Numbers {
            pivot: [[0.0, 0.0], [3.0, 0.0]],
            ..n
        };
        assert!(solve(&far, [1, 1], 1.0).is_none());
    }
}
