//! The open lattice: an [`Atlas`] without samples yet, for a log followed
//! as it is written, its axes laid through each group's first sample and
//! its nodes computed as samples need them.

use super::*;

impl Atlas {
    /// A lattice without samples yet, for a log followed as it is
    /// written: each group's depth nodes span `bounds[0]` (m) as a batch
    /// run's span its samples' depths; its WOB and k_c axes are laid
    /// through its first sample ([`Atlas::push`]) with the settings'
    /// steps, their nodes within `bounds[1]` (klbf) and `bounds[2]` (N/m);
    /// nodes are computed as samples need them ([`Atlas::missing`]).
    /// With `kc_in_steps`, k_c is taken to change in steps (a well's
    /// lithology intervals, each with its k_c): each k_c of steady
    /// rotation is then a group of its own, its samples on its k_c node
    /// (as a batch run's span the k_c values its samples have).
    pub fn open(
        settings: &AtlasSettings,
        bounds: [(f64, f64); 3],
        kc_in_steps: bool,
        lo: f64,
        hi: f64,
    ) -> Self {
        Self {
            groups: [vec![], vec![]],
            places: vec![],
            edges: BTreeMap::new(),
            lo,
            hi,
            open: Some((*settings, bounds, kc_in_steps)),
            levels: 0,
        }
    }

    /// The group key of `p` for `family` in this atlas.
    fn key_of(&self, p: &Params, family: NodeFamily) -> String {
        let mut k = group_key(p, family);
        if family == NodeFamily::Rotation && self.open.is_some_and(|o| o.2) {
            k.push_str(&format!(" k_c {}", p.formation.k_c_n_per_m));
        }
        k
    }

    /// Adds a sample after the plan (a log's new row), returning its index,
    /// or why the lattice cannot hold it: parameters of no planned group
    /// (a lithology it was not planned for, say; an open lattice lays a new
    /// group through it instead), or an operating point outside the
    /// group's nodes (interpolation would extrapolate).
    pub fn push(&mut self, p: &Params) -> Result<usize, String> {
        let mut group = [0, 0];
        let wob = n_to_klbf(p.operating.f_b_n);
        let (depth, k_c) = (p.operating.depth_m, p.formation.k_c_n_per_m);
        for family in [NodeFamily::Rotation, NodeFamily::Cycles] {
            let key = self.key_of(p, family);
            let found = self.groups[family.index()]
                .iter()
                .position(|g| self.key_of(&g.base, family) == key);
            let gi = match (found, &self.open) {
                (Some(g), _) => g,
                (None, Some((st, b, _))) => {
                    let gs = &mut self.groups[family.index()];
                    gs.push(Group {
                        base: p.clone(),
                        // The depths are known in advance (a well's
                        // plan): nodes at both ends, as a batch run's.
                        depth: Axis::new([b[0].0, b[0].1].into_iter(), st.depth_step_m, false),
                        wob: Axis::through(wob, st.wob_step_klbf, b[1].0, b[1].1, false)
                            .weighed_in_ln(),
                        kc: Axis::through(k_c, st.kc_step_rel.ln_1p(), b[2].0, b[2].1, true),
                    });
                    gs.len() - 1
                }
                (None, None) => {
                    return Err(format!(
                        "{} ({}): parameters the lattice was not planned for",
                        p.formation.lithology,
                        match family {
                            NodeFamily::Rotation => "steady rotation",
                            NodeFamily::Cycles => "the stick-slip cycles",
                        }
                    ));
                }
            };
            let g = &self.groups[family.index()][gi];
            let mut axes = vec![("depth", depth, g.depth, "m"), ("WOB", wob, g.wob, "klbf")];
            if family == NodeFamily::Rotation {
                axes.push(("k_c", k_c, g.kc, "N/m"));
            }
            for (name, v, ax, unit) in axes {
                let (lo, hi) = (ax.value(ax.first), ax.value(ax.last));
                let slack = 1e-9 * lo.abs().max(hi.abs()).max(1.0);
                if !(v >= lo - slack && v <= hi + slack) {
                    return Err(format!(
                        "{name} {v:.6} {unit} is outside the lattice's {lo:.6} to {hi:.6} {unit}"
                    ));
                }
            }
            group[family.index()] = gi;
        }
        self.places.push(Place {
            group,
            depth_m: depth,
            wob_klbf: wob,
            k_c,
        });
        Ok(self.places.len() - 1)
    }

    /// The nodes sample `i`'s stencils need (of non-zero weight) that
    /// have not been computed.
    pub fn missing(&self, i: usize) -> Vec<Node> {
        let keys: Vec<NodeKey> = [NodeFamily::Rotation, NodeFamily::Cycles]
            .into_iter()
            .flat_map(|f| self.uncomputed(&self.places[i], f, CUBIC, 0))
            .collect();
        self.nodes_of(keys)
    }

    /// The nodes not computed yet that samples near sample `i` would
    /// need: its stencils' nodes of any weight (a sample a little off it
    /// in WOB or k_c), and those of the same sample a cell deeper (the
    /// well drilled on). For computing ahead while a followed log is idle.
    pub fn ahead(&self, i: usize) -> Vec<Node> {
        let here = self.places[i];
        let mut places = vec![here];
        let g = &self.groups[0][here.group[0]];
        let deeper = here.depth_m + g.depth.step;
        if deeper <= g.depth.value(g.depth.last) {
            places.push(Place {
                depth_m: deeper,
                ..here
            });
        }
        let keys: Vec<NodeKey> = places
            .iter()
            .flat_map(|pl| {
                [NodeFamily::Rotation, NodeFamily::Cycles]
                    .into_iter()
                    .flat_map(move |f| self.stencil(pl, f, CUBIC))
            })
            .map(|(k, _)| k)
            .filter(|k| !self.edges.contains_key(k))
            .collect();
        self.nodes_of(keys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_open_lattice_lays_its_nodes_through_the_first_sample_inside_its_bounds() {
        // WOB nodes through 4.4 klbf every 3 klbf, none below 0.5 klbf.
        let ax = Axis::through(4.4, 3.0, 0.5, 1e4, false);
        assert!((ax.value(0) - 4.4).abs() < 1e-12);
        assert!(
            (ax.value(ax.first) - 1.4).abs() < 1e-12,
            "{}",
            ax.value(ax.first)
        );
        assert!(ax.value(ax.last) <= 1e4 && ax.value(ax.last) + 3.0 > 1e4);
        // A stencil near the bottom shifts up rather than below the bound.
        let st = ax.stencil(2.0, 3);
        assert_eq!(
            st.iter().map(|s| s.0).collect::<Vec<_>>(),
            vec![-1, 0, 1, 2]
        );
        // A sample's place: on the lattice inside the bounds, refused
        // outside them, a new group for a new k_c when k_c changes in
        // steps.
        let st = AtlasSettings::default();
        let mut a = Atlas::open(
            &st,
            [(1000.0, 2000.0), (0.5, 1e4), (1e3, 1e12)],
            true,
            20.0,
            200.0,
        );
        let mut p = Params::default();
        p.operating.depth_m = 1500.0;
        p.operating.f_b_n = klbf_to_n(4.4);
        assert_eq!(a.push(&p), Ok(0));
        p.operating.f_b_n = klbf_to_n(0.3);
        let e = a.push(&p).unwrap_err();
        assert!(e.contains("WOB") && e.contains("outside"), "{e}");
        p.operating.f_b_n = klbf_to_n(5.0);
        p.formation.k_c_n_per_m *= 3.0;
        assert_eq!(a.push(&p), Ok(1));
        assert_eq!(a.groups[0].len(), 2, "steady rotation: a group per k_c");
        assert_eq!(a.groups[1].len(), 1, "the cycles do not see k_c");
        // The nodes it needs (of non-zero weight): on the depth node of
        // 1,500 m (nodes at 1,000, 1,500 and 2,000 m); steady rotation's
        // group laid through it (one node); the cycles' four WOB nodes
        // about 5 klbf (1.4 to 10.4 klbf).
        let m = a.missing(1);
        let keys: Vec<NodeKey> = m.iter().map(|n| n.key).collect();
        assert_eq!(keys.len(), 1 + 4, "{keys:?}");
        assert!(keys.contains(&(1, NodeFamily::Rotation, [1, 0, 0, 0])));
        let wobs: Vec<f64> = m
            .iter()
            .filter(|n| n.key.1 == NodeFamily::Cycles)
            .map(|n| n_to_klbf(n.params.operating.f_b_n))
            .collect();
        for (w, x) in wobs.iter().zip([1.4, 4.4, 7.4, 10.4]) {
            assert!((w - x).abs() < 1e-9, "{wobs:?}");
        }
    }
}
