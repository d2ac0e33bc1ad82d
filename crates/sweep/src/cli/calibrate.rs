//! `drillsweep calibrate`: the paper's blanks searched against labels.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::flags::parse_whole;

/// The flags of `calibrate`.
#[derive(Args, Debug)]
pub(crate) struct CalibrateArgs {
    /// The calibration spec (TOML), for example `sweeps/calibrate-paper.toml`,
    /// or an ROP fit (`[rop_fit]`, `sweeps/rop-fit-volve-f5.toml`).
    spec: PathBuf,
    /// Output folder (default `results/<name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_whole::<usize>)]
    threads: Option<usize>,
}

/// Runs `calibrate`.
pub(crate) fn calibrate_cmd(a: CalibrateArgs) -> Result<ExitCode> {
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read calibration spec {}", a.spec.display()))?;
    if crate::calibrate::rop::RopFitSpec::is_rop_fit(&text) {
        let out = crate::calibrate::rop::run(&a.spec, &text, a.out)?;
        eprintln!("ROP fit written to {}", out.display());
        return Ok(ExitCode::SUCCESS);
    }
    let out = crate::calibrate::calibrate(&a.spec, a.out, a.threads)?;
    eprintln!("calibration written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}
