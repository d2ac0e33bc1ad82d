#!/usr/bin/env python3
"""Model ROP against logged ROP, and the predicted regime profile.

For each result folder of a depth sweep over a log (for example
results/volve-f5), prints the bias and R^2 of the model's ROP against the
measured ROP, for eq. 8 at the nominal operating point
(`rop_nominal_m_per_h`) and for the time mean of eq. 8 along the simulated
motion (`rop_m_per_h`), and the share of depths in each regime.

    $(scripts/setup-python.sh) scripts/rop_vs_log.py results/volve-f5 results/volve-f7
"""
import sys
from pathlib import Path

import polars as pl


def stats(pred: pl.Series, meas: pl.Series) -> tuple[float, float, float]:
    err = pred - meas
    bias = err.mean()
    ss_res = (err ** 2).sum()
    ss_tot = ((meas - meas.mean()) ** 2).sum()
    return bias, 1.0 - ss_res / ss_tot, meas.mean()


for d in sys.argv[1:]:
    c = pl.read_parquet(Path(d) / "cases.parquet")
    ok = c.filter((pl.col("status") == "ok") & pl.col("measured_rop_m_per_h").is_not_null())
    print(f"## {Path(d).name}: {c.height} depths, {ok.height} simulated with a measured ROP, "
          f"{c.filter(pl.col('status') == 'error').height} without log data")
    for col in ("rop_nominal_m_per_h", "rop_m_per_h"):
        bias, r2, mean = stats(ok[col], ok["measured_rop_m_per_h"])
        print(f"- {col}: bias {bias:+.2f} m/h (measured mean {mean:.2f} m/h), R^2 {r2:.3f}")
    shares = ok.group_by("regime").len().with_columns((pl.col("len") / ok.height).alias("share")).sort("regime")
    print("- regimes: " + ", ".join(f"{r} {s:.1%}" for r, s in zip(shares["regime"], shares["share"])))
