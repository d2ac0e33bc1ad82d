//! The attractor census of one case: every coexisting regime, with its
//! basin fraction.
//!
//! # Starts
//! From rest, from a rotating start, from the off-bottom pick-up (the bit
//! lifted [`PICK_UP_M`] off the rock, still, the string untwisted: what a
//! connection leaves), and from N seeded random states inside physical
//! bounds: x within 20 % of the static penetration `x_s` about it, x' zero,
//! the twist between zero and twice the static wind-up, the bit speed
//! between zero and twice the table speed, the table angle anywhere in a
//! revolution. Each start runs in the settled mode to its attractor.
//!
//! # Grouping
//! Two ends are the same attractor when they have the same regime (an
//! unsettled end is never grouped with a settled one) and their ranges of bit speed differ by less than [`SAME_SPEED`] of the table
//! speed and their ranges of x maxima by less than [`SAME_X`] of `x_s`, at
//! both ends. Attractors are numbered in the order they are first reached:
//! the seeds of a continuation first, then the start from rest, the
//! rotating start, the pick-up, and the random starts in seed order, so an id is stable for a given case, seed
//! and N.
//!
//! # Early stopping
//! As Attractors.jl's recurrence mapper does, a start whose section points
//! come within the radius of an attractor already found for
//! [`crate::settle::EARLY_STOP_RETURNS`] returns in a row stops there and
//! counts for it (see [`crate::settle::KnownAttractor`]); only starts that
//! reach something new are settled and summarised in full.
//!
//! # Unstable steady rotation
//! Where steady rotation is linearly unstable (its largest Floquet
//! multiplier above one, [`crate::stability`]), a start that ends on smooth
//! rotation (the bit speed within [`SAME_SPEED`] of the table speed) has
//! not reached an attractor: it sits on the unstable orbit, leaving it too
//! slowly for the detection (a multiplier of 1.001 grows by a tenth in a
//! hundred surface periods). It is counted for no attractor.
//!
//! # Slow transients about stable steady rotation
//! Where steady rotation is stable but so weakly damped that an oscillation
//! about it decays by less than e^-3 over the cap (its decay time `T / -ln
//! mu_max` above a third of `max_duration_s`), a start that ends in a
//! smooth oscillation (regime normal, not on steady rotation) cannot be told
//! from that transient: it is counted for no attractor and in
//! [`Census::undecided_starts`], not as one more `quasi_periodic`
//! attractor per amplitude it happened to have at the cap. So is a start
//! that ends `unsettled` (no attractor shown by the cap): a transient is
//! no attractor.
//!
//! # Along a well
//! [`census_seeded`] starts first from the end states of the previous
//! depth's attractors (global continuation, as Attractors.jl continues
//! attractors across a parameter), so that a branch is followed even where
//! no named or random start reaches it; the sweep matches attractors across
//! depths through the seed that reached each.
//!
//! # Basin fractions
//! The share of the N random starts that end on each attractor; the three
//! named starts say which attractors they reach but are not in the shares.

use serde::{Deserialize, Serialize};

use crate::observe::Regime;
use crate::persist::Persistence;
use crate::settle::{AttractorKind, KnownAttractor, WindowMode};
use crate::simulate::{Case, SimError, StartOutcome, Summary, simulate_start};
use crate::stability::{RotationStability, rotation_stability};
use crate::start::{BitState, InitialState, initial_state};
use crate::system::DrillString;

/// Height of the off-bottom pick-up start above the rock, m.
pub const PICK_UP_M: f64 = 0.01;

pub use crate::settle::SAME_SPEED;

/// Largest difference of the extremes of the x maxima of one attractor, as a
/// fraction of the static penetration.
pub const SAME_X: f64 = 0.05;

/// Settings of a census.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CensusOptions {
    /// Random starts (0: the three named starts only).
    pub random_starts: u32,
    /// Seed of the random starts.
    pub seed: u64,
    /// Stop a start early near an attractor already found.
    pub early_stop: bool,
}

impl Default for CensusOptions {
    fn default() -> Self {
        Self {
            random_starts: 16,
            seed: 1,
            early_stop: true,
        }
    }
}

/// SplitMix64: a small seeded generator (reproducible draws).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next uniform draw in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Where a start began.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartKind {
    /// The table starts turning a still bit.
    Rest,
    /// Turning at the table speed, wound up to the static torque.
    Rotating,
    /// Lifted off bottom, still, untwisted.
    PickUp,
    /// A seeded random state.
    Random,
    /// The end state of an attractor of the previous depth (global
    /// continuation along a well).
    Seed,
}

/// One start and where it went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CensusStart {
    /// Its kind.
    pub kind: StartKind,
    /// Its state.
    pub state: BitState,
    /// Index of the attractor it reached (None: it stayed on the unstable
    /// steady rotation, or ended in an undecided smooth oscillation).
    pub attractor: Option<usize>,
    /// Whether it stopped early near an attractor already found.
    pub early: bool,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// For a start that reached no attractor: the regime it was in at the
    /// end and how long it had lasted ([`crate::persist`]); a persistent
    /// regime, not an attractor.
    #[serde(default)]
    pub persistent: Option<Persistence>,
}

/// A regime starts persisted in without reaching an attractor, over the
/// census's starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PersistentOutcome {
    /// The regime.
    pub regime: Regime,
    /// Random starts that persisted in it (the share of
    /// [`Census::random_starts`] beside the attractors' basin fractions).
    pub random_hits: u32,
    /// Whether the start from rest did.
    pub from_rest: bool,
    /// Whether the rotating start did.
    pub from_rotating: bool,
    /// The shortest and longest time a start was seen in it, s.
    pub seen_s: (f64, f64),
}

/// One attractor of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attractor {
    /// Id within the case (order first reached).
    pub id: u32,
    /// The summary of the first start that reached it, settled.
    pub summary: Summary,
    /// Random starts that reached it.
    pub random_hits: u32,
    /// Reached from rest.
    pub from_rest: bool,
    /// Reached from the rotating start.
    pub from_rotating: bool,
    /// Reached from the off-bottom pick-up.
    pub from_pick_up: bool,
    /// The first seed (an attractor of the previous depth, by its index
    /// among the seeds) that reached it.
    pub from_seed: Option<usize>,
    /// The state of the first start that reached it.
    pub example_start: BitState,
}

/// The attractors of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Census {
    /// The attractors, in order first reached.
    pub attractors: Vec<Attractor>,
    /// Every start.
    pub starts: Vec<CensusStart>,
    /// Random starts (the denominator of the basin fractions).
    pub random_starts: u32,
    /// The steady rotation's stability.
    pub rotation: Option<RotationStability>,
    /// Starts that ended in a smooth oscillation about weakly damped stable
    /// steady rotation, still there at the cap: one slow transient, not an
    /// attractor each ([`crate::decide::undecided`]); and starts that end
    /// `unsettled` at the cap. Counted for none.
    #[serde(default)]
    pub undecided_starts: u32,
}

impl Census {
    /// Share of the random starts that reached attractor `i` (None without
    /// random starts).
    pub fn basin_fraction(&self, i: usize) -> Option<f64> {
        self.fraction(self.attractors[i].random_hits)
    }

    /// `hits` random starts as a share of them all (None without random
    /// starts): the basin fractions of attractors and of persistent
    /// regimes alike.
    pub fn fraction(&self, hits: u32) -> Option<f64> {
        (self.random_starts > 0).then(|| f64::from(hits) / f64::from(self.random_starts))
    }

    /// Whether more than one attractor was found.
    pub fn multistable(&self) -> bool {
        self.attractors.len() > 1
    }

    /// Share of the random starts ending in a regime with `f`.
    fn share(&self, f: impl Fn(Regime) -> bool) -> Option<f64> {
        let hits: u32 = self
            .attractors
            .iter()
            .filter(|a| f(a.summary.regime))
            .map(|a| a.random_hits)
            .sum();
        self.fraction(hits)
    }

    /// Share of the random starts that end in stick-slip (alone or with
    /// bit-bounce).
    pub fn stick_slip_basin_fraction(&self) -> Option<f64> {
        self.share(Regime::has_stick)
    }

    /// Share of the random starts that end in bit-bounce (alone or with
    /// stick-slip).
    pub fn bit_bounce_basin_fraction(&self) -> Option<f64> {
        self.share(Regime::has_bounce)
    }

    /// The regime reached from a named start.
    pub fn regime_from(&self, kind: StartKind) -> Option<Regime> {
        self.starts
            .iter()
            .find(|s| s.kind == kind)
            .and_then(|s| s.attractor)
            .map(|i| self.attractors[i].summary.regime)
    }

    /// The regimes starts persisted in without reaching an attractor, in
    /// the order first met (unsettled starts whose marks broke off before
    /// the end count for none).
    pub fn persistent(&self) -> Vec<PersistentOutcome> {
        let mut out: Vec<PersistentOutcome> = Vec::new();
        for st in &self.starts {
            let Some(p) = st.persistent else {
                continue;
            };
            let i = match out.iter().position(|o| o.regime == p.regime) {
                Some(i) => i,
                None => {
                    out.push(PersistentOutcome {
                        regime: p.regime,
                        random_hits: 0,
                        from_rest: false,
                        from_rotating: false,
                        seen_s: (p.seen_s, p.seen_s),
                    });
                    out.len() - 1
                }
            };
            let o = &mut out[i];
            o.seen_s = (o.seen_s.0.min(p.seen_s), o.seen_s.1.max(p.seen_s));
            match st.kind {
                StartKind::Random => o.random_hits += 1,
                StartKind::Rest => o.from_rest = true,
                StartKind::Rotating => o.from_rotating = true,
                _ => {}
            }
        }
        out
    }

    /// The regime a named start persisted in, where it reached no
    /// attractor.
    pub fn persistent_from(&self, kind: StartKind) -> Option<Persistence> {
        self.starts
            .iter()
            .find(|s| s.kind == kind)
            .and_then(|s| s.persistent)
    }

    /// The worst regime of any attractor: both over stick-slip over
    /// bit-bounce over normal (unsettled counts as worse than normal only).
    pub fn worst_regime(&self) -> Option<Regime> {
        let rank = |r: Regime| match r {
            Regime::StickSlipAndBitBounce => 4,
            Regime::StickSlip => 3,
            Regime::BitBounce => 2,
            Regime::Unsettled => 1,
            Regime::Normal => 0,
        };
        self.attractors
            .iter()
            .map(|a| a.summary.regime)
            .max_by_key(|r| rank(*r))
    }
}

/// Whether two summaries are of the same attractor (see the module docs).
fn same_attractor(a: &Summary, b: &Summary, omega: f64, x_s: f64) -> bool {
    let x_range = |s: &Summary| {
        s.x_max_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    };
    let (xa, xb) = (x_range(a), x_range(b));
    let close_x = |u: f64, v: f64| (u - v).abs() <= SAME_X * x_s || (u == v);
    a.regime == b.regime
        && (a.settling.kind == AttractorKind::Unsettled)
            == (b.settling.kind == AttractorKind::Unsettled)
        && (a.bit_speed_min_rad_s - b.bit_speed_min_rad_s).abs() <= SAME_SPEED * omega
        && (a.bit_speed_max_rad_s - b.bit_speed_max_rad_s).abs() <= SAME_SPEED * omega
        && close_x(xa.0, xb.0)
        && close_x(xa.1, xb.1)
}

/// The starts of a census: rest, rotating, pick-up, then the random ones.
pub fn census_starts(case: &Case, opts: &CensusOptions) -> Vec<(StartKind, BitState)> {
    let p = &case.params;
    let as_bit_state = |start: InitialState| {
        let (y, phi) = initial_state(p, &start);
        BitState {
            x_m: y[0],
            v_m_s: y[1],
            twist_rad: y[2],
            phi_dot_rad_s: y[3],
            phi_mr_rad: phi,
        }
    };
    let rest = as_bit_state(InitialState::Rest);
    let rotating = as_bit_state(InitialState::Rotating);
    let mut starts = vec![
        (StartKind::Rest, rest),
        (StartKind::Rotating, rotating),
        (
            StartKind::PickUp,
            BitState {
                x_m: -PICK_UP_M,
                ..rest
            },
        ),
    ];
    let x_s = rest.x_m;
    let wind = rotating.twist_rad;
    let omega = p.operating.omega_mr_rad_s;
    let mut rng = SplitMix64(opts.seed);
    for _ in 0..opts.random_starts {
        let mut u = || rng.next_f64();
        starts.push((
            StartKind::Random,
            BitState {
                x_m: x_s * (0.8 + 0.4 * u()),
                v_m_s: 0.0,
                twist_rad: 2.0 * wind * u(),
                phi_dot_rad_s: 2.0 * omega * u(),
                phi_mr_rad: 2.0 * std::f64::consts::PI * u(),
            },
        ));
    }
    starts
}

/// The census of `case` (its window must be the settled one; its own start
/// is ignored: every census start is run).
pub fn census(case: &Case, opts: &CensusOptions) -> Result<Census, SimError> {
    census_seeded(case, opts, &[], None)
}

/// A census that also starts from `seeds` (the end states of the previous
/// depth's attractors, in their order), before the named and random
/// starts: global continuation, which follows a branch even where no named
/// or random start reaches it. Seeds are not in the basin fractions; each
/// attractor says which seed reached it first ([`Attractor::from_seed`]).
///
/// `from_rest` is the case's own summary from rest, where the caller has
/// it ([`crate::simulate()`] of the same case from rest, settled): the
/// start from rest is that run, not run again, and its steady rotation's
/// stability is the census's.
pub fn census_seeded(
    case: &Case,
    opts: &CensusOptions,
    seeds: &[BitState],
    from_rest: Option<&Summary>,
) -> Result<Census, SimError> {
    if case.window.mode != WindowMode::Settled {
        return Err(SimError::Window(
            "a census needs the settled window (window.mode = \"settled\")",
        ));
    }
    let sys = DrillString::new(&case.params, 0.0);
    let x_s = sys.static_x_m().abs().max(1e-9);
    let omega = sys.omega_rad_s;
    let rotation = match from_rest {
        Some(s) => s.rotation,
        None => rotation_stability(&case.params, case.criteria.stick_speed_rad_s),
    };
    let unstable_rotation = rotation.is_some_and(|r| !r.stable);
    let smooth = |s: &Summary| crate::decide::on_steady_rotation(s, omega);
    let mut attractors: Vec<Attractor> = Vec::new();
    let mut known: Vec<KnownAttractor> = Vec::new();
    let mut starts = Vec::new();
    let mut undecided_starts = 0u32;
    let all: Vec<(StartKind, BitState)> = seeds
        .iter()
        .map(|s| (StartKind::Seed, *s))
        .chain(census_starts(case, opts))
        .collect();
    for (k, (kind, state)) in all.into_iter().enumerate() {
        let mut c = case.clone();
        c.start = InitialState::Given(state);
        let give = if opts.early_stop {
            known.clone()
        } else {
            Vec::new()
        };
        let outcome = match (kind, from_rest) {
            // The same integration as the census's own start from rest
            // (the first start when there are no seeds; its known list is
            // empty).
            (StartKind::Rest, Some(s)) if seeds.is_empty() => {
                StartOutcome::Summarised(Box::new(s.clone()))
            }
            _ => simulate_start(&c, give, rotation.as_ref())?,
        };
        let persistent = match &outcome {
            StartOutcome::Summarised(s) => s.settling.persistent,
            StartOutcome::Known { .. } => None,
        };
        let (index, early, simulated_s) = match outcome {
            StartOutcome::Known {
                attractor, at_s, ..
            } => (Some(attractor), true, at_s),
            StartOutcome::Summarised(s) if unstable_rotation && smooth(&s) => {
                (None, false, s.settling.window_to_s)
            }
            // A smooth oscillation about weakly damped stable rotation,
            // still there at the cap: undecided, counted for no attractor.
            StartOutcome::Summarised(s)
                if s.settling.kind == crate::settle::AttractorKind::Unsettled
                    || crate::decide::undecided(case, &s, rotation).is_some() =>
            {
                undecided_starts += 1;
                (None, false, s.settling.window_to_s)
            }
            StartOutcome::Summarised(s) => {
                let t = s.settling.window_to_s;
                let i = match attractors
                    .iter()
                    .position(|a| same_attractor(&a.summary, &s, omega, x_s))
                {
                    Some(i) => i,
                    None => {
                        known.push(KnownAttractor::new(s.section.clone()));
                        attractors.push(Attractor {
                            id: attractors.len() as u32,
                            summary: *s,
                            random_hits: 0,
                            from_rest: false,
                            from_rotating: false,
                            from_pick_up: false,
                            from_seed: None,
                            example_start: state,
                        });
                        attractors.len() - 1
                    }
                };
                (Some(i), false, t)
            }
        };
        if let Some(a) = index.map(|i| &mut attractors[i]) {
            match kind {
                StartKind::Rest => a.from_rest = true,
                StartKind::Rotating => a.from_rotating = true,
                StartKind::PickUp => a.from_pick_up = true,
                StartKind::Random => a.random_hits += 1,
                StartKind::Seed => {
                    a.from_seed.get_or_insert(k);
                }
            }
        }
        starts.push(CensusStart {
            kind,
            state,
            attractor: index,
            early,
            simulated_s,
            persistent: persistent.filter(|_| index.is_none()),
        });
    }
    Ok(Census {
        attractors,
        starts,
        random_starts: opts.random_starts,
        rotation,
        undecided_starts,
    })
}
