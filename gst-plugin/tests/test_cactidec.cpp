// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GstHarness tests of cactidec: test_gst_cactidec CASE (see main()).

#include <cstdio>
#include <cstring>
#include <string>

#include <glib/gstdio.h>
#include <gst/base/gstbasetransform.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include <opencv2/cacti.hpp>
#include <opencv2/cacti/calibration.hpp>

#define CHECK(cond)                                                                                          \
    do {                                                                                                     \
        if (!(cond)) {                                                                                       \
            std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                    \
            return 1;                                                                                        \
        }                                                                                                    \
    } while (0)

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
    GstStructure* s = gst_caps_get_structure(caps, 0);
    gint n = 0, d = 0;
    CHECK(gst_structure_get_fraction(s, "framerate", &n, &d));
    CHECK(n == 300 && d == 1);
    CHECK(g_str_equal(gst_structure_get_string(s, "format"), "GRAY8"));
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
    gint n = 0, d = 0;
    CHECK(gst_structure_get_fraction(gst_caps_get_structure(peer, 0), "framerate", &n, &d));
    CHECK(n == 30 && d == 1);
    gst_caps_unref(peer);
    gst_object_unref(sink);
    gst_object_unref(src);
    gst_harness_teardown(h);
    return 0;
}

// Exactly T buffers per coded frame, with exact PTS, contiguous durations and offsets o·T + k.
static int timestamps()
{
    const int T = 7;
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=7 solver=cls");
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY16_LE,width=32,height=24,framerate=30/1");
    const GstClockTime D = GST_SECOND / 30;
    for (guint64 o = 5; o < 8; ++o) {
        const GstClockTime p = GST_SECOND + (o - 5) * D;
        CHECK(gst_harness_push(h, coded_buffer(32 * 24 * 2, p, D, o)) == GST_FLOW_OK);
        CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
        GstClockTime expected = p;
        for (int k = 0; k < T; ++k) {
            GstBuffer* b = gst_harness_pull(h);
            CHECK(b != NULL);
            CHECK(GST_BUFFER_PTS(b) == p + gst_util_uint64_scale_int(D, k, T));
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
    gint n = 0, d = 0;
    CHECK(gst_structure_get_fraction(gst_caps_get_structure(caps, 0), "framerate", &n, &d));
    CHECK(n == 210 && d == 1);
    gst_caps_unref(caps);
    gst_harness_teardown(h);
    return 0;
}

// Units: with the built-in design (T = 5, every pixel open P = 2 times) a static scene at half the
// peak codes to 2 · 0.5 = 1, the full 8-bit value; the sub-frames come back at half the peak.
static int values()
{
    GstHarness* h = gst_harness_new_parse("cactidec frames-per-exposure=5 solver=cls");
    gst_harness_set_src_caps_str(h, kCaps);
    GstBuffer* in = gst_buffer_new_allocate(NULL, 32 * 24, NULL);
    gst_buffer_memset(in, 0, 255, 32 * 24);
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
        CHECK(mean > 117.5 && mean < 137.5);
        gst_buffer_unmap(b, &map);
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return 0;
}

static std::string error_text(GstBus* bus)
{
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    if (!m)
        return "";
    GError* err = NULL;
    gchar* dbg = NULL;
    gst_message_parse_error(m, &err, &dbg);
    std::string text = std::string(err->message) + " | " + (dbg ? dbg : "");
    std::printf("error: %s\n", text.c_str());
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    return text;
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
    g_object_set(e, "location", path, "frames-per-exposure", 10, "solver", 0, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 4u);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    gint n = 0, d = 0;
    CHECK(gst_structure_get_fraction(gst_caps_get_structure(caps, 0), "framerate", &n, &d));
    CHECK(n == 120 && d == 1);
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
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    CHECK(gst_element_set_state(e, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE);
    const std::string text = error_text(bus);
    CHECK(text.find("/nonexistent/mask.yml") != std::string::npos);
    CHECK(text.find("does not exist") != std::string::npos);
    gst_element_set_state(e, GST_STATE_NULL);
    gst_element_set_bus(e, NULL);
    gst_object_unref(bus);
    gst_object_unref(e);
    return 0;
}

// A mask of another size than the caps is a negotiation error.
static int size_mismatch()
{
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactidec-mask-16x12.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(cv::Size(16, 12), 4, 2, 1).save(path);
    GstElement* e = gst_element_factory_make("cactidec", NULL);
    g_object_set(e, "location", path, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, kCaps);
    CHECK(gst_harness_push(h, coded_buffer(32 * 24, 0, GST_SECOND / 30, 0)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    CHECK(text.find("16x12") != std::string::npos && text.find("32x24") != std::string::npos);
    gst_element_set_bus(h->element, NULL);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    g_remove(path);
    g_free(path);
    return 0;
}

int main(int argc, char** argv)
{
    gst_init(&argc, &argv);
    const std::string which = argc > 1 ? argv[1] : "";
    int rc = 2;
    if (which == "caps-downstream")
        rc = caps_downstream();
    else if (which == "caps-upstream")
        rc = caps_upstream();
    else if (which == "timestamps")
        rc = timestamps();
    else if (which == "values")
        rc = values();
    else if (which == "calibration")
        rc = calibration();
    else if (which == "missing-mask")
        rc = missing_mask();
    else if (which == "size-mismatch")
        rc = size_mismatch();
    else
        std::fprintf(stderr, "unknown case '%s'\n", which.c_str());
    gst_deinit();
    return rc;
}
