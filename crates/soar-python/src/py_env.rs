//! The Python face of [`crate::env`]: `PointMassEnv`, `VecPointMassEnv` and `CycleExpert`
//! (soar-guidance's dynamic-soaring cycle controller flying the environment through its actions).
//! `soar.envs` wraps them in Gymnasium's `Env` and `VectorEnv`.

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use soar_guidance::{
    BuildContext, CycleConfig, PointMassAirframe, PointMassCommand, PointMassController,
    PointMassControllerSpec, PointMassCycleSpec,
};
use soar_scenario::ScenarioError as RustError;
use soar_scenario::schema::ModelSpec;

use crate::env::{ACTION_LEN, EnvConfig, MAX_VECTOR_ENVS, PointMassEnv, Reward, VecPointMassEnv};
use crate::env6::{SIX_DOF_SUBSTEP_S, SixDofEnv};
use crate::py_api::{Scenario, guard, to_py};

/// The settings a Python caller gives, with the scenario's defaults for the rest.
// tidy: one keyword argument per setting, as the Python constructor takes them
#[allow(clippy::too_many_arguments)]
fn config(
    scenario: &Scenario,
    control_step_s: f64,
    substep_s: Option<f64>,
    time_limit_s: Option<f64>,
    reward: &str,
    progress_bearing_deg: f64,
    energy_weight: f64,
    termination_reward: f64,
    observe_wind: bool,
    randomize: (f64, f64, f64),
) -> PyResult<EnvConfig> {
    let defaults = EnvConfig::for_scenario(&scenario.loaded);
    let reward = match reward {
        "energy" => Reward::Energy,
        "progress" => Reward::Progress {
            bearing_rad: progress_bearing_deg.to_radians(),
            energy_weight,
        },
        other => {
            return Err(to_py(&RustError::invalid(
                &scenario.loaded.path,
                "reward",
                format!("expected \"energy\" or \"progress\", found {other:?}"),
            )));
        }
    };
    Ok(EnvConfig {
        control_step_s,
        substep_s: substep_s.unwrap_or(defaults.substep_s),
        time_limit_s: time_limit_s.unwrap_or(defaults.time_limit_s),
        reward,
        termination_reward,
        observe_wind,
        randomize_height_m: randomize.0,
        randomize_airspeed_mps: randomize.1,
        randomize_heading_rad: randomize.2.to_radians(),
        ..defaults
    })
}

/// One point-mass aircraft (see `soar.envs.DynamicSoaringEnv`).
#[pyclass(module = "soar._soar")]
pub(crate) struct PointMassEnvCore {
    inner: PointMassEnv,
}

/// Observation length, action length, CL range and the defaults of a built environment.
fn describe(env: &PointMassEnv) -> (usize, usize, f64, f64, f64, f64) {
    let polar = env.model().polar();
    let config = env.config();
    (
        config.observation_len(),
        ACTION_LEN,
        polar.cl_min,
        polar.cl_max,
        config.control_step_s,
        config.time_limit_s,
    )
}

fn observation<'py>(py: Python<'py>, env: &PointMassEnv) -> Bound<'py, PyArray1<f32>> {
    let mut out = vec![0f32; env.config().observation_len()];
    env.observe(&mut out);
    PyArray1::from_vec(py, out)
}

#[pymethods]
impl PointMassEnvCore {
    #[allow(clippy::too_many_arguments)]
    #[new]
    #[pyo3(signature = (scenario, control_step_s = 0.1, substep_s = None, time_limit_s = None,
        reward = "energy", progress_bearing_deg = 0.0, energy_weight = 0.0,
        termination_reward = 0.0, observe_wind = false, randomize = (0.0, 0.0, 0.0)))]
    // tidy: one keyword argument per setting (the Python constructor's)
    fn new(
        scenario: &Scenario,
        control_step_s: f64,
        substep_s: Option<f64>,
        time_limit_s: Option<f64>,
        reward: &str,
        progress_bearing_deg: f64,
        energy_weight: f64,
        termination_reward: f64,
        observe_wind: bool,
        randomize: (f64, f64, f64),
    ) -> PyResult<Self> {
        guard(|| {
            let config = config(
                scenario,
                control_step_s,
                substep_s,
                time_limit_s,
                reward,
                progress_bearing_deg,
                energy_weight,
                termination_reward,
                observe_wind,
                randomize,
            )?;
            let inner =
                PointMassEnv::new(scenario.loaded.clone(), config).map_err(|e| to_py(&e))?;
            Ok(Self { inner })
        })
    }

    /// `(observation_len, action_len, cl_min, cl_max, control_step_s, time_limit_s)`.
    fn describe(&self) -> (usize, usize, f64, f64, f64, f64) {
        describe(&self.inner)
    }

    /// The observation's bounds, `(low, high)`.
    fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let (low, high) = self.inner.observation_bounds();
        (low.to_vec(), high.to_vec())
    }

    /// Starts an episode; `seed` restarts the random stream. Returns the observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guard(|| {
            self.inner.reset(seed).map_err(|e| to_py(&e))?;
            Ok(observation(py, &self.inner))
        })
    }

    /// One control step: `(observation, reward, terminated, truncated, termination)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Option<&'static str>,
    )> {
        let a = action.as_slice()?;
        if a.len() != ACTION_LEN {
            return Err(PyValueError::new_err(format!(
                "expected an action of {ACTION_LEN} values, found {}",
                a.len()
            )));
        }
        let outcome = guard(|| Ok(self.inner.step([a[0], a[1]])))?;
        Ok((
            observation(py, &self.inner),
            outcome.reward,
            outcome.termination.is_some(),
            outcome.truncated,
            outcome.termination.map(|t| t.name()),
        ))
    }

    /// Time since the reset, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    /// Position NED, m.
    #[getter]
    fn position_ned_m(&self) -> (f64, f64, f64) {
        let p = self.inner.state().position_ned_m;
        (p.x, p.y, p.z)
    }

    /// Air-relative energy, J (`m·Φ(h) + ½·m·V²`).
    #[getter]
    fn energy_air_j(&self) -> f64 {
        self.inner.snapshot().energy.air_relative_j
    }

    /// Airspeed, m/s.
    #[getter]
    fn airspeed_mps(&self) -> f64 {
        self.inner.state().airspeed_mps
    }

    /// Bank angle, rad.
    #[getter]
    fn bank_rad(&self) -> f64 {
        self.inner.bank_rad()
    }
}

/// N point-mass aircraft stepped together in Rust (see `soar.envs.DynamicSoaringVectorEnv`).
#[pyclass(module = "soar._soar")]
pub(crate) struct VecPointMassEnvCore {
    inner: VecPointMassEnv,
    observation_len: usize,
}

#[pymethods]
impl VecPointMassEnvCore {
    /// `count` copies of `env`'s aircraft.
    #[new]
    fn new(env: &PointMassEnvCore, count: usize) -> PyResult<Self> {
        if count == 0 || count > MAX_VECTOR_ENVS {
            return Err(PyValueError::new_err(format!(
                "num_envs: expected 1 to {MAX_VECTOR_ENVS} aircraft, found {count}"
            )));
        }
        Ok(Self {
            observation_len: env.inner.config().observation_len(),
            inner: VecPointMassEnv::new(env.inner.clone(), count),
        })
    }

    /// Resets every aircraft (aircraft `i` seeded with `seed + i`); returns the observations.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        guard(|| {
            self.inner.reset(seed).map_err(|e| to_py(&e))?;
            let mut out = vec![0f32; self.inner.len() * self.observation_len];
            self.inner.observe(&mut out);
            PyArray1::from_vec(py, out).reshape([self.inner.len(), self.observation_len])
        })
    }

    /// Steps every aircraft with its row of `actions` (N × 2), the GIL released; returns
    /// `(observations, rewards, terminated, truncated)` with gymnasium's next-step autoreset.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.inner.len();
        let actions = actions.as_slice()?;
        if actions.len() != n * ACTION_LEN {
            return Err(PyValueError::new_err(format!(
                "expected actions of shape ({n}, {ACTION_LEN}), found {} values",
                actions.len()
            )));
        }
        let mut observations = vec![0f32; n * self.observation_len];
        let mut rewards = vec![0f64; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        let inner = &mut self.inner;
        guard(|| {
            py.detach(|| {
                inner.step(
                    actions,
                    &mut observations,
                    &mut rewards,
                    &mut terminated,
                    &mut truncated,
                )
            });
            Ok(())
        })?;
        Ok((
            PyArray1::from_vec(py, observations).reshape([n, self.observation_len])?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
        ))
    }

    /// Number of aircraft.
    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

/// soar-guidance's four-phase dynamic-soaring cycle (`DsCycleController` through the point-mass
/// autopilot) as a policy of the environment: it observes the aircraft's state and returns the
/// normalised action that flies its lift coefficient and bank.
#[pyclass(module = "soar._soar")]
pub(crate) struct CycleExpert {
    controller: Mutex<PointMassController>,
}

/// The cycle of the scenario's own `DynamicSoaring` controller (6-DoF or point mass), else the
/// thesis' defaults; without the powered phase, since the environment glides.
fn expert_cycle(scenario: &ModelSpec) -> PointMassCycleSpec {
    let mut spec = match scenario {
        ModelSpec::SixDof {
            controller: soar_guidance::SixDofControllerSpec::DynamicSoaring(cycle),
        } => PointMassCycleSpec {
            cycle: *cycle,
            ..PointMassCycleSpec::default()
        },
        ModelSpec::PointMass {
            controller: PointMassControllerSpec::DynamicSoaring(spec),
        } => **spec,
        _ => PointMassCycleSpec {
            cycle: CycleConfig::default(),
            ..PointMassCycleSpec::default()
        },
    };
    spec.cycle.powered_duration_s = 0.0;
    spec
}

#[pymethods]
impl CycleExpert {
    /// The expert for `env`'s aircraft and scenario; `top_altitude_m` and `bottom_altitude_m`
    /// replace the cycle's.
    #[new]
    #[pyo3(signature = (env, top_altitude_m = None, bottom_altitude_m = None))]
    fn new(
        env: &PointMassEnvCore,
        top_altitude_m: Option<f64>,
        bottom_altitude_m: Option<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let inner = &env.inner;
            let mut spec = expert_cycle(&inner.loaded().scenario.model);
            if let Some(top) = top_altitude_m {
                spec.cycle.top_altitude_m = top;
            }
            if let Some(bottom) = bottom_altitude_m {
                spec.cycle.bottom_altitude_m = bottom;
            }
            let context = BuildContext {
                stall_speed_mps: Some(inner.stall_speed_mps()),
                point_mass: Some(PointMassAirframe::of_model(inner.model())),
                ..BuildContext::default()
            };
            let controller = PointMassControllerSpec::DynamicSoaring(Box::new(spec))
                .build(&context)
                .map_err(|e| {
                    to_py(&RustError::invalid(
                        &inner.loaded().path,
                        "model.controller",
                        e.to_string(),
                    ))
                })?;
            Ok(Self {
                controller: Mutex::new(controller),
            })
        })
    }

    /// The action (2 values in [-1, 1]) for `env`'s current state.
    fn action<'py>(
        &self,
        py: Python<'py>,
        env: &PointMassEnvCore,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let env = &env.inner;
            let observation = env.guidance_observation();
            let mut controller = self
                .controller
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let action = match controller.update(&observation, env.config().control_step_s) {
                PointMassCommand::Direct(controls) => {
                    env.action_for(controls.lift_coefficient, controls.bank_rad)
                }
                PointMassCommand::Scheduled { .. } => [0.0; ACTION_LEN],
            };
            Ok(PyArray1::from_vec(py, action.to_vec()))
        })
    }

    /// The cycle's phase, as trajectory.csv's `phase` column names it.
    fn phase(&self) -> String {
        let controller = self
            .controller
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        controller.status().phase.to_owned()
    }

    /// Back to the start of the cycle (call with the environment's reset).
    fn reset(&self) {
        self.controller
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .reset();
    }
}

/// One rigid-body aircraft flown through the autopilot (see `soar.envs.DynamicSoaring6DoFEnv`).
#[pyclass(module = "soar._soar")]
pub(crate) struct SixDofEnvCore {
    inner: SixDofEnv,
}

#[pymethods]
impl SixDofEnvCore {
    #[allow(clippy::too_many_arguments)]
    #[new]
    #[pyo3(signature = (scenario, control_step_s = 0.1, substep_s = None, time_limit_s = None,
        reward = "energy", progress_bearing_deg = 0.0, energy_weight = 0.0,
        termination_reward = 0.0, observe_wind = false, randomize = (0.0, 0.0, 0.0)))]
    // tidy: one keyword argument per setting (the Python constructor's)
    fn new(
        scenario: &Scenario,
        control_step_s: f64,
        substep_s: Option<f64>,
        time_limit_s: Option<f64>,
        reward: &str,
        progress_bearing_deg: f64,
        energy_weight: f64,
        termination_reward: f64,
        observe_wind: bool,
        randomize: (f64, f64, f64),
    ) -> PyResult<Self> {
        guard(|| {
            let config = config(
                scenario,
                control_step_s,
                Some(substep_s.unwrap_or(SIX_DOF_SUBSTEP_S)),
                time_limit_s,
                reward,
                progress_bearing_deg,
                energy_weight,
                termination_reward,
                observe_wind,
                randomize,
            )?;
            let inner = SixDofEnv::new(scenario.loaded.clone(), config).map_err(|e| to_py(&e))?;
            Ok(Self { inner })
        })
    }

    /// `(observation_len, action_len, 0, 0, control_step_s, time_limit_s)`.
    fn describe(&self) -> (usize, usize, f64, f64, f64, f64) {
        let config = self.inner.config();
        (
            config.observation_len(),
            ACTION_LEN,
            0.0,
            0.0,
            config.control_step_s,
            config.time_limit_s,
        )
    }

    /// The observation's bounds, `(low, high)`.
    fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let (low, high) = self.inner.observation_bounds();
        (low.to_vec(), high.to_vec())
    }

    /// Starts an episode trimmed in a glide; `seed` restarts the random stream.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guard(|| {
            self.inner.reset(seed).map_err(|e| to_py(&e))?;
            let mut out = vec![0f32; self.inner.config().observation_len()];
            self.inner.observe(&mut out);
            Ok(PyArray1::from_vec(py, out))
        })
    }

    /// One control step: `(observation, reward, terminated, truncated, termination)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Option<&'static str>,
    )> {
        let a = action.as_slice()?;
        if a.len() != ACTION_LEN {
            return Err(PyValueError::new_err(format!(
                "expected an action of {ACTION_LEN} values, found {}",
                a.len()
            )));
        }
        let outcome = guard(|| Ok(self.inner.step([a[0], a[1]])))?;
        let mut out = vec![0f32; self.inner.config().observation_len()];
        self.inner.observe(&mut out);
        Ok((
            PyArray1::from_vec(py, out),
            outcome.reward,
            outcome.termination.is_some(),
            outcome.truncated,
            outcome.termination.map(|t| t.name()),
        ))
    }

    /// Time since the reset, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    /// Air-relative energy, J.
    #[getter]
    fn energy_air_j(&self) -> f64 {
        self.inner.snapshot().energy.air_relative_j
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PointMassEnvCore>()?;
    m.add_class::<SixDofEnvCore>()?;
    m.add_class::<VecPointMassEnvCore>()?;
    m.add_class::<CycleExpert>()?;
    Ok(())
}
