// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/* The stability suite (ctest -L stability, names stab.*): every solver Solver::create knows, on the
   hard cases of doc/stability.md. A new solver is picked up from Solver::names(). Each failure
   message carries the numbers that explain a conditioning problem: the range of diag(ΦΦᵀ), the
   coded image's scale and the residual history. */

#include <map>
#include <set>
#include <sstream>

#include "../test_precomp.hpp"

namespace opencv_test {
namespace {

const Size kSize(48, 40);
const int kT = 8;

struct Scene
{
    std::vector<Mat> truth;
    Mask mask;
    Mat coded;
};

//! The moving card scene (one pixel per sub-frame), Shifted-Normalized P = 3, CV_32F 0..255.
Scene movingCard(const Mask& mask = Mask::shiftedNormalized(kSize, kT, 3, 2))
{
    Scene s;
    renderPlayingCardScene(mask.size(), mask.frames(), mask.frames(), mask.frames(), 5, s.truth);
    s.mask = mask;
    sense(s.truth, mask, s.coded);
    return s;
}

//! A solve that records the residual of every iteration.
struct SolveRun
{
    std::vector<Mat> x;
    std::vector<double> residuals;
    SolveReport report;
};

SolveRun runSolver(const std::string& name, const Mat& coded, const Mask& mask, const String& parameters = String())
{
    Ptr<Solver> solver = createReadySolver(name);
    if (!parameters.empty())
        setSolverParameters(*solver, parameters);
    SolveRun r;
    solver->setIterationCallback([&](const IterationInfo& info) {
        r.residuals.push_back(info.residual);
        return true;
    });
    solver->reconstruct(coded, mask, r.x);
    r.report = solver->getLastReport();
    return r;
}

//! What a failure message says about the problem: diag(ΦΦᵀ) = Σ_t M_t², the coded scale, the residuals.
std::string condition(const Mask& mask, const Mat& coded, const SolveRun& run)
{
    std::vector<Mat> m;
    mask.patterns(m);
    Mat diag = Mat::zeros(mask.size(), CV_64F);
    for (const Mat& p : m) {
        Mat p64;
        p.convertTo(p64, CV_64F);
        diag += p64.mul(p64);
    }
    double dmin, dmax, ymin, ymax;
    minMaxLoc(diag, &dmin, &dmax);
    minMaxLoc(coded, &ymin, &ymax);
    std::ostringstream s;
    s.precision(4);
    s << "diag(PhiPhi^T) in [" << dmin << ", " << dmax << "], coded image in [" << ymin << ", " << ymax
      << "], " << run.report.iterations << " iterations, residuals:";
    for (size_t i = 0; i < run.residuals.size() && i < 12; i++)
        s << " " << run.residuals[i];
    if (run.residuals.size() > 12)
        s << " ... " << run.residuals.back();
    return s.str();
}

//! The largest |a − b·factor| over all frames, as a fraction of b's range.
double relativeDifference(const std::vector<Mat>& a, const std::vector<Mat>& b, double factor)
{
    double lo = DBL_MAX, hi = -DBL_MAX, worst = 0;
    for (size_t t = 0; t < b.size(); t++) {
        Mat a64, b64;
        a[t].convertTo(a64, CV_64F);
        b[t].convertTo(b64, CV_64F, factor);
        double l, h;
        minMaxLoc(b64, &l, &h);
        lo = std::min(lo, l);
        hi = std::max(hi, h);
        worst = std::max(worst, norm(a64, b64, NORM_INF));
    }
    return worst / std::max(hi - lo, DBL_MIN);
}

//! x_t = M_t·y / Σ_t M_t², written out here so that the baseline does not come from the library.
std::vector<Mat> normalizedAdjointBaseline(const Mat& coded, const Mask& mask)
{
    std::vector<Mat> m;
    mask.patterns(m);
    Mat y, diag = Mat::zeros(coded.size(), CV_64F);
    coded.convertTo(y, CV_64F);
    std::vector<Mat> m64(m.size());
    for (size_t t = 0; t < m.size(); t++) {
        m[t].convertTo(m64[t], CV_64F);
        diag += m64[t].mul(m64[t]);
    }
    std::vector<Mat> x(m.size());
    for (size_t t = 0; t < m.size(); t++) {
        x[t] = Mat::zeros(coded.size(), CV_64F);
        for (int r = 0; r < y.rows; r++)
            for (int c = 0; c < y.cols; c++) {
                const double d = diag.at<double>(r, c);
                if (d > 0)
                    x[t].at<double>(r, c) = m64[t].at<double>(r, c) * y.at<double>(r, c) / d;
            }
        x[t].convertTo(x[t], CV_32F);
    }
    return x;
}

//! PSNR (peak 255) over the pixels where @p keep is non-zero, all frames together.
double maskedPSNR(const std::vector<Mat>& truth, const std::vector<Mat>& x, const Mat& keep)
{
    double sum = 0;
    int64 n = 0;
    for (size_t t = 0; t < truth.size(); t++)
        for (int r = 0; r < keep.rows; r++)
            for (int c = 0; c < keep.cols; c++)
                if (keep.at<uchar>(r, c)) {
                    const double d = (double)truth[t].at<float>(r, c) - (double)x[t].at<float>(r, c);
                    sum += d * d;
                    n++;
                }
    return 10 * std::log10(255.0 * 255.0 / std::max(sum / (double)n, 1e-30));
}

class Stability : public ::testing::TestWithParam<std::string>
{
};

/* The largest difference, as a fraction of the range, between two solves that may differ only by
   rounding: float32 against float64, or the solve of y·s against s times the solve of y. Measured
   with the default stop criteria: 2e-7 to 6e-6 for the solvers' defaults, at most 1.3e-5 for a
   variant (FISTA without its time DCT). CLS's float16 work vectors round coarser than float32 and
   are allowed more where they apply (output_scales_with_the_input_at_extreme_magnitudes). */
const double kRounding = 1e-4;

// ---- Finite output on valid but degenerate input ---------------------------------------------

TEST_P(Stability, stays_finite_on_degenerate_valid_input)
{
    std::vector<Mat> holes;
    Mask::shiftedNormalized(kSize, kT, 3, 4).patterns(holes);
    const Rect hole(4, 6, 12, 9);  // larger than OMP's 7x7 patches: some of them see nothing at all
    for (Mat& m : holes) {
        m = m.clone();
        m(hole).setTo(0);  // pixels never open
    }
    const Mask withHoles = Mask::fromPatterns(holes);
    const Mask binary = Mask::shiftedNormalized(kSize, kT, 3, 4);
    const Mask shut = Mask::fromPatterns(std::vector<Mat>(kT, Mat::zeros(kSize, CV_32F)));
    Mat saturated;
    sense(std::vector<Mat>(kT, Mat(kSize, CV_32F, Scalar(255))), binary, saturated);
    Mat random(kSize, CV_32F);
    RNG(3).fill(random, RNG::UNIFORM, 0, 255 * 3);
    Mat consistent = random.clone();
    consistent(hole).setTo(0);
    struct Case
    {
        std::string what;
        Mat coded;
        Mask mask;
    };
    std::vector<Case> cases = {{"saturated coded image", saturated, binary},
                               {"never-open pixels", random, withHoles},
                               {"never-open pixels, dark where never open", consistent, withHoles},
                               {"all-zero with never-open pixels", Mat::zeros(kSize, CV_32F), withHoles},
                               {"a mask shut everywhere", random, shut}};
    // A clipped sensor: every pixel at the 12-bit full scale, whatever its mask says it could see.
    for (const auto& kind : allMaskKinds(kSize, kT)) {
        const Mat fullScale(kSize, CV_32F, Scalar(4095));
        cases.push_back({"clipped at full scale, " + kind.first + " mask", fullScale, kind.second});
        cases.push_back({"random, " + kind.first + " mask", random, kind.second});
    }
    for (const String& variant : solverVariants(GetParam()))
        for (const Case& c : cases)
            for (int depth : {CV_32F, CV_64F}) {
                Mat coded;
                c.coded.convertTo(coded, depth);
                const SolveRun run = runSolver(GetParam(), coded, c.mask, variant);
                const std::string what = describeVariant(GetParam(), variant) + ", " + c.what +
                                         (depth == CV_64F ? ", float64: " : ": ");
                ASSERT_EQ((int)run.x.size(), c.mask.frames()) << what;
                EXPECT_EQ(run.x[0].depth(), depth) << what;
                EXPECT_TRUE(allFinite(run.x)) << what << condition(c.mask, coded, run);
                EXPECT_TRUE(std::isfinite(run.report.residual)) << what << condition(c.mask, coded, run);
            }
}

/* y = 0 has the exact answer x = 0: Φ0 = 0, and every prior is smallest there. Solvers that test
   their residual for an exact solution also stop at once. */
TEST_P(Stability, an_all_zero_coded_image_gives_zero)
{
    static const std::set<std::string> stopAtOnce = {"cls", "fista", "omp"};
    const Mask mask = Mask::shiftedNormalized(kSize, kT, 3, 1);
    for (const String& variant : solverVariants(GetParam()))
        for (int depth : {CV_32F, CV_64F}) {
            const SolveRun run = runSolver(GetParam(), Mat::zeros(kSize, depth), mask, variant);
            const std::string what =
                describeVariant(GetParam(), variant) + (depth == CV_64F ? ", float64" : "");
            ASSERT_EQ((int)run.x.size(), kT) << what;
            for (const Mat& f : run.x)
                EXPECT_EQ(norm(f, NORM_INF), 0.0) << what;
            EXPECT_EQ(run.report.residual, 0.0) << what;
            if (stopAtOnce.count(GetParam())) {
                EXPECT_EQ(run.report.stopReason, STOP_CONVERGED) << what;
                EXPECT_EQ(run.report.iterations, 0) << what;
            }
        }
}

/* Frames of one pixel, one row or one column (the DCT's and the TV's edge cases everywhere), and of
   one 7x7 patch; one sub-frame with closed pixels, which has no exact answer. A solver may refuse a
   problem too small for it (OMP needs one patch of its dictionary, and has no shipped dictionary
   for T = 1), but then with a message that names what is too small. */
TEST_P(Stability, the_smallest_problems_give_finite_output_or_a_clear_refusal)
{
    struct Case
    {
        Mask mask;
        std::string named;  //!< what a refusal must name
    };
    std::vector<Case> cases;
    for (const Size size : {Size(1, 1), Size(1, 9), Size(9, 1), Size(7, 7)})
        cases.push_back(
            {Mask::slmNormalized(size, kT, 3, 5), format("the mask is %dx%d", size.width, size.height)});
    cases.push_back({Mask::slmRandom(kSize, 1, 0.0, 5), "T=1"});
    for (const Case& c : cases) {
        Mat coded(c.mask.size(), CV_32F);
        RNG(1).fill(coded, RNG::UNIFORM, 0, 800);
        for (const String& variant : solverVariants(GetParam())) {
            const Size size = c.mask.size();
            const std::string what = describeVariant(GetParam(), variant) +
                                     format(", %dx%d, T = %d", size.width, size.height, c.mask.frames());
            SolveRun run;
            try {
                run = runSolver(GetParam(), coded, c.mask, variant);
            } catch (const cv::Exception& e) {
                EXPECT_NE(e.err.find(c.named), std::string::npos)
                    << what << ": refused with '" << e.err << "'";
                continue;
            }
            ASSERT_EQ((int)run.x.size(), c.mask.frames()) << what;
            EXPECT_TRUE(allFinite(run.x)) << what << ": " << condition(c.mask, coded, run);
        }
    }
}

// ---- Scale: the problem is linear in y, so the answer must be too ------------------------------

TEST_P(Stability, output_scales_with_the_input_at_extreme_magnitudes)
{
    const Scene s = movingCard();
    for (const String& variant : solverVariants(GetParam())) {
        /* CLS's float16 work vectors keep 11 significant bits of each row's scale, and a value
           within float32's rounding of a half step goes either way at another scale. Measured:
           1.5e-4 to 2.6e-4; one float16 ulp of the scale, 2^-10 = 9.8e-4, is allowed. */
        /* DeSCI's shrinkage drops a singular value below its threshold and halves one just above
           it, and its groups are ranks of distances: a change of y at float32's rounding can move
           one value across the threshold or swap one member of a group. Measured: 2.9e-4. */
        const double allowed = variant == "work_depth=float16" ? std::ldexp(1.0, -10)
                               : GetParam() == "desci"        ? 1e-3
                                                              : kRounding;
        const SolveRun unit = runSolver(GetParam(), s.coded, s.mask, variant);
        for (double factor : {1e30, 1e-30, 1e15, 1e-15, 1e6, 1e-6}) {
            const std::string what = describeVariant(GetParam(), variant) + format(", y·%g: ", factor);
            const SolveRun scaled = runSolver(GetParam(), Mat(s.coded * factor), s.mask, variant);
            ASSERT_TRUE(allFinite(scaled.x)) << what << condition(s.mask, s.coded * factor, scaled);
            const double d = relativeDifference(scaled.x, unit.x, factor);
            EXPECT_LE(d, allowed) << what << "x·" << factor << " off by " << d << " of the range; "
                                  << condition(s.mask, s.coded * factor, scaled);
            EXPECT_NEAR(scaled.report.residual, unit.report.residual, 1e-3 * unit.report.residual + 1e-6)
                << what << "the residual is relative and must not change with the scale";
            // The stop criteria see relative quantities too, so the solve ends at the same point.
            EXPECT_EQ(scaled.report.iterations, unit.report.iterations) << what;
            EXPECT_EQ(scaled.report.stopReason, unit.report.stopReason) << what;
        }
    }
}

// ---- Amplitude: a mask in other units is the same measurement up to a gain ---------------------

TEST_P(Stability, psnr_does_not_depend_on_the_mask_amplitude)
{
    std::vector<Mat> patterns;
    Mask::shiftedNormalized(kSize, kT, 3, 2).patterns(patterns);
    std::map<double, double> psnr;
    for (double amplitude : {0.5, 1e-6}) {
        const Scene s = movingCard(Mask::fromPatterns(patterns, 1.0 / amplitude));
        const SolveRun run = runSolver(GetParam(), s.coded, s.mask);
        psnr[amplitude] = videoPSNR(s.truth, run.x);
        ASSERT_TRUE(allFinite(run.x)) << "mask x" << amplitude;
    }
    EXPECT_NEAR(psnr[1e-6], psnr[0.5], 0.1) << "PSNR " << psnr[0.5] << " dB with a mask of 0.5, " << psnr[1e-6]
                                            << " dB with the same mask at 1e-6";
}

// ---- Outliers: a hot pixel is one bad sample, and must stay one ---------------------------------

TEST_P(Stability, hot_pixels_stay_local)
{
    const Scene s = movingCard();
    Mat coded = s.coded.clone();
    Mat keep(kSize, CV_8U, Scalar(1));
    const Point hot[] = {{7, 9}, {30, 12}, {20, 25}, {40, 33}, {11, 35}};
    for (const Point& p : hot) {
        coded.at<float>(p) = 1e6f;
        keep(Rect(p.x - 5, p.y - 5, 11, 11) & Rect(Point(), kSize)).setTo(0);
    }
    const SolveRun clean = runSolver(GetParam(), s.coded, s.mask);
    const SolveRun run = runSolver(GetParam(), coded, s.mask);
    ASSERT_TRUE(allFinite(run.x)) << condition(s.mask, coded, run);
    const double baseline = maskedPSNR(s.truth, normalizedAdjointBaseline(coded, s.mask), keep);
    const double away = maskedPSNR(s.truth, run.x, keep);
    const double withoutHot = maskedPSNR(s.truth, clean.x, keep);
    EXPECT_GE(away, baseline) << "away from five hot pixels: " << away << " dB, the normalized adjoint "
                              << baseline << " dB (" << withoutHot << " dB without them); "
                              << condition(s.mask, coded, run);
}

// ---- Precision: float32 against the float64 reference ------------------------------------------

TEST_P(Stability, float32_agrees_with_the_float64_reference)
{
    const Scene s = movingCard();
    Mat coded64;
    s.coded.convertTo(coded64, CV_64F);
    for (const String& variant : solverVariants(GetParam())) {
        // float16 work vectors exist only in a float32 solve; CLS's own test compares them with float32.
        if (variant == "work_depth=float16")
            continue;
        const std::string what = describeVariant(GetParam(), variant) + ": ";
        const SolveRun x32 = runSolver(GetParam(), s.coded, s.mask, variant);
        const SolveRun x64 = runSolver(GetParam(), coded64, s.mask, variant);
        ASSERT_EQ(x64.x[0].depth(), CV_64F) << what;
        const double d = relativeDifference(x32.x, x64.x, 1.0);
        // DeSCI's thresholds and ranks again (see the scale test): measured 2.9e-4 in the sanitizer build.
        const double allowed = GetParam() == "desci" ? 1e-3 : kRounding;
        EXPECT_LE(d, allowed) << what << "float32 and float64 differ by " << d << " of the range; float32 "
                                << condition(s.mask, s.coded, x32) << "; float64 "
                                << condition(s.mask, coded64, x64);
        // Measured: equal to 1e-4 dB.
        EXPECT_NEAR(videoPSNR(s.truth, x32.x), videoPSNR(s.truth, x64.x), 0.01) << what;
        // The tolerance stop, where there is one, must not see the precision either.
        EXPECT_EQ(x32.report.iterations, x64.report.iterations) << what;
        EXPECT_EQ(x32.report.stopReason, x64.report.stopReason) << what;
    }
}

/* CLS with a tiny λ: the regulariser's pull is far below the data term. float32 and float64 must
   still agree, and the tolerance stop must not mistake CG's slow start for convergence: with the
   default tolerance (and room to iterate) the estimate is that of the solve without one, to
   0.05 dB. */
TEST(Stability, cls_with_a_tiny_lambda_agrees_with_float64_and_does_not_stop_early)
{
    const Scene s = movingCard();
    Mat coded64;
    s.coded.convertTo(coded64, CV_64F);
    for (const char* lambda : {"1e-4", "1e-8", "1e-11"}) {
        const String p = String("lambda=") + lambda;
        const SolveRun x32 = runSolver("cls", s.coded, s.mask, p);
        const SolveRun x64 = runSolver("cls", coded64, s.mask, p);
        const SolveRun stopped = runSolver("cls", s.coded, s.mask, p + ",stop.max_iterations=200");
        const SolveRun full = runSolver("cls", coded64, s.mask, p + ",stop.tolerance=0,stop.max_iterations=200");
        const double d = relativeDifference(x32.x, x64.x, 1.0);
        EXPECT_LE(d, 1e-3) << "λ = " << lambda << ": float32 and float64 differ by " << d << " of the range; float32 "
                           << condition(s.mask, s.coded, x32) << "; float64 " << condition(s.mask, coded64, x64);
        const double psnr = videoPSNR(s.truth, stopped.x), limit = videoPSNR(s.truth, full.x);
        EXPECT_NEAR(psnr, limit, 0.05) << "λ = " << lambda << ": " << psnr << " dB when the tolerance stopped it after "
                                       << stopped.report.iterations << " iterations, " << limit
                                       << " dB after 200 without the tolerance; " << condition(s.mask, s.coded, stopped);
    }
}

// ---- Degenerate codings: where the exact answer is cheap, it is exact --------------------------

TEST_P(Stability, one_sub_frame_gives_the_frame_back)
{
    // T = 1: y = M ⊙ x, so x = y / M wherever the mask lets light through.
    Mat frame(kSize, CV_32F);
    RNG(8).fill(frame, RNG::UNIFORM, 10, 250);
    Mat transmission(kSize, CV_32F);
    RNG(9).fill(transmission, RNG::UNIFORM, 0.2, 1.0);
    const Mask mask = Mask::fromPatterns(std::vector<Mat>{transmission});
    Mat coded;
    sense(std::vector<Mat>{frame}, mask, coded);
    const SolveRun run = runSolver(GetParam(), coded, mask);
    ASSERT_EQ(run.x.size(), 1u);
    EXPECT_GE(PSNR(frame, run.x[0], 255.0), 100.0) << condition(mask, coded, run);
}

TEST_P(Stability, an_uncoded_exposure_gives_the_temporal_mean)
{
    // P = T: every pixel open in every sub-frame. The exposure holds the sum and nothing else, and
    // the answer with the least motion is the temporal mean in every sub-frame.
    const Scene s = movingCard(Mask::shiftedNormalized(kSize, kT, kT, 2));
    Mat mean = Mat::zeros(kSize, CV_32F);
    for (const Mat& f : s.truth)
        mean += f / kT;
    const SolveRun run = runSolver(GetParam(), s.coded, s.mask);
    for (int t = 0; t < kT; t++)
        EXPECT_GE(PSNR(mean, run.x[t], 255.0), 100.0) << "sub-frame " << t << ": " << condition(s.mask, s.coded, run);
}

std::string testName(const ::testing::TestParamInfo<std::string>& info)
{
    std::string n = info.param;
    std::replace(n.begin(), n.end(), '-', '_');
    return n;
}

INSTANTIATE_TEST_CASE_P(Solvers, Stability, ::testing::ValuesIn(Solver::names()), testName);

}  // namespace
}  // namespace opencv_test
