//! Inputs: sweep specs and their grid axes, parameter files and overrides,
//! wells, and drilling logs (with the one CSV reader they share). Nothing
//! here runs a case; everything here names the file and the field it
//! refuses.

pub mod axis;
pub mod csv;
pub mod log;
pub mod params_io;
pub mod spec;
pub mod well;
