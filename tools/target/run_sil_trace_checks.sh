#!/usr/bin/env bash
# SIL-recorded traces on the ECU image (issue 5), run by ctest as target_sil_traces
# (tests/target/CMakeLists.txt); docs/target.md "SIL-recorded traces" and "Worst case by construction".
#   1. cross build of the ECU image and of the worst-case probe (same flags as run_target_checks.sh);
#   2. record_traces: the paper's 7 scenario runs and a fixed-seed randomized suite of cut-in runs
#      through the in-process SIL closed loop, one input trace per run, into <out>/traces;
#   3. every trace: host replay (ecu_replay) and qemu run of the image, commands bit for bit
#      (trace_compare.py); two runs at a time;
#   4. the worst-case probe image: one QP solve driven to its iteration cap, the game on its
#      all-pairs scenes;
#   5. sil_trace_report.py: report.md + steps.csv + parts.csv in <out> with max / p99 / median
#      instructions per step and per part over the paper runs and over the randomized suite, and
#      game_worst + 2 x qp_at_cap + rest against the budget of image.hpp. Fails when a step of a
#      trace exceeds the hard ceiling, a trace is not bit-identical, or an image run fails.
# Usage: run_sil_trace_checks.sh --replay <ecu_replay> --record <record_traces> [--build-dir DIR]
#        [--out DIR] [--random N] [--random-steps S] [--jobs J]
# Exit: 0 ok, 1 a check failed, 2 usage, 77 cross toolchain or qemu missing (ctest: skipped).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
build="$src/build/arm"
replay=""
record=""
out=""
random=100
random_steps=150
jobs=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    --record) record=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --random) random=$2; shift 2 ;;
    --random-steps) random_steps=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) echo "run_sil_trace_checks: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$replay" && -x "$replay" ]] || { echo "run_sil_trace_checks: --replay <ecu_replay> required" >&2; exit 2; }
[[ -n "$record" && -x "$record" ]] || { echo "run_sil_trace_checks: --record <record_traces> required" >&2; exit 2; }
for tool in arm-none-eabi-g++ qemu-system-arm cmake ninja; do
  command -v "$tool" >/dev/null || { echo "run_sil_trace_checks: $tool not found (tools/install_deps.sh cross)"; exit 77; }
done
build=$(realpath -m "$build")
replay=$(realpath "$replay")
record=$(realpath "$record")
out=$(realpath -m "${out:-$build/sil_traces}")
rm -rf "$out/traces" "$out/runs"
mkdir -p "$out/traces" "$out/runs"
py=/usr/bin/python3
fail=0
t_start=$SECONDS

echo "== 1. cross build ($build)"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$src/cmake/toolchain-arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DECODRIVE_TARGET_BUDGET_AT_LINK=OFF >"$out/configure.log"
if ! cmake --build "$build" -j2 --target ecodrive_ecu ecu_worst_case_probe >"$out/build.log" 2>&1; then
  grep -E "error|undefined reference" "$out/build.log" | cut -c1-400 || true
  echo "run_sil_trace_checks: FAIL: cross build (see $out/build.log)"
  exit 1
fi
elf="$build/target/ecodrive_ecu.elf"
probe="$build/target/worst_case/ecu_worst_case_probe.elf"

echo "== 2. SIL runs -> input traces"
"$record" "$out/traces" --random "$random" --random-steps "$random_steps"

echo "== 3. host replay and qemu run per trace ($jobs at a time)"
# One trace: host replay, image under qemu, bit-for-bit comparison; status in <name>.status.
run_one() {
  local t=$1 name
  name=$(basename "$t" .in.trace)
  local d="$out/runs"
  local rc=0
  "$replay" replay "$t" "$d/$name.host.trace" >/dev/null 2>"$d/$name.replay.err" || { echo "replay_failed" >"$d/$name.status"; return 0; }
  (cd "$d" && "$here/run_qemu.sh" "$elf" "$(realpath --relative-to="$d" "$t")" "$name.target.trace" "$name.profile.trace") \
    >"$d/$name.image.log" 2>&1 || rc=$?
  # 8 = a step over the instruction ceiling: the traces are complete, compare them anyway.
  if [[ $rc -ne 0 && $rc -ne 8 ]]; then echo "image_exit_$rc" >"$d/$name.status"; return 0; fi
  if "$py" "$here/trace_compare.py" "$d/$name.target.trace" "$d/$name.host.trace" --json "$d/$name.compare.json" \
      >"$d/$name.compare.txt" 2>&1; then
    echo "ok_exit_$rc" >"$d/$name.status"
  else
    echo "not_bit_identical_exit_$rc" >"$d/$name.status"
  fi
}
export -f run_one
export out here py replay elf
t_runs=$SECONDS
find "$out/traces" -name '*.in.trace' | sort | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
echo "   $(find "$out/traces" -name '*.in.trace' | wc -l) traces in $((SECONDS - t_runs)) s"

# Determinism: a second qemu run of one cut-in trace must give the same counts and commands.
det="$out/traces/paper_cutin_front_leader.in.trace"
if [[ -f "$out/runs/paper_cutin_front_leader.profile.trace" ]]; then
  (cd "$out/runs" && "$here/run_qemu.sh" "$elf" "$(realpath --relative-to="$out/runs" "$det")" rerun.target.trace rerun.profile.trace) >/dev/null 2>&1 || true
  if cmp -s "$out/runs/paper_cutin_front_leader.profile.trace" "$out/runs/rerun.profile.trace" &&
     cmp -s "$out/runs/paper_cutin_front_leader.target.trace" "$out/runs/rerun.target.trace"; then
    echo "   determinism: a second run of paper_cutin_front_leader gives identical instruction counts and commands"
  else
    echo "FAIL: a second run of paper_cutin_front_leader gives different instruction counts or commands"; fail=1
  fi
fi

echo "== 4. worst-case probe (QP at its iteration cap, game on all-pairs scenes)"
prc=0
(cd "$out" && "$here/run_qemu.sh" "$probe") >"$out/worst_case_probe.log" 2>&1 || prc=$?
if [[ $prc -ne 0 ]]; then echo "FAIL: worst-case probe exited with $prc (see $out/worst_case_probe.log)"; fail=1; fi

echo "== 5. report"
"$py" "$here/sil_trace_report.py" --runs "$out/runs" --manifest "$out/traces/manifest.csv" \
  --probe-log "$out/worst_case_probe.log" --out "$out" || fail=1
echo "run_sil_trace_checks: total $((SECONDS - t_start)) s"
if [[ $fail -ne 0 ]]; then echo "run_sil_trace_checks: FAIL (report $out/report.md)"; exit 1; fi
echo "run_sil_trace_checks: OK (report $out/report.md)"
