// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GAP-TV, ADMM-TV, plug-and-play GAP and the denoisers they use.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

TEST(CactiGAPTV, data_residual_falls_monotonically_on_noiseless_data)
{
    std::vector<Mat> truth;
    renderPlayingCardScene(Size(96, 80), 8, 8, 8.0, 2, truth);
    const Mask mask = Mask::shiftedNormalized(Size(96, 80), 8, 3, 1);
    Mat coded;
    sense(truth, mask, coded);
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
        solver->reconstruct(coded, mask, x);
        return residual;
    };
    // Accelerated GAP (the default) feeds the residual back, so the misfit the TV step leaves
    // shrinks every iteration (measured: 0.053 to 0.009 over 8 iterations).
    const std::vector<double> accelerated = residuals(true);
    ASSERT_EQ(accelerated.size(), 8u);
    for (size_t k = 1; k < accelerated.size(); k++)
        EXPECT_LT(accelerated[k], accelerated[k - 1]) << "iteration " << k + 1;
    // Plain GAP settles where projection and TV balance (measured: about 0.057 throughout).
    const std::vector<double> plain = residuals(false);
    EXPECT_LT(accelerated.back(), 0.5 * plain.back());
}

TEST(CactiGAPTV, spatio_temporal_tv_helps_on_a_moving_scene)
{
    std::vector<Mat> truth;
    renderPlayingCardScene(Size(96, 96), 8, 8, 8.0, 3, truth);
    const Mask mask = Mask::shiftedNormalized(Size(96, 96), 8, 3, 2);
    Mat coded;
    sense(truth, mask, coded);
    GAPTVSolver::Params planar, spatioTemporal;
    planar.temporalWeight = 0;
    std::vector<Mat> a, b;
    GAPTVSolver::create(planar)->reconstruct(coded, mask, a);
    GAPTVSolver::create(spatioTemporal)->reconstruct(coded, mask, b);
    // Measured: 3-D TV about 1 dB above 2-D here, as on drop40 (35.0 against 33.6 dB).
    EXPECT_GT(videoPSNR(truth, b), videoPSNR(truth, a) + 0.3);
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

}  // namespace
}  // namespace opencv_test
