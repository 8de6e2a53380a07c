//! Identification driven by a robot's own generated code, as a user crate does it:
//! `robot_model!` compiles the URDF into a module at build time, `compiled_model!`
//! wraps its standard regressor, and `identify_using` runs the project on it. The
//! results are those of the `f64` path (any URDF, at run time) to the precision the
//! data allow.
//!
//! Run it with `cargo test -p figaroh-tests --test example_identify_generated`.

use figaroh_runtime::compiled_model;
use figaroh_runtime::identification::{identify_using, IdentificationConfig};

// The TX40 of the shipped identification project, compiled for this crate.
figaroh_macros::robot_model!(
    "../models/staubli_tx40/tx40_mdh_modified.urdf",
    name = my_tx40
);

#[test]
fn identify_the_tx40_on_its_generated_model() {
    let project = figaroh_tests::models_dir().join("staubli_tx40/identification.yaml");
    let cfg = IdentificationConfig::load(&project).unwrap();
    let ours = [compiled_model!(my_tx40)];
    let generated = identify_using(&cfg, 2, &(), &ours).unwrap();
    assert_eq!(generated.model.compiled_name(), Some("my_tx40"));

    // The same project on the f64 path.
    let mut f64_cfg = cfg.clone();
    f64_cfg.processing.compiled = false;
    let reference = identify_using(&f64_cfg, 2, &(), &[]).unwrap();
    assert_eq!(reference.model.compiled_name(), None);

    let (g, r) = (generated.fit(), reference.fit());
    assert_eq!(g.phi.len(), r.phi.len());
    // The generated regressor agrees with the f64 path's to ~1e-14 per entry (other
    // rounding: folded constants, shared subterms); through a least-squares problem of
    // condition ~2e3 on unscaled columns the base parameters then agree to ~1e-8
    // relative. Measured: at most 1.5e-6 relative (on a parameter near zero) and 4e-9
    // absolute; the bound that matters is the noise: 1e-4 of each parameter's sigma.
    let worst_sigma = (0..g.phi.len())
        .map(|k| (g.phi[k] - r.phi[k]).abs() / r.std[k])
        .fold(0.0_f64, f64::max);
    assert!(worst_sigma < 1e-4, "worst difference {worst_sigma} sigma");
    assert!(
        (g.rmse - r.rmse).abs() <= 1e-9 * r.rmse,
        "{} vs {}",
        g.rmse,
        r.rmse
    );
}
