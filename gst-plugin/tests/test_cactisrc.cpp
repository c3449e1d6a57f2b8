// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// cactisrc and cacticamera against Aravis's fake GigE Vision camera, a real protocol peer on
// 127.0.0.1, and cactisrc's GPIO path against a fake line: test_gst_cactisrc CASE (see main()).
// As root the program must run without CAP_NET_RAW (run_without_net_raw.sh), or Aravis's packet
// socket receives nothing on the loopback interface.

#include <arv.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <glib/gstdio.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include <opencv2/cacti/mask.hpp>

#include "fake_gpio.hpp"
#include "fake_gv_camera.hpp"
#include "gst_test_utils.hpp"
#include "gstcactiaravis.h"
#include "gstcacticapturemeta.h"

// A harness around a cactisrc made from @p description, on the system clock, playing.
static GstHarness* play_source(const std::string& description)
{
    // A single element: gst_parse_launch() gives the element itself, not a bin around it.
    GstElement* e = gst_parse_launch(description.c_str(), NULL);
    if (!e)
        return NULL;
    GstHarness* h = gst_harness_new_with_element(e, NULL, "src");
    gst_object_unref(e);
    gst_harness_use_systemclock(h);
    gst_harness_play(h);
    return h;
}

/* The camera sends no frame before a trigger, and exactly one per trigger (the backend alone). A
   frame may arrive incomplete (GigE Vision over a busy loopback loses packets now and then): it
   still counts as the trigger's one frame, and its id is the next one. */
static int one_frame_per_trigger()
{
    FakeGvCamera camera("TRG");
    CHECK(camera.running());
    CactiCaptureSettings settings;
    settings.camera = camera.id();
    settings.trigger = CACTI_TRIGGER_SOFTWARE;
    settings.timeout_ms = 500;
    GError* err = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_aravis(settings, &err);
    CHECK(capture != nullptr);
    CHECK(capture->start(&err));
    CactiFrame frame;
    // Half a second with no trigger: a free-running fake camera sends a frame every 40 ms.
    CHECK(capture->grab(frame, &err) == CACTI_GRAB_TIMEOUT);
    CHECK(err && std::strstr(err->message, camera.id().c_str()) != NULL);
    g_clear_error(&err);
    guint64 previous = 0;
    int complete = 0;
    for (int k = 0; k < 6; ++k) {
        CHECK(capture->software_trigger(&err));
        const CactiGrabResult r = capture->grab(frame, &err);
        std::printf("trigger %d: result %d, frame %" G_GUINT64_FORMAT "\n", k, (int)r, frame.frame_id);
        CHECK(r == CACTI_GRAB_OK || r == CACTI_GRAB_LOST);
        if (r == CACTI_GRAB_OK) {
            CHECK(frame.buffer != NULL);
            CHECK(gst_buffer_get_size(frame.buffer) == (gsize)capture->width() * capture->height());
            gst_buffer_unref(frame.buffer);
            frame.buffer = NULL;
            complete++;
        }
        if (k > 0)
            CHECK(frame.frame_id == previous + 1);
        previous = frame.frame_id;
        // Nothing more until the next trigger.
        CHECK(capture->grab(frame, &err) == CACTI_GRAB_TIMEOUT);
        g_clear_error(&err);
    }
    CHECK(complete > 0);
    capture->stop();
    return 0;
}

/* 20 triggered exposures: PTS strictly increasing, exposures that do not overlap (each trigger
   waits for the previous frame), OFFSET the frame ids, the capture meta agreeing, and the sweep
   direction flipping with each exposure. A frame the camera lost leaves its id out: the next buffer
   is then DISCONT, and only then. */
static int timestamps(const char* trigger, const char* sweep, bool alternating)
{
    FakeGvCamera camera("PTS");
    CHECK(camera.running());
    GstHarness* h = play_source("cactisrc camera=" + camera.id() + " trigger=" + trigger +
                                " exposure=5000 sweep=" + sweep + " frames-per-exposure=8 num-buffers=20");
    CHECK(h != NULL);
    // Torn down before the camera, however the test returns.
    std::unique_ptr<GstHarness, void (*)(GstHarness*)> teardown(h, gst_harness_teardown);
    GstClockTime previous_end = 0;
    guint64 first_offset = 0, previous_offset = 0;
    GstCactiSweep first_direction = GST_CACTI_SWEEP_FORWARD;
    int reverse = 0;
    for (int k = 0; k < 20; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(b != NULL);
        const GstClockTime pts = GST_BUFFER_PTS(b), duration = GST_BUFFER_DURATION(b);
        CHECK(GST_CLOCK_TIME_IS_VALID(pts));
        // The camera's exposure as it reads back over GenICam.
        CHECK(duration == 5 * GST_MSECOND);
        const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(b);
        CHECK(meta != NULL);
        if (k == 0) {
            first_offset = GST_BUFFER_OFFSET(b);
            first_direction = meta->direction;
        } else {
            CHECK(pts >= previous_end);
            CHECK(GST_BUFFER_OFFSET(b) > previous_offset);
            const bool gap = GST_BUFFER_OFFSET(b) != previous_offset + 1;
            CHECK(GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT) == gap);
            if (gap)
                std::printf("frames %" G_GUINT64_FORMAT "..%" G_GUINT64_FORMAT " lost\n", previous_offset + 1,
                            GST_BUFFER_OFFSET(b) - 1);
        }
        CHECK(GST_BUFFER_OFFSET_END(b) == GST_BUFFER_OFFSET(b) + 1);
        CHECK(meta->frame_id == GST_BUFFER_OFFSET(b));
        CHECK(meta->trigger_time == pts);
        CHECK(meta->exposure == duration);
        CHECK(meta->bit_depth == 8);
        CHECK(meta->frames == 8);
        // One trigger (or, free-running, one exposure of the camera's), one stage sweep and one
        // frame id: the direction flips with every id.
        const bool flipped = alternating && (GST_BUFFER_OFFSET(b) - first_offset) % 2 == 1;
        CHECK((meta->direction != first_direction) == flipped);
        reverse += meta->direction == GST_CACTI_SWEEP_REVERSE;
        previous_end = pts + duration;
        previous_offset = GST_BUFFER_OFFSET(b);
        gst_buffer_unref(b);
    }
    CHECK(alternating ? reverse >= 5 : reverse == 0);
    // A live source whose latency covers at least the exposure before the frame can be read out.
    const GstClockTime latency = gst_harness_query_latency(h);
    std::printf("latency %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(latency));
    CHECK(GST_CLOCK_TIME_IS_VALID(latency) && latency >= 5 * GST_MSECOND);
    // The caps: the camera's size and GRAY8, a variable rate (each exposure is triggered on demand).
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(caps != NULL);
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    CHECK(g_str_equal(gst_structure_get_string(s, "format"), "GRAY8"));
    gint width = 0;
    CHECK(gst_structure_get_int(s, "width", &width) && width > 0);
    CHECK(framerate_of(caps) == "0/1");
    gst_caps_unref(caps);
    return 0;
}

static int timestamps_bidirectional() { return timestamps("software", "bidirectional", true); }
static int timestamps_flyback() { return timestamps("software", "flyback", false); }
// The camera free-running at its own 25 frames/s, its exposure output driving the stage.
static int timestamps_free_running() { return timestamps("none", "bidirectional", true); }

// Mono16 and a region of interest: GRAY16_LE of the region's size, bit depth 16 in the meta.
static int format_and_region()
{
    FakeGvCamera camera("FMT");
    CHECK(camera.running());
    GstHarness* h = play_source("cactisrc camera=" + camera.id() +
                                " trigger=software pixel-format=mono16 roi-x=16 roi-y=8 roi-width=128 "
                                "roi-height=64 num-buffers=2");
    CHECK(h != NULL);
    GstBuffer* b = gst_harness_pull(h);
    CHECK(b != NULL);
    CHECK(gst_buffer_get_size(b) == 128 * 64 * 2);
    CHECK(gst_buffer_get_cacti_capture_meta(b)->bit_depth == 16);
    gst_buffer_unref(b);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    gint width = 0, height = 0;
    CHECK(g_str_equal(gst_structure_get_string(s, "format"), "GRAY16_LE"));
    CHECK(gst_structure_get_int(s, "width", &width) && width == 128);
    CHECK(gst_structure_get_int(s, "height", &height) && height == 64);
    gst_caps_unref(caps);
    gst_harness_teardown(h);
    return 0;
}

// Runs @p description (a pipeline ending in an appsink-free fakesink named sink) to EOS, collecting
// every buffer that reaches the sink; returns the bus's error text, "" when it reached EOS.
static std::string run_pipeline(const std::string& description, std::vector<GstBuffer*>& buffers)
{
    GError* err = NULL;
    GstElement* pipeline = gst_parse_launch(description.c_str(), &err);
    if (!pipeline) {
        std::string text = err ? err->message : "cannot parse";
        g_clear_error(&err);
        return text;
    }
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstPad* pad = gst_element_get_static_pad(sink, "sink");
    gst_pad_add_probe(
        pad, GST_PAD_PROBE_TYPE_BUFFER,
        [](GstPad*, GstPadProbeInfo* info, gpointer user) -> GstPadProbeReturn {
            static_cast<std::vector<GstBuffer*>*>(user)->push_back(gst_buffer_ref(GST_PAD_PROBE_INFO_BUFFER(info)));
            return GST_PAD_PROBE_OK;
        },
        &buffers, NULL);
    gst_object_unref(pad);
    gst_object_unref(sink);
    GstBus* bus = gst_element_get_bus(pipeline);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 120 * GST_SECOND,
                                               (GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    std::string text = m ? "" : "neither EOS nor an error within 120 s";
    if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        gchar* dbg = NULL;
        gst_message_parse_error(m, &err, &dbg);
        text = std::string(err->message) + " | " + (dbg ? dbg : "");
        g_clear_error(&err);
        g_free(dbg);
    }
    if (m)
        gst_message_unref(m);
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(bus);
    gst_object_unref(pipeline);
    return text;
}

/* Sub-frames of @p buffers, @p per_exposure at a time: each exposure's sub-frames tile it exactly
   (each starts where the previous ends), and PTS increase strictly throughout. */
static int check_tiling(const std::vector<GstBuffer*>& buffers, size_t exposures, size_t per_exposure)
{
    CHECK(buffers.size() == exposures * per_exposure);
    for (size_t i = 0; i < buffers.size(); ++i) {
        const GstClockTime pts = GST_BUFFER_PTS(buffers[i]);
        CHECK(GST_CLOCK_TIME_IS_VALID(pts) && GST_CLOCK_TIME_IS_VALID(GST_BUFFER_DURATION(buffers[i])));
        CHECK(GST_BUFFER_DURATION(buffers[i]) > 0);
        if (i == 0)
            continue;
        const GstClockTime previous_end = GST_BUFFER_PTS(buffers[i - 1]) + GST_BUFFER_DURATION(buffers[i - 1]);
        CHECK(pts > GST_BUFFER_PTS(buffers[i - 1]));
        if (i % per_exposure)
            CHECK(pts == previous_end);
        else
            CHECK(pts >= previous_end);
    }
    return 0;
}

// cactisrc ! cactidec ! fakesink: 5 exposures give 50 frames that tile each exposure.
static int end_to_end()
{
    FakeGvCamera camera("E2E");
    CHECK(camera.running());
    std::vector<GstBuffer*> buffers;
    const std::string error = run_pipeline("cactisrc camera=" + camera.id() +
                                               " trigger=software num-buffers=5 ! cactidec frames-per-exposure=10 "
                                               "solver=cls iterations=3 ! fakesink name=sink sync=false",
                                           buffers);
    std::printf("%zu buffers, error '%s'\n", buffers.size(), error.c_str());
    CHECK(error.empty());
    const int rc = check_tiling(buffers, 5, 10);
    // The first exposure's sub-frames span its 10 ms (the fake camera's default exposure).
    if (rc == 0)
        CHECK(GST_BUFFER_PTS(buffers[9]) + GST_BUFFER_DURATION(buffers[9]) - GST_BUFFER_PTS(buffers[0]) ==
              10 * GST_MSECOND);
    for (GstBuffer* b : buffers)
        gst_buffer_unref(b);
    return rc;
}

/* The whole camera as one element. With a mask file and no frames-per-exposure the file's T (here
   4) is the one decoded, and the source, told no T, leaves it to the decoder. */
static int camera_bin()
{
    FakeGvCamera camera("BIN");
    CHECK(camera.running());
    std::vector<GstBuffer*> buffers;
    std::string error = run_pipeline("cacticamera camera=" + camera.id() +
                                         " trigger=software num-buffers=5 solver=cls iterations=3 "
                                         "! fakesink name=sink",
                                     buffers);
    std::printf("%zu buffers, error '%s'\n", buffers.size(), error.c_str());
    CHECK(error.empty());
    int rc = check_tiling(buffers, 5, 10);
    for (GstBuffer* b : buffers)
        gst_buffer_unref(b);
    buffers.clear();
    CHECK(rc == 0);

    gchar* path = g_build_filename(g_get_tmp_dir(), "cacticamera-mask-t4.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(cv::Size(512, 512), 4, 2, 3).save(path);
    error = run_pipeline("cacticamera camera=" + camera.id() + " trigger=software num-buffers=3 location=" + path +
                             " solver=cls iterations=2 ! fakesink name=sink",
                         buffers);
    g_remove(path);
    g_free(path);
    std::printf("with a T = 4 mask: %zu buffers, error '%s'\n", buffers.size(), error.c_str());
    CHECK(error.empty());
    rc = check_tiling(buffers, 3, 4);
    for (GstBuffer* b : buffers)
        gst_buffer_unref(b);
    return rc;
}

// A camera that goes away mid-stream: an error that names it and the timeout, not a hang.
static int camera_stopped()
{
    FakeGvCamera camera("STP");
    CHECK(camera.running());
    GstElement* pipeline = gst_parse_launch(
        ("cactisrc name=src camera=" + camera.id() + " trigger=software timeout=1000 ! fakesink name=sink").c_str(),
        NULL);
    CHECK(pipeline != NULL);
    GstBus* bus = gst_element_get_bus(pipeline);
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    // Frames are flowing: the sink has prerolled.
    const bool flowing = gst_element_get_state(pipeline, NULL, NULL, 60 * GST_SECOND) == GST_STATE_CHANGE_SUCCESS;
    camera.stop();
    const gint64 stopped = g_get_monotonic_time();
    GstMessage* m = flowing ? gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND, GST_MESSAGE_ERROR) : NULL;
    std::printf("error %.1f s after the camera stopped\n", (g_get_monotonic_time() - stopped) / 1e6);
    // Torn down before any check, so that a failed check does not leave the pipeline running.
    gst_element_set_state(pipeline, GST_STATE_NULL);
    gst_object_unref(bus);
    gst_object_unref(pipeline);
    CHECK(flowing);
    CHECK(m != NULL);
    GError* err = NULL;
    gst_message_parse_error(m, &err, NULL);
    gst_message_unref(m);
    std::printf("error: %s\n", err->message);
    const bool named = err->domain == GST_RESOURCE_ERROR && std::strstr(err->message, camera.id().c_str()) != NULL;
    // The grab's timeout, or the TriggerSoftware command that no camera answers any more.
    const bool why = std::strstr(err->message, "within 1000 ms") != NULL ||
                     std::strstr(err->message, "TriggerSoftware failed") != NULL;
    g_error_free(err);
    CHECK(named);
    CHECK(why);
    return 0;
}

// Errors that fail READY→PAUSED, each with a message that says what was wrong.
static int errors()
{
    FakeGvCamera camera("ERR");
    CHECK(camera.running());
    struct
    {
        std::string properties;
        const char* expected;
    } cases[] = {
        {"camera=Aravis-Fake-NOSUCHCAMERA", "Aravis-Fake-NOSUCHCAMERA"},
        {"camera=" + camera.id() + " gain=3", "has no GenICam feature Gain"},
        {"camera=" + camera.id() + " pixel-format=mono12", "does not offer PixelFormat Mono12 (it offers"},
        {"camera=" + camera.id() + " roi-x=2000 roi-width=100", "does not fit its 2048x2048 sensor"},
        {"backend=v4l2 device=/dev/video9 trigger=software", "V4L2 has no software trigger"},
        {"backend=v4l2 device=/dev/video9", "/dev/video9"},
        {"camera=" + camera.id() + " trigger=gpio gpio-chip=gpiochip0 gpio-line=3", "gpiochip0"},
        {"camera=" + camera.id() + " trigger=gpio gpio-chip=\"\"", "trigger=gpio needs a gpio-chip"},
        // The fake camera keeps whole microseconds.
        {"camera=" + camera.id() + " exposure=0.5", "reads its exposure back as 0 µs, not 0.5 µs as asked"},
    };
    for (const auto& c : cases) {
        GstElement* e = gst_parse_launch(("cactisrc " + c.properties).c_str(), NULL);
        CHECK(e != NULL);
        const std::string text = start_error(e);
        std::printf("%s -> %s\n", c.properties.c_str(), text.c_str());
        CHECK(text.find(c.expected) != std::string::npos);
    }
    return 0;
}

/* trigger=gpio through a fake line: the camera waits on its Line0 input, which nothing drives here,
   so no frame comes. The pulses are fired and the pipeline still stops at once: unlock() interrupts
   the wait, though the timeout is a minute. */
static int gpio_unlock()
{
    FakeGvCamera camera("GPI");
    CHECK(camera.running());
    FakeGpio gpio;
    GstElement* pipeline = gst_parse_launch(("cactisrc name=src camera=" + camera.id() +
                                             " trigger=gpio gpio-chip=fakechip gpio-line=5 pulse-width=250 "
                                             "timeout=60000 ! fakesink")
                                                .c_str(),
                                            NULL);
    CHECK(pipeline != NULL);
    GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
    g_object_set_data(G_OBJECT(src), CACTI_GPIO_DATA_KEY, static_cast<CactiGpio*>(&gpio));
    gst_element_set_state(pipeline, GST_STATE_PLAYING);
    for (int i = 0; i < 200 && gpio.pulses().empty(); ++i)
        g_usleep(50000);
    CHECK(!gpio.pulses().empty());
    CHECK(gpio.pulses()[0].width_us >= 250);
    const gint64 began = g_get_monotonic_time();
    CHECK(gst_element_set_state(pipeline, GST_STATE_NULL) == GST_STATE_CHANGE_SUCCESS);
    const gint64 took_ms = (g_get_monotonic_time() - began) / 1000;
    std::printf("stopped in %" G_GINT64_FORMAT " ms, %zu pulses\n", took_ms, gpio.pulses().size());
    // Far below the minute a wait would last without unlock().
    CHECK(took_ms < 30000);
    // One pulse per exposure: the first is still waiting for its frame.
    CHECK(gpio.pulses().size() == 1);
    CHECK(!gpio.is_open());
    gst_object_unref(src);
    gst_object_unref(pipeline);
    return 0;
}

int main(int argc, char** argv)
{
    const int rc = run_case(argc, argv,
                            {{"one-frame-per-trigger", one_frame_per_trigger},
                             {"timestamps-bidirectional", timestamps_bidirectional},
                             {"timestamps-flyback", timestamps_flyback},
                             {"timestamps-free-running", timestamps_free_running},
                             {"format-and-region", format_and_region},
                             {"end-to-end", end_to_end},
                             {"camera-bin", camera_bin},
                             {"camera-stopped", camera_stopped},
                             {"errors", errors},
                             {"gpio-unlock", gpio_unlock}});
    arv_shutdown();
    return rc;
}
