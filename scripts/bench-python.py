"""Figures of the Python package (docs/python.md): its overhead against the
command line on the 170-case grid, and how soon Ctrl-C returns control.

Usage: scripts/.venv/bin/python scripts/bench-python.py  (after
scripts/setup-python.sh --package and cargo build --release)
"""

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import drillsweep

BIN = os.environ.get("DRILLSWEEP_BIN") or os.path.join(
    os.environ.get("CARGO_TARGET_DIR", "target"), "release", "drillsweep")
GRID = dict(rpm=(40, 200, 17), wob_klbf=(2, 20, 10), kc_n_per_m=1.09e7, depth_m=1800)
FLAGS = ["--rpm", "40:200:17", "--wob-klbf", "2:20:10", "--kc-n-per-m", "1.09e7", "--depth-m", "1800"]
REPEAT = 5


def best(f):
    times = []
    for _ in range(REPEAT):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times), sorted(times)[len(times) // 2]


def cli_grid():
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([BIN, "grid", *FLAGS, "--threads", "2", "--out", d + "/g", "--quiet", "--no-plot"],
                       check=True, capture_output=True)


def py_grid():
    drillsweep.grid(**GRID, threads=2, progress=False)


def interrupt_latency():
    """Seconds from SIGINT to KeyboardInterrupt in a long census grid."""
    sent = []

    def fire():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(2.0, fire).start()
    try:
        drillsweep.grid(rpm=(40, 200, 20), wob_klbf=(2, 20, 20), kc_n_per_m=1.09e7, depth_m=1800,
                        census=16, threads=2, progress=False)
    except KeyboardInterrupt:
        return time.perf_counter() - sent[0], threading.active_count()
    raise AssertionError("the grid finished before the interrupt")


if __name__ == "__main__":
    print(f"machine: {os.cpu_count()} cores; best and median of {REPEAT}")
    c = best(cli_grid)
    p = best(py_grid)
    print(f"170-case grid, 2 threads: CLI (whole process, tables written) {c[0]:.3f} s / {c[1]:.3f} s")
    print(f"170-case grid, 2 threads: drillsweep.grid (tables in memory)  {p[0]:.3f} s / {p[1]:.3f} s")
    print(f"python / CLI: {p[0] / c[0]:.3f} (best), {p[1] / c[1]:.3f} (median)")
    lat = [interrupt_latency() for _ in range(3)]
    print("Ctrl-C to KeyboardInterrupt: " + ", ".join(f"{s:.3f} s" for s, _ in lat)
          + f"; Python threads after: {lat[-1][1]}")
    sys.exit(0)
