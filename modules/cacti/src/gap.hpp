// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the projection step and progress measures that GAP-type solvers (GAP-TV, plug-and-play
// GAP) and ADMM share. All of them alternate a cheap, exact step onto the measurements (possible
// because ΦΦᵀ is diagonal) with a prior step (a denoiser).

#ifndef OPENCV_CACTI_GAP_HPP
#define OPENCV_CACTI_GAP_HPP

#include "kernels.hpp"
#include "tv.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* What a MeasurementProjection writes at the size of an image or a volume, kept by a solver between
   solves: a fresh buffer is page-faulted in on every solve, which at 256×256 costs as much as a
   third of an iteration. */
struct ProjectionBuffers
{
    Mat invDenominator, yAcc, yAccNext;
    Volume previous;
};

/* Checks the σ schedule σ_k = max(end, start·decay^k) of a denoising solver (plug-and-play GAP,
   DeSCI), whose keys are sigma_start, sigma_end and sigma_decay; @p owner ("PnP-GAP") starts the
   message. */
inline void checkSigmaSchedule(double start, double end, double decay, const char* owner)
{
    if (!(start > 0 && std::isfinite(start)))
        CV_Error_(Error::StsOutOfRange,
                  ("%s sigmaStart must be finite and > 0 (key sigma_start), not %g", owner, start));
    if (!(end > 0 && end <= start))
        CV_Error_(Error::StsOutOfRange,
                  ("%s sigmaEnd must be > 0 and <= sigmaStart (keys sigma_end, sigma_start), not %g with %g", owner,
                   end, start));
    if (!(decay > 0 && decay <= 1))
        CV_Error_(Error::StsOutOfRange, ("%s sigmaDecay must be in (0, 1] (key sigma_decay), not %g", owner, decay));
}

/* The prior's weight scale for data whose still-scene estimate peaks at @p largest
   (stillSceneEstimate()'s result): priors weighted relative to it do not depend on the data's units. */
inline double intensityScale(double largest)
{
    return largest > 0 ? largest : 1.0;
}

template <typename F> class MeasurementProjection
{
public:
    /* ρ = 0 gives GAP's projection, ρ > 0 ADMM's x-update (see project()); @p gram is Σ_t M_t²
       (MaskSums::squares). The images and volumes it works in are @p buffers'. */
    MeasurementProjection(const Mat& y, const Mask& mask, const Mat& gram, ProjectionBuffers& buffers,
                          double rho = 0)
        : y_(y), m_(mask), T_(mask.frames()), size_(mask.size()), yNorm_(norm(y)),
          invDenominator_(buffers.invDenominator), yAcc_(buffers.yAcc), yAccNext_(buffers.yAccNext),
          previous_(buffers.previous)
    {
        // 1 / (Σ_t M_t² + ρ), with 0 where that is 0 (a pixel never open, ρ = 0): no update there.
        invDenominator_.create(size_, y.type());
        const F r = (F)rho;
        forEachStripe(size_.height, [&](int, const Range& rows) {
            for (int row = rows.start; row < rows.end; row++) {
                const float* g = gram.ptr<float>(row);
                F* inv = invDenominator_.ptr<F>(row);
                for (int c = 0; c < size_.width; c++) {
                    const F d = (F)g[c] + r;
                    inv[c] = d > 0 ? F(1) / d : F(0);
                }
            }
        });
    }

    /* x ← v + Φᵀ((target − Φv) ⊘ (Σ_t M_t² + ρ)). With @p accumulate (accelerated GAP) the target
       first accumulates the residual, yAcc ← yAcc + (y − Φv), starting from y; otherwise it is y.
       x may be v. */
    void project(const Volume& v, Volume& x, bool accumulate)
    {
        startAccumulating(accumulate);
        forEachStripe(size_.height, [&](int, const Range& rows) {
            std::vector<F> step(size_.width);
            for (int r = rows.start; r < rows.end; r++) {
                F* acc = accumulate ? yAcc_.ptr<F>(r) : nullptr;
                projectRow(
                    r, [&](int t) { return v.row<F>(t, r); }, [&](int t) { return x.row<F>(t, r); }, acc, acc,
                    step.data());
            }
        });
    }

    /* One GAP-TV iteration in one pass over the volume: next = denoiseTV(project(x)), returning
       progress() of next against x. Each TV stripe projects the rows of x it needs into its own
       array, the rows it shares with its neighbours too, so the projection never goes through
       memory; the accumulated target is read from one image and written to another, so that a
       shared row adds its residual once. The progress is taken from the rows as they are written,
       against x itself, so no previous estimate is kept. @p next must not be @p x; @p work holds
       the TV stripes' arrays, which a caller may keep between solves. With @p previous the
       projection starts from x + β(x − previous) instead of x, made row by row in the same pass
       (@p momentum is β). Without @p measure the progress is not taken, and is returned as 0. */
    Vec2d projectAndDenoise(const Volume& x, Volume& next, bool accumulate, double weight, double temporalWeight,
                            int steps, TVWorkspaces<F>& work, const Volume* previous = nullptr,
                            double momentum = 0, bool measure = true)
    {
        CV_Assert(&x != &next);
        next.create(T_, size_, x.depth());
        startAccumulating(accumulate);
        if (accumulate)
            yAccNext_.create(yAcc_.size(), yAcc_.type());
        CV_Assert(previous != &next && previous != &x);
        const F w = (F)weight, wt = (F)temporalWeight, beta = (F)momentum;
        Vec3d s;
        if (temporalWeight > 0)
            s = projectAndDenoiseT<true>(x, next, accumulate, w, wt, steps, work, previous, beta, measure);
        else
            s = projectAndDenoiseT<false>(x, next, accumulate, w, F(0), steps, work, previous, beta, measure);
        if (accumulate)
            std::swap(yAcc_, yAccNext_);
        return progressOf(s);
    }

    /* Progress of the estimate @p x: its misfit ||y − Φx|| / ||y|| and its change since the last
       call, ||x − prev|| / ||x||; then prev = x. The first call measures the change from 0. */
    Vec2d progress(const Volume& x)
    {
        if (!hasPrevious_) {
            previous_.create(T_, size_, x.depth());
            previous_.setTo(0);
            hasPrevious_ = true;
        }
        const size_t block = (size_t)T_ * size_.width;
        const Vec3d s = sumOverStripes<3>(size_.height, [&](const Range& rows) {
            std::vector<F> coded(size_.width);
            Vec3d acc;
            for (int r = rows.start; r < rows.end; r++) {
                const F* xr = x.row<F>(0, r);
                acc += rowProgress(r, xr, previous_, coded.data());
                std::copy(xr, xr + block, previous_.row<F>(0, r));
            }
            return acc;
        });
        return progressOf(s);
    }

    /* Row r of project(): out = v + Φᵀ((target − Φv) ⊘ (ΣM² + ρ)), vRow(t) / outRow(t) row r of
       frame t. With @p accIn the target is accIn + (y − Φv), stored to @p accOut unless that is
       null; without, it is y. @p step is W floats of scratch. */
    template <typename VRow, typename OutRow>
    CACTI_ROW_KERNEL void projectRow(int r, const VRow& vRow, const OutRow& outRow, const F* accIn, F* accOut, F* step) const
    {
        const int W = size_.width;
        codedRow<F>(m_, T_, r, W, vRow, step);
        const F* yr = y_.ptr<F>(r);
        const F* inv = invDenominator_.ptr<F>(r);
        for (int c = 0; c < W; c++) {
            F target = yr[c];
            if (accIn) {
                target = accIn[c] + (yr[c] - step[c]);
                if (accOut)
                    accOut[c] = target;
            }
            step[c] = (target - step[c]) * inv[c];
        }
        for (int t = 0; t < T_; t++) {
            const float* mt = m_.row(t, r);
            const F* vt = vRow(t);
            F* ot = outRow(t);
            for (int c = 0; c < W; c++)
                ot[c] = vt[c] + mt[c] * step[c];
        }
    }

    /* Row r's share of ||y − Φu||², ||u − prev||² and ||u||², with u's T frames of the row in one
       block @p u (frame t at + t·W, as a Volume's row r is) and prev a Volume; @p coded is W floats
       of scratch. */
    CACTI_ROW_KERNEL Vec3d rowProgress(int r, const F* u, const Volume& prev, F* coded) const
    {
        const int W = size_.width;
        codedRow<F>(m_, T_, r, W, [&](int t) { return u + (size_t)t * W; }, coded);
        Vec3d s(distanceAndNormRow(y_.ptr<F>(r), (const F*)coded, W)[0], 0, 0);
        for (int t = 0; t < T_; t++) {
            const Vec2d d = distanceAndNormRow(u + (size_t)t * W, prev.row<F>(t, r), W);
            s[1] += d[0];
            s[2] += d[1];
        }
        return s;
    }

    //! The misfit ||y − Φx|| / ||y|| alone, in one pass over @p x.
    double residual(const Volume& x) const { return relativeMisfit<F>(y_, m_, x, yNorm_); }

    //! progress() from the three sums of rowProgress().
    Vec2d progressOf(const Vec3d& s) const
    {
        return Vec2d(yNorm_ > 0 ? std::sqrt(s[0]) / yNorm_ : 0.0, s[2] > 0 ? std::sqrt(s[1] / s[2]) : 0.0);
    }

private:
    // The accumulated target starts from y, on the first accumulating step of this solve.
    void startAccumulating(bool accumulate)
    {
        if (accumulate && !accumulating_) {
            y_.copyTo(yAcc_);
            accumulating_ = true;
        }
    }

    // ||y − Φ next||², ||next − x||² and ||next||² (see projectAndDenoise()).
    template <bool Temporal>
    Vec3d projectAndDenoiseT(const Volume& x, Volume& next, bool accumulate, F weight, F temporalWeight, int steps,
                             TVWorkspaces<F>& work, const Volume* previous, F momentum, bool measure)
    {
        const int W = size_.width;
        const size_t block = (size_t)T_ * W;
        std::vector<Vec3d> partial(size_.height);  // one per row, added in row order: the same for any split
        sweepTV<F, Temporal>(
            T_, size_, steps, weight, temporalWeight, work,
            [&](int w, const Range& share, int r, F* out) {
                const bool own = r >= share.start && r < share.end;
                const F* v = x.row<F>(0, r);
                if (previous) {
                    const F* z = v;
                    const F* zPrevious = previous->row<F>(0, r);
                    for (size_t i = 0; i < block; i++)
                        out[i] = z[i] + momentum * (z[i] - zPrevious[i]);
                    v = out;
                }
                projectRow(
                    r, [&](int t) { return v + (size_t)t * W; }, [&](int t) { return out + (size_t)t * W; },
                    accumulate ? yAcc_.ptr<F>(r) : nullptr, accumulate && own ? yAccNext_.ptr<F>(r) : nullptr,
                    work[w].scratch.data());
            },
            [&](int, int r, int t) { return next.row<F>(t, r); },
            [&](int w, int r) {
                if (measure)
                    partial[r] = rowProgress(r, next.row<F>(0, r), x, work[w].scratch.data());
            });
        Vec3d total;
        for (const Vec3d& p : partial)
            total += p;
        return total;
    }

    const Mat y_;
    const MaskRows m_;
    const int T_;
    const Size size_;
    const double yNorm_;
    Mat &invDenominator_, &yAcc_, &yAccNext_;
    Volume& previous_;
    bool accumulating_ = false, hasPrevious_ = false;
};

/* GAP-TV's iteration at @p params, its momentum included: what the gaptv solver runs, and what
   desci runs before its own iterations. @p scale is the intensity scale the TV weight is relative
   to; @p next and @p previous are volumes the caller keeps between solves. */
template <typename F> class GAPTVIterations
{
public:
    GAPTVIterations(const GAPTVSolver::Params& params, double scale, MeasurementProjection<F>& gap, const Volume& x,
                    Volume& next, Volume& previous, TVWorkspaces<F>& tv)
        : params_(params), weight_(params.tvWeight * scale), gap_(gap), next_(next), previous_(previous), tv_(tv)
    {
        if (params_.momentum > 0) {
            const uchar* kept = previous_.data.data;
            previous_.create(x.frames, x.size, x.depth());
            /* Touched now if new, so that its pages are faulted in by this solve, which has just
               allocated anyway, rather than by the next one, which may be under a time budget. */
            if (previous_.data.data != kept)
                previous_.setTo(0);
        }
    }

    /* One iteration: x ← denoiseTV(project(x)), from x + β(x − previous) after the first. Returns
       the progress, or 0 for both without @p measure (see projectAndDenoise()). */
    Vec2d step(Volume& x, bool measure)
    {
        const bool momentum = params_.momentum > 0;
        /* Each TV step starts its dual from zero, as in the reference GAP-TV. A few dual steps
           from zero are a milder, edge-keeping smoothing than the converged ROF a warm start
           tends to: on drop40, warm starts lost about 1 dB at any weight. */
        const Vec2d p = gap_.projectAndDenoise(x, next_, params_.accelerated, weight_, params_.temporalWeight,
                                               params_.tvIterations, tv_, momentum && started_ ? &previous_ : nullptr,
                                               params_.momentum, measure);
        if (momentum)
            std::swap(previous_.data, x.data);
        std::swap(x.data, next_.data);
        started_ = true;
        return p;
    }

private:
    const GAPTVSolver::Params params_;
    const double weight_;
    MeasurementProjection<F>& gap_;
    Volume &next_, &previous_;  // z_{k-1}, for the extrapolation
    TVWorkspaces<F>& tv_;
    bool started_ = false;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
