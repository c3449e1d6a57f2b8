// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "gstcacticapturemeta.h"

/* The registrations look their names up first: this file is linked into the plugin and into the
   test programs, which load the plugin too, and a GType or meta name can be registered only once
   per process. */

GType gst_cacti_capture_meta_api_get_type(void)
{
    static GType type = 0;
    if (g_once_init_enter(&type)) {
        // No tags: the meta describes the exposure, not the pixels, so it survives any transform,
        // and cactidec copies it to each of the T sub-frames of the exposure.
        static const gchar* tags[] = {NULL};
        GType t = g_type_from_name("GstCactiCaptureMetaAPI");
        if (!t)
            t = gst_meta_api_type_register("GstCactiCaptureMetaAPI", tags);
        g_once_init_leave(&type, t);
    }
    return type;
}

static gboolean capture_meta_init(GstMeta* meta, gpointer, GstBuffer*)
{
    GstCactiCaptureMeta* m = (GstCactiCaptureMeta*)meta;
    m->frame_id = 0;
    m->trigger_time = GST_CLOCK_TIME_NONE;
    m->exposure = GST_CLOCK_TIME_NONE;
    m->bit_depth = 0;
    m->frames = 0;
    m->direction = GST_CACTI_SWEEP_FORWARD;
    return TRUE;
}

// Every transform (copy, region, scale) keeps the fields: they hold for the whole exposure.
static gboolean capture_meta_transform(GstBuffer* dest, GstMeta* meta, GstBuffer*, GQuark, gpointer)
{
    const GstCactiCaptureMeta* m = (const GstCactiCaptureMeta*)meta;
    return gst_buffer_add_cacti_capture_meta(dest, m->frame_id, m->trigger_time, m->exposure, m->bit_depth,
                                             m->frames, m->direction) != NULL;
}

const GstMetaInfo* gst_cacti_capture_meta_get_info(void)
{
    static const GstMetaInfo* info = NULL;
    if (g_once_init_enter((GstMetaInfo**)&info)) {
        const GstMetaInfo* i = gst_meta_get_info("GstCactiCaptureMeta");
        if (!i)
            i = gst_meta_register(GST_CACTI_CAPTURE_META_API_TYPE, "GstCactiCaptureMeta",
                                  sizeof(GstCactiCaptureMeta), capture_meta_init, NULL, capture_meta_transform);
        g_once_init_leave((GstMetaInfo**)&info, (GstMetaInfo*)i);
    }
    return info;
}

GstCactiCaptureMeta* gst_buffer_add_cacti_capture_meta(GstBuffer* buffer, guint64 frame_id,
                                                        GstClockTime trigger_time, GstClockTime exposure,
                                                        guint bit_depth, guint frames, GstCactiSweep direction)
{
    g_return_val_if_fail(GST_IS_BUFFER(buffer), NULL);
    GstCactiCaptureMeta* m =
        (GstCactiCaptureMeta*)gst_buffer_add_meta(buffer, GST_CACTI_CAPTURE_META_INFO, NULL);
    if (!m)
        return NULL;
    m->frame_id = frame_id;
    m->trigger_time = trigger_time;
    m->exposure = exposure;
    m->bit_depth = bit_depth;
    m->frames = frames;
    m->direction = direction;
    return m;
}
