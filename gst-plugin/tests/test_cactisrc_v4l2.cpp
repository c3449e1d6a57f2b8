// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// cactisrc as an element with its V4L2 backend behind FakeV4l2Device and its GPIO trigger behind
// FakeGpio: test_gst_cactisrc_v4l2 CASE (see main()). No check depends on how fast the machine is:
// only results and orderings are asserted, never how long something took.

#include <linux/videodev2.h>

#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include "fake_gpio.hpp"
#include "fake_v4l2_device.hpp"
#include "gst_test_utils.hpp"
#include "gstcacticapturemeta.h"
#include "gstcactitrigger.h"
#include "gstcactiv4l2.h"

// Not /dev/video0: a path that only the fake answers, so that a backend reaching past the seam to
// the real system calls fails instead of finding some real camera.
static const char* const kFakePath = "/dev/cacti-fake-video";

/* A cactisrc in a harness. Declared after the fakes it uses, so that the element (which holds
   pointers to them) is torn down first, on every return path, failed CHECKs included. */
struct Source
{
    GstHarness* h = NULL;
    GstBus* bus = NULL;

    Source() = default;
    Source(const Source&) = delete;
    Source& operator=(const Source&) = delete;
    ~Source()
    {
        if (h)
            gst_harness_teardown(h);
        if (bus)
            gst_object_unref(bus);
    }

    GstElement* element() const { return h->element; }
};

/* Makes a cactisrc from @p properties with @p device and @p gpio (either may be NULL: the real
   system calls) as its seams, in a harness on the system clock, with a bus of its own (a harness
   gives an element none, and the element's errors are what some cases check). Not yet playing. */
static bool make_source(Source& s, const std::string& properties, FakeV4l2Device* device, FakeGpio* gpio)
{
    // A single element: gst_parse_launch() gives the element itself, not a bin around it.
    GstElement* e = gst_parse_launch(("cactisrc " + properties).c_str(), NULL);
    if (!e)
        return false;
    if (device)
        g_object_set_data(G_OBJECT(e), CACTI_V4L2_IO_DATA_KEY, static_cast<CactiV4l2Io*>(device));
    if (gpio)
        g_object_set_data(G_OBJECT(e), CACTI_GPIO_DATA_KEY, static_cast<CactiGpio*>(gpio));
    s.bus = gst_bus_new();
    gst_element_set_bus(e, s.bus);
    s.h = gst_harness_new_with_element(e, NULL, "src");
    gst_object_unref(e);
    gst_harness_use_systemclock(s.h);
    return true;
}

/* gst_harness_play(), but a source that cannot start fails the case with the element's error
   instead of aborting the program. */
static bool play(Source& s)
{
    if (gst_element_set_state(s.element(), GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE)
        return true;
    std::printf("cannot start: %s\n", error_text(s.bus).c_str());
    return false;
}

static std::string device_properties(const std::string& more = "")
{
    return std::string("backend=v4l2 device=") + kFakePath + (more.empty() ? "" : " " + more);
}

//! Pulls events until EOS; FALSE when none comes within the harness's wait. Counts the GAPs passed.
static bool pull_until_eos(GstHarness* h, std::vector<std::pair<GstClockTime, GstClockTime>>* gaps = NULL)
{
    for (;;) {
        GstEvent* e = gst_harness_pull_event(h);
        if (!e)
            return false;
        const GstEventType type = GST_EVENT_TYPE(e);
        if (type == GST_EVENT_GAP && gaps) {
            GstClockTime ts = GST_CLOCK_TIME_NONE, duration = GST_CLOCK_TIME_NONE;
            gst_event_parse_gap(e, &ts, &duration);
            gaps->emplace_back(ts, duration);
        }
        gst_event_unref(e);
        if (type == GST_EVENT_EOS)
            return true;
    }
}

//! Whether @p buffer holds frame @p k of the fake's ramp as packed rows of @p width × @p height.
static bool holds_ramp(GstBuffer* buffer, guint64 k, guint32 width, guint32 height, guint32 pixelformat)
{
    const guint32 bpp = FakeV4l2Device::bytes_per_pixel(pixelformat);
    GstMapInfo map;
    if (!gst_buffer_map(buffer, &map, GST_MAP_READ))
        return false;
    bool same = map.size == (gsize)width * height * bpp;
    for (guint32 y = 0; same && y < height; ++y)
        for (guint32 x = 0; same && x < width; ++x) {
            const guint8* p = map.data + ((gsize)y * width + x) * bpp;
            const guint32 v = bpp == 2 ? (guint32)(p[0] | (p[1] << 8)) : p[0];
            if (v != FakeV4l2Device::ramp(k, x, y, pixelformat)) {
                std::printf("frame %" G_GUINT64_FORMAT " (%u, %u): %u, not %u\n", k, x, y, v,
                            FakeV4l2Device::ramp(k, x, y, pixelformat));
                same = false;
            }
        }
    gst_buffer_unmap(buffer, &map);
    return same;
}

//! The first ERROR on @p bus, waiting up to @p timeout; NULL when none came.
static GError* wait_for_error(GstBus* bus, GstClockTime timeout)
{
    GstMessage* m = gst_bus_timed_pop_filtered(bus, timeout, GST_MESSAGE_ERROR);
    if (!m)
        return NULL;
    GError* err = NULL;
    gchar* dbg = NULL;
    gst_message_parse_error(m, &err, &dbg);
    std::printf("error: %s | %s\n", err->message, dbg ? dbg : "");
    g_free(dbg);
    gst_message_unref(m);
    return err;
}

/* The size of a region, not the device's own (320x240), and each pixel format: the caps, the
   S_FMT the device saw, and the pixels, which must be the device's with its line padding left out. */
static int negotiation()
{
    struct
    {
        const char* property;
        guint32 fourcc;
        const char* caps_format;
        guint bytes_per_pixel, bit_depth;
    } formats[] = {
        {"mono16", V4L2_PIX_FMT_Y16, "GRAY16_LE", 2, 16},
        {"mono8", V4L2_PIX_FMT_GREY, "GRAY8", 1, 8},
        {"mono12", V4L2_PIX_FMT_Y12, "GRAY16_LE", 2, 12},
    };
    for (const auto& f : formats) {
        std::printf("pixel-format=%s\n", f.property);
        FakeV4l2Device fake;
        fake.path = kFakePath;
        fake.initial_width = 320;
        fake.initial_height = 240;
        // An odd padding: rows copied with the wrong stride show as shifted pixels and 0xa5 bytes.
        fake.line_padding = 6;
        Source s;
        CHECK(make_source(s,
                          device_properties(std::string("pixel-format=") + f.property +
                                            " roi-width=64 roi-height=48 num-buffers=3"),
                          &fake, NULL));
        CHECK(play(s));
        for (guint64 k = 0; k < 3; ++k) {
            GstBuffer* b = gst_harness_pull(s.h);
            CHECK(b != NULL);
            // One frame per buffer, none lost: buffer k is the device's frame k, sequence k.
            CHECK(GST_BUFFER_OFFSET(b) == k);
            CHECK(gst_buffer_get_size(b) == 64 * 48 * f.bytes_per_pixel);
            const bool same = holds_ramp(b, k, 64, 48, f.fourcc);
            const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(b);
            const bool meta_ok = meta && meta->bit_depth == f.bit_depth && meta->frame_id == k;
            gst_buffer_unref(b);
            CHECK(same);
            CHECK(meta_ok);
        }
        GstCaps* caps = gst_pad_get_current_caps(s.h->sinkpad);
        CHECK(caps != NULL);
        const GstStructure* st = gst_caps_get_structure(caps, 0);
        gint width = 0, height = 0;
        const bool caps_ok = gst_structure_has_name(st, "video/x-raw") &&
                             g_strcmp0(gst_structure_get_string(st, "format"), f.caps_format) == 0 &&
                             gst_structure_get_int(st, "width", &width) && width == 64 &&
                             gst_structure_get_int(st, "height", &height) && height == 48 &&
                             framerate_of(caps) == "0/1";
        gchar* text = gst_caps_to_string(caps);
        std::printf("caps: %s\n", text);
        g_free(text);
        gst_caps_unref(caps);
        CHECK(caps_ok);
        CHECK(pull_until_eos(s.h));
        gst_harness_teardown(s.h);
        s.h = NULL;
        // The plain records, now that no streaming thread uses the fake.
        CHECK(fake.s_fmt_calls >= 1);
        CHECK(fake.last_s_fmt.fmt.pix.pixelformat == f.fourcc);
        CHECK(fake.last_s_fmt.fmt.pix.width == 64);
        CHECK(fake.last_s_fmt.fmt.pix.height == 48);
        CHECK(fake.open_fd_count() == 0);
        CHECK(fake.mapped_count() == 0);
    }
    return 0;
}

//! What reached the harness's sink pad, in order: buffers and GAP events.
struct Arrival
{
    bool gap;
    GstClockTime ts, duration;
    guint64 offset;
    bool discont;
};

struct ArrivalLog
{
    std::mutex mutex;
    std::vector<Arrival> items;
};

static GstPadProbeReturn log_arrival(GstPad*, GstPadProbeInfo* info, gpointer user)
{
    ArrivalLog* log = static_cast<ArrivalLog*>(user);
    Arrival a = {false, GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE, 0, false};
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
        GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
        a.ts = GST_BUFFER_PTS(b);
        a.duration = GST_BUFFER_DURATION(b);
        a.offset = GST_BUFFER_OFFSET(b);
        a.discont = GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT);
    } else {
        GstEvent* e = GST_PAD_PROBE_INFO_EVENT(info);
        if (GST_EVENT_TYPE(e) != GST_EVENT_GAP)
            return GST_PAD_PROBE_OK;
        a.gap = true;
        gst_event_parse_gap(e, &a.ts, &a.duration);
    }
    std::lock_guard<std::mutex> lock(log->mutex);
    log->items.push_back(a);
    return GST_PAD_PROBE_OK;
}

/* Frame 3 comes short. Triggered by GPIO, so that the frame after the lost one is triggered at
   least a whole exposure after the lost one, hence strictly after the end of the last pushed one:
   free-running, the element derives PTS from arrival times, and whether there is any time to
   cover with a GAP would depend on how fast frames arrive. */
static int short_read()
{
    FakeV4l2Device fake;
    fake.path = kFakePath;
    fake.short_frames = {3};
    FakeGpio gpio;
    Source s;
    CHECK(make_source(s,
                      device_properties("trigger=gpio gpio-chip=fakechip gpio-line=2 exposure=2000 "
                                        "num-buffers=6"),
                      &fake, &gpio));
    ArrivalLog log;
    gst_pad_add_probe(s.h->sinkpad,
                      (GstPadProbeType)(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
                      log_arrival, &log, NULL);
    CHECK(play(s));
    std::vector<GstBuffer*> buffers;
    for (int k = 0; k < 6; ++k) {
        GstBuffer* b = gst_harness_pull(s.h);
        CHECK(b != NULL);
        buffers.push_back(b);
    }
    std::vector<std::pair<GstClockTime, GstClockTime>> gaps;
    const bool eos = pull_until_eos(s.h, &gaps);
    // The sweep the lost frame took counts: the stage swept for it, so the direction follows the
    // frame id (one trigger per id), not the count of pushed buffers.
    std::vector<int> directions;
    for (GstBuffer* b : buffers) {
        const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(b);
        directions.push_back(meta ? (int)meta->direction : -1);
        gst_buffer_unref(b);
    }
    CHECK(eos);
    gst_harness_teardown(s.h);
    s.h = NULL;

    std::vector<Arrival> items;
    {
        std::lock_guard<std::mutex> lock(log.mutex);
        items = log.items;
    }
    for (const Arrival& a : items)
        std::printf("%s ts %" GST_TIME_FORMAT " duration %" GST_TIME_FORMAT " offset %" G_GUINT64_FORMAT "%s\n",
                    a.gap ? "gap   " : "buffer", GST_TIME_ARGS(a.ts), GST_TIME_ARGS(a.duration), a.gap ? 0 : a.offset,
                    a.discont ? " discont" : "");
    // Six buffers and one GAP, the GAP right before the buffer after the hole.
    CHECK(items.size() == 7);
    const guint64 offsets[] = {0, 1, 2, 4, 5, 6};
    size_t next = 0;
    for (size_t i = 0; i < items.size(); ++i) {
        const Arrival& a = items[i];
        if (a.gap) {
            CHECK(next == 3 && i + 1 < items.size());
            const Arrival& before = items[i - 1];
            const Arrival& after = items[i + 1];
            CHECK(!before.gap && !after.gap);
            CHECK(a.ts == before.ts + before.duration);
            CHECK(after.ts > a.ts);
            CHECK(a.duration == after.ts - a.ts);
            continue;
        }
        CHECK(a.offset == offsets[next]);
        CHECK(GST_CLOCK_TIME_IS_VALID(a.ts));
        CHECK(a.duration == 2000 * GST_USECOND);
        // GstBaseSrc marks the first buffer; the element marks the one after the hole, and only it.
        CHECK(a.discont == (next == 0 || next == 3));
        CHECK(directions[next] == (int)(offsets[next] % 2 ? GST_CACTI_SWEEP_REVERSE : GST_CACTI_SWEEP_FORWARD));
        ++next;
    }
    CHECK(next == 6);
    // The GAP also reached the harness's event queue, as the probe saw it.
    CHECK(gaps.size() == 1);
    CHECK(items[3].gap && gaps[0].first == items[3].ts && gaps[0].second == items[3].duration);
    // One trigger per grab: the short frame took one too.
    CHECK(gpio.pulses(2).size() == 7);
    CHECK(fake.frames_dequeued() == 7);
    return 0;
}

/* The device goes away after 3 frames, reported by poll() (as an unplugged device) or only by
   DQBUF: an ERROR naming the device, exactly 3 buffers, EOS, and a clean way back to NULL. */
static int vanish()
{
    for (bool pollerr : {true, false}) {
        std::printf("vanish_reports_pollerr=%d\n", (int)pollerr);
        FakeV4l2Device fake;
        fake.path = kFakePath;
        fake.vanish_after_frames = 3;
        fake.vanish_reports_pollerr = pollerr;
        Source s;
        CHECK(make_source(s, device_properties("timeout=60000"), &fake, NULL));
        CHECK(play(s));
        GError* err = wait_for_error(s.bus, 60 * GST_SECOND);
        CHECK(err != NULL);
        const bool matches = g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ) &&
                             std::strstr(err->message, kFakePath) != NULL &&
                             std::strstr(err->message, "vanished") != NULL;
        g_error_free(err);
        CHECK(matches);
        // GstBaseSrc ends the stream after a flow error; by EOS every buffer has been pushed.
        CHECK(pull_until_eos(s.h));
        CHECK(gst_harness_buffers_received(s.h) == 3);
        for (guint64 k = 0; k < 3; ++k) {
            GstBuffer* b = gst_harness_pull(s.h);
            CHECK(b != NULL);
            const guint64 offset = GST_BUFFER_OFFSET(b);
            gst_buffer_unref(b);
            CHECK(offset == k);
        }
        CHECK(gst_element_set_state(s.element(), GST_STATE_NULL) == GST_STATE_CHANGE_SUCCESS);
        CHECK(fake.open_fd_count() == 0);
        CHECK(fake.mapped_count() == 0);
    }
    return 0;
}

/* trigger=gpio: one pulse per frame, each as wide as asked, each before the frame it triggers is
   dequeued and after the previous one was, each one exposure (2 ms) after the previous trigger at
   least; PTS the trigger times; the line requested as asked and released at the end. */
static int gpio_per_frame()
{
    // The element's clock (the system clock) and FakeGpio's times (g_get_monotonic_time()) are both
    // CLOCK_MONOTONIC, which is what lets a PTS be compared with a pulse below.
    {
        GstClock* clock = gst_system_clock_obtain();
        const gint64 before = g_get_monotonic_time();
        const GstClockTime now = gst_clock_get_time(clock);
        const gint64 after = g_get_monotonic_time();
        gst_object_unref(clock);
        CHECK((GstClockTime)before * 1000 <= now && now < (GstClockTime)(after + 1) * 1000);
    }
    for (bool active_low : {false, true}) {
        std::printf("active-low=%d\n", (int)active_low);
        FakeV4l2Device fake;
        fake.path = kFakePath;
        FakeGpio gpio;
        Source s;
        CHECK(make_source(s,
                          device_properties(std::string("trigger=gpio gpio-chip=fakechip gpio-line=7 pulse-width=300 "
                                                        "exposure=2000 num-buffers=6 active-low=") +
                                            (active_low ? "true" : "false")),
                          &fake, &gpio));
        CHECK(play(s));
        std::vector<GstClockTime> pts, durations;
        for (int k = 0; k < 6; ++k) {
            GstBuffer* b = gst_harness_pull(s.h);
            CHECK(b != NULL);
            pts.push_back(GST_BUFFER_PTS(b));
            durations.push_back(GST_BUFFER_DURATION(b));
            const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(b);
            const bool meta_ok = meta && meta->trigger_time == GST_BUFFER_PTS(b);
            gst_buffer_unref(b);
            CHECK(meta_ok);
        }
        CHECK(pull_until_eos(s.h));
        const GstClockTime base = gst_element_get_base_time(s.element());
        CHECK(gpio.is_open());
        gst_harness_teardown(s.h);
        s.h = NULL;
        CHECK(!gpio.is_open());

        const std::vector<FakeGpioRequest> requests = gpio.requests();
        CHECK(requests.size() == 1);
        CHECK(requests[0].chip == "fakechip" && requests[0].line == 7);
        CHECK(!!requests[0].active_low == active_low);
        // Every edge drove the pin to the level active-low asks for, and the line was left inactive.
        for (const FakeGpioEdge& e : gpio.edges())
            CHECK(!!e.high == (!!e.active != active_low));
        CHECK(!gpio.level(7));

        const std::vector<FakeGpioPulse> pulses = gpio.pulses(7);
        const std::vector<gint64>& dequeued = fake.dequeue_times_us;
        CHECK(pulses.size() == 6);
        CHECK(dequeued.size() == 6);
        for (size_t k = 0; k < 6; ++k) {
            const FakeGpioPulse& p = pulses[k];
            std::printf("pulse %zu: start %" G_GINT64_FORMAT " width %" G_GINT64_FORMAT " dequeued %" G_GINT64_FORMAT
                        " pts %" GST_TIME_FORMAT "%s\n",
                        k, p.start_us, p.width_us, dequeued[k], GST_TIME_ARGS(pts[k]),
                        k ? ("  start - previous start " + std::to_string(p.start_us - pulses[k - 1].start_us)).c_str()
                          : "");
            CHECK(p.width_us >= 300);
            // The frame is taken only after its trigger has ended (pulse() blocks through it).
            CHECK(p.start_us < dequeued[k]);
            CHECK(p.start_us + p.width_us <= dequeued[k]);
            CHECK(durations[k] == 2000 * GST_USECOND);
            CHECK(GST_CLOCK_TIME_IS_VALID(pts[k]));
            // PTS is the clock read just before the line is driven: at or before the edge.
            CHECK((gint64)((base + pts[k]) / 1000) <= p.start_us);
            if (k == 0)
                continue;
            CHECK(dequeued[k - 1] <= p.start_us);
            CHECK(pts[k] > pts[k - 1]);
            CHECK(pts[k] >= pts[k - 1] + durations[k - 1]);
            /* The stage's sweep: no edge before the previous trigger's exposure has ended. (Edge to
               edge can be shorter by however long the previous edge lagged its clock reading, which
               only a machine's speed bounds.) */
            CHECK(p.start_us >= (gint64)((base + pts[k - 1] + durations[k - 1]) / 1000));
        }
        CHECK(fake.open_fd_count() == 0);
    }
    return 0;
}

// The direction of each exposure's sweep in the meta: alternating from forward, or always forward.
static int bidirectional_direction()
{
    for (const char* sweep : {"bidirectional", "flyback"}) {
        std::printf("sweep=%s\n", sweep);
        const bool alternating = std::strcmp(sweep, "bidirectional") == 0;
        FakeV4l2Device fake;
        fake.path = kFakePath;
        FakeGpio gpio;
        Source s;
        CHECK(make_source(s,
                          device_properties(std::string("trigger=gpio gpio-chip=fakechip gpio-line=4 exposure=1000 "
                                                        "num-buffers=6 sweep=") +
                                            sweep),
                          &fake, &gpio));
        CHECK(play(s));
        for (int k = 0; k < 6; ++k) {
            GstBuffer* b = gst_harness_pull(s.h);
            CHECK(b != NULL);
            const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(b);
            const int direction = meta ? (int)meta->direction : -1;
            gst_buffer_unref(b);
            const int expected = alternating && k % 2 ? GST_CACTI_SWEEP_REVERSE : GST_CACTI_SWEEP_FORWARD;
            CHECK(direction == expected);
        }
        CHECK(pull_until_eos(s.h));
    }
    return 0;
}

// Through the real system calls: a device that is not there fails READY→PAUSED, naming it.
static int missing_device()
{
    CHECK(!g_file_test("/dev/video9", G_FILE_TEST_EXISTS));
    GstElement* e = gst_parse_launch("cactisrc backend=v4l2 device=/dev/video9", NULL);
    CHECK(e != NULL);
    const std::string text = start_error(e);
    CHECK(text != "started");
    CHECK(text.find("\"/dev/video9\"") != std::string::npos);
    CHECK(text.find("does not exist") != std::string::npos);
    return 0;
}

/* A GPIO line another program holds: READY→PAUSED fails with OPEN_WRITE naming the chip and the
   line, before the camera is touched. */
static int busy_gpio_line()
{
    FakeV4l2Device fake;
    fake.path = kFakePath;
    FakeGpio gpio;
    gpio.make_line_busy(7);
    {
        Source s;
        CHECK(make_source(s, device_properties("trigger=gpio gpio-chip=fakechip gpio-line=7"), &fake, &gpio));
        CHECK(gst_element_set_state(s.element(), GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE);
        GError* err = wait_for_error(s.bus, 0);
        CHECK(err != NULL);
        const bool matches = g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_WRITE) &&
                             std::strstr(err->message, "\"fakechip\"") != NULL &&
                             std::strstr(err->message, "line 7") != NULL;
        g_error_free(err);
        CHECK(matches);
    }
    CHECK(fake.open_calls == 0);
    CHECK(gpio.requests().size() == 1);
    CHECK(gpio.open_count() == 0);
    CHECK(!gpio.is_open());
    return 0;
}

/* A device with no exposure control, and no exposure asked for: the element cannot know how long a
   sweep lasts, so READY→PAUSED fails saying so, and the device is closed again. */
static int no_exposure()
{
    FakeV4l2Device fake;
    fake.path = kFakePath;
    fake.controls.erase(V4L2_CID_EXPOSURE_ABSOLUTE);
    {
        Source s;
        CHECK(make_source(s, device_properties(), &fake, NULL));
        CHECK(gst_element_set_state(s.element(), GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE);
        GError* err = wait_for_error(s.bus, 0);
        CHECK(err != NULL);
        std::printf("error: %s\n", err->message);
        const bool matches = g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS) &&
                             std::strstr(err->message, kFakePath) != NULL &&
                             std::strstr(err->message, "reports no exposure time") != NULL;
        g_error_free(err);
        CHECK(matches);
    }
    CHECK(fake.open_calls == 1);
    CHECK(fake.open_fd_count() == 0);
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {{"negotiation", negotiation},
                     {"short-read", short_read},
                     {"vanish", vanish},
                     {"gpio-per-frame", gpio_per_frame},
                     {"bidirectional-direction", bidirectional_direction},
                     {"missing-device", missing_device},
                     {"busy-gpio-line", busy_gpio_line},
                     {"no-exposure", no_exposure}});
}
