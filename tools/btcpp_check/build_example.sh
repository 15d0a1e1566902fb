#!/usr/bin/env bash
# Build cpp/examples/tick_main_xml.cpp (a generated main.xml ticked in BehaviorTree.CPP with
# stubbed nodes, trajectories read through cpp/include/tampbt/trajectory.hpp) against the
# BehaviorTree.CPP 4.8.2 that build.sh builds, for tests/test_cpp_decoder.py. Rebuilt only
# when its sources change. Prints the binary's path on its last line.
#   tools/btcpp_check/build.sh && tools/btcpp_check/build_example.sh
# Directory: $TAMPBT_BTCPP_DIR, default ${XDG_CACHE_HOME:-~/.cache}/tampbt/btcpp-4.8.2 (build.sh's).
# Another BehaviorTree.CPP 4 (e.g. a 4.10 checkout built by check.sh): BTCPP_SRC (source
# checkout), BTCPP_BUILD_DIR (its build, with libbehaviortree_cpp.so), EXAMPLE_OUT (binary).
set -euo pipefail
here=$(dirname "$(realpath "$0")")
repo=$(realpath "$here/../..")
dir=${TAMPBT_BTCPP_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/tampbt/btcpp-4.8.2}
src=${BTCPP_SRC:-$dir/src/BehaviorTree.CPP}
build=${BTCPP_BUILD_DIR:-$dir/build}
out=${EXAMPLE_OUT:-$dir/tick_main_xml}
if [ ! -f "$build/libbehaviortree_cpp.so" ] || [ ! -f "$src/include/behaviortree_cpp/bt_factory.h" ]; then
    echo "build_example: error: BehaviorTree.CPP is not built in $build (sources $src):" \
        "run tools/btcpp_check/build.sh first" >&2
    exit 1
fi
command -v g++ >/dev/null 2>&1 || { echo "build_example: error: g++ is missing (build.sh installs it)" >&2; exit 1; }
sources=("$repo/cpp/examples/tick_main_xml.cpp" "$repo/cpp/examples/exact_text.hpp"
         "$repo/cpp/include/tampbt/trajectory.hpp")
stamp=$( { sha256sum "${sources[@]}" | cut -d' ' -f1; echo "$src $build"; } | sha256sum | cut -d' ' -f1)
if [ ! -x "$out" ] || [ "$(cat "$out.stamp" 2>/dev/null)" != "$stamp" ]; then
    echo "build_example: compiling $out" >&2
    # a private temporary name, then rename: concurrent runs never see a half-written binary
    g++ -std=c++17 -O2 -Wall -Wextra "$repo/cpp/examples/tick_main_xml.cpp" -I"$repo/cpp/include" \
        -I"$src/include" -L"$build" -lbehaviortree_cpp -Wl,-rpath,"$build" -o "$out.tmp.$$" ||
        { rm -f "$out.tmp.$$"; echo "build_example: error: compiling failed" >&2; exit 1; }
    mv -f "$out.tmp.$$" "$out"
    echo "$stamp" >"$out.stamp"
fi
echo "$out"
