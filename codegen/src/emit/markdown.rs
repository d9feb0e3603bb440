//! The derived model as Markdown with LaTeX, in the appendix's notation (see
//! [`crate::emit::latex`]), for review and for the snapshot tests.

use crate::emit::latex::Notation;
use crate::mechanics::Dynamics;
use std::fmt::Write;

/// Renders `generated/<model>.md`; `header` is the provenance comment.
pub fn render(d: &Dynamics, header: &str) -> String {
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
        list(&m.generalized)
    )
    .unwrap();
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
    writeln!(
        out,
        "- $C = H(q, r)\\, w^2$ with $w = ({})$, squared entry by entry",
        basis.join(",\\ ")
    )
    .unwrap();
    if let Some(why) = d.basis_choice.explanation(m, &|x| format!("`{x}`")) {
        writeln!(out, "  ({why})").unwrap();
    }
    out.push('\n');

    let entries = d
        .mass_matrix
        .iter()
        .chain(&d.centrifugal)
        .chain(&d.input_matrix)
        .flatten();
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

    for (title, letter, matrix) in [
        ("Mass matrix $M$", "M", &d.mass_matrix),
        (
            "Coriolis and centrifugal term $C = H w^2$",
            "H",
            &d.centrifugal,
        ),
        (
            "Field matrix $G$ (joints × field components)",
            "G",
            &d.input_matrix,
        ),
    ] {
        writeln!(out, "\n## {title}\n").unwrap();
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
