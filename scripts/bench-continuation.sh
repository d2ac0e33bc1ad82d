#!/usr/bin/env bash
# Continuation figures for docs/continuation.md: the one-parameter branches
# of both families over 20-200 rpm at 1800 m, 10 klbf (s0 = 0), the Hopf and
# fold-of-cycles curves over WOB 2-20 klbf (10 values), the Neimark-Sacker
# curve with the default lobed surface, and beside them the 170-cell census
# grid (16 random starts) that draws the same boundaries to 10 rpm. One run
# each of the release binary on this machine; prints a Markdown table.
#   scripts/bench-continuation.sh
source "$(dirname "$0")/bench-common.sh"
case=(--depth-m 1800 --kc-n-per-m 1.09e7)
echo "| run (2 cores) | wall (s) | peak RSS (MB) |"
echo "|---|---|---|"
measure "both families, 20-200 rpm, 10 klbf, s0 = 0" "$bin" continue "${case[@]}" --wob-klbf 10 --set s0_m=0 --param rpm --from 20 --to 200 --out "$work/c1" --no-plot --force
measure "Hopf and fold curves, WOB 2:20:10, s0 = 0" "$bin" continue "${case[@]}" --set s0_m=0 --param rpm --from 20 --to 200 --second wob_klbf=2:20:10 --out "$work/c2" --no-plot --force
measure "Neimark-Sacker curve, WOB 2:20:10, s0 = 1e-5 m" "$bin" continue "${case[@]}" --param rpm --from 40 --to 200 --second wob_klbf=2:20:10 --out "$work/c3" --no-plot --force
measure "census grid 40:200:17 x 2:20:10, 16 starts" "$bin" grid "${case[@]}" --rpm 40:200:17 --wob-klbf 2:20:10 --census 16 --quiet --out "$work/g" --no-plot --force
