// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: total-variation denoising of a Volume, shared by GAP-TV, ADMM-TV and the TV denoiser.

#ifndef OPENCV_CACTI_TV_HPP
#define OPENCV_CACTI_TV_HPP

#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* ROF denoising, u = argmin ½||u − f||² + w·TV(u), by Chambolle's dual projection:
       u = f + ∇ᵀp,   p ← (p − τ∇u) / (1 + (τ/w)|∇u|),
   with ∇ forward differences along x, y and (scaled by temporalWeight) t. temporalWeight = 0
   gives per-frame 2-D TV. The dual p is kept between calls unless reset(), so that a solver may
   warm-start it. */
class TVDenoising
{
public:
    TVDenoising(int frames, Size size, int depth, double temporalWeight);

    //! u = the ROF solution after @p iterations dual steps from the current dual (see reset()).
    void run(const Volume& f, Volume& u, double weight, int iterations);
    //! Forgets the warm start.
    void reset();

private:
    template <typename F> void runT(const Volume& f, Volume& u, F weight, int iterations);

    double temporalWeight_;
    Volume px_, py_, pt_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
