"""The wheeled biped in Pinocchio: ABA and its derivatives against lagrangen's.

Usage: python pinocchio_biped.py STATES_FILE

STATES_FILE is what forward_harness writes: per line p[11], q[3], qd[3], u[3], a1, a2
and lagrangen's qdd[3], A[36], Bx[18] (row-major) at those values, with the base at
rest (r = rd = 0, th0_ddot = 0): Pinocchio's fixed-base model cannot prescribe a
moving, rotating base, so only such states are compared.

The model is a planar chain of three revolute-Z joints (pinocchio.JointModelRZ), the
conventions of sympy_biped.py: each link's frame is rotated by its joint, so the
joint angles are the relative angles th1, th2, th3 measured from the upward vertical
(the frame's y axis), counter-clockwise positive; in link k's frame the centre of mass
is at (0, d_k, 0), d = (x1c, x2c, l3), and the next joint at (0, l_k, 0). Link k's
inertia is pinocchio.Inertia(m_k, (0, d_k, 0), diag(EPS, EPS, I_k)): the out-of-plane
axes do not enter planar motion. The field V = sum m (a1 x + a2 y) is the gravity
vector (-a1, -a2, 0).

For each state: pinocchio.aba gives qdd; pinocchio.computeABADerivatives gives
data.ddq_dq, data.ddq_dv and data.Minv (= d qdd / d tau = d qdd / d u, B = I), to
compare with rows 3 to 5 of lagrangen's A and Bx. The largest relative difference
|x - y| / max(1, |y|) over all states must be at most TOL, else the script exits 1.

Then times aba and computeABADerivatives (at the default parameters, over the states,
ROUNDS rounds of CALLS calls each; median and fastest round, ns per call) with
time.perf_counter. These go through Pinocchio's Python bindings, so each call includes
the Python call overhead; pinocchio.neutral(model), a call that does almost no work,
is timed the same way as a reference for that overhead.

Prints `result KEY VALUE` lines that xtask/src/bench/forward/ reads; when pinocchio
does not import, `result unavailable REASON` and exits 0.
"""

import sys
import time

T_START = time.perf_counter()
try:
    import numpy as np
    import pinocchio as pin
except ImportError as e:  # the venv step installs it; say so rather than fail
    print(f"result unavailable import failed: {e}")
    sys.exit(0)
T_IMPORTED = time.perf_counter()

EPS = 1e-9
TOL = 1e-8
ROUNDS = 15
CALLS = 2000


def build(p, a1, a2):
    m, inertia, length = p[0:3], p[3:6], p[6:9]
    d = (p[9], p[10], p[8])  # x1c, x2c, l3
    model = pin.Model()
    parent = 0
    placement = pin.SE3.Identity()
    for k in range(3):
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"th{k + 1}")
        com = np.array([0.0, d[k], 0.0])
        model.appendBodyToJoint(joint, pin.Inertia(m[k], com, np.diag([EPS, EPS, inertia[k]])), pin.SE3.Identity())
        parent = joint
        placement = pin.SE3(np.eye(3), np.array([0.0, length[k], 0.0]))
    model.gravity.linear = np.array([-a1, -a2, 0.0])
    return model


def rel(x, y):
    return float(np.max(np.abs(x - y) / np.maximum(1.0, np.abs(y))))


def read_states(path):
    states = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = np.array([float(x) for x in line.split()])
            if v.size != 11 + 3 + 3 + 3 + 2 + 3 + 36 + 18:
                raise SystemExit(f"pinocchio_biped.py: {path}: a line has {v.size} numbers")
            states.append(
                {
                    "p": v[0:11],
                    "q": v[11:14],
                    "qd": v[14:17],
                    "u": v[17:20],
                    "a": (v[20], v[21]),
                    "qdd": v[22:25],
                    "A": v[25:61].reshape(6, 6),
                    "Bx": v[61:79].reshape(6, 3),
                }
            )
    return states


def time_calls(fn, args):
    """ns per call of fn(*args[i % len(args)]): median and fastest of ROUNDS rounds."""
    per_round = []
    n = len(args)
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        for i in range(CALLS):
            fn(*args[i % n])
        per_round.append((time.perf_counter() - t0) / CALLS * 1e9)
    per_round.sort()
    return per_round[len(per_round) // 2], per_round[0]


def main():
    states = read_states(sys.argv[1])
    t0 = time.perf_counter()
    worst = {"qdd": 0.0, "ddq_dq": 0.0, "ddq_dv": 0.0, "Minv": 0.0}
    models = {}
    for n, s in enumerate(states):
        key = (tuple(s["p"]), s["a"])
        if key not in models:
            models[key] = build(s["p"], *s["a"])
        model = models[key]
        data = model.createData()
        qdd = pin.aba(model, data, s["q"], s["qd"], s["u"])
        pin.computeABADerivatives(model, data, s["q"], s["qd"], s["u"])
        got = {"qdd": qdd, "ddq_dq": data.ddq_dq, "ddq_dv": data.ddq_dv, "Minv": data.Minv}
        ref = {"qdd": s["qdd"], "ddq_dq": s["A"][3:, 0:3], "ddq_dv": s["A"][3:, 3:6], "Minv": s["Bx"][3:, :]}
        for name in worst:
            e = rel(np.asarray(got[name]), ref[name])
            if not e <= TOL:
                print(
                    f"pinocchio_biped.py: DISAGREEMENT at state {n}: {name} relative difference {e:.3g} > {TOL:.0e}\n"
                    f"pinocchio:\n{np.asarray(got[name])}\nlagrangen:\n{ref[name]}",
                    file=sys.stderr,
                )
                sys.exit(1)
            worst[name] = max(worst[name], e)
    t1 = time.perf_counter()

    # Timing at the default parameters (the first states) and gravity a = (0, 9.81).
    default = [s for s in states if np.array_equal(s["p"], states[0]["p"])]
    model = build(default[0]["p"], 0.0, 9.81)
    data = model.createData()
    inputs = [(model, data, s["q"], s["qd"], s["u"]) for s in default]
    aba = time_calls(pin.aba, inputs)
    deriv = time_calls(pin.computeABADerivatives, inputs)
    neutral = time_calls(pin.neutral, [(model,)])

    print(f"result version {pin.__version__}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result states {len(states)}")
    print(f"result parameter_sets {len(models)}")
    print(f"result check_ms {(t1 - t0) * 1e3:.1f}")
    for name, e in worst.items():
        print(f"result err_{name} {e:.3g}")
    print(f"result err_max {max(worst.values()):.3g}")
    print(f"result tol {TOL:.0e}")
    print(f"result rounds {ROUNDS}")
    print(f"result calls {CALLS}")
    print(f"result aba_ns {aba[0]:.1f} {aba[1]:.1f}")
    print(f"result aba_derivatives_ns {deriv[0]:.1f} {deriv[1]:.1f}")
    print(f"result neutral_ns {neutral[0]:.1f} {neutral[1]:.1f}")


if __name__ == "__main__":
    main()
