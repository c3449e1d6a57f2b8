#!/usr/bin/env bash
# The two commands of README.md:
#   scripts/build-and-run.sh demo   install what is missing, build, run cacti_demo on its built-in scene
#   scripts/build-and-run.sh test   install what is missing, build, run every test (also under ASan/UBSan)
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
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCACTI_BUILD_TESTS=ON
cmake --build "$build" -j "$jobs"

case "$what" in
    demo)
        "$build/samples/cacti_demo" --out out/demo
        ;;
    test)
        ctest --test-dir "$build" --output-on-failure --no-tests=error -j "$jobs"
        # The same tests once more under AddressSanitizer and UBSan, where any finding fails.
        asan="$build-asan"
        cmake -S . -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            -DCACTI_SANITIZE=address,undefined -DCACTI_BUILD_TESTS=ON -DCACTI_BUILD_PERF=OFF
        cmake --build "$asan" -j "$jobs"
        UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
            ctest --test-dir "$asan" --output-on-failure --no-tests=error -j "$jobs"
        # The readers' fuzz targets, 20 s each, in their own clang build (build-fuzz).
        bash fuzz/run.sh 20
        ;;
esac
