//! Outputs: the Parquet tables and their atomic writes, the manifest, and
//! the pictures.

pub mod manifest;
pub mod plot;
pub mod report;
pub mod table;
