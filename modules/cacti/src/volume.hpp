// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the T frames a solver works on, and the row-parallel helpers its kernels share.

#ifndef OPENCV_CACTI_VOLUME_HPP
#define OPENCV_CACTI_VOLUME_HPP

#include "precomp.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* T frames of rows×cols, stored row-interleaved in one continuous rows×(T·cols) Mat: image row y
   of all T frames is one contiguous block. The fused per-pixel loops over t then stream a few
   contiguous blocks per row instead of T rows far apart per volume, which the hardware prefetchers
   cannot follow at 1080p. Frame t is the column range [t·cols, (t+1)·cols), a free (non-continuous)
   view. */
struct Volume
{
    Mat data;
    int frames = 0;
    Size size;

    Volume() {}
    Volume(int T, Size sz, int depth) { create(T, sz, depth); }
    void create(int T, Size sz, int depth)
    {
        frames = T;
        size = sz;
        data.create(sz.height, T * sz.width, CV_MAKETYPE(depth, 1));
    }
    bool empty() const { return data.empty(); }
    int depth() const { return data.depth(); }
    Mat frame(int t) const { return data.colRange(t * size.width, (t + 1) * size.width); }
    template <typename F> F* row(int t, int y) { return data.ptr<F>(y) + (size_t)t * size.width; }
    template <typename F> const F* row(int t, int y) const { return data.ptr<F>(y) + (size_t)t * size.width; }
    void setTo(double v) { data.setTo(Scalar::all(v)); }
};

/* Row stripes of a fixed height. Reductions sum one partial per stripe in stripe order, so a
   result is the same whatever the number of threads or their scheduling. */
const int kStripeRows = 8;

inline int stripeCount(int rows, int stripeRows)
{
    return (rows + stripeRows - 1) / stripeRows;
}

template <typename Body> void forEachStripe(int rows, const Body& body, int stripeRows = kStripeRows)
{
    const int n = stripeCount(rows, stripeRows);
    parallel_for_(Range(0, n), [&](const Range& r) {
        for (int s = r.start; s < r.end; s++)
            body(s, Range(s * stripeRows, std::min(rows, (s + 1) * stripeRows)));
    });
}

/* Like forEachStripe, for bodies that return K partial sums of their stripe; returns the totals. */
template <int K, typename Body>
Vec<double, K> sumOverStripes(int rows, const Body& body, int stripeRows = kStripeRows)
{
    const int n = stripeCount(rows, stripeRows);
    std::vector<Vec<double, K>> partial(n);
    forEachStripe(
        rows, [&](int s, const Range& rr) { partial[s] = body(rr); }, stripeRows);
    Vec<double, K> total;
    for (int s = 0; s < n; s++)
        total += partial[s];
    return total;
}

/* How many contiguous shares forEachShare() splits @p rows rows into: one per thread, none shorter
   than @p minRows. */
inline int shareCount(int rows, int minRows)
{
    return std::max(1, std::min(getNumThreads(), rows / std::max(minRows, 1)));
}

/* Calls body(share, rows) in parallel for each of shareCount(@p rows, @p minRows) contiguous shares
   of the rows. For passes whose per-row working set is a few rows of rings, so that a share costs
   only the rows it shares with its neighbours. The split depends on the number of threads: results
   that sum over rows should keep one partial per row and add them in row order. */
template <typename Body> void forEachShare(int rows, int minRows, const Body& body)
{
    const int shares = shareCount(rows, minRows);
    parallel_for_(
        Range(0, shares),
        [&](const Range& range) {
            for (int w = range.start; w < range.end; w++)
                body(w, Range((int)((int64)w * rows / shares), (int)((int64)(w + 1) * rows / shares)));
        },
        shares);
}

/* State a solver keeps between solves, in each precision it may run in: C<float> for the default
   solves, C<double> for a float64 reference. */
template <template <typename> class C> struct PerPrecision
{
    C<float> f32;
    C<double> f64;
    template <typename F> C<F>& get()
    {
        if constexpr (std::is_same<F, float>::value)
            return f32;
        else
            return f64;
    }
};

/* Row pointers to the T mask patterns, fetched once per call instead of per pixel. */
struct MaskRows
{
    std::vector<Mat> patterns;
    explicit MaskRows(const Mask& mask) { mask.patterns(patterns); }
    const float* row(int t, int y) const { return patterns[t].ptr<float>(y); }
};

// Validation shared by the public functions and the solvers.
void checkMask(const Mask& mask);
/* Throws unless @p coded is a finite CV_32FC1 or CV_64FC1 image of the mask's size; returns its
   largest magnitude, found in the same pass as the finiteness. */
double checkCoded(const Mat& coded, const Mask& mask);
//! Copies T frames into a Volume after checking them against the mask; converts them to @p depth,
//! or with depth < 0 keeps theirs (which must be CV_32F or CV_64F).
void toVolume(InputArrayOfArrays frames, const Mask& mask, int depth, Volume& v);
//! Hands the frames out as T continuous Mats times @p scale (reusing the output's buffers when they
//! fit).
void fromVolume(const Volume& v, OutputArrayOfArrays frames, double scale = 1.0);

// y = Φx, x = Φᵀy and the normalised adjoint, templated on float / double.
void forward(const Volume& x, const MaskRows& m, Mat& y);
void adjoint(const Mat& y, const MaskRows& m, Volume& x);
//! x_t = M_t y / Σ M² (0 where Σ M² = 0).
void normalizedAdjoint(const Mat& y, const MaskRows& m, Volume& x);
/* x_t = y / Σ_s M_s for every t (0 where never open): the estimate that is exact for a scene that
   does not move, and agrees with y (Φx = y). Iterative solvers start from it, since their slowest
   error is the smooth one and this start has none where the scene is static. @p open is the mask's
   Σ_t M_t as H×W CV_32F (MaskSums::open). x must be created. Returns the estimate's largest value
   (at least 0), which priors scale their weight by. */
double stillSceneEstimate(const Mat& y, const Mat& open, Volume& x);

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
