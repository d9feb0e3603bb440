//! The tree projected onto the plane. Walking from the base, each joint is checked
//! to keep the robot in the plane and gives its child link's frame, a planar pose
//! (an angle that is an integer combination of joint coordinates plus a constant
//! rotation, and an origin that is an expression in the coordinates and the named
//! offsets); then each link with mass becomes a body at its centre of mass, with
//! its inertia about the plane's normal.
//!
//! Every refusal is a diagnostic at the URDF's text; all of a step's refusals are
//! reported together, and the next step runs only when there are none.

use super::bodies::{self, Body, Outcome};
use super::expr::{Expr, Frame, named, plus, rotate, rotate_by};
use super::names::{Parameter, Parameters, identifier};
use super::options::Options;
use super::spatial::{Axes, EPS, apply, axis_name, dot, rpy_matrix};
use super::tree::Tree;
use super::urdf::{Joint, JointType};
use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile};
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

/// What the projection produced, before it is written.
pub(super) struct Projected {
    pub(super) parameters: Vec<Parameter>,
    /// Moving joints in tree order: `(coordinate name, joint)`.
    pub(super) coordinates: Vec<(String, usize)>,
    /// The links of the tree, breadth first from the base.
    pub(super) order: Vec<usize>,
    /// Each joint of the tree, by index.
    pub(super) joints: BTreeMap<usize, Placed>,
    /// The links with mass, in tree order.
    pub(super) bodies: Vec<Body>,
    /// Links outside the imported tree, and massless links, for the comments.
    pub(super) skipped: Vec<String>,
}

/// A joint of the tree as the projection placed it.
pub(super) struct Placed {
    /// The parameters of its origin's in-plane components, `None` where zero.
    pub(super) offset: [Option<String>; 2],
    /// `(sign, β)`: sign ±1 for a revolute joint turning about ±the normal, 0 for a
    /// prismatic one, and β the constant rotation of its origin; `None` when fixed.
    pub(super) turn: Option<(i64, f64)>,
}

/// How a joint moves its child, once its axis is known to suit the plane.
enum Motion {
    Fixed,
    /// Turning about the normal (+1) or its opposite (−1).
    Turn(i64),
    /// Sliding along this unit axis of the joint frame.
    Slide([f64; 3]),
}

/// Projects the tree onto the plane of `options`.
pub(super) fn project(
    source: &SourceFile,
    tree: &Tree,
    options: &Options,
) -> Result<Projected, Error> {
    let mut p = Projector {
        source,
        tree,
        options,
        ax: Axes::of(options.plane),
        diagnostics: Vec::new(),
        parameters: Parameters::default(),
        coordinates: Vec::new(),
        frames: BTreeMap::new(),
        order: Vec::new(),
        joints: BTreeMap::new(),
        bodies: Vec::new(),
        skipped: Vec::new(),
    };
    p.walk();
    p.refusals()?;
    p.bodies();
    p.refusals()?;
    p.every_coordinate_moves_mass();
    p.refusals()?;
    p.skip_links_outside_the_tree();
    Ok(Projected {
        parameters: p.parameters.list,
        coordinates: p.coordinates,
        order: p.order,
        joints: p.joints,
        bodies: p.bodies,
        skipped: p.skipped,
    })
}

/// The projection as it goes: what it has placed so far and what it refused.
struct Projector<'a> {
    source: &'a SourceFile,
    tree: &'a Tree<'a>,
    options: &'a Options,
    ax: Axes,
    diagnostics: Vec<Diagnostic>,
    parameters: Parameters,
    coordinates: Vec<(String, usize)>,
    frames: BTreeMap<usize, Frame>,
    order: Vec<usize>,
    joints: BTreeMap<usize, Placed>,
    bodies: Vec<Body>,
    skipped: Vec<String>,
}

impl Projector<'_> {
    /// A refusal at `span` of the URDF's text.
    fn refuse(&self, kind: ErrorKind, message: String, span: Range<usize>) -> Error {
        Diagnostic::at(kind, message, self.source, span).into()
    }

    /// The refusals so far, as one error.
    fn refusals(&mut self) -> Result<(), Error> {
        if self.diagnostics.is_empty() {
            Ok(())
        } else {
            Err(Error {
                diagnostics: std::mem::take(&mut self.diagnostics),
            })
        }
    }

    /// Every link's frame, breadth first from the base; a refused joint's subtree
    /// is left out (its refusal is reported).
    fn walk(&mut self) {
        let base = self.tree.base;
        self.frames.insert(base, Frame::default());
        self.order.push(base);
        let tree = self.tree;
        let mut k = 0;
        while k < self.order.len() {
            let link = self.order[k];
            k += 1;
            let frame = self.frames[&link].clone();
            for &j in tree.child_joints(link) {
                let child = tree.child_link(j);
                if self.frames.contains_key(&child) {
                    continue;
                }
                match self.place(j, &frame) {
                    Ok(child_frame) => {
                        self.frames.insert(child, child_frame);
                        self.order.push(child);
                    }
                    Err(refusal) => self.diagnostics.extend(refusal.diagnostics),
                }
            }
        }
    }

    /// The frame of joint `j`'s child, given the frame of its parent.
    fn place(&mut self, j: usize, frame: &Frame) -> Result<Frame, Error> {
        let tree = self.tree;
        let joint = &tree.robot.joints[j];
        self.supported(joint)?;
        let beta_origin = self.origin_turn(joint)?;
        let motion = self.motion(joint)?;
        let offset = self.offset_parameters(joint);
        let origin = frame.point(&named(&offset));
        let beta = frame.beta + beta_origin;
        let coordinate = identifier(&joint.name);
        let (angle, origin, turn) = match motion {
            Motion::Fixed => (frame.angle.clone(), origin, None),
            Motion::Turn(sign) => (
                frame.angle.plus(sign, &coordinate),
                origin,
                Some((sign, beta_origin)),
            ),
            Motion::Slide(axis) => {
                // The slide is along the axis turned into the child's frame.
                let [u, v] = self.ax.in_plane();
                let d = rotate_by(
                    beta,
                    &[Expr::constant(dot(axis, u)), Expr::constant(dot(axis, v))],
                );
                let slide = rotate(
                    &frame.angle,
                    &[d[0].times_name(&coordinate), d[1].times_name(&coordinate)],
                );
                (
                    frame.angle.clone(),
                    plus(&origin, &slide),
                    Some((0, beta_origin)),
                )
            }
        };
        if turn.is_some() {
            self.coordinates.push((coordinate, j));
        }
        self.joints.insert(j, Placed { offset, turn });
        Ok(Frame {
            angle,
            beta,
            origin,
        })
    }

    /// Refuses a mimic joint and the joint types with more than one coordinate.
    fn supported(&self, joint: &Joint) -> Result<(), Error> {
        if let Some(span) = &joint.mimic {
            return Err(self.refuse(
                ErrorKind::Unsupported,
                format!("joint `{}` mimics another joint: a mimic joint is a constraint between coordinates, which the model file cannot state; give it its own coordinate or remove the <mimic>", joint.name),
                span.clone(),
            ));
        }
        match joint.kind {
            JointType::Floating | JointType::Planar => Err(self.refuse(
                ErrorKind::Unsupported,
                format!(
                    "joint `{}` is {}: only revolute, continuous (as revolute), prismatic and fixed joints map to a planar model; a free base needs its x, y and angle as coordinates written in the model file, or import from the link after it with --base",
                    joint.name,
                    if joint.kind == JointType::Floating { "floating" } else { "planar" }
                ),
                joint.span.clone(),
            )),
            _ => Ok(()),
        }
    }

    /// The constant rotation of the joint's origin in the plane, once the origin is
    /// known to turn about the normal only and to lie in the plane.
    fn origin_turn(&self, joint: &Joint) -> Result<f64, Error> {
        let ax = &self.ax;
        let r = rpy_matrix(joint.origin.rpy);
        let rn = apply(&r, ax.n);
        if (0..3).any(|i| (rn[i] - ax.n[i]).abs() > EPS) {
            return Err(self.refuse(
                ErrorKind::Model,
                format!("the origin of joint `{}` (rpy {:?}) turns its frame out of the {} plane; only a rotation about the plane's normal keeps the robot planar", joint.name, joint.origin.rpy, self.options.plane.name()),
                joint.origin.span.clone(),
            ));
        }
        let normal = dot(joint.origin.xyz, ax.n);
        if normal.abs() > EPS {
            return Err(self.refuse(
                ErrorKind::Model,
                format!(
                    "the origin of joint `{}` leaves the {} plane: it is {normal} m along the plane's normal ({}); a planar model keeps every joint in the plane",
                    joint.name,
                    self.options.plane.name(),
                    axis_name(ax.n)
                ),
                joint.origin.span.clone(),
            ));
        }
        let ru = apply(&r, ax.u);
        Ok(dot(ru, ax.v).atan2(dot(ru, ax.u)))
    }

    /// How the joint moves, once its axis is known to suit the plane: a revolute
    /// joint's is the normal (or its opposite), a prismatic joint's lies in the plane.
    fn motion(&self, joint: &Joint) -> Result<Motion, Error> {
        let n = self.ax.n;
        let axis_norm = dot(joint.axis, joint.axis).sqrt();
        let axis = joint.axis.map(|x| x / axis_norm.max(f64::MIN_POSITIVE));
        let [x, y, z] = joint.axis;
        let plane = self.options.plane.name();
        match joint.kind {
            JointType::Fixed => Ok(Motion::Fixed),
            JointType::Revolute | JointType::Continuous => {
                let along = dot(axis, n);
                if axis_norm == 0.0 || (along.abs() - 1.0).abs() > EPS {
                    return Err(self.refuse(
                        ErrorKind::Model,
                        format!(
                            "the axis of joint `{}` is ({x} {y} {z}), not normal to the {plane} plane; a planar model's revolute joints turn about the normal, {} (or its opposite)",
                            joint.name, axis_name(n)
                        ),
                        joint.axis_span.clone(),
                    ));
                }
                Ok(Motion::Turn(if along > 0.0 { 1 } else { -1 }))
            }
            JointType::Prismatic => {
                if axis_norm == 0.0 || dot(axis, n).abs() > EPS {
                    return Err(self.refuse(
                        ErrorKind::Model,
                        format!(
                            "the axis of prismatic joint `{}` is ({x} {y} {z}), which leaves the {plane} plane; a planar model's prismatic joints slide in the plane",
                            joint.name
                        ),
                        joint.axis_span.clone(),
                    ));
                }
                Ok(Motion::Slide(axis))
            }
            JointType::Floating | JointType::Planar => unreachable!("refused by `supported`"),
        }
    }

    /// The joint origin's in-plane offset, as named parameters.
    fn offset_parameters(&mut self, joint: &Joint) -> [Option<String>; 2] {
        let (axes, letters) = (self.ax.in_plane(), self.ax.letters);
        let mut offset = [None, None];
        for (c, slot) in offset.iter_mut().enumerate() {
            let value = dot(joint.origin.xyz, axes[c]);
            if value != 0.0 {
                let name = self.parameters.add(
                    format!("{}_{}", identifier(&joint.name), letters[c]),
                    value,
                    "m",
                    format!(
                        "{} of joint {}'s origin in the frame of link {} (URDF <origin xyz>)",
                        letters[c], joint.name, joint.parent
                    ),
                );
                *slot = Some(name);
            }
        }
        offset
    }

    /// Each link of the tree with mass as a body, in tree order.
    fn bodies(&mut self) {
        let links = &self.tree.robot.links;
        for &l in &self.order {
            match bodies::body(
                self.source,
                self.options,
                l,
                &links[l],
                &self.frames[&l],
                &mut self.parameters,
            ) {
                Ok(Outcome::Body(b)) => self.bodies.push(b),
                Ok(Outcome::Skipped(why)) => self.skipped.push(why),
                Err(refusals) => self.diagnostics.extend(refusals),
            }
        }
    }

    /// Refuses a coordinate that moves no body: M would be singular. Said at the joint.
    fn every_coordinate_moves_mass(&mut self) {
        let tree = self.tree;
        let mut moving: BTreeSet<usize> = BTreeSet::new();
        for b in &self.bodies {
            let mut l = b.link;
            while let Some(&j) = tree.parent_of.get(&l) {
                if l == tree.base {
                    break;
                }
                moving.insert(j);
                l = tree.parent_link(j);
            }
        }
        for (_, j) in &self.coordinates {
            if !moving.contains(j) {
                let joint = &tree.robot.joints[*j];
                self.diagnostics.push(Diagnostic::at(
                    ErrorKind::Model,
                    format!("joint `{}` moves no link with mass (link `{}` and every link after it have no <inertial> or zero mass), so its coordinate would make M singular", joint.name, joint.child),
                    self.source,
                    joint.span.clone(),
                ));
            }
        }
    }

    fn skip_links_outside_the_tree(&mut self) {
        let robot = self.tree.robot;
        for (l, link) in robot.links.iter().enumerate() {
            if !self.frames.contains_key(&l) {
                self.skipped.push(format!(
                    "link {} is not in the tree under {}",
                    link.name, robot.links[self.tree.base].name
                ));
            }
        }
    }
}
