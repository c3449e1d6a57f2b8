// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SCENE_HPP
#define OPENCV_CACTI_SCENE_HPP

#include <vector>

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A scene folder: ground-truth high-speed frames, the mask that coded them and the coded
images, in the format of doc/scene_format.md (`scene.yml` plus PNG files).

All images are held as CV_32F in the units of the ground-truth frames: a coded image is
\f$\sum_t M_t \odot x_{kT+t}\f$ with M in 0..1.
*/
class CV_EXPORTS_W Scene
{
public:
    CV_WRAP Scene();

    /** @brief A noiseless scene: codes consecutive groups of T = mask.frames() frames with @p mask.
    The frame count must be a positive multiple of T. */
    CV_WRAP static Scene fromFrames(InputArrayOfArrays frames, const Mask& mask, const String& name,
                                    double peak = 255.0);

    /** @brief Reads a scene folder, or a MATLAB file (a path ending in `.mat`) as loadMat() does.
    Throws cv::Exception naming the key or file that is missing, unreadable, or inconsistent with
    the manifest. */
    CV_WRAP static Scene load(const String& directory);
    /** @brief Reads a scene in the video-SCI benchmark's MATLAB layout (doc/scene_format.md): `meas`
    (H×W×K coded images), `mask` (H×W×T, transmissions in 0..1) and, optionally, `orig` (H×W×K·T
    ground-truth frames in time order), of any real numeric or logical class, in a level 5 or 7.3
    MAT-file. The coded images are then in the units of `orig`, as in a scene folder, and @p peak
    is the PSNR range (255 in the published tables). Throws cv::Exception naming the variable that
    is missing or has the wrong class or dimensions, and what was expected. */
    CV_WRAP static Scene loadMat(const String& filename, double peak = 255.0);

    /** @brief Writes a scene folder, creating the directory. Masks are 8-bit PNGs, ground truth 8-bit
    (peak ≤ 255) or 16-bit PNGs, coded images 16-bit PNGs; values are rounded and clipped to the
    PNG's range. */
    CV_WRAP void save(const String& directory) const;

    CV_WRAP bool empty() const;
    CV_WRAP bool hasGroundTruth() const;
    CV_WRAP int measurements() const;
    //! T
    CV_WRAP int framesPerMeasurement() const;
    CV_WRAP Size size() const;

    //! Coded image k, CV_32F.
    CV_WRAP Mat measurement(int k) const;
    //! The masks that coded measurement k: measurementMasks[k] when there are any, else mask.
    CV_WRAP Mask maskOf(int k) const;
    //! The T ground-truth frames of measurement k (views).
    CV_WRAP std::vector<Mat> groundTruth(int k) const;

    CV_PROP_RW String name;
    CV_PROP_RW String source;
    //! The data range used for PSNR and SSIM.
    CV_PROP_RW double peak;
    CV_PROP_RW Mask mask;
    /** Empty, or one mask per measurement, for a capture whose masks change from one exposure to the
    next (the stage's timing jitter); mask is then the nominal one. */
    CV_PROP_RW std::vector<Mask> measurementMasks;
    //! measurements() coded images, CV_32F.
    CV_PROP_RW std::vector<Mat> coded;
    //! measurements()·T ground-truth frames in time order, CV_32F; empty for a real capture.
    CV_PROP_RW std::vector<Mat> frames;
};

/** @brief A frame as an integer image for a file: 0..@p peak maps onto the whole range of @p depth
(0..255 for CV_8U, 0..65535 for CV_16U), rounded to the nearest value and clipped. A reconstruction
written at 16 bits keeps a step of peak/65535, far below any solver's error; read one back with
`image * (peak / 65535.0)`. cacti_reconstruct's `--bit-depth` and the Python batch reconstruction
write their frames this way, so the two give the same files for the same solve. */
CV_EXPORTS_W void frameToImage(InputArray frame, OutputArray image, double peak, int depth = CV_16U);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
