//! `bha-server bench dispatch`.

use std::process::ExitCode;

use crate::cli::BenchDispatchArgs;

pub fn run(_args: BenchDispatchArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 5")
}
