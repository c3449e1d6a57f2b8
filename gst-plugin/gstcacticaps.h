// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The gray video both elements take and give: caps across an element that turns one coded frame
// into T sub-frames (cactidec) or T sub-frames into one coded frame (cactienc), and frames as cv::Mat.

#ifndef GST_CACTI_CAPS_H
#define GST_CACTI_CAPS_H

#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

//! The gray formats both elements take and give.
#define GST_CACTI_CAPS GST_VIDEO_CAPS_MAKE("{ GRAY8, GRAY16_LE }")

/* @p caps with every framerate multiplied by @p frames (@p multiply) or divided by it: fractions,
   fraction ranges and lists, value by value; 0/1 (a variable rate) stays 0/1. The format becomes
   either gray format, the one @p caps had first. Intersected with @p filter when it is not NULL. */
GstCaps* gst_cacti_scale_caps(GstCaps* caps, GstCaps* filter, gint frames, gboolean multiply);

//! A mapped GRAY8 or GRAY16_LE frame as a CV_8UC1 or CV_16UC1 header over its data and stride.
cv::Mat gst_cacti_frame_mat(GstVideoFrame* frame);

/* Maps @p buffer for reading as a frame of @p info. A buffer smaller than @p info needs is a
   STREAM/FORMAT error on @p element that gives both sizes ("The @p what buffer has N bytes, the caps
   need M."); FALSE then, and when the buffer cannot be mapped. */
gboolean gst_cacti_map_gray_frame(GstElement* element, const GstVideoInfo* info, GstBuffer* buffer, const char* what,
                                  GstVideoFrame* frame);

//! The largest value of a gray format: 255 for GRAY8, 65535 for GRAY16_LE.
double gst_cacti_format_full_scale(const GstVideoInfo* info);

#endif
