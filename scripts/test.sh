#!/usr/bin/env bash
# The README's test command (and CI's, through .ci/run): build, then run every test except those
# labelled slow, then the 75 s fuzz smoke. `scripts/test.sh --all` also runs the slow ones (Monte Carlo,
# large benchmarks).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
# The bag tests write their fixtures with pinned Python packages (mcap, rosbags).
bash scripts/install-test-deps.sh
if [ "${1:-}" = "--all" ]; then
  ctest --test-dir build --output-on-failure --timeout 3000
else
  # In parallel: the fixture writers and output folders are per test, and no test times itself.
  ctest --test-dir build --output-on-failure --timeout 600 -LE slow --parallel "$(nproc)"
fi
# Fuzz smoke (docs/reliability.md): the five libFuzzer targets, 75 s in total, in build-fuzz.
bash scripts/fuzz.sh
