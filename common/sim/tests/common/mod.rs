//! Helpers shared by the integration tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use bha_sim::formats::paper_json;
use bha_sim::{BoundaryRegion, Morphology};

pub fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
}

pub fn catheter(n: usize) -> Morphology {
    let path = shared().join(format!("morphologies/catheter_{n}.json"));
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    paper_json::parse(&text).unwrap()
}

/// A box beam nx × ny × nz of the paper's materials, fixed at x = 0; `material(x, y, z)` picks
/// the material id of each cell.
pub fn beam(dims: [usize; 3], material: impl Fn(usize, usize, usize) -> u8) -> Morphology {
    let [nx, ny, nz] = dims;
    let mut cells = Vec::with_capacity(nx * ny * nz);
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                cells.push(material(x, y, z));
            }
        }
    }
    Morphology {
        name: format!("beam {nx}x{ny}x{nz}"),
        dims,
        voxel_size_m: 0.05,
        cells,
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}
