#!/usr/bin/env python3
"""drillsweep against scipy on the paper's four operating points.

The same equations (C1 contact blend, Stribeck friction with a floor,
regularised cutting torque, eq. 8-9 depth of cut), the same parameters (read
from `drillsweep simulate --json`), the same tolerances (drillsweep's default
rtol, or DRILLSWEEP_RTOL, and the same absolute tolerances), integrated with scipy's solve_ivp (LSODA, Radau
and BDF, the last two with the analytic Jacobian) from rest over 200 s; the
time is that of a lean call (no events, no dense output), the summary that
of the same steps with the x-maximum event. The
steady-state summaries (150-200 s) are compared with drillsweep's, and the
time per case is measured in the same run.

Run in the scripts' environment:
    $(scripts/setup-python.sh) scripts/bench_vs_scipy.py
"""
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parent.parent
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", Path.home() / ".cache/drillsweep-target"))
BIN = TARGET / "release" / "drillsweep"
POINTS = [  # name, depth m, rpm, klbf, k_c N/m
    ("normal_1500m", 1500, 163.1, 4.395, 6e6),
    ("stick_slip_1800m", 1800, 171.0, 4.29, 1.09e7),
    ("bit_bounce_1600m", 1600, 176.4, 4.96, 1.83e7),
    ("both_1580m", 1580, 176.4, 4.96, 1.83e8),
]
# Not a paper point: a case that sticks with the default parameters, so that
# the stiff stick phase is compared too (reported apart from the target).
EXTRA = [("stick_slip_reference", 1500, 40.0, 15.0, 6e6)]
DURATION, TRANSIENT = 200.0, 150.0
# drillsweep's default relative tolerance unless DRILLSWEEP_RTOL is set; both
# sides use the one drillsweep reports (and the same absolute tolerances).
RTOL = os.environ.get("DRILLSWEEP_RTOL")
STICK_W = 4e-4


def drillsweep(depth, rpm, klbf, kc):
    args = [str(BIN), "simulate", "--depth-m", str(depth), "--rpm", str(rpm), "--wob-klbf", str(klbf),
            "--kc-n-per-m", str(kc), "--json", "--no-plot", "--window", "fixed", "--duration-s", str(DURATION),
            "--transient-s", str(TRANSIENT)] + ([] if RTOL is None else ["--rtol", RTOL])
    # The run (solver.wall_ms), and the run with the steady rotation's
    # Floquet analysis that drillsweep computes before it (rotation_ms,
    # which scipy does not do).
    best, best_all, out = math.inf, math.inf, None
    for _ in range(5):
        out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        best = min(best, out["solver"]["wall_ms"])
        best_all = min(best_all, out["solver"]["wall_ms"] + out["solver"]["rotation_ms"])
    return out, best / 1e3, best_all / 1e3


class Model:
    """The right-hand side of crates/model/src/system.rs, in Python."""

    def __init__(self, p):
        g, op, fm, bit, br, sm, dm, rop = (p[k] for k in
                                          ("string", "operating", "formation", "bit", "bit_rock", "smoothing", "damping", "rop"))
        area = lambda o, i: math.pi / 4 * (o * o - i * i)
        polar = lambda o, i: math.pi / 32 * (o ** 4 - i ** 4)
        lp = op["depth_m"] - g["bha_length_m"]
        ap, jp = area(g["pipe_outer_diameter_m"], g["pipe_inner_diameter_m"]), polar(g["pipe_outer_diameter_m"], g["pipe_inner_diameter_m"])
        ab, jb = area(g["bha_outer_diameter_m"], g["bha_inner_diameter_m"]), polar(g["bha_outer_diameter_m"], g["bha_inner_diameter_m"])
        rho, f = g["steel_density_kg_per_m3"], g["pipe_lumped_fraction"]
        self.ka = g["youngs_modulus_pa"] * ap / lp
        self.kt = g["shear_modulus_pa"] * jp / lp
        self.m = rho * ab * g["bha_length_m"] + f * rho * ap * lp
        self.i = rho * jb * g["bha_length_m"] + f * rho * jp * lp
        self.ca, self.ct = dm["c_a_n_s_per_m"], dm["c_t_n_m_s_per_rad"]
        self.w0 = op["omega_mr_rad_s"]
        self.kc, self.s0, self.nb, self.eta = fm["k_c_n_per_m"], fm["s0_m"], fm["n_b"], sm["eta_m"]
        self.f0 = op["f_b_n"] * (1 + self.ka / self.kc)
        ropv = max(rop["c1"] * op["f_b_n"] * math.sqrt(self.w0) + rop["c2_m_per_s"], 0.0)
        dc = 2 * math.pi * ropv / self.w0
        self.rf = 2.0 / 3.0 * bit["radius_m"]
        self.rc = br["zeta"] * math.sqrt(bit["radius_m"] * dc)
        self.eps, self.tau, self.mue, self.mud = sm["eps_s_per_rad"], sm["tau_s_per_rad"], br["mu_e"], br["mu_d"]
        assert p["laws"] == {"friction": "stribeck_floor", "contact": "c1_blend", "cutting": "regularised",
                             "depth_of_cut": "rop_eq8", "torsional_damping": "absolute"}

    def parts(self, t, y):
        x, v, th, w = y
        phi = th + self.w0 * t
        sn, cs = math.sin(self.nb * phi), math.cos(self.nb * phi)
        gap = x - self.s0 * sn
        k, e = self.kc, self.eta
        if gap >= e:
            wob, dwob = k * gap, k
        elif gap <= -e:
            wob, dwob = 0.0, 0.0
        else:
            wob, dwob = k * (gap + e) ** 2 / (4 * e), k * (gap + e) / (2 * e)
        s = 2 / math.pi * math.atan(self.eps * w)
        ds = 2 / math.pi * self.eps / (1 + (self.eps * w) ** 2)
        d = 1 + self.tau * abs(w)
        mag = self.mud + (self.mue - self.mud) / d
        dmag = -(self.mue - self.mud) * self.tau * math.copysign(1.0, w) / (d * d)
        arm = self.rf * s * mag + self.rc * s
        darm = self.rf * (ds * mag + s * dmag) + self.rc * ds
        return gap, wob, dwob, arm, darm, cs

    def rhs(self, t, y):
        x, v, th, w = y
        _, wob, _, arm, _, _ = self.parts(t, y)
        return [v, (self.f0 - self.ca * v - self.ka * x - wob) / self.m, w - self.w0,
                (-self.ct * w - self.kt * th - wob * arm) / self.i]

    def jac(self, t, y):
        _, wob, dwob, arm, darm, cs = self.parts(t, y)
        dg_dth = -self.s0 * self.nb * cs
        m, i = self.m, self.i
        return np.array([
            [0, 1, 0, 0],
            [(-self.ka - dwob) / m, -self.ca / m, -dwob * dg_dth / m, 0],
            [0, 0, 0, 1],
            [-dwob * arm / i, 0, (-self.kt - dwob * arm * dg_dth) / i, (-self.ct - wob * darm) / i],
        ])


def scipy_case(model, y0, method, rtol):
    vmax = lambda t, y: y[1]
    vmax.direction = -1
    kw = dict(method=method, rtol=rtol, atol=[1e-10, 1e-9, 1e-8, 1e-7], events=[vmax], dense_output=True)
    if method in ("Radau", "BDF"):
        kw["jac"] = model.jac
    # Timed: the lean call a careful script makes (no events, no dense
    # output; they took most of the time: docs/performance.md). The
    # summary comes from a second call with them, which takes the same
    # steps (the evaluation counts are checked).
    lean = {k: v for k, v in kw.items() if k not in ("events", "dense_output")}
    wall = math.inf
    for _ in range(2):
        t0 = time.perf_counter()
        fast = solve_ivp(model.rhs, (0.0, DURATION), y0, **lean)
        wall = min(wall, time.perf_counter() - t0)
    sol = solve_ivp(model.rhs, (0.0, DURATION), y0, **kw)
    assert sol.nfev == fast.nfev, "the evented call took other steps"
    ts = np.linspace(TRANSIENT, DURATION, 200_001)
    ys = sol.sol(ts)
    gaps = ys[0] - model.s0 * np.sin(model.nb * (ys[2] + model.w0 * ts))
    xmax = [ye[0] for te, ye in zip(sol.t_events[0], sol.y_events[0]) if te >= TRANSIENT]
    stick = bool((ys[3] <= STICK_W).any())
    bounce = bool((gaps <= 0).any())
    regime = {(False, False): "normal", (True, False): "stick_slip", (False, True): "bit_bounce",
              (True, True): "stick_slip_and_bit_bounce"}[(stick, bounce)]
    return dict(regime=regime, xmax=xmax, ssi=(ys[3].max() - ys[3].min()) / (2 * model.w0), nfev=sol.nfev,
                status=sol.status), wall


def main():
    if not BIN.exists():
        subprocess.run(["cargo", "build", "--release", "--locked"], cwd=ROOT, check=True)
    print(f"rtol {RTOL or 'drillsweep default'} (the value each row used is drillsweep's reported one), "
          f"{DURATION:.0f} s from rest, steady window from {TRANSIENT:.0f} s; times are the best of repeated runs")
    print()
    print("| case | rtol | drillsweep (ms) | with Floquet (ms) | method | scipy (s) | ratio | with Floquet | regime agrees | mean x_max diff (m) | x maxima (ds, scipy) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    worst, worst_all = math.inf, math.inf
    for name, depth, rpm, klbf, kc in POINTS + EXTRA:
        ds, t_ds, t_all = drillsweep(depth, rpm, klbf, kc)
        rtol = ds["solver"]["rtol"]
        model = Model(ds["params"])
        p = ds["params"]
        y0 = [p["operating"]["f_b_n"] / p["formation"]["k_c_n_per_m"], 0.0, 0.0, 0.0]
        best = math.inf
        for method in ("LSODA", "Radau", "BDF"):
            r, wall = scipy_case(model, y0, method, rtol)
            best = min(best, wall)
            dmean = abs(np.mean(r["xmax"]) - np.mean(ds["x_max"])) if r["xmax"] else float("nan")
            print(f"| {name} | {rtol:g} | {t_ds * 1e3:.2f} | {t_all * 1e3:.2f} | {method} | {wall:.2f} | "
                  f"{wall / t_ds:.0f} | {wall / t_all:.0f} | "
                  f"{r['regime'] == ds['regime']} ({r['regime']}) | {dmean:.2e} | {len(ds['x_max'])}, {len(r['xmax'])} |")
            sys.stdout.flush()
        if (name, depth, rpm, klbf, kc) in POINTS:
            worst = min(worst, best / t_ds)
            worst_all = min(worst_all, best / t_all)
    print()
    print(f"smallest ratio of the best scipy method to drillsweep over the four paper points: {worst:.0f} "
          f"({worst_all:.0f} with the Floquet analysis)")


if __name__ == "__main__":
    main()
