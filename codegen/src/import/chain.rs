//! Recognising a serial chain: the projected robot written as a `[chain]` (each
//! link's length and centre of mass on its axis) when it is one, else the reason
//! it is not, which the model file states above its explicit bodies.

use super::expr::Angle;
use super::names::identifier;
use super::projection::{Placed, Projected};
use super::tree::Tree;
use super::urdf::{Joint, JointType};

/// The robot as a `[chain]`.
pub(super) struct Chain {
    /// The sum of the leading massless links' coordinates.
    pub(super) base_angle: Angle,
    pub(super) links: Vec<ChainLink>,
}

/// One `[[chain.link]]`: parameter and coordinate names.
pub(super) struct ChainLink {
    pub(super) name: String,
    pub(super) joint: String,
    pub(super) mass: String,
    pub(super) inertia: String,
    /// Its length, the offset of the next joint; `None` for the last link.
    pub(super) length: Option<String>,
    pub(super) com: String,
}

/// The robot as a `[chain]`, when it is one: a serial tree; leading massless
/// links on revolute joints at the origin make the base angle; after them every
/// joint revolute about `+n` with no constant rotation, its origin on the parent
/// link's axis (the parent's length) and every centre of mass on its link's axis.
pub(super) fn chain_form(tree: &Tree, p: &Projected) -> Result<Chain, String> {
    serial(tree, &p.order)?;
    let robot = tree.robot;
    let mut base_angle = Angle::default();
    let mut links: Vec<ChainLink> = Vec::new();
    for &l in p.order.iter().skip(1) {
        let joint = &robot.joints[tree.parent_of[&l]];
        let offset = &about_the_normal(joint, &p.joints[&tree.parent_of[&l]])?.offset;
        let coordinate = identifier(&joint.name);
        let Some(body) = p.bodies.iter().find(|b| b.link == l) else {
            if links.is_empty() && offset[1].is_none() {
                base_angle = base_angle.plus(1, &coordinate);
                continue;
            }
            return Err(format!(
                "link {} is massless after the chain's first link",
                robot.links[l].name
            ));
        };
        match (links.last_mut(), &offset[1]) {
            (Some(prev), length) => prev.length = length.clone(),
            (None, Some(_)) => {
                return Err(format!("joint {} is not at the base's origin", joint.name));
            }
            (None, None) => {}
        }
        if body.com[0].is_some() {
            return Err(format!(
                "link {}'s centre of mass is off its axis",
                robot.links[l].name
            ));
        }
        links.push(ChainLink {
            name: body.name.clone(),
            joint: coordinate,
            mass: body.mass.clone(),
            inertia: body.inertia.clone(),
            length: None,
            com: body.com[1].clone().unwrap_or_else(|| "0".to_string()),
        });
    }
    if links.is_empty() {
        return Err("no link has mass".to_string());
    }
    Ok(Chain { base_angle, links })
}

/// Refuses a link with more than one child joint.
fn serial(tree: &Tree, order: &[usize]) -> Result<(), String> {
    let robot = tree.robot;
    for &l in order {
        let kids = order
            .iter()
            .filter(|&&o| {
                o != tree.base && robot.joints[tree.parent_of[&o]].parent == robot.links[l].name
            })
            .count();
        if kids > 1 {
            return Err(format!(
                "link {} has {kids} child joints (a tree, not a chain)",
                robot.links[l].name
            ));
        }
    }
    Ok(())
}

/// The placed joint, when it is a chain's: revolute about `+n`, without a constant
/// rotation, its origin on the parent link's axis.
fn about_the_normal<'p>(joint: &Joint, placed: &'p Placed) -> Result<&'p Placed, String> {
    let Some((sign, beta)) = placed.turn else {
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
        let why = if sign == 0 {
            "is prismatic"
        } else if sign != 1 {
            "turns about the opposite of the plane's normal"
        } else {
            "has a constant rotation in its origin"
        };
        return Err(format!("joint {} {why}", joint.name));
    }
    if placed.offset[0].is_some() {
        return Err(format!(
            "joint {}'s origin is off its parent link's axis",
            joint.name
        ));
    }
    Ok(placed)
}
