#!/usr/bin/env bash
# Smoke test of the performance harness: the smallest operator case and one solver iteration, just
# long enough to print their counters. It checks that the program runs and reports, not how fast.
set -uo pipefail
perf="$1"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
"$perf" --benchmark_filter='^(sense/256x256x8|iteration/cls/256x256x8)/' --benchmark_min_time=0.01 >"$out" 2>&1
rc=$?
cat "$out"
fail() { echo "perf smoke: $*" >&2; exit 1; }
[ $rc -eq 0 ] || fail "cacti_perf exited with $rc"
grep -q 'triad bandwidth at start-up: [0-9.]* GB/s' "$out" || fail "no measured bandwidth printed"
for c in 'sense/256x256x8' 'iteration/cls/256x256x8'; do
    grep -q "^$c" "$out" || fail "case $c did not run"
done
[ "$(grep -c 'bw_fraction=' "$out")" -eq 2 ] || fail "the bw_fraction counter is missing"
[ "$(grep -c 'triad_GBps=' "$out")" -eq 2 ] || fail "the bandwidth measured beside each case is missing"
grep -q 'voxels/s=' "$out" || fail "the voxels/s counter is missing"
# Google Benchmark's flags replace the old program's options; anything else is refused.
"$perf" --benchmark_list_tests --no-such-flag >/dev/null 2>&1 && fail "an unknown flag was accepted"
exit 0
