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
    // The still-scene value of each pixel, in double whatever the coded depth; −1 where never open.
    Mat still(coded.size(), CV_64F);
    forEachStripe(rows, [&](int, const Range& rr) {
        for (int r = rr.start; r < rr.end; r++) {
            double* s = still.ptr<double>(r);
            for (int c = 0; c < cols; c++) {
                double open = 0;
                for (int t = 0; t < T; t++)
                    open += m.row(t, r)[c];
                const double y = coded.depth() == CV_64F ? coded.ptr<double>(r)[c] : coded.ptr<float>(r)[c];
                s[c] = open > 0 ? std::abs(y) / open : -1.0;
            }
        }
    });
    // Candidates: far above every sampled neighbour. Most frames have none, and then no percentile.
    std::vector<std::vector<Point>> perStripe(stripeCount(rows, kStripeRows));
    forEachStripe(rows, [&](int stripe, const Range& rr) {
        for (int r = rr.start; r < rr.end; r++) {
            const double* s = still.ptr<double>(r);
            for (int c = 0; c < cols; c++) {
                if (s[c] <= 0)
                    continue;
                double neighbours = -1;
                for (int nr = std::max(r - 1, 0); nr <= std::min(r + 1, rows - 1); nr++) {
                    const double* n = still.ptr<double>(nr);
                    for (int nc = std::max(c - 1, 0); nc <= std::min(c + 1, cols - 1); nc++)
                        if (nr != r || nc != c)
                            neighbours = std::max(neighbours, n[nc]);
                }
                if (neighbours >= 0 && s[c] > kHotPixelFactor * neighbours)
                    perStripe[stripe].push_back(Point(c, r));
            }
        }
    });
    std::vector<Point> candidates;
    for (const std::vector<Point>& found : perStripe)
        candidates.insert(candidates.end(), found.begin(), found.end());
    if (candidates.empty())
        return 0;
    std::vector<double> values;
    values.reserve(still.total());
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++)
            if (still.at<double>(r, c) >= 0)
                values.push_back(still.at<double>(r, c));
    const size_t k = (size_t)(0.99 * (double)(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    const double bright = values[k];
    // A frame that is dark almost everywhere has no bright end to compare with: nothing is hot.
    if (!(bright > 0))
        return 0;
    std::vector<Point> hot;
    for (const Point& p : candidates)
        if (still.at<double>(p) > kHotPixelFactor * bright)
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
    double sum = 0, squares = 0;
    for (int t = 0; t < mask.frames(); t++) {
        const Mat p = mask.pattern(t);
        sum += cv::sum(p)[0];
        squares += p.dot(p);
    }
    return sum > 0 ? squares / sum : 1.0;
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
