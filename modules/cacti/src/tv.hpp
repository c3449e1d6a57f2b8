// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: total-variation denoising of a Volume, shared by GAP-TV, ADMM-TV, plug-and-play and the
// TV denoiser.

#ifndef OPENCV_CACTI_TV_HPP
#define OPENCV_CACTI_TV_HPP

#include "kernels.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* ROF denoising, u ≈ argmin ½||u − f||² + weight·TV(u), by @p iterations steps of Chambolle's dual
   projection from a zero dual:
       u = f + ∇ᵀp,   p ← (p − τ∇u) / (1 + (τ/weight)|∇u|),
   with ∇ forward differences along x, y and (scaled by @p temporalWeight) t, reflecting borders and
   τ = 1 / (2·dims). temporalWeight = 0 gives per-frame 2-D TV. A few steps from zero are a milder,
   edge-keeping smoothing than the converged ROF, which is why the solvers use it this way.

   The volume is done in row stripes (TVStripeSteps) that each run every step on their own rows
   plus the rows the steps reach into from either side, so the dual never leaves the cache; every
   value is the one the steps give done one after the other over the whole volume. @p u is created
   and must not be @p f. */
void denoiseTV(const Volume& f, Volume& u, double weight, double temporalWeight, int iterations);

/* Output rows per stripe. Each stripe also steps the rows its steps reach into (one more per step
   on either side), so taller stripes recompute less and hold more: at 32 rows, 3 steps and 1080p,
   the 4 local arrays of a stripe are about 12 MB and the recomputed rows add 12 %. */
const int kTVStripeRows = 32;

//! The local arrays of one worker's TV stripes, kept by a caller that denoises many times.
template <typename F> struct TVWorkspace
{
    std::vector<F> px, py, pt, u, input;
};

/* Calls body(worker, stripes) in parallel, once for each of @p workers workers, with that worker's
   share of the kTVStripeRows-row stripes of @p rows rows: one set of local arrays per worker, not
   per stripe, since a fresh one would be page-faulted in. */
template <typename Body> void forEachTVStripe(int rows, int workers, const Body& body)
{
    const int n = stripeCount(rows, kTVStripeRows);
    parallel_for_(
        Range(0, workers),
        [&](const Range& range) {
            for (int w = range.start; w < range.end; w++) {
                std::vector<Range> stripes;
                for (int s = w * n / workers; s < (w + 1) * n / workers; s++)
                    stripes.emplace_back(s * kTVStripeRows, std::min(rows, (s + 1) * kTVStripeRows));
                body(w, stripes);
            }
        },
        workers);
}

//! How many workers forEachTVStripe() should use for @p rows rows.
inline int tvWorkers(int rows)
{
    return std::max(1, std::min(stripeCount(rows, kTVStripeRows), getNumThreads()));
}

/* One row of one frame of the dual step p ← (p − τ∇u) / (1 + (τ/w)|∇u|): u and the rows below
   (down) and in the next frame (next), which are u itself at the last row or frame, where the
   forward difference is 0. FromZero skips reading p (it is 0). Free functions with __restrict
   arguments: written inline in the pass, GCC 12 does not vectorise them. */
template <typename F, bool Temporal, bool FromZero>
CACTI_ROW_KERNEL void tvDualRow(int W, const F* __restrict u, const F* __restrict down, const F* __restrict next, F wt, F tau,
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
CACTI_ROW_KERNEL void tvDivergenceRow(int W, const F* __restrict f, const F* __restrict x, const F* __restrict y,
                     const F* __restrict yUp, const F* __restrict z, const F* __restrict zPrev, F wt,
                     F* __restrict u)
{
    // One loop: a second one over u for the time term would stream the row through the cache again.
    u[0] = f[0] - x[0] - y[0] + yUp[0] + (Temporal ? wt * (zPrev[0] - z[0]) : F(0));
    for (int c = 1; c < W; c++)
        u[c] = f[c] + x[c - 1] - x[c] - y[c] + yUp[c] + (Temporal ? wt * (zPrev[c] - z[c]) : F(0));
}

/* The steps of denoiseTV for the output rows [a, b) of one stripe, in arrays of the stripe's own.
   With K steps, u after step k is needed on the rows U(k) = [a − (K − k), b + (K − k)) and p after
   step k on P(k) = [U(k).start − 1, U(k).end): the divergence reads the row above, the gradient the
   row below. Every value is then computed from values that are themselves exact, with borders only
   where the volume has them. f comes from fRow(r, t) (row r of frame t, for r in inputRows()); the
   result goes to outRow(r, t) for r in [a, b), and rowDone(r) is called once all T frames of row
   r are written, while they are still in cache. */
template <typename F, bool Temporal> class TVStripeSteps
{
public:
    TVStripeSteps(int frames, Size size, int iterations, F weight, F temporalWeight, TVWorkspace<F>& work)
        : T_(frames), H_(size.height), W_(size.width), K_(iterations), wt_(temporalWeight),
          tau_((F)(1.0 / (2.0 * (Temporal ? 3 : 2)))), shrink_(weight > 0 ? tau_ / weight : F(0)), zeros_(W_, F(0)),
          gx_(W_), px_(work.px), py_(work.py), pt_(work.pt), u_(work.u)
    {
    }

    //! The rows of f that the output rows @p rows depend on.
    Range inputRows(const Range& rows) const { return U(rows, 0); }

    template <typename FRow, typename OutRow, typename RowDone>
    void run(const Range& rows, const FRow& fRow, const OutRow& outRow, const RowDone& rowDone)
    {
        base_ = std::max(0, rows.start - K_);
        const size_t size = (size_t)(std::min(H_, rows.end + K_) - base_) * T_ * W_;
        for (std::vector<F>* v : {&px_, &py_})
            v->resize(std::max(v->size(), size));
        if (Temporal)
            pt_.resize(std::max(pt_.size(), size));
        u_.resize(std::max(u_.size(), (size_t)2 * T_ * W_));
        auto ring = [&](int r, int t) { return u_.data() + ((size_t)(r % 2) * T_ + t) * W_; };
        auto ringRow = [&](int r, int t) { return (const F*)ring(r, t); };

        for (int r = P(rows, 1).start; r < P(rows, 1).end; r++)
            dualRow<true>(r, fRow);  // u after no step is f itself
        /* Each later step in one sweep down the rows: u of row r, then the dual of row r − 1, which
           needs u of rows r − 1 and r. The divergence of row r reads the dual of rows r and r − 1
           before the sweep overwrites them, so the dual is updated in place, and u needs only the
           two rows in the ring. The dual's rows are then read once per step, while in cache. */
        for (int k = 2; k <= K_; k++) {
            const Range u = U(rows, k - 1), p = P(rows, k);
            for (int r = u.start; r < u.end; r++) {
                divergenceRow(r, fRow, ring);
                if (r - 1 >= p.start)
                    dualRow<false>(r - 1, ringRow);
            }
            if (p.end == u.end)  // the last row of the volume: its own "row below"
                dualRow<false>(p.end - 1, ringRow);
        }
        for (int r = rows.start; r < rows.end; r++) {
            divergenceRow(r, fRow, outRow);
            rowDone(r);
        }
    }

private:
    Range U(const Range& rows, int k) const
    {
        return Range(std::max(0, rows.start - (K_ - k)), std::min(H_, rows.end + (K_ - k)));
    }
    Range P(const Range& rows, int k) const
    {
        return Range(std::max(0, rows.start - (K_ - k) - 1), std::min(H_, rows.end + (K_ - k)));
    }
    F* local(std::vector<F>& v, int r, int t) { return v.data() + ((size_t)(r - base_) * T_ + t) * W_; }

    template <bool FromZero, typename URow> void dualRow(int r, const URow& uRow)
    {
        for (int t = 0; t < T_; t++) {
            const F* u = uRow(r, t);
            const F* down = r + 1 < H_ ? uRow(r + 1, t) : u;
            const F* next = Temporal && t + 1 < T_ ? uRow(r, t + 1) : u;
            tvDualRow<F, Temporal, FromZero>(W_, u, down, next, wt_, tau_, shrink_, gx_.data(), local(px_, r, t),
                                             local(py_, r, t), Temporal ? local(pt_, r, t) : nullptr);
        }
    }

    template <typename FRow, typename OutRow> void divergenceRow(int r, const FRow& fRow, const OutRow& outRow)
    {
        for (int t = 0; t < T_; t++) {
            const F* z = Temporal ? local(pt_, r, t) : nullptr;
            const F* zPrev = Temporal ? (t > 0 ? local(pt_, r, t - 1) : zeros_.data()) : nullptr;
            tvDivergenceRow<F, Temporal>(W_, fRow(r, t), local(px_, r, t), local(py_, r, t),
                                         r > 0 ? local(py_, r - 1, t) : zeros_.data(), z, zPrev, wt_, outRow(r, t));
        }
    }

    const int T_, H_, W_, K_;
    const F wt_, tau_, shrink_;
    const std::vector<F> zeros_;
    std::vector<F> gx_;
    std::vector<F>&px_, &py_, &pt_, &u_;  // u_: two rows, a ring
    int base_ = 0;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
