#!/usr/bin/env bash
# The report page's figures for a result folder: the time and memory of
# `drillsweep report DIR`, the page's size, and the time from opening its
# file in headless Chromium to the page drawn (median of 5 fresh pages).
# Usage: scripts/bench-report.sh DIR   (e.g. the folder of
#   `drillsweep envelope --well sweeps/volve-f5-samples.toml --out DIR`)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="$1"
bin="${DRILLSWEEP_BIN:-${CARGO_TARGET_DIR:-target}/release/drillsweep}"
py="$(scripts/setup-browser.sh)"
/usr/bin/time -f "drillsweep report: %e s, %M KB max RSS" "$bin" report "$dir" >/dev/null
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}" "$py" scripts/bench_report.py "$dir/report.html"
