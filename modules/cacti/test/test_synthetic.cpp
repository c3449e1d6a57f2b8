// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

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

}  // namespace
}  // namespace opencv_test
