//! # drillsweep-model
//!
//! The coupled axial-torsional drill-string model of Vasconcellos and Savi
//! (after Christoforou and Yigit, and Divenyi), its integrators, and the
//! observers that reduce a trajectory to what a drilling engineer reads:
//! the steady-state maxima of x, stick-slip and bit-bounce, and drilling
//! metrics. This crate does no IO, spawns no threads and knows nothing of
//! tables or the command line.
//!
//! ```
//! use drillsweep_model::{Case, InitialState, Params, Window, simulate};
//! let mut case = Case::new(Params::default(), InitialState::Rotating);
//! case.window = Window::fixed(20.0, 10.0);
//! let s = simulate(&case, None).unwrap();
//! println!("{} with {} maxima of x", s.regime.as_str(), s.x_max_m.len());
//! ```
#![doc = include_str!("../README.md")]

pub mod bifurcation;
pub mod bitrock;
pub mod case;
pub mod census;
pub mod decide;
pub mod envelope;
pub mod integrate;
pub mod observe;
pub mod params;
pub mod persist;
pub mod reference;
pub mod settle;
pub mod simulate;
pub mod stability;
pub mod start;
pub mod string;
pub mod system;
pub mod units;

pub use census::{Census, CensusOptions, census, census_seeded};
pub use integrate::{Method, SolveError, SolverOptions, SolverStats};
pub use observe::{Criteria, Recorder, Regime, Sample};
pub use params::{ParamError, Params};
pub use persist::Persistence;
pub use settle::{AttractorKind, ContinuedSummary, Settle, Settling, WindowMode};
pub use simulate::{
    BitState, Case, InitialState, SimError, Summary, Window, simulate, simulate_continued,
};
pub use stability::RotationStability;
pub use string::StringProperties;
pub use system::DrillString;
