// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "kernels.hpp"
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
        std::vector<float> open(cols), y(cols);
        for (int r = rr.start; r < rr.end; r++) {
            std::fill(open.begin(), open.end(), 0.f);
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                for (int c = 0; c < cols; c++)
                    open[c] += mt[c];
            }
            if (coded.depth() == CV_64F)
                coded.row(r).convertTo(Mat(1, cols, CV_32F, y.data()), CV_32F);
            else
                std::copy(coded.ptr<float>(r), coded.ptr<float>(r) + cols, y.begin());
            float* s = still.ptr<float>(r);
            for (int c = 0; c < cols; c++)
                s[c] = open[c] > 0 ? std::abs(y[c]) / open[c] : -1.f;
        }
    });
    /* Candidates: far above the largest of the 8 neighbours, of which at least one is open (the
       border counts as never open). One pass, of row maxima that vectorise; most frames have none,
       and then no percentile. */
    std::vector<std::vector<Point>> found(stripeCount(rows, kStripeRows));
    forEachStripe(rows, [&](int stripe, const Range& rr) {
        std::vector<float> neighbours(cols);
        // Row j with a never-open column on either side, for j outside the frame a never-open row.
        auto padded = [&](int j, std::vector<float>& out) {
            out.assign(cols + 2, -1.f);
            if (j >= 0 && j < rows)
                std::copy(still.ptr<float>(j), still.ptr<float>(j) + cols, out.begin() + 1);
        };
        std::vector<float> up, mid, down;
        padded(rr.start - 1, up);
        padded(rr.start, mid);
        for (int r = rr.start; r < rr.end; r++) {
            padded(r + 1, down);
            const float *u = up.data(), *m0 = mid.data(), *d = down.data();
            for (int c = 0; c < cols; c++)
                neighbours[c] = std::max(std::max(std::max(u[c], u[c + 1]), std::max(u[c + 2], m0[c])),
                                         std::max(std::max(m0[c + 2], d[c]), std::max(d[c + 1], d[c + 2])));
            const float* s = m0 + 1;
            for (int c = 0; c < cols; c++)
                if (s[c] > 0 && neighbours[c] >= 0 && s[c] > neighbours[c] * kHotPixelFactor)
                    found[stripe].push_back(Point(c, r));
            std::swap(up, mid);
            std::swap(mid, down);
        }
    });
    std::vector<Point> candidates;
    for (const std::vector<Point>& f : found)
        candidates.insert(candidates.end(), f.begin(), f.end());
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
                // One row of transmissions in 0..1: float lanes are exact enough, and vectorise.
                float sum[8] = {0, 0, 0, 0, 0, 0, 0, 0}, squares[8] = {0, 0, 0, 0, 0, 0, 0, 0};
                forEachInLanes(cols, [&](int c, int k) {
                    sum[k] += mt[c];
                    squares[k] += mt[c] * mt[c];
                });
                acc[0] += sumLanes(sum);
                acc[1] += sumLanes(squares);
            }
        return acc;
    });
    return total[0] > 0 ? total[1] / total[0] : 1.0;
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
