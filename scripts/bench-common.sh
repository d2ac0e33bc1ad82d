# Sourced by the scripts/bench-*.sh benchmarks: builds the release binary
# (into $CARGO_TARGET_DIR, default ~/.cache/drillsweep-target) and sets
# `bin` (its path) and `work` (a temporary folder removed on exit), from
# the repository's root; `timed` and `best_of` measure whole processes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/drillsweep-target}"
cargo build --release --locked -q
bin="$CARGO_TARGET_DIR/release/drillsweep"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# timed COMMAND...: one run; prints "wall_s peak_rss_MB" (its output
# discarded; on failure its error output, and exit 1).
timed() {
  /usr/bin/time -f "%e %M" -o "$work/time" "$@" >/dev/null 2>"$work/err" || { cat "$work/err" >&2; exit 1; }
  local w kb
  read -r w kb < "$work/time"
  echo "$w $((kb / 1024))"
}

# best_of N COMMAND...: N runs; prints the best wall and the largest peak.
best_of() {
  local n=$1; shift
  local best="" mb=0 w m
  for _ in $(seq "$n"); do
    read -r w m <<< "$(timed "$@")"
    if [ -z "$best" ] || awk -v a="$w" -v b="$best" 'BEGIN{exit !(a < b)}'; then best=$w; fi
    [ "$m" -gt "$mb" ] && mb=$m
  done
  echo "$best $mb"
}

# measure LABEL COMMAND...: one run; prints "| LABEL | wall s | peak MB |".
measure() {
  local label=$1; shift
  local w m
  read -r w m <<< "$(timed "$@")"
  echo "| $label | $w | $m |"
}
