//! The 6-DoF learning environment: soar-dynamics' rigid body (`SixDofModel`, the scenario's
//! airframe with its aerodynamic tables) flown through soar-guidance's autopilot inner loops.
//!
//! The action, in [-1, 1]², commands the autopilot's flight-path and bank holds
//! (`VerticalMode::FlightPath`, `LateralMode::Bank`): `a[0]·max_flight_path_rad` and
//! `a[1]·bank_limit_rad`. Each RK4 sub-step the autopilot (the thesis' cascade, Joseph 2021
//! Table 3.5, with `cycle_autopilot`'s turn and bank limits) turns the command into elevator,
//! aileron and rudder; the throttle is closed (a glide). The episode starts trimmed in a glide at
//! the scenario's start (`trim_straight`, γ solved), with the randomisation of [`EnvConfig`].
//!
//! Observation, reward, termination and truncation are those of [`crate::env`], read from the
//! rigid body's snapshot (air-relative γ and heading, roll as the bank); the stall also counts
//! α above the airframe's stall angle, as the scenario runner does.

use nalgebra::Vector3;
use soar_aero::ControlDeflections;
use soar_atmosphere::{AtmosphereModel, Dryden, WindModel};
use soar_dynamics::{
    Dynamics, DynamicsSystem, Environment, FlightSnapshot, Integrator, IntegratorSpec,
    RigidBodyState, SixDofModel, SurfaceControls, TrimRequest, height_m, trim_straight,
};
use soar_guidance::{
    Autopilot, AutopilotCommand, InnerLoop, LateralMode, STANDARD_GRAVITY_MPS2, VerticalMode,
    cycle_autopilot, stall_speed_mps, upwind_heading_rad,
};
use soar_scenario::schema::StopConditions;
use soar_scenario::{LoadedScenario, ScenarioError};

use crate::env::{
    ACTION_LEN, BASE_OBSERVATION_LEN, EnvConfig, SplitMix64, StepOutcome, Termination, clip_unit,
    horizontal_speed_gradient, invalid,
};

/// Default RK4 sub-step of the 6-DoF environment, s: the thesis' scenarios' `Rk4(dt_s: 0.01)`
/// and the autopilot's 100-Hz rate (the short-period mode of the albatross UAV is fast).
pub const SIX_DOF_SUBSTEP_S: f64 = 0.01;

/// Flight-path command at `a[0] = ±1`, rad. Assumed ±30°: steeper than the cycle's 25° climb
/// and −26° dive (`CycleConfig::default`), so the expert's whole cycle is reachable.
pub const MAX_FLIGHT_PATH_RAD: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// One rigid-body aircraft in a scenario's air, flown by flight-path and bank commands.
#[derive(Debug, Clone)]
pub struct SixDofEnv {
    loaded: LoadedScenario,
    config: EnvConfig,
    model: SixDofModel,
    autopilot: Autopilot,
    atmosphere: AtmosphereModel,
    wind: WindModel,
    integrator: Integrator,
    stop: StopConditions,
    half_span_m: f64,
    stall_alpha_rad: f64,
    bounds: (Vec<f32>, Vec<f32>),
    rng: SplitMix64,
    state: RigidBodyState,
    controls: SurfaceControls,
    time_s: f64,
    stalled_s: f64,
    snapshot: FlightSnapshot,
}

impl SixDofEnv {
    /// Builds the rigid body of `loaded`'s airframe (which needs 6-DoF aerodynamics) trimmed in
    /// a glide at the scenario's start.
    ///
    /// # Errors
    /// An airframe without 6-DoF data, a start with no glide trim, or an invalid `config`; each
    /// names the scenario file and field.
    pub fn new(loaded: LoadedScenario, config: EnvConfig) -> Result<Self, ScenarioError> {
        config.validate(&loaded)?;
        let path = loaded.path.clone();
        let model = SixDofModel::from_airframe(&loaded.airframe)
            .map_err(|e| ScenarioError::invalid(&path, "airframe", e.to_string()))?;
        let autopilot = Autopilot::new(cycle_autopilot(), "autopilot")
            .map_err(|e| ScenarioError::invalid(&path, "autopilot", e.to_string()))?;
        let integrator = Integrator::new(IntegratorSpec::Rk4 {
            dt_s: config.substep_s,
        })
        .map_err(|e| ScenarioError::invalid(&path, "substep_s", e.to_string()))?;
        let scenario = &loaded.scenario;
        let (state, controls) = glide_trim(&loaded, &model, &scenario.wind, 0.0, 0.0, 0.0)?;
        let air = Environment::new(&scenario.atmosphere, &scenario.wind, scenario.gravity);
        let snapshot = model.snapshot(0.0, &state, &controls, &air);
        let mut env = Self {
            config,
            autopilot,
            atmosphere: scenario.atmosphere.clone(),
            wind: scenario.wind.clone(),
            integrator,
            stop: scenario.stop.clone(),
            half_span_m: 0.5 * loaded.airframe.reference_geometry().span_m,
            stall_alpha_rad: loaded.airframe.stall_alpha_rad(),
            bounds: config.observation_bounds(&scenario.stop),
            rng: SplitMix64(0),
            state,
            controls,
            time_s: 0.0,
            stalled_s: 0.0,
            snapshot,
            model,
            loaded,
        };
        // Every seed's start trims: the extremes of the randomisation are checked here, so that
        // reset never fails for some seeds.
        for ((dh, dv, dpsi), fields) in env.config.extreme_starts() {
            glide_trim(&env.loaded, &env.model, &env.wind, dh, dv, dpsi).map_err(|e| {
                invalid(
                    &env.loaded,
                    fields,
                    &format!(
                        "a randomisation whose extreme start (height {dh:+} m, airspeed {dv:+} m/s, heading {:+} deg from the scenario's) trims in a glide; it does not: {e}",
                        dpsi.to_degrees()
                    ),
                )
            })?;
        }
        env.reset(Some(0))?;
        Ok(env)
    }

    /// The settings.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The observation's bounds, low and high.
    pub fn observation_bounds(&self) -> (&[f32], &[f32]) {
        (&self.bounds.0, &self.bounds.1)
    }

    /// The dynamics snapshot at the current state.
    pub fn snapshot(&self) -> &FlightSnapshot {
        &self.snapshot
    }

    /// Simulation time since the reset, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Starts a new episode (see [`crate::env::PointMassEnv::reset`]).
    ///
    /// # Errors
    /// A randomised start with no glide trim, or a Dryden spec that fails to rebuild.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), ScenarioError> {
        if let Some(seed) = seed {
            self.rng = SplitMix64(seed);
        }
        if let WindModel::Dryden(dryden) = &self.loaded.scenario.wind {
            let mut spec = dryden.spec().clone();
            spec.seed = self.rng.next_u64();
            let rebuilt = Dryden::new(spec)
                .map_err(|e| ScenarioError::invalid(&self.loaded.path, "wind", e.to_string()))?;
            self.wind = WindModel::Dryden(Box::new(rebuilt));
        }
        let dh = self.config.randomize_height_m * self.rng.symmetric();
        let dv = self.config.randomize_airspeed_mps * self.rng.symmetric();
        let dpsi = self.config.randomize_heading_rad * self.rng.symmetric();
        let (state, controls) = glide_trim(&self.loaded, &self.model, &self.wind, dh, dv, dpsi)?;
        self.state = state;
        self.controls = controls;
        self.autopilot.reset();
        self.time_s = 0.0;
        self.stalled_s = 0.0;
        self.update_snapshot();
        Ok(())
    }

    fn update_snapshot(&mut self) {
        let env = Environment::new(&self.atmosphere, &self.wind, self.loaded.scenario.gravity);
        self.snapshot = self
            .model
            .snapshot(self.time_s, &self.state, &self.controls, &env);
    }

    /// Writes the observation into `out` (the layout of [`crate::env::PointMassEnv::observe`]).
    pub fn observe(&self, out: &mut [f32]) {
        let s = &self.snapshot;
        let wind = s.air.wind.velocity_ned_mps;
        let relative = match upwind_heading_rad(&wind) {
            Some(upwind) => s.heading_air_rad - upwind,
            None => s.heading_air_rad,
        };
        let base = [
            s.air.airspeed_mps,
            s.flight_path_air_rad,
            relative.cos(),
            relative.sin(),
            s.height_m,
            s.euler.roll_rad,
            s.load_factor,
        ];
        for (o, v) in out.iter_mut().zip(base) {
            *o = v as f32;
        }
        if self.config.observe_wind {
            let gradient = horizontal_speed_gradient(&wind, &s.air.wind.jacobian_ned_per_s);
            let extra = [wind.x, wind.y, wind.z, gradient];
            for (o, v) in out[BASE_OBSERVATION_LEN..].iter_mut().zip(extra) {
                *o = v as f32;
            }
        }
        let (low, high) = &self.bounds;
        for ((o, lo), hi) in out.iter_mut().zip(low).zip(high) {
            *o = if o.is_nan() { *lo } else { o.clamp(*lo, *hi) };
        }
    }

    fn energy_height_m(&self) -> f64 {
        self.snapshot.energy.air_relative_j / (self.model.mass().mass_kg * STANDARD_GRAVITY_MPS2)
    }

    /// One control step with the normalised `action` (clipped; non-finite counts as 0).
    pub fn step(&mut self, action: [f64; ACTION_LEN]) -> StepOutcome {
        let a = action.map(|x| if x.is_finite() { clip_unit(x) } else { 0.0 });
        let command = AutopilotCommand {
            vertical: VerticalMode::FlightPath {
                flight_path_rad: a[0] * MAX_FLIGHT_PATH_RAD,
            },
            lateral: LateralMode::Bank {
                bank_rad: a[1] * self.config.bank_limit_rad,
            },
            throttle: 0.0,
        };
        let energy_before_m = self.energy_height_m();
        let position_before = self.snapshot.position_ned_m;
        let substeps = (self.config.control_step_s / self.config.substep_s - 1e-9)
            .ceil()
            .max(1.0);
        let dt_s = self.config.control_step_s / substeps;
        let mut termination = None;
        for _ in 0..substeps as usize {
            let observation = soar_guidance::Observation::from_snapshot(&self.snapshot);
            let surfaces = self.autopilot.command(&command, &observation, dt_s);
            self.controls = SurfaceControls {
                surfaces: ControlDeflections {
                    elevator_rad: surfaces.elevator_rad,
                    aileron_rad: surfaces.aileron_rad,
                    rudder_rad: surfaces.rudder_rad,
                },
                throttle: 0.0,
                wingspan_m: surfaces.wingspan_m,
            };
            let env = Environment::new(&self.atmosphere, &self.wind, self.loaded.scenario.gravity);
            let mut system = DynamicsSystem {
                model: &self.model,
                controls: &self.controls,
                env,
            };
            let y0 = self.model.to_vector(&self.state);
            let t1_s = self.time_s + dt_s;
            match self.integrator.advance(&mut system, self.time_s, y0, t1_s) {
                Ok((y, _)) => self.state = self.model.state_from_vector(&y),
                Err(_) => {
                    termination = Some(Termination::Diverged);
                    break;
                }
            }
            self.time_s = t1_s;
            self.update_snapshot();
            if let Some(contact) = self.contact() {
                termination = Some(contact);
                break;
            }
        }
        let step_s = self.config.control_step_s;
        termination = termination.or_else(|| self.limit_violation(step_s));
        self.config.outcome(
            self.energy_height_m() - energy_before_m,
            &(self.snapshot.position_ned_m - position_before),
            termination,
            self.time_s,
        )
    }

    /// Ground or wingtip contact (the wingtip from roll and pitch, as the scenario runner).
    fn contact(&self) -> Option<Termination> {
        let s = &self.snapshot;
        let h = s.height_m;
        let floor = self.stop.ground_height_m;
        if !h.is_finite() {
            return Some(Termination::Diverged);
        }
        if h <= floor {
            return Some(Termination::GroundContact);
        }
        let tip_drop_m = self.half_span_m * s.euler.roll_rad.sin().abs() * s.euler.pitch_rad.cos();
        (self.stop.wingtip_contact && h - tip_drop_m <= floor)
            .then_some(Termination::WingtipContact)
    }

    /// Stall (α above the stall angle or airspeed below the stall speed, timed), overload and
    /// divergence.
    fn limit_violation(&mut self, step_s: f64) -> Option<Termination> {
        let s = &self.snapshot;
        let v = s.air.airspeed_mps;
        if !(v.is_finite() && v <= self.stop.max_airspeed_mps) {
            return Some(Termination::Diverged);
        }
        if let Some(limit) = self.stop.max_load_factor
            && s.load_factor > limit
        {
            return Some(Termination::Overload);
        }
        let stall_speed = stall_speed_mps(
            self.model.mass().mass_kg,
            self.loaded.airframe.reference_geometry().area_m2,
            self.loaded.airframe.cl_max(),
            s.air.density_kg_m3,
        )
        .unwrap_or(0.0);
        if s.air.alpha_rad > self.stall_alpha_rad || v < self.stop.stall_speed_factor * stall_speed
        {
            self.stalled_s += step_s;
        } else {
            self.stalled_s = 0.0;
        }
        match self.stop.stall_duration_s {
            Some(limit) if self.stalled_s > limit => Some(Termination::Stall),
            _ => None,
        }
    }
}

/// The glide trim at the scenario's start, its height, airspeed and heading offset.
fn glide_trim(
    loaded: &LoadedScenario,
    model: &SixDofModel,
    wind: &WindModel,
    dh: f64,
    dv: f64,
    dpsi: f64,
) -> Result<(RigidBodyState, SurfaceControls), ScenarioError> {
    let scenario = &loaded.scenario;
    let initial = &scenario.initial;
    let env = Environment::new(&scenario.atmosphere, wind, scenario.gravity);
    let request = TrimRequest {
        position_ned_m: Vector3::new(initial.north_m, initial.east_m, -(initial.altitude_m + dh)),
        airspeed_mps: initial.airspeed_mps + dv,
        heading_rad: initial.heading_deg.to_radians() + dpsi,
        flight_path_rad: None,
        time_s: 0.0,
    };
    let trim = trim_straight(model, &env, &request).map_err(|e| {
        invalid(
            loaded,
            "initial",
            &format!("no glide trim at the start: {e}"),
        )
    })?;
    let mut controls = trim.controls;
    controls.throttle = 0.0;
    debug_assert!(height_m(&request.position_ned_m).is_finite());
    Ok((trim.state, controls))
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn thesis() -> LoadedScenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/thesis-albatross-uav-log-shear.ron");
        soar_scenario::load_scenario(&path, &[]).unwrap()
    }

    fn config(loaded: &LoadedScenario) -> EnvConfig {
        EnvConfig {
            substep_s: SIX_DOF_SUBSTEP_S,
            ..EnvConfig::for_scenario(loaded)
        }
    }

    /// The autopilot holds the commanded bank: after 3 s of a 30° bank command the roll is
    /// within 5° of it (the cascade's roll loop settles in about a second).
    #[test]
    fn the_bank_command_is_flown() {
        let loaded = thesis();
        let config = config(&loaded);
        let mut env = SixDofEnv::new(loaded, config).unwrap();
        let command = 30f64.to_radians() / config.bank_limit_rad;
        for _ in 0..30 {
            let outcome = env.step([0.0, command]);
            assert!(outcome.termination.is_none(), "{outcome:?}");
        }
        let roll_deg = env.snapshot().euler.roll_rad.to_degrees();
        assert!((roll_deg - 30.0).abs() < 5.0, "roll {roll_deg}°");
    }

    /// The energy reward telescopes to the energy-height change, and a reset with the same seed
    /// repeats the episode bit for bit.
    #[test]
    fn rewards_telescope_and_seeds_repeat() {
        let loaded = thesis();
        let config = config(&loaded);
        let mut env = SixDofEnv::new(loaded, config).unwrap();
        let run = |env: &mut SixDofEnv| {
            env.reset(Some(3)).unwrap();
            let start_m = env.energy_height_m();
            let mut total_m = 0.0;
            let mut out = vec![0f32; BASE_OBSERVATION_LEN];
            let mut bits = Vec::new();
            for k in 0..20 {
                total_m += env.step([0.1, if k < 10 { 0.2 } else { -0.2 }]).reward;
                env.observe(&mut out);
                bits.extend(out.iter().map(|x| x.to_bits()));
            }
            assert!((total_m - (env.energy_height_m() - start_m)).abs() < 1e-9);
            bits
        };
        assert_eq!(run(&mut env), run(&mut env));
    }
}
