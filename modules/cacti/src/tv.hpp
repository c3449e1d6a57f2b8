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
   τ = 1/6. temporalWeight = 0 gives per-frame 2-D TV. A few steps from zero are a milder,
   edge-keeping smoothing than the converged ROF, which is why the solvers use it this way.
   The first step from zero is u = f − τ∇ᵀ(∇f / (1 + (τ/weight)|∇f|)), where flat enough a
   step of the heat equation: its highest frequency, ∇ᵀ∇'s eigenvalue 8 in a frame, comes back
   times 1 − 8τ. τ = 1/6 damps it (−1/3) in 2-D and 3-D alike; 2-D's usual 1/4 returns it whole with
   its sign flipped, which a GAP-TV of one step per iteration never removes (measured on drop40:
   25.7 dB at τ = 1/4 against 33.0 dB at 1/6, and 33.4 against 34.5 dB with 3 steps).

   The volume is done in row stripes (TVStripeSteps) that each run every step on their own rows
   plus the rows the steps reach into from either side, so the dual never leaves the cache; every
   value is the one the steps give done one after the other over the whole volume. @p u is created
   and must not be @p f. */
void denoiseTV(const Volume& f, Volume& u, double weight, double temporalWeight, int iterations);

/* The fewest output rows a stripe is given. A stripe steps the 2K rows it shares with its
   neighbours as well as its own, and its working set does not grow with its height, so the rows
   are split into one stripe per worker, unless that would make stripes this short. */
const int kTVMinStripeRows = 16;

//! The rings of one worker's TV stripe, kept by a caller that denoises many times.
template <typename F> struct TVWorkspace
{
    std::vector<F> px, py, pt, u;
    // For sweepTV(): the ring of input rows; one row's block and a row of scratch for its callers.
    std::vector<F> input, output, scratch;
};

//! One TVWorkspace per worker.
template <typename F> using TVWorkspaces = std::vector<TVWorkspace<F>>;

//! How many workers forEachTVStripe() splits @p rows rows between.
inline int tvWorkers(int rows)
{
    return shareCount(rows, kTVMinStripeRows);
}

//! forEachShare() with the TV stripes' shortest share.
template <typename Body> void forEachTVStripe(int rows, const Body& body)
{
    forEachShare(rows, kTVMinStripeRows, body);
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

/* The steps of denoiseTV for the output rows [a, b) of one stripe, in one sweep down the rows.
   With K steps, u after step k is needed on the rows U(k) = [a − (K − k), b + (K − k)) and the
   dual after step k on P(k) = [U(k).start − 1, U(k).end): the divergence reads the row above, the
   gradient the row below. At sweep position s, for k = 1..K, the sweep updates the dual of row
   s − (k − 1) to step k (it needs u after step k − 1 of that row and the one below, just computed)
   and then u of that row (it needs the dual of that row and the one above). Each value is then
   computed from values that are themselves exact, with borders only where the volume has them, and
   every row is read and written at all K steps within K + 2 sweep positions: the dual lives in a
   ring of K + 2 rows, each step's u in a ring of 2 and the input in a ring of K + 3, which stay in
   cache however tall the stripe.

   inputRow(r) gives the T frames of row r of f as one block (frame t at + t·W); it is called once
   per row, in order, for r in inputRows(), and its block must stay valid until K + 3 more rows have
   been asked for. The result goes to outRow(r, t) for r in [a, b), and rowDone(r) is called once
   all T frames of row r are written, while they are still in cache. */
template <typename F, bool Temporal> class TVStripeSteps
{
public:
    TVStripeSteps(int frames, Size size, int iterations, F weight, F temporalWeight, TVWorkspace<F>& work)
        : T_(frames), H_(size.height), W_(size.width), K_(iterations), wt_(temporalWeight),
          tau_((F)(1.0 / 6.0)), shrink_(weight > 0 ? tau_ / weight : F(0)), zeros_(W_, F(0)),
          gx_(W_), px_(work.px), py_(work.py), pt_(work.pt), u_(work.u), input_(K_ + 3)
    {
        const size_t block = (size_t)T_ * W_, dualRows = (size_t)K_ + 2;
        for (std::vector<F>* v : {&px_, &py_})
            v->resize(std::max(v->size(), dualRows * block));
        if (Temporal)
            pt_.resize(std::max(pt_.size(), dualRows * block));
        u_.resize(std::max(u_.size(), (size_t)std::max(K_ - 1, 1) * 2 * block));
    }

    //! The rows of f that the output rows @p rows depend on.
    Range inputRows(const Range& rows) const { return U(rows, 0); }

    //! How many of the latest input rows the steps still read (see the class comment).
    int inputWindow() const { return K_ + 3; }

    template <typename InputRow, typename OutRow, typename RowDone>
    void run(const Range& rows, const InputRow& inputRow, const OutRow& outRow, const RowDone& rowDone)
    {
        const Range in = inputRows(rows);
        int nextInput = in.start;
        auto fRow = [&](int r, int t) { return input_[r % input_.size()] + (size_t)t * W_; };
        auto uRow = [&](int k, int r, int t) {  // u after step k ≥ 1 (k < K), row r, frame t
            return u_.data() + (((size_t)(k - 1) * 2 + r % 2) * T_ + t) * W_;
        };
        const Range first = P(rows, 1);
        for (int s = first.start; s < rows.end + K_ - 1; s++) {
            // The input up to row s + 1, which the first dual step of row s reads.
            for (; nextInput <= std::min(s + 1, in.end - 1); nextInput++)
                input_[nextInput % input_.size()] = inputRow(nextInput);
            for (int k = 1; k <= K_; k++) {
                const int r = s - (k - 1);
                const Range p = P(rows, k), u = U(rows, k);
                const bool dual = r >= p.start && r < p.end, divergence = r >= u.start && r < u.end;
                auto previous = [&](int rr, int t) { return (const F*)uRow(k - 1, rr, t); };
                auto own = [&](int rr, int t) { return uRow(k, rr, t); };
                /* Frame by frame, the dual of frame t and then u of frame t, which reads that dual
                   while it is still in L1. (The dual of frame t reads u of frame t + 1 one step
                   back, which is complete.) */
                for (int t = 0; t < T_; t++) {
                    if (dual) {
                        if (k == 1)
                            dualFrame<true>(r, t, fRow);
                        else
                            dualFrame<false>(r, t, previous);
                    }
                    if (divergence) {
                        if (k == K_)
                            divergenceFrame(r, t, fRow, outRow);
                        else
                            divergenceFrame(r, t, fRow, own);
                    }
                }
                if (divergence && k == K_)
                    rowDone(r);
            }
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
    F* dual(std::vector<F>& v, int r, int t)
    {
        return v.data() + ((size_t)(r % (K_ + 2)) * T_ + t) * W_;
    }

    template <bool FromZero, typename URow> void dualFrame(int r, int t, const URow& uRow)
    {
        const F* u = uRow(r, t);
        const F* down = r + 1 < H_ ? uRow(r + 1, t) : u;
        const F* next = Temporal && t + 1 < T_ ? uRow(r, t + 1) : u;
        tvDualRow<F, Temporal, FromZero>(W_, u, down, next, wt_, tau_, shrink_, gx_.data(), dual(px_, r, t),
                                         dual(py_, r, t), Temporal ? dual(pt_, r, t) : nullptr);
    }

    template <typename FRow, typename OutRow>
    void divergenceFrame(int r, int t, const FRow& fRow, const OutRow& outRow)
    {
        const F* z = Temporal ? dual(pt_, r, t) : nullptr;
        const F* zPrev = Temporal ? (t > 0 ? dual(pt_, r, t - 1) : zeros_.data()) : nullptr;
        tvDivergenceRow<F, Temporal>(W_, fRow(r, t), dual(px_, r, t), dual(py_, r, t),
                                     r > 0 ? dual(py_, r - 1, t) : zeros_.data(), z, zPrev, wt_, outRow(r, t));
    }

    const int T_, H_, W_, K_;
    const F wt_, tau_, shrink_;
    const std::vector<F> zeros_;
    std::vector<F> gx_;
    std::vector<F>&px_, &py_, &pt_, &u_;  // rings: K + 2 rows of the dual, 2 rows of u per step
    std::vector<const F*> input_;          // a ring of the latest input rows
};

/* denoiseTV for a caller that makes each input row itself, in one sweep per worker.
   makeInput(worker, share, r, block) writes the T frames of input row r (frame t at + t·W) into
   @p block, for the worker whose own rows are @p share; outRow(worker, r, t) and
   rowDone(worker, r) are as in TVStripeSteps::run(). Each worker's ring of input rows is
   work[worker].input, and its .output (T·W values) and .scratch (W values) are the callbacks' own. */
template <typename F, bool Temporal, typename MakeInput, typename OutRow, typename RowDone>
void sweepTV(int frames, Size size, int steps, F weight, F temporalWeight, TVWorkspaces<F>& work,
             const MakeInput& makeInput, const OutRow& outRow, const RowDone& rowDone)
{
    const size_t block = (size_t)frames * size.width;
    work.resize(std::max((int)work.size(), tvWorkers(size.height)));
    forEachTVStripe(size.height, [&](int w, const Range& share) {
        TVStripeSteps<F, Temporal> tv(frames, size, steps, weight, temporalWeight, work[w]);
        std::vector<F>& ring = work[w].input;
        ring.resize(std::max(ring.size(), (size_t)tv.inputWindow() * block));
        work[w].output.resize(std::max(work[w].output.size(), block));
        work[w].scratch.resize(std::max(work[w].scratch.size(), (size_t)size.width));
        tv.run(
            share,
            [&](int r) {
                F* b = ring.data() + (size_t)(r % tv.inputWindow()) * block;
                makeInput(w, share, r, b);
                return (const F*)b;
            },
            [&](int r, int t) { return outRow(w, r, t); }, [&](int r) { rowDone(w, r); });
    });
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
