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

namespace {

/* The T frames of @p frames, checked against the mask (single-channel, the mask's size); with
   @p floatDepth also CV_32F or CV_64F, all of one depth. Headers only: no pixel is copied. */
std::vector<Mat> checkedFrames(InputArrayOfArrays frames, const Mask& mask, bool floatDepth)
{
    checkMask(mask);
    CV_Check(frames.kind(), frames.isMatVector() || frames.isUMatVector() || frames.isVector(),
             "frames must be given as an array of images (std::vector<cv::Mat>)");
    CV_CheckEQ((int)frames.total(), mask.frames(), "the number of frames must equal the mask's T");
    std::vector<Mat> out(mask.frames());
    for (int t = 0; t < mask.frames(); t++) {
        const Mat f = frames.getMat(t);
        CV_CheckEQ(f.channels(), 1, "frames must be single-channel");
        CV_CheckEQ(f.size(), mask.size(), "every frame must have the mask's size");
        if (floatDepth) {
            CV_Check(f.type(), f.depth() == CV_32F || f.depth() == CV_64F,
                     "frames must be CV_32FC1 (or CV_64FC1 for a float64 reference)");
            if (t > 0)
                CV_CheckEQ(f.depth(), out[0].depth(), "all frames must have the same depth");
        }
        out[t] = f;
    }
    return out;
}

//! @p frames made T continuous images of @p size and @p type (their buffers reused where they fit).
std::vector<Mat> createFrames(OutputArrayOfArrays frames, int T, Size size, int type)
{
    frames.create(T, 1, type);
    std::vector<Mat> out(T);
    for (int t = 0; t < T; t++) {
        frames.create(size, type, t);
        out[t] = frames.getMat(t);
    }
    return out;
}

//! Whether any byte of @p a's allocation is also one of @p b's.
bool sharesMemory(const Mat& a, const Mat& b)
{
    return !a.empty() && !b.empty() && a.datastart < b.dataend && b.datastart < a.dataend;
}

bool sharesMemory(const Mat& a, const std::vector<Mat>& frames)
{
    for (const Mat& f : frames)
        if (sharesMemory(a, f))
            return true;
    return false;
}

}  // namespace

void toVolume(InputArrayOfArrays frames, const Mask& mask, int depth, Volume& v)
{
    const std::vector<Mat> f = checkedFrames(frames, mask, depth < 0);
    v.create(mask.frames(), mask.size(), depth < 0 ? f[0].depth() : depth);
    for (int t = 0; t < mask.frames(); t++)
        f[t].convertTo(v.frame(t), v.depth());
}

void fromVolume(const Volume& v, OutputArrayOfArrays frames, double scale)
{
    // Copied out, so that callers get ordinary continuous frames rather than interleaved views.
    std::vector<Mat> out = createFrames(frames, v.frames, v.size, v.data.type());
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

/* T frames held as separate images, with Volume's row(t, y): the public functions read and write
   their callers' frames in place instead of through a volume of their own. */
struct FrameList
{
    std::vector<Mat> frames;
    template <typename F> F* row(int t, int y) { return frames[t].ptr<F>(y); }
    template <typename F> const F* row(int t, int y) const { return frames[t].ptr<F>(y); }
};

// The kernels below take the frames as a Volume or a FrameList (X), T of them of @p size.
template <typename F, typename X> void forwardT(const X& x, int T, Size size, const MaskRows& m, Mat& y)
{
    forEachStripe(size.height, [&](int, const Range& rows) {
        for (int r = rows.start; r < rows.end; r++)
            codedRow<F>(
                m, T, r, size.width, [&](int t) { return x.template row<F>(t, r); }, y.ptr<F>(r));
    });
}

template <typename F, typename X> void adjointT(const Mat& y, const MaskRows& m, int T, X& x)
{
    const int W = y.cols;
    forEachStripe(y.rows, [&](int, const Range& rows) {
        for (int r = rows.start; r < rows.end; r++) {
            const F* in = y.ptr<F>(r);
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                F* xt = x.template row<F>(t, r);
                for (int c = 0; c < W; c++)
                    xt[c] = mt[c] * in[c];
            }
        }
    });
}

template <typename F, typename X> void normalizedAdjointT(const Mat& y, const MaskRows& m, int T, X& x)
{
    const int W = y.cols;
    forEachStripe(y.rows, [&](int, const Range& rows) {
        std::vector<F> scale(W);
        for (int r = rows.start; r < rows.end; r++) {
            const F* in = y.ptr<F>(r);
            std::fill(scale.begin(), scale.end(), F(0));
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                for (int c = 0; c < W; c++)
                    scale[c] += mt[c] * mt[c];
            }
            for (int c = 0; c < W; c++)
                scale[c] = scale[c] > 0 ? in[c] / scale[c] : F(0);
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                F* xt = x.template row<F>(t, r);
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
        forwardT<double>(x, x.frames, x.size, m, y);
    else
        forwardT<float>(x, x.frames, x.size, m, y);
}

void adjoint(const Mat& y, const MaskRows& m, Volume& x)
{
    x.create((int)m.patterns.size(), y.size(), y.depth());
    if (y.depth() == CV_64F)
        adjointT<double>(y, m, x.frames, x);
    else
        adjointT<float>(y, m, x.frames, x);
}

void normalizedAdjoint(const Mat& y, const MaskRows& m, Volume& x)
{
    x.create((int)m.patterns.size(), y.size(), y.depth());
    if (y.depth() == CV_64F)
        normalizedAdjointT<double>(y, m, x.frames, x);
    else
        normalizedAdjointT<float>(y, m, x.frames, x);
}

}  // namespace detail

void sense(InputArrayOfArrays frames, const Mask& mask, OutputArray coded)
{
    // Straight from the caller's frames: a volume of them would be a copy of every frame.
    detail::FrameList x{detail::checkedFrames(frames, mask, true)};
    const int type = x.frames[0].type(), T = mask.frames();
    coded.create(mask.size(), type);
    Mat y = coded.getMat();
    // Into an image of its own where the output is one of the frames that the sum still reads.
    Mat sum = detail::sharesMemory(y, x.frames) ? Mat(mask.size(), type) : y;
    const detail::MaskRows m(mask);
    if (type == CV_64FC1)
        detail::forwardT<double>(x, T, mask.size(), m, sum);
    else
        detail::forwardT<float>(x, T, mask.size(), m, sum);
    if (sum.data != y.data)
        sum.copyTo(y);
}

namespace {

// x = Φᵀy or its normalised form, written straight into the caller's frames.
template <bool Normalized> void adjointInto(InputArray coded, const Mask& mask, OutputArrayOfArrays frames)
{
    Mat y = coded.getMat();
    detail::checkCoded(y, mask);
    const int T = mask.frames();
    detail::FrameList x{detail::createFrames(frames, T, mask.size(), y.type())};
    // A frame written may be the coded image still being read.
    if (detail::sharesMemory(y, x.frames))
        y = y.clone();
    const detail::MaskRows m(mask);
    if (y.depth() == CV_64F)
        Normalized ? detail::normalizedAdjointT<double>(y, m, T, x) : detail::adjointT<double>(y, m, T, x);
    else
        Normalized ? detail::normalizedAdjointT<float>(y, m, T, x) : detail::adjointT<float>(y, m, T, x);
}

}  // namespace

void senseAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames)
{
    adjointInto<false>(coded, mask, frames);
}

void normalizedAdjoint(InputArray coded, const Mask& mask, OutputArrayOfArrays frames)
{
    adjointInto<true>(coded, mask, frames);
}

void sensingGramDiagonal(const Mask& mask, OutputArray diagonal)
{
    detail::checkMask(mask);
    detail::maskSums(mask).squares.copyTo(diagonal);
}

}  // namespace cacti
}  // namespace cv
