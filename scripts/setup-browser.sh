#!/usr/bin/env bash
# Creates (or reuses) the browser tests' venv (Playwright, polars, pytest,
# pinned in scripts/requirements-browser.txt) and makes sure Debian's
# Chromium is there (installed with apt-get when missing and this is root).
# Prints the venv's python; exits 3 (after saying why) where no Chromium can
# be had. Playwright drives that Chromium: no browser is downloaded.
#   REPORT_VENV: the venv's folder (default ~/.cache/drillsweep-report-venv)
#   CHROMIUM: the browser (default /usr/bin/chromium)
set -euo pipefail
cd "$(dirname "$0")/.."
chromium="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  echo "installing Debian's chromium" >&2
  if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } >/tmp/drillsweep-apt-chromium.log 2>&1; then
    echo "apt-get could not install chromium (log: /tmp/drillsweep-apt-chromium.log)" >&2
  fi
fi
if [ ! -x "$chromium" ]; then
  echo "no Chromium at $chromium, and none could be installed (not root, or no apt-get)" >&2
  exit 3
fi
venv="${REPORT_VENV:-${HOME}/.cache/drillsweep-report-venv}"
if [ ! -x "$venv/bin/python" ]; then python3 -m venv "$venv" >&2; fi
stamp="$venv/.requirements.sha"
want="$(sha256sum scripts/requirements-browser.txt | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r scripts/requirements-browser.txt >&2
  echo "$want" > "$stamp"
fi
echo "$venv/bin/python"
