// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_CALIBRATION_HPP
#define OPENCV_CACTI_CALIBRATION_HPP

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

/** @brief Everything a calibration measured, in one OpenCV FileStorage file (YAML, XML or JSON).

The file holds the fitted geometry and its standard deviations, the fit's quality, the stage step,
T, the mask design it refers to (the design file's path and, when embedded, the design itself, with
its origin and fiducials) and optionally measured masks. The solvers need only masks(): the T
effective masks that the design, placed by the fit, projects on the sensor. The format is
described in doc/calibration.md.
*/
class CV_EXPORTS_W MaskCalibration
{
public:
    CV_WRAP MaskCalibration() : frames(0), stageStep(1), fiducialSpacing(0), fiducialArm(0), pitchUm(0) {}

    //! The fit: geometry, radial term, σ per parameter, final cost, RMS, inliers and outliers, usable.
    GeometryFit fit;
    //! The sensor's W×H, whose centre the rotation and magnification are about.
    CV_PROP_RW Size sensorSize;
    //! T, sub-frames per exposure.
    CV_PROP_RW int frames;
    //! Mask cells the stage moves per sub-frame (1 for the designs of this module).
    CV_PROP_RW double stageStep;
    //! The design cell under sensor pixel (0,0) at stage position 0.
    CV_PROP_RW Point origin;
    //! The design file (cacti_design_mask's design.yml) as it was given; may be empty.
    CV_PROP_RW String designFile;
    //! The printed design; empty when the file only refers to designFile.
    CV_PROP_RW Mask design;
    CV_PROP_RW int fiducialSpacing;
    CV_PROP_RW int fiducialArm;
    //! The mask's cell pitch in micrometres (0: unknown).
    CV_PROP_RW double pitchUm;
    //! Optional measured effective masks (T patterns of the sensor's size); empty when none.
    CV_PROP_RW Mask measured;

    /** @brief The T effective masks the calibration predicts: predictMasks() of the design (loaded
    from designFile when it is not embedded) with the fit. */
    CV_WRAP Mask masks(const StageMotion& motion = StageMotion(), double edgeBlurSigma = 0,
                       int areaSamples = 4) const;

    /** @brief The masks to reconstruct with: the measured masks when the calibration holds them
    (they include what the geometric model cannot, such as dust and print defects), else masks(). */
    CV_WRAP Mask sensingMasks() const;

    //! Writes the fields under the current node (a map).
    void write(FileStorage& fs) const;
    //! Reads what write() wrote; a missing or malformed key throws StsParseError naming it.
    void read(const FileNode& node);

    //! Writes the file, under the top-level key cacti_calibration.
    CV_WRAP void save(const String& filename) const;
    //! Reads a file that save() wrote; a missing file, a corrupt one or a missing key throws.
    CV_WRAP static MaskCalibration load(const String& filename);
};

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
