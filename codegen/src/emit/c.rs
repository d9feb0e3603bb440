//! The C header: header-only C99, `static inline` functions of the contract in
//! DESIGN.md, in `double` and (with `_f32` names) in `float`.

use super::inline_trig as trig;
use super::provenance::Provenance;
use crate::emit::{Syntax, arg_len, arg_name, description, push_number, statements};
use crate::front::model::TrigMode;
use crate::mechanics::Dynamics;
use crate::program::{Arg, Dim, Function, Program, Programs, Shape};
use std::fmt::Write;

/// Which float type a set of functions uses.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Precision {
    /// `double`.
    F64,
    /// `float`, with `f`-suffixed literals and `sinf`/`cosf`.
    F32,
}

impl Precision {
    fn ty(self) -> &'static str {
        if self == Precision::F64 {
            "double"
        } else {
            "float"
        }
    }
    fn suffix(self) -> &'static str {
        if self == Precision::F64 { "" } else { "_f32" }
    }
}

/// A float literal that C reads as exactly the value Rust's shortest
/// round-trip printing gives.
pub fn literal(x: f64, precision: Precision) -> String {
    match precision {
        Precision::F64 => format!("{x:?}"),
        Precision::F32 => format!("{:?}f", x as f32),
    }
}

/// Renders the whole header.
pub fn render(
    d: &Dynamics,
    p: &Programs,
    provenance: &Provenance,
    f32_only: bool,
    trig: TrigMode,
) -> String {
    let m = &d.model;
    let name = &m.name;
    let guard = format!("{}_H", name.to_uppercase());
    // Growing by doubling would copy the header several times: reserve about
    // what it takes (a statement is under 48 bytes; the prose is a few kB).
    let mut out = String::with_capacity(8 * 1024 + 2 * 48 * p.node_count());
    let [l1, l2] = provenance.lines();
    writeln!(out, "/* {l1} */\n/* {l2} */\n/*").unwrap();
    for line in description(d, p) {
        // A `*/` in the model's notes must not end the comment early.
        writeln!(
            out,
            "{}",
            format!(" * {}", line.replace("*/", "* /")).trim_end()
        )
        .unwrap();
    }
    writeln!(
        out,
        " *\n * Usage (link with -lm):\n *   {name}_params{s}_t p = {name}_default_params{s}();\n *   {name}_coeffs{s}_t k;\n *   {name}_coeffs{s}(&p, &k);                 once per parameter set\n *   {name}_inverse_dynamics{s}(&k, q, qd, qdd, r, rd, a, tau);   tau from qdd\n *   {name}_forward_dynamics{s}(&k, q, qd, u, r, rd, a, qdd);     qdd from the actuator inputs u\n *   {name}_linearize{s}(&k, q, qd, u, r, rd, a, qdd, A, Bx);     and A, Bx of xdot = f(x, u)\n{}\n */",
        if f32_only {
            " * This header holds only the single-precision (_f32) set.".to_string()
        } else {
            format!(" * The _f32 set ({name}_params_f32_t, {name}_coeffs_f32, …) does the same in float.")
        },
        s = if f32_only { "_f32" } else { "" },
    )
    .unwrap();
    // A loop's closure and a leg call sqrt and atan2 whatever the trigonometry.
    let roots = p.functions.iter().any(|f| {
        let c = f.program.count();
        c.sqrt + c.atan2 > 0
    });
    let includes = match (trig, roots) {
        (TrigMode::Libm, _) => "#include <math.h>\n",
        (TrigMode::Inline, false) => "#include <stdint.h>\n#include <string.h>\n",
        (TrigMode::Inline, true) => "#include <math.h>\n#include <stdint.h>\n#include <string.h>\n",
    };
    writeln!(out, "#ifndef {guard}\n#define {guard}\n\n{includes}\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n").unwrap();
    writeln!(out, "#define {name}_NQ {}", m.independent().len()).unwrap();
    writeln!(out, "#define {name}_NR {}", m.prescribed.len()).unwrap();
    writeln!(out, "#define {name}_NA {}", m.inputs.len()).unwrap();
    writeln!(out, "#define {name}_NU {}", d.nu()).unwrap();
    writeln!(out, "#define {name}_NK {}", p.coefficients.len()).unwrap();
    writeln!(out, "#define {name}_NB {}", p.base.len()).unwrap();
    writeln!(out, "#define {name}_NP {}", p.points.len()).unwrap();
    for (i, point) in p.points.iter().enumerate() {
        writeln!(out, "#define {name}_POINT_{} {i}", point.to_uppercase()).unwrap();
    }
    // Only models with loops or legs have these (no zero-length arrays).
    if m.dependent > 0 {
        writeln!(out, "#define {name}_NDEP {}", m.dependent).unwrap();
        for (i, &q) in m.dependent_coordinates().iter().enumerate() {
            let q = m.symbols.name(q).to_uppercase();
            writeln!(out, "#define {name}_DEP_{q} {i}").unwrap();
        }
    }
    if !m.legs.is_empty() {
        writeln!(out, "#define {name}_NL {}", m.legs.len()).unwrap();
        for (i, leg) in m.legs.iter().enumerate() {
            writeln!(out, "#define {name}_LEG_{} {i}", leg.name.to_uppercase()).unwrap();
        }
    }
    let precisions: &[Precision] = if f32_only {
        &[Precision::F32]
    } else {
        &[Precision::F64, Precision::F32]
    };
    for &prec in precisions {
        render_set(&mut out, d, p, prec, trig);
    }
    writeln!(
        out,
        "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */"
    )
    .unwrap();
    out
}

fn render_set(out: &mut String, d: &Dynamics, p: &Programs, prec: Precision, trig: TrigMode) {
    let m = &d.model;
    let name = &m.name;
    let (ty, sfx) = (prec.ty(), prec.suffix());
    writeln!(out, "\n/* ---- {ty} ---- */\n").unwrap();
    writeln!(out, "typedef struct {{").unwrap();
    if m.parameters.is_empty() {
        // C has no empty structs; the member keeps the contract's types.
        writeln!(out, "    char _empty; /* the model has no parameters */").unwrap();
    }
    for par in &m.parameters {
        writeln!(
            out,
            "    {ty} {}; /* {} [{}] */",
            par.name, par.description, par.unit
        )
        .unwrap();
    }
    writeln!(out, "}} {name}_params{sfx}_t;\n").unwrap();
    // C has no zero-length arrays: a model without coefficients keeps one unused slot.
    let nk = if p.coefficients.is_empty() {
        "1".to_string()
    } else {
        format!("{name}_NK")
    };
    writeln!(out, "typedef struct {{\n    {ty} k[{nk}]; /* lumped coefficients, from {name}_coeffs{sfx} */\n}} {name}_coeffs{sfx}_t;\n").unwrap();

    writeln!(out, "/* The model file's parameter values. */\nstatic inline {name}_params{sfx}_t {name}_default_params{sfx}(void) {{\n    {name}_params{sfx}_t p;").unwrap();
    if m.parameters.is_empty() {
        writeln!(out, "    p._empty = 0;").unwrap();
    }
    for par in &m.parameters {
        writeln!(out, "    p.{} = {};", par.name, literal(par.value, prec)).unwrap();
    }
    writeln!(out, "    return p;\n}}\n").unwrap();

    writeln!(
        out,
        "/* The lumped coefficients k from the physical parameters. */"
    )
    .unwrap();
    writeln!(out, "static inline void {name}_coeffs{sfx}(const {name}_params{sfx}_t *p, {name}_coeffs{sfx}_t *k) {{").unwrap();
    if p.coefficients.is_empty() {
        writeln!(out, "    (void)k;").unwrap();
    }
    body(out, d, &p.coeffs, prec, &[Arg::Param], trig);
    writeln!(out, "}}").unwrap();

    if trig == TrigMode::Inline {
        sincos(out, name, prec);
    }
    for f in &p.functions {
        function(out, d, p, f, prec, trig);
    }
}

fn function(
    out: &mut String,
    d: &Dynamics,
    p: &Programs,
    f: &Function,
    prec: Precision,
    trig: TrigMode,
) {
    let name = &d.model.name;
    let (ty, sfx) = (prec.ty(), prec.suffix());
    let spec = f.spec;
    let mut params = Vec::new();
    if spec.takes_coeffs {
        params.push(format!("const {name}_coeffs{sfx}_t *k"));
    }
    for &a in spec.inputs {
        params.push(array_param(d, p, a, prec));
    }
    let mut empty = Vec::new();
    for (o, values) in spec.outputs.iter().zip(&f.program.outputs) {
        let len = c_length(name, o.shape);
        if o.shape == Shape::Scalar {
            params.push(format!("{ty} *{}", o.name));
        } else if values.values.is_empty() {
            // A pointer where the array would be empty (C has no zero-length arrays).
            params.push(format!("{ty} *{}", o.name));
            empty.push(o.name);
        } else {
            params.push(format!("{ty} {}[{len}]", o.name));
        }
    }
    let note = f
        .note
        .as_ref()
        .map_or(String::new(), |n| format!(" Computed as {n}."));
    writeln!(
        out,
        "\n/* {}.{note} */\nstatic inline void {name}_{}{sfx}({}) {{",
        spec.doc,
        spec.name,
        params.join(", ")
    )
    .unwrap();
    for o in empty {
        writeln!(out, "    (void){o};").unwrap();
    }
    let args: Vec<Arg> = spec
        .takes_coeffs
        .then_some(Arg::Coeff)
        .into_iter()
        .chain(spec.inputs.iter().copied())
        .collect();
    body(out, d, &f.program, prec, &args, trig);
    writeln!(out, "}}").unwrap();
}

/// `const double q[P_NQ]`, or a pointer when the array would be empty (C has no
/// zero-length arrays).
fn array_param(d: &Dynamics, p: &Programs, a: Arg, prec: Precision) -> String {
    let name = &d.model.name;
    let dim = a.dim().expect("array arguments have a dimension");
    if arg_len(d, p, a) == 0 {
        format!("const {} *{}", prec.ty(), arg_name(a))
    } else {
        format!("const {} {}[{name}_{}]", prec.ty(), arg_name(a), dim.name())
    }
}

/// The statements of a program: one `const` per live node, then the outputs.
fn body(
    out: &mut String,
    d: &Dynamics,
    prog: &Program,
    prec: Precision,
    inputs: &[Arg],
    trig: TrigMode,
) {
    let f64 = prec == Precision::F64;
    let name = &d.model.name;
    let syntax = Syntax {
        define: if f64 {
            "    const double t"
        } else {
            "    const float t"
        },
        param: "p->",
        coeff: "k->k",
        constant: &|x| literal(x, prec),
        sin: (if f64 { "sin(" } else { "sinf(" }, ")"),
        cos: (if f64 { "cos(" } else { "cosf(" }, ")"),
        sqrt: (if f64 { "sqrt(" } else { "sqrtf(" }, ")"),
        atan2: (if f64 { "atan2(" } else { "atan2f(" }, ", ", ")"),
        unused: &|out, a| writeln!(out, "    (void){a};").unwrap(),
        sincos: &|out, x, s, c, _| {
            writeln!(
                out,
                "    {} t{s}, t{c};\n    {name}_sincos{}({x}, &t{s}, &t{c});",
                prec.ty(),
                prec.suffix(),
            )
            .unwrap()
        },
    };
    let names = statements(out, d, prog, &syntax, inputs, trig);
    for o in &prog.outputs {
        let target = if o.name == "k" { "k->k" } else { o.name };
        for (j, v) in o.values.iter().enumerate() {
            out.push_str("    ");
            out.push_str(target);
            out.push('[');
            push_number(out, j);
            out.push_str("] = ");
            names[v.0 as usize].push_to(out);
            out.push_str(";\n");
        }
    }
}

/// The inline sine/cosine helper of [`crate::trig`] in C.
fn sincos(out: &mut String, name: &str, prec: Precision) {
    let (k, ty, sfx) = match prec {
        Precision::F64 => (&trig::F64, "double", ""),
        Precision::F32 => (&trig::F32, "float", "_f32"),
    };
    let (bits, int, sign) = match prec {
        Precision::F64 => ("uint64_t", "int64_t", 62),
        Precision::F32 => ("uint32_t", "int32_t", 30),
    };
    let lit = |x: f64| literal(x, prec);
    let [p1, p2, p3] = k.pio2.map(lit);
    writeln!(
        out,
        "\n/* sin(x) and cos(x) with no branch and no library call: k = round(x·2/π) by adding and\n \
         * subtracting {shift}, r = x − k·π/2 in three parts, polynomials on |r| ≤ π/4, then the\n \
         * quadrant k mod 4 picks and negates with bit masks. Valid for |x| < {valid}. */\n\
         static inline void {name}_sincos{sfx}({ty} x, {ty} *s, {ty} *c) {{\n    \
         const {ty} k = (x * {two_over_pi} + {shift}) - {shift};\n    \
         const {ty} r = ((x - k * {p1}) - k * {p2}) - k * {p3};\n    \
         const {ty} z = r * r;\n    \
         const {ty} sr = r + r * z * ({sin});\n    \
         const {ty} cr = ({one} - {half} * z) + z * z * ({cos});\n    \
         const {bits} q = ({bits})({int})k;\n    \
         const {bits} swap = ({bits})0 - (q & 1u);\n    \
         {bits} bs, bc, bsin, bcos;\n    \
         memcpy(&bs, &sr, sizeof bs);\n    \
         memcpy(&bc, &cr, sizeof bc);\n    \
         bsin = ((bs & ~swap) | (bc & swap)) ^ ((q & 2u) << {sign});\n    \
         bcos = ((bc & ~swap) | (bs & swap)) ^ (((q + 1u) & 2u) << {sign});\n    \
         memcpy(s, &bsin, sizeof bsin);\n    \
         memcpy(c, &bcos, sizeof bcos);\n}}",
        shift = lit(k.shift),
        valid = if prec == Precision::F64 { "1.6e6" } else { "1e4" },
        two_over_pi = lit(k.two_over_pi),
        sin = trig::horner(k.sin, "z", &lit),
        cos = trig::horner(k.cos, "z", &lit),
        one = lit(1.0),
        half = lit(0.5),
    )
    .unwrap();
}

/// An output's length as the contract writes it: `P_NQ`, `P_NQ * P_NA`,
/// `4 * P_NQ * P_NQ` (the state has `2 NQ` entries).
fn c_length(name: &str, shape: Shape) -> String {
    let dims: Vec<Dim> = match shape {
        Shape::Vector(n) => vec![n],
        Shape::Matrix(r, c) => vec![r, c],
        Shape::Scalar => vec![],
    };
    let mut factor = 1;
    let mut names = Vec::new();
    for dim in dims {
        match dim {
            Dim::Nx => {
                factor *= 2;
                names.push(format!("{name}_NQ"));
            }
            Dim::Np2 => {
                factor *= 2;
                names.push(format!("{name}_NP"));
            }
            Dim::Nl2 => {
                factor *= 2;
                names.push(format!("{name}_NL"));
            }
            Dim::Two => factor *= 2,
            Dim::Nv => names.push(format!("({name}_NQ + {name}_NR)")),
            _ => names.push(format!("{name}_{}", dim.name())),
        }
    }
    if names.is_empty() {
        return factor.to_string();
    }
    let product = names.join(" * ");
    if factor == 1 {
        product
    } else {
        format!("{factor} * {product}")
    }
}
