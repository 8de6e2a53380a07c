//! The few complex-number operations filter design needs, written as numpy evaluates
//! them (Smith's division, `hypot` for the modulus) so that designed coefficients
//! agree with scipy's to the last bits.

/// A complex number `re + i·im`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct C64 {
    pub re: f64,
    pub im: f64,
}

impl C64 {
    pub(super) const fn new(re: f64, im: f64) -> Self {
        C64 { re, im }
    }

    pub(super) const fn real(re: f64) -> Self {
        C64 { re, im: 0.0 }
    }

    pub(super) fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }

    pub(super) fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }

    pub(super) fn neg(self) -> C64 {
        C64::new(-self.re, -self.im)
    }

    pub(super) fn scale(self, s: f64) -> C64 {
        C64::new(s * self.re, s * self.im)
    }

    pub(super) fn mul(self, o: C64) -> C64 {
        C64::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }

    /// Smith's algorithm, as numpy's complex division loop.
    pub(super) fn div(self, o: C64) -> C64 {
        let (a, b, c, d) = (self.re, self.im, o.re, o.im);
        if c.abs() >= d.abs() {
            if c == 0.0 && d == 0.0 {
                return C64::new(a / c.abs(), b / c.abs());
            }
            let rat = d / c;
            let scl = 1.0 / (c + d * rat);
            C64::new((a + b * rat) * scl, (b - a * rat) * scl)
        } else {
            let rat = c / d;
            let scl = 1.0 / (d + c * rat);
            C64::new((a * rat + b) * scl, (b * rat - a) * scl)
        }
    }

    pub(super) fn conj(self) -> C64 {
        C64::new(self.re, -self.im)
    }

    pub(super) fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    /// `exp(i·theta)`.
    pub(super) fn cis(theta: f64) -> C64 {
        C64::new(theta.cos(), theta.sin())
    }

    /// `sinh(x + i·y) = sinh x cos y + i cosh x sin y`.
    pub(super) fn sinh(self) -> C64 {
        C64::new(
            self.re.sinh() * self.im.cos(),
            self.re.cosh() * self.im.sin(),
        )
    }

    /// numpy's `isreal`: the imaginary part is exactly zero.
    pub(super) fn is_real(self) -> bool {
        self.im == 0.0
    }
}
