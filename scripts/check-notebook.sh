#!/usr/bin/env bash
# Executes scripts/explore.ipynb headless on result folders; fails if any
# cell errors. Usage: scripts/check-notebook.sh DEPTH_DIR [GRID_DIR [TRAJECTORY]]
# The venv gets the Python package (crates/python) built and installed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
py="$("$here/setup-python.sh" --package)"
export RESULT_DIR="$(cd "$1" && pwd)"
[ $# -ge 2 ] && export GRID_DIR="$(cd "$2" && pwd)"
[ $# -ge 3 ] && export TRAJECTORY="$(cd "$(dirname "$3")" && pwd)/$(basename "$3")"
out="$(mktemp -d)"
export NOTEBOOK_OUT="$out"
"$py" -m jupyter nbconvert --to notebook --execute "$here/explore.ipynb" \
  --ExecutePreprocessor.timeout=300 --output "$out/explore.executed.ipynb" >&2
for f in bifurcation.png; do test -s "$out/$f" || { echo "notebook drew no $f" >&2; exit 1; }; done
# Without GRID_DIR and TRAJECTORY the notebook computes the grid (with a
# census) and the case through the Python package: all three are drawn.
test -s "$out/regime-map.png" || { echo "notebook drew no regime map" >&2; exit 1; }
if [ -z "${GRID_DIR:-}" ] || [ -s "$GRID_DIR/attractors.parquet" ]; then
  test -s "$out/basin-map.png" || { echo "notebook drew no basin map" >&2; exit 1; }
fi
test -s "$out/case.png" || { echo "notebook drew no case" >&2; exit 1; }
echo "notebook executed: $out/explore.executed.ipynb"
