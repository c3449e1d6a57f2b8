// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/core/hal/intrin.hpp>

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

using detail::MaskRows;
using detail::Volume;

const int kMaxBlockSize = 64;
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

/* An axis of n samples cut into blocks of `block`; the last block also takes the remainder (up to
   2·block − 1 samples), so no block is shorter than `block` unless the whole axis is. A short last
   block of its own would be a poor sparsifier, down to a single sample that is thresholded as it is. */
struct Tiling
{
    int block, count, length;
    Tiling(int n, int b) : block(b), count(std::max(1, n / b)), length(n) {}
    int start(int i) const { return i * block; }
    int size(int i) const { return i + 1 < count ? block : length - i * block; }
};

/* Orthonormal DCT-II matrices by length: row k of C_n is basis vector k, so the forward transform is
   C·v and the inverse Cᵀ·v. Built once per solve for the few lengths it needs; read-only afterwards. */
template <typename F> class DCTBank
{
public:
    void add(int n)
    {
        if ((int)matrices_.size() <= n) {
            matrices_.resize(n + 1);
            transposed_.resize(n + 1);
        }
        std::vector<F>&c = matrices_[n], &ct = transposed_[n];
        if (!c.empty())
            return;
        c.resize((size_t)n * n);
        ct.resize((size_t)n * n);
        for (int k = 0; k < n; k++) {
            const double a = std::sqrt((k == 0 ? 1.0 : 2.0) / n);
            for (int i = 0; i < n; i++)
                c[(size_t)k * n + i] = ct[(size_t)i * n + k] =
                    (F)(a * std::cos(CV_PI * (2 * i + 1) * k / (2.0 * n)));
        }
    }
    const F* operator()(int n) const { return matrices_[n].data(); }
    const F* transposed(int n) const { return transposed_[n].data(); }

private:
    std::vector<std::vector<F>> matrices_, transposed_;
};

/* The DCT across n vectors of len samples (the rows of a block row, or the T frames of one row):
   out[k] = Σ_j C[k][j] in[j], or Cᵀ for the inverse; in and out must not overlap.

   The samples go in chunks of kLanes whose partial sums stay in registers: summing into out[k]
   row by row instead reloads and stores it n times, and that traffic, not the arithmetic, bounded
   the solve at n = 32. For even n, the basis' symmetry C[k][n−1−j] = (−1)^k C[k][j] halves the
   multiplies: even outputs need only in[j] + in[n−1−j] and odd ones in[j] − in[n−1−j], j < n/2.
   Below n = 16 the extra pass costs about what it saves. */
const int kLanes = 16;
const int kMaxHalf = 64;
const int kMinSplit = 16;

/* A full chunk with its kLanes sums in SIMD registers. GCC's own vectorisation of the plain loop
   was fragile: inlined next to the even/odd split it came out as scalar code, at half the speed.
   It uses only v_load, v_store, v_setall and v_fma, which OpenCV 4.6 and 4.11 both have, so it
   needs no shim for the operators that 4.11 removed. */
template <typename F> struct SimdLanes
{
    static const bool available = false;
};
#if CV_SIMD128
template <> struct SimdLanes<float>
{
    static const bool available = true;
    typedef v_float32x4 V;
    static V all(float v) { return v_setall_f32(v); }
};
#endif
#if CV_SIMD128_64F
template <> struct SimdLanes<double>
{
    static const bool available = true;
    typedef v_float64x2 V;
    static V all(double v) { return v_setall_f64(v); }
};
#endif

template <typename F, typename S = SimdLanes<F>>
inline void weightedSumSimd(const F* const* rows, size_t offset, int n, const F* w, size_t step, F* dst)
{
    typedef typename S::V V;
    const int L = V::nlanes, K = kLanes / V::nlanes;
    V acc[kLanes / 2];  // K = 4 for float, 8 for double
    for (int q = 0; q < K; q++)
        acc[q] = S::all(F(0));
    for (int j = 0; j < n; j++) {
        const V wj = S::all(w[(size_t)j * step]);
        const F* a = rows[j] + offset;
        for (int q = 0; q < K; q++)
            acc[q] = v_fma(v_load(a + q * L), wj, acc[q]);
    }
    for (int q = 0; q < K; q++)
        v_store(dst + q * L, acc[q]);
}

// dst[i] = Σ_j w[j·step] rows[j][offset + i] for i < m; M = kLanes fixes m for the SIMD kernel.
template <int M, typename F>
inline void weightedSum(const F* const* rows, size_t offset, int n, const F* w, size_t step, int m, F* dst)
{
    if constexpr (M == kLanes && SimdLanes<F>::available) {
        weightedSumSimd(rows, offset, n, w, step, dst);
        return;
    }
    F acc[kLanes];
    const F* a = rows[0] + offset;
    for (int i = 0; i < m; i++)
        acc[i] = w[0] * a[i];
    for (int j = 1; j < n; j++) {
        const F wj = w[(size_t)j * step];
        a = rows[j] + offset;
        for (int i = 0; i < m; i++)
            acc[i] += wj * a[i];
    }
    std::copy(acc, acc + m, dst);
}

template <int M, typename F>
void transformChunk(const F* const* in, F* const* out, int n, size_t c0, int m, const F* C, bool inverse)
{
    const int h = n / 2;
    if (n % 2 != 0 || n < kMinSplit || h > kMaxHalf) {
        for (int k = 0; k < n; k++)
            weightedSum<M>(in, c0, n, inverse ? C + k : C + (size_t)k * n, inverse ? (size_t)n : 1, m,
                           out[k] + c0);
        return;
    }
    F a[kMaxHalf][kLanes], b[kMaxHalf][kLanes];
    const F* pa[kMaxHalf];
    const F* pb[kMaxHalf];
    if (!inverse) {
        for (int j = 0; j < h; j++) {
            const F *lo = in[j] + c0, *hi = in[n - 1 - j] + c0;
            for (int i = 0; i < (M > 0 ? M : m); i++) {
                a[j][i] = lo[i] + hi[i];
                b[j][i] = lo[i] - hi[i];
            }
            pa[j] = a[j];
            pb[j] = b[j];
        }
        for (int k = 0; k < h; k++) {
            weightedSum<M>(pa, 0, h, C + (size_t)(2 * k) * n, 1, m, out[2 * k] + c0);
            weightedSum<M>(pb, 0, h, C + (size_t)(2 * k + 1) * n, 1, m, out[2 * k + 1] + c0);
        }
    } else {
        const F* even[kMaxHalf];
        const F* odd[kMaxHalf];
        for (int k = 0; k < h; k++) {
            even[k] = in[2 * k];
            odd[k] = in[2 * k + 1];
        }
        for (int j = 0; j < h; j++) {
            weightedSum<M>(even, c0, h, C + j, (size_t)2 * n, m, a[0]);
            weightedSum<M>(odd, c0, h, C + n + j, (size_t)2 * n, m, b[0]);
            F *lo = out[j] + c0, *hi = out[n - 1 - j] + c0;
            for (int i = 0; i < (M > 0 ? M : m); i++) {
                lo[i] = a[0][i] + b[0][i];
                hi[i] = a[0][i] - b[0][i];
            }
        }
    }
}

template <typename F>
void transformAcross(const F* const* in, F* const* out, int n, int len, const F* C, bool inverse)
{
    int c0 = 0;
    for (; c0 + kLanes <= len; c0 += kLanes)
        transformChunk<kLanes>(in, out, n, c0, kLanes, C, inverse);
    if (c0 < len)
        transformChunk<0>(in, out, n, c0, len - c0, C, inverse);
}

// One block of n contiguous samples, in place: v ← Mᵀv, with M = Cᵀ (forward) or C (inverse).
template <typename F> void transformBlock(F* v, int n, const F* M)
{
    F acc[2 * kMaxBlockSize];
    for (int k = 0; k < n; k++)
        acc[k] = v[0] * M[k];
    for (int j = 1; j < n; j++) {
        const F w = v[j];
        const F* m = M + (size_t)j * n;
        for (int k = 0; k < n; k++)
            acc[k] += w * m[k];
    }
    std::copy(acc, acc + n, v);
}

template <typename F> struct RowWork
{
    std::vector<F> planes, transformed;
    std::vector<const F*> in;
    std::vector<F*> out;
    RowWork(size_t samples, int block) : planes(samples), transformed(samples), in(block), out(block) {}
};

/* The DCT along one interleaved row (T frames of W samples), block by block, in place. The blocks of
   the regular size are regrouped first, sample i of every block of every frame into plane i, so that
   the transform runs across planes in long vectorised loops; block by block, its loops would have
   only n = 8 or 16 iterations, which made the row transform several times slower per multiply than
   the column one. A widened last block is transformed on its own. */
template <typename F>
void transformAlong(F* row, int T, int W, const Tiling& tiles, const DCTBank<F>& bank, bool inverse,
                    RowWork<F>& w)
{
    const int B = tiles.block;
    const int regular = tiles.size(tiles.count - 1) == B ? tiles.count : tiles.count - 1;
    const size_t len = (size_t)T * regular;
    if (regular > 0) {
        for (int i = 0; i < B; i++) {
            w.in[i] = w.planes.data() + (size_t)i * len;
            w.out[i] = w.transformed.data() + (size_t)i * len;
        }
        for (int t = 0; t < T; t++)
            for (int s = 0; s < regular; s++) {
                const F* v = row + (size_t)t * W + (size_t)s * B;
                const size_t at = (size_t)t * regular + s;
                for (int i = 0; i < B; i++)
                    w.planes[(size_t)i * len + at] = v[i];
            }
        transformAcross<F>(w.in.data(), w.out.data(), B, (int)len, bank(B), inverse);
        for (int t = 0; t < T; t++)
            for (int s = 0; s < regular; s++) {
                F* v = row + (size_t)t * W + (size_t)s * B;
                const size_t at = (size_t)t * regular + s;
                for (int i = 0; i < B; i++)
                    v[i] = w.transformed[(size_t)i * len + at];
            }
    }
    for (int t = 0; t < T; t++)
        for (int i = regular; i < tiles.count; i++) {
            const int n = tiles.size(i);
            transformBlock(row + (size_t)t * W + tiles.start(i), n, inverse ? bank(n) : bank.transposed(n));
        }
}

/* cv::dct of a whole frame view, in place. cv::dct has no odd lengths, so an odd last row or column
   gets its own 1-D transform of the even part, and a corner sample is left as it is: the transform
   stays orthonormal, which is all FISTA needs. */
void frameDCT(Mat f, int flags)
{
    const int He = f.rows & ~1, We = f.cols & ~1;
    if (He > 0 && We > 0) {
        Mat r = f(Rect(0, 0, We, He));
        dct(r, r, flags);
    }
    if (He > 0 && We < f.cols) {
        Mat r = f(Rect(We, 0, 1, He));
        dct(r, r, flags);
    }
    if (We > 0 && He < f.rows) {
        Mat r = f(Rect(0, He, We, 1));
        dct(r, r, flags);
    }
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
    FISTA(const Mat& coded, const Mask& mask, const FISTASolver::Params& params, Workspace& work)
        : y_(coded), m_(mask), T_(mask.frames()), size_(mask.size()), params_(params),
          tilesX_(size_.width, params.blockSize), tilesY_(size_.height, params.blockSize), x_(work.x),
          px_(work.px)
    {
        const int depth = coded.depth();
        for (int i = 0; i < 3; i++) {
            x_[i].create(T_, size_, depth);
            px_[i].create(size_, CV_MAKETYPE(depth, 1));
        }
        Mat gram = detail::gramDiagonal(m_, size_);
        double lipschitz = 0;
        minMaxLoc(gram, nullptr, &lipschitz);
        open_ = Mat::zeros(size_, CV_32F);
        for (const Mat& p : m_.patterns)
            open_ += p;
        const double openNorm = norm(open_);
        yNorm_ = norm(y_);
        tau_ = lipschitz > 0 ? 1.0 / lipschitz : 0.0;
        // The intensity of the uniform scene whose coded image has y's energy.
        const double intensity = openNorm > 0 ? yNorm_ / openNorm : 0.0;
        theta_ = params.lambda * intensity;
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
        const int W = size_.width;
        for (int t = 0; t < T_; t++) {
            in[t] = src + (size_t)t * W;
            out[t] = dst + (size_t)t * W;
        }
        transformAcross<F>(in.data(), out.data(), T_, W, bank_(T_), inverse);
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
        FISTA<F> fista(y, mask, params_, workspace_);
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
