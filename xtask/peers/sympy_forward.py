"""The wheeled biped's forward dynamics and exact linearisation with sympy, as C.

Usage: python sympy_forward.py OUT_DIR [LINEARIZE_LIMIT_S]

Takes tau from sympy_biped.derive() (the same Lagrangian and conventions), expands it
as sympy_biped.py does, and reads off M (the coefficients of qdd, as d tau / d qdd) and
h = tau at qdd = 0; then qdd = M.LUsolve(u - h) (the biped has no actuators, so B = I
and u = tau), not simplified. For x = (q, qd), xdot = f(x, u) = (qd, qdd):
A = f.jacobian(x), Bx = f.jacobian(u). Each is put through sp.cse and printed as C:

    void sympy_forward_dynamics(const double p[11], const double q[3], const double qd[3],
                                const double u[3], const double r[1], const double rd[1],
                                const double a[3], double qdd[3]);
    void sympy_linearize(... the same inputs ..., double qdd[3], double A[36], double Bx[18]);

into OUT_DIR/sympy_forward.{c,h}, A and Bx row-major. The linearisation is given
LINEARIZE_LIMIT_S seconds (default 120) of wall time, jacobian, cse and printing
together; when it runs out, sympy_linearize is left out of the files, the header says
so (SYMPY_LINEARIZE is not defined) and `result lin_status timeout` is printed.

Prints `result KEY VALUE` lines that xtask/src/bench/forward/ reads.
"""

import signal
import sys
import time

T_START = time.perf_counter()
import sympy as sp  # noqa: E402

import sympy_biped  # noqa: E402
from sympy_biped import count_ops, derive  # noqa: E402

T_IMPORTED = time.perf_counter()

NQ = 3
INPUTS = (
    "const double p[11], const double q[3], const double qd[3], const double u[3], "
    "const double r[1], const double rd[1], const double a[3]"
)


class OutOfTime(Exception):
    pass


def on_alarm(signum, frame):
    raise OutOfTime()


class Printer(sympy_biped.Printer):
    """sympy_biped's printer, and x**-n (n = 1 … 4) as a division by the product."""

    def _print_Pow(self, expr):
        b, e = expr.as_base_exp()
        if e.is_Integer and -4 <= int(e) <= -1:
            base = self.parenthesize(b, 100)
            return "(1.0/(" + "*".join([base] * -int(e)) + "))"
        return super()._print_Pow(expr)


def emit(sig, replacements, outputs):
    """C of a function: the cse temporaries, then each (array, index, expression)."""
    printer = Printer()
    lines = [sig + " {"]
    for sym, e in replacements:
        lines.append(f"    const double {sym} = {printer.doprint(e)};")
    for name, i, e in outputs:
        lines.append(f"    {name}[{i}] = {printer.doprint(e)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def reduce(exprs, arrays, prefix):
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix))
    replacements = [(s, e.xreplace(arrays)) for s, e in replacements]
    reduced = [e.xreplace(arrays) for e in reduced]
    return replacements, reduced


def ops_text(replacements, reduced):
    c = count_ops(replacements, reduced)
    # count_ops counts x**-1 as a division and other powers as "other"; the printer
    # above writes x**-n (n = 2 … 4) as one division and n - 1 products.
    for e in [e for _, e in replacements] + list(reduced):
        for node in sp.preorder_traversal(e):
            if node.is_Pow and node.exp.is_Integer and -4 <= int(node.exp) <= -2:
                c["other"] -= 1
                c["div"] += 1
                c["mul"] += -int(node.exp) - 1
    return ", ".join(f"{v} {k}" for k, v in c.items() if v or k in ("add", "mul", "neg", "sin", "cos"))


def main():
    out_dir = sys.argv[1]
    limit_s = int(sys.argv[2]) if len(sys.argv) > 2 else 120
    t0 = time.perf_counter()
    tau, arrays = derive()
    t1 = time.perf_counter()
    tau = sp.Matrix([sp.expand(e) for e in tau])
    t2 = time.perf_counter()
    q = sp.symbols("th1 th2 th3")
    qd = sp.symbols("th1_dot th2_dot th3_dot")
    qdd_sym = sp.symbols("th1_ddot th2_ddot th3_ddot")
    u = sp.symbols("u1 u2 u3")
    for i, s in enumerate(u):
        arrays[s] = sp.Symbol(f"u[{i}]")
    mass = tau.jacobian(qdd_sym)  # tau is linear in qdd: its coefficients
    h = tau.xreplace({s: 0 for s in qdd_sym})
    qdd = mass.LUsolve(sp.Matrix(u) - h)
    t3 = time.perf_counter()
    fd_repl, fd_red = reduce(list(qdd), arrays, "x")
    t4 = time.perf_counter()
    fd_sig = f"void sympy_forward_dynamics({INPUTS}, double qdd[3])"
    fd_c = emit(fd_sig, fd_repl, [("qdd", i, e) for i, e in enumerate(fd_red)])
    t5 = time.perf_counter()

    print(f"result version {sp.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result derive_ms {(t1 - t0) * 1e3:.1f}")
    print(f"result simplify_ms {(t2 - t1) * 1e3:.1f}")
    print(f"result solve_ms {(t3 - t2) * 1e3:.1f}")
    print(f"result fd_cse_ms {(t4 - t3) * 1e3:.1f}")
    print(f"result fd_ccode_ms {(t5 - t4) * 1e3:.1f}")
    print(f"result fd_total_ms {(t5 - t0) * 1e3:.1f}")
    print(f"result fd_temporaries {len(fd_repl)}")
    print(f"result fd_ops {ops_text(fd_repl, fd_red)}")
    sys.stdout.flush()

    # The linearisation, from the same (uncse'd) qdd, under a wall-clock limit.
    lin_c = None
    signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(limit_s)
    try:
        f = sp.Matrix(list(qd) + list(qdd))
        jac_a = f.jacobian(list(q) + list(qd))
        jac_b = f.jacobian(u)
        t6 = time.perf_counter()
        exprs = list(qdd) + list(jac_a) + list(jac_b)  # Matrix iterates row-major
        lin_repl, lin_red = reduce(exprs, arrays, "y")
        t7 = time.perf_counter()
        outputs = [("qdd", i, e) for i, e in enumerate(lin_red[:NQ])]
        outputs += [("A", i, e) for i, e in enumerate(lin_red[NQ : NQ + 36])]
        outputs += [("Bx", i, e) for i, e in enumerate(lin_red[NQ + 36 :])]
        lin_sig = f"void sympy_linearize({INPUTS}, double qdd[3], double A[36], double Bx[18])"
        lin_c = emit(lin_sig, lin_repl, outputs)
        t8 = time.perf_counter()
        signal.alarm(0)
    except OutOfTime:
        print("result lin_status timeout")
    print(f"result lin_limit_s {limit_s}")
    t9 = time.perf_counter()

    banner = f"/* Generated by xtask/peers/sympy_forward.py with sympy {sp.__version__}. */\n"
    header = banner + f"#pragma once\n{fd_sig};\n"
    source = banner + '#include <math.h>\n#include "sympy_forward.h"\n\n' + fd_c
    if lin_c is None:
        header += f"/* sympy_linearize: not generated, it did not finish in {limit_s} s. */\n"
    else:
        header += f"#define SYMPY_LINEARIZE 1\n{lin_sig};\n"
        source += "\n" + lin_c
    with open(f"{out_dir}/sympy_forward.c", "w") as fh:
        fh.write(source)
    with open(f"{out_dir}/sympy_forward.h", "w") as fh:
        fh.write(header)
    t10 = time.perf_counter()

    if lin_c is not None:
        print("result lin_status done")
        print(f"result lin_jacobian_ms {(t6 - t5) * 1e3:.1f}")
        print(f"result lin_cse_ms {(t7 - t6) * 1e3:.1f}")
        print(f"result lin_ccode_ms {(t8 - t7) * 1e3:.1f}")
        # The linearisation from scratch: derive, expand, solve, then its own steps.
        print(f"result lin_total_ms {(t3 - t0 + t8 - t5) * 1e3:.1f}")
        print(f"result lin_temporaries {len(lin_repl)}")
        print(f"result lin_ops {ops_text(lin_repl, lin_red)}")
    print(f"result write_ms {(t10 - t9) * 1e3:.1f}")
    print(f"result total_ms {(t10 - t0) * 1e3:.1f}")


if __name__ == "__main__":
    main()
