//! The scalar every rigid-body algorithm is written over.
//!
//! The algorithms of [`crate::algo`] are generic over [`Scalar`]. With `f64` they are
//! the reference numeric path; with the symbolic [`crate::ir::Expr`] the very same code
//! traces a robot into an expression graph, from which the compiler emits Rust.
//!
//! **Architecture invariant: algorithms never branch on a `Scalar` value.** The trait
//! offers no comparison on purpose: a symbolic value cannot honestly answer `x > 0`.
//! Everything that decides control flow (topology, joint kinds, sizes) is plain data
//! of the [`crate::model::Model`]. The one data-dependent function the identification
//! model needs, `sign(x)` for Coulomb friction, is an operation of the trait, so it is
//! traced as a node and evaluated by the generated code, not by the algorithm.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real number as the rigid-body algorithms see it: a copyable value with field
/// arithmetic and the few transcendental functions that kinematics needs.
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The constant `x`.
    fn from_f64(x: f64) -> Self;
    /// The sine (argument in radians).
    fn sin(self) -> Self;
    /// The cosine (argument in radians).
    fn cos(self) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// The sign as NumPy defines it: `-1`, `0` or `1` (`sign(0) = 0`, unlike
    /// `f64::signum`). Used for Coulomb friction, `tau_f = fs * sign(dq)`.
    fn sign(self) -> Self;

    /// The constant zero.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    /// The constant one.
    fn one() -> Self {
        Self::from_f64(1.0)
    }
    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
}

impl Scalar for f64 {
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn sign(self) -> Self {
        sign_f64(self)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
}

/// NumPy's `sign`: `-1`, `0` or `1`, and NaN for NaN (the generated code's own
/// helper, so that every path agrees).
#[inline]
pub fn sign_f64(x: f64) -> f64 {
    crate::rt::sign(x)
}

/// A dual number `re + du ε` (`ε² = 0`): forward-mode differentiation of any
/// algorithm over [`Scalar`] in one direction. The `f64` path's derivatives (see
/// [`crate::params::regressor_vjp`]) are computed with it, independently of the
/// compiler's reverse mode ([`crate::ir`], feature `compiler`). `sign` has derivative
/// zero (it is piecewise constant; at `0` the one-sided derivatives do not exist).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    /// The value.
    pub re: f64,
    /// The derivative along the seeded direction.
    pub du: f64,
}

impl Dual {
    /// `re` with derivative `du`.
    pub fn new(re: f64, du: f64) -> Self {
        Dual { re, du }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.re + o.re, self.du + o.du)
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.re - o.re, self.du - o.du)
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.re * o.re, self.du * o.re + self.re * o.du)
    }
}

impl Div for Dual {
    type Output = Dual;
    #[inline]
    fn div(self, o: Dual) -> Dual {
        let r = self.re / o.re;
        Dual::new(r, (self.du - r * o.du) / o.re)
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline]
    fn neg(self) -> Dual {
        Dual::new(-self.re, -self.du)
    }
}

impl Scalar for Dual {
    #[inline]
    fn from_f64(x: f64) -> Self {
        Dual::new(x, 0.0)
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = f64::sin_cos(self.re);
        Dual::new(s, c * self.du)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = f64::sin_cos(self.re);
        Dual::new(c, -s * self.du)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = f64::sqrt(self.re);
        Dual::new(r, self.du / (2.0 * r))
    }
    #[inline]
    fn sign(self) -> Self {
        Dual::new(sign_f64(self.re), 0.0)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = f64::sin_cos(self.re);
        (Dual::new(s, c * self.du), Dual::new(c, -s * self.du))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_follows_numpy() {
        assert_eq!(sign_f64(2.5), 1.0);
        assert_eq!(sign_f64(-1e-300), -1.0);
        assert_eq!(sign_f64(0.0), 0.0);
        assert!(sign_f64(f64::NAN).is_nan());
    }

    /// `f(x) = sqrt(x) sin(x) / cos(x) - x^2`, against its derivative by hand.
    #[test]
    fn dual_differentiates() {
        let f = |x: Dual| x.sqrt() * x.sin() / x.cos() - x * x;
        let x = 0.7;
        let d = f(Dual::new(x, 1.0));
        let want = 0.5 / x.sqrt() * x.tan() + x.sqrt() / (x.cos() * x.cos()) - 2.0 * x;
        assert!((d.re - (x.sqrt() * x.tan() - x * x)).abs() < 1e-15);
        assert!((d.du - want).abs() < 1e-14, "{} vs {want}", d.du);
        assert_eq!(Dual::new(-2.0, 5.0).sign(), Dual::new(-1.0, 0.0));
    }
}
