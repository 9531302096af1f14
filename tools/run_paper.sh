#!/usr/bin/env bash
# Main job: build the host release, run the paper's closed-loop scenarios, print the energy
# tables beside the paper's, and write CSV time series and PNG plots.
# Usage: tools/run_paper.sh [OUT_DIR]   (default: out/)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-out}
mkdir -p "$out"
out=$(cd "$out" && pwd)

"$root/tools/install_deps.sh" build plot
cd "$root"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j2 --target ecodrive_paper
"$root/build/host-release/sil/ecodrive_paper" --out "$out"
/usr/bin/python3 "$root/tools/plot_runs.py" "$out"
