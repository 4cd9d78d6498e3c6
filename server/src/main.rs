//! `bha-server`: the command line of bha.

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};

mod cli;
mod commands;
mod serve;

fn main() -> ExitCode {
    let cli =
        match cli::Cli::from_arg_matches(&with_build_version(cli::Cli::command()).get_matches()) {
            Ok(parsed) => parsed,
            Err(err) => err.exit(),
        };
    bha_process::init_logging();
    match commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// The command with `-V` naming the commit and `--version` the whole build (commit, dirty flag,
/// compiler, profile, engine version and instruction set, protocol, machine).
fn with_build_version(command: clap::Command) -> clap::Command {
    let pkg = env!("CARGO_PKG_VERSION");
    let long = bha_build_info::version_text(
        pkg,
        bha_sim::ENGINE_VERSION,
        bha_sim::engine_isa(),
        bha_proto::PROTOCOL_VERSION,
    );
    command
        .version(bha_build_info::short_version(pkg).leak() as &str)
        .long_version(long.leak() as &str)
}
