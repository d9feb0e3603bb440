//! The bodies of a model file: explicit `[[body]]` tables and the `[chain]`
//! shorthand, expanded into bodies (a link's absolute angle is the base angle plus
//! the joints up to it, its axis `(−sin φ, cos φ)`), with masses and inertias made
//! of parameters and geometry of the configuration only.

use super::diag::{Diagnostic, ErrorKind};
use super::model::{Body, Chain, ChainLink};
use super::schema::{RawBody, RawChain};
use super::validate::Validator;
use crate::algebra::normal::{self, Angle, Func, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind};
use toml::Spanned;

impl Validator<'_> {
    /// Mass and inertia must be made of parameters, with positive (inertia: non-negative) values.
    pub(super) fn mass_like(
        &mut self,
        s: &Spanned<String>,
        what: &str,
        body: &str,
    ) -> Option<Poly> {
        let p = self.expr(s)?;
        if let Some(bad) = p
            .symbols()
            .into_iter()
            .find(|&x| self.symbols.get(x).kind != SymbolKind::Parameter)
        {
            let name = self.symbols.name(bad).to_string();
            self.error(
                ErrorKind::Model,
                format!("the {what} of `{body}` depends on `{name}`; it may only use parameters"),
                self.content_span(s),
            );
            return None;
        }
        let mut values = vec![0.0; self.symbols.len()];
        for (id, value) in &self.values {
            values[id.index()] = *value;
        }
        if p.symbols().iter().any(|x| !values[x.index()].is_finite()) {
            return None; // a non-finite parameter value, already reported
        }
        let v = p.eval(&values) + 0.0; // `+ 0.0` turns the empty sum's -0 into 0 for the message
        let bad = !v.is_finite() || if what == "mass" { v <= 0.0 } else { v < 0.0 };
        if bad {
            let need = if what == "mass" {
                "positive"
            } else {
                "non-negative"
            };
            self.error(ErrorKind::InvalidValue, format!("the {what} of `{body}` is {v} with the model's parameter values; it must be finite and {need}"), self.content_span(s));
            return None;
        }
        Some(p)
    }

    /// A body's angle, position or a link's length: functions of the configuration
    /// (coordinates and parameters) only, so that the kinetic energy is quadratic in
    /// the velocities and `tau` is affine in the accelerations and inputs.
    pub(super) fn configuration(
        &mut self,
        s: &Spanned<String>,
        what: &str,
        body: &str,
    ) -> Option<Poly> {
        let p = self.expr(s)?;
        let bad = p.symbols().into_iter().find(|&x| {
            !matches!(
                self.symbols.get(x).kind,
                SymbolKind::Parameter | SymbolKind::Coordinate(_)
            )
        });
        if let Some(bad) = bad {
            let name = self.symbols.name(bad).to_string();
            let span = self.content_span(s);
            self.errors.push(
                Diagnostic::at(
                    ErrorKind::Model,
                    format!("the {what} of `{body}` depends on `{name}`; it may only use coordinates and parameters"),
                    self.source,
                    span,
                )
                .with_help("geometry is a function of the configuration; velocities come from its time derivative"),
            );
            return None;
        }
        Some(p)
    }

    /// The chain's bodies, appended to `bodies`, and its structure (`None` after an error).
    pub(super) fn chain(
        &mut self,
        chain: &Spanned<RawChain>,
        bodies: &mut Vec<Body>,
    ) -> Option<Chain> {
        let c = chain.get_ref();
        if c.link.is_empty() {
            self.error(
                ErrorKind::Model,
                "the chain is empty: add at least one [[chain.link]]".into(),
                chain.span(),
            );
            return None;
        }
        let mut angle = Angle::default();
        if let Some(base) = &c.base_angle {
            match self.expr(base).map(|p| normal::as_angle(&p, &self.symbols)) {
                Some(Some(a)) => angle = a,
                Some(None) => {
                    self.error(
                        ErrorKind::Unsupported,
                        format!(
                            "the chain's base angle must be an integer combination of coordinates, with coefficients up to {}",
                            normal::MAX_ANGLE_COEFFICIENT
                        ),
                        self.content_span(base),
                    );
                    return None;
                }
                None => return None,
            }
        }
        let base_angle = angle.clone();
        let mut joint_position = [Poly::zero(), Poly::zero()];
        if let Some(base) = &c.base_position {
            let p = base.get_ref();
            if p.len() != 2 {
                self.error(
                    ErrorKind::Model,
                    format!(
                        "the chain's base position has {} entries; it needs two, [x, y]",
                        p.len()
                    ),
                    base.span(),
                );
                return None;
            }
            let (x, y) = (
                self.configuration(&p[0], "base position", "the chain"),
                self.configuration(&p[1], "base position", "the chain"),
            );
            let (Some(x), Some(y)) = (x, y) else {
                return None;
            };
            joint_position = [x, y];
        }
        let mut structure = Chain {
            base_angle: base_angle.clone(),
            base_position: joint_position.clone(),
            links: Vec::new(),
        };
        let mut complete = true;
        let mut seen_joints: Vec<SymId> = Vec::new();
        for (i, link) in c.link.iter().enumerate() {
            let l = link.get_ref();
            let name = l.name.clone().unwrap_or_else(|| format!("link{}", i + 1));
            let joint = match self.symbols.lookup(l.joint.get_ref()) {
                Some(j) if self.symbols.is_coordinate(j) => j,
                other => {
                    // A declared symbol of another kind is a model error, not an unknown name.
                    let kind = if other.is_some() {
                        ErrorKind::Model
                    } else {
                        ErrorKind::UnknownSymbol
                    };
                    let hint = self.did_you_mean(l.joint.get_ref(), |k| {
                        matches!(k, SymbolKind::Coordinate(_))
                    });
                    complete = false;
                    if self.refused.contains(l.joint.get_ref()) {
                        continue;
                    }
                    self.error(
                        kind,
                        format!(
                            "the joint `{}` of `{name}` is not a declared coordinate{hint}",
                            l.joint.get_ref()
                        ),
                        self.content_span(&l.joint),
                    );
                    continue;
                }
            };
            if seen_joints.contains(&joint) {
                self.error(
                    ErrorKind::Duplicate,
                    format!(
                        "the joint `{}` drives two links of the chain",
                        l.joint.get_ref()
                    ),
                    self.content_span(&l.joint),
                );
            }
            seen_joints.push(joint);
            if let Some(base) = c
                .base_angle
                .as_ref()
                .filter(|_| base_angle.coefficient(joint) != 0)
            {
                // φ1 = base + joint would silently count the joint twice.
                self.error(
                    ErrorKind::Model,
                    format!(
                        "the chain's base angle uses `{}`, the joint of `{name}`; a link's angle is the base angle plus the joints up to it, so `{}` would count twice",
                        l.joint.get_ref(),
                        l.joint.get_ref()
                    ),
                    self.content_span(base),
                );
            }
            let (mass, inertia, com) = (
                self.mass_like(&l.mass, "mass", &name),
                self.mass_like(&l.inertia, "inertia", &name),
                self.configuration(&l.com, "centre-of-mass distance", &name),
            );
            let length = match &l.length {
                Some(len) => self.configuration(len, "length", &name),
                None if i + 1 < c.link.len() => {
                    self.error(
                        ErrorKind::Schema,
                        format!(
                            "missing field `length` on `{name}`: every link but the last needs one"
                        ),
                        link.span(),
                    );
                    None
                }
                None => Some(Poly::zero()),
            };
            // A coefficient is at most the number of links: no overflow.
            angle = angle
                .combine(&Angle::of(joint), 1)
                .expect("a coefficient counts links");
            let (Some(mass), Some(inertia), Some(com), Some(length)) = (mass, inertia, com, length)
            else {
                complete = false;
                continue;
            };
            structure.links.push(ChainLink {
                joint,
                mass: mass.clone(),
                inertia: inertia.clone(),
                length: length.clone(),
                com: com.clone(),
            });
            let (sin, cos) = (
                Poly::trig(Func::Sin, angle.clone()),
                Poly::trig(Func::Cos, angle.clone()),
            );
            // Link axis e = (−sin φ, cos φ): angles are measured from the upward vertical.
            let along = |d: &Poly| -> Result<[Poly; 2], normal::OpError> {
                Ok([d.mul(&sin)?.neg()?, d.mul(&cos)?])
            };
            let result = (|| -> Result<(Body, [Poly; 2]), normal::OpError> {
                let c = along(&com)?;
                let position = [joint_position[0].add(&c[0])?, joint_position[1].add(&c[1])?];
                let e = along(&length)?;
                let next = [joint_position[0].add(&e[0])?, joint_position[1].add(&e[1])?];
                let angle_poly = angle.0.iter().try_fold(Poly::zero(), |acc, &(s, n)| {
                    acc.add(&Poly::symbol(s).scale(Rational::int(n.into()))?)
                })?;
                Ok((
                    Body {
                        name: name.clone(),
                        mass,
                        inertia,
                        angle: angle_poly,
                        position,
                        origin: joint_position.clone(),
                    },
                    next,
                ))
            })();
            match result {
                Ok((body, next)) => {
                    bodies.push(body);
                    joint_position = next;
                }
                Err(_) => {
                    complete = false;
                    self.error(
                        ErrorKind::Overflow,
                        format!("rational overflow while placing `{name}`"),
                        link.span(),
                    )
                }
            }
        }
        complete.then_some(structure)
    }

    pub(super) fn body(&mut self, b: &Spanned<RawBody>, bodies: &mut Vec<Body>) {
        let r = b.get_ref();
        let mass = self.mass_like(&r.mass, "mass", &r.name);
        let inertia = self.mass_like(&r.inertia, "inertia", &r.name);
        let angle = self.configuration(&r.angle, "angle", &r.name);
        let pos = r.position.get_ref();
        if pos.len() != 2 {
            self.error(
                ErrorKind::Model,
                format!(
                    "the position of `{}` has {} entries; it needs two, [x, y]",
                    r.name,
                    pos.len()
                ),
                r.position.span(),
            );
            return;
        }
        let (x, y) = (
            self.configuration(&pos[0], "position", &r.name),
            self.configuration(&pos[1], "position", &r.name),
        );
        if let (Some(mass), Some(inertia), Some(angle), Some(x), Some(y)) =
            (mass, inertia, angle, x, y)
        {
            bodies.push(Body {
                name: r.name.clone(),
                mass,
                inertia,
                angle,
                origin: [x.clone(), y.clone()],
                position: [x, y],
            });
        }
    }
}
