// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "iteration_monitor.hpp"
#include "kernels.hpp"
#include "parameters.hpp"
#include "prepared_input.hpp"

namespace cv {
namespace cacti {

CLSSolver::Params::Params()
    : lambda(0.05), temporalWeight(0.5), stillWeight(0.5), regularizer(REGULARIZER_LAPLACIAN),
      stop(20, 1e-4, 0.0)
{
}

void CLSSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver cls");
    if (!node["lambda"].empty())
        node["lambda"] >> lambda;
    if (!node["temporal_weight"].empty())
        node["temporal_weight"] >> temporalWeight;
    if (!node["still_weight"].empty())
        node["still_weight"] >> stillWeight;
    if (!node["regularizer"].empty()) {
        String r;
        node["regularizer"] >> r;
        if (r == "laplacian")
            regularizer = REGULARIZER_LAPLACIAN;
        else if (r == "gradient")
            regularizer = REGULARIZER_GRADIENT;
        else
            CV_Error_(Error::StsParseError,
                      ("CLS 'regularizer' is '%s'; expected 'laplacian' or 'gradient'", r.c_str()));
    }
    cacti::read(node["stop"], stop, stop);
}

void CLSSolver::Params::write(FileStorage& fs) const
{
    fs << "lambda" << lambda;
    fs << "temporal_weight" << temporalWeight;
    fs << "still_weight" << stillWeight;
    fs << "regularizer" << (regularizer == REGULARIZER_GRADIENT ? "gradient" : "laplacian");
    fs << "stop" << stop;
}

namespace {

using detail::MaskRows;
using detail::Volume;

template <typename F> using Buffer = std::vector<F>;

/* CG's work vectors, kept by the solver between calls: at 1080p they are three 83 MB volumes, and
   fresh ones would be page-faulted in on every coded image. halo: the old direction's rows that
   the operator's shares read from each other (see applyNormal()). */
struct Workspace
{
    Volume r, p, Ap;
    detail::PerPrecision<Buffer> halo;
};

/* The fused operator's shortest share of rows. Its working set is a few rows of rings whatever the
   share's height, and each share recomputes two rows on either side, so the rows are split into
   one share per thread. */
const int kFusedShareRows = 16;
// Rows on either side of a share that its stencil reaches into (two for L²).
const int kHaloRows = 2;

void checkParams(const CLSSolver::Params& p)
{
    CV_Check(p.lambda, p.lambda >= 0 && std::isfinite(p.lambda), "CLS lambda must be finite and >= 0");
    CV_Check(p.temporalWeight, p.temporalWeight >= 0 && std::isfinite(p.temporalWeight),
             "CLS temporalWeight must be finite and >= 0 (key temporal_weight)");
    CV_Check(p.stillWeight, p.stillWeight >= 0 && p.stillWeight <= 1, "CLS stillWeight must be in [0, 1] (key still_weight)");
    CV_Check(p.regularizer,
             p.regularizer == CLSSolver::REGULARIZER_LAPLACIAN ||
                 p.regularizer == CLSSolver::REGULARIZER_GRADIENT,
             "CLS regularizer must be REGULARIZER_LAPLACIAN or REGULARIZER_GRADIENT");
    detail::checkStopCriteria(p.stop);
}

//! The diagonal of ΘᵀΘ (the same at every pixel away from the border).
double thetaDiagonal(const CLSSolver::Params& params, int T)
{
    const double w = params.temporalWeight;
    const bool laplacian = params.regularizer == CLSSolver::REGULARIZER_LAPLACIAN;
    return (laplacian ? (4 + 2 * w) * (4 + 2 * w) + 4 + 2 * w * w : 4 + 2 * w) * (1.0 - (1.0 - params.stillWeight) / T);
}

/* λ against the data term: λ·diag ΘᵀΘ over the mean of ΣM², both in the mask's units. Below about
   1e-8 the regulariser's pull on a float32 estimate is smaller than the rounding of Φᵀy − Ax, and
   float32 CG stops at once where float64 goes on to the minimiser (on the card scene, λ = 1e-9
   gave 23.5 dB in float32 against 25.9 dB in float64). Such a solve is done in float64; the limit
   keeps two decades of margin. */
const double kSmallestFloat32Lambda = 1e-6;

double relativeLambda(const CLSSolver::Params& params, int T, const Mat& gram)
{
    const double meanGram = mean(gram)[0];
    return meanGram > 0 ? params.lambda * thetaDiagonal(params, T) / meanGram : 0.0;
}

/* Preconditioned conjugate gradients on the normal equations (ΦᵀΦ + λ ΘᵀΘ) x = Φᵀy.

   ΘᵀΘ is Q²L² for the Laplacian regulariser and −Q²L for the gradient one, where Q² keeps each
   pixel's temporal deviation and scales its temporal mean by stillWeight (Q commutes with L).
   Both are written as μ·Q²L(s) with s = L·v (μ = λ) or s = v (μ = −λ), so one fused kernel
   applies either.

   The preconditioner is P = m mᵀ + δ I per pixel (m: the pixel's T mask values, δ = λ·diag ΘᵀΘ
   with a floor), inverted by Sherman-Morrison: P⁻¹v = (v − m (mᵀv) / (δ + mᵀm)) / δ. */
template <typename F> class ConjugateGradients
{
public:
    /* @p params has λ already in the mask's units (see relativeLambda()); @p gram is Σ_t M_t². The
       estimate goes to @p x. */
    ConjugateGradients(const Mat& coded, const Mask& mask, const CLSSolver::Params& params, const Mat& gram,
                       Workspace& work, Volume& x)
        : y_(coded), m_(mask), T_(mask.frames()), size_(mask.size()), w_((F)params.temporalWeight),
          laplacianSquared_(params.regularizer == CLSSolver::REGULARIZER_LAPLACIAN), x_(x), r_(work.r), p_(work.p),
          Ap_(work.Ap), halo_(work.halo.get<F>())
    {
        const int depth = coded.depth();
        const double lambda = params.lambda;
        mu_ = (F)(laplacianSquared_ ? lambda : -lambda);
        stillDiscount_ = (F)((1.0 - params.stillWeight) / T_);
        const double diagonal = thetaDiagonal(params, T_);
        /* δ = λ·diag ΘᵀΘ, however small λ: the preconditioner then scales the directions Φ does not
           see by the regulariser's own weight, and CG moves along them at the speed λ allows
           instead of stalling (a floor tied to ΣM² made tiny λ look converged after one step).
           Only λ = 0 needs a floor, to keep P invertible; its size then only affects the rate. */
        delta_ = lambda > 0 ? lambda * diagonal : 1e-3 * std::max(mean(gram)[0], 1e-12);
        gram.convertTo(invDenominator_, CV_MAKETYPE(depth, 1));
        invDenominator_ = 1.0 / (invDenominator_ + delta_);
        for (Volume* v : {&x_, &r_, &p_, &Ap_})
            v->create(T_, size_, depth);
        yNorm_ = norm(y_);
    }

    void solve(detail::IterationMonitor& monitor)
    {
        /* x0: every frame y / Σ_t m_t, the still-scene estimate. CG is slowest on smooth error, and
           this start has none where the scene is static, unlike the normalised adjoint, which is 0
           wherever the mask is shut. r0 = Φᵀy − A x0. */
        detail::stillSceneEstimate(y_, m_, x_);
        detail::adjoint(y_, m_, r_);
        applyNormal(x_, false, 0, false, p_, Ap_);
        double rz = initialResidual();
        if (!(rz > 0)) {  // y = 0, or x0 is already exact
            monitor.converged();
            return;
        }
        F beta = 0;  // the first direction is P⁻¹r itself
        for (;;) {
            const double pAp = applyNormal(r_, true, beta, true, p_, Ap_);
            if (!(pAp > 0) || !std::isfinite(pAp)) {  // p in the null space: nothing left to gain
                monitor.converged();
                return;
            }
            const Vec4d s = update((F)(rz / pAp));
            const double rzNext = s[0];
            const double change = s[2] > 0 ? std::sqrt(s[1] / s[2]) : 0.0;
            const double residual = yNorm_ > 0 ? std::sqrt(s[3]) / yNorm_ : 0.0;
            if (!monitor.next(residual, change, x_))
                return;
            if (!(rzNext > 0) || !std::isfinite(rzNext)) {
                monitor.converged();
                return;
            }
            beta = (F)(rzNext / rz);
            rz = rzNext;
        }
    }

private:
    /* dst = S(src) + β·dst (the old direction, updated in place when @p update, else overwritten),
       out = A·dst; returns <dst, out>. S is P⁻¹ when @p preconditioned, else the identity.

       One pass over the volume, in one share of rows per thread: each share keeps its last rows of
       dst, and of L·dst, in small rings, recomputing the two halo rows it shares with each
       neighbour. Neither L·dst nor a separate direction update then makes its own trip through
       memory, which at 1080p is what bounds the solve. The old direction's rows next to each share
       boundary are copied aside first, since the neighbour overwrites them in place while this share
       still needs them; the dot products are kept per row and added in row order, the same
       whatever the split. */
    double applyNormal(const Volume& src, bool preconditioned, F beta, bool update, Volume& dst, Volume& out)
    {
        const int W = size_.width, H = size_.height, T = T_;
        const size_t block = (size_t)T * W;  // one row of all T frames
        const bool lapSq = laplacianSquared_;
        const int shares = detail::shareCount(H, kFusedShareRows);
        auto shareStart = [&](int w) { return (int)((int64)w * H / shares); };
        // The old direction's rows [b − 2, b + 2) around each boundary b, 4 rows per boundary.
        const bool readOld = update && beta != 0;
        if (readOld) {
            halo_.resize(std::max(halo_.size(), (size_t)std::max(shares - 1, 1) * 2 * kHaloRows * block));
            for (int w = 1; w < shares; w++)
                for (int j = shareStart(w) - kHaloRows; j < shareStart(w) + kHaloRows; j++)
                    if (j >= 0 && j < H)
                        std::copy(dst.row<F>(0, j), dst.row<F>(0, j) + block, haloRow(w, j, shareStart(w), block));
        }
        std::vector<double> dots(H);
        detail::forEachShare(H, kFusedShareRows, [&](int share, const Range& rows) {
            std::vector<F> pRing(4 * block), lRing(lapSq ? 3 * block : 0), coded(W), lap(block), still(W), scratch(W);
            auto P = [&](int j) { return pRing.data() + (size_t)(j % 4) * block; };
            auto L = [&](int j) { return lRing.data() + (size_t)(j % 3) * block; };
            auto clampRow = [&](int j) { return std::min(std::max(j, 0), H - 1); };
            auto stencil = [&](const auto& ring, int j, int t, F* o) {
                const F* row = ring(j);
                detail::laplacianRow<F>(row + (size_t)t * W, ring(clampRow(j - 1)) + (size_t)t * W,
                                        ring(clampRow(j + 1)) + (size_t)t * W, row + (size_t)std::max(t - 1, 0) * W,
                                        row + (size_t)std::min(t + 1, T - 1) * W, W, w_, o);
            };
            // Row j of the old direction: this share's own, or a neighbour's as it was before the pass.
            auto oldRow = [&](int j) -> const F* {
                if (j < rows.start)
                    return haloRow(share, j, rows.start, block);
                if (j >= rows.end)
                    return haloRow(share + 1, j, rows.end, block);
                return dst.row<F>(0, j);
            };
            auto computeP = [&](int j) {
                F* pj = P(j);
                const bool own = j >= rows.start && j < rows.end;
                if (preconditioned)
                    preconditionRow(
                        j, [&](int t) { return src.row<F>(t, j); }, [&](int t) { return pj + (size_t)t * W; },
                        scratch.data());
                else
                    std::copy(src.row<F>(0, j), src.row<F>(0, j) + block, pj);
                const F* old = readOld ? oldRow(j) : nullptr;
                for (int t = 0; t < T; t++)
                    directionRow(W, beta, old ? old + (size_t)t * W : nullptr, pj + (size_t)t * W,
                                 own ? dst.row<F>(t, j) : nullptr);
            };
            int pNext = std::max(rows.start - (lapSq ? 2 : 1), 0), lNext = std::max(rows.start - 1, 0);
            auto ensureP = [&](int j) {
                for (j = std::min(j, H - 1); pNext <= j; pNext++)
                    computeP(pNext);
            };
            auto ensureL = [&](int j) {
                for (j = std::min(j, H - 1); lNext <= j; lNext++) {
                    ensureP(lNext + 1);
                    for (int t = 0; t < T; t++)
                        stencil(P, lNext, t, L(lNext) + (size_t)t * W);
                }
            };
            for (int r = rows.start; r < rows.end; r++) {
                if (lapSq)
                    ensureL(r + 1);
                else
                    ensureP(r + 1);
                const F* pr = P(r);
                detail::codedRow<F>(
                    m_, T, r, W, [&](int t) { return pr + (size_t)t * W; }, coded.data());
                for (int t = 0; t < T; t++) {
                    F* lt = lap.data() + (size_t)t * W;
                    if (lapSq)
                        stencil(L, r, t, lt);
                    else
                        stencil(P, r, t, lt);
                }
                dots[r] = outputRow(r, pr, coded.data(), lap.data(), still.data(), scratch.data(), out);
            }
            detail::streamFence();
        });
        double dot = 0;
        for (double d : dots)
            dot += d;
        return dot;
    }

    // The saved copy of old-direction row j next to the boundary of share @p w, which starts at @p b.
    F* haloRow(int w, int j, int b, size_t block)
    {
        return halo_.data() + ((size_t)(w - 1) * 2 * kHaloRows + (j - (b - kHaloRows))) * block;
    }

    // d += β·old (old null: β = 0), then d is streamed to @p dst unless that is null.
    static CACTI_ROW_KERNEL void directionRow(int W, F beta, const F* __restrict old, F* __restrict d,
                                              F* __restrict dst)
    {
        if (old)
            for (int c = 0; c < W; c++)
                d[c] += beta * old[c];
        if (dst)
            detail::streamRow(d, dst, W);
    }

    /* Row r of out = Φᵀ(coded) + μ (lap − its down-weighted temporal mean), from the row's T frames
       of the direction (@p p), of Φ applied to it (@p coded) and of the regulariser's stencil
       (@p lap); returns <p, out> over the row. @p still and @p row are W floats of scratch. */
    CACTI_ROW_KERNEL double outputRow(int r, const F* p, const F* coded, const F* lap, F* still, F* row,
                                      Volume& out) const
    {
        const int W = size_.width;
        std::fill(still, still + W, F(0));
        for (int t = 0; t < T_; t++) {
            const F* lt = lap + (size_t)t * W;
            for (int c = 0; c < W; c++)
                still[c] += lt[c];
        }
        for (int c = 0; c < W; c++)
            still[c] *= stillDiscount_;
        double dot = 0;
        for (int t = 0; t < T_; t++) {
            const F* lt = lap + (size_t)t * W;
            const float* mt = m_.row(t, r);
            for (int c = 0; c < W; c++)
                row[c] = mt[c] * coded[c] + mu_ * (lt[c] - still[c]);
            dot += detail::dotRow(p + (size_t)t * W, row, W);
            detail::streamRow(row, out.row<F>(t, r), W);
        }
        return dot;
    }

    // Row r of z = P⁻¹ v, with vRow(t) / zRow(t) giving row r of frame t; returns <v, z> over the row.
    template <typename VRow, typename ZRow>
    CACTI_ROW_KERNEL double preconditionRow(int r, const VRow& vRow, const ZRow& zRow, F* scratch) const
    {
        const int W = size_.width;
        const F* g = invDenominator_.ptr<F>(r);
        const F invDelta = (F)(1.0 / delta_);
        detail::codedRow<F>(m_, T_, r, W, vRow, scratch);
        for (int c = 0; c < W; c++)
            scratch[c] *= g[c];
        double dot = 0;
        for (int t = 0; t < T_; t++) {
            const float* mt = m_.row(t, r);
            const F* vt = vRow(t);
            F* zt = zRow(t);
            for (int c = 0; c < W; c++)
                zt[c] = (vt[c] - mt[c] * scratch[c]) * invDelta;
            dot += detail::dotRow(vt, zt, W);
        }
        return dot;
    }

    // r = Φᵀy − Ap (Ap holds A x0); returns <r, P⁻¹r>.
    double initialResidual()
    {
        const int W = size_.width;
        return detail::sumOverStripes<1>(size_.height, [&](const Range& rows) {
            std::vector<F> scratch(W), z((size_t)T_ * W);
            double dot = 0;
            for (int r = rows.start; r < rows.end; r++) {
                for (int t = 0; t < T_; t++) {
                    F* rt = r_.row<F>(t, r);
                    const F* at = Ap_.row<F>(t, r);
                    for (int c = 0; c < W; c++)
                        rt[c] -= at[c];
                }
                dot += preconditionRow(
                    r, [&](int t) { return (const F*)r_.row<F>(t, r); },
                    [&](int t) { return z.data() + (size_t)t * W; }, scratch.data());
            }
            return Vec<double, 1>(dot);
        })[0];
    }

    /* x += αp, r −= α·Ap, in one pass. Returns <r, P⁻¹r>, ||αp||², ||x||² and ||y − Φx||².
       Per row, one loop over t updates x and r and gathers Φx, mᵀr, ||p||² and ||x||²; a second
       one gathers <r, P⁻¹r>. z = P⁻¹r is never stored: the operator pass recomputes it from r,
       which saves a volume write (and its write-allocate read) per iteration. */
    Vec4d update(F alpha)
    {
        return detail::sumOverStripes<4>(size_.height, [&](const Range& rows) {
            std::vector<F> coded(size_.width), mr(size_.width);
            Vec4d s;
            for (int r = rows.start; r < rows.end; r++)
                s += updateRow(r, alpha, coded.data(), mr.data());
            return s;
        });
    }

    /* One frame's share of a row of update(): x += αp, r −= α·Ap, and the sums over t that the
       row needs. Pointers that GCC is told do not alias (through the solver's members it must
       assume they might, and then it does not vectorise). */
    static void updateFrameRow(int W, F alpha, F* __restrict x, F* __restrict r, const F* __restrict p,
                               const F* __restrict ap, const float* __restrict m, F* __restrict coded,
                               F* __restrict mr, F* __restrict pp, F* __restrict xx)
    {
        // forEachInLanes() written out, with lanes of its own: through a lambda's captures, or
        // through the caller's arrays, GCC 12 leaves this loop scalar.
        F ppLane[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xxLane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        int c = 0;
        for (; c + 8 <= W; c += 8)
            for (int k = 0; k < 8; k++) {
                const F xc = x[c + k] + alpha * p[c + k];
                const F rc = r[c + k] - alpha * ap[c + k];
                x[c + k] = xc;
                r[c + k] = rc;
                coded[c + k] += m[c + k] * xc;
                mr[c + k] += m[c + k] * rc;
                ppLane[k] += p[c + k] * p[c + k];
                xxLane[k] += xc * xc;
            }
        for (; c < W; c++) {
            const F xc = x[c] + alpha * p[c];
            const F rc = r[c] - alpha * ap[c];
            x[c] = xc;
            r[c] = rc;
            coded[c] += m[c] * xc;
            mr[c] += m[c] * rc;
            ppLane[0] += p[c] * p[c];
            xxLane[0] += xc * xc;
        }
        for (int k = 0; k < 8; k++) {
            pp[k] += ppLane[k];
            xx[k] += xxLane[k];
        }
    }

    // Row r of update(); @p coded and @p mr are W floats of scratch.
    CACTI_ROW_KERNEL Vec4d updateRow(int r, F alpha, F* coded, F* mr)
    {
        const int W = size_.width;
        const F invDelta = (F)(1.0 / delta_);
        std::fill(coded, coded + W, F(0));
        std::fill(mr, mr + W, F(0));
        F pp[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xx[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (int t = 0; t < T_; t++)
            updateFrameRow(W, alpha, x_.row<F>(t, r), r_.row<F>(t, r), p_.row<F>(t, r), Ap_.row<F>(t, r), m_.row(t, r),
                           coded, mr, pp, xx);
        const F* yr = y_.ptr<F>(r);
        const F* g = invDenominator_.ptr<F>(r);
        F ee[8] = {0, 0, 0, 0, 0, 0, 0, 0}, rz[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        detail::forEachInLanes(W, [&](int c, int k) {
            const F e = yr[c] - coded[c];
            ee[k] += e * e;
            mr[c] *= g[c];
        });
        for (int t = 0; t < T_; t++) {
            const F* rt = r_.row<F>(t, r);
            const float* mt = m_.row(t, r);
            detail::forEachInLanes(W, [&](int c, int k) { rz[k] += rt[c] * (rt[c] - mt[c] * mr[c]) * invDelta; });
        }
        return Vec4d(detail::sumLanes(rz), (double)alpha * alpha * detail::sumLanes(pp), detail::sumLanes(xx),
                     detail::sumLanes(ee));
    }

    const Mat y_;
    const MaskRows m_;
    const int T_;
    const Size size_;
    const F w_;
    const bool laplacianSquared_;
    F mu_;
    F stillDiscount_;  // (1 − stillWeight) / T
    double delta_;
    double yNorm_;
    Mat invDenominator_;
    Volume& x_;  // the caller's estimate
    Volume &r_, &p_, &Ap_;
    std::vector<F>& halo_;
};

class CLSSolverImpl CV_FINAL : public detail::ParametrizedSolver<CLSSolver, checkParams>
{
public:
    explicit CLSSolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         Volume& x) { run<decltype(precision)>(y, used, monitor, x); });
    }

    String getName() const CV_OVERRIDE { return "cls"; }
    // Algorithm::save() uses it as a FileStorage key, which must not hold a dot.
    String getDefaultName() const CV_OVERRIDE { return "cacti_CLSSolver"; }

private:
    template <typename F> void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, Volume& x)
    {
        // λ in units of the mask's gain squared, like ΦᵀΦ: a mask in any unit gives the same estimate.
        CLSSolver::Params params = params_;
        const double gain = detail::maskGain(mask);
        params.lambda *= gain * gain;
        const Mat gram = detail::gramDiagonal(detail::MaskRows(mask), mask.size());
        if (std::is_same<F, float>::value && params.lambda > 0 &&
            relativeLambda(params, mask.frames(), gram) < kSmallestFloat32Lambda) {
            Mat y64;
            y.convertTo(y64, CV_64F);
            solve<double>(y64, mask, params, gram, monitor, x);
            Mat x32;
            x.data.convertTo(x32, CV_32F);
            x.data = x32;
            return;
        }
        solve<F>(y, mask, params, gram, monitor, x);
    }

    template <typename F>
    void solve(const Mat& y, const Mask& mask, const CLSSolver::Params& params, const Mat& gram,
               detail::IterationMonitor& monitor, Volume& x)
    {
        ConjugateGradients<F> cg(y, mask, params, gram, workspace_, x);
        cg.solve(monitor);
    }

    Workspace workspace_;
};

}  // namespace

Ptr<CLSSolver> CLSSolver::create(const CLSSolver::Params& parameters)
{
    return makePtr<CLSSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
