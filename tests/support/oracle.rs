//! An independent numeric oracle for any model file: the equations of motion by
//! d'Alembert's principle (Kane's method) instead of Euler–Lagrange,
//!
//! ```text
//! tau_i = Σ_bodies  m (p̈ + f) · ∂p/∂q_i  +  I θ̈ ∂θ/∂q_i
//! ```
//!
//! with `f = (a1, a2)` the field, evaluated in `f64` with no part of lagrangen's
//! engine: the model file is read with `toml`, its expression strings with the
//! small parser here (the grammar of docs/model-format.md), and the derivatives come from
//! truncated Taylor series (forward-mode automatic differentiation): `p̈` along
//! the path `q(t) = q + q̇ t + ½ q̈ t²`, `∂p/∂q_i` along `q + ε e_i`. Chains are
//! expanded here as well (`φk = base + Σ joints`, link axis `(−sin φ, cos φ)`).
//! It also gives the kinetic and potential energy `T`, `V` of a state.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use std::collections::HashMap;

/// `c0 + c1 t + c2 t²`, truncated after the second order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Taylor(pub [f64; 3]);

impl Taylor {
    fn constant(x: f64) -> Taylor {
        Taylor([x, 0.0, 0.0])
    }
    fn add(self, o: Taylor) -> Taylor {
        Taylor([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    fn sub(self, o: Taylor) -> Taylor {
        Taylor([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    fn neg(self) -> Taylor {
        Taylor([-self.0[0], -self.0[1], -self.0[2]])
    }
    fn mul(self, o: Taylor) -> Taylor {
        let (a, b) = (self.0, o.0);
        Taylor([
            a[0] * b[0],
            a[0] * b[1] + a[1] * b[0],
            a[0] * b[2] + a[1] * b[1] + a[2] * b[0],
        ])
    }
    fn div(self, o: Taylor) -> Taylor {
        let (a, b) = (self.0, o.0);
        let c0 = a[0] / b[0];
        let c1 = (a[1] - c0 * b[1]) / b[0];
        let c2 = (a[2] - c0 * b[2] - c1 * b[1]) / b[0];
        Taylor([c0, c1, c2])
    }
    fn sin(self) -> Taylor {
        let (s, c) = self.0[0].sin_cos();
        let [_, a1, a2] = self.0;
        Taylor([s, c * a1, c * a2 - 0.5 * s * a1 * a1])
    }
    fn cos(self) -> Taylor {
        let (s, c) = self.0[0].sin_cos();
        let [_, a1, a2] = self.0;
        Taylor([c, -s * a1, -s * a2 - 0.5 * c * a1 * a1])
    }
    fn powi(self, n: i64) -> Taylor {
        let mut out = Taylor::constant(1.0);
        for _ in 0..n.unsigned_abs() {
            out = out.mul(self);
        }
        if n < 0 {
            Taylor::constant(1.0).div(out)
        } else {
            out
        }
    }
    /// The value.
    pub fn value(self) -> f64 {
        self.0[0]
    }
    /// The first derivative at `t = 0`.
    pub fn rate(self) -> f64 {
        self.0[1]
    }
    /// The second derivative at `t = 0`.
    pub fn second(self) -> f64 {
        2.0 * self.0[2]
    }
}

/// A parsed expression of the model grammar.
#[derive(Clone, Debug)]
pub enum Expr {
    Number(f64),
    Name(String),
    Neg(Box<Expr>),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    Pow(Box<Expr>, Box<Expr>),
    Sin(Box<Expr>),
    Cos(Box<Expr>),
}

/// Parses `expr := term (('+'|'-') term)*`, `term := unary (('*'|'/') unary)*`,
/// `unary := '-' unary | power`, `power := atom ('^' unary)?`,
/// `atom := number | name | name '(' expr ')' | '(' expr ')'`.
pub fn parse(text: &str) -> Expr {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    let e = p.expr();
    p.ws();
    assert!(p.i == p.s.len(), "oracle: cannot parse `{text}`");
    e
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn eat(&mut self, c: u8) -> bool {
        self.ws();
        if self.s.get(self.i) == Some(&c) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn expr(&mut self) -> Expr {
        let mut e = self.term();
        loop {
            if self.eat(b'+') {
                e = Expr::Add(Box::new(e), Box::new(self.term()));
            } else if self.eat(b'-') {
                e = Expr::Sub(Box::new(e), Box::new(self.term()));
            } else {
                return e;
            }
        }
    }
    fn term(&mut self) -> Expr {
        let mut e = self.unary();
        loop {
            if self.eat(b'*') {
                e = Expr::Mul(Box::new(e), Box::new(self.unary()));
            } else if self.eat(b'/') {
                e = Expr::Div(Box::new(e), Box::new(self.unary()));
            } else {
                return e;
            }
        }
    }
    fn unary(&mut self) -> Expr {
        if self.eat(b'-') {
            Expr::Neg(Box::new(self.unary()))
        } else {
            self.power()
        }
    }
    fn power(&mut self) -> Expr {
        let base = self.atom();
        if self.eat(b'^') {
            Expr::Pow(Box::new(base), Box::new(self.unary()))
        } else {
            base
        }
    }
    fn atom(&mut self) -> Expr {
        self.ws();
        if self.eat(b'(') {
            let e = self.expr();
            assert!(self.eat(b')'), "oracle: unclosed parenthesis");
            return e;
        }
        let start = self.i;
        let c = *self.s.get(self.i).expect("oracle: an operand");
        if c.is_ascii_digit() || c == b'.' {
            while self.i < self.s.len()
                && (self.s[self.i].is_ascii_digit() || self.s[self.i] == b'.')
            {
                self.i += 1;
            }
            if self.i < self.s.len() && (self.s[self.i] | 0x20) == b'e' {
                self.i += 1;
                if self.i < self.s.len() && (self.s[self.i] == b'+' || self.s[self.i] == b'-') {
                    self.i += 1;
                }
                while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                    self.i += 1;
                }
            }
            let text = std::str::from_utf8(&self.s[start..self.i]).unwrap();
            return Expr::Number(text.parse().expect("oracle: a number"));
        }
        assert!(
            c.is_ascii_alphabetic() || c == b'_',
            "oracle: unexpected `{}`",
            c as char
        );
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_')
        {
            self.i += 1;
        }
        let name = std::str::from_utf8(&self.s[start..self.i])
            .unwrap()
            .to_string();
        if self.eat(b'(') {
            let arg = Box::new(self.expr());
            assert!(self.eat(b')'), "oracle: unclosed call");
            return match name.as_str() {
                "sin" => Expr::Sin(arg),
                "cos" => Expr::Cos(arg),
                other => panic!("oracle: unknown function `{other}`"),
            };
        }
        Expr::Name(name)
    }
}

fn eval(e: &Expr, env: &HashMap<&str, Taylor>) -> Taylor {
    match e {
        Expr::Number(x) => Taylor::constant(*x),
        Expr::Name(n) => *env
            .get(n.as_str())
            .unwrap_or_else(|| panic!("oracle: unknown name `{n}`")),
        Expr::Neg(a) => eval(a, env).neg(),
        Expr::Add(a, b) => eval(a, env).add(eval(b, env)),
        Expr::Sub(a, b) => eval(a, env).sub(eval(b, env)),
        Expr::Mul(a, b) => eval(a, env).mul(eval(b, env)),
        Expr::Div(a, b) => eval(a, env).div(eval(b, env)),
        Expr::Pow(a, b) => {
            let n = eval(b, env).value();
            assert!(n.fract() == 0.0, "oracle: a non-integer exponent");
            eval(a, env).powi(n as i64)
        }
        Expr::Sin(a) => eval(a, env).sin(),
        Expr::Cos(a) => eval(a, env).cos(),
    }
}

/// One rigid body as the model file gives it, or a link of its chain.
enum Geometry {
    Body {
        angle: Expr,
        position: [Expr; 2],
    },
    Link {
        joint: String,
        length: Option<Expr>,
        com: Expr,
    },
}

struct Body {
    /// The `name` key of the link or body, if any (points attach by it).
    name: Option<String>,
    mass: Expr,
    inertia: Expr,
    geometry: Geometry,
}

/// A model file, read independently of lagrangen.
pub struct Oracle {
    /// Parameter names and values, in file order.
    pub parameters: Vec<(String, f64)>,
    /// `q`, `r`, the field components and the inputs `a`, by name.
    pub generalized: Vec<String>,
    pub prescribed: Vec<String>,
    pub field: Option<[String; 2]>,
    pub inputs: Vec<String>,
    base_angle: Option<Expr>,
    base_position: Option<[Expr; 2]>,
    bodies: Vec<Body>,
    /// What each actuator drives (`[[actuator]]`); none means `B = I`.
    drives: Vec<Expr>,
    /// The declared points (`[[point]]`), in file order.
    points: Vec<PointDef>,
}

/// A declared point: in the base frame, or at an offset in a body's frame
/// (origin at a link's joint or a body's centre of mass, axes turned by its angle).
enum PointDef {
    Base([Expr; 2]),
    Attached { body: usize, offset: [Expr; 2] },
}

/// A state of a model: every array in the emitted functions' order.
#[derive(Clone, Debug)]
pub struct State {
    /// Parameter values in file order.
    pub params: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub r: Vec<f64>,
    pub rd: Vec<f64>,
    /// The inputs `a`, in the model's order.
    pub a: Vec<f64>,
}

fn strings(v: Option<&toml::Value>) -> Vec<String> {
    v.and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .map(|x| x.as_str().expect("oracle: a string").to_string())
                .collect()
        })
        .unwrap_or_default()
}

fn expr_at(t: &toml::Value, key: &str) -> Expr {
    parse(
        t.get(key)
            .and_then(|v| v.as_str())
            .unwrap_or_else(|| panic!("oracle: `{key}` is missing")),
    )
}

impl Oracle {
    /// Reads a model file's text (a valid model: this is a test oracle, it panics on anything else).
    pub fn new(text: &str) -> Oracle {
        let doc: toml::Table = text.parse().expect("oracle: TOML");
        let parameters = doc["parameters"]
            .as_table()
            .expect("oracle: [parameters]")
            .iter()
            .map(|(name, p)| {
                let v = &p["value"];
                let value = v.as_float().or(v.as_integer().map(|i| i as f64));
                (name.clone(), value.expect("oracle: a numeric value"))
            })
            .collect();
        let coordinates = &doc["coordinates"];
        let field = doc.get("field").map(|f| {
            let c = strings(f.get("components"));
            [c[0].clone(), c[1].clone()]
        });
        let mut bodies = Vec::new();
        let mut base_angle = None;
        let mut base_position = None;
        if let Some(chain) = doc.get("chain") {
            base_angle = chain
                .get("base_angle")
                .map(|_| expr_at(chain, "base_angle"));
            base_position = chain.get("base_position").map(|p| {
                let p = p.as_array().expect("oracle: [x, y]");
                [parse(p[0].as_str().unwrap()), parse(p[1].as_str().unwrap())]
            });
            for link in chain
                .get("link")
                .and_then(|l| l.as_array())
                .expect("oracle: links")
            {
                bodies.push(Body {
                    name: link.get("name").and_then(|n| n.as_str()).map(String::from),
                    mass: expr_at(link, "mass"),
                    inertia: expr_at(link, "inertia"),
                    geometry: Geometry::Link {
                        joint: link["joint"].as_str().unwrap().to_string(),
                        length: link.get("length").map(|_| expr_at(link, "length")),
                        com: expr_at(link, "com"),
                    },
                });
            }
        }
        for b in doc
            .get("body")
            .and_then(|b| b.as_array())
            .into_iter()
            .flatten()
        {
            let pos = b["position"].as_array().unwrap();
            bodies.push(Body {
                name: b.get("name").and_then(|n| n.as_str()).map(String::from),
                mass: expr_at(b, "mass"),
                inertia: expr_at(b, "inertia"),
                geometry: Geometry::Body {
                    angle: expr_at(b, "angle"),
                    position: [
                        parse(pos[0].as_str().unwrap()),
                        parse(pos[1].as_str().unwrap()),
                    ],
                },
            });
        }
        Oracle {
            parameters,
            generalized: strings(coordinates.get("generalized")),
            prescribed: strings(coordinates.get("prescribed")),
            field,
            inputs: strings(doc["dynamics"].get("inputs")),
            base_angle,
            base_position,
            bodies,
            drives: doc
                .get("actuator")
                .and_then(|a| a.as_array())
                .into_iter()
                .flatten()
                .map(|a| expr_at(a, "drives"))
                .collect(),
            points: Vec::new(),
        }
        .with_points(&doc)
    }

    fn with_points(mut self, doc: &toml::Table) -> Oracle {
        let pair = |v: &toml::Value| -> [Expr; 2] {
            let a = v.as_array().expect("oracle: [x, y]");
            [parse(a[0].as_str().unwrap()), parse(a[1].as_str().unwrap())]
        };
        for p in doc
            .get("point")
            .and_then(|p| p.as_array())
            .into_iter()
            .flatten()
        {
            let def = match p.get("position") {
                Some(position) => PointDef::Base(pair(position)),
                None => {
                    let body = p["body"].as_str().unwrap();
                    PointDef::Attached {
                        body: self
                            .bodies
                            .iter()
                            .position(|b| b.name.as_deref() == Some(body))
                            .unwrap_or_else(|| panic!("oracle: no body `{body}`")),
                        offset: pair(&p["offset"]),
                    }
                }
            };
            self.points.push(def);
        }
        self
    }

    /// The model file's parameter values.
    pub fn values(&self) -> Vec<f64> {
        self.parameters.iter().map(|(_, v)| *v).collect()
    }

    fn input(&self, s: &State, name: &str) -> f64 {
        self.inputs
            .iter()
            .position(|n| n == name)
            .map_or(0.0, |i| s.a[i])
    }

    /// Each body's `(mass, inertia, angle, [x, y])` with the coordinates set by `coordinate`.
    fn bodies(
        &self,
        s: &State,
        coordinate: &dyn Fn(bool, usize) -> Taylor,
    ) -> Vec<(f64, f64, Taylor, [Taylor; 2])> {
        self.frames(s, coordinate)
            .0
            .into_iter()
            .map(|(m, i, th, p, _)| (m, i, th, p))
            .collect()
    }

    /// [`Oracle::bodies`] with each body's frame origin (a link's joint, a body's
    /// centre of mass) after its centre of mass, and the environment of names.
    #[allow(clippy::type_complexity)]
    fn frames<'a>(
        &'a self,
        s: &State,
        coordinate: &dyn Fn(bool, usize) -> Taylor,
    ) -> (
        Vec<(f64, f64, Taylor, [Taylor; 2], [Taylor; 2])>,
        HashMap<&'a str, Taylor>,
    ) {
        let mut env: HashMap<&str, Taylor> = HashMap::new();
        for (i, (n, _)) in self.parameters.iter().enumerate() {
            env.insert(n, Taylor::constant(s.params[i]));
        }
        for (i, n) in self.generalized.iter().enumerate() {
            env.insert(n, coordinate(true, i));
        }
        for (i, n) in self.prescribed.iter().enumerate() {
            env.insert(n, coordinate(false, i));
        }
        let mut out = Vec::new();
        let mut angle = self
            .base_angle
            .as_ref()
            .map_or(Taylor::constant(0.0), |b| eval(b, &env));
        let mut joint = match &self.base_position {
            Some([x, y]) => [eval(x, &env), eval(y, &env)],
            None => [Taylor::constant(0.0); 2],
        };
        for b in &self.bodies {
            let (m, i) = (eval(&b.mass, &env).value(), eval(&b.inertia, &env).value());
            match &b.geometry {
                Geometry::Body { angle, position } => {
                    let p = [eval(&position[0], &env), eval(&position[1], &env)];
                    out.push((m, i, eval(angle, &env), p, p))
                }
                Geometry::Link {
                    joint: q,
                    length,
                    com,
                } => {
                    angle = angle.add(env[q.as_str()]);
                    // The link's axis (−sin φ, cos φ): angles from the upward vertical.
                    let axis = [angle.sin().neg(), angle.cos()];
                    let d = eval(com, &env);
                    out.push((
                        m,
                        i,
                        angle,
                        [joint[0].add(d.mul(axis[0])), joint[1].add(d.mul(axis[1]))],
                        joint,
                    ));
                    if let Some(l) = length {
                        let l = eval(l, &env);
                        joint = [joint[0].add(l.mul(axis[0])), joint[1].add(l.mul(axis[1]))];
                    }
                }
            }
        }
        (out, env)
    }

    /// The bodies along `q(t) = q + q̇ t + ½ q̈ t²` (and `r` likewise, with `r̈` from the inputs).
    fn along_path(&self, s: &State) -> Vec<(f64, f64, Taylor, [Taylor; 2])> {
        let rdd: Vec<f64> = self
            .prescribed
            .iter()
            .map(|r| self.input(s, &format!("{r}_ddot")))
            .collect();
        self.bodies(s, &|generalized, i| {
            if generalized {
                Taylor([s.q[i], s.qd[i], 0.5 * s.qdd[i]])
            } else {
                Taylor([s.r[i], s.rd[i], 0.5 * rdd[i]])
            }
        })
    }

    /// `tau` of a state, one entry per generalized coordinate.
    pub fn tau(&self, s: &State) -> Vec<f64> {
        self.forces(s, true, self.generalized.len())
    }

    /// The generalized force along each prescribed coordinate: what drives the
    /// prescribed motion (it enters the power balance as `ṙᵀ tau_r`).
    pub fn prescribed_forces(&self, s: &State) -> Vec<f64> {
        self.forces(s, false, self.prescribed.len())
    }

    /// Kane's generalized forces along the first `n` coordinates of one role.
    fn forces(&self, s: &State, along_generalized: bool, n: usize) -> Vec<f64> {
        let field = match &self.field {
            Some([x, y]) => [self.input(s, x), self.input(s, y)],
            None => [0.0, 0.0],
        };
        let path = self.along_path(s);
        (0..n)
            .map(|i| {
                let moved = self.bodies(s, &|generalized, j| {
                    let x = if generalized { s.q[j] } else { s.r[j] };
                    let along = generalized == along_generalized && j == i;
                    Taylor([x, if along { 1.0 } else { 0.0 }, 0.0])
                });
                path.iter()
                    .zip(&moved)
                    .map(|((m, inertia, th, p), (_, _, dth, dp))| {
                        m * ((p[0].second() + field[0]) * dp[0].rate()
                            + (p[1].second() + field[1]) * dp[1].rate())
                            + inertia * th.second() * dth.rate()
                    })
                    .sum()
            })
            .collect()
    }

    /// Every point (`com` first, then the declared ones in file order) with the
    /// coordinates set by `coordinate`: the centre of mass weighted by the bodies'
    /// masses, an attached point at `origin + R(θ) offset`.
    fn points(&self, s: &State, coordinate: &dyn Fn(bool, usize) -> Taylor) -> Vec<[Taylor; 2]> {
        let (frames, env) = self.frames(s, coordinate);
        let total: f64 = frames.iter().map(|f| f.0).sum();
        let mut com = [Taylor::constant(0.0); 2];
        for (m, _, _, p, _) in &frames {
            for c in 0..2 {
                com[c] = com[c].add(Taylor::constant(m / total).mul(p[c]));
            }
        }
        let mut out = vec![com];
        for def in &self.points {
            out.push(match def {
                PointDef::Base([x, y]) => [eval(x, &env), eval(y, &env)],
                PointDef::Attached { body, offset } => {
                    let (_, _, th, _, origin) = &frames[*body];
                    let (dx, dy) = (eval(&offset[0], &env), eval(&offset[1], &env));
                    let (sn, cs) = (th.sin(), th.cos());
                    [
                        origin[0].add(dx.mul(cs)).sub(dy.mul(sn)),
                        origin[1].add(dx.mul(sn)).add(dy.mul(cs)),
                    ]
                }
            });
        }
        out
    }

    /// The number of points, `com` included.
    pub fn np(&self) -> usize {
        1 + self.points.len()
    }

    /// Every point's position (`NP × 2`, row-major).
    pub fn point_positions(&self, s: &State) -> Vec<f64> {
        self.points(s, &|generalized, j| {
            Taylor::constant(if generalized { s.q[j] } else { s.r[j] })
        })
        .iter()
        .flat_map(|p| [p[0].value(), p[1].value()])
        .collect()
    }

    /// `∂p/∂(q, r)` (`NP × 2 × (NQ + NR)`, row-major), by directional derivatives.
    pub fn point_jacobians(&self, s: &State) -> Vec<f64> {
        let (nq, nr) = (self.generalized.len(), self.prescribed.len());
        let n = nq + nr;
        let mut j = vec![0.0; self.np() * 2 * n];
        for col in 0..n {
            let moved = self.points(s, &|generalized, i| {
                let x = if generalized { s.q[i] } else { s.r[i] };
                let here = if generalized { i } else { nq + i };
                Taylor([x, if here == col { 1.0 } else { 0.0 }, 0.0])
            });
            for (p, pos) in moved.iter().enumerate() {
                for c in 0..2 {
                    j[(2 * p + c) * n + col] = pos[c].rate();
                }
            }
        }
        j
    }

    /// Each point's acceleration when `q̈ = 0` and `r̈ = 0` (`NP × 2`), along
    /// `q(t) = q + q̇ t`.
    pub fn point_bias(&self, s: &State) -> Vec<f64> {
        self.points(s, &|generalized, i| {
            if generalized {
                Taylor([s.q[i], s.qd[i], 0.0])
            } else {
                Taylor([s.r[i], s.rd[i], 0.0])
            }
        })
        .iter()
        .flat_map(|p| [p[0].second(), p[1].second()])
        .collect()
    }

    /// The number of actuator inputs (the number of coordinates without actuators).
    pub fn nu(&self) -> usize {
        if self.drives.is_empty() {
            self.generalized.len()
        } else {
            self.drives.len()
        }
    }

    /// `B` (row-major, `nq × nu`): `∂(driven quantity)/∂q`, by a directional derivative
    /// per coordinate; the identity without actuators.
    pub fn actuation(&self, s: &State) -> Vec<f64> {
        let (nq, nu) = (self.generalized.len(), self.nu());
        let mut b = vec![0.0; nq * nu];
        if self.drives.is_empty() {
            for i in 0..nq {
                b[i * nu + i] = 1.0;
            }
            return b;
        }
        for i in 0..nq {
            let mut env: HashMap<&str, Taylor> = HashMap::new();
            for (k, (n, _)) in self.parameters.iter().enumerate() {
                env.insert(n, Taylor::constant(s.params[k]));
            }
            for (j, n) in self.generalized.iter().enumerate() {
                env.insert(n, Taylor([s.q[j], if i == j { 1.0 } else { 0.0 }, 0.0]));
            }
            for (j, n) in self.prescribed.iter().enumerate() {
                env.insert(n, Taylor::constant(s.r[j]));
            }
            for (j, d) in self.drives.iter().enumerate() {
                b[i * nu + j] = eval(d, &env).rate();
            }
        }
        b
    }

    /// `q̈` with `M q̈ = B u − C − G a`, `u` given, by Gaussian elimination with
    /// partial pivoting on the oracle's own `M`, `C`, `G`, `B`.
    pub fn forward_dynamics(&self, s: &State, u: &[f64]) -> Vec<f64> {
        let (nq, nu, na) = (self.generalized.len(), self.nu(), self.inputs.len());
        let (m, c, g) = self.parts(s);
        let b = self.actuation(s);
        let mut rows: Vec<Vec<f64>> = (0..nq)
            .map(|i| {
                let mut row: Vec<f64> = m[i * nq..(i + 1) * nq].to_vec();
                let bu: f64 = (0..nu).map(|j| b[i * nu + j] * u[j]).sum();
                let ga: f64 = (0..na).map(|j| g[i * na + j] * s.a[j]).sum();
                row.push(bu - c[i] - ga);
                row
            })
            .collect();
        for col in 0..nq {
            let p = (col..nq)
                .max_by(|&x, &y| rows[x][col].abs().total_cmp(&rows[y][col].abs()))
                .unwrap();
            rows.swap(col, p);
            let pivot = rows[col].clone();
            for (r, row) in rows.iter_mut().enumerate() {
                if r != col {
                    let f = row[col] / pivot[col];
                    for (x, p) in row[col..].iter_mut().zip(&pivot[col..]) {
                        *x -= f * p;
                    }
                }
            }
        }
        (0..nq).map(|i| rows[i][nq] / rows[i][i]).collect()
    }

    /// `(T, V)` of a state, with `V = Σ m (a1 x + a2 y)`.
    pub fn energy(&self, s: &State) -> (f64, f64) {
        let field = match &self.field {
            Some([x, y]) => [self.input(s, x), self.input(s, y)],
            None => [0.0, 0.0],
        };
        let mut t = 0.0;
        let mut v = 0.0;
        for (m, i, th, p) in self.along_path(s) {
            t +=
                0.5 * m * (p[0].rate().powi(2) + p[1].rate().powi(2)) + 0.5 * i * th.rate().powi(2);
            v += m * (field[0] * p[0].value() + field[1] * p[1].value());
        }
        (t, v)
    }

    /// `M` (row-major), `C` and `G` (row-major, joints × inputs) of a state, from `tau`
    /// at unit accelerations and inputs (it is affine in both).
    pub fn parts(&self, s: &State) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (nq, na) = (self.generalized.len(), self.inputs.len());
        let zero = State {
            qdd: vec![0.0; nq],
            a: vec![0.0; na],
            ..s.clone()
        };
        let c = self.tau(&zero);
        let rest = State {
            qd: vec![0.0; nq],
            rd: vec![0.0; s.rd.len()],
            ..zero.clone()
        };
        let base = self.tau(&rest);
        let column = |change: &dyn Fn(&mut State)| -> Vec<f64> {
            let mut x = rest.clone();
            change(&mut x);
            self.tau(&x).iter().zip(&base).map(|(a, b)| a - b).collect()
        };
        let mut m = vec![0.0; nq * nq];
        for j in 0..nq {
            let col = column(&|x| x.qdd[j] = 1.0);
            for i in 0..nq {
                m[i * nq + j] = col[i];
            }
        }
        let mut g = vec![0.0; nq * na];
        for j in 0..na {
            let col = column(&|x| x.a[j] = 1.0);
            for i in 0..nq {
                g[i * na + j] = col[i];
            }
        }
        (m, c, g)
    }
}
