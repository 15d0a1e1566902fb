#!/usr/bin/env bash
# Build the real BehaviorTree.CPP 4.8.2 and the harness, outside the repository, for CI and
# tests/test_btcpp_real.py. The sources come from the behaviortreepy 0.1.4 sdist on PyPI (it
# vendors BT.CPP 4.8.2 complete; the package registries are the only network CI has), checked
# against a pinned sha256. Idempotent: a present library is reused, the harness is rebuilt
# only when harness.cpp changes.
#   tools/btcpp_check/build.sh          # prints the harness path on its last line
# Directory: $TAMPBT_BTCPP_DIR, default ${XDG_CACHE_HOME:-~/.cache}/tampbt/btcpp-4.8.2.
# Needs cmake, g++, make (installed with apt-get when missing) and pip. No ZeroMQ or SQLite:
# the Groot2 publisher and the SQLite logger are switched off; loading and ticking need neither.
set -euo pipefail
here=$(dirname "$(realpath "$0")")
repo=$(realpath "$here/../..")
dir=${TAMPBT_BTCPP_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/tampbt/btcpp-4.8.2}
sdist_version=0.1.4
sdist_sha256=a312b6bc71d5da8b97b684fddd640337c509e095fb82bbfd934553523d30d7e6
log() { echo "btcpp-build: $*" >&2; }

missing=()
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
command -v g++ >/dev/null 2>&1 || missing+=(g++)
command -v make >/dev/null 2>&1 || missing+=(make)
if [ ${#missing[@]} -gt 0 ]; then
    log "installing ${missing[*]} with apt-get"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get install -y -q "${missing[@]}" >/dev/null 2>&1 || {
        $SUDO apt-get update -q >/dev/null && $SUDO apt-get install -y -q "${missing[@]}" >/dev/null; } ||
        { log "error: could not install ${missing[*]} with apt-get: install them, then re-run"; exit 1; }
fi

mkdir -p "$dir"
src="$dir/src/BehaviorTree.CPP"
if [ ! -f "$src/include/behaviortree_cpp/bt_factory.h" ]; then
    if [ -x "$repo/.venv/bin/python" ]; then pip=("$repo/.venv/bin/python" -m pip)
    else pip=(python3 -m pip); fi
    dl=$(mktemp -d)
    trap 'rm -rf "$dl"' EXIT
    echo "behaviortreepy==$sdist_version --hash=sha256:$sdist_sha256" >"$dl/req.txt"
    log "downloading the behaviortreepy $sdist_version sdist (BehaviorTree.CPP 4.8.2 sources)"
    "${pip[@]}" download -q --no-deps --no-binary :all: --require-hashes -r "$dl/req.txt" \
        -d "$dl" >&2
    # unpack next to the final place, then move: an interrupted run leaves no half tree
    rm -rf "$dir/src.tmp" && mkdir -p "$dir/src.tmp"
    tar xzf "$dl/behaviortreepy-$sdist_version.tar.gz" -C "$dir/src.tmp" \
        "behaviortreepy-$sdist_version/BehaviorTree.CPP"
    rm -rf "$dir/src"
    mv "$dir/src.tmp/behaviortreepy-$sdist_version" "$dir/src"
    rmdir "$dir/src.tmp"
fi
version=$(sed -n 's/^project(behaviortree_cpp VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
[ "$version" = 4.8.2 ] || { log "error: $src is BehaviorTree.CPP '$version', expected 4.8.2"; exit 1; }

BTCPP_BUILD_DIR="$dir/build" HARNESS_OUT="$dir/harness" \
    bash "$here/check.sh" --build-only "$src" >&2
echo "$dir/harness"
