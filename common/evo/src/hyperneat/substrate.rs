//! The substrate: the fixed network whose link weights and biases a CPPN paints, described as
//! data (layers of neurons at 2-D positions, and which layers feed which).

use serde::{Deserialize, Serialize};

use crate::EvoError;

/// Number of controller inputs per lattice cell: raw x, y, z and material id, as
/// [`crate::Lattice::inputs`] yields them.
pub const CONTROLLER_INPUTS: usize = 4;

/// The most candidate links a substrate may have: each costs one CPPN query per decoded
/// controller, so a larger substrate is a configuration mistake.
pub const MAX_CANDIDATE_LINKS: usize = 1 << 20;

/// A neuron's position in the substrate plane; the CPPN is queried with these coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate (the paper puts inputs at −1 and the output at 3).
    pub y: f64,
}

impl Point {
    /// The point (x, y).
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }
}

/// One layer: its neurons, and the earlier layers every one of whose neurons is a candidate
/// source of a link to every neuron of this layer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubstrateLayer {
    /// Neuron positions.
    pub neurons: Vec<Point>,
    /// Indices of the earlier layers that feed this one, ascending (layer 0 is the inputs).
    #[serde(default)]
    pub sources: Vec<usize>,
}

/// A validated, layered, feed-forward substrate. Layer 0 holds the input neurons, the last layer
/// the single output neuron (the phase offset); the layers between are hidden. Every non-input
/// neuron is a ReLU of the sum of its bias and its weighted inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SubstrateSpec", into = "SubstrateSpec")]
pub struct Substrate {
    input_channels: Vec<usize>,
    layers: Vec<SubstrateLayer>,
}

/// The unvalidated (serialised) form of a [`Substrate`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubstrateSpec {
    /// For each input neuron, which controller input it reads (0 x, 1 y, 2 z, 3 material).
    pub input_channels: Vec<usize>,
    /// The layers, inputs first and the output last.
    pub layers: Vec<SubstrateLayer>,
}

impl TryFrom<SubstrateSpec> for Substrate {
    type Error = EvoError;

    fn try_from(spec: SubstrateSpec) -> Result<Self, EvoError> {
        Substrate::new(spec.input_channels, spec.layers)
    }
}

impl From<Substrate> for SubstrateSpec {
    fn from(s: Substrate) -> Self {
        SubstrateSpec {
            input_channels: s.input_channels,
            layers: s.layers,
        }
    }
}

fn invalid(field: String, problem: String) -> EvoError {
    EvoError::Config {
        field: format!("substrate.{field}"),
        problem,
    }
}

impl Substrate {
    /// Validates and builds a substrate. `input_channels[i]` is the controller input that input
    /// neuron `i` (of layer 0) reads.
    pub fn new(input_channels: Vec<usize>, layers: Vec<SubstrateLayer>) -> Result<Self, EvoError> {
        if layers.len() < 2 {
            return Err(invalid(
                "layers".into(),
                format!(
                    "needs an input and an output layer, got {} layer(s)",
                    layers.len()
                ),
            ));
        }
        if input_channels.len() != layers[0].neurons.len() {
            return Err(invalid(
                "input_channels".into(),
                format!(
                    "has {} entries but the input layer has {} neurons",
                    input_channels.len(),
                    layers[0].neurons.len()
                ),
            ));
        }
        if let Some(c) = input_channels.iter().find(|&&c| c >= CONTROLLER_INPUTS) {
            return Err(invalid(
                "input_channels".into(),
                format!("channel {c} does not exist (0 x, 1 y, 2 z, 3 material)"),
            ));
        }
        if !layers[0].sources.is_empty() {
            return Err(invalid(
                "layers[0].sources".into(),
                "the input layer takes no links".into(),
            ));
        }
        let output = layers.len() - 1;
        if layers[output].neurons.len() != 1 {
            return Err(invalid(
                format!("layers[{output}].neurons"),
                format!(
                    "the output layer must hold exactly 1 neuron (the phase offset), got {}",
                    layers[output].neurons.len()
                ),
            ));
        }
        for (l, layer) in layers.iter().enumerate() {
            if layer.neurons.is_empty() {
                return Err(invalid(format!("layers[{l}].neurons"), "is empty".into()));
            }
            if let Some(p) = layer
                .neurons
                .iter()
                .find(|p| !(p.x.is_finite() && p.y.is_finite()))
            {
                return Err(invalid(
                    format!("layers[{l}].neurons"),
                    format!("position ({}, {}) is not finite", p.x, p.y),
                ));
            }
            for (k, &s) in layer.sources.iter().enumerate() {
                if s >= l {
                    return Err(invalid(
                        format!("layers[{l}].sources"),
                        format!("layer {s} is not an earlier layer (links go forward only)"),
                    ));
                }
                if k > 0 && s <= layer.sources[k - 1] {
                    return Err(invalid(
                        format!("layers[{l}].sources"),
                        "must be strictly ascending (no repeats)".into(),
                    ));
                }
            }
        }
        let substrate = Substrate {
            input_channels,
            layers,
        };
        let (neurons, links) = (substrate.neuron_count(), substrate.candidate_link_count());
        if neurons.max(links) > MAX_CANDIDATE_LINKS {
            return Err(invalid(
                "layers".into(),
                format!("{neurons} neurons and {links} candidate links exceed the bound of {MAX_CANDIDATE_LINKS}"),
            ));
        }
        Ok(substrate)
    }

    /// The substrate of the paper with all four inputs (what this project runs, design §14):
    /// inputs x, y, z, material at (−1, −1), (−0.5, −1), (0.5, −1), (1, −1); hidden layers of
    /// 5, 3 and 5 neurons at y = 0, 1, 2 (x from −2..2, −1..1, −2..2); the output at (0, 3). Each
    /// hidden layer is fed by the inputs and every lower hidden layer, the output by all of them:
    /// 13 hidden neurons, 124 candidate links.
    pub fn paper() -> Self {
        Self::paper_layout(
            vec![0, 1, 2, 3],
            vec![
                Point::new(-1.0, -1.0),
                Point::new(-0.5, -1.0),
                Point::new(0.5, -1.0),
                Point::new(1.0, -1.0),
            ],
        )
    }

    /// The substrate as the paper's code actually builds it (design §12): the fourth input
    /// neuron is never added and the z input is overwritten by the material, so three input
    /// neurons read x, y and material. 13 hidden neurons, 110 candidate links.
    pub fn paper_code() -> Self {
        Self::paper_layout(
            vec![0, 1, 3],
            vec![
                Point::new(-1.0, -1.0),
                Point::new(-0.5, -1.0),
                Point::new(0.5, -1.0),
            ],
        )
    }

    fn paper_layout(input_channels: Vec<usize>, inputs: Vec<Point>) -> Self {
        let row = |xs: std::ops::RangeInclusive<i32>, y: f64| {
            xs.map(|x| Point::new(f64::from(x), y)).collect::<Vec<_>>()
        };
        let layers = vec![
            SubstrateLayer {
                neurons: inputs,
                sources: vec![],
            },
            SubstrateLayer {
                neurons: row(-2..=2, 0.0),
                sources: vec![0],
            },
            SubstrateLayer {
                neurons: row(-1..=1, 1.0),
                sources: vec![0, 1],
            },
            SubstrateLayer {
                neurons: row(-2..=2, 2.0),
                sources: vec![0, 1, 2],
            },
            SubstrateLayer {
                neurons: vec![Point::new(0.0, 3.0)],
                sources: vec![0, 1, 2, 3],
            },
        ];
        Substrate::new(input_channels, layers).expect("the paper's substrate is valid")
    }

    /// For each input neuron, the controller input it reads (0 x, 1 y, 2 z, 3 material).
    pub fn input_channels(&self) -> &[usize] {
        &self.input_channels
    }

    /// The layers, inputs first and the output last.
    pub fn layers(&self) -> &[SubstrateLayer] {
        &self.layers
    }

    /// All neurons, inputs and output included.
    pub fn neuron_count(&self) -> usize {
        self.layers.iter().map(|l| l.neurons.len()).sum()
    }

    /// Neurons between the input and the output layer.
    pub fn hidden_neuron_count(&self) -> usize {
        let hidden = &self.layers[1..self.layers.len() - 1];
        hidden.iter().map(|l| l.neurons.len()).sum()
    }

    /// Neurons that have a bias (every non-input neuron): one bias query each.
    pub fn biased_neuron_count(&self) -> usize {
        self.hidden_neuron_count() + 1
    }

    /// Links the CPPN is asked about: one weight query each. (Saturates rather than
    /// overflows, so that an absurd configuration is reported, not a panic.)
    pub fn candidate_link_count(&self) -> usize {
        self.layers
            .iter()
            .map(|l| {
                let fan_in: usize = l
                    .sources
                    .iter()
                    .map(|&s| self.layers[s].neurons.len())
                    .sum();
                fan_in.saturating_mul(l.neurons.len())
            })
            .fold(0, usize::saturating_add)
    }
}

impl Default for Substrate {
    /// The paper's substrate with all four inputs, [`Substrate::paper`].
    fn default() -> Self {
        Substrate::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_substrate_counts() {
        let s = Substrate::paper();
        assert_eq!(s.hidden_neuron_count(), 13);
        assert_eq!(s.biased_neuron_count(), 14);
        // 5·4 + 3·(4+5) + 5·(4+5+3) + 1·(4+13)
        assert_eq!(s.candidate_link_count(), 20 + 27 + 60 + 17);
        let code = Substrate::paper_code();
        assert_eq!(code.hidden_neuron_count(), 13);
        // the paper's count: 15 + 24 + 55 + 16
        assert_eq!(code.candidate_link_count(), 110);
        assert_eq!(code.input_channels(), &[0, 1, 3]);
    }

    #[test]
    fn paper_coordinates() {
        let s = Substrate::paper();
        let ys: Vec<Vec<f64>> = s
            .layers()
            .iter()
            .map(|l| l.neurons.iter().map(|p| p.y).collect())
            .collect();
        assert_eq!(ys[0], vec![-1.0; 4]);
        assert_eq!(ys[1], vec![0.0; 5]);
        assert_eq!(ys[2], vec![1.0; 3]);
        assert_eq!(ys[3], vec![2.0; 5]);
        assert_eq!(s.layers()[4].neurons, vec![Point::new(0.0, 3.0)]);
        let xs: Vec<f64> = s.layers()[0].neurons.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![-1.0, -0.5, 0.5, 1.0]);
    }

    fn layer(n: usize, sources: Vec<usize>) -> SubstrateLayer {
        SubstrateLayer {
            neurons: (0..n).map(|i| Point::new(i as f64, 0.0)).collect(),
            sources,
        }
    }

    #[test]
    fn invalid_substrates_are_rejected_with_the_field() {
        let cases = vec![
            (vec![0], vec![layer(1, vec![])], "substrate.layers"),
            (
                vec![0, 1],
                vec![layer(1, vec![]), layer(1, vec![0])],
                "input_channels",
            ),
            (
                vec![4],
                vec![layer(1, vec![]), layer(1, vec![0])],
                "input_channels",
            ),
            (
                vec![0],
                vec![layer(1, vec![0]), layer(1, vec![0])],
                "layers[0].sources",
            ),
            (
                vec![0],
                vec![layer(1, vec![]), layer(2, vec![0])],
                "layers[1].neurons",
            ),
            (
                vec![0],
                vec![layer(1, vec![]), layer(0, vec![0]), layer(1, vec![1])],
                "layers[1].neurons",
            ),
            (
                vec![0],
                vec![layer(1, vec![]), layer(2, vec![1]), layer(1, vec![1])],
                "layers[1].sources",
            ),
            (
                vec![0],
                vec![layer(1, vec![]), layer(2, vec![0]), layer(1, vec![1, 0])],
                "layers[2].sources",
            ),
        ];
        for (channels, layers, field) in cases {
            let message = Substrate::new(channels, layers).unwrap_err().to_string();
            assert!(message.contains(field), "{message} should name {field}");
        }
        let mut bad = layer(1, vec![]);
        bad.neurons[0].x = f64::NAN;
        let message = Substrate::new(vec![0], vec![bad, layer(1, vec![0])])
            .unwrap_err()
            .to_string();
        assert!(message.contains("not finite"), "{message}");
    }

    #[test]
    fn serde_round_trip_and_validation_on_load() {
        let s = Substrate::paper();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<Substrate>(&text).unwrap(), s);
        let broken = text.replacen("sources = [0, 1, 2, 3]", "sources = [4]", 1);
        let message = toml::from_str::<Substrate>(&broken)
            .unwrap_err()
            .to_string();
        assert!(message.contains("layers[4].sources"), "{message}");
    }
}
