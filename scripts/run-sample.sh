#!/usr/bin/env bash
# The README's main job: install dependencies (no-op when present), build, and calibrate the
# shipped sample sweep (car-roof-4 in a simulated room, initial extrinsics ~3 deg / 0.1 m off).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh --target rigcal
build/bin/rigcal calibrate --config sample_data/config.yaml --out out/sample
echo
echo "report: $(pwd)/out/sample/report.html (text: out/sample/report.txt)"
