//! The command line: one argument struct per command, shared groups flattened into them.
//!
//! Values are parsed into their types by clap where a type exists (`--set PATH=VALUE` into an
//! [`Override`]), so a malformed argument is refused before any file is read, with clap's
//! message naming the option and exit code 2.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use soar_scenario::overrides::Override;
use soar_scenario::schema::{OptimizeObjective, OptimizeTurn};
use soar_scenario::{LoadedScenario, ScenarioError};

/// Dynamic-soaring flight simulation: 6-DoF and point-mass models in wind gradients.
#[derive(Debug, Parser)]
#[command(name = "soar", version, about, long_about = None, after_help = crate::commands::EXIT_CODES_HELP)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Run a scenario file and write summary.json and trajectory.csv.
    #[command(after_help = crate::commands::EXIT_CODES_HELP)]
    Run(RunArgs),
    /// Run the cross product of parameter ranges in parallel, one CSV row per case.
    #[command(after_help = crate::commands::EXIT_CODES_HELP)]
    Sweep(SweepArgs),
    /// Merge sweep folders (shards of one sweep) into one.
    #[command(after_help = crate::commands::EXIT_CODES_HELP)]
    Merge(MergeArgs),
    /// Close a point-mass scheduled cycle: solve the start height and flight-path mean for which
    /// one cycle returns to its start (energy and height closed), and print them as `--set`s.
    Periodic(PeriodicArgs),
    /// Bisect for the weakest wind (or any parameter) that sustains N soaring cycles.
    MinWind(MinWindArgs),
    /// The optimal periodic cycle (direct collocation): the weakest wind, the fastest progress
    /// along a direction, or the largest energy gain; verified, written and replayed
    /// (docs/research-tools.md).
    Optimize(OptimizeArgs),
    /// Tabulate the scenario's atmosphere and wind (speed, direction, gradient) over height as CSV.
    Profile(ProfileArgs),
    /// The talk's feasibility test w'·(V/g)·(L/D)·sin γ > 1 over height, as CSV.
    Feasibility(FeasibilityArgs),
    /// Plot a run's outputs (trajectory.csv, summary.json) as PNG and SVG.
    Plot(PlotArgs),
    /// Import aircraft data from other tools into an airframe file.
    Import {
        #[command(subcommand)]
        command: ImportCommand,
    },
    /// Validate scenario and airframe files without running them.
    Check(CheckArgs),
    /// Fly a 6-DoF scenario by hand in real time (joystick with `--features gamepad`, else the
    /// keyboard); writes summary.json, trajectory.csv and pilot-inputs.csv (docs/pilot.md).
    Fly(FlyArgs),
}

/// A scenario file and the `--set` overrides applied to its text.
#[derive(Debug, Clone, Args)]
pub(crate) struct ScenarioArgs {
    /// The scenario (RON).
    pub file: PathBuf,
    /// Override a field by its dotted path with a RON value, e.g. `duration_s=60`,
    /// `initial.airspeed_mps=18` or a whole wind, `wind=Uniform(speed_mps: 9.0, from_deg: 270.0)`
    /// (repeat for several; a field of the file's own wind is set by its path in that wind,
    /// docs/scenario-format.md).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = parse_override)]
    pub overrides: Vec<Override>,
}

impl ScenarioArgs {
    /// Reads, overrides, parses and validates the scenario, and loads its airframe.
    pub(crate) fn load(&self) -> Result<LoadedScenario, ScenarioError> {
        soar_scenario::load_scenario(&self.file, &self.overrides)
    }
}

fn parse_override(argument: &str) -> Result<Override, String> {
    argument.parse::<Override>().map_err(|e| e.to_string())
}

/// Streaming to FlightGear (`run` and `fly`).
#[derive(Debug, Clone, Args)]
pub(crate) struct FlightGearArgs {
    /// Stream FlightGear native-FDM packets (v24, UDP) to HOST:PORT while flying, positioned
    /// about the scenario's `origin`; paces the run to the wall clock. Start FlightGear with
    /// `fgfs --fdm=null --native-fdm=socket,in,60,,PORT,udp …` (docs/flightgear.md).
    #[arg(long, value_name = "HOST:PORT")]
    pub flightgear: Option<String>,
    /// Packets per second of simulation time sent to FlightGear [default: 60, FlightGear's
    /// usual native-fdm rate].
    #[arg(long, value_name = "HZ", requires = "flightgear")]
    pub fg_rate: Option<f64>,
}

impl FlightGearArgs {
    /// The address and rate to stream to, if any.
    pub(crate) fn target(&self) -> Option<(String, f64)> {
        self.flightgear.clone().map(|address| {
            (
                address,
                self.fg_rate
                    .unwrap_or(soar_interchange::flightgear::DEFAULT_RATE_HZ),
            )
        })
    }
}

/// `soar run`.
#[derive(Debug, Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory [default: out/<file stem>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
    /// Print lengths in feet and speeds in ft/s (the files stay SI).
    #[arg(long)]
    pub imperial: bool,
    /// Pace the run to the wall clock (scheduled against a monotonic clock, so long runs do
    /// not drift) and report at the end whether it kept up (docs/realtime.md).
    #[arg(long)]
    pub realtime: bool,
    /// Real-time speed-up: X simulated seconds per wall-clock second, with --realtime or
    /// --flightgear [default: 1].
    #[arg(long, value_name = "X")]
    pub speed: Option<f64>,
    /// Also write trajectory.acmi, a Tacview recording (as the scenario's `output: (acmi:
    /// true)`; docs/tacview.md).
    #[arg(long)]
    pub acmi: bool,
    #[command(flatten)]
    pub flightgear: FlightGearArgs,
}

/// `soar sweep`.
#[derive(Debug, Args)]
pub(crate) struct SweepArgs {
    /// The scenario (RON).
    pub file: PathBuf,
    /// A swept parameter, PATH=START..END:STEP (END included), e.g.
    /// `wind.reference.speed_mps=6..10:0.5`; repeat for a cross product.
    #[arg(long = "param", value_name = "PATH=START..END:STEP", required = true)]
    pub params: Vec<String>,
    /// Worker threads [default: one per core].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only shard I (0-based) of `--of N`: the cases k with k mod N = I. `auto` reads I and
    /// N from a SLURM job array (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT), a Kubernetes Indexed
    /// Job (JOB_COMPLETION_INDEX, with --of N) or an AWS Batch array job
    /// (AWS_BATCH_JOB_ARRAY_INDEX, _SIZE).
    #[arg(long, value_name = "I|auto")]
    pub shard: Option<ShardArg>,
    /// Number of shards (with --shard I; with --shard auto, the count of a Kubernetes Indexed
    /// Job, and elsewhere a check against the scheduler's).
    #[arg(long, value_name = "N")]
    pub of: Option<usize>,
    /// Output directory [default: out/sweep-<file stem>/]; rerunning into it resumes.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the scenario's duration, s.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// `--shard I` or `--shard auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ShardArg {
    /// `--shard I`.
    Index(usize),
    /// `--shard auto`: from the scheduler's environment.
    Auto,
}

impl std::str::FromStr for ShardArg {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if text == "auto" {
            return Ok(Self::Auto);
        }
        text.parse::<usize>()
            .map(Self::Index)
            .map_err(|_| format!("expected a shard index I ≥ 0 or `auto`, got `{text}`"))
    }
}

/// `soar merge`.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// Sweep folders.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// `soar periodic`.
#[derive(Debug, Args)]
pub(crate) struct PeriodicArgs {
    /// The scenario (a point-mass `Scheduled` one) and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Residual at which the cycle counts as closed, m and m/s.
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,
    /// Cycles flown from the closed start to report the drift.
    #[arg(long, default_value_t = 10)]
    pub cycles: u32,
    /// The start variable solved for beside the flight-path mean: `height` (the start height)
    /// or `airspeed` (the start airspeed; for a linear gradient, where the height does nothing).
    #[arg(long, value_name = "VARIABLE", default_value = "height")]
    pub close_on: soar_research::periodic::CloseOn,
    /// Output directory for periodic.json [default: out/periodic-<file stem>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `soar min-wind`.
#[derive(Debug, Args)]
pub(crate) struct MinWindArgs {
    /// The scenario (RON).
    pub file: PathBuf,
    /// Dotted path of the parameter, e.g. `wind.reference.speed_mps`.
    #[arg(long)]
    pub param: String,
    /// Search bracket LO..HI: HI must sustain, LO must not.
    #[arg(long)]
    pub range: String,
    /// Override a field of the scenario by its dotted path with a RON value before the search,
    /// as `soar run --set` (repeat for several).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = parse_override)]
    pub overrides: Vec<Override>,
    /// Values of the coarse scan from LO to HI before the bisection (≥ 2), which finds a band
    /// that fails above a value that sustains.
    #[arg(long, default_value_t = soar_research::min_wind::DEFAULT_SCAN_POINTS)]
    pub scan: usize,
    /// Cycles to sustain (≥ 2).
    #[arg(long, default_value_t = 5)]
    pub cycles: usize,
    /// Stop when the bracket is this narrow (parameter units).
    #[arg(long, default_value_t = 0.05)]
    pub tol: f64,
    /// Energy margin: cycle N's end energy may fall this fraction below cycle 1's.
    #[arg(long, default_value_t = soar_research::min_wind::DEFAULT_MARGIN_FRACTION)]
    pub margin: f64,
    /// Override the scenario's duration, s.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output directory for min-wind.json [default: out/min-wind-<file stem>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print only the result.
    #[arg(long)]
    pub quiet: bool,
}

/// The default `--time-limit` of `soar optimize`, s: every shipped scenario's solve ends well
/// inside it on this project's 2-core machine (docs/research-tools.md lists the times), and a
/// whole `soar optimize` run with its replay stays under a minute.
pub(crate) const DEFAULT_OPTIMIZE_TIME_LIMIT_S: f64 = 45.0;

/// `soar optimize`.
#[derive(Debug, Args)]
pub(crate) struct OptimizeArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// `min-wind`, `energy`, or `progress:DIRECTION` (upwind, downwind, crosswind, or a bearing
    /// in degrees) [default: the scenario's `optimize.objective`, else min-wind].
    #[arg(long, value_parser = parse_objective)]
    pub objective: Option<OptimizeObjective>,
    /// `weave` (ψ periodic), `loop` (one turn) or N turns (negative: left) [default: the
    /// scenario's `optimize.turn`, else weave].
    #[arg(long, value_parser = parse_turn, allow_hyphen_values = true)]
    pub turn: Option<OptimizeTurn>,
    /// Intervals of the first collocation mesh (the refinement doubles them, up to 256)
    /// [default: 16; at most 128].
    #[arg(long, value_name = "N")]
    pub nodes: Option<usize>,
    /// Wall-time limit of the solve, seconds (every stage of a continuation; a family: each
    /// member). At the limit the last iterate is written and the exit code is 1.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_OPTIMIZE_TIME_LIMIT_S)]
    pub time_limit: f64,
    /// Periods that `soar run optimal.ron` flies (the replay; at least 5 for it to be judged
    /// sustained).
    #[arg(long, value_name = "N", default_value_t = soar_research::optimize::DEFAULT_REPLAY_PERIODS,
          value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub periods: u32,
    /// Print every solver iteration (mesh, iteration, objective, violation, KKT error) on
    /// standard error; without it a terminal shows one updating progress line.
    #[arg(long, conflicts_with = "quiet")]
    pub verbose: bool,
    /// A family: one optimum per value, PATH=START..END:STEP (as `soar sweep`), each warm-started
    /// from its neighbour; writes family.csv and family.png.
    #[arg(long = "param", value_name = "PATH=START..END:STEP")]
    pub param: Option<String>,
    /// Output directory [default: out/optimize-<file stem>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print only the result line.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_objective(text: &str) -> Result<OptimizeObjective, String> {
    let expected = "expected min-wind, energy or progress:DIRECTION (upwind, downwind, crosswind \
                    or a bearing in degrees)";
    match text.trim() {
        "min-wind" => Ok(OptimizeObjective::MinWind),
        "energy" => Ok(OptimizeObjective::Energy),
        other => match other.strip_prefix("progress:").map(str::trim) {
            Some("upwind") => Ok(OptimizeObjective::Upwind),
            Some("downwind") => Ok(OptimizeObjective::Downwind),
            Some("crosswind") => Ok(OptimizeObjective::Crosswind),
            Some(bearing) => bearing
                .parse::<f64>()
                .ok()
                .filter(|b| b.is_finite())
                .map(OptimizeObjective::Progress)
                .ok_or_else(|| format!("`{text}`: {expected}")),
            None => Err(format!("`{text}`: {expected}")),
        },
    }
}

fn parse_turn(text: &str) -> Result<OptimizeTurn, String> {
    match text.trim() {
        "weave" => Ok(OptimizeTurn::Weave),
        "loop" => Ok(OptimizeTurn::Loops(1)),
        n => match n.parse::<i32>() {
            Ok(0) => Ok(OptimizeTurn::Weave),
            Ok(turns) => Ok(OptimizeTurn::Loops(turns)),
            Err(_) => Err(format!(
                "`{text}`: expected weave, loop or a whole number of turns"
            )),
        },
    }
}

/// Heights to tabulate and where to write (`profile` and `feasibility`).
#[derive(Debug, Args)]
pub(crate) struct TableArgs {
    /// Heights above ground A..B:STEP, m (B included).
    #[arg(long, default_value = "1..100:1")]
    pub altitudes: String,
    /// Write the CSV here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `soar profile`.
#[derive(Debug, Args)]
pub(crate) struct ProfileArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub table: TableArgs,
}

/// `soar feasibility`.
#[derive(Debug, Args)]
pub(crate) struct FeasibilityArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub table: TableArgs,
    /// Airspeed V, m/s [default: the best-glide speed at each height].
    #[arg(long)]
    pub airspeed: Option<f64>,
    /// Climb angle γ, degrees.
    #[arg(long, default_value_t = soar_research::feasibility::DEFAULT_CLIMB_DEG)]
    pub climb_deg: f64,
}

/// `soar plot`.
#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    /// The run's output directory.
    pub dir: PathBuf,
    /// Where to write the figures [default: DIR/plots/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The scenario file of the run, for the title (its name and wind) [default: the summary's
    /// scenario name alone].
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Columns of trajectory.csv for flight.png, one panel each, comma-separated
    /// [default: altitude_m,airspeed_mps,lift_coefficient,load_factor,bank_deg]; a column the
    /// file lacks is left out with a note.
    #[arg(long, value_name = "COLUMNS", value_delimiter = ',')]
    pub vars: Option<Vec<String>>,
    /// Show only the samples from A to B seconds, e.g. `--time 100..160`.
    #[arg(long, value_name = "A..B")]
    pub time: Option<crate::commands::plot::TimeWindow>,
}

/// `soar check`.
#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// Scenario or airframe files (RON).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// `soar fly`.
#[derive(Debug, Clone, Args)]
pub(crate) struct FlyArgs {
    /// The scenario (`model: SixDof(...)`) and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Times real time.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Keep the autopilot's inner loops: the stick commands bank and pitch attitude.
    #[arg(long)]
    pub assist: bool,
    /// Output directory [default: out/fly-<file stem>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Fly with the keyboard even when a joystick is connected.
    #[arg(long)]
    pub keyboard: bool,
    #[command(flatten)]
    pub flightgear: FlightGearArgs,
}

/// What `soar import` can read.
#[derive(Debug, Subcommand)]
// The command line is parsed once; boxing AvlArgs would only complicate its many fields.
#[allow(clippy::large_enum_variant)]
pub(crate) enum ImportCommand {
    /// Convert an AVL stability-derivative file (OPER → X → ST file) into a
    /// StabilityDerivatives airframe file (docs/avl-import.md).
    Avl(AvlArgs),
    /// Build a StabilityDerivatives airframe file from a geometry file
    /// (aircraft-data/geometry/*.ron) with soar's vortex-lattice method (docs/vlm.md).
    Geometry(GeometryArgs),
}

/// `soar import geometry` options.
#[derive(Debug, Args)]
pub(crate) struct GeometryArgs {
    /// The geometry file (RON).
    pub file: PathBuf,
    /// The airframe file to write, e.g. aircraft-data/NAME.ron.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Write the hybrid-table form with wingspan as a table axis, the wing telescoped to each
    /// of these spans (metres, or with a unit: 8ft,12ft; strictly increasing).
    #[arg(long, value_delimiter = ',', value_name = "SPAN,SPAN,...")]
    pub spans: Vec<String>,
}

/// `soar import avl` options: what AVL does not know.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct AvlArgs {
    /// The AVL `.st` file.
    pub file: PathBuf,
    /// The airframe file to write, e.g. aircraft-data/NAME.ron.
    #[arg(long)]
    pub out: PathBuf,
    /// Mass, kg [default: the template's].
    #[arg(long, value_name = "KG", required_unless_present = "template")]
    pub mass: Option<f64>,
    /// Inertia about the CG in body axes (x fwd, y right, z down), kg·m²; IXZ is the product
    /// ∫x·z dm [default: the template's].
    #[arg(
        long,
        value_name = "IXX,IYY,IZZ[,IXZ]",
        required_unless_present = "template"
    )]
    pub inertia: Option<String>,
    /// An airframe file (RON) supplying mass, inertia, propulsion, polar limits and stall for
    /// what neither AVL nor an option gives.
    #[arg(long, value_name = "FILE")]
    pub template: Option<PathBuf>,
    /// Which AVL control is soar's elevator, aileron and rudder, by index (d1) or AVL name,
    /// with an optional sign (`-d3`: soar's deflection is minus AVL's), or `none`
    /// [default: by name — elev…, ail…, rud… — with the sign that gives soar's conventions].
    #[arg(long, value_name = "elevator=d1,aileron=d2,rudder=d3")]
    pub controls: Option<String>,
    /// The airframe's name [default: the stem of --out].
    #[arg(long)]
    pub name: Option<String>,
    /// Metres per AVL length unit (Lunit): 1 for an .avl file in metres, 0.3048 in feet,
    /// 0.0254 in inches [default: 1].
    #[arg(long, value_name = "M")]
    pub length_unit: Option<f64>,
    /// Lift coefficient at stall, CL_max (AVL has no stall) [default: the template's].
    #[arg(long, value_name = "CL", required_unless_present = "template")]
    pub cl_max: Option<f64>,
    /// Lowest lift coefficient (negative stall), CL_min [default: the template's].
    #[arg(long, value_name = "CL", required_unless_present = "template")]
    pub cl_min: Option<f64>,
    /// Minimum drag coefficient of the polar [default: the template's, else AVL's CDvis].
    #[arg(long, value_name = "CD")]
    pub cd0: Option<f64>,
    /// Lift coefficient of minimum drag [default: the template's, else 0].
    #[arg(long, value_name = "CL")]
    pub cl_min_drag: Option<f64>,
    /// Induced-drag factor k of CD = CD0 + k·(CL − CL_minD)² [default: 1/(π·A·e) from AVL's e,
    /// else the template's].
    #[arg(long, value_name = "K")]
    pub induced_k: Option<f64>,
    /// Overwrite --out if it exists.
    #[arg(long)]
    pub force: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory as _;

    /// Every `PATH=VALUE` example in `soar run --help` applies to a scenario that leaves the wind
    /// at its default (`Still`): before, the help showed `wind.reference.speed_mps=9.1`, which only
    /// a logarithmic shear has.
    #[test]
    fn the_set_examples_of_the_help_apply_to_a_default_scenario() {
        let cli = Cli::command();
        let set = cli
            .find_subcommand("run")
            .expect("run is a command")
            .get_arguments()
            .find(|a| a.get_long() == Some("set"))
            .expect("run takes --set");
        let help = set
            .get_long_help()
            .or(set.get_help())
            .expect("--set has a help text")
            .to_string();
        let examples: Vec<&str> = help
            .split('`')
            .skip(1)
            .step_by(2)
            .filter(|s| s.contains('='))
            .collect();
        assert!(examples.len() >= 2, "{help}");
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let path = root.join("scenarios/help-example.ron");
        let text = "Scenario(name: \"help\", airframe: \"aircraft-data/albatross-uav.ron\", \
            model: SixDof(controller: DynamicSoaring()), \
            initial: (altitude_m: 20.0, airspeed_mps: 20.0), duration_s: 10.0)";
        for example in examples {
            let item: Override = example.parse().unwrap_or_else(|e| panic!("{example}: {e}"));
            if let Err(e) = soar_scenario::load_scenario_str(text, &path, &[item]) {
                panic!("`--set {example}` does not apply to a default scenario: {e}");
            }
        }
    }
}
