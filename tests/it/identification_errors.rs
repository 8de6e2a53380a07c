//! `figaroh identify` on bad inputs: one-line errors naming the file and the problem;
//! results never replaced without `--force`.

use figaroh_runtime::commands::identify::identify_command;
use figaroh_runtime::identification::{identify, IdentificationConfig};
use figaroh_runtime::physical::PhysicalStatus;
use std::path::{Path, PathBuf};

/// A small UR10 project in a fresh folder: `n` samples at 100 Hz of a smooth motion,
/// torques that are any smooth signal (the errors come before any fit).
fn setup(name: &str, n: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("figaroh-ident-err-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = figaroh_tests::fixture_dir().join("urdf/ur10_robot.urdf");
    let mut q = String::from("time,q1,q2,q3,q4,q5,q6\n");
    let mut tau = String::from("t1,t2,t3,t4,t5,t6\n");
    for i in 0..n {
        let t = i as f64 * 0.01;
        let qs: Vec<String> = (0..6)
            .map(|j| {
                format!(
                    "{}",
                    (0.3 + 0.1 * j as f64) * (0.7 * t * (1.0 + j as f64 * 0.3)).sin()
                )
            })
            .collect();
        q.push_str(&format!("{t},{}\n", qs.join(",")));
        let ts: Vec<String> = (0..6)
            .map(|j| format!("{}", (t * (j + 1) as f64).cos()))
            .collect();
        tau.push_str(&format!("{}\n", ts.join(",")));
    }
    std::fs::write(dir.join("q.csv"), q).unwrap();
    std::fs::write(dir.join("tau.csv"), tau).unwrap();
    let yaml = format!(
        "robot:\n  urdf: {}\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      dq_lim_def : 5.0\n      fv : None\n      fs : None\n  problem_params:\n    - is_external_wrench : False\n      is_joint_torques : True\n      has_friction : True\n      has_joint_offset : False\n      has_actuator_inertia : False\n  processing_params:\n    - cut_off_frequency_butterworth: 10.0\n      ts : 0.01\n  tls_params:\n    - mass_load : None\n      which_body_loaded : None\n  data:\n    positions: {{file: q.csv, columns: [q1, q2, q3, q4, q5, q6]}}\n    efforts: {{file: tau.csv, columns: [t1, t2, t3, t4, t5, t6]}}\n",
        urdf.display()
    );
    std::fs::write(dir.join("project.yaml"), yaml).unwrap();
    dir
}

fn edit(path: &Path, from: &str, to: &str) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.contains(from), "{from} not in {}", path.display());
    std::fs::write(path, s.replacen(from, to, 1)).unwrap();
}

/// The error of running the project in `dir`, checked to be one line.
fn error_of(dir: &Path) -> String {
    let e = IdentificationConfig::load(&dir.join("project.yaml"))
        .and_then(|cfg| identify(&cfg, 1, &()).map(|_| ()))
        .expect_err("the run should fail")
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    e
}

#[test]
fn the_small_project_runs() {
    let dir = setup("ok", 600);
    let cfg = IdentificationConfig::load(&dir.join("project.yaml")).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    // The default trim: the filter's settling, not 5 x the order.
    assert!(!r.config.processing.trim_given);
    assert!(r.config.processing.trim > 20);
    assert_eq!(r.n_samples, 600 - 2 * r.config.processing.trim);
    assert_eq!(r.model.n_base(), 36 + 12);
}

#[test]
fn a_missing_column_names_the_file_and_the_column() {
    let dir = setup("col", 600);
    edit(&dir.join("q.csv"), "q3,", "qthree,");
    let e = error_of(&dir);
    assert!(
        e.contains("q.csv:1:") && e.contains("no column 'q3'"),
        "{e}"
    );
}

#[test]
fn a_nan_names_the_file_line_and_column() {
    let dir = setup("nan", 600);
    let p = dir.join("tau.csv");
    let s = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
    lines[57] = "1,2,NaN,4,5,6".into();
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let e = error_of(&dir);
    assert!(
        e.contains("tau.csv:58:") && e.contains("column 't3' is NaN"),
        "{e}"
    );
}

#[test]
fn a_misspelt_key_names_the_file_line_and_key() {
    let dir = setup("key", 600);
    edit(&dir.join("project.yaml"), "has_friction", "has_fricton");
    let e = error_of(&dir);
    assert!(e.contains("project.yaml:12:"), "{e}");
    assert!(e.contains("unknown field `has_fricton`"), "{e}");
    assert!(e.contains("identification.problem_params[0]"), "{e}");
}

#[test]
fn a_wrong_type_names_the_key() {
    let dir = setup("type", 600);
    edit(&dir.join("project.yaml"), "ts : 0.01", "ts : fast");
    let e = error_of(&dir);
    assert!(
        e.contains("project.yaml:17:") && e.contains("processing_params[0].ts"),
        "{e}"
    );
    let dir = setup("type2", 600);
    edit(&dir.join("project.yaml"), "fv : None", "fv : [1, x]");
    let e = error_of(&dir);
    assert!(
        e.contains("identification.robot_params.fv: item 2: expected a number"),
        "{e}"
    );
}

#[test]
fn an_unknown_differentiation_names_the_line_and_the_choices() {
    let dir = setup("diff", 600);
    edit(
        &dir.join("project.yaml"),
        "  data:\n",
        "  processing:\n    differentiation: spline\n  data:\n",
    );
    let e = error_of(&dir);
    assert!(e.contains("project.yaml:22:"), "{e}");
    assert!(
        e.contains("spline") && e.contains("five_point") && e.contains("gradient"),
        "{e}"
    );
}

#[test]
fn a_record_shorter_than_the_filter_names_the_file() {
    let dir = setup("short", 10);
    let e = error_of(&dir);
    assert!(
        e.contains("q.csv") && e.contains("zero-phase filtering"),
        "{e}"
    );
}

#[test]
fn files_of_different_lengths_are_an_error() {
    let dir = setup("len", 600);
    let p = dir.join("tau.csv");
    let s = std::fs::read_to_string(&p).unwrap();
    let short: Vec<&str> = s.lines().take(500).collect();
    std::fs::write(&p, short.join("\n") + "\n").unwrap();
    let e = error_of(&dir);
    assert!(
        e.contains("tau.csv") && e.contains("has 499 samples"),
        "{e}"
    );
}

#[test]
fn results_are_not_replaced_without_force() {
    let dir = setup("force", 600);
    let out = dir.join("results");
    let project = dir.join("project.yaml");
    // The torques of this record are not the robot's (cosines): the physical solve does
    // not end `Solved`, so no identified URDF unless asked, and then its header says so.
    let first = identify_command(&project, Some(&out), false, 2, &()).unwrap();
    assert!(first.result.physical.status != PhysicalStatus::Solved);
    assert!(!out.join("ur10_robot_identified.urdf").exists());
    assert!(
        first
            .report
            .contains("no ur10_robot_identified.urdf written"),
        "{}",
        first.report
    );
    std::fs::remove_dir_all(&out).unwrap();
    edit(
        &project,
        "  data:\n",
        "  physical:\n    write_unsolved: true\n  data:\n",
    );
    let first = identify_command(&project, Some(&out), false, 2, &()).unwrap();
    let urdf = std::fs::read_to_string(out.join("ur10_robot_identified.urdf")).unwrap();
    assert!(urdf.contains("NOT SOLVED"), "{}", &urdf[..300]);
    for f in [
        "summary.json",
        "parameters.yaml",
        "ur10_robot_identified.urdf",
        "torques.png",
        "sigma.svg",
    ] {
        assert!(out.join(f).exists(), "{f} not written: {}", first.report);
    }
    assert!(first.files.len() >= 9);
    // Mark a result, then run again: refused, nothing touched.
    std::fs::write(out.join("summary.json"), "mine").unwrap();
    let e = identify_command(&project, Some(&out), false, 2, &())
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("already exists") && e.contains("--force"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        "mine"
    );
    // Only one file in the way is enough to refuse.
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("torques.svg"), "mine").unwrap();
    assert!(identify_command(&project, Some(&out), false, 2, &()).is_err());
    assert!(
        !out.join("summary.json").exists(),
        "nothing written when refused"
    );
    // With --force everything is replaced.
    identify_command(&project, Some(&out), true, 2, &()).unwrap();
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    assert_eq!(v["status"], "solved");
    assert_eq!(v["n_base_params"], 48);
    assert_ne!(
        std::fs::read_to_string(out.join("torques.svg")).unwrap(),
        "mine"
    );
}

/// A reduction ratio of 1e-320 (subnormal) was reported as "q.csv: column 1: sample 0 is
/// NaN" (issue 18): the ratio itself is named now, with its key and line.
#[test]
fn a_reduction_ratio_that_cannot_divide_is_named() {
    let dir = setup("ratio", 600);
    edit(
        &dir.join("project.yaml"),
        "      fs : None\n",
        "      fs : None\n      reduction_ratio : [1, 1e-320, 1, 1, 1, 1]\n",
    );
    let e = error_of(&dir);
    assert!(
        e.contains("project.yaml:9:")
            && e.contains("reduction_ratio")
            && e.contains("value 2 is 1e-320"),
        "{e}"
    );
}
