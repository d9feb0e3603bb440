"""The wheeled biped's forward dynamics and exact linearisation with CasADi SX, as C.

Usage: python casadi_forward.py OUT_DIR

Takes tau from casadi_biped.derive() (the same Lagrangian and conventions), then

    M = jacobian(tau, qdd), h = tau at qdd = 0, qdd = solve(M, u - h)

(the biped has no actuators, so B = I and u = tau) and, for x = (q, qd),
xdot = f(x, u) = (qd, qdd), A = jacobian(f, x) and Bx = jacobian(f, u). After
casadi.cse it writes, with casadi.CodeGenerator (casadi_real double, casadi_int
long long int), each to its own files, so that each has its own derive + emit time:

    OUT_DIR/casadi_forward.{c,h}:
    casadi_forward_dynamics(p[11], q[3], qd[3], u[3], r[1], rd[1], a[3]) -> qdd[3]
    OUT_DIR/casadi_linearize.{c,h}:
    casadi_linearize(p[11], q[3], qd[3], u[3], r[1], rd[1], a[3]) -> qdd[3], A[36], Bx[18]

A and Bx densified and transposed before output, so that CasADi's column-major storage
of the outputs is row-major A (6 x 6) and Bx (6 x 3), as lagrangen writes them.

Prints `result KEY VALUE` lines that xtask/src/bench/forward/ reads.
"""

import os
import sys
import time

T_START = time.perf_counter()
import casadi as ca  # noqa: E402

from casadi_biped import count_ops, derive  # noqa: E402

T_IMPORTED = time.perf_counter()

NAMES = ["p", "q", "qd", "u", "r", "rd", "a"]


def ops_text(f):
    c = count_ops(f)
    return ", ".join(f"{v} {k}" for k, v in c.items() if v or k in ("add", "mul", "neg", "sin", "cos"))


def generate(name, f, out_dir):
    options = {"with_header": True, "casadi_real": "double", "casadi_int": "long long int"}
    cg = ca.CodeGenerator(name, options)
    cg.add(f)
    cg.generate(os.path.join(out_dir, ""))


def main():
    out_dir = sys.argv[1]
    t0 = time.perf_counter()
    (p, q, qd, qdd_sym, r, rd, a), tau = derive()
    t1 = time.perf_counter()
    u = ca.SX.sym("u", 3)
    mass = ca.jacobian(tau, qdd_sym)
    h = ca.substitute(tau, qdd_sym, ca.SX.zeros(3))
    qdd = ca.solve(mass, u - h)
    t2 = time.perf_counter()
    f = ca.vertcat(qd, qdd)
    jac_a = ca.densify(ca.jacobian(f, ca.vertcat(q, qd)))
    jac_b = ca.densify(ca.jacobian(f, u))
    t3 = time.perf_counter()
    args = [p, q, qd, u, r, rd, a]
    fd = ca.Function("casadi_forward_dynamics", args, [ca.cse(qdd)], NAMES, ["qdd"])
    t4 = time.perf_counter()
    generate("casadi_forward.c", fd, out_dir)
    t5 = time.perf_counter()
    lin_out = ca.cse([qdd, jac_a.T, jac_b.T])
    lin = ca.Function("casadi_linearize", args, lin_out, NAMES, ["qdd", "A", "Bx"])
    t6 = time.perf_counter()
    generate("casadi_linearize.c", lin, out_dir)
    t7 = time.perf_counter()

    print(f"result version {ca.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result derive_ms {(t1 - t0) * 1e3:.1f}")
    print(f"result solve_ms {(t2 - t1) * 1e3:.1f}")
    print(f"result jacobian_ms {(t3 - t2) * 1e3:.1f}")
    print(f"result fd_function_ms {(t4 - t3) * 1e3:.1f}")
    print(f"result fd_codegen_ms {(t5 - t4) * 1e3:.1f}")
    print(f"result lin_function_ms {(t6 - t5) * 1e3:.1f}")
    print(f"result lin_codegen_ms {(t7 - t6) * 1e3:.1f}")
    # Each from scratch: derive and solve, then its own steps.
    print(f"result fd_total_ms {(t2 - t0 + t5 - t3) * 1e3:.1f}")
    print(f"result lin_total_ms {(t3 - t0 + t7 - t5) * 1e3:.1f}")
    print(f"result total_ms {(t7 - t0) * 1e3:.1f}")
    print(f"result fd_work {fd.sz_arg()} {fd.sz_res()} {fd.sz_iw()} {fd.sz_w()}")
    print(f"result lin_work {lin.sz_arg()} {lin.sz_res()} {lin.sz_iw()} {lin.sz_w()}")
    print(f"result fd_ops {ops_text(fd)}")
    print(f"result lin_ops {ops_text(lin)}")


if __name__ == "__main__":
    main()
