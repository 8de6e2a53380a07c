//! Signed distances between the primitives of the self-collision model, written by
//! hand (see the module docs of [`crate::collision`] for why not parry3d).
//!
//! Two solids: a [`Solid::Capsule`] (the points within `radius` of a segment; a ball
//! when the segment is a point) and a [`Solid::Box`]. What is exact and what is a bound:
//!
//! | pair | distance |
//! |---|---|
//! | capsule-capsule (and balls) | exact: segment-segment distance minus the radii; when they overlap, minus the depth `r1 + r2 - d` |
//! | capsule-box | exact to [`TOLERANCE`] when apart: the signed distance of a point to a box is convex, so its minimum along the segment is found by golden-section search, then lowered by [`TOLERANCE`]; negative inside (then a depth measure, not the exact penetration depth) |
//! | box-box | a lower bound: the largest of the gap along the 15 separating axes (the faces' normals and the cross products of edges; exact face to face, and its sign is exact: negative if and only if the boxes overlap) and of each box in turn replaced by its bounding capsule (along its longest axis, radius the half diagonal of the other two sides) against the other box exactly. Below the true distance when the closest features are an edge or corner against a face edge-on, by at most the bounding capsules' excess |
//!
//! Every value is a lower bound of the true distance between the solids given (never
//! larger, up to rounding), so a test `distance < margin` can only over-report a
//! collision. All functions are symmetric in their arguments (up to rounding).

/// A point or vector (m).
pub(crate) type P3 = [f64; 3];

/// How far above its minimum a capsule-box search may stop (m); the result is lowered
/// by as much, so that it stays a lower bound.
pub(crate) const TOLERANCE: f64 = 1e-9;

/// A solid in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// The points within `radius` of the segment `[a, b]` (a ball when `a == b`).
    Capsule {
        /// One end of the segment.
        a: P3,
        /// The other end.
        b: P3,
        /// Radius (m, >= 0).
        radius: f64,
    },
    /// A box.
    Box {
        /// Centre.
        center: P3,
        /// Its axes, as the columns of a rotation (row-major `rot[row][col]`).
        rot: [[f64; 3]; 3],
        /// Half side lengths along those axes (m, >= 0).
        half: P3,
    },
}

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn lerp(a: P3, b: P3, t: f64) -> P3 {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}
fn norm(a: P3) -> f64 {
    dot(a, a).sqrt()
}

/// The closest points of the segments `[p1, q1]` and `[p2, q2]`: `(d2, s, t)` with
/// `d2` the squared distance between `p1 + s (q1 - p1)` and `p2 + t (q2 - p2)`,
/// `s, t` in `[0, 1]` (Ericson, Real-Time Collision Detection, 5.1.9). Parallel
/// segments have many closest pairs; one of them is returned.
pub fn segment_segment(p1: P3, q1: P3, p2: P3, q2: P3) -> (f64, f64, f64) {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    // Below this a segment is a point (lengths below 1e-12 m).
    const POINT: f64 = 1e-24;
    let (s, t) = if a <= POINT && e <= POINT {
        (0.0, 0.0)
    } else if a <= POINT {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = dot(d1, r);
        if e <= POINT {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            // Parallel (to rounding): s = 0, t and s adjusted below.
            let mut s = if denom > 1e-14 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            // Nearly parallel (within 1e-3 rad): the formula above loses digits; the
            // closest pair then also involves an end point, unless the segments cross
            // (then the formula is right to the angle times the length).
            if denom <= 1e-6 * a * e {
                let mut best = (s, t);
                let mut d2 = {
                    let d = sub(lerp(p1, q1, s), lerp(p2, q2, t));
                    dot(d, d)
                };
                let ends = [
                    (p1, 0.0, true),
                    (q1, 1.0, true),
                    (p2, 0.0, false),
                    (q2, 1.0, false),
                ];
                for (x, u, first) in ends {
                    let (seg_a, seg_b) = if first { (p2, q2) } else { (p1, q1) };
                    let dir = sub(seg_b, seg_a);
                    let v = (dot(sub(x, seg_a), dir) / dot(dir, dir)).clamp(0.0, 1.0);
                    let d = sub(x, lerp(seg_a, seg_b, v));
                    if dot(d, d) < d2 {
                        d2 = dot(d, d);
                        best = if first { (u, v) } else { (v, u) };
                    }
                }
                (s, t) = best;
            }
            (s, t)
        }
    };
    let d = sub(lerp(p1, q1, s), lerp(p2, q2, t));
    (dot(d, d), s, t)
}

/// Signed distance from `p` to a box (negative inside: minus the distance to the
/// nearest face).
pub(crate) fn point_box(p: P3, center: P3, rot: &[[f64; 3]; 3], half: P3) -> f64 {
    let d = sub(p, center);
    // Coordinates in the box frame: rot^T d.
    let local: P3 = std::array::from_fn(|k| rot[0][k] * d[0] + rot[1][k] * d[1] + rot[2][k] * d[2]);
    let q: P3 = std::array::from_fn(|k| local[k].abs() - half[k]);
    let outside = norm(q.map(|x| x.max(0.0)));
    let inside = q[0].max(q[1]).max(q[2]).min(0.0);
    outside + inside
}

/// The smallest signed distance from the segment `[a, b]` to a box, to within
/// [`TOLERANCE`] above (the function along the segment is convex: golden-section
/// search, the ends included).
fn segment_box(a: P3, b: P3, center: P3, rot: &[[f64; 3]; 3], half: P3) -> f64 {
    let f = |t: f64| point_box(lerp(a, b, t), center, rot, half);
    let len = norm(sub(b, a));
    let mut best = f(0.0).min(f(1.0));
    if len <= TOLERANCE {
        return best;
    }
    const G: f64 = 0.618_033_988_749_894_9;
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut x1, mut x2) = (1.0 - G, G);
    let (mut f1, mut f2) = (f(x1), f(x2));
    // The search keeps the minimiser in [lo, hi]; f is 1-Lipschitz in the point, so a
    // sample within (hi - lo) * len of it is within as much of the minimum.
    while (hi - lo) * len > TOLERANCE {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - G * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + G * (hi - lo);
            f2 = f(x2);
        }
    }
    best = best.min(f1).min(f2);
    best - TOLERANCE
}

/// The capsule enclosing a box: along its longest axis, from face to face, of radius
/// the half diagonal of the other two sides (it contains the box; it reaches beyond
/// the two end faces by that radius).
pub(crate) fn box_capsule(center: P3, rot: &[[f64; 3]; 3], half: P3) -> (P3, P3, f64) {
    let k = (0..3).fold(0, |m, i| if half[i] > half[m] { i } else { m });
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let axis: P3 = std::array::from_fn(|r| rot[r][k] * half[k]);
    let a = sub(center, axis);
    let b: P3 = std::array::from_fn(|r| center[r] + axis[r]);
    (a, b, half[i].hypot(half[j]))
}

/// A lower bound of the signed distance between two solids (see the module docs: exact
/// but for box-box pairs); negative when they overlap.
pub(crate) fn distance(x: &Solid, y: &Solid) -> f64 {
    use Solid::{Box, Capsule};
    match (x, y) {
        (
            Capsule { a, b, radius },
            Capsule {
                a: c,
                b: d,
                radius: r,
            },
        ) => segment_segment(*a, *b, *c, *d).0.sqrt() - radius - r,
        (Capsule { a, b, radius }, Box { center, rot, half })
        | (Box { center, rot, half }, Capsule { a, b, radius }) => {
            segment_box(*a, *b, *center, rot, *half) - radius
        }
        (
            Box { center, rot, half },
            Box {
                center: c2,
                rot: r2,
                half: h2,
            },
        ) => {
            let sat = separating_gap(*center, rot, *half, *c2, r2, *h2);
            let (a, b, r) = box_capsule(*center, rot, *half);
            let one = segment_box(a, b, *c2, r2, *h2) - r;
            let (a, b, r) = box_capsule(*c2, r2, *h2);
            let other = segment_box(a, b, *center, rot, *half) - r;
            sat.max(one).max(other)
        }
    }
}

/// The largest gap between the projections of two boxes on the 15 separating axes
/// (each box's 3 axes, and the 9 cross products of one's with the other's): a lower
/// bound of their distance (a gap along a unit vector is at most the distance),
/// negative if and only if they overlap.
fn separating_gap(c1: P3, r1: &[[f64; 3]; 3], h1: P3, c2: P3, r2: &[[f64; 3]; 3], h2: P3) -> f64 {
    let col = |r: &[[f64; 3]; 3], k: usize| -> P3 { [r[0][k], r[1][k], r[2][k]] };
    let d = sub(c2, c1);
    let gap = |u: P3| -> f64 {
        let reach =
            |r: &[[f64; 3]; 3], h: P3| (0..3).map(|k| h[k] * dot(u, col(r, k)).abs()).sum::<f64>();
        dot(u, d).abs() - reach(r1, h1) - reach(r2, h2)
    };
    let mut best = f64::NEG_INFINITY;
    for k in 0..3 {
        best = best.max(gap(col(r1, k))).max(gap(col(r2, k)));
        for l in 0..3 {
            let (a, b) = (col(r1, k), col(r2, l));
            let u = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            let n = norm(u);
            // Parallel edges: their axis is among the faces' normals already.
            if n > 1e-9 {
                best = best.max(gap(u.map(|x| x / n)));
            }
        }
    }
    best
}

/// Whether the two solids are at least `bound` apart by a cheap test: the distance
/// of a capsule's segment to a box's bounding ball (a box pair is never decided here).
/// `false` means "maybe closer": [`distance`] decides.
pub(crate) fn surely_apart(x: &Solid, y: &Solid, bound: f64) -> bool {
    let (a, b, radius, center, half) = match (x, y) {
        (Solid::Capsule { a, b, radius }, Solid::Box { center, half, .. })
        | (Solid::Box { center, half, .. }, Solid::Capsule { a, b, radius }) => {
            (a, b, radius, center, half)
        }
        _ => return false,
    };
    let reach = bound + radius + norm(*half);
    reach < 0.0 || segment_segment(*a, *b, *center, *center).0 >= reach * reach
}

/// A ball enclosing the solid: centre and radius.
pub(crate) fn bounding_ball(x: &Solid) -> (P3, f64) {
    match x {
        Solid::Capsule { a, b, radius } => (lerp(*a, *b, 0.5), 0.5 * norm(sub(*b, *a)) + radius),
        Solid::Box { center, half, .. } => (*center, norm(*half)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const I: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    fn seg(p1: P3, q1: P3, p2: P3, q2: P3) -> f64 {
        let d = segment_segment(p1, q1, p2, q2).0.sqrt();
        // Symmetric in the order of the segments and of their ends.
        for other in [
            segment_segment(p2, q2, p1, q1),
            segment_segment(q1, p1, p2, q2),
            segment_segment(p1, q1, q2, p2),
        ] {
            assert!(
                (other.0.sqrt() - d).abs() < 1e-12,
                "{d} vs {}",
                other.0.sqrt()
            );
        }
        d
    }

    fn sym(x: &Solid, y: &Solid) -> f64 {
        let d = distance(x, y);
        assert!(
            (distance(y, x) - d).abs() < 1e-12,
            "{d} vs {}",
            distance(y, x)
        );
        d
    }

    #[test]
    fn segments_by_hand() {
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        // Parallel, overlapping along x, 0.3 apart in y.
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [0.5, 0.3, 0.0], [2.0, 0.3, 0.0]),
            0.3,
        );
        // Parallel, disjoint along x: end to end, sqrt(0.5^2 + 0.3^2).
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [1.5, 0.3, 0.0], [2.0, 0.3, 0.0]),
            0.34f64.sqrt(),
        );
        // Collinear, with a gap of 0.25.
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [1.25, 0.0, 0.0], [2.0, 0.0, 0.0]),
            0.25,
        );
        // Crossing at right angles, 0.2 apart in z: the interior points.
        let (d2, s, t) =
            segment_segment([0.0; 3], [1.0, 0.0, 0.0], [0.4, -1.0, 0.2], [0.4, 1.0, 0.2]);
        close(d2.sqrt(), 0.2);
        close(s, 0.4);
        close(t, 0.5);
        // Intersecting: zero.
        close(
            seg([0.0; 3], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
        );
        // Touching at an end point (T shape).
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 1.0, 0.0]),
            0.0,
        );
        // End point to interior: the end of the second is closest, 0.5 above the first.
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [0.3, 0.0, 0.5], [0.3, 0.0, 2.0]),
            0.5,
        );
        // Skew, both clamped at ends: (1, 0, 0) to (2, 1, 1).
        close(
            seg([0.0; 3], [1.0, 0.0, 0.0], [2.0, 1.0, 1.0], [2.0, 3.0, 1.0]),
            3f64.sqrt(),
        );
        // Degenerate: point-point, point-segment.
        close(
            seg(
                [1.0, 2.0, 3.0],
                [1.0, 2.0, 3.0],
                [1.0, 2.0, 4.0],
                [1.0, 2.0, 4.0],
            ),
            1.0,
        );
        close(
            seg(
                [0.0, 0.5, 0.0],
                [0.0, 0.5, 0.0],
                [-1.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
            ),
            0.5,
        );
    }

    #[test]
    fn capsules_balls_and_boxes() {
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        let ball = |c: P3, r: f64| Solid::Capsule {
            a: c,
            b: c,
            radius: r,
        };
        let cap = |a: P3, b: P3, r: f64| Solid::Capsule { a, b, radius: r };
        let unit_box = Solid::Box {
            center: [0.0; 3],
            rot: I,
            half: [0.5, 0.5, 0.5],
        };
        // Ball-ball: 1 apart, radii 0.2 and 0.3.
        close(sym(&ball([0.0; 3], 0.2), &ball([0.0, 0.0, 1.0], 0.3)), 0.5);
        // Sphere-capsule: the ball above the middle of the capsule, and past its end.
        let c = cap([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1);
        close(sym(&ball([0.0, 0.5, 0.0], 0.2), &c), 0.2);
        close(sym(&ball([2.0, 0.0, 0.0], 0.2), &c), 0.7);
        // Overlap: negative, the depth.
        close(sym(&ball([0.0, 0.15, 0.0], 0.2), &c), -0.15);
        // Ball-box: exact, to a face, an edge, a corner, and inside.
        close(sym(&ball([1.5, 0.0, 0.0], 0.25), &unit_box), 0.75);
        close(sym(&ball([1.5, 1.5, 0.0], 0.0), &unit_box), 2f64.sqrt());
        close(
            sym(&ball([1.5, 1.5, 1.5], 0.1), &unit_box),
            3f64.sqrt() - 0.1,
        );
        close(sym(&ball([0.3, 0.0, 0.0], 0.0), &unit_box), -0.2);
        // Capsule-box: the segment passes 0.4 above the top face, diagonally.
        close(
            sym(&cap([-2.0, -1.0, 0.9], [2.0, 1.0, 0.9], 0.1), &unit_box),
            0.3,
        );
        // A segment whose closest point is interior and off the faces' centres: along
        // the line x = 1, z = 1 (an edge's parallel), distance sqrt(0.5^2 + 0.5^2).
        close(
            sym(&cap([1.0, -3.0, 1.0], [1.0, 3.0, 1.0], 0.0), &unit_box),
            0.5f64.sqrt(),
        );
        // Rotated box: a quarter turn about z swaps the half widths.
        let rz = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let long = Solid::Box {
            center: [0.0; 3],
            rot: rz,
            half: [1.0, 0.1, 0.1],
        };
        close(sym(&ball([0.0, 1.5, 0.0], 0.0), &long), 0.5);
        close(sym(&ball([1.5, 0.0, 0.0], 0.0), &long), 1.4);
        // Box-box face to face: exact (the separating axis x); thin slabs, whose
        // bounding capsules alone would give 0.49.
        let slab = |x: f64| Solid::Box {
            center: [x, 0.0, 0.0],
            rot: I,
            half: [0.01, 0.5, 0.5],
        };
        close(sym(&slab(0.0), &slab(1.0)), 0.98);
        let cube = |c: P3| Solid::Box {
            center: c,
            rot: I,
            half: [0.5; 3],
        };
        close(sym(&cube([0.0; 3]), &cube([1.5, 0.2, -0.1])), 0.5);
        // Edge to edge, diagonally (true distance sqrt(2) * 0.5): a bound below it,
        // positive.
        let d = sym(&cube([0.0; 3]), &cube([1.5, 1.5, 0.0]));
        assert!(d > 0.0 && d <= 0.5 * 2f64.sqrt() + 1e-12, "{d}");
        // A cube turned 45 degrees about z, its edge 0.2 from the other's face:
        // the separating axis x gives it exactly.
        let c = std::f64::consts::FRAC_1_SQRT_2;
        let turned = Solid::Box {
            center: [0.7 + c, 0.0, 0.0],
            rot: [[c, -c, 0.0], [c, c, 0.0], [0.0, 0.0, 1.0]],
            half: [0.5; 3],
        };
        close(sym(&cube([0.0; 3]), &turned), 0.2);
        // Overlapping boxes: negative.
        assert!(sym(&cube([0.0; 3]), &cube([0.9, 0.0, 0.0])) < 0.0);
    }

    #[test]
    fn bounding_capsule_contains_the_box() {
        let rot = figaroh_codegen::spatial::rpy_to_matrix([0.3, -0.7, 1.1]);
        let (center, half) = ([0.2, -0.1, 0.4], [0.3, 0.05, 0.12]);
        let (a, b, r) = box_capsule(center, &rot, half);
        for c in 0..8 {
            let local: P3 =
                std::array::from_fn(|k| if c >> k & 1 == 1 { half[k] } else { -half[k] });
            let p: P3 = std::array::from_fn(|i| {
                center[i] + (0..3).map(|k| rot[i][k] * local[k]).sum::<f64>()
            });
            let d = segment_segment(p, p, a, b).0.sqrt();
            assert!(d <= r + 1e-12, "corner {c}: {d} > {r}");
            assert!(point_box(p, center, &rot, half).abs() < 1e-12);
        }
    }
}
