//! The `tpose:` section as written (ours: `figaroh calibrate` of a human from a static
//! T-pose; the runtime's `figaroh_runtime::calibration::tpose` checks it;
//! `docs/calibration.md` documents it):
//!
//! ```yaml
//! tpose:
//!   fit: {file: Calib01.csv}          # marker frames the model is scaled and the markers located on
//!   heldout:                          # frames only evaluated (optional)
//!     file: Calib02.csv
//!     swap: [[LSHO, RSHO]]            # labels exchanged in this file (checked: a side test refuses swapped labels)
//!   unit: mm                          # of the marker coordinates: mm (default) or m
//!   widths: {knee: 0.1075, ankle: 0.0925, elbow: 0.0625, wrist: 0.0725}   # full joint widths [m]
//!   mass: plate                       # the subject's mass: plate (mean |Fz0| / g of the fit frames) or kg
//!   regularisation: 0.01              # inverse kinematics' pull towards the T-pose
//! ```
#![allow(missing_docs)]

use serde::Deserialize;

/// One marker file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerFileSpec {
    /// The CSV, relative to the project file.
    pub file: String,
    /// Pairs of marker labels exchanged in this file before anything is computed.
    #[serde(default)]
    pub swap: Vec<[String; 2]>,
}

/// Full joint widths [m] (Plug-in-Gait's subject measurements).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointWidths {
    pub knee: f64,
    pub ankle: f64,
    pub elbow: f64,
    pub wrist: f64,
}

/// `mass:` a number [kg] or `plate`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum MassSpec {
    Kg(f64),
    Word(String),
}

/// `tpose:`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TposeSection {
    pub fit: MarkerFileSpec,
    pub heldout: Option<MarkerFileSpec>,
    pub unit: Option<String>,
    pub widths: JointWidths,
    pub mass: Option<MassSpec>,
    pub regularisation: Option<f64>,
}
