//! The optimal-control problem: aircraft, air, wind, cycle, constraints and objective.

use serde::{Deserialize, Serialize};
use soar_atmosphere::{Atmosphere, AtmosphereModel, WindModel};
use soar_dynamics::{PointMassModel, QuadraticPolar};

use crate::error::TrajoptError;
use crate::model::Profile;

/// The glider as a point mass (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aircraft {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Reference (wing) area, m².
    pub wing_area_m2: f64,
    /// Wing span, m (for the wingtip clearance only).
    pub span_m: f64,
    /// Drag polar `CD = cd_min + k·(CL − cl_at_min_drag)²` and its CL limits.
    pub polar: QuadraticPolar,
}

impl Aircraft {
    /// The aircraft of a soar-dynamics point-mass model (its propulsion is not used: a cycle is
    /// unpowered) with the given span.
    pub fn from_point_mass(model: &PointMassModel, span_m: f64) -> Self {
        Self {
            mass_kg: model.mass_kg(),
            wing_area_m2: model.area_m2(),
            span_m,
            polar: *model.polar(),
        }
    }
}

/// The air's density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Air {
    /// One density at every height.
    ConstantDensity {
        /// kg/m³.
        density_kg_m3: f64,
    },
    /// Density from an atmosphere model at the height (above mean sea level = the ground).
    Atmosphere(AtmosphereModel),
}

/// How the heading closes over one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Turn {
    /// `ψ(T) = ψ(0)`: a weaving, travelling cycle.
    Weave,
    /// `ψ(T) = ψ(0) + 2π·N`: N full turns (negative: to the left).
    Loops(i32),
}

/// Whether the ground track closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Closure {
    /// Horizontal position free at the end: the cycle travels.
    Travelling,
    /// The cycle returns to its start point over the ground.
    Closed,
}

/// What is optimised.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Objective {
    /// The smallest wind scale `k` such that `k·W(h)` admits the periodic cycle.
    MinWind,
    /// The largest mean ground velocity along a bearing (degrees clockwise from north), periodic
    /// (energy-neutral) at `k = 1`.
    Progress {
        /// Bearing of the desired progress, degrees clockwise from north.
        bearing_deg: f64,
    },
    /// The largest air-relative energy gain per cycle `½·m·(V(T)² − V(0)²)` at `k = 1`, with
    /// height, γ and ψ periodic and the airspeed free at both ends (the period bounds limit it).
    Energy,
}

impl Objective {
    /// A short name (`min-wind`, `progress`, `energy`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::MinWind => "min-wind",
            Self::Progress { .. } => "progress",
            Self::Energy => "energy",
        }
    }
}

/// Path and period constraints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Smallest normal load factor L/(m·g) (default −2).
    pub load_factor_min: f64,
    /// Largest normal load factor (default 5).
    pub load_factor_max: f64,
    /// Lowest height of the centre of gravity, m (default 0).
    pub floor_height_m: f64,
    /// Also keep the lower wingtip above the floor: `h − (b/2)·|sin μ·cos γ| ≥ floor`
    /// (default false).
    pub wingtip_clearance: bool,
    /// Shortest period, s (default 1).
    pub period_min_s: f64,
    /// Longest period, s (default 120).
    pub period_max_s: f64,
    /// Largest |bank|, rad (default 80°).
    pub bank_max_rad: f64,
    /// Largest |γ|, rad (default 80°: the wind-axis equations are singular at 90°).
    pub flight_path_max_rad: f64,
    /// Largest airspeed, m/s (default 150).
    pub airspeed_max_mps: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            load_factor_min: -2.0,
            load_factor_max: 5.0,
            floor_height_m: 0.0,
            wingtip_clearance: false,
            period_min_s: 1.0,
            period_max_s: 120.0,
            bank_max_rad: 80f64.to_radians(),
            flight_path_max_rad: 80f64.to_radians(),
            airspeed_max_mps: 150.0,
        }
    }
}

/// One periodic dynamic-soaring cycle to optimise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// The glider.
    pub aircraft: Aircraft,
    /// The air's density.
    pub air: Air,
    /// Constant gravity, m/s².
    pub gravity_mps2: f64,
    /// The wind `W(h)` (scaled by `k`): Still, Uniform, LinearGradient, LogarithmicShear or
    /// PowerLaw.
    pub wind: WindModel,
    /// Heading closure.
    pub turn: Turn,
    /// Ground-track closure.
    pub closure: Closure,
    /// Objective.
    pub objective: Objective,
    /// Constraints.
    pub limits: Limits,
}

fn finite_positive(field: &str, v: f64) -> Result<(), TrajoptError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(TrajoptError::invalid(field, "finite and > 0", v))
    }
}

fn finite(field: &str, v: f64) -> Result<(), TrajoptError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(TrajoptError::invalid(field, "finite", v))
    }
}

impl Problem {
    /// Density at height `h`, kg/m³.
    pub(crate) fn density_kg_m3(&self, h: f64) -> f64 {
        match &self.air {
            Air::ConstantDensity { density_kg_m3 } => *density_kg_m3,
            Air::Atmosphere(m) => m.state(h).density_kg_m3,
        }
    }

    /// Checks every field's domain, naming the first that fails.
    pub fn validate(&self) -> Result<(), TrajoptError> {
        let a = &self.aircraft;
        finite_positive("aircraft.mass_kg", a.mass_kg)?;
        finite_positive("aircraft.wing_area_m2", a.wing_area_m2)?;
        if !(a.span_m.is_finite() && a.span_m >= 0.0) {
            return Err(TrajoptError::invalid(
                "aircraft.span_m",
                "finite and >= 0",
                a.span_m,
            ));
        }
        let p = &a.polar;
        if !(p.cd_min.is_finite() && p.cd_min >= 0.0) {
            return Err(TrajoptError::invalid(
                "aircraft.polar.cd_min",
                "finite and >= 0",
                p.cd_min,
            ));
        }
        if !(p.k.is_finite() && p.k >= 0.0) {
            return Err(TrajoptError::invalid(
                "aircraft.polar.k",
                "finite and >= 0",
                p.k,
            ));
        }
        finite("aircraft.polar.cl_at_min_drag", p.cl_at_min_drag)?;
        finite("aircraft.polar.cl_min", p.cl_min)?;
        finite("aircraft.polar.cl_max", p.cl_max)?;
        if p.cl_min >= p.cl_max {
            return Err(TrajoptError::invalid(
                "aircraft.polar.cl_min",
                format!("< aircraft.polar.cl_max = {}", p.cl_max),
                p.cl_min,
            ));
        }
        if let Air::ConstantDensity { density_kg_m3 } = self.air {
            finite_positive("air.density_kg_m3", density_kg_m3)?;
        }
        finite_positive("gravity_mps2", self.gravity_mps2)?;
        Profile::from_wind(&self.wind)?;
        if let Turn::Loops(0) = self.turn {
            return Err(TrajoptError::invalid(
                "turn",
                "Weave or Loops(N) with N != 0",
                "Loops(0)",
            ));
        }
        if let Objective::Progress { bearing_deg } = self.objective {
            finite("objective.bearing_deg", bearing_deg)?;
        }
        let l = &self.limits;
        finite("limits.load_factor_min", l.load_factor_min)?;
        finite("limits.load_factor_max", l.load_factor_max)?;
        if l.load_factor_min >= l.load_factor_max {
            return Err(TrajoptError::invalid(
                "limits.load_factor_min",
                format!("< limits.load_factor_max = {}", l.load_factor_max),
                l.load_factor_min,
            ));
        }
        finite("limits.floor_height_m", l.floor_height_m)?;
        finite_positive("limits.period_min_s", l.period_min_s)?;
        finite_positive("limits.period_max_s", l.period_max_s)?;
        if l.period_min_s >= l.period_max_s {
            return Err(TrajoptError::invalid(
                "limits.period_min_s",
                format!("< limits.period_max_s = {}", l.period_max_s),
                l.period_min_s,
            ));
        }
        if !(l.bank_max_rad.is_finite() && l.bank_max_rad > 0.0 && l.bank_max_rad < 1.5) {
            return Err(TrajoptError::invalid(
                "limits.bank_max_rad",
                "in (0, 1.5) rad",
                l.bank_max_rad,
            ));
        }
        if !(l.flight_path_max_rad.is_finite()
            && l.flight_path_max_rad > 0.0
            && l.flight_path_max_rad < 1.5)
        {
            return Err(TrajoptError::invalid(
                "limits.flight_path_max_rad",
                "in (0, 1.5) rad (the equations are singular at 90°)",
                l.flight_path_max_rad,
            ));
        }
        finite_positive("limits.airspeed_max_mps", l.airspeed_max_mps)?;
        let rho = self.density_kg_m3(l.floor_height_m);
        if !(rho.is_finite() && rho > 0.0) {
            return Err(TrajoptError::invalid(
                "air",
                "a positive density at the floor height",
                rho,
            ));
        }
        Ok(())
    }

    /// Obvious infeasibility, before any solve: the constraint that cannot hold.
    pub(crate) fn check_feasible(&self) -> Result<(), TrajoptError> {
        let p = &self.aircraft.polar;
        let l = &self.limits;
        if p.cl_max <= 0.0 {
            return Err(TrajoptError::infeasible(
                "aircraft.polar.cl_max",
                format!(
                    "cl_max = {} gives no positive lift to hold the weight",
                    p.cl_max
                ),
            ));
        }
        if l.load_factor_max < 1.0 {
            return Err(TrajoptError::infeasible(
                "limits.load_factor_max",
                format!(
                    "{} < 1: the mean lift over a cycle must carry the weight",
                    l.load_factor_max
                ),
            ));
        }
        let (profile, _) = Profile::from_wind(&self.wind)?;
        if matches!(profile, Profile::Still | Profile::Uniform { .. }) {
            // No gradient at any height: a uniform wind is still air seen from a moving frame.
            return Err(TrajoptError::infeasible(
                "wind",
                "the wind is the same at every height (still or uniform): it is still air seen \
                 from a moving frame, with no gradient to harvest energy from",
            ));
        }
        let grad = profile.max_gradient_above(l.floor_height_m);
        if grad <= 0.0 {
            let reason = match profile {
                Profile::Linear { top_m, .. } if top_m <= l.floor_height_m => format!(
                    "the floor ({} m) is above the sheared layer (top {} m): no wind gradient to soar on",
                    l.floor_height_m, top_m
                ),
                _ => "the wind has no gradient above the floor: no energy to harvest".to_owned(),
            };
            return Err(TrajoptError::infeasible("limits.floor_height_m", reason));
        }
        // The most lift the wing can give: CL_max at the largest airspeed, in the densest air a
        // cycle can reach (at the floor). A cycle needs lift of at least its weight somewhere.
        let weight = self.aircraft.mass_kg * self.gravity_mps2;
        let rho = self.density_kg_m3(l.floor_height_m);
        let max_lift =
            0.5 * rho * l.airspeed_max_mps.powi(2) * self.aircraft.wing_area_m2 * p.cl_max;
        if max_lift < weight {
            return Err(TrajoptError::infeasible(
                "aircraft.polar.cl_max",
                format!(
                    "the largest lift, CL_max = {} at the largest airspeed {} m/s, is {:.4} N, \
                     less than the weight {:.4} N",
                    p.cl_max, l.airspeed_max_mps, max_lift, weight
                ),
            ));
        }
        // The airframe's own time scale V/g (V the 1-g minimum-drag speed): a "cycle" much
        // shorter cannot exchange height and speed, and its closure would be trivially exact.
        let time_scale_s = self.reference_airspeed_mps() / 1.4 / self.gravity_mps2;
        if time_scale_s.is_finite() && l.period_min_s < 0.1 * time_scale_s {
            return Err(TrajoptError::invalid(
                "limits.period_min_s",
                format!(
                    ">= {:.3} s (a tenth of the airframe's time scale V/g = {:.3} s)",
                    0.1 * time_scale_s,
                    time_scale_s
                ),
                l.period_min_s,
            ));
        }
        Ok(())
    }

    /// A reference airspeed: 1.4 × the 1-g minimum-drag speed at the floor, m/s.
    pub(crate) fn reference_airspeed_mps(&self) -> f64 {
        let p = &self.aircraft.polar;
        let cl_md = if p.k > 0.0 {
            (p.cd_min / p.k + p.cl_at_min_drag * p.cl_at_min_drag).sqrt()
        } else {
            p.cl_max
        }
        .clamp(0.2 * p.cl_max, 0.9 * p.cl_max);
        let rho = self.density_kg_m3(self.limits.floor_height_m);
        1.4 * (2.0 * self.aircraft.mass_kg * self.gravity_mps2
            / (rho * self.aircraft.wing_area_m2 * cl_md))
            .sqrt()
    }
}
