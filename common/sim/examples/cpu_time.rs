//! CPU time per paper-profile simulation of each catheter (thread CPU time, not wall time, so
//! that a loaded machine does not inflate the figure). Usage:
//! `cargo run --release -p bha-sim --example cpu_time -- [REPEATS] [--batch[=PATH]] [--physical] [--uniform] [catheter_N | builtin:NAME | FILE.json ...]`
//! (all three catheters when none is named; the catheters are the paper's data, found at
//! `BHA_PAPER_DATA` or `../shared`, see README, The paper's data). With `--batch` the
//! simulations run `World::batch_lanes()` at a time through this CPU's default batch path, with
//! `--batch=PATH` through the named one (`baseline`, `avx2`, `avx512`), each lane with its own
//! field, and the figure is per simulation (batch time / lanes). The fields are a scrambled
//! pattern (neighbours out of phase: the beam hardly bends), or with `--uniform` those of
//! `bha-server bench sim`: φ = 0 plus l/100 on lane l (the beam bends as one).

use bha_sim::formats::paper_json;
use bha_sim::{builtin, BatchPath, Morphology, SimSettings, World};

/// The morphology called `name`: `builtin:NAME`, `catheter_N` of the paper's data, or a paper
/// JSON file (`PATH.json`).
fn morphology(name: &str) -> Result<Morphology, String> {
    if let Some(b) = name.strip_prefix(builtin::SPEC_PREFIX) {
        return builtin::builtin(b).map_err(|e| e.to_string());
    }
    let path = if name.ends_with(".json") {
        std::path::PathBuf::from(name)
    } else {
        let file = format!("morphologies/{name}.json");
        bha_paper_data::for_workspace()
            .and_then(|data| data.path(&file))
            .map_err(|missing| format!("{missing}; {}", bha_paper_data::SEE))?
    };
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    paper_json::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// This thread's CPU time in ns (Linux `/proc/thread-self/schedstat`), if available.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn main() {
    let repeats: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(50);
    let mut names: Vec<String> = std::env::args().skip(2).collect();
    // `--batch` runs the default path, `--batch=PATH` the named one (baseline, avx2, avx512).
    let batch = names
        .iter()
        .find_map(|a| match a.strip_prefix("--batch") {
            Some("") => Some(Ok(BatchPath::default_for_cpu())),
            Some(name) => Some(
                BatchPath::ALL
                    .into_iter()
                    .find(|p| Some(p.name()) == name.strip_prefix('='))
                    .filter(|p| p.is_available())
                    .ok_or(a.clone()),
            ),
            None => None,
        })
        .transpose()
        .unwrap_or_else(|a| {
            eprintln!("{a}: not a batch path this CPU runs (baseline, avx2, avx512)");
            std::process::exit(2)
        });
    names.retain(|a| !a.starts_with("--batch"));
    // `--physical` runs the physical profile instead of the paper's.
    let physical = names.iter().any(|a| a == "--physical");
    names.retain(|a| a != "--physical");
    let uniform = names.iter().any(|a| a == "--uniform");
    names.retain(|a| a != "--uniform");
    if names.is_empty() {
        names = (1..=3).map(|n| format!("catheter_{n}")).collect();
    }
    let settings = if physical {
        SimSettings::physical()
    } else {
        SimSettings::paper()
    };
    for name in &names {
        let morphology = match morphology(name) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        // One field per lane: the same pattern, shifted by a different prime per lane (or
        // uniform, a hundredth of a phase unit apart).
        let lanes = batch.map_or(1, BatchPath::lanes);
        let fields: Vec<Vec<f64>> = (0..lanes)
            .map(|l| {
                (0..morphology.cell_count())
                    .map(|i| {
                        if uniform {
                            l as f64 * 0.01
                        } else {
                            (((i + 131 * l) * 7919) % 1000) as f64 / 1000.0 * 4.0 - 2.0
                        }
                    })
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = fields.iter().map(Vec::as_slice).collect();
        let phases = &fields[0];
        let world = World::new(&morphology, &settings).expect("valid world");
        let first = world.run(phases).expect("runs");
        println!(
            "{name}: {} voxels, {} bonds, {} large-angle bonds at the end, {} collision rebuilds",
            first.voxels, first.bonds, first.large_angle_bonds, first.collision_rebuilds
        );
        let wall = std::time::Instant::now();
        let cpu = thread_cpu_ns();
        for _ in 0..repeats {
            if let Some(path) = batch {
                let out = world.run_batch_on(path, std::hint::black_box(&refs));
                assert!(out.iter().all(Result::is_ok), "runs");
                std::hint::black_box(out);
            } else {
                std::hint::black_box(world.run(std::hint::black_box(phases)).expect("runs"));
            }
        }
        let sims = f64::from(repeats) * lanes as f64;
        if let Some(path) = batch {
            println!("{name}: batches of {lanes} fields ({})", path.name());
        }
        let wall_ms = wall.elapsed().as_secs_f64() * 1e3 / sims;
        match (cpu, thread_cpu_ns()) {
            (Some(a), Some(b)) => println!(
                "{name}: {:.3} ms CPU per simulation ({wall_ms:.3} ms wall)",
                (b - a) as f64 / 1e6 / sims
            ),
            _ => println!("{name}: {wall_ms:.3} ms wall per simulation"),
        }
    }
}
