#!/usr/bin/env bash
# The report pages (drillsweep report) opened in a real headless Chromium
# (scripts/setup-browser.sh: Debian's chromium, Playwright in a venv), by
# tests/browser against the release binary. Where no browser can be
# installed it prints SKIPPED and why, and exits 0.
# Usage: scripts/test-report.sh [MAIN_JOB_FOLDER] [pytest args...]
#   MAIN_JOB_FOLDER: the main job's result (else the test runs the main job).
#   REPORT_SCREENSHOTS=DIR keeps the test's screenshots there.
set -euo pipefail
cd "$(dirname "$0")/.."
rc=0
py="$(scripts/setup-browser.sh)" || rc=$?
if [ "$rc" = 3 ]; then
  echo "SKIPPED: browser tests of report.html: no Chromium could be installed (above)"
  exit 0
elif [ "$rc" != 0 ]; then
  exit "$rc"
fi
if [ $# -gt 0 ] && [ -d "$1" ]; then export REPORT_MAIN_JOB="$1"; shift; fi
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
export DRILLSWEEP_BIN="${DRILLSWEEP_BIN:-${CARGO_TARGET_DIR:-target}/release/drillsweep}"
exec "$py" -m pytest -q tests/browser "$@"
