#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, docs/reliability.md "Fuzzing") with clang into
# build-fuzz and runs each one, from the committed seeds (tests/fuzz/corpus/<kind>) plus a working
# corpus kept in build-fuzz/corpus/<target>.
#
#   scripts/fuzz.sh                    smoke: 75 s in total, split evenly over the targets (CI)
#   scripts/fuzz.sh --seconds 600      600 s in total
#   scripts/fuzz.sh --runs 1000000     10^6 executions per target (the documented full run)
#   scripts/fuzz.sh --target fuzz_config --runs 100000
#
# Exit 0 when no target crashed, leaked, hung or tripped a sanitizer; 1 otherwise (the reproducer
# is in build-fuzz/artifacts/<target>/; replay it with build-fuzz/bin/<target> <file>).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=75
runs=""
only=""
jobs_build=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --target) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found; run scripts/install-deps.sh (packages clang, libclang-rt-14-dev)" >&2
  exit 1
fi

build=build-fuzz
mkdir -p "$build"
# Warnings gate the gcc build (scripts/build.sh, -Werror in CI); this instrumented clang build only
# hunts crashes, so clang's different warning set does not fail it.
cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIGCAL_FUZZ=ON -DRIGCAL_WERROR=OFF -DRIGCAL_BUILD_TESTS=ON >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target fuzz_targets --parallel "$jobs_build"

declare -A seeds=([fuzz_pcd_header]=pcd [fuzz_ply_header]=ply [fuzz_config]=config
                  [fuzz_mcap_records]=mcap [fuzz_pointcloud2_cdr]=pointcloud2_cdr)
targets=(fuzz_pcd_header fuzz_ply_header fuzz_config fuzz_mcap_records fuzz_pointcloud2_cdr)
[ -n "$only" ] && targets=("$only")
per_target=$(( seconds / ${#targets[@]} ))
[ "$per_target" -lt 1 ] && per_target=1

status=0
summary=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  artifacts="$build/artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  limit=(-max_total_time="$per_target")
  [ -n "$runs" ] && limit=(-runs="$runs")
  dict=()
  [ -f "tests/fuzz/${seeds[$t]}.dict" ] && dict=(-dict="tests/fuzz/${seeds[$t]}.dict")
  log="$build/$t.log"
  echo "fuzz.sh: $t ${limit[*]}"
  start_ms=$(( $(date +%s%N) / 1000000 ))
  set +e
  "$build/bin/$t" "${limit[@]}" "${dict[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" "tests/fuzz/corpus/${seeds[$t]}" >"$log" 2>&1
  rc=$?
  set -e
  elapsed_ms=$(( $(date +%s%N) / 1000000 - start_ms ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  line=$(printf '%-16s rc=%d  execs=%s  time=%d.%03d s  cov=%s  corpus=%s files' "$t" "$rc" "${execs:-?}" \
    $((elapsed_ms / 1000)) $((elapsed_ms % 1000)) "${cov:-?}" "$(ls "$corpus" | wc -l)")
  summary+=("$line")
  if [ "$rc" -ne 0 ]; then
    status=1
    echo "fuzz.sh: $t FAILED (exit $rc); last lines of $log:" >&2
    tail -40 "$log" >&2
  fi
done
echo
echo "fuzz.sh summary:"
printf '  %s\n' "${summary[@]}"
exit $status
