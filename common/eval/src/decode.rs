//! The one decoder from a genome to phase offsets. Workers use it to evaluate, and a run uses it
//! to write its best controller's offsets, so both always agree.

use bha_evo::hyperneat::SubstrateNetwork;
use bha_evo::{Lattice, NeatController, Offsets};
use bha_sim::Morphology;

use crate::{ControllerSpec, EvalError, TaskGenome};

/// The lattice a controller paints on: the morphology's size and materials.
pub fn lattice_of(morphology: &Morphology) -> Lattice {
    Lattice {
        dims: morphology.dims,
        materials: morphology.cells.clone(),
    }
}

/// A genome made ready to paint lattices (a CPPN is compiled once for all morphologies).
pub enum Decoder<'a> {
    /// GA offsets, checked for finiteness.
    Ga(&'a [f64]),
    /// A compiled NEAT CPPN.
    Neat(NeatController),
    /// The substrate network a HyperNEAT CPPN painted.
    HyperNeat {
        /// The network.
        network: SubstrateNetwork,
        /// Offsets are clamped to ±this.
        offset_bound: f64,
    },
}

/// The phase offsets of one lattice, with decoding diagnostics.
pub type Decoded = Offsets;

impl<'a> Decoder<'a> {
    /// Prepares `genome` for decoding by `controller`. `substrate` is the id HyperNEAT genomes
    /// must name (the controller's substrate id; see [`crate::substrate_id`]).
    pub fn new(
        controller: &ControllerSpec,
        substrate: Option<&str>,
        genome: &'a TaskGenome,
    ) -> Result<Self, EvalError> {
        match (controller, genome) {
            (ControllerSpec::Ga, TaskGenome::Ga(offsets)) => {
                if let Some(index) = offsets.iter().position(|v| !v.is_finite()) {
                    return Err(EvalError::NonFiniteOffset { index });
                }
                Ok(Decoder::Ga(offsets))
            }
            (ControllerSpec::Neat(settings), TaskGenome::Neat(g)) => {
                NeatController::compile(g, settings)
                    .map(Decoder::Neat)
                    .map_err(|e| EvalError::Genome {
                        kind: "NEAT",
                        key: g.key,
                        problem: e.to_string(),
                    })
            }
            (ControllerSpec::HyperNeat(settings), TaskGenome::HyperNeat { cppn, substrate: s }) => {
                let expected = substrate.unwrap_or_default();
                if s != expected {
                    return Err(EvalError::SubstrateMismatch {
                        key: cppn.key,
                        genome: s.clone(),
                        context: expected.to_string(),
                    });
                }
                settings
                    .decode(cppn)
                    .map(|network| Decoder::HyperNeat {
                        network,
                        offset_bound: settings.offset_bound,
                    })
                    .map_err(|e| EvalError::Genome {
                        kind: "HyperNEAT",
                        key: cppn.key,
                        problem: e.to_string(),
                    })
            }
            (c, g) => Err(EvalError::KindMismatch {
                genome: g.kind(),
                controller: c.kind(),
            }),
        }
    }

    /// The phase offsets of one lattice.
    pub fn offsets(&mut self, lattice: &Lattice) -> Result<Decoded, EvalError> {
        match self {
            Decoder::Ga(offsets) => {
                let cells = lattice.materials.len();
                if offsets.len() != cells {
                    return Err(EvalError::Length {
                        offsets: offsets.len(),
                        dims: lattice.dims,
                        cells,
                    });
                }
                Ok(Offsets {
                    values: offsets.to_vec(),
                    nan_outputs: 0,
                })
            }
            Decoder::Neat(controller) => Ok(controller.decode(lattice)),
            Decoder::HyperNeat {
                network,
                offset_bound,
            } => Ok(network.decode(lattice, *offset_bound)),
        }
    }
}

/// The phase offsets `genome` gives on `morphology` under `controller`: exactly what a worker
/// simulates.
pub fn phase_offsets(
    controller: &ControllerSpec,
    genome: &TaskGenome,
    morphology: &Morphology,
) -> Result<Vec<f64>, EvalError> {
    let substrate = match controller {
        ControllerSpec::HyperNeat(settings) => Some(crate::substrate_id(&settings.substrate)?),
        ControllerSpec::Ga | ControllerSpec::Neat(_) => None,
    };
    let mut decoder = Decoder::new(controller, substrate.as_deref(), genome)?;
    decoder
        .offsets(&lattice_of(morphology))
        .map(|d| d.values)
        .map_err(|e| e.on(&morphology.name))
}
