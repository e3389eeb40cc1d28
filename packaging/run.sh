#!/usr/bin/env bash
# Set up (packages + build), then run graspforge with the given arguments.
#   packaging/run.sh --headless --output out/    export the three demo shapes
set -euo pipefail
cd "$(dirname "$0")/.."
packaging/setup.sh >&2
exec build/app/graspforge "$@"
