// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

TEST(CactiSensing, adjoint_identity_for_every_mask_kind_and_odd_sizes)
{
    const Size sizes[] = {Size(1, 1), Size(7, 5), Size(33, 17), Size(129, 65)};
    for (Size size : sizes)
        for (int T : {1, 3, 8}) {
            for (const auto& kind : allMaskKinds(size, T)) {
                const std::vector<Mat> x = randomFrames(size, T, 1 + T);
                Mat y(size, CV_32F);
                RNG(7).fill(y, RNG::UNIFORM, -100, 100);
                Mat phiX;
                std::vector<Mat> phiTy;
                sense(x, kind.second, phiX);
                senseAdjoint(y, kind.second, phiTy);
                const double lhs = phiX.dot(y), rhs = dot(x, phiTy);
                EXPECT_LE(std::fabs(lhs - rhs), 1e-5 * std::max(std::fabs(lhs), 1.0))
                    << kind.first << " " << size << " T=" << T << ": " << lhs << " vs " << rhs;
            }
        }
}

TEST(CactiSensing, forward_is_the_mask_weighted_sum)
{
    for (const auto& kind : allMaskKinds(Size(19, 11), 6)) {
        const std::vector<Mat> x = randomFrames(Size(19, 11), 6, 3);
        Mat expected = Mat::zeros(Size(19, 11), CV_64F);
        for (int t = 0; t < 6; t++) {
            Mat m, f;
            kind.second.pattern(t).convertTo(m, CV_64F);
            x[t].convertTo(f, CV_64F);
            expected += m.mul(f);
        }
        Mat y;
        sense(x, kind.second, y);
        ASSERT_EQ(y.type(), CV_32FC1);
        Mat y64;
        y.convertTo(y64, CV_64F);
        EXPECT_LE(norm(y64, expected, NORM_INF), 1e-3) << kind.first;
    }
}

TEST(CactiSensing, float64_input_gives_float64_output)
{
    const Mask m = Mask::shiftedNormalized(Size(9, 7), 4, 2, 1);
    const std::vector<Mat> x = randomFrames(Size(9, 7), 4, 5, CV_64F);
    Mat y;
    sense(x, m, y);
    EXPECT_EQ(y.type(), CV_64FC1);
    std::vector<Mat> back;
    senseAdjoint(y, m, back);
    ASSERT_EQ(back.size(), 4u);
    EXPECT_EQ(back[0].type(), CV_64FC1);
}

TEST(CactiSensing, gram_diagonal_and_normalized_adjoint)
{
    for (const auto& kind : allMaskKinds(Size(23, 13), 5)) {
        const Mask& m = kind.second;
        Mat diag;
        sensingGramDiagonal(m, diag);
        Mat expected = Mat::zeros(m.size(), CV_32F);
        for (int t = 0; t < 5; t++)
            expected += m.pattern(t).mul(m.pattern(t));
        EXPECT_LE(norm(diag, expected, NORM_INF), 1e-6) << kind.first;

        // Φ Φᵀ (ΦΦᵀ)⁻¹ y = y wherever some sub-frame is open.
        Mat y(m.size(), CV_32F);
        RNG(3).fill(y, RNG::UNIFORM, 0, 1000);
        std::vector<Mat> x;
        normalizedAdjoint(y, m, x);
        Mat back;
        sense(x, m, back);
        Mat open = diag > 0;
        Mat err;
        absdiff(back, y, err);
        double worst;
        minMaxLoc(err, nullptr, &worst, nullptr, nullptr, open);
        EXPECT_LE(worst, 1e-3) << kind.first;
    }
    // Pixels that are never open get 0, not NaN.
    const Mask shut = Mask::fromPatterns(std::vector<Mat>(3, Mat::zeros(5, 5, CV_32F)));
    std::vector<Mat> x;
    normalizedAdjoint(Mat(5, 5, CV_32F, Scalar(10)), shut, x);
    EXPECT_TRUE(allFinite(x));
    EXPECT_EQ(norm(x[0], NORM_INF), 0.0);
}

/* The operators read and write the caller's frames in place, so an output that is one of the
   inputs must still give what a fresh output gets. */
TEST(CactiSensing, outputs_sharing_memory_with_the_input_give_the_same_result)
{
    const Mask m = Mask::shiftedNormalized(Size(21, 13), 5, 2, 4);
    std::vector<Mat> x = randomFrames(Size(21, 13), 5, 8);
    Mat expected;
    sense(x, m, expected);
    const Mat written = x[2];  // the same pixels as x[2]
    sense(x, m, written);
    EXPECT_EQ(norm(written, expected, NORM_INF), 0.0);

    Mat y(m.size(), CV_32F);
    RNG(11).fill(y, RNG::UNIFORM, -5, 5);
    for (bool normalized : {false, true}) {
        std::vector<Mat> fresh, shared = {Mat(), y.clone(), Mat(), Mat(), Mat()};
        const Mat coded = shared[1];  // the coded image is what frame 1 will be written into
        normalized ? normalizedAdjoint(y, m, fresh) : senseAdjoint(y, m, fresh);
        normalized ? normalizedAdjoint(coded, m, shared) : senseAdjoint(coded, m, shared);
        ASSERT_EQ(shared.size(), 5u);
        for (int t = 0; t < 5; t++)
            EXPECT_EQ(norm(shared[t], fresh[t], NORM_INF), 0.0) << "frame " << t << (normalized ? ", normalised" : "");
    }
}

TEST(CactiSensing, bad_input_names_the_problem)
{
    const Mask m = Mask::shiftedNormalized(Size(16, 12), 4, 2, 1);
    const std::vector<Mat> x = randomFrames(Size(16, 12), 4, 1);
    std::vector<Mat> out;
    Mat y;
    EXPECT_TRUE(throwsWith([&] { sense(randomFrames(Size(15, 12), 4, 1), m, y); }, "mask's size"));
    EXPECT_TRUE(throwsWith([&] { sense(randomFrames(Size(16, 12), 3, 1), m, y); }, "equal the mask's T"));
    EXPECT_TRUE(throwsWith([&] { sense(randomFrames(Size(16, 12), 4, 1, CV_8U), m, y); }, "CV_32FC1"));
    EXPECT_TRUE(throwsWith([&] { sense(x, Mask(), y); }, "mask is empty"));
    std::vector<Mat> mixed = x;
    mixed[3].convertTo(mixed[3], CV_64F);
    EXPECT_TRUE(throwsWith([&] { sense(mixed, m, y); }, "same depth"));
    EXPECT_TRUE(throwsWith([&] { senseAdjoint(Mat(12, 15, CV_32F, Scalar(0)), m, out); }, "mask's size"));
    EXPECT_TRUE(throwsWith([&] { senseAdjoint(Mat(12, 16, CV_8U, Scalar(0)), m, out); }, "CV_32FC1"));
    EXPECT_TRUE(
        throwsWith([&] { senseAdjoint(Mat(12, 16, CV_32FC3, Scalar(0)), m, out); }, "single-channel"));
    EXPECT_TRUE(throwsWith([&] { senseAdjoint(Mat(), m, out); }, "coded image is empty"));
    Mat bad(12, 16, CV_32F, Scalar(1));
    bad.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(throwsWith([&] { senseAdjoint(bad, m, out); }, "NaN or Inf"));
    bad.at<float>(3, 4) = std::numeric_limits<float>::infinity();
    EXPECT_TRUE(throwsWith([&] { normalizedAdjoint(bad, m, out); }, "NaN or Inf"));
}

}  // namespace
}  // namespace opencv_test
