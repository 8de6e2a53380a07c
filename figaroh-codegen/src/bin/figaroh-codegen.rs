//! `figaroh-codegen ROBOT.urdf [--config PROJECT.yaml] [--free-flyer] [--derivatives] [--controller]
//! [--base-wrench] [--x4] [--parameters RESULTS/parameters.yaml] [-o out.rs]`:
//! flags into a [`Config`], the generated module out. No logic here.

use clap::Parser;
use figaroh_codegen::{Config, MimicPolicy};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "figaroh-codegen",
    version,
    about = "Generate specialised, allocation-free Rust for a robot's regressors and kinematics"
)]
struct Cli {
    /// The robot's URDF.
    urdf: PathBuf,
    /// Project YAML: selects extra columns (identification.problem_params.has_friction,
    /// has_actuator_inertia, has_joint_offset) and frames (codegen.frames).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Put a 6-DoF free flyer under the root link.
    #[arg(long)]
    free_flyer: bool,
    /// Reject <mimic> joints instead of treating them as independent joints.
    #[arg(long)]
    reject_mimic: bool,
    /// Take an rpy angle within 1e-9 rad of a multiple of pi/2 (such as 1.57079632679)
    /// as exactly that multiple: fewer operations, and a model that differs from
    /// Pinocchio's (which keeps the angles as written) by that much.
    #[arg(long)]
    snap_right_angles: bool,
    /// Also emit the vector-Jacobian products (base_regressor_vjp,
    /// static_base_regressor_vjp, torques_vjp), by reverse mode on the traced graph.
    #[arg(long)]
    derivatives: bool,
    /// Also emit the controller functions (inverse_dynamics, gravity, nonlinear_effects,
    /// mass_matrix, coriolis_matrix, frame_jacobian) with the URDF's inertial
    /// parameters as constants.
    #[arg(long)]
    controller: bool,
    /// Also emit base_wrench_regressor: the free flyer's six regressor rows in the world
    /// frame (a force plate's model; needs --free-flyer).
    #[arg(long)]
    base_wrench: bool,
    /// Also emit regressor_nonzeros_x4 and base_regressor_x4: the regressors of four
    /// states a call (each f64 a [f64; LANES]), bitwise those of each state, run two or
    /// four states an instruction (for many states: identification records).
    #[arg(long)]
    x4: bool,
    /// Fold an identification's results (`figaroh identify`'s parameters.yaml) into the
    /// controller functions (implies --controller).
    #[arg(long)]
    parameters: Option<PathBuf>,
    /// Module name (default: the robot name).
    #[arg(long)]
    module_name: Option<String>,
    /// Maximum operations per emitted function (large robots are split).
    #[arg(long, default_value_t = 2000)]
    max_ops: usize,
    /// Output file (default: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Replace the output file if it exists.
    #[arg(long)]
    force: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut cfg = Config::new()
        .urdf(&cli.urdf)
        .free_flyer(cli.free_flyer)
        .snap_right_angles(cli.snap_right_angles)
        .max_ops_per_function(cli.max_ops)
        .mimic(if cli.reject_mimic {
            MimicPolicy::Reject
        } else {
            MimicPolicy::Independent
        });
    if let Some(c) = &cli.config {
        cfg = cfg.project_yaml(c);
    }
    if let Some(n) = &cli.module_name {
        cfg = cfg.module_name(n);
    }
    if cli.derivatives {
        cfg = cfg.derivatives(true);
    }
    cfg = cfg.controller(cli.controller);
    cfg = cfg.base_wrench(cli.base_wrench);
    cfg = cfg.x4(cli.x4);
    if let Some(p) = &cli.parameters {
        cfg = cfg.parameters(p);
    }
    let generated = match cfg.generate() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let text = generated.to_file_string();
    eprint!("{}", generated.report());
    match &cli.output {
        Some(p) => {
            if p.exists() && !cli.force {
                eprintln!(
                    "error: {}: already exists; not overwritten (pass --force to replace it)",
                    p.display()
                );
                return ExitCode::FAILURE;
            }
            if let Err(e) = std::fs::write(p, &text) {
                eprintln!("error: {}: cannot write: {e}", p.display());
                return ExitCode::FAILURE;
            }
            eprintln!("wrote {} ({} bytes)", p.display(), text.len());
        }
        None => print!("{text}"),
    }
    ExitCode::SUCCESS
}
