"""The five-bar leg in MuJoCo (a third party), its loop a stiff soft constraint.

Usage: python mujoco_loops.py ROOT STATES LAGRANGEN

STATES: sympy_loops.py's states_five_bar_leg_u0.txt (q, qd, qdd, u = 0, a per line);
LAGRANGEN: what loops_harness wrote at those states from generated/include/five_bar_leg.h
(`value STATE FUNCTION V...`): its closure (phi2, phi3) and forward_dynamics qdd.

The MJCF, built here from model/five_bar_leg.toml's values: the model's plane (x
forwards, y up) is MuJoCo's x-z plane (z up), and every joint is a hinge about -y, so
that a positive joint angle turns a link counter-clockwise as seen in the model's
pictures (a link along local +z at angle theta points along (-sin theta, 0, cos theta),
the model's e(theta)). Bodies: rear_thigh (hinge phi1 at (-l5/2, 0, 0)), its child
rear_shank (hinge at the knee, (0, 0, l1) in the thigh's frame; its angle is
phi2 - phi1), the wheel a welded child at the rear shank's end; front_thigh (hinge phi4
at (l5/2, 0, 0)) and its child front_shank (phi3 - phi4). Each `inertial` has the model's
mass at its centre of mass on the link's axis and diaginertia (I, I, I): only the
moment about y, the hinges' axis, enters (the wheel: 1e-12, the model has it a point
mass). The loop: `equality connect` of the sites at the two shank ends, solref
(TIMECONST, 1), solimp (D, D, 0.001); contacts disabled; gravity (-a1, 0, -a2) for the
model's field (a1, a2), V = sum m (a1 x + a2 y).

Per state: qpos = (phi1, phi2 - phi1, phi4, phi3 - phi4) with lagrangen's closure, qvel
on the constraint's velocity manifold from MuJoCo's own constraint Jacobian efc_J
(the dependent joints' rates by least squares from J_dep v_dep = -J_ind qd), u = 0 (no
qfrc_applied), then mj_forward; its qacc of the thigh joints against lagrangen's
forward_dynamics qdd, relative to max(1, |qdd|). MuJoCo's constraint is soft: at the
stiffest impedance it allows, D = 0.9999, it gives the constraint force of a regularised
problem, off by about 1 - D relative, so agreement is only to ~1e-3; the same with
D = 0.999 shows the difference growing tenfold (it is the softness, not the model). With
the gravity's sign flipped the difference is order one (the comparison can fail); the
step fails above SANITY (a wrong mapping of conventions gives order one).

Prints `result KEY VALUE` lines that xtask/src/bench/loops/ reads; when mujoco does not
import, `result unavailable REASON` and exits 0.
"""

import os
import sys
import tomllib

try:
    import mujoco
    import numpy as np
except ImportError as e:
    print(f"result unavailable import failed: {e}")
    sys.exit(0)

TIMECONST = 2e-4
TIMESTEP = 1e-4
STIFF = 0.9999
SOFTER = 0.999
SANITY = 5e-2


def mjcf(P, d):
    def inertial(pos, m, inertia):
        return f'<inertial pos="0 0 {pos!r}" mass="{m!r}" diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>'

    return f"""<mujoco model="five_bar_leg">
  <option timestep="{TIMESTEP!r}" integrator="Euler" solver="Newton" iterations="1000" tolerance="1e-15">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="rear_thigh" pos="{-P['l5'] / 2!r} 0 0">
      <joint name="phi1" type="hinge" axis="0 -1 0"/>
      {inertial(P['x1c'], P['m1'], P['I1'])}
      <body name="rear_shank" pos="0 0 {P['l1']!r}">
        <joint name="rear_knee" type="hinge" axis="0 -1 0"/>
        {inertial(P['x2c'], P['m2'], P['I2'])}
        <site name="rear_end" pos="0 0 {P['l2']!r}"/>
        <body name="wheel" pos="0 0 {P['l2']!r}">
          {inertial(0.0, P['mw'], 1e-12)}
        </body>
      </body>
    </body>
    <body name="front_thigh" pos="{P['l5'] / 2!r} 0 0">
      <joint name="phi4" type="hinge" axis="0 -1 0"/>
      {inertial(P['x4c'], P['m4'], P['I4'])}
      <body name="front_shank" pos="0 0 {P['l4']!r}">
        <joint name="front_knee" type="hinge" axis="0 -1 0"/>
        {inertial(P['x3c'], P['m3'], P['I3'])}
        <site name="front_end" pos="0 0 {P['l3']!r}"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="rear_end" site2="front_end" solref="{TIMECONST!r} 1" solimp="{d!r} {d!r} 0.001"/>
  </equality>
</mujoco>
"""


def read_values(path):
    values = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if w and w[0] == "value":
                values[(int(w[1]), w[2])] = np.array([float(x) for x in w[3:]])
    return values


def worst(model, data, states, lg, flip=False):
    """Largest relative difference of qacc (thigh joints) from lagrangen's qdd, and the
    largest constraint violation |efc_pos| and velocity |efc_vel| at the states."""
    err = 0.0
    pos = 0.0
    vel = 0.0
    for i, s in enumerate(states):
        q, qd, a = s[0:2], s[2:4], s[8:10]
        dep = lg[(i, "closure")]
        ref = lg[(i, "forward_dynamics")]
        sign = -1.0 if flip else 1.0
        model.opt.gravity[:] = [-a[0] * sign, 0.0, -a[1] * sign]
        data.qpos[:] = [q[0], dep[0] - q[0], q[1], dep[1] - q[1]]
        data.qvel[:] = 0.0
        data.qfrc_applied[:] = 0.0
        mujoco.mj_forward(model, data)
        jac = np.array(data.efc_J).reshape(data.nefc, model.nv)
        v_dep = -np.linalg.lstsq(jac[:, [1, 3]], jac[:, [0, 2]] @ qd, rcond=None)[0]
        data.qvel[:] = [qd[0], v_dep[0], qd[1], v_dep[1]]
        mujoco.mj_forward(model, data)
        qacc = np.array(data.qacc)[[0, 2]]
        err = max(err, float(np.max(np.abs(qacc - ref) / np.maximum(1.0, np.abs(ref)))))
        pos = max(pos, float(np.max(np.abs(data.efc_pos))))
        vel = max(vel, float(np.max(np.abs(data.efc_vel))))
    return err, pos, vel


def main():
    root, states_path, lg_path = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(os.path.join(root, "model", "five_bar_leg.toml"), "rb") as f:
        P = {k: float(v["value"]) for k, v in tomllib.load(f)["parameters"].items()}
    with open(states_path) as f:
        states = [np.array([float(x) for x in line.split()]) for line in f if line.strip()]
    if any(np.any(s[6:8] != 0.0) for s in states):
        raise SystemExit(f"mujoco_loops.py: {states_path}: u is not zero")
    lg = read_values(lg_path)
    results = {}
    for label, d in (("stiff", STIFF), ("softer", SOFTER)):
        model = mujoco.MjModel.from_xml_string(mjcf(P, d))
        data = mujoco.MjData(model)
        results[label] = worst(model, data, states, lg)
        if label == "stiff":
            results["flipped"] = worst(model, data, states, lg, flip=True)
            nv, neq = model.nv, model.neq
    err, pos, vel = results["stiff"]
    print(f"result version {mujoco.__version__}")
    print(f"result states {len(states)}")
    print(f"result nv {nv}")
    print(f"result neq {neq}")
    print(f"result timeconst {TIMECONST:g}")
    print(f"result timestep {TIMESTEP:g}")
    print(f"result d_stiff {STIFF:g}")
    print(f"result d_softer {SOFTER:g}")
    print(f"result err_stiff {err:.3g}")
    print(f"result err_softer {results['softer'][0]:.3g}")
    print(f"result err_flipped {results['flipped'][0]:.3g}")
    print(f"result efc_pos {pos:.3g}")
    print(f"result efc_vel {vel:.3g}")
    print(f"result sanity {SANITY:g}")
    if not err <= SANITY:
        print(
            f"mujoco_loops.py: MuJoCo's qacc differs from lagrangen's qdd by {err:.3g} relative, more than "
            f"{SANITY:g}: a convention is mapped wrongly",
            file=sys.stderr,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
