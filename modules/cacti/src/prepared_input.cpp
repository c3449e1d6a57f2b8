// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "prepared_input.hpp"
#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

int excludeHotPixels(const Mat& coded, const Mask& mask, Mat& codedOut, Mask& maskOut)
{
    codedOut = coded;
    maskOut = mask;
    const MaskRows m(mask);
    const int T = mask.frames(), rows = coded.rows, cols = coded.cols;
    // The still-scene value of each pixel (float is plenty to compare factors of 16); −1 where never open.
    Mat still(coded.size(), CV_32F);
    forEachStripe(rows, [&](int, const Range& rr) {
        std::vector<float> open(cols);
        for (int r = rr.start; r < rr.end; r++) {
            std::fill(open.begin(), open.end(), 0.f);
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                for (int c = 0; c < cols; c++)
                    open[c] += mt[c];
            }
            float* s = still.ptr<float>(r);
            for (int c = 0; c < cols; c++) {
                const double y = coded.depth() == CV_64F ? coded.ptr<double>(r)[c] : coded.ptr<float>(r)[c];
                s[c] = open[c] > 0 ? (float)(std::abs(y) / open[c]) : -1.f;
            }
        }
    });
    // The largest of the 8 neighbours (the border counts as never open), by a ring-shaped dilation.
    Mat ring = Mat::ones(3, 3, CV_8U);
    ring.at<uchar>(1, 1) = 0;
    Mat neighbours;
    dilate(still, neighbours, ring, Point(-1, -1), 1, BORDER_CONSTANT, Scalar(-1));
    // Candidates: far above every sampled neighbour. Most frames have none, and then no percentile.
    Mat candidate = (still > neighbours * kHotPixelFactor) & (neighbours >= 0);
    std::vector<Point> candidates;
    findNonZero(candidate, candidates);
    if (candidates.empty())
        return 0;
    std::vector<float> values;
    values.reserve(still.total());
    for (int r = 0; r < rows; r++) {
        const float* s = still.ptr<float>(r);
        for (int c = 0; c < cols; c++)
            if (s[c] >= 0)
                values.push_back(s[c]);
    }
    const size_t k = (size_t)(0.99 * (double)(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    const double bright = values[k];
    // A frame that is dark almost everywhere has no bright end to compare with: nothing is hot.
    if (!(bright > 0))
        return 0;
    std::vector<Point> hot;
    for (const Point& p : candidates)
        if (still.at<float>(p) > kHotPixelFactor * bright)
            hot.push_back(p);
    if (hot.empty())
        return 0;
    codedOut = coded.clone();
    std::vector<Mat> patterns(T);
    for (int t = 0; t < T; t++)
        patterns[t] = mask.pattern(t).clone();
    for (const Point& p : hot) {
        if (coded.depth() == CV_64F)
            codedOut.at<double>(p) = 0;
        else
            codedOut.at<float>(p) = 0;
        for (Mat& pattern : patterns)
            pattern.at<float>(p) = 0;
    }
    maskOut = Mask::fromPatterns(patterns);
    return (int)hot.size();
}

bool codesNoTime(const Mask& mask)
{
    const int T = mask.frames();
    const Mat first = mask.pattern(0);
    for (int r = 0; r < first.rows; r++) {
        const float* f = first.ptr<float>(r);
        for (int c = 0; c < first.cols; c++)
            if (!(f[c] > 0))
                return false;
    }
    // A real coding differs from its first pattern within a few pixels, so this stops early.
    for (int t = 1; t < T; t++) {
        const Mat p = mask.pattern(t);
        for (int r = 0; r < p.rows; r++) {
            const float *a = first.ptr<float>(r), *b = p.ptr<float>(r);
            for (int c = 0; c < p.cols; c++)
                if (a[c] != b[c])
                    return false;
        }
    }
    return true;
}

double maskGain(const Mask& mask)
{
    const MaskRows m(mask);
    const int T = mask.frames(), cols = mask.size().width;
    const Vec2d total = sumOverStripes<2>(mask.size().height, [&](const Range& rr) {
        Vec2d acc;
        for (int t = 0; t < T; t++)
            for (int r = rr.start; r < rr.end; r++) {
                const float* mt = m.row(t, r);
                float sum = 0, squares = 0;  // one row of transmissions in 0..1: float is exact enough
                for (int c = 0; c < cols; c++) {
                    sum += mt[c];
                    squares += mt[c] * mt[c];
                }
                acc[0] += sum;
                acc[1] += squares;
            }
        return acc;
    });
    return total[0] > 0 ? total[1] / total[0] : 1.0;
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
