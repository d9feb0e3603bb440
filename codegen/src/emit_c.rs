//! The C header: header-only C99, `static inline` functions of the contract in
//! DESIGN.md, in `double` and (with `_f32` names) in `float`.

use crate::emit::{Function, arg_len, arg_name, description, functions, uses};
use crate::generate::Provenance;
use crate::lagrange::Dynamics;
use crate::program::{Arg, Node, Program, Programs};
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
pub fn render(d: &Dynamics, p: &Programs, provenance: &Provenance, f32_only: bool) -> String {
    let m = &d.model;
    let name = &m.name;
    let guard = format!("{}_H", name.to_uppercase());
    let mut out = String::new();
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
        " *\n * Usage (link with -lm):\n *   {name}_params{s}_t p = {name}_default_params{s}();\n *   {name}_coeffs{s}_t k;\n *   {name}_coeffs{s}(&p, &k);                 once per parameter set\n *   {name}_inverse_dynamics{s}(&k, q, qd, qdd, r, rd, a, tau);\n{}\n */",
        if f32_only {
            " * This header holds only the single-precision (_f32) set.".to_string()
        } else {
            format!(" * The _f32 set ({name}_params_f32_t, {name}_coeffs_f32, …) does the same in float.")
        },
        s = if f32_only { "_f32" } else { "" },
    )
    .unwrap();
    writeln!(out, "#ifndef {guard}\n#define {guard}\n\n#include <math.h>\n\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n").unwrap();
    writeln!(out, "#define {name}_NQ {}", m.generalized.len()).unwrap();
    writeln!(out, "#define {name}_NR {}", m.prescribed.len()).unwrap();
    writeln!(out, "#define {name}_NA {}", m.inputs.len()).unwrap();
    writeln!(out, "#define {name}_NK {}", p.coefficients.len()).unwrap();
    let precisions: &[Precision] = if f32_only {
        &[Precision::F32]
    } else {
        &[Precision::F64, Precision::F32]
    };
    for &prec in precisions {
        render_set(&mut out, d, p, prec);
    }
    writeln!(
        out,
        "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */"
    )
    .unwrap();
    out
}

fn render_set(out: &mut String, d: &Dynamics, p: &Programs, prec: Precision) {
    let m = &d.model;
    let name = &m.name;
    let (ty, sfx) = (prec.ty(), prec.suffix());
    writeln!(out, "\n/* ---- {ty} ---- */\n").unwrap();
    writeln!(out, "typedef struct {{").unwrap();
    for par in &m.parameters {
        writeln!(
            out,
            "    {ty} {}; /* {} [{}] */",
            par.name, par.description, par.unit
        )
        .unwrap();
    }
    writeln!(out, "}} {name}_params{sfx}_t;\n").unwrap();
    writeln!(out, "typedef struct {{\n    {ty} k[{name}_NK]; /* lumped coefficients, from {name}_coeffs{sfx} */\n}} {name}_coeffs{sfx}_t;\n").unwrap();

    writeln!(out, "/* The model file's parameter values. */\nstatic inline {name}_params{sfx}_t {name}_default_params{sfx}(void) {{\n    {name}_params{sfx}_t p;").unwrap();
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
    body(out, d, &p.coeffs, prec, &[]);
    writeln!(out, "}}").unwrap();

    for f in functions(p) {
        function(out, d, &f, prec);
    }
}

fn function(out: &mut String, d: &Dynamics, f: &Function, prec: Precision) {
    let name = &d.model.name;
    let (ty, sfx) = (prec.ty(), prec.suffix());
    let mut params = vec![format!("const {name}_coeffs{sfx}_t *k")];
    for &a in f.inputs {
        params.push(array_param(d, a, prec));
    }
    for o in &f.program.outputs {
        let len = match o.name {
            "M" => format!("{name}_NQ * {name}_NQ"),
            "G" => format!("{name}_NQ * {name}_NA"),
            _ => format!("{name}_NQ"),
        };
        params.push(format!("{ty} {}[{len}]", o.name));
    }
    writeln!(
        out,
        "\n/* {}. */\nstatic inline void {name}_{}{sfx}({}) {{",
        f.doc,
        f.name,
        params.join(", ")
    )
    .unwrap();
    let unused: Vec<Arg> = f
        .inputs
        .iter()
        .copied()
        .filter(|&a| !uses(f.program, a))
        .collect();
    body(out, d, f.program, prec, &unused);
    writeln!(out, "}}").unwrap();
}

/// `const double q[P_NQ]`, or a pointer when the array would be empty (C has no
/// zero-length arrays).
fn array_param(d: &Dynamics, a: Arg, prec: Precision) -> String {
    let name = &d.model.name;
    let len = match a {
        Arg::Q | Arg::Qd | Arg::Qdd => format!("{name}_NQ"),
        Arg::R | Arg::Rd => format!("{name}_NR"),
        _ => format!("{name}_NA"),
    };
    if arg_len(d, a) == 0 {
        format!("const {} *{}", prec.ty(), arg_name(a))
    } else {
        format!("const {} {}[{len}]", prec.ty(), arg_name(a))
    }
}

/// The statements of a program: one `const` per live node, then the outputs.
fn body(out: &mut String, d: &Dynamics, prog: &Program, prec: Precision, unused: &[Arg]) {
    for &a in unused {
        writeln!(out, "    (void){};", arg_name(a)).unwrap();
    }
    let live = prog.live();
    let mut names: Vec<String> = vec![String::new(); prog.nodes().len()];
    let mut next = 0;
    let (sin, cos) = if prec == Precision::F64 {
        ("sin", "cos")
    } else {
        ("sinf", "cosf")
    };
    for (i, node) in prog.nodes().iter().enumerate() {
        let n = |id: crate::program::Id| names[id.0 as usize].clone();
        let expr = match *node {
            Node::Input(Arg::Param, j) => {
                names[i] = format!("p->{}", d.model.parameters[j as usize].name);
                continue;
            }
            Node::Input(Arg::Coeff, j) => {
                names[i] = format!("k->k[{j}]");
                continue;
            }
            Node::Input(a, j) => {
                names[i] = format!("{}[{j}]", arg_name(a));
                continue;
            }
            Node::Const(num, den) => {
                names[i] = literal(num as f64 / den as f64, prec);
                continue;
            }
            _ if !live[i] => continue,
            Node::Add(a, b) => format!("{} + {}", n(a), n(b)),
            Node::Sub(a, b) => format!("{} - {}", n(a), n(b)),
            Node::Mul(a, b) => format!("{} * {}", n(a), n(b)),
            Node::Neg(a) => format!("-{}", n(a)),
            Node::Sin(a) => format!("{sin}({})", n(a)),
            Node::Cos(a) => format!("{cos}({})", n(a)),
        };
        names[i] = format!("t{next}");
        next += 1;
        writeln!(out, "    const {} {} = {expr};", prec.ty(), names[i]).unwrap();
    }
    for o in &prog.outputs {
        let target = if o.name == "k" {
            "k->k".to_string()
        } else {
            o.name.to_string()
        };
        for (j, v) in o.values.iter().enumerate() {
            writeln!(out, "    {target}[{j}] = {};", names[v.0 as usize]).unwrap();
        }
    }
}
