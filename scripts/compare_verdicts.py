"""Case-by-case verdicts of two runs of one sweep: how many cases keep
their regime and attractor kind, and the ones that change.

    python scripts/compare_verdicts.py OLD_DIR NEW_DIR
"""

import sys

import polars as pl


def main(old_dir: str, new_dir: str) -> None:
    keys = ["case_id", "regime", "attractor_kind", "settle_time_s"]
    old = pl.read_parquet(f"{old_dir}/cases.parquet", columns=keys)
    new = pl.read_parquet(f"{new_dir}/cases.parquet", columns=keys)
    both = old.join(new, on="case_id", suffix="_new")
    same = (pl.col("regime") == pl.col("regime_new")) & (
        pl.col("attractor_kind") == pl.col("attractor_kind_new")
    )
    changed = both.filter(~same)
    n = both.height
    print(
        f"{new_dir}: {n - changed.height} of {n} cases keep regime and kind "
        f"({100 * (n - changed.height) / max(n, 1):.2f} %); "
        f"at the 2,000 s cap: {old.filter(pl.col('settle_time_s') >= 2000).height} before, "
        f"{new.filter(pl.col('settle_time_s') >= 2000).height} now"
    )
    regime_kept = both.filter(pl.col("regime") == pl.col("regime_new")).height
    print(f"  regime alone: {regime_kept} of {n} ({100 * regime_kept / max(n, 1):.2f} %)")
    summary = changed.group_by(
        "regime", "attractor_kind", "regime_new", "attractor_kind_new"
    ).len()
    with pl.Config(tbl_rows=40, tbl_width_chars=160):
        if changed.height:
            print(summary.sort("len", descending=True))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
