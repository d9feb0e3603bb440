//! The 3-D geometry of the URDF's frames that the projection needs: vectors and
//! rotations, URDF's roll-pitch-yaw, an inertia tensor turned into another frame,
//! the plane's axes, and the names of unit axes that messages and descriptions use.

use super::options::Plane;

/// A vector of the URDF's frame.
pub(super) type Vec3 = [f64; 3];

/// A 3×3 matrix, by rows.
pub(super) type Mat3 = [[f64; 3]; 3];

/// Geometric tolerance for "in the plane" and "along the normal" (lengths in m,
/// unit vectors): far below any CAD export's precision, far above rounding.
pub(super) const EPS: f64 = 1e-9;

/// The projection's axes: in-plane `u`, `v` (the model's x and y) and the normal `n = u × v`.
pub(super) struct Axes {
    pub(super) u: Vec3,
    pub(super) v: Vec3,
    pub(super) n: Vec3,
    /// The URDF's letters for `u` and `v`.
    pub(super) letters: [char; 2],
}

impl Axes {
    /// The axes of a URDF plane.
    pub(super) fn of(plane: Plane) -> Axes {
        let (u, v, letters) = match plane {
            Plane::Xz => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], ['x', 'z']),
            Plane::Yz => ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], ['y', 'z']),
            Plane::Xy => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], ['x', 'y']),
        };
        Axes {
            u,
            v,
            n: cross(u, v),
            letters,
        }
    }

    /// `u` and `v`, the in-plane axes, in the model's order (x, y).
    pub(super) fn in_plane(&self) -> [Vec3; 2] {
        [self.u, self.v]
    }
}

pub(super) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `m v`.
pub(super) fn apply(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// URDF's `rpy`: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(super) fn rpy_matrix([r, p, y]: Vec3) -> Mat3 {
    let (cr, sr, cp, sp, cy, sy) = (r.cos(), r.sin(), p.cos(), p.sin(), y.cos(), y.sin());
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The symmetric tensor of URDF's `<inertia>` entries `ixx ixy ixz iyy iyz izz`.
pub(super) fn inertia_tensor([ixx, ixy, ixz, iyy, iyz, izz]: [f64; 6]) -> Mat3 {
    [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
}

/// `R I Rᵀ`: a tensor given in a frame turned by `R`, in the outer frame.
pub(super) fn turn_tensor(r: &Mat3, tensor: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (a, row) in out.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x = (0..3)
                .map(|i| {
                    (0..3)
                        .map(|j| r[a][i] * tensor[i][j] * r[b][j])
                        .sum::<f64>()
                })
                .sum();
        }
    }
    out
}

/// The index (0, 1, 2 for x, y, z) of a unit axis.
pub(super) fn axis_index(v: Vec3) -> usize {
    (0..3)
        .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
        .unwrap_or(0)
}

/// `+y`, `-y`, … for a unit axis.
pub(super) fn axis_name(v: Vec3) -> String {
    let i = axis_index(v);
    format!(
        "{}{}",
        if v[i] < 0.0 { "-" } else { "+" },
        ['x', 'y', 'z'][i]
    )
}

/// The URDF entry name of `i<a><b>` for two axes (each ± a unit vector).
pub(super) fn entry_name(a: Vec3, b: Vec3) -> String {
    let letter = |v: Vec3| ['x', 'y', 'z'][axis_index(v)];
    let mut pair = [letter(a), letter(b)];
    pair.sort();
    pair.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < 1e-12))
    }

    #[test]
    fn rpy_is_yaw_after_pitch_after_roll() {
        let (c, s) = (0.3_f64.cos(), 0.3_f64.sin());
        let rz = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        assert!(close(&rpy_matrix([0.0, 0.0, 0.3]), &rz));
        // Pitch a quarter turn, then yaw a quarter turn: x goes to −z, then stays.
        let r = rpy_matrix([
            0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_2,
        ]);
        let x = apply(&r, [1.0, 0.0, 0.0]);
        assert!((x[2] + 1.0).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn a_tensor_turned_about_z_keeps_izz_and_swaps_ixx_and_iyy() {
        let t = inertia_tensor([1.0, 0.0, 0.0, 2.0, 0.0, 3.0]);
        let quarter = rpy_matrix([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let turned = turn_tensor(&quarter, &t);
        assert!(close(
            &turned,
            &inertia_tensor([2.0, 0.0, 0.0, 1.0, 0.0, 3.0])
        ));
    }

    #[test]
    fn axes_are_right_handed_and_named() {
        let xz = Axes::of(Plane::Xz);
        assert_eq!(xz.n, [0.0, -1.0, 0.0]);
        assert_eq!(axis_name(xz.n), "-y");
        assert_eq!(axis_name(Axes::of(Plane::Yz).n), "+x");
        assert_eq!(axis_name(Axes::of(Plane::Xy).n), "+z");
        assert_eq!(entry_name(xz.u, xz.n), "xy");
        assert_eq!(entry_name(xz.n, xz.n), "yy");
        assert_eq!(entry_name([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]), "xz");
    }
}
