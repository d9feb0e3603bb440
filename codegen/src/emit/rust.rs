//! The Rust module, written as source text like the C header: the proc-macro
//! hands it to the compiler in one `TokenStream::from_str` call, and with the
//! `render` feature it is parsed by `syn` and formatted by `prettyplease` into
//! `generated/src/<model>.rs`.
//!
//! Text rather than tokens built one by one: inside rustc every token a
//! proc-macro creates is a call across the proc-macro bridge, and building the
//! biped's ~4,000 tokens cost more than deriving it (see BENCHMARKS.md).

use super::inline_trig as trig;
use crate::emit::{Name, Syntax, arg_name, description, statements};
use crate::front::model::TrigMode;
use crate::mechanics::Dynamics;
use crate::program::{Arg, Function, Program, Programs, Shape};
use std::fmt::Write;

/// The module's items (without a `mod` wrapper) as Rust source; the API mirrors
/// the C header. Unformatted: one item or statement per line.
pub fn source(d: &Dynamics, p: &Programs, trig: TrigMode) -> String {
    source_with(d, p, trig, &mut Bodies::Inline)
}

/// Where the functions' statements go: into the source, or (for [`render`]) into
/// strings of their own with a placeholder statement in the source.
#[cfg_attr(not(feature = "render"), allow(dead_code))]
enum Bodies {
    Inline,
    /// The bodies' statements, and the long output arrays' elements.
    Apart(Vec<String>, Vec<String>),
}

/// The placeholder statement of a body written apart: `__lagrangen_body!(i);`.
const BODY_MARK: &str = "__lagrangen_body!(";

/// The placeholder expression of an output array written apart: `__lagrangen_list_i`.
const LIST_MARK: &str = "__lagrangen_list_";

/// Arrays with more text than this go apart: shorter ones stay in the items and
/// keep prettyplease's layout.
const SHORT_LIST: usize = 60;

fn source_with(d: &Dynamics, p: &Programs, trig: TrigMode, bodies: &mut Bodies) -> String {
    let m = &d.model;
    // A statement is under 40 bytes; the items around them a few kB.
    let mut out = String::with_capacity(8 * 1024 + 40 * p.node_count());
    // No inner attributes: the file works both as a module file (`mod robot;`) and
    // through `include!`; the module's documentation is [`module_doc`], for whoever
    // declares the module.
    for (name, what, n) in [
        ("NQ", "generalized coordinates `q`", m.independent().len()),
        ("NR", "prescribed coordinates `r`", m.prescribed.len()),
        (
            "NA",
            "field and base-acceleration components `a`",
            m.inputs.len(),
        ),
        ("NU", "actuator inputs `u`", d.nu()),
        (
            "NX",
            "states `x = (q, qd)` of the linearisation",
            2 * m.independent().len(),
        ),
        ("NK", "lumped coefficients `k`", p.coefficients.len()),
        (
            "NB",
            "base parameters `beta`, the combinations of `k` the regressor tells apart",
            p.base.len(),
        ),
        ("NP", "points, `com` first", p.points.len()),
        ("NP2", "point coordinates, `2 NP`", 2 * p.points.len()),
        (
            "NV",
            "velocities `(qd, rd)`, `NQ + NR`",
            m.independent().len() + m.prescribed.len(),
        ),
    ]
    .into_iter()
    .chain((m.dependent > 0).then_some((
        "NDEP",
        "dependent coordinates `qdep` that the loops fix",
        m.dependent,
    )))
    .chain(
        [
            ("NL", "legs", m.legs.len()),
            ("NL2", "legs' lengths and angles, `2 NL`", 2 * m.legs.len()),
        ]
        .into_iter()
        .filter(|_| !m.legs.is_empty()),
    ) {
        writeln!(
            out,
            "#[doc = \" Number of {what}.\"]\npub const {name}: usize = {n};"
        )
        .unwrap();
    }
    for (i, point) in p.points.iter().enumerate() {
        writeln!(
            out,
            "#[doc = \" The row of point `{point}` in `points`.\"]\npub const POINT_{}: usize = {i};",
            point.to_uppercase()
        )
        .unwrap();
    }
    for (i, &q) in m.dependent_coordinates().iter().enumerate() {
        let q = m.symbols.name(q);
        writeln!(
            out,
            "#[doc = \" The entry of `{q}` in `closure`'s `qdep`.\"]\npub const DEP_{}: usize = {i};",
            q.to_uppercase()
        )
        .unwrap();
    }
    for (i, leg) in m.legs.iter().enumerate() {
        writeln!(
            out,
            "#[doc = \" The row of leg `{}` in `leg` (and rows `2 LEG_{1}`, `2 LEG_{1} + 1` of `leg_jacobian`).\"]\npub const LEG_{1}: usize = {i};",
            leg.name,
            leg.name.to_uppercase()
        )
        .unwrap();
    }
    // Parameter names follow the model file (`I1`), not Rust's case conventions.
    out.push_str(
        "#[doc = \" The physical parameters.\"]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         #[allow(non_snake_case)]\n\
         pub struct Params<T> {\n",
    );
    // A struct must use its type parameter; names cannot start with `_`, so this
    // field never clashes with a parameter.
    let phantom = "_phantom: ::core::marker::PhantomData";
    if m.parameters.is_empty() {
        writeln!(
            out,
            "#[doc = \" The model has no parameters.\"]\npub {phantom}<T>,"
        )
        .unwrap();
    }
    for par in &m.parameters {
        // The unit's brackets escaped: rustdoc would read `[kg]` as a link.
        doc(
            &mut out,
            "#[doc = ",
            &format!(" {} \\[{}\\]", par.description, par.unit),
        );
        writeln!(out, "pub {}: T,", par.name).unwrap();
    }
    out.push_str(
        "}\n#[doc = \" The model file's parameter values.\"]\n\
         pub const PARAMS: Params<f64> = Params {\n",
    );
    if m.parameters.is_empty() {
        writeln!(out, "{phantom},").unwrap();
    }
    for par in &m.parameters {
        // The spelling of `proc_macro2::Literal::f64_suffixed`.
        writeln!(out, "{}: {}f64,", par.name, par.value).unwrap();
    }
    out.push_str(
        "};\n\
         impl<T: ::nalgebra::RealField + Copy> Params<T> {\n\
         #[doc = \" Converts parameters given in `f64` (e.g. [`PARAMS`]).\"]\n\
         pub fn from_f64(p: &Params<f64>) -> Self {\n",
    );
    if m.parameters.is_empty() {
        writeln!(out, "let _ = p;\nParams {{\n{phantom},").unwrap();
    } else {
        out.push_str("Params {\n");
    }
    for par in &m.parameters {
        writeln!(out, "{0}: ::nalgebra::convert(p.{0}),", par.name).unwrap();
    }
    out.push_str(
        "}\n}\n}\n\
         impl From<Params<f64>> for Params<f32> {\n\
         fn from(p: Params<f64>) -> Self {\n\
         Params::from_f64(&p)\n\
         }\n\
         }\n\
         #[doc = \" The lumped coefficients `k`, computed once per parameter set by [`coeffs`].\"]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         pub struct Coeffs<T> {\n\
         #[doc = \" `k[i]`.\"]\n\
         pub k: [T; NK],\n\
         }\n\
         #[doc = \" The lumped coefficients from the physical parameters.\"]\n\
         pub fn coeffs<T: ::nalgebra::RealField + Copy>(p: &Params<T>) -> Coeffs<T> {\n",
    );
    let names = body(&mut out, bodies, d, &p.coeffs, &[Arg::Param], trig);
    out.push_str("Coeffs { k: ");
    array(&mut out, bodies, &names, &p.coeffs.outputs[0].values);
    out.push_str(" }\n}\n");
    if trig == TrigMode::Inline {
        inline_trig_items(&mut out);
    }
    for f in &p.functions {
        function(&mut out, bodies, d, f, trig);
    }
    out
}

/// The module's documentation: the conventions and the operation counts (the same
/// lines as the C header's comment), one line each.
pub fn module_doc(d: &Dynamics, p: &Programs) -> Vec<String> {
    description(d, p)
}

/// `{attribute}"text"]` on a line: a doc attribute, the text escaped as
/// `proc_macro2::Literal::string` escapes it.
fn doc(out: &mut String, attribute: &str, text: &str) {
    writeln!(out, "{attribute}{text:?}]").unwrap();
}

/// A nalgebra type of an output's shape (`::nalgebra::SMatrix<T, NQ, NA>`).
fn nalgebra_type(shape: Shape) -> String {
    match shape {
        Shape::Vector(n) => format!("::nalgebra::SVector<T, {}>", n.name()),
        Shape::Matrix(r, c) => format!("::nalgebra::SMatrix<T, {}, {}>", r.name(), c.name()),
        Shape::Scalar => "T".to_string(),
    }
}

fn function(out: &mut String, bodies: &mut Bodies, d: &Dynamics, f: &Function, trig: TrigMode) {
    let spec = f.spec;
    let note = f
        .note
        .as_ref()
        .map_or(String::new(), |n| format!(" Computed as {n}."));
    doc(out, "#[doc = ", &format!(" {}.{note}", spec.doc));
    let bound = match trig {
        TrigMode::Libm => "::nalgebra::RealField + Copy",
        TrigMode::Inline => "::nalgebra::RealField + Copy + InlineTrig",
    };
    let mut params = Vec::new();
    if spec.takes_coeffs {
        params.push("k: &Coeffs<T>".to_string());
    }
    for &a in spec.inputs {
        let len = a.dim().expect("array arguments have a dimension").name();
        params.push(format!("{}: &::nalgebra::SVector<T, {len}>", arg_name(a)));
    }
    write!(
        out,
        "pub fn {}<T: {bound}>({}",
        spec.name,
        params.join(", ")
    )
    .unwrap();
    out.push_str(") -> ");
    let outs: Vec<String> = spec
        .outputs
        .iter()
        .map(|o| nalgebra_type(o.shape))
        .collect();
    if outs.len() == 1 {
        out.push_str(&outs[0]);
    } else {
        write!(out, "({})", outs.join(", ")).unwrap();
    }
    out.push_str(" {\n");
    let args: Vec<Arg> = spec
        .takes_coeffs
        .then_some(Arg::Coeff)
        .into_iter()
        .chain(spec.inputs.iter().copied())
        .collect();
    let names = body(out, bodies, d, &f.program, &args, trig);
    let several = spec.outputs.len() > 1;
    if several {
        out.push('(');
    }
    for (i, (o, values)) in spec.outputs.iter().zip(&f.program.outputs).enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        if o.shape == Shape::Scalar {
            list(out, &names, &values.values);
            continue;
        }
        out.push_str(&match o.shape {
            Shape::Scalar => unreachable!("written above"),
            Shape::Vector(n) => format!(
                "::nalgebra::SVector::<T, {}>::from_column_slice(&",
                n.name()
            ),
            Shape::Matrix(r, c) => format!(
                "::nalgebra::SMatrix::<T, {}, {}>::from_row_slice(&",
                r.name(),
                c.name()
            ),
        });
        array(out, bodies, &names, &values.values);
        out.push(')');
    }
    if several {
        out.push(')');
    }
    out.push_str("\n}\n");
}

/// `[a, b, c]`, or (apart) a placeholder for it when it is long.
fn array(out: &mut String, bodies: &mut Bodies, names: &[Name], values: &[crate::program::Id]) {
    let mut text = String::new();
    list(&mut text, names, values);
    match bodies {
        Bodies::Apart(_, lists) if text.len() > SHORT_LIST => {
            write!(out, "{LIST_MARK}{}", lists.len()).unwrap();
            lists.push(text);
        }
        _ => {
            out.push('[');
            out.push_str(&text);
            out.push(']');
        }
    }
}

/// `a, b, c`: the names of some nodes.
fn list(out: &mut String, names: &[Name], values: &[crate::program::Id]) {
    for (j, v) in values.iter().enumerate() {
        if j > 0 {
            out.push_str(", ");
        }
        names[v.0 as usize].push_to(out);
    }
}

/// The statements of a program; returns every node's name, for its outputs.
fn body<'a>(
    out: &mut String,
    bodies: &mut Bodies,
    d: &'a Dynamics,
    prog: &Program,
    inputs: &[Arg],
    trig: TrigMode,
) -> Vec<Name<'a>> {
    let syntax = Syntax {
        define: "let t",
        param: "p.",
        coeff: "k.k",
        constant: &|x| format!("::nalgebra::convert::<f64, T>({x}f64)"),
        sin: ("", ".sin()"),
        cos: ("", ".cos()"),
        sqrt: ("", ".sqrt()"),
        atan2: ("", ".atan2(", ")"),
        unused: &|out, a| writeln!(out, "let _ = {a};").unwrap(),
        sincos: &|out, x, s, c, [read_s, read_c]| {
            let name = |t: usize, read: bool| if read { format!("t{t}") } else { "_".into() };
            let (s, c) = (name(s, read_s), name(c, read_c));
            writeln!(out, "let ({s}, {c}) = {x}.sin_cos_inline();").unwrap()
        },
    };
    match bodies {
        Bodies::Inline => statements(out, d, prog, &syntax, inputs, trig),
        Bodies::Apart(apart, _) => {
            let mut text = String::with_capacity(40 * prog.nodes().len());
            let names = statements(&mut text, d, prog, &syntax, inputs, trig);
            writeln!(out, "{BODY_MARK}{});", apart.len()).unwrap();
            apart.push(text);
            names
        }
    }
}

/// The formatted file `generated/src/<model>.rs`: the provenance comment, then the
/// module's items through `syn` (which doubles as a check that the source is
/// valid Rust) and `prettyplease`.
#[cfg(feature = "render")]
pub fn render(
    d: &Dynamics,
    p: &Programs,
    provenance: &super::provenance::Provenance,
    trig: TrigMode,
) -> String {
    let [l1, l2] = provenance.lines();
    let mut out = format!("// {l1}\n// {l2}\n//\n");
    for line in module_doc(d, p) {
        out.push_str(format!("// {line}").trim_end());
        out.push('\n');
    }
    out.push('\n');
    match formatted_apart(d, p, trig) {
        Some(text) => out.push_str(&text),
        None => out.push_str(&formatted_whole(&source(d, p, trig))),
    }
    out
}

/// The items through `syn` and `prettyplease`, every statement too.
#[cfg(feature = "render")]
fn formatted_whole(source: &str) -> String {
    let file = syn::parse_file(source).expect("the emitter writes valid Rust");
    prettyplease::unparse(&file)
}

/// [`formatted_whole`]'s text made faster: the items around the statements go
/// through `syn` and `prettyplease`, the statements (most of a large model's text,
/// and already one short `let` a line, as prettyplease prints them) are put in
/// at the placeholders' indentation, and long output arrays are laid out here:
/// on the line when they fit, else one element a line. `None` when a statement
/// is long enough that prettyplease might break it: then only the whole route
/// gives its layout. A test compares both routes' syntax.
#[cfg(feature = "render")]
fn formatted_apart(d: &Dynamics, p: &Programs, trig: TrigMode) -> Option<String> {
    // prettyplease's margin is 89 columns; statements stay well inside it here.
    const WIDTH: usize = 80;
    let mut bodies = Bodies::Apart(Vec::new(), Vec::new());
    let skeleton = formatted_whole(&source_with(d, p, trig, &mut bodies));
    let Bodies::Apart(bodies, lists) = bodies else {
        unreachable!("made apart above")
    };
    let size = bodies.iter().chain(&lists).map(String::len).sum::<usize>();
    let mut out = String::with_capacity(skeleton.len() + size * 5 / 4);
    let mut used = 0;
    for line in skeleton.lines() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let Some(index) = trimmed
            .strip_prefix(BODY_MARK)
            .and_then(|rest| rest.strip_suffix(");"))
        else {
            put_arrays(&mut out, line, indent, &lists);
            continue;
        };
        let index: usize = index.parse().expect("the placeholder's number");
        for statement in bodies[index].lines() {
            if indent.len() + statement.len() > WIDTH {
                return None;
            }
            out.push_str(indent);
            out.push_str(statement);
            out.push('\n');
        }
        used += 1;
    }
    assert_eq!(
        used,
        bodies.len(),
        "every body's placeholder is in the formatted items"
    );
    Some(out)
}

/// One line of the formatted items with its array placeholders replaced: the
/// elements on the line when it stays within 100 columns, else `[` ending the
/// line, one element a line four columns in, and `]` starting the rest.
#[cfg(feature = "render")]
fn put_arrays(out: &mut String, line: &str, indent: &str, lists: &[String]) {
    let Some(at) = line.find(LIST_MARK) else {
        out.push_str(line);
        out.push('\n');
        return;
    };
    let digits = line[at + LIST_MARK.len()..]
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(line.len() - at - LIST_MARK.len());
    let end = at + LIST_MARK.len() + digits;
    let index: usize = line[at + LIST_MARK.len()..end]
        .parse()
        .expect("the placeholder's number");
    let (before, after) = (&line[..at], &line[end..]);
    let elements = &lists[index];
    if before.len() + elements.len() + 2 + after.len() <= 100 && !after.contains(LIST_MARK) {
        out.push_str(before);
        out.push('[');
        out.push_str(elements);
        out.push(']');
        out.push_str(after);
        out.push('\n');
        return;
    }
    out.push_str(before);
    out.push_str("[\n");
    for element in elements.split(", ") {
        out.push_str(indent);
        out.push_str("    ");
        out.push_str(element);
        out.push_str(",\n");
    }
    let rest = format!("{indent}]{after}");
    put_arrays(out, &rest, indent, lists);
}

/// The inline sine/cosine of [`crate::trig`] as a trait implemented for `f64` and
/// `f32` in the emitted module.
fn inline_trig_items(out: &mut String) {
    out.push_str(
        "#[doc = \" `sin` and `cos` at once with no branch and no library call: `k = round(x·2/π)`\"]\n\
         #[doc = \" by adding and subtracting 1.5·2^52 (2^23 for `f32`), `r = x − k·π/2` in three\"]\n\
         #[doc = \" parts, minimax polynomials on |r| ≤ π/4, and the quadrant `k mod 4` applied\"]\n\
         #[doc = \" with bit masks. Valid for |x| < 1.6e6 (`f64`), 1e4 (`f32`).\"]\n\
         pub trait InlineTrig: Copy {\n\
         #[doc = \" `(sin x, cos x)`.\"]\n\
         fn sin_cos_inline(self) -> (Self, Self);\n\
         }\n",
    );
    let f64_lit = |x: f64| format!("{x}f64");
    let f32_lit = |x: f64| format!("{}f32", x as f32);
    for (k, ty, bits, int, sign, lit) in [
        (
            &trig::F64,
            "f64",
            "u64",
            "i64",
            62,
            &f64_lit as &dyn Fn(f64) -> String,
        ),
        (&trig::F32, "f32", "u32", "i32", 30, &f32_lit),
    ] {
        let [p1, p2, p3] = k.pio2.map(lit);
        writeln!(
            out,
            "#[allow(clippy::approx_constant)]\n\
             impl InlineTrig for {ty} {{\n\
             #[inline]\n\
             fn sin_cos_inline(self) -> (Self, Self) {{\n\
             let x = self;\n\
             let k = (x * {two_over_pi} + {shift}) - {shift};\n\
             let r = ((x - k * {p1}) - k * {p2}) - k * {p3};\n\
             let z = r * r;\n\
             let sr = r + r * z * ({sin});\n\
             let cr = ({one} - {half} * z) + z * z * ({cos});\n\
             let q = k as {int} as {bits};\n\
             let swap = 0{bits}.wrapping_sub(q & 1);\n\
             let (bs, bc) = (sr.to_bits(), cr.to_bits());\n\
             let s = ((bs & !swap) | (bc & swap)) ^ ((q & 2) << {sign}u32);\n\
             let c = ((bc & !swap) | (bs & swap)) ^ ((q.wrapping_add(1) & 2) << {sign}u32);\n\
             (<{ty}>::from_bits(s), <{ty}>::from_bits(c))\n\
             }}\n\
             }}",
            two_over_pi = lit(k.two_over_pi),
            shift = lit(k.shift),
            sin = trig::horner(k.sin, "z", lit),
            cos = trig::horner(k.cos, "z", lit),
            one = lit(1.0),
            half = lit(0.5),
        )
        .unwrap();
    }
}

#[cfg(feature = "render")]
#[cfg(test)]
mod tests {
    use super::*;

    fn models() -> Vec<(String, String)> {
        let mut models: Vec<(String, String)> = [
            (
                "wheeled_biped",
                include_str!("../../../tests/fixtures/wheeled_biped.toml"),
            ),
            (
                "wheeled_biped_bodies",
                include_str!("../../../tests/fixtures/wheeled_biped_bodies.toml"),
            ),
            (
                "wheel_legged",
                include_str!("../../../tests/fixtures/wheel_legged.toml"),
            ),
            (
                "cart_pole",
                include_str!("../../../tests/fixtures/cart_pole.toml"),
            ),
        ]
        .into_iter()
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect();
        let chain = crate::front::catalog::planar_chain(7).expect("a chain");
        models.push(("chain".into(), chain));
        models
    }

    /// The fast route writes the same syntax as prettyplease's whole route, with
    /// either trigonometry, and no longer lines; long arrays are laid out one
    /// element a line.
    #[test]
    fn the_fast_layout_has_prettypleases_tokens() {
        // The same syntax tree: prettyplease prints it the same.
        let tokens = |text: &str| formatted_whole(text);
        for (name, text) in models() {
            let g = crate::generate(&format!("{name}.toml"), text.as_bytes()).expect("derives");
            for trig in [TrigMode::Libm, TrigMode::Inline] {
                let fast = formatted_apart(&g.dynamics, &g.programs, trig)
                    .unwrap_or_else(|| panic!("{name}: the statements are short"));
                let whole = formatted_whole(&source(&g.dynamics, &g.programs, trig));
                assert!(
                    tokens(&fast) == tokens(&whole),
                    "{name} ({trig:?}): the tokens differ"
                );
                // No code line longer than the whole route's (or 100 columns).
                let code = |l: &&str| !l.trim_start().starts_with("//");
                let longest = |t: &str| t.lines().filter(code).map(str::len).max();
                assert!(
                    longest(&fast) <= longest(&whole).max(Some(100)),
                    "{name}: a long line"
                );
            }
        }
        // A long array: `[` ends its line, one element a line, `]` opens the next.
        let mut out = String::new();
        let lists = vec!["t1, t2".to_string(), "x".repeat(120)];
        put_arrays(&mut out, "    f(&__lagrangen_list_1)", "    ", &lists);
        assert_eq!(
            out,
            format!("    f(&[\n        {},\n    ])\n", "x".repeat(120))
        );
        out.clear();
        put_arrays(&mut out, "    (__lagrangen_list_0, g)", "    ", &lists);
        assert_eq!(out, "    ([t1, t2], g)\n");
    }

    /// A statement too long for the margin leaves the layout to prettyplease.
    #[test]
    fn a_long_statement_takes_the_whole_route() {
        let long = "distance_from_the_pivot_to_the_centre_of_mass_of_the_pole_in_metres";
        let text = include_str!("../../../tests/fixtures/cart_pole.toml").replace("lc", long);
        let g = crate::generate("cart_pole.toml", text.as_bytes()).expect("derives");
        assert!(formatted_apart(&g.dynamics, &g.programs, TrigMode::Libm).is_none());
        let whole = formatted_whole(&source(&g.dynamics, &g.programs, TrigMode::Libm));
        assert!(whole.contains(long));
    }
}
