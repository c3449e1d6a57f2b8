// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Calibrates where a printed mask lands on the sensor: finds the fiducial marks in a capture of
// the static mask, fits rotation, shift and magnification with Ceres, and writes the calibration
// file, a residual plot and a summary (doc/calibration.md). --demo makes its own simulated capture
// first, so that the whole path runs in one command.

#include <cmath>

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ?  |          | print this help}"
    "{capture c       |          | capture of a flat white scene through the static mask (stage at "
    "position 0), single channel, any depth}"
    "{design          |          | design.yml written by cacti_design_mask}"
    "{guess           |          | initial geometry 'rotation_deg,tx,ty,sx,sy' (default the identity)}"
    "{radial          |          | also fit one radial-distortion term}"
    "{out             | cacti_calibration | output folder: calibration.yml, residuals.png}"
    "{masks           |          | also write the T predicted masks to this Mask YAML (for "
    "cacti_reconstruct --mask)}"
    "{mask-samples    | 8        | --masks: area samples per pixel along each axis (cacti_simulate's "
    "mask.area_samples is 4)}"
    "{embed-design    | true     | store the design in calibration.yml, not only its path}"
    "{magnify         | 0        | residual vectors are drawn this many times their length (0: so that "
    "the RMS residual draws as 8 plot pixels)}"
    "{sequence        |          | calibration sequence: printf pattern of T captures of a flat white "
    "scene through the mask, index 0..T-1 (one per stage step, or --repeats whole sweeps)}"
    "{flat            |          | --sequence: flat-field frame (the same scene and exposure, no mask)}"
    "{dark            |          | --sequence: dark frame (default no offset)}"
    "{repeats         | 1        | --sequence: sweeps recorded, index 0..repeats*T-1, averaged}"
    "{moving          |          | --sequence: the stage moved during each capture (compare with the "
    "motion-blurred prediction), not parked at each step}"
    "{defect-threshold | 0.2     | --sequence: flag pixels where measured and predicted transmission "
    "differ by more than this in some sub-frame}"
    "{edge-blur       |          | --sequence: sigma in pixels of the printed edges' blur in the "
    "prediction the measured masks are compared with (default 0; --demo: 0.3, as it simulates)}"
    "{print           |          | load a calibration file and print its summary}"
    "{demo            |          | simulate a misregistered capture in this folder, then calibrate it}"
    "{size            | 512      | --demo: square sensor size in pixels}"
    "{seed            | 1        | --demo: seed of the random misregistration and noise}"
    "{truth           |          | --demo: the misregistration 'rotation_deg,tx,ty,sx,sy' (default random: "
    "rotation within 0.5 deg, shift 3 px, magnification 0.98-1.02)}";

namespace {

// What calibration needs of a design.yml: its parameters and the printed mask, checked to be one
// that can be calibrated.
struct PrintedDesign
{
    cacti::MaskDesign params;
    cacti::Mask mask;
};

PrintedDesign readPrintedDesign(const std::string& path)
{
    // MaskDesign::load checks that the stored mask is the one the parameters design.
    const PrintedDesign d{quietly([&] { return cacti::MaskDesign::load(path); }),
                          quietly([&] { return cacti::Mask::load(path); })};
    if (d.params.fiducialSpacing <= 0)
        CV_Error_(Error::StsBadArg, ("'%s': the design has no fiducials (fiducial_spacing 0)", path.c_str()));
    if (!d.mask.isShifted())
        CV_Error_(
            Error::StsBadArg,
            ("'%s': an SLM design is displayed, not printed; there is nothing to calibrate", path.c_str()));
    return d;
}

cacti::MaskGeometry parseGuess(const std::string& text)
{
    cacti::MaskGeometry g;
    char extra = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf,%lf%c", &g.rotation, &g.shift.x, &g.shift.y,
                    &g.magnification.x, &g.magnification.y, &extra) != 5)
        CV_Error_(Error::StsBadArg, ("--guess: '%s' is not rotation_deg,tx,ty,sx,sy", text.c_str()));
    return g;
}

void printSummary(const cacti::MaskCalibration& c)
{
    const cacti::GeometryFit& f = c.fit;
    std::printf("rotation: %.5f +- %.5f deg\n", f.geometry.rotation, f.sigmaRotation);
    std::printf("shift: %.4f +- %.4f, %.4f +- %.4f px\n", f.geometry.shift.x, f.sigmaShift.x,
                f.geometry.shift.y, f.sigmaShift.y);
    std::printf("magnification: %.6f +- %.6f, %.6f +- %.6f\n", f.geometry.magnification.x,
                f.sigmaMagnification.x, f.geometry.magnification.y, f.sigmaMagnification.y);
    if (f.k1 != 0 || f.sigmaK1 != 0)
        std::printf("k1: %.3g +- %.3g\n", f.k1, f.sigmaK1);
    std::printf("rms residual: %.4f px (final cost %.4g px^2)\n", f.rmsResidual, f.finalCost);
    std::printf("marks: %d inliers, %d outliers\n", f.inliers, f.outliers);
    std::printf("usable: %s (%s)\n", f.usable ? "yes" : "no", f.message.c_str());
    std::printf("sensor %dx%d, T = %d, stage step %g cell per sub-frame, origin (%d, %d), design '%s'%s%s\n",
                c.sensorSize.width, c.sensorSize.height, c.frames, c.stageStep, c.origin.x, c.origin.y,
                c.designFile.c_str(), c.design.empty() ? "" : " (embedded)",
                c.measured.empty() ? "" : ", measured masks");
}

void putLine(Mat& img, const std::string& text, int& y, const Scalar& colour = Scalar(0, 0, 0))
{
    putText(img, text, Point(8, y), FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, LINE_AA);
    y += 18;
}

/* The capture, enlarged so that marks and vectors are visible, with each found mark's residual
   (from where it was found to where the fit puts it) drawn magnified, and a legend below. */
Mat residualPlot(const Mat& capture, const cacti::FiducialDetections& d, const cacti::MaskCalibration& c,
                 double magnify)
{
    const cacti::GeometryFit& f = c.fit;
    const int zoom = std::max(1, 768 / std::max(capture.cols, capture.rows));
    Mat grey;
    // Dimmed, so that the coloured marks stand out of the busy pattern.
    normalize(capture, grey, 50, 170, NORM_MINMAX, CV_8U);
    resize(grey, grey, Size(), zoom, zoom, INTER_NEAREST);
    Mat img;
    cvtColor(grey, img, COLOR_GRAY2BGR);
    if (magnify <= 0)
        magnify = 8.0 / zoom / std::max(f.rmsResidual, 1e-4);
    const Scalar inlier(60, 200, 60), outlier(40, 40, 230), dropped(0, 190, 255);
    auto at = [&](Point2d p) { return Point2d((p.x + 0.5) * zoom - 0.5, (p.y + 0.5) * zoom - 0.5); };
    const int shiftBits = 4;
    auto fixed = [&](Point2d p) { return Point((int)std::lround(p.x * 16), (int)std::lround(p.y * 16)); };
    const double longest = 0.45 * c.fiducialSpacing * zoom;
    for (size_t i = 0; i < d.positions.size(); i++) {
        const Point2d found = d.positions[i];
        const Point2d predicted =
            cacti::mapMaskPoint(d.design[i] - Point2d(d.origin), c.sensorSize, f.geometry, f.k1);
        Point2d v = (predicted - found) * magnify * zoom;
        // An outlier's vector would cross the whole plot; it keeps its direction, not its length.
        if (norm(v) > longest)
            v *= longest / norm(v);
        const bool in = i < f.inlierMask.size() && f.inlierMask[i];
        const Scalar colour = in ? inlier : outlier;
        circle(img, fixed(at(found)), 3 * 16, colour, 1, LINE_AA, shiftBits);
        arrowedLine(img, fixed(at(found)), fixed(at(found) + v), colour, 2, LINE_AA, shiftBits, 0.2);
    }
    auto cross = [&](Point2d cell) {
        const Point2d p = at(cacti::mapMaskPoint(cell - Point2d(d.origin), c.sensorSize, f.geometry, f.k1));
        const double r = 4;
        line(img, fixed(p + Point2d(-r, -r)), fixed(p + Point2d(r, r)), dropped, 2, LINE_AA, shiftBits);
        line(img, fixed(p + Point2d(-r, r)), fixed(p + Point2d(r, -r)), dropped, 2, LINE_AA, shiftBits);
    };
    for (const Point2d& cell : d.lowContrast)
        cross(cell);
    Mat legend(8 * 18 + 10, img.cols, CV_8UC3, Scalar(255, 255, 255));
    int y = 18;
    putLine(legend, format("residual vectors x%.0f (found -> fitted), capture x%d", magnify, zoom), y);
    putLine(legend,
            format("green: %d inliers   red: %d outliers (clipped)   orange x: %d dropped marks", f.inliers,
                   f.outliers, (int)d.lowContrast.size()),
            y);
    putLine(legend, format("RMS %.4f px   %s", f.rmsResidual, f.usable ? "usable" : "NOT usable"), y,
            f.usable ? Scalar(0, 0, 0) : outlier);
    putLine(legend, format("rotation %.5f +- %.5f deg", f.geometry.rotation, f.sigmaRotation), y);
    putLine(legend,
            format("shift %.4f +- %.4f, %.4f +- %.4f px", f.geometry.shift.x, f.sigmaShift.x,
                   f.geometry.shift.y, f.sigmaShift.y),
            y);
    putLine(legend,
            format("magnification %.6f +- %.6f, %.6f +- %.6f", f.geometry.magnification.x,
                   f.sigmaMagnification.x, f.geometry.magnification.y, f.sigmaMagnification.y),
            y);
    if (f.k1 != 0)
        putLine(legend, format("k1 %.3g +- %.3g", f.k1, f.sigmaK1), y);
    Mat out;
    vconcat(img, legend, out);
    return out;
}

// A fit that is not usable still writes its file (it says why), but the run fails.
int reportUnusable(const cacti::MaskCalibration& c)
{
    if (c.fit.usable)
        return 0;
    std::fprintf(stderr, "cacti_calibrate: error: the fit is not usable: %s\n",
                 oneLine(c.fit.message).c_str());
    return 1;
}

struct Options
{
    cacti::MaskGeometry guess;
    bool radial = false, embed = true;
    double magnify = 0;
    std::string masksOut;
    int maskSamples = 8;
    std::string sequence, flat, dark;
    int repeats = 1;
    bool moving = false;
    double defectThreshold = 0.2;
    double edgeBlur = 0;
};

Mat readFrame(const std::string& path, const char* what)
{
    const Mat m = readImage(path, IMREAD_UNCHANGED);
    if (m.empty())
        CV_Error_(Error::StsObjectNotFound, ("cannot read the %s '%s'", what, path.c_str()));
    return m;
}

/* Measures the effective masks from the sequence, stores them in the calibration and, when the fit
   predicts masks, flags where the two disagree: defects.png (255 flagged) and difference.png (the
   largest |measured - predicted| over the sub-frames, 1 as 255). */
void measureSequence(cacti::MaskCalibration& c, const Options& o, const std::string& outDir,
                     std::string& wrote)
{
    if (o.flat.empty())
        CV_Error(Error::StsBadArg, "--sequence needs --flat (and usually --dark)");
    if (o.repeats < 1)
        CV_Error_(Error::StsBadArg, ("--repeats: %d; it must be at least 1", o.repeats));
    if (format(o.sequence.c_str(), 0) == format(o.sequence.c_str(), 1))
        CV_Error_(Error::StsBadArg,
                  ("--sequence: '%s' is not a printf pattern of the capture index", o.sequence.c_str()));
    std::vector<Mat> captures;
    for (int i = 0; i < o.repeats * c.frames; i++)
        captures.push_back(readFrame(format(o.sequence.c_str(), i), "sequence capture"));
    const Mat flat = readFrame(o.flat, "flat-field frame");
    const Mat dark = o.dark.empty() ? Mat() : readFrame(o.dark, "dark frame");
    if (flat.size() != c.sensorSize)
        CV_Error_(Error::StsBadSize,
                  ("the flat '%s' is %dx%d, but the design's sensor area is %dx%d", o.flat.c_str(), flat.cols,
                   flat.rows, c.sensorSize.width, c.sensorSize.height));
    Mat lowFlat;
    c.measured = cacti::measureMasks(captures, flat, dark, c.frames, lowFlat);
    std::printf("measured masks: T = %d from %d captures (%d per step), %d pixels without flat signal\n",
                c.frames, (int)captures.size(), o.repeats, countNonZero(lowFlat));
    if (!c.fit.usable) {
        std::printf("defects: not compared, the fit is not usable\n");
        return;
    }
    cacti::StageMotion motion;
    motion.continuous = o.moving;
    const cacti::Mask predicted = c.masks(motion, o.edgeBlur, o.maskSamples);
    const cacti::MaskComparison cmp = cacti::compareMasks(c.measured, predicted, o.defectThreshold, lowFlat);
    // What the flat never lit, the fit fills in; the file then holds masks the solvers can use as they are.
    c.measured = cacti::fillUnmeasured(c.measured, predicted, lowFlat);
    std::printf("defects: %s\n", cmp.report.c_str());
    std::printf("flagged: %d pixels\n", cmp.flaggedCount);
    makeDirectory(outDir);
    writeImage(outDir + "/defects.png", cmp.flagged);
    Mat difference;
    cmp.difference.convertTo(difference, CV_8U, 255);
    writeImage(outDir + "/difference.png", difference);
    wrote += " " + outDir + "/defects.png " + outDir + "/difference.png";
}

cacti::MaskCalibration calibrate(const std::string& capturePath, const std::string& designPath,
                                 const std::string& outDir, const Options& o)
{
    const Mat capture = readImage(capturePath, IMREAD_UNCHANGED);
    if (capture.empty())
        CV_Error_(Error::StsObjectNotFound, ("cannot read the capture '%s'", capturePath.c_str()));
    if (capture.channels() != 1)
        CV_Error_(Error::StsBadArg, ("the capture '%s' has %d channels; it must be a single-channel image",
                                     capturePath.c_str(), capture.channels()));
    const PrintedDesign printed = readPrintedDesign(designPath);
    const cacti::MaskDesign& d = printed.params;
    if (capture.size() != d.sensor)
        CV_Error_(Error::StsBadSize,
                  ("the capture '%s' is %dx%d, but the design's sensor area is %dx%d", capturePath.c_str(),
                   capture.cols, capture.rows, d.sensor.width, d.sensor.height));

    const cacti::FiducialDetections det =
        cacti::detectFiducials(capture, printed.mask, d.origin(), d.fiducialSpacing, d.fiducialArm, o.guess);
    std::printf("detection: %s\n", det.report.c_str());
    cacti::GeometryFitOptions fitOptions;
    fitOptions.radialDistortion = o.radial;
    cacti::MaskCalibration c;
    c.fit = cacti::fitMaskGeometry(det, d.sensor, fitOptions);
    c.sensorSize = d.sensor;
    c.frames = d.frames;
    c.stageStep = 1;
    c.origin = d.origin();
    c.designFile = designPath;
    if (o.embed)
        c.design = printed.mask;
    c.fiducialSpacing = d.fiducialSpacing;
    c.fiducialArm = d.fiducialArm;
    c.pitchUm = d.pitchUm;

    std::string wrote = outDir + "/calibration.yml " + outDir + "/residuals.png";
    if (!o.sequence.empty())
        measureSequence(c, o, outDir, wrote);
    makeDirectory(outDir);
    c.save(outDir + "/calibration.yml");
    writeImage(outDir + "/residuals.png", residualPlot(capture, det, c, o.magnify));
    printSummary(c);
    if (!o.masksOut.empty()) {
        if (!c.fit.usable)
            CV_Error(Error::StsError, "--masks: the fit is not usable, so it predicts no masks");
        cacti::Mask predicted = c.masks(cacti::StageMotion(), 0, o.maskSamples);
        predicted.save(o.masksOut);
        wrote += " " + o.masksOut;
    }
    std::printf("wrote: %s\n", wrote.c_str());
    return c;
}

// ---- The demo's bench, simulated by cv::cacti::Simulation ---------------------------------------

// Full scale of the bench's 16-bit captures, in DN, and its bias: the demo counts one electron per DN.
const double kFullScale = 4000, kBias = 64;

/* The simulation of the bench: the design as printed, placed with the true geometry, its edges
   blurred by 0.3 px; a white scene is 4000 DN and one electron is one DN. Effects are added per
   capture. */
cacti::Simulation::Params benchParams(const cacti::MaskDesign& d, const cacti::MaskGeometry& truth, uint64 seed)
{
    cacti::Simulation::Params p;
    p.source = "static";
    p.size = d.sensor;
    p.measurements = 1;
    p.framesPerExposure = d.frames;
    p.peak = kFullScale;
    p.design = cacti::MaskDesign::designName(d.kind);
    p.open = d.open;
    p.threshold = d.threshold;
    p.maskSeed = d.seed;
    p.margin = d.margin;
    p.pixelPitchUm = d.pitchUm;
    p.fullWellE = 1e9;
    p.signalE = d.frames * kFullScale;
    p.seed = seed;
    p.fiducialEveryRows = d.fiducialSpacing;
    p.fiducialArm = d.fiducialArm;
    p.rotationDeg = truth.rotation;
    p.shiftUm = truth.shift * d.pitchUm;
    p.magnification = truth.magnification;
    p.fabricationSigmaUm = 0.3 * d.pitchUm;
    p.effects = {"fiducials", "mask_misregistration", "mask_fabrication_blur"};
    return p;
}

// The T frames of a white scene lit during sub-frame @p lit alone (none: -1), for one capture.
std::vector<Mat> litFrames(Size size, int T, int lit)
{
    std::vector<Mat> frames(T);
    for (int t = 0; t < T; t++)
        frames[t] = Mat(size, CV_32F, Scalar(t == lit ? kFullScale : 0.0));
    return frames;
}

Mat captured(const cacti::Simulation& sim, const std::vector<Mat>& frames, int exposure)
{
    Mat coded, out;
    sim.capture(frames, exposure, coded);
    coded.convertTo(out, CV_16U);
    return out;
}

/* A calibration sequence of the misregistered mask as a bench records it: one capture per stage step
   of a white scene while the stage moves, a vignetted flat field (the average of 16 frames, so a
   quarter of the read noise) without the mask, a dark frame, a fixed-pattern bias of 54 to 74 DN,
   read noise of 1% of full scale, and a dust speck (σ 3 px, stopping up to 70% of the light) on
   the cover glass in front of the mask, so it is in the captures and not in the flat. Writes
   seq_00.png.., flat.png and dark.png; returns the light the speck takes at each pixel's most open
   sub-frame. */
Mat simulateSequence(const std::string& dir, const cacti::MaskDesign& d, const cacti::MaskGeometry& truth,
                     uint64 seed)
{
    const Size sensor = d.sensor;
    cacti::Simulation::Params moving = benchParams(d, truth, seed);
    moving.areaSamples = 8;
    moving.motionSamplesPerSubframe = 8;
    moving.vignettingStrength = 0.4;
    moving.readNoiseSigmaE = 0.01 * kFullScale;
    moving.darkOffsetMeanE = kBias;
    moving.darkOffsetSpreadE = 20;
    moving.dustAt = Point2d((std::round(0.3 * sensor.width) + 0.5) / sensor.width,
                            (std::round(0.6 * sensor.height) + 0.5) / sensor.height);
    moving.dustSigmaPx = 3;
    moving.dustOpacity = 0.7;
    cacti::Simulation::Params clean = moving;
    clean.effects.insert(clean.effects.end(), {"mask_motion_blur", "vignetting", "read_noise", "dark_offset"});
    moving.effects = clean.effects;
    moving.effects.push_back("dust");
    const cacti::Simulation sequence(moving);
    for (int t = 0; t < d.frames; t++)
        writeImage(format("%s/seq_%02d.png", dir.c_str(), t), captured(sequence, litFrames(sensor, d.frames, t), t + 1));
    // The flat and the dark frame: no mask in the way (every cell open), the same bias.
    cacti::Simulation::Params open = moving;
    open.open = d.frames;
    open.effects = {"vignetting", "read_noise", "dark_offset"};
    open.readNoiseSigmaE = 0.25 * moving.readNoiseSigmaE;
    const cacti::Simulation bench(open);
    writeImage(dir + "/flat.png", captured(bench, litFrames(sensor, d.frames, 0), d.frames + 1));
    writeImage(dir + "/dark.png", captured(bench, litFrames(sensor, d.frames, -1), d.frames + 2));
    std::printf("demo: sequence of %d captures with the stage moving, flat, dark and a dust speck at (%.1f, "
                "%.1f); wrote %s/seq_%%02d.png %s/flat.png %s/dark.png\n",
                d.frames, moving.dustAt.x * sensor.width, moving.dustAt.y * sensor.height, dir.c_str(), dir.c_str(),
                dir.c_str());
    // The dust shades every pattern of a pixel alike, so what it takes at the most open one is the
    // difference of the most open patterns with and without it.
    const cacti::Mask with = sequence.seenMask(0), without = cacti::Simulation(clean).seenMask(0);
    Mat openWith(sensor, CV_32F, Scalar(0)), openWithout(sensor, CV_32F, Scalar(0));
    for (int t = 0; t < d.frames; t++) {
        openWith = max(openWith, with.pattern(t));
        openWithout = max(openWithout, without.pattern(t));
    }
    return openWithout - openWith;
}

/* The demo knows where the dust is: a pixel must be flagged when the dust takes away well over the
   threshold at its most open sub-frame (@p loss), and must not be when it takes away well under it
   (the band of 0.1 either side may go either way). */
void reportDust(const std::string& dir, const Mat& loss, double threshold)
{
    const Mat flagged = readImage(dir + "/defects.png", IMREAD_GRAYSCALE);
    if (flagged.empty())
        CV_Error_(Error::StsError, ("cannot read back '%s/defects.png'", dir.c_str()));
    int found = 0, missed = 0, falseAlarms = 0;
    for (int y = 0; y < loss.rows; y++)
        for (int x = 0; x < loss.cols; x++) {
            const float l = loss.at<float>(y, x);
            const bool f = flagged.at<uchar>(y, x) != 0;
            if (l > threshold + 0.1)
                (f ? found : missed)++;
            else if (l < threshold - 0.1 && f)
                falseAlarms++;
        }
    std::printf("dust: %d of %d speck pixels flagged, %d flagged elsewhere\n", found, found + missed,
                falseAlarms);
}

/* A capture as doc/calibration.md's trials make it: sub-frame 0 of the misregistered mask with
   16×16 samples per pixel (fewer would snap the edges coarsely enough to bias the shift), printed
   edges blurred by 0.3 px, read noise of 1% of full scale, stored as 16 bits with a bias. */
int demo(const std::string& dir, int size, uint64 seed, const std::string& designPath,
         const std::string& truthText, Options o)
{
    PrintedDesign printed;
    if (!designPath.empty()) {
        printed = readPrintedDesign(designPath);
    } else {
        if (size < 64)
            CV_Error_(Error::StsBadArg, ("--size: %d; the demo needs at least 64 pixels", size));
        // cacti_design_mask's defaults, but T = 8 and P = 3.
        cacti::MaskDesign& p = printed.params;
        p = cacti::MaskDesign(Size(size, size));
        p.frames = 8;
        p.open = 3;
        p.fiducialSpacing = 32;
        p.fiducialArm = 2;
        printed.mask = p.printedMask();
    }
    const cacti::MaskDesign& d = printed.params;
    const Size sensor = d.sensor;
    const Point origin = d.origin();
    const cacti::Mask& mask = printed.mask;
    const int spacing = d.fiducialSpacing;
    RNG rng(seed);
    cacti::MaskGeometry truth;
    truth.rotation = rng.uniform(-0.5, 0.5);
    truth.shift = Point2d(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    truth.magnification = Point2d(rng.uniform(0.98, 1.02), rng.uniform(0.98, 1.02));
    if (!truthText.empty())
        truth = parseGuess(truthText);
    cacti::Simulation::Params parked = benchParams(d, truth, seed);
    parked.areaSamples = 16;
    parked.effects.insert(parked.effects.end(), {"read_noise", "dark_offset"});
    parked.readNoiseSigmaE = 0.01 * kFullScale;
    parked.darkOffsetMeanE = kBias;
    parked.darkOffsetSpreadE = 0;
    Mat capture = captured(cacti::Simulation(parked), litFrames(sensor, d.frames, 0), 0);

    // Defects the fit must survive: a tenth of the marks printed 1-3 px off their place (the detector
    // finds them, so only the fit can reject them) and two marks under dust (the detector drops them).
    std::vector<Point> marks;
    for (int b = spacing / 2; b < mask.data().rows; b += spacing)
        for (int a = spacing / 2; a < mask.data().cols; a += spacing) {
            const Point2d q = cacti::mapMaskPoint(Point2d(a - origin.x, b - origin.y), sensor, truth);
            if (q.x > 16 && q.y > 16 && q.x < sensor.width - 17 && q.y < sensor.height - 17)
                marks.push_back(Point((int)std::lround(q.x), (int)std::lround(q.y)));
        }
    for (size_t i = marks.size() - 1; i > 0; i--)
        std::swap(marks[i], marks[(size_t)rng.uniform(0, (int)i + 1)]);
    const int moved = (int)marks.size() / 10, dusty = 2;
    for (int i = 0; i < moved; i++) {
        Point offset;
        while (offset == Point() || std::max(std::abs(offset.x), std::abs(offset.y)) > 3)
            offset = Point(rng.uniform(-3, 4), rng.uniform(-3, 4));
        const Rect from(marks[i] - Point(6, 6), Size(13, 13));
        capture(from).clone().copyTo(capture(from + offset));
    }
    for (int i = moved; i < moved + dusty; i++)
        capture(Rect(marks[i] - Point(6, 6), Size(13, 13))).setTo(kBias);

    makeDirectory(dir);
    const std::string designFile = designPath.empty() ? dir + "/design.yml" : designPath;
    if (designPath.empty())
        d.save(designFile);
    writeImage(dir + "/capture.png", capture);
    const Mat dustLoss = simulateSequence(dir, d, truth, seed);
    o.sequence = dir + "/seq_%02d.png";
    o.flat = dir + "/flat.png";
    o.dark = dir + "/dark.png";
    o.repeats = 1;
    o.moving = true;
    {
        FileStorage fs(dir + "/truth.yml", FileStorage::WRITE);
        fs << "moved_marks" << moved << "dusty_marks" << dusty;
        fs << "rotation_deg" << truth.rotation << "shift_px" << truth.shift << "magnification"
           << truth.magnification;
    }
    std::printf("demo: %dx%d sensor, design '%s' (T = %d, fiducials every %d cells), %d marks moved 1-3 px, "
                "%d under dust; wrote %s/capture.png %s/truth.yml\n",
                sensor.width, sensor.height, designFile.c_str(), d.frames, spacing, moved, dusty, dir.c_str(),
                dir.c_str());
    const cacti::MaskCalibration c = calibrate(dir + "/capture.png", designFile, dir, o);
    const cacti::MaskGeometry& g = c.fit.geometry;
    std::printf("%-14s %12s %12s %12s\n", "parameter", "true", "fitted", "error");
    auto row = [](const char* name, double t, double f) {
        std::printf("%-14s %12.6f %12.6f %12.2e\n", name, t, f, f - t);
    };
    row("rotation_deg", truth.rotation, g.rotation);
    row("shift_x_px", truth.shift.x, g.shift.x);
    row("shift_y_px", truth.shift.y, g.shift.y);
    row("magnif_x", truth.magnification.x, g.magnification.x);
    row("magnif_y", truth.magnification.y, g.magnification.y);
    if (c.fit.usable)
        reportDust(dir, dustLoss, o.defectThreshold);
    return reportUnusable(c);
}

}  // namespace

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys, {"help", "h", "usage", "?", "radial", "moving"});
    CommandLineParser& parser = *arguments;
    parser.about(
        "cacti_calibrate: fits where the printed mask lands on the sensor from its fiducial marks.\n"
        "  cacti_calibrate --capture white.png --design design.yml [--guess rot,tx,ty,sx,sy] --out DIR\n"
        "  cacti_calibrate --capture white.png --design design.yml --sequence seq_%02d.png --flat flat.png "
        "--dark dark.png [--moving] --out DIR\n"
        "  cacti_calibrate --demo DIR [--size 512] [--seed 1]\n"
        "  cacti_calibrate --print DIR/calibration.yml\n"
        "Writes DIR/calibration.yml (MaskCalibration: geometry, sigmas, fit quality, stage step, T, "
        "the design) and DIR/residuals.png, and prints the parameters with their standard "
        "deviations. --sequence also measures the T effective masks (stored in calibration.yml), "
        "compares them with the fit's prediction and writes DIR/defects.png (255: flagged) and "
        "DIR/difference.png. --demo writes a simulated misregistered capture and sequence with "
        "design.yml and truth.yml to DIR, calibrates it and prints true against fitted and the flagged dust. "
        "See doc/calibration.md.");
    return runSample("cacti_calibrate", arguments, [&]() -> int {
        if (parser.has("print")) {
            arguments.allowOnly({"print"},
                                "does not apply with --print, which only reads the calibration file");
            const std::string path = parser.get<String>("print");
            printSummary(quietly([&] { return cacti::MaskCalibration::load(path); }));
            std::printf("loaded: %s\n", path.c_str());
            return 0;
        }
        // The options each way of running takes; one it does not take would be ignored.
        const bool demoMode = parser.has("demo"), sequenceGiven = parser.has("sequence");
        if (demoMode) {
            arguments.forbid("capture", "does not apply with --demo: the demo simulates its own capture");
            arguments.forbid("out", "does not apply with --demo: the demo writes everything to its DIR");
            for (const char* k : {"sequence", "flat", "dark", "repeats", "moving"})
                arguments.forbid(k, "does not apply with --demo: the demo simulates its own sequence");
            if (parser.has("design"))
                arguments.forbid("size", "does not apply with --design: the design gives the sensor size");
        } else {
            for (const char* k : {"size", "seed", "truth"})
                arguments.forbid(k, "applies to --demo only");
            if (!sequenceGiven)
                for (const char* k : {"flat", "dark", "repeats", "moving", "defect-threshold", "edge-blur"})
                    arguments.forbid(k, "applies with --sequence only");
            if (!sequenceGiven && !parser.has("masks"))
                arguments.forbid("mask-samples", "applies with --masks or --sequence only");
        }
        Options o;
        if (parser.has("guess"))
            o.guess = parseGuess(parser.get<String>("guess"));
        o.radial = parser.has("radial");
        o.embed = option<bool>(parser, "embed-design");
        o.magnify = option<double>(parser, "magnify");
        if (parser.has("masks"))
            o.masksOut = parser.get<String>("masks");
        o.maskSamples = option<int>(parser, "mask-samples");
        if (sequenceGiven)
            o.sequence = parser.get<String>("sequence");
        if (parser.has("flat"))
            o.flat = parser.get<String>("flat");
        if (parser.has("dark"))
            o.dark = parser.get<String>("dark");
        o.repeats = option<int>(parser, "repeats");
        o.moving = parser.has("moving");
        o.defectThreshold = option<double>(parser, "defect-threshold");
        o.edgeBlur = parser.has("edge-blur") ? option<double>(parser, "edge-blur") : demoMode ? 0.3 : 0;
        if (!(o.edgeBlur >= 0))
            CV_Error_(Error::StsBadArg, ("--edge-blur: %g; it must not be negative", o.edgeBlur));
        if (!(o.defectThreshold > 0 && o.defectThreshold < 1))
            CV_Error_(Error::StsBadArg, ("--defect-threshold: %g; it must be in (0, 1)", o.defectThreshold));
        if (o.maskSamples < 1 || o.maskSamples > 16)
            CV_Error_(Error::StsBadArg, ("--mask-samples: %d; it must be in 1..16", o.maskSamples));
        if (demoMode)
            return demo(parser.get<String>("demo"), option<int>(parser, "size"),
                        (uint64)option<int>(parser, "seed"),
                        parser.has("design") ? parser.get<String>("design") : "",
                        parser.has("truth") ? parser.get<String>("truth") : "", o);
        if (!parser.has("capture") || !parser.has("design"))
            CV_Error(Error::StsBadArg, "give --capture and --design (or --demo DIR, or --print FILE)");
        const cacti::MaskCalibration c = calibrate(
            parser.get<String>("capture"), parser.get<String>("design"), parser.get<String>("out"), o);
        return reportUnusable(c);
    });
}
