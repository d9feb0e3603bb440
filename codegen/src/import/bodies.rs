//! Each link of the projected tree with mass as a body: its mass, its inertia
//! about the centre of mass and the plane's normal, and its centre of mass in its
//! frame as named parameters, and that centre's position in the base frame. An
//! inertia whose products couple the plane to its normal is refused, as is a link
//! with geometry but no inertial; a link without either is a massless frame.

use super::expr::{Angle, Frame, Vector, named};
use super::names::{Parameters, identifier};
use super::options::Options;
use super::spatial::{
    Axes, Mat3, apply, axis_index, dot, entry_name, inertia_tensor, rpy_matrix, turn_tensor,
};
use super::urdf::{Inertial, Link};
use crate::front::diag::{Diagnostic, ErrorKind, SourceFile};

/// A link with mass, in the plane.
pub(super) struct Body {
    pub(super) name: String,
    pub(super) link: usize,
    pub(super) mass: String,
    pub(super) inertia: String,
    pub(super) angle: Angle,
    /// Its centre of mass in the base frame.
    pub(super) position: Vector,
    /// The parameters of its centre of mass in its own frame, `None` where zero.
    pub(super) com: [Option<String>; 2],
}

/// What a link is: a body, or not one (and why, for the file's comments).
pub(super) enum Outcome {
    Body(Body),
    Skipped(String),
}

/// Link `l` with the frame the projection gave it; its parameters are declared
/// in `parameters`.
pub(super) fn body(
    source: &SourceFile,
    options: &Options,
    l: usize,
    link: &Link,
    frame: &Frame,
    parameters: &mut Parameters,
) -> Result<Outcome, Vec<Diagnostic>> {
    let Some(inertial) = &link.inertial else {
        if link.has_geometry {
            return Err(vec![Diagnostic::at(
                ErrorKind::Model,
                format!(
                    "link `{}` has geometry but no <inertial>: its mass and inertia are unknown (a mesh-only link); add an <inertial>, or remove the geometry if it is a massless frame",
                    link.name
                ),
                source,
                link.span.clone(),
            )]);
        }
        return Ok(Outcome::Skipped(format!(
            "link {} has no <inertial>: a massless frame",
            link.name
        )));
    };
    if inertial.mass == 0.0 {
        return Ok(Outcome::Skipped(format!(
            "link {} has zero mass",
            link.name
        )));
    }
    let ax = Axes::of(options.plane);
    let tensor = turn_tensor(
        &rpy_matrix(inertial.origin.rpy),
        &inertia_tensor(inertial.inertia),
    );
    let refusals = coupling(source, options, &ax, link, inertial, &tensor);
    if !refusals.is_empty() {
        return Err(refusals);
    }
    let link_id = identifier(&link.name);
    let rotated = inertial.origin.rpy != [0.0; 3];
    let mass = parameters.add(
        format!("m_{link_id}"),
        inertial.mass,
        "kg",
        format!("mass of link {} (URDF <mass>)", link.name),
    );
    let inertia = parameters.add(
        format!("I_{link_id}"),
        dot(ax.n, apply(&tensor, ax.n)),
        "kg m^2",
        format!(
            "inertia of link {} about its centre of mass and the plane's normal (URDF <inertia> i{}{})",
            link.name,
            entry_name(ax.n, ax.n),
            if rotated { ", in the rotated inertial frame" } else { "" }
        ),
    );
    let com = com_parameters(&ax, link, &link_id, inertial, parameters);
    Ok(Outcome::Body(Body {
        name: link_id,
        link: l,
        mass,
        inertia,
        angle: frame.angle.clone(),
        position: frame.point(&named(&com)),
        com,
    }))
}

/// Refusals of products of inertia (`tensor`, in the link frame) that couple the
/// plane to its normal above the tolerance: planar motion would then need a
/// torque out of the plane.
fn coupling(
    source: &SourceFile,
    options: &Options,
    ax: &Axes,
    link: &Link,
    inertial: &Inertial,
    tensor: &Mat3,
) -> Vec<Diagnostic> {
    let largest = (0..3).map(|i| tensor[i][i].abs()).fold(0.0, f64::max);
    let rotated = inertial.origin.rpy != [0.0; 3];
    let mut out = Vec::new();
    for (c, in_plane) in ax.in_plane().into_iter().enumerate() {
        let coupling = dot(in_plane, apply(tensor, ax.n));
        if coupling.abs() <= options.tolerance * largest {
            continue;
        }
        // The URDF's own entry (its sign, not that of the normal's direction).
        let (entry, shown) = if rotated {
            (
                format!(
                    "the product of inertia of {} and the normal in the link frame (the <inertial> is rotated by rpy {:?})",
                    ax.letters[c], inertial.origin.rpy
                ),
                coupling,
            )
        } else {
            (
                format!("i{}", entry_name(in_plane, ax.n)),
                tensor[axis_index(in_plane)][axis_index(ax.n)],
            )
        };
        out.push(Diagnostic::at(
            ErrorKind::Model,
            format!(
                "the inertia of link `{}` couples the plane to its normal: {entry} = {shown} is {:.3} % of the largest diagonal entry ({largest}), above --tolerance {:e} of it; planar motion then needs a torque out of the plane. Fix the CAD export or raise --tolerance to drop it",
                link.name,
                100.0 * coupling.abs() / largest.max(f64::MIN_POSITIVE),
                options.tolerance
            ),
            source,
            inertial.inertia_span.clone(),
        ));
    }
    out
}

/// The centre of mass's in-plane components in the link frame, as named parameters.
fn com_parameters(
    ax: &Axes,
    link: &Link,
    link_id: &str,
    inertial: &Inertial,
    parameters: &mut Parameters,
) -> [Option<String>; 2] {
    let axes = ax.in_plane();
    let mut com = [None, None];
    for (c, slot) in com.iter_mut().enumerate() {
        let value = dot(inertial.origin.xyz, axes[c]);
        if value != 0.0 {
            let name = parameters.add(
                format!("{link_id}_com_{}", ax.letters[c]),
                value,
                "m",
                format!(
                    "{} of link {}'s centre of mass in its frame (URDF <inertial><origin xyz>)",
                    ax.letters[c], link.name
                ),
            );
            *slot = Some(name);
        }
    }
    com
}
