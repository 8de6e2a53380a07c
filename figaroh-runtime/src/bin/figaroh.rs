//! The `figaroh` command: flags in, library calls out; no logic here.

use clap::{Parser, Subcommand};
use figaroh_runtime::calibration::Overrides;
use figaroh_runtime::commands::calibrate::{calibrate_command_with, parse_solver};
use figaroh_runtime::commands::excite::{excite_command_with, excite_motion_command};
use figaroh_runtime::commands::identify::identify_command_opts;
use figaroh_runtime::commands::{
    inspect::inspect_report, load_model, regressor::regressor_report_with,
};
use figaroh_runtime::progress::Progress;
use figaroh_runtime::{output::write_new, Error};
use std::path::PathBuf;
use std::process::ExitCode;

/// `print!` through [`emit`].
macro_rules! out {
    ($($t:tt)*) => { emit(&format!($($t)*)) };
}

/// `println!` through [`emit`].
macro_rules! outln {
    ($($t:tt)*) => { emit(&(format!($($t)*) + "\n")) };
}

/// "wrote N files into DIR" of a results folder's files.
fn wrote(files: &[std::path::PathBuf]) {
    outln!(
        "wrote {} files into {}",
        files.len(),
        files
            .first()
            .and_then(|f| f.parent())
            .map_or(String::new(), |d| d.display().to_string())
    );
}

#[derive(Parser)]
#[command(
    name = "figaroh",
    version,
    about = "Dynamic identification and geometric calibration of robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct RobotArgs {
    /// The robot's URDF.
    urdf: PathBuf,
    /// Put a 6-DoF free-flyer joint (`root_joint`) under the root link.
    #[arg(long)]
    free_flyer: bool,
    /// Treat `<mimic>` joints as independent joints (as Pinocchio) instead of rejecting them.
    #[arg(long)]
    mimic_independent: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Show the kinematic tree, the bodies and the base parameters of a URDF.
    Inspect {
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Torques and joint torque regressors at given states (fixture JSON schema).
    Regressor {
        #[command(flatten)]
        robot: RobotArgs,
        /// States: `joints[].name` and `states[].q/v/a` (Pinocchio conventions).
        #[arg(long)]
        states: PathBuf,
        /// Output JSON (default: standard output).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Add the mass matrix, gravity, nonlinear effects, Coriolis matrix, forward dynamics
        /// and the last frame's LOCAL Jacobian per state.
        #[arg(long)]
        dynamics: bool,
        /// Replace the output file if it exists.
        #[arg(long)]
        force: bool,
    },
    /// Dynamic identification from a project file and a record of positions and torques (or currents).
    Identify {
        /// The project file (YAML): `robot: {urdf}` and `identification:`.
        project: PathBuf,
        /// Results folder (default: the project's `identification.output`, else
        /// `identification_results` next to the project file).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Replace results that exist.
        #[arg(long)]
        force: bool,
        /// `ols`, `wls`, `tls` or `physical`, replacing the project's `identification.solver`.
        #[arg(long, value_parser = figaroh_runtime::commands::identify::parse_solver)]
        solver: Option<figaroh_runtime::identification::SolverKind>,
        /// Treat `<mimic>` joints as independent joints (as Pinocchio), whatever the project's `robot.mimic` says.
        #[arg(long)]
        mimic_independent: bool,
    },
    /// Geometric calibration from a project file (FIGAROH's `calibration:` section).
    Calibrate {
        /// The project file (YAML): `robot: {urdf}` and `calibration:`.
        project: PathBuf,
        /// Output folder for summary.json, parameters.yaml, the calibrated URDF, plots.
        #[arg(short, long, default_value = "calibration_results")]
        output: PathBuf,
        /// The URDF, replacing the project's `robot.urdf` (FIGAROH files do not name it).
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Hold out every K-th posture (0: none), replacing the project's `holdout_every`.
        #[arg(long, value_name = "K")]
        holdout_every: Option<usize>,
        /// `lm` or `ils`, replacing the project's `solver`.
        #[arg(long, value_parser = parse_solver)]
        solver: Option<figaroh_runtime::calibration::SolverKind>,
        /// Treat `<mimic>` joints as independent joints (as Pinocchio), whatever the project's `robot.mimic` says.
        #[arg(long)]
        mimic_independent: bool,
        /// Replace output files that exist.
        #[arg(long)]
        force: bool,
    },
    /// Show what a project file is understood as (FIGAROH's unified format converted to ours).
    Config {
        /// The project file (YAML).
        project: PathBuf,
        /// Also print the resolved document in our schema.
        #[arg(long)]
        print: bool,
    },
    /// Excitation design: the experiments that make the parameters observable.
    Excite {
        #[command(subcommand)]
        what: Excite,
    },
}

#[derive(Subcommand)]
enum Excite {
    /// Optimal postures for a calibration project (its `calibration:` and `excitation:` sections).
    Postures {
        /// The project file (YAML): `robot: {urdf}`, `calibration:`, `excitation:`.
        project: PathBuf,
        /// Output folder for postures.yaml, postures.csv, summary.json and the plot.
        #[arg(short, long, default_value = "excitation_results")]
        output: PathBuf,
        /// Replace output files that exist.
        #[arg(long)]
        force: bool,
        /// A design to evaluate against the optimum: `candidate_indices: [...]` (0-based), optional `weights: [...]`.
        #[arg(long, value_name = "DESIGN.yaml")]
        evaluate: Option<PathBuf>,
    },
    /// Optimal exciting motions for an identification project (its `identification:` and `excitation.motion`).
    Motion {
        /// The project file (YAML): `robot: {urdf}`, `identification:`, `excitation: {motion: ...}`.
        project: PathBuf,
        /// Output folder for trajectory.csv, waypoints.yaml, summary.json and the plots.
        #[arg(short, long, default_value = "motion_results")]
        output: PathBuf,
        /// Replace output files that exist.
        #[arg(long)]
        force: bool,
    },
}

/// Exit status of a run that wrote its results with a warning (a design whose
/// optimality is not certified).
const EXIT_WARNING: u8 = 2;

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Inspect { robot } => {
            let model = load_model(&robot.urdf, robot.free_flyer, robot.mimic_independent)?;
            out!(
                "{}",
                inspect_report(&model, &robot.urdf.display().to_string())
            );
        }
        Command::Regressor {
            robot,
            states,
            output,
            dynamics,
            force,
        } => {
            let model = load_model(&robot.urdf, robot.free_flyer, robot.mimic_independent)?;
            let doc = regressor_report_with(&model, &states, dynamics)?;
            let text =
                serde_json::to_string_pretty(&doc).map_err(|e| Error::msg(e.to_string()))? + "\n";
            match output {
                Some(path) => write_new(&path, text.as_bytes(), force)?,
                None => out!("{text}"),
            }
        }
        Command::Identify {
            project,
            output,
            force,
            solver,
            mimic_independent,
        } => {
            if figaroh_runtime::identification::is_external_wrench_project(&project) {
                if solver.is_some() || mimic_independent {
                    return Err(Error::in_file(
                        &project,
                        "--solver and --mimic-independent are not read for a force-plate \
                         project (is_external_wrench: True): set identification.solver (ols or \
                         wls) in the project",
                    ));
                }
                let bar = BarProgress::new();
                let out = figaroh_runtime::identification::identify_wrench_command(
                    &project,
                    output.as_deref(),
                    force,
                    &bar,
                );
                bar.finish();
                let out = out?;
                out!("{}", out.report);
                wrote(&out.files);
                // A solve or a segment to look at: the documented warning status.
                return Ok(if out.summary["status"] == "solved" {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(EXIT_WARNING)
                });
            }
            let bar = BarProgress::new();
            let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
            let out = identify_command_opts(
                &project,
                output.as_deref(),
                force,
                solver,
                mimic_independent,
                threads,
                &bar,
            );
            bar.finish();
            let out = out?;
            out!("{}", out.report);
            wrote(&out.files);
        }
        Command::Calibrate {
            project,
            output,
            urdf,
            holdout_every,
            solver,
            force,
            mimic_independent,
        } => {
            let o = Overrides {
                holdout_every,
                solver,
                mimic_independent,
            };
            if figaroh_runtime::commands::calibrate::is_tpose_project(&project) {
                let out = figaroh_runtime::commands::calibrate::tpose_command(
                    &project,
                    urdf.as_deref(),
                    &output,
                    force,
                    &o,
                )?;
                out!("{}", out.result.text_report());
                wrote(&out.files);
                return Ok(if !out.result.warnings().is_empty() {
                    ExitCode::from(EXIT_WARNING)
                } else {
                    ExitCode::SUCCESS
                });
            }
            let bar = BarProgress::new();
            let out = calibrate_command_with(&project, urdf.as_deref(), &output, force, &o, &bar);
            bar.finish();
            let out = out?;
            out!("{}", out.result.text_report());
            outln!(
                "wrote {}",
                out.files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        Command::Excite {
            what:
                Excite::Postures {
                    project,
                    output,
                    force,
                    evaluate,
                },
        } => {
            let bar = BarProgress::new();
            let out =
                excite_command_with(&project, &output, force, evaluate.as_deref(), None, &bar);
            bar.finish();
            let out = out?;
            out!("{}", out.design.text_report(out.evaluated.as_ref()));
            outln!("wrote {} files into {}", out.files.len(), output.display());
            if !out.certified() {
                eprintln!(
                    "warning: the optimal weights are not certified (gap {:.3e} after the iteration cap \
                     excitation.max_iterations); the design is written, summary.json says \"not certified\"",
                    out.design.optimum.gap
                );
                return Ok(ExitCode::from(EXIT_WARNING));
            }
        }
        Command::Excite {
            what:
                Excite::Motion {
                    project,
                    output,
                    force,
                },
        } => {
            let bar = BarProgress::new();
            let out = excite_motion_command(&project, &output, force, &bar);
            bar.finish();
            let out = out?;
            out!("{}", out.design.text_report());
            match &out.random {
                Some(r) => outln!(
                    "random motion of the same shape under the same limits: log det {:.2}, condition number {:.1}",
                    r.log_det,
                    r.condition_number
                ),
                None => outln!("no feasible random motion of the same shape in 500 draws per segment"),
            }
            outln!("wrote {} files into {}", out.files.len(), output.display());
            for w in &out.design.warnings {
                eprintln!("warning: {w}");
            }
            if !out.design.feasible() {
                eprintln!(
                    "warning: the design is not feasible (summary.json: \"feasible\": false); \
                     its files are written for inspection, not to be played on the robot"
                );
                return Ok(ExitCode::from(EXIT_WARNING));
            }
        }
        Command::Config { project, print } => {
            out!(
                "{}",
                figaroh_runtime::commands::config::config_report(&project, print)?
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A progress bar on standard error (hidden when it is not a terminal).
struct BarProgress(indicatif::ProgressBar);

impl BarProgress {
    fn new() -> Self {
        let bar = indicatif::ProgressBar::new_spinner();
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        BarProgress(bar)
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Progress for BarProgress {
    fn step(&self, name: &str, total: Option<u64>) {
        match total {
            Some(n) => {
                self.0.set_length(n);
                self.0.set_position(0);
                self.0.set_style(
                    indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len}")
                        .expect("template")
                        .progress_chars("=> "),
                );
            }
            None => self
                .0
                .set_style(indicatif::ProgressStyle::default_spinner()),
        }
        self.0.set_message(name.to_string());
    }
    fn inc(&self, n: u64) {
        self.0.inc(n);
    }
}

/// Writes to standard output; a closed pipe (`figaroh regressor ... | head`) ends the
/// command quietly, as `cat` does, instead of panicking as `print!` would.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

/// The exit status of a run interrupted by Ctrl-C (SIGINT), as shells report it.
const EXIT_INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    // Ctrl-C: the results being written are removed (a run leaves either all of its
    // files or none), then the process exits with 130.
    let _ = ctrlc::set_handler(|| {
        let n = figaroh_runtime::output::abandon_staged_results();
        eprintln!(
            "interrupted{}",
            if n > 0 {
                ": the results being written were removed, nothing was changed"
            } else {
                ": nothing was written"
            }
        );
        std::process::exit(EXIT_INTERRUPTED);
    });
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
