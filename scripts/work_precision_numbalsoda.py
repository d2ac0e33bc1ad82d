#!/usr/bin/env python3
"""Work-precision of drillsweep against numbalsoda (LSODA in C, the
right-hand side a numba cfunc) on the paper's four points, as
scripts/work_precision.py does for scipy: the error of the mean x maximum
of the paper's window (150-200 s from rest) against drillsweep's RODAS4 at
rtol 1e-10, and the time per case, at equal rtol. numbalsoda takes one
absolute tolerance: 1e-10, the tightest of drillsweep's four (so its steps
are no looser than drillsweep's). It has no event location: the state is
sampled every 1 ms over the window and each maximum of x refined by a
parabola through the three samples around it; that refinement leaves an
error of about 1.7e-10 m (where numbalsoda's errors stop falling with
rtol), so smaller errors are not resolved on its side.

drillsweep's time is its run (`solver.wall_ms`: the integration with its
event location, settling and summary); the Newton shooting of steady
rotation with its Floquet multipliers, which every drillsweep case also
computes and numbalsoda does not, is timed apart (`solver.rotation_ms`) and
shown as a second ratio. The last lines sum the four points at each rtol.

    $(scripts/setup-peers.sh) scripts/work_precision_numbalsoda.py
"""
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np
from numbalsoda import lsoda, lsoda_sig

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_vs_scipy as b  # noqa: E402

RTOLS = [1e-4, 3e-5, 1e-5, 1e-6, 1e-7, 1e-8]
SAMPLE_S = 1e-3


@nb.cfunc(lsoda_sig)
def rhs(t, y, dy, p):
    # p: f0, ca, ka, m, w0, ct, kt, i, kc, s0, nb, eta, rf, rc, eps, tau, mue, mud
    x, v, th, w = y[0], y[1], y[2], y[3]
    gap = x - p[9] * math.sin(p[10] * (th + p[4] * t))
    e = p[11]
    if gap >= e:
        wob = p[8] * gap
    elif gap <= -e:
        wob = 0.0
    else:
        wob = p[8] * (gap + e) ** 2 / (4.0 * e)
    s = 2.0 / math.pi * math.atan(p[14] * w)
    mag = p[17] + (p[16] - p[17]) / (1.0 + p[15] * abs(w))
    arm = p[12] * s * mag + p[13] * s
    dy[0] = v
    dy[1] = (p[0] - p[1] * v - p[2] * x - wob) / p[3]
    dy[2] = w - p[4]
    dy[3] = (-p[5] * w - p[6] * th - wob * arm) / p[7]


def data(m):
    return np.array([m.f0, m.ca, m.ka, m.m, m.w0, m.ct, m.kt, m.i, m.kc, m.s0, m.nb, m.eta,
                     m.rf, m.rc, m.eps, m.tau, m.mue, m.mud], dtype=np.float64)


def mean_xmax(ts, xs):
    out = []
    for k in range(1, len(ts) - 1):
        if xs[k] >= xs[k - 1] and xs[k] > xs[k + 1]:
            a, c, d = xs[k - 1], xs[k], xs[k + 1]
            den = a - 2 * c + d
            out.append(c - (a - d) ** 2 / (8 * den) if den != 0 else c)
    return float(np.mean(out)) if out else float("nan")


def case(fn, y0, p, rtol):
    t_eval = np.concatenate([[0.0], np.arange(b.TRANSIENT, b.DURATION + SAMPLE_S / 2, SAMPLE_S)])
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        u, ok = lsoda(fn, np.array(y0, dtype=np.float64), t_eval, data=p, rtol=rtol, atol=1e-10,
                      mxstep=10_000_000)
        best = min(best, time.perf_counter() - t0)
    assert ok, "numbalsoda failed"
    return mean_xmax(t_eval[1:], u[1:, 0]), best


def main():
    fn = rhs.address
    print("| point | rtol | drillsweep error (m) | drillsweep (ms) | with Floquet (ms) | numbalsoda error (m) | numbalsoda (ms) | numbalsoda / drillsweep | with Floquet |")
    print("|---|---|---|---|---|---|---|---|---|")
    sums = {}
    for name, depth, rpm, klbf, kc in b.POINTS:
        args = [str(b.BIN), "simulate", "--depth-m", str(depth), "--rpm", str(rpm), "--wob-klbf", str(klbf),
                "--kc-n-per-m", str(kc), "--json", "--no-plot", "--window", "fixed",
                "--duration-s", str(b.DURATION), "--transient-s", str(b.TRANSIENT)]
        ref = json.loads(subprocess.run(args + ["--method", "rodas4", "--rtol", "1e-10"], check=True,
                                        capture_output=True, text=True).stdout)
        ref_mean = float(np.mean(ref["x_max"]))
        p = ref["params"]
        model = b.Model(p)
        y0 = [p["operating"]["f_b_n"] / p["formation"]["k_c_n_per_m"], 0.0, 0.0, 0.0]
        for rtol in RTOLS:
            best, best_all, ds = math.inf, math.inf, None
            for _ in range(3):
                ds = json.loads(subprocess.run(args + ["--rtol", f"{rtol:g}"], check=True, capture_output=True,
                                               text=True).stdout)
                best = min(best, ds["solver"]["wall_ms"] / 1e3)
                best_all = min(best_all, (ds["solver"]["wall_ms"] + ds["solver"]["rotation_ms"]) / 1e3)
            e_ds = abs(float(np.mean(ds["x_max"])) - ref_mean)
            m_nb, t_nb = case(fn, y0, data(model), rtol)
            print(f"| {name} | {rtol:g} | {e_ds:.1e} | {best * 1e3:.2f} | {best_all * 1e3:.2f} | "
                  f"{abs(m_nb - ref_mean):.1e} | {t_nb * 1e3:.1f} | {t_nb / best:.1f} | {t_nb / best_all:.1f} |",
                  flush=True)
            s = sums.setdefault(rtol, [0.0, 0.0, 0.0])
            s[0] += best
            s[1] += best_all
            s[2] += t_nb
    for rtol, (ds_s, all_s, nb_s) in sums.items():
        print(f"sum of the four points at rtol {rtol:g}: drillsweep {ds_s * 1e3:.2f} ms ({all_s * 1e3:.2f} ms with "
              f"Floquet), numbalsoda {nb_s * 1e3:.1f} ms: {nb_s / ds_s:.1f}x ({nb_s / all_s:.1f}x with Floquet)")


if __name__ == "__main__":
    main()
