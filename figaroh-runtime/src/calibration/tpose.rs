//! Geometric calibration of a human from a static T-pose (`tpose:` projects of
//! `figaroh calibrate`): Plug-in-Gait markers -> joint centres -> the model's segment
//! lengths scaled to them -> the joint origins identified with the fit frames' poses
//! (a bundle adjustment) -> every marker located in its segment; the anthropometric
//! table's masses and inertias rescaled to the subject (a prior for the force-plate
//! identification).
//!
//! Stages, each a function: [`read_markers`] (the CSV, its labels checked for swapped
//! sides), [`joint_centres`] and [`centres_of`] (per frame), [`segment_lengths`] and
//! [`scaled_model`] (lengths only, FIGAROH's way), [`adjust_origins`] (the bundle
//! adjustment), [`inverse_kinematics`] and [`fit_pose`] (per frame), [`scaled_bodies`],
//! [`locate_markers`] (interquartile filter, mean), [`evaluate`] (centre and marker
//! residuals on any frames), and [`calibrate_tpose`] which runs them in order on the
//! fit frames and evaluates the calibrated, the lengths-only and the table's model on
//! the fit and the held-out frames. Both least-squares problems run on one projected
//! Levenberg-Marquardt (angles held at their limits when the step would leave them).
//!
//! Conventions of the human model (FIGAROH's ISB model, `models/human/human.urdf`):
//! segment axes x forward, y up, z right; the T-pose is the zero configuration with
//! both `*_shoulder_X` at -pi/2 (arms abducted).

use crate::calibration::lie::exp3;
use crate::Error;
use figaroh_codegen::algo::{forward_kinematics, Workspace};
use figaroh_codegen::model::JointKind;
use figaroh_codegen::project::tpose::{MarkerFileSpec, MassSpec, TposeSection};
use figaroh_codegen::Model;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// The 35 Plug-in-Gait markers, in the column order of the shipped files.
pub const MARKERS: [&str; 35] = [
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LELB", "LWRA",
    "LWRB", "LFIN", "RSHO", "RELB", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI", "RPSI", "LTHI",
    "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE",
];

/// The link each marker is located in, and its report group.
pub fn marker_link(m: &str) -> (&'static str, &'static str) {
    let side = |l: &'static str, r: &'static str| if m.starts_with('L') { l } else { r };
    match m {
        "LFHD" | "RFHD" | "LBHD" | "RBHD" => ("middle_head", "head"),
        "C7" | "T10" | "CLAV" | "STRN" | "RBAK" => ("middle_thorax", "trunk"),
        "LASI" | "RASI" | "LPSI" | "RPSI" => ("middle_pelvis", "pelvis"),
        _ => {
            let base = &m[1..];
            let link = match base {
                "SHO" => side("left_upperarm", "right_upperarm"),
                "ELB" => side("left_lowerarm", "right_lowerarm"),
                "WRA" | "WRB" | "FIN" => side("left_hand", "right_hand"),
                "THI" => side("left_upperleg", "right_upperleg"),
                "KNE" | "TIB" => side("left_lowerleg", "right_lowerleg"),
                _ => side("left_foot", "right_foot"), // ANK, HEE, TOE
            };
            let group = match base {
                "SHO" | "ELB" | "WRA" | "WRB" | "FIN" => side("left_arm", "right_arm"),
                _ => side("left_leg", "right_leg"),
            };
            (link, group)
        }
    }
}

/// The report groups, in order.
pub const GROUPS: [&str; 7] = [
    "head",
    "trunk",
    "pelvis",
    "left_arm",
    "right_arm",
    "left_leg",
    "right_leg",
];

fn idx(m: &str) -> usize {
    MARKERS
        .iter()
        .position(|&x| x == m)
        .expect("a Plug-in-Gait marker")
}

/// One file's marker frames.
#[derive(Clone, Debug)]
pub struct MarkerFrames {
    /// The file.
    pub path: PathBuf,
    /// Per frame, the 35 markers [m] in the order of [`MARKERS`].
    pub frames: Vec<[Vector3<f64>; 35]>,
    /// Per frame, the plate's vertical force `Fz0` [N], when the file has it.
    pub fz: Option<Vec<f64>>,
    /// Per frame, its line in the file (1-based).
    pub lines: Vec<u32>,
    /// The label pairs exchanged (the project's `swap`).
    pub swapped: Vec<[String; 2]>,
}

/// A header cell without the quotes the shipped files carry (ASCII and typographic).
fn clean(cell: &str) -> String {
    cell.trim()
        .trim_matches(|c| matches!(c, '\'' | '"' | '\u{2018}' | '\u{2019}'))
        .trim()
        .to_string()
}

/// Reads a marker CSV (`time`, then `NAMEx, NAMEy, NAMEz` per marker, any order, extra
/// columns allowed; `unit` metres per file unit), applies `spec.swap`, and refuses
/// labels on the wrong side of the body (see [`side_check`]); `key` names the
/// project key for messages (`tpose.fit`, `tpose.heldout`) of the project `project`.
pub fn read_markers(
    path: &Path,
    spec: &MarkerFileSpec,
    unit: f64,
    key: &str,
    project: &Path,
) -> Result<MarkerFrames, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::in_file(path, "is empty (expected a header and marker frames)"))?;
    let names: Vec<String> = header.split(',').map(clean).collect();
    let col = |n: &str| names.iter().position(|h| h == n);
    let mut cols = Vec::with_capacity(35 * 3);
    let mut missing = Vec::new();
    for m in MARKERS {
        for ax in ["x", "y", "z"] {
            match col(&format!("{m}{ax}")) {
                Some(c) => cols.push(c),
                None => missing.push(format!("{m}{ax}")),
            }
        }
    }
    if !missing.is_empty() {
        return Err(Error::at_line(
            path,
            1,
            format!(
                "no column {} (the 35 Plug-in-Gait markers are needed, as NAMEx, NAMEy, NAMEz: {})",
                missing.join(", "),
                MARKERS.join(" ")
            ),
        ));
    }
    let fz_col = col("Fz0").or_else(|| col("Fz"));
    let mut frames = Vec::new();
    let mut fz = Vec::new();
    let mut line_numbers = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |c: usize| -> Result<f64, Error> {
            let s = cells.get(c).map(|s| s.trim()).unwrap_or("");
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::at_line(
                        path,
                        i as u32 + 1,
                        format!("column `{}`: expected a number, got `{s}`", names[c]),
                    )
                })
        };
        let mut f = [Vector3::zeros(); 35];
        for (k, p) in f.iter_mut().enumerate() {
            *p = Vector3::new(
                num(cols[3 * k])?,
                num(cols[3 * k + 1])?,
                num(cols[3 * k + 2])?,
            ) * unit;
        }
        if let Some(c) = fz_col {
            fz.push(num(c)?);
        }
        frames.push(f);
        line_numbers.push(i as u32 + 1);
    }
    if frames.is_empty() {
        return Err(Error::in_file(path, "has a header but no marker frame"));
    }
    for [a, b] in &spec.swap {
        let (Some(ia), Some(ib)) = (
            MARKERS.iter().position(|m| m == a),
            MARKERS.iter().position(|m| m == b),
        ) else {
            return Err(Error::in_file(
                project,
                format!(
                    "{key}.swap: [{a}, {b}]: not two Plug-in-Gait markers ({})",
                    MARKERS.join(" ")
                ),
            ));
        };
        for f in &mut frames {
            f.swap(ia, ib);
        }
    }
    let out = MarkerFrames {
        path: path.to_path_buf(),
        frames,
        fz: fz_col.map(|_| fz),
        lines: line_numbers,
        swapped: spec.swap.clone(),
    };
    side_check(&out, key)?;
    Ok(out)
}

/// Every left marker must be on the left of its right twin, judged along the pelvis'
/// left axis (`LASI - RASI`), in most frames: labels exchanged between the sides
/// (a marker set or a labelling that names them the other way) would scale and locate
/// everything wrong. The error names the pairs and the project key that exchanges them.
pub fn side_check(m: &MarkerFrames, key: &str) -> Result<(), Error> {
    let mut wrong = Vec::new();
    for l in MARKERS
        .iter()
        .filter(|m| m.starts_with('L') && **m != "LASI")
    {
        let r = format!("R{}", &l[1..]);
        let (il, ir) = (idx(l), idx(&r));
        let bad = m
            .frames
            .iter()
            .filter(|f| {
                let lat = f[idx("LASI")] - f[idx("RASI")];
                (f[il] - f[ir]).dot(&lat) < 0.0
            })
            .count();
        if 2 * bad > m.frames.len() {
            wrong.push((l.to_string(), r, bad));
        }
    }
    if wrong.is_empty() {
        return Ok(());
    }
    let pairs: Vec<String> = wrong
        .iter()
        .map(|(l, r, _)| format!("[{l}, {r}]"))
        .collect();
    Err(Error::in_file(
        &m.path,
        format!(
            "markers on the wrong side of the body (left of the pelvis is towards LASI): {}; \
             labels exchanged between the sides? If so, say so in the project: \
             {key}.swap: [{}]",
            wrong
                .iter()
                .map(|(l, r, n)| format!("{l} is right of {r} in {n} of {} frames", m.frames.len()))
                .collect::<Vec<_>>()
                .join(", "),
            pairs.join(", ")
        ),
    ))
}

/// Vicon's chord function: the joint centre `c` at distance `r` from the joint marker
/// `j`, in the plane of `j`, the proximal centre `t0` and the wand marker `s`, with the
/// chord `j -> c` perpendicular to `c -> t0`, on the side away from the wand.
pub fn chord(r: f64, j: &Vector3<f64>, t0: &Vector3<f64>, s: &Vector3<f64>) -> Vector3<f64> {
    let x = t0 - j;
    let t = s - j;
    let e = x.cross(&x.cross(&t)).normalize();
    let x2 = x.norm_squared();
    let m = 1.0 - r * r / x2;
    if m > 0.0 {
        j + x * (r * r / x2) + e * (r * m.sqrt())
    } else {
        j + e * r
    }
}

/// The joint centres of one frame (index 0 left, 1 right).
#[derive(Clone, Debug)]
pub struct Centres {
    /// Centre of the four pelvis markers.
    pub pelvis: Vector3<f64>,
    /// Between C7 and CLAV.
    pub thorax: Vector3<f64>,
    /// Hips.
    pub hip: [Vector3<f64>; 2],
    /// Knees.
    pub knee: [Vector3<f64>; 2],
    /// Ankles.
    pub ankle: [Vector3<f64>; 2],
    /// Shoulders.
    pub shoulder: [Vector3<f64>; 2],
    /// Elbows.
    pub elbow: [Vector3<f64>; 2],
    /// Wrists.
    pub wrist: [Vector3<f64>; 2],
    /// Pelvis axes in the lab: forward, up, right (the model's x, y, z).
    pub axes: Matrix3<f64>,
}

/// Full joint widths [m].
#[derive(Clone, Copy, Debug)]
pub struct Widths {
    /// Knee.
    pub knee: f64,
    /// Ankle.
    pub ankle: f64,
    /// Elbow.
    pub elbow: f64,
    /// Wrist.
    pub wrist: f64,
}

/// The joint centres of frame `f`:
/// - pelvis: the mean of LASI, RASI, LPSI, RPSI; thorax: the mean of C7 and CLAV;
/// - hips: Davis' regression as FIGAROH applies it, but in the pelvis axes (FIGAROH's
///   offsets are in the lab's, right only for its lab): `ASIS + d (-0.22 forward -
///   0.30 up + 0.14 medial)`, `d` the ASIS distance;
/// - knees `chord(knee/2, KNE, hip, THI)`, ankles `chord(ankle/2, ANK, knee, TIB)` (each
///   side its own proximal centre; FIGAROH's script uses the left ones for the right);
/// - shoulders: `SHO - 0.17 s up` (`s` the SHO distance, up along pelvis -> thorax);
/// - wrists: the middle of WRA and WRB; elbows: `elbow/2` from ELB towards the line
///   shoulder -> wrist (the epicondyle axis is perpendicular to a straight arm; the
///   chord function needs a bent one), ELB's projection on it when nearer than 1 mm.
pub fn joint_centres(f: &[Vector3<f64>; 35], w: &Widths) -> Centres {
    let p = |m: &str| f[idx(m)];
    let mid_asis = (p("LASI") + p("RASI")) / 2.0;
    let mid_psis = (p("LPSI") + p("RPSI")) / 2.0;
    let pelvis = (mid_asis + mid_psis) / 2.0;
    let thorax = (p("C7") + p("CLAV")) / 2.0;
    let left = (p("LASI") - p("RASI")).normalize();
    let fwd = {
        let v = mid_asis - mid_psis;
        (v - left * v.dot(&left)).normalize()
    };
    let up = fwd.cross(&left);
    let right = -left;
    let d = (p("RASI") - p("LASI")).norm();
    let hip = [
        p("LASI") + (fwd * -0.22 + up * -0.30 + right * 0.14) * d,
        p("RASI") + (fwd * -0.22 + up * -0.30 + left * 0.14) * d,
    ];
    let side = |s: usize, m: &str| p(&format!("{}{m}", if s == 0 { 'L' } else { 'R' }));
    let knee = [0, 1].map(|s| chord(w.knee / 2.0, &side(s, "KNE"), &hip[s], &side(s, "THI")));
    let ankle = [0, 1].map(|s| chord(w.ankle / 2.0, &side(s, "ANK"), &knee[s], &side(s, "TIB")));
    let trunk_up = (thorax - pelvis).normalize();
    let sw = (p("RSHO") - p("LSHO")).norm();
    let shoulder = [0, 1].map(|s| side(s, "SHO") - trunk_up * (0.17 * sw));
    let wrist = [0, 1].map(|s| (side(s, "WRA") + side(s, "WRB")) / 2.0);
    let elbow = [0, 1].map(|s| {
        let e = side(s, "ELB");
        let a = (wrist[s] - shoulder[s]).normalize();
        let proj = shoulder[s] + a * (e - shoulder[s]).dot(&a);
        let n = proj - e;
        if n.norm() < 1e-3 {
            proj
        } else {
            e + n.normalize() * (w.elbow / 2.0)
        }
    });
    Centres {
        pelvis,
        thorax,
        hip,
        knee,
        ankle,
        shoulder,
        elbow,
        wrist,
        axes: Matrix3::from_columns(&[fwd, up, right]),
    }
}

/// The joint centres of every frame of `m`; a frame whose centres are not all finite
/// (coincident or aligned markers, coordinates that overflow) is an error naming its
/// line.
pub fn centres_of(m: &MarkerFrames, w: &Widths) -> Result<Vec<Centres>, Error> {
    m.frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let c = joint_centres(f, w);
            let finite = centre_list(&c)
                .iter()
                .all(|x| x.iter().all(|v| v.is_finite()))
                && c.axes.iter().all(|v| v.is_finite());
            if finite {
                Ok(c)
            } else {
                Err(Error::at_line(
                    &m.path,
                    m.lines[k],
                    "the joint centres of this frame are undefined (markers that coincide or \
                     line up, or coordinates too large): leave the frame out",
                ))
            }
        })
        .collect()
}

/// How a segment's length is read off a model (the same rule for the table's and the
/// calibrated model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// The norm of this joint's origin (a limb: the next joint along the segment; a
    /// shoulder: the `*_shoulder_Y` offset).
    Origin(&'static str),
    /// The lateral (z) spacing of the two `*_hip_Z` origins.
    HipSpacing,
    /// The thoracic and cervical origins' norms, summed (pelvis -> thorax centre).
    Trunk,
}

impl Measure {
    /// The length in `model` [m].
    pub fn length(self, model: &Model) -> Result<f64, Error> {
        let tr = |n: &str| -> Result<Vector3<f64>, Error> {
            Ok(Vector3::from(
                model.joints[joint(model, n)?].placement.trans.0,
            ))
        };
        Ok(match self {
            Measure::Origin(j) => tr(j)?.norm(),
            Measure::HipSpacing => (tr("left_hip_Z")?[2] - tr("right_hip_Z")?[2]).abs(),
            Measure::Trunk => tr("middle_thoracic_Z")?.norm() + tr("middle_cervical_Z")?.norm(),
        })
    }
}

/// A scaled segment: what it measures, the joints whose origins it moves.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Its name (`left_thigh`, ...).
    pub name: String,
    /// How its length is read off a model.
    pub measure: Measure,
    /// The model's length [m] (at the T-pose, between the joints the centres match).
    pub nominal: f64,
    /// The median over the fit frames of the joint-centre distance [m].
    pub measured: f64,
    /// The length after the bundle adjustment ([`adjust_origins`]) [m] (`measured`
    /// until it has run).
    pub calibrated: f64,
    /// Per frame, the distance (for its spread).
    pub per_frame: Vec<f64>,
    /// Joints whose origin translation is multiplied by `measured / nominal` (all of it,
    /// or only the component `Some(k)`).
    pub joints: Vec<(String, Option<usize>)>,
    /// Bodies (their joints) whose centre of mass and inertia follow the length.
    pub bodies: Vec<String>,
}

impl Segment {
    /// The segment `name` of `model` measured by `measure`, its centre distance `per_frame`
    /// on the fit frames; an error unless both lengths are positive and finite.
    fn new(
        model: &Model,
        name: String,
        measure: Measure,
        per_frame: Vec<f64>,
        joints: Vec<(String, Option<usize>)>,
        bodies: Vec<String>,
    ) -> Result<Segment, Error> {
        let nominal = measure.length(model)?;
        let measured = median(&per_frame);
        if !(nominal > 0.0 && measured.is_finite() && measured > 0.0) {
            return Err(Error::msg(format!(
                "segment {name}: the model's length is {nominal} m and the markers' {measured} m: cannot scale"
            )));
        }
        Ok(Segment {
            name,
            measure,
            nominal,
            measured,
            calibrated: measured,
            per_frame,
            joints,
            bodies,
        })
    }

    /// `measured / nominal`.
    pub fn ratio(&self) -> f64 {
        self.measured / self.nominal
    }

    /// `calibrated / nominal`.
    pub fn calibrated_ratio(&self) -> f64 {
        self.calibrated / self.nominal
    }
}

/// The weight [1/m^2] of the bundle adjustment's pull towards the scaled origins.
const ORIGIN_PULL: f64 = 1.0;

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Quantile `p` with linear interpolation (numpy's and pandas' default).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn joint(model: &Model, name: &str) -> Result<usize, Error> {
    model.joint_index(name).ok_or_else(|| {
        Error::msg(format!(
            "the human model has no joint `{name}` (a T-pose calibration needs FIGAROH's ISB \
             human model's joint names)"
        ))
    })
}

/// The segments the centres measure, with the model's lengths: thighs, shanks, upper
/// arms, forearms (the next joint's origin along the segment), shoulders (thorax
/// centre -> shoulder: the whole `*_shoulder_Y` offset), the hips' spacing (the
/// lateral component of the `*_hip_Z` origins) and the trunk (pelvis -> thorax centre:
/// the thoracic and cervical origins, the clavicles'). FIGAROH scales the limbs and
/// the shoulders' lateral offset; the trunk and hips are ours.
pub fn segment_lengths(model: &Model, fit: &[Centres]) -> Result<Vec<Segment>, Error> {
    let distances = |a: &dyn Fn(&Centres) -> Vector3<f64>, b: &dyn Fn(&Centres) -> Vector3<f64>| {
        fit.iter()
            .map(|c| (a(c) - b(c)).norm())
            .collect::<Vec<f64>>()
    };
    let mut out = Vec::new();
    for (s, side) in [(0, "left"), (1, "right")] {
        let j = |n: &str| format!("{side}_{n}");
        // name, the joint at its far end, the body it carries, its two centres.
        type Ends = fn(&Centres, usize) -> Vector3<f64>;
        let limbs: [(&str, &'static [&'static str; 2], &str, Ends, Ends); 5] = [
            (
                "thigh",
                &["left_knee", "right_knee"],
                "hip_Y",
                |c, s| c.knee[s],
                |c, s| c.hip[s],
            ),
            (
                "shank",
                &["left_ankle_Z", "right_ankle_Z"],
                "knee",
                |c, s| c.ankle[s],
                |c, s| c.knee[s],
            ),
            (
                "upper_arm",
                &["left_elbow_Z", "right_elbow_Z"],
                "shoulder_Z",
                |c, s| c.elbow[s],
                |c, s| c.shoulder[s],
            ),
            (
                "forearm",
                &["left_wrist_Z", "right_wrist_Z"],
                "elbow_Y",
                |c, s| c.wrist[s],
                |c, s| c.elbow[s],
            ),
            (
                "shoulder",
                &["left_shoulder_Y", "right_shoulder_Y"],
                "",
                |c, s| c.shoulder[s],
                |c, _| c.thorax,
            ),
        ];
        for (name, far, body, a, b) in limbs {
            out.push(Segment::new(
                model,
                format!("{side}_{name}"),
                Measure::Origin(far[s]),
                distances(&|c| a(c, s), &|c| b(c, s)),
                vec![(far[s].to_string(), None)],
                // A shoulder's offset carries no body of its own.
                if body.is_empty() {
                    vec![]
                } else {
                    vec![j(body)]
                },
            )?);
        }
    }
    out.push(Segment::new(
        model,
        "hip_width".into(),
        Measure::HipSpacing,
        distances(&|c| c.hip[0], &|c| c.hip[1]),
        vec![
            ("left_hip_Z".into(), Some(2)),
            ("right_hip_Z".into(), Some(2)),
        ],
        // The pelvis' mass properties keep their shape: its width is not its length.
        vec![],
    )?);
    out.push(Segment::new(
        model,
        "trunk".into(),
        Measure::Trunk,
        distances(&|c| c.thorax, &|c| c.pelvis),
        [
            "middle_thoracic_Z",
            "middle_cervical_Z",
            "left_clavicle_joint_X",
            "right_clavicle_joint_X",
        ]
        .iter()
        .map(|n| (n.to_string(), None))
        .collect(),
        vec!["middle_lumbar_X".into(), "middle_thoracic_Y".into()],
    )?);
    Ok(out)
}

/// `model` with the origins of `segments`' joints scaled (the mass properties are
/// left as they are: see [`scaled_bodies`]).
pub fn scaled_model(model: &Model, segments: &[Segment]) -> Result<Model, Error> {
    let mut m = model.clone();
    for s in segments {
        let k = s.ratio();
        for (name, comp) in &s.joints {
            let j = joint(model, name)?;
            let t = &mut m.joints[j].placement.trans.0;
            match comp {
                Some(c) => t[*c] *= k,
                None => t.iter_mut().for_each(|x| *x *= k),
            }
        }
    }
    Ok(m)
}

/// The bodies rescaled to the subject (Dumas' rule): every mass times
/// `subject_mass / model_mass`; the centre of mass of a segment whose length was
/// measured times its calibrated length ratio, its inertia about the centre of mass times the mass
/// ratio and the square of the length ratio. `(joint, body)` for every body with mass.
pub fn scaled_bodies(
    model: &Model,
    segments: &[Segment],
    subject_mass: f64,
) -> Result<Vec<(usize, figaroh_codegen::model::Inertia)>, Error> {
    let km = subject_mass / model.total_mass();
    let mut kl = vec![1.0; model.joints.len()];
    for s in segments {
        for b in &s.bodies {
            kl[joint(model, b)?] = s.calibrated_ratio();
        }
    }
    Ok(model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, jt)| jt.body.mass > 0.0)
        .map(|(j, jt)| {
            let b = &jt.body;
            let mut n = *b;
            n.mass = b.mass * km;
            n.com = b.com.map(|c| c * kl[j]);
            n.inertia_com = b.inertia_com.map(|r| r.map(|x| x * km * kl[j] * kl[j]));
            (j, n)
        })
        .collect())
}

/// The joint origins the bundle adjustment ([`adjust_origins`]) identifies: one
/// 3-vector per group, the joints of a group sharing it (the clavicles sit on the
/// cervical joint's origin).
pub const ADJUSTED: [&[&str]; 14] = [
    &["left_hip_Z"],
    &["right_hip_Z"],
    &["left_knee"],
    &["right_knee"],
    &["left_ankle_Z"],
    &["right_ankle_Z"],
    &["left_shoulder_Y"],
    &["right_shoulder_Y"],
    &["left_elbow_Z"],
    &["right_elbow_Z"],
    &["left_wrist_Z"],
    &["right_wrist_Z"],
    &["middle_thoracic_Z"],
    &[
        "middle_cervical_Z",
        "left_clavicle_joint_X",
        "right_clavicle_joint_X",
    ],
];

/// What the bundle adjustment did.
#[derive(Clone, Debug)]
pub struct Adjustment {
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// It stopped on a tolerance (else at the cap).
    pub converged: bool,
    /// The objective at the start and at each accepted step (sum over the fit frames of
    /// the squared centre distances and the T-pose pull, plus the pull to the scaled
    /// origins).
    pub cost: Vec<f64>,
    /// Per group of [`ADJUSTED`], the origin before (scaled) and after [m].
    pub origins: Vec<([f64; 3], [f64; 3])>,
}

/// Iterations of the bundle adjustment at most.
const ADJUST_MAX_ITERATIONS: usize = 200;

/// Identifies the joint origins of [`ADJUSTED`] and every fit frame's pose together
/// (a bundle adjustment): least squares of the fit frames' centre distances and
/// T-pose pulls, plus `rho |o - o_scaled|^2` (the directions the centres leave free),
/// by Levenberg-Marquardt on all the variables (the frames' poses from
/// [`inverse_kinematics`], the origins from `model`) with the analytic Jacobian (with
/// the poses fixed a centre moves by `R_parent(j) d` when joint `j`'s origin above it
/// moves by `d`).
pub fn adjust_origins(
    model: &Model,
    centres: &[Centres],
    lambda: f64,
    rho: f64,
) -> Result<(Model, Adjustment), Error> {
    let groups: Vec<Vec<usize>> = ADJUSTED
        .iter()
        .map(|g| g.iter().map(|n| joint(model, n)).collect::<Result<_, _>>())
        .collect::<Result<_, _>>()?;
    let start: Vec<[f64; 3]> = groups
        .iter()
        .map(|g| model.joints[g[0]].placement.trans.0)
        .collect();
    let ng = groups.len();
    let kin = Kin::new(model, lambda)?;
    let np = 6 + kin.nj();
    let nf = centres.len();
    let no = 3 * ng;
    let n = nf * np + no;
    let targets: Vec<Vec<Target>> = centres
        .iter()
        .map(|c| centre_targets(model, c))
        .collect::<Result<_, _>>()?;
    let supports: Vec<Vec<usize>> = targets[0].iter().map(|t| model.support(t.joint)).collect();
    let poses: Vec<Pose> = centres
        .iter()
        .map(|c| inverse_kinematics(model, c, lambda).map(|r| r.pose))
        .collect::<Result<_, _>>()?;
    let m = model.clone();
    let set_origins = |m: &mut Model, o: &[[f64; 3]]| {
        for (g, v) in groups.iter().zip(o) {
            for &j in g {
                m.joints[j].placement.trans.0 = *v;
            }
        }
    };
    let sr = rho.sqrt();
    // The objective, and (if asked) the gradient and Gauss-Newton matrix.
    let objective = |m: &Model, poses: &[Pose], origins: &[[f64; 3]], want: bool| -> Quadratic {
        let mut ws = Workspace::<f64>::new(m);
        let rows = 3 * 14 + kin.nj();
        let (mut jp, mut jo) = (DMatrix::zeros(rows, np), DMatrix::zeros(rows, no));
        let mut g = DVector::zeros(if want { n } else { 0 });
        let mut h = DMatrix::zeros(if want { n } else { 0 }, if want { n } else { 0 });
        let mut cost = 0.0;
        use std::ops::AddAssign;
        for f in 0..nf {
            let r = if want {
                kin.terms(
                    m,
                    &mut ws,
                    &targets[f],
                    &supports,
                    &poses[f],
                    Some(&mut jp),
                    &groups,
                    Some(&mut jo),
                )
            } else {
                kin.terms(
                    m,
                    &mut ws,
                    &targets[f],
                    &supports,
                    &poses[f],
                    None,
                    &[],
                    None,
                )
            };
            cost += r.norm_squared();
            if want {
                let (a, o) = (f * np, nf * np);
                g.rows_mut(a, np).add_assign(&(jp.transpose() * &r));
                g.rows_mut(o, no).add_assign(&(jo.transpose() * &r));
                h.view_mut((a, a), (np, np))
                    .copy_from(&(jp.transpose() * &jp));
                let c = jp.transpose() * &jo;
                h.view_mut((a, o), (np, no)).copy_from(&c);
                h.view_mut((o, a), (no, np)).copy_from(&c.transpose());
                let mut hoo = h.view_mut((o, o), (no, no));
                hoo += jo.transpose() * &jo;
            }
        }
        for gi in 0..ng {
            for c in 0..3 {
                let d = sr * (origins[gi][c] - start[gi][c]);
                cost += d * d;
                if want {
                    let k = nf * np + 3 * gi + c;
                    g[k] += sr * d;
                    h[(k, k)] += rho;
                }
            }
        }
        (cost, g, h)
    };
    /// The state of the bundle adjustment: the model (its origins set) and the poses.
    type State = (Model, Vec<Pose>, Vec<[f64; 3]>);
    let out = projected_lm(
        (m, poses, start.clone()),
        ADJUST_MAX_ITERATIONS,
        &mut |s: &State| objective(&s.0, &s.1, &s.2, true),
        &mut |s: &State| objective(&s.0, &s.1, &s.2, false).0,
        &|s: &State, dx: &DVector<f64>| {
            let poses: Vec<Pose> = (0..nf)
                .map(|f| kin.step(&s.1[f], &dx.as_slice()[f * np..(f + 1) * np]))
                .collect();
            let origins: Vec<[f64; 3]> = (0..ng)
                .map(|gi| std::array::from_fn(|c| s.2[gi][c] + dx[nf * np + 3 * gi + c]))
                .collect();
            let mut m = s.0.clone();
            set_origins(&mut m, &origins);
            (m, poses, origins)
        },
        &|s: &State, dx: &DVector<f64>, hold: &mut [bool]| {
            let mut more = false;
            for f in 0..nf {
                more |= kin.hold_outward(
                    &s.1[f],
                    &dx.as_slice()[f * np..(f + 1) * np],
                    &mut hold[f * np..(f + 1) * np],
                );
            }
            more
        },
    );
    let (m, _, origins) = out.state;
    Ok((
        m,
        Adjustment {
            iterations: out.iterations,
            converged: out.converged,
            cost: out.history,
            origins: start.into_iter().zip(origins).collect(),
        },
    ))
}

/// The model's joints the centres are matched to, in the order of [`centre_list`].
const CENTRE_JOINTS: [&str; 14] = [
    "middle_lumbar_Z",
    "middle_cervical_Z",
    "left_hip_Z",
    "right_hip_Z",
    "left_knee",
    "right_knee",
    "left_ankle_Z",
    "right_ankle_Z",
    "left_shoulder_Y",
    "right_shoulder_Y",
    "left_elbow_Z",
    "right_elbow_Z",
    "left_wrist_Z",
    "right_wrist_Z",
];

fn centre_list(c: &Centres) -> [Vector3<f64>; 14] {
    [
        c.pelvis,
        c.thorax,
        c.hip[0],
        c.hip[1],
        c.knee[0],
        c.knee[1],
        c.ankle[0],
        c.ankle[1],
        c.shoulder[0],
        c.shoulder[1],
        c.elbow[0],
        c.elbow[1],
        c.wrist[0],
        c.wrist[1],
    ]
}

/// A configuration of the human: the pelvis' placement in the lab and the joint angles
/// (`model.nq - 7`, in the model's order after the free flyer).
#[derive(Clone, Debug)]
pub struct Pose {
    /// The pelvis' axes in the lab.
    pub rot: Matrix3<f64>,
    /// The pelvis' origin in the lab [m].
    pub trans: Vector3<f64>,
    /// The joint angles [rad].
    pub joints: Vec<f64>,
}

/// World placements (rotation, origin) of every joint frame of `model` at `pose`.
fn placements(
    model: &Model,
    ws: &mut Workspace<f64>,
    pose: &Pose,
) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut q = vec![0.0; model.nq];
    q[6] = 1.0;
    q[7..].copy_from_slice(&pose.joints);
    forward_kinematics(model, ws, &q);
    ws.o_m_i
        .iter()
        .map(|m| {
            let r = Matrix3::from_fn(|i, j| m.rot.0[i][j]);
            let t = Vector3::new(m.trans.0[0], m.trans.0[1], m.trans.0[2]);
            (pose.rot * r, pose.rot * t + pose.trans)
        })
        .collect()
}

/// The T-pose: zero but both `*_shoulder_X` at -pi/2, within the joint limits.
pub fn t_pose(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq - 7];
    for jt in model
        .joints
        .iter()
        .filter(|j| !matches!(j.kind, JointKind::FreeFlyer))
    {
        let i = jt.idx_q - 7;
        if jt.name.ends_with("_shoulder_X") {
            q[i] = -std::f64::consts::FRAC_PI_2;
        }
        q[i] = q[i].clamp(jt.limits.lower[0], jt.limits.upper[0]);
    }
    q
}

/// What the inverse kinematics of one frame gave.
#[derive(Clone, Debug)]
pub struct IkResult {
    /// The pose found.
    pub pose: Pose,
    /// RMS distance of the targets to their model points [m].
    pub rmse: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// The step or the relative decrease fell below tolerance (else the cap was hit).
    pub converged: bool,
}

/// A point of the model to put on a measured one: `local` in joint `joint`'s frame.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// The joint whose frame the point is fixed in.
    pub joint: usize,
    /// The point in that frame [m].
    pub local: Vector3<f64>,
    /// Where it was measured [m].
    pub measured: Vector3<f64>,
}

/// Iteration cap of [`fit_pose`].
const IK_MAX_ITERATIONS: usize = 200;

/// What the pose fits share: the model's joint axes and limits, the T-pose and its
/// pull (the same for every model whose origins the bundle adjustment moves).
struct Kin {
    axes: Vec<[f64; 3]>,
    lim: Vec<(f64, f64)>,
    qt: Vec<f64>,
    /// `sqrt(lambda)`.
    sl: f64,
}

impl Kin {
    /// Every joint but the free flyer must be a bounded revolute.
    fn new(model: &Model, lambda: f64) -> Result<Self, Error> {
        if !matches!(
            model.joints.first().map(|j| &j.kind),
            Some(JointKind::FreeFlyer)
        ) {
            return Err(Error::msg(
                "the human model must be loaded with its free flyer",
            ));
        }
        let mut lim = Vec::new();
        let mut axes = vec![[0.0; 3]; model.joints.len()];
        for (k, jt) in model.joints.iter().enumerate().skip(1) {
            match jt.kind {
                JointKind::Revolute(a) => axes[k] = a.vector(),
                _ => {
                    return Err(Error::msg(format!(
                        "joint `{}`: the T-pose calibration takes bounded revolute joints under the free flyer",
                        jt.name
                    )))
                }
            }
            lim.push((jt.limits.lower[0], jt.limits.upper[0]));
        }
        Ok(Kin {
            axes,
            lim,
            qt: t_pose(model),
            sl: lambda.sqrt(),
        })
    }

    fn nj(&self) -> usize {
        self.qt.len()
    }

    /// The residuals of `targets` at `p` in `model` (their distances, then the T-pose
    /// pull) and, into `jac` (`rows x (6 + nj)`), their Jacobian in the pose; into
    /// `origins` (the columns of the joint origins of `groups`, 3 per group) their
    /// Jacobian in those.
    #[allow(clippy::too_many_arguments)]
    fn terms(
        &self,
        model: &Model,
        ws: &mut Workspace<f64>,
        targets: &[Target],
        supports: &[Vec<usize>],
        p: &Pose,
        mut jac: Option<&mut DMatrix<f64>>,
        groups: &[Vec<usize>],
        mut origins: Option<&mut DMatrix<f64>>,
    ) -> DVector<f64> {
        let nj = self.nj();
        let pl = placements(model, ws, p);
        let nt = targets.len();
        let mut r = DVector::zeros(3 * nt + nj);
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        if let Some(o) = origins.as_deref_mut() {
            o.fill(0.0);
        }
        for (i, t) in targets.iter().enumerate() {
            let (rj, oj) = &pl[t.joint];
            let x = rj * t.local + oj;
            r.fixed_rows_mut::<3>(3 * i).copy_from(&(x - t.measured));
            if let Some(j) = jac.as_deref_mut() {
                let y = p.rot.transpose() * (x - p.trans);
                j.fixed_view_mut::<3, 3>(3 * i, 0)
                    .copy_from(&(-p.rot * y.cross_matrix()));
                j.fixed_view_mut::<3, 3>(3 * i, 3)
                    .copy_from(&Matrix3::identity());
                for &k in supports[i].iter().skip(1) {
                    let (rk, ok) = &pl[k];
                    let a = rk * Vector3::from(self.axes[k]);
                    let col = 6 + model.joints[k].idx_q - 7;
                    j.fixed_view_mut::<3, 1>(3 * i, col)
                        .copy_from(&a.cross(&(x - ok)));
                }
            }
            if let Some(o) = origins.as_deref_mut() {
                // A joint origin moved by d (in its parent's frame) moves every point
                // below it by R_parent d.
                for (gi, g) in groups.iter().enumerate() {
                    for &j in g.iter().filter(|j| supports[i].contains(j)) {
                        let rp = pl[model.joints[j].parent.expect("not the root")].0;
                        let mut blk = o.fixed_view_mut::<3, 3>(3 * i, 3 * gi);
                        blk += rp;
                    }
                }
            }
        }
        for i in 0..nj {
            r[3 * nt + i] = self.sl * (p.joints[i] - self.qt[i]);
            if let Some(j) = jac.as_deref_mut() {
                j[(3 * nt + i, 6 + i)] = self.sl;
            }
        }
        r
    }

    /// `p` moved by `dx` (rotation on SO(3), angles held in their limits).
    fn step(&self, p: &Pose, dx: &[f64]) -> Pose {
        let e = exp3([dx[0], dx[1], dx[2]]);
        Pose {
            rot: p.rot * Matrix3::from_fn(|i, j| e[i][j]),
            trans: p.trans + Vector3::new(dx[3], dx[4], dx[5]),
            joints: (0..self.nj())
                .map(|i| (p.joints[i] + dx[6 + i]).clamp(self.lim[i].0, self.lim[i].1))
                .collect(),
        }
    }

    /// Marks in `held` (of the pose's `6 + nj` variables) the angles at a limit that
    /// the step `dx` moves beyond; whether it marked any.
    fn hold_outward(&self, p: &Pose, dx: &[f64], held: &mut [bool]) -> bool {
        let mut more = false;
        for i in 0..self.nj() {
            let (q, (lo, hi)) = (p.joints[i], self.lim[i]);
            if !held[6 + i] && ((q <= lo && dx[6 + i] < 0.0) || (q >= hi && dx[6 + i] > 0.0)) {
                held[6 + i] = true;
                more = true;
            }
        }
        more
    }
}

/// `a + mu diag(a)`, held variables' rows and columns replaced by the identity's.
fn damped(a: &DMatrix<f64>, mu: f64, held: &[bool]) -> DMatrix<f64> {
    let mut d = a.clone();
    for i in 0..a.nrows() {
        d[(i, i)] += mu * (a[(i, i)] + 1e-12);
    }
    for i in (0..a.nrows()).filter(|&i| held[i]) {
        d.row_mut(i).fill(0.0);
        d.column_mut(i).fill(0.0);
        d[(i, i)] = 1.0;
    }
    d
}

/// An objective, its gradient and its Gauss-Newton matrix.
type Quadratic = (f64, DVector<f64>, DMatrix<f64>);

/// Marks in its third argument the variables a step moves beyond their bounds.
type Outward<'a, S> = &'a dyn Fn(&S, &DVector<f64>, &mut [bool]) -> bool;

/// What [`projected_lm`] ends with.
struct LmOutcome<S> {
    state: S,
    iterations: usize,
    converged: bool,
    /// The objective at the start and after each accepted step.
    history: Vec<f64>,
}

/// Levenberg-Marquardt (Marquardt's scaling) over a state `S` with bounds on some
/// variables: `full(s)` gives the objective, its gradient and Gauss-Newton matrix,
/// `cost(s)` the objective alone, `step(s, dx)` the state moved (and clamped);
/// `outward(s, dx, held)` marks (returning whether it marked any) the variables at a
/// bound that `dx` would move beyond: held variables keep their value this step (those
/// the steepest descent `-g` pushes out first, then those the step would). Stops when no
/// damping decreases the objective, when a step moves no variable by 1e-10 or
/// decreases the objective by at most 1e-8 of itself, or at `max_iterations`.
fn projected_lm<S>(
    start: S,
    max_iterations: usize,
    full: &mut dyn FnMut(&S) -> Quadratic,
    cost: &mut dyn FnMut(&S) -> f64,
    step: &dyn Fn(&S, &DVector<f64>) -> S,
    outward: Outward<S>,
) -> LmOutcome<S> {
    let mut state = start;
    let (mut c, mut g, mut h) = full(&state);
    let n = g.len();
    let mut history = vec![c];
    let mut mu = 1e-4;
    let (mut it, mut converged) = (0, false);
    while it < max_iterations && !converged {
        it += 1;
        let mut hold = vec![false; n];
        outward(&state, &-&g, &mut hold);
        let masked = |g: &DVector<f64>, hold: &[bool]| {
            DVector::from_fn(n, |i, _| if hold[i] { 0.0 } else { g[i] })
        };
        if masked(&g, &hold).amax() <= 1e-14 * (1.0 + c) {
            converged = true;
            break;
        }
        let mut accepted = false;
        for _ in 0..30 {
            let mut dx = None;
            for _ in 0..n {
                let Some(ch) = damped(&h, mu, &hold).cholesky() else {
                    break;
                };
                let d = -ch.solve(&masked(&g, &hold));
                if !outward(&state, &d, &mut hold) {
                    dx = Some(d);
                    break;
                }
            }
            let Some(dx) = dx else {
                mu *= 10.0;
                continue;
            };
            let cand = step(&state, &dx);
            let cc = cost(&cand);
            if cc <= c {
                converged = dx.amax() < 1e-10 || c - cc <= 1e-8 * c;
                state = cand;
                (c, g, h) = full(&state);
                history.push(c);
                mu = (mu / 3.0).max(1e-15);
                accepted = true;
                break;
            }
            mu *= 4.0;
        }
        if !accepted {
            // No decrease at any damping: a minimum to the precision of the arithmetic.
            converged = true;
        }
    }
    LmOutcome {
        state,
        iterations: it,
        converged,
        history,
    }
}

/// Fits the pose to `targets`: least squares of their distances plus `lambda |q -
/// q_T|^2` on the joint angles (FIGAROH's pull towards the T-pose; not on the pelvis),
/// Levenberg-Marquardt with the analytic Jacobian (a point's derivative in joint `k`'s
/// angle is `a_k x (x - o_k)`; the pelvis' rotation is updated on SO(3)), the angles
/// held in their limits. Every joint but the free flyer must be a bounded revolute.
pub fn fit_pose(
    model: &Model,
    targets: &[Target],
    start: &Pose,
    lambda: f64,
) -> Result<IkResult, Error> {
    let kin = Kin::new(model, lambda)?;
    let supports: Vec<Vec<usize>> = targets.iter().map(|t| model.support(t.joint)).collect();
    let (mut ws, mut ws2) = (Workspace::<f64>::new(model), Workspace::<f64>::new(model));
    let n = 6 + kin.nj();
    let rows = 3 * targets.len() + kin.nj();
    let mut jac = DMatrix::zeros(rows, n);
    let out = projected_lm(
        kin.step(start, &vec![0.0; n]),
        IK_MAX_ITERATIONS,
        &mut |p| {
            let r = kin.terms(
                model,
                &mut ws,
                targets,
                &supports,
                p,
                Some(&mut jac),
                &[],
                None,
            );
            (
                r.norm_squared(),
                jac.transpose() * &r,
                jac.transpose() * &jac,
            )
        },
        &mut |p| {
            kin.terms(model, &mut ws2, targets, &supports, p, None, &[], None)
                .norm_squared()
        },
        &|p, dx| kin.step(p, dx.as_slice()),
        &|p, dx, hold| kin.hold_outward(p, dx.as_slice(), hold),
    );
    let r = kin.terms(
        model,
        &mut ws,
        targets,
        &supports,
        &out.state,
        None,
        &[],
        None,
    );
    let rmse = (r.rows(0, 3 * targets.len()).norm_squared() / targets.len() as f64).sqrt();
    Ok(IkResult {
        pose: out.state,
        rmse,
        iterations: out.iterations,
        converged: out.converged,
    })
}

/// The centres of `c` as targets (the origins of [`CENTRE_JOINTS`]).
fn centre_targets(model: &Model, c: &Centres) -> Result<Vec<Target>, Error> {
    CENTRE_JOINTS
        .iter()
        .zip(centre_list(c))
        .map(|(n, x)| {
            Ok(Target {
                joint: joint(model, n)?,
                local: Vector3::zeros(),
                measured: x,
            })
        })
        .collect()
}

/// Fits the pose of `model` to the joint centres `c` ([`fit_pose`]), from the T-pose
/// at the pelvis axes of the markers.
pub fn inverse_kinematics(model: &Model, c: &Centres, lambda: f64) -> Result<IkResult, Error> {
    let start = Pose {
        rot: c.axes,
        trans: c.pelvis,
        joints: t_pose(model),
    };
    fit_pose(model, &centre_targets(model, c)?, &start, lambda)
}

fn link_joint(model: &Model, link: &str) -> Result<usize, Error> {
    model
        .joints
        .iter()
        .position(|j| j.link == link)
        .ok_or_else(|| Error::msg(format!("the human model has no moving link `{link}`")))
}

/// Every marker in its link's frame: per fit frame `R^T (p - t)` at the frame's pose;
/// the frames where a coordinate is outside `[Q1 - 1.5 IQR, Q3 + 1.5 IQR]` of that
/// coordinate are left out; the mean of the rest. Returns `(local, frames kept)`.
pub fn locate_markers(
    model: &Model,
    frames: &[[Vector3<f64>; 35]],
    poses: &[Pose],
) -> Result<Vec<(Vector3<f64>, usize)>, Error> {
    let mut ws = Workspace::<f64>::new(model);
    let pls: Vec<_> = poses
        .iter()
        .map(|p| placements(model, &mut ws, p))
        .collect();
    MARKERS
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let j = link_joint(model, marker_link(m).0)?;
            let local: Vec<Vector3<f64>> = frames
                .iter()
                .zip(&pls)
                .map(|(f, pl)| pl[j].0.transpose() * (f[k] - pl[j].1))
                .collect();
            let bounds: Vec<(f64, f64)> = (0..3)
                .map(|c| {
                    let mut v: Vec<f64> = local.iter().map(|x| x[c]).collect();
                    v.sort_by(f64::total_cmp);
                    let (q1, q3) = (quantile(&v, 0.25), quantile(&v, 0.75));
                    let iqr = q3 - q1;
                    (q1 - 1.5 * iqr, q3 + 1.5 * iqr)
                })
                .collect();
            let kept: Vec<&Vector3<f64>> = local
                .iter()
                .filter(|x| (0..3).all(|c| x[c] >= bounds[c].0 && x[c] <= bounds[c].1))
                .collect();
            let mean = kept.iter().fold(Vector3::zeros(), |a, x| a + *x) / kept.len() as f64;
            Ok((mean, kept.len()))
        })
        .collect()
}

/// Residuals of a model with located markers on some frames.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Frames.
    pub frames: usize,
    /// RMS joint-centre distance after the inverse kinematics [m].
    pub centre_rmse: f64,
    /// RMS marker distance (measured - model) per group of [`GROUPS`] [m].
    pub group_rmse: Vec<f64>,
    /// Over all markers [m].
    pub marker_rmse: f64,
    /// Per marker [m].
    pub per_marker: Vec<f64>,
    /// Frames whose inverse kinematics hit the iteration cap.
    pub not_converged: usize,
    /// Largest number of iterations.
    pub max_iterations: usize,
    /// The poses found.
    pub poses: Vec<Pose>,
}

/// Tracks every frame with the located markers, as a user of the calibrated model
/// would: from `first`, its pose fitted to its joint centres `centres`
/// ([`inverse_kinematics`]), the pose fitted to the centres and the markers together;
/// the residuals are the markers' distances to their located points at that pose.
pub fn evaluate(
    model: &Model,
    frames: &[[Vector3<f64>; 35]],
    centres: &[Centres],
    first: &[IkResult],
    lambda: f64,
    local: &[(Vector3<f64>, usize)],
) -> Result<Evaluation, Error> {
    let mut ws = Workspace::<f64>::new(model);
    let links: Vec<usize> = MARKERS
        .iter()
        .map(|m| link_joint(model, marker_link(m).0))
        .collect::<Result<_, _>>()?;
    let mut per = vec![0.0; 35];
    let mut centre = 0.0;
    let (mut not_converged, mut max_it) = (0, 0);
    let mut poses = Vec::new();
    for ((f, c), first) in frames.iter().zip(centres).zip(first) {
        let mut targets = centre_targets(model, c)?;
        let nc = targets.len();
        targets.extend((0..35).map(|k| Target {
            joint: links[k],
            local: local[k].0,
            measured: f[k],
        }));
        let ik = fit_pose(model, &targets, &first.pose, lambda)?;
        not_converged += usize::from(!first.converged || !ik.converged);
        max_it = max_it.max(first.iterations).max(ik.iterations);
        let pl = placements(model, &mut ws, &ik.pose);
        for t in &targets[..nc] {
            centre += (pl[t.joint].1 - t.measured).norm_squared() / nc as f64;
        }
        for k in 0..35 {
            let (r, t) = &pl[links[k]];
            per[k] += (f[k] - (r * local[k].0 + t)).norm_squared();
        }
        poses.push(ik.pose);
    }
    let n = frames.len() as f64;
    let group_rmse = GROUPS
        .iter()
        .map(|g| {
            let ks: Vec<usize> = (0..35)
                .filter(|&k| marker_link(MARKERS[k]).1 == *g)
                .collect();
            (ks.iter().map(|&k| per[k]).sum::<f64>() / (ks.len() as f64 * n)).sqrt()
        })
        .collect();
    Ok(Evaluation {
        frames: frames.len(),
        centre_rmse: (centre / n).sqrt(),
        group_rmse,
        marker_rmse: (per.iter().sum::<f64>() / (35.0 * n)).sqrt(),
        per_marker: per.iter().map(|s| (s / n).sqrt()).collect(),
        not_converged,
        max_iterations: max_it,
        poses,
    })
}

/// The `tpose:` section, checked.
#[derive(Clone, Debug)]
pub struct TposeConfig {
    /// The project file.
    pub path: PathBuf,
    /// The human URDF.
    pub urdf: PathBuf,
    /// The fit frames' file.
    pub fit: MarkerFileSpec,
    /// The held-out frames' file.
    pub heldout: Option<MarkerFileSpec>,
    /// Metres per file unit.
    pub unit: f64,
    /// Full joint widths.
    pub widths: Widths,
    /// The subject's mass [kg], or `None`: the plate's.
    pub mass: Option<f64>,
    /// The inverse kinematics' pull towards the T-pose.
    pub regularisation: f64,
}

impl TposeConfig {
    /// Checks `s` (of the project at `path`, with the URDF `urdf`).
    pub fn new(path: &Path, urdf: PathBuf, s: &TposeSection) -> Result<Self, Error> {
        let bad = |key: &str, msg: String| Error::in_file(path, format!("tpose.{key}: {msg}"));
        let unit = match s.unit.as_deref() {
            None | Some("mm") => 1e-3,
            Some("m") => 1.0,
            Some(u) => return Err(bad("unit", format!("`{u}`: expected mm or m"))),
        };
        let w = &s.widths;
        for (k, v) in [
            ("knee", w.knee),
            ("ankle", w.ankle),
            ("elbow", w.elbow),
            ("wrist", w.wrist),
        ] {
            if !(v > 0.0 && v < 0.5) {
                return Err(bad(
                    &format!("widths.{k}"),
                    format!("{v}: expected a full joint width in metres (0 < w < 0.5)"),
                ));
            }
        }
        let mass = match &s.mass {
            None => None,
            Some(MassSpec::Word(w)) if w == "plate" => None,
            Some(MassSpec::Kg(m)) if *m > 0.0 && m.is_finite() => Some(*m),
            Some(other) => {
                return Err(bad(
                    "mass",
                    format!("{other:?}: expected `plate` or the subject's mass in kg (> 0)"),
                ))
            }
        };
        let regularisation = s.regularisation.unwrap_or(1e-2);
        if !(regularisation >= 0.0 && regularisation.is_finite()) {
            return Err(bad(
                "regularisation",
                format!("{regularisation}: expected >= 0"),
            ));
        }
        Ok(TposeConfig {
            path: path.to_path_buf(),
            urdf,
            fit: s.fit.clone(),
            heldout: s.heldout.clone(),
            unit,
            widths: Widths {
                knee: w.knee,
                ankle: w.ankle,
                elbow: w.elbow,
                wrist: w.wrist,
            },
            mass,
            regularisation,
        })
    }

    /// The `tpose:` section of `project` (its URDF `robot.urdf`, or `urdf`); an error
    /// naming the file when it has none, when it has a `calibration:` section too, or
    /// when no URDF is named.
    pub fn from_project(
        project: &figaroh_codegen::project::Project,
        urdf: Option<&Path>,
    ) -> Result<Self, Error> {
        let path = &project.path;
        let section = project
            .file
            .tpose
            .as_ref()
            .ok_or_else(|| Error::in_file(path, "has no tpose: section"))?;
        if project.file.calibration.is_some() {
            return Err(Error::in_file(
                path,
                "has both calibration: and tpose:; give one calibration per project",
            ));
        }
        let urdf = match (urdf, &project.file.robot) {
            (Some(u), _) => u.to_path_buf(),
            (None, Some(r)) => project.resolve(&r.urdf),
            (None, None) => {
                return Err(Error::in_file(
                    path,
                    "robot.urdf: missing (the human model; or give --urdf)",
                ))
            }
        };
        TposeConfig::new(path, urdf, section)
    }

    fn resolve(&self, file: &str) -> PathBuf {
        let p = Path::new(file);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }
}

/// What the T-pose calibration gives.
#[derive(Clone, Debug)]
pub struct TposeResult {
    /// The project.
    pub config: TposeConfig,
    /// The URDF's model.
    pub nominal: Model,
    /// Its segment lengths scaled to the joint centres ([`scaled_model`]: FIGAROH's way).
    pub lengths_only: Model,
    /// The calibrated model: the scaled one's joint origins identified by the bundle
    /// adjustment ([`adjust_origins`]); what the URDF written holds.
    pub scaled: Model,
    /// The bundle adjustment.
    pub adjustment: Adjustment,
    /// The segments measured.
    pub segments: Vec<Segment>,
    /// The subject's mass [kg] and where it came from.
    pub subject_mass: (f64, String),
    /// The rescaled bodies `(joint, inertia)`.
    pub bodies: Vec<(usize, figaroh_codegen::model::Inertia)>,
    /// Markers in their links (scaled model), with the frames kept.
    pub markers: Vec<(Vector3<f64>, usize)>,
    /// The fit frames' evaluation, scaled model.
    pub fit: Evaluation,
    /// The held-out frames', scaled model.
    pub heldout: Option<Evaluation>,
    /// The fit frames' for the nominal model (its markers located on the fit frames too).
    pub nominal_fit: Evaluation,
    /// The held-out frames', nominal model.
    pub nominal_heldout: Option<Evaluation>,
    /// The fit frames' for the lengths-only model.
    pub lengths_only_fit: Evaluation,
    /// The held-out frames', lengths-only model.
    pub lengths_only_heldout: Option<Evaluation>,
    /// The fit file read.
    pub fit_file: MarkerFrames,
    /// The held-out file read.
    pub heldout_file: Option<MarkerFrames>,
}

/// Runs the T-pose calibration of `cfg`.
pub fn calibrate_tpose(cfg: &TposeConfig) -> Result<TposeResult, Error> {
    let nominal = Model::from_urdf_file(
        &cfg.urdf,
        &figaroh_codegen::model::LoadOptions {
            free_flyer: true,
            ..Default::default()
        },
    )?;
    let fit_file = read_markers(
        &cfg.resolve(&cfg.fit.file),
        &cfg.fit,
        cfg.unit,
        "tpose.fit",
        &cfg.path,
    )?;
    let heldout_file = cfg
        .heldout
        .as_ref()
        .map(|h| {
            read_markers(
                &cfg.resolve(&h.file),
                h,
                cfg.unit,
                "tpose.heldout",
                &cfg.path,
            )
        })
        .transpose()?;
    let subject_mass = match (cfg.mass, &fit_file.fz) {
        (Some(m), _) => (m, "tpose.mass".to_string()),
        (None, Some(fz)) => {
            let m = fz.iter().map(|f| f.abs()).sum::<f64>()
                / fz.len() as f64
                / figaroh_codegen::algo::GRAVITY[2].abs();
            (
                m,
                format!("mean |Fz0| / g over the {} fit frames", fz.len()),
            )
        }
        (None, None) => {
            return Err(Error::in_file(
                &fit_file.path,
                "has no Fz0 column for `tpose.mass: plate` (the default): give the subject's \
                 mass in kg as tpose.mass",
            ))
        }
    };
    let centres = centres_of(&fit_file, &cfg.widths)?;
    let held_centres = heldout_file
        .as_ref()
        .map(|h| centres_of(h, &cfg.widths))
        .transpose()?;
    let mut segments = segment_lengths(&nominal, &centres)?;
    let lengths_only = scaled_model(&nominal, &segments)?;
    let lambda = cfg.regularisation;
    let (scaled, adjustment) = adjust_origins(&lengths_only, &centres, lambda, ORIGIN_PULL)?;
    for s in &mut segments {
        s.calibrated = s.measure.length(&scaled)?;
    }
    let bodies = scaled_bodies(&nominal, &segments, subject_mass.0)?;
    type Run = (Vec<(Vector3<f64>, usize)>, Evaluation, Option<Evaluation>);
    let centre_fits = |model: &Model, cs: &[Centres]| -> Result<Vec<IkResult>, Error> {
        cs.iter()
            .map(|c| inverse_kinematics(model, c, lambda))
            .collect()
    };
    let run = |model: &Model| -> Result<Run, Error> {
        let first = centre_fits(model, &centres)?;
        let poses: Vec<Pose> = first.iter().map(|r| r.pose.clone()).collect();
        let local = locate_markers(model, &fit_file.frames, &poses)?;
        let fit = evaluate(model, &fit_file.frames, &centres, &first, lambda, &local)?;
        let held = match (&heldout_file, &held_centres) {
            (Some(h), Some(hc)) => {
                let first = centre_fits(model, hc)?;
                Some(evaluate(model, &h.frames, hc, &first, lambda, &local)?)
            }
            _ => None,
        };
        Ok((local, fit, held))
    };
    let (markers, fit, heldout) = run(&scaled)?;
    let (_, nominal_fit, nominal_heldout) = run(&nominal)?;
    let (_, lengths_only_fit, lengths_only_heldout) = run(&lengths_only)?;
    Ok(TposeResult {
        config: cfg.clone(),
        nominal,
        lengths_only,
        scaled,
        adjustment,
        segments,
        subject_mass,
        bodies,
        markers,
        fit,
        heldout,
        nominal_fit,
        nominal_heldout,
        lengths_only_fit,
        lengths_only_heldout,
        fit_file,
        heldout_file,
    })
}

fn num(x: f64) -> String {
    // Shortest text that reads back to the same f64.
    format!("{x:?}")
}

impl TposeResult {
    /// The scaled URDF: the nominal text with the scaled joints' origins, every body's
    /// inertial rescaled ([`scaled_bodies`]) and one fixed link per marker
    /// (`<MARKER>_marker`, joint `<MARKER>_marker_joint`) in its segment.
    pub fn scaled_urdf(&self) -> Result<String, Error> {
        let path = &self.config.urdf;
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
        let bodies: Vec<crate::physical::UrdfBody> = self
            .bodies
            .iter()
            .map(|(j, b)| crate::physical::UrdfBody {
                joint: *j,
                params: b.to_params(),
                friction: None,
            })
            .collect();
        let file = path.display().to_string();
        let (text, _) = crate::physical::urdf_with_bodies(&text, &file, &self.nominal, &bodies)?;
        let doc = roxmltree::Document::parse(&text)
            .map_err(|e| Error::in_file(path, format!("not XML: {e}")))?;
        let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
        // The calibrated model differs from the table's in these origins only (the
        // segments scale a subset of them).
        for &name in ADJUSTED.iter().flat_map(|g| g.iter()) {
            let j = joint(&self.scaled, name)?;
            let t = self.scaled.joints[j].placement.trans.0;
            let node = doc
                .root_element()
                .children()
                .find(|n| n.has_tag_name("joint") && n.attribute("name") == Some(name))
                .ok_or_else(|| {
                    Error::in_file(path, format!("joint `{name}` not found in the URDF text"))
                })?;
            let origin = node
                .children()
                .find(|n| n.has_tag_name("origin"))
                .ok_or_else(|| {
                    Error::in_file(path, format!("joint `{name}` has no <origin> to scale"))
                })?;
            let rpy = origin.attribute("rpy").unwrap_or("0 0 0");
            edits.push((
                origin.range(),
                format!(
                    "<origin xyz=\"{} {} {}\" rpy=\"{rpy}\"/>",
                    num(t[0]),
                    num(t[1]),
                    num(t[2])
                ),
            ));
        }
        let mut extra =
            String::from("  <!-- figaroh calibrate (T-pose): the markers in their segments -->\n");
        for (k, m) in MARKERS.iter().enumerate() {
            let x = self.markers[k].0;
            extra.push_str(&format!(
                "  <link name=\"{m}_marker\"/>\n  <joint name=\"{m}_marker_joint\" type=\"fixed\">\n    <parent link=\"{}\"/>\n    <child link=\"{m}_marker\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n  </joint>\n",
                marker_link(m).0,
                num(x[0]),
                num(x[1]),
                num(x[2])
            ));
        }
        let close = super::export::robot_close(&doc, &text);
        edits.push((close..close, extra));
        Ok(super::export::apply_edits(&text, edits))
    }

    /// Reloads `urdf_text` and returns the largest distance [m] between its marker
    /// frames and the calibrated model's markers, at the held-out (else fit) poses, and
    /// the difference of its total mass to the subject's [kg].
    pub fn check_scaled_urdf(&self, urdf_text: &str) -> Result<(f64, f64), Error> {
        let m = Model::from_urdf_str(
            urdf_text,
            "scaled.urdf",
            &figaroh_codegen::model::LoadOptions {
                free_flyer: true,
                ..Default::default()
            },
        )?;
        let ev = self.heldout.as_ref().unwrap_or(&self.fit);
        let mut ws_a = Workspace::<f64>::new(&self.scaled);
        let mut ws_b = Workspace::<f64>::new(&m);
        let frames: Vec<usize> = MARKERS
            .iter()
            .map(|k| {
                m.frame_index(&format!("{k}_marker"))
                    .ok_or_else(|| Error::msg(format!("the written URDF has no frame {k}_marker")))
            })
            .collect::<Result<_, _>>()?;
        let links: Vec<usize> = MARKERS
            .iter()
            .map(|k| link_joint(&self.scaled, marker_link(k).0))
            .collect::<Result<_, _>>()?;
        let mut worst: f64 = 0.0;
        for p in &ev.poses {
            let a = placements(&self.scaled, &mut ws_a, p);
            let mut q = vec![0.0; m.nq];
            q[6] = 1.0;
            q[7..].copy_from_slice(&p.joints);
            forward_kinematics(&m, &mut ws_b, &q);
            for k in 0..35 {
                let f = figaroh_codegen::algo::frame_placement(&m, &ws_b, frames[k])
                    .trans
                    .0;
                let b = p.rot * Vector3::new(f[0], f[1], f[2]) + p.trans;
                let (r, t) = &a[links[k]];
                worst = worst.max((b - (r * self.markers[k].0 + t)).norm());
            }
        }
        Ok((worst, m.total_mass() - self.subject_mass.0))
    }

    /// What a user must not miss: a solver that stopped at its cap.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if !self.adjustment.converged {
            w.push(format!(
                "the bundle adjustment stopped at its iteration cap ({ADJUST_MAX_ITERATIONS}) before converging"
            ));
        }
        let nc = self.fit.not_converged + self.heldout.as_ref().map_or(0, |h| h.not_converged);
        if nc > 0 {
            w.push(format!(
                "the inverse kinematics of {nc} frames stopped at the iteration cap ({IK_MAX_ITERATIONS})"
            ));
        }
        w
    }

    /// The terminal report: the subject, the segments, the bundle adjustment, the
    /// residuals of the three models, the warnings.
    pub fn text_report(&self) -> String {
        let mut report = format!(
            "T-pose calibration of {} ({} fit frames{}); subject {:.2} kg ({}), table {:.2} kg\n",
            self.config.urdf.display(),
            self.fit.frames,
            self.heldout
                .as_ref()
                .map_or(String::new(), |h| format!(", {} held out", h.frames)),
            self.subject_mass.0,
            self.subject_mass.1,
            self.nominal.total_mass()
        );
        report += "segment          nominal [m]  joint centres [m]  calibrated [m]  ratio\n";
        for s in &self.segments {
            report += &format!(
                "{:<16} {:>11.4} {:>18.4} {:>15.4} {:>6.3}\n",
                s.name,
                s.nominal,
                s.measured,
                s.calibrated,
                s.calibrated_ratio()
            );
        }
        report += &format!(
            "bundle adjustment (every fit frame's pose and the joint origins): {} iterations{}, objective {:.4e} -> {:.4e}\n",
            self.adjustment.iterations,
            if self.adjustment.converged { "" } else { " (stopped at the cap: not converged)" },
            self.adjustment.cost.first().copied().unwrap_or(f64::NAN),
            self.adjustment.cost.last().copied().unwrap_or(f64::NAN)
        );
        let row = |what: &str, e: &Evaluation| {
            format!(
                "{what:<22} {:>7.1} {:>7.1}  {}\n",
                1e3 * e.centre_rmse,
                1e3 * e.marker_rmse,
                e.group_rmse
                    .iter()
                    .map(|x| format!("{:>5.1}", 1e3 * x))
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        };
        report += &format!(
            "RMSE [mm]              centres markers  {}\n",
            GROUPS.map(|g| &g[..g.len().min(5)]).join(" ")
        );
        report += &row("fit, calibrated", &self.fit);
        report += &row("fit, lengths only", &self.lengths_only_fit);
        report += &row("fit, nominal", &self.nominal_fit);
        if let (Some(h), Some(l), Some(n)) = (
            &self.heldout,
            &self.lengths_only_heldout,
            &self.nominal_heldout,
        ) {
            report += &row("held out, calibrated", h);
            report += &row("held out, lengths only", l);
            report += &row("held out, nominal", n);
        }
        for w in self.warnings() {
            report += &format!("warning: {w} (summary.json)\n");
        }
        report
    }

    /// `summary.json`'s content.
    pub fn summary(&self, wall_time_s: f64, check: (f64, f64)) -> serde_json::Value {
        use serde_json::json;
        let ev = |e: &Evaluation| {
            json!({
                "frames": e.frames,
                "joint_centre_rmse_m": e.centre_rmse,
                "marker_rmse_m": e.marker_rmse,
                "marker_rmse_per_group_m": GROUPS.iter().zip(&e.group_rmse).map(|(g, v)| (g.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "marker_rmse_per_marker_m": MARKERS.iter().zip(&e.per_marker).map(|(g, v)| (g.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "inverse_kinematics": {"not_converged": e.not_converged, "max_iterations": e.max_iterations, "cap": IK_MAX_ITERATIONS},
            })
        };
        let file = |f: &MarkerFrames| json!({"file": f.path.display().to_string(), "frames": f.frames.len(), "swapped": f.swapped});
        let km = self.subject_mass.0 / self.nominal.total_mass();
        json!({
            "kind": "tpose",
            "urdf": self.config.urdf.display().to_string(),
            "fit_file": file(&self.fit_file),
            "heldout_file": self.heldout_file.as_ref().map(file),
            "subject_mass_kg": {"value": self.subject_mass.0, "source": self.subject_mass.1, "model_nominal": self.nominal.total_mass(), "mass_ratio": km},
            "segments": self.segments.iter().map(|s| {
                let (lo, hi) = s.per_frame.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                json!({"name": s.name, "nominal_m": s.nominal, "joint_centres_m": s.measured, "calibrated_m": s.calibrated, "ratio": s.calibrated_ratio(), "fit_frames_range_m": [lo, hi], "joints": s.joints.iter().map(|(n, _)| n).collect::<Vec<_>>()})
            }).collect::<Vec<_>>(),
            "bundle_adjustment": {
                "solver": "Levenberg-Marquardt on every fit frame's pose and the joint origins together, analytic Jacobian",
                "iterations": self.adjustment.iterations,
                "converged": self.adjustment.converged,
                "objective_per_accepted_step": self.adjustment.cost,
                "origin_pull_per_m2": ORIGIN_PULL,
                "origins": ADJUSTED.iter().zip(&self.adjustment.origins).map(|(g, (a, b))| json!({"joints": g, "scaled_xyz": a, "calibrated_xyz": b})).collect::<Vec<_>>(),
            },
            "widths_m": {"knee": self.config.widths.knee, "ankle": self.config.widths.ankle, "elbow": self.config.widths.elbow, "wrist": self.config.widths.wrist},
            "markers": MARKERS.iter().zip(&self.markers).map(|(m, (x, kept))| json!({"name": m, "link": marker_link(m).0, "xyz": [x[0], x[1], x[2]], "fit_frames_kept": kept})).collect::<Vec<_>>(),
            "scaled": {"fit": ev(&self.fit), "heldout": self.heldout.as_ref().map(ev)},
            "nominal": {"fit": ev(&self.nominal_fit), "heldout": self.nominal_heldout.as_ref().map(ev)},
            "lengths_only": {"fit": ev(&self.lengths_only_fit), "heldout": self.lengths_only_heldout.as_ref().map(ev)},
            "residuals": "markers located in their segments on the fit frames; every frame tracked by inverse kinematics on its joint centres and markers; marker_rmse = RMS of the distance measured - model",
            "urdf_check": {"max_marker_difference_m": check.0, "total_mass_minus_subject_kg": check.1},
            "warnings": self.warnings(),
            "wall_time_s": wall_time_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chord function's centre is at the width from the joint marker, in the plane
    /// of the three points, its chord perpendicular to the line to the proximal centre,
    /// away from the wand.
    #[test]
    fn chord_geometry() {
        let j = Vector3::new(0.1, 0.0, 0.5);
        let t0 = Vector3::new(0.05, 0.02, 0.95);
        let s = Vector3::new(0.16, -0.01, 0.7);
        let r = 0.05;
        let c = chord(r, &j, &t0, &s);
        assert!(((c - j).norm() - r).abs() < 1e-12);
        assert!((c - j).dot(&(c - t0)).abs() < 1e-12);
        let n = (t0 - j).cross(&(s - j));
        assert!((c - j).dot(&n).abs() < 1e-12);
        // Away from the wand: the centre and the wand on opposite sides of the line j-t0.
        let x = (t0 - j).normalize();
        let perp = |p: Vector3<f64>| (p - j) - x * (p - j).dot(&x);
        assert!(perp(c).dot(&perp(s)) < 0.0);
    }

    fn human() -> Model {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/human/human.urdf");
        Model::from_urdf_file(
            &urdf,
            &figaroh_codegen::model::LoadOptions {
                free_flyer: true,
                ..Default::default()
            },
        )
        .unwrap()
    }

    /// A pose near the T-pose: the pelvis turned and moved, every angle moved by up to
    /// `amp` rad and kept 0.05 rad inside its limits (where the differences are
    /// two-sided).
    fn pose_near(model: &Model, rng: &mut figaroh_codegen::sampling::Rng, amp: f64) -> Pose {
        let kin = Kin::new(model, 0.0).unwrap();
        let mut dx: Vec<f64> = (0..6 + kin.nj()).map(|_| rng.range(-amp, amp)).collect();
        dx[0..3].iter_mut().for_each(|x| *x *= 3.0);
        let start = Pose {
            rot: Matrix3::identity(),
            trans: Vector3::new(1.2, 0.4, 1.0),
            joints: t_pose(model),
        };
        let mut p = kin.step(&start, &dx);
        for (q, (lo, hi)) in p.joints.iter_mut().zip(&kin.lim) {
            *q = q.clamp(lo + 0.05, hi - 0.05);
        }
        p
    }

    /// The analytic Jacobians of the targets' residuals in the pose and in the joint
    /// origins against central differences.
    #[test]
    fn jacobians_match_central_differences() {
        let model = human();
        let mut rng = figaroh_codegen::sampling::Rng::new(3);
        let p = pose_near(&model, &mut rng, 0.3);
        let lambda = 0.01;
        let kin = Kin::new(&model, lambda).unwrap();
        let groups: Vec<Vec<usize>> = ADJUSTED
            .iter()
            .map(|g| g.iter().map(|n| joint(&model, n).unwrap()).collect())
            .collect();
        let links: Vec<usize> = MARKERS
            .iter()
            .map(|m| link_joint(&model, marker_link(m).0).unwrap())
            .collect();
        let mut targets: Vec<Target> = CENTRE_JOINTS
            .iter()
            .map(|n| Target {
                joint: joint(&model, n).unwrap(),
                local: Vector3::zeros(),
                measured: Vector3::new(1.0, 0.5, 1.0),
            })
            .collect();
        targets.extend(links.iter().map(|&j| Target {
            joint: j,
            local: Vector3::new(
                rng.range(-0.1, 0.1),
                rng.range(-0.1, 0.1),
                rng.range(-0.1, 0.1),
            ),
            measured: Vector3::new(1.0, 0.5, 1.0),
        }));
        let supports: Vec<Vec<usize>> = targets.iter().map(|t| model.support(t.joint)).collect();
        let mut ws = Workspace::<f64>::new(&model);
        let rows = 3 * targets.len() + kin.nj();
        let np = 6 + kin.nj();
        let (mut jp, mut jo) = (
            DMatrix::zeros(rows, np),
            DMatrix::zeros(rows, 3 * groups.len()),
        );
        kin.terms(
            &model,
            &mut ws,
            &targets,
            &supports,
            &p,
            Some(&mut jp),
            &groups,
            Some(&mut jo),
        );
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        let mut at = |d: &[f64]| {
            kin.terms(
                &model,
                &mut ws,
                &targets,
                &supports,
                &kin.step(&p, d),
                None,
                &[],
                None,
            )
        };
        for k in 0..np {
            let mut d = vec![0.0; np];
            d[k] = h;
            let rp = at(&d);
            d[k] = -h;
            let rm = at(&d);
            let fd = (rp - rm) / (2.0 * h);
            worst = worst.max((fd - jp.column(k)).amax());
        }
        for (gi, g) in groups.iter().enumerate() {
            for c in 0..3 {
                let shifted = |e: f64| {
                    let mut m = model.clone();
                    for &j in g {
                        m.joints[j].placement.trans.0[c] += e;
                    }
                    let mut w = Workspace::<f64>::new(&m);
                    kin.terms(&m, &mut w, &targets, &supports, &p, None, &[], None)
                };
                let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
                worst = worst.max((fd - jo.column(3 * gi + c)).amax());
            }
        }
        assert!(worst < 1e-8, "largest difference {worst:.3e}");
    }

    /// Known truth: joint centres computed from a model whose 14 origin groups are
    /// moved by up to 3 cm, at 11 poses near the T-pose, with 1 mm noise; the bundle
    /// adjustment from the unmoved model gives back what the centres determine (the
    /// distances between the centres a rigid segment holds: the limbs, the shoulders
    /// from the clavicle joint, the hips from the pelvis origin and from each other;
    /// the direction of an origin after a joint that turns about three axes is not
    /// determined, the pull to the starting origins keeps it), and the centres'
    /// residual is the noise's.
    #[test]
    fn bundle_adjustment_recovers_known_lengths() {
        let nominal = human();
        let mut truth = nominal.clone();
        let mut rng = figaroh_codegen::sampling::Rng::new(7);
        let groups: Vec<Vec<usize>> = ADJUSTED
            .iter()
            .map(|g| g.iter().map(|n| joint(&nominal, n).unwrap()).collect())
            .collect();
        for g in &groups {
            let d: [f64; 3] = std::array::from_fn(|_| rng.range(-0.03, 0.03));
            for &j in g {
                for c in 0..3 {
                    truth.joints[j].placement.trans.0[c] += d[c];
                }
            }
        }
        let ids: Vec<usize> = CENTRE_JOINTS
            .iter()
            .map(|n| joint(&truth, n).unwrap())
            .collect();
        let mut ws = Workspace::<f64>::new(&truth);
        let noise = 1e-3;
        let centres: Vec<Centres> = (0..11)
            .map(|_| {
                let p = pose_near(&truth, &mut rng, 0.15);
                let pl = placements(&truth, &mut ws, &p);
                let x: Vec<Vector3<f64>> = ids
                    .iter()
                    .map(|&j| pl[j].1 + Vector3::from_fn(|_, _| noise * rng.normal()))
                    .collect();
                Centres {
                    pelvis: x[0],
                    thorax: x[1],
                    hip: [x[2], x[3]],
                    knee: [x[4], x[5]],
                    ankle: [x[6], x[7]],
                    shoulder: [x[8], x[9]],
                    elbow: [x[10], x[11]],
                    wrist: [x[12], x[13]],
                    axes: p.rot,
                }
            })
            .collect();
        let (m, adj) = adjust_origins(&nominal, &centres, 1e-4, 1e-2).unwrap();
        assert!(adj.converged, "{} iterations", adj.iterations);
        let o =
            |m: &Model, n: &str| Vector3::from(m.joints[joint(m, n).unwrap()].placement.trans.0);
        let lengths = |m: &Model| -> Vec<f64> {
            let mut v: Vec<f64> = [
                "left_knee",
                "right_knee",
                "left_ankle_Z",
                "right_ankle_Z",
                "left_elbow_Z",
                "right_elbow_Z",
                "left_wrist_Z",
                "right_wrist_Z",
                "left_shoulder_Y",
                "right_shoulder_Y",
                "left_hip_Z",
                "right_hip_Z",
            ]
            .iter()
            .map(|n| o(m, n).norm())
            .collect();
            v.push((o(m, "left_hip_Z") - o(m, "right_hip_Z")).norm());
            v
        };
        let (lt, lm, l0) = (lengths(&truth), lengths(&m), lengths(&nominal));
        let worst = lt
            .iter()
            .zip(&lm)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let before = lt
            .iter()
            .zip(&l0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "lengths: worst error {worst:.2e} m after, {before:.2e} before; {} iterations",
            adj.iterations
        );
        assert!(
            worst < 3e-3 && worst < before / 5.0,
            "length error {worst:.2e} m (before {before:.2e})"
        );
        let rms = (adj.cost.last().unwrap() / (11.0 * 14.0)).sqrt();
        assert!(rms < 2.0 * noise, "centre residual {rms:.2e} m");
    }
}
