//! `bha-server stats FILE [--paired] [--format text|json]`: the paper's statistics
//! ([`bha_lab::stats`]) on any table of groups, a CSV (one column per group) or a JSON object
//! `{"groups": {"NAME": [numbers], ...}}`.

use std::process::ExitCode;

use anyhow::Context;
use bha_lab::input::read_text;
use bha_lab::stats::report::{parse, InputFormat, Report};

use crate::cli::{Format, StatsArgs};

pub fn run(args: StatsArgs) -> anyhow::Result<ExitCode> {
    let name = args.file.display().to_string();
    let format = InputFormat::from_path(&name)?;
    let text = read_text(&args.file)?;
    let data = parse(&text, format, args.paired).with_context(|| name.clone())?;
    let report = Report::compute(&data);
    match args.format {
        Format::Text => print!("{}", report.to_text()),
        Format::Json => println!("{}", report.to_json()),
    }
    Ok(ExitCode::SUCCESS)
}
