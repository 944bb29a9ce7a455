#!/usr/bin/env bash
# install_test.sh BUILD SOURCE WORK: installs the build into WORK/prefix, then
#  1. builds tests/install/consumer against it (find_package(lctrack)) and
#     runs it: the installed scenario loads, the tracker's reader links;
#  2. runs the installed `lctrack demo` from a folder with no scenarios/,
#     so it must find its seed scenario in the install.
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work/elsewhere"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in bin/lctrack include/lctrack/core/se3.hpp include/lctrack/lctrack/version.hpp \
         share/lctrack/scenarios/piston/scenario.json; do
  [[ -e $work/prefix/$f ]] || { echo "install_test: $f was not installed" >&2; exit 1; }
done
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$work/consumer.log"
cmake --build "$work/consumer" -j2 >> "$work/consumer.log"
out=$("$work/consumer/consumer" "$work/frame.png")
echo "consumer: $out"
version=$(sed -n 's/^project(lctrack VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
expected="lctrack $version: piston, 4 links; frame 48x32"
[[ $out == "$expected" ]] || { echo "install_test: expected '$expected'" >&2; exit 1; }
cd "$work/elsewhere"
"$work/prefix/bin/lctrack" demo --frames 3 --out "$work/demo" > "$work/demo.log"
# The scenario must come from the install, not from the source tree (the
# build's fallback), nor from the working directory.
grep -qF "piston ($work/prefix/share/lctrack/scenarios/piston/scenario.json)" "$work/demo.log" ||
  { echo "install_test: the demo did not take the installed scenario:" >&2; head -1 "$work/demo.log" >&2; exit 1; }
[[ -f $work/demo/report.json ]] ||
  { echo "install_test: the installed demo wrote no report.json" >&2; exit 1; }
echo "install_test: installed, consumer built and ran, demo ran from $work/elsewhere"
