//! Criterion benches of the NEAT hot paths: CPPN queries, controller decoding, and one NEAT
//! generation of machinery (tell) on XOR.

use std::hint::black_box;

use bha_evo::activation::{Activation, Aggregation};
use bha_evo::controller::{ControllerSettings, NeatController};
use bha_evo::genome::{ConnectionGene, Genome, NodeGene};
use bha_evo::neat::Neat;
use bha_evo::network::{BatchBuffer, FeedForwardMode, FeedForwardNetwork};
use bha_evo::xor::xor_fitness;
use bha_evo::{Algorithm, Evaluation, Lattice, NeatConfig};
use criterion::{criterion_group, criterion_main, Criterion};

/// 4 inputs, 2 hidden nodes (sin, gauss), a tanh output; every input feeds every node.
fn cppn() -> Genome {
    let mut g = Genome::empty(1);
    for (key, activation) in [
        (0, Activation::Tanh),
        (1, Activation::Sin),
        (2, Activation::Gauss),
    ] {
        g.nodes.insert(NodeGene {
            key,
            bias: 0.1 * key as f64,
            response: 1.0,
            activation,
            aggregation: Aggregation::Sum,
        });
    }
    for target in [1, 2, 0] {
        for source in [-1, -2, -3, -4] {
            g.connections.insert(ConnectionGene {
                key: (source, target),
                weight: 0.3 * (source + target) as f64,
                enabled: true,
            });
        }
    }
    for source in [1, 2] {
        g.connections.insert(ConnectionGene {
            key: (source, 0),
            weight: 0.9,
            enabled: true,
        });
    }
    g
}

fn lattice() -> Lattice {
    Lattice {
        dims: [20, 8, 8],
        materials: (0..1280).map(|i| [0u8, 1, 3][i % 3]).collect(),
    }
}

fn benches(c: &mut Criterion) {
    let genome = cppn();
    let lattice = lattice();
    let inputs: Vec<[f64; 4]> = lattice.inputs().collect();
    let mut net = FeedForwardNetwork::compile(&genome, 4, 1, FeedForwardMode::Correct).unwrap();
    c.bench_function("cppn_1280_queries", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for i in &inputs {
                s += net.activate(black_box(i))[0];
            }
            s
        })
    });
    let mut batch = BatchBuffer::new();
    c.bench_function("cppn_1280_queries_batch", |b| {
        b.iter(|| {
            net.activate_batch(black_box(&inputs).iter(), &mut batch);
            net.batch_output(&batch, 0)[0]
        })
    });
    let settings = ControllerSettings::paper();
    c.bench_function("decode_controller_1280", |b| {
        b.iter(|| {
            NeatController::compile(black_box(&genome), &settings)
                .unwrap()
                .phase_offsets(&lattice)
        })
    });
    // One generation of NEAT machinery on XOR, from a state 30 generations in.
    let mut neat = Neat::new(NeatConfig::xor_standard(), 1).unwrap();
    for _ in 0..30 {
        let evals: Vec<Evaluation> = neat.population().iter().map(xor_fitness).collect();
        neat.tell(&evals).unwrap();
    }
    let evals: Vec<Evaluation> = neat.population().iter().map(xor_fitness).collect();
    c.bench_function("neat_xor_tell_150", |b| {
        b.iter_batched(
            || neat.clone(),
            |mut n| n.tell(&evals).unwrap(),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(neat_benches, benches);
criterion_main!(neat_benches);
