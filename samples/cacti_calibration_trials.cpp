// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// How well the fiducial fit recovers a misregistered mask: trials on simulated captures of random
// geometries, with marks hidden by dust and detections moved by a few pixels, and the fit's errors
// against the truth, per trial and as medians and maxima against the tolerances of doc/calibration.md.

#include <algorithm>
#include <numeric>

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

// clang-format off
static const char* const keys =
    "{help h usage ? |      | print this help}"
    "{trials         | 24   | random misregistrations to fit}"
    "{size           | 512  | sensor width and height in pixels}"
    "{spacing        | 64   | fiducial spacing in mask cells (arm 2)}"
    "{samples        | 16   | point samples per pixel and axis when rendering a capture, 1 to 16 (fewer snap "
        "the printed edges to a coarser grid, which biases the shift)}"
    "{blur           | 0.3  | edge blur of the printed mask, sigma in pixels}"
    "{noise          | 0.01 | read noise, as a fraction of full scale}"
    "{occluded       | 3    | marks hidden under dust in each capture (the detector must drop them)}"
    "{moved          | 0.1  | fraction of the detections moved by 1 to 4 px (wrong detections the fit must "
        "reject)}"
    "{seed           | 77   | seed of the geometries, the noise and the defects}"
    "{threads        | -1   | worker threads (cv::setNumThreads; -1 = OpenCV's default)}";
// clang-format on

namespace {

// What the fit must achieve on every trial: the tolerances of doc/calibration.md.
const double kShiftTolerance = 0.05, kRotationTolerance = 0.01, kMagnificationTolerance = 1e-4;

struct Options
{
    int trials = 24, size = 512, spacing = 64, samples = 16, occluded = 3;
    double blur = 0.3, noise = 0.01, moved = 0.1;
    uint64 seed = 77;
};

Options readOptions(const CommandLineParser& parser)
{
    Options o;
    o.trials = integerOption(parser, "trials", 1);
    o.size = integerOption(parser, "size", 64);
    o.spacing = integerOption(parser, "spacing", 8);
    o.samples = integerOption(parser, "samples", 1);
    if (o.samples > 16)  // projectMask's limit
        CV_Error_(Error::StsBadArg, ("--samples must be from 1 to 16, not %d", o.samples));
    o.occluded = integerOption(parser, "occluded", 0);
    o.blur = option<double>(parser, "blur");
    o.noise = option<double>(parser, "noise");
    o.moved = option<double>(parser, "moved");
    o.seed = (uint64)integerOption(parser, "seed", 0);
    if (!(o.blur >= 0) || !std::isfinite(o.blur))
        CV_Error_(Error::StsBadArg, ("--blur must be a sigma in pixels >= 0, not %g", o.blur));
    if (!(o.noise >= 0) || !std::isfinite(o.noise))
        CV_Error_(Error::StsBadArg, ("--noise must be a fraction of full scale >= 0, not %g", o.noise));
    // More than half the marks wrong and a robust fit has no majority to find.
    if (!(o.moved >= 0 && o.moved <= 0.5))
        CV_Error_(Error::StsBadArg, ("--moved must be a fraction from 0 to 0.5, not %g", o.moved));
    return o;
}

// The printed design of the trials: Shifted-Normalized, T = 8, P = 3, larger than the sensor by a
// margin so that a misregistered mask still covers it.
cacti::MaskDesign trialDesign(const Options& o)
{
    cacti::MaskDesign d(Size(o.size, o.size));
    d.frames = 8;
    d.open = 3;
    d.seed = 11;
    d.margin = 16;
    d.fiducialSpacing = o.spacing;
    d.fiducialArm = 2;
    return d;
}

//! θ within ±0.5°, t within ±3 px, s within 0.98..1.02 on each axis.
cacti::MaskGeometry drawGeometry(RNG& rng)
{
    cacti::MaskGeometry g;
    g.rotation = rng.uniform(-0.5, 0.5);
    g.shift = Point2d(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    g.magnification = Point2d(rng.uniform(0.98, 1.02), rng.uniform(0.98, 1.02));
    return g;
}

struct Trial
{
    cacti::MaskGeometry truth;
    int found = 0, moved = 0, outliers = 0;
    bool usable = false;
    //! Whether the fit's outliers were exactly the moved detections.
    bool rejectedTheMoved = false;
    //! Errors against the truth, the larger of the two axes, and the largest |error| / σ.
    double shift = 0, rotation = 0, magnification = 0, z = 0;
};

class Trials
{
public:
    explicit Trials(const Options& o) : o_(o), d_(trialDesign(o)), design_(d_.printedMask()), rng_(o.seed) {}

    Trial run()
    {
        Trial t;
        t.truth = drawGeometry(rng_);
        Mat capture = render(t.truth);
        hideMarks(capture, t.truth);
        cacti::FiducialDetections found =
            cacti::detectFiducials(capture, design_, d_.origin(), d_.fiducialSpacing, d_.fiducialArm);
        t.found = (int)found.positions.size();
        const std::vector<int> moved = moveDetections(found);
        t.moved = (int)moved.size();
        const cacti::GeometryFit fit = cacti::fitMaskGeometry(found, d_.sensor);
        t.usable = fit.usable;
        t.outliers = fit.outliers;
        std::vector<int> rejected;
        for (int i = 0; i < (int)fit.inlierMask.size(); i++)
            if (!fit.inlierMask[i])
                rejected.push_back(i);
        t.rejectedTheMoved = rejected == moved;

        const cacti::MaskGeometry& g = fit.geometry;
        const Point2d shift = g.shift - t.truth.shift;
        const Point2d magnification = g.magnification - t.truth.magnification;
        const double rotation = g.rotation - t.truth.rotation;
        t.shift = std::max(std::abs(shift.x), std::abs(shift.y));
        t.rotation = std::abs(rotation);
        t.magnification = std::max(std::abs(magnification.x), std::abs(magnification.y));
        const std::pair<double, double> errorAndSigma[] = {{rotation, fit.sigmaRotation},
                                                           {shift.x, fit.sigmaShift.x},
                                                           {shift.y, fit.sigmaShift.y},
                                                           {magnification.x, fit.sigmaMagnification.x},
                                                           {magnification.y, fit.sigmaMagnification.y}};
        for (const auto& e : errorAndSigma)
            t.z = std::max(t.z, std::abs(e.first) / e.second);
        return t;
    }

private:
    /* A capture of a white scene through the static mask: sub-frame 0 of the misregistered design,
       plus read noise, stored like a 12-bit sensor's counts (full scale 4000 above an offset of 64),
       which the detector normalises away. */
    Mat render(const cacti::MaskGeometry& truth)
    {
        const cacti::Mask seen = cacti::projectMask(design_, d_.sensor, d_.origin(), truth,
                                                    cacti::StageMotion(), o_.blur, o_.samples);
        Mat light = seen.pattern(0).clone();
        Mat noise(d_.sensor, CV_32F);
        rng_.fill(noise, RNG::NORMAL, 0, o_.noise);
        Mat counts;
        Mat(light + noise).convertTo(counts, CV_16U, 4000, 64);
        return counts;
    }

    // Dust over o_.occluded marks well inside the sensor: the 13x13 pixels around each go dark.
    void hideMarks(Mat& capture, const cacti::MaskGeometry& truth)
    {
        std::vector<Point> inside;
        const Rect well(Point(d_.fiducialSpacing, d_.fiducialSpacing),
                        d_.sensor - Size(2 * d_.fiducialSpacing, 2 * d_.fiducialSpacing));
        for (int row : d_.fiducialRows())
            for (int col : d_.fiducialColumns()) {
                const Point2d cell(col - d_.origin().x, row - d_.origin().y);
                const Point2d at = cacti::mapMaskPoint(cell, d_.sensor, truth);
                if (well.contains(Point((int)at.x, (int)at.y)))
                    inside.push_back(Point((int)std::lround(at.x), (int)std::lround(at.y)));
            }
        if ((int)inside.size() < o_.occluded)
            CV_Error_(Error::StsBadArg, ("--occluded %d: only %d marks lie well inside the sensor",
                                         o_.occluded, (int)inside.size()));
        for (int k = 0; k < o_.occluded; k++) {
            std::swap(inside[k], inside[k + rng_.uniform(0, (int)inside.size() - k)]);
            capture(Rect(inside[k] - Point(6, 6), Size(13, 13)) & Rect(Point(), d_.sensor)).setTo(64);
        }
    }

    // Moves round(o_.moved · n) of the n detections by 1 to 4 px in random directions; returns their
    // indices, sorted.
    std::vector<int> moveDetections(cacti::FiducialDetections& found)
    {
        std::vector<int> order(found.positions.size());
        std::iota(order.begin(), order.end(), 0);
        const int count = (int)std::lround(o_.moved * (double)order.size());
        for (int k = 0; k < count; k++) {
            std::swap(order[k], order[k + rng_.uniform(0, (int)order.size() - k)]);
            const double angle = rng_.uniform(0.0, 2 * CV_PI), length = rng_.uniform(1.0, 4.0);
            found.positions[order[k]] += Point2d(length * std::cos(angle), length * std::sin(angle));
        }
        std::vector<int> moved(order.begin(), order.begin() + count);
        std::sort(moved.begin(), moved.end());
        return moved;
    }

    const Options o_;
    const cacti::MaskDesign d_;
    const cacti::Mask design_;
    RNG rng_;
};

// "median M  max X  (tolerance T: within)" of one error over the trials.
std::string summary(std::vector<double> v, double tolerance)
{
    std::sort(v.begin(), v.end());
    std::string s = format("median %.3g  max %.3g", median(v), v.back());
    if (tolerance > 0)
        s += format("  (tolerance %g: %s)", tolerance,
                    v.back() < tolerance ? "every trial within" : "EXCEEDED");
    return s;
}

}  // namespace

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about(
        "cacti_calibration_trials: fits the mask geometry to simulated fiducial captures of random\n"
        "misregistrations (with marks under dust and wrongly detected marks) and reports the fit's errors\n"
        "against the truth, per trial and over all trials.\n"
        "  cacti_calibration_trials [--trials 24] [--size 512] [--spacing 64] [--moved 0.1] [--occluded 3]\n"
        "                           [--samples 16] [--blur 0.3] [--noise 0.01] [--seed 77]");
    return runSample("cacti_calibration_trials", arguments, [&]() -> int {
        applyThreadsOption(parser);
        const Options o = readOptions(parser);
        Trials trials(o);
        std::printf("%d trials: %dx%d sensor, Shifted-Normalized T = 8, P = 3, fiducials every %d "
                    "cells (arm 2); %dx%d samples per pixel, edge blur %g px, read noise %g of full scale; "
                    "%d marks occluded, %g of the detections moved by 1-4 px\n",
                    o.trials, o.size, o.size, o.spacing, o.samples, o.samples, o.blur, o.noise, o.occluded,
                    o.moved);
        std::printf("trial  rotation  shift.x  shift.y   mag.x    mag.y  | found moved out  |dshift| px  "
                    "|drot| deg  |dmag|      max z\n");
        std::fflush(stdout);
        std::vector<double> shift, rotation, magnification, z;
        int unusable = 0, rejectedTheMoved = 0;
        for (int i = 0; i < o.trials; i++) {
            const Trial t = trials.run();
            std::printf("%5d  %8.4f %8.3f %8.3f %8.5f %8.5f | %5d %5d %3d  %10.4f  %10.5f  %9.2e  %6.2f%s\n",
                        i, t.truth.rotation, t.truth.shift.x, t.truth.shift.y, t.truth.magnification.x,
                        t.truth.magnification.y, t.found, t.moved, t.outliers, t.shift, t.rotation,
                        t.magnification, t.z, t.usable ? "" : " UNUSABLE");
            std::fflush(stdout);
            shift.push_back(t.shift);
            rotation.push_back(t.rotation);
            magnification.push_back(t.magnification);
            z.push_back(t.z);
            unusable += t.usable ? 0 : 1;
            rejectedTheMoved += t.rejectedTheMoved ? 1 : 0;
        }
        std::printf("|dshift| px      %s\n", summary(shift, kShiftTolerance).c_str());
        std::printf("|drot| deg       %s\n", summary(rotation, kRotationTolerance).c_str());
        std::printf("|dmag|           %s\n", summary(magnification, kMagnificationTolerance).c_str());
        std::printf("max |err|/sigma  %s\n", summary(z, 0).c_str());
        std::printf("usable fits: %d of %d\n", o.trials - unusable, o.trials);
        std::printf("outliers exactly the moved detections: %d of %d trials\n", rejectedTheMoved, o.trials);
        return 0;
    });
}
