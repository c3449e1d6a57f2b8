// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "mask_projection.hpp"

namespace cv {
namespace cacti {

namespace {

// Continuous positions are kept on this grid, so that an exposure reuses its renderings.
const double kPositionsPerCell = 16.0;

// The part of @p plane that lands on a size-sized window at (x, y); cells outside the plane are 0.
Mat cropWithZeros(const Mat& plane, Point at, Size size)
{
    Mat out = Mat::zeros(size, CV_32F);
    const Rect wanted(at, size);
    const Rect inside = wanted & Rect(Point(0, 0), plane.size());
    if (!inside.empty())
        plane(inside).copyTo(out(inside - at));
    return out;
}

}  // namespace

bool MaskGeometry::isIdentity() const
{
    return rotation == 0 && shift == Point2d(0, 0) && magnification == Point2d(1, 1);
}

namespace detail {

MaskRenderer::MaskRenderer(const Mask& design, Size sensorSize, Point origin, const MaskGeometry& geometry,
                           double edgeBlurSigma, int areaSamples)
    : design_(design), sensor_(sensorSize), origin_(origin), geometry_(geometry), blur_(edgeBlurSigma),
      samples_(areaSamples)
{
    CV_Check(design.frames(), !design.empty(), "the mask design is empty");
    CV_CheckGT(sensorSize.width, 0, "the sensor width must be positive");
    CV_CheckGT(sensorSize.height, 0, "the sensor height must be positive");
    CV_Check(edgeBlurSigma, edgeBlurSigma >= 0 && std::isfinite(edgeBlurSigma),
             "the mask edge blur sigma must be finite and >= 0");
    CV_Check(areaSamples, areaSamples >= 1 && areaSamples <= 16, "areaSamples must be 1..16");
    CV_Check(geometry.rotation, std::isfinite(geometry.rotation), "the mask rotation must be finite");
    CV_Check(geometry.shift.x, std::isfinite(geometry.shift.x) && std::isfinite(geometry.shift.y),
             "the mask shift must be finite");
    CV_Check(geometry.magnification.x,
             geometry.magnification.x > 0 && geometry.magnification.y > 0 &&
                 std::isfinite(geometry.magnification.x) && std::isfinite(geometry.magnification.y),
             "the mask magnification must be positive");
}

const Mat& MaskRenderer::at(double position)
{
    const long key = std::lround(position * kPositionsPerCell);
    auto it = cache_.find(key);
    if (it == cache_.end())
        it = cache_.emplace(key, render(key / kPositionsPerCell)).first;
    return it->second;
}

Mat MaskRenderer::render(double position) const
{
    const int T = design_.frames();
    const bool translating = design_.isShifted();
    Mat plane;
    double travel = 0;
    if (translating) {
        plane = design_.data();
        travel = position;
    } else {
        const int k = (int)std::lround(position);
        plane = design_.pattern(((k % T) + T) % T);
    }
    const double integerTravel = std::round(travel);
    if (geometry_.isIdentity() && blur_ == 0 && travel == integerTravel)
        return cropWithZeros(plane, origin_ - Point((int)integerTravel, 0), sensor_);

    /* Point-sample the binary mask on a fine grid of the sensor (nearest cell, so edges stay sharp
       to 1/areaSamples of a pixel), blur it there, then average each pixel's samples: the pixel
       integrates light over its area. The margin lets the blur see cells just outside the sensor. */
    const int q = samples_;
    const int margin = blur_ > 0 ? (int)std::ceil(3 * blur_) + 1 : 0;
    const Size fine((sensor_.width + 2 * margin) * q, (sensor_.height + 2 * margin) * q);
    const double theta = geometry_.rotation * CV_PI / 180.0;
    const double c = std::cos(theta), s = std::sin(theta);
    const Matx22d inverse = Matx22d(1 / geometry_.magnification.x, 0, 0, 1 / geometry_.magnification.y) *
                            Matx22d(c, s, -s, c);
    const Vec2d centre((sensor_.width - 1) / 2.0, (sensor_.height - 1) / 2.0);
    const double first = 0.5 / q - 0.5 - margin;  // sensor coordinate of fine sample 0
    const Vec2d offset = inverse * (Vec2d(first, first) - centre - Vec2d(geometry_.shift.x, geometry_.shift.y)) +
                         centre + Vec2d(origin_.x - travel, origin_.y);
    const Matx23d toPlane(inverse(0, 0) / q, inverse(0, 1) / q, offset[0], inverse(1, 0) / q,
                          inverse(1, 1) / q, offset[1]);
    Mat sampled;
    warpAffine(plane, sampled, toPlane, fine, INTER_NEAREST | WARP_INVERSE_MAP, BORDER_CONSTANT, Scalar(0));
    if (blur_ > 0) {
        GaussianBlur(sampled, sampled, Size(), blur_ * q, blur_ * q, BORDER_REPLICATE);
        sampled = sampled(Rect(margin * q, margin * q, sensor_.width * q, sensor_.height * q));
    }
    Mat pattern;
    resize(sampled, pattern, sensor_, 0, 0, INTER_AREA);
    return pattern;
}

Mask MaskRenderer::expose(const StageMotion& motion)
{
    const int T = design_.frames();
    std::vector<double> knots(T + 1);
    if (!motion.triggerDelays.empty())
        CV_CheckEQ((int)motion.triggerDelays.size(), T + 1, "StageMotion::triggerDelays needs T+1 delays");
    for (int k = 0; k <= T; k++) {
        const double delay = motion.triggerDelays.empty() ? 0.0 : motion.triggerDelays[k];
        CV_Check(delay, std::isfinite(delay), "stage trigger delays must be finite");
        knots[k] = k + delay;
    }
    // A stage cannot reach position k+1 before k, however late pulse k was.
    std::sort(knots.begin(), knots.end());

    std::vector<Mat> patterns(T);
    if (!motion.continuous) {
        // Position k holds from pulse k to pulse k+1; before pulse 0 the mask is still at -1.
        for (int t = 0; t < T; t++) {
            Mat sum;
            for (int k = -1; k <= T; k++) {
                const double from = k < 0 ? -HUGE_VAL : knots[k];
                const double to = k == T ? HUGE_VAL : knots[k + 1];
                const double overlap = std::min<double>(t + 1, to) - std::max<double>(t, from);
                if (overlap <= 0)
                    continue;
                if (sum.empty())
                    sum = overlap * at(k);
                else
                    scaleAdd(at(k), overlap, sum, sum);
            }
            patterns[t] = sum;
        }
        return Mask::fromPatterns(patterns);
    }

    CV_Check(design_.frames(), design_.isShifted(),
             "continuous stage motion (mask motion blur) needs a translating (shifted) mask design; an SLM "
             "switches patterns and does not move");
    CV_Check(motion.samplesPerSubframe, motion.samplesPerSubframe >= 1 && motion.samplesPerSubframe <= 64,
             "StageMotion::samplesPerSubframe must be 1..64");
    // The stage passes k - 1/2 at pulse k and moves at one cell per sub-frame in between.
    auto positionAt = [&](double time) {
        if (time <= knots[0])
            return -0.5 + (time - knots[0]);
        if (time >= knots[T])
            return T - 0.5 + (time - knots[T]);
        const int k = (int)(std::upper_bound(knots.begin(), knots.end(), time) - knots.begin()) - 1;
        const double span = knots[k + 1] - knots[k];
        return k - 0.5 + (span > 0 ? (time - knots[k]) / span : 0.0);
    };
    const int n = motion.samplesPerSubframe;
    for (int t = 0; t < T; t++) {
        Mat sum = Mat::zeros(sensor_, CV_32F);
        for (int j = 0; j < n; j++)
            sum += at(positionAt(t + (j + 0.5) / n));
        patterns[t] = sum / n;
    }
    return Mask::fromPatterns(patterns);
}

}  // namespace detail

Mask projectMask(const Mask& design, Size sensorSize, Point origin, const MaskGeometry& geometry,
                 const StageMotion& motion, double edgeBlurSigma, int areaSamples)
{
    detail::MaskRenderer renderer(design, sensorSize, origin, geometry, edgeBlurSigma, areaSamples);
    return renderer.expose(motion);
}

}  // namespace cacti
}  // namespace cv
