//! Argument parsing only: every subcommand and its flags. Validation and work live in
//! [`crate::commands`].

use std::path::PathBuf;

use bha_lab::run::designer::AlgorithmKind;
use bha_sim::{Environment, Profile, SimError};
use clap::{Args, Parser, Subcommand, ValueEnum};

/// Evolve controllers for biohybrid actuators, simulate them, and benchmark the pieces.
#[derive(Debug, Parser)]
#[command(name = "bha-server", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one morphology with one phase-offset field and print the tip displacement.
    Simulate(SimulateArgs),
    /// Draw an actuator (PNG or SVG): its voxels and phase field, at rest or deformed at a step
    /// of its simulation, or the whole simulation as an animated GIF.
    Render(RenderArgs),
    /// Evolve a controller (NEAT, HyperNEAT or GA), evaluating on local or remote workers.
    Evolve(EvolveArgs),
    /// Run a study from an experiment spec (algorithms × scenarios × trials), resumable, ending
    /// in the paper's tables, statistics and figures.
    Experiment(ExperimentArgs),
    /// Measure the speed of the simulator, NEAT, the CPPN decoders and the dispatcher.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Ask a running server whether it is ready (grpc.health.v1): exit 0 if serving, else 1.
    Health(HealthArgs),
    /// The paper's statistics (Shapiro-Wilk, Wilcoxon, Kruskal-Wallis, Dunn) on a CSV or JSON
    /// table of groups.
    Stats(StatsArgs),
    /// Design morphologies.
    #[command(subcommand)]
    Morphology(MorphologyCommand),
}

/// `stats`: the input file and how to read it.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    bha-server stats best.csv --paired            # one column per algorithm, row k = trial k\n  \
    bha-server stats groups.json --format json    # {\"groups\": {\"NAME\": [numbers], ...}}")]
pub struct StatsArgs {
    /// A `.csv` (a header of group names, one column per group; blank cells allowed unless
    /// --paired) or a `.json` file (`{"groups": {"NAME": [numbers], ...}}`).
    pub file: PathBuf,
    /// The groups are paired (row k of every column is trial k): adds the Wilcoxon
    /// signed-rank test of every pair; columns must have equal length.
    #[arg(long)]
    pub paired: bool,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Subcommand)]
pub enum MorphologyCommand {
    /// CPPN-NEAT search for BHA morphologies scored under a uniform-phase controller; keeps the
    /// best distinct designs as paper JSON and .vxa.
    Search(MorphologySearchArgs),
}

/// `morphology search`: the search-defining flags are `Option`s so that `--resume` can refuse
/// one that was given (a resumed search keeps its stored settings).
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    bha-server morphology search --generations 30 --population 40 --out runs/morph\n  \
    bha-server morphology search --distinct-from catheter_1.json --distinct-from catheter_2.json\n  \
    bha-server morphology search --resume runs/morph")]
pub struct MorphologySearchArgs {
    /// Seed of the search [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Generations [default: 30].
    #[arg(long)]
    pub generations: Option<u32>,
    /// CPPNs per generation, at least 2 [default: 40].
    #[arg(long)]
    pub population: Option<u32>,
    /// Simulation profile of the score [default: paper].
    #[arg(long, value_enum)]
    pub profile: Option<Profile>,
    /// The phase offset of every voxel while a design is scored, in the profile's unit
    /// [default: 0].
    #[arg(long, allow_hyphen_values = true)]
    pub phase: Option<f64>,
    /// Fewest voxels of a design [default: 800; the shell alone has 632].
    #[arg(long)]
    pub min_voxels: Option<usize>,
    /// Most voxels of a design [default: 1260; the lattice has 1280].
    #[arg(long)]
    pub max_voxels: Option<usize>,
    /// Designs to keep [default: 6].
    #[arg(long)]
    pub keep: Option<usize>,
    /// Smallest fraction of differing cells between kept designs, and between a kept design and
    /// each --distinct-from morphology [default: 0.1].
    #[arg(long)]
    pub min_difference: Option<f64>,
    /// Morphologies (paper JSON, .vxa or `builtin:NAME`) the designs must differ from; their
    /// scores are reported beside the designs'.
    #[arg(long)]
    pub distinct_from: Vec<String>,
    /// Kept designs are called PREFIX1, PREFIX2, … (see --first-index) [default: design_].
    #[arg(long)]
    pub name_prefix: Option<String>,
    /// Number of the first kept design [default: 1].
    #[arg(long)]
    pub first_index: Option<usize>,
    /// Search directory, new or empty [default: `runs/morphology-seed<S>`].
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Where evaluations run.
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// Continue the stopped search in this directory from its last checkpoint.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Report format: `json` prints one summary object on stdout at the end.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Output format of a command's report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Human-readable text.
    #[default]
    Text,
    /// One JSON object on stdout.
    Json,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Morphology: the paper's JSON, a .vxa file, or `builtin:NAME` (`builtin:bender`: passive
    /// shell, contractile lower core, bends up; `builtin:swell`: fully contractile core, swells
    /// without bending).
    #[arg(long)]
    pub morphology: String,
    /// Phase offsets: one number per lattice cell in z, y, x order (x fastest), separated by
    /// whitespace or commas, or a JSON array.
    #[arg(long, conflicts_with = "phase")]
    pub offsets: Option<PathBuf>,
    /// One phase offset for every voxel.
    #[arg(long, allow_hyphen_values = true)]
    pub phase: Option<f64>,
    /// Simulation profile.
    #[arg(long, value_enum, default_value_t = Profile::Paper)]
    pub profile: Profile,
    /// The world around the body, `physical` profile only: vacuum, blood_vessel or water_tank
    /// (docs/design/physics.md §13; a spec also takes a table) [default: vacuum].
    #[arg(long, value_parser = environment_preset)]
    pub environment: Option<Environment>,
    /// Write the tip trace as CSV.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write the simulated world (with its phase offsets) as a .vxa file for VoxCAD.
    #[arg(long)]
    pub export_vxa: Option<PathBuf>,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// `render`: the morphology, the phase field, the pose and the pictures to write.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    bha-server render --morphology builtin:bender --phase 0 --view side --step final --exaggerate 10 --out bent.png\n  \
    bha-server render --morphology catheter_2.json --offsets best_offsets.txt --cut 4 --out phases.svg\n  \
    bha-server render --run runs/neat-seed0 --view side --cut 4 --exaggerate 10 --animate run.gif")]
pub struct RenderArgs {
    /// Morphology: the paper's JSON, a .vxa file, or `builtin:NAME` [default with --run: the
    /// run's morphology, when it has one].
    #[arg(long, required_unless_present = "run")]
    pub morphology: Option<String>,
    /// Phase offsets: one number per lattice cell in z, y, x order (x fastest), as for
    /// `simulate --offsets`.
    #[arg(long, conflicts_with_all = ["phase", "run"])]
    pub offsets: Option<PathBuf>,
    /// One phase offset for every voxel.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "run")]
    pub phase: Option<f64>,
    /// Draw the best controller of this run directory (its best genome decoded on the
    /// morphology, simulated with the run's settings).
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// Simulation profile [default: paper, or the run's with --run].
    #[arg(long, value_enum)]
    pub profile: Option<Profile>,
    /// Camera: `iso` (front, above and free end), `side` (front: x right, z up) or `top`.
    #[arg(long, default_value = "iso")]
    pub view: String,
    /// Draw the shape after step N of the simulation (1-based), or `final` for the last step
    /// [default: the rest shape].
    #[arg(long, conflicts_with = "animate")]
    pub step: Option<String>,
    /// Write the whole simulation as an animated GIF (a frame per --every steps, the first at
    /// rest).
    #[arg(long, value_name = "FILE.gif")]
    pub animate: Option<PathBuf>,
    /// With --animate: a frame every this many steps.
    #[arg(long, default_value_t = 1)]
    pub every: u64,
    /// The picture: `.png` or `.svg` (required unless --animate).
    #[arg(long, value_name = "FILE.png|svg", required_unless_present = "animate")]
    pub out: Option<PathBuf>,
    /// Colour contractile voxels by their phase offset (cyclic map) or by material (red).
    #[arg(long, value_enum, default_value_t)]
    pub colour: ColourArg,
    /// Leave out the first N layers along y, to show the interior from the front.
    #[arg(long, default_value_t = 0)]
    pub cut: usize,
    /// Draw displacements from rest this many times larger (the subtitle says so when not 1).
    #[arg(long, default_value_t = 1.0)]
    pub exaggerate: f64,
    /// Width of the picture in pixels [default: 1600, 960 for --animate].
    #[arg(long)]
    pub width: Option<u32>,
    /// Height of the picture in pixels [default: 900, 540 for --animate].
    #[arg(long)]
    pub height: Option<u32>,
}

/// How `render` colours contractile voxels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum ColourArg {
    /// By phase offset, on a cyclic colour map with a legend.
    #[default]
    Phase,
    /// By material: passive blue, contractile red.
    Material,
}

/// `evolve`: the run-defining flags are `Option`s so that `--resume` can tell a flag that was
/// given (and must match the stored run) from one that was left out.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    bha-server evolve --generations 20 --population 20\n  \
    bha-server evolve --algorithm hyperneat --morphology catheter_1.json --morphology catheter_2.json\n  \
    bha-server evolve --listen 0.0.0.0:50051 --token SECRET --local-workers 0   # remote workers\n  \
    bha-server evolve --resume runs/neat-seed0")]
pub struct EvolveArgs {
    /// Controller designer [default: neat].
    #[arg(long, value_enum)]
    pub algorithm: Option<AlgorithmKind>,
    /// Morphologies (paper JSON, .vxa or `builtin:NAME`); several make the fitness their mean
    /// [default: the built-in morphology].
    #[arg(long, num_args = 1..)]
    pub morphology: Vec<String>,
    /// Simulation profile [default: paper].
    #[arg(long, value_enum)]
    pub profile: Option<Profile>,
    /// The world around the body, `physical` profile only: vacuum, blood_vessel or water_tank
    /// (docs/design/physics.md §13; a spec also takes a table) [default: vacuum].
    #[arg(long, value_parser = environment_preset, conflicts_with = "resume")]
    pub environment: Option<Environment>,
    /// Number of generations [default: the paper's 200].
    #[arg(long)]
    pub generations: Option<u32>,
    /// NEAT config of `--algorithm neat` or `hyperneat`: a neat-python INI file (e.g. the paper's
    /// `paper_controller_NEAT.cfg`) or a TOML file [default: the paper's settings]. Its
    /// `fitness_threshold` ends the run early when met, as in neat-python.
    #[arg(long, conflicts_with = "resume")]
    pub neat_config: Option<PathBuf>,
    /// Population size, at least 2 [default: the paper's 50, or the NEAT config's pop_size].
    /// Every designer gets `generations × population` evaluations; CMA-ES's own generations
    /// are smaller (Hansen's λ) and more.
    #[arg(long)]
    pub population: Option<u32>,
    /// NEAT's share of the evaluation budget with `--algorithm neat-cmaes`, strictly between
    /// 0 and 1 [default: 0.1].
    #[arg(long, conflicts_with = "resume")]
    pub neat_share: Option<f64>,
    /// CMA-ES's initial step size σ₀, in periods of the actuation, above 0, with `--algorithm
    /// cmaes` or `neat-cmaes` [default: 0.25 for cmaes, 0.01 for neat-cmaes].
    #[arg(long, conflicts_with = "resume")]
    pub sigma0: Option<f64>,
    /// How `--algorithm ga` breeds: `standard` (the project's GA) or `authors` (the paper's
    /// authors' script: overlapping crossover pairs, one pair of points per child, an elite
    /// only above a fitness of 0) [default: standard].
    #[arg(long, conflicts_with = "resume")]
    pub ga_variant: Option<bha_evo::ga::GaVariant>,
    /// Seed of the run's random number generator [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory, new or empty [default: `runs/<algorithm>-seed<S>`].
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Where evaluations run.
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// The live dashboard.
    #[command(flatten)]
    pub dashboard: DashboardArgs,
    /// Continue the stopped run in this directory from its last checkpoint. Flags that define
    /// the run (algorithm, morphology, profile, sizes, seed) may be left out; given, they must
    /// match the stored run, except `--generations` above the stored number: that extends the
    /// run (finished or not) to that many, bit-identical to a run started with them (NEAT,
    /// HyperNEAT, GA; CMA-ES and NEAT → CMA-ES refuse: their budget sets their schedule).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// With --resume: continue a run that another simulation engine version started (refused
    /// otherwise: its results could differ in their bits from a run on one engine).
    #[arg(long, requires = "resume")]
    pub allow_engine_change: bool,
    /// Report format: `json` prints one summary object on stdout at the end.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// `experiment`: the spec defines the study; the flags say where it runs and which part.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    bha-server experiment experiments/quick.toml\n  \
    bha-server experiment experiments/paper.toml --out runs/paper          # stop and re-run at will\n  \
    bha-server experiment experiments/paper.toml --only '*/bha2' --out runs/paper\n  \
    bha-server experiment experiments/paper.toml --listen 0.0.0.0:50051 --token SECRET --local-workers 0")]
pub struct ExperimentArgs {
    /// The experiment spec (TOML); relative paths in it are relative to its directory.
    pub spec: PathBuf,
    /// Experiment directory: new, empty, or holding this experiment (which is continued)
    /// [default: `runs/<name>`, `runs/<name>-quick` with --quick].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Shrink the spec to 2 trials × 3 generations × 6 genomes (at most): the whole pipeline
    /// in a few minutes.
    #[arg(long)]
    pub quick: bool,
    /// Continue the experiment in --out; refused if there is none (re-running into the same
    /// directory continues it too).
    #[arg(long)]
    pub resume: bool,
    /// Continue trials that another simulation engine version started (refused otherwise:
    /// their results could differ in their bits from trials on one engine).
    #[arg(long)]
    pub allow_engine_change: bool,
    /// Run only the trials of ALGORITHM/SCENARIO (either may be `*`; repeatable). The report
    /// covers every complete cell.
    #[arg(long, value_name = "ALGORITHM/SCENARIO")]
    pub only: Vec<String>,
    /// At most this many trials at once [default: enough to give every worker two genomes,
    /// at least 2].
    #[arg(long)]
    pub trials_in_flight: Option<usize>,
    /// Where evaluations run.
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// The live dashboard.
    #[command(flatten)]
    pub dashboard: DashboardArgs,
    /// Report format: `json` prints one summary object on stdout at the end.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// The live dashboard of a run: a web page, its JSON API and `/metrics` (off by default).
#[derive(Debug, Args)]
pub struct DashboardArgs {
    /// Serve the dashboard on ADDR while the run goes on: `HOST:PORT`, or a bare port for
    /// `127.0.0.1:PORT` (port 0 picks a free one; the address is printed). Read-only.
    #[arg(long, value_name = "ADDR")]
    pub dashboard: Option<String>,
    /// The token every dashboard request must carry (`Authorization: Bearer T` or `?token=T`);
    /// required when ADDR is not a loopback address.
    #[arg(long, env = "BHA_DASHBOARD_TOKEN", hide_env_values = true)]
    pub dashboard_token: Option<String>,
}

impl DashboardArgs {
    /// The validated settings, if a dashboard is asked for.
    pub fn settings(&self) -> anyhow::Result<Option<bha_server::dashboard::DashboardSettings>> {
        self.dashboard
            .as_deref()
            .map(|addr| {
                bha_server::dashboard::DashboardSettings::parse(addr, self.dashboard_token.clone())
            })
            .transpose()
    }
}

/// Where evaluations run: embedded workers and, with `--listen`, remote `bha-worker`s.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("token_source").args(["token", "token_file"])))]
pub struct WorkerArgs {
    /// Embedded local worker threads (default: one per core; 0 = remote workers only).
    #[arg(long)]
    pub local_workers: Option<usize>,
    /// Tasks each embedded worker simulates at once, one per SIMD lane of the batch engine
    /// [default: 4 where the CPU has AVX2, else 2; 1 = one at a time]. Results are the same bits whatever the value.
    #[arg(long)]
    pub batch: Option<usize>,
    /// Accept remote workers on this address (e.g. 0.0.0.0:50051; port 0 picks a free port).
    /// The bound address is printed as `listening on ADDR` on stderr.
    #[arg(long, requires = "token_source")]
    pub listen: Option<String>,
    /// Shared token remote workers must present (with --listen, this or --token-file is
    /// required).
    #[arg(long, env = "BHA_TOKEN", hide_env_values = true)]
    pub token: Option<String>,
    /// File holding the shared token on one line, instead of --token: keeps it off command
    /// lines and out of the environment (a batch job's way; chmod 600 it).
    #[arg(
        long,
        env = "BHA_TOKEN_FILE",
        value_name = "FILE",
        conflicts_with = "token"
    )]
    pub token_file: Option<PathBuf>,
    /// PEM certificate chain to serve TLS with (with --tls-key; workers then use https:// and
    /// --tls-ca).
    #[arg(long, requires_all = ["tls_key", "listen"])]
    pub tls_cert: Option<PathBuf>,
    /// PEM private key of --tls-cert.
    #[arg(long, requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// How long a remote worker may hold a task without a heartbeat before it is given to
    /// another worker, in ms [default: 10000]; heartbeats come every quarter of it.
    #[arg(long)]
    pub lease_timeout_ms: Option<u64>,
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Simulations per second of the paper profile, one thread.
    Sim(BenchSimArgs),
    /// NEAT on XOR: generations to solve and NEAT machinery time per generation.
    NeatXor(BenchNeatXorArgs),
    /// CPPN queries per second and controller decoding time.
    Cppn(BenchCppnArgs),
    /// Coordinator throughput with bha-worker processes over loopback gRPC.
    Dispatch(BenchDispatchArgs),
    /// The whole `evolve` pipeline's CPU per simulation against the batch engine's on the very
    /// fields that run evaluated (its genomes replayed), per designer.
    Replay(BenchReplayArgs),
    /// What dashboard clients cost a run: evals/s with and without them, memory with a client
    /// that never reads.
    Dashboard(BenchDashboardArgs),
}

#[derive(Debug, Args)]
pub struct BenchDashboardArgs {
    /// Dashboard clients attached in the with-clients rounds (each reads the event stream and
    /// fetches the state, the metrics and the pictures every second), plus one that never reads.
    #[arg(long, default_value_t = 10)]
    pub clients: usize,
    /// Rounds of each kind, alternating without and with clients.
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// Generations of the timed NEAT run.
    #[arg(long, default_value_t = 40)]
    pub generations: u32,
    /// Genomes per generation.
    #[arg(long, default_value_t = 50)]
    pub population: usize,
    /// The morphology.
    #[arg(long, default_value = "builtin:bender")]
    pub morphology: String,
    /// The run's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchSimArgs {
    /// Morphologies to time (default: `builtin:bender`, plus the paper's catheter_1..3.json when
    /// the paper's data is found: BHA_PAPER_DATA, else ../shared from the current directory or
    /// beside the checkout of the executable).
    #[arg(long)]
    pub morphology: Vec<String>,
    /// Simulations per morphology.
    #[arg(long, default_value_t = 50)]
    pub repeat: usize,
    /// Also time the batch engine: `--repeat` simulations as batches of L phase fields run in
    /// lock step on the prepared world (one per SIMD lane), reported per simulation (batch time
    /// / L), on the instruction set whose lanes L fills where this CPU has it (8: AVX-512F, 4:
    /// AVX2, 2: SSE2), else on this CPU's default (AVX2 where it has it, else SSE2).
    #[arg(long, value_name = "L")]
    pub batch: Option<usize>,
    /// Simulation profiles to time, each morphology in each (repeat the flag or separate by
    /// commas: `--profile paper,physical` gives both side by side, with the cost per step).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "paper")]
    pub profile: Vec<Profile>,
    /// The world around the body in the `physical` profile's rows: vacuum, blood_vessel or
    /// water_tank (docs/design/physics.md §13) [default: vacuum]; the paper's rows have none.
    #[arg(long, value_parser = environment_preset)]
    pub environment: Option<Environment>,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchReplayArgs {
    /// Designers to time, each in its own run (repeat the flag or separate by commas).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "ga,neat,hyperneat"
    )]
    pub algorithm: Vec<AlgorithmKind>,
    /// Morphologies of every run (paper JSON, .vxa or `builtin:NAME`); several make the fitness
    /// their mean [default: the paper's catheter_2.json when the paper's data is found, else
    /// `builtin:bender`].
    #[arg(long, num_args = 1..)]
    pub morphology: Vec<String>,
    /// Generations of each run.
    #[arg(long, default_value_t = 100)]
    pub generations: u32,
    /// Genomes per generation, at least 2.
    #[arg(long, default_value_t = 50)]
    pub population: u32,
    /// Simulation profile.
    #[arg(long, value_enum, default_value_t = Profile::Paper)]
    pub profile: Profile,
    /// The world around the body, `physical` profile only: vacuum, blood_vessel or water_tank
    /// [default: vacuum].
    #[arg(long, value_parser = environment_preset)]
    pub environment: Option<Environment>,
    /// Seed of every run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rounds of the three measurements per designer; each figure is the least of its rounds
    /// (load on the machine only ever adds time).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchNeatXorArgs {
    /// neat-python INI config (default: neat-python's standard XOR settings, built in).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Runs with seeds 0..N-1.
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchCppnArgs {
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchDispatchArgs {
    /// `bha-worker` processes to start (one evaluation thread each).
    #[arg(long, default_value_t = 4)]
    pub workers: usize,
    /// The `bha-worker` executable (default: the one beside this `bha-server`).
    #[arg(long)]
    pub worker_bin: Option<std::path::PathBuf>,
    /// Tasks to dispatch [default: 20000, or 400 per worker with --eval-ms].
    #[arg(long)]
    pub tasks: Option<usize>,
    /// Each evaluation waits this long instead of computing, in ms (0: answers at once). The
    /// report then gives the throughput as a fraction of the ideal workers / eval-ms.
    #[arg(long, default_value_t = 0.0)]
    pub eval_ms: f64,
    /// Report format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// `health`: a readiness probe for containers (compose healthcheck, Kubernetes probes).
#[derive(Debug, Args)]
pub struct HealthArgs {
    /// The server: HOST:PORT (plaintext) or a URL (http://HOST:PORT, https://HOST:PORT with
    /// --tls-ca).
    #[arg(long, default_value = "127.0.0.1:50051")]
    pub addr: String,
    /// The gRPC service whose status is asked.
    #[arg(long, default_value = "bha.v1.Coordinator")]
    pub service: String,
    /// Give up after this long (connect and answer), in ms.
    #[arg(long, default_value_t = 3_000)]
    pub timeout_ms: u64,
    /// PEM file of the certificate authority that signed the server's certificate (TLS).
    #[arg(long)]
    pub tls_ca: Option<PathBuf>,
    /// Name the server's certificate must carry (default: the host of --addr).
    #[arg(long)]
    pub tls_domain: Option<String>,
    /// The shared token, if the server has one: with it the probe also prints the server's
    /// build (commit, engine, machine). Readiness needs no token.
    #[arg(long, env = "BHA_TOKEN", hide_env_values = true)]
    pub token: Option<String>,
}

/// An environment preset by name (`--environment`).
fn environment_preset(name: &str) -> Result<Environment, String> {
    name.parse().map_err(|e: SimError| e.to_string())
}
