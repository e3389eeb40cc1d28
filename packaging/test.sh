#!/usr/bin/env bash
# Set up (packages + build), then run every test. GUI tests need an X server: the whole run is
# wrapped in xvfb-run when no DISPLAY is set.
set -euo pipefail
cd "$(dirname "$0")/.."
packaging/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then
  exec xvfb-run -a -s "-screen 0 1600x1200x24" ctest --test-dir build --output-on-failure -j"$jobs"
fi
exec ctest --test-dir build --output-on-failure -j"$jobs"
