//! The solve pipeline: validate → obvious infeasibility → initial guess (or warm start) →
//! interior point on a coarse mesh → refine by doubling until the objective changes by less
//! than the mesh tolerance → forward verification → [`Solution`].

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::error::TrajoptError;
use crate::guess::initial_guess;
use crate::model::Equations;
use crate::problem::{Objective, Problem, Turn};
use crate::solution::{MeshStep, Solution, Stage, WindReference, summarise};
use crate::solver::{self, Outcome, SolverOptions, Status};
use crate::transcription::{Collocation, Nlp, Scales};
use crate::verify::{closure_error, tolerances};

/// Mesh and solver settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolveOptions {
    /// Intervals of the first mesh (default 16).
    pub initial_intervals: usize,
    /// Most intervals the refinement may reach (default 256).
    pub max_intervals: usize,
    /// Relative change of the objective between two meshes that ends the refinement
    /// (default 1e-3 = 0.1 %).
    pub mesh_tolerance: f64,
    /// Interior-point iteration limit per mesh (default 1000).
    pub max_iterations: usize,
    /// RK4 steps per mesh interval in the forward verification (default 20).
    pub verification_steps_per_interval: usize,
    /// Scaled KKT error of convergence on each mesh (default 1e-8; [`crate::solver`]).
    pub tol: f64,
    /// Scaled KKT error accepted after 15 iterations at it, or at a limit (default 1e-6).
    pub acceptable_tol: f64,
    /// Wall-time limit of one solve, s (default none); [`Optimizer::with_deadline`] sets an
    /// instant instead.
    pub time_limit_s: Option<f64>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            initial_intervals: 16,
            max_intervals: 256,
            mesh_tolerance: 1e-3,
            max_iterations: 1000,
            verification_steps_per_interval: 20,
            tol: 1e-8,
            acceptable_tol: 1e-6,
            time_limit_s: None,
        }
    }
}

/// One interior-point iteration of a solve, as a progress display sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveProgress {
    /// Intervals of the mesh being solved.
    pub intervals: usize,
    /// Iteration on this mesh, from 1.
    pub iteration: usize,
    /// The objective in physical units ([`Solution::objective_value`]'s).
    pub objective_value: f64,
    /// Largest scaled constraint violation.
    pub violation: f64,
    /// Scaled KKT error.
    pub error: f64,
    /// Seconds since the solve started.
    pub elapsed_s: f64,
}

/// Receives every iteration of a solve (a terminal's progress line).
pub type ProgressObserver = Arc<dyn Fn(&SolveProgress) + Send + Sync>;

/// A validated problem, ready to solve (cold, or warm from a neighbour's solution).
#[derive(Clone)]
pub struct Optimizer {
    problem: Problem,
    options: SolveOptions,
    eq: Equations,
    observer: Option<ProgressObserver>,
    deadline: Option<Instant>,
}

impl std::fmt::Debug for Optimizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Optimizer")
            .field("problem", &self.problem)
            .field("options", &self.options)
            .field("observer", &self.observer.is_some())
            .field("deadline", &self.deadline)
            .finish_non_exhaustive()
    }
}

/// The first barrier weight and bound push of a warm-started mesh: the refined optimum of the
/// mesh before (or a neighbour's) is close to the answer, so the barrier starts small and
/// moves the iterate off its active bounds by little. Measured (iterations of Zhao's and
/// Sachs' solves): 1e-3: 61 and 106; 1e-4: 53 and 78; 1e-5: 46 and 75; 1e-6: 47 and 74. A warm
/// mesh that jams is solved again cold (`run`).
const WARM_MU: f64 = 1e-6;
const WARM_BOUND_PUSH: f64 = 1e-6;

/// Most intervals a mesh may have (the refinement doubles up to this).
pub const MAX_INTERVALS: usize = 512;

impl Optimizer {
    /// Validates the problem and the options and checks for obvious infeasibility.
    ///
    /// # Errors
    /// [`TrajoptError::InvalidProblem`] naming the field; [`TrajoptError::Infeasible`] naming the
    /// constraint that cannot hold.
    pub fn new(problem: Problem, options: SolveOptions) -> Result<Self, TrajoptError> {
        problem.validate()?;
        if options.initial_intervals < 4 {
            return Err(TrajoptError::invalid(
                "options.initial_intervals",
                ">= 4",
                options.initial_intervals,
            ));
        }
        if options.max_intervals > MAX_INTERVALS {
            return Err(TrajoptError::invalid(
                "options.max_intervals",
                format!("<= {MAX_INTERVALS}"),
                options.max_intervals,
            ));
        }
        if 2 * options.initial_intervals > options.max_intervals {
            return Err(TrajoptError::invalid(
                "options.initial_intervals",
                format!(
                    "<= {} (half of options.max_intervals = {}: the mesh refinement compares \
                     at least two meshes, each twice as fine as the one before)",
                    options.max_intervals / 2,
                    options.max_intervals
                ),
                options.initial_intervals,
            ));
        }
        if !(options.mesh_tolerance.is_finite() && options.mesh_tolerance > 0.0) {
            return Err(TrajoptError::invalid(
                "options.mesh_tolerance",
                "finite and > 0",
                options.mesh_tolerance,
            ));
        }
        if options.max_iterations == 0 || options.max_iterations > 100_000 {
            return Err(TrajoptError::invalid(
                "options.max_iterations",
                "in 1..=100000",
                options.max_iterations,
            ));
        }
        if options.verification_steps_per_interval == 0
            || options.verification_steps_per_interval > 10_000
        {
            return Err(TrajoptError::invalid(
                "options.verification_steps_per_interval",
                "in 1..=10000",
                options.verification_steps_per_interval,
            ));
        }
        for (field, value) in [
            ("options.tol", options.tol),
            ("options.acceptable_tol", options.acceptable_tol),
        ] {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return Err(TrajoptError::invalid(field, "in (0, 1)", value));
            }
        }
        if let Some(limit) = options.time_limit_s
            && !(limit.is_finite() && limit > 0.0)
        {
            return Err(TrajoptError::invalid(
                "options.time_limit_s",
                "finite and > 0",
                limit,
            ));
        }
        problem.check_feasible()?;
        let eq = Equations::new(&problem)?;
        Ok(Self {
            problem,
            options,
            eq,
            observer: None,
            deadline: None,
        })
    }

    /// Reports every iteration to `observer`.
    #[must_use]
    pub fn with_observer(mut self, observer: ProgressObserver) -> Self {
        self.observer = Some(observer);
        self
    }

    /// Stops at `deadline` (instead of [`SolveOptions::time_limit_s`] after the start), so
    /// that several solves can share one time limit.
    #[must_use]
    pub fn with_deadline(mut self, deadline: Instant) -> Self {
        self.deadline = Some(deadline);
        self
    }

    /// The solver settings.
    pub fn options(&self) -> &SolveOptions {
        &self.options
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Solves from the built-in initial guess.
    ///
    /// # Errors
    /// [`TrajoptError::Infeasible`] when the constraints cannot be met (naming the most violated
    /// one), [`TrajoptError::NotConverged`] with the last iterate otherwise.
    pub fn solve(&self) -> Result<Solution, TrajoptError> {
        let start = Instant::now();
        if matches!(self.problem.objective, Objective::Energy)
            && let Some(solution) = self.solve_via_min_wind_cycle(start)
        {
            return Ok(solution);
        }
        let guess = initial_guess(&self.problem, &self.eq, self.options.initial_intervals);
        let cold = self.run(guess, start, false);
        match cold {
            Err(TrajoptError::NotConverged { reason, last })
                if matches!(self.problem.objective, Objective::Progress { .. }) =>
            {
                // A progress cycle that the built-in guess does not lead to is often reached
                // from the minimum-wind cycle of the same limits (a soaring cycle, close to
                // periodic in the stronger wind).
                self.solve_via_min_wind_cycle(start)
                    .ok_or(TrajoptError::NotConverged { reason, last })
            }
            other => other,
        }
    }

    /// The energy (or progress) objective from the minimum-wind cycle of the same limits: that
    /// cycle, flown in the stronger wind `k = 1`, gains energy, so it starts the solver on the
    /// branch of soaring cycles (from the built-in guess the albatross' energy solve ended at a
    /// stationary point losing 50 J per cycle). `None` when either stage fails.
    fn solve_via_min_wind_cycle(&self, start: Instant) -> Option<Solution> {
        let mut min_wind = self.clone();
        min_wind.problem.objective = Objective::MinWind;
        let first = min_wind.solve().ok()?;
        let mut solution = self.solve_from(&first).ok()?;
        let mut stages: Vec<Stage> = first
            .stages
            .into_iter()
            .map(|mut s| {
                s.name = format!("the minimum-wind cycle of the same limits: {}", s.name);
                s
            })
            .collect();
        stages.extend(solution.stages.drain(..).map(|mut s| {
            s.name = format!("the objective itself from it: {}", s.name);
            s
        }));
        solution.iterations = stages.iter().map(|s| s.iterations).sum();
        solution.stages = stages;
        solution.solve_time_s = start.elapsed().as_secs_f64();
        Some(solution)
    }

    /// Solves from a neighbouring problem's solution (a family sweep): its trajectory,
    /// resampled onto half its final mesh, is the first iterate.
    ///
    /// # Errors
    /// As [`Optimizer::solve`].
    pub fn solve_from(&self, previous: &Solution) -> Result<Solution, TrajoptError> {
        let start = Instant::now();
        let prev = &previous.collocation;
        if prev.x.len() != prev.intervals() + 1
            || prev.u.len() != prev.x.len()
            || prev.intervals() < 4
        {
            return Err(TrajoptError::invalid(
                "previous.collocation",
                "a collocated trajectory with N + 1 nodes and N >= 4 midpoints",
                format!("{} nodes, {} midpoints", prev.x.len(), prev.intervals()),
            ));
        }
        let n = (prev.intervals() / 2).max(self.options.initial_intervals);
        let mut d = prev.resampled(&self.eq, n);
        if !matches!(self.problem.objective, Objective::MinWind) {
            d.k = 1.0;
        }
        self.run(d, start, true)
    }

    /// Why a mesh's solve ended without a solution, in the user's words.
    fn failure_reason(
        &self,
        nlp: &Nlp,
        outcome: &Outcome,
        deadline: Option<Instant>,
        start: Instant,
    ) -> String {
        let n = nlp.n;
        let worst = outcome
            .worst_row
            .and_then(|r| nlp.row_kind.get(r))
            .map_or_else(String::new, |kind| format!(" at {}", kind.name()));
        let what = match outcome.status {
            solver::Status::TimeLimit => format!(
                "time limit of {:.1} s reached",
                deadline.map_or(0.0, |d| d.saturating_duration_since(start).as_secs_f64())
            ),
            solver::Status::IterationLimit => {
                format!(
                    "iteration limit ({} iterations)",
                    self.options.max_iterations
                )
            }
            other => other.describe().to_owned(),
        };
        format!(
            "{what} on the {n}-interval mesh after {} iterations (scaled KKT error {:.2e}, \
             largest violation {:.2e}{worst})",
            outcome.iterations, outcome.error, outcome.violation
        )
    }

    fn scales(&self, d: &Collocation) -> Scales {
        let v_mean = d.x.iter().map(|x| x[3]).sum::<f64>() / d.x.len() as f64;
        let (hmin, hmax) =
            d.x.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x[2]), b.max(x[2]))
                });
        let l = (v_mean * d.period_s / std::f64::consts::TAU).max(1.0);
        let objective = match self.problem.objective {
            Objective::MinWind => d.k.max(1e-6),
            Objective::Progress { .. } => v_mean.max(1.0),
            Objective::Energy => (self.problem.aircraft.mass_kg * v_mean * v_mean).max(1.0),
        };
        Scales {
            x: [l, l, (hmax - hmin).max(1.0), v_mean.max(1.0), 1.0, 1.0],
            u: [1.0, 1.0],
            period_s: d.period_s.max(1e-3),
            k: d.k.max(1e-6),
            objective,
        }
    }

    fn objective_value(&self, d: &Collocation) -> f64 {
        let n = d.intervals();
        match self.problem.objective {
            Objective::MinWind => d.k,
            Objective::Progress { bearing_deg } => {
                let b = bearing_deg.to_radians();
                ((d.x[n][0] - d.x[0][0]) * b.cos() + (d.x[n][1] - d.x[0][1]) * b.sin()) / d.period_s
            }
            Objective::Energy => {
                0.5 * self.problem.aircraft.mass_kg * (d.x[n][3].powi(2) - d.x[0][3].powi(2))
            }
        }
    }

    /// The objective in physical units from the NLP's scaled value.
    fn physical_objective(&self, scaled: f64, scales: &Scales) -> f64 {
        match self.problem.objective {
            Objective::MinWind => scaled * scales.objective,
            Objective::Progress { .. } | Objective::Energy => -scaled * scales.objective,
        }
    }

    fn run(
        &self,
        start_guess: Collocation,
        start: Instant,
        warm: bool,
    ) -> Result<Solution, TrajoptError> {
        let scales = self.scales(&start_guess);
        let deadline = self.deadline.or_else(|| {
            self.options
                .time_limit_s
                .map(|limit| start + Duration::from_secs_f64(limit))
        });
        let mut d = start_guess;
        let mut mult: Vec<f64> = Vec::new();
        let mut meshes: Vec<MeshStep> = Vec::new();
        let mut iterations = 0;
        let mut failure: Option<String> = None;
        loop {
            let n = d.intervals();
            let nlp = Nlp::new(&self.problem, self.eq.clone(), n, scales);
            let z0 = nlp.pack(&d);
            let warm_mesh = warm || !meshes.is_empty();
            let settings = |warm_start: bool| SolverOptions {
                tol: self.options.tol,
                acceptable_tol: self.options.acceptable_tol,
                max_iterations: self.options.max_iterations,
                deadline,
                mu_init: if warm_start { WARM_MU } else { 0.1 },
                bound_push: if warm_start { WARM_BOUND_PUSH } else { 1e-2 },
                ..SolverOptions::default()
            };
            let mut report = |p: &solver::Progress| {
                if let Some(observer) = &self.observer {
                    observer(&SolveProgress {
                        intervals: n,
                        iteration: p.iteration,
                        objective_value: self.physical_objective(p.objective, &scales),
                        violation: p.violation,
                        error: p.error,
                        elapsed_s: start.elapsed().as_secs_f64(),
                    });
                }
            };
            let mut outcome = solver::solve(&nlp, &z0, &mult, &settings(warm_mesh), &mut report);
            if warm_mesh && !outcome.status.is_solution() && outcome.status != Status::TimeLimit {
                // A warm interior-point start sits close to the old active bounds and can jam
                // there; the same mesh from the same trajectory with a fresh barrier (and
                // least-squares multipliers) does not.
                iterations += outcome.iterations;
                outcome = solver::solve(&nlp, &z0, &[], &settings(false), &mut report);
            }
            iterations += outcome.iterations;
            d = nlp.unpack(&outcome.z);
            let value = self.objective_value(&d);
            let solved = outcome.status.is_solution();
            meshes.push(MeshStep {
                intervals: n,
                objective_value: value,
                iterations: outcome.iterations,
                converged: solved,
                status: outcome.status,
            });
            if !solved {
                failure = Some(self.failure_reason(&nlp, &outcome, deadline, start));
                break;
            }
            if meshes.len() >= 2 {
                let prev = meshes[meshes.len() - 2].objective_value;
                let change = (value - prev).abs() / value.abs().max(prev.abs()).max(1e-12);
                if change < self.options.mesh_tolerance {
                    break;
                }
            }
            if 2 * n > self.options.max_intervals {
                failure = Some(format!(
                    "mesh refinement reached {n} intervals without the objective settling to {}",
                    self.options.mesh_tolerance
                ));
                break;
            }
            mult = nlp.refined_multipliers(&outcome.multipliers);
            d = d.refined(&self.eq);
        }
        self.finish(d, meshes, iterations, failure, start, warm)
    }

    /// The verified [`Solution`] of the last mesh's trajectory `d`: its forward-integration
    /// closure, summary figures and stage; `NotConverged` with it when `failure` says why or
    /// the closure fails.
    fn finish(
        &self,
        d: Collocation,
        meshes: Vec<MeshStep>,
        iterations: usize,
        mut failure: Option<String>,
        start: Instant,
        warm: bool,
    ) -> Result<Solution, TrajoptError> {
        let turns = match self.problem.turn {
            Turn::Weave => 0.0,
            Turn::Loops(k) => f64::from(k),
        };
        let closure = closure_error(
            &self.problem,
            &d,
            turns,
            self.options.verification_steps_per_interval,
        );
        let (history, fig) = summarise(&self.problem, &self.eq, &d);
        let tol = tolerances(
            &self.problem,
            fig.airspeed_mean_mps,
            fig.altitude_max_m - fig.altitude_min_m,
            d.period_s,
        );
        let closure_ok = closure.within(&tol);
        if failure.is_none() && !closure_ok {
            failure = Some(format!(
                "forward integration of the optimal controls does not close the cycle within \
                 tolerance: {closure:?} (tolerance {tol:?})"
            ));
        }
        let solution = Solution {
            objective: self.problem.objective,
            objective_value: self.objective_value(&d),
            converged: failure.is_none(),
            message: failure.clone().unwrap_or_else(|| "converged".into()),
            wind_scale: d.k,
            wind_reference: WindReference::of(&self.problem.wind, d.k),
            period_s: d.period_s,
            altitude_min_m: fig.altitude_min_m,
            altitude_max_m: fig.altitude_max_m,
            airspeed_min_mps: fig.airspeed_min_mps,
            airspeed_max_mps: fig.airspeed_max_mps,
            lift_coefficient_max: fig.lift_coefficient_max,
            load_factor_max: fig.load_factor_max,
            bank_max_rad: fig.bank_max_rad,
            net_velocity_ned_mps: fig.net_velocity_ned_mps,
            net_upwind_mps: fig.net_upwind_mps,
            net_crosswind_mps: fig.net_crosswind_mps,
            energy_gain_per_cycle_j: fig.energy_gain_per_cycle_j,
            nodes: 2 * d.intervals() + 1,
            iterations,
            solve_time_s: start.elapsed().as_secs_f64(),
            stages: vec![Stage {
                name: if warm { "warm start" } else { "cold start" }.to_owned(),
                meshes: meshes.clone(),
                iterations,
                time_s: start.elapsed().as_secs_f64(),
                converged: failure.is_none(),
                message: failure.clone().unwrap_or_else(|| "converged".into()),
            }],
            closure_error: closure,
            closure_tolerance: tol,
            meshes,
            history,
            collocation: d,
        };
        match failure {
            None => Ok(solution),
            Some(reason) => Err(TrajoptError::NotConverged {
                reason,
                last: Box::new(solution),
            }),
        }
    }
}
