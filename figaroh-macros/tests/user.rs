//! `robot_model!` used the way a user crate uses it.

figaroh_macros::robot_model!(
    "../tests/fixtures/urdf/double_pendulum.urdf",
    name = pendulum
);
figaroh_macros::robot_model!("../tests/fixtures/urdf/ur10_robot.urdf");

#[test]
fn the_macro_expands_to_the_generated_module() {
    assert_eq!(pendulum::ROBOT, "2dof_planar", "the URDF robot name");
    assert_eq!(pendulum::NV, 2);
    assert_eq!(ur10::N_BASE, 36, "module named after the URDF robot");
    let (q, v, a) = ([0.3, -1.1], [0.5, 2.0], [-1.0, 0.25]);
    let mut ours = [[0.0; pendulum::N_PARAMS]; pendulum::NV];
    pendulum::regressor(&q, &v, &a, &mut ours);
    // Against the f64 path of the same URDF (no dev-dependency on figaroh-generated:
    // it would be built again for this test alone).
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/urdf/double_pendulum.urdf"
    );
    let opts = figaroh_codegen::LoadOptions {
        mimic: figaroh_codegen::MimicPolicy::Independent,
        ..Default::default()
    };
    let m = figaroh_codegen::Model::from_urdf_file(path, &opts).unwrap();
    let mut ws = figaroh_codegen::algo::Workspace::<f64>::new(&m);
    let y = figaroh_codegen::algo::joint_torque_regressor(&m, &mut ws, &q, &v, &a);
    for r in 0..2 {
        for c in 0..pendulum::N_PARAMS {
            assert!(
                (ours[r][c] - y[r * pendulum::N_PARAMS + c]).abs() < 1e-13,
                "({r},{c})"
            );
        }
    }
    let mut tau = [0.0; 2];
    pendulum::torques(&q, &v, &a, &pendulum::NOMINAL_PARAMS, &mut tau);
    let yp: Vec<f64> = ours
        .iter()
        .map(|row| {
            row.iter()
                .zip(&pendulum::NOMINAL_PARAMS)
                .map(|(y, p)| y * p)
                .sum()
        })
        .collect();
    for k in 0..2 {
        assert!((yp[k] - tau[k]).abs() < 1e-12);
    }
}
