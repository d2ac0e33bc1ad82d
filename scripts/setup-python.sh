#!/usr/bin/env bash
# Creates (or reuses) the scripts' virtual environment from PyPI:
#   scripts/.venv with polars, pyarrow-free reading, matplotlib, jupyter,
#   nbconvert, numpy and scipy, pinned in scripts/requirements.txt.
#   With --package, also builds and installs the Python package `drillsweep`
#   (crates/python, by maturin; fast once its Rust build is warm), pytest and
#   Dask's distributed (the package's optional `dask` extra, for its tests).
# Usage: scripts/setup-python.sh [--package]   (prints the venv's python path)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${DRILLSWEEP_VENV:-$here/.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >&2
fi
stamp="$venv/.requirements.sha"
want="$(sha256sum "$here/requirements.txt" | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt" >&2
  echo "$want" > "$stamp"
fi
if [ "${1:-}" = "--package" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "pytest==9.2.0" "distributed==2026.11.0" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$here/../crates/python" >&2
fi
echo "$venv/bin/python"
