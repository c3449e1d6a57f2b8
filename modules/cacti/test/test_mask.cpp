// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <cstdio>
#include <fstream>

#include "test_precomp.hpp"

#include <opencv2/core/utils/filesystem.hpp>

namespace opencv_test {
namespace {

// Counts, per pixel, the sub-frames in which the pixel is open.
Mat openCount(const Mask& m)
{
    Mat count = Mat::zeros(m.size(), CV_32F);
    for (int t = 0; t < m.frames(); t++)
        count += m.pattern(t);
    return count;
}

bool isBinary(const Mask& m)
{
    for (int t = 0; t < m.frames(); t++) {
        const Mat p = m.pattern(t);
        Mat notBinary = (p != 0) & (p != 1);
        if (countNonZero(notBinary) > 0)
            return false;
    }
    return true;
}

TEST(CactiMask, normalized_designs_open_every_pixel_exactly_P_of_T)
{
    for (int T : {1, 5, 10, 16})
        for (int P : {1, T / 2 + 1, T}) {
            if (P > T || P < 1)
                continue;
            for (const Mask& m : {Mask::slmNormalized(Size(37, 23), T, P, 5),
                                  Mask::shiftedNormalized(Size(37, 23), T, P, 5)}) {
                ASSERT_EQ(m.frames(), T);
                ASSERT_EQ(m.size(), Size(37, 23));
                EXPECT_TRUE(isBinary(m));
                double lo, hi;
                minMaxLoc(openCount(m), &lo, &hi);
                EXPECT_EQ(lo, P) << "T=" << T << " P=" << P << (m.isShifted() ? " shifted" : " slm");
                EXPECT_EQ(hi, P) << "T=" << T << " P=" << P << (m.isShifted() ? " shifted" : " slm");
            }
        }
}

TEST(CactiMask, shifted_patterns_move_one_column_right_per_sub_frame)
{
    for (const Mask& m :
         {Mask::shiftedRandom(Size(41, 17), 8, 0.0, 11), Mask::shiftedNormalized(Size(41, 17), 8, 3, 12)}) {
        ASSERT_TRUE(m.isShifted());
        EXPECT_EQ(m.data().size(), Size(41 + 8 - 1, 17)) << "one native pattern, not T copies";
        for (int t = 0; t + 1 < m.frames(); t++) {
            const Mat a = m.pattern(t), b = m.pattern(t + 1);
            // M_{t+1}(r, c) = M_t(r, c - 1)
            EXPECT_EQ(norm(b.colRange(1, b.cols), a.colRange(0, a.cols - 1), NORM_INF), 0.0) << "t=" << t;
        }
    }
}

// A back sweep: the mask moves one column left per sub-frame, and reversing twice is the identity.
TEST(CactiMask, reversed_mask_is_the_back_sweep)
{
    const Mask m = Mask::shiftedNormalized(Size(23, 9), 6, 2, 5);
    const Mask r = m.reversed();
    ASSERT_EQ(r.frames(), 6);
    ASSERT_EQ(r.size(), m.size());
    for (int t = 0; t < 6; t++)
        EXPECT_EQ(norm(r.pattern(t), m.pattern(5 - t), NORM_INF), 0.0) << "t=" << t;
    for (int t = 0; t + 1 < 6; t++) {
        const Mat a = r.pattern(t), b = r.pattern(t + 1);
        // M'_{t+1}(r, c) = M'_t(r, c + 1)
        EXPECT_EQ(norm(b.colRange(0, b.cols - 1), a.colRange(1, a.cols), NORM_INF), 0.0) << "t=" << t;
    }
    const Mask rr = r.reversed();
    for (int t = 0; t < 6; t++)
        EXPECT_EQ(norm(rr.pattern(t), m.pattern(t), NORM_INF), 0.0) << "t=" << t;
    EXPECT_THROW(Mask().reversed(), cv::Exception);
}

TEST(CactiMask, shifted_normalized_rows_are_random_not_identical)
{
    const Mask m = Mask::shiftedNormalized(Size(64, 64), 10, 4, 3);
    int distinct = 0;
    const Mat n = m.data();
    for (int r = 1; r < n.rows; r++)
        distinct += norm(n.row(r), n.row(0), NORM_L1) > 0;
    EXPECT_GT(distinct, 50);
}

TEST(CactiMask, random_density_matches_the_threshold)
{
    for (double threshold : {-1.0, 0.0, 0.5, 1.5}) {
        const double expected = 0.5 * std::erfc(threshold / std::sqrt(2.0));
        for (const Mask& m : {Mask::slmRandom(Size(200, 150), 6, threshold, 21),
                              Mask::shiftedRandom(Size(400, 300), 6, threshold, 22)}) {
            EXPECT_TRUE(isBinary(m));
            // 180k (or 120k independent) Bernoulli draws: the standard error is below 0.0015.
            EXPECT_NEAR(m.density(), expected, 0.006) << "threshold " << threshold;
        }
    }
}

TEST(CactiMask, designs_are_reproducible_from_the_seed)
{
    for (int d = Mask::SLM_RANDOM; d <= Mask::SHIFTED_NORMALIZED; d++) {
        const double parameter = (d == Mask::SLM_NORMALIZED || d == Mask::SHIFTED_NORMALIZED) ? 3 : 0.1;
        const Mask a = Mask::design(d, Size(30, 20), 7, parameter, 42);
        const Mask b = Mask::design(d, Size(30, 20), 7, parameter, 42);
        const Mask c = Mask::design(d, Size(30, 20), 7, parameter, 43);
        EXPECT_EQ(norm(a.data(), b.data(), NORM_INF), 0.0) << "design " << d;
        EXPECT_GT(norm(a.data(), c.data(), NORM_L1), 0.0) << "design " << d;
    }
}

TEST(CactiMask, yaml_round_trip_keeps_layout_and_values)
{
    const std::string file = utils::fs::join(utils::fs::getcwd(), "cacti_test_mask.yml");
    for (const auto& kind : allMaskKinds(Size(13, 9), 5)) {
        kind.second.save(file);
        const Mask back = Mask::load(file);
        EXPECT_EQ(back.isShifted(), kind.second.isShifted()) << kind.first;
        EXPECT_EQ(back.frames(), 5);
        EXPECT_EQ(back.size(), Size(13, 9));
        EXPECT_EQ(norm(back.data(), kind.second.data(), NORM_INF), 0.0) << kind.first;
    }
    std::remove(file.c_str());
}

TEST(CactiMask, streams_into_and_out_of_FileStorage_like_an_OpenCV_type)
{
    const Mask m = Mask::shiftedNormalized(Size(11, 7), 4, 2, 3);
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    out << "mask" << m << "after" << 5;
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    Mask back;
    in["mask"] >> back;
    EXPECT_TRUE(back.isShifted());
    EXPECT_EQ(norm(back.data(), m.data(), NORM_INF), 0.0);
    EXPECT_EQ((int)in["after"], 5);
    Mask fallback;
    read(in["absent"], fallback, m);
    EXPECT_EQ(fallback.frames(), 4);
}

TEST(CactiMask, png_stack_round_trip_and_float_measured_masks)
{
    const std::string dir = utils::fs::join(utils::fs::getcwd(), "cacti_test_mask_png");
    utils::fs::createDirectories(dir);
    const std::string pattern = dir + "/m_%02d.png";
    const Mask binary = Mask::shiftedNormalized(Size(21, 11), 6, 2, 8);
    binary.saveImages(pattern);
    const Mask back = Mask::loadImages(pattern, 6);
    for (int t = 0; t < 6; t++)
        EXPECT_EQ(norm(back.pattern(t), binary.pattern(t), NORM_INF), 0.0) << t;
    // Read back from files, a translated stack is recognised and stored as one native pattern.
    ASSERT_TRUE(back.isShifted());
    EXPECT_EQ(norm(back.data(), binary.data(), NORM_INF), 0.0);
    const Mask slm = Mask::slmNormalized(Size(21, 11), 6, 2, 8);
    slm.saveImages(pattern);
    EXPECT_FALSE(Mask::loadImages(pattern, 6).isShifted());

    // A calibrated mask is float and non-binary; 16-bit PNGs keep it to 1/65535.
    const Mask measured = allMaskKinds(Size(21, 11), 6).back().second;
    measured.saveImages(pattern, 65535);
    const Mask measuredBack = Mask::loadImages(pattern, 6, 65535);
    EXPECT_FALSE(isBinary(measuredBack));
    for (int t = 0; t < 6; t++)
        EXPECT_LE(norm(measuredBack.pattern(t), measured.pattern(t), NORM_INF), 0.5 / 65535 + 1e-7) << t;
    utils::fs::remove_all(dir);
}

TEST(CactiMask, bad_arguments_name_the_problem)
{
    EXPECT_TRUE(throwsWith([] { Mask::slmNormalized(Size(8, 8), 0, 1); }, "T must be at least 1"));
    EXPECT_TRUE(throwsWith([] { Mask::shiftedNormalized(Size(8, 8), 0, 1); }, "T must be at least 1"));
    EXPECT_TRUE(throwsWith([] { Mask::slmRandom(Size(8, 8), 0); }, "T must be at least 1"));
    EXPECT_TRUE(throwsWith([] { Mask::shiftedNormalized(Size(8, 8), 4, 5); }, "must not exceed T"));
    EXPECT_TRUE(throwsWith([] { Mask::slmNormalized(Size(8, 8), 4, 5); }, "must not exceed T"));
    EXPECT_TRUE(throwsWith([] { Mask::shiftedNormalized(Size(8, 8), 4, 0); }, "must be at least 1"));
    EXPECT_TRUE(throwsWith([] { Mask::slmNormalized(Size(0, 8), 4, 2); }, "width must be positive"));
    EXPECT_TRUE(throwsWith([] { Mask::design(7, Size(8, 8), 4, 2); }, "unknown mask design"));
    EXPECT_TRUE(
        throwsWith([] { Mask::design(Mask::SLM_NORMALIZED, Size(8, 8), 4, 2.5); }, "must be an integer"));
    EXPECT_TRUE(throwsWith([] { Mask::slmRandom(Size(8, 8), 3, std::nan("")); }, "threshold must be finite"));
    EXPECT_TRUE(throwsWith([] { Mask::fromPatterns(std::vector<Mat>{Mat(4, 4, CV_32F, Scalar(2))}); },
                           "outside 0..1"));
    EXPECT_TRUE(throwsWith([] { Mask::fromPatterns(std::vector<Mat>{Mat(4, 4, CV_8UC3, Scalar(1))}); },
                           "single-channel"));
    EXPECT_TRUE(throwsWith(
        [] {
            Mask::fromPatterns(std::vector<Mat>{Mat(4, 4, CV_32F, Scalar(0)), Mat(5, 4, CV_32F, Scalar(0))});
        },
        "same size"));
    EXPECT_TRUE(throwsWith([] { Mask::fromPatterns(std::vector<Mat>()); }, "at least one pattern"));
    EXPECT_TRUE(throwsWith([] { Mask().pattern(0); }, "out of range"));
    EXPECT_TRUE(
        throwsWith([] { Mask::loadImages("/nonexistent/m_%02d.png", 3); }, "cannot read mask pattern"));
    EXPECT_TRUE(throwsWith([] { Mask::loadImages("/tmp/m_%s.png", 3); }, "other than an integer"));
    EXPECT_TRUE(throwsWith([] { Mask::loadImages("/tmp/m.png", 3); }, "exactly one integer conversion"));
}

TEST(CactiMask, corrupt_or_incomplete_yaml_is_rejected_with_a_message)
{
    const std::string file = utils::fs::join(utils::fs::getcwd(), "cacti_test_corrupt.yml");
    auto writeText = [&](const std::string& text) { std::ofstream(file) << text; };

    writeText("%YAML:1.0\n---\ncacti_mask: { layout: shifted, frames: 3, rows: [unterminated\n");
    EXPECT_TRUE(throwsWith([&] { Mask::load(file); }, "cannot load a mask from"));

    writeText("%YAML:1.0\n---\ncacti_mask:\n  layout: shifted\n  frames: 3\n  rows: 4\n");
    EXPECT_TRUE(throwsWith([&] { Mask::load(file); }, "missing the key 'cols'"));

    writeText("%YAML:1.0\n---\nsomething_else: 1\n");
    EXPECT_TRUE(throwsWith([&] { Mask::load(file); }, "must be a map"));

    writeText("%YAML:1.0\n---\ncacti_mask:\n  layout: diagonal\n  frames: 2\n  rows: 1\n  cols: 1\n"
              "  data: !!opencv-matrix\n    rows: 1\n    cols: 2\n    dt: f\n    data: [ 0., 1. ]\n");
    EXPECT_TRUE(throwsWith([&] { Mask::load(file); }, "expected 'shifted' or 'stack'"));

    writeText("%YAML:1.0\n---\ncacti_mask:\n  layout: shifted\n  frames: 3\n  rows: 1\n  cols: 2\n"
              "  data: !!opencv-matrix\n    rows: 1\n    cols: 2\n    dt: f\n    data: [ 0., 1. ]\n");
    EXPECT_TRUE(throwsWith([&] { Mask::load(file); }, "needs 4x1"));

    EXPECT_TRUE(throwsWith([&] { Mask::load("/nonexistent/mask.yml"); }, "cannot open mask file"));
    std::remove(file.c_str());
}

TEST(CactiMaskDesign, defaults_are_the_documented_ones)
{
    // round(0.4 T), at least 1: worked by hand.
    const int T[] = {1, 2, 3, 5, 8, 9, 10, 16};
    const int P[] = {1, 1, 1, 2, 3, 4, 4, 6};
    for (int i = 0; i < 8; i++)
        EXPECT_EQ(MaskDesign::defaultOpen(T[i]), P[i]) << "T = " << T[i];
    // 8 + ceil(0.04 max): 8 + ceil(10.24) and 8 + ceil(76.8).
    EXPECT_EQ(MaskDesign::defaultMargin(Size(256, 256)), 19);
    EXPECT_EQ(MaskDesign::defaultMargin(Size(1920, 1080)), 85);
    const MaskDesign d(Size(64, 48));
    EXPECT_EQ(d.kind, Mask::SHIFTED_NORMALIZED);
    EXPECT_EQ(d.frames, 10);
    EXPECT_EQ(d.open, 4);
    EXPECT_EQ(d.seed, 7u);
    EXPECT_EQ(d.margin, 8 + 3);
    EXPECT_EQ(MaskDesign::designKind("slm_normalized"), (int)Mask::SLM_NORMALIZED);
    EXPECT_TRUE(throwsWith([] { MaskDesign::designKind("checkerboard"); }, "shifted_normalized"));
}

TEST(CactiMaskDesign, the_sensor_mask_is_the_print_under_the_sensor)
{
    for (int kind : {(int)Mask::SLM_NORMALIZED, (int)Mask::SHIFTED_NORMALIZED, (int)Mask::SHIFTED_RANDOM}) {
        MaskDesign d(Size(40, 30));
        d.kind = kind;
        d.frames = 6;
        d.open = 2;
        d.fiducialSpacing = 16;
        d.fiducialArm = 2;
        const Mask printed = d.printedMask(), onSensor = d.sensorMask();
        ASSERT_EQ(printed.size(), Size(40 + 2 * d.margin, 30 + 2 * d.margin));
        ASSERT_EQ(onSensor.size(), Size(40, 30));
        ASSERT_EQ(onSensor.isShifted(), printed.isShifted());
        for (int t = 0; t < 6; t++)
            EXPECT_EQ(norm(onSensor.pattern(t), printed.pattern(t)(Rect(d.margin, d.margin, 40, 30)), NORM_INF), 0)
                << MaskDesign::designName(kind) << " t = " << t;
        EXPECT_EQ(norm(d.sensorMask(printed).data(), onSensor.data(), NORM_INF), 0) << MaskDesign::designName(kind);
        EXPECT_TRUE(throwsWith([&] { d.sensorMask(onSensor); }, "takes this design's printedMask()"));
    }
}

TEST(CactiMaskDesign, design_files_round_trip_and_refuse_what_they_do_not_design)
{
    MaskDesign d(Size(32, 24));
    d.kind = Mask::SLM_RANDOM;
    d.frames = 5;
    d.threshold = 0.3;
    d.seed = 123456789012345ull;
    d.fiducialSpacing = 8;
    d.fiducialArm = 1;
    const std::string file = "cacti_test_design.yml";
    d.save(file);
    const MaskDesign back = MaskDesign::load(file);
    EXPECT_EQ(back.kind, d.kind);
    EXPECT_EQ(back.sensor, d.sensor);
    EXPECT_EQ(back.frames, 5);
    EXPECT_EQ(back.threshold, 0.3);
    EXPECT_EQ(back.seed, d.seed);
    EXPECT_EQ(back.margin, d.margin);
    EXPECT_EQ(norm(Mask::load(file).data(), d.printedMask().data(), NORM_INF), 0) << "Mask::load reads the print";
    // A print edited after the fact no longer matches its parameters.
    {
        std::vector<Mat> p;
        d.printedMask().patterns(p);
        for (Mat& m : p)
            m = m.clone();
        p[2].at<float>(3, 4) = 1 - p[2].at<float>(3, 4);
        FileStorage fs(file, FileStorage::WRITE);
        fs << "cacti_mask" << "{";
        Mask::fromPatterns(p).write(fs);
        fs << "}" << "cacti_mask_design" << "{";
        d.write(fs);
        fs << "}";
    }
    EXPECT_TRUE(throwsWith([&] { MaskDesign::load(file); }, "differs from the mask its parameters design"));
    {
        FileStorage fs(file, FileStorage::WRITE);
        fs << "cacti_mask_design" << "{";
        d.write(fs);
        fs << "sensor_depth" << 3 << "}";
    }
    EXPECT_TRUE(throwsWith([&] { MaskDesign::load(file); }, "unknown key 'sensor_depth'"));
    std::remove(file.c_str());
    MaskDesign bad(Size(32, 24));
    bad.margin = -1;
    EXPECT_TRUE(throwsWith([&] { bad.printedMask(); }, "'margin' is -1 cells"));
    bad = MaskDesign(Size(32, 24));
    bad.open = 11;
    EXPECT_TRUE(throwsWith([&] { bad.printedMask(); }, "must not exceed T"));
}

}  // namespace
}  // namespace opencv_test
