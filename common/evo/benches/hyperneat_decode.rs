//! Decoding one HyperNEAT controller: building the paper's substrate network from a CPPN
//! (138 queries) and querying it for the 1280 cells of a 20 × 8 × 8 lattice.

use std::hint::black_box;

use bha_evo::hyperneat::{phase_offsets_with, HyperNeatSettings};
use bha_evo::Lattice;
use criterion::{criterion_group, criterion_main, Criterion};

/// A smooth CPPN that expresses roughly half of the candidate links.
fn cppn(q: [f64; 4]) -> f64 {
    (0.9 * q[0] - 0.7 * q[1] + 0.5 * q[2] + 0.3 * q[3]).sin() * 0.8 + 0.1
}

fn decode(c: &mut Criterion) {
    let settings = HyperNeatSettings::paper();
    let lattice = Lattice {
        dims: [20, 8, 8],
        materials: (0..1280).map(|i| [0u8, 1, 3][i % 3]).collect(),
    };
    c.bench_function("hyperneat_controller_1280_cells", |b| {
        b.iter(|| phase_offsets_with(&mut cppn, black_box(&settings), black_box(&lattice)))
    });
}

criterion_group!(benches, decode);
criterion_main!(benches);
