//! `bha-server bench cppn`: CPPN query throughput (4 inputs, 1 output, 2 hidden nodes; in 1280-cell
//! batches as a controller evaluates them, and one query at a time) and the
//! time to decode one 1280-cell NEAT or HyperNEAT controller, in thread CPU time (wall time where the OS does
//! not report it). Each figure is one row, so adding a measurement is one more `Row` in `run`.

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Duration;

use bha_evo::activation::Activation;
use bha_evo::controller::{ControllerSettings, NeatController};
use bha_evo::genome::{ConnectionGene, Genome, NodeGene};
use bha_evo::hyperneat::{self, HyperNeatSettings};
use bha_evo::network::{BatchBuffer, FeedForwardMode, FeedForwardNetwork};
use bha_evo::Lattice;

use super::cpu_time::Stopwatch;
use crate::cli::{BenchCppnArgs, Format};

/// How much CPU time each measurement runs for.
const MEASURE: Duration = Duration::from_millis(600);

/// One measured figure.
struct Row {
    key: &'static str,
    value: f64,
    what: &'static str,
}

/// A 4-in/1-out CPPN with 2 hidden nodes (sin, gauss → tanh output), every input feeding both
/// hidden nodes and the output: 14 links.
pub fn benchmark_cppn() -> Genome {
    let mut g = Genome::empty(1);
    for (key, bias, activation) in [
        (0, 0.1, Activation::Tanh),
        (1, -0.3, Activation::Sin),
        (2, 0.7, Activation::Gauss),
    ] {
        g.nodes.insert(NodeGene::summing(key, bias, activation));
    }
    let mut w = 0.37;
    for target in [1, 2, 0] {
        for source in [-1, -2, -3, -4] {
            w = (w * 1.7f64).rem_euclid(2.0) - 1.0;
            g.connections.insert(ConnectionGene {
                key: (source, target),
                weight: w,
                enabled: true,
            });
        }
    }
    for (source, weight) in [(1, 1.3), (2, -0.8)] {
        g.connections.insert(ConnectionGene {
            key: (source, 0),
            weight,
            enabled: true,
        });
    }
    g
}

/// The paper's 20 × 8 × 8 lattice with a passive shell and a contractile/passive interior.
pub fn benchmark_lattice() -> Lattice {
    let dims = [20, 8, 8];
    let mut materials = Vec::with_capacity(1280);
    for z in 0..8 {
        for y in 0..8 {
            for x in 0..20 {
                let shell = x == 0 || x == 19 || y == 0 || y == 7 || z == 0 || z == 7;
                materials.push(if shell {
                    1
                } else if (x + y + z) % 3 == 0 {
                    0
                } else {
                    3
                });
            }
        }
    }
    Lattice { dims, materials }
}

/// Runs `f` repeatedly for about [`MEASURE`] of CPU time and returns (calls, elapsed).
fn time(mut f: impl FnMut()) -> (u64, Duration) {
    let start = Stopwatch::start();
    let mut calls = 0;
    while start.elapsed() < MEASURE {
        for _ in 0..64 {
            f();
        }
        calls += 64;
    }
    (calls, start.elapsed())
}

/// Queries per CPU second of the benchmark CPPN on the benchmark lattice's inputs, evaluated as
/// a controller does: all 1280 cells as one batch through one reused buffer.
fn queries_per_second() -> anyhow::Result<f64> {
    let mut net = FeedForwardNetwork::compile(&benchmark_cppn(), 4, 1, FeedForwardMode::Correct)?;
    let inputs: Vec<[f64; 4]> = benchmark_lattice().inputs().collect();
    let mut batch = BatchBuffer::new();
    let mut sink = 0.0;
    let (calls, elapsed) = time(|| {
        net.activate_batch(black_box(&inputs).iter(), &mut batch);
        sink += net.batch_output(&batch, 0)[17];
    });
    black_box(sink);
    Ok((calls * inputs.len() as u64) as f64 / elapsed.as_secs_f64())
}

/// The same queries one at a time ([`FeedForwardNetwork::activate`]), as HyperNEAT's substrate
/// painting makes them.
fn single_queries_per_second() -> anyhow::Result<f64> {
    let mut net = FeedForwardNetwork::compile(&benchmark_cppn(), 4, 1, FeedForwardMode::Correct)?;
    let inputs: Vec<[f64; 4]> = benchmark_lattice().inputs().collect();
    let mut sink = 0.0;
    let (calls, elapsed) = time(|| {
        for i in &inputs[..256] {
            sink += net.activate(black_box(i))[0];
        }
    });
    black_box(sink);
    Ok((calls * 256) as f64 / elapsed.as_secs_f64())
}

fn us_per_controller() -> anyhow::Result<f64> {
    let genome = benchmark_cppn();
    let lattice = benchmark_lattice();
    let settings = ControllerSettings::paper();
    let mut result = Ok(());
    let (calls, elapsed) = time(
        || match NeatController::compile(black_box(&genome), &settings) {
            Ok(mut c) => {
                black_box(c.phase_offsets(&lattice));
            }
            Err(e) => result = Err(e),
        },
    );
    result?;
    Ok(elapsed.as_secs_f64() * 1e6 / calls as f64)
}

fn us_per_hyperneat_controller() -> anyhow::Result<f64> {
    let genome = benchmark_cppn();
    let lattice = benchmark_lattice();
    let settings = HyperNeatSettings::paper();
    let mut result = Ok(());
    let (calls, elapsed) =
        time(
            || match hyperneat::phase_offsets(black_box(&genome), &settings, &lattice) {
                Ok(offsets) => {
                    black_box(offsets);
                }
                Err(e) => result = Err(e),
            },
        );
    result?;
    Ok(elapsed.as_secs_f64() * 1e6 / calls as f64)
}

pub fn run(args: BenchCppnArgs) -> anyhow::Result<ExitCode> {
    let rows = vec![
        Row {
            key: "queries_per_second",
            value: queries_per_second()?,
            what:
                "CPPN queries per CPU second, 1280-cell batches (4 in, 1 out, 2 hidden, 14 links)",
        },
        Row {
            key: "single_queries_per_second",
            value: single_queries_per_second()?,
            what: "the same CPPN queried one input at a time",
        },
        Row {
            key: "us_per_controller",
            value: us_per_controller()?,
            what: "CPU µs to compile a NEAT genome and decode a 1280-cell controller",
        },
        Row {
            key: "us_per_hyperneat_controller",
            value: us_per_hyperneat_controller()?,
            what: "µs to paint the paper's substrate from a CPPN and query 1280 cells",
        },
    ];
    match args.format {
        Format::Json => {
            let map: serde_json::Map<String, serde_json::Value> = rows
                .iter()
                .map(|r| (r.key.to_string(), serde_json::json!(r.value)))
                .collect();
            println!("{}", serde_json::Value::Object(map));
        }
        Format::Text => {
            for r in &rows {
                println!("{:<28} {:>14.2}  {}", r.key, r.value, r.what);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
