//! `bha-server bench cppn`.

use std::process::ExitCode;

use crate::cli::BenchCppnArgs;

pub fn run(_args: BenchCppnArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 3")
}
