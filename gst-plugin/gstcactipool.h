// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Output buffers of cactienc and cactidec from a buffer pool: the one downstream proposes in the
// ALLOCATION query where it fits, else a GstVideoBufferPool of the element's own.

#ifndef GST_CACTI_POOL_H
#define GST_CACTI_POOL_H

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/video/video.h>

G_BEGIN_DECLS

/* Makes @klass's elements allocate their output: GstBaseTransform asks downstream for a pool (and
   calls decide_allocation) only for an element that has a transform function, even when it makes
   its buffers in generate_output. Installs a transform function that is never called, and
   gst_cacti_decide_allocation. */
void gst_cacti_pool_class_init(GstBaseTransformClass* klass);

/* decide_allocation: the first pool of @query, configured for its caps, or a new GstVideoBufferPool
   where there is none or it refuses that configuration; with GstVideoMeta where downstream takes it. */
gboolean gst_cacti_decide_allocation(GstBaseTransform* trans, GstQuery* query);

/* An output buffer from the pool decide_allocation chose (activated on first use) in @p buffer,
   mapped for writing as a frame of @p info in @p frame; the caller unmaps it. Returns
   GST_FLOW_FLUSHING while the pool is being replaced or shut down; an element error and
   GST_FLOW_NOT_NEGOTIATED when there is no pool (no caps yet), GST_FLOW_ERROR when the buffer
   cannot be mapped ("Cannot map the @p what buffer."). */
GstFlowReturn gst_cacti_acquire_output(GstBaseTransform* trans, const GstVideoInfo* info, const char* what,
                                       GstBuffer** buffer, GstVideoFrame* frame);

G_END_DECLS

#endif
