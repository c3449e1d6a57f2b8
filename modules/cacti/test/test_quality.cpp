// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

TEST(CactiQuality, psnr_is_the_mean_of_per_frame_values)
{
    const std::vector<Mat> ref = randomFrames(Size(20, 10), 3, 1);
    std::vector<Mat> rec(3);
    const double offsets[] = {1.0, 2.0, 4.0};  // MSE = offset²
    for (int i = 0; i < 3; i++)
        rec[i] = ref[i] + offsets[i];
    Mat perFrame;
    const double psnr = videoPSNR(ref, rec, 255.0, perFrame);
    ASSERT_EQ(perFrame.total(), 3u);
    double expectedMean = 0;
    for (int i = 0; i < 3; i++) {
        const double expected = 10 * std::log10(255.0 * 255.0 / (offsets[i] * offsets[i]));
        EXPECT_NEAR(perFrame.at<double>(i), expected, 1e-4);
        expectedMean += expected / 3;
    }
    EXPECT_NEAR(psnr, expectedMean, 1e-4);
    // The peak sets the scale: the same error on a range of 1 instead of 255.
    EXPECT_NEAR(videoPSNR(ref, rec, 1.0), expectedMean - 20 * std::log10(255.0), 1e-4);
}

TEST(CactiQuality, identical_frames_give_the_capped_psnr_and_unit_ssim)
{
    const std::vector<Mat> ref = randomFrames(Size(32, 32), 2, 4);
    EXPECT_EQ(videoPSNR(ref, ref), 100.0);
    EXPECT_NEAR(videoSSIM(ref, ref), 1.0, 1e-6);
}

TEST(CactiQuality, ssim_uses_the_peak_as_data_range)
{
    // SSIM is invariant when frames and peak scale together.
    const std::vector<Mat> ref = randomFrames(Size(40, 40), 2, 6);
    std::vector<Mat> noisy(2), ref1(2), noisy1(2);
    for (int i = 0; i < 2; i++) {
        Mat n(ref[i].size(), CV_32F);
        RNG(i).fill(n, RNG::NORMAL, 0, 80);
        noisy[i] = ref[i] + n;
        ref1[i] = ref[i] / 255.0;
        noisy1[i] = noisy[i] / 255.0;
    }
    const double ssim = videoSSIM(ref, noisy);
    EXPECT_LT(ssim, 0.95);
    EXPECT_GT(ssim, 0.1);
    EXPECT_NEAR(videoSSIM(ref1, noisy1, 1.0), ssim, 1e-4);
}

TEST(CactiQuality, mismatched_input_names_the_problem)
{
    const std::vector<Mat> a = randomFrames(Size(8, 8), 2, 1);
    EXPECT_TRUE(throwsWith([&] { videoPSNR(a, randomFrames(Size(8, 8), 3, 1)); }, "as many frames"));
    EXPECT_TRUE(throwsWith([&] { videoPSNR(a, randomFrames(Size(9, 8), 2, 1)); }, "reference's size"));
    EXPECT_TRUE(throwsWith([&] { videoSSIM(a, a, 0.0); }, "peak"));
    EXPECT_TRUE(throwsWith([&] { videoPSNR(std::vector<Mat>(), std::vector<Mat>()); }, "no frames"));
}

}  // namespace
}  // namespace opencv_test
