#!/usr/bin/env bash
# Test command: install what is missing, build the host release (tests, tools, benchmarks) and
# run the whole ctest suite, then the same suite under ASan + UBSan (host-debug preset).
# Usage: tools/run_tests.sh [--no-sanitizers]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
sanitizers=1
[[ "${1:-}" == "--no-sanitizers" ]] && sanitizers=0

"$root/tools/install_deps.sh" build plot cross vm analysis

echo "== host release: build and ctest"
cmake --workflow --preset host-release
if [[ $sanitizers -eq 1 ]]; then
  echo "== host debug with ASan + UBSan: build and ctest"
  cmake --workflow --preset host-debug
fi
