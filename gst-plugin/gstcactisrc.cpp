// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cactisrc
 * @title: cactisrc
 * @see_also: cactidec, cacticamera
 *
 * The camera of a coded-aperture compressive temporal imaging system: a live source that, for each
 * coded frame, fires the trigger that starts one sweep of the mask stage and one camera exposure
 * together, then waits for the frame and pushes it.
 *
 * The camera is reached through Aravis (GigE Vision and USB3 Vision, #GstCactiSrc:camera) or V4L2
 * (#GstCactiSrc:device). The trigger is a GPIO line (libgpiod) wired to both the stage driver and
 * the camera's trigger input, the camera's TriggerSoftware command, or none (the camera runs free
 * and its exposure-active output drives the stage).
 *
 * A coded buffer's PTS is the running time at which its exposure was triggered, and its duration
 * is the exposure. Its OFFSET is the camera's frame id, so a frame the camera lost shows downstream
 * as a jump: the next buffer is marked DISCONT and a GAP event covers the time in between.
 *
 * Each buffer carries a #GstCactiCaptureMeta: frame id, trigger time, exposure, bit depth, T and
 * the direction of the stage's sweep. A piezo stage sweeps forward, then back: with
 * #GstCactiSrc:sweep = bidirectional every second exposure sees the masks in reverse order, and
 * cactidec reconstructs it with them reversed.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 cactisrc backend=aravis camera=Aravis-Fake-BAR01 trigger=software num-buffers=5 !
 *     cactidec frames-per-exposure=10 ! fakesink
 * ]| Five coded frames from Aravis's fake GigE Vision camera, decoded into 50.
 * |[
 * gst-launch-1.0 cactisrc camera=MyVendor-1234 pixel-format=mono12 exposure=13456 trigger=gpio
 *     gpio-chip=gpiochip0 gpio-line=17 ! cactidec location=calibration.yml ! videoconvert ! autovideosink
 * ]| The reference camera: a 13.456 ms exposure triggered by GPIO line 17, decoded with its calibration.
 */

#include "gstcactisrc.h"

#include <algorithm>
#include <memory>
#include <string>

#include <gst/video/video.h>

#include "gstcactiaravis.h"
#include "gstcacticapture.h"
#include "gstcacticapturemeta.h"
#include "gstcactitrigger.h"
#include "gstcactiv4l2.h"

GST_DEBUG_CATEGORY_STATIC(gst_cacti_src_debug);
#define GST_CAT_DEFAULT gst_cacti_src_debug

enum CactiBackend { CACTI_BACKEND_ARAVIS, CACTI_BACKEND_V4L2 };
enum CactiSweepMode { CACTI_SWEEP_BIDIRECTIONAL, CACTI_SWEEP_FLYBACK };

#define DEFAULT_BACKEND CACTI_BACKEND_ARAVIS
#define DEFAULT_DEVICE "/dev/video0"
#define DEFAULT_EXPOSURE 0.0
#define DEFAULT_GAIN -1.0
#define DEFAULT_PIXEL_FORMAT CACTI_PIXEL_MONO8
#define DEFAULT_TRIGGER CACTI_TRIGGER_NONE
// Free-running frames whose camera-to-arrival delays make up the estimate of an exposure's end.
#define DELAY_WINDOW 64
#define DEFAULT_TRIGGER_SOURCE "Line0"
#define DEFAULT_GPIO_CHIP "gpiochip0"
#define DEFAULT_GPIO_LINE 0
#define DEFAULT_PULSE_WIDTH 100
#define DEFAULT_ACTIVE_LOW FALSE
#define DEFAULT_FRAMES 0
#define DEFAULT_TIMEOUT 2000
#define DEFAULT_SWEEP CACTI_SWEEP_BIDIRECTIONAL

enum {
    PROP_0,
    PROP_BACKEND,
    PROP_CAMERA,
    PROP_DEVICE,
    PROP_EXPOSURE,
    PROP_GAIN,
    PROP_PIXEL_FORMAT,
    PROP_ROI_X,
    PROP_ROI_Y,
    PROP_ROI_WIDTH,
    PROP_ROI_HEIGHT,
    PROP_TRIGGER,
    PROP_TRIGGER_SOURCE,
    PROP_GPIO_CHIP,
    PROP_GPIO_LINE,
    PROP_PULSE_WIDTH,
    PROP_ACTIVE_LOW,
    PROP_FRAMES_PER_EXPOSURE,
    PROP_TIMEOUT,
    PROP_SWEEP
};

static GType gst_cacti_src_backend_get_type(void)
{
    static GType type = 0;
    static const GEnumValue values[] = {{CACTI_BACKEND_ARAVIS, "Aravis (GigE Vision, USB3 Vision)", "aravis"},
                                        {CACTI_BACKEND_V4L2, "Video4Linux2", "v4l2"},
                                        {0, NULL, NULL}};
    if (g_once_init_enter(&type)) {
        GType t = g_enum_register_static("GstCactiSrcBackend", values);
        g_once_init_leave(&type, t);
    }
    return type;
}

static GType gst_cacti_src_trigger_get_type(void)
{
    static GType type = 0;
    static const GEnumValue values[] = {
        {CACTI_TRIGGER_NONE, "None: the camera runs free and its exposure output drives the stage", "none"},
        {CACTI_TRIGGER_SOFTWARE, "The camera's TriggerSoftware command (Aravis)", "software"},
        {CACTI_TRIGGER_GPIO, "A pulse on a GPIO line wired to the stage driver and the camera", "gpio"},
        {0, NULL, NULL}};
    if (g_once_init_enter(&type)) {
        GType t = g_enum_register_static("GstCactiSrcTrigger", values);
        g_once_init_leave(&type, t);
    }
    return type;
}

static GType gst_cacti_src_pixel_format_get_type(void)
{
    static GType type = 0;
    static const GEnumValue values[] = {{CACTI_PIXEL_MONO8, "Mono8, as GRAY8", "mono8"},
                                        {CACTI_PIXEL_MONO12, "Mono12, as GRAY16_LE with 12 significant bits", "mono12"},
                                        {CACTI_PIXEL_MONO16, "Mono16, as GRAY16_LE", "mono16"},
                                        {0, NULL, NULL}};
    if (g_once_init_enter(&type)) {
        GType t = g_enum_register_static("GstCactiSrcPixelFormat", values);
        g_once_init_leave(&type, t);
    }
    return type;
}

static GType gst_cacti_src_sweep_get_type(void)
{
    static GType type = 0;
    static const GEnumValue values[] = {
        {CACTI_SWEEP_BIDIRECTIONAL, "The stage sweeps forward, then back: every second exposure is reversed",
         "bidirectional"},
        {CACTI_SWEEP_FLYBACK, "The stage flies back between exposures: every exposure is forward", "flyback"},
        {0, NULL, NULL}};
    if (g_once_init_enter(&type)) {
        GType t = g_enum_register_static("GstCactiSrcSweep", values);
        g_once_init_leave(&type, t);
    }
    return type;
}

namespace {

// TriggerSoftware as a trigger: the camera exposes; the stage must follow the camera's exposure
// output (doc/camera.md).
class SoftwareTrigger : public CactiTrigger
{
public:
    explicit SoftwareTrigger(CactiCapture* capture) : capture_(capture) {}
    gboolean pulse(GError** error) override { return capture_->software_trigger(error); }

private:
    CactiCapture* capture_;
};

}  // namespace

struct _GstCactiSrc
{
    GstPushSrc parent;

    // properties, under the object lock
    gint backend;
    gchar* camera;
    gchar* device;
    gdouble exposure;
    gdouble gain;
    gint pixel_format;
    gint roi_x, roi_y, roi_width, roi_height;
    gint trigger;
    gchar* trigger_source;
    gchar* gpio_chip;
    guint gpio_line;
    guint pulse_width;
    gboolean active_low;
    gint frames;
    guint timeout;
    gint sweep;

    // streaming state: set up in start(), used by the streaming thread, torn down in stop()
    CactiCapture* capture;
    CactiTrigger* trigger_impl;
    gint frames_in_use;
    gint sweep_in_use;
    GstClockTime exposure_time;
    guint64 sweeps;        // exposures triggered since start
    gboolean have_frame;   // last_id and last_end hold the previous pushed frame
    gboolean have_first;   // first_id is the first frame id seen
    guint64 first_id, last_id;
    GstClockTime last_end;
    GstClockTime last_trigger;  // running time of the previous trigger
    guint64 lost;
    // free-running: arrival running time minus camera time of the latest frames, a ring
    gint64 delays[DELAY_WINDOW];
    guint delay_count;
    GstClockTime last_device_time;

    // the wait for the stage to finish its sweep, under the object lock so that unlock() can end it
    GstClockID sweep_wait;
    gboolean flushing;

    // what the latency query reports, under the object lock
    GstClockTime latency;
};

#define gst_cacti_src_parent_class parent_class
G_DEFINE_TYPE(GstCactiSrc, gst_cacti_src, GST_TYPE_PUSH_SRC);

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-raw, format = (string) { GRAY8, GRAY16_LE }, width = " GST_VIDEO_SIZE_RANGE
                    ", height = " GST_VIDEO_SIZE_RANGE ", framerate = (fraction) 0/1"));

// GST_ELEMENT_ERROR for an error that a backend describes as a GError in GStreamer's domains.
#define POST_GERROR(self, err)                                                                            \
    gst_element_message_full(GST_ELEMENT(self), GST_MESSAGE_ERROR, (err)->domain, (err)->code,             \
                             g_strdup((err)->message), NULL, __FILE__, GST_FUNCTION, __LINE__)

static GstClockTime running_time_now(GstCactiSrc* self)
{
    GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
    if (!clock)
        return GST_CLOCK_TIME_NONE;
    const GstClockTime now = gst_clock_get_time(clock);
    gst_object_unref(clock);
    const GstClockTime base = gst_element_get_base_time(GST_ELEMENT(self));
    return now > base ? now - base : 0;
}

/* Waits until running time @p due on the element's clock; FALSE when unlock() ended the wait. A
   stage sweep lasts one exposure: the next trigger must not come before it has ended, whatever the
   camera does (a camera may send a triggered frame before its nominal exposure is over). */
static gboolean wait_until(GstCactiSrc* self, GstClockTime due)
{
    GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
    if (!clock)
        return TRUE;
    // Outside the object lock, which gst_element_get_base_time() takes.
    const GstClockTime base = gst_element_get_base_time(GST_ELEMENT(self));
    GstClockReturn r;
    // A clock may end a wait a little before its time (GstSystemClock: up to 100 ns, as OK or
    // EARLY), and a trigger that early would still overlap the sweep: the wait ends when the clock
    // has reached it.
    do {
        GST_OBJECT_LOCK(self);
        if (self->flushing) {
            GST_OBJECT_UNLOCK(self);
            gst_object_unref(clock);
            return FALSE;
        }
        self->sweep_wait = gst_clock_new_single_shot_id(clock, base + due);
        GstClockID id = gst_clock_id_ref(self->sweep_wait);
        GST_OBJECT_UNLOCK(self);
        r = gst_clock_id_wait(id, NULL);
        GST_OBJECT_LOCK(self);
        gst_clock_id_unref(self->sweep_wait);
        self->sweep_wait = NULL;
        GST_OBJECT_UNLOCK(self);
        gst_clock_id_unref(id);
    } while (r != GST_CLOCK_UNSCHEDULED && gst_clock_get_time(clock) < base + due);
    gst_object_unref(clock);
    return r != GST_CLOCK_UNSCHEDULED;
}

static void release(GstCactiSrc* self)
{
    // The trigger first: it may refer to the capture (TriggerSoftware).
    delete self->trigger_impl;
    self->trigger_impl = NULL;
    GST_OBJECT_LOCK(self);
    CactiCapture* capture = self->capture;
    self->capture = NULL;
    GST_OBJECT_UNLOCK(self);
    if (capture)
        capture->stop();
    delete capture;
}

static gboolean gst_cacti_src_start(GstBaseSrc* base)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    CactiCaptureSettings settings;
    GST_OBJECT_LOCK(self);
    const gint backend = self->backend;
    settings.camera = backend == CACTI_BACKEND_V4L2 ? (self->device ? self->device : "")
                                                    : (self->camera ? self->camera : "");
    settings.exposure_us = self->exposure;
    settings.gain = self->gain;
    settings.format = (CactiPixelFormat)self->pixel_format;
    settings.roi_x = self->roi_x;
    settings.roi_y = self->roi_y;
    settings.roi_width = self->roi_width;
    settings.roi_height = self->roi_height;
    settings.trigger = (CactiTriggerMode)self->trigger;
    settings.trigger_source = self->trigger_source ? self->trigger_source : "";
    settings.timeout_ms = self->timeout;
    const std::string chip = self->gpio_chip ? self->gpio_chip : "";
    const guint line = self->gpio_line, width = self->pulse_width;
    const gboolean active_low = self->active_low;
    self->frames_in_use = self->frames;
    self->sweep_in_use = self->sweep;
    self->latency = 0;
    GST_OBJECT_UNLOCK(self);

    if (backend == CACTI_BACKEND_V4L2 && settings.trigger == CACTI_TRIGGER_SOFTWARE) {
        GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("V4L2 has no software trigger; use trigger=gpio or none."),
                          ("backend=v4l2 device=%s trigger=software", settings.camera.c_str()));
        return FALSE;
    }
    if (settings.trigger == CACTI_TRIGGER_GPIO && chip.empty()) {
        GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("trigger=gpio needs a gpio-chip."), (NULL));
        return FALSE;
    }

    GError* err = NULL;
    // The GPIO line first: READY→PAUSED fails before the camera is touched when it is missing.
    std::unique_ptr<CactiTrigger> trigger;
    if (settings.trigger == CACTI_TRIGGER_GPIO) {
        CactiGpio* gpio = (CactiGpio*)g_object_get_data(G_OBJECT(self), CACTI_GPIO_DATA_KEY);
        std::unique_ptr<CactiGpioLine> l = (gpio ? gpio : cacti_gpio_system())->open_line(chip, line, active_low, &err);
        if (!l) {
            POST_GERROR(self, err);
            g_clear_error(&err);
            return FALSE;
        }
        trigger = cacti_gpio_trigger_new(std::move(l), width);
    }

    std::unique_ptr<CactiCapture> capture;
    if (backend == CACTI_BACKEND_V4L2) {
        CactiV4l2Io* io = (CactiV4l2Io*)g_object_get_data(G_OBJECT(self), CACTI_V4L2_IO_DATA_KEY);
        capture = cacti_capture_new_v4l2(settings, io ? io : cacti_v4l2_system_io(), &err);
    } else {
        capture = cacti_capture_new_aravis(settings, &err);
    }
    if (!capture || !capture->start(&err)) {
        POST_GERROR(self, err);
        g_clear_error(&err);
        return FALSE;
    }
    // The exposure is the sweep's length: the timestamps and the wait between triggers need it.
    if (capture->exposure_us() <= 0) {
        if (settings.exposure_us > 0)
            GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                              ("The camera \"%s\" reads its exposure back as %g µs, not %g µs as asked.",
                               settings.camera.c_str(), capture->exposure_us(), settings.exposure_us),
                              ("cactisrc needs the exposure for the timestamps and the stage sweep"));
        else
            GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                              ("The camera \"%s\" reports no exposure time.", settings.camera.c_str()),
                              ("it has no exposure control that cactisrc can read; cactisrc needs the exposure "
                               "for the timestamps and the stage sweep"));
        capture->stop();
        return FALSE;
    }
    if (settings.trigger == CACTI_TRIGGER_SOFTWARE)
        trigger.reset(new SoftwareTrigger(capture.get()));

    self->trigger_impl = trigger.release();
    self->exposure_time = (GstClockTime)(capture->exposure_us() * GST_USECOND);
    GST_OBJECT_LOCK(self);
    self->capture = capture.release();
    self->latency = self->exposure_time;
    GST_OBJECT_UNLOCK(self);
    self->sweeps = 0;
    self->have_frame = self->have_first = FALSE;
    self->first_id = self->last_id = 0;
    self->last_end = GST_CLOCK_TIME_NONE;
    self->last_trigger = GST_CLOCK_TIME_NONE;
    self->lost = 0;
    self->delay_count = 0;
    self->last_device_time = GST_CLOCK_TIME_NONE;
    GST_INFO_OBJECT(self, "%dx%d %s, %d bits, exposure %" GST_TIME_FORMAT, self->capture->width(),
                    self->capture->height(), gst_video_format_to_string(self->capture->format()),
                    self->capture->bit_depth(), GST_TIME_ARGS(self->exposure_time));
    return TRUE;
}

static gboolean gst_cacti_src_stop(GstBaseSrc* base)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    if (self->lost)
        GST_INFO_OBJECT(self, "the camera lost %" G_GUINT64_FORMAT " frames", self->lost);
    release(self);
    return TRUE;
}

static GstCaps* gst_cacti_src_get_caps(GstBaseSrc* base, GstCaps* filter)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    GstCaps* caps;
    // Only the streaming thread and the state change touch capture; before start() the template is
    // all there is to offer.
    GST_OBJECT_LOCK(self);
    if (self->capture) {
        caps = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING,
                                   gst_video_format_to_string(self->capture->format()), "width", G_TYPE_INT,
                                   self->capture->width(), "height", G_TYPE_INT, self->capture->height(),
                                   "framerate", GST_TYPE_FRACTION, 0, 1, NULL);
    } else {
        caps = gst_pad_get_pad_template_caps(GST_BASE_SRC_PAD(base));
    }
    GST_OBJECT_UNLOCK(self);
    if (filter) {
        GstCaps* tmp = gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(caps);
        caps = tmp;
    }
    return caps;
}

static gboolean gst_cacti_src_unlock(GstBaseSrc* base)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    GST_OBJECT_LOCK(self);
    self->flushing = TRUE;
    if (self->sweep_wait)
        gst_clock_id_unschedule(self->sweep_wait);
    GST_OBJECT_UNLOCK(self);
    if (self->capture)
        self->capture->unlock();
    return TRUE;
}

static gboolean gst_cacti_src_unlock_stop(GstBaseSrc* base)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    GST_OBJECT_LOCK(self);
    self->flushing = FALSE;
    GST_OBJECT_UNLOCK(self);
    if (self->capture)
        self->capture->unlock_stop();
    return TRUE;
}

/* The latency is how long after its PTS (the trigger) a coded frame is pushed: the exposure, the
   readout and the transfer. It starts at the exposure and grows to the slowest frame seen. A frame
   may wait up to the timeout before it is an error, which bounds what the source may hold. */
static gboolean gst_cacti_src_query(GstBaseSrc* base, GstQuery* query)
{
    GstCactiSrc* self = GST_CACTI_SRC(base);
    if (GST_QUERY_TYPE(query) != GST_QUERY_LATENCY)
        return GST_BASE_SRC_CLASS(parent_class)->query(base, query);
    GST_OBJECT_LOCK(self);
    const GstClockTime min = self->latency;
    const GstClockTime max = min + (GstClockTime)self->timeout * GST_MSECOND;
    GST_OBJECT_UNLOCK(self);
    gst_query_set_latency(query, TRUE, min, max);
    GST_DEBUG_OBJECT(self, "latency %" GST_TIME_FORMAT, GST_TIME_ARGS(min));
    return TRUE;
}

static void note_delivery(GstCactiSrc* self, GstClockTime pts, GstClockTime arrival)
{
    if (!GST_CLOCK_TIME_IS_VALID(pts) || !GST_CLOCK_TIME_IS_VALID(arrival) || arrival <= pts)
        return;
    GST_OBJECT_LOCK(self);
    const GstClockTime old = self->latency;
    self->latency = std::max(self->latency, arrival - pts);
    const gboolean grew = self->latency > old + old / 10;
    GST_OBJECT_UNLOCK(self);
    if (grew)
        gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
}

/* Free-running, nothing marks when an exposure began; it ended about when its frame began to arrive.
   Arrival times carry the transfer's jitter (a frame held up behind a busy host arrives late), the
   camera's own timestamps do not. With them the end is the camera's time plus the smallest
   camera-to-arrival delay of the latest DELAY_WINDOW frames: the transfer that queued behind
   nothing. A window and not the whole run, so that the two clocks may drift apart; a camera whose
   clock went back (it was reset) starts the window again. Either way an exposure begins no earlier
   than the previous one ended. */
static GstClockTime free_running_start(GstCactiSrc* self, const CactiFrame& frame, GstClockTime arrival)
{
    if (!GST_CLOCK_TIME_IS_VALID(arrival))
        return GST_CLOCK_TIME_NONE;
    GstClockTime end = arrival;
    if (GST_CLOCK_TIME_IS_VALID(frame.device_time)) {
        if (GST_CLOCK_TIME_IS_VALID(self->last_device_time) && frame.device_time < self->last_device_time)
            self->delay_count = 0;
        self->last_device_time = frame.device_time;
        const gint64 delay = (gint64)arrival - (gint64)frame.device_time;
        self->delays[self->delay_count++ % DELAY_WINDOW] = delay;
        gint64 smallest = delay;
        for (guint i = 0; i < MIN(self->delay_count, (guint)DELAY_WINDOW); ++i)
            smallest = MIN(smallest, self->delays[i]);
        const gint64 estimate = (gint64)frame.device_time + smallest;  // never after the arrival
        end = estimate > 0 ? (GstClockTime)estimate : 0;
    }
    GstClockTime start = end > self->exposure_time ? end - self->exposure_time : 0;
    if (GST_CLOCK_TIME_IS_VALID(self->last_end))
        start = MAX(start, self->last_end);
    return start;
}

static GstFlowReturn gst_cacti_src_create(GstPushSrc* src, GstBuffer** out)
{
    GstCactiSrc* self = GST_CACTI_SRC(src);
    *out = NULL;
    if (!self->capture)
        return GST_FLOW_FLUSHING;
    for (;;) {
        GstClockTime triggered = GST_CLOCK_TIME_NONE;
        guint64 sweep = self->sweeps;
        GError* err = NULL;
        if (self->trigger_impl) {
            if (GST_CLOCK_TIME_IS_VALID(self->last_trigger) &&
                !wait_until(self, self->last_trigger + self->exposure_time))
                return GST_FLOW_FLUSHING;
            triggered = running_time_now(self);
            self->last_trigger = triggered;
            if (!self->trigger_impl->pulse(&err)) {
                POST_GERROR(self, err);
                g_clear_error(&err);
                return GST_FLOW_ERROR;
            }
            self->sweeps++;
        }
        CactiFrame frame;
        const CactiGrabResult result = self->capture->grab(frame, &err);
        if (result == CACTI_GRAB_FLUSHING)
            return GST_FLOW_FLUSHING;
        if (result == CACTI_GRAB_TIMEOUT || result == CACTI_GRAB_ERROR) {
            POST_GERROR(self, err);
            g_clear_error(&err);
            return GST_FLOW_ERROR;
        }
        if (!self->have_first) {
            self->have_first = TRUE;
            self->first_id = frame.frame_id;
        }
        if (result == CACTI_GRAB_LOST) {
            // Its id stays missing from the offsets: the next frame shows the gap.
            self->lost++;
            GST_DEBUG_OBJECT(self, "frame %" G_GUINT64_FORMAT " arrived incomplete, dropped", frame.frame_id);
            continue;
        }

        const GstClockTime arrival = running_time_now(self);
        if (!self->trigger_impl) {
            // Free-running: the stage swept once per frame the camera counted.
            triggered = free_running_start(self, frame, arrival);
            sweep = frame.frame_id - self->first_id;
        }
        GstBuffer* b = frame.buffer;
        GST_BUFFER_PTS(b) = triggered;
        GST_BUFFER_DTS(b) = GST_CLOCK_TIME_NONE;
        GST_BUFFER_DURATION(b) = self->exposure_time;
        GST_BUFFER_OFFSET(b) = frame.frame_id;
        GST_BUFFER_OFFSET_END(b) = frame.frame_id + 1;

        if (self->have_frame && frame.frame_id != self->last_id + 1) {
            GST_INFO_OBJECT(self, "frames %" G_GUINT64_FORMAT "..%" G_GUINT64_FORMAT " are missing",
                            self->last_id + 1, frame.frame_id - 1);
            GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_DISCONT);
            if (GST_CLOCK_TIME_IS_VALID(self->last_end) && GST_CLOCK_TIME_IS_VALID(triggered) &&
                triggered > self->last_end)
                gst_pad_push_event(GST_BASE_SRC_PAD(self),
                                   gst_event_new_gap(self->last_end, triggered - self->last_end));
        }
        self->have_frame = TRUE;
        self->last_id = frame.frame_id;
        self->last_end = GST_CLOCK_TIME_IS_VALID(triggered) ? triggered + self->exposure_time : GST_CLOCK_TIME_NONE;

        const GstCactiSweep direction = self->sweep_in_use == CACTI_SWEEP_BIDIRECTIONAL && (sweep % 2) == 1
                                            ? GST_CACTI_SWEEP_REVERSE
                                            : GST_CACTI_SWEEP_FORWARD;
        gst_buffer_add_cacti_capture_meta(b, frame.frame_id, triggered, self->exposure_time,
                                          (guint)self->capture->bit_depth(), (guint)self->frames_in_use, direction);
        note_delivery(self, triggered, arrival);
        GST_LOG_OBJECT(self, "frame %" G_GUINT64_FORMAT " at %" GST_TIME_FORMAT ", sweep %s", frame.frame_id,
                       GST_TIME_ARGS(triggered), direction == GST_CACTI_SWEEP_REVERSE ? "reverse" : "forward");
        *out = b;
        return GST_FLOW_OK;
    }
}

static void gst_cacti_src_set_property(GObject* object, guint prop_id, const GValue* value, GParamSpec* pspec)
{
    GstCactiSrc* self = GST_CACTI_SRC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_BACKEND:
        self->backend = g_value_get_enum(value);
        break;
    case PROP_CAMERA:
        g_free(self->camera);
        self->camera = g_value_dup_string(value);
        break;
    case PROP_DEVICE:
        g_free(self->device);
        self->device = g_value_dup_string(value);
        break;
    case PROP_EXPOSURE:
        self->exposure = g_value_get_double(value);
        break;
    case PROP_GAIN:
        self->gain = g_value_get_double(value);
        break;
    case PROP_PIXEL_FORMAT:
        self->pixel_format = g_value_get_enum(value);
        break;
    case PROP_ROI_X:
        self->roi_x = g_value_get_int(value);
        break;
    case PROP_ROI_Y:
        self->roi_y = g_value_get_int(value);
        break;
    case PROP_ROI_WIDTH:
        self->roi_width = g_value_get_int(value);
        break;
    case PROP_ROI_HEIGHT:
        self->roi_height = g_value_get_int(value);
        break;
    case PROP_TRIGGER:
        self->trigger = g_value_get_enum(value);
        break;
    case PROP_TRIGGER_SOURCE:
        g_free(self->trigger_source);
        self->trigger_source = g_value_dup_string(value);
        break;
    case PROP_GPIO_CHIP:
        g_free(self->gpio_chip);
        self->gpio_chip = g_value_dup_string(value);
        break;
    case PROP_GPIO_LINE:
        self->gpio_line = g_value_get_uint(value);
        break;
    case PROP_PULSE_WIDTH:
        self->pulse_width = g_value_get_uint(value);
        break;
    case PROP_ACTIVE_LOW:
        self->active_low = g_value_get_boolean(value);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        self->frames = g_value_get_int(value);
        break;
    case PROP_TIMEOUT:
        self->timeout = g_value_get_uint(value);
        break;
    case PROP_SWEEP:
        self->sweep = g_value_get_enum(value);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_src_get_property(GObject* object, guint prop_id, GValue* value, GParamSpec* pspec)
{
    GstCactiSrc* self = GST_CACTI_SRC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_BACKEND:
        g_value_set_enum(value, self->backend);
        break;
    case PROP_CAMERA:
        g_value_set_string(value, self->camera);
        break;
    case PROP_DEVICE:
        g_value_set_string(value, self->device);
        break;
    case PROP_EXPOSURE:
        g_value_set_double(value, self->exposure);
        break;
    case PROP_GAIN:
        g_value_set_double(value, self->gain);
        break;
    case PROP_PIXEL_FORMAT:
        g_value_set_enum(value, self->pixel_format);
        break;
    case PROP_ROI_X:
        g_value_set_int(value, self->roi_x);
        break;
    case PROP_ROI_Y:
        g_value_set_int(value, self->roi_y);
        break;
    case PROP_ROI_WIDTH:
        g_value_set_int(value, self->roi_width);
        break;
    case PROP_ROI_HEIGHT:
        g_value_set_int(value, self->roi_height);
        break;
    case PROP_TRIGGER:
        g_value_set_enum(value, self->trigger);
        break;
    case PROP_TRIGGER_SOURCE:
        g_value_set_string(value, self->trigger_source);
        break;
    case PROP_GPIO_CHIP:
        g_value_set_string(value, self->gpio_chip);
        break;
    case PROP_GPIO_LINE:
        g_value_set_uint(value, self->gpio_line);
        break;
    case PROP_PULSE_WIDTH:
        g_value_set_uint(value, self->pulse_width);
        break;
    case PROP_ACTIVE_LOW:
        g_value_set_boolean(value, self->active_low);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        g_value_set_int(value, self->frames);
        break;
    case PROP_TIMEOUT:
        g_value_set_uint(value, self->timeout);
        break;
    case PROP_SWEEP:
        g_value_set_enum(value, self->sweep);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_src_finalize(GObject* object)
{
    GstCactiSrc* self = GST_CACTI_SRC(object);
    release(self);
    g_free(self->camera);
    g_free(self->device);
    g_free(self->trigger_source);
    g_free(self->gpio_chip);
    G_OBJECT_CLASS(parent_class)->finalize(object);
}

static void gst_cacti_src_class_init(GstCactiSrcClass* klass)
{
    GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
    GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
    GstBaseSrcClass* base_class = GST_BASE_SRC_CLASS(klass);
    GstPushSrcClass* push_class = GST_PUSH_SRC_CLASS(klass);

    GST_DEBUG_CATEGORY_INIT(gst_cacti_src_debug, "cactisrc", 0, "cacti camera source");

    gobject_class->set_property = gst_cacti_src_set_property;
    gobject_class->get_property = gst_cacti_src_get_property;
    gobject_class->finalize = gst_cacti_src_finalize;

    // The camera is configured once, on READY→PAUSED.
    const GParamFlags ready = (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    g_object_class_install_property(
        gobject_class, PROP_BACKEND,
        g_param_spec_enum("backend", "Backend", "How the camera is reached: aravis (camera) or v4l2 (device)",
                          gst_cacti_src_backend_get_type(), DEFAULT_BACKEND, ready));
    g_object_class_install_property(
        gobject_class, PROP_CAMERA,
        g_param_spec_string("camera", "Camera",
                            "Aravis camera id, e.g. Aravis-Fake-BAR01 (arv-tool-0.8 lists them); "
                            "empty: the first camera found",
                            NULL, ready));
    g_object_class_install_property(
        gobject_class, PROP_DEVICE,
        g_param_spec_string("device", "Device", "V4L2 device, with backend=v4l2", DEFAULT_DEVICE, ready));
    g_object_class_install_property(
        gobject_class, PROP_EXPOSURE,
        g_param_spec_double("exposure", "Exposure",
                            "Exposure time in µs (0 to 10 s), which one stage sweep spans; 0 keeps the camera's",
                            0.0, 1e7, DEFAULT_EXPOSURE, ready));
    g_object_class_install_property(
        gobject_class, PROP_GAIN,
        g_param_spec_double("gain", "Gain", "Gain in the camera's units (GenICam Gain, V4L2 gain control); "
                            "-1 keeps the camera's",
                            -1.0, 1000.0, DEFAULT_GAIN, ready));
    g_object_class_install_property(
        gobject_class, PROP_PIXEL_FORMAT,
        g_param_spec_enum("pixel-format", "Pixel format",
                          "Sensor pixel format: mono8 (GRAY8), mono12 or mono16 (GRAY16_LE)",
                          gst_cacti_src_pixel_format_get_type(), DEFAULT_PIXEL_FORMAT, ready));
    g_object_class_install_property(
        gobject_class, PROP_ROI_X,
        g_param_spec_int("roi-x", "Region x", "Left edge of the region of interest in sensor pixels (0 to 65535)",
                         0, 65535, 0, ready));
    g_object_class_install_property(
        gobject_class, PROP_ROI_Y,
        g_param_spec_int("roi-y", "Region y", "Top edge of the region of interest in sensor pixels (0 to 65535)",
                         0, 65535, 0, ready));
    g_object_class_install_property(
        gobject_class, PROP_ROI_WIDTH,
        g_param_spec_int("roi-width", "Region width",
                         "Width of the region of interest in pixels (0 to 65535); 0: to the sensor's edge, or "
                         "the camera's current size when no region is set",
                         0, 65535, 0, ready));
    g_object_class_install_property(
        gobject_class, PROP_ROI_HEIGHT,
        g_param_spec_int("roi-height", "Region height",
                         "Height of the region of interest in pixels (0 to 65535); 0: to the sensor's edge, or "
                         "the camera's current size when no region is set",
                         0, 65535, 0, ready));
    g_object_class_install_property(
        gobject_class, PROP_TRIGGER,
        g_param_spec_enum("trigger", "Trigger", "What starts each exposure and stage sweep",
                          gst_cacti_src_trigger_get_type(), DEFAULT_TRIGGER, ready));
    g_object_class_install_property(
        gobject_class, PROP_TRIGGER_SOURCE,
        g_param_spec_string("trigger-source", "Trigger source",
                            "The camera input the GPIO line is wired to (GenICam TriggerSource), with "
                            "trigger=gpio and backend=aravis",
                            DEFAULT_TRIGGER_SOURCE, ready));
    g_object_class_install_property(
        gobject_class, PROP_GPIO_CHIP,
        g_param_spec_string("gpio-chip", "GPIO chip",
                            "GPIO chip of the trigger line, with trigger=gpio: a name (gpiochip0), a path "
                            "(/dev/gpiochip0), a number or a label",
                            DEFAULT_GPIO_CHIP, ready));
    g_object_class_install_property(
        gobject_class, PROP_GPIO_LINE,
        g_param_spec_uint("gpio-line", "GPIO line", "Offset of the trigger line on gpio-chip (0 to 65535)", 0,
                          65535, DEFAULT_GPIO_LINE, ready));
    g_object_class_install_property(
        gobject_class, PROP_PULSE_WIDTH,
        g_param_spec_uint("pulse-width", "Pulse width",
                          "Width of the GPIO trigger pulse in µs (1 to 1000000); the edge into the active "
                          "level is the trigger",
                          1, 1000000, DEFAULT_PULSE_WIDTH, ready));
    g_object_class_install_property(
        gobject_class, PROP_ACTIVE_LOW,
        g_param_spec_boolean("active-low", "Active low", "The GPIO trigger pulse is low (the line idles high)",
                             DEFAULT_ACTIVE_LOW, ready));
    g_object_class_install_property(
        gobject_class, PROP_FRAMES_PER_EXPOSURE,
        g_param_spec_int("frames-per-exposure", "Frames per exposure",
                         "T, the stage positions one sweep spans (2 to 1024), carried in the capture meta for "
                         "cactidec to check against its mask; 0: not given, nothing to check",
                         0, 1024, DEFAULT_FRAMES, ready));
    g_object_class_install_property(
        gobject_class, PROP_TIMEOUT,
        g_param_spec_uint("timeout", "Timeout",
                          "How long to wait for a frame, in ms (1 to 3600000), before the stream fails", 1,
                          3600000, DEFAULT_TIMEOUT, ready));
    g_object_class_install_property(
        gobject_class, PROP_SWEEP,
        g_param_spec_enum("sweep", "Sweep", "How the stage returns between exposures",
                          gst_cacti_src_sweep_get_type(), DEFAULT_SWEEP, ready));

    gst_element_class_set_static_metadata(element_class, "Cacti camera source", "Source/Video",
                                          "Triggers the mask stage and the camera of a coded-aperture "
                                          "compressive temporal imaging camera, and grabs its coded frames",
                                          "the cacti authors");
    gst_element_class_add_static_pad_template(element_class, &src_template);

    base_class->start = GST_DEBUG_FUNCPTR(gst_cacti_src_start);
    base_class->stop = GST_DEBUG_FUNCPTR(gst_cacti_src_stop);
    base_class->get_caps = GST_DEBUG_FUNCPTR(gst_cacti_src_get_caps);
    base_class->unlock = GST_DEBUG_FUNCPTR(gst_cacti_src_unlock);
    base_class->unlock_stop = GST_DEBUG_FUNCPTR(gst_cacti_src_unlock_stop);
    base_class->query = GST_DEBUG_FUNCPTR(gst_cacti_src_query);
    push_class->create = GST_DEBUG_FUNCPTR(gst_cacti_src_create);

    gst_type_mark_as_plugin_api(gst_cacti_src_backend_get_type(), (GstPluginAPIFlags)0);
    gst_type_mark_as_plugin_api(gst_cacti_src_trigger_get_type(), (GstPluginAPIFlags)0);
    gst_type_mark_as_plugin_api(gst_cacti_src_pixel_format_get_type(), (GstPluginAPIFlags)0);
    gst_type_mark_as_plugin_api(gst_cacti_src_sweep_get_type(), (GstPluginAPIFlags)0);
}

static void gst_cacti_src_init(GstCactiSrc* self)
{
    self->backend = DEFAULT_BACKEND;
    self->camera = NULL;
    self->device = g_strdup(DEFAULT_DEVICE);
    self->exposure = DEFAULT_EXPOSURE;
    self->gain = DEFAULT_GAIN;
    self->pixel_format = DEFAULT_PIXEL_FORMAT;
    self->roi_x = self->roi_y = self->roi_width = self->roi_height = 0;
    self->trigger = DEFAULT_TRIGGER;
    self->trigger_source = g_strdup(DEFAULT_TRIGGER_SOURCE);
    self->gpio_chip = g_strdup(DEFAULT_GPIO_CHIP);
    self->gpio_line = DEFAULT_GPIO_LINE;
    self->pulse_width = DEFAULT_PULSE_WIDTH;
    self->active_low = DEFAULT_ACTIVE_LOW;
    self->frames = DEFAULT_FRAMES;
    self->timeout = DEFAULT_TIMEOUT;
    self->sweep = DEFAULT_SWEEP;
    self->capture = NULL;
    self->trigger_impl = NULL;
    self->frames_in_use = DEFAULT_FRAMES;
    self->sweep_in_use = DEFAULT_SWEEP;
    self->exposure_time = 0;
    self->sweeps = 0;
    self->have_frame = self->have_first = FALSE;
    self->first_id = self->last_id = 0;
    self->last_end = GST_CLOCK_TIME_NONE;
    self->last_trigger = GST_CLOCK_TIME_NONE;
    self->lost = 0;
    self->delay_count = 0;
    self->last_device_time = GST_CLOCK_TIME_NONE;
    self->sweep_wait = NULL;
    self->flushing = FALSE;
    self->latency = 0;
    gst_base_src_set_live(GST_BASE_SRC(self), TRUE);
    gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
}
