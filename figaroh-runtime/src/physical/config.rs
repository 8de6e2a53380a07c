//! The `physical` block of a project file: what the user writes, turned into
//! [`PhysicalOptions`] for a model.
//!
//! ```yaml
//! physical:
//!   alpha: 1.0e-4            # prior weight (default 1e-4)
//!   formulation: lmi         # lmi (exact, default) | sampled (FIGAROH's)
//!   directions: 2000         # sampled only
//!   epsilon: 0.0             # sampled only: v^T I v >= epsilon
//!   seed: 1                  # sampled only
//!   mass_ratio: [0.7, 1.3]   # every body with a URDF mass: m in [0.7, 1.3] x URDF mass
//!   massless_max: 0.1        # every body without a URDF mass: m <= 0.1 kg
//!   mass_pairs: left_right   # equal masses: every left_X with right_X, or [[a, b], ...]
//!   mass_bounds:             # absolute, per joint (overrides mass_ratio)
//!     joint_2: [2.0, 6.0]
//!   total_mass: urdf         # a number (kg), or `urdf` (the URDF's moving mass)
//!   com_margin: 0.05         # centre of mass within +-0.05 m of the URDF's, per axis
//!   com_bounds:              # absolute, per joint (overrides com_margin)
//!     joint_3: {lo: [-0.1, -0.1, 0.0], hi: [0.1, 0.1, 0.3]}
//!   nonneg_friction: true    # Ia, fv, fs >= 0 (default true)
//! ```

use super::ellipsoid::{body_ellipsoids, collision_points, from_project as ellipsoid_from_project};
use super::{Formulation, PhysicalOptions, Prior, DEFAULT_ENTROPIC_WEIGHT};
pub use figaroh_codegen::project::physical::{ComBox, EntropicWeight, PhysicalConfig, TotalMass};
use figaroh_codegen::Model;

/// [`PhysicalConfig`] turned into solver options.
pub trait PhysicalConfigExt {
    /// The options for `model`, with the bounding ellipsoids from the collision
    /// primitives of `urdf` (its text) where it has some.
    fn options(&self, model: &Model, urdf: Option<&str>) -> Result<PhysicalOptions, String>;

    /// Whether the entropic prior's weight is to be chosen on the held-out part
    /// (`entropic_weight: auto`, the default with the entropic prior).
    fn auto_weight(&self) -> bool;
}

impl PhysicalConfigExt for PhysicalConfig {
    fn auto_weight(&self) -> bool {
        matches!(self.prior.as_deref(), None | Some("entropic"))
            && match &self.entropic_weight {
                None => true,
                Some(EntropicWeight::Named(n)) => n == "auto",
                Some(EntropicWeight::Value(_)) => false,
            }
    }

    /// The options for `model`. Errors name the key (`physical.<key>`) and what was
    /// expected: an unknown joint, a bound that is not an interval, a negative margin,
    /// an unknown formulation.
    fn options(&self, model: &Model, urdf: Option<&str>) -> Result<PhysicalOptions, String> {
        let prior = match self.prior.as_deref().unwrap_or("entropic") {
            "entropic" => {
                let weight = match &self.entropic_weight {
                    None => DEFAULT_ENTROPIC_WEIGHT,
                    Some(EntropicWeight::Named(n)) if n == "auto" => DEFAULT_ENTROPIC_WEIGHT,
                    Some(EntropicWeight::Named(n)) => {
                        return Err(format!(
                            "physical.entropic_weight: `{n}`, expected a number > 0 or `auto`"
                        ))
                    }
                    Some(EntropicWeight::Value(w)) => *w,
                };
                if !(weight > 0.0 && weight.is_finite()) {
                    return Err(format!(
                        "physical.entropic_weight: {weight} is not a number > 0"
                    ));
                }
                Prior::Entropic { weight }
            }
            "euclidean" => {
                if self.entropic_weight.is_some() {
                    return Err("physical.entropic_weight: only for `prior: entropic`".to_string());
                }
                Prior::Euclidean
            }
            other => {
                return Err(format!(
                    "physical.prior: `{other}`, expected `entropic` or `euclidean`"
                ))
            }
        };
        let mut o = PhysicalOptions {
            prior,
            ..PhysicalOptions::default()
        };
        if let Some(a) = self.alpha {
            if !(a > 0.0 && a.is_finite()) {
                return Err(format!("physical.alpha: {a} is not a number > 0"));
            }
            o.alpha = a;
        }
        o.formulation = match self.formulation.as_deref().unwrap_or("lmi") {
            "lmi" => {
                for (k, set) in [
                    ("directions", self.directions.is_some()),
                    ("epsilon", self.epsilon.is_some()),
                    ("seed", self.seed.is_some()),
                ] {
                    if set {
                        return Err(format!("physical.{k}: only for `formulation: sampled`"));
                    }
                }
                Formulation::PseudoInertia
            }
            "sampled" => {
                let epsilon = self.epsilon.unwrap_or(0.0);
                if !epsilon.is_finite() {
                    return Err(format!("physical.epsilon: {epsilon} is not finite"));
                }
                let directions = self.directions.unwrap_or(2000);
                if directions == 0 {
                    return Err("physical.directions: 0, expected at least 1".into());
                }
                Formulation::Sampled {
                    directions,
                    epsilon,
                    seed: self.seed.unwrap_or(1),
                }
            }
            other => {
                return Err(format!(
                    "physical.formulation: `{other}`, expected `lmi` or `sampled`"
                ))
            }
        };
        let nb = model.n_bodies();
        let joint = |key: &str, name: &str| {
            model.joint_index(name).ok_or_else(|| {
                format!(
                    "physical.{key}: no joint `{name}` in the model (joints: {})",
                    model
                        .joints
                        .iter()
                        .map(|j| j.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
        };
        let interval = |key: String, lo: f64, hi: f64| {
            if lo.is_finite() && hi.is_finite() && lo <= hi {
                Ok(())
            } else {
                Err(format!("{key}: [{lo}, {hi}] is not an interval lo <= hi"))
            }
        };
        o.mass_bounds = vec![None; nb];
        if let Some([lo, hi]) = self.mass_ratio {
            interval("physical.mass_ratio".into(), lo, hi)?;
            if lo < 0.0 {
                return Err(format!("physical.mass_ratio: {lo} < 0"));
            }
            for (b, j) in model.joints.iter().enumerate() {
                if j.body.mass > 0.0 {
                    o.mass_bounds[b] = Some((lo * j.body.mass, hi * j.body.mass));
                }
            }
        }
        if let Some(mx) = self.massless_max {
            if !(mx >= 0.0 && mx.is_finite()) {
                return Err(format!(
                    "physical.massless_max: {mx}, expected a mass >= 0 [kg]"
                ));
            }
            for (b, j) in model.joints.iter().enumerate() {
                if j.body.mass == 0.0 {
                    o.mass_bounds[b] = Some((0.0, mx));
                }
            }
        }
        match &self.mass_pairs {
            None => {}
            Some(figaroh_codegen::project::physical::MassPairs::Named(n)) if n == "left_right" => {
                for (a, j) in model.joints.iter().enumerate() {
                    if let Some(rest) = j.name.strip_prefix("left_") {
                        if let Some(b) = model.joint_index(&format!("right_{rest}")) {
                            o.equal_masses.push((a, b));
                        }
                    }
                }
                if o.equal_masses.is_empty() {
                    return Err(
                        "physical.mass_pairs: left_right, but no joint `left_X` has a \
                                `right_X`"
                            .into(),
                    );
                }
            }
            Some(figaroh_codegen::project::physical::MassPairs::Named(n)) => {
                return Err(format!(
                "physical.mass_pairs: `{n}`, expected `left_right` or a list of joint-name pairs"
            ))
            }
            Some(figaroh_codegen::project::physical::MassPairs::Pairs(p)) => {
                for [a, b] in p {
                    o.equal_masses
                        .push((joint("mass_pairs", a)?, joint("mass_pairs", b)?));
                }
            }
        }
        for (name, &[lo, hi]) in self.mass_bounds.iter().flatten() {
            let b = joint("mass_bounds", name)?;
            interval(format!("physical.mass_bounds.{name}"), lo, hi)?;
            o.mass_bounds[b] = Some((lo, hi));
        }
        o.total_mass = match &self.total_mass {
            None => None,
            Some(TotalMass::Value(v)) if v.is_finite() && *v >= 0.0 => Some(*v),
            Some(TotalMass::Value(v)) => {
                return Err(format!("physical.total_mass: {v} is not a mass >= 0"))
            }
            Some(TotalMass::Named(s)) if s == "urdf" => Some(model.total_mass()),
            Some(TotalMass::Named(s)) => {
                return Err(format!(
                    "physical.total_mass: `{s}`, expected a number (kg) or `urdf`"
                ))
            }
        };
        o.com_bounds = vec![None; nb];
        if let Some(d) = self.com_margin {
            if !(d >= 0.0 && d.is_finite()) {
                return Err(format!("physical.com_margin: {d} is not a distance >= 0"));
            }
            for (b, j) in model.joints.iter().enumerate() {
                if j.body.mass > 0.0 {
                    let c = j.body.com;
                    o.com_bounds[b] = Some((c.map(|x| x - d), c.map(|x| x + d)));
                }
            }
        }
        for (name, bx) in self.com_bounds.iter().flatten() {
            let b = joint("com_bounds", name)?;
            for k in 0..3 {
                interval(
                    format!("physical.com_bounds.{name} ({})", ["x", "y", "z"][k]),
                    bx.lo[k],
                    bx.hi[k],
                )?;
            }
            o.com_bounds[b] = Some((bx.lo, bx.hi));
        }
        if let Some(f) = self.nonneg_friction {
            o.nonneg_joint_params = f;
        }
        if self.bounding_ellipsoids.unwrap_or(true) {
            let collision = urdf.map(collision_points).unwrap_or_default();
            o.ellipsoids = body_ellipsoids(model, &collision)
                .into_iter()
                .map(Some)
                .collect();
        } else {
            o.ellipsoids = vec![None; nb];
        }
        for (name, e) in self.ellipsoids.iter().flatten() {
            let b = joint("ellipsoids", name)?;
            if !e.semi_axes.iter().all(|s| *s > 0.0 && s.is_finite())
                || !e.center.iter().chain(&e.rpy).all(|x| x.is_finite())
            {
                return Err(format!(
                    "physical.ellipsoids.{name}: semi_axes {:?} (expected 3 lengths > 0), \
                     center {:?}, rpy {:?}",
                    e.semi_axes, e.center, e.rpy
                ));
            }
            o.ellipsoids[b] = Some(ellipsoid_from_project(e.center, e.semi_axes, e.rpy));
        }
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../models/staubli_tx40/tx40_mdh_modified.urdf"
        );
        Model::from_urdf_file(path, &figaroh_codegen::LoadOptions::default()).unwrap()
    }

    fn parse(y: &str) -> Result<PhysicalOptions, String> {
        let c: PhysicalConfig = serde_yaml::from_str(y).map_err(|e| e.to_string())?;
        c.options(&model(), None)
    }

    #[test]
    fn full_block() {
        let m = model();
        let o = parse(
            "alpha: 0.01\nmass_ratio: [0.7, 1.3]\nmass_bounds: {joint_2: [1.0, 9.0]}\n\
             total_mass: urdf\ncom_margin: 0.05\n\
             com_bounds: {joint_3: {lo: [-0.1, -0.1, 0.0], hi: [0.1, 0.1, 0.3]}}\n",
        )
        .unwrap();
        assert_eq!(o.alpha, 0.01);
        assert_eq!(o.formulation, Formulation::PseudoInertia);
        let m1 = m.joints[0].body.mass;
        assert_eq!(o.mass_bounds[0], Some((0.7 * m1, 1.3 * m1)));
        assert_eq!(o.mass_bounds[1], Some((1.0, 9.0)));
        assert_eq!(o.total_mass, Some(m.total_mass()));
        assert_eq!(o.com_bounds[2], Some(([-0.1, -0.1, 0.0], [0.1, 0.1, 0.3])));
        let c = m.joints[0].body.com;
        assert_eq!(o.com_bounds[0].unwrap().1[2], c[2] + 0.05);
        let s = parse("formulation: sampled\ndirections: 500\nepsilon: 0.001\n").unwrap();
        assert_eq!(
            s.formulation,
            Formulation::Sampled {
                directions: 500,
                epsilon: 0.001,
                seed: 1
            }
        );
    }

    #[test]
    fn errors_name_the_key() {
        let e = parse("mass_bounds: {elbow: [1, 2]}").unwrap_err();
        assert!(
            e.contains("physical.mass_bounds") && e.contains("elbow"),
            "{e}"
        );
        assert!(parse("alpha: -1").unwrap_err().contains("physical.alpha"));
        assert!(parse("mass_ratio: [1.3, 0.7]")
            .unwrap_err()
            .contains("interval"));
        assert!(parse("formulation: qp")
            .unwrap_err()
            .contains("`lmi` or `sampled`"));
        assert!(parse("directions: 10").unwrap_err().contains("only for"));
        assert!(parse("total_mass: cad").unwrap_err().contains("`urdf`"));
        assert!(parse("com_margin: -0.1")
            .unwrap_err()
            .contains("com_margin"));
        assert!(parse("alpah: 1").unwrap_err().contains("alpah"));
    }
}
