#!/usr/bin/env bash
# run_fuzz.sh: build the CAN HAL libFuzzer targets with clang (ASan + UBSan), seed their corpora
# from real encoded frames and candump lines (can_seed_corpus), and fuzz each target for a fixed
# time. Exit status 0 only if no target found a crash, leak, sanitizer report or invariant break.
#
# Usage: tools/run_fuzz.sh [SECONDS_PER_TARGET (default 60)]
# Environment: FUZZ_BUILD_DIR (default <repo>/build/fuzz), FUZZ_JOBS (build -j, default 2),
#              CXX_FUZZ (default clang++), FUZZ_OUT (default $FUZZ_BUILD_DIR/fuzz-out).
# Findings (crash-*, leak-*, timeout-*) are left in $FUZZ_OUT/<target>/ together with the log.
set -euo pipefail

readonly REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly SECS="${1:-60}"
readonly BUILD="${FUZZ_BUILD_DIR:-$REPO/build/fuzz}"
readonly OUT="${FUZZ_OUT:-$BUILD/fuzz-out}"
readonly JOBS="${FUZZ_JOBS:-2}"
readonly CXX_FUZZ="${CXX_FUZZ:-clang++}"
readonly CC_FUZZ="${CC_FUZZ:-clang}"

[[ "$SECS" =~ ^[0-9]+$ ]] || { echo "run_fuzz: seconds must be an integer" >&2; exit 2; }

cmake -S "$REPO" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX_FUZZ" -DCMAKE_C_COMPILER="$CC_FUZZ" \
  -DECODRIVE_BUILD_FUZZ=ON -DECODRIVE_BUILD_TESTS=OFF -DECODRIVE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target fuzz_can_rx fuzz_candump can_seed_corpus

rm -rf "$OUT"
mkdir -p "$OUT/fuzz_can_rx/corpus" "$OUT/fuzz_candump/corpus"
"$BUILD/hal/can_seed_corpus" "$OUT/fuzz_can_rx/corpus" "$OUT/fuzz_candump/corpus"

status=0
for target in fuzz_can_rx fuzz_candump; do
  dir="$OUT/$target"
  echo "run_fuzz: $target for ${SECS}s (corpus $(ls "$dir/corpus" | wc -l) seeds)"
  set +e
  ( cd "$dir" && "$BUILD/hal/fuzz/$target" -max_total_time="$SECS" -max_len=4096 \
      -print_final_stats=1 -artifact_prefix="$dir/" corpus ) >"$dir/fuzz.log" 2>&1
  rc=$?
  set -e
  grep -E "^(stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb)" "$dir/fuzz.log" \
    | sed "s/^/run_fuzz: $target /" || true
  if [[ $rc -ne 0 ]] || ls "$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* >/dev/null 2>&1; then
    echo "run_fuzz: $target FOUND A PROBLEM (exit $rc); see $dir/fuzz.log" >&2
    tail -30 "$dir/fuzz.log" >&2
    status=1
  else
    echo "run_fuzz: $target clean"
  fi
done
exit $status
