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

# `import cacti` in the python3 on PATH finds the module just built, through a cacti-build.pth in
# that interpreter's site-packages (a virtual environment's own, else the user's), as an editable
# install would; `pip install .` installs it for good (python/README.md).
if [ -f "$build/python/cacti/__init__.py" ] && command -v python3 >/dev/null; then
    site=$(python3 -c 'import site, sys, sysconfig
print(sysconfig.get_paths()["purelib"] if sys.prefix != sys.base_prefix else site.getusersitepackages())')
    mkdir -p "$site"
    echo "$(cd "$build/python" && pwd)" >"$site/cacti-build.pth"
    python3 -c "import cacti" || { echo "build-and-run: python3 cannot import the cacti just built" >&2; exit 1; }
fi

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
