//! `bha-server simulate`.

use std::process::ExitCode;

use crate::cli::SimulateArgs;

pub fn run(_args: SimulateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("this command arrives with issue 2")
}
