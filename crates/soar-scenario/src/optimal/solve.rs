//! The solve: soar-trajopt's optimizer with the request's options, progress and time limit,
//! cold with continuation or warm, and the proof of a too-weak wind.

use std::path::Path;
use std::time::{Duration, Instant};

use soar_trajopt::{Objective, Optimizer, Problem, Solution, SolveOptions, TrajoptError};

use crate::LoadedScenario;

use super::*;

/// The solver settings of a request.
pub fn solve_options(request: &OptimizeRequest) -> SolveOptions {
    let defaults = SolveOptions::default();
    SolveOptions {
        initial_intervals: request
            .initial_intervals
            .unwrap_or(defaults.initial_intervals),
        ..defaults
    }
}

/// Solves the scenario's optimal cycle, cold or warm from a neighbour's optimum.
///
/// # Errors
/// [`OptimizeError::Scenario`] for a scenario the optimizer cannot take,
/// [`OptimizeError::Problem`] for an invalid or infeasible problem (naming the constraint),
/// [`OptimizeError::NotConverged`] with the last iterate.
pub fn optimize(
    loaded: &LoadedScenario,
    request: &OptimizeRequest,
    warm: Option<&Solution>,
) -> Result<Solution, OptimizeError> {
    solve(
        loaded.path.as_path(),
        problem(loaded, request)?,
        request,
        warm,
    )
}

/// An optimizer for `problem` with the request's options, progress observer and `deadline`.
pub(super) fn optimizer(
    problem: Problem,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
) -> Result<Optimizer, TrajoptError> {
    let mut optimizer = Optimizer::new(problem, solve_options(request))?;
    if let Some(deadline) = deadline {
        optimizer = optimizer.with_deadline(deadline);
    }
    if let Some(progress) = &request.progress {
        optimizer = optimizer.with_observer(progress.clone());
    }
    Ok(optimizer)
}

/// Solves `problem` (the scenario's, possibly changed), cold with continuation or warm, within
/// the request's time limit; the solution's `solve_time_s` is the whole time.
pub(super) fn solve(
    path: &Path,
    problem: Problem,
    request: &OptimizeRequest,
    warm: Option<&Solution>,
) -> Result<Solution, OptimizeError> {
    let start = Instant::now();
    let path = path.to_owned();
    let deadline = request
        .time_limit_s
        .map(|limit| start + Duration::from_secs_f64(limit));
    let optimizer =
        optimizer(problem, request, deadline).map_err(|source| OptimizeError::Problem {
            path: path.clone(),
            source,
        })?;
    // A progress cycle is periodic in airspeed at the scenario's wind: when the weakest wind
    // with any cycle under these limits is stronger, the problem has no solution, and that is
    // quicker to prove first than to find by a failed search.
    if warm.is_none()
        && matches!(optimizer.problem().objective, Objective::Progress { .. })
        && let Some(source) = too_weak_a_wind(&optimizer, request, deadline)
    {
        return Err(OptimizeError::Problem { path, source });
    }
    let solved = match warm {
        Some(previous) => optimizer.solve_from(previous),
        None => optimizer
            .solve()
            .or_else(|error| continuation(&optimizer, request, deadline, error)),
    };
    let solved = match solved {
        // Only a progress cycle (periodic in airspeed) needs the minimum wind: an energy cycle
        // may lose energy, so a weak wind does not make it infeasible.
        Err(TrajoptError::NotConverged { reason, last })
            if matches!(optimizer.problem().objective, Objective::Progress { .. }) =>
        {
            Err(too_weak_a_wind(&optimizer, request, deadline)
                .unwrap_or(TrajoptError::NotConverged { reason, last }))
        }
        other => other,
    };
    let elapsed = start.elapsed().as_secs_f64();
    match solved {
        Ok(mut solution) => {
            solution.solve_time_s = elapsed;
            Ok(solution)
        }
        Err(TrajoptError::NotConverged { reason, mut last }) => {
            last.solve_time_s = elapsed;
            Err(OptimizeError::NotConverged { path, reason, last })
        }
        Err(source) => Err(OptimizeError::Problem { path, source }),
    }
}

/// The proof that a progress problem at the scenario's wind (`k = 1`) has no cycle:
/// the minimum-wind problem of the same limits converges with `k > 1`, so every periodic cycle
/// under these limits needs a stronger wind. `None` when that solve does not converge or its
/// `k` is at most 1 (then the failure was the solver's, not the problem's).
pub(super) fn too_weak_a_wind(
    optimizer: &Optimizer,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
) -> Option<TrajoptError> {
    let mut problem = optimizer.problem().clone();
    problem.objective = Objective::MinWind;
    let min_wind = self::optimizer(problem, request, deadline).ok()?;
    let minimum = min_wind
        .solve()
        .or_else(|error| continuation(&min_wind, request, deadline, error))
        .ok()?;
    (minimum.wind_scale > 1.0).then(|| TrajoptError::Infeasible {
        constraint: "wind".to_owned(),
        reason: format!(
            "no periodic cycle under these limits at the scenario's wind: the weakest wind \
                 with one is {:.4} times as strong{} (the min-wind objective's optimum)",
            minimum.wind_scale,
            wind_needed(&optimizer.problem().wind, minimum.wind_scale)
        ),
    })
}

/// When a cold solve fails, the same problem by continuation from easier neighbours, each
/// solved cold and its optimum the warm start of the next: the lower wingtip's clearance relaxed
/// (a bank-dependent floor is the hardest constraint when the optimum rides it), then the floor
/// raised by a metre (assumed: enough to lift a cycle off a floor it grazes). Every stage is
/// listed in the solution's `stages`; all share the request's deadline. The original error
/// stands, with every stage tried, when no path converges.
pub(super) fn continuation(
    optimizer: &Optimizer,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
    error: TrajoptError,
) -> Result<Solution, TrajoptError> {
    let TrajoptError::NotConverged { reason, mut last } = error else {
        return Err(error);
    };
    let problem = optimizer.problem();
    let mut easier = Vec::new();
    if problem.limits.wingtip_clearance {
        let mut relaxed = problem.clone();
        relaxed.limits.wingtip_clearance = false;
        easier.push(("wingtip clearance relaxed", relaxed));
    }
    let mut raised = problem.clone();
    raised.limits.floor_height_m += 1.0;
    raised.limits.wingtip_clearance = false;
    easier.push(("floor raised by 1 m, wingtip clearance relaxed", raised));
    let mut stages = last.stages.clone();
    let timed_out = || deadline.is_some_and(|d| Instant::now() >= d);
    for (name, start) in easier {
        if timed_out() {
            break;
        }
        let Ok(step) = self::optimizer(start, request, deadline) else {
            continue;
        };
        let first = match step.solve() {
            Ok(first) => first,
            Err(TrajoptError::NotConverged { last: failed, .. }) => {
                stages.extend(failed.stages.iter().cloned().map(|mut s| {
                    s.name = format!("{name}: {}", s.name);
                    s
                }));
                continue;
            }
            Err(_) => continue,
        };
        stages.extend(first.stages.iter().cloned().map(|mut s| {
            s.name = format!("{name}: {}", s.name);
            s
        }));
        if timed_out() {
            break;
        }
        match optimizer.solve_from(&first) {
            Ok(mut solution) => {
                stages.extend(solution.stages.drain(..).map(|mut s| {
                    s.name = format!("the problem itself, from that optimum: {}", s.name);
                    s
                }));
                solution.iterations = stages.iter().map(|s| s.iterations).sum();
                solution.stages = stages;
                return Ok(solution);
            }
            Err(TrajoptError::NotConverged { last: failed, .. }) => {
                stages.extend(failed.stages.iter().cloned().map(|mut s| {
                    s.name = format!("the problem itself, from that optimum: {}", s.name);
                    s
                }));
            }
            Err(_) => {}
        }
    }
    last.iterations = stages.iter().map(|s| s.iterations).sum();
    last.stages = stages;
    let reason = if timed_out() {
        format!("{reason}; the time limit ended the continuation")
    } else if last.stages.len() > 1 {
        format!("{reason}; no easier neighbour led to a solution either")
    } else {
        reason
    };
    Err(TrajoptError::NotConverged { reason, last })
}
