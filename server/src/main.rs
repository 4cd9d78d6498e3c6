//! `bha-server`: the command line of bha.

use std::process::ExitCode;

use clap::Parser;

mod cli;
mod commands;
mod serve;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    bha_process::init_logging();
    match commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
