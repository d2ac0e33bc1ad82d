//! Command-line interface, one file per command. Units are in every flag
//! name.
//!
//! `flags.rs` holds the flags several commands share, `console.rs` the
//! writing to the terminal, `render.rs` what `simulate` prints; each command
//! file uses only those.

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

mod calibrate;
mod console;
mod continuation;
pub mod embed;
mod envelope;
mod flags;
mod merge;
mod plot;
mod render;
mod report;
mod simulate;
mod sweep;

/// Drill-string vibration sweeps: stick-slip and bit-bounce over depth and
/// operating parameters (the model of Vasconcellos and Savi).
///
/// All quantities are SI unless a flag's name says otherwise: `--depth-m`
/// in metres, `--rpm` in revolutions per minute, `--wob-klbf` in thousands
/// of pounds-force, `--kc-n-per-m` in newtons per metre.
#[derive(Parser, Debug)]
#[command(name = "drillsweep", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate one case and print its steady-state summary.
    Simulate(simulate::SimulateArgs),
    /// Run a sweep spec (TOML) into Parquet tables and plots.
    Run(sweep::RunArgs),
    /// Run a quick grid given on the command line (no spec file).
    Grid(sweep::GridArgs),
    /// Merge the outputs of shards into one result folder.
    Merge(merge::MergeArgs),
    /// Draw the plots of a result folder.
    Plot(plot::PlotArgs),
    /// Write a result folder's report.html: one self-contained page (no
    /// server, no network) with its manifest in words, interactive
    /// pictures and sortable, filterable tables.
    Report(report::ReportArgs),
    /// Follow steady rotation and the cycle family (stick-slip) in one
    /// parameter by numerical continuation, with their bifurcation points.
    Continue(continuation::ContinueArgs),
    /// The safe rotary-speed window at each depth and WOB (smooth only,
    /// bistable, stick-slip only, bit-bounce), from the continuation's
    /// curves, checked by censuses.
    Envelope(envelope::EnvelopeArgs),
    /// Search the parameters the paper left blank so that labelled cases
    /// come out with their labelled regime.
    Calibrate(calibrate::CalibrateArgs),
}

/// Entry point; returns the exit code: 0 when the command did its work
/// (a sweep whose some cases failed included: their rows say why), 1 when
/// every case of a sweep failed, and an error (exit 2 from `main`) for bad
/// input or IO.
pub fn main() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Simulate(a) => simulate::simulate_cmd(a),
        Command::Run(a) => sweep::run_cmd(a),
        Command::Grid(a) => sweep::grid_cmd(a),
        Command::Merge(a) => merge::merge_cmd(a),
        Command::Continue(a) => continuation::continue_cmd(a),
        Command::Envelope(a) => envelope::envelope_cmd(a),
        Command::Calibrate(a) => calibrate::calibrate_cmd(a),
        Command::Plot(a) => plot::plot_cmd(a),
        Command::Report(a) => report::report_cmd(a),
    }
}
