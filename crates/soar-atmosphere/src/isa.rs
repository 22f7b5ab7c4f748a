//! The U.S. Standard Atmosphere 1976 (ISA) from −5 km to 86 km, with a temperature offset.
//!
//! Equations (U.S. Standard Atmosphere 1976, eqs. 18, 23, 33a, 33b): with geopotential altitude
//! `H = r0·z/(r0 + z)`, in a layer with base `H_b`, `T_b`, `P_b` and lapse `L_b`:
//! `T = T_b + L_b·(H − H_b)`, `P = P_b·(T_b/T)^(g0′M0/(R*·L_b))` for `L_b ≠ 0` and
//! `P = P_b·exp(−g0′M0·(H − H_b)/(R*·T_b))` for `L_b = 0`; `ρ = P/(R·T)`, `a = √(γRT)`,
//! `μ = β·T^1.5/(T + S)`.

use serde::{Deserialize, Serialize};

use crate::error::finite;
use crate::{Atmosphere, AtmosphereError, AtmosphereState};

/// Effective Earth radius for the geopotential altitude, m (U.S. Standard Atmosphere 1976, eq. 18).
pub const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Standard gravity g0′, m/s² (U.S. Standard Atmosphere 1976, Table 2).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.806_65;
/// Universal gas constant R*, J/(kmol·K) (U.S. Standard Atmosphere 1976, Table 2).
pub const UNIVERSAL_GAS_CONSTANT_J_KMOL_K: f64 = 8_314.32;
/// Sea-level mean molecular weight M0, kg/kmol (U.S. Standard Atmosphere 1976, Table 3).
pub const MOLECULAR_WEIGHT_KG_KMOL: f64 = 28.964_4;
/// Specific gas constant of dry air R = R*/M0, J/(kg·K) (≈ 287.0531; U.S. Standard Atmosphere 1976).
pub const GAS_CONSTANT_J_KG_K: f64 = UNIVERSAL_GAS_CONSTANT_J_KMOL_K / MOLECULAR_WEIGHT_KG_KMOL;
/// Ratio of specific heats γ of air (U.S. Standard Atmosphere 1976, eq. 50).
pub const HEAT_CAPACITY_RATIO: f64 = 1.4;
/// Sutherland's constant β, kg/(s·m·K^½) (U.S. Standard Atmosphere 1976, eq. 51).
pub const SUTHERLAND_BETA: f64 = 1.458e-6;
/// Sutherland's temperature S, K (U.S. Standard Atmosphere 1976, eq. 51).
pub const SUTHERLAND_TEMPERATURE_K: f64 = 110.4;

/// Lowest geometric altitude the model evaluates, m; below it the state is held.
///
/// Assumed, because the 1976 tables start at −5 km and the first layer's linear law is
/// meaningful only a few kilometres below sea level.
pub const MIN_ALTITUDE_M: f64 = -5_000.0;
/// Top of the defined 1976 temperature profile (geometric 86 km = geopotential 84.852 km), m.
pub const MAX_DEFINED_ALTITUDE_M: f64 = 86_000.0;
/// Highest geometric altitude the model evaluates, m; above it the 86 km state is held.
///
/// The 1976 standard's upper atmosphere (86–1000 km) is a diffusive model with varying molecular
/// weight, which this crate does not implement; holding the 86 km values (lead's design
/// decision) keeps every output finite and positive, and no soaring flight gets near it.
pub const MAX_ALTITUDE_M: f64 = MAX_DEFINED_ALTITUDE_M;

/// g0′·M0/R*, K/m: the hydrostatic constant of the 1976 standard (34.163 195 K/km).
const HYDROSTATIC_K_PER_M: f64 =
    STANDARD_GRAVITY_MPS2 * MOLECULAR_WEIGHT_KG_KMOL / UNIVERSAL_GAS_CONSTANT_J_KMOL_K;

/// One layer of the 1976 standard: base geopotential altitude, base temperature, lapse rate and
/// base pressure.
#[derive(Debug, Clone, Copy)]
struct Layer {
    base_geopotential_m: f64,
    base_temperature_k: f64,
    lapse_k_per_m: f64,
    base_pressure_pa: f64,
    /// `g0′M0/(R*·L)`, the exponent of eq. 33a (infinite in an isothermal layer, where it is not
    /// used), and `L/T_b`, 1/m: computed once here rather than divided out at every evaluation.
    pressure_exponent: f64,
    lapse_over_base_temperature_per_m: f64,
}

impl Layer {
    const fn new(
        base_geopotential_m: f64,
        base_temperature_k: f64,
        lapse_k_per_m: f64,
        base_pressure_pa: f64,
    ) -> Self {
        Self {
            base_geopotential_m,
            base_temperature_k,
            lapse_k_per_m,
            base_pressure_pa,
            pressure_exponent: HYDROSTATIC_K_PER_M / lapse_k_per_m,
            lapse_over_base_temperature_per_m: lapse_k_per_m / base_temperature_k,
        }
    }
}

/// The seven layers to 84.852 km geopotential, plus the 84.852 km base (the 86 km state).
///
/// Base altitudes H_b and lapse rates L_M,b: U.S. Standard Atmosphere 1976, Table 4. Base
/// temperatures follow from them (T_M,b). Base pressures P_b: the values published with the
/// standard (101 325; 22 632.06; 5 474.889; 868.0187; 110.9063; 66.938 87; 3.956 420;
/// 0.373 383 6 Pa); the test `base_pressures_are_continuous` recomputes each from the layer below.
/// The eighth entry (84.852 km, 186.946 K) is the top of the profile; the altitude is clamped to it.
const LAYERS: [Layer; 8] = [
    Layer::new(0.0, 288.15, -0.0065, 101_325.0),
    Layer::new(11_000.0, 216.65, 0.0, 22_632.06),
    Layer::new(20_000.0, 216.65, 0.001, 5_474.889),
    Layer::new(32_000.0, 228.65, 0.0028, 868.018_7),
    Layer::new(47_000.0, 270.65, 0.0, 110.906_3),
    Layer::new(51_000.0, 270.65, -0.0028, 66.938_87),
    Layer::new(71_000.0, 214.65, -0.002, 3.956_420),
    Layer::new(84_852.0, 186.946, 0.0, 0.373_383_6),
];

/// Lowest standard temperature of the profile (held above 86 km), K.
const MIN_STANDARD_TEMPERATURE_K: f64 = 186.946;

/// Geopotential altitude H = r0·h/(r0 + h) for a geometric altitude h, both m
/// (U.S. Standard Atmosphere 1976, eq. 18).
#[must_use]
pub fn geopotential_altitude_m(geometric_altitude_m: f64) -> f64 {
    EARTH_RADIUS_M * geometric_altitude_m / (EARTH_RADIUS_M + geometric_altitude_m)
}

/// The U.S. Standard Atmosphere 1976, optionally offset in temperature (ISA+ΔT).
///
/// * 0 to 86 km geometric: the seven geopotential layers of the standard (temperature linear in
///   geopotential altitude, hydrostatic pressure with constant molecular weight).
/// * −5 km to 0 m: the first layer continued downwards. Below −5 km the −5 km state is held.
/// * Above 86 km: the 86 km state (186.946 K, 0.373 38 Pa) is held. The standard's (diffusive)
///   upper atmosphere is not modelled.
/// * ISA+ΔT: the temperature is `T_std(h) + ΔT`; the pressure is the standard pressure at `h`
///   (so `h` acts as a pressure altitude, as in performance work); density, speed of sound and
///   viscosity follow from the offset temperature.
/// * A NaN altitude gives a NaN state (the only input with no defined behaviour).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Isa1976Spec", into = "Isa1976Spec")]
pub struct Isa1976 {
    temperature_offset_k: f64,
}

/// The file form of [`Isa1976`], validated on conversion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Isa1976Spec {
    /// ISA+ΔT temperature offset, K (default 0).
    #[serde(default)]
    pub temperature_offset_k: f64,
}

impl TryFrom<Isa1976Spec> for Isa1976 {
    type Error = AtmosphereError;
    fn try_from(spec: Isa1976Spec) -> Result<Self, Self::Error> {
        Self::new(spec.temperature_offset_k)
    }
}

impl From<Isa1976> for Isa1976Spec {
    fn from(model: Isa1976) -> Self {
        Self {
            temperature_offset_k: model.temperature_offset_k,
        }
    }
}

impl Default for Isa1976 {
    fn default() -> Self {
        Self::standard()
    }
}

impl Isa1976 {
    /// The standard day (ΔT = 0).
    #[must_use]
    pub const fn standard() -> Self {
        Self {
            temperature_offset_k: 0.0,
        }
    }

    /// ISA+ΔT. `temperature_offset_k` must be finite and keep every temperature of the profile
    /// above 0 K (ΔT > −186.946 K).
    pub fn new(temperature_offset_k: f64) -> Result<Self, AtmosphereError> {
        let field = "isa1976.temperature_offset_k";
        finite(field, temperature_offset_k)?;
        if temperature_offset_k <= -MIN_STANDARD_TEMPERATURE_K {
            return Err(AtmosphereError::parameter(
                field,
                "an offset > -186.946 K (the coldest standard temperature)",
                temperature_offset_k,
            ));
        }
        Ok(Self {
            temperature_offset_k,
        })
    }

    /// The temperature offset ΔT, K.
    #[must_use]
    pub const fn temperature_offset_k(&self) -> f64 {
        self.temperature_offset_k
    }

    /// Standard temperature (without offset) and pressure at a geometric altitude.
    #[inline]
    fn standard_temperature_pressure(altitude_m: f64) -> (f64, f64) {
        let h = altitude_m.clamp(MIN_ALTITUDE_M, MAX_ALTITUDE_M);
        let geopotential_m = geopotential_altitude_m(h);
        let mut layer = LAYERS[0];
        for candidate in &LAYERS[1..] {
            if geopotential_m >= candidate.base_geopotential_m {
                layer = *candidate;
            } else {
                break;
            }
        }
        let dh = geopotential_m - layer.base_geopotential_m;
        if layer.lapse_k_per_m == 0.0 {
            let t = layer.base_temperature_k;
            let p = layer.base_pressure_pa * (-HYDROSTATIC_K_PER_M * dh / t).exp();
            (t, p)
        } else {
            let t = layer.base_temperature_k + layer.lapse_k_per_m * dh;
            (
                t,
                layer.base_pressure_pa * gradient_layer_pressure_ratio(layer, dh),
            )
        }
    }
}

/// `P/P_b = (T_b/T)^(g0′M0/(R*·L))` of a layer with lapse rate `L ≠ 0`, `dh` above its base
/// (U.S. Standard Atmosphere 1976, eq. 33a), evaluated as
/// `exp(−(g0′M0/(R*·L))·ln(1 + (L/T_b)·dh))`.
///
/// The same number as `powf` of the temperature ratio to rounding (the test
/// `gradient_layer_pressure_matches_the_power_law` bounds the difference at 1e-14), and if
/// anything more accurate: `ln_1p` of `(L/T_b)·dh` does not carry the rounding of the ratio
/// `T_b/T` into the result, which `powf` multiplies by the exponent (5.3 in the troposphere). It
/// is also cheaper: glibc's `exp` and `ln_1p` together cost about 70 % of its `pow` (20.5 against
/// 28.7 ns a call in a loop of 2·10⁷ calls), and the 6-DoF derivative evaluates the atmosphere at
/// every stage.
#[inline]
fn gradient_layer_pressure_ratio(layer: Layer, dh: f64) -> f64 {
    (-layer.pressure_exponent * (layer.lapse_over_base_temperature_per_m * dh).ln_1p()).exp()
}

impl Atmosphere for Isa1976 {
    // Inlined into the derivative, so that what a caller does not read (the viscosity, in the
    // 6-DoF derivative) is not computed.
    #[inline]
    fn state(&self, altitude_m: f64) -> AtmosphereState {
        let (standard_temperature_k, pressure_pa) = Self::standard_temperature_pressure(altitude_m);
        let temperature_k = standard_temperature_k + self.temperature_offset_k;
        AtmosphereState {
            temperature_k,
            pressure_pa,
            density_kg_m3: pressure_pa / (GAS_CONSTANT_J_KG_K * temperature_k),
            speed_of_sound_mps: (HEAT_CAPACITY_RATIO * GAS_CONSTANT_J_KG_K * temperature_k).sqrt(),
            dynamic_viscosity_pa_s: SUTHERLAND_BETA * temperature_k * temperature_k.sqrt()
                / (temperature_k + SUTHERLAND_TEMPERATURE_K),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn base_pressures_are_continuous() {
        // Each published base pressure must equal the layer below evaluated at its top. The
        // published values carry 7 significant figures, hence 1e-6.
        for pair in LAYERS.windows(2) {
            let (lower, upper) = (pair[0], pair[1]);
            let dh = upper.base_geopotential_m - lower.base_geopotential_m;
            let t_top = lower.base_temperature_k + lower.lapse_k_per_m * dh;
            assert_relative_eq!(t_top, upper.base_temperature_k, max_relative = 1e-9);
            let p_top = if lower.lapse_k_per_m == 0.0 {
                lower.base_pressure_pa * (-HYDROSTATIC_K_PER_M * dh / t_top).exp()
            } else {
                lower.base_pressure_pa
                    * (lower.base_temperature_k / t_top)
                        .powf(HYDROSTATIC_K_PER_M / lower.lapse_k_per_m)
            };
            assert_relative_eq!(p_top, upper.base_pressure_pa, max_relative = 1e-6);
        }
    }

    #[test]
    fn gradient_layer_pressure_matches_the_power_law() {
        // The ln_1p/exp form against the standard's eq. 33a written as a power, every 10 m over
        // 20 km of each gradient layer: equal to rounding (1e-14 relative, about 50 ulps, where
        // pow itself carries the ratio's rounding times the exponent: 5.3 in the troposphere,
        // up to 34 in the 20–32 km layer).
        for layer in LAYERS.iter().filter(|l| l.lapse_k_per_m != 0.0) {
            for step in 0..2000 {
                let dh = 10.0 * f64::from(step);
                let t = layer.base_temperature_k + layer.lapse_k_per_m * dh;
                let power =
                    (layer.base_temperature_k / t).powf(HYDROSTATIC_K_PER_M / layer.lapse_k_per_m);
                assert_relative_eq!(
                    gradient_layer_pressure_ratio(*layer, dh),
                    power,
                    max_relative = 1e-14
                );
            }
        }
    }

    #[test]
    fn hydrostatic_constant_matches_the_standard() {
        // 34.163 195 K/km is quoted in the 1976 standard (g0' M0 / R*); 1e-7 covers its rounding.
        assert_relative_eq!(
            HYDROSTATIC_K_PER_M * 1000.0,
            34.163_195,
            max_relative = 1e-7
        );
    }

    #[test]
    fn out_of_range_altitudes_are_finite_and_held() {
        let isa = Isa1976::standard();
        for h in [
            f64::NEG_INFINITY,
            -1e7,
            -5_000.0,
            86_000.0,
            200_000.0,
            1e7,
            f64::INFINITY,
        ] {
            let s = isa.state(h);
            assert!(
                s.temperature_k.is_finite() && s.temperature_k > 0.0,
                "{h}: {s:?}"
            );
            assert!(
                s.pressure_pa.is_finite() && s.pressure_pa > 0.0,
                "{h}: {s:?}"
            );
            assert!(
                s.density_kg_m3.is_finite() && s.density_kg_m3 > 0.0,
                "{h}: {s:?}"
            );
        }
        assert_eq!(isa.state(-1e7), isa.state(MIN_ALTITUDE_M));
        assert_eq!(isa.state(f64::INFINITY), isa.state(MAX_ALTITUDE_M));
        // Above 86 km the temperature is held at its 86 km value.
        assert_relative_eq!(
            isa.state(120_000.0).temperature_k,
            186.946,
            max_relative = 1e-12
        );
        // Above 86 km the whole 86 km state is held.
        assert_eq!(isa.state(100_000.0), isa.state(86_000.0));
    }

    #[test]
    fn temperature_offset_keeps_pressure_and_scales_density() {
        let standard = Isa1976::standard().state(3_000.0);
        let hot = Isa1976::new(15.0).unwrap().state(3_000.0);
        assert_eq!(hot.pressure_pa, standard.pressure_pa);
        assert_relative_eq!(
            hot.temperature_k,
            standard.temperature_k + 15.0,
            epsilon = 1e-12
        );
        // Ideal gas at equal pressure: ρ·T is unchanged.
        assert_relative_eq!(
            hot.density_kg_m3 * hot.temperature_k,
            standard.density_kg_m3 * standard.temperature_k,
            max_relative = 1e-12
        );
    }

    #[test]
    fn bad_offsets_are_rejected() {
        for bad in [f64::NAN, f64::INFINITY, -186.946, -300.0] {
            let err = Isa1976::new(bad).unwrap_err();
            assert!(
                err.to_string()
                    .starts_with("isa1976.temperature_offset_k: expected")
            );
        }
    }
}
