//! The project's own morphologies, available without any file as `builtin:NAME`.
//!
//! They use the paper's 20 × 8 × 8 lattice, voxel size, materials and fixed end (the x = 0 face),
//! so results compare with the paper's catheters, but their layout is the project's design:
//!
//! * `bender` — a passive shell around a core whose lower half (z = 1..=3) is contractile and upper
//!   half (z = 4..=6) passive. Expanding the lower half lengthens the bottom of the beam, so slow
//!   (quasi-static) uniform actuation bends it up. At the paper's 0.25 s period the beam is driven
//!   far above its first bending mode (about 7 s), so its tip moves against the actuation: with
//!   the `physical` profile and φ = 0 it ends 2.2 mm up, with φ = π/2 (ending at full expansion)
//!   5 mm down.
//! * `swell` — the same shell with a fully contractile core: symmetric about the mid-planes, so
//!   uniform actuation swells it without bending (a control for `bender`).
//! * `bha_4` … `bha_9` — the project's six morphologies of the set of nine, found by the
//!   morphology search: the files `data/morphologies/bha_N.json`, compiled in, so that the set of
//!   nine runs without any path (and in the container image). They load the same cells, palette,
//!   voxel size and boundary as the files; their name is the spec (`builtin:bha_4`), as every
//!   built-in's is.

use thiserror::Error;

use crate::formats::paper_json::{PAPER_DIMS, PAPER_VOXEL_SIZE_M};
use crate::morphology::{BoundaryRegion, Morphology};

/// A reproducible phase field without a random-number crate: `cells` offsets uniform in
/// [−`half_width`, `half_width`) from a splitmix64 stream seeded by `seed`, for tests, examples
/// and benches that need varied fields.
pub fn seeded_field(cells: usize, seed: u64, half_width: f64) -> Vec<f64> {
    let mut x = seed;
    (0..cells)
        .map(|_| {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            ((z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * half_width
        })
        .collect()
}

/// Palette id of the paper's passive material ('1' in the JSON files).
pub const PASSIVE_ID: u8 = 1;
/// Palette id of the paper's contractile material ('3' in the JSON files).
pub const ACTIVE_ID: u8 = 3;
/// Prefix of a built-in morphology spec on the command line.
pub const SPEC_PREFIX: &str = "builtin:";

/// One built-in morphology: its name, what it is, and how to build it.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// Name after `builtin:`.
    pub name: &'static str,
    /// One-line description (shown in help and errors).
    pub description: &'static str,
    build: fn() -> Morphology,
}

impl Builtin {
    /// Builds the morphology (already valid).
    pub fn build(&self) -> Morphology {
        (self.build)()
    }
}

/// The built-in entry of the project's design `data/morphologies/NAME.json`, compiled in.
macro_rules! project_design {
    ($name:literal, $label:literal) => {
        Builtin {
            name: $name,
            description: concat!(
                "the project's ",
                $label,
                " of the set of nine (data/morphologies/",
                $name,
                ".json)"
            ),
            build: || {
                project_design(include_str!(concat!(
                    "../../../data/morphologies/",
                    $name,
                    ".json"
                )))
            },
        }
    };
}

/// Every built-in morphology; the first is the default of the commands.
pub const BUILTINS: [Builtin; 8] = [
    Builtin {
        name: "bender",
        description: "20x8x8 passive shell, contractile lower core, passive upper core: bends up",
        build: bender,
    },
    Builtin {
        name: "swell",
        description:
            "20x8x8 passive shell, fully contractile core: symmetric, swells without bending",
        build: swell,
    },
    project_design!("bha_4", "BHA 4"),
    project_design!("bha_5", "BHA 5"),
    project_design!("bha_6", "BHA 6"),
    project_design!("bha_7", "BHA 7"),
    project_design!("bha_8", "BHA 8"),
    project_design!("bha_9", "BHA 9"),
];

/// One of the project's designs from its compiled-in paper-format JSON. The files are checked
/// by this module's tests (and by `bha-lab`'s `morphology_search_data`): a broken file fails the
/// build's tests, never a user's run.
fn project_design(json: &str) -> Morphology {
    let mut m = crate::formats::paper_json::parse(json)
        .expect("data/morphologies/bha_N.json is a valid paper-format morphology");
    m.name = format!("{SPEC_PREFIX}{}", m.name);
    m
}

/// A `builtin:NAME` that names no built-in morphology.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error(
    "unknown built-in morphology {name:?}; the built-in morphologies are: {}",
    builtin_list()
)]
pub struct UnknownBuiltin {
    /// The name that was asked for.
    pub name: String,
}

/// `name: description` of every built-in, separated by "; ".
pub fn builtin_list() -> String {
    BUILTINS
        .iter()
        .map(|b| format!("{} ({})", b.name, b.description))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The built-in morphology called `name` (without the `builtin:` prefix).
pub fn builtin(name: &str) -> Result<Morphology, UnknownBuiltin> {
    BUILTINS
        .iter()
        .find(|b| b.name == name)
        .map(Builtin::build)
        .ok_or_else(|| UnknownBuiltin {
            name: name.to_owned(),
        })
}

/// A paper-sized morphology whose cell (x, y, z) holds `material(x, y, z)`.
fn paper_lattice(name: &str, material: impl Fn(usize, usize, usize) -> u8) -> Morphology {
    let [nx, ny, nz] = PAPER_DIMS;
    let cells = (0..nz)
        .flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| (x, y, z))))
        .map(|(x, y, z)| material(x, y, z))
        .collect();
    Morphology {
        name: format!("{SPEC_PREFIX}{name}"),
        dims: PAPER_DIMS,
        voxel_size_m: PAPER_VOXEL_SIZE_M,
        cells,
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}

/// Whether (x, y, z) is on the outer shell of the paper lattice.
fn on_shell(x: usize, y: usize, z: usize) -> bool {
    let [nx, ny, nz] = PAPER_DIMS;
    x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1
}

fn bender() -> Morphology {
    let lower_core_top = PAPER_DIMS[2] / 2 - 1;
    paper_lattice("bender", |x, y, z| {
        if !on_shell(x, y, z) && z <= lower_core_top {
            ACTIVE_ID
        } else {
            PASSIVE_ID
        }
    })
}

fn swell() -> Morphology {
    paper_lattice("swell", |x, y, z| {
        if on_shell(x, y, z) {
            PASSIVE_ID
        } else {
            ACTIVE_ID
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_fields_are_reproducible_and_within_their_width() {
        let field = seeded_field(1000, 7, 2.0);
        assert_eq!(field.len(), 1000);
        assert!(field.iter().all(|v| (-2.0..2.0).contains(v)));
        assert!(field.iter().any(|&v| v < -1.5) && field.iter().any(|&v| v > 1.5));
        let bits = |f: &[f64]| f.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&field), bits(&seeded_field(1000, 7, 2.0)));
        assert_ne!(bits(&field), bits(&seeded_field(1000, 8, 2.0)));
    }

    #[test]
    fn every_builtin_is_valid_and_named_with_its_spec() {
        for b in BUILTINS {
            let m = b.build();
            m.validate().unwrap();
            assert_eq!(m.name, format!("builtin:{}", b.name));
        }
    }

    #[test]
    fn the_project_designs_load_the_same_bits_as_their_files() {
        for k in 4..=9 {
            let path = format!(
                "{}/../../data/morphologies/bha_{k}.json",
                env!("CARGO_MANIFEST_DIR")
            );
            let text = std::fs::read_to_string(&path).unwrap();
            let file = crate::formats::paper_json::parse(&text).unwrap();
            let built = builtin(&format!("bha_{k}")).unwrap();
            assert_eq!(built.name, format!("builtin:{}", file.name));
            assert_eq!(built.dims, file.dims);
            assert_eq!(built.voxel_size_m.to_bits(), file.voxel_size_m.to_bits());
            assert_eq!(built.cells, file.cells, "bha_{k}");
            assert_eq!(built.palette, file.palette);
            assert_eq!(built.boundary, file.boundary);
        }
    }

    #[test]
    fn bender_has_a_passive_shell_and_a_contractile_lower_core() {
        let m = builtin("bender").unwrap();
        let [nx, ny, nz] = m.dims;
        let mut active = 0;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let id = m.cells[m.index(x, y, z)];
                    if on_shell(x, y, z) || z >= 4 {
                        assert_eq!(id, PASSIVE_ID, "({x}, {y}, {z})");
                    } else {
                        assert_eq!(id, ACTIVE_ID, "({x}, {y}, {z})");
                        active += 1;
                    }
                }
            }
        }
        assert_eq!(active, 18 * 6 * 3);
        assert!(m.cells.iter().all(|&id| id != 0));
    }

    #[test]
    fn swell_is_mirror_symmetric_in_y_and_z() {
        let m = builtin("swell").unwrap();
        let [nx, ny, nz] = m.dims;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let id = m.cells[m.index(x, y, z)];
                    assert_eq!(id, m.cells[m.index(x, ny - 1 - y, z)]);
                    assert_eq!(id, m.cells[m.index(x, y, nz - 1 - z)]);
                }
            }
        }
    }

    #[test]
    fn only_the_x0_face_is_fixed() {
        let m = builtin("bender").unwrap();
        for index in 0..m.cell_count() {
            assert_eq!(
                m.is_fully_fixed(index),
                m.coords(index)[0] == 0,
                "cell {index}"
            );
        }
    }

    #[test]
    fn unknown_name_lists_the_builtins() {
        let err = builtin("bendr").unwrap_err().to_string();
        assert!(err.contains("\"bendr\""), "{err}");
        assert!(err.contains("bender") && err.contains("swell"), "{err}");
    }
}
