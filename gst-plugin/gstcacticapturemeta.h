// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GstCactiCaptureMeta: what cactisrc knows about the exposure behind a coded frame, for cactidec
// (the sweep direction) and for whoever records the stream (frame id, trigger time).

#ifndef GST_CACTI_CAPTURE_META_H
#define GST_CACTI_CAPTURE_META_H

#include <gst/gst.h>

G_BEGIN_DECLS

/**
 * GstCactiSweep:
 * @GST_CACTI_SWEEP_FORWARD: the stage moved from position 0 to T-1: sub-frame t saw mask t
 * @GST_CACTI_SWEEP_REVERSE: the stage moved back: sub-frame t saw mask T-1-t
 */
typedef enum {
    GST_CACTI_SWEEP_FORWARD,
    GST_CACTI_SWEEP_REVERSE
} GstCactiSweep;

typedef struct
{
    GstMeta meta;

    //! The camera's frame id (GigE Vision block id, V4L2 sequence), unwrapped to 64 bits.
    guint64 frame_id;
    //! When the exposure was triggered, in running time of the pipeline clock.
    GstClockTime trigger_time;
    //! The exposure, which the stage sweep spans.
    GstClockTime exposure;
    //! Significant bits of a pixel: 8, 12 or 16.
    guint bit_depth;
    //! T, the stage positions (sub-frames) one sweep spans, as the source was told; 0: not given.
    guint frames;
    GstCactiSweep direction;
} GstCactiCaptureMeta;

GType gst_cacti_capture_meta_api_get_type(void);
#define GST_CACTI_CAPTURE_META_API_TYPE (gst_cacti_capture_meta_api_get_type())

const GstMetaInfo* gst_cacti_capture_meta_get_info(void);
#define GST_CACTI_CAPTURE_META_INFO (gst_cacti_capture_meta_get_info())

#define gst_buffer_get_cacti_capture_meta(b) \
    ((GstCactiCaptureMeta*)gst_buffer_get_meta((b), GST_CACTI_CAPTURE_META_API_TYPE))

//! Adds a capture meta with these fields to @p buffer and returns it.
GstCactiCaptureMeta* gst_buffer_add_cacti_capture_meta(GstBuffer* buffer, guint64 frame_id,
                                                        GstClockTime trigger_time, GstClockTime exposure,
                                                        guint bit_depth, guint frames, GstCactiSweep direction);

G_END_DECLS

#endif
