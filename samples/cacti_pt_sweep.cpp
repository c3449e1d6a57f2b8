// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Which open count P is best for a Shifted-Normalized(P, T) mask, for each T (Table 1 of Koller et
// al., Opt. Express 23(12) 2015): every P of every T on one video, a table, the best P per T against
// the paper's, and a plot of PSNR against P/T.

#include <limits>

#include "plot_utils.hpp"

using namespace cv;
using namespace cacti_samples;

// clang-format off
static const char* const keys =
    "{help h usage ? |                | print this help}"
    "{scene          | playing_card   | built-in scene (renderSyntheticScene); every T codes the same video only "
        "for one that moves at a constant speed (not thrown_cards)}"
    "{size           | 128            | frame width and height in pixels}"
    "{T-list         | 4,10,16,26,36  | comma-separated sub-frame counts T}"
    "{P-list         |                | comma-separated open counts P (those above T are skipped for that T; "
        "default: every P from 1 to T-1)}"
    "{P-stride       |                | without --P-list: every P-stride-th P from 1, and T-1 (default 1)}"
    "{solver         | fista          | solver name}"
    "{params         |                | solver parameters: a .yml file as the solver's write() makes, or "
        "key=value pairs, e.g. lambda=0.03,temporal_dct=0}"
    "{iterations     |                | iterations per solve, tolerance off (default: the solver's own limit; "
        "0: the solver's whole default stop, tolerance included)}"
    "{speed          | 1.5            | scene motion in pixels per frame, the same for every T}"
    "{frames         | 72             | high-speed frames coded for each T: round(frames / T) measurements}"
    "{seeds          | 2              | mask seeds (1..N) averaged per (T, P)}"
    "{light          | 0              | electrons a pixel collects in one open sub-frame at the scene's peak, for a "
        "noisy sensor (shot noise, saturation, 3 e- read noise, 12-bit ADC, 10000 e- well); 0: noiseless}"
    "{threads        | -1             | worker threads (cv::setNumThreads; -1 = OpenCV's default)}"
    "{out            | pt_sweep       | output folder (pt_sweep.csv, pt_sweep_runs.csv, pt_sweep.md, pt_sweep.png)}";
// clang-format on

namespace {

// Table 1 of the paper (FISTA with a DCT basis, on its own scene): T, the best P, and its PSNR.
struct PaperRow
{
    int T, P;
    double psnr;
};
const PaperRow kPaper[] = {{4, 1, 14.43}, {10, 4, 22.23}, {16, 5, 21.75}, {26, 9, 20.63}, {36, 12, 19.59}};

const PaperRow* paperRow(int T)
{
    for (const PaperRow& r : kPaper)
        if (r.T == T)
            return &r;
    return nullptr;
}

// The range the paper found for the best open fraction, 5/16 to 4/10 for T >= 10, with some slack.
const double kBestFractionLo = 0.25, kBestFractionHi = 0.45;
// P whose PSNR is this close to the best are reported as "near the best": the optimum is often flat.
const double kNearBestDb = 0.2;

std::vector<int> parseIntegers(const std::string& option, const std::string& text, int least, int most)
{
    std::vector<int> out;
    for (const std::string& item : splitList(text)) {
        const double v = parseNumber(option, item);
        if (v != std::floor(v) || v < least || v > most)
            CV_Error_(Error::StsBadArg, ("--%s: '%s' must be a whole number from %d to %d", option.c_str(),
                                         item.c_str(), least, most));
        if (std::find(out.begin(), out.end(), (int)v) != out.end())
            CV_Error_(Error::StsBadArg, ("--%s lists %d twice", option.c_str(), (int)v));
        out.push_back((int)v);
    }
    return out;
}

struct Options
{
    std::string scene, solver, params, out;
    int size = 128, stride = 1, frames = 72, seeds = 2;
    double speed = 1.5, light = 0;
    std::vector<int> Ts, Ps;  // Ps empty: every P
};

/* The P that T runs: those of --P-list that its masks take (P <= T, P = T being the open aperture),
   else 1, 1 + stride, ... and T-1. */
std::vector<int> openCounts(const Options& o, int T)
{
    std::vector<int> Ps;
    if (!o.Ps.empty()) {
        for (int P : o.Ps)
            if (P <= T)
                Ps.push_back(P);
        return Ps;
    }
    for (int P = 1; P < T; P += o.stride)
        Ps.push_back(P);
    if (Ps.back() != T - 1)
        Ps.push_back(T - 1);
    return Ps;
}

Options readOptions(const ArgumentParser& arguments, const CommandLineParser& parser)
{
    Options o;
    o.scene = builtInScene("scene", parser.get<String>("scene"));
    o.size = integerOption(parser, "size", 32);
    o.Ts = parseIntegers("T-list", parser.get<String>("T-list"), 2, 256);
    std::sort(o.Ts.begin(), o.Ts.end());
    if (parser.has("P-list"))
        o.Ps = parseIntegers("P-list", parser.get<String>("P-list"), 1, 256);
    std::sort(o.Ps.begin(), o.Ps.end());
    o.stride = parser.has("P-stride") ? integerOption(parser, "P-stride", 1) : 1;
    if (parser.has("P-list") && parser.has("P-stride"))
        CV_Error(Error::StsBadArg, "give --P-list or --P-stride, not both");
    /* Each T runs the listed P that its masks take (openCounts); a T that takes none, or a P that no T
       takes, would be silently left out. */
    for (int T : o.Ts)
        if (!o.Ps.empty() && openCounts(o, T).empty())
            CV_Error_(Error::StsBadArg, ("--P-list has no P of at most T = %d", T));
    if (!o.Ps.empty() && o.Ps.back() > o.Ts.back())
        CV_Error_(Error::StsBadArg, ("--P-list: P = %d exceeds every T of --T-list (the largest is %d)",
                                     o.Ps.back(), o.Ts.back()));
    const std::vector<std::string> solver = parseSolverNames("solver", parser.get<String>("solver"));
    if (solver.size() != 1)
        CV_Error(Error::StsBadArg, "--solver takes one solver name");
    o.solver = solver[0];
    o.params = parser.has("params") ? parser.get<String>("params") : "";
    /* setStudyStop overrides what --params says of the stop criteria: --iterations N sets the limit,
       and the tolerance is off unless --iterations 0. */
    const std::vector<std::string> fromParams = o.params.empty() ? std::vector<std::string>()
                                                                 : solverParameterKeys(o.params);
    auto sets = [&](const char* key) {
        return std::find(fromParams.begin(), fromParams.end(), key) != fromParams.end();
    };
    const int iterations = parser.has("iterations") ? integerOption(parser, "iterations", 0) : -1;
    if (sets("stop.max_iterations") && iterations > 0)
        arguments.forbid("iterations", "and --params both set stop.max_iterations; give it once");
    if (sets("stop.tolerance") && iterations != 0)
        CV_Error(Error::StsBadArg, "--params sets stop.tolerance, which does not apply: the sweep turns the "
                                   "tolerance off unless --iterations 0");
    o.speed = option<double>(parser, "speed");
    if (!(o.speed >= 0) || !std::isfinite(o.speed))
        CV_Error_(Error::StsBadArg, ("--speed must be a number of pixels per frame >= 0, not %g", o.speed));
    o.frames = integerOption(parser, "frames", 1);
    o.seeds = integerOption(parser, "seeds", 1);
    o.light = lightOption(parser);
    o.out = parser.get<String>("out");
    if (o.out.empty())
        CV_Error(Error::StsBadArg, "--out must name a folder");
    return o;
}

struct SweepPoint
{
    int T, P, measurements;
    MeanSpread psnr;
    double ms, iterations;
    std::vector<Score> seeds;
};

struct Best
{
    int T;
    const SweepPoint* best;
    int nearLo, nearHi;  // the range of P within kNearBestDb of the best
};

std::vector<Best> findBest(const Options& o, const std::vector<SweepPoint>& points)
{
    std::vector<Best> out;
    for (int T : o.Ts) {
        Best b{T, nullptr, 0, 0};
        for (const SweepPoint& p : points)
            if (p.T == T && (!b.best || p.psnr.mean > b.best->psnr.mean))
                b.best = &p;
        b.nearLo = b.nearHi = b.best->P;
        for (const SweepPoint& p : points)
            if (p.T == T && p.psnr.mean >= b.best->psnr.mean - kNearBestDb)
                b.nearLo = std::min(b.nearLo, p.P), b.nearHi = std::max(b.nearHi, p.P);
        out.push_back(b);
    }
    return out;
}

std::string report(const Options& o, const std::string& stop, const std::vector<SweepPoint>& points,
                   const std::vector<Best>& best)
{
    std::string t = format(
        "Shifted-Normalized(P, T) masks, %s%s (stop: %s), mean PSNR over %d mask seed(s) ± their standard "
        "deviation; scene %s %dx%d moving %g px per frame (%g·T px per exposure); round(%d / T) "
        "measurements per T; %s; iterations: the solver's, averaged over the measurements.\n\n",
        o.solver.c_str(), o.params.empty() ? "" : (" with " + o.params).c_str(), stop.c_str(), o.seeds,
        o.scene.c_str(), o.size, o.size, o.speed, o.speed, o.frames,
        sensorText(o.light).c_str());
    t += "| T | P | P/T | measurements | mean PSNR (dB) | iterations | ms per measurement |\n"
         "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for (const SweepPoint& p : points)
        t += format("| %d | %d | %.3f | %d | %.2f ± %.2f | %.1f | %.1f |\n", p.T, p.P, (double)p.P / p.T,
                    p.measurements, p.psnr.mean, p.psnr.spread, p.iterations, p.ms);

    t += format(
        "\nBest P for each T (near best: P within %.1f dB of it); the paper's Table 1 (FISTA/DCT on its "
        "own scene) beside it.\n\n",
        kNearBestDb);
    t += "| T | best P | best P/T | PSNR (dB) | P near best | paper P | paper P/T | paper PSNR (dB) |\n"
         "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for (const Best& b : best) {
        const PaperRow* paper = paperRow(b.T);
        t += format("| %d | %d | %.3f | %.2f | %d..%d | ", b.T, b.best->P, (double)b.best->P / b.T,
                    b.best->psnr.mean, b.nearLo, b.nearHi);
        t += paper ? format("%d | %.3f | %.2f |\n", paper->P, (double)paper->P / paper->T, paper->psnr)
                   : std::string("- | - | - |\n");
    }

    std::string chain, rising;
    for (size_t i = 0; i < best.size(); i++) {
        chain += format("%s%.2f", i ? " > " : "", best[i].best->psnr.mean);
        if (i > 0 && best[i].best->psnr.mean >= best[i - 1].best->psnr.mean)
            rising += format("%sT = %d (%.2f dB) >= T = %d (%.2f dB)", rising.empty() ? "" : ", ", best[i].T,
                             best[i].best->psnr.mean, best[i - 1].T, best[i - 1].best->psnr.mean);
    }
    t += "\nPSNR at the best P falls with T: " +
         (rising.empty() ? "yes (" + chain + " dB)" : "no: " + rising) + "\n";
    std::string outside;
    int checked = 0;
    for (const Best& b : best)
        if (b.T >= 10) {
            checked++;
            const double f = (double)b.best->P / b.T;
            if (f < kBestFractionLo || f > kBestFractionHi)
                outside += format("%sT = %d: %.3f", outside.empty() ? "" : ", ", b.T, f);
        }
    t += format("best P/T within %.2f..%.2f for every T >= 10: ", kBestFractionLo, kBestFractionHi) +
         (checked == 0      ? std::string("no T >= 10 in --T-list")
          : outside.empty() ? std::string("yes")
                            : "no (" + outside + ")") +
         "\n";
    return t;
}

Mat plotSweep(const Options& o, const std::vector<SweepPoint>& points, const std::vector<Best>& best)
{
    const int width = 1100, height = 680;
    const int left = 90, right = 210, top = 60, bottom = 80;
    Mat img(height, width, CV_8UC3, Scalar(255, 255, 255));
    const Rect area(left, top, width - left - right, height - top - bottom);

    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const SweepPoint& p : points)
        lo = std::min(lo, p.psnr.mean), hi = std::max(hi, p.psnr.mean);
    const LinearAxis yAxis = niceAxis(lo, hi + 0.08 * (hi - lo), 2), xAxis{0, 1, 0.1};

    // The paper's range of the best open fraction, shaded under everything else.
    const int bandLo = axisColumn(area, xAxis, kBestFractionLo),
              bandHi = axisColumn(area, xAxis, kBestFractionHi);
    rectangle(img, Rect(Point(bandLo, area.y), Point(bandHi, area.y + area.height)), Scalar(238, 246, 238),
              FILLED);
    putTextCentered(img, format("%.2f-%.2f", kBestFractionLo, kBestFractionHi),
                    Point((bandLo + bandHi) / 2, area.y + 14), 0.42, kDimInk);
    drawXAxis(img, area, xAxis);
    drawYAxis(img, area, yAxis);
    rectangle(img, area, kInk, 1);

    auto toPixel = [&](const SweepPoint& p) {
        return Point(axisColumn(area, xAxis, (double)p.P / p.T), axisRow(area, yAxis, p.psnr.mean));
    };
    for (size_t i = 0; i < best.size(); i++) {
        const Scalar color = kPalette[i % kPaletteSize];
        std::vector<Point> curve;
        for (const SweepPoint& p : points)
            if (p.T == best[i].T)
                curve.push_back(toPixel(p));
        polylines(img, curve, false, color, 2, LINE_AA);
        for (const Point& p : curve)
            circle(img, p, 3, color, FILLED, LINE_AA);
        // Where the paper's best P falls on this curve: its PSNR came from another scene, its P did not.
        const PaperRow* paper = paperRow(best[i].T);
        for (const SweepPoint& p : points)
            if (paper && p.T == paper->T && p.P == paper->P) {
                const Point c = toPixel(p);
                const std::vector<Point> triangle{c + Point(0, 9), c + Point(-7, 19), c + Point(7, 19)};
                fillConvexPoly(img, triangle, color, LINE_AA);
                polylines(img, triangle, true, kInk, 1, LINE_AA);
            }
        const Point b = toPixel(*best[i].best);
        circle(img, b, 8, color, 2, LINE_AA);
        putText(img, format("P=%d", best[i].best->P), b + Point(10, -10), FONT_HERSHEY_SIMPLEX, 0.45, color,
                1, LINE_AA);
    }

    putTextCentered(img,
                    format("best open count of Shifted-Normalized(P, T): %s%s on %s %dx%d, %g px/frame",
                           o.solver.c_str(), o.params.empty() ? "" : (" (" + o.params + ")").c_str(),
                           o.scene.c_str(), o.size, o.size, o.speed),
                    Point(width / 2, 28), 0.65, kInk, 2);
    putTextCentered(img, "P / T (fraction of the exposure each pixel is open)",
                    Point(area.x + area.width / 2, height - 25), 0.55, kInk);
    putVerticalLabel(img, "mean PSNR (dB)", area, 18);

    int y = area.y + 10;
    const int lx = area.x + area.width + 20;
    putText(img, "T (best P)", Point(lx, y + 5), FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, LINE_AA);
    y += 28;
    for (size_t i = 0; i < best.size(); i++) {
        line(img, Point(lx, y), Point(lx + 34, y), kPalette[i % kPaletteSize], 3, LINE_AA);
        putText(img, format("T = %d (P = %d)", best[i].T, best[i].best->P), Point(lx + 44, y + 6),
                FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, LINE_AA);
        y += 28;
    }
    y += 10;
    for (const char* note : {"rings: the best P", "of each T;", "triangles (below a", "curve): the paper's",
                             "best P for that T"}) {
        putText(img, note, Point(lx, y), FONT_HERSHEY_SIMPLEX, 0.45, kDimInk, 1, LINE_AA);
        y += 18;
    }
    return img;
}

void writeFiles(const Options& o, const std::vector<SweepPoint>& points, const std::vector<Best>& best,
                const std::string& table)
{
    {
        std::ofstream f = openFile(o.out + "/pt_sweep.csv");
        f << "scene,solver,T,P,p_over_t,measurements,seeds,mean_psnr_db,spread_db,iterations,ms_per_"
             "measurement\n";
        for (const SweepPoint& p : points)
            f << csvField(o.scene) << ',' << o.solver << ',' << p.T << ',' << p.P << ','
              << format("%.4f,%d,%d,%.4f,%.4f,%.2f,%.3f", (double)p.P / p.T, p.measurements,
                        (int)p.seeds.size(), p.psnr.mean, p.psnr.spread, p.iterations, p.ms)
              << '\n';
    }
    {
        std::ofstream f = openFile(o.out + "/pt_sweep_runs.csv");
        f << "scene,solver,T,P,seed,psnr_db,iterations,ms_per_measurement\n";
        for (const SweepPoint& p : points)
            for (size_t s = 0; s < p.seeds.size(); s++)
                f << csvField(o.scene) << ',' << o.solver << ',' << p.T << ',' << p.P << ',' << s + 1 << ','
                  << format("%.4f,%.2f,%.3f", p.seeds[s].psnr, p.seeds[s].iterations, p.seeds[s].ms) << '\n';
    }
    openFile(o.out + "/pt_sweep.md") << table;
    writePlot(o.out + "/pt_sweep.png", plotSweep(o, points, best));
}

}  // namespace

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about(
        "cacti_pt_sweep: the best open count P of a Shifted-Normalized(P, T) mask for each T, as in\n"
        "Table 1 of Koller et al. 2015, on a built-in scene moving at a fixed speed per frame. Prints\n"
        "every (T, P) and the best P per T against the paper's, and writes pt_sweep.csv,\n"
        "pt_sweep_runs.csv, pt_sweep.md and pt_sweep.png.\n"
        "  cacti_pt_sweep [--T-list 4,10,16,26,36] [--P-list 1,2,3 | --P-stride 1] [--solver fista]\n"
        "                 [--params k=v,...] [--iterations N] [--scene playing_card] [--size 128] [--speed 1.5]\n"
        "                 [--frames 72] [--seeds 2] [--threads N] [--out DIR]\n"
        "Solvers: " +
        solverList());
    return runSample("cacti_pt_sweep", arguments, [&]() -> int {
        applyThreadsOption(parser);
        const Options o = readOptions(arguments, parser);
        Ptr<cacti::Solver> solver = cacti::Solver::create(o.solver);
        if (!o.params.empty())
            applySolverParams(*solver, o.params);
        setStudyStop(parser, *solver);
        makeDirectory(o.out);  // once the options are all good, so that a refused one writes nothing
        std::printf("threads: %d; %s (stop: %s); %s %dx%d at %g px per frame; "
                    "%d seed(s); %s\n",
                    getNumThreads(), o.solver.c_str(), stopText(solver->getStopCriteria()).c_str(),
                    o.scene.c_str(), o.size, o.size, o.speed, o.seeds, sensorText(o.light).c_str());
        std::fflush(stdout);

        TickMeter total;
        total.start();
        std::vector<SweepPoint> points;
        for (int T : o.Ts) {
            const int K = std::max(1, cvRound((double)o.frames / T));
            /* Motion per exposure grows with T at a fixed speed per frame, and the scene's pendulum
               then has the same frequency for every T: each T codes the same video. */
            std::vector<Mat> video;
            cacti::renderSyntheticScene(o.scene, Size(o.size, o.size), K * T, T, o.speed * T, 1, video);
            bool warm = false;
            for (int P : openCounts(o, T)) {
                SweepPoint p{T, P, K, {0, 0}, 0, 0, {}};
                std::vector<double> psnr, ms, iterations;
                for (int seed = 1; seed <= o.seeds; seed++) {
                    const cacti::Mask mask = cacti::Mask::shiftedNormalized(Size(o.size, o.size), T, P, seed);
                    const cacti::Scene scene = codeVideo(video, mask, o.scene, o.light, seed);
                    if (!warm) {  // a new T allocates new volumes, which the first timed call would count
                        std::vector<Mat> warmup;
                        solver->reconstruct(scene.measurement(0), mask, warmup);
                        warm = true;
                    }
                    p.seeds.push_back(scoreSolver(*solver, scene));
                    psnr.push_back(p.seeds.back().psnr);
                    ms.push_back(p.seeds.back().ms);
                    iterations.push_back(p.seeds.back().iterations);
                }
                p.psnr = meanAndSpread(psnr);
                p.ms = median(ms);
                p.iterations = meanAndSpread(iterations).mean;
                points.push_back(p);
                std::printf("T = %2d  P = %2d  P/T = %.3f  %2d measurement(s)  PSNR %6.2f ± %.2f dB  "
                            "%5.1f iterations  %7.1f ms\n",
                            T, P, (double)P / T, K, p.psnr.mean, p.psnr.spread, p.iterations, p.ms);
                std::fflush(stdout);
            }
        }
        const std::vector<Best> best = findBest(o, points);
        const std::string table = report(o, stopText(solver->getStopCriteria()), points, best);
        std::printf("\n%s\n", table.c_str());
        writeFiles(o, points, best, table);
        total.stop();
        std::printf(
            "wrote %s/pt_sweep.csv, %s/pt_sweep_runs.csv, %s/pt_sweep.md and %s/pt_sweep.png (%.1f s)\n",
            o.out.c_str(), o.out.c_str(), o.out.c_str(), o.out.c_str(), total.getTimeSec());
        return 0;
    });
}
