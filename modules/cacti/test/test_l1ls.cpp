// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

/* FISTA's objective ½‖y − Φx‖² + λ·L·s·‖Ψx‖₁ (doc/solver_fista.md) with Ψ the whole-frame DCT
   followed by the DCT over time, written out here with cv::dct: even sizes, so that cv::dct takes
   each frame and each pixel's T samples whole. */
double fistaObjective(const Mat& y, const Mask& mask, const std::vector<Mat>& x, double lambda)
{
    const int T = mask.frames();
    const Size size = mask.size();
    Mat coded;
    sense(x, mask, coded);
    Mat r;
    subtract(y, coded, r, noArray(), CV_64F);
    std::vector<Mat> patterns;
    mask.patterns(patterns);
    Mat gram = Mat::zeros(size, CV_64F), open = Mat::zeros(size, CV_64F);
    for (const Mat& p : patterns) {
        Mat p64;
        p.convertTo(p64, CV_64F);
        gram += p64.mul(p64);
        open += p64;
    }
    double lipschitz = 0;
    minMaxLoc(gram, nullptr, &lipschitz);
    const double weight = lambda * lipschitz * norm(y, NORM_L2) / norm(open);
    std::vector<Mat> spatial(T);
    for (int t = 0; t < T; t++) {
        x[t].convertTo(spatial[t], CV_64F);
        dct(spatial[t], spatial[t]);
    }
    double l1 = 0;
    Mat v(T, 1, CV_64F), c;
    for (int yy = 0; yy < size.height; yy++)
        for (int xx = 0; xx < size.width; xx++) {
            for (int t = 0; t < T; t++)
                v.at<double>(t) = spatial[t].at<double>(yy, xx);
            dct(v, c);
            l1 += norm(c, NORM_L1);
        }
    return 0.5 * r.dot(r) + weight * l1;
}

L1LSSolver::Params l1lsFramewise()
{
    L1LSSolver::Params p;
    p.dctMode = FISTASolver::DCT_FRAMEWISE;
    return p;
}

TEST(CactiL1LS, reaches_the_minimiser_fista_converges_to)
{
    const Mask mask = Mask::shiftedNormalized(Size(48, 40), 8, 3, 5);
    const CodedScene s = cardScene(Size(48, 40), 8, 6.0, mask);
    for (double lambda : {0.01, 0.003}) {
        FISTASolver::Params f;
        f.dctMode = FISTASolver::DCT_FRAMEWISE;
        f.lambda = lambda;
        f.stop = StopCriteria(3000, 0.0, 0.0);
        const std::vector<Mat> xf = solve(FISTASolver::create(f), s.coded, s.mask);
        L1LSSolver::Params p = l1lsFramewise();
        p.lambda = lambda;
        p.cgIterations = 200;
        p.stop = StopCriteria(100, 1e-9, 0.0);
        Ptr<L1LSSolver> l1ls = L1LSSolver::create(p);
        const std::vector<Mat> xl = solve(l1ls, s.coded, s.mask);
        const double objectiveF = fistaObjective(s.coded, mask, xf, lambda);
        const double objectiveL = fistaObjective(s.coded, mask, xl, lambda);
        EXPECT_LE(std::abs(objectiveL - objectiveF), 1e-4 * objectiveF)
            << "lambda " << lambda << ": L1_LS " << objectiveL << " after " << l1ls->getLastReport().iterations
            << " Newton steps, FISTA " << objectiveF << " after 3000 iterations";
        EXPECT_EQ(l1ls->getLastReport().stopReason, STOP_TOLERANCE) << "lambda " << lambda;
    }
}

TEST(CactiL1LS, reports_a_duality_gap_that_closes)
{
    const Mask mask = Mask::shiftedNormalized(Size(48, 40), 8, 3, 5);
    const CodedScene s = cardScene(Size(48, 40), 8, 6.0, mask);
    Ptr<L1LSSolver> solver = L1LSSolver::create();
    std::vector<double> gaps;
    solver->setIterationCallback([&](const IterationInfo& info) {
        gaps.push_back(info.change);
        return true;
    });
    const std::vector<Mat> x = solve(solver, s.coded, s.mask);
    ASSERT_GE(gaps.size(), 3u);
    EXPECT_GT(gaps.front(), 1e-2) << "the still-scene start is far from optimal";
    EXPECT_LE(gaps.back(), 1e-4) << "the default tolerance on the relative duality gap";
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_TOLERANCE);
    for (double g : gaps)
        EXPECT_GE(g, 0) << "a duality gap is never negative";
    std::vector<Mat> baseline;
    normalizedAdjoint(s.coded, s.mask, baseline);
    EXPECT_GT(videoPSNR(s.truth, x), videoPSNR(s.truth, baseline));
}

TEST(CactiL1LS, bad_parameters_name_the_key)
{
    L1LSSolver::Params p;
    p.cgIterations = 0;
    EXPECT_TRUE(throwsWith([&] { L1LSSolver::create(p); }, "cg_iterations"));
    Ptr<Solver> solver = Solver::create("l1ls");
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "dct_mode=wavelet"); }, "dct_mode"));
    setSolverParameters(*solver, "lambda=0.02,cg_iterations=10,block_size=16");
    EXPECT_EQ(solver.dynamicCast<L1LSSolver>()->getParams().blockSize, 16);
}

}  // namespace
}  // namespace opencv_test
