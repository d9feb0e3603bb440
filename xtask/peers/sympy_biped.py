"""The wheeled biped's inverse dynamics with sympy, emitted as C.

Usage: python sympy_biped.py OUT_DIR

Writes OUT_DIR/sympy_biped.c and OUT_DIR/sympy_biped.h with

    void sympy_inverse_dynamics(const double p[11], const double q[3], const double qd[3],
                                const double qdd[3], const double r[1], const double rd[1],
                                const double a[3], double tau[3]);

and the same with float and the suffix _f32. p = (m1 m2 m3 I1 I2 I3 l1 l2 l3 x1c x2c).
Conventions as in model/wheeled_biped.toml: angles from the upward vertical, counter-
clockwise positive, phi_k = th0 + th1 + ... + thk, link k's centre of mass at
sum_{i<k} l_i (-sin phi_i, cos phi_i) + d_k (-sin phi_k, cos phi_k), d = (x1c, x2c, l3),
V = sum m_k (a1 x_k + a2 y_k), a = (a1, a2, th0_ddot).

Prints `result KEY VALUE` lines that xtask/src/bench/peers.rs reads.
"""

import sys
import time

T_START = time.perf_counter()
import sympy as sp  # noqa: E402
from sympy.codegen.ast import float32, real  # noqa: E402
from sympy.printing.c import C99CodePrinter  # noqa: E402

T_IMPORTED = time.perf_counter()

NQ = 3


class Printer(C99CodePrinter):
    """sympy's C99 printer, but small positive integer powers become products.

    Without -ffast-math gcc keeps pow(x, 3) as a libm call (only pow(x, 2) is
    turned into x*x), so this is what a careful sympy user would do.
    """

    def _print_Pow(self, expr):
        b, e = expr.as_base_exp()
        if e.is_Integer and 2 <= int(e) <= 4:
            base = self.parenthesize(b, 100)  # atom or parenthesized
            return "(" + "*".join([base] * int(e)) + ")"
        return super()._print_Pow(expr)


def derive():
    """tau = d/dt dL/dqd - dL/dq, with d/dt by the chain rule over (q, r)."""
    params = sp.symbols("m1 m2 m3 I1 I2 I3 l1 l2 l3 x1c x2c")
    m1, m2, m3, I1, I2, I3, l1, l2, l3, x1c, x2c = params
    q = sp.symbols("th1 th2 th3")
    qd = sp.symbols("th1_dot th2_dot th3_dot")
    qdd = sp.symbols("th1_ddot th2_ddot th3_ddot")
    th0, th0_dot = sp.symbols("th0 th0_dot")
    a = sp.symbols("a1 a2 th0_ddot")
    m, inertia, length, d = (m1, m2, m3), (I1, I2, I3), (l1, l2, l3), (x1c, x2c, l3)

    coords = list(q) + [th0]
    vels = list(qd) + [th0_dot]
    accs = list(qdd) + [a[2]]

    def ddt(e):
        return sum(sp.diff(e, c) * v for c, v in zip(coords, vels)) + sum(
            sp.diff(e, v) * w for v, w in zip(vels, accs)
        )

    phi = [th0 + sum(q[: k + 1]) for k in range(NQ)]
    T = 0
    V = 0
    for k in range(NQ):
        x = sum(-length[i] * sp.sin(phi[i]) for i in range(k)) - d[k] * sp.sin(phi[k])
        y = sum(length[i] * sp.cos(phi[i]) for i in range(k)) + d[k] * sp.cos(phi[k])
        xd, yd, w = ddt(x), ddt(y), ddt(phi[k])
        T += sp.Rational(1, 2) * m[k] * (xd**2 + yd**2) + sp.Rational(1, 2) * inertia[k] * w**2
        V += m[k] * (a[0] * x + a[1] * y)
    L = T - V
    tau = [ddt(sp.diff(L, qd[i])) - sp.diff(L, q[i]) for i in range(NQ)]

    # Symbols named after the C arrays, substituted after the derivation.
    arrays = {}
    for i, s in enumerate(params):
        arrays[s] = sp.Symbol(f"p[{i}]")
    for name, syms in (("q", q), ("qd", qd), ("qdd", qdd), ("a", a)):
        for i, s in enumerate(syms):
            arrays[s] = sp.Symbol(f"{name}[{i}]")
    arrays[th0] = sp.Symbol("r[0]")
    arrays[th0_dot] = sp.Symbol("rd[0]")
    return tau, arrays


def emit(name, ctype, printer, replacements, reduced):
    sig = (
        f"void {name}(const {ctype} p[11], const {ctype} q[3], const {ctype} qd[3], "
        f"const {ctype} qdd[3], const {ctype} r[1], const {ctype} rd[1], const {ctype} a[3], "
        f"{ctype} tau[3])"
    )
    lines = [sig + " {"]
    for sym, e in replacements:
        lines.append(f"    const {ctype} {sym} = {printer.doprint(e)};")
    for i, e in enumerate(reduced):
        lines.append(f"    tau[{i}] = {printer.doprint(e)};")
    lines.append("}")
    return sig, "\n".join(lines) + "\n"


def count_ops(replacements, reduced):
    """Operations as the printed C performs them: x**n (n = 2 … 4) as n-1 products, a
    negative term of a sum as a subtraction (an add), a negation only where it stands
    alone or every term of a sum is negative."""
    counts = {"add": 0, "mul": 0, "neg": 0, "div": 0, "sin": 0, "cos": 0, "other": 0}

    def visit(node, in_add):
        if node.is_Add:
            counts["add"] += len(node.args) - 1
            if all(t.could_extract_minus_sign() for t in node.args):
                counts["neg"] += 1
            for t in node.args:
                visit(t, True)
            return
        if node.is_Mul:
            coeff, rest = node.as_coeff_Mul()
            factors = sp.Mul.make_args(rest)
            if coeff == -1:
                counts["mul"] += len(factors) - 1
                counts["neg"] += 0 if in_add else 1
            else:
                counts["mul"] += len(node.args) - 1
            for t in factors:
                visit(t, False)
            return
        if node.is_Pow:
            b, ex = node.as_base_exp()
            if ex.is_Integer and 2 <= int(ex) <= 4:
                counts["mul"] += int(ex) - 1
            elif ex == -1:
                counts["div"] += 1
            else:
                counts["other"] += 1
            visit(b, False)
            return
        if isinstance(node, sp.sin):
            counts["sin"] += 1
        elif isinstance(node, sp.cos):
            counts["cos"] += 1
        elif isinstance(node, sp.Function):
            counts["other"] += 1
        for t in node.args:
            visit(t, False)

    for e in [e for _, e in replacements] + list(reduced):
        visit(e, False)
    return counts


def main():
    out_dir = sys.argv[1]
    t0 = time.perf_counter()
    tau, arrays = derive()
    t1 = time.perf_counter()
    # The simplification: expand into a sum of products. (sp.trigsimp or sp.simplify on
    # top cut the operation count by about a third but take minutes for this model.)
    tau = [sp.expand(e) for e in tau]
    t2 = time.perf_counter()
    replacements, reduced = sp.cse(tau, symbols=sp.numbered_symbols("x"))
    replacements = [(s, e.xreplace(arrays)) for s, e in replacements]
    reduced = [e.xreplace(arrays) for e in reduced]
    t3 = time.perf_counter()
    sig64, body64 = emit("sympy_inverse_dynamics", "double", Printer(), replacements, reduced)
    printer32 = Printer({"type_aliases": {real: float32}})
    sig32, body32 = emit("sympy_inverse_dynamics_f32", "float", printer32, replacements, reduced)
    t4 = time.perf_counter()

    banner = f"/* Generated by xtask/peers/sympy_biped.py with sympy {sp.__version__}. */\n"
    with open(f"{out_dir}/sympy_biped.c", "w") as f:
        f.write(banner + '#include <math.h>\n#include "sympy_biped.h"\n\n' + body64 + "\n" + body32)
    with open(f"{out_dir}/sympy_biped.h", "w") as f:
        f.write(banner + f"#pragma once\n{sig64};\n{sig32};\n")

    c = count_ops(replacements, reduced)
    ops = ", ".join(f"{v} {k}" for k, v in c.items() if v or k in ("add", "mul", "neg", "sin", "cos"))
    print(f"result version {sp.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result derive_ms {(t1 - t0) * 1e3:.1f}")
    print(f"result simplify_ms {(t2 - t1) * 1e3:.1f}")
    print(f"result cse_ms {(t3 - t2) * 1e3:.1f}")
    print(f"result ccode_ms {(t4 - t3) * 1e3:.1f}")
    print(f"result total_ms {(t4 - t0) * 1e3:.1f}")
    print(f"result temporaries {len(replacements)}")
    print(f"result ops {ops}")


if __name__ == "__main__":
    main()
