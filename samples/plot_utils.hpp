// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// What the programs that print a table and draw a plot share (cacti_benchmark, cacti_mask_study,
// cacti_pt_sweep): comma-separated option lists and checked options, scoring a solver on a scene,
// CSV output, and the parts of their plots.

#ifndef CACTI_PLOT_UTILS_HPP
#define CACTI_PLOT_UTILS_HPP

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sample_utils.hpp"

namespace cacti_samples {

// ---- option lists --------------------------------------------------------------------------------

//! "a, b,c" -> {"a", "b", "c"}; an empty item is an error, since it is most likely a typo.
// A whole item must parse: strtod alone would read "5x" as 5, and "nan" as a valid value.
inline double parseNumber(const std::string& option, const std::string& item)
{
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v))
        CV_Error_(cv::Error::StsBadArg, ("--%s: '%s' is not a number", option.c_str(), item.c_str()));
    return v;
}

/* A comma-separated list of solver names, each one Solver::create knows and none twice: a typo or a
   repeat found here fails before any solving, not after minutes of it. With @p requireReady, each
   must also run as Solver::create makes it, for the programs that set no other parameter. */
inline std::vector<std::string> parseSolverNames(const std::string& option, const std::string& text,
                                                 bool requireReady = true)
{
    const std::vector<cv::String> known = cv::cacti::Solver::names();
    const std::vector<std::string> solvers = splitList(text);
    for (const std::string& s : solvers)
        if (std::find(known.begin(), known.end(), s) == known.end()) {
            std::string list;
            for (const cv::String& n : known)
                list += (list.empty() ? "" : ", ") + n;
            CV_Error_(cv::Error::StsBadArg,
                      ("unknown solver '%s'; known solvers: %s", s.c_str(), list.c_str()));
        }
    for (size_t i = 0; i < solvers.size(); i++)
        if (std::find(solvers.begin(), solvers.begin() + i, solvers[i]) != solvers.begin() + i)
            CV_Error_(cv::Error::StsBadArg, ("--%s lists '%s' twice", option.c_str(), solvers[i].c_str()));
    for (size_t i = 0; requireReady && i < solvers.size(); i++) {
        const cv::String missing = cv::cacti::Solver::create(solvers[i])->getMissingKey();
        if (!missing.empty())
            CV_Error_(cv::Error::StsBadArg, ("--%s: %s needs %s, which this program does not set "
                                             "(cacti_reconstruct --params %s=FILE does)",
                                             option.c_str(), solvers[i].c_str(), missing.c_str(), missing.c_str()));
    }
    return solvers;
}

//! @p name if renderSyntheticScene knows it, else an error that names the option and lists the scenes.
inline std::string builtInScene(const std::string& option, const std::string& name)
{
    const std::vector<cv::String> known = cv::cacti::syntheticSceneNames();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
        std::string list;
        for (const cv::String& n : known)
            list += (list.empty() ? "" : ", ") + n;
        CV_Error_(cv::Error::StsBadArg, ("--%s: '%s' is not a built-in scene; the built-in scenes are %s",
                                         option.c_str(), name.c_str(), list.c_str()));
    }
    return name;
}

/* The --iterations of a study, which compares masks: without the option, the solver's own iteration
   limit with its tolerance off, so that every mask gets the same number of iterations (a tolerance
   stopped FISTA after 30 of 50 iterations for one P of T = 10, and cost that P 2.5 dB); N > 0, N
   iterations; 0, the solver's default stop, tolerance and all. */
inline void setStudyStop(const cv::CommandLineParser& parser, cv::cacti::Solver& solver)
{
    const int iterations = parser.has("iterations") ? integerOption(parser, "iterations", 0) : -1;
    cv::cacti::StopCriteria stop = solver.getStopCriteria();
    if (iterations == 0)
        return;
    stop.maxIterations = iterations > 0 ? iterations : stop.maxIterations;
    stop.tolerance = 0;
    solver.setStopCriteria(stop);
}

//! "50 iterations" or "50 iterations or tolerance 1e-04", for the header of a study's output.
inline std::string stopText(const cv::cacti::StopCriteria& stop)
{
    // OMP's default limit, INT_MAX, means one full pass however many rows of patches that takes.
    std::string t = stop.maxIterations > 0 && stop.maxIterations < INT_MAX
                        ? cv::format("%d iterations", stop.maxIterations)
                        : std::string("no iteration limit");
    if (stop.tolerance > 0)
        t += cv::format(" or tolerance %g", stop.tolerance);
    if (stop.timeBudget > 0)
        t += cv::format(" or %g s", stop.timeBudget);
    return t;
}

// ---- coding --------------------------------------------------------------------------------------

/* Codes @p video with @p mask. With @p light > 0 the reference camera's sensor reads it out: a pixel
   open in one sub-frame of a scene at its peak collects @p light electrons, then shot noise,
   saturation at a 10000 e- well, 3 e- read noise and a 12-bit ADC (doc/simulation.md). Light per
   sub-frame, not per exposure, is what stays fixed when the frame rate does and T changes; it is
   what makes opening a pixel more often worth something. */
inline cv::cacti::Scene codeVideo(const std::vector<cv::Mat>& video, const cv::cacti::Mask& mask,
                                  const std::string& name, double light, int seed)
{
    cv::cacti::Scene scene = cv::cacti::Scene::fromFrames(video, mask, name);
    if (light <= 0)
        return scene;
    cv::cacti::Simulation::Params p;
    p.framesPerExposure = mask.frames();
    p.fullWellE = 10000;
    p.bitDepth = 12;
    p.signalE = light * mask.frames();
    p.seed = (uint64)seed;
    p.effects = {"shot_noise", "saturation", "read_noise", "quantization"};
    p.readNoiseSigmaE = 3;
    const cv::cacti::Simulation sensor(p);
    for (int k = 0; k < scene.measurements(); k++)
        sensor.readOut(scene.coded[k], k, scene.coded[k]);
    return scene;
}

//! --light, checked: electrons per open sub-frame at peak, 0 for a noiseless sensor.
inline double lightOption(const cv::CommandLineParser& parser)
{
    const double light = option<double>(parser, "light");
    if (!(light >= 0) || !std::isfinite(light))
        CV_Error_(cv::Error::StsBadArg, ("--light must be a number of electrons >= 0, not %g", light));
    return light;
}

//! How the coded images were read out, for a study's header.
inline std::string sensorText(double light)
{
    return light > 0 ? cv::format("sensor noise at %g e- per open sub-frame at peak", light)
                     : std::string("noiseless sensor");
}

// ---- scoring -------------------------------------------------------------------------------------

struct Score
{
    double psnr;        //!< mean over all frames of all measurements
    double ms;          //!< median time of one reconstruct() call
    double iterations;  //!< mean over the measurements (a tolerance can stop a solve early)
};

//! Reconstructs every measurement of @p scene with @p solver as it is set up.
inline Score scoreSolver(cv::cacti::Solver& solver, const cv::cacti::Scene& scene)
{
    double psnr = 0, iterations = 0;
    std::vector<double> seconds;
    for (int k = 0; k < scene.measurements(); k++) {
        std::vector<cv::Mat> frames;
        cv::TickMeter timer;
        timer.start();
        solver.reconstruct(scene.measurement(k), scene.maskOf(k), frames);
        timer.stop();
        seconds.push_back(timer.getTimeSec());
        iterations += solver.getLastReport().iterations;
        // Every measurement has T frames, so the mean of their means is the mean over all frames.
        psnr += cv::cacti::videoPSNR(scene.groundTruth(k), frames, scene.peak);
    }
    const int K = scene.measurements();
    return {psnr / K, 1e3 * median(seconds), iterations / K};
}

struct MeanSpread
{
    double mean;
    double spread;  //!< sample standard deviation; 0 for a single value
};

inline MeanSpread meanAndSpread(const std::vector<double>& v)
{
    if (v.empty())
        return {0, 0};
    double sum = 0;
    for (double x : v)
        sum += x;
    const double mean = sum / v.size();
    double squares = 0;
    for (double x : v)
        squares += (x - mean) * (x - mean);
    return {mean, v.size() > 1 ? std::sqrt(squares / (v.size() - 1)) : 0.0};
}

// ---- output files --------------------------------------------------------------------------------

//! A CSV field, quoted only when it holds a comma, a quote or a line break.
inline std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos)
        return s;
    std::string q = "\"";
    for (char c : s)
        q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

inline std::ofstream openFile(const std::string& path)
{
    std::ofstream f(path);
    if (!f)
        CV_Error_(cv::Error::StsError, ("cannot write '%s'", path.c_str()));
    return f;
}

//! Writes a plot at the highest PNG compression: it is written once and read many times.
inline void writePlot(const std::string& path, const cv::Mat& plot)
{
    if (!cv::imwrite(path, plot, {cv::IMWRITE_PNG_COMPRESSION, 9}))
        CV_Error_(cv::Error::StsError, ("cannot write '%s'", path.c_str()));
}

// ---- plots ---------------------------------------------------------------------------------------

//! Colours (BGR) that stay apart from each other on white, in a fixed order.
inline const cv::Scalar kPalette[] = {
    {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
    {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23},
};
inline constexpr int kPaletteSize = (int)(sizeof(kPalette) / sizeof(kPalette[0]));

inline const cv::Scalar kInk(0, 0, 0), kDimInk(90, 90, 90), kGrid(225, 225, 225), kMinorGrid(242, 242, 242);

inline void putTextCentered(cv::Mat& img, const std::string& text, cv::Point at, double scale,
                            const cv::Scalar& color, int thickness = 1)
{
    int baseline = 0;
    const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    cv::putText(img, text, at - cv::Point(sz.width / 2, -sz.height / 2), cv::FONT_HERSHEY_SIMPLEX, scale,
                color, thickness, cv::LINE_AA);
}

//! @p text rotated to read upwards, centred on the height of @p area, its left edge at column @p x.
inline void putVerticalLabel(cv::Mat& img, const std::string& text, const cv::Rect& area, int x,
                             double scale = 0.55)
{
    int baseline = 0;
    const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    cv::Mat label(sz.height + baseline + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, text, cv::Point(2, sz.height + 2), cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1,
                cv::LINE_AA);
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = area.y + area.height / 2 - label.rows / 2;
    label.copyTo(img(cv::Rect(x, y0, label.cols, label.rows)));
}

//! A linear axis from lo to hi with a tick every step (lo and hi are multiples of step).
struct LinearAxis
{
    double lo, hi, step;

    //! Where @p v falls, 0 at lo and 1 at hi.
    double fraction(double v) const { return (v - lo) / (hi - lo); }
};

/* Ticks at 0.5, 1, 2, 5, 10 or 20 units, whichever is the finest that gives at most 10 intervals,
   over at least @p minSpan (centred on the data) and at least two intervals, so that data that
   barely varies still gets a readable frame. */
inline LinearAxis niceAxis(double lo, double hi, double minSpan = 2)
{
    if (hi - lo < minSpan) {
        const double mid = 0.5 * (hi + lo);
        lo = mid - 0.5 * minSpan, hi = mid + 0.5 * minSpan;
    }
    double step = 0.5;
    for (double s : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0})
        if ((hi - lo) / s <= 10) {
            step = s;
            break;
        }
    lo = std::floor(lo / step) * step, hi = std::ceil(hi / step) * step;
    if (hi - lo < step * 2)
        hi = lo + 2 * step;
    return {lo, hi, step};
}

//! The pixel row of value @p v on a vertical axis spanning @p area (lo at the bottom).
inline int axisRow(const cv::Rect& area, const LinearAxis& axis, double v)
{
    return cvRound(area.y + (1 - axis.fraction(v)) * area.height);
}

//! The pixel column of value @p v on a horizontal axis spanning @p area (lo at the left).
inline int axisColumn(const cv::Rect& area, const LinearAxis& axis, double v)
{
    return cvRound(area.x + axis.fraction(v) * area.width);
}

//! A tick label with as many decimals as the step needs (0.5 -> "31.5", 2 -> "32", 0.05 -> "0.35").
inline std::string tickLabel(const LinearAxis& axis, double v)
{
    const int decimals = std::max(0, -(int)std::floor(std::log10(axis.step) + 1e-9));
    return cv::format("%.*f", decimals, v);
}

//! Horizontal grid lines across @p area, with ticks and labels on its left edge.
inline void drawYAxis(cv::Mat& img, const cv::Rect& area, const LinearAxis& axis)
{
    for (double v = axis.lo; v <= axis.hi + 1e-9; v += axis.step) {
        const int y = axisRow(area, axis, v);
        cv::line(img, cv::Point(area.x, y), cv::Point(area.x + area.width, y), kGrid, 1);
        cv::line(img, cv::Point(area.x - 6, y), cv::Point(area.x, y), kInk, 1);
        const std::string t = tickLabel(axis, v);
        int baseline = 0;
        const cv::Size sz = cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline);
        cv::putText(img, t, cv::Point(area.x - 10 - sz.width, y + sz.height / 2), cv::FONT_HERSHEY_SIMPLEX,
                    0.5, kInk, 1, cv::LINE_AA);
    }
}

//! Vertical grid lines across @p area, with ticks and labels below its bottom edge.
inline void drawXAxis(cv::Mat& img, const cv::Rect& area, const LinearAxis& axis)
{
    const int bottom = area.y + area.height;
    for (double v = axis.lo; v <= axis.hi + 1e-9; v += axis.step) {
        const int x = axisColumn(area, axis, v);
        cv::line(img, cv::Point(x, area.y), cv::Point(x, bottom), kGrid, 1);
        cv::line(img, cv::Point(x, bottom), cv::Point(x, bottom + 7), kInk, 1);
        putTextCentered(img, tickLabel(axis, v), cv::Point(x, bottom + 20), 0.5, kInk);
    }
}

}  // namespace cacti_samples

#endif
