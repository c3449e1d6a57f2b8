// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Caps across an element that turns one coded frame into T sub-frames (cactidec) or T sub-frames
// into one coded frame (cactienc).

#ifndef GST_CACTI_CAPS_H
#define GST_CACTI_CAPS_H

#include <gst/gst.h>
#include <gst/video/video.h>

//! The gray formats both elements take and give.
#define GST_CACTI_CAPS GST_VIDEO_CAPS_MAKE("{ GRAY8, GRAY16_LE }")

/* @p caps with every framerate multiplied by @p frames (@p multiply) or divided by it: fractions,
   fraction ranges and lists, value by value; 0/1 (a variable rate) stays 0/1. The format becomes
   either gray format, the one @p caps had first. Intersected with @p filter when it is not NULL. */
GstCaps* gst_cacti_scale_caps(GstCaps* caps, GstCaps* filter, gint frames, gboolean multiply);

#endif
