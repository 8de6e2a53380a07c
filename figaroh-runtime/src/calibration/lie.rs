//! The few rotation and rigid-transform maps calibration needs (f64 only):
//! roll-pitch-yaw as Pinocchio's `rpy` module, the SO(3) exponential and logarithm
//! and their right Jacobians.

use figaroh_codegen::spatial::{rpy_to_matrix, Mat3, Se3, Vec3};

/// `[w]x`.
pub(crate) fn skew(w: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
}

fn mat_add(a: [[f64; 3]; 3], b: [[f64; 3]; 3], sa: f64, sb: f64) -> [[f64; 3]; 3] {
    let mut o = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            o[i][j] = sa * a[i][j] + sb * b[i][j];
        }
    }
    o
}

fn mat_mul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    (Mat3(a) * Mat3(b)).0
}

const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation vector -> rotation matrix (Rodrigues).
pub fn exp3(w: [f64; 3]) -> [[f64; 3]; 3] {
    let th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let th = th2.sqrt();
    let (a, b) = if th < 1e-6 {
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0)
    } else {
        (th.sin() / th, (1.0 - th.cos()) / th2)
    };
    let k = skew(w);
    mat_add(mat_add(I3, k, 1.0, a), mat_mul(k, k), 1.0, b)
}

/// Rotation matrix -> rotation vector (angle in `[0, pi]`).
pub(crate) fn log3(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let tr = r[0][0] + r[1][1] + r[2][2];
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    // atan2 keeps the angle accurate near 0 and pi (acos does not).
    let s2 = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let th = s2.atan2((tr - 1.0) / 2.0);
    if th < 1e-6 {
        // sin(th)/th ~ 1 - th^2/6
        let s = 0.5 * (1.0 + th * th / 6.0);
        return v.map(|x| s * x);
    }
    if std::f64::consts::PI - th < 1e-6 {
        // Near a half turn: the axis from the symmetric part, R = 2 u u^T - I.
        let d = [r[0][0], r[1][1], r[2][2]];
        let k = (0..3)
            .max_by(|&a, &b| d[a].partial_cmp(&d[b]).unwrap())
            .unwrap();
        let mut u = [0.0; 3];
        u[k] = ((d[k] + 1.0) / 2.0).max(0.0).sqrt();
        for i in 0..3 {
            if i != k {
                u[i] = (r[i][k] + r[k][i]) / (4.0 * u[k]);
            }
        }
        // Sign from the antisymmetric part (well defined except exactly at pi).
        let sgn = if u[0] * v[0] + u[1] * v[1] + u[2] * v[2] < 0.0 {
            -1.0
        } else {
            1.0
        };
        return u.map(|x| sgn * th * x);
    }
    let s = th / (2.0 * th.sin());
    v.map(|x| s * x)
}

/// Right Jacobian of SO(3): `exp3(w + dw) = exp3(w) exp3(Jr(w) dw)` to first order.
pub(crate) fn right_jacobian(w: [f64; 3]) -> [[f64; 3]; 3] {
    let th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let th = th2.sqrt();
    let (a, b) = if th < 1e-5 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    let k = skew(w);
    mat_add(mat_add(I3, k, 1.0, -a), mat_mul(k, k), 1.0, b)
}

/// Inverse of the right Jacobian: `log3(R exp3(dw)) = log3(R) + Jr^-1(log3 R) dw`.
pub(crate) fn right_jacobian_inv(w: [f64; 3]) -> [[f64; 3]; 3] {
    let th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let th = th2.sqrt();
    let c = if th < 1e-5 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        1.0 / th2 - (1.0 + th.cos()) / (2.0 * th * th.sin())
    };
    let k = skew(w);
    mat_add(mat_add(I3, k, 1.0, 0.5), mat_mul(k, k), 1.0, c)
}

/// Pinocchio's `rpy.matrixToRpy`: `[roll, pitch, yaw]` with `R = Rz(yaw) Ry(pitch)
/// Rx(roll)`, pitch in `[-pi/2, pi/2]`.
pub fn matrix_to_rpy(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
    let pitch = (-r[2][0]).atan2(m);
    if m < 1e-12 {
        // Gimbal lock: put everything in yaw.
        let yaw = (-r[0][1]).atan2(r[1][1]);
        return [0.0, pitch, yaw];
    }
    let yaw = r[1][0].atan2(r[0][0]);
    let roll = r[2][1].atan2(r[2][2]);
    [roll, pitch, yaw]
}

/// `SE3(rpy(x[3..6]), x[0..3])`: a pose as `[x y z roll pitch yaw]` (FIGAROH's
/// `cartesian_to_SE3`).
pub(crate) fn pose_from_xyz_rpy(x: &[f64; 6]) -> Se3<f64> {
    Se3 {
        rot: Mat3(rpy_to_matrix([x[3], x[4], x[5]])),
        trans: Vec3([x[0], x[1], x[2]]),
    }
}

/// The inverse of `pose_from_xyz_rpy`.
pub fn xyz_rpy_of(m: &Se3<f64>) -> [f64; 6] {
    let rpy = matrix_to_rpy(&m.rot.0);
    [
        m.trans.0[0],
        m.trans.0[1],
        m.trans.0[2],
        rpy[0],
        rpy[1],
        rpy[2],
    ]
}

/// For a pose `SE3(rpy(x[3..6]), x[0..3])`, the local twists `[v; w]` (in the pose's own
/// frame) produced by a unit change of each of the 6 numbers: column `c` of the
/// returned 6x6 matrix (row-major) is `log6(M(x)^-1 M(x + e_c))` to first order.
pub(crate) fn xyz_rpy_local_jacobian(x: &[f64; 6]) -> [[f64; 6]; 6] {
    let r = rpy_to_matrix([x[3], x[4], x[5]]);
    let mut j = [[0.0; 6]; 6];
    // translation: v = R^T dt
    for i in 0..3 {
        for c in 0..3 {
            j[i][c] = r[c][i];
        }
    }
    // R = Rz(y) Ry(p) Rx(r): d/droll -> e_x; d/dpitch -> Rx(r)^T e_y; d/dyaw -> R^T e_z.
    let (sr, cr) = x[3].sin_cos();
    let w_roll = [1.0, 0.0, 0.0];
    let w_pitch = [0.0, cr, -sr];
    let w_yaw = [r[2][0], r[2][1], r[2][2]];
    for i in 0..3 {
        j[3 + i][3] = w_roll[i];
        j[3 + i][4] = w_pitch[i];
        j[3 + i][5] = w_yaw[i];
    }
    j
}

/// `m * [v; w]` for a 6x6 row-major matrix and a 6-vector.
pub(crate) fn mul6(m: &[[f64; 6]; 6], x: &[f64; 6]) -> [f64; 6] {
    let mut o = [0.0; 6];
    for i in 0..6 {
        o[i] = (0..6).map(|k| m[i][k] * x[k]).sum();
    }
    o
}

/// 3x3 matrix times 3-vector.
pub(crate) fn mul3(m: &[[f64; 3]; 3], x: &[f64; 3]) -> [f64; 3] {
    Mat3(*m).mul_vec(&Vec3(*x)).0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3], tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    #[test]
    fn exp_log_round_trip_including_near_pi() {
        for w in [
            [0.3, -0.2, 1.1],
            [1e-9, 2e-9, -1e-9],
            [0.0, 0.0, std::f64::consts::PI - 1e-9],
            [2.0, 1.0, -0.5],
        ] {
            let r = exp3(w);
            let back = log3(&r);
            assert!(close(&exp3(back), &r, 1e-12), "{w:?} -> {back:?}");
        }
    }

    #[test]
    fn right_jacobians_match_finite_differences() {
        let w = [0.4, -0.7, 0.2];
        let jr = right_jacobian(w);
        let jri = right_jacobian_inv(w);
        let r = exp3(w);
        let rt = Mat3(r).transpose().0;
        let h = 1e-6;
        for c in 0..3 {
            let mut wp = w;
            wp[c] += h;
            let mut wm = w;
            wm[c] -= h;
            // log3(R^T exp3(w + h e_c)) / h -> Jr e_c
            let dp = log3(&mat_mul(rt, exp3(wp)));
            let dm = log3(&mat_mul(rt, exp3(wm)));
            for i in 0..3 {
                assert!(((dp[i] - dm[i]) / (2.0 * h) - jr[i][c]).abs() < 1e-8);
            }
            // log3(R exp3(h e_c)) -> w + Jr^-1 e_c h
            let mut e = [0.0; 3];
            e[c] = h;
            let lp = log3(&mat_mul(r, exp3(e)));
            e[c] = -h;
            let lm = log3(&mat_mul(r, exp3(e)));
            for i in 0..3 {
                assert!(((lp[i] - lm[i]) / (2.0 * h) - jri[i][c]).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn rpy_round_trip_and_local_jacobian() {
        let x = [0.1, -0.3, 0.7, 0.4, -1.2, 2.5];
        let m = pose_from_xyz_rpy(&x);
        let back = xyz_rpy_of(&m);
        for i in 0..6 {
            assert!((back[i] - x[i]).abs() < 1e-12);
        }
        let j = xyz_rpy_local_jacobian(&x);
        let h = 1e-6;
        for c in 0..6 {
            let mut xp = x;
            xp[c] += h;
            let d = m.inverse() * pose_from_xyz_rpy(&xp);
            let w = log3(&d.rot.0);
            for i in 0..3 {
                assert!((d.trans.0[i] / h - j[i][c]).abs() < 1e-5);
                assert!((w[i] / h - j[3 + i][c]).abs() < 1e-5);
            }
        }
    }
}
