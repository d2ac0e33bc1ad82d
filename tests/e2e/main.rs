//! End-to-end tests: the real `drillsweep` binary in temporary folders, one
//! module per kind of run.

mod bifurcation;
mod calibrate;
mod common;
mod envelope;
mod follow;
mod hardening;
mod inputs;
mod lobed;
mod logs;
mod report;
mod sweeps;
