//! The derived model as Markdown with LaTeX, in the appendix's notation (see
//! [`crate::emit::latex`]), for review and for the snapshot tests: the conventions,
//! the parameters, the geometry (each body's angle, frame origin and centre of
//! mass, each point, as the model gives them or its chain implies them, with a
//! link to the model's picture) and `M`, `H`, `G`.

use crate::algebra::normal::Poly;
use crate::emit::latex::Notation;
use crate::front::model::Model;
use crate::front::points::COM;
use crate::mechanics::Dynamics;
use std::fmt::Write;

/// Renders `generated/<model>.md`; `header` is the provenance comment, `picture`
/// the link to the model's SVG picture (relative to the Markdown file), if any.
pub fn render(d: &Dynamics, header: &str, picture: Option<&str>) -> String {
    let m = &d.model;
    let n = Notation::new(&m.symbols);
    let list = |ids: &[crate::algebra::symbols::SymId]| {
        ids.iter()
            .map(|&i| n.render(i))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = String::new();
    out.push_str(header);
    writeln!(out, "# {}\n", m.title).unwrap();
    out.push_str("The equations of motion derived by lagrangen from the model's Lagrangian:\n\n");
    out.push_str("$$\\tau = M(q, r)\\,\\ddot{q} + C(q, \\dot{q}, r, \\dot{r}) + G(q, r)\\,a$$\n\n");
    out.push_str("Entries are numbered from 1 here ($M_{i,j}$ is row $i$, column $j$); the arrays of the C header and the Rust module count from 0.\n\n");

    out.push_str("## Conventions\n\n");
    if let Some(notes) = &m.notes {
        writeln!(out, "{}\n", notes.trim()).unwrap();
    }
    writeln!(
        out,
        "- generalized coordinates $q = ({})$; their torques are the outputs $\\tau$",
        list(m.independent())
    )
    .unwrap();
    if !m.loops.is_empty() {
        writeln!(
            out,
            "- dependent coordinates $q_{{dep}} = ({})$, fixed by the loops (see [Loops](#loops)); the matrices below are the open tree's, in $(q, q_{{dep}})$",
            list(m.dependent_coordinates())
        )
        .unwrap();
    }
    if !m.prescribed.is_empty() {
        writeln!(
            out,
            "- prescribed coordinates $r = ({})$: value, velocity and acceleration are inputs",
            list(&m.prescribed)
        )
        .unwrap();
    }
    if let Some([a1, a2]) = m.field {
        let (x, y) = (n.render(a1), n.render(a2));
        writeln!(out, "- the uniform acceleration field $({x}, {y})$ enters through $V = \\sum_k m_k ({x} x_k + {y} y_k)$: it is the base frame's acceleration minus the gravity vector, so gravity $g$ pointing down gives ${y} = +g$ (not $-g$)").unwrap();
    }
    writeln!(out, "- the field and base-acceleration vector $a = ({})$; $G$ is joints × field components, so $G_{{i,j}} = \\partial \\tau_i / \\partial a_j$", list(&m.inputs)).unwrap();
    if m.actuators.is_empty() {
        writeln!(
            out,
            "- no actuators are declared: the actuator inputs are $u = \\tau$ ($B = I$)"
        )
        .unwrap();
    } else {
        let driven: Vec<String> = m
            .actuators
            .iter()
            .map(|a| {
                format!(
                    "{} drives ${}$",
                    a.name.replace('_', "\\_"),
                    n.poly(&a.drives)
                )
            })
            .collect();
        writeln!(out, "- the actuator inputs $u$: {}; the generalized force is $B u$ with $B = \\partial(\\text{{driven}}) / \\partial q$", driven.join(", ")).unwrap();
    }
    let basis: Vec<String> = m.velocity_basis.iter().map(|w| n.poly(w)).collect();
    let tree = if m.loops.is_empty() {
        ""
    } else {
        " for the open tree (the emitted $C$ is reduced by the loops' closure, see [Loops](#loops))"
    };
    writeln!(
        out,
        "- $C = H(q, r)\\, w^2$ with $w = ({})$, squared entry by entry{tree}",
        basis.join(",\\ ")
    )
    .unwrap();
    if let Some(why) = d.basis_choice.explanation(m, &|x| format!("`{x}`")) {
        writeln!(out, "  ({why})").unwrap();
    }
    out.push('\n');

    // M and H in the model's coordinates, unless they are too large to map back
    // from the velocity basis (then the file says so where they would be).
    let joint = d.mass_matrix().and_then(|m| Ok((m, d.centrifugal()?)));
    let (mass, centrifugal) = joint.as_ref().map_or((&[][..], &[][..]), |&(m, h)| (m, h));
    let geometry = Geometry::of(m);
    let entries = mass
        .iter()
        .chain(centrifugal)
        .chain(&d.input_matrix)
        .flatten()
        .chain(geometry.polys(m));
    let shorthands = n.shorthands(entries);
    if !shorthands.is_empty() {
        let defs: Vec<String> = shorthands
            .iter()
            .map(|(short, full)| format!("${short} = {full}$"))
            .collect();
        writeln!(
            out,
            "Sines and cosines are abbreviated: {}.\n",
            defs.join(", ")
        )
        .unwrap();
    }

    out.push_str("## Parameters\n\n| symbol | name | value | unit | description |\n| --- | --- | --- | --- | --- |\n");
    for par in &m.parameters {
        writeln!(
            out,
            "| ${}$ | `{}` | {:?} | {} | {} |",
            n.render(par.symbol),
            par.name,
            par.value,
            par.unit,
            par.description
        )
        .unwrap();
    }

    geometry.write(&mut out, m, &n, picture);
    if !m.loops.is_empty() {
        loops(&mut out, m, &n);
    }

    let tree = if m.loops.is_empty() {
        ""
    } else {
        " of the open tree"
    };
    for (title, letter, matrix) in [
        (format!("Mass matrix $M${tree}"), "M", mass),
        (
            format!("Coriolis and centrifugal term $C = H w^2${tree}"),
            "H",
            centrifugal,
        ),
        (
            format!("Field matrix $G${tree} (joints × field components)"),
            "G",
            &d.input_matrix[..],
        ),
    ] {
        writeln!(out, "\n## {title}\n").unwrap();
        if let (Err(e), "M" | "H") = (&joint, letter) {
            let doing = format!("mapping {letter} back to the model's coordinates");
            let (_, why) = crate::mechanics::op_message(m, &doing, *e);
            writeln!(
                out,
                "Not written: {why}; the emitted code reads ${letter}$ in the velocity basis."
            )
            .unwrap();
        }
        for (i, row) in matrix.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                writeln!(
                    out,
                    "$${letter}_{{{},{}}} = {}$$\n",
                    i + 1,
                    j + 1,
                    n.poly(e)
                )
                .unwrap();
            }
        }
    }
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}

/// The loops' closure in the appendix's notation, and how the functions are
/// reduced by it.
fn loops(out: &mut String, m: &Model, n: &Notation) {
    out.push_str("\n## Loops\n\n");
    out.push_str("Each loop is a dyad: side $a$ is the point $O_a + R(\\pm\\varphi_a)\\, v_a$ of a body that the dependent coordinate $\\varphi_a$ turns about the pivot $O_a$, likewise side $b$, and the two points coincide. With $D = O_b - O_a$, $\\alpha = \\tfrac12 (|D|^2 + |v_a|^2 - |v_b|^2)$ and $h^2 = |v_a|^2 |D|^2 - \\alpha^2$, they meet at\n\n");
    out.push_str("$$(P - O_a)\\,|D|^2 = \\alpha D + s \\sqrt{h^2}\\, D^\\perp, \\qquad (P - O_b)\\,|D|^2 = (P - O_a)\\,|D|^2 - |D|^2 D, \\qquad D^\\perp = (-D_y, D_x)$$\n\n");
    out.push_str("with $s = \\pm 1$ the assembly mode, and each dependent angle is the angle from its arm to that direction, $\\varphi = \\operatorname{atan2}(\\pm\\, v \\times w,\\ v \\cdot w)$ in $(-\\pi, \\pi]$ (the sign is the side's sense of turning). The velocities follow from $\\Phi = a - b = 0$: $J_{dep}\\, \\dot q_{dep} + J_q\\, \\dot q = 0$ gives $S = \\partial (q, q_{dep}) / \\partial q$ with $S_{dep} = -J_{dep}^{-1} J_q$, and its derivative the accelerations $\\sigma = -J_{dep}^{-1} \\dot J \\dot q_{all}$ when $\\ddot q = 0$. Every emitted function is the open tree's reduced by them:\n\n");
    out.push_str("$$M = S^T M_{tree} S, \\quad C = S^T (M_{tree}\\, \\sigma + C_{tree}), \\quad G = S^T G_{tree}, \\quad B = S^T B_{tree}, \\quad J = J_{tree} S$$\n\n");
    out.push_str("$C$ is not a trigonometric polynomial of $q$, so it is not written as $H w^2$; the $H$ below is the open tree's. The regressor holds at the model file's lengths, which enter $S$.\n");
    for l in &m.loops {
        writeln!(out, "\n### Loop `{}`\n", l.name).unwrap();
        for (side, name) in l.sides.iter().zip(["a", "b"]) {
            let q = n.render(side.coordinate);
            let turn = if side.turn > 0 { "+" } else { "-" };
            writeln!(
                out,
                "- side ${name}$, turned by ${q}$ (${turn}{q}$ counter-clockwise): $O_{name} = ({},\\ {})$, $v_{name} = ({},\\ {})$, $|v_{name}|^2 = {}$",
                n.poly(&side.pivot[0]),
                n.poly(&side.pivot[1]),
                n.poly(&side.arm[0]),
                n.poly(&side.arm[1]),
                n.poly(&side.reach),
            )
            .unwrap();
        }
        writeln!(
            out,
            "- assembly mode $s = {}$ (the sign of $D \\times (P - O_a)$), the one nearest the model file's `near` at the picture's pose",
            if l.mode > 0 { "+1" } else { "-1" }
        )
        .unwrap();
    }
}

/// The model's geometry as the Markdown prints it: the bodies, then `com` (its
/// `1 / Σ m` factored out) and the declared points.
struct Geometry {
    /// `Σ m`, the whole robot's mass.
    total_mass: Poly,
    /// `Σ m p`: the centre of mass times the whole robot's mass.
    moment: [Poly; 2],
}

impl Geometry {
    fn of(m: &Model) -> Geometry {
        let total_mass = Poly::sum(m.bodies.iter().map(|b| b.mass.clone()))
            .expect("the masses were summed when the centre of mass was formed");
        // The centre of mass is `Σ m p · (1 / Σ m)`, linear in the symbol `1 / Σ m`.
        let moment = m.com.clone().map(|c| {
            c.diff(m.inverse_mass)
                .expect("the derivative of a product the model already holds")
        });
        Geometry { total_mass, moment }
    }

    /// Every polynomial the section prints (for the shorthand definitions).
    fn polys<'a>(&'a self, m: &'a Model) -> impl Iterator<Item = &'a Poly> + 'a {
        let bodies = m.bodies.iter().flat_map(|b| {
            [&b.mass, &b.inertia, &b.angle]
                .into_iter()
                .chain(&b.origin)
                .chain(&b.position)
        });
        let points = m.points.iter().flat_map(|p| &p.position);
        std::iter::once(&self.total_mass)
            .chain(&self.moment)
            .chain(bodies)
            .chain(points)
    }

    fn write(&self, out: &mut String, m: &Model, n: &Notation, picture: Option<&str>) {
        let pair = |p: &[Poly; 2]| format!("$({},\\ {})$", n.poly(&p[0]), n.poly(&p[1]));
        out.push_str("\n## Geometry\n\n");
        if let Some(link) = picture {
            let mut pose: Vec<String> = m
                .picture_pose
                .iter()
                .filter(|(_, v)| *v != 0.0)
                .map(|&(s, v)| format!("${} = {v:?}$", n.render(s)))
                .collect();
            if pose.is_empty() {
                pose.push("every coordinate 0".to_string());
            } else if pose.len() < m.generalized.len() + m.prescribed.len() {
                pose.push("the other coordinates 0".to_string());
            }
            writeln!(
                out,
                "![{}, drawn at its picture pose]({link})\n\nThe picture ([{link}]({link})) shows the model at its `[picture]` pose ({}), at the parameter values below: the bodies, their centres of mass, each coordinate with an arrowhead at its positive sense, the points, the base frame and gravity.\n",
                m.title,
                pose.join(", ")
            )
            .unwrap();
        }
        out.push_str("Each body's absolute angle (from the upward vertical, counter-clockwise positive), the origin of its frame and its centre of mass, in the base frame, as the model gives them; a chain's are expanded from its links (a link's frame has its origin at the link's joint and its axis along $(-\\sin\\phi, \\cos\\phi)$ for the link's angle $\\phi$; an explicit body's frame has its origin at its centre of mass).\n\n");
        out.push_str("| body | mass | inertia | angle | frame origin $(x, y)$ | centre of mass $(x, y)$ |\n| --- | --- | --- | --- | --- | --- |\n");
        for b in &m.bodies {
            let origin = if b.origin == b.position {
                "its centre of mass".to_string()
            } else {
                pair(&b.origin)
            };
            writeln!(
                out,
                "| {} | ${}$ | ${}$ | ${}$ | {origin} | {} |",
                b.name,
                n.poly(&b.mass),
                n.poly(&b.inertia),
                n.poly(&b.angle),
                pair(&b.position)
            )
            .unwrap();
        }
        let total = "m_{\\mathrm{total}}";
        writeln!(
            out,
            "\nThe points, `{COM}` (the whole robot's centre of mass, with ${total} = {}$ its mass) first, then the model's in its order:\n",
            n.poly(&self.total_mass)
        )
        .unwrap();
        out.push_str("| point | attached to | position $(x, y)$ |\n| --- | --- | --- |\n");
        let scaled = |p: &Poly| format!("\\frac{{1}}{{{total}}} \\left({}\\right)", n.poly(p));
        writeln!(
            out,
            "| `{COM}` | the whole robot | $({},\\ {})$ |",
            scaled(&self.moment[0]),
            scaled(&self.moment[1])
        )
        .unwrap();
        for p in &m.points {
            let body = p
                .body
                .map_or("the base frame".to_string(), |i| m.bodies[i].name.clone());
            writeln!(out, "| `{}` | {body} | {} |", p.name, pair(&p.position)).unwrap();
        }
    }
}
