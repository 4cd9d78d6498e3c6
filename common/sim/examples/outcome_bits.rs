//! Every outcome of a fixed set of runs, printed in full (`{:?}` gives each `f64` in its
//! shortest round-trip form, so equal text means equal bits): the paper's three catheters and
//! the built-in bender, both profiles, random phase fields, single runs and every batch path this
//! CPU runs. Diff its output before and after an engine change to see that no bit moved. Usage:
//! `cargo run --release -p bha-sim --example outcome_bits -- [FIELDS]` (default 8 fields per
//! morphology and profile; the catheters are the paper's data, `BHA_PAPER_DATA` or `../shared`).

use bha_sim::formats::paper_json;
use bha_sim::{builtin, BatchPath, Morphology, SimSettings, World};

/// A random phase field: offsets in [−2π, 2π) from a seed.
fn field(cells: usize, seed: u64) -> Vec<f64> {
    bha_sim::builtin::seeded_field(cells, seed, std::f64::consts::TAU)
}

fn morphologies() -> Vec<Morphology> {
    let mut out = vec![builtin::builtin("bender").expect("built in")];
    if let Ok(data) = bha_paper_data::for_workspace() {
        for n in 1..=3 {
            let Ok(path) = data.path(&format!("morphologies/catheter_{n}.json")) else {
                continue;
            };
            let text = std::fs::read_to_string(&path).expect("readable");
            out.push(paper_json::parse(&text).expect("a paper morphology"));
        }
    }
    out
}

fn main() {
    let fields: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(8);
    for morphology in morphologies() {
        for settings in [SimSettings::paper(), SimSettings::physical()] {
            let world = World::new(&morphology, &settings).expect("valid world");
            let phases: Vec<Vec<f64>> = (0..fields)
                .map(|seed| field(world.cell_count(), seed))
                .collect();
            let refs: Vec<&[f64]> = phases.iter().map(Vec::as_slice).collect();
            let tag = format!("{} {}", morphology.name, settings.profile);
            for (i, f) in refs.iter().enumerate() {
                println!("{tag} single {i}: {:?}", world.run(f).expect("runs"));
            }
            for path in BatchPath::available() {
                for (i, out) in world.run_batch_on(path, &refs).into_iter().enumerate() {
                    println!("{tag} {} {i}: {:?}", path.name(), out.expect("runs"));
                }
            }
        }
    }
}
