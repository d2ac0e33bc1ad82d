//! Branch switching at a period doubling of steady rotation: at 1600 m,
//! 176.4 rpm, k_c 1.83e7 N/m and a surface profile of s0 = 1 mm (one lobe),
//! the bouncing orbit of the surface period loses stability to a
//! multiplier through -1 as the weight on bit falls below 2.81 klbf; the
//! orbit of twice the period born there is followed, and checked against
//! runs of the simulator from its own states.

use drillsweep_model::bifurcation::{
    ContinuationSettings, Family, ParamAxis, SpecialKind, continue_families,
};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::simulate::BitState;
use drillsweep_model::{AttractorKind, Case, InitialState, Params, simulate};

fn base(wob_klbf: f64) -> Params {
    let mut p = with_operating_point(&Params::default(), 1600.0, 176.4, wob_klbf, 1.83e7, "shale");
    p.formation.s0_m = 1e-3;
    p
}

#[test]
fn the_doubled_orbit_is_born_at_the_period_doubling_and_is_what_the_simulator_finds() {
    let s = ContinuationSettings {
        from: 3.5,
        to: 2.0,
        ..ContinuationSettings::default()
    };
    let b = continue_families(&base(3.5), &ParamAxis::wob_klbf(), &s).expect("starts");
    assert_eq!(b[0].family, Family::SteadyRotation);
    let pds: Vec<_> = b[0]
        .specials
        .iter()
        .filter(|p| p.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(pds.len(), 1, "one period doubling on steady rotation");
    let pd = pds[0];
    assert!(pd.converged);
    assert!(
        (pd.point.param_value - 2.811).abs() < 0.01,
        "{}",
        pd.point.param_value
    );
    // A multiplier at -1 there (to the location's tolerance).
    let near = pd
        .point
        .multipliers
        .iter()
        .map(|&(re, im)| ((re + 1.0).powi(2) + im * im).sqrt())
        .fold(f64::INFINITY, f64::min);
    assert!(near < 1e-3, "closest multiplier {near} from -1");

    // The doubled family, starting at the period doubling with twice its
    // period.
    let doubled = b
        .iter()
        .find(|x| x.family == Family::Period2)
        .expect("a period_2 branch");
    let first = &doubled.points[0];
    assert!((first.param_value - pd.point.param_value).abs() < 0.01);
    assert!((first.period_s - 2.0 * pd.point.period_s).abs() < 1e-9 * first.period_s);
    // Below the period doubling it is stable while steady rotation is not
    // (a supercritical doubling): take a stable point near 2.6 klbf.
    let q = doubled
        .points
        .iter()
        .filter(|p| p.stable && p.param_value < 2.75 && p.param_value > 2.4)
        .min_by(|a, b| {
            (a.param_value - 2.6)
                .abs()
                .total_cmp(&(b.param_value - 2.6).abs())
        })
        .expect("a stable doubled orbit between 2.4 and 2.75 klbf");
    let rot = b[0]
        .points
        .iter()
        .min_by(|a, b| {
            (a.param_value - q.param_value)
                .abs()
                .total_cmp(&(b.param_value - q.param_value).abs())
        })
        .unwrap();
    assert!(
        !rot.stable,
        "steady rotation unstable at {}",
        rot.param_value
    );

    // The simulator from the doubled orbit's state: it stays there,
    // settled on a periodic orbit of twice the surface period with the
    // branch's largest x (to 1e-7 m), and it is no orbit of the surface
    // period (its x maxima differ from those of steady rotation there).
    // At rtol 1e-8: with this hard bouncing (half of each period off the
    // rock), the default 3e-5 leaves enough error at the contact switches
    // that even the stable orbit of the surface period at 3.5 klbf settles
    // as `chaotic` (a finite-size exponent of 0.04 1/s from the solver's
    // noise); at 1e-8 both orbits settle where the continuation has them.
    let start = InitialState::Given(BitState {
        x_m: q.state[0],
        v_m_s: q.state[1],
        twist_rad: q.state[2],
        phi_dot_rad_s: q.state[3],
        phi_mr_rad: 0.0,
    });
    let mut case = Case::new(base(q.param_value), start);
    case.solver.rtol = 1e-8;
    let run = simulate(&case, None).expect("runs");
    let st = run.settling;
    assert!(
        matches!(st.kind, AttractorKind::Periodic { .. }),
        "{:?}",
        st
    );
    let period = st.period_s.expect("a period");
    // The run's period is estimated from its returns while the start's
    // small error decays at the orbit's multiplier (0.98 to 0.997 here):
    // from the nine stable points of 2.4-2.75 klbf it came within 4e-8 to
    // 4e-6 of the branch's (2026-12-24), so 1e-5; twice the surface period
    // is what is checked, and the surface period lies 50 % away.
    assert!(
        (period - q.period_s).abs() < 1e-5 * q.period_s,
        "period {period} s against {} s",
        q.period_s
    );
    let x_max = run
        .x_max_m
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (x_max - q.x_max_m).abs() < 1e-7,
        "x max {x_max} m against the branch's {} m",
        q.x_max_m
    );
    assert!(
        (q.x_max_m - rot.x_max_m).abs() > 1e-6,
        "the doubled orbit's x max {} m is steady rotation's {} m",
        q.x_max_m,
        rot.x_max_m
    );
}
