// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_CALIBRATION_FILE_HPP
#define OPENCV_CACTI_CALIBRATION_FILE_HPP

#include <opencv2/cacti/fiducial_fit.hpp>
#include <opencv2/cacti/mask.hpp>
#include <opencv2/cacti/mask_projection.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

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

//! @}

}  // namespace cacti
}  // namespace cv

#endif
