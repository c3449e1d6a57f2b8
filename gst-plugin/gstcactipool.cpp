// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "gstcactipool.h"

#include <gst/video/gstvideopool.h>
#include <gst/video/video.h>

GST_DEBUG_CATEGORY_STATIC(gst_cacti_pool_debug);
#define GST_CAT_DEFAULT gst_cacti_pool_debug

/* Never called: generate_output makes every output buffer, and GstBaseTransform's own
   generate_output, the only caller, is replaced. Its presence is what turns on the allocation. */
static GstFlowReturn unused_transform(GstBaseTransform*, GstBuffer*, GstBuffer*)
{
    g_return_val_if_reached(GST_FLOW_NOT_SUPPORTED);
}

void gst_cacti_pool_class_init(GstBaseTransformClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(gst_cacti_pool_debug, "cactipool", 0, "cacti output buffer pools");
    /* Without a transform function GstBaseTransform counts the element as always in place: it then
       never queries downstream for a pool, and answers upstream's query with downstream's pool as
       if its buffers went through unchanged. */
    klass->transform = GST_DEBUG_FUNCPTR(unused_transform);
    klass->decide_allocation = GST_DEBUG_FUNCPTR(gst_cacti_decide_allocation);
}

// Whether @pool takes buffers of @size for @caps, as asked or as it adjusts them.
static gboolean configure(GstBufferPool* pool, GstCaps* caps, guint size, guint min, guint max,
                          GstAllocator* allocator, const GstAllocationParams* params, gboolean video_meta)
{
    GstStructure* config = gst_buffer_pool_get_config(pool);
    gst_buffer_pool_config_set_params(config, caps, size, min, max);
    gst_buffer_pool_config_set_allocator(config, allocator, params);
    if (video_meta && gst_buffer_pool_has_option(pool, GST_BUFFER_POOL_OPTION_VIDEO_META))
        gst_buffer_pool_config_add_option(config, GST_BUFFER_POOL_OPTION_VIDEO_META);
    if (gst_buffer_pool_set_config(pool, config))
        return TRUE;
    // A pool that refuses a configuration may have put in what it can do instead: fine if that fits.
    config = gst_buffer_pool_get_config(pool);
    if (!gst_buffer_pool_config_validate_params(config, caps, size, min, max)) {
        gst_structure_free(config);
        return FALSE;
    }
    return gst_buffer_pool_set_config(pool, config);
}

gboolean gst_cacti_decide_allocation(GstBaseTransform* trans, GstQuery* query)
{
    GstCaps* caps = NULL;
    gst_query_parse_allocation(query, &caps, NULL);
    GstVideoInfo info;
    if (!caps || !gst_video_info_from_caps(&info, caps)) {
        GST_ELEMENT_ERROR(trans, CORE, NEGOTIATION, ("No video caps to allocate the output for."),
                          ("allocation query caps %" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    GstAllocator* allocator = NULL;
    GstAllocationParams params;
    gst_allocation_params_init(&params);
    if (gst_query_get_n_allocation_params(query) > 0)
        gst_query_parse_nth_allocation_param(query, 0, &allocator, &params);
    GstBufferPool* pool = NULL;
    guint size = 0, min = 0, max = 0;
    const gboolean proposed = gst_query_get_n_allocation_pools(query) > 0;
    if (proposed)
        gst_query_parse_nth_allocation_pool(query, 0, &pool, &size, &min, &max);
    size = MAX(size, (guint)GST_VIDEO_INFO_SIZE(&info));
    const gboolean video_meta = gst_query_find_allocation_meta(query, GST_VIDEO_META_API_TYPE, NULL);
    if (pool && !configure(pool, caps, size, min, max, allocator, &params, video_meta)) {
        GST_INFO_OBJECT(trans, "downstream's pool %" GST_PTR_FORMAT " does not take %u-byte buffers: using one "
                        "of our own", pool, size);
        gst_clear_object(&pool);
    }
    if (!pool) {
        pool = gst_video_buffer_pool_new();
        if (!configure(pool, caps, size, min, max, allocator, &params, video_meta)) {
            gst_object_unref(pool);
            if (allocator)
                gst_object_unref(allocator);
            GST_ELEMENT_ERROR(trans, RESOURCE, SETTINGS, ("Cannot set up a buffer pool for the output."),
                              ("%u buffers of %u bytes at least, %u at most, for %" GST_PTR_FORMAT, min, size,
                               max, caps));
            return FALSE;
        }
    }
    GST_DEBUG_OBJECT(trans, "output from %" GST_PTR_FORMAT ", %u-byte buffers", pool, size);
    if (proposed)
        gst_query_set_nth_allocation_pool(query, 0, pool, size, min, max);
    else
        gst_query_add_allocation_pool(query, pool, size, min, max);
    gst_object_unref(pool);
    if (allocator)
        gst_object_unref(allocator);
    return TRUE;
}

GstFlowReturn gst_cacti_acquire_output(GstBaseTransform* trans, const GstVideoInfo* info, const char* what,
                                       GstBuffer** buffer, GstVideoFrame* frame)
{
    *buffer = NULL;
    GstBufferPool* pool = gst_base_transform_get_buffer_pool(trans);
    if (!pool) {
        GST_ELEMENT_ERROR(trans, CORE, NEGOTIATION, ("No buffer pool for the output."),
                          ("the output caps were not negotiated"));
        return GST_FLOW_NOT_NEGOTIATED;
    }
    GstFlowReturn ret;
    // GstBaseTransform activates the pool it keeps only where it makes the output buffers itself.
    if (!gst_buffer_pool_is_active(pool) && !gst_buffer_pool_set_active(pool, TRUE)) {
        GST_ELEMENT_ERROR(trans, RESOURCE, SETTINGS, ("Cannot activate the output buffer pool."),
                          ("pool %" GST_PTR_FORMAT, pool));
        ret = GST_FLOW_ERROR;
    } else {
        ret = gst_buffer_pool_acquire_buffer(pool, buffer, NULL);
    }
    gst_object_unref(pool);
    if (ret != GST_FLOW_OK)
        return ret;
    if (!gst_video_frame_map(frame, (GstVideoInfo*)info, *buffer, GST_MAP_WRITE)) {
        gst_clear_buffer(buffer);
        GST_ELEMENT_ERROR(trans, STREAM, FAILED, ("Cannot map the %s buffer.", what), (NULL));
        return GST_FLOW_ERROR;
    }
    return GST_FLOW_OK;
}
