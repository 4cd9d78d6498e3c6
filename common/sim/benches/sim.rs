//! One paper-profile simulation of each catheter, one thread (issue 2, point 5).
//!
//! `World::run` is the per-evaluation cost (the topology is prepared once per morphology);
//! `simulate` includes the preparation.

use std::path::Path;

use bha_sim::formats::paper_json;
use bha_sim::{simulate, SimSettings, World};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn catheters(c: &mut Criterion) {
    let settings = SimSettings::paper();
    for name in ["catheter_1", "catheter_2", "catheter_3"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/morphologies")
            .join(format!("{name}.json"));
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let morphology = paper_json::parse(&text).expect("a paper morphology");
        // A non-uniform field, like an evolved controller.
        let phases: Vec<f64> = (0..morphology.cell_count())
            .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 * 4.0 - 2.0)
            .collect();
        let world = World::new(&morphology, &settings).expect("valid world");
        c.bench_function(&format!("{name}/world_run"), |b| {
            b.iter(|| world.run(black_box(&phases)).expect("runs"))
        });
        c.bench_function(&format!("{name}/simulate"), |b| {
            b.iter(|| {
                simulate(black_box(&morphology), black_box(&phases), &settings).expect("runs")
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = catheters
}
criterion_main!(benches);
