// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <cstdio>

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

FISTASolver::Params framewise()
{
    FISTASolver::Params p;
    p.dctMode = FISTASolver::DCT_FRAMEWISE;
    return p;
}

TEST(CactiFISTA, recovers_a_static_scene)
{
    // Still content is one time-DCT coefficient per spatial frequency, and the still-scene start
    // already fits it, so the prior only has to keep it.
    for (const Mask& mask :
         {Mask::shiftedNormalized(Size(96, 80), 10, 4, 1), Mask::slmNormalized(Size(96, 80), 10, 4, 2),
          Mask::shiftedRandom(Size(96, 80), 10, 0.0, 3)}) {
        const CodedScene s = cardScene(Size(96, 80), 10, 0.0, mask);
        for (const FISTASolver::Params& p : {FISTASolver::Params(), framewise()}) {
            const std::vector<Mat> x = solve(FISTASolver::create(p), s.coded, s.mask);
            ASSERT_EQ(x.size(), 10u);
            const double psnr = videoPSNR(s.truth, x);
            // Measured: 42.7 to 47.1 dB over the three masks and both modes.
            EXPECT_GE(psnr, 40.0) << (mask.isShifted() ? "shifted" : "slm") << ", mode " << p.dctMode;
        }
    }
}

TEST(CactiFISTA, moving_card_beats_the_normalized_adjoint)
{
    const Mask mask = Mask::shiftedNormalized(Size(128, 96), 10, 4, 5);
    const CodedScene s = cardScene(Size(128, 96), 10, 12.0, mask);
    std::vector<Mat> baseline;
    normalizedAdjoint(s.coded, mask, baseline);
    const double baselinePsnr = videoPSNR(s.truth, baseline);
    for (const FISTASolver::Params& p : {FISTASolver::Params(), framewise()}) {
        const std::vector<Mat> x = solve(FISTASolver::create(p), s.coded, mask);
        const double psnr = videoPSNR(s.truth, x);
        // Measured: 27.1 dB (blockwise) and 27.9 dB (framewise) against 9.6 dB for the adjoint; SSIM
        // 0.91 against 0.03.
        EXPECT_GE(psnr, 25.0) << "mode " << p.dctMode;
        EXPECT_GE(psnr - baselinePsnr, 15.0) << "mode " << p.dctMode;
        EXPECT_GT(videoSSIM(s.truth, x), videoSSIM(s.truth, baseline) + 0.5) << "mode " << p.dctMode;
    }
}

TEST(CactiFISTA, recovers_a_static_scene_of_odd_size_with_any_block_size)
{
    // Frames that are not a multiple of the block (widened last blocks), odd sizes for cv::dct (the
    // last row and column on their own) and an odd T.
    const Size size(45, 37);
    const Mask mask = Mask::slmNormalized(size, 7, 3, 4);
    const CodedScene s = cardScene(size, 7, 0.0, mask);
    for (int block : {2, 5, 8, 16, 32, 64}) {
        for (int mode : {FISTASolver::DCT_BLOCKWISE, FISTASolver::DCT_FRAMEWISE}) {
            if (mode == FISTASolver::DCT_FRAMEWISE && block != 8)
                continue;
            FISTASolver::Params p;
            p.blockSize = block;
            p.dctMode = mode;
            const std::vector<Mat> x = solve(FISTASolver::create(p), s.coded, mask);
            const double psnr = videoPSNR(s.truth, x);
            // Measured: 36.2 dB for blocks of 2, 40.4 to 46.2 dB for the others.
            EXPECT_GE(psnr, 34.0) << "block " << block << ", mode " << mode;
        }
    }
}

// The time budget and the thread count are tested for every solver in test_solvers.cpp, degenerate
// input, scale and float32 against float64 in the stability suite (test/stability/test_stability.cpp).

TEST(CactiFISTA, callback_reports_every_iteration_and_can_stop_the_solve)
{
    const Mask mask = Mask::shiftedNormalized(Size(64, 64), 8, 3, 1);
    const CodedScene s = cardScene(Size(64, 64), 8, 8.0, mask);
    Ptr<FISTASolver> solver = FISTASolver::create();
    std::vector<IterationInfo> seen;
    solver->setIterationCallback([&](const IterationInfo& info) {
        seen.push_back(info);
        return true;
    });
    solver->setGroundTruth(s.truth);
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    ASSERT_EQ((int)seen.size(), solver->getLastReport().iterations);
    ASSERT_GE(seen.size(), 5u);
    for (size_t i = 0; i < seen.size(); i++) {
        EXPECT_EQ(seen[i].iteration, (int)i + 1);
        EXPECT_TRUE(std::isfinite(seen[i].residual));
        EXPECT_TRUE(std::isfinite(seen[i].change));
        if (i > 0) {
            EXPECT_GE(seen[i].elapsedSeconds, seen[i - 1].elapsedSeconds);
        }
    }
    // The PSNR of the last iterate is what the returned frames score, and the solve improved it
    // (measured: from 24.2 to 26.8 dB).
    EXPECT_NEAR(seen.back().psnr, videoPSNR(s.truth, x), 1e-9);
    EXPECT_GT(seen.back().psnr, seen.front().psnr + 1.5);
    // The residual is the data misfit of the returned estimate.
    Mat back;
    sense(x, mask, back);
    EXPECT_NEAR(seen.back().residual, norm(s.coded, back) / norm(s.coded), 1e-4);

    // Returning false stops at once and keeps that estimate.
    seen.clear();
    solver->setIterationCallback([&](const IterationInfo& info) {
        seen.push_back(info);
        return info.iteration < 3;
    });
    const std::vector<Mat> early = solve(solver, s.coded, mask);
    EXPECT_EQ(solver->getLastReport().iterations, 3);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_CALLBACK);
    EXPECT_NEAR(videoPSNR(s.truth, early), seen.back().psnr, 1e-9);
}

TEST(CactiFISTA, tolerance_stops_once_the_estimate_settles)
{
    const Mask mask = Mask::shiftedNormalized(Size(64, 64), 8, 3, 1);
    const CodedScene s = cardScene(Size(64, 64), 8, 8.0, mask);
    Ptr<FISTASolver> solver = FISTASolver::create();
    solver->setStopCriteria(StopCriteria(1000, 1e-3, 0));
    double lastChange = 1;
    solver->setIterationCallback([&](const IterationInfo& info) {
        lastChange = info.change;
        return true;
    });
    solve(solver, s.coded, mask);
    // Measured: 33 iterations.
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_TOLERANCE);
    EXPECT_LT(solver->getLastReport().iterations, 200);
    EXPECT_LT(lastChange, 1e-3);
}

TEST(CactiFISTA, lambda_zero_keeps_the_still_scene_estimate)
{
    // With no prior the still-scene start already fits y exactly, so the first step changes nothing:
    // the DCT and its inverse must cancel, widened blocks and odd sizes included.
    const Mask mask = Mask::shiftedNormalized(Size(41, 37), 7, 3, 2);
    const CodedScene s = cardScene(Size(41, 37), 7, 6.0, mask);
    FISTASolver::Params p;
    p.lambda = 0;
    p.blockSize = 8;
    for (int mode : {FISTASolver::DCT_BLOCKWISE, FISTASolver::DCT_FRAMEWISE}) {
        p.dctMode = mode;
        Ptr<FISTASolver> solver = FISTASolver::create(p);
        const std::vector<Mat> x = solve(solver, s.coded, mask);
        Mat open = Mat::zeros(mask.size(), CV_32F);
        for (int t = 0; t < mask.frames(); t++)
            open += mask.pattern(t);
        const Mat still = s.coded / open;
        for (const Mat& f : x)
            EXPECT_LE(norm(f, still, NORM_INF), 1e-3) << "mode " << mode;
        EXPECT_LE(solver->getLastReport().residual, 1e-5) << "mode " << mode;
    }
}

TEST(CactiFISTA, parameters_persist_through_FileStorage)
{
    FISTASolver::Params p;
    p.lambda = 0.125;
    p.dctMode = FISTASolver::DCT_FRAMEWISE;
    p.blockSize = 12;
    p.temporalDCT = false;
    p.stop = StopCriteria(17, 1e-3, 0.25);
    Ptr<FISTASolver> solver = FISTASolver::create(p);
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver->write(out);
    const std::string text = out.releaseAndGetString();
    EXPECT_NE(text.find("dct_mode: framewise"), std::string::npos) << text;
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    Ptr<FISTASolver> back = FISTASolver::create();
    back->read(in.root());
    const FISTASolver::Params q = back->getParams();
    EXPECT_EQ(q.lambda, 0.125);
    EXPECT_EQ(q.dctMode, FISTASolver::DCT_FRAMEWISE);
    EXPECT_EQ(q.blockSize, 12);
    EXPECT_FALSE(q.temporalDCT);
    EXPECT_EQ(q.stop.maxIterations, 17);
    EXPECT_EQ(q.stop.tolerance, 1e-3);
    EXPECT_EQ(q.stop.timeBudget, 0.25);

    // Keys that are missing keep their values; a bad mode name is a parse error.
    FileStorage partial("{\"lambda\": 0.5}",
                        FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
    back->read(partial.root());
    EXPECT_EQ(back->getParams().lambda, 0.5);
    EXPECT_EQ(back->getParams().blockSize, 12);
    FileStorage bad("{\"dct_mode\": \"wavelet\"}",
                    FileStorage::READ | FileStorage::MEMORY | FileStorage::FORMAT_JSON);
    EXPECT_TRUE(throwsWith([&] { back->read(bad.root()); }, "expected 'blockwise' or 'framewise'"));
}

TEST(CactiFISTA, saves_and_loads_as_an_Algorithm)
{
    FISTASolver::Params p;
    p.lambda = 0.02;
    p.blockSize = 16;
    const std::string file = "cacti_test_fista.yml";
    FISTASolver::create(p)->save(file);
    Ptr<FISTASolver> back = Algorithm::load<FISTASolver>(file);
    ASSERT_FALSE(back.empty());
    EXPECT_EQ(back->getParams().lambda, 0.02);
    EXPECT_EQ(back->getParams().blockSize, 16);
    std::remove(file.c_str());
}

TEST(CactiFISTA, bad_parameters_and_input_name_the_problem)
{
    FISTASolver::Params p;
    p.lambda = -1;
    EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "lambda must be finite and >= 0"));
    p.lambda = std::nan("");
    EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "lambda must be finite and >= 0"));
    p.lambda = std::numeric_limits<double>::infinity();
    EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "lambda must be finite and >= 0"));
    for (int block : {0, 1, 65, -8}) {
        p = FISTASolver::Params();
        p.blockSize = block;
        EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "blockSize must be in [2, 64]")) << block;
    }
    p = FISTASolver::Params();
    p.dctMode = 7;
    EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "dctMode"));
    p = FISTASolver::Params();
    p.stop = StopCriteria(0, 1e-3, 0);
    EXPECT_TRUE(throwsWith([&] { FISTASolver::create(p); }, "would never stop"));
    Ptr<FISTASolver> solver = FISTASolver::create();
    EXPECT_TRUE(throwsWith([&] { solver->setParams(p); }, "would never stop"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(-3)); }, "maxIterations must be >= 0"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(10, -1)); }, "tolerance"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(10, 0, -1)); }, "timeBudget"));
    EXPECT_EQ(solver->getParams().stop.maxIterations, FISTASolver::Params().stop.maxIterations)
        << "a rejected setting leaves the old one";

    const Mask mask = Mask::shiftedNormalized(Size(16, 16), 4, 2, 1);
    std::vector<Mat> x;
    EXPECT_TRUE(
        throwsWith([&] { solver->reconstruct(Mat(16, 17, CV_32F, Scalar(1)), mask, x); }, "mask's size"));
    EXPECT_TRUE(
        throwsWith([&] { solver->reconstruct(Mat(16, 16, CV_16U, Scalar(1)), mask, x); }, "CV_32FC1"));
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(Mat(), mask, x); }, "empty"));
    EXPECT_TRUE(
        throwsWith([&] { solver->reconstruct(Mat(16, 16, CV_32F, Scalar(1)), Mask(), x); }, "mask is empty"));
    Mat nan(16, 16, CV_32F, Scalar(1));
    nan.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(nan, mask, x); }, "NaN or Inf"));
    EXPECT_TRUE(x.empty()) << "nothing is written on bad input";
}

TEST(CactiFISTA, created_by_name)
{
    Ptr<Solver> s = Solver::create("fista");
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s->getName(), "fista");
    EXPECT_FALSE(Ptr<FISTASolver>(s.dynamicCast<FISTASolver>()).empty());
    const std::vector<String> names = Solver::names();
    EXPECT_NE(std::find(names.begin(), names.end(), "fista"), names.end());
}

}  // namespace
}  // namespace opencv_test
