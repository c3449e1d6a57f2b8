// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_FIDUCIAL_FIT_HPP
#define OPENCV_CACTI_FIDUCIAL_FIT_HPP

#include <vector>

#include <opencv2/cacti/mask.hpp>
#include <opencv2/cacti/mask_projection.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief The fiducial marks found in a capture of the static mask, and those that were not.

Each found mark pairs a sub-pixel centre on the sensor with the design cell it was printed on, so a
fit needs no correspondence search. Marks that the initial geometry puts in view but that could not
be measured cleanly are listed apart, never guessed: a wrong position would pull the fit.
*/
struct CV_EXPORTS_W_SIMPLE FiducialDetections
{
    CV_WRAP FiducialDetections() : expected(0) {}

    //! Found centres, in sensor pixels (pixel (0,0) spans [-0.5, 0.5]²).
    CV_PROP_RW std::vector<Point2d> positions;
    //! For each found centre, its design cell (native column, row) in cell units.
    CV_PROP_RW std::vector<Point2d> design;
    //! The design cell under sensor pixel (0,0) at stage position 0, as given to detectFiducials().
    CV_PROP_RW Point origin;
    //! Marks whose predicted centre lies on the sensor.
    CV_PROP_RW int expected;
    //! Design cells of marks dropped because their guard box reaches past the sensor's border.
    CV_PROP_RW std::vector<Point2d> partial;
    //! Design cells of marks dropped because no mark of the expected shape and contrast was there
    //! (missing, occluded by dust, or a defect).
    CV_PROP_RW std::vector<Point2d> lowContrast;
    //! One line per kind: how many marks were expected, found and dropped.
    CV_PROP_RW String report;
};

/** @brief Finds the fiducial marks of Mask::withFiducials() in a capture of the static mask.

@param capture a single-channel capture of a flat white scene through the mask, with the stage
parked at position 0 (sub-frame 0 of a shifted design), any depth. Its dark and white levels are
estimated from its histogram, so gain and offset do not matter.
@param design the printed design, with its fiducials (the same spacing and arm).
@param origin the design cell (native column, row) under sensor pixel (0,0) at stage position 0,
as for projectMask().
@param spacing, arm the values given to Mask::withFiducials().
@param initialGuess the geometry that predicts where each mark lies; each mark is searched within
spacing/2 - arm - 3 pixels of its prediction, so the guess need only be that good.
@return the measured marks; dropped ones are listed in FiducialDetections::partial and
FiducialDetections::lowContrast.
*/
CV_EXPORTS_W FiducialDetections detectFiducials(InputArray capture, const Mask& design, Point origin,
                                                int spacing, int arm = 2,
                                                const MaskGeometry& initialGuess = MaskGeometry());

//! How fitMaskGeometry() fits.
struct CV_EXPORTS_W_SIMPLE GeometryFitOptions
{
    CV_WRAP GeometryFitOptions()
        : radialDistortion(false), lossScale(0.25), outlierThreshold(0), maxRmsResidual(0.5),
          maxIterations(100)
    {
    }

    //! Also fit k1 of q' = c + (q - c)(1 + k1 r²), r the distance to the centre over the half diagonal.
    CV_PROP_RW bool radialDistortion;
    //! Scale of the Cauchy loss, in pixels: residuals well beyond it stop pulling the fit.
    CV_PROP_RW double lossScale;
    /** A mark whose residual exceeds this many pixels is an outlier and left out of the final fit and
    its covariance. 0: five robust standard deviations of the residuals, at least 0.05 px. */
    CV_PROP_RW double outlierThreshold;
    //! A fit whose inlier RMS residual exceeds this (pixels) is not usable.
    CV_PROP_RW double maxRmsResidual;
    CV_PROP_RW int maxIterations;
};

//! The fitted mask-to-sensor map and how much to trust it.
struct CV_EXPORTS_W_SIMPLE GeometryFit
{
    CV_WRAP GeometryFit()
        : k1(0), sigmaRotation(0), sigmaK1(0), finalCost(0), rmsResidual(0), inliers(0), outliers(0),
          usable(false)
    {
    }

    CV_PROP_RW MaskGeometry geometry;
    //! The radial term (0 unless GeometryFitOptions::radialDistortion). projectMask() does not render it.
    CV_PROP_RW double k1;
    //! Standard deviations from ceres::Covariance, scaled by the inliers' residual variance:
    //! rotation in degrees, shift in pixels, magnification unitless.
    CV_PROP_RW double sigmaRotation;
    CV_PROP_RW Point2d sigmaShift;
    CV_PROP_RW Point2d sigmaMagnification;
    CV_PROP_RW double sigmaK1;
    //! Ceres' final cost of the inlier fit, ½Σ|residual|² in px².
    CV_PROP_RW double finalCost;
    //! RMS of the inliers' residual vectors' lengths, in pixels.
    CV_PROP_RW double rmsResidual;
    CV_PROP_RW int inliers;
    CV_PROP_RW int outliers;
    //! Per detection: its residual length in pixels under the final fit, and whether it was an inlier.
    CV_PROP_RW std::vector<double> residuals;
    CV_PROP_RW std::vector<uchar> inlierMask;
    //! Whether the fit converged with enough inliers, a small residual and a finite covariance.
    CV_PROP_RW bool usable;
    //! Why it is, or is not, usable.
    CV_PROP_RW String message;
};

/** @brief Fits rotation, shift and magnification (and optionally one radial term) to the detections.

A robust fit (Ceres, Cauchy loss) first finds the bulk of the marks, marks whose residual stays large
are set aside as outliers (a wrong detection, a mark moved by a defect), and a plain least-squares fit
of the rest gives the parameters and their covariance.

@param detections the output of detectFiducials() (or any marks with their design cells and origin).
@param sensorSize the sensor's size, whose centre the rotation and magnification are about.
@param options how to fit.
@throws cv::Exception StsBadArg with fewer marks than parameters; StsNotImplemented when the module
was built without Ceres.
*/
CV_EXPORTS_W GeometryFit fitMaskGeometry(const FiducialDetections& detections, Size sensorSize,
                                         const GeometryFitOptions& options = GeometryFitOptions());

//! Where the geometry @p geometry (and radial term @p k1) puts the design point @p nominal (sensor
//! coordinates it would have on a perfectly placed mask).
CV_EXPORTS_W Point2d mapMaskPoint(Point2d nominal, Size sensorSize, const MaskGeometry& geometry,
                                  double k1 = 0);

/** @brief The T effective masks that the fitted geometry predicts: projectMask() of @p design with
the fit's geometry, so area integration makes them non-binary and @p motion adds the stage's blur.
They feed the sensing operator in place of the design. projectMask() cannot render the radial
term, so a fit whose k1 moves the sensor's corners by more than 0.05 px is refused (StsBadArg), as is
a fit that is not usable. */
CV_EXPORTS_W Mask predictMasks(const Mask& design, Size sensorSize, Point origin, const GeometryFit& fit,
                               const StageMotion& motion = StageMotion(), double edgeBlurSigma = 0,
                               int areaSamples = 4);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
