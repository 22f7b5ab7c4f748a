//! `soar fly`: the human-in-the-loop mode (issue 8; Joseph 2021 §3.2.3.4 and §4.2).
//!
//! The scenario flies as `soar run` would fly it — model, wind, trim, stop conditions, throttle
//! schedule, recording — except that its controller is replaced by a pilot: soar-guidance's
//! [`PilotInput`] (stick → surfaces about the trim deflections) or, with `--assist`,
//! [`AssistedPilot`] (stick → bank and pitch attitude through the autopilot's inner loops). The
//! axes come from any [`AxisSource`]: a gamepad, the keyboard's virtual stick
//! ([`terminal::KeyboardAxes`]), or a scripted source in the tests.
//!
//! Every command the pilot produces is recorded at its controller instant and written as
//! `pilot-inputs.csv` in the scripted-controls format of soar-guidance's `fixed` module, so that
//! `controller: Scripted(path: "…/pilot-inputs.csv", interpolation: Hold)` flies the same flight
//! again (see docs/pilot.md). [`fly`] is the whole flight without any terminal, so that the tests
//! drive exactly the code the CLI drives.

pub(crate) mod terminal;

use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use soar_guidance::{
    AssistedPilot, AutopilotConfig, AxisSource, Controller, ControllerStatus, Observation,
    PilotInput, PilotInputConfig, SixDofControllerSpec, SurfaceCommand,
};
use soar_interchange::realtime::RealtimePacer;
use soar_scenario::observer::RunObserver;
use soar_scenario::schema::ModelSpec;
use soar_scenario::{LoadedScenario, RunOptions, RunResult, ScenarioError, SixDofStart};

/// The file the pilot's commands are written to, in the output folder.
pub(crate) const PILOT_INPUTS_FILE: &str = "pilot-inputs.csv";

/// How a flight is flown.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct FlyOptions {
    /// Fly through the autopilot's inner loops (attitude command) instead of surfaces.
    pub assist: bool,
    /// Override the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// One command of the pilot, at the controller instant it was produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PilotSample {
    /// Simulation time, s.
    pub time_s: f64,
    /// The command.
    pub command: SurfaceCommand,
}

/// A flown flight: the run as `soar run` records it, and the pilot's commands.
#[derive(Debug)]
pub(crate) struct Flight {
    pub result: RunResult,
    pub pilot_inputs: Vec<PilotSample>,
    /// The controller period of the pilot, s (the replay's `period_s`).
    pub period_s: f64,
}

/// The pilot mapping: the scenario's own `Pilot(...)` config if it has one, else the default
/// (null zone 5 %, expo 0.3, ±25° at full stick: soar-guidance's [`PilotInputConfig::default`],
/// standing in for the lost values of the thesis' Fig. 3.42).
pub(crate) fn pilot_config(loaded: &LoadedScenario) -> PilotInputConfig {
    match &loaded.scenario.model {
        ModelSpec::SixDof {
            controller: SixDofControllerSpec::Pilot(config),
        } => *config,
        _ => PilotInputConfig::default(),
    }
}

/// The inner-loop gains of `--assist`: the scenario's autopilot gains where its controller has
/// them (so the assisted pilot flies the airframe with the gains tuned for it), else the default
/// cascade (Joseph 2021 Table 3.5 as retuned).
pub(crate) fn assist_autopilot(loaded: &LoadedScenario) -> AutopilotConfig {
    match &loaded.scenario.model {
        ModelSpec::SixDof { controller } => match controller {
            SixDofControllerSpec::Autopilot(hold) => hold.autopilot,
            SixDofControllerSpec::Waypoints(waypoints) => waypoints.autopilot,
            SixDofControllerSpec::DynamicSoaring(cycle) => cycle.autopilot,
            SixDofControllerSpec::Scheduled(scheduled) => scheduled.autopilot,
            _ => AutopilotConfig::default(),
        },
        ModelSpec::PointMass { .. } => AutopilotConfig::default(),
    }
}

/// `Ok` for a 6-DoF scenario whose pilot mapping (and, with `assist`, autopilot gains) are valid;
/// the error `soar fly` gives otherwise, before any device or terminal is touched.
pub(crate) fn check_flyable(loaded: &LoadedScenario, assist: bool) -> Result<(), ScenarioError> {
    if let ModelSpec::PointMass { .. } = loaded.scenario.model {
        return Err(ScenarioError::invalid(
            &loaded.path,
            "model",
            "soar fly needs a 6-DoF model (`SixDof(...)`), flown by stick and surfaces; this \
             scenario uses the point-mass model, which has no control surfaces",
        ));
    }
    let invalid = |e: soar_guidance::GuidanceError| {
        ScenarioError::invalid(&loaded.path, "model.controller", e.to_string())
    };
    pilot_config(loaded).validate().map_err(invalid)?;
    if assist {
        assist_autopilot(loaded)
            .validate("assist.autopilot")
            .map_err(invalid)?;
    }
    Ok(())
}

/// Wraps the pilot and records every command it produces.
#[derive(Debug)]
struct Recording<'a> {
    pilot: Box<dyn Controller<Controls = SurfaceCommand> + 'a>,
    record: &'a mut Vec<PilotSample>,
}

impl Controller for Recording<'_> {
    type Controls = SurfaceCommand;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> SurfaceCommand {
        let command = self.pilot.update(observation, dt_s);
        self.record.push(PilotSample {
            time_s: observation.time_s,
            command,
        });
        command
    }

    fn status(&self) -> ControllerStatus {
        self.pilot.status()
    }

    fn reset(&mut self) {
        self.pilot.reset();
        self.record.clear();
    }

    fn period_s(&self) -> f64 {
        self.pilot.period_s()
    }
}

/// Flies `loaded` with the pilot reading `source`; `observer` sees every controller instant (the
/// CLI's pacer, display and quit key) and may end the flight.
///
/// # Errors
/// A point-mass scenario, an invalid pilot mapping or autopilot gains, and everything
/// [`soar_scenario::run`] reports.
pub(crate) fn fly(
    loaded: &LoadedScenario,
    options: &FlyOptions,
    mut source: Box<dyn AxisSource>,
    observer: &mut dyn RunObserver,
) -> Result<Flight, ScenarioError> {
    check_flyable(loaded, options.assist)?;
    let config = pilot_config(loaded);
    let autopilot = assist_autopilot(loaded);
    let assist = options.assist;
    let mut record = Vec::new();
    let record_ref = &mut record;
    let factory = Box::new(move |start: &SixDofStart| {
        // A virtual throttle starts at the trim throttle, so that the first instant flies trim.
        source.start_throttle(config.raw_throttle_for(start.controls.throttle));
        let pilot: Box<dyn Controller<Controls = SurfaceCommand>> = if assist {
            Box::new(AssistedPilot::new(
                config,
                autopilot,
                source,
                start.controls,
            )?)
        } else {
            Box::new(PilotInput::new(config, source)?.with_trim(start.controls))
        };
        Ok(Box::new(Recording {
            pilot,
            record: record_ref,
        })
            as Box<dyn Controller<Controls = SurfaceCommand> + '_>)
    });
    let run_options = RunOptions {
        duration_s: options.duration_s,
    };
    let result =
        soar_scenario::prepare_with_controller(loaded, &run_options, factory)?.fly(observer);
    Ok(Flight {
        result,
        pilot_inputs: record,
        period_s: config.period_s,
    })
}

/// The pilot's commands as a scripted-controls CSV (soar-guidance's `fixed` module format):
/// `time_s, elevator_deg, aileron_deg, rudder_deg, throttle`, one row per controller instant.
/// Numbers are written in Rust's shortest round-trip form, so times read back exactly and a
/// deflection to within the last bit of the degree conversion.
pub(crate) fn pilot_inputs_csv(samples: &[PilotSample], scenario: &str, period_s: f64) -> String {
    let mut csv = String::with_capacity(64 * (samples.len() + 4));
    let _ = writeln!(
        csv,
        "# soar fly: the pilot's commands for scenario `{scenario}`, one row per controller \
         instant ({period_s} s). Replay with\n# controller: Scripted(path: \"{PILOT_INPUTS_FILE}\", \
         interpolation: Hold, period_s: {period_s}) (docs/pilot.md)"
    );
    csv.push_str("time_s,elevator_deg,aileron_deg,rudder_deg,throttle\n");
    for s in samples {
        let c = &s.command;
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            s.time_s,
            c.elevator_rad.to_degrees(),
            c.aileron_rad.to_degrees(),
            c.rudder_rad.to_degrees(),
            c.throttle
        );
    }
    csv
}

/// Writes `summary.json`, `trajectory.csv` and `pilot-inputs.csv` into `dir`.
///
/// # Errors
/// A folder or file that cannot be written.
pub(crate) fn write_flight(flight: &Flight, dir: &Path) -> Result<(), ScenarioError> {
    soar_scenario::write_outputs(&flight.result, dir)?;
    let csv = pilot_inputs_csv(
        &flight.pilot_inputs,
        &flight.result.summary.scenario,
        flight.period_s,
    );
    soar_scenario::output::write_atomic(&dir.join(PILOT_INPUTS_FILE), csv.as_bytes())?;
    Ok(())
}

/// Height a live cycle boundary needs on both sides, m (assumed: 5 m is well above the altitude
/// wobble of a hand-flown glide and well below the 20–70 m swing of a dynamic-soaring cycle,
/// thesis §4.1; the summary's own cycle detection, run afterwards on the whole trajectory, uses a
/// quarter of the run's altitude range instead).
pub(crate) const LIVE_CYCLE_PROMINENCE_M: f64 = 5.0;

/// Counts dynamic-soaring cycles while they are flown, for the live display: a cycle starts at
/// each altitude minimum (the lower turn) once the aircraft has climbed
/// [`LIVE_CYCLE_PROMINENCE_M`] above it after a descent of as much; the current cycle's energy
/// gain is the air-relative energy now minus at that minimum. A controller that counts its own
/// cycles (the cycle controller, in a replay) is not needed: the pilot has no phases.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LiveCycles {
    seeking_minimum: bool,
    descended: bool,
    /// Height, energy and time at the running extreme (lowest while seeking a minimum).
    extreme_height_m: f64,
    extreme_energy_j: f64,
    extreme_time_s: f64,
    reference_height_m: f64,
    started: bool,
    /// Minima found so far (cycle starts).
    minima: u32,
    /// Air-relative energy at the start of the current cycle (or of the flight), J.
    cycle_start_energy_j: f64,
    cycle_start_s: f64,
}

impl Default for LiveCycles {
    fn default() -> Self {
        Self {
            seeking_minimum: true,
            descended: false,
            extreme_height_m: f64::INFINITY,
            extreme_energy_j: 0.0,
            extreme_time_s: 0.0,
            reference_height_m: 0.0,
            started: false,
            minima: 0,
            cycle_start_energy_j: 0.0,
            cycle_start_s: 0.0,
        }
    }
}

impl LiveCycles {
    /// One sample of height (m), air-relative energy (J) and time (s).
    pub(crate) fn update(&mut self, height_m: f64, energy_air_j: f64, time_s: f64) {
        if !self.started {
            self.started = true;
            self.reference_height_m = height_m;
            self.extreme_height_m = height_m;
            self.extreme_energy_j = energy_air_j;
            self.extreme_time_s = time_s;
            self.cycle_start_energy_j = energy_air_j;
            self.cycle_start_s = time_s;
        }
        let prominence = LIVE_CYCLE_PROMINENCE_M;
        if self.seeking_minimum {
            if height_m < self.extreme_height_m {
                self.extreme_height_m = height_m;
                self.extreme_energy_j = energy_air_j;
                self.extreme_time_s = time_s;
            }
            if self.reference_height_m - self.extreme_height_m >= prominence {
                self.descended = true;
            }
            if height_m - self.extreme_height_m >= prominence {
                if self.descended {
                    self.minima += 1;
                    self.cycle_start_energy_j = self.extreme_energy_j;
                    self.cycle_start_s = self.extreme_time_s;
                }
                self.seeking_minimum = false;
                self.extreme_height_m = height_m;
            }
        } else {
            if height_m > self.extreme_height_m {
                self.extreme_height_m = height_m;
            }
            if self.extreme_height_m - height_m >= prominence {
                self.seeking_minimum = true;
                self.descended = true;
                self.reference_height_m = self.extreme_height_m;
                self.extreme_height_m = height_m;
                self.extreme_energy_j = energy_air_j;
                self.extreme_time_s = time_s;
            }
        }
    }

    /// Complete cycles so far (between two minima).
    pub(crate) fn complete(&self) -> u32 {
        self.minima.saturating_sub(1)
    }

    /// When the current cycle (the flight, before the first minimum) started, s.
    pub(crate) fn cycle_start_s(&self) -> f64 {
        self.cycle_start_s
    }

    /// Energy now minus at the start of the current cycle (of the flight before the first
    /// minimum), J.
    pub(crate) fn gain_j(&self, energy_air_j: f64) -> f64 {
        energy_air_j - self.cycle_start_energy_j
    }
}

/// The reason recorded when the pilot quits.
pub(crate) const PILOT_QUIT: &str = "pilot quit";

/// `soar fly`: choose the input, take the terminal, fly, restore it, write the outputs.
/// Exit codes as for `soar run`; no input device and no terminal is an input error (3) given at
/// once, before anything waits for a key.
pub(crate) fn command(args: &crate::args::FlyArgs) -> ExitCode {
    let Some(pacer) = RealtimePacer::new(args.speed) else {
        eprintln!(
            "soar: --speed {}: expected a finite number > 0 (times real time)",
            args.speed
        );
        return ExitCode::from(super::EXIT_CONFIG);
    };
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| super::default_out("fly-", &args.scenario.file));
    if let Err(code) = super::check_out_dir("--out", &out_dir) {
        return code;
    }
    let loaded = match args
        .scenario
        .load()
        .and_then(|loaded| check_flyable(&loaded, args.assist).map(|()| loaded))
    {
        Ok(loaded) => loaded,
        Err(error) => return super::input_error(&error),
    };
    let mut stream = match args.flightgear.target() {
        None => None,
        Some((address, rate_hz)) => match soar_interchange::flightgear::FlightGearStream::new(
            &address,
            rate_hz,
            soar_interchange::flightgear::FdmContext::for_scenario(&loaded),
        ) {
            Ok(stream) => Some(stream),
            Err(error) => {
                eprintln!("soar: {error}");
                return ExitCode::from(if error.is_input_error() {
                    super::EXIT_CONFIG
                } else {
                    super::EXIT_RUNTIME
                });
            }
        },
    };
    let has_terminal = std::io::stdin().is_terminal() && std::io::stdout().is_terminal();
    let gamepad = if args.keyboard {
        Err("--keyboard asks for the keyboard".to_owned())
    } else {
        soar_guidance::open_gamepad()
    };
    if let (Err(reason), false) = (&gamepad, has_terminal) {
        eprintln!(
            "soar: fly: no input device: {reason}; the keyboard needs a terminal, but standard \
             input or output is not a terminal; run `soar fly` in a terminal, or build with \
             `--features gamepad` and connect a joystick"
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let quit = Arc::new(AtomicBool::new(false));
    let session = if has_terminal {
        match terminal::TerminalSession::start() {
            Ok(session) => Some(session),
            Err(error) => {
                eprintln!("soar: fly: cannot take over the terminal: {error}");
                return ExitCode::from(super::EXIT_RUNTIME);
            }
        }
    } else {
        None
    };
    // With a terminal the keys are read even when a gamepad flies: q still quits.
    let keyboard = match session
        .as_ref()
        .map(terminal::TerminalSession::reports_releases)
    {
        Some(releases) => match terminal::start_keyboard(Arc::clone(&quit), releases) {
            Ok(keyboard) => Some(keyboard),
            Err(error) => {
                drop(session);
                eprintln!("soar: fly: cannot read the keyboard: {error}");
                return ExitCode::from(super::EXIT_RUNTIME);
            }
        },
        None => None,
    };
    let (source, reader): (Box<dyn AxisSource>, _) = match (gamepad, keyboard) {
        (Ok(pad), keyboard) => (pad, keyboard.map(|(_, reader)| reader)),
        (Err(_), Some((axes, reader))) => (Box::new(axes), Some(reader)),
        // Checked above: without a gamepad there is a terminal, and so a keyboard.
        (Err(reason), None) => {
            eprintln!("soar: fly: no input device: {reason}");
            return ExitCode::from(super::EXIT_CONFIG);
        }
    };
    let input = source.describe();
    if session.is_none() {
        eprintln!(
            "soar: fly: {input} without a terminal: no live display and no quit key; the flight \
             ends at duration_s ({} s) or a stop condition",
            loaded.scenario.duration_s
        );
    }
    let mode = if args.assist {
        "assisted: the stick commands bank and pitch attitude, the autopilot flies the surfaces"
    } else {
        "direct: the stick moves the surfaces about their trim"
    };
    let display = session.as_ref().map(|_| {
        terminal::Display::new(vec![
            format!(
                "soar fly: {} ({}x real time)",
                loaded.scenario.name, args.speed
            ),
            format!("input:  {input}"),
            format!("mode:   {mode}"),
            "keys:   arrows/WASD stick (up = nose down), Z/X rudder, +/- throttle, q or Esc quits"
                .to_owned(),
        ])
    });
    let mut cockpit = terminal::Cockpit::new(pacer, quit, display);
    let options = FlyOptions {
        assist: args.assist,
        duration_s: None,
    };
    // The cockpit paces first, then the packet leaves when its simulation time is due.
    let mut observers = super::Observers(vec![&mut cockpit]);
    if let Some(stream) = stream.as_mut() {
        observers.0.push(stream);
    }
    let flown = fly(&loaded, &options, source, &mut observers);
    drop(observers);
    // Give the terminal back before anything is printed.
    drop(reader);
    drop(session);
    let flight = match flown {
        Ok(flight) => flight,
        Err(error) => return super::input_error(&error),
    };
    if let Err(error) = write_flight(&flight, &out_dir) {
        eprintln!("soar: {error}");
        return ExitCode::from(super::EXIT_RUNTIME);
    }
    print_flight(
        args,
        &flight,
        &input,
        cockpit.pacer(),
        stream.as_ref(),
        &out_dir,
    );
    ExitCode::SUCCESS
}

/// What `soar fly` prints after the flight: the summary, the input, the pacing, the outputs and
/// the command that replays the recorded flight.
fn print_flight(
    args: &crate::args::FlyArgs,
    flight: &Flight,
    input: &str,
    pacer: &RealtimePacer,
    stream: Option<&soar_interchange::flightgear::FlightGearStream>,
    out_dir: &Path,
) {
    print!("{}", flight.result.summary.human_report(false));
    println!("input:     {input}");
    println!("pacing:    {}", pacer.report());
    if let Some(stream) = stream {
        println!("flightgear: {}", stream.report());
    }
    println!("outputs:   {}", out_dir.display());
    // The replay flies the same scenario with the same overrides and the recorded controls.
    let csv = out_dir.join(PILOT_INPUTS_FILE);
    let csv = std::path::absolute(&csv).unwrap_or(csv);
    let mut replay = format!("soar run {}", args.scenario.file.display());
    for o in &args.scenario.overrides {
        let _ = write!(replay, " --set '{o}'");
    }
    let _ = write!(
        replay,
        " --set 'model.controller=Scripted(path: {:?}, interpolation: Hold, period_s: {})' \
         --set duration_s={}",
        csv.display().to_string(),
        flight.period_s,
        flight.result.summary.sim_time_s
    );
    println!("replay:    {replay}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use soar_guidance::PilotAxes;
    use soar_scenario::EndReason;
    use std::path::PathBuf;

    use soar_scenario::observer::{LiveFrame, NoObserver, ObserverAction};
    use soar_scenario::overrides::Override;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .canonicalize()
            .unwrap()
    }

    /// The thesis scenario, started at 60 m so that the stirring pilot has room below.
    const HIGHER_START: &str = "initial.altitude_m=60.0";

    fn scenario() -> LoadedScenario {
        let path = root().join("scenarios/thesis-albatross-uav-log-shear.ron");
        soar_scenario::load_scenario(&path, &[HIGHER_START.parse().unwrap()]).unwrap()
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("soar-fly-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A pilot who stirs the stick: every axis a different sine of the poll count, a throttle
    /// step, and stretches of centred stick (inside the null zone) — a deterministic human.
    #[derive(Debug, Default)]
    struct StirringPilot {
        polls: u64,
    }

    impl AxisSource for StirringPilot {
        fn poll(&mut self) -> PilotAxes {
            let t = self.polls as f64 * 0.02;
            self.polls += 1;
            let centred = (t % 2.0) > 1.5;
            PilotAxes {
                roll: if centred { 0.01 } else { 0.3 * (1.3 * t).sin() },
                pitch: if centred { 0.0 } else { 0.25 * (0.9 * t).sin() },
                yaw: 0.3 * (2.1 * t).cos(),
                throttle: if t < 2.0 { 0.6 } else { 0.0 },
            }
        }

        fn describe(&self) -> String {
            "a stirring test pilot".to_owned()
        }
    }

    /// Stops the flight at `at_s` as the quit key would.
    struct QuitAt(f64);

    impl RunObserver for QuitAt {
        fn on_frame(&mut self, frame: &LiveFrame<'_>) -> ObserverAction {
            if frame.snapshot.time_s >= self.0 {
                ObserverAction::Stop(PILOT_QUIT.to_owned())
            } else {
                ObserverAction::Continue
            }
        }
    }

    /// Records a flight through [`fly`], writes it, replays `pilot-inputs.csv` with the Scripted
    /// controller through a `--set model.controller=…` override (the command docs/pilot.md
    /// gives), and compares the two trajectories sample by sample.
    fn record_and_replay(assist: bool, name: &str) {
        let loaded = scenario();
        let options = FlyOptions {
            assist,
            duration_s: Some(8.0),
        };
        let flight = fly(
            &loaded,
            &options,
            Box::new(StirringPilot::default()),
            &mut QuitAt(6.0),
        )
        .unwrap();
        let summary = &flight.result.summary;
        assert_eq!(
            summary.end_reason,
            EndReason::Interrupted {
                time_s: 6.0,
                reason: PILOT_QUIT.to_owned()
            },
            "{}",
            summary.end_reason.describe()
        );
        // One command per controller instant (0.02 s) up to and including the quit instant.
        assert_eq!(flight.pilot_inputs.len(), 301);
        let dir = scratch(name);
        write_flight(&flight, &dir).unwrap();
        for file in ["summary.json", "trajectory.csv", PILOT_INPUTS_FILE] {
            assert!(dir.join(file).is_file(), "{file}");
        }

        let csv = dir.join(PILOT_INPUTS_FILE);
        let replay_controller = format!(
            "model.controller=Scripted(path: {:?}, interpolation: Hold, period_s: {})",
            csv.display().to_string(),
            flight.period_s
        );
        let duration = format!("duration_s={}", summary.sim_time_s);
        let overrides: Vec<Override> = [HIGHER_START.to_owned(), replay_controller, duration]
            .iter()
            .map(|o| o.parse().unwrap())
            .collect();
        let replay_scenario = soar_scenario::load_scenario(&loaded.path, &overrides).unwrap();
        let replay = soar_scenario::run(&replay_scenario, &RunOptions::default()).unwrap();
        assert!(replay.summary.end_reason.is_completed());
        assert_eq!(replay.summary.sim_time_s, summary.sim_time_s);

        // The flight's samples are every 0.1 s up to the quit; the replay's are the same instants
        // plus its final one at the quit time.
        let flown = &flight.result.trajectory;
        assert!(flown.len() >= 60, "{}", flown.len());
        let mut worst: f64 = 0.0;
        for (a, b) in flown.iter().zip(&replay.trajectory) {
            assert_eq!(a.t_s, b.t_s);
            for (x, y) in [
                (a.north_m, b.north_m),
                (a.east_m, b.east_m),
                (a.altitude_m, b.altitude_m),
                (a.vn_mps, b.vn_mps),
                (a.ve_mps, b.ve_mps),
                (a.vd_mps, b.vd_mps),
                (a.roll_deg, b.roll_deg),
                (a.pitch_deg, b.pitch_deg),
                (a.heading_deg, b.heading_deg),
                (a.p_dps, b.p_dps),
                (a.q_dps, b.q_dps),
                (a.r_dps, b.r_dps),
                (a.elevator_deg, b.elevator_deg),
                (a.aileron_deg, b.aileron_deg),
                (a.throttle, b.throttle),
            ] {
                // Relative to the quantity's size, floored at 1 so that a zero crossing compares
                // absolutely; the only difference is the last bit of the degree conversion.
                let relative = (x - y).abs() / x.abs().max(1.0);
                worst = worst.max(relative);
                assert!(relative < 1e-9, "t = {}: {x} vs {y}", a.t_s);
            }
        }
        assert!(worst < 1e-9, "worst relative difference {worst}");
        // The pilot really flew: the stick moved the surfaces away from trim.
        let (lo, hi) = flown.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
            (lo.min(s.aileron_deg), hi.max(s.aileron_deg))
        });
        assert!(hi - lo > 1.0, "aileron range {lo}..{hi}°");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn recorded_pilot_inputs_replay_the_flight() {
        record_and_replay(false, "direct");
    }

    #[test]
    fn recorded_assisted_flight_replays_too() {
        record_and_replay(true, "assist");
    }

    #[test]
    fn centred_stick_flies_the_trim() {
        // With the stick centred and the throttle at trim, the pilot's first command is the
        // trim: the replay of an untouched stick is a trimmed straight flight.
        #[derive(Debug, Default)]
        struct HandsOff(f64);
        impl AxisSource for HandsOff {
            fn poll(&mut self) -> PilotAxes {
                PilotAxes {
                    throttle: self.0,
                    ..PilotAxes::default()
                }
            }
            fn describe(&self) -> String {
                "hands off".to_owned()
            }
            fn start_throttle(&mut self, raw: f64) {
                self.0 = raw;
            }
        }
        let mut loaded = scenario();
        loaded.scenario.propulsion.throttle.clear();
        let flight = fly(
            &loaded,
            &FlyOptions {
                assist: false,
                duration_s: Some(1.0),
            },
            Box::new(HandsOff::default()),
            &mut NoObserver,
        )
        .unwrap();
        let first = flight.pilot_inputs[0].command;
        let trajectory = &flight.result.trajectory;
        // The trim holds the initial height and airspeed over the second (a trimmed state's
        // derivative is zero to the trim solver's tolerance).
        let last = trajectory.last().unwrap();
        assert!((last.altitude_m - 60.0).abs() < 0.05, "{}", last.altitude_m);
        assert!(
            (last.airspeed_mps - 20.0).abs() < 0.05,
            "{}",
            last.airspeed_mps
        );
        assert!(
            first.throttle > 0.0 && first.elevator_rad != 0.0,
            "{first:?}"
        );
    }

    #[test]
    fn point_mass_scenario_is_refused_at_model() {
        let path = root().join("scenarios/barnes-tilted-circle.ron");
        let loaded = soar_scenario::load_scenario(&path, &[]).unwrap();
        let error = fly(
            &loaded,
            &FlyOptions::default(),
            Box::new(StirringPilot::default()),
            &mut NoObserver,
        )
        .unwrap_err()
        .to_string();
        assert!(
            error.contains("field `model`") && error.contains("6-DoF"),
            "{error}"
        );
    }

    #[test]
    fn pilot_inputs_csv_reads_back_as_a_script() {
        let samples = [
            PilotSample {
                time_s: 0.0,
                command: SurfaceCommand {
                    elevator_rad: -0.1,
                    aileron_rad: 0.2,
                    rudder_rad: 0.0,
                    throttle: 0.5,
                    wingspan_m: None,
                },
            },
            PilotSample {
                time_s: 0.02,
                command: SurfaceCommand {
                    elevator_rad: 0.3,
                    aileron_rad: -0.05,
                    rudder_rad: 0.01,
                    throttle: 0.0,
                    wingspan_m: None,
                },
            },
        ];
        let csv = pilot_inputs_csv(&samples, "test", 0.02);
        let mut script = soar_guidance::ScriptedControls::from_csv_str(
            &csv,
            soar_guidance::Interpolation::Hold,
            soar_guidance::ScriptEnd::HoldLast,
            0.02,
        )
        .unwrap();
        assert_eq!(script.len(), 2);
        for (t, s) in [
            (0.0, &samples[0]),
            (0.019, &samples[0]),
            (0.02, &samples[1]),
        ] {
            let c = script.command_at(t);
            for (x, y) in [
                (c.elevator_rad, s.command.elevator_rad),
                (c.aileron_rad, s.command.aileron_rad),
                (c.rudder_rad, s.command.rudder_rad),
                (c.throttle, s.command.throttle),
            ] {
                // rad → deg → rad: at most an ulp or two of the conversion
                assert!((x - y).abs() <= 4.0 * f64::EPSILON * y.abs(), "{x} vs {y}");
            }
        }
    }

    #[test]
    fn live_cycles_count_minima_of_a_sinusoid() {
        // h = 40 − 30·cos(2πt/15): minima at t = 0, 15, 30, 45 s; energy rises 100 J a cycle.
        let mut cycles = LiveCycles::default();
        let period = 15.0;
        let mut gain_at_40 = 0.0;
        for k in 0..=4700 {
            let t = k as f64 * 0.01;
            let h = 40.0 - 30.0 * (2.0 * std::f64::consts::PI * t / period).cos() + 1.0;
            let e = 1000.0 + 100.0 * t / period;
            cycles.update(h, e, t);
            if k == 4000 {
                gain_at_40 = cycles.gain_j(e);
            }
        }
        // The first minimum (t = 0) is the start and not preceded by a descent: minima at 15,
        // 30, 45 s, so two complete cycles.
        assert_eq!(cycles.complete(), 2);
        // At t = 40 s the current cycle began at the t = 30 s minimum: 10 s × 100 J / 15 s.
        assert!(
            (gain_at_40 - 100.0 * 10.0 / 15.0).abs() < 1e-6,
            "{gain_at_40}"
        );
        assert!((cycles.cycle_start_s() - 45.0).abs() < 0.011);
    }
}
