//! The nodes of an atlas: what one computes, and how far steady rotation
//! is followed there.

use serde::{Deserialize, Serialize};

use super::super::edges::{Edges, RotationState, cycle_edges, rotation_edges};
use super::super::{cycle_family, range_of, rotation_family};
use crate::bifurcation::ContinuationSettings;
use crate::params::Params;
use crate::units::{rad_s_to_rpm, rpm_to_rad_s};

/// Which family a node computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NodeFamily {
    /// Steady rotation, at (depth, WOB, k_c).
    Rotation,
    /// The stable cycles, at (depth, WOB).
    Cycles,
}

/// A node: its group, family and lattice index (depth, WOB, k_c) with
/// its level of refinement (0: the lattice itself; each level halves the
/// steps, [`Atlas::refine`]; -1: a node at a sample's own point).
pub type NodeKey = (usize, NodeFamily, [i64; 4]);

/// One node to compute.
#[derive(Debug, Clone)]
pub struct Node {
    /// Its key.
    pub key: NodeKey,
    /// The parameters there (the rotary speed at the range's low end).
    pub params: Params,
}

/// A node's edges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum NodeEdges {
    /// Steady rotation's.
    Rotation(Edges<RotationState>),
    /// The cycles'.
    Cycles(Edges<bool>),
}

impl NodeEdges {
    /// Steady rotation's edges, if these are.
    pub fn rotation(&self) -> Option<&Edges<RotationState>> {
        match self {
            Self::Rotation(r) => Some(r),
            Self::Cycles(_) => None,
        }
    }

    /// The cycles' edges, if these are.
    pub fn cycles(&self) -> Option<&Edges<bool>> {
        match self {
            Self::Cycles(c) => Some(c),
            Self::Rotation(_) => None,
        }
    }
}

/// How far past the envelope's range the atlas follows steady rotation:
/// down to this fraction of the range's low end (so that a
/// Neimark-Sacker point crossing it between nodes is in both; the
/// slowest speeds cost the most, each orbit the longest)...
pub const ROTATION_BELOW: f64 = 0.8;
/// ...and up by this fraction of the range's span. An edge that crosses
/// the range's end between two nodes is then in both nodes' edges and
/// interpolates; one crossing these ends is cut off where it does not
/// decide the range ([`super::edges::common_span`]). On Volve F-5 (20-350
/// rpm) the bit-bounce windows of steady rotation open at 220-350 rpm
/// and grow as the square root of k_c, so a window's fold left the range
/// between nodes (10 % apart in k_c) at about 3,000 samples.
pub const ROTATION_ABOVE: f64 = 0.25;

/// The settings steady rotation is followed with at a node: over the
/// range widened by [`ROTATION_BELOW`] and [`ROTATION_ABOVE`], special
/// points located as closely, with room for twice as many points a unit
/// of range. The continuation scales the state by its size at the
/// branch's start, which grows with the speed, so a start at half the
/// speed took steps of about 1.1 rpm where the range's own start took
/// 1.9 (at 1800 m). Scaling the steps back up (`ds` and `ds_max` doubled)
/// cost less but missed folds: on Volve F-5 2,890 samples were computed
/// at the sample instead of 2,207, their nodes differing by a fold the
/// larger steps passed over. From 0.8 of the low end, 1,357 were.
/// Doubling `ds_max` alone (2026-12-24, after the 0.01 rpm merge, the
/// shifted stencils and ln rpm) took the rotation nodes from 101 to 76 s
/// of one core, but 2,942 samples were computed at the sample instead of
/// 675 (175 s against 37 s): the steps stay.
pub fn rotation_settings(settings: &ContinuationSettings) -> ContinuationSettings {
    let (lo, hi) = range_of(settings);
    let (from, to) = (lo * ROTATION_BELOW, hi + ROTATION_ABOVE * (hi - lo));
    let widen = (to - from) / (hi - lo);
    ContinuationSettings {
        from,
        to,
        locate_tol_fraction: settings.locate_tol_fraction / widen,
        max_points: (2.0 * settings.max_points as f64 * widen).ceil() as usize,
        ..settings.clone()
    }
}

impl Node {
    /// Whether it is a sample's own (`Atlas::at_sample`), not a node of
    /// the lattice.
    pub fn is_samples_own(&self) -> bool {
        self.key.2[3] < 0
    }
}

/// The edges of one node's family, over `settings.from..settings.to`
/// (steady rotation's on the lattice over [`rotation_settings`]' wider
/// range: a sample's own are not interpolated, and are followed over the
/// range as a full envelope's are).
pub fn node_edges(node: &Node, settings: &ContinuationSettings) -> Result<NodeEdges, String> {
    match node.key.1 {
        NodeFamily::Rotation => {
            let s = if node.is_samples_own() {
                // From the node's own speed: the range's low end, or the
                // speed below which the sample's edges are interpolated
                // (`Atlas::rotation_below`).
                let (lo, hi) = range_of(settings);
                let w = node.params.operating.omega_mr_rad_s;
                ContinuationSettings {
                    from: if w > rpm_to_rad_s(lo) {
                        rad_s_to_rpm(w).min(hi)
                    } else {
                        lo
                    },
                    to: hi,
                    ..settings.clone()
                }
            } else {
                rotation_settings(settings)
            };
            let rot = rotation_family(&node.params, &s).map_err(|e| e.to_string())?;
            Ok(NodeEdges::Rotation(rotation_edges(&rot)))
        }
        NodeFamily::Cycles => {
            let (lo, hi) = range_of(settings);
            let c = cycle_family(&node.params, settings, None).map_err(|e| e.to_string())?;
            Ok(NodeEdges::Cycles(cycle_edges(c.as_ref(), lo, hi)))
        }
    }
}
