//! The genome of the search: a NEAT CPPN queried once per interior cell with
//! `(x, y, z, d)` — the cell's coordinates and its distance from the beam's long axis, in
//! cells — whose two outputs decide the cell: output 0 above `presence_threshold` puts a
//! voxel there, output 1 above `contractile_threshold` makes it contractile (else passive).
//! The shell is always passive ([`super::constraints`]). A design outside the voxel bounds is
//! brought inside them by rank of output 0 (the weakest present cells are emptied, or the
//! strongest empty ones filled), so the bounds are no cliff in the fitness landscape; then
//! voxels cut off from the fixed end are dropped, and a design that falls below the minimum by
//! that is rejected.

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

/// The CPPN inputs of cell (x, y, z) of the paper lattice: the raw cell coordinates, as the
/// paper's controller CPPNs get them (so a unit weight into `sin` already varies from cell to
/// cell, and fine patterns like the published BHAs' are within reach), and the distance from
/// the beam's long axis in cells.
pub fn cell_inputs([x, y, z]: [usize; 3]) -> [f64; INPUTS] {
    let [_, ny, nz] = PAPER_DIMS;
    let (dy, dz) = (
        y as f64 - (ny - 1) as f64 / 2.0,
        z as f64 - (nz - 1) as f64 / 2.0,
    );
    [x as f64, y as f64, z as f64, (dy * dy + dz * dz).sqrt()]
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
    let voxel = |k: usize| {
        if material[k] > decoding.contractile_threshold {
            ACTIVE_ID
        } else {
            PASSIVE_ID
        }
    };
    // NaN ranks as the least present.
    let strength = |k: usize| {
        let p = presence[k];
        if p.is_nan() {
            f64::NEG_INFINITY
        } else {
            p
        }
    };
    let (mut present, mut absent): (Vec<usize>, Vec<usize>) =
        (0..interior.len()).partition(|&k| strength(k) > decoding.presence_threshold);
    let shell = coords.len() - interior.len();
    // Within the bounds by rank: the weakest present cells go, the strongest absent ones come.
    if shell + present.len() > constraints.max_voxels {
        present.sort_by(|&a, &b| strength(a).total_cmp(&strength(b)).then(a.cmp(&b)));
        present.drain(..shell + present.len() - constraints.max_voxels);
    } else if shell + present.len() < constraints.min_voxels {
        absent.sort_by(|&a, &b| strength(b).total_cmp(&strength(a)).then(a.cmp(&b)));
        present.extend(
            absent
                .iter()
                .take(constraints.min_voxels - shell - present.len()),
        );
    }
    for k in present {
        cells[interior[k]] = voxel(k);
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
