#!/usr/bin/env python3
"""Work-precision of drillsweep against scipy's LSODA on the paper's four
points: the error of the mean x maximum of the paper's window (150-200 s
from rest) against a converged reference (drillsweep's RODAS4 at rtol 1e-10),
and the time per case, over a range of tolerances, at equal tolerances on
both sides.

scipy's time is that of a lean solve_ivp call (plain-float right-hand side,
no dense output, no events): event location and dense output took most of
the time of scripts/bench_vs_scipy.py's calls (1500 m, rtol 3e-5: 0.77 s with
both, 0.50 s with events only, 0.27 s with dense output only, 0.18 s with
neither). The accuracy comes from a second call with the x-maximum event,
which takes the same steps (the same number of evaluations): events are
located after each step and do not change the step sequence.

    $(scripts/setup-python.sh) scripts/work_precision.py
"""
import json
import math
import subprocess
import time

import numpy as np
from scipy.integrate import solve_ivp

import bench_vs_scipy as b

RTOLS = [1e-4, 3e-5, 1e-5, 1e-6, 1e-7, 1e-8]


def drillsweep(depth, rpm, klbf, kc, extra):
    args = [str(b.BIN), "simulate", "--depth-m", str(depth), "--rpm", str(rpm), "--wob-klbf", str(klbf),
            "--kc-n-per-m", str(kc), "--json", "--no-plot", "--window", "fixed",
            "--duration-s", str(b.DURATION), "--transient-s", str(b.TRANSIENT)] + extra
    best, out = math.inf, None
    for _ in range(3):
        out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        best = min(best, out["solver"]["wall_ms"] / 1e3)
    return out, best


def scipy_case(model, y0, rtol):
    atol = [1e-10, 1e-9, 1e-8, 1e-7]
    best = math.inf
    for _ in range(2):
        t0 = time.perf_counter()
        lean = solve_ivp(model.rhs, (0.0, b.DURATION), y0, method="LSODA", rtol=rtol, atol=atol)
        best = min(best, time.perf_counter() - t0)
    vmax = lambda t, y: y[1]
    vmax.direction = -1
    ev = solve_ivp(model.rhs, (0.0, b.DURATION), y0, method="LSODA", rtol=rtol, atol=atol, events=[vmax])
    xmax = [ye[0] for te, ye in zip(ev.t_events[0], ev.y_events[0]) if te >= b.TRANSIENT]
    return (float(np.mean(xmax)) if xmax else float("nan")), best, lean.nfev, ev.nfev


def main():
    print("| point | rtol | drillsweep error (m) | drillsweep (ms) | LSODA error (m) | LSODA lean (ms) | LSODA / drillsweep |")
    print("|---|---|---|---|---|---|---|")
    for name, depth, rpm, klbf, kc in b.POINTS:
        ref, _ = drillsweep(depth, rpm, klbf, kc, ["--method", "rodas4", "--rtol", "1e-10"])
        ref_mean = float(np.mean(ref["x_max"]))
        p = ref["params"]
        model = b.Model(p)
        y0 = [p["operating"]["f_b_n"] / p["formation"]["k_c_n_per_m"], 0.0, 0.0, 0.0]
        for rtol in RTOLS:
            ds, t_ds = drillsweep(depth, rpm, klbf, kc, ["--rtol", f"{rtol:g}"])
            e_ds = abs(float(np.mean(ds["x_max"])) - ref_mean)
            m_sp, t_sp, n_lean, n_ev = scipy_case(model, y0, rtol)
            assert n_lean == n_ev, "the event call took other steps"
            e_sp = abs(m_sp - ref_mean)
            print(f"| {name} | {rtol:g} | {e_ds:.1e} | {t_ds * 1e3:.2f} | {e_sp:.1e} | {t_sp * 1e3:.0f} | {t_sp / t_ds:.0f} |", flush=True)


if __name__ == "__main__":
    main()
