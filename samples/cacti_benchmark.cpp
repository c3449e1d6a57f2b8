// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Accuracy against time: runs solvers at several iteration and time budgets on scene folders, and
// writes a table of mean PSNR/SSIM and median time per measurement, each solver's whole
// PSNR-against-time trajectory, and a plot of it.

#include <limits>
#include <map>

#include "plot_utils.hpp"

using namespace cv;
using namespace cacti_samples;

// clang-format off
static const char* const keys =
    "{help h usage ? |           | print this help}"
    "{scene          |           | scene folder or benchmark .mat file with ground truth (doc/scene_format.md); "
        "repeat the option or separate them with commas}"
    "{solvers        |           | comma-separated solver names (default: every solver of Solver::names() that "
        "runs at its defaults, and those that --params makes ready)}"
    "{params         |           | SOLVER:PARAMETERS, the parameters of one solver as cacti_reconstruct's --params "
        "takes them (key=value pairs or a .yml file), e.g. pnp-dnn:denoiser.model=net.onnx; repeat the option "
        "for another solver. The stop criteria come from --iterations and --time-budgets}"
    "{iterations     |           | comma-separated iteration budgets "
        "(default 5,10,20,40 unless --time-budgets is given)}"
    "{time-budgets   |           | comma-separated time budgets in seconds per measurement, e.g. 0.01,0.05}"
    "{repeats        | 3         | timing runs per setting and measurement; times are medians}"
    "{threads        | -1        | worker threads (cv::setNumThreads; -1 = OpenCV's default)}"
    "{out            | benchmark | output folder "
        "(results.csv, results.md, trajectories.csv, psnr_vs_time.png)}";
// clang-format on

namespace {

/* CommandLineParser keeps one value per key, so every --scene is folded into one comma-separated
   --scene before it sees the arguments. Every --params is taken out into @p params instead: its
   values hold commas of their own. */
std::vector<std::string> foldRepeatedOptions(int argc, char** argv, std::vector<std::string>& params)
{
    std::vector<std::string> args{argv[0]}, scenes;
    const auto valueOf = [&](const std::string& name, int& i, std::vector<std::string>& into) {
        const std::string a = argv[i];
        if ((a == "--" + name || a == "-" + name) && i + 1 < argc) {
            into.push_back(argv[++i]);
            return true;
        }
        for (const std::string& prefix : {"--" + name + "=", "-" + name + "="})
            if (a.rfind(prefix, 0) == 0) {
                into.push_back(a.substr(prefix.size()));
                return true;
            }
        return false;
    };
    for (int i = 1; i < argc; i++)
        if (!valueOf("scene", i, scenes) && !valueOf("params", i, params))
            args.push_back(argv[i]);
    if (!scenes.empty()) {
        std::string joined;
        for (const std::string& s : scenes)
            joined += (joined.empty() ? "" : ",") + s;
        args.push_back("--scene=" + joined);
    }
    return args;
}

struct Setting
{
    std::string label;  // "20 it" or "0.05 s"
    cacti::StopCriteria stop;
    bool timed;
};

struct Row
{
    std::string scene, solver;
    Setting setting;
    double iterations, psnr, ssim, seconds;
};

struct TrajectoryPoint
{
    int iteration;
    double seconds, psnr;
};

struct Curve
{
    std::string solver;
    std::vector<TrajectoryPoint> points;
};

struct Options
{
    std::vector<std::string> scenes, solvers;
    std::map<std::string, std::string> params;  // solver name -> its --params
    std::vector<Setting> settings;
    int maxIterations = 0;
    double maxBudget = 0;
    int repeats = 3;
    std::string out;
};

//! A solver as Solver::create makes it, with its --params applied.
Ptr<cacti::Solver> createSolver(const Options& o, const std::string& name)
{
    Ptr<cacti::Solver> solver = cacti::Solver::create(name);
    const auto p = o.params.find(name);
    if (p != o.params.end())
        applySolverParams(*solver, p->second);
    return solver;
}

/* Each --params is tried on a fresh solver here, so that a wrong key or file fails before any solving.
   The stop criteria are the benchmark's settings, which would silently win over a stop key. */
void readSolverParams(const std::vector<std::string>& params, Options& o)
{
    const std::vector<String> known = cacti::Solver::names();
    for (const std::string& item : params) {
        const size_t colon = item.find(':');
        const std::string name = item.substr(0, colon);
        if (colon == std::string::npos || colon == 0 || colon + 1 == item.size())
            CV_Error_(Error::StsBadArg,
                      ("--params: '%s' is not SOLVER:PARAMETERS, e.g. pnp-dnn:denoiser.model=net.onnx", item.c_str()));
        if (std::find(known.begin(), known.end(), name) == known.end())
            CV_Error_(Error::StsBadArg, ("--params: unknown solver '%s'; known solvers: %s", name.c_str(),
                                         solverList().c_str()));
        if (o.params.count(name))
            CV_Error_(Error::StsBadArg, ("--params: %s is given twice; give its parameters in one --params",
                                         name.c_str()));
        const std::string spec = item.substr(colon + 1);
        for (const std::string& key : solverParameterKeys(spec))
            if (key.rfind("stop.", 0) == 0 || key == "stop")
                CV_Error_(Error::StsBadArg, ("--params: %s sets %s, but the benchmark's stop criteria come from "
                                             "--iterations and --time-budgets",
                                             name.c_str(), key.c_str()));
        o.params[name] = spec;
        try {
            createSolver(o, name);
        } catch (const cv::Exception& e) {
            CV_Error_(Error::StsBadArg, ("--params for %s: %s", name.c_str(), errorText(e).c_str()));
        }
    }
}

Options readOptions(const CommandLineParser& parser, const std::vector<std::string>& params)
{
    Options o;
    if (!parser.has("scene"))
        CV_Error(Error::StsBadArg, "give at least one --scene DIR (see --help)");
    o.scenes = splitList(parser.get<String>("scene"));
    readSolverParams(params, o);

    if (parser.has("solvers")) {
        o.solvers = parseSolverNames("solvers", parser.get<String>("solvers"), false);
        for (const auto& p : o.params)
            if (std::find(o.solvers.begin(), o.solvers.end(), p.first) == o.solvers.end())
                CV_Error_(Error::StsBadArg, ("--params gives parameters to %s, which --solvers does not list",
                                             p.first.c_str()));
    } else {
        o.solvers.clear();
        for (const String& n : cacti::Solver::names())
            o.solvers.push_back(n);
    }
    // A solver that still lacks a key: named in --solvers, an error; by default, left out.
    std::vector<std::string> ready;
    for (const std::string& name : o.solvers) {
        const String missing = createSolver(o, name)->getMissingKey();
        if (missing.empty())
            ready.push_back(name);
        else if (parser.has("solvers"))
            CV_Error_(Error::StsBadArg, ("--solvers: %s needs %s; give it with --params %s:%s=...", name.c_str(),
                                         missing.c_str(), name.c_str(), missing.c_str()));
    }
    o.solvers = ready;

    const bool iterationsGiven = parser.has("iterations"), budgetsGiven = parser.has("time-budgets");
    const std::string iterations =
        iterationsGiven ? parser.get<String>("iterations") : (budgetsGiven ? "" : "5,10,20,40");
    if (!iterations.empty())
        for (const std::string& item : splitList(iterations)) {
            const double v = parseNumber("iterations", item);
            if (v < 1 || v != std::floor(v) || v > 1e7)
                CV_Error_(Error::StsBadArg,
                          ("--iterations: '%s' must be a whole number of iterations >= 1", item.c_str()));
            o.settings.push_back({format("%d it", (int)v), cacti::StopCriteria((int)v, 0.0, 0.0), false});
            o.maxIterations = std::max(o.maxIterations, (int)v);
        }
    if (budgetsGiven)
        for (const std::string& item : splitList(parser.get<String>("time-budgets"))) {
            const double v = parseNumber("time-budgets", item);
            if (v <= 0 || v > 3600)
                CV_Error_(Error::StsBadArg,
                          ("--time-budgets: '%s' must be a number of seconds > 0 (and at most 3600)",
                           item.c_str()));
            o.settings.push_back({format("%g s", v), cacti::StopCriteria(0, 0.0, v), true});
            o.maxBudget = std::max(o.maxBudget, v);
        }

    o.repeats = option<int>(parser, "repeats");
    if (o.repeats < 1)
        CV_Error_(Error::StsBadArg, ("--repeats must be at least 1, not %d", o.repeats));
    o.out = parser.get<String>("out");
    if (o.out.empty())
        CV_Error(Error::StsBadArg, "--out must name a folder");
    return o;
}

struct Run
{
    double seconds;
    int iterations;
    double psnr, ssim;  // means over the measurement's T frames
};

/* The run to take the quality of: the one whose time is the lower median of the repeats, so that a
   time-budget row's PSNR belongs to a typical run rather than to a lucky or unlucky one. */
const Run& medianRun(const std::vector<Run>& runs)
{
    std::vector<size_t> order(runs.size());
    for (size_t i = 0; i < order.size(); i++)
        order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return runs[a].seconds < runs[b].seconds; });
    return runs[order[(order.size() - 1) / 2]];
}

Row summarise(const cacti::Scene& scene, const std::string& solver, const Setting& setting,
              const std::vector<std::vector<Run>>& perMeasurement)
{
    Row row{scene.name, solver, setting, 0, 0, 0, 0};
    std::vector<double> seconds;
    for (const std::vector<Run>& runs : perMeasurement) {
        const Run& m = medianRun(runs);
        row.iterations += m.iterations;
        // Every measurement has T frames, so the mean of their means is the mean over all frames, the
        // video-SCI benchmark convention.
        row.psnr += m.psnr;
        row.ssim += m.ssim;
        for (const Run& r : runs)
            seconds.push_back(r.seconds);
    }
    const double K = (double)perMeasurement.size();
    row.iterations /= K, row.psnr /= K, row.ssim /= K;
    row.seconds = median(seconds);
    return row;
}

/* One solver's measurements on one scene. A solver that throws is reported and dropped, so that it
   does not cost the results of the others. */
struct SolverRuns
{
    std::string name;
    Ptr<cacti::Solver> solver;
    bool failed = false;
    // [setting][measurement][repeat]
    std::vector<std::vector<std::vector<Run>>> runs;
    // [measurement][repeat] -> the points of one timed solve
    std::vector<std::vector<std::vector<TrajectoryPoint>>> timed;
    std::vector<Row> rows;
    Curve curve;
};

void fail(SolverRuns& s, const cacti::Scene& scene, const cv::Exception& e, int& failures)
{
    std::fflush(stdout);
    std::fprintf(stderr, "cacti_benchmark: error: %s on %s: %s\n", s.name.c_str(), scene.name.c_str(),
                 errorText(e).c_str());
    s.failed = true;
    s.solver.release();
    failures++;
}

void timeSettings(SolverRuns& s, const cacti::Scene& scene, const Options& o, bool lastRound)
{
    cacti::Solver& solver = *s.solver;
    solver.setIterationCallback(cacti::IterationCallback());
    solver.setGroundTruth(noArray());
    /* The frames are reused from one coded image to the next, as a streaming caller's would be: the
       time is the solve's, not the kernel's for handing fresh pages to a new output (at 256×256×8
       that was about a millisecond). */
    std::vector<Mat> frames;
    for (size_t i = 0; i < o.settings.size(); i++) {
        solver.setStopCriteria(o.settings[i].stop);
        for (int k = 0; k < scene.measurements(); k++) {
            TickMeter timer;
            timer.start();
            solver.reconstruct(scene.measurement(k), scene.maskOf(k), frames);
            timer.stop();
            const std::vector<Mat> truth = scene.groundTruth(k);
            s.runs[i][k].push_back({timer.getTimeSec(), solver.getLastReport().iterations,
                                    cacti::videoPSNR(truth, frames, scene.peak),
                                    cacti::videoSSIM(truth, frames, scene.peak)});
        }
        if (lastRound) {
            s.rows.push_back(summarise(scene, s.name, o.settings[i], s.runs[i]));
            const Row& row = s.rows.back();
            std::printf("  %-10s %-9s %6g it  PSNR %6.2f dB  SSIM %.4f  %9.2f ms/measurement\n",
                        s.name.c_str(), row.setting.label.c_str(), row.iterations, row.psnr, row.ssim,
                        1e3 * row.seconds);
            std::fflush(stdout);
        }
    }
}

/* How far past the largest time budget a curve is timed: a slow repeat must still reach the budget,
   or the curve would end before the table's point. */
const double kPastBudget = 1.25;

/* The timed half of the anytime curve: solver time after every iteration, up to the largest iteration
   budget and past the largest time budget, so that every table point has curve around it. */
void timeTrajectory(SolverRuns& s, const cacti::Scene& scene, const Options& o)
{
    cacti::Solver& solver = *s.solver;
    std::vector<TrajectoryPoint> points;
    solver.setIterationCallback([&](const cacti::IterationInfo& info) {
        points.push_back({info.iteration, info.elapsedSeconds, info.psnr});
        return o.maxBudget == 0 || info.iteration < o.maxIterations ||
               info.elapsedSeconds < kPastBudget * o.maxBudget;
    });
    /* With time budgets the callback ends the solve, since the stop criteria cannot say "both limits
       reached"; the iteration cap only guards against a solver too fast to measure. */
    solver.setStopCriteria(o.maxBudget == 0 ? cacti::StopCriteria(o.maxIterations, 0.0, 0.0)
                                            : cacti::StopCriteria(1000000, 0.0, 0.0));
    solver.setGroundTruth(noArray());
    for (int k = 0; k < scene.measurements(); k++) {
        points.clear();
        std::vector<Mat> frames;
        solver.reconstruct(scene.measurement(k), scene.maskOf(k), frames);
        s.timed[k].push_back(points);
    }
    solver.setIterationCallback(cacti::IterationCallback());
}

/* The scored half: the PSNR after every iteration, from separate solves. The per-iteration PSNR is not
   counted as solver time, but it evicts the solver's volumes from the caches, which made 40 CLS
   iterations on a drop40 measurement about 7% slower (fastest of 15 runs: 59 ms against 55 ms). */
void scoreTrajectory(SolverRuns& s, const cacti::Scene& scene)
{
    const int K = scene.measurements();
    size_t longest = 0;
    for (const auto& perMeasurement : s.timed)
        for (const auto& run : perMeasurement)
            longest = std::max(longest, run.size());
    s.curve.solver = s.name;
    if (longest == 0)
        return;
    cacti::Solver& solver = *s.solver;
    std::vector<std::vector<TrajectoryPoint>> scored(K);
    std::vector<TrajectoryPoint>* points = nullptr;
    solver.setIterationCallback([&](const cacti::IterationInfo& info) {
        points->push_back({info.iteration, info.elapsedSeconds, info.psnr});
        return true;
    });
    solver.setStopCriteria(cacti::StopCriteria((int)longest, 0.0, 0.0));
    for (int k = 0; k < K; k++) {
        solver.setGroundTruth(scene.groundTruth(k), scene.peak);
        points = &scored[k];
        std::vector<Mat> frames;
        solver.reconstruct(scene.measurement(k), scene.maskOf(k), frames);
    }
    solver.setIterationCallback(cacti::IterationCallback());
    solver.setGroundTruth(noArray());

    /* A time budget stops measurements and repeats at different iterations. An iteration stays on the
       curve while most repeats of every measurement reached it, its time the median of those. */
    for (size_t i = 0; i < longest; i++) {
        double seconds = 0, psnr = 0;
        bool reached = true;
        for (int k = 0; k < K && reached; k++) {
            std::vector<double> t;
            for (const auto& run : s.timed[k])
                if (run.size() > i)
                    t.push_back(run[i].seconds);
            reached = 2 * t.size() > s.timed[k].size() && scored[k].size() > i;
            if (reached) {
                seconds += median(t);
                psnr += scored[k][i].psnr;
            }
        }
        if (!reached)
            break;
        s.curve.points.push_back({scored[0][i].iteration, seconds / K, psnr / K});
    }
}

/* Every solver at every setting on one scene, and their anytime curves; prints each row as it is final.

   The repeats are the outer loop and the solvers the next, so that a burst of load from elsewhere on a
   shared machine spoils one repeat of many solvers and settings, which the medians drop, instead of
   every repeat of one of them, which would misrank it. */
std::vector<SolverRuns> benchmarkScene(const cacti::Scene& scene, const Options& o, int& failures)
{
    const int K = scene.measurements();
    std::vector<SolverRuns> all;
    for (const std::string& name : o.solvers) {
        SolverRuns s;
        s.name = name;
        s.runs.assign(o.settings.size(), std::vector<std::vector<Run>>(K));
        s.timed.resize(K);
        try {
            s.solver = createSolver(o, name);
            // A warm-up solve, so that first-call allocations are not timed as the first setting.
            s.solver->setStopCriteria(o.settings.front().stop);
            std::vector<Mat> warmup;
            s.solver->reconstruct(scene.measurement(0), scene.maskOf(0), warmup);
        } catch (const cv::Exception& e) {
            fail(s, scene, e, failures);
        }
        all.push_back(s);
    }
    for (int r = 0; r < o.repeats; r++) {
        TickMeter round;
        round.start();
        for (SolverRuns& s : all)
            if (!s.failed)
                try {
                    timeSettings(s, scene, o, r + 1 == o.repeats);
                    timeTrajectory(s, scene, o);
                } catch (const cv::Exception& e) {
                    fail(s, scene, e, failures);
                }
        round.stop();
        // The rows come only with the last repeat, so a slow run would otherwise look stuck.
        if (r + 1 < o.repeats && round.getTimeSec() > 2) {
            std::printf("  repeat %d of %d done (%.1f s)\n", r + 1, o.repeats, round.getTimeSec());
            std::fflush(stdout);
        }
    }
    for (SolverRuns& s : all)
        if (!s.failed)
            try {
                scoreTrajectory(s, scene);
                if (!s.curve.points.empty())
                    std::printf("  %-10s trajectory: %zu iterations, %.2f dB after %.2f ms\n", s.name.c_str(),
                                s.curve.points.size(), s.curve.points.back().psnr,
                                1e3 * s.curve.points.back().seconds);
                else
                    std::printf("  %-10s trajectory: the solver reported no iterations\n", s.name.c_str());
                std::fflush(stdout);
            } catch (const cv::Exception& e) {
                fail(s, scene, e, failures);
            }
    return all;
}

// ---- the plot ----------------------------------------------------------------------------------

std::string secondsLabel(double s)
{
    if (s >= 1)
        return format("%g s", s);
    if (s >= 1e-3)
        return format("%g ms", std::round(s * 1e6) / 1e3);
    return format("%g us", std::round(s * 1e9) / 1e3);
}

void drawMarker(Mat& img, Point p, bool timed, const Scalar& color)
{
    // Iteration budgets are circles and time budgets diamonds, so the two kinds of row stay apart.
    if (timed) {
        const int r = 8;
        std::vector<Point> d{p + Point(0, -r), p + Point(r, 0), p + Point(0, r), p + Point(-r, 0)};
        fillConvexPoly(img, d, color, LINE_AA);
        polylines(img, d, true, Scalar(0, 0, 0), 1, LINE_AA);
    } else {
        circle(img, p, 6, color, FILLED, LINE_AA);
        circle(img, p, 6, Scalar(0, 0, 0), 1, LINE_AA);
    }
}

Mat plotScene(const std::string& sceneName, const std::vector<Curve>& curves, const std::vector<Row>& rows,
              const std::vector<std::string>& solvers)
{
    const int width = 1200, height = 760;
    const int left = 90, right = 250, top = 60, bottom = 80;
    Mat img(height, width, CV_8UC3, Scalar(255, 255, 255));
    const Rect area(left, top, width - left - right, height - top - bottom);

    double xmin = std::numeric_limits<double>::max(), xmax = 0;
    double ymin = std::numeric_limits<double>::max(), ymax = -std::numeric_limits<double>::max();
    auto include = [&](double s, double p) {
        if (!(s > 0) || !std::isfinite(p))
            return;
        xmin = std::min(xmin, s), xmax = std::max(xmax, s);
        ymin = std::min(ymin, p), ymax = std::max(ymax, p);
    };
    for (const Curve& c : curves)
        for (const TrajectoryPoint& p : c.points)
            include(p.seconds, p.psnr);
    for (const Row& r : rows)
        include(r.seconds, r.psnr);
    if (xmax == 0) {
        putTextCentered(img, sceneName + ": nothing to plot", Point(width / 2, height / 2), 0.8,
                        Scalar(0, 0, 0));
        return img;
    }
    // At least a factor of 10 in time and 2 dB in PSNR, so that one point still gets a readable frame.
    double lx0 = std::log10(xmin), lx1 = std::log10(xmax);
    const double padX = std::max(0.06 * (lx1 - lx0), 0.5 * std::max(0.0, 1.0 - (lx1 - lx0)));
    lx0 -= padX, lx1 += padX;
    const LinearAxis yAxis = niceAxis(ymin, ymax);

    auto toPixel = [&](double s, double p) {
        const double fx = (std::log10(s) - lx0) / (lx1 - lx0);
        return Point(cvRound(area.x + fx * area.width), axisRow(area, yAxis, p));
    };

    const double xDecades = lx1 - lx0;
    for (int e = (int)std::floor(lx0); e <= (int)std::ceil(lx1); e++)
        for (int m = 1; m <= 9; m++) {
            const double s = m * std::pow(10.0, e), ls = std::log10(s);
            if (ls < lx0 || ls > lx1)
                continue;
            const int x = toPixel(s, ymin).x;
            const bool major = m == 1;
            // Label 2 and 5 as well when few decades are shown, else the axis has one or two labels.
            const bool labelled = major || (xDecades < 2.5 && (m == 2 || m == 5));
            line(img, Point(x, area.y), Point(x, area.y + area.height), major ? kGrid : kMinorGrid, 1);
            line(img, Point(x, area.y + area.height), Point(x, area.y + area.height + (major ? 7 : 4)), kInk,
                 1);
            if (labelled)
                putTextCentered(img, secondsLabel(s), Point(x, area.y + area.height + 20), major ? 0.5 : 0.42,
                                major ? kInk : kDimInk);
        }
    drawYAxis(img, area, yAxis);
    rectangle(img, area, kInk, 1);

    // By the registry's order, so that a solver keeps its colour whichever --solvers are chosen.
    const std::vector<String> registry = cacti::Solver::names();
    auto colorOf = [&](const std::string& solver) {
        const size_t i = std::find(registry.begin(), registry.end(), solver) - registry.begin();
        return kPalette[i % kPaletteSize];
    };
    for (const Curve& c : curves) {
        std::vector<Point> pts;
        for (const TrajectoryPoint& p : c.points)
            if (p.seconds > 0 && std::isfinite(p.psnr))
                pts.push_back(toPixel(p.seconds, p.psnr));
        const Scalar color = colorOf(c.solver);
        polylines(img, pts, false, color, 2, LINE_AA);
        for (const Point& p : pts)
            circle(img, p, 3, color, FILLED, LINE_AA);
    }
    std::vector<Point> marks;
    std::vector<const Row*> marked;
    for (const Row& r : rows)
        if (r.seconds > 0 && std::isfinite(r.psnr)) {
            marks.push_back(toPixel(r.seconds, r.psnr));
            marked.push_back(&r);
            drawMarker(img, marks.back(), r.setting.timed, colorOf(r.solver));
        }
    /* Solvers often reach a budget at nearly the same point, and piled-up labels read as noise: each
       label takes the first free place around its mark, starting up and to the left (which a rising
       curve leaves free), and is left out when none is free; the legend still names the marks. */
    std::vector<Rect> taken;
    for (const Point& p : marks)
        taken.push_back(Rect(p.x - 9, p.y - 9, 19, 19));
    for (size_t i = 0; i < marks.size(); i++) {
        const std::string& label = marked[i]->setting.label;
        int baseline = 0;
        const Size sz = getTextSize(label, FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
        const Point p = marks[i];
        for (const Point& origin :
             {p + Point(-sz.width - 10, -8), p + Point(10, -8), p + Point(10, sz.height + 10),
              p + Point(-sz.width - 10, sz.height + 10)}) {
            const Rect box(origin.x - 2, origin.y - sz.height - 2, sz.width + 4, sz.height + baseline + 4);
            const bool inside = (box & area) == box;
            const bool free = std::none_of(taken.begin(), taken.end(), [&](const Rect& t) {
                return (t & box).area() > 0 && t != Rect(p.x - 9, p.y - 9, 19, 19);
            });
            if (inside && free) {
                putText(img, label, origin, FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, LINE_AA);
                taken.push_back(box);
                break;
            }
        }
    }

    putTextCentered(img, "mean PSNR against time per measurement: " + sceneName,
                    Point(area.x + area.width / 2, 30), 0.7, kInk, 2);
    putTextCentered(img, "time per measurement (log scale)", Point(area.x + area.width / 2, height - 25),
                    0.55, kInk);
    putVerticalLabel(img, "mean PSNR (dB)", area, 18);

    // The legend sits beside the plot so that it never hides a curve.
    int y = area.y + 10;
    const int lx = area.x + area.width + 20;
    putText(img, "solver", Point(lx, y + 5), FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, LINE_AA);
    y += 28;
    for (const std::string& s : solvers) {
        const bool present =
            std::any_of(curves.begin(), curves.end(), [&](const Curve& c) { return c.solver == s; }) ||
            std::any_of(rows.begin(), rows.end(), [&](const Row& r) { return r.solver == s; });
        if (!present)
            continue;
        line(img, Point(lx, y), Point(lx + 34, y), colorOf(s), 3, LINE_AA);
        putText(img, s, Point(lx + 44, y + 6), FONT_HERSHEY_SIMPLEX, 0.6, kInk, 1, LINE_AA);
        y += 28;
    }
    y += 16;
    const bool anyIt = std::any_of(rows.begin(), rows.end(), [](const Row& r) { return !r.setting.timed; });
    const bool anyTime = std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.setting.timed; });
    putText(img, "marks: table rows", Point(lx, y), FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, LINE_AA);
    y += 26;
    if (anyIt) {
        drawMarker(img, Point(lx + 17, y - 4), false, Scalar(200, 200, 200));
        putText(img, "iteration budget", Point(lx + 44, y + 1), FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, LINE_AA);
        y += 24;
    }
    if (anyTime) {
        drawMarker(img, Point(lx + 17, y - 4), true, Scalar(200, 200, 200));
        putText(img, "time budget", Point(lx + 44, y + 1), FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, LINE_AA);
        y += 24;
    }
    y += 10;
    // Says why a mark may sit a little right of its curve: the two clocks stop at different points.
    for (const char* note : {"lines: PSNR after each", "iteration (dots) against",
                             "the solver's time so far;", "marks: the whole", "reconstruct() call"}) {
        putText(img, note, Point(lx, y), FONT_HERSHEY_SIMPLEX, 0.45, kDimInk, 1, LINE_AA);
        y += 18;
    }
    return img;
}

// ---- output files --------------------------------------------------------------------------------

void writeResults(const std::string& dir, const std::vector<Row>& rows,
                  const std::vector<std::pair<std::string, Curve>>& curves,
                  const std::map<std::string, std::string>& params, int threads, int repeats)
{
    {
        std::ofstream f = openFile(dir + "/results.csv");
        f << "scene,solver,setting,iterations,psnr_db,ssim,seconds_per_measurement\n";
        for (const Row& r : rows)
            f << csvField(r.scene) << ',' << r.solver << ',' << r.setting.label << ','
              << format("%g,%.4f,%.5f,%.6g", r.iterations, r.psnr, r.ssim, r.seconds) << '\n';
    }
    {
        std::ofstream f = openFile(dir + "/results.md");
        f << format(
            "Mean PSNR and SSIM over all frames of all measurements; time: median wall-clock time of one "
            "reconstruct() call over %d run(s) per measurement, %d thread(s).\n\n",
            repeats, threads);
        // Only what --params set: every other parameter is the solver's default.
        for (const auto& p : params)
            f << "Parameters of " << p.first << ": `" << p.second << "`.\n\n";
        f << "| scene | solver | setting | iterations | mean PSNR (dB) | mean SSIM | time per measurement "
             "(ms) |\n";
        f << "| --- | --- | --- | ---: | ---: | ---: | ---: |\n";
        for (const Row& r : rows)
            f << "| " << r.scene << " | " << r.solver << " | " << r.setting.label << " | "
              << format("%g | %.2f | %.4f | %.1f", r.iterations, r.psnr, r.ssim, 1e3 * r.seconds) << " |\n";
    }
    {
        std::ofstream f = openFile(dir + "/trajectories.csv");
        f << "scene,solver,iteration,seconds,psnr\n";
        for (const auto& sc : curves)
            for (const TrajectoryPoint& p : sc.second.points)
                f << csvField(sc.first) << ',' << sc.second.solver << ',' << p.iteration << ','
                  << format("%.6g,%.4f", p.seconds, p.psnr) << '\n';
    }
}

}  // namespace

int main(int argc, char** argv)
{
    std::vector<std::string> params;
    const std::vector<std::string> folded = foldRepeatedOptions(argc, argv, params);
    std::vector<char*> foldedPointers;
    for (const std::string& a : folded)
        foldedPointers.push_back(const_cast<char*>(a.c_str()));
    ArgumentParser arguments((int)foldedPointers.size(), foldedPointers.data(), keys);
    CommandLineParser& parser = *arguments;
    parser.about(
        "cacti_benchmark: what accuracy costs in time. Runs solvers at iteration and time budgets on\n"
        "scene folders and writes results.csv, results.md, trajectories.csv and psnr_vs_time.png.\n"
        "  cacti_benchmark --scene DIR [--scene DIR2] [--solvers a,b] [--params SOLVER:k=v,...]\n"
        "                  [--iterations 5,10,20,40] [--time-budgets 0.01,0.05] [--repeats 3]\n"
        "                  [--threads N] [--out DIR]\n"
        "Solvers: " +
        solverList());
    return runSample("cacti_benchmark", arguments, [&]() -> int {
        int failures = 0;
        applyThreadsOption(parser);
        const Options o = readOptions(parser, params);
        // Every scene is read before any solving, so that a typo in the last one fails at once.
        std::vector<cacti::Scene> scenes;
        for (const std::string& dir : o.scenes) {
            scenes.push_back(quietly([&] { return cacti::Scene::load(dir); }));
            if (!scenes.back().hasGroundTruth())
                CV_Error_(Error::StsBadArg,
                          ("scene '%s' has no ground truth frames to score against", dir.c_str()));
        }
        // Scene names label rows and plots: two folders with the same manifest name get numbered.
        std::vector<std::string> manifestNames;
        for (const cacti::Scene& s : scenes)
            manifestNames.push_back(s.name);
        for (size_t i = 0; i < scenes.size(); i++) {
            const long same = std::count(manifestNames.begin(), manifestNames.begin() + i, manifestNames[i]);
            if (same > 0)
                scenes[i].name += format("#%d", (int)same + 1);
        }
        makeDirectory(o.out);
        std::printf("threads: %d, repeats: %d, solvers:", getNumThreads(), o.repeats);
        for (const std::string& s : o.solvers)
            std::printf(" %s", s.c_str());
        std::printf("\n");
        for (const auto& p : o.params)
            std::printf("parameters of %s: %s\n", p.first.c_str(), p.second.c_str());
        std::fflush(stdout);

        std::vector<Row> rows;
        std::vector<std::pair<std::string, Curve>> curves;
        std::vector<Mat> panels;
        for (const cacti::Scene& scene : scenes) {
            std::printf("%s: %d measurement(s) of %dx%d, T = %d\n", scene.name.c_str(), scene.measurements(),
                        scene.size().width, scene.size().height, scene.framesPerMeasurement());
            std::fflush(stdout);
            std::vector<Curve> sceneCurves;
            std::vector<Row> sceneRows;
            for (const SolverRuns& s : benchmarkScene(scene, o, failures))
                if (!s.failed) {
                    sceneRows.insert(sceneRows.end(), s.rows.begin(), s.rows.end());
                    sceneCurves.push_back(s.curve);
                    curves.emplace_back(scene.name, s.curve);
                }
            rows.insert(rows.end(), sceneRows.begin(), sceneRows.end());
            panels.push_back(plotScene(scene.name, sceneCurves, sceneRows, o.solvers));
        }
        writeResults(o.out, rows, curves, o.params, getNumThreads(), o.repeats);
        Mat plot;
        vconcat(panels, plot);
        // The highest level halves the file (262 to 127 kB on drop40); the plot is written once.
        writePlot(o.out + "/psnr_vs_time.png", plot);
        std::printf("wrote %s/results.csv, %s/results.md, %s/trajectories.csv and %s/psnr_vs_time.png\n",
                    o.out.c_str(), o.out.c_str(), o.out.c_str(), o.out.c_str());
        std::fflush(stdout);
        if (failures > 0) {
            std::fprintf(stderr, "cacti_benchmark: %d solver run(s) failed; their rows are missing\n", failures);
            return 1;
        }
        return 0;
    });
}
