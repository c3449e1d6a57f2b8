// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <cstdio>
#include <fstream>

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

const int kT = 4;
const Size kPatch(5, 5);

/* Card clips of 2T frames at several seeds and speeds, each also transposed so that the card moves
   vertically as well as horizontally. */
std::vector<Mat> trainingVideo(int clips)
{
    std::vector<Mat> video;
    for (int k = 0; k < clips; k++) {
        std::vector<Mat> clip;
        renderPlayingCardScene(Size(64, 64), 2 * kT, kT, 1.5 * k, 100 + k, clip);
        for (Mat& f : clip) {
            if (k % 2)
                f = f.t();
            video.push_back(f);
        }
    }
    return video;
}

/* A small dictionary trained in the test itself (5x5x4, 64 atoms), once for the whole file: about
   half a second. */
const PatchDictionary& testDictionary()
{
    static const PatchDictionary d =
        PatchDictionary::train(trainingVideo(8), kPatch, kT, 64, 4, 6, 1, 4000, 2 * kT);
    return d;
}

OMPSolver::Params testParams(int sparsity = 5, int stride = 1)
{
    OMPSolver::Params p;
    p.dictionary = testDictionary();
    p.sparsity = sparsity;
    // Every patch uses all its atoms, so that the values measured below do not move with the default.
    p.tolerance = 0;
    p.stride = stride;
    return p;
}

// The still-scene estimate y / Σ_t M_t (0 where never open), which OMP starts from.
Mat stillScene(const Mat& coded, const Mask& mask)
{
    Mat open = Mat::zeros(mask.size(), CV_32F);
    for (int t = 0; t < mask.frames(); t++)
        open += mask.pattern(t);
    Mat x;
    divide(coded, open, x);
    x.setTo(0, open == 0);
    return x;
}

TEST(CactiDictionary, ksvd_lowers_the_training_error)
{
    std::vector<double> errors;
    const PatchDictionary d = PatchDictionary::train(trainingVideo(8), kPatch, kT, 64, 4, 6, 1, 4000, 2 * kT,
                                                     [&](int it, double e) {
                                                         EXPECT_EQ(it, (int)errors.size());
                                                         errors.push_back(e);
                                                     });
    ASSERT_EQ(errors.size(), 7u);
    // Measured: 0.0809 for the initial atoms, then 0.0686, 0.0639, 0.0618, 0.0606, 0.0596, 0.0590.
    for (size_t i = 1; i < errors.size(); i++)
        EXPECT_LT(errors[i], errors[i - 1]) << "iteration " << i;
    EXPECT_LT(errors.back(), 0.8 * errors.front());
    EXPECT_EQ(d.atomCount(), 64);
    EXPECT_EQ(d.atomLength(), 5 * 5 * kT);
    EXPECT_EQ(d.patchSize(), kPatch);
    EXPECT_EQ(d.frames(), kT);
    EXPECT_EQ(d.describe(), "5x5x4, 64 atoms");
    // Unit-norm atoms, and the first is the constant patch.
    const Mat atoms = d.atoms();
    for (int k = 0; k < atoms.cols; k++)
        EXPECT_NEAR(norm(atoms.col(k)), 1.0, 1e-5) << "atom " << k;
    EXPECT_NEAR(atoms.at<float>(0, 0), 1.0 / std::sqrt(100.0), 1e-6);
    EXPECT_LT(norm(atoms.col(0), Mat(atoms.rows, 1, CV_32F, Scalar(0.1)), NORM_INF), 1e-6);
    // The same seed gives the same dictionary.
    const PatchDictionary again =
        PatchDictionary::train(trainingVideo(8), kPatch, kT, 64, 4, 6, 1, 4000, 2 * kT);
    EXPECT_EQ(norm(again.atoms(), atoms, NORM_INF), 0.0);
}

TEST(CactiDictionary, round_trips_through_yaml)
{
    PatchDictionary d = testDictionary();
    d.note = "trained in test_omp.cpp";
    for (const std::string file : {"cacti_test_dictionary.yml", "cacti_test_dictionary.yml.gz"}) {
        for (const std::string suffix : {"", "?base64"}) {
            d.save(file + suffix);
            const PatchDictionary back = PatchDictionary::load(file);
            EXPECT_EQ(back.patchSize(), d.patchSize()) << file << suffix;
            EXPECT_EQ(back.frames(), d.frames());
            EXPECT_EQ(back.note, d.note);
            ASSERT_EQ(back.atoms().size(), d.atoms().size());
            // Text keeps nine significant digits, enough for float32; base64 stores the bits.
            EXPECT_EQ(norm(back.atoms(), d.atoms(), NORM_INF), 0.0) << file << suffix;
            std::remove(file.c_str());
        }
    }
    // Through FileStorage streaming, as a member of a larger file.
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    out << "mine" << d;
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    PatchDictionary read;
    in["mine"] >> read;
    EXPECT_EQ(norm(read.atoms(), d.atoms(), NORM_INF), 0.0);
}

TEST(CactiDictionary, corrupt_or_mismatched_files_name_the_problem)
{
    const std::string file = "cacti_test_bad_dictionary.yml";
    auto writeText = [&](const std::string& text) { std::ofstream(file) << text; };
    EXPECT_TRUE(
        throwsWith([&] { PatchDictionary::load("no_such_dictionary.yml"); }, "cannot open dictionary file"));
    writeText("this is : not [ YAML at all");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "cannot load a dictionary from"));
    writeText("%YAML:1.0\n---\nsomething_else: 1\n");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "a dictionary node must be a map"));
    writeText("%YAML:1.0\n---\ncacti_patch_dictionary:\n  patch_width: 5\n  patch_height: 5\n  frames: 4\n");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "missing the key 'atoms'"));
    writeText("%YAML:1.0\n---\ncacti_patch_dictionary:\n  patch_width: five\n  patch_height: 5\n  frames: 4\n"
              "  atoms: !!opencv-matrix\n    rows: 1\n    cols: 1\n    dt: f\n    data: [1.]\n");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "'patch_width' is not an integer"));
    writeText("%YAML:1.0\n---\ncacti_patch_dictionary:\n  patch_width: 2\n  patch_height: 2\n  frames: 2\n"
              "  atoms: !!opencv-matrix\n    rows: 4\n    cols: 1\n    dt: f\n    data: [1., 0., 0., 0.]\n");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "have 4 values, but 2x2x2 patches need 8"));
    writeText("%YAML:1.0\n---\ncacti_patch_dictionary:\n  patch_width: 1\n  patch_height: 1\n  frames: 2\n"
              "  atom_count: 2\n  atoms: !!opencv-matrix\n    rows: 2\n    cols: 2\n    dt: f\n"
              "    data: [1., 0., 0., 0.]\n");
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "dictionary atom 1 is zero"));
    writeText("%YAML:1.0\n---\ncacti_patch_dictionary:\n  patch_width: 1\n  patch_height: 1\n  frames: 2\n"
              "  atom_count: 3\n  atoms: !!opencv-matrix\n    rows: 2\n    cols: 2\n    dt: f\n"
              "    data: [1., 0., 0., 1.]\n");
    EXPECT_TRUE(
        throwsWith([&] { PatchDictionary::load(file); }, "atom_count is 3, but 'atoms' has 2 columns"));
    // A truncated copy of a real dictionary.
    testDictionary().save(file);
    std::string text;
    {
        std::ifstream f(file);
        text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    writeText(text.substr(0, text.size() / 2));
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::load(file); }, "cannot load a dictionary from"));
    std::remove(file.c_str());

    // Built in memory.
    EXPECT_TRUE(throwsWith([] { PatchDictionary(Size(5, 5), 4, Mat(99, 10, CV_32F, Scalar(1))); },
                           "have 99 values, but 5x5x4 patches need 100"));
    Mat nan(8, 3, CV_32F, Scalar(1));
    nan.at<float>(2, 1) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(throwsWith([&] { PatchDictionary(Size(2, 2), 2, nan); }, "NaN or Inf"));
    EXPECT_TRUE(
        throwsWith([] { PatchDictionary(Size(0, 5), 4, Mat(20, 3, CV_32F, Scalar(1))); }, "patch width"));
    EXPECT_TRUE(throwsWith([] { PatchDictionary().save("x.yml"); }, "cannot save an empty dictionary"));
}

TEST(CactiDictionary, training_arguments_are_checked)
{
    const std::vector<Mat> video = trainingVideo(2);
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::train(video, kPatch, kT, 64, 0, 2); },
                           "sparsity must be at least 1"));
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::train(video, kPatch, kT, 64, 65, 2); }, "must not exceed"));
    EXPECT_TRUE(
        throwsWith([&] { PatchDictionary::train(video, kPatch, kT, 64, 4, 2, 0, 10); }, "as many training"));
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::train(video, kPatch, kT, 64, 4, 2, 0, 500, 3); },
                           "clipLength must be at least T"));
    EXPECT_TRUE(
        throwsWith([&] { PatchDictionary::train(video, Size(70, 5), kT, 64, 4, 2); }, "smaller than"));
    std::vector<Mat> mixed = video;
    mixed[3] = Mat(32, 32, CV_32F, Scalar(0));
    EXPECT_TRUE(throwsWith([&] { PatchDictionary::train(mixed, kPatch, kT, 64, 4, 2, 0, 500, 2 * kT); },
                           "training frame 3 is 32x32"));
}

TEST(CactiDictionary, shipped_dictionaries_are_compiled_in)
{
    const std::vector<int> shipped = PatchDictionary::shippedFrames();
    ASSERT_EQ(shipped, std::vector<int>({8, 10}));
    for (int T : shipped) {
        const PatchDictionary d = PatchDictionary::shipped(T);
        EXPECT_EQ(d.frames(), T);
        EXPECT_EQ(d.patchSize(), Size(7, 7));
        EXPECT_GT(d.atomCount(), d.atomLength()) << "overcomplete";
        EXPECT_NE(d.note.find("cacti_train_dictionary"), std::string::npos) << "records its command";
    }
    EXPECT_TRUE(
        throwsWith([] { PatchDictionary::shipped(5); }, "no shipped dictionary for T=5 (shipped: T=8, 10)"));
}

TEST(CactiOMP, moving_card_beats_the_normalized_adjoint)
{
    const Mask mask = Mask::shiftedNormalized(Size(96, 80), kT, 2, 5);
    const CodedScene s = cardScene(Size(96, 80), kT, 6.0, mask, 7);
    std::vector<Mat> baseline;
    normalizedAdjoint(s.coded, mask, baseline);
    const std::vector<Mat> x = solve(OMPSolver::create(testParams()), s.coded, mask);
    ASSERT_EQ((int)x.size(), kT);
    const double psnr = videoPSNR(s.truth, x), baselinePsnr = videoPSNR(s.truth, baseline);
    // Measured: 33.3 dB against 10.1 dB for the adjoint and 25.9 dB for the still-scene estimate;
    // SSIM 0.97 against 0.04.
    EXPECT_GE(psnr, 31.0);
    EXPECT_GE(psnr - baselinePsnr, 20.0);
    std::vector<Mat> still(kT, stillScene(s.coded, mask));
    EXPECT_GE(psnr - videoPSNR(s.truth, still), 5.0);
    EXPECT_GT(videoSSIM(s.truth, x), videoSSIM(s.truth, baseline) + 0.5);
}

TEST(CactiOMP, recovers_a_static_scene)
{
    const Mask mask = Mask::shiftedRandom(Size(80, 64), kT, 0.0, 3);
    const CodedScene s = cardScene(Size(80, 64), kT, 0.0, mask, 11);
    const std::vector<Mat> x = solve(OMPSolver::create(testParams()), s.coded, mask);
    // Measured: 35.9 dB. The still-scene estimate, exact wherever a pixel opens at all, scores 18.9 dB:
    // it has nothing where the random mask never opens, which the dictionary fills in.
    EXPECT_GE(videoPSNR(s.truth, x), 33.0);
}

TEST(CactiOMP, shipped_dictionary_is_the_default)
{
    const Mask mask = Mask::shiftedRandom(Size(48, 40), 8, 0.0, 2);
    const CodedScene s = cardScene(Size(48, 40), 8, 6.0, mask, 7);
    Ptr<Solver> solver = Solver::create("omp");
    ASSERT_FALSE(solver.empty());
    EXPECT_EQ(solver->getName(), "omp");
    EXPECT_FALSE(Ptr<OMPSolver>(solver.dynamicCast<OMPSolver>()).empty());
    const std::vector<String> names = Solver::names();
    EXPECT_NE(std::find(names.begin(), names.end(), "omp"), names.end());
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    std::vector<Mat> baseline;
    normalizedAdjoint(s.coded, mask, baseline);
    // Measured: 27.4 dB against 11.1 dB.
    EXPECT_GE(videoPSNR(s.truth, x), 25.0);
    EXPECT_GE(videoPSNR(s.truth, x) - videoPSNR(s.truth, baseline), 15.0);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_CONVERGED);
    // One iteration per row of patches: (40 - 7) / 2 + 1 rows, the last flush with the bottom.
    EXPECT_EQ(solver->getLastReport().iterations, 18);
}

TEST(CactiOMP, a_dictionary_file_is_used_from_text_parameters)
{
    // A trained dictionary saved as cacti_train_dictionary saves it, named by path as --params and
    // cactidec's parameters name it: the solve is the one with the same dictionary set in code.
    const PatchDictionary trained = PatchDictionary::train(trainingVideo(4), kPatch, kT, 32, 3, 2, 3, 2000, 2 * kT);
    const std::string file = "cacti_test_omp_dictionary.yml";
    trained.save(file);
    const Mask mask = Mask::shiftedRandom(Size(32, 32), kT, 0.0, 2);
    const CodedScene s = cardScene(Size(32, 32), kT, 4.0, mask, 7);
    Ptr<Solver> byName = Solver::create("omp");
    setSolverParameters(*byName, "dictionary=" + file);
    OMPSolver::Params inCode;
    inCode.dictionary = trained;
    const std::vector<Mat> a = solve(byName, s.coded, mask), b = solve(OMPSolver::create(inCode), s.coded, mask);
    ASSERT_EQ(a.size(), b.size());
    for (size_t t = 0; t < a.size(); t++)
        EXPECT_EQ(norm(a[t], b[t], NORM_INF), 0) << "frame " << t;
    const OMPSolver::Params read = byName.dynamicCast<OMPSolver>()->getParams();
    EXPECT_EQ(read.dictionaryFile, file);
    EXPECT_EQ(norm(read.dictionary.atoms(), trained.atoms(), NORM_INF), 0);
    // Written back, the parameters name the file rather than copy the dictionary in.
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    byName->write(out);
    const std::string text = out.releaseAndGetString();
    EXPECT_NE(text.find("dictionary: \"" + file + "\""), std::string::npos) << text;
    // In a parameter file an empty path is the shipped dictionary again; a missing file is named.
    FileStorage shipped("%YAML:1.0\n---\ndictionary: \"\"\n", FileStorage::READ | FileStorage::MEMORY);
    OMPSolver::Params p = read;
    p.read(shipped.root());
    EXPECT_TRUE(p.dictionary.empty());
    EXPECT_TRUE(p.dictionaryFile.empty());
    std::remove(file.c_str());
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*byName, "dictionary=" + file); }, file));
}

TEST(CactiOMP, time_budget_stops_within_one_row_of_patches)
{
    const Mask mask = Mask::shiftedRandom(Size(256, 256), 8, 0.0, 1);
    const CodedScene s = cardScene(Size(256, 256), 8, 10.0, mask, 7);
    Ptr<OMPSolver> solver = OMPSolver::create();
    // Small enough that even many fast cores do not finish the 125 rows within it.
    const double budget = 0.01;
    solver->setStopCriteria(StopCriteria(0, 0.0, budget));
    std::vector<double> elapsed;
    solver->setIterationCallback([&](const IterationInfo& info) {
        elapsed.push_back(info.elapsedSeconds);
        return true;
    });
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    const SolveReport report = solver->getLastReport();
    EXPECT_EQ(report.stopReason, STOP_TIME_BUDGET);
    ASSERT_EQ((int)elapsed.size(), report.iterations);
    ASSERT_FALSE(elapsed.empty());
    EXPECT_LT(report.iterations, 125) << "the whole pass fitted in the budget: make the scene larger";
    EXPECT_GE(elapsed.back(), budget);
    if (elapsed.size() > 1) {
        EXPECT_LT(elapsed[elapsed.size() - 2], budget);
    }
    ASSERT_TRUE(allFinite(x));
    // Measured: one row in the budget, 25.41 dB against 25.38 dB for the still-scene estimate.
    const std::vector<Mat> still(8, stillScene(s.coded, mask));
    EXPECT_GE(videoPSNR(s.truth, x), videoPSNR(s.truth, still) - 0.1);
}

TEST(CactiOMP, a_solve_cut_short_is_usable_everywhere)
{
    const Mask mask = Mask::shiftedNormalized(Size(40, 32), kT, 2, 1);
    const CodedScene s = cardScene(Size(40, 32), kT, 4.0, mask, 7);
    const Mat still = stillScene(s.coded, mask);
    Ptr<OMPSolver> solver = OMPSolver::create(testParams(5, 2));
    // After one row of patches (the top, rows 0..4), every other pixel holds the still-scene estimate.
    solver->setStopCriteria(StopCriteria(1));
    const std::vector<Mat> one = solve(solver, s.coded, mask);
    for (int t = 0; t < kT; t++)
        EXPECT_LE(norm(one[t].rowRange(5, 32), still.rowRange(5, 32), NORM_INF), 1e-3) << t;
    /* Rows of patches are solved every (5 / 2)-th first, plus the last: 0, 4, ..., 24 and 27. These
       8 of the 15 rows cover the frame, and give most of the final quality. */
    solver->setStopCriteria(StopCriteria(8));
    const double firstPass = videoPSNR(s.truth, solve(solver, s.coded, mask));
    solver->setStopCriteria(OMPSolver::Params().stop);
    const double full = videoPSNR(s.truth, solve(solver, s.coded, mask));
    // Measured: 28.20 dB after the first pass, 28.60 dB at the end, 25.72 dB for the still scene.
    EXPECT_GE(firstPass, full - 1.0);
    EXPECT_GE(firstPass, videoPSNR(s.truth, std::vector<Mat>(kT, still)) + 1.5);
}

TEST(CactiOMP, callback_reports_every_row_and_can_stop_the_solve)
{
    const Mask mask = Mask::shiftedNormalized(Size(40, 32), kT, 2, 1);
    const CodedScene s = cardScene(Size(40, 32), kT, 4.0, mask, 7);
    Ptr<OMPSolver> solver = OMPSolver::create(testParams(5, 2));
    std::vector<IterationInfo> seen;
    solver->setIterationCallback([&](const IterationInfo& info) {
        seen.push_back(info);
        return true;
    });
    solver->setGroundTruth(s.truth);
    const std::vector<Mat> x = solve(solver, s.coded, mask);
    // Rows of patches at 0, 2, ..., 26 and the last at 27, flush with the bottom.
    ASSERT_EQ(seen.size(), 15u);
    EXPECT_EQ(solver->getLastReport().iterations, 15);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_CONVERGED);
    for (size_t i = 0; i < seen.size(); i++) {
        EXPECT_EQ(seen[i].iteration, (int)i + 1);
        EXPECT_TRUE(std::isfinite(seen[i].residual));
        EXPECT_GT(seen[i].change, 0.0);
    }
    EXPECT_NEAR(seen.back().psnr, videoPSNR(s.truth, x), 1e-9);
    // Measured: 25.7 dB after the first row, 28.6 dB at the end.
    EXPECT_GT(seen.back().psnr, seen.front().psnr + 2);

    seen.clear();
    solver->setIterationCallback([&](const IterationInfo& info) {
        seen.push_back(info);
        return info.iteration < 3;
    });
    const std::vector<Mat> early = solve(solver, s.coded, mask);
    EXPECT_EQ(solver->getLastReport().iterations, 3);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_CALLBACK);
    EXPECT_NEAR(videoPSNR(s.truth, early), seen.back().psnr, 1e-9);

    // An iteration limit stops after that many rows; a tolerance is not used.
    solver->setIterationCallback(IterationCallback());
    solver->setStopCriteria(StopCriteria(5, 0.5, 0));
    solve(solver, s.coded, mask);
    EXPECT_EQ(solver->getLastReport().iterations, 5);
    EXPECT_EQ(solver->getLastReport().stopReason, STOP_MAX_ITERATIONS);
}

// The thread count is tested for every solver in test_solvers.cpp, degenerate input, scale and
// float32 against float64 in the stability suite (test/stability/test_stability.cpp).

TEST(CactiOMP, parameters_persist_through_FileStorage)
{
    OMPSolver::Params p = testParams(7, 3);
    p.tolerance = 0.02;
    p.stop = StopCriteria(40, 0, 0.5);
    Ptr<OMPSolver> solver = OMPSolver::create(p);
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver->write(out);
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    Ptr<OMPSolver> back = OMPSolver::create();
    back->read(in.root());
    const OMPSolver::Params q = back->getParams();
    EXPECT_EQ(q.sparsity, 7);
    EXPECT_EQ(q.stride, 3);
    EXPECT_EQ(q.tolerance, 0.02);
    EXPECT_EQ(q.stop.maxIterations, 40);
    EXPECT_EQ(q.stop.timeBudget, 0.5);
    ASSERT_FALSE(q.dictionary.empty());
    EXPECT_EQ(norm(q.dictionary.atoms(), p.dictionary.atoms(), NORM_INF), 0.0);

    // The default (shipped) dictionary is not copied into the file.
    const std::string file = "cacti_test_omp.yml";
    OMPSolver::create()->save(file);
    Ptr<OMPSolver> loaded = Algorithm::load<OMPSolver>(file);
    ASSERT_FALSE(loaded.empty());
    EXPECT_TRUE(loaded->getParams().dictionary.empty());
    EXPECT_EQ(loaded->getParams().sparsity, OMPSolver::Params().sparsity);
    std::remove(file.c_str());
}

TEST(CactiOMP, bad_parameters_and_input_name_the_problem)
{
    OMPSolver::Params p = testParams();
    p.sparsity = 0;
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create(p); }, "sparsity (atoms per patch) must be at least 1"));
    p.sparsity = 65;
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create(p); }, "OMP sparsity is 65, but the dictionary (5x5x4, 64 "
                                                          "atoms) has only 64 atoms"));
    p = testParams();
    p.stride = 6;
    EXPECT_TRUE(
        throwsWith([&] { OMPSolver::create(p); }, "stride is 6, larger than the dictionary's 5x5 patches"));
    p.stride = 0;
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create(p); }, "stride must be at least 1"));
    p = testParams();
    p.tolerance = 1.0;
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create(p); }, "tolerance must be in [0, 1)"));
    p = testParams();
    p.stop = StopCriteria(0, 1e-3, 0);
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create(p); }, "would never stop"));

    std::vector<Mat> x;
    Ptr<OMPSolver> solver = OMPSolver::create(testParams());
    const Mask ten = Mask::shiftedNormalized(Size(16, 16), 10, 4, 1);
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(Mat(16, 16, CV_32F, Scalar(1)), ten, x); },
                           "the dictionary's atoms are 5x5x4 but the mask has T=10"));
    const Mask tiny = Mask::shiftedNormalized(Size(4, 16), kT, 2, 1);
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(Mat(16, 4, CV_32F, Scalar(1)), tiny, x); },
                           "the mask is 4x16, smaller than the dictionary's 5x5 patches"));
    // The shipped dictionaries cover T = 8 and 10 only, and their 512 atoms bound the sparsity.
    const Mask six = Mask::shiftedNormalized(Size(16, 16), 6, 3, 1);
    EXPECT_TRUE(throwsWith([&] { OMPSolver::create()->reconstruct(Mat(16, 16, CV_32F, Scalar(1)), six, x); },
                           "no shipped dictionary for T=6"));
    OMPSolver::Params dense;
    dense.sparsity = 600;
    const Mask eight = Mask::shiftedNormalized(Size(16, 16), 8, 3, 1);
    EXPECT_TRUE(
        throwsWith([&] { OMPSolver::create(dense)->reconstruct(Mat(16, 16, CV_32F, Scalar(1)), eight, x); },
                   "OMP sparsity is 600, but the dictionary (7x7x8, 512 atoms) has only 512 atoms"));
    const Mask mask = Mask::shiftedNormalized(Size(16, 16), kT, 2, 1);
    EXPECT_TRUE(
        throwsWith([&] { solver->reconstruct(Mat(16, 17, CV_32F, Scalar(1)), mask, x); }, "mask's size"));
    Mat nan(16, 16, CV_32F, Scalar(1));
    nan.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(nan, mask, x); }, "NaN or Inf"));
    EXPECT_TRUE(x.empty()) << "nothing is written on bad input";
}

}  // namespace
}  // namespace opencv_test
