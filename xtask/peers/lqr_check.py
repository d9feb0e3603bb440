"""lagrangen-control's LQR gains against python-control's `lqr`.

Usage: python lqr_check.py DESIGN_JSON

DESIGN_JSON is what `wheel_legged_lqr <root> --dump FILE` writes: for each schedule
point of the wheel-legged robot's balance design, A and B of its linearisation at the
equilibrium, the weights Q and R, and lagrangen-control's gain K (u = u_eq - K dx).
For each point, control.lqr(A, B, Q, R) gives K as well; the largest difference
|K_control - K| / max(1, |K|) over every entry of every point must be at most TOL,
else the script exits 1. Also reports the largest difference relative to each gain
matrix's largest entry, and python-control's time per solve (method slycot when
slycot is installed, else scipy, as control.lqr chooses by default) (time.perf_counter, the
median of ROUNDS passes over all points, including the Python call overhead).

Prints `result KEY VALUE` lines that xtask/src/bench/forward/ reads.
"""

import json
import sys
import time

T_START = time.perf_counter()
import control  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402

T_IMPORTED = time.perf_counter()

TOL = 1e-6
ROUNDS = 7

try:  # control.lqr's default: slycot when it is installed, else scipy
    import slycot  # noqa: F401

    METHOD = "slycot"
except ImportError:
    METHOD = "scipy"


def main():
    with open(sys.argv[1]) as f:
        points = json.load(f)["points"]
    problems = [tuple(np.array(p[k], dtype=float) for k in ("A", "B", "Q", "R")) for p in points]
    worst = 0.0
    worst_scaled = 0.0
    for n, (p, args) in enumerate(zip(points, problems)):
        k_ref = np.array(p["K"], dtype=float)
        k, _, _ = control.lqr(*args, method=METHOD)
        k = np.asarray(k)
        if k.shape != k_ref.shape:
            print(f"lqr_check.py: point {n}: python-control's K is {k.shape}, lagrangen's {k_ref.shape}", file=sys.stderr)
            sys.exit(1)
        e = float(np.max(np.abs(k - k_ref) / np.maximum(1.0, np.abs(k_ref))))
        if not e <= TOL:
            print(
                f"lqr_check.py: DISAGREEMENT at point {n} (knee {p['knee']}): relative difference {e:.3g} > {TOL:.0e}\n"
                f"python-control:\n{k}\nlagrangen-control:\n{k_ref}",
                file=sys.stderr,
            )
            sys.exit(1)
        worst = max(worst, e)
        worst_scaled = max(worst_scaled, float(np.max(np.abs(k - k_ref)) / np.max(np.abs(k_ref))))

    per_round = []
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        for args in problems:
            control.lqr(*args, method=METHOD)
        per_round.append((time.perf_counter() - t0) / len(problems) * 1e6)
    per_round.sort()

    a, b = problems[0][0], problems[0][1]
    print(f"result version {control.__version__}")
    print(f"result scipy {scipy.__version__}")
    print(f"result method {METHOD}")
    print(f"result import_ms {(T_IMPORTED - T_START) * 1e3:.1f}")
    print(f"result points {len(points)}")
    print(f"result size {a.shape[0]} {b.shape[1]}")
    print(f"result err_max {worst:.3g}")
    print(f"result err_scaled {worst_scaled:.3g}")
    print(f"result tol {TOL:.0e}")
    print(f"result rounds {ROUNDS}")
    print(f"result solve_us {per_round[len(per_round) // 2]:.1f} {per_round[0]:.1f}")


if __name__ == "__main__":
    main()
