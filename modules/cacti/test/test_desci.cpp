// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// DeSCI at its defaults. The property suites (test_solvers.cpp, the stability suite) run it short
// (kShortDeSCI); here the full solve must earn its cost over the GAP-TV it starts from.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

double psnrOf(const std::string& name, double motion)
{
    std::vector<Mat> truth, x;
    renderPlayingCardScene(Size(64, 64), 8, 8, motion, 5, truth);
    const Mask mask = Mask::shiftedNormalized(Size(64, 64), 8, 3, 2);
    Mat coded;
    sense(truth, mask, coded);
    Solver::create(name)->reconstruct(coded, mask, x);
    return videoPSNR(truth, x);
}

/* Measured: still card 37.1 dB against GAP-TV's 31.9; moving card (8 px per frame) 31.9 dB against
   28.6. The groups of similar patches are what GAP-TV lacks: with the shrinkage off (any σ far
   below the noise) the result would be GAP-TV's projection, no better. */
TEST(CactiDeSCI, defaults_beat_the_gaptv_they_start_from)
{
    for (double motion : {0.0, 8.0}) {
        const double desci = psnrOf("desci", motion), gaptv = psnrOf("gaptv", motion);
        std::cout << "motion " << motion << ": desci " << desci << " dB, gaptv " << gaptv << " dB" << std::endl;
        EXPECT_GE(desci - gaptv, motion == 0 ? 3.0 : 2.0) << "motion " << motion;
    }
}

TEST(CactiDeSCI, bad_parameters_name_the_key)
{
    const Ptr<Solver> s = Solver::create("desci");
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "patch_size=1"); }, "patch_size"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "patch_size=4,patch_step=5"); }, "patch_step"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "group_size=1"); }, "group_size"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "search_radius=0"); }, "search_radius"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "match_period=0"); }, "match_period"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "sigma_end=0.5"); }, "sigma_end"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "sigma_decay=1.5"); }, "sigma_decay"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*s, "tv_iterations=-1"); }, "tv_iterations"));
}

/* At a σ far below the data's, the shrinkage keeps every direction a group has, so each pixel's
   mean over the patches that cover it is the projection's value, which fits the measurement
   (plain GAP projects onto Φx = y exactly). A patch or group miscounted in the aggregation breaks
   the fit. Images smaller than a patch, with fewer patches in the window than a group holds,
   shrink the patch and the group rather than fail. */
TEST(CactiDeSCI, at_a_vanishing_sigma_the_groups_give_back_the_projection)
{
    for (const Size size : {Size(5, 3), Size(40, 33)}) {
        std::vector<Mat> truth(4), x;
        for (Mat& f : truth) {
            f.create(size, CV_32F);
            randu(f, 0, 255);
        }
        const Mask mask = Mask::shiftedNormalized(size, 4, 2, 1);
        Mat coded;
        sense(truth, mask, coded);
        const Ptr<Solver> s = Solver::create("desci");
        setSolverParameters(*s, "tv_iterations=2,sigma_start=1e-7,sigma_end=1e-7,accelerated=0,match_period=2,"
                                "stop.max_iterations=4");
        s->reconstruct(coded, mask, x);
        ASSERT_EQ((int)x.size(), 4);
        EXPECT_TRUE(allFinite(x));
        Mat again;
        sense(x, mask, again);
        EXPECT_LT(cv::norm(again, coded, NORM_L2) / cv::norm(coded, NORM_L2), 1e-4) << size;
    }
}

}  // namespace
}  // namespace opencv_test
