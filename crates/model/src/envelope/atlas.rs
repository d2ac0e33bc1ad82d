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

use super::Interval;
use super::edges::{Edges, FamilyEdges, RotationState, common_span, intervals};
use crate::params::Params;
use crate::units::{klbf_to_n, n_to_klbf, rpm_to_rad_s};

mod node;
mod open;
mod refine;

pub use self::node::{
    Node, NodeEdges, NodeFamily, NodeKey, ROTATION_ABOVE, ROTATION_BELOW, node_edges,
    rotation_settings,
};

/// The lattice spacings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AtlasSettings {
    /// Depth between nodes, m.
    pub depth_step_m: f64,
    /// WOB between nodes, klbf.
    pub wob_step_klbf: f64,
    /// k_c between nodes of steady rotation, relative (nodes evenly
    /// spaced in ln k_c).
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
            kc_step_rel: 0.1,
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

/// One axis of a lattice: nodes `first..=last` at `origin + i step` (in
/// ln where `log`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    origin: f64,
    step: f64,
    first: i64,
    last: i64,
    log: bool,
}

impl Axis {
    fn new(values: impl Iterator<Item = f64> + Clone, step: f64, log: bool) -> Self {
        let t = |v: f64| if log { v.ln() } else { v };
        let lo = values.clone().map(t).fold(f64::INFINITY, f64::min);
        let hi = values.map(t).fold(f64::NEG_INFINITY, f64::max);
        // Whole cells from the lowest sample to the highest, no wider than
        // `step`: the end nodes are the samples' extremes.
        let last = ((hi - lo) / step - 1e-9).ceil().max(0.0) as i64;
        Self {
            origin: lo,
            step: if last > 0 {
                (hi - lo) / last as f64
            } else {
                step
            },
            first: 0,
            last,
            log,
        }
    }

    /// An axis through `at` every `step`, its nodes covering `lo..=hi`
    /// (in the axis's own values): for samples not known in advance.
    fn through(at: f64, step: f64, lo: f64, hi: f64, log: bool) -> Self {
        let t = |v: f64| if log { v.ln() } else { v };
        let origin = t(at);
        // Nodes inside `lo..=hi` only, at least the one at `at`.
        let first = (((t(lo) - origin) / step) + 1e-9).ceil().min(0.0) as i64;
        let last = (((t(hi) - origin) / step) - 1e-9).floor().max(0.0) as i64;
        Self {
            origin,
            step,
            first,
            last,
            log,
        }
    }

    fn value(&self, i: i64) -> f64 {
        self.value_at(i, 0)
    }

    /// Node `i` of the axis refined `level` times (each halves the step).
    fn value_at(&self, i: i64, level: i64) -> f64 {
        let u = self.origin + i as f64 * self.step / (1i64 << level) as f64;
        if self.log { u.exp() } else { u }
    }

    /// The `order + 1` nodes about `x` (fewer where the axis has fewer)
    /// and their Lagrange weights.
    #[cfg(test)]
    fn stencil(&self, x: f64, order: i64) -> Vec<(i64, f64)> {
        self.stencil_at(x, order, 0)
    }

    /// [`Axis::stencil`] on the axis refined `level` times.
    fn stencil_at(&self, x: f64, order: i64, level: i64) -> Vec<(i64, f64)> {
        let scale = 1i64 << level;
        let (first, last) = (self.first * scale, self.last * scale);
        let u = ((if self.log { x.ln() } else { x }) - self.origin) / (self.step / scale as f64);
        let width = (last - first + 1).min(order + 1);
        let start = (u.floor() as i64 - (width - 1) / 2).clamp(first, last + 1 - width);
        let nodes: Vec<i64> = (start..start + width).collect();
        nodes
            .iter()
            .map(|&i| {
                let w = nodes
                    .iter()
                    .filter(|&&j| j != i)
                    .map(|&j| (u - j as f64) / (i - j) as f64)
                    .product();
                (i, w)
            })
            .collect()
    }
}

/// The interpolation's order in each axis (depth, WOB, k_c).
type Orders = [i64; 3];

/// Cubic in every axis: the interpolation where the stencil's nodes agree.
const CUBIC: Orders = [3; 3];

/// Where they do not: cubic in two axes or one and linear in the others,
/// the first whose nodes agree (an edge that moves with one axis only,
/// as the Neimark-Sacker point with WOB, stays cubic in it), then linear.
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
                        wob: Axis::new(at(|p| p.wob_klbf), settings.wob_step_klbf, false),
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
        let gi = pl.group[family.index()];
        let g = &self.groups[family.index()][gi];
        let ds = g.depth.stencil_at(pl.depth_m, order[0], level);
        let ws = g.wob.stencil_at(pl.wob_klbf, order[1], level);
        let ks = match family {
            NodeFamily::Rotation => g.kc.stencil_at(pl.k_c, order[2], level),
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
    /// lattice itself, cubic in as many axes as agree ([`MIXED`]), down
    /// to linear (a node of zero weight, the sample on a node, does not
    /// count).
    fn family<S: Copy + PartialEq>(
        &self,
        sample: &Place,
        family: NodeFamily,
        pick: impl Fn(&NodeEdges) -> Option<&Edges<S>>,
        name: &str,
    ) -> Result<Edges<S>, String> {
        let cubic = self.family_of(sample, family, &pick, name, CUBIC, 0);
        let Err(e) = cubic else {
            return cubic;
        };
        if !e.contains("changes") {
            return Err(e);
        }
        for level in (1..=self.levels).rev() {
            match self.family_of(sample, family, &pick, name, [1; 3], level) {
                Err(m) if m.contains("not computed") => continue,
                Ok(x) => return Ok(x),
                Err(_) => return Err(format!("{e}, and in its cell halved {level} times")),
            }
        }
        MIXED
            .iter()
            .find_map(|&o| self.family_of(sample, family, &pick, name, o, 0).ok())
            .ok_or(e)
    }

    fn family_of<S: Copy + PartialEq>(
        &self,
        sample: &Place,
        family: NodeFamily,
        pick: &impl Fn(&NodeEdges) -> Option<&Edges<S>>,
        name: &str,
        order: Orders,
        level: i64,
    ) -> Result<Edges<S>, String> {
        let st = self.stencil_at(sample, family, order, level);
        let mut got: Vec<(&Edges<S>, f64)> = Vec::with_capacity(st.len());
        for (key, w) in &st {
            if w.abs() < 1e-12 {
                continue;
            }
            match self.edges.get(key) {
                Some(Ok(e)) => match pick(e) {
                    Some(e) => got.push((e, *w)),
                    None => return Err(format!("{name}: a node of the wrong family")),
                },
                Some(Err(e)) => return Err(format!("{name}: a node failed: {e}")),
                None => return Err(format!("{name}: a node was not computed")),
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
                return Err(format!(
                    "{name} changes between the nodes about it ({} against {})",
                    first.shape(),
                    other.shape()
                ));
            };
            cut = all.iter().map(|e| e.within(l, h)).collect();
            for (g, c) in got.iter_mut().zip(&cut) {
                g.0 = c;
            }
        }
        let first = got[0].0;
        let cuts: Vec<(f64, super::Bound)> = (0..first.cuts.len())
            .map(|c| {
                let rpm = got.iter().map(|(e, w)| w * e.cuts[c].0).sum();
                (rpm, first.cuts[c].1)
            })
            .collect();
        // In speed order, a family's cuts stay so (their order along a
        // branch may change in speed).
        if first.path.is_none() && cuts.windows(2).any(|w| w[1].0 < w[0].0) {
            return Err(format!("{name}: interpolated edges out of order"));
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

    /// Steady rotation's interpolated edges at sample `i`, or why they
    /// cannot be.
    pub fn rotation_at(&self, i: usize) -> Result<Edges<RotationState>, String> {
        self.rotation_of(&self.places[i])
    }

    fn rotation_of(&self, pl: &Place) -> Result<Edges<RotationState>, String> {
        self.family(
            pl,
            NodeFamily::Rotation,
            NodeEdges::rotation,
            "steady rotation",
        )
    }

    /// The cycles' interpolated edges at sample `i`, or why they cannot be.
    pub fn cycles_at(&self, i: usize) -> Result<Edges<bool>, String> {
        self.cycles_of(&self.places[i])
    }

    fn cycles_of(&self, pl: &Place) -> Result<Edges<bool>, String> {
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

    /// The intervals at sample `i`'s depth and k_c with another WOB
    /// (inside [`Atlas::wob_span`]), interpolated, or why they cannot be.
    pub fn at_wob(&self, i: usize, wob_klbf: f64) -> Result<Vec<Interval>, String> {
        let pl = Place {
            wob_klbf,
            ..self.places[i]
        };
        Ok(self.intervals(self.rotation_of(&pl)?, self.cycles_of(&pl)?))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stencil_reproduces_cubics_and_stays_inside_the_nodes() {
        let ax = Axis::new([2.0, 20.0].into_iter(), 3.2, false);
        assert_eq!(ax.last, 6);
        assert_eq!((ax.value(0), ax.value(6)), (2.0, 20.0));
        let f = |x: f64| 0.3 * x * x * x - 2.0 * x * x + x - 7.0;
        for x in [2.0, 2.5, 7.1, 13.3, 19.9, 20.0] {
            let st = ax.stencil(x, 3);
            assert_eq!(st.len(), 4);
            assert!(st.iter().all(|(i, _)| (0..=6).contains(i)));
            let v: f64 = st.iter().map(|(i, w)| w * f(ax.value(*i))).sum();
            assert!(
                (v - f(x)).abs() < 1e-9 * f(x).abs().max(1.0),
                "{x}: {v} vs {}",
                f(x)
            );
        }
        // One value: one node, weight one.
        let one = Axis::new([5.0, 5.0].into_iter(), 3.0, false);
        assert_eq!(one.stencil(5.0, 3), vec![(0, 1.0)]);
        // Linear: the two nodes about x.
        let st = ax.stencil(7.1, 1);
        assert_eq!(st.iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 2]);
        // In ln: evenly spaced ratios of at most 1.1, the ends the extremes.
        let lg = Axis::new([1e7, 2e7].into_iter(), 0.1f64.ln_1p(), true);
        let r = lg.value(1) / lg.value(0);
        assert!(r <= 1.1 && r > 1.05, "{r}");
        assert!((lg.value(2) / lg.value(1) - r).abs() < 1e-12);
        assert!((lg.value(0) - 1e7).abs() < 1e-3 && (lg.value(lg.last) - 2e7).abs() < 1e-3);
    }
}
