//! Cubic splines through equally spaced waypoints, at rest at both ends (zero velocity
//! at the first and the last waypoint: "clamped" end conditions), sampled at `ts`.
//!
//! For fixed knot times the spline is linear in the waypoint values, so a sample's
//! position, velocity and acceleration are dot products of basis rows with the
//! waypoints ([`SplineBasis`]): their derivatives with respect to the waypoints are
//! the basis rows themselves.
//!
//! On `[t_i, t_i + h]`, with `u = t - t_i` and `M_i` the second derivatives at the
//! knots (the moments),
//! `S(t) = M_i (h-u)^3/(6h) + M_{i+1} u^3/(6h) + (y_i/h - M_i h/6)(h-u) + (y_{i+1}/h - M_{i+1} h/6) u`;
//! the moments solve the tridiagonal system of continuous slopes with `S'(0) = S'(T) = 0`.

/// The basis of the splines with `knots` waypoints `spacing` seconds apart, sampled at
/// `ts` from the first waypoint to the last, both included.
#[derive(Clone, Debug)]
pub struct SplineBasis {
    /// Number of waypoints (>= 2).
    pub knots: usize,
    /// Time between consecutive waypoints [s].
    pub spacing: f64,
    /// Sample times from the first waypoint [s].
    pub times: Vec<f64>,
    /// Per sample, the weights of the waypoints in the position (`knots` each).
    pub q: Vec<Vec<f64>>,
    /// Same for the velocity.
    pub v: Vec<Vec<f64>>,
    /// Same for the acceleration.
    pub a: Vec<Vec<f64>>,
    /// The moments of each knot's unit spline (1 at that knot, 0 at the others).
    unit_moments: Vec<Vec<f64>>,
}

impl SplineBasis {
    /// The basis; the samples are `k ts` for `k = 0..=n` with `n = round(T / ts)` and
    /// `T = (knots - 1) spacing` (the caller checks that `T` is a multiple of `ts`).
    ///
    /// # Panics
    /// If `knots < 2`, or `spacing` or `ts` is not finite and positive.
    pub fn new(knots: usize, spacing: f64, ts: f64) -> Self {
        assert!(
            knots >= 2,
            "SplineBasis::new: knots = {knots} (expected >= 2)"
        );
        assert!(
            spacing.is_finite() && spacing > 0.0 && ts.is_finite() && ts > 0.0,
            "SplineBasis::new: spacing {spacing}, ts {ts} (expected finite, > 0)"
        );
        let duration = (knots - 1) as f64 * spacing;
        let n = (duration / ts).round() as usize;
        let times: Vec<f64> = (0..=n).map(|k| (k as f64 * ts).min(duration)).collect();
        let unit_moments = (0..knots)
            .map(|i| moments(&unit(knots, i), spacing))
            .collect();
        let mut b = SplineBasis {
            knots,
            spacing,
            q: Vec::with_capacity(times.len()),
            v: Vec::with_capacity(times.len()),
            a: Vec::with_capacity(times.len()),
            times: Vec::new(),
            unit_moments,
        };
        for &t in &times {
            let w = b.weights_at(t);
            b.q.push(w.iter().map(|x| x.0).collect());
            b.v.push(w.iter().map(|x| x.1).collect());
            b.a.push(w.iter().map(|x| x.2).collect());
        }
        b.times = times;
        b
    }

    /// The weights of the waypoints in the position, velocity and acceleration at any
    /// time `t` of the spline (clamped to its interval).
    pub fn weights_at(&self, t: f64) -> Vec<(f64, f64, f64)> {
        (0..self.knots)
            .map(|i| eval_with(&unit(self.knots, i), &self.unit_moments[i], self.spacing, t))
            .collect()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there is no sample (never: both ends are samples).
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Duration from the first waypoint to the last [s].
    pub fn duration(&self) -> f64 {
        (self.knots - 1) as f64 * self.spacing
    }
}

/// The unit vector `i` of length `n`.
fn unit(n: usize, i: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = 1.0;
    e
}

/// The moments (second derivatives at the knots) of the spline through `y` with knots
/// `h` apart and zero slope at both ends (Thomas algorithm on the tridiagonal system).
pub(crate) fn moments(y: &[f64], h: f64) -> Vec<f64> {
    let n = y.len();
    // Rows: 2 M0 + M1 = 6/h^2 (y1 - y0); M_{i-1} + 4 M_i + M_{i+1} = 6/h^2 (y_{i+1} - 2 y_i
    // + y_{i-1}); M_{n-2} + 2 M_{n-1} = -6/h^2 (y_{n-1} - y_{n-2}).
    let c = 6.0 / (h * h);
    let mut diag = vec![4.0; n];
    diag[0] = 2.0;
    diag[n - 1] = 2.0;
    let mut rhs: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 {
                c * (y[1] - y[0])
            } else if i == n - 1 {
                -c * (y[n - 1] - y[n - 2])
            } else {
                c * (y[i + 1] - 2.0 * y[i] + y[i - 1])
            }
        })
        .collect();
    // Forward elimination (off-diagonals are 1).
    for i in 1..n {
        let w = 1.0 / diag[i - 1];
        diag[i] -= w;
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - m[i + 1]) / diag[i];
    }
    m
}

/// Position, velocity and acceleration at `t` of the spline through `y` (knots `h`
/// apart) with moments `m`; `t` is clamped to the spline's interval.
pub(crate) fn eval_with(y: &[f64], m: &[f64], h: f64, t: f64) -> (f64, f64, f64) {
    let n = y.len();
    let t = t.clamp(0.0, (n - 1) as f64 * h);
    let i = ((t / h).floor() as usize).min(n - 2);
    let u = t - i as f64 * h;
    let w = h - u;
    let (mi, mj) = (m[i], m[i + 1]);
    let ci = y[i] / h - mi * h / 6.0;
    let cj = y[i + 1] / h - mj * h / 6.0;
    let q = mi * w.powi(3) / (6.0 * h) + mj * u.powi(3) / (6.0 * h) + ci * w + cj * u;
    let v = -mi * w * w / (2.0 * h) + mj * u * u / (2.0 * h) - ci + cj;
    let a = mi * w / h + mj * u / h;
    (q, v, a)
}

/// The exact extremes of the spline through `y` (knots `h` apart) over its whole
/// interval, not only at samples: `(min position, max position, max |velocity|)`.
/// Position extremes are at the knots or where the velocity (quadratic on each piece)
/// vanishes; speed extremes at the knots or where the acceleration (linear) vanishes.
pub(crate) fn extremes(y: &[f64], h: f64) -> (f64, f64, f64) {
    let m = moments(y, h);
    let n = y.len();
    let (mut lo, mut hi, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut visit = |t: f64| {
        let (q, v, _) = eval_with(y, &m, h, t);
        lo = lo.min(q);
        hi = hi.max(q);
        vmax = vmax.max(v.abs());
    };
    for i in 0..n - 1 {
        let t0 = i as f64 * h;
        visit(t0);
        let (mi, mj) = (m[i], m[i + 1]);
        // a(u) = mi (h-u)/h + mj u/h = 0
        if mi != mj {
            let u = mi * h / (mi - mj);
            if u > 0.0 && u < h {
                visit(t0 + u);
            }
        }
        // v(u) = -mi (h-u)^2/(2h) + mj u^2/(2h) + (y_{i+1} - y_i)/h - (mj - mi) h/6:
        // A u^2 + B u + C with A = (mj - mi)/(2h), B = mi, C = -mi h/2 + d
        let d = (y[i + 1] - y[i]) / h - (mj - mi) * h / 6.0;
        let (qa, qb, qc) = ((mj - mi) / (2.0 * h), mi, -mi * h / 2.0 + d);
        let mut roots = Vec::with_capacity(2);
        if qa.abs() < 1e-300 {
            if qb != 0.0 {
                roots.push(-qc / qb);
            }
        } else {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let s = disc.sqrt();
                roots.push((-qb + s) / (2.0 * qa));
                roots.push((-qb - s) / (2.0 * qa));
            }
        }
        for u in roots {
            if u > 0.0 && u < h {
                visit(t0 + u);
            }
        }
    }
    visit((n - 1) as f64 * h);
    (lo, hi, vmax)
}

/// Per piece of the spline through `y` (knots `h` apart, moments `m`), the times where
/// its position may have an extreme (the velocity's roots in the piece; the piece's
/// middle for a missing root) and where its velocity may (the acceleration's root, else
/// the middle): `(position times, velocity time)` per piece.
pub(crate) fn extreme_times(y: &[f64], m: &[f64], h: f64) -> Vec<([f64; 2], f64)> {
    (0..y.len() - 1)
        .map(|i| {
            let t0 = i as f64 * h;
            let mid = t0 + 0.5 * h;
            let (mi, mj) = (m[i], m[i + 1]);
            let vt = if mi != mj {
                let u = mi * h / (mi - mj);
                if u > 1e-6 * h && u < (1.0 - 1e-6) * h {
                    t0 + u
                } else {
                    mid
                }
            } else {
                mid
            };
            let d = (y[i + 1] - y[i]) / h - (mj - mi) * h / 6.0;
            let (qa, qb, qc) = ((mj - mi) / (2.0 * h), mi, -mi * h / 2.0 + d);
            let mut roots = [mid, mid];
            if qa.abs() < 1e-300 {
                if qb != 0.0 {
                    roots[0] = -qc / qb;
                }
            } else {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    let sq = disc.sqrt();
                    roots = [(-qb + sq) / (2.0 * qa), (-qb - sq) / (2.0 * qa)];
                }
            }
            // (a root at a knot is left out: the knots are samples, and the clamped ends'
            // zero velocity puts a root exactly there, which rounding moves in or out)
            let inside = |u: f64| {
                if u > 1e-6 * h && u < (1.0 - 1e-6) * h {
                    t0 + u
                } else {
                    mid
                }
            };
            ([inside(roots[0]), inside(roots[1])], vt)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_rests_and_is_twice_continuous() {
        let y = [0.3, -1.2, 0.8, 0.1];
        let h = 0.7;
        let m = moments(&y, h);
        for (i, &yi) in y.iter().enumerate() {
            let (q, _, _) = eval_with(&y, &m, h, i as f64 * h);
            assert!((q - yi).abs() < 1e-12, "knot {i}: {q} vs {yi}");
        }
        let (_, v0, _) = eval_with(&y, &m, h, 0.0);
        let (_, v3, _) = eval_with(&y, &m, h, 3.0 * h);
        assert!(v0.abs() < 1e-12 && v3.abs() < 1e-12, "{v0} {v3}");
        // Continuity of q, v, a across the inner knots (left and right limits).
        for i in 1..3 {
            let t = i as f64 * h;
            let l = eval_with(&y, &m, h, t - 1e-9);
            let r = eval_with(&y, &m, h, t + 1e-9);
            assert!((l.0 - r.0).abs() < 1e-8 && (l.1 - r.1).abs() < 1e-7);
            assert!((l.2 - r.2).abs() < 1e-6, "{l:?} {r:?}");
        }
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives() {
        let y = [0.0, 1.0, -0.5, 0.25, 0.0];
        let h = 0.5;
        let m = moments(&y, h);
        let e = 1e-6;
        for k in 1..40 {
            let t = k as f64 * 0.049;
            let (_, v, a) = eval_with(&y, &m, h, t);
            let (qp, vp, _) = eval_with(&y, &m, h, t + e);
            let (qm, vm, _) = eval_with(&y, &m, h, t - e);
            assert!((v - (qp - qm) / (2.0 * e)).abs() < 1e-7, "t {t}");
            assert!((a - (vp - vm) / (2.0 * e)).abs() < 1e-6, "t {t}");
        }
    }

    #[test]
    fn basis_rows_reproduce_the_spline() {
        let y = [0.2, -0.4, 0.9];
        let b = SplineBasis::new(3, 1.5, 0.02);
        assert_eq!(b.len(), 151);
        let m = moments(&y, 1.5);
        for s in [0, 17, 75, 150] {
            let (q, v, a) = eval_with(&y, &m, 1.5, b.times[s]);
            let dot = |r: &[f64]| r.iter().zip(&y).map(|(w, y)| w * y).sum::<f64>();
            assert!((dot(&b.q[s]) - q).abs() < 1e-12);
            assert!((dot(&b.v[s]) - v).abs() < 1e-12);
            assert!((dot(&b.a[s]) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn extremes_bound_a_dense_sampling() {
        let y = [0.0, 1.0, -1.0, 0.5];
        let h = 1.0;
        let (lo, hi, vmax) = extremes(&y, h);
        let m = moments(&y, h);
        let (mut dlo, mut dhi, mut dv) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for k in 0..=300_000 {
            let (q, v, _) = eval_with(&y, &m, h, k as f64 * 1e-5);
            dlo = dlo.min(q);
            dhi = dhi.max(q);
            dv = dv.max(v.abs());
        }
        // The exact extremes are at least the sampled ones and within the sampling error.
        assert!(lo <= dlo + 1e-15 && dlo - lo < 1e-8, "{lo} {dlo}");
        assert!(hi >= dhi - 1e-15 && hi - dhi < 1e-8, "{hi} {dhi}");
        assert!(vmax >= dv - 1e-15 && vmax - dv < 1e-8, "{vmax} {dv}");
        // The spline overshoots its waypoints: the extremes are not the knots'.
        assert!(hi > 1.0 + 1e-3 && lo < -1.0 - 1e-3);
    }
}
