#!/usr/bin/env bash
# Check generated trees against the real BehaviorTree.CPP: build it (once) from a source
# checkout, build the harness, load and tick every tree given.
#   tools/btcpp_check/check.sh BTCPP_SOURCE_DIR out/bartender/main.xml [more main.xml...]
# BTCPP_SOURCE_DIR: a BehaviorTree.CPP checkout (e.g. tag 4.10.0). Needs cmake and g++.
set -euo pipefail
src=$(realpath "$1"); shift
here=$(dirname "$(realpath "$0")")
build=${BTCPP_BUILD_DIR:-/tmp/tampbt-btcpp-build}
mkdir -p "$build"
if [ ! -f "$build/libbehaviortree_cpp.so" ]; then
    cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBTCPP_GROOT_INTERFACE=OFF \
        -DBTCPP_SQLITE_LOGGING=OFF -DBTCPP_EXAMPLES=OFF -DBUILD_TESTING=OFF \
        -DBTCPP_BUILD_TOOLS=OFF >/dev/null
    cmake --build "$build" -j"$(nproc)" >/dev/null
fi
g++ -std=c++17 -O1 "$here/harness.cpp" -I"$src/include" -L"$build" -lbehaviortree_cpp \
    -Wl,-rpath,"$build" -o "$build/harness"
"$build/harness" tree "$@"
for main in "$@"; do
    if [ -d "$(dirname "$main")/actions" ]; then
        "$build/harness" file "$(dirname "$main")"/actions/*.xml
    fi
done
