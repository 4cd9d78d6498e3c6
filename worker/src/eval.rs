//! The evaluation itself: pure, synchronous, no RNG. One code path for the embedded workers of
//! the server and for remote `bha-worker` processes, so a result never depends on where it was
//! computed.
//!
//! [`evaluate`] decodes a genome into phase offsets for each morphology of the context (on that
//! morphology's own lattice), simulates each, and returns the per-morphology tip displacements
//! and their mean as the fitness, in voxel lengths. A diverged simulation or a genome that does
//! not fit the context is a failed evaluation with its reason — never a made-up fitness.

use std::sync::OnceLock;
use std::time::Instant;

use bha_evo::hyperneat::{HyperNeatSettings, Substrate, SubstrateNetwork};
use bha_evo::{ControllerSettings, Evaluation, Genome, Lattice, NeatController};
use bha_sim::{Morphology, SimSettings, World};
use serde::{Deserialize, Serialize};

/// Everything a worker needs besides the genome. Sent once per worker and cached by its content
/// hash (see [`crate::wire::context_id`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EvalContext {
    /// Decode the genome, simulate every morphology, average the tip displacements.
    Simulation(Box<SimulationContext>),
    /// No simulation: the fitness is a cheap pure function of the genome ([`probe_fitness`]).
    /// Measures the dispatcher itself (`bench dispatch`, load tests).
    Probe,
}

impl EvalContext {
    /// A simulation context ([`SimulationContext::new`]).
    pub fn simulation(
        morphologies: Vec<Morphology>,
        settings: SimSettings,
        controller: ControllerSpec,
    ) -> Self {
        EvalContext::Simulation(Box::new(SimulationContext::new(
            morphologies,
            settings,
            controller,
        )))
    }
}

/// The context of a real evaluation.
#[derive(Debug, Serialize, Deserialize)]
pub struct SimulationContext {
    /// The fitness is the mean tip displacement over these (several: the paper's robustness
    /// setting). At least one.
    pub morphologies: Vec<Morphology>,
    /// Simulation settings (profile and every numeric setting).
    pub settings: SimSettings,
    /// How a genome becomes phase offsets.
    pub controller: ControllerSpec,
    /// The morphologies prepared for simulation under `settings`, built on first use and shared
    /// by every evaluation of this context (a generation simulates many controllers on the same
    /// morphologies: their topology is built once, not once per genome).
    #[serde(skip)]
    worlds: OnceLock<Vec<Result<World, String>>>,
    /// [`substrate_id`] of a HyperNEAT controller's substrate, computed on first use.
    #[serde(skip)]
    substrate: OnceLock<Option<String>>,
}

impl SimulationContext {
    /// A context; its worlds are prepared when the first genome is evaluated.
    pub fn new(
        morphologies: Vec<Morphology>,
        settings: SimSettings,
        controller: ControllerSpec,
    ) -> Self {
        SimulationContext {
            morphologies,
            settings,
            controller,
            worlds: OnceLock::new(),
            substrate: OnceLock::new(),
        }
    }

    /// The id of the substrate HyperNEAT genomes must name (`None` for other controllers).
    fn substrate_id(&self) -> Option<&str> {
        self.substrate
            .get_or_init(|| match &self.controller {
                ControllerSpec::HyperNeat(settings) => Some(substrate_id(&settings.substrate)),
                ControllerSpec::Ga | ControllerSpec::Neat(_) => None,
            })
            .as_deref()
    }

    /// The prepared world of morphology `index` (or why it cannot be simulated).
    fn world(&self, index: usize) -> Result<&World, &str> {
        let worlds = self.worlds.get_or_init(|| {
            self.morphologies
                .iter()
                .map(|m| World::new(m, &self.settings).map_err(|e| e.to_string()))
                .collect()
        });
        worlds[index].as_ref().map_err(String::as_str)
    }
}

impl Clone for SimulationContext {
    /// A copy of the content; the copy prepares its own worlds.
    fn clone(&self) -> Self {
        SimulationContext::new(
            self.morphologies.clone(),
            self.settings.clone(),
            self.controller.clone(),
        )
    }
}

impl PartialEq for SimulationContext {
    /// Equal content (the prepared worlds are derived from it).
    fn eq(&self, other: &Self) -> bool {
        self.morphologies == other.morphologies
            && self.settings == other.settings
            && self.controller == other.controller
    }
}

/// How genomes are decoded into phase offsets; must match the genome kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ControllerSpec {
    /// GA genomes are the offsets themselves, one per lattice cell.
    Ga,
    /// NEAT genomes are CPPNs queried once per cell with (x, y, z, material).
    Neat(ControllerSettings),
    /// HyperNEAT genomes are CPPNs that paint the weights of a substrate network, which is then
    /// queried once per cell.
    #[serde(rename = "hyperneat")]
    HyperNeat(Box<HyperNeatSettings>),
}

impl ControllerSpec {
    /// The genome kind this controller decodes, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerSpec::Ga => "ga",
            ControllerSpec::Neat(_) => "neat",
            ControllerSpec::HyperNeat(_) => "hyperneat",
        }
    }
}

/// A genome to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TaskGenome {
    /// NEAT: the CPPN genome that paints the offsets.
    Neat(Genome),
    /// HyperNEAT: the CPPN genome that paints the substrate's weights, and the id
    /// ([`substrate_id`]) of the substrate it was evolved for; a context with another substrate
    /// refuses it.
    HyperNeat {
        /// The CPPN genome.
        cppn: Genome,
        /// [`substrate_id`] of the substrate.
        substrate: String,
    },
    /// Standard GA: one phase offset per lattice cell, z, y, x order (x fastest).
    Ga(Vec<f64>),
}

impl TaskGenome {
    /// The kind, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            TaskGenome::Neat(_) => "neat",
            TaskGenome::HyperNeat { .. } => "hyperneat",
            TaskGenome::Ga(_) => "ga",
        }
    }
}

/// One morphology's simulation result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MorphologyOutcome {
    /// Tip displacement along z, in voxel lengths.
    pub tip_dz_voxels: f64,
    /// The simulation diverged (then `tip_dz_voxels` means nothing).
    pub diverged: bool,
    /// Simulation steps taken.
    pub steps: u64,
}

/// Where the time of one evaluation went (diagnostics only: not deterministic).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timings {
    /// Genome decoding, in µs.
    pub decode_us: u64,
    /// All simulations, in µs.
    pub simulate_us: u64,
}

/// The result of one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskOutcome {
    /// The fitness (mean tip displacement in voxel lengths), or why the evaluation failed.
    pub evaluation: Evaluation,
    /// One entry per morphology of the context, in context order (empty when the evaluation
    /// failed before simulating, and for probe contexts).
    pub morphologies: Vec<MorphologyOutcome>,
    /// Timings.
    pub timings: Timings,
}

impl TaskOutcome {
    /// A failed evaluation with nothing simulated.
    pub fn failed(reason: impl Into<String>) -> Self {
        TaskOutcome {
            evaluation: Evaluation::Failed {
                reason: reason.into(),
            },
            morphologies: Vec::new(),
            timings: Timings::default(),
        }
    }
}

/// Evaluates one genome in a context. Pure and deterministic: the same inputs give the same
/// outcome bit for bit (timings aside), on any worker.
pub fn evaluate(context: &EvalContext, genome: &TaskGenome) -> TaskOutcome {
    match context {
        EvalContext::Probe => TaskOutcome {
            evaluation: Evaluation::Fitness(probe_fitness(genome)),
            morphologies: Vec::new(),
            timings: Timings::default(),
        },
        EvalContext::Simulation(sim) => evaluate_simulation(sim, genome),
    }
}

/// The fitness of a genome in a [`EvalContext::Probe`] context: a cheap, finite, deterministic
/// function of the genome (the mean of the finite GA offsets, or of the CPPN's finite
/// connection weights).
pub fn probe_fitness(genome: &TaskGenome) -> f64 {
    match genome {
        TaskGenome::Neat(g) | TaskGenome::HyperNeat { cppn: g, .. } => {
            finite_mean(g.connections.iter().map(|c| c.weight))
        }
        TaskGenome::Ga(offsets) => finite_mean(offsets.iter().copied()),
    }
}

fn finite_mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .filter(|v| v.is_finite())
        .fold((0.0, 0u64), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// The id of a HyperNEAT substrate: the lower-case hex SHA-256 of its JSON form. A HyperNEAT
/// genome names the substrate it paints by this id.
pub fn substrate_id(substrate: &Substrate) -> String {
    // A substrate is plain data (numbers and lists): serialising it cannot fail.
    let json = serde_json::to_string(substrate).unwrap_or_default();
    crate::wire::sha256_hex(json.as_bytes())
}

/// The lattice a controller paints on: the morphology's size and materials.
pub fn lattice_of(morphology: &Morphology) -> Lattice {
    Lattice {
        dims: morphology.dims,
        materials: morphology.cells.clone(),
    }
}

/// A genome made ready to paint lattices (a CPPN is compiled once for all morphologies).
enum Decoder<'a> {
    Ga(&'a [f64]),
    Neat(NeatController),
    HyperNeat {
        network: SubstrateNetwork,
        offset_bound: f64,
    },
}

impl<'a> Decoder<'a> {
    fn new(sim: &SimulationContext, genome: &'a TaskGenome) -> Result<Self, String> {
        match (&sim.controller, genome) {
            (ControllerSpec::Ga, TaskGenome::Ga(offsets)) => {
                if let Some(i) = offsets.iter().position(|v| !v.is_finite()) {
                    return Err(format!("GA genome offset {i} is not finite"));
                }
                Ok(Decoder::Ga(offsets))
            }
            (ControllerSpec::Neat(settings), TaskGenome::Neat(g)) => {
                NeatController::compile(g, settings)
                    .map(Decoder::Neat)
                    .map_err(|e| format!("NEAT genome {}: {e}", g.key))
            }
            (ControllerSpec::HyperNeat(settings), TaskGenome::HyperNeat { cppn, substrate }) => {
                let expected = sim.substrate_id().unwrap_or_default();
                if substrate != expected {
                    return Err(format!(
                        "HyperNEAT genome {} was evolved for substrate {substrate}, the context's \
                         substrate is {expected}",
                        cppn.key
                    ));
                }
                settings
                    .decode(cppn)
                    .map(|network| Decoder::HyperNeat {
                        network,
                        offset_bound: settings.offset_bound,
                    })
                    .map_err(|e| format!("HyperNEAT genome {}: {e}", cppn.key))
            }
            (c, g) => Err(format!(
                "a {} genome cannot be decoded by a {} controller",
                g.kind(),
                c.kind()
            )),
        }
    }

    /// The phase offsets of one lattice.
    fn offsets(&mut self, lattice: &Lattice) -> Result<Vec<f64>, String> {
        match self {
            Decoder::Ga(offsets) => {
                let cells = lattice.materials.len();
                if offsets.len() != cells {
                    return Err(format!(
                        "GA genome has {} offsets, the lattice {:?} has {cells} cells",
                        offsets.len(),
                        lattice.dims
                    ));
                }
                Ok(offsets.to_vec())
            }
            Decoder::Neat(controller) => Ok(controller.phase_offsets(lattice)),
            Decoder::HyperNeat {
                network,
                offset_bound,
            } => Ok(network.phase_offsets(lattice, *offset_bound)),
        }
    }
}

fn evaluate_simulation(sim: &SimulationContext, genome: &TaskGenome) -> TaskOutcome {
    if sim.morphologies.is_empty() {
        return TaskOutcome::failed("the evaluation context has no morphology");
    }
    let mut timings = Timings::default();
    let mut morphologies = Vec::with_capacity(sim.morphologies.len());
    let mut failure: Option<String> = None;
    let t0 = Instant::now();
    let mut decoder = match Decoder::new(sim, genome) {
        Ok(d) => d,
        Err(why) => return TaskOutcome::failed(why),
    };
    timings.decode_us += micros(t0.elapsed());
    for (index, morphology) in sim.morphologies.iter().enumerate() {
        let t0 = Instant::now();
        let offsets = match decoder.offsets(&lattice_of(morphology)) {
            Ok(offsets) => offsets,
            Err(why) => {
                return TaskOutcome {
                    timings,
                    ..TaskOutcome::failed(format!("{}: {why}", morphology.name))
                }
            }
        };
        let t1 = Instant::now();
        timings.decode_us += micros(t1 - t0);
        let outcome = match sim.world(index) {
            Ok(world) => world.run(&offsets).map_err(|e| e.to_string()),
            Err(why) => Err(why.to_string()),
        };
        timings.simulate_us += micros(t1.elapsed());
        match outcome {
            Ok(out) => {
                let tip_dz_voxels = out.tip_dz_m / morphology.voxel_size_m;
                if out.diverged && failure.is_none() {
                    failure = Some(format!(
                        "{}: the simulation diverged after {} steps",
                        morphology.name, out.steps
                    ));
                } else if !tip_dz_voxels.is_finite() && failure.is_none() {
                    failure = Some(format!(
                        "{}: the tip displacement is not finite",
                        morphology.name
                    ));
                }
                morphologies.push(MorphologyOutcome {
                    tip_dz_voxels,
                    diverged: out.diverged,
                    steps: out.steps,
                });
            }
            Err(err) => {
                return TaskOutcome {
                    morphologies,
                    timings,
                    ..TaskOutcome::failed(format!("{}: {err}", morphology.name))
                }
            }
        }
    }
    let evaluation = match failure {
        Some(reason) => Evaluation::Failed { reason },
        None => Evaluation::Fitness(mean_fitness(&morphologies)),
    };
    TaskOutcome {
        evaluation,
        morphologies,
        timings,
    }
}

/// The aggregate fitness: the mean of the per-morphology tip displacements, summed in context
/// order (the server recomputes it the same way to check a remote worker's result).
pub fn mean_fitness(morphologies: &[MorphologyOutcome]) -> f64 {
    let sum: f64 = morphologies.iter().map(|m| m.tip_dz_voxels).sum();
    sum / morphologies.len() as f64
}

fn micros(d: std::time::Duration) -> u64 {
    u64::try_from(d.as_micros()).unwrap_or(u64::MAX)
}
