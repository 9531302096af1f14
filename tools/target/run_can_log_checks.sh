#!/usr/bin/env bash
# The ECU application on the M7 on recorded CAN frames (issue 11 item 2), run by ctest as
# target_can_logs (tests/target/CMakeLists.txt); docs/target.md "CAN log replay".
#   1. cross build of ecodrive_ecu_can (the whole ECU core + mbedtls; the link-time no-heap proof
#      and the post-link nm scan run as part of it);
#   2. record_can_logs.py: candump logs of SIL runs (paper, randomized, fault injection, one on the
#      real-time clock) with the test key, generated here (never committed);
#   3. every log: host replay (ecu_can_replay) and the image under qemu, the transmitted frames bit
#      for bit (can_log_compare.py, which also reports the SIL's own ECU frames); two at a time;
#   4. determinism: a second qemu run of one log gives the same frames and instruction counts;
#   5. static stack bound of the image (stack_bound.py, the ECU entry points listed) >= the painted
#      high-water mark of every run; memory budget of the image's map (memory_budget.py);
#   6. can_replay_report.py: instructions per control period (receive / ecu_step / transmit and
#      the controller's parts) per group, against the ceiling.
# Usage: run_can_log_checks.sh --replay <ecu_can_replay> --sil <sil> [--build-dir DIR] [--out DIR]
#        [--random N] [--jobs J]
# Exit: 0 ok, 1 a check failed, 2 usage, 77 cross toolchain or qemu missing (ctest: skipped).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
build="$src/build/arm"
replay=""
sil=""
out=""
random=10
jobs=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    --sil) sil=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --random) random=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) echo "run_can_log_checks: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$replay" && -x "$replay" ]] || { echo "run_can_log_checks: --replay <ecu_can_replay> required" >&2; exit 2; }
[[ -n "$sil" && -x "$sil" ]] || { echo "run_can_log_checks: --sil <sil> required" >&2; exit 2; }
for tool in arm-none-eabi-g++ qemu-system-arm cmake ninja; do
  command -v "$tool" >/dev/null || { echo "run_can_log_checks: $tool not found (tools/install_deps.sh cross)"; exit 77; }
done
build=$(realpath -m "$build")
replay=$(realpath "$replay")
sil=$(realpath "$sil")
out=$(realpath -m "${out:-$build/can_logs}")
rm -rf "$out/logs" "$out/runs"
mkdir -p "$out/logs" "$out/runs"
py=/usr/bin/python3
key="$src/sil/keys/secoc_test.key"
fail=0
t_start=$SECONDS

echo "== 1. cross build ($build)"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$src/cmake/toolchain-arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DECODRIVE_TARGET_BUDGET_AT_LINK=OFF >"$out/configure.log"
if ! cmake --build "$build" -j2 --target ecodrive_ecu_can >"$out/build.log" 2>&1; then
  grep -E "error|undefined reference|check_no_heap" "$out/build.log" | cut -c1-400 || true
  echo "run_can_log_checks: FAIL: cross build or no-heap proof (see $out/build.log)"
  exit 1
fi
grep -E "^ +(FLASH|RAM):" "$out/build.log" | tail -2 || true
elf="$build/target/ecodrive_ecu_can.elf"
map="$build/target/ecodrive_ecu_can.map"

echo "== 2. SIL runs -> candump logs"
"$py" "$here/record_can_logs.py" --sil "$sil" --key "$key" --out "$out/logs" --random "$random"
manifest="$out/logs/manifest.csv"

echo "== 3. host replay and qemu run per log ($jobs at a time)"
# One log: host replay, image under qemu, frames compared; status in <name>.status.
run_one() {
  local name=$1 log=$2 config=$3 clock=$4 d="$out/runs" rc=0
  "$replay" "$log" "$d/$name.host.log" "$key" "$config" "$clock" >"$d/$name.replay.txt" 2>&1 ||
    { echo "host_replay_failed" >"$d/$name.status"; return 0; }
  (cd "$d" && "$here/run_qemu.sh" "$elf" "$(realpath --relative-to="$d" "$log")" "$name.target.log" "$name.profile.csv" \
     "$(realpath --relative-to="$d" "$key")" "$config" "$clock") >"$d/$name.image.log" 2>&1 || rc=$?
  # 8 = a period over the instruction ceiling: the logs are complete, compare them anyway.
  if [[ $rc -ne 0 && $rc -ne 8 ]]; then echo "image_exit_$rc" >"$d/$name.status"; return 0; fi
  if "$py" "$here/can_log_compare.py" "$d/$name.target.log" "$d/$name.host.log" --sil "$log" \
      --json "$d/$name.compare.json" >"$d/$name.compare.txt" 2>&1; then
    if [[ $rc -eq 0 ]]; then echo "ok" >"$d/$name.status"; else echo "over_ceiling" >"$d/$name.status"; fi
  else
    echo "not_bit_identical" >"$d/$name.status"
  fi
}
export -f run_one
export out here py replay elf key
t_runs=$SECONDS
tail -n +2 "$manifest" | while IFS=, read -r name _group log config clock _rest; do printf '%s\n%s\n%s\n%s\n' "$name" "$log" "$config" "$clock"; done |
  xargs -d '\n' -n 4 -P "$jobs" bash -c 'run_one "$@"' _
echo "   $(($(wc -l <"$manifest") - 1)) logs in $((SECONDS - t_runs)) s"

echo "== 4. determinism"
det=paper_cutin_front_leader
if [[ -f "$out/runs/$det.profile.csv" ]]; then
  (cd "$out/runs" && "$here/run_qemu.sh" "$elf" "../logs/$det.log" rerun.target.log rerun.profile.csv \
     "$(realpath --relative-to="$out/runs" "$key")" "$(awk -F, -v n=$det '$1==n{print $4}' "$manifest")" lockstep) >/dev/null 2>&1 || true
  if cmp -s "$out/runs/$det.profile.csv" "$out/runs/rerun.profile.csv" && cmp -s "$out/runs/$det.target.log" "$out/runs/rerun.target.log"; then
    echo "   a second run of $det gives identical frames and instruction counts"
  else
    echo "FAIL: a second run of $det gives different frames or instruction counts"; fail=1
  fi
fi

echo "== 5. stack bound and memory"
# Indirect calls of the image, each with every target it can reach: the driver loop's CanPort and
# probe (the image's mailbox and instruction counter), the mailbox's byte source/sink
# (semihosting), SecOC's MacEngine (the mbedtls backend), mbedtls' cipher table (AES wrappers)
# and its volatile memset pointer.
"$py" "$here/stack_bound.py" --root "$build/firmware" --root "$build/hal" --root "$build/ecu" \
  --root "$build/target/CMakeFiles/ecodrive_ecu_can.dir" --root "$build/target/CMakeFiles/ecodrive_target_rt.dir" \
  --elf "$elf" --entry Reset_Handler --entry "ecodrive::ecu::ecu_on_frame(" --entry "ecodrive::ecu::ecu_step(" \
  --entry "ecodrive::ecu::ecu_transmit(" --handler Fault_Handler --indirect 'run_constructors=^_GLOBAL__sub_I_' \
  --indirect 'ecodrive::ecu::.*(control_step|ecu_replay)\(=ecodrive::target::.*::(probe_begin|probe_end|probe_step_done|receive_fn|send_fn)\(' \
  --indirect 'ecodrive::target::(mailbox_flush|.*::send_fn)\(=ecodrive::target::.*::sh_sink_write\(' \
  --indirect 'ecodrive::target::.*::(receive_fn|refill)\(=ecodrive::target::.*::sh_source_read\(' \
  --indirect 'ecodrive::hal::.*::compute_tag\(=ecodrive::hal::.*::cmac_fn\(' \
  --indirect 'mbedtls_cipher_(free|setkey|setup|update|finish|reset)|mbedtls_cipher_cmac_(update|finish|starts|reset)|cmac_generate_subkeys=(aes_[a-z_]*_wrap|aes_ctx_alloc|aes_ctx_free)$' \
  --indirect 'mbedtls_platform_zeroize=^memset$' \
  --limit "$((16#$(arm-none-eabi-nm "$elf" | awk '$3=="__stack_size"{print $1}')))" \
  --json "$out/stack.json" >"$out/stack.txt" || fail=1
grep -v '^    ' "$out/stack.txt" | sed 's/^/   /'
bound=$("$py" -c "import json,sys; print(json.load(open(sys.argv[1]))['worst_bytes'])" "$out/stack.json")
hwm=$(sed -n 's/.*stack_high_water_bytes=//p' "$out"/runs/*.image.log | sort -n | tail -1)
echo "   stack: static bound $bound bytes, painted high-water mark ${hwm:-?} bytes (all runs)"
if [[ -z "$hwm" ]] || (( hwm > bound )); then echo "FAIL: measured stack above the static bound (or no run)"; fail=1; fi
"$py" "$here/memory_budget.py" "$map" --stack-json "$out/stack.json" --json "$out/memory.json" >"$out/memory.txt" || fail=1
grep -E "^memory_budget:" "$out/memory.txt" | sed 's/^/   /' || true
grep -h -E "sizeof_(EcuCore|Controller|Receiver|MbedtlsMac|CandumpMailbox)=" "$out/runs/$det.image.log" 2>/dev/null | sed 's/^/   /' || true

echo "== 6. report"
"$py" "$here/can_replay_report.py" --runs "$out/runs" --manifest "$manifest" --out "$out" || fail=1
echo "run_can_log_checks: total $((SECONDS - t_start)) s"
if [[ $fail -ne 0 ]]; then echo "run_can_log_checks: FAIL (report $out/can_report.md)"; exit 1; fi
echo "run_can_log_checks: OK (report $out/can_report.md)"
