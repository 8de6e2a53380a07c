//! Helpers shared by the end-to-end tests: the Pinocchio fixtures (`fixtures/`, schema
//! in `fixtures/SCHEMA.md`) read with `serde_json::Value` only, independently of the
//! runtime's own reader, and tolerance checks that report the worst error.

#![forbid(unsafe_code)]

use figaroh_codegen::model::{FrameKind, LoadOptions, MimicPolicy, Model};
use figaroh_codegen::spatial::{Mat3, Se3, Vec3};
use serde_json::Value;
use std::path::PathBuf;

/// `tests/fixtures`.
pub fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

/// `models/`, the shipped robots and their project files.
pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// The shipped project file `models/<robot>/<file>` with the file names it gives
/// (`urdf:`, `file:`, `data_file:`) made absolute, so that a test can write a changed
/// copy anywhere.
pub fn shipped_project_text(robot: &str, file: &str) -> String {
    let dir = models_dir().join(robot);
    let text = std::fs::read_to_string(dir.join(file)).expect("shipped project file");
    text.lines()
        .map(|l| {
            let t = l.trim_start();
            for k in ["urdf", "file", "data_file"] {
                if let Some(v) = t.strip_prefix(&format!("{k}: ")) {
                    let indent = &l[..l.len() - t.len()];
                    return format!("{indent}{k}: {}\n", dir.join(v.trim()).display());
                }
            }
            format!("{l}\n")
        })
        .collect()
}

/// Every fixture in `fixtures/` (data-driven: adding a robot means adding its JSON).
pub fn fixture_names() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(fixture_dir())
        .expect("fixtures dir")
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "json")
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    v.sort();
    v
}

/// One fixture state: `q`, `v`, `a` in our order, and its JSON.
pub type FixtureState<'a> = (Vec<f64>, Vec<f64>, Vec<f64>, &'a Value);

/// A fixture and the model loaded from its URDF.
pub struct Fixture {
    /// File stem.
    pub name: String,
    /// The whole JSON.
    pub json: Value,
    /// Our model of the same URDF (mimic joints independent, as Pinocchio).
    pub model: Model,
    /// URDF path.
    pub urdf: PathBuf,
    /// With a free flyer.
    pub free_flyer: bool,
}

impl Fixture {
    /// Our index of the fixture's (Pinocchio's) frame `index`: same name and kind.
    pub fn frame(&self, index: usize) -> usize {
        let f = &self.json["frames"][index];
        let name = f["name"].as_str().unwrap();
        let kind = match f["type"].as_str().unwrap() {
            "BODY" => FrameKind::Body,
            "JOINT" => FrameKind::Joint,
            _ => FrameKind::FixedJoint,
        };
        self.model
            .frames
            .iter()
            .position(|g| g.name == name && g.kind == kind)
            .unwrap_or_else(|| panic!("{}: no frame {name} ({kind:?})", self.name))
    }

    /// The controller quantities of this robot's states (`dynamics/<name>.json`).
    pub fn dynamics(&self) -> Value {
        let path = fixture_dir().join(format!("dynamics/{}.json", self.name));
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: no dynamics fixture ({e})", path.display()));
        serde_json::from_str(&text).unwrap()
    }

    /// Loads `fixtures/<name>.json` and its URDF.
    pub fn load(name: &str) -> Fixture {
        let path = fixture_dir().join(format!("{name}.json"));
        let json: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let urdf = fixture_dir().join(json["urdf"].as_str().unwrap());
        let free_flyer = json["conventions"]["root"] == "free_flyer";
        let opts = LoadOptions {
            free_flyer,
            mimic: MimicPolicy::Independent,
            strict_inertia: false,
            ..LoadOptions::default()
        };
        let model = Model::from_urdf_file(&urdf, &opts).unwrap();
        Fixture {
            name: name.to_string(),
            json,
            model,
            urdf,
            free_flyer,
        }
    }

    /// The fixture's joints as `(name, idx_q, nq, idx_v, nv)`.
    pub fn joints(&self) -> Vec<(String, usize, usize, usize, usize)> {
        self.json["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| {
                (
                    j["name"].as_str().unwrap().to_string(),
                    j["idx_q"].as_u64().unwrap() as usize,
                    j["nq"].as_u64().unwrap() as usize,
                    j["idx_v"].as_u64().unwrap() as usize,
                    j["nv"].as_u64().unwrap() as usize,
                )
            })
            .collect()
    }

    /// For each of our velocity indices, the fixture's.
    pub fn v_map(&self) -> Vec<usize> {
        let mut m = vec![usize::MAX; self.model.nv];
        for (name, _, _, iv, nv) in self.joints() {
            let j = self
                .model
                .joint_index(&name)
                .unwrap_or_else(|| panic!("joint {name}"));
            let ours = self.model.joints[j].idx_v;
            for d in 0..nv {
                m[ours + d] = iv + d;
            }
        }
        m
    }

    /// A fixture vector in `q` layout, in our order.
    pub fn q_ours(&self, q: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.model.nq];
        for (name, iq, nq, _, _) in self.joints() {
            let j = self.model.joint_index(&name).unwrap();
            let ours = self.model.joints[j].idx_q;
            out[ours..ours + nq].copy_from_slice(&q[iq..iq + nq]);
        }
        out
    }

    /// A fixture vector in `v` layout, in our order.
    pub fn v_ours(&self, v: &[f64]) -> Vec<f64> {
        self.v_map().iter().map(|&k| v[k]).collect()
    }

    /// The states: `(q, v, a)` in our order, and the state JSON.
    pub fn states(&self) -> Vec<FixtureState<'_>> {
        self.json["states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    self.q_ours(&vecf(&s["q"])),
                    self.v_ours(&vecf(&s["v"])),
                    self.v_ours(&vecf(&s["a"])),
                    s,
                )
            })
            .collect()
    }
}

/// A JSON list of numbers.
pub fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A JSON matrix (list of rows).
pub fn matf(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vecf).collect()
}

/// A JSON placement `{translation, rotation}`.
pub fn se3(v: &Value) -> Se3<f64> {
    let t = vecf(&v["translation"]);
    let r = matf(&v["rotation"]);
    Se3 {
        rot: Mat3([
            [r[0][0], r[0][1], r[0][2]],
            [r[1][0], r[1][1], r[1][2]],
            [r[2][0], r[2][1], r[2][2]],
        ]),
        trans: Vec3([t[0], t[1], t[2]]),
    }
}

/// Largest entry-wise difference between two placements.
pub fn se3_diff(a: &Se3<f64>, b: &Se3<f64>) -> f64 {
    let mut d: f64 = 0.0;
    for r in 0..3 {
        d = d.max((a.trans.0[r] - b.trans.0[r]).abs());
        for c in 0..3 {
            d = d.max((a.rot.0[r][c] - b.rot.0[r][c]).abs());
        }
    }
    d
}

/// Error of `got` against `want` scaled as the tests' tolerance rule: absolute where
/// `|want| <= 1`, relative above (`|got - want| / max(1, |want|)`).
pub fn scaled_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(1.0)
}

/// Tracks the largest error seen, with where it happened.
#[derive(Default, Debug)]
pub struct Worst {
    /// Largest error.
    pub err: f64,
    /// Where.
    pub at: String,
}

impl Worst {
    /// Records one comparison.
    pub fn see(&mut self, err: f64, at: impl FnOnce() -> String) {
        if err > self.err || err.is_nan() {
            self.err = if err.is_nan() { f64::INFINITY } else { err };
            self.at = at();
        }
    }
}
