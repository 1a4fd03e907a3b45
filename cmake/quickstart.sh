#!/usr/bin/env bash
# The README's quick start: installs the Debian packages (a no-op when present), builds the
# release preset and runs the main job, today the solid verification suite
# (`valvesim verify solid`). Exits with the status of that run (0: every case passed).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

bash cmake/install-deps.sh
source cmake/ccache-env.sh
valvesim_ccache_env "$root"
echo "quickstart: ccache in $CCACHE_DIR (base $CCACHE_BASEDIR)"

cmake --preset release
cmake --build --preset release

json=build/release/verify-solid.json
status=0
build/release/pipeline/valvesim verify solid --json "$json" || status=$?
echo
echo "quickstart: measured vs reference table above; the same as JSON in $root/$json"
if [ "$status" -ne 0 ]; then
  echo "quickstart: the verification suite reported failures (exit status $status)" >&2
fi
exit "$status"
