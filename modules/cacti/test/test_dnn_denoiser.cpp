// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// DnnDenoiser against small ONNX networks whose weights are set by hand
// (test/models/make_test_models.py), so that what each must return is known without running it.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

Ptr<DnnDenoiser> denoiserFor(const std::string& name, int window, bool noiseMap, double range = 1.0)
{
    DnnDenoiser::Params p;
    p.model = testModelPath(name);
    p.window = window;
    p.noiseMap = noiseMap;
    p.range = range;
    return DnnDenoiser::create(p);
}

// T random frames in 0..200 (far from the networks' 0..1, so that the scaling matters).
std::vector<Mat> randomFrames(int T, Size size, uint64 seed)
{
    RNG rng(seed);
    std::vector<Mat> frames(T);
    for (Mat& f : frames) {
        f.create(size, CV_32F);
        rng.fill(f, RNG::UNIFORM, 0.0, 200.0);
    }
    return frames;
}

double largestMagnitude(const std::vector<Mat>& frames)
{
    double peak = 0;
    for (const Mat& f : frames) {
        double hi = 0;
        minMaxLoc(abs(f), nullptr, &hi);
        peak = std::max(peak, hi);
    }
    return peak;
}

TEST(CactiDnnDenoiser, a_single_frame_network_gets_each_frame_and_a_map_of_sigma)
{
    const std::vector<Mat> noisy = randomFrames(3, Size(23, 17), 1);
    const double sigma = 7.0;
    std::vector<Mat> clean;
    denoiserFor("box_with_noise_map", 1, true)->denoise(noisy, clean, sigma);
    ASSERT_EQ(clean.size(), noisy.size());
    // The network: the 3×3 mean with zeros outside the frame, plus half the map.
    const Mat box = Mat::ones(3, 3, CV_32F) / 9.0;
    for (size_t t = 0; t < noisy.size(); t++) {
        Mat expected;
        filter2D(noisy[t], expected, CV_32F, box, Point(-1, -1), 0, BORDER_CONSTANT);
        expected += 0.5 * sigma;
        ASSERT_EQ(clean[t].size(), noisy[t].size());
        ASSERT_EQ(clean[t].type(), CV_32FC1);
        EXPECT_LE(norm(clean[t], expected, NORM_INF), 1e-4 * 200) << "frame " << t;
    }
}

TEST(CactiDnnDenoiser, a_window_network_gets_the_frames_around_each_reflected_at_the_ends)
{
    const int T = 4;
    const std::vector<Mat> noisy = randomFrames(T, Size(9, 6), 2);
    const double sigma = 3.0;
    std::vector<Mat> clean;
    denoiserFor("temporal_mean", 5, true)->denoise(noisy, clean, sigma);
    ASSERT_EQ((int)clean.size(), T);
    const double weights[5] = {0.1, 0.2, 0.4, 0.2, 0.1};
    // Frames t − 2 … t + 2, reflected about the first and the last frame.
    const int windows[T][5] = {{2, 1, 0, 1, 2}, {1, 0, 1, 2, 3}, {0, 1, 2, 3, 2}, {1, 2, 3, 2, 1}};
    for (int t = 0; t < T; t++) {
        Mat expected(noisy[0].size(), CV_32F, Scalar::all(0.25 * sigma));
        for (int k = 0; k < 5; k++)
            expected += weights[k] * noisy[windows[t][k]];
        EXPECT_LE(norm(clean[t], expected, NORM_INF), 1e-4 * 200) << "frame " << t;
    }
}

TEST(CactiDnnDenoiser, a_window_longer_than_the_frames_reflects_back_and_forth)
{
    const std::vector<Mat> noisy = randomFrames(2, Size(5, 4), 3);
    std::vector<Mat> clean;
    denoiserFor("temporal_mean", 5, true)->denoise(noisy, clean, 1.0);
    // With two frames the window of frame 0 is 0, 1, 0, 1, 0 and that of frame 1 is 1, 0, 1, 0, 1.
    const Mat first = 0.1 * noisy[0] + 0.2 * noisy[1] + 0.4 * noisy[0] + 0.2 * noisy[1] + 0.1 * noisy[0] + 0.25;
    const Mat second = 0.1 * noisy[1] + 0.2 * noisy[0] + 0.4 * noisy[1] + 0.2 * noisy[0] + 0.1 * noisy[1] + 0.25;
    EXPECT_LE(norm(clean[0], first, NORM_INF), 1e-4 * 200);
    EXPECT_LE(norm(clean[1], second, NORM_INF), 1e-4 * 200);
}

// max(x − 0.5, 0) in the network's units: the threshold lands at half of peak / range in the frames'.
TEST(CactiDnnDenoiser, frames_reach_the_network_scaled_so_that_their_peak_is_the_range)
{
    const std::vector<Mat> noisy = randomFrames(2, Size(16, 8), 4);
    const double peak = largestMagnitude(noisy);
    for (double range : {1.0, 2.0, 0.25}) {
        std::vector<Mat> clean;
        denoiserFor("clip_at_half", 1, false, range)->denoise(noisy, clean, 1.0);
        const double threshold = 0.5 * peak / range;
        for (size_t t = 0; t < noisy.size(); t++) {
            Mat expected = max(noisy[t] - threshold, 0.0);
            EXPECT_LE(norm(clean[t], expected, NORM_INF), 1e-4 * peak) << "range " << range << ", frame " << t;
        }
    }
}

TEST(CactiDnnDenoiser, the_result_scales_with_the_input)
{
    const std::vector<Mat> noisy = randomFrames(3, Size(12, 10), 5);
    Ptr<DnnDenoiser> d = denoiserFor("clip_at_half", 1, false);
    std::vector<Mat> once, scaled, scaledIn(noisy.size());
    d->denoise(noisy, once, 2.0);
    for (size_t t = 0; t < noisy.size(); t++)
        scaledIn[t] = noisy[t] * 1000.0;
    d->denoise(scaledIn, scaled, 2000.0);
    for (size_t t = 0; t < noisy.size(); t++)
        EXPECT_LE(norm(scaled[t], once[t] * 1000.0, NORM_INF), 1e-3 * 200 * 1000.0) << "frame " << t;
}

// All-zero frames have no peak to scale to the range: they come back as they are, unlike what the
// network (which adds half the map) would make of them.
TEST(CactiDnnDenoiser, all_zero_frames_come_back_zero)
{
    std::vector<Mat> zeros(3, Mat::zeros(6, 7, CV_32F)), clean;
    denoiserFor("box_with_noise_map", 1, true)->denoise(zeros, clean, 5.0);
    ASSERT_EQ(clean.size(), zeros.size());
    for (const Mat& c : clean)
        EXPECT_EQ(norm(c, NORM_INF), 0.0);
}

TEST(CactiDnnDenoiser, a_float64_call_returns_float64_frames)
{
    std::vector<Mat> noisy = randomFrames(2, Size(7, 5), 6), noisy64(2), clean, clean64;
    for (int t = 0; t < 2; t++)
        noisy[t].convertTo(noisy64[t], CV_64F);
    Ptr<DnnDenoiser> d = denoiserFor("box_with_noise_map", 1, true);
    d->denoise(noisy, clean, 4.0);
    d->denoise(noisy64, clean64, 4.0);
    for (int t = 0; t < 2; t++) {
        ASSERT_EQ(clean64[t].type(), CV_64FC1);
        Mat back;
        clean64[t].convertTo(back, CV_32F);
        EXPECT_LE(norm(back, clean[t], NORM_INF), 1e-4);
    }
}

TEST(CactiDnnDenoiser, bad_networks_and_parameters_are_named)
{
    EXPECT_TRUE(throwsWith([] { denoiserFor("no_such_network", 1, true); }, "no_such_network.onnx"));
    std::vector<Mat> frames = randomFrames(2, Size(8, 8), 7), clean;
    EXPECT_TRUE(throwsWith([&] { DnnDenoiser::create()->denoise(frames, clean, 1.0); }, "has no network"));
    // The box network takes 2 channels; a window of 3 with a map gives it 4.
    EXPECT_TRUE(throwsWith([&] { denoiserFor("box_with_noise_map", 3, true)->denoise(frames, clean, 1.0); },
                           "failed on an input (2, 4, 8, 8) (window 3 and a noise map)"));
    EXPECT_TRUE(throwsWith([&] { denoiserFor("square_root_of_x_minus_2", 1, false)->denoise(frames, clean, 1.0); },
                           "returned NaN or Inf"));
    EXPECT_TRUE(throwsWith([] { denoiserFor("temporal_mean", 4, true); }, "window must be odd"));
    EXPECT_TRUE(throwsWith([] { denoiserFor("temporal_mean", 5, true, 0.0); }, "range must be finite and > 0"));
    EXPECT_TRUE(throwsWith([&] { denoiserFor("box_with_noise_map", 1, true)->denoise(frames, clean, 0.0); }, "sigma"));
}

TEST(CactiDnnDenoiser, parameters_round_trip_and_unknown_keys_are_refused)
{
    Ptr<DnnDenoiser> d = denoiserFor("temporal_mean", 5, true, 2.5);
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    d->write(out);
    const std::string text = out.releaseAndGetString();
    Ptr<DnnDenoiser> back = DnnDenoiser::create();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    back->read(in.root());
    EXPECT_EQ(back->getParams().model, testModelPath("temporal_mean"));
    EXPECT_EQ(back->getParams().window, 5);
    EXPECT_TRUE(back->getParams().noiseMap);
    EXPECT_EQ(back->getParams().range, 2.5);

    FileStorage bad("%YAML:1.0\nmodell: x.onnx\n", FileStorage::READ | FileStorage::MEMORY);
    EXPECT_TRUE(throwsWith([&] { back->read(bad.root()); }, "no parameter 'modell'"));
    // A file that cannot be read leaves the denoiser as it was.
    FileStorage missing("%YAML:1.0\nmodel: /nonexistent/net.onnx\n", FileStorage::READ | FileStorage::MEMORY);
    EXPECT_TRUE(throwsWith([&] { back->read(missing.root()); }, "/nonexistent/net.onnx"));
    EXPECT_EQ(back->getParams().model, testModelPath("temporal_mean"));
    std::vector<Mat> frames = randomFrames(3, Size(6, 6), 8), clean;
    EXPECT_NO_THROW(back->denoise(frames, clean, 1.0));
}


struct PnPCase
{
    std::vector<Mat> truth;
    Mask mask = Mask::shiftedNormalized(Size(48, 40), 6, 2, 1);
    Mat coded;
    PnPCase()
    {
        renderPlayingCardScene(Size(48, 40), 6, 6, 4.0, 2, truth);
        sense(truth, mask, coded);
    }
};

std::string written(const Algorithm& a)
{
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    a.write(out);
    return out.releaseAndGetString();
}

// The denoiser's keys are the solver's "denoiser.*": text reaches it as code does.
TEST(CactiPnPDenoiserKeys, text_sets_the_denoisers_own_parameters)
{
    const PnPCase c;
    Ptr<Solver> byText = Solver::create("pnp-nlm");
    setSolverParameters(*byText, "denoiser.h_per_sigma=2.5, denoiser.search_window=7");
    NLMDenoiser::Params nlm;
    nlm.hPerSigma = 2.5;
    nlm.searchWindow = 7;
    PnPGAPSolver::Params p;
    p.denoiser = NLMDenoiser::create(nlm);
    Ptr<Solver> byCode = PnPGAPSolver::create(p);
    std::vector<Mat> a, b, defaults;
    byText->reconstruct(c.coded, c.mask, a);
    byCode->reconstruct(c.coded, c.mask, b);
    Solver::create("pnp-nlm")->reconstruct(c.coded, c.mask, defaults);
    double fromDefaults = 0;
    for (size_t t = 0; t < a.size(); t++) {
        EXPECT_EQ(norm(a[t], b[t], NORM_INF), 0.0) << "frame " << t;
        fromDefaults = std::max(fromDefaults, norm(a[t], defaults[t], NORM_INF));
    }
    EXPECT_GT(fromDefaults, 0.0) << "the keys changed nothing";
}

TEST(CactiPnPDenoiserKeys, unknown_or_rejected_denoiser_keys_change_nothing)
{
    Ptr<Solver> solver = Solver::create("pnp-tv");
    const std::string before = written(*solver);
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "denoiser.h_per_sigma=2"); }, "denoiser.h_per_sigma"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "denoiser.iterations=0"); }, "iterations"));
    // A bad solver key beside a good denoiser key: neither is kept.
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "sigma_decay=2, denoiser.iterations=3"); }, "sigma_decay"));
    EXPECT_EQ(written(*solver), before);
    setSolverParameters(*solver, "denoiser.iterations=3");
    EXPECT_NE(written(*solver).find("iterations: 3"), std::string::npos);
}

TEST(CactiPnPDenoiserKeys, a_network_denoises_inside_plug_and_play)
{
    const PnPCase c;
    PnPGAPSolver::Params p;
    p.denoiser = DnnDenoiser::create();
    p.tvIterations = 3;
    p.stop = StopCriteria(8);
    Ptr<Solver> solver = PnPGAPSolver::create(p);
    std::vector<Mat> x;
    EXPECT_EQ(solver->getMissingKey(), "denoiser.model");
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(c.coded, c.mask, x); }, "needs denoiser.model to be set first"));
    setSolverParameters(*solver, "denoiser.model=" + testModelPath("box_with_noise_map"));
    EXPECT_EQ(solver->getMissingKey(), "");
    solver->reconstruct(c.coded, c.mask, x);
    ASSERT_EQ(x.size(), c.truth.size());
    EXPECT_TRUE(allFinite(x));
    std::vector<Mat> baseline;
    normalizedAdjoint(c.coded, c.mask, baseline);
    const double psnr = videoPSNR(c.truth, x), adjoint = videoPSNR(c.truth, baseline);
    std::cout << "pnp with the 3x3 box network: " << psnr << " dB, normalised adjoint " << adjoint << " dB" << std::endl;
    EXPECT_GE(psnr, adjoint + 10.0);
}

}  // namespace
}  // namespace opencv_test
