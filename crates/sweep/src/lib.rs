//! # drillsweep
//!
//! Sweeps of the drill-string model of `drillsweep-model` over well depth
//! and operating grids: specs, the plan of cases, the parallel fan-out,
//! Parquet tables, plots and the `drillsweep` command line. All IO, threads
//! and tables live here; the model crate stays pure.

pub mod calibrate;
pub mod cli;
pub mod exec;
pub mod log;
pub mod merge;
pub mod params_io;
pub mod plan;
pub mod plot;
pub mod spec;
pub mod table;
pub mod well;
