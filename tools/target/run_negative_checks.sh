#!/usr/bin/env bash
# Negative checks of the ECU target proofs: each deliberately broken TU (tests/target/negative/)
# must be rejected by the check it exercises, for the right reason.
#   heap_vector.cpp (std::vector)  -> link fails on the wrapped allocators (proof 1)
#   heap_vector.cpp without wraps  -> post-link nm scan fails (proof 2)
#   recursion.cpp                  -> stack_bound.py reports recursion
#   dynamic_frame.cpp (alloca)     -> stack_bound.py reports an unbounded frame
# Usage: run_negative_checks.sh [--build-dir DIR]   Exit: 0 all rejected, 1 otherwise, 77 no toolchain.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
build="$src/build/arm"
[[ "${1:-}" == "--build-dir" ]] && build=$2
command -v arm-none-eabi-g++ >/dev/null || { echo "run_negative_checks: no arm-none-eabi-g++"; exit 77; }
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
[[ $fail -eq 0 ]] && echo "run_negative_checks: OK (every broken build was rejected)" || echo "run_negative_checks: FAIL"
exit $fail
