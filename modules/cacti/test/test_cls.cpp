// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <cstdio>

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

TEST(CactiCLS, recovers_a_static_scene_to_40dB)
{
    // A still pixel is seen through its whole mask sum, so the data determine static content; a
    // small stillWeight stops the prior from smoothing that texture away.
    CLSSolver::Params still;
    still.stillWeight = 0.05;
    /* Static texture is what the start already has right; iterating trades a little of it for the
       prior's minimiser (about 40.2 dB on the random mask, whose never-open pixels only the prior
       fills), so the bar is set at 20 iterations rather than at the default 11. */
    still.stop.maxIterations = 20;
    for (const Mask& mask :
         {Mask::shiftedNormalized(Size(96, 80), 10, 4, 1), Mask::slmNormalized(Size(96, 80), 10, 4, 2),
          Mask::shiftedRandom(Size(96, 80), 10, 0.0, 3)}) {
        const CodedScene s = cardScene(Size(96, 80), 10, 0.0, mask);
        const std::vector<Mat> x = solve(CLSSolver::create(still), s.coded, s.mask);
        ASSERT_EQ(x.size(), 10u);
        EXPECT_GE(videoPSNR(s.truth, x), 40.0) << (mask.isShifted() ? "shifted" : "slm");
        // The defaults trade some static texture for motion (measured: about 33.5 dB here).
        EXPECT_GE(videoPSNR(s.truth, solve(CLSSolver::create(), s.coded, s.mask)), 31.0);
    }
}

/* The minimiser of the documented objective, from a dense normal matrix built here from the
   definitions (Φ from the mask, L as the weighted graph Laplacian with reflecting borders, Q² as
   I − (1 − s)·the temporal mean), solved by Cholesky. CLS's preconditioner, with its 4×4
   aggregates, must not change where CG ends up, at sizes that are not multiples of 4 and down to
   one row or column. */
TEST(CactiCLS, reaches_the_minimiser_of_its_objective_at_any_size)
{
    const double lambda = 0.05, w = 0.5;
    RNG rng(11);
    for (const Size size : {Size(9, 7), Size(6, 5), Size(1, 6), Size(13, 2), Size(4, 4)})
        for (const int T : {2, 5})
            for (const int regularizer : {CLSSolver::REGULARIZER_LAPLACIAN, CLSSolver::REGULARIZER_GRADIENT})
                for (const double still : {1.0, 0.5}) {
                    const Mask mask = Mask::slmRandom(size, T, 0.0, rng.next());
                    std::vector<Mat> truth(T);
                    for (Mat& f : truth) {
                        f.create(size, CV_64F);
                        rng.fill(f, RNG::UNIFORM, 0.2, 1.0);
                    }
                    Mat coded;
                    sense(truth, mask, coded);

                    const int H = size.height, W = size.width, n = T * H * W;
                    auto at = [&](int t, int j, int c) { return (t * H + j) * W + c; };
                    Mat Phi = Mat::zeros(H * W, n, CV_64F), L = Mat::zeros(n, n, CV_64F);
                    Mat Q2 = Mat::eye(n, n, CV_64F);
                    for (int t = 0; t < T; t++)
                        for (int j = 0; j < H; j++)
                            for (int c = 0; c < W; c++) {
                                const int v = at(t, j, c);
                                Phi.at<double>(j * W + c, v) = mask.pattern(t).at<float>(j, c);
                                auto link = [&](int u, double weight) {
                                    L.at<double>(v, u) += weight;
                                    L.at<double>(v, v) -= weight;
                                };
                                if (j > 0) link(at(t, j - 1, c), 1);
                                if (j + 1 < H) link(at(t, j + 1, c), 1);
                                if (c > 0) link(at(t, j, c - 1), 1);
                                if (c + 1 < W) link(at(t, j, c + 1), 1);
                                if (t > 0) link(at(t - 1, j, c), w);
                                if (t + 1 < T) link(at(t + 1, j, c), w);
                                for (int u = 0; u < T; u++)
                                    Q2.at<double>(v, at(u, j, c)) -= (1 - still) / T;
                            }
                    const Mat ThetaT = regularizer == CLSSolver::REGULARIZER_LAPLACIAN ? Mat(L * L) : Mat(-L);
                    const Mat normal = Phi.t() * Phi + lambda * ThetaT * Q2;
                    Mat y = coded.reshape(1, H * W), expected;
                    ASSERT_TRUE(solve(normal, Phi.t() * y, expected, DECOMP_CHOLESKY));

                    CLSSolver::Params p;
                    p.lambda = lambda;
                    p.temporalWeight = w;
                    p.regularizer = regularizer;
                    p.stillWeight = still;
                    p.stop = StopCriteria(4 * n, 0.0, 0.0);
                    std::vector<Mat> x;
                    CLSSolver::create(p)->reconstruct(coded, mask, x);
                    ASSERT_EQ((int)x.size(), T);
                    double worst = 0, largest = 0;
                    for (int t = 0; t < T; t++)
                        for (int j = 0; j < H; j++)
                            for (int c = 0; c < W; c++) {
                                const double e = expected.at<double>(at(t, j, c));
                                worst = std::max(worst, std::abs(x[t].at<double>(j, c) - e));
                                largest = std::max(largest, std::abs(e));
                            }
                    EXPECT_LE(worst, 1e-6 * largest)
                        << size << " T = " << T << (regularizer ? " gradient" : " laplacian") << " stillWeight "
                        << still << ": " << worst << " from the minimiser, whose largest value is " << largest;
                }
}

TEST(CactiCLS, moving_card_beats_the_normalized_adjoint)
{
    const Mask mask = Mask::shiftedNormalized(Size(128, 96), 10, 4, 5);
    const CodedScene s = cardScene(Size(128, 96), 10, 12.0, mask);
    std::vector<Mat> baseline;
    normalizedAdjoint(s.coded, mask, baseline);
    const double baselinePsnr = videoPSNR(s.truth, baseline);
    for (int regularizer : {CLSSolver::REGULARIZER_LAPLACIAN, CLSSolver::REGULARIZER_GRADIENT}) {
        CLSSolver::Params p;
        p.regularizer = regularizer;
        const std::vector<Mat> x = solve(CLSSolver::create(p), s.coded, mask);
        const double psnr = videoPSNR(s.truth, x);
        // Measured: about 29 dB against 10 dB for the adjoint.
        EXPECT_GE(psnr, 26.0) << "regularizer " << regularizer;
        EXPECT_GE(psnr - baselinePsnr, 15.0) << "regularizer " << regularizer;
        EXPECT_GT(videoSSIM(s.truth, x), videoSSIM(s.truth, baseline) + 0.2);
    }
}

TEST(CactiCLS, float16_work_vectors_agree_with_float32)
{
    // float16 keeps 11 bits of each work vector; the estimate moves by far less than a grey level,
    // and a mask of any transmission (down to 1e-4 open, where the residual of unscaled float16
    // would sink into its subnormals) gives the same frames.
    const Mask mask = Mask::shiftedNormalized(Size(80, 64), 8, 3, 4);
    const CodedScene s = cardScene(Size(80, 64), 8, 8.0, mask);
    CLSSolver::Params half;
    half.workDepth = CV_16F;
    half.stop = StopCriteria(40, 0.0, 0.0);
    CLSSolver::Params full = half;
    full.workDepth = CV_32F;
    const std::vector<Mat> x32 = solve(CLSSolver::create(full), s.coded, mask);
    std::vector<Mat> patterns;
    mask.patterns(patterns);
    for (double unit : {1.0, 1e-2, 1e-4}) {
        std::vector<Mat> scaled;
        for (const Mat& m : patterns)
            scaled.push_back(m * unit);
        const Mask inUnit = Mask::fromPatterns(scaled);
        // y = Φx scales with the mask's unit; the estimate is then the same x.
        const std::vector<Mat> x16 = solve(CLSSolver::create(half), s.coded * unit, inUnit);
        ASSERT_TRUE(allFinite(x16)) << "unit " << unit;
        double worst = 0;
        for (size_t t = 0; t < x32.size(); t++)
            worst = std::max(worst, norm(x16[t], x32[t], NORM_INF));
        EXPECT_LE(worst, 0.5) << "grey levels of 255, unit " << unit;
        EXPECT_NEAR(videoPSNR(s.truth, x16), videoPSNR(s.truth, x32), 0.02) << "unit " << unit;
    }
    // The float16 vectors only exist in a float32 solve: float64 input is solved in float64.
    Mat coded64;
    s.coded.convertTo(coded64, CV_64F);
    const std::vector<Mat> x64 = solve(CLSSolver::create(half), coded64, mask);
    ASSERT_EQ(x64[0].type(), CV_64FC1);
    EXPECT_NEAR(videoPSNR(s.truth, x64), videoPSNR(s.truth, x32), 0.02);
}

// The time budget and the thread count are tested for every solver in test_solvers.cpp, degenerate
// input, scale and float32 against float64 in the stability suite (test/stability/test_stability.cpp).

TEST(CactiCLS, callback_reports_every_iteration_and_can_stop_the_solve)
{
    const Mask mask = Mask::shiftedNormalized(Size(64, 64), 8, 3, 1);
    const CodedScene s = cardScene(Size(64, 64), 8, 8.0, mask);
    Ptr<CLSSolver> solver = CLSSolver::create();
    std::vector<IterationInfo> seen;
    solver->setIterationCallback([&](const IterationInfo& info) {
        seen.push_back(info);
        return true;
    });
    solve(solver, s.coded, mask);
    ASSERT_EQ((int)seen.size(), solver->getLastReport().iterations);
    ASSERT_GE(seen.size(), 5u);
    for (size_t i = 0; i < seen.size(); i++) {
        EXPECT_EQ(seen[i].iteration, (int)i + 1);
        EXPECT_TRUE(std::isnan(seen[i].psnr)) << "no ground truth was given";
        EXPECT_TRUE(std::isfinite(seen[i].residual));
        if (i > 0) {
            EXPECT_GE(seen[i].elapsedSeconds, seen[i - 1].elapsedSeconds);
        }
    }

    // With ground truth, the PSNR of the last iterate is what the returned frames score.
    seen.clear();
    solver->setGroundTruth(s.truth);
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    ASSERT_FALSE(seen.empty());
    EXPECT_NEAR(seen.back().psnr, videoPSNR(s.truth, x), 1e-9);
    EXPECT_GT(seen.back().psnr, seen.front().psnr);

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

/* An iteration is usually one pass that also makes the next direction; the last one, known from
   the iteration limit, is a lighter pass that only takes the step. Both must give the same
   iterate: a solve limited to k iterations against one stopped by its callback at k. */
TEST(CactiCLS, the_last_iteration_gives_the_iterate_a_longer_solve_has_there)
{
    const Mask mask = Mask::shiftedNormalized(Size(72, 64), 8, 3, 2);
    const CodedScene s = cardScene(Size(72, 64), 8, 8.0, mask);
    for (const int k : {1, 2, 6}) {
        Ptr<CLSSolver> limited = CLSSolver::create();
        limited->setStopCriteria(StopCriteria(k, 0.0, 0.0));
        const std::vector<Mat> last = solve(limited, s.coded, mask);

        Ptr<CLSSolver> longer = CLSSolver::create();
        longer->setStopCriteria(StopCriteria(4 * k, 0.0, 0.0));
        longer->setIterationCallback([&](const IterationInfo& info) { return info.iteration < k; });
        const std::vector<Mat> stopped = solve(longer, s.coded, mask);
        ASSERT_EQ(longer->getLastReport().iterations, k);
        ASSERT_EQ(last.size(), stopped.size());
        for (size_t t = 0; t < last.size(); t++)
            EXPECT_LE(norm(last[t], stopped[t], NORM_L2), 1e-5 * norm(stopped[t], NORM_L2))
                << k << " iterations, frame " << t;
        EXPECT_NEAR(limited->getLastReport().residual, longer->getLastReport().residual,
                    1e-4 * longer->getLastReport().residual)
            << k << " iterations";
    }
}

TEST(CactiCLS, tolerance_stops_once_the_estimate_settles)
{
    const Mask mask = Mask::shiftedNormalized(Size(64, 64), 8, 3, 1);
    const CodedScene s = cardScene(Size(64, 64), 8, 8.0, mask);
    Ptr<CLSSolver> solver = CLSSolver::create();
    solver->setStopCriteria(StopCriteria(500, 1e-3, 0));
    double lastChange = 1;
    solver->setIterationCallback([&](const IterationInfo& info) {
        lastChange = info.change;
        return true;
    });
    solve(solver, s.coded, mask);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_TOLERANCE);
    EXPECT_LT(solver->getLastReport().iterations, 500);
    EXPECT_LT(lastChange, 1e-3);
}

TEST(CactiCLS, parameters_persist_through_FileStorage)
{
    CLSSolver::Params p;
    p.lambda = 0.125;
    p.temporalWeight = 2.5;
    p.regularizer = CLSSolver::REGULARIZER_GRADIENT;
    p.workDepth = CV_16F;
    p.stop = StopCriteria(17, 1e-3, 0.25);
    Ptr<CLSSolver> solver = CLSSolver::create(p);
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver->write(out);
    const std::string text = out.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    Ptr<CLSSolver> back = CLSSolver::create();
    back->read(in.root());
    const CLSSolver::Params q = back->getParams();
    EXPECT_EQ(q.lambda, 0.125);
    EXPECT_EQ(q.temporalWeight, 2.5);
    EXPECT_EQ(q.regularizer, CLSSolver::REGULARIZER_GRADIENT);
    EXPECT_EQ(q.workDepth, CV_16F);
    EXPECT_EQ(q.stop.maxIterations, 17);
    EXPECT_EQ(q.stop.tolerance, 1e-3);
    EXPECT_EQ(q.stop.timeBudget, 0.25);
}

TEST(CactiCLS, saves_and_loads_as_an_Algorithm)
{
    CLSSolver::Params p;
    p.lambda = 0.02;
    p.stillWeight = 0.25;
    const std::string file = "cacti_test_cls.yml";
    CLSSolver::create(p)->save(file);
    Ptr<CLSSolver> back = Algorithm::load<CLSSolver>(file);
    ASSERT_FALSE(back.empty());
    EXPECT_EQ(back->getParams().lambda, 0.02);
    EXPECT_EQ(back->getParams().stillWeight, 0.25);
    std::remove(file.c_str());
}

TEST(CactiCLS, bad_parameters_and_input_name_the_problem)
{
    CLSSolver::Params p;
    p.lambda = -1;
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "lambda must be finite and >= 0"));
    p.lambda = std::nan("");
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "lambda must be finite and >= 0"));
    p = CLSSolver::Params();
    p.temporalWeight = -0.5;
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "temporalWeight"));
    p = CLSSolver::Params();
    p.regularizer = 7;
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "regularizer"));
    p = CLSSolver::Params();
    p.workDepth = CV_64F;
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "workDepth must be CV_32F or CV_16F"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*CLSSolver::create(), "work_depth=float64"); },
                           "expected 'float32' or 'float16'"));
    p = CLSSolver::Params();
    p.stillWeight = 1.5;
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "stillWeight must be in [0, 1]"));
    p = CLSSolver::Params();
    p.stop = StopCriteria(0, 1e-3, 0);
    EXPECT_TRUE(throwsWith([&] { CLSSolver::create(p); }, "would never stop"));
    Ptr<CLSSolver> solver = CLSSolver::create();
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(-3)); }, "maxIterations must be >= 0"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(10, -1)); }, "tolerance"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(10, 0, -1)); }, "timeBudget"));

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

TEST(CactiSolver, created_by_name)
{
    Ptr<Solver> s = Solver::create("cls");
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s->getName(), "cls");
    EXPECT_FALSE(Ptr<CLSSolver>(s.dynamicCast<CLSSolver>()).empty());
    const std::vector<String> names = Solver::names();
    EXPECT_NE(std::find(names.begin(), names.end(), "cls"), names.end());
    EXPECT_TRUE(throwsWith([] { Solver::create("magic"); }, "known solvers: cls"));
}

}  // namespace
}  // namespace opencv_test
