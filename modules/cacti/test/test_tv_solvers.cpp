// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GAP-TV, ADMM-TV, plug-and-play GAP and the denoisers they use.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

TEST(CactiGAPTV, data_residual_falls_monotonically_on_noiseless_data)
{
    const CodedScene c = cardScene(Size(96, 80), 8, 8.0, Mask::shiftedNormalized(Size(96, 80), 8, 3, 1), 2);
    auto residuals = [&](bool accelerated) {
        GAPTVSolver::Params p;
        p.accelerated = accelerated;
        p.stop = StopCriteria(8);
        Ptr<GAPTVSolver> solver = GAPTVSolver::create(p);
        std::vector<double> residual;
        solver->setIterationCallback([&](const IterationInfo& info) {
            residual.push_back(info.residual);
            return true;
        });
        std::vector<Mat> x;
        solver->reconstruct(c.coded, c.mask, x);
        return residual;
    };
    // Accelerated GAP (the default) feeds the residual back, so the misfit the TV step leaves
    // shrinks every iteration (measured, with the default momentum: 0.035 to 0.0044 over 8 iterations).
    const std::vector<double> accelerated = residuals(true);
    ASSERT_EQ(accelerated.size(), 8u);
    for (size_t k = 1; k < accelerated.size(); k++)
        EXPECT_LT(accelerated[k], accelerated[k - 1]) << "iteration " << k + 1;
    // Plain GAP settles where projection and TV balance (measured: 0.035 to 0.030).
    const std::vector<double> plain = residuals(false);
    EXPECT_LT(accelerated.back(), 0.5 * plain.back());
}

TEST(CactiGAPTV, momentum_gains_most_in_the_first_iterations_and_loses_nothing_later)
{
    const CodedScene c = cardScene(Size(96, 96), 8, 8.0, Mask::shiftedNormalized(Size(96, 96), 8, 3, 2));
    auto psnrAfter = [&](double momentum, int iterations) {
        GAPTVSolver::Params p;
        p.momentum = momentum;
        p.stop = StopCriteria(iterations);
        std::vector<Mat> x;
        GAPTVSolver::create(p)->reconstruct(c.coded, c.mask, x);
        for (const Mat& frame : x)
            EXPECT_TRUE(checkRange(frame));
        return videoPSNR(c.truth, x);
    };
    // Measured: 28.50 against 27.04 dB after 5 iterations, 30.05 against 29.20 after 15.
    EXPECT_GT(psnrAfter(0.8, 5), psnrAfter(0, 5) + 0.7);
    EXPECT_GT(psnrAfter(0.8, 15), psnrAfter(0, 15));
}

TEST(CactiGAPTV, spatio_temporal_tv_helps_on_a_moving_scene)
{
    const CodedScene c = cardScene(Size(96, 96), 8, 8.0, Mask::shiftedNormalized(Size(96, 96), 8, 3, 2));
    GAPTVSolver::Params planar, spatioTemporal;
    planar.temporalWeight = 0;
    std::vector<Mat> a, b;
    GAPTVSolver::create(planar)->reconstruct(c.coded, c.mask, a);
    GAPTVSolver::create(spatioTemporal)->reconstruct(c.coded, c.mask, b);
    // Measured: 3-D TV 0.42 dB above 2-D here (30.05 against 29.63 dB); on drop40 35.01 against 34.35 dB.
    EXPECT_GT(videoPSNR(c.truth, b), videoPSNR(c.truth, a) + 0.3);
}

TEST(CactiTVSolvers, bad_parameters_name_the_problem)
{
    GAPTVSolver::Params g;
    g.tvWeight = -0.1;
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "tvWeight must be finite and > 0"));
    g = GAPTVSolver::Params();
    g.tvIterations = 0;
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "tvIterations must be at least 1"));
    g = GAPTVSolver::Params();
    g.temporalWeight = std::nan("");
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "temporalWeight"));
    g = GAPTVSolver::Params();
    g.momentum = 1;
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "momentum must be in [0, 1)"));
    g.momentum = -0.1;
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "momentum must be in [0, 1)"));
    g = GAPTVSolver::Params();
    g.stop = StopCriteria(0);
    EXPECT_TRUE(throwsWith([&] { GAPTVSolver::create(g); }, "would never stop"));

    ADMMTVSolver::Params a;
    a.rho = 0;
    EXPECT_TRUE(throwsWith([&] { ADMMTVSolver::create(a); }, "rho must be finite and > 0"));
    a = ADMMTVSolver::Params();
    a.tvWeight = 0;
    EXPECT_TRUE(throwsWith([&] { ADMMTVSolver::create(a); }, "tvWeight"));

    PnPGAPSolver::Params p;
    p.denoiser.release();
    EXPECT_TRUE(throwsWith([&] { PnPGAPSolver::create(p); }, "needs a denoiser"));
    p = PnPGAPSolver::Params();
    p.sigmaEnd = 2 * p.sigmaStart;
    EXPECT_TRUE(throwsWith([&] { PnPGAPSolver::create(p); }, "sigmaEnd must be > 0 and <= sigmaStart"));
    p = PnPGAPSolver::Params();
    p.sigmaDecay = 1.5;
    EXPECT_TRUE(throwsWith([&] { PnPGAPSolver::create(p); }, "sigmaDecay"));
    p = PnPGAPSolver::Params();
    p.tvIterations = -1;
    EXPECT_TRUE(throwsWith([&] { PnPGAPSolver::create(p); }, "tvIterations"));
}

// A denoiser that any user could write: it counts its calls and returns its input.
class CountingDenoiser CV_FINAL : public Denoiser
{
public:
    void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) CV_OVERRIDE
    {
        sigmas.push_back(sigma);
        std::vector<Mat> in, out;
        noisy.getMatVector(in);
        for (const Mat& m : in)
            out.push_back(m.clone());
        clean.assign(out);
    }
    std::vector<double> sigmas;
};

TEST(CactiPnP, any_denoiser_plugs_in_and_gets_the_decaying_schedule)
{
    std::vector<Mat> truth;
    renderPlayingCardScene(Size(48, 40), 6, 6, 4.0, 2, truth);
    const Mask mask = Mask::shiftedNormalized(Size(48, 40), 6, 2, 1);
    Mat coded;
    sense(truth, mask, coded);
    Ptr<CountingDenoiser> counting = makePtr<CountingDenoiser>();
    PnPGAPSolver::Params p;
    p.denoiser = counting;
    p.tvIterations = 2;
    p.sigmaStart = 0.1;
    p.sigmaEnd = 0.02;
    p.sigmaDecay = 0.5;
    p.stop = StopCriteria(7);
    std::vector<Mat> x;
    PnPGAPSolver::create(p)->reconstruct(coded, mask, x);
    ASSERT_EQ(counting->sigmas.size(), 5u) << "7 iterations, the first 2 with TV";
    for (size_t k = 1; k < counting->sigmas.size(); k++)
        EXPECT_LE(counting->sigmas[k], counting->sigmas[k - 1]);
    EXPECT_NEAR(counting->sigmas.back() / counting->sigmas.front(), 0.2, 1e-9) << "floored at sigmaEnd";
    EXPECT_TRUE(allFinite(x));
}

/* Chambolle's dual projection written out over the whole volume, in double, one step after the
   other: p ← (p − τ∇u) / (1 + (τ/w)|∇u|) and u = f + ∇ᵀp (= f − div p), forward differences with
   a zero difference past the last row, column and frame, and τ = 1/6 in 2-D and 3-D. */
std::vector<Mat> chambolleReference(const std::vector<Mat>& f, double w, double wt, int steps)
{
    const int T = (int)f.size(), H = f[0].rows, W = f[0].cols;
    const bool temporal = wt > 0;
    const double tau = 1.0 / 6.0;
    std::vector<Mat> u(T), px(T), py(T), pt(T);
    for (int t = 0; t < T; t++) {
        f[t].convertTo(u[t], CV_64F);
        px[t] = Mat::zeros(H, W, CV_64F);
        py[t] = Mat::zeros(H, W, CV_64F);
        pt[t] = Mat::zeros(H, W, CV_64F);
    }
    auto U = [&](int t, int y, int x) { return u[t].at<double>(y, x); };
    for (int k = 0; k <= steps; k++) {
        if (k > 0)
            for (int t = 0; t < T; t++)
                for (int y = 0; y < H; y++)
                    for (int x = 0; x < W; x++) {
                        // −div p with the backward differences that are the adjoint of ∇.
                        double d = px[t].at<double>(y, x) - (x > 0 ? px[t].at<double>(y, x - 1) : 0) +
                                   py[t].at<double>(y, x) - (y > 0 ? py[t].at<double>(y - 1, x) : 0);
                        if (temporal)
                            d += wt * (pt[t].at<double>(y, x) - (t > 0 ? pt[t - 1].at<double>(y, x) : 0));
                        u[t].at<double>(y, x) = f[t].at<float>(y, x) - d;
                    }
        if (k == steps)
            break;
        for (int t = 0; t < T; t++)
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++) {
                    const double gx = x + 1 < W ? U(t, y, x + 1) - U(t, y, x) : 0;
                    const double gy = y + 1 < H ? U(t, y + 1, x) - U(t, y, x) : 0;
                    const double gt = temporal && t + 1 < T ? wt * (U(t + 1, y, x) - U(t, y, x)) : 0;
                    const double d = 1 + tau / w * std::sqrt(gx * gx + gy * gy + gt * gt);
                    px[t].at<double>(y, x) = (px[t].at<double>(y, x) - tau * gx) / d;
                    py[t].at<double>(y, x) = (py[t].at<double>(y, x) - tau * gy) / d;
                    pt[t].at<double>(y, x) = (pt[t].at<double>(y, x) - tau * gt) / d;
                }
    }
    return u;
}

/* TVDenoiser works in row stripes, one per thread, each stepping the rows it needs from its
   neighbours' too, in one sweep. With 6, 3 and 1 threads, on heights that give uneven stripes and
   a single row, and with enough steps that each reaches far past its stripe, it gives what the
   steps give done over the whole volume, and the same bits whatever the number of threads. */
TEST(CactiDenoisers, tv_in_stripes_equals_the_steps_over_the_whole_volume)
{
    const int threads = getNumThreads();
    RNG rng(5);
    const struct
    {
        Size size;
        int frames, steps;
        double temporalWeight;
    } cases[] = {{Size(23, 101), 3, 3, 0.5}, {Size(17, 70), 4, 9, 0.5}, {Size(31, 45), 2, 5, 0.0},
                 {Size(40, 1), 3, 4, 0.5},   {Size(1, 40), 3, 4, 0.5},  {Size(9, 33), 1, 2, 0.7}};
    for (const auto& c : cases) {
        std::vector<Mat> noisy(c.frames);
        for (Mat& f : noisy) {
            f.create(c.size, CV_32F);
            rng.fill(f, RNG::UNIFORM, 0, 255);
        }
        TVDenoiser::Params p;
        p.iterations = c.steps;
        p.temporalWeight = c.temporalWeight;
        p.weightPerSigma = 1.0;
        const double sigma = 20;  // weight 20: a strong smoothing, so that every step changes u
        // Fewer threads each time: a TBB build of OpenCV refuses more than it was last allowed.
        std::vector<Mat> out, sixThreads;
        for (int n : {6, 3, 1}) {
            setNumThreads(n);
            TVDenoiser::create(p)->denoise(noisy, out, sigma);
            if (n == 6) {
                for (const Mat& f : out)
                    sixThreads.push_back(f.clone());
                continue;
            }
            for (int t = 0; t < c.frames; t++)
                EXPECT_EQ(norm(out[t], sixThreads[t], NORM_INF), 0.0) << c.size << ", " << n << " threads";
        }
        setNumThreads(threads);
        const std::vector<Mat> expected = chambolleReference(noisy, p.weightPerSigma * sigma, c.temporalWeight, c.steps);
        ASSERT_EQ(out.size(), expected.size());
        double worst = 0, change = 0;
        for (int t = 0; t < c.frames; t++) {
            Mat o64;
            out[t].convertTo(o64, CV_64F);
            worst = std::max(worst, norm(o64, expected[t], NORM_INF));
            Mat n64;
            noisy[t].convertTo(n64, CV_64F);
            change = std::max(change, norm(n64, expected[t], NORM_INF));
        }
        EXPECT_LT(worst, 1e-3) << c.size << " T=" << c.frames << " steps=" << c.steps;
        EXPECT_GT(change, 10.0) << "the case smooths";
    }
}

/* One dual step from zero is, where the weight is large, one explicit step of the heat equation. A
   step too long for the finest pattern flips the sign of a checkerboard instead of smoothing it,
   and GAP-TV with one step per iteration would then never remove it: the step must damp it. */
TEST(CactiDenoisers, one_tv_step_damps_a_checkerboard_in_2d_and_3d)
{
    std::vector<Mat> board(3);
    for (Mat& frame : board) {
        frame.create(16, 16, CV_32F);
        for (int y = 0; y < 16; y++)
            for (int x = 0; x < 16; x++)
                frame.at<float>(y, x) = (x + y) % 2 ? 110.f : 90.f;
    }
    for (double temporalWeight : {0.0, 0.5}) {
        TVDenoiser::Params p;
        p.iterations = 1;
        p.temporalWeight = temporalWeight;
        std::vector<Mat> out;
        TVDenoiser::create(p)->denoise(board, out, 1e6);  // a weight so large that the step is linear
        ASSERT_EQ(out.size(), 3u);
        for (int t = 0; t < 3; t++) {
            const Rect inside(2, 2, 12, 12);  // away from the borders, which have fewer neighbours
            Mat deviation = out[t](inside) - 100.f;
            double amplitude = 0;
            minMaxLoc(abs(deviation), nullptr, &amplitude);
            // Measured: 3.3 of the input's 10 (the pattern comes back a third as strong, sign flipped).
            EXPECT_LT(amplitude, 5.0) << "temporal weight " << temporalWeight << ", frame " << t;
        }
    }
}

TEST(CactiDenoisers, reduce_gaussian_noise)
{
    std::vector<Mat> clean;
    renderPlayingCardScene(Size(64, 64), 5, 5, 3.0, 4, clean);
    std::vector<Mat> noisy(5);
    RNG rng(1);
    for (int t = 0; t < 5; t++) {
        Mat n(clean[t].size(), CV_32F);
        rng.fill(n, RNG::NORMAL, 0, 15);
        noisy[t] = clean[t] + n;
    }
    const double before = videoPSNR(clean, noisy);
    for (Ptr<Denoiser> d : {Ptr<Denoiser>(TVDenoiser::create()), Ptr<Denoiser>(NLMDenoiser::create())}) {
        std::vector<Mat> out;
        d->denoise(noisy, out, 15.0);
        ASSERT_EQ(out.size(), 5u);
        EXPECT_EQ(out[0].type(), CV_32FC1);
        // Measured: TV about 29 dB and NLM about 28 dB, from 24.6 dB.
        EXPECT_GT(videoPSNR(clean, out), before + 2.0) << d->getDefaultName();
    }
    EXPECT_TRUE(throwsWith([&] { std::vector<Mat> out; TVDenoiser::create()->denoise(noisy, out, 0); }, "sigma"));
    EXPECT_TRUE(throwsWith(
        [&] {
            std::vector<Mat> out;
            NLMDenoiser::create()->denoise(std::vector<Mat>{Mat(4, 4, CV_8U)}, out, 1);
        },
        "CV_32FC1"));
    NLMDenoiser::Params even;
    even.searchWindow = 10;
    EXPECT_TRUE(throwsWith([&] { NLMDenoiser::create(even); }, "odd"));
}

/* NLMDenoiser against non-local means written out from its definition, in double, one pixel and
   one candidate at a time: the weight of each candidate in the search window of the centred
   temporal window is exp(−d / h²), d the mean squared difference of the two patches, and frames
   are extended by reflection (BORDER_REFLECT_101). Sizes smaller than the windows exercise the
   reflection more than once. The denoiser's own exponential is a polynomial, good to about 1e-5
   relative; the difference allowed is 1e-4 of the data's range (measured: up to 7.1e-7). */
TEST(CactiDenoisers, nlm_equals_its_definition)
{
    struct Case
    {
        Size size;
        int frames, temporal, patch, search;
    };
    for (const Case& c : {Case{Size(13, 9), 4, 3, 3, 5}, Case{Size(7, 5), 3, 3, 5, 11}, Case{Size(6, 6), 2, 1, 3, 3}}) {
        RNG rng(3);
        std::vector<Mat> noisy(c.frames);
        for (Mat& f : noisy) {
            f.create(c.size, CV_32F);
            rng.fill(f, RNG::UNIFORM, 0.0, 100.0);
        }
        const double h = 40.0;
        NLMDenoiser::Params p;
        p.hPerSigma = 2.0;
        p.temporalWindow = c.temporal;
        p.templateWindow = c.patch;
        p.searchWindow = c.search;
        std::vector<Mat> out;
        NLMDenoiser::create(p)->denoise(noisy, out, h / p.hPerSigma);
        ASSERT_EQ((int)out.size(), c.frames);
        auto at = [&](int t, int y, int x) {
            return (double)noisy[t].at<float>(borderInterpolate(y, c.size.height, BORDER_REFLECT_101),
                                              borderInterpolate(x, c.size.width, BORDER_REFLECT_101));
        };
        double worst = 0, change = 0;
        const int half = c.patch / 2, reach = c.search / 2;
        for (int t = 0; t < c.frames; t++) {
            const int window = std::min(c.temporal, 2 * std::min(t, c.frames - 1 - t) + 1);
            for (int y = 0; y < c.size.height; y++)
                for (int x = 0; x < c.size.width; x++) {
                    double weighted = 0, weights = 0;
                    for (int s = t - window / 2; s <= t + window / 2; s++)
                        for (int dy = -reach; dy <= reach; dy++)
                            for (int dx = -reach; dx <= reach; dx++) {
                                double d = 0;
                                for (int py = -half; py <= half; py++)
                                    for (int px = -half; px <= half; px++) {
                                        const double e = at(t, y + py, x + px) - at(s, y + dy + py, x + dx + px);
                                        d += e * e;
                                    }
                                const double w = std::exp(-d / (c.patch * c.patch) / (h * h));
                                weighted += w * at(s, y + dy, x + dx);
                                weights += w;
                            }
                    const double expected = weighted / weights;
                    worst = std::max(worst, std::abs(out[t].at<float>(y, x) - expected));
                    change = std::max(change, std::abs(noisy[t].at<float>(y, x) - expected));
                }
        }
        EXPECT_LT(worst, 1e-2) << c.size << " T=" << c.frames << " windows " << c.temporal << "/" << c.patch << "/"
                               << c.search;
        EXPECT_GT(change, 5.0) << "the case smooths";
    }
}

}  // namespace
}  // namespace opencv_test
