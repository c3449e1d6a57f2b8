// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_MEASURED_MASKS_HPP
#define OPENCV_CACTI_MEASURED_MASKS_HPP

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief The T effective masks measured from a calibration sequence: captures of a flat white
scene through the mask, one per stage step, with a flat-field and a dark frame.

Pattern t is the transmission (capture_t − dark) / (flat − dark), clipped to [0, 1]: the flat (the
same scene without the mask, same exposure) divides out the illumination, vignetting and pixel
gain, the dark removes the offset. Captures may repeat the whole sequence: capture i is stage step
i mod T, and the repeats are averaged, which lowers the noise by their square root.

A pixel whose flat signal flat − dark is below @p minFlat times the median flat signal (a dead
pixel, a shadow, dirt on the flat's path) has no transmission to measure: it is set to 0, not
divided, and marked in @p lowFlat.

@param captures k·T single-channel images of one size and depth, any depth.
@param flat the flat-field frame, same size and depth.
@param dark the dark frame, same size and depth; empty for no offset.
@param frames T.
@param lowFlat optional output: CV_8U, 255 where the flat signal was too low to measure.
@param minFlat the fraction of the median flat signal below which a pixel is not measured, in (0, 1).
@throws cv::Exception StsBadArg or StsBadSize naming the capture that is wrong: a count that is not
a multiple of T, a different size, depth or channel count, or a flat with no signal at all.
*/
CV_EXPORTS_W Mask measureMasks(InputArrayOfArrays captures, InputArray flat, InputArray dark, int frames,
                               OutputArray lowFlat = noArray(), double minFlat = 0.1);

//! How far measured masks are from the prediction, pixel by pixel (compareMasks()).
struct CV_EXPORTS_W_SIMPLE MaskComparison
{
    CV_WRAP MaskComparison()
        : threshold(0), flaggedCount(0), unmeasuredCount(0), rmsDifference(0), rmsUnflagged(0),
          maxDifference(0)
    {
    }

    //! CV_32F, per pixel the largest |measured − predicted| over the T patterns.
    CV_PROP_RW Mat difference;
    //! CV_8U, 255 where the difference exceeds the threshold or the pixel could not be measured.
    CV_PROP_RW Mat flagged;
    CV_PROP_RW double threshold;
    //! Flagged pixels, unmeasured ones included.
    CV_PROP_RW int flaggedCount;
    //! Pixels flagged because they were not measured (measureMasks()' lowFlat).
    CV_PROP_RW int unmeasuredCount;
    //! RMS of measured − predicted over all pixels and patterns, and over the unflagged pixels only.
    CV_PROP_RW double rmsDifference;
    CV_PROP_RW double rmsUnflagged;
    CV_PROP_RW double maxDifference;
    //! One line: pixels, flagged, unmeasured, RMS and largest difference.
    CV_PROP_RW String report;
};

/** @brief Compares measured masks with the masks the geometric model predicts and flags the pixels
where they disagree: dust on the mask or the sensor, print defects, dead pixels.

A pixel is flagged when, for some pattern t, |measured_t − predicted_t| exceeds @p threshold
(transmission units, 0..1), or when @p unmeasured marks it. Pick the threshold above the
measurement's noise: σ_read / (flat signal) per capture, and the largest of T such draws.
@throws cv::Exception StsBadArg or StsBadSize when the masks' T or size differ, or the threshold is
not positive.
*/
CV_EXPORTS_W MaskComparison compareMasks(const Mask& measured, const Mask& predicted, double threshold = 0.2,
                                         InputArray unmeasured = noArray());

/** @brief Measured masks with their gaps filled by the model: where @p unmeasured (CV_8U, e.g.
measureMasks()' lowFlat) is non-zero, the predicted transmissions; elsewhere the measured ones.

Pixels the flat field never lit have no measurement, but the geometric fit still knows what the mask
does there. Pixels that are measured but disagree with the model (compareMasks()' flags) keep their
measurement: dust on the mask really does dim them, and the sensing operator must know it.
*/
CV_EXPORTS_W Mask fillUnmeasured(const Mask& measured, const Mask& predicted, InputArray unmeasured);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
