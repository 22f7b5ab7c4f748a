//! FlightGear visualisation: the native-FDM packet (`FGNetFDM`, version 24) and
//! [`FlightGearStream`], a [`RunObserver`] that sends one over UDP at a chosen rate while a run
//! flies, so FlightGear (started with `--fdm=null --native-fdm=socket,in,…`) draws the aircraft
//! where soar flies it. How to start both: `docs/flightgear.md`.
//!
//! # The packet
//!
//! `FGNetFDM` of FlightGear's `src/Network/net_fdm.hxx` with `FG_NET_FDM_VERSION = 24`,
//! `FG_MAX_ENGINES = 4`, `FG_MAX_WHEELS = 3`, `FG_MAX_TANKS = 4`: 408 bytes of fixed-size fields
//! with no implicit padding, every field big-endian on the wire (`FGProps2NetFDM` applies
//! `htonl`/`htonf`/`htond` per field; here `to_be_bytes`). Offsets are the `OFFSET_*` constants.
//! What soar sends, converted from SI at this edge:
//!
//! | field | unit | from |
//! |---|---|---|
//! | `longitude`, `latitude` (f64) | rad | the NED position through the scenario's origin ([`soar_dynamics::geodetic`]) |
//! | `altitude` (f64) | m above sea level | origin altitude + height |
//! | `agl` | m | height above the simulation's ground (> −9000, so FlightGear uses it) |
//! | `phi`, `theta`, `psi` | rad | 3-2-1 Euler angles; ψ in [0, 2π) |
//! | `alpha`, `beta` | rad | air-relative |
//! | `phidot`, `thetadot`, `psidot` | rad/s | Euler-angle rates from the body rates p, q, r: φ̇ = p + tan θ·(q sin φ + r cos φ), θ̇ = q cos φ − r sin φ, ψ̇ = (q sin φ + r cos φ)/cos θ (Stevens & Lewis §1.3); FlightGear reads them with `_set_Euler_Rates` |
//! | `vcas` | kt | calibrated airspeed (below) |
//! | `climb_rate` | ft/s | −v_down over the Earth |
//! | `v_north`, `v_east`, `v_down` | ft/s | velocity over the Earth, NED |
//! | `v_wind_body_north/east/down` | ft/s | air-relative body velocity u, v, w (FlightGear's `get_uBody`…) |
//! | `A_X/Y/Z_pilot` | ft/s² | specific force in body axes (below) |
//! | `stall_warning` | 0…1 | from C_L/C_L,max (below) |
//! | `slip_deg` | deg | slip-ball deflection atan2(−A_Y, −A_Z) (assumed: ball to the right positive) |
//! | `num_engines`, `num_tanks`, `num_wheels` | — | 0: soar's thrust model has no engine state (rpm, temperatures), a glider none at all, and nothing flies on wheels |
//! | `cur_time` | s | the wall clock's Unix time, as FlightGear's own writer sends (its reader ignores it) |
//! | `warp`, `visibility` | — | 0 (not read by FlightGear's `FGNetFDM2Props`) |
//! | surfaces | −1…1 | deflection / limit when the airframe's limits are known, else 0 |
//!
//! **Calibrated airspeed** from the isentropic impact pressure (subsonic, γ = 1.4):
//! `q_c = p·((1 + 0.2·M²)^3.5 − 1)`, `CAS = a₀·√(5·((q_c/p₀ + 1)^(2/7) − 1))` with the sea-level
//! `p₀ = 101 325 Pa`, `a₀ = 340.294 m/s` (U.S. Standard Atmosphere 1976). The static pressure
//! follows from the snapshot as `p = ρa²/γ = 2·q/(γ·M²)` (q the dynamic pressure). At sea level
//! in the standard atmosphere CAS = TAS exactly; at low Mach CAS → EAS = TAS·√(ρ/ρ₀).
//!
//! **Specific force** (what an accelerometer at the CG reads, `f = a − g`) in body axes:
//! the Earth-relative acceleration is the backward difference of the NED velocity between
//! consecutive controller instants (one controller period; soar's snapshot carries the velocity,
//! not its derivative), minus gravity (0, 0, g(h)) of the scenario's gravity model, rotated into
//! body axes. The difference lags by half a period (10 ms at 50 Hz), far below what an instrument
//! display shows. The first frame, with no predecessor, assumes unaccelerated flight (f = −g).
//!
//! **Stall warning** ramps from 0 at C_L = C_L,max/1.05² to 1 at C_L,max: a warning that begins
//! 5 % above the 1-g stall speed (assumed, after the certification margin of a stall warning,
//! e.g. 14 CFR 25.207(c): 5 knots or 5 % of the stall speed, whichever is greater). Both models
//! carry C_L in the snapshot.
//!
//! **Surfaces**, when [`SurfaceLimits`] are given, in soar's sign convention (Stevens & Lewis
//! §2.3: positive elevator, right aileron and rudder trailing edge down / left), each divided by
//! its limit and clamped to ±1; the left aileron is the negative of the right (assumed, as
//! FlightGear's JSBSim models animate them). soar's airframe files declare no surface limits yet,
//! so the CLI sends 0 (neutral surfaces) rather than invent them.
//!
//! # Rate
//!
//! The stream sends at `rate_hz` of *simulation* time: a frame is sent when it starts a new
//! `1/rate_hz` interval (`⌊t·rate⌋` changes), so at 60 Hz and a 50-Hz controller every controller
//! instant is sent, and at 10 Hz every fifth. Paced at 1× real time that is `rate_hz` packets per
//! wall-clock second; FlightGear's `--native-fdm=socket,in,HZ,…` should poll at least as often.

use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{SystemTime, UNIX_EPOCH};

use nalgebra::{Rotation3, Vector3};
use soar_atmosphere::FOOT_M;
use soar_dynamics::{FlightSnapshot, GravityModel};

use soar_dynamics::geodetic::FlatEarthMap;
use soar_scenario::LoadedScenario;
use soar_scenario::observer::{LiveFrame, LoggedControls, ObserverAction, RunObserver};

/// `FG_NET_FDM_VERSION` of `net_fdm.hxx`; FlightGear drops packets of any other version.
pub const FG_NET_FDM_VERSION: u32 = 24;

/// Size of an `FGNetFDM` version-24 packet, bytes.
pub const PACKET_SIZE: usize = 408;

/// Byte offsets of the fields in the packet (`net_fdm.hxx`, version 24; computed from the field
/// sizes in declaration order).
pub mod offsets {
    /// `u32 version`.
    pub const VERSION: usize = 0;
    /// `f64 longitude`, rad.
    pub const LONGITUDE: usize = 8;
    /// `f64 latitude`, rad.
    pub const LATITUDE: usize = 16;
    /// `f64 altitude`, m MSL.
    pub const ALTITUDE: usize = 24;
    /// `f32 agl`, m.
    pub const AGL: usize = 32;
    /// `f32 phi`, rad.
    pub const PHI: usize = 36;
    /// `f32 theta`, rad.
    pub const THETA: usize = 40;
    /// `f32 psi`, rad.
    pub const PSI: usize = 44;
    /// `f32 alpha`, rad.
    pub const ALPHA: usize = 48;
    /// `f32 beta`, rad.
    pub const BETA: usize = 52;
    /// `f32 phidot`, rad/s.
    pub const PHIDOT: usize = 56;
    /// `f32 thetadot`, rad/s.
    pub const THETADOT: usize = 60;
    /// `f32 psidot`, rad/s.
    pub const PSIDOT: usize = 64;
    /// `f32 vcas`, kt.
    pub const VCAS: usize = 68;
    /// `f32 climb_rate`, ft/s.
    pub const CLIMB_RATE: usize = 72;
    /// `f32 v_north`, ft/s.
    pub const V_NORTH: usize = 76;
    /// `f32 v_east`, ft/s.
    pub const V_EAST: usize = 80;
    /// `f32 v_down`, ft/s.
    pub const V_DOWN: usize = 84;
    /// `f32 v_wind_body_north` (body u relative to the air), ft/s.
    pub const V_WIND_BODY_NORTH: usize = 88;
    /// `f32 v_wind_body_east` (body v), ft/s.
    pub const V_WIND_BODY_EAST: usize = 92;
    /// `f32 v_wind_body_down` (body w), ft/s.
    pub const V_WIND_BODY_DOWN: usize = 96;
    /// `f32 A_X_pilot`, ft/s².
    pub const A_X_PILOT: usize = 100;
    /// `f32 A_Y_pilot`, ft/s².
    pub const A_Y_PILOT: usize = 104;
    /// `f32 A_Z_pilot`, ft/s².
    pub const A_Z_PILOT: usize = 108;
    /// `f32 stall_warning`, 0..1.
    pub const STALL_WARNING: usize = 112;
    /// `f32 slip_deg`.
    pub const SLIP_DEG: usize = 116;
    /// `u32 num_engines`.
    pub const NUM_ENGINES: usize = 120;
    /// `u32 num_tanks`.
    pub const NUM_TANKS: usize = 284;
    /// `u32 num_wheels`.
    pub const NUM_WHEELS: usize = 304;
    /// `u32 cur_time`, Unix s.
    pub const CUR_TIME: usize = 356;
    /// `i32 warp`, s.
    pub const WARP: usize = 360;
    /// `f32 visibility`, m.
    pub const VISIBILITY: usize = 364;
    /// `f32 elevator`, normalised.
    pub const ELEVATOR: usize = 368;
    /// `f32 elevator_trim_tab`.
    pub const ELEVATOR_TRIM_TAB: usize = 372;
    /// `f32 left_flap`.
    pub const LEFT_FLAP: usize = 376;
    /// `f32 right_flap`.
    pub const RIGHT_FLAP: usize = 380;
    /// `f32 left_aileron`.
    pub const LEFT_AILERON: usize = 384;
    /// `f32 right_aileron`.
    pub const RIGHT_AILERON: usize = 388;
    /// `f32 rudder`.
    pub const RUDDER: usize = 392;
    /// `f32 nose_wheel`.
    pub const NOSE_WHEEL: usize = 396;
    /// `f32 speedbrake`.
    pub const SPEEDBRAKE: usize = 400;
    /// `f32 spoilers` (the last field: 404 + 4 = 408).
    pub const SPOILERS: usize = 404;
}

/// The streaming rate FlightGear is usually run at, Hz (assumed: the `60` of the usual
/// `--native-fdm=socket,in,60,,5500,udp` line in FlightGear's `docs-mini/README.IO`, one packet
/// per frame of a 60-Hz display).
pub const DEFAULT_RATE_HZ: f64 = 60.0;

/// One knot, m/s (1852 m per hour, exact by definition).
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// Sea-level pressure of the standard atmosphere, Pa (U.S. Standard Atmosphere 1976).
pub const SEA_LEVEL_PRESSURE_PA: f64 = 101_325.0;

/// Sea-level speed of sound of the standard atmosphere, m/s (U.S. Standard Atmosphere 1976).
pub const SEA_LEVEL_SPEED_OF_SOUND_MPS: f64 = 340.294;

/// C_L/C_L,max at which the stall warning starts: 1/1.05², a warning 5 % above the stall speed
/// (module docs).
const STALL_WARNING_ONSET: f64 = 1.0 / (1.05 * 1.05);

/// Ratio of specific heats of air (as soar-atmosphere's standard atmosphere).
const GAMMA_AIR: f64 = soar_atmosphere::isa::HEAT_CAPACITY_RATIO;

/// Surface travel limits (the deflection that reads ±1 in the packet), rad, > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceLimits {
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Aileron, rad.
    pub aileron_rad: f64,
    /// Rudder, rad.
    pub rudder_rad: f64,
}

/// The packet's fields in FlightGear's units (module docs), before encoding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NetFdm {
    /// Longitude, rad.
    pub longitude_rad: f64,
    /// Latitude, rad.
    pub latitude_rad: f64,
    /// Altitude above sea level, m.
    pub altitude_m: f64,
    /// Height above ground, m.
    pub agl_m: f32,
    /// Roll, rad.
    pub phi_rad: f32,
    /// Pitch, rad.
    pub theta_rad: f32,
    /// True heading, rad.
    pub psi_rad: f32,
    /// Angle of attack, rad.
    pub alpha_rad: f32,
    /// Sideslip, rad.
    pub beta_rad: f32,
    /// Roll-angle rate, rad/s.
    pub phidot_radps: f32,
    /// Pitch-angle rate, rad/s.
    pub thetadot_radps: f32,
    /// Heading rate, rad/s.
    pub psidot_radps: f32,
    /// Calibrated airspeed, kt.
    pub vcas_kt: f32,
    /// Climb rate, ft/s.
    pub climb_rate_fps: f32,
    /// Velocity over the Earth, NED, ft/s.
    pub velocity_ned_fps: [f32; 3],
    /// Air-relative body velocity (u, v, w), ft/s.
    pub velocity_air_body_fps: [f32; 3],
    /// Specific force in body axes at the pilot, ft/s².
    pub accel_pilot_body_fps2: [f32; 3],
    /// Stall warning, 0..1.
    pub stall_warning: f32,
    /// Slip-ball deflection, deg.
    pub slip_deg: f32,
    /// Unix time, s.
    pub cur_time_s: u32,
    /// Elevator, normalised.
    pub elevator: f32,
    /// Left aileron, normalised.
    pub left_aileron: f32,
    /// Right aileron, normalised.
    pub right_aileron: f32,
    /// Rudder, normalised.
    pub rudder: f32,
}

/// A packet that is not an `FGNetFDM` version-24 packet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// Wrong length.
    #[error("native-FDM packet of {0} bytes, expected {PACKET_SIZE}")]
    Size(usize),
    /// Wrong version.
    #[error("native-FDM packet version {0}, expected {FG_NET_FDM_VERSION}")]
    Version(u32),
}

fn put_f64(buffer: &mut [u8; PACKET_SIZE], offset: usize, value: f64) {
    buffer[offset..offset + 8].copy_from_slice(&value.to_be_bytes());
}

fn put_f32(buffer: &mut [u8; PACKET_SIZE], offset: usize, value: f32) {
    buffer[offset..offset + 4].copy_from_slice(&value.to_be_bytes());
}

fn put_u32(buffer: &mut [u8; PACKET_SIZE], offset: usize, value: u32) {
    buffer[offset..offset + 4].copy_from_slice(&value.to_be_bytes());
}

fn get_f64(bytes: &[u8], offset: usize) -> f64 {
    f64::from_be_bytes(bytes[offset..offset + 8].try_into().expect("8 bytes"))
}

fn get_f32(bytes: &[u8], offset: usize) -> f32 {
    f32::from_be_bytes(bytes[offset..offset + 4].try_into().expect("4 bytes"))
}

fn get_u32(bytes: &[u8], offset: usize) -> u32 {
    u32::from_be_bytes(bytes[offset..offset + 4].try_into().expect("4 bytes"))
}

impl NetFdm {
    /// The 408 big-endian bytes. Every field not in [`NetFdm`] is zero: no engines, tanks or
    /// wheels (their counts 0), flaps, trim tab, nose wheel, speed brake and spoilers neutral,
    /// warp and visibility 0.
    pub fn encode(&self) -> [u8; PACKET_SIZE] {
        use offsets as o;
        let mut b = [0u8; PACKET_SIZE];
        put_u32(&mut b, o::VERSION, FG_NET_FDM_VERSION);
        put_f64(&mut b, o::LONGITUDE, self.longitude_rad);
        put_f64(&mut b, o::LATITUDE, self.latitude_rad);
        put_f64(&mut b, o::ALTITUDE, self.altitude_m);
        let floats = [
            (o::AGL, self.agl_m),
            (o::PHI, self.phi_rad),
            (o::THETA, self.theta_rad),
            (o::PSI, self.psi_rad),
            (o::ALPHA, self.alpha_rad),
            (o::BETA, self.beta_rad),
            (o::PHIDOT, self.phidot_radps),
            (o::THETADOT, self.thetadot_radps),
            (o::PSIDOT, self.psidot_radps),
            (o::VCAS, self.vcas_kt),
            (o::CLIMB_RATE, self.climb_rate_fps),
            (o::V_NORTH, self.velocity_ned_fps[0]),
            (o::V_EAST, self.velocity_ned_fps[1]),
            (o::V_DOWN, self.velocity_ned_fps[2]),
            (o::V_WIND_BODY_NORTH, self.velocity_air_body_fps[0]),
            (o::V_WIND_BODY_EAST, self.velocity_air_body_fps[1]),
            (o::V_WIND_BODY_DOWN, self.velocity_air_body_fps[2]),
            (o::A_X_PILOT, self.accel_pilot_body_fps2[0]),
            (o::A_Y_PILOT, self.accel_pilot_body_fps2[1]),
            (o::A_Z_PILOT, self.accel_pilot_body_fps2[2]),
            (o::STALL_WARNING, self.stall_warning),
            (o::SLIP_DEG, self.slip_deg),
            (o::ELEVATOR, self.elevator),
            (o::LEFT_AILERON, self.left_aileron),
            (o::RIGHT_AILERON, self.right_aileron),
            (o::RUDDER, self.rudder),
        ];
        for (offset, value) in floats {
            put_f32(&mut b, offset, value);
        }
        // num_engines, num_tanks, num_wheels, warp, visibility stay 0.
        put_u32(&mut b, o::CUR_TIME, self.cur_time_s);
        b
    }

    /// Reads a packet back (checks, replays, tests).
    ///
    /// # Errors
    /// A packet that is not 408 bytes or not version 24.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        use offsets as o;
        if bytes.len() != PACKET_SIZE {
            return Err(DecodeError::Size(bytes.len()));
        }
        let version = get_u32(bytes, o::VERSION);
        if version != FG_NET_FDM_VERSION {
            return Err(DecodeError::Version(version));
        }
        let f = |offset| get_f32(bytes, offset);
        Ok(Self {
            longitude_rad: get_f64(bytes, o::LONGITUDE),
            latitude_rad: get_f64(bytes, o::LATITUDE),
            altitude_m: get_f64(bytes, o::ALTITUDE),
            agl_m: f(o::AGL),
            phi_rad: f(o::PHI),
            theta_rad: f(o::THETA),
            psi_rad: f(o::PSI),
            alpha_rad: f(o::ALPHA),
            beta_rad: f(o::BETA),
            phidot_radps: f(o::PHIDOT),
            thetadot_radps: f(o::THETADOT),
            psidot_radps: f(o::PSIDOT),
            vcas_kt: f(o::VCAS),
            climb_rate_fps: f(o::CLIMB_RATE),
            velocity_ned_fps: [f(o::V_NORTH), f(o::V_EAST), f(o::V_DOWN)],
            velocity_air_body_fps: [
                f(o::V_WIND_BODY_NORTH),
                f(o::V_WIND_BODY_EAST),
                f(o::V_WIND_BODY_DOWN),
            ],
            accel_pilot_body_fps2: [f(o::A_X_PILOT), f(o::A_Y_PILOT), f(o::A_Z_PILOT)],
            stall_warning: f(o::STALL_WARNING),
            slip_deg: f(o::SLIP_DEG),
            cur_time_s: get_u32(bytes, o::CUR_TIME),
            elevator: f(o::ELEVATOR),
            left_aileron: f(o::LEFT_AILERON),
            right_aileron: f(o::RIGHT_AILERON),
            rudder: f(o::RUDDER),
        })
    }
}

/// What the encoder needs besides a snapshot: where the origin is and what the airframe's limits
/// are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FdmContext {
    /// The flat-earth map about the scenario's origin.
    pub map: FlatEarthMap,
    /// The airframe's C_L,max, for the stall warning.
    pub cl_max: f64,
    /// The airframe's surface limits, if known.
    pub surface_limits: Option<SurfaceLimits>,
    /// The gravity model of the run, for the specific force.
    pub gravity: GravityModel,
}

impl FdmContext {
    /// The context of a loaded scenario: its origin, its airframe's C_L,max, no surface limits
    /// (airframe files declare none) and the runner's default gravity.
    pub fn for_scenario(loaded: &LoadedScenario) -> Self {
        Self {
            map: loaded.scenario.origin.map(),
            cl_max: loaded.airframe.cl_max(),
            surface_limits: None,
            gravity: GravityModel::default(),
        }
    }

    /// The packet for `snapshot` with `controls` held and `accel_ned_mps2` the Earth-relative
    /// acceleration (None: unaccelerated).
    pub fn packet(
        &self,
        snapshot: &FlightSnapshot,
        controls: &LoggedControls,
        accel_ned_mps2: Option<Vector3<f64>>,
        unix_time_s: u32,
    ) -> NetFdm {
        let ft = 1.0 / FOOT_M;
        let position = self.map.to_geodetic(
            snapshot.position_ned_m.x,
            snapshot.position_ned_m.y,
            snapshot.height_m,
        );
        let euler = &snapshot.euler;
        let (phi, theta) = (euler.roll_rad, euler.pitch_rad);
        let (phidot, thetadot, psidot) = euler_rates(phi, theta, &snapshot.rates_body_radps);
        let body_from_ned = Rotation3::from_euler_angles(phi, theta, euler.yaw_rad).inverse();
        let gravity_ned = Vector3::new(0.0, 0.0, self.gravity.acceleration_mps2(snapshot.height_m));
        let specific_force_body =
            body_from_ned * (accel_ned_mps2.unwrap_or_else(Vector3::zeros) - gravity_ned);
        let v = &snapshot.velocity_ned_mps;
        let u_air = &snapshot.air.velocity_air_body_mps;
        let surfaces = self.surface_limits.map_or([0.0; 3], |limits| {
            [
                normalised(controls.elevator_rad, limits.elevator_rad),
                normalised(controls.aileron_rad, limits.aileron_rad),
                normalised(controls.rudder_rad, limits.rudder_rad),
            ]
        });
        let as_f32 = |v: &Vector3<f64>, scale: f64| {
            [
                (v.x * scale) as f32,
                (v.y * scale) as f32,
                (v.z * scale) as f32,
            ]
        };
        NetFdm {
            longitude_rad: position.longitude_rad,
            latitude_rad: position.latitude_rad,
            altitude_m: position.altitude_m,
            agl_m: snapshot.height_m as f32,
            phi_rad: phi as f32,
            theta_rad: theta as f32,
            psi_rad: euler.yaw_rad.rem_euclid(std::f64::consts::TAU) as f32,
            alpha_rad: snapshot.air.alpha_rad as f32,
            beta_rad: snapshot.air.beta_rad as f32,
            phidot_radps: phidot as f32,
            thetadot_radps: thetadot as f32,
            psidot_radps: psidot as f32,
            vcas_kt: (calibrated_airspeed_mps(snapshot) / KNOT_MPS) as f32,
            climb_rate_fps: (-v.z * ft) as f32,
            velocity_ned_fps: as_f32(v, ft),
            velocity_air_body_fps: as_f32(u_air, ft),
            accel_pilot_body_fps2: as_f32(&specific_force_body, ft),
            stall_warning: stall_warning(snapshot.lift_coefficient, self.cl_max) as f32,
            slip_deg: (-specific_force_body.y)
                .atan2(-specific_force_body.z)
                .to_degrees() as f32,
            cur_time_s: unix_time_s,
            elevator: surfaces[0] as f32,
            left_aileron: -surfaces[1] as f32,
            right_aileron: surfaces[1] as f32,
            rudder: surfaces[2] as f32,
        }
    }
}

/// The index `⌊t·rate⌋` of the `1/rate` interval of simulation time that `time_s` falls in; a
/// frame that starts a new interval is sent. A relative tolerance keeps `t = k/rate`, computed as
/// a product or a sum of controller periods, in interval `k` rather than `k − 1`.
fn send_interval(time_s: f64, rate_hz: f64) -> u64 {
    (time_s * rate_hz * (1.0 + 1e-9) + 1e-9).floor().max(0.0) as u64
}

fn normalised(deflection_rad: f64, limit_rad: f64) -> f64 {
    if limit_rad > 0.0 {
        (deflection_rad / limit_rad).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// Euler-angle rates (φ̇, θ̇, ψ̇) from body rates (p, q, r), rad/s (module docs). At θ = ±90°
/// the heading rate is undefined; cos θ is held at ±10⁻⁶ there so the value stays finite.
pub fn euler_rates(
    phi_rad: f64,
    theta_rad: f64,
    rates_body_radps: &Vector3<f64>,
) -> (f64, f64, f64) {
    let (p, q, r) = (rates_body_radps.x, rates_body_radps.y, rates_body_radps.z);
    let (sin_phi, cos_phi) = phi_rad.sin_cos();
    let cos_theta = theta_rad.cos();
    let cos_theta = if cos_theta.abs() < 1e-6 {
        1e-6_f64.copysign(cos_theta)
    } else {
        cos_theta
    };
    let turn = q * sin_phi + r * cos_phi;
    (
        p + turn * theta_rad.sin() / cos_theta,
        q * cos_phi - r * sin_phi,
        turn / cos_theta,
    )
}

/// Calibrated airspeed of a snapshot, m/s (module docs): 0 at zero airspeed.
pub fn calibrated_airspeed_mps(snapshot: &FlightSnapshot) -> f64 {
    let air = &snapshot.air;
    if air.mach <= 0.0 || air.dynamic_pressure_pa <= 0.0 || air.mach.is_nan() {
        return 0.0;
    }
    let static_pressure_pa = 2.0 * air.dynamic_pressure_pa / (GAMMA_AIR * air.mach * air.mach);
    calibrated_airspeed_from(air.mach, static_pressure_pa)
}

/// Calibrated airspeed, m/s, at Mach `mach` in air of static pressure `static_pressure_pa`
/// (subsonic isentropic relations, module docs).
pub fn calibrated_airspeed_from(mach: f64, static_pressure_pa: f64) -> f64 {
    let impact_pressure_pa = static_pressure_pa * ((1.0 + 0.2 * mach * mach).powf(3.5) - 1.0);
    SEA_LEVEL_SPEED_OF_SOUND_MPS
        * (5.0 * ((impact_pressure_pa / SEA_LEVEL_PRESSURE_PA + 1.0).powf(2.0 / 7.0) - 1.0)).sqrt()
}

/// Stall warning 0..1 from C_L/C_L,max (module docs).
fn stall_warning(lift_coefficient: f64, cl_max: f64) -> f64 {
    if cl_max.is_nan() || cl_max <= 0.0 {
        return 0.0;
    }
    ((lift_coefficient / cl_max - STALL_WARNING_ONSET) / (1.0 - STALL_WARNING_ONSET))
        .clamp(0.0, 1.0)
}

/// The stream could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum FlightGearError {
    /// `HOST:PORT` did not resolve.
    #[error("--flightgear `{address}`: expected HOST:PORT (e.g. 127.0.0.1:5500): {reason}")]
    Address {
        /// What was given.
        address: String,
        /// Why it was not usable.
        reason: String,
    },
    /// The rate is not a positive finite number.
    #[error("--fg-rate {0}: expected a finite number of Hz > 0")]
    Rate(f64),
    /// No local UDP socket could be opened.
    #[error("cannot open a UDP socket for FlightGear: {0}")]
    Socket(#[source] std::io::Error),
}

impl FlightGearError {
    /// Whether the user's input is at fault (exit code 3) rather than the machine (1).
    pub fn is_input_error(&self) -> bool {
        !matches!(self, Self::Socket(_))
    }
}

/// A [`RunObserver`] that sends FlightGear a native-FDM packet at `rate_hz` of simulation time
/// (module docs). It never stops the run: FlightGear not yet listening (UDP has no connection;
/// the OS may report the refused port on a later send) only counts as a failed send.
#[derive(Debug)]
pub struct FlightGearStream {
    socket: UdpSocket,
    target: SocketAddr,
    rate_hz: f64,
    context: FdmContext,
    last_interval: Option<u64>,
    previous_velocity: Option<(f64, Vector3<f64>)>,
    packets_sent: u64,
    send_failures: u64,
    last_failure: Option<String>,
}

impl FlightGearStream {
    /// A stream to `address` (`HOST:PORT`; the first address it resolves to) at `rate_hz`.
    ///
    /// # Errors
    /// An address that does not resolve, a rate that is not > 0, no local socket.
    pub fn new(address: &str, rate_hz: f64, context: FdmContext) -> Result<Self, FlightGearError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(FlightGearError::Rate(rate_hz));
        }
        let bad = |reason: String| FlightGearError::Address {
            address: address.to_owned(),
            reason,
        };
        let target = address
            .to_socket_addrs()
            .map_err(|e| bad(e.to_string()))?
            .next()
            .ok_or_else(|| bad("it resolves to no address".to_owned()))?;
        let local: SocketAddr = if target.is_ipv4() {
            ([0, 0, 0, 0], 0).into()
        } else {
            ([0u16; 8], 0).into()
        };
        let socket = UdpSocket::bind(local).map_err(FlightGearError::Socket)?;
        Ok(Self {
            socket,
            target,
            rate_hz,
            context,
            last_interval: None,
            previous_velocity: None,
            packets_sent: 0,
            send_failures: 0,
            last_failure: None,
        })
    }

    /// Where the packets go.
    pub fn target(&self) -> SocketAddr {
        self.target
    }

    /// Packets handed to the OS.
    pub fn packets_sent(&self) -> u64 {
        self.packets_sent
    }

    /// Sends that failed.
    pub fn send_failures(&self) -> u64 {
        self.send_failures
    }

    /// A one-line report for the end of a run.
    pub fn report(&self) -> String {
        let mut text = format!(
            "sent {} native-FDM packets to {} at {} Hz of simulation time",
            self.packets_sent, self.target, self.rate_hz
        );
        if self.send_failures > 0 {
            text.push_str(&format!(
                "; {} sends failed (last: {})",
                self.send_failures,
                self.last_failure.as_deref().unwrap_or("unknown")
            ));
        }
        text
    }
}

impl RunObserver for FlightGearStream {
    fn on_frame(&mut self, frame: &LiveFrame<'_>) -> ObserverAction {
        let snapshot = frame.snapshot;
        let time_s = snapshot.time_s;
        let velocity = snapshot.velocity_ned_mps;
        let acceleration = self
            .previous_velocity
            .filter(|(t0, _)| time_s > *t0)
            .map(|(t0, v0)| (velocity - v0) / (time_s - t0));
        self.previous_velocity = Some((time_s, velocity));
        let interval = send_interval(time_s, self.rate_hz);
        if self.last_interval == Some(interval) {
            return ObserverAction::Continue;
        }
        self.last_interval = Some(interval);
        let unix_time_s = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs() as u32);
        let packet = self
            .context
            .packet(snapshot, frame.controls, acceleration, unix_time_s)
            .encode();
        match self.socket.send_to(&packet, self.target) {
            Ok(_) => self.packets_sent += 1,
            Err(error) => {
                self.send_failures += 1;
                self.last_failure = Some(error.to_string());
            }
        }
        ObserverAction::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soar_dynamics::geodetic::GeodeticOrigin;

    fn context() -> FdmContext {
        FdmContext {
            map: GeodeticOrigin {
                latitude_deg: 45.0,
                longitude_deg: 7.0,
                altitude_m: 100.0,
            }
            .map(),
            cl_max: 1.2,
            surface_limits: Some(SurfaceLimits {
                elevator_rad: 0.4,
                aileron_rad: 0.3,
                rudder_rad: 0.5,
            }),
            gravity: GravityModel::default(),
        }
    }

    /// A snapshot of level flight north-east at 20 m/s, 50 m up, banked 30°, from the
    /// soar-dynamics models' point of view: only the fields the encoder reads are set.
    fn snapshot() -> FlightSnapshot {
        let zero = Vector3::zeros();
        FlightSnapshot {
            time_s: 1.0,
            position_ned_m: Vector3::new(1000.0, 0.0, -50.0),
            height_m: 50.0,
            velocity_ned_mps: Vector3::new(10.0, 10.0, -1.0),
            ground_speed_mps: 14.18,
            euler: soar_dynamics::EulerAngles {
                roll_rad: 30f64.to_radians(),
                pitch_rad: 0.05,
                yaw_rad: -std::f64::consts::FRAC_PI_4,
            },
            rates_body_radps: Vector3::new(0.01, 0.02, 0.03),
            air: soar_dynamics::AirData {
                airspeed_mps: 20.0,
                alpha_rad: 0.05,
                beta_rad: -0.01,
                dynamic_pressure_pa: 0.5 * 1.225 * 400.0,
                mach: 20.0 / SEA_LEVEL_SPEED_OF_SOUND_MPS,
                density_kg_m3: 1.225,
                rates_air_body_radps: zero,
                velocity_air_ned_mps: zero,
                velocity_air_body_mps: Vector3::new(19.97, -0.2, 1.0),
                wind: soar_atmosphere::WindSample {
                    velocity_ned_mps: zero,
                    jacobian_ned_per_s: nalgebra::Matrix3::zeros(),
                    time_rate_ned_mps2: zero,
                },
            },
            flight_path_air_rad: 0.0,
            heading_air_rad: 0.0,
            lift_coefficient: 1.2 * 0.95,
            drag_coefficient: 0.05,
            load_factor: 1.15,
            load_factor_lift: 1.15,
            load_factor_body_z: 1.15,
            thrust_n: 0.0,
            energy: Default::default(),
            power: Default::default(),
        }
    }

    // The offsets follow from the field sizes of net_fdm.hxx v24 in declaration order: 2 u32,
    // 3 f64, 27 f32 (agl … slip_deg), u32 + 4 u32 + 9×4 f32 (engines), u32 + 4 f32 (tanks),
    // u32 + 3 u32 + 3×3 f32 (gear), u32, i32, f32, 10 f32 (surfaces).
    #[test]
    fn offsets_add_up_to_408_bytes() {
        use offsets as o;
        assert_eq!(o::AGL, 8 + 3 * 8);
        assert_eq!(o::SLIP_DEG, o::AGL + 21 * 4);
        assert_eq!(o::NUM_ENGINES, o::AGL + 22 * 4);
        assert_eq!(o::NUM_TANKS, o::NUM_ENGINES + 4 + 4 * 4 + 9 * 4 * 4);
        assert_eq!(o::NUM_WHEELS, o::NUM_TANKS + 4 + 4 * 4);
        assert_eq!(o::CUR_TIME, o::NUM_WHEELS + 4 + 3 * 4 + 3 * 3 * 4);
        assert_eq!(o::ELEVATOR, o::CUR_TIME + 3 * 4);
        assert_eq!(o::SPOILERS + 4, PACKET_SIZE);
        assert_eq!(PACKET_SIZE, 408);
    }

    // Big-endian on the wire: version 24 is 00 00 00 18, and a double at its offset reads back
    // with from_be_bytes (and not with from_le_bytes).
    #[test]
    fn fields_are_big_endian_at_their_offsets() {
        let fdm = context().packet(&snapshot(), &LoggedControls::default(), None, 7);
        let bytes = fdm.encode();
        assert_eq!(&bytes[0..4], &[0, 0, 0, 24]);
        assert_eq!(&bytes[4..8], &[0, 0, 0, 0], "padding");
        let latitude = f64::from_be_bytes(bytes[16..24].try_into().unwrap());
        assert_eq!(latitude, fdm.latitude_rad);
        assert_ne!(
            f64::from_le_bytes(bytes[16..24].try_into().unwrap()),
            latitude
        );
        assert_eq!(
            f32::from_be_bytes(bytes[68..72].try_into().unwrap()),
            fdm.vcas_kt
        );
        assert_eq!(&bytes[356..360], &7u32.to_be_bytes());
        assert_eq!(NetFdm::decode(&bytes).unwrap(), fdm);
        for count in [
            offsets::NUM_ENGINES,
            offsets::NUM_TANKS,
            offsets::NUM_WHEELS,
        ] {
            assert_eq!(&bytes[count..count + 4], &[0, 0, 0, 0]);
        }
    }

    #[test]
    fn decode_rejects_other_sizes_and_versions() {
        assert_eq!(NetFdm::decode(&[0u8; 400]), Err(DecodeError::Size(400)));
        let mut bytes = NetFdm::default().encode();
        bytes[3] = 23;
        assert_eq!(NetFdm::decode(&bytes), Err(DecodeError::Version(23)));
    }

    // Units: 1 kt = 0.514 444 m/s, 1 ft = 0.3048 m; angles stay radians, ψ is wrapped to [0, 2π).
    // 1 km north of 45° N at 100 m is 1000/(R_M(45°) + 100 m) rad of latitude (geodetic tests).
    #[test]
    fn units_are_converted() {
        let s = snapshot();
        let fdm = context().packet(&s, &LoggedControls::default(), None, 0);
        assert!(
            (fdm.latitude_rad - (45f64.to_radians() + 1000.0 / (6_367_381.816 + 100.0))).abs()
                < 1e-12
        );
        assert!((fdm.longitude_rad - 7f64.to_radians()).abs() < 1e-15);
        assert_eq!(fdm.altitude_m, 150.0);
        assert_eq!(fdm.agl_m, 50.0);
        assert!((f64::from(fdm.psi_rad) - 7.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-6);
        assert_eq!(fdm.velocity_ned_fps[0], (10.0 / 0.3048) as f32);
        assert_eq!(fdm.climb_rate_fps, (1.0 / 0.3048) as f32);
        assert_eq!(fdm.velocity_air_body_fps[2], (1.0 / 0.3048) as f32);
        // At sea-level pressure (p = 2q/(γM²) = 101 325 Pa here) CAS = TAS: 20 m/s = 38.877 kt.
        assert!(
            (f64::from(fdm.vcas_kt) - 20.0 / KNOT_MPS).abs() < 1e-3,
            "{}",
            fdm.vcas_kt
        );
    }

    // CAS = TAS at sea level in the standard atmosphere for any subsonic Mach (the formula's
    // identity), and CAS → EAS = TAS·√(ρ/ρ₀) = a₀·M·√(p/p₀) at low Mach (p/p₀ = 0.5 here:
    // the compressibility difference at M = 0.06 is of order M²/8 ≈ 5·10⁻⁴ relative).
    #[test]
    fn calibrated_airspeed_limits() {
        for mach in [0.05, 0.3, 0.8] {
            let cas = calibrated_airspeed_from(mach, SEA_LEVEL_PRESSURE_PA);
            assert!(
                (cas - mach * SEA_LEVEL_SPEED_OF_SOUND_MPS).abs() < 1e-9,
                "{mach}: {cas}"
            );
        }
        let mach = 0.06;
        let cas = calibrated_airspeed_from(mach, 0.5 * SEA_LEVEL_PRESSURE_PA);
        let eas = SEA_LEVEL_SPEED_OF_SOUND_MPS * mach * 0.5f64.sqrt();
        assert!((cas / eas - 1.0).abs() < 5e-4, "{cas} vs {eas}");
    }

    // Wings level, unrotated: the Euler rates are the body rates. Banked φ, level pitch, pure
    // body yaw r: θ̇ = −r sin φ, ψ̇ = r cos φ (the coordinated-turn split).
    #[test]
    fn euler_rates_from_body_rates() {
        let (a, b, c) = euler_rates(0.0, 0.0, &Vector3::new(0.1, 0.2, 0.3));
        assert!((a - 0.1).abs() < 1e-15 && (b - 0.2).abs() < 1e-15 && (c - 0.3).abs() < 1e-15);
        let phi = 30f64.to_radians();
        let (phidot, thetadot, psidot) = euler_rates(phi, 0.0, &Vector3::new(0.0, 0.0, 0.2));
        assert!(phidot.abs() < 1e-15);
        assert!((thetadot + 0.2 * phi.sin()).abs() < 1e-15);
        assert!((psidot - 0.2 * phi.cos()).abs() < 1e-15);
        assert!(
            euler_rates(
                0.0,
                std::f64::consts::FRAC_PI_2,
                &Vector3::new(0.0, 0.0, 1.0)
            )
            .2
            .is_finite()
        );
    }

    // Unaccelerated, wings level: the accelerometer reads −g on body z (−32.174 ft/s²) and nothing
    // on x, y, and the ball is centred. Banked 30° in unaccelerated flight (a slip), gravity has a
    // body-y component g·sin φ·cos θ and the ball moves to the low (right) wing.
    #[test]
    fn specific_force_and_slip_ball() {
        let mut s = snapshot();
        s.euler = soar_dynamics::EulerAngles::default();
        let fdm = context().packet(&s, &LoggedControls::default(), None, 0);
        let g_fps2 = 9.80665 / 0.3048;
        assert!(fdm.accel_pilot_body_fps2[0].abs() < 1e-6);
        assert!(fdm.accel_pilot_body_fps2[1].abs() < 1e-6);
        assert!((f64::from(fdm.accel_pilot_body_fps2[2]) + g_fps2).abs() < 1e-4);
        assert!(fdm.slip_deg.abs() < 1e-6);
        let banked = context().packet(&snapshot(), &LoggedControls::default(), None, 0);
        let expected_y = -g_fps2 * 30f64.to_radians().sin() * 0.05f64.cos();
        assert!((f64::from(banked.accel_pilot_body_fps2[1]) - expected_y).abs() < 1e-4);
        assert!(banked.slip_deg > 0.0);
        // A level coordinated turn: the centripetal acceleration g·tan φ towards the turn centre
        // (here east, the turn to the right of a northbound heading) cancels the body-y force.
        let mut turning = snapshot();
        turning.euler = soar_dynamics::EulerAngles {
            roll_rad: 30f64.to_radians(),
            pitch_rad: 0.0,
            yaw_rad: 0.0,
        };
        let centripetal = Vector3::new(0.0, 9.80665 * 30f64.to_radians().tan(), 0.0);
        let fdm = context().packet(&turning, &LoggedControls::default(), Some(centripetal), 0);
        assert!(
            fdm.accel_pilot_body_fps2[1].abs() < 1e-4,
            "{:?}",
            fdm.accel_pilot_body_fps2
        );
        assert!(fdm.slip_deg.abs() < 1e-3);
    }

    // Stall warning: 0 below C_L,max/1.05², 1 at C_L,max; halfway between them 0.5.
    #[test]
    fn stall_warning_ramps_to_the_stall() {
        assert_eq!(stall_warning(0.5, 1.2), 0.0);
        assert_eq!(stall_warning(1.2, 1.2), 1.0);
        assert_eq!(stall_warning(1.5, 1.2), 1.0);
        let half = 1.2 * 0.5 * (1.0 + STALL_WARNING_ONSET);
        assert!((stall_warning(half, 1.2) - 0.5).abs() < 1e-12);
        assert_eq!(stall_warning(1.0, 0.0), 0.0);
    }

    // Surfaces: deflection over limit, clamped; left aileron opposite the right; none without
    // limits.
    #[test]
    fn surfaces_are_normalised_by_known_limits_only() {
        let controls = LoggedControls {
            elevator_rad: -0.2,
            aileron_rad: 0.6,
            rudder_rad: 0.1,
            throttle: 0.0,
        };
        let fdm = context().packet(&snapshot(), &controls, None, 0);
        assert_eq!(fdm.elevator, -0.5);
        assert_eq!(fdm.right_aileron, 1.0);
        assert_eq!(fdm.left_aileron, -1.0);
        assert!((fdm.rudder - 0.2).abs() < 1e-7);
        let without = FdmContext {
            surface_limits: None,
            ..context()
        };
        let fdm = without.packet(&snapshot(), &controls, None, 0);
        assert_eq!(
            [
                fdm.elevator,
                fdm.left_aileron,
                fdm.right_aileron,
                fdm.rudder
            ],
            [0.0; 4]
        );
    }

    // Decimation of a 50-Hz controller (t_k = 0.02·k, as the runner computes it): at 10 Hz every
    // fifth instant starts a new interval (k = 0, 5, 10, …), at 60 Hz every instant does, and
    // at 50 Hz too, despite t_k·50 landing a rounding error below k.
    #[test]
    fn decimation_by_simulation_time() {
        let sent = |rate_hz: f64| -> Vec<u64> {
            let mut last = None;
            (0..100u64)
                .filter(|&k| {
                    let interval = send_interval(0.02 * k as f64, rate_hz);
                    let new = last != Some(interval);
                    last = Some(interval);
                    new
                })
                .collect()
        };
        assert_eq!(sent(10.0), (0..100).step_by(5).collect::<Vec<_>>());
        assert_eq!(sent(60.0).len(), 100);
        assert_eq!(sent(50.0).len(), 100);
        assert_eq!(sent(1.0), vec![0, 50]);
    }

    #[test]
    fn bad_rate_and_address_are_input_errors() {
        let error = FlightGearStream::new("127.0.0.1:5500", 0.0, context()).unwrap_err();
        assert!(error.is_input_error() && error.to_string().contains("--fg-rate"));
        let error = FlightGearStream::new("no-port-here", 60.0, context()).unwrap_err();
        assert!(
            error.is_input_error() && error.to_string().contains("HOST:PORT"),
            "{error}"
        );
    }
}
