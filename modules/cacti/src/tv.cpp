// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "tv.hpp"

namespace cv {
namespace cacti {
namespace detail {

namespace {

/* Output rows per stripe. Each stripe also steps the rows its steps reach into (one more per step
   on either side), so taller stripes recompute less and hold more: at 32 rows, 3 steps and 1080p,
   the 4 local arrays of a stripe are about 12 MB and the recomputed rows add 12 %. */
const int kTVStripeRows = 32;

/* One row of one frame of the dual step p ← (p − τ∇u) / (1 + (τ/w)|∇u|): u and the rows below
   (down) and in the next frame (next), which are u itself at the last row or frame, where the
   forward difference is 0. FromZero skips reading p (it is 0). Free functions with __restrict
   arguments: written inline in the pass, GCC 12 does not vectorise them. */
template <typename F, bool Temporal, bool FromZero>
void dualRow(int W, const F* __restrict u, const F* __restrict down, const F* __restrict next, F wt, F tau,
             F shrink, F* __restrict gx, F* __restrict x, F* __restrict y, F* __restrict z)
{
    for (int c = 0; c + 1 < W; c++)
        gx[c] = u[c + 1] - u[c];
    gx[W - 1] = 0;
    for (int c = 0; c < W; c++) {
        const F gy = down[c] - u[c];
        const F gt = Temporal ? wt * (next[c] - u[c]) : F(0);
        const F d = 1 / (1 + shrink * std::sqrt(gx[c] * gx[c] + gy * gy + gt * gt));
        x[c] = ((FromZero ? F(0) : x[c]) - tau * gx[c]) * d;
        y[c] = ((FromZero ? F(0) : y[c]) - tau * gy) * d;
        if (Temporal)
            z[c] = ((FromZero ? F(0) : z[c]) - tau * gt) * d;
    }
}

/* One row of one frame of u = f + ∇ᵀp: x and y are the dual's row, yUp the row above (zeros at
   the first row), z and zPrev the time component here and in the previous frame (zeros at the
   first frame). */
template <typename F, bool Temporal>
void divergenceRow(int W, const F* __restrict f, const F* __restrict x, const F* __restrict y,
                   const F* __restrict yUp, const F* __restrict z, const F* __restrict zPrev, F wt, F* __restrict u)
{
    u[0] = f[0] - x[0] - y[0] + yUp[0];
    for (int c = 1; c < W; c++)
        u[c] = f[c] + x[c - 1] - x[c] - y[c] + yUp[c];
    if (Temporal)
        for (int c = 0; c < W; c++)
            u[c] += wt * (zPrev[c] - z[c]);
}

/* The steps for the output rows [a, b) of one stripe. With K steps, u after step k is needed on
   the rows U(k) = [a − (K − k), b + (K − k)) and p after step k on P(k) = [U(k).start − 1,
   U(k).end): the divergence reads the row above, the gradient the row below. Every value is then
   computed from values that are themselves exact, with borders only where the volume has them. */
template <typename F, bool Temporal> class StripeSteps
{
public:
    StripeSteps(const Volume& f, int iterations, F weight, F temporalWeight)
        : f_(f), T_(f.frames), H_(f.size.height), W_(f.size.width), K_(iterations), wt_(temporalWeight),
          tau_((F)(1.0 / (2.0 * (Temporal ? 3 : 2)))), shrink_(weight > 0 ? tau_ / weight : F(0)), zeros_(W_, F(0)),
          gx_(W_)
    {
    }

    void run(const Range& rows, Volume& out)
    {
        const int a = rows.start, b = rows.end;
        base_ = std::max(0, a - K_);
        const int top = std::min(H_, b + K_);
        const size_t size = (size_t)(top - base_) * T_ * W_;
        for (std::vector<F>* v : {&px_, &py_, &u_})
            v->resize(std::max(v->size(), size));
        if (Temporal)
            pt_.resize(std::max(pt_.size(), size));

        auto U = [&](int k) { return Range(std::max(0, a - (K_ - k) - 1), std::min(H_, b + (K_ - k))); };
        auto P = [&](int k) { return Range(std::max(0, a - (K_ - k) - 1), std::min(H_, b + (K_ - k))); };
        auto fRow = [&](int r, int t) { return f_.row<F>(t, r); };
        auto localRow = [&](int r, int t) { return (const F*)local(u_, r, t); };

        dualStep<true>(P(1), fRow);  // u after no step is f itself
        for (int k = 2; k <= K_; k++) {
            divergence(U(k - 1), [&](int r, int t) { return local(u_, r, t); });
            dualStep<false>(P(k), localRow);
        }
        divergence(rows, [&](int r, int t) { return out.row<F>(t, r); });
    }

private:
    F* local(std::vector<F>& v, int r, int t) { return v.data() + ((size_t)(r - base_) * T_ + t) * W_; }

    template <bool FromZero, typename URow> void dualStep(const Range& rows, const URow& uRow)
    {
        for (int r = rows.start; r < rows.end; r++)
            for (int t = 0; t < T_; t++) {
                const F* u = uRow(r, t);
                const F* down = r + 1 < H_ ? uRow(r + 1, t) : u;
                const F* next = Temporal && t + 1 < T_ ? uRow(r, t + 1) : u;
                dualRow<F, Temporal, FromZero>(W_, u, down, next, wt_, tau_, shrink_, gx_.data(), local(px_, r, t),
                                               local(py_, r, t), Temporal ? local(pt_, r, t) : nullptr);
            }
    }

    template <typename OutRow> void divergence(const Range& rows, const OutRow& outRow)
    {
        for (int r = rows.start; r < rows.end; r++)
            for (int t = 0; t < T_; t++) {
                const F* z = Temporal ? local(pt_, r, t) : nullptr;
                const F* zPrev = Temporal ? (t > 0 ? local(pt_, r, t - 1) : zeros_.data()) : nullptr;
                divergenceRow<F, Temporal>(W_, f_.row<F>(t, r), local(px_, r, t), local(py_, r, t),
                                           r > 0 ? local(py_, r - 1, t) : zeros_.data(), z, zPrev, wt_,
                                           outRow(r, t));
            }
    }

    const Volume& f_;
    const int T_, H_, W_, K_;
    const F wt_, tau_, shrink_;
    const std::vector<F> zeros_;
    std::vector<F> gx_, px_, py_, pt_, u_;
    int base_ = 0;
};

template <typename F, bool Temporal>
void denoiseStripes(const Volume& f, Volume& u, F weight, F temporalWeight, int iterations)
{
    const int H = f.size.height, n = stripeCount(H, kTVStripeRows);
    // One set of local arrays per worker, not per stripe: a fresh one would be page-faulted in.
    parallel_for_(
        Range(0, n),
        [&](const Range& stripes) {
            StripeSteps<F, Temporal> steps(f, iterations, weight, temporalWeight);
            for (int s = stripes.start; s < stripes.end; s++)
                steps.run(Range(s * kTVStripeRows, std::min(H, (s + 1) * kTVStripeRows)), u);
        },
        std::max(1, std::min(n, getNumThreads())));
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
