// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace opencv_test {
namespace {

const int kT = 8, kSpacing = 64, kArm = 2, kMargin = 16;

// A printed Shifted-Normalized design with fiducials, larger than the sensor as the simulator prints
// it, so that a misregistered mask still covers the sensor.
struct Rig
{
    explicit Rig(Size s = Size(512, 512), int spacing = kSpacing)
        : sensor(s), spacing(spacing), origin(kMargin + kT - 1, kMargin),
          design(Mask::shiftedNormalized(s + Size(2 * kMargin, 2 * kMargin), kT, 3, 11)
                     .withFiducials(spacing, kArm))
    {
    }

    /* A static-mask capture of a white scene: sub-frame 0 rendered with 8x8 point samples per pixel
       (the renderer's edges snap to 1/8 px, which keeps a test fast; cacti_calibration_trials renders
       with 16x16 for doc/calibration.md's figures), plus read noise of 1% of full scale, as a
       12-bit-like integer image with an offset, which the detector must normalise away. */
    Mat capture(const MaskGeometry& g, uint64 seed, double blur = 0) const
    {
        Mat seen = projectMask(design, sensor, origin, g, StageMotion(), blur, 8).pattern(0).clone();
        RNG rng(seed);
        Mat noise(sensor, CV_32F);
        rng.fill(noise, RNG::NORMAL, 0, 0.01);
        seen += noise;
        Mat out;
        seen.convertTo(out, CV_16U, 4000, 64);
        return out;
    }

    // Where the truth puts a design cell.
    Point2d truth(Point2d cell, const MaskGeometry& g) const
    {
        return mapMaskPoint(Point2d(cell.x - origin.x, cell.y - origin.y), sensor, g);
    }

    Size sensor;
    int spacing;
    Point origin;
    Mask design;
};

MaskGeometry geometry(double rotation, Point2d shift, Point2d magnification)
{
    MaskGeometry g;
    g.rotation = rotation;
    g.shift = shift;
    g.magnification = magnification;
    return g;
}

MaskGeometry randomGeometry(RNG& rng)
{
    return geometry(rng.uniform(-0.5, 0.5), Point2d(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)),
                    Point2d(rng.uniform(0.98, 1.02), rng.uniform(0.98, 1.02)));
}

// Moves a tenth of the detections by 1 to 4 px: wrong marks that the detector could not tell apart.
std::vector<int> corrupt(FiducialDetections& d, RNG& rng)
{
    std::vector<int> moved;
    const int n = (int)d.positions.size();
    for (int i = 0; i < n; i++)
        if ((int)moved.size() < n / 10 && rng.uniform(0.0, 1.0) < 0.15) {
            const double angle = rng.uniform(0.0, 2 * CV_PI), length = rng.uniform(1.0, 4.0);
            d.positions[i] += Point2d(length * std::cos(angle), length * std::sin(angle));
            moved.push_back(i);
        }
    return moved;
}

// Paints the guard square and cross of a few marks dark, as dust would.
std::vector<Point2d> occlude(Mat& capture, const Rig& rig, const MaskGeometry& g, int count, RNG& rng)
{
    std::vector<Point2d> hidden;
    const Rect sensor(Point(0, 0), capture.size());
    while ((int)hidden.size() < count) {
        // Marks sit on native cells spacing/2 + k·spacing; keep to those well inside the sensor.
        const int i = rng.uniform(1, rig.sensor.height / rig.spacing - 1),
                  j = rng.uniform(1, rig.sensor.width / rig.spacing - 1);
        const Point2d cell(j * rig.spacing + rig.spacing / 2, i * rig.spacing + rig.spacing / 2);
        if (std::find(hidden.begin(), hidden.end(), cell) != hidden.end())
            continue;
        const Point2d at = rig.truth(cell, g);
        capture(Rect((int)at.x - 6, (int)at.y - 6, 13, 13) & sensor).setTo(64);
        hidden.push_back(cell);
    }
    return hidden;
}

// The fit's errors against the truth, each the larger of its two axes.
struct Errors
{
    double shift, rotation, magnification;
};

Errors errorsOf(const GeometryFit& fit, const MaskGeometry& truth)
{
    const Point2d ds = fit.geometry.shift - truth.shift,
                  dm = fit.geometry.magnification - truth.magnification;
    return {std::max(std::abs(ds.x), std::abs(ds.y)), std::abs(fit.geometry.rotation - truth.rotation),
            std::max(std::abs(dm.x), std::abs(dm.y))};
}

TEST(CactiCalibration, fiducials_are_crosses_in_closed_guard_squares)
{
    const Mask plain = Mask::shiftedNormalized(Size(64, 48), kT, 3, 5);
    const Mask marked = plain.withFiducials(16, 2);
    ASSERT_TRUE(marked.isShifted());
    const Mat n = marked.data();
    // Mark at native cell (8, 8): the cross is open, the rest of its 9×9 guard is closed.
    for (int dy = -4; dy <= 4; dy++)
        for (int dx = -4; dx <= 4; dx++) {
            const bool cross = (dy == 0 && std::abs(dx) <= 2) || (dx == 0 && std::abs(dy) <= 2);
            EXPECT_EQ(n.at<float>(8 + dy, 8 + dx), cross ? 1.f : 0.f) << dx << "," << dy;
        }
    // Away from the marks the design is untouched.
    const Rect away(0, 0, 3, 3);
    EXPECT_EQ(norm(n(away), plain.data()(away), NORM_INF), 0.0);
    // Guards never overlap, even at the densest spacing.
    const Mat dense = plain.withFiducials(4, 1).data();
    EXPECT_EQ(dense.at<float>(2, 2), 1.f);
    EXPECT_EQ(dense.at<float>(1, 1), 0.f);
    EXPECT_EQ(dense.at<float>(2, 6), 1.f);
}

TEST(CactiCalibration, finds_each_mark_to_sub_pixel_and_reports_those_at_the_border)
{
    const Rig rig;
    const MaskGeometry g = geometry(0.3, Point2d(2.3, -1.7), Point2d(1.013, 0.987));
    const FiducialDetections d =
        detectFiducials(rig.capture(g, 1, 0.3), rig.design, rig.origin, rig.spacing, kArm);
    ASSERT_EQ(d.positions.size(), d.design.size());
    // 8×8 marks fall on a 512² sensor; the guess is the identity, 2 to 5 px off at the corners.
    EXPECT_EQ(d.expected, (int)(d.positions.size() + d.partial.size() + d.lowContrast.size())) << d.report;
    EXPECT_GE((int)d.positions.size(), 60) << d.report;
    EXPECT_TRUE(d.lowContrast.empty()) << d.report;
    double worst = 0, sum2 = 0;
    for (size_t i = 0; i < d.positions.size(); i++) {
        const Point2d e = d.positions[i] - rig.truth(d.design[i], g);
        worst = std::max(worst, std::hypot(e.x, e.y));
        sum2 += e.dot(e);
    }
    EXPECT_LT(worst, 0.12);
    EXPECT_LT(std::sqrt(sum2 / d.positions.size()), 0.05);

    // Pushed against the border, the marks of the first column are cut by it: reported, not measured.
    const MaskGeometry edge = geometry(0, Point2d(-5, 0), Point2d(1, 1));
    const FiducialDetections cut =
        detectFiducials(rig.capture(edge, 2), rig.design, rig.origin, rig.spacing, kArm, edge);
    EXPECT_GE(cut.partial.size(), 8u) << cut.report;
    for (const Point2d& cell : cut.partial)
        EXPECT_LT(rig.truth(cell, edge).x, 6.0);
    for (const Point2d& p : cut.positions)
        EXPECT_GT(p.x, 4.0);
    EXPECT_NE(cut.report.find("partial"), String::npos);
}

TEST(CactiCalibration, occluded_marks_are_dropped_and_reported_never_guessed)
{
    const Rig rig;
    const MaskGeometry g = geometry(-0.2, Point2d(-1.2, 0.8), Point2d(0.995, 1.008));
    Mat capture = rig.capture(g, 3);
    RNG rng(4);
    const std::vector<Point2d> hidden = occlude(capture, rig, g, 4, rng);
    const FiducialDetections d = detectFiducials(capture, rig.design, rig.origin, rig.spacing, kArm);
    ASSERT_EQ(d.lowContrast.size(), hidden.size()) << d.report;
    for (const Point2d& cell : hidden) {
        EXPECT_NE(std::find(d.lowContrast.begin(), d.lowContrast.end(), cell), d.lowContrast.end());
        EXPECT_EQ(std::find(d.design.begin(), d.design.end(), cell), d.design.end());
    }
}

#ifdef CACTI_HAVE_CERES

TEST(CactiCalibration, recovers_the_misregistration_despite_ten_percent_outliers)
{
    const Rig rig;
    RNG rng(2024);
    for (int trial = 0; trial < 2; trial++) {
        const MaskGeometry g = randomGeometry(rng);
        Mat capture = rig.capture(g, 10 + trial);
        occlude(capture, rig, g, 3, rng);
        FiducialDetections d = detectFiducials(capture, rig.design, rig.origin, rig.spacing, kArm);
        const std::vector<int> moved = corrupt(d, rng);
        ASSERT_GE(moved.size(), 4u);
        const GeometryFit fit = fitMaskGeometry(d, rig.sensor);
        ASSERT_TRUE(fit.usable) << fit.message;
        const Errors e = errorsOf(fit, g);
        EXPECT_LT(e.shift, 0.05) << fit.message;
        EXPECT_LT(e.rotation, 0.01);
        EXPECT_LT(e.magnification, 1e-4);
        // The wrong detections, and only they, are the outliers.
        EXPECT_EQ(fit.outliers, (int)moved.size());
        for (int i : moved)
            EXPECT_EQ(fit.inlierMask[i], 0) << i;
        EXPECT_LT(fit.rmsResidual, 0.06);
    }
}

TEST(CactiCalibration, the_covariance_is_finite_positive_and_matches_the_errors)
{
    const Rig rig;
    const MaskGeometry g = geometry(0.41, Point2d(-2.6, 1.9), Point2d(1.017, 0.984));
    const GeometryFit fit = fitMaskGeometry(
        detectFiducials(rig.capture(g, 5), rig.design, rig.origin, rig.spacing, kArm), rig.sensor);
    ASSERT_TRUE(fit.usable) << fit.message;
    const double sigmas[] = {fit.sigmaRotation, fit.sigmaShift.x, fit.sigmaShift.y, fit.sigmaMagnification.x,
                             fit.sigmaMagnification.y};
    for (double s : sigmas) {
        EXPECT_TRUE(std::isfinite(s));
        EXPECT_GT(s, 0);
    }
    // The residuals are a few hundredths of a pixel, and with ~60 marks the shift's σ is ~1/8 of that.
    EXPECT_LT(fit.sigmaShift.x, 0.02);
    EXPECT_GT(fit.sigmaShift.x, 0.0005);
    const double k = 4;
    EXPECT_LT(std::abs(fit.geometry.rotation - g.rotation), k * fit.sigmaRotation);
    EXPECT_LT(std::abs(fit.geometry.shift.x - g.shift.x), k * fit.sigmaShift.x);
    EXPECT_LT(std::abs(fit.geometry.shift.y - g.shift.y), k * fit.sigmaShift.y);
    EXPECT_LT(std::abs(fit.geometry.magnification.x - g.magnification.x), k * fit.sigmaMagnification.x);
    EXPECT_LT(std::abs(fit.geometry.magnification.y - g.magnification.y), k * fit.sigmaMagnification.y);
    EXPECT_EQ(fit.sigmaK1, 0);
    EXPECT_GT(fit.finalCost, 0);

    // The optional radial term is fitted as zero here, within its own σ.
    GeometryFitOptions radial;
    radial.radialDistortion = true;
    const GeometryFit withK1 = fitMaskGeometry(
        detectFiducials(rig.capture(g, 5), rig.design, rig.origin, rig.spacing, kArm), rig.sensor, radial);
    ASSERT_TRUE(withK1.usable) << withK1.message;
    EXPECT_GT(withK1.sigmaK1, 0);
    EXPECT_LT(std::abs(withK1.k1), 4 * withK1.sigmaK1 + 1e-5);
}

TEST(CactiCalibration, a_radial_term_is_recovered_from_exact_marks)
{
    const Size sensor(512, 512);
    const MaskGeometry g = geometry(0.2, Point2d(1, -2), Point2d(1.01, 0.99));
    FiducialDetections d;
    for (int b = 20; b < 512; b += 40)
        for (int a = 20; a < 512; a += 40) {
            d.design.emplace_back(a, b);
            d.positions.push_back(mapMaskPoint(Point2d(a, b), sensor, g, 2e-4));
        }
    GeometryFitOptions options;
    options.radialDistortion = true;
    const GeometryFit fit = fitMaskGeometry(d, sensor, options);
    EXPECT_NEAR(fit.k1, 2e-4, 1e-8);
    EXPECT_NEAR(fit.geometry.rotation, 0.2, 1e-6);
    EXPECT_LT(fit.rmsResidual, 1e-6);
    // The predicted masks cannot show that term; they refuse rather than drop it silently.
    EXPECT_TRUE(throwsWith([&] { predictMasks(Mask::shiftedRandom(sensor, 4), sensor, Point(3, 0), fit); },
                           "radial term"));
}

TEST(CactiCalibration, fewer_marks_than_parameters_is_a_clear_error)
{
    const Size sensor(512, 512);
    FiducialDetections d;
    for (int i = 0; i < 4; i++) {
        d.design.emplace_back(100 + 50 * i, 100 + 30 * i);
        d.positions.push_back(d.design.back());
    }
    EXPECT_TRUE(throwsWith([&] { fitMaskGeometry(d, sensor); }, "only 4 fiducials were found: too few"));
    GeometryFitOptions radial;
    radial.radialDistortion = true;
    d.design.emplace_back(400, 50);
    d.positions.push_back(d.design.back());
    EXPECT_NO_THROW(fitMaskGeometry(d, sensor));
    EXPECT_TRUE(throwsWith([&] { fitMaskGeometry(d, sensor, radial); }, "has 6 parameters but only 5"));

    // A capture that shows almost no marks: the detector reports them lost, and the fit refuses.
    const Rig rig(Size(512, 512));
    const MaskGeometry g = geometry(0.1, Point2d(0.5, 0.5), Point2d(1, 1));
    Mat capture = rig.capture(g, 6);
    capture(Rect(0, 0, 512, 448)).setTo(64);
    capture(Rect(0, 448, 320, 64)).setTo(64);
    const FiducialDetections few = detectFiducials(capture, rig.design, rig.origin, rig.spacing, kArm);
    EXPECT_LT(few.positions.size(), 5u) << few.report;
    EXPECT_GE(few.lowContrast.size(), 55u) << few.report;
    EXPECT_TRUE(throwsWith([&] { fitMaskGeometry(few, rig.sensor); }, "too few"));
}

TEST(CactiCalibration, collinear_marks_give_an_unusable_fit_not_a_wrong_one)
{
    const Size sensor(512, 512);
    FiducialDetections d;
    for (int a = 20; a < 512; a += 40) {
        d.design.emplace_back(a, 256);
        d.positions.push_back(d.design.back() + Point2d(0.5, 0));
    }
    const GeometryFit fit = fitMaskGeometry(d, sensor);
    EXPECT_FALSE(fit.usable);
    EXPECT_NE(fit.message.find("covariance"), String::npos) << fit.message;
    EXPECT_TRUE(throwsWith([&] { predictMasks(Mask::shiftedRandom(sensor, 4), sensor, Point(3, 0), fit); },
                           "not usable"));
}

TEST(CactiCalibration, predicted_masks_are_the_design_projected_by_the_fit)
{
    const Rig rig(Size(256, 256), 32);
    const MaskGeometry g = geometry(0.25, Point2d(1.4, -0.6), Point2d(1.006, 0.996));
    const GeometryFit fit = fitMaskGeometry(
        detectFiducials(rig.capture(g, 7), rig.design, rig.origin, rig.spacing, kArm), rig.sensor);
    ASSERT_TRUE(fit.usable) << fit.message;
    StageMotion blur;
    blur.continuous = true;
    const Mask predicted = predictMasks(rig.design, rig.sensor, rig.origin, fit, blur, 0.3);
    const Mask expected = projectMask(rig.design, rig.sensor, rig.origin, fit.geometry, blur, 0.3);
    ASSERT_EQ(predicted.frames(), kT);
    for (int t = 0; t < kT; t++)
        EXPECT_EQ(norm(predicted.pattern(t), expected.pattern(t), NORM_INF), 0.0);
    // Close to what the sensor truly sees, unlike the design placed on the grid.
    const Mask truth = projectMask(rig.design, rig.sensor, rig.origin, g, blur, 0.3);
    const Mask designed = projectMask(rig.design, rig.sensor, rig.origin, MaskGeometry(), blur, 0.3);
    const double fitted = norm(predicted.pattern(3), truth.pattern(3), NORM_L1) / (256 * 256);
    const double unfitted = norm(designed.pattern(3), truth.pattern(3), NORM_L1) / (256 * 256);
    EXPECT_LT(fitted, 0.02);
    EXPECT_GT(unfitted, 0.2);
}

#else

TEST(CactiCalibration, without_ceres_the_fit_says_that_it_needs_it)
{
    FiducialDetections d;
    for (int i = 0; i < 8; i++) {
        d.design.emplace_back(40 * i, 30 * (i % 3));
        d.positions.push_back(d.design.back());
    }
    EXPECT_TRUE(throwsWith([&] { fitMaskGeometry(d, Size(512, 512)); }, "needs Ceres"));
    try {
        fitMaskGeometry(d, Size(512, 512));
    } catch (const cv::Exception& e) {
        EXPECT_EQ(e.code, Error::StsNotImplemented);
    }
}

#endif

TEST(CactiCalibration, bad_inputs_name_the_problem)
{
    const Rig rig(Size(128, 128), 32);
    EXPECT_TRUE(throwsWith([&] { detectFiducials(Mat(), rig.design, rig.origin, 32); }, "single-channel"));
    EXPECT_TRUE(throwsWith([&] { detectFiducials(Mat(128, 128, CV_8UC3), rig.design, rig.origin, 32); },
                           "single-channel"));
    EXPECT_TRUE(
        throwsWith([&] { detectFiducials(Mat(128, 128, CV_8U, Scalar(9)), rig.design, rig.origin, 32); },
                   "no contrast"));
    EXPECT_TRUE(throwsWith(
        [&] { detectFiducials(rig.capture(MaskGeometry(), 1), rig.design, rig.origin, 2); }, "spacing"));
#ifdef CACTI_HAVE_CERES
    FiducialDetections d;
    d.positions.resize(6);
    EXPECT_TRUE(throwsWith([&] { fitMaskGeometry(d, rig.sensor); }, "design cell"));
#endif
}

// A calibration with a distinct value in every field, so that a round trip that drops or swaps one
// shows. It needs no fit, hence no Ceres.
MaskCalibration exampleCalibration()
{
    MaskCalibration c;
    c.sensorSize = Size(40, 32);
    c.frames = 4;
    c.stageStep = 1;
    c.origin = Point(9, 6);
    c.designFile = "some/where/design.yml";
    c.design = Mask::shiftedNormalized(Size(40 + 12, 32 + 12), 4, 2, 3).withFiducials(16, 2);
    c.fiducialSpacing = 16;
    c.fiducialArm = 2;
    c.pitchUm = 4.5;
    c.measured = Mask::slmRandom(Size(40, 32), 4, 0.1, 5);
    GeometryFit& f = c.fit;
    f.geometry = geometry(0.123456789, Point2d(1.25, -2.5), Point2d(1.0123, 0.9876));
    f.k1 = 1e-5;
    f.sigmaRotation = 3e-4;
    f.sigmaShift = Point2d(2e-3, 3e-3);
    f.sigmaMagnification = Point2d(4e-6, 5e-6);
    f.sigmaK1 = 6e-7;
    f.finalCost = 0.0125;
    f.rmsResidual = 0.0321;
    f.inliers = 3;
    f.outliers = 1;
    f.residuals = {0.01, 0.02, 2.5, 0.03};
    f.inlierMask = {1, 1, 0, 1};
    f.usable = true;
    f.message = "usable: 3 inliers";
    return c;
}

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream(path) << text;
}

// Loads @p path and returns the exception's message ("" when it loaded).
std::string loadError(const std::string& path)
{
    try {
        MaskCalibration::load(path);
    } catch (const cv::Exception& e) {
        return e.err;
    }
    return "";
}

TEST(CactiCalibration, file_round_trip_preserves_everything)
{
    const MaskCalibration c = exampleCalibration();
    const std::string path = cv::tempfile(".yml");
    c.save(path);
    const MaskCalibration b = MaskCalibration::load(path);
    std::remove(path.c_str());
    EXPECT_EQ(b.sensorSize, c.sensorSize);
    EXPECT_EQ(b.frames, c.frames);
    EXPECT_EQ(b.stageStep, c.stageStep);
    EXPECT_EQ(b.origin, c.origin);
    EXPECT_EQ(b.designFile, c.designFile);
    EXPECT_EQ(b.fiducialSpacing, c.fiducialSpacing);
    EXPECT_EQ(b.fiducialArm, c.fiducialArm);
    EXPECT_EQ(b.pitchUm, c.pitchUm);
    const GeometryFit &f = b.fit, &g = c.fit;
    // YAML keeps doubles to 16 significant digits.
    EXPECT_NEAR(f.geometry.rotation, g.geometry.rotation, 1e-15);
    EXPECT_NEAR(norm(f.geometry.shift - g.geometry.shift), 0, 1e-15);
    EXPECT_NEAR(norm(f.geometry.magnification - g.geometry.magnification), 0, 1e-15);
    EXPECT_DOUBLE_EQ(f.k1, g.k1);
    EXPECT_DOUBLE_EQ(f.sigmaRotation, g.sigmaRotation);
    EXPECT_DOUBLE_EQ(f.sigmaShift.x, g.sigmaShift.x);
    EXPECT_DOUBLE_EQ(f.sigmaShift.y, g.sigmaShift.y);
    EXPECT_DOUBLE_EQ(f.sigmaMagnification.x, g.sigmaMagnification.x);
    EXPECT_DOUBLE_EQ(f.sigmaMagnification.y, g.sigmaMagnification.y);
    EXPECT_DOUBLE_EQ(f.sigmaK1, g.sigmaK1);
    EXPECT_DOUBLE_EQ(f.finalCost, g.finalCost);
    EXPECT_DOUBLE_EQ(f.rmsResidual, g.rmsResidual);
    EXPECT_EQ(f.inliers, g.inliers);
    EXPECT_EQ(f.outliers, g.outliers);
    EXPECT_EQ(f.usable, g.usable);
    EXPECT_EQ(f.message, g.message);
    EXPECT_EQ(f.residuals, g.residuals);
    EXPECT_EQ(f.inlierMask, g.inlierMask);
    ASSERT_FALSE(b.design.empty());
    EXPECT_TRUE(b.design.isShifted());
    EXPECT_EQ(norm(b.design.data(), c.design.data(), NORM_INF), 0.0);
    ASSERT_FALSE(b.measured.empty());
    EXPECT_EQ(b.measured.size(), c.measured.size());
    EXPECT_EQ(norm(b.measured.data(), c.measured.data(), NORM_INF), 0.0);
    // The predicted masks follow from what was loaded.
    const Mask m = b.masks();
    const Mask direct = projectMask(c.design, c.sensorSize, c.origin, c.fit.geometry);
    EXPECT_LT(norm(m.data(), direct.data(), NORM_INF), 1e-5);
}

TEST(CactiCalibration, file_without_measured_masks_or_embedded_design_refers_to_the_design_file)
{
    MaskCalibration c = exampleCalibration();
    const std::string designPath = cv::tempfile(".yml"), path = cv::tempfile(".yml");
    c.design.save(designPath);
    const Mask design = c.design;
    c.design = Mask();
    c.measured = Mask();
    c.designFile = designPath;
    c.save(path);
    const MaskCalibration b = MaskCalibration::load(path);
    EXPECT_TRUE(b.design.empty());
    EXPECT_TRUE(b.measured.empty());
    const Mask m = b.masks();
    std::remove(path.c_str());
    std::remove(designPath.c_str());
    EXPECT_LT(norm(m.data(), projectMask(design, c.sensorSize, c.origin, c.fit.geometry).data(), NORM_INF),
              1e-5);
}

TEST(CactiCalibration, file_with_a_missing_or_bad_key_names_it)
{
    const std::string path = cv::tempfile(".yml");
    exampleCalibration().save(path);
    const std::string good = readText(path);
    ASSERT_EQ(loadError(path), "");
    struct Case
    {
        std::string line, replacement, key;
    };
    const std::vector<Case> cases = {
        {"      rms_px:", "", "'fit.rms_px'"},
        {"   frames:", "", "'frames'"},
        {"   stage_step:", "", "'stage_step'"},
        {"   design_file:", "", "'design_file'"},
        {"      rotation_deg:", "      rotation_deg: abc", "'geometry.rotation_deg'"},
        {"      shift_px:", "      shift_px: [ 1. ]", "'geometry.shift_px'"},
    };
    for (const Case& k : cases) {
        // The first line that starts with the key: geometry comes before sigma.
        const size_t at = good.find("\n" + k.line);
        ASSERT_NE(at, std::string::npos) << k.line;
        const size_t end = good.find('\n', at + 1);
        writeText(path, good.substr(0, at + 1) + k.replacement + (k.replacement.empty() ? "" : "\n") +
                            good.substr(end + 1));
        const std::string err = loadError(path);
        EXPECT_NE(err.find(k.key), std::string::npos) << k.key << ": " << err;
        EXPECT_NE(err.find(path), std::string::npos) << err;
    }
    writeText(path, good.substr(0, good.size() / 3) + "\n  ]: {[\n");
    EXPECT_NE(loadError(path), "");
    writeText(path, "%YAML:1.0\nsomething_else: 1\n");
    EXPECT_NE(loadError(path).find("'cacti_calibration'"), std::string::npos) << loadError(path);
    std::remove(path.c_str());
    EXPECT_NE(loadError(path).find("cannot open"), std::string::npos);
}

/* A calibration sequence as a bench records it: a flat white scene through the mask while the stage
   moves one cell per sub-frame (so each capture is a motion-blurred effective mask), a vignetted flat
   field averaged over 16 frames, a dark frame with a fixed-pattern offset, read noise of 1% of full
   scale on each capture, 16-bit counts. @p dust multiplies the light that reaches the sensor through
   the mask (a speck on the mask or the cover glass), not the flat, which is taken without the mask. */
struct Sequence
{
    static constexpr double kFull = 4000, kNoise = 40, kFlatNoise = 10;

    Sequence(const Rig& rig, const MaskGeometry& g, uint64 seed, int repeats = 1, const Mat& dust = Mat())
    {
        StageMotion moving;
        moving.continuous = true;
        truth = projectMask(rig.design, rig.sensor, rig.origin, g, moving, 0.3, 8);
        RNG rng(seed);
        const Size s = rig.sensor;
        Mat offset(s, CV_32F);
        rng.fill(offset, RNG::UNIFORM, 54, 74);
        signal.create(s, CV_32F);
        const Point2f c((s.width - 1) / 2.f, (s.height - 1) / 2.f);
        const float r2 = c.x * c.x + c.y * c.y;
        for (int y = 0; y < s.height; y++)
            for (int x = 0; x < s.width; x++)
                signal.at<float>(y, x) =
                    (float)(kFull * (1 - 0.4 * ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y)) / r2));
        auto frame = [&](const Mat& light, double sigma) {
            Mat noise(s, CV_32F), out;
            rng.fill(noise, RNG::NORMAL, 0, sigma);
            Mat(offset + light + noise).convertTo(out, CV_16U);
            return out;
        };
        dark = frame(Mat::zeros(s, CV_32F), kNoise / 4);
        flat = frame(signal, kFlatNoise);
        for (int k = 0; k < repeats; k++)
            for (int t = 0; t < truth.frames(); t++) {
                Mat light = truth.pattern(t).mul(signal);
                if (!dust.empty())
                    light = light.mul(dust);
                captures.push_back(frame(light, kNoise));
            }
    }

    /* The RMS error a perfect estimator would make: each capture's and the flat's noise over the flat
       signal, ignoring the clipping to [0, 1], which only lowers it. */
    double expectedRms(int repeats) const
    {
        double e = 0;
        for (int t = 0; t < truth.frames(); t++) {
            Mat m = truth.pattern(t);
            Mat v = (kNoise * kNoise / repeats + m.mul(m) * (kFlatNoise * kFlatNoise)) / signal.mul(signal);
            e += sum(v)[0];
        }
        return std::sqrt(e / ((double)signal.total() * truth.frames()));
    }

    Mask truth;
    Mat signal, flat, dark;
    std::vector<Mat> captures;
};

double rmsBetween(const Mask& a, const Mask& b)
{
    double e = 0;
    for (int t = 0; t < a.frames(); t++)
        e += std::pow(norm(a.pattern(t), b.pattern(t), NORM_L2), 2);
    return std::sqrt(e / ((double)a.size().area() * a.frames()));
}

const MaskGeometry kBench = geometry(0.3, Point2d(1.7, -0.8), Point2d(1.01, 0.995));

TEST(CactiCalibration, measured_masks_match_the_true_effective_masks_within_the_noise)
{
    const Rig rig(Size(256, 256));
    const Sequence seq(rig, kBench, 5);
    Mat low;
    const Mask measured = measureMasks(seq.captures, seq.flat, seq.dark, kT, low);
    ASSERT_EQ(measured.frames(), kT);
    ASSERT_EQ(measured.size(), rig.sensor);
    EXPECT_EQ(countNonZero(low), 0);
    const double rms = rmsBetween(measured, seq.truth), expected = seq.expectedRms(1);
    std::printf("measured vs true effective masks: RMS %.4f (noise alone %.4f)\n", rms, expected);
    // Forgetting the dark (about 0.02 over the flat) or the vignetting (up to 40%) would exceed this.
    EXPECT_LT(rms, 1.1 * expected);
    double lo, hi;
    minMaxLoc(measured.data(), &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_LE(hi, 1);
    // The measurement is blurred by the stage's travel: it matches the continuous prediction, and not
    // the parked one, whose edges are sharper.
    const Mask parked = projectMask(rig.design, rig.sensor, rig.origin, kBench, StageMotion(), 0.3, 8);
    EXPECT_GT(rmsBetween(measured, parked), 2 * rms);
}

TEST(CactiCalibration, repeated_sequences_are_averaged)
{
    const Rig rig(Size(256, 256));
    const Sequence once(rig, kBench, 6), four(rig, kBench, 6, 4);
    const double rms1 = rmsBetween(measureMasks(once.captures, once.flat, once.dark, kT), once.truth);
    const double rms4 = rmsBetween(measureMasks(four.captures, four.flat, four.dark, kT), four.truth);
    std::printf("one sequence: RMS %.4f, four averaged: %.4f (noise alone %.4f)\n", rms1, rms4,
                four.expectedRms(4));
    EXPECT_LT(rms4, 1.1 * four.expectedRms(4));
    EXPECT_LT(rms4, 0.65 * rms1);
}

TEST(CactiCalibration, dust_is_flagged_and_clean_pixels_are_not)
{
    const Rig rig(Size(256, 256));
    // A speck of 3 px σ that stops up to 70% of the light, away from the marks.
    Mat dust(rig.sensor, CV_32F);
    const Point2d speck(90, 150);
    for (int y = 0; y < dust.rows; y++)
        for (int x = 0; x < dust.cols; x++) {
            const double r2 = (x - speck.x) * (x - speck.x) + (y - speck.y) * (y - speck.y);
            dust.at<float>(y, x) = (float)(1 - 0.7 * std::exp(-r2 / (2 * 3.0 * 3.0)));
        }
    const Sequence seq(rig, kBench, 7, 1, dust);
    Mat low;
    const Mask measured = measureMasks(seq.captures, seq.flat, seq.dark, kT, low);
    // The model's prediction, with a fit's error in the shift.
    StageMotion moving;
    moving.continuous = true;
    const MaskGeometry fitted =
        geometry(kBench.rotation, kBench.shift + Point2d(0.02, -0.02), kBench.magnification);
    const Mask predicted = projectMask(rig.design, rig.sensor, rig.origin, fitted, moving, 0.3, 8);
    const double threshold = 0.2;
    const MaskComparison c = compareMasks(measured, predicted, threshold, low);
    std::printf("%s\n", c.report.c_str());
    ASSERT_EQ(c.flagged.size(), rig.sensor);
    ASSERT_EQ(c.flagged.type(), CV_8U);

    // What the dust takes away at its most open pattern decides whether it is visible; pixels within
    // 0.1 of the threshold may go either way.
    Mat open(rig.sensor, CV_32F, Scalar(0));
    for (int t = 0; t < kT; t++)
        open = max(open, seq.truth.pattern(t));
    const Mat loss = (1 - dust).mul(open);
    int truePositives = 0, falseNegatives = 0, falsePositives = 0, trueNegatives = 0;
    for (int y = 0; y < loss.rows; y++)
        for (int x = 0; x < loss.cols; x++) {
            const float l = loss.at<float>(y, x);
            const bool flagged = c.flagged.at<uchar>(y, x) != 0;
            if (l > threshold + 0.1)
                (flagged ? truePositives : falseNegatives)++;
            else if (l < threshold - 0.1)
                (flagged ? falsePositives : trueNegatives)++;
        }
    std::printf("dust: %d flagged, %d missed; clean: %d flagged, %d not\n", truePositives, falseNegatives,
                falsePositives, trueNegatives);
    EXPECT_GE(truePositives, 10);
    EXPECT_EQ(falseNegatives, 0);
    EXPECT_EQ(falsePositives, 0);
    EXPECT_GT(trueNegatives, rig.sensor.area() * 9 / 10);
    EXPECT_EQ(c.unmeasuredCount, 0);
    EXPECT_LE(c.flaggedCount,
              truePositives + rig.sensor.area() - truePositives - falsePositives - trueNegatives);
    // Away from the dust the measurement agrees with the model to the noise and the model's own error.
    const double modelError = rmsBetween(predicted, seq.truth);
    EXPECT_LT(c.rmsUnflagged, 1.1 * std::hypot(seq.expectedRms(1), modelError));
    EXPECT_GT(c.maxDifference, threshold + 0.1);
}

TEST(CactiCalibration, pixels_without_flat_signal_are_not_divided_but_flagged)
{
    const Rig rig(Size(128, 128), 32);
    Sequence seq(rig, MaskGeometry(), 8);
    const Rect dead(10, 20, 5, 4);
    seq.dark(dead).copyTo(seq.flat(dead));
    seq.flat.at<ushort>(60, 70) = 0;  // below the dark: a negative flat signal
    Mat low;
    const Mask measured = measureMasks(seq.captures, seq.flat, seq.dark, kT, low);
    ASSERT_EQ(low.type(), CV_8U);
    EXPECT_EQ(countNonZero(low), dead.area() + 1);
    EXPECT_EQ(countNonZero(low(dead)), dead.area());
    EXPECT_NE(low.at<uchar>(60, 70), 0);
    EXPECT_TRUE(checkRange(measured.data(), true, nullptr, 0, 1));
    EXPECT_EQ(countNonZero(measured.pattern(0)(dead)), 0);
    const MaskComparison c = compareMasks(measured, seq.truth, 0.2, low);
    EXPECT_EQ(c.unmeasuredCount, dead.area() + 1);
    EXPECT_EQ(countNonZero(c.flagged(dead)), dead.area());
    EXPECT_GE(c.flaggedCount, c.unmeasuredCount);
}

TEST(CactiCalibration, measured_mask_bad_inputs_name_the_problem)
{
    const Size s(64, 48);
    const Mat flat(s, CV_16U, Scalar(3000)), dark(s, CV_16U, Scalar(60));
    std::vector<Mat> seq(kT, Mat(s, CV_16U, Scalar(1000)));
    EXPECT_NO_THROW(measureMasks(seq, flat, dark, kT));
    EXPECT_NO_THROW(measureMasks(seq, flat, noArray(), kT));
    std::vector<Mat> seven(seq.begin(), seq.end() - 1);
    EXPECT_TRUE(throwsWith([&] { measureMasks(seven, flat, dark, kT); }, "7 captures for T = 8"));
    std::vector<Mat> resized = seq;
    resized[3] = Mat(Size(32, 48), CV_16U, Scalar(1000));
    EXPECT_TRUE(throwsWith([&] { measureMasks(resized, flat, dark, kT); },
                           "capture 3 is 32x48, but the flat is 64x48"));
    std::vector<Mat> mixed = seq;
    mixed[2] = Mat(s, CV_8U, Scalar(100));
    EXPECT_TRUE(throwsWith([&] { measureMasks(mixed, flat, dark, kT); },
                           "capture 2 is 64x48 CV_8UC1, but the flat is 64x48 CV_16UC1"));
    std::vector<Mat> colour = seq;
    colour[5] = Mat(s, CV_16UC3);
    EXPECT_TRUE(throwsWith([&] { measureMasks(colour, flat, dark, kT); }, "capture 5 has 3 channels"));
    EXPECT_TRUE(throwsWith([&] { measureMasks(seq, flat, Mat(Size(10, 10), CV_16U), kT); },
                           "the dark frame is 10x10, but the flat is 64x48"));
    EXPECT_TRUE(throwsWith([&] { measureMasks(seq, Mat(), dark, kT); }, "flat-field frame is empty"));
    EXPECT_TRUE(throwsWith([&] { measureMasks(seq, dark, dark, kT); }, "the flat has no signal"));
    EXPECT_TRUE(throwsWith([&] { measureMasks(seq, flat, dark, kT, noArray(), 0); }, "minFlat"));

    const Mask eight = measureMasks(seq, flat, dark, kT);
    const Mask four = measureMasks(std::vector<Mat>(seq.begin(), seq.begin() + 4), flat, dark, 4);
    const Mask smaller = Mask::fromPatterns(std::vector<Mat>(kT, Mat(Size(32, 48), CV_32F, Scalar(0.5))));
    EXPECT_TRUE(throwsWith([&] { compareMasks(eight, four); }, "8 measured masks but 4 predicted"));
    EXPECT_TRUE(throwsWith([&] { compareMasks(eight, smaller); },
                           "measured masks are 64x48, the predicted ones 32x48"));
    EXPECT_TRUE(throwsWith([&] { compareMasks(eight, Mask()); }, "predicted masks are empty"));
    EXPECT_TRUE(throwsWith([&] { compareMasks(eight, eight, 0); }, "threshold 0"));
    EXPECT_TRUE(throwsWith([&] { compareMasks(eight, eight, 0.2, Mat(s, CV_32F)); }, "unmeasured map"));
    const MaskComparison same = compareMasks(eight, eight);
    EXPECT_EQ(same.flaggedCount, 0);
    EXPECT_EQ(same.rmsDifference, 0);
}

}  // namespace

namespace opencv_test {
namespace {

TEST(CactiCalibration, unmeasured_pixels_are_filled_from_the_model_and_measured_ones_kept)
{
    const Mask predicted = Mask::shiftedNormalized(Size(40, 30), 6, 2, 3);
    std::vector<Mat> noisy;
    predicted.patterns(noisy);
    RNG rng(5);
    for (Mat& p : noisy) {
        Mat n(p.size(), CV_32F);
        rng.fill(n, RNG::UNIFORM, 0.0, 0.1);
        // A new Mat: assigning the expression to the view would write into the predicted masks.
        Mat measuredPattern = min(max(p + n - 0.05, 0.0), 1.0);
        p = measuredPattern;
    }
    Mat unmeasured = Mat::zeros(predicted.size(), CV_8U);
    unmeasured(Rect(5, 4, 10, 6)).setTo(255);
    for (Mat& p : noisy)
        p.setTo(0, unmeasured);  // what measureMasks() leaves where the flat had no signal
    const Mask measured = Mask::fromPatterns(noisy);
    const Mask filled = fillUnmeasured(measured, predicted, unmeasured);
    for (int t = 0; t < 6; t++) {
        EXPECT_EQ(norm(filled.pattern(t), predicted.pattern(t), NORM_INF, unmeasured), 0.0) << t;
        EXPECT_EQ(norm(filled.pattern(t), measured.pattern(t), NORM_INF, 255 - unmeasured), 0.0) << t;
    }
    // The model did put something there: the region is not closed in every pattern.
    double changed = 0;
    for (int t = 0; t < 6; t++)
        changed = std::max(changed, norm(filled.pattern(t), measured.pattern(t), NORM_INF));
    EXPECT_GT(changed, 0.5);
    EXPECT_TRUE(throwsWith([&] { fillUnmeasured(measured, Mask::shiftedNormalized(Size(40, 30), 5, 2, 3), unmeasured); },
                           "T = 5"));
    EXPECT_TRUE(throwsWith([&] { fillUnmeasured(measured, predicted, Mat::zeros(3, 3, CV_8U)); }, "unmeasured map"));
}

}  // namespace
}  // namespace opencv_test

// The masks to reconstruct with are the measured ones when there are any, else the prediction.
TEST(CactiCalibration, sensing_masks_prefer_the_measured_masks)
{
    MaskCalibration c = exampleCalibration();
    c.fit.k1 = 0;
    const Mask sensed = c.sensingMasks();
    ASSERT_EQ(sensed.frames(), 4);
    for (int t = 0; t < 4; t++)
        EXPECT_EQ(norm(sensed.pattern(t), c.measured.pattern(t), NORM_INF), 0.0) << "t=" << t;

    const Mask measured = c.measured;
    c.measured = Mask();
    const Mask predicted = c.sensingMasks(), expected = c.masks();
    // The prediction is not the measured random stack: the test above could not pass by accident.
    EXPECT_GT(norm(predicted.pattern(0), measured.pattern(0), NORM_INF), 0.5);
    for (int t = 0; t < 4; t++)
        EXPECT_EQ(norm(predicted.pattern(t), expected.pattern(t), NORM_INF), 0.0) << "t=" << t;

    c.measured = Mask::slmRandom(Size(40, 32), 3, 0.1, 5);
    EXPECT_THROW(c.sensingMasks(), cv::Exception) << "measured masks of another T";
}

}  // namespace opencv_test
