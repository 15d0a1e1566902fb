#!/usr/bin/env bash
# Check generated trees against the real BehaviorTree.CPP: build it (once) from a source
# checkout, build the harness, load and tick every tree given.
#   tools/btcpp_check/check.sh BTCPP_SOURCE_DIR out/bartender/main.xml [more main.xml...]
#   tools/btcpp_check/check.sh --build-only BTCPP_SOURCE_DIR      # library + harness only
# BTCPP_SOURCE_DIR: a BehaviorTree.CPP checkout (e.g. tag 4.10.0; build.sh uses 4.8.2).
# Needs cmake and g++. BTCPP_BUILD_DIR (default /tmp/tampbt-btcpp-build) holds the build;
# HARNESS_OUT (default $BTCPP_BUILD_DIR/harness) the harness binary.
set -euo pipefail
build_only=0
if [ "${1:-}" = --build-only ]; then build_only=1; shift; fi
src=$(realpath "$1"); shift
here=$(dirname "$(realpath "$0")")
build=${BTCPP_BUILD_DIR:-/tmp/tampbt-btcpp-build}
harness=${HARNESS_OUT:-$build/harness}
mkdir -p "$build"

# run a build step quietly; on failure show the end of its log
quiet() {
    local log="$build/last-step.$$.log"
    if ! "$@" >"$log" 2>&1; then
        tail -n 40 "$log" >&2
        echo "check.sh: failed: $*" >&2
        exit 1
    fi
    rm -f "$log"
}

if [ ! -f "$build/libbehaviortree_cpp.so" ]; then
    echo "check.sh: building BehaviorTree.CPP from $src (a few minutes)" >&2
    # Groot2 publisher (ZeroMQ) and SQLite logger off: not needed to load and tick trees
    quiet cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBTCPP_GROOT_INTERFACE=OFF \
        -DBTCPP_SQLITE_LOGGING=OFF -DBTCPP_EXAMPLES=OFF -DBUILD_TESTING=OFF \
        -DBTCPP_BUILD_TOOLS=OFF
    quiet cmake --build "$build" -j"$(nproc)"
fi
# rebuild the harness when its source or the library changed (stamp: hash of both)
stamp=$( { sha256sum "$here/harness.cpp"; echo "$src"; } | sha256sum | cut -d' ' -f1)
if [ ! -x "$harness" ] || [ "$(cat "$harness.stamp" 2>/dev/null)" != "$stamp" ]; then
    # optimised (the library is a Release build): the bench mode times ticks
    # a private temporary name, then rename: concurrent runs never see a half-written binary
    quiet g++ -std=c++17 -O2 "$here/harness.cpp" -I"$src/include" -L"$build" \
        -lbehaviortree_cpp -Wl,-rpath,"$build" -o "$harness.tmp.$$"
    mv -f "$harness.tmp.$$" "$harness"
    echo "$stamp" >"$harness.stamp"
fi
[ "$build_only" = 1 ] && exit 0

"$harness" tree "$@"
for main in "$@"; do
    if [ -d "$(dirname "$main")/actions" ]; then
        "$harness" file "$(dirname "$main")"/actions/*.xml
    fi
done
