// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cacticamera
 * @title: cacticamera
 * @see_also: cactisrc, cactidec
 *
 * The whole live camera in one element: `cactisrc ! queue ! cactidec ! queue`, with the properties a
 * user sets on a camera. Its source pad gives the reconstructed video at T times the coded frame rate.
 *
 * The queue holds at most two coded frames. With a trigger (software or gpio) it blocks when full,
 * so the next exposure is triggered only when the decoder can take it and no frame is lost; the
 * camera then runs at the decoder's pace. With trigger=none the camera runs free, and the queue
 * drops the oldest coded frame (leaky=downstream) rather than falling behind.
 *
 * The second queue holds two exposures' sub-frames (2 × frames-per-exposure). A synchronised sink
 * holds each sub-frame until its time, so without it the decoder would wait for the sink to take
 * the last sub-frame of one exposure before it could start on the next, and the first sub-frame
 * of every exposure would come a whole solve late, whatever latency it reported.
 *
 * Every property is the same-named property of cactisrc or cactidec (frames-per-exposure is set on
 * both); see those elements for their meaning.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 cacticamera camera=Aravis-Fake-BAR01 trigger=software num-buffers=5 ! fakesink
 * ]| Five exposures of Aravis's fake GigE Vision camera, 50 frames out.
 * |[
 * gst-launch-1.0 cacticamera camera=MyVendor-1234 trigger=gpio gpio-line=17 location=calibration.yml
 *     time-budget=0.01 ! videoconvert ! autovideosink
 * ]| The live camera with its calibration, each coded frame solved within 10 ms.
 */

#include "gstcacticamera.h"

#include "gstcacticapture.h"
#include "gstcactidec.h"
#include "gstcactisrc.h"

GST_DEBUG_CATEGORY_STATIC(gst_cacti_camera_debug);
#define GST_CAT_DEFAULT gst_cacti_camera_debug

// Where each property of the bin goes.
enum ProxyTarget { TO_SOURCE = 1, TO_DECODER = 2, TO_BOTH = 3 };

struct ProxiedProperty
{
    const char* name;
    ProxyTarget target;
};

// Property ids are 1 + the index in this table.
static const ProxiedProperty kProxied[] = {
    {"backend", TO_SOURCE},        {"camera", TO_SOURCE},
    {"device", TO_SOURCE},         {"trigger", TO_SOURCE},
    {"trigger-source", TO_SOURCE}, {"gpio-chip", TO_SOURCE},
    {"gpio-line", TO_SOURCE},      {"pulse-width", TO_SOURCE},
    {"active-low", TO_SOURCE},     {"exposure", TO_SOURCE},
    {"gain", TO_SOURCE},           {"pixel-format", TO_SOURCE},
    {"roi-x", TO_SOURCE},          {"roi-y", TO_SOURCE},
    {"roi-width", TO_SOURCE},      {"roi-height", TO_SOURCE},
    {"sweep", TO_SOURCE},          {"timeout", TO_SOURCE},
    {"num-buffers", TO_SOURCE},    {"frames-per-exposure", TO_BOTH},
    {"location", TO_DECODER},      {"solver", TO_DECODER},
    {"iterations", TO_DECODER},    {"lambda", TO_DECODER},
    {"parameters", TO_DECODER},    {"time-budget", TO_DECODER},
    {"n-threads", TO_DECODER},     {"input-bit-depth", TO_DECODER},
};
static const guint kProxiedCount = G_N_ELEMENTS(kProxied);

struct _GstCactiCamera
{
    GstBin parent;
    GstElement* source;
    GstElement* queue;
    GstElement* decoder;
    GstElement* output;  // the queue after the decoder
};

#define gst_cacti_camera_parent_class parent_class
G_DEFINE_TYPE(GstCactiCamera, gst_cacti_camera, GST_TYPE_BIN);

/* A property of the bin that mirrors @p child: same name, type, range, default and flags. Reading
   it from the child's class keeps one home for each property's blurb and range. */
static GParamSpec* mirror_pspec(GParamSpec* child)
{
    const char* name = g_param_spec_get_name(child);
    const char* nick = g_param_spec_get_nick(child);
    const char* blurb = g_param_spec_get_blurb(child);
    const GParamFlags flags = (GParamFlags)(child->flags & (G_PARAM_READWRITE | GST_PARAM_MUTABLE_READY |
                                                            GST_PARAM_MUTABLE_PLAYING | GST_PARAM_MUTABLE_PAUSED));
    const GParamFlags f = (GParamFlags)(flags | G_PARAM_STATIC_STRINGS);
    if (G_IS_PARAM_SPEC_STRING(child))
        return g_param_spec_string(name, nick, blurb, G_PARAM_SPEC_STRING(child)->default_value, f);
    if (G_IS_PARAM_SPEC_INT(child)) {
        GParamSpecInt* p = G_PARAM_SPEC_INT(child);
        return g_param_spec_int(name, nick, blurb, p->minimum, p->maximum, p->default_value, f);
    }
    if (G_IS_PARAM_SPEC_UINT(child)) {
        GParamSpecUInt* p = G_PARAM_SPEC_UINT(child);
        return g_param_spec_uint(name, nick, blurb, p->minimum, p->maximum, p->default_value, f);
    }
    if (G_IS_PARAM_SPEC_DOUBLE(child)) {
        GParamSpecDouble* p = G_PARAM_SPEC_DOUBLE(child);
        return g_param_spec_double(name, nick, blurb, p->minimum, p->maximum, p->default_value, f);
    }
    if (G_IS_PARAM_SPEC_BOOLEAN(child))
        return g_param_spec_boolean(name, nick, blurb, G_PARAM_SPEC_BOOLEAN(child)->default_value, f);
    if (G_IS_PARAM_SPEC_ENUM(child))
        return g_param_spec_enum(name, nick, blurb, child->value_type, G_PARAM_SPEC_ENUM(child)->default_value, f);
    g_assert_not_reached();
    return NULL;
}

// A blocking queue behind a trigger (the trigger waits for the decoder), a leaky one behind a
// free-running camera (it cannot wait).
static void update_queue(GstCactiCamera* self)
{
    gint trigger = CACTI_TRIGGER_NONE;
    g_object_get(self->source, "trigger", &trigger, NULL);
    gst_util_set_object_arg(G_OBJECT(self->queue), "leaky", trigger == CACTI_TRIGGER_NONE ? "downstream" : "no");
}

// Room for two exposures' sub-frames, so the decoder never waits on a synchronised sink.
static void update_output_queue(GstCactiCamera* self)
{
    gint frames = 0;
    g_object_get(self->decoder, "frames-per-exposure", &frames, NULL);
    g_object_set(self->output, "max-size-buffers", (guint)(2 * frames), NULL);
}

static void gst_cacti_camera_set_property(GObject* object, guint prop_id, const GValue* value, GParamSpec* pspec)
{
    GstCactiCamera* self = GST_CACTI_CAMERA(object);
    if (prop_id == 0 || prop_id > kProxiedCount) {
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        return;
    }
    const ProxiedProperty& p = kProxied[prop_id - 1];
    if (p.target & TO_SOURCE)
        g_object_set_property(G_OBJECT(self->source), p.name, value);
    if (p.target & TO_DECODER)
        g_object_set_property(G_OBJECT(self->decoder), p.name, value);
    if (g_str_equal(p.name, "trigger"))
        update_queue(self);
    if (g_str_equal(p.name, "frames-per-exposure"))
        update_output_queue(self);
}

static void gst_cacti_camera_get_property(GObject* object, guint prop_id, GValue* value, GParamSpec* pspec)
{
    GstCactiCamera* self = GST_CACTI_CAMERA(object);
    if (prop_id == 0 || prop_id > kProxiedCount) {
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        return;
    }
    const ProxiedProperty& p = kProxied[prop_id - 1];
    g_object_get_property(G_OBJECT(p.target & TO_DECODER ? self->decoder : self->source), p.name, value);
}

static void gst_cacti_camera_class_init(GstCactiCameraClass* klass)
{
    GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
    GstElementClass* element_class = GST_ELEMENT_CLASS(klass);

    GST_DEBUG_CATEGORY_INIT(gst_cacti_camera_debug, "cacticamera", 0, "cacti live camera");

    gobject_class->set_property = gst_cacti_camera_set_property;
    gobject_class->get_property = gst_cacti_camera_get_property;

    GObjectClass* source_class = G_OBJECT_CLASS(g_type_class_ref(GST_TYPE_CACTI_SRC));
    GObjectClass* decoder_class = G_OBJECT_CLASS(g_type_class_ref(GST_TYPE_CACTI_DEC));
    for (guint i = 0; i < kProxiedCount; ++i) {
        // A property of both takes the decoder's range and default: cactisrc's frames-per-exposure
        // may be 0 (not given), cactidec's is the T of its built-in mask.
        GObjectClass* owner = kProxied[i].target & TO_DECODER ? decoder_class : source_class;
        GParamSpec* child = g_object_class_find_property(owner, kProxied[i].name);
        g_assert(child != NULL);
        g_object_class_install_property(gobject_class, i + 1, mirror_pspec(child));
    }
    g_type_class_unref(source_class);
    g_type_class_unref(decoder_class);

    gst_element_class_set_static_metadata(element_class, "Cacti camera", "Source/Video",
                                          "A live coded-aperture compressive temporal imaging camera: "
                                          "cactisrc ! queue ! cactidec ! queue, T frames out per exposure",
                                          "the cacti authors");
}

static void gst_cacti_camera_init(GstCactiCamera* self)
{
    self->source = gst_element_factory_make("cactisrc", "source");
    self->queue = gst_element_factory_make("queue", "queue");
    self->decoder = gst_element_factory_make("cactidec", "decoder");
    self->output = gst_element_factory_make("queue", "output");
    g_object_set(self->queue, "max-size-buffers", 2, "max-size-bytes", 0, "max-size-time", (guint64)0, NULL);
    g_object_set(self->output, "max-size-bytes", 0, "max-size-time", (guint64)0, NULL);
    gst_bin_add_many(GST_BIN(self), self->source, self->queue, self->decoder, self->output, NULL);
    gst_element_link_many(self->source, self->queue, self->decoder, self->output, NULL);
    update_queue(self);
    update_output_queue(self);
    GstPad* pad = gst_element_get_static_pad(self->output, "src");
    gst_element_add_pad(GST_ELEMENT(self), gst_ghost_pad_new("src", pad));
    gst_object_unref(pad);
}
