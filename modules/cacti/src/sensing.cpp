// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "kernels.hpp"
#include "prepared_input.hpp"

namespace cv {
namespace cacti {
namespace detail {

void checkMask(const Mask& mask)
{
    CV_Check(mask.frames(), !mask.empty(), "the mask is empty");
}

namespace {

/* The largest |value| of @p image, or NaN when any value is NaN or infinite. Branch-free, so that
   the row loop vectorises: cv::checkRange and cv::norm each take a scalar pass of their own. */
template <typename F> double largestFiniteMagnitude(const Mat& image)
{
    std::vector<double> largest(stripeCount(image.rows, kStripeRows), 0.0);
    std::vector<char> finite(largest.size(), 1);
    forEachStripe(image.rows, [&](int stripe, const Range& rows) {
        const F limit = std::numeric_limits<F>::max();
        F hi = 0;
        int ok = 1;
        for (int r = rows.start; r < rows.end; r++) {
            const F* v = image.ptr<F>(r);
            for (int c = 0; c < image.cols; c++) {
                const F a = std::abs(v[c]);
                ok &= (int)(a <= limit);  // false for NaN too
                hi = a > hi ? a : hi;
            }
        }
        largest[stripe] = (double)hi;
        finite[stripe] = (char)ok;
    });
    for (char ok : finite)
        if (!ok)
            return std::numeric_limits<double>::quiet_NaN();
    return *std::max_element(largest.begin(), largest.end());
}

}  // namespace

double checkCoded(const Mat& coded, const Mask& mask)
{
    checkMask(mask);
    CV_Check(coded.cols, !coded.empty(), "the coded image is empty");
    CV_CheckEQ(coded.channels(), 1, "the coded image must be single-channel");
    CV_Check(coded.type(), coded.depth() == CV_32F || coded.depth() == CV_64F,
             "the coded image must be CV_32FC1 (or CV_64FC1 for a float64 reference)");
    CV_CheckEQ(coded.size(), mask.size(), "the coded image must have the mask's size");
    const double largest = coded.depth() == CV_64F ? largestFiniteMagnitude<double>(coded)
                                                   : largestFiniteMagnitude<float>(coded);
    if (!std::isfinite(largest))
        CV_Error(Error::StsBadArg, "the coded image contains NaN or Inf");
    return largest;
}

void toVolume(InputArrayOfArrays frames, const Mask& mask, int depth, Volume& v)
{
    checkMask(mask);
    CV_Check(frames.kind(), frames.isMatVector() || frames.isUMatVector() || frames.isVector(),
             "frames must be given as an array of images (std::vector<cv::Mat>)");
    CV_CheckEQ((int)frames.total(), mask.frames(), "the number of frames must equal the mask's T");
    const int T = mask.frames();
    const bool keepDepth = depth < 0;
    if (keepDepth)
        depth = frames.getMat(0).depth();
    v.create(T, mask.size(), depth);
    for (int t = 0; t < T; t++) {
        const Mat f = frames.getMat(t);
        CV_CheckEQ(f.channels(), 1, "frames must be single-channel");
        CV_CheckEQ(f.size(), mask.size(), "every frame must have the mask's size");
        if (keepDepth) {
            CV_Check(f.type(), f.depth() == CV_32F || f.depth() == CV_64F,
                     "frames must be CV_32FC1 (or CV_64FC1 for a float64 reference)");
            CV_CheckEQ(f.depth(), depth, "all frames must have the same depth");
        }
        f.convertTo(v.frame(t), v.depth());
    }
}

void fromVolume(const Volume& v, OutputArrayOfArrays frames, double scale)
{
    // Copied out, so that callers get ordinary continuous frames rather than interleaved views.
    frames.create(v.frames, 1, v.data.type());
    std::vector<Mat> out(v.frames);
    for (int t = 0; t < v.frames; t++) {
        frames.create(v.size, v.data.type(), t);
        out[t] = frames.getMat(t);
    }
    /* In row stripes: at 1080p the copy is a whole volume's traffic, too much for one thread. Row
       by row rather than by cv::Mat calls per stripe and frame, whose overhead at 256×256 was as
       much as the copy. */
    auto copyRows = [&](auto zero) {
        using F = decltype(zero);
        const F s = (F)scale;
        forEachStripe(v.size.height, [&](int, const Range& rows) {
            for (int r = rows.start; r < rows.end; r++)
                for (int t = 0; t < v.frames; t++) {
                    const F* from = v.row<F>(t, r);
                    F* to = out[t].ptr<F>(r);
                    for (int c = 0; c < v.size.width; c++)
                        to[c] = from[c] * s;
                }
        });
    };
    if (v.depth() == CV_64F)
        copyRows(double());
    else
        copyRows(float());
}

namespace {

template <typename F> void forwardT(const Volume& x, const MaskRows& m, Mat& y)
{
    const int W = x.size.width;
    forEachStripe(x.size.height, [&](int, const Range& rows) {
        for (int r = rows.start; r < rows.end; r++)
            codedRow<F>(
                m, x.frames, r, W, [&](int t) { return x.row<F>(t, r); }, y.ptr<F>(r));
    });
}

template <typename F> void adjointT(const Mat& y, const MaskRows& m, Volume& x)
{
    const int W = x.size.width;
    forEachStripe(x.size.height, [&](int, const Range& rows) {
        for (int r = rows.start; r < rows.end; r++) {
            const F* in = y.ptr<F>(r);
            for (int t = 0; t < x.frames; t++) {
                const float* mt = m.row(t, r);
                F* xt = x.row<F>(t, r);
                for (int c = 0; c < W; c++)
                    xt[c] = mt[c] * in[c];
            }
        }
    });
}

template <typename F> void normalizedAdjointT(const Mat& y, const MaskRows& m, Volume& x)
{
    const int W = x.size.width;
    forEachStripe(x.size.height, [&](int, const Range& rows) {
        std::vector<F> scale(W);
        for (int r = rows.start; r < rows.end; r++) {
            const F* in = y.ptr<F>(r);
            std::fill(scale.begin(), scale.end(), F(0));
            for (int t = 0; t < x.frames; t++) {
                const float* mt = m.row(t, r);
                for (int c = 0; c < W; c++)
                    scale[c] += mt[c] * mt[c];
            }
            for (int c = 0; c < W; c++)
                scale[c] = scale[c] > 0 ? in[c] / scale[c] : F(0);
            for (int t = 0; t < x.frames; t++) {
                const float* mt = m.row(t, r);
                F* xt = x.row<F>(t, r);
                for (int c = 0; c < W; c++)
                    xt[c] = mt[c] * scale[c];
            }
        }
    });
}

template <typename F> double stillSceneEstimateT(const Mat& y, const Mat& open, Volume& x)
{
    const int W = x.size.width;
    std::vector<double> largest(stripeCount(x.size.height, kStripeRows), 0.0);
    forEachStripe(x.size.height, [&](int stripe, const Range& rows) {
        std::vector<F> still(W);
        F hi = 0;
        for (int r = rows.start; r < rows.end; r++) {
            const float* o = open.ptr<float>(r);
            const F* yr = y.ptr<F>(r);
            for (int c = 0; c < W; c++)
                still[c] = o[c] > 0 ? yr[c] / (F)o[c] : F(0);
            for (int c = 0; c < W; c++)
                hi = std::max(hi, still[c]);
            for (int t = 0; t < x.frames; t++)
                std::copy(still.begin(), still.end(), x.row<F>(t, r));
        }
        largest[stripe] = (double)hi;
    });
    return *std::max_element(largest.begin(), largest.end());
}

}  // namespace

double stillSceneEstimate(const Mat& y, const Mat& open, Volume& x)
{
    if (y.depth() == CV_64F)
        return stillSceneEstimateT<double>(y, open, x);
    return stillSceneEstimateT<float>(y, open, x);
}

void forward(const Volume& x, const MaskRows& m, Mat& y)
{
    y.create(x.size, x.data.type());
    if (x.depth() == CV_64F)
        forwardT<double>(x, m, y);
    else
        forwardT<float>(x, m, y);
}

void adjoint(const Mat& y, const MaskRows& m, Volume& x)
{
    x.create((int)m.patterns.size(), y.size(), y.depth());
    if (y.depth() == CV_64F)
        adjointT<double>(y, m, x);
    else
        adjointT<float>(y, m, x);
}

void normalizedAdjoint(const Mat& y, const MaskRows& m, Volume& x)
{
    x.create((int)m.patterns.size(), y.size(), y.depth());
    if (y.depth() == CV_64F)
        normalizedAdjointT<double>(y, m, x);
    else
        normalizedAdjointT<float>(y, m, x);
}

}  // namespace detail

void sense(InputArrayOfArrays frames, const Mask& mask, OutputArray coded)
{
    detail::Volume x;
    detail::toVolume(frames, mask, -1, x);
    coded.create(x.size, x.data.type());
    Mat y = coded.getMat();
    detail::forward(x, detail::MaskRows(mask), y);
}

void senseAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames)
{
    const Mat y = coded.getMat();
    detail::checkCoded(y, mask);
    detail::Volume x;
    detail::adjoint(y, detail::MaskRows(mask), x);
    detail::fromVolume(x, frames);
}

void normalizedAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames)
{
    const Mat y = coded.getMat();
    detail::checkCoded(y, mask);
    detail::Volume x;
    detail::normalizedAdjoint(y, detail::MaskRows(mask), x);
    detail::fromVolume(x, frames);
}

void sensingGramDiagonal(const Mask& mask, OutputArray diagonal)
{
    detail::checkMask(mask);
    detail::maskSums(mask).squares.copyTo(diagonal);
}

}  // namespace cacti
}  // namespace cv
