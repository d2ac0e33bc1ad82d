#!/usr/bin/env bash
# Sweep-level figures for docs/performance.md: cases per second of a
# 400-case grid and the sample well's 1 m depth sweep on 1 and 2 threads
# (best of three), peak memory of 1,000- to 100,000-case grids, and depth sweeps of the Volve well F-5 (1 m steps, every logged
# sample). Prints a Markdown table; every figure is one run of the release
# binary on this machine.
#   scripts/bench-sweeps.sh
source "$(dirname "$0")/bench-common.sh"
measure() { # label, then the command; prints "label|wall s|peak MB" (one run)
  local label=$1; shift
  local w m
  read -r w m <<< "$(timed "$@" --quiet --no-plot --force)"
  echo "$label|$w|$m"
}
best3() { # as measure, the best wall of three runs (and the largest RSS)
  local label=$1; shift
  local w m
  read -r w m <<< "$(best_of 3 "$@" --quiet --no-plot --force)"
  echo "$label|$w|$m"
}
echo "| run | wall (s) | peak RSS (MB) | cases/s |"
echo "|---|---|---|---|"
row() { IFS='|' read -r label wall mb <<< "$1"; echo "| $label | $wall | $mb | $(awk -v n="$2" -v w="$wall" 'BEGIN{printf "%.1f", n/w}') |"; }
grid400=(grid --name g400 --rpm 40:200:20 --wob-klbf 2:20:20 --kc-n-per-m 1.09e7 --depth-m 1800 --window fixed)
row "$(best3 "400-case grid (200 s per case), 1 thread, best of 3" "$bin" "${grid400[@]}" --threads 1 --out "$work/g1")" 400
row "$(best3 "400-case grid (200 s per case), 2 threads, best of 3" "$bin" "${grid400[@]}" --threads 2 --out "$work/g2")" 400
small=(--duration-s 10 --transient-s 5 --kc-n-per-m 6e6 --depth-m 1500)
row "$(measure "1,000-case grid (10 s per case), 2 threads" "$bin" grid --name m1k --rpm 60:200:100 --wob-klbf 2:10:10 "${small[@]}" --out "$work/m1k")" 1000
row "$(measure "10,000-case grid (10 s per case), 2 threads" "$bin" grid --name m10k --rpm 60:200:100 --wob-klbf 2:10:100 "${small[@]}" --out "$work/m10k")" 10000
tiny=(--duration-s 1 --transient-s 0.5 --kc-n-per-m 6e6 --depth-m 1500)
row "$(measure "1,000-case grid (1 s per case), 2 threads" "$bin" grid --name t1k --rpm 60:200:100 --wob-klbf 2:10:10 "${tiny[@]}" --out "$work/t1k")" 1000
row "$(measure "100,000-case grid (1 s per case), 2 threads" "$bin" grid --name t100k --rpm 60:200:100 --wob-klbf 2:10:1000 --max-cases 100000 "${tiny[@]}" --out "$work/t100k")" 100000
row "$(best3 "sample well, 1 m, both directions (682 cases, settled window), 1 thread, best of 3" "$bin" run sweeps/reservoir-section.toml --threads 1 --out "$work/rs1")" 682
row "$(best3 "sample well, 1 m, both directions (682 cases, settled window), 2 threads, best of 3" "$bin" run sweeps/reservoir-section.toml --threads 2 --out "$work/rs")" 682
if [ -f ../shared/data/volve-usrop/usrop-A5-F5.csv ]; then
  row "$(measure "Volve F-5, 1 m steps (964 depths)" "$bin" run sweeps/volve-f5.toml --out "$work/f5")" 964
  n=$("$bin" run sweeps/volve-f5-samples.toml --out "$work/f5s" --quiet --no-plot --force 2>&1 | sed -n 's/.*: \([0-9]*\) cases.*/\1/p' | tail -1)
  row "$(measure "Volve F-5, every logged sample ($n depths)" "$bin" run sweeps/volve-f5-samples.toml --out "$work/f5s")" "$n"
else
  echo "| Volve F-5 | skipped: ../shared/data/volve-usrop not found | | |"
fi
