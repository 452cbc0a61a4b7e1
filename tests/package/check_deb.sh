#!/usr/bin/env bash
# The CPack Debian package: builds it from the build tree (BUILD_DIR) and checks that
# `dpkg-deb --info` names the package and `--contents` lists the binary, the headers of every product
# library, the static libraries and the CMake package config.
set -euo pipefail
build_dir=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && cpack -G DEB --config "$build_dir/CPackConfig.cmake" -B "$work" > cpack.log) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/*.deb)
info=$(dpkg-deb --info "$deb")
contents=$(dpkg-deb --contents "$deb")
fail=0
expect() {  # expect <what> <pattern> <text>
  if ! grep -qE "$2" <<< "$3"; then echo "missing $1: /$2/"; fail=1; else echo "ok: $1"; fi
}
expect "package name" "Package: rigcal" "$info"
expect "version" "Version: [0-9]+\.[0-9]+\.[0-9]+" "$info"
expect "dependencies" "Depends: .*libpcl-dev" "$info"
expect "binary" "\./usr/bin/rigcal$" "$contents"
for lib in core search io sim pipeline; do
  expect "rigcal/$lib headers" "\./usr/include/rigcal/$lib/.*\.h$" "$contents"
  expect "librigcal_$lib.a" "\./usr/lib/(.*/)?librigcal_$lib\.a$" "$contents"
done
expect "version header" "\./usr/include/rigcal/version\.h$" "$contents"
expect "CMake config" "\./usr/lib/(.*/)?cmake/rigcal/rigcalConfig\.cmake$" "$contents"
expect "CMake targets" "\./usr/lib/(.*/)?cmake/rigcal/rigcalTargets\.cmake$" "$contents"
if grep -qE "/bench/|librigcal_bench" <<< "$contents"; then echo "the bench library must not be packaged"; fail=1; fi
exit $fail
