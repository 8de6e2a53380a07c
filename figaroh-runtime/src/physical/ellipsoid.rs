//! Bounding ellipsoids of the bodies: where each body's mass may be.
//!
//! A body's mass lies in the ellipsoid `E = {x : (x - c)^T S^-1 (x - c) <= 1}` only if
//! `tr(J Q) >= 0` with `J` its pseudo-inertia and
//! `Q = [[-S^-1, S^-1 c], [c^T S^-1, 1 - c^T S^-1 c]]` (Wensing, Kim & Slotine, RA-L
//! 2017): `tr(J Q) = int (1 - (x - c)^T S^-1 (x - c)) dm`. With `J >= 0` this is exactly
//! the condition for a mass distribution inside `E` to exist; it bounds every
//! principal moment from above and keeps the centre of mass inside `E`. It is linear
//! in the standard parameters.
//!
//! Each body's ellipsoid comes, in this order, from the project (`physical.ellipsoids`),
//! from the URDF's collision primitives of the body's links (`<box>`, `<cylinder>`,
//! `<sphere>`; meshes are not read), or from the body's kinematic extent: its joint
//! origin, the origins of its child joints and of the frames fixed to it, and its
//! nominal centre of mass. The points (primitives: box corners, 16 points on each
//! cylinder rim, the 14 axis and diagonal points of a sphere) are enclosed by the
//! ellipsoid of their principal axes: in the frame of the points' principal
//! directions, the box of their extent `e_k` (half widths) is inside the ellipsoid of
//! semi-axes `sqrt(3) e_k`, to which the margin is added (collision primitives: 1 cm;
//! kinematic extent: the larger of 5 cm and a quarter of the largest extent, since a
//! link's shell reaches beyond its joint axes).
//!
//! The URDF's own body (the prior's reference) is then made to fit its ellipsoid at
//! least as loosely as a uniform solid filling it: where the mean level of its mass,
//! `(1/m) int (x - c)^T S^-1 (x - c) dm`, exceeds 3/5 (a uniform solid's), the
//! semi-axes are scaled up until it is 3/5 ([`Ellipsoid::holding`]). URDF inertias are
//! often not those of the collision shapes, and a kinematic extent misses a link's
//! shell: without this the UR10's shoulder and wrist bodies of its URDF lie outside
//! their ellipsoids, and the constraint would push every identified body away from the
//! prior it is pulled to. Project ellipsoids are taken as given.

use figaroh_codegen::model::{collision_geometry, Shape};
use figaroh_codegen::model::{FrameKind, Model};
use figaroh_codegen::spatial::{rpy_to_matrix, Mat3, Se3, Vec3};
use nalgebra::{Matrix3, Matrix4, Vector3};

/// Margin added to the semi-axes of an ellipsoid from collision primitives (m).
pub const COLLISION_MARGIN: f64 = 0.01;
/// Smallest margin added to the semi-axes of an ellipsoid from the kinematic extent (m).
pub const KINEMATIC_MARGIN: f64 = 0.05;

/// Where an ellipsoid comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EllipsoidSource {
    /// `physical.ellipsoids` of the project.
    Project,
    /// The URDF's collision primitives of the body's links.
    Collision,
    /// The body's joint, child joints, frames and nominal centre of mass.
    Kinematic,
}

impl EllipsoidSource {
    /// The name in reports.
    pub fn name(self) -> &'static str {
        match self {
            EllipsoidSource::Project => "project",
            EllipsoidSource::Collision => "collision",
            EllipsoidSource::Kinematic => "kinematic",
        }
    }
}

/// An ellipsoid in a body's joint frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipsoid {
    /// Centre (m).
    pub center: [f64; 3],
    /// Principal directions, as the columns of a rotation.
    pub axes: [[f64; 3]; 3],
    /// Semi-axes along them (m, > 0).
    pub semi_axes: [f64; 3],
    /// Where it comes from.
    pub source: EllipsoidSource,
}

impl Ellipsoid {
    /// `S` of `(x - c)^T S^-1 (x - c) <= 1`.
    fn shape(&self) -> Matrix3<f64> {
        let r = Matrix3::from_fn(|i, j| self.axes[i][j]);
        let d = Matrix3::from_diagonal(&Vector3::from_fn(|k, _| self.semi_axes[k].powi(2)));
        r * d * r.transpose()
    }

    /// The 4x4 `Q` of `tr(J Q) >= 0`.
    pub fn q_matrix(&self) -> Matrix4<f64> {
        let r = Matrix3::from_fn(|i, j| self.axes[i][j]);
        let dinv = Matrix3::from_diagonal(&Vector3::from_fn(|k, _| self.semi_axes[k].powi(-2)));
        let sinv = r * dinv * r.transpose();
        let c = Vector3::from(self.center);
        let sc = sinv * c;
        let mut q = Matrix4::zeros();
        for i in 0..3 {
            for j in 0..3 {
                q[(i, j)] = -sinv[(i, j)];
            }
            q[(i, 3)] = sc[i];
            q[(3, i)] = sc[i];
        }
        q[(3, 3)] = 1.0 - c.dot(&sc);
        q
    }

    /// `(x - c)^T S^-1 (x - c)`: at most 1 inside.
    pub fn level(&self, x: [f64; 3]) -> f64 {
        let d = Vector3::from(x) - Vector3::from(self.center);
        let s = self.shape();
        s.try_inverse().map_or(f64::INFINITY, |si| d.dot(&(si * d)))
    }

    /// The pseudo-inertia of a uniform solid filling the ellipsoid scaled by `scale`,
    /// of mass `m`: `[[m/5 R diag(a^2) R^T + m c c^T, m c], [m c^T, m]]`.
    pub fn solid_pseudo_inertia(&self, m: f64, scale: f64) -> Matrix4<f64> {
        let s = self.shape() * (m * scale * scale / 5.0);
        let c = Vector3::from(self.center);
        let mut j = Matrix4::zeros();
        for i in 0..3 {
            for k in 0..3 {
                j[(i, k)] = s[(i, k)] + m * c[i] * c[k];
            }
            j[(i, 3)] = m * c[i];
            j[(3, i)] = m * c[i];
        }
        j[(3, 3)] = m;
        j
    }

    /// `(1/m) int (x - c)^T S^-1 (x - c) dm` of the body of standard parameters `p`
    /// (the mean level of its mass; `tr(J Q) = m (1 - level)`); `None` without mass.
    pub fn mean_level(&self, p: &figaroh_codegen::model::StdParams) -> Option<f64> {
        let m = p[0];
        if m.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let q = self.q_matrix();
        Some(1.0 - (super::inertia::pseudo_inertia(p) * q).trace() / m)
    }

    /// This ellipsoid with its semi-axes scaled (by at least 1) so that the body `p`
    /// has a mean level of at most 3/5, a uniform solid's filling it; the factor. A
    /// body without mass or with an unphysical second moment leaves it as it is.
    pub fn holding(mut self, p: &figaroh_codegen::model::StdParams) -> (Ellipsoid, f64) {
        const SOLID: f64 = 0.6;
        match self.mean_level(p) {
            Some(l) if l.is_finite() && l > SOLID => {
                let f = (l / SOLID).sqrt();
                for a in &mut self.semi_axes {
                    *a *= f;
                }
                (self, f)
            }
            _ => (self, 1.0),
        }
    }

    /// The ellipsoid enclosing `points` (see the module docs), its semi-axes grown by
    /// `margin`.
    pub fn enclosing(points: &[[f64; 3]], margin: f64, source: EllipsoidSource) -> Ellipsoid {
        let n = points.len().max(1) as f64;
        let mean = points
            .iter()
            .fold(Vector3::zeros(), |a, p| a + Vector3::from(*p))
            / n;
        let mut cov = Matrix3::zeros();
        for p in points {
            let d = Vector3::from(*p) - mean;
            cov += d * d.transpose();
        }
        let eig = cov.symmetric_eigen();
        let mut r = eig.eigenvectors;
        if r.determinant() < 0.0 {
            r.column_mut(2).neg_mut();
        }
        // Extent along each principal direction, and the box centre.
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in points {
            let local = r.transpose() * (Vector3::from(*p) - mean);
            for k in 0..3 {
                lo[k] = lo[k].min(local[k]);
                hi[k] = hi[k].max(local[k]);
            }
        }
        if points.is_empty() {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        let mid = Vector3::from_fn(|k, _| 0.5 * (lo[k] + hi[k]));
        let center = mean + r * mid;
        let semi_axes = std::array::from_fn(|k| 3f64.sqrt() * 0.5 * (hi[k] - lo[k]) + margin);
        Ellipsoid {
            center: [center[0], center[1], center[2]],
            axes: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
            semi_axes,
            source,
        }
    }
}

/// The collision primitives of a URDF, as points in each link's frame (by link name).
/// Links without primitives (meshes only, or no `<collision>`) are absent. The URDF was
/// validated by the model's loader; the primitives are read by
/// `figaroh_codegen::model::collision_geometry`, and a malformed one is skipped
/// here (the bound is then the kinematic one, or the other primitives').
pub fn collision_points(urdf: &str) -> std::collections::HashMap<String, Vec<[f64; 3]>> {
    let mut out: std::collections::HashMap<String, Vec<[f64; 3]>> =
        std::collections::HashMap::new();
    let Ok(geometry) = collision_geometry(urdf, "") else {
        return out;
    };
    for p in &geometry.primitives {
        let local = shape_points(&p.shape);
        out.entry(p.link.clone())
            .or_default()
            .extend(local.into_iter().map(|x| point_in(&p.origin, x)));
    }
    out
}

/// Points of a primitive in its own frame whose enclosing ellipsoid encloses it: box
/// corners, 16 points on each cylinder rim, the 14 axis and diagonal points of a sphere
/// (of each end sphere of a capsule).
fn shape_points(shape: &Shape) -> Vec<[f64; 3]> {
    let ball = |r: f64, z: f64| {
        let d = r / 3f64.sqrt();
        let mut p = Vec::new();
        for k in 0..3 {
            for s in [-r, r] {
                let mut v = [0.0, 0.0, z];
                v[k] += s;
                p.push(v);
            }
        }
        for c in 0..8 {
            p.push(std::array::from_fn(|k| {
                let base = if k == 2 { z } else { 0.0 };
                base + if c >> k & 1 == 1 { d } else { -d }
            }));
        }
        p
    };
    match *shape {
        Shape::Box { size } => (0..8)
            .map(|c| std::array::from_fn(|k| if c >> k & 1 == 1 { 0.5 } else { -0.5 } * size[k]))
            .collect(),
        Shape::Cylinder {
            radius: r,
            length: l,
        } => (0..32)
            .map(|i| {
                let a = std::f64::consts::PI * (i % 16) as f64 / 8.0;
                let z = if i < 16 { -0.5 * l } else { 0.5 * l };
                [r * a.cos(), r * a.sin(), z]
            })
            .collect(),
        Shape::Sphere { radius } => ball(radius, 0.0),
        Shape::Capsule { radius, length } => {
            let mut p = ball(radius, -0.5 * length);
            p.extend(ball(radius, 0.5 * length));
            p
        }
    }
}

fn point_in(m: &Se3<f64>, p: [f64; 3]) -> [f64; 3] {
    m.act_point(&Vec3(p)).0
}

/// Every body's ellipsoid (index = joint): from `collision` (the URDF's primitives, by
/// link, from [`collision_points`]) when one of the body's links has some, else from
/// its kinematic extent, grown where needed to hold the model's own body loosely
/// ([`Ellipsoid::holding`]). Bodies without mass in the model and without primitives
/// get one too (the identification may give them mass).
pub fn body_ellipsoids(
    model: &Model,
    collision: &std::collections::HashMap<String, Vec<[f64; 3]>>,
) -> Vec<Ellipsoid> {
    (0..model.n_bodies())
        .map(|b| {
            // The links moving with this body, placed in its joint frame.
            let links: Vec<(&str, &Se3<f64>)> = model
                .frames
                .iter()
                .filter(|f| f.kind == FrameKind::Body && f.parent_joint == Some(b))
                .map(|f| (f.name.as_str(), &f.placement))
                .collect();
            let mut pts: Vec<[f64; 3]> = Vec::new();
            for (name, place) in &links {
                if let Some(p) = collision.get(*name) {
                    pts.extend(p.iter().map(|&x| point_in(place, x)));
                }
            }
            let nominal = model.joints[b].body.to_params();
            if !pts.is_empty() {
                return Ellipsoid::enclosing(&pts, COLLISION_MARGIN, EllipsoidSource::Collision)
                    .holding(&nominal)
                    .0;
            }
            let mut pts = vec![[0.0; 3]];
            pts.extend(
                model
                    .joints
                    .iter()
                    .filter(|j| j.parent == Some(b))
                    .map(|j| j.placement.trans.0),
            );
            pts.extend(
                model
                    .frames
                    .iter()
                    .filter(|f| f.parent_joint == Some(b))
                    .map(|f| f.placement.trans.0),
            );
            let body = &model.joints[b].body;
            if body.mass > 0.0 {
                pts.push(body.com);
            }
            let probe = Ellipsoid::enclosing(&pts, 0.0, EllipsoidSource::Kinematic);
            let largest = probe.semi_axes.iter().fold(0.0f64, |a, &s| a.max(s)) / 3f64.sqrt();
            let margin = KINEMATIC_MARGIN.max(0.25 * 2.0 * largest);
            Ellipsoid::enclosing(&pts, margin, EllipsoidSource::Kinematic)
                .holding(&nominal)
                .0
        })
        .collect()
}

/// An ellipsoid of the project: centre, semi-axes and the roll-pitch-yaw of its axes in
/// the joint frame.
pub(super) fn from_project(center: [f64; 3], semi_axes: [f64; 3], rpy: [f64; 3]) -> Ellipsoid {
    let r = Mat3(rpy_to_matrix(rpy));
    Ellipsoid {
        center,
        axes: r.0,
        semi_axes,
        source: EllipsoidSource::Project,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Q matrix: `tr(J Q)` of a point mass is `m (1 - level)`, and a uniform solid
    /// ellipsoid's pseudo-inertia satisfies it with margin `m (1 - 3/5 scale^2)`.
    #[test]
    fn trace_condition_of_points_and_solids() {
        let e = from_project([0.1, -0.2, 0.3], [0.2, 0.1, 0.05], [0.3, -0.2, 0.5]);
        let q = e.q_matrix();
        for x in [[0.1, -0.2, 0.3], [0.25, -0.1, 0.32], [0.5, 0.0, 0.0]] {
            let m = 2.0;
            let v = nalgebra::Vector4::new(x[0], x[1], x[2], 1.0);
            let j = v * v.transpose() * m;
            let t = (j * q).trace();
            assert!((t - m * (1.0 - e.level(x))).abs() < 1e-12, "{t}");
        }
        let j = e.solid_pseudo_inertia(3.0, 1.0);
        // int (1 - u^T u) over the unit ball, per unit mass: 1 - 3/5.
        assert!(((j * q).trace() - 3.0 * 0.4).abs() < 1e-12);
        let j = e.solid_pseudo_inertia(3.0, 0.5);
        assert!(((j * q).trace() - 3.0 * (1.0 - 0.6 * 0.25)).abs() < 1e-12);
    }

    fn params_of(j: &Matrix4<f64>) -> figaroh_codegen::model::StdParams {
        let d = nalgebra::DMatrix::from_column_slice(4, 4, j.as_slice());
        crate::physical::problem::params_of_pseudo_inertia(&d)
    }

    /// `holding`: a body wider than the ellipsoid grows it to a mean level of exactly
    /// 3/5 (a uniform solid filling it); a body well inside leaves it alone.
    #[test]
    fn holding_grows_to_a_solid_fit() {
        let e = from_project([0.0, 0.0, 0.1], [0.05, 0.05, 0.1], [0.0, 0.0, 0.0]);
        // A uniform solid ellipsoid of semi-axes (0.1, 0.2, 0.3) at the same centre.
        let big = from_project([0.0, 0.0, 0.1], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0]);
        let j = big.solid_pseudo_inertia(2.0, 1.0);
        let p = params_of(&j);
        assert!(e.mean_level(&p).unwrap() > 0.6);
        let (g, f) = e.clone().holding(&p);
        assert!(f > 1.0);
        assert!((g.mean_level(&p).unwrap() - 0.6).abs() < 1e-12);
        for k in 0..3 {
            assert!((g.semi_axes[k] - f * e.semi_axes[k]).abs() < 1e-15);
        }
        // Its own uniform solid at half the size: level 0.15, unchanged.
        let small = e.solid_pseudo_inertia(1.0, 0.5);
        let p = params_of(&small);
        assert!((e.mean_level(&p).unwrap() - 0.15).abs() < 1e-12);
        assert_eq!(e.clone().holding(&p), (e.clone(), 1.0));
        // No mass: unchanged.
        assert_eq!(e.clone().holding(&[0.0; 10]), (e, 1.0));
    }

    #[test]
    fn enclosing_contains_the_points() {
        let pts = [
            [0.0, 0.0, 0.0],
            [0.3, 0.1, 0.0],
            [0.1, -0.2, 0.05],
            [0.2, 0.0, 0.4],
        ];
        let e = Ellipsoid::enclosing(&pts, 0.0, EllipsoidSource::Kinematic);
        for p in pts {
            assert!(e.level(p) <= 1.0 + 1e-12, "{}", e.level(p));
        }
        // One point: a ball of the margin around it.
        let e = Ellipsoid::enclosing(&[[1.0, 2.0, 3.0]], 0.05, EllipsoidSource::Kinematic);
        assert_eq!(e.center, [1.0, 2.0, 3.0]);
        assert!(e.semi_axes.iter().all(|&s| (s - 0.05).abs() < 1e-15));
    }

    #[test]
    fn collision_primitives() {
        let urdf = r#"<robot name="r">
          <link name="a">
            <collision><origin xyz="0 0 0.5"/><geometry><box size="0.2 0.4 1.0"/></geometry></collision>
            <collision><geometry><mesh filename="x.stl"/></geometry></collision>
          </link>
          <link name="b"><collision><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision></link>
          <link name="c"><collision><geometry><sphere radius="0.2"/></geometry></collision></link>
          <link name="d"><collision><geometry><mesh filename="y.stl"/></geometry></collision></link>
        </robot>"#;
        let p = collision_points(urdf);
        assert_eq!(p["a"].len(), 8);
        assert!(p["a"].iter().all(|x| (0.0..=1.0).contains(&x[2])));
        assert_eq!(p["b"].len(), 32);
        assert_eq!(p["c"].len(), 14);
        assert!(!p.contains_key("d"));
        let e = Ellipsoid::enclosing(&p["a"], 0.0, EllipsoidSource::Collision);
        assert!((e.center[2] - 0.5).abs() < 1e-12);
        let mut s = e.semi_axes;
        s.sort_by(f64::total_cmp);
        let want = [0.1, 0.2, 0.5].map(|h| 3f64.sqrt() * h);
        for k in 0..3 {
            assert!((s[k] - want[k]).abs() < 1e-12, "{s:?}");
        }
    }
}
