// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "gstcactimask.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glib/gstdio.h>

#include <opencv2/cacti/calibration_file.hpp>
#include <opencv2/core.hpp>

GST_DEBUG_CATEGORY_STATIC(gst_cacti_mask_debug);
#define GST_CAT_DEFAULT gst_cacti_mask_debug

static void ensure_debug_category()
{
    static gsize done = 0;
    if (g_once_init_enter(&done)) {
        GST_DEBUG_CATEGORY_INIT(gst_cacti_mask_debug, "cactimask", 0, "cacti masks");
        g_once_init_leave(&done, 1);
    }
}

cv::cacti::Mask gst_cacti_default_mask(cv::Size size, int frames)
{
    return cv::cacti::MaskDesign(size, frames).sensorMask();
}

gboolean gst_cacti_read_mask_file(GstElement* element, const gchar* location, cv::cacti::Mask& mask)
{
    ensure_debug_category();
    if (!g_file_test(location, G_FILE_TEST_EXISTS)) {
        GST_ELEMENT_ERROR(element, RESOURCE, NOT_FOUND, ("Mask file \"%s\" does not exist.", location),
                          ("location=%s", location));
        return FALSE;
    }
    // cv::FileStorage reports both of these as a bare assertion that does not say what is wrong.
    if (g_file_test(location, G_FILE_TEST_IS_DIR)) {
        GST_ELEMENT_ERROR(element, RESOURCE, READ, ("Mask file \"%s\" is a directory.", location),
                          ("location=%s", location));
        return FALSE;
    }
    GStatBuf st;
    if (g_stat(location, &st) == 0 && st.st_size == 0) {
        GST_ELEMENT_ERROR(element, RESOURCE, READ, ("Mask file \"%s\" is empty.", location),
                          ("location=%s", location));
        return FALSE;
    }
    try {
        cv::FileStorage fs(location, cv::FileStorage::READ);
        const bool isCalibration = fs.isOpened() && !fs["cacti_calibration"].empty();
        fs.release();
        cv::cacti::Mask m = isCalibration ? cv::cacti::MaskCalibration::load(location).sensingMasks()
                                          : cv::cacti::Mask::load(location);
        if (m.empty())
            CV_Error(cv::Error::StsParseError, "the file holds no mask");
        /* A mask that lets no light through codes every frame black and decodes to nothing: that is
           a wrong file (a mask saved before it was filled in, a calibration of a dark frame), not a
           scene. */
        std::vector<cv::Mat> patterns;
        m.patterns(patterns);
        double most = 0;
        for (const cv::Mat& p : patterns) {
            double hi = 0;
            cv::minMaxLoc(p, nullptr, &hi);
            most = std::max(most, hi);
        }
        if (!(most > 0)) {
            GST_ELEMENT_ERROR(element, RESOURCE, SETTINGS,
                              ("Mask file \"%s\" is closed everywhere: no pixel is open in any sub-frame.",
                               location),
                              ("%dx%d, T=%d, largest transmission %g", m.size().width, m.size().height,
                               m.frames(), most));
            return FALSE;
        }
        mask = m;
        GST_INFO_OBJECT(element, "%s %s: %dx%d, T=%d", isCalibration ? "calibration" : "mask", location,
                        m.size().width, m.size().height, m.frames());
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(element, RESOURCE, READ, ("Cannot read the mask file \"%s\".", location),
                          ("%s", e.what()));
        return FALSE;
    }
    return TRUE;
}

gboolean gst_cacti_mask_for_size(GstElement* element, const cv::cacti::Mask* file_mask, cv::Size size,
                                 int frames, cv::cacti::Mask& mask, gboolean* error_posted)
{
    ensure_debug_category();
    if (!file_mask) {
        mask = gst_cacti_default_mask(size, frames);
        return TRUE;
    }
    if (file_mask->size() != size) {
        if (*error_posted)
            return FALSE;
        *error_posted = TRUE;
        GST_ELEMENT_ERROR(element, CORE, NEGOTIATION, ("The mask does not fit the video."),
                          ("the mask is %dx%d, the caps are %dx%d", file_mask->size().width,
                           file_mask->size().height, size.width, size.height));
        return FALSE;
    }
    *error_posted = FALSE;
    mask = *file_mask;
    return TRUE;
}
