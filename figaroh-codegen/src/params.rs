//! Parameter layouts: which column of an identification regressor is which parameter,
//! and how it is named.
//!
//! Two orders of the 10 standard parameters of a body are in use and both are
//! supported (with tested conversions):
//! - Pinocchio's `[m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]` (the fixtures, and the
//!   order of [`crate::algo::joint_torque_regressor`]);
//! - FIGAROH's `[Ixx, Ixy, Ixz, Iyy, Iyz, Izz, mx, my, mz, m]`, followed per joint by the
//!   optional extras `Ia, fv, fs, off` (the order of FIGAROH's regressor, which decides
//!   which parameters become the readable base parameters, e.g. `Izz1 + 1.0*Ia1 + ...`).
//!
//! Rows of a regressor are always the velocity coordinates of the model (`nv`).

use crate::algo::{
    check_len, check_state, joint_torque_regressor_into, joint_torque_regressor_pass_into,
    ForwardPass, Workspace,
};
use crate::model::Model;
use crate::scalar::{Dual, Scalar};

/// One of the 10 standard inertial parameters of a body (about the joint frame origin).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StdParam {
    /// Mass.
    M,
    /// First moment `m c_x`.
    Mx,
    /// First moment `m c_y`.
    My,
    /// First moment `m c_z`.
    Mz,
    /// Rotational inertia about the origin.
    Ixx,
    /// Rotational inertia about the origin.
    Ixy,
    /// Rotational inertia about the origin.
    Iyy,
    /// Rotational inertia about the origin.
    Ixz,
    /// Rotational inertia about the origin.
    Iyz,
    /// Rotational inertia about the origin.
    Izz,
}

impl StdParam {
    /// Pinocchio order (index = position in a body's block of the standard regressor).
    pub const PINOCCHIO: [StdParam; 10] = [
        StdParam::M,
        StdParam::Mx,
        StdParam::My,
        StdParam::Mz,
        StdParam::Ixx,
        StdParam::Ixy,
        StdParam::Iyy,
        StdParam::Ixz,
        StdParam::Iyz,
        StdParam::Izz,
    ];
    /// FIGAROH order.
    pub const FIGAROH: [StdParam; 10] = [
        StdParam::Ixx,
        StdParam::Ixy,
        StdParam::Ixz,
        StdParam::Iyy,
        StdParam::Iyz,
        StdParam::Izz,
        StdParam::Mx,
        StdParam::My,
        StdParam::Mz,
        StdParam::M,
    ];

    /// Position in Pinocchio order.
    pub fn pinocchio_index(self) -> usize {
        self as usize
    }

    /// The fixtures' suffix: `m`, `mc_x`, ..., `Izz` (names are `"<joint>:<suffix>"`).
    pub fn pinocchio_name(self) -> &'static str {
        [
            "m", "mc_x", "mc_y", "mc_z", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
        ][self as usize]
    }

    /// FIGAROH's stem: `m`, `mx`, ..., `Izz` (names are `"<stem><1-based joint>"`).
    pub fn figaroh_name(self) -> &'static str {
        [
            "m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
        ][self as usize]
    }
}

/// A per-joint parameter beyond the rigid bodies (FIGAROH's extra columns).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum JointParam {
    /// Rotor / actuator inertia: column `a_j` in row `j`.
    Ia,
    /// Viscous friction: column `v_j` in row `j`.
    Fv,
    /// Coulomb friction: column `sign(v_j)` in row `j`.
    Fs,
    /// Torque offset: column `1` in row `j`.
    Off,
}

impl JointParam {
    /// FIGAROH's order of the extras.
    pub const ALL: [JointParam; 4] = [
        JointParam::Ia,
        JointParam::Fv,
        JointParam::Fs,
        JointParam::Off,
    ];

    /// FIGAROH's stem (`Ia`, `fv`, `fs`, `off`).
    pub fn name(self) -> &'static str {
        ["Ia", "fv", "fs", "off"][self as usize]
    }
}

/// A parameter of a motor that drives several joints through a coupled transmission
/// (a [`CoupledMotor`], e.g. the TX40's wrist: motor 6 turns with joints 5 and 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MotorParam {
    /// Rotor inertia (referred to the motor's own joint): the cross terms
    /// `c_r sum_{k != r} c_k a_k` in row `r`.
    Ia,
    /// Viscous friction: the cross terms `c_r sum_{k != r} c_k v_k` in row `r`.
    Fv,
    /// Coulomb friction: `c_r sign(sum_k c_k v_k)` in row `r`.
    Fs,
}

impl MotorParam {
    /// The order of the coupled-motor columns.
    pub const ALL: [MotorParam; 3] = [MotorParam::Ia, MotorParam::Fv, MotorParam::Fs];

    /// FIGAROH's stem (`Iam`, `fvm`, `fsm`; names are `"<stem><motor number>"`, e.g. `Iam6`).
    pub fn name(self) -> &'static str {
        ["Iam", "fvm", "fsm"][self as usize]
    }
}

/// A motor whose shaft turns with several joints. In the units of its own joint, its
/// velocity is `w = sum_k c_k v_k` over `joints = [(k, c_k)]` (its own joint has
/// `c = 1`; the TX40's motor 6: `w = v_5 + v_6`, from `q_motor6 = 32 (q5 + q6)`). Its
/// torque `Iam w' + fvm w + fsm sign(w)` reaches joint `r` multiplied by `c_r`.
///
/// The diagonal terms `c_r^2 Iam a_r` and `c_r^2 fvm v_r` have the shape of joint `r`'s
/// own `Ia` and `fv` columns, so (as FIGAROH) the motor's columns carry only the cross
/// terms and `Ia_r`, `fv_r` absorb the rest; the Coulomb term is not linear in the
/// velocities and stays whole.
#[derive(Clone, Debug, PartialEq)]
pub struct CoupledMotor {
    /// 1-based number used in names (`Iam6`, `fvm6`, `fsm6`).
    pub number: usize,
    /// `(joint index, c)` for every joint the motor turns with (finite ratios).
    pub joints: Vec<(usize, f64)>,
}

// The ratios are finite numbers (the runtime checks its configuration), so equality
// is an equivalence.
impl Eq for CoupledMotor {}

/// Which extras a layout has, per joint of one degree of freedom.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extras {
    /// `Ia`.
    pub actuator_inertia: bool,
    /// `fv`.
    pub viscous_friction: bool,
    /// `fs`.
    pub coulomb_friction: bool,
    /// `off`.
    pub offset: bool,
}

impl Extras {
    /// The extras of FIGAROH's `problem_params`: `has_friction` (`fv`, `fs`),
    /// `has_actuator_inertia` (`Ia`), `has_joint_offset` (`off`); a static
    /// (`is_static_regressor`, gravity-only) model keeps only the offsets, velocity and
    /// acceleration being zero.
    pub fn from_problem(
        friction: bool,
        actuator_inertia: bool,
        offset: bool,
        static_only: bool,
    ) -> Extras {
        Extras {
            actuator_inertia: actuator_inertia && !static_only,
            viscous_friction: friction && !static_only,
            coulomb_friction: friction && !static_only,
            offset,
        }
    }

    /// All four.
    pub const ALL: Extras = Extras {
        actuator_inertia: true,
        viscous_friction: true,
        coulomb_friction: true,
        offset: true,
    };

    fn selected(&self) -> impl Iterator<Item = JointParam> + '_ {
        JointParam::ALL.into_iter().filter(|p| match p {
            JointParam::Ia => self.actuator_inertia,
            JointParam::Fv => self.viscous_friction,
            JointParam::Fs => self.coulomb_friction,
            JointParam::Off => self.offset,
        })
    }
}

/// What one column of a regressor stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Column {
    /// A standard parameter of body `body` (= joint index).
    Std {
        /// The body.
        body: usize,
        /// Which parameter.
        param: StdParam,
    },
    /// An extra of joint `joint` (a joint with one degree of freedom).
    Joint {
        /// The joint.
        joint: usize,
        /// Which parameter.
        param: JointParam,
    },
    /// A parameter of coupled motor `motor` (an index into [`ParamLayout::motors`]).
    Motor {
        /// The motor.
        motor: usize,
        /// Which parameter.
        param: MotorParam,
    },
}

/// How parameters are named in reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NameStyle {
    /// `"<joint name>:m"`, `"<joint name>:mc_x"`, ..., `"<joint name>:fv"` (the fixtures').
    Pinocchio,
    /// `"m3"`, `"mx3"`, `"Izz1"`, `"fv1"` with the 1-based joint index (FIGAROH's).
    Figaroh,
}

/// The columns of a regressor, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamLayout {
    /// The columns.
    pub columns: Vec<Column>,
    /// The coupled motors that [`Column::Motor`] columns refer to (usually none).
    pub motors: Vec<CoupledMotor>,
}

impl ParamLayout {
    /// The standard parameters only, Pinocchio order (the fixtures' `param_names`).
    pub fn pinocchio(model: &Model) -> Self {
        let columns = (0..model.n_bodies())
            .flat_map(|body| StdParam::PINOCCHIO.map(|param| Column::Std { body, param }))
            .collect();
        ParamLayout {
            columns,
            motors: Vec::new(),
        }
    }

    /// FIGAROH's layout: per joint, the 10 standard parameters in FIGAROH order, then
    /// the selected extras (only for joints with one degree of freedom).
    pub fn figaroh(model: &Model, extras: Extras) -> Self {
        let mut columns = Vec::new();
        for (j, joint) in model.joints.iter().enumerate() {
            columns.extend(StdParam::FIGAROH.map(|param| Column::Std { body: j, param }));
            if joint.nv() == 1 {
                columns.extend(
                    extras
                        .selected()
                        .map(|param| Column::Joint { joint: j, param }),
                );
            }
        }
        ParamLayout {
            columns,
            motors: Vec::new(),
        }
    }

    /// This layout with `motors` appended: per motor, one column per parameter of
    /// `params` (in that order), after every other column (FIGAROH puts `Iam6`, `fvm6`,
    /// `fsm6` last).
    pub fn with_coupled_motors(mut self, motors: Vec<CoupledMotor>, params: &[MotorParam]) -> Self {
        let first = self.motors.len();
        for m in 0..motors.len() {
            self.columns
                .extend(params.iter().map(|&param| Column::Motor {
                    motor: first + m,
                    param,
                }));
        }
        self.motors.extend(motors);
        self
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// No columns.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// The name of every column.
    pub fn names(&self, model: &Model, style: NameStyle) -> Vec<String> {
        self.columns
            .iter()
            .map(|c| match (c, style) {
                (Column::Std { body, param }, NameStyle::Pinocchio) => {
                    format!("{}:{}", model.joints[*body].name, param.pinocchio_name())
                }
                (Column::Std { body, param }, NameStyle::Figaroh) => {
                    format!("{}{}", param.figaroh_name(), body + 1)
                }
                (Column::Joint { joint, param }, NameStyle::Pinocchio) => {
                    format!("{}:{}", model.joints[*joint].name, param.name())
                }
                (Column::Joint { joint, param }, NameStyle::Figaroh) => {
                    format!("{}{}", param.name(), joint + 1)
                }
                (Column::Motor { motor, param }, NameStyle::Pinocchio) => {
                    format!("motor{}:{}", self.motors[*motor].number, param.name())
                }
                (Column::Motor { motor, param }, NameStyle::Figaroh) => {
                    format!("{}{}", param.name(), self.motors[*motor].number)
                }
            })
            .collect()
    }

    /// Nominal values: the URDF's standard parameters, and `extra(joint, param)` for
    /// the extras (coupled-motor parameters get zero).
    pub fn nominal(&self, model: &Model, extra: impl Fn(usize, JointParam) -> f64) -> Vec<f64> {
        let std: Vec<[f64; 10]> = model.joints.iter().map(|j| j.body.to_params()).collect();
        self.columns
            .iter()
            .map(|c| match *c {
                Column::Std { body, param } => std[body][param.pinocchio_index()],
                Column::Joint { joint, param } => extra(joint, param),
                Column::Motor { .. } => 0.0,
            })
            .collect()
    }

    /// Converts values in this layout to the standard parameters in Pinocchio order
    /// (dim `10 * model.n_bodies()`); standard parameters absent from the layout are
    /// zero.
    ///
    /// # Arguments
    /// - `model`: the robot of the layout.
    /// - `values`: a value per column (dim `self.len()`).
    ///
    /// # Panics
    /// If `values.len() != self.len()`.
    pub fn to_pinocchio_std(&self, model: &Model, values: &[f64]) -> Vec<f64> {
        check_len(
            "ParamLayout::to_pinocchio_std",
            "values",
            values.len(),
            "layout.len()",
            self.len(),
        );
        let mut out = vec![0.0; 10 * model.n_bodies()];
        for (c, v) in self.columns.iter().zip(values) {
            if let Column::Std { body, param } = c {
                out[10 * body + param.pinocchio_index()] = *v;
            }
        }
        out
    }

    /// Values of this layout (dim `self.len()`) taken from standard parameters in
    /// Pinocchio order (extras get zero).
    ///
    /// # Arguments
    /// - `std`: standard parameters, 10 per body in Pinocchio order (dim `10 *
    ///   model.n_bodies()` for the layout's model; at least 10 per body up to the last
    ///   body the layout names).
    ///
    /// # Panics
    /// If `std` is too short for the bodies of the layout (or not 10 per body).
    pub fn from_pinocchio_std(&self, std: &[f64]) -> Vec<f64> {
        let bodies = self
            .columns
            .iter()
            .filter_map(|c| match c {
                Column::Std { body, .. } => Some(body + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        assert!(
            std.len().is_multiple_of(10) && std.len() >= 10 * bodies,
            "ParamLayout::from_pinocchio_std: std has {} values, expected 10 per body \
             and at least 10 * {bodies} (the bodies of the layout)",
            std.len()
        );
        self.columns
            .iter()
            .map(|c| match c {
                Column::Std { body, param } => std[10 * body + param.pinocchio_index()],
                Column::Joint { .. } | Column::Motor { .. } => 0.0,
            })
            .collect()
    }
}

/// Scratch space for [`regressor_into`].
#[derive(Clone, Debug)]
pub struct RegressorWorkspace<S> {
    /// The algorithms' workspace.
    pub ws: Workspace<S>,
    /// The standard regressor (`nv x 10 n_bodies`, row-major).
    pub std: Vec<S>,
    /// Standard parameters in Pinocchio order (`10 n_bodies`), for [`torques_into`].
    pub std_params: Vec<S>,
}

impl<S: Scalar> RegressorWorkspace<S> {
    /// Sized for `model`.
    pub fn new(model: &Model) -> Self {
        RegressorWorkspace {
            ws: Workspace::new(model),
            std: vec![S::zero(); model.nv * 10 * model.n_bodies()],
            std_params: vec![S::zero(); 10 * model.n_bodies()],
        }
    }
}

/// The regressor of `layout` at `q`, `v`, `a` under `gravity`.
///
/// # Arguments
/// - `model`: the robot.
/// - `layout`: the columns.
/// - `rws`: a [`RegressorWorkspace`] of `model`.
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
/// - `gravity`: the gravity acceleration in the world (m/s^2).
/// - `y`: the regressor, row-major, `model.nv` rows x `layout.len()` columns (dim
///   `model.nv * layout.len()`), fully overwritten.
///
/// # Panics
/// If `q.len() != model.nq`, `v.len()` or `a.len()` `!= model.nv`, `y.len() !=
/// model.nv * layout.len()`, or `rws` was made for another model.
#[allow(clippy::too_many_arguments)]
pub fn regressor_into<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    rws: &mut RegressorWorkspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    y: &mut [S],
) {
    regressor_pass_into(
        model,
        layout,
        rws,
        q,
        v,
        a,
        gravity,
        ForwardPass::Spatial,
        y,
    );
}

/// [`regressor_into`] with the body motions from `pass` (the same regressor, to
/// rounding; the compiler traces the base regressor with [`ForwardPass::Classical`]).
///
/// # Panics
/// As [`regressor_into`].
#[allow(clippy::too_many_arguments)]
pub fn regressor_pass_into<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    rws: &mut RegressorWorkspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    pass: ForwardPass,
    y: &mut [S],
) {
    const F: &str = "regressor_into";
    check_regressor_args(F, model, rws, q, v, a);
    let n = layout.len();
    check_len(F, "y", y.len(), "model.nv * layout.len()", model.nv * n);
    joint_torque_regressor_pass_into(model, &mut rws.ws, q, v, a, gravity, pass, &mut rws.std);
    for r in 0..model.nv {
        for (c, col) in layout.columns.iter().enumerate() {
            y[r * n + c] = entry(model, layout, &rws.std, r, *col, v, a);
        }
    }
}

/// A free flyer's six regressor rows (`rows[r * n + c]`, `r` in `fx fy fz nx ny nz`,
/// the wrench the root needs in its own frame about its origin: the first six rows of
/// [`regressor_into`] for a model whose joint 0 is the free flyer) turned, in place,
/// into the world frame about the world origin: with the root's placement `R` (from
/// the quaternion `q[3..7] = [x y z w]`, normalised) and `p = q[0..3]`, `f_w = R f`,
/// `n_w = R n + p x f_w`, column by column. A force plate measures this wrench (plus
/// the weight's, which the regressor's gravity term already holds).
///
/// # Panics
/// If `q.len() < 7` or `rows.len() != 6 n`.
pub fn root_rows_to_world<S: Scalar>(q: &[S], n: usize, rows: &mut [S]) {
    const F: &str = "root_rows_to_world";
    check_len(F, "rows", rows.len(), "6 * n", 6 * n);
    assert!(
        q.len() >= 7,
        "{F}: q has {} values, expected a free flyer's 7 first",
        q.len()
    );
    let norm = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
    let r = crate::spatial::quat_to_matrix([q[3] / norm, q[4] / norm, q[5] / norm, q[6] / norm]).0;
    let p = [q[0], q[1], q[2]];
    for c in 0..n {
        let f: [S; 3] = std::array::from_fn(|i| rows[i * n + c]);
        let m: [S; 3] = std::array::from_fn(|i| rows[(3 + i) * n + c]);
        let rot = |v: &[S; 3]| -> [S; 3] {
            std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
        };
        let fw = rot(&f);
        let rm = rot(&m);
        let pxf = [
            p[1] * fw[2] - p[2] * fw[1],
            p[2] * fw[0] - p[0] * fw[2],
            p[0] * fw[1] - p[1] * fw[0],
        ];
        for i in 0..3 {
            rows[i * n + c] = fw[i];
            rows[(3 + i) * n + c] = rm[i] + pxf[i];
        }
    }
}

/// Selected entries of the regressor of `layout` at `q`, `v`, `a`:
/// `out[k] = Y[entries[k].0][entries[k].1]` (row = velocity index, column of the
/// layout), the values [`regressor_into`] would give, without filling the whole matrix.
///
/// # Arguments
/// - `model`: the robot.
/// - `layout`: the columns.
/// - `rws`: a [`RegressorWorkspace`] of `model`.
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
/// - `gravity`: the gravity acceleration in the world (m/s^2).
/// - `entries`: `(row < model.nv, column < layout.len())` pairs, any number.
/// - `out`: the entries' values (dim `entries.len()`), overwritten.
///
/// # Panics
/// If `q.len() != model.nq`, `v.len()` or `a.len()` `!= model.nv`, `out.len() !=
/// entries.len()`, `rws` was made for another model, or an entry is out of range.
#[allow(clippy::too_many_arguments)]
pub fn regressor_entries_into<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    rws: &mut RegressorWorkspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    entries: &[(usize, usize)],
    out: &mut [S],
) {
    const F: &str = "regressor_entries_into";
    check_regressor_args(F, model, rws, q, v, a);
    check_len(F, "out", out.len(), "entries.len()", entries.len());
    joint_torque_regressor_into(model, &mut rws.ws, q, v, a, gravity, &mut rws.std);
    entries_from_standard(model, layout, &rws.std, v, a, entries, out);
}

/// Selected entries of the regressor of `layout`, as [`regressor_entries_into`], from
/// the standard joint-torque regressor `std` already computed at `(q, v, a)` (row-major,
/// `model.nv x 10 n_bodies`, Pinocchio order per body), whoever computed it: the `f64`
/// path or code generated for the robot. `v` and `a` (length `model.nv`) give the extra
/// columns (friction, rotor inertia, coupled motors).
///
/// # Panics
/// If `out.len() != entries.len()`, `std.len() != model.nv * 10 * model.n_bodies()`,
/// or `v.len()` or `a.len()` `!= model.nv`.
pub fn entries_from_standard<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    std: &[S],
    v: &[S],
    a: &[S],
    entries: &[(usize, usize)],
    out: &mut [S],
) {
    const F: &str = "entries_from_standard";
    check_len(F, "out", out.len(), "entries.len()", entries.len());
    let nstd = model.nv * 10 * model.n_bodies();
    check_len(
        F,
        "std",
        std.len(),
        "model.nv * 10 * model.n_bodies()",
        nstd,
    );
    check_len(F, "v", v.len(), "model.nv", model.nv);
    check_len(F, "a", a.len(), "model.nv", model.nv);
    for (o, &(r, c)) in out.iter_mut().zip(entries) {
        *o = entry(model, layout, std, r, layout.columns[c], v, a);
    }
}

/// The checks shared by the regressors and [`torques_into`]: the state's sizes, and
/// `rws` sized for `model`.
#[track_caller]
fn check_regressor_args<S>(
    func: &str,
    model: &Model,
    rws: &RegressorWorkspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
) {
    let nstd = 10 * model.n_bodies();
    assert!(
        rws.std.len() == model.nv * nstd && rws.std_params.len() == nstd,
        "{func}: rws holds a {}-entry regressor and {} parameters, expected model.nv * 10 * \
         model.n_bodies() = {} and 10 * model.n_bodies() = {nstd} (a RegressorWorkspace of \
         another model?)",
        rws.std.len(),
        rws.std_params.len(),
        model.nv * nstd,
    );
    check_state(func, model, q, v, a);
}

/// Entry `(r, col)` of a layout's regressor, from the standard regressor `std`.
/// Always inlined: it sits in the per-entry loops of the regressors, where a call per
/// entry doubled the time of the `f64` path.
#[inline(always)]
fn entry<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    std: &[S],
    r: usize,
    col: Column,
    v: &[S],
    a: &[S],
) -> S {
    let nstd = 10 * model.n_bodies();
    match col {
        Column::Std { body, param } => std[r * nstd + 10 * body + param.pinocchio_index()],
        Column::Joint { joint, param } => {
            let k = model.joints[joint].idx_v;
            if r != k {
                S::zero()
            } else {
                match param {
                    JointParam::Ia => a[k],
                    JointParam::Fv => v[k],
                    JointParam::Fs => v[k].sign(),
                    JointParam::Off => S::one(),
                }
            }
        }
        Column::Motor { motor, param } => motor_term(model, &layout.motors[motor], param, r, v, a),
    }
}

/// The regressor entry of a coupled-motor parameter in row `r` (see [`CoupledMotor`]).
fn motor_term<S: Scalar>(
    model: &Model,
    motor: &CoupledMotor,
    param: MotorParam,
    r: usize,
    v: &[S],
    a: &[S],
) -> S {
    let Some(&(_, c_r)) = motor
        .joints
        .iter()
        .find(|(j, _)| model.joints[*j].idx_v == r)
    else {
        return S::zero();
    };
    let sum = |x: &[S], skip_own_row: bool| {
        motor
            .joints
            .iter()
            .filter(|(j, _)| !(skip_own_row && model.joints[*j].idx_v == r))
            .fold(S::zero(), |acc, &(j, c)| {
                acc + S::from_f64(c) * x[model.joints[j].idx_v]
            })
    };
    let term = match param {
        MotorParam::Ia => sum(a, true),
        MotorParam::Fv => sum(v, true),
        MotorParam::Fs => sum(v, false).sign(),
    };
    S::from_f64(c_r) * term
}

/// Joint torques for the parameters `params` of `layout` (rigid bodies by the
/// recursive Newton-Euler algorithm, plus every extra: `Ia a + fv v + fs sign(v) + off`,
/// and the coupled motors' terms): the regressor of [`regressor_into`] times `params`.
///
/// # Arguments
/// - `model`: the robot.
/// - `layout`: the columns.
/// - `rws`: a [`RegressorWorkspace`] of `model`.
/// - `params`: a value per column of `layout` (dim `layout.len()`).
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
/// - `gravity`: the gravity acceleration in the world (m/s^2).
/// - `tau`: the joint torques (dim `model.nv`), overwritten.
///
/// # Panics
/// If `params.len() != layout.len()`, `q.len() != model.nq`, `v.len()`, `a.len()` or
/// `tau.len()` `!= model.nv`, or `rws` was made for another model.
#[allow(clippy::too_many_arguments)]
pub fn torques_into<S: Scalar>(
    model: &Model,
    layout: &ParamLayout,
    rws: &mut RegressorWorkspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    tau: &mut [S],
) {
    const F: &str = "torques_into";
    check_regressor_args(F, model, rws, q, v, a);
    check_len(F, "params", params.len(), "layout.len()", layout.len());
    check_len(F, "tau", tau.len(), "model.nv", model.nv);
    let std = &mut rws.std_params;
    std.fill(S::zero());
    for (col, p) in layout.columns.iter().zip(params) {
        if let Column::Std { body, param } = *col {
            std[10 * body + param.pinocchio_index()] = *p;
        }
    }
    crate::algo::rnea_into(model, &mut rws.ws, std, q, v, a, gravity, tau);
    // The extras: each column's regressor entry in the rows it can touch (its joint's,
    // or its motor's joints').
    for (&col, &p) in layout.columns.iter().zip(params) {
        let mut add = |r: usize| tau[r] = tau[r] + entry(model, layout, &[], r, col, v, a) * p;
        match col {
            Column::Std { .. } => {}
            Column::Joint { joint, .. } => add(model.joints[joint].idx_v),
            Column::Motor { motor, .. } => {
                for &(j, _) in &layout.motors[motor].joints {
                    add(model.joints[j].idx_v);
                }
            }
        }
    }
}

/// The state `(q, v, a)` as dual numbers seeded along coordinate `k` of `[q; v; a]`.
fn seeded(q: &[f64], v: &[f64], a: &[f64], k: usize) -> [Vec<Dual>; 3] {
    let mut i = 0;
    let mut dual = |x: &[f64]| -> Vec<Dual> {
        x.iter()
            .map(|&x| {
                i += 1;
                Dual::new(x, if i - 1 == k { 1.0 } else { 0.0 })
            })
            .collect()
    };
    [dual(q), dual(v), dual(a)]
}

/// The vector-Jacobian product of the regressor's columns `columns` (e.g. the base
/// columns): `out = d/d[q; v; a] sum_ij ybar[i][j] Y[i][columns[j]]`, length
/// `model.nq + 2 model.nv` (`[dq; dv; da]`), for the `f64` path. Forward mode with
/// [`Dual`] numbers, one pass per coordinate (the generated `*_vjp` functions of the
/// compiler use reverse mode; the two are independent). Allocates its workspace.
///
/// # Arguments
/// - `ybar`: `model.nv * columns.len()` weights, row-major (rows: velocity coordinates).
///
/// # Panics
/// On the sizes (as [`regressor_into`]), `ybar.len()`, `out.len()`, or a column index
/// outside `layout`.
#[allow(clippy::too_many_arguments)]
pub fn regressor_vjp(
    model: &Model,
    layout: &ParamLayout,
    columns: &[usize],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: [f64; 3],
    ybar: &[f64],
    out: &mut [f64],
) {
    const F: &str = "regressor_vjp";
    check_state(F, model, q, v, a);
    let (nv, n) = (model.nv, layout.len());
    check_len(
        F,
        "ybar",
        ybar.len(),
        "model.nv * columns.len()",
        nv * columns.len(),
    );
    check_len(
        F,
        "out",
        out.len(),
        "model.nq + 2 * model.nv",
        model.nq + 2 * nv,
    );
    assert!(
        columns.iter().all(|&c| c < n),
        "{F}: a column outside the layout"
    );
    let mut rws = RegressorWorkspace::<Dual>::new(model);
    let mut y = vec![Dual::default(); nv * n];
    for (k, o) in out.iter_mut().enumerate() {
        let [qd, vd, ad] = seeded(q, v, a, k);
        regressor_into(model, layout, &mut rws, &qd, &vd, &ad, gravity, &mut y);
        *o = (0..nv)
            .flat_map(|r| columns.iter().enumerate().map(move |(j, &c)| (r, j, c)))
            .map(|(r, j, c)| ybar[r * columns.len() + j] * y[r * n + c].du)
            .sum();
    }
}

/// The vector-Jacobian product of [`torques_into`]: `out = d/d[q; v; a] taubar . tau`,
/// length `model.nq + 2 model.nv`, for the `f64` path (forward mode, as
/// [`regressor_vjp`]). Allocates its workspace.
///
/// # Panics
/// On the sizes (as [`torques_into`]), `taubar.len() != model.nv`, `out.len()`.
#[allow(clippy::too_many_arguments)]
pub fn torques_vjp(
    model: &Model,
    layout: &ParamLayout,
    params: &[f64],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: [f64; 3],
    taubar: &[f64],
    out: &mut [f64],
) {
    const F: &str = "torques_vjp";
    check_state(F, model, q, v, a);
    let nv = model.nv;
    check_len(F, "params", params.len(), "layout.len()", layout.len());
    check_len(F, "taubar", taubar.len(), "model.nv", nv);
    check_len(
        F,
        "out",
        out.len(),
        "model.nq + 2 * model.nv",
        model.nq + 2 * nv,
    );
    let mut rws = RegressorWorkspace::<Dual>::new(model);
    let p: Vec<Dual> = params.iter().map(|&x| Dual::from_f64(x)).collect();
    let mut tau = vec![Dual::default(); nv];
    for (k, o) in out.iter_mut().enumerate() {
        let [qd, vd, ad] = seeded(q, v, a, k);
        torques_into(
            model, layout, &mut rws, &p, &qd, &vd, &ad, gravity, &mut tau,
        );
        *o = taubar.iter().zip(&tau).map(|(w, t)| w * t.du).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_are_permutations_of_each_other() {
        let mut f: Vec<usize> = StdParam::FIGAROH
            .iter()
            .map(|p| p.pinocchio_index())
            .collect();
        assert_eq!(f, vec![4, 5, 7, 6, 8, 9, 1, 2, 3, 0]);
        f.sort();
        assert_eq!(f, (0..10).collect::<Vec<_>>());
        assert_eq!(StdParam::Ixz.pinocchio_name(), "Ixz");
        assert_eq!(StdParam::Mx.pinocchio_name(), "mc_x");
        assert_eq!(StdParam::Mx.figaroh_name(), "mx");
    }

    #[test]
    fn coupled_motor_columns_are_figaroh_add_coupling() {
        // FIGAROH's `add_coupling` (figaroh-plus, tools/regressor.py) appends three
        // columns to the TX40 regressor: row 5 gets [a6, v6, sign(v5 + v6)], row 6 gets
        // [a5, v5, sign(v5 + v6)], every other row zeros (1-based joints).
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/urdf/tx40_mdh_modified.urdf"
        );
        let model = Model::from_urdf_file(path, &crate::LoadOptions::default()).unwrap();
        let motor = CoupledMotor {
            number: 6,
            joints: vec![(4, 1.0), (5, 1.0)],
        };
        let layout = ParamLayout::figaroh(&model, Extras::ALL)
            .with_coupled_motors(vec![motor], &MotorParam::ALL);
        let n = layout.len();
        assert_eq!(n, 6 * 14 + 3);
        let names = layout.names(&model, NameStyle::Figaroh);
        assert_eq!(&names[n - 3..], ["Iam6", "fvm6", "fsm6"]);
        let q = [0.1, -0.4, 0.3, 1.2, -0.7, 0.2];
        let v = [0.5, -0.2, 0.3, 1.0, -3.0, 0.1];
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let mut rws = RegressorWorkspace::<f64>::new(&model);
        let mut y = vec![0.0; 6 * n];
        regressor_into(
            &model,
            &layout,
            &mut rws,
            &q,
            &v,
            &a,
            crate::algo::GRAVITY,
            &mut y,
        );
        for r in 0..6 {
            let got = &y[r * n + n - 3..(r + 1) * n];
            let want = match r {
                4 => [a[5], v[5], -1.0],
                5 => [a[4], v[4], -1.0],
                _ => [0.0; 3],
            };
            assert_eq!(got, want, "row {r}");
        }
        // Selected entries are the regressor's.
        let entries: Vec<(usize, usize)> = (0..6)
            .flat_map(|r| (0..n).step_by(7).map(move |c| (r, c)))
            .collect();
        let mut e = vec![0.0; entries.len()];
        regressor_entries_into(
            &model,
            &layout,
            &mut rws,
            &q,
            &v,
            &a,
            crate::algo::GRAVITY,
            &entries,
            &mut e,
        );
        for (k, &(r, c)) in entries.iter().enumerate() {
            assert_eq!(e[k], y[r * n + c]);
        }
        // And the torques of a parameter vector are the regressor times it.
        let mut phi = layout.nominal(&model, |j, p| (j as f64 + 1.0) * (p as usize as f64 + 0.5));
        phi[n - 3..].copy_from_slice(&[0.0096, 0.616, 1.95]);
        let mut tau = vec![0.0; 6];
        torques_into(
            &model,
            &layout,
            &mut rws,
            &phi,
            &q,
            &v,
            &a,
            crate::algo::GRAVITY,
            &mut tau,
        );
        for r in 0..6 {
            let yphi: f64 = (0..n).map(|c| y[r * n + c] * phi[c]).sum();
            assert!(
                (tau[r] - yphi).abs() < 1e-9 * (1.0 + yphi.abs()),
                "row {r}: {} vs {yphi}",
                tau[r]
            );
        }
    }
}
