//! Decoding one HyperNEAT controller: building the paper's substrate network from a CPPN
//! (138 queries) and querying it for the 1280 cells of a 20 × 8 × 8 lattice.

use std::hint::black_box;

use bha_evo::hyperneat::{self, phase_offsets_with, HyperNeatSettings};
use bha_evo::{generation_rng, Genome, Lattice, NeatConfig, NodeKeyCounter};
use criterion::{criterion_group, criterion_main, Criterion};

/// A smooth CPPN that expresses most of the candidate links.
fn cppn(q: [f64; 4]) -> f64 {
    (0.9 * q[0] - 0.7 * q[1] + 0.5 * q[2] + 0.3 * q[3]).sin() * 0.8 + 0.1
}

fn lattice() -> Lattice {
    Lattice {
        dims: [20, 8, 8],
        materials: (0..1280).map(|i| [0u8, 1, 3][i % 3]).collect(),
    }
}

fn decode(c: &mut Criterion) {
    let settings = HyperNeatSettings::paper();
    let lattice = lattice();
    c.bench_function("hyperneat_controller_1280_cells_fn_cppn", |b| {
        b.iter(|| phase_offsets_with(&mut cppn, black_box(&settings), black_box(&lattice)))
    });
    // An initial CPPN genome of the paper's config: compiling it is part of the cost.
    let config = NeatConfig::paper();
    let genome = Genome::new_initial(
        1,
        &config.genome,
        &mut NodeKeyCounter::new(),
        &mut generation_rng(1, 0),
    );
    c.bench_function("hyperneat_controller_1280_cells_genome", |b| {
        b.iter(|| hyperneat::phase_offsets(black_box(&genome), &settings, &lattice).unwrap())
    });
}

criterion_group!(benches, decode);
criterion_main!(benches);
