// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_MASK_PROJECTION_HPP
#define OPENCV_CACTI_MASK_PROJECTION_HPP

#include <vector>

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Where a printed mask lands on the sensor: a similarity-plus-scale map about the sensor's
centre.

A point p of the mask, in the pixel coordinates it would have if the mask sat perfectly (one mask
cell per sensor pixel), lands on the sensor at
\f[ q = c + R(\theta)\,\mathrm{diag}(s_x, s_y)\,(p - c) + t, \f]
where c is the sensor's centre ((W-1)/2, (H-1)/2). The stage translates the mask in its own plane,
so the rotation and magnification apply to its motion too.
*/
struct CV_EXPORTS_W_SIMPLE MaskGeometry
{
    CV_WRAP MaskGeometry() : rotation(0), shift(0, 0), magnification(1, 1) {}

    //! θ in degrees; positive turns the mask clockwise on the image (x right, y down).
    CV_PROP_RW double rotation;
    //! t, in sensor pixels.
    CV_PROP_RW Point2d shift;
    //! (s_x, s_y): sensor pixels per mask cell along the mask's rows and columns.
    CV_PROP_RW Point2d magnification;

    //! True when the mask sits exactly on the pixel grid (θ = 0, t = 0, s = 1).
    CV_WRAP bool isIdentity() const;
};

/** @brief How the stage moves the mask during one exposure.

The ideal stage steps one mask cell at each sub-frame boundary and stands still in between, so
sub-frame t sees the design's pattern t. A real piezo stage moves continuously, and its trigger
pulses arrive with jitter.
*/
struct CV_EXPORTS_W_SIMPLE StageMotion
{
    CV_WRAP StageMotion() : continuous(false), samplesPerSubframe(8) {}

    /** false: the stage steps at the sub-frame boundaries. true: it moves at constant speed, one cell
    per sub-frame, passing each nominal position in the middle of its sub-frame, so every sub-frame
    integrates the mask over one cell of travel (mask motion blur). Needs a translating mask. */
    CV_PROP_RW bool continuous;
    //! With continuous motion: the time samples each sub-frame averages (positions are kept to 1/16 cell).
    CV_PROP_RW int samplesPerSubframe;
    /** Empty, or T+1 delays in sub-frames of the stage's trigger pulses: pulse k, nominally at the
    start of sub-frame k (k = T is the end of the exposure), moves the mask to position k, or for an
    SLM shows pattern k. Timing jitter makes them non-zero. */
    CV_PROP_RW std::vector<double> triggerDelays;
};

/** @brief The T effective masks a sensor sees: the design @p design, placed by @p geometry, moved
by @p motion, with its printed edges blurred, integrated over each pixel's area.

Each pattern is rendered on an areaSamples×areaSamples grid of point samples per pixel, blurred by a
Gaussian of @p edgeBlurSigma pixels (the fabrication PSF of the printed edges), and averaged over
each pixel. The result is a stack of non-binary masks (or the design itself when nothing moves it).
Mask cells outside the design are opaque: give a design larger than the sensor when the geometry
or the stage brings such cells into view, and @p origin says which design cell sits on sensor
pixel (0,0) in sub-frame 0.

@param design the printed mask: a shifted design (translated by the stage) or a stack (an SLM).
@param sensorSize the sensor's H×W.
@param origin the design's cell (column, row) under sensor pixel (0,0) at sub-frame 0: for a shifted
design in native coordinates, (T-1, 0) when it is exactly the sensor's size; for a stack, (0, 0)
when it is the sensor's size.
@param geometry the mask-to-sensor map.
@param motion the stage's motion.
@param edgeBlurSigma σ of the printed edges' Gaussian blur, in sensor pixels (0: sharp).
@param areaSamples point samples per pixel along each axis (≥ 1).
*/
CV_EXPORTS_W Mask projectMask(const Mask& design, Size sensorSize, Point origin,
                              const MaskGeometry& geometry = MaskGeometry(),
                              const StageMotion& motion = StageMotion(), double edgeBlurSigma = 0,
                              int areaSamples = 4);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
