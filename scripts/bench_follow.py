"""Latency of `drillsweep envelope --well SPEC --follow` (docs/envelope.md).

A writer appends a log's rows at a fixed rate to a copy of the spec's log
while the follower runs; each row's latency is the time from its write to
the arrival of its JSON line. Standard library only (no venv needed).

    python3 scripts/bench_follow.py BIN SPEC WORK [--start N] [--rows M] [--period-ms P]

Copies the spec and the files beside it into WORK, the log cut to its
first N rows (start-up), then appends the next M rows one every P ms.
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import threading
import time
import tomllib


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("spec")
    ap.add_argument("work")
    ap.add_argument("--start", type=int, default=100)
    ap.add_argument("--rows", type=int, default=None)
    ap.add_argument("--period-ms", type=float, default=10.0)
    a = ap.parse_args()

    spec_dir = os.path.dirname(os.path.abspath(a.spec))
    spec = tomllib.load(open(a.spec, "rb"))
    well = spec["depth"]["well"]
    log_rel = well["log"]["path"]
    src_log = os.path.normpath(os.path.join(spec_dir, log_rel))
    os.makedirs(a.work, exist_ok=True)
    text = open(a.spec).read().replace(log_rel, "live.csv")
    for key in ("intervals_file", "labels_file"):
        if key in well:
            dst = os.path.join(a.work, os.path.basename(well[key]))
            shutil.copy(os.path.join(spec_dir, well[key]), dst)
            text = text.replace(well[key], os.path.basename(well[key]))
    spec_copy = os.path.join(a.work, "spec.toml")
    open(spec_copy, "w").write(text)

    lines = open(src_log, encoding="utf-8", errors="replace").read().splitlines(True)
    # The header: the first line that is neither empty nor a comment.
    h = next(i for i, l in enumerate(lines) if l.strip() and not l.startswith("#"))
    body = lines[h + 1 :]
    rows = body[a.start :] if a.rows is None else body[a.start : a.start + a.rows]
    log = os.path.join(a.work, "live.csv")
    open(log, "w").writelines(lines[: h + 1] + body[: a.start])

    t0 = time.monotonic()
    p = subprocess.Popen(
        [a.bin, "envelope", "--well", spec_copy, "--follow", "--out",
         os.path.join(a.work, "out"), "--force", "--no-plot"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )
    arrived = {}  # file line -> (arrival of its final line, the line)
    first_seen = {}  # file line -> arrival of its first line (provisional or final)
    ready = threading.Event()
    startup = {}

    def reader():
        for l in p.stdout:
            v = json.loads(l)
            now = time.monotonic()
            if v.get("event") == "ready":
                startup.update(v, wall_s=now - t0)
                ready.set()
            elif "line" in v:
                first_seen.setdefault(v["line"], now)
                if v.get("method") != "provisional":
                    arrived[v["line"]] = (now, v)

    threading.Thread(target=reader, daemon=True).start()
    ready.wait()
    first = h + 1 + a.start + 1  # 1-based line of the first appended row
    written = {}
    with open(log, "a") as f:
        for k, r in enumerate(rows):
            f.write(r)
            f.flush()
            written[first + k] = time.monotonic()
            time.sleep(a.period_ms / 1000.0)
    last = first + len(rows) - 1
    while last not in arrived and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    code = p.wait()

    lat = sorted((first_seen[k] - t) * 1e3 for k, t in written.items() if k in first_seen)
    fin = sorted((arrived[k][0] - t) * 1e3 for k, t in written.items() if k in arrived)
    provisional = sum(1 for k in written if k in arrived and first_seen[k] < arrived[k][0])
    methods = {}
    for k in written:
        if k in arrived:
            m = arrived[k][1].get("method") or arrived[k][1].get("event")
            methods[m] = methods.get(m, 0) + 1
    q = lambda f, v=lat: v[min(len(v) - 1, int(f * len(v)))]
    print(f"start-up: {startup.get('wall_s', 0):.1f} s ({startup.get('nodes')} nodes, "
          f"{startup.get('samples')} samples written before)")
    print(f"rows appended: {len(rows)} at one per {a.period_ms:g} ms; lines back: {len(lat)}; "
          f"exit code {code}")
    print(f"first line of each row, ms: median {q(0.5):.2f}, p90 {q(0.9):.1f}, p95 {q(0.95):.1f}, "
          f"p99 {q(0.99):.1f}, max {lat[-1]:.1f}; within 100 ms: "
          f"{sum(x <= 100 for x in lat)} of {len(lat)}")
    print(f"final lines: median {q(0.5, fin):.2f}, p95 {q(0.95, fin):.1f}, max {fin[-1]:.1f} ms; "
          f"{provisional} rows had a provisional line first")
    print("final lines by method:", dict(sorted(methods.items())))


if __name__ == "__main__":
    main()
