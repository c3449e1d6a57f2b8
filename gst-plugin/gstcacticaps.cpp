// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "gstcacticaps.h"

// n/d times T (multiply) or over T; 0/1 stays 0/1, and an overflow saturates at G_MAXINT/1.
static void scale_fraction(gint n, gint d, gint t, gboolean multiply, gint* rn, gint* rd)
{
    if (n == 0) {
        *rn = 0;
        *rd = 1;
        return;
    }
    const gboolean ok = multiply ? gst_util_fraction_multiply(n, d, t, 1, rn, rd)
                                 : gst_util_fraction_multiply(n, d, 1, t, rn, rd);
    if (!ok) {
        *rn = G_MAXINT;
        *rd = 1;
    }
}

static gboolean scale_framerate_value(const GValue* in, GValue* out, gint t, gboolean multiply)
{
    if (GST_VALUE_HOLDS_FRACTION(in)) {
        gint n, d;
        scale_fraction(gst_value_get_fraction_numerator(in), gst_value_get_fraction_denominator(in), t,
                       multiply, &n, &d);
        g_value_init(out, GST_TYPE_FRACTION);
        gst_value_set_fraction(out, n, d);
        return TRUE;
    }
    if (GST_VALUE_HOLDS_FRACTION_RANGE(in)) {
        GValue lo = G_VALUE_INIT, hi = G_VALUE_INIT;
        scale_framerate_value(gst_value_get_fraction_range_min(in), &lo, t, multiply);
        scale_framerate_value(gst_value_get_fraction_range_max(in), &hi, t, multiply);
        g_value_init(out, GST_TYPE_FRACTION_RANGE);
        gst_value_set_fraction_range(out, &lo, &hi);
        g_value_unset(&lo);
        g_value_unset(&hi);
        return TRUE;
    }
    if (GST_VALUE_HOLDS_LIST(in)) {
        g_value_init(out, GST_TYPE_LIST);
        for (guint i = 0; i < gst_value_list_get_size(in); ++i) {
            GValue v = G_VALUE_INIT;
            if (scale_framerate_value(gst_value_list_get_value(in, i), &v, t, multiply))
                gst_value_list_append_and_take_value(out, &v);
        }
        return TRUE;
    }
    return FALSE;
}

GstCaps* gst_cacti_scale_caps(GstCaps* caps, GstCaps* filter, gint frames, gboolean multiply)
{
    GstCaps* result = gst_caps_new_empty();
    for (guint i = 0; i < gst_caps_get_size(caps); ++i) {
        GstStructure* s = gst_structure_copy(gst_caps_get_structure(caps, i));
        const GValue* rate = gst_structure_get_value(s, "framerate");
        if (rate) {
            GValue scaled = G_VALUE_INIT;
            if (scale_framerate_value(rate, &scaled, frames, multiply))
                gst_structure_take_value(s, "framerate", &scaled);
        }
        const gchar* format = gst_structure_get_string(s, "format");
        const gchar* first = (format && g_str_equal(format, "GRAY16_LE")) ? "GRAY16_LE" : "GRAY8";
        const gchar* second = g_str_equal(first, "GRAY8") ? "GRAY16_LE" : "GRAY8";
        GValue formats = G_VALUE_INIT, v = G_VALUE_INIT;
        g_value_init(&formats, GST_TYPE_LIST);
        g_value_init(&v, G_TYPE_STRING);
        g_value_set_string(&v, first);
        gst_value_list_append_value(&formats, &v);
        g_value_set_string(&v, second);
        gst_value_list_append_value(&formats, &v);
        g_value_unset(&v);
        gst_structure_take_value(s, "format", &formats);
        gst_caps_append_structure_full(result, s, gst_caps_features_copy(gst_caps_get_features(caps, i)));
    }
    if (filter) {
        GstCaps* tmp = gst_caps_intersect_full(filter, result, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(result);
        result = tmp;
    }
    return result;
}

static bool is_gray16(const GstVideoInfo* info)
{
    return GST_VIDEO_INFO_FORMAT(info) == GST_VIDEO_FORMAT_GRAY16_LE;
}

cv::Mat gst_cacti_frame_mat(GstVideoFrame* frame)
{
    return cv::Mat(GST_VIDEO_FRAME_HEIGHT(frame), GST_VIDEO_FRAME_WIDTH(frame),
                   is_gray16(&frame->info) ? CV_16UC1 : CV_8UC1, GST_VIDEO_FRAME_PLANE_DATA(frame, 0),
                   GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0));
}

double gst_cacti_format_full_scale(const GstVideoInfo* info)
{
    return is_gray16(info) ? 65535.0 : 255.0;
}

gboolean gst_cacti_map_gray_frame(GstElement* element, const GstVideoInfo* info, GstBuffer* buffer, const char* what,
                                  GstVideoFrame* frame)
{
    const gsize have = gst_buffer_get_size(buffer), need = GST_VIDEO_INFO_SIZE(info);
    if (have < need) {
        GST_ELEMENT_ERROR(element, STREAM, FORMAT,
                          ("The %s buffer has %" G_GSIZE_FORMAT " bytes, the caps need %" G_GSIZE_FORMAT ".", what,
                           have, need),
                          ("caps %dx%d %s", GST_VIDEO_INFO_WIDTH(info), GST_VIDEO_INFO_HEIGHT(info),
                           GST_VIDEO_INFO_NAME(info)));
        return FALSE;
    }
    if (!gst_video_frame_map(frame, (GstVideoInfo*)info, buffer, GST_MAP_READ)) {
        GST_ELEMENT_ERROR(element, STREAM, FAILED,
                          ("Cannot map the %s buffer of %" G_GSIZE_FORMAT " bytes.", what, have), (NULL));
        return FALSE;
    }
    return TRUE;
}
