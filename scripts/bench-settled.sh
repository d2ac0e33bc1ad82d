#!/usr/bin/env bash
# The settled window against the fixed one (issue 19's figures for
# docs/performance.md): the 170-case grid at 1800 m (settled on 1 and 2
# threads, fixed on 2; best of 5 whole processes) and Volve F-5 at every
# logged sample (settled and fixed; one run each), with peak memory.
# With OLD_BIN=/path/to/an/older/drillsweep, the same runs of that binary
# too and the verdicts (regime and attractor kind) of both, case by case,
# compared by scripts/compare_verdicts.py (the scripts' virtual
# environment).
#   scripts/bench-settled.sh            # this checkout's release binary
#   OLD_BIN=... scripts/bench-settled.sh
source "$(dirname "$0")/bench-common.sh"
new="$bin"
grid=(grid --rpm 40:200:17 --wob-klbf 2:20:10 --kc-n-per-m 1.09e7 --depth-m 1800 --quiet --no-plot --force)
best5() { # out-dir, then the command: best wall of five runs, and the peak RSS (MB)
  local out=$1; shift
  best_of 5 "$@" --out "$out"
}
once() { # out-dir, then the command: wall of one run, and the peak RSS (MB)
  local out=$1; shift
  timed "$@" --out "$out"
}
report() { # label, binary
  local label=$1 bin=$2
  read -r s2 m2 <<< "$(best5 "$work/$label-settled" "$bin" "${grid[@]}")"
  read -r s1 _ <<< "$(best5 "$work/$label-settled1" "$bin" "${grid[@]}" --threads 1)"
  read -r f2 _ <<< "$(best5 "$work/$label-fixed" "$bin" "${grid[@]}" --window fixed)"
  read -r vs vm <<< "$(once "$work/$label-volve-settled" "$bin" run sweeps/volve-f5-samples-settled.toml --quiet --no-plot --force)"
  read -r vf fm <<< "$(once "$work/$label-volve-fixed" "$bin" run sweeps/volve-f5-samples.toml --quiet --no-plot --force)"
  awk -v l="$label" -v s2="$s2" -v s1="$s1" -v f2="$f2" -v m2="$m2" \
    'BEGIN{printf "| %s | 170-case grid | %.2f s (%d MB) | %.2f s | %.2fx | %.2f s | %.2fx |\n", l, s2, m2, s1, s1/s2, f2, s2/f2}'
  awk -v l="$label" -v vs="$vs" -v vf="$vf" -v vm="$vm" -v fm="$fm" \
    'BEGIN{printf "| %s | Volve F-5, every sample | %.1f s (%d MB) | | | %.1f s (%d MB) | %.2fx |\n", l, vs, vm, vf, fm, vs/vf}'
}
echo "| binary | sweep | settled, 2 threads (peak RSS) | settled, 1 thread | 2 threads / 1 | fixed, 2 threads | settled / fixed |"
echo "|---|---|---|---|---|---|---|"
report new "$new"
if [ -n "${OLD_BIN:-}" ]; then
  report old "$OLD_BIN"
  py="$(scripts/setup-python.sh)"
  "$py" scripts/compare_verdicts.py "$work/old-settled" "$work/new-settled"
  "$py" scripts/compare_verdicts.py "$work/old-volve-settled" "$work/new-volve-settled"
fi
