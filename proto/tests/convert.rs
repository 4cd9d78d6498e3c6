//! The conversions between `bha.v1` messages and the domain types: lossless round trips for
//! every genome kind, contexts and outcomes, and incoming messages validated with errors that
//! name the field.

use bha_eval::{
    mean_fitness, ControllerSpec, EvalContext, MorphologyOutcome, TaskGenome, TaskOutcome, Timings,
};
use bha_evo::{Activation, Aggregation, ConnectionGene, Evaluation, Genome, NodeGene};
use bha_proto::convert::*;
use bha_proto::v1 as pb;
use bha_proto::WireLimits;
use bha_sim::{BoundaryRegion, Morphology, SimSettings};
use proptest::prelude::*;

fn morphology() -> Morphology {
    let palette = Morphology::paper_palette();
    Morphology {
        name: "tiny".into(),
        dims: [3, 2, 2],
        voxel_size_m: 0.001,
        cells: vec![1, 3, 0, 1, 1, 3, 3, 0, 1, 1, 1, 3],
        palette,
        boundary: vec![BoundaryRegion {
            corner: [0.0, 0.0, 0.0],
            size: [0.01, 1.0, 1.0],
            dof_fixed: 63,
            force_n: [0.0; 3],
            torque_nm: [0.0; 3],
        }],
    }
}

fn simulation_context() -> EvalContext {
    EvalContext::simulation(vec![morphology()], SimSettings::paper(), ControllerSpec::Ga)
}

#[test]
fn contexts_round_trip_and_are_identified_by_content() {
    let ctx = simulation_context();
    let wire = context_to_wire(&ctx);
    assert_eq!(wire.context_id.len(), 64);
    assert_eq!(wire.context_id, context_id(&ctx));
    let back = context_from_wire(wire.clone(), &WireLimits::default()).unwrap();
    assert_eq!(back, ctx);
    assert_ne!(context_id(&EvalContext::Probe), wire.context_id);
    // The same content always has the same id; other content another.
    let mut other = morphology();
    other.cells[0] = 3;
    let ctx2 = EvalContext::simulation(vec![other], SimSettings::paper(), ControllerSpec::Ga);
    assert_ne!(context_id(&ctx2), wire.context_id);
    assert_eq!(context_id(&simulation_context()), wire.context_id);
}

#[test]
fn a_context_that_does_not_match_its_id_is_rejected() {
    let mut wire = context_to_wire(&simulation_context());
    if let Some(pb::eval_context_body::Kind::Simulation(sim)) =
        wire.body.as_mut().and_then(|b| b.kind.as_mut())
    {
        sim.morphologies[0].cells[0] = 3;
    }
    let err = context_from_wire(wire, &WireLimits::default()).unwrap_err();
    assert!(matches!(err, WireError::ContextHash { .. }), "{err}");
}

/// Re-labels a (tampered) wire context with the hash of its content, so that validation of
/// the content itself is reached.
fn rehash(mut wire: pb::EvalContext) -> pb::EvalContext {
    use prost::Message;
    wire.context_id = bha_eval::sha256_hex(&wire.body.as_ref().unwrap().encode_to_vec());
    wire
}

fn tampered(f: impl FnOnce(&mut pb::SimulationContext)) -> String {
    let mut wire = context_to_wire(&simulation_context());
    if let Some(pb::eval_context_body::Kind::Simulation(sim)) =
        wire.body.as_mut().and_then(|b| b.kind.as_mut())
    {
        f(sim);
    }
    context_from_wire(rehash(wire), &WireLimits::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn invalid_context_content_is_named() {
    assert!(tampered(|s| {
        s.morphologies[0].cells.pop();
    })
    .contains("context.morphologies[0].cells"));
    assert!(tampered(|s| s.morphologies[0].cells[0] = 7).contains("not in the palette"));
    assert!(tampered(|s| s.morphologies[0].voxel_size_m = f64::NAN).contains("voxel_size_m"));
    assert!(tampered(|s| s.morphologies[0].nx = u32::MAX).contains("nx/ny/nz"));
    assert!(tampered(|s| s.morphologies[0].boundary[0]
        .corner
        .pop()
        .map_or((), |_| ()))
    .contains("boundary[0].corner"));
    assert!(tampered(|s| s.morphologies[0].palette[0].id = 0).contains("palette[0].id"));
    assert!(tampered(|s| s.settings = None).contains("context.settings"));
    assert!(
        tampered(|s| s.settings.as_mut().unwrap().dt_frac = f64::NAN)
            .contains("context.settings.dt_frac")
    );
    assert!(tampered(|s| s.settings.as_mut().unwrap().tip = 9).contains("context.settings.tip"));
    assert!(tampered(|s| s.settings.as_mut().unwrap().horizon = None)
        .contains("context.settings.horizon"));
    assert!(tampered(|s| s.controller = None).contains("context.controller"));
    assert!(tampered(|s| {
        s.controller = Some(pb::ControllerSpec {
            kind: Some(pb::controller_spec::Kind::Neat(pb::NeatController {
                network: Some(pb::CppnNetwork { kind: 2, ticks: 0 }),
                max_abs_offset: 1.0,
            })),
        })
    })
    .contains("context.controller.neat.network.ticks"));
    assert!(tampered(|s| {
        s.controller = Some(pb::ControllerSpec {
            kind: Some(pb::controller_spec::Kind::Hyperneat(
                pb::HyperNeatController {
                    cppn: Some(pb::CppnNetwork { kind: 1, ticks: 0 }),
                    substrate: Some(pb::Substrate {
                        input_channels: vec![7],
                        layers: Vec::new(),
                        activation: 0,
                    }),
                    mapping: None,
                    offset_bound: 1.0,
                },
            )),
        })
    })
    .contains("context.controller.hyperneat.substrate"));
    assert!(tampered(|s| s.morphologies.clear()).contains("context.morphologies"));
}

#[test]
fn genomes_are_validated() {
    let limits = WireLimits {
        max_offsets: 4,
        ..WireLimits::default()
    };
    let ga = |v: Vec<f64>| pb::Genome {
        kind: Some(pb::genome::Kind::Ga(pb::GaGenome { offsets: v })),
    };
    assert_eq!(
        genome_from_wire(ga(vec![1.0, 2.0]), &limits).unwrap(),
        TaskGenome::Ga(vec![1.0, 2.0])
    );
    let err = genome_from_wire(ga(vec![1.0, f64::NAN]), &limits).unwrap_err();
    assert!(err.to_string().contains("genome.ga.offsets[1]"), "{err}");
    let err = genome_from_wire(ga(vec![0.0; 5]), &limits).unwrap_err();
    assert!(err.to_string().contains("limit of 4"), "{err}");
    let err = genome_from_wire(pb::Genome { kind: None }, &limits).unwrap_err();
    assert!(err.to_string().contains("no genome kind"), "{err}");
    assert!(check_genome(&TaskGenome::Ga(vec![0.0; 5]), &limits).is_err());
    let hyperneat = |cppn| pb::Genome {
        kind: Some(pb::genome::Kind::Hyperneat(pb::HyperNeatGenome {
            cppn,
            substrate_id: "ab".repeat(32),
        })),
    };
    let err = genome_from_wire(hyperneat(None), &limits).unwrap_err();
    assert!(err.to_string().contains("genome.hyperneat.cppn"), "{err}");
    let bad_node = pb::CppnGenome {
        key: 1,
        nodes: vec![pb::NodeGene {
            key: 0,
            bias: f64::INFINITY,
            response: 1.0,
            activation: "sin".into(),
            aggregation: "sum".into(),
        }],
        connections: Vec::new(),
    };
    let err = genome_from_wire(hyperneat(Some(bad_node.clone())), &limits).unwrap_err();
    assert!(
        err.to_string()
            .contains("genome.hyperneat.cppn.nodes[0].bias"),
        "{err}"
    );
    let mut no_id = hyperneat(Some(bad_node));
    if let Some(pb::genome::Kind::Hyperneat(h)) = no_id.kind.as_mut() {
        h.substrate_id = "paper".into();
    }
    let err = genome_from_wire(no_id, &limits).unwrap_err();
    assert!(
        err.to_string().contains("genome.hyperneat.substrate_id"),
        "{err}"
    );
}

fn evaluated(values: &[f64], fitness: Option<f64>, failure: &str) -> pb::Evaluated {
    pb::Evaluated {
        morphologies: values
            .iter()
            .map(|&v| pb::MorphologyResult {
                tip_dz_voxels: v,
                diverged: false,
                steps: 10,
                nan_outputs: 0,
            })
            .collect(),
        fitness_voxels: fitness,
        failure: failure.into(),
    }
}

#[test]
fn results_are_checked_against_the_context() {
    let ok = outcome_from_wire(evaluated(&[0.1, 0.3], Some((0.1 + 0.3) / 2.0), ""), None, 2);
    assert_eq!(
        ok.unwrap().evaluation,
        Evaluation::Fitness((0.1 + 0.3) / 2.0)
    );
    let bad = |e: pb::Evaluated, n: usize| outcome_from_wire(e, None, n).unwrap_err().to_string();
    assert!(bad(evaluated(&[0.1], Some(0.1), ""), 2).contains("2 morphologies"));
    assert!(bad(evaluated(&[0.1, 0.3], Some(0.25), ""), 2).contains("not the mean"));
    assert!(bad(evaluated(&[0.1, f64::NAN], Some(f64::NAN), ""), 2).contains("finite"));
    assert!(bad(evaluated(&[], None, ""), 0).contains("neither"));
    assert!(bad(evaluated(&[], Some(1.0), "x"), 0).contains("both"));
    let failed = outcome_from_wire(evaluated(&[0.1], None, "diverged"), None, 2).unwrap();
    assert_eq!(
        failed.evaluation,
        Evaluation::Failed {
            reason: "diverged".into()
        }
    );
    assert!(bad(evaluated(&[0.0; 3], None, "x"), 2).contains("3 entries"));
}

proptest! {
    /// Wire round trips are lossless, bit for bit.
    #[test]
    fn ga_genomes_round_trip(offsets in prop::collection::vec(-10.0f64..10.0, 0..64)) {
        let g = TaskGenome::Ga(offsets);
        let back = genome_from_wire(genome_to_wire(&g), &WireLimits::default()).unwrap();
        prop_assert_eq!(back, g);
    }

    #[test]
    fn outcomes_round_trip(values in prop::collection::vec(-1.0f64..1.0, 1..9), decode_us in 0u64..1000) {
        let morphologies: Vec<MorphologyOutcome> = values.iter().map(|&v| MorphologyOutcome { tip_dz_voxels: v, diverged: false, steps: 3, nan_outputs: 0 }).collect();
        let outcome = TaskOutcome {
            evaluation: Evaluation::Fitness(mean_fitness(&morphologies)),
            morphologies,
            timings: Timings { decode_us, simulate_us: 7 },
        };
        let wire = outcome_to_wire(9, &outcome);
        prop_assert_eq!(wire.task_id, 9);
        let Some(pb::task_result::Outcome::Evaluated(e)) = wire.outcome else { panic!("evaluated") };
        let back = outcome_from_wire(e, wire.timings, values.len()).unwrap();
        prop_assert_eq!(back, outcome);
    }
}

/// A CPPN genome of `nodes` node genes (keys 0..nodes) and connections between pins −4..−1 and
/// the nodes, each with its own activation, aggregation and finite attributes.
fn cppn_strategy() -> impl Strategy<Value = Genome> {
    let node = (
        0..Activation::ALL.len(),
        0..Aggregation::ALL.len(),
        -5.0f64..5.0,
        -5.0f64..5.0,
    );
    (
        0u64..1_000_000,
        prop::collection::vec(node, 1..8),
        prop::collection::vec((-4i64..8, 0i64..8, -5.0f64..5.0, any::<bool>()), 0..24),
    )
        .prop_map(|(key, nodes, links)| {
            let mut g = Genome::empty(key);
            let n = nodes.len() as i64;
            for (k, (a, agg, bias, response)) in nodes.into_iter().enumerate() {
                g.nodes.insert(NodeGene {
                    key: k as i64,
                    bias,
                    response,
                    activation: Activation::ALL[a],
                    aggregation: Aggregation::ALL[agg],
                });
            }
            for (i, o, weight, enabled) in links {
                let key = (i.min(n - 1), o % n);
                if g.connections.iter().all(|c| c.key != key) {
                    g.connections.insert(ConnectionGene {
                        key,
                        weight,
                        enabled,
                    });
                }
            }
            g
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// NEAT genomes cross the wire unchanged, gene order and every attribute bit included.
    #[test]
    fn neat_genomes_round_trip(g in cppn_strategy()) {
        let genome = TaskGenome::Neat(g);
        let wire = genome_to_wire(&genome);
        check_genome(&genome, &WireLimits::default()).unwrap();
        let back = genome_from_wire(wire, &WireLimits::default()).unwrap();
        prop_assert_eq!(back, genome);
    }

    /// HyperNEAT genomes keep their CPPN and the substrate id they name.
    #[test]
    fn hyperneat_genomes_round_trip(g in cppn_strategy(), id in "[0-9a-f]{64}") {
        let genome = TaskGenome::HyperNeat { cppn: g, substrate: id };
        let back = genome_from_wire(genome_to_wire(&genome), &WireLimits::default()).unwrap();
        prop_assert_eq!(back, genome);
    }
}

#[test]
fn timed_probes_round_trip_and_an_untimed_probe_keeps_its_id() {
    use prost::Message;
    let limits = WireLimits::default();
    let timed = EvalContext::TimedProbe { wait_us: 5_000 };
    let wire = context_to_wire(&timed);
    assert_eq!(context_from_wire(wire.clone(), &limits).unwrap(), timed);
    assert_ne!(wire.context_id, context_id(&EvalContext::Probe));
    // A wait of 0 is the plain probe, whose body still encodes as before the field existed:
    // field 2 (probe), length 0.
    let plain = context_to_wire(&EvalContext::Probe);
    assert_eq!(plain.body.as_ref().unwrap().encode_to_vec(), [0x12, 0x00]);
    assert_eq!(
        context_from_wire(plain, &limits).unwrap(),
        EvalContext::Probe
    );
    // A wait beyond the limit is refused, naming the field.
    let too_long = rehash(pb::EvalContext {
        context_id: String::new(),
        body: Some(pb::EvalContextBody {
            kind: Some(pb::eval_context_body::Kind::Probe(pb::ProbeContext {
                wait_us: MAX_PROBE_WAIT_US + 1,
            })),
        }),
    });
    let err = context_from_wire(too_long, &limits)
        .unwrap_err()
        .to_string();
    assert!(err.contains("context.probe.wait_us"), "{err}");
}
