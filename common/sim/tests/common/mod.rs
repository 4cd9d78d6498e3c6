//! Helpers shared by the integration tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::PathBuf;

use bha_sim::formats::paper_json;
use bha_sim::{BoundaryRegion, Morphology};

/// A file of the paper's data (`morphologies/…`, `reference/…`), for a test that starts with
/// `bha_paper_data::test_files([...])` (see [`bha_paper_data::path`]).
pub fn shared(file: &str) -> PathBuf {
    bha_paper_data::path(file)
}

/// The paper's catheter `n`, for a test gated on `morphologies/catheter_{n}.json`.
pub fn catheter(n: usize) -> Morphology {
    read_paper_json(&shared(&format!("morphologies/catheter_{n}.json")))
}

/// One of the project's own designs, `data/morphologies/bha_{n}.json` (n = 4..=9): paper-format
/// files with holes, in this repository.
pub fn project_bha(n: usize) -> Morphology {
    read_paper_json(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../data/morphologies/bha_{n}.json")),
    )
}

fn read_paper_json(path: &std::path::Path) -> Morphology {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    paper_json::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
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
