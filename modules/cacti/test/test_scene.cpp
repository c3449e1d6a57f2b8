// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "test_precomp.hpp"

#include <opencv2/core/utils/filesystem.hpp>

namespace opencv_test {
namespace {

Scene smallScene()
{
    std::vector<Mat> frames;
    renderPlayingCardScene(Size(48, 40), 12, 6, 5.0, 2, frames);
    for (Mat& f : frames) {  // 8-bit ground truth, as the folder format stores it
        Mat q;
        f.convertTo(q, CV_8U);
        q.convertTo(f, CV_32F);
    }
    return Scene::fromFrames(frames, Mask::shiftedNormalized(Size(48, 40), 6, 2, 1), "small");
}

TEST(CactiScene, from_frames_codes_each_group_of_T)
{
    const Scene s = smallScene();
    ASSERT_EQ(s.measurements(), 2);
    ASSERT_EQ(s.framesPerMeasurement(), 6);
    for (int k = 0; k < 2; k++) {
        Mat expected;
        sense(s.groundTruth(k), s.mask, expected);
        EXPECT_EQ(norm(expected, s.measurement(k), NORM_INF), 0.0);
    }
    EXPECT_TRUE(throwsWith(
        [] { Scene::fromFrames(randomFrames(Size(8, 8), 5, 1), Mask::slmRandom(Size(8, 8), 3), "x"); },
        "multiple of the mask's T"));
}

TEST(CactiScene, folder_round_trip_is_exact_for_binary_masks_and_8_bit_frames)
{
    const std::string dir = scratchDir("cacti_test_scene");
    const Scene s = smallScene();
    s.save(dir);
    const Scene back = Scene::load(dir);
    EXPECT_EQ(back.name, "small");
    EXPECT_EQ(back.measurements(), 2);
    EXPECT_EQ(back.framesPerMeasurement(), 6);
    EXPECT_EQ(back.size(), Size(48, 40));
    EXPECT_EQ(back.peak, 255.0);
    ASSERT_TRUE(back.hasGroundTruth());
    for (int t = 0; t < 6; t++)
        EXPECT_EQ(norm(back.mask.pattern(t), s.mask.pattern(t), NORM_INF), 0.0);
    for (size_t i = 0; i < s.frames.size(); i++)
        EXPECT_EQ(norm(back.frames[i], s.frames[i], NORM_INF), 0.0);
    for (int k = 0; k < 2; k++)  // integer frames times a binary mask: exact integers in 16 bits
        EXPECT_EQ(norm(back.measurement(k), s.measurement(k), NORM_INF), 0.0);
    utils::fs::remove_all(dir);
}

TEST(CactiScene, frames_above_8_bits_are_saved_in_16)
{
    const std::string dir = scratchDir("cacti_test_scene12");
    std::vector<Mat> frames;
    for (int i = 0; i < 4; i++)
        frames.push_back(Mat(16, 20, CV_32F, Scalar(1000 * i + 7)));
    Scene::fromFrames(frames, Mask::shiftedNormalized(Size(20, 16), 4, 2, 1), "12-bit", 4095).save(dir);
    const Scene back = Scene::load(dir);
    EXPECT_EQ(back.peak, 4095.0);
    for (int i = 0; i < 4; i++)
        EXPECT_EQ(norm(back.frames[i], frames[i], NORM_INF), 0.0) << i;
    utils::fs::remove_all(dir);
}

TEST(CactiScene, a_capture_without_ground_truth_loads)
{
    const std::string dir = scratchDir("cacti_test_capture");
    Scene s = smallScene();
    s.frames.clear();
    s.save(dir);
    const Scene back = Scene::load(dir);
    EXPECT_FALSE(back.hasGroundTruth());
    EXPECT_EQ(back.measurements(), 2);
    utils::fs::remove_all(dir);
}

TEST(CactiScene, broken_folders_name_the_problem)
{
    const std::string dir = scratchDir("cacti_test_broken");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "is not a scene folder"));
    smallScene().save(dir);
    const std::string manifest = dir + "/scene.yml";

    std::string text;
    {
        std::ifstream in(manifest);
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    auto rewrite = [&](const std::string& from, const std::string& to) {
        std::string t = text;
        const size_t at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        t.replace(at, from.size(), to);
        std::ofstream(manifest) << t;
    };

    rewrite("measurements: 2", "");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "missing the key 'measurements'"));
    rewrite("measurements: 2", "measurements: 3");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "meas_02.png"));
    rewrite("cols: 48", "cols: 50");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "manifest says 50x40"));
    rewrite("meas_pattern: \"meas_%02d.png\"", "meas_pattern: \"meas_%s.png\"");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "other than an integer"));
    rewrite("frames_per_measurement: 6", "frames_per_measurement: [");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "cannot parse scene manifest"));
    std::ofstream(manifest) << text;
    imwrite(dir + "/mask_03.png", Mat(40, 48, CV_8UC3, Scalar::all(255)));
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "mask_03.png' has 3 channels"));
    utils::fs::remove_all(dir);
}

}  // namespace
}  // namespace opencv_test
