//! `drillsweep report`: a result folder as one self-contained page.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;

/// The flags of `report`.
#[derive(Args, Debug)]
pub(crate) struct ReportArgs {
    /// A result folder: a depth sweep, a grid (with or without a census), a
    /// continuation or an envelope.
    dir: PathBuf,
}

/// Runs `report`: writes `DIR/report.html` and prints its path.
pub(crate) fn report_cmd(a: ReportArgs) -> Result<ExitCode> {
    println!("{}", crate::output::report::write(&a.dir)?.display());
    Ok(ExitCode::SUCCESS)
}
