"""A refined grid against a uniform grid at its finest step: do the refined
points agree with the uniform grid's at the same operating points, and
which of the uniform grid's boundary cells (corners that disagree in
regime or rotation_stable) does the refined grid resolve (all four corners
among its points)?

    python scripts/compare_refined.py REFINED_DIR UNIFORM_DIR
"""

import sys

import polars as pl

KEYS = ["omega_mr_rpm", "f_b_klbf"]


def load(d: str) -> pl.DataFrame:
    c = pl.read_parquet(
        f"{d}/cases.parquet",
        columns=KEYS + ["regime", "rotation_stable"],
    )
    return c.with_columns([pl.col(k).round(9) for k in KEYS]).with_columns(
        (pl.col("regime") + "/" + pl.col("rotation_stable").cast(pl.Utf8)).alias("cls")
    )


def main(refined_dir: str, uniform_dir: str) -> None:
    ref, uni = load(refined_dir), load(uniform_dir)
    both = ref.join(uni, on=KEYS, suffix="_u")
    same = both.filter(pl.col("cls") == pl.col("cls_u")).height
    print(
        f"refined points on the uniform lattice: {both.height} of {ref.height}; "
        f"same regime and rotation_stable: {same} of {both.height}"
    )
    rpm = sorted(uni["omega_mr_rpm"].unique().to_list())
    wob = sorted(uni["f_b_klbf"].unique().to_list())
    cls = {(r, w): c for r, w, c in uni.select(KEYS + ["cls"]).iter_rows()}
    have = set(ref.select(KEYS).iter_rows())
    regime = {(r, w): g for r, w, g in uni.select(KEYS + ["regime"]).iter_rows()}
    kinds: dict[str, list[int]] = {}
    for i in range(len(rpm) - 1):
        for j in range(len(wob) - 1):
            corners = [
                (rpm[i], wob[j]),
                (rpm[i + 1], wob[j]),
                (rpm[i], wob[j + 1]),
                (rpm[i + 1], wob[j + 1]),
            ]
            if len({cls[c] for c in corners}) > 1:
                regimes = sorted({regime[c] for c in corners})
                kind = " | ".join(regimes) if len(regimes) > 1 else "rotation_stable only"
                n = kinds.setdefault(kind, [0, 0])
                n[0] += 1
                n[1] += all(c in have for c in corners)
    total = [sum(v[0] for v in kinds.values()), sum(v[1] for v in kinds.values())]
    print(f"uniform grid's boundary cells: {total[0]}; resolved by the refined grid: {total[1]}")
    for kind, (n, r) in sorted(kinds.items()):
        print(f"  {kind}: {r} of {n}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
