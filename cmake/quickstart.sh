#!/usr/bin/env bash
# The README's quick start: installs the Debian packages (a no-op when present), builds the
# release preset and runs the main jobs: the solid verification suite (`valvesim verify
# solid`) and `valvesim run` on a copy of the bundled synthetic TAV patient
# (build/release/demo-patient: preprocess, the first 5 ms of the coupled opening, report).
# Exits non-zero if either fails.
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

# The bundled demo patient, copied into the build tree, through the whole pipeline
# (`valvesim run`: preprocess, solve, report) at preview fidelity. The solve runs the first
# 5 ms of the opening: the coupled opening does not yet reach its end (docs/solve.md).
demo=build/release/demo-patient
rm -rf "$demo"
cp -r data/patients/synthetic-tav "$demo"
build/release/pipeline/valvesim run "$demo" --end-time 0.005 || status=$?
echo "quickstart: the demo patient's geometry is in $root/$demo/geometry (open valve.pvd in"
echo "            ParaView), the coupled run in $root/$demo/results (fluid.xdmf,"
echo "            solid/solid.pvd), the report in $root/$demo/report/report.html"
if [ "$status" -ne 0 ]; then
  echo "quickstart: the verification suite or the demo patient failed (exit status $status)" >&2
fi
exit "$status"
