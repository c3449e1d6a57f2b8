// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: what every solver does to its input before its own iterations (see solveChecked()).

#ifndef OPENCV_CACTI_PREPARED_INPUT_HPP
#define OPENCV_CACTI_PREPARED_INPUT_HPP

#include "precomp.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* Hot pixels: a coded pixel whose still-scene value |y| / Σ_t M_t is more than
   kHotPixelFactor times that of every sampled neighbour (8-connected) and more than
   kHotPixelFactor times the frame's 99th percentile. No scene seen through a lens gives that:
   light spreads over neighbours, and a moving object through the mask leaves at least a fraction
   on the neighbours open at the same instant. A defective or corrupted sample does. Such pixels
   are left out of the data (their mask closed, as for a pixel that is never open), so the prior
   fills them from their neighbours instead of the whole estimate bending towards one value. */
const double kHotPixelFactor = 16.0;

/* Returns how many pixels of @p coded are hot. When there are any, @p codedOut and @p maskOut are
   copies with those pixels set to 0 and closed in every pattern; otherwise they are @p coded and
   @p mask themselves. */
int excludeHotPixels(const Mat& coded, const Mask& mask, Mat& codedOut, Mask& maskOut);

/* Whether the mask codes nothing in time: every pattern equal to the first, which is open (> 0)
   everywhere. T = 1 is the simplest case, P = T another. The coded image then holds the sum of
   the frames and nothing else, and x_t = y / Σ_t M_t (the temporal mean) is the exact, least-motion
   answer. */
bool codesNoTime(const Mask& mask);

/* The mask's gain: Σ M² / Σ M over all pixels and patterns. 1 for any binary mask, and a·g for the
   mask a·M, so parameters multiplied by its square (CLS's λ, ADMM's ρ) act the same on a mask in
   any unit. */
double maskGain(const Mask& mask);

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
