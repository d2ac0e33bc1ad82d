//! The envelope at every sample of a log without computing it at every
//! sample: each family's edges ([`super::edges`]) computed on a lattice of
//! nodes about the samples and interpolated between them.
//!
//! What each family depends on decides its lattice:
//!
//! - **steady rotation** (cheap: one branch over the range, about 0.1 s)
//!   on depth, WOB and k_c: a lattice in (depth, WOB, ln k_c);
//! - **the stick-slip cycles** (the costly family: seconds a branch) are
//!   those of the system without lobes (`s0 = 0`), whose axial equation
//!   does not see the rotation: at its rest on the rock the weight on bit
//!   is `F_b` whatever `k_c`, so the cycles, their fold and their
//!   stability do not depend on `k_c` (to 2e-4 rpm in the computed folds,
//!   `cycle_edges_do_not_depend_on_k_c` in the tests): a lattice in
//!   (depth, WOB) only.
//!
//! A sample's edges are the cubic Lagrange interpolant, in each axis, of
//! the four nearest nodes (fewer where the axis has fewer; the stencil is
//! shifted to stay inside the nodes that bracket the samples, so nothing
//! is extrapolated). It stands only where every node of its stencil has
//! the same shape (the same bifurcations in the same order and the same
//! states between them); where an edge appears, disappears or two meet
//! inside the stencil (a codimension-two point), or a node failed, the
//! sample is left to the full envelope, with the reason
//! ([`Atlas::evaluate`]).
//!
//! The parameters other than depth, WOB, k_c and the rotary speed may
//! change along a log (a lithology's friction, say): samples are grouped by
//! them, each group with its own lattices (the cycles' groups ignore the
//! lobes and the lithology's name, which they do not see).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use self::axis::Axis;
use super::Interval;
use super::edges::{Edges, FamilyEdges, RotationState, common_span, intervals};
use crate::params::Params;
use crate::units::{klbf_to_n, n_to_klbf, rpm_to_rad_s};

mod axis;
mod node;
mod open;
mod refine;
mod split;
mod why;

pub use self::node::{
    Node, NodeEdges, NodeFamily, NodeKey, ROTATION_ABOVE, ROTATION_BELOW, node_edges,
    rotation_settings,
};
pub use self::split::SPLIT_ROOM;
pub use self::why::StencilError;

/// The lattice spacings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AtlasSettings {
    /// Depth between nodes, m.
    pub depth_step_m: f64,
    /// WOB between nodes, klbf.
    pub wob_step_klbf: f64,
    /// k_c between nodes of steady rotation, relative (nodes evenly
    /// spaced in ln k_c). 20 %: a bit-bounce window's speed grows as the
    /// square root of k_c, a line in ln rpm against ln k_c, so the cubic
    /// in ln k_c holds it at twice the 10 % of before. On Volve F-5 (every
    /// sample, 2026-12-24) 378 nodes instead of 564, every interval the
    /// same as with 10 %, edges within 0.0057 rpm of it; 30 % moved 16
    /// samples by 0.01 to 0.042 rpm.
    pub kc_step_rel: f64,
    /// Times the cells about a sample whose nodes differ in shape are
    /// halved ([`Atlas::refine`]; 0: none, the linear stencil on the
    /// lattice itself).
    pub refine_levels: u32,
}

impl Default for AtlasSettings {
    fn default() -> Self {
        Self {
            depth_step_m: 500.0,
            wob_step_klbf: 3.0,
            kc_step_rel: 0.2,
            refine_levels: 0,
        }
    }
}

impl AtlasSettings {
    /// Checks the settings; the message names the field.
    pub fn check(&self) -> Result<(), String> {
        for (name, v) in [
            ("depth_step_m", self.depth_step_m),
            ("wob_step_klbf", self.wob_step_klbf),
            ("kc_step_rel", self.kc_step_rel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} {v}: expected a number > 0"));
            }
        }
        Ok(())
    }
}

/// The interpolation's order in each axis (depth, WOB, k_c).
type Orders = [i64; 3];

/// Cubic in every axis: the interpolation where the stencil's nodes agree.
const CUBIC: Orders = [3; 3];

/// Shifts of a stencil's nodes along each axis (depth, WOB, k_c).
type Shift = [i64; 3];

/// Where the cubic stencil's nodes do not agree: the cubic stencils shifted
/// by one node along one axis, then two, then all three, fewest first. An
/// edge that leaves the range or meets another on one side of the sample
/// (the Neimark-Sacker point reaching zero speed below 4 klbf on Volve
/// F-5) is then left out, and the sample is still interpolated cubically
/// from the other side.
fn shifts() -> impl Iterator<Item = Shift> {
    (1..=3).flat_map(|n| {
        (0..27)
            .map(|c: i64| [c % 3 - 1, (c / 3) % 3 - 1, c / 9 - 1])
            .filter(move |s| s.iter().filter(|&&x| x != 0).count() == n)
    })
}

/// Where none of those agrees either: cubic in two axes or one and linear
/// in the others, the first whose nodes agree (an edge that moves with one
/// axis only, as the Neimark-Sacker point with WOB, stays cubic in it),
/// then linear.
const MIXED: [Orders; 7] = [
    [3, 3, 1],
    [3, 1, 3],
    [1, 3, 3],
    [3, 1, 1],
    [1, 3, 1],
    [1, 1, 3],
    [1; 3],
];

#[derive(Debug, Clone)]
struct Group {
    base: Params,
    depth: Axis,
    wob: Axis,
    kc: Axis,
}

/// A sample's place: its group of each family and its operating point.
#[derive(Debug, Clone, Copy)]
struct Place {
    group: [usize; 2],
    depth_m: f64,
    wob_klbf: f64,
    k_c: f64,
}

/// An open lattice's steps, bounds (depth m, WOB klbf, k_c N/m) and
/// whether each k_c is a group of its own.
type Open = (AtlasSettings, [(f64, f64); 3], bool);

/// The lattices about a log's samples and, once computed, their nodes'
/// edges.
#[derive(Debug, Clone)]
pub struct Atlas {
    /// Each family's groups (steady rotation's, the cycles').
    groups: [Vec<Group>; 2],
    places: Vec<Place>,
    edges: BTreeMap<NodeKey, Result<NodeEdges, String>>,
    lo: f64,
    hi: f64,
    /// An open lattice's ([`Atlas::open`]).
    open: Option<Open>,
    /// Levels of refinement computed ([`Atlas::refine`]).
    levels: i64,
}

impl NodeFamily {
    fn index(self) -> usize {
        match self {
            Self::Rotation => 0,
            Self::Cycles => 1,
        }
    }
}

/// The parameters that group samples for one family: all but the
/// operating point and k_c; for the cycles (of the system without lobes)
/// neither the lobes nor the lithology's name (a label: what the rock does
/// is in its parameters) either, so that the lithologies of one well share
/// their cycles' nodes.
fn group_key(p: &Params, family: NodeFamily) -> String {
    let mut q = p.clone();
    q.operating.depth_m = 0.0;
    q.operating.f_b_n = 0.0;
    q.operating.omega_mr_rad_s = 0.0;
    q.formation.k_c_n_per_m = 0.0;
    if family == NodeFamily::Cycles {
        q.formation.s0_m = 0.0;
        q.formation.lithology.clear();
    }
    format!("{q:?}")
}

impl Atlas {
    /// The lattices about `samples` for envelopes over `lo..hi` rpm.
    pub fn plan(samples: &[Params], settings: &AtlasSettings, lo: f64, hi: f64) -> Self {
        let mut places: Vec<Place> = samples
            .iter()
            .map(|p| Place {
                group: [0, 0],
                depth_m: p.operating.depth_m,
                wob_klbf: n_to_klbf(p.operating.f_b_n),
                k_c: p.formation.k_c_n_per_m,
            })
            .collect();
        let mut groups: [Vec<Group>; 2] = [vec![], vec![]];
        for family in [NodeFamily::Rotation, NodeFamily::Cycles] {
            let mut keys: Vec<String> = Vec::new();
            let mut members: Vec<Vec<usize>> = Vec::new();
            for (i, p) in samples.iter().enumerate() {
                let k = group_key(p, family);
                let g = match keys.iter().position(|x| *x == k) {
                    Some(g) => g,
                    None => {
                        keys.push(k);
                        members.push(vec![]);
                        keys.len() - 1
                    }
                };
                members[g].push(i);
                places[i].group[family.index()] = g;
            }
            groups[family.index()] = members
                .iter()
                .map(|m| {
                    let pl = &places;
                    let at = |f: fn(&Place) -> f64| m.iter().map(move |&i| f(&pl[i]));
                    Group {
                        base: samples[m[0]].clone(),
                        depth: Axis::new(at(|p| p.depth_m), settings.depth_step_m, false),
                        wob: Axis::new(at(|p| p.wob_klbf), settings.wob_step_klbf, false)
                            .weighed_in_ln(),
                        kc: Axis::new(at(|p| p.k_c), settings.kc_step_rel.ln_1p(), true),
                    }
                })
                .collect();
        }
        Self {
            groups,
            places,
            edges: BTreeMap::new(),
            lo,
            hi,
            open: None,
            levels: 0,
        }
    }

    /// The stencil of one family at a sample: node keys and weights
    /// (Lagrange of `order` in each axis).
    fn stencil(&self, pl: &Place, family: NodeFamily, order: Orders) -> Vec<(NodeKey, f64)> {
        self.stencil_at(pl, family, order, 0)
    }

    /// [`Atlas::stencil`] on the lattice refined `level` times.
    fn stencil_at(
        &self,
        pl: &Place,
        family: NodeFamily,
        order: Orders,
        level: i64,
    ) -> Vec<(NodeKey, f64)> {
        self.shifted(pl, family, order, level, [0; 3])
    }

    /// [`Atlas::stencil_at`] with its nodes shifted ([`Axis::shifted`]).
    fn shifted(
        &self,
        pl: &Place,
        family: NodeFamily,
        order: Orders,
        level: i64,
        shift: Shift,
    ) -> Vec<(NodeKey, f64)> {
        let gi = pl.group[family.index()];
        let g = &self.groups[family.index()][gi];
        let ds = g.depth.shifted(pl.depth_m, order[0], level, shift[0]);
        let ws = g.wob.shifted(pl.wob_klbf, order[1], level, shift[1]);
        let ks = match family {
            NodeFamily::Rotation => g.kc.shifted(pl.k_c, order[2], level, shift[2]),
            NodeFamily::Cycles => vec![(0, 1.0)],
        };
        let mut out = Vec::with_capacity(ds.len() * ws.len() * ks.len());
        for &(i, a) in &ds {
            for &(j, b) in &ws {
                for &(k, c) in &ks {
                    out.push(((gi, family, [i, j, k, level]), a * b * c));
                }
            }
        }
        out
    }

    /// Every node some sample's stencil needs, in key order.
    pub fn nodes(&self) -> Vec<Node> {
        let keys: Vec<NodeKey> = (0..self.places.len())
            .flat_map(|s| {
                [NodeFamily::Rotation, NodeFamily::Cycles]
                    .into_iter()
                    .flat_map(move |f| {
                        self.stencil(&self.places[s], f, CUBIC)
                            .into_iter()
                            .map(|(k, _)| k)
                    })
            })
            .collect();
        self.nodes_of(keys)
    }

    /// The nodes of one family's stencil about `pl` (of non-zero weight)
    /// that have not been computed.
    fn uncomputed<'a>(
        &'a self,
        pl: &Place,
        family: NodeFamily,
        order: Orders,
        level: i64,
    ) -> impl Iterator<Item = NodeKey> + 'a {
        self.stencil_at(pl, family, order, level)
            .into_iter()
            .filter(|(k, w)| w.abs() >= 1e-12 && !self.edges.contains_key(k))
            .map(|(k, _)| k)
    }

    /// The nodes of `keys`, each once, in key order.
    fn nodes_of(&self, mut keys: Vec<NodeKey>) -> Vec<Node> {
        keys.sort_unstable();
        keys.dedup();
        keys.into_iter().map(|k| self.node(k)).collect()
    }

    /// The node of a lattice key.
    fn node(&self, key: NodeKey) -> Node {
        let g = &self.groups[key.1.index()][key.0];
        let mut p = g.base.clone();
        let level = key.2[3];
        p.operating.depth_m = g.depth.value_at(key.2[0], level);
        p.operating.f_b_n = klbf_to_n(g.wob.value_at(key.2[1], level));
        if key.1 == NodeFamily::Rotation {
            p.formation.k_c_n_per_m = g.kc.value_at(key.2[2], level);
        }
        p.operating.omega_mr_rad_s = rpm_to_rad_s(self.lo);
        Node { key, params: p }
    }

    /// Takes computed nodes' edges.
    pub fn fill(
        &mut self,
        computed: impl IntoIterator<Item = (NodeKey, Result<NodeEdges, String>)>,
    ) {
        self.edges.extend(computed);
    }

    /// A computed node's edges (or its failure), if it has been computed.
    pub fn computed(&self, key: &NodeKey) -> Option<&Result<NodeEdges, String>> {
        self.edges.get(key)
    }

    /// One family's interpolated edges at a sample: cubic, or, where the
    /// cubic stencil's nodes differ in shape, linear between the corners
    /// of its cell on the finest level of refinement whose corners are
    /// computed ([`Atlas::refine`]), where those corners agree; on the
    /// lattice itself, cubic with the nodes shifted by one ([`shifts`]),
    /// then cubic in as many axes as agree ([`MIXED`]), down to linear (a
    /// node of zero weight, the sample on a node, does not count).
    fn family<S: Copy + PartialEq>(
        &self,
        sample: &Place,
        family: NodeFamily,
        pick: impl Fn(&NodeEdges) -> Option<&Edges<S>>,
        name: &'static str,
    ) -> Result<Edges<S>, StencilError> {
        let cubic = self.family_of(sample, family, &pick, name, CUBIC, 0, [0; 3]);
        let Err(e) = cubic else {
            return cubic;
        };
        if !e.is_change() {
            return Err(e);
        }
        for level in (1..=self.levels).rev() {
            match self.family_of(sample, family, &pick, name, [1; 3], level, [0; 3]) {
                Err(StencilError::NotComputed { .. }) => continue,
                Ok(x) => return Ok(x),
                Err(_) => return Err(e.halved(level)),
            }
        }
        // The cycles have no k_c axis to shift along.
        shifts()
            .filter(|s| family == NodeFamily::Rotation || s[2] == 0)
            .find_map(|s| {
                self.family_of(sample, family, &pick, name, CUBIC, 0, s)
                    .ok()
            })
            .or_else(|| {
                MIXED.iter().find_map(|&o| {
                    self.family_of(sample, family, &pick, name, o, 0, [0; 3])
                        .ok()
                })
            })
            .ok_or(e)
    }

    fn family_of<S: Copy + PartialEq>(
        &self,
        sample: &Place,
        family: NodeFamily,
        pick: &impl Fn(&NodeEdges) -> Option<&Edges<S>>,
        name: &'static str,
        order: Orders,
        level: i64,
        shift: Shift,
    ) -> Result<Edges<S>, StencilError> {
        let st = self.shifted(sample, family, order, level, shift);
        let mut got: Vec<(&Edges<S>, f64)> = Vec::with_capacity(st.len());
        for (key, w) in &st {
            if w.abs() < 1e-12 {
                continue;
            }
            match self.edges.get(key) {
                Some(Ok(e)) => match pick(e) {
                    Some(e) => got.push((e, *w)),
                    None => return Err(StencilError::WrongFamily { family: name }),
                },
                Some(Err(e)) => {
                    return Err(StencilError::NodeFailed {
                        family: name,
                        why: e.clone(),
                    });
                }
                None => return Err(StencilError::NotComputed { family: name }),
            }
        }
        let first = got[0].0;
        let cut: Vec<Edges<S>>;
        if let Some((other, _)) = got.iter().find(|(e, _)| !e.same_shape(first)) {
            // Along a branch, the shapes may still agree where they decide
            // the envelope's range: an edge crossing the end of where
            // steady rotation was followed, outside the range.
            let all: Vec<&Edges<S>> = got.iter().map(|g| g.0).collect();
            let Some((l, h)) = common_span(&all, self.lo, self.hi) else {
                return Err(StencilError::Changes {
                    family: name,
                    first: first.shape(),
                    other: other.shape(),
                    halved: None,
                });
            };
            cut = all.iter().map(|e| e.within(l, h)).collect();
            for (g, c) in got.iter_mut().zip(&cut) {
                g.0 = c;
            }
        }
        blend(&got, name)
    }

    /// Steady rotation's interpolated edges at sample `i`, or why they
    /// cannot be.
    pub fn rotation_at(&self, i: usize) -> Result<Edges<RotationState>, StencilError> {
        self.rotation_of(&self.places[i])
    }

    fn rotation_of(&self, pl: &Place) -> Result<Edges<RotationState>, StencilError> {
        self.family(
            pl,
            NodeFamily::Rotation,
            NodeEdges::rotation,
            "steady rotation",
        )
    }

    /// The cycles' interpolated edges at sample `i`, or why they cannot be.
    pub fn cycles_at(&self, i: usize) -> Result<Edges<bool>, StencilError> {
        self.cycles_of(&self.places[i])
    }

    fn cycles_of(&self, pl: &Place) -> Result<Edges<bool>, StencilError> {
        self.family(
            pl,
            NodeFamily::Cycles,
            NodeEdges::cycles,
            "the stick-slip cycles",
        )
    }

    /// The node of one family at exactly sample `i`'s operating point
    /// (`sample`: for a sample the lattice cannot interpolate); its key's
    /// index is the sample's.
    pub fn at_sample(&self, i: usize, family: NodeFamily, sample: &Params) -> Node {
        let mut p = sample.clone();
        p.operating.omega_mr_rad_s = rpm_to_rad_s(self.lo);
        Node {
            key: self.sample_key(i, family),
            params: p,
        }
    }

    /// The key of [`Atlas::at_sample`]'s node.
    pub fn sample_key(&self, i: usize, family: NodeFamily) -> NodeKey {
        (
            self.places[i].group[family.index()],
            family,
            [i as i64, -1, -1, -1],
        )
    }

    /// The intervals of a sample from its families' edges.
    pub fn intervals(&self, rotation: Edges<RotationState>, cycles: Edges<bool>) -> Vec<Interval> {
        intervals(&FamilyEdges { rotation, cycles }, self.lo, self.hi)
    }

    /// The WOBs (klbf) the lattice of sample `i`'s group spans: where its
    /// envelope can be interpolated at other WOBs.
    pub fn wob_span(&self, i: usize) -> (f64, f64) {
        // The cycles' lattice spans at least the rotation's WOBs (it holds
        // every lithology of the well).
        let w = &self.groups[0][self.places[i].group[0]].wob;
        (w.value(w.first), w.value(w.last))
    }

    /// Steady rotation's interpolated edges at sample `i`'s depth and k_c
    /// with another WOB (inside [`Atlas::wob_span`]), or why they cannot
    /// be; with [`Atlas::cycles_at_wob`], the intervals there
    /// ([`Atlas::intervals`]).
    pub fn rotation_at_wob(
        &self,
        i: usize,
        wob_klbf: f64,
    ) -> Result<Edges<RotationState>, StencilError> {
        self.rotation_of(&Place {
            wob_klbf,
            ..self.places[i]
        })
    }

    /// The stick-slip cycles' interpolated edges at sample `i`'s depth
    /// with another WOB (inside [`Atlas::wob_span`]), or why they cannot
    /// be: apart from steady rotation's ([`Atlas::rotation_at_wob`]) for a
    /// search that a stable cycle can answer alone (where one exists, the
    /// class is not smooth drilling whatever steady rotation does).
    pub fn cycles_at_wob(&self, i: usize, wob_klbf: f64) -> Result<Edges<bool>, StencilError> {
        self.cycles_of(&Place {
            wob_klbf,
            ..self.places[i]
        })
    }

    /// How many samples.
    pub fn len(&self) -> usize {
        self.places.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.places.is_empty()
    }
}

/// The edges interpolated from `got` (one family's edges at the nodes of
/// a stencil, all of one shape, with their weights).
fn blend<S: Copy + PartialEq>(
    got: &[(&Edges<S>, f64)],
    name: &'static str,
) -> Result<Edges<S>, StencilError> {
    let first = got[0].0;
    // The edges' speeds interpolated in their logarithm: along WOB (its
    // weights in ln WOB) the Neimark-Sacker point and the fold of
    // cycles are power laws, and along ln k_c a bounce window's speed
    // grows as sqrt(k_c), a line in ln rpm.
    let cuts: Vec<(f64, super::Bound)> = (0..first.cuts.len())
        .map(|c| {
            let rpm = if got.iter().all(|(e, _)| e.cuts[c].0 > 0.0) {
                got.iter()
                    .map(|(e, w)| w * e.cuts[c].0.ln())
                    .sum::<f64>()
                    .exp()
            } else {
                got.iter().map(|(e, w)| w * e.cuts[c].0).sum()
            };
            (rpm, first.cuts[c].1)
        })
        .collect();
    // In speed order, a family's cuts stay so (their order along a
    // branch may change in speed).
    if first.path.is_none() && cuts.windows(2).any(|w| w[1].0 < w[0].0) {
        return Err(StencilError::OutOfOrder { family: name });
    }
    let path = first.path.map(|_| {
        let at = |f: fn(&(f64, f64)) -> f64| {
            got.iter()
                .map(|(e, w)| w * e.path.as_ref().map_or(0.0, f))
                .sum()
        };
        (at(|p| p.0), at(|p| p.1))
    });
    Ok(Edges {
        cuts,
        states: first.states.clone(),
        path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifts_come_fewest_axes_first_and_each_once() {
        let all: Vec<Shift> = shifts().collect();
        assert_eq!(all.len(), 26);
        let moved = |s: &Shift| s.iter().filter(|&&x| x != 0).count();
        assert!(all[..6].iter().all(|s| moved(s) == 1), "{all:?}");
        assert!(all.windows(2).all(|w| moved(&w[0]) <= moved(&w[1])));
        let mut sorted = all.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 26);
    }
}
