//! The picture's drawing vocabulary: each element's style, the page direction of
//! a model angle, the centre-of-mass symbol and an angle's arc with its arrowhead
//! and label.

use crate::emit::svg::{P, Paint, Scene, num};
use std::f64::consts::PI;

/// What each element shows, and its colours.
#[derive(Clone, Copy)]
pub(super) enum Style {
    Frame,
    Reference,
    Link,
    Joint,
    BodyDisc,
    BodyAxis,
    Arc,
    ArcHead,
    Motion,
    Field,
    Com,
    RobotCom,
    ComFill,
    Point,
    PointLabel,
    FrameLabel,
    CoordinateLabel,
    BodyLabel,
    FieldLabel,
    Caption,
}

impl Style {
    pub(super) fn paint(self) -> Paint {
        let (class, attributes) = match self {
            Style::Frame => (
                "frame",
                r##"stroke="#555555" stroke-width="1.5" fill="#555555""##,
            ),
            Style::Reference => (
                "reference",
                r##"stroke="#888888" stroke-width="1" stroke-dasharray="4 3" fill="none""##,
            ),
            Style::Link => (
                "link",
                r##"stroke="#2b4c7e" stroke-width="5" stroke-linecap="round" fill="none""##,
            ),
            Style::Joint => (
                "joint",
                r##"stroke="#2b4c7e" stroke-width="1.5" fill="#ffffff""##,
            ),
            Style::BodyDisc => (
                "body",
                r##"stroke="#2b4c7e" stroke-width="2" fill="#dfe7f2""##,
            ),
            Style::BodyAxis => (
                "body-axis",
                r##"stroke="#2b4c7e" stroke-width="1.5" fill="none""##,
            ),
            Style::Arc => (
                "angle",
                r##"stroke="#b03a2e" stroke-width="1.5" fill="none""##,
            ),
            Style::ArcHead => ("angle-head", r##"stroke="none" fill="#b03a2e""##),
            Style::Motion => (
                "motion",
                r##"stroke="#b03a2e" stroke-width="1.5" fill="#b03a2e""##,
            ),
            Style::Field => (
                "field",
                r##"stroke="#1e7b34" stroke-width="2" fill="#1e7b34""##,
            ),
            Style::Com => (
                "com",
                r##"stroke="#000000" stroke-width="1.2" fill="#ffffff""##,
            ),
            Style::RobotCom => (
                "robot-com",
                r##"stroke="#000000" stroke-width="1.2" fill="#ffffff""##,
            ),
            Style::ComFill => ("com-fill", r##"stroke="none" fill="#000000""##),
            Style::Point => (
                "point",
                r##"stroke="#ffffff" stroke-width="1" fill="#d35400""##,
            ),
            Style::PointLabel => ("point-label", r##"fill="#000000""##),
            Style::FrameLabel => ("frame-label", r##"fill="#555555" font-style="italic""##),
            Style::CoordinateLabel => ("coordinate-label", r##"fill="#b03a2e""##),
            Style::BodyLabel => ("body-label", r##"fill="#2b4c7e" font-style="italic""##),
            Style::FieldLabel => ("field-label", r##"fill="#1e7b34""##),
            Style::Caption => ("caption", r##"fill="#444444""##),
        };
        Paint { class, attributes }
    }
}

/// The page direction of a model angle `t` (from the upward vertical,
/// counter-clockwise): the body axis `(−sin t, cos t)` with `y` flipped.
pub(super) fn axis(t: f64) -> P {
    P::new(-t.sin(), -t.cos())
}

/// The centre-of-mass symbol: a ring with two opposite quarters filled.
pub(super) fn com_symbol(scene: &mut Scene, c: P, r: f64, ring: Style) {
    scene.circle(5, ring.paint(), c, r);
    for (a, b) in [
        (P::new(r, 0.0), P::new(0.0, -r)),
        (P::new(-r, 0.0), P::new(0.0, r)),
    ] {
        let (a, b) = (c.add(a), c.add(b));
        let d = format!(
            "M {} {} L {} {} A {} {} 0 0 0 {} {} Z",
            num(c.x),
            num(c.y),
            num(a.x),
            num(a.y),
            num(r),
            num(r),
            num(b.x),
            num(b.y)
        );
        scene.shape(5, Style::ComFill.paint(), d, vec![c, a, b]);
    }
}

/// An angle's arc from `t0` to `t1` (counter-clockwise) at `vertex`, with the
/// arrowhead at the end its coordinate's positive sense turns towards (`sense`
/// +1: counter-clockwise, −1: clockwise), and its label outside the arc.
pub(super) fn angle_arc(
    scene: &mut Scene,
    vertex: P,
    radius: f64,
    (t0, t1): (f64, f64),
    sense: f64,
    label: Option<String>,
) {
    let point = |t: f64| vertex.add(axis(t).scale(radius));
    let (a, b) = (point(t0), point(t1));
    let large = if t1 - t0 > PI { 1 } else { 0 };
    // Sweep flag 0: counter-clockwise on the page, as in the model.
    let d = format!(
        "M {} {} A {} {} 0 {large} 0 {} {}",
        num(a.x),
        num(a.y),
        num(radius),
        num(radius),
        num(b.x),
        num(b.y)
    );
    let outline = (0..=16)
        .map(|k| point(t0 + (t1 - t0) * f64::from(k) / 16.0))
        .collect();
    scene.path(4, Style::Arc.paint(), d, outline);
    // The head: its tip at the arc's end, its base 8 px back along the arc.
    let (tip_t, back) = if sense > 0.0 {
        (t1, t1 - 8.0 / radius)
    } else {
        (t0, t0 + 8.0 / radius)
    };
    let (tip, base) = (point(tip_t), point(back));
    let across = axis(back).scale(4.0);
    let head = vec![tip, base.add(across), base.sub(across)];
    scene.polygon(4, Style::ArcHead.paint(), head);
    if let Some(text) = label {
        // Outside the arc's middle, else just past its head, else further round.
        let (mid, span) = ((t0 + t1) / 2.0, t1 - t0);
        let outside = |t: f64| (vertex.add(axis(t).scale(radius + 3.0)), axis(t));
        let past = tip_t + sense * 0.35;
        let mut spots = vec![
            outside(mid),
            (vertex.add(axis(past).scale(radius - 6.0)), axis(past)),
        ];
        for f in [0.25, -0.25, 0.5, -0.5, 0.8, -0.8] {
            spots.push(outside(mid + f * (span + 0.6)));
        }
        scene.label_at(&text, Style::CoordinateLabel.paint(), 0.0, spots);
    }
}
