//! One module per subcommand: validate the parsed arguments into a typed config, then act.

use std::process::ExitCode;

use crate::cli::{BenchCommand, Cli, Command, MorphologyCommand};

mod bench_cppn;
mod bench_dashboard;
mod bench_dispatch;
mod bench_neat_xor;
mod bench_replay;
mod bench_sim;
mod cpu_time;
mod evolve;
mod experiment;
mod health;
mod morphology;
mod render;
mod simulate;
mod stats;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Render(args) => render::run(args),
        Command::Evolve(args) => evolve::run(args),
        Command::Experiment(args) => experiment::run(args),
        Command::Health(args) => health::run(args),
        Command::Stats(args) => stats::run(args),
        Command::Bench(BenchCommand::Sim(args)) => bench_sim::run(args),
        Command::Bench(BenchCommand::NeatXor(args)) => bench_neat_xor::run(args),
        Command::Bench(BenchCommand::Cppn(args)) => bench_cppn::run(args),
        Command::Bench(BenchCommand::Dispatch(args)) => bench_dispatch::run(args),
        Command::Bench(BenchCommand::Replay(args)) => bench_replay::run(args),
        Command::Bench(BenchCommand::Dashboard(args)) => bench_dashboard::run(args),
        Command::Morphology(MorphologyCommand::Search(args)) => morphology::run(args),
    }
}

/// Work another engine version made, refused, with the flag that continues it on this engine.
fn engine_change_error(e: bha_lab::provenance::EngineChangeError) -> anyhow::Error {
    anyhow::anyhow!("{e}, or pass --allow-engine-change to continue on this engine")
}
