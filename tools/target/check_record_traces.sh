#!/usr/bin/env bash
# record_traces is reproducible and writes what the ECU step reads (ctest target_record_traces):
# two recordings of the paper runs + a small randomized suite must be byte-identical, every trace
# must hold the 24-byte header plus one 45-double record per step the manifest states, and the
# host replay (ecu_replay) must accept every trace (header, configuration word, record length).
# Usage: check_record_traces.sh <record_traces> <ecu_replay> <work dir>
set -euo pipefail
record=${1:?usage: check_record_traces.sh <record_traces> <ecu_replay> <work dir>}
replay=${2:?}
work=${3:?}
rm -rf "$work"
mkdir -p "$work"
"$record" "$work/a" --random 5 --random-steps 20 >/dev/null
"$record" "$work/b" --random 5 --random-steps 20 >/dev/null
fail=0
if ! diff -r "$work/a" "$work/b" >/dev/null; then echo "FAIL: two recordings differ"; fail=1; fi
n=$(find "$work/a" -name '*.in.trace' | wc -l)
[[ $n -eq 12 ]] || { echo "FAIL: $n traces, expected 7 paper + 5 random"; fail=1; }
while IFS=, read -r name _group _kind _q _config steps _rest; do
  t="$work/a/$name.in.trace"
  size=$(stat -c %s "$t")
  if (( size != 24 + 45 * 8 * steps )); then echo "FAIL: $name: $size bytes for $steps steps"; fail=1; fi
  "$replay" replay "$t" "$work/a/$name.out.trace" >/dev/null || { echo "FAIL: ecu_replay rejects $name"; fail=1; }
done < <(tail -n +2 "$work/a/manifest.csv")
if [[ $fail -ne 0 ]]; then exit 1; fi
echo "check_record_traces: OK ($n traces, reproducible, replayable)"
