//! `figaroh inspect ROBOT.urdf`: what the model is made of, and its base parameters.

use figaroh_codegen::base_params::{BaseParamOptions, BaseParams, RegressorKind};
use figaroh_codegen::model::{Axis, JointKind};
use figaroh_codegen::params::{Extras, NameStyle, ParamLayout};
use figaroh_codegen::Model;
use std::fmt::Write;

/// The report printed by `figaroh inspect`.
pub fn inspect_report(model: &Model, source: &str) -> String {
    let mut s = String::new();
    let base_kind = if model
        .joints
        .first()
        .is_some_and(|j| j.kind == JointKind::FreeFlyer)
    {
        "free-flyer base"
    } else {
        "fixed base"
    };
    let _ = writeln!(
        s,
        "robot '{}' ({source}): {base_kind}, nq {}, nv {}, {} bodies, moving mass {:.4} kg{}",
        model.name,
        model.nq,
        model.nv,
        model.n_bodies(),
        model.total_mass(),
        if model.world_mass > 0.0 {
            format!(" (+ {:.4} kg fixed to the world)", model.world_mass)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "\njoints (index, name, kind, position / velocity / effort limits, body mass):"
    );
    for (j, joint) in model.joints.iter().enumerate() {
        let depth = model.support(j).len() - 1;
        let kind = match joint.kind {
            JointKind::Revolute(a) => format!("revolute {}", axis_label(&a)),
            JointKind::RevoluteUnbounded(a) => format!("continuous {}", axis_label(&a)),
            JointKind::Prismatic(a) => format!("prismatic {}", axis_label(&a)),
            JointKind::FreeFlyer => "free flyer".into(),
        };
        let l = &joint.limits;
        let limits = match joint.kind {
            JointKind::Revolute(_) | JointKind::Prismatic(_) => format!(
                "[{}, {}] / {} / {}",
                num(l.lower[0]),
                num(l.upper[0]),
                num(l.velocity[0]),
                num(l.effort[0])
            ),
            JointKind::RevoluteUnbounded(_) => {
                format!("unbounded / {} / {}", num(l.velocity[0]), num(l.effort[0]))
            }
            JointKind::FreeFlyer => "unbounded".into(),
        };
        let _ = writeln!(
            s,
            "  {:>3} {}{:<w$} {:<16} {:<34} {:.4} kg",
            j + 1,
            "  ".repeat(depth),
            joint.name,
            kind,
            limits,
            joint.body.mass,
            w = 34usize.saturating_sub(2 * depth)
        );
    }
    let n_frames = model.frames.len();
    let _ = writeln!(
        s,
        "\nframes: {n_frames} (links, joints and fixed joints; `figaroh regressor` lists them)"
    );

    // FIGAROH's column order, so that the expressions read as FIGAROH's do.
    let layout = ParamLayout::figaroh(model, Extras::default());
    let names = layout.names(model, NameStyle::Figaroh);
    let _ = writeln!(
        s,
        "\nstandard parameters: {} (10 per body, about the joint frame; named <param><joint index>)",
        layout.len()
    );
    for (label, kind) in [
        ("dynamic", RegressorKind::Dynamic),
        ("static (gravity only)", RegressorKind::Static),
    ] {
        let opts = BaseParamOptions {
            kind,
            ..BaseParamOptions::default()
        };
        let b = BaseParams::compute(model, &layout, &opts);
        let _ = writeln!(s, "\nbase parameters, {label} model: {}", b.rank);
        if b.rank != b.rank_pivoted {
            let _ = writeln!(
                s,
                "  warning: the rank is ambiguous (greedy {} vs pivoted QR {})",
                b.rank, b.rank_pivoted
            );
        }
        for (i, e) in b.expressions(&names).iter().enumerate() {
            let _ = writeln!(s, "  {:>4}  {e}", i + 1);
        }
        if !b.zero_columns.is_empty() {
            let z: Vec<&str> = b.zero_columns.iter().map(|&c| names[c].as_str()).collect();
            let _ = writeln!(
                s,
                "  no effect on the torques ({}): {}",
                z.len(),
                z.join(" ")
            );
        }
    }
    if !model.warnings.is_empty() {
        let _ = writeln!(s, "\nwarnings:");
        for w in &model.warnings {
            let _ = writeln!(s, "  {w}");
        }
    }
    if let Some(n) = model.right_angles_note() {
        let _ = writeln!(s, "\nnote: {n}");
    }
    s
}

fn axis_label(a: &Axis) -> String {
    match *a {
        Axis::Aligned { index, negative } => {
            format!(
                "{}{}",
                if negative { "-" } else { "" },
                ["x", "y", "z"][index]
            )
        }
        Axis::Unaligned(u) => format!("({:.3}, {:.3}, {:.3})", u[0], u[1], u[2]),
    }
}

fn num(x: f64) -> String {
    if x.abs() >= 1e300 {
        "inf".into()
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    }
}
