//! The substrate: the fixed network whose link weights and biases a CPPN paints, described as
//! data (layers of neurons at 2-D positions, and which layers feed which).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::EvoError;

/// Number of controller inputs per lattice cell: raw x, y, z and material id, as
/// [`crate::Lattice::inputs`] yields them.
pub const CONTROLLER_INPUTS: usize = 4;

/// The most candidate links a substrate may have: each costs one CPPN query per decoded
/// controller, so a larger substrate is a configuration mistake.
pub const MAX_CANDIDATE_LINKS: usize = 1 << 20;

/// The input neurons of the paper's substrate: x, y, z and material at y = −1.
const PAPER_INPUTS: [Point; 4] = [
    Point::new(-1.0, -1.0),
    Point::new(-0.5, -1.0),
    Point::new(0.5, -1.0),
    Point::new(1.0, -1.0),
];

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

/// What every non-input neuron of a substrate computes of the sum of its bias and its weighted
/// inputs: ReLU in the paper, the others for exploring the substrate (issue 36).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SubstrateActivation {
    /// max(0, z), the paper's.
    #[default]
    Relu,
    /// tanh z.
    Tanh,
    /// sin z.
    Sin,
    /// The logistic 1 / (1 + e^−z).
    Sigmoid,
    /// z itself (the substrate is then affine in its inputs).
    Identity,
}

impl SubstrateActivation {
    /// Every activation, in the order above.
    pub const ALL: [SubstrateActivation; 5] = [
        SubstrateActivation::Relu,
        SubstrateActivation::Tanh,
        SubstrateActivation::Sin,
        SubstrateActivation::Sigmoid,
        SubstrateActivation::Identity,
    ];

    /// Its name in specs and files.
    pub fn name(self) -> &'static str {
        match self {
            SubstrateActivation::Relu => "relu",
            SubstrateActivation::Tanh => "tanh",
            SubstrateActivation::Sin => "sin",
            SubstrateActivation::Sigmoid => "sigmoid",
            SubstrateActivation::Identity => "identity",
        }
    }

    /// The paper's (ReLU)?
    pub fn is_relu(&self) -> bool {
        *self == SubstrateActivation::Relu
    }

    /// The activation of `z`.
    #[inline(always)]
    pub fn apply(self, z: f64) -> f64 {
        match self {
            SubstrateActivation::Relu => {
                if z > 0.0 {
                    z
                } else {
                    0.0
                }
            }
            SubstrateActivation::Tanh => z.tanh(),
            SubstrateActivation::Sin => z.sin(),
            SubstrateActivation::Sigmoid => 1.0 / (1.0 + (-z).exp()),
            SubstrateActivation::Identity => z,
        }
    }
}

impl fmt::Display for SubstrateActivation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SubstrateActivation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SubstrateActivation::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = SubstrateActivation::ALL.iter().map(|a| a.name()).collect();
                format!(
                    "unknown substrate activation {s:?} (expected one of: {})",
                    names.join(", ")
                )
            })
    }
}

/// A validated, layered, feed-forward substrate. Layer 0 holds the input neurons, the last layer
/// the single output neuron (the phase offset); the layers between are hidden. Every non-input
/// neuron is its [`SubstrateActivation`] (ReLU unless set) of the sum of its bias and its
/// weighted inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SubstrateSpec", into = "SubstrateSpec")]
pub struct Substrate {
    input_channels: Vec<usize>,
    layers: Vec<SubstrateLayer>,
    activation: SubstrateActivation,
}

/// The unvalidated (serialised) form of a [`Substrate`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubstrateSpec {
    /// For each input neuron, which controller input it reads (0 x, 1 y, 2 z, 3 material).
    pub input_channels: Vec<usize>,
    /// The layers, inputs first and the output last.
    pub layers: Vec<SubstrateLayer>,
    /// The neurons' activation; left out when ReLU, so the paper's substrate is written (and
    /// identified, `bha_eval::substrate_id`) as before activations could be chosen.
    #[serde(default, skip_serializing_if = "SubstrateActivation::is_relu")]
    pub activation: SubstrateActivation,
}

impl TryFrom<SubstrateSpec> for Substrate {
    type Error = EvoError;

    fn try_from(spec: SubstrateSpec) -> Result<Self, EvoError> {
        Ok(Substrate::new(spec.input_channels, spec.layers)?.with_activation(spec.activation))
    }
}

impl From<Substrate> for SubstrateSpec {
    fn from(s: Substrate) -> Self {
        SubstrateSpec {
            input_channels: s.input_channels,
            layers: s.layers,
            activation: s.activation,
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
            activation: SubstrateActivation::Relu,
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
        Self::paper_layout(vec![0, 1, 2, 3], PAPER_INPUTS.to_vec())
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

    /// This substrate with its neurons computing `activation`.
    pub fn with_activation(mut self, activation: SubstrateActivation) -> Self {
        self.activation = activation;
        self
    }

    /// A substrate laid out as the paper's with other hidden layers: the paper's four inputs at
    /// y = −1, hidden layer k (of `hidden[k]` neurons, 1 apart, centred on x = 0) at y = k, the
    /// output at (0, `hidden.len()`); each hidden layer fed by the inputs and every lower hidden
    /// layer, the output by all of them. `layered(&[5, 3, 5], Relu)` is [`Substrate::paper`].
    /// The error names the layer: at least one hidden layer, none empty.
    pub fn layered(hidden: &[usize], activation: SubstrateActivation) -> Result<Self, EvoError> {
        if hidden.is_empty() {
            return Err(invalid(
                "hidden".into(),
                "needs at least one hidden layer".into(),
            ));
        }
        if let Some(k) = hidden.iter().position(|&n| n == 0) {
            return Err(invalid(
                format!("hidden[{k}]"),
                "a layer needs at least 1 neuron".into(),
            ));
        }
        let row = |n: usize, y: f64| {
            let centre = (n as f64 - 1.0) / 2.0;
            (0..n)
                .map(|i| Point::new(i as f64 - centre, y))
                .collect::<Vec<_>>()
        };
        let mut layers = vec![SubstrateLayer {
            neurons: PAPER_INPUTS.to_vec(),
            sources: vec![],
        }];
        for (k, &n) in hidden.iter().chain([&1]).enumerate() {
            layers.push(SubstrateLayer {
                neurons: row(n, k as f64),
                sources: (0..=k).collect(),
            });
        }
        Ok(Substrate::new(vec![0, 1, 2, 3], layers)?.with_activation(activation))
    }

    /// The sizes of the hidden layers, in order.
    pub fn hidden_sizes(&self) -> Vec<usize> {
        let n = self.layers.len();
        self.layers[1..n - 1]
            .iter()
            .map(|l| l.neurons.len())
            .collect()
    }

    /// What the non-input neurons compute.
    pub fn activation(&self) -> SubstrateActivation {
        self.activation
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
    fn the_layered_substrate_of_the_papers_sizes_is_the_papers() {
        let paper = Substrate::layered(&[5, 3, 5], SubstrateActivation::Relu).unwrap();
        assert_eq!(paper, Substrate::paper());
        assert_eq!(paper.hidden_sizes(), vec![5, 3, 5]);
        let wide = Substrate::layered(&[4, 4], SubstrateActivation::Tanh).unwrap();
        assert_eq!(wide.hidden_sizes(), vec![4, 4]);
        assert_eq!(wide.activation(), SubstrateActivation::Tanh);
        // Even widths are centred: x = −1.5 … 1.5; the output at (0, 2).
        let xs: Vec<f64> = wide.layers()[1].neurons.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![-1.5, -0.5, 0.5, 1.5]);
        assert_eq!(wide.layers()[3].neurons, vec![Point::new(0.0, 2.0)]);
        assert_eq!(wide.layers()[3].sources, vec![0, 1, 2]);
        // 4·4 + 4·(4+4) + 1·(4+4+4)
        assert_eq!(wide.candidate_link_count(), 16 + 32 + 12);
        let err = |hidden: &[usize]| {
            Substrate::layered(hidden, SubstrateActivation::Relu)
                .unwrap_err()
                .to_string()
        };
        assert!(err(&[]).contains("substrate.hidden"), "{}", err(&[]));
        assert!(
            err(&[3, 0]).contains("substrate.hidden[1]"),
            "{}",
            err(&[3, 0])
        );
    }

    #[test]
    fn an_activation_is_written_only_when_not_relu() {
        let paper = serde_json::to_string(&Substrate::paper()).unwrap();
        assert!(!paper.contains("activation"), "{paper}");
        let sin = Substrate::paper().with_activation(SubstrateActivation::Sin);
        let text = serde_json::to_string(&sin).unwrap();
        assert!(text.contains("\"activation\":\"sin\""), "{text}");
        assert_eq!(serde_json::from_str::<Substrate>(&text).unwrap(), sin);
        assert_eq!(
            serde_json::from_str::<Substrate>(&paper).unwrap(),
            Substrate::paper()
        );
        for a in SubstrateActivation::ALL {
            assert_eq!(a.name().parse::<SubstrateActivation>(), Ok(a));
        }
        let unknown = "softplus".parse::<SubstrateActivation>().unwrap_err();
        assert!(
            unknown.contains("relu, tanh, sin, sigmoid, identity"),
            "{unknown}"
        );
        let values = [-2.0, 0.0, 0.5];
        let relu: Vec<f64> = values.map(|z| SubstrateActivation::Relu.apply(z)).to_vec();
        assert_eq!(relu, vec![0.0, 0.0, 0.5]);
        assert_eq!(SubstrateActivation::Sigmoid.apply(0.0), 0.5);
        assert_eq!(SubstrateActivation::Tanh.apply(0.5), 0.5f64.tanh());
        assert_eq!(SubstrateActivation::Identity.apply(-2.0), -2.0);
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
