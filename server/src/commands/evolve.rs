//! `bha-server evolve`.

use std::process::ExitCode;

use crate::cli::EvolveArgs;

pub fn run(_args: EvolveArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 5")
}
