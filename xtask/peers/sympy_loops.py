"""The five-bar models' reduced dynamics with sympy and numerical closure: the reference.

Usage: python sympy_loops.py OUT_DIR ROOT MODEL...

MODEL is a model name: five_bar_leg (model/five_bar_leg.toml) or five_bar_wheel_legged
(model/five_bar_wheel_legged.toml). Only the parameter values, the picture pose and the
loop's `near` are read from ROOT/model/MODEL.toml (tomllib); the open tree's geometry
is written here by hand, from the model file's [[body]] tables, as link vectors
e(theta) = (-sin theta, cos theta) from the hips or the axle, and the loop, the
actuators, the points and the leg likewise. It is the independent reference.

Per model:

1. The open tree in all its coordinates q_all = (q, q_dep) (five_bar_leg: phi1, phi4,
   phi2, phi3): T = sum m |p'|^2 / 2 + I theta'^2 / 2, V = sum m (a1 x + a2 y),
   L = T - V; Euler-Lagrange with sympy, EL_i = d/dt dL/dqd_i - dL/dq_i, expanded by the
   chain rule in (q_all, qd_all, qdd_all), gives M_tree = d EL / d qdd_all,
   G_tree = d EL / d a and C_tree = EL at qdd_all = 0, a = 0. The loop's equation
   Phi(q_all) = 0 (two rows), its Jacobian J = dPhi/dq_all and the second-derivative
   term Jdot qd_all = d(J qd_all)/dq_all qd_all are sympy's too; everything is lambdified
   (numpy, the parameters as arguments) and evaluated in float64.
2. Assembly modes: at the picture pose, Newton's method on Phi(pose, q_dep) = 0 in q_dep
   from a 12 x 12 grid of starts over [-pi, pi)^2 finds the two solutions (two circles
   meet in two points). The mode nearest the model's `near` (modulo 2 pi) is `usual`, the
   other `other`; OUT_DIR/loops/MODEL_other.toml is the model file with `near` set to the
   other solution and the name MODEL_other, for lagrangen to generate that mode's header.
3. STATES states near the picture pose (fixed seed): independent angles pose +- 0.25 rad,
   velocities +- 2, accelerations +- 5, inputs u +- 1, a = (a1, a2) with a1 in [-5, 5],
   a2 in 9.81 + [-5, 5]. At each, in each mode: q_dep by Newton, continued from the
   mode's solution at the pose in CONTINUATION steps along the straight line to the state
   (each step's Newton to |Phi| ~ 1e-16); S = dq_all/dq = [I; S_dep] with
   S_dep = -J_dep^-1 J_ind (the implicit function theorem), qd_all = S qd, and
   sigma = Sdot qd = [0; -J_dep^-1 (Jdot qd_all)], so qdd_all = S qdd + sigma. Then
       M = S^T M_tree S,  C = S^T (M_tree sigma + C_tree(q_all, qd_all)),  G = S^T G_tree,
       B = S^T B_tree,  tau = M qdd + C + G a,  qdd_fd = M^-1 (B u - C - G a),
   the energy (T, V) at qd_all, the points (pos), the leg (L, phi) from its first point to
   its second and d(L, phi)/dq = d(L, phi)/dq_all S, and q_dep wrapped into (-pi, pi].
4. Writes OUT_DIR/loops/states_MODEL.txt (one state per line: q, qd, qdd, u, a) and
   OUT_DIR/loops/sympy_MODEL_MODE.txt (per state and function `value STATE FUNCTION V...`,
   the layout of xtask/peers/loops_harness.c's output, row-major as the header's),
   OUT_DIR/loops/states_MODEL_u0.txt (the same states with u = 0, for mujoco_loops.py), and
   for the timing harness OUT_DIR/loops/timing_NAME.txt, TIMING_STATES states (q, qd, u,
   a) near the picture pose of each MODEL and of wheel_legged (the serial robot).

Prints `result KEY VALUE` lines that xtask/src/bench/loops/ reads.
"""

import math
import os
import re
import sys
import time
import tomllib

T_START = time.perf_counter()
import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

T_IMPORTED = time.perf_counter()

STATES = 20
TIMING_STATES = 1000
CONTINUATION = 10
SEED = 0x6C6F6F7073
TWO_PI = 2.0 * math.pi


def e(th):
    """The unit vector of a link at angle th from the upward vertical, counter-clockwise."""
    return sp.Matrix([-sp.sin(th), sp.cos(th)])


class Tree:
    """An open tree: coordinates, bodies (mass, inertia, angle, centre of mass), the loop's
    equation, the actuators' driven expressions, named points and the leg."""

    def __init__(self, name, q, dep, params, bodies, loop, drives, points, leg):
        self.name, self.q, self.dep, self.params = name, q, dep, params
        self.bodies, self.loop, self.drives, self.points, self.leg = bodies, loop, drives, points, leg


def five_bar_leg(P):
    """model/five_bar_leg.toml: hips at (-l5/2, 0) and (l5/2, 0), thighs phi1 (rear) and phi4
    (front) to the knees, shanks phi2 and phi3 from the knees to their ends, which the loop
    joins at the axle; the wheel a point mass at the rear shank's end."""
    phi1, phi4, phi2, phi3 = sp.symbols("phi1 phi4 phi2 phi3")
    h1 = sp.Matrix([-P["l5"] / 2, 0])
    h4 = sp.Matrix([P["l5"] / 2, 0])
    k1 = h1 + P["l1"] * e(phi1)
    k4 = h4 + P["l4"] * e(phi4)
    end2 = k1 + P["l2"] * e(phi2)
    end3 = k4 + P["l3"] * e(phi3)
    bodies = [
        (P["m1"], P["I1"], phi1, h1 + P["x1c"] * e(phi1)),
        (P["m2"], P["I2"], phi2, k1 + P["x2c"] * e(phi2)),
        (P["m3"], P["I3"], phi3, k4 + P["x3c"] * e(phi3)),
        (P["m4"], P["I4"], phi4, h4 + P["x4c"] * e(phi4)),
        (P["mw"], 0, 0, end2),
    ]
    com = sum((m * p for m, _, _, p in bodies), sp.zeros(2, 1)) / sum(m for m, _, _, _ in bodies)
    points = [("com", com), ("hip", sp.Matrix([0, 0])), ("foot", end2)]
    return Tree(
        "five_bar_leg",
        [phi1, phi4],
        [phi2, phi3],
        P,
        bodies,
        end2 - end3,
        [phi1, phi4],
        points,
        ("foot", "hip"),
    )


def five_bar_wheel_legged(P):
    """model/five_bar_wheel_legged.toml: the wheel phi_w rolls (axle at (-R phi_w, R)); the
    rear shank phi2 from the axle up to the rear knee, the rear thigh th_b + th1 up to the
    rear hip, the body th_b (hips l5 apart along (cos th_b, sin th_b), its centre of mass
    lb above their midpoint along e(th_b)), the front thigh th_b + th4 from the front hip to
    the front knee; the front shank phi3 from the axle up to its top, which the loop joins
    to the front thigh's end."""
    phi_w, th_b, th1, th4, phi2, phi3 = sp.symbols("phi_w th_b th1 th4 phi2 phi3")
    axle = sp.Matrix([-P["R"] * phi_w, P["R"]])
    k1 = axle - P["l2"] * e(phi2)
    h1 = k1 - P["l1"] * e(th_b + th1)
    across = sp.Matrix([sp.cos(th_b), sp.sin(th_b)])
    mid = h1 + P["l5"] / 2 * across
    h4 = h1 + P["l5"] * across
    knee_thigh = h4 + P["l4"] * e(th_b + th4)
    knee_shank = axle - P["l3"] * e(phi3)
    bodies = [
        (P["mw"], P["Iw"], phi_w, axle),
        (P["m2"], P["I2"], phi2, axle - (P["l2"] - P["x2c"]) * e(phi2)),
        (P["m1"], P["I1"], th_b + th1, k1 - (P["l1"] - P["x1c"]) * e(th_b + th1)),
        (P["mb"], P["Ib"], th_b, mid + P["lb"] * e(th_b)),
        (P["m4"], P["I4"], th_b + th4, h4 + P["x4c"] * e(th_b + th4)),
        (P["m3"], P["I3"], phi3, axle - (P["l3"] - P["x3c"]) * e(phi3)),
    ]
    com = sum((m * p for m, _, _, p in bodies), sp.zeros(2, 1)) / sum(m for m, _, _, _ in bodies)
    points = [
        ("com", com),
        ("hip", mid),
        ("foot", axle),
        ("contact", sp.Matrix([-P["R"] * phi_w, 0])),
    ]
    return Tree(
        "five_bar_wheel_legged",
        [phi_w, th_b, th1, th4],
        [phi2, phi3],
        P,
        bodies,
        knee_thigh - knee_shank,
        [phi_w - th_b, th1, th4],
        points,
        ("foot", "hip"),
    )


MODELS = {"five_bar_leg": five_bar_leg, "five_bar_wheel_legged": five_bar_wheel_legged}


def read_model(root, name):
    path = os.path.join(root, "model", f"{name}.toml")
    with open(path, "rb") as f:
        data = tomllib.load(f)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    return path, data, text


class Numeric:
    """The tree's expressions, derived with sympy and lambdified."""

    def __init__(self, tree, values):
        t0 = time.perf_counter()
        qa = tree.q + tree.dep
        n = len(qa)
        self.nq, self.n = len(tree.q), n
        qd = sp.symbols(f"qd0:{n}")
        qdd = sp.symbols(f"qdd0:{n}")
        a = sp.symbols("a1 a2")
        qdv = sp.Matrix(qd)
        kinetic = 0
        potential = 0
        for m, inertia, angle, pos in tree.bodies:
            vel = pos.jacobian(qa) * qdv
            omega = sum(sp.diff(angle, c) * v for c, v in zip(qa, qd))
            kinetic += m * (vel[0] ** 2 + vel[1] ** 2) / 2 + inertia * omega**2 / 2
            potential += m * (a[0] * pos[0] + a[1] * pos[1])
        lag = kinetic - potential

        # Euler-Lagrange: d/dt (dL/dqd_i) by the chain rule, minus dL/dq_i.
        el = []
        for i in range(n):
            p_i = sp.diff(lag, qd[i])
            dt = sum(sp.diff(p_i, qa[j]) * qd[j] + sp.diff(p_i, qd[j]) * qdd[j] for j in range(n))
            el.append(dt - sp.diff(lag, qa[i]))
        el = sp.Matrix(el)
        m_tree = el.jacobian(qdd)
        g_tree = el.jacobian(a)
        c_tree = el.subs({**{x: 0 for x in qdd}, **{x: 0 for x in a}})
        t1 = time.perf_counter()

        phi = tree.loop
        jac = phi.jacobian(qa)
        jdqd = (jac * qdv).jacobian(qa) * qdv
        b_tree = sp.Matrix([[sp.diff(d, c) for d in tree.drives] for c in qa])
        self.nu = len(tree.drives)
        self.point_names = [name for name, _ in tree.points]
        pts = sp.Matrix([[p[0], p[1]] for _, p in tree.points])
        named = dict(tree.points)
        frm, to = named[tree.leg[0]], named[tree.leg[1]]
        d = to - frm
        leg = sp.Matrix([sp.sqrt(d[0] ** 2 + d[1] ** 2), sp.atan2(-d[0], d[1])])
        leg_jac = leg.jacobian(qa)

        syms = list(values)
        psyms = [tree.params[k] for k in syms]
        pvals = [values[k] for k in syms]
        args = (list(qa), list(qd), list(a), psyms)

        def lam(expr):
            f = sp.lambdify(args, expr, modules="numpy", cse=True)
            return lambda x, v=(), acc=(): np.array(f(list(x), list(v) or [0.0] * n, list(acc) or [0.0, 0.0], pvals), dtype=float)

        self.m_tree = lam(m_tree)
        self.c_tree = lam(c_tree)
        self.g_tree = lam(g_tree)
        self.b_tree = lam(b_tree)
        self.phi = lam(phi)
        self.jac = lam(jac)
        self.jdqd = lam(jdqd)
        self.kinetic = lam(sp.Matrix([kinetic]))
        self.potential = lam(sp.Matrix([potential]))
        self.points = lam(pts)
        self.leg = lam(leg)
        self.leg_jac = lam(leg_jac)
        self.derive_ms = (t1 - t0) * 1e3
        self.lambdify_ms = (time.perf_counter() - t1) * 1e3
        self.ops = sp.count_ops(list(m_tree) + list(c_tree) + list(g_tree))

    # ---- the closure ----

    def newton(self, q, x0, iterations=60):
        """q_dep with Phi(q, q_dep) = 0 by Newton's method from x0; None if it does not
        converge."""
        x = np.array(x0, dtype=float)
        nq = self.nq
        for _ in range(iterations):
            full = np.concatenate([q, x])
            r = self.phi(full).reshape(-1)
            jd = self.jac(full)[:, nq:]
            try:
                dx = np.linalg.solve(jd, -r)
            except np.linalg.LinAlgError:
                return None
            x = x + dx
            if np.max(np.abs(dx)) < 1e-15:
                break
        full = np.concatenate([q, x])
        if not np.all(np.isfinite(x)) or np.max(np.abs(self.phi(full))) > 1e-13:
            return None
        # Two more steps: converged to the last bit.
        for _ in range(2):
            r = self.phi(np.concatenate([q, x])).reshape(-1)
            x = x + np.linalg.solve(self.jac(np.concatenate([q, x]))[:, nq:], -r)
        return x

    def modes(self, pose, near):
        """Both solutions at the pose: (the one nearest `near` modulo 2 pi, the other)."""
        found = []
        grid = np.linspace(-math.pi, math.pi, 12, endpoint=False)
        for s2 in grid:
            for s3 in grid:
                x = self.newton(pose, [s2, s3])
                if x is None:
                    continue
                x = np.array([wrap(v) for v in x])
                if not any(np.max(np.abs([wrap(a - b) for a, b in zip(x, y)])) < 1e-6 for y in found):
                    found.append(x)
        if len(found) != 2:
            raise SystemExit(f"sympy_loops.py: {len(found)} closure solutions at the picture pose, not 2: {found}")

        def dist(x):
            return sum(wrap(a - b) ** 2 for a, b in zip(x, near))

        found.sort(key=dist)
        return found

    def continued(self, pose, start, q):
        """q_dep at q, continued from the solution `start` at the pose."""
        x = np.array(start, dtype=float)
        for t in np.linspace(0.0, 1.0, CONTINUATION + 1)[1:]:
            x = self.newton(pose + t * (q - pose), x)
            if x is None:
                raise SystemExit(f"sympy_loops.py: Newton's method did not converge on the way to q = {q}")
        return x

    # ---- the reduced functions ----

    def reduced(self, q, qd, qdd, u, a, dep):
        nq = self.nq
        full = np.concatenate([q, dep])
        jac = self.jac(full)
        jd, ji = jac[:, nq:], jac[:, :nq]
        s = np.vstack([np.eye(nq), -np.linalg.solve(jd, ji)])
        qd_all = s @ qd
        sigma = np.concatenate([np.zeros(nq), -np.linalg.solve(jd, self.jdqd(full, qd_all).reshape(-1))])
        m_tree = self.m_tree(full)
        mass = s.T @ m_tree @ s
        cor = s.T @ (m_tree @ sigma + self.c_tree(full, qd_all).reshape(-1))
        grav = s.T @ self.g_tree(full)
        act = s.T @ self.b_tree(full)
        tau = mass @ qdd + cor + grav @ a
        fd = np.linalg.solve(mass, act @ u - cor - grav @ a)
        return {
            "closure": [wrap(x) for x in dep],
            "mass_matrix": mass.reshape(-1),
            "coriolis": cor,
            "gravity": grav.reshape(-1),
            "actuation": act.reshape(-1),
            "inverse_dynamics": tau,
            "forward_dynamics": fd,
            "energy": [self.kinetic(full, qd_all).item(), self.potential(full, (), a).item()],
            "points": self.points(full).reshape(-1),
            "leg": self.leg(full).reshape(-1),
            "leg_jacobian": (self.leg_jac(full) @ s).reshape(-1),
        }


def wrap(x):
    """x in (-pi, pi]."""
    y = math.remainder(x, TWO_PI)
    return math.pi if y == -math.pi else y


def pose_of(data, names):
    pose = data.get("picture", {}).get("pose", {})
    return np.array([float(pose.get(n, 0.0)) for n in names])


def other_model_text(text, name, dep, other):
    near = ", ".join(f"{d} = {x:.4f}" for d, x in zip(dep, other))
    line = "near = { " + near + " }   # the other assembly mode (the other circle intersection)"
    new, count = re.subn(r"near\s*=\s*\{[^}]*\}[^\n]*", line, text, count=1)
    if count != 1:
        raise SystemExit("sympy_loops.py: no `near = { … }` in the model file")
    new, count = re.subn(r'^name\s*=\s*"[^"]*"', f'name = "{name}_other"', new, count=1, flags=re.M)
    if count != 1:
        raise SystemExit("sympy_loops.py: no `name = …` line in the model file")
    return (
        f"# {name}.toml in its other assembly mode (written by xtask/peers/sympy_loops.py for\n"
        f"# `cargo xtask bench-peers loops`): only `name` and the loop's `near` differ.\n" + new
    )


def fmt(values):
    return " ".join(f"{float(v):.17g}" for v in values)


def states(rng, pose, nq, nu):
    """STATES lines: q, qd, qdd, u, a."""
    out = []
    for _ in range(STATES):
        q = pose + rng.uniform(-0.25, 0.25, nq)
        qd = rng.uniform(-2.0, 2.0, nq)
        qdd = rng.uniform(-5.0, 5.0, nq)
        u = rng.uniform(-1.0, 1.0, nu)
        a = np.array([rng.uniform(-5.0, 5.0), 9.81 + rng.uniform(-5.0, 5.0)])
        out.append((q, qd, qdd, u, a))
    return out


def timing_states(rng, pose, nq, nu):
    lines = []
    for _ in range(TIMING_STATES):
        q = pose + rng.uniform(-0.25, 0.25, nq)
        qd = rng.uniform(-2.0, 2.0, nq)
        u = rng.uniform(-1.0, 1.0, nu)
        a = [rng.uniform(-5.0, 5.0), 9.81 + rng.uniform(-5.0, 5.0)]
        lines.append(fmt(list(q) + list(qd) + list(u) + a))
    return "\n".join(lines) + "\n"


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    out_dir, root, names = sys.argv[1], sys.argv[2], sys.argv[3:]
    out = os.path.join(out_dir, "loops")
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(SEED)
    t_all = time.perf_counter()
    for name in names:
        path, data, text = read_model(root, name)
        values = {k: float(v["value"]) for k, v in data["parameters"].items()}
        params = {k: sp.Symbol(k) for k in values}
        tree = MODELS[name](params)
        num = Numeric(tree, values)
        q_names = [str(s) for s in tree.q]
        dep_names = [str(s) for s in tree.dep]
        if q_names != data["coordinates"]["generalized"] or dep_names != data["coordinates"]["dependent"]:
            raise SystemExit(f"sympy_loops.py: {path}: the coordinates are not {q_names} + {dep_names}")
        pose = pose_of(data, q_names)
        loop = data["loop"][0]
        near = [float(loop["near"][d]) for d in dep_names]
        usual, other = num.modes(pose, near)
        write(os.path.join(out, f"{name}_other.toml"), other_model_text(text, name, dep_names, other))
        sts = states(rng, pose, num.nq, num.nu)
        write(
            os.path.join(out, f"states_{name}.txt"),
            "".join(fmt(np.concatenate(s)) + "\n" for s in sts),
        )
        # The same states with u = 0, for mujoco_loops.py.
        write(
            os.path.join(out, f"states_{name}_u0.txt"),
            "".join(fmt(np.concatenate([q, qd, qdd, 0 * u, a])) + "\n" for q, qd, qdd, u, a in sts),
        )
        t0 = time.perf_counter()
        worst_phi = 0.0
        for mode, start in (("usual", usual), ("other", other)):
            lines = []
            for i, (q, qd, qdd, u, a) in enumerate(sts):
                dep = num.continued(pose, start, q)
                worst_phi = max(worst_phi, float(np.max(np.abs(num.phi(np.concatenate([q, dep]))))))
                for func, vals in num.reduced(q, qd, qdd, u, a, dep).items():
                    lines.append(f"value {i} {func} {fmt(vals)}\n")
            write(os.path.join(out, f"sympy_{name}_{mode}.txt"), "".join(lines))
        eval_ms = (time.perf_counter() - t0) * 1e3
        write(os.path.join(out, f"timing_{name}.txt"), timing_states(rng, pose, num.nq, num.nu))
        print(f"result {name}_derive_ms {num.derive_ms:.1f}")
        print(f"result {name}_lambdify_ms {num.lambdify_ms:.1f}")
        print(f"result {name}_eval_ms {eval_ms:.1f}")
        print(f"result {name}_tree_ops {num.ops}")
        print(f"result {name}_near {fmt(near)}")
        print(f"result {name}_usual {fmt(usual)}")
        print(f"result {name}_other {fmt(other)}")
        print(f"result {name}_pose {fmt(pose)}")
        print(f"result {name}_worst_phi {worst_phi:.3g}")
    # The serial wheel-legged robot, for the timing harness only.
    _, data, _ = read_model(root, "wheel_legged")
    pose = pose_of(data, data["coordinates"]["generalized"])
    nu = len(data["actuator"])
    write(os.path.join(out, "timing_wheel_legged.txt"), timing_states(rng, pose, len(pose), nu))
    print(f"result states {STATES}")
    print(f"result timing_states {TIMING_STATES}")
    print(f"result continuation {CONTINUATION}")
    print(f"result version {sp.__version__}")
    print(f"result numpy {np.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result total_ms {(time.perf_counter() - t_all) * 1e3:.1f}")


if __name__ == "__main__":
    main()
