// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GstHarness tests of cactidec: test_gst_cactidec CASE (see main()).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <glib/gstdio.h>
#include <gst/video/video.h>
#include <gst/base/gstbasesink.h>
#include <gst/base/gstbasetransform.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include <opencv2/cacti.hpp>
#include <opencv2/cacti/calibration_file.hpp>

#include "gst_test_utils.hpp"
#include "gstcacticapturemeta.h"

static const char* kCaps = "video/x-raw,format=GRAY8,width=32,height=24,framerate=30/1";

static GstBuffer* coded_buffer(gsize size, GstClockTime pts, GstClockTime duration, guint64 offset)
{
    GstBuffer* b = gst_buffer_new_allocate(NULL, size, NULL);
    GstMapInfo map;
    gst_buffer_map(b, &map, GST_MAP_WRITE);
    for (gsize i = 0; i < size; ++i)
        map.data[i] = (guint8)(40 + i % 50);
    gst_buffer_unmap(b, &map);
    GST_BUFFER_PTS(b) = pts;
    GST_BUFFER_DURATION(b) = duration;
    GST_BUFFER_OFFSET(b) = offset;
    return b;
}

// Downstream caps get T times the framerate.
static int caps_downstream()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=10 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    GstBuffer* out = gst_harness_push_and_pull(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0));
    CHECK(out != NULL);
    gst_buffer_unref(out);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(caps != NULL);
    CHECK(framerate_of(caps) == "300/1");
    CHECK(g_str_equal(gst_structure_get_string(gst_caps_get_structure(caps, 0), "format"), "GRAY8"));
    gst_caps_unref(caps);
    gst_harness_teardown(h);
    return 0;
}

// Upstream caps get 1/T of the framerate; 0/1 stays 0/1; ranges and lists map value by value.
static int caps_upstream()
{
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "frames-per-exposure", 10, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    GstPad* sink = gst_element_get_static_pad(h->element, "sink");
    GstPad* src = gst_element_get_static_pad(h->element, "src");
    struct
    {
        const char* downstream;
        const char* expected;
    } cases[] = {
        {"video/x-raw,format=GRAY8,width=32,height=24,framerate=300/1", "framerate=(fraction)30/1"},
        {"video/x-raw,format=GRAY8,width=32,height=24,framerate=0/1", "framerate=(fraction)0/1"},
        {"video/x-raw,format=GRAY8,width=32,height=24,framerate=1001/100", "framerate=(fraction)1001/1000"},
        {"video/x-raw,format=GRAY8,width=32,height=24,framerate=[ 100/1, 300/1 ]",
         "framerate=(fraction)[ 10/1, 30/1 ]"},
        {"video/x-raw,format=GRAY8,width=32,height=24,framerate={ 300/1, 600/1 }",
         "framerate=(fraction){ 30/1, 60/1 }"},
    };
    for (const auto& c : cases) {
        GstCaps* downstream = gst_caps_from_string(c.downstream);
        GstCaps* upstream = gst_pad_query_caps(sink, NULL);
        gst_caps_unref(upstream);
        // Ask the element what its sink side can take for this downstream: transform_caps src→sink.
        GstCaps* result = GST_BASE_TRANSFORM_GET_CLASS(h->element)
                              ->transform_caps(GST_BASE_TRANSFORM(h->element), GST_PAD_SRC, downstream, NULL);
        gchar* text = gst_caps_to_string(result);
        std::printf("%s -> %s\n", c.downstream, text);
        CHECK(std::strstr(text, c.expected) != NULL);
        g_free(text);
        gst_caps_unref(result);
        gst_caps_unref(downstream);
    }
    // Through a real caps query: downstream framerate=300/1 gives upstream 30/1.
    gst_harness_set_sink_caps_str(h, "video/x-raw,format=GRAY8,width=32,height=24,framerate=300/1");
    GstCaps* peer = gst_pad_peer_query_caps(h->srcpad, NULL);
    CHECK(peer != NULL && !gst_caps_is_empty(peer));
    peer = gst_caps_fixate(peer);
    CHECK(framerate_of(peer) == "30/1");
    gst_caps_unref(peer);
    gst_object_unref(sink);
    gst_object_unref(src);
    gst_harness_teardown(h);
    return 0;
}

/* Exactly T buffers per coded frame, with exact PTS, contiguous durations and offsets o·T + k. The
   durations here are not those of T frames at 210/1 (30 ms + 1 ns, not 1/30 s), so sub-frame k
   starts k/T of the way through the coded frame, rounded down to the nanosecond. */
static int timestamps()
{
    const int T = 7;
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=7 solver=cls");
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY16_LE,width=32,height=24,framerate=30/1");
    const GstClockTime D = 30 * GST_MSECOND + 1;
    /* k·30 000 001 / 7 ns, rounded down: a seventh is 4 285 714.43 ns, so 0, 4 285 714, 8 571 428.86,
       12 857 143.29, 17 142 857.71, 21 428 572.14, 25 714 286.57; the last sub-frame ends at D. */
    const GstClockTime start[T + 1] = {0,        4285714,  8571428,  12857143,
                                       17142857, 21428572, 25714286, 30000001};
    for (guint64 o = 5; o < 8; ++o) {
        const GstClockTime p = GST_SECOND + (o - 5) * D;
        CHECK(gst_harness_push(h, coded_buffer(32 * 24 * 2, p, D, o)) == GST_FLOW_OK);
        CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
        GstClockTime expected = p;
        for (int k = 0; k < T; ++k) {
            GstBuffer* b = gst_harness_pull(h);
            CHECK(b != NULL);
            CHECK(GST_BUFFER_PTS(b) == p + start[k]);
            CHECK(GST_BUFFER_DURATION(b) == start[k + 1] - start[k]);
            CHECK(GST_BUFFER_PTS(b) == expected);
            expected += GST_BUFFER_DURATION(b);
            CHECK(GST_BUFFER_OFFSET(b) == o * T + k);
            CHECK(GST_BUFFER_OFFSET_END(b) == o * T + k + 1);
            CHECK(gst_buffer_get_size(b) == 32 * 24 * 2);
            gst_buffer_unref(b);
        }
        CHECK(expected == p + D);
    }
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(framerate_of(caps) == "210/1");
    gst_caps_unref(caps);
    gst_harness_teardown(h);
    return 0;
}

// Units: the coded full scale stands for the largest mask sum, here P = 2 of T = 5 (the built-in
// design), so a coded 128 is a static scene at 128/255 of the peak, and the sub-frames come back
// at 128.
static int values()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=5 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    GstBuffer* in = gst_buffer_new_allocate(NULL, 32 * 24, NULL);
    gst_buffer_memset(in, 0, 128, 32 * 24);
    GST_BUFFER_PTS(in) = 0;
    GST_BUFFER_DURATION(in) = GST_SECOND / 30;
    CHECK(gst_harness_push(h, in) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 5u);
    for (int k = 0; k < 5; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        GstMapInfo map;
        gst_buffer_map(b, &map, GST_MAP_READ);
        double sum = 0;
        for (gsize i = 0; i < map.size; ++i)
            sum += map.data[i];
        const double mean = sum / map.size;
        std::printf("sub-frame %d: mean %.2f\n", k, mean);
        CHECK(mean > 122 && mean < 134);
        gst_buffer_unmap(b, &map);
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return 0;
}

// A mask calibration as location: its masks() are used, and T comes from the file.
static int calibration()
{
    cv::cacti::MaskCalibration c;
    c.sensorSize = cv::Size(32, 24);
    c.frames = 4;
    c.origin = cv::Point(4, 4);
    c.design = cv::cacti::Mask::shiftedNormalized(cv::Size(32 + 12, 24 + 12), 4, 2, 3);
    c.fit.usable = true;
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactidec-calibration.yml", NULL);
    c.save(path);
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "location", path, "frames-per-exposure", 10, NULL);
    gst_util_set_object_arg(G_OBJECT(e), "solver", "cls");
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 4u);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(framerate_of(caps) == "120/1");
    gst_caps_unref(caps);
    gst_harness_teardown(h);
    g_remove(path);
    g_free(path);
    return 0;
}

// A missing mask file fails the state change with a message naming the file.
static int missing_mask()
{
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    CHECK(e != NULL);
    g_object_set(e, "location", "/nonexistent/mask.yml", NULL);
    const std::string text = start_error(e);
    CHECK(text.find("/nonexistent/mask.yml") != std::string::npos);
    CHECK(text.find("does not exist") != std::string::npos);
    return 0;
}

/* A mask of another size than the caps is a negotiation error that gives both sizes, said once
   however often BaseTransform tries the caps. */
static int size_mismatch()
{
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactidec-mask-16x12.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(cv::Size(16, 12), 4, 2, 1).save(path);
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "location", path, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) != GST_FLOW_OK);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, GST_SECOND / 30, GST_SECOND / 30, 1)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    CHECK(text.find("The mask does not fit the video.") == 0);
    CHECK(text.find("16x12") != std::string::npos && text.find("32x24") != std::string::npos);
    // error_text() took the first; there is no second.
    CHECK(error_text(bus).empty());
    g_remove(path);
    g_free(path);
    return 0;
}

// The first cactidec-stats element message on @p bus, or NULL.
static GstStructure* pop_stats(GstBus* bus)
{
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
        const GstStructure* s = gst_message_get_structure(m);
        if (s && gst_structure_has_name(s, "cactidec-stats")) {
            GstStructure* copy = gst_structure_copy(s);
            gst_message_unref(m);
            return copy;
        }
        gst_message_unref(m);
    }
    return NULL;
}

// The latency query adds the element's reconstruction time to upstream's: the time budget before
// the first frame, then the slowest reconstruction so far.
static int latency()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls time-budget=0.05");
    gst_harness_set_src_caps_str(h, kCaps);
    gst_harness_set_upstream_latency(h, 33 * GST_MSECOND);
    GstClockTime before = gst_harness_query_latency(h);
    std::printf("latency before the first frame: %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(before));
    CHECK(before == 33 * GST_MSECOND + 50 * GST_MSECOND);
    gst_harness_teardown(h);

    h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=gaptv post-messages=true");
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, kCaps);
    gst_harness_set_upstream_latency(h, 33 * GST_MSECOND);
    CHECK(gst_harness_query_latency(h) == 33 * GST_MSECOND);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    GstStructure* stats = pop_stats(bus);
    CHECK(stats != NULL);
    guint64 own = 0;
    CHECK(gst_structure_get_uint64(stats, "latency", &own));
    gst_structure_free(stats);
    const GstClockTime after = gst_harness_query_latency(h);
    std::printf("own latency %" GST_TIME_FORMAT ", total %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(own),
                GST_TIME_ARGS(after));
    CHECK(own > 0);
    CHECK(after == 33 * GST_MSECOND + own);
    gst_element_set_bus(h->element, NULL);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    return 0;
}

/* A QoS event that says downstream is late drops the next coded frame whole: no sub-frame, a GAP
   event over its interval, a count in the stats and a QoS message that says which frame went and
   how late it was; the next one on time comes out whole with DISCONT on its first sub-frame. */
static int qos()
{
    const int T = 4;
    const GstClockTime D = GST_SECOND / 30;
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls post-messages=true");
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, D, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    for (int k = 0; k < T; ++k)
        gst_buffer_unref(gst_harness_pull(h));
    while (GstEvent* e = gst_harness_try_pull_event(h))
        gst_event_unref(e);
    // Downstream: the sub-frame due at 1 s was late, so nothing that starts before 1 s is wanted.
    CHECK(gst_harness_push_upstream_event(h, gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 2.0, 0, GST_SECOND)));
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 20 * D, D, 20)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 0u);
    GstEvent* gap = gst_harness_try_pull_event(h);
    CHECK(gap != NULL && GST_EVENT_TYPE(gap) == GST_EVENT_GAP);
    GstClockTime gap_start, gap_duration;
    gst_event_parse_gap(gap, &gap_start, &gap_duration);
    CHECK(gap_start == 20 * D && gap_duration == D);
    gst_event_unref(gap);
    /* The QoS message: the coded frame at 20·D = 666 666 660 ns (running time, stream time and
       timestamp alike in this segment) for D = 33 333 333 ns, 333 333 340 ns before the 1 s that
       downstream wants, at the event's proportion 2; dropped 1 of the 4 buffers processed so far
       (the first coded frame's sub-frames). */
    // Popped first: popping the stats messages takes every other message off the bus too.
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_QOS);
    CHECK(m != NULL);
    CHECK(g_str_has_prefix(GST_MESSAGE_SRC_NAME(m), "cactidec"));
    gboolean live = TRUE;
    guint64 running = 0, stream = 0, timestamp = 0, duration = 0;
    gst_message_parse_qos(m, &live, &running, &stream, &timestamp, &duration);
    gint64 jitter = 0;
    gdouble proportion = 0;
    gint quality = 0;
    gst_message_parse_qos_values(m, &jitter, &proportion, &quality);
    GstFormat format = GST_FORMAT_UNDEFINED;
    guint64 qos_processed = 0, qos_dropped = 0;
    gst_message_parse_qos_stats(m, &format, &qos_processed, &qos_dropped);
    gst_message_unref(m);
    std::printf("QoS message: running time %" G_GUINT64_FORMAT ", jitter %" G_GINT64_FORMAT ", proportion %g, "
                "%s processed %" G_GUINT64_FORMAT " dropped %" G_GUINT64_FORMAT "\n",
                running, jitter, proportion, gst_format_get_name(format), qos_processed, qos_dropped);
    CHECK(!live);
    CHECK(running == 666666660 && stream == 666666660 && timestamp == 666666660 && duration == 33333333);
    CHECK(jitter == 333333340);
    CHECK(proportion == 2.0);
    CHECK(format == GST_FORMAT_BUFFERS && qos_processed == 4 && qos_dropped == 1);
    GstStructure* stats = NULL;
    while (GstStructure* s = pop_stats(bus)) {  // the last one: the drop's
        if (stats)
            gst_structure_free(stats);
        stats = s;
    }
    CHECK(stats != NULL);
    guint64 processed = 0, dropped = 0;
    CHECK(gst_structure_get_uint64(stats, "processed", &processed));
    CHECK(gst_structure_get_uint64(stats, "dropped", &dropped));
    std::printf("processed %" G_GUINT64_FORMAT ", dropped %" G_GUINT64_FORMAT "\n", processed, dropped);
    CHECK(processed == 1 && dropped == 1);
    gst_structure_free(stats);
    /* The next coded frame is on time: offset 40 at 30/1 is frames 160..163 at 120/1, which start at
       n·10⁹/120 ns, rounded down: 1 333 333 333, 1 341 666 666, 1 350 000 000 and 1 358 333 333,
       here counted from the coded frame's 40·D = 1 333 333 320. */
    const GstClockTime pts[T] = {1333333320, 1341666653, 1349999987, 1358333320};
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 40 * D, D, 40)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    for (int k = 0; k < T; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(GST_BUFFER_PTS(b) == pts[k]);
        CHECK(GST_BUFFER_OFFSET(b) == (guint64)(40 * T + k));
        CHECK(GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT) == (k == 0));
        gst_buffer_unref(b);
    }
    return 0;
}

// EOS passes after the last coded frame's sub-frames; a flush mid-stream resets, and the stream
// goes on with exact timestamps.
static int eos_flush()
{
    const int T = 3;
    const GstClockTime D = GST_SECOND / 30;
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=3 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, D, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_push_event(h, gst_event_new_flush_start()));
    CHECK(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    CHECK(gst_harness_push_event(h, gst_event_new_segment(&segment)));
    // The harness keeps what was pushed before the flush; count only what comes after.
    while (GstBuffer* b = gst_harness_try_pull(h))
        gst_buffer_unref(b);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 5 * D, D, 5)) == GST_FLOW_OK);
    CHECK(gst_harness_push_event(h, gst_event_new_eos()));
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    /* D = 33 333 333 ns is not three frames at 90/1 (200 000 000 - 166 666 666 = 33 333 334 ns), so
       the sub-frames split it in thirds of 11 111 111 ns from 5·D = 166 666 665. */
    const GstClockTime pts[T] = {166666665, 177777776, 188888887};
    for (int k = 0; k < T; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(GST_BUFFER_PTS(b) == pts[k]);
        gst_buffer_unref(b);
    }
    gboolean eos = FALSE;
    while (GstEvent* e = gst_harness_try_pull_event(h)) {
        eos = eos || GST_EVENT_TYPE(e) == GST_EVENT_EOS;
        gst_event_unref(e);
    }
    CHECK(eos);
    gst_harness_teardown(h);
    return 0;
}

// New caps mid-stream: the built-in mask is made again for the new size; a file's mask that no
// longer fits is a negotiation error.
static int caps_change()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 4u);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY16_LE,width=48,height=40,framerate=30/1");
    CHECK(gst_harness_push(h, coded_buffer(48 * 40 * 2, GST_SECOND / 30, GST_SECOND / 30, 1)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 8u);
    for (int k = 0; k < 8; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(gst_buffer_get_size(b) == (k < 4 ? 32u * 24u : 48u * 40u * 2u));
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);

    gchar* path = g_build_filename(g_get_tmp_dir(), "cactidec-caps-change-mask.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(cv::Size(32, 24), 4, 2, 1).save(path);
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "location", path, NULL);
    gst_util_set_object_arg(G_OBJECT(e), "solver", "cls");
    h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=48,height=40,framerate=30/1");
    CHECK(gst_harness_push(h, coded_buffer(48 * 40, GST_SECOND / 30, GST_SECOND / 30, 1)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    CHECK(text.find("32x24") != std::string::npos && text.find("48x40") != std::string::npos);
    gst_element_set_bus(h->element, NULL);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    g_remove(path);
    g_free(path);
    return 0;
}

// A file that is not a mask fails the state change with a message naming the file.
static int corrupt_file()
{
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactidec-corrupt.yml", NULL);
    CHECK(g_file_set_contents(path, "%YAML:1.0\n---\nframes: [ 1, 2\n  : : {{\n", -1, NULL));
    gchar* empty = g_build_filename(g_get_tmp_dir(), "cactidec-not-a-mask.yml", NULL);
    CHECK(g_file_set_contents(empty, "%YAML:1.0\n---\nsomething: 1\n", -1, NULL));
    for (const gchar* file : {path, empty}) {
        GstElement* e = gst_element_factory_make("cactidec", NULL);
        g_object_set(e, "location", file, NULL);
        const std::string text = start_error(e);
        CHECK(text.find("Cannot read the mask file") != std::string::npos);
        CHECK(text.find(file) != std::string::npos);
    }
    g_remove(path);
    g_remove(empty);
    g_free(path);
    g_free(empty);
    return 0;
}

// Runs @p launch until EOS or ERROR (at most @p seconds); returns the error text, "" at EOS.
static std::string run_pipeline(const char* launch, int seconds, GstElement** keep = NULL)
{
    GError* err = NULL;
    GstElement* pipeline = gst_parse_launch(launch, &err);
    if (!pipeline || err) {
        std::string text = err ? err->message : "parse failed";
        g_clear_error(&err);
        if (pipeline)
            gst_object_unref(pipeline);
        return "parse: " + text;
    }
    GstBus* bus = gst_element_get_bus(pipeline);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, (GstClockTime)seconds * GST_SECOND,
                                               (GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    std::string text = m ? "" : "timeout";
    if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = NULL;
        gchar* dbg = NULL;
        gst_message_parse_error(m, &e, &dbg);
        text = std::string(e->message) + " | " + (dbg ? dbg : "");
        g_error_free(e);
        g_free(dbg);
    }
    if (m)
        gst_message_unref(m);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(bus);
    if (keep)
        *keep = pipeline;
    else
        gst_object_unref(pipeline);
    return text;
}

// A format cactidec does not take fails negotiation with an error, not a crash or a hang.
static int unsupported_format()
{
    const std::string text = run_pipeline("videotestsrc num-buffers=2 ! video/x-raw,format=RGB,width=32,height=24 ! "
                                          "cactidec ! fakesink",
                                          20);
    std::printf("RGB: %s\n", text.c_str());
    CHECK(!text.empty() && text != "timeout");
    CHECK(text.find("not-negotiated") != std::string::npos || text.find("negotiat") != std::string::npos ||
          text.find("link") != std::string::npos);
    return 0;
}

// How it solves can change while PLAYING: the next coded frame uses the new iterations; a wrong
// solver parameter is an error that names it. A bad parameter at start fails the state change.
static int properties_playing()
{
    GstElement* dec = gst_element_factory_make("cactidec", NULL);
    g_object_set(dec, "frames-per-exposure", 4, "iterations", 3, "post-messages", TRUE, NULL);
    GstHarness* h = gst_harness_new_with_element(dec, "sink", "src");
    gst_object_unref(dec);
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    GstStructure* stats = pop_stats(bus);
    gint iterations = 0;
    CHECK(stats && gst_structure_get_int(stats, "iterations", &iterations));
    gst_structure_free(stats);
    CHECK(iterations == 3);
    g_object_set(h->element, "iterations", 7, "lambda", 0.1, NULL);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, GST_SECOND / 30, GST_SECOND / 30, 1)) == GST_FLOW_OK);
    stats = pop_stats(bus);
    CHECK(stats && gst_structure_get_int(stats, "iterations", &iterations));
    gst_structure_free(stats);
    CHECK(iterations == 7);
    g_object_set(h->element, "parameters", "tv_wieght=0.1", NULL);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 2 * GST_SECOND / 30, GST_SECOND / 30, 2)) == GST_FLOW_ERROR);
    std::string text = error_text(bus);
    CHECK(text.find("tv_wieght") != std::string::npos && text.find("tv_weight") != std::string::npos);

    GstElement* e = gst_element_factory_make("cactidec", NULL);
    gst_util_set_object_arg(G_OBJECT(e), "solver", "omp");
    g_object_set(e, "lambda", 0.5, NULL);
    CHECK(start_error(e).find("lambda does not apply to omp") != std::string::npos);
    // A value of the wrong kind is named, with what is wrong with it.
    for (const auto& bad : {std::make_pair("tv_weight=abc", "tv_weight=abc: not a number"),
                            std::make_pair("tv_weight=nan", "tv_weight=nan: must be finite"),
                            std::make_pair("tv_iterations=2.7", "tv_iterations=2.7: must be an integer")}) {
        e = gst_element_factory_make("cactidec", NULL);
        gst_util_set_object_arg(G_OBJECT(e), "solver", "gaptv");
        g_object_set(e, "parameters", bad.first, NULL);
        text = start_error(e);
        std::printf("parameters=%s: %s\n", bad.first, text.c_str());
        CHECK(text.find(bad.second) != std::string::npos);
    }
    return 0;
}

// Metadata without tags on a coded buffer is on each of its sub-frames.
static int metadata()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    GstBuffer* in = coded_buffer(32 * 24, 0, GST_SECOND / 30, 0);
    GstCaps* reference = gst_caps_from_string("timestamp/x-camera-clock");
    gst_buffer_add_reference_timestamp_meta(in, reference, 123456789, GST_CLOCK_TIME_NONE);
    CHECK(gst_harness_push(h, in) == GST_FLOW_OK);
    for (int k = 0; k < 4; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        GstReferenceTimestampMeta* meta = gst_buffer_get_reference_timestamp_meta(b, reference);
        CHECK(meta != NULL && meta->timestamp == 123456789);
        gst_buffer_unref(b);
    }
    gst_caps_unref(reference);
    gst_harness_teardown(h);
    return 0;
}

/* A live source, a synchronised sink and lateness that does not depend on the machine's speed:
   identity sleeps 100 ms before each sub-frame, so the 10 sub-frames of a coded frame take at least
   1 s to reach the sink while the source delivers a coded frame every 33 ms. The pipeline's latency
   (the source's frame, the sink's 20 ms deadline, the decoder's slowest solve, which the sleeps come
   after) covers none of that, so the sink's QoS events say it is late by most of a second before the
   next coded frame arrives, and at least that one is dropped; how many more, depends on the machine.
   What holds either way: the pipeline runs to EOS; every coded frame comes out whole or is dropped
   whole, with a GAP event and a QoS message; and every sub-frame has the timestamp and offset of its
   place in the 300/1 stream that starts where the source's first frame does. */
struct LiveCheck
{
    guint64 buffers = 0, bad = 0, gaps = 0, coded = 0, bad_coded = 0;
    GstClockTime base = GST_CLOCK_TIME_NONE;  // the PTS of coded frame 0: the running time the source started at
    GstClockTime expected = GST_CLOCK_TIME_NONE;
};

// The live videotestsrc at 30/1 stamps coded frame o at base + o·10⁹/30 ns, rounded down.
static GstPadProbeReturn coded_probe(GstPad*, GstPadProbeInfo* info, gpointer data)
{
    LiveCheck* c = static_cast<LiveCheck*>(data);
    GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
    if (c->coded++ == 0 && GST_BUFFER_OFFSET(b) == 0)
        c->base = GST_BUFFER_PTS(b);
    if (!GST_CLOCK_TIME_IS_VALID(c->base) || GST_BUFFER_PTS(b) != c->base + GST_BUFFER_OFFSET(b) * 100000000 / 3)
        c->bad_coded++;
    return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn live_probe(GstPad*, GstPadProbeInfo* info, gpointer data)
{
    LiveCheck* c = static_cast<LiveCheck*>(data);
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
        if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_GAP)
            c->gaps++;
        return GST_PAD_PROBE_OK;
    }
    GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
    // Sub-frame n is frame n of a 300/1 stream from base: at n·10⁹/300 ns, rounded down, to the next.
    const guint64 n = GST_BUFFER_OFFSET(b);
    const GstClockTime want = c->base + n * 10000000 / 3, next = c->base + (n + 1) * 10000000 / 3;
    const bool contiguous = n % 10 == 0 || GST_BUFFER_PTS(b) == c->expected;
    if (GST_BUFFER_PTS(b) != want || GST_BUFFER_DURATION(b) != next - want || !contiguous) {
        if (c->bad++ < 3)
            std::printf("sub-frame offset %" G_GUINT64_FORMAT ": PTS %" GST_TIME_FORMAT ", expected %" GST_TIME_FORMAT
                        "\n", n, GST_TIME_ARGS(GST_BUFFER_PTS(b)), GST_TIME_ARGS(want));
    }
    c->expected = GST_BUFFER_PTS(b) + GST_BUFFER_DURATION(b);
    c->buffers++;
    return GST_PAD_PROBE_OK;
}

/* Runs @p pipeline to EOS (or an error, or 60 s of silence), recalculating the latency whenever an
   element asks, as gst-launch does, and handing every other message to @p other. Returns whether
   it reached EOS without an error. */
static bool run_live(GstElement* pipeline, const std::function<void(GstMessage*)>& other = nullptr)
{
    GstBus* bus = gst_element_get_bus(pipeline);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    bool eos = false, error = false;
    while (!eos && !error) {
        GstMessage* m = gst_bus_timed_pop(bus, 60 * GST_SECOND);
        if (!m)
            break;
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS)
            eos = true;
        else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR)
            error = true;
        else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_LATENCY)
            gst_bin_recalculate_latency(GST_BIN(pipeline));
        else if (other)
            other(m);
        gst_message_unref(m);
    }
    gst_object_unref(bus);
    return eos && !error;
}

static int live()
{
    const guint64 frames = 30;
    GError* err = NULL;
    GstElement* pipeline = gst_parse_launch(
        "videotestsrc is-live=true num-buffers=30 pattern=ball ! "
        "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
        "cactidec name=dec frames-per-exposure=10 solver=gaptv iterations=2 post-messages=true stats-interval=0 ! "
        "identity sleep-time=100000 ! fakesink name=sink sync=true qos=true",
        &err);
    CHECK(pipeline != NULL && err == NULL);
    LiveCheck check;
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstPad* pad = gst_element_get_static_pad(sink, "sink");
    gst_pad_add_probe(pad, (GstPadProbeType)(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
                      live_probe, &check, NULL);
    gst_object_unref(pad);
    gst_object_unref(sink);
    GstElement* dec = gst_bin_get_by_name(GST_BIN(pipeline), "dec");
    pad = gst_element_get_static_pad(dec, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, coded_probe, &check, NULL);
    gst_object_unref(pad);
    gst_object_unref(dec);
    guint64 dropped = 0, qos_messages = 0, qos_dropped = 0;
    const bool ok = run_live(pipeline, [&](GstMessage* m) {
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_QOS && g_str_equal(GST_MESSAGE_SRC_NAME(m), "dec")) {
            qos_messages++;
            gst_message_parse_qos_stats(m, NULL, NULL, &qos_dropped);
        } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT &&
                   gst_structure_has_name(gst_message_get_structure(m), "cactidec-stats")) {
            gst_structure_get_uint64(gst_message_get_structure(m), "dropped", &dropped);
        }
    });
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(pipeline);
    std::printf("ok %d; %" G_GUINT64_FORMAT " coded frames in, dropped %" G_GUINT64_FORMAT " (%" G_GUINT64_FORMAT
                " QoS messages); %" G_GUINT64_FORMAT " sub-frames, %" G_GUINT64_FORMAT " GAP events, %" G_GUINT64_FORMAT
                " with wrong timestamps\n",
                ok, check.coded, dropped, qos_messages, check.buffers, check.gaps, check.bad);
    CHECK(ok);
    CHECK(check.coded == frames && check.bad_coded == 0);
    CHECK(dropped >= 1);
    CHECK(qos_messages == dropped && qos_dropped == dropped && check.gaps == dropped);
    CHECK(check.buffers == 10 * (frames - dropped));
    CHECK(check.bad == 0);
    return 0;
}

// ---- What the camera's capture meta tells the decoder -------------------------------------------

static const cv::Size kSceneSize(64, 48);

// T frames of a checkered card moving right, one pixel per sub-frame, in 0.1..0.9.
static std::vector<cv::Mat> moving_scene(int frames)
{
    std::vector<cv::Mat> scene;
    for (int t = 0; t < frames; ++t) {
        cv::Mat f(kSceneSize, CV_32F);
        for (int r = 0; r < f.rows; ++r)
            for (int c = 0; c < f.cols; ++c) {
                const int u = c - t;
                const bool card = u >= 12 && u < 36 && r >= 10 && r < 38;
                f.at<float>(r, c) = card ? (((u / 8 + r / 8) % 2) ? 0.9f : 0.5f) : 0.1f;
            }
        scene.push_back(f);
    }
    return scene;
}

/* The coded GRAY16_LE frame of @p scene seen through @p patterns, where sub-frame t is seen through
   patterns[order[t]]: y = sum_t M_order[t] .* x_t, its full scale standing for the largest mask sum
   (doc/gstreamer.md). Written out here, not with cv::cacti::sense, so that the order is the test's. */
static cv::Mat code_scene(const std::vector<cv::Mat>& scene, const std::vector<cv::Mat>& patterns,
                          const std::vector<int>& order, double full_scale)
{
    cv::Mat y = cv::Mat::zeros(kSceneSize, CV_32F), most = cv::Mat::zeros(kSceneSize, CV_32F);
    for (size_t t = 0; t < scene.size(); ++t) {
        y += patterns[order[t]].mul(scene[t]);
        most += patterns[t];
    }
    double peak = 0;
    cv::minMaxLoc(most, NULL, &peak);
    cv::Mat coded;
    y.convertTo(coded, CV_16U, full_scale / peak);
    return coded;
}

static std::vector<int> forward_order(int frames)
{
    std::vector<int> order;
    for (int t = 0; t < frames; ++t)
        order.push_back(t);
    return order;
}

static std::vector<int> reverse_order(int frames)
{
    std::vector<int> order = forward_order(frames);
    std::reverse(order.begin(), order.end());
    return order;
}

/* Decodes @p coded with cactidec location=@p location (GRAY16_LE in and out), with a capture meta
   when @p direction >= 0, and returns the PSNR of its frames against @p scene; -1 on failure. */
static double decode_psnr(const char* location, const cv::Mat& coded, int direction, guint bit_depth,
                          const std::vector<cv::Mat>& scene)
{
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "location", location, NULL);
    gst_util_set_object_arg(G_OBJECT(e), "solver", "gaptv");
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1");
    gst_harness_set_sink_caps_str(h, "video/x-raw,format=GRAY16_LE,width=64,height=48");
    GstBuffer* in = image_buffer(coded, 0, GST_SECOND / 30, 0);
    if (direction >= 0)
        gst_buffer_add_cacti_capture_meta(in, 0, 0, GST_SECOND / 30, bit_depth, (guint)scene.size(),
                                          (GstCactiSweep)direction);
    double psnr = -1;
    if (gst_harness_push(h, in) == GST_FLOW_OK && gst_harness_buffers_in_queue(h) == scene.size()) {
        std::vector<cv::Mat> frames;
        for (size_t k = 0; k < scene.size(); ++k) {
            GstBuffer* b = gst_harness_pull(h);
            cv::Mat f;
            buffer_image(b, 48, 64, CV_16U).convertTo(f, CV_32F, 1.0 / 65535);
            frames.push_back(f);
            gst_buffer_unref(b);
        }
        psnr = cv::cacti::videoPSNR(scene, frames, 1.0);
    }
    gst_harness_teardown(h);
    return psnr;
}

/* A scene of T frames and the mask file it is decoded with (Shifted-Normalized, P = 3), removed
   when the case ends. */
struct SceneAndMask
{
    gchar* path;
    std::vector<cv::Mat> patterns, scene;

    SceneAndMask(const char* file, int frames)
        : path(g_build_filename(g_get_tmp_dir(), file, NULL)), scene(moving_scene(frames))
    {
        const cv::cacti::Mask mask = cv::cacti::Mask::shiftedNormalized(kSceneSize, frames, 3, 11);
        mask.save(path);
        mask.patterns(patterns);
    }
    ~SceneAndMask()
    {
        g_remove(path);
        g_free(path);
    }
    SceneAndMask(const SceneAndMask&) = delete;
    SceneAndMask& operator=(const SceneAndMask&) = delete;
};

/* A back sweep: the frame was coded with the masks in reverse order. Told so by the capture meta,
   the decoder uses them reversed and gets the scene back, frames in time order; decoding the same
   frame with the forward masks is clearly worse. */
static int reverse_sweep()
{
    const int T = 8;
    const SceneAndMask m("cactidec-reverse-sweep.yml", T);
    const cv::Mat back = code_scene(m.scene, m.patterns, reverse_order(T), 65535);
    const double right = decode_psnr(m.path, back, GST_CACTI_SWEEP_REVERSE, 16, m.scene);
    const double wrong = decode_psnr(m.path, back, -1, 16, m.scene);
    // The forward sweep, for scale: the back sweep decodes as well as it does.
    const cv::Mat forth = code_scene(m.scene, m.patterns, forward_order(T), 65535);
    const double forward = decode_psnr(m.path, forth, GST_CACTI_SWEEP_FORWARD, 16, m.scene);
    std::printf("back sweep decoded as such %.2f dB, as a forward one %.2f dB; forward sweep %.2f dB\n", right,
                wrong, forward);
    CHECK(right > 20);
    CHECK(right > wrong + 3);
    CHECK(std::fabs(right - forward) < 1.5);
    return 0;
}

// The meta's bit depth sets the coded frame's full scale: a 12-bit camera in GRAY16_LE.
static int meta_bit_depth()
{
    const int T = 8;
    const SceneAndMask m("cactidec-bit-depth.yml", T);
    const cv::Mat coded12 = code_scene(m.scene, m.patterns, forward_order(T), 4095);
    const double with_meta = decode_psnr(m.path, coded12, GST_CACTI_SWEEP_FORWARD, 12, m.scene);
    // Read as 16-bit, the frames come out 16 times too dark.
    const double without = decode_psnr(m.path, coded12, -1, 0, m.scene);
    std::printf("12-bit coded frame: %.2f dB with its bit depth in the meta, %.2f dB without\n", with_meta,
                without);
    CHECK(with_meta > 20);
    CHECK(without < with_meta - 10);
    return 0;
}

// A camera whose stage sweeps another T than the mask's is a stream error that gives both.
static int meta_frames_mismatch()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=8 solver=cls");
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    GstBuffer* in = coded_buffer(32 * 24, 0, GST_SECOND / 30, 0);
    gst_buffer_add_cacti_capture_meta(in, 0, 0, GST_SECOND / 30, 8, 6, GST_CACTI_SWEEP_FORWARD);
    CHECK(gst_harness_push(h, in) == GST_FLOW_ERROR);
    const std::string text = error_text(bus);
    CHECK(text.find("sweeps 6 positions, the mask has 8") != std::string::npos);
    return 0;
}

/* A calibration that holds measured masks decodes with them, as cacti_reconstruct --calibration
   does: a frame coded through the measured masks comes back from the file, and not from the same
   file without them (the masks its fit predicts). */
static int calibration_measured()
{
    const int T = 8;
    cv::cacti::MaskCalibration c;
    c.sensorSize = kSceneSize;
    c.frames = T;
    c.origin = cv::Point(4, 4);
    c.design = cv::cacti::Mask::shiftedNormalized(cv::Size(64 + 12, 48 + 12), T, 3, 3);
    c.fit.usable = true;
    c.measured = cv::cacti::Mask::slmNormalized(kSceneSize, T, 3, 21);
    gchar* with = g_build_filename(g_get_tmp_dir(), "cactidec-calibration-measured.yml", NULL);
    gchar* without = g_build_filename(g_get_tmp_dir(), "cactidec-calibration-predicted.yml", NULL);
    c.save(with);
    std::vector<cv::Mat> measured;
    c.measured.patterns(measured);
    c.measured = cv::cacti::Mask();
    c.save(without);
    const std::vector<cv::Mat> scene = moving_scene(T);
    const cv::Mat coded = code_scene(scene, measured, forward_order(T), 65535);
    const double psnr_measured = decode_psnr(with, coded, -1, 0, scene);
    const double psnr_predicted = decode_psnr(without, coded, -1, 0, scene);
    std::printf("decoded with the measured masks %.2f dB, with the predicted ones %.2f dB\n", psnr_measured,
                psnr_predicted);
    CHECK(psnr_measured > 20);
    CHECK(psnr_measured > psnr_predicted + 3);
    g_remove(with);
    g_remove(without);
    g_free(with);
    g_free(without);
    return 0;
}

// ---- Live behaviour: renegotiation, flags, latency, stopping, bad settings ----------------------

// A harness around the one element @p description makes, not around a bin, so that its properties can be set.
static GstHarness* element_harness(const char* description)
{
    GstElement* e = gst_parse_launch(description, NULL);
    if (!e)
        return NULL;
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    return h;
}

/* READY-only properties keep their value as of start() until the next READY, also through a
   renegotiation: frames-per-exposure 10 → 5 and input-bit-depth 0 → 12 while PLAYING, then new
   caps. Read again, the first would give 5 sub-frames at 150/1, the second a negotiation error
   on GRAY8 (12 bits do not fit it). */
static int ready_latched()
{
    GstHarness* h = element_harness("cactidec frames-per-exposure=10 solver=cls");
    CHECK(h != NULL);
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 10u);
    g_object_set(h->element, "frames-per-exposure", 5, "input-bit-depth", 12, NULL);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY16_LE,width=32,height=24,framerate=30/1");
    CHECK(gst_harness_push(h, coded_buffer(32 * 24 * 2, GST_SECOND / 30, GST_SECOND / 30, 1)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 20u);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(framerate_of(caps) == "300/1");
    gst_caps_unref(caps);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=48,height=40,framerate=30/1");
    CHECK(gst_harness_push(h, coded_buffer(48 * 40, 2 * GST_SECOND / 30, GST_SECOND / 30, 2)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 30u);
    CHECK(error_text(bus).empty());
    caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(framerate_of(caps) == "300/1");
    gst_caps_unref(caps);
    // The property reads back as set: the next start uses it.
    gint frames = 0;
    g_object_get(h->element, "frames-per-exposure", &frames, NULL);
    CHECK(frames == 5);
    return 0;
}

/* cactienc ! cactidec on frames stamped as videotestsrc stamps them at 300/1 (frame n at
   n·GST_SECOND/300, truncated, offset n): every one of 100 sub-frames has its original frame's PTS
   and offset, and the durations are contiguous. p + D·k/T put 42 of them 1 ns early. */
static int timestamps_exact()
{
    const int T = 10, N = 100;
    GstHarness* h =
        gst_harness_new_parse("cactienc frames-per-exposure=10 ! cactidec frames-per-exposure=10 solver=cls");
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=32,height=24,framerate=300/1");
    std::vector<GstClockTime> original;
    for (int n = 0; n < N; ++n) {
        const GstClockTime pts = gst_util_uint64_scale(n, GST_SECOND, 300);
        const GstClockTime end = gst_util_uint64_scale(n + 1, GST_SECOND, 300);
        original.push_back(pts);
        CHECK(gst_harness_push(h, coded_buffer(32 * 24, pts, end - pts, n)) == GST_FLOW_OK);
    }
    CHECK(gst_harness_buffers_in_queue(h) == (guint)N);
    int equal = 0, old_rule_equal = 0;
    for (int n = 0; n < N; ++n) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(b != NULL);
        const int first = n - n % T;
        const GstClockTime p = original[first], D = gst_util_uint64_scale(first + T, GST_SECOND, 300) - p;
        if (p + gst_util_uint64_scale_int(D, n % T, T) == original[n])
            old_rule_equal++;
        if (GST_BUFFER_PTS(b) == original[n])
            equal++;
        else
            std::printf("sub-frame %d: PTS %" G_GUINT64_FORMAT ", original %" G_GUINT64_FORMAT "\n", n,
                        (guint64)GST_BUFFER_PTS(b), (guint64)original[n]);
        CHECK(GST_BUFFER_OFFSET(b) == (guint64)n);
        CHECK(GST_BUFFER_PTS(b) + GST_BUFFER_DURATION(b) == gst_util_uint64_scale(n + 1, GST_SECOND, 300));
        gst_buffer_unref(b);
    }
    std::printf("%d of %d sub-frames at the original PTS (by p + D·k/T: %d)\n", equal, N, old_rule_equal);
    CHECK(old_rule_equal == N - 42);
    CHECK(equal == N);
    gst_harness_teardown(h);
    return 0;
}

/* Without a duration: at a known rate the offset gives every sub-frame its PTS and duration; at a
   variable rate (0/1) nothing says when the sub-frames after the first are, so only sub-frame 0
   has a PTS (that of the coded buffer) and none has a duration. */
static int timestamps_no_duration()
{
    const int T = 4;
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    /* Offset 7 is frames 28..31 at 120/1, which start at n·10⁹/120 ns rounded down: 233 333 333,
       241 666 666, 250 000 000 and 258 333 333; frame 32 at 266 666 666. */
    const GstClockTime start[T + 1] = {233333333, 241666666, 250000000, 258333333, 266666666};
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, start[0], GST_CLOCK_TIME_NONE, 7)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    for (int k = 0; k < T; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(GST_BUFFER_PTS(b) == start[k]);
        CHECK(GST_BUFFER_DURATION(b) == start[k + 1] - start[k]);
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);

    h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls");
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=32,height=24,framerate=0/1");
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, GST_SECOND, GST_CLOCK_TIME_NONE, 7)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    for (int k = 0; k < T; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(GST_BUFFER_PTS(b) == (k == 0 ? GST_SECOND : GST_CLOCK_TIME_NONE));
        CHECK(GST_BUFFER_DURATION(b) == GST_CLOCK_TIME_NONE);
        CHECK(GST_BUFFER_OFFSET(b) == (guint64)(7 * T + k));
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return 0;
}

// A coded buffer smaller than its caps is a STREAM error that gives both sizes.
static int short_buffer()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls");
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(100, 0, GST_SECOND / 30, 0)) == GST_FLOW_ERROR);
    CHECK(bus_error_is(bus, GST_STREAM_ERROR, GST_STREAM_ERROR_FORMAT, {"The coded buffer has 100 bytes, the caps need 768."}));
    return 0;
}

/* A negative lambda other than -1 (the default's "keep") is a LIBRARY SETTINGS error naming it: at
   start, and when set while PLAYING, on the next coded frame. */
static int lambda_negative()
{
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "lambda", -0.5, NULL);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    CHECK(gst_element_set_state(e, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE);
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    CHECK(m != NULL);
    GError* err = NULL;
    gchar* dbg = NULL;
    gst_message_parse_error(m, &err, &dbg);
    std::printf("debug: %s\n", dbg ? dbg : "(none)");
    const bool ok = gerror_is(err, GST_LIBRARY_ERROR, GST_LIBRARY_ERROR_SETTINGS,
                              {"Cannot set up the gaptv solver."}) &&
                    dbg && std::strstr(dbg, "lambda=-0.5 is negative") != NULL;
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    gst_element_set_state(e, GST_STATE_NULL);
    gst_element_set_bus(e, NULL);
    gst_object_unref(bus);
    gst_object_unref(e);
    CHECK(ok);

    GstHarness* h = element_harness("cactidec frames-per-exposure=4 solver=cls lambda=-1");
    CHECK(h != NULL);
    bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    g_object_set(h->element, "lambda", -0.25, NULL);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, GST_SECOND / 30, GST_SECOND / 30, 1)) == GST_FLOW_ERROR);
    const std::string text = error_text(bus);
    CHECK(text.find("lambda=-0.25 is negative") != std::string::npos);
    gst_element_set_bus(h->element, NULL);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    return 0;
}

// A cactidec of T = 4 with @p solver at 3 iterations, for the caller to set up further.
static GstElement* small_decoder(const std::string& solver)
{
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "frames-per-exposure", 4, "iterations", 3, NULL);
    gst_util_set_object_arg(G_OBJECT(e), "solver", solver.c_str());
    return e;
}

// The sub-frames of one coded frame (kCaps) through @p e, which it takes; none when the push fails.
static std::vector<cv::Mat> decode_one(GstElement* e)
{
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    gst_harness_set_src_caps_str(h, kCaps);
    std::vector<cv::Mat> out;
    if (gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK)
        while (GstBuffer* b = gst_harness_try_pull(h)) {
            out.push_back(buffer_image(b, 24, 32, CV_8U));
            gst_buffer_unref(b);
        }
    gst_harness_teardown(h);
    return out;
}

/* lambda for every solver the library knows. Where the library names a weight key, lambda=0.1
   decodes exactly as parameters=KEY=0.1 does, and not as the default weight does (no solver's
   default is 0.1): the weight reached the solver. Where it names none, the element does not start,
   with an error that names the solver and says lambda does not apply. */
static int lambda_each_solver()
{
    for (const cv::String& name : cv::cacti::Solver::names()) {
        const std::string key = cv::cacti::Solver::create(name)->getWeightKey();
        std::printf("%s: weight key '%s'\n", name.c_str(), key.c_str());
        GstElement* e = small_decoder(name);
        g_object_set(e, "lambda", 0.1, NULL);
        if (key.empty()) {
            const std::string text = start_error(e);
            CHECK(text.find("Cannot set up the " + name + " solver.") != std::string::npos);
            CHECK(text.find("lambda does not apply to " + name) != std::string::npos);
            continue;
        }
        const std::vector<cv::Mat> by_lambda = decode_one(e);
        e = small_decoder(name);
        g_object_set(e, "parameters", (key + "=0.1").c_str(), NULL);
        const std::vector<cv::Mat> by_key = decode_one(e);
        const std::vector<cv::Mat> by_default = decode_one(small_decoder(name));
        CHECK(by_lambda.size() == 4 && by_key.size() == 4 && by_default.size() == 4);
        CHECK(same_frames(by_lambda, by_key));
        CHECK(!same_frames(by_lambda, by_default));
    }
    return 0;
}

/* Two coded frames through @p h: appends their sub-frames to @p frames and checks that each comes
   from @p pool, or with @p pool NULL from a GstVideoBufferPool. */
/* pnp-dnn: refused at start without its network, named in the error; with one (a test network, the
   3×3 mean of each frame) it decodes, and the network's output reaches the frames: they differ
   from those of the same solver whose iterations are all TV, which never calls the network. */
static int network()
{
    const std::string text = start_error(small_decoder("pnp-dnn"));
    CHECK(text.find("Cannot set up the pnp-dnn solver.") != std::string::npos);
    CHECK(text.find("pnp-dnn needs denoiser.model") != std::string::npos);
    const std::string model = std::string(CACTI_TEST_MODELS) + "/box_mean.onnx";
    auto decode = [&](int tvIterations) {
        GstElement* e = small_decoder("pnp-dnn");
        g_object_set(e, "parameters",
                     ("denoiser.model=" + model + ", tv_iterations=" + std::to_string(tvIterations)).c_str(), NULL);
        return decode_one(e);
    };
    const std::vector<cv::Mat> withNetwork = decode(1), tvOnly = decode(3);
    CHECK(withNetwork.size() == 4 && tvOnly.size() == 4);
    double difference = 0;
    for (int t = 0; t < 4; ++t) {
        CHECK(withNetwork[t].size() == cv::Size(32, 24));
        difference = std::max(difference, cv::norm(withNetwork[t], tvOnly[t], cv::NORM_INF));
    }
    std::printf("largest difference from TV only: %g\n", difference);
    CHECK(difference > 0);
    return 0;
}

static int decode_two_from(GstHarness* h, GstBufferPool* pool, std::vector<cv::Mat>& frames)
{
    const GstClockTime D = GST_SECOND / 30;
    gst_harness_set_src_caps_str(h, kCaps);
    for (guint64 o = 0; o < 2; ++o) {
        CHECK(gst_harness_push(h, coded_buffer(32 * 24, o * D, D, o)) == GST_FLOW_OK);
        CHECK(gst_harness_buffers_in_queue(h) == 4u);
        for (int k = 0; k < 4; ++k) {
            GstBuffer* b = gst_harness_pull(h);
            CHECK(pool ? b->pool == pool : b->pool != NULL && GST_IS_VIDEO_BUFFER_POOL(b->pool));
            frames.push_back(buffer_image(b, 24, 32, CV_8U));
            gst_buffer_unref(b);
        }
    }
    return 0;
}

/* A pool that downstream proposes in the ALLOCATION query is where the sub-frames go: every output
   buffer of two coded frames comes from it, and holds what the element's own pool gets. */
static int pool_downstream()
{
    const char* launch = "cactidec frames-per-exposure=4 solver=cls iterations=2";
    std::vector<cv::Mat> proposed_frames, own_frames;
    GstHarness* h = gst_harness_new_parse(launch);
    {
        ProposedPool proposed(h->sinkpad);
        CHECK(decode_two_from(h, proposed.pool, proposed_frames) == 0);
        std::printf("%d allocation queries answered with the proposed pool\n", proposed.queries);
        CHECK(proposed.queries >= 1);
        gst_harness_teardown(h);
    }
    h = gst_harness_new_parse(launch);
    CHECK(decode_two_from(h, NULL, own_frames) == 0);
    gst_harness_teardown(h);
    CHECK(same_frames(proposed_frames, own_frames));
    return 0;
}

/* Without a pool from downstream, the element makes a GstVideoBufferPool of its own and its buffers
   come back to it: the sub-frames of the second coded frame are the very buffers of the first
   (marked with qdata, which a pool keeps and a new buffer does not have), not new ones. */
static int pool_own()
{
    const GstClockTime D = GST_SECOND / 30;
    const GQuark seen = g_quark_from_static_string("cactidec-test-seen");
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls iterations=2");
    gst_harness_set_src_caps_str(h, kCaps);
    GstBufferPool* pool = NULL;
    for (guint64 o = 0; o < 3; ++o) {
        CHECK(gst_harness_push(h, coded_buffer(32 * 24, o * D, D, o)) == GST_FLOW_OK);
        CHECK(gst_harness_buffers_in_queue(h) == 4u);
        for (int k = 0; k < 4; ++k) {
            GstBuffer* b = gst_harness_pull(h);
            CHECK(b->pool != NULL && GST_IS_VIDEO_BUFFER_POOL(b->pool));
            if (!pool)
                pool = b->pool;
            CHECK(b->pool == pool);
            const bool marked = gst_mini_object_get_qdata(GST_MINI_OBJECT(b), seen) != NULL;
            CHECK(marked == (o > 0));
            gst_mini_object_set_qdata(GST_MINI_OBJECT(b), seen, GINT_TO_POINTER(1), NULL);
            gst_buffer_unref(b);
        }
    }
    gst_harness_teardown(h);
    return 0;
}

// Before any iteration has run (here: the first coded frame dropped by QoS) the stats' residual is -1.
static int residual_none()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=4 solver=cls post-messages=true");
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push_upstream_event(h, gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 2.0, 0, GST_SECOND)));
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 0u);
    GstStructure* stats = pop_stats(bus);
    CHECK(stats != NULL);
    gint iterations = -5;
    gdouble residual = 0;
    guint64 dropped = 0;
    CHECK(gst_structure_get_uint64(stats, "dropped", &dropped) && dropped == 1);
    CHECK(gst_structure_get_int(stats, "iterations", &iterations) && iterations == 0);
    CHECK(gst_structure_get_double(stats, "residual", &residual));
    std::printf("residual before any iteration: %g\n", residual);
    CHECK(residual == -1.0);
    gst_structure_free(stats);
    // After a solve it is the solver's, in 0..1.
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 40 * GST_SECOND, GST_SECOND / 30, 1200)) == GST_FLOW_OK);
    stats = pop_stats(bus);
    CHECK(stats != NULL && gst_structure_get_double(stats, "residual", &residual));
    std::printf("residual after a solve: %g\n", residual);
    CHECK(residual >= 0 && residual <= 1);
    gst_structure_free(stats);
    return 0;
}

struct SlowPush
{
    GstHarness* h;
    GstBuffer* buffer;
    GstFlowReturn ret;
    gint arrived;  // the coded buffer reached cactidec's chain: its solve starts now
};

static GstPadProbeReturn arrived_probe(GstPad*, GstPadProbeInfo*, gpointer data)
{
    g_atomic_int_set(&static_cast<SlowPush*>(data)->arrived, 1);
    return GST_PAD_PROBE_OK;
}

static gpointer slow_push(gpointer data)
{
    SlowPush* p = static_cast<SlowPush*>(data);
    p->ret = gst_harness_push(p->h, p->buffer);
    return NULL;
}

/* Pushes a coded frame in another thread and, once its solve has begun, runs @p interrupt; returns
   the seconds from the interrupt to the push's return, or a negative value when the buffer never
   arrived. */
static double interrupted_solve(GstHarness* h, GstClockTime pts, guint64 offset,
                                void (*interrupt)(GstHarness*), GstFlowReturn* ret)
{
    SlowPush p = {h, coded_buffer(320 * 240, pts, GST_SECOND / 30, offset), GST_FLOW_OK, 0};
    GstPad* sink = gst_element_get_static_pad(h->element, "sink");
    const gulong probe = gst_pad_add_probe(sink, GST_PAD_PROBE_TYPE_BUFFER, arrived_probe, &p, NULL);
    GThread* thread = g_thread_new("slow-push", slow_push, &p);
    for (int i = 0; i < 1000 && !g_atomic_int_get(&p.arrived); ++i)
        g_usleep(10 * 1000);
    const bool arrived = g_atomic_int_get(&p.arrived);
    // Well into the solve, past its set-up.
    g_usleep(300 * 1000);
    const gint64 t0 = g_get_monotonic_time();
    interrupt(h);
    g_thread_join(thread);
    const double seconds = (g_get_monotonic_time() - t0) / 1e6;
    gst_pad_remove_probe(sink, probe);
    gst_object_unref(sink);
    *ret = p.ret;
    return arrived ? seconds : -1;
}

static void flush_start(GstHarness* h)
{
    gst_harness_push_event(h, gst_event_new_flush_start());
}

static void set_null(GstHarness* h)
{
    gst_element_set_state(h->element, GST_STATE_NULL);
}

/* A FLUSH_START and a state change to NULL stop the solve in flight at its next iteration. The
   solve here (GAP-TV, 10^8 iterations at 320×240, T = 10) would run for hours; only an
   interruption returns within 5 s. Nothing of the cut-short frame comes out. */
static int stop_interrupts()
{
    GstHarness* h = element_harness("cactidec frames-per-exposure=10 solver=gaptv iterations=100000000");
    CHECK(h != NULL);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1");
    GstFlowReturn ret = GST_FLOW_OK;
    double seconds = interrupted_solve(h, 0, 0, flush_start, &ret);
    std::printf("FLUSH_START: the push returned %s after %.3f s\n", gst_flow_get_name(ret), seconds);
    CHECK(seconds >= 0 && seconds < 5);
    CHECK(ret == GST_FLOW_FLUSHING);
    CHECK(gst_harness_buffers_in_queue(h) == 0u);
    CHECK(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    CHECK(gst_harness_push_event(h, gst_event_new_segment(&segment)));

    const gint64 t0 = g_get_monotonic_time();
    seconds = interrupted_solve(h, GST_SECOND, 30, set_null, &ret);
    std::printf("NULL: the state change and the push returned %s after %.3f s (%.3f s in all)\n",
                gst_flow_get_name(ret), seconds, (g_get_monotonic_time() - t0) / 1e6);
    CHECK(seconds >= 0 && seconds < 5);
    CHECK(ret == GST_FLOW_FLUSHING);
    CHECK(gst_harness_buffers_in_queue(h) == 0u);
    gst_harness_teardown(h);
    return 0;
}

// ---- Live: the reported latency against measured lateness, and a prompt NULL -------------------

/* What the sink sees of each sub-frame: when it arrives (clock time − base time) against its
   running time, and the latency the pipeline had configured on the sink at that moment. */
struct ArrivalLog
{
    GstElement* sink = NULL;
    std::vector<GstClockTimeDiff> lateness;  // arrival − running time
    std::vector<GstClockTime> latency;       // the sink's configured latency when it arrived
};

static GstPadProbeReturn arrival_probe(GstPad* pad, GstPadProbeInfo* info, gpointer data)
{
    ArrivalLog* log = static_cast<ArrivalLog*>(data);
    GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
    GstClock* clock = gst_element_get_clock(log->sink);
    GstEvent* event = gst_pad_get_sticky_event(pad, GST_EVENT_SEGMENT, 0);
    if (!clock || !event || !GST_BUFFER_PTS_IS_VALID(b)) {
        if (clock)
            gst_object_unref(clock);
        if (event)
            gst_event_unref(event);
        return GST_PAD_PROBE_OK;
    }
    const GstSegment* segment;
    gst_event_parse_segment(event, &segment);
    const GstClockTime running = gst_segment_to_running_time(segment, GST_FORMAT_TIME, GST_BUFFER_PTS(b));
    const GstClockTime now = gst_clock_get_time(clock) - gst_element_get_base_time(log->sink);
    log->lateness.push_back(GST_CLOCK_DIFF(running, now));
    log->latency.push_back(gst_base_sink_get_latency(GST_BASE_SINK(log->sink)));
    gst_event_unref(event);
    gst_object_unref(clock);
    return GST_PAD_PROBE_OK;
}

/* A live 160×120 source at 100/1 through cactienc and cactidec (GAP-TV, 20 ms budget) into a
   synchronised, QoS-enabled sink. A sync sink shows a sub-frame on time when it arrives no later
   than its running time plus the pipeline's latency, so the latency the elements report has to
   cover what their processing really costs: at least 90 % of the 300 sub-frames must arrive
   within it. The sink's processing-deadline (20 ms by default, added to the latency) is 0 here, so
   that it does not cover for what the elements leave out: without the encoder's T − 1 held frames
   in the latency, 54 of 300 were on time; without the decoder's solve, 240. The rate leaves the
   coded-frame period (100 ms) well above the work, so that a loaded machine (measured: the
   sanitizer build with two busy loops beside it, 296 to 300) still keeps up; the 10 % left over
   is for a stall of the shared host, which once made two exposures late in a sanitizer run
   (282 of 300, the worst 29 ms past a latency of 179 ms). With no tolerance and no iteration
   limit the solve runs to its budget, longer than the source's own frame of latency, which would
   otherwise hide a missing one (a solve that stops by its tolerance at this size takes a few
   milliseconds: with the decoder's latency left out, 299 of 300 were then on time; with the
   solve at its budget, 240).
   The queue after the decoder is what doc/gstreamer.md tells a live user to put there: without it
   the sink holds the streaming thread until the last sub-frame's time, and the next solve starts
   only then, however much latency is reported. */
static int live_latency()
{
    const int frames = 300;
    GError* err = NULL;
    GstElement* pipeline = gst_parse_launch(
        "videotestsrc is-live=true num-buffers=300 pattern=ball ! "
        "video/x-raw,format=GRAY8,width=160,height=120,framerate=100/1 ! "
        "cactienc frames-per-exposure=10 ! "
        "cactidec frames-per-exposure=10 solver=gaptv time-budget=0.02 iterations=1000000 parameters=stop.tolerance=0 ! "
        "queue max-size-buffers=20 max-size-bytes=0 max-size-time=0 ! "
        "fakesink name=sink sync=true qos=true processing-deadline=0",
        &err);
    CHECK(pipeline != NULL && err == NULL);
    ArrivalLog log;
    log.sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstPad* pad = gst_element_get_static_pad(log.sink, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, arrival_probe, &log, NULL);
    gst_object_unref(pad);
    const bool ok = run_live(pipeline);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(log.sink);
    gst_object_unref(pipeline);
    CHECK(ok);

    /* Against the latency the sink had at the end: what the elements reported, after every LATENCY
       message they posted. Counting against the latency at each arrival also charges the
       exposure whose slower solve raised it, which on a loaded machine is a few exposures more. */
    CHECK(!log.latency.empty() && log.latency.back() > 0);
    const GstClockTimeDiff latency = (GstClockTimeDiff)log.latency.back();
    int on_time = 0, on_time_then = 0;
    GstClockTimeDiff worst = G_MININT64;
    for (size_t i = 0; i < log.lateness.size(); ++i) {
        on_time += log.lateness[i] <= latency;
        on_time_then += log.latency[i] > 0 && log.lateness[i] <= (GstClockTimeDiff)log.latency[i];
        worst = std::max(worst, log.lateness[i]);
    }
    std::printf("%zu of %d sub-frames arrived; %d within the latency reported at the end (%.1f ms), %d within the "
                "latency in effect when they arrived; worst lateness %.1f ms\n",
                log.lateness.size(), frames, on_time, latency / 1e6, on_time_then, worst / 1e6);
    CHECK(on_time * 100 >= frames * 90);
    return 0;
}

/* A state change to NULL while cactidec runs a pnp-nlm solve in a live pipeline returns within
   0.3 s, or within three of the solve's iterations where one iteration is slower than that here.
   The iteration is timed with the library, on the same frame size, in the same run. The solve
   asked for (1000 iterations) would take minutes: only an interruption returns within the bound. */
static gint nlm_arrived;

static GstPadProbeReturn solve_started(GstPad*, GstPadProbeInfo*, gpointer)
{
    g_atomic_int_set(&nlm_arrived, 1);
    return GST_PAD_PROBE_OK;
}

static double nlm_iteration_seconds(cv::Size size, int T)
{
    cv::RNG rng(5);
    cv::Mat coded(size, CV_32F);
    rng.fill(coded, cv::RNG::UNIFORM, 0.0, 255.0 * T / 2);
    const cv::cacti::Mask mask = cv::cacti::Mask::shiftedNormalized(size, T, 4, 7);
    cv::Ptr<cv::cacti::Solver> solver = cv::cacti::Solver::create("pnp-nlm");
    cv::cacti::setSolverParameters(*solver, "tv_iterations=0,stop.max_iterations=3");
    std::vector<cv::Mat> frames;
    const gint64 t0 = g_get_monotonic_time();
    solver->reconstruct(coded, mask, frames);
    return (g_get_monotonic_time() - t0) / 1e6 / 3;
}

static int live_stop()
{
    GError* err = NULL;
    GstElement* pipeline = gst_parse_launch(
        "videotestsrc is-live=true pattern=ball ! "
        "video/x-raw,format=GRAY8,width=160,height=120,framerate=300/1 ! "
        "cactienc frames-per-exposure=10 ! "
        "cactidec name=dec frames-per-exposure=10 solver=pnp-nlm iterations=1000 parameters=tv_iterations=0 ! "
        "fakesink sync=true qos=true",
        &err);
    CHECK(pipeline != NULL && err == NULL);
    GstElement* dec = gst_bin_get_by_name(GST_BIN(pipeline), "dec");
    GstPad* pad = gst_element_get_static_pad(dec, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, solve_started, NULL, NULL);
    gst_object_unref(pad);
    gst_object_unref(dec);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    for (int i = 0; i < 2000 && !g_atomic_int_get(&nlm_arrived); ++i)
        g_usleep(10 * 1000);
    CHECK(g_atomic_int_get(&nlm_arrived));
    // Well into the solve: past its set-up, a few denoiser iterations in.
    g_usleep(300 * 1000);
    const gint64 t0 = g_get_monotonic_time();
    const GstStateChangeReturn ret = gst_element_set_state(pipeline, GST_STATE_NULL);
    const double seconds = (g_get_monotonic_time() - t0) / 1e6;
    gst_object_unref(pipeline);
    const double iteration = nlm_iteration_seconds(cv::Size(160, 120), 10);
    const double bound = std::max(0.3, 3 * iteration);
    std::printf("NULL during the solve returned %s after %.3f s; one pnp-nlm iteration takes %.3f s here; "
                "bound %.3f s\n",
                gst_element_state_change_return_get_name(ret), seconds, iteration, bound);
    CHECK(ret == GST_STATE_CHANGE_SUCCESS);
    CHECK(seconds < bound);
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {{"caps-downstream", caps_downstream},
                     {"caps-upstream", caps_upstream},
                     {"timestamps", timestamps},
                     {"values", values},
                     {"calibration", calibration},
                     {"missing-mask", missing_mask},
                     {"size-mismatch", size_mismatch},
                     {"latency", latency},
                     {"qos", qos},
                     {"eos-flush", eos_flush},
                     {"caps-change", caps_change},
                     {"corrupt-file", corrupt_file},
                     {"unsupported-format", unsupported_format},
                     {"properties-playing", properties_playing},
                     {"metadata", metadata},
                     {"live", live},
                     {"reverse-sweep", reverse_sweep},
                     {"meta-bit-depth", meta_bit_depth},
                     {"meta-frames-mismatch", meta_frames_mismatch},
                     {"calibration-measured", calibration_measured},
                     {"ready-latched", ready_latched},
                     {"timestamps-exact", timestamps_exact},
                     {"timestamps-no-duration", timestamps_no_duration},
                     {"short-buffer", short_buffer},
                     {"lambda-negative", lambda_negative},
                     {"lambda-each-solver", lambda_each_solver},
                     {"network", network},
                     {"pool-downstream", pool_downstream},
                     {"pool-own", pool_own},
                     {"residual-none", residual_none},
                     {"stop-interrupts", stop_interrupts},
                     {"live-latency", live_latency},
                     {"live-stop", live_stop}});
}
