//! A picture of the model as standalone SVG 1.1 (`generated/<model>.svg`,
//! `lagrangen generate --svg`): the bodies at the model's `[picture] pose`
//! (coordinates it does not list are 0), evaluated from the normal form at the
//! model's parameter values, drawn through the crate's small SVG scene (`emit/svg.rs`).
//!
//! What it draws, all of it read off the model:
//!
//! - the base frame's axes at the origin, and the field's direction as gravity
//!   (`−(a1, a2)` with `a2 = +g`: down);
//! - a chain link as a line from its joint to the next joint on its axis (the last
//!   link to its centre of mass); an explicit body whose centre of mass is
//!   `a + d (−sin θ, cos θ)` the same way from `a` (a pendulum's pivot), any other
//!   as a disc with a spoke along its frame's `y` axis; every centre of mass as the
//!   quartered-circle symbol;
//! - every angle coordinate as an arc where the body is drawn from, from the
//!   direction it is measured from (the upward vertical, or the body whose angle
//!   differs from this one's by that coordinate, as in a chain; a prescribed base
//!   angle first) to the body's axis, with an arrowhead at the end that the
//!   coordinate's positive sense turns towards (counter-clockwise for `+th`); an
//!   angle near zero shows that sense over a fixed sweep;
//! - every other coordinate as an arrow along the motion it gives a body;
//! - `com` and the declared points, labelled, and a caption with the pose.

use crate::algebra::normal::{Angle, Func, Key, Poly, as_angle};
use crate::algebra::symbols::SymId;
use crate::emit::provenance::Provenance;
use crate::emit::svg::{P, Scene, num};
use crate::front::model::Model;
use crate::front::points::COM;
use marks::{Style, angle_arc, axis, com_symbol};
use std::f64::consts::FRAC_PI_4;

mod marks;

/// Pixels that the larger side of the mechanism spans.
const SPAN: f64 = 420.0;
/// The radius of the first angle arc at a vertex, and the step to the next one.
const ARC_RADIUS: f64 = 28.0;
const ARC_STEP: f64 = 14.0;
/// An angle smaller than this (radians) is drawn as its positive sense only: an
/// arc of [`SENSE_SWEEP`] from the reference.
const SMALL_ANGLE: f64 = 0.2;
const SENSE_SWEEP: f64 = 0.7;
/// The shortest arc drawn, in pixels: a smaller angle's arc is drawn further out.
const MIN_ARC_LENGTH: f64 = 24.0;
/// The radius of an explicit body's disc.
const BODY_RADIUS: f64 = 12.0;
/// The radii of a body's and of the whole robot's centre-of-mass symbols.
const COM_RADIUS: f64 = 5.0;
const ROBOT_COM_RADIUS: f64 = 7.5;
/// The caption's font size.
const CAPTION_FONT: f64 = 11.0;

/// Eight directions around a point, starting at `first` (radians from the
/// page's right, counter-clockwise) and going round.
fn around(first: f64) -> Vec<P> {
    (0..8)
        .map(|i| {
            let t = first + f64::from(i) * FRAC_PI_4;
            P::new(t.cos(), -t.sin())
        })
        .collect()
}

/// The values of every symbol at the picture's pose: the model's parameter values,
/// the pose's coordinates (others 0), and `1 / Σ m`.
pub fn pose_values(m: &Model) -> Vec<f64> {
    let mut values = vec![0.0; m.symbols.len()];
    for p in &m.parameters {
        values[p.symbol.index()] = p.value;
    }
    for &(s, v) in &m.picture_pose {
        values[s.index()] = v;
    }
    // The front end checked that the loops close at the pose.
    crate::front::loops::close_loops(m, &mut values);
    let total: f64 = m.bodies.iter().map(|b| b.mass.eval(&values)).sum();
    values[m.inverse_mass.index()] = 1.0 / total;
    values
}

/// Renders `generated/<model>.svg`.
pub fn render(m: &Model, provenance: &Provenance) -> String {
    let mut p = Picture::new(m);
    p.bodies();
    p.angles();
    p.other_coordinates();
    p.points();
    p.frame();
    p.field();
    p.scene.place_labels();
    p.caption();
    let title = format!("{}: {}", m.name, m.title);
    let desc = "The model drawn by lagrangen at its [picture] pose: its bodies and centres of mass, each coordinate with an arrowhead at its positive sense, the named points, the base frame and gravity.";
    p.scene.write(&provenance.lines(), &title, desc)
}

/// A picture being drawn.
struct Picture<'m> {
    m: &'m Model,
    /// Every symbol's value at the pose ([`pose_values`]).
    values: Vec<f64>,
    /// Pixels per model unit.
    scale: f64,
    scene: Scene,
    /// Each body's angle as an integer combination of coordinates, if it is one.
    angles: Vec<Option<Angle>>,
    /// Where each body is drawn from: a chain link's joint, an explicit body's
    /// pivot, or none (a disc at its centre of mass).
    bases: Vec<Option<[Poly; 2]>>,
    /// Where each body's angles are drawn: its base, or its centre of mass.
    vertices: Vec<P>,
    /// How long each body's line is drawn on the page (0 for a disc).
    lengths: Vec<f64>,
    /// The coordinates drawn so far.
    drawn: Vec<SymId>,
    /// The arcs drawn at each vertex so far, so that the next one goes further out.
    arcs_at: Vec<(P, usize)>,
    /// How far the arcs at the origin reach, for the base frame's axes.
    origin_radius: f64,
}

impl<'m> Picture<'m> {
    fn new(m: &'m Model) -> Picture<'m> {
        let values = pose_values(m);
        let at = |p: &[Poly; 2]| (p[0].eval(&values), p[1].eval(&values));
        // The mechanism's extent in model units sets the scale.
        let mut extent: Vec<(f64, f64)> = vec![(0.0, 0.0), at(&m.com)];
        for b in &m.bodies {
            extent.push(at(&b.origin));
            extent.push(at(&b.position));
        }
        extent.extend(m.points.iter().map(|p| at(&p.position)));
        let (lo_x, hi_x, lo_y, hi_y) = extent.iter().fold(
            (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
            |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
        );
        let size = (hi_x - lo_x).max(hi_y - lo_y);
        let angles: Vec<Option<Angle>> = m
            .bodies
            .iter()
            .map(|b| as_angle(&b.angle, &m.symbols))
            .collect();
        let bases = m
            .bodies
            .iter()
            .zip(&angles)
            .map(|(b, a)| {
                if b.origin != b.position {
                    Some(b.origin.clone())
                } else {
                    a.as_ref().and_then(|a| pivot(&b.position, a))
                }
            })
            .collect();
        Picture {
            m,
            values,
            scale: if size > 1e-9 { SPAN / size } else { 1.0 },
            scene: Scene::default(),
            angles,
            bases,
            vertices: Vec::new(),
            lengths: Vec::new(),
            drawn: Vec::new(),
            arcs_at: Vec::new(),
            origin_radius: 0.0,
        }
    }

    /// A point of the model on the page: scaled, with `y` up.
    fn page(&self, p: &[Poly; 2]) -> P {
        P::new(
            p[0].eval(&self.values) * self.scale,
            -p[1].eval(&self.values) * self.scale,
        )
    }

    /// Each body: a link from its base to the next body's base on its axis (or to
    /// its centre of mass, if that is farther), or a disc; its centre of mass.
    fn bodies(&mut self) {
        for (i, b) in self.m.bodies.iter().enumerate() {
            let c = self.page(&b.position);
            let Some(base) = &self.bases[i] else {
                self.vertices.push(c);
                self.lengths.push(0.0);
                let spoke = c.add(axis(b.angle.eval(&self.values)).scale(BODY_RADIUS));
                self.scene
                    .circle(2, Style::BodyDisc.paint(), c, BODY_RADIUS);
                self.scene.line(3, Style::BodyAxis.paint(), c, spoke, 1.5);
                let label = Style::BodyLabel.paint();
                self.scene
                    .label(&b.name, label, c, BODY_RADIUS + 3.0, around(-FRAC_PI_4));
                com_symbol(&mut self.scene, c, COM_RADIUS, Style::Com);
                continue;
            };
            let o = self.page(base);
            self.vertices.push(o);
            let next = self.angles[i].as_ref().and_then(|a| {
                self.bases[i + 1..]
                    .iter()
                    .flatten()
                    .find(|n| along_axis(base, n, a, &self.values))
            });
            let mut end = match next.map(|n| self.page(n)) {
                Some(n) if n.sub(o).len() > c.sub(o).len() => n,
                _ => c,
            };
            // Without a chain's order (explicit bodies of a loop's tree), the link
            // reaches to the farthest other base on its axis beyond its centre of mass.
            if !self.m.loops.is_empty() {
                for n in self
                    .bases
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .filter_map(|(_, n)| n.as_ref())
                {
                    let p = self.page(n);
                    let (to_c, to_p) = (c.sub(o), p.sub(o));
                    let across = to_c.x * to_p.y - to_c.y * to_p.x;
                    let beyond = to_c.x * to_p.x + to_c.y * to_p.y > 0.0;
                    if beyond
                        && across.abs() <= 1e-6 * to_c.len() * to_p.len()
                        && to_p.len() > end.sub(o).len()
                    {
                        end = p;
                    }
                }
            }
            // A loop's link reaches to the loop point, where the two sides meet.
            for side in self
                .m
                .loops
                .iter()
                .flat_map(|l| &l.sides)
                .filter(|s| s.body == i)
            {
                let p = self.page(&side.point);
                if p.sub(o).len() > end.sub(o).len() {
                    end = p;
                }
            }
            self.lengths.push(end.sub(o).len());
            self.scene.line(2, Style::Link.paint(), o, end, 5.0);
            self.scene.circle(4, Style::Joint.paint(), o, 3.5);
            // Beside the link, as near its middle as there is room.
            let d = end.sub(o).unit();
            let spots = [0.5, 0.35, 0.65]
                .iter()
                .flat_map(|&f| {
                    let at = o.add(end.sub(o).scale(f));
                    [(at, d.perp()), (at, d.perp().scale(-1.0))]
                })
                .collect();
            self.scene
                .label_at(&b.name, Style::BodyLabel.paint(), 5.0, spots);
            com_symbol(&mut self.scene, c, COM_RADIUS, Style::Com);
        }
    }

    /// Each body's angle from the direction it is measured from: of the upward
    /// vertical, the bodies before it and the steps drawn so far, the one whose
    /// difference has the fewest coordinates (the vertical on a tie, else the
    /// latest), one arc per coordinate of the difference.
    fn angles(&mut self) {
        let mut references: Vec<Angle> = vec![Angle::default()];
        for i in 0..self.m.bodies.len() {
            let Some(theta) = self.angles[i].clone() else {
                continue;
            };
            let mut best: Option<(i64, Angle)> = None;
            for r in &references {
                let Ok(diff) = theta.combine(r, -1) else {
                    continue;
                };
                let cost = diff.0.iter().map(|&(_, n)| n.abs()).sum();
                if best
                    .as_ref()
                    .is_none_or(|(c, _)| cost < *c || (cost == *c && !r.is_zero()))
                {
                    best = Some((cost, diff));
                }
            }
            if let Some((_, diff)) = best.filter(|(_, d)| !d.is_zero()) {
                let reference = theta.combine(&diff, -1).unwrap_or_default();
                references.extend(self.angle(i, reference, &diff));
            }
            references.push(theta);
        }
    }

    /// The arcs of body `i`'s angle `reference + diff`, at its vertex: a prescribed
    /// coordinate (a base angle) first, then in the model's order; returns the
    /// directions between the steps.
    fn angle(&mut self, i: usize, reference: Angle, diff: &Angle) -> Vec<Angle> {
        let m = self.m;
        let vertex = self.vertices[i];
        let at_origin = vertex.len() < 0.5;
        let mut terms: Vec<(SymId, i64)> = diff.0.iter().copied().collect();
        terms.sort_by_key(|&(s, _)| match m.prescribed.iter().position(|&x| x == s) {
            Some(k) => (0, k),
            None => (1, m.generalized.iter().position(|&x| x == s).unwrap_or(0)),
        });
        let mut current = angle_value(&reference, &self.values);
        let mut symbolic = reference;
        let mut steps = Vec::new();
        for (k, &(s, n)) in terms.iter().enumerate() {
            let slot = match self
                .arcs_at
                .iter_mut()
                .find(|(p, _)| p.sub(vertex).len() < 0.5)
            {
                Some((_, count)) => {
                    *count += 1;
                    *count - 1
                }
                None => {
                    self.arcs_at.push((vertex, 1));
                    0
                }
            };
            let sweep = n as f64 * self.values[s.index()];
            let sense = n.signum() as f64;
            let shown = if sweep.abs() < SMALL_ANGLE {
                sense * SENSE_SWEEP
            } else {
                sweep
            };
            let mut radius = ARC_RADIUS + ARC_STEP * slot as f64;
            if self.bases[i].is_none() {
                radius += BODY_RADIUS - 6.0;
            }
            let radius = radius.max((MIN_ARC_LENGTH / shown.abs()).min(2.5 * radius));
            if at_origin {
                self.origin_radius = self.origin_radius.max(radius);
            }
            // The reference, dashed; at the origin the y axis shows the vertical.
            if k == 0 && !(at_origin && symbolic.is_zero()) {
                let end = vertex.add(axis(current).scale(radius + 10.0));
                self.scene
                    .line(1, Style::Reference.paint(), vertex, end, 1.0);
            }
            let (t0, t1) = if shown > 0.0 {
                (current, current + shown)
            } else {
                (current + shown, current)
            };
            let label = (!self.drawn.contains(&s)).then(|| match n {
                1 => m.symbols.name(s).to_string(),
                -1 => format!("-{}", m.symbols.name(s)),
                _ => format!("{n}*{}", m.symbols.name(s)),
            });
            self.drawn.push(s);
            angle_arc(&mut self.scene, vertex, radius, (t0, t1), sense, label);
            current += sweep;
            symbolic = symbolic.combine(&Angle::of(s), n).unwrap_or_default();
            // The direction reached: a step towards the body's axis, dashed, or
            // the axis itself where the body's own line is too short to show it.
            let end = vertex.add(axis(current).scale(radius + 10.0));
            if k + 1 < terms.len() {
                self.scene
                    .line(1, Style::Reference.paint(), vertex, end, 1.0);
                steps.push(symbolic.clone());
            } else if self.lengths[i] < radius + 10.0 {
                self.scene
                    .line(1, Style::BodyAxis.paint(), vertex, end, 1.0);
            }
        }
        steps
    }

    /// Every coordinate no angle shows (a cart's position, a telescope's length):
    /// an arrow along the motion it gives the first body it moves.
    fn other_coordinates(&mut self) {
        let m = self.m;
        for &s in m.generalized.iter().chain(&m.prescribed) {
            if self.drawn.contains(&s) {
                continue;
            }
            let moved = m.bodies.iter().zip(&self.bases).find_map(|(b, base)| {
                let dx = b.position[0].diff(s).ok()?.eval(&self.values);
                let dy = b.position[1].diff(s).ok()?.eval(&self.values);
                let d = P::new(dx, -dy);
                (d.len() > 1e-12).then(|| (self.page(&b.position), d.unit(), base.is_none()))
            });
            let Some((from, d, disc)) = moved else {
                continue;
            };
            // Beside the body, so that it does not hide the base frame's axes.
            let offset = if disc { BODY_RADIUS + 8.0 } else { 10.0 };
            let start = from.add(d.perp().scale(-offset));
            let tip = start.add(d.scale(40.0));
            self.scene.arrow(6, Style::Motion.paint(), start, tip);
            let directions = vec![d, d.perp().scale(-1.0), d.perp()];
            let label = Style::CoordinateLabel.paint();
            self.scene
                .label(m.symbols.name(s), label, tip, 3.0, directions);
            self.drawn.push(s);
        }
    }

    /// The whole robot's centre of mass and the declared points, labelled.
    fn points(&mut self) {
        let com = self.page(&self.m.com);
        com_symbol(&mut self.scene, com, ROBOT_COM_RADIUS, Style::RobotCom);
        let label = Style::PointLabel.paint();
        self.scene
            .label(COM, label, com, ROBOT_COM_RADIUS + 2.0, around(0.0));
        for p in &self.m.points {
            let c = self.page(&p.position);
            self.scene.circle(6, Style::Point.paint(), c, 4.0);
            self.scene.label(&p.name, label, c, 5.0, around(FRAC_PI_4));
        }
    }

    /// The base frame's axes at the origin, past the arcs drawn there.
    fn frame(&mut self) {
        let reach = (self.origin_radius + 14.0).max(32.0);
        let (origin, x, y) = (P::new(0.0, 0.0), P::new(reach, 0.0), P::new(0.0, -reach));
        let (right, up) = (P::new(1.0, 0.0), P::new(0.0, -1.0));
        let paint = Style::Frame.paint();
        self.scene.arrow(0, paint, origin, x);
        self.scene.arrow(0, paint, origin, y);
        let label = Style::FrameLabel.paint();
        self.scene
            .label("x", label, x, 3.0, vec![right, up.scale(-1.0), up]);
        self.scene
            .label("y", label, y, 3.0, vec![up, right, right.scale(-1.0)]);
    }

    /// The field as gravity, `−(a1, a2)` with `a2 = +g`: an arrow pointing down,
    /// right of the drawing.
    fn field(&mut self) {
        let Some([a1, a2]) = self.m.field else {
            return;
        };
        let (lo, hi) = self.scene.bounds();
        let top = P::new(hi.x + 36.0, lo.y + 4.0);
        let tip = top.add(P::new(0.0, 48.0));
        self.scene.arrow(0, Style::Field.paint(), top, tip);
        let name = |s| self.m.symbols.name(s);
        let text = format!("gravity: ({}, {}) = (0, +g)", name(a1), name(a2));
        let (right, left) = (P::new(1.0, 0.0), P::new(-1.0, 0.0));
        let at = top.add(P::new(0.0, 24.0));
        self.scene
            .label(&text, Style::FieldLabel.paint(), at, 8.0, vec![right, left]);
    }

    /// The pose and the conventions, under the drawing.
    fn caption(&mut self) {
        let m = self.m;
        let coordinates: Vec<SymId> = m
            .independent()
            .iter()
            .chain(&m.prescribed)
            .copied()
            .collect();
        let mut pose: Vec<String> = coordinates
            .iter()
            .filter(|s| self.values[s.index()] != 0.0)
            .map(|&s| format!("{} = {}", m.symbols.name(s), num(self.values[s.index()])))
            .collect();
        if pose.is_empty() {
            pose.push("every coordinate 0".to_string());
        } else if pose.len() < coordinates.len() {
            pose.push("the others 0".to_string());
        }
        let mut pose = pose.join(", ");
        if !m.loops.is_empty() {
            let closed: Vec<String> = m
                .dependent_coordinates()
                .iter()
                .map(|&s| format!("{} = {}", m.symbols.name(s), num(self.values[s.index()])))
                .collect();
            pose = format!("{pose}; closed by the loops: {}", closed.join(", "));
        }
        let lines = [
            format!("pose: {pose}"),
            "angles from the upward vertical or the body they are measured from,".to_string(),
            "counter-clockwise positive; arrowheads show each coordinate's positive sense"
                .to_string(),
        ];
        let (lo, hi) = self.scene.bounds();
        for (k, line) in lines.into_iter().enumerate() {
            let at = P::new(lo.x, hi.y + 22.0 + 15.0 * k as f64);
            self.scene
                .text(8, Style::Caption.paint(), at, line, CAPTION_FONT);
        }
    }
}

/// The sum `Σ n·value` of an angle.
fn angle_value(a: &Angle, values: &[f64]) -> f64 {
    a.0.iter().map(|&(s, n)| n as f64 * values[s.index()]).sum()
}

/// Whether `to − from` lies along the axis of `angle` (exactly, in the normal
/// form), a positive distance away: how a chain link's next joint is recognised.
fn along_axis(from: &[Poly; 2], to: &[Poly; 2], angle: &Angle, values: &[f64]) -> bool {
    let (s, c) = (
        Poly::trig(Func::Sin, angle.clone()),
        Poly::trig(Func::Cos, angle.clone()),
    );
    let check = || -> Result<bool, crate::algebra::normal::OpError> {
        let (dx, dy) = (to[0].sub(&from[0])?, to[1].sub(&from[1])?);
        // Across the axis: d · (cos θ, sin θ); along it: d · (−sin θ, cos θ).
        let across = dx.mul(&c)?.add(&dy.mul(&s)?)?;
        let along = dy.mul(&c)?.sub(&dx.mul(&s)?)?;
        Ok(across.is_zero() && along.eval(values) > 0.0)
    };
    check().unwrap_or(false)
}

/// `p = a + d (−sin θ, cos θ)` with `a` free of `sin θ` and `cos θ` and `d ≠ 0`:
/// the point `a` that a body whose centre of mass is `p` swings about (a pendulum's
/// pivot, an explicit link's joint), when `p` has that form.
fn pivot(p: &[Poly; 2], angle: &Angle) -> Option<[Poly; 2]> {
    if angle.is_zero() {
        return None;
    }
    // The single term of `sin θ` and of `cos θ`, with its sign (angles are canonical).
    let term = |func| {
        let t = Poly::trig(func, angle.clone());
        t.terms().next().map(|(k, c)| (k.clone(), c))
    };
    let ((sin, sin_sign), (cos, cos_sign)) = (term(Func::Sin)?, term(Func::Cos)?);
    let same = |a: &Key, b: &Key| a.func == b.func && a.angle == b.angle;
    // `q = f · trig + rest`: the factor `f` and the rest, or `None` if `rest` holds `other`.
    let split = |q: &Poly, trig: &Key, other: &Key| -> Option<(Poly, Poly)> {
        let (mut factor, mut rest) = (Vec::new(), Vec::new());
        for (k, c) in q.terms() {
            if same(k, trig) {
                let plain = Key {
                    mono: k.mono.clone(),
                    func: Func::One,
                    angle: Angle::default(),
                };
                factor.push((plain, c));
            } else if same(k, other) {
                return None;
            } else {
                rest.push((k.clone(), c));
            }
        }
        Some((Poly::from_terms(factor).ok()?, Poly::from_terms(rest).ok()?))
    };
    let (fx, ax) = split(&p[0], &sin, &cos)?;
    let (fy, ay) = split(&p[1], &cos, &sin)?;
    // x = a_x − d sin θ and y = a_y + d cos θ.
    let dx = fx.scale(sin_sign).ok()?.neg().ok()?;
    let dy = fy.scale(cos_sign).ok()?;
    (dx == dy && !dx.is_zero()).then_some([ax, ay])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::rational::Rational;
    use crate::algebra::symbols::{Role, SymbolKind, Symbols};

    #[test]
    fn zero_is_up_and_positive_turns_left() {
        let up = axis(0.0);
        assert!(up.x.abs() < 1e-12 && (up.y + 1.0).abs() < 1e-12);
        let left = axis(std::f64::consts::FRAC_PI_2);
        assert!((left.x + 1.0).abs() < 1e-12 && left.y.abs() < 1e-12);
    }

    /// A pendulum on a cart, `(x − d sin θ, d cos θ)`, swings about `(x, 0)`; a
    /// point that is not on its own axis has no pivot.
    #[test]
    fn a_pendulum_swings_about_its_pivot() {
        let mut s = Symbols::new();
        let d = Poly::symbol(s.add("d", SymbolKind::Parameter).unwrap());
        let x = Poly::symbol(s.add_coordinate("x", Role::Generalized).unwrap());
        let th = s.add_coordinate("th", Role::Generalized).unwrap();
        let angle = Angle::of(th);
        let sin = Poly::trig(Func::Sin, angle.clone());
        let cos = Poly::trig(Func::Cos, angle.clone());
        let p = [x.sub(&d.mul(&sin).unwrap()).unwrap(), d.mul(&cos).unwrap()];
        assert_eq!(pivot(&p, &angle), Some([x.clone(), Poly::zero()]));
        let sideways = [d.mul(&cos).unwrap(), d.mul(&sin).unwrap()];
        assert_eq!(pivot(&sideways, &angle), None);
        let twice = [p[0].clone(), p[1].scale(Rational::int(2)).unwrap()];
        assert_eq!(pivot(&twice, &angle), None);
    }
}
