"""The wheeled biped's inverse dynamics with CasADi SX, emitted as C.

Usage: python casadi_biped.py OUT_DIR

Builds the Lagrangian of model/wheeled_biped.toml (conventions as in sympy_biped.py)
with SX symbols, takes tau = d/dt dL/dqd - dL/dq with casadi.gradient/jacobian (d/dt
by the chain rule over q and r), wraps it in casadi.Function

    casadi_inverse_dynamics(p[11], q[3], qd[3], qdd[3], r[1], rd[1], a[3]) -> tau[3]

and writes it with casadi.CodeGenerator to OUT_DIR/casadi_biped.{c,h} (casadi_real
double) and, as casadi_inverse_dynamics_f32, to OUT_DIR/casadi_biped_f32.{c,h}
(casadi_real float).

Prints `result KEY VALUE` lines that xtask/src/bench/peers.rs reads.
"""

import os
import sys
import time

T_START = time.perf_counter()
import casadi as ca  # noqa: E402

T_IMPORTED = time.perf_counter()

NQ = 3


def derive():
    p = ca.SX.sym("p", 11)
    q = ca.SX.sym("q", NQ)
    qd = ca.SX.sym("qd", NQ)
    qdd = ca.SX.sym("qdd", NQ)
    r = ca.SX.sym("r", 1)
    rd = ca.SX.sym("rd", 1)
    a = ca.SX.sym("a", 3)
    m = [p[0], p[1], p[2]]
    inertia = [p[3], p[4], p[5]]
    length = [p[6], p[7], p[8]]
    d = [p[9], p[10], p[8]]  # x1c, x2c, l3

    coords = ca.vertcat(q, r)
    vels = ca.vertcat(qd, rd)
    accs = ca.vertcat(qdd, a[2])

    def ddt(e):
        return ca.jtimes(e, coords, vels) + ca.jtimes(e, vels, accs)

    phi = [r[0] + ca.sum1(q[: k + 1]) for k in range(NQ)]
    T = 0
    V = 0
    for k in range(NQ):
        x = -d[k] * ca.sin(phi[k])
        y = d[k] * ca.cos(phi[k])
        for i in range(k):
            x -= length[i] * ca.sin(phi[i])
            y += length[i] * ca.cos(phi[i])
        xd, yd, w = ddt(x), ddt(y), ddt(phi[k])
        T += 0.5 * m[k] * (xd**2 + yd**2) + 0.5 * inertia[k] * w**2
        V += m[k] * (a[0] * x + a[1] * y)
    L = T - V
    tau = ddt(ca.gradient(L, qd)) - ca.gradient(L, q)
    return [p, q, qd, qdd, r, rd, a], tau


OPS = {
    "add": ("OP_ADD", "OP_SUB"),
    "mul": ("OP_MUL", "OP_SQ", "OP_TWICE"),
    "neg": ("OP_NEG",),
    "div": ("OP_DIV",),
    "sin": ("OP_SIN",),
    "cos": ("OP_COS",),
}
# Not arithmetic: reading inputs, writing outputs, constants, copies.
NOT_OPS = ("OP_INPUT", "OP_OUTPUT", "OP_CONST", "OP_PARAMETER", "OP_ASSIGN")


def count_ops(f):
    codes = {}
    for name, ops in OPS.items():
        for op in ops:
            codes[getattr(ca, op)] = name
    skip = {getattr(ca, op) for op in NOT_OPS if hasattr(ca, op)}
    counts = {name: 0 for name in OPS}
    counts["other"] = 0
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in codes:
            counts[codes[op]] += 1
        elif op not in skip:
            counts["other"] += 1
    return counts


def main():
    out_dir = sys.argv[1]
    t0 = time.perf_counter()
    args, tau = derive()
    t1 = time.perf_counter()
    tau = ca.cse(tau)  # CasADi's common-subexpression elimination on the SX graph
    f64 = ca.Function("casadi_inverse_dynamics", args, [tau], ["p", "q", "qd", "qdd", "r", "rd", "a"], ["tau"])
    f32 = ca.Function("casadi_inverse_dynamics_f32", args, [tau], ["p", "q", "qd", "qdd", "r", "rd", "a"], ["tau"])
    t2 = time.perf_counter()
    prefix = os.path.join(out_dir, "")
    for name, f, real in (("casadi_biped.c", f64, "double"), ("casadi_biped_f32.c", f32, "float")):
        cg = ca.CodeGenerator(name, {"with_header": True, "casadi_real": real, "casadi_int": "long long int"})
        cg.add(f)
        cg.generate(prefix)
    t3 = time.perf_counter()

    c = count_ops(f64)
    ops = ", ".join(f"{v} {k}" for k, v in c.items() if v or k in ("add", "mul", "neg", "sin", "cos"))
    print(f"result version {ca.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result derive_ms {(t1 - t0) * 1e3:.1f}")
    print(f"result function_ms {(t2 - t1) * 1e3:.1f}")
    print(f"result codegen_ms {(t3 - t2) * 1e3:.1f}")
    print(f"result total_ms {(t3 - t0) * 1e3:.1f}")
    print(f"result work {f64.sz_arg()} {f64.sz_res()} {f64.sz_iw()} {f64.sz_w()}")
    print(f"result ops {ops}")


if __name__ == "__main__":
    main()
