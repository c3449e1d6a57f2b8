// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Properties every solver that Solver::create knows must have. A new solver is picked up from
// Solver::names() and fails here until it is given its expected quality below.

#include <map>

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

struct Expected
{
    double staticPsnr;    //!< dB on the still card scene
    double movingMargin;  //!< dB above the normalized adjoint on the moving card scene
};

// Measured values (64×64 card scenes, T = 8, Shifted-Normalized P = 3, default parameters) are in
// the comments; the thresholds leave a margin below them.
const std::map<std::string, Expected> kExpected = {
    {"cls", {30.0, 15.0}},      // 32.6 dB still; moving 28.5 dB against the adjoint's 9.6 dB
    {"gaptv", {29.0, 15.0}},    // 31.9; 28.6
    {"admmtv", {29.0, 15.0}},   // 32.0; 28.5
    {"pnp-nlm", {28.0, 15.0}},  // 30.7; 28.0
    {"pnp-tv", {29.0, 15.0}},   // 31.7; 28.2
    {"omp", {33.0, 16.0}},      // 37.4; 29.5
    {"fista", {36.0, 14.0}},    // 40.6; 26.0
    {"l1ls", {36.0, 14.0}},     // 40.6; 26.0: the same minimiser as fista
    {"pnp-dnn", {23.0, 13.0}},  // 26.0; 25.5, with the 3×3-mean test network (createReadySolver()), not a trained one
    {"desci", {30.0, 18.0}},    // 33.0; 29.8, with the short solve of createReadySolver() (kShortDeSCI)
};
struct Case
{
    std::vector<Mat> truth;
    Mask mask;
    Mat coded;
};

Case cardCase(double motion, Size size = Size(64, 64), int T = 8)
{
    Case c;
    renderPlayingCardScene(size, T, T, motion, 5, c.truth);
    c.mask = Mask::shiftedNormalized(size, T, 3, 2);
    sense(c.truth, c.mask, c.coded);
    return c;
}

class CactiAllSolvers : public ::testing::TestWithParam<std::string>
{
};

TEST_P(CactiAllSolvers, has_expectations)
{
    EXPECT_TRUE(kExpected.count(GetParam())) << "add the expected quality of '" << GetParam() << "' to kExpected";
}

TEST_P(CactiAllSolvers, recovers_a_static_scene)
{
    if (!kExpected.count(GetParam()))
        GTEST_SKIP();
    const Case c = cardCase(0.0);
    std::vector<Mat> x;
    createReadySolver(GetParam())->reconstruct(c.coded, c.mask, x);
    const double psnr = videoPSNR(c.truth, x);
    std::cout << GetParam() << ": still scene " << psnr << " dB" << std::endl;
    EXPECT_GE(psnr, kExpected.at(GetParam()).staticPsnr);
}

TEST_P(CactiAllSolvers, beats_the_normalized_adjoint_on_a_moving_scene)
{
    if (!kExpected.count(GetParam()))
        GTEST_SKIP();
    const Case c = cardCase(8.0);
    std::vector<Mat> x, baseline;
    createReadySolver(GetParam())->reconstruct(c.coded, c.mask, x);
    normalizedAdjoint(c.coded, c.mask, baseline);
    const double psnr = videoPSNR(c.truth, x), base = videoPSNR(c.truth, baseline);
    std::cout << GetParam() << ": moving scene " << psnr << " dB, adjoint " << base << " dB" << std::endl;
    EXPECT_GE(psnr - base, kExpected.at(GetParam()).movingMargin);
}

TEST_P(CactiAllSolvers, time_budget_stops_within_one_iteration_of_the_budget)
{
    const Case c = cardCase(8.0, Size(128, 128));
    Ptr<Solver> solver = createReadySolver(GetParam());
    const double budget = 0.02;
    solver->setStopCriteria(StopCriteria(0, 0.0, budget));
    std::vector<double> elapsed;
    solver->setIterationCallback([&](const IterationInfo& info) {
        elapsed.push_back(info.elapsedSeconds);
        return true;
    });
    std::vector<Mat> x;
    solver->reconstruct(c.coded, c.mask, x);
    const SolveReport report = solver->getLastReport();
    EXPECT_EQ(report.stopReason, STOP_TIME_BUDGET);
    ASSERT_EQ((int)elapsed.size(), report.iterations);
    ASSERT_FALSE(elapsed.empty());
    EXPECT_GE(elapsed.back(), budget);
    if (elapsed.size() > 1) {
        EXPECT_LT(elapsed[elapsed.size() - 2], budget);
    }
    EXPECT_TRUE(allFinite(x));
}

/* Without a callback GAP-TV, ADMM-TV and CLS measure their misfit only in the iteration they
   expect to be the last (CLS also under a tolerance, which compares the change alone), or after it
   when the solve ended unforeseen: by a tolerance, or by an iteration that crossed the time budget.
   The report must give the misfit of the frames handed out, whichever way the solve ended. (The
   budgets are small enough that some solves end both ways on any machine; which ones does not
   matter.) */
TEST(CactiSolverReport, the_reported_residual_is_that_of_the_returned_frames)
{
    const CodedScene c = cardScene(Size(256, 256), 8, 8.0, Mask::shiftedNormalized(Size(256, 256), 8, 3, 2));
    const double yNorm = norm(c.coded);
    std::vector<StopCriteria> stops = {StopCriteria(6), StopCriteria(1), StopCriteria(500, 1e-2),
                                       StopCriteria(500, 1e-3)};
    for (double budget : {1e-9, 2e-4, 5e-4, 1e-3, 1.5e-3, 2e-3, 3e-3, 5e-3, 1e-2})
        stops.push_back(StopCriteria(0, 0.0, budget));
    for (const char* name : {"gaptv", "admmtv", "cls"}) {
        Ptr<Solver> solver = Solver::create(name);
        // Warm after its first solve, so that the budgets fall among its iterations.
        std::vector<Mat> x;
        solver->reconstruct(c.coded, c.mask, x);
        for (const StopCriteria& stop : stops) {
            solver->setStopCriteria(stop);
            solver->reconstruct(c.coded, c.mask, x);
            Mat again;
            sense(x, c.mask, again);
            const double misfit = norm(c.coded, again) / yNorm;
            EXPECT_NEAR(solver->getLastReport().residual, misfit, 1e-4 * misfit)
                << name << ": " << solver->getLastReport().iterations << " iterations, stopped by "
                << solver->getLastReport().stopReason << ", budget " << stop.timeBudget;
        }
    }
}

// Finite output on degenerate input, scale and float32 against float64 are in the stability suite
// (test/stability/test_stability.cpp).

//! Sets OpenCV's thread count for its lifetime, and restores the one before, also when a test fails.
struct ThreadCount
{
    explicit ThreadCount(int n) : before(getNumThreads()) { setNumThreads(n); }
    ~ThreadCount() { setNumThreads(before); }
    const int before;
};

/* The rows are split into one share per thread, and every sum is taken per row or per fixed stripe
   and added in a fixed order, so the split must not show: 3 and 8 threads give the bits of 1. */
TEST_P(CactiAllSolvers, results_do_not_depend_on_the_thread_count)
{
    const Case c = cardCase(8.0, Size(90, 70));
    for (const String& variant : solverVariants(GetParam())) {
        auto solveAt = [&](int threads) {
            const ThreadCount count(threads);
            Ptr<Solver> solver = createReadySolver(GetParam());
            setSolverParameters(*solver, variant);
            std::vector<Mat> x;
            solver->reconstruct(c.coded, c.mask, x);
            return x;
        };
        const std::vector<Mat> one = solveAt(1);
        for (int threads : {3, 8}) {
            const std::vector<Mat> many = solveAt(threads);
            ASSERT_EQ(many.size(), one.size());
            for (size_t t = 0; t < one.size(); t++)
                EXPECT_EQ(norm(one[t], many[t], NORM_INF), 0.0)
                    << describeVariant(GetParam(), variant) << ", " << threads << " threads, frame " << t;
        }
    }
}


/* Solvers keep what they derive from a mask (and their parameters) for the next image. One kept
   solver must give what a fresh one gives: for another image with the same mask, after the mask was
   written in place through a pattern header (its buffer stays where it was), and after its
   parameters changed. */
TEST_P(CactiAllSolvers, a_kept_solver_answers_like_a_fresh_one_when_the_mask_changes_in_place)
{
    const Case moving = cardCase(8.0, Size(72, 56)), still = cardCase(0.0, Size(72, 56));
    Ptr<Solver> kept = createReadySolver(GetParam());
    Mask mask = Mask::slmNormalized(Size(72, 56), 8, 3, 11);  // a stack, which the test writes into
    ASSERT_FALSE(mask.isShifted());
    int changes = 0;
    for (const String& variant : solverVariants(GetParam())) {
        Ptr<Solver> fresh = createReadySolver(GetParam());
        setSolverParameters(*fresh, variant);
        {  // the kept solver takes the variant's parameters whole, not on top of the last variant's
            FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
            fresh->write(out);
            FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
            kept->read(in.root());
        }
        auto expectFresh = [&](const Case& scene, const std::string& when) {
            Mat coded;
            sense(scene.truth, mask, coded);
            std::vector<Mat> fromKept, fromFresh;
            kept->reconstruct(coded, mask, fromKept);
            fresh = createReadySolver(GetParam());
            setSolverParameters(*fresh, variant);
            fresh->reconstruct(coded, mask, fromFresh);
            ASSERT_EQ(fromKept.size(), fromFresh.size());
            for (size_t t = 0; t < fromKept.size(); t++)
                EXPECT_EQ(norm(fromKept[t], fromFresh[t], NORM_INF), 0.0)
                    << describeVariant(GetParam(), variant) << ", " << when << ", frame " << t;
        };
        expectFresh(moving, changes == 0 ? "first image" : "same mask, parameters changed");
        expectFresh(still, "another image, same mask and parameters");
        changes++;
        mask.pattern(changes % 8)(Rect(4 * changes, 8, 24, 16)).setTo(1.0);
        mask.pattern((changes + 3) % 8)(Rect(30, 4 * changes, 20, 20)).setTo(0.0);
        expectFresh(moving, "mask written in place");
    }
}

TEST_P(CactiAllSolvers, parameters_round_trip_through_FileStorage)
{
    Ptr<Solver> solver = createReadySolver(GetParam());
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver->write(out);
    const std::string text = out.releaseAndGetString();
    Ptr<Solver> back = createReadySolver(GetParam());
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    back->read(in.root());
    FileStorage again(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    back->write(again);
    EXPECT_EQ(again.releaseAndGetString(), text);
    EXPECT_NE(text.find("max_iterations"), std::string::npos);
}

TEST_P(CactiAllSolvers, text_parameters_name_an_unknown_key)
{
    Ptr<Solver> solver = createReadySolver(GetParam());
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "no_such_key=1"); }, "no parameter 'no_such_key'"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, "max_iterations"); }, "is not key=value"));
}

/* A parameter file is held to the same rules as text: what a solver's write() did not produce is
   refused by name, and a value of the wrong kind is refused with its key, before anything is set. */
static void readYaml(Solver& solver, const std::string& body)
{
    FileStorage in("%YAML:1.0\n---\n" + body, FileStorage::READ | FileStorage::MEMORY);
    solver.read(in.root());
}

TEST_P(CactiAllSolvers, parameter_files_name_an_unknown_key)
{
    Ptr<Solver> solver = createReadySolver(GetParam());
    EXPECT_TRUE(throwsWith([&] { readYaml(*solver, "no_such_key: 1\n"); }, "has no parameter 'no_such_key'"));
    EXPECT_TRUE(throwsWith([&] { readYaml(*solver, "stop: { max_iteration: 3 }\n"); },
                           "has no parameter 'stop.max_iteration'; stop has stop.max_iterations"));
    EXPECT_TRUE(throwsWith([&] { readYaml(*solver, "stop: 5\n"); }, "stop=5: expected a map"));
    EXPECT_TRUE(throwsWith([&] { readYaml(*solver, "stop: { max_iterations: 2.5 }\n"); },
                           "stop.max_iterations=2.5: must be an integer"));
    EXPECT_TRUE(throwsWith([&] { readYaml(*solver, "stop: { tolerance: abc }\n"); },
                           "stop.tolerance=abc: not a number"));
}

TEST(CactiSolverParameters, parameter_files_refuse_values_of_the_wrong_kind)
{
    Ptr<Solver> gaptv = Solver::create("gaptv");
    setSolverParameters(*gaptv, "tv_weight=0.125");
    const struct
    {
        const char* yaml;
        const char* needle;
    } bad[] = {
        {"tv_weight: abc\n", "tv_weight=abc: not a number"},
        {"tv_weight: .nan\n", "tv_weight=.nan: must be finite"},
        {"tv_weight: [1, 2]\n", "tv_weight=(a list): expected a single value"},
        {"tv_iterations: 2.7\n", "tv_iterations=2.7: must be an integer"},
        {"tv_iterations: many\n", "tv_iterations=many: not an integer"},
        {"accelerated: 2\n", "accelerated=2: expected 0 or 1"},
        {"tv_weight: 0.5\ntv_weigth: 0.5\n", "solver gaptv has no parameter 'tv_weigth'; it has tv_weight, "},
    };
    for (const auto& b : bad)
        EXPECT_TRUE(throwsWith([&] { readYaml(*gaptv, b.yaml); }, b.needle)) << b.yaml;
    // Nothing of a refused file was kept.
    EXPECT_EQ(gaptv.dynamicCast<GAPTVSolver>()->getParams().tvWeight, 0.125);
    // Params::read itself is the strict reader, not only Solver::read.
    CLSSolver::Params p;
    FileStorage in("%YAML:1.0\n---\nlamda: 0.1\n", FileStorage::READ | FileStorage::MEMORY);
    EXPECT_TRUE(throwsWith([&] { p.read(in.root()); }, "solver cls has no parameter 'lamda'; it has lambda"));
    Ptr<Solver> cls = Solver::create("cls");
    EXPECT_TRUE(throwsWith([&] { readYaml(*cls, "regularizer: 5\n"); }, "regularizer=5: expected a word"));
    readYaml(*cls, "lambda: 1\nregularizer: gradient\n");  // an integer where a real goes is a number
    EXPECT_EQ(cls.dynamicCast<CLSSolver>()->getParams().lambda, 1.0);
}

TEST(CactiSolverParameters, text_sets_the_named_keys_and_keeps_the_others)
{
    Ptr<FISTASolver> fista = FISTASolver::create();
    const FISTASolver::Params before = fista->getParams();
    setSolverParameters(*fista, "lambda=0.03,temporal_dct=0");
    EXPECT_DOUBLE_EQ(fista->getParams().lambda, 0.03);
    EXPECT_FALSE(fista->getParams().temporalDCT);
    EXPECT_EQ(fista->getParams().blockSize, before.blockSize);
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*fista, "lambda=-1"); }, "lambda must be finite and >= 0"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*fista, "lamda=0.1"); }, "it has lambda"));
}

std::string solverText(const Solver& solver)
{
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver.write(fs);
    return fs.releaseAndGetString();
}

/* Each class of bad text, with what its message must name besides the key and the value. The
   solver's parameters must come out of every rejection as they went in. */
TEST(CactiSolverParameters, bad_text_names_the_key_and_the_value_and_changes_nothing)
{
    struct Bad
    {
        const char* text;
        const char* needle;  //!< key=value as the message gives it
        const char* why;
    };
    const Bad bad[] = {
        {"tv_weight=abc", "tv_weight=abc", "not a number"},
        {"tv_weight=nan", "tv_weight=nan", "must be finite"},
        {"tv_weight=-inf", "tv_weight=-inf", "must be finite"},
        {"tv_weight=.nan", "tv_weight=.nan", "must be finite"},
        {"tv_weight=1e999", "tv_weight=1e999", "out of the range of a double"},
        {"tv_weight=1x", "tv_weight=1x", "not a number"},
        {"tv_weight=0,1", "'1'", "is not key=value"},  // a decimal comma splits the pair
        {"tv_weight=0x10", "tv_weight=0x10", "not a number"},
        {"tv_weight=0. 1", "tv_weight=0. 1", "not a number"},
        {"tv_iterations=2.5", "tv_iterations=2.5", "must be an integer"},
        {"tv_iterations=3x", "tv_iterations=3x", "not an integer"},
        {"tv_iterations=99999999999", "tv_iterations=99999999999", "out of the range"},
        {"stop.max_iterations=2.5", "stop.max_iterations=2.5", "must be an integer"},
        {"stop.tolerance=nan", "stop.tolerance=nan", "must be finite"},
        {"accelerated=yes", "accelerated=yes", "expected 0 or 1"},
        {"accelerated=2", "accelerated=2", "expected 0 or 1"},
        {"tv_weight=", "tv_weight=", "no value"},
        {"tv_weight", "'tv_weight'", "is not key=value"},
        {"=0.1", "'=0.1'", "is not key=value"},
        {"tv_weight=0.1,,tv_iterations=3", "tv_weight=0.1,,tv_iterations=3", "empty entry"},
        {"tv_weight=0.1,", "tv_weight=0.1,", "empty entry"},
        {"tv_weight=0.1,tv_weight=0.2", "tv_weight=0.1, tv_weight=0.2", "given twice"},
        {"stop=5", "stop=5", "cannot be set as text"},
        {"tv_weight=0.1,tv_wieght=0.2", "'tv_wieght'", "it has tv_weight"},
        {"format=3", "no parameter 'format'", "it has tv_weight"},
        // Values of the right type that the solver's own validation rejects, after the others parsed.
        {"tv_iterations=0", "tv_iterations=0", "tvIterations"},
        {"temporal_weight=2,tv_weight=-1", "tv_weight=-1", "tvWeight"},
        {"stop.max_iterations=-1", "stop.max_iterations=-1", "maxIterations must be >= 0"},
    };
    Ptr<GAPTVSolver> gaptv = GAPTVSolver::create();
    setSolverParameters(*gaptv, "tv_weight=0.125,temporal_weight=0.5");  // not the defaults, to see them kept
    const std::string before = solverText(*gaptv);
    for (const Bad& b : bad) {
        SCOPED_TRACE(b.text);
        EXPECT_TRUE(throwsWith([&] { setSolverParameters(*gaptv, b.text); }, b.needle));
        EXPECT_TRUE(throwsWith([&] { setSolverParameters(*gaptv, b.text); }, b.why));
        EXPECT_EQ(solverText(*gaptv), before);
    }
}

TEST(CactiSolverParameters, text_values_apply_exactly_with_spaces_around_them)
{
    Ptr<GAPTVSolver> gaptv = GAPTVSolver::create();
    setSolverParameters(*gaptv, " tv_weight = 0.10000000000000001 ,tv_iterations=7,\taccelerated=false , "
                                "stop.max_iterations=+12,stop.tolerance=1e-5,temporal_weight=-0 ");
    const GAPTVSolver::Params p = gaptv->getParams();
    EXPECT_EQ(p.tvWeight, 0.1);
    EXPECT_EQ(p.tvIterations, 7);
    EXPECT_FALSE(p.accelerated);
    EXPECT_EQ(p.stop.maxIterations, 12);
    EXPECT_EQ(p.stop.tolerance, 1e-5);
    EXPECT_EQ(p.temporalWeight, 0.0);
    setSolverParameters(*gaptv, "accelerated=true,tv_weight=3");
    EXPECT_TRUE(gaptv->getParams().accelerated);
    EXPECT_EQ(gaptv->getParams().tvWeight, 3.0);
    const std::string before = solverText(*gaptv);
    setSolverParameters(*gaptv, "");
    setSolverParameters(*gaptv, "  ");
    EXPECT_EQ(solverText(*gaptv), before);

    Ptr<CLSSolver> cls = CLSSolver::create();
    setSolverParameters(*cls, "regularizer = laplacian");
    EXPECT_EQ(cls->getParams().regularizer, CLSSolver::REGULARIZER_LAPLACIAN);
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*cls, "regularizer=5"); }, "regularizer=5"));
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*cls, "lambda=1,regularizer=x: y"); }, "'x: y'"));
    EXPECT_EQ(cls->getParams().regularizer, CLSSolver::REGULARIZER_LAPLACIAN);
}

/* A boolean written as 0/1 must be known as one, or text would take 2 for "on"; a new one is caught
   here because its 2 reads back as 1. */
TEST_P(CactiAllSolvers, text_parameters_take_only_0_or_1_for_a_boolean)
{
    Ptr<Solver> solver = createReadySolver(GetParam());
    FileStorage known(solverText(*solver), FileStorage::READ | FileStorage::MEMORY);
    for (const String& key : known.root().keys()) {
        if (!known.root()[key].isInt() || key == "format")
            continue;
        SCOPED_TRACE(key);
        Ptr<Solver> probe = createReadySolver(GetParam());
        FileStorage two("%YAML:1.0\n---\n" + key + ": 2\n", FileStorage::READ | FileStorage::MEMORY);
        try {
            probe->read(two.root());
        } catch (const cv::Exception&) {
            continue;  // 2 is out of its range, so it is no boolean
        }
        FileStorage back(solverText(*probe), FileStorage::READ | FileStorage::MEMORY);
        if ((int)back.root()[key] == 1)
            EXPECT_TRUE(throwsWith([&] { setSolverParameters(*solver, key + "=2"); }, "expected 0 or 1"));
        else
            EXPECT_NO_THROW(setSolverParameters(*solver, key + "=2"));
    }
}

/* The weight key is what front ends (cactidec's lambda) pass to setSolverParameters: it must be a
   real-valued key of the solver's own write(), and setting it must set that key and nothing else. */
TEST_P(CactiAllSolvers, weight_key_sets_the_written_weight)
{
    // Which solvers have a single weight, from their documentation; a new solver fails until it is added.
    const std::map<std::string, std::string> documented = {
        {"cls", "lambda"}, {"fista", "lambda"}, {"gaptv", "tv_weight"}, {"admmtv", "tv_weight"},
        {"omp", ""},       {"pnp-nlm", ""},     {"pnp-tv", ""},      {"l1ls", "lambda"},
        {"pnp-dnn", ""},   {"desci", ""},
    };
    Ptr<Solver> solver = createReadySolver(GetParam());
    const String key = solver->getWeightKey();
    ASSERT_TRUE(documented.count(GetParam())) << "add the weight key of '" << GetParam() << "' here";
    EXPECT_EQ(key, documented.at(GetParam()));
    if (key.empty())
        return;
    const std::string before = solverText(*solver);
    FileStorage old(before, FileStorage::READ | FileStorage::MEMORY);
    ASSERT_TRUE(old.root()[key].isReal()) << key << " is not a real-valued key of write()";
    const double weight = 0.0625;  // exact in binary, so it reads back as written
    ASSERT_NE((double)old.root()[key], weight) << "pick a weight that is not the default";

    setSolverParameters(*solver, key + "=0.0625");
    const std::string after = solverText(*solver);
    EXPECT_NE(after, before);
    FileStorage now(after, FileStorage::READ | FileStorage::MEMORY);
    EXPECT_EQ((double)now.root()[key], weight);
    // Given its old value back, the solver writes what it wrote before: no other key moved.
    setSolverParameters(*solver, key + "=" + cv::format("%.17g", (double)old.root()[key]));
    EXPECT_EQ(solverText(*solver), before);
}

TEST_P(CactiAllSolvers, rejects_stop_criteria_that_never_stop)
{
    Ptr<Solver> solver = createReadySolver(GetParam());
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(0, 1e-3, 0)); }, "would never stop"));
    EXPECT_TRUE(throwsWith([&] { solver->setStopCriteria(StopCriteria(-1)); }, "maxIterations must be >= 0"));
    std::vector<Mat> x;
    const Mask mask = Mask::shiftedNormalized(Size(16, 16), 4, 2, 1);
    EXPECT_TRUE(throwsWith([&] { solver->reconstruct(Mat(16, 15, CV_32F, Scalar(1)), mask, x); }, "mask's size"));
}

INSTANTIATE_TEST_CASE_P(Registered, CactiAllSolvers, ::testing::ValuesIn([] {
                            std::vector<std::string> names;
                            for (const String& n : Solver::names())
                                names.push_back(n);
                            return names;
                        }()),
                        [](const ::testing::TestParamInfo<std::string>& info) {
                            std::string name = info.param;
                            std::replace(name.begin(), name.end(), '-', '_');
                            return name;
                        });

TEST(CactiHotPixels, the_screen_finds_each_hot_pixel_and_nothing_else)
{
    // Hot pixels in the interior, on an edge and in a corner: each one counted, and a clean image
    // none. The count is what SolveReport gives after any solve.
    const Mask mask = Mask::shiftedNormalized(Size(64, 48), 8, 3, 6);
    const CodedScene s = cardScene(Size(64, 48), 8, 6.0, mask);
    Ptr<Solver> solver = Solver::create("gaptv");
    solver->setStopCriteria(StopCriteria(1));
    std::vector<Mat> x;
    solver->reconstruct(s.coded, mask, x);
    EXPECT_EQ(solver->getLastReport().hotPixels, 0) << "a clean coded image";
    Mat coded = s.coded.clone();
    const Point hot[] = {{20, 17}, {0, 30}, {63, 0}, {41, 47}};
    for (const Point& p : hot)
        coded.at<float>(p) = 1e6f;
    solver->reconstruct(coded, mask, x);
    EXPECT_EQ(solver->getLastReport().hotPixels, 4);
}

}  // namespace
}  // namespace opencv_test
