//! The genome of the search: a NEAT CPPN queried once per interior cell with
//! `(x, y, z, d)` — the cell's coordinates scaled to [−1, 1] and its distance from the beam's
//! long axis — whose two outputs decide the cell: output 0 above `presence_threshold` puts a
//! voxel there, output 1 above `contractile_threshold` makes it contractile (else passive).
//! The shell is always passive ([`super::constraints`]); voxels cut off from the fixed end are
//! dropped; a design outside the voxel bounds is rejected.

use bha_evo::network::{BatchBuffer, FeedForwardMode, FeedForwardNetwork};
use bha_evo::Genome;
use bha_sim::builtin::{ACTIVE_ID, PASSIVE_ID};
use bha_sim::formats::paper_json::PAPER_DIMS;
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::constraints::{drop_floating, on_shell, paper_morphology, ConstraintError, Constraints};

/// CPPN inputs: x, y, z, distance from the axis.
pub const INPUTS: usize = 4;
/// CPPN outputs: presence, material.
pub const OUTPUTS: usize = 2;

/// How CPPN outputs become cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decoding {
    /// A cell holds a voxel when output 0 is above this (NaN: empty).
    pub presence_threshold: f64,
    /// A voxel is contractile when output 1 is above this, else passive (NaN: passive).
    pub contractile_threshold: f64,
}

impl Default for Decoding {
    /// 0.5 for both: the middle of the (0, 1) range of the sigmoid and gauss activations, and
    /// inside the (−1, 1) range of tanh and sin, so most activation functions can answer either
    /// way.
    fn default() -> Self {
        Decoding {
            presence_threshold: 0.5,
            contractile_threshold: 0.5,
        }
    }
}

/// Why a genome gives no design.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// The CPPN does not compile (malformed, or a cycle).
    #[error("genome {key}: {problem}")]
    Compile {
        /// The genome key.
        key: u64,
        /// What the compiler said.
        problem: String,
    },
    /// The design breaks a constraint (its voxel count, after floating voxels are dropped).
    #[error("genome {key}: {source}")]
    Constraint {
        /// The genome key.
        key: u64,
        /// The broken constraint.
        source: ConstraintError,
    },
}

/// The CPPN inputs of cell (x, y, z) of the paper lattice.
pub fn cell_inputs([x, y, z]: [usize; 3]) -> [f64; INPUTS] {
    let scale = |v: usize, n: usize| 2.0 * v as f64 / (n - 1) as f64 - 1.0;
    let [nx, ny, nz] = PAPER_DIMS;
    let (xs, ys, zs) = (scale(x, nx), scale(y, ny), scale(z, nz));
    [xs, ys, zs, (ys * ys + zs * zs).sqrt()]
}

/// Decodes `genome` into a design called `name` that satisfies `constraints`, or says why not.
pub fn decode(
    genome: &Genome,
    decoding: &Decoding,
    constraints: &Constraints,
    name: &str,
) -> Result<Morphology, DecodeError> {
    let mut network =
        FeedForwardNetwork::compile(genome, INPUTS, OUTPUTS, FeedForwardMode::Correct).map_err(
            |e| DecodeError::Compile {
                key: genome.key,
                problem: e.to_string(),
            },
        )?;
    let [nx, ny, nz] = PAPER_DIMS;
    let coords: Vec<[usize; 3]> = (0..nz)
        .flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| [x, y, z])))
        .collect();
    let interior: Vec<usize> = (0..coords.len())
        .filter(|&i| !on_shell(coords[i]))
        .collect();
    let mut batch = BatchBuffer::new();
    network.activate_batch(interior.iter().map(|&i| cell_inputs(coords[i])), &mut batch);
    let presence = network.batch_output(&batch, 0);
    let material = network.batch_output(&batch, 1);
    let mut cells: Vec<u8> = coords
        .iter()
        .map(|&c| if on_shell(c) { PASSIVE_ID } else { 0 })
        .collect();
    for (k, &i) in interior.iter().enumerate() {
        if presence[k] > decoding.presence_threshold {
            cells[i] = if material[k] > decoding.contractile_threshold {
                ACTIVE_ID
            } else {
                PASSIVE_ID
            };
        }
    }
    drop_floating(&mut cells);
    let morphology = paper_morphology(name, cells);
    constraints
        .check_count(morphology.voxel_count())
        .map_err(|source| DecodeError::Constraint {
            key: genome.key,
            source,
        })?;
    Ok(morphology)
}
