//! Results: `parameters.yaml`, `summary.json`, the standard parameters and the
//! identified URDF (`<robot>_identified.urdf`).
//!
//! Standard parameters. The base parameters fix only combinations `phi_b = B phi` of
//! the standard ones. The standard parameters written are the physically consistent
//! solution ([`crate::physical`]: the WLS-weighted fit closest to the nominal bodies
//! with every body's pseudo-inertia positive semidefinite); the base parameters
//! reported stay the chosen least-squares fit's, and `max_base_deviation_sigma` says
//! how far the physical solution's base values are from them. A standard parameter is
//! *recoverable* when it is a base parameter by itself (its own base expression has no
//! other term).

use super::pipeline::IdentificationResult;
use super::plots;
use crate::solve::{Fit, Status};
use crate::Error;
use figaroh_codegen::params::{Column, JointParam};
use serde_json::{json, Value};

/// What [`render`] produced.
pub(crate) struct Outputs {
    /// `(file name, contents)` to write into the results folder.
    pub files: Vec<(String, Vec<u8>)>,
    /// How far (in base standard deviations, at most) the physical bodies are from
    /// the identified base parameters.
    pub physical_deviation: Option<f64>,
    /// Bodies whose estimate is not a physical rigid body (kept nominal in the URDF):
    /// `(joint name, why)`.
    pub non_physical: Vec<(String, String)>,
    /// Warnings of the URDF writer (links outside every body that were already not
    /// physical).
    pub warnings: Vec<String>,
    /// Plot files (written by [`render`]).
    pub plots: Vec<String>,
}

/// The names of every file `figaroh identify` writes for `cfg` (to check, before
/// anything runs, that none would be replaced).
pub(crate) fn output_files(cfg: &super::IdentificationConfig) -> Vec<String> {
    let mut v = vec![
        "parameters.yaml".to_string(),
        urdf_name(cfg),
        "summary.json".to_string(),
    ];
    v.extend(plots::plot_files());
    v
}

fn urdf_name(cfg: &super::IdentificationConfig) -> String {
    let stem = cfg
        .urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "robot".into());
    format!("{stem}_identified.urdf")
}

/// `x` as JSON (NaN and infinities as `null`).
fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// Status of a fit, in snake case.
pub(crate) fn status_name(s: Status) -> &'static str {
    match s {
        Status::Solved => "solved",
        Status::RankDeficient => "rank_deficient",
        Status::NoDegreesOfFreedom => "no_degrees_of_freedom",
        Status::JointVarianceUndefined => "joint_variance_undefined",
    }
}

/// Which standard parameters the base parameters determine by themselves: those
/// whose own base expression has no other term.
pub(crate) fn recoverable(r: &IdentificationResult) -> Vec<bool> {
    let b = &r.model.base;
    let mut rec = vec![false; r.model.layout.len()];
    for i in 0..b.rank {
        if (0..b.dependent.len()).all(|d| b.beta[(i, d)].abs() <= 1e-9) {
            rec[b.independent[i]] = true;
        }
    }
    rec
}

/// Renders `parameters.yaml`, the identified URDF and the plots (written into the
/// results folder `dir`).
pub(crate) fn render(r: &IdentificationResult, dir: &std::path::Path) -> Result<Outputs, Error> {
    let fit = r.fit();
    let phi_b: Vec<f64> = fit.phi.iter().copied().collect();
    let std_b: Vec<f64> = fit.std.iter().copied().collect();
    let recoverable = recoverable(r);
    let ps = &r.physical;
    let standard: Vec<f64> = ps.phi.iter().copied().collect();
    // How far the physical parameters' base values are from the reported ones, in
    // standard deviations of the latter.
    let deviation = (fit.status == Status::Solved).then(|| {
        let b = r.model.base.base_values(ps.phi.as_slice());
        (0..phi_b.len())
            .map(|i| ((b[i] - phi_b[i]) / std_b[i]).abs())
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max)
    });
    // Every physical body written as identified; the writer's warnings are about links
    // outside every body. No URDF from a solve that is not `Solved` unless the project
    // asks (`physical.write_unsolved`), and then its header says so.
    let non_physical: Vec<(String, String)> = ps
        .bodies
        .iter()
        .filter_map(|b| b.defect.clone().map(|d| (b.joint.clone(), d)))
        .collect();
    let solved = ps.status == crate::physical::PhysicalStatus::Solved;
    let write_unsolved = r.config.physical.write_unsolved.unwrap_or(false);
    let mut files = Vec::new();
    let mut urdf_warnings = Vec::new();
    let urdf_written = solved || write_unsolved;
    if urdf_written {
        let (urdf, w) = physical_urdf(r, ps)?;
        urdf_warnings = w;
        files.push((
            urdf_name(&r.config),
            with_header(&urdf, &urdf_header(r)).into_bytes(),
        ));
    } else {
        urdf_warnings.push(format!(
            "no {} written: the physical solve ended {:?} (clarabel: {:?}), not Solved; \
             `identification.physical.write_unsolved: true` writes it anyway",
            urdf_name(&r.config),
            ps.status,
            ps.solver_status
        ));
    }
    for b in &ps.bodies {
        if let (None, Some(why)) = (&b.defect, b.implausible()) {
            urdf_warnings.push(format!(
                "body of {} is physical but not plausible: {why}",
                b.joint
            ));
        }
    }
    let params = parameters_doc(r, &standard, &recoverable, &non_physical, deviation);
    let yaml = serde_yaml::to_string(&params).map_err(|e| Error::msg(e.to_string()))?;
    files.insert(
        0,
        (
            "parameters.yaml".to_string(),
            format!(
                "# figaroh identify: base and essential parameters of {} (SI units).\n{yaml}",
                r.model.model.name
            )
            .into_bytes(),
        ),
    );
    let plots = if fit.status == Status::Solved {
        plots::write_plots(r, dir)?
    } else {
        Vec::new()
    };
    Ok(Outputs {
        files,
        physical_deviation: deviation,
        non_physical,
        warnings: urdf_warnings,
        plots,
    })
}

fn base_rows(r: &IdentificationResult) -> Vec<Value> {
    let fit = r.fit();
    let ess = r.essential.as_ref();
    let ess_fit = r.essential_fit();
    let nominal_b = r.model.base.base_values(&r.model.nominal);
    (0..r.model.n_base())
        .map(|i| {
            let (ev, es) = match (ess, ess_fit) {
                (Some(e), Some(f)) => match e.kept.iter().position(|&k| k == i) {
                    Some(p) => (Some(f.phi[p]), Some(f.rel_std[p])),
                    None => (None, None),
                },
                _ => (None, None),
            };
            let mut v = json!({
                "name": r.model.base_name(i),
                "expression": r.model.expressions[i],
                "value": num(fit.phi[i]),
                "rel_std_percent": num(fit.rel_std[i]),
                "std": num(fit.std[i]),
                "ols_value": num(r.ols.phi[i]),
                "ols_rel_std_percent": num(r.ols.rel_std[i]),
                "nominal": num(nominal_b[i]),
                "essential": ev.is_some(),
            });
            if let (Some(ev), Some(es)) = (ev, es) {
                v["essential_value"] = num(ev);
                v["essential_rel_std_percent"] = num(es);
            }
            if let Some(t) = &r.tls {
                v["tls_value"] = num(t.phi[i]);
            }
            v
        })
        .collect()
}

fn parameters_doc(
    r: &IdentificationResult,
    standard: &[f64],
    recoverable: &[bool],
    non_physical: &[(String, String)],
    deviation: Option<f64>,
) -> Value {
    let m = &r.model;
    let ess: Vec<Value> = match (r.essential.as_ref(), r.essential_fit()) {
        (Some(e), Some(f)) => e
            .kept
            .iter()
            .enumerate()
            .map(|(p, &i)| {
                json!({
                    "name": m.base_name(i),
                    "expression": m.expressions[i],
                    "value": num(f.phi[p]),
                    "rel_std_percent": num(f.rel_std[p]),
                    "ols_value": num(e.ols.phi[p]),
                    "ols_rel_std_percent": num(e.ols.rel_std[p]),
                })
            })
            .collect(),
        _ => Vec::new(),
    };
    let std_rows: Vec<Value> = (0..m.layout.len())
        .map(|c| {
            json!({
                "name": m.names[c],
                "nominal": num(m.nominal[c]),
                "value": num(standard[c]),
                "recoverable": recoverable[c],
            })
        })
        .collect();
    json!({
        "robot": m.model.name,
        "solver": r.config.solver.name(),
        "status": overall_status(r),
        "tls": tls_json(r),
        "base_parameters": base_rows(r),
        "essential_parameters": ess,
        "standard_parameters": {
            "method": "the standard parameters minimising the WLS-weighted torque error plus alpha times the squared distance to the nominal ones, every body's pseudo-inertia positive semidefinite and the project's physical constraints (the physical solver's, for every solver); `max_base_deviation_sigma`: how far their base values are from the reported base parameters; `recoverable`: the base parameters fix the value alone",
            "max_base_deviation_sigma": deviation.map(num),
            "parameters": std_rows,
        },
        "non_physical_bodies": non_physical.iter().map(|(j, w)| json!({"joint": j, "reason": w})).collect::<Vec<_>>(),
        // What the `Iam`/`fvm`/`fsm` columns stand for (figaroh-codegen --parameters
        // rebuilds the layout from the columns' names and these).
        "coupled_motors": m.layout.motors.iter().map(|c| json!({
            "motor": c.number,
            "joints": c.joints.iter().map(|&(j, ratio)| json!({"joint": m.model.joints[j].name, "ratio": ratio})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "bodies": r.physical.bodies.iter().map(|b| b.summary_json()).collect::<Vec<_>>(),
    })
}

/// The comment at the top of the identified URDF: what wrote it, the physical solve's
/// status and prior, and the bodies that are not plausible.
fn urdf_header(r: &IdentificationResult) -> String {
    let ps = &r.physical;
    let mut h = format!(
        "Identified by figaroh identify ({} solver) from {}: physical solve {:?} (clarabel {:?}), \
         torque RMSE {:.4}.",
        r.config.solver.name(),
        r.config.path.display(),
        ps.status,
        ps.solver_status,
        ps.fit.rmse
    );
    if ps.status != crate::physical::PhysicalStatus::Solved {
        h.push_str(" NOT SOLVED: written because physical.write_unsolved is true; the bodies are the solver's last iterate.");
    }
    for b in &ps.bodies {
        if let Some(why) = b.implausible() {
            h.push_str(&format!(" Body of {}: {why}.", b.joint));
        }
    }
    h.replace("--", "- -")
}

/// `text` with the XML comment `comment` after its XML declaration (or at the top).
fn with_header(text: &str, comment: &str) -> String {
    let at = if text.trim_start().starts_with("<?xml") {
        text.find("?>").map_or(0, |i| i + 2)
    } else {
        0
    };
    let nl = if at > 0 { "\n" } else { "" };
    format!(
        "{}{nl}<!-- {comment} -->\n{}",
        &text[..at],
        text[at..].trim_start_matches('\n')
    )
}

/// The identified URDF of the physical solver: each physical body's `<inertial>`
/// replaced by the identified body (a non-physical one, possible only with FIGAROH's
/// sampled formulation, keeps its nominal inertial), the links fixed to it cleared, `fv`/`fs` as
/// `<dynamics>` ([`crate::physical::urdf_with_bodies`]); and the warnings about links
/// no body includes that were already non-physical.
pub(crate) fn physical_urdf(
    r: &IdentificationResult,
    ps: &crate::physical::PhysicalSolution,
) -> Result<(String, Vec<String>), Error> {
    let path = &r.config.urdf;
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::in_file(path, format!("cannot read: {e}")))?;
    let m = &r.model;
    let col = |j: usize, p: JointParam| {
        m.layout
            .columns
            .iter()
            .position(|c| *c == Column::Joint { joint: j, param: p })
    };
    // A body that is not physical (possible with `formulation: sampled`) keeps its
    // nominal inertial; it is listed in `non_physical_bodies`.
    let bodies: Vec<crate::physical::UrdfBody> = ps
        .bodies
        .iter()
        .filter(|b| b.defect.is_none())
        .map(|b| crate::physical::UrdfBody {
            joint: b.body,
            params: b.params,
            friction: match (col(b.body, JointParam::Fv), col(b.body, JointParam::Fs)) {
                (Some(v), Some(s)) => Some((ps.phi[v], ps.phi[s])),
                _ => None,
            },
        })
        .collect();
    crate::physical::urdf_with_bodies(&text, &path.display().to_string(), &m.model, &bodies)
}

fn validation_json(v: &Option<crate::solve::Validation>) -> Value {
    match v {
        None => Value::Null,
        Some(v) => json!({
            "rmse": num(v.rmse),
            "rmse_per_joint": v.rmse_per_joint.iter().map(|x| num(*x)).collect::<Vec<_>>(),
            "correlation": num(v.correlation),
            "relative_residual": num(v.relative_residual),
        }),
    }
}

fn fit_json(f: &Fit) -> Value {
    json!({
        "status": status_name(f.status),
        "rmse": num(f.rmse),
        "rmse_per_joint": f.rmse_per_joint.iter().map(|x| num(*x)).collect::<Vec<_>>(),
        "correlation": num(f.correlation),
        "relative_residual": num(f.relative_residual),
        "condition_number": num(f.condition_number),
        "n_params": f.columns.len(),
    })
}

fn tls_json(r: &IdentificationResult) -> Value {
    let Some(t) = &r.tls else { return Value::Null };
    let m = &r.model;
    let body = r.config.payload.map_or(0, |p| p.1);
    let names: Vec<String> = ["Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "mx", "my", "mz"]
        .iter()
        .map(|s| format!("{s}{body}"))
        .collect();
    let n = t.singular_values.len();
    json!({
        "status": tls_status_name(t.status),
        "gains": m.active.iter().enumerate().map(|(i, &j)| json!({
            "joint": m.model.joints[j].name, "gain": num(t.gains[i]),
        })).collect::<Vec<_>>(),
        "payload_mass": num(t.mass),
        "payload": names.iter().zip(t.payload.iter()).map(|(n, v)| json!({"name": n, "value": num(*v)})).collect::<Vec<_>>(),
        "smallest_singular_values": t.singular_values.iter().skip(n.saturating_sub(2)).map(|x| num(*x)).collect::<Vec<_>>(),
        "residual_norm": num(t.residual_norm),
    })
}

/// Status of a TLS solve, in snake case.
pub(crate) fn tls_status_name(s: crate::solve::TlsStatus) -> &'static str {
    match s {
        crate::solve::TlsStatus::Solved => "solved",
        crate::solve::TlsStatus::NotUnique => "tls_not_unique",
        crate::solve::TlsStatus::MassNotObservable => "tls_mass_not_observable",
    }
}

/// The overall status: the TLS one when it failed, else the base fit's.
pub(crate) fn overall_status(r: &IdentificationResult) -> &'static str {
    match &r.tls {
        Some(t) if t.status != crate::solve::TlsStatus::Solved => tls_status_name(t.status),
        _ => status_name(r.fit().status),
    }
}

/// `summary.json`.
pub(crate) fn summary(r: &IdentificationResult, wall_time_s: f64, o: &Outputs) -> Value {
    let fit = r.fit();
    let m = &r.model;
    let joints: Vec<&str> = m
        .active
        .iter()
        .map(|&j| m.model.joints[j].name.as_str())
        .collect();
    let warnings: Vec<&String> = r.warnings.iter().chain(&o.warnings).collect();
    let mut physical = r.physical.summary_json();
    physical["validation"] = validation_json(&r.validation_physical);
    physical["weight_selection"] = r
        .physical_weight
        .as_ref()
        .map_or(serde_json::Value::Null, |w| w.summary_json());
    json!({
        "robot": m.model.name,
        "status": overall_status(r),
        "solver": r.config.solver.name(),
        "regressor": regressor_source(r),
        "tls": tls_json(r),
        "n_samples": r.n_samples,
        "trim": trim_json(r),
        "differentiation": r.config.processing.differentiation.name(),
        "n_decimated": r.n_decimated,
        "n_rows": r.equations.tau.len(),
        "rows_per_joint": r.equations.counts,
        "joints": joints,
        "n_standard_params": m.layout.len(),
        "n_base_params": m.n_base(),
        "n_essential_params": r.essential.as_ref().map(|e| e.kept.len()),
        "rmse": num(fit.rmse),
        "rmse_per_joint": fit.rmse_per_joint.iter().map(|x| num(*x)).collect::<Vec<_>>(),
        "r2_per_joint": r.r2_per_joint.iter().map(|x| num(*x)).collect::<Vec<_>>(),
        "correlation": num(fit.correlation),
        "condition_number": num(fit.condition_number),
        "rmse_all_rows": validation_json(&r.all_rows_stats),
        "essential": r.essential_fit().map(fit_json),
        "validation": validation_json(&r.validation),
        "validation_essential": validation_json(&r.validation_essential),
        "wall_time_s": wall_time_s,
        "peak_memory_mb": crate::output::peak_memory_mb(),
        "timings_s": r.timings.iter().map(|(k, v)| json!({"step": k, "seconds": v})).collect::<Vec<_>>(),
        "parameters": base_rows(r).into_iter().map(|mut v| {
            let o = v.as_object_mut().expect("object");
            o.remove("std");
            v
        }).collect::<Vec<_>>(),
        "standard_parameters_max_base_deviation_sigma": o.physical_deviation.map(num),
        "non_physical_bodies": o.non_physical.iter().map(|(j, w)| json!({"joint": j, "reason": w})).collect::<Vec<_>>(),
        "physical": physical,
        "plots": o.plots,
        "plots_note": (!cfg!(feature = "plots")).then_some("plots not written: figaroh-runtime was built without its `plots` feature"),
        "warnings": warnings,
    })
}

/// What computed the regressor: `generated code (<robot>)` or `f64 path`.
fn regressor_source(r: &IdentificationResult) -> String {
    match r.model.compiled_name() {
        Some(name) => format!("generated code ({name})"),
        None => "f64 path".into(),
    }
}

/// The samples trimmed at each end and where that number comes from.
fn trim_json(r: &IdentificationResult) -> Value {
    let p = &r.config.processing;
    json!({
        "samples": p.trim,
        "source": trim_source(r),
    })
}

fn trim_source(r: &IdentificationResult) -> String {
    if r.config.processing.trim_given {
        "identification.processing.trim".into()
    } else {
        format!(
            "derived: the zero-phase filter's impulse response below {:e} of its peak",
            super::process::TRIM_FRACTION
        )
    }
}

/// The short summary `figaroh identify` prints.
pub(crate) fn report_text(r: &IdentificationResult, o: &Outputs) -> String {
    use std::fmt::Write;
    let fit = r.fit();
    let m = &r.model;
    let mut s = String::new();
    let joined = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let _ = writeln!(
        s,
        "identification of '{}' ({} solver): {}",
        m.model.name,
        r.config.solver.name(),
        overall_status(r)
    );
    let _ = writeln!(s, "  regressor: {}", regressor_source(r));
    if let Some(t) = &r.tls {
        let _ = writeln!(
            s,
            "  tls: {}; drive gains {} (payload {} kg on body {})",
            tls_status_name(t.status),
            joined(t.gains.as_slice()),
            t.mass,
            r.config.payload.map_or(0, |p| p.1)
        );
    }
    let _ = writeln!(
        s,
        "  trim {} samples at each end ({})",
        r.config.processing.trim,
        trim_source(r)
    );
    let _ = writeln!(
        s,
        "  samples per joint {} -> {} after decimation; {} equations (per joint {})",
        r.n_samples,
        r.n_decimated,
        r.equations.tau.len(),
        r.equations
            .counts
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    let _ = writeln!(
        s,
        "  parameters: {} standard, {} base, {} essential; condition number {:.1}",
        m.layout.len(),
        m.n_base(),
        r.essential
            .as_ref()
            .map_or("no".to_string(), |e| e.kept.len().to_string()),
        fit.condition_number
    );
    let _ = writeln!(
        s,
        "  torque RMSE {:.4} (per joint {}), correlation {:.4}",
        fit.rmse,
        joined(&fit.rmse_per_joint),
        fit.correlation
    );
    let _ = writeln!(s, "  R² per joint {}", joined(&r.r2_per_joint));
    if let Some(a) = &r.all_rows_stats {
        let _ = writeln!(
            s,
            "  on every decimated row (dead band included): RMSE {:.4} (per joint {})",
            a.rmse,
            joined(&a.rmse_per_joint)
        );
    }
    if let Some(v) = &r.validation {
        let _ = writeln!(
            s,
            "  cross-validation: RMSE {:.4} (per joint {}), correlation {:.4}",
            v.rmse,
            joined(&v.rmse_per_joint),
            v.correlation
        );
    }
    let ps = &r.physical;
    let plausible = ps
        .bodies
        .iter()
        .filter(|b| b.implausible().is_none())
        .count();
    let _ = writeln!(
        s,
        "  physical fit ({}): {:?}, RMSE {:.4} (per joint {}){}; {} of {} bodies plausible",
        match ps.prior {
            crate::physical::Prior::Entropic { weight } => format!("entropic prior {weight}"),
            _ => "euclidean prior".to_string(),
        },
        ps.status,
        ps.fit.rmse,
        joined(&ps.fit.rmse_per_joint),
        r.validation_physical
            .as_ref()
            .map_or(String::new(), |v| format!(
                ", cross-validation {:.4}",
                v.rmse
            )),
        plausible,
        ps.bodies.len()
    );
    if let Some(w) = &r.physical_weight {
        let _ = writeln!(s, "    prior: {}", w.rule);
    }
    let table = |s: &mut String, title: &str, idx: &[usize], phi: &[f64], sig: &[f64]| {
        let nominal_b = m.base.base_values(&m.nominal);
        let _ = writeln!(s, "  {title}:");
        let _ = writeln!(
            s,
            "    {:<10} {:>13} {:>9} {:>13}",
            "name", "value", "sigma%", "nominal"
        );
        for (k, &i) in idx.iter().enumerate() {
            let _ = writeln!(
                s,
                "    {:<10} {:>13.6} {:>9.2} {:>13.6}",
                m.base_name(i),
                phi[k],
                sig[k],
                nominal_b[i]
            );
        }
    };
    match (r.essential.as_ref(), r.essential_fit()) {
        (Some(e), Some(f)) => {
            let phi: Vec<f64> = f.phi.iter().copied().collect();
            let sig: Vec<f64> = f.rel_std.iter().copied().collect();
            table(&mut s, "essential parameters", &e.kept, &phi, &sig);
        }
        _ => {
            let idx: Vec<usize> = (0..m.n_base()).collect();
            let phi: Vec<f64> = fit.phi.iter().copied().collect();
            let sig: Vec<f64> = fit.rel_std.iter().copied().collect();
            table(&mut s, "base parameters", &idx, &phi, &sig);
        }
    }
    for (j, w) in &o.non_physical {
        let _ = writeln!(s, "  warning: body of {j} kept nominal in the URDF: {w}");
    }
    for w in r.warnings.iter().chain(&o.warnings) {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}
