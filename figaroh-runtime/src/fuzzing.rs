//! Entry points of the fuzz targets (`fuzz/`, `tools/fuzz.sh`): the crate-private
//! readers, built only under `cargo fuzz` (`--cfg fuzzing`), never part of the API.

use crate::Error;
use figaroh_codegen::project::Project;
use figaroh_codegen::{LoadOptions, Model};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// The UR10 of `models/ur10`.
pub fn ur10() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| {
        Model::from_urdf_file(
            models().join("ur10/ur10_robot.urdf"),
            &LoadOptions::default(),
        )
        .expect("the shipped UR10 loads")
    })
}

/// A file of this process for one input (the readers take paths).
fn scratch(ext: &str, data: &[u8]) -> PathBuf {
    let p = std::env::temp_dir().join(format!("figaroh-fuzz-{}.{ext}", std::process::id()));
    std::fs::write(&p, data).expect("the temporary folder is writable");
    p
}

/// [`crate::csv`]'s table of `names` in `text`: (lines, columns).
pub fn csv_table(text: &str, names: &[String]) -> Result<(usize, Vec<Vec<f64>>), Error> {
    let t = crate::csv::parse_table(Path::new("fuzz.csv"), text, names)?;
    Ok((t.lines.len(), t.columns))
}

/// The fixture-schema states of `text` for `model`: how many.
pub fn states(text: &str, model: &Model) -> Result<usize, Error> {
    Ok(crate::states::parse_states(text, Path::new("fuzz.json"), model)?.len())
}

/// A candidate-posture file (CSV or FIGAROH's YAML) for the UR10: how many.
pub fn candidates(data: &[u8], csv: bool) -> Result<usize, Error> {
    let path = scratch(if csv { "csv" } else { "yaml" }, data);
    let urdf = models().join("ur10/ur10_robot.urdf");
    let c = crate::excitation::read_candidates(&path, ur10(), &urdf, &Default::default())?;
    Ok(c.q.len())
}

/// A calibration record for the UR10's 6 joints and one marker's position: how many
/// postures.
pub fn calibration_record(data: &[u8]) -> Result<usize, Error> {
    let path = scratch("csv", data);
    let model = ur10();
    let chain: Vec<usize> = (0..model.joints.len()).collect();
    let mask = [true, true, true, false, false, false];
    Ok(crate::calibration::data::read_postures(&path, model, &chain, &[mask])?.len())
}

/// The calibration's reading of `project`.
pub fn calibration_config(project: &Project) -> Result<(), Error> {
    crate::calibration::CalibrationConfig::from_project(project, None).map(|_| ())
}

/// A T-pose marker file (`tpose.fit`, millimetres): how many frames, after the side
/// check and the joint centres of every frame (finite, or an error naming the line).
pub fn tpose_markers(data: &[u8]) -> Result<usize, Error> {
    use crate::calibration::tpose::{centres_of, read_markers, Widths};
    let path = scratch("csv", data);
    let spec = figaroh_codegen::project::tpose::MarkerFileSpec {
        file: path.display().to_string(),
        swap: Vec::new(),
    };
    let m = read_markers(&path, &spec, 1e-3, "tpose.fit", Path::new("fuzz.yaml"))?;
    let w = Widths {
        knee: 0.1075,
        ankle: 0.0925,
        elbow: 0.0625,
        wrist: 0.0725,
    };
    Ok(centres_of(&m, &w)?.len())
}
