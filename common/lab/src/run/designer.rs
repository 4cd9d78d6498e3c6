//! The controller designer of a run: NEAT, HyperNEAT (the same NEAT over CPPN genomes, decoded
//! through a substrate) or the standard GA, behind one type the session drives, checkpoints and
//! turns into wire genomes.

use std::fmt;

use bha_eval::{substrate_id, ControllerSpec, EvalError, TaskGenome};
use bha_evo::ga::{GaConfig, StandardGa};
use bha_evo::hyperneat::{self, HyperNeatSettings};
use bha_evo::{
    Algorithm, ControllerSettings, Evaluation, EvoError, GenerationReport, Neat, NeatConfig,
};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

/// Which designer a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AlgorithmKind {
    /// NEAT: a CPPN maps each cell's (x, y, z, material) to its phase offset.
    #[serde(rename = "neat")]
    Neat,
    /// HyperNEAT: a CPPN paints the weights of the substrate network, which maps the cells.
    #[serde(rename = "hyperneat")]
    HyperNeat,
    /// The standard GA over the phase offsets themselves.
    #[serde(rename = "ga")]
    Ga,
}

impl fmt::Display for AlgorithmKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            AlgorithmKind::Neat => "neat",
            AlgorithmKind::HyperNeat => "hyperneat",
            AlgorithmKind::Ga => "ga",
        })
    }
}

/// The designer's settings, as written in `config.toml` (`[designer]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "algorithm")]
pub enum DesignerSettings {
    /// NEAT and the CPPN decoding of its genomes.
    #[serde(rename = "neat")]
    Neat {
        /// The NEAT configuration (neat-python's, paper preset).
        neat: Box<NeatConfig>,
        /// How a CPPN becomes phase offsets.
        controller: ControllerSettings,
    },
    /// HyperNEAT: NEAT over CPPNs that paint a substrate network.
    #[serde(rename = "hyperneat")]
    HyperNeat {
        /// The NEAT configuration of the CPPNs (paper preset: the same as NEAT's).
        neat: Box<NeatConfig>,
        /// The substrate, the weight mapping and the CPPN evaluation.
        hyperneat: Box<HyperNeatSettings>,
    },
    /// The standard GA.
    #[serde(rename = "ga")]
    Ga {
        /// GA settings.
        ga: GaConfig,
    },
}

impl DesignerSettings {
    /// The paper's settings of a designer.
    pub fn paper(kind: AlgorithmKind) -> Self {
        match kind {
            AlgorithmKind::Neat => DesignerSettings::Neat {
                neat: Box::new(NeatConfig::paper()),
                controller: ControllerSettings::paper(),
            },
            AlgorithmKind::HyperNeat => DesignerSettings::HyperNeat {
                neat: Box::new(hyperneat::paper_config()),
                hyperneat: Box::new(HyperNeatSettings::paper()),
            },
            AlgorithmKind::Ga => DesignerSettings::Ga {
                ga: GaConfig::paper(),
            },
        }
    }

    /// Which designer these settings are for.
    pub fn kind(&self) -> AlgorithmKind {
        match self {
            DesignerSettings::Neat { .. } => AlgorithmKind::Neat,
            DesignerSettings::HyperNeat { .. } => AlgorithmKind::HyperNeat,
            DesignerSettings::Ga { .. } => AlgorithmKind::Ga,
        }
    }

    /// Genomes per generation.
    pub fn population(&self) -> usize {
        match self {
            DesignerSettings::Neat { neat, .. } | DesignerSettings::HyperNeat { neat, .. } => {
                neat.pop_size
            }
            DesignerSettings::Ga { ga } => ga.population_size,
        }
    }

    /// Replaces the NEAT config of a NEAT or HyperNEAT designer (`--neat-config`).
    pub fn set_neat_config(&mut self, config: NeatConfig) -> Result<(), EvoError> {
        match self {
            DesignerSettings::Neat { neat, .. } | DesignerSettings::HyperNeat { neat, .. } => {
                **neat = config;
                Ok(())
            }
            DesignerSettings::Ga { .. } => Err(EvoError::Config {
                field: "--neat-config".into(),
                problem: "the GA has no NEAT config (use it with --algorithm neat or hyperneat)"
                    .into(),
            }),
        }
    }

    /// Sets the genomes per generation (`--population`).
    pub fn set_population(&mut self, n: usize) {
        match self {
            DesignerSettings::Neat { neat, .. } | DesignerSettings::HyperNeat { neat, .. } => {
                neat.pop_size = n
            }
            DesignerSettings::Ga { ga } => ga.population_size = n,
        }
    }

    /// Fits the settings to the morphologies (the GA's genome is one offset per lattice cell)
    /// and checks every value.
    pub fn validate(&mut self, morphologies: &[Morphology]) -> Result<(), EvoError> {
        match self {
            DesignerSettings::Neat { neat, controller } => {
                neat.validate()?;
                controller.validate(&neat.genome)
            }
            DesignerSettings::HyperNeat { neat, hyperneat } => {
                neat.validate()?;
                hyperneat.validate(&neat.genome)
            }
            DesignerSettings::Ga { ga } => {
                let cells = morphologies.first().map_or(0, Morphology::cell_count);
                if let Some(m) = morphologies.iter().find(|m| m.cell_count() != cells) {
                    return Err(EvoError::Config {
                        field: "--morphology".into(),
                        problem: format!(
                            "the GA evolves one offset per lattice cell, so every morphology \
                             needs the same lattice; {} has {} cells, the first has {cells}",
                            m.name,
                            m.cell_count()
                        ),
                    });
                }
                ga.genome_length = cells;
                ga.validate()
            }
        }
    }

    /// How workers decode this designer's genomes.
    pub fn controller_spec(&self) -> ControllerSpec {
        match self {
            DesignerSettings::Neat { controller, .. } => ControllerSpec::Neat(controller.clone()),
            DesignerSettings::HyperNeat { hyperneat, .. } => {
                ControllerSpec::HyperNeat(hyperneat.clone())
            }
            DesignerSettings::Ga { .. } => ControllerSpec::Ga,
        }
    }

    /// The phase offsets a genome of this designer gives on `morphology`: the workers' own
    /// decoding ([`bha_eval::decode::phase_offsets`]), for the best-controller files.
    pub fn phase_offsets(
        &self,
        genome: &TaskGenome,
        morphology: &Morphology,
    ) -> Result<Vec<f64>, EvalError> {
        bha_eval::decode::phase_offsets(&self.controller_spec(), genome, morphology)
    }
}

/// What telling a generation gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Told {
    /// The statistics of the evaluated generation.
    pub report: GenerationReport,
    /// The fitness threshold is met: the run ends with this generation.
    pub reached_threshold: bool,
}

/// The state of a run's designer: serialised whole into every checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Designer {
    /// NEAT.
    #[serde(rename = "neat")]
    Neat(Box<Neat>),
    /// HyperNEAT: the same NEAT, over CPPNs that paint the substrate.
    #[serde(rename = "hyperneat")]
    HyperNeat {
        /// NEAT over the CPPNs.
        neat: Box<Neat>,
        /// [`substrate_id`] of the substrate the CPPNs paint, named by every genome sent.
        substrate: String,
    },
    /// The standard GA.
    #[serde(rename = "ga")]
    Ga(Box<StandardGa>),
}

impl Designer {
    /// A new designer at generation 0.
    pub fn new(settings: &DesignerSettings, seed: u64) -> Result<Self, EvoError> {
        Ok(match settings {
            DesignerSettings::Neat { neat, .. } => {
                Designer::Neat(Box::new(Neat::new(NeatConfig::clone(neat), seed)?))
            }
            DesignerSettings::HyperNeat { neat, hyperneat } => Designer::HyperNeat {
                neat: Box::new(Neat::new(NeatConfig::clone(neat), seed)?),
                substrate: substrate_id(&hyperneat.substrate).map_err(|e| EvoError::Config {
                    field: "substrate".into(),
                    problem: e.to_string(),
                })?,
            },
            DesignerSettings::Ga { ga } => {
                Designer::Ga(Box::new(StandardGa::new(ga.clone(), seed)?))
            }
        })
    }

    /// Which designer this is.
    pub fn kind(&self) -> AlgorithmKind {
        match self {
            Designer::Neat(_) => AlgorithmKind::Neat,
            Designer::HyperNeat { .. } => AlgorithmKind::HyperNeat,
            Designer::Ga(_) => AlgorithmKind::Ga,
        }
    }

    /// Index of the generation to evaluate next.
    pub fn generation(&self) -> u32 {
        match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => a.generation(),
            Designer::Ga(a) => a.generation(),
        }
    }

    /// The current generation as wire genomes, in population order.
    pub fn genomes(&self) -> Vec<TaskGenome> {
        match self {
            Designer::Neat(a) => a
                .population()
                .iter()
                .cloned()
                .map(TaskGenome::Neat)
                .collect(),
            Designer::HyperNeat { neat, substrate } => neat
                .population()
                .iter()
                .map(|g| TaskGenome::HyperNeat {
                    cppn: g.clone(),
                    substrate: substrate.clone(),
                })
                .collect(),
            Designer::Ga(a) => a.population().iter().cloned().map(TaskGenome::Ga).collect(),
        }
    }

    /// Tells the evaluations of [`Designer::genomes`]. NEAT and HyperNEAT stop as neat-python
    /// does when the evaluations meet the config's `fitness_criterion`/`fitness_threshold`
    /// (unless `no_fitness_termination`): the generation is recorded, nothing is bred, and
    /// [`Told::reached_threshold`] is set. Otherwise the next generation is bred.
    pub fn tell(&mut self, evaluations: &[Evaluation]) -> Result<Told, EvoError> {
        match self {
            Designer::Neat(a) | Designer::HyperNeat { neat: a, .. } => {
                if a.reaches_threshold(evaluations) {
                    Ok(Told {
                        report: a.conclude(evaluations)?,
                        reached_threshold: true,
                    })
                } else {
                    Ok(Told {
                        report: a.tell(evaluations)?,
                        reached_threshold: false,
                    })
                }
            }
            Designer::Ga(a) => Ok(Told {
                report: a.tell(evaluations)?,
                reached_threshold: false,
            }),
        }
    }

    /// The best fitness seen so far, in voxel lengths.
    pub fn best_fitness(&self) -> Option<f64> {
        self.best().map(|(_, f)| f)
    }

    /// The best genome seen so far, as a wire genome, and its fitness.
    pub fn best(&self) -> Option<(TaskGenome, f64)> {
        match self {
            Designer::Neat(a) => a.best().map(|(g, f)| (TaskGenome::Neat(g.clone()), f)),
            Designer::HyperNeat { neat, substrate } => neat.best().map(|(g, f)| {
                (
                    TaskGenome::HyperNeat {
                        cppn: g.clone(),
                        substrate: substrate.clone(),
                    },
                    f,
                )
            }),
            Designer::Ga(a) => a.best().map(|(g, f)| (TaskGenome::Ga(g.clone()), f)),
        }
    }
}
