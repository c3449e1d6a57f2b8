#!/usr/bin/env bash
# Builds the fuzz targets and runs each for a while over a copy of its seed corpus.
#   fuzz/run.sh [SECONDS]     configure and build build-fuzz, then run every target SECONDS (20)
# Environment:
#   CACTI_FUZZ_BUILD_DIR   build folder (default build-fuzz)
#   CACTI_FUZZ_NO_BUILD=1  use the targets already built there
#   CACTI_FUZZ_TARGETS     the targets to run, space-separated (default all)
#   CACTI_JOBS             build jobs (default 2)
#   CACTI_FUZZ_CXX         the clang++ to configure a new build folder with (default clang++)
# Exits non-zero when a target crashes, leaks, times out, runs out of memory or fails to start in
# cacti's code; reproducers are kept in the run's folder, printed at the end. A hang or crash inside
# OpenCV's own FileStorage parser is reported but does not fail the run. Nothing is written to fuzz/.
set -euo pipefail

seconds=${1:-20}
case "$seconds" in '' | *[!0-9]*) echo "usage: fuzz/run.sh [SECONDS]" >&2; exit 2 ;; esac
cd "$(dirname "$0")/.."
build=${CACTI_FUZZ_BUILD_DIR:-build-fuzz}
targets=${CACTI_FUZZ_TARGETS:-mask_yaml calibration_yaml simulation_yaml scene_folder solver_parameters}

if [ "${CACTI_FUZZ_NO_BUILD:-0}" != 1 ]; then
    CXX=${CACTI_FUZZ_CXX:-clang++} cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCACTI_BUILD_FUZZERS=ON -DCACTI_SANITIZE=address,undefined -DCACTI_BUILD_TESTS=OFF \
        -DCACTI_BUILD_SAMPLES=OFF -DCACTI_BUILD_PERF=OFF -DCACTI_BUILD_GST_PLUGIN=OFF >/dev/null
    # shellcheck disable=SC2086
    cmake --build "$build" -j "${CACTI_JOBS:-2}" --target $(printf 'fuzz_%s ' $targets)
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/cacti-fuzz.XXXXXX")
# UBSan findings must stop the run like ASan's; leaks count too.
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0

# Whether a reproducer's stack lies in OpenCV's own FileStorage parser, which never calls back into
# cacti: OpenCV 4.6's parsers hang or crash on some malformed text, which cacti cannot prevent.
in_opencv_parser() {
    local exe=$1 input=$2 log=$3
    "$exe" -runs=1 -timeout=5 -rss_limit_mb=2048 "$input" >"$log" 2>&1 && return 1
    grep -q 'in cv::FileStorage::Impl::open' "$log"
}

failed=()
for t in $targets; do
    exe="$build/fuzz/fuzz_$t"
    dir="$work/$t"
    mkdir -p "$dir/corpus" "$dir/artifacts" "$dir/triage"
    cp fuzz/corpus/"$t"/* "$dir/corpus"/
    start=$(date +%s)
    # The regression inputs first, as plain runs: each must pass before any new searching.
    if ! "$exe" -runs=1 fuzz/corpus/regressions/* >"$dir/regressions.log" 2>&1; then
        echo "fuzz: $t fails on fuzz/corpus/regressions (log: $dir/regressions.log)"
        tail -n 30 "$dir/regressions.log"
        failed+=("$t")
        continue
    fi
    # Fork mode, so that an input that hangs or crashes OpenCV's parser does not end the search;
    # every reproducer is looked at below, and only those in that parser are let through.
    status=0
    "$exe" "$dir/corpus" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
        -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$dir/artifacts/" >"$dir/fuzz.log" 2>&1 || status=$?
    runs=$(grep -o '^#[0-9]*' "$dir/fuzz.log" | tail -n 1 | tr -d '#')
    findings=0 opencv=0
    for a in "$dir"/artifacts/*; do
        [ -e "$a" ] || continue
        if in_opencv_parser "$exe" "$a" "$dir/triage/$(basename "$a").log"; then
            opencv=$((opencv + 1))
        else
            findings=$((findings + 1))
            echo "fuzz: $t: $(basename "$a" | cut -d- -f1) in cacti, reproducer $a"
            grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|terminate called|  what\(\))' \
                "$dir/triage/$(basename "$a").log" | head -n 5 || true
        fi
    done
    note=""
    [ "$opencv" -eq 0 ] || note=", $opencv in OpenCV's own parser (not cacti; kept in $dir/artifacts)"
    # In fork mode the exit status is that of the last job: a finding there left a reproducer,
    # triaged above. A failure that left none (a target that cannot start) fails the run.
    if [ "$status" -ne 0 ] && [ -z "$(ls -A "$dir/artifacts")" ]; then
        findings=$((findings + 1))
        echo "fuzz: $t exited with $status and no reproducer"
        tail -n 20 "$dir/fuzz.log"
    fi
    if [ "$findings" -ne 0 ]; then
        echo "fuzz: $t FAILED after $(($(date +%s) - start)) s: $findings findings$note (log: $dir/fuzz.log)"
        failed+=("$t")
    else
        echo "fuzz: $t ok, ${runs:-?} inputs in $(($(date +%s) - start)) s$note"
    fi
done

if [ ${#failed[@]} -ne 0 ]; then
    echo "fuzz: findings in ${failed[*]}; reproducers and logs are in $work"
    exit 1
fi
# Reproducers of OpenCV's parser are kept for whoever wants them; the rest is scratch.
find "$work" -mindepth 2 -maxdepth 2 ! -name artifacts -exec rm -rf {} +
find "$work" -type d -empty -delete
echo "fuzz: all targets ran ${seconds} s without a finding"
