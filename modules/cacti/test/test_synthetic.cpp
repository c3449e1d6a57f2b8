// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

// Per-pixel median over the frames: the static background wherever the moving objects cover a pixel
// for less than half of the frames.
Mat medianOf(const std::vector<Mat>& frames)
{
    Mat out(frames[0].size(), CV_32F);
    std::vector<float> v(frames.size());
    for (int y = 0; y < out.rows; y++)
        for (int x = 0; x < out.cols; x++) {
            for (size_t t = 0; t < frames.size(); t++)
                v[t] = frames[t].at<float>(y, x);
            std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
            out.at<float>(y, x) = v[v.size() / 2];
        }
    return out;
}

struct Blob
{
    Point2d centre;
    RotatedRect box;
    double area;  // of the filled outline
    Mat mask;     // the filled outline, whole frame
};

// The filled outlines of the connected regions of @p mask that do not touch the frame's border.
std::vector<Blob> blobsOf(const Mat& mask, double minArea)
{
    Mat closed;
    morphologyEx(mask, closed, MORPH_CLOSE, getStructuringElement(MORPH_ELLIPSE, Size(5, 5)));
    std::vector<std::vector<Point>> contours;
    findContours(closed, contours, RETR_EXTERNAL, CHAIN_APPROX_NONE);
    std::vector<Blob> blobs;
    const Rect inner(1, 1, mask.cols - 2, mask.rows - 2);
    for (size_t i = 0; i < contours.size(); i++) {
        const Rect bound = boundingRect(contours[i]);
        if ((bound & inner) != bound)
            continue;
        Blob b;
        b.mask = Mat::zeros(mask.size(), CV_8U);
        drawContours(b.mask, contours, (int)i, Scalar(255), FILLED);
        const Moments m = moments(b.mask, true);
        if (m.m00 < minArea)
            continue;
        b.area = m.m00;
        b.centre = Point2d(m.m10 / m.m00, m.m01 / m.m00);
        b.box = minAreaRect(contours[i]);
        blobs.push_back(b);
    }
    return blobs;
}

// Where @p frame differs from @p background by more than @p level grey levels, as an 8-bit mask.
Mat differsFrom(const Mat& frame, const Mat& background, double level)
{
    Mat diff = abs(frame - background), mask;
    threshold(diff, mask, level, 255, THRESH_BINARY);
    mask.convertTo(mask, CV_8U);
    return mask;
}

// Where @p frame is brighter than @p level, as an 8-bit mask.
Mat brighterThan(const Mat& frame, double level)
{
    Mat mask;
    threshold(frame, mask, level, 255, THRESH_BINARY);
    mask.convertTo(mask, CV_8U);
    return mask;
}

// Vertical displacement of every ball seen whole in both frames, each matched within its lane.
std::vector<double> ballFalls(const Mat& from, const Mat& to, const Mat& background)
{
    std::vector<double> falls;
    const std::vector<Blob> a = blobsOf(differsFrom(from, background, 15), 40),
                            b = blobsOf(differsFrom(to, background, 15), 40);
    for (const Blob& p : a)
        for (const Blob& q : b)
            if (std::abs(q.centre.x - p.centre.x) < 3 && q.centre.y > p.centre.y)
                falls.push_back(q.centre.y - p.centre.y);
    return falls;
}

// Sum of squared horizontal and vertical Sobel derivatives of @p frame inside @p mask.
Point2d gradientEnergy(const Mat& frame, const Mat& mask)
{
    Mat gx, gy;
    Sobel(frame, gx, CV_32F, 1, 0);
    Sobel(frame, gy, CV_32F, 0, 1);
    Mat m;
    mask.convertTo(m, CV_32F, 1.0 / 255);
    return Point2d(gx.mul(gx).dot(m), gy.mul(gy).dot(m));
}

// Direction of a rotated rectangle's long side, degrees in [0, 180).
double longSideAngle(const RotatedRect& r)
{
    Point2f p[4];
    r.points(p);
    const Point2f a = p[1] - p[0], b = p[2] - p[1];
    const Point2f l = norm(a) > norm(b) ? a : b;
    double angle = std::atan2(l.y, l.x) * 180 / CV_PI;
    while (angle < 0)
        angle += 180;
    while (angle >= 180)
        angle -= 180;
    return angle;
}

double angleChange(double from, double to)
{
    double d = to - from;
    while (d >= 90)
        d -= 180;
    while (d < -90)
        d += 180;
    return d;
}

typedef void (*SceneFunction)(Size, int, int, double, uint64, OutputArrayOfArrays);

struct NamedScene
{
    const char* name;
    SceneFunction render;
};

const NamedScene kNewScenes[] = {{"falling_balls", renderFallingBallsScene},
                                 {"thrown_cards", renderThrownCardsScene}};

TEST(CactiSynthetic, the_card_moves_the_requested_pixels_per_exposure)
{
    const int T = 10;
    for (double motion : {6.0, 15.0}) {
        std::vector<Mat> frames;
        renderPlayingCardScene(Size(256, 192), T + 1, T, motion, 1, frames);
        ASSERT_EQ(frames.size(), (size_t)T + 1);
        // The background is static and the card moves: phase correlation of the difference of
        // the frames' card region finds the shift between the first and the T-th frame.
        const Rect card(70, 40, 116, 112);
        const Point2d shift = phaseCorrelate(frames[0](card), frames[T](card));
        EXPECT_NEAR(shift.x, motion, 1.0) << "motion " << motion;
        EXPECT_NEAR(shift.y, 0.0, 0.5);
        double lo, hi;
        minMaxLoc(frames[0], &lo, &hi);
        EXPECT_GE(lo, 0.0);
        EXPECT_LE(hi, 255.0);
    }
    std::vector<Mat> still;
    renderPlayingCardScene(Size(64, 64), 3, 3, 0.0, 1, still);
    EXPECT_EQ(norm(still[0], still[2], NORM_INF), 0.0);
    EXPECT_TRUE(
        throwsWith([&] { renderPlayingCardScene(Size(16, 64), 3, 3, 1.0, 1, still); }, "32 pixels wide"));
    EXPECT_TRUE(
        throwsWith([&] { renderPlayingCardScene(Size(64, 64), 3, 3, -1.0, 1, still); }, "pixelsPerExposure"));
}

TEST(CactiSynthetic, falling_balls_fall_the_requested_pixels_per_exposure)
{
    const int T = 10;
    // Enough frames that every pixel sees the background in most of them (the slowest ball covers
    // a pixel for about 4·radius / speed frames), so that the median is the background.
    const struct
    {
        double motion;
        int frames;
        uint64 seed;
    } cases[] = {{60, 50, 1}, {60, 50, 2}, {60, 50, 3}, {30, 70, 1}};
    for (const auto& c : cases) {
        std::vector<Mat> frames;
        renderFallingBallsScene(Size(256, 256), c.frames, T, c.motion, c.seed, frames);
        ASSERT_EQ(frames.size(), (size_t)c.frames);
        const std::vector<double> falls = ballFalls(frames[0], frames[T], medianOf(frames));
        ASSERT_GE(falls.size(), (size_t)2) << "motion " << c.motion << " seed " << c.seed;
        const double fastest = *std::max_element(falls.begin(), falls.end());
        EXPECT_NEAR(fastest, c.motion, 0.03 * c.motion) << "motion " << c.motion << " seed " << c.seed;
        // The others are slower, but not much: at least 0.6 of the fastest.
        for (double f : falls)
            EXPECT_GE(f, 0.55 * c.motion) << "motion " << c.motion << " seed " << c.seed;
    }
}

TEST(CactiSynthetic, falling_balls_are_blurred_along_their_motion_only)
{
    const int T = 10;
    std::vector<Mat> moving, still;
    renderFallingBallsScene(Size(256, 256), 60, T, 60.0, 4, moving);
    renderFallingBallsScene(Size(256, 256), 1, T, 0.0, 4, still);
    // A static scene's frame 0 is the moving one's at the same time, without the motion blur; the
    // measure covers both frames' balls and their edges, and little of the static background.
    const Mat background = medianOf(moving);
    Mat balls = Mat::zeros(moving[0].size(), CV_8U);
    for (const Mat& frame : {moving[0], still[0]})
        for (const Blob& b : blobsOf(differsFrom(frame, background, 15), 40))
            balls |= b.mask;
    dilate(balls, balls, getStructuringElement(MORPH_ELLIPSE, Size(5, 5)));
    ASSERT_GT(countNonZero(balls), 2000);
    const Point2d blurred = gradientEnergy(moving[0] - background, balls),
                  sharp = gradientEnergy(still[0] - background, balls);
    // Within a frame a ball moves 6 px down: the frame integrates that, so vertical detail is lost
    // while horizontal detail is nearly as sharp as in the still frame.
    // Measured over seeds 1..8: vertical energy falls to 0.48-0.59 of the still frame's, horizontal
    // only to 0.74-0.87. A frame without sub-frames would keep both; an isotropic blur would lose both.
    EXPECT_LT(blurred.y, 0.7 * sharp.y);
    EXPECT_GT(blurred.x, 0.7 * sharp.x);
    EXPECT_LT(blurred.y / blurred.x, 0.8 * sharp.y / sharp.x);
}

TEST(CactiSynthetic, thrown_cards_fly_apart_spinning_slowing_and_stay_inside)
{
    const int T = 10, exposures = 10;
    for (uint64 seed : {5, 1, 2}) {
        std::vector<Mat> frames;
        renderThrownCardsScene(Size(256, 256), exposures * T + 1, T, 30.0, seed, frames);
        // Cards are paper-white (above 175); the background never reaches that. Drag brings them to
        // rest inside the frame, so no card ever reaches its border.
        const Rect inside(3, 3, 256 - 6, 256 - 6);
        for (size_t i = 0; i < frames.size(); i++) {
            Mat border = brighterThan(frames[i], 175);
            border(inside).setTo(0);
            EXPECT_EQ(countNonZero(border), 0)
                << "seed " << seed << ": a card reaches the border in frame " << i;
        }
        // The deck flies apart: its bright area spreads out from the centre.
        const auto spread = [](const Mat& frame) {
            const Moments m = moments(brighterThan(frame, 175), true);
            return std::sqrt((m.mu20 + m.mu02) / m.m00);
        };
        EXPECT_GT(spread(frames[4 * T]), 1.5 * spread(frames[0])) << "seed " << seed;

        // Once apart (from exposure 3 on), single cards are rectangles. Matched between exposures they
        // turn, and they move less and less.
        const int first = 3, last = 6;
        std::vector<std::vector<Blob>> single(last + 1);
        for (int e = first; e <= last; e++)
            for (const Blob& b : blobsOf(brighterThan(frames[e * T], 175), 500))
                if (b.area > 0.93 * b.box.size.area())
                    single[e].push_back(b);
        int matched = 0;
        double largestTurn = 0;
        std::vector<double> largestMove(last + 1, 0.0);
        for (int e = first; e < last; e++)
            for (const Blob& p : single[e])
                for (const Blob& q : single[e + 1])
                    if (norm(q.centre - p.centre) < 15 && std::abs(q.area - p.area) < 0.1 * p.area) {
                        matched++;
                        const double turn = angleChange(longSideAngle(p.box), longSideAngle(q.box));
                        largestTurn = std::max(largestTurn, std::abs(turn));
                        largestMove[e] = std::max(largestMove[e], norm(q.centre - p.centre));
                    }
        EXPECT_GE(matched, 2) << "seed " << seed;
        EXPECT_GT(largestTurn, 3.0) << "seed " << seed;
        EXPECT_GT(largestMove[first], 1.5 * largestMove[last - 1]) << "seed " << seed;
    }
}

TEST(CactiSynthetic, new_scenes_are_reproducible_in_range_and_still_at_zero_motion)
{
    for (const NamedScene& s : kNewScenes) {
        std::vector<Mat> a, b, c, still;
        s.render(Size(128, 128), 12, 6, 20.0, 7, a);
        s.render(Size(128, 128), 12, 6, 20.0, 7, b);
        s.render(Size(128, 128), 12, 6, 20.0, 8, c);
        s.render(Size(128, 128), 12, 6, 0.0, 7, still);
        ASSERT_EQ(a.size(), (size_t)12) << s.name;
        for (size_t i = 0; i < a.size(); i++) {
            ASSERT_EQ(a[i].type(), CV_32FC1) << s.name;
            ASSERT_EQ(a[i].size(), Size(128, 128)) << s.name;
            double lo, hi;
            minMaxLoc(a[i], &lo, &hi);
            EXPECT_GE(lo, 0.0) << s.name;
            EXPECT_LE(hi, 255.0) << s.name;
            EXPECT_GT(hi - lo, 100.0) << s.name;
            EXPECT_EQ(norm(a[i], b[i], NORM_INF), 0.0) << s.name << " frame " << i;
            EXPECT_GT(norm(a[i], c[i], NORM_L1) / a[i].total(), 5.0) << s.name << " frame " << i;
            EXPECT_EQ(norm(still[i], still[0], NORM_INF), 0.0) << s.name << " frame " << i;
        }
        // ...and with motion, the frames are not all the same.
        EXPECT_GT(norm(a[6], a[0], NORM_L1) / a[0].total(), 2.0) << s.name;
    }
}

TEST(CactiSynthetic, new_scenes_reject_bad_arguments)
{
    const double nan = std::numeric_limits<double>::quiet_NaN(),
                 inf = std::numeric_limits<double>::infinity();
    for (const NamedScene& s : kNewScenes) {
        std::vector<Mat> f;
        EXPECT_TRUE(throwsWith([&] { s.render(Size(31, 64), 3, 3, 1.0, 1, f); }, "32 pixels wide")) << s.name;
        EXPECT_TRUE(throwsWith([&] { s.render(Size(64, 20), 3, 3, 1.0, 1, f); }, "32 pixels high")) << s.name;
        EXPECT_TRUE(throwsWith([&] { s.render(Size(64, 64), 0, 3, 1.0, 1, f); }, "frameCount")) << s.name;
        EXPECT_TRUE(throwsWith([&] { s.render(Size(64, 64), 3, 0, 1.0, 1, f); }, "framesPerExposure"))
            << s.name;
        for (double bad : {-1.0, nan, inf})
            EXPECT_TRUE(throwsWith([&] { s.render(Size(64, 64), 3, 3, bad, 1, f); }, "pixelsPerExposure"))
                << s.name << " " << bad;
        Mat single;
        EXPECT_TRUE(throwsWith([&] { s.render(Size(64, 64), 3, 3, 1.0, 1, single); }, "std::vector<cv::Mat>"))
            << s.name;
        // The smallest frame works.
        EXPECT_NO_THROW(s.render(Size(32, 32), 2, 1, 5.0, 1, f)) << s.name;
    }
}

TEST(CactiSynthetic, renderSyntheticScene_dispatches_every_listed_name)
{
    const std::vector<String> names = syntheticSceneNames();
    const std::vector<String> expected = {"playing_card", "falling_balls", "thrown_cards", "static"};
    EXPECT_EQ(names, expected);
    for (const String& name : names) {
        std::vector<Mat> byName, direct;
        renderSyntheticScene(name, Size(64, 48), 4, 2, 8.0, 3, byName);
        if (name == "playing_card")
            renderPlayingCardScene(Size(64, 48), 4, 2, 8.0, 3, direct);
        else if (name == "falling_balls")
            renderFallingBallsScene(Size(64, 48), 4, 2, 8.0, 3, direct);
        else if (name == "thrown_cards")
            renderThrownCardsScene(Size(64, 48), 4, 2, 8.0, 3, direct);
        else if (name == "static")
            renderPlayingCardScene(Size(64, 48), 4, 2, 0.0, 3, direct);
        else
            ADD_FAILURE() << "no direct renderer known for " << name;
        ASSERT_EQ(byName.size(), direct.size()) << name;
        for (size_t i = 0; i < direct.size(); i++)
            EXPECT_EQ(norm(byName[i], direct[i], NORM_INF), 0.0) << name << " frame " << i;
    }
    std::vector<Mat> f;
    for (const String& name : names)
        EXPECT_TRUE(
            throwsWith([&] { renderSyntheticScene("juggling", Size(64, 64), 2, 2, 1.0, 1, f); }, name));
    EXPECT_TRUE(
        throwsWith([&] { renderSyntheticScene("juggling", Size(64, 64), 2, 2, 1.0, 1, f); }, "juggling"));
}

}  // namespace
}  // namespace opencv_test
