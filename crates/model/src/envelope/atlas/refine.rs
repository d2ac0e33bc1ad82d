//! Refinement of an atlas's cells where the shapes of their nodes differ
//! ([`Atlas::refine`]).

use super::*;

impl Atlas {
    /// One more level of refinement: the nodes (not computed yet) at the
    /// corners of the cell, its steps halved once more, about every sample
    /// where a family's cubic stencil's nodes differ in shape (an edge
    /// appears, or two meet, about it). There the sample's edges are
    /// linear between those corners where they agree, with a quarter of
    /// the error of the level before; where they still do not, the family
    /// is computed at the sample.
    pub fn refine(&mut self) -> Vec<Node> {
        self.levels += 1;
        let level = self.levels;
        let mut keys: Vec<NodeKey> = Vec::new();
        for pl in &self.places {
            for f in [NodeFamily::Rotation, NodeFamily::Cycles] {
                if self.cubic_changes(pl, f) {
                    keys.extend(self.uncomputed(pl, f, [1; 3], level));
                }
            }
        }
        self.nodes_of(keys)
    }

    /// Whether a family's cubic stencil about `pl` has nodes of
    /// different shapes.
    fn cubic_changes(&self, pl: &Place, family: NodeFamily) -> bool {
        let r = match family {
            NodeFamily::Rotation => self
                .family_of(
                    pl,
                    family,
                    &NodeEdges::rotation,
                    "steady rotation",
                    CUBIC,
                    0,
                    [0; 3],
                )
                .map(|_| ()),
            NodeFamily::Cycles => self
                .family_of(
                    pl,
                    family,
                    &NodeEdges::cycles,
                    "the stick-slip cycles",
                    CUBIC,
                    0,
                    [0; 3],
                )
                .map(|_| ()),
        };
        r.is_err_and(|e| e.is_change())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refined_stencil_halves_the_cell_and_keeps_the_lattice_nodes() {
        let ax = Axis::new([2.0, 20.0].into_iter(), 3.2, false);
        let h = ax.step;
        for level in 1..=3 {
            let scale = 1i64 << level;
            // The lattice's nodes are every `scale`-th node of the level.
            for i in 0..=ax.last {
                assert!((ax.value_at(i * scale, level) - ax.value(i)).abs() < 1e-12);
            }
            for x in [2.0, 2.3, 7.1, 13.3, 19.95, 20.0] {
                let st = ax.stencil_at(x, 1, level);
                assert_eq!(st.len(), 2);
                let (a, b) = (ax.value_at(st[0].0, level), ax.value_at(st[1].0, level));
                // The cell about x, its width the step halved `level` times,
                // inside the lattice's ends.
                assert!(a <= x + 1e-12 && x <= b + 1e-12, "{x}: {a}..{b}");
                assert!((b - a - h / scale as f64).abs() < 1e-12);
                assert!(a >= 2.0 - 1e-12 && b <= 20.0 + 1e-12);
                // Linear weights reproduce a line.
                let f = |x: f64| 3.0 * x - 1.0;
                let v: f64 = st.iter().map(|(i, w)| w * f(ax.value_at(*i, level))).sum();
                assert!((v - f(x)).abs() < 1e-9, "{x}: {v}");
            }
        }
    }
}
