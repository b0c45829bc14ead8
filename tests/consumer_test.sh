#!/usr/bin/env bash
# The installed package, used from outside the tree (label package): installs BUILD_DIR into a scratch
# prefix, configures and builds tests/consumer/ against it with find_package(swarmgrid 0.2 REQUIRED), and runs
# it (a small swarm flown through swarmgrid::runtime, NC 0). Then makes the Debian package with cpack,
# unpacks it into a scratch root (dpkg -x) and runs the binary from there.
# Usage: consumer_test.sh BUILD_DIR CXX_COMPILER
set -euo pipefail
build=$(cd "$1" && pwd)
cxx=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$here/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/consumer/consumer"
# The package's own headers carry no path of the build tree.
if grep -rl -- "$build" "$work/prefix/include" "$work/prefix/lib/cmake"; then
  echo "FAIL: the installed files name the build tree $build"; exit 1
fi
echo "ok   installed headers and config free of build-tree paths"
# The Debian package.
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" > "$work/cpack.log") || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/deb/swarmgrid_*.deb)
dpkg-deb -f "$deb" Package Version Depends
dpkg -x "$deb" "$work/root"
"$work/root/usr/bin/swarmgrid" --version
test -f "$work/root/usr/lib/x86_64-linux-gnu/cmake/swarmgrid/swarmgridConfig.cmake" -o -f "$work/root/usr/lib/cmake/swarmgrid/swarmgridConfig.cmake"
echo "ok   $(basename "$deb") unpacks and runs"
