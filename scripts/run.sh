#!/usr/bin/env bash
# Set up (scripts/setup.sh), build in Release, then run derg.
# With no argument derg opens the GUI on the embedded default scenario when a display is there,
# and otherwise runs the default scenario headless and prints its summary.
# Arguments are passed to derg unchanged, e.g. `bash scripts/run.sh run SCENARIO --out DIR`.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

bash scripts/setup.sh
build_dir="${DERG_BUILD_DIR:-build}"
exec "$build_dir/app/derg" "$@"
