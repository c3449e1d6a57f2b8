// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Every Aravis call of the plugin is in this file.

#include "gstcactiaravis.h"

#include <arv.h>

#include <cstring>
#include <string>

GST_DEBUG_CATEGORY_STATIC(gst_cacti_aravis_debug);
#define GST_CAT_DEFAULT gst_cacti_aravis_debug

namespace {

// Buffers queued in the stream: enough to ride out a slow downstream for a few frames.
const int kStreamBuffers = 8;
// A wait for a frame is cut into slices this long, so that unlock() is seen within one slice.
const guint64 kWaitSliceUs = 20000;

const char* pixel_format_name(CactiPixelFormat f)
{
    switch (f) {
    case CACTI_PIXEL_MONO12:
        return "Mono12";
    case CACTI_PIXEL_MONO16:
        return "Mono16";
    default:
        return "Mono8";
    }
}

// The available entries of an enumeration feature, comma separated, for error messages.
std::string available_entries(ArvCamera* camera, const char* feature)
{
    guint n = 0;
    GError* err = NULL;
    const char** entries = arv_camera_dup_available_enumerations_as_strings(camera, feature, &n, &err);
    std::string list;
    for (guint i = 0; entries && i < n; ++i)
        list += (i ? ", " : "") + std::string(entries[i]);
    g_free(entries);
    g_clear_error(&err);
    return list.empty() ? "none" : list;
}

class AravisCapture : public CactiCapture
{
public:
    explicit AravisCapture(const CactiCaptureSettings& settings) : settings_(settings) {}

    ~AravisCapture() override
    {
        stop();
        g_clear_object(&stream_);
        g_clear_object(&camera_);
    }

    gboolean open(GError** error)
    {
        const char* id = settings_.camera.empty() ? NULL : settings_.camera.c_str();
        GError* err = NULL;
        camera_ = arv_camera_new(id, &err);
        if (!camera_) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                        "Aravis camera \"%s\" not found (%s)", id ? id : "(first camera)",
                        err ? err->message : "no such device");
            g_clear_error(&err);
            return FALSE;
        }
        name_ = settings_.camera.empty() ? std::string(arv_camera_get_device_id(camera_, NULL) ?: "camera")
                                         : settings_.camera;
        return configure(error);
    }

    gint width() const override { return width_; }
    gint height() const override { return height_; }
    GstVideoFormat format() const override
    {
        return settings_.format == CACTI_PIXEL_MONO8 ? GST_VIDEO_FORMAT_GRAY8 : GST_VIDEO_FORMAT_GRAY16_LE;
    }
    gint bit_depth() const override
    {
        return settings_.format == CACTI_PIXEL_MONO8 ? 8 : settings_.format == CACTI_PIXEL_MONO12 ? 12 : 16;
    }
    double exposure_us() const override { return exposure_us_; }

    gboolean start(GError** error) override
    {
        GError* err = NULL;
        stream_ = arv_camera_create_stream(camera_, NULL, NULL, &err);
        if (!stream_)
            return fail(error, GST_RESOURCE_ERROR_OPEN_READ, "cannot open the stream", err);
        // The default socket buffer drops most frames of a GigE Vision stream once they exceed it;
        // "auto" sizes it to the payload.
        if (ARV_IS_GV_STREAM(stream_))
            g_object_set(stream_, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, NULL);
        const guint payload = arv_camera_get_payload(camera_, &err);
        if (err)
            return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot read PayloadSize", err);
        for (int i = 0; i < kStreamBuffers; ++i)
            arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload));
        arv_camera_start_acquisition(camera_, &err);
        if (err)
            return fail(error, GST_RESOURCE_ERROR_OPEN_READ, "cannot start the acquisition", err);
        acquiring_ = TRUE;
        last_raw_id_ = 0;
        have_id_ = FALSE;
        GST_INFO("%s: acquiring %dx%d %s, payload %u", name_.c_str(), width_, height_,
                 pixel_format_name(settings_.format), payload);
        return TRUE;
    }

    void stop() override
    {
        if (acquiring_ && camera_) {
            GError* err = NULL;
            arv_camera_stop_acquisition(camera_, &err);
            if (err)
                GST_WARNING("%s: stopping the acquisition: %s", name_.c_str(), err->message);
            g_clear_error(&err);
        }
        acquiring_ = FALSE;
        // The stream's thread and its buffers go with it.
        g_clear_object(&stream_);
    }

    gboolean software_trigger(GError** error) override
    {
        GError* err = NULL;
        arv_camera_software_trigger(camera_, &err);
        if (err)
            return fail(error, GST_RESOURCE_ERROR_WRITE, "TriggerSoftware failed", err);
        return TRUE;
    }

    CactiGrabResult grab(CactiFrame& frame, GError** error) override
    {
        const gint64 deadline = g_get_monotonic_time() + (gint64)settings_.timeout_ms * 1000;
        for (;;) {
            if (g_atomic_int_get(&flushing_))
                return CACTI_GRAB_FLUSHING;
            ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, kWaitSliceUs);
            if (b)
                return take(b, frame, error);
            if (g_get_monotonic_time() >= deadline) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                            "No frame from camera \"%s\" within %u ms", name_.c_str(), settings_.timeout_ms);
                return CACTI_GRAB_TIMEOUT;
            }
        }
    }

    void unlock() override { g_atomic_int_set(&flushing_, 1); }
    void unlock_stop() override { g_atomic_int_set(&flushing_, 0); }

private:
    gboolean fail(GError** error, GstResourceError code, const char* what, GError* cause)
    {
        g_set_error(error, GST_RESOURCE_ERROR, code, "Camera \"%s\": %s: %s", name_.c_str(), what,
                    cause ? cause->message : "unknown error");
        g_clear_error(&cause);
        return FALSE;
    }

    gboolean require(const char* feature, GError** error)
    {
        if (arv_camera_is_feature_available(camera_, feature, NULL))
            return TRUE;
        g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                    "Camera \"%s\" has no GenICam feature %s", name_.c_str(), feature);
        return FALSE;
    }

    gboolean set_enum(const char* feature, const char* value, GError** error)
    {
        if (!require(feature, error))
            return FALSE;
        if (!arv_camera_is_enumeration_entry_available(camera_, feature, value, NULL)) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "Camera \"%s\" does not offer %s %s (it offers %s)", name_.c_str(), feature, value,
                        available_entries(camera_, feature).c_str());
            return FALSE;
        }
        GError* err = NULL;
        arv_camera_set_string(camera_, feature, value, &err);
        if (err)
            return fail(error, GST_RESOURCE_ERROR_SETTINGS, (std::string("cannot set ") + feature).c_str(), err);
        return TRUE;
    }

    gboolean configure(GError** error)
    {
        GError* err = NULL;
        if (!set_enum("PixelFormat", pixel_format_name(settings_.format), error))
            return FALSE;
        if (settings_.roi_x || settings_.roi_y || settings_.roi_width || settings_.roi_height) {
            gint sw = 0, sh = 0;
            arv_camera_get_sensor_size(camera_, &sw, &sh, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot read the sensor size", err);
            const gint w = settings_.roi_width ? settings_.roi_width : sw - settings_.roi_x;
            const gint h = settings_.roi_height ? settings_.roi_height : sh - settings_.roi_y;
            if (settings_.roi_x < 0 || settings_.roi_y < 0 || w <= 0 || h <= 0 || settings_.roi_x + w > sw ||
                settings_.roi_y + h > sh) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "Camera \"%s\": the region %dx%d at (%d, %d) does not fit its %dx%d sensor",
                            name_.c_str(), w, h, settings_.roi_x, settings_.roi_y, sw, sh);
                return FALSE;
            }
            arv_camera_set_region(camera_, settings_.roi_x, settings_.roi_y, w, h, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot set the region", err);
            gint x = 0, y = 0;
            arv_camera_get_region(camera_, &x, &y, &width_, &height_, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot read the region", err);
            // A camera rounds a region to its increments; a coded frame must match the mask's pixels.
            if (width_ != w || height_ != h || x != settings_.roi_x || y != settings_.roi_y) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "Camera \"%s\" set the region %dx%d at (%d, %d), not %dx%d at (%d, %d) as asked "
                            "(check its increments)",
                            name_.c_str(), width_, height_, x, y, w, h, settings_.roi_x, settings_.roi_y);
                return FALSE;
            }
        } else {
            gint x = 0, y = 0;
            arv_camera_get_region(camera_, &x, &y, &width_, &height_, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot read the region", err);
        }

        if (settings_.exposure_us > 0) {
            if (!arv_camera_is_exposure_time_available(camera_, NULL)) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "Camera \"%s\" has no GenICam feature ExposureTime or ExposureTimeAbs",
                            name_.c_str());
                return FALSE;
            }
            arv_camera_set_exposure_time(camera_, settings_.exposure_us, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot set the exposure time", err);
        }
        exposure_us_ = arv_camera_is_exposure_time_available(camera_, NULL)
                           ? arv_camera_get_exposure_time(camera_, NULL)
                           : settings_.exposure_us;
        if (settings_.gain >= 0) {
            if (!require("Gain", error))
                return FALSE;
            arv_camera_set_gain(camera_, settings_.gain, &err);
            if (err)
                return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot set Gain", err);
        }

        arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
        if (err)
            return fail(error, GST_RESOURCE_ERROR_SETTINGS, "cannot set AcquisitionMode Continuous", err);
        // Each trigger starts one frame's exposure.
        if (arv_camera_is_feature_available(camera_, "TriggerSelector", NULL) &&
            arv_camera_is_enumeration_entry_available(camera_, "TriggerSelector", "FrameStart", NULL))
            arv_camera_set_string(camera_, "TriggerSelector", "FrameStart", NULL);
        if (settings_.trigger == CACTI_TRIGGER_NONE) {
            // A camera without TriggerMode is free-running already.
            if (arv_camera_is_feature_available(camera_, "TriggerMode", NULL) &&
                !set_enum("TriggerMode", "Off", error))
                return FALSE;
        } else {
            const char* source =
                settings_.trigger == CACTI_TRIGGER_SOFTWARE ? "Software" : settings_.trigger_source.c_str();
            if (!set_enum("TriggerMode", "On", error) || !set_enum("TriggerSource", source, error))
                return FALSE;
            if (settings_.trigger == CACTI_TRIGGER_SOFTWARE && !require("TriggerSoftware", error))
                return FALSE;
        }
        GST_INFO("%s: %dx%d %s, exposure %.1f us, trigger %d", name_.c_str(), width_, height_,
                 pixel_format_name(settings_.format), exposure_us_, (int)settings_.trigger);
        return TRUE;
    }

    // GigE Vision block ids count 1..65535 and wrap to 1 (0 is never used); larger ids do not wrap.
    guint64 unwrap(guint64 raw)
    {
        if (!have_id_) {
            have_id_ = TRUE;
            frame_id_ = raw;
        } else if (raw <= 65535 && last_raw_id_ <= 65535) {
            frame_id_ += (raw + 65535 - last_raw_id_) % 65535;
        } else {
            frame_id_ += raw - last_raw_id_;
        }
        last_raw_id_ = raw;
        return frame_id_;
    }

    CactiGrabResult take(ArvBuffer* b, CactiFrame& frame, GError** error)
    {
        frame.frame_id = unwrap(arv_buffer_get_frame_id(b));
        const guint64 stamp = arv_buffer_get_timestamp(b);
        frame.device_time = stamp != 0 ? (GstClockTime)stamp : GST_CLOCK_TIME_NONE;
        if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS) {
            GST_DEBUG("%s: frame %" G_GUINT64_FORMAT " incomplete (status %d)", name_.c_str(), frame.frame_id,
                      (int)arv_buffer_get_status(b));
            arv_stream_push_buffer(stream_, b);
            return CACTI_GRAB_LOST;
        }
        size_t size = 0;
        const guint8* data = (const guint8*)arv_buffer_get_image_data(b, &size);
        const gint w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
        const gsize row = (gsize)width_ * (bit_depth() > 8 ? 2 : 1);
        if (w != width_ || h != height_ || size < row * height_) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                        "Camera \"%s\" sent a %dx%d frame of %zu bytes, not %dx%d as configured", name_.c_str(),
                        w, h, size, width_, height_);
            arv_stream_push_buffer(stream_, b);
            return CACTI_GRAB_ERROR;
        }
        // A copy: Aravis refills the ArvBuffer as soon as it is back in the stream.
        frame.buffer = gst_buffer_new_memdup(data, row * height_);
        arv_stream_push_buffer(stream_, b);
        return CACTI_GRAB_OK;
    }

    CactiCaptureSettings settings_;
    std::string name_;
    ArvCamera* camera_ = NULL;
    ArvStream* stream_ = NULL;
    gint width_ = 0, height_ = 0;
    double exposure_us_ = 0;
    gboolean acquiring_ = FALSE;
    gint flushing_ = 0;
    gboolean have_id_ = FALSE;
    guint64 last_raw_id_ = 0, frame_id_ = 0;
};

}  // namespace

std::unique_ptr<CactiCapture> cacti_capture_new_aravis(const CactiCaptureSettings& settings, GError** error)
{
    static gsize debug_once = 0;
    if (g_once_init_enter(&debug_once)) {
        GST_DEBUG_CATEGORY_INIT(gst_cacti_aravis_debug, "cactiaravis", 0, "cacti Aravis capture");
        g_once_init_leave(&debug_once, 1);
    }
    std::unique_ptr<AravisCapture> capture(new AravisCapture(settings));
    if (!capture->open(error))
        return NULL;
    return std::unique_ptr<CactiCapture>(capture.release());
}
