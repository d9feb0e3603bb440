//! A URDF robot projected onto a plane: every link's frame as a planar pose (an
//! angle that is an integer combination of joint coordinates, plus a constant
//! rotation, and an origin as an expression in the coordinates and the named
//! offsets), checked to stay in the plane, then written as a model file.

use super::options::{Field, Options, Plane};
use super::urdf::{Joint, JointType, Link, Robot};
use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile, nearest};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// A linear combination of products: `Σ c · product`, the product a `*`-joined
/// string (`""` is 1). Kept unsimplified: the model's parser normalises it.
#[derive(Clone, Debug, Default)]
struct Expr(Vec<(f64, String)>);

impl Expr {
    fn term(c: f64, product: impl Into<String>) -> Expr {
        if c == 0.0 {
            Expr::default()
        } else {
            Expr(vec![(c, product.into())])
        }
    }
    fn add(mut self, other: Expr) -> Expr {
        self.0.extend(other.0);
        self
    }
    fn scale(&self, c: f64) -> Expr {
        Expr(
            self.0
                .iter()
                .filter(|_| c != 0.0)
                .map(|(k, p)| (k * c, p.clone()))
                .collect(),
        )
    }
    /// Every product multiplied by `factor` (a symbol or `cos(…)`).
    fn times(&self, factor: &str) -> Expr {
        Expr(
            self.0
                .iter()
                .map(|(k, p)| {
                    let p = if p.is_empty() {
                        factor.to_string()
                    } else {
                        format!("{p}*{factor}")
                    };
                    (*k, p)
                })
                .collect(),
        )
    }
    fn text(&self) -> String {
        let mut out = String::new();
        for (i, (c, p)) in self.0.iter().enumerate() {
            let (sign, size) = if *c < 0.0 { ("-", -c) } else { ("+", *c) };
            if i == 0 {
                if sign == "-" {
                    out.push('-');
                }
            } else {
                write!(out, " {sign} ").unwrap();
            }
            match (size == 1.0, p.is_empty()) {
                (_, true) => out.push_str(&number(size)),
                (true, false) => out.push_str(p),
                (false, false) => write!(out, "{}*{p}", number(size)).unwrap(),
            }
        }
        if out.is_empty() { "0".into() } else { out }
    }
}

/// A finite number as TOML and the model grammar read it, with a decimal point.
fn number(x: f64) -> String {
    let s = format!("{x}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

/// An integer combination of coordinates, in order of appearance.
#[derive(Clone, Debug, Default, PartialEq)]
struct Angle(Vec<(i64, String)>);

impl Angle {
    fn plus(&self, sign: i64, q: &str) -> Angle {
        let mut out = self.0.clone();
        match out.iter_mut().find(|(_, n)| n == q) {
            Some(t) => t.0 += sign,
            None => out.push((sign, q.to_string())),
        }
        out.retain(|(c, _)| *c != 0);
        Angle(out)
    }
    fn text(&self) -> String {
        let mut out = String::new();
        for (i, (c, q)) in self.0.iter().enumerate() {
            let (sign, size) = if *c < 0 { ("-", -c) } else { ("+", *c) };
            if i == 0 {
                if sign == "-" {
                    out.push('-');
                }
            } else {
                write!(out, " {sign} ").unwrap();
            }
            if size == 1 {
                out.push_str(q);
            } else {
                write!(out, "{size}*{q}").unwrap();
            }
        }
        if out.is_empty() { "0".into() } else { out }
    }
}

/// `R(φ) (x, y)` with `φ` an angle of coordinates.
fn rotate(angle: &Angle, v: &[Expr; 2]) -> [Expr; 2] {
    if angle.0.is_empty() {
        return v.clone();
    }
    let (c, s) = (
        format!("cos({})", angle.text()),
        format!("sin({})", angle.text()),
    );
    [
        v[0].times(&c).add(v[1].times(&s).scale(-1.0)),
        v[0].times(&s).add(v[1].times(&c)),
    ]
}

/// `R(β) (x, y)` with `β` a constant.
fn rotate_by(beta: f64, v: &[Expr; 2]) -> [Expr; 2] {
    if beta == 0.0 {
        return v.clone();
    }
    let (c, s) = (beta.cos(), beta.sin());
    [
        v[0].scale(c).add(v[1].scale(-s)),
        v[0].scale(s).add(v[1].scale(c)),
    ]
}

/// A link's frame in the plane: orientation `R(angle) R(beta)`, origin `origin`.
#[derive(Clone, Debug, Default)]
struct Frame {
    angle: Angle,
    beta: f64,
    origin: [Expr; 2],
}

/// A named parameter of the model file.
struct Parameter {
    name: String,
    value: f64,
    unit: &'static str,
    description: String,
}

/// The projection's axes: in-plane `u`, `v` (the model's x and y) and the normal `n = u × v`.
struct Axes {
    u: [f64; 3],
    v: [f64; 3],
    n: [f64; 3],
    /// The URDF's letters for `u` and `v`.
    letters: [char; 2],
}

fn axes(plane: Plane) -> Axes {
    let (u, v, letters) = match plane {
        Plane::Xz => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], ['x', 'z']),
        Plane::Yz => ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], ['y', 'z']),
        Plane::Xy => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], ['x', 'y']),
    };
    Axes {
        u,
        v,
        n: cross(u, v),
        letters,
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

type Mat3 = [[f64; 3]; 3];

/// URDF's `rpy`: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
fn rpy_matrix([r, p, y]: [f64; 3]) -> Mat3 {
    let (cr, sr, cp, sp, cy, sy) = (r.cos(), r.sin(), p.cos(), p.sin(), y.cos(), y.sin());
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn apply(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// Geometric tolerance for "in the plane" and "along the normal" (lengths in m,
/// unit vectors): far below any CAD export's precision, far above rounding.
const EPS: f64 = 1e-9;

/// A URDF name as a model-file name: letters, digits and `_`, starting with a letter.
fn identifier(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    while out.contains("__") {
        out = out.replace("__", "_");
    }
    let out = out.trim_matches('_').to_string();
    if out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out
    } else {
        format!("j{out}")
    }
}

/// What the projection produced, before it is written.
struct Projected {
    parameters: Vec<Parameter>,
    /// Moving joints in tree order: `(coordinate name, joint)`.
    coordinates: Vec<(String, usize)>,
    bodies: Vec<BodyOut>,
    /// The chain form when the robot is one, else why not.
    chain: Result<ChainOut, String>,
    /// Links outside the imported tree, and massless links, for the comments.
    skipped: Vec<String>,
}

struct BodyOut {
    name: String,
    link: usize,
    mass: String,
    inertia: String,
    angle: Angle,
    position: [Expr; 2],
}

struct ChainOut {
    base_angle: Angle,
    links: Vec<ChainLink>,
}

struct ChainLink {
    name: String,
    joint: String,
    mass: String,
    inertia: String,
    length: Option<String>,
    com: String,
}

/// Projects the robot and writes the model file's text.
pub(super) fn model_file(
    source: &SourceFile,
    robot: &Robot,
    options: &Options,
    command: &str,
) -> Result<String, Error> {
    let projected = project(source, robot, options)?;
    Ok(write(source, robot, options, command, &projected))
}

fn project(source: &SourceFile, robot: &Robot, options: &Options) -> Result<Projected, Error> {
    let ax = axes(options.plane);
    let mut diagnostics = Vec::new();
    let at = |kind, message: String, span| Diagnostic::at(kind, message, source, span);

    // Names are unique, joints name existing links, each link has one parent.
    let mut link_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(&l.name, i).is_some() {
            diagnostics.push(at(
                ErrorKind::Duplicate,
                format!("link `{}` is declared twice", l.name),
                l.span.clone(),
            ));
        }
    }
    let mut joint_names = BTreeSet::new();
    let mut parent_of: BTreeMap<usize, usize> = BTreeMap::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if !joint_names.insert(joint.name.as_str()) {
            diagnostics.push(at(
                ErrorKind::Duplicate,
                format!("joint `{}` is declared twice", joint.name),
                joint.span.clone(),
            ));
        }
        for (name, span) in [
            (&joint.parent, &joint.parent_span),
            (&joint.child, &joint.child_span),
        ] {
            if !link_index.contains_key(name.as_str()) {
                let hint = nearest(name, robot.links.iter().map(|l| l.name.as_str()))
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                diagnostics.push(at(
                    ErrorKind::UnknownSymbol,
                    format!(
                        "joint `{}` names link `{name}`, which the URDF does not declare{hint}",
                        joint.name
                    ),
                    span.clone(),
                ));
            }
        }
        if let Some(&child) = link_index.get(joint.child.as_str()) {
            if let Some(&other) = parent_of.get(&child) {
                diagnostics.push(at(
                    ErrorKind::Model,
                    format!(
                        "link `{}` is the child of joints `{}` and `{}`: a closed loop, which a tree of joint coordinates cannot hold",
                        joint.child, robot.joints[other].name, joint.name
                    ),
                    joint.child_span.clone(),
                ));
            } else {
                parent_of.insert(child, j);
            }
        }
    }
    if !diagnostics.is_empty() {
        return Err(Error { diagnostics });
    }

    // The base: the given link, or the one root.
    let base = match &options.base {
        Some(name) => match link_index.get(name.as_str()) {
            Some(&i) => i,
            None => {
                let hint = nearest(name, robot.links.iter().map(|l| l.name.as_str()))
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                return Err(Diagnostic::new(
                    ErrorKind::UnknownSymbol,
                    format!("--base `{name}` is not a link of the URDF{hint}"),
                )
                .into());
            }
        },
        None => {
            let roots: Vec<usize> = (0..robot.links.len())
                .filter(|i| !parent_of.contains_key(i))
                .collect();
            match roots.as_slice() {
                [one] => *one,
                [] => {
                    return Err(Diagnostic::new(
                        ErrorKind::Model,
                        "every link is the child of a joint: the joints form a closed loop, so the URDF has no root link",
                    )
                    .into());
                }
                many => {
                    return Err(Diagnostic::new(
                        ErrorKind::Model,
                        format!(
                            "the URDF has {} root links ({}), so it is not one tree; choose one with --base",
                            many.len(),
                            many.iter().map(|&i| format!("`{}`", robot.links[i].name)).collect::<Vec<_>>().join(", ")
                        ),
                    )
                    .into());
                }
            }
        }
    };

    // Children by parent link, in file order.
    let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        children
            .entry(link_index[joint.parent.as_str()])
            .or_default()
            .push(j);
    }

    let mut used_names: BTreeSet<String> = BTreeSet::new();
    let mut unique = |wanted: String| -> String {
        let mut name = wanted.clone();
        let mut n = 2;
        while !used_names.insert(name.clone()) {
            name = format!("{wanted}_{n}");
            n += 1;
        }
        name
    };
    let mut parameters: Vec<Parameter> = Vec::new();
    let mut coordinates: Vec<(String, usize)> = Vec::new();
    let mut bodies: Vec<BodyOut> = Vec::new();
    let mut skipped = Vec::new();
    // The offsets of each joint, by joint: the parameters of its origin's in-plane components.
    let mut joint_offsets: BTreeMap<usize, [Option<String>; 2]> = BTreeMap::new();
    let mut com_offsets: BTreeMap<usize, [Option<String>; 2]> = BTreeMap::new();
    let mut link_mass: BTreeMap<usize, (String, String)> = BTreeMap::new();
    let mut joint_sign: BTreeMap<usize, (i64, f64)> = BTreeMap::new();

    let mut frames: BTreeMap<usize, Frame> = BTreeMap::new();
    frames.insert(base, Frame::default());
    let mut order = vec![base];
    let mut k = 0;
    while k < order.len() {
        let link = order[k];
        k += 1;
        let frame = frames[&link].clone();
        for &j in children.get(&link).into_iter().flatten() {
            let joint = &robot.joints[j];
            let child = link_index[joint.child.as_str()];
            if frames.contains_key(&child) {
                continue;
            }
            if let Some(span) = &joint.mimic {
                diagnostics.push(at(
                    ErrorKind::Unsupported,
                    format!("joint `{}` mimics another joint: a mimic joint is a constraint between coordinates, which the model file cannot state; give it its own coordinate or remove the <mimic>", joint.name),
                    span.clone(),
                ));
                continue;
            }
            match joint.kind {
                JointType::Floating | JointType::Planar => {
                    diagnostics.push(at(
                        ErrorKind::Unsupported,
                        format!(
                            "joint `{}` is {}: only revolute, continuous (as revolute), prismatic and fixed joints map to a planar model; a free base needs its x, y and angle as coordinates written in the model file, or import from the link after it with --base",
                            joint.name,
                            if joint.kind == JointType::Floating { "floating" } else { "planar" }
                        ),
                        joint.span.clone(),
                    ));
                    continue;
                }
                _ => {}
            }
            // The origin's rotation must turn about the normal only.
            let r = rpy_matrix(joint.origin.rpy);
            let rn = apply(&r, ax.n);
            if (0..3).any(|i| (rn[i] - ax.n[i]).abs() > EPS) {
                diagnostics.push(at(
                    ErrorKind::Model,
                    format!("the origin of joint `{}` (rpy {:?}) turns its frame out of the {} plane; only a rotation about the plane's normal keeps the robot planar", joint.name, joint.origin.rpy, options.plane.name()),
                    joint.origin.span.clone(),
                ));
                continue;
            }
            let ru = apply(&r, ax.u);
            let beta_origin = dot(ru, ax.v).atan2(dot(ru, ax.u));
            let normal = dot(joint.origin.xyz, ax.n);
            if normal.abs() > EPS {
                diagnostics.push(at(
                    ErrorKind::Model,
                    format!(
                        "the origin of joint `{}` leaves the {} plane: it is {normal} m along the plane's normal ({}); a planar model keeps every joint in the plane",
                        joint.name,
                        options.plane.name(),
                        ax_name(ax.n)
                    ),
                    joint.origin.span.clone(),
                ));
                continue;
            }
            // The origin's in-plane offset, as named parameters.
            let mut offset: [Option<String>; 2] = [None, None];
            for (c, slot) in offset.iter_mut().enumerate() {
                let value = dot(joint.origin.xyz, [ax.u, ax.v][c]);
                if value != 0.0 {
                    let name = unique(format!("{}_{}", identifier(&joint.name), ax.letters[c]));
                    parameters.push(Parameter {
                        name: name.clone(),
                        value,
                        unit: "m",
                        description: format!(
                            "{} of joint {}'s origin in the frame of link {} (URDF <origin xyz>)",
                            ax.letters[c], joint.name, joint.parent
                        ),
                    });
                    *slot = Some(name);
                }
            }
            let o = [
                offset[0]
                    .as_ref()
                    .map_or_else(Expr::default, |p| Expr::term(1.0, p.clone())),
                offset[1]
                    .as_ref()
                    .map_or_else(Expr::default, |p| Expr::term(1.0, p.clone())),
            ];
            let shift = rotate(&frame.angle, &rotate_by(frame.beta, &o));
            let joint_origin = [
                frame.origin[0].clone().add(shift[0].clone()),
                frame.origin[1].clone().add(shift[1].clone()),
            ];
            let beta = frame.beta + beta_origin;
            let axis_norm = dot(joint.axis, joint.axis).sqrt();
            let axis = joint.axis.map(|x| x / axis_norm.max(f64::MIN_POSITIVE));
            let coordinate = identifier(&joint.name);
            let child_frame = match joint.kind {
                JointType::Fixed => Frame {
                    angle: frame.angle.clone(),
                    beta,
                    origin: joint_origin,
                },
                JointType::Revolute | JointType::Continuous => {
                    let along = dot(axis, ax.n);
                    if axis_norm == 0.0 || (along.abs() - 1.0).abs() > EPS {
                        diagnostics.push(at(
                            ErrorKind::Model,
                            format!(
                                "the axis of joint `{}` is ({} {} {}), not normal to the {} plane; a planar model's revolute joints turn about the normal, {} (or its opposite)",
                                joint.name, joint.axis[0], joint.axis[1], joint.axis[2], options.plane.name(), ax_name(ax.n)
                            ),
                            joint.axis_span.clone(),
                        ));
                        continue;
                    }
                    let sign = if along > 0.0 { 1 } else { -1 };
                    joint_sign.insert(j, (sign, beta_origin));
                    coordinates.push((coordinate.clone(), j));
                    Frame {
                        angle: frame.angle.plus(sign, &coordinate),
                        beta,
                        origin: joint_origin,
                    }
                }
                JointType::Prismatic => {
                    if axis_norm == 0.0 || dot(axis, ax.n).abs() > EPS {
                        diagnostics.push(at(
                            ErrorKind::Model,
                            format!(
                                "the axis of prismatic joint `{}` is ({} {} {}), which leaves the {} plane; a planar model's prismatic joints slide in the plane",
                                joint.name, joint.axis[0], joint.axis[1], joint.axis[2], options.plane.name()
                            ),
                            joint.axis_span.clone(),
                        ));
                        continue;
                    }
                    coordinates.push((coordinate.clone(), j));
                    joint_sign.insert(j, (0, beta_origin));
                    let d = rotate_by(
                        beta,
                        &[
                            Expr::term(dot(axis, ax.u), ""),
                            Expr::term(dot(axis, ax.v), ""),
                        ],
                    );
                    let slide = rotate(
                        &frame.angle,
                        &[d[0].times(&coordinate), d[1].times(&coordinate)],
                    );
                    Frame {
                        angle: frame.angle.clone(),
                        beta,
                        origin: [
                            joint_origin[0].clone().add(slide[0].clone()),
                            joint_origin[1].clone().add(slide[1].clone()),
                        ],
                    }
                }
                JointType::Floating | JointType::Planar => unreachable!("refused above"),
            };
            joint_offsets.insert(j, offset);
            frames.insert(child, child_frame);
            order.push(child);
        }
    }
    if !diagnostics.is_empty() {
        return Err(Error { diagnostics });
    }

    // Bodies: every link of the tree with an inertial and a positive mass.
    for &l in &order {
        let link: &Link = &robot.links[l];
        let frame = &frames[&l];
        let Some(inertial) = &link.inertial else {
            if link.has_geometry {
                diagnostics.push(at(
                    ErrorKind::Model,
                    format!("link `{}` has geometry but no <inertial>: its mass and inertia are unknown (a mesh-only link); add an <inertial>, or remove the geometry if it is a massless frame", link.name),
                    link.span.clone(),
                ));
            } else {
                skipped.push(format!(
                    "link {} has no <inertial>: a massless frame",
                    link.name
                ));
            }
            continue;
        };
        if inertial.mass == 0.0 {
            skipped.push(format!("link {} has zero mass", link.name));
            continue;
        }
        let r = rpy_matrix(inertial.origin.rpy);
        let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia;
        let tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        // I in the link frame: R I Rᵀ.
        let mut link_tensor = [[0.0; 3]; 3];
        for (a, row) in link_tensor.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x = (0..3)
                    .map(|i| {
                        (0..3)
                            .map(|j| r[a][i] * tensor[i][j] * r[b][j])
                            .sum::<f64>()
                    })
                    .sum();
            }
        }
        let quad = |a: [f64; 3], b: [f64; 3]| dot(a, apply(&link_tensor, b));
        let largest = (0..3).map(|i| link_tensor[i][i].abs()).fold(0.0, f64::max);
        let rotated = inertial.origin.rpy != [0.0; 3];
        for (c, in_plane) in [ax.u, ax.v].into_iter().enumerate() {
            let coupling = quad(in_plane, ax.n);
            if coupling.abs() > options.tolerance * largest {
                // The URDF's own entry (its sign, not that of the normal's direction).
                let shown = if rotated {
                    coupling
                } else {
                    link_tensor[axis_index(in_plane)][axis_index(ax.n)]
                };
                let entry = if rotated {
                    format!(
                        "the product of inertia of {} and the normal in the link frame (the <inertial> is rotated by rpy {:?})",
                        ax.letters[c], inertial.origin.rpy
                    )
                } else {
                    format!("i{}", entry_name(in_plane, ax.n))
                };
                diagnostics.push(at(
                    ErrorKind::Model,
                    format!(
                        "the inertia of link `{}` couples the plane to its normal: {entry} = {shown} is {:.3} % of the largest diagonal entry ({largest}), above --tolerance {:e} of it; planar motion then needs a torque out of the plane. Fix the CAD export or raise --tolerance to drop it",
                        link.name,
                        100.0 * coupling.abs() / largest.max(f64::MIN_POSITIVE),
                        options.tolerance
                    ),
                    inertial.inertia_span.clone(),
                ));
            }
        }
        let link_id = identifier(&link.name);
        let mass = unique(format!("m_{link_id}"));
        parameters.push(Parameter {
            name: mass.clone(),
            value: inertial.mass,
            unit: "kg",
            description: format!("mass of link {} (URDF <mass>)", link.name),
        });
        let inertia = unique(format!("I_{link_id}"));
        let inn = quad(ax.n, ax.n);
        parameters.push(Parameter {
            name: inertia.clone(),
            value: inn,
            unit: "kg m^2",
            description: format!(
                "inertia of link {} about its centre of mass and the plane's normal (URDF <inertia> i{}{})",
                link.name,
                entry_name(ax.n, ax.n),
                if rotated { ", in the rotated inertial frame" } else { "" }
            ),
        });
        let mut com: [Option<String>; 2] = [None, None];
        for (c, slot) in com.iter_mut().enumerate() {
            let value = dot(inertial.origin.xyz, [ax.u, ax.v][c]);
            if value != 0.0 {
                let name = unique(format!("{link_id}_com_{}", ax.letters[c]));
                parameters.push(Parameter {
                    name: name.clone(),
                    value,
                    unit: "m",
                    description: format!(
                        "{} of link {}'s centre of mass in its frame (URDF <inertial><origin xyz>)",
                        ax.letters[c], link.name
                    ),
                });
                *slot = Some(name);
            }
        }
        let d = [
            com[0]
                .as_ref()
                .map_or_else(Expr::default, |p| Expr::term(1.0, p.clone())),
            com[1]
                .as_ref()
                .map_or_else(Expr::default, |p| Expr::term(1.0, p.clone())),
        ];
        let shift = rotate(&frame.angle, &rotate_by(frame.beta, &d));
        bodies.push(BodyOut {
            name: link_id,
            link: l,
            mass: mass.clone(),
            inertia: inertia.clone(),
            angle: frame.angle.clone(),
            position: [
                frame.origin[0].clone().add(shift[0].clone()),
                frame.origin[1].clone().add(shift[1].clone()),
            ],
        });
        com_offsets.insert(l, com);
        link_mass.insert(l, (mass, inertia));
    }
    if !diagnostics.is_empty() {
        return Err(Error { diagnostics });
    }
    // Every coordinate must move some mass, or M is singular: say so at the joint.
    let mut moving: BTreeSet<usize> = BTreeSet::new();
    for b in &bodies {
        let mut l = b.link;
        while let Some(&j) = parent_of.get(&l) {
            if l == base {
                break;
            }
            moving.insert(j);
            l = link_index[robot.joints[j].parent.as_str()];
        }
    }
    for (_, j) in &coordinates {
        if !moving.contains(j) {
            let joint = &robot.joints[*j];
            diagnostics.push(at(
                ErrorKind::Model,
                format!("joint `{}` moves no link with mass (link `{}` and every link after it have no <inertial> or zero mass), so its coordinate would make M singular", joint.name, joint.child),
                joint.span.clone(),
            ));
        }
    }
    if !diagnostics.is_empty() {
        return Err(Error { diagnostics });
    }
    for (l, link) in robot.links.iter().enumerate() {
        if !frames.contains_key(&l) {
            skipped.push(format!(
                "link {} is not in the tree under {}",
                link.name, robot.links[base].name
            ));
        }
    }

    let chain = chain_form(
        robot,
        &order,
        &parent_of,
        &joint_sign,
        &joint_offsets,
        &com_offsets,
        &link_mass,
        base,
    );
    Ok(Projected {
        parameters,
        coordinates,
        bodies,
        chain,
        skipped,
    })
}

/// The URDF entry name of `i<a><b>` for two axes (each ± a unit vector).
fn entry_name(a: [f64; 3], b: [f64; 3]) -> String {
    let letter = |v: [f64; 3]| {
        ['x', 'y', 'z'][(0..3)
            .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
            .unwrap_or(0)]
    };
    let mut pair = [letter(a), letter(b)];
    pair.sort();
    pair.iter().collect()
}

/// The index (0, 1, 2 for x, y, z) of a unit axis.
fn axis_index(v: [f64; 3]) -> usize {
    (0..3)
        .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
        .unwrap_or(0)
}

/// `+y`, `-y`, … for a unit axis.
fn ax_name(v: [f64; 3]) -> String {
    let i = (0..3)
        .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
        .unwrap_or(0);
    format!(
        "{}{}",
        if v[i] < 0.0 { "-" } else { "+" },
        ['x', 'y', 'z'][i]
    )
}

/// The robot as a `[chain]`, when it is one: a serial tree; leading massless
/// links on revolute joints at the origin make the base angle; after them every
/// joint revolute about `+n` with no constant rotation, its origin on the parent
/// link's axis (the parent's length) and every centre of mass on its link's axis.
#[allow(clippy::too_many_arguments)]
fn chain_form(
    robot: &Robot,
    order: &[usize],
    parent_of: &BTreeMap<usize, usize>,
    joint_sign: &BTreeMap<usize, (i64, f64)>,
    joint_offsets: &BTreeMap<usize, [Option<String>; 2]>,
    com_offsets: &BTreeMap<usize, [Option<String>; 2]>,
    link_mass: &BTreeMap<usize, (String, String)>,
    base: usize,
) -> Result<ChainOut, String> {
    for &l in order {
        let kids = order
            .iter()
            .filter(|&&o| o != base && robot.joints[parent_of[&o]].parent == robot.links[l].name)
            .count();
        if kids > 1 {
            return Err(format!(
                "link {} has {kids} child joints (a tree, not a chain)",
                robot.links[l].name
            ));
        }
    }
    let mut base_angle = Angle::default();
    let mut links: Vec<ChainLink> = Vec::new();
    for &l in order.iter().skip(1) {
        let j = parent_of[&l];
        let joint: &Joint = &robot.joints[j];
        let Some(&(sign, beta)) = joint_sign.get(&j) else {
            return Err(format!(
                "joint {} is {}",
                joint.name,
                if joint.kind == JointType::Fixed {
                    "fixed"
                } else {
                    "prismatic"
                }
            ));
        };
        if sign != 1 || beta != 0.0 {
            return Err(format!(
                "joint {} {}",
                joint.name,
                if sign == 0 {
                    "is prismatic".to_string()
                } else if sign != 1 {
                    "turns about the opposite of the plane's normal".to_string()
                } else {
                    "has a constant rotation in its origin".to_string()
                }
            ));
        }
        let offset = &joint_offsets[&j];
        if offset[0].is_some() {
            return Err(format!(
                "joint {}'s origin is off its parent link's axis",
                joint.name
            ));
        }
        let coordinate = identifier(&joint.name);
        match link_mass.get(&l) {
            None if links.is_empty() && offset[1].is_none() => {
                base_angle = base_angle.plus(1, &coordinate);
                continue;
            }
            None => {
                return Err(format!(
                    "link {} is massless after the chain's first link",
                    robot.links[l].name
                ));
            }
            Some((mass, inertia)) => {
                match (links.last_mut(), &offset[1]) {
                    (Some(prev), length) => prev.length = length.clone(),
                    (None, Some(_)) => {
                        return Err(format!("joint {} is not at the base's origin", joint.name));
                    }
                    (None, None) => {}
                }
                let com = &com_offsets[&l];
                if com[0].is_some() {
                    return Err(format!(
                        "link {}'s centre of mass is off its axis",
                        robot.links[l].name
                    ));
                }
                links.push(ChainLink {
                    name: identifier(&robot.links[l].name),
                    joint: coordinate,
                    mass: mass.clone(),
                    inertia: inertia.clone(),
                    length: None,
                    com: com[1].clone().unwrap_or_else(|| "0".to_string()),
                });
            }
        }
    }
    if links.is_empty() {
        return Err("no link has mass".to_string());
    }
    Ok(ChainOut { base_angle, links })
}

fn write(
    source: &SourceFile,
    robot: &Robot,
    options: &Options,
    command: &str,
    p: &Projected,
) -> String {
    let ax = axes(options.plane);
    let [u, v] = ax.letters;
    let plane = options.plane.name();
    let mut out = String::new();
    let prescribed: Vec<&String> = p
        .coordinates
        .iter()
        .map(|(c, _)| c)
        .filter(|c| options.prescribed.iter().any(|x| identifier(x) == **c))
        .collect();
    let generalized: Vec<&String> = p
        .coordinates
        .iter()
        .map(|(c, _)| c)
        .filter(|c| !prescribed.contains(c))
        .collect();
    writeln!(out, "# Imported from {} by `{command}`.", source.path).unwrap();
    writeln!(
        out,
        "# Do not edit the numbers here: change the URDF and import again."
    )
    .unwrap();
    writeln!(out, "#").unwrap();
    writeln!(
        out,
        "# Projection: the URDF's {plane} plane. Its {u} axis is the model's x and its {v} axis the"
    )
    .unwrap();
    writeln!(out, "# model's y (\"up\"); the plane's normal is {} ({u} × {v}). Angles are measured from the model's", ax_name(ax.n)).unwrap();
    writeln!(out, "# upward vertical ({v}), counter-clockwise positive as seen with {u} to the right and {v} up, i.e.").unwrap();
    writeln!(
        out,
        "# turning about {}: a joint whose URDF axis is {} adds its coordinate to the link's",
        ax_name(ax.n),
        ax_name(ax.n)
    )
    .unwrap();
    writeln!(
        out,
        "# angle, one whose axis is the opposite subtracts it. Each coordinate is its URDF joint's"
    )
    .unwrap();
    writeln!(
        out,
        "# position, under the joint's name. A link's axis at angle 0 points along {v}."
    )
    .unwrap();
    match options.field {
        Field::None => writeln!(out, "# No field: gravity is not in the plane (or ignored).").unwrap(),
        Field::Gravity => writeln!(out, "# The field (a1, a2) is gravity only: a1 = 0, a2 = +g (+9.81: gravity points along -{v}).").unwrap(),
        Field::Base => writeln!(out, "# The field (a1, a2) is the base's acceleration minus gravity: a1 = the base's {u} acceleration,\n# a2 = its {v} acceleration + g (+9.81 at rest: gravity points along -{v}).").unwrap(),
    }
    for s in &p.skipped {
        writeln!(out, "# Not a body: {s}.").unwrap();
    }
    if let Err(why) = &p.chain {
        writeln!(out, "# Written as explicit bodies, not a chain: {why}.").unwrap();
    }
    writeln!(out).unwrap();
    writeln!(out, "name = \"{}\"", identifier(&robot.name)).unwrap();
    writeln!(
        out,
        "title = \"{} (imported from URDF, {plane} plane)\"",
        robot.name.replace('"', "'")
    )
    .unwrap();
    writeln!(out, "notes = \"\"\"").unwrap();
    writeln!(
        out,
        "Imported from {}: the URDF's {plane} plane, {u} to the right and {v} up; angles from the",
        source.path.replace('"', "'")
    )
    .unwrap();
    writeln!(
        out,
        "upward vertical ({v}), counter-clockwise positive (about {}).\"\"\"",
        ax_name(ax.n)
    )
    .unwrap();
    writeln!(out).unwrap();
    writeln!(out, "[coordinates]").unwrap();
    let list = |v: &[&String]| {
        v.iter()
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(out, "generalized = [{}]", list(&generalized)).unwrap();
    if !prescribed.is_empty() {
        writeln!(out, "prescribed = [{}]", list(&prescribed)).unwrap();
    }
    writeln!(out).unwrap();
    writeln!(out, "[parameters]").unwrap();
    for par in &p.parameters {
        writeln!(
            out,
            "{} = {{ value = {}, unit = \"{}\", description = \"{}\" }}",
            par.name,
            number(par.value),
            par.unit,
            par.description.replace('"', "'")
        )
        .unwrap();
    }
    writeln!(out).unwrap();
    let mut inputs: Vec<String> = Vec::new();
    if options.field != Field::None {
        writeln!(out, "[field]").unwrap();
        writeln!(out, "components = [\"a1\", \"a2\"]").unwrap();
        writeln!(out).unwrap();
        inputs.extend(["a1".to_string(), "a2".to_string()]);
    }
    inputs.extend(prescribed.iter().map(|r| format!("{r}_ddot")));
    writeln!(out, "[dynamics]").unwrap();
    writeln!(
        out,
        "inputs = [{}]",
        inputs
            .iter()
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    writeln!(out).unwrap();
    // Where each body's numbers came from.
    let origin = |out: &mut String, body: &BodyOut| {
        let link = &robot.links[body.link];
        let line = source.locate(link.span.clone()).line;
        writeln!(out, "# URDF link {}, line {line}", link.name).unwrap();
    };
    match &p.chain {
        Ok(chain) => {
            writeln!(out, "[chain]").unwrap();
            if !chain.base_angle.0.is_empty() {
                writeln!(out, "base_angle = \"{}\"", chain.base_angle.text()).unwrap();
            }
            for (link, body) in chain.links.iter().zip(&p.bodies) {
                writeln!(out).unwrap();
                origin(&mut out, body);
                writeln!(out, "[[chain.link]]").unwrap();
                writeln!(out, "name = \"{}\"", link.name).unwrap();
                writeln!(out, "joint = \"{}\"", link.joint).unwrap();
                writeln!(out, "mass = \"{}\"", link.mass).unwrap();
                writeln!(out, "inertia = \"{}\"", link.inertia).unwrap();
                if let Some(l) = &link.length {
                    writeln!(out, "length = \"{l}\"").unwrap();
                }
                writeln!(out, "com = \"{}\"", link.com).unwrap();
            }
        }
        Err(_) => {
            for body in &p.bodies {
                origin(&mut out, body);
                writeln!(out, "[[body]]").unwrap();
                writeln!(out, "name = \"{}\"", body.name).unwrap();
                writeln!(out, "mass = \"{}\"", body.mass).unwrap();
                writeln!(out, "inertia = \"{}\"", body.inertia).unwrap();
                writeln!(out, "angle = \"{}\"", body.angle.text()).unwrap();
                writeln!(
                    out,
                    "position = [\"{}\", \"{}\"]",
                    body.position[0].text(),
                    body.position[1].text()
                )
                .unwrap();
                writeln!(out).unwrap();
            }
        }
    }
    out
}
