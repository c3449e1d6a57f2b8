// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Inputs the fuzz targets (fuzz/) found, each checked for a clean cv::Exception or the right result.
// The same inputs are in fuzz/corpus/regressions/, which fuzz/run.sh replays before it fuzzes.

#include "test_precomp.hpp"

#include <fstream>

#include <opencv2/imgcodecs.hpp>

namespace opencv_test {
namespace {

std::string writeText(const std::string& path, const std::string& text)
{
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path;
}

Mask maskFromText(const std::string& text)
{
    FileStorage fs(text, FileStorage::READ | FileStorage::MEMORY);
    Mask m;
    m.read(fs["cacti_mask"]);
    return m;
}

// A key that starts with ':' makes OpenCV 4.6's YAML parser throw std::length_error; the loaders
// promise a cv::Exception.
const char* const kParserLengthError = "%YAML:1.0\n---\ncacti_mask:\n   frames: 3\n   :rows 2\n";

TEST(CactiFuzzRegressions, loadersTurnParserLengthErrorIntoCvException)
{
    const std::string path = writeText(cv::tempfile(".yml"), kParserLengthError);
    EXPECT_TRUE(throwsWith([&] { Mask::load(path); }, "cannot load a mask"));
    EXPECT_TRUE(throwsWith([&] { MaskCalibration::load(path); }, "cannot load a calibration"));
    EXPECT_TRUE(throwsWith([&] { Simulation::load(path); }, "cannot parse"));
    EXPECT_TRUE(throwsWith([&] { Simulation::parse(kParserLengthError); }, "cannot parse"));
    std::remove(path.c_str());

    const std::string dir = scratchDir("fuzz_regression_scene_parser");
    utils::fs::createDirectories(dir);
    writeText(utils::fs::join(dir, "scene.yml"), kParserLengthError);
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "cannot parse scene manifest"));
    utils::fs::remove_all(dir);
}

TEST(CactiFuzzRegressions, maskDataTooShortIsRejectedBeforeAllocating)
{
    // 10^10 cells claimed, one given: OpenCV's matrix reader would allocate them all first.
    EXPECT_TRUE(throwsWith(
        [] {
            maskFromText("%YAML:1.0\n---\ncacti_mask:\n   layout: stack\n   frames: 1\n   rows: 100000\n"
                         "   cols: 100000\n   data: !!opencv-matrix\n      rows: 100000\n      cols: 100000\n"
                         "      dt: u\n      data: [ 1 ]\n");
        },
        "but holds only 1 values"));
}

TEST(CactiFuzzRegressions, maskSizeDoesNotOverflow)
{
    // rows·T = 2^32 wrapped to 0 in int arithmetic.
    EXPECT_TRUE(throwsWith(
        [] {
            maskFromText("%YAML:1.0\n---\ncacti_mask:\n   layout: stack\n   frames: 65536\n   rows: 65536\n"
                         "   cols: 1\n   data: !!opencv-matrix\n      rows: 1\n      cols: 1\n      dt: u\n"
                         "      data: [ 1 ]\n");
        },
        "needs 1x4294967296"));
    EXPECT_TRUE(throwsWith(
        [] {
            maskFromText("%YAML:1.0\n---\ncacti_mask:\n   layout: shifted\n   frames: 2147483647\n"
                         "   rows: 1\n   cols: 2\n   data: !!opencv-matrix\n      rows: 1\n      cols: 1\n"
                         "      dt: u\n      data: [ 1 ]\n");
        },
        "needs 2147483648x1"));
}

TEST(CactiFuzzRegressions, maskWithoutColumnsIsRejected)
{
    // A shifted mask of 0 columns and T = 3 matches 2 native columns, and would have no pixels.
    EXPECT_TRUE(throwsWith(
        [] {
            maskFromText("%YAML:1.0\n---\ncacti_mask:\n   layout: shifted\n   frames: 3\n   rows: 1\n"
                         "   cols: 0\n   data: !!opencv-matrix\n      rows: 1\n      cols: 2\n      dt: u\n"
                         "      data: [ 1, 0 ]\n");
        },
        "mask 'cols' must be at least 1"));
}

TEST(CactiFuzzRegressions, maskFormatsStillRead)
{
    // The data check must count the values of XML and JSON matrices as it does YAML's.
    const Mask m = Mask::shiftedNormalized(Size(5, 3), 4, 2, 1);
    for (const char* ext : {".yml", ".xml", ".json"}) {
        const std::string path = cv::tempfile(ext);
        m.save(path);
        const Mask back = Mask::load(path);
        std::remove(path.c_str());
        EXPECT_EQ(back.frames(), 4) << ext;
        EXPECT_TRUE(back.isShifted()) << ext;
        EXPECT_EQ(cv::norm(back.data(), m.data(), NORM_INF), 0) << ext;
    }
}

const char* const kCalibration =
    "%YAML:1.0\n---\ncacti_calibration:\n"
    "   format: \"cacti_calibration 1\"\n"
    "   sensor_width: 2\n   sensor_height: 1\n   frames: 2\n   stage_step: 1.\n"
    "   design_file: \"[design.yml\"\n   origin: ORIGIN\n"
    "   fiducial_spacing: 0\n   fiducial_arm: 0\n   pitch_um: 0.\n"
    "   geometry: { rotation_deg: 0., shift_px: [ 0., 0. ], magnification: [ 1., 1. ], k1: 0. }\n"
    "   sigma: { rotation_deg: 0., shift_px: [ 0., 0. ], magnification: [ 0., 0. ], k1: 0. }\n"
    "   fit: { final_cost: 0., rms_px: 0., inliers: 0, outliers: 0, usable: 0,\n"
    "          message: \"}fit\", residuals_px: [], inlier_mask: [] }\n";

// kCalibration with its origin, and optionally its message (as YAML text), replaced.
MaskCalibration calibrationFromText(const std::string& origin, const std::string& message = "\"}fit\"")
{
    std::string text = kCalibration;
    text.replace(text.find("ORIGIN"), 6, origin);
    text.replace(text.find("\"}fit\""), 6, message);
    FileStorage fs(text, FileStorage::READ | FileStorage::MEMORY);
    MaskCalibration c;
    c.read(fs["cacti_calibration"]);
    return c;
}

TEST(CactiFuzzRegressions, calibrationOriginMustBeIntegers)
{
    // Casting 1e300 (or NaN, or 0.5 silently) to int is undefined behaviour, not a number.
    for (const char* origin : {"[ 1.e+300, 0 ]", "[ 0, .nan ]", "[ 0.5, 0 ]"})
        EXPECT_TRUE(
            throwsWith([&] { calibrationFromText(origin); }, "key 'origin' must be a pair of integers"))
            << origin;
    EXPECT_EQ(calibrationFromText("[ -3, 7 ]").origin, Point(-3, 7));
}

TEST(CactiFuzzRegressions, calibrationTextWithBracketsRoundTrips)
{
    // `fs << text` starts or ends a structure when the text starts with a bracket or a brace.
    const MaskCalibration c = calibrationFromText("[ 0, 0 ]");
    const std::string path = cv::tempfile(".yml");
    c.save(path);
    const MaskCalibration back = MaskCalibration::load(path);
    std::remove(path.c_str());
    EXPECT_EQ(back.designFile, "[design.yml");
    EXPECT_EQ(back.fit.message, "}fit");
}

TEST(CactiFuzzRegressions, simulationTextWithBracketsRoundTrips)
{
    const Simulation s = Simulation::parse("name: \"[card\"\nsource: { type: video, path: \"}clip.avi\" }\n");
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    s.write(out);
    const std::string text = out.releaseAndGetString();
    Simulation back;
    ASSERT_NO_THROW(back = Simulation::parse(text)) << text;
    EXPECT_EQ(back.name(), "[card");
    EXPECT_NE(text.find("}clip.avi"), std::string::npos) << text;
}

// FileStorage writes "scene " unquoted and reads back "scene": a description that ended in a space
// would change when saved, so the readers refuse it and say which key holds it.
TEST(CactiFuzzRegressions, stringsThatEndInASpaceAreRejected)
{
    EXPECT_TRUE(throwsWith(
        [] { Simulation::parse("source: { type: scene_folder, path: \"scene \", first_frame: 2 }\n"); },
        "simulation description: 'source.path' ends in a space"));
    EXPECT_TRUE(throwsWith([] { Simulation::parse("name: \"card \"\n"); }, "simulation description: 'name' ends in a space"));
    EXPECT_TRUE(throwsWith([] { calibrationFromText("[ 0, 0 ]", "\"fit \""); }, "key 'fit.message' ends in a space"));

    // A space inside a value, or before it, survives the round trip and stays allowed.
    const Simulation s = Simulation::parse("name: \" my card\"\nsource: { type: video, path: \"a b.avi\" }\n");
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    s.write(out);
    const std::string written = out.releaseAndGetString();
    Simulation back;
    ASSERT_NO_THROW(back = Simulation::parse(written)) << written;
    EXPECT_EQ(back.name(), " my card");
    EXPECT_NE(written.find("a b.avi"), std::string::npos) << written;
}

// FileStorage writes a text that begins and ends with the same quote as it stands, taking the
// quotes for its own: '"a"b"' came back as a parse error, '"x"' would come back as x. The readers
// refuse such text; a quote anywhere else survives the round trip.
TEST(CactiFuzzRegressions, stringsWrappedInQuotesAreRejected)
{
    auto calibration = [](const std::string& message) { return calibrationFromText("[ 0, 0 ]", message); };
    EXPECT_TRUE(throwsWith([&] { calibration("'\"a\"b\"'"); }, "key 'fit.message' begins and ends with \""));
    EXPECT_TRUE(throwsWith([&] { calibration("\"'fit'\""); }, "key 'fit.message' begins and ends with '"));
    EXPECT_TRUE(throwsWith([&] { calibration("'\"'"); }, "key 'fit.message' begins and ends with \""));
    EXPECT_TRUE(throwsWith([] { Simulation::parse("name: '\"card\"'\n"); },
                           "simulation description: 'name' begins and ends with \""));
    const Ptr<Solver> cls = Solver::create("cls");
    FileStorage params("%YAML:1.0\n---\nregularizer: \"'tv'\"\n", FileStorage::READ | FileStorage::MEMORY);
    EXPECT_TRUE(throwsWith([&] { cls->read(params.root()); }, "solver parameters: 'regularizer' begins and ends with '"));
    const Ptr<Solver> omp = Solver::create("omp");
    FileStorage ompParams("%YAML:1.0\n---\ndictionary: '\"atoms.yml\"'\n", FileStorage::READ | FileStorage::MEMORY);
    EXPECT_TRUE(throwsWith([&] { omp->read(ompParams.root()); }, "solver omp: 'dictionary' begins and ends with \""));

    const std::string dir = scratchDir("fuzz_regression_scene_quoted_name");
    utils::fs::createDirectories(dir);
    writeText(utils::fs::join(dir, "scene.yml"), "%YAML:1.0\n---\nname: '\"drop\"'\nrows: 3\n");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "'name' begins and ends with \""));
    utils::fs::remove_all(dir);

    // Quotes at one end only, or inside, are written escaped and read back as they were.
    for (const char* message : {"'\"fit\" converged'", "'it''s done'", "'\"half'", "\"'x' and 'y\""}) {
        const MaskCalibration c = calibration(message);
        FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
        out << "cacti_calibration" << "{";
        c.write(out);
        out << "}";
        FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
        MaskCalibration back;
        ASSERT_NO_THROW(back.read(in["cacti_calibration"])) << message;
        EXPECT_EQ(back.fit.message, c.fit.message) << message;
        EXPECT_NE(c.fit.message.find_first_of("'\""), std::string::npos) << message;
    }
}

TEST(CactiFuzzRegressions, sceneWithHugeTFailsAtTheFirstMissingMask)
{
    // T comes from the manifest: nothing T-sized may be allocated before the files are there.
    const std::string dir = scratchDir("fuzz_regression_scene_frames");
    utils::fs::createDirectories(dir);
    for (const char* name : {"mask_00.png", "mask_01.png", "meas_00.png"})
        ASSERT_TRUE(imwrite(utils::fs::join(dir, name), Mat(3, 4, CV_8U, Scalar(1))));
    writeText(utils::fs::join(dir, "scene.yml"),
              "%YAML:1.0\n---\nrows: 3\ncols: 4\nframes_per_measurement: 2000000000\nmeasurements: 1\n"
              "mask_pattern: \"mask_%02d.png\"\nmeas_pattern: \"meas_%02d.png\"\n"
              "mask_scale: 255.\npeak: 255.\n");
    EXPECT_TRUE(throwsWith([&] { Scene::load(dir); }, "mask_02.png"));
    utils::fs::remove_all(dir);
}

// setSolverParameters() once wrote string values with `fs << value`, which takes a leading '}' for
// the end of a structure and corrupted OpenCV's writer (a crash in FileStorage's destructor).
TEST(CactiFuzzRegressions, solverStringValueWithBrace)
{
    const Ptr<Solver> cls = Solver::create("cls");
    EXPECT_TRUE(throwsWith([&] { setSolverParameters(*cls, "regularizer=}x"); }, "regularizer=}x"));
}

}  // namespace
}  // namespace opencv_test
