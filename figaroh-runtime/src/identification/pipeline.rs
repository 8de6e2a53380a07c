//! The whole identification: project -> record -> equations -> solvers -> statistics.

use super::config::{DeadBand, IdentificationConfig, SolverKind, Validation as ValidationSpec};
use super::model::IdentModel;
use super::process::{load_trajectory, Trajectory};
use super::regress::{equations, joint_blocks, Equations, JointBlocks};

/// Decimated rows left out on each side of the cut between the training and the
/// held-out part of one record.
const GUARD: usize = 5;
use crate::commands::load_model;
use crate::compiled::CompiledModel;
use crate::physical::PhysicalConfigExt;
use crate::progress::Progress;
use crate::solve::{
    Essential, EssentialOptions, Fit, JointRows, JointVariance, LsProblem, Ranking, Status,
    StopRule, TlsInput, TlsProblem, TlsSolution, TlsStatus, Validation,
};
use crate::Error;
use nalgebra::DVector;
use std::time::Instant;

/// The result of an identification.
#[derive(Clone, Debug)]
pub struct IdentificationResult {
    /// The project.
    pub config: IdentificationConfig,
    /// The model (layout, names, base parameters).
    pub model: IdentModel,
    /// Samples per joint after processing (before decimation), training part.
    pub n_samples: usize,
    /// Samples per joint after decimation.
    pub n_decimated: usize,
    /// The equations solved (rows joint-major).
    pub equations: Equations,
    /// OLS on the base parameters.
    pub ols: Fit,
    /// WLS on the base parameters (Gautier's joint variances).
    pub wls: Fit,
    /// Essential parameters, if asked for.
    pub essential: Option<Essential>,
    /// Statistics of the chosen base fit on every decimated row, the dead band's
    /// included (for an RMSE comparable to FIGAROH's); only with a dead band.
    pub all_rows_stats: Option<Validation>,
    /// Cross-validation of the chosen base fit.
    pub validation: Option<Validation>,
    /// Cross-validation of the essential fit.
    pub validation_essential: Option<Validation>,
    /// The physically consistent standard parameters: the result of `solver:
    /// physical`; for every solver, the standard parameters of the identified URDF.
    pub physical: crate::physical::PhysicalSolution,
    /// Cross-validation of the physical parameters (fitted on the training part when
    /// the held-out part comes from the same record).
    pub validation_physical: Option<Validation>,
    /// How the entropic prior's weight was chosen (`entropic_weight: auto`).
    pub physical_weight: Option<WeightSelection>,
    /// TLS (drive gains, payload) when the solver is `tls`.
    pub tls: Option<TlsSolution>,
    /// The chosen base fit's coefficient of determination per joint on the training
    /// rows, `1 - SS_res / SS_tot` about the joint's mean torque (NaN for a joint whose
    /// torque is constant there); below 0 the fit is worse than that constant.
    pub r2_per_joint: Vec<f64>,
    /// Warnings for the user.
    pub warnings: Vec<String>,
    /// Wall time of each step [s].
    pub timings: Vec<(String, f64)>,
}

/// The error of a base fit that did not solve, with the causes the record shows: the
/// joints that never move (position range below 1e-9 rad or m) and the base columns
/// that are zero on every row of the record.
fn unsolved_base_fit(
    cfg: &IdentificationConfig,
    model: &IdentModel,
    still: &[bool],
    eqs: &Equations,
    fit: &Fit,
) -> Error {
    let still: Vec<&str> = model
        .active
        .iter()
        .zip(still)
        .filter(|(_, s)| **s)
        .map(|(&j, _)| model.model.joints[j].name.as_str())
        .collect();
    let zero: Vec<&str> = (0..eqs.w.ncols())
        .filter(|&c| eqs.w.column(c).iter().all(|v| *v == 0.0))
        .map(|c| model.base_name(c))
        .collect();
    let mut causes = Vec::new();
    if !still.is_empty() {
        causes.push(format!(
            "joints that never move in the record: {}",
            still.join(", ")
        ));
    }
    if !zero.is_empty() {
        causes.push(format!(
            "base columns zero on every row: {}",
            zero.join(", ")
        ));
    }
    if causes.is_empty() {
        causes.push("the record does not excite every base parameter".into());
    }
    Error::in_file(
        &cfg.path,
        format!(
            "the base fit did not solve ({}: rank {} of {} base parameters); {}. Record a \
             motion of every joint, or leave the still joints out of active_joints; nothing \
             was written",
            super::export::status_name(fit.status),
            fit.rank,
            model.n_base(),
            causes.join("; ")
        ),
    )
}

impl IdentificationResult {
    /// The base fit of the chosen solver.
    pub fn fit(&self) -> &Fit {
        self.config.solver.pick(&self.ols, &self.wls)
    }

    /// The essential fit of the chosen solver, if any.
    pub fn essential_fit(&self) -> Option<&Fit> {
        let e = self.essential.as_ref()?;
        if self.config.solver.weighted() {
            e.wls.as_ref()
        } else {
            Some(&e.ols)
        }
    }
}

/// Runs the identification of `cfg` (threads: how many to use for the regressor), on
/// the shipped generated code when it computes the project's robot
/// ([`crate::compiled`]), else on the `f64` path.
pub fn identify(
    cfg: &IdentificationConfig,
    threads: usize,
    progress: &dyn Progress,
) -> Result<IdentificationResult, Error> {
    identify_using(cfg, threads, progress, &[])
}

/// [`identify`], with `compiled` (generated models of the caller's, e.g. from
/// `robot_model!`) tried before the shipped ones.
pub fn identify_using(
    cfg: &IdentificationConfig,
    threads: usize,
    progress: &dyn Progress,
    compiled: &[CompiledModel],
) -> Result<IdentificationResult, Error> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &str, timings: &mut Vec<(String, f64)>| {
        timings.push((name.to_string(), clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    let mut warnings = cfg.project_warnings.clone();

    progress.step("model and base parameters", None);
    let model = load_model(&cfg.urdf, false, cfg.mimic_independent)?;
    let model = IdentModel::new(model, cfg, compiled)?;
    lap("model and base parameters", &mut timings);
    let run = Run {
        cfg,
        model: &model,
        threads,
        progress,
    };

    progress.step("reading and filtering the record", None);
    let traj = load_trajectory(cfg, &model, &cfg.data)?;
    let second = match &cfg.validation {
        ValidationSpec::Data(spec) => Some(load_trajectory(cfg, &model, spec)?),
        _ => None,
    };
    lap("data loading and processing", &mut timings);

    let total = traj.n + second.as_ref().map_or(0, |v| v.n);
    progress.step("regressor and decimation (samples)", Some(total as u64));
    let dead_band = thresholds(cfg, &model)?;
    if dead_band.is_none() && cfg.model.friction && !model.static_only {
        warnings.push(
            "friction is identified without a velocity dead band (identification.processing.dead_band): \
             samples where a joint stands still bias its Coulomb friction low"
                .into(),
        );
    }
    let band = dead_band.as_deref();
    // What is read of the record after its equations, which take the trajectories
    // (their full-rate signals are freed once decimated).
    let (n_samples, still) = (traj.n, traj.still_joints(1e-9));
    let mut sets = run.equation_sets(traj, second, band)?;
    lap("regressor and decimation", &mut timings);

    let tls = run.tls(&mut sets, band, &mut warnings)?;
    if tls.is_some() {
        lap("tls", &mut timings);
    }

    progress.step("solving", None);
    let problem = run.problem(&sets.eqs)?;
    let ols = problem.ols();
    let wls = problem.wls_from(&ols, JointVariance::Gautier);
    let chosen = cfg.solver.pick(&ols, &wls);
    if chosen.status != Status::Solved {
        return Err(unsolved_base_fit(cfg, &model, &still, &sets.eqs, chosen));
    }
    lap("base fit", &mut timings);
    let r2_per_joint = r_squared(&sets.eqs, &chosen.rmse_per_joint);
    warnings.extend(poorly_fitted(&model, &r2_per_joint));
    let ess_opts = run.essential_options()?;
    let essential = match &ess_opts {
        Some(opts) => Some(
            problem
                .essential(opts)
                .map_err(|e| Error::msg(e.to_string()))?,
        ),
        None => None,
    };
    lap("essential parameters", &mut timings);

    let all_rows_stats = sets.all_rows.as_ref().and_then(|a| {
        let rows = JointRows::per_joint(&a.counts).ok()?;
        chosen.validate(&a.w, &a.tau, &rows).ok()
    });
    // The training part's problem and fits, when the held-out part comes from the same
    // record (for the validation of the base, essential and physical fits).
    let train_fits = match &sets.cv {
        Some((Some(t), _)) => {
            let p = run.problem(t)?;
            let o = p.ols();
            let w = p.wls_from(&o, JointVariance::Gautier);
            Some((p, o, w))
        }
        _ => None,
    };
    let (validation, validation_essential) = match &sets.cv {
        None => (None, None),
        Some((train, val)) => run.held_out_fits(
            train.as_ref(),
            val,
            train_fits.as_ref(),
            chosen,
            essential.as_ref(),
        )?,
    };
    lap("statistics", &mut timings);

    let (physical, validation_physical, physical_weight) = run.physical(
        &problem,
        &wls,
        sets.cv.as_ref().map(|(_, v)| v),
        train_fits.as_ref(),
        &mut warnings,
    )?;
    lap("physical standard parameters", &mut timings);
    Ok(IdentificationResult {
        config: cfg.clone(),
        n_samples,
        n_decimated: sets.n_decimated,
        equations: sets.eqs,
        ols,
        wls,
        essential,
        all_rows_stats,
        validation,
        validation_essential,
        physical,
        validation_physical,
        physical_weight,
        tls,
        r2_per_joint,
        warnings,
        timings,
        model,
    })
}

/// Per joint, `1 - n rmse^2 / sum (tau - mean)^2` over the joint's rows of `e`.
fn r_squared(e: &Equations, rmse_per_joint: &[f64]) -> Vec<f64> {
    (0..e.counts.len())
        .map(|j| {
            let t = e.tau.rows_range(e.range(j));
            let n = t.len() as f64;
            let mean = t.sum() / n;
            let ss_tot: f64 = t.iter().map(|x| (x - mean) * (x - mean)).sum();
            if ss_tot > 0.0 {
                1.0 - n * rmse_per_joint[j] * rmse_per_joint[j] / ss_tot
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// Warnings for the joints whose fit explains less than half of their torque's
/// variation (R² < 0.5; below 0 it is worse than a constant).
fn poorly_fitted(model: &IdentModel, r2: &[f64]) -> Vec<String> {
    r2.iter()
        .enumerate()
        .filter(|(_, r)| r.is_nan() || **r < 0.5)
        .map(|(j, r)| {
            let name = &model.model.joints[model.active[j]].name;
            let what = if r.is_nan() {
                "its torque is constant in the record".to_string()
            } else if *r < 0.0 {
                format!("R² {r:.2}: the fit is worse than the joint's mean torque")
            } else {
                format!("R² {r:.2}: the fit explains less than half of its torque's variation")
            };
            format!("joint {name}: {what}; its parameters are poorly determined")
        })
        .collect()
}

/// What every step of [`identify_using`] works from.
struct Run<'a> {
    cfg: &'a IdentificationConfig,
    model: &'a IdentModel,
    threads: usize,
    progress: &'a dyn Progress,
}

/// The equations of the record: all rows kept by the dead band, every decimated row
/// (only when the dead band removed some), and the cross-validation sets (training
/// equations when the held-out part comes from the same record, held-out equations).
struct EquationSets {
    eqs: Equations,
    all_rows: Option<Equations>,
    cv: Option<(Option<Equations>, Equations)>,
    n_decimated: usize,
}

/// The training part's problem and its OLS and WLS fits.
type TrainFits = (LsProblem, Fit, Fit);

impl Run<'_> {
    /// The regressor blocks of `t` (with the `extra` standard columns).
    fn blocks(&self, t: &Trajectory, what: &str, extra: &[usize]) -> Result<JointBlocks, Error> {
        joint_blocks(
            self.model,
            t,
            &self.cfg.processing.decimation,
            extra,
            self.threads,
            self.progress,
        )
        .map_err(|e| e.context(what).with_file(&self.cfg.path))
    }

    /// The equations of `b`; `held_out`: a joint may have no rows (it stands still).
    fn equations(
        &self,
        b: &JointBlocks,
        what: &str,
        band: Option<&[f64]>,
        held_out: bool,
    ) -> Result<Equations, Error> {
        equations(self.model, b, band, held_out)
            .map_err(|e| e.context(what).with_file(&self.cfg.path))
    }

    /// The least-squares problem of `e`, rows per joint.
    fn problem(&self, e: &Equations) -> Result<LsProblem, Error> {
        let rows = JointRows::per_joint(&e.counts).map_err(|e| Error::msg(e.to_string()))?;
        LsProblem::new(&e.w, &e.tau, rows)
            .map_err(|e| Error::in_file(&self.cfg.path, format!("the equations: {e}")))
    }

    /// The record's equations and the cross-validation sets.
    fn equation_sets(
        &self,
        traj: Trajectory,
        second: Option<Trajectory>,
        band: Option<&[f64]>,
    ) -> Result<EquationSets, Error> {
        let cfg = self.cfg;
        let blocks = self.blocks(&traj, "the record", &[])?;
        drop(traj);
        let eqs = self.equations(&blocks, "the record", band, false)?;
        // Every decimated row, for statistics comparable to FIGAROH's.
        let all_rows = match band {
            Some(_) => Some(self.equations(&blocks, "the record", None, false)?),
            None => None,
        };
        let cv = match &cfg.validation {
            ValidationSpec::None => None,
            ValidationSpec::Fraction(f) => {
                // The last `f` of the decimated rows, with a guard band of GUARD rows on
                // each side of the cut (the decimation filters smear a few rows across).
                let n = blocks.n;
                let cut = ((n as f64) * (1.0 - f)).round() as usize;
                if cut < GUARD + 1 || cut + GUARD + 1 > n {
                    return Err(Error::in_file(
                        &cfg.path,
                        format!("identification.validation.fraction: {f} of {n} decimated samples leaves no training or no validation row"),
                    ));
                }
                let train = self.equations(
                    &blocks.slice(0, cut - GUARD),
                    "the training part",
                    band,
                    false,
                )?;
                let val = self.equations(
                    &blocks.slice(cut + GUARD, n),
                    "the validation part",
                    band,
                    true,
                )?;
                Some((Some(train), val))
            }
            ValidationSpec::Data(_) => {
                let t2 = second.expect("loaded with the record");
                let b2 = self.blocks(&t2, "the validation data", &[])?;
                drop(t2);
                Some((
                    None,
                    self.equations(&b2, "the validation data", band, true)?,
                ))
            }
        };
        Ok(EquationSets {
            eqs,
            all_rows,
            cv,
            n_decimated: blocks.n,
        })
    }

    /// TLS (solver `tls`): drive gains from the record and the loaded record, then the
    /// torques of every set of equations corrected by them. `None` for other solvers.
    fn tls(
        &self,
        sets: &mut EquationSets,
        band: Option<&[f64]>,
        warnings: &mut Vec<String>,
    ) -> Result<Option<TlsSolution>, Error> {
        let (cfg, model) = (self.cfg, self.model);
        let (SolverKind::Tls, Some(spec), Some((mass, body))) =
            (cfg.solver, &cfg.payload_data, cfg.payload)
        else {
            return Ok(None);
        };
        let (pay, mass_col) = model
            .payload_columns(body.wrapping_sub(1))
            .ok_or_else(|| {
                Error::in_file(
                    &cfg.path,
                    format!("identification.tls_params.which_body_loaded: no body {body} (the robot has {})", model.model.n_bodies()),
                )
            })?;
        let mut extra = pay.clone();
        extra.push(mass_col);
        let lt = load_trajectory(cfg, model, spec)?;
        let lb = self.blocks(&lt, "the payload record", &extra)?;
        let le = self.equations(&lb, "the payload record", band, false)?;
        let ru = JointRows::per_joint(&sets.eqs.counts).map_err(|e| Error::msg(e.to_string()))?;
        let rl = JointRows::per_joint(&le.counts).map_err(|e| Error::msg(e.to_string()))?;
        let p = le.extra.columns(0, pay.len()).into_owned();
        let c = le.extra.column(pay.len()).into_owned();
        let input = TlsInput {
            w_unloaded: &sets.eqs.w,
            y_unloaded: &sets.eqs.tau,
            rows_unloaded: &ru,
            w_loaded: &le.w,
            y_loaded: &le.tau,
            rows_loaded: &rl,
            payload: &p,
            mass_column: &c,
            mass,
        };
        // Columns equilibrated (see `TlsProblem::equilibrated`).
        let sol = TlsProblem::new(&input)
            .map_err(|e| Error::in_file(&cfg.path, format!("tls: {e}")))?
            .equilibrated()
            .solve();
        if sol.status == TlsStatus::Solved {
            let g: Vec<f64> = sol.gains.iter().copied().collect();
            scale_torques(&mut sets.eqs, &g);
            if let Some(a) = &mut sets.all_rows {
                scale_torques(a, &g);
            }
            if let Some((t, v)) = &mut sets.cv {
                if let Some(t) = t {
                    scale_torques(t, &g);
                }
                scale_torques(v, &g);
            }
        } else {
            warnings.push(format!("TLS did not solve: {:?}", sol.status));
        }
        Ok(Some(sol))
    }

    /// The essential-parameter options (`processing.essential`), if asked for.
    fn essential_options(&self) -> Result<Option<EssentialOptions>, Error> {
        let cfg = self.cfg;
        if !cfg.processing.essential {
            return Ok(None);
        }
        let ratio = cfg.robot.ratio_essential.unwrap_or(30.0);
        let mut opts = EssentialOptions::new(StopRule::StdRatio(ratio)).map_err(|e| {
            Error::in_file(
                &cfg.path,
                format!("identification.robot_params.ratio_essential: {e}"),
            )
        })?;
        opts.ranking = if cfg.solver.weighted() {
            Ranking::Wls(JointVariance::Gautier)
        } else {
            Ranking::Ols
        };
        opts.refit_weights = true;
        Ok(Some(opts))
    }

    /// The held-out statistics of the base and essential fits: fitted on the training
    /// part when the held-out part comes from the same record, else the main fits.
    fn held_out_fits(
        &self,
        train: Option<&Equations>,
        val: &Equations,
        train_fits: Option<&TrainFits>,
        chosen: &Fit,
        essential: Option<&Essential>,
    ) -> Result<(Option<Validation>, Option<Validation>), Error> {
        let cfg = self.cfg;
        let (base_fit, ess_fit) = match (train, train_fits) {
            (Some(t), Some((p, o, w))) => {
                let b = cfg.solver.pick(o, w).clone();
                let e = match essential {
                    Some(e) => {
                        let (w, cov) = if cfg.solver.weighted() {
                            let o = p
                                .fit(
                                    &e.kept,
                                    &vec![1.0; t.counts.len()],
                                    crate::solve::Covariance::Estimated,
                                )
                                .map_err(|e| Error::msg(e.to_string()))?;
                            let w = p
                                .wls_weights(&o, JointVariance::Gautier)
                                .unwrap_or_else(|_| vec![1.0; t.counts.len()]);
                            (w, crate::solve::Covariance::FromWeights)
                        } else {
                            (
                                vec![1.0; e.ols.weights.len()],
                                crate::solve::Covariance::Estimated,
                            )
                        };
                        Some(
                            p.fit(&e.kept, &w, cov)
                                .map_err(|e| Error::msg(e.to_string()))?,
                        )
                    }
                    None => None,
                };
                (b, e)
            }
            _ => {
                let e = essential.map(|e| {
                    let wls = e.wls.as_ref().unwrap_or(&e.ols);
                    cfg.solver.pick(&e.ols, wls).clone()
                });
                (chosen.clone(), e)
            }
        };
        let of_fit = |f: &Fit| {
            (f.status == Status::Solved)
                .then(|| held_out(&f.columns, &f.phi, val))
                .flatten()
        };
        Ok((of_fit(&base_fit), ess_fit.as_ref().and_then(of_fit)))
    }

    /// Physically consistent standard parameters, from the base regressor and the WLS
    /// weights: the result of `solver: physical`, and for every solver the standard
    /// parameters of the identified URDF (one estimator, clarabel's exact LMI); with
    /// their held-out statistics under `solver: physical`.
    fn physical(
        &self,
        problem: &LsProblem,
        wls: &Fit,
        val: Option<&Equations>,
        train_fits: Option<&TrainFits>,
        warnings: &mut Vec<String>,
    ) -> Result<
        (
            crate::physical::PhysicalSolution,
            Option<Validation>,
            Option<WeightSelection>,
        ),
        Error,
    > {
        let (cfg, model) = (self.cfg, self.model);
        let opts = cfg
            .physical
            .options(
                &model.model,
                std::fs::read_to_string(&cfg.urdf).ok().as_deref(),
            )
            .map_err(|m| Error::in_file(&cfg.path, format!("identification.{m}")))?;
        let solve = |p: &LsProblem,
                     w: &Fit,
                     opts: &crate::physical::PhysicalOptions|
         -> Result<crate::physical::PhysicalSolution, Error> {
            let o = crate::physical::PhysicalOptions {
                weights: (w.status == Status::Solved).then(|| w.weights.clone()),
                ..opts.clone()
            };
            crate::physical::solve_physical_base(
                p,
                &model.base,
                &model.model,
                &model.layout,
                &model.nominal,
                &o,
            )
            .map_err(|e| Error::in_file(&cfg.path, format!("identification.physical: {e}")))
        };
        let held_of = |s: &crate::physical::PhysicalSolution, val: &Equations| {
            // The physical parameters' base values.
            let columns: Vec<usize> = (0..model.n_base()).collect();
            let phi = DVector::from_vec(model.base.base_values(s.phi.as_slice()));
            held_out(&columns, &phi, val)
        };
        let mut opts = opts;
        let mut selection = if cfg.physical.auto_weight() {
            let alpha_chosen = cfg.physical.alpha.is_none();
            let s = match val {
                Some(val) => {
                    let (p, w) = match train_fits {
                        Some((p, _, w)) => (p, w),
                        None => (problem, wls),
                    };
                    let alphas: &[f64] = if alpha_chosen {
                        &ALPHA_GRID
                    } else {
                        std::slice::from_ref(&opts.alpha)
                    };
                    let priors: Vec<(f64, f64)> = WEIGHT_GRID
                        .iter()
                        .flat_map(|&wt| alphas.iter().map(move |&a| (wt, a)))
                        .collect();
                    let base = opts.clone();
                    select_weight(
                        w,
                        val,
                        &priors,
                        alpha_chosen,
                        self.threads,
                        |weight, alpha| {
                            let o = crate::physical::PhysicalOptions {
                                prior: crate::physical::Prior::Entropic { weight },
                                alpha,
                                ..base.clone()
                            };
                            let s = solve(p, w, &o)?;
                            Ok((held_of(&s, val), s))
                        },
                    )?
                }
                None => WeightSelection::fixed(
                    "no held-out part (identification.validation): the default weight",
                    opts.alpha,
                ),
            };
            opts.prior = crate::physical::Prior::Entropic { weight: s.chosen };
            opts.alpha = s.alpha;
            Some(s)
        } else {
            None
        };
        let mut sol = solve(problem, wls, &opts)?;
        if let Some(s) = selection.as_mut() {
            // The whole record's program can be harder than the training part's: the
            // next accepted prior when it does not solve.
            for &(c, a) in s.candidates.clone().iter().skip(1) {
                if sol.status == crate::physical::PhysicalStatus::Solved {
                    break;
                }
                let o = crate::physical::PhysicalOptions {
                    prior: crate::physical::Prior::Entropic { weight: c },
                    alpha: a,
                    ..opts.clone()
                };
                let next = solve(problem, wls, &o)?;
                let h = s
                    .tried
                    .iter()
                    .find(|t| t.weight == c && t.alpha == a)
                    .map_or(f64::NAN, |t| t.held_out_rmse);
                s.rule = format!(
                    "{}; on the whole record weight {} (alpha {}) ended {:?}, so weight {c}, \
                     alpha {a} (held-out {h:.4})",
                    s.rule, s.chosen, s.alpha, sol.status
                );
                s.chosen = c;
                s.alpha = a;
                opts = o;
                sol = next;
            }
            if let Some(w) = &s.warning {
                warnings.push(w.clone());
            }
        }
        let held = match val {
            _ if cfg.solver != SolverKind::Physical => None,
            None => None,
            Some(val) => {
                // The selection fitted the chosen prior on the same part already.
                let tried = selection.as_ref().and_then(|s| {
                    s.tried
                        .iter()
                        .find(|t| t.weight == s.chosen && t.alpha == s.alpha)
                        .map(|t| t.validation.clone())
                });
                match (tried, train_fits) {
                    (Some(v), _) => v,
                    (None, Some((p, _, w))) => held_of(&solve(p, w, &opts)?, val),
                    (None, None) => held_of(&sol, val),
                }
            }
        };
        // Bodies that are not physical are listed by the export (`non_physical_bodies`).
        if !matches!(
            sol.status,
            crate::physical::PhysicalStatus::Solved | crate::physical::PhysicalStatus::AlmostSolved
        ) {
            warnings.push(format!(
                "physical solver: {:?} ({:?}); the standard parameters and the URDF's bodies \
                 are its last iterate",
                sol.status, sol.solver_status
            ));
        }
        Ok((sol, held, selection))
    }
}

/// The entropic prior's weights tried by `entropic_weight: auto`.
pub const WEIGHT_GRID: [f64; 9] = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0];

/// The pulls `alpha` of the columns of no body (friction, rotor inertias, offsets)
/// towards their nominal values tried with it, when the project does not set `alpha`
/// (the first is the default).
pub const ALPHA_GRID: [f64; 4] = [1e-4, 1.0, 1e2, 1e4];

/// How much worse than WLS's the held-out RMSE of the physical fit may be (2%).
pub const HELD_OUT_TOLERANCE: f64 = 0.02;

/// Held-out RMSEs closer than this (relative) are ties, below what a record resolves.
const TIE: f64 = 1e-3;

/// One prior tried by `entropic_weight: auto`.
#[derive(Debug, Clone)]
pub struct WeightTrial {
    /// The entropic weight.
    pub weight: f64,
    /// The pull of the other columns.
    pub alpha: f64,
    /// The physical solve's status (fitted on the training part).
    pub status: crate::physical::PhysicalStatus,
    /// Bodies plausible, of all.
    pub plausible: (usize, usize),
    /// RMSE on the held-out part (NaN without one).
    pub held_out_rmse: f64,
    /// The held-out statistics behind it (reused for the chosen prior's report).
    validation: Option<Validation>,
}

impl WeightTrial {
    /// Solved on the training part with every body plausible.
    fn good(&self) -> bool {
        self.status == crate::physical::PhysicalStatus::Solved
            && self.plausible.0 == self.plausible.1
    }
}

/// How the prior was chosen (`entropic_weight: auto`): over [`WEIGHT_GRID`] (and
/// [`ALPHA_GRID`] when the project sets no `alpha`), the physical fit on the training
/// part is *accepted* when it is `Solved`, every body is plausible and its held-out
/// RMSE is at most [`HELD_OUT_TOLERANCE`] above WLS's; of the accepted, the largest
/// weight, then the largest alpha: the strongest prior the held-out data tolerate (the
/// data decide what they can, the nominal values the rest). With none accepted, of the
/// solved fits with every body plausible (else of all solved fits) the smallest
/// held-out RMSE (ties of 0.1% to the stronger prior), with a warning.
#[derive(Debug, Clone)]
pub struct WeightSelection {
    /// The entropic weight used.
    pub chosen: f64,
    /// The pull `alpha` used.
    pub alpha: f64,
    /// Whether `alpha` was chosen too (the project sets none).
    pub alpha_chosen: bool,
    /// WLS's held-out RMSE (fitted on the same training part).
    pub wls_held_out_rmse: Option<f64>,
    /// Every prior tried.
    pub tried: Vec<WeightTrial>,
    /// What decided, in words.
    pub rule: String,
    /// Why the rule's target was not met, if it was not.
    pub warning: Option<String>,
    /// The priors the rule accepts, best first (the whole record's solve takes the
    /// first that ends `Solved`).
    candidates: Vec<(f64, f64)>,
}

impl WeightSelection {
    fn fixed(why: &str, alpha: f64) -> WeightSelection {
        let w = crate::physical::DEFAULT_ENTROPIC_WEIGHT;
        WeightSelection {
            chosen: w,
            alpha,
            alpha_chosen: false,
            wls_held_out_rmse: None,
            tried: Vec::new(),
            rule: format!("{why} {w}"),
            warning: None,
            candidates: vec![(w, alpha)],
        }
    }

    /// The selection in `summary.json`.
    pub fn summary_json(&self) -> serde_json::Value {
        use serde_json::json;
        let num = |x: f64| if x.is_finite() { json!(x) } else { json!(null) };
        json!({
            "chosen": self.chosen,
            "alpha": self.alpha,
            "alpha_chosen": self.alpha_chosen,
            "rule": self.rule,
            "wls_held_out_rmse": self.wls_held_out_rmse.map(num),
            "held_out_tolerance": HELD_OUT_TOLERANCE,
            "tried": self.tried.iter().map(|t| json!({
                "weight": t.weight,
                "alpha": t.alpha,
                "status": format!("{:?}", t.status),
                "plausible_bodies": t.plausible.0,
                "bodies": t.plausible.1,
                "held_out_rmse": num(t.held_out_rmse),
            })).collect::<Vec<_>>(),
            "warning": self.warning,
        })
    }
}

/// [`WeightSelection`] over `priors` (weight, alpha), `fit(weight, alpha)` giving the
/// physical fit on the training part and its held-out statistics, run on `threads`
/// threads; `wls` is the WLS fit on the same part.
fn select_weight(
    wls: &Fit,
    val: &Equations,
    priors: &[(f64, f64)],
    alpha_chosen: bool,
    threads: usize,
    fit: impl Fn(f64, f64) -> Result<(Option<Validation>, crate::physical::PhysicalSolution), Error>
        + Sync,
) -> Result<WeightSelection, Error> {
    let wls_rmse = (wls.status == Status::Solved)
        .then(|| held_out(&wls.columns, &wls.phi, val))
        .flatten()
        .map(|v| v.rmse)
        .filter(|r| r.is_finite());
    let trial = |&(weight, alpha): &(f64, f64)| -> Result<WeightTrial, Error> {
        let (v, s) = fit(weight, alpha)?;
        let plausible = s
            .bodies
            .iter()
            .filter(|b| b.implausible().is_none())
            .count();
        Ok(WeightTrial {
            weight,
            alpha,
            status: s.status,
            plausible: (plausible, s.bodies.len()),
            held_out_rmse: v.as_ref().map_or(f64::NAN, |v| v.rmse),
            validation: v,
        })
    };
    // Each thread takes every `threads`-th prior; the trials keep `priors`' order.
    let n = threads.clamp(1, priors.len().max(1));
    let mut slots: Vec<Option<Result<WeightTrial, Error>>> =
        (0..priors.len()).map(|_| None).collect();
    std::thread::scope(|sc| {
        let handles: Vec<_> = (0..n)
            .map(|k| {
                let trial = &trial;
                sc.spawn(move || {
                    priors
                        .iter()
                        .enumerate()
                        .skip(k)
                        .step_by(n)
                        .map(|(i, p)| (i, trial(p)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (i, t) in h.join().expect("a prior trial panicked") {
                slots[i] = Some(t);
            }
        }
    });
    let tried = slots
        .into_iter()
        .map(|t| t.expect("every prior tried"))
        .collect::<Result<Vec<_>, _>>()?;
    // Stronger prior first: larger weight, then larger alpha.
    let stronger = |a: &WeightTrial, b: &WeightTrial| {
        (b.weight, b.alpha)
            .partial_cmp(&(a.weight, a.alpha))
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    let pct = |r: f64, w: f64| 100.0 * (r / w - 1.0);
    let describe = |t: &WeightTrial| {
        if alpha_chosen {
            format!("weight {} with alpha {}", t.weight, t.alpha)
        } else {
            format!("weight {}", t.weight)
        }
    };
    let mut accepted: Vec<&WeightTrial> = match wls_rmse {
        Some(w) => tried
            .iter()
            .filter(|t| t.good() && t.held_out_rmse <= (1.0 + HELD_OUT_TOLERANCE) * w)
            .collect(),
        None => Vec::new(),
    };
    accepted.sort_by(|a, b| stronger(a, b));
    let (pick, rule, warning) = match (accepted.first(), wls_rmse) {
        (Some(t), Some(w)) => (
            (*t).clone(),
            format!(
                "{}: the strongest prior with a solved fit, every body plausible and a \
                 held-out RMSE within {}% of WLS's ({:.4} against {w:.4}, {:+.1}%)",
                describe(t),
                100.0 * HELD_OUT_TOLERANCE,
                t.held_out_rmse,
                pct(t.held_out_rmse, w)
            ),
            None,
        ),
        _ => {
            // The smallest held-out RMSE, ties to the stronger prior.
            let best = |f: &dyn Fn(&WeightTrial) -> bool| {
                let ok = || tried.iter().filter(|t| f(t) && t.held_out_rmse.is_finite());
                let min = ok().map(|t| t.held_out_rmse).fold(f64::INFINITY, f64::min);
                ok().filter(|t| t.held_out_rmse <= (1.0 + TIE) * min)
                    .min_by(|a, b| stronger(a, b))
                    .cloned()
            };
            let solved = |t: &WeightTrial| t.status == crate::physical::PhysicalStatus::Solved;
            match best(&|t| t.good()).or_else(|| best(&solved)) {
                Some(t) => {
                    let against = wls_rmse.map_or(String::new(), |w| {
                        format!(
                            " ({:.4} against WLS's {w:.4}, {:+.1}%)",
                            t.held_out_rmse,
                            pct(t.held_out_rmse, w)
                        )
                    });
                    let why = format!(
                        "no prior tried keeps the physical fit's held-out RMSE within {}% of \
                         WLS's with every body plausible: {}, the smallest held-out RMSE, ties \
                         of 0.1% to the stronger prior{against}",
                        100.0 * HELD_OUT_TOLERANCE,
                        describe(&t)
                    );
                    (t, why.clone(), Some(format!("physical prior: {why}")))
                }
                None => {
                    let (w, a) = priors[0];
                    let why = format!(
                        "no prior tried gave a solved physical fit on the training part: \
                         weight {w}, alpha {a}"
                    );
                    let t = WeightTrial {
                        weight: w,
                        alpha: a,
                        status: crate::physical::PhysicalStatus::Failed,
                        plausible: (0, 0),
                        held_out_rmse: f64::NAN,
                        validation: None,
                    };
                    (t, why.clone(), Some(format!("physical prior: {why}")))
                }
            }
        }
    };
    let mut candidates: Vec<(f64, f64)> = accepted.iter().map(|t| (t.weight, t.alpha)).collect();
    if candidates.is_empty() {
        candidates.push((pick.weight, pick.alpha));
    }
    Ok(WeightSelection {
        chosen: pick.weight,
        alpha: pick.alpha,
        alpha_chosen,
        wls_held_out_rmse: wls_rmse,
        tried,
        rule,
        warning,
        candidates,
    })
}

/// The statistics of the parameter values `phi` of columns `columns` on held-out
/// equations `e` (joints without rows get NaN).
fn held_out(columns: &[usize], phi: &DVector<f64>, e: &Equations) -> Option<Validation> {
    if e.tau.is_empty() {
        return None;
    }
    let r = residual_of(columns, phi, e);
    let est = &e.tau - &r;
    let m = e.tau.len() as f64;
    let rmse_per_joint = (0..e.counts.len())
        .map(|j| (r.rows_range(e.range(j)).norm_squared() / e.counts[j] as f64).sqrt())
        .collect();
    let (st, se) = (e.tau.sum(), est.sum());
    let cov = e.tau.dot(&est) - st * se / m;
    let vt = e.tau.norm_squared() - st * st / m;
    let ve = est.norm_squared() - se * se / m;
    Some(Validation {
        rmse: (r.norm_squared() / m).sqrt(),
        rmse_per_joint,
        correlation: cov / (vt * ve).sqrt(),
        relative_residual: r.norm() / e.tau.norm(),
    })
}

/// Multiplies the torques of joint `j`'s rows by `gains[j]`.
fn scale_torques(e: &mut Equations, gains: &[f64]) {
    for (j, g) in gains.iter().enumerate() {
        let r = e.range(j);
        e.tau.rows_range_mut(r).iter_mut().for_each(|x| *x *= g);
    }
}

/// The per-joint dead band of `cfg`, if any.
fn thresholds(cfg: &IdentificationConfig, model: &IdentModel) -> Result<Option<Vec<f64>>, Error> {
    let n = model.active.len();
    Ok(match &cfg.processing.dead_band {
        None => None,
        Some(DeadBand::All(t)) => Some(vec![*t; n]),
        Some(DeadBand::PerJoint(t)) => {
            if t.len() != n {
                return Err(Error::in_file(
                    &cfg.path,
                    format!(
                        "identification.processing.dead_band: {} values for {n} joints",
                        t.len()
                    ),
                ));
            }
            Some(t.clone())
        }
        Some(DeadBand::FromDqLimDef) => {
            let d = cfg.robot.dq_lim_def.as_ref().expect("checked when loading");
            Some(if d.len() == 1 {
                vec![d[0]; n]
            } else {
                d.clone()
            })
        }
    })
}

/// `tau - W phi` of a fit (on its columns), for plots.
#[cfg(feature = "plots")]
pub(crate) fn residual(fit: &Fit, e: &Equations) -> DVector<f64> {
    residual_of(&fit.columns, &fit.phi, e)
}

/// `tau - W phi` for the values `phi` of columns `columns`.
fn residual_of(columns: &[usize], phi: &DVector<f64>, e: &Equations) -> DVector<f64> {
    let mut est = DVector::zeros(e.tau.len());
    for (&c, &x) in columns.iter().zip(phi.iter()) {
        est.axpy(x, &e.w.column(c), 1.0);
    }
    &e.tau - est
}
