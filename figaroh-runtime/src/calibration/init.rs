//! Starting values of the frame parameters, in closed form where the data allow.
//!
//! With nominal joints, a marker at posture `i` is `P_i = R_b (p_i + R_i t_k) + t_b`
//! (and `R_meas_i = R_b R_i R_tip` when the orientation is measured), `(R_i, p_i)`
//! being the nominal tool placement in the base frame. Rotations come from Kabsch's
//! method (points) or the chordal mean (orientations), alternated with a linear least
//! squares solve of the translations. For plane contacts the plane is fitted to the
//! nominal points.

use super::config::MeasurementKind;
use super::data::Posture;
use super::lie::{matrix_to_rpy, pose_from_xyz_rpy};
use super::model::{CalibModel, Group};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn m3(a: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| a[i][j])
}

fn to_arr(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// The rotation closest to `m` (Frobenius).
fn project_rotation(m: &Matrix3<f64>) -> Matrix3<f64> {
    // nalgebra's SVD does not end on non-finite entries (a measurement of 1e308): the
    // identity then, and the fit reports the non-finite residuals.
    if !m.iter().all(|x| x.is_finite()) {
        return Matrix3::identity();
    }
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (u * vt).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt
}

/// Writes starting values into `theta` (all parameters): base and tip frames, plane.
/// Returns a one-line description of what was used.
pub(crate) fn initial_guess(
    cm: &mut CalibModel,
    postures: &[Posture],
    base_pose: [f64; 6],
    tip_pose: [f64; 6],
    theta: &mut [f64],
) -> String {
    let set = |cm: &CalibModel, theta: &mut [f64], g: Group, v: &[f64]| {
        if let Some(s) = cm.group_start(g) {
            for (c, x) in v.iter().enumerate() {
                if s + c < cm.params.len() && cm.params[s + c].group == g {
                    theta[s + c] = *x;
                }
            }
        }
    };
    set(cm, theta, Group::Base, &base_pose);
    for k in 0..cm.masks.len() {
        set(cm, theta, Group::Tip(k), &tip_pose);
    }
    // Nominal tool placements (joint parameters zero).
    let nominal_theta: Vec<f64> = theta
        .iter()
        .zip(&cm.params)
        .map(|(x, p)| {
            if matches!(p.group, Group::Joint(_)) {
                0.0
            } else {
                *x
            }
        })
        .collect();
    let mut probe = nominal_theta.clone();
    // Tool placement in the base frame: evaluate with identity base and tip.
    for p in probe.iter_mut().zip(&cm.params) {
        if matches!(p.1.group, Group::Base | Group::Tip(_)) {
            *p.0 = 0.0;
        }
    }
    let ev = cm.evaluate(&probe, postures, false);
    let tool: Vec<(Matrix3<f64>, Vector3<f64>)> = ev
        .poses
        .iter()
        .map(|p| (m3(&p[0].rot.0), Vector3::from(p[0].trans.0)))
        .collect();
    let n = postures.len();
    match cm.measurement {
        MeasurementKind::Plane => {
            let tip = pose_from_xyz_rpy(&tip_pose);
            let pts: Vec<Vector3<f64>> = tool
                .iter()
                .map(|(r, p)| p + r * Vector3::from(tip.trans.0))
                .collect();
            let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p) / n as f64;
            let mut a = DMatrix::zeros(n, 3);
            for (i, p) in pts.iter().enumerate() {
                for j in 0..3 {
                    a[(i, j)] = p[j] - c[j];
                }
            }
            if !a.iter().all(|x| x.is_finite()) {
                // nalgebra's SVD does not end on non-finite entries; the fit reports them.
                return "nominal plane (the contact points are not finite)".into();
            }
            let svd = a.svd(false, true);
            let vt = svd.v_t.unwrap();
            let k = (0..svd.singular_values.len())
                .min_by(|&x, &y| {
                    svd.singular_values[x]
                        .partial_cmp(&svd.singular_values[y])
                        .unwrap()
                })
                .unwrap();
            let mut nrm = Vector3::new(vt[(k, 0)], vt[(k, 1)], vt[(k, 2)]);
            if nrm[2] < 0.0 {
                nrm = -nrm;
            }
            // R0 maps e_z to the fitted normal.
            let helper = if nrm[0].abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let ex = helper.cross(&nrm).normalize();
            let ey = nrm.cross(&ex);
            let r0 = Matrix3::from_columns(&[ex, ey, nrm]);
            cm.plane_frame = to_arr(&r0);
            set(cm, theta, Group::Plane, &[0.0, 0.0, nrm.dot(&c)]);
            "plane fitted to the nominal contact points".into()
        }
        MeasurementKind::Pose => {
            let all_pos = cm.masks.iter().all(|m| m[0] && m[1] && m[2]);
            if !all_pos || postures.is_empty() {
                return "base_pose / tip_pose (closed form needs x, y, z of every marker)".into();
            }
            let orient = cm.masks.len() == 1 && cm.masks[0].iter().all(|&b| b);
            let meas: Vec<Vec<Vector3<f64>>> = postures
                .iter()
                .map(|p| {
                    p.measured
                        .iter()
                        .map(|m| Vector3::new(m[0], m[1], m[2]))
                        .collect()
                })
                .collect();
            let r_meas: Vec<Matrix3<f64>> = if orient {
                postures
                    .iter()
                    .map(|p| {
                        let m = p.measured[0];
                        m3(&pose_from_xyz_rpy(&[0.0, 0.0, 0.0, m[3], m[4], m[5]]).rot.0)
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let nk = cm.masks.len();
            let mut rb = Matrix3::identity();
            let mut rt = Matrix3::identity();
            let mut tb = Vector3::zeros();
            let mut tt = vec![Vector3::zeros(); nk];
            for _ in 0..30 {
                if orient {
                    let s = (0..n).fold(Matrix3::zeros(), |a, i| {
                        a + r_meas[i] * (tool[i].0 * rt).transpose()
                    });
                    rb = project_rotation(&s);
                    let s = (0..n).fold(Matrix3::zeros(), |a, i| {
                        a + (rb * tool[i].0).transpose() * r_meas[i]
                    });
                    rt = project_rotation(&s);
                } else {
                    // Kabsch on the points p_i + R_i t_k against the measurements.
                    let src: Vec<Vector3<f64>> = (0..n)
                        .flat_map(|i| (0..nk).map(move |k| (i, k)))
                        .map(|(i, k)| tool[i].1 + tool[i].0 * tt[k])
                        .collect();
                    let dst: Vec<Vector3<f64>> = (0..n)
                        .flat_map(|i| (0..nk).map(move |k| (i, k)))
                        .map(|(i, k)| meas[i][k])
                        .collect();
                    let cs = src.iter().fold(Vector3::zeros(), |a, p| a + p) / src.len() as f64;
                    let cd = dst.iter().fold(Vector3::zeros(), |a, p| a + p) / dst.len() as f64;
                    let h = src.iter().zip(&dst).fold(Matrix3::zeros(), |a, (s, d)| {
                        a + (d - cd) * (s - cs).transpose()
                    });
                    rb = project_rotation(&h);
                }
                // Linear solve: P_ik - R_b p_i = R_b R_i t_k + t_b.
                let nu = 3 * nk + 3;
                let mut a = DMatrix::zeros(3 * n * nk, nu);
                let mut b = DVector::zeros(3 * n * nk);
                for i in 0..n {
                    let rr = rb * tool[i].0;
                    let rhs0 = rb * tool[i].1;
                    for k in 0..nk {
                        let r0 = 3 * (i * nk + k);
                        for x in 0..3 {
                            for y in 0..3 {
                                a[(r0 + x, 3 * k + y)] = rr[(x, y)];
                            }
                            a[(r0 + x, 3 * nk + x)] = 1.0;
                            b[r0 + x] = meas[i][k][x] - rhs0[x];
                        }
                    }
                }
                let finite = a.iter().chain(b.iter()).all(|x| x.is_finite());
                let sol = if finite {
                    a.svd(true, true)
                        .solve(&b, 1e-12)
                        .unwrap_or_else(|_| DVector::zeros(nu))
                } else {
                    DVector::zeros(nu)
                };
                for (k, t) in tt.iter_mut().enumerate() {
                    *t = Vector3::new(sol[3 * k], sol[3 * k + 1], sol[3 * k + 2]);
                }
                tb = Vector3::new(sol[3 * nk], sol[3 * nk + 1], sol[3 * nk + 2]);
            }
            let rpy_b = matrix_to_rpy(&to_arr(&rb));
            set(
                cm,
                theta,
                Group::Base,
                &[tb[0], tb[1], tb[2], rpy_b[0], rpy_b[1], rpy_b[2]],
            );
            let rpy_t = if orient {
                matrix_to_rpy(&to_arr(&rt))
            } else {
                [tip_pose[3], tip_pose[4], tip_pose[5]]
            };
            for (k, t) in tt.iter().enumerate() {
                set(
                    cm,
                    theta,
                    Group::Tip(k),
                    &[t[0], t[1], t[2], rpy_t[0], rpy_t[1], rpy_t[2]],
                );
            }
            if orient {
                "closed form: chordal mean of orientations, then least-squares translations".into()
            } else {
                "closed form: Kabsch rotation of the points, then least-squares translations".into()
            }
        }
    }
}
