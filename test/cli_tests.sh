#!/usr/bin/env bash
# End-to-end tests of the sample programs, run by ctest: cli_tests.sh CASE BIN_DIR [DATA_DIR]
# Each case exits 0 on success, 77 when skipped, anything else on failure.
set -uo pipefail

case_name=$1
bin=$2
data=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# The number after "mean PSNR:" in a program's output.
psnr_of() { sed -n 's/^mean PSNR: \([0-9.]*\) dB$/\1/p' "$1"; }

# at_least VALUE MIN: true when VALUE >= MIN (floats).
at_least() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v != "" && v + 0 >= m + 0) }'; }

# expect_error "what" "message part" command...: the command must fail with that message on stderr.
expect_error() {
    local what=$1 needle=$2
    shift 2
    if "$@" >"$work/out" 2>"$work/err"; then fail "$what: exited 0"; fi
    grep -q -- "$needle" "$work/err" || { cat "$work/err" >&2; fail "$what: stderr lacks '$needle'"; }
}

demo_scene() {
    "$bin/cacti_demo" --size 96 --measurements 2 --out "$work/demo" >"$work/demo.log" 2>&1 || {
        cat "$work/demo.log" >&2
        fail "cacti_demo failed"
    }
}

case "$case_name" in
demo)
    demo_scene
    cat "$work/demo.log"
    for f in coded_00.png coded_01.png frame_000.png frame_019.png strip_01.png scene/scene.yml scene/meas_01.png; do
        [ -s "$work/demo/$f" ] || fail "cacti_demo did not write $f"
    done
    grep -qx 'time per measurement: [0-9.]* ms (median)' "$work/demo.log" || fail "no time summary line"
    grep -qx 'mean SSIM: 0\.[0-9]*' "$work/demo.log" || fail "no SSIM summary line"
    psnr=$(psnr_of "$work/demo.log")
    at_least "$psnr" 26 || fail "demo PSNR '$psnr' below 26 dB"
    ;;
reconstruct-scene)
    demo_scene
    "$bin/cacti_reconstruct" --scene "$work/demo/scene" --solver cls --out "$work/rec" >"$work/rec.log" 2>&1 ||
        { cat "$work/rec.log" >&2; fail "cacti_reconstruct failed"; }
    cat "$work/rec.log"
    [ "$(ls "$work/rec"/frame_*.png | wc -l)" -eq 20 ] || fail "expected 20 reconstructed frames"
    psnr=$(psnr_of "$work/rec.log")
    # The folder holds 8-bit frames and 16-bit coded images, so it scores like the demo in memory.
    demo_psnr=$(psnr_of "$work/demo.log")
    at_least "$psnr" 26 || fail "PSNR '$psnr' below 26 dB"
    awk -v a="$psnr" -v b="$demo_psnr" 'BEGIN { d = a - b; exit !(d < 0.5 && d > -0.5) }' ||
        fail "PSNR from the folder ($psnr) differs from the demo's ($demo_psnr) by 0.5 dB or more"
    ;;
reconstruct-coded)
    demo_scene
    "$bin/cacti_reconstruct" --coded "$work/demo/scene/meas_00.png" --masks "$work/demo/scene/mask_%02d.png" -T 10 \
        --iterations 5 --out "$work/rec" >"$work/rec.log" 2>&1 || { cat "$work/rec.log" >&2; fail "failed"; }
    cat "$work/rec.log"
    grep -q '5 iterations' "$work/rec.log" || fail "--iterations 5 was not honoured"
    grep -q '^mean PSNR' "$work/rec.log" && fail "printed a PSNR without ground truth"
    grep -qx 'time per measurement: [0-9.]* ms (median)' "$work/rec.log" || fail "no time summary line"
    [ "$(ls "$work/rec"/frame_*.png | wc -l)" -eq 10 ] || fail "expected 10 reconstructed frames"
    ;;
help)
    for p in cacti_demo cacti_reconstruct; do
        "$bin/$p" --help >"$work/help" 2>&1 || fail "$p --help exited non-zero"
        grep -q -- '--out' "$work/help" || fail "$p --help does not list --out"
    done
    grep -q -- '--scene' "$work/help" || fail "cacti_reconstruct --help does not list --scene"
    grep -q 'cls' "$work/help" || fail "cacti_reconstruct --help does not list the solvers"
    ;;
bad-input)
    r="$bin/cacti_reconstruct"
    expect_error "missing scene" "not a scene folder" "$r" --scene "$work/nowhere"
    expect_error "no input" "give --scene DIR" "$r"
    demo_scene
    s="$work/demo/scene"
    expect_error "unknown solver" "unknown solver 'magic'" "$r" --scene "$s" --solver magic
    expect_error "negative lambda" "lambda must be finite and >= 0" "$r" --scene "$s" --lambda -1
    expect_error "bad regularizer" "--regularizer must be laplacian or gradient" "$r" --scene "$s" --regularizer foo
    expect_error "no stop" "would never stop" "$r" --scene "$s" --iterations 0
    expect_error "not a number" "--iterations: 'abc' is not a valid value" "$r" --scene "$s" --iterations abc
    expect_error "demo not a number" "--size: 'big' is not a valid value" "$bin/cacti_demo" --size big --out "$work/x"
    expect_error "missing masks" "cannot read mask pattern" "$r" --coded "$s/meas_00.png" --masks "$s/none_%02d.png" -T 10
    expect_error "T too large" "cannot read mask pattern" "$r" --coded "$s/meas_00.png" --masks "$s/mask_%02d.png" -T 11
    expect_error "both inputs" "not both" "$r" --scene "$s" --coded "$s/meas_00.png"
    expect_error "demo P > T" "must not exceed T" "$bin/cacti_demo" -P 12 --out "$work/x"
    ;;
benchmark)
    "$bin/cacti_demo" --size 64 --measurements 1 --out "$work/demo" >"$work/demo.log" 2>&1 ||
        { cat "$work/demo.log" >&2; fail "cacti_demo failed"; }
    "$bin/cacti_benchmark" --scene "$work/demo/scene" --solvers cls --iterations 2,8 --repeats 1 \
        --out "$work/bench" >"$work/bench.log" 2>&1 || { cat "$work/bench.log" >&2; fail "cacti_benchmark failed"; }
    cat "$work/bench.log"
    b="$work/bench"
    head -1 "$b/results.csv" | grep -qx 'scene,solver,setting,iterations,psnr_db,ssim,seconds_per_measurement' ||
        fail "results.csv header"
    [ "$(wc -l <"$b/results.csv")" -eq 3 ] || fail "results.csv should hold a header and 2 rows"
    # psnr_at N: the PSNR column of the cls row with N iterations done.
    psnr_at() { awk -F, -v n="$1" '$2 == "cls" && $3 == n " it" && $4 == n { print $5 }' "$b/results.csv"; }
    p2=$(psnr_at 2) p8=$(psnr_at 8)
    at_least "$p2" 10 || fail "PSNR at 2 iterations '$p2'"
    awk -v a="$p8" -v b="$p2" 'BEGIN { exit !(a != "" && a + 0 >= b - 0.5) }' ||
        fail "PSNR at 8 iterations ($p8) is below PSNR at 2 ($p2) by more than 0.5 dB"
    grep -q '^| playing-card | cls | 8 it | 8 |' "$b/results.md" || fail "results.md lacks the 8-iteration row"
    [ "$(grep -c '^playing-card,cls,' "$b/trajectories.csv")" -eq 8 ] || fail "trajectories.csv should hold 8 iterations"
    [ -s "$b/psnr_vs_time.png" ] || fail "no psnr_vs_time.png"
    grep -q "wrote $b/results.csv" "$work/bench.log" || fail "does not say where it wrote the files"
    expect_error "unknown solver" "unknown solver 'magic'" "$bin/cacti_benchmark" --scene "$work/demo/scene" \
        --solvers magic --out "$work/x"
    "$bin/cacti_benchmark" --help 2>&1 | grep -q -- '--time-budgets' || fail "cacti_benchmark --help lacks --time-budgets"
    ;;
drop40)
    [ -d "$data/drop40" ] || { echo "SKIP: no $data/drop40"; exit 77; }
    "$bin/cacti_reconstruct" --scene "$data/drop40" --solver cls >"$work/log" 2>&1 || { cat "$work/log" >&2; fail "failed"; }
    cat "$work/log"
    psnr=$(psnr_of "$work/log")
    at_least "$psnr" 32.5 || fail "drop40 CLS PSNR '$psnr' below 32.5 dB"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "ok: $case_name"
