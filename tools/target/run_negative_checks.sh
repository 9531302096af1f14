#!/usr/bin/env bash
# Negative checks of the ECU target proofs: each deliberately broken TU (tests/target/negative/)
# must be rejected by the check it exercises, for the right reason.
#   heap_vector.cpp (std::vector)  -> link fails on the wrapped allocators (proof 1)
#   heap_vector.cpp without wraps  -> post-link nm scan fails (proof 2)
#   recursion.cpp                  -> stack_bound.py reports recursion
#   dynamic_frame.cpp (alloca)     -> stack_bound.py reports an unbounded frame
#   neg_over_budget (the ECU image, target/src/main.cpp with ECODRIVE_NEGATIVE_BURN_INSTRUCTIONS:
#   12 M extra instructions inside the profiled step) on a short demo trace
#                                  -> the image exits with 8 (kOverBudget), profile_report.py fails;
#                                     the normal image passes the same trace
# Usage: run_negative_checks.sh [--build-dir DIR] [--replay HOST_ECU_REPLAY]
#   (--replay defaults to DIR/../tools/target/ecu_replay: DIR is <host build>/target-arm under ctest)
# Exit: 0 all rejected, 1 otherwise, 77 no toolchain.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
build="$src/build/arm"
replay=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    *) echo "run_negative_checks: unknown argument $1" >&2; exit 2 ;;
  esac
done
replay=${replay:-$build/../tools/target/ecu_replay}
command -v arm-none-eabi-g++ >/dev/null || { echo "run_negative_checks: no arm-none-eabi-g++"; exit 77; }
command -v qemu-system-arm >/dev/null || { echo "run_negative_checks: no qemu-system-arm"; exit 77; }
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$src/cmake/toolchain-arm-none-eabi.cmake" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O2 -DNDEBUG" -DECODRIVE_TARGET_BUDGET_AT_LINK=OFF >/dev/null || exit 1
fi
fail=0
expect_fail() {  # expect_fail <what> <pattern> <command...>
  local what=$1 pattern=$2; shift 2
  local log
  log=$("$@" 2>&1); local rc=$?
  if [[ $rc -eq 0 ]]; then
    echo "FAIL: $what was accepted"; echo "$log" | tail -5; fail=1
  elif ! grep -qE "$pattern" <<<"$log"; then
    echo "FAIL: $what was rejected, but not for the expected reason /$pattern/:"; echo "$log" | tail -10; fail=1
  else
    echo "ok: $what rejected: $(grep -E -m1 "$pattern" <<<"$log" | sed 's/^.*\(undefined reference\|FAIL\)/\1/' | cut -c1-150)"
  fi
}
rm -f "$build/target/neg_heap_wrap.elf" "$build/target/neg_heap_nm.elf"
expect_fail "std::vector TU, link with allocator wraps" "undefined reference to .__wrap_(malloc|_Znwj|_sbrk|free|_ZdlPv)" \
  cmake --build "$build" -j2 --target neg_heap_wrap
expect_fail "std::vector TU, no wraps, post-link nm scan" "check_no_heap: FAIL" \
  cmake --build "$build" -j2 --target neg_heap_nm
if cmake --build "$build" -j2 --target neg_stack >/dev/null 2>&1; then
  expect_fail "recursive TU, stack analysis" "FAIL: recursion" \
    /usr/bin/python3 "$here/stack_bound.py" --root "$build/target/CMakeFiles/neg_stack.dir" --entry neg_recursion_entry
  expect_fail "alloca TU, stack analysis" "FAIL: unbounded dynamic frame" \
    /usr/bin/python3 "$here/stack_bound.py" --root "$build/target/CMakeFiles/neg_stack.dir" --entry neg_dynamic_frame_entry
else
  echo "FAIL: the negative stack TUs do not compile"; fail=1
fi
# A step over the instruction ceiling: 3 steps of the eco-baseline demo trace (cheap; the burn
# alone puts every step at > 12 M against the 10 M kStepInstructionCeiling).
work="$build/negative_over_budget"
mkdir -p "$work"
rm -f "$work"/*.trace "$work"/*.log
if [[ ! -x "$replay" ]]; then
  echo "FAIL: no host ecu_replay at $replay (pass --replay)"; fail=1
elif ! "$replay" demo "$work/demo.in.trace" 1 6 3 >"$work/demo.log" 2>&1; then
  echo "FAIL: ecu_replay demo did not write the trace"; cat "$work/demo.log"; fail=1
elif ! cmake --build "$build" -j2 --target ecodrive_ecu neg_over_budget >"$work/build.log" 2>&1; then
  echo "FAIL: the over-budget image (or the ECU image) does not build (see $work/build.log)"; fail=1
else
  run_image() {  # run_image <elf> <name>: qemu run on demo.in.trace; prints the exit code
    local rc=0
    (cd "$work" && "$here/run_qemu.sh" "$1" demo.in.trace "$2.out.trace" "$2.profile.trace") >"$work/$2.log" 2>&1 || rc=$?
    echo "$rc"
  }
  rc=$(run_image "$build/target/ecodrive_ecu.elf" normal)
  if [[ $rc -ne 0 ]] || ! /usr/bin/python3 "$here/profile_report.py" "$work/normal.profile.trace" "$work/normal.log" >"$work/normal.report.log" 2>&1; then
    echo "FAIL: the normal image does not pass the over-budget check's trace (exit $rc, see $work/normal.log)"; fail=1
  else
    echo "ok: normal image on the same trace: exit 0, $(grep -m1 '^profile_report: worst step' "$work/normal.report.log" | sed 's/^profile_report: //' | cut -c1-150)"
  fi
  rc=$(run_image "$build/target/neg_over_budget.elf" over)
  if [[ $rc -ne 8 ]]; then
    echo "FAIL: the over-budget image exited with $rc, expected 8 (ImageExit::kOverBudget)"; tail -5 "$work/over.log"; fail=1
  elif ! grep -q "exceeded the instruction ceiling" "$work/over.log"; then
    echo "FAIL: the over-budget image exited with 8 but did not report the ceiling"; tail -5 "$work/over.log"; fail=1
  else
    echo "ok: step over the budget rejected by the image: exit 8 (kOverBudget), $(grep -m1 'worst_step_instructions' "$work/over.log" | sed 's/^ecodrive-target: //')"
  fi
  if ! cmp -s "$work/normal.out.trace" "$work/over.out.trace"; then
    echo "FAIL: the over-budget image's commands differ from the normal image's (the burn must only cost time)"; fail=1
  fi
  expect_fail "step over the budget, profile report" "profile_report: FAIL: worst step [0-9]+ > ceiling" \
    /usr/bin/python3 "$here/profile_report.py" "$work/over.profile.trace" "$work/over.log"
fi
[[ $fail -eq 0 ]] && echo "run_negative_checks: OK (every broken build was rejected)" || echo "run_negative_checks: FAIL"
exit $fail
