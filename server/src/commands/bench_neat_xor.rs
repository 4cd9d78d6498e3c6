//! `bha-server bench neat xor`.

use std::process::ExitCode;

use crate::cli::BenchNeatXorArgs;

pub fn run(_args: BenchNeatXorArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 3")
}
