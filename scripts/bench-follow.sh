#!/usr/bin/env bash
# Latency of `envelope --well SPEC --follow` for docs/envelope.md: a writer
# appends the sample well's log at one row per 10 ms (its first 100 rows
# written before start-up); with --volve the same on
# 1,000 rows of F-5 (k_c estimated: it moves with every row).
#   scripts/bench-follow.sh [--volve]
source "$(dirname "$0")/bench-common.sh"
echo "## sample well (sweeps/reservoir-section.toml)"
python3 scripts/bench_follow.py "$bin" sweeps/reservoir-section.toml "$work/s" --start 100
if [ "${1:-}" = "--volve" ]; then
  echo "## Volve F-5 (sweeps/volve-f5-samples.toml), rows 100 to 1,100"
  python3 scripts/bench_follow.py "$bin" sweeps/volve-f5-samples.toml "$work/v" --start 100 --rows 1000
fi
