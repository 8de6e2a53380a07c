//! The compiler reads FIGAROH project files as they are (lists of one map included).

use figaroh_codegen::params::NameStyle;
use figaroh_codegen::Config;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn figaroh_problem_params_select_the_extra_columns() {
    let g = Config::new()
        .urdf(repo().join("models/staubli_tx40/tx40_mdh_modified.urdf"))
        .project_yaml(repo().join("models/staubli_tx40/identification.yaml"))
        .generate()
        .unwrap();
    // has_friction, has_actuator_inertia and has_joint_offset are True in FIGAROH's
    // list-of-one-map form: 10 + 4 columns per joint.
    assert_eq!(g.layout.len(), 6 * 14);
    let names = g.layout.names(&g.model, NameStyle::Figaroh);
    assert_eq!(&names[10..14], &["Ia1", "fv1", "fs1", "off1"]);
}

#[test]
fn bad_keys_and_frames_are_named() {
    let dir = std::env::temp_dir().join(format!("figaroh-codegen-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = repo().join("tests/fixtures/urdf/ur10_robot.urdf");
    let p = dir.join("p.yaml");
    std::fs::write(
        &p,
        "identification:\n  problem_params:\n    - has_friction: 3\n",
    )
    .unwrap();
    let e = Config::new()
        .urdf(&urdf)
        .project_yaml(&p)
        .generate()
        .unwrap_err()
        .to_string();
    // The one reader of project files (`figaroh_codegen::project`) names the file,
    // the line, the key and the expected type.
    assert!(
        e.contains("p.yaml:3:") && e.contains("has_friction") && e.contains("expected a boolean"),
        "{e}"
    );
    std::fs::write(&p, "codegen:\n  frames: [tool0, no_such_link]\n").unwrap();
    let e = Config::new()
        .urdf(&urdf)
        .project_yaml(&p)
        .generate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("frame 'no_such_link'"), "{e}");
    std::fs::write(&p, "codegen: [unclosed\n").unwrap();
    let e = Config::new()
        .urdf(&urdf)
        .project_yaml(&p)
        .generate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.yaml:") && !e.contains('\n'), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_static_problem_keeps_only_the_offsets_as_figaroh_identify_does() {
    let dir = std::env::temp_dir().join(format!("figaroh-codegen-static-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("p.yaml");
    std::fs::write(
        &p,
        "identification:\n  problem_params:\n    - has_friction: True\n      has_actuator_inertia: True\n      \
         has_joint_offset: True\n      is_static_regressor: True\n      is_inertia_regressor: False\n",
    )
    .unwrap();
    let g = Config::new()
        .urdf(repo().join("tests/fixtures/urdf/ur10_robot.urdf"))
        .project_yaml(&p)
        .generate()
        .unwrap();
    // 10 inertial parameters and `off` per joint: no Ia, fv, fs without velocity.
    assert_eq!(g.layout.len(), 6 * 11);
    let names = g.layout.names(&g.model, NameStyle::Figaroh);
    assert_eq!(names[10], "off1");
}
