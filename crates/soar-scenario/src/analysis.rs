//! Cycle detection and run statistics.
//!
//! **Cycles.** A dynamic-soaring cycle is one climb–turn–dive–turn sequence. Where the controller
//! counts cycles (the cycle controller increments its counter at the start of each windward
//! climb), a cycle is a maximal run of samples with the same counter value, and only cycles whose
//! start and end were both observed count as complete. Without a counter, cycles are delimited by
//! the altitude minima of the trajectory: a minimum counts when the altitude rises by at least a
//! quarter of the run's altitude range on both sides of it before the next one (a prominence test,
//! so that small oscillations do not split a cycle).
//!
//! **Sustained.** A run is *sustained* when it reached its full duration without a physical end
//! event, completed at least four cycles, and over the second half of its cycles the air-relative
//! energy did not fall: the energy at the end of the last complete cycle is not below the energy at
//! the end of the middle one (index `(n − 1)/2` of `n`) by more than `margin_fraction` of the
//! latter. The first half is excluded because it carries the start's transient — the initial
//! condition, a powered phase, the controller settling onto its cycle — after which a closed-loop
//! cycle settles where the shear's gain balances the drag (the thesis, §4.1.1: "after the first
//! three cycles, the entire system attains energy neutrality"). A run that still loses energy in
//! its second half is not sustained, however slowly it loses it. An inverse-mode run whose
//! schedule needed a lift coefficient beyond the polar (flagged, `stop.lift_limit: Flag`) is not
//! sustained either: the airframe cannot fly it. `summary.json`'s `sustained_reason` names the
//! first criterion that failed, or what held.

use serde::Serialize;

use crate::RunResult;
use crate::output::TrajectorySample;
use crate::runner::Flown;
use crate::schema::Scenario;
use crate::summary::{EndReason, LiftLimitExceedance, RunSummary};

/// One complete cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleSummary {
    /// 1-based number of the cycle in the run.
    pub index: usize,
    /// Time the cycle starts, s.
    pub start_s: f64,
    /// Duration, s.
    pub period_s: f64,
    /// Lowest height above ground, m.
    pub altitude_min_m: f64,
    /// Lowest height of the lower wingtip above ground, m: `h − (b/2)·|sin φ·cos θ|` with the
    /// airframe's reference span `b` (the geometry of the wingtip-contact stop).
    pub wingtip_min_m: f64,
    /// Greatest height above ground, m.
    pub altitude_max_m: f64,
    /// Lowest airspeed, m/s.
    pub airspeed_min_mps: f64,
    /// Greatest airspeed, m/s.
    pub airspeed_max_mps: f64,
    /// Air-relative energy at the start, J.
    pub energy_air_start_j: f64,
    /// Air-relative energy at the end, J.
    pub energy_air_end_j: f64,
    /// Greatest air-relative kinetic energy ½·m·V_air² in the cycle, J.
    pub kinetic_energy_air_max_j: f64,
}

/// Splits a trajectory into complete cycles. `cycle_counter[i]` is the controller's cycle count at
/// sample `i`, when the controller keeps one. `mass_kg` converts airspeed to kinetic energy, and
/// `half_span_m` puts the wingtips at `±b/2` on the body y axis.
pub fn detect_cycles(
    samples: &[TrajectorySample],
    cycle_counter: Option<&[u64]>,
    mass_kg: f64,
    half_span_m: f64,
) -> Vec<CycleSummary> {
    let boundaries = match cycle_counter {
        Some(counter) if counter.len() == samples.len() && counter.iter().any(|&c| c > 0) => {
            counter_boundaries(counter)
        }
        _ => altitude_minima(samples),
    };
    boundaries
        .windows(2)
        .enumerate()
        .map(|(n, pair)| summarize(&samples[pair[0]..=pair[1]], n + 1, (mass_kg, half_span_m)))
        .collect()
}

/// Indices where the counter changes value (the first sample of each new count), excluding the
/// very first sample: a cycle that was under way when the record started is incomplete.
fn counter_boundaries(counter: &[u64]) -> Vec<usize> {
    (1..counter.len())
        .filter(|&i| counter[i] != counter[i - 1] && counter[i] > 0)
        .collect()
}

fn altitude_minima(samples: &[TrajectorySample]) -> Vec<usize> {
    if samples.len() < 3 {
        return Vec::new();
    }
    let (low, high) = samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |acc, s| {
            (acc.0.min(s.altitude_m), acc.1.max(s.altitude_m))
        });
    let prominence = 0.25 * (high - low);
    if prominence.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Vec::new();
    }
    // Hysteresis walk: track the lowest point since the last confirmed peak; confirm it as a
    // minimum once the altitude has risen `prominence` above it, and confirm a peak once it has
    // fallen `prominence` below the highest point since that minimum.
    let mut minima = Vec::new();
    let mut seeking_minimum = true;
    let mut extreme_index = 0;
    // Only a minimum preceded by a descent of at least `prominence` counts, so start as though
    // the run began at its first sample's height and must first fall.
    let mut reference = samples[0].altitude_m;
    let mut descended = false;
    for (i, s) in samples.iter().enumerate() {
        let h = s.altitude_m;
        if seeking_minimum {
            if h < samples[extreme_index].altitude_m || i == 0 {
                extreme_index = i;
            }
            if reference - samples[extreme_index].altitude_m >= prominence {
                descended = true;
            }
            if h - samples[extreme_index].altitude_m >= prominence {
                if descended {
                    minima.push(extreme_index);
                }
                seeking_minimum = false;
                extreme_index = i;
            }
        } else {
            if h > samples[extreme_index].altitude_m {
                extreme_index = i;
            }
            if samples[extreme_index].altitude_m - h >= prominence {
                seeking_minimum = true;
                reference = samples[extreme_index].altitude_m;
                descended = true;
                extreme_index = i;
            }
        }
    }
    minima
}

fn summarize(
    slice: &[TrajectorySample],
    index: usize,
    (mass_kg, half_span_m): (f64, f64),
) -> CycleSummary {
    let first = &slice[0];
    let last = &slice[slice.len() - 1];
    let fold = |f: fn(&TrajectorySample) -> f64| {
        slice
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |acc, s| {
                (acc.0.min(f(s)), acc.1.max(f(s)))
            })
    };
    let (altitude_min_m, altitude_max_m) = fold(|s| s.altitude_m);
    let wingtip_min_m = slice
        .iter()
        .map(|s| wingtip_height_m(s, half_span_m))
        .fold(f64::INFINITY, f64::min);
    let (airspeed_min_mps, airspeed_max_mps) = fold(|s| s.airspeed_mps);
    CycleSummary {
        index,
        start_s: first.t_s,
        period_s: last.t_s - first.t_s,
        altitude_min_m,
        wingtip_min_m,
        altitude_max_m,
        airspeed_min_mps,
        airspeed_max_mps,
        energy_air_start_j: first.energy_air_j,
        energy_air_end_j: last.energy_air_j,
        kinetic_energy_air_max_j: 0.5 * mass_kg * airspeed_max_mps * airspeed_max_mps,
    }
}

/// Height of the lower wingtip above ground, m: the wingtip sits at body y = ±b/2, its height
/// below the CG is (b/2)·|sin φ·cos θ| (row 3 of the body-to-NED rotation, 3-2-1 Euler angles).
pub fn wingtip_height_m(sample: &TrajectorySample, half_span_m: f64) -> f64 {
    let (roll, pitch) = (sample.roll_deg.to_radians(), sample.pitch_deg.to_radians());
    sample.altitude_m - half_span_m * (roll.sin() * pitch.cos()).abs()
}

/// Whether the cycles show sustained soaring (see the module docs).
pub fn is_sustained(
    cycles: &[CycleSummary],
    ran_full_duration: bool,
    margin_fraction: f64,
) -> bool {
    energy_verdict(cycles, margin_fraction).is_ok() && ran_full_duration
}

/// The cycle criteria of *sustained* (at least four complete cycles; the last cycle's end energy
/// within `margin_fraction` below the middle one's): `Ok` says what held, `Err` which failed and
/// by how much.
pub fn energy_verdict(cycles: &[CycleSummary], margin_fraction: f64) -> Result<String, String> {
    let n = cycles.len();
    if n < 4 {
        return Err(format!(
            "{n} complete cycle{}, at least 4 needed",
            if n == 1 { "" } else { "s" }
        ));
    }
    let middle = (n - 1) / 2;
    let middle_end = cycles[middle].energy_air_end_j;
    let last_end = cycles[n - 1].energy_air_end_j;
    let change_j = last_end - middle_end;
    let percent = 100.0 * change_j / middle_end.abs().max(f64::MIN_POSITIVE);
    let allowed = 100.0 * margin_fraction;
    let comparison = format!(
        "the last of {n} cycles ends {} J ({} %) from the end of cycle {} (the middle one)",
        signed(change_j, 0),
        signed(percent, 1),
        middle + 1
    );
    if last_end >= middle_end - margin_fraction * middle_end.abs() {
        Ok(format!("{comparison}, within the −{allowed:.0} % allowed"))
    } else {
        Err(format!(
            "{comparison}: it loses energy in its second half, more than the {allowed:.0} % allowed"
        ))
    }
}

/// `value` with its sign and `decimals` decimals, a value that rounds to zero as `+0` (not `-0`).
fn signed(value: f64, decimals: usize) -> String {
    let text = format!("{value:+.decimals$}");
    if text[1..].chars().all(|c| c == '0' || c == '.') {
        format!("{:+.decimals$}", 0.0)
    } else {
        text
    }
}

/// `sustained` and its reason (module docs): the run's end, an inverse-mode lift limit flagged,
/// then the cycle criteria, the first that fails named.
fn sustained_verdict(
    end: &EndReason,
    lift_flag: Option<&LiftLimitExceedance>,
    cycles: &[CycleSummary],
) -> (bool, String) {
    if !end.is_completed() {
        return (
            false,
            format!("the run did not fly its full duration: {}", end.describe()),
        );
    }
    if let Some(flag) = lift_flag {
        return (
            false,
            format!(
                "the schedule needs CL {:.2}, beyond the polar's {:.2}, at t = {:.2} s",
                flag.lift_coefficient, flag.limit, flag.time_s
            ),
        );
    }
    match energy_verdict(cycles, SUSTAINED_MARGIN) {
        Ok(reason) => (true, reason),
        Err(reason) => (false, reason),
    }
}

/// Where the aircraft went, and how fast on average.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Travel {
    /// Length of the horizontal ground track, m.
    pub distance_travelled_m: f64,
    /// Straight-line horizontal displacement from start to end, m.
    pub net_displacement_m: f64,
    /// Mean velocity over the Earth (displacement / time), NED, m/s.
    pub net_velocity_ned_mps: [f64; 3],
    /// Component of the mean velocity against the mean wind (positive: upwind), m/s; `None` in
    /// still air.
    pub net_upwind_mps: Option<f64>,
    /// Component of the mean velocity to the right of the downwind direction, m/s; `None` in
    /// still air.
    pub net_crosswind_mps: Option<f64>,
}

/// Travel statistics over `samples` (the whole run, or the complete cycles).
pub fn travel(samples: &[TrajectorySample]) -> Travel {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Travel {
            distance_travelled_m: 0.0,
            net_displacement_m: 0.0,
            net_velocity_ned_mps: [0.0; 3],
            net_upwind_mps: None,
            net_crosswind_mps: None,
        };
    };
    let distance_travelled_m = samples
        .windows(2)
        .map(|w| (w[1].north_m - w[0].north_m).hypot(w[1].east_m - w[0].east_m))
        .sum();
    let dn = last.north_m - first.north_m;
    let de = last.east_m - first.east_m;
    let dd = -(last.altitude_m - first.altitude_m);
    let duration = last.t_s - first.t_s;
    let velocity = if duration > 0.0 {
        [dn / duration, de / duration, dd / duration]
    } else {
        [0.0; 3]
    };
    let count = samples.len() as f64;
    let wind_n = samples.iter().map(|s| s.wind_n_mps).sum::<f64>() / count;
    let wind_e = samples.iter().map(|s| s.wind_e_mps).sum::<f64>() / count;
    let wind_speed = wind_n.hypot(wind_e);
    let (net_upwind_mps, net_crosswind_mps) = if wind_speed > 1e-9 {
        let (down_n, down_e) = (wind_n / wind_speed, wind_e / wind_speed);
        // Right of downwind: rotate the downwind unit vector by +90° (clockwise seen from above).
        let (right_n, right_e) = (-down_e, down_n);
        (
            Some(-(velocity[0] * down_n + velocity[1] * down_e)),
            Some(velocity[0] * right_n + velocity[1] * right_e),
        )
    } else {
        (None, None)
    };
    Travel {
        distance_travelled_m,
        net_displacement_m: dn.hypot(de),
        net_velocity_ned_mps: velocity,
        net_upwind_mps,
        net_crosswind_mps,
    }
}

/// Fraction of the first cycle's end energy the last may lose and still count as sustained
/// (assumed: 2 % absorbs the cycle-to-cycle scatter of a closed-loop controller, far below the
/// ~20 % gain and the steady losses the thesis reports).
const SUSTAINED_MARGIN: f64 = 0.02;

/// The run's summary (`summary.json`) from what the runner recorded.
pub(crate) fn summarise(
    scenario: &Scenario,
    model: &str,
    flown: Flown,
    (mass_kg, half_span_m): (f64, f64),
) -> RunResult {
    let counter = flown.cycle_counter.iter().any(|&c| c > 0);
    let cycles = detect_cycles(
        &flown.samples,
        Some(&flown.cycle_counter),
        mass_kg,
        half_span_m,
    );
    let (sustained, sustained_reason) = sustained_verdict(
        &flown.end_reason,
        flown.lift_limit_exceeded.as_ref(),
        &cycles,
    );
    let energy_gain_per_cycle_j = (!cycles.is_empty()).then(|| {
        cycles
            .iter()
            .map(|c| c.energy_air_end_j - c.energy_air_start_j)
            .sum::<f64>()
            / cycles.len() as f64
    });
    let mean_period_s = (!cycles.is_empty())
        .then(|| cycles.iter().map(|c| c.period_s).sum::<f64>() / cycles.len() as f64);
    let travelled = travel(&flown.samples);
    let summary = RunSummary {
        scenario: scenario.name.clone(),
        model: model.to_owned(),
        end_reason: flown.end_reason,
        sim_time_s: flown.sim_time_s,
        steps: flown.steps,
        wall_time_s: flown.wall_time_s,
        steps_per_second: flown.steps as f64 / flown.wall_time_s.max(1e-9),
        realtime_factor: flown.sim_time_s / flown.wall_time_s.max(1e-9),
        cycle_detection: if counter {
            "controller"
        } else {
            "altitude_minima"
        }
        .to_owned(),
        cycles,
        sustained,
        sustained_reason,
        energy_gain_per_cycle_j,
        mean_period_s,
        kinetic_energy_air_max_j: flown.kinetic_energy_air_max_j,
        kinetic_energy_inertial_max_j: flown.kinetic_energy_inertial_max_j,
        distance_travelled_m: travelled.distance_travelled_m,
        net_velocity_ned_mps: travelled.net_velocity_ned_mps,
        net_upwind_mps: travelled.net_upwind_mps,
        net_crosswind_mps: travelled.net_crosswind_mps,
        max_load_factor: flown.max_load_factor,
        lift_coefficient_max: flown.lift_coefficient_max,
        altitude_min_m: flown.altitude_min_m,
        lift_limit_exceeded: flown.lift_limit_exceeded,
        energy_air_initial_j: flown.initial_snapshot.energy.air_relative_j,
        energy_air_final_j: flown.final_snapshot.energy.air_relative_j,
        energy_inertial_initial_j: flown.initial_snapshot.energy.inertial_j,
        energy_inertial_final_j: flown.final_snapshot.energy.inertial_j,
    };
    RunResult {
        summary,
        trajectory: flown.samples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(
        t_s: f64,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
        energy: f64,
    ) -> TrajectorySample {
        TrajectorySample {
            t_s,
            north_m,
            east_m,
            altitude_m,
            vn_mps: 0.0,
            ve_mps: 0.0,
            vd_mps: 0.0,
            airspeed_mps: 20.0 + altitude_m / 10.0,
            groundspeed_mps: 0.0,
            alpha_deg: 0.0,
            beta_deg: 0.0,
            roll_deg: 0.0,
            pitch_deg: 0.0,
            heading_deg: 0.0,
            p_dps: 0.0,
            q_dps: 0.0,
            r_dps: 0.0,
            wind_n_mps: 0.0,
            wind_e_mps: 10.0,
            wind_d_mps: 0.0,
            energy_air_j: energy,
            energy_inertial_j: energy,
            load_factor: 1.0,
            lift_coefficient: 0.0,
            bank_deg: 0.0,
            elevator_deg: 0.0,
            aileron_deg: 0.0,
            rudder_deg: 0.0,
            throttle: 0.0,
            phase: String::new(),
        }
    }

    /// A sinusoidal altitude history with period 15 s over 100 s: six complete minima-to-minima
    /// cycles fit (minima at 11.25 + 15·k s).
    fn sinusoid() -> Vec<TrajectorySample> {
        (0..=1000)
            .map(|i| {
                let t = i as f64 * 0.1;
                let h = 40.0 + 35.0 * (2.0 * std::f64::consts::PI * t / 15.0).sin();
                sample(t, t, 0.0, h, 1000.0)
            })
            .collect()
    }

    #[test]
    fn altitude_minima_give_the_period_of_a_sinusoid() {
        let cycles = detect_cycles(&sinusoid(), None, 1.0, 0.0);
        assert_eq!(cycles.len(), 5, "{cycles:?}");
        for c in &cycles {
            assert!((c.period_s - 15.0).abs() < 0.11, "period {}", c.period_s);
            assert!((c.altitude_min_m - 5.0).abs() < 0.01);
            assert!((c.altitude_max_m - 75.0).abs() < 0.01);
        }
        assert!((cycles[0].start_s - 11.2).abs() < 0.11);
    }

    #[test]
    fn controller_counter_delimits_complete_cycles_only() {
        let samples = sinusoid();
        // Counter: 0 until 5 s, then increments every 20 s; the last cycle is cut off by the end.
        let counter: Vec<u64> = samples
            .iter()
            .map(|s| {
                if s.t_s < 5.0 {
                    0
                } else {
                    1 + ((s.t_s - 5.0) / 20.0) as u64
                }
            })
            .collect();
        let cycles = detect_cycles(&samples, Some(&counter), 1.0, 0.0);
        assert_eq!(cycles.len(), 4);
        assert!((cycles[0].start_s - 5.0).abs() < 1e-9);
        assert!((cycles[0].period_s - 20.0).abs() < 1e-9);
    }

    /// The lower wingtip of a 4-m span banked 30° (pitch 0) is 1 m below the CG, and pitched up
    /// 60° as well, 0.5 m; each cycle's lowest wingtip is that below its lowest CG when the bank
    /// is constant.
    #[test]
    fn the_wingtip_sits_half_a_span_times_sin_roll_cos_pitch_below_the_cg() {
        let mut sample = sinusoid()[0].clone();
        sample.altitude_m = 10.0;
        sample.roll_deg = -30.0;
        sample.pitch_deg = 0.0;
        assert!((wingtip_height_m(&sample, 2.0) - 9.0).abs() < 1e-12);
        sample.pitch_deg = 60.0;
        assert!((wingtip_height_m(&sample, 2.0) - 9.5).abs() < 1e-12);
        let banked: Vec<TrajectorySample> = sinusoid()
            .into_iter()
            .map(|mut s| {
                s.roll_deg = 30.0;
                s.pitch_deg = 0.0;
                s
            })
            .collect();
        for c in detect_cycles(&banked, None, 1.0, 2.0) {
            assert!((c.altitude_min_m - c.wingtip_min_m - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn sustained_compares_last_with_middle_cycle() {
        let mut cycles = detect_cycles(&sinusoid(), None, 1.0, 0.0);
        assert!(cycles.len() >= 4, "{} cycles", cycles.len());
        assert!(is_sustained(&cycles, true, 0.02));
        assert!(!is_sustained(&cycles[..3], true, 0.02));
        // A start transient in the first half does not count.
        cycles[0].energy_air_end_j = 2000.0;
        assert!(is_sustained(&cycles, true, 0.02));
        assert!(!is_sustained(&cycles, false, 0.02));
        cycles.last_mut().unwrap().energy_air_end_j = 970.0;
        assert!(!is_sustained(&cycles, true, 0.02));
        assert!(is_sustained(&cycles, true, 0.05));
    }

    /// Cycles of 10 s at 10-20 m and 8-12 m/s that end with these air-relative energies.
    fn staircase(ends_j: &[f64]) -> Vec<CycleSummary> {
        ends_j
            .iter()
            .enumerate()
            .map(|(index, &end)| CycleSummary {
                index,
                start_s: 10.0 * index as f64,
                period_s: 10.0,
                altitude_min_m: 10.0,
                wingtip_min_m: 9.0,
                altitude_max_m: 20.0,
                airspeed_min_mps: 8.0,
                airspeed_max_mps: 12.0,
                energy_air_start_j: end,
                energy_air_end_j: end,
                kinetic_energy_air_max_j: 72.0,
            })
            .collect()
    }

    /// Item 12 of issue 14: a "no" names the criterion that failed, with the numbers.
    #[test]
    fn the_sustained_verdict_says_why() {
        let completed = EndReason::Completed { time_s: 60.0 };
        let cycles = staircase(&[1000.0, 1010.0, 1020.0, 1030.0, 980.0]);
        let (yes, reason) = sustained_verdict(&completed, None, &cycles);
        assert!(!yes);
        assert!(
            reason.contains("-40 J (-3.9 %) from the end of cycle 3")
                && reason.contains("more than the 2 % allowed"),
            "{reason}"
        );
        let (yes, reason) = sustained_verdict(&completed, None, &cycles[..3]);
        assert!(!yes);
        assert_eq!(reason, "3 complete cycles, at least 4 needed");
        let ground = EndReason::GroundContact { time_s: 12.5 };
        let (yes, reason) = sustained_verdict(&ground, None, &cycles);
        assert!(!yes);
        assert!(reason.contains("ground contact at t = 12.50 s"), "{reason}");
        let flag = LiftLimitExceedance {
            time_s: 2.0,
            lift_coefficient: 2.2,
            limit: 1.5,
        };
        let (yes, reason) = sustained_verdict(&completed, Some(&flag), &cycles[..4]);
        assert!(!yes);
        assert!(
            reason.contains("CL 2.20, beyond the polar's 1.50"),
            "{reason}"
        );
        let (yes, reason) = sustained_verdict(&completed, None, &cycles[..4]);
        assert!(yes, "{reason}");
        let (yes, reason) = sustained_verdict(&completed, None, &staircase(&[9.0; 4]));
        assert!(yes, "{reason}");
        assert!(reason.contains("ends +0 J (+0.0 %)"), "{reason}");
    }

    #[test]
    fn travel_splits_progress_into_upwind_and_crosswind() {
        // Wind blows toward +east; the aircraft moves 1 m/s north and 0.5 m/s west (upwind).
        let samples: Vec<_> = (0..=10)
            .map(|i| sample(i as f64, i as f64, -0.5 * i as f64, 10.0, 0.0))
            .collect();
        let travel = travel(&samples);
        assert!((travel.net_upwind_mps.unwrap() - 0.5).abs() < 1e-12);
        // Downwind is east; to its right (clockwise) is south, so moving north is negative.
        assert!((travel.net_crosswind_mps.unwrap() + 1.0).abs() < 1e-12);
        assert!((travel.distance_travelled_m - 10.0 * 1.25f64.sqrt()).abs() < 1e-9);
    }
}
