//! `bha-server bench sim`.

use std::process::ExitCode;

use crate::cli::BenchSimArgs;

pub fn run(_args: BenchSimArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 2")
}
