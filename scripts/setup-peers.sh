#!/usr/bin/env bash
# Creates (or reuses) scripts/.venv-peers from PyPI with the benchmark
# peers of scripts/requirements-peers.txt (numba, numbalsoda); prints its
# python. Needs gfortran and cmake (Debian: apt-get install gfortran cmake).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv-peers"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv" >&2
stamp="$venv/.requirements.sha"
want="$(sha256sum "$here/requirements-peers.txt" | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements-peers.txt" >&2
  echo "$want" > "$stamp"
fi
echo "$venv/bin/python"
