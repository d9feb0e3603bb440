//! The named points of a model file and the pose of its picture.
//!
//! A point is given in the base frame (`position = [x, y]`) or attached to a body
//! (`body = "thigh"`, `offset = [dx, dy]` in the body's frame: origin at a chain
//! link's joint or an explicit body's centre of mass, axes turned by the body's
//! angle), so `p = origin + R(θ) offset`. `com`, the whole robot's centre of mass,
//! is always there and cannot be declared.

use super::diag::ErrorKind;
use super::model::{Body, Point};
use super::schema::{RawPicture, RawPoint};
use super::validate::Validator;
use crate::algebra::normal::{self, Func, Poly, as_angle};
use crate::algebra::symbols::{SymId, SymbolKind};
use toml::Spanned;

/// The name of the centre of mass, which every model has.
pub const COM: &str = "com";

/// The internal name of `1 / Σ m`: a `/` keeps it apart from every name a model
/// file can declare.
pub const INVERSE_MASS: &str = "1/m_total";

impl Validator<'_> {
    /// Validates the `[[point]]` tables against the model's valid `bodies`;
    /// `declared` names every body the file declares, valid or not.
    pub(super) fn points(
        &mut self,
        raw: &[Spanned<RawPoint>],
        bodies: &[Body],
        declared: &[String],
    ) -> Vec<Point> {
        let mut out: Vec<Point> = Vec::new();
        let mut names: Vec<String> = vec![COM.to_string()];
        for p in raw {
            let r = p.get_ref();
            let name = r.name.get_ref().clone();
            let name_span = self.content_span(&r.name);
            if name.eq_ignore_ascii_case(COM) {
                self.error(
                    ErrorKind::Duplicate,
                    "`com` is the whole robot's centre of mass, which every model has; name this point otherwise".to_string(),
                    name_span,
                );
                continue;
            }
            self.check_name(&r.name, "point");
            if names.iter().any(|n| n.eq_ignore_ascii_case(&name)) {
                // The C macros are `P_POINT_<NAME>`: `hip` and `Hip` would clash.
                self.error(
                    ErrorKind::Duplicate,
                    format!(
                        "point `{name}` is declared twice (point names are compared without case: each becomes `P_POINT_{}`)",
                        name.to_uppercase()
                    ),
                    name_span,
                );
                continue;
            }
            names.push(name.clone());
            let point = match (&r.position, &r.body, &r.offset) {
                (Some(position), None, None) => self.pair(position, &name).map(|position| Point {
                    name: name.clone(),
                    position,
                    body: None,
                }),
                (None, Some(body), Some(offset)) => {
                    self.attached(&name, body, offset, bodies, declared)
                }
                _ => {
                    self.error(
                        ErrorKind::Schema,
                        format!("point `{name}` needs either `position = [x, y]` (in the base frame) or both `body` and `offset = [dx, dy]` (in that body's frame)"),
                        p.span(),
                    );
                    None
                }
            };
            out.extend(point);
        }
        out
    }

    /// Two configuration expressions `[x, y]`.
    fn pair(&mut self, list: &Spanned<Vec<Spanned<String>>>, name: &str) -> Option<[Poly; 2]> {
        let items = list.get_ref();
        if items.len() != 2 {
            self.error(
                ErrorKind::Model,
                format!(
                    "the position of point `{name}` has {} entries; it needs two, [x, y]",
                    items.len()
                ),
                list.span(),
            );
            return None;
        }
        let x = self.configuration(&items[0], "position", name);
        let y = self.configuration(&items[1], "position", name);
        Some([x?, y?])
    }

    /// `origin + R(θ) offset` of the named body.
    pub(super) fn attached(
        &mut self,
        name: &str,
        body: &Spanned<String>,
        offset: &Spanned<Vec<Spanned<String>>>,
        bodies: &[Body],
        declared: &[String],
    ) -> Option<Point> {
        let span = self.content_span(body);
        let Some(index) = bodies.iter().position(|b| b.name == *body.get_ref()) else {
            if declared.contains(body.get_ref()) {
                // The body is declared but had an error of its own, already reported.
                return None;
            }
            self.error(
                ErrorKind::UnknownSymbol,
                match crate::front::diag::nearest(body.get_ref(), declared.iter().map(String::as_str)) {
                    Some(near) => format!("point `{name}` is attached to `{}`, which is not a body of the model (did you mean `{near}`?)", body.get_ref()),
                    None => format!("point `{name}` is attached to `{}`, which is not a body of the model (its bodies: {})", body.get_ref(), declared.join(", ")),
                },
                span,
            );
            return None;
        };
        let [dx, dy] = self.pair(offset, name)?;
        let b = &bodies[index];
        let Some(angle) = as_angle(&b.angle, &self.symbols) else {
            self.error(
                ErrorKind::Model,
                format!("the angle of `{}` is not an integer combination of coordinates, so its frame has no sine and cosine here; give point `{name}` a `position` in the base frame instead", b.name),
                span,
            );
            return None;
        };
        let (s, c) = (
            Poly::trig(Func::Sin, angle.clone()),
            Poly::trig(Func::Cos, angle),
        );
        // R(θ) (dx, dy) = (dx cos θ − dy sin θ, dx sin θ + dy cos θ).
        let rotated = (|| -> Result<[Poly; 2], normal::OpError> {
            Ok([
                b.origin[0].add(&dx.mul(&c)?.sub(&dy.mul(&s)?)?)?,
                b.origin[1].add(&dx.mul(&s)?.add(&dy.mul(&c)?)?)?,
            ])
        })();
        match rotated {
            Ok(position) => Some(Point {
                name: name.to_string(),
                position,
                body: Some(index),
            }),
            Err(_) => {
                self.error(
                    ErrorKind::Overflow,
                    format!("rational overflow while placing point `{name}`"),
                    offset.span(),
                );
                None
            }
        }
    }

    /// The whole robot's centre of mass `Σ m p · (1 / Σ m)`, and the symbol of `1 / Σ m`.
    pub(super) fn centre_of_mass(&mut self, bodies: &[Body]) -> Option<([Poly; 2], SymId)> {
        let inverse = self
            .symbols
            .add(INVERSE_MASS, SymbolKind::InverseMass)
            .expect("no model name contains `/`");
        let moment = |axis: usize| -> Result<Poly, normal::OpError> {
            let mut sum = Poly::zero();
            for b in bodies {
                sum = sum.add(&b.mass.mul(&b.position[axis])?)?;
            }
            sum.mul(&Poly::symbol(inverse))
        };
        match (moment(0), moment(1)) {
            (Ok(x), Ok(y)) => Some(([x, y], inverse)),
            _ => {
                self.error(
                    ErrorKind::Overflow,
                    "rational overflow while forming the centre of mass".to_string(),
                    0..0,
                );
                None
            }
        }
    }

    /// `[picture] pose`: each key a coordinate, each value finite.
    pub(super) fn picture_pose(
        &mut self,
        raw: Option<&RawPicture>,
        dependent: &[SymId],
    ) -> Vec<(SymId, f64)> {
        let mut out: Vec<(SymId, f64)> = Vec::new();
        for (key, value) in raw.map(|p| p.pose.as_slice()).unwrap_or_default() {
            let span = key.span();
            let coordinate = self
                .symbols
                .lookup(key.get_ref())
                .filter(|&s| matches!(self.symbols.get(s).kind, SymbolKind::Coordinate(_)));
            match coordinate {
                None => self.error(
                    ErrorKind::Model,
                    format!(
                        "`{}` in [picture] pose is not a coordinate of the model",
                        key.get_ref()
                    ),
                    span,
                ),
                Some(s) if dependent.contains(&s) => self.error(
                    ErrorKind::Model,
                    format!(
                        "`{}` in [picture] pose is a dependent coordinate, which its loop fixes: pose the independent coordinates only",
                        key.get_ref()
                    ),
                    span,
                ),
                Some(_) if !value.get_ref().is_finite() => self.error(
                    ErrorKind::InvalidValue,
                    format!("the pose of `{}` must be a finite number", key.get_ref()),
                    value.span(),
                ),
                Some(s) if out.iter().any(|(t, _)| *t == s) => self.error(
                    ErrorKind::Duplicate,
                    format!("`{}` is posed twice", key.get_ref()),
                    span,
                ),
                Some(s) => out.push((s, *value.get_ref())),
            }
        }
        out
    }
}
