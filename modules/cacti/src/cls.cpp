// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "iteration_monitor.hpp"
#include "kernels.hpp"
#include "parameters.hpp"
#include "prepared_input.hpp"

#include <opencv2/core/hal/hal.hpp>

#include <cstdint>
#include <cstring>
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#endif

namespace cv {
namespace cacti {

CLSSolver::Params::Params()
    : lambda(0.05), temporalWeight(0.5), stillWeight(1.0), regularizer(REGULARIZER_LAPLACIAN), workDepth(CV_32F),
      stop(11, 1e-4, 0.0)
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
    detail::readChoice<int>(node, "regularizer", "CLS",
                            {{"laplacian", REGULARIZER_LAPLACIAN}, {"gradient", REGULARIZER_GRADIENT}}, regularizer);
    detail::readChoice<int>(node, "work_depth", "CLS", {{"float32", CV_32F}, {"float16", CV_16F}}, workDepth);
    cacti::read(node["stop"], stop, stop);
}

void CLSSolver::Params::write(FileStorage& fs) const
{
    fs << "lambda" << lambda;
    fs << "temporal_weight" << temporalWeight;
    fs << "still_weight" << stillWeight;
    fs << "regularizer" << (regularizer == REGULARIZER_GRADIENT ? "gradient" : "laplacian");
    fs << "work_depth" << (workDepth == CV_16F ? "float16" : "float32");
    fs << "stop" << stop;
}

namespace {

using detail::MaskRows;
using detail::Volume;

template <typename F> using Buffer = std::vector<F>;

/* The largest magnitude's exponent e (|v| < 2^e, as frexp() gives it) from the bitwise maximum of
   |v|: for magnitudes the integer order is the float order, and an integer maximum vectorises where
   a float one, with its NaN rules, does not. Not finite: 0, so the values are stored as they are,
   for the solver's checks to see. Below 2^-100 a row is noise, and its scale has to stay a float. */
int exponentOfLargest(uint32_t largestBits)
{
    const uint32_t biased = largestBits >> 23;
    return biased == 0xff || largestBits == 0 ? 0 : std::max((int)biased - 126, -100);
}

// The largest magnitude lands in [2^13, 2^14), well inside float16's 65504.
const int kHalfTopExponent = 14;

// The bitwise maximum of |src[c]| over [0, n), for exponentOfLargest(), starting from @p largest.
uint32_t largestMagnitudeBits(const float* src, int n, uint32_t largest = 0)
{
    for (int c = 0; c < n; c++) {
        uint32_t bits;
        std::memcpy(&bits, src + c, sizeof bits);
        largest = std::max(largest, bits & 0x7fffffffu);
    }
    return largest;
}

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define CACTI_HAVE_F16C_PATH 1
/* F16C converts eight values an instruction, with the scaling in the same pass; through OpenCV's
   row conversion and a separate scaling pass, the float16 solve's extra arithmetic cost more than
   the memory traffic it saves on a 2-core machine. */
__attribute__((target("avx2,f16c"))) void halfRowToFloatF16C(const float16_t* src, float scale, float* dst, int n)
{
    const __m256 s = _mm256_set1_ps(scale);
    int c = 0;
    for (; c + 8 <= n; c += 8)
        _mm256_storeu_ps(dst + c, _mm256_mul_ps(_mm256_cvtph_ps(_mm_loadu_si128((const __m128i*)(src + c))), s));
    for (; c < n; c++)
        dst[c] = (float)src[c] * scale;
}

__attribute__((target("avx2,f16c"))) float floatRowToHalfF16C(const float* src, float16_t* dst, int n)
{
    const __m256i magnitude = _mm256_set1_epi32(0x7fffffff);
    __m256i largest8 = _mm256_setzero_si256();
    int c = 0;
    for (; c + 8 <= n; c += 8)
        largest8 = _mm256_max_epu32(largest8,
                                    _mm256_and_si256(_mm256_loadu_si256((const __m256i*)(src + c)), magnitude));
    uint32_t lanes[8];
    _mm256_storeu_si256((__m256i*)lanes, largest8);
    uint32_t largest = 0;
    for (uint32_t l : lanes)
        largest = std::max(largest, l);
    const int e = exponentOfLargest(largestMagnitudeBits(src + c, n - c, largest));
    const float scale = std::ldexp(1.f, kHalfTopExponent - e);
    const __m256 up = _mm256_set1_ps(scale);
    const bool aligned = ((uintptr_t)dst & 15) == 0;
    for (c = 0; c + 8 <= n; c += 8) {
        const __m128i h = _mm256_cvtps_ph(_mm256_mul_ps(_mm256_loadu_ps(src + c), up), _MM_FROUND_TO_NEAREST_INT);
        if (aligned)
            _mm_stream_si128((__m128i*)(dst + c), h);
        else
            _mm_storeu_si128((__m128i*)(dst + c), h);
    }
    for (; c < n; c++)
        dst[c] = float16_t(src[c] * scale);
    return std::ldexp(1.f, e - kHalfTopExponent);
}

bool haveF16C()
{
    // OpenCV's own detection: clang 14's __builtin_cpu_supports does not know "f16c".
    static const bool have = checkHardwareSupport(CV_CPU_AVX2) && checkHardwareSupport(CV_CPU_FP16);
    return have;
}
#endif

// dst = src·scale.
void halfRowToFloat(const float16_t* src, float scale, float* dst, int n)
{
#ifdef CACTI_HAVE_F16C_PATH
    if (haveF16C())
        return halfRowToFloatF16C(src, scale, dst, n);
#endif
    hal::cvt16f32f(src, dst, n);
    for (int c = 0; c < n; c++)
        dst[c] *= scale;
}

/* dst = src·2^k, with stores that bypass the cache, k putting the largest magnitude at
   kHalfTopExponent; returns 2^−k, the value of a stored 1. */
float floatRowToHalf(const float* src, float16_t* dst, int n)
{
#ifdef CACTI_HAVE_F16C_PATH
    if (haveF16C())
        return floatRowToHalfF16C(src, dst, n);
#endif
    const int e = exponentOfLargest(largestMagnitudeBits(src, n));
    const float up = std::ldexp(1.f, kHalfTopExponent - e);
    const int chunk = 256;
    float scaled[chunk];
    float16_t halves[chunk];
    for (int c0 = 0; c0 < n; c0 += chunk) {
        const int m = std::min(chunk, n - c0);
        for (int c = 0; c < m; c++)
            scaled[c] = src[c0 + c] * up;
        hal::cvt32f16f(scaled, halves, m);
        detail::streamRow(halves, dst + c0, m);
    }
    return std::ldexp(1.f, e - kHalfTopExponent);
}

/* One of CG's work vectors, held as the solve's own type or as float16 (Params::workDepth). A
   float16 frame row has its own power-of-two scale (floatRowToHalf()): whatever the mask's unit, and
   however far the residual has shrunk, nothing clips at float16's 65504 and nothing falls into its
   subnormals; a power of two scales exactly. */
class WorkVolume
{
public:
    void create(int T, Size size, int depth, bool half)
    {
        half_ = half;
        data_.create(T, size, half ? CV_16F : depth);
        if (half)
            scale_.assign((size_t)T * size.height, 1.f);
    }
    bool half() const { return half_; }

    //! Row @p j of frame @p t as F: a pointer into the volume, or @p buf (W values) filled from it.
    template <typename F> const F* load(int t, int j, F* buf) const
    {
        if (!half_)
            return data_.row<F>(t, j);
        toFloat(t, j, buf);
        return buf;
    }
    //! Row @p j of all T frames (T·W values, frame after frame), into @p out.
    template <typename F> void copyBlock(int j, F* out) const
    {
        const int W = data_.size.width;
        for (int t = 0; t < data_.frames; t++) {
            const F* row = load(t, j, out + (size_t)t * W);
            if (row != out + (size_t)t * W)
                std::copy(row, row + W, out + (size_t)t * W);
        }
    }
    //! Row @p j of frame @p t as bytes, in values of valueBytes() each (for prefetching).
    const char* rawRow(int t, int j) const
    {
        return data_.data.ptr<char>(j) + (size_t)t * data_.size.width * data_.data.elemSize();
    }
    int valueBytes() const { return (int)data_.data.elemSize(); }
    //! A writable row of a volume of the solve's type.
    template <typename F> F* row(int t, int j)
    {
        CV_DbgAssert(!half_);
        return data_.row<F>(t, j);
    }
    /* Row @p j of frame @p t, where a kernel can write it directly with Lanes::stream() (float32,
       16-byte aligned), else nullptr: the kernel then writes scratch and store() converts or copies
       it. */
    template <typename F> F* streamTarget(int t, int j)
    {
        if (half_)
            return nullptr;
        F* row = data_.row<F>(t, j);
        return ((uintptr_t)row & 15) == 0 ? row : nullptr;
    }
    //! Row @p j of frame @p t = @p values (W of them), with stores that bypass the cache.
    template <typename F> void store(int t, int j, const F* values)
    {
        if (half_)
            fromFloat(t, j, values);
        else
            detail::streamRow(values, data_.row<F>(t, j), data_.size.width);
    }

private:
    void toFloat(int t, int j, float* buf) const
    {
        halfRowToFloat(data_.row<float16_t>(t, j), scale_[(size_t)t * data_.size.height + j], buf,
                       data_.size.width);
    }
    void toFloat(int, int, double*) const
    {
        CV_Error(Error::StsInternal, "float16 work vectors in a float64 solve");
    }
    void fromFloat(int t, int j, const float* values)
    {
        scale_[(size_t)t * data_.size.height + j] =
            floatRowToHalf(values, data_.row<float16_t>(t, j), data_.size.width);
    }
    void fromFloat(int, int, const double*)
    {
        CV_Error(Error::StsInternal, "float16 work vectors in a float64 solve");
    }

    Volume data_;
    std::vector<float> scale_;  // per frame row: the value of a stored 1
    bool half_ = false;
};

/* CG's work vectors, kept by the solver between calls: at 1080p they are three 83 MB volumes, and
   fresh ones would be page-faulted in on every coded image. halo: the old direction's rows that
   the operator's shares read from each other (see applyNormal()). */
struct Workspace
{
    WorkVolume r, p, Ap;
    detail::PerPrecision<Buffer> halo;
    /* P's per-pixel 1 / (Σ_t M_t² + δ), and the mask (MaskSums::id, 0: none) and δ it was made for:
       kept, so that a solve allocates no image (a fresh 1080p one is 2000 page faults). */
    Mat invDenominator;
    uint64 invertedMask = 0;
    double invertedDelta = 0;
    Mat aggregateFactors, aggregateValues[3];  // AggregateCorrection's storage
    // What aggregateFactors were factored for: MaskSums::id (0: nothing kept) and the regulariser's block.
    uint64 factoredMask = 0;
    Mat factoredBlock;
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
    CV_Check(p.workDepth, p.workDepth == CV_32F || p.workDepth == CV_16F,
             "CLS workDepth must be CV_32F or CV_16F (key work_depth)");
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

/* The regulariser's Galerkin block on a b×b aggregate of pixels away from the border: the T×T
   matrix Sᵀ (λ ΘᵀΘ Q²) S, with S spreading a T-vector over the aggregate's pixels. With L_s the
   spatial Laplacian and 1_B the aggregate's indicator, ||L_s 1_B||² = 8b + 8 and
   1_Bᵀ L_s 1_B = −4b (b ≥ 2: 4b border edges, corners with two), and L_t 1 = 0 makes Q² drop out of
   every term with an L_t. So, with L_t the T×T Neumann second difference:

       Laplacian: λ ((8b + 8) Q² − 8wb L_t + w²b² L_t²)
       gradient:  λ (4b Q² − wb² L_t)

   Near the border the true block is a little smaller; the preconditioner only needs an SPD
   approximation, and a smaller one there changes nothing but the convergence rate. */
Mat aggregateRegularizerBlock(const CLSSolver::Params& params, int T, int b)
{
    const double w = params.temporalWeight, lambda = params.lambda;
    Mat Lt = Mat::zeros(T, T, CV_64F);
    for (int t = 0; t + 1 < T; t++) {
        Lt.at<double>(t, t + 1) = Lt.at<double>(t + 1, t) = 1;
        Lt.at<double>(t, t) -= 1;
        Lt.at<double>(t + 1, t + 1) -= 1;
    }
    Mat Q2 = Mat::eye(T, T, CV_64F) - Mat::ones(T, T, CV_64F) * ((1.0 - params.stillWeight) / T);
    if (params.regularizer == CLSSolver::REGULARIZER_LAPLACIAN)
        return lambda * ((8.0 * b + 8) * Q2 - 8.0 * w * b * Lt + w * w * b * b * (Lt * Lt));
    return lambda * (4.0 * b * Q2 - w * b * b * Lt);
}

/* The preconditioner's coarse part. P⁻¹ (below) inverts each pixel's own coupling, but what is
   left is error that is smooth across pixels, which the regulariser moves about a stencil radius
   per iteration: on drop40 four fifths of the error after 20 block-Jacobi iterations had
   wavelengths over 10 pixels. An additive two-level (BPX) term corrects it on 4×4 aggregates:

       M⁻¹ = P⁻¹ + Sᵀ D⁻¹ S

   where S sums each aggregate's pixels (per frame) and D is the T×T diagonal block of S A Sᵀ:
   the data term Σ_{pixels} m mᵀ plus the regulariser's block (aggregateRegularizerBlock()). Each
   aggregate's D is factored once per solve (Cholesky, in double) and applied by two triangular
   solves, T² multiply-adds per aggregate, a sixteenth of a pixel's share of an iteration.

   Whatever the factor's values, the two solves compute FᵀF r for a lower-triangular F, so the term
   is positive semi-definite and M stays SPD: a pivot that is not positive just drops that
   direction. Values are laid out per aggregate row as [factor entry][aggregate], so that every loop
   runs over the aggregates of a row. */
template <typename F> class AggregateCorrection
{
public:
    static const int kSide = 4;

    /* What is held per aggregate row: the correction that spreadFor() spreads, and the restrictions
       of r and of Ap (solved in place by solve()). */
    enum Values { kSpread = 0, kResidual = 1, kProduct = 2 };

    AggregateCorrection(Mat& factors, Mat* values) : factors_(factors), values_(values) {}

    bool active() const { return active_; }

    /* Factors D for every aggregate; R is the regulariser's block (T×T, CV_64F). With @p factored
       the storage already holds the factors of this mask and R, and they are kept. */
    void prepare(const MaskRows& m, int T, Size size, const Mat& R, bool factored)
    {
        T_ = T;
        W_ = size.width;
        H_ = size.height;
        Hc_ = (H_ + kSide - 1) / kSide;
        Wc_ = (W_ + kSide - 1) / kSide;
        const int entries = T * (T + 1) / 2;
        factors_.create(Hc_, entries * Wc_, CV_MAKETYPE(cv::traits::Depth<F>::value, 1));
        for (int v = 0; v < 3; v++)
            values_[v].create(Hc_, T * Wc_, CV_MAKETYPE(cv::traits::Depth<F>::value, 1));
        dots_.assign(Hc_, Vec2d());
        active_ = true;
        if (factored)
            return;
        detail::forEachStripe(
            Hc_,
            [&](int, const Range& rows) {
                std::vector<double> G((size_t)entries * Wc_), diagonal(Wc_);
                std::vector<float> products(W_), across(Wc_);
                for (int i = rows.start; i < rows.end; i++)
                    factorRow(m, R, i, G.data(), products.data(), across.data(), diagonal.data());
            },
            1);
    }

    /* Adds row @p j of r (all T frames, @p rowOf(t) giving frame t's) into its aggregates. Rows are
       summed into @p pending (T·W values) as they come, and each aggregate row's pending rows are
       added across columns once, at its last row: the per-row work is then a vector add. A caller
       gives each of its runs of rows its own @p pending, and starts them at an aggregate row. */
    template <typename RowOf> void restrictRow(int j, const RowOf& rowOf, F* pending, Values into)
    {
        const bool first = startsAggregateRow(j);
        for (int t = 0; t < T_; t++) {
            const F* r = rowOf(t);
            F* acc = pending + (size_t)t * W_;
            for (int c = 0; c < W_; c++)
                acc[c] = first ? r[c] : acc[c] + r[c];
        }
        finishRestriction(j, pending, into);
    }
    /* restrictRow() in two halves, for a caller that puts row @p j into @p pending itself in between:
       it stores the row where startsAggregateRow(j), and adds it otherwise (a store instead of
       zeroing the T·W values every fourth row and adding). */
    static bool startsAggregateRow(int j) { return j % kSide == 0; }
    void finishRestriction(int j, const F* pending, Values into)
    {
        if (j % kSide == kSide - 1 || j == H_ - 1)
            for (int t = 0; t < T_; t++)
                sumAcross(pending + (size_t)t * W_, values_[into].template ptr<F>(j / kSide) + (size_t)t * Wc_);
    }

    //! A restriction v becomes D⁻¹ v, in place; returns <v, D⁻¹ v> summed in row order.
    double solve(Values which) { return solve(which, which)[0]; }
    /* Both, row by row, so that each row of factors is read from memory once: at 1080p the factors
       are a third of a volume. */
    Vec2d solve(Values first, Values second)
    {
        detail::forEachStripe(
            Hc_,
            [&](int, const Range& rows) {
                std::vector<F> r((size_t)T_ * Wc_);
                for (int i = rows.start; i < rows.end; i++) {
                    dots_[i][0] = solveRow(i, values_[first], r.data());
                    dots_[i][1] = second == first ? 0.0 : solveRow(i, values_[second], r.data());
                }
            },
            1);
        Vec2d dot;
        for (const Vec2d& d : dots_)
            dot += d;
        return dot;
    }

    /* The correction to spread: D⁻¹S r − α·D⁻¹S Ap, both solved. D⁻¹S is linear, so this is the
       correction of r − α·Ap, the residual that a pass which also takes the step α makes. */
    void combine(F alpha)
    {
        const Mat& r = values_[kResidual];
        if (alpha == 0)
            r.copyTo(values_[kSpread]);
        else
            scaleAdd(values_[kProduct], -alpha, r, values_[kSpread]);
    }

    /* The correction on row @p j, all T frames (T·W values): @p spread, filled from the aggregates
       when @p spreadRow (−1 at first) says it holds another aggregate row's. */
    const F* spreadFor(int j, F* spread, int& spreadRow) const
    {
        const int i = j / kSide;
        if (spreadRow != i) {
            for (int t = 0; t < T_; t++)
                spreadAcross(values_[kSpread].template ptr<F>(i) + (size_t)t * Wc_, spread + (size_t)t * W_);
            spreadRow = i;
        }
        return spread;
    }

private:
    static int entry(int t, int s) { return t * (t + 1) / 2 + s; }  // (t, s), s ≤ t, of the lower triangle

    // out[k] = the sum of row[c] over aggregate k's columns.
    template <typename V> void sumAcross(const V* row, V* out) const
    {
        static_assert(kSide == 4, "the full aggregates are summed as four columns");
        const int full = W_ / kSide;
        for (int k = 0; k < full; k++) {
            const V* rk = row + kSide * k;
            out[k] = (rk[0] + rk[1]) + (rk[2] + rk[3]);
        }
        if (full < Wc_) {
            V sum = 0;
            for (int c = kSide * full; c < W_; c++)
                sum += row[c];
            out[full] = sum;
        }
    }

    /* row[c] = v[the aggregate of column c]. By aggregate, four equal stores each, which GCC makes
       one vector store; per column, the index arithmetic left it a scalar loop. */
    void spreadAcross(const F* v, F* row) const
    {
        static_assert(kSide == 4, "the full aggregates are spread as four columns");
        const int full = W_ / kSide;
        for (int k = 0; k < full; k++) {
            const F value = v[k];
            F* rk = row + kSide * k;
            rk[0] = value;
            rk[1] = value;
            rk[2] = value;
            rk[3] = value;
        }
        for (int c = kSide * full; c < W_; c++)
            row[c] = v[full];
    }

    /* Row i of aggregates: D into G (double), then its Cholesky factor, stored with the reciprocal
       diagonal. The data term is summed in float (exact for a binary mask), the factor in double.
       @p products and @p across are W and Wc floats of scratch, @p diagonal Wc doubles. */
    CACTI_ROW_KERNEL void factorRow(const MaskRows& m, const Mat& R, int i, double* G, float* products, float* across,
                                    double* diagonal) const
    {
        const int T = T_, Wc = Wc_, W = W_;
        const int j0 = i * kSide, j1 = std::min(j0 + kSide, H_);
        for (int t = 0; t < T; t++)
            for (int s = 0; s <= t; s++) {
                const float* m0 = m.row(t, j0);
                const float* n0 = m.row(s, j0);
                for (int c = 0; c < W; c++)
                    products[c] = m0[c] * n0[c];
                for (int j = j0 + 1; j < j1; j++) {
                    const float* mt = m.row(t, j);
                    const float* ms = m.row(s, j);
                    for (int c = 0; c < W; c++)
                        products[c] += mt[c] * ms[c];
                }
                sumAcross(products, across);
                double* g = G + (size_t)entry(t, s) * Wc;
                const double rts = R.at<double>(t, s);
                for (int k = 0; k < Wc; k++)
                    g[k] = rts + across[k];
            }
        for (int j = 0; j < T; j++) {
            double* d = G + (size_t)entry(j, j) * Wc;
            std::copy(d, d + Wc, diagonal);
            for (int l = 0; l < j; l++) {
                const double* a = G + (size_t)entry(j, l) * Wc;
                for (int k = 0; k < Wc; k++)
                    d[k] -= a[k] * a[k];
            }
            // A pivot lost to cancellation drops its direction (see above) rather than blow up.
            for (int k = 0; k < Wc; k++)
                d[k] = d[k] > 1e-12 * diagonal[k] ? 1.0 / std::sqrt(d[k]) : 0.0;
            for (int r = j + 1; r < T; r++) {
                double* e = G + (size_t)entry(r, j) * Wc;
                for (int l = 0; l < j; l++) {
                    const double* a = G + (size_t)entry(r, l) * Wc;
                    const double* b = G + (size_t)entry(j, l) * Wc;
                    for (int k = 0; k < Wc; k++)
                        e[k] -= a[k] * b[k];
                }
                for (int k = 0; k < Wc; k++)
                    e[k] *= d[k];
            }
        }
        F* out = factors_.ptr<F>(i);
        for (size_t n = 0; n < (size_t)T * (T + 1) / 2 * Wc; n++)
            out[n] = (F)G[n];
    }

    // Row i: forward and back substitution through its aggregates' factors; @p r is T·Wc scratch.
    CACTI_ROW_KERNEL double solveRow(int i, Mat& values, F* r) const
    {
        const int T = T_, Wc = Wc_;
        F* v = values.ptr<F>(i);
        const F* L = factors_.ptr<F>(i);
        std::copy(v, v + (size_t)T * Wc, r);
        auto frame = [&](int t) { return v + (size_t)t * Wc; };
        auto factor = [&](int t, int s) { return L + (size_t)entry(t, s) * Wc; };
        // v_t = (v_t − Σ_l a_l v_l) · d over the aggregates of the row.
        auto eliminate = [&](int t, int l0, int l1, bool lower) {
            F* vt = frame(t);
            for (int l = l0; l < l1; l++) {
                const F* a = lower ? factor(t, l) : factor(l, t);
                const F* vl = frame(l);
                for (int k = 0; k < Wc; k++)
                    vt[k] -= a[k] * vl[k];
            }
            const F* d = factor(t, t);
            for (int k = 0; k < Wc; k++)
                vt[k] *= d[k];
        };
        for (int t = 0; t < T; t++)  // L u = S r
            eliminate(t, 0, t, true);
        for (int t = T - 1; t >= 0; t--)  // Lᵀ z = u
            eliminate(t, t + 1, T, false);
        return detail::dotRow(r, (const F*)v, T * Wc);
    }

    Mat& factors_;
    Mat* values_;  // Values: per aggregate row, T·Wc values
    std::vector<Vec2d> dots_;
    int T_ = 0, W_ = 0, H_ = 0, Hc_ = 0, Wc_ = 0;
    bool active_ = false;
};

/* Preconditioned conjugate gradients on the normal equations (ΦᵀΦ + λ ΘᵀΘ) x = Φᵀy.

   ΘᵀΘ is Q²L² for the Laplacian regulariser and −Q²L for the gradient one, where Q² keeps each
   pixel's temporal deviation and scales its temporal mean by stillWeight (Q commutes with L).
   Both are written as μ·Q²L(s) with s = L·v (μ = λ) or s = v (μ = −λ), so one fused kernel
   applies either.

   The preconditioner is M⁻¹ = P⁻¹ + the aggregates' correction (AggregateCorrection), with
   P = m mᵀ + δ I per pixel (m: the pixel's T mask values, δ = λ·diag ΘᵀΘ with a floor), inverted
   by Sherman-Morrison: P⁻¹v = (v − m (mᵀv) / (δ + mᵀm)) / δ. */
template <typename F> class ConjugateGradients
{
public:
    /* @p params has λ already in the mask's units (see relativeLambda()); @p sums are the mask's. The
       estimate goes to @p x. */
    ConjugateGradients(const Mat& coded, const Mask& mask, const CLSSolver::Params& params,
                       const detail::MaskSums& sums, Workspace& work, Volume& x)
        : y_(coded), m_(mask), T_(mask.frames()), size_(mask.size()), open_(sums.open), squares_(sums.squares), w_((F)params.temporalWeight),
          laplacianSquared_(params.regularizer == CLSSolver::REGULARIZER_LAPLACIAN), x_(x), r_(work.r), p_(work.p),
          Ap_(work.Ap), invDenominator_(work.invDenominator), halo_(work.halo.get<F>()),
          coarse_(work.aggregateFactors, work.aggregateValues)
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
        const Mat& gram = sums.squares;
        delta_ = lambda > 0 ? lambda * diagonal : 1e-3 * std::max(mean(gram)[0], 1e-12);
        // Kept with the mask, as the aggregates' factors are: a camera's coded images share one.
        if (!(sums.id != 0 && work.invertedMask == sums.id && work.invertedDelta == delta_ &&
              invDenominator_.depth() == depth)) {
            gram.convertTo(invDenominator_, CV_MAKETYPE(depth, 1));
            add(invDenominator_, delta_, invDenominator_);
            divide(1.0, invDenominator_, invDenominator_);
            work.invertedMask = sums.id;
            work.invertedDelta = delta_;
        }
        x_.create(T_, size_, depth);
        const bool half = std::is_same<F, float>::value && params.workDepth == CV_16F;
        for (WorkVolume* v : {&r_, &p_, &Ap_})
            v->create(T_, size_, depth, half);
        yNorm_ = norm(y_);
        if (lambda > 0) {
            const Mat block = aggregateRegularizerBlock(params, T_, AggregateCorrection<F>::kSide);
            /* A camera codes every image with one mask: its factors are kept for as long as the mask,
               the parameters and the precision are. */
            const bool factored = sums.id != 0 && work.factoredMask == sums.id &&
                                  work.aggregateFactors.depth() == depth && work.factoredBlock.size() == block.size() &&
                                  norm(work.factoredBlock, block, NORM_INF) == 0;
            coarse_.prepare(m_, T_, size_, block, factored);
            work.factoredMask = sums.id;
            work.factoredBlock = block;
        }
    }

    void solve(detail::IterationMonitor& monitor)
    {
        /* x0: every frame y / Σ_t m_t, the still-scene estimate. CG is slowest on smooth error, and
           this start has none where the scene is static, unlike the normalised adjoint, which is 0
           wherever the mask is shut. */
        detail::stillSceneEstimate(y_, open_, x_);
        double rz = startResidual();
        if (!(rz > 0)) {  // y = 0, or x0 is already a minimiser (λ = 0, stillWeight = 0 or a flat image)
            monitor.converged();
            return;
        }
        F beta = 0;  // the first direction is P⁻¹r itself
        PassSums pass = applyNormal(beta, 0, false);
        double previousPAp = 0;  // <p, Ap> of the direction before the current one
        for (;;) {
            if (!(pass.pAp > 0) || !std::isfinite(pass.pAp)) {  // p in the null space: nothing left to gain
                monitor.converged();
                return;
            }
            const F alpha = (F)(rz / pass.pAp);
            /* The step and the next direction in one pass, unless this step is likely the last: then
               the update pass alone, which does not spend an operator pass on a direction that would
               go unused. */
            const bool last = monitor.nextIsLikelyLast();
            double rzNext = 0;
            Vec4d s;
            F betaNext = 0;
            bool measured = true;  // whether s[3] holds ||y − Φx||²
            if (monitor.nextIsLastByLimit()) {
                s = finalStep(alpha);
                monitor.next(yNorm_ > 0 ? std::sqrt(s[3]) / yNorm_ : 0.0, s[2] > 0 ? std::sqrt(s[1] / s[2]) : 0.0, x_);
                return;  // the limit ends the solve whatever next() says
            }
            if (last) {
                s = update(alpha);
                rzNext = s[0];
            } else {
                /* β from <r', M⁻¹r'> = rz − 2α<M⁻¹r, Ap> + α²<Ap, M⁻¹Ap>. <M⁻¹r, Ap> = <p − βp_old, Ap>
                   and, A being symmetric, <p_old, Ap> = <Ap_old, M⁻¹r> + β<p_old, Ap_old>: no term
                   leans on the directions staying conjugate, which float32 loses. */
                const double zAp = pass.pAp - beta * (pass.apOldZ + beta * previousPAp);
                const double predicted = rz - 2.0 * alpha * zAp + (double)alpha * alpha * pass.apMAp;
                // Not positive only through rounding, near convergence: restart along M⁻¹r.
                betaNext = predicted > 0 && std::isfinite(predicted) ? (F)(predicted / rz) : F(0);
                if (coarse_.active())
                    coarse_.combine(alpha);
                previousPAp = pass.pAp;
                /* Φx is only for the residual, which a tolerance does not compare: where neither the
                   callback nor the report asks for it, the pass skips it. */
                measured = monitor.wantsResidualOfNext();
                pass = applyNormal(betaNext, alpha, true, measured);
                s = pass.advanced;
                rzNext = s[0];
            }
            const double change = s[2] > 0 ? std::sqrt(s[1] / s[2]) : 0.0;
            const double residual = measured && yNorm_ > 0 ? std::sqrt(s[3]) / yNorm_ : 0.0;
            const bool goOn = monitor.next(residual, change, x_);
            const bool exhausted = !(rzNext > 0) || !std::isfinite(rzNext);
            if (!goOn || exhausted) {
                if (!measured)
                    monitor.setLastResidual(detail::relativeMisfit<F>(y_, m_, x_, yNorm_));
                if (goOn)
                    monitor.converged();
                return;
            }
            if (last) {
                beta = (F)(rzNext / rz);
                previousPAp = pass.pAp;
                pass = applyNormal(beta, 0, false);
            } else {
                beta = betaNext;
            }
            rz = rzNext;
        }
    }

private:
    /* What a row kernel does with its output for the aggregates' restriction: nothing, start an
       aggregate row's sum with it, or add it in. */
    enum Restriction { kNoRestriction, kRestrictionStart, kRestrictionAdd };

    //! What row @p r of a pass does for the restriction, when the pass restricts at all.
    static Restriction restrictionFor(bool restricting, int r)
    {
        return !restricting                                   ? kNoRestriction
               : AggregateCorrection<F>::startsAggregateRow(r) ? kRestrictionStart
                                                               : kRestrictionAdd;
    }

    /* One frame's rows of x, r, the old direction and Ap for the next row's step, with the bytes
       of one value in each: what the output's loop prefetches (see applyNormalShare()). */
    struct RowsAhead
    {
        const char* rows[4];
        int valueBytes[4];
    };
    static constexpr int kLineValues = 64 / sizeof(F);

    /* What one operator pass sums, over its rows in row order. */
    struct PassSums
    {
        double pAp = 0;       // <p, Ap>
        double apOldZ = 0;    // <Ap_old, M⁻¹r>: what makes <M⁻¹r, Ap> exact without assuming conjugacy
        double apMAp = 0;     // <Ap, P⁻¹Ap>; the aggregates' part is added after the pass
        Vec4d advanced;       // an advancing pass: update()'s sums, for the x and r it advanced to
    };

    /* The direction p = M⁻¹r + β·p (updated in place) and Ap, with their sums.

       With @p advance, the pass first takes the previous iteration's step on each row, x += αp and
       r −= α·Ap, from the old p and Ap, and builds the new direction from that r: CG's update pass
       and its operator pass become one, which moves 8 volumes instead of 10. β must then be known
       before <r, M⁻¹r> is; solve() takes it from the recurrence
       <r', M⁻¹r'> = <r, M⁻¹r> − 2α<M⁻¹r, Ap> + α²<Ap, M⁻¹Ap>, whose terms this pass sums for the
       next one, and the sum of the fresh r that this pass also makes replaces it for α. Without
       @p measure, the step leaves ||y − Φx||² at 0.

       One pass over the volume, in one share of rows per thread: each share keeps its last rows of
       p, and of L·p, in small rings, recomputing the two halo rows it shares with each neighbour.
       Neither L·p nor a separate direction update then makes its own trip through memory. The rows
       next to each share boundary that the neighbour overwrites in place (the old direction, and
       with @p advance the old r and Ap) are copied aside first. Shares start at whole aggregate
       rows, so that each aggregate is restricted by one thread; the sums are kept per row and added
       in row order, the same whatever the split. */
    PassSums applyNormal(F beta, F alpha, bool advance, bool measure = true)
    {
        const int W = size_.width, H = size_.height, T = T_;
        const size_t block = (size_t)T * W;  // one row of all T frames
        const int shares = detail::shareCount(H, kFusedShareRows);
        const int side = AggregateCorrection<F>::kSide;
        auto shareStart = [&](int w) { return w == shares ? H : (int)((int64)w * H / shares) / side * side; };
        const bool readOld = beta != 0;
        /* The rows [b − 2, b + 2) around each boundary b: the old direction, the old r (advancing) and
           the old Ap (whose sum with M⁻¹r the next recurrence needs). */
        if (readOld || advance) {
            halo_.resize(std::max(halo_.size(), 3 * haloVectorSize()));
            for (int w = 1; w < shares; w++)
                for (int j = shareStart(w) - kHaloRows; j < shareStart(w) + kHaloRows; j++)
                    if (j >= 0 && j < H) {
                        if (readOld)
                            p_.copyBlock(j, haloRow(0, w, j, shareStart(w), block));
                        if (advance)
                            r_.copyBlock(j, haloRow(1, w, j, shareStart(w), block));
                        Ap_.copyBlock(j, haloRow(2, w, j, shareStart(w), block));
                    }
        }
        const bool restricting = coarse_.active();
        std::vector<Vec<double, 7>> rowSums(H);
        parallel_for_(
            Range(0, shares),
            [&](const Range& range) {
                for (int share = range.start; share < range.end; share++)
                    applyNormalShare(share, Range(shareStart(share), shareStart(share + 1)), beta, alpha, advance,
                                     measure, readOld, restricting, rowSums);
            },
            shares);
        Vec<double, 7> total;
        for (const auto& s : rowSums)
            total += s;
        PassSums sums;
        sums.pAp = total[0];
        sums.apOldZ = total[1];
        sums.apMAp = total[2];
        sums.advanced = Vec4d(total[3], total[4], total[5], total[6]);
        if (restricting && advance) {
            const Vec2d coarse = coarse_.solve(AggregateCorrection<F>::kProduct, AggregateCorrection<F>::kResidual);
            sums.apMAp += coarse[0];
            sums.advanced[0] += coarse[1];
        } else if (restricting) {
            sums.apMAp += coarse_.solve(AggregateCorrection<F>::kProduct);
        }
        return sums;
    }

    void applyNormalShare(int share, const Range& rows, F beta, F alpha, bool advance, bool measure,
                          bool readOld, bool restricting, std::vector<Vec<double, 7>>& rowSums)
    {
        const int W = size_.width, H = size_.height, T = T_;
        const size_t block = (size_t)T * W;
        const bool lapSq = laplacianSquared_;
        /* The last stencil is taken in the output's loop, except with the still-scene discount, which
           needs the whole row's stencil first (and for W < 2, where detail::laplacianRow has a form
           of its own); only then does it go through lap. */
        const bool stencilInOutput = stillDiscount_ == 0 && W >= 2;
        std::vector<F> pRing(4 * block), lRing(lapSq ? 3 * block : 0), lap(stencilInOutput ? 0 : block), still(W),
            scratch(W), mOut(W);
        std::vector<F> mr(advance ? W : 0), codedX(advance ? W : 0);
        // Rows converted from float16 work vectors.
        std::vector<F> srcRows(r_.half() ? block : 0), oldRows(p_.half() ? block : 0), rows16(advance && r_.half() ? 3 * block : 0);
        std::vector<F> apRows(!advance && Ap_.half() ? block : 0);
        std::vector<const F*> srcRow(T), apRow(T);
        std::vector<F*> rRow(T), pOut(T);
        std::vector<RowsAhead> ahead(T);
        std::vector<F> spread(restricting ? block : 0);  // the coarse correction, spread
        std::vector<F> pendingR(restricting && advance ? block : 0), pendingAp(restricting ? block : 0);
        int spreadRow = -1;
        std::vector<F> codedRing(4 * W);  // Φp, with the ring of p
        auto P = [&](int j) { return pRing.data() + (size_t)(j % 4) * block; };
        auto C = [&](int j) { return codedRing.data() + (size_t)(j % 4) * W; };
        auto L = [&](int j) { return lRing.data() + (size_t)(j % 3) * block; };
        auto clampRow = [&](int j) { return std::min(std::max(j, 0), H - 1); };
        auto stencil = [&](const auto& ring, int j, int t, F* o) {
            const F* row = ring(j);
            detail::laplacianRow<F>(row + (size_t)t * W, ring(clampRow(j - 1)) + (size_t)t * W,
                                    ring(clampRow(j + 1)) + (size_t)t * W, row + (size_t)std::max(t - 1, 0) * W,
                                    row + (size_t)std::min(t + 1, T - 1) * W, W, w_, o);
        };
        // Row j of a saved vector: this share's own, or a neighbour's as it was before the pass.
        auto savedRow = [&](int vector, int j) -> F* {
            return j < rows.start ? haloRow(vector, share, j, rows.start, block)
                                  : haloRow(vector, share + 1, j, rows.end, block);
        };
        auto oldRow = [&](int j) -> const F* {
            if (j < rows.start || j >= rows.end)
                return savedRow(0, j);
            if (!p_.half())
                return p_.template row<F>(0, j);
            p_.copyBlock(j, oldRows.data());
            return oldRows.data();
        };
        auto computeP = [&](int j) {
            F* pj = P(j);
            const bool own = j >= rows.start && j < rows.end;
            const F* old = readOld ? oldRow(j) : nullptr;
            const F* scaledMr = nullptr;
            if (advance && own) {
                // x and r step on in place, and the step's sums are this row's share of update()'s.
                const Vec4d s = updateRow(j, alpha, codedX.data(), mr.data(), rows16.data(), rRow.data(),
                                          pendingR.data(), apRow.data(), false, measure);
                for (int k = 1; k < 4; k++)  // <r, P⁻¹r> comes from the direction's loop below
                    rowSums[j][3 + k] = s[k];
                for (int t = 0; t < T; t++)
                    srcRow[t] = rRow[t];
                scaledMr = mr.data();
            } else if (advance) {
                // A neighbour's row: its step, on the copies of its old r and Ap, for this share only.
                F* rj = savedRow(1, j);
                const F* apj = savedRow(2, j);
                stepRow(rj, apj, alpha, block);
                for (int t = 0; t < T; t++) {
                    srcRow[t] = rj + (size_t)t * W;
                    apRow[t] = apj + (size_t)t * W;
                }
            } else {
                for (int t = 0; t < T; t++) {
                    srcRow[t] = r_.load(t, j, r_.half() ? srcRows.data() + (size_t)t * W : nullptr);
                    if (readOld)  // the old Ap, for the next recurrence, as in an advancing pass
                        apRow[t] = own ? Ap_.load(t, j, Ap_.half() ? apRows.data() + (size_t)t * W : nullptr)
                                       : savedRow(2, j) + (size_t)t * W;
                }
            }
            // An own row of the direction goes out in the kernel's loop where it can stream there.
            for (int t = 0; t < T; t++)
                pOut[t] = own ? p_.template streamTarget<F>(t, j) : nullptr;
            const Vec2d fused = preconditionRow(
                j, [&](int t) { return srcRow[t]; }, [&](int t) { return pj + (size_t)t * W; }, scratch.data(),
                C(j), restricting ? coarse_.spreadFor(j, spread.data(), spreadRow) : nullptr, old, beta, scaledMr,
                /* A neighbour's row too, its sums unused: GCC fuses a multiply into an add only where
                   the product has no other use, so the loop that also sums would round z differently. */
                advance || readOld ? apRow.data() : nullptr, pOut.data());
            if (own) {
                rowSums[j][1] = fused[0];
                if (advance)
                    rowSums[j][3] = fused[1];
                for (int t = 0; t < T; t++)
                    if (!pOut[t])
                        p_.store(t, j, pj + (size_t)t * W);
            }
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
            /* Where the next row to compute is the share's own, its step reads x, r, the old
               direction and Ap from memory, and would wait there: the pass is otherwise bound by its
               arithmetic on rows in cache. The output's loop prefetches them, one frame's in each
               frame's loop, so that the wait overlaps its arithmetic (1080p: about 15 % off an
               iteration). A row the step does not read repeats r's. */
            const bool prefetch = pNext < rows.end;
            for (int t = 0; prefetch && t < T; t++) {
                RowsAhead& a = ahead[t];
                a.rows[1] = r_.rawRow(t, pNext);
                a.valueBytes[1] = r_.valueBytes();
                a.rows[0] = advance ? (const char*)x_.template row<F>(t, pNext) : a.rows[1];
                a.valueBytes[0] = advance ? (int)sizeof(F) : a.valueBytes[1];
                a.rows[2] = readOld ? p_.rawRow(t, pNext) : a.rows[1];
                a.valueBytes[2] = p_.valueBytes();
                a.rows[3] = readOld ? Ap_.rawRow(t, pNext) : a.rows[1];
                a.valueBytes[3] = Ap_.valueBytes();
            }
            Vec2d s;
            if (stencilInOutput) {
                // The last stencil in the output's loop: its rows never go through memory.
                const F* rows3[3] = {lapSq ? L(r) : P(r), lapSq ? L(clampRow(r - 1)) : P(clampRow(r - 1)),
                                     lapSq ? L(clampRow(r + 1)) : P(clampRow(r + 1))};
                s = outputRow(r, pr, C(r), nullptr, still.data(), scratch.data(), mOut.data(), Ap_,
                              restricting ? pendingAp.data() : nullptr, rows3, prefetch ? ahead.data() : nullptr);
            } else {
                for (int t = 0; t < T; t++) {
                    F* lt = lap.data() + (size_t)t * W;
                    if (lapSq)
                        stencil(L, r, t, lt);
                    else
                        stencil(P, r, t, lt);
                }
                s = outputRow(r, pr, C(r), lap.data(), still.data(), scratch.data(), mOut.data(), Ap_,
                              restricting ? pendingAp.data() : nullptr, nullptr, prefetch ? ahead.data() : nullptr);
            }
            rowSums[r][0] = s[0];
            rowSums[r][2] = s[1];
        }
        detail::streamFence();
    }

    /* r −= α·ap over @p n values: a neighbour's row of the step. A kernel of its own, built like
       updateFrameRow(), so that it rounds as the row's owner does (one fused multiply-add in the
       x86-64-v3 clones, a multiply and a subtraction in the baseline) and no result depends on
       where the shares meet. */
    static CACTI_ROW_KERNEL void stepRow(F* __restrict r, const F* __restrict ap, F alpha, size_t n)
    {
        for (size_t i = 0; i < n; i++)
            r[i] = r[i] - alpha * ap[i];
    }

    // The saved copy of row j of vector @p v (0: p, 1: r, 2: Ap) next to the boundary of share @p w, which starts at @p b.
    F* haloRow(int v, int w, int j, int b, size_t block)
    {
        return halo_.data() + v * haloVectorSize() + ((size_t)(w - 1) * 2 * kHaloRows + (j - (b - kHaloRows))) * block;
    }
    size_t haloVectorSize() const
    {
        const int shares = detail::shareCount(size_.height, kFusedShareRows);
        return (size_t)std::max(shares - 1, 1) * 2 * kHaloRows * T_ * size_.width;
    }

    /* Row r of out = Φᵀ(coded) + μ (lap − its down-weighted temporal mean), from the row's T frames
       of the direction (@p p), of Φ applied to it (@p coded) and of the regulariser's stencil
       (@p lap). Returns <p, out> and <out, P⁻¹out> over the row, and adds the row into @p pending
       (T·W values, where given) for the aggregates. @p still, @p row and @p mOut are W floats of
       scratch. With @p stencil (the rows r, r − 1 and r + 1 of the vector the regulariser's last
       stencil applies to, T·W values each), that stencil is taken inside the output's loop and
       @p lap is not read; only without the still-scene discount. With @p ahead (T of them), each
       frame's loop prefetches those rows. */
    CACTI_ROW_KERNEL Vec2d outputRow(int r, const F* p, const F* coded, const F* lap, F* still, F* row, F* mOut,
                                     WorkVolume& out, F* pending, const F* const* stencil, const RowsAhead* ahead)
    {
        const int W = size_.width;
        if (!stencil)  // with the stencil in the loop there is no discount, and still is not read
            std::fill(still, still + W, F(0));
        if (stillDiscount_ != 0) {  // stillWeight < 1
            for (int t = 0; t < T_; t++) {
                const F* lt = lap + (size_t)t * W;
                for (int c = 0; c < W; c++)
                    still[c] += lt[c];
            }
            for (int c = 0; c < W; c++)
                still[c] *= stillDiscount_;
        }
        const Restriction restriction = restrictionFor(pending != nullptr, r);
        std::fill(mOut, mOut + W, F(0));
        Vec2d sums;
        CV_DbgAssert(!stencil || stillDiscount_ == 0);
        for (int t = 0; t < T_; t++) {
            F* pt = pending ? pending + (size_t)t * W : nullptr;
            const F* lt = lap ? lap + (size_t)t * W : nullptr;
            const F* pr = p + (size_t)t * W;
            const float* mt = m_.row(t, r);
            FrameStencil st;
            if (stencil) {
                st.centre = stencil[0] + (size_t)t * W;
                st.up = stencil[1] + (size_t)t * W;
                st.down = stencil[2] + (size_t)t * W;
                st.prev = stencil[0] + (size_t)std::max(t - 1, 0) * W;
                st.next = stencil[0] + (size_t)std::min(t + 1, T_ - 1) * W;
                st.w = w_;
            }
            // Straight into the output where it can stream there, saving a copy through the cache.
            F* direct = out.template streamTarget<F>(t, r);
            F* o = direct ? direct : row;
            // Explicit calls: through a generic lambda's dispatch GCC 12 made this pass 1.6x slower.
            if (stencil)
                sums += restriction == kRestrictionStart ? outputFrameRow<kRestrictionStart, true>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr)
                        : restriction == kRestrictionAdd ? outputFrameRow<kRestrictionAdd, true>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr)
                                                         : outputFrameRow<kNoRestriction, true>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr);
            else
                sums += restriction == kRestrictionStart ? outputFrameRow<kRestrictionStart, false>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr)
                        : restriction == kRestrictionAdd ? outputFrameRow<kRestrictionAdd, false>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr)
                                                         : outputFrameRow<kNoRestriction, false>(W, mt, coded, lt, st, still, mu_, pr, o, mOut, pt, direct, ahead ? ahead + t : nullptr);
            if (!direct)
                out.store(t, r, row);
        }
        if (pending)
            coarse_.finishRestriction(r, pending, AggregateCorrection<F>::kProduct);
        // <out, P⁻¹out> = (Σ_t out_t² − g·(mᵀout)²)/δ per pixel.
        const F* g = invDenominator_.ptr<F>(r);
        F lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        detail::forEachInLanes(W, [&](int c, int k) { lane[k] += g[c] * mOut[c] * mOut[c]; });
        return Vec2d(sums[0], (sums[1] - detail::sumLanes(lane)) / delta_);
    }

    /* One frame's row of the regulariser's stencil input, for detail::laplacianRow() taken inside
       outputFrameRow(): the row, its neighbours in space and in time, and the temporal weight. */
    struct FrameStencil
    {
        const F* centre = nullptr;
        const F* up = nullptr;
        const F* down = nullptr;
        const F* prev = nullptr;
        const F* next = nullptr;
        F w = 0;
    };

    /* detail::laplacianRow() at columns [c, c + count), in the same operations in the same order, so
       that it rounds as that kernel's loop does (in a row's last W mod 8 columns, taken by
       stencilAt(), results may differ from it by rounding); the ends reflect as there. Into @p out,
       by reference as in detail::Lanes. */
    static void stencilLanes(const FrameStencil& s, int c, int W, const typename detail::Lanes<F>::Vector& centreWeight,
                             const typename detail::Lanes<F>::Vector& w, typename detail::Lanes<F>::Vector& out)
    {
        using L = detail::Lanes<F>;
        typedef typename L::Vector V;
        V left, right, centre, up, down, prev, next;
        if (c == 0) {
            F shifted[L::count];
            shifted[0] = s.centre[0];
            std::copy(s.centre, s.centre + L::count - 1, shifted + 1);
            L::load(shifted, left);
        } else {
            L::load(s.centre + c - 1, left);
        }
        if (c + L::count == W) {
            F shifted[L::count];
            std::copy(s.centre + c + 1, s.centre + W, shifted);
            shifted[L::count - 1] = s.centre[W - 1];
            L::load(shifted, right);
        } else {
            L::load(s.centre + c + 1, right);
        }
        L::load(s.centre + c, centre);
        L::load(s.up + c, up);
        L::load(s.down + c, down);
        L::load(s.prev + c, prev);
        L::load(s.next + c, next);
        out = left + right + up + down - centreWeight * centre + w * (prev + next);
    }
    static F stencilAt(const FrameStencil& s, int x, int W)
    {
        const F* c = s.centre;
        const F left = c[x > 0 ? x - 1 : 0], right = c[x < W - 1 ? x + 1 : W - 1];
        return left + right + s.up[x] + s.down[x] - (4 + 2 * s.w) * c[x] + s.w * (s.prev[x] + s.next[x]);
    }

    /* row = m·coded + μ(lap − still), in one loop; adds m·row into @p mOut, puts row into @p pending
       as @p R says, and returns <p, row> and <row, row>. With @p Stencil, lap is taken from @p st
       here and still is 0 (@p lap and @p still are not read). With @p stream, @p row is a volume's
       row, 16-byte aligned, written with stores that bypass the cache. With @p ahead, the loop
       prefetches its rows at the same columns, a cache line at a time. In explicit vectors, as
       directionRow(). */
    template <Restriction R, bool Stencil>
    static Vec2d outputFrameRow(int W, const float* __restrict m, const F* __restrict coded, const F* __restrict lap,
                                const FrameStencil& st, const F* __restrict still, F mu, const F* __restrict p,
                                F* __restrict row, F* __restrict mOut, F* __restrict pending, bool stream,
                                const RowsAhead* ahead)
    {
        using L = detail::Lanes<F>;
        typedef typename L::Vector V;
        const V muV = V{} + mu;
        // The stencil's weights, as stencilLanes() takes them (broadcast once, not in the loop).
        const V centreWeight = V{} + (4 + 2 * st.w), w = V{} + st.w;
        V dot = {}, squares = {};
        int c = 0;
        for (; c + L::count <= W; c += L::count) {
            if (ahead && c % kLineValues == 0)
                for (int k = 0; k < 4; k++)
                    __builtin_prefetch(ahead->rows[k] + (size_t)c * ahead->valueBytes[k]);
            V mc, cc, lc, sc, pc;
            detail::loadMaskLanes(m + c, mc);
            L::load(coded + c, cc);
            L::load(p + c, pc);
            V v;
            if (Stencil) {
                stencilLanes(st, c, W, centreWeight, w, lc);
                v = mc * cc + muV * lc;
            } else {
                L::load(lap + c, lc);
                L::load(still + c, sc);
                v = mc * cc + muV * (lc - sc);
            }
            if (stream)
                L::stream(row + c, v);
            else
                L::store(row + c, v);
            dot += pc * v;
            squares += v * v;
            L::addTo(mOut + c, mc * v);
            if (R == kRestrictionStart)
                L::store(pending + c, v);
            else if (R == kRestrictionAdd)
                L::addTo(pending + c, v);
        }
        Vec2d sums(L::sum(dot), L::sum(squares));
        for (; c < W; c++) {
            const F v = Stencil ? m[c] * coded[c] + mu * stencilAt(st, c, W) : m[c] * coded[c] + mu * (lap[c] - still[c]);
            row[c] = v;
            sums[0] += p[c] * v;
            sums[1] += v * v;
            mOut[c] += m[c] * v;
            if (R == kRestrictionStart)
                pending[c] = v;
            else if (R == kRestrictionAdd)
                pending[c] += v;
        }
        return sums;
    }

    /* Row r of z = P⁻¹ v, plus @p coarse (T·W values) and β·@p old where given, with vRow(t) /
       zRow(t) giving row r of frame t, and Φz into @p coded (W values). @p scaledMr, where given, is
       g·mᵀv for the row (update() has it at hand). With @p apOld (T rows), returns <apOld, z> over
       the row, z before β·old, and <v, P⁻¹v>. With @p streamTo (T rows, each nullptr or a row that
       Lanes::stream() can write, which may be @p old's), z is also written there. */
    template <typename VRow, typename ZRow>
    CACTI_ROW_KERNEL Vec2d preconditionRow(int r, const VRow& vRow, const ZRow& zRow, F* scratch, F* coded,
                                           const F* coarse = nullptr, const F* old = nullptr, F beta = 0,
                                           const F* scaledMr = nullptr, const F* const* apOld = nullptr,
                                           F* const* streamTo = nullptr) const
    {
        const int W = size_.width;
        const F invDelta = (F)(1.0 / delta_);
        const F* s = scaledMr;
        if (!s) {
            const F* g = invDenominator_.ptr<F>(r);
            detail::codedRow<F>(m_, T_, r, W, vRow, scratch);
            for (int c = 0; c < W; c++)
                scratch[c] *= g[c];
            s = scratch;
        }
        std::fill(coded, coded + W, F(0));
        Vec2d dot;
        for (int t = 0; t < T_; t++) {
            const float* mt = m_.row(t, r);
            const F* vt = vRow(t);
            F* zt = zRow(t);
            const size_t at = (size_t)t * W;
            const F* ct = coarse ? coarse + at : nullptr;
            const F* ot = old ? old + at : nullptr;
            const F* apt = apOld ? apOld[t] : nullptr;
            F* st = streamTo ? streamTo[t] : nullptr;
            // Spelled out here rather than in a helper, so that each loop is built for this clone's ISA.
            switch ((coarse ? 4 : 0) + (old ? 2 : 0) + (apOld ? 1 : 0)) {
            case 0: directionRow<false, false, false>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 1: dot += directionRow<false, false, true>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 2: directionRow<false, true, false>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 3: dot += directionRow<false, true, true>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 4: directionRow<true, false, false>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 5: dot += directionRow<true, false, true>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            case 6: directionRow<true, true, false>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            default: dot += directionRow<true, true, true>(W, invDelta, vt, mt, s, ct, ot, beta, apt, zt, coded, st); break;
            }
        }
        return dot;
    }

    /* z = (v − m·s)·invDelta (+ coarse) (+ β·old), in one loop over the row, adding m·z into
       @p coded, and streaming z into @p stream where given. With Fused, also returns <ap, z> with z
       taken before β·old, and <v, P⁻¹v>. In explicit vectors: with two sums in lanes of eight
       scalars, GCC 12 shuffles every value. @p old and @p stream may be one row (the direction
       updated in place), so neither is __restrict. */
    template <bool Coarse, bool Old, bool Fused>
    static Vec2d directionRow(int W, F invDelta, const F* __restrict v, const float* __restrict m,
                              const F* __restrict s, const F* __restrict coarse, const F* old, F beta,
                              const F* __restrict ap, F* __restrict z, F* __restrict coded, F* stream)
    {
        using L = detail::Lanes<F>;
        typedef typename L::Vector V;
        const V invDeltaV = V{} + invDelta, betaV = V{} + beta;
        V cross = {}, fine = {};
        int c = 0;
        for (; c + L::count <= W; c += L::count) {
            V vc, mc, sc, zc;
            L::load(v + c, vc);
            detail::loadMaskLanes(m + c, mc);
            L::load(s + c, sc);
            const V zf = (vc - mc * sc) * invDeltaV;
            zc = zf;
            if (Coarse) {
                V k;
                L::load(coarse + c, k);
                zc += k;
            }
            if (Fused) {
                V a;
                L::load(ap + c, a);
                cross += a * zc;
                fine += vc * zf;
            }
            if (Old) {
                V o;
                L::load(old + c, o);
                zc += betaV * o;
            }
            L::store(z + c, zc);
            if (stream)
                L::stream(stream + c, zc);
            L::addTo(coded + c, mc * zc);
        }
        Vec2d sums = Fused ? Vec2d(L::sum(cross), L::sum(fine)) : Vec2d();
        for (; c < W; c++) {
            const F zf = (v[c] - m[c] * s[c]) * invDelta;
            F zc = zf;
            if (Coarse)
                zc += coarse[c];
            if (Fused) {
                sums[0] += ap[c] * zc;
                sums[1] += v[c] * zf;
            }
            if (Old)
                zc += beta * old[c];
            z[c] = zc;
            if (stream)
                stream[c] = zc;
            coded[c] += m[c] * zc;
        }
        return sums;
    }

    /* r0 = Φᵀy − A x0 for the still-scene start, and <r0, M⁻¹r0>. Φx0 = y wherever a pixel is ever
       open, and where it never is its mask is 0 at every t, so the data term drops out. x0 is the
       same image x̂ in every frame, so L x0 = L_s x̂ (the spatial Laplacian) and the still-part
       discount scales it by s = stillWeight. What is left is one image in every frame:
       r0_t = −μ s L_s^k x̂, k = 2 for the Laplacian regulariser and 1 for the gradient (μ = −λ
       there). It is computed on one plane, which saves the full operator pass over T frames. */
    double startResidual()
    {
        const int W = size_.width, H = size_.height;
        const F stillWeight = (F)(1 - (double)stillDiscount_ * T_);
        auto clampRow = [&](int j) { return std::min(std::max(j, 0), H - 1); };
        auto still = [&](int j) { return (const F*)x_.row<F>(0, clampRow(j)); };
        // Row j of L_s x̂ into @p out (w = 0: x̂ is the same in every frame).
        auto once = [&](int j, F* out) {
            j = clampRow(j);
            detail::laplacianRow<F>(still(j), still(j - 1), still(j + 1), still(j), still(j), W, F(0), out);
        };
        const F factor = -mu_ * stillWeight;
        const double fine = detail::sumOverStripes<1>(H, [&](const Range& rows) {
            std::vector<F> r0(W), scratch(W), up(W), mid(W), down(W);
            std::vector<F> pending(coarse_.active() ? (size_t)T_ * W : 0);
            auto rRow = [&](int) { return (const F*)r0.data(); };
            double dot = 0;
            for (int r = rows.start; r < rows.end; r++) {
                // The rows of L_s x̂ are recomputed for each row: on one plane that costs less than storing them.
                once(r, mid.data());
                if (laplacianSquared_) {
                    once(r - 1, up.data());
                    once(r + 1, down.data());
                    detail::laplacianRow<F>(mid.data(), up.data(), down.data(), mid.data(), mid.data(), W, F(0),
                                            scratch.data());
                    std::swap(mid, scratch);
                }
                for (int c = 0; c < W; c++)
                    r0[c] = factor * mid[c];
                for (int t = 0; t < T_; t++)
                    r_.store(t, r, r0.data());
                if (coarse_.active())
                    coarse_.restrictRow(r, rRow, pending.data(), AggregateCorrection<F>::kResidual);
                dot += sameInEveryFrameDot(r, r0.data());
            }
            detail::streamFence();
            return Vec<double, 1>(dot);
        })[0];
        if (!coarse_.active())
            return fine;
        const double coarse = coarse_.solve(AggregateCorrection<F>::kResidual);
        coarse_.combine(0);
        return fine + coarse;
    }

    /* <r, P⁻¹r> over row @p j of a residual r that is the same image v in every frame. With
       S = Σ_t m_t and Q = Σ_t m_t², mᵀr = v·S and P⁻¹r = (r − m·v·S/(δ + Q))/δ, so per pixel
       <r, P⁻¹r> = v²(T(δ + Q) − S²) / (δ(δ + Q)): a pass over one plane instead of T. In double,
       since TQ − S² cancels where a pixel's mask hardly changes over time (Cauchy–Schwarz makes it
       ≥ 0, and it is exact for a binary mask). */
    double sameInEveryFrameDot(int j, const F* v) const
    {
        const float* S = open_.ptr<float>(j);
        const float* Q = squares_.ptr<float>(j);
        const double T = T_, delta = delta_;
        double lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        detail::forEachInLanes(size_.width, [&](int c, int k) {
            const double q = Q[c] + delta, vc = v[c];
            lane[k] += vc * vc * (T * q - (double)S[c] * S[c]) / q;
        });
        return detail::sumLanes(lane) / delta;
    }

    /* x += αp, r −= α·Ap, in one pass. Returns <r, M⁻¹r>, ||αp||², ||x||² and ||y − Φx||².
       Per row, one loop over t updates x and r and gathers Φx, mᵀr, ||p||² and ||x||²; a second
       one gathers <r, P⁻¹r>. z = P⁻¹r is never stored: the operator pass recomputes it from r,
       which saves a volume write (and its write-allocate read) per iteration. */
    Vec4d update(F alpha)
    {
        Vec4d sums = detail::sumOverStripes<4>(size_.height, [&](const Range& rows) {
            const size_t block = (size_t)T_ * size_.width;
            std::vector<F> coded(size_.width), mr(size_.width), rows16(r_.half() ? 3 * block : 0);
            std::vector<F> pending(coarse_.active() ? block : 0);
            std::vector<F*> rRow(T_);
            std::vector<const F*> apRow(T_);
            Vec4d s;
            for (int r = rows.start; r < rows.end; r++)
                s += updateRow(r, alpha, coded.data(), mr.data(), rows16.data(), rRow.data(), pending.data(),
                               apRow.data());
            return s;
        });
        // The stripes hold whole aggregate rows, so each restricted row was written by one thread.
        static_assert(detail::kStripeRows % AggregateCorrection<F>::kSide == 0,
                      "update()'s stripes must hold whole aggregate rows");
        if (coarse_.active()) {
            sums[0] += coarse_.solve(AggregateCorrection<F>::kResidual);
            coarse_.combine(0);
        }
        return sums;
    }

    /* The last step, x += αp, where the iteration limit ends the solve: r is not needed any more,
       so the pass reads x and p and writes x (3 volumes, against update()'s 6). Returns
       update()'s sums less the first (0). */
    Vec4d finalStep(F alpha)
    {
        return detail::sumOverStripes<4>(size_.height, [&](const Range& rows) {
            const int W = size_.width;
            std::vector<F> coded(W), p16(p_.half() ? W : 0);
            Vec4d s;
            for (int r = rows.start; r < rows.end; r++)
                s += finalStepRow(r, alpha, coded.data(), p16.data());
            return s;
        });
    }

    CACTI_ROW_KERNEL Vec4d finalStepRow(int r, F alpha, F* coded, F* p16)
    {
        const int W = size_.width;
        std::fill(coded, coded + W, F(0));
        Vec4d sums;
        for (int t = 0; t < T_; t++) {
            const Vec2d s = finalStepFrameRow(W, alpha, x_.row<F>(t, r), p_.load(t, r, p_.half() ? p16 : nullptr),
                                              m_.row(t, r), coded);
            sums[1] += s[0];
            sums[2] += s[1];
        }
        sums[1] *= (double)alpha * alpha;
        sums[3] = detail::distanceAndNormRow<F>(y_.ptr<F>(r), coded, W)[0];
        return sums;
    }

    // x += αp over a frame row, adding m·x into @p coded; returns ||p||² and ||x||² (explicit vectors).
    static Vec2d finalStepFrameRow(int W, F alpha, F* __restrict x, const F* __restrict p, const float* __restrict m,
                                   F* __restrict coded)
    {
        using L = detail::Lanes<F>;
        typedef typename L::Vector V;
        const V alphaV = V{} + alpha;
        V pp = {}, xx = {};
        int c = 0;
        for (; c + L::count <= W; c += L::count) {
            V xc, pc, mc;
            L::load(x + c, xc);
            L::load(p + c, pc);
            detail::loadMaskLanes(m + c, mc);
            xc += alphaV * pc;
            L::store(x + c, xc);
            L::addTo(coded + c, mc * xc);
            pp += pc * pc;
            xx += xc * xc;
        }
        Vec2d sums(L::sum(pp), L::sum(xx));
        for (; c < W; c++) {
            const F xc = x[c] + alpha * p[c];
            x[c] = xc;
            coded[c] += m[c] * xc;
            sums[0] += p[c] * p[c];
            sums[1] += xc * xc;
        }
        return sums;
    }

    /* One frame's share of a row of update(): x += αp, r −= α·Ap, mᵀr into @p mr, Φx into
       @p coded where Measure, and the restriction's share; returns ||p||² and ||x||². In explicit
       vectors, as finalStepFrameRow() is: left to GCC 12, the loop without Φx comes out slower
       than the one with it. */
    template <Restriction R, bool Measure>
    static Vec2d updateFrameRow(int W, F alpha, F* __restrict x, F* __restrict r, const F* __restrict p,
                                const F* __restrict ap, const float* __restrict m, F* __restrict coded,
                                F* __restrict mr, F* __restrict pending)
    {
        using L = detail::Lanes<F>;
        typedef typename L::Vector V;
        const V alphaV = V{} + alpha;
        V pp = {}, xx = {};
        int c = 0;
        for (; c + L::count <= W; c += L::count) {
            V xc, rc, pc, ac, mc;
            L::load(x + c, xc);
            L::load(r + c, rc);
            L::load(p + c, pc);
            L::load(ap + c, ac);
            detail::loadMaskLanes(m + c, mc);
            xc += alphaV * pc;
            rc -= alphaV * ac;
            L::store(x + c, xc);
            L::store(r + c, rc);
            if (Measure)
                L::addTo(coded + c, mc * xc);
            L::addTo(mr + c, mc * rc);
            if (R == kRestrictionStart)
                L::store(pending + c, rc);
            else if (R == kRestrictionAdd)
                L::addTo(pending + c, rc);
            pp += pc * pc;
            xx += xc * xc;
        }
        Vec2d sums(L::sum(pp), L::sum(xx));
        for (; c < W; c++) {
            const F xc = x[c] + alpha * p[c];
            const F rc = r[c] - alpha * ap[c];
            x[c] = xc;
            r[c] = rc;
            if (Measure)
                coded[c] += m[c] * xc;
            mr[c] += m[c] * rc;
            if (R == kRestrictionStart)
                pending[c] = rc;
            else if (R == kRestrictionAdd)
                pending[c] += rc;
            sums[0] += p[c] * p[c];
            sums[1] += xc * xc;
        }
        return sums;
    }

    /* Row r of update(); @p coded and @p mr are W floats of scratch, @p rows16 3·T·W for the rows of
       float16 work vectors, @p pending T·W for the restriction. Leaves in @p rRow and @p apRow the T
       rows of the new r and of Ap, and in @p mr g·mᵀr for the new r. Without @p sumRz, the first
       sum (<r, P⁻¹r>) is left at 0 for a caller that takes it from its own loop over r; without
       @p measure, the last (||y − Φx||²), and @p coded is not used. */
    CACTI_ROW_KERNEL Vec4d updateRow(int r, F alpha, F* coded, F* mr, F* rows16, F** rRow, F* pending,
                                     const F** apRow, bool sumRz = true, bool measure = true)
    {
        const int W = size_.width;
        const size_t block = (size_t)T_ * W;
        const F invDelta = (F)(1.0 / delta_);
        const bool half = r_.half();
        const bool restricting = coarse_.active();
        const Restriction restriction = restrictionFor(restricting, r);
        if (measure)
            std::fill(coded, coded + W, F(0));
        std::fill(mr, mr + W, F(0));
        Vec2d ppxx;  // ||p||², ||x||²
        // rows16 is empty for float32 work vectors, which load() returns in place.
        auto buffer = [&](int k, int t) { return half ? rows16 + k * block + (size_t)t * W : nullptr; };
        for (int t = 0; t < T_; t++) {
            F* rt = half ? buffer(0, t) : r_.row<F>(t, r);
            if (half)
                r_.load(t, r, rt);
            const F* pt = p_.load(t, r, buffer(1, t));
            const F* apt = Ap_.load(t, r, buffer(2, t));
            F* xt = x_.row<F>(t, r);
            const float* mt = m_.row(t, r);
            F* pendingRow = restricting ? pending + (size_t)t * W : nullptr;
            // Spelled out, like preconditionRow()'s, so that each loop is built for this clone's ISA.
            switch (restriction * 2 + (measure ? 1 : 0)) {
            case kNoRestriction * 2:
                ppxx += updateFrameRow<kNoRestriction, false>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                              pendingRow);
                break;
            case kNoRestriction * 2 + 1:
                ppxx += updateFrameRow<kNoRestriction, true>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                             pendingRow);
                break;
            case kRestrictionStart * 2:
                ppxx += updateFrameRow<kRestrictionStart, false>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                                 pendingRow);
                break;
            case kRestrictionStart * 2 + 1:
                ppxx += updateFrameRow<kRestrictionStart, true>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                                pendingRow);
                break;
            case kRestrictionAdd * 2:
                ppxx += updateFrameRow<kRestrictionAdd, false>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                               pendingRow);
                break;
            default:
                ppxx += updateFrameRow<kRestrictionAdd, true>(W, alpha, xt, rt, pt, apt, mt, coded, mr,
                                                              pendingRow);
                break;
            }
            if (half)
                r_.store(t, r, rt);
            rRow[t] = rt;
            apRow[t] = apt;
        }
        if (restricting)
            coarse_.finishRestriction(r, pending, AggregateCorrection<F>::kResidual);
        const F* yr = y_.ptr<F>(r);
        const F* g = invDenominator_.ptr<F>(r);
        F ee[8] = {0, 0, 0, 0, 0, 0, 0, 0}, rz[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        if (measure)
            detail::forEachInLanes(W, [&](int c, int k) {
                const F e = yr[c] - coded[c];
                ee[k] += e * e;
                mr[c] *= g[c];
            });
        else
            detail::forEachInLanes(W, [&](int c, int) { mr[c] *= g[c]; });
        for (int t = 0; sumRz && t < T_; t++) {
            const F* rt = rRow[t];
            const float* mt = m_.row(t, r);
            detail::forEachInLanes(W, [&](int c, int k) { rz[k] += rt[c] * (rt[c] - mt[c] * mr[c]) * invDelta; });
        }
        return Vec4d(detail::sumLanes(rz), (double)alpha * alpha * ppxx[0], ppxx[1], detail::sumLanes(ee));
    }

    const Mat y_;
    const MaskRows m_;
    const int T_;
    const Size size_;
    const Mat open_;     // Σ_t M_t
    const Mat squares_;  // Σ_t M_t²
    const F w_;
    const bool laplacianSquared_;
    F mu_;
    F stillDiscount_;  // (1 − stillWeight) / T
    double delta_;
    double yNorm_;
    Volume& x_;  // the caller's estimate
    WorkVolume &r_, &p_, &Ap_;
    Mat& invDenominator_;  // P's 1 / (Σ_t m_t² + δ) per pixel
    std::vector<F>& halo_;
    AggregateCorrection<F> coarse_;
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
    String getWeightKey() const CV_OVERRIDE { return "lambda"; }
    // Algorithm::save() uses it as a FileStorage key, which must not hold a dot.
    String getDefaultName() const CV_OVERRIDE { return "cacti_CLSSolver"; }

private:
    template <typename F> void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, Volume& x)
    {
        // λ in units of the mask's gain squared, like ΦᵀΦ: a mask in any unit gives the same estimate.
        CLSSolver::Params params = params_;
        const detail::MaskSums& sums = maskSums();
        params.lambda *= sums.gain * sums.gain;
        if (std::is_same<F, float>::value && params.lambda > 0 &&
            relativeLambda(params, mask.frames(), sums.squares) < kSmallestFloat32Lambda) {
            Mat y64;
            y.convertTo(y64, CV_64F);
            solve<double>(y64, mask, params, sums, monitor, x);
            Mat x32;
            x.data.convertTo(x32, CV_32F);
            x.data = x32;
            return;
        }
        solve<F>(y, mask, params, sums, monitor, x);
    }

    template <typename F>
    void solve(const Mat& y, const Mask& mask, const CLSSolver::Params& params, const detail::MaskSums& sums,
               detail::IterationMonitor& monitor, Volume& x)
    {
        ConjugateGradients<F> cg(y, mask, params, sums, workspace_, x);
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
