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

# one_line_error "what" command...: the command must fail and print exactly one line on stderr,
# "PROGRAM: error: MESSAGE"; leaves the MESSAGE in $message.
one_line_error() {
    local what=$1
    shift
    if "$@" >"$work/out" 2>"$work/err"; then fail "$what: exited 0"; fi
    local prefix
    prefix="$(basename "$1"): error: "
    [ "$(wc -l <"$work/err")" -eq 1 ] && [ "$(head -c ${#prefix} "$work/err")" = "$prefix" ] ||
        { cat "$work/err" >&2; fail "$what: stderr is not the one line '$prefix...'"; }
    message=$(sed "s/^.\{${#prefix}\}//" "$work/err")
}

# expect_error "what" "message part" command...: the command must fail with one error line on stderr
# that holds the message part.
expect_error() {
    local what=$1 needle=$2
    shift 2
    one_line_error "$what" "$@"
    grep -qF -- "$needle" <<<"$message" || fail "$what: the error '$message' lacks '$needle'"
}

# expect_one_line_error "what" "message" command...: the command must fail with exactly the line
# "PROGRAM: error: message" on stderr.
expect_one_line_error() {
    local what=$1 expected=$2
    shift 2
    one_line_error "$what" "$@"
    [ "$message" = "$expected" ] || fail "$what: the error is '$message', not '$expected'"
}

# The smallest scene folder the programs take, for the checks that need one to get that far.
tiny_scene() {
    "$bin/cacti_demo" --size 32 --measurements 1 -T 4 -P 2 --out "$work/tiny" >"$work/tiny.log" 2>&1 ||
        { cat "$work/tiny.log" >&2; fail "cacti_demo (tiny scene) failed"; }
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
    expect_error "a 12-bit output" "--bit-depth must be 8 or 16, not 12" "$r" --scene "$s" --out "$work/x" --bit-depth 12
    [ ! -e "$work/x" ] || fail "a refused --bit-depth left an output folder"
    expect_error "a bit depth without --out" "give --out DIR" "$r" --scene "$s" --bit-depth 16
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
mask-study)
    m="$bin/cacti_mask_study"
    "$m" --size 64 --seeds 1 --solvers cls,gaptv --measurements 1 --out "$work/ms" >"$work/ms.log" 2>&1 ||
        { cat "$work/ms.log" >&2; fail "cacti_mask_study failed"; }
    cat "$work/ms.log"
    for f in mask_study.csv mask_study_runs.csv mask_study.md mask_study.png; do
        [ -s "$work/ms/$f" ] || fail "cacti_mask_study did not write $f"
    done
    grep -q '^| solver | SLM-Random | SLM-Normalized | Shifted-Random | Shifted-Normalized |' "$work/ms.log" ||
        fail "no table header naming the four designs"
    # The first row of each solver is in the PSNR table (the second, in the table of differences).
    for s in cls gaptv; do
        row=$(grep -m1 "^| $s |" "$work/ms.log") || fail "no table row for $s"
        awk -F'|' '{ for (i = 3; i <= 6; i++) if ($i !~ /^ *[0-9]+\.[0-9]+ *$/ || $i + 0 < 20 || $i + 0 > 60) exit 1 }' \
            <<<"$row" || fail "PSNR cells out of 20..60 dB or not numbers: '$row'"
        [ "$(grep -c "^$s *\(Normalized > Random\|SLM > Shifted\) *\(holds\|FAILS\)" "$work/ms.log")" -eq 2 ] ||
            fail "no verdict on both orderings for $s"
    done
    # The paper's layout finding holds by 1-3 dB here: independent SLM patterns code better than one shifted.
    grep -qx 'SLM > Shifted: holds for all 2 solvers in both cases' "$work/ms.log" || fail "SLM > Shifted does not hold"
    head -1 "$work/ms/mask_study.csv" |
        grep -qx 'scene,T,P,solver,design,seeds,mean_psnr_db,spread_db,ms_per_measurement' || fail "mask_study.csv header"
    [ "$(wc -l <"$work/ms/mask_study.csv")" -eq 9 ] || fail "mask_study.csv should hold 2 solvers x 4 designs"
    awk -F, 'NR > 1 && !($7 + 0 > 20 && $7 + 0 < 60 && $3 == 4) { exit 1 }' "$work/ms/mask_study.csv" ||
        fail "mask_study.csv: P is not 4 or a PSNR is out of range"
    # The random designs get the normalized designs' density, 0.4: measured within 0.03 of it.
    awk -F, 'NR > 1 && ($7 < 0.37 || $7 > 0.43) { exit 1 }' "$work/ms/mask_study_runs.csv" ||
        fail "a design's density is not 0.4"
    # A dim scene read out by a noisy sensor must score below the noiseless one, cell by cell.
    "$m" --size 64 --seeds 1 --solvers cls --measurements 1 --light 30 --out "$work/msn" >"$work/msn.log" 2>&1 ||
        { cat "$work/msn.log" >&2; fail "cacti_mask_study --light failed"; }
    grep -q 'sensor noise at 30 e- per open sub-frame' "$work/msn.log" || fail "--light is not reported"
    paste -d' ' <(awk -F, 'NR > 1 && $4 == "cls" { print $7 }' "$work/ms/mask_study.csv") \
        <(awk -F, 'NR > 1 { print $7 }' "$work/msn/mask_study.csv") |
        awk 'NF != 2 || $2 + 0 >= $1 - 0.5 { bad = 1 } END { exit bad || NR != 4 }' ||
        fail "sensor noise at 30 e- did not cost at least 0.5 dB in every design"
    expect_error "negative light" "--light must be a number of electrons >= 0, not -1" "$m" --light -1 --out "$work/x"
    expect_error "P > T" "P, the number of open sub-frames per pixel, must not exceed T" "$m" -P 11 --out "$work/x"
    expect_error "unknown solver" "unknown solver 'magic'" "$m" --solvers cls,magic --out "$work/x"
    expect_error "unknown scene" "--scene: 'nowhere' is not a built-in scene" "$m" --scene nowhere --out "$work/x"
    expect_error "no seeds" "--seeds must be at least 1, not 0" "$m" --seeds 0 --out "$work/x"
    expect_error "T = 1" "-T must be at least 2, not 1" "$m" -T 1 --out "$work/x"
    expect_error "size not a number" "--size: 'big' is not a valid value" "$m" --size big --out "$work/x"
    "$m" --help 2>&1 | grep -q -- '--seeds' || fail "cacti_mask_study --help lacks --seeds"
    ;;
pt-sweep)
    p="$bin/cacti_pt_sweep"
    "$p" --size 64 --T-list 4,8 --seeds 1 --frames 16 --out "$work/pt" >"$work/pt.log" 2>&1 ||
        { cat "$work/pt.log" >&2; fail "cacti_pt_sweep failed"; }
    cat "$work/pt.log"
    for f in pt_sweep.csv pt_sweep_runs.csv pt_sweep.md pt_sweep.png; do
        [ -s "$work/pt/$f" ] || fail "cacti_pt_sweep did not write $f"
    done
    # Every P from 1 to T-1 of both T, with a PSNR in 15..60 dB, in the table and the CSV.
    for tp in 4:1 4:2 4:3 8:1 8:2 8:3 8:4 8:5 8:6 8:7; do
        T=${tp%:*} P=${tp#*:}
        grep -q "^| $T | $P | [0-9.]* | [0-9]* | [0-9.]* ± [0-9.]* |" "$work/pt.log" || fail "no table row for T=$T P=$P"
        psnr=$(awk -F, -v T="$T" -v P="$P" '$3 == T && $4 == P { print $8 }' "$work/pt/pt_sweep.csv")
        awk -v v="$psnr" 'BEGIN { exit !(v ~ /^[0-9]+\.[0-9]+$/ && v > 15 && v < 60) }' ||
            fail "T=$T P=$P: PSNR '$psnr' is not a number in 15..60 dB"
    done
    [ "$(wc -l <"$work/pt/pt_sweep.csv")" -eq 11 ] || fail "pt_sweep.csv should hold a header and 10 rows"
    # The best P of each T is the P of the highest PSNR in pt_sweep.csv, and "P near best" spans every
    # P within 0.2 dB of it: recomputed here from the per-P results, the summary must say the same.
    for T in 4 8; do
        row=$(grep "^| $T | [0-9]* | [0-9.]* | [0-9.]* | [0-9]*\.\.[0-9]* | " "$work/pt.log")
        [ -n "$row" ] || fail "no best-P row for T=$T"
        read -r _ _ _ best _ fraction _ psnr _ near _ <<<"$row"
        awk -F, -v T="$T" -v best="$best" -v fraction="$fraction" -v psnr="$psnr" -v near="$near" '
            NR > 1 && $3 == T { v[$4 + 0] = $8 + 0; if (top == "" || $8 + 0 > v[top]) top = $4 + 0 }
            END {
                lo = hi = top
                for (p in v)
                    if (v[p] >= v[top] - 0.2) { if (p + 0 < lo) lo = p + 0; if (p + 0 > hi) hi = p + 0 }
                d = psnr - v[top]
                exit !(top != "" && best == top && fraction == sprintf("%.3f", top / T) && d < 0.006 && d > -0.006 &&
                       near == lo ".." hi)
            }' "$work/pt/pt_sweep.csv" || fail "T=$T: the best-P row '$row' does not follow from pt_sweep.csv"
    done
    # Twice the sub-frames from one coded image cannot be recovered as well.
    grep -q '^PSNR at the best P falls with T: yes' "$work/pt.log" || fail "PSNR does not fall with T"
    grep -q '^best P/T within 0.25..0.45 for every T >= 10: no T >= 10 in --T-list$' "$work/pt.log" ||
        fail "no verdict on the best P/T"
    # --P-stride 3 of T = 10 is P = 1, 4, 7 and T-1; --iterations 0 lets FISTA's tolerance stop it early.
    "$p" --size 32 --T-list 10 --P-stride 3 --seeds 1 --frames 10 --iterations 0 --out "$work/pt2" >"$work/pt2.log" 2>&1 ||
        { cat "$work/pt2.log" >&2; fail "cacti_pt_sweep --P-stride 3 failed"; }
    [ "$(awk -F, 'NR > 1 { printf "%s ", $4 }' "$work/pt2/pt_sweep.csv")" = "1 4 7 9 " ] ||
        fail "--P-stride 3 of T = 10 should run P = 1 4 7 9"
    grep -q 'stop: 50 iterations or tolerance' "$work/pt2.log" || fail "--iterations 0 did not keep the tolerance"
    expect_error "T-list item" "--T-list: 'x' is not a number" "$p" --T-list 4,x --out "$work/x"
    expect_error "T = 1" "--T-list: '1' must be a whole number from 2 to 256" "$p" --T-list 1 --out "$work/x"
    expect_error "P-list above T" "--P-list has no P of at most T = 4" "$p" --T-list 4 --P-list 5 --out "$work/x"
    expect_error "both P options" "give --P-list or --P-stride, not both" "$p" --P-list 1 --P-stride 2 --out "$work/x"
    expect_error "two solvers" "--solver takes one solver name" "$p" --solver cls,gaptv --out "$work/x"
    expect_error "unknown solver" "unknown solver 'magic'" "$p" --solver magic --out "$work/x"
    expect_error "negative speed" "--speed must be a number of pixels per frame >= 0" "$p" --speed -1 --out "$work/x"
    expect_error "negative iterations" "--iterations must be at least 0, not -1" "$p" --iterations -1 --out "$work/x"
    "$p" --help 2>&1 | grep -q -- '--T-list' || fail "cacti_pt_sweep --help lacks --T-list"
    ;;
strict-options)
    # Every program refuses what is not one of its options, naming the nearest one when it is a typo.
    expect_one_line_error "reconstruct typo" "unknown option '--itertions'; did you mean --iterations?" \
        "$bin/cacti_reconstruct" --scene "$work/nowhere" --itertions 5
    expect_one_line_error "demo typo" "unknown option '--sise'; did you mean --size?" "$bin/cacti_demo" --sise 64 \
        --out "$work/x"
    expect_one_line_error "benchmark typo" "unknown option '--solver'; did you mean --solvers?" \
        "$bin/cacti_benchmark" --scene "$work/nowhere" --solver cls
    expect_one_line_error "calibrate typo" "unknown option '--captur'; did you mean --capture?" \
        "$bin/cacti_calibrate" --captur "$work/none.png"
    expect_one_line_error "design_mask typo" "unknown option '--fiducial'; did you mean --fiducials?" \
        "$bin/cacti_design_mask" --fiducial 16 --out "$work/x"
    expect_one_line_error "mask_study typo" "unknown option '--seed'; did you mean --seeds?" \
        "$bin/cacti_mask_study" --seed 2 --out "$work/x"
    expect_one_line_error "pt_sweep typo" "unknown option '--Tlist'; did you mean --T-list?" \
        "$bin/cacti_pt_sweep" --Tlist 4 --out "$work/x"
    expect_one_line_error "simulate typo" "unknown option '--effect'; did you mean --effects?" \
        "$bin/cacti_simulate" --effect read_noise --out "$work/x"
    expect_one_line_error "train_dictionary typo" "unknown option '--atom'; did you mean --atoms?" \
        "$bin/cacti_train_dictionary" --atom 64 --out "$work/x.yml"
    expect_one_line_error "case only" "unknown option '-t'; did you mean -T?" "$bin/cacti_demo" -t 4 --out "$work/x"
    expect_one_line_error "nothing near" "unknown option '--colour' (see --help)" "$bin/cacti_demo" --colour red \
        --out "$work/x"
    expect_one_line_error "with =" "unknown option '--itertions'; did you mean --iterations?" \
        "$bin/cacti_reconstruct" --scene "$work/nowhere" --itertions=5
    expect_one_line_error "stray argument" \
        "unexpected argument 'scene' (this program takes options only; see --help)" "$bin/cacti_reconstruct" scene
    expect_one_line_error "second value" "unexpected argument '64' (this program takes options only; see --help)" \
        "$bin/cacti_demo" --size 32 64 --out "$work/x"
    expect_one_line_error "missing value" "--scene needs a value" "$bin/cacti_reconstruct" --scene
    expect_one_line_error "value before an option" "--out needs a value" "$bin/cacti_mask_study" --out --seeds 1
    expect_one_line_error "flag with a value" "--radial takes no value" "$bin/cacti_calibrate" --radial=yes \
        --demo "$work/x"
    expect_one_line_error "twice" "--size is given twice" "$bin/cacti_demo" --size 32 --size 40 --out "$work/x"
    expect_one_line_error "two names of one option" "-T and --frames are the same option, given twice" \
        "$bin/cacti_demo" -T 4 --frames 5 --out "$work/x"
    [ ! -e "$work/x" ] && [ ! -e "$work/x.yml" ] || fail "a refused command line wrote output"
    # A boolean option may go without its value (it means true); every program still takes --help.
    expect_one_line_error "boolean without a value" "cannot read the capture '$work/none.png'" "$bin/cacti_calibrate" \
        --embed-design --capture "$work/none.png" --design "$work/none.yml"
    for p in cacti_benchmark cacti_calibrate cacti_demo cacti_design_mask cacti_mask_study cacti_pt_sweep \
        cacti_reconstruct cacti_simulate cacti_train_dictionary; do
        [ -x "$bin/$p" ] || continue
        "$bin/$p" --help >"$work/help" 2>&1 || fail "$p --help exited non-zero"
        grep -q -- 'print this help' "$work/help" || fail "$p --help does not print the usage"
    done
    ;;
not-applicable)
    # An option that the rest of the command line makes pointless is refused, with the reason.
    r="$bin/cacti_reconstruct"
    expect_one_line_error "-T with --scene" "-T does not apply with --scene: the scene folder gives T" \
        "$r" --scene "$work/nowhere" -T 0
    expect_one_line_error "--frames with --scene" "--frames does not apply with --scene: the scene folder gives T" \
        "$r" --scene "$work/nowhere" --frames 8
    expect_one_line_error "--mask-scale with --scene" \
        "--mask-scale does not apply with --scene: it scales the --masks images" "$r" --scene "$work/nowhere" \
        --mask-scale 1
    expect_one_line_error "--peak with --scene" "--peak does not apply with --scene: the scene folder gives the peak" \
        "$r" --scene "$work/nowhere" --peak 1
    tiny_scene
    s="$work/tiny/scene"
    expect_one_line_error "cls option with gaptv" "--lambda applies to the cls solver only" "$r" --scene "$s" \
        --solver gaptv --lambda 0.1
    expect_one_line_error "option and --params" "--lambda and --params both set lambda; give it once" "$r" \
        --scene "$s" --lambda 0.1 --params lambda=0.2
    expect_one_line_error "--iterations and --params" \
        "--iterations and --params both set stop.max_iterations; give it once" "$r" --scene "$s" --iterations 4 \
        --params stop.max_iterations=3
    printf '%%YAML:1.0\n---\nstop: { tolerance: 0.01 }\n' >"$work/stop.yml"
    expect_one_line_error "--tolerance and a parameter file" \
        "--tolerance and --params both set stop.tolerance; give it once" "$r" --scene "$s" --tolerance 0.1 \
        --params "$work/stop.yml"
    cal="$bin/cacti_calibrate"
    expect_one_line_error "option with --print" \
        "--size does not apply with --print, which only reads the calibration file" "$cal" --print "$work/c.yml" \
        --size 128
    expect_one_line_error "--capture with --demo" \
        "--capture does not apply with --demo: the demo simulates its own capture" "$cal" --demo "$work/x" \
        --capture "$work/c.png"
    expect_one_line_error "--out with --demo" "--out does not apply with --demo: the demo writes everything to its DIR" \
        "$cal" --demo "$work/x" --out "$work/y"
    expect_one_line_error "--flat with --demo" "--flat does not apply with --demo: the demo simulates its own sequence" \
        "$cal" --demo "$work/x" --flat "$work/f.png"
    expect_one_line_error "--size with --design" "--size does not apply with --design: the design gives the sensor size" \
        "$cal" --demo "$work/x" --design "$work/d.yml" --size 128
    expect_one_line_error "--seed without --demo" "--seed applies to --demo only" "$cal" --capture "$work/c.png" \
        --design "$work/d.yml" --seed 3
    expect_one_line_error "--flat without --sequence" "--flat applies with --sequence only" "$cal" \
        --capture "$work/c.png" --design "$work/d.yml" --flat "$work/f.png"
    expect_one_line_error "--mask-samples without --masks" "--mask-samples applies with --masks or --sequence only" \
        "$cal" --capture "$work/c.png" --design "$work/d.yml" --mask-samples 4
    dm="$bin/cacti_design_mask"
    expect_one_line_error "option with --verify" \
        "-T does not apply with --verify: the folder's design.yml gives the design" "$dm" --verify "$work/m" -T 8
    expect_one_line_error "arm without fiducials" "--fiducial-arm does not apply with --fiducials 0: there are no fiducials" \
        "$dm" --fiducials 0 --fiducial-arm 3 --out "$work/x"
    expect_one_line_error "--size with --width and --height" "--size does not apply with both --width and --height" \
        "$dm" --size 64 --width 32 --height 32 --out "$work/x"
    expect_one_line_error "P with a random design" \
        "-P applies to the normalized designs, not slm_random (use --threshold)" "$dm" --design slm_random -P 3 \
        --out "$work/x"
    expect_one_line_error "threshold with a normalized design" \
        "--threshold applies to the random designs, not shifted_normalized (use -P)" "$dm" --threshold 0.5 \
        --out "$work/x"
    p="$bin/cacti_pt_sweep"
    expect_one_line_error "P that no T takes" "--P-list: P = 40 exceeds every T of --T-list (the largest is 8)" \
        "$p" --T-list 4,8 --P-list 2,40 --out "$work/x"
    expect_one_line_error "tolerance in --params" \
        "--params sets stop.tolerance, which does not apply: the sweep turns the tolerance off unless --iterations 0" \
        "$p" --params stop.tolerance=0.01 --out "$work/x"
    expect_one_line_error "--iterations and --params" \
        "--iterations and --params both set stop.max_iterations; give it once" "$p" --iterations 3 \
        --params stop.max_iterations=5 --out "$work/x"
    sim="$bin/cacti_simulate"
    expect_one_line_error "P with a random design" "-P applies to the normalized designs, not shifted_random" \
        "$sim" --design shifted_random -P 3 --out "$work/x"
    expect_one_line_error "quick option with a file" "-T is a quick option; with --description, set it in the file" \
        "$sim" -d "$work/none.yml" -T 8 --out "$work/x"
    expect_one_line_error "a scene shorter than a clip" "--scene gives 4 frames, fewer than one clip of 2T = 16" \
        "$bin/cacti_train_dictionary" --scene "$s" --clips 0 --out "$work/x.yml"
    [ ! -e "$work/x" ] && [ ! -e "$work/x.yml" ] || fail "a refused option wrote output"
    # An option and --params that set different parameters go together.
    "$r" --scene "$s" --solver gaptv --params tv_weight=0.1 --iterations 3 >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "--params with --iterations on another key"; }
    grep -q '3 iterations' "$work/log" || fail "--iterations 3 beside --params was not honoured"
    ;;
one-line-errors)
    # Errors that OpenCV spreads over lines, or precedes with its log or libpng's, are one line.
    expect_one_line_error "check of P" \
        "P, the number of open sub-frames per pixel, must not exceed T ('open' is 12, 'frames' is 10)" \
        "$bin/cacti_demo" -P 12 --size 32 --out "$work/x"
    expect_one_line_error "measurements" "--measurements must be at least 1, not 0" "$bin/cacti_demo" \
        --measurements 0 --out "$work/x"
    expect_one_line_error "dictionary T" "-T must be at least 1, not 0" "$bin/cacti_train_dictionary" -T 0 \
        --out "$work/x.yml"
    expect_one_line_error "simulate repeat" "--repeat must be at least 1, not 0" "$bin/cacti_simulate" --repeat 0 \
        --out "$work/x"
    r="$bin/cacti_reconstruct"
    expect_one_line_error "missing scene" "'$work/nowhere' is not a scene folder: cannot open '$work/nowhere/scene.yml'" \
        "$r" --scene "$work/nowhere"
    tiny_scene
    s="$work/tiny/scene"
    expect_error "missing mask file" "cannot load a mask from '$work/none.yml'" "$r" --scene "$s" --mask "$work/none.yml"
    # A check inside a load that adds its own context: the '>' markers go, the values stay.
    printf '%%YAML:1.0\n---\ncacti_mask:\n  layout: stack\n  frames: 0\n  rows: 32\n  cols: 32\n' >"$work/f0.yml"
    printf '  data: !!opencv-matrix\n    rows: 1\n    cols: 1\n    dt: f\n    data: [ 0. ]\n' >>"$work/f0.yml"
    expect_error "wrapped check" "cannot load a mask from '$work/f0.yml': mask 'frames' must be at least 1 ('" \
        "$r" --scene "$s" --mask "$work/f0.yml"
    [[ $message != *'>'* && $message == *" is 0)" ]] || fail "the wrapped check reads '$message'"
    head -c 100 "$s/meas_00.png" >"$work/cut.png"
    expect_one_line_error "corrupt coded image" "cannot read the coded image '$work/cut.png'" "$r" \
        --coded "$work/cut.png" --masks "$s/mask_%02d.png" -T 4
    expect_one_line_error "corrupt capture" "cannot read the capture '$work/cut.png'" "$bin/cacti_calibrate" \
        --capture "$work/cut.png" --design "$work/d.yml"
    expect_one_line_error "missing calibration" "cannot open calibration file '$work/none.yml'" \
        "$bin/cacti_calibrate" --print "$work/none.yml"
    expect_one_line_error "missing description" "cannot open simulation description '$work/none.yml'" \
        "$bin/cacti_simulate" -d "$work/none.yml" --out "$work/x"
    "$bin/cacti_design_mask" --size 16 -T 4 --fiducials 0 --out "$work/m" >/dev/null || fail "cacti_design_mask"
    cp "$work/cut.png" "$work/m/mask.png"
    expect_one_line_error "corrupt mask.png" "'$work/m/mask.png' is missing or not an 8-bit grey PNG" \
        "$bin/cacti_design_mask" --verify "$work/m"
    # --params: inline text goes to the library's parser; a file to OpenCV's FileStorage first.
    expect_error "inline group" "solver parameters: stop=5: stop cannot be set as text" "$r" --scene "$s" \
        --params stop=5
    expect_error "inline non-number" "solver parameters: lambda=1e: not a number" "$r" --scene "$s" --params lambda=1e
    expect_error "inline word" "solver parameters: tv_weight=abc: not a number" "$r" --scene "$s" --solver gaptv \
        --params tv_weight=abc
    expect_error "inline fraction for an integer" "solver parameters: tv_iterations=2.7: must be an integer" "$r" \
        --scene "$s" --solver gaptv --params tv_iterations=2.7
    printf '%%YAML:1.0\n---\nlambda: 1e\n' >"$work/bad_number.yml"
    expect_one_line_error "file OpenCV cannot parse" \
        "cannot read the parameter file '$work/bad_number.yml': $work/bad_number.yml(3): Bad format of floating-point constant" \
        "$r" --scene "$s" --params "$work/bad_number.yml"
    printf 'lambda: 0.1\n' >"$work/no_header.yml"
    expect_one_line_error "file without a header" \
        "cannot read the parameter file '$work/no_header.yml': it does not begin with %YAML:1.0, which OpenCV's YAML reader needs" \
        "$r" --scene "$s" --params "$work/no_header.yml"
    expect_one_line_error "missing parameter file" "cannot open the parameter file '$work/none.yml'" "$r" --scene "$s" \
        --params "$work/none.yml"
    [ ! -e "$work/x" ] && [ ! -e "$work/x.yml" ] || fail "a failed run wrote output"
    ;;
params-file)
    # A parameter file is as strict as key=value text: a misspelt key and a value that is not a number.
    tiny_scene
    s="$work/tiny/scene"
    printf '%%YAML:1.0\n---\nlamda: 0.1\n' >"$work/typo.yml"
    expect_error "misspelt key" "has no parameter 'lamda'" "$bin/cacti_reconstruct" --scene "$s" --params "$work/typo.yml"
    printf '%%YAML:1.0\n---\nlambda: abc\n' >"$work/word.yml"
    expect_error "not a number" "not a number" "$bin/cacti_reconstruct" --scene "$s" --params "$work/word.yml"
    printf '%%YAML:1.0\n---\nlambda: 0.1\n' >"$work/cls.yml"
    expect_error "another solver's key" "has no parameter 'lambda'" "$bin/cacti_pt_sweep" --solver gaptv \
        --params "$work/cls.yml" --T-list 4 --size 32 --out "$work/x"
    [ ! -e "$work/x" ] || fail "a refused parameter file left an output folder"
    # A dictionary cacti_train_dictionary wrote, named in key=value text: T = 4 has no shipped one,
    # so omp only solves this scene with it.
    "$bin/cacti_train_dictionary" -T 4 --patch 5 --atoms 64 --clips 4 --samples 2000 --iterations 1 \
        --out "$work/d4.yml" >"$work/log" 2>&1 || { cat "$work/log" >&2; fail "cacti_train_dictionary"; }
    expect_error "no T = 4 dictionary" "dictionar" "$bin/cacti_reconstruct" --scene "$s" --solver omp
    "$bin/cacti_reconstruct" --scene "$s" --solver omp --params "dictionary=$work/d4.yml" >"$work/omp.log" 2>&1 ||
        { cat "$work/omp.log" >&2; fail "omp with --params dictionary=FILE"; }
    psnr=$(psnr_of "$work/omp.log")
    at_least "$psnr" 20 || fail "omp with the trained dictionary: PSNR '$psnr' below 20 dB"
    expect_error "a missing dictionary" "cannot open dictionary file '$work/none.yml'" "$bin/cacti_reconstruct" \
        --scene "$s" --solver omp --params "dictionary=$work/none.yml"
    ;;
network)
    # pnp-dnn names the network it needs, and runs end to end once --params gives one (a test
    # network, the 3x3 mean of each frame, that modules/cacti/test/models/make_test_models.py writes).
    tiny_scene
    s="$work/tiny/scene"
    models="$(cd "$(dirname "$0")/../modules/cacti/test/models" && pwd)"
    expect_error "no network" "needs denoiser.model" "$bin/cacti_reconstruct" --scene "$s" --solver pnp-dnn
    expect_error "no such network" "$work/none.onnx" "$bin/cacti_reconstruct" --scene "$s" --solver pnp-dnn \
        --params "denoiser.model=$work/none.onnx"
    "$bin/cacti_reconstruct" --scene "$s" --solver pnp-dnn --params "denoiser.model=$models/box_mean.onnx" \
        >"$work/dnn.log" 2>&1 || { cat "$work/dnn.log" >&2; fail "pnp-dnn with --params denoiser.model=FILE"; }
    psnr=$(psnr_of "$work/dnn.log")
    at_least "$psnr" 15 || fail "pnp-dnn with the 3x3-mean network: PSNR '$psnr' below 15 dB"
    # The benchmark leaves it out of its defaults, refuses it by name without a network, and scores it
    # with one: its 20-iteration row is the same solve as cacti_reconstruct's default one above.
    expect_error "benchmark without a network" "pnp-dnn needs denoiser.model; give it with --params" \
        "$bin/cacti_benchmark" --scene "$s" --solvers pnp-dnn --out "$work/bench"
    expect_error "benchmark with a bad network" "--params for pnp-dnn" \
        "$bin/cacti_benchmark" --scene "$s" --params "pnp-dnn:denoiser.model=$work/none.onnx" --out "$work/bench"
    expect_error "benchmark params for an unlisted solver" "which --solvers does not list" \
        "$bin/cacti_benchmark" --scene "$s" --solvers cls --params "pnp-dnn:denoiser.model=$models/box_mean.onnx" \
        --out "$work/bench"
    expect_error "benchmark params that set the stop" "stop.max_iterations" \
        "$bin/cacti_benchmark" --scene "$s" --params "cls:stop.max_iterations=3" --out "$work/bench"
    expect_error "benchmark params without a solver" "is not SOLVER:PARAMETERS" \
        "$bin/cacti_benchmark" --scene "$s" --params "denoiser.model=$models/box_mean.onnx" --out "$work/bench"
    "$bin/cacti_benchmark" --scene "$s" --solvers gaptv,pnp-dnn --iterations 20 --repeats 1 \
        --params "pnp-dnn:denoiser.model=$models/box_mean.onnx,denoiser.window=1" --params gaptv:tv_weight=0.2 \
        --out "$work/bench" >"$work/bench.log" 2>&1 || { cat "$work/bench.log" >&2; fail "benchmark with --params"; }
    bench_psnr=$(awk -F, '$2 == "pnp-dnn" && $3 == "20 it" { print $5 }' "$work/bench/results.csv")
    awk -v a="$bench_psnr" -v b="$psnr" 'BEGIN { d = a - b; exit !(a != "" && d < 0.01 && d > -0.01) }' ||
        fail "pnp-dnn in the benchmark gave '$bench_psnr' dB, cacti_reconstruct $psnr dB"
    grep -qF "Parameters of pnp-dnn: \`denoiser.model=$models/box_mean.onnx,denoiser.window=1\`." "$work/bench/results.md" ||
        fail "results.md does not say which parameters pnp-dnn ran with"
    ;;
open-count)
    # Normalized designs take 1 <= P <= T; P = T, the open aperture, leaves every cell open.
    dm="$bin/cacti_design_mask"
    expect_error "design P = T + 1" "P, the number of open sub-frames per pixel, must not exceed T ('open' is 5" \
        "$dm" --size 16 -T 4 -P 5 --fiducials 0 --out "$work/x"
    expect_error "design P = 0" "P, the number of open sub-frames per pixel, must be at least 1" \
        "$dm" --size 16 -T 4 -P 0 --fiducials 0 --out "$work/x"
    for design in shifted_normalized slm_normalized; do
        "$dm" --design $design --size 16 -T 4 -P 4 --fiducials 0 --out "$work/dm-$design" >"$work/log" 2>&1 ||
            { cat "$work/log" >&2; fail "$design with P = T"; }
        grep -q '^density: 1.0000 ' "$work/log" || fail "$design with P = T is not wholly open"
        "$dm" --verify "$work/dm-$design" >/dev/null 2>&1 || fail "--verify of $design with P = T"
    done
    m="$bin/cacti_mask_study"
    expect_error "study P = T + 1" "must not exceed T ('open' is 5, 'frames' is 4)" "$m" --size 32 -T 4 -P 5 \
        --out "$work/x"
    "$m" --size 32 -T 4 -P 4 --seeds 1 --solvers cls --measurements 1 --out "$work/ms" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "cacti_mask_study with P = T"; }
    # Every design is the open aperture: the random ones too, at density 1.
    [ "$(awk -F, 'NR > 1 && $3 == 4 && $7 == "1.0000"' "$work/ms/mask_study_runs.csv" | wc -l)" -eq 4 ] ||
        fail "with P = T, the four designs should each have density 1.0000"
    grep -q 'threshold -FLT_MAX (every cell open)' "$work/log" || fail "the open aperture's threshold is not said"
    expect_error "demo P = T + 1" "must not exceed T ('open' is 5, 'frames' is 4)" "$bin/cacti_demo" --size 32 -T 4 \
        -P 5 --measurements 1 --out "$work/x"
    "$bin/cacti_demo" --size 32 -T 4 -P 4 --measurements 1 --out "$work/demo" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "cacti_demo with P = T"; }
    grep -q 'P = 4 of T = 4 (density 1.00)' "$work/log" || fail "cacti_demo with P = T: density"
    p="$bin/cacti_pt_sweep"
    "$p" --size 32 --T-list 4 --P-list 3,4 --seeds 1 --frames 4 --out "$work/pt" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "cacti_pt_sweep with P = T"; }
    [ "$(awk -F, 'NR > 1 { printf "%s ", $4 }' "$work/pt/pt_sweep.csv")" = "3 4 " ] ||
        fail "--P-list 3,4 of T = 4 should run P = 3 and 4"
    sim="$bin/cacti_simulate"
    expect_error "simulate P = T + 1" "'mask.open' must be in [1, 4], not 5" "$sim" --size 32 --measurements 1 -T 4 \
        -P 5 --out "$work/x"
    "$sim" --size 32 --measurements 1 -T 4 -P 4 --out "$work/sim" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "cacti_simulate with P = T"; }
    [ ! -e "$work/x" ] || fail "a refused P wrote output"
    ;;
drop40)
    [ -d "$data/drop40" ] || { echo "SKIP: no $data/drop40"; exit 77; }
    "$bin/cacti_reconstruct" --scene "$data/drop40" --solver cls >"$work/log" 2>&1 || { cat "$work/log" >&2; fail "failed"; }
    cat "$work/log"
    psnr=$(psnr_of "$work/log")
    at_least "$psnr" 32.5 || fail "drop40 CLS PSNR '$psnr' below 32.5 dB"
    ;;
design-mask)
    dm="$bin/cacti_design_mask"
    # A shifted design: the PNG is the native pattern, (H+2m) x (W+2m+T-1), with m = 8 + ceil(0.04 max(W,H)).
    "$dm" --size 64x48 -T 8 -P 3 --fiducials 16 --fiducial-arm 3 --pitch-um 4.5 --out "$work/m" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "cacti_design_mask"; }
    cat "$work/log"
    for f in design.yml mask.png mask.svg; do [ -s "$work/m/$f" ] || fail "no $f"; done
    m=$((8 + 3)) cols=$((64 + 2 * 11 + 8 - 1)) rows=$((48 + 2 * 11))
    grep -qx "printed: ${cols}x${rows} cells (origin $((m + 7)), $m: .*" "$work/log" || fail "printed size or origin"
    # The PNG header itself (IHDR): width, height, bit depth 8, colour type 0 (grey).
    read -r w3 w2 w1 w0 h3 h2 h1 h0 depth ctype < <(od -An -tu1 -j16 -N10 "$work/m/mask.png" | tr -s ' \n' '  ')
    [ $(((w3 << 24) + (w2 << 16) + (w1 << 8) + w0)) -eq $cols ] || fail "mask.png is not $cols wide"
    [ $(((h3 << 24) + (h2 << 16) + (h1 << 8) + h0)) -eq $rows ] || fail "mask.png is not $rows high"
    [ "$depth $ctype" = "8 0" ] || fail "mask.png is not 8-bit grey (depth $depth, colour type $ctype)"
    grep -qx "fiducials: 24 marks (4 rows x 6 columns of them)" "$work/log" || fail "93x70 cells should carry 4x6 marks"
    grep -qx 'physical size: 0.418 x 0.315 mm at 4.5 um per cell' "$work/log" || fail "physical size"
    # --verify reads the files back (Mask::load, imread, the SVG's rects) and checks they agree.
    "$dm" --verify "$work/m" >"$work/verify" 2>&1 || { cat "$work/verify" >&2; fail "--verify"; }
    cat "$work/verify"
    open=$(sed -n 's/^density: [0-9.]* (\([0-9]*\) of \([0-9]*\) printed cells open).*/\1 \2/p' "$work/log")
    [ "$open" = "$(sed -n 's/^png open cells: \([0-9]*\) of \([0-9]*\) .*/\1 \2/p' "$work/verify")" ] ||
        fail "the PNG's open cells differ from the summary's '$open'"
    [ "${open#* }" -eq $((cols * rows)) ] || fail "density counted over the wrong number of cells"
    runs=$(sed -n 's/^open runs: \([0-9]*\) .*/\1/p' "$work/log")
    [ "$(grep -c '<rect ' "$work/m/mask.svg")" -eq "$runs" ] || fail "mask.svg's rects are not the $runs open runs"
    grep -q "^mask.svg: $runs rects, one per open run of the PNG" "$work/verify" || fail "--verify's run count"
    grep -q 'cacti_mask:' "$work/m/design.yml" && grep -q '^   origin: \[ 18, 11 \]' "$work/m/design.yml" ||
        fail "design.yml lacks the mask or the origin"
    # The SVG: physical units on the root, a viewBox in micrometres whose width is the pattern's.
    root=$(grep -m1 '<svg ' "$work/m/mask.svg")
    echo "$root" | grep -q "width=\"0.4185mm\"" || fail "svg width is not 93 x 4.5 um in mm: $root"
    echo "$root" | grep -q "viewBox=\"0 0 418.5 " || fail "svg viewBox is not in micrometres: $root"
    if command -v xmllint >/dev/null; then
        xmllint --noout "$work/m/mask.svg" || fail "mask.svg is not well-formed"
    elif command -v python3 >/dev/null; then
        python3 -c 'import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])' "$work/m/mask.svg" ||
            fail "mask.svg is not well-formed"
    fi
    # A file edited by hand no longer verifies.
    "$dm" --size 64x48 -T 8 -P 3 --fiducials 16 --fiducial-arm 3 --seed 8 --out "$work/other" >/dev/null || fail "seed 8"
    cmp -s "$work/m/mask.png" "$work/other/mask.png" && fail "seeds 7 and 8 printed the same mask"
    cp "$work/other/mask.png" "$work/m/mask.png"
    expect_error "a swapped PNG" "differs from the mask in design.yml" "$dm" --verify "$work/m"
    # The defaults print what cacti_simulate assumes: its ideal mask is the design's sensor area.
    for effects in none fiducials; do
        "$bin/cacti_simulate" --size 64 --measurements 1 -T 8 --effects $effects --out "$work/sim-$effects" \
            >/dev/null || fail "cacti_simulate --effects $effects"
        fid=0
        [ $effects = fiducials ] && fid=32
        "$dm" --size 64 -T 8 --fiducials $fid --out "$work/d-$effects" >/dev/null || fail "design for $effects"
        "$dm" --verify "$work/d-$effects" --ideal "$work/sim-$effects/ideal_mask.yml" >"$work/verify" 2>&1 ||
            { cat "$work/verify" >&2; fail "the simulator's ideal mask ($effects) is not the design's sensor area"; }
    done
    expect_error "a mismatched ideal" "is not the design's sensor area" "$dm" --verify "$work/d-none" \
        --ideal "$work/sim-fiducials/ideal_mask.yml"
    # An SLM design: one PNG per sub-frame, no SVG.
    "$dm" --design slm_normalized --size 32 -T 4 -P 2 --fiducials 0 --out "$work/slm" >"$work/log" 2>&1 ||
        { cat "$work/log" >&2; fail "slm_normalized"; }
    [ "$(ls "$work/slm"/mask_0?.png | wc -l)" -eq 4 ] && [ ! -e "$work/slm/mask.svg" ] || fail "SLM files"
    grep -q '^density: 0.5000 ' "$work/log" || fail "SLM-Normalized 2 of 4 should be half open"
    "$dm" --verify "$work/slm" >/dev/null 2>&1 || fail "--verify on the SLM design"
    # Bad options name the option and write nothing.
    expect_error "P > T" "P, the number of open sub-frames per pixel, must not exceed T" "$dm" -T 10 -P 12 --out "$work/x"
    expect_error "unknown design" "--design: unknown design 'checkerboard'" "$dm" --design checkerboard --out "$work/x"
    expect_error "negative pitch" "--pitch-um: -4.5" "$dm" --pitch-um -4.5 --out "$work/x"
    expect_error "P with a random design" "-P applies to the normalized designs" "$dm" --design shifted_random -P 3 \
        --out "$work/x"
    expect_error "small spacing" "--fiducials: 3 rows" "$dm" --fiducials 3 --out "$work/x"
    expect_error "bad size" "--size: '64y' is not WxH" "$dm" --size 64y --out "$work/x"
    [ ! -e "$work/x" ] || fail "a failed design left an output folder"
    "$dm" --help >"$work/help" 2>&1 || fail "--help exited non-zero"
    grep -q 'MaskDesign::defaultMargin()' "$work/help" || fail "--help does not give the default margin"
    ;;
calibration-trials)
    t="$bin/cacti_calibration_trials"
    # Three small trials: a 256x256 sensor, fiducials every 32 cells, 8x8 samples per pixel.
    if ! "$t" --trials 3 --size 256 --spacing 32 --samples 8 >"$work/log" 2>&1; then
        grep -q "fitMaskGeometry needs Ceres" "$work/log" && { echo "skipped: built without Ceres"; exit 77; }
        cat "$work/log" >&2
        fail "cacti_calibration_trials failed"
    fi
    cat "$work/log"
    # Each trial row: the fit is usable, within the tolerances of doc/calibration.md of the true
    # geometry (shift 0.05 px, rotation 0.01 deg, magnification 1e-4), and it set aside as many
    # outliers as detections were moved.
    awk '$7 == "|" && $1 ~ /^[0-9]+$/ {
            rows++
            if (NF != 14 || $9 != $10 || $9 < 1 || !($11 < 0.05 && $12 < 0.01 && $13 < 1e-4)) { print "bad trial: " $0; bad = 1 }
         }
         END { exit bad || rows != 3 }' "$work/log" || fail "a trial is off, or there are not 3 trial rows"
    grep -q '^usable fits: 3 of 3$' "$work/log" || fail "not every fit was usable"
    grep -q '^outliers exactly the moved detections: 3 of 3 trials$' "$work/log" ||
        fail "the outliers were not exactly the moved detections"
    expect_one_line_error "no trials" "--trials must be at least 1, not 0" "$t" --trials 0
    expect_error "moved" "--moved must be a fraction from 0 to 0.5, not 0.7" "$t" --moved 0.7
    expect_one_line_error "typo" "unknown option '--trails'; did you mean --trials?" "$t" --trails 2
    "$t" --help 2>&1 | grep -q -- '--occluded' || fail "cacti_calibration_trials --help lacks --occluded"
    ;;
calibrate)
    cal="$bin/cacti_calibrate"
    # One command: a simulated misregistered capture (with moved and dusty marks), then its fit.
    if ! "$cal" --demo "$work/d" >"$work/log" 2>&1; then
        # A build without Ceres has no fit; the unit tests check that it says so.
        grep -q "fitMaskGeometry needs Ceres" "$work/log" && { echo "skipped: built without Ceres"; exit 77; }
        cat "$work/log" >&2
        fail "cacti_calibrate --demo"
    fi
    cat "$work/log"
    for f in design.yml capture.png truth.yml calibration.yml residuals.png seq_00.png seq_07.png flat.png dark.png \
        defects.png difference.png; do
        [ -s "$work/d/$f" ] || fail "--demo wrote no $f"
    done
    [ "$(od -An -c -j1 -N3 "$work/d/residuals.png" | tr -d ' ')" = PNG ] || fail "residuals.png is not a PNG"
    [ "$(od -An -c -j1 -N3 "$work/d/defects.png" | tr -d ' ')" = PNG ] || fail "defects.png is not a PNG"
    # Measured masks: the dust speck is flagged, whole, and nothing else is.
    grep -q '^flagged: [1-9][0-9]* pixels$' "$work/log" || fail "the sequence's dust was not flagged"
    grep -Eq '^dust: ([0-9]+) of \1 speck pixels flagged, 0 flagged elsewhere$' "$work/log" ||
        fail "the dust speck should be flagged whole and nothing else"
    # The calibration's tolerances (doc/calibration.md): rotation 0.01 deg, shift 0.05 px, magnification 1e-4.
    for p in rotation_deg:0.01 shift_x_px:0.05 shift_y_px:0.05 magnif_x:1e-4 magnif_y:1e-4; do
        name=${p%%:*} tol=${p#*:}
        err=$(awk -v n="$name" '$1 == n && NF == 4 { print $4 }' "$work/log")
        [ -n "$err" ] || fail "no true/fitted row for $name"
        awk -v e="$err" -v t="$tol" 'BEGIN { exit !(e < t && -e < t) }' || fail "$name off by $err (tolerance $tol)"
    done
    grep -q '^marks: [0-9]* inliers, [1-9][0-9]* outliers$' "$work/log" || fail "the moved marks were not outliers"
    "$cal" --print "$work/d/calibration.yml" >"$work/print" 2>&1 || { cat "$work/print" >&2; fail "--print"; }
    grep -q '^usable: yes' "$work/print" || fail "--print does not say the fit is usable"
    grep -q '^rotation: .* +- .* deg$' "$work/print" || fail "--print lacks the rotation with its sigma"
    grep -q 'measured masks$' "$work/print" || fail "the calibration file lacks the measured masks"
    # The ordinary path, on the demo's files, with the predicted masks for cacti_reconstruct --mask.
    "$cal" --capture "$work/d/capture.png" --design "$work/d/design.yml" --out "$work/o" \
        --masks "$work/o/masks.yml" >"$work/log2" 2>&1 || { cat "$work/log2" >&2; fail "calibrate a capture"; }
    [ -s "$work/o/calibration.yml" ] && [ -s "$work/o/residuals.png" ] && [ -s "$work/o/masks.yml" ] ||
        fail "the capture's calibration, plot or masks are missing"
    grep -q '^cacti_mask:' "$work/o/masks.yml" || fail "masks.yml is not a Mask file"
    "$cal" --capture "$work/d/capture.png" --design "$work/d/design.yml" --out "$work/s" --sequence "$work/d/seq_%02d.png" \
        --flat "$work/d/flat.png" --dark "$work/d/dark.png" --moving --edge-blur 0.3 >"$work/log4" 2>&1 ||
        { cat "$work/log4" >&2; fail "calibrate with a sequence"; }
    [ "$(grep '^flagged:' "$work/log4")" = "$(grep '^flagged:' "$work/log")" ] && [ -s "$work/s/defects.png" ] ||
        fail "--sequence should flag what --demo flagged and write defects.png"
    expect_error "missing sequence capture" "cannot read the sequence capture '$work/d/seq_08.png'" "$cal" \
        --capture "$work/d/capture.png" --design "$work/d/design.yml" --out "$work/x" --sequence "$work/d/seq_%02d.png" \
        --repeats 2 --flat "$work/d/flat.png"
    # Bad inputs fail with a message that says what is wrong.
    expect_error "missing capture" "cannot read the capture '$work/none.png'" "$cal" --capture "$work/none.png" \
        --design "$work/d/design.yml" --out "$work/x"
    expect_error "no design" "give --capture and --design" "$cal" --capture "$work/d/capture.png"
    "$cal" --demo "$work/small" --size 128 >/dev/null 2>&1 || fail "a 128-pixel demo"
    expect_error "design of another size" "is 512x512, but the design's sensor area is 128x128" "$cal" \
        --capture "$work/d/capture.png" --design "$work/small/design.yml" --out "$work/x"
    expect_error "not a design" "has no cacti_mask_design map" "$cal" --capture "$work/d/capture.png" \
        --design "$work/o/masks.yml" --out "$work/x"
    grep -v 'rms_px:' "$work/d/calibration.yml" >"$work/norms.yml"
    expect_error "missing key" "missing key 'fit.rms_px'" "$cal" --print "$work/norms.yml"
    sed 's/rotation_deg: .*/rotation_deg: abc/' "$work/d/calibration.yml" >"$work/badrot.yml"
    expect_error "bad value" "key 'geometry.rotation_deg' must be a number" "$cal" --print "$work/badrot.yml"
    head -c 700 "$work/d/calibration.yml" >"$work/cut.yml"
    printf '\n  ]: {[\n' >>"$work/cut.yml"
    expect_error "corrupt file" "cannot load a calibration from '$work/cut.yml'" "$cal" --print "$work/cut.yml"
    expect_error "missing file" "cannot open calibration file" "$cal" --print "$work/none.yml"
    [ ! -e "$work/x" ] || fail "a failed calibration left an output folder"
    # The comparison that matters for a user, with CLS: a misregistered scene reconstructs with the calibrated
    # masks as well as with the true ones (0.5 dB), and clearly better than with the design. The
    # design and the simulator's printed mask are the same (cacti_design_mask's defaults); the capture
    # uses the simulator's default misregistration (0.2 deg, [2, -1] um at 4.5 um, [1.004, 0.997]).
    "$bin/cacti_simulate" --scene playing_card --size 256 --measurements 2 -T 8 \
        --effects fiducials,mask_misregistration --out "$work/mis" >/dev/null || fail "misregistered scene"
    "$bin/cacti_design_mask" --size 256 -T 8 --out "$work/des" >/dev/null || fail "cacti_design_mask"
    "$cal" --demo "$work/cap" --design "$work/des/design.yml" --truth 0.2,0.44444444,-0.22222222,1.004,0.997 \
        --masks "$work/cap/masks.yml" --mask-samples 4 >"$work/log3" 2>&1 || { cat "$work/log3" >&2; fail "calibrate the scene's mask"; }
    for m in true calibrated designed; do
        case $m in
        true) extra=() ;;
        calibrated) extra=(--mask "$work/cap/masks.yml") ;;
        designed) extra=(--mask "$work/mis/ideal_mask.yml") ;;
        esac
        "$bin/cacti_reconstruct" --scene "$work/mis" --solver cls "${extra[@]}" --out "$work/r-$m" >"$work/r.log" 2>&1 ||
            { cat "$work/r.log" >&2; fail "reconstruct with the $m masks"; }
        eval "psnr_$m=$(psnr_of "$work/r.log")"
    done
    echo "CLS: true masks $psnr_true dB, calibrated $psnr_calibrated dB, designed $psnr_designed dB"
    awk -v t="$psnr_true" -v c="$psnr_calibrated" -v d="$psnr_designed" \
        'BEGIN { exit !(t != "" && c != "" && d != "" && t - c < 0.5 && c - d > 2) }' ||
        fail "calibrated masks should be within 0.5 dB of the true ones and beat the design by 2 dB"
    # The calibration file itself: cacti_reconstruct --calibration predicts the same masks. (The demo's
    # file also holds masks measured with a moving stage, which --calibration would prefer; calibrate
    # the capture alone for a file with the fit only.)
    "$cal" --capture "$work/cap/capture.png" --design "$work/des/design.yml" --out "$work/cap2" >/dev/null ||
        fail "calibrate the demo's capture alone"
    "$bin/cacti_reconstruct" --scene "$work/mis" --solver cls --calibration "$work/cap2/calibration.yml" \
        >"$work/rc.log" 2>&1 || { cat "$work/rc.log" >&2; fail "reconstruct with --calibration"; }
    psnr_file=$(psnr_of "$work/rc.log")
    awk -v a="$psnr_file" -v b="$psnr_calibrated" 'BEGIN { d = a - b; exit !(a != "" && d < 0.05 && d > -0.05) }' ||
        fail "--calibration gives $psnr_file dB, the predicted masks.yml $psnr_calibrated dB"
    expect_error "calibration of another size" "is 512x512" "$bin/cacti_reconstruct" --scene "$work/mis" \
        --calibration "$work/d/calibration.yml"
    ;;
simulate)
    # Every built-in scene without effects and with each effect alone; each run writes a whole folder.
    effects=$("$bin/cacti_simulate" --help 2>&1 | sed -n 's/^Effects: //p')
    [ "$(echo $effects | wc -w)" -eq 12 ] || fail "cacti_simulate --help should list 12 effects, lists '$effects'"
    quick=(--size 64 --measurements 1 -T 8)
    for scene in playing_card falling_balls thrown_cards static; do
        base="$work/$scene-none"
        "$bin/cacti_simulate" --scene $scene "${quick[@]}" --out "$base" >"$work/log" 2>&1 ||
            { cat "$work/log" >&2; fail "$scene without effects"; }
        for f in scene.yml orig_007.png mask_07.png meas_00.png ideal_mask.yml description.yml preview_00.png; do
            [ -s "$base/$f" ] || fail "$scene: no $f"
        done
        grep -q "effects: none" "$work/log" || fail "$scene: the run without effects lists effects"
        for effect in $effects; do
            out="$work/$scene-$effect"
            "$bin/cacti_simulate" --scene $scene "${quick[@]}" --effects $effect --out "$out" >"$work/log" 2>&1 ||
                { cat "$work/log" >&2; fail "$scene with $effect"; }
            grep -q "type: $effect" "$out/description.yml" || fail "$scene: description.yml lacks $effect"
            cmp -s "$base/orig_007.png" "$out/orig_007.png" || fail "$scene: $effect changed the scene itself"
            # The effect must show in what the sensor recorded or in the masks it saw. Saturation is
            # the exception: at the default exposure nothing reaches the full well (unit tests
            # check the clipping).
            [ "$effect" = saturation ] && continue
            changed=no
            for f in meas_00.png mask_0{0..7}.png; do cmp -s "$base/$f" "$out/$f" || changed=yes; done
            [ $changed = yes ] || fail "$scene: $effect changed neither the coded image nor the masks"
        done
    done
    # The shipped descriptions run as they are.
    for d in "$(dirname "$0")"/../samples/descriptions/*.yml; do
        "$bin/cacti_simulate" --description "$d" --out "$work/desc" >"$work/log" 2>&1 ||
            { cat "$work/log" >&2; fail "description $d"; }
    done
    # Model mismatch in one command: the true masks reconstruct better than the ideal design.
    "$bin/cacti_simulate" --scene playing_card --size 128 --measurements 2 \
        --effects mask_misregistration,mask_motion_blur --out "$work/mis" >/dev/null || fail "mismatch scene"
    "$bin/cacti_reconstruct" --scene "$work/mis" >"$work/true.log" 2>&1 || { cat "$work/true.log" >&2; fail "true masks"; }
    "$bin/cacti_reconstruct" --scene "$work/mis" --mask "$work/mis/ideal_mask.yml" >"$work/ideal.log" 2>&1 ||
        { cat "$work/ideal.log" >&2; fail "ideal mask"; }
    true_psnr=$(psnr_of "$work/true.log") ideal_psnr=$(psnr_of "$work/ideal.log")
    echo "true masks: $true_psnr dB, ideal mask: $ideal_psnr dB"
    awk -v a="$true_psnr" -v b="$ideal_psnr" 'BEGIN { exit !(a != "" && b != "" && a - b > 0.3) }' ||
        fail "the true masks ($true_psnr dB) should beat the ideal one ($ideal_psnr dB) by more than 0.3 dB"
    ;;
simulate-bad-input)
    sim="$bin/cacti_simulate"
    expect_error "unknown effect" "unknown effect 'lens_flare'" "$sim" --effects lens_flare --out "$work/x"
    printf 'effects: [ { type: read_noise, sigma_e: -1 } ]\n' >"$work/negative.yml"
    expect_error "negative noise" "'effects[0].sigma_e' must be >= 0" "$sim" -d "$work/negative.yml" --out "$work/x"
    printf 'sensor: { bit_depth: 0 }\n' >"$work/depth.yml"
    expect_error "bit depth 0" "'sensor.bit_depth' must be in [1, 24]" "$sim" -d "$work/depth.yml" --out "$work/x"
    expect_error "missing description" "cannot open simulation description" "$sim" -d "$work/none.yml" --out "$work/x"
    expect_error "quick option with a file" "--scene is a quick option" "$sim" -d "$work/depth.yml" --scene static
    expect_error "unknown scene" "the sources are" "$sim" --scene ocean --out "$work/x"
    [ ! -e "$work/x" ] || fail "a failed simulation left an output folder"
    "$sim" --size 64 --measurements 1 -T 8 --out "$work/s" >/dev/null || fail "small simulation"
    "$sim" --size 48 --measurements 1 -T 8 --out "$work/t" >/dev/null || fail "smaller simulation"
    expect_error "mask of another size" "--mask '$work/t/ideal_mask.yml' is 48x48" "$bin/cacti_reconstruct" \
        --scene "$work/s" --mask "$work/t/ideal_mask.yml"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "ok: $case_name"
