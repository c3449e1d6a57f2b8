// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cacticapturelog
 * @title: cacticapturelog
 * @see_also: cactisrc, cactienc
 *
 * Writes the capture meta of every coded frame that passes to a sidecar file, and passes the
 * frames on untouched. Put it where a recording of the coded frames is written, so that the file
 * has one line per written frame, in the same order: the frame's index from 0, the camera's frame
 * id, the trigger time, the exposure, the bit depth, T and the sweep direction
 * (cv::cacti::CaptureLogWriter; doc/batch.md gives the format). Together with the mask or the
 * calibration file, the frames and this log are all that `cacti-batch` needs to reconstruct them.
 *
 * #cactisrc and #cactienc attach the meta. A frame without it is a STREAM error that names the
 * frame, since a log with a hole would pair the wrong masks with every frame after it. A log that
 * cannot be created is a RESOURCE error at start. Each line is flushed as it is written: a
 * recording that is killed keeps a log of what it wrote.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=300 ! video/x-raw,format=GRAY8,width=320,height=240,framerate=300/1 !
 *     cactienc frames-per-exposure=10 ! video/x-raw,format=GRAY16_LE ! cacticapturelog location=rec/capture.csv !
 *     videoconvert ! video/x-raw,format=GRAY16_BE ! pngenc ! multifilesink location=rec/coded_%05d.png
 * ]| Thirty 16-bit coded PNGs and their capture log.
 */

#include "gstcacticapturelog.h"

#include <string>

#include <opencv2/cacti/capture_log.hpp>

#include "gstcacticapturemeta.h"

GST_DEBUG_CATEGORY_STATIC(gst_cacti_capture_log_debug);
#define GST_CAT_DEFAULT gst_cacti_capture_log_debug

enum { PROP_0, PROP_LOCATION };

struct _GstCactiCaptureLog
{
    GstBaseTransform parent;

    gchar* location;
    cv::cacti::CaptureLogWriter* writer;  // open between start and stop
    gint64 index;                         // frames written to the log since start
};

G_DEFINE_TYPE(GstCactiCaptureLog, gst_cacti_capture_log, GST_TYPE_BASE_TRANSFORM)

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-raw, format = (string) { GRAY8, GRAY16_LE }"));
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-raw, format = (string) { GRAY8, GRAY16_LE }"));

static gboolean gst_cacti_capture_log_start(GstBaseTransform* trans)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(trans);
    if (!self->location || !*self->location) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No capture log file given."), ("set location=FILE"));
        return FALSE;
    }
    self->writer = new cv::cacti::CaptureLogWriter();
    try {
        self->writer->open(self->location);
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_WRITE, ("Cannot create the capture log \"%s\".", self->location),
                          ("%s", e.err.c_str()));
        delete self->writer;
        self->writer = NULL;
        return FALSE;
    }
    self->index = 0;
    return TRUE;
}

static gboolean gst_cacti_capture_log_stop(GstBaseTransform* trans)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(trans);
    delete self->writer;
    self->writer = NULL;
    return TRUE;
}

static GstFlowReturn gst_cacti_capture_log_transform_ip(GstBaseTransform* trans, GstBuffer* buffer)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(trans);
    const GstCactiCaptureMeta* meta = gst_buffer_get_cacti_capture_meta(buffer);
    if (!meta) {
        GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("Frame %" G_GINT64_FORMAT " carries no capture meta.", self->index),
                          ("cacticapturelog goes after cactisrc or cactienc, which attach it"));
        return GST_FLOW_ERROR;
    }
    cv::cacti::CaptureRecord record;
    record.index = self->index;
    record.frameId = meta->frame_id;
    record.triggerTimeNs = GST_CLOCK_TIME_IS_VALID(meta->trigger_time) ? (int64)meta->trigger_time : -1;
    record.exposureNs = GST_CLOCK_TIME_IS_VALID(meta->exposure) ? (int64)meta->exposure : -1;
    record.bitDepth = (int)meta->bit_depth;
    record.frames = (int)meta->frames;
    record.reverse = meta->direction == GST_CACTI_SWEEP_REVERSE;
    if (record.frames < 1) {
        GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("Frame %" G_GINT64_FORMAT " does not say its T.", self->index),
                          ("set the source's frames-per-exposure, so that the log can give it"));
        return GST_FLOW_ERROR;
    }
    try {
        self->writer->write(record);
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("Cannot write the capture log \"%s\".", self->location),
                          ("%s", e.err.c_str()));
        return GST_FLOW_ERROR;
    }
    self->index++;
    return GST_FLOW_OK;
}

static void gst_cacti_capture_log_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(object);
    switch (id) {
    case PROP_LOCATION:
        GST_OBJECT_LOCK(self);
        g_free(self->location);
        self->location = g_value_dup_string(value);
        GST_OBJECT_UNLOCK(self);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
        break;
    }
}

static void gst_cacti_capture_log_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(object);
    switch (id) {
    case PROP_LOCATION:
        GST_OBJECT_LOCK(self);
        g_value_set_string(value, self->location);
        GST_OBJECT_UNLOCK(self);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
        break;
    }
}

static void gst_cacti_capture_log_finalize(GObject* object)
{
    GstCactiCaptureLog* self = GST_CACTI_CAPTURE_LOG(object);
    delete self->writer;
    g_free(self->location);
    G_OBJECT_CLASS(gst_cacti_capture_log_parent_class)->finalize(object);
}

static void gst_cacti_capture_log_class_init(GstCactiCaptureLogClass* klass)
{
    GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
    GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
    GstBaseTransformClass* trans_class = GST_BASE_TRANSFORM_CLASS(klass);

    GST_DEBUG_CATEGORY_INIT(gst_cacti_capture_log_debug, "cacticapturelog", 0, "cacti capture log (sidecar)");

    gobject_class->set_property = gst_cacti_capture_log_set_property;
    gobject_class->get_property = gst_cacti_capture_log_get_property;
    gobject_class->finalize = gst_cacti_capture_log_finalize;

    g_object_class_install_property(
        gobject_class, PROP_LOCATION,
        g_param_spec_string("location", "Location", "The capture log to write (CSV, one line per frame)", NULL,
                            (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));

    gst_element_class_set_static_metadata(element_class, "Cacti capture log", "Filter/Video",
                                          "Writes each coded frame's capture meta (frame id, trigger time, sweep "
                                          "direction) to a sidecar file and passes the frame on",
                                          "the cacti authors");
    gst_element_class_add_static_pad_template(element_class, &sink_template);
    gst_element_class_add_static_pad_template(element_class, &src_template);

    trans_class->passthrough_on_same_caps = FALSE;
    trans_class->start = GST_DEBUG_FUNCPTR(gst_cacti_capture_log_start);
    trans_class->stop = GST_DEBUG_FUNCPTR(gst_cacti_capture_log_stop);
    trans_class->transform_ip = GST_DEBUG_FUNCPTR(gst_cacti_capture_log_transform_ip);
}

static void gst_cacti_capture_log_init(GstCactiCaptureLog* self)
{
    self->location = NULL;
    self->writer = NULL;
    self->index = 0;
    // The frames pass as they are; the element only reads their meta.
    gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
    gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), FALSE);
}
