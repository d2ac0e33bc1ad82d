#!/usr/bin/env bash
# Envelope figures for docs/envelope.md and docs/performance.md: the
# envelope at every logged depth of the sample well (interpolated between
# nodes) against its stretches computed in full, and with --volve the same
# at every logged depth of Volve F-5 (17,883 depths; about 17 minutes on 2
# cores). One run each of the release binary; prints a Markdown table.
#   scripts/bench-envelope.sh [--volve]
source "$(dirname "$0")/bench-common.sh"
well=sweeps/reservoir-section.toml
echo "| run (2 cores) | wall (s) | peak RSS (MB) |"
echo "|---|---|---|"
measure "sample well, every logged depth (1,361), tracked" "$bin" envelope --well "$well" --out "$work/s" --check-starts 0 --no-plot --force
measure "sample well, its 6 stretches in full" "$bin" envelope --well "$well" --per-stretch --out "$work/p" --check-starts 0 --no-plot --force
if [ "${1:-}" = "--volve" ]; then
  measure "Volve F-5, every logged depth (17,883), tracked" "$bin" envelope --well sweeps/volve-f5-samples.toml --out "$work/v" --check-starts 0 --no-plot --force
fi
