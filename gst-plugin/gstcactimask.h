// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The mask that cactienc codes with and cactidec decodes with, and the scale of a coded frame.
// Both elements must agree on both for `cactienc ! cactidec` to be a round trip.

#ifndef GST_CACTI_MASK_H
#define GST_CACTI_MASK_H

#include <gst/gst.h>

#include <opencv2/cacti/mask.hpp>
#include <opencv2/cacti/mask_design.hpp>

/* The built-in design, for frames of @p size and T = @p frames: cv::cacti::MaskDesign's default
   design for that sensor, as it sits on the sensor (MaskDesign::sensorMask()). The simulator
   prints the same design, so an encoder that simulates a camera and a decoder with no file agree. */
cv::cacti::Mask gst_cacti_default_mask(cv::Size size, int frames);

/* Reads @p location, a cv::cacti::Mask file or a cv::cacti::MaskCalibration (its sensingMasks(): the
   measured masks when it holds them, else those its fit predicts). On failure (a missing, empty or
   unreadable file, a directory, or a mask closed everywhere) posts a RESOURCE error on @p element
   that names the file and returns FALSE. */
gboolean gst_cacti_read_mask_file(GstElement* element, const gchar* location, cv::cacti::Mask& mask);

/* The mask for frames of @p size: @p file_mask when there is one (a CORE NEGOTIATION error on
   @p element if its size differs), else the built-in design with @p frames sub-frames.
   BaseTransform tries the same caps again on the next buffer and on reconfigure: @p error_posted,
   the element's own flag (FALSE at start), makes the size error said once, until caps that fit. */
gboolean gst_cacti_mask_for_size(GstElement* element, const cv::cacti::Mask* file_mask, cv::Size size,
                                 int frames, cv::cacti::Mask& mask, gboolean* error_posted);

#endif
