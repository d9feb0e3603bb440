//! The emitters: straight-line programs in, text out: the C header ([`c`]), the
//! Rust module ([`rust`]), the Markdown ([`markdown`]) in the appendix's LaTeX
//! notation ([`latex`]), the picture of the model as SVG ([`picture`], drawn with
//! `svg`), with the inline sine/cosine ([`inline_trig`]) and the provenance lines
//! ([`provenance`]). This module holds what the code emitters share: the statement
//! writer and the header comments. The Rust emitter is always built (it is what
//! the proc-macro needs); the C header is the `c` feature's, the Markdown, LaTeX
//! and SVG the `markdown` feature's.

#[cfg(feature = "c")]
pub mod c;
pub mod inline_trig;
#[cfg(feature = "markdown")]
pub mod latex;
#[cfg(feature = "markdown")]
pub mod markdown;
#[cfg(feature = "markdown")]
pub mod picture;
pub mod provenance;
pub mod rust;
#[cfg(feature = "markdown")]
pub(crate) mod svg;

use crate::mechanics::Dynamics;
use crate::program::{Arg, Dim, Id, Node, Program, Programs, Shape};

/// The argument name of an input array.
pub fn arg_name(a: Arg) -> &'static str {
    match a {
        Arg::Param => "p",
        Arg::Coeff => "k",
        Arg::Q => "q",
        Arg::Qd => "qd",
        Arg::Qdd => "qdd",
        Arg::R => "r",
        Arg::Rd => "rd",
        Arg::A => "a",
        Arg::U => "u",
        Arg::Solved => unreachable!("solved values are replaced before emission"),
    }
}

/// The length of a dimension for a model.
pub fn dim_len(d: &Dynamics, p: &Programs, dim: Dim) -> usize {
    let m = &d.model;
    match dim {
        Dim::Nq => m.independent().len(),
        Dim::Nr => m.prescribed.len(),
        Dim::Na => m.inputs.len(),
        Dim::Nu => d.nu(),
        Dim::Nx => 2 * m.independent().len(),
        Dim::Np => p.points.len(),
        Dim::Np2 => 2 * p.points.len(),
        Dim::Nv => m.independent().len() + m.prescribed.len(),
        Dim::Ndep => m.dependent,
        Dim::Nl => m.legs.len(),
        Dim::Nl2 => 2 * m.legs.len(),
        Dim::Nk => p.coefficients.len(),
        Dim::Nb => p.base.len(),
        Dim::Two => 2,
    }
}

/// The length of an input array (0 for `k`, which is a struct).
pub fn arg_len(d: &Dynamics, p: &Programs, a: Arg) -> usize {
    match a {
        Arg::Param => d.model.parameters.len(),
        _ => a.dim().map_or(0, |dim| dim_len(d, p, dim)),
    }
}

/// The number of elements of an output.
pub fn shape_len(d: &Dynamics, p: &Programs, shape: Shape) -> usize {
    match shape {
        Shape::Vector(n) => dim_len(d, p, n),
        Shape::Matrix(r, c) => dim_len(d, p, r) * dim_len(d, p, c),
        Shape::Scalar => 1,
    }
}

/// Whether a program reads an input array.
pub fn uses(program: &Program, a: Arg) -> bool {
    program
        .nodes()
        .iter()
        .zip(program.live().iter().copied())
        .any(|(n, live)| live && matches!(n, Node::Input(x, _) if *x == a))
}

/// The header lines on conventions and operation counts shared by the C and Rust outputs.
pub fn description(d: &Dynamics, p: &Programs) -> Vec<String> {
    let m = &d.model;
    let s = &m.symbols;
    let names = |ids: &[crate::algebra::symbols::SymId]| {
        ids.iter()
            .map(|&i| s.name(i))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = vec![
        m.title.clone(),
        String::new(),
        "tau = M(q, r) qdd + C(q, qd, r, rd) + G(q, r) a".to_string(),
        String::new(),
        format!("q = ({}): generalized coordinates; tau has one entry per q", names(m.independent())),
        if m.prescribed.is_empty() {
            "r = (): the model has no prescribed coordinates (r and rd are unused)".to_string()
        } else {
            format!("r = ({0}): prescribed coordinates; their values r and velocities rd are arguments, their accelerations ({1}) enter through a", names(&m.prescribed), m.prescribed.iter().map(|&r| s.name(s.acceleration(r))).collect::<Vec<_>>().join(", "))
        },
        format!("a = ({}): the field and base-acceleration vector of the G a term", names(&m.inputs)),
        if m.actuators.is_empty() {
            "u: the actuator inputs; the model declares no actuators, so B = I and u = tau".to_string()
        } else {
            format!(
                "u = ({}): the actuator inputs ({}); the generalized force is B u with B = d(driven)/dq (NQ x NU)",
                m.actuators.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", "),
                m.actuators.iter().map(|a| format!("{} drives {}", a.name, a.drives_text)).collect::<Vec<_>>().join(", ")
            )
        },
        format!("params = ({})", m.parameters.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")),
        "M is row-major NQ x NQ; G is row-major NQ x NA (joints x field components, so tau = M qdd + C + G a).".to_string(),
        "forward_dynamics gives qdd = M^-1 (B u - C - G a); linearize gives it with A = df/dx (NX x NX) and Bx = df/du (NX x NU), row-major, for xdot = f(x, u), x = (q, qd).".to_string(),
        if m.loops.is_empty() {
            format!("C = H(q, r) w^2 with w = ({}), squared entry by entry.", m.velocity_basis.iter().map(|w| w.linear_text(s)).collect::<Vec<_>>().join(", "))
        } else {
            loops_line(m)
        },
        format!(
            "points gives pos (NP x 2) of the NP = {} points ({}: com is the whole robot's centre of mass); point_jacobians gives J = d pos / d(q, r) (2 NP x (NQ + NR), row 2i + c is coordinate c of point i, columns q then r, so that pos_dot = J (qd, rd)); point_bias gives b = Jdot (qd, rd) (2 NP), the points' accelerations when qdd = 0 and rdd = 0.",
            p.points.len(),
            p.points.join(", ")
        ),
        "energy gives the kinetic energy T and the potential V = sum of m (a1 x + a2 y) of the field.".to_string(),
        identifiability(p),
    ];
    if !m.legs.is_empty() {
        out.push(format!(
            "leg gives each leg's (L, phi) (NL x 2, NL = {}: {}): the distance from its first point to its second and that direction's angle from the upward vertical, counter-clockwise, in (-pi, pi]; leg_jacobian gives J = d(L, phi)/dq (2 NL x NQ), so that virtual model control is tau = J^T (F, Tp).",
            m.legs.len(),
            m.legs.iter().map(|l| format!("{} from {} to {}", l.name, p.points[l.from], p.points[l.to])).collect::<Vec<_>>().join(", ")
        ));
    }
    out.extend([
        "k = coeffs(params) holds the lumped parameter coefficients; compute it once per parameter set.".to_string(),
    ]);
    if let Some(why) = d.basis_choice.explanation(m, &|x| x.to_string()) {
        out.insert(out.len() - 1, why);
    }
    if let Some(sign) = field_sign(d) {
        out.insert(out.len() - 1, sign);
    }
    if let Some(notes) = &m.notes {
        out.push(String::new());
        out.extend(notes.trim().lines().map(str::to_string));
    }
    out.push(String::new());
    out.push("Floating-point operations per call:".to_string());
    for (name, count) in operation_counts(p) {
        out.push(format!("  {name:<18} {count}"));
    }
    out
}

/// How a loop model's functions are made, in place of `C = H w²`.
fn loops_line(m: &crate::front::model::Model) -> String {
    let s = &m.symbols;
    let dep: Vec<&str> = m
        .dependent_coordinates()
        .iter()
        .map(|&q| s.name(q))
        .collect();
    let loops: Vec<String> = m
        .loops
        .iter()
        .map(|l| {
            format!(
                "{} ({} and {})",
                l.name,
                s.name(l.sides[0].coordinate),
                s.name(l.sides[1].coordinate)
            )
        })
        .collect();
    format!(
        "Loops: {} fix the dependent coordinates qdep = ({}) in closed form (a dyad each: one sqrt, two atan2), which closure gives (NDEP). Every function here is the open tree's in (q, qdep), reduced by S = d(q, qdep)/dq (qdep_dot = S_dep qd, from a 2 x 2 solve per loop): M = S^T M_tree S, C = S^T (M_tree sigma + C_tree(q, qdep, S qd)) with sigma the tree's accelerations when qdd = 0 (C is not a trigonometric polynomial, so it is not written as H w^2), G = S^T G_tree, B = S^T B_tree, J = J_tree S. regressor, base_regressor and base_parameters hold at the model file's lengths: S depends on them, so tau = Y k holds for other inertial values but not for other lengths.",
        loops.join(", "),
        dep.join(", ")
    )
}

/// What the regressor's columns can tell apart: `NB` of the `NK` lumped
/// coefficients, the rest entering `tau` only in combinations or not at all.
fn identifiability(p: &Programs) -> String {
    let (nk, nb) = (p.coefficients.len(), p.base.len());
    let used: std::collections::BTreeSet<usize> = p
        .base_parameters
        .iter()
        .flatten()
        .map(|&(j, _)| j)
        .collect();
    let absent = nk - used.len();
    let folded = used.len() - nb;
    format!(
        "regressor gives Y (NQ x NK) with tau = Y k exactly. Its columns span NB = {nb} dimensions (the rank of Y over random states, checked by the tests): {}{}. base_regressor gives the NB base columns Yb (NQ x NB) and base_parameters the identifiable combinations beta (NB), with tau = Yb beta.",
        if absent == 0 {
            String::new()
        } else {
            format!(
                "{absent} of the NK = {nk} coefficients do not enter tau (they serve the points, the energy or the velocity-basis form), "
            )
        },
        if folded == 0 {
            "every coefficient that enters tau is identifiable on its own".to_string()
        } else {
            format!(
                "{folded} more enter only in combinations with the others, so only the NB base parameters are identifiable"
            )
        }
    )
}

/// What the field's components mean, for every output's comment: `V = Σ m (a1 x + a2 y)`
/// makes the field the base frame's acceleration minus gravity, so gravity pointing
/// down gives a positive second component (the trap of passing `−9.81`).
pub fn field_sign(d: &Dynamics) -> Option<String> {
    let [a1, a2] = d.model.field?;
    let s = &d.model.symbols;
    let (x, y) = (s.name(a1), s.name(a2));
    Some(format!(
        "The field ({x}, {y}) enters as V = sum of m ({x} x + {y} y): it is the base frame's acceleration minus the gravity vector, so gravity g pointing down (-y) gives {y} = +g (+9.81, not -9.81), and {x} = {y} = 0 means no gravity."
    ))
}

/// Every emitted function's name and operation count, `coeffs` first.
pub fn operation_counts(p: &Programs) -> Vec<(&'static str, crate::program::OpCount)> {
    std::iter::once(("coeffs", p.coeffs.count()))
        .chain(p.functions.iter().map(|f| (f.spec.name, f.program.count())))
        .collect()
}

/// For inline trigonometry: for every live `sin`/`cos` node, the indices of the
/// `sin` and the `cos` node of the same argument (either may be missing), so one
/// call computes both.
pub fn trig_pairs(program: &Program) -> Vec<Option<(Option<usize>, Option<usize>)>> {
    let live = program.live();
    let mut by_arg: std::collections::HashMap<crate::program::Id, (Option<usize>, Option<usize>)> =
        Default::default();
    for (i, node) in program.nodes().iter().enumerate() {
        match *node {
            Node::Sin(a) if live[i] => by_arg.entry(a).or_default().0 = Some(i),
            Node::Cos(a) if live[i] => by_arg.entry(a).or_default().1 = Some(i),
            _ => {}
        }
    }
    program
        .nodes()
        .iter()
        .map(|node| match node {
            Node::Sin(a) | Node::Cos(a) => by_arg.get(a).copied(),
            _ => None,
        })
        .collect()
}

/// Writes one inline sine/cosine call: the argument's text, the numbers of the
/// sine and cosine temporaries, and whether the program reads each.
pub type SinCosWriter<'a> = dyn Fn(&mut String, &str, usize, usize, [bool; 2]) + 'a;

/// How a language writes the statements of a straight-line body; the C and the
/// Rust emitters differ only in these spellings.
pub struct Syntax<'a> {
    /// Text before a temporary's number in its definition (`    const double t`, `let t`).
    pub define: &'a str,
    /// Before a parameter's name (`p->`, `p.`).
    pub param: &'a str,
    /// The coefficients' array (`k->k`, `k.k`).
    pub coeff: &'a str,
    /// A constant's spelling.
    pub constant: &'a dyn Fn(f64) -> String,
    /// Around the argument of `sin` (`("sin(", ")")`, `("", ".sin()")`).
    pub sin: (&'a str, &'a str),
    /// Around the argument of `cos`.
    pub cos: (&'a str, &'a str),
    /// Around the argument of `sqrt`.
    pub sqrt: (&'a str, &'a str),
    /// `atan2(y, x)` as `(before y, between, after x)`.
    pub atan2: (&'a str, &'a str, &'a str),
    /// Marks an input array as deliberately unused.
    pub unused: &'a dyn Fn(&mut String, &str),
    /// With inline trigonometry: defines temporaries `s` and `c` as the sine and
    /// cosine of the argument text, in one call. The flags say whether the
    /// program reads each (C still needs a variable for an unread one, Rust writes `_`).
    pub sincos: &'a SinCosWriter<'a>,
}

/// How a statement refers to a node's value: arguments by reference to their
/// spelling, so that no name needs its own allocation.
#[derive(Clone)]
pub enum Name<'a> {
    /// Not defined yet.
    Unset,
    /// `t<n>`.
    Temp(usize),
    /// `array[index]`: an argument's element.
    Element(&'a str, u32),
    /// A parameter: the prefix (`p->`, `p.`), then its name.
    Param(&'a str, &'a str),
    /// A literal.
    Text(String),
}

impl Name<'_> {
    /// Appends the name.
    pub fn push_to(&self, out: &mut String) {
        match self {
            Name::Unset => unreachable!("operands come first"),
            Name::Temp(n) => {
                out.push('t');
                push_number(out, *n);
            }
            Name::Element(array, index) => {
                out.push_str(array);
                out.push('[');
                push_number(out, *index as usize);
                out.push(']');
            }
            Name::Param(prefix, name) => {
                out.push_str(prefix);
                out.push_str(name);
            }
            Name::Text(s) => out.push_str(s),
        }
    }
}

/// Writes one statement per live operation of a program (`t<n> = a op b`,
/// numbered in order) and returns every node's name, for the outputs. Each of
/// the function's argument arrays `inputs` (`k` or `p` among them) that the
/// program does not read is marked unused first. Written with `push_str`, not `format!`: this is the emitters' inner loop.
pub fn statements<'a>(
    out: &mut String,
    d: &'a Dynamics,
    prog: &Program,
    syntax: &Syntax<'a>,
    inputs: &[Arg],
    trig: crate::front::model::TrigMode,
) -> Vec<Name<'a>> {
    for &a in inputs.iter().filter(|&&a| !uses(prog, a)) {
        (syntax.unused)(out, arg_name(a));
    }
    let live = prog.live();
    let mut names: Vec<Name> = vec![Name::Unset; prog.nodes().len()];
    let mut next = 0;
    let pairs = if trig == crate::front::model::TrigMode::Inline {
        trig_pairs(prog)
    } else {
        Vec::new()
    };
    for (i, node) in prog.nodes().iter().enumerate() {
        if !live[i] {
            continue;
        }
        if let (Node::Sin(a) | Node::Cos(a), Some(Some((s, c)))) = (*node, pairs.get(i)) {
            // One inline call gives both; the second node of the pair is named already.
            if matches!(names[i], Name::Unset) {
                let (ts, tc) = (next, next + 1);
                next += 2;
                let mut arg = String::new();
                names[a.0 as usize].push_to(&mut arg);
                (syntax.sincos)(out, &arg, ts, tc, [s.is_some(), c.is_some()]);
                for (idx, t) in [(*s, ts), (*c, tc)] {
                    if let Some(idx) = idx {
                        names[idx] = Name::Temp(t);
                    }
                }
            }
            continue;
        }
        match *node {
            Node::Input(Arg::Param, j) => {
                names[i] = Name::Param(syntax.param, &d.model.parameters[j as usize].name);
                continue;
            }
            Node::Input(Arg::Coeff, j) => {
                names[i] = Name::Element(syntax.coeff, j);
                continue;
            }
            Node::Input(a, j) => {
                names[i] = Name::Element(arg_name(a), j);
                continue;
            }
            Node::Const(c) => {
                names[i] = Name::Text((syntax.constant)(prog.constant_value(c).to_f64()));
                continue;
            }
            _ => {}
        }
        // Literal operators keep each push a few inline stores, not a copy call.
        out.push_str(syntax.define);
        push_number(out, next);
        out.push_str(" = ");
        let binary = |out: &mut String, a: Id, op: &str, b: Id| {
            names[a.0 as usize].push_to(out);
            out.push_str(op);
            names[b.0 as usize].push_to(out);
        };
        match *node {
            Node::Add(a, b) => binary(out, a, " + ", b),
            Node::Sub(a, b) => binary(out, a, " - ", b),
            Node::Mul(a, b) => binary(out, a, " * ", b),
            Node::Div(a, b) => binary(out, a, " / ", b),
            Node::Neg(a) => {
                out.push('-');
                names[a.0 as usize].push_to(out);
            }
            Node::Sin(a) | Node::Cos(a) => {
                let (open, close) = if matches!(node, Node::Sin(_)) {
                    syntax.sin
                } else {
                    syntax.cos
                };
                out.push_str(open);
                names[a.0 as usize].push_to(out);
                out.push_str(close);
            }
            Node::Sqrt(a) => {
                out.push_str(syntax.sqrt.0);
                names[a.0 as usize].push_to(out);
                out.push_str(syntax.sqrt.1);
            }
            Node::Atan2(y, x) => {
                out.push_str(syntax.atan2.0);
                names[y.0 as usize].push_to(out);
                out.push_str(syntax.atan2.1);
                names[x.0 as usize].push_to(out);
                out.push_str(syntax.atan2.2);
            }
            Node::Input(..) | Node::Const(_) => unreachable!("named above"),
        }
        out.push_str(";\n");
        names[i] = Name::Temp(next);
        next += 1;
    }
    names
}

/// Appends a decimal number (cheaper than `write!` in the emitters' inner loop).
pub fn push_number(out: &mut String, n: usize) {
    if n < 10 {
        // One digit, one byte: an inline store.
        out.push(char::from(b'0' + n as u8));
    } else {
        // itoa writes two digits per step from a table, without `fmt`'s machinery.
        out.push_str(itoa::Buffer::new().format(n));
    }
}

#[cfg(test)]
mod tests {
    /// The emitters' decimal numbers read as `std`'s formatting writes them.
    #[test]
    fn pushed_numbers_are_decimal() {
        for n in [0, 7, 10, 99, 100, 12_345, 1 << 40, usize::MAX] {
            let mut out = String::from("t");
            super::push_number(&mut out, n);
            assert_eq!(out, format!("t{n}"));
        }
    }
}
