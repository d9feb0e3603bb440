//! The branch-free inline sine/cosine that `trig = "inline"` emits instead of
//! calls to the C library: round `x·2/π` to the nearest integer `k` by adding and
//! subtracting 1.5·2^52 (2^23 in `float`), reduce `r = x − k·π/2` with π/2 split
//! in three parts (each product with `k` exact for |k| < 2^20), evaluate minimax
//! polynomials for sin and cos on |r| ≤ π/4, then pick and negate by the low two
//! bits of `k` with integer masks on the bit patterns — no branch, no table, no
//! library. Valid for |x| < 2^20·π/2 ≈ 1.6e6 (`f64`) and ≈ 1e4 (`f32`); the errors
//! measured by `tests/inline_trig.rs` against the C library are documented in the
//! README ("Inline sine and cosine").

/// The constants of one precision.
pub struct Kernel {
    /// 1.5·2^(mantissa bits): adding and subtracting it rounds to an integer.
    pub shift: f64,
    /// 2/π.
    pub two_over_pi: f64,
    /// π/2 = p1 + p2 + p3, with p1 and p2 short enough that `k·p` is exact.
    pub pio2: [f64; 3],
    /// `sin r ≈ r + r·z·(s[0] + z·(s[1] + …))`, `z = r²`.
    pub sin: &'static [f64],
    /// `cos r ≈ 1 − z/2 + z²·(c[0] + z·(c[1] + …))`.
    pub cos: &'static [f64],
}

/// `f64`: fdlibm's `__kernel_sin`/`__kernel_cos` coefficients and π/2 split,
/// digit for digit.
#[allow(clippy::excessive_precision)]
pub const F64: Kernel = Kernel {
    shift: 6755399441055744.0,
    two_over_pi: std::f64::consts::FRAC_2_PI,
    pio2: [
        1.57079632673412561417e+00,
        6.07710050630396597660e-11,
        2.02226624879595063154e-21,
    ],
    sin: &[
        -1.66666666666666324348e-01,
        8.33333333332248946124e-03,
        -1.98412698298579493134e-04,
        2.75573137070700676789e-06,
        -2.50507602534068634195e-08,
        1.58969099521155010221e-10,
    ],
    cos: &[
        4.16666666666666019037e-02,
        -1.38888888888741095749e-03,
        2.48015872894767294178e-05,
        -2.75573143513906633035e-07,
        2.08757232129817482790e-09,
        -1.13596475577881948265e-11,
    ],
};

/// `f32`: Cephes' `sinf`/`cosf` coefficients and π/2 split.
#[allow(clippy::excessive_precision)]
pub const F32: Kernel = Kernel {
    shift: 12582912.0,
    two_over_pi: std::f64::consts::FRAC_2_PI,
    pio2: [1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8],
    sin: &[-1.6666654611e-1, 8.3321608736e-3, -1.9515295891e-4],
    cos: &[
        4.166664568298827e-2,
        -1.388731625493765e-3,
        2.443315711809948e-5,
    ],
};

/// Horner's rule in `z` for a polynomial given from the lowest coefficient, as
/// an expression over `lit(c)` literals: `c0 + z·(c1 + z·(…))`.
pub fn horner(coefficients: &[f64], z: &str, lit: &dyn Fn(f64) -> String) -> String {
    let mut expr = lit(*coefficients.last().expect("a polynomial has coefficients"));
    for &c in coefficients.iter().rev().skip(1) {
        expr = format!("{} + {z} * ({expr})", lit(c));
    }
    expr
}
