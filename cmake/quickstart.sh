#!/usr/bin/env bash
# The README's quick start: installs the Debian packages (a no-op when present), builds the
# release preset and runs the main jobs that exist today: the solid verification suite
# (`valvesim verify solid`) and the preprocess stage on a copy of the bundled synthetic
# TAV patient (`valvesim preprocess build/release/demo-patient`). Exits non-zero if either
# fails.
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

# The bundled demo patient, copied so that its geometry/ lands in the build tree.
demo=build/release/demo-patient
rm -rf "$demo"
cp -r data/patients/synthetic-tav "$demo"
build/release/pipeline/valvesim preprocess "$demo" || status=$?
echo "quickstart: the demo patient's cleaned cloud, valve frame, landmarks, fitted surfaces,"
echo "            STEP file and leaflet / lumen meshes are in $root/$demo/geometry; open"
echo "            $root/$demo/geometry/valve.pvd (and the truth: $root/$demo/view.pvd) in ParaView"
if [ "$status" -ne 0 ]; then
  echo "quickstart: the verification suite or the demo patient failed (exit status $status)" >&2
fi
exit "$status"
