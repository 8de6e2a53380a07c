//! The argument-size checks of the public algorithms (`figaroh_codegen::algo`) and of
//! the parameter functions (`figaroh_codegen::params`): a wrong size panics at the top
//! of the call with a message naming the function, the argument and the expected size
//! in terms of the model (each function's `# Panics`), instead of indexing out of
//! bounds deep inside or, worse, silently reading too few values.
//!
//! The robot has a revolute and a continuous joint, so that `nq = 3` differs from
//! `nv = 2` and a `q` of `nv` values is caught too.

use figaroh_codegen::algo::{
    forward_kinematics, frame_kinematic_regressor, frame_kinematic_regressor_into, frame_placement,
    frame_placements, joint_torque_regressor, joint_torque_regressor_into,
    relative_kinematic_regressor_into, rnea, rnea_into, Workspace, GRAVITY,
};
use figaroh_codegen::params::{
    regressor_entries_into, regressor_into, torques_into, Extras, ParamLayout, RegressorWorkspace,
};
use figaroh_codegen::{LoadOptions, Model};

const URDF: &str = r#"<robot name="two">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jb" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/></joint>
</robot>"#;

/// The robot (`nq = 3`, `nv = 2`, 2 bodies, 6 frames), right-sized arguments, and a
/// workspace of another robot (the same with a free flyer: 3 joints).
struct Fx {
    m: Model,
    ws: Workspace<f64>,
    rws: RegressorWorkspace<f64>,
    other_ws: Workspace<f64>,
    other_rws: RegressorWorkspace<f64>,
    layout: ParamLayout,
    params: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
}

impl Fx {
    fn new() -> Fx {
        let m = Model::from_urdf_str(URDF, "two.urdf", &LoadOptions::default()).unwrap();
        let ff = LoadOptions {
            free_flyer: true,
            ..LoadOptions::default()
        };
        let other = Model::from_urdf_str(URDF, "two.urdf", &ff).unwrap();
        assert_eq!((m.nq, m.nv, m.n_bodies(), m.frames.len()), (3, 2, 2, 6));
        let layout = ParamLayout::figaroh(&m, Extras::ALL);
        Fx {
            ws: Workspace::new(&m),
            rws: RegressorWorkspace::new(&m),
            other_ws: Workspace::new(&other),
            other_rws: RegressorWorkspace::new(&other),
            params: m.std_params(),
            q: m.neutral(),
            v: vec![0.1, -0.2],
            layout,
            m,
        }
    }
}

/// A test that `$body` (with the fixture's fields in scope) panics with `$msg`.
macro_rules! panics {
    ($name:ident, $msg:literal, |$f:ident| $body:expr) => {
        #[test]
        #[should_panic(expected = $msg)]
        fn $name() {
            #[allow(unused_mut)]
            let mut $f = Fx::new();
            $body;
        }
    };
}

// Forward kinematics and frames.
panics!(
    fk_q,
    "forward_kinematics: q has 2 values, expected model.nq = 3",
    |f| { forward_kinematics(&f.m, &mut f.ws, &f.v) }
);
panics!(
    fk_ws,
    "forward_kinematics: ws has 3 joints, expected model.joints.len() = 2",
    |f| forward_kinematics(&f.m, &mut f.other_ws, &f.q)
);
panics!(
    frame_placement_frame,
    "frame_placement: frame = 6 is not a frame, expected < model.frames.len() = 6",
    |f| frame_placement(&f.m, &f.ws, 6)
);
panics!(
    frame_placement_ws,
    "frame_placement: ws has 3 joints, expected model.joints.len() = 2",
    |f| frame_placement(&f.m, &f.other_ws, 0)
);
panics!(
    frame_placements_ws,
    "frame_placements: ws has 3 joints, expected model.joints.len() = 2",
    |f| frame_placements(&f.m, &f.other_ws)
);

// Kinematic regressors.
panics!(
    kin_out,
    "frame_kinematic_regressor_into: out has 36 values, expected 36 * model.joints.len() = 72",
    |f| frame_kinematic_regressor_into(&f.m, &f.ws, 1, &mut [0.0; 36])
);
panics!(
    kin_frame,
    "frame_kinematic_regressor_into: frame = 9 is not a frame, expected < model.frames.len() = 6",
    |f| frame_kinematic_regressor_into(&f.m, &f.ws, 9, &mut [0.0; 72])
);
panics!(
    kin_alloc_frame,
    "frame_kinematic_regressor: frame = 6 is not a frame, expected < model.frames.len() = 6",
    |f| frame_kinematic_regressor(&f.m, &f.ws, 6)
);
panics!(
    kin_alloc_ws,
    "frame_kinematic_regressor: ws has 3 joints, expected model.joints.len() = 2",
    |f| frame_kinematic_regressor(&f.m, &f.other_ws, 1)
);
panics!(
    rel_kin_out,
    "relative_kinematic_regressor_into: out has 73 values, expected 36 * model.joints.len() = 72",
    |f| relative_kinematic_regressor_into(&f.m, &f.ws, None, 1, &mut [0.0; 73])
);
panics!(
    rel_kin_tip,
    "relative_kinematic_regressor_into: tip = 7 is not a frame",
    |f| relative_kinematic_regressor_into(&f.m, &f.ws, None, 7, &mut [0.0; 72])
);
panics!(
    rel_kin_base,
    "relative_kinematic_regressor_into: base = 6 is not a frame",
    |f| relative_kinematic_regressor_into(&f.m, &f.ws, Some(6), 1, &mut [0.0; 72])
);

// The joint torque regressor.
panics!(
    jtr_into_q,
    "joint_torque_regressor_into: q has 2 values, expected model.nq = 3",
    |f| joint_torque_regressor_into(&f.m, &mut f.ws, &f.v, &f.v, &f.v, GRAVITY, &mut [0.0; 40])
);
panics!(
    jtr_into_v,
    "joint_torque_regressor_into: v has 3 values, expected model.nv = 2",
    |f| joint_torque_regressor_into(&f.m, &mut f.ws, &f.q, &f.q, &f.v, GRAVITY, &mut [0.0; 40])
);
panics!(
    jtr_into_a,
    "joint_torque_regressor_into: a has 1 values, expected model.nv = 2",
    |f| joint_torque_regressor_into(&f.m, &mut f.ws, &f.q, &f.v, &[0.0], GRAVITY, &mut [0.0; 40])
);
panics!(
    jtr_into_y,
    "joint_torque_regressor_into: y has 20 values, expected model.nv * 10 * model.n_bodies() = 40",
    |f| joint_torque_regressor_into(&f.m, &mut f.ws, &f.q, &f.v, &f.v, GRAVITY, &mut [0.0; 20])
);
panics!(
    jtr_into_ws,
    "joint_torque_regressor_into: ws has 3 joints, expected model.joints.len() = 2",
    |f| joint_torque_regressor_into(
        &f.m,
        &mut f.other_ws,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 40]
    )
);
panics!(
    jtr_q,
    "joint_torque_regressor: q has 2 values, expected model.nq = 3",
    |f| joint_torque_regressor(&f.m, &mut f.ws, &f.v, &f.v, &f.v)
);
panics!(
    jtr_v,
    "joint_torque_regressor: v has 0 values, expected model.nv = 2",
    |f| joint_torque_regressor(&f.m, &mut f.ws, &f.q, &[], &f.v)
);
panics!(
    jtr_a,
    "joint_torque_regressor: a has 3 values, expected model.nv = 2",
    |f| joint_torque_regressor(&f.m, &mut f.ws, &f.q, &f.v, &f.q)
);

// Inverse dynamics.
panics!(
    rnea_into_params,
    "rnea_into: params has 10 values, expected 10 * model.n_bodies() = 20",
    |f| rnea_into(
        &f.m,
        &mut f.ws,
        &f.params[..10],
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    rnea_into_q,
    "rnea_into: q has 2 values, expected model.nq = 3",
    |f| rnea_into(
        &f.m,
        &mut f.ws,
        &f.params,
        &f.v,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    rnea_into_v,
    "rnea_into: v has 3 values, expected model.nv = 2",
    |f| rnea_into(
        &f.m,
        &mut f.ws,
        &f.params,
        &f.q,
        &f.q,
        &f.v,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    rnea_into_a,
    "rnea_into: a has 3 values, expected model.nv = 2",
    |f| rnea_into(
        &f.m,
        &mut f.ws,
        &f.params,
        &f.q,
        &f.v,
        &f.q,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    rnea_into_tau,
    "rnea_into: tau has 3 values, expected model.nv = 2",
    |f| rnea_into(
        &f.m,
        &mut f.ws,
        &f.params,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 3]
    )
);
panics!(
    rnea_params,
    "rnea: params has 21 values, expected 10 * model.n_bodies() = 20",
    |f| rnea(&f.m, &mut f.ws, &[0.0; 21], &f.q, &f.v, &f.v)
);
panics!(rnea_q, "rnea: q has 2 values, expected model.nq = 3", |f| {
    rnea(&f.m, &mut f.ws, &f.params, &f.v, &f.v, &f.v)
});
panics!(rnea_v, "rnea: v has 3 values, expected model.nv = 2", |f| {
    rnea(&f.m, &mut f.ws, &f.params, &f.q, &f.q, &f.v)
});
panics!(rnea_a, "rnea: a has 1 values, expected model.nv = 2", |f| {
    rnea(&f.m, &mut f.ws, &f.params, &f.q, &f.v, &[1.0])
});
panics!(
    rnea_ws,
    "rnea: ws has 3 joints, expected model.joints.len() = 2",
    |f| rnea(&f.m, &mut f.other_ws, &f.params, &f.q, &f.v, &f.v)
);

// The layouts' regressors and torques (FIGAROH layout with every extra: 2 x 14 columns).
panics!(
    regressor_q,
    "regressor_into: q has 2 values, expected model.nq = 3",
    |f| regressor_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.v,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 56]
    )
);
panics!(
    regressor_v,
    "regressor_into: v has 3 values, expected model.nv = 2",
    |f| regressor_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.q,
        &f.q,
        &f.v,
        GRAVITY,
        &mut [0.0; 56]
    )
);
panics!(
    regressor_a,
    "regressor_into: a has 3 values, expected model.nv = 2",
    |f| regressor_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.q,
        &f.v,
        &f.q,
        GRAVITY,
        &mut [0.0; 56]
    )
);
panics!(
    regressor_y,
    "regressor_into: y has 40 values, expected model.nv * layout.len() = 56",
    |f| regressor_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 40]
    )
);
panics!(
    regressor_rws,
    "regressor_into: rws holds a 240-entry regressor and 30 parameters, expected model.nv * 10 * model.n_bodies() = 40",
    |f| regressor_into(
        &f.m,
        &f.layout,
        &mut f.other_rws,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 56]
    )
);
panics!(
    entries_out,
    "regressor_entries_into: out has 1 values, expected entries.len() = 2",
    |f| regressor_entries_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &[(0, 0), (1, 3)],
        &mut [0.0; 1]
    )
);
panics!(
    entries_q,
    "regressor_entries_into: q has 2 values, expected model.nq = 3",
    |f| regressor_entries_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.v,
        &f.v,
        &f.v,
        GRAVITY,
        &[(0, 0)],
        &mut [0.0; 1]
    )
);
panics!(
    entries_rws,
    "regressor_entries_into: rws holds a 240-entry regressor",
    |f| regressor_entries_into(
        &f.m,
        &f.layout,
        &mut f.other_rws,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &[(0, 0)],
        &mut [0.0; 1]
    )
);
panics!(
    torques_params,
    "torques_into: params has 20 values, expected layout.len() = 28",
    |f| torques_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &f.params,
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    torques_tau,
    "torques_into: tau has 1 values, expected model.nv = 2",
    |f| torques_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &[0.0; 28],
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 1]
    )
);
panics!(
    torques_a,
    "torques_into: a has 0 values, expected model.nv = 2",
    |f| torques_into(
        &f.m,
        &f.layout,
        &mut f.rws,
        &[0.0; 28],
        &f.q,
        &f.v,
        &[],
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    torques_rws,
    "torques_into: rws holds a 240-entry regressor",
    |f| torques_into(
        &f.m,
        &f.layout,
        &mut f.other_rws,
        &[0.0; 28],
        &f.q,
        &f.v,
        &f.v,
        GRAVITY,
        &mut [0.0; 2]
    )
);
panics!(
    to_std_values,
    "ParamLayout::to_pinocchio_std: values has 20 values, expected layout.len() = 28",
    |f| f.layout.to_pinocchio_std(&f.m, &f.params)
);
panics!(
    from_std_short,
    "ParamLayout::from_pinocchio_std: std has 10 values, expected 10 per body and at least 10 * 2",
    |f| f.layout.from_pinocchio_std(&f.params[..10])
);

/// The right sizes pass every check (the panics above are the checks', not any size).
#[test]
fn right_sizes_pass() {
    let mut f = Fx::new();
    let (m, q, v) = (&f.m, &f.q, &f.v);
    forward_kinematics(m, &mut f.ws, q);
    assert_eq!(frame_placements(m, &f.ws).len(), 6);
    let _ = frame_placement(m, &f.ws, 5);
    assert_eq!(frame_kinematic_regressor(m, &f.ws, 5).len(), 72);
    frame_kinematic_regressor_into(m, &f.ws, 5, &mut [0.0; 72]);
    relative_kinematic_regressor_into(m, &f.ws, Some(2), 5, &mut [0.0; 72]);
    assert_eq!(joint_torque_regressor(m, &mut f.ws, q, v, v).len(), 40);
    joint_torque_regressor_into(m, &mut f.ws, q, v, v, GRAVITY, &mut [0.0; 40]);
    let tau = rnea(m, &mut f.ws, &f.params, q, v, v);
    rnea_into(m, &mut f.ws, &f.params, q, v, v, GRAVITY, &mut [0.0; 2]);
    regressor_into(m, &f.layout, &mut f.rws, q, v, v, GRAVITY, &mut [0.0; 56]);
    let mut e = [0.0; 2];
    regressor_entries_into(
        m,
        &f.layout,
        &mut f.rws,
        q,
        v,
        v,
        GRAVITY,
        &[(0, 0), (1, 27)],
        &mut e,
    );
    let phi = f.layout.from_pinocchio_std(&f.params);
    assert_eq!(f.layout.to_pinocchio_std(m, &phi), f.params);
    let mut t = [0.0; 2];
    torques_into(m, &f.layout, &mut f.rws, &phi, q, v, v, GRAVITY, &mut t);
    assert_eq!(t.to_vec(), tau);
}
