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
        grep -q cactidec <<<"$out"
        props=$(gst-inspect-1.0 cactidec)
        for p in location frames-per-exposure solver iterations pnp-nlm; do
            grep -q -- "$p" <<<"$props" || { echo "gst-inspect-1.0 cactidec lacks $p"; exit 1; }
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
    *) echo "unknown case $case"; exit 2 ;;
esac
