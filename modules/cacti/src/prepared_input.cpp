// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <cstring>

#include "kernels.hpp"
#include "prepared_input.hpp"
#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

int excludeHotPixels(const Mat& coded, const Mask& mask, const Mat& open, Mat& codedOut, Mask& maskOut,
                     Mat& padded)
{
    codedOut = coded;
    maskOut = mask;
    const int T = mask.frames(), rows = coded.rows, cols = coded.cols;
    /* The still-scene value of each pixel (float is plenty to compare factors of 16), −1 where
       never open, with a border of −1 all round: the border counts as never open, and the
       neighbour pass then reads the rows in place. */
    padded.create(rows + 2, cols + 2, CV_32F);
    padded.row(0).setTo(-1.f);
    padded.row(rows + 1).setTo(-1.f);
    forEachStripe(rows, [&](int, const Range& rr) {
        std::vector<float> y(cols);
        for (int r = rr.start; r < rr.end; r++) {
            const float* o = open.ptr<float>(r);
            const float* yr = coded.ptr<float>(r);
            if (coded.depth() == CV_64F) {
                coded.row(r).convertTo(Mat(1, cols, CV_32F, y.data()), CV_32F);
                yr = y.data();
            }
            float* s = padded.ptr<float>(r + 1);
            s[0] = s[cols + 1] = -1.f;
            for (int c = 0; c < cols; c++)
                s[c + 1] = o[c] > 0 ? std::abs(yr[c]) / o[c] : -1.f;
        }
    });
    const Mat still = padded(Rect(1, 1, cols, rows));
    /* Candidates: far above the largest of the 8 neighbours, of which at least one is open. One
       pass, of row maxima that vectorise; most frames have none, and then no percentile. */
    std::vector<std::vector<Point>> found(stripeCount(rows, kStripeRows));
    forEachStripe(rows, [&](int stripe, const Range& rr) {
        std::vector<float> neighbours(cols);
        for (int r = rr.start; r < rr.end; r++) {
            const float* u = padded.ptr<float>(r);
            const float* m0 = padded.ptr<float>(r + 1);
            const float* d = padded.ptr<float>(r + 2);
            for (int c = 0; c < cols; c++)
                neighbours[c] = std::max(std::max(std::max(u[c], u[c + 1]), std::max(u[c + 2], m0[c])),
                                         std::max(std::max(m0[c + 2], d[c]), std::max(d[c + 1], d[c + 2])));
            const float* s = m0 + 1;
            for (int c = 0; c < cols; c++)
                if (s[c] > 0 && neighbours[c] >= 0 && s[c] > neighbours[c] * kHotPixelFactor)
                    found[stripe].push_back(Point(c, r));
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

MaskSums maskSums(const Mask& mask)
{
    const MaskRows m(mask);
    const int T = mask.frames();
    const Size size = mask.size();
    MaskSums sums;
    sums.open.create(size, CV_32F);
    sums.squares.create(size, CV_32F);
    // Transmissions are in 0..1 and T is small: float sums are exact for a binary mask, and vectorise.
    const Vec2d total = sumOverStripes<2>(size.height, [&](const Range& rr) {
        Vec2d acc;
        for (int r = rr.start; r < rr.end; r++) {
            float* open = sums.open.ptr<float>(r);
            float* squares = sums.squares.ptr<float>(r);
            std::fill(open, open + size.width, 0.f);
            std::fill(squares, squares + size.width, 0.f);
            for (int t = 0; t < T; t++) {
                const float* mt = m.row(t, r);
                for (int c = 0; c < size.width; c++) {
                    open[c] += mt[c];
                    squares[c] += mt[c] * mt[c];
                }
            }
            float sum[8] = {0, 0, 0, 0, 0, 0, 0, 0}, sumSquares[8] = {0, 0, 0, 0, 0, 0, 0, 0};
            forEachInLanes(size.width, [&](int c, int k) {
                sum[k] += open[c];
                sumSquares[k] += squares[c];
            });
            acc[0] += sumLanes(sum);
            acc[1] += sumLanes(sumSquares);
        }
        return acc;
    });
    sums.gain = total[0] > 0 ? total[1] / total[0] : 1.0;
    // A binary mask has Σ M² = Σ M: one image then serves as both, which a solver keeps (8 MB at 1080p).
    if (norm(sums.open, sums.squares, NORM_INF) == 0)
        sums.squares = sums.open;
    return sums;
}

namespace {

/* A 64-bit digest of a Mat's bytes, row by row. Each row runs four interleaved lanes (so that the
   multiplies do not wait on each other) over 16-byte blocks: lane ← fold(a·b) with a = word₀ ⊕ lane
   and b = word₁ ⊕ P₁, fold xor-ing the high and the low half of the 128-bit product. That is one
   multiply per 16 bytes, and each lane's state goes through its multiply, so the order of the
   blocks counts. A zero factor would forget the lane's past: a is 0 only where word₀ equals the
   lane's state (a 2⁻⁶⁴ chance), b only where word₁ equals P₁, which no transmission's bytes do. The
   lanes, the row's tail bytes and the rows are then folded in order. Rows are hashed in stripes,
   in parallel, and the stripes combined in order, so the digest does not depend on the threads. */
const uint64 kPrime1 = 0x9E3779B185EBCA87ULL, kPrime2 = 0xC2B2AE3D27D4EB4FULL;

inline uint64 rotl(uint64 v, int k)
{
    return (v << k) | (v >> (64 - k));
}

inline uint64 hashRound(uint64 acc, uint64 word)
{
    return rotl(acc + word * kPrime2, 31) * kPrime1;
}

inline uint64 foldedProduct(uint64 a, uint64 b)
{
    const unsigned __int128 p = (unsigned __int128)a * b;
    return (uint64)p ^ (uint64)(p >> 64);
}

uint64 hashRow(const uchar* p, size_t bytes, uint64 seed)
{
    uint64 lane[4] = {seed + kPrime1, seed + kPrime2, seed ^ kPrime1, seed - kPrime2};
    size_t i = 0;
    for (; i + 64 <= bytes; i += 64)
        for (int k = 0; k < 4; k++) {
            uint64 w[2];
            std::memcpy(w, p + i + 16 * k, 16);
            lane[k] = foldedProduct(w[0] ^ lane[k], w[1] ^ kPrime1);
        }
    uint64 h = hashRound(hashRound(hashRound(hashRound(seed, lane[0]), lane[1]), lane[2]), lane[3]);
    for (; i < bytes; i++)
        h = hashRound(h, p[i]);
    return hashRound(h, bytes);
}

uint64 contentDigest(const Mat& data)
{
    const size_t rowBytes = data.cols * data.elemSize();
    std::vector<uint64> stripes(stripeCount(data.rows, kStripeRows));
    forEachStripe(data.rows, [&](int stripe, const Range& rows) {
        uint64 h = (uint64)stripe;
        for (int r = rows.start; r < rows.end; r++)
            h = hashRound(h, hashRow(data.ptr(r), rowBytes, (uint64)r));
        stripes[stripe] = h;
    });
    uint64 digest = hashRound((uint64)data.rows, (uint64)data.cols * 131 + (uint64)data.type());
    for (uint64 h : stripes)
        digest = hashRound(digest, h);
    return digest;
}

}  // namespace

bool MaskMemo::holds(const Mask& mask)
{
    const uint64 digest = contentDigest(mask.data());
    const bool same = remembered_ && digest_ == digest && frames_ == mask.frames() && shifted_ == mask.isShifted();
    remembered_ = true;
    digest_ = digest;
    frames_ = mask.frames();
    shifted_ = mask.isShifted();
    return same;
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
