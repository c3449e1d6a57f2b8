// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_QUALITY_HPP
#define OPENCV_CACTI_QUALITY_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Mean PSNR of a reconstructed video, by the video-SCI benchmark convention.

PSNR is computed per frame with the given @p peak on frames scaled like the reference, then averaged
over all frames. Frames are not clipped. A frame's PSNR is capped at 100 dB, so identical frames
give a finite mean.
@param reference ground-truth frames, single channel, any depth.
@param reconstruction as many frames of the same size.
@param peak the data range (255 for 8-bit ground truth).
@param perFrame optional 1×N CV_64F row of the per-frame values.
*/
CV_EXPORTS_W double videoPSNR(InputArrayOfArrays reference, InputArrayOfArrays reconstruction,
                              double peak = 255.0, OutputArray perFrame = noArray());

/** @brief Mean SSIM of a reconstructed video: cv::quality::QualitySSIM per frame with data range
@p peak (frames are rescaled to 0..255 for it), averaged over all frames. Arguments as videoPSNR. */
CV_EXPORTS_W double videoSSIM(InputArrayOfArrays reference, InputArrayOfArrays reconstruction,
                              double peak = 255.0, OutputArray perFrame = noArray());

//! @}

}  // namespace cacti
}  // namespace cv

#endif
