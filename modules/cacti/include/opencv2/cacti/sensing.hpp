// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SENSING_HPP
#define OPENCV_CACTI_SENSING_HPP

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief The sensing operator Φ: codes T sub-frames into one image, \f$y = \sum_t M_t \odot x_t\f$.

@param frames T single-channel frames of the mask's size, all CV_32F (or all CV_64F for a float64
reference computation).
@param mask the T patterns.
@param coded the coded image, of the frames' depth.
*/
CV_EXPORTS_W void sense(InputArrayOfArrays frames, const Mask& mask, OutputArray coded);

/** @brief The adjoint Φᵀ: spreads a coded image back over the T sub-frames, \f$x_t = M_t \odot y\f$.

@param coded a single-channel CV_32F (or CV_64F) image of the mask's size.
@param mask the T patterns.
@param frames T frames of the coded image's depth.
*/
CV_EXPORTS_W void senseAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames);

/** @brief diag(ΦΦᵀ) = \f$\sum_t M_t^2\f$, an H×W CV_32F image.

This is the per-pixel normaliser of GAP-type solvers; it is 0 where a pixel is never open.
*/
CV_EXPORTS_W void sensingGramDiagonal(const Mask& mask, OutputArray diagonal);

/** @brief The plain adjoint-and-normalise estimate \f$x_t = M_t \odot y / \sum_s M_s^2\f$.

It is Φᵀ(ΦΦᵀ)⁻¹y, the minimum-norm solution of y = Φx: every frame agrees with the coded image,
but nothing is known about motion. Solvers start from it, and tests use it as the baseline a
solver must beat. Pixels that are never open get 0.
*/
CV_EXPORTS_W void normalizedAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
