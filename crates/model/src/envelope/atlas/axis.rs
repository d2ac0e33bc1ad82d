//! One axis of an atlas's lattice and its Lagrange stencils.

/// One axis of a lattice: nodes `first..=last` at `origin + i step` (in
/// ln where `log`). Its Lagrange weights are in the nodes' values, or in
/// their logarithms where `log` or `weights_in_ln` (nodes evenly spaced in
/// the value, weighed in its logarithm: WOB, along which the edges are
/// power laws).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Axis {
    pub(super) origin: f64,
    pub(super) step: f64,
    pub(super) first: i64,
    pub(super) last: i64,
    pub(super) log: bool,
    pub(super) weights_in_ln: bool,
}

impl Axis {
    pub(super) fn new(values: impl Iterator<Item = f64> + Clone, step: f64, log: bool) -> Self {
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
            weights_in_ln: false,
        }
    }

    /// The same nodes, weighed in the logarithm of their values (where
    /// every node is positive; in the values where not).
    pub(super) fn weighed_in_ln(self) -> Self {
        Self {
            weights_in_ln: true,
            ..self
        }
    }

    /// An axis through `at` every `step`, its nodes covering `lo..=hi`
    /// (in the axis's own values): for samples not known in advance.
    pub(super) fn through(at: f64, step: f64, lo: f64, hi: f64, log: bool) -> Self {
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
            weights_in_ln: false,
        }
    }

    pub(super) fn value(&self, i: i64) -> f64 {
        self.value_at(i, 0)
    }

    /// Node `i` of the axis refined `level` times (each halves the step).
    pub(super) fn value_at(&self, i: i64, level: i64) -> f64 {
        let u = self.origin + i as f64 * self.step / (1i64 << level) as f64;
        if self.log { u.exp() } else { u }
    }

    /// The `order + 1` nodes about `x` (fewer where the axis has fewer)
    /// and their Lagrange weights.
    #[cfg(test)]
    pub(super) fn stencil(&self, x: f64, order: i64) -> Vec<(i64, f64)> {
        self.stencil_at(x, order, 0)
    }

    /// [`Axis::stencil`] on the axis refined `level` times.
    #[cfg(test)]
    pub(super) fn stencil_at(&self, x: f64, order: i64, level: i64) -> Vec<(i64, f64)> {
        self.shifted(x, order, level, 0)
    }

    /// [`Axis::stencil_at`] with its nodes `shift` places along, as far as
    /// the cell about `x` stays inside them (a cubic's by one: `x` then
    /// lies in its first or last cell, still interpolated, never
    /// extrapolated).
    pub(super) fn shifted(&self, x: f64, order: i64, level: i64, shift: i64) -> Vec<(i64, f64)> {
        let scale = 1i64 << level;
        let (first, last) = (self.first * scale, self.last * scale);
        let u = ((if self.log { x.ln() } else { x }) - self.origin) / (self.step / scale as f64);
        let width = (last - first + 1).min(order + 1);
        let shift = shift.clamp((2 - width + (width - 1) / 2).min(0), (width - 1) / 2);
        let start = (u.floor() as i64 - (width - 1) / 2 + shift).clamp(first, last + 1 - width);
        let nodes: Vec<i64> = (start..start + width).collect();
        // The coordinates the weights are taken in: the index (evenly
        // spaced in the value, or in its ln where `log`), or the ln of the
        // nodes' values.
        let values: Vec<f64> = nodes.iter().map(|&i| self.value_at(i, level)).collect();
        let in_ln = self.weights_in_ln && !self.log && x > 0.0 && values.iter().all(|&v| v > 0.0);
        let (coords, at): (Vec<f64>, f64) = if in_ln {
            (values.iter().map(|v| v.ln()).collect(), x.ln())
        } else {
            (nodes.iter().map(|&i| i as f64).collect(), u)
        };
        nodes
            .iter()
            .enumerate()
            .map(|(a, &i)| {
                let w = (0..coords.len())
                    .filter(|&b| b != a)
                    .map(|b| (at - coords[b]) / (coords[a] - coords[b]))
                    .product();
                (i, w)
            })
            .collect()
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
        // Shifted by one either way: still a cubic's nodes about x, still
        // exact on the cubic; a linear stencil cannot shift (it would
        // extrapolate).
        for x in [8.5, 11.3, 13.3] {
            let centred = ax.stencil(x, 3);
            for shift in [-1, 1] {
                let st = ax.shifted(x, 3, 0, shift);
                assert_eq!(st[0].0, centred[0].0 + shift, "{x} {shift}");
                let (a, b) = (ax.value(st[0].0), ax.value(st[3].0));
                assert!(a <= x && x <= b, "{x} {shift}: {a}..{b}");
                let v: f64 = st.iter().map(|(i, w)| w * f(ax.value(*i))).sum();
                assert!((v - f(x)).abs() < 1e-9 * f(x).abs().max(1.0), "{x}: {v}");
            }
            assert_eq!(ax.shifted(x, 1, 0, 1), ax.stencil(x, 1));
        }
        // At the axis's ends a shift is as far as the nodes go.
        assert_eq!(ax.shifted(2.5, 3, 0, -1), ax.stencil(2.5, 3));
        // Weighed in ln x, the log of a power law interpolates exactly
        // (the Neimark-Sacker point and the fold of cycles along WOB);
        // weighed in x it does not.
        let lw = ax.weighed_in_ln();
        let g = |x: f64| (3.0 * x.powf(0.7)).ln();
        for x in [2.5, 8.5, 13.3] {
            let at = |a: &Axis| -> f64 {
                a.shifted(x, 3, 0, 0)
                    .iter()
                    .map(|(i, w)| w * g(a.value(*i)))
                    .sum()
            };
            assert!((at(&lw) - g(x)).abs() < 1e-12, "{x}: {}", at(&lw) - g(x));
            assert!((at(&ax) - g(x)).abs() > 1e-6, "{x}");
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
