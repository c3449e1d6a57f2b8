#!/usr/bin/env bash
# gst-inspect-1.0 / gst-launch-1.0 smoke tests of the plugin in the build tree.
#   smoke.sh inspect|launch|round-trip|camera|camera-bin|camera-recording SANITIZED
# GST_PLUGIN_PATH_1_0 and GST_REGISTRY_1_0 come from ctest. Returns 77 (skip) in a sanitizer build.
set -euo pipefail
case=$1
sanitized=$2
if [ "$sanitized" = 1 ]; then
    echo "skip: the sanitized plugin cannot load into the uninstrumented GStreamer tools"
    exit 77
fi
command -v gst-inspect-1.0 >/dev/null || { echo "skip: no gst-inspect-1.0"; exit 77; }
# The system plugins are needed for videotestsrc and fakesink.
unset GST_PLUGIN_SYSTEM_PATH_1_0
rm -f "$GST_REGISTRY_1_0"
case "$case" in
    inspect)
        out=$(gst-inspect-1.0 cacti)
        echo "$out"
        for e in cactidec cactienc cactisrc cacticamera cacticapturelog; do
            grep -q "$e" <<<"$out" || { echo "cacti lacks $e"; exit 1; }
        done
        props=$(gst-inspect-1.0 cactidec)
        for p in location frames-per-exposure solver iterations lambda parameters time-budget n-threads \
                 input-bit-depth post-messages stats-interval pnp-nlm; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactidec lacks $p"; exit 1; }
        done
        props=$(gst-inspect-1.0 cactienc)
        for p in location description frames-per-exposure effects seed; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactienc lacks $p"; exit 1; }
        done
        props=$(gst-inspect-1.0 cactisrc)
        for p in backend camera device exposure gain pixel-format roi-x roi-y roi-width roi-height trigger \
                 trigger-source gpio-chip gpio-line pulse-width active-low frames-per-exposure timeout \
                 num-buffers sweep bidirectional flyback mono12; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactisrc lacks $p"; exit 1; }
        done
        props=$(gst-inspect-1.0 cacticapturelog)
        grep -q -- location <<<"$props" || { echo "gst-inspect-1.0 cacticapturelog lacks location"; exit 1; }
        props=$(gst-inspect-1.0 cacticamera)
        for p in backend camera device trigger gpio-chip gpio-line exposure frames-per-exposure location \
                 solver time-budget num-buffers; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cacticamera lacks $p"; exit 1; }
        done
        ;;
    launch)
        out=$(gst-launch-1.0 -m -v videotestsrc num-buffers=3 \
            ! video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 \
            ! cactidec frames-per-exposure=10 solver=cls ! video/x-raw,framerate=300/1 \
            ! identity check-imperfect-timestamp=true check-imperfect-offset=true \
            ! fakesink silent=false 2>&1)
        echo "$out" | tail -20
        n=$(grep -c "fakesink0: last-message = chain" <<<"$out" || true)
        [ "$n" -eq 30 ] || { echo "expected 30 buffers at fakesink, got $n"; exit 1; }
        if grep -q "imperfect" <<<"$out"; then echo "imperfect timestamps or offsets"; exit 1; fi
        ;;
    round-trip)
        # The README's line, headless: 300 frames at 300/s, coded into 30 and decoded into 300.
        out=$(gst-launch-1.0 -m -v videotestsrc pattern=ball num-buffers=300 \
            ! video/x-raw,format=GRAY8,width=160,height=120,framerate=300/1 \
            ! cactienc frames-per-exposure=10 ! identity name=coded silent=false \
            ! cactidec frames-per-exposure=10 ! video/x-raw,framerate=300/1 \
            ! identity check-imperfect-timestamp=true check-imperfect-offset=true \
            ! fakesink silent=false 2>&1)
        echo "$out" | tail -5
        n=$(grep -c "coded: last-message = chain" <<<"$out" || true)
        [ "$n" -eq 30 ] || { echo "expected 30 coded frames, got $n"; exit 1; }
        n=$(grep -c "fakesink0: last-message = chain" <<<"$out" || true)
        [ "$n" -eq 300 ] || { echo "expected 300 frames at fakesink, got $n"; exit 1; }
        if grep -q "imperfect" <<<"$out"; then echo "imperfect timestamps or offsets"; exit 1; fi
        ;;
    camera | camera-bin | camera-recording)
        # README's camera lines against Aravis's fake GigE Vision camera on 127.0.0.1, with a serial
        # of this run's own. As root, without CAP_NET_RAW (see run_without_net_raw.sh).
        serial="SMK$$"
        arv-fake-gv-camera-0.8 -i 127.0.0.1 -s "$serial" >/dev/null 2>&1 &
        fake=$!
        trap 'kill $fake 2>/dev/null; wait $fake 2>/dev/null || true' EXIT
        for _ in $(seq 1 100); do
            arv-tool-0.8 2>/dev/null | grep -q "Aravis-Fake-$serial" && break
            sleep 0.2
        done
        run="bash $(dirname "$0")/run_without_net_raw.sh"
        if [ "$case" = camera-recording ]; then
            # doc/batch.md's recording, from the camera: one log line per frame, in order, with the
            # camera's own frame ids and trigger times, and the direction of each sweep.
            log=$(mktemp -d)/capture.csv
            $run gst-launch-1.0 -q cactisrc backend=aravis camera="Aravis-Fake-$serial" trigger=software \
                num-buffers=5 frames-per-exposure=10 ! cacticapturelog location="$log" ! fakesink sync=false
            cat "$log"
            awk -F, 'NR == 1 { if ($0 != "index,frame_id,trigger_time_ns,exposure_ns,bit_depth,frames,sweep") bad = 1; next }
                     { if ($1 != NR - 2) { print "line " NR ": index " $1; bad = 1 }
                       if (NR > 2 && $2 != id + 1) { print "line " NR ": frame id " $2 " after " id; bad = 1 }
                       if (NR > 2 && $3 <= t) { print "line " NR ": trigger time " $3 " not after " t; bad = 1 }
                       # The stage sweeps both ways by default: each exposure goes the other way.
                       if ($4 <= 0 || $6 != 10 || ($7 != "forward" && $7 != "reverse")) { print "line " NR ": " $0; bad = 1 }
                       if (NR > 2 && $7 == sweep) { print "line " NR ": two " sweep " sweeps in a row"; bad = 1 }
                       id = $2; t = $3; sweep = $7 }
                     END { if (NR != 6) { print NR - 1 " records, not 5"; bad = 1 }; exit bad }' "$log" || exit 1
            exit 0
        fi
        if [ "$case" = camera ]; then
            out=$($run gst-launch-1.0 -m -v cactisrc backend=aravis camera="Aravis-Fake-$serial" trigger=software \
                num-buffers=5 ! cactidec frames-per-exposure=10 ! fakesink silent=false sync=false 2>&1)
        else
            out=$($run gst-launch-1.0 -m -v cacticamera camera="Aravis-Fake-$serial" trigger=software \
                num-buffers=5 ! fakesink silent=false 2>&1)
        fi
        echo "$out" | grep "last-message = chain" | tail -3
        lines=$(grep "fakesink0: last-message = chain" <<<"$out" || true)
        n=$(grep -c . <<<"$lines" || true)
        [ "$n" -eq 50 ] || { echo "expected 50 frames at fakesink, got $n"; echo "$out" | tail -20; exit 1; }
        # PTS increase strictly; the 10 sub-frames of an exposure tile it (each starts where the
        # previous one ends); between exposures there may be a gap.
        sed -E 's/.*pts: ([0-9:.]+), duration: ([0-9:.]+).*/\1 \2/' <<<"$lines" | awk '
            # h:mm:ss.nnnnnnnnn in integer nanoseconds, exact in awk'"'"'s doubles.
            function ns(t,   a, s) { split(t, a, ":"); split(a[3], s, ".")
                                     return ((a[1] * 60 + a[2]) * 60 + s[1]) * 1000000000 + s[2] }
            { p = ns($1); d = ns($2)
              if (NR > 1 && p <= prev) { print "PTS not increasing at frame " NR; bad = 1 }
              if (NR > 1 && (NR - 1) % 10 != 0 && p != end) { print "frame " NR " does not start where frame " NR-1 " ends"; bad = 1 }
              if (NR > 1 && (NR - 1) % 10 == 0 && p < end) { print "exposure at frame " NR " overlaps the previous one"; bad = 1 }
              prev = p; end = p + d }
            END { exit bad }' || exit 1
        ;;
    *) echo "unknown case $case"; exit 2 ;;
esac
