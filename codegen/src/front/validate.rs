//! Validation of a model file's contents into a [`Model`] whose expressions are
//! already in normal form, collecting every problem before failing (like serde's
//! `Ctxt`), so an engineer fixing a model sees the whole list at once.

use super::convert::{self, ConvertErrorKind};
use super::diag::{Diagnostic, Error, ErrorKind, SourceFile, nearest};
use super::model::{Model, ModelSpans, Parameter, TrigMode};
use super::parse::{SyntaxErrorKind, parse_expr};
use super::schema::RawModel;
use crate::algebra::normal::{self, Func, Poly};
use crate::algebra::symbols::{
    ACCELERATION_SUFFIX, Role, SymId, SymbolKind, Symbols, VELOCITY_SUFFIX,
};
use std::ops::Range;
use toml::Spanned;

/// Validates a model file's contents; `source` is the file, for diagnostics.
pub(crate) fn validate(raw: RawModel, source: &SourceFile) -> Result<Model, Error> {
    Validator {
        source,
        errors: Vec::new(),
        symbols: Symbols::new(),
        values: Vec::new(),
        model_name: String::new(),
        refused: Default::default(),
    }
    .run(raw, source.clone())
}

pub(super) struct Validator<'a> {
    pub(super) source: &'a SourceFile,
    pub(super) errors: Vec<Diagnostic>,
    pub(super) symbols: Symbols,
    /// The parameters' values, for checking masses and inertias.
    pub(super) values: Vec<(SymId, f64)>,
    /// The model's name when it is valid (other names may not start with it), else empty.
    pub(super) model_name: String,
    /// Names refused at their declaration.
    pub(super) refused: std::collections::HashSet<String>,
}

impl Validator<'_> {
    pub(super) fn error(&mut self, kind: ErrorKind, message: String, span: Range<usize>) {
        self.errors
            .push(Diagnostic::at(kind, message, self.source, span));
    }

    /// ` (did you mean `x`?)` for the declared symbol of the right kind nearest to
    /// `name`, or nothing.
    pub(super) fn did_you_mean(&self, name: &str, kind: impl Fn(&SymbolKind) -> bool) -> String {
        let candidates = self
            .symbols
            .iter()
            .filter(|(_, s)| kind(&s.kind))
            .map(|(_, s)| s.name.as_str());
        nearest(name, candidates)
            .map(|g| format!(" (did you mean `{g}`?)"))
            .unwrap_or_default()
    }

    /// The byte range of a string value's content, without its quotes, when the
    /// raw text shows the value verbatim (no escapes); else the whole value.
    pub(super) fn content_span(&self, s: &Spanned<String>) -> Range<usize> {
        let span = s.span();
        let raw = self.source.text.get(span.clone()).unwrap_or("");
        if raw.len() == s.get_ref().len() + 2 && &raw[1..raw.len() - 1] == s.get_ref() {
            span.start + 1..span.end - 1
        } else {
            span
        }
    }

    /// Reports a name that [`crate::front::names::refusal`] refuses, or that names a
    /// derivative; `true` when the name may be used.
    pub(super) fn check_name(&mut self, name: &Spanned<String>, what: &str) -> bool {
        let n = name.get_ref();
        let why = crate::front::names::refusal(n, &self.model_name).or_else(|| {
            (n.ends_with(VELOCITY_SUFFIX) || n.ends_with(ACCELERATION_SUFFIX)).then(|| {
                format!("ends in `{VELOCITY_SUFFIX}` or `{ACCELERATION_SUFFIX}`, which name the derivatives of coordinates")
            })
        });
        match why {
            Some(why) => {
                let span = self.content_span(name);
                self.error(ErrorKind::Model, format!("{what} `{n}` {why}"), span);
                self.refused.insert(n.clone());
                false
            }
            None => true,
        }
    }

    /// Whether a refused name is still declared, so that its uses are not reported
    /// as unknown too (one mistake, one error): every name but a derivative's.
    fn declare_anyway(name: &str) -> bool {
        !(name.ends_with(VELOCITY_SUFFIX) || name.ends_with(ACCELERATION_SUFFIX))
    }

    fn duplicate(&mut self, name: &Spanned<String>, what: &str) {
        let n = name.get_ref();
        let earlier = match self.symbols.lookup(n).map(|s| self.symbols.get(s).kind) {
            Some(SymbolKind::Parameter) => "a parameter",
            Some(SymbolKind::Coordinate(_)) => "a coordinate",
            Some(SymbolKind::Field) => "a field component",
            _ => "another symbol",
        };
        let span = self.content_span(name);
        let kind = ErrorKind::Duplicate;
        if earlier.ends_with(what) {
            self.error(kind, format!("`{n}` is declared twice as {what}"), span);
        } else {
            self.error(
                kind,
                format!("`{n}` is declared as {what} but is already {earlier}"),
                span,
            );
        }
    }

    /// Parses an expression string and converts it to normal form, reporting failures.
    pub(super) fn expr(&mut self, s: &Spanned<String>) -> Option<Poly> {
        let base = self.content_span(s);
        let offset = |r: Range<usize>| base.start + r.start..base.start + r.end.max(r.start + 1);
        let at = |r: Range<usize>, whole: bool| if whole { base.clone() } else { offset(r) };
        let verbatim = base != s.span();
        let expr = match parse_expr(s.get_ref()) {
            Ok(e) => e,
            Err(e) => {
                let kind = match e.kind {
                    SyntaxErrorKind::Grammar => ErrorKind::Syntax,
                    SyntaxErrorKind::Limit => ErrorKind::Limit,
                    SyntaxErrorKind::Overflow => ErrorKind::Overflow,
                };
                let span = at(e.span, !verbatim);
                self.error(kind, e.message, span);
                return None;
            }
        };
        match convert::from_expr(&expr, &self.symbols) {
            Ok(p) => Some(p),
            Err(e) => {
                let span = at(e.span, !verbatim);
                match e.kind {
                    // A name refused at its declaration is not reported again at its uses.
                    ConvertErrorKind::UnknownSymbol(name) if self.refused.contains(&name) => {}
                    ConvertErrorKind::UnknownSymbol(name) => {
                        let hint = self.did_you_mean(&name, |_| true);
                        let mut d = Diagnostic::at(ErrorKind::UnknownSymbol, format!("unknown symbol `{name}`{hint}"), self.source, span);
                        if hint.is_empty() {
                            d = d.with_help("declare it under [parameters] or [coordinates]");
                        }
                        self.errors.push(d);
                    }
                    ConvertErrorKind::Unsupported(why) => {
                        self.error(ErrorKind::Unsupported, format!("this expression cannot be held in the normal form: {why}"), span)
                    }
                    ConvertErrorKind::Overflow => self.error(
                        ErrorKind::Overflow,
                        "rational overflow: an exact coefficient of this expression does not fit in 128 bits".into(),
                        span,
                    ),
                    ConvertErrorKind::TooLarge => self.error(
                        ErrorKind::Limit,
                        format!("this expression expands to more than {} terms", normal::MAX_TERMS),
                        span,
                    ),
                }
                None
            }
        }
    }

    fn run(mut self, raw: RawModel, source: SourceFile) -> Result<Model, Error> {
        if self.check_name(&raw.name, "the model name") {
            self.model_name = raw.name.get_ref().clone();
        }

        // Parameters first, so their ids lead every monomial.
        let mut parameters = Vec::new();
        for (name, p) in &raw.parameters {
            let value_span = p.get_ref().value.span();
            let p = p.get_ref();
            if !self.check_name(name, "parameter") && !Self::declare_anyway(name.get_ref()) {
                continue;
            }
            if !p.value.get_ref().is_finite() {
                // Still declared below, so that its uses are not also reported as unknown.
                self.error(
                    ErrorKind::InvalidValue,
                    format!(
                        "parameter `{}` has the non-finite value {}",
                        name.get_ref(),
                        p.value.get_ref()
                    ),
                    value_span,
                );
            }
            // Coordinates are added after parameters but usually declared before them:
            // report the clash here, and keep the coordinate, which the chain relies on.
            if raw
                .coordinates
                .generalized
                .get_ref()
                .iter()
                .chain(&raw.coordinates.prescribed)
                .any(|c| c.get_ref() == name.get_ref())
            {
                self.error(
                    ErrorKind::Duplicate,
                    format!(
                        "`{}` is declared as a parameter but is already a coordinate",
                        name.get_ref()
                    ),
                    self.content_span(name),
                );
                continue;
            }
            match self.symbols.add(name.get_ref(), SymbolKind::Parameter) {
                Some(symbol) => {
                    self.values.push((symbol, *p.value.get_ref()));
                    parameters.push(Parameter {
                        symbol,
                        name: name.get_ref().clone(),
                        value: *p.value.get_ref(),
                        unit: p.unit.clone(),
                        description: p.description.clone(),
                    })
                }
                None => self.duplicate(name, "a parameter"),
            }
        }

        // Prescribed coordinates get the lower ids, so angles read `th0 + th1 + …`.
        let coordinate = |this: &mut Self, names: &[Spanned<String>], role| {
            let mut out = Vec::new();
            for n in names {
                if !this.check_name(n, "coordinate") && !Self::declare_anyway(n.get_ref()) {
                    continue;
                }
                match this.symbols.add_coordinate(n.get_ref(), role) {
                    Ok(id) => out.push(id),
                    Err(_) => this.duplicate(n, "a coordinate"),
                }
            }
            out
        };
        let prescribed = coordinate(&mut self, &raw.coordinates.prescribed, Role::Prescribed);
        let mut generalized = coordinate(
            &mut self,
            raw.coordinates.generalized.get_ref(),
            Role::Generalized,
        );
        // The dependent coordinates are the open tree's last generalized ones.
        let dependent = coordinate(&mut self, &raw.coordinates.dependent, Role::Generalized);
        generalized.extend(&dependent);
        if raw.coordinates.generalized.get_ref().is_empty() {
            let span = raw.coordinates.generalized.span();
            self.error(
                ErrorKind::Model,
                "the model has no generalized coordinates".into(),
                span,
            );
        }

        let mut field = None;
        let field_miscounted = raw
            .field
            .as_ref()
            .is_some_and(|f| f.components.get_ref().len() != 2);
        if let Some(f) = &raw.field {
            let comps = f.components.get_ref();
            if comps.len() != 2 {
                self.error(
                    ErrorKind::Model,
                    format!(
                        "the field has {} component{}; a planar field has two, (x, y)",
                        comps.len(),
                        if comps.len() == 1 { "" } else { "s" }
                    ),
                    f.components.span(),
                );
            }
            // Declared even when refused or miscounted, so that their uses are not
            // reported as unknown too.
            let ids: Vec<Option<SymId>> = comps
                .iter()
                .map(|c| {
                    if !self.check_name(c, "field component") && !Self::declare_anyway(c.get_ref())
                    {
                        return None;
                    }
                    let id = self.symbols.add(c.get_ref(), SymbolKind::Field);
                    if id.is_none() {
                        self.duplicate(c, "a field component");
                    }
                    id
                })
                .collect();
            if let [Some(a), Some(b)] = ids[..] {
                field = Some([a, b]);
            }
        }

        // Inputs: field components and accelerations of prescribed coordinates.
        let dynamics = raw.dynamics.get_ref();
        let mut inputs = Vec::new();
        for input in dynamics.inputs.get_ref() {
            let span = self.content_span(input);
            let accepted = match self
                .symbols
                .lookup(input.get_ref())
                .map(|s| (s, self.symbols.get(s).kind))
            {
                Some((s, SymbolKind::Field)) => Some(s),
                Some((s, SymbolKind::Acceleration(q))) if prescribed.contains(&q) => Some(s),
                Some(_) => {
                    self.error(
                        ErrorKind::Model,
                        format!("input `{}` must be a field component or the acceleration of a prescribed coordinate", input.get_ref()),
                        span.clone(),
                    );
                    None
                }
                // A refused name, or a component of a miscounted field: reported already.
                None if self.refused.contains(input.get_ref()) || field_miscounted => None,
                None => {
                    let hint = self.did_you_mean(input.get_ref(), |_| true);
                    self.error(
                        ErrorKind::UnknownSymbol,
                        format!("unknown symbol `{}`{hint}", input.get_ref()),
                        span.clone(),
                    );
                    None
                }
            };
            match accepted {
                Some(s) if inputs.contains(&s) => self.error(
                    ErrorKind::Duplicate,
                    format!("input `{}` is listed twice", input.get_ref()),
                    span,
                ),
                Some(s) => inputs.push(s),
                None => {}
            }
        }

        // Bodies: the chain shorthand expands to explicit bodies.
        let mut bodies = Vec::new();
        let mut bodies_span = 0..0;
        let mut chain = None;
        if let Some(c) = &raw.chain {
            bodies_span = c.span();
            chain = self.chain(c, &mut bodies);
        }
        if !raw.body.is_empty() {
            chain = None; // a chain with other bodies is not one chain
        }
        for b in &raw.body {
            if bodies_span == (0..0) {
                bodies_span = b.span();
            }
            self.body(b, &mut bodies);
        }
        if raw.chain.is_none() && raw.body.is_empty() {
            self.errors.push(Diagnostic::new(
                ErrorKind::Model,
                format!("{}: the model has no bodies: add a [chain] with [[chain.link]] entries, or [[body]] tables", source.path),
            ));
        }

        // The velocity basis: given, or for a chain the absolute angular velocities.
        let mut velocity_basis = Vec::new();
        let basis_span;
        match &dynamics.velocity_basis {
            Some(list) => {
                basis_span = list.span();
                for w in list.get_ref() {
                    let Some(p) = self.expr(w) else { continue };
                    if is_velocity_combination(&p, &self.symbols) {
                        velocity_basis.push(p);
                    } else {
                        self.error(ErrorKind::Model, format!("velocity basis entry `{}` must be a non-zero linear combination of velocities with numeric coefficients (numerators and denominators up to {MAX_BASIS_COEFFICIENT})", w.get_ref()), self.content_span(w));
                    }
                }
            }
            None => {
                basis_span = bodies_span.clone();
                for b in &bodies {
                    if let Ok(w) = b.angle.time_derivative(&self.symbols)
                        && is_velocity_combination(&w, &self.symbols)
                        && !velocity_basis.contains(&w)
                    {
                        velocity_basis.push(w);
                    }
                }
            }
        }

        let mut trig = TrigMode::default();
        if let Some(t) = raw.emit.as_ref().and_then(|e| e.trig.as_ref()) {
            match TrigMode::parse(t.get_ref()) {
                Some(mode) => trig = mode,
                None => {
                    let span = self.content_span(t);
                    self.error(
                        ErrorKind::Schema,
                        format!(
                            "unknown trig mode `{}`: use \"libm\" or \"inline\"",
                            t.get_ref()
                        ),
                        span,
                    );
                }
            }
        }

        let actuators = self.actuators(&raw.actuator, &generalized, &dependent);
        // Every body the file declares, valid or not: a point on a body whose own
        // table had an error is not reported again (that body is not in `bodies`).
        let declared: Vec<String> = raw
            .chain
            .iter()
            .flat_map(|c| {
                c.get_ref().link.iter().enumerate().map(|(i, l)| {
                    l.get_ref()
                        .name
                        .clone()
                        .unwrap_or_else(|| format!("link{}", i + 1))
                })
            })
            .chain(raw.body.iter().map(|b| b.get_ref().name.clone()))
            .collect();
        let points = self.points(&raw.point, &bodies, &declared);
        let com = self.centre_of_mass(&bodies);
        let picture_pose = self.picture_pose(raw.picture.as_ref(), &dependent);
        let dependent_span = raw
            .coordinates
            .dependent
            .first()
            .zip(raw.coordinates.dependent.last())
            .map_or(raw.coordinates.generalized.span(), |(a, b)| {
                a.span().start..b.span().end
            });
        let loops = self.loops(
            &raw.loops,
            &bodies,
            &declared,
            &dependent,
            &picture_pose,
            dependent_span,
        );
        let declared_points: Vec<String> = raw
            .point
            .iter()
            .map(|p| p.get_ref().name.get_ref().clone())
            .collect();
        let legs = self.legs(&raw.legs, &points, &declared_points);

        let (Some((com, inverse_mass)), true) = (com, self.errors.is_empty()) else {
            return Err(Error {
                diagnostics: self.errors,
            });
        };
        let coordinate_spans = raw
            .coordinates
            .generalized
            .get_ref()
            .iter()
            .map(|n| self.content_span(n))
            .collect();
        Ok(Model {
            name: raw.name.get_ref().clone(),
            title: raw.title.unwrap_or_else(|| raw.name.get_ref().clone()),
            notes: raw.notes,
            spans: ModelSpans {
                name: raw.name.span(),
                inputs: raw.dynamics.get_ref().inputs.span(),
                velocity_basis: basis_span,
                bodies: bodies_span,
                generalized: coordinate_spans,
            },
            source,
            symbols: self.symbols,
            generalized,
            dependent: dependent.len(),
            loops,
            legs,
            prescribed,
            parameters,
            field,
            inputs,
            velocity_basis,
            velocity_basis_declared: dynamics.velocity_basis.is_some(),
            bodies,
            chain,
            points,
            com,
            inverse_mass,
            picture_pose,
            actuators,
            trig,
        })
    }
}

/// The largest numerator or denominator of a velocity basis coefficient.
pub const MAX_BASIS_COEFFICIENT: i128 = 1000;

/// Whether `p` is a non-zero `Σ c·velocity` with small rational `c`.
fn is_velocity_combination(p: &Poly, symbols: &Symbols) -> bool {
    !p.is_zero()
        && p.terms().all(|(k, c)| {
            k.func == Func::One
                && c.numer().abs() <= MAX_BASIS_COEFFICIENT
                && c.denom() <= MAX_BASIS_COEFFICIENT
                && matches!(k.mono.0.as_slice(), &[(s, 1)] if matches!(symbols.get(s).kind, SymbolKind::Velocity(_)))
        })
}
