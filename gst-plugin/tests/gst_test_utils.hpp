// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// What the GstHarness tests of cactienc and cactidec share.

#ifndef GST_CACTI_TEST_UTILS_HPP
#define GST_CACTI_TEST_UTILS_HPP

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

#define CHECK(cond)                                                                                          \
    do {                                                                                                     \
        if (!(cond)) {                                                                                       \
            std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                    \
            return 1;                                                                                        \
        }                                                                                                    \
    } while (0)

//! The text of the first ERROR message on @p bus ("message | debug"), or "" when there is none.
inline std::string error_text(GstBus* bus)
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

/* Whether @p error is set, is @p code of @p domain, and its message has every one of @p parts
   (printed, so that a failing check shows what was said). */
inline bool gerror_is(const GError* error, GQuark domain, gint code, const std::vector<std::string>& parts)
{
    if (!error)
        return false;
    std::printf("error: %s\n", error->message);
    if (!g_error_matches(error, domain, code))
        return false;
    const std::string message = error->message;
    for (const std::string& part : parts)
        if (message.find(part) == std::string::npos)
            return false;
    return true;
}

//! Whether the first ERROR on @p bus (taken off it) is gerror_is(@p domain, @p code, @p parts).
inline bool bus_error_is(GstBus* bus, GQuark domain, gint code, const std::vector<std::string>& parts)
{
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    if (!m) {
        std::printf("no error on the bus\n");
        return false;
    }
    GError* err = NULL;
    gst_message_parse_error(m, &err, NULL);
    const bool is = gerror_is(err, domain, code, parts);
    g_error_free(err);
    gst_message_unref(m);
    return is;
}

//! gerror_is() for GStreamer's resource errors, what the camera's backends and triggers report.
inline bool resource_error_is(const GError* error, GstResourceError code, const std::vector<std::string>& parts)
{
    return gerror_is(error, GST_RESOURCE_ERROR, code, parts);
}

//! The framerate of the first structure of @p caps as "n/d"; "" when there is none.
inline std::string framerate_of(const GstCaps* caps)
{
    gint n = 0, d = 0;
    if (!caps || gst_caps_is_empty(caps) ||
        !gst_structure_get_fraction(gst_caps_get_structure(caps, 0), "framerate", &n, &d))
        return "";
    return std::to_string(n) + "/" + std::to_string(d);
}

/* Takes @p element, tries to start it (NULL to PAUSED) and returns the error it fails with, or
   "started" when it does not fail. */
inline std::string start_error(GstElement* element)
{
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(element, bus);
    const bool failed = gst_element_set_state(element, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE;
    const std::string text = failed ? error_text(bus) : "started";
    gst_element_set_state(element, GST_STATE_NULL);
    gst_element_set_bus(element, NULL);
    gst_object_unref(bus);
    gst_object_unref(element);
    return text;
}

/* A harness whose element posts to a bus of the test's own, so that the test can read its errors
   and messages. Takes @p harness; detaches the bus and tears the harness down however the test
   returns, a failed CHECK included. */
struct BusHarness
{
    explicit BusHarness(GstHarness* harness) : h(harness), bus(gst_bus_new()) { gst_element_set_bus(h->element, bus); }
    ~BusHarness()
    {
        gst_element_set_bus(h->element, NULL);
        gst_object_unref(bus);
        gst_harness_teardown(h);
    }
    BusHarness(const BusHarness&) = delete;
    BusHarness& operator=(const BusHarness&) = delete;

    GstHarness* const h;
    GstBus* const bus;
};

/* What a downstream element that has a buffer pool of its own does: answers the ALLOCATION query
   that reaches @p pad (a harness's sink pad) with @p pool, for buffers of the queried caps' size,
   two at least and no limit. Holds a reference to the pool; counts the queries it answered. */
struct ProposedPool
{
    explicit ProposedPool(GstPad* pad) : pool(gst_buffer_pool_new())
    {
        gst_pad_add_probe(pad, (GstPadProbeType)(GST_PAD_PROBE_TYPE_QUERY_DOWNSTREAM | GST_PAD_PROBE_TYPE_PUSH),
                          propose, this, NULL);
    }
    ~ProposedPool() { gst_object_unref(pool); }
    ProposedPool(const ProposedPool&) = delete;
    ProposedPool& operator=(const ProposedPool&) = delete;

    static GstPadProbeReturn propose(GstPad*, GstPadProbeInfo* info, gpointer data)
    {
        GstQuery* query = GST_PAD_PROBE_INFO_QUERY(info);
        if (GST_QUERY_TYPE(query) != GST_QUERY_ALLOCATION)
            return GST_PAD_PROBE_OK;
        ProposedPool* self = static_cast<ProposedPool*>(data);
        GstCaps* caps = NULL;
        gst_query_parse_allocation(query, &caps, NULL);
        GstVideoInfo vinfo;
        if (caps && gst_video_info_from_caps(&vinfo, caps)) {
            gst_query_add_allocation_pool(query, self->pool, (guint)GST_VIDEO_INFO_SIZE(&vinfo), 2, 0);
            self->queries++;
        }
        return GST_PAD_PROBE_OK;
    }

    GstBufferPool* const pool;
    int queries = 0;
};

typedef int (*TestCase)();

//! A test program's main(): runs the case that argv[1] names; 2 for an unknown one.
inline int run_case(int argc, char** argv, const std::vector<std::pair<std::string, TestCase>>& cases)
{
    gst_init(&argc, &argv);
    const std::string which = argc > 1 ? argv[1] : "";
    int rc = 2;
    for (const auto& c : cases)
        if (c.first == which)
            rc = c.second();
    if (rc == 2)
        std::fprintf(stderr, "unknown case '%s'\n", which.c_str());
    gst_deinit();
    return rc;
}

//! A gray buffer holding @p image (CV_8U or CV_16U, packed rows of even width).
inline GstBuffer* image_buffer(const cv::Mat& image, GstClockTime pts, GstClockTime duration, guint64 offset)
{
    const gsize size = image.total() * image.elemSize();
    GstBuffer* b = gst_buffer_new_allocate(NULL, size, NULL);
    gst_buffer_fill(b, 0, cv::Mat(image.clone()).data, size);
    GST_BUFFER_PTS(b) = pts;
    GST_BUFFER_DURATION(b) = duration;
    GST_BUFFER_OFFSET(b) = offset;
    return b;
}

//! Whether @p a and @p b hold as many images, each equal to its counterpart pixel for pixel.
inline bool same_frames(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b)
{
    if (a.size() != b.size())
        return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (cv::norm(a[i], b[i], cv::NORM_INF) != 0)
            return false;
    return true;
}

//! The gray image of a buffer of @p rows × @p cols (@p type CV_8U or CV_16U), as a copy.
inline cv::Mat buffer_image(GstBuffer* b, int rows, int cols, int type)
{
    GstMapInfo map;
    gst_buffer_map(b, &map, GST_MAP_READ);
    cv::Mat out = cv::Mat(rows, cols, type, map.data).clone();
    gst_buffer_unmap(b, &map);
    return out;
}

#endif
