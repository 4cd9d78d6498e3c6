//! The periodic activations the paper names as future work, `cos` and `tan`: their names, their
//! closed forms and guards, `activation_options` naming them in INI and TOML configs (read →
//! write → read keeps them), `experiments/neat-periodic.ini`, CPPN genomes with cos/tan nodes
//! evaluated by NEAT's controller and by HyperNEAT's substrate painting, and the paper's
//! configuration left without them.

use std::f64::consts::PI;
use std::path::Path;

use bha_evo::hyperneat::{HyperNeatSettings, Substrate, SubstrateNetwork, WeightMapping};
use bha_evo::{
    Activation, Aggregation, Algorithm, ConnectionGene, ControllerSettings, Genome, NeatConfig,
    NeatController, NodeGene,
};

fn close(got: f64, expected: f64) {
    assert!(
        (got - expected).abs() <= 1e-12 * expected.abs().max(1.0),
        "got {got}, expected {expected}"
    );
}

/// The paper's NEAT config with `cos tan` appended to `activation_options`.
fn periodic_config() -> NeatConfig {
    let mut c = NeatConfig::paper();
    c.genome.activation.options.extend(Activation::PERIODIC);
    c
}

fn names(c: &NeatConfig) -> Vec<&'static str> {
    c.genome
        .activation
        .options
        .iter()
        .map(|a| a.name())
        .collect()
}

/// `ini` with the line of `key` replaced by `line` (the key must be there).
fn with_line(ini: &str, key: &str, line: &str) -> String {
    let mut found = false;
    let text: Vec<String> = ini
        .lines()
        .map(|l| {
            if l.split('=').next().is_some_and(|k| k.trim() == key) {
                found = true;
                line.to_owned()
            } else {
                l.to_owned()
            }
        })
        .collect();
    assert!(found, "no {key} in the text");
    text.join("\n")
}

#[test]
fn cos_and_tan_are_named_and_outside_the_papers_set() {
    assert_eq!(Activation::PERIODIC, [Activation::Cos, Activation::Tan]);
    assert_eq!(Activation::from_name("cos"), Some(Activation::Cos));
    assert_eq!(Activation::from_name("tan"), Some(Activation::Tan));
    assert_eq!(Activation::Cos.to_string(), "cos");
    assert_eq!(Activation::Tan.to_string(), "tan");
    assert_eq!(Activation::from_name("cosine"), None);
    assert_eq!(Activation::from_name("tangent"), None);
    // The paper's 23, unchanged: its config names exactly these, in this order.
    assert_eq!(Activation::ALL.len(), 23);
    assert!(!Activation::ALL.contains(&Activation::Cos));
    assert!(!Activation::ALL.contains(&Activation::Tan));
    assert_eq!(
        NeatConfig::paper().genome.activation.options,
        Activation::ALL
    );
    let every: Vec<Activation> = Activation::every().collect();
    assert_eq!(every.len(), 25);
    for a in every {
        assert_eq!(Activation::from_name(a.name()), Some(a));
    }
    // Serde spells them as the configs do.
    assert_eq!(serde_json::to_string(&Activation::Tan).unwrap(), "\"tan\"");
    assert_eq!(
        serde_json::from_str::<Activation>("\"cos\"").unwrap(),
        Activation::Cos
    );
}

#[test]
fn cos_is_sins_scale_and_clamp() {
    assert_eq!(Activation::Cos.apply(0.0), 1.0);
    close(Activation::Cos.apply(PI / 5.0), -1.0);
    close(Activation::Cos.apply(0.3), 1.5f64.cos());
    close(Activation::Cos.apply(-0.3), 1.5f64.cos());
    // A quarter period after sin: cos(5z) = sin(5z + π/2).
    for z in [-1.1, -0.2, 0.05, 0.7, 2.3] {
        close(
            Activation::Cos.apply(z),
            Activation::Sin.apply(z + PI / 10.0),
        );
    }
    // 5z clamped to ±60, as neat-python's sin; NaN acts as +60 (Python's min(60, nan)).
    close(Activation::Cos.apply(100.0), 60.0f64.cos());
    close(Activation::Cos.apply(-100.0), 60.0f64.cos());
    close(Activation::Cos.apply(f64::INFINITY), 60.0f64.cos());
    close(Activation::Cos.apply(f64::NEG_INFINITY), 60.0f64.cos());
    close(Activation::Cos.apply(f64::NAN), 60.0f64.cos());
}

#[test]
fn tan_is_scaled_and_bounded_at_its_poles() {
    assert_eq!(Activation::Tan.apply(0.0), 0.0);
    close(Activation::Tan.apply(PI / 20.0), 1.0);
    close(Activation::Tan.apply(-PI / 20.0), -1.0);
    close(Activation::Tan.apply(0.1), 0.5f64.tan());
    // Below the bound it is the sin node over the cos node.
    for z in [-0.9, -0.25, 0.02, 0.2, 1.3] {
        let ratio = Activation::Sin.apply(z) / Activation::Cos.apply(z);
        assert!(ratio.abs() < 60.0);
        assert!((Activation::Tan.apply(z) - ratio).abs() <= 1e-12 * ratio.abs().max(1.0));
    }
    // The output is clamped to ±60 near every pole z = π/10 + kπ/5, from either side.
    for k in -4..=4 {
        let pole = PI / 10.0 + f64::from(k) * PI / 5.0;
        assert_eq!(
            Activation::Tan.apply(pole),
            60.0_f64.copysign((5.0 * pole).tan())
        );
        assert_eq!(Activation::Tan.apply(pole - 1e-9), 60.0);
        assert_eq!(Activation::Tan.apply(pole + 1e-9), -60.0);
        assert_eq!(
            Activation::Tan.apply(pole - 1e-2),
            (5.0 * (pole - 1e-2)).tan()
        );
    }
    // The double nearest π/2 makes tan ≈ 1.6e16 unclamped; the node gives 60.
    assert!((PI / 2.0).tan() > 1e16);
    assert_eq!(Activation::Tan.apply(PI / 10.0), 60.0);
    // 5z clamped to ±60 first: ±∞ and NaN give finite values (tan(±∞) would be NaN).
    close(Activation::Tan.apply(100.0), 60.0f64.tan());
    close(Activation::Tan.apply(-100.0), (-60.0f64).tan());
    close(Activation::Tan.apply(f64::INFINITY), 60.0f64.tan());
    close(Activation::Tan.apply(f64::NEG_INFINITY), (-60.0f64).tan());
    close(Activation::Tan.apply(f64::NAN), 60.0f64.tan());
    // Never non-finite, never beyond the bound, over a dense sweep across many poles.
    for i in -200_000..=200_000 {
        let v = Activation::Tan.apply(f64::from(i) * 1.3e-4);
        assert!(v.is_finite() && v.abs() <= 60.0, "tan node at {i}: {v}");
    }
    for z in [f64::MAX, f64::MIN, f64::MIN_POSITIVE, -0.0, 1e300] {
        assert!(Activation::Tan.apply(z).is_finite());
    }
}

#[test]
fn apply_affine_agrees_with_apply_for_cos_and_tan() {
    let sums = [-3.0, -0.5, 0.0, 0.17, 1.0, 40.0];
    for a in Activation::PERIODIC {
        let mut out = [0.0; 6];
        a.apply_affine(0.25, 1.5, &sums, &mut out);
        for (o, s) in out.iter().zip(sums) {
            assert_eq!(o.to_bits(), a.apply(0.25 + 1.5 * s).to_bits());
        }
    }
}

#[test]
fn activation_options_with_cos_and_tan_round_trip_through_ini() {
    let c = periodic_config();
    let ini = c.to_neat_python_ini();
    let line = ini
        .lines()
        .find(|l| l.starts_with("activation_options"))
        .expect("an activation_options line");
    assert!(line.ends_with("tanh softplus cos tan"), "{line}");
    let back = NeatConfig::from_neat_python_ini(&ini).unwrap();
    assert_eq!(back, c);
    assert_eq!(back.to_neat_python_ini(), ini);
    assert_eq!(
        NeatConfig::from_neat_python_ini(&back.to_neat_python_ini()).unwrap(),
        c
    );

    // Written by hand as neat-python spells the key: space-separated names.
    let hand = with_line(
        &NeatConfig::paper().to_neat_python_ini(),
        "activation_options",
        "activation_options      = cos  tan sin",
    );
    let read = NeatConfig::from_neat_python_ini(&hand).unwrap();
    assert_eq!(names(&read), ["cos", "tan", "sin"]);
    let again = NeatConfig::from_neat_python_ini(&read.to_neat_python_ini()).unwrap();
    assert_eq!(again, read);

    // A default of one of them is kept too.
    let with_default = with_line(&hand, "activation_default", "activation_default = tan");
    let read = NeatConfig::from_neat_python_ini(&with_default).unwrap();
    assert_eq!(read.genome.activation.default, Some(Activation::Tan));
    let again = NeatConfig::from_neat_python_ini(&read.to_neat_python_ini()).unwrap();
    assert_eq!(again.genome.activation.default, Some(Activation::Tan));
    assert_eq!(again, read);
}

#[test]
fn activation_options_with_cos_and_tan_round_trip_through_toml() {
    let c = periodic_config();
    let toml = c.to_toml();
    let back = NeatConfig::from_toml(&toml).unwrap();
    assert_eq!(back, c);
    assert_eq!(back.to_toml(), toml);
    assert_eq!(NeatConfig::from_toml(&back.to_toml()).unwrap(), c);

    // Both TOML spellings: a string of space-separated names, and an array.
    let line = toml
        .lines()
        .find(|l| l.starts_with("activation_options"))
        .expect("an activation_options line")
        .to_owned();
    for spelling in [
        "activation_options = \"cos tan\"",
        "activation_options = [\"cos\", \"tan\"]",
    ] {
        let text = toml.replace(&line, spelling);
        let read = NeatConfig::from_toml(&text).unwrap();
        assert_eq!(names(&read), ["cos", "tan"], "{spelling}");
        assert_eq!(NeatConfig::from_toml(&read.to_toml()).unwrap(), read);
        // And across formats: TOML → INI → config.
        let ini = NeatConfig::from_neat_python_ini(&read.to_neat_python_ini()).unwrap();
        assert_eq!(ini, read);
    }
}

#[test]
fn the_periodic_experiment_config_is_the_papers_plus_cos_and_tan() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/neat-periodic.ini");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let c = NeatConfig::from_neat_python_ini(&text).unwrap();
    assert_eq!(c, periodic_config());
    let mut without = c.clone();
    without.genome.activation.options.truncate(23);
    assert_eq!(without, NeatConfig::paper());
}

/// One output node (key 0) fed by the four CPPN inputs with `weights`.
fn one_node_cppn(activation: Activation, bias: f64, response: f64, weights: [f64; 4]) -> Genome {
    Genome::one_node(1, activation, bias, response, weights)
}

#[test]
fn a_neat_cppn_with_a_cos_or_tan_node_evaluates_to_the_closed_form() {
    let settings = ControllerSettings::paper();
    let (bias, response, w) = (0.1, 0.5, [0.3, -0.2, 0.05, 1.0]);
    for input in [
        [0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 3.0, 1.0],
        [-4.0, 0.5, 2.0, 3.0],
    ] {
        let sum: f64 = w.iter().zip(input).map(|(w, x)| w * x).sum();
        let z = bias + response * sum;
        let mut cos = NeatController::compile(
            &one_node_cppn(Activation::Cos, bias, response, w),
            &settings,
        )
        .unwrap();
        close(cos.query_raw(input), (5.0 * z).cos());
        let mut tan = NeatController::compile(
            &one_node_cppn(Activation::Tan, bias, response, w),
            &settings,
        )
        .unwrap();
        let expected = (5.0 * z).tan();
        assert!(expected.abs() < 60.0);
        close(tan.query_raw(input), expected);
    }
    // A hidden tan node at its pole feeding a cos output: finite, and the closed form of the
    // clamped value. Input x = 1 with weight π/10 puts the tan node on the pole 5z = π/2.
    let mut g = one_node_cppn(Activation::Cos, 0.0, 1.0, [0.0; 4]);
    g.nodes.insert(NodeGene {
        key: 1,
        bias: 0.0,
        response: 1.0,
        activation: Activation::Tan,
        aggregation: Aggregation::Sum,
    });
    g.connections.insert(ConnectionGene {
        key: (-1, 1),
        weight: PI / 10.0,
        enabled: true,
    });
    g.connections.insert(ConnectionGene {
        key: (1, 0),
        weight: 0.01,
        enabled: true,
    });
    let mut net = NeatController::compile(&g, &settings).unwrap();
    let out = net.query_raw([1.0, 0.0, 0.0, 0.0]);
    close(out, (5.0 * 0.01 * 60.0f64).cos());
    // The phase offset (clamped to ±2π) is the same value here.
    close(net.query([1.0, 0.0, 0.0, 0.0]), out);
}

#[test]
fn hyperneats_substrate_is_painted_by_a_periodic_cppn() {
    // A CPPN genome whose only node is tan of x_src + y_dst (with HyperNEAT's paper settings):
    // every substrate link and bias is the mapped value of that closed form, and with the
    // weight placed on tan's pole the substrate still decodes to finite offsets.
    let settings = HyperNeatSettings::paper();
    for (activation, w) in [
        (Activation::Cos, 0.7),
        (Activation::Tan, 0.7),
        (Activation::Tan, PI / 10.0),
    ] {
        let genome = one_node_cppn(activation, 0.0, 1.0, [w, 0.0, 0.0, w]);
        let decoded = settings.decode(&genome).unwrap();
        let mut cppn = |q: [f64; 4]| activation.apply(w * q[0] + w * q[3]);
        let by_hand =
            SubstrateNetwork::build(&Substrate::paper(), &WeightMapping::paper(), &mut cppn);
        assert_eq!(format!("{decoded:?}"), format!("{by_hand:?}"));
        let lattice = bha_evo::Lattice {
            dims: [4, 2, 2],
            materials: (0..16).map(|i| [0u8, 1, 3][i % 3]).collect(),
        };
        let offsets = bha_evo::hyperneat::phase_offsets(&genome, &settings, &lattice).unwrap();
        assert_eq!(offsets.len(), 16);
        assert!(offsets.iter().all(|o| o.is_finite()));
    }
}

#[test]
fn neat_and_hyperneat_draw_node_functions_only_from_activation_options() {
    // A config naming only cos and tan gives only cos and tan nodes, through 5 generations of
    // mutation, for NEAT and for HyperNEAT (the same algorithm over CPPN genomes).
    for config in [NeatConfig::paper(), bha_evo::hyperneat::paper_config()] {
        let mut c = config;
        c.genome.activation.options = Activation::PERIODIC.to_vec();
        c.pop_size = 20;
        let mut neat = bha_evo::Neat::new(c, 7).unwrap();
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..5 {
            let evals: Vec<_> = neat
                .population()
                .iter()
                .map(|g| {
                    for n in g.nodes.iter() {
                        seen.insert(n.activation);
                    }
                    bha_evo::Evaluation::Fitness(g.nodes.len() as f64)
                })
                .collect();
            neat.tell(&evals).unwrap();
        }
        assert!(
            seen.iter().all(|a| Activation::PERIODIC.contains(a)),
            "{seen:?}"
        );
        assert_eq!(seen.len(), 2, "both drawn: {seen:?}");
    }
}
