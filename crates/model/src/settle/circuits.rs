//! Whether the section points have stopped drifting without closing: the
//! blocks of returns and the circuits of a slowly traced torus (see the
//! parent module's documentation, "Settled without a period").

use super::{RECURRENCE_RETURNS, STATIONARY_RETURNS, SectionObserver, about_table_speed};

impl SectionObserver {
    /// Whether the section points have stopped drifting without closing:
    /// over blocks of [`STATIONARY_RETURNS`] returns, or over the last two
    /// circuits of a slowly traced closed curve ([`Self::on_circuits`]):
    /// the duration of a circuit (zero for the blocks), s.
    pub(super) fn stationary(&self) -> Option<f64> {
        if self.blocks_agree(STATIONARY_RETURNS) && self.leaves_table_speed(2 * STATIONARY_RETURNS)
        {
            return Some(0.0);
        }
        let c = self.circuit().filter(|&c| self.on_circuits(c))?;
        let n = self.points.len();
        Some(self.points[n - 1].0 - self.points[n - 1 - c].0)
    }

    /// Whether the bit speed over the last `m` returns left the table speed
    /// by more than [`super::SAME_SPEED`] of it ([`about_table_speed`] not).
    /// Closer, the motion is smooth
    /// drilling about steady rotation, whose section points trace the
    /// forced response's own closed curve wherever a torsional mode beats
    /// with it; while that mode decays (for minutes at light damping) two
    /// blocks or two circuits can agree within the tolerance, so there
    /// only the period test (or the cap) decides.
    fn leaves_table_speed(&self, m: usize) -> bool {
        let n = self.speed_ranges.len();
        let (lo, hi) = self.speed_ranges[n.saturating_sub(m)..]
            .iter()
            .fold((0.0f64, 0.0f64), |(lo, hi), r| (lo.min(r.0), hi.max(r.1)));
        !about_table_speed(self.omega + lo, self.omega + hi, self.omega)
    }

    /// Whether the last two circuits of `c` returns trace the same closed
    /// curve: in every coordinate the same mean (within the tolerance) and
    /// the same extent (within the tolerance plus 10 %: a block of whole
    /// returns catches a sharp extreme of the curve or misses it), the
    /// same length (the summed steps between returns, within 5 %: on a
    /// slow approach to an orbit it shrinks), an extent of at least five
    /// tolerances summed over the coordinates (a smaller curve is left to
    /// the period test), a bit speed that leaves the table speed by more
    /// than [`super::SAME_SPEED`] ([`Self::leaves_table_speed`]), and no period of
    /// k returns, k from 2 to [`super::Settle::max_period_returns`],
    /// showing through (points k returns apart closer than a quarter of the
    /// smallest step between successive
    /// returns: an orbit of period k, perhaps still converging, which
    /// recurs at every multiple of k).
    fn on_circuits(&self, c: usize) -> bool {
        let n = self.points.len();
        if n < 2 * c + self.max_k {
            return false;
        }
        let (a, b) = (&self.points[n - 2 * c..n - c], &self.points[n - c..]);
        let block = |pts: &[(f64, [f64; 3])]| {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            let mut sum = [0.0; 3];
            for (_, p) in pts {
                for i in 0..3 {
                    lo[i] = lo[i].min(p[i]);
                    hi[i] = hi[i].max(p[i]);
                    sum[i] += p[i];
                }
            }
            (
                sum.map(|v| v / pts.len() as f64),
                [0, 1, 2].map(|i| hi[i] - lo[i]),
            )
        };
        let ((ma, ra), (mb, rb)) = (block(a), block(b));
        if rb.iter().sum::<f64>() < 5.0 * self.tolerance {
            return false;
        }
        if !self.leaves_table_speed(2 * c) {
            return false;
        }
        let same = |i: usize| {
            (ma[i] - mb[i]).abs() < self.tolerance
                && (ra[i] - rb[i]).abs() < self.tolerance + 0.1 * ra[i].max(rb[i])
        };
        let length = |pts: &[(f64, [f64; 3])]| -> f64 {
            pts.windows(2)
                .map(|w| Self::distance(&w[0].1, &w[1].1))
                .sum()
        };
        if !(0..3).all(same) || length(b) < 0.95 * length(a) {
            return false;
        }
        let lag = |i: usize, k: usize| Self::distance(&self.points[i].1, &self.points[i - k].1);
        let step = (n - c..n).map(|i| lag(i, 1)).fold(f64::INFINITY, f64::min);
        !(2..=self.max_k).any(|k| (n - c..n).all(|i| lag(i, k) < 0.25 * step))
    }

    /// Whether the last `m` points and the `m` before them have the same
    /// mean (within the tolerance) and the same extent (within the
    /// tolerance plus 5 %) in every coordinate, and their steps between
    /// returns do not shrink by more than a tenth from one block to the
    /// next (as they do on a slow approach to a periodic orbit).
    fn blocks_agree(&self, m: usize) -> bool {
        let n = self.points.len();
        if m == 0 || n < 2 * m {
            return false;
        }
        let stats = |block: &[(f64, [f64; 3])], c: usize| {
            let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for (_, p) in block {
                lo = lo.min(p[c]);
                hi = hi.max(p[c]);
                sum += p[c];
            }
            (sum / block.len() as f64, hi - lo)
        };
        let (a, b) = (&self.points[n - 2 * m..n - m], &self.points[n - m..]);
        let steps = |block: &[(f64, [f64; 3])]| -> f64 {
            block
                .windows(2)
                .map(|w| Self::distance(&w[0].1, &w[1].1))
                .sum()
        };
        if steps(b) < 0.9 * steps(a) {
            return false;
        }
        (0..3).all(|c| {
            let ((ma, ra), (mb, rb)) = (stats(a, c), stats(b, c));
            (ma - mb).abs() < self.tolerance && (ra - rb).abs() < self.tolerance + 0.05 * ra.max(rb)
        })
    }

    /// The number of returns of one circuit of a closed curve traced
    /// slowly (a torus whose section points advance a little along it at
    /// each return): where each of the last [`RECURRENCE_RETURNS`] points
    /// came back within the tolerance of the polyline of earlier returns
    /// (the segment between two successive ones) after leaving twice the
    /// tolerance's distance, more than [`super::Settle::max_period_returns`]
    /// returns back, and those lags agree within two returns: the newest
    /// lag. Recurrence alone is not settling (a slowly contracting spiral
    /// recurs too); [`Self::on_circuits`] decides.
    fn circuit(&self) -> Option<usize> {
        let n = self.recurrence.len();
        if n < RECURRENCE_RETURNS {
            return None;
        }
        let last = &self.recurrence[n - RECURRENCE_RETURNS..];
        let (lo, hi) = last
            .iter()
            .fold((u32::MAX, 0), |(lo, hi), &c| (lo.min(c), hi.max(c)));
        (lo > 0 && hi - lo <= 2).then_some(self.recurrence[n - 1] as usize)
    }

    /// The recurrence lag of the newest point (0: none): the most recent
    /// segment of earlier returns, ending more than
    /// [`super::Settle::max_period_returns`] returns back, within the tolerance of
    /// it, once the points in between have gone twice the tolerance away.
    pub(super) fn recurrence_lag(&self) -> u32 {
        let n = self.points.len();
        let p = &self.points[n - 1].1;
        let mut away = 0.0f64;
        // Segments (j, j + 1), newest first; the points after j + 1 first.
        for i in (n.saturating_sub(self.max_k + 1)..n - 1).rev() {
            away = away.max(Self::distance(p, &self.points[i].1));
        }
        for j in (0..n.saturating_sub(self.max_k + 2)).rev() {
            let (a, b) = (&self.points[j].1, &self.points[j + 1].1);
            away = away.max(Self::distance(p, b));
            if away > 2.0 * self.tolerance && segment_distance(p, a, b) < self.tolerance {
                return (n - 1 - j) as u32;
            }
        }
        0
    }
}

/// The distance of `p` to the segment from `a` to `b`.
fn segment_distance(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let u = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + u * ab[0], a[1] + u * ab[1], a[2] + u * ab[2]];
    SectionObserver::distance(p, &q)
}
