// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: row kernels that several solvers fuse into their own passes.

#ifndef OPENCV_CACTI_KERNELS_HPP
#define OPENCV_CACTI_KERNELS_HPP

#include "volume.hpp"

#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace cv {
namespace cacti {
namespace detail {

/* Row kernels marked CACTI_ROW_KERNEL are compiled twice on x86-64 GCC, for the baseline and for
   x86-64-v3 (AVX2, FMA), and the loader picks one per machine. Where the data stays in cache the
   solvers are bound by arithmetic, and there the 8-wide vectors pay (measured: a GAP-TV iteration
   at 1080p about 20 % faster). Not under the sanitizers or clang, whose support of the attribute
   differs. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define CACTI_ROW_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define CACTI_ROW_KERNEL
#endif

/* dst[0, n) = src[0, n) with stores that bypass the cache where the target allows (SSE, dst 16-byte
   aligned), else a plain copy. For a row of a volume that is written whole and not read again
   before it has left the cache anyway: a normal store first reads the line it writes (write
   allocate), which at 1080p is a volume of traffic per volume written. Call streamFence() before
   another thread reads what was written. */
template <typename F> inline void streamRow(const F* src, F* dst, int n)
{
#if defined(__SSE2__)
    if (std::is_same<F, float>::value && ((uintptr_t)dst & 15) == 0) {
        int i = 0;
        for (; i + 4 <= n; i += 4)
            _mm_stream_ps((float*)dst + i, _mm_loadu_ps((const float*)src + i));
        for (; i < n; i++)
            dst[i] = src[i];
        return;
    }
#endif
    std::copy(src, src + n, dst);
}

// The same for 16-bit values (float16 work vectors), eight to a store.
inline void streamRow(const float16_t* src, float16_t* dst, int n)
{
#if defined(__SSE2__)
    if (((uintptr_t)dst & 15) == 0) {
        int i = 0;
        for (; i + 8 <= n; i += 8)
            _mm_stream_si128((__m128i*)(dst + i), _mm_loadu_si128((const __m128i*)(src + i)));
        for (; i < n; i++)
            dst[i] = src[i];
        return;
    }
#endif
    std::copy(src, src + n, dst);
}

inline void streamFence()
{
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

/* Calls body(i, k) for i in [0, n): k = i mod 8 over whole blocks of eight, 0 in the tail. Bodies
   that accumulate into lane[k] then vectorise without -ffast-math, which would also fold away the
   NaN checks; callers add the eight lanes in double. */
template <typename Body> inline void forEachInLanes(int n, const Body& body)
{
    int i = 0;
    for (; i + 8 <= n; i += 8)
        for (int k = 0; k < 8; k++)
            body(i + k, k);
    for (; i < n; i++)
        body(i, 0);
}

template <typename F> inline double sumLanes(const F (&lane)[8])
{
    double s = 0;
    for (int k = 0; k < 8; k++)
        s += lane[k];
    return s;
}

/* 32 bytes of F as one vector (GCC's vector extension): 8 floats or 4 doubles, which GCC keeps in
   one AVX register in the x86-64-v3 clones and in two SSE registers in the baseline. Sums over a
   row accumulate in such a vector: written as eight scalar lanes, GCC 12 vectorises them across
   iterations, with a permute per load. */
template <typename F> struct Lanes
{
    typedef F Vector __attribute__((vector_size(32)));
    static constexpr int count = 32 / sizeof(F);
    // By reference: a 32-byte vector passed or returned by value has no fixed ABI without AVX.
    static void load(const F* p, Vector& v) { std::memcpy(&v, p, sizeof v); }
    static void store(F* p, const Vector& v) { std::memcpy(p, &v, sizeof v); }
    /* store() that bypasses the cache (see streamRow()); @p p 16-byte aligned. In SSE halves, which
       every clone of a row kernel can compile. */
    static void stream(F* p, const Vector& v)
    {
#if defined(__SSE2__)
        __m128 lo, hi;
        std::memcpy(&lo, &v, sizeof lo);
        std::memcpy(&hi, reinterpret_cast<const char*>(&v) + sizeof lo, sizeof hi);
        _mm_stream_ps(reinterpret_cast<float*>(p), lo);
        _mm_stream_ps(reinterpret_cast<float*>(p) + 4, hi);
#else
        store(p, v);
#endif
    }
    //! p[0, count) += v.
    static void addTo(F* p, const Vector& v)
    {
        Vector sum;
        load(p, sum);
        sum += v;
        store(p, sum);
    }
    static double sum(const Vector& v)
    {
        double s = 0;
        for (int k = 0; k < count; k++)
            s += v[k];
        return s;
    }
};

//! Lanes<F>::count mask values from @p p, as F.
inline void loadMaskLanes(const float* p, Lanes<float>::Vector& v)
{
    std::memcpy(&v, p, sizeof v);
}
inline void loadMaskLanes(const float* p, Lanes<double>::Vector& v)
{
    typedef float Floats __attribute__((vector_size(16)));
    Floats f;
    std::memcpy(&f, p, sizeof f);
    v = __builtin_convertvector(f, Lanes<double>::Vector);
}

//! Σ a[i]·b[i], accumulated in one vector of lanes.
template <typename F> CACTI_ROW_KERNEL double dotRow(const F* a, const F* b, int n)
{
    using L = Lanes<F>;
    typename L::Vector acc = {};
    int i = 0;
    for (; i + L::count <= n; i += L::count) {
        typename L::Vector va, vb;
        L::load(a + i, va);
        L::load(b + i, vb);
        acc += va * vb;
    }
    double s = L::sum(acc);
    for (; i < n; i++)
        s += (double)a[i] * b[i];
    return s;
}

//! Σ (a[i] − b[i])² and Σ a[i]², each accumulated in one vector of lanes.
template <typename F> CACTI_ROW_KERNEL Vec2d distanceAndNormRow(const F* a, const F* b, int n)
{
    using L = Lanes<F>;
    typename L::Vector dd = {}, aa = {};
    int i = 0;
    for (; i + L::count <= n; i += L::count) {
        typename L::Vector va, vb;
        L::load(a + i, va);
        L::load(b + i, vb);
        const typename L::Vector d = va - vb;
        dd += d * d;
        aa += va * va;
    }
    Vec2d s(L::sum(dd), L::sum(aa));
    for (; i < n; i++) {
        const double d = (double)a[i] - b[i];
        s[0] += d * d;
        s[1] += (double)a[i] * a[i];
    }
    return s;
}

/* Row r of Φv: out = Σ_t M_t ⊙ v_t, where rowOf(t) gives row r of frame t of v. */
template <typename F, typename RowOf>
CACTI_ROW_KERNEL void codedRow(const MaskRows& m, int T, int r, int W, const RowOf& rowOf, F* out)
{
    std::fill(out, out + W, F(0));
    for (int t = 0; t < T; t++) {
        const float* mt = m.row(t, r);
        const F* vt = rowOf(t);
        for (int c = 0; c < W; c++)
            out[c] += mt[c] * vt[c];
    }
}

/* ||y − Φx|| / @p yNorm (0 where @p yNorm is 0) in one pass over @p x, whose T frames have y's
   size: for a solver's report where its last pass did not measure it. */
template <typename F> double relativeMisfit(const Mat& y, const MaskRows& m, const Volume& x, double yNorm)
{
    const double misfit = sumOverStripes<1>(y.rows, [&](const Range& rows) {
        std::vector<F> coded(y.cols);
        double acc = 0;
        for (int r = rows.start; r < rows.end; r++) {
            codedRow<F>(m, x.frames, r, y.cols, [&](int t) { return x.row<F>(t, r); }, coded.data());
            acc += distanceAndNormRow(y.ptr<F>(r), (const F*)coded.data(), y.cols)[0];
        }
        return Vec<double, 1>(acc);
    })[0];
    return yNorm > 0 ? std::sqrt(misfit) / yNorm : 0.0;
}

/* One row of L·s, the spatio-temporal Laplacian
       L s = s(x-1) + s(x+1) + s(y-1) + s(y+1) - 4 s + w (s(t-1) + s(t+1) - 2 s),
   from the row itself and its four neighbour rows (up/down in space, prev/next in time). At a
   border the caller passes the row itself as the missing neighbour, which makes the boundary
   reflecting (Neumann): L is then symmetric negative semi-definite, L = -DᵀD. */
template <typename F>
CACTI_ROW_KERNEL void laplacianRow(const F* c, const F* up, const F* down, const F* prev, const F* next, int W, F w,
                         F* out)
{
    if (W == 1) {
        out[0] = up[0] + down[0] - 2 * c[0] + w * (prev[0] + next[0] - 2 * c[0]);
        return;
    }
    const F centre = 4 + 2 * w;
    out[0] = c[1] + c[0] + up[0] + down[0] - centre * c[0] + w * (prev[0] + next[0]);
    for (int x = 1; x < W - 1; x++)
        out[x] = c[x - 1] + c[x + 1] + up[x] + down[x] - centre * c[x] + w * (prev[x] + next[x]);
    out[W - 1] =
        c[W - 2] + c[W - 1] + up[W - 1] + down[W - 1] - centre * c[W - 1] + w * (prev[W - 1] + next[W - 1]);
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
