// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the projection step and progress measures that GAP-type solvers (GAP-TV, plug-and-play
// GAP) and ADMM share. All of them alternate a cheap, exact step onto the measurements (possible
// because ΦΦᵀ is diagonal) with a prior step (a denoiser).

#ifndef OPENCV_CACTI_GAP_HPP
#define OPENCV_CACTI_GAP_HPP

#include "kernels.hpp"

namespace cv {
namespace cacti {
namespace detail {

template <typename F> class MeasurementProjection
{
public:
    /* ρ = 0 gives GAP's projection, ρ > 0 ADMM's x-update (see project()). */
    MeasurementProjection(const Mat& y, const Mask& mask, double rho = 0)
        : y_(y), m_(mask), T_(mask.frames()), size_(mask.size()), yNorm_(norm(y))
    {
        // 1 / (Σ_t M_t² + ρ), with 0 where that is 0 (a pixel never open, ρ = 0): no update there.
        Mat denominator = gramDiagonal(m_, size_) + rho;
        Mat open = denominator > 0;
        denominator.setTo(1, ~open);
        Mat inv = 1.0 / denominator;
        inv.setTo(0, ~open);
        inv.convertTo(invDenominator_, y.type());
    }

    /* x ← v + Φᵀ((target − Φv) ⊘ (Σ_t M_t² + ρ)). With @p accumulate (accelerated GAP) the target
       first accumulates the residual, yAcc ← yAcc + (y − Φv), starting from y; otherwise it is y.
       x may be v. */
    void project(const Volume& v, Volume& x, bool accumulate)
    {
        const int W = size_.width;
        if (accumulate && yAcc_.empty())
            y_.copyTo(yAcc_);
        forEachStripe(size_.height, [&](int, const Range& rows) {
            std::vector<F> step(W);
            for (int r = rows.start; r < rows.end; r++) {
                codedRow<F>(m_, T_, r, W, [&](int t) { return v.row<F>(t, r); }, step.data());
                const F* yr = y_.ptr<F>(r);
                const F* inv = invDenominator_.ptr<F>(r);
                F* acc = accumulate ? yAcc_.ptr<F>(r) : nullptr;
                for (int c = 0; c < W; c++) {
                    F target = yr[c];
                    if (acc) {
                        acc[c] += yr[c] - step[c];
                        target = acc[c];
                    }
                    step[c] = (target - step[c]) * inv[c];
                }
                for (int t = 0; t < T_; t++) {
                    const float* mt = m_.row(t, r);
                    const F* vt = v.row<F>(t, r);
                    F* xt = x.row<F>(t, r);
                    for (int c = 0; c < W; c++)
                        xt[c] = vt[c] + mt[c] * step[c];
                }
            }
        });
    }

    /* Progress of the estimate @p x: its misfit ||y − Φx|| / ||y|| and its change since the last
       call, ||x − prev|| / ||x||; then prev = x. The first call measures the change from 0. */
    Vec2d progress(const Volume& x)
    {
        const int W = size_.width;
        if (previous_.empty()) {
            previous_.create(T_, size_, x.depth());
            previous_.setTo(0);
        }
        const Vec3d s = sumOverStripes<3>(size_.height, [&](const Range& rows) {
            std::vector<F> coded(W);
            Vec3d acc;
            for (int r = rows.start; r < rows.end; r++) {
                codedRow<F>(m_, T_, r, W, [&](int t) { return x.row<F>(t, r); }, coded.data());
                const F* yr = y_.ptr<F>(r);
                F ee[8] = {0, 0, 0, 0, 0, 0, 0, 0}, dd[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xx[8] = {0, 0, 0, 0, 0, 0, 0, 0};
                forEachInLanes(W, [&](int c, int k) {
                    const F e = yr[c] - coded[c];
                    ee[k] += e * e;
                });
                for (int t = 0; t < T_; t++) {
                    const F* xt = x.row<F>(t, r);
                    F* pt = previous_.row<F>(t, r);
                    forEachInLanes(W, [&](int c, int k) {
                        const F d = xt[c] - pt[c];
                        dd[k] += d * d;
                        xx[k] += xt[c] * xt[c];
                        pt[c] = xt[c];
                    });
                }
                acc[0] += sumLanes(ee);
                acc[1] += sumLanes(dd);
                acc[2] += sumLanes(xx);
            }
            return acc;
        });
        return Vec2d(yNorm_ > 0 ? std::sqrt(s[0]) / yNorm_ : 0.0, s[2] > 0 ? std::sqrt(s[1] / s[2]) : 0.0);
    }

    /* The intensity scale of the data: the largest value of the still-scene estimate. Priors whose
       weight is set relative to it then do not depend on the data's units. */
    double intensityScale(const Volume& still) const
    {
        double hi = 0;
        minMaxLoc(still.frame(0), nullptr, &hi);
        return hi > 0 ? hi : 1.0;
    }

private:
    const Mat y_;
    const MaskRows m_;
    const int T_;
    const Size size_;
    const double yNorm_;
    Mat invDenominator_;
    Mat yAcc_;
    Volume previous_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
