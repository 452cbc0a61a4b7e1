#!/usr/bin/env bash
# Installs the Python packages the bag tests use to write their fixtures (tests/fixtures/write_bags.py):
# independent MCAP / rosbag2 / ROS 1 writers, pinned so a fixture is the same bytes on every machine.
# A no-op when the pinned versions are already installed.
set -euo pipefail
python=${PYTHON:-python3}
pins=(mcap==1.6.0 rosbags==0.11.9)
if "$python" - "${pins[@]}" <<'PY' 2>/dev/null; then
import sys
from importlib.metadata import version
sys.exit(0 if all(version(p.split("==")[0]) == p.split("==")[1] for p in sys.argv[1:]) else 1)
PY
  echo "install-test-deps: ${pins[*]} present"
  exit 0
fi
echo "install-test-deps: pip install ${pins[*]}"
"$python" -m pip install --quiet --break-system-packages "${pins[@]}"
