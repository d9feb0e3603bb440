//! The classes of names a model file could use, with examples of each and whether
//! lagrangen refuses them (docs/model-format.md, "Names"), and the small models the tests build
//! from them: one pendulum per name and role (a parameter, or a coordinate), and
//! per accepted class one model using every name of the class, which
//! `tests/fixtures/names/` keeps as files (`tests/modules_compile.rs` compiles their Rust).

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

/// A class of names: what it is, examples, and `Some(phrase of the diagnostic)` when refused.
pub struct Class {
    pub what: &'static str,
    pub file: &'static str,
    pub names: &'static [&'static str],
    pub refused: Option<&'static str>,
}

/// The model's name in every generated model (so `pend_NQ` is the header's own macro).
pub const MODEL: &str = "pend";

pub const CLASSES: &[Class] = &[
    Class {
        what: "C keywords (C99 to C23)",
        file: "",
        names: &[
            "for",
            "int",
            "double",
            "restrict",
            "inline",
            "register",
            "auto",
            "bool",
            "true",
            "false",
            "nullptr",
            "typeof",
            "constexpr",
            "static_assert",
            "alignas",
        ],
        refused: Some("is a keyword of C"),
    },
    Class {
        what: "C++ keywords",
        file: "",
        names: &[
            "class",
            "new",
            "delete",
            "this",
            "template",
            "namespace",
            "operator",
            "public",
            "virtual",
            "and",
            "or",
            "not",
            "xor",
            "char8_t",
            "co_await",
            "requires",
        ],
        refused: Some("is a keyword of C++"),
    },
    Class {
        what: "Rust keywords (strict and reserved, edition 2024)",
        file: "",
        names: &[
            "fn", "let", "mut", "impl", "mod", "crate", "self", "Self", "super", "type", "match",
            "gen", "yield", "async", "box", "priv", "become", "unsized",
        ],
        refused: Some("is a keyword of Rust"),
    },
    Class {
        what: "macros and types of <math.h>",
        file: "",
        names: &[
            "NAN",
            "INFINITY",
            "HUGE_VAL",
            "HUGE_VALF",
            "FP_NAN",
            "FP_ZERO",
            "MATH_ERRNO",
            "math_errhandling",
            "float_t",
            "double_t",
            "M_PI",
            "M_E",
            "M_SQRT2",
            "M_PIl",
        ],
        refused: Some("is defined by <math.h>"),
    },
    Class {
        what: "macros and types of <stdint.h>",
        file: "",
        names: &[
            "int8_t",
            "uint64_t",
            "int_least16_t",
            "uint_fast32_t",
            "intptr_t",
            "uintmax_t",
            "INT8_MAX",
            "UINT64_MAX",
            "INT_LEAST8_MIN",
            "SIZE_MAX",
            "PTRDIFF_MIN",
            "INTMAX_C",
            "UINT32_C",
            "INT16_WIDTH",
        ],
        refused: Some("is defined by <stdint.h>"),
    },
    Class {
        what: "macros and types of <string.h>",
        file: "",
        names: &["NULL", "size_t"],
        refused: Some("is defined by <string.h>"),
    },
    Class {
        what: "macros GCC and Clang predefine",
        file: "",
        names: &["linux", "unix", "i386"],
        refused: Some("predefine"),
    },
    Class {
        what: "names starting with `_` (with a capital or `_` they are reserved to the implementation), and `_`",
        file: "",
        names: &["_", "_x", "_X", "__x"],
        refused: Some("starting with a letter"),
    },
    Class {
        what: "names containing `__` (reserved to the implementation in C++)",
        file: "",
        names: &["x__", "a__b"],
        refused: Some("contains `__`"),
    },
    Class {
        what: "names of the header's own macros, types and functions",
        file: "",
        names: &[
            "pend_NQ",
            "pend_NK",
            "pend_H",
            "PEND_H",
            "pend_params_t",
            "pend_coeffs",
            "pend_inverse_dynamics_f32",
            "pend_sincos",
            "Pend_x",
        ],
        refused: Some("starts with the model's name"),
    },
    Class {
        what: "functions of the expression grammar",
        file: "",
        names: &["sin", "cos"],
        refused: Some("is a function of the expression grammar"),
    },
    Class {
        what: "names of derivatives",
        file: "",
        names: &["x_dot", "x_ddot"],
        refused: Some("name the derivatives of coordinates"),
    },
    Class {
        what: "the emitted code's argument and temporary names, and the documents' letters",
        file: "code_names",
        names: &[
            "k", "p", "q", "qd", "qdd", "r", "rd", "a", "tau", "t0", "t1", "x", "s", "c", "z",
            "sr", "cr", "swap", "bs", "M", "C", "G", "H", "T", "V", "w", "f32", "f64",
        ],
        refused: None,
    },
    Class {
        what: "the Rust module's items and crates",
        file: "module_items",
        names: &[
            "NQ",
            "NR",
            "NA",
            "NK",
            "PARAMS",
            "Params",
            "Coeffs",
            "coeffs",
            "mass_matrix",
            "coriolis",
            "gravity",
            "dynamics",
            "inverse_dynamics",
            "InlineTrig",
            "from_f64",
            "nalgebra",
            "core",
            "std",
            "convert",
            "pend",
        ],
        refused: None,
    },
    Class {
        what: "functions and variables the header's includes declare",
        file: "library_functions",
        names: &[
            "y0", "y1", "j0", "jn", "gamma", "signgam", "fabs", "sqrt", "sinf", "cosf", "isnan",
            "isinf", "memcpy", "memset", "strlen", "printf", "errno", "exit",
        ],
        refused: None,
    },
    Class {
        what: "look-alikes of refused names",
        file: "lookalikes",
        names: &[
            "NaN", "Null", "M_c", "Linux", "integer", "classy", "Int8_max", "For", "Type",
            "pendulum", "x_dot2", "sin2", "cosh",
        ],
        refused: None,
    },
];

/// A pendulum with `name` as a parameter (its inertia) or as its coordinate.
pub fn pendulum_with(name: &str, as_parameter: bool) -> String {
    let (coordinate, inertia, extra) = if as_parameter {
        (
            "phi",
            name.to_string(),
            format!(
                "{name} = {{ value = 0.02, unit = \"kg m^2\", description = \"the name under test\" }}\n"
            ),
        )
    } else {
        (name, "Ib".to_string(), String::new())
    };
    format!(
        r#"name = "{MODEL}"

[coordinates]
generalized = ["{coordinate}"]

[parameters]
mb = {{ value = 1.0, unit = "kg", description = "mass" }}
Ib = {{ value = 0.01, unit = "kg m^2", description = "inertia" }}
lb = {{ value = 0.5, unit = "m", description = "length" }}
{extra}
[field]
components = ["g1", "g2"]

[dynamics]
inputs = ["g1", "g2"]

[[body]]
name = "bob"
mass = "mb"
inertia = "{inertia}"
angle = "{coordinate}"
position = ["-lb*sin({coordinate})", "lb*cos({coordinate})"]
"#
    )
}

/// The model files of `tests/fixtures/names/`: for each accepted class, every name as
/// a parameter and, in another model, as a coordinate; and the models whose functions
/// have constant outputs or empty arguments.
pub fn fixtures() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for class in CLASSES.iter().filter(|c| c.refused.is_none()) {
        // Every name a parameter: a chain of point masses with these lengths.
        let mut params = String::new();
        let mut links = String::new();
        for (i, n) in class.names.iter().enumerate() {
            params.push_str(&format!(
                "{n} = {{ value = {:?}, unit = \"m\", description = \"`{n}`\" }}\n",
                0.1 + 0.01 * i as f64
            ));
        }
        let lengths = class.names.join(" + ");
        links.push_str(&format!(
            "\n[[body]]\nname = \"bob\"\nmass = \"mb\"\ninertia = \"Ib\"\nangle = \"phi\"\nposition = [\"-({lengths})*sin(phi)\", \"({lengths})*cos(phi)\"]\n"
        ));
        out.push((
            format!("{}_parameters.toml", class.file),
            format!(
                "# Every name of this class as a parameter: {}.\nname = \"{MODEL}\"\n\n[coordinates]\ngeneralized = [\"phi\"]\n\n[parameters]\nmb = {{ value = 1.0, unit = \"kg\", description = \"mass\" }}\nIb = {{ value = 0.01, unit = \"kg m^2\", description = \"inertia\" }}\n{params}\n[field]\ncomponents = [\"g1\", \"g2\"]\n\n[dynamics]\ninputs = [\"g1\", \"g2\"]\n{links}",
                class.what
            ),
        ));
        // Every name a coordinate: a pendulum each (every coordinate moves a mass).
        let coordinates: Vec<String> = class.names.iter().map(|n| format!("\"{n}\"")).collect();
        let mut bodies = String::new();
        for n in class.names {
            bodies.push_str(&format!(
                "\n[[body]]\nname = \"{n}\"\nmass = \"mb\"\ninertia = \"Ib\"\nangle = \"{n}\"\nposition = [\"-lb*sin({n})\", \"lb*cos({n})\"]\n"
            ));
        }
        out.push((
            format!("{}_coordinates.toml", class.file),
            format!(
                "# Every name of this class as a coordinate: {}.\nname = \"{MODEL}\"\n\n[coordinates]\ngeneralized = [{}]\n\n[parameters]\nmb = {{ value = 1.0, unit = \"kg\", description = \"mass\" }}\nIb = {{ value = 0.01, unit = \"kg m^2\", description = \"inertia\" }}\nlb = {{ value = 0.5, unit = \"m\", description = \"length\" }}\n\n[field]\ncomponents = [\"g1\", \"g2\"]\n\n[dynamics]\ninputs = [\"g1\", \"g2\"]\n{bodies}",
                class.what,
                coordinates.join(", ")
            ),
        ));
    }
    out.push((
        "single_pendulum.toml".into(),
        "# A single pendulum: its coriolis is C = 0, a constant that reads no coefficient.\n"
            .to_string()
            + &pendulum_with("Ip", true),
    ));
    out.push((
        "no_inputs.toml".into(),
        r#"# No field and no inputs: G has no columns.
name = "free_body"

[coordinates]
generalized = ["x", "th"]

[parameters]
m = { value = 1.0, unit = "kg", description = "mass" }
I = { value = 0.1, unit = "kg m^2", description = "inertia" }
d = { value = 0.2, unit = "m", description = "offset of the centre of mass" }

[dynamics]
inputs = []

[[body]]
name = "slider"
mass = "m"
inertia = "I"
angle = "th"
position = ["x + d*cos(th)", "d*sin(th)"]
"#
        .into(),
    ));
    out.push((
        "no_parameters.toml".into(),
        r#"# Every quantity a number: no parameters at all.
name = "numbers"

[coordinates]
generalized = ["th"]

[parameters]

[field]
components = ["g1", "g2"]

[dynamics]
inputs = ["g1", "g2"]

[[body]]
name = "bob"
mass = "2"
inertia = "0.5"
angle = "th"
position = ["-0.3*sin(th)", "0.3*cos(th)"]
"#
        .into(),
    ));
    out
}
