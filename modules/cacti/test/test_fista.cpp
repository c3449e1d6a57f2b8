// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <cstdio>

#include <opencv2/core/utility.hpp>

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

TEST(CactiFISTA, float32_agrees_with_the_float64_reference)
{
    const Mask mask = Mask::shiftedNormalized(Size(64, 48), 8, 3, 9);
    const CodedScene s = cardScene(Size(64, 48), 8, 8.0, mask);
    Mat coded64;
    s.coded.convertTo(coded64, CV_64F);
    for (const FISTASolver::Params& p : {FISTASolver::Params(), framewise()}) {
        Ptr<FISTASolver> solver = FISTASolver::create(p);
        const std::vector<Mat> x32 = solve(solver, s.coded, mask);
        const int iterations32 = solver->getLastReport().iterations;
        const std::vector<Mat> x64 = solve(solver, coded64, mask);
        ASSERT_EQ(x64[0].type(), CV_64FC1);
        EXPECT_EQ(solver->getLastReport().iterations, iterations32);
        double worst = 0;
        for (size_t t = 0; t < x32.size(); t++) {
            Mat a;
            x32[t].convertTo(a, CV_64F);
            worst = std::max(worst, norm(a, x64[t], NORM_INF));
        }
        // Measured: 0.0011 (blockwise) and 0.0013 (framewise).
        EXPECT_LE(worst, 0.01) << "of a 0..255 range, mode " << p.dctMode;
        EXPECT_NEAR(videoPSNR(s.truth, x32), videoPSNR(s.truth, x64), 0.01);
    }
}

TEST(CactiFISTA, output_scales_with_the_input)
{
    // The threshold is a fraction of the data's own intensity, so reconstruct(s·y) = s·reconstruct(y),
    // from 1e-30 to 1e30 in float32.
    const Mask mask = Mask::shiftedNormalized(Size(48, 40), 6, 3, 2);
    const CodedScene s = cardScene(Size(48, 40), 6, 4.0, mask);
    Ptr<FISTASolver> solver = FISTASolver::create();
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    for (double scale : {1e-30, 1e-6, 1e6, 1e30}) {
        const std::vector<Mat> xs = solve(solver, s.coded * scale, mask);
        ASSERT_TRUE(allFinite(xs));
        for (size_t t = 0; t < x.size(); t++) {
            Mat back;
            xs[t].convertTo(back, CV_32F, 1.0 / scale);
            EXPECT_LE(norm(back, x[t], NORM_INF), 1e-2) << "scale " << scale << " frame " << t;
        }
    }
}

TEST(CactiFISTA, no_nan_or_inf_for_degenerate_valid_input)
{
    const Size size(33, 21);
    // An all-zero coded image: x = 0 is the exact minimiser.
    {
        Ptr<FISTASolver> solver = FISTASolver::create();
        const std::vector<Mat> x =
            solve(solver, Mat::zeros(size, CV_32F), Mask::shiftedNormalized(size, 8, 3, 1));
        ASSERT_TRUE(allFinite(x));
        for (const Mat& f : x)
            EXPECT_EQ(norm(f, NORM_INF), 0.0);
        EXPECT_EQ(solver->getLastReport().stopReason, STOP_CONVERGED);
    }
    Mask withHoles;
    {
        std::vector<Mat> p;
        Mask::shiftedNormalized(size, 6, 2, 4).patterns(p);
        for (Mat& m : p) {
            m = m.clone();
            m(Rect(5, 5, 10, 7)).setTo(0);
        }
        withHoles = Mask::fromPatterns(p);
    }
    const Mask shut = Mask::fromPatterns(std::vector<Mat>(6, Mat::zeros(size, CV_32F)));
    Mat y(size, CV_32F);
    RNG(1).fill(y, RNG::UNIFORM, 0, 800);
    const Mat saturated(size, CV_32F, Scalar(65535.0 * 8));
    FISTASolver::Params noPrior;
    noPrior.lambda = 0;
    FISTASolver::Params spatialOnly;
    spatialOnly.temporalDCT = false;
    const std::vector<std::pair<std::string, Mask>> kinds = allMaskKinds(size, 6);
    struct Case
    {
        std::string what;
        Mask mask;
        FISTASolver::Params params;
        Mat coded;
        int depth;
    };
    std::vector<Case> cases = {
        {"holes", withHoles, FISTASolver::Params(), y, CV_32F},
        {"holes, saturated", withHoles, FISTASolver::Params(), saturated, CV_32F},
        {"holes, lambda 0", withHoles, noPrior, y, CV_32F},
        {"holes, framewise", withHoles, framewise(), y, CV_32F},
        {"holes, spatial only", withHoles, spatialOnly, y, CV_32F},
        {"holes, float64", withHoles, FISTASolver::Params(), y, CV_64F},
        {"shut", shut, FISTASolver::Params(), y, CV_32F},
        {"shut, framewise", shut, framewise(), y, CV_32F},
        {"T = 1", Mask::slmRandom(size, 1, 0.0, 5), FISTASolver::Params(), y, CV_32F},
        {"1x1", Mask::slmNormalized(Size(1, 1), 4, 2, 5), FISTASolver::Params(), y, CV_32F},
        {"1x1, framewise", Mask::slmNormalized(Size(1, 1), 4, 2, 5), framewise(), y, CV_32F}};
    for (const auto& k : kinds) {
        cases.push_back({k.first + ", saturated", k.second, FISTASolver::Params(), saturated, CV_32F});
        cases.push_back({k.first + ", saturated, framewise", k.second, framewise(), saturated, CV_32F});
    }
    for (const Case& c : cases) {
        Mat coded;
        c.coded(Rect(Point(0, 0), c.mask.size())).convertTo(coded, c.depth);
        const std::vector<Mat> x = solve(FISTASolver::create(c.params), coded, c.mask);
        EXPECT_EQ((int)x.size(), c.mask.frames()) << c.what;
        EXPECT_TRUE(allFinite(x)) << c.what;
    }
}

// The time budget is tested for every solver in test_solvers.cpp.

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

TEST(CactiFISTA, results_do_not_depend_on_the_thread_count)
{
    const Mask mask = Mask::shiftedNormalized(Size(90, 70), 8, 3, 1);
    const CodedScene s = cardScene(Size(90, 70), 8, 8.0, mask);
    for (const FISTASolver::Params& p : {FISTASolver::Params(), framewise()}) {
        const int threads = getNumThreads();
        setNumThreads(1);
        const std::vector<Mat> one = solve(FISTASolver::create(p), s.coded, mask);
        setNumThreads(std::max(2, threads));
        const std::vector<Mat> many = solve(FISTASolver::create(p), s.coded, mask);
        setNumThreads(threads);
        for (size_t t = 0; t < one.size(); t++)
            EXPECT_EQ(norm(one[t], many[t], NORM_INF), 0.0) << "mode " << p.dctMode << ", frame " << t;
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
