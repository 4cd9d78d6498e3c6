//! `bha-server`: the command line of bha.

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};

mod cli;
mod commands;
mod serve;

fn main() -> ExitCode {
    // `-V` names the commit, `--version` the whole build (commit, dirty flag, compiler, profile,
    // engine version and instruction set, protocol, machine).
    let version = bha_build_info::version_texts(
        env!("CARGO_PKG_VERSION"),
        bha_sim::ENGINE_VERSION,
        bha_sim::engine_isa(),
        bha_proto::PROTOCOL_VERSION,
    );
    let command = cli::Cli::command()
        .version(version.short)
        .long_version(version.long);
    let cli = match cli::Cli::from_arg_matches(&command.get_matches()) {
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
