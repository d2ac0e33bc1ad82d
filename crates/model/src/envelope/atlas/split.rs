//! A sample whose steady-rotation nodes differ only above some speed (a
//! bit-bounce window inside the range at some and past it at others):
//! its edges below that speed interpolated, and its own branch followed
//! from there only. The slow speeds cost about half of a branch (the
//! orbit of the surface period is longest there: at 3,000-3,700 m, 16-60
//! rpm took 0.05 s of about 0.1 s), and hold only the Neimark-Sacker
//! point, which the nodes agree on.

use super::super::edges::{Edges, RotationState};
use super::{Atlas, CUBIC, NodeFamily, blend};

/// The split lies halfway between the nodes' last common cut and the
/// lowest of the cuts past it; it is taken only where that lowest cut is
/// at least this many times the last common one, so that the sample's
/// own first differing cut, which lies between the nodes' (they are 10 %
/// of k_c and 3 klbf apart), stays well above the split.
pub const SPLIT_ROOM: f64 = 1.5;

impl Atlas {
    /// Steady rotation's edges at sample `i` up to a speed below which
    /// the nodes of its cubic stencil agree in shape (their first pieces)
    /// and above which they differ, interpolated, with that speed: the
    /// sample's own branch is needed above it only (None where the nodes
    /// differ in their first cut already, leave less room than
    /// [`SPLIT_ROOM`], or the split would not lie inside the range).
    pub fn rotation_below(&self, i: usize) -> Option<(Edges<RotationState>, f64)> {
        let st = self.shifted(&self.places[i], NodeFamily::Rotation, CUBIC, 0, [0; 3]);
        let mut got: Vec<(&Edges<RotationState>, f64)> = Vec::with_capacity(st.len());
        for (key, w) in &st {
            if w.abs() < 1e-12 {
                continue;
            }
            got.push((self.edges.get(key)?.as_ref().ok()?.rotation()?, *w));
        }
        let first = got.first()?.0;
        if got.iter().any(|(e, _)| e.states[0] != first.states[0]) {
            return None;
        }
        // The common first pieces: the same cuts' kinds and states.
        let common = (0..first.cuts.len())
            .take_while(|&k| {
                got.iter().all(|(e, _)| {
                    e.cuts.get(k).map(|c| c.1) == Some(first.cuts[k].1)
                        && e.states.get(k + 1) == Some(&first.states[k + 1])
                })
            })
            .count();
        if common == 0 || got.iter().all(|(e, _)| e.cuts.len() == common) {
            return None;
        }
        let last_common = got
            .iter()
            .map(|(e, _)| e.cuts[common - 1].0)
            .fold(f64::MIN, f64::max);
        // The lowest speed any node reaches past its common pieces (along
        // a branch a later cut may lie below an earlier one).
        let lowest_past = got
            .iter()
            .flat_map(|(e, _)| {
                e.cuts[common..]
                    .iter()
                    .map(|c| c.0)
                    .chain(e.path.map(|p| p.1))
            })
            .fold(f64::MAX, f64::min);
        if lowest_past.is_nan() || lowest_past < SPLIT_ROOM * last_common {
            return None;
        }
        let split = 0.5 * (last_common + lowest_past);
        if split >= self.hi {
            return None;
        }
        let below: Vec<Edges<RotationState>> = got
            .iter()
            .map(|(e, _)| Edges {
                cuts: e.cuts[..common].to_vec(),
                states: e.states[..=common].to_vec(),
                path: e.path.map(|p| (p.0, split)),
            })
            .collect();
        let weighted: Vec<(&Edges<RotationState>, f64)> =
            below.iter().zip(&got).map(|(e, (_, w))| (e, *w)).collect();
        let low = blend(&weighted, "steady rotation").ok()?;
        Some((low, split))
    }
}
