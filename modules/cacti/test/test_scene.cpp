// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "test_precomp.hpp"

#include <opencv2/core/utils/filesystem.hpp>

#include <matio.h>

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

// ---- The benchmark's MATLAB files, written here by libmatio itself --------------------------------

// Writes @p frames (H×W each, of OpenCV depth @p depth) as the H×W×N MATLAB array @p name.
void writeMatArray(mat_t* file, const char* name, const std::vector<Mat>& frames, int depth, bool logical = false)
{
    const int H = frames[0].rows, W = frames[0].cols, N = (int)frames.size();
    const matio_classes c = depth == CV_64F ? MAT_C_DOUBLE : depth == CV_16U ? MAT_C_UINT16 : MAT_C_UINT8;
    const matio_types t = depth == CV_64F ? MAT_T_DOUBLE : depth == CV_16U ? MAT_T_UINT16 : MAT_T_UINT8;
    std::vector<uchar> data((size_t)H * W * N * CV_ELEM_SIZE1(depth));
    for (int n = 0; n < N; n++) {
        Mat f;
        frames[n].convertTo(f, depth);
        // MATLAB is column-major: element (r, c, n) at r + H·(c + W·n).
        Mat columnMajor(W, H, depth, data.data() + (size_t)n * H * W * CV_ELEM_SIZE1(depth));
        transpose(f, columnMajor);
    }
    size_t dims[3] = {(size_t)H, (size_t)W, (size_t)N};
    matvar_t* v = Mat_VarCreate(name, c, t, N > 1 ? 3 : 2, dims, data.data(), logical ? MAT_F_LOGICAL : 0);
    ASSERT_TRUE(v != nullptr);
    EXPECT_EQ(Mat_VarWrite(file, v, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(v);
}

TEST(CactiScene, benchmark_mat_files_load_like_a_scene_folder)
{
    // Frames whose value encodes (row, column, frame), so a transposed or reordered read shows.
    const Size size(7, 5);
    const int T = 3, K = 2;
    std::vector<Mat> orig;
    for (int n = 0; n < K * T; n++) {
        Mat f(size, CV_32F);
        for (int r = 0; r < size.height; r++)
            for (int c = 0; c < size.width; c++)
                f.at<float>(r, c) = (float)(r + 10 * c + 100 * n) / 4;
        orig.push_back(f);
    }
    const Mask mask = Mask::slmRandom(size, T, 0.0, 4);
    const Scene truth = Scene::fromFrames(orig, mask, "truth");
    std::vector<Mat> patterns;
    mask.patterns(patterns);
    const std::string file = "cacti_test_scene.mat";
    {
        mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
        ASSERT_TRUE(mat != nullptr);
        writeMatArray(mat, "meas", truth.coded, CV_64F);
        writeMatArray(mat, "mask", patterns, CV_8U, true);
        writeMatArray(mat, "orig", orig, CV_64F);
        Mat_Close(mat);
    }
    const Scene s = Scene::load(file);
    EXPECT_EQ(s.name, "cacti_test_scene");
    EXPECT_EQ(s.peak, 255.0);
    ASSERT_EQ(s.measurements(), K);
    ASSERT_EQ(s.framesPerMeasurement(), T);
    ASSERT_EQ(s.size(), size);
    for (int k = 0; k < K; k++)
        EXPECT_EQ(norm(s.coded[k], truth.coded[k], NORM_INF), 0) << "meas " << k;
    for (int t = 0; t < T; t++)
        EXPECT_EQ(norm(s.mask.pattern(t), mask.pattern(t), NORM_INF), 0) << "mask " << t;
    ASSERT_EQ(s.frames.size(), orig.size());
    for (size_t n = 0; n < orig.size(); n++)
        EXPECT_EQ(norm(s.frames[n], orig[n], NORM_INF), 0) << "orig " << n;
    std::remove(file.c_str());
}

TEST(CactiScene, benchmark_mat_files_name_the_variable_that_is_wrong)
{
    const Size size(6, 4);
    const std::vector<Mat> two(2, Mat(size, CV_32F, Scalar(1))), three(3, Mat(size, CV_32F, Scalar(1)));
    const std::string file = "cacti_test_bad.mat";
    auto write = [&](const std::function<void(mat_t*)>& body) {
        mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
        ASSERT_TRUE(mat != nullptr);
        body(mat);
        Mat_Close(mat);
    };
    write([&](mat_t* m) { writeMatArray(m, "mask", three, CV_8U); });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "has no variable 'meas'"));
    write([&](mat_t* m) {
        writeMatArray(m, "meas", two, CV_64F);
        writeMatArray(m, "mask", std::vector<Mat>(3, Mat(Size(5, 4), CV_32F, Scalar(1))), CV_8U);
    });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "'mask' is 4×5 per sub-frame, but 'meas' is 4×6"));
    write([&](mat_t* m) {
        writeMatArray(m, "meas", two, CV_64F);
        writeMatArray(m, "mask", three, CV_8U);
        writeMatArray(m, "orig", three, CV_64F);
    });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "'orig' is 4×6×3, but 'meas' and 'mask' call for 4×6×6"));
    write([&](mat_t* m) {
        writeMatArray(m, "meas", two, CV_64F);
        writeMatArray(m, "mask", std::vector<Mat>(3, Mat(size, CV_32F, Scalar(255))), CV_8U);
    });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "'mask': "));
    write([&](mat_t* m) {
        size_t dims[2] = {1, 4};
        char text[] = "meas";
        matvar_t* v = Mat_VarCreate("meas", MAT_C_CHAR, MAT_T_UINT8, 2, dims, text, 0);
        Mat_VarWrite(m, v, MAT_COMPRESSION_NONE);
        Mat_VarFree(v);
        writeMatArray(m, "mask", three, CV_8U);
    });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "'meas' is a char array"));
    write([&](mat_t* m) {
        std::vector<Mat> nan = two;
        nan[1] = nan[1].clone();
        nan[1].at<float>(2, 3) = std::numeric_limits<float>::quiet_NaN();
        writeMatArray(m, "meas", nan, CV_64F);
        writeMatArray(m, "mask", three, CV_8U);
    });
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat(file); }, "'meas' holds NaN or Inf (frame 2)"));
    std::remove(file.c_str());
    EXPECT_TRUE(throwsWith([&] { Scene::loadMat("/nonexistent/x.mat"); }, "cannot open the MAT-file '/nonexistent/x.mat'"));
}

}  // namespace
}  // namespace opencv_test
