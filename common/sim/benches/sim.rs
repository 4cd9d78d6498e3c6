//! One paper-profile simulation of each catheter, one thread (issue 2, point 5). Without the
//! paper's data (`BHA_PAPER_DATA` or `../shared`, see README, The paper's data) the built-in
//! morphologies are timed instead.
//!
//! `World::run` is the per-evaluation cost (the topology is prepared once per morphology);
//! `simulate` includes the preparation.

use bha_sim::formats::paper_json;
use bha_sim::{builtin, simulate, Morphology, SimSettings, World};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

/// The paper's three catheters, or the built-in morphologies when the data is absent.
fn morphologies() -> Vec<(String, Morphology)> {
    let catheters = bha_paper_data::for_workspace().and_then(|data| {
        bha_paper_data::MORPHOLOGIES
            .iter()
            .map(|f| data.path(f))
            .collect::<Result<Vec<_>, _>>()
    });
    match catheters {
        Ok(paths) => paths
            .iter()
            .map(|path| {
                let text = std::fs::read_to_string(path)
                    .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
                let name = path.file_stem().unwrap().to_string_lossy().into_owned();
                (name, paper_json::parse(&text).expect("a paper morphology"))
            })
            .collect(),
        Err(missing) => {
            eprintln!(
                "the paper's data: {missing}; {}: timing the built-in morphologies",
                bha_paper_data::SEE
            );
            builtin::BUILTINS
                .iter()
                .map(|b| (b.name.to_owned(), b.build()))
                .collect()
        }
    }
}

fn catheters(c: &mut Criterion) {
    let settings = SimSettings::paper();
    for (name, morphology) in morphologies() {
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
