//! The parameters of an identification (`figaroh identify`'s `parameters.yaml`), read
//! for `figaroh-codegen --parameters` (issue 17): the regressor layout they were
//! identified in (rebuilt from the URDF, the columns' names and `coupled_motors`, and
//! checked column by column), the base parameters' values (for `inverse_dynamics`) and
//! the physically consistent standard parameters (for the other controller functions).

use crate::model::Model;
use crate::params::{Column, CoupledMotor, Extras, MotorParam, NameStyle, ParamLayout, StdParam};
use crate::Error;
use serde_yaml::Value;
use std::path::{Path, PathBuf};

/// An identification's results, as the compiler folds them in.
#[derive(Clone, Debug)]
pub(crate) struct Identified {
    /// The file read.
    pub(crate) path: PathBuf,
    /// Its text (hashed into the module's header).
    pub(crate) text: String,
    /// `solver` and `status` of the file.
    pub(crate) solver: String,
    pub(crate) status: String,
    /// The layout of the identification's regressor.
    pub(crate) layout: ParamLayout,
    /// `(column of layout, value)` of every base parameter.
    pub(crate) base: Vec<(usize, f64)>,
    /// Every body's 10 standard parameters, Pinocchio order, from the physically
    /// consistent standard parameters.
    pub(crate) bodies: Vec<f64>,
    /// The physically consistent values of every column of `layout`.
    pub(crate) standard: Vec<f64>,
}

fn invalid(path: &Path, msg: String) -> Error {
    Error::in_file(path, msg)
}

fn str_of<'a>(v: &'a Value, key: &str, path: &Path) -> Result<&'a str, Error> {
    v.get(key)
        .and_then(Value::as_str)
        .ok_or_else(|| invalid(path, format!("`{key}`: expected a string")))
}

/// `[(name, value)]` of the list `v[key]` (a list of maps with `name` and `value`).
fn named_values(v: &Value, key: &str, path: &Path) -> Result<Vec<(String, f64)>, Error> {
    let list = v
        .as_sequence()
        .ok_or_else(|| invalid(path, format!("`{key}`: expected a list of {{name, value}}")))?;
    list.iter()
        .enumerate()
        .map(|(i, e)| {
            let name = e.get("name").and_then(Value::as_str);
            let value = e.get("value").and_then(Value::as_f64);
            match (name, value) {
                (Some(n), Some(x)) if x.is_finite() => Ok((n.to_string(), x)),
                _ => Err(invalid(
                    path,
                    format!(
                        "`{key}[{i}]`: expected `name` (a string) and `value` (a finite number)"
                    ),
                )),
            }
        })
        .collect()
}

impl Identified {
    /// Reads `path` for `model`.
    pub(crate) fn read(path: &Path, model: &Model) -> Result<Identified, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(path, "cannot read the identified parameters", &e))?;
        let doc: Value = serde_yaml::from_str(&text).map_err(|e| Error::yaml(path, &e))?;
        let robot = str_of(&doc, "robot", path)?;
        if robot != model.name {
            return Err(invalid(
                path,
                format!("`robot: {robot}`, but the URDF's robot is `{}`", model.name),
            ));
        }
        let solver = str_of(&doc, "solver", path)?.to_string();
        let status = str_of(&doc, "status", path)?.to_string();
        if status != "solved" {
            return Err(invalid(
                path,
                format!("`status: {status}`: the identification did not solve; its parameters are not compiled"),
            ));
        }
        let std_list = doc
            .get("standard_parameters")
            .and_then(|s| s.get("parameters"))
            .ok_or_else(|| invalid(path, "`standard_parameters.parameters`: missing".into()))?;
        let standard = named_values(std_list, "standard_parameters.parameters", path)?;
        let names: Vec<&str> = standard.iter().map(|(n, _)| n.as_str()).collect();
        let layout = layout_of(model, &names, doc.get("coupled_motors"), path)?;
        let ours = layout.names(model, NameStyle::Figaroh);
        if let Some(i) = (0..ours.len().max(names.len()))
            .find(|&i| ours.get(i).map(String::as_str) != names.get(i).copied())
        {
            return Err(invalid(
                path,
                format!(
                    "`standard_parameters.parameters`: column {i} is `{}`, but the layout this URDF gives for these extras is `{}` there ({} columns against {}): parameters of another robot or URDF?",
                    names.get(i).unwrap_or(&"(none)"),
                    ours.get(i).map_or("(none)", String::as_str),
                    names.len(),
                    ours.len()
                ),
            ));
        }
        let base_list = doc
            .get("base_parameters")
            .ok_or_else(|| invalid(path, "`base_parameters`: missing".into()))?;
        let base = named_values(base_list, "base_parameters", path)?
            .into_iter()
            .map(|(n, x)| match names.iter().position(|&c| c == n) {
                Some(c) => Ok((c, x)),
                None => Err(invalid(
                    path,
                    format!("`base_parameters`: `{n}` is not a column of `standard_parameters`"),
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let standard: Vec<f64> = standard.iter().map(|(_, x)| *x).collect();
        let mut bodies = vec![0.0; 10 * model.n_bodies()];
        for (c, col) in layout.columns.iter().enumerate() {
            if let Column::Std { body, param } = col {
                let k = StdParam::PINOCCHIO
                    .iter()
                    .position(|p| p == param)
                    .unwrap_or(0);
                bodies[10 * body + k] = standard[c];
            }
        }
        Ok(Identified {
            path: path.to_path_buf(),
            text,
            solver,
            status,
            layout,
            base,
            bodies,
            standard,
        })
    }
}

/// FIGAROH's layout with the extras and coupled motors the column names `names` show.
fn layout_of(
    model: &Model,
    names: &[&str],
    motors: Option<&Value>,
    path: &Path,
) -> Result<ParamLayout, Error> {
    let has = |stem: &str| {
        names.iter().any(|n| {
            n.strip_prefix(stem)
                .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        })
    };
    let extras = Extras {
        actuator_inertia: has("Ia"),
        viscous_friction: has("fv"),
        coulomb_friction: has("fs"),
        offset: has("off"),
    };
    let layout = ParamLayout::figaroh(model, extras);
    let mut list = Vec::new();
    for (i, m) in motors
        .and_then(Value::as_sequence)
        .map(Vec::as_slice)
        .unwrap_or(&[])
        .iter()
        .enumerate()
    {
        let number = m.get("motor").and_then(Value::as_u64).ok_or_else(|| {
            invalid(
                path,
                format!("`coupled_motors[{i}].motor`: expected a motor number"),
            )
        })? as usize;
        let joints = m
            .get("joints")
            .and_then(Value::as_sequence)
            .ok_or_else(|| invalid(path, format!("`coupled_motors[{i}].joints`: expected a list")))?
            .iter()
            .map(|j| {
                let name = j.get("joint").and_then(Value::as_str);
                let ratio = j.get("ratio").and_then(Value::as_f64);
                match (name.and_then(|n| model.joints.iter().position(|k| k.name == n)), ratio) {
                    (Some(k), Some(r)) if r.is_finite() => Ok((k, r)),
                    _ => Err(invalid(
                        path,
                        format!(
                            "`coupled_motors[{i}].joints`: expected `joint` (a joint of the URDF; got {name:?}) and a finite `ratio`"
                        ),
                    )),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        list.push(CoupledMotor { number, joints });
    }
    if list.is_empty() {
        return Ok(layout);
    }
    let params: Vec<MotorParam> = MotorParam::ALL
        .into_iter()
        .filter(|p| has(p.name()))
        .collect();
    Ok(layout.with_coupled_motors(list, &params))
}
