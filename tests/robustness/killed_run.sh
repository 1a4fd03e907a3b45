#!/usr/bin/env bash
# A preprocess run killed with kill -9 while it writes geometry/, and a staging folder left
# by a process of this machine that ended, leave nothing that looks complete; the next run
# cleans up both (but not another machine's staging folder) and writes the complete folder.
#
#   bash killed_run.sh VALVESIM PATIENT_DIR
set -euo pipefail
valvesim=$1
patient=$2
expected=(frame.yaml landmarks.mrk.json leaflets.vtp leaflets.vtu leaflets.msh lumen.vtp valve.h5)

complete() {
  for f in "${expected[@]}"; do [ -f "$patient/geometry/$f" ] || return 1; done
}

rm -rf "$patient"/geometry "$patient"/geometry.*
# 1. A staging folder of a process that no longer runs, with a partial file in it.
true &
dead=$!
wait "$dead"
host=$(hostname)
mkdir -p "$patient/geometry.tmp-$host-$dead"
echo "partial" > "$patient/geometry.tmp-$host-$dead/frame.yaml"
# ... and one of another machine (a shared file system), which must be left alone.
other="$patient/geometry.tmp-another-machine-$dead"
mkdir -p "$other"

# 2. kill -9 as soon as the run starts writing (its staging folder appears); up to three
#    tries, since the run may finish between two polls.
killed=false
for attempt in 1 2 3; do
  rm -rf "$patient/geometry"
  "$valvesim" --log-level warn preprocess "$patient" &
  pid=$!
  for _ in $(seq 1 3000); do
    [ -d "$patient/geometry.tmp-$host-$pid" ] && break
    sleep 0.01
  done
  if kill -9 "$pid" 2>/dev/null; then
    wait "$pid" || true
    echo "killed_run: killed pid $pid while it wrote $patient/geometry.tmp-$host-$pid (try $attempt)"
    if [ -e "$patient/geometry" ] && ! complete; then
      echo "killed_run: FAIL: an incomplete geometry/ after kill -9" >&2
      exit 1
    fi
    killed=true
    break
  fi
  wait "$pid"
  echo "killed_run: try $attempt: the run ended before the kill"
done
if ! $killed; then
  echo "killed_run: FAIL: no try was killed while writing (the test proved nothing)" >&2
  exit 1
fi

# 3. The same command again: complete geometry/, no staging folders left.
"$valvesim" --log-level warn preprocess "$patient"
if ! complete; then
  echo "killed_run: FAIL: geometry/ incomplete after the rerun" >&2
  exit 1
fi
if [ ! -d "$other" ]; then
  echo "killed_run: FAIL: the staging folder of another machine was removed" >&2
  exit 1
fi
rm -rf "$other"
left=$(find "$patient" -maxdepth 1 -name 'geometry.*')
if [ -n "$left" ]; then
  echo "killed_run: FAIL: left behind: $left" >&2
  exit 1
fi
echo "killed_run: complete geometry/ after the rerun, no staging folder left"
