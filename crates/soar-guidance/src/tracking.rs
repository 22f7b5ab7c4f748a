//! Flying an optimal dynamic-soaring cycle: a phase-locked tracker of a periodic reference
//! (soar-trajopt's optimum, computed when the controller is built) for the point mass
//! ([`PointMassCycleTracker`]) and the 6-DoF model through the thesis' inner loops
//! ([`SixDofCycleTracker`]).
//!
//! **The reference.** A [`ReferenceCycle`] is the optimum's time history over one period `T`:
//! height `h_r`, airspeed `V_r`, air-relative flight-path angle `γ_r` and heading `ψ_r`, lift
//! coefficient `CL_r`, bank `μ_r` and load factor `n_r`. This crate never runs the optimizer (it
//! sits beside soar-trajopt, not above it): the spec asks the caller for the cycle through
//! [`BuildContext::optimal_cycle`](crate::BuildContext), and the scenario pipeline answers with
//! soar-trajopt's solution for the scenario's own airframe, wind, atmosphere and limits.
//!
//! **Phase, not clock.** The tracker keeps a phase `τ ∈ [0, T)`: the point of the reference the
//! aircraft is at. At engagement `τ` is the reference point nearest the aircraft (over the whole
//! cycle); afterwards each update advances `τ` by between 0.3 and 3 times the elapsed time,
//! choosing the advance whose reference point is nearest the aircraft in the normalised distance
//!
//! ```text
//! d² = ((h − h_r)/σ_h)² + ((γ − γ_r)/σ_γ)² + (wrap(ψ − ψ_r)/σ_ψ)²
//! ```
//!
//! with `σ_h` a quarter of the cycle's height swing, `σ_γ` half its largest |γ| and `σ_ψ` half
//! its heading swing (each with a floor, 1 m, 0.1 rad, 0.3 rad). A late aircraft (slower than the
//! optimum) thus slows the phase and rejoins the cycle where it is, instead of chasing a clock;
//! an early one speeds it up. Each wrap of `τ` past `T` counts a cycle.
//!
//! **The law** (feedforward of the optimum plus feedback on the deviation). The point-mass
//! equations (wind-axis form, soar-dynamics) give the normal load the aircraft must carry in the
//! vertical plane and across it:
//!
//! ```text
//! g·n·cos μ = V γ̇ + g cos γ + (wind terms),   g·n·sin μ = V cos γ ψ̇ + (wind terms)
//! ```
//!
//! Written about the reference (whose `n_r`, `μ_r` already contain the wind terms at the
//! reference state), with the commanded rates
//!
//! ```text
//! γ_c = γ_r + atan(k_h (h_r − h) / V),   γ̇_c = γ̇_r + k_γ (γ_c − γ),   ψ̇_c = ψ̇_r + k_ψ wrap(ψ_r − ψ)
//! n_v = n_r cos μ_r + (V γ̇_c − V_r γ̇_r)/g + cos γ − cos γ_r
//! n_h = n_r sin μ_r + (V cos γ ψ̇_c − V_r cos γ_r ψ̇_r)/g
//! ```
//!
//! the commanded load factor is `n = √(n_v² + n_h²)`, the bank `μ = atan2(n_h, n_v)` (within the
//! bank limit), and the lift coefficient `CL = n·(m g/S)/(½ ρ V²)` within the lift limits; the
//! wing loading `m g/S` is read off the reference itself (`CL_r ½ρ_r V_r² / n_r`). On the
//! reference every feedback term is zero and the tracker reproduces the optimum's `CL_r`, `μ_r`.
//! The energy is not fed back: an unpowered glider cannot add energy, and in a wind above the
//! cycle's minimum the same path harvests a surplus that shows as a faster cycle (the phase
//! follows it). That is the point of flying the minimum-wind cycle's path: of all periodic
//! cycles at that wind it is the one with the largest margin.
//!
//! **6-DoF.** The commanded `CL` becomes an angle of attack through the measured lift,
//! `α_c = α + (CL_c − CL_measured)/CL_α` (so the airframe's own lift curve, trim and flap effects
//! need no model), capped at `alpha_max_rad`; the elevator is the trim elevator of `α_c` (the
//! airframe's linear pitching moment, `δe = −(Cm_0 + Cm_α α_c)/Cm_δe`) plus the cascade's pitch
//! loop on `θ_c = θ + α_c − α` (so the loop's error is the angle-of-attack error), the
//! aileron flies the bank through its bank loop ([`Autopilot`]), and the rudder coordinates the
//! turn: the cascade's sideslip loop plus a yaw-rate loop on the body yaw rate at which the
//! sideslip stays constant,
//!
//! ```text
//! r_c = p tan α + g cos θ sin φ / (V cos α),   δr = PID_β(−β) + k_r (r_c − r)
//! ```
//!
//! (β̇ = 0 in the body-axis side-force equation without side force; `r_c − r ≈ β̇ / cos α`, so
//! the loop acts before the sideslip has built up), within the sideslip loop's travel and rate
//! limits. The cycle reverses its bank at 8 m/s at the top, where the heading turns at 30–45°/s:
//! the sideslip loop alone, acting on β itself, lets 20° of sideslip build up there.
//! Rotational inertia, the surface travel and rate limits and the loops' lag are what stand
//! between this and the point mass: docs/thesis-comparison.md measures them.

use serde::{Deserialize, Serialize};

use crate::autopilot::{AutopilotCommand, AutopilotConfig, LateralMode, VerticalMode};
use crate::error::{GuidanceError, Result, finite, in_range, positive};
use crate::observation::{Observation, STANDARD_GRAVITY_MPS2};
use crate::pid::wrap_pi;
use crate::{Autopilot, Controller, ControllerStatus, PointMassCommand, SurfaceCommand};
use soar_dynamics::{AnyPropulsion, PointMassControls, Propulsion};

/// Which optimal cycle the tracker flies (soar-trajopt's objectives).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum CycleObjective {
    /// The cycle of the weakest wind of the scenario's profile (scaled by `k ≤ 1`), its path
    /// flown in the scenario's wind: the periodic cycle with the largest energy margin there.
    #[default]
    MinWind,
    /// The fastest mean progress towards where the wind comes from, periodic at the wind.
    Upwind,
    /// The fastest mean progress 90° right of downwind (summary.json's positive crosswind).
    Crosswind,
    /// The fastest mean progress downwind.
    Downwind,
    /// The fastest mean progress along a bearing, degrees clockwise from north.
    Progress(f64),
}

/// What the tracker asks of the optimizer (the scenario supplies airframe, wind and air).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleRequest {
    /// The objective.
    pub objective: CycleObjective,
    /// Lowest height of the centre of gravity, m.
    pub lowest_altitude_m: f64,
    /// Keep the lower wingtip above the surface too.
    pub wingtip_clearance: bool,
    /// Largest lift coefficient the cycle may use (`None`: the airframe's polar limit).
    pub lift_coefficient_max: Option<f64>,
    /// Largest |bank|, rad.
    pub bank_max_rad: f64,
}

/// Answers a [`CycleRequest`] with the optimal cycle, or says why there is none.
pub type CycleSource<'a> = &'a dyn Fn(&CycleRequest) -> std::result::Result<ReferenceCycle, String>;

/// One point of a reference cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceSample {
    /// Time from the start of the cycle, s.
    pub t_s: f64,
    /// Height of the centre of gravity, m.
    pub height_m: f64,
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle, rad.
    pub flight_path_rad: f64,
    /// Air-relative heading, rad (unwrapped).
    pub heading_rad: f64,
    /// Lift coefficient.
    pub lift_coefficient: f64,
    /// Bank angle, rad.
    pub bank_rad: f64,
    /// Normal load factor L/(m g).
    pub load_factor: f64,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
}

/// A periodic reference: the optimum's time history over one period (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceCycle {
    samples: Vec<ReferenceSample>,
    period_s: f64,
    wing_loading_n_m2: f64,
    height_range_m: (f64, f64),
    sigma: [f64; 3],
    /// What the cycle is, for the user (objective, wind scale, lowest point).
    pub description: String,
}

/// The reference and its rates at one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// The interpolated sample.
    pub sample: ReferenceSample,
    /// dγ/dt, rad/s.
    pub flight_path_rate_radps: f64,
    /// dψ/dt, rad/s.
    pub heading_rate_radps: f64,
}

impl ReferenceCycle {
    /// Validates a time history: at least 4 samples, times strictly increasing from 0 to at most
    /// `period_s`, every value finite, a positive lift coefficient somewhere (for the wing
    /// loading).
    ///
    /// # Errors
    /// [`GuidanceError`] naming `reference.samples` or `reference.period_s`.
    pub fn new(
        samples: Vec<ReferenceSample>,
        period_s: f64,
        description: impl Into<String>,
    ) -> Result<Self> {
        positive("reference.period_s", period_s)?;
        if samples.len() < 4 {
            return Err(GuidanceError::TooFew {
                field: "reference.samples".to_owned(),
                min: 4,
                len: samples.len(),
            });
        }
        let ordered = samples.windows(2).all(|w| w[1].t_s > w[0].t_s);
        if samples[0].t_s != 0.0
            || !ordered
            || samples[samples.len() - 1].t_s > period_s * 1.000_001
        {
            return Err(GuidanceError::Inconsistent {
                field: "reference.samples".to_owned(),
                expected: "times strictly increasing from 0 to at most the period".to_owned(),
            });
        }
        for s in &samples {
            for (name, v) in [
                ("height_m", s.height_m),
                ("airspeed_mps", s.airspeed_mps),
                ("flight_path_rad", s.flight_path_rad),
                ("heading_rad", s.heading_rad),
                ("lift_coefficient", s.lift_coefficient),
                ("bank_rad", s.bank_rad),
                ("load_factor", s.load_factor),
                ("density_kg_m3", s.density_kg_m3),
            ] {
                finite(&format!("reference.samples.{name}"), v)?;
            }
            positive("reference.samples.airspeed_mps", s.airspeed_mps)?;
            positive("reference.samples.density_kg_m3", s.density_kg_m3)?;
        }
        // Wing loading from the sample carrying the most lift (best conditioned).
        let loaded = samples
            .iter()
            .max_by(|a, b| a.lift_coefficient.total_cmp(&b.lift_coefficient))
            .filter(|s| s.lift_coefficient > 0.05 && s.load_factor > 0.05)
            .ok_or_else(|| GuidanceError::Inconsistent {
                field: "reference.samples.lift_coefficient".to_owned(),
                expected: "a positive lift coefficient and load factor somewhere on the cycle"
                    .to_owned(),
            })?;
        let wing_loading_n_m2 =
            loaded.lift_coefficient * 0.5 * loaded.density_kg_m3 * loaded.airspeed_mps.powi(2)
                / loaded.load_factor;
        let (h_min, h_max) = min_max(samples.iter().map(|s| s.height_m));
        let gamma_max = samples
            .iter()
            .map(|s| s.flight_path_rad.abs())
            .fold(0.0, f64::max);
        let (psi_min, psi_max) = min_max(samples.iter().map(|s| s.heading_rad));
        // A looping cycle turns through 2π: its heading swing is then a half turn at most.
        let psi_swing = (psi_max - psi_min).min(std::f64::consts::PI);
        let sigma = [
            (0.25 * (h_max - h_min)).max(1.0),
            (0.5 * gamma_max).max(0.1),
            (0.5 * psi_swing).max(0.3),
        ];
        Ok(Self {
            samples,
            period_s,
            wing_loading_n_m2,
            height_range_m: (h_min, h_max),
            sigma,
            description: description.into(),
        })
    }

    /// The period, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The samples.
    pub fn samples(&self) -> &[ReferenceSample] {
        &self.samples
    }

    /// The lowest and highest heights of the cycle, m.
    pub fn height_range_m(&self) -> (f64, f64) {
        self.height_range_m
    }

    /// Wing loading m g / S implied by the reference, N/m².
    pub fn wing_loading_n_m2(&self) -> f64 {
        self.wing_loading_n_m2
    }

    /// The reference at phase `tau_s` (wrapped into the period), linearly interpolated, with its
    /// rates from the bracketing samples.
    pub fn at(&self, tau_s: f64) -> ReferencePoint {
        let t = tau_s.rem_euclid(self.period_s);
        let s = &self.samples;
        let n = s.len();
        // The segment [i, i+1]; past the last sample the segment closes onto the first one a
        // period later (heading continued by the cycle's net turn).
        let i = s.partition_point(|x| x.t_s <= t).saturating_sub(1);
        let a = s[i];
        let b = if i + 1 < n {
            s[i + 1]
        } else {
            // The heading closes modulo a turn (a looping cycle gains 2π per period).
            ReferenceSample {
                t_s: self.period_s,
                heading_rad: a.heading_rad + wrap_pi(s[0].heading_rad - a.heading_rad),
                ..s[0]
            }
        };
        let span = (b.t_s - a.t_s).max(1e-9);
        let w = ((t - a.t_s) / span).clamp(0.0, 1.0);
        let lerp = |x: f64, y: f64| x + w * (y - x);
        let sample = ReferenceSample {
            t_s: t,
            height_m: lerp(a.height_m, b.height_m),
            airspeed_mps: lerp(a.airspeed_mps, b.airspeed_mps),
            flight_path_rad: lerp(a.flight_path_rad, b.flight_path_rad),
            heading_rad: lerp(a.heading_rad, b.heading_rad),
            lift_coefficient: lerp(a.lift_coefficient, b.lift_coefficient),
            bank_rad: lerp(a.bank_rad, b.bank_rad),
            load_factor: lerp(a.load_factor, b.load_factor),
            density_kg_m3: lerp(a.density_kg_m3, b.density_kg_m3),
        };
        ReferencePoint {
            sample,
            flight_path_rate_radps: (b.flight_path_rad - a.flight_path_rad) / span,
            heading_rate_radps: (b.heading_rad - a.heading_rad) / span,
        }
    }

    /// Normalised squared distance of an observed state from the reference point (module docs).
    pub fn distance_sq(&self, observation: &Observation, point: &ReferenceSample) -> f64 {
        let [sh, sg, sp] = self.sigma;
        let dh = (observation.height_m() - point.height_m) / sh;
        let dg = (observation.flight_path_air_rad - point.flight_path_rad) / sg;
        let dp = wrap_pi(observation.heading_air_rad - point.heading_rad) / sp;
        dh * dh + dg * dg + dp * dp
    }

    /// The phase (s) of the reference point nearest the observation, over the whole cycle.
    pub fn nearest_phase_s(&self, observation: &Observation) -> f64 {
        self.samples
            .iter()
            .map(|s| (s.t_s, self.distance_sq(observation, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0.0, |(t, _)| t)
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// Feedback gains of the tracker (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackingGains {
    /// Height error → flight-path correction `atan(k_h Δh / V)`, 1/s.
    pub height_per_s: f64,
    /// Flight-path error → flight-path rate, 1/s.
    pub flight_path_per_s: f64,
    /// Heading error → heading rate, 1/s.
    pub heading_per_s: f64,
}

impl Default for TrackingGains {
    /// Assumed, and tuned on the thesis' Albatross UAV and Sachs' albatross (docs/tracking.md):
    /// the γ loop's 0.5-s time constant is a tenth of the cycles' climb or dive (≈ 5 s), and
    /// the height loop is four times slower than it, so the two do not fight. The heading gain
    /// is 1 s⁻¹, near the 0.7 s⁻¹ heading hold of Joseph (2021) Table 3.5.
    fn default() -> Self {
        Self {
            height_per_s: 0.5,
            flight_path_per_s: 2.0,
            heading_per_s: 1.0,
        }
    }
}

impl TrackingGains {
    fn validate(&self, field: &str) -> Result<()> {
        for (name, v) in [
            ("height_per_s", self.height_per_s),
            ("flight_path_per_s", self.flight_path_per_s),
            ("heading_per_s", self.heading_per_s),
        ] {
            in_range(&format!("{field}.{name}"), v, 0.0, 50.0, "in [0, 50]")?;
        }
        Ok(())
    }
}

/// Default margin of the 6-DoF tracker's angle-of-attack command below the stall, degrees.
/// Measured, not assumed: the thesis' Albatross UAV at the top of its optimal cycle (8.1 m/s,
/// 75° bank, 0.5 g, where the elevator's authority is least) overshoots the commanded α by
/// 2.1–2.2°; with a 1° margin it reached 11.6° against the 10.4° stall for about a second of every
/// cycle. A 3° margin keeps it at 9.5°, and its weakest sustained wind is unchanged: still the
/// optimizer's own minimum (docs/thesis-comparison.md).
pub const SIX_DOF_ALPHA_MARGIN_DEG: f64 = 3.0;

/// The optimal-cycle tracker as written in a scenario file (for either model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalCycleSpec {
    /// Which optimal cycle (default: the minimum-wind cycle's path).
    #[serde(default)]
    pub objective: CycleObjective,
    /// The cycle's lowest point (centre of gravity), m above the surface.
    pub lowest_altitude_m: f64,
    /// Keep the lower wingtip above the surface as well (default true).
    #[serde(default = "yes")]
    pub wingtip_clearance: bool,
    /// How far below the airframe's largest lift coefficient the cycle stays, so that the
    /// tracker has lift left to correct with (default 0.1 for the 6-DoF model — about 1° of α —
    /// and 0 for the point mass; assumed).
    #[serde(default)]
    pub lift_margin: Option<f64>,
    /// Largest |bank| the tracker commands, degrees (default 80, the optimizer's own default
    /// limit). The reference cycle is solved with 10° less ([`BANK_MARGIN_DEG`]), so that the
    /// tracker has bank left to correct with.
    #[serde(default = "default_bank_max_deg")]
    pub bank_max_deg: f64,
    /// Seconds of powered flight at the start, tracking the cycle with the throttle open (the
    /// thesis' start: 14 s at 50 %).
    #[serde(default)]
    pub powered_duration_s: f64,
    /// Throttle during the powered start, 0…1.
    #[serde(default)]
    pub powered_throttle: f64,
    /// Feedback gains.
    #[serde(default)]
    pub gains: TrackingGains,
    /// How far ahead on the cycle the feedforward load and bank are read, s (default 0 for the
    /// point mass, whose bank and lift act at once, and [`SIX_DOF_PREVIEW_S`] for the 6-DoF model).
    #[serde(default)]
    pub preview_s: Option<f64>,
    /// The 6-DoF inner loops (pitch, bank, sideslip); `None`: the cascade's defaults with the
    /// pitch limits opened to ±85° (a dive is steeper than the thesis' −17°) and the bank limit
    /// at `bank_max_deg`. Not accepted for the point mass.
    #[serde(default)]
    pub autopilot: Option<AutopilotConfig>,
    /// Angle-of-attack limit of the 6-DoF tracker, rad (`None`: [`SIX_DOF_ALPHA_MARGIN_DEG`]
    /// below the airframe's stall).
    #[serde(default)]
    pub alpha_max_rad: Option<f64>,
    /// Controller period, s (default 0.02 s, 50 Hz).
    #[serde(default = "crate::waypoint::default_period_s")]
    pub period_s: f64,
    /// The cycle to track, given (`None`: the optimizer solves it from the scenario at build;
    /// `soar optimize` writes its optimum here in optimal.ron). `objective`, `lowest_altitude_m`,
    /// `wingtip_clearance` and `lift_margin` then describe how it was solved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<crate::TabulatedReference>,
}

fn yes() -> bool {
    true
}

fn default_bank_max_deg() -> f64 {
    80.0
}

/// How far below the tracker's bank limit the reference cycle stays, degrees (assumed: the
/// heading corrections of the tracker need about 10° at the cycles' bottom turns).
pub const BANK_MARGIN_DEG: f64 = 10.0;

/// Default preview of the 6-DoF tracker, s (assumed, tuned on the thesis' Albatross UAV: about
/// the time its bank loop takes to roll 30°).
pub const SIX_DOF_PREVIEW_S: f64 = 0.4;

/// Default lift margin of the 6-DoF tracker (spec docs).
pub const SIX_DOF_LIFT_MARGIN: f64 = 0.1;

impl OptimalCycleSpec {
    fn validate(&self) -> Result<()> {
        finite("optimal_cycle.lowest_altitude_m", self.lowest_altitude_m)?;
        in_range(
            "optimal_cycle.bank_max_deg",
            self.bank_max_deg,
            20.0,
            85.0,
            "in [20, 85] degrees",
        )?;
        if let Some(m) = self.lift_margin {
            in_range("optimal_cycle.lift_margin", m, 0.0, 1.0, "in [0, 1]")?;
        }
        in_range(
            "optimal_cycle.powered_duration_s",
            self.powered_duration_s,
            0.0,
            1e6,
            "a finite number >= 0",
        )?;
        in_range(
            "optimal_cycle.powered_throttle",
            self.powered_throttle,
            0.0,
            1.0,
            "in [0, 1]",
        )?;
        positive("optimal_cycle.period_s", self.period_s)?;
        if let Some(p) = self.preview_s {
            in_range("optimal_cycle.preview_s", p, 0.0, 5.0, "in [0, 5] s")?;
        }
        self.gains.validate("optimal_cycle.gains")
    }

    /// The optimizer request this tracker makes: its floor, wingtip clearance, bank limit less
    /// [`BANK_MARGIN_DEG`], and the largest lift `cl_max` less its lift margin.
    pub fn request(&self, cl_max: Option<f64>, default_margin: f64) -> CycleRequest {
        let margin = self.lift_margin.unwrap_or(default_margin);
        CycleRequest {
            objective: self.objective,
            lowest_altitude_m: self.lowest_altitude_m,
            wingtip_clearance: self.wingtip_clearance,
            lift_coefficient_max: cl_max.map(|c| c - margin),
            bank_max_rad: (self.bank_max_deg - BANK_MARGIN_DEG).to_radians(),
        }
    }
}

/// Asks `source` for the cycle, turning a refusal into a build error that says why.
pub(crate) fn reference_for(
    spec: &OptimalCycleSpec,
    source: Option<CycleSource<'_>>,
    cl_max: Option<f64>,
    default_margin: f64,
) -> Result<ReferenceCycle> {
    spec.validate()?;
    if let Some(table) = &spec.reference {
        return table.cycle();
    }
    let source = source.ok_or_else(|| GuidanceError::Inconsistent {
        field: "optimal_cycle".to_owned(),
        expected: "an optimizer in the build context (the scenario layer provides it)".to_owned(),
    })?;
    source(&spec.request(cl_max, default_margin)).map_err(|reason| GuidanceError::NoOptimalCycle {
        field: "optimal_cycle".to_owned(),
        reason,
    })
}

/// What the tracker commands at one update, before the model's own mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackCommand {
    /// Lift coefficient.
    pub lift_coefficient: f64,
    /// Bank, rad.
    pub bank_rad: f64,
    /// Throttle, 0…1.
    pub throttle: f64,
    /// The reference point tracked.
    pub reference: ReferenceSample,
}

/// The model-independent part: phase and the law of the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleTracker {
    reference: ReferenceCycle,
    gains: TrackingGains,
    bank_max_rad: f64,
    lift_range: (f64, f64),
    powered_duration_s: f64,
    powered_throttle: f64,
    preview_s: f64,
    captured: bool,
    energy_at_last_wrap_m: Option<f64>,
    last_energy_height_m: f64,
    start_time_s: Option<f64>,
    phase_s: f64,
    cycles: u32,
    last: Option<ReferenceSample>,
}

/// Phase advance per unit time the tracker may choose, (slowest, fastest).
const PHASE_RATE_RANGE: (f64, f64) = (0.3, 3.0);
/// Largest heading-rate correction, rad/s (assumed: 20°/s, below the thesis' 25°/s turn-rate
/// limit of Table 3.5).
const HEADING_CORRECTION_MAX_RADPS: f64 = 0.35;
/// Largest change of the specific energy between two passes through the cycle's start, as a
/// fraction of it, at which the tracker counts itself on the cycle (assumed: 1 %, half the
/// 2 % margin of the minimum-wind criterion).
const CAPTURE_ENERGY_FRACTION: f64 = 0.01;
/// Candidate advances evaluated per update (odd: the nominal rate 1 is one of them).
const PHASE_CANDIDATES: usize = 28;

impl CycleTracker {
    /// A tracker of `reference` (lift range `(cl_min, cl_max)` of the model it commands).
    pub fn new(
        reference: ReferenceCycle,
        spec: &OptimalCycleSpec,
        lift_range: (f64, f64),
        default_preview_s: f64,
    ) -> Result<Self> {
        spec.validate()?;
        Ok(Self {
            reference,
            gains: spec.gains,
            bank_max_rad: spec.bank_max_deg.to_radians(),
            lift_range,
            powered_duration_s: spec.powered_duration_s,
            powered_throttle: spec.powered_throttle,
            preview_s: spec.preview_s.unwrap_or(default_preview_s),
            captured: false,
            energy_at_last_wrap_m: None,
            last_energy_height_m: 0.0,
            start_time_s: None,
            phase_s: 0.0,
            cycles: 0,
            last: None,
        })
    }

    /// The reference.
    pub fn reference(&self) -> &ReferenceCycle {
        &self.reference
    }

    /// The phase, s into the cycle.
    pub fn phase_s(&self) -> f64 {
        self.phase_s
    }

    /// Completed cycles (wraps of the phase).
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// Advances the phase to the reference point nearest the aircraft (module docs).
    fn update_phase(&mut self, observation: &Observation, dt_s: f64) {
        if self.start_time_s.is_none() {
            self.start_time_s = Some(observation.time_s);
            self.phase_s = self.reference.nearest_phase_s(observation);
            return;
        }
        let (slow, fast) = PHASE_RATE_RANGE;
        let mut best = (f64::INFINITY, self.phase_s + dt_s);
        for k in 0..PHASE_CANDIDATES {
            let rate = slow + (fast - slow) * k as f64 / (PHASE_CANDIDATES - 1) as f64;
            let tau = self.phase_s + rate * dt_s;
            let d = self
                .reference
                .distance_sq(observation, &self.reference.at(tau).sample);
            if d < best.0 {
                best = (d, tau);
            }
        }
        let period = self.reference.period_s();
        self.phase_s = best.1;
        if self.phase_s >= period {
            self.phase_s -= period;
            // Cycles count from capture: the first pass through the cycle's start whose
            // air-relative energy differs from the previous pass's by less than
            // CAPTURE_ENERGY_FRACTION, so that the start's transient (a powered climb, a surplus
            // being spent) is not cycle 1.
            let e = self.last_energy_height_m;
            if !self.captured {
                self.captured = self
                    .energy_at_last_wrap_m
                    .is_some_and(|previous| (e - previous).abs() < CAPTURE_ENERGY_FRACTION * e);
            }
            self.energy_at_last_wrap_m = Some(e);
            if self.captured {
                self.cycles += 1;
            }
        }
    }

    /// One update: phase, then lift coefficient, bank and throttle.
    pub fn command(&mut self, observation: &Observation, dt_s: f64) -> TrackCommand {
        self.update_phase(observation, dt_s);
        let point = self.reference.at(self.phase_s);
        let r = point.sample;
        let g = STANDARD_GRAVITY_MPS2;
        let gains = self.gains;
        let v = observation.airspeed_mps.max(1.0);
        let gamma = observation.flight_path_air_rad;
        // Energy above the reference's at this phase is flown as height above its path (at the
        // reference's airspeed): a surplus is then spent where the shear is weaker.
        let energy_height_m = observation.height_m() + v * v / (2.0 * g);
        let reference_energy_height_m = r.height_m + r.airspeed_mps.powi(2) / (2.0 * g);
        let surplus_m = energy_height_m - reference_energy_height_m;
        self.last_energy_height_m = energy_height_m;
        let target_height_m = if surplus_m >= 0.0 {
            r.height_m + surplus_m
        } else {
            // A deficit lowers the path in proportion to the height above the cycle's lowest
            // point: the bottom stays where it was designed, the top comes down by the deficit
            // and is reached at the reference's airspeed.
            let (low, high) = self.reference.height_range_m();
            let above = ((r.height_m - low) / (high - low).max(1.0)).clamp(0.0, 1.0);
            r.height_m + surplus_m * above
        };
        let gamma_c = r.flight_path_rad
            + (gains.height_per_s * (target_height_m - observation.height_m()) / v).atan();
        // The same path at the aircraft's own speed: the reference's rates scale with V / V_r
        // (the path's curvature is what is tracked, not its clock).
        let speed_ratio = v / r.airspeed_mps;
        let gamma_rate_c = point.flight_path_rate_radps * speed_ratio
            + gains.flight_path_per_s * (gamma_c - gamma);
        // The heading correction is limited to HEADING_CORRECTION_MAX_RADPS, so that a start far
        // off the cycle's heading turns onto it instead of banking to the limit.
        let heading_rate_c = point.heading_rate_radps * speed_ratio
            + (gains.heading_per_s * wrap_pi(r.heading_rad - observation.heading_air_rad))
                .clamp(-HEADING_CORRECTION_MAX_RADPS, HEADING_CORRECTION_MAX_RADPS);
        // The load and bank of the optimum `preview_s` ahead: the feedforward leads by the time
        // the model needs to roll and pitch onto it.
        let ahead = self.reference.at(self.phase_s + self.preview_s).sample;
        let (sin_mu_r, cos_mu_r) = ahead.bank_rad.sin_cos();
        let n_vertical = ahead.load_factor * cos_mu_r
            + (v * gamma_rate_c - r.airspeed_mps * point.flight_path_rate_radps) / g
            + gamma.cos()
            - r.flight_path_rad.cos();
        let n_horizontal = ahead.load_factor * sin_mu_r
            + (v * gamma.cos() * heading_rate_c
                - r.airspeed_mps * r.flight_path_rad.cos() * point.heading_rate_radps)
                / g;
        let demanded_bank = n_horizontal.atan2(n_vertical);
        let bank = demanded_bank.clamp(-self.bank_max_rad, self.bank_max_rad);
        // At the bank limit the vertical plane wins: the load that carries the vertical demand
        // at the limited bank (the turn is then slower than asked).
        let n = if bank == demanded_bank {
            n_vertical.hypot(n_horizontal)
        } else {
            n_vertical / bank.cos()
        };
        let dynamic_pressure = 0.5 * observation.air_density_kg_m3 * v * v;
        let lift_coefficient = (n * self.reference.wing_loading_n_m2() / dynamic_pressure)
            .clamp(self.lift_range.0, self.lift_range.1);
        let elapsed = observation.time_s - self.start_time_s.unwrap_or(observation.time_s);
        // The powered start adds energy only while the aircraft has less than the cycle's.
        let throttle = if elapsed < self.powered_duration_s && surplus_m < 0.0 {
            self.powered_throttle
        } else {
            0.0
        };
        self.last = Some(r);
        TrackCommand {
            lift_coefficient,
            bank_rad: bank,
            throttle,
            reference: r,
        }
    }

    /// The log status.
    pub fn status(&self) -> ControllerStatus {
        ControllerStatus {
            phase: if self.captured { "track" } else { "engage" },
            target_heading_rad: self
                .last
                .map(|r| r.heading_rad.rem_euclid(std::f64::consts::TAU)),
            target_altitude_m: self.last.map(|r| r.height_m),
            target_climb_rate_mps: self.last.map(|r| r.airspeed_mps * r.flight_path_rad.sin()),
            waypoint_index: None,
            cycle_count: self.cycles,
        }
    }

    /// Back to the state before engagement.
    pub fn reset(&mut self) {
        self.start_time_s = None;
        self.phase_s = 0.0;
        self.cycles = 0;
        self.captured = false;
        self.energy_at_last_wrap_m = None;
        self.last_energy_height_m = 0.0;
        self.last = None;
    }
}

/// The optimal-cycle tracker on the point mass: the law's CL and bank, directly.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMassCycleTracker {
    tracker: CycleTracker,
    propulsion: AnyPropulsion,
    period_s: f64,
}

impl PointMassCycleTracker {
    /// Builds the tracker for a point mass whose polar allows `cl_min..=cl_max` and whose
    /// throttle is flown as `propulsion`'s thrust at the present airspeed and density.
    ///
    /// # Errors
    /// An invalid spec, or an `autopilot` section (the point mass has no inner loops).
    pub fn new(
        reference: ReferenceCycle,
        spec: &OptimalCycleSpec,
        lift_range: (f64, f64),
        propulsion: AnyPropulsion,
    ) -> Result<Self> {
        if spec.autopilot.is_some() || spec.alpha_max_rad.is_some() {
            return Err(GuidanceError::Inconsistent {
                field: "optimal_cycle.autopilot".to_owned(),
                expected: "no autopilot or alpha_max_rad for the point mass, which flies CL and \
                           bank directly"
                    .to_owned(),
            });
        }
        Ok(Self {
            tracker: CycleTracker::new(reference, spec, lift_range, 0.0)?,
            propulsion,
            period_s: spec.period_s,
        })
    }

    /// The model-independent tracker.
    pub fn tracker(&self) -> &CycleTracker {
        &self.tracker
    }
}

impl Controller for PointMassCycleTracker {
    type Controls = PointMassCommand;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> PointMassCommand {
        let c = self.tracker.command(observation, dt_s);
        PointMassCommand::Direct(PointMassControls {
            lift_coefficient: c.lift_coefficient,
            bank_rad: c.bank_rad,
            thrust_n: self.propulsion.thrust_n(
                observation.airspeed_mps,
                c.throttle,
                observation.air_density_kg_m3,
            ),
        })
    }

    fn status(&self) -> ControllerStatus {
        self.tracker.status()
    }

    fn reset(&mut self) {
        self.tracker.reset();
    }

    fn period_s(&self) -> f64 {
        self.period_s
    }
}

/// What the 6-DoF tracker needs of the airframe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofLift {
    /// Lift-curve slope CL_α, 1/rad.
    pub lift_slope_per_rad: f64,
    /// Largest lift coefficient (stall).
    pub cl_max: f64,
    /// Stall angle of attack, rad.
    pub stall_alpha_rad: f64,
    /// Elevator that trims the pitching moment at zero angle of attack (no rotation), rad.
    pub trim_elevator_at_zero_alpha_rad: f64,
    /// Change of that trim elevator per radian of angle of attack, `−Cm_α / Cm_δe`.
    pub trim_elevator_per_alpha: f64,
}

impl SixDofLift {
    /// The elevator that trims the pitching moment at `alpha_rad` (linear model).
    pub fn trim_elevator_rad(&self, alpha_rad: f64) -> f64 {
        self.trim_elevator_at_zero_alpha_rad + self.trim_elevator_per_alpha * alpha_rad
    }
}

/// The optimal-cycle tracker on the 6-DoF model (module docs: CL → α through the measured lift,
/// then the cascade's pitch, bank and sideslip loops).
#[derive(Debug, Clone, PartialEq)]
pub struct SixDofCycleTracker {
    tracker: CycleTracker,
    autopilot: Autopilot,
    lift: SixDofLift,
    alpha_max_rad: f64,
    period_s: f64,
    /// The rudder of the last update, yaw-right positive (for the rate limit), rad.
    last_rudder_yaw_right_rad: Option<f64>,
}

/// Gain of the 6-DoF tracker's turn coordination, rad of rudder per rad/s of yaw-rate error
/// (`δr = PID_β + k_r (r_c − r)`, module docs). Measured, not assumed: on the thesis' Albatross
/// UAV at 8.03 m/s (its optimum's minimum wind, issue 16) the sideslip loop alone lets β reach
/// 22° (RMS 9.4°) at the slow top of every cycle, with the rudder at its stop, and the tracker
/// passes the bottom with its lower wingtip at 1.24 m against the optimum's 3.05 m. With
/// `k_r` = 1, 2, 3 and 5 s the lowest wingtip is 2.13, 2.31, 2.37 and 2.48 m; 3 s (RMS β 6.8°,
/// peak 19.7°) is kept because 5 s reverses the rudder 2.3 times a second against 1.6.
pub const SIX_DOF_TURN_COORDINATION_S: f64 = 3.0;

impl SixDofCycleTracker {
    /// Builds the tracker.
    ///
    /// # Errors
    /// An invalid spec or autopilot, or a non-physical lift slope.
    pub fn new(
        reference: ReferenceCycle,
        spec: &OptimalCycleSpec,
        lift: SixDofLift,
    ) -> Result<Self> {
        positive("optimal_cycle.lift_slope_per_rad", lift.lift_slope_per_rad)?;
        let autopilot = spec.autopilot.unwrap_or_else(|| {
            let cascade = AutopilotConfig::default();
            let surface = cascade.bank.output_max;
            AutopilotConfig {
                pitch_min_rad: -85f64.to_radians(),
                pitch_max_rad: 85f64.to_radians(),
                bank_limit_rad: spec.bank_max_deg.to_radians(),
                // A stiffer bank loop than the cascade's 0.5 / 0.1 / 0.3 (tuned for heading
                // changes in level flight): the cycle reverses its bank by 130° in about a second
                // at the bottom and the top. Measured on the thesis' Albatross UAV at 30 ft/s
                // (issue 16): kp 0.5 ends in ground contact in the fourth cycle, kp 1 to 3
                // sustain 30 cycles; kp 2 / kd 0.5 is the middle of that range.
                bank: crate::pid::PidConfig {
                    rate_limit_per_s: cascade.bank.rate_limit_per_s,
                    ..crate::pid::PidConfig::new(2.0, 0.1, 0.5, -surface, surface)
                },
                // The tracker limits α itself (alpha_max_rad); the cascade's limit assumes a
                // pitch command on top of a flight-path one.
                alpha_limit_rad: None,
                ..cascade
            }
        });
        let alpha_max_rad = spec
            .alpha_max_rad
            .unwrap_or(lift.stall_alpha_rad - SIX_DOF_ALPHA_MARGIN_DEG.to_radians());
        finite("optimal_cycle.alpha_max_rad", alpha_max_rad)?;
        Ok(Self {
            tracker: CycleTracker::new(reference, spec, (-0.5, lift.cl_max), SIX_DOF_PREVIEW_S)?,
            autopilot: Autopilot::new(autopilot, "optimal_cycle.autopilot")?,
            lift,
            alpha_max_rad,
            period_s: spec.period_s,
            last_rudder_yaw_right_rad: None,
        })
    }

    /// The model-independent tracker.
    pub fn tracker(&self) -> &CycleTracker {
        &self.tracker
    }

    /// The sideslip loop's rudder plus the turn coordination (module docs). At zero sideslip
    /// and without side force the sideslip equation reads `β̇ = p sin α − r cos α + g cos θ sin φ
    /// / V` (wind-axes force equations, Stevens, Lewis & Johnson, *Aircraft Control and
    /// Simulation*, 3rd ed., ch. 2), so `r_c = p tan α + g cos θ sin φ / (V cos α)` keeps it at
    /// zero; `r_c − r` is flown with gain [`SIX_DOF_TURN_COORDINATION_S`], and the sum keeps the
    /// sideslip loop's travel and rate limits.
    fn coordinated_rudder_rad(
        &mut self,
        o: &Observation,
        sideslip_rudder_rad: f64,
        dt_s: f64,
    ) -> f64 {
        let config = self.autopilot.config();
        let yaw_right = config.signs.rudder_yaw_right;
        let limits = config.sideslip;
        let (p, r) = (o.body_rates_radps.x, o.body_rates_radps.z);
        let v = o.airspeed_mps.max(1.0);
        // Floored at cos 84° (assumed): the coordination is meaningless in a deep stall, and the
        // floor keeps r_c finite there instead of dividing by cos 90° = 0.
        let cos_alpha = o.alpha_rad.cos().max(0.1);
        let r_c = p * o.alpha_rad.tan()
            + STANDARD_GRAVITY_MPS2 * o.pitch_rad.cos() * o.roll_rad.sin() / (v * cos_alpha);
        let demanded = (yaw_right * sideslip_rudder_rad + SIX_DOF_TURN_COORDINATION_S * (r_c - r))
            .clamp(limits.output_min, limits.output_max);
        let rudder = match (self.last_rudder_yaw_right_rad, limits.rate_limit_per_s) {
            (Some(last), Some(rate)) if dt_s > 0.0 => {
                last + (demanded - last).clamp(-rate * dt_s, rate * dt_s)
            }
            _ => demanded,
        };
        let rudder = if rudder.is_finite() {
            rudder
        } else {
            self.last_rudder_yaw_right_rad.unwrap_or(0.0)
        };
        self.last_rudder_yaw_right_rad = Some(rudder);
        yaw_right * rudder
    }
}

impl Controller for SixDofCycleTracker {
    type Controls = SurfaceCommand;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> SurfaceCommand {
        let c = self.tracker.command(observation, dt_s);
        let o = observation;
        let v = o.airspeed_mps.max(1.0);
        let dynamic_pressure = 0.5 * o.air_density_kg_m3 * v * v;
        let measured_cl =
            o.load_factor * self.tracker.reference().wing_loading_n_m2() / dynamic_pressure;
        let alpha_c = (o.alpha_rad
            + (c.lift_coefficient - measured_cl) / self.lift.lift_slope_per_rad)
            .min(self.alpha_max_rad);
        let command = AutopilotCommand {
            vertical: VerticalMode::Pitch {
                pitch_rad: o.pitch_rad + (alpha_c - o.alpha_rad),
            },
            lateral: LateralMode::Bank {
                bank_rad: c.bank_rad,
            },
            throttle: c.throttle,
        };
        // The trim elevator of the commanded α as feedforward: the pitch loop then corrects only
        // what the linear moment model misses (and damps the pitch rate).
        let mut surfaces = self.autopilot.update(&command, o, dt_s);
        surfaces.elevator_rad += self.lift.trim_elevator_rad(alpha_c);
        surfaces.rudder_rad = self.coordinated_rudder_rad(o, surfaces.rudder_rad, dt_s);
        surfaces
    }

    fn status(&self) -> ControllerStatus {
        self.tracker.status()
    }

    fn reset(&mut self) {
        self.tracker.reset();
        self.autopilot.reset();
        self.last_rudder_yaw_right_rad = None;
    }

    fn period_s(&self) -> f64 {
        self.period_s
    }
}
