#!/usr/bin/env bash
# `valvesim run` killed with kill -9 during the solve resumes from the last checkpoint when
# the same command runs again, and its report equals that of an uninterrupted run (the same
# metrics.json, byte for byte, on one rank).
#
#   bash killed_solve.sh VALVESIM SOURCE_PATIENT WORK_DIR
set -euo pipefail
valvesim=$1
source=$2
work=$3
a=$work/uninterrupted
b=$work/killed
end=0.002
rm -rf "$a" "$b"
mkdir -p "$work"
cp -r "$source" "$a"
# Checkpoints (and outputs) every 0.5 ms: every step of the preview's 0.5 ms.
printf 'solve:\n  output_interval: 0.5 ms\n' >> "$a/patient.yaml"
"$valvesim" --log-level warn run "$a" --end-time $end

# The same patient with its geometry (preprocess is not what is tested), solved again and
# killed once the first checkpoint is complete (its checksum manifest is written last).
cp -r "$a" "$b"
rm -rf "$b/results" "$b/results.previous" "$b/report"
"$valvesim" --log-level warn run "$b" --end-time $end &
pid=$!
for _ in $(seq 1 60000); do
  [ -f "$b/results/checkpoint.checksums" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
if ! kill -9 "$pid" 2>/dev/null; then
  echo "killed_solve: FAIL: the solve ended before the kill (the test proved nothing)" >&2
  exit 1
fi
wait "$pid" || true
echo "killed_solve: killed the solve after its first checkpoint"
if [ -f "$b/results/solve.complete" ] || [ -e "$b/report" ]; then
  echo "killed_solve: FAIL: a killed solve looks complete" >&2
  exit 1
fi
log=$("$valvesim" run "$b" --end-time $end 2>&1)
echo "$log" | grep -E "run: \[[0-9]/3\]"
if ! echo "$log" | grep -q "solve: resuming from results/checkpoint.h5"; then
  echo "killed_solve: FAIL: the rerun did not resume from the checkpoint" >&2
  exit 1
fi
if ! cmp "$a/report/metrics.json" "$b/report/metrics.json"; then
  echo "killed_solve: FAIL: the resumed run's metrics differ from the uninterrupted run's" >&2
  diff <(tr ',' '\n' < "$a/report/metrics.json") <(tr ',' '\n' < "$b/report/metrics.json") | head -20 >&2
  exit 1
fi
echo "killed_solve: the resumed run's report/metrics.json equals the uninterrupted run's"
