//! The rows that flow from the plan through the workers into the tables:
//! a case ready to run ([`CaseInput`]) and its outcome ([`CaseRow`]).

use drillsweep_model::{Census, Params, Summary};

use crate::input::well::WellPoint;

/// How a case is reached along a well.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// From the sweep's initial state (a grid, or independent depths);
    /// `none` in the tables.
    Independent,
    /// Continued from the next shallower depth.
    Forward,
    /// Continued from the next deeper depth.
    Backward,
}

impl Direction {
    /// Name in tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Independent => "none",
            Self::Forward => "forward",
            Self::Backward => "backward",
        }
    }
}

/// One case, ready to simulate.
#[derive(Debug, Clone)]
pub struct CaseInput {
    /// Case id.
    pub id: u64,
    /// Direction.
    pub direction: Direction,
    /// Resolved parameters.
    pub params: Params,
    /// Values of the extra axis columns.
    pub extra: Vec<f64>,
    /// What the well says here (depth sweeps).
    pub well: Option<WellPoint>,
    /// A reason this case cannot run.
    pub problem: Option<String>,
}

/// One row of `cases.parquet`: a case and its outcome.
#[derive(Debug, Clone)]
pub struct CaseRow {
    /// The case.
    pub input: CaseInput,
    /// The summary, or the error.
    pub result: std::result::Result<Summary, String>,
    /// The attractor census, when the sweep asks for one.
    pub census: Option<Census>,
    /// Along a well, the branch of each census attractor: the same id at
    /// consecutive depths of a continuation segment where an attractor was
    /// reached from the previous depth's (`case_id * 64 + attractor_id` of
    /// the depth where the branch was first found). None in grids.
    pub branches: Option<Vec<u64>>,
    /// Wall-clock time of the case, ms.
    pub wall_ms: f64,
}
