//! The NEAT controller: a CPPN queried once per lattice cell with the paper's raw inputs
//! `(x, y, z, material)`, its output clamped to a phase offset in `[−2π, 2π]`.
//!
//! By default the CPPN is a correct feed-forward network (docs/design/evolution.md §14); a recurrent
//! network with a fixed number of ticks per query and the paper's dead-output feed-forward
//! evaluation are options.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::config::GenomeConfig;
use crate::error::EvoError;
use crate::genome::Genome;
use crate::lattice::Lattice;
use crate::network::{BatchBuffer, FeedForwardMode, FeedForwardNetwork, RecurrentNetwork};

/// Inputs of a controller CPPN: x, y, z, material.
pub const CPPN_INPUTS: usize = 4;
/// Outputs of a controller CPPN: the phase offset.
pub const CPPN_OUTPUTS: usize = 1;

/// How a controller CPPN is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum NetworkKind {
    /// Layered feed-forward evaluation; genomes must be acyclic (`feed_forward = true`).
    FeedForward,
    /// Recurrent evaluation: for each cell the network is reset and ticked `ticks` times with
    /// the cell's inputs, so every cell is independent of the visiting order.
    Recurrent {
        /// Synchronous ticks per query (≥ 1); a signal crosses one link per tick.
        ticks: u32,
    },
    /// neat-python 0.93's `FeedForwardNetwork` on possibly cyclic genomes, as the paper ran it:
    /// a blocked output is a constant 0 (docs/design/evolution.md §9.1). For measuring the paper's
    /// defect only.
    PaperFeedForward,
}

/// How a NEAT genome becomes phase offsets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerSettings {
    /// Network evaluation.
    pub network: NetworkKind,
    /// Offsets are clamped to `[−max_abs_offset, max_abs_offset]`, in radians (paper: 2π).
    pub max_abs_offset: f64,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        ControllerSettings::paper()
    }
}

impl ControllerSettings {
    /// The paper's decoding (offsets clamped to ±2π) with a correct feed-forward CPPN.
    pub fn paper() -> ControllerSettings {
        ControllerSettings {
            network: NetworkKind::FeedForward,
            max_abs_offset: TAU,
        }
    }

    /// Checks the values, and that the genomes `genome` describes can be decoded this way
    /// (a feed-forward network needs `feed_forward = true` genomes with 4 inputs and 1 output).
    pub fn validate(&self, genome: &GenomeConfig) -> Result<(), EvoError> {
        let bad = |field: &str, problem: String| EvoError::Config {
            field: format!("controller {field}"),
            problem,
        };
        if !(self.max_abs_offset.is_finite() && self.max_abs_offset > 0.0) {
            return Err(bad(
                "max_abs_offset",
                format!("{} must be finite and > 0", self.max_abs_offset),
            ));
        }
        if let NetworkKind::Recurrent { ticks: 0 } = self.network {
            return Err(bad("network.ticks", "must be at least 1".into()));
        }
        if self.network == NetworkKind::FeedForward && !genome.feed_forward {
            return Err(bad(
                "network",
                "feed_forward CPPNs need [DefaultGenome] feed_forward = True (or choose \
                 network = recurrent, or paper_feed_forward to reproduce the paper's dead outputs)"
                    .into(),
            ));
        }
        if genome.num_inputs != CPPN_INPUTS || genome.num_outputs != CPPN_OUTPUTS {
            return Err(bad(
                "genome",
                format!(
                    "a controller CPPN has {CPPN_INPUTS} inputs (x, y, z, material) and \
                     {CPPN_OUTPUTS} output, the config has {} and {}",
                    genome.num_inputs, genome.num_outputs
                ),
            ));
        }
        Ok(())
    }
}

/// A compiled controller CPPN.
#[derive(Clone, Debug)]
enum Cppn {
    FeedForward(FeedForwardNetwork),
    Recurrent { net: RecurrentNetwork, ticks: u32 },
}

/// A genome compiled into a controller, ready to paint lattices.
#[derive(Clone, Debug)]
pub struct NeatController {
    cppn: Cppn,
    max_abs_offset: f64,
    /// Reused by every lattice this controller paints.
    batch: BatchBuffer,
}

impl NeatController {
    /// Compiles `genome` (4 inputs, 1 output). Errors on a malformed genome, or a cycle with
    /// [`NetworkKind::FeedForward`].
    pub fn compile(genome: &Genome, settings: &ControllerSettings) -> Result<Self, EvoError> {
        let cppn = match settings.network {
            NetworkKind::FeedForward => Cppn::FeedForward(FeedForwardNetwork::compile(
                genome,
                CPPN_INPUTS,
                CPPN_OUTPUTS,
                FeedForwardMode::Correct,
            )?),
            NetworkKind::PaperFeedForward => Cppn::FeedForward(FeedForwardNetwork::compile(
                genome,
                CPPN_INPUTS,
                CPPN_OUTPUTS,
                FeedForwardMode::PaperCompat,
            )?),
            NetworkKind::Recurrent { ticks } => Cppn::Recurrent {
                net: RecurrentNetwork::compile(genome, CPPN_INPUTS, CPPN_OUTPUTS)?,
                ticks: ticks.max(1),
            },
        };
        Ok(NeatController {
            cppn,
            max_abs_offset: settings.max_abs_offset,
            batch: BatchBuffer::new(),
        })
    }

    /// The raw CPPN output for one cell's inputs.
    #[inline]
    pub fn query_raw(&mut self, inputs: [f64; CPPN_INPUTS]) -> f64 {
        match &mut self.cppn {
            Cppn::FeedForward(net) => net.activate(&inputs)[0],
            Cppn::Recurrent { net, ticks } => {
                net.reset();
                for _ in 1..*ticks {
                    net.activate(&inputs);
                }
                net.activate(&inputs)[0]
            }
        }
    }

    /// The phase offset of one cell: the output clamped to ±max, NaN mapped to 0 and ±∞ to ±max.
    #[inline]
    pub fn query(&mut self, inputs: [f64; CPPN_INPUTS]) -> f64 {
        clamp_offset(self.query_raw(inputs), self.max_abs_offset)
    }

    /// The phase offset of every cell of `lattice`, in lattice order (x fastest), empty cells
    /// included (the paper queries all of them). A feed-forward CPPN evaluates all cells as one
    /// batch, with the same values as [`NeatController::query`] cell by cell.
    pub fn phase_offsets(&mut self, lattice: &Lattice) -> Vec<f64> {
        self.decode(lattice).values
    }

    /// [`NeatController::phase_offsets`] with the count of NaN outputs mapped to 0.
    pub fn decode(&mut self, lattice: &Lattice) -> Offsets {
        let max = self.max_abs_offset;
        match &mut self.cppn {
            Cppn::FeedForward(net) => {
                net.activate_batch(lattice.inputs(), &mut self.batch);
                Offsets::clamped(net.batch_output(&self.batch, 0).iter().copied(), max)
            }
            Cppn::Recurrent { .. } => {
                let raw: Vec<f64> = lattice.inputs().map(|i| self.query_raw(i)).collect();
                Offsets::clamped(raw.into_iter(), max)
            }
        }
    }
}

/// A controller's phase offsets, with how many raw outputs were NaN (and became 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Offsets {
    /// One offset per lattice cell, finite and within the controller's bound.
    pub values: Vec<f64>,
    /// Cells whose raw output was NaN.
    pub nan_outputs: u64,
}

impl Offsets {
    /// Clamps raw outputs with [`clamp_offset`], counting the NaNs.
    pub fn clamped(raw: impl Iterator<Item = f64>, max: f64) -> Offsets {
        let mut nan_outputs = 0;
        let values = raw
            .map(|v| {
                nan_outputs += u64::from(v.is_nan());
                clamp_offset(v, max)
            })
            .collect();
        Offsets {
            values,
            nan_outputs,
        }
    }
}

/// Clamps a raw output to a finite offset in `[−max, max]` (NaN → 0).
#[inline]
pub fn clamp_offset(v: f64, max: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(-max, max)
    }
}

/// Decodes `genome` into the phase offsets of `lattice` (compile, then query every cell).
pub fn phase_offsets(
    genome: &Genome,
    settings: &ControllerSettings,
    lattice: &Lattice,
) -> Result<Vec<f64>, EvoError> {
    Ok(NeatController::compile(genome, settings)?.phase_offsets(lattice))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::Activation;
    use crate::genome::ConnectionGene;

    fn genome(activation: Activation, weights: [f64; 4], self_loop: bool) -> Genome {
        let mut g = Genome::one_node(1, activation, 0.0, 1.0, weights);
        if self_loop {
            g.connections.insert(ConnectionGene {
                key: (0, 0),
                weight: 1.0,
                enabled: true,
            });
        }
        g
    }

    fn lattice() -> Lattice {
        Lattice {
            dims: [2, 2, 1],
            materials: vec![0, 1, 3, 1],
        }
    }

    #[test]
    fn raw_inputs_and_clamping() {
        // offset = x + 10·y + material, clamped to ±2π.
        let g = genome(Activation::Identity, [1.0, 10.0, 0.0, 1.0], false);
        let out = phase_offsets(&g, &ControllerSettings::paper(), &lattice()).unwrap();
        assert_eq!(out, vec![0.0, 2.0, TAU, TAU]);
    }

    #[test]
    fn non_finite_outputs_become_finite_offsets() {
        assert_eq!(clamp_offset(f64::NAN, TAU), 0.0);
        assert_eq!(clamp_offset(f64::INFINITY, TAU), TAU);
        assert_eq!(clamp_offset(f64::NEG_INFINITY, TAU), -TAU);
        let g = genome(Activation::Square, [1e200, 0.0, 0.0, 0.0], false);
        let out = phase_offsets(&g, &ControllerSettings::paper(), &lattice()).unwrap();
        assert_eq!(out, vec![0.0, TAU, 0.0, TAU]);
    }

    #[test]
    fn paper_mode_reproduces_the_dead_output() {
        let g = genome(Activation::Identity, [1.0, 1.0, 1.0, 1.0], true);
        let paper = ControllerSettings {
            network: NetworkKind::PaperFeedForward,
            ..ControllerSettings::paper()
        };
        assert_eq!(phase_offsets(&g, &paper, &lattice()).unwrap(), vec![0.0; 4]);
        assert!(phase_offsets(&g, &ControllerSettings::paper(), &lattice()).is_err());
        let recurrent = ControllerSettings {
            network: NetworkKind::Recurrent { ticks: 2 },
            ..ControllerSettings::paper()
        };
        // Tick 1: out = 0 + Σinputs·1 from zeros = 0 ... tick 2: Σinputs + out(tick 1).
        let out = phase_offsets(&g, &recurrent, &lattice()).unwrap();
        // cell 1: inputs (1, 0, 0, 1): tick 1 → 2, tick 2 → 2 + 2 = 4.
        assert_eq!(out[1], 4.0);
    }

    #[test]
    fn settings_validation_names_the_problem() {
        let mut g = crate::config::NeatConfig::paper().genome;
        ControllerSettings::paper().validate(&g).unwrap();
        g.feed_forward = false;
        let e = ControllerSettings::paper()
            .validate(&g)
            .unwrap_err()
            .to_string();
        assert!(e.contains("feed_forward"), "{e}");
        let s = ControllerSettings {
            network: NetworkKind::Recurrent { ticks: 0 },
            ..ControllerSettings::paper()
        };
        assert!(s.validate(&g).unwrap_err().to_string().contains("ticks"));
    }
}
