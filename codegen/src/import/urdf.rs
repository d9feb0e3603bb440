//! A URDF file read into plain data, each element keeping its byte range so that
//! every later error can point at the text. Only what a planar model needs is
//! read (links' inertials and whether they have geometry; joints' type, parent,
//! child, origin, axis, mimic); everything else is ignored, as URDF readers do.

use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile};
use std::ops::Range;

/// A pose `xyz` (m) and `rpy` (rad, fixed-axis roll, pitch, yaw) of an `<origin>`.
#[derive(Clone, Debug, Default)]
pub(super) struct Pose {
    pub(super) xyz: [f64; 3],
    pub(super) rpy: [f64; 3],
    /// The `<origin>` element, or the element that lacks one.
    pub(super) span: Range<usize>,
}

/// A link's `<inertial>`.
#[derive(Clone, Debug)]
pub(super) struct Inertial {
    pub(super) origin: Pose,
    pub(super) mass: f64,
    /// `ixx, ixy, ixz, iyy, iyz, izz` about the centre of mass, in the inertial frame.
    pub(super) inertia: [f64; 6],
    pub(super) inertia_span: Range<usize>,
}

/// A `<link>`.
#[derive(Clone, Debug)]
pub(super) struct Link {
    pub(super) name: String,
    pub(super) span: Range<usize>,
    pub(super) inertial: Option<Inertial>,
    /// Whether it has `<visual>` or `<collision>` geometry.
    pub(super) has_geometry: bool,
}

/// The `type` of a `<joint>`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

/// A `<joint>`.
#[derive(Clone, Debug)]
pub(super) struct Joint {
    pub(super) name: String,
    pub(super) span: Range<usize>,
    pub(super) kind: JointType,
    pub(super) parent: String,
    pub(super) parent_span: Range<usize>,
    pub(super) child: String,
    pub(super) child_span: Range<usize>,
    pub(super) origin: Pose,
    /// The axis in the joint frame (URDF's default `1 0 0` when absent).
    pub(super) axis: [f64; 3],
    pub(super) axis_span: Range<usize>,
    /// The `<mimic>` element, if any.
    pub(super) mimic: Option<Range<usize>>,
}

/// A robot: its name, links and joints in file order.
#[derive(Clone, Debug)]
pub(super) struct Robot {
    pub(super) name: String,
    pub(super) links: Vec<Link>,
    pub(super) joints: Vec<Joint>,
}

/// Reads a URDF's text; every problem is a diagnostic at its element.
pub(super) fn read(source: &SourceFile) -> Result<Robot, Error> {
    let doc = roxmltree::Document::parse(&source.text).map_err(|e| {
        let pos = e.pos();
        // roxmltree gives a line and column; turn them into a byte offset for the quote.
        let offset = source
            .text
            .split_inclusive('\n')
            .take(pos.row as usize - 1)
            .map(str::len)
            .sum::<usize>()
            + source
                .text
                .lines()
                .nth(pos.row as usize - 1)
                .map_or(0, |l| {
                    l.char_indices()
                        .nth(pos.col as usize - 1)
                        .map_or(l.len(), |(i, _)| i)
                });
        let message = e.to_string();
        Error::from(Diagnostic::at(
            ErrorKind::Syntax,
            format!("not well-formed XML: {message}"),
            source,
            offset..offset + 1,
        ))
    })?;
    let root = doc.root_element();
    let mut reader = Reader {
        source,
        diagnostics: Vec::new(),
    };
    if root.tag_name().name() != "robot" {
        return Err(Diagnostic::at(
            ErrorKind::Schema,
            format!(
                "the root element is `<{}>`; a URDF's is `<robot>`",
                root.tag_name().name()
            ),
            source,
            root.range(),
        )
        .into());
    }
    let name = reader.attribute(root, "name").unwrap_or_default();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => links.extend(reader.link(node)),
            "joint" => joints.extend(reader.joint(node)),
            _ => {}
        }
    }
    if reader.diagnostics.is_empty() {
        Ok(Robot {
            name,
            links,
            joints,
        })
    } else {
        Err(Error {
            diagnostics: reader.diagnostics,
        })
    }
}

struct Reader<'s> {
    source: &'s SourceFile,
    diagnostics: Vec<Diagnostic>,
}

impl Reader<'_> {
    fn error(&mut self, kind: ErrorKind, message: String, span: Range<usize>) {
        self.diagnostics
            .push(Diagnostic::at(kind, message, self.source, span));
    }

    /// A required attribute.
    fn attribute(&mut self, node: roxmltree::Node, name: &str) -> Option<String> {
        match node.attribute(name) {
            Some(v) => Some(v.to_string()),
            None => {
                self.error(
                    ErrorKind::Schema,
                    format!("`<{}>` has no `{name}` attribute", node.tag_name().name()),
                    node.range(),
                );
                None
            }
        }
    }

    /// The span of an attribute's value, or of the element.
    fn value_span(node: roxmltree::Node, name: &str) -> Range<usize> {
        node.attribute_node(name)
            .map_or(node.range(), |a| a.range_value())
    }

    /// `n` finite numbers separated by whitespace in attribute `name`, or `default`.
    fn numbers<const N: usize>(
        &mut self,
        node: roxmltree::Node,
        name: &str,
        default: Option<[f64; N]>,
    ) -> Option<[f64; N]> {
        let Some(text) = node.attribute(name) else {
            if default.is_none() {
                self.error(
                    ErrorKind::Schema,
                    format!("`<{}>` has no `{name}` attribute", node.tag_name().name()),
                    node.range(),
                );
            }
            return default;
        };
        let span = Self::value_span(node, name);
        let parsed: Result<Vec<f64>, _> = text.split_whitespace().map(str::parse::<f64>).collect();
        match parsed {
            Ok(v) if v.len() == N && v.iter().all(|x| x.is_finite()) => {
                Some(std::array::from_fn(|i| v[i]))
            }
            _ => {
                self.error(
                    ErrorKind::InvalidValue,
                    format!(
                        "`{name}` of `<{}>` must be {N} finite number{} separated by spaces, not `{text}`",
                        node.tag_name().name(),
                        if N == 1 { "" } else { "s" }
                    ),
                    span,
                );
                None
            }
        }
    }

    fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    /// An `<origin>` child, or the identity at the parent element.
    fn origin(&mut self, parent: roxmltree::Node) -> Pose {
        match Self::child(parent, "origin") {
            None => Pose {
                span: parent.range(),
                ..Pose::default()
            },
            Some(o) => Pose {
                xyz: self.numbers(o, "xyz", Some([0.0; 3])).unwrap_or_default(),
                rpy: self.numbers(o, "rpy", Some([0.0; 3])).unwrap_or_default(),
                span: o.range(),
            },
        }
    }

    fn link(&mut self, node: roxmltree::Node) -> Option<Link> {
        let name = self.attribute(node, "name")?;
        let has_geometry =
            Self::child(node, "visual").is_some() || Self::child(node, "collision").is_some();
        let inertial = match Self::child(node, "inertial") {
            None => None,
            Some(i) => {
                let origin = self.origin(i);
                let (mass_node, inertia_node) = (Self::child(i, "mass"), Self::child(i, "inertia"));
                let (Some(m), Some(t)) = (mass_node, inertia_node) else {
                    self.error(
                        ErrorKind::Schema,
                        format!(
                            "the `<inertial>` of link `{name}` needs both `<mass>` and `<inertia>`"
                        ),
                        i.range(),
                    );
                    return None;
                };
                let mass = self.numbers::<1>(m, "value", None)?[0];
                if mass < 0.0 {
                    self.error(
                        ErrorKind::InvalidValue,
                        format!("link `{name}` has a negative mass, {mass}"),
                        Self::value_span(m, "value"),
                    );
                }
                let mut inertia = [0.0; 6];
                for (slot, key) in inertia
                    .iter_mut()
                    .zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"])
                {
                    *slot = self.numbers::<1>(t, key, None)?[0];
                }
                Some(Inertial {
                    origin,
                    mass,
                    inertia,
                    inertia_span: t.range(),
                })
            }
        };
        Some(Link {
            name,
            span: node.range(),
            inertial,
            has_geometry,
        })
    }

    fn joint(&mut self, node: roxmltree::Node) -> Option<Joint> {
        let name = self.attribute(node, "name")?;
        let kind_text = self.attribute(node, "type")?;
        let kind = match kind_text.as_str() {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            other => {
                self.error(
                    ErrorKind::Schema,
                    format!("joint `{name}` has type `{other}`; URDF's types are revolute, continuous, prismatic, fixed, floating and planar"),
                    Self::value_span(node, "type"),
                );
                return None;
            }
        };
        let link_of = |r: &mut Self, tag: &str| -> Option<(String, Range<usize>)> {
            match Self::child(node, tag) {
                Some(c) => {
                    let link = r.attribute(c, "link")?;
                    Some((link, Self::value_span(c, "link")))
                }
                None => {
                    r.error(
                        ErrorKind::Schema,
                        format!("joint `{name}` has no `<{tag}>`"),
                        node.range(),
                    );
                    None
                }
            }
        };
        let parent = link_of(self, "parent");
        let child = link_of(self, "child");
        let origin = self.origin(node);
        let (axis, axis_span) = match Self::child(node, "axis") {
            Some(a) => (
                self.numbers(a, "xyz", Some([1.0, 0.0, 0.0]))?,
                Self::value_span(a, "xyz"),
            ),
            None => ([1.0, 0.0, 0.0], node.range()),
        };
        let ((parent, parent_span), (child, child_span)) = (parent?, child?);
        Some(Joint {
            name,
            span: node.range(),
            kind,
            parent,
            parent_span,
            child,
            child_span,
            origin,
            axis,
            axis_span,
            mimic: Self::child(node, "mimic").map(|m| m.range()),
        })
    }
}
