// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the orthonormal DCT bases of the ℓ1 solvers (FISTA, L1_LS): blockwise or whole-frame
// 2-D DCTs, optionally followed by a DCT over the T sub-frames of each pixel.

#ifndef OPENCV_CACTI_DCT_BASIS_HPP
#define OPENCV_CACTI_DCT_BASIS_HPP

#include <opencv2/core/hal/intrin.hpp>

#include "prepared_input.hpp"
#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

const int kMaxBlockSize = 64;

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
inline void frameDCT(Mat f, int flags)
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


/* The DCT over the T frames of one interleaved row (frame t at src + t·W), src → dst, with C the
   length-T matrix; in and out hold T pointers, so a caller's loop allocates nothing. */
template <typename F>
void temporalDCTRow(const F* src, F* dst, int T, int W, const F* C, bool inverse, std::vector<const F*>& in,
                    std::vector<F*>& out)
{
    for (int t = 0; t < T; t++) {
        in[t] = src + (size_t)t * W;
        out[t] = dst + (size_t)t * W;
    }
    transformAcross<F>(in.data(), out.data(), T, W, C, inverse);
}

/* The scales of the ℓ1 objective ½‖y − Φx‖² + λ·L·s·‖Ψx‖₁ that FISTA and L1_LS minimise
   (doc/solver_fista.md): L = max Σ_t M_t², the largest eigenvalue of ΦᵀΦ (ΦΦᵀ is diagonal), and
   s = ‖y‖ / ‖Σ_t M_t‖, the intensity of the uniform scene whose coded image has y's energy. */
struct L1Scales
{
    Mat gram;  // Σ_t M_t², CV_32F
    Mat open;  // Σ_t M_t, CV_32F
    double yNorm, lipschitz, intensity;

    //! From the mask's sums (MaskSums).
    L1Scales(const Mat& y, const MaskSums& sums) : gram(sums.squares), open(sums.open)
    {
        lipschitz = 0;
        minMaxLoc(gram, nullptr, &lipschitz);
        const double openNorm = norm(open);
        yNorm = norm(y);
        intensity = openNorm > 0 ? yNorm / openNorm : 0.0;
    }
};

/* Ψ, the orthonormal basis FISTASolver::Params describes (dctMode, blockSize, temporalDCT), applied
   to a whole Volume in place: forward() gives the coefficients Ψx, inverse() the frames Ψᵀc. FISTA
   fuses the same transforms into its iteration; this form is for solvers that need Ψ on its own. */
template <typename F> class DCTBasis
{
public:
    DCTBasis(Size size, int frames, bool blockwise, int blockSize, bool temporal)
        : size_(size), T_(frames), blockwise_(blockwise), temporal_(temporal), tilesX_(size.width, blockSize),
          tilesY_(size.height, blockSize)
    {
        if (blockwise)
            for (const Tiling* t : {&tilesX_, &tilesY_})
                for (int i = 0; i < t->count; i++)
                    bank_.add(t->size(i));
        bank_.add(frames);
    }

    void forward(Volume& v) const { apply(v, false); }
    void inverse(Volume& v) const { apply(v, true); }

private:
    void apply(Volume& v, bool inverse) const
    {
        CV_Assert(v.frames == T_ && v.size == size_ && v.depth() == DataType<F>::depth);
        if (blockwise_)
            blockwise(v, inverse);
        else
            framewise(v, inverse);
    }

    void temporalRow(const F* src, F* dst, bool inverse, std::vector<const F*>& in, std::vector<F*>& out) const
    {
        temporalDCTRow(src, dst, T_, size_.width, bank_(T_), inverse, in, out);
    }

    void blockwise(Volume& v, bool inverse) const
    {
        const size_t rowLen = (size_t)T_ * size_.width;
        parallel_for_(Range(0, tilesY_.count), [&](const Range& range) {
            const int maxRows = std::max(tilesY_.block, tilesY_.size(tilesY_.count - 1));
            std::vector<F> buffer(maxRows * rowLen);
            std::vector<F*> rows(maxRows), other(maxRows), out(T_);
            std::vector<const F*> in(T_);
            RowWork<F> work(rowLen, tilesX_.block);
            for (int b = range.start; b < range.end; b++) {
                const int r0 = tilesY_.start(b), n = tilesY_.size(b);
                for (int j = 0; j < n; j++) {
                    rows[j] = v.row<F>(0, r0 + j);
                    other[j] = buffer.data() + j * rowLen;
                }
                const F* Cy = bank_(n);
                if (!inverse) {
                    // columns (rows → other), then time (other → rows) or a copy back, then along rows
                    transformAcross<F>(rows.data(), other.data(), n, (int)rowLen, Cy, false);
                    for (int j = 0; j < n; j++) {
                        if (temporal_)
                            temporalRow(other[j], rows[j], false, in, out);
                        else
                            std::copy(other[j], other[j] + rowLen, rows[j]);
                        transformAlong(rows[j], T_, size_.width, tilesX_, bank_, false, work);
                    }
                } else {
                    for (int j = 0; j < n; j++) {
                        transformAlong(rows[j], T_, size_.width, tilesX_, bank_, true, work);
                        if (temporal_)
                            temporalRow(rows[j], other[j], true, in, out);
                        else
                            std::copy(rows[j], rows[j] + rowLen, other[j]);
                    }
                    transformAcross<F>(other.data(), rows.data(), n, (int)rowLen, Cy, true);
                }
            }
        });
    }

    void framewise(Volume& v, bool inverse) const
    {
        auto spatial = [&](int flags) {
            parallel_for_(Range(0, T_), [&](const Range& frames) {
                for (int t = frames.start; t < frames.end; t++)
                    frameDCT(v.frame(t), flags);
            });
        };
        auto time = [&](bool inv) {
            if (!temporal_)
                return;
            forEachStripe(size_.height, [&](int, const Range& rows) {
                std::vector<F> tmp((size_t)T_ * size_.width);
                std::vector<const F*> in(T_);
                std::vector<F*> out(T_);
                for (int r = rows.start; r < rows.end; r++) {
                    F* row = v.row<F>(0, r);
                    temporalRow(row, tmp.data(), inv, in, out);
                    std::copy(tmp.begin(), tmp.end(), row);
                }
            });
        };
        if (!inverse) {
            spatial(0);
            time(false);
        } else {
            time(true);
            spatial(DCT_INVERSE);
        }
    }

    const Size size_;
    const int T_;
    const bool blockwise_, temporal_;
    const Tiling tilesX_, tilesY_;
    DCTBank<F> bank_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
