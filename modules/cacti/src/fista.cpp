// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include "dct_basis.hpp"
#include "iteration_monitor.hpp"
#include "kernels.hpp"
#include "parameters.hpp"

namespace cv {
namespace cacti {

FISTASolver::Params::Params()
    : lambda(0.01), dctMode(DCT_BLOCKWISE), blockSize(32), temporalDCT(true), stop(50, 1e-4, 0.0)
{
}

void FISTASolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver fista");
    if (!node["lambda"].empty())
        node["lambda"] >> lambda;
    detail::readChoice<int>(node, "dct_mode", "FISTA",
                            {{"blockwise", DCT_BLOCKWISE}, {"framewise", DCT_FRAMEWISE}}, dctMode);
    if (!node["block_size"].empty())
        node["block_size"] >> blockSize;
    // FileStorage has no boolean type: flags are stored as 0 / 1.
    if (!node["temporal_dct"].empty())
        temporalDCT = (int)node["temporal_dct"] != 0;
    cacti::read(node["stop"], stop, stop);
}

void FISTASolver::Params::write(FileStorage& fs) const
{
    fs << "lambda" << lambda;
    fs << "dct_mode" << (dctMode == DCT_FRAMEWISE ? "framewise" : "blockwise");
    fs << "block_size" << blockSize;
    fs << "temporal_dct" << (int)temporalDCT;
    fs << "stop" << stop;
}

namespace {

using detail::DCTBank;
using detail::MaskRows;
using detail::RowWork;
using detail::Tiling;
using detail::Volume;
using detail::frameDCT;
using detail::kMaxBlockSize;
using detail::transformAcross;
using detail::transformAlong;

/* Continuation: the threshold starts at kContinuationStart times its final value and shrinks by
   kContinuationRate per iteration until it gets there (in 25 iterations). The minimiser is the same;
   the path is not. From the still-scene start, x has to move far along the null space of Φ, where
   only the shrinkage moves it, by about one threshold per step, so a large early threshold gets
   it there sooner. On the built-in card scene (blocks of 32, λ = 0.01) it raised the PSNR after 30
   iterations from 26.2 to 28.6 dB; drop40 gained 0.1 dB. */
const double kContinuationStart = 50.0;
const double kContinuationRate = 0.85;

void checkParams(const FISTASolver::Params& p)
{
    CV_Check(p.lambda, p.lambda >= 0 && std::isfinite(p.lambda), "FISTA lambda must be finite and >= 0");
    CV_Check(p.dctMode, p.dctMode == FISTASolver::DCT_BLOCKWISE || p.dctMode == FISTASolver::DCT_FRAMEWISE,
             "FISTA dctMode must be DCT_BLOCKWISE or DCT_FRAMEWISE");
    CV_Check(p.blockSize, p.blockSize >= 2 && p.blockSize <= kMaxBlockSize,
             "FISTA blockSize must be in [2, 64] (key block_size)");
    detail::checkStopCriteria(p.stop);
}

// Soft-thresholds n coefficients by θ, in place.
template <typename F> inline void shrink(F* v, size_t n, F theta)
{
    for (size_t i = 0; i < n; i++) {
        const F a = v[i];
        v[i] = a > theta ? a - theta : (a < -theta ? a + theta : F(0));
    }
}

/* The iterates and their coded images, kept by the solver between calls: at 1080p with T = 8 the
   three volumes are 200 MB, and fresh ones would be page-faulted in for every coded image. */
struct Workspace
{
    Volume x[3];
    Mat px[3];
};

/* FISTA (Beck and Teboulle 2009) on ½‖y − Φx‖² + λ_abs ‖Ψx‖₁, with Ψ orthonormal, so the proximal
   step is Ψᵀ shrink(Ψz, λ_abs / L) exactly.

   Three volumes rotate: x_{k−1}, x_k and the one x_{k+1} is written to. v = x_k + β(x_k − x_{k−1}) is
   never stored: its coded image is the same combination of the stored Φx_k and Φx_{k−1}, so the
   gradient step z = v − Φᵀ(Φv − y) / L is formed row by row where it is consumed. */
template <typename F> class FISTA
{
public:
    FISTA(const Mat& coded, const Mask& mask, const detail::MaskSums& sums, const FISTASolver::Params& params,
          Workspace& work)
        : y_(coded), m_(mask), T_(mask.frames()), size_(mask.size()), params_(params),
          tilesX_(size_.width, params.blockSize), tilesY_(size_.height, params.blockSize), x_(work.x),
          px_(work.px)
    {
        const int depth = coded.depth();
        for (int i = 0; i < 3; i++) {
            x_[i].create(T_, size_, depth);
            px_[i].create(size_, CV_MAKETYPE(depth, 1));
        }
        const detail::L1Scales scales(y_, sums);
        open_ = scales.open;
        yNorm_ = scales.yNorm;
        tau_ = scales.lipschitz > 0 ? 1.0 / scales.lipschitz : 0.0;
        theta_ = params.lambda * scales.intensity;
        if (params.dctMode == FISTASolver::DCT_BLOCKWISE)
            for (const Tiling* t : {&tilesX_, &tilesY_})
                for (int i = 0; i < t->count; i++)
                    bank_.add(t->size(i));
        bank_.add(T_);
    }

    void solve(detail::IterationMonitor& monitor)
    {
        stillSceneEstimate();
        // y = 0 (nothing to fit) or a shut mask (nothing to learn from y): x = 0 is the minimiser.
        if (!(yNorm_ > 0) || !(tau_ > 0)) {
            x_[0].setTo(0);
            monitor.converged();
            return;
        }
        int prev = 0, cur = 0;  // x_{-1} = x_0
        double t = 1, prevDd = -1, theta = theta_ * kContinuationStart;
        F beta = 0;
        for (;;) {
            theta = std::max(theta_, theta);
            const int next = prev == cur ? (cur + 1) % 3 : 3 - prev - cur;
            const Vec3d s = params_.dctMode == FISTASolver::DCT_BLOCKWISE
                                ? blockwiseStep(prev, cur, next, beta, (F)theta)
                                : framewiseStep(prev, cur, next, beta, (F)theta);
            prev = cur;
            cur = next;
            result_ = cur;
            const double change = s[1] > 0 ? std::sqrt(s[0] / s[1]) : 0.0;
            const double residual = std::sqrt(s[2]) / yNorm_;
            if (!monitor.next(residual, change, x_[cur]))
                return;
            // An unchanged estimate from an unaccelerated point is a fixed point of the final prox-gradient
            // map.
            if (s[0] == 0 && theta == theta_ && (beta == 0 || prevDd == 0)) {
                monitor.converged();
                return;
            }
            prevDd = s[0];
            const double tNext = 0.5 * (1 + std::sqrt(1 + 4 * t * t));
            beta = (F)((t - 1) / tNext);
            t = tNext;
            theta *= kContinuationRate;
        }
    }

    const Volume& estimate() const { return x_[result_]; }

private:
    // Every frame y / Σ_t M_t, and its coded image; pixels that are never open start at 0.
    void stillSceneEstimate()
    {
        const int W = size_.width;
        detail::forEachStripe(size_.height, [&](int, const Range& rows) {
            std::vector<F> still(W);
            for (int r = rows.start; r < rows.end; r++) {
                const F* yr = y_.ptr<F>(r);
                const float* o = open_.ptr<float>(r);
                for (int c = 0; c < W; c++)
                    still[c] = o[c] > 0 ? yr[c] / o[c] : F(0);
                for (int t = 0; t < T_; t++)
                    std::copy(still.begin(), still.end(), x_[0].row<F>(t, r));
                detail::codedRow<F>(
                    m_, T_, r, W, [&](int t) { return (const F*)x_[0].row<F>(t, r); }, px_[0].ptr<F>(r));
            }
        });
    }

    // Row r of z = v − Φᵀ(Φv − y) / L, all T frames, into out.
    void gradientRow(int r, int prev, int cur, F beta, F* out, F* scratch) const
    {
        const int W = size_.width;
        const F tau = (F)tau_;
        const F* pc = px_[cur].ptr<F>(r);
        const F* pp = px_[prev].ptr<F>(r);
        const F* yr = y_.ptr<F>(r);
        for (int c = 0; c < W; c++)
            scratch[c] = tau * (pc[c] + beta * (pc[c] - pp[c]) - yr[c]);
        for (int t = 0; t < T_; t++) {
            const F* xc = x_[cur].row<F>(t, r);
            const F* xp = x_[prev].row<F>(t, r);
            const float* mt = m_.row(t, r);
            F* o = out + (size_t)t * W;
            for (int c = 0; c < W; c++)
                o[c] = xc[c] + beta * (xc[c] - xp[c]) - mt[c] * scratch[c];
        }
    }

    // Φx_{k+1} for row r, and its share of ‖x_{k+1} − x_k‖², ‖x_{k+1}‖² and ‖y − Φx_{k+1}‖².
    Vec3d finishRow(int r, int cur, int next)
    {
        const int W = size_.width;
        F* coded = px_[next].ptr<F>(r);
        std::fill(coded, coded + W, F(0));
        F dd[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xx[8] = {0, 0, 0, 0, 0, 0, 0, 0},
          ee[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (int t = 0; t < T_; t++) {
            const F* xn = x_[next].row<F>(t, r);
            const F* xc = x_[cur].row<F>(t, r);
            const float* mt = m_.row(t, r);
            detail::forEachInLanes(W, [&](int c, int k) {
                const F d = xn[c] - xc[c];
                dd[k] += d * d;
                xx[k] += xn[c] * xn[c];
                coded[c] += mt[c] * xn[c];
            });
        }
        const F* yr = y_.ptr<F>(r);
        detail::forEachInLanes(W, [&](int c, int k) {
            const F e = yr[c] - coded[c];
            ee[k] += e * e;
        });
        return Vec3d(detail::sumLanes(dd), detail::sumLanes(xx), detail::sumLanes(ee));
    }

    /* One iteration in one pass: Ψ is local to a block row, so each block row is stepped, transformed,
       shrunk by θ, transformed back and measured while it is in cache. Returns ‖x_{k+1} − x_k‖²,
       ‖x_{k+1}‖² and ‖y − Φx_{k+1}‖². */
    Vec3d blockwiseStep(int prev, int cur, int next, F beta, F theta)
    {
        const int W = size_.width, T = T_;
        const size_t rowLen = (size_t)T * W;
        const bool temporal = params_.temporalDCT;
        std::vector<Vec3d> partial(tilesY_.count);
        parallel_for_(Range(0, tilesY_.count), [&](const Range& range) {
            const int maxRows = std::max(tilesY_.block, tilesY_.size(tilesY_.count - 1));
            std::vector<F> zBuf(maxRows * rowLen), tBuf(maxRows * rowLen), scratch(W);
            std::vector<F*> zr(maxRows), tr(maxRows), xr(maxRows), out(T);
            std::vector<const F*> in(T);
            RowWork<F> rowWork(rowLen, tilesX_.block);
            for (int b = range.start; b < range.end; b++) {
                const int r0 = tilesY_.start(b), n = tilesY_.size(b);
                for (int j = 0; j < n; j++) {
                    zr[j] = zBuf.data() + j * rowLen;
                    tr[j] = tBuf.data() + j * rowLen;
                    xr[j] = x_[next].row<F>(0, r0 + j);
                    gradientRow(r0 + j, prev, cur, beta, zr[j], scratch.data());
                }
                const F* Cy = bank_(n);
                // Forward: columns (z → t), time (t → z), rows, in place; the coefficients end in c.
                transformAcross<F>(zr.data(), tr.data(), n, (int)rowLen, Cy, false);
                std::vector<F*>& c = temporal ? zr : tr;
                if (temporal)
                    for (int j = 0; j < n; j++)
                        temporalRow(tr[j], zr[j], false, in, out);
                for (int j = 0; j < n; j++) {
                    transformAlong(c[j], T, W, tilesX_, bank_, false, rowWork);
                    shrink(c[j], rowLen, theta);
                    transformAlong(c[j], T, W, tilesX_, bank_, true, rowWork);
                }
                if (temporal)
                    for (int j = 0; j < n; j++)
                        temporalRow(zr[j], tr[j], true, in, out);
                transformAcross<F>(tr.data(), xr.data(), n, (int)rowLen, Cy, true);
                Vec3d s;
                for (int j = 0; j < n; j++)
                    s += finishRow(r0 + j, cur, next);
                partial[b] = s;
            }
        });
        Vec3d total;
        for (const Vec3d& p : partial)  // in block-row order, whatever the threads did
            total += p;
        return total;
    }

    // The DCT over the T frames of one interleaved row, src → dst.
    void temporalRow(const F* src, F* dst, bool inverse, std::vector<const F*>& in,
                     std::vector<F*>& out) const
    {
        detail::temporalDCTRow(src, dst, T_, size_.width, bank_(T_), inverse, in, out);
    }

    /* One iteration with whole-frame DCTs, which need whole frames: a gradient pass into x_{k+1},
       cv::dct per frame, a pass over rows that shrinks (with the time DCT around it), the inverse
       cv::dct, and a measuring pass. */
    Vec3d framewiseStep(int prev, int cur, int next, F beta, F theta)
    {
        const int W = size_.width, T = T_;
        const size_t rowLen = (size_t)T * W;
        Volume& xn = x_[next];
        detail::forEachStripe(size_.height, [&](int, const Range& rows) {
            std::vector<F> scratch(W);
            for (int r = rows.start; r < rows.end; r++)
                gradientRow(r, prev, cur, beta, xn.row<F>(0, r), scratch.data());
        });
        auto spatial = [&](int flags) {
            parallel_for_(Range(0, T), [&](const Range& frames) {
                for (int t = frames.start; t < frames.end; t++)
                    frameDCT(xn.frame(t), flags);
            });
        };
        spatial(0);
        detail::forEachStripe(size_.height, [&](int, const Range& rows) {
            std::vector<F> tmp(params_.temporalDCT ? rowLen : 0);
            std::vector<const F*> in(T);
            std::vector<F*> out(T);
            for (int r = rows.start; r < rows.end; r++) {
                F* row = xn.row<F>(0, r);
                if (params_.temporalDCT) {
                    temporalRow(row, tmp.data(), false, in, out);
                    shrink(tmp.data(), rowLen, theta);
                    temporalRow(tmp.data(), row, true, in, out);
                } else {
                    shrink(row, rowLen, theta);
                }
            }
        });
        spatial(DCT_INVERSE);
        return detail::sumOverStripes<3>(size_.height, [&](const Range& rows) {
            Vec3d s;
            for (int r = rows.start; r < rows.end; r++)
                s += finishRow(r, cur, next);
            return s;
        });
    }

    const Mat y_;
    const MaskRows m_;
    const int T_;
    const Size size_;
    const FISTASolver::Params params_;
    const Tiling tilesX_, tilesY_;
    DCTBank<F> bank_;
    Mat open_;  // Σ_t M_t
    double yNorm_, tau_, theta_;
    Volume (&x_)[3];
    Mat (&px_)[3];  // Φx_[i]
    int result_ = 0;
};

class FISTASolverImpl CV_FINAL : public detail::ParametrizedSolver<FISTASolver, checkParams>
{
public:
    explicit FISTASolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         Volume& x) { run<decltype(precision)>(y, used, monitor, x); });
    }

    String getName() const CV_OVERRIDE { return "fista"; }
    String getWeightKey() const CV_OVERRIDE { return "lambda"; }
    // Algorithm::save() uses it as a FileStorage key, which must not hold a dot.
    String getDefaultName() const CV_OVERRIDE { return "cacti_FISTASolver"; }

private:
    template <typename F> void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, Volume& x)
    {
        FISTA<F> fista(y, mask, maskSums(), params_, workspace_);
        fista.solve(monitor);
        x = fista.estimate();
    }

    Workspace workspace_;
};

}  // namespace

Ptr<FISTASolver> FISTASolver::create(const FISTASolver::Params& parameters)
{
    return makePtr<FISTASolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
