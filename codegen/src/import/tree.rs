//! The URDF's links and joints as one tree under the base link, or the reasons
//! they are not one: a name declared twice, a joint naming a link the file does
//! not declare, a link that is the child of two joints (a closed loop), no root
//! link or several.

use super::options::Options;
use super::urdf::Robot;
use crate::front::diag::{Diagnostic, Error, ErrorKind, SourceFile, nearest};
use std::collections::{BTreeMap, BTreeSet};

/// The tree: links and joints by index into the [`Robot`]'s lists.
pub(super) struct Tree<'r> {
    pub(super) robot: &'r Robot,
    link_index: BTreeMap<&'r str, usize>,
    /// The joint whose child each link is (the root has none).
    pub(super) parent_of: BTreeMap<usize, usize>,
    /// The child joints of each link, in file order.
    children: BTreeMap<usize, Vec<usize>>,
    /// The link that is the model's base frame.
    pub(super) base: usize,
}

impl<'r> Tree<'r> {
    /// The tree of `robot` under `--base` or its one root link.
    pub(super) fn new(
        source: &SourceFile,
        robot: &'r Robot,
        options: &Options,
    ) -> Result<Tree<'r>, Error> {
        let (link_index, parent_of) = index(source, robot)?;
        let base = base(robot, &link_index, &parent_of, options)?;
        let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (j, joint) in robot.joints.iter().enumerate() {
            children
                .entry(link_index[joint.parent.as_str()])
                .or_default()
                .push(j);
        }
        Ok(Tree {
            robot,
            link_index,
            parent_of,
            children,
            base,
        })
    }

    /// The joints whose parent is link `l`, in file order.
    pub(super) fn child_joints(&self, l: usize) -> &[usize] {
        self.children.get(&l).map_or(&[], Vec::as_slice)
    }

    /// The link that joint `j` moves.
    pub(super) fn child_link(&self, j: usize) -> usize {
        self.link_index[self.robot.joints[j].child.as_str()]
    }

    /// The link that joint `j` hangs from.
    pub(super) fn parent_link(&self, j: usize) -> usize {
        self.link_index[self.robot.joints[j].parent.as_str()]
    }
}

/// Each link's index by name and each child link's parent joint, once the names
/// are unique, the joints name declared links and no link has two parents.
#[allow(clippy::type_complexity)]
fn index<'r>(
    source: &SourceFile,
    robot: &'r Robot,
) -> Result<(BTreeMap<&'r str, usize>, BTreeMap<usize, usize>), Error> {
    let at = |kind, message: String, span| Diagnostic::at(kind, message, source, span);
    let mut diagnostics = Vec::new();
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
                diagnostics.push(at(
                    ErrorKind::UnknownSymbol,
                    format!(
                        "joint `{}` names link `{name}`, which the URDF does not declare{}",
                        joint.name,
                        did_you_mean(robot, name)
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
    if diagnostics.is_empty() {
        Ok((link_index, parent_of))
    } else {
        Err(Error { diagnostics })
    }
}

/// `; did you mean `…`?` with the link name nearest `name`, or nothing.
fn did_you_mean(robot: &Robot, name: &str) -> String {
    nearest(name, robot.links.iter().map(|l| l.name.as_str()))
        .map(|n| format!("; did you mean `{n}`?"))
        .unwrap_or_default()
}

/// The base: the link `--base` names, or else the one link that is no joint's child.
fn base(
    robot: &Robot,
    link_index: &BTreeMap<&str, usize>,
    parent_of: &BTreeMap<usize, usize>,
    options: &Options,
) -> Result<usize, Error> {
    if let Some(name) = &options.base {
        return match link_index.get(name.as_str()) {
            Some(&i) => Ok(i),
            None => Err(Diagnostic::new(
                ErrorKind::UnknownSymbol,
                format!(
                    "--base `{name}` is not a link of the URDF{}",
                    did_you_mean(robot, name)
                ),
            )
            .into()),
        };
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|i| !parent_of.contains_key(i))
        .collect();
    match roots.as_slice() {
        [one] => Ok(*one),
        [] => Err(Diagnostic::new(
            ErrorKind::Model,
            "every link is the child of a joint: the joints form a closed loop, so the URDF has no root link",
        )
        .into()),
        many => Err(Diagnostic::new(
            ErrorKind::Model,
            format!(
                "the URDF has {} root links ({}), so it is not one tree; choose one with --base",
                many.len(),
                many.iter()
                    .map(|&i| format!("`{}`", robot.links[i].name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
        .into()),
    }
}
