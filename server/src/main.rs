//! `bha-server`: the command line of bha.

use std::process::ExitCode;

use clap::Parser;

mod cli;
mod commands;
mod input;
mod output;
mod run;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
