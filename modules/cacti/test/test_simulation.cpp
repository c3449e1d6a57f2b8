// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace opencv_test {
namespace {

// A small simulation: 64x48, T = 8, P = 3, two exposures, plus the given lines (e.g. effects).
Simulation small(const std::string& extra = "", const std::string& source = "playing_card")
{
    return Simulation::parse("source: { type: " + source +
                             ", width: 64, height: 48 }\n"
                             "measurements: 2\nframes_per_exposure: 8\n"
                             "mask: { design: shifted_normalized, open: 3, seed: 5 }\n" +
                             extra);
}

std::string effectLine(const std::string& effect)
{
    return "effects: [ { type: " + effect + " } ]\n";
}

bool sameMats(const std::vector<Mat>& a, const std::vector<Mat>& b)
{
    if (a.size() != b.size())
        return false;
    for (size_t i = 0; i < a.size(); i++)
        if (a[i].size() != b[i].size() || norm(a[i], b[i], NORM_INF) != 0)
            return false;
    return true;
}

std::vector<Mat> patternsOf(const Mask& m)
{
    std::vector<Mat> p;
    m.patterns(p);
    return p;
}

// Frames of one constant value: every pixel of a Shifted-Normalized(P) coding then sees P·value.
std::vector<Mat> flatFrames(Size size, int T, float value)
{
    return std::vector<Mat>(T, Mat(size, CV_32F, Scalar(value)));
}

TEST(CactiSimulation, with_no_effects_it_codes_exactly_like_the_sensing_operator)
{
    const Simulation sim = small();
    EXPECT_TRUE(sim.effects().empty());
    const Scene scene = sim.run();
    ASSERT_EQ(scene.measurements(), 2);
    ASSERT_EQ(scene.size(), Size(64, 48));
    EXPECT_TRUE(scene.measurementMasks.empty());
    EXPECT_TRUE(sameMats(patternsOf(scene.mask), patternsOf(sim.idealMask())));
    for (int k = 0; k < 2; k++) {
        Mat expected;
        sense(scene.groundTruth(k), sim.idealMask(), expected);
        EXPECT_EQ(norm(expected, scene.coded[k], NORM_INF), 0.0) << "exposure " << k;
    }
    // The ideal mask is the design: Shifted-Normalized, each pixel open exactly P = 3 of T = 8 times.
    const Mask ideal = sim.idealMask();
    EXPECT_TRUE(ideal.isShifted());
    Mat open = Mat::zeros(ideal.size(), CV_32F);
    for (const Mat& p : patternsOf(ideal))
        open += p;
    EXPECT_EQ(norm(open, Mat(ideal.size(), CV_32F, Scalar(3)), NORM_INF), 0.0);
}

TEST(CactiSimulation, an_effect_that_is_not_listed_is_not_computed)
{
    const Simulation base = small();
    const Scene plain = base.run();
    for (const String& effect : Simulation::effectNames()) {
        SCOPED_TRACE(effect);
        // A signal above the well, so that saturation has something to clip.
        const Simulation one = small("sensor: { signal_e: 60000 }\n" + effectLine(effect));
        ASSERT_EQ(one.effects(), std::vector<String>{effect});
        const Scene s = one.run();
        EXPECT_TRUE(sameMats(s.frames, plain.frames)) << "an effect changed the scene itself";
        const bool maskEffect = effect == "fiducials" || effect.compare(0, 5, "mask_") == 0 ||
                                effect == "stage_jitter" || effect == "dust";
        if (maskEffect) {
            // The sensor's effects are absent, so the coded image is exactly Φ of the seen masks.
            for (int k = 0; k < s.measurements(); k++) {
                Mat expected;
                sense(s.groundTruth(k), s.maskOf(k), expected);
                EXPECT_EQ(norm(expected, s.coded[k], NORM_INF), 0.0);
            }
            bool changed = false;
            for (int k = 0; k < s.measurements(); k++)
                changed = changed || !sameMats(patternsOf(s.maskOf(k)), patternsOf(base.idealMask()));
            EXPECT_TRUE(changed) << "the mask effect did not change the seen masks";
        } else {
            // Only the signal changes: the mask is never rendered, it is the design itself.
            EXPECT_EQ(s.mask.data().data, one.idealMask().data().data);
            EXPECT_TRUE(sameMats(patternsOf(one.idealMask()), patternsOf(base.idealMask())));
            EXPECT_FALSE(sameMats(s.coded, plain.coded)) << "the sensor effect changed nothing";
        }
    }
    // The printed design does not depend on the effects: only fiducials change the ideal mask.
    EXPECT_TRUE(sameMats(patternsOf(small(effectLine("mask_motion_blur")).idealMask()),
                         patternsOf(base.idealMask())));
}

TEST(CactiSimulation, effects_apply_in_physical_order_whatever_the_listing_order)
{
    const Scene a = small("effects: [ shot_noise, read_noise, quantization, mask_fabrication_blur ]\n").run();
    const Scene b = small("effects: [ mask_fabrication_blur, quantization, read_noise, shot_noise ]\n").run();
    EXPECT_TRUE(sameMats(a.coded, b.coded));
}

TEST(CactiSimulation, shot_noise_variance_equals_the_signal_in_electrons)
{
    // signal_e = 8000 e-: a pixel open all T = 8 sub-frames at peak collects 8000 e-, so 1000 e-
    // per open sub-frame at 255; P = 3 open sub-frames at 170 give 2000 e-.
    const Simulation sim = small("sensor: { full_well_e: 8000, signal_e: 8000 }\n" + effectLine("shot_noise"));
    const Size size = sim.size();
    const double electronsPerUnit = 8000.0 / (8 * 255.0);
    for (float value : {170.f, 2.0f}) {  // 2000 e- (PTRS branch) and ~24 e- (small-mean branch)
        const double electrons = 3 * value * electronsPerUnit;
        std::vector<double> samples;
        for (int k = 0; k < 4; k++) {
            Mat coded;
            sim.capture(flatFrames(size, 8, value), k, coded);
            for (int i = 0; i < (int)coded.total(); i++)
                samples.push_back(coded.at<float>(i) * electronsPerUnit);
        }
        const double n = (double)samples.size();
        double mean = 0, var = 0;
        for (double s : samples)
            mean += s / n;
        for (double s : samples)
            var += (s - mean) * (s - mean) / (n - 1);
        // Within 5 standard errors: the mean's is sqrt(λ/n), the variance's about λ sqrt(2/n).
        EXPECT_NEAR(mean, electrons, 5 * std::sqrt(electrons / n)) << value;
        EXPECT_NEAR(var, electrons, 5 * electrons * std::sqrt(2 / n)) << value;
        // Photon counts are integers.
        for (int i = 0; i < 100; i++)
            EXPECT_NEAR(samples[i], std::round(samples[i]), 1e-3);
    }
}

TEST(CactiSimulation, read_out_is_the_sensor_part_of_capture)
{
    const Simulation sim = small("effects: [ shot_noise, read_noise, quantization, fiducials ]\n");
    const std::vector<Mat> frames = randomFrames(sim.size(), 8, 6);
    Mat noiseless, read, captured;
    sense(frames, sim.seenMask(1), noiseless);
    sim.readOut(noiseless, 1, read);
    sim.capture(frames, 1, captured);
    EXPECT_EQ(norm(read, captured, NORM_INF), 0.0);
    EXPECT_GT(norm(read, noiseless, NORM_INF), 0.0);
    Mat untouched;
    small().readOut(noiseless, 1, untouched);
    EXPECT_EQ(norm(untouched, noiseless, NORM_INF), 0.0);
    EXPECT_TRUE(throwsWith([&] { sim.readOut(Mat(4, 4, CV_8U), 0, read); }, "CV_32F"));
}

TEST(CactiSimulation, read_noise_is_gaussian_with_the_stated_rms_in_electrons)
{
    const Simulation sim = small("sensor: { full_well_e: 8000, signal_e: 8000 }\n"
                                 "effects: [ { type: read_noise, sigma_e: 12.5 } ]\n");
    const double electronsPerUnit = 8000.0 / (8 * 255.0);
    Mat clean, noisy;
    const std::vector<Mat> frames = flatFrames(sim.size(), 8, 100.f);
    sense(frames, sim.idealMask(), clean);
    sim.capture(frames, 0, noisy);
    Scalar mean, rms;
    meanStdDev((noisy - clean) * electronsPerUnit, mean, rms);
    const double n = (double)clean.total();
    EXPECT_NEAR(rms[0], 12.5, 5 * 12.5 / std::sqrt(2 * n));
    EXPECT_NEAR(mean[0], 0.0, 5 * 12.5 / std::sqrt(n));
}

TEST(CactiSimulation, quantization_error_is_at_most_half_an_lsb)
{
    // 10 bits over a 8000 e- well: one code is 8000/1023 e-; in scene units, with signal_e = 8000.
    const Simulation sim =
        small("sensor: { bit_depth: 10, full_well_e: 8000, signal_e: 8000 }\n" + effectLine("quantization"));
    const double lsb = (8000.0 / 1023) / (8000.0 / (8 * 255.0));
    const std::vector<Mat> frames = randomFrames(sim.size(), 8, 3);
    Mat clean, coded;
    sense(frames, sim.idealMask(), clean);
    sim.capture(frames, 0, coded);
    const double error = norm(coded, clean, NORM_INF);
    EXPECT_LE(error, 0.5 * lsb * (1 + 1e-6));
    EXPECT_GT(error, 0.25 * lsb) << "nothing was rounded";
    // Every value is a whole number of codes.
    for (int i = 0; i < (int)coded.total(); i++) {
        const double codes = coded.at<float>(i) / lsb;
        ASSERT_NEAR(codes, std::round(codes), 1e-3);
    }
    EXPECT_TRUE(throwsWith([] { small("sensor: { bit_depth: 0 }\n"); }, "sensor.bit_depth"));
}

TEST(CactiSimulation, saturation_clips_at_the_full_well)
{
    // signal_e three times the well: P = 3 sub-frames at 255 collect 3/8·30000 = 11250 e- > 10000.
    const Simulation sim =
        small("sensor: { full_well_e: 10000, signal_e: 30000 }\n" + effectLine("saturation"));
    const double wellInUnits = 10000.0 / (30000.0 / (8 * 255.0));
    const std::vector<Mat> frames = randomFrames(sim.size(), 8, 4);
    Mat clean, coded;
    sense(frames, sim.idealMask(), clean);
    sim.capture(frames, 0, coded);
    int clipped = 0;
    for (int i = 0; i < (int)coded.total(); i++) {
        const double c = clean.at<float>(i), s = coded.at<float>(i);
        if (c > wellInUnits) {
            EXPECT_NEAR(s, wellInUnits, 1e-3);
            clipped++;
        } else {
            EXPECT_NEAR(s, c, 1e-4 * c + 1e-4);
        }
    }
    EXPECT_GT(clipped, 0);
    EXPECT_LT(clipped, (int)coded.total());
}

// A blurred mask is an average of transmissions: it stays in [0, 1] and keeps the mean transmission.
void expectTransmissionsKept(const Mask& seen, const Mask& ideal, double meanTolerance)
{
    for (int t = 0; t < seen.frames(); t++) {
        double lo, hi;
        minMaxLoc(seen.pattern(t), &lo, &hi);
        EXPECT_GE(lo, 0.0);
        EXPECT_LE(hi, 1.0 + 1e-6);
    }
    EXPECT_NEAR(seen.density(), ideal.density(), meanTolerance);
    Mat data = seen.data();
    EXPECT_GT(countNonZero((data > 0.01) & (data < 0.99)), 0) << "the mask is still binary";
}

TEST(CactiSimulation, mask_motion_blur_spreads_each_subframe_over_one_cell_of_travel)
{
    const Simulation sim = small(effectLine("mask_motion_blur"));
    const Mask seen = sim.seenMask(0), ideal = sim.idealMask();
    expectTransmissionsKept(seen, ideal, 2e-3);
    /* Travelling one cell during the sub-frame while integrating over one pixel weights the native
       cells a-1, a, a+1 by 1/8, 3/4, 1/8; with 4x4 point samples and 8 time samples the rendering
       gives these weights exactly. Cell a±1 is what the pixel saw in sub-frame t∓1. */
    for (int t = 1; t + 1 < 8; t++) {
        const Mat expected = 0.125 * ideal.pattern(t - 1) + 0.75 * ideal.pattern(t) + 0.125 * ideal.pattern(t + 1);
        EXPECT_LE(norm(seen.pattern(t), expected, NORM_INF), 1e-5) << "sub-frame " << t;
    }
    EXPECT_TRUE(throwsWith([] { Simulation::parse("mask: { design: slm_random }\n" + effectLine("mask_motion_blur")); },
                           "translating mask"));
}

TEST(CactiSimulation, mask_fabrication_blur_is_a_gaussian_psf_on_the_edges)
{
    // sigma_um = pixel pitch: a 1 px Gaussian.
    const Simulation sim = small("sensor: { pixel_pitch_um: 4.5 }\neffects: [ { type: mask_fabrication_blur, sigma_um: 4.5 } ]\n");
    const Mask seen = sim.seenMask(0), ideal = sim.idealMask();
    expectTransmissionsKept(seen, ideal, 5e-3);
    // Away from the border it is the ideal pattern blurred by a 1 px Gaussian, up to the 4x4
    // point sampling of the edges.
    const Rect inner(8, 8, 48, 32);
    for (int t = 0; t < 8; t++) {
        Mat expected;
        GaussianBlur(ideal.pattern(t), expected, Size(), 1.0);
        EXPECT_LT(norm(seen.pattern(t)(inner), expected(inner), NORM_L2) / std::sqrt((double)inner.area()), 0.03);
    }
}

TEST(CactiSimulation, mask_misregistration_moves_the_mask_by_the_stated_shift)
{
    // A shift of exactly one pixel to the right and one up (in µm, 4.5 µm pixels).
    const Simulation sim = small("effects: [ { type: mask_misregistration, rotation_deg: 0, shift_um: [4.5, -4.5], "
                                 "magnification: 1 } ]\n");
    const Mask seen = sim.seenMask(0), ideal = sim.idealMask();
    for (int t = 0; t < 8; t++)
        EXPECT_EQ(norm(seen.pattern(t)(Rect(1, 0, 63, 47)), ideal.pattern(t)(Rect(0, 1, 63, 47)), NORM_INF), 0.0);

    const Simulation turned = small("effects: [ { type: mask_misregistration, rotation_deg: 0.5, shift_um: 0, "
                                    "magnification: [1.01, 0.99] } ]\n");
    expectTransmissionsKept(turned.seenMask(0), ideal, 0.02);
    // A rotation about the centre leaves the centre in place and moves the corners.
    const Mat a = turned.seenMask(0).pattern(4), b = ideal.pattern(4);
    EXPECT_LT(norm(a(Rect(28, 20, 8, 8)), b(Rect(28, 20, 8, 8)), NORM_L1) / 64, 0.1);
    EXPECT_GT(norm(a, b, NORM_L1) / a.total(), 0.1);
}

TEST(CactiSimulation, fiducials_are_crosses_every_n_cells)
{
    const Simulation sim = small("effects: [ { type: fiducials, every_rows: 16, arm: 2 } ]\n");
    const Mask ideal = sim.idealMask();
    // Find the native cells that centre a cross: 2·arm+1 open cells across and down, guard corners closed.
    std::vector<Point> centres;
    const Mat n = ideal.data();
    for (int r = 2; r < n.rows - 2; r++)
        for (int c = 2; c < n.cols - 2; c++) {
            bool cross = true;
            for (int k = -2; k <= 2; k++)
                cross = cross && n.at<float>(r, c + k) == 1 && n.at<float>(r + k, c) == 1;
            // The guard: the diagonal neighbours are closed.
            for (int k = 1; k <= 2; k++)
                cross = cross && n.at<float>(r + k, c + k) == 0 && n.at<float>(r - k, c - k) == 0;
            if (cross)
                centres.push_back(Point(c, r));
        }
    ASSERT_GE(centres.size(), 6u);  // 48 rows: 3 rows of marks, one every 16 native columns
    // The printed design has a margin, so the marks' phase in the ideal mask is the margin's; the
    // spacing is the same in both directions.
    for (const Point& p : centres) {
        EXPECT_EQ((p.y - centres[0].y) % 16, 0);
        EXPECT_EQ((p.x - centres[0].x) % 16, 0);
    }
    EXPECT_EQ(centres[0].x % 16, centres[0].y % 16);
    EXPECT_EQ(centres[1].x - centres[0].x, 16);
    // Outside the crosses and their guards it is still the Shifted-Normalized design.
    EXPECT_TRUE(sim.seenMask(0).isShifted());
    EXPECT_NE(ideal.density(), small().idealMask().density());
}

TEST(CactiSimulation, stage_jitter_changes_the_masks_of_each_exposure)
{
    const Simulation sim = small("exposure_ms: 8\neffects: [ { type: stage_jitter, sigma_us: 200 } ]\n");
    const Scene scene = sim.run();
    ASSERT_EQ(scene.measurementMasks.size(), 2u);
    EXPECT_FALSE(sameMats(patternsOf(scene.maskOf(0)), patternsOf(scene.maskOf(1))));
    for (int k = 0; k < 2; k++) {
        // A late or early step mixes in the neighbouring position: a convex combination per pixel.
        expectTransmissionsKept(scene.maskOf(k), sim.idealMask(), 0.05);
        Mat expected;
        sense(scene.groundTruth(k), scene.maskOf(k), expected);
        EXPECT_EQ(norm(expected, scene.coded[k], NORM_INF), 0.0);
    }
    // Without jitter the stage sits at the nominal positions.
    EXPECT_TRUE(sameMats(patternsOf(scene.mask), patternsOf(sim.idealMask())));
    // Zero jitter is no jitter.
    const Simulation still = small("effects: [ { type: stage_jitter, sigma_us: 0 } ]\n");
    EXPECT_TRUE(sameMats(patternsOf(still.seenMask(1)), patternsOf(still.idealMask())));

    // The scene folder keeps each exposure's masks.
    const std::string dir = scratchDir("simulation_jitter_scene");
    scene.save(dir);
    const Scene loaded = Scene::load(dir);
    ASSERT_EQ(loaded.measurementMasks.size(), 2u);
    for (int k = 0; k < 2; k++)
        for (int t = 0; t < 8; t++)
            EXPECT_LE(norm(loaded.maskOf(k).pattern(t), scene.maskOf(k).pattern(t), NORM_INF), 0.5 / 65535 + 1e-7);
    utils::fs::remove_all(dir);
}

TEST(CactiSimulation, the_same_seed_reproduces_the_same_scene)
{
    const std::string effects = "effects: [ shot_noise, read_noise, stage_jitter, quantization ]\n";
    const Scene a = small("seed: 11\n" + effects).run(), b = small("seed: 11\n" + effects).run();
    EXPECT_TRUE(sameMats(a.coded, b.coded));
    EXPECT_TRUE(sameMats(a.frames, b.frames));
    EXPECT_FALSE(sameMats(a.coded, small("seed: 12\n" + effects).run().coded));
    // Exposures draw from their own streams: capturing exposure 1 alone gives run()'s image.
    const Simulation sim = small("seed: 11\n" + effects);
    Mat alone;
    sim.capture(a.groundTruth(1), 1, alone);
    EXPECT_EQ(norm(alone, a.coded[1], NORM_INF), 0.0);
}

TEST(CactiSimulation, vignetting_takes_its_strength_at_the_corners)
{
    // An open aperture (P = T) over a flat scene: the coded image is the light reaching the sensor.
    const Simulation sim = Simulation::parse("source: { type: static, width: 41, height: 33 }\nmeasurements: 1\n"
                                             "frames_per_exposure: 4\nmask: { open: 4 }\n"
                                             "effects: [ { type: vignetting, strength: 0.25 } ]\n");
    const std::vector<Mat> flat = flatFrames(Size(41, 33), 4, 100.f);
    Mat coded;
    sim.capture(flat, 0, coded);
    // The centre (20, 16) keeps everything and a corner (r² = 20² + 16² = 656) loses 25 %; (10, 16),
    // at r² = 100, loses 25 % of 100/656.
    EXPECT_NEAR(coded.at<float>(16, 20), 400.f, 1e-3);
    for (Point corner : {Point(0, 0), Point(40, 0), Point(0, 32), Point(40, 32)})
        EXPECT_NEAR(coded.at<float>(corner), 300.f, 1e-3) << corner;
    EXPECT_NEAR(coded.at<float>(16, 10), 400.0 * (1 - 0.25 * 100.0 / 656.0), 1e-3);
}

TEST(CactiSimulation, dark_offset_is_a_fixed_pattern_over_its_spread)
{
    // No light: the coded image is the offset alone, in the units of the frames (here 1 e- = 0.25).
    const Simulation sim = Simulation::parse("source: { type: static, width: 64, height: 48 }\nmeasurements: 2\n"
                                             "frames_per_exposure: 4\npeak: 100\nsensor: { signal_e: 1600 }\n"
                                             "effects: [ { type: dark_offset, mean_e: 40, spread_e: 8 } ]\n");
    const std::vector<Mat> dark = flatFrames(Size(64, 48), 4, 0.f);
    Mat first, second;
    sim.capture(dark, 0, first);
    sim.capture(dark, 1, second);
    EXPECT_EQ(norm(first, second, NORM_INF), 0.0) << "the pattern is the same in every exposure";
    double lo = 0, hi = 0;
    minMaxLoc(first, &lo, &hi);
    EXPECT_GE(lo, (40 - 4) * 0.25 - 1e-4);
    EXPECT_LE(hi, (40 + 4) * 0.25 + 1e-4);
    EXPECT_GT(hi - lo, 0.9 * 8 * 0.25) << "the offsets should span their spread";
    EXPECT_NEAR(mean(first)[0], 40 * 0.25, 0.05);
}

TEST(CactiSimulation, dust_shades_the_seen_masks_where_it_sits)
{
    const Simulation sim = small("effects: [ { type: dust, at: [ 0.5, 0.25 ], sigma_px: 2, opacity: 0.6 } ]\n");
    const Mask ideal = sim.idealMask(), seen = sim.seenMask(0);
    // At the speck's centre, (32, 12) of 64x48, 60 % of the light is gone; 12 sigma away, none.
    for (int t = 0; t < 8; t++) {
        EXPECT_NEAR(seen.pattern(t).at<float>(12, 32), 0.4f * ideal.pattern(t).at<float>(12, 32), 1e-5) << t;
        EXPECT_NEAR(seen.pattern(t).at<float>(36, 8), ideal.pattern(t).at<float>(36, 8), 1e-5) << t;
    }
    EXPECT_TRUE(throwsWith([] { small("effects: [ { type: dust, at: [ 1.5, 0.2 ] } ]\n"); }, "'effects[0].at'"));
}

TEST(CactiSimulation, write_gives_a_description_that_reproduces_the_simulation)
{
    const Simulation sim = small("seed: 3\neffects: [ fiducials, { type: mask_misregistration, rotation_deg: 0.1 }, "
                                 "mask_motion_blur, stage_jitter, shot_noise, saturation, read_noise, quantization, "
                                 "mask_fabrication_blur, dust, vignetting, dark_offset ]\n");
    FileStorage fs("simulation.yml", FileStorage::WRITE | FileStorage::MEMORY);
    sim.write(fs);
    const Simulation again = Simulation::parse(fs.releaseAndGetString());
    EXPECT_EQ(again.effects(), sim.effects());
    EXPECT_EQ(again.effects().size(), Simulation::effectNames().size());
    EXPECT_TRUE(sameMats(again.run().coded, sim.run().coded));
}

TEST(CactiSimulation, params_in_code_give_the_simulation_of_the_same_description)
{
    const Simulation described = small("seed: 3\neffects: [ shot_noise, { type: read_noise, sigma_e: 5 }, "
                                       "{ type: mask_misregistration, rotation_deg: 0.1 } ]\n");
    Simulation::Params p;
    p.size = Size(64, 48);
    p.measurements = 2;
    p.framesPerExposure = 8;
    p.open = 3;
    p.maskSeed = 5;
    p.seed = 3;
    p.effects = {"read_noise", "mask_misregistration", "shot_noise"};
    p.readNoiseSigmaE = 5;
    p.rotationDeg = 0.1;
    const Simulation built(p);
    EXPECT_EQ(built.effects(), described.effects());
    const Scene a = built.run(), b = described.run();
    EXPECT_TRUE(sameMats(a.coded, b.coded));
    EXPECT_TRUE(sameMats(patternsOf(built.seenMask(0)), patternsOf(described.seenMask(0))));
    // getParams() resolves every default: the same simulation again, and P follows T as described.
    const Simulation again(built.getParams());
    EXPECT_TRUE(sameMats(again.run().coded, a.coded));
    EXPECT_EQ(Simulation(Simulation::Params()).getParams().open, 4) << "round(0.4 T) of T = 10";
    Simulation::Params six;
    six.framesPerExposure = 6;
    EXPECT_EQ(Simulation(six).getParams().open, 2) << "round(0.4 T) of T = 6";
}

TEST(CactiSimulation, bad_params_name_the_key)
{
    Simulation::Params p;
    p.framesPerExposure = 0;
    EXPECT_TRUE(throwsWith([&] { Simulation s(p); }, "'frames_per_exposure' must be in [1, 1024]"));
    p = Simulation::Params();
    p.effects = {"lens_flare"};
    EXPECT_TRUE(throwsWith([&] { Simulation s(p); }, "unknown effect 'lens_flare'"));
    p = Simulation::Params();
    p.effects = {"fiducials"};
    p.fiducialEveryRows = 8;
    p.fiducialArm = 5;
    EXPECT_TRUE(throwsWith([&] { Simulation s(p); }, "'effects[0].arm' must be in [0, 3]"));
    p = Simulation::Params();
    p.design = "checkerboard";
    EXPECT_TRUE(throwsWith([&] { Simulation s(p); }, "mask.design"));
}

TEST(CactiSimulation, mask_effects_are_the_effects_that_change_a_mask)
{
    // Listed alone, an effect changes the ideal or the seen mask exactly when it is a mask effect.
    const std::vector<String> maskEffects = Simulation::maskEffectNames();
    const Simulation plain = small();
    for (const String& e : Simulation::effectNames()) {
        const Simulation one = small(effectLine(e));
        const bool changes = !sameMats(patternsOf(one.idealMask()), patternsOf(plain.idealMask())) ||
                             !sameMats(patternsOf(one.seenMask(1)), patternsOf(plain.seenMask(1)));
        const bool listed = std::find(maskEffects.begin(), maskEffects.end(), e) != maskEffects.end();
        EXPECT_EQ(changes, listed) << e;
    }
}

TEST(CactiSimulation, a_bad_description_names_the_key)
{
    EXPECT_TRUE(throwsWith([] { small(effectLine("lens_flare")); }, "unknown effect 'lens_flare' in 'effects[0].type'"));
    EXPECT_TRUE(throwsWith([] { small("effects: [ { type: read_noise, sigma_e: -2 } ]\n"); },
                           "'effects[0].sigma_e' must be >= 0"));
    EXPECT_TRUE(throwsWith([] { small("sensor: { bit_depth: 0 }\n"); }, "'sensor.bit_depth' must be in [1, 24]"));
    EXPECT_TRUE(throwsWith([] { small("effects: [ { type: read_noise, sigma: 2 } ]\n"); }, "unknown key 'effects[0].sigma'"));
    EXPECT_TRUE(throwsWith([] { small("effects: [ shot_noise, shot_noise ]\n"); }, "listed twice"));
    EXPECT_TRUE(throwsWith([] { Simulation::parse("frames_per_exposure: 0\n"); }, "frames_per_exposure"));
    EXPECT_TRUE(throwsWith([] { small("exposur_ms: 3\n"); }, "unknown key 'exposur_ms'"));
    EXPECT_TRUE(throwsWith([] { Simulation::parse("mask: { design: checkerboard }\n"); }, "mask.design"));
    EXPECT_TRUE(throwsWith([] { small("", "ocean"); }, "source.type"));
    EXPECT_TRUE(throwsWith([] { small("effects: [ { type: stage_jitter, sigma_us: abc } ]\n"); },
                           "'effects[0].sigma_us' must be a number"));
    EXPECT_TRUE(throwsWith([] { Simulation::load("/nonexistent/simulation.yml"); }, "/nonexistent/simulation.yml"));
    EXPECT_TRUE(throwsWith([] { Simulation::parse("source: { type: video }\n"); }, "source.path"));
}

TEST(CactiSimulation, reads_any_image_sequence_or_video_videocapture_opens)
{
    const std::string dir = scratchDir("simulation_video_source");
    utils::fs::createDirectories(dir);
    const std::vector<Mat> frames = randomFrames(Size(40, 32), 17, 8, CV_32F);
    for (int i = 0; i < 17; i++) {
        Mat gray8;
        frames[i].convertTo(gray8, CV_8U);
        Mat bgr;
        cvtColor(gray8, bgr, COLOR_GRAY2BGR);  // colour input becomes gray
        ASSERT_TRUE(imwrite(format("%s/frame_%03d.png", dir.c_str(), i), bgr));
    }
    const Simulation sim = Simulation::parse("source: { type: video, path: \"" + dir +
                                             "/frame_%03d.png\", first_frame: 1 }\n"
                                             "measurements: 2\nframes_per_exposure: 8\n");
    EXPECT_EQ(sim.size(), Size(40, 32));
    std::vector<Mat> read;
    sim.renderFrames(read);
    ASSERT_EQ(read.size(), 16u);
    for (int i = 0; i < 16; i++) {
        Mat expected;
        frames[i + 1].convertTo(expected, CV_8U);
        expected.convertTo(expected, CV_32F);
        EXPECT_EQ(norm(read[i], expected, NORM_INF), 0.0) << i;
    }
    // Too short a video is an error that says how many frames it has.
    EXPECT_TRUE(throwsWith([&] {
        Simulation::parse("source: { type: video, path: \"" + dir + "/frame_%03d.png\" }\nmeasurements: 3\n"
                          "frames_per_exposure: 8\n").renderFrames(read);
    }, "has 17 frames"));

    // A video file: Motion-JPEG in AVI, which OpenCV writes and reads without external codecs.
    const std::string avi = dir + "/scene.avi";
    {
        VideoWriter writer(avi, VideoWriter::fourcc('M', 'J', 'P', 'G'), 300, Size(40, 32), false);
        ASSERT_TRUE(writer.isOpened());
        for (const Mat& f : frames) {
            Mat gray8;
            f.convertTo(gray8, CV_8U);
            writer.write(gray8);
        }
    }
    std::vector<Mat> decoded;
    Simulation::parse("source: { type: video, path: \"" + avi + "\" }\nmeasurements: 2\nframes_per_exposure: 8\n")
        .renderFrames(decoded);
    ASSERT_EQ(decoded.size(), 16u);
    // JPEG is lossy, and uniform noise is its worst case; the frames must still be these frames.
    for (int i = 0; i < 16; i++) {
        EXPECT_EQ(decoded[i].size(), Size(40, 32));
        EXPECT_GT(PSNR(decoded[i], frames[i], 255), 20.0) << i;
        EXPECT_LT(PSNR(decoded[i], frames[i + 1], 255), 15.0) << i;
    }

    // A scene folder is a source too; resized on request.
    const std::string folder = dir + "/scene";
    small().run().save(folder);
    const Simulation fromFolder = Simulation::parse("source: { type: scene_folder, path: \"" + folder +
                                                    "\", width: 32, height: 24 }\nmeasurements: 1\n"
                                                    "frames_per_exposure: 8\n");
    fromFolder.renderFrames(read);
    ASSERT_EQ(read.size(), 8u);
    EXPECT_EQ(read[0].size(), Size(32, 24));
    utils::fs::remove_all(dir);
}

TEST(CactiSimulation, project_mask_with_nothing_moving_is_the_design)
{
    const Mask design = Mask::shiftedNormalized(Size(40, 30), 6, 2, 9);
    const Mask same = projectMask(design, design.size(), Point(5, 0));
    EXPECT_TRUE(sameMats(patternsOf(same), patternsOf(design)));
    EXPECT_TRUE(same.isShifted());
    const Mask slm = Mask::slmRandom(Size(40, 30), 6, 0.0, 9);
    EXPECT_TRUE(sameMats(patternsOf(projectMask(slm, slm.size(), Point(0, 0))), patternsOf(slm)));
    StageMotion late;
    late.triggerDelays = std::vector<double>(7, 0.25);  // every pulse a quarter sub-frame late
    const Mask lagged = projectMask(design, design.size(), Point(5, 0), MaskGeometry(), late);
    for (int t = 1; t < 6; t++) {
        const Mat expected = 0.25 * design.pattern(t - 1) + 0.75 * design.pattern(t);
        EXPECT_LE(norm(lagged.pattern(t), expected, NORM_INF), 1e-6);
    }
}

}  // namespace
}  // namespace opencv_test
