// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "tv.hpp"

#include "kernels.hpp"

namespace cv {
namespace cacti {
namespace detail {

TVDenoising::TVDenoising(int frames, Size size, int depth, double temporalWeight) : temporalWeight_(temporalWeight)
{
    px_.create(frames, size, depth);
    py_.create(frames, size, depth);
    if (temporalWeight_ > 0)
        pt_.create(frames, size, depth);
    reset();
}

void TVDenoising::reset()
{
    px_.setTo(0);
    py_.setTo(0);
    if (!pt_.empty())
        pt_.setTo(0);
}

void TVDenoising::run(const Volume& f, Volume& u, double weight, int iterations)
{
    u.create(f.frames, f.size, f.depth());
    if (f.depth() == CV_64F)
        runT<double>(f, u, weight, iterations);
    else
        runT<float>(f, u, (float)weight, iterations);
}

/* One row of the 3-D dual update p ← (p − τ∇u) / (1 + (τ/w)|∇u|), given the row's x differences.
   A function of its own with __restrict arguments: written inline in the pass, GCC 12 does not
   vectorise it. */
template <typename F>
void dualRow3(int W, const F* __restrict gx, const F* __restrict u, const F* __restrict down,
              const F* __restrict next, F wt, F tau, F shrink, F* __restrict x, F* __restrict y, F* __restrict z)
{
    for (int c = 0; c < W; c++) {
        const F gy = down[c] - u[c], gt = wt * (next[c] - u[c]);
        const F d = 1 / (1 + shrink * std::sqrt(gx[c] * gx[c] + gy * gy + gt * gt));
        x[c] = (x[c] - tau * gx[c]) * d;
        y[c] = (y[c] - tau * gy) * d;
        z[c] = (z[c] - tau * gt) * d;
    }
}

/* Each dual step is two row-parallel passes: u = f + ∇ᵀp everywhere, then p from ∇u. (A single
   in-place sweep would need u one row and one frame ahead of p, which rules out splitting rows
   between threads.) p is 0 on the last row, column and frame, where the forward difference is 0,
   so ∇ᵀp needs no special case beyond the first row, column and frame. */
template <typename F> void TVDenoising::runT(const Volume& f, Volume& u, F weight, int iterations)
{
    const int T = f.frames, H = f.size.height, W = f.size.width;
    const bool temporal = temporalWeight_ > 0;
    const F wt = (F)temporalWeight_;
    const F tau = (F)(1.0 / (2.0 * (temporal ? 3 : 2)));  // the usual step bound 1 / (2·dims)
    const F shrink = weight > 0 ? tau / weight : F(0);
    // Missing neighbours read a row of zeros (dual) or the row itself (primal), so that the inner
    // loops have no branches and vectorise.
    const std::vector<F> zeros(W, F(0));

    auto divergence = [&]() {  // u = f + ∇ᵀp
        forEachStripe(H, [&](int, const Range& rows) {
            for (int r = rows.start; r < rows.end; r++)
                for (int t = 0; t < T; t++) {
                    const F* fr = f.row<F>(t, r);
                    const F* x = px_.row<F>(t, r);
                    const F* y = py_.row<F>(t, r);
                    const F* yUp = r > 0 ? py_.row<F>(t, r - 1) : zeros.data();
                    F* ur = u.row<F>(t, r);
                    ur[0] = fr[0] - x[0] - y[0] + yUp[0];
                    for (int c = 1; c < W; c++)
                        ur[c] = fr[c] + x[c - 1] - x[c] - y[c] + yUp[c];
                    if (temporal) {
                        const F* z = pt_.row<F>(t, r);
                        const F* zPrev = t > 0 ? pt_.row<F>(t - 1, r) : zeros.data();
                        for (int c = 0; c < W; c++)
                            ur[c] += wt * (zPrev[c] - z[c]);
                    }
                }
        });
    };

    for (int it = 0; it < iterations; it++) {
        divergence();
        forEachStripe(H, [&](int, const Range& rows) {
            // Local copies: through the lambda's references GCC must assume a store to the dual
            // could change them, and then it does not vectorise.
            const F wtL = wt, tauL = tau, shrinkL = shrink;
            std::vector<F> gxRow(W);
            F* __restrict gx = gxRow.data();
            for (int r = rows.start; r < rows.end; r++)
                for (int t = 0; t < T; t++) {
                    // The dual rows never alias u's: __restrict lets GCC vectorise without
                    // more run-time overlap checks than it is willing to emit.
                    const F* ur = u.row<F>(t, r);
                    const F* uDown = r + 1 < H ? u.row<F>(t, r + 1) : ur;
                    F* __restrict x = px_.row<F>(t, r);
                    F* __restrict y = py_.row<F>(t, r);
                    if (temporal) {
                        const int nextOffset = t + 1 < T ? W : 0;  // frames are interleaved by row
                        F* __restrict z = pt_.row<F>(t, r);
                        for (int c = 0; c + 1 < W; c++)
                            gx[c] = ur[c + 1] - ur[c];
                        gx[W - 1] = 0;
                        dualRow3(W, gx, ur, uDown, ur + nextOffset, wtL, tauL, shrinkL, x, y, z);
                    } else {
                        for (int c = 0; c + 1 < W; c++)
                            gx[c] = ur[c + 1] - ur[c];
                        gx[W - 1] = 0;
                        for (int c = 0; c < W; c++) {
                            const F gy = uDown[c] - ur[c];
                            const F d = 1 / (1 + shrinkL * std::sqrt(gx[c] * gx[c] + gy * gy));
                            x[c] = (x[c] - tauL * gx[c]) * d;
                            y[c] = (y[c] - tauL * gy) * d;
                        }
                    }
                }
        });
    }
    divergence();
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
