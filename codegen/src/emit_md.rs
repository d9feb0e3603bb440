//! The derived model as Markdown with LaTeX, in the appendix's notation, for review
//! and for the snapshot tests.

use crate::lagrange::Dynamics;
use crate::latex::{LatexName, Printer};
use std::fmt::Write;

/// Renders `generated/<model>.md`; `header` is the provenance comment.
pub fn render(d: &Dynamics, header: &str) -> String {
    let m = &d.model;
    let s = &m.symbols;
    let p = Printer::new(s);
    let tex = |id| LatexName::of(s, id).render();
    let list = |ids: &[crate::SymId]| ids.iter().map(|&i| tex(i)).collect::<Vec<_>>().join(", ");
    let mut out = String::new();
    out.push_str(header);
    writeln!(out, "# {}\n", m.title).unwrap();
    out.push_str("The equations of motion derived by lagrangen from the model's Lagrangian, in the notation of the published appendix (`s_{23}` is $\\sin(\\theta_2 + \\theta_3)$, `c_{0123}` is $\\cos(\\theta_0 + \\theta_1 + \\theta_2 + \\theta_3)$).\n\n");
    out.push_str("$$\\tau = M(q, r)\\,\\ddot{q} + C(q, \\dot{q}, r, \\dot{r}) + G(q, r)\\,a$$\n\n");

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
        writeln!(out, "- the uniform acceleration field $({}, {})$ enters through $V = \\sum_k m_k ({} x_k + {} y_k)$", tex(a1), tex(a2), tex(a1), tex(a2)).unwrap();
    }
    writeln!(out, "- inputs $a = ({})$; $G$ is joints × inputs, so $G_{{ij}} = \\partial \\tau_i / \\partial a_j$", list(&m.inputs)).unwrap();
    let basis: Vec<String> = m.velocity_basis.iter().map(|w| p.poly(w)).collect();
    writeln!(
        out,
        "- $C = H(q, r)\\, w^2$ with $w = ({})$, squared entry by entry\n",
        basis.join(",\\ ")
    )
    .unwrap();

    out.push_str("## Parameters\n\n| symbol | name | value | unit | description |\n| --- | --- | --- | --- | --- |\n");
    for par in &m.parameters {
        writeln!(
            out,
            "| ${}$ | `{}` | {:?} | {} | {} |",
            tex(par.symbol),
            par.name,
            par.value,
            par.unit,
            par.description
        )
        .unwrap();
    }

    out.push_str("\n## Mass matrix $M$\n\n");
    for (i, row) in d.mass_matrix.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            writeln!(out, "$$m_{{{}{}}} = {}$$\n", i + 1, j + 1, p.poly(e)).unwrap();
        }
    }
    out.push_str("## Coriolis and centrifugal term $C = H w^2$\n\n");
    for (i, row) in d.centrifugal.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            writeln!(out, "$$h_{{{}{}}} = {}$$\n", i + 1, j + 1, p.poly(e)).unwrap();
        }
    }
    out.push_str("## Input matrix $G$ (joints × inputs)\n\n");
    for (i, row) in d.input_matrix.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            writeln!(out, "$$G_{{{}{}}} = {}$$\n", i + 1, j + 1, p.poly(e)).unwrap();
        }
    }
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}
