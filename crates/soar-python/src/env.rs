//! The point-mass learning environment, in plain Rust: one aircraft ([`PointMassEnv`]) and N of
//! them stepped together ([`VecPointMassEnv`]). The Python classes of `soar.envs` wrap these;
//! nothing here knows about Python.
//!
//! One control step holds the action for `control_step_s` and integrates soar-dynamics' point
//! mass (`PointMassModel`, wind axes) through it in fixed RK4 sub-steps, in the scenario's own
//! atmosphere, wind and gravity. The action is normalised to [-1, 1]:
//!
//! - `a[0]` → lift coefficient, linearly onto the airframe polar's `[CL_min, CL_max]`;
//! - `a[1]` → bank rate, `a[1]·max_bank_rate_radps`; the bank is integrated per sub-step and
//!   held within `±bank_limit_rad`.
//!
//! The aircraft glides: the environment commands no thrust.

use nalgebra::Vector3;
use soar_atmosphere::{AtmosphereModel, Dryden, WindModel};
use soar_dynamics::{
    Dynamics, DynamicsSystem, Environment, FlightCondition, FlightSnapshot, Integrator,
    IntegratorSpec, PointMassControls, PointMassModel, PointMassState, height_m,
};
use soar_guidance::{Observation, STANDARD_GRAVITY_MPS2, stall_speed_mps, upwind_heading_rad};
use soar_scenario::schema::StopConditions;
use soar_scenario::{LoadedScenario, ScenarioError};

/// Length of the observation without the wind terms: airspeed, γ, cos and sin of the heading
/// relative to upwind, height, bank, load factor.
pub const BASE_OBSERVATION_LEN: usize = 7;
/// Length of the observation with the wind terms: the local wind (N, E, D) and the gradient of
/// the horizontal wind speed with height.
pub const WIND_OBSERVATION_LEN: usize = BASE_OBSERVATION_LEN + 4;
/// Length of the action: lift coefficient and bank rate, each in [-1, 1].
pub const ACTION_LEN: usize = 2;

/// Most RK4 sub-steps in one control step (assumed: 10⁵ sub-steps of the 6-DoF model take
/// about 0.2 s here, already far slower than an agent can use; a sub-step of `1e-12` for
/// `1e-2` would never return).
pub const MAX_SUBSTEPS_PER_STEP: f64 = 1e5;

/// Most aircraft in one vector environment (assumed: each holds its own scenario, airframe and
/// state, tens of kilobytes; 16 384 is beyond any batch a learner steps, and `num_envs=10**9`
/// would abort the interpreter on the allocation).
pub const MAX_VECTOR_ENVS: usize = 16_384;

/// Default RK4 sub-step, s: two steps per 0.1-s control step. Assumed, because the point mass's
/// fastest motion (the γ response to a CL step) takes seconds; measured: soar's cycle expert
/// flying 300 s in the thesis' wind ends at 4011 J with 0.05-s sub-steps against 4032 J with the
/// scenario's 0.01 s (0.5 %, after 40 cycles of closed-loop flight).
pub const DEFAULT_SUBSTEP_S: f64 = 0.05;

/// What the reward measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reward {
    /// The gain of air-relative specific energy over the step, `ΔE_air/(m·g₀)`, m: the soaring
    /// objective (`E_air = m·Φ(h) + ½·m·V²`, soar-dynamics' `EnergyState::air_relative_j`).
    Energy,
    /// Ground distance made good along `bearing_rad` (from north) over the step, m, plus
    /// `energy_weight` × the energy term above.
    Progress {
        /// Direction of progress, rad clockwise from north.
        bearing_rad: f64,
        /// Weight of the energy-height gain.
        energy_weight: f64,
    },
}

/// Settings of an environment that are not in the scenario file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvConfig {
    /// Duration of one control step (the action is held), s.
    pub control_step_s: f64,
    /// RK4 sub-step, s (the control step is split into `⌈control/sub⌉` equal steps).
    pub substep_s: f64,
    /// Bank rate at `a[1] = ±1`, rad/s.
    pub max_bank_rate_radps: f64,
    /// Largest bank magnitude, rad.
    pub bank_limit_rad: f64,
    /// Episode length; truncation after this, s.
    pub time_limit_s: f64,
    /// What the reward measures.
    pub reward: Reward,
    /// Added to the reward of the step that terminates the episode (ground, stall, overload).
    pub termination_reward: f64,
    /// Append the local wind and its gradient estimate to the observation.
    pub observe_wind: bool,
    /// Half-widths of the uniform randomisation of the start on reset: height (m), airspeed
    /// (m/s), heading (rad). Zero: the scenario's start exactly.
    pub randomize_height_m: f64,
    /// See `randomize_height_m`.
    pub randomize_airspeed_mps: f64,
    /// See `randomize_height_m`.
    pub randomize_heading_rad: f64,
}

impl EnvConfig {
    /// A control step's outcome from its gain of air-relative energy height and its
    /// displacement (NED): the selected reward, the termination bonus or penalty, a non-finite
    /// reward read as divergence, and truncation at the time limit (shared by both
    /// environments).
    pub(crate) fn outcome(
        &self,
        energy_gain_m: f64,
        displacement_ned_m: &Vector3<f64>,
        mut termination: Option<Termination>,
        time_s: f64,
    ) -> StepOutcome {
        let mut reward = match self.reward {
            Reward::Energy => energy_gain_m,
            Reward::Progress {
                bearing_rad,
                energy_weight,
            } => {
                let along = Vector3::new(bearing_rad.cos(), bearing_rad.sin(), 0.0);
                displacement_ned_m.dot(&along) + energy_weight * energy_gain_m
            }
        };
        if !reward.is_finite() {
            reward = 0.0;
            termination = Some(Termination::Diverged);
        }
        if termination.is_some() {
            reward += self.termination_reward;
        }
        let truncated =
            termination.is_none() && time_s >= self.time_limit_s - 1e-9 * self.control_step_s;
        StepOutcome {
            reward,
            termination,
            truncated,
        }
    }

    /// Defaults for a scenario: a 0.1-s control step (assumed: 10 Hz, the thesis' guidance rate,
    /// `CycleConfig::period_s`), RK4 sub-steps of [`DEFAULT_SUBSTEP_S`], a bank rate of 90°/s at
    /// full deflection (assumed, about the roll rate of a glider of this size), a ±80° bank limit
    /// (assumed: above the cycle controller's 73.5°), the scenario's duration as the time limit,
    /// the energy reward and no termination penalty.
    pub fn for_scenario(loaded: &LoadedScenario) -> Self {
        Self {
            control_step_s: 0.1,
            substep_s: DEFAULT_SUBSTEP_S,
            max_bank_rate_radps: 90f64.to_radians(),
            bank_limit_rad: 80f64.to_radians(),
            time_limit_s: loaded.scenario.duration_s,
            reward: Reward::Energy,
            termination_reward: 0.0,
            observe_wind: false,
            randomize_height_m: 0.0,
            randomize_airspeed_mps: 0.0,
            randomize_heading_rad: 0.0,
        }
    }

    /// Checks every field; the error names it.
    pub fn validate(&self, loaded: &LoadedScenario) -> Result<(), ScenarioError> {
        let positive = [
            ("control_step_s", self.control_step_s),
            ("substep_s", self.substep_s),
            ("max_bank_rate_radps", self.max_bank_rate_radps),
            ("bank_limit_rad", self.bank_limit_rad),
            ("time_limit_s", self.time_limit_s),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(
                    loaded,
                    field,
                    &format!("expected a finite number > 0, found {value}"),
                ));
            }
        }
        // As `step` counts them.
        let substeps = (self.control_step_s / self.substep_s - 1e-9).ceil();
        if substeps > MAX_SUBSTEPS_PER_STEP {
            return Err(invalid(
                loaded,
                "substep_s",
                &format!(
                    "expected at most {MAX_SUBSTEPS_PER_STEP:.0e} RK4 sub-steps per control step: control_step_s {} s / substep_s {} s is {substeps:.3e} (a sub-step of at least {:.3e} s)",
                    self.control_step_s,
                    self.substep_s,
                    self.control_step_s / MAX_SUBSTEPS_PER_STEP
                ),
            ));
        }
        // Named as the Python constructor's arguments (the heading in degrees, as given).
        let non_negative = [
            ("randomize_height_m", self.randomize_height_m),
            ("randomize_airspeed_mps", self.randomize_airspeed_mps),
            (
                "randomize_heading_deg",
                self.randomize_heading_rad.to_degrees(),
            ),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(invalid(
                    loaded,
                    field,
                    &format!("expected a finite half-width >= 0, found {value}"),
                ));
            }
        }
        self.validate_randomisation(loaded)?;
        if !self.termination_reward.is_finite() {
            return Err(invalid(
                loaded,
                "termination_reward",
                "expected a finite number",
            ));
        }
        if let Reward::Progress {
            bearing_rad,
            energy_weight,
        } = self.reward
            && !(bearing_rad.is_finite() && energy_weight.is_finite())
        {
            return Err(invalid(
                loaded,
                "reward",
                "expected a finite bearing and energy weight",
            ));
        }
        Ok(())
    }

    /// The randomised start against the scenario's start and its limits: the lowest start above
    /// the floor (`stop.ground_height_m`), the slowest above 0 and the fastest below
    /// `stop.max_airspeed_mps`, so that no seed draws a start that cannot be flown or that ends
    /// the episode before its first step.
    fn validate_randomisation(&self, loaded: &LoadedScenario) -> Result<(), ScenarioError> {
        let initial = &loaded.scenario.initial;
        let stop = &loaded.scenario.stop;
        let room_m = initial.altitude_m - stop.ground_height_m;
        if self.randomize_height_m > 0.0 && self.randomize_height_m >= room_m {
            return Err(invalid(
                loaded,
                "randomize_height_m",
                &format!(
                    "expected a half-width below {room_m} m (the start's initial.altitude_m {} m above the floor, stop.ground_height_m {} m), found {}: a start randomised down to {} m would begin on or below the ground",
                    initial.altitude_m,
                    stop.ground_height_m,
                    self.randomize_height_m,
                    initial.altitude_m - self.randomize_height_m
                ),
            ));
        }
        let v = initial.airspeed_mps;
        let dv = self.randomize_airspeed_mps;
        if dv > 0.0 && dv >= v {
            return Err(invalid(
                loaded,
                "randomize_airspeed_mps",
                &format!(
                    "expected a half-width below the start's initial.airspeed_mps, {v} m/s, found {dv}: a start randomised down to {} m/s cannot fly",
                    v - dv
                ),
            ));
        }
        if dv > 0.0 && v + dv > stop.max_airspeed_mps {
            return Err(invalid(
                loaded,
                "randomize_airspeed_mps",
                &format!(
                    "expected a half-width of at most {} m/s (the start's initial.airspeed_mps {v} m/s below stop.max_airspeed_mps {} m/s), found {dv}: a start randomised up to {} m/s would end the episode at once",
                    stop.max_airspeed_mps - v,
                    stop.max_airspeed_mps,
                    v + dv
                ),
            ));
        }
        Ok(())
    }

    /// The extreme randomised starts (each half-width at both signs, the others at 0, then
    /// every corner) as (dh, dv, dψ) offsets, each with the arguments that set it.
    pub(crate) fn extreme_starts(&self) -> Vec<((f64, f64, f64), &'static str)> {
        let (h, v, psi) = (
            self.randomize_height_m,
            self.randomize_airspeed_mps,
            self.randomize_heading_rad,
        );
        let mut out = Vec::new();
        for s in [-1.0, 1.0] {
            out.push(((0.0, s * v, 0.0), "randomize_airspeed_mps"));
            out.push(((s * h, 0.0, 0.0), "randomize_height_m"));
            out.push(((0.0, 0.0, s * psi), "randomize_heading_deg"));
        }
        for sh in [-1.0, 1.0] {
            for sv in [-1.0, 1.0] {
                for sp in [-1.0, 1.0] {
                    out.push((
                        (sh * h, sv * v, sp * psi),
                        "randomize_height_m, randomize_airspeed_mps, randomize_heading_deg",
                    ));
                }
            }
        }
        // Each distinct non-zero offset once (none without randomisation).
        let mut distinct: Vec<((f64, f64, f64), &'static str)> = Vec::new();
        for (offset, fields) in out {
            if offset != (0.0, 0.0, 0.0) && !distinct.iter().any(|(o, _)| *o == offset) {
                distinct.push((offset, fields));
            }
        }
        distinct
    }

    /// Bounds of each observation entry (the observation is clipped to them): airspeed 0 to the
    /// scenario's `stop.max_airspeed_mps` (a run ends above it), γ ±π (wrapped), cos and sin ±1,
    /// height −1 km to 20 km, bank ±π, load factor ±100, wind ±200 m/s, gradient ±100 1/s
    /// (assumed: beyond any wind, height or load soar's scenarios reach).
    pub fn observation_bounds(&self, stop: &StopConditions) -> (Vec<f32>, Vec<f32>) {
        let pi = std::f32::consts::PI;
        let mut low = vec![0.0, -pi, -1.0, -1.0, -1.0e3, -pi, -100.0];
        let mut high = vec![stop.max_airspeed_mps as f32, pi, 1.0, 1.0, 2.0e4, pi, 100.0];
        if self.observe_wind {
            low.extend([-200.0, -200.0, -200.0, -100.0]);
            high.extend([200.0, 200.0, 200.0, 100.0]);
        }
        (low, high)
    }

    /// Length of the observation vector.
    pub fn observation_len(&self) -> usize {
        if self.observe_wind {
            WIND_OBSERVATION_LEN
        } else {
            BASE_OBSERVATION_LEN
        }
    }
}

pub(crate) fn invalid(loaded: &LoadedScenario, field: &str, message: &str) -> ScenarioError {
    ScenarioError::invalid(&loaded.path, field, message)
}

/// Why an episode ended (terminated), as in summary.json's `end_reason` where they coincide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The height fell to the scenario's `stop.ground_height_m`.
    GroundContact,
    /// A wingtip reached the ground height (`stop.wingtip_contact`).
    WingtipContact,
    /// Airspeed below `stop.stall_speed_factor` × the 1-g stall speed for longer than
    /// `stop.stall_duration_s`.
    Stall,
    /// Load factor above `stop.max_load_factor`.
    Overload,
    /// Airspeed above `stop.max_airspeed_mps`, or a non-finite state.
    Diverged,
}

impl Termination {
    /// The snake-case name given to Python in `info["termination"]`.
    pub fn name(self) -> &'static str {
        match self {
            Self::GroundContact => "ground_contact",
            Self::WingtipContact => "wingtip_contact",
            Self::Stall => "stall",
            Self::Overload => "overload",
            Self::Diverged => "diverged",
        }
    }
}

/// The result of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The reward of the step.
    pub reward: f64,
    /// Why the episode ended, if it did.
    pub termination: Option<Termination>,
    /// The time limit was reached (and the episode did not terminate).
    pub truncated: bool,
}

/// SplitMix64 (Vigna), the generator soar-atmosphere's Dryden turbulence uses: small, seedable
/// and the same on every platform.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    pub(crate) fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// One point-mass aircraft in a scenario's air, stepped by normalised actions.
#[derive(Debug, Clone)]
pub struct PointMassEnv {
    loaded: LoadedScenario,
    config: EnvConfig,
    model: PointMassModel,
    atmosphere: AtmosphereModel,
    wind: WindModel,
    integrator: Integrator,
    stop: StopConditions,
    half_span_m: f64,
    /// The observation's bounds (low, high), clipped to.
    bounds: (Vec<f32>, Vec<f32>),
    rng: SplitMix64,
    state: PointMassState,
    bank_rad: f64,
    lift_coefficient: f64,
    time_s: f64,
    stalled_s: f64,
    snapshot: FlightSnapshot,
}

impl PointMassEnv {
    /// Builds the aircraft of `loaded` (any airframe with a drag polar; the scenario's own model
    /// and controller are not used) at the scenario's start.
    ///
    /// # Errors
    /// An airframe without a point-mass polar, a start that is not a flight condition, or an
    /// invalid `config`; each names the scenario file and field.
    pub fn new(loaded: LoadedScenario, config: EnvConfig) -> Result<Self, ScenarioError> {
        config.validate(&loaded)?;
        let path = loaded.path.clone();
        let model = PointMassModel::from_airframe(&loaded.airframe)
            .map_err(|e| ScenarioError::invalid(&path, "airframe", e.to_string()))?;
        let integrator = Integrator::new(IntegratorSpec::Rk4 {
            dt_s: config.substep_s,
        })
        .map_err(|e| ScenarioError::invalid(&path, "substep_s", e.to_string()))?;
        let scenario = &loaded.scenario;
        let initial = start_state(&loaded, 0.0, 0.0, 0.0)?;
        let glide = PointMassControls {
            lift_coefficient: 0.0,
            bank_rad: 0.0,
            thrust_n: 0.0,
        };
        let air = Environment::new(&scenario.atmosphere, &scenario.wind, scenario.gravity);
        let snapshot = model.snapshot(0.0, &initial, &glide, &air);
        let mut env = Self {
            config,
            model,
            atmosphere: scenario.atmosphere.clone(),
            wind: scenario.wind.clone(),
            integrator,
            stop: scenario.stop.clone(),
            half_span_m: 0.5 * loaded.airframe.reference_geometry().span_m,
            bounds: config.observation_bounds(&scenario.stop),
            rng: SplitMix64(0),
            state: initial,
            bank_rad: 0.0,
            lift_coefficient: 0.0,
            time_s: 0.0,
            stalled_s: 0.0,
            snapshot,
            loaded,
        };
        // Every seed's start can be flown: the extremes of the randomisation are checked here,
        // so that reset never fails for some seeds.
        for ((dh, dv, dpsi), fields) in env.config.extreme_starts() {
            start_state(&env.loaded, dh, dv, dpsi).map_err(|e| {
                invalid(
                    &env.loaded,
                    fields,
                    &format!(
                        "a randomisation whose extreme start (height {dh:+} m, airspeed {dv:+} m/s, heading {:+} deg from the scenario's) can be flown; it cannot: {e}",
                        dpsi.to_degrees()
                    ),
                )
            })?;
        }
        env.reset(Some(0))?;
        Ok(env)
    }

    /// The observation's bounds, low and high.
    pub fn observation_bounds(&self) -> (&[f32], &[f32]) {
        (&self.bounds.0, &self.bounds.1)
    }

    /// The settings.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The scenario.
    pub fn loaded(&self) -> &LoadedScenario {
        &self.loaded
    }

    /// The point-mass model.
    pub fn model(&self) -> &PointMassModel {
        &self.model
    }

    /// Simulation time since the reset, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The state now.
    pub fn state(&self) -> &PointMassState {
        &self.state
    }

    /// The bank angle now, rad.
    pub fn bank_rad(&self) -> f64 {
        self.bank_rad
    }

    /// The dynamics snapshot at the current state (energy, load factor, air data, wind).
    pub fn snapshot(&self) -> &FlightSnapshot {
        &self.snapshot
    }

    /// What soar-guidance's controllers see of the current state.
    pub fn guidance_observation(&self) -> Observation {
        Observation::from_snapshot(&self.snapshot)
    }

    /// The 1-g stall speed at the current height's density, m/s.
    pub fn stall_speed_mps(&self) -> f64 {
        stall_speed_mps(
            self.model.mass_kg(),
            self.model.area_m2(),
            self.model.polar().cl_max,
            self.snapshot.air.density_kg_m3,
        )
        .unwrap_or(0.0)
    }

    /// The normalised action that commands `lift_coefficient` and reaches `bank_rad` within one
    /// control step (or turns towards it at the largest rate), clipped to [-1, 1].
    pub fn action_for(&self, lift_coefficient: f64, bank_rad: f64) -> [f64; ACTION_LEN] {
        let polar = self.model.polar();
        let cl = 2.0 * (lift_coefficient - polar.cl_min) / (polar.cl_max - polar.cl_min) - 1.0;
        let rate = (bank_rad - self.bank_rad)
            / (self.config.control_step_s * self.config.max_bank_rate_radps);
        [clip_unit(cl), clip_unit(rate)]
    }

    /// Starts a new episode. `seed` restarts the random stream (start randomisation and the
    /// Dryden turbulence seed of a `Dryden` wind); `None` continues it.
    ///
    /// # Errors
    /// A randomised start that is not a flight condition, or a Dryden spec that fails to
    /// rebuild (neither happens for a scenario that loaded, within small randomisation).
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
        self.state = start_state(&self.loaded, dh, dv, dpsi)?;
        self.bank_rad = 0.0;
        // Level 1-g lift at the start, so the first observation's load factor is meaningful.
        self.lift_coefficient = self.trim_lift_coefficient();
        self.time_s = 0.0;
        self.stalled_s = 0.0;
        self.update_snapshot();
        Ok(())
    }

    fn trim_lift_coefficient(&self) -> f64 {
        let h = height_m(&self.state.position_ned_m);
        let rho = soar_atmosphere::Atmosphere::state(&self.atmosphere, h).density_kg_m3;
        let v = self.state.airspeed_mps;
        let polar = self.model.polar();
        let cl = self.model.mass_kg() * STANDARD_GRAVITY_MPS2
            / (0.5 * rho * v * v * self.model.area_m2());
        if cl.is_finite() {
            cl.clamp(polar.cl_min, polar.cl_max)
        } else {
            polar.cl_max
        }
    }

    fn controls(&self) -> PointMassControls {
        PointMassControls {
            lift_coefficient: self.lift_coefficient,
            bank_rad: self.bank_rad,
            thrust_n: 0.0,
        }
    }

    fn update_snapshot(&mut self) {
        let env = Environment::new(&self.atmosphere, &self.wind, self.loaded.scenario.gravity);
        self.snapshot = self
            .model
            .snapshot(self.time_s, &self.state, &self.controls(), &env);
    }

    /// Writes the observation (`config.observation_len()` values) into `out`.
    pub fn observe(&self, out: &mut [f32]) {
        let s = &self.snapshot;
        let wind = s.air.wind.velocity_ned_mps;
        let relative = match upwind_heading_rad(&wind) {
            Some(upwind) => self.state.heading_rad - upwind,
            None => self.state.heading_rad,
        };
        let base = [
            self.state.airspeed_mps,
            soar_guidance::wrap_pi(self.state.flight_path_rad),
            relative.cos(),
            relative.sin(),
            height_m(&self.state.position_ned_m),
            self.bank_rad,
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
            // A NaN (a diverged state, which terminates the episode) is reported as the low bound.
            *o = if o.is_nan() { *lo } else { o.clamp(*lo, *hi) };
        }
    }

    fn energy_height_m(&self) -> f64 {
        self.snapshot.energy.air_relative_j / (self.model.mass_kg() * STANDARD_GRAVITY_MPS2)
    }

    /// One control step with the normalised `action` (clipped to [-1, 1]; a non-finite entry
    /// counts as 0).
    pub fn step(&mut self, action: [f64; ACTION_LEN]) -> StepOutcome {
        let a = action.map(|x| if x.is_finite() { clip_unit(x) } else { 0.0 });
        let polar = *self.model.polar();
        self.lift_coefficient = polar.cl_min + 0.5 * (a[0] + 1.0) * (polar.cl_max - polar.cl_min);
        let bank_rate_radps = a[1] * self.config.max_bank_rate_radps;
        let energy_before_m = self.energy_height_m();
        let position_before = self.state.position_ned_m;
        let substeps = (self.config.control_step_s / self.config.substep_s - 1e-9)
            .ceil()
            .max(1.0);
        let dt_s = self.config.control_step_s / substeps;
        let mut termination = None;
        for _ in 0..substeps as usize {
            let limit = self.config.bank_limit_rad;
            self.bank_rad = (self.bank_rad + bank_rate_radps * dt_s).clamp(-limit, limit);
            let controls = self.controls();
            let env = Environment::new(&self.atmosphere, &self.wind, self.loaded.scenario.gravity);
            let mut system = DynamicsSystem {
                model: &self.model,
                controls: &controls,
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
            if let Some(contact) = self.contact() {
                termination = Some(contact);
                break;
            }
        }
        self.update_snapshot();
        let step_s = self.config.control_step_s;
        termination = termination.or_else(|| self.limit_violation(step_s));
        self.config.outcome(
            self.energy_height_m() - energy_before_m,
            &(self.state.position_ned_m - position_before),
            termination,
            self.time_s,
        )
    }

    /// Ground or wingtip contact at the current state.
    fn contact(&self) -> Option<Termination> {
        let h = height_m(&self.state.position_ned_m);
        let floor = self.stop.ground_height_m;
        if !h.is_finite() {
            return Some(Termination::Diverged);
        }
        if h <= floor {
            return Some(Termination::GroundContact);
        }
        let tip_drop_m =
            self.half_span_m * self.bank_rad.sin().abs() * self.state.flight_path_rad.cos();
        (self.stop.wingtip_contact && h - tip_drop_m <= floor)
            .then_some(Termination::WingtipContact)
    }

    /// Stall (timed), overload and divergence after a step of `step_s`.
    fn limit_violation(&mut self, step_s: f64) -> Option<Termination> {
        let v = self.state.airspeed_mps;
        if !(v.is_finite() && v <= self.stop.max_airspeed_mps) {
            return Some(Termination::Diverged);
        }
        if let Some(limit) = self.stop.max_load_factor
            && self.snapshot.load_factor > limit
        {
            return Some(Termination::Overload);
        }
        if v < self.stop.stall_speed_factor * self.stall_speed_mps() {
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

/// The scenario's start, its height, airspeed and heading offset by `dh`, `dv`, `dpsi`.
fn start_state(
    loaded: &LoadedScenario,
    dh: f64,
    dv: f64,
    dpsi: f64,
) -> Result<PointMassState, ScenarioError> {
    let initial = &loaded.scenario.initial;
    let condition = FlightCondition {
        position_ned_m: Vector3::new(initial.north_m, initial.east_m, -(initial.altitude_m + dh)),
        airspeed_mps: initial.airspeed_mps + dv,
        heading_rad: initial.heading_deg.to_radians() + dpsi,
        flight_path_rad: initial.flight_path_deg.to_radians(),
        bank_rad: 0.0,
    };
    PointMassState::from_condition(&condition)
        .map_err(|e| ScenarioError::invalid(&loaded.path, "initial", e.to_string()))
}

/// `∂|W_h|/∂h` from the wind and its Jacobian, 1/s: the shear an onboard estimator would report
/// (`h = −z`, so `∂/∂h = −∂/∂z`); 0 in calm air.
pub(crate) fn horizontal_speed_gradient(
    wind: &Vector3<f64>,
    jacobian: &nalgebra::Matrix3<f64>,
) -> f64 {
    let speed = wind.xy().norm();
    if speed < 1e-9 {
        return 0.0;
    }
    let d_dz = jacobian.column(2);
    -(wind.x * d_dz[0] + wind.y * d_dz[1]) / speed
}

pub(crate) fn clip_unit(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// N point-mass aircraft stepped together, with gymnasium's "next step" autoreset: the step
/// after a sub-environment's episode ended resets it (its action is ignored, its reward is 0,
/// and neither flag is set) and returns the reset observation.
#[derive(Debug, Clone)]
pub struct VecPointMassEnv {
    envs: Vec<PointMassEnv>,
    needs_reset: Vec<bool>,
}

/// Sub-environments from which the vector env steps in parallel (rayon); fewer are stepped in a
/// loop. Assumed: below 8 aircraft the thread hand-off (~10 µs) costs more than it saves.
const PARALLEL_FROM: usize = 8;

impl VecPointMassEnv {
    /// `count` copies of `env`.
    pub fn new(env: PointMassEnv, count: usize) -> Self {
        Self {
            envs: vec![env; count],
            needs_reset: vec![false; count],
        }
    }

    /// The sub-environments.
    pub fn envs(&self) -> &[PointMassEnv] {
        &self.envs
    }

    /// Number of aircraft.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// No aircraft.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Resets every aircraft; sub-environment `i` is seeded with `seed + i` when `seed` is given.
    ///
    /// # Errors
    /// As [`PointMassEnv::reset`].
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), ScenarioError> {
        for (i, env) in self.envs.iter_mut().enumerate() {
            env.reset(seed.map(|s| s.wrapping_add(i as u64)))?;
        }
        self.needs_reset.fill(false);
        Ok(())
    }

    /// Writes every observation into `out` (row-major, `len() × observation_len`).
    pub fn observe(&self, out: &mut [f32]) {
        let n = self.envs.first().map_or(0, |e| e.config.observation_len());
        for (env, row) in self.envs.iter().zip(out.chunks_mut(n)) {
            env.observe(row);
        }
    }

    /// Steps every aircraft with its row of `actions` (`len() × ACTION_LEN`), writing the
    /// observations, rewards, terminations and truncations.
    pub fn step(
        &mut self,
        actions: &[f64],
        observations: &mut [f32],
        rewards: &mut [f64],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) {
        use rayon::prelude::*;
        let n = self.envs.first().map_or(0, |e| e.config.observation_len());
        let mut outcomes = vec![(0.0, false, false); self.envs.len()];
        let work = |((((env, needs_reset), action), obs), outcome): SubStep<'_>| {
            *outcome = step_or_reset(env, needs_reset, action, obs);
        };
        if self.envs.len() >= PARALLEL_FROM {
            self.envs
                .par_iter_mut()
                .zip(self.needs_reset.par_iter_mut())
                .zip(actions.par_chunks(ACTION_LEN))
                .zip(observations.par_chunks_mut(n))
                .zip(outcomes.par_iter_mut())
                .for_each(work);
        } else {
            self.envs
                .iter_mut()
                .zip(self.needs_reset.iter_mut())
                .zip(actions.chunks(ACTION_LEN))
                .zip(observations.chunks_mut(n))
                .zip(outcomes.iter_mut())
                .for_each(work);
        }
        for (i, (reward, term, trunc)) in outcomes.into_iter().enumerate() {
            rewards[i] = reward;
            terminated[i] = term;
            truncated[i] = trunc;
        }
    }
}

/// One sub-environment's share of a vector step: the aircraft, its reset flag, its action row,
/// its observation row and its (reward, terminated, truncated).
type SubStep<'a> = (
    (
        ((&'a mut PointMassEnv, &'a mut bool), &'a [f64]),
        &'a mut [f32],
    ),
    &'a mut (f64, bool, bool),
);

/// A step, or the reset of an aircraft whose episode ended on the previous step (next-step
/// autoreset: reward 0, neither flag set).
fn step_or_reset(
    env: &mut PointMassEnv,
    needs_reset: &mut bool,
    action: &[f64],
    observation: &mut [f32],
) -> (f64, bool, bool) {
    let outcome = if *needs_reset {
        // A reset of a loaded scenario fails only for an unbuildable randomised start; the
        // previous state is kept then.
        let _ = env.reset(None);
        *needs_reset = false;
        (0.0, false, false)
    } else {
        let outcome = env.step([action[0], action[1]]);
        let term = outcome.termination.is_some();
        *needs_reset = term || outcome.truncated;
        (outcome.reward, term, outcome.truncated)
    };
    env.observe(observation);
    outcome
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use soar_scenario::overrides::Override;

    use super::*;

    fn sachs(overrides: &[&str]) -> LoadedScenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/sachs-albatross-log-shear.ron");
        let overrides: Vec<Override> = overrides.iter().map(|s| s.parse().unwrap()).collect();
        soar_scenario::load_scenario(&path, &overrides).unwrap()
    }

    fn env_of(loaded: LoadedScenario) -> PointMassEnv {
        let config = EnvConfig::for_scenario(&loaded);
        PointMassEnv::new(loaded, config).unwrap()
    }

    /// The energy reward telescopes: its sum over an episode is the change of air-relative
    /// energy height, to rounding (1e-9 m over 50 steps of ~1e-2 m each).
    #[test]
    fn energy_rewards_sum_to_the_energy_height_change() {
        let mut env = env_of(sachs(&[]));
        let weight_n = env.model().mass_kg() * STANDARD_GRAVITY_MPS2;
        let start_m = env.snapshot().energy.air_relative_j / weight_n;
        let mut total_m = 0.0;
        for k in 0..50 {
            total_m += env.step([0.1, if k < 10 { 0.3 } else { 0.0 }]).reward;
        }
        let end_m = env.snapshot().energy.air_relative_j / weight_n;
        assert!(
            (total_m - (end_m - start_m)).abs() < 1e-9,
            "{total_m} vs {}",
            end_m - start_m
        );
    }

    /// In still air nothing feeds the air-relative energy: dE/dt = −D·V < 0, so every step of a
    /// glide loses energy (the reward is negative), whatever the lift and bank.
    #[test]
    fn a_glide_in_still_air_loses_energy_every_step() {
        let mut env = env_of(sachs(&["wind=Still", "initial.altitude_m=200.0"]));
        for k in 0..40 {
            let outcome = env.step([(k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()]);
            assert!(outcome.reward < 0.0, "step {k}: {outcome:?}");
            assert!(outcome.termination.is_none(), "step {k}: {outcome:?}");
        }
    }

    /// The same seed and actions give the same observations bit for bit, and a randomised start
    /// differs between seeds.
    #[test]
    fn same_seed_same_observations() {
        let loaded = sachs(&[]);
        let config = EnvConfig {
            randomize_height_m: 2.0,
            randomize_airspeed_mps: 1.0,
            ..EnvConfig::for_scenario(&loaded)
        };
        let mut a = PointMassEnv::new(loaded.clone(), config).unwrap();
        let mut b = PointMassEnv::new(loaded, config).unwrap();
        let trace = |env: &mut PointMassEnv, seed| {
            env.reset(Some(seed)).unwrap();
            let mut out = vec![0f32; BASE_OBSERVATION_LEN];
            let mut all = Vec::new();
            for k in 0..30 {
                env.step([0.2, if k % 7 == 0 { 0.5 } else { -0.1 }]);
                env.observe(&mut out);
                all.extend(out.iter().map(|x| x.to_bits()));
            }
            all
        };
        assert_eq!(trace(&mut a, 7), trace(&mut b, 7));
        assert_ne!(trace(&mut a, 7), trace(&mut b, 8));
    }

    /// Next-step autoreset: the step after a termination returns the reset state with reward 0
    /// and no flags; a vector of one steps like the single environment until then.
    #[test]
    fn vector_env_resets_on_the_step_after_the_end() {
        // Full down-lift in a steep dive from 20 m ends at the 1.5-m floor within seconds.
        let mut single = env_of(sachs(&["initial.flight_path_deg=-30.0"]));
        let mut vector = VecPointMassEnv::new(single.clone(), 1);
        let (mut obs_single, mut obs_vector) = ([0f32; 7], [0f32; 7]);
        let (mut reward, mut term, mut trunc) = ([0.0], [false], [false]);
        let action = [-1.0, 0.0];
        let mut ended = false;
        for _ in 0..200 {
            let outcome = single.step(action);
            single.observe(&mut obs_single);
            vector.step(&action, &mut obs_vector, &mut reward, &mut term, &mut trunc);
            assert_eq!(obs_single, obs_vector);
            assert_eq!(reward[0], outcome.reward);
            if outcome.termination.is_some() {
                assert_eq!(outcome.termination, Some(Termination::GroundContact));
                ended = true;
                break;
            }
        }
        assert!(ended && term[0]);
        vector.step(&action, &mut obs_vector, &mut reward, &mut term, &mut trunc);
        single.reset(None).unwrap();
        single.observe(&mut obs_single);
        assert_eq!((reward[0], term[0], trunc[0]), (0.0, false, false));
        assert_eq!(obs_single, obs_vector);
    }

    fn refused(config: EnvConfig, loaded: LoadedScenario) -> String {
        match PointMassEnv::new(loaded, config) {
            Ok(_) => panic!("accepted"),
            Err(e) => e.to_string(),
        }
    }

    /// Sachs' start is 20 m up over a 1.5-m floor: a height randomisation of 18.5 m or more
    /// would start some seeds on the ground, and is refused at construction naming the
    /// constructor's argument; 18 m is flown from every seed.
    #[test]
    fn a_start_randomised_below_the_floor_is_refused() {
        let loaded = sachs(&[]);
        let with = |h: f64| EnvConfig {
            randomize_height_m: h,
            ..EnvConfig::for_scenario(&loaded)
        };
        let message = refused(with(18.5), loaded.clone());
        assert!(
            message.contains("randomize_height_m") && message.contains("stop.ground_height_m"),
            "{message}"
        );
        let mut env = PointMassEnv::new(loaded.clone(), with(18.0)).unwrap();
        for seed in 0..200 {
            env.reset(Some(seed)).unwrap();
            assert!(height_m(&env.state().position_ned_m) > 1.5);
        }
    }

    /// An airspeed half-width of the start's airspeed or more (or one past the maximum
    /// airspeed) is refused naming `randomize_airspeed_mps`, not `initial` in some reset.
    #[test]
    fn an_airspeed_randomisation_too_wide_for_the_start_is_refused() {
        let loaded = sachs(&[]);
        let with = |v: f64| EnvConfig {
            randomize_airspeed_mps: v,
            ..EnvConfig::for_scenario(&loaded)
        };
        for v in [16.0, 40.0, 1e9] {
            let message = refused(with(v), loaded.clone());
            assert!(
                message.contains("randomize_airspeed_mps") && !message.contains("field `initial`"),
                "{v}: {message}"
            );
        }
        assert!(PointMassEnv::new(loaded.clone(), with(15.0)).is_ok());
    }

    /// The heading's half-width is named as the Python argument, in degrees.
    #[test]
    fn a_bad_heading_randomisation_names_the_argument_in_degrees() {
        let loaded = sachs(&[]);
        for bad in [-0.5, f64::NAN, f64::INFINITY] {
            let config = EnvConfig {
                randomize_heading_rad: bad,
                ..EnvConfig::for_scenario(&loaded)
            };
            let message = refused(config, loaded.clone());
            assert!(message.contains("randomize_heading_deg"), "{message}");
        }
        let config = EnvConfig {
            randomize_heading_rad: -(10f64.to_radians()),
            ..EnvConfig::for_scenario(&loaded)
        };
        let message = refused(config, loaded);
        assert!(message.contains("found -10"), "{message}");
    }

    /// A sub-step of 1e-12 s (or a control step of 1e9 s) would take 10^11 sub-steps per step
    /// and never return: refused naming `substep_s`.
    #[test]
    fn a_sub_step_count_that_would_never_return_is_refused() {
        let loaded = sachs(&[]);
        for (control_step_s, substep_s) in [(0.1, 1e-12), (1e9, 0.05)] {
            let config = EnvConfig {
                control_step_s,
                substep_s,
                ..EnvConfig::for_scenario(&loaded)
            };
            let message = refused(config, loaded.clone());
            assert!(
                message.contains("substep_s") && message.contains("sub-steps"),
                "{message}"
            );
        }
        let config = EnvConfig {
            substep_s: 1e-6,
            ..EnvConfig::for_scenario(&loaded)
        };
        assert!(PointMassEnv::new(loaded, config).is_ok());
    }
}
