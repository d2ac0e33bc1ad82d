//! What `simulate` prints: its summary and census, as JSON and for people.

use drillsweep_model::units::rad_s_to_rpm;
use drillsweep_model::{Case, Summary};
use serde_json::json;

/// `wall_ms`: the run (integration, settling, summary); `rotation_ms`: the
/// steady rotation's Floquet analysis before it.
pub(crate) fn summary_json(
    case: &Case,
    s: &Summary,
    wall_ms: f64,
    rotation_ms: f64,
) -> serde_json::Value {
    let st = &s.settling;
    json!({
        "regime": s.regime.as_str(),
        "settled": st.kind.is_settled(),
        "attractor_kind": st.kind.name(),
        "settle_time_s": st.settle_time_s,
        "period_s": st.period_s,
        "section_returns": st.returns,
        "lyapunov_per_s": st.lyapunov_per_s,
        "summary_window_s": [st.window_from_s, st.window_to_s],
        "kicked_off_unstable_rotation_at_s": st.kicked_at_s,
        "undecided_decay_s": st.undecided_decay_s,
        "persistent_regime": st.persistent.map(|p| p.regime.as_str()),
        "persistent_s": st.persistent.map(|p| p.seen_s),
        "chaos_checked_to_s": st.chaos_checked.map(|c| c.0),
        "chaos_kept": st.chaos_checked.map(|c| c.1),
        "rotation": s.rotation,
        "stick": s.stick,
        "bounce": s.bounce,
        "stick_fraction": s.stick_fraction,
        "bounce_fraction": s.bounce_fraction,
        "ssi": s.ssi,
        "x_max": s.x_max_m,
        "x_max_t_s": s.x_max_t_s,
        "bit_speed_min_rad_s": s.bit_speed_min_rad_s,
        "bit_speed_max_rad_s": s.bit_speed_max_rad_s,
        "bit_speed_mean_rad_s": s.bit_speed_mean_rad_s,
        "min_gap_m": s.min_gap_m,
        "wob_mean_n": s.wob_mean_n,
        "tob_mean_n_m": s.tob_mean_n_m,
        "rop_m_per_h": s.rop_m_per_h,
        "rop_nominal_m_per_h": s.rop_nominal_m_per_h,
        "mse_pa": s.mse_pa,
        "stick_events": s.stick_events,
        "contact_losses": s.contact_losses,
        "solver": { "method": case.solver.method, "rtol": case.solver.rtol, "stats": s.stats, "wall_ms": wall_ms, "rotation_ms": rotation_ms },
        "final_state": s.final_state,
        "start": case.start,
        "window": case.window,
        "params": case.params,
    })
}

/// The census as JSON: its attractors and the case's census columns.
pub(crate) fn census_json(c: &drillsweep_model::Census) -> serde_json::Value {
    let name = |r: Option<drillsweep_model::Regime>| r.map(|r| r.as_str());
    json!({
        "random_starts": c.random_starts,
        "n_attractors": c.attractors.len(),
        "multistable": c.multistable(),
        "stick_slip_basin_fraction": c.stick_slip_basin_fraction(),
        "bit_bounce_basin_fraction": c.bit_bounce_basin_fraction(),
        "regime_from_rest": name(c.regime_from(drillsweep_model::census::StartKind::Rest)),
        "regime_from_rotating": name(c.regime_from(drillsweep_model::census::StartKind::Rotating)),
        "worst_regime": name(c.worst_regime()),
        "undecided_starts": c.undecided_starts,
        "persistent_from_rest": c.persistent_from(drillsweep_model::census::StartKind::Rest),
        "persistent": c.persistent().iter().map(|p| json!({
            "regime": p.regime.as_str(),
            "fraction": c.fraction(p.random_hits),
            "reached_from_rest": p.from_rest,
            "reached_from_rotating": p.from_rotating,
            "seen_s": [p.seen_s.0, p.seen_s.1],
        })).collect::<Vec<_>>(),
        "attractors": c.attractors.iter().enumerate().map(|(i, a)| json!({
            "attractor_id": a.id,
            "regime": a.summary.regime.as_str(),
            "kind": a.summary.settling.kind.name(),
            "period_s": a.summary.settling.period_s,
            "basin_fraction": c.basin_fraction(i),
            "reached_from_rest": a.from_rest,
            "reached_from_rotating": a.from_rotating,
            "reached_from_pick_up": a.from_pick_up,
            "bit_speed_min_rad_s": a.summary.bit_speed_min_rad_s,
            "bit_speed_max_rad_s": a.summary.bit_speed_max_rad_s,
            "stick_fraction": a.summary.stick_fraction,
            "bounce_fraction": a.summary.bounce_fraction,
            "ssi": a.summary.ssi,
            "example_start": a.example_start,
        })).collect::<Vec<_>>(),
        "starts": c.starts,
    })
}

/// The names of the named starts that reached something.
fn starts_named(reached: &[(bool, &'static str)]) -> Vec<&'static str> {
    reached
        .iter()
        .filter(|(b, _)| *b)
        .map(|(_, n)| *n)
        .collect()
}

/// The census for people.
// writeln! into a String cannot fail: its Results carry nothing.
#[allow(unused_must_use)]
pub(crate) fn census_text(c: &drillsweep_model::Census) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let early = c.starts.iter().filter(|s| s.early).count();
    writeln!(
        out,
        "census            {} attractors from {} starts ({} random, {early} stopped early near an attractor found)",
        c.attractors.len(),
        c.starts.len(),
        c.random_starts
    );
    for (i, a) in c.attractors.iter().enumerate() {
        let s = &a.summary;
        let from = starts_named(&[
            (a.from_rest, "rest"),
            (a.from_rotating, "rotating"),
            (a.from_pick_up, "pick-up"),
        ]);
        writeln!(
            out,
            "  #{} {:<26} {:<15} basin {:>5}  bit speed {:.3} to {:.3} rad/s  stick {:.4}  bounce {:.4}  from {}",
            a.id,
            s.regime.as_str(),
            s.settling.kind.name(),
            c.basin_fraction(i)
                .map_or("-".to_owned(), |f| format!("{f:.3}")),
            s.bit_speed_min_rad_s,
            s.bit_speed_max_rad_s,
            s.stick_fraction,
            s.bounce_fraction,
            if from.is_empty() {
                "random starts only".to_owned()
            } else {
                from.join(", ")
            }
        );
    }
    for p in c.persistent() {
        let from = starts_named(&[(p.from_rest, "rest"), (p.from_rotating, "rotating")]);
        writeln!(
            out,
            "  persistent {:<15} {} random starts{}, in it for {:.0} to {:.0} s at the end: no attractor shown by the cap (docs/census.md)",
            p.regime.as_str(),
            p.random_hits,
            if from.is_empty() {
                String::new()
            } else {
                format!(" and from {}", from.join(", "))
            },
            p.seen_s.0,
            p.seen_s.1
        );
    }
    let none = c.starts.iter().filter(|s| s.attractor.is_none()).count();
    let undecided = c.undecided_starts as usize;
    if undecided > 0 {
        writeln!(
            out,
            "  {undecided} starts reached no attractor by the cap (unsettled, or a smooth oscillation about weakly damped steady rotation still decaying): undecided, counted for none"
        );
    }
    let stayed = none.saturating_sub(undecided);
    if stayed > 0 {
        writeln!(
            out,
            "  {stayed} starts stayed on the linearly unstable steady rotation (no attractor)"
        );
    }
    out
}

/// The human summary of one case.
// writeln! into a String cannot fail: its Results carry nothing.
#[allow(unused_must_use)]
pub(crate) fn summary_text(case: &Case, s: &Summary, wall_ms: f64, rotation_ms: f64) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let p = &case.params;
    let xm = |f: fn(f64, f64) -> f64| s.x_max_m.iter().copied().reduce(f).unwrap_or(f64::NAN);
    writeln!(
        out,
        "depth {:.1} m, {:.1} rpm, WOB {:.0} N ({:.3} klbf), k_c {:.3e} N/m, {}",
        p.operating.depth_m,
        rad_s_to_rpm(p.operating.omega_mr_rad_s),
        p.operating.f_b_n,
        drillsweep_model::units::n_to_klbf(p.operating.f_b_n),
        p.formation.k_c_n_per_m,
        p.formation.lithology
    );
    writeln!(out, "regime            {}", s.regime.as_str());
    let st = &s.settling;
    let opt = |v: Option<f64>| v.map_or("none".to_owned(), |v| format!("{v:.3} s"));
    if st.kind == drillsweep_model::AttractorKind::NotJudged {
        writeln!(
            out,
            "attractor         not judged (the paper's fixed window)"
        );
    } else {
        writeln!(
            out,
            "attractor         {} (settled {}; settle time {}, period {}, {} section returns)",
            st.kind.name(),
            st.kind.is_settled(),
            opt(st.settle_time_s),
            opt(st.period_s),
            st.returns
        );
    }
    if let Some(k) = st.kicked_at_s {
        writeln!(
            out,
            "kicked            at {k:.2} s: the run sat on linearly unstable steady rotation (the bit speed kicked by 1 % of the table speed)"
        );
    }
    if let Some(tau) = st.undecided_decay_s {
        writeln!(
            out,
            "undecided         steady rotation is stable but an oscillation about it decays in {tau:.0} s: the cap cannot tell this smooth oscillation from that transient (it would need about {:.0} s)",
            3.0 * tau
        );
    }
    if let (Some(p), drillsweep_model::Regime::Unsettled) = (st.persistent, s.regime) {
        writeln!(
            out,
            "persistent        {} for the last {:.0} s of the run: no attractor shown by the cap, but the regime the rig would live through (docs/census.md)",
            p.regime.as_str(),
            p.seen_s
        );
    }
    if let Some(l) = st.lyapunov_per_s {
        writeln!(out, "lyapunov          {l:.4} 1/s (finite-size)");
    }
    writeln!(
        out,
        "summary window    {:.2} to {:.2} s",
        st.window_from_s, st.window_to_s
    );
    match &s.rotation {
        Some(r) => writeln!(
            out,
            "steady rotation   {} (largest Floquet multiplier {:.5})",
            if r.stable { "stable" } else { "unstable" },
            r.max_multiplier
        ),
        None => writeln!(
            out,
            "steady rotation   not found (Newton shooting did not converge to smooth rotation)"
        ),
    };
    writeln!(
        out,
        "stick fraction    {:.4}  ({} stick events)",
        s.stick_fraction, s.stick_events
    );
    writeln!(
        out,
        "bounce fraction   {:.4}  ({} contact losses)",
        s.bounce_fraction, s.contact_losses
    );
    writeln!(out, "severity (ssi)    {:.4}", s.ssi);
    writeln!(
        out,
        "bit speed         {:.4} to {:.4} rad/s (table {:.4})",
        s.bit_speed_min_rad_s, s.bit_speed_max_rad_s, p.operating.omega_mr_rad_s
    );
    writeln!(
        out,
        "x maxima          {} from {:.6e} to {:.6e} m",
        s.x_max_m.len(),
        xm(f64::min),
        xm(f64::max)
    );
    writeln!(
        out,
        "mean WOB, TOB     {:.1} N, {:.1} N m",
        s.wob_mean_n, s.tob_mean_n_m
    );
    writeln!(
        out,
        "ROP               {:.3} m/h (eq. 8 at nominal: {:.3} m/h)",
        s.rop_m_per_h, s.rop_nominal_m_per_h
    );
    match s.mse_pa {
        Some(m) => writeln!(out, "MSE               {:.4e} Pa", m),
        None => writeln!(out, "MSE               none (no penetration)"),
    };
    writeln!(
        out,
        "solver            {}: {} steps, {} rejected, {} rhs, {} jac, {:.1} ms (and {:.1} ms for steady rotation's Floquet multipliers)",
        crate::input::params_io::name_of(&case.solver.method),
        s.stats.steps,
        s.stats.rejected,
        s.stats.rhs_evals,
        s.stats.jac_evals,
        wall_ms,
        rotation_ms
    );
    out
}
