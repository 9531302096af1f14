#!/usr/bin/env bash
# selftest.sh: checks of run_in_vm.sh, one case per ctest test (tests/vm/CMakeLists.txt).
# Usage: selftest.sh CASE --can-echo PATH --work DIR [--mode vm|native]
# Cases:
#   can_echo     can_echo in-process checks, then --serve & --ping as two processes; both reports
#                must come back through --out and say "0 failed"; the runner must exit 0
#   exit_status  the command's exit status (7) and its output files come back even on failure
#   out_max      results larger than --out-max fail with 125 and say how to fix it
#   timeout      a command that never ends is killed at --timeout with status 124 and a message
#   bad_input    dynamic binary, missing file, non-empty --out and missing command are refused
#                with status 125 and a named error, without booting
#   native       --native: runs can_echo on the host if it has vcan, else must refuse clearly (125)
#                and still run a command natively on the loopback interface (status, files)
# Prints "PASS/FAIL <check>" lines and exits 0 only if every check passed.
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"; readonly HERE
readonly RUN="$HERE/run_in_vm.sh"
case_="${1:-}"; shift || true
echo_bin=""; work=""; mode=vm
while [[ $# -gt 0 ]]; do
  case "$1" in
    --can-echo) echo_bin="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --mode) mode="$2"; shift 2 ;;
    *) echo "selftest.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n "$work" ]] || { echo "selftest.sh: --work DIR is required" >&2; exit 2; }
rm -rf "$work"; mkdir -p "$work"
if [[ -z "$echo_bin" ]]; then   # no CMake target given: build the self-test program here
  echo_bin="$work/can_echo"
  gcc -std=c11 -O2 -Wall -Wextra -static -o "$echo_bin" "$HERE/can_echo.c" || exit 2
fi
modeflag=(); [[ "$mode" == native ]] && modeflag=(--native)

passed=0; failed=0
check() {  # check NAME CONDITION-STATUS [WHY]
  if [[ "$2" == 0 ]]; then passed=$((passed + 1)); echo "PASS $1"
  else failed=$((failed + 1)); echo "FAIL $1${3:+: $3}"; fi
}
# closing_ok FILE: the report exists and its last line is "N passed, 0 failed" with N > 0.
closing_ok() {
  [[ -f "$1" ]] && tail -n1 "$1" | grep -Eq '^[1-9][0-9]* passed, 0 failed$'
}

case "$case_" in
  can_echo)
    "$RUN" "${modeflag[@]}" --timeout 600 --bin "$echo_bin" --out "$work/out" -- \
      'can_echo --frames 2000 --out "$OUT_DIR/single.txt"; a=$?
       can_echo --serve --out "$OUT_DIR/serve.txt" & s=$!
       can_echo --ping --frames 2000 --out "$OUT_DIR/ping.txt"; b=$?
       wait $s; c=$?
       echo "statuses: single $a ping $b serve $c"; exit $((a | b | c))'
    rc=$?
    check runner_exit_status_0 "$rc" "status $rc"
    closing_ok "$work/out/single.txt"; check single_process_report_0_failed $? "$(tail -n1 "$work/out/single.txt" 2>&1)"
    closing_ok "$work/out/ping.txt"; check ping_report_0_failed $? "$(tail -n1 "$work/out/ping.txt" 2>&1)"
    closing_ok "$work/out/serve.txt"; check serve_report_0_failed $? "$(tail -n1 "$work/out/serve.txt" 2>&1)"
    grep -q 'rtt_us roundtrip_standard_ids: n=2000 ' "$work/out/single.txt" 2>/dev/null
    check rtt_measured_over_2000_frames $? "no rtt line"
    grep -q '^transport=' "$work/out/run_info.txt" 2>/dev/null && [[ -s "$work/out/console.log" ]]
    check console_log_and_run_info_saved $?
    grep -h '^rtt_us' "$work/out/single.txt" "$work/out/ping.txt" 2>/dev/null
    grep -h '^wall_seconds\|^transport' "$work/out/run_info.txt" 2>/dev/null
    ;;
  exit_status)
    echo "input $$" >"$work/in.txt"
    "$RUN" "${modeflag[@]}" --quiet --timeout 300 --file "$work/in.txt" --out "$work/out" -- \
      'mkdir -p out/deep/er && cp in.txt out/deep/er/f.txt && exit 7'
    rc=$?
    check command_status_7_passed_through "$([[ $rc == 7 ]]; echo $?)" "got $rc"
    cmp -s "$work/in.txt" "$work/out/deep/er/f.txt"
    check file_in_and_results_of_a_failing_command_out $?
    ;;
  out_max)
    "$RUN" "${modeflag[@]}" --quiet --timeout 300 --out-max 1 --out "$work/out" -- \
      'head -c 3000000 /dev/urandom >out/big.bin' 2>"$work/err.txt"
    rc=$?
    cat "$work/err.txt"
    check too_big_results_fail_with_125 "$([[ $rc == 125 ]]; echo $?)" "got $rc"
    grep -q 'raise --out-max' "$work/err.txt"; check too_big_results_named_error $?
    ;;
  timeout)
    start=$(date +%s)
    "$RUN" "${modeflag[@]}" --quiet --timeout 8 --out "$work/out" -- 'sleep 100000' 2>"$work/err.txt"
    rc=$?; took=$(( $(date +%s) - start ))
    cat "$work/err.txt"
    check timeout_status_124 "$([[ $rc == 124 ]]; echo $?)" "got $rc"
    grep -q 'TIMEOUT' "$work/err.txt"; check timeout_message $?
    check killed_within_limit_plus_slack "$([[ $took -lt 40 ]]; echo $?)" "took $took s"
    ;;
  bad_input)
    "$RUN" --out "$work/o1" --bin /bin/true -- true 2>"$work/e1.txt"; rc=$?
    check dynamic_binary_refused "$([[ $rc == 125 ]] && grep -q 'statically linked' "$work/e1.txt"; echo $?)" \
      "status $rc: $(cat "$work/e1.txt")"
    "$RUN" --out "$work/o2" --file "$work/no-such-file" -- true 2>"$work/e2.txt"; rc=$?
    check missing_file_refused "$([[ $rc == 125 ]] && grep -q 'no such file' "$work/e2.txt"; echo $?)" "status $rc"
    mkdir -p "$work/o3" && echo stale >"$work/o3/old.txt"
    "$RUN" --out "$work/o3" -- true 2>"$work/e3.txt"; rc=$?
    check non_empty_out_refused "$([[ $rc == 125 ]] && grep -q 'not empty' "$work/e3.txt" && [[ -f "$work/o3/old.txt" ]]; echo $?)" "status $rc"
    "$RUN" --out "$work/o4" 2>"$work/e4.txt"; rc=$?
    check missing_command_refused "$([[ $rc == 125 ]] && grep -q 'no COMMAND' "$work/e4.txt"; echo $?)" "status $rc"
    "$RUN" --out "$work/o5" --timeout 0 -- true 2>"$work/e5.txt"; rc=$?
    check zero_timeout_refused "$([[ $rc == 125 ]] && grep -q 'timeout' "$work/e5.txt"; echo $?)" "status $rc"
    ;;
  native)
    if "$HERE/probe.sh" --native-only >/dev/null 2>&1; then
      "$RUN" --native --timeout 300 --bin "$echo_bin" --out "$work/out" -- \
        'can_echo --frames 500 --out "$OUT_DIR/single.txt"'
      rc=$?
      check native_can_echo_passes "$rc" "status $rc"
      closing_ok "$work/out/single.txt"; check native_report_back $?
    else
      "$RUN" --native --timeout 60 --out "$work/out" -- true 2>"$work/err.txt"; rc=$?
      cat "$work/err.txt"
      check native_without_vcan_refused "$([[ $rc == 125 ]] && grep -q 'native: no vcan0' "$work/err.txt"; echo $?)" "status $rc"
      # The rest of the native path (binaries on PATH, --file, OUT_DIR, status) on the loopback
      # interface, which every host has.
      echo "input $$" >"$work/in.txt"
      "$RUN" --native --iface lo --timeout 60 --bin "$echo_bin" --file "$work/in.txt" --out "$work/lo" -- \
        'command -v can_echo >/dev/null && cp in.txt "$OUT_DIR/copy.txt" && exit 5'
      rc=$?
      check native_status_passed_through "$([[ $rc == 5 ]]; echo $?)" "got $rc"
      cmp -s "$work/in.txt" "$work/lo/copy.txt"; check native_files_in_and_out $?
    fi
    ;;
  *) echo "selftest.sh: unknown case '$case_' (can_echo, exit_status, out_max, timeout, bad_input, native)" >&2; exit 2 ;;
esac
echo "$passed passed, $failed failed"
[[ "$failed" == 0 && "$passed" -gt 0 ]]
