//! Writing the results: `parameters.yaml`, the calibrated URDF (each chain joint's
//! `<origin>` composed with its correction, one fixed frame per marker), checked by
//! reloading it and reproducing the calibrated marker poses.

use super::config::{CalibLevel, MeasurementKind};
use super::lie::{pose_from_xyz_rpy, xyz_rpy_of};
use super::model::Group;
use super::results::CalibrationResult;
use crate::Error;
use figaroh_codegen::algo::{forward_kinematics, frame_placement, Workspace};
use figaroh_codegen::model::FrameKind;
use figaroh_codegen::spatial::Se3;
use figaroh_codegen::{LoadOptions, MimicPolicy, Model};
use serde_json::{json, Value};

/// Name of marker `k`'s frame (0-based `k`) in the calibrated URDF.
pub(crate) fn marker_link(k: usize) -> String {
    format!("calibration_marker_{}", k + 1)
}

/// Shortest round-trip decimal, in exponent form for tiny values.
fn num(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-4 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Where text can be inserted before the closing `</robot>` of `doc` (of `text`).
pub(crate) fn robot_close(doc: &roxmltree::Document, text: &str) -> usize {
    let end = doc.root_element().range().end;
    text[..end].rfind("</robot>").unwrap_or(end)
}

/// `text` with every byte range of `edits` (not overlapping) replaced by its text.
pub(crate) fn apply_edits(text: &str, mut edits: Vec<(std::ops::Range<usize>, String)>) -> String {
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut out = text.to_string();
    for (r, s) in edits {
        out.replace_range(r, &s);
    }
    out
}

fn fmt6(x: &[f64; 6]) -> (String, String) {
    (
        format!("{} {} {}", num(x[0]), num(x[1]), num(x[2])),
        format!("{} {} {}", num(x[3]), num(x[4]), num(x[5])),
    )
}

fn parse3(s: Option<&str>) -> Result<[f64; 3], String> {
    let Some(s) = s else { return Ok([0.0; 3]) };
    let v: Vec<f64> = s
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("`{s}` is not 3 numbers"))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != 3 {
        return Err(format!("`{s}` is not 3 numbers"));
    }
    Ok([v[0], v[1], v[2]])
}

impl CalibrationResult {
    /// The corrections of the chain joints: `(joint, new placement delta)`.
    pub fn joint_deltas(&self) -> Vec<(String, Se3<f64>)> {
        self.cm
            .chain
            .iter()
            .map(|&j| {
                (
                    self.cm.model.joints[j].name.clone(),
                    self.cm.joint_delta(&self.fit.theta, j),
                )
            })
            .collect()
    }

    /// The calibrated base pose and marker poses `[x y z r p y]`, or the plane
    /// (unit normal and offset in the base frame) and the contact points.
    pub fn frames_json(&self) -> Value {
        let t = &self.fit.theta;
        let group = |g: Group| -> Vec<f64> {
            self.cm
                .params
                .iter()
                .zip(t)
                .filter(|(p, _)| p.group == g)
                .map(|(_, &x)| x)
                .collect()
        };
        match self.config.measurement {
            MeasurementKind::Pose => json!({
                "base_pose": group(Group::Base),
                "tip_poses": (0..self.cm.masks.len()).map(|k| group(Group::Tip(k))).collect::<Vec<_>>(),
            }),
            MeasurementKind::Plane => {
                let (nrm, _, offset) = self.cm.plane_normal(t);
                json!({
                    "plane": {"normal_in_base_frame": nrm, "offset_m": offset},
                    "tip_positions": (0..self.cm.masks.len()).map(|k| group(Group::Tip(k))).collect::<Vec<_>>(),
                })
            }
        }
    }

    /// The text of `parameters.yaml`.
    pub fn parameters_yaml(&self) -> String {
        let deltas: serde_json::Map<String, Value> = self
            .joint_deltas()
            .into_iter()
            .map(|(n, d)| {
                let x = xyz_rpy_of(&d);
                (n, json!({"xyz": &x[..3], "rpy": &x[3..]}))
            })
            .collect();
        let doc = json!({
            "urdf": self.config.urdf.display().to_string(),
            "calib_level": match self.config.level { CalibLevel::FullParams => "full_params", CalibLevel::JointOffset => "joint_offset" },
            "base_frame": self.config.base_frame,
            "tool_frame": self.config.tool_frame,
            "identified": self.params.iter().map(|p| json!({
                "name": p.name, "value": p.value,
                "std": if p.std.is_finite() { json!(p.std) } else { Value::Null },
                "std_percent": if p.std_percent.is_finite() { json!(p.std_percent) } else { Value::Null },
                "expression": p.expression,
            })).collect::<Vec<_>>(),
            "absorbed_fixed_at_nominal": self.absorbed,
            "frames": self.frames_json(),
            "joint_origin_corrections": deltas,
        });
        serde_yaml::to_string(&doc).unwrap_or_default()
    }

    /// The calibrated URDF: the original text with each chain joint's `<origin>`
    /// replaced by `origin * correction`, and a fixed link per marker on the tool
    /// link (when the tool frame is a link or a moving joint).
    pub fn calibrated_urdf(&self) -> Result<String, Error> {
        let path = &self.config.urdf;
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::in_file(path, format!("cannot read: {e}")))?;
        let doc = roxmltree::Document::parse(&text)
            .map_err(|e| Error::in_file(path, format!("not XML: {e}")))?;
        // (byte range to replace, replacement)
        let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
        for (name, delta) in self.joint_deltas() {
            // Only `<robot>`'s own `<joint>` children (transmissions name joints too).
            let Some(jn) = doc
                .root_element()
                .children()
                .find(|n| n.has_tag_name("joint") && n.attribute("name") == Some(name.as_str()))
            else {
                return Err(Error::in_file(
                    path,
                    format!("joint `{name}` not found in the URDF text"),
                ));
            };
            let origin = jn.children().find(|n| n.has_tag_name("origin"));
            let (xyz, rpy) = match origin {
                Some(o) => (
                    parse3(o.attribute("xyz")).map_err(|e| {
                        Error::in_file(path, format!("joint `{name}` origin xyz: {e}"))
                    })?,
                    parse3(o.attribute("rpy")).map_err(|e| {
                        Error::in_file(path, format!("joint `{name}` origin rpy: {e}"))
                    })?,
                ),
                None => ([0.0; 3], [0.0; 3]),
            };
            let old = pose_from_xyz_rpy(&[xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]]);
            let new = xyz_rpy_of(&(old * delta));
            let (x, r) = fmt6(&new);
            let tag = format!("<origin xyz=\"{x}\" rpy=\"{r}\"/>");
            match origin {
                Some(o) => edits.push((o.range(), tag)),
                None => {
                    // Right after the opening tag of the joint element.
                    let start = jn.range().start;
                    let open_end = text[start..]
                        .find('>')
                        .map(|i| start + i + 1)
                        .unwrap_or(start);
                    edits.push((open_end..open_end, tag));
                }
            }
        }
        // Marker frames.
        let tf = &self.cm.model.frames[self.cm.tool_frame];
        let tool_link = match tf.kind {
            FrameKind::Body => Some(tf.name.clone()),
            FrameKind::Joint => tf
                .parent_joint
                .map(|j| self.cm.model.joints[j].link.clone()),
            // A fixed joint's frame is its child link's: the frame right after it
            // (frames are in Pinocchio order, a link after the joint that brings it).
            FrameKind::FixedJoint => self
                .cm
                .model
                .frames
                .get(self.cm.tool_frame + 1)
                .filter(|f| f.kind == FrameKind::Body && f.placement == tf.placement)
                .map(|f| f.name.clone()),
        };
        if let Some(link) = tool_link {
            let mut extra = String::new();
            for k in 0..self.cm.masks.len() {
                let s = self.cm.group_start(Group::Tip(k)).unwrap();
                let mut x = [0.0; 6];
                for c in 0..6 {
                    if s + c < self.cm.n_params() && self.cm.params[s + c].group == Group::Tip(k) {
                        x[c] = self.fit.theta[s + c];
                    }
                }
                let (xyz, rpy) = fmt6(&x);
                let m = marker_link(k);
                extra.push_str(&format!(
                    "  <!-- figaroh calibrate: marker {} -->\n  <link name=\"{m}\"/>\n  <joint name=\"{m}_joint\" type=\"fixed\">\n    <parent link=\"{link}\"/>\n    <child link=\"{m}\"/>\n    <origin xyz=\"{xyz}\" rpy=\"{rpy}\"/>\n  </joint>\n",
                    k + 1
                ));
            }
            let close = robot_close(&doc, &text);
            edits.push((close..close, extra));
        }
        Ok(apply_edits(&text, edits))
    }

    /// Reloads `urdf_text` and returns the largest difference (translation [m] or
    /// rotation-matrix entry) between its marker poses (with the calibrated base pose)
    /// and the calibrated model's, over the calibration postures.
    pub fn check_calibrated_urdf(&self, urdf_text: &str) -> Result<f64, Error> {
        let opts = LoadOptions {
            free_flyer: self.config.free_flyer,
            mimic: MimicPolicy::Independent,
            strict_inertia: false,
            ..LoadOptions::default()
        };
        let m = Model::from_urdf_str(urdf_text, "calibrated.urdf", &opts)?;
        if m.joints.len() != self.cm.model.joints.len()
            || m.joints
                .iter()
                .zip(&self.cm.model.joints)
                .any(|(a, b)| a.name != b.name)
        {
            return Err(Error::msg(
                "calibrated URDF: joints differ from the original",
            ));
        }
        let ev = self.cm.evaluate(&self.fit.theta, &self.train, false);
        let base = match self.config.measurement {
            MeasurementKind::Pose => {
                let mut x = [0.0; 6];
                let s = self.cm.group_start(Group::Base).unwrap();
                x.copy_from_slice(&self.fit.theta[s..s + 6]);
                pose_from_xyz_rpy(&x)
            }
            MeasurementKind::Plane => Se3::identity(),
        };
        let bf = self
            .cm
            .base_frame
            .map(|b| self.cm.model.frames[b].name.clone());
        let base_idx = bf.map(|n| m.frame_index(&n).unwrap());
        let mut ws = Workspace::<f64>::new(&m);
        let mut worst: f64 = 0.0;
        for (i, p) in self.train.iter().enumerate() {
            forward_kinematics(&m, &mut ws, &p.q);
            let ob = base_idx
                .map(|b| frame_placement(&m, &ws, b))
                .unwrap_or_else(Se3::identity);
            for k in 0..self.cm.masks.len() {
                let f = m
                    .frame_index(&marker_link(k))
                    .ok_or_else(|| Error::msg("calibrated URDF: marker frame missing"))?;
                let got = base * ob.inverse() * frame_placement(&m, &ws, f);
                let want = ev.poses[i][k];
                for r in 0..3 {
                    worst = worst.max((got.trans.0[r] - want.trans.0[r]).abs());
                    for c in 0..3 {
                        worst = worst.max((got.rot.0[r][c] - want.rot.0[r][c]).abs());
                    }
                }
            }
        }
        Ok(worst)
    }
}
