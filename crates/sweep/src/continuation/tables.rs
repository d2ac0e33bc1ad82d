//! The tables of a continuation (documented in `docs/tables.md`):
//! `branches.parquet` (one row per branch point), `points.parquet` (one
//! row per special point) and `curves.parquet` (the special points against
//! the second parameter: two-parameter curves).

use anyhow::Result;
use drillsweep_model::Params;
use drillsweep_model::bifurcation::{Branch, BranchPoint, ParamAxis};
use drillsweep_model::units::rad_s_to_rpm;
use polars::prelude::*;
use serde_json::{Value, json};

use super::{Job, Slice};
use crate::output::table::column_of;

/// One branch with its id, slice and the parameters at each point.
struct Numbered<'a> {
    id: u64,
    second_value: Option<f64>,
    branch: &'a Branch,
    /// Parameters at each point (for the operating-point columns).
    params: Vec<Params>,
    /// Parameters at each special point.
    special_params: Vec<Params>,
}

/// The tables of one run.
pub struct Tables<'a> {
    job: &'a Job,
    branches: Vec<Numbered<'a>>,
}

fn at(axis: &ParamAxis, base: &Params, v: f64) -> Params {
    axis.params_at(base, v).unwrap_or_else(|_| base.clone())
}

impl<'a> Tables<'a> {
    /// Numbers the branches: slice by slice, in each the order computed.
    pub fn new(job: &'a Job, slices: &'a [Slice]) -> Self {
        let axis = job.param_axis();
        let mut branches = Vec::new();
        for s in slices {
            if let Ok(bs) = &s.branches {
                for b in bs {
                    // A torus's first branch runs in s0 at the slice's
                    // first value of the continued parameter.
                    let (axis, base) = if b.param == "s0_m" && b.param != axis.name {
                        (ParamAxis::s0_m(), at(&axis, &s.params, s.from))
                    } else {
                        (axis.clone(), s.params.clone())
                    };
                    branches.push(Numbered {
                        id: branches.len() as u64,
                        second_value: s.second_value,
                        branch: b,
                        params: b
                            .points
                            .iter()
                            .map(|p| at(&axis, &base, p.param_value))
                            .collect(),
                        special_params: b
                            .specials
                            .iter()
                            .map(|p| at(&axis, &base, p.point.param_value))
                            .collect(),
                    });
                }
            }
        }
        Self { job, branches }
    }

    /// Number of branches.
    pub fn branch_count(&self) -> usize {
        self.branches.len()
    }

    /// Number of special points.
    pub fn special_count(&self) -> usize {
        self.branches.iter().map(|b| b.branch.specials.len()).sum()
    }

    /// The branches for the manifest.
    pub fn summary(&self) -> Value {
        Value::Array(
            self.branches
                .iter()
                .map(|b| {
                    json!({
                        "branch_id": b.id,
                        "family": b.branch.family.as_str(),
                        "second_value": b.second_value,
                        "points": b.branch.points.len(),
                        "special_points": b.branch.specials.len(),
                        "end": b.branch.end,
                        "ended_normally": b.branch.ended_normally,
                    })
                })
                .collect(),
        )
    }

    /// Columns shared by the point rows of both tables.
    fn point_columns(rows: &[(&Numbered<'_>, &BranchPoint, &Params)]) -> Vec<Column> {
        let mu = |k: usize, im: bool| {
            let name = format!("multiplier_{k}_{}", if im { "im" } else { "re" });
            column_of(&name, rows, move |(_, p, _)| {
                p.multipliers.get(k).map(|m| if im { m.1 } else { m.0 })
            })
        };
        let mut c = vec![
            column_of("param_value", rows, |(_, p, _)| p.param_value),
            column_of("depth_m", rows, |(_, _, q)| q.operating.depth_m),
            column_of("omega_mr_rpm", rows, |(_, _, q)| {
                rad_s_to_rpm(q.operating.omega_mr_rad_s)
            }),
            column_of("f_b_n", rows, |(_, _, q)| q.operating.f_b_n),
            column_of("k_c_n_per_m", rows, |(_, _, q)| q.formation.k_c_n_per_m),
            column_of("s0_m", rows, |(_, _, q)| q.formation.s0_m),
            column_of("period_s", rows, |(_, p, _)| p.period_s),
            column_of("x_max_m", rows, |(_, p, _)| p.x_max_m),
            column_of("x_min_m", rows, |(_, p, _)| p.x_min_m),
            column_of("bit_speed_min_rad_s", rows, |(_, p, _)| {
                p.bit_speed_min_rad_s
            }),
            column_of("bit_speed_max_rad_s", rows, |(_, p, _)| {
                p.bit_speed_max_rad_s
            }),
            column_of("gap_min_m", rows, |(_, p, _)| p.gap_min_m),
            column_of("stick_fraction", rows, |(_, p, _)| p.stick_fraction),
            column_of("bounce_fraction", rows, |(_, p, _)| p.bounce_fraction),
            column_of("stable", rows, |(_, p, _)| p.stable),
            column_of("max_multiplier", rows, |(_, p, _)| p.max_multiplier),
            column_of("unstable_multipliers", rows, |(_, p, _)| {
                p.unstable_multipliers
            }),
            column_of("trivial_multiplier_error", rows, |(_, p, _)| {
                p.trivial_multiplier_error
            }),
            column_of("flagged", rows, |(_, p, _)| p.flagged),
            column_of("surface_periods_per_return", rows, |(_, p, _)| {
                p.surface_periods_per_return
            }),
            column_of("rotation_number", rows, |(_, p, _)| {
                p.surface_periods_per_return.map(f64::fract)
            }),
            column_of("circle_size", rows, |(_, p, _)| p.circle_size),
            column_of("fourier_tail", rows, |(_, p, _)| p.fourier_tail),
            column_of("x_m", rows, |(_, p, _)| p.state[0]),
            column_of("v_m_s", rows, |(_, p, _)| p.state[1]),
            column_of("twist_rad", rows, |(_, p, _)| p.state[2]),
            column_of("phi_dot_rad_s", rows, |(_, p, _)| p.state[3]),
        ];
        for k in 0..4 {
            c.push(mu(k, false));
            c.push(mu(k, true));
        }
        c
    }

    /// `branches.parquet`.
    pub fn branches(&self) -> Result<DataFrame> {
        let rows: Vec<(&Numbered<'_>, &BranchPoint, &Params)> = self
            .branches
            .iter()
            .flat_map(|b| {
                b.branch
                    .points
                    .iter()
                    .zip(&b.params)
                    .map(move |(p, q)| (b, p, q))
            })
            .collect();
        let index: Vec<u32> = self
            .branches
            .iter()
            .flat_map(|b| 0..b.branch.points.len() as u32)
            .collect();
        let mut cols = vec![
            column_of("branch_id", &rows, |(b, _, _)| b.id),
            column_of("family", &rows, |(b, _, _)| b.branch.family.as_str()),
            column_of("point_index", index, |i| i),
            column_of("param", &rows, |(b, _, _)| b.branch.param.clone()),
            column_of("second_param", &rows, |_| self.second_name()),
            column_of("second_value", &rows, |(b, _, _)| b.second_value),
        ];
        cols.extend(Self::point_columns(&rows));
        cols.push(column_of("newton_iterations", &rows, |(_, p, _)| {
            p.newton_iterations
        }));
        cols.push(column_of("branch_end", &rows, |(b, _, _)| {
            b.branch.end.clone()
        }));
        Ok(DataFrame::new(rows.len(), cols)?)
    }

    fn second_name(&self) -> Option<String> {
        self.job.second.as_ref().map(|(k, _)| k.column().to_owned())
    }

    fn special_rows(&self) -> Vec<(&Numbered<'_>, usize)> {
        self.branches
            .iter()
            .flat_map(|b| (0..b.branch.specials.len()).map(move |i| (b, i)))
            .collect()
    }

    /// `points.parquet`.
    pub fn points(&self) -> Result<DataFrame> {
        let sp = self.special_rows();
        let rows: Vec<(&Numbered<'_>, &BranchPoint, &Params)> = sp
            .iter()
            .map(|(b, i)| (*b, &b.branch.specials[*i].point, &b.special_params[*i]))
            .collect();
        let mut cols = vec![
            column_of("branch_id", &sp, |(b, _)| b.id),
            column_of("family", &sp, |(b, _)| b.branch.family.as_str()),
            column_of("kind", &sp, |(b, i)| b.branch.specials[*i].kind.as_str()),
            column_of("after_index", &sp, |(b, i)| {
                b.branch.specials[*i].after_index as u32
            }),
            column_of("converged", &sp, |(b, i)| b.branch.specials[*i].converged),
            column_of("bracket", &sp, |(b, i)| b.branch.specials[*i].bracket),
            column_of("param", &sp, |(b, _)| b.branch.param.clone()),
            column_of("second_param", &sp, |_| self.second_name()),
            column_of("second_value", &sp, |(b, _)| b.second_value),
        ];
        cols.extend(Self::point_columns(&rows));
        Ok(DataFrame::new(rows.len(), cols)?)
    }

    /// `curves.parquet`: each special point against the second parameter,
    /// one curve per family and kind (`curve`, `cycle:fold` say), in order
    /// of the second parameter.
    pub fn curves(&self) -> Result<DataFrame> {
        let mut sp = self.special_rows();
        sp.sort_by(|(a, i), (b, j)| {
            let ka = (
                a.branch.family.as_str(),
                a.branch.specials[*i].kind.as_str(),
            );
            let kb = (
                b.branch.family.as_str(),
                b.branch.specials[*j].kind.as_str(),
            );
            ka.cmp(&kb).then(
                a.second_value
                    .partial_cmp(&b.second_value)
                    .unwrap_or(std::cmp::Ordering::Equal),
            )
        });
        let kind = |b: &Numbered<'_>, i: usize| b.branch.specials[i].kind.as_str();
        Ok(DataFrame::new(
            sp.len(),
            vec![
                column_of("curve", &sp, |(b, i)| {
                    format!("{}:{}", b.branch.family.as_str(), kind(b, *i))
                }),
                column_of("family", &sp, |(b, _)| b.branch.family.as_str()),
                column_of("kind", &sp, |(b, i)| kind(b, *i)),
                column_of("second_param", &sp, |_| self.second_name()),
                column_of("second_value", &sp, |(b, _)| b.second_value),
                column_of("param", &sp, |(b, _)| b.branch.param.clone()),
                column_of("param_value", &sp, |(b, i)| {
                    b.branch.specials[*i].point.param_value
                }),
                column_of("converged", &sp, |(b, i)| b.branch.specials[*i].converged),
                column_of("branch_id", &sp, |(b, _)| b.id),
                column_of("max_multiplier", &sp, |(b, i)| {
                    b.branch.specials[*i].point.max_multiplier
                }),
                column_of("period_s", &sp, |(b, i)| {
                    b.branch.specials[*i].point.period_s
                }),
            ],
        )?)
    }
}
