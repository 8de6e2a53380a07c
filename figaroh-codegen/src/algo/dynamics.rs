//! The quantities a controller calls, from the recursive Newton-Euler algorithm itself
//! (issue 17, first part; no second hand-written algorithm): gravity `g(q) = rnea(q, 0,
//! 0)`, the nonlinear effects `h(q, v) = rnea(q, v, 0)` (Coriolis, centrifugal and
//! gravity), the joint-space inertia matrix `M(q)` by the composite-rigid-body algorithm, and forward dynamics
//! `a = M^-1 (tau - h)` (Cholesky). The Coriolis matrix and the frame Jacobian come from
//! the same forward pass and support columns as the regressor. Generic over [`Scalar`]
//! like the rest of `algo`, so that they can be traced; the Cholesky solve is `f64` only.

use super::rnea::inertia_mul;
use super::{
    check_frame, check_len, check_workspace, forward_pass, joint_placements, rnea_into,
    support_columns, Workspace,
};
use crate::model::{project, Axis, JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::{Force, Mat3, Motion, Se3, Vec3};

/// `g(q)`: the torques that hold the robot still at `q` under standard gravity (dim
/// `model.nv`, overwritten). `params`: every body's 10 standard parameters.
pub fn gravity_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    out: &mut [S],
) {
    nonlinear_effects_into(model, ws, params, q, &vec![S::zero(); model.nv], out);
}

/// `h(q, v) = C(q, v) v + g(q)` (dim `model.nv`, overwritten).
pub fn nonlinear_effects_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    out: &mut [S],
) {
    let z = vec![S::zero(); model.nv];
    rnea_into(model, ws, params, q, v, &z, super::GRAVITY, out);
}

/// `M(q)`, row-major `nv x nv` into `out` (overwritten); symmetric. The
/// composite-rigid-body algorithm: each body's composite inertia (its subtree's, in its
/// frame, by [`inertia_to_parent`]), `F = Ic_i S` for its joint's columns, carried up
/// to the root with a dot product per supporting column. Overwrites `ws.li_m_i`.
pub fn mass_matrix_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    out: &mut [S],
) {
    const F: &str = "mass_matrix_into";
    let n = model.nv;
    check_body_args(F, model, ws, params, q);
    check_len(F, "out", out.len(), "model.nv^2", n * n);
    joint_placements(model, ws, q);
    let mut ic: Vec<[S; 10]> = (0..model.joints.len())
        .map(|j| std::array::from_fn(|k| params[10 * j + k]))
        .collect();
    for i in (0..model.joints.len()).rev() {
        let joint = &model.joints[i];
        for d in 0..joint.nv() {
            let mut f = inertia_mul(&ic[i], &column(joint, d));
            let r = joint.idx_v + d;
            // Up the chain: joint i's own columns, then every ancestor's.
            let mut j = i;
            loop {
                let jj = &model.joints[j];
                for e in 0..jj.nv() {
                    let c = jj.idx_v + e;
                    let x = project(&jj.kind.subspace_column(e), &f);
                    out[c * n + r] = x;
                    out[r * n + c] = x;
                }
                match jj.parent {
                    Some(p) => {
                        f = ws.li_m_i[j].act_force(&f);
                        j = p;
                    }
                    None => break,
                }
            }
        }
        if let Some(p) = joint.parent {
            carry_to_parent(&mut ic, i, p, &ws.li_m_i[i]);
        }
    }
}

/// `c[p] += c[i]` expressed in the parent's frame (`m = p_m_i`): a subtree composite of
/// the 10-parameter form carried up one joint.
fn carry_to_parent<S: Scalar>(c: &mut [[S; 10]], i: usize, p: usize, m: &Se3<S>) {
    let up = inertia_to_parent(&c[i], m);
    for (x, u) in c[p].iter_mut().zip(up) {
        *x = *x + u;
    }
}

/// A revolute joint's rotation about coordinate axis `k`, where the joint's fixed
/// placement turns axes into axes (its rotation a signed permutation, to 1e-14: most
/// URDFs), so that a symmetric quantity carried through the joint can be turned by the
/// joint alone (a few operations on the `(a, b)` plane, `a = k + 1`, `b = k + 2` mod 3)
/// and then moved by a transform of constants. The rotation's matrix has `c`, `-s` in
/// row `a` and `s`, `c` in row `b` (columns `a`, `b`), as `Axis::rotation` builds it;
/// `c2 = c^2 - s^2` and `s2 = 2 s c` are shared by everything turned through the joint.
/// Exact either way: only the operation count depends on the choice.
///
/// Used for the articulated-body inertia of [`aba_into`] (with its symmetric halves:
/// TALOS's forward dynamics 22 214 -> 16 799 operations). The 10-parameter composites of
/// the mass and Coriolis matrices were measured turned the same way and not kept: 1.7%
/// and 1.2% fewer operations on TALOS, but 1.02-1.04x the time on the UR10 and Panda
/// mass matrices with the default target, and TALOS's Coriolis matrix 1.03-1.06x
/// (`tools/bench/ab.sh`, 2026-12-18; the turn adds a step to each chain).
struct Turn<S> {
    k: usize,
    a: usize,
    b: usize,
    s: S,
    c: S,
    c2: S,
    s2: S,
}

impl<S: Scalar> Turn<S> {
    /// The turn of `joint`, whose own motion at `q` is `x_j`; `None` for another kind of
    /// joint or placement.
    fn of(joint: &crate::model::Joint, x_j: &Se3<S>) -> Option<Self> {
        let k = match joint.kind {
            JointKind::Revolute(Axis::Aligned { index, .. })
            | JointKind::RevoluteUnbounded(Axis::Aligned { index, .. }) => index,
            _ => return None,
        };
        let signed_permutation = joint
            .placement
            .rot
            .0
            .iter()
            .flatten()
            .all(|&x| x.abs() < 1e-14 || (x.abs() - 1.0).abs() < 1e-14);
        if !signed_permutation {
            return None;
        }
        Some(Turn::about(k, x_j))
    }

    /// The turn about coordinate axis `k` of the rotation-only `x_j`.
    fn about(k: usize, x_j: &Se3<S>) -> Self {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let r = &x_j.rot.0;
        let (s, c) = (r[b][a], r[a][a]);
        let sc = s * c;
        Turn {
            k,
            a,
            b,
            s,
            c,
            c2: c * c - s * s,
            s2: sc + sc,
        }
    }

    /// `(R x)_a`, `(R x)_b` for `x_a`, `x_b`.
    fn pair(&self, xa: S, xb: S) -> (S, S) {
        (self.c * xa - self.s * xb, self.s * xa + self.c * xb)
    }

    /// The entries `(aa, bb, ab, ak, bk)` of `R M R^T` for a symmetric `M` given by
    /// them (`kk` is unchanged), the plane's block by the double angle: `M'_aa =
    /// (Maa + Mbb)/2 + (Maa - Mbb)/2 c2 - Mab s2`, `M'_bb = (Maa + Mbb)/2 - ...`,
    /// `M'_ab = (Maa - Mbb)/2 s2 + Mab c2`: 18 operations where the matrix product
    /// takes 33.
    fn symmetric(&self, m: [S; 5]) -> [S; 5] {
        let [maa, mbb, mab, mak, mbk] = m;
        let half = S::from_f64(0.5);
        let hs = (maa + mbb) * half;
        let hd = (maa - mbb) * half;
        let t = hd * self.c2 - mab * self.s2;
        let (ak, bk) = self.pair(mak, mbk);
        [hs + t, hs - t, hd * self.s2 + mab * self.c2, ak, bk]
    }

    /// A symmetric 6 x 6 (motion to force, `[lin; ang]`) turned: `Q m Q^T` with `Q =
    /// diag(R, R)`; the two diagonal blocks as [`Turn::symmetric`], the off-diagonal one
    /// rows then columns, the lower triangle mirrored.
    fn mat6(&self, m: &Mat6<S>) -> Mat6<S> {
        let (a, b, k) = (self.a, self.b, self.k);
        let mut out = *m;
        for o in [0, 3] {
            // Each place in the upper triangle, which the mirroring below copies down.
            let places =
                [(a, a), (b, b), (a, b), (a, k), (b, k)].map(|(r, c)| (o + r.min(c), o + r.max(c)));
            let turned = self.symmetric(places.map(|(r, c)| m[r][c]));
            for ((r, c), y) in places.into_iter().zip(turned) {
                out[r][c] = y;
            }
        }
        // The block of rows 0..3, columns 3..6: rows a, b turned, then columns a, b.
        let mut rows = [[S::zero(); 3]; 3];
        for (c, col) in (3..6).enumerate() {
            rows[k][c] = m[k][col];
            (rows[a][c], rows[b][c]) = self.pair(m[a][col], m[b][col]);
        }
        for r in 0..3 {
            out[r][3 + k] = rows[r][k];
            (out[r][3 + a], out[r][3 + b]) = self.pair(rows[r][a], rows[r][b]);
        }
        for r in 0..6 {
            for c in 0..r {
                out[r][c] = out[c][r];
            }
        }
        out
    }
}

/// The standard parameters `p` (`[m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, about
/// the frame origin) of a body in frame `c`, expressed in frame `p` where `m = p_m_c`
/// places `c`: `h' = R h + m t`, `I' = R I R^T - [Rh]x [t]x - [t]x [Rh]x - m [t]x [t]x`.
fn inertia_to_parent<S: Scalar>(p: &[S; 10], m: &Se3<S>) -> [S; 10] {
    let r = &m.rot;
    let t = &m.trans.0;
    let mass = p[0];
    let rh = r.mul_vec(&Vec3([p[1], p[2], p[3]]));
    let h = Vec3([
        rh.0[0] + mass * t[0],
        rh.0[1] + mass * t[1],
        rh.0[2] + mass * t[2],
    ]);
    let i0 = Mat3([[p[4], p[5], p[7]], [p[5], p[6], p[8]], [p[7], p[8], p[9]]]);
    let rir = *r * i0 * r.transpose();
    let a = rh.0;
    // -[a]x [t]x - [t]x [a]x = 2 (a . t) 1 - a t^T - t a^T ; -m [t]x [t]x = m (|t|^2 1 - t t^T).
    let at = a[0] * t[0] + a[1] * t[1] + a[2] * t[2];
    let tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    let e = |i: usize, j: usize| {
        let diag = if i == j {
            (at + at) + mass * tt
        } else {
            S::zero()
        };
        rir.0[i][j] + diag - (a[i] * t[j] + t[i] * a[j]) - mass * (t[i] * t[j])
    };
    [
        mass,
        h.0[0],
        h.0[1],
        h.0[2],
        e(0, 0),
        e(0, 1),
        e(1, 1),
        e(0, 2),
        e(1, 2),
        e(2, 2),
    ]
}

/// Forward dynamics: the accelerations `a` with `M(q) a + h(q, v) = tau` (dim
/// `model.nv`), or `None` when `M` is not positive definite (a body without inertia on a
/// moving joint).
pub fn forward_dynamics(
    model: &Model,
    ws: &mut Workspace<f64>,
    params: &[f64],
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Option<Vec<f64>> {
    let n = model.nv;
    let mut m = vec![0.0; n * n];
    mass_matrix_into(model, ws, params, q, &mut m);
    let mut h = vec![0.0; n];
    nonlinear_effects_into(model, ws, params, q, v, &mut h);
    let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
    let rhs = nalgebra::DVector::from_iterator(n, tau.iter().zip(&h).map(|(t, h)| t - h));
    let chol = nalgebra::Cholesky::new(mm)?;
    Some(chol.solve(&rhs).iter().copied().collect())
}

/// The Coriolis matrix `C(q, v)` (row-major `nv x nv` into `out`, overwritten) with
/// `C(q, v) v + g(q) = h(q, v)` and `dM/dt - 2 C` skew-symmetric, as Pinocchio's
/// `computeCoriolisMatrix`: `C = sum_b J_b^T (I_b dJ_b/dt + B_b J_b)`, `B_b s = (v_b x*
/// I_b s - I_b (v_b x s) + s x* I_b v_b) / 2`.
///
/// With composites over the subtree of body `m`: the inertia `Ic`, its time derivative
/// `dIc = sum_b (v_b x* I_b - I_b v_b x)` (the derivative of a spatial inertia is of the
/// same 10-parameter form, so it is carried to the parent like an inertia) and the
/// momentum `hc = sum_b I_b v_b`, entry `(j, k)` of two columns on one chain is, at the
/// deeper one's body `m`, `S_j . (Ic dS_k + dIc S_k / 2 + S_k x* hc / 2)`. For the columns
/// `c` of body `m` that is `S_j . F_c` for every column `j` above (`F_c` carried up as in
/// the composite-rigid-body algorithm), and for every column `k` above,
/// `C(c, k) = dS_k . (Ic S_c) + S_k . (dIc S_c - S_c x* hc) / 2`, two more forces carried
/// up. `dS = v x S` for a joint's own columns. O(n d) for depth `d`, like CRBA. Overwrites
/// `ws.li_m_i`, `ws.v`, `ws.a`.
///
/// # Arguments
/// - `params`: every body's 10 standard parameters (dim `10 * model.n_bodies()`).
/// - `q` (dim `model.nq`), `v` (dim `model.nv`).
/// - `out`: dim `model.nv^2`.
///
/// # Panics
/// On a wrong dimension, or `ws` made for another model.
pub fn coriolis_matrix_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    out: &mut [S],
) {
    const F: &str = "coriolis_matrix_into";
    let n = model.nv;
    check_body_args(F, model, ws, params, q);
    check_len(F, "v", v.len(), "model.nv", n);
    check_len(F, "out", out.len(), "model.nv^2", n * n);
    out.iter_mut().for_each(|x| *x = S::zero());
    forward_pass(model, ws, q, v, &vec![S::zero(); n], [0.0; 3]);
    let nb = model.joints.len();
    let body = |j: usize| -> [S; 10] { std::array::from_fn(|k| params[10 * j + k]) };
    let mut ic: Vec<[S; 10]> = (0..nb).map(body).collect();
    let mut dic: Vec<[S; 10]> = (0..nb).map(|j| inertia_rate(&body(j), &ws.v[j])).collect();
    let mut hc: Vec<Force<S>> = (0..nb).map(|j| inertia_mul(&body(j), &ws.v[j])).collect();
    let half = S::from_f64(0.5);
    for i in (0..nb).rev() {
        let joint = &model.joints[i];
        for d in 0..joint.nv() {
            let s = column(joint, d);
            let sh = s.scale(half);
            let c = joint.idx_v + d;
            let mut f = inertia_mul(&ic[i], &ws.v[i].cross_motion(&s))
                + inertia_mul(&dic[i], &sh)
                + sh.cross_force(&hc[i]);
            let mut g = inertia_mul(&ic[i], &s);
            let mut k = inertia_mul(&dic[i], &sh) + s.scale(-half).cross_force(&hc[i]);
            let mut j = i;
            loop {
                let jj = &model.joints[j];
                for e in 0..jj.nv() {
                    let r = jj.idx_v + e;
                    let col = jj.kind.subspace_column(e);
                    out[r * n + c] = project(&col, &f);
                    if j != i {
                        let ds = ws.v[j].cross_motion(&column(jj, e));
                        out[c * n + r] = ds.dot(&g) + project(&col, &k);
                    }
                }
                match jj.parent {
                    Some(p) => {
                        let m = &ws.li_m_i[j];
                        f = m.act_force(&f);
                        g = m.act_force(&g);
                        k = m.act_force(&k);
                        j = p;
                    }
                    None => break,
                }
            }
        }
        if let Some(p) = joint.parent {
            let m = &ws.li_m_i[i];
            carry_to_parent(&mut ic, i, p, m);
            carry_to_parent(&mut dic, i, p, m);
            hc[p] = hc[p] + m.act_force(&hc[i]);
        }
    }
}

/// The time derivative, in the world, of the spatial inertia of standard parameters `p`
/// (`[m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, about the frame origin) of a body
/// moving with spatial velocity `v` (its frame's, in its frame): `v x* I - I v x`, in the
/// same 10-parameter form: `dm = 0`, `dh = w x h + m v_o`, `dI = 2 (h . v_o) 1 - v_o h^T -
/// h v_o^T + [w]x I - I [w]x`.
fn inertia_rate<S: Scalar>(p: &[S; 10], v: &Motion<S>) -> [S; 10] {
    let (m, h) = (p[0], Vec3([p[1], p[2], p[3]]));
    let (vo, w) = (&v.lin, &v.ang);
    let dh = w.cross(&h) + vo.scale(m);
    let i0 = Mat3([[p[4], p[5], p[7]], [p[5], p[6], p[8]], [p[7], p[8], p[9]]]);
    let wx = Mat3([
        [S::zero(), -w.0[2], w.0[1]],
        [w.0[2], S::zero(), -w.0[0]],
        [-w.0[1], w.0[0], S::zero()],
    ]);
    // [w]x I - I [w]x = A + A^T with A = [w]x I (I symmetric, [w]x skew).
    let a = (wx * i0).0;
    let hv = h.dot(vo);
    let e = |i: usize, j: usize| {
        let diag = if i == j { hv + hv } else { S::zero() };
        diag - (vo.0[i] * h.0[j] + h.0[i] * vo.0[j]) + (a[i][j] + a[j][i])
    };
    [
        S::zero(),
        dh.0[0],
        dh.0[1],
        dh.0[2],
        e(0, 0),
        e(0, 1),
        e(1, 1),
        e(0, 2),
        e(1, 2),
        e(2, 2),
    ]
}

/// The frame Jacobian of `frame` in its own (LOCAL) frame: the spatial velocity `[v;
/// w]` of the frame, expressed in it, is `J(q) v` (row-major `6 x nv` into `out`,
/// overwritten), as Pinocchio's `computeFrameJacobian(..., LOCAL)`. Columns of joints
/// that do not support the frame are zero. Overwrites `ws.li_m_i`, `ws.jac`.
///
/// # Arguments
/// - `q` (dim `model.nq`); `frame` an index into `model.frames`.
/// - `out`: dim `6 * model.nv`.
///
/// # Panics
/// On a wrong dimension or frame, or `ws` made for another model.
pub fn frame_jacobian_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    frame: usize,
    out: &mut [S],
) {
    const F: &str = "frame_jacobian_into";
    let n = model.nv;
    check_workspace(F, model, ws);
    check_frame(F, "frame", model, frame);
    check_len(F, "q", q.len(), "model.nq", model.nq);
    check_len(F, "out", out.len(), "6 * model.nv", 6 * n);
    out.iter_mut().for_each(|x| *x = S::zero());
    let f = &model.frames[frame];
    let Some(j) = f.parent_joint else {
        return; // fixed to the world
    };
    joint_placements(model, ws, q);
    // Only the chain to the frame's joint.
    for i in model.support(j) {
        support_columns(model, ws, i);
    }
    let placement = crate::spatial::Se3::from_f64(&f.placement);
    for (k, s) in &ws.jac[j] {
        let c = placement.act_inv_motion(s).to_array();
        for (r, x) in c.into_iter().enumerate() {
            out[r * n + k] = x;
        }
    }
}

/// A 6x6 spatial matrix acting on `[lin; ang]` motions to give `[lin; ang]` forces.
type Mat6<S> = [[S; 6]; 6];

fn mat6_of_inertia<S: Scalar>(p: &[S]) -> Mat6<S> {
    let mut m = [[S::zero(); 6]; 6];
    // Columns: the force of a unit motion, by `inertia_mul` (structural zeros fold away).
    for k in 0..6 {
        let mut e = [S::zero(); 6];
        e[k] = S::one();
        let f = inertia_mul(p, &Motion::from_array(e)).to_array();
        for (r, x) in f.into_iter().enumerate() {
            m[r][k] = x;
        }
    }
    m
}

fn mat6_mul<S: Scalar>(m: &Mat6<S>, v: &Motion<S>) -> Force<S> {
    let x = v.to_array();
    let f: [S; 6] =
        std::array::from_fn(|r| (1..6).fold(m[r][0] * x[0], |acc, k| acc + m[r][k] * x[k]));
    Force {
        lin: Vec3([f[0], f[1], f[2]]),
        ang: Vec3([f[3], f[4], f[5]]),
    }
}

/// `X^T A X` for the child-to-parent placement `m` (`m.act_force(A m.act_inv_motion(v))`):
/// a symmetric spatial matrix of the child's frame expressed in the parent's (the upper
/// triangle computed, the lower mirrored, so that the traced code holds each entry once).
fn mat6_to_parent<S: Scalar>(a: &Mat6<S>, m: &Se3<S>) -> Mat6<S> {
    let mut out = [[S::zero(); 6]; 6];
    for k in 0..6 {
        let mut e = [S::zero(); 6];
        e[k] = S::one();
        let f = m
            .act_force(&mat6_mul(a, &m.act_inv_motion(&Motion::from_array(e))))
            .to_array();
        for (r, x) in f.into_iter().enumerate() {
            out[r][k] = x;
        }
    }
    for r in 0..6 {
        for k in 0..r {
            out[r][k] = out[k][r];
        }
    }
    out
}

/// `D^-1 b` for a small symmetric positive definite `D` (LDL^T, no square roots, no
/// pivoting: a joint's `S^T IA S`).
fn solve_spd<S: Scalar>(d: &[Vec<S>], b: &[S]) -> Vec<S> {
    let n = b.len();
    let mut l = vec![vec![S::zero(); n]; n];
    let mut dd = vec![S::zero(); n];
    for j in 0..n {
        let mut s = d[j][j];
        for k in 0..j {
            s = s - l[j][k] * l[j][k] * dd[k];
        }
        dd[j] = s;
        for i in j + 1..n {
            let mut s = d[i][j];
            for k in 0..j {
                s = s - l[i][k] * l[j][k] * dd[k];
            }
            l[i][j] = s / dd[j];
        }
    }
    let mut y = b.to_vec();
    for i in 0..n {
        for k in 0..i {
            y[i] = y[i] - l[i][k] * y[k];
        }
    }
    for i in 0..n {
        y[i] = y[i] / dd[i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            y[i] = y[i] - l[k][i] * y[k];
        }
    }
    y
}

/// Forward dynamics by the articulated-body algorithm (Featherstone; Pinocchio's `aba`):
/// the accelerations `a` (dim `model.nv`, into `out`) with `M(q) a + h(q, v) = tau`, under
/// standard gravity. Three passes: velocities and bias accelerations down the tree,
/// articulated inertias and bias forces up, accelerations down. A body without inertia
/// on a moving joint makes a joint's `S^T IA S` zero: the result is then not finite, as
/// Pinocchio's. Overwrites `ws.li_m_i`, `ws.v`, `ws.a` (the accelerations), `ws.f`.
///
/// # Arguments
/// - `params`: every body's 10 standard parameters (dim `10 * model.n_bodies()`).
/// - `q` (dim `model.nq`), `v`, `tau`, `out` (dim `model.nv`).
///
/// # Panics
/// On a wrong dimension, or `ws` made for another model.
pub fn aba_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    tau: &[S],
    out: &mut [S],
) {
    const F: &str = "aba_into";
    let n = model.nv;
    check_body_args(F, model, ws, params, q);
    check_len(F, "v", v.len(), "model.nv", n);
    check_len(F, "tau", tau.len(), "model.nv", n);
    check_len(F, "out", out.len(), "model.nv", n);
    forward_pass(model, ws, q, v, &vec![S::zero(); n], [0.0; 3]);
    let nb = model.joints.len();
    // The bias accelerations c_i = v_i x S v_i (the joint's own).
    let c: Vec<Motion<S>> = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| ws.v[i].cross_motion(&j.kind.motion(&v[j.idx_v..j.idx_v + j.nv()])))
        .collect();
    let mut ia: Vec<Mat6<S>> = (0..nb)
        .map(|j| mat6_of_inertia(&params[10 * j..10 * j + 10]))
        .collect();
    for j in 0..nb {
        let p = &params[10 * j..10 * j + 10];
        ws.f[j] = ws.v[j].cross_force(&inertia_mul(p, &ws.v[j]));
    }
    // Per joint: U = IA S (columns), D^-1 (in `ds`) and u = tau - S^T pA, for the last pass.
    let mut us: Vec<Vec<Force<S>>> = vec![Vec::new(); nb];
    let mut ds: Vec<Vec<Vec<S>>> = vec![Vec::new(); nb];
    let mut uu: Vec<Vec<S>> = vec![Vec::new(); nb];
    for i in (0..nb).rev() {
        let joint = &model.joints[i];
        let k = joint.nv();
        let u: Vec<Force<S>> = (0..k)
            .map(|e| mat6_mul(&ia[i], &column(joint, e)))
            .collect();
        let d: Vec<Vec<S>> = (0..k)
            .map(|r| {
                (0..k)
                    .map(|c| project(&joint.kind.subspace_column(r), &u[c]))
                    .collect()
            })
            .collect();
        let ui: Vec<S> = (0..k)
            .map(|e| tau[joint.idx_v + e] - project(&joint.kind.subspace_column(e), &ws.f[i]))
            .collect();
        // D^-1, once (one division for a joint of one degree of freedom).
        let dinv: Vec<Vec<S>> = if k == 1 {
            vec![vec![S::one() / d[0][0]]]
        } else {
            let cols: Vec<Vec<S>> = (0..k)
                .map(|e| {
                    let mut b = vec![S::zero(); k];
                    b[e] = S::one();
                    solve_spd(&d, &b)
                })
                .collect();
            (0..k)
                .map(|r| (0..k).map(|c| cols[c][r]).collect())
                .collect()
        };
        let dmul = |x: &[S]| -> Vec<S> {
            (0..k)
                .map(|r| (1..k).fold(dinv[r][0] * x[0], |acc, c| acc + dinv[r][c] * x[c]))
                .collect()
        };
        if let Some(p) = joint.parent {
            // Ia = IA - U D^-1 U^T, pa = pA + Ia c + U D^-1 u.
            let mut a = ia[i];
            let dinv_ut: Vec<Vec<S>> = (0..6)
                .map(|col| {
                    let ucol: Vec<S> = u.iter().map(|f| f.to_array()[col]).collect();
                    dmul(&ucol)
                })
                .collect();
            // Symmetric: the upper triangle, mirrored.
            for r in 0..6 {
                for col in r..6 {
                    let mut s = a[r][col];
                    for e in 0..k {
                        s = s - u[e].to_array()[r] * dinv_ut[col][e];
                    }
                    a[r][col] = s;
                    a[col][r] = s;
                }
            }
            let du = dmul(&ui);
            let mut pa = ws.f[i] + mat6_mul(&a, &c[i]);
            for e in 0..k {
                pa = pa + scale_force(&u[e], du[e]);
            }
            let m = &ws.li_m_i[i];
            let up = match Turn::of(joint, &ws.x_j[i]) {
                Some(turn) => mat6_to_parent(&turn.mat6(&a), &Se3::from_f64(&joint.placement)),
                None => mat6_to_parent(&a, m),
            };
            for r in 0..6 {
                for col in 0..6 {
                    ia[p][r][col] = ia[p][r][col] + up[r][col];
                }
            }
            ws.f[p] = ws.f[p] + m.act_force(&pa);
        }
        us[i] = u;
        ds[i] = dinv;
        uu[i] = ui;
    }
    let a0 = Motion {
        lin: Vec3::from_f64(super::GRAVITY.map(|g| -g)),
        ang: Vec3::zero(),
    };
    for i in 0..nb {
        let joint = &model.joints[i];
        let m = &ws.li_m_i[i];
        let ap = match joint.parent {
            Some(p) => m.act_inv_motion(&ws.a[p]),
            None => m.act_inv_motion(&a0),
        } + c[i];
        // qdd = D^-1 (u - U^T a').
        let rhs: Vec<S> = (0..joint.nv())
            .map(|e| uu[i][e] - ap.dot(&us[i][e]))
            .collect();
        let k = joint.nv();
        let qdd: Vec<S> = (0..k)
            .map(|r| (1..k).fold(ds[i][r][0] * rhs[0], |acc, c| acc + ds[i][r][c] * rhs[c]))
            .collect();
        let mut acc = ap;
        for (e, &x) in qdd.iter().enumerate() {
            acc = acc + column(joint, e).scale(x);
            out[joint.idx_v + e] = x;
        }
        ws.a[i] = acc;
    }
}

fn scale_force<S: Scalar>(f: &Force<S>, s: S) -> Force<S> {
    Force {
        lin: f.lin.scale(s),
        ang: f.ang.scale(s),
    }
}

/// The checks of the algorithms over the bodies' parameters and a configuration.
#[track_caller]
fn check_body_args<S>(f: &str, model: &Model, ws: &Workspace<S>, params: &[S], q: &[S]) {
    check_workspace(f, model, ws);
    let n = 10 * model.n_bodies();
    check_len(f, "params", params.len(), "10 * model.n_bodies()", n);
    check_len(f, "q", q.len(), "model.nq", model.nq);
}

/// Column `e` of `joint`'s motion subspace as a motion of the scalar.
fn column<S: Scalar>(joint: &crate::model::Joint, e: usize) -> Motion<S> {
    let c = joint.kind.subspace_column(e);
    Motion {
        lin: Vec3::from_f64(c.lin.0),
        ang: Vec3::from_f64(c.ang.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;
    use crate::spatial::{rpy_to_matrix, Mat3};

    fn symmetric(rng: &mut Rng) -> Mat6<f64> {
        let mut m = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in r..6 {
                m[r][c] = rng.range(-2.0, 2.0);
                m[c][r] = m[r][c];
            }
        }
        m
    }

    fn largest_difference(x: &Mat6<f64>, y: &Mat6<f64>) -> f64 {
        x.iter()
            .flatten()
            .zip(y.iter().flatten())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    /// The turn of a symmetric 6 x 6 equals the generic transform by the joint's own
    /// motion, for each coordinate axis and sign; and turned, then moved by a placement
    /// that permutes axes, it equals the transform by the whole joint placement.
    #[test]
    fn turned_articulated_inertia_is_the_transformed_one() {
        let mut rng = Rng::new(7);
        let placement = Se3 {
            rot: Mat3(rpy_to_matrix([
                core::f64::consts::FRAC_PI_2,
                0.0,
                core::f64::consts::PI,
            ])),
            trans: Vec3([0.1, -0.3, 0.45]),
        };
        for index in 0..3 {
            for negative in [false, true] {
                let kind = JointKind::Revolute(Axis::Aligned { index, negative });
                for _ in 0..5 {
                    let x_j = kind.transform(&[rng.range(-4.0, 4.0)]);
                    let a = symmetric(&mut rng);
                    let turn = Turn::about(index, &x_j);
                    let turned = turn.mat6(&a);
                    let err = largest_difference(&turned, &mat6_to_parent(&a, &x_j));
                    assert!(err < 1e-14, "axis {index} negative {negative}: {err}");
                    let moved = mat6_to_parent(&turned, &placement);
                    let whole = mat6_to_parent(&a, &(placement * x_j));
                    let err = largest_difference(&moved, &whole);
                    assert!(err < 1e-13, "axis {index} negative {negative}: {err}");
                }
            }
        }
    }
}
