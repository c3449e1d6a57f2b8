// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "nlm.hpp"

#include "kernels.hpp"

namespace cv {
namespace cacti {
namespace detail {

namespace {

/* exp(−a) for a ≥ 0 in plain arithmetic, for one value or a vector of them (GCC's vector
   extension, whose select needs no branch where a scalar comparison under -ftrapping-math keeps
   one): a range reduction by 2⁻⁵, a degree-5 Taylor polynomial, and five squarings back. Relative
   error below 1.2e-5 up to a = 8, beyond which a weight is under 3.4e-4 of the pixel's own; from
   a = 30 on it stays at exp(−30) = 9e-14. OpenCV's filter zeroes weights under 1e-3, but that step
   would make the result jump when a patch distance crosses it. In place: a 32-byte vector passed
   or returned by value has no fixed ABI without AVX. */
template <typename F, typename V> inline void negativeExp(V& a)
{
    const V limit = a * F(0) + F(30);
    const V r = (a < limit ? a : limit) * F(-1.0 / 32);
    V p = F(1) + r * (F(1) + r * (F(0.5) + r * (F(1.0 / 6) + r * (F(1.0 / 24) + r * F(1.0 / 120)))));
    p *= p;
    p *= p;
    p *= p;
    p *= p;
    p *= p;
    a = p;
}

template <typename F> CACTI_ROW_KERNEL void squaredDifferenceRow(const F* __restrict a, const F* __restrict b,
                                                                F* __restrict out, int n)
{
    for (int i = 0; i < n; i++) {
        const F d = a[i] - b[i];
        out[i] = d * d;
    }
}

// out[x] = Σ_{k < width} in[x + k] for x in [0, n): one pass per tap, each a plain vector loop.
template <typename F> CACTI_ROW_KERNEL void boxRow(const F* __restrict in, F* __restrict out, int n, int width)
{
    for (int x = 0; x < n; x++)
        out[x] = in[x];
    for (int k = 1; k < width; k++)
        for (int x = 0; x < n; x++)
            out[x] += in[x + k];
}

template <typename F> CACTI_ROW_KERNEL void addRow(const F* __restrict in, F* __restrict out, int n)
{
    for (int x = 0; x < n; x++)
        out[x] += in[x];
}

// The weights of one offset from its patch distances, added to the running sums of one row.
template <typename F> CACTI_ROW_KERNEL void accumulateRow(const F* __restrict distance, const F* __restrict values,
                                                         F toExponent, F* __restrict weighted,
                                                         F* __restrict weights, int n)
{
    using L = Lanes<F>;
    typedef typename L::Vector V;
    int x = 0;
    for (; x + L::count <= n; x += L::count) {
        V d, v, sum, total;
        L::load(distance + x, d);
        L::load(values + x, v);
        L::load(weighted + x, sum);
        L::load(weights + x, total);
        V w = d * toExponent;
        negativeExp<F>(w);
        sum += w * v;
        total += w;
        std::memcpy(weighted + x, &sum, sizeof sum);
        std::memcpy(weights + x, &total, sizeof total);
    }
    for (; x < n; x++) {
        F w = distance[x] * toExponent;
        negativeExp<F>(w);
        weighted[x] += w * values[x];
        weights[x] += w;
    }
}

template <typename F> struct NonLocalMeans
{
    const Volume& in;
    Volume& out;
    std::vector<Mat> padded;  // each frame extended by border on every side
    int T, temporalWindow, patch, search, border;
    F toExponent;  // 1 / (patch² · h²): a sum of squared differences to the weight's exponent
    F unit;        // the power of two the frames were divided by

    static const int kStripeRows = 16;

    NonLocalMeans(const Volume& input, Volume& output, double h, int temporalWindowSize, int templateWindow,
                  int searchWindow)
        : in(input), out(output), T(input.frames), temporalWindow(temporalWindowSize), patch(templateWindow),
          search(searchWindow), border(searchWindow / 2 + templateWindow / 2)
    {
        /* Divided by the power of two nearest the largest magnitude, the values and their squared
           differences stay in the normal range, whatever unit the caller works in; a power of two
           divides exactly, so every scale by one gives the same arithmetic. */
        double lo = 0, hi = 0;
        minMaxLoc(in.data, &lo, &hi);
        const double largest = std::max(std::abs(lo), std::abs(hi));
        int exponent = 0;
        if (largest > 0 && std::isfinite(largest))
            std::frexp(largest, &exponent);
        unit = (F)std::ldexp(1.0, exponent);
        const double hUnit = h / unit;
        toExponent = (F)(1.0 / ((double)patch * patch * hUnit * hUnit));
        padded.resize(T);
        for (int t = 0; t < T; t++) {
            Mat scaled;
            in.frame(t).convertTo(scaled, in.depth(), 1.0 / unit);
            copyMakeBorder(scaled, padded[t], border, border, border, border, BORDER_REFLECT_101);
        }
        out.create(T, in.size, in.depth());
    }

    void run()
    {
        const int stripes = stripeCount(in.size.height, kStripeRows);
        parallel_for_(Range(0, T * stripes), [&](const Range& r) {
            for (int item = r.start; item < r.end; item++) {
                const int t = item / stripes, first = (item % stripes) * kStripeRows;
                denoiseStripe(t, first, std::min(in.size.height, first + kStripeRows));
            }
        });
    }

    // Rows [first, end) of frame t.
    void denoiseStripe(int t, int first, int end)
    {
        const int W = in.size.width, rows = end - first, half = patch / 2, reach = search / 2;
        const int window = std::min(temporalWindow, 2 * std::min(t, T - 1 - t) + 1);
        Mat squared(rows + 2 * half, W + 2 * half, in.depth()), horizontal(rows + 2 * half, W, in.depth());
        Mat distance(rows, W, in.depth()), weighted(rows, W, in.depth(), Scalar(0)), weights(rows, W, in.depth(), Scalar(0));
        const Mat& self = padded[t];
        for (int s = t - window / 2; s <= t + window / 2; s++) {
            const Mat& other = padded[s];
            for (int dy = -reach; dy <= reach; dy++)
                for (int dx = -reach; dx <= reach; dx++) {
                    // Squared differences over the patches' whole extent, then their box sums.
                    for (int i = 0; i < rows + 2 * half; i++) {
                        const int y = first - half + i + border;
                        squaredDifferenceRow(self.ptr<F>(y) + border - half,
                                             other.ptr<F>(y + dy) + border - half + dx, squared.ptr<F>(i),
                                             W + 2 * half);
                        boxRow(squared.ptr<F>(i), horizontal.ptr<F>(i), W, patch);
                    }
                    for (int i = 0; i < rows; i++) {
                        F* d = distance.ptr<F>(i);
                        std::copy(horizontal.ptr<F>(i), horizontal.ptr<F>(i) + W, d);
                        for (int k = 1; k < patch; k++)
                            addRow(horizontal.ptr<F>(i + k), d, W);
                        accumulateRow(d, other.ptr<F>(first + i + border + dy) + border + dx, toExponent,
                                      weighted.ptr<F>(i), weights.ptr<F>(i), W);
                    }
                }
        }
        // The pixel's own patch weighs 1, so no sum of weights is below 1.
        for (int i = 0; i < rows; i++) {
            const F* a = weighted.ptr<F>(i);
            const F* b = weights.ptr<F>(i);
            F* o = out.row<F>(t, first + i);
            for (int x = 0; x < W; x++)
                o[x] = a[x] / b[x] * unit;
        }
    }
};

}  // namespace

void nonLocalMeans(const Volume& in, Volume& out, double h, int temporalWindow, int templateWindow, int searchWindow)
{
    CV_Assert(!in.empty() && (in.depth() == CV_32F || in.depth() == CV_64F));
    CV_Assert(h > 0 && std::isfinite(h));
    CV_Assert(temporalWindow % 2 == 1 && templateWindow % 2 == 1 && searchWindow % 2 == 1);
    CV_Assert(&in != &out);
    if (in.depth() == CV_32F)
        NonLocalMeans<float>(in, out, h, temporalWindow, templateWindow, searchWindow).run();
    else
        NonLocalMeans<double>(in, out, h, temporalWindow, templateWindow, searchWindow).run();
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
