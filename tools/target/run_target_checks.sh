#!/usr/bin/env bash
# ECU target checks (issue 5), run by ctest from the host build (tests/target/CMakeLists.txt):
#   1. cross build of the ECU image (Cortex-M7, cmake/toolchain-arm-none-eabi.cmake) with the
#      link-time no-heap proof (--wrap) and the post-link nm scan (check_no_heap.sh);
#   2. for every input trace (demo traces written by the host replay for each controller kind,
#      plus data/target_traces/*.trace recorded by the SIL): run the image under qemu, replay the
#      same trace on the host, require the commands to be equal bit for bit (trace_compare.py),
#      report instructions per part and fail above the step ceiling (profile_report.py);
#   3. static worst-case stack bound of the image from the .su/.ci files (stack_bound.py), which
#      must cover the high-water mark measured under qemu by stack painting;
#   4. flash and RAM per module from the map file against the budget (memory_budget.py).
# Usage: run_target_checks.sh --replay <host ecu_replay> [--build-dir DIR] [--out DIR] [--steps N]
# Exit: 0 ok, 1 a check failed, 77 cross toolchain or qemu missing (ctest: skipped).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
build="$src/build/arm"
replay=""
out=""
steps=150
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    *) echo "run_target_checks: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$replay" && -x "$replay" ]] || { echo "run_target_checks: --replay <ecu_replay> required" >&2; exit 2; }
for tool in arm-none-eabi-g++ qemu-system-arm cmake ninja; do
  command -v "$tool" >/dev/null || { echo "run_target_checks: $tool not found (tools/install_deps.sh cross)"; exit 77; }
done
out=${out:-$build/checks}
mkdir -p "$out"
py=/usr/bin/python3
fail=0

echo "== 1. cross build ($build)"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$src/cmake/toolchain-arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O2 -DNDEBUG" -DECODRIVE_TARGET_BUDGET_AT_LINK=OFF >"$out/configure.log"
brc=0
cmake --build "$build" -j2 --target ecodrive_ecu >"$out/build.log" 2>&1 || brc=$?
grep -E "FLASH|RAM|check_no_heap|error|undefined reference" "$out/build.log" | cut -c1-400 || true
if [[ $brc -ne 0 ]]; then
  echo "run_target_checks: FAIL: cross build or no-heap link check (see $out/build.log)"
  exit 1
fi
elf="$build/target/ecodrive_ecu.elf"
map="$build/target/ecodrive_ecu.map"

echo "== 3. static stack bound"
"$py" "$here/stack_bound.py" --root "$build/firmware" --root "$build/hal" \
  --root "$build/target/CMakeFiles/ecodrive_ecu.dir" --root "$build/target/CMakeFiles/ecodrive_target_rt.dir" \
  --elf "$elf" --entry "ecodrive::controller_step(" --entry Reset_Handler --handler Fault_Handler \
  --indirect 'run_constructors=^_GLOBAL__sub_I_' --limit "$((16#$(arm-none-eabi-nm "$elf" | awk '$3=="__stack_size"{print $1}')))" \
  --json "$out/stack.json" >"$out/stack.txt" || fail=1
grep -v '^    ' "$out/stack.txt"
bound=$("$py" -c "import json,sys; print(json.load(open(sys.argv[1]))['worst_bytes'])" "$out/stack.json")

echo "== 2. qemu runs against the host replay"
traces=()
for kind in 0 1 2; do
  "$replay" demo "$out/demo_kind$kind.in.trace" "$kind" 6 "$steps" >/dev/null
  traces+=("$out/demo_kind$kind.in.trace")
done
shopt -s nullglob
for t in "$src"/data/target_traces/*.trace; do traces+=("$t"); done
shopt -u nullglob
hwm_max=0
for t in "${traces[@]}"; do
  name=$(basename "$t" .trace); name=${name%.in}
  echo "-- $name"
  "$replay" replay "$t" "$out/$name.host.trace" >/dev/null || { echo "FAIL: host replay of $t"; fail=1; continue; }
  rc=0
  (cd "$out" && "$here/run_qemu.sh" "$elf" "$(realpath --relative-to="$out" "$t")" "$name.target.trace" "$name.profile.trace") \
    >"$out/$name.image.log" 2>&1 || rc=$?
  grep -E "calibration|stack_high|worst_step|exit=|FAULT|fatal|rejected" "$out/$name.image.log" | sed 's/^/   /'
  # 8 = a step over the instruction ceiling: the traces are complete, report them anyway.
  if [[ $rc -ne 0 ]]; then echo "FAIL: image exited with $rc (ImageExit, target/include/ecodrive_target/image.hpp)"; fail=1; fi
  if [[ $rc -ne 0 && $rc -ne 8 ]]; then continue; fi
  "$py" "$here/trace_compare.py" "$out/$name.target.trace" "$out/$name.host.trace" --json "$out/$name.compare.json" || fail=1
  "$py" "$here/profile_report.py" "$out/$name.profile.trace" "$out/$name.image.log" --json "$out/$name.profile.json" || fail=1
  exp=$(sed -n 's/.*calibration_expected_instructions=//p' "$out/$name.image.log")
  got=$(sed -n 's/.*calibration_measured_instructions=//p' "$out/$name.image.log")
  if (( got < exp || got > exp + 16 )); then echo "FAIL: instruction calibration $got for $exp"; fail=1; fi
  hwm=$(sed -n 's/.*stack_high_water_bytes=//p' "$out/$name.image.log")
  (( hwm > hwm_max )) && hwm_max=$hwm
done
# Determinism: a second run of the last trace must give the same counts, instruction for instruction.
if [[ -f "$out/$name.profile.trace" ]]; then
  (cd "$out" && "$here/run_qemu.sh" "$elf" "$(realpath --relative-to="$out" "$t")" rerun.target.trace rerun.profile.trace) >/dev/null 2>&1 || true
  if cmp -s "$out/$name.profile.trace" "$out/rerun.profile.trace" && cmp -s "$out/$name.target.trace" "$out/rerun.target.trace"; then
    echo "determinism: second run of $name gives identical instruction counts and commands"
  else
    echo "FAIL: a second run of $name gives different instruction counts or commands"; fail=1
  fi
fi
echo "stack: static bound $bound bytes, measured high-water mark $hwm_max bytes (painting, all runs)"
if (( hwm_max > bound )); then echo "FAIL: measured stack exceeds the static bound: the analysis misses a path"; fail=1; fi

echo "== libm agreement newlib vs glibc (information: explains a bit-for-bit failure)"
if cmake --build "$build" -j2 --target ecu_libm_probe >"$out/libm_build.log" 2>&1 &&
   (cd "$out" && "$here/run_qemu.sh" "$build/target/ecu_libm_probe.elf" libm_probe.bin >/dev/null 2>&1); then
  "$py" "$here/libm_compare.py" "$out/libm_probe.bin" || true
else
  echo "libm probe did not run (see $out/libm_build.log)"
fi

echo "== 4. memory budget"
"$py" "$here/memory_budget.py" "$map" --stack-json "$out/stack.json" --json "$out/memory.json" >"$out/memory.txt" || fail=1
cat "$out/memory.txt"

if [[ $fail -ne 0 ]]; then echo "run_target_checks: FAIL (details in $out)"; exit 1; fi
echo "run_target_checks: OK (reports in $out)"
