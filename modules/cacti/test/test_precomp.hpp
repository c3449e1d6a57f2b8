// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_TEST_PRECOMP_HPP
#define OPENCV_CACTI_TEST_PRECOMP_HPP

#include <functional>
#include <string>
#include <vector>

#ifdef __OPENCV_BUILD
#include "opencv2/ts.hpp"
#else
// Debian ships no opencv_ts: the standalone build uses GoogleTest directly.
#include <gtest/gtest.h>
#endif

#include <opencv2/cacti.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgproc.hpp>

namespace opencv_test {
namespace {

using namespace cv;
using namespace cv::cacti;

//! Runs @p f and checks that it throws a cv::Exception whose message contains @p needle.
inline ::testing::AssertionResult throwsWith(const std::function<void()>& f, const std::string& needle)
{
    try {
        f();
    } catch (const cv::Exception& e) {
        if (e.what() && std::string(e.what()).find(needle) != std::string::npos)
            return ::testing::AssertionSuccess();
        return ::testing::AssertionFailure()
               << "threw, but the message lacks '" << needle << "': " << e.what();
    } catch (const std::exception& e) {
        return ::testing::AssertionFailure() << "threw a non-cv exception: " << e.what();
    }
    return ::testing::AssertionFailure() << "did not throw (expected a message with '" << needle << "')";
}

//! An empty directory @p name under the working directory (ctest runs each test in the build tree).
inline std::string scratchDir(const std::string& name)
{
    const std::string dir = utils::fs::join(utils::fs::getcwd(), name);
    utils::fs::remove_all(dir);
    return dir;
}

//! T random frames in 0..255, CV_32F.
inline std::vector<Mat> randomFrames(Size size, int T, uint64 seed, int depth = CV_32F)
{
    RNG rng(seed);
    std::vector<Mat> frames(T);
    for (Mat& f : frames) {
        f.create(size, CV_MAKETYPE(depth, 1));
        rng.fill(f, RNG::UNIFORM, 0, 255);
    }
    return frames;
}

//! Σ over all frames of <a_t, b_t>, in double.
inline double dot(const std::vector<Mat>& a, const std::vector<Mat>& b)
{
    double s = 0;
    for (size_t t = 0; t < a.size(); t++)
        s += a[t].dot(b[t]);
    return s;
}

//! All four designs at one size, plus a non-binary stack like a measured calibration.
inline std::vector<std::pair<std::string, Mask>> allMaskKinds(Size size, int T)
{
    RNG rng(99);
    std::vector<Mat> measured(T);
    for (Mat& m : measured) {
        m.create(size, CV_32F);
        rng.fill(m, RNG::UNIFORM, 0.0, 1.0);
    }
    return {{"slm-random", Mask::slmRandom(size, T, 0.3, 1)},
            {"slm-normalized", Mask::slmNormalized(size, T, std::max(1, T / 2), 2)},
            {"shifted-random", Mask::shiftedRandom(size, T, -0.2, 3)},
            {"shifted-normalized", Mask::shiftedNormalized(size, T, std::max(1, T * 4 / 10), 4)},
            {"measured", Mask::fromPatterns(measured)}};
}

//! T frames of the built-in card scene, coded with @p mask.
struct CodedScene
{
    std::vector<Mat> truth;
    Mask mask;
    Mat coded;
};

inline CodedScene cardScene(Size size, int T, double motion, const Mask& mask, uint64 seed = 3)
{
    CodedScene s;
    renderPlayingCardScene(size, T, T, motion, seed, s.truth);
    s.mask = mask;
    sense(s.truth, mask, s.coded);
    return s;
}

inline std::vector<Mat> solve(Ptr<Solver> solver, const Mat& coded, const Mask& mask)
{
    std::vector<Mat> x;
    solver->reconstruct(coded, mask, x);
    return x;
}

/* The parameter settings of solver @p name that the per-solver property suites (CactiAllSolvers,
   Stability) run besides its defaults, the first entry (""): each takes a code path that the
   defaults do not reach. */
//! One of the small networks in test/models (make_test_models.py writes them).
inline std::string testModelPath(const std::string& name)
{
    return std::string(CACTI_TEST_MODELS) + "/" + name + ".onnx";
}

/* A short solve of DeSCI that still takes every step: a GAP-TV start, two matchings and four
   iterations from a lower σ, with 4×4 patches in groups of 16. At its defaults (20 iterations of
   6×6 patches in groups of 60) one solve of a 64×64 test scene takes seconds, and the property
   suites run hundreds; test_desci.cpp runs the defaults. */
const char* const kShortDeSCI = "tv_iterations=10,patch_size=4,patch_step=2,group_size=16,search_radius=6,"
                                "sigma_start=0.1,sigma_decay=0.7,match_period=2,stop.max_iterations=4";

/* Solver::create(@p name), given what it needs before it can reconstruct (getMissingKey()): for
   pnp-dnn, the test network that takes the 3×3 mean of each frame (and ignores its σ map); for
   desci, kShortDeSCI. */
inline Ptr<Solver> createReadySolver(const std::string& name)
{
    Ptr<Solver> solver = Solver::create(name);
    const String missing = solver->getMissingKey();
    if (missing == "denoiser.model")
        setSolverParameters(*solver, "denoiser.model=" + testModelPath("box_mean"));
    if (name == "desci")
        setSolverParameters(*solver, kShortDeSCI);
    CV_Assert(solver->getMissingKey().empty());
    return solver;
}

inline std::vector<String> solverVariants(const std::string& name)
{
    if (name == "cls")
        return {"", "regularizer=gradient", "lambda=0", "temporal_weight=0", "work_depth=float16"};
    if (name == "fista")
        return {"", "dct_mode=framewise", "lambda=0", "temporal_dct=0"};
    if (name == "gaptv")
        return {"", "accelerated=0", "temporal_weight=0"};
    return {""};
}

//! "cls", or "cls with lambda=0" for a variant, for failure messages.
inline std::string describeVariant(const std::string& name, const String& variant)
{
    return variant.empty() ? name : name + " with " + variant;
}

inline bool allFinite(const std::vector<Mat>& frames)
{
    for (const Mat& f : frames)
        if (!checkRange(f, true))
            return false;
    return true;
}

}  // namespace
}  // namespace opencv_test

#endif
