//! The reference cycle an `OptimalCycle` tracker asks for: the scenario's problem with the
//! tracker's limits, solved and verified.

use soar_trajopt::Air;

use soar_guidance::{CycleObjective, CycleRequest, ReferenceCycle, ReferenceSample};

use crate::LoadedScenario;

use super::*;

/// The optimal cycle a tracking controller (`OptimalCycle`) asks for, as its reference: the
/// scenario's problem (module docs) with the tracker's floor, wingtip clearance, bank and lift
/// limits, solved and verified.
///
/// For the minimum-wind objective the cycle is the one of the scenario's wind profile scaled by
/// the least factor `k`; its path is flown in the scenario's own wind, which must be at least
/// that strong (`k ≤ 1`). The progress objectives solve at the scenario's wind (`k = 1`).
///
/// # Errors
/// Why there is no cycle to fly, in words naming the scenario field behind it: a problem the
/// optimizer refuses, a solve that did not converge, or a wind weaker than the cycle's minimum.
pub fn reference_cycle(
    loaded: &LoadedScenario,
    request: &CycleRequest,
) -> Result<ReferenceCycle, String> {
    let optimize_request = OptimizeRequest {
        objective: Some(cycle_objective(request.objective)),
        ..OptimizeRequest::default()
    };
    let mut problem = problem(loaded, &optimize_request).map_err(|e| e.to_string())?;
    apply_cycle_request(&mut problem.limits, &mut problem.aircraft, request);
    let air = problem.air.clone();
    let solution = super::solve::solve(loaded.path.as_path(), problem, &optimize_request, None)
        .map_err(|e| match e {
            OptimizeError::Problem { source, .. } => {
                format!("{source}{}", scenario_field_hint(&source))
            }
            OptimizeError::NotConverged { reason, .. } => {
                format!("the optimizer did not converge ({reason})")
            }
            OptimizeError::Scenario(e) => e.to_string(),
        })?;
    if matches!(request.objective, CycleObjective::MinWind) && solution.wind_scale > 1.0 {
        let needed = wind_needed(&loaded.scenario.wind, solution.wind_scale);
        return Err(format!(
            "the wind is below the cycle's minimum: the weakest wind with a cycle whose lowest \
             point is {} m needs {:.4} times the scenario's{needed}",
            request.lowest_altitude_m, solution.wind_scale
        ));
    }
    let density = |h: f64| match &air {
        Air::ConstantDensity { density_kg_m3 } => *density_kg_m3,
        Air::Atmosphere(model) => soar_atmosphere::Atmosphere::state(model, h).density_kg_m3,
    };
    let samples = solution
        .history
        .iter()
        .map(|s| ReferenceSample {
            t_s: s.t_s,
            height_m: -s.position_ned_m[2],
            airspeed_mps: s.airspeed_mps,
            flight_path_rad: s.flight_path_rad,
            heading_rad: s.heading_rad,
            lift_coefficient: s.lift_coefficient,
            bank_rad: s.bank_rad,
            load_factor: s.load_factor,
            density_kg_m3: density(-s.position_ned_m[2]),
        })
        .collect();
    let description = format!(
        "{} cycle: period {:.2} s, lowest point {:.2} m, wind scale {:.4}",
        solution.objective.name(),
        solution.period_s,
        solution.altitude_min_m,
        solution.wind_scale
    );
    ReferenceCycle::new(samples, solution.period_s, description).map_err(|e| e.to_string())
}
