//! FIGAROH's configuration files (issue 14): every unified and legacy file copied into
//! `fixtures/figaroh_configs` loads, or fails with the documented one-line error
//! (docs/figaroh.md); `extends` chains resolve relative to each file; a cycle and
//! unknown keys are errors; a unified TIAGo project identifies as the legacy one.

use figaroh_codegen::project::Project;
use figaroh_runtime::identification::{identify, IdentificationConfig};
use figaroh_tests::{fixture_dir, models_dir};
use std::path::{Path, PathBuf};

/// A fresh scratch folder of this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("figaroh-configs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn configs() -> PathBuf {
    fixture_dir().join("figaroh_configs")
}

/// What reading a FIGAROH file gives: `Ok(sections)` (which of identification and
/// calibration are there), or `Err(part of the one-line error)`.
type Expect = Result<(bool, bool), &'static str>;

const FILES: &[(&str, Expect)] = &[
    ("tiago/config/tiago_unified_config.yaml", Ok((true, true))),
    (
        "tiago/config/tiago_config_hey5_unified.yaml",
        Err("tasks.calibration.eye_hand.enabled: `true`: eye-hand calibration"),
    ),
    // `base_to_ref_frame` / `ref_frame` (the camera's mount, eye-hand) are accepted and
    // not used: the excitation design of this example reads the file.
    ("tiago/config/tiago_config_hey5.yaml", Ok((true, true))),
    ("ur10/config/ur10_config_new_unified.yaml", Ok((true, true))),
    (
        "ur10/config/ur10_config_unified_migrated.yaml",
        Ok((true, true)),
    ),
    ("ur10/config/ur10_config.yaml", Ok((true, true))),
    ("ur10/config/ur10_config_new.yaml", Ok((true, true))),
    (
        "staubli_tx40/config/TX40_config_unified.yaml",
        Ok((true, false)),
    ),
    (
        "staubli_tx40/config/staubli_tx40_unified_config.yaml",
        Err("extends: cannot read `../templates/manipulator_robot.yaml`"),
    ),
    (
        "staubli_tx40/config/TX40_config.yaml",
        Err("calibration.calib_level: unknown variant ``"),
    ),
    ("talos/config/talos_config_unified.yaml", Ok((true, true))),
    ("talos/config/talos_config.yaml", Ok((true, true))),
    ("templates/base_robot_config.yaml", Ok((false, false))),
];

#[test]
fn every_figaroh_config_loads_or_gives_its_documented_error() {
    for (file, expect) in FILES {
        let path = configs().join(file);
        match (Project::read(&path), expect) {
            (Ok(p), Ok((id, calib))) => {
                let got = (
                    p.file.identification.is_some(),
                    p.file.calibration.is_some(),
                );
                assert_eq!(got, (*id, *calib), "{file}: sections");
                assert_eq!(
                    p.unified,
                    file.contains("unified") || file.starts_with("templates"),
                    "{file}"
                );
                if p.unified {
                    // One warning lists every ignored key.
                    let lists: Vec<&String> = p
                        .warnings
                        .iter()
                        .filter(|w| w.starts_with("ignored keys"))
                        .collect();
                    assert_eq!(lists.len(), 1, "{file}: {:?}", p.warnings);
                }
            }
            (Err(e), Err(part)) => {
                let s = e.to_string();
                assert!(s.contains(part) && !s.contains('\n'), "{file}: {s}");
                assert!(
                    s.contains(&*path.file_name().unwrap().to_string_lossy()) && e.line().is_some(),
                    "{file}: {s}"
                );
            }
            (Ok(_), Err(part)) => panic!("{file}: loaded, expected an error with {part}"),
            (Err(e), Ok(_)) => panic!("{file}: {e}"),
        }
    }
    // Every FIGAROH file of the folder is in the table.
    let mut n = 0;
    for robot in ["tiago", "ur10", "staubli_tx40", "talos"] {
        n += std::fs::read_dir(configs().join(robot).join("config"))
            .unwrap()
            .count();
    }
    assert_eq!(n + 1, FILES.len());
}

#[test]
fn unified_values_reach_our_sections() {
    let p =
        Project::read(&configs().join("ur10/config/ur10_config_unified_migrated.yaml")).unwrap();
    let id = p.file.identification.as_ref().unwrap();
    // signal_processing.sampling_frequency 100 Hz -> ts; model_components -> flags;
    // the template's static_regressor (extends) kept.
    assert_eq!(id.processing_params[0].ts, 0.01);
    assert_eq!(id.processing_params[0].cut_off_frequency_butterworth, 2.0);
    let pp = &id.problem_params[0];
    assert!(!pp.has_friction && !pp.has_actuator_inertia && pp.is_static_regressor);
    let c = p.file.calibration.as_ref().unwrap();
    assert_eq!(c.tool_frame, "wrist_3_link");
    assert_eq!(c.markers[0].measure, [true; 6]);
    assert_eq!(c.outlier_eps, Some(0.02));
    assert_eq!(c.data_file.as_deref(), Some("data/calibration.csv"));
    // The TIAGo file's template-free values, and the marker's reference joint.
    let t = Project::read(&configs().join("tiago/config/tiago_unified_config.yaml")).unwrap();
    let pp = &t.file.identification.as_ref().unwrap().problem_params[0];
    assert_eq!(pp.active_joints.as_ref().map(Vec::len), Some(8));
    assert!(pp.has_coupled_wrist && pp.is_external_wrench);
    let c = t.file.calibration.as_ref().unwrap();
    assert_eq!(c.markers[0].ref_joint.as_deref(), Some("arm_7_joint"));
    assert_eq!(
        c.tip_pose,
        Some([0.2163, 0.03484, 0.004, 0.0, -1.57, -1.57])
    );
}

#[test]
fn extends_is_relative_to_the_file_that_names_it() {
    let p = Project::read(&configs().join("nested/child.yaml")).unwrap();
    let id = p.file.identification.as_ref().unwrap();
    // parents/base.yaml's 3 Hz, not the decoy's 99 Hz; the child's 50 Hz; mid's friction
    // over base's, base's joint offset kept (maps merged key by key).
    assert_eq!(id.processing_params[0].cut_off_frequency_butterworth, 3.0);
    assert_eq!(id.processing_params[0].ts, 0.02);
    let pp = &id.problem_params[0];
    assert!(pp.has_friction && pp.has_joint_offset);
    assert_eq!(p.files.len(), 3);
    assert!(p.files[2].ends_with("parents/base.yaml"), "{:?}", p.files);
    // A wrong value is named at its file and line in the chain.
    let dir = scratch("chain");
    let child = dir.join("c.yaml");
    std::fs::create_dir(dir.join("p")).unwrap();
    std::fs::write(dir.join("p/base.yaml"), "tasks:\n  identification:\n    enabled: true\n    problem:\n      model_components:\n        friction: maybe\n").unwrap();
    std::fs::write(&child, "extends: p/base.yaml\n").unwrap();
    let e = Project::read(&child).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("base.yaml:6:") && s.contains("model_components.friction"),
        "{s}"
    );
}

#[test]
fn an_extends_cycle_is_an_error_naming_the_chain() {
    let e = Project::read(&configs().join("cycle/a.yaml")).unwrap_err();
    // At the `extends` that closes the cycle, the chain in order.
    assert!(
        e.file().is_some_and(|f| f.ends_with("c.yaml")) && e.line() == Some(1),
        "{e}"
    );
    let s = e.to_string();
    let chain = &s[s.find("`extends` cycle: ").expect("cycle")..];
    let at: Vec<usize> = ["a.yaml ->", "b.yaml ->", "c.yaml ->"]
        .iter()
        .map(|n| chain.find(n).unwrap_or(usize::MAX))
        .collect();
    assert!(
        at.windows(2).all(|w| w[0] < w[1]) && chain.trim_end().ends_with("a.yaml"),
        "{s}"
    );
}

#[test]
fn unknown_keys_are_reported_at_once_with_their_lines() {
    let path = scratch("unknown").join("p.yaml");
    let text = "_metadata: {schema_version: '2.0'}\nrobot:\n  propertys: {}\ntasks:\n  identification:\n    signal_procesing: {}\n  calibration:\n    kinematics:\n      tool_fram: x\nextra: 1\n";
    std::fs::write(&path, text).unwrap();
    let s = Project::read(&path).unwrap_err().to_string();
    for (key, line) in [
        ("robot.propertys", 3),
        ("tasks.identification.signal_procesing", 6),
        ("tasks.calibration.kinematics.tool_fram", 9),
        ("extra", 10),
    ] {
        assert!(s.contains(&format!("`{key}` (line {line})")), "{key}: {s}");
    }
    assert!(
        s.starts_with(&format!("{}:3:", path.display())) && s.contains("4 unknown"),
        "{s}"
    );
    // Our own sections beside the unified keys: theirs at once too, at their lines.
    let text = "tasks:\n  identification:\n    enabled: true\n    signal_processing: {sampling_frequency: 10, cutoff_frequency: 1}\nidentification:\n  dta: 1\n  outpt: x\n";
    std::fs::write(&path, text).unwrap();
    let s = Project::read(&path).unwrap_err().to_string();
    assert!(
        s.contains(
            "2 unknown key(s): `identification.dta` (line 6), `identification.outpt` (line 7)"
        ),
        "{s}"
    );
    assert!(s.contains("expected one of"), "{s}");
}

fn models(rel: &str) -> PathBuf {
    models_dir().join(rel)
}

#[test]
fn unified_tiago_project_identifies_as_the_legacy_one() {
    let unified = configs().join("tiago_identification/tiago_identification_unified.yaml");
    let run = |p: &Path| {
        let cfg = IdentificationConfig::load(p).unwrap();
        identify(&cfg, 2, &()).unwrap()
    };
    let a = run(&unified);
    let b = run(&models("tiago/identification.yaml"));
    assert_eq!(a.model.n_base(), 73);
    assert_eq!(b.model.n_base(), 73);
    let (ra, rb) = (a.fit().rmse, b.fit().rmse);
    assert!(
        (ra - rb).abs() <= 1e-9,
        "RMSE {ra} (unified) vs {rb} (legacy)"
    );
    // The unified file's one warning (FIGAROH's metadata and custom keys, ignored) is
    // the run's first; the legacy run has none of it.
    let p = Project::read(&unified).unwrap();
    assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
    assert!(p.warnings[0].contains("_metadata") && p.warnings[0].contains("custom"));
    assert_eq!(a.warnings.first(), p.warnings.first());
    assert!(!b.warnings.iter().any(|w| w.starts_with("ignored keys")));
    assert_eq!(a.warnings.len(), b.warnings.len() + 1, "{:?}", a.warnings);
}

#[test]
fn figaroh_config_prints_our_schema_which_reads_back_the_same() {
    use figaroh_runtime::commands::config::config_report;
    let path = configs().join("ur10/config/ur10_config_unified_migrated.yaml");
    let report = config_report(&path, true).unwrap();
    assert!(report.contains("# warning: ignored keys"), "{report}");
    assert!(
        report.contains("# extends: ") && report.contains("base_robot_config.yaml"),
        "{report}"
    );
    assert!(report.contains("# identification: not ready: "), "{report}");
    // The printed document is a project of ours (legacy layout), read as such.
    let back = Project::parse(&path, report.clone()).unwrap();
    assert!(!back.unified && back.warnings.is_empty());
    let (a, b) = (Project::read(&path).unwrap().file, back.file);
    let (ia, ib) = (a.identification.unwrap(), b.identification.unwrap());
    assert_eq!(ia.processing_params[0].ts, ib.processing_params[0].ts);
    assert_eq!(
        ia.problem_params[0].has_friction,
        ib.problem_params[0].has_friction
    );
    assert_eq!(
        a.calibration.unwrap().tool_frame,
        b.calibration.unwrap().tool_frame
    );
    // Without --print: the report only.
    let short = config_report(&path, false).unwrap();
    assert!(short.lines().all(|l| l.starts_with('#')), "{short}");
    // The unified TIAGo project is ready to identify.
    let t = configs().join("tiago_identification/tiago_identification_unified.yaml");
    assert!(config_report(&t, false)
        .unwrap()
        .contains("# identification: ready"));
}

#[test]
fn unified_ur10_project_calibrates_as_the_legacy_one() {
    use figaroh_runtime::calibration::Overrides;
    use figaroh_runtime::commands::calibrate::calibrate_command;
    let out = scratch("calibrate");
    let run = |p: &Path, dir: &str| {
        calibrate_command(p, None, &out.join(dir), true, &Overrides::default())
            .unwrap()
            .summary
    };
    let a = run(
        &configs().join("ur10_calibration/ur10_calibration_unified.yaml"),
        "unified",
    );
    let b = run(&models("ur10/calibration.yaml"), "legacy");
    for key in ["position_rmse_after_m", "n_params", "n_postures"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            "{key}: {x} vs {y}"
        );
    }
    // The unified file's warnings go with the results; the legacy file has none.
    let w = a["warnings"].as_array().expect("warnings");
    assert!(w[0].as_str().unwrap().starts_with("ignored keys"), "{w:?}");
    assert_eq!(b["warnings"], serde_json::json!([]));
}

#[test]
fn the_compiler_reads_a_unified_project_and_names_its_chain() {
    // nested/child.yaml: friction on (parents/mid.yaml over parents/base.yaml), joint
    // offsets on (parents/base.yaml): the regressor gets both kinds of columns.
    let urdf = fixture_dir().join("urdf/double_pendulum.urdf");
    let plain = figaroh_codegen::Config::new()
        .urdf(&urdf)
        .generate()
        .unwrap();
    let g = figaroh_codegen::Config::new()
        .urdf(&urdf)
        .project_yaml(configs().join("nested/child.yaml"))
        .generate()
        .unwrap();
    assert_eq!(g.project_files.len(), 3, "{:?}", g.project_files);
    let names = g
        .layout
        .names(&g.model, figaroh_codegen::params::NameStyle::Figaroh);
    assert!(
        names.iter().any(|n| n.starts_with("fv")) && names.iter().any(|n| n.starts_with("off")),
        "{names:?}"
    );
    let plain_names = plain
        .layout
        .names(&plain.model, figaroh_codegen::params::NameStyle::Figaroh);
    assert!(
        names.len() > plain_names.len(),
        "{names:?} vs {plain_names:?}"
    );
    assert_ne!(
        g.header, plain.header,
        "the resolved project is in the hash"
    );
}
