#!/usr/bin/env bash
# Static checks of the firmware (firmware/, hal/ target-independent part, target/ for cppcheck):
#   cppcheck 2.10 (warning, style, performance, portability) with the MISRA C:2012 addon where it
#   applies to C++ (.cpp files), and clang-tidy 14 with the curated /.clang-tidy. Zero findings
#   required; suppress only inline with a reason:
#     // NOLINT(check): reason                      (clang-tidy)
#     // cppcheck-suppress id ; reason              (cppcheck, line before)
#   docs/misra_rules.md maps every house rule to the check or flag enforcing it.
# Usage: tools/static_checks.sh [--build-dir DIR] [-j N (<= 2)] [--only cppcheck|clang-tidy]
# Exit: 0 no findings, 1 findings, 77 a tool is missing (tools/install_deps.sh analysis).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/.." && pwd)
build="$src/build/analysis/static"
jobs=2
only=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) echo "static_checks: unknown argument $1" >&2; exit 2 ;;
  esac
done
(( jobs > 2 )) && jobs=2  # shared 2-core machine: never more
for tool in cppcheck clang-tidy-14 cmake; do
  command -v "$tool" >/dev/null || { echo "static_checks: $tool missing (tools/install_deps.sh analysis)"; exit 77; }
done
mkdir -p "$build"
cd "$src" || exit 1

# A host configuration gives compile_commands.json (tests/benchmarks off: only our libraries) and
# the generated CAN codec header the HAL sources include.
if [[ ! -f "$build/compile_commands.json" ]]; then
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DECODRIVE_BUILD_TESTS=OFF \
    -DECODRIVE_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 || { echo "static_checks: configure failed ($build/configure.log)"; exit 1; }
fi
gen_dir="$build/hal/generated"
if [[ -f "$src/hal/ecodrive.dbc" && ! -f "$gen_dir/messages.cpp" ]]; then
  ninja -C "$build" hal/generated/messages.cpp >/dev/null 2>&1 || true
fi

shopt -s nullglob
files=(firmware/src/*.cpp hal/src/*.cpp target/common/*.cpp)
shopt -u nullglob
findings=0

if [[ -z "$only" || "$only" == cppcheck ]]; then
  echo "== cppcheck $(cppcheck --version | awk '{print $2}') + MISRA C:2012 addon"
  mkdir -p "$build/cppcheck"
  # Suppressed globally, with the reason (docs/misra_rules.md):
  #  missingIncludeSystem: system and Eigen headers are deliberately not given to cppcheck (with
  #    Eigen's include path it drops whole files on Eigen's preprocessor tricks).
  #  misra-c2012-12.3 (comma operator): the C addon reads the commas of C++ template argument
  #    lists (Matrix<double, N, 1>) as comma operators; the comma operator itself is not used.
  cppcheck --std=c++17 --language=c++ --enable=warning,style,performance,portability \
    --inline-suppr --suppress=missingIncludeSystem --suppress=missingInclude --suppress=misra-c2012-12.3 \
    --suppress=unmatchedSuppression \
    -I firmware/include -I hal/include -I "$gen_dir" -I target/include -I target/common \
    --addon=misra --cppcheck-build-dir="$build/cppcheck" -j "$jobs" -q \
    --template='{file}:{line}:{column}: {severity}: {message} [{id}]' \
    "${files[@]}" target/src target/common >"$build/cppcheck.txt" 2>&1
  n=$(grep -cE ': (error|warning|style|performance|portability|information): ' "$build/cppcheck.txt" || true)
  cat "$build/cppcheck.txt"
  echo "cppcheck: $n finding(s)"
  findings=$((findings + n))
fi

if [[ -z "$only" || "$only" == clang-tidy ]]; then
  echo "== clang-tidy 14 (.clang-tidy, -j $jobs)"
  # clang rejects GCC's stack/call-graph flags: strip them from a copy of the database.
  # -fconstexpr-steps: clang's default constexpr budget (2^20 steps) is far below GCC's; the
  # game's sequence tables are built at compile time and need more.
  mkdir -p "$build/tidy"
  /usr/bin/python3 - "$build/compile_commands.json" "$build/tidy/compile_commands.json" <<'PY'
import json, sys
db = json.load(open(sys.argv[1]))
drop = ("-fcallgraph-info", "-fstack-usage", "-fno-use-cxa-atexit")
for e in db:
    if "command" in e:
        e["command"] = " ".join(a for a in e["command"].split() if not a.startswith(drop))
    if "arguments" in e:
        e["arguments"] = [a for a in e["arguments"] if not a.startswith(drop)]
json.dump(db, open(sys.argv[2], "w"), indent=1)
PY
  rm -f "$build/tidy/"*.out
  printf '%s\n' "${files[@]}" | xargs -P "$jobs" -I{} sh -c \
    'clang-tidy-14 -p "$1" --quiet --extra-arg=-fconstexpr-steps=200000000 "$2" >"$1/$(echo "$2" | tr / _).out" 2>/dev/null || true' _ "$build/tidy" {}
  cat "$build/tidy/"*.out | grep -E '^(/|[a-z]).*: (warning|error): ' | sort -u >"$build/clang-tidy.txt" || true
  n=$(wc -l <"$build/clang-tidy.txt")
  cat "$build/clang-tidy.txt"
  echo "clang-tidy: $n finding(s) (full output in $build/tidy/*.out)"
  findings=$((findings + n))
fi

if [[ $findings -ne 0 ]]; then
  echo "static_checks: FAIL: $findings finding(s)"
  exit 1
fi
echo "static_checks: OK (zero findings)"
