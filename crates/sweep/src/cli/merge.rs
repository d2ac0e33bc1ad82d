//! `drillsweep merge`: shard folders into one result folder.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;

use super::console::{report_page, report_plots};
use crate::output::plot::{self, Units};

/// The flags of `merge`.
#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// Shard output folders.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Merged output folder.
    #[arg(long)]
    out: PathBuf,
    /// Merge even if shards of the sweep are missing (the manifest then
    /// says `partial`).
    #[arg(long)]
    partial: bool,
    /// Replace results already in the output folder.
    #[arg(long)]
    force: bool,
    /// Do not draw the plots.
    #[arg(long)]
    no_plot: bool,
}

/// Runs `merge`.
pub(crate) fn merge_cmd(a: MergeArgs) -> Result<ExitCode> {
    crate::run::merge::merge(&a.dirs, &a.out, a.partial, a.force)?;
    if !a.no_plot {
        report_plots(plot::plot_dir(&a.out, Units::Si));
        report_page(&a.out);
    }
    Ok(ExitCode::SUCCESS)
}
