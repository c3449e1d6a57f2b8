// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: total-variation denoising of a Volume, shared by GAP-TV, ADMM-TV, plug-and-play and the
// TV denoiser.

#ifndef OPENCV_CACTI_TV_HPP
#define OPENCV_CACTI_TV_HPP

#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* ROF denoising, u ≈ argmin ½||u − f||² + weight·TV(u), by @p iterations steps of Chambolle's dual
   projection from a zero dual:
       u = f + ∇ᵀp,   p ← (p − τ∇u) / (1 + (τ/weight)|∇u|),
   with ∇ forward differences along x, y and (scaled by @p temporalWeight) t, reflecting borders and
   τ = 1 / (2·dims). temporalWeight = 0 gives per-frame 2-D TV. A few steps from zero are a milder,
   edge-keeping smoothing than the converged ROF, which is why the solvers use it this way.

   The volume is done in row stripes that each run every step on their own rows plus the rows the
   steps reach into from either side, so the dual never leaves the cache; the result is the same,
   to the last bit, as the steps done one after the other over the whole volume. @p u is created
   and must not be @p f. */
void denoiseTV(const Volume& f, Volume& u, double weight, double temporalWeight, int iterations);

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
