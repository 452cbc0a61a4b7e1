#!/usr/bin/env bash
# Peak memory of `rigcal calibrate` on a large capture (the target: 100 keyframes x 4 lidars x ~150k
# points per scan must run within 4 GB). docs/reliability.md "Memory".
#
#   scripts/memory_capture.sh [--rigcal build/bin/rigcal] [--dir /tmp/rigcal_memory] [--stops 100] [--threads 2]
#
# 1. a car-roof-4 rig file with dense lidars: top 128 channels x 0.3 deg, left/right 64 channels x
#    0.15 deg (153.6k rays per scan each), rear rosette at 1.5 M points/s (150k per 0.1 s scan);
# 2. `rigcal simulate` of a room, stop-and-go, --stops stops over 360 deg (one scan per lidar per stop),
#    plus sweep/poses.txt of the true base poses (the ICP trajectory is not what is measured) and
#    `keyframes: {angle_deg: 1.0}` so that every stop is a keyframe;
# 3. `/usr/bin/time -v rigcal calibrate`: prints peak RSS ("Maximum resident set size") and wall time.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
rigcal="$here/build/bin/rigcal"
dir=/tmp/rigcal_memory
stops=100
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rigcal) rigcal="$2"; shift 2 ;;
    --dir) dir="$2"; shift 2 ;;
    --stops) stops="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 1 ;;
  esac
done
mkdir -p "$dir"
rig="$dir/dense-rig.yaml"
python3 - "$here/configs/rigs/car-roof-4.yaml" "$rig" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
blocks = re.split(r'(?m)^(  [a-z]+:\n)', text)
out = blocks[0]
for name, body in zip(blocks[1::2], blocks[2::2]):
    if name.strip() == 'top:':
        body = re.sub(r'channels: \d+', 'channels: 128', body)
        body = re.sub(r'azimuth_resolution_deg: [0-9.]+', 'azimuth_resolution_deg: 0.3', body)
    elif name.strip() in ('left:', 'right:'):
        body = re.sub(r'channels: \d+', 'channels: 64', body)
        body = re.sub(r'azimuth_resolution_deg: [0-9.]+', 'azimuth_resolution_deg: 0.15', body)
    elif name.strip() == 'rear:':
        body = re.sub(r'point_rate_hz: \d+', 'point_rate_hz: 1500000', body)
    out += name + body
open(sys.argv[2], 'w').write(out)
PY
sim="$dir/sim"
if [[ ! -f "$sim/sweep/poses.txt" ]]; then
  /usr/bin/time -f "simulate: %e s wall, %M KB peak RSS" \
    "$rigcal" simulate --rig "$rig" --scene room --stops "$stops" --seed 11 --init-error-deg 1 --init-error-m 0.02 \
      --threads "$threads" --force --out "$sim" > "$dir/simulate.log"
  # poses.txt (TUM: stamp tx ty tz qx qy qz qw) from ground_truth.yaml's poses list.
  python3 - "$sim/ground_truth.yaml" "$sim/sweep/poses.txt" <<'PY'
import re, sys, math
out = open(sys.argv[2], 'w')
for line in open(sys.argv[1]):
    m = re.search(r'stamp_ns: (\d+), T_world_base: (.*)\}', line)
    if not m: continue
    v = [float(x) for x in re.findall(r'-?[0-9.]+(?:e-?\d+)?', m.group(2))]
    R = [v[0:3], v[4:7], v[8:11]]; t = (v[3], v[7], v[11])
    tr = R[0][0] + R[1][1] + R[2][2]
    if tr > 0:
        s = 0.5 / math.sqrt(tr + 1); w = 0.25 / s
        x = (R[2][1] - R[1][2]) * s; y = (R[0][2] - R[2][0]) * s; z = (R[1][0] - R[0][1]) * s
    else:
        i = max(range(3), key=lambda k: R[k][k]); j = (i + 1) % 3; k = (i + 2) % 3
        s = 2 * math.sqrt(1 + R[i][i] - R[j][j] - R[k][k])
        q = [0, 0, 0]; q[i] = 0.25 * s; q[j] = (R[j][i] + R[i][j]) / s; q[k] = (R[k][i] + R[i][k]) / s
        w = (R[k][j] - R[j][k]) / s; x, y, z = q
    ns = int(m.group(1))
    out.write(f"{ns // 10**9}.{ns % 10**9:09d} {t[0]:.9f} {t[1]:.9f} {t[2]:.9f} {x:.12f} {y:.12f} {z:.12f} {w:.12f}\n")
PY
  printf 'keyframes: {angle_deg: 1.0}\n' >> "$sim/config.yaml"
fi
echo "capture: $(du -sh "$sim/sweep" | cut -f1) in $(find "$sim/sweep" -name '*.pcd' | wc -l) scans"
/usr/bin/time -v "$rigcal" calibrate --config "$sim/config.yaml" --out "$dir/out" --threads "$threads" \
  > "$dir/calibrate.log" 2> "$dir/calibrate.time" || echo "calibrate exit code $?"
grep -E "read |keyframes:|result:" "$dir/calibrate.log" || true
grep -E "Maximum resident set size|Elapsed \(wall clock\)|User time|Exit status" "$dir/calibrate.time"
