"""The biped imported from its URDF against Pinocchio loading the same URDF.

Usage: python pinocchio_urdf.py URDF RESULTS

RESULTS is what urdf_harness writes: per line a state (th0..th3, their velocities and
accelerations, a1, a2; 14 numbers) and the values of the header that lagrangen
generated from `lagrangen::import::urdf_to_model(URDF, plane xz, prescribed th0,
field base)` at the model's default parameters: M[9] (row-major 3 x 3), tau[3] of
inverse_dynamics with a = (a1, a2, th0_ddot), and Ga[3] = G (a1, a2, 0).

Pinocchio: pinocchio.buildModelFromUrdf(URDF), a fixed-base model of four revolute
joints in the order of model.names (checked: th0, th1, th2, th3). The URDF's joint
positions are the model's coordinates: the import measures angles about the plane's
normal -y, which is every joint's URDF axis, so q = (th0, th1, th2, th3) for both. The
field: the model's potential is V = sum m (a1 x + a2 y) with the model's x, y the
URDF's x, z, while Pinocchio's is V = -sum m g . p, so g = (-a1, 0, -a2) (at rest
a2 = +9.81 gives g = (0, 0, -9.81), gravity along -z). The base angle th0 is a joint
of Pinocchio's model whose acceleration a[0] = th0_ddot is given to rnea, as the
prescribed coordinate's is to inverse_dynamics; its own row of rnea (the torque that
makes th0 move so) has no counterpart in lagrangen's model and is not compared.

Per state, with model.gravity.linear set from its (a1, a2):
  crba(q), its lower-right 3 x 3 block (the rows and columns of th1..th3)   against M
  rnea(q, v, a), its rows th1..th3                                      against tau
  computeGeneralizedGravity(q), its rows th1..th3                        against Ga
every entry x of lagrangen's against y of Pinocchio's to |x - y| <= TOL max(1, |y|);
the script exits 1 at the first that differs, showing both. As a check that the
comparison can fail, the largest difference with the field's sign flipped
(g = (a1, 0, a2)) is reported too.

Prints `result KEY VALUE` lines that xtask/src/bench/urdf/ reads; when
pinocchio does not import, `result unavailable REASON` and exits 0.
"""

import sys

try:
    import numpy as np
    import pinocchio as pin
except ImportError as e:  # the venv step installs it; say so rather than fail
    print(f"result unavailable import failed: {e}")
    sys.exit(0)

TOL = 1e-10
JOINTS = ["th0", "th1", "th2", "th3"]
NIN = 14


def read_results(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = np.array([float(x) for x in line.split()])
            if v.size != NIN + 9 + 3 + 3:
                raise SystemExit(f"pinocchio_urdf.py: {path}: a line has {v.size} numbers, not {NIN + 15}")
            rows.append(
                {
                    "q": v[0:4],
                    "v": v[4:8],
                    "a": v[8:12],
                    "field": (v[12], v[13]),
                    "M": v[14:23].reshape(3, 3),
                    "tau": v[23:26],
                    "Ga": v[26:29],
                }
            )
    return rows


def rel(x, y):
    """Largest |x - y| / max(1, |y|), entry by entry."""
    return float(np.max(np.abs(x - y) / np.maximum(1.0, np.abs(y))))


def pinocchio_values(model, data, s, sign):
    a1, a2 = s["field"]
    model.gravity.linear = sign * np.array([-a1, 0.0, -a2])
    M = pin.crba(model, data, s["q"])
    # Pinocchio's C++ crba fills the upper triangle; mirror it whatever the binding did.
    M = np.triu(M) + np.triu(M, 1).T
    tau = pin.rnea(model, data, s["q"], s["v"], s["a"])
    g = pin.computeGeneralizedGravity(model, data, s["q"])
    return {"M": M[1:, 1:], "tau": np.array(tau[1:]), "Ga": np.array(g[1:])}


def main():
    urdf, results = sys.argv[1], sys.argv[2]
    model = pin.buildModelFromUrdf(urdf)
    names = list(model.names)[1:]
    if names != JOINTS or model.nq != 4 or model.nv != 4:
        print(
            f"pinocchio_urdf.py: {urdf}: Pinocchio's joints are {names} (nq {model.nq}, nv {model.nv}), "
            f"expected {JOINTS} with one coordinate each",
            file=sys.stderr,
        )
        sys.exit(1)
    data = model.createData()
    rows = read_results(results)
    if not rows:
        print(f"pinocchio_urdf.py: {results} has no states", file=sys.stderr)
        sys.exit(1)
    worst = {"M": 0.0, "tau": 0.0, "Ga": 0.0}
    flipped = {"tau": 0.0, "Ga": 0.0}
    for n, s in enumerate(rows):
        pin_values = pinocchio_values(model, data, s, 1.0)
        for name in worst:
            e = rel(s[name], pin_values[name])
            if not e <= TOL:
                print(
                    f"pinocchio_urdf.py: DISAGREEMENT at state {n} (q = {s['q']}, v = {s['v']}, a = {s['a']}, "
                    f"field = {s['field']}): {name} relative difference {e:.3g} > {TOL:.0e}\n"
                    f"pinocchio:\n{pin_values[name]}\nlagrangen:\n{s[name]}",
                    file=sys.stderr,
                )
                sys.exit(1)
            worst[name] = max(worst[name], e)
        wrong = pinocchio_values(model, data, s, -1.0)
        for name in flipped:
            flipped[name] = max(flipped[name], rel(s[name], wrong[name]))

    print(f"result version {pin.__version__}")
    print(f"result joints {','.join(names)}")
    print(f"result joint_types {', '.join(j.shortname() for j in list(model.joints)[1:])}")
    print(f"result states {len(rows)}")
    print(f"result err_M {worst['M']:.3g}")
    print(f"result err_tau {worst['tau']:.3g}")
    print(f"result err_G {worst['Ga']:.3g}")
    print(f"result err_max {max(worst.values()):.3g}")
    print(f"result tol {TOL:.0e}")
    print(f"result flipped_tau {flipped['tau']:.3g}")
    print(f"result flipped_G {flipped['Ga']:.3g}")


if __name__ == "__main__":
    main()
