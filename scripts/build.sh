#!/usr/bin/env bash
# Installs dependencies (no-op when present), configures and builds rigcal into build/.
# Arguments go to `cmake --build` (e.g. `--target rigcal` builds only the command line).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DRIGCAL_BUILD_PYTHON=ON
cmake --build build --parallel "$(nproc)" "$@"
