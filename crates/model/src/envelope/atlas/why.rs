//! Why a family cannot be interpolated at a sample.

use std::fmt;

/// Why a family's edges cannot be interpolated at a sample: the caller
/// computes the family there instead, and its table says why.
#[derive(Debug, Clone, PartialEq)]
pub enum StencilError {
    /// The stencil's nodes differ in shape (an edge appears, disappears or
    /// two meet about the sample), and, where the sample's cell was
    /// refined `halved` times, so do its corners.
    Changes {
        /// The family ("steady rotation", "the cycles").
        family: &'static str,
        /// The first node's shape.
        first: String,
        /// The shape of a node that differs from it.
        other: String,
        /// How many times the cell was halved, if it was.
        halved: Option<i64>,
    },
    /// A node of the stencil is not computed yet.
    NotComputed {
        /// The family.
        family: &'static str,
    },
    /// A node of the stencil failed.
    NodeFailed {
        /// The family.
        family: &'static str,
        /// The node's error.
        why: String,
    },
    /// A node holds the other family's edges.
    WrongFamily {
        /// The family.
        family: &'static str,
    },
    /// The interpolated edges of a family that keeps its cuts in speed
    /// order are out of it.
    OutOfOrder {
        /// The family.
        family: &'static str,
    },
}

impl StencilError {
    /// Whether the nodes differ in shape (refinement may mend it).
    pub fn is_change(&self) -> bool {
        matches!(self, Self::Changes { .. })
    }

    /// The same error, saying the sample's cell was halved `level` times
    /// (a change only; any other error as it is).
    pub fn halved(self, level: i64) -> Self {
        match self {
            Self::Changes {
                family,
                first,
                other,
                ..
            } => Self::Changes {
                family,
                first,
                other,
                halved: Some(level),
            },
            e => e,
        }
    }
}

impl fmt::Display for StencilError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Changes {
                family,
                first,
                other,
                halved,
            } => {
                write!(
                    f,
                    "{family} changes between the nodes about it ({first} against {other})"
                )?;
                match halved {
                    Some(h) => write!(f, ", and in its cell halved {h} times"),
                    None => Ok(()),
                }
            }
            Self::NotComputed { family } => write!(f, "{family}: a node was not computed"),
            Self::NodeFailed { family, why } => write!(f, "{family}: a node failed: {why}"),
            Self::WrongFamily { family } => write!(f, "{family}: a node of the wrong family"),
            Self::OutOfOrder { family } => {
                write!(f, "{family}: interpolated edges out of order")
            }
        }
    }
}

impl std::error::Error for StencilError {}

impl From<StencilError> for String {
    fn from(e: StencilError) -> Self {
        e.to_string()
    }
}
