#!/usr/bin/env bash
# The two commands of README.md:
#   scripts/build-and-run.sh demo   install what is missing, build, run cacti_demo on its built-in scene
#   scripts/build-and-run.sh test   install what is missing, build, run every test
# Environment: CACTI_BUILD_DIR (default build), CACTI_JOBS (default: all cores).
set -euo pipefail

usage() { sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; }

what=${1:-}
case "$what" in
    demo | test) ;;
    -h | --help) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
esac

cd "$(dirname "$0")/.."
build=${CACTI_BUILD_DIR:-build}
jobs=${CACTI_JOBS:-$(nproc)}

bash scripts/install-deps.sh
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

case "$what" in
    demo)
        "$build/samples/cacti_demo" --out out/demo
        ;;
    test)
        ctest --test-dir "$build" --output-on-failure -j "$jobs"
        ;;
esac
