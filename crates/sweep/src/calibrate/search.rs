//! The search on the unit cube: a seeded Latin hypercube and Nelder-Mead
//! with clamped points. Objective evaluations of one simplex step that do
//! not depend on each other (the first simplex, a shrink) run in parallel
//! on the caller's rayon pool.

use rayon::prelude::*;

/// The seeded generator of the model's census, shared (reproducible
/// samples).
pub use drillsweep_model::census::SplitMix64 as Rng;

/// A Latin hypercube of `n` points in `[0, 1]^d`.
pub fn latin_hypercube(n: usize, d: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut pts = vec![vec![0.0; d]; n];
    for k in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (rng.next_f64() * (i + 1) as f64) as usize;
            perm.swap(i, j.min(i));
        }
        for (i, p) in pts.iter_mut().enumerate() {
            p[k] = (perm[i] as f64 + rng.next_f64()) / n as f64;
        }
    }
    pts
}

/// Nelder-Mead on the unit cube (points clamped), `max_evals` evaluations.
pub fn nelder_mead(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    x0: &[f64],
    step: f64,
    max_evals: usize,
) -> (Vec<f64>, f64) {
    let d = x0.len();
    let clamp = |x: Vec<f64>| {
        x.into_iter()
            .map(|v| v.clamp(0.0, 1.0))
            .collect::<Vec<f64>>()
    };
    let mut simplex: Vec<Vec<f64>> = vec![x0.to_vec()];
    for k in 0..d {
        let mut x = x0.to_vec();
        x[k] = if x[k] + step <= 1.0 {
            x[k] + step
        } else {
            x[k] - step
        };
        simplex.push(x);
    }
    let mut vals: Vec<f64> = simplex.par_iter().map(|x| f(x)).collect();
    let mut evals = d + 1;
    while evals < max_evals {
        let mut order: Vec<usize> = (0..=d).collect();
        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        simplex = order.iter().map(|&i| simplex[i].clone()).collect();
        vals = order.iter().map(|&i| vals[i]).collect();
        if vals[d] - vals[0] < 1e-6 {
            break;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|k| simplex[..d].iter().map(|x| x[k]).sum::<f64>() / d as f64)
            .collect();
        let along = |t: f64| {
            clamp(
                (0..d)
                    .map(|k| centroid[k] + t * (simplex[d][k] - centroid[k]))
                    .collect(),
            )
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            if fe < fr {
                simplex[d] = xe;
                vals[d] = fe;
            } else {
                simplex[d] = xr;
                vals[d] = fr;
            }
        } else if fr < vals[d - 1] {
            simplex[d] = xr;
            vals[d] = fr;
        } else {
            let xc = if fr < vals[d] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            evals += 1;
            if fc < vals[d].min(fr) {
                simplex[d] = xc;
                vals[d] = fc;
            } else {
                // Shrink towards the best point.
                let best = simplex[0].clone();
                let shrunk: Vec<Vec<f64>> = simplex[1..]
                    .iter()
                    .map(|x| (0..d).map(|k| best[k] + 0.5 * (x[k] - best[k])).collect())
                    .collect();
                let fs: Vec<f64> = shrunk.par_iter().map(|x| f(x)).collect();
                evals += d;
                for (i, (x, v)) in shrunk.into_iter().zip(fs).enumerate() {
                    simplex[i + 1] = x;
                    vals[i + 1] = v;
                }
            }
        }
    }
    let i = (0..=d)
        .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
        .expect("simplex");
    (simplex[i].clone(), vals[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_the_rosenbrock_minimum() {
        // Rosenbrock on [-2, 2]^2 mapped to the unit cube: minimum 0 at
        // (1, 1), i.e. u = (0.75, 0.75).
        let f = |u: &[f64]| {
            let (x, y) = (-2.0 + 4.0 * u[0], -2.0 + 4.0 * u[1]);
            (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
        };
        let (u, v) = nelder_mead(&f, &[0.3, 0.6], 0.1, 2000);
        assert!(v < 1e-6, "f = {v}");
        assert!(
            (u[0] - 0.75).abs() < 1e-3 && (u[1] - 0.75).abs() < 1e-3,
            "{u:?}"
        );
    }

    #[test]
    fn nelder_mead_stops_at_the_bound() {
        // Unconstrained minimum at (1.5, 0.3): on the cube, (1, 0.3) with 0.25.
        let f = |u: &[f64]| (u[0] - 1.5).powi(2) + (u[1] - 0.3).powi(2);
        let (u, v) = nelder_mead(&f, &[0.5, 0.5], 0.1, 500);
        assert!((v - 0.25).abs() < 1e-6, "f = {v}");
        assert!(
            (u[0] - 1.0).abs() < 1e-6 && (u[1] - 0.3).abs() < 1e-3,
            "{u:?}"
        );
    }

    #[test]
    fn latin_hypercube_has_one_point_per_stratum() {
        let pts = latin_hypercube(16, 3, &mut Rng(7));
        for k in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[k] * 16.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..16).collect::<Vec<_>>());
        }
    }
}
