//! HyperNEAT decoding: the paper's substrate, CPPN queries, link thresholding and scaling,
//! biases, hand-computed controllers, pruning, and robustness to non-finite CPPN outputs.

use std::collections::HashMap;
use std::f64::consts::TAU;

use bha_evo::hyperneat::{
    phase_offsets_with, HyperNeatSettings, Point, Substrate, SubstrateComplexity, SubstrateLayer,
    SubstrateNetwork, WeightMapping,
};
use bha_evo::{generation_rng, Activation, ConnectionGene, Genome, NeatConfig, NodeKeyCounter};
use bha_evo::{hyperneat, Lattice};
use proptest::prelude::*;

/// A 20 × 8 × 8 lattice with a few materials in it.
fn lattice() -> Lattice {
    let materials = (0..1280).map(|i| [0u8, 1, 3][(i * 7 / 5) % 3]).collect();
    Lattice {
        dims: [20, 8, 8],
        materials,
    }
}

/// A CPPN given as a table of exact queries; every other query returns 0 (no link, zero bias).
fn table_cppn(table: Vec<([f64; 4], f64)>) -> impl FnMut([f64; 4]) -> f64 {
    let table: HashMap<[u64; 4], f64> = table
        .into_iter()
        .map(|(q, v)| (q.map(f64::to_bits), v))
        .collect();
    move |q: [f64; 4]| table.get(&q.map(f64::to_bits)).copied().unwrap_or(0.0)
}

fn close(got: f64, expected: f64) {
    assert!(
        (got - expected).abs() < 1e-12,
        "got {got}, expected {expected}"
    );
}

#[test]
fn the_cppn_is_queried_once_per_candidate_link_and_neuron_bias() {
    for (substrate, links) in [(Substrate::paper(), 124), (Substrate::paper_code(), 110)] {
        let mut queries = Vec::new();
        let mut cppn = |q: [f64; 4]| {
            queries.push(q);
            0.0
        };
        SubstrateNetwork::build(&substrate, &WeightMapping::paper(), &mut cppn);
        assert_eq!(substrate.hidden_neuron_count(), 13);
        assert_eq!(substrate.candidate_link_count(), links);
        assert_eq!(queries.len(), links + 14);
        // Bias queries: (x_dst, y_dst, 0, 0) for every hidden neuron and the output.
        for layer in &substrate.layers()[1..] {
            for p in &layer.neurons {
                assert!(queries.contains(&[p.x, p.y, 0.0, 0.0]), "bias of {p:?}");
            }
        }
        // Weight queries: (x_src, y_src, x_dst, y_dst), e.g. input x → output.
        assert!(queries.contains(&[-1.0, -1.0, 0.0, 3.0]));
        // hidden (2, 2) of the top layer → output
        assert!(queries.contains(&[2.0, 2.0, 0.0, 3.0]));
        // no link inside a layer or backwards
        assert!(!queries.contains(&[-2.0, 0.0, 2.0, 0.0]));
        assert!(!queries.contains(&[0.0, 3.0, 0.0, 2.0]));
    }
}

#[test]
fn sub_threshold_outputs_express_no_link_and_biases_are_used_directly() {
    let mut cppn = |_: [f64; 4]| 0.2;
    let net = SubstrateNetwork::build(&Substrate::paper(), &WeightMapping::paper(), &mut cppn);
    assert_eq!(
        net.complexity(),
        SubstrateComplexity {
            hidden_neurons: 0,
            links: 0,
            active_links: 0,
        }
    );
    // Only the output's bias remains: relu(0.2) everywhere.
    let offsets = net.phase_offsets(&lattice(), TAU);
    assert!(offsets.iter().all(|&o| o == 0.2));
}

#[test]
fn hand_built_cppn_single_link() {
    // Input x (−1, −1) → output (0, 3) with CPPN 1.0 → weight 3; output bias CPPN −0.5 → −0.5.
    let mut cppn = table_cppn(vec![
        ([-1.0, -1.0, 0.0, 3.0], 1.0),
        ([0.0, 3.0, 0.0, 0.0], -0.5),
    ]);
    let net = SubstrateNetwork::build(&Substrate::paper(), &WeightMapping::paper(), &mut cppn);
    assert_eq!(net.complexity().links, 1);
    assert_eq!(net.complexity().hidden_neurons, 0);
    let offsets = net.phase_offsets(&lattice(), TAU);
    // cell index x + 20·(y + 8·z): relu(3x − 0.5), clamped to 2π
    assert_eq!(offsets[0], 0.0); // x = 0
    assert_eq!(offsets[1], 2.5); // x = 1
    assert_eq!(offsets[2], 5.5); // x = 2
    assert_eq!(offsets[3], TAU); // x = 3: 8.5 clamped
    assert_eq!(offsets[20 + 160], 0.0); // x = 0, y = 1, z = 1
}

#[test]
fn hand_built_cppn_through_a_hidden_neuron() {
    // material (1, −1) → hidden (0, 0): CPPN 0.6 → weight (0.4/0.8)·3 = 1.5, hidden bias −1;
    // hidden (0, 0) → output (0, 3): CPPN −0.6 → −1.5, output bias 2;
    // z (0.5, −1) → hidden (0, 1) of layer 2: CPPN 0.9 → 2.625, but hidden (0, 1) has no path
    // to the output, so it is pruned (its link still counts as expressed).
    let mut cppn = table_cppn(vec![
        ([1.0, -1.0, 0.0, 0.0], 0.6),
        ([0.0, 0.0, 0.0, 0.0], -1.0),
        ([0.0, 0.0, 0.0, 3.0], -0.6),
        ([0.0, 3.0, 0.0, 0.0], 2.0),
        ([0.5, -1.0, 0.0, 1.0], 0.9),
    ]);
    let settings = HyperNeatSettings::paper();
    let net = settings.network(&mut cppn);
    assert_eq!(
        net.complexity(),
        SubstrateComplexity {
            hidden_neurons: 1,
            links: 3,
            active_links: 2,
        }
    );
    let mut values = net.scratch();
    // out = relu(−1.5 · relu(1.5 m − 1) + 2)
    close(net.activate([4.0, 2.0, 5.0, 0.0], &mut values), 2.0);
    close(
        net.activate([4.0, 2.0, 5.0, 1.0], &mut values),
        2.0 - 1.5 * 0.5,
    );
    close(net.activate([0.0, 0.0, 0.0, 3.0], &mut values), 0.0); // relu(2 − 5.25)
    close(
        net.activate([0.0, 0.0, 0.0, 1.2], &mut values),
        2.0 - 1.5 * 0.8,
    );
}

#[test]
fn the_paper_code_substrate_reads_material_not_z() {
    // (0.5, −1) → output: in the paper's code that neuron holds the material.
    let mut cppn = table_cppn(vec![([0.5, -1.0, 0.0, 3.0], 1.0)]);
    let code =
        SubstrateNetwork::build(&Substrate::paper_code(), &WeightMapping::paper(), &mut cppn);
    let mut values = code.scratch();
    assert_eq!(code.activate([0.0, 0.0, 7.0, 1.0], &mut values), 3.0);
    let ours = SubstrateNetwork::build(&Substrate::paper(), &WeightMapping::paper(), &mut cppn);
    let mut values = ours.scratch();
    assert_eq!(ours.activate([0.0, 0.0, 2.0, 1.0], &mut values), 6.0);
}

#[test]
fn non_finite_cppn_outputs_never_give_nan_offsets() {
    let settings = HyperNeatSettings::paper();
    let lattice = lattice();
    let cases: Vec<Box<dyn FnMut([f64; 4]) -> f64>> = vec![
        Box::new(|_| f64::NAN),
        Box::new(|_| f64::INFINITY),
        Box::new(|_| f64::NEG_INFINITY),
        Box::new(|q| if q[0] > 0.0 { f64::NAN } else { f64::INFINITY }),
        Box::new(|q| if q[1] > 0.0 { f64::NEG_INFINITY } else { 1e308 }),
    ];
    for mut cppn in cases {
        let offsets = phase_offsets_with(&mut cppn, &settings, &lattice);
        assert_eq!(offsets.len(), 1280);
        assert!(offsets.iter().all(|o| o.is_finite() && o.abs() <= TAU));
    }
}

#[test]
fn a_custom_substrate_from_toml() {
    let text = r#"
        input_channels = [3]
        [[layers]]
        neurons = [{ x = 0.0, y = 0.0 }]
        [[layers]]
        neurons = [{ x = 0.0, y = 1.0 }]
        sources = [0]
    "#;
    let substrate: Substrate = toml::from_str(text).unwrap();
    assert_eq!(substrate.candidate_link_count(), 1);
    assert_eq!(
        substrate.layers()[1],
        SubstrateLayer {
            neurons: vec![Point::new(0.0, 1.0)],
            sources: vec![0]
        }
    );
    let mut cppn = table_cppn(vec![([0.0, 0.0, 0.0, 1.0], 1.0)]);
    let net = SubstrateNetwork::build(&substrate, &WeightMapping::paper(), &mut cppn);
    let mut values = net.scratch();
    assert_eq!(net.activate([9.0, 9.0, 9.0, 1.0], &mut values), 3.0);
}

#[test]
fn settings_validate_and_round_trip() {
    let settings = HyperNeatSettings::paper();
    let genomes = NeatConfig::paper().genome;
    settings.validate(&genomes).unwrap();
    let text = toml::to_string(&settings).unwrap();
    assert_eq!(
        toml::from_str::<HyperNeatSettings>(&text).unwrap(),
        settings
    );
    let bad = HyperNeatSettings {
        offset_bound: -1.0,
        ..HyperNeatSettings::paper()
    };
    let message = bad.validate(&genomes).unwrap_err().to_string();
    assert!(message.contains("hyperneat.offset_bound"), "{message}");
    // The paper's own file keeps feed_forward = False: a feed-forward CPPN needs it true.
    let mut cyclic = genomes.clone();
    cyclic.feed_forward = false;
    let message = settings.validate(&cyclic).unwrap_err().to_string();
    assert!(message.contains("feed_forward"), "{message}");
}

/// A dense, unpruned evaluation of the substrate straight from its description: the reference
/// the compiled network must agree with.
fn reference_output(
    substrate: &Substrate,
    mapping: &WeightMapping,
    cppn: &mut impl FnMut([f64; 4]) -> f64,
    inputs: [f64; 4],
) -> f64 {
    let layers = substrate.layers();
    let mut values: Vec<Vec<f64>> = vec![substrate
        .input_channels()
        .iter()
        .map(|&c| inputs[c])
        .collect()];
    for layer in &layers[1..] {
        let mut out = Vec::new();
        for dst in &layer.neurons {
            let mut sum = 0.0;
            for &s in &layer.sources {
                for (k, src) in layers[s].neurons.iter().enumerate() {
                    if let Some(w) = mapping.weight(cppn([src.x, src.y, dst.x, dst.y])) {
                        sum += w * values[s][k];
                    }
                }
            }
            let z = sum + mapping.bias(cppn([dst.x, dst.y, 0.0, 0.0]));
            out.push(if z > 0.0 { z } else { 0.0 });
        }
        values.push(out);
    }
    values.last().unwrap()[0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_compiled_network_matches_a_dense_reference(
        coefficients in prop::array::uniform5(-2.0f64..2.0),
        inputs in prop::collection::vec((0.0f64..20.0, 0.0f64..8.0, 0.0f64..8.0, prop::sample::select(vec![0.0, 1.0, 3.0])), 1..8),
    ) {
        let c = coefficients;
        let mut cppn = move |q: [f64; 4]| {
            (c[0] * q[0] + c[1] * q[1] - c[2] * q[2] + c[3] * q[3]).sin() * 1.2 + c[4] * 0.3
        };
        let mapping = WeightMapping::paper();
        for substrate in [Substrate::paper(), Substrate::paper_code()] {
            let net = SubstrateNetwork::build(&substrate, &mapping, &mut cppn);
            let c = net.complexity();
            prop_assert!(c.active_links <= c.links && c.links <= substrate.candidate_link_count());
            prop_assert!(c.hidden_neurons <= substrate.hidden_neuron_count());
            let mut values = net.scratch();
            for &(x, y, z, m) in &inputs {
                let got = net.activate([x, y, z, m], &mut values);
                let expected = reference_output(&substrate, &mapping, &mut cppn, [x, y, z, m]);
                prop_assert!((got - expected).abs() <= 1e-9 * expected.abs().max(1.0), "{} vs {}", got, expected);
            }
            let offsets = net.phase_offsets(&lattice(), TAU);
            prop_assert!(offsets.iter().all(|o| o.is_finite() && (0.0..=TAU).contains(o)));
            // The blocked evaluation agrees with the per-cell one, bit for bit.
            for (cell, offset) in lattice().inputs().zip(&offsets) {
                let single = net.activate(cell, &mut values).min(TAU);
                prop_assert_eq!(single.to_bits(), offset.to_bits());
            }
            let again = SubstrateNetwork::build(&substrate, &mapping, &mut cppn).phase_offsets(&lattice(), TAU);
            prop_assert_eq!(offsets.iter().map(|o| o.to_bits()).collect::<Vec<_>>(), again.iter().map(|o| o.to_bits()).collect::<Vec<_>>());
        }
    }
}

#[test]
fn the_guide_settings_example_parses() {
    let guide = include_str!("../../../docs/guide/neat.md");
    let start = guide
        .find("offset_bound = 6.283185307179586")
        .expect("the guide's configuration chapter has the HyperNEAT settings example");
    let end = start + guide[start..].find("```").unwrap();
    let settings: HyperNeatSettings = toml::from_str(&guide[start..end]).unwrap();
    settings.validate(&NeatConfig::paper().genome).unwrap();
    assert_eq!(settings.substrate.input_channels(), &[0, 3]);
    assert_eq!(settings.substrate.candidate_link_count(), 2);
}

/// A CPPN genome by hand: output = identity(Σ wᵢ·qᵢ + bias) over the four query coordinates.
fn linear_cppn(weights: [f64; 4], bias: f64) -> Genome {
    Genome::one_node(1, Activation::Identity, bias, 1.0, weights)
}

#[test]
fn a_cppn_genome_decodes_like_the_same_function() {
    // w = 0.5·y_dst − 0.25·x_src + 0.1·x_dst; bias queries (x, y, 0, 0) give −0.25·x + 0.1.
    let genome = linear_cppn([-0.25, 0.0, 0.1, 0.5], 0.1);
    let settings = HyperNeatSettings::paper();
    let lattice = lattice();
    let from_genome = hyperneat::phase_offsets(&genome, &settings, &lattice).unwrap();
    let mut same = |q: [f64; 4]| -0.25 * q[0] + 0.1 * q[2] + 0.5 * q[3] + 0.1;
    let from_fn = phase_offsets_with(&mut same, &settings, &lattice);
    let bits = |v: &[f64]| v.iter().map(|o| o.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&from_genome), bits(&from_fn));
    assert!(
        from_genome.iter().any(|&o| o > 0.0),
        "a non-trivial controller"
    );
    let c = hyperneat::complexity(&genome, &settings).unwrap();
    assert_eq!(c, settings.network(&mut same).complexity());
    assert!(c.links > 0 && c.links <= 124 && c.hidden_neurons <= 13);
}

#[test]
fn a_malformed_cppn_genome_is_an_error_not_a_panic() {
    let mut genome = linear_cppn([1.0; 4], 0.0);
    genome.connections.insert(ConnectionGene {
        key: (-1, 7),
        weight: 1.0,
        enabled: true,
    });
    let err = hyperneat::phase_offsets(&genome, &HyperNeatSettings::paper(), &lattice());
    assert!(err.is_err());
}

#[test]
fn initial_paper_cppns_decode_to_finite_offsets() {
    let config = NeatConfig::paper();
    let settings = HyperNeatSettings::paper();
    let mut rng = generation_rng(11, 0);
    let mut counter = NodeKeyCounter::new();
    for key in 1..=20 {
        let genome = Genome::new_initial(key, &config.genome, &mut counter, &mut rng);
        let offsets = hyperneat::phase_offsets(&genome, &settings, &lattice()).unwrap();
        assert_eq!(offsets.len(), 1280);
        assert!(offsets
            .iter()
            .all(|o| o.is_finite() && (0.0..=TAU).contains(o)));
    }
}

#[test]
fn the_paper_code_decoding_reproduces_its_dead_generation_zero() {
    // The paper's HyperNEAT config keeps feed_forward = False: every initial CPPN has the output
    // self-loop, neat-python's feed-forward network never computes it, every query returns 0, so
    // no link is expressed, every bias is 0 and the controller is 0 everywhere (design §9.1).
    // The paper's file is the paper preset with feed_forward = False (checked against the file
    // in hyperneat_algorithm.rs).
    let mut config = hyperneat::paper_config();
    config.genome.feed_forward = false;
    let settings = HyperNeatSettings::paper_code();
    settings.validate(&config.genome).unwrap();
    assert!(HyperNeatSettings::paper().validate(&config.genome).is_err());
    let mut rng = generation_rng(5, 0);
    let mut counter = NodeKeyCounter::new();
    for key in 1..=5 {
        let genome = Genome::new_initial(key, &config.genome, &mut counter, &mut rng);
        let offsets = hyperneat::phase_offsets(&genome, &settings, &lattice()).unwrap();
        assert!(offsets.iter().all(|&o| o == 0.0));
        let c = hyperneat::complexity(&genome, &settings).unwrap();
        assert_eq!(c.links, 0);
    }
}
