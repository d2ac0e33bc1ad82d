#!/usr/bin/env bash
# The report pages (drillsweep report) opened in a real headless Chromium:
# installs Debian's chromium if it is missing and this is root, a venv with
# Playwright (driving that Chromium), polars and pytest, then runs
# tests/browser against the release binary. Where no browser can be
# installed, it says SKIPPED and why, and exits 0.
# Usage: scripts/test-report.sh [MAIN_JOB_FOLDER] [pytest args...]
#   MAIN_JOB_FOLDER: the main job's result (else the test runs the main job).
#   REPORT_SCREENSHOTS=DIR keeps the test's screenshots there.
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
  echo "SKIPPED: browser tests of report.html: no Chromium at $chromium, and none could be installed (not root, or no apt-get)"
  exit 0
fi
venv="${REPORT_VENV:-${HOME}/.cache/drillsweep-report-venv}"
if [ ! -x "$venv/bin/python" ]; then python3 -m venv "$venv"; fi
stamp="$venv/.requirements.sha"
want="$(sha256sum scripts/requirements-browser.txt | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r scripts/requirements-browser.txt
  echo "$want" > "$stamp"
fi
if [ $# -gt 0 ] && [ -d "$1" ]; then export REPORT_MAIN_JOB="$1"; shift; fi
export CHROMIUM="$chromium"
export DRILLSWEEP_BIN="${DRILLSWEEP_BIN:-${CARGO_TARGET_DIR:-target}/release/drillsweep}"
exec "$venv/bin/python" -m pytest -q tests/browser "$@"
