// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "tv.hpp"

namespace cv {
namespace cacti {
namespace detail {

namespace {

template <typename F, bool Temporal>
void denoiseStripes(const Volume& f, Volume& u, F weight, F temporalWeight, int iterations)
{
    std::vector<TVWorkspace<F>> work(tvWorkers(f.size.height));
    forEachTVStripe(f.size.height, [&](int w, const Range& rows) {
        TVStripeSteps<F, Temporal>(f.frames, f.size, iterations, weight, temporalWeight, work[w])
            .run(
                rows, [&](int r) { return f.row<F>(0, r); }, [&](int r, int t) { return u.row<F>(t, r); }, [](int) {});
    });
}

template <typename F> void denoiseT(const Volume& f, Volume& u, F weight, F temporalWeight, int iterations)
{
    if (temporalWeight > 0)
        denoiseStripes<F, true>(f, u, weight, temporalWeight, iterations);
    else
        denoiseStripes<F, false>(f, u, weight, temporalWeight, iterations);
}

}  // namespace

void denoiseTV(const Volume& f, Volume& u, double weight, double temporalWeight, int iterations)
{
    CV_Assert(iterations >= 1 && &u != &f);
    u.create(f.frames, f.size, f.depth());
    CV_Assert(u.data.data != f.data.data);
    if (f.depth() == CV_64F)
        denoiseT<double>(f, u, weight, temporalWeight, iterations);
    else
        denoiseT<float>(f, u, (float)weight, (float)temporalWeight, iterations);
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
