//! The envelope at every sample of a well
//! ([`drillsweep_model::envelope::atlas`]): the families' edges computed
//! at the nodes about the samples (in parallel), each sample's intervals
//! interpolated between its nodes, and the samples the atlas leaves (an
//! edge that appears or meets another between the nodes, a node that
//! failed) computed in full, with the reason. `--verify-samples N`
//! computes N seeded random samples in full as well and compares.

use anyhow::Result;
use drillsweep_model::census::SplitMix64;
use drillsweep_model::envelope::atlas::{
    Atlas, AtlasSettings, Node, NodeEdges, NodeFamily, NodeKey, node_edges,
};
use drillsweep_model::envelope::edges::{Edges, RotationState};
use drillsweep_model::envelope::{
    Bound, EnvelopeClass, Interval, LOBED_IN_PLAY, StickSlipEdge, flat_fold_in_play, lobed_edges,
    lobed_end_by_runs,
};
use drillsweep_model::units::{n_to_klbf, rpm_to_rad_s};
use rayon::prelude::*;

use super::pairs::{Method, Row, pair, settings_of};
use super::spec::Job;
use crate::run::exec::progress_bar;

/// A tracked sample computed in full as well, and how the two compare.
#[derive(Debug, Clone)]
pub struct Verified {
    /// The sample's index.
    pub pair: u32,
    /// Its depth, m.
    pub depth_m: f64,
    /// The rig's speed there, rpm.
    pub rig_rpm: f64,
    /// The class at the rig's speed: tracked, full.
    pub class_tracked: Option<&'static str>,
    /// See `class_tracked`.
    pub class_full: Option<&'static str>,
    /// Whether both have the same intervals (classes and bounds, in order).
    pub same_intervals: bool,
    /// With the same intervals, the largest difference of an interval's
    /// end, rpm.
    pub max_edge_diff_rpm: Option<f64>,
    /// With the same intervals, what bounds the end that differs most.
    pub worst_edge: Option<&'static str>,
    /// With different intervals, how they differ ([`difference`]).
    pub difference: Option<String>,
    /// Why the full envelope failed.
    pub error: Option<String>,
    /// The full envelope's census check points, and of them those that
    /// disagree with their interval's class.
    pub check_points: u32,
    /// See `check_points`.
    pub check_disagreements: u32,
}

/// A tracked run's rows and account.
pub struct Tracked {
    /// The rows, in sample order.
    pub rows: Vec<Row>,
    /// What the run did.
    pub info: TrackedInfo,
}

/// What a tracked run did.
#[derive(Debug, Clone)]
pub struct TrackedInfo {
    /// The lattice spacings.
    pub atlas: AtlasSettings,
    /// Nodes computed, and of them failed.
    pub nodes: usize,
    /// See `nodes`.
    pub nodes_failed: usize,
    /// Samples with a family computed at the sample.
    pub full: usize,
    /// Samples whose rig speed lies where the lobed model's own
    /// stick-slip edge could change its class ([`flat_fold_in_play`]),
    /// and of them those whose lobed edge was computed at the sample (all
    /// of them with `--stick-slip-edge torus` or `runs`, none with the
    /// flat edge).
    pub lobed: [usize; 2],
    /// The verified samples.
    pub verified: Vec<Verified>,
    /// Each sample's advice on WOB ([`smooth_wob_down`]).
    pub wob_down: Vec<Option<(f64, Bound)>>,
    /// Seconds on the nodes, on the samples (interpolation and the full
    /// ones), on the verification.
    pub cost_s: [f64; 3],
}

/// The `smooth_only` interval of `ivs` holding `rpm`, if any.
fn smooth_holding(ivs: impl IntoIterator<Item = Interval>, rpm: f64) -> Option<Interval> {
    ivs.into_iter()
        .find(|iv| iv.class == EnvelopeClass::SmoothOnly && rpm >= iv.rpm_from && rpm <= iv.rpm_to)
}

/// The flat cycles' fold near which the lobed model's edge could change
/// the class of a sample's `rows` at the rig's speed `rig_rpm`
/// ([`flat_fold_in_play`]).
pub(crate) fn fold_in_play(rows: &[Row], rig_rpm: f64) -> Option<f64> {
    let ivs: Vec<Interval> = rows.iter().filter_map(|r| r.interval).collect();
    flat_fold_in_play(&ivs, rig_rpm)
}

fn class_at(rpm: f64, ivs: &[Interval]) -> Option<&'static str> {
    ivs.iter()
        .find(|i| rpm >= i.rpm_from && rpm <= i.rpm_to)
        .map(|i| i.class.as_str())
}

/// Computes the tracked envelope of the job's samples on `threads`
/// workers.
pub fn compute(job: &Job, atlas: &AtlasSettings, threads: Option<usize>) -> Result<Tracked> {
    let stretches = job.well.as_deref().unwrap_or(&[]);
    let samples: Vec<_> = stretches.iter().map(|s| s.params.clone()).collect();
    let settings = settings_of(job);
    let pool = crate::run::exec::worker_pool(threads)?;
    let t = std::time::Instant::now();
    let mut map = Atlas::plan(&samples, atlas, job.rpm_from, job.rpm_to);
    let nodes = map.nodes();
    let timed = computed_on(&pool, &nodes, &settings, "nodes");
    // One core's seconds on each family's nodes.
    let on = |f: NodeFamily| -> (usize, f64) {
        let of: Vec<f64> = timed
            .iter()
            .filter(|((k, _), _)| k.1 == f)
            .map(|x| x.1)
            .collect();
        (of.len(), of.iter().sum())
    };
    let (nr, sr) = on(NodeFamily::Rotation);
    let (nc, sc) = on(NodeFamily::Cycles);
    let computed: Vec<_> = timed.into_iter().map(|x| x.0).collect();
    let mut nodes_failed = computed.iter().filter(|(_, r)| r.is_err()).count();
    map.fill(computed);
    let mut n_nodes = nodes.len();
    eprintln!(
        "{}: {} nodes ({nodes_failed} failed; steady rotation {nr} in {sr:.1} s of one core, cycles {nc} in {sc:.1} s) about {} samples in {:.1} s",
        job.name,
        nodes.len(),
        samples.len(),
        t.elapsed().as_secs_f64()
    );
    for level in 1..=atlas.refine_levels {
        let finer = map.refine();
        let computed: Vec<_> = computed_on(&pool, &finer, &settings, "finer nodes")
            .into_iter()
            .map(|x| x.0)
            .collect();
        nodes_failed += computed.iter().filter(|(_, r)| r.is_err()).count();
        n_nodes += computed.len();
        map.fill(computed);
        eprintln!(
            "{}: {} nodes of cells halved {level} times, in {:.1} s in all",
            job.name,
            finer.len(),
            t.elapsed().as_secs_f64()
        );
    }
    let t_nodes = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    // Each family interpolated where its nodes agree in shape, computed at
    // the sample itself where they do not (in parallel, as the nodes).
    let (rot, cyc): (Vec<_>, Vec<_>) = pool.install(|| {
        (0..samples.len())
            .into_par_iter()
            .map(|i| (map.rotation_at(i), map.cycles_at(i)))
            .unzip()
    });
    // Where steady rotation's nodes differ only above some speed, the
    // sample's own branch from there (`Atlas::rotation_below`).
    let below: Vec<_> = rot
        .iter()
        .enumerate()
        .map(|(i, r)| match r {
            Err(e) if e.is_change() => map.rotation_below(i),
            _ => None,
        })
        .collect();
    let own: Vec<Node> = (0..samples.len())
        .flat_map(|i| {
            let r = rot[i].is_err().then(|| {
                let mut n = map.at_sample(i, NodeFamily::Rotation, &samples[i]);
                if let Some((_, split)) = &below[i] {
                    n.params.operating.omega_mr_rad_s = rpm_to_rad_s(*split);
                }
                n
            });
            let c = cyc[i]
                .is_err()
                .then(|| map.at_sample(i, NodeFamily::Cycles, &samples[i]));
            r.into_iter().chain(c)
        })
        .collect();
    let mut at_sample: std::collections::HashMap<NodeKey, Result<NodeEdges, String>> =
        computed_on(&pool, &own, &settings, "families at their samples")
            .into_iter()
            .map(|x| x.0)
            .collect();
    // A sample's branch from its split joined to the edges below it, and
    // the branch from the range's low end where they do not join.
    let key = |i: usize| map.sample_key(i, NodeFamily::Rotation);
    let joined: Vec<Option<Edges<RotationState>>> = below
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let (low, split) = b.as_ref()?;
            let upper = at_sample.get(&key(i))?.as_ref().ok()?.rotation()?;
            low.joined(upper, *split)
        })
        .collect();
    let again: Vec<Node> = (0..samples.len())
        .filter(|&i| below[i].is_some() && joined[i].is_none())
        .map(|i| map.at_sample(i, NodeFamily::Rotation, &samples[i]))
        .collect();
    at_sample.extend(
        computed_on(&pool, &again, &settings, "steady rotation at its samples")
            .into_iter()
            .map(|x| x.0),
    );
    let families: Vec<Families> = stretches
        .iter()
        .enumerate()
        .map(|(i, _)| {
            let fam = |f: NodeFamily| at_sample.get(&map.sample_key(i, f));
            let mut why = Vec::new();
            let rotation = match (&joined[i], &rot[i], &below[i]) {
                (Some(j), Err(w), Some((_, split))) => {
                    why.push(format!("{w}: computed at the sample from {split:.1} rpm"));
                    Ok(j.clone())
                }
                _ => own_or(
                    &rot[i],
                    fam(NodeFamily::Rotation),
                    &mut why,
                    NodeEdges::rotation,
                ),
            };
            let cycles = own_or(
                &cyc[i],
                fam(NodeFamily::Cycles),
                &mut why,
                NodeEdges::cycles,
            );
            (rotation, cycles, why)
        })
        .collect();
    let mut per_sample: Vec<Vec<Row>> = families
        .iter()
        .enumerate()
        .map(|(i, (r, c, why))| {
            sample_rows(
                i as u32,
                &stretches[i].params,
                &map,
                r.clone(),
                c.clone(),
                why,
            )
        })
        .collect();
    let full_of = |per_sample: &[Vec<Row>]| {
        per_sample
            .iter()
            .filter(|r| r.first().is_some_and(|r| r.method != Method::Tracked))
            .count()
    };
    let full = full_of(&per_sample);
    let t_samples = t.elapsed().as_secs_f64();
    eprintln!(
        "{}: {} samples interpolated, {full} with a family computed at the sample ({} computations, {} of steady rotation from above the speeds its nodes agree below, {} of them again from the range's low end), in {t_samples:.1} s",
        job.name,
        per_sample.len() - full,
        own.len() + again.len(),
        below.iter().filter(|b| b.is_some()).count(),
        again.len()
    );
    let t_lobed = std::time::Instant::now();
    let (in_play, lobed_at) =
        lobed_in_play(job, stretches, &mut per_sample, &families, &map, &pool);
    let lobed = [in_play, lobed_at.iter().filter(|&&x| x).count()];
    if lobed[1] > 0 {
        eprintln!(
            "{}: {} samples with the lobed model's stick-slip edge ({}) computed at the sample, in {:.1} s",
            job.name,
            lobed[1],
            job.stick_slip_edge.as_str(),
            t_lobed.elapsed().as_secs_f64()
        );
    }
    let full = full_of(&per_sample);
    let t_samples = t.elapsed().as_secs_f64();
    let wob_down: Vec<Option<(f64, Bound)>> = pool.install(|| {
        stretches
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let wob = n_to_klbf(s.params.operating.f_b_n);
                // Where the lobed edge made the rig's speed smooth, no
                // weight need come off (the search below reads the flat
                // edges).
                let rig = s.rig_rpm();
                let smooth_here = lobed_at[i]
                    .then(|| smooth_holding(per_sample[i].iter().filter_map(|r| r.interval), rig));
                match smooth_here.flatten() {
                    Some(iv) => Some((wob, nearest_end(&iv, rig))),
                    None => smooth_wob_down(&map, i, wob, rig),
                }
            })
            .collect()
    });
    let t = std::time::Instant::now();
    let verified = verify(job, stretches, &per_sample, &pool);
    Ok(Tracked {
        rows: per_sample.into_iter().flatten().collect(),
        info: TrackedInfo {
            atlas: *atlas,
            nodes: n_nodes,
            nodes_failed,
            full,
            lobed,
            verified,
            wob_down,
            cost_s: [t_nodes, t_samples, t.elapsed().as_secs_f64()],
        },
    })
}

/// A sample's families' edges (interpolated or its own) and the reasons
/// any was computed at the sample.
type Families = (
    Result<Edges<RotationState>, String>,
    Result<Edges<bool>, String>,
    Vec<String>,
);

/// The samples whose rig speed lies within [`LOBED_IN_PLAY`] below a flat
/// fold of their interpolated envelope ([`flat_fold_in_play`]), where the
/// lobed model's own stick-slip edge could change the class at that
/// speed. With the job's edge [`StickSlipEdge::Torus`] each is computed in
/// full at the sample with the tori (10 s to 4 minutes each); with
/// [`StickSlipEdge::Runs`] its interpolated flat fold is moved to where
/// runs of the lobed model from rest stop stick-slipping below it
/// ([`lobed_end_by_runs`], a fraction of a second each). Both in parallel,
/// the reason kept. Elsewhere the lobed end, below the flat fold, would
/// move an edge but not the class at the rig's speed, and the flat edge
/// stays: it bounds the stick-slip from above, so the smooth window it
/// gives is the narrower. Returns how many are in play, and whether each
/// sample's lobed edge was computed.
fn lobed_in_play(
    job: &Job,
    stretches: &[super::Stretch],
    per_sample: &mut [Vec<Row>],
    families: &[Families],
    map: &Atlas,
    pool: &rayon::ThreadPool,
) -> (usize, Vec<bool>) {
    let mut at = vec![false; per_sample.len()];
    let in_play: Vec<(usize, f64)> = per_sample
        .iter()
        .enumerate()
        .filter_map(|(i, rows)| fold_in_play(rows, stretches[i].rig_rpm()).map(|f| (i, f)))
        .collect();
    if job.stick_slip_edge == StickSlipEdge::FlatCycles {
        if !in_play.is_empty() {
            eprintln!(
                "{}: at {} samples the rig's speed lies within {:.0} % below the flat cycles' fold, where the lobed model's own stick-slip edge could change its class (--stick-slip-edge runs computes it there)",
                job.name,
                in_play.len(),
                100.0 * LOBED_IN_PLAY
            );
        }
        return (in_play.len(), at);
    }
    let what = match job.stick_slip_edge {
        StickSlipEdge::Torus => "samples with the tori",
        _ => "samples' lobed runs",
    };
    let bar = progress_bar(false, in_play.len() as u64, 0, what);
    let computed: Vec<Vec<Row>> = pool.install(|| {
        in_play
            .par_iter()
            .with_max_len(1)
            .map(|&(i, fold)| {
                let s = &stretches[i];
                let o = &s.params.operating;
                let lead = format!(
                    "the rig's speed {:.1} rpm lies within {:.0} % below the flat cycles' fold {fold:.1} rpm, where the lobed model's edge could change its class",
                    s.rig_rpm(),
                    100.0 * LOBED_IN_PLAY
                );
                let rows = if job.stick_slip_edge == StickSlipEdge::Torus {
                    let mut rows = pair(job, i as u32, o.depth_m, n_to_klbf(o.f_b_n), Some(&s.params));
                    for r in &mut rows {
                        r.method_reason = Some(format!("{lead}: computed at the sample with the tori"));
                    }
                    rows
                } else {
                    let (r, c, why) = &families[i];
                    let end = lobed_end_by_runs(&s.params, None, fold);
                    let mut why = why.clone();
                    why.push(match end {
                        Some(e) => format!("{lead}: runs from rest at the sample end its stick-slip at {e:.2} rpm"),
                        None => format!("{lead}: runs from rest at the sample show no end below it, the flat fold stays"),
                    });
                    let moved = c.clone().map(|c| lobed_edges(c, end.map(|e| (e, Bound::RunEnd))));
                    sample_rows(i as u32, &s.params, map, r.clone(), moved, &why)
                };
                bar.inc(1);
                rows
            })
            .collect()
    });
    bar.finish_and_clear();
    for (&(i, _), rows) in in_play.iter().zip(computed) {
        per_sample[i] = rows;
        at[i] = true;
    }
    (in_play.len(), at)
}

/// The bound of the end of `iv` nearer `rpm`.
fn nearest_end(iv: &Interval, rpm: f64) -> Bound {
    if (rpm - iv.rpm_from).abs() <= (iv.rpm_to - rpm).abs() {
        iv.bound_from
    } else {
        iv.bound_to
    }
}

/// A node's key and edges (or why they could not be computed).
type Computed = (NodeKey, Result<NodeEdges, String>);

/// Each node's edges, computed on `pool` under a progress bar named
/// `what`, with the seconds of one core each took. The cycles' nodes
/// (seconds each, steady rotation's a tenth of that) are started first
/// and handed out one at a time, so that the cheap ones fill in beside
/// them rather than a costly one being left to run alone at the end.
fn computed_on(
    pool: &rayon::ThreadPool,
    nodes: &[Node],
    settings: &drillsweep_model::bifurcation::ContinuationSettings,
    what: &str,
) -> Vec<(Computed, f64)> {
    let bar = progress_bar(false, nodes.len() as u64, 0, what);
    let mut costly_first: Vec<&Node> = nodes.iter().collect();
    costly_first.sort_by_key(|n| n.key.1 != NodeFamily::Cycles);
    let out = pool.install(|| {
        costly_first
            .par_iter()
            .with_max_len(1)
            .map(|n| {
                let t = std::time::Instant::now();
                let e = node_edges(n, settings);
                bar.inc(1);
                ((n.key, e), t.elapsed().as_secs_f64())
            })
            .collect()
    });
    bar.finish_and_clear();
    out
}

/// A sample's rows from its families' edges (`why`: the reasons a family
/// was computed at the sample).
pub(crate) fn sample_rows(
    pair: u32,
    p: &drillsweep_model::Params,
    map: &Atlas,
    rotation: Result<Edges<drillsweep_model::envelope::edges::RotationState>, String>,
    cycles: Result<Edges<bool>, String>,
    why: &[String],
) -> Vec<Row> {
    let o = &p.operating;
    let method = match why.len() {
        0 => Method::Tracked,
        1 => Method::Mixed,
        _ => Method::Full,
    };
    let row = |iv: Option<Interval>, error: Option<String>| Row {
        pair,
        depth_m: o.depth_m,
        wob_klbf: n_to_klbf(o.f_b_n),
        k_c_n_per_m: p.formation.k_c_n_per_m,
        lithology: p.formation.lithology.clone(),
        interval: iv,
        check_rpm: None,
        check_regimes: None,
        check_agrees: None,
        error,
        method,
        method_reason: (!why.is_empty()).then(|| why.join("; ")),
    };
    match (rotation, cycles) {
        (Ok(r), Ok(c)) => map
            .intervals(r, c)
            .into_iter()
            .map(|iv| row(Some(iv), None))
            .collect(),
        (Err(e), _) | (_, Err(e)) => vec![row(None, Some(e))],
    }
}

/// How a tracked sample's intervals differ from the full envelope's: the
/// full one's unsettled stretch (its continuation lost the branch, so the
/// reference itself is short there), or both sequences of bounds.
fn difference(tracked: &[Interval], full: &[Interval]) -> String {
    let unsettled = |v: &[Interval]| {
        v.iter()
            .find(|i| i.class == EnvelopeClass::Unsettled)
            .map(|i| i.rpm_from)
    };
    let bounds = |v: &[Interval]| {
        v.iter()
            .map(|i| format!("{}@{:.2}", i.bound_to.as_str(), i.rpm_to))
            .collect::<Vec<_>>()
            .join(",")
    };
    match (unsettled(tracked), unsettled(full)) {
        (None, Some(at)) => format!(
            "the full envelope is unsettled from {at:.2} rpm (tracked: {})",
            bounds(tracked)
        ),
        _ => format!("tracked {} against full {}", bounds(tracked), bounds(full)),
    }
}

/// A family's edges at a sample: interpolated where the atlas could, else
/// computed at the sample (`own`), the reason kept in `why`.
pub(crate) fn own_or<S: Clone, E: std::fmt::Display>(
    interpolated: &Result<Edges<S>, E>,
    own: Option<&Result<NodeEdges, String>>,
    why: &mut Vec<String>,
    pick: impl Fn(&NodeEdges) -> Option<&Edges<S>>,
) -> Result<Edges<S>, String> {
    match interpolated {
        Ok(e) => Ok(e.clone()),
        Err(w) => {
            why.push(format!("{w}: computed at the sample"));
            match own {
                Some(Ok(e)) => pick(e)
                    .cloned()
                    .ok_or_else(|| format!("{w}: the sample's own node is of the other family")),
                Some(Err(e)) => Err(e.clone()),
                None => Err(format!("{w}: not computed at the sample")),
            }
        }
    }
}

/// WOB steps of the search down from the logged WOB, klbf (each crossing
/// then bisected to 0.01 klbf).
const WOB_SEARCH_STEP_KLBF: f64 = 0.25;

/// The highest WOB at or below the logged one where the rig's speed lies
/// in a `smooth_only` interval of the envelope at the sample's depth and
/// k_c (the logged WOB itself when it does), and the edge that bounds that
/// interval nearest the rig's speed there: interpolated on the sample's
/// lattice, so only down to the lowest WOB of its group's samples (None
/// below it, or where the lattice cannot interpolate).
pub fn smooth_wob_down(map: &Atlas, i: usize, wob: f64, rpm: f64) -> Option<(f64, Bound)> {
    let (lowest, _) = map.wob_span(i);
    // The smooth interval holding the rig's speed at WOB w, if any.
    let smooth = |w: f64| -> Result<Option<Interval>, String> {
        // A stable stick-slip cycle at the rig's speed (off its cuts) rules
        // smooth drilling out without steady rotation, the costlier family
        // to interpolate.
        let cycles = map.cycles_at_wob(i, w)?;
        let off_cuts = cycles
            .cuts
            .iter()
            .all(|c| (c.0 - rpm).abs() > 1e-9 * rpm.abs().max(1.0));
        if off_cuts && cycles.state_at(rpm) == Some(true) {
            return Ok(None);
        }
        let rotation = map.rotation_at_wob(i, w)?;
        Ok(smooth_holding(map.intervals(rotation, cycles), rpm))
    };
    if let Some(iv) = smooth(wob).ok()? {
        return Some((wob, nearest_end(&iv, rpm)));
    }
    let mut above = wob;
    while above > lowest {
        let w = (above - WOB_SEARCH_STEP_KLBF).max(lowest);
        if smooth(w).ok()?.is_some() {
            // Bisect between the smooth WOB and the one above it.
            let (mut a, mut b) = (w, above);
            while b - a > 0.01 {
                let m = 0.5 * (a + b);
                if smooth(m).ok()?.is_some() {
                    a = m;
                } else {
                    b = m;
                }
            }
            return smooth(a).ok()?.map(|iv| (a, nearest_end(&iv, rpm)));
        }
        above = w;
    }
    None
}

/// `job.verify_samples` tracked samples, picked at random (seed 1), each
/// computed in full (with the job's census checks) and compared. The full
/// envelope takes the flat edge the tracked samples interpolate, whatever
/// the job's edge (those with the lobed edge at the sample are not
/// tracked, so not picked).
fn verify(
    job: &Job,
    stretches: &[super::Stretch],
    per_sample: &[Vec<Row>],
    pool: &rayon::ThreadPool,
) -> Vec<Verified> {
    let mut tracked: Vec<usize> = (0..per_sample.len())
        .filter(|&i| per_sample[i].iter().all(|r| r.method == Method::Tracked))
        .collect();
    let n = (job.verify_samples as usize).min(tracked.len());
    // A partial Fisher-Yates shuffle: the first n are the sample.
    let mut rng = SplitMix64(1);
    for k in 0..n {
        let j =
            k + ((rng.next_f64() * (tracked.len() - k) as f64) as usize).min(tracked.len() - k - 1);
        tracked.swap(k, j);
    }
    let mut picked = tracked[..n].to_vec();
    picked.sort_unstable();
    let flat;
    let job = if n == 0 || job.stick_slip_edge == StickSlipEdge::FlatCycles {
        job
    } else {
        flat = Job {
            stick_slip_edge: StickSlipEdge::FlatCycles,
            ..job.clone()
        };
        &flat
    };
    pool.install(|| {
        picked
            .par_iter()
            .map(|&i| {
                let s = &stretches[i];
                let o = &s.params.operating;
                let rig = s.rig_rpm();
                let full = pair(
                    job,
                    i as u32,
                    o.depth_m,
                    n_to_klbf(o.f_b_n),
                    Some(&s.params),
                );
                let a: Vec<Interval> = per_sample[i].iter().filter_map(|r| r.interval).collect();
                let b: Vec<Interval> = full.iter().filter_map(|r| r.interval).collect();
                let same = a.len() == b.len()
                    && a.iter().zip(&b).all(|(x, y)| {
                        x.class == y.class
                            && x.bound_from == y.bound_from
                            && x.bound_to == y.bound_to
                    });
                let worst = same
                    .then(|| {
                        a.iter()
                            .zip(&b)
                            .flat_map(|(x, y)| {
                                [
                                    ((x.rpm_from - y.rpm_from).abs(), x.bound_from),
                                    ((x.rpm_to - y.rpm_to).abs(), x.bound_to),
                                ]
                            })
                            .max_by(|p, q| p.0.total_cmp(&q.0))
                    })
                    .flatten();
                Verified {
                    pair: i as u32,
                    depth_m: o.depth_m,
                    rig_rpm: rig,
                    class_tracked: class_at(rig, &a),
                    class_full: class_at(rig, &b),
                    same_intervals: same,
                    max_edge_diff_rpm: worst.map(|w| w.0).or(same.then_some(0.0)),
                    worst_edge: worst.map(|w| w.1.as_str()),
                    difference: (!same).then(|| difference(&a, &b)),
                    error: full.iter().find_map(|r| r.error.clone()),
                    check_points: full.iter().filter(|r| r.check_agrees.is_some()).count() as u32,
                    check_disagreements: full
                        .iter()
                        .filter(|r| r.check_agrees == Some(false))
                        .count() as u32,
                }
            })
            .collect()
    })
}
