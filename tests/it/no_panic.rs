//! User input never panics: the shipped URDFs, project files and CSV records, each
//! mutated many ways (truncated, a byte replaced, a span deleted, a line duplicated;
//! deterministic, seeded), must give either a result or a one-line error that names
//! the file. A small precursor of fuzzing the parsers.

use figaroh_codegen::model::{LoadOptions, MimicPolicy, Model};
use figaroh_codegen::sampling::Rng;
use figaroh_runtime::calibration::{CalibrationConfig, Overrides};
use figaroh_runtime::collision::{CollisionModel, CollisionOptions};
use figaroh_runtime::commands::calibrate::calibrate_command;
use figaroh_runtime::identification::IdentificationConfig;
use figaroh_tests::{models_dir, shipped_project_text};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Bytes a mutation writes: the characters that matter to XML, YAML and CSV.
const JUNK: &[u8] = b"<>\"'/=:-,.#[]{} \n\t9e0xNaN";

/// `n` mutations of `text` (ASCII positions only, so the result stays UTF-8).
fn mutations(text: &str, n: usize, seed: u64) -> Vec<(String, String)> {
    let b = text.as_bytes();
    let mut rng = Rng::new(seed);
    let mut pick = |k: usize| ((rng.uniform() * k as f64) as usize).min(k - 1);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let i = pick(b.len());
        if !b[i].is_ascii() {
            continue;
        }
        let (what, m) = match out.len() % 4 {
            0 => (format!("truncated at byte {i}"), b[..i].to_vec()),
            1 => {
                let c = JUNK[pick(JUNK.len())];
                let mut m = b.to_vec();
                m[i] = c;
                (format!("byte {i} replaced by {:?}", c as char), m)
            }
            2 => {
                let len = 1 + pick(40);
                let j = (i + len).min(b.len());
                let mut m = b[..i].to_vec();
                m.extend_from_slice(&b[j..]);
                (format!("bytes {i}..{j} deleted"), m)
            }
            _ => {
                let start = b[..i]
                    .iter()
                    .rposition(|&c| c == b'\n')
                    .map_or(0, |p| p + 1);
                let end = b[i..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(b.len(), |p| i + p + 1);
                let mut m = b[..end].to_vec();
                m.extend_from_slice(&b[start..end]);
                m.extend_from_slice(&b[end..]);
                (format!("line at byte {i} duplicated"), m)
            }
        };
        if let Ok(s) = String::from_utf8(m) {
            out.push((what, s));
        }
    }
    out
}

/// Runs `f`; a panic fails the test with the mutation named. An error must be one
/// line naming a file: `file`, or another it refers to (a URDF, a record, a
/// project file), whose own name the mutation may have changed.
fn check<T>(what: &str, file: &str, f: impl FnOnce() -> Result<T, String>) -> bool {
    match catch_unwind(AssertUnwindSafe(f)) {
        Err(_) => panic!("{file}, {what}: panicked"),
        Ok(Ok(_)) => true,
        Ok(Err(msg)) => {
            if std::env::var_os("FIGAROH_SHOW_ERRORS").is_some() {
                println!("{what}: {msg}");
            }
            assert!(!msg.contains('\n'), "{file}, {what}: not one line: {msg}");
            let names_a_file = msg.contains(file)
                || [".urdf", ".csv", ".yaml"].iter().any(|x| msg.contains(x))
                || msg.contains(&models_dir().display().to_string());
            assert!(names_a_file, "{file}, {what}: names no file: {msg}");
            false
        }
    }
}

#[test]
fn mutated_urdfs_never_panic() {
    let mut ok = 0;
    let mut n = 0;
    for (robot, urdf) in [
        ("ur10", "ur10_robot.urdf"),
        ("staubli_tx40", "tx40_mdh_modified.urdf"),
        ("tiago", "tiago_48_schunk.urdf"),
    ] {
        let text = std::fs::read_to_string(models_dir().join(robot).join(urdf)).unwrap();
        // TIAGo's gripper has a mimic joint, rejected by default: load it as
        // independent so that the mutations reach the rest of the parser.
        let opts = LoadOptions {
            mimic: MimicPolicy::Independent,
            ..LoadOptions::default()
        };
        assert!(Model::from_urdf_str(&text, "good.urdf", &opts).is_ok());
        for (what, m) in mutations(&text, 400, 11) {
            n += 1;
            let mut model = None;
            ok += check(&what, "bad.urdf", || {
                Model::from_urdf_str(&m, "bad.urdf", &opts)
                    .map(|x| model = Some(x))
                    .map_err(|e| e.to_string())
            }) as usize;
            // The self-collision model reads the <collision> elements the loader skips.
            if let Some(model) = model {
                check(&what, "<urdf>", || {
                    CollisionModel::from_urdf(&model, &m, &CollisionOptions::default())
                        .map(|c| c.collides(&model.neutral()))
                        .map_err(|e| e.to_string())
                });
            }
        }
    }
    // Most single mutations of a URDF break it; some (a digit in a number, a
    // duplicated comment line) leave a valid robot.
    assert!(ok < n, "{ok} of {n} mutations loaded");
}

#[test]
fn mutated_project_files_never_panic() {
    let dir = std::env::temp_dir().join(format!("figaroh-nopanic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("project.yaml");
    let file = p.display().to_string();
    let id = shipped_project_text("staubli_tx40", "identification.yaml");
    assert!(IdentificationConfig::load(&{
        std::fs::write(&p, &id).unwrap();
        p.clone()
    })
    .is_ok());
    let mut errors = 0;
    for (what, m) in mutations(&id, 300, 12) {
        std::fs::write(&p, &m).unwrap();
        errors += !check(&what, &file, || {
            IdentificationConfig::load(&p).map_err(|e| e.to_string())
        }) as usize;
    }
    assert!(errors > 0);
    for robot in ["ur10", "tiago", "talos"] {
        let cal = shipped_project_text(robot, "calibration.yaml");
        for (what, m) in mutations(&cal, 150, 13) {
            std::fs::write(&p, &m).unwrap();
            check(&what, &file, || {
                CalibrationConfig::load(&p, None).map_err(|e| e.to_string())
            });
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_unified_project_files_never_panic() {
    let dir = std::env::temp_dir().join(format!("figaroh-nopanic-unified-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("unified.yaml");
    let file = p.display().to_string();
    let configs = figaroh_tests::fixture_dir().join("figaroh_configs");
    let mut loaded = 0;
    for name in [
        "tiago/config/tiago_unified_config.yaml",
        "tiago_identification/tiago_identification_unified.yaml",
    ] {
        let text = std::fs::read_to_string(configs.join(name)).unwrap();
        for (what, m) in mutations(&text, 150, 14) {
            std::fs::write(&p, &m).unwrap();
            loaded += check(&what, &file, || {
                figaroh_runtime::commands::config::config_report(&p, true)
                    .map_err(|e| e.to_string())
            }) as usize;
        }
    }
    // Many mutations land in comments or values that stay valid.
    assert!(loaded > 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_calibration_records_never_panic() {
    let dir = std::env::temp_dir().join(format!("figaroh-nopanic-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = models_dir().join("ur10");
    let csv = dir.join("record.csv");
    let file = csv.display().to_string();
    let project = dir.join("project.yaml");
    let text = shipped_project_text("ur10", "calibration.yaml").replace(
        &format!("data_file: {}", d.join("calibration.csv").display()),
        &format!("data_file: {file}"),
    );
    assert!(text.contains(&file));
    std::fs::write(&project, text).unwrap();
    let record = std::fs::read_to_string(d.join("calibration.csv")).unwrap();
    let o = Overrides {
        holdout_every: None,
        solver: None,
        mimic_independent: false,
    };
    let (mut ok, mut n) = (0, 0);
    for (what, m) in mutations(&record, 120, 14) {
        std::fs::write(&csv, &m).unwrap();
        n += 1;
        ok += check(&what, &file, || {
            calibrate_command(&project, None, &dir.join("out"), true, &o).map_err(|e| e.to_string())
        }) as usize;
    }
    // A truncated record or a changed digit still calibrates; a broken header does not.
    assert!(ok > 0 && ok < n, "{ok} of {n} mutated records calibrated");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_excitation_inputs_never_panic() {
    use figaroh_runtime::excitation::read_candidates;
    use figaroh_runtime::excitation::ExcitationConfig;
    let dir = std::env::temp_dir().join(format!("figaroh-nopanic-ex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("project.yaml");
    let file = p.display().to_string();
    let text = shipped_project_text("ur10", "optimal_postures.yaml");
    let mut errors = 0;
    for (what, m) in mutations(&text, 150, 21) {
        std::fs::write(&p, &m).unwrap();
        errors += !check(&what, &file, || {
            ExcitationConfig::load(&p).map_err(|e| e.to_string())
        }) as usize;
    }
    assert!(errors > 0);
    // Candidate files: the first postures of FIGAROH's TIAGo file, as YAML and as CSV.
    let d = models_dir().join("tiago");
    let urdf = d.join("tiago_48_hey5.urdf");
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..Default::default()
    };
    let model = Model::from_urdf_file(&urdf, &opts).unwrap();
    let yaml = std::fs::read_to_string(
        d.join("tiago_calibration_joint_configurations_500_pmb2_hey5.yaml"),
    )
    .unwrap();
    let short = yaml[..yaml.find("], [").unwrap() + 1].to_string() + "]\n";
    let csv = "arm_1_joint,arm_2_joint,head_1_joint\n0.1,0.2,0.3\n1.0,-0.5,0.0\n";
    for (name, text, seed) in [("c.yaml", short.as_str(), 22), ("c.csv", csv, 23)] {
        let c = dir.join(name);
        let cfile = c.display().to_string();
        std::fs::write(&c, text).unwrap();
        assert!(
            read_candidates(&c, &model, &urdf, &Default::default()).is_ok(),
            "{name}"
        );
        let mut errors = 0;
        for (what, m) in mutations(text, 100, seed) {
            std::fs::write(&c, &m).unwrap();
            errors += !check(&what, &cfile, || {
                read_candidates(&c, &model, &urdf, &Default::default()).map_err(|e| e.to_string())
            }) as usize;
        }
        assert!(errors > 0, "{name}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
