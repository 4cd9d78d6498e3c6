//! The paper's JSON morphology: `{"NAME": ["layer z=0", ..., "layer z=7"]}`, each layer 160
//! characters, character `x + 20·y` the cell's material ('0' empty, '1' passive, '3' contractile).
//!
//! Materials use the palette of `reference/base_controller.vxa`; the fixed end is the x = 0 face,
//! as that file's first `FRegion` makes it.

use serde_json::Value;

use crate::error::FormatError;
use crate::morphology::{BoundaryRegion, Morphology};

/// Lattice size of the paper's morphologies (x, y, z).
pub const PAPER_DIMS: [usize; 3] = [20, 8, 8];
/// Voxel size of the paper's morphologies (`Lattice_Dim`), in m.
pub const PAPER_VOXEL_SIZE_M: f64 = 0.05;

/// Parse the paper's JSON morphology and validate it (`Morphology::validate`).
pub fn parse(text: &str) -> Result<Morphology, FormatError> {
    let value: Value = serde_json::from_str(text)?;
    let object = match &value {
        Value::Object(map) if map.len() == 1 => map,
        Value::Object(map) => {
            return Err(FormatError::NotSingleKeyObject {
                found: format!("an object with {} keys", map.len()),
            })
        }
        other => {
            return Err(FormatError::NotSingleKeyObject {
                found: describe(other),
            })
        }
    };
    let (name, layers) = object.iter().next().expect("one key checked above");
    let [nx, ny, nz] = PAPER_DIMS;
    let layers = match layers {
        Value::Array(layers) => layers,
        other => {
            return Err(FormatError::LayersNotArray {
                name: name.clone(),
                expected: nz,
                found: describe(other),
            })
        }
    };
    if layers.len() != nz {
        return Err(FormatError::LayerCount {
            name: name.clone(),
            expected: nz,
            found: layers.len(),
        });
    }
    let mut cells = Vec::with_capacity(nx * ny * nz);
    for (z, layer) in layers.iter().enumerate() {
        let Value::String(layer) = layer else {
            return Err(FormatError::LayerNotString {
                name: name.clone(),
                layer: z,
            });
        };
        let count = layer.chars().count();
        if count != nx * ny {
            return Err(FormatError::LayerLength {
                name: name.clone(),
                layer: z,
                expected: nx * ny,
                found: count,
                nx,
            });
        }
        for (index, character) in layer.chars().enumerate() {
            let material = match character {
                '0' => 0,
                '1' => 1,
                '3' => 3,
                _ => {
                    return Err(FormatError::UnknownMaterial {
                        name: name.clone(),
                        layer: z,
                        index,
                        x: index % nx,
                        y: index / nx,
                        character,
                    })
                }
            };
            cells.push(material);
        }
    }
    let morphology = Morphology {
        name: name.clone(),
        dims: PAPER_DIMS,
        voxel_size_m: PAPER_VOXEL_SIZE_M,
        cells,
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    };
    morphology.validate()?;
    Ok(morphology)
}

/// Write a morphology in the paper's JSON format (one key, one string per z layer).
///
/// Cells hold their material id as a digit; the format only knows ids 0-9.
pub fn write(morphology: &Morphology) -> String {
    let [nx, ny, nz] = morphology.dims;
    let layers: Vec<Value> = (0..nz)
        .map(|z| {
            let start = z * nx * ny;
            Value::String(
                morphology.cells[start..start + nx * ny]
                    .iter()
                    .map(|&m| char::from_digit(u32::from(m.min(9)), 10).unwrap_or('0'))
                    .collect(),
            )
        })
        .collect();
    let mut map = serde_json::Map::new();
    map.insert(morphology.name.clone(), Value::Array(layers));
    Value::Object(map).to_string()
}

fn describe(value: &Value) -> String {
    match value {
        Value::Null => "null".into(),
        Value::Bool(_) => "a boolean".into(),
        Value::Number(_) => "a number".into(),
        Value::String(_) => "a string".into(),
        Value::Array(a) => format!("an array of {} elements", a.len()),
        Value::Object(m) => format!("an object with {} keys", m.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layers(n: usize, len: usize, fill: char) -> String {
        let layer = format!("\"{}\"", fill.to_string().repeat(len));
        format!("{{\"T\": [{}]}}", vec![layer; n].join(","))
    }

    #[test]
    fn parses_a_full_beam() {
        let m = parse(&layers(8, 160, '1')).unwrap();
        assert_eq!(m.name, "T");
        assert_eq!(m.voxel_count(), 1280);
        assert_eq!(m.dims, PAPER_DIMS);
        assert!(m.boundary[0].fixes_all());
    }

    #[test]
    fn rejects_bad_shapes_with_clear_messages() {
        let e = parse("[1, 2]").unwrap_err().to_string();
        assert!(e.contains("exactly one key"), "{e}");
        let e = parse("{\"a\": [], \"b\": []}").unwrap_err().to_string();
        assert!(e.contains("2 keys"), "{e}");
        let e = parse(&layers(7, 160, '1')).unwrap_err().to_string();
        assert!(
            e.contains("expected 8 layers") && e.contains("found 7"),
            "{e}"
        );
        let e = parse(&layers(8, 159, '1')).unwrap_err().to_string();
        assert!(e.contains("159 characters"), "{e}");
        let e = parse(&layers(8, 160, '2')).unwrap_err().to_string();
        assert!(e.contains("'2'") && e.contains("x = 0, y = 0"), "{e}");
        let e = parse("{\"a\": 3}").unwrap_err().to_string();
        assert!(e.contains("a number"), "{e}");
        let e = parse("{\"a\": [1,2,3,4,5,6,7,8]}").unwrap_err().to_string();
        assert!(e.contains("not a string"), "{e}");
        assert!(parse("{")
            .unwrap_err()
            .to_string()
            .contains("not valid JSON"));
    }

    proptest::proptest! {
        /// Any lattice of the paper's three characters survives write → parse unchanged.
        #[test]
        fn any_paper_lattice_round_trips(cells in proptest::collection::vec(
            proptest::sample::select(vec![0u8, 1, 3]), 1280)) {
            let mut m = parse(&layers(8, 160, '1')).unwrap();
            m.cells = cells;
            let back = parse(&write(&m)).unwrap();
            proptest::prop_assert_eq!(back, m);
        }
    }

    #[test]
    fn write_round_trips() {
        let mut m = parse(&layers(8, 160, '3')).unwrap();
        m.cells[5] = 0;
        m.cells[170] = 1;
        let back = parse(&write(&m)).unwrap();
        assert_eq!(back, m);
    }
}
