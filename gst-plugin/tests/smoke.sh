#!/usr/bin/env bash
# gst-inspect-1.0 / gst-launch-1.0 smoke tests of the plugin in the build tree.
#   smoke.sh inspect|launch SANITIZED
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
        grep -q cactidec <<<"$out" && grep -q cactienc <<<"$out" || { echo "cacti lacks an element"; exit 1; }
        props=$(gst-inspect-1.0 cactidec)
        for p in location frames-per-exposure solver iterations lambda parameters time-budget n-threads \
                 input-bit-depth post-messages stats-interval pnp-nlm; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactidec lacks $p"; exit 1; }
        done
        props=$(gst-inspect-1.0 cactienc)
        for p in location description frames-per-exposure effects seed; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactienc lacks $p"; exit 1; }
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
    *) echo "unknown case $case"; exit 2 ;;
esac
