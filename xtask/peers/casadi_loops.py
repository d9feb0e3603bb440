"""The five-bar leg's reduced forward dynamics with CasADi SX, as C.

Usage: python casadi_loops.py OUT_DIR ROOT

The geometry of model/five_bar_leg.toml written with SX symbols (as in sympy_loops.py:
hips at (-l5/2, 0) and (l5/2, 0), thighs phi1 and phi4, shanks phi2 and phi3, the wheel
a point mass at the rear shank's end, link vectors e(theta) = (-sin theta, cos theta)).
The open tree in q_all = (phi1, phi4, phi2, phi3), by CasADi's AD:

    M_tree = jacobian(gradient(T, qd_all), qd_all)
    C_tree = jacobian(gradient(T, qd_all), q_all) qd_all - gradient(T, q_all)
    G_tree = jacobian(gradient(V, q_all), a),   Phi = rear shank's end - front shank's end
    J = jacobian(Phi, q_all),   Jdot qd_all = jacobian(J qd_all, q_all) qd_all

The closure in closed form, the circle intersection of the two shanks about the knees
K1, K4 (no Newton steps): D = K4 - K1, alpha = (|D|^2 + l2^2 - l3^2) / 2,
h = sqrt(l2^2 |D|^2 - alpha^2), (P - K1) |D|^2 = alpha D + s h D_perp,
(P - K4) |D|^2 = (P - K1) |D|^2 - |D|^2 D, phi2 and phi3 the atan2 of those directions,
with the sign s whose solution at the picture pose is nearest the model's `near` (the
model file's rule). Then S_dep = -solve(J_dep, J_ind), qd_all = S qd,
sigma = (0, -solve(J_dep, Jdot qd_all)), M = S^T M_tree S, C = S^T (M_tree sigma + C_tree),
G = S^T G_tree, B = S^T B_tree and qdd = solve(M, B u - C - G a), all SX; casadi.cse, then
casadi.CodeGenerator (casadi_real double, casadi_int long long int) writes
OUT_DIR/loops/casadi_loops.{c,h} with

    casadi_five_bar_fd(p[18], q[2], qd[2], u[2], a[2]) -> qdd[2]
    casadi_five_bar_fd_const(q[2], qd[2], u[2], a[2]) -> qdd[2]

p in the header's order (l1, l2, l3, l4, l5, x1c, x2c, x3c, x4c, m1, m2, m3, m4, I1, I2,
I3, I4, mw); the _const variant has the model file's values substituted (CasADi folds
them), as lagrangen's coeffs fold the parameters once per parameter set.

Prints `result KEY VALUE` lines that xtask/src/bench/loops/ reads.
"""

import math
import os
import sys
import time
import tomllib

T_START = time.perf_counter()
import casadi as ca  # noqa: E402

T_IMPORTED = time.perf_counter()

PARAMS = ["l1", "l2", "l3", "l4", "l5", "x1c", "x2c", "x3c", "x4c", "m1", "m2", "m3", "m4", "I1", "I2", "I3", "I4", "mw"]
NAMES = ["p", "q", "qd", "u", "a"]

OPS = {
    "add": ("OP_ADD", "OP_SUB"),
    "mul": ("OP_MUL", "OP_SQ", "OP_TWICE"),
    "neg": ("OP_NEG",),
    "div": ("OP_DIV", "OP_INV"),
    "sin": ("OP_SIN",),
    "cos": ("OP_COS",),
    "sqrt": ("OP_SQRT",),
    "atan2": ("OP_ATAN2",),
}
NOT_OPS = ("OP_INPUT", "OP_OUTPUT", "OP_CONST", "OP_PARAMETER", "OP_ASSIGN")


def count_ops(f):
    codes = {getattr(ca, op): name for name, ops in OPS.items() for op in ops if hasattr(ca, op)}
    skip = {getattr(ca, op) for op in NOT_OPS if hasattr(ca, op)}
    counts = {name: 0 for name in OPS}
    counts["other"] = 0
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in codes:
            counts[codes[op]] += 1
        elif op not in skip:
            counts["other"] += 1
    return ", ".join(f"{v} {k}" for k, v in counts.items() if v or k in ("add", "mul", "neg", "sin", "cos"))


def e(th):
    return ca.vertcat(-ca.sin(th), ca.cos(th))


def tree(P, qa, qda, a):
    """The open tree's M, C, G, the loop's J and Jdot qd_all, and B."""
    phi1, phi4, phi2, phi3 = qa[0], qa[1], qa[2], qa[3]
    h1 = ca.vertcat(-P["l5"] / 2, 0)
    h4 = ca.vertcat(P["l5"] / 2, 0)
    k1 = h1 + P["l1"] * e(phi1)
    k4 = h4 + P["l4"] * e(phi4)
    end2 = k1 + P["l2"] * e(phi2)
    end3 = k4 + P["l3"] * e(phi3)
    bodies = [
        (P["m1"], P["I1"], phi1, h1 + P["x1c"] * e(phi1)),
        (P["m2"], P["I2"], phi2, k1 + P["x2c"] * e(phi2)),
        (P["m3"], P["I3"], phi3, k4 + P["x3c"] * e(phi3)),
        (P["m4"], P["I4"], phi4, h4 + P["x4c"] * e(phi4)),
        (P["mw"], 0, None, end2),
    ]
    T = 0
    V = 0
    for m, inertia, angle, pos in bodies:
        vel = ca.jtimes(pos, qa, qda)
        T += 0.5 * m * ca.dot(vel, vel)
        if angle is not None:
            w = ca.jtimes(angle, qa, qda)
            T += 0.5 * inertia * w**2
        V += m * (a[0] * pos[0] + a[1] * pos[1])
    p_qd = ca.gradient(T, qda)
    m_tree = ca.jacobian(p_qd, qda)
    c_tree = ca.mtimes(ca.jacobian(p_qd, qa), qda) - ca.gradient(T, qa)
    g_tree = ca.jacobian(ca.gradient(V, qa), a)
    phi = end2 - end3
    jac = ca.jacobian(phi, qa)
    jdqd = ca.mtimes(ca.jacobian(ca.mtimes(jac, qda), qa), qda)
    b_tree = ca.jacobian(ca.vertcat(phi1, phi4), qa).T
    return m_tree, c_tree, g_tree, jac, jdqd, b_tree


def closure(P, q, s):
    """(phi2, phi3) from the circle intersection, assembly mode s = +-1."""
    k1 = ca.vertcat(-P["l5"] / 2, 0) + P["l1"] * e(q[0])
    k4 = ca.vertcat(P["l5"] / 2, 0) + P["l4"] * e(q[1])
    d = k4 - k1
    d2 = ca.dot(d, d)
    alpha = (d2 + P["l2"] ** 2 - P["l3"] ** 2) / 2
    h = ca.sqrt(P["l2"] ** 2 * d2 - alpha**2)
    perp = ca.vertcat(-d[1], d[0])
    v2 = alpha * d + s * h * perp
    v3 = v2 - d2 * d
    return ca.atan2(-v2[0], v2[1]), ca.atan2(-v3[0], v3[1])


def wrap(x):
    y = math.remainder(x, 2 * math.pi)
    return math.pi if y == -math.pi else y


def main():
    out_dir, root = sys.argv[1], sys.argv[2]
    with open(os.path.join(root, "model", "five_bar_leg.toml"), "rb") as f:
        data = tomllib.load(f)
    values = [float(data["parameters"][k]["value"]) for k in PARAMS]
    pose = [float(data["picture"]["pose"][k]) for k in ("phi1", "phi4")]
    near = [float(data["loop"][0]["near"][k]) for k in ("phi2", "phi3")]

    t0 = time.perf_counter()
    p = ca.SX.sym("p", len(PARAMS))
    P = {k: p[i] for i, k in enumerate(PARAMS)}
    q = ca.SX.sym("q", 2)
    qd = ca.SX.sym("qd", 2)
    u = ca.SX.sym("u", 2)
    a = ca.SX.sym("a", 2)
    qa = ca.SX.sym("qa", 4)
    qda = ca.SX.sym("qda", 4)
    tree_f = ca.Function("tree", [p, qa, qda, a], list(tree(P, qa, qda, a)))

    # The assembly mode: the sign whose solution at the picture pose is nearest `near`.
    def dist(s):
        f = ca.Function("closure", [p, q], list(closure(P, q, s)))
        sol = [float(x) for x in f(values, pose)]
        return sum(wrap(x - y) ** 2 for x, y in zip(sol, near))

    s = min((1.0, -1.0), key=dist)
    phi2, phi3 = closure(P, q, s)
    qa_v = ca.vertcat(q, phi2, phi3)
    _, _, _, jac, _, _ = tree_f(p, qa_v, ca.SX.zeros(4), a)
    jd, ji = jac[:, 2:4], jac[:, 0:2]
    sel = ca.vertcat(ca.SX.eye(2), -ca.solve(jd, ji))
    qda_v = ca.mtimes(sel, qd)
    m_tree, c_tree, g_tree, _, jdqd, b_tree = tree_f(p, qa_v, qda_v, a)
    sigma = ca.vertcat(ca.SX.zeros(2), -ca.solve(jd, jdqd))
    mass = ca.mtimes([sel.T, m_tree, sel])
    cor = ca.mtimes(sel.T, ca.mtimes(m_tree, sigma) + c_tree)
    grav = ca.mtimes(sel.T, g_tree)
    act = ca.mtimes(sel.T, b_tree)
    qdd = ca.solve(mass, ca.mtimes(act, u) - cor - ca.mtimes(grav, a))
    t1 = time.perf_counter()
    fd = ca.Function("casadi_five_bar_fd", [p, q, qd, u, a], [ca.cse(qdd)], NAMES, ["qdd"])
    qdd_const = ca.cse(ca.substitute(qdd, p, ca.DM(values)))
    fdc = ca.Function("casadi_five_bar_fd_const", [q, qd, u, a], [qdd_const], NAMES[1:], ["qdd"])
    t2 = time.perf_counter()
    cg = ca.CodeGenerator("casadi_loops.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long int"})
    cg.add(fd)
    cg.add(fdc)
    cg.generate(os.path.join(out_dir, "loops", ""))
    t3 = time.perf_counter()

    print(f"result version {ca.__version__}")
    print(f"result mode_sign {s:+.0f}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result derive_ms {(t1 - t0) * 1e3:.1f}")
    print(f"result function_ms {(t2 - t1) * 1e3:.1f}")
    print(f"result codegen_ms {(t3 - t2) * 1e3:.1f}")
    print(f"result total_ms {(t3 - t0) * 1e3:.1f}")
    print(f"result fd_ops {count_ops(fd)}")
    print(f"result fd_const_ops {count_ops(fdc)}")
    print(f"result fd_work {fd.sz_arg()} {fd.sz_res()} {fd.sz_iw()} {fd.sz_w()}")
    print(f"result fd_const_work {fdc.sz_arg()} {fdc.sz_res()} {fdc.sz_iw()} {fdc.sz_w()}")


if __name__ == "__main__":
    main()
