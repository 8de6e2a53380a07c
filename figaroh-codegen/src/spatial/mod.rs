//! Spatial algebra over any [`Scalar`]: 3-vectors, 3x3 matrices, rigid transforms
//! ([`Se3`]), motion vectors (twists) and force vectors (wrenches).
//!
//! Conventions (as Pinocchio):
//! - a placement `a_m_b: Se3` maps coordinates of frame `b` into frame `a`:
//!   `p_a = R p_b + t`; we name variables `o_m_i` (world from joint `i`), `li_m_i`
//!   (parent joint from joint `i`);
//! - spatial vectors are `[linear; angular]`, expressed in the frame they are attached to;
//! - matrices are row-major, `m[row][col]`.
//!
//! These types hold plain arrays so that they work for symbolic scalars too; they
//! never branch on a value.

mod motion;
mod se3;

pub use motion::{Force, Motion};
pub use se3::Se3;

use crate::scalar::Scalar;
use core::ops::{Add, Mul, Neg, Sub};

/// A 3-vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3<S>(pub [S; 3]);

/// A 3x3 matrix, row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3<S>(pub [[S; 3]; 3]);

impl<S: Scalar> Vec3<S> {
    /// The zero vector.
    pub fn zero() -> Self {
        Vec3([S::zero(); 3])
    }
    /// A vector of constants.
    pub fn from_f64(v: [f64; 3]) -> Self {
        Vec3(v.map(S::from_f64))
    }
    /// Dot product.
    pub fn dot(&self, o: &Self) -> S {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    /// Cross product `self x o`.
    pub fn cross(&self, o: &Self) -> Self {
        let (a, b) = (&self.0, &o.0);
        Vec3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
    /// `s * self`.
    pub fn scale(&self, s: S) -> Self {
        Vec3(self.0.map(|x| x * s))
    }
}

impl<S: Scalar> Add for Vec3<S> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Vec3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl<S: Scalar> Sub for Vec3<S> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Vec3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl<S: Scalar> Neg for Vec3<S> {
    type Output = Self;
    fn neg(self) -> Self {
        Vec3(self.0.map(|x| -x))
    }
}

impl<S: Scalar> Mat3<S> {
    /// The identity.
    pub fn identity() -> Self {
        let (o, z) = (S::one(), S::zero());
        Mat3([[o, z, z], [z, o, z], [z, z, o]])
    }
    /// A matrix of constants.
    pub fn from_f64(m: [[f64; 3]; 3]) -> Self {
        Mat3(m.map(|r| r.map(S::from_f64)))
    }
    /// `self * v`.
    pub fn mul_vec(&self, v: &Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        let v = &v.0;
        Vec3([
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ])
    }
    /// `self^T * v`.
    pub fn tr_mul_vec(&self, v: &Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        let v = &v.0;
        Vec3([
            m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
        ])
    }
    /// The transpose.
    pub fn transpose(&self) -> Self {
        let m = &self.0;
        Mat3([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }
    /// Column `j`.
    pub fn col(&self, j: usize) -> Vec3<S> {
        Vec3([self.0[0][j], self.0[1][j], self.0[2][j]])
    }
}

impl<S: Scalar> Mul for Mat3<S> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let (a, b) = (&self.0, &o.0);
        let e = |i: usize, j: usize| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        Mat3([
            [e(0, 0), e(0, 1), e(0, 2)],
            [e(1, 0), e(1, 1), e(1, 2)],
            [e(2, 0), e(2, 1), e(2, 2)],
        ])
    }
}

/// With `LoadOptions::snap_right_angles`, an angle of a URDF `rpy` within this of a
/// multiple of pi/2 (radians) is taken as that multiple, exactly: its sine and cosine
/// are 0 and +-1, not `cos(pi/2) = 6.1e-17` nor the `4.9e-12` of a `1.57079632679`
/// (pi/2 written with twelve digits, as many URDFs do). The rotations are then exact
/// axis permutations, and every product with their zeros vanishes from the traced code.
/// 1e-9 rad is a nanometre at a metre; a `1.5708` (3.7e-6 rad off) is kept as written.
pub const RIGHT_ANGLE_SNAP: f64 = 1e-9;

/// `(sin x, cos x)`, exact for an angle within [`RIGHT_ANGLE_SNAP`] of a multiple of
/// pi/2 (up to 8 pi); and how far that moved `x` (0 when by no more than rounding: the
/// written value was the nearest double to the multiple).
pub fn right_angle_sin_cos(x: f64) -> ((f64, f64), f64) {
    let k = (x / core::f64::consts::FRAC_PI_2).round();
    let r = x - k * core::f64::consts::FRAC_PI_2;
    if !(k.abs() <= 16.0 && r.abs() <= RIGHT_ANGLE_SNAP) {
        return (x.sin_cos(), 0.0);
    }
    let sin_cos = match (k as i64).rem_euclid(4) {
        0 => (0.0, 1.0),
        1 => (1.0, 0.0),
        2 => (0.0, -1.0),
        _ => (-1.0, 0.0),
    };
    let moved = if r.abs() > 4.0 * f64::EPSILON * x.abs().max(1.0) {
        r.abs()
    } else {
        0.0
    };
    (sin_cos, moved)
}

/// [`rpy_to_matrix`] with the angles within [`RIGHT_ANGLE_SNAP`] of a multiple of pi/2
/// taken as that multiple ([`right_angle_sin_cos`]); and the most that moved one of
/// them (0 when by no more than rounding).
pub fn rpy_to_matrix_snapped(rpy: [f64; 3]) -> ([[f64; 3]; 3], f64) {
    let (r, dr) = right_angle_sin_cos(rpy[0]);
    let (p, dp) = right_angle_sin_cos(rpy[1]);
    let (y, dy) = right_angle_sin_cos(rpy[2]);
    (rotation_of(r, p, y), dr.max(dp).max(dy))
}

/// Rotation from URDF roll-pitch-yaw: `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn rpy_to_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    rotation_of(rpy[0].sin_cos(), rpy[1].sin_cos(), rpy[2].sin_cos())
}

/// `Rz(yaw) * Ry(pitch) * Rx(roll)` from the three `(sin, cos)`.
fn rotation_of((sr, cr): (f64, f64), (sp, cp): (f64, f64), (sy, cy): (f64, f64)) -> [[f64; 3]; 3] {
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Rotation matrix of a unit quaternion `[x, y, z, w]` (not normalised here).
pub fn quat_to_matrix<S: Scalar>(q: [S; 4]) -> Mat3<S> {
    let [x, y, z, w] = q;
    let two = S::from_f64(2.0);
    let one = S::one();
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Mat3([
        [one - two * (yy + zz), two * (xy - wz), two * (xz + wy)],
        [two * (xy + wz), one - two * (xx + zz), two * (yz - wx)],
        [two * (xz - wy), two * (yz + wx), one - two * (xx + yy)],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_composes_in_urdf_order() {
        // Rz(yaw) Ry(pitch) Rx(roll) applied to x: a pure yaw of 90 deg sends x to y.
        let r = Mat3::<f64>::from_f64(rpy_to_matrix([0.0, 0.0, core::f64::consts::FRAC_PI_2]));
        let y = r.mul_vec(&Vec3([1.0, 0.0, 0.0]));
        assert!((y.0[1] - 1.0).abs() < 1e-15 && y.0[0].abs() < 1e-15);
        // roll then pitch: compare with the explicit product.
        let (r0, p0) = (0.3, -0.7);
        let rx = Mat3([
            [1.0, 0.0, 0.0],
            [0.0, r0.cos(), -r0.sin()],
            [0.0, r0.sin(), r0.cos()],
        ]);
        let ry = Mat3([
            [p0.cos(), 0.0, p0.sin()],
            [0.0, 1.0, 0.0],
            [-p0.sin(), 0.0, p0.cos()],
        ]);
        let m = Mat3::<f64>::from_f64(rpy_to_matrix([r0, p0, 0.0]));
        let e = ry * rx;
        for i in 0..3 {
            for j in 0..3 {
                assert!((m.0[i][j] - e.0[i][j]).abs() < 1e-15);
            }
        }
    }

    // The approximate values of pi/2 and pi are what this test is about.
    #[allow(clippy::approx_constant)]
    #[test]
    fn right_angles_are_exact() {
        use core::f64::consts::{FRAC_PI_2, PI};
        // Every multiple of pi/2 up to 8 pi, as the nearest double and with twelve digits:
        // sine and cosine exactly those of the multiple.
        for k in -16i32..=16 {
            let want = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][k.rem_euclid(4) as usize];
            let x = f64::from(k) * FRAC_PI_2;
            let written: f64 = format!("{x:.11}").parse().unwrap();
            assert_eq!(right_angle_sin_cos(x), (want, 0.0), "{x}");
            let (sc, moved) = right_angle_sin_cos(written);
            assert_eq!(sc, want, "{written}");
            assert!(
                moved == (written - x).abs() && moved < 1e-11,
                "{written}: {moved}"
            );
        }
        // The nearest double to pi/2 moves by rounding only; 1.57079632679 by its 4.9e-12.
        assert_eq!(right_angle_sin_cos(FRAC_PI_2).1, 0.0);
        let (_, moved) = right_angle_sin_cos(1.57079632679);
        assert!((moved - (FRAC_PI_2 - 1.57079632679)).abs() < 1e-20 && moved > 4e-12);
        // Not right angles: 1.5708 (3.7e-6 rad off), pi/2 + 2e-9, 0.3, and 9 pi (beyond 8 pi).
        for a in [1.5708, FRAC_PI_2 + 2e-9, 0.3, 9.0 * PI] {
            assert_eq!(right_angle_sin_cos(a), (a.sin_cos(), 0.0), "{a}");
        }
        // The rotation: a permutation of the axes with signs, nothing else.
        let (m, moved) = rpy_to_matrix_snapped([1.57079632679, 0.0, -3.14159265359]);
        assert!(moved > 4e-12 && moved < 5e-12);
        assert_eq!(
            m.map(|r| r.map(|x| x + 0.0)),
            [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
        );
        let w = rpy_to_matrix([1.57079632679, 0.0, -3.14159265359]);
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i][j] - w[i][j]).abs() < 1e-11);
            }
        }
    }

    #[test]
    fn quaternion_of_a_half_turn_about_z() {
        let r = quat_to_matrix([0.0, 0.0, 1.0, 0.0]);
        assert_eq!(r.0, [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    }
}
