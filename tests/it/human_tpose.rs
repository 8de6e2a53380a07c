//! Issue 15 (human calibration): `figaroh calibrate models/human/calibration.yaml`, a
//! human's segments from a static T-pose. The shipped project on FIGAROH's T-pose
//! frames (Calib01.csv fitted, Calib02.csv held out), and the refusals of what a user
//! could give wrong. The chord function, the Jacobians and a known-truth bundle
//! adjustment are tested in `figaroh_runtime::calibration::tpose`.

use figaroh_codegen::{LoadOptions, Model};
use figaroh_runtime::calibration::Overrides;
use figaroh_runtime::commands::calibrate::{is_tpose_project, tpose_command, TposeOutcome};
use figaroh_tests::models_dir;
use std::path::PathBuf;
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-tpose-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn shipped() -> &'static (TposeOutcome, PathBuf) {
    static R: OnceLock<(TposeOutcome, PathBuf)> = OnceLock::new();
    R.get_or_init(|| {
        let out = tmp("shipped");
        let project = models_dir().join("human/calibration.yaml");
        assert!(is_tpose_project(&project));
        let r = tpose_command(&project, None, &out, false, &Overrides::default()).unwrap();
        (r, out)
    })
}

/// The shipped T-pose: every inverse kinematics and the bundle adjustment converge;
/// on the 101 held-out frames the calibrated model's joint centres are nearer than the
/// lengths-only model's, nearer than the table's, its markers at most 5 mm RMS; the
/// segments within [0.6, 1.5] of the table's; the URDF written reloads with the same
/// markers and the subject's mass.
#[test]
fn shipped_tpose_calibration() {
    let (o, dir) = shipped();
    let r = &o.result;
    eprintln!("{}", o.result.text_report());
    assert!(r.adjustment.converged);
    assert!(r.warnings().is_empty(), "{:?}", r.warnings());
    assert_eq!(o.summary["warnings"].as_array().unwrap().len(), 0);
    let (h, l, n) = (
        r.heldout.as_ref().unwrap(),
        r.lengths_only_heldout.as_ref().unwrap(),
        r.nominal_heldout.as_ref().unwrap(),
    );
    assert_eq!(h.frames, 101);
    for e in [&r.fit, h, l, n, &r.nominal_fit, &r.lengths_only_fit] {
        assert_eq!(e.not_converged, 0);
    }
    assert!(h.centre_rmse < l.centre_rmse && l.centre_rmse < n.centre_rmse);
    assert!(h.centre_rmse < 0.01, "held-out centres {}", h.centre_rmse);
    assert!(h.marker_rmse < 0.005 && h.marker_rmse <= n.marker_rmse);
    for s in &r.segments {
        let k = s.calibrated_ratio();
        assert!((0.6..1.5).contains(&k), "{}: {k}", s.name);
    }
    // The plate: 94.36 kg over the fit frames.
    assert!(
        (r.subject_mass.0 - 94.364).abs() < 1e-2,
        "{:?}",
        r.subject_mass
    );
    let s = &o.summary;
    assert_eq!(s["kind"], "tpose");
    assert!(s["urdf_check"]["max_marker_difference_m"].as_f64().unwrap() < 1e-9);
    assert_eq!(s["heldout_file"]["swapped"].as_array().unwrap().len(), 5);
    let text = std::fs::read_to_string(dir.join("human_scaled.urdf")).unwrap();
    let m = Model::from_urdf_str(
        &text,
        "scaled",
        &LoadOptions {
            free_flyer: true,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert!((m.total_mass() - r.subject_mass.0).abs() < 1e-6);
    for j in &m.joints {
        assert!(j.body.physical_defect().is_none(), "{}", j.name);
    }
    assert_eq!(
        m.frames
            .iter()
            .filter(|f| f.name.ends_with("_marker"))
            .count(),
        35
    );
    for f in [
        "summary.json",
        "tpose_residuals.png",
        "tpose_residuals.svg",
        "segment_lengths.png",
        "segment_lengths.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
}

/// Nothing is replaced without `force`.
#[test]
fn existing_outputs_are_refused() {
    let (_, dir) = shipped();
    let project = models_dir().join("human/calibration.yaml");
    let before = std::fs::read(dir.join("summary.json")).unwrap();
    let e = tpose_command(&project, None, dir, false, &Overrides::default())
        .err()
        .expect("refused");
    assert!(e.to_string().contains("exists"), "{e}");
    assert_eq!(std::fs::read(dir.join("summary.json")).unwrap(), before);
}

/// A project in `dir` with the shipped files, `edit` applied to the shipped text.
fn project_with(name: &str, edit: &dyn Fn(String) -> String) -> PathBuf {
    let dir = tmp(name);
    let text = figaroh_tests::shipped_project_text("human", "calibration.yaml");
    let p = dir.join("calibration.yaml");
    std::fs::write(&p, edit(text)).unwrap();
    p
}

fn error_of(p: &std::path::Path) -> String {
    let out = p.parent().unwrap().join("out");
    let e = tpose_command(p, None, &out, false, &Overrides::default())
        .err()
        .expect("an error");
    assert!(!out.join("summary.json").exists(), "nothing is written");
    e.to_string()
}

/// Calib02.csv's arm labels are the other side's: without the project's `swap` the
/// side check refuses the file, naming the pairs and the key to give.
#[test]
fn swapped_labels_are_refused() {
    let p = project_with("noswap", &|t| {
        t.lines()
            .filter(|l| !l.trim_start().starts_with("swap:"))
            .map(|l| format!("{l}\n"))
            .collect()
    });
    let e = error_of(&p);
    assert!(e.contains("Calib02.csv"), "{e}");
    assert!(
        e.contains("LSHO is right of RSHO in 101 of 101 frames"),
        "{e}"
    );
    assert!(e.contains("tpose.heldout.swap: [[LSHO, RSHO]"), "{e}");
    assert!(
        !e.contains("LASI is right"),
        "the pelvis defines the sides: {e}"
    );
    assert!(
        !e.contains("LKNE is right"),
        "the legs are labelled right: {e}"
    );
}

/// Wrong keys and values name the file and the key.
#[test]
fn project_errors_name_the_key() {
    for (from, to, want) in [
        ("  unit: mm\n", "  unit: inch\n", "tpose.unit: `inch`: expected mm or m"),
        ("knee: 0.1075", "knee: 1075", "tpose.widths.knee: 1075: expected a full joint width"),
        ("  mass: plate\n", "  mass: scale\n", "tpose.mass"),
        ("  unit: mm\n", "  unit: mm\n  units: mm\n", "units"),
        ("[LFIN, RFIN]", "[LFIN, RHAND]", "tpose.heldout.swap: [LFIN, RHAND]: not two Plug-in-Gait markers"),
        (
            "tpose:\n",
            "calibration:\n  calib_level: joint_offset\n  tool_frame: left_hand\n  markers:\n    - ref_joint: left_wrist_X\n      measure: [True, True, True, False, False, False]\ntpose:\n",
            "has both calibration: and tpose:",
        ),
    ] {
        let p = project_with("keys", &|t| {
            assert!(t.contains(from), "{from}");
            t.replacen(from, to, 1)
        });
        let e = error_of(&p);
        assert!(e.contains(want), "{from} -> {to}: {e}");
        assert!(e.contains("calibration.yaml"), "{e}");
    }
}

/// A marker file without a marker's column, or with a cell that is not a number, is an
/// error naming the file, the line and the column.
#[test]
fn marker_file_errors_name_the_line() {
    let src = std::fs::read_to_string(models_dir().join("human/Calib01.csv")).unwrap();
    for (name, text, want) in [
        (
            "missing",
            src.replacen("LKNEx", "LKNEq", 1),
            "no column LKNEx",
        ),
        (
            "number",
            {
                let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
                let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
                cells[5] = "n/a".into();
                lines[3] = cells.join(",");
                lines.join("\n")
            },
            "Calib01.csv:4: column `RFHDy`: expected a number, got `n/a`",
        ),
        (
            "empty",
            src.lines().next().unwrap().to_string(),
            "no marker frame",
        ),
        (
            // RASI on LASI in the third frame: no pelvis axes, no centres.
            "coincident",
            {
                let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
                let names: Vec<String> = lines[0]
                    .split(',')
                    .map(|c| {
                        c.trim_matches(|c| "'\u{2018}\u{2019}".contains(c))
                            .to_string()
                    })
                    .collect();
                let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
                for ax in ["x", "y", "z"] {
                    let l = names
                        .iter()
                        .position(|n| *n == format!("LASI{ax}"))
                        .unwrap();
                    let r = names
                        .iter()
                        .position(|n| *n == format!("RASI{ax}"))
                        .unwrap();
                    cells[r] = cells[l].clone();
                }
                lines[3] = cells.join(",");
                lines.join("\n")
            },
            "Calib01.csv:4: the joint centres of this frame are undefined",
        ),
    ] {
        let p = project_with(&format!("csv-{name}"), &|t| {
            t.replace(
                &models_dir().join("human/Calib01.csv").display().to_string(),
                "Calib01.csv",
            )
        });
        std::fs::write(p.parent().unwrap().join("Calib01.csv"), &text).unwrap();
        let e = error_of(&p);
        assert!(e.contains("Calib01.csv") && e.contains(want), "{name}: {e}");
    }
}
