// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The four mask designs of Koller et al., Opt. Express 23(12) 2015, against each other, solver by
// solver, at one T and one open fraction (the paper's Fig. 3(b)): a table of mean PSNR, the
// differences the paper reports, and a grouped bar chart.

#include <limits>

#include "plot_utils.hpp"

using namespace cv;
using namespace cacti_samples;

// clang-format off
static const char* const keys =
    "{help h usage ? |                                  | print this help}"
    "{scene          | playing_card                     | built-in scene (renderSyntheticScene)}"
    "{size           | 256                              | frame width and height in pixels}"
    "{T frames       | 10                               | sub-frames per exposure}"
    "{P open         |                                  | open sub-frames per pixel of the normalized designs "
        "(default round(0.4 T)); the random designs get the same expected density P/T}"
    "{solvers        | cls,gaptv,admmtv,fista,omp,pnp-tv | comma-separated solver names}"
    "{seeds          | 3                                | mask seeds (1..N) averaged per design}"
    "{motion         | 15                               | scene motion over one exposure, in pixels}"
    "{measurements   | 2                                | coded images per mask}"
    "{iterations     |                                  | iterations per solve, tolerance off (default: each "
        "solver's own limit; 0: each solver's whole default stop, tolerance included)}"
    "{light          | 0              | electrons a pixel collects in one open sub-frame at the scene's peak, for a "
        "noisy sensor (shot noise, saturation, 3 e- read noise, 12-bit ADC, 10000 e- well); 0: noiseless}"
    "{threads        | -1                               | worker threads (cv::setNumThreads; -1 = OpenCV's default)}"
    "{out            | mask_study                       | output folder (mask_study.csv, mask_study_runs.csv, "
        "mask_study.md, mask_study.png)}";
// clang-format on

namespace {

// In the order of cv::cacti::Mask::Design, which is also the paper's.
const char* const kDesignNames[] = {"SLM-Random", "SLM-Normalized", "Shifted-Random", "Shifted-Normalized"};
const int kDesigns = 4;

bool isNormalized(int design)
{
    return design == cacti::Mask::SLM_NORMALIZED || design == cacti::Mask::SHIFTED_NORMALIZED;
}

/* The threshold at which an N(0,1) draw exceeds it with probability @p density, that is
   sqrt(2)·erfcinv(2·density): a random design with it is as open on average as a normalized one
   with P = density·T, so that the comparison is between arrangements and not between densities.
   The standard library has erfc but no inverse, and 0.5·erfc(t/√2) falls monotonically in t.
   At density 1 (P = T, the open aperture) every cell must be open: the masks' draws are floats, and
   each exceeds the lowest finite float, where a bisection would stop at a finite point past which
   a draw may still fall. */
double thresholdForDensity(double density)
{
    if (density >= 1)
        return std::numeric_limits<float>::lowest();
    double lo = -40, hi = 40;
    for (int i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(mid / std::sqrt(2.0)) > density ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

//! A threshold for the report: the open aperture's is the lowest float, which says nothing as digits.
std::string thresholdText(double threshold)
{
    return threshold <= std::numeric_limits<float>::lowest() ? std::string("-FLT_MAX (every cell open)")
                                                             : format("%.4f", threshold);
}

struct Options
{
    std::string scene, out;
    int size = 256, T = 10, P = 4, seeds = 3, measurements = 2;
    double motion = 15, light = 0;
    std::vector<std::string> solvers;
};

Options readOptions(const CommandLineParser& parser)
{
    Options o;
    o.scene = builtInScene("scene", parser.get<String>("scene"));
    o.size = integerOption(parser, "size", 32);
    o.T = integerOption(parser, "T", 2);
    o.P = parser.has("P") ? option<int>(parser, "P") : cacti::MaskDesign::defaultOpen(o.T);
    checkOpenCount(o.T, o.P);
    o.solvers = parseSolverNames("solvers", parser.get<String>("solvers"));
    o.seeds = integerOption(parser, "seeds", 1);
    o.measurements = integerOption(parser, "measurements", 1);
    o.motion = option<double>(parser, "motion");
    if (!(o.motion >= 0) || !std::isfinite(o.motion))
        CV_Error_(Error::StsBadArg, ("--motion must be a number of pixels >= 0, not %g", o.motion));
    o.light = lightOption(parser);
    o.out = parser.get<String>("out");
    if (o.out.empty())
        CV_Error(Error::StsBadArg, "--out must name a folder");
    return o;
}

struct Run
{
    int solver, design, seed;
    double density;
    Score score;
};

struct Cell
{
    MeanSpread psnr;
    double ms;  // median over the seeds' median times
};

//! [solver][design], from every run of that pair.
std::vector<std::vector<Cell>> summarise(const std::vector<Run>& runs, int solvers)
{
    std::vector<std::vector<Cell>> cells(solvers, std::vector<Cell>(kDesigns));
    for (int s = 0; s < solvers; s++)
        for (int d = 0; d < kDesigns; d++) {
            std::vector<double> psnr, ms;
            for (const Run& r : runs)
                if (r.solver == s && r.design == d)
                    psnr.push_back(r.score.psnr), ms.push_back(r.score.ms);
            cells[s][d] = {meanAndSpread(psnr), median(ms)};
        }
    return cells;
}

// ---- the report ----------------------------------------------------------------------------------

//! One of the paper's two orderings for one solver: the better design minus the worse, in two layouts.
struct Ordering
{
    const char* name;         // "Normalized > Random"
    int better[2], worse[2];  // design pairs
    const char* pairs[2];     // what stays fixed in each pair
};

const Ordering kOrderings[] = {
    {"Normalized > Random",
     {cacti::Mask::SLM_NORMALIZED, cacti::Mask::SHIFTED_NORMALIZED},
     {cacti::Mask::SLM_RANDOM, cacti::Mask::SHIFTED_RANDOM},
     {"SLM", "Shifted"}},
    {"SLM > Shifted",
     {cacti::Mask::SLM_RANDOM, cacti::Mask::SLM_NORMALIZED},
     {cacti::Mask::SHIFTED_RANDOM, cacti::Mask::SHIFTED_NORMALIZED},
     {"Random", "Normalized"}},
};

std::string cellText(const Cell& c, int seeds)
{
    return seeds > 1 ? format("%.2f ± %.2f", c.psnr.mean, c.psnr.spread) : format("%.2f", c.psnr.mean);
}

// Where a difference falls against the paper's 1–3 dB.
const char* againstPaper(double d)
{
    return d <= 0 ? "reversed" : d < 1 ? "below 1-3 dB" : d <= 3 ? "within 1-3 dB" : "above 1-3 dB";
}

std::string report(const Options& o, const std::vector<std::vector<Cell>>& cells, const double density[])
{
    std::string t;
    t += format("Mean PSNR (dB) over %d mask seed(s) x %d measurement(s), ± the seeds' standard deviation; "
                "scene %s %dx%d, T = %d, motion %g px per exposure; normalized designs P = %d, random "
                "designs threshold %s (expected density %.3f); %s.\n\n",
                o.seeds, o.measurements, o.scene.c_str(), o.size, o.size, o.T, o.motion, o.P,
                thresholdText(thresholdForDensity((double)o.P / o.T)).c_str(), (double)o.P / o.T,
                sensorText(o.light).c_str());
    t += "| solver |";
    for (const char* d : kDesignNames)
        t += format(" %s |", d);
    t += " ms per measurement |\n| --- |";
    for (int d = 0; d < kDesigns; d++)
        t += " ---: |";
    t += " ---: |\n";
    t += "| (measured density) |";
    for (int d = 0; d < kDesigns; d++)
        t += format(" %.3f |", density[d]);
    t += " |\n";
    for (size_t s = 0; s < o.solvers.size(); s++) {
        t += "| " + o.solvers[s] + " |";
        std::vector<double> ms;
        for (int d = 0; d < kDesigns; d++) {
            t += " " + cellText(cells[s][d], o.seeds) + " |";
            ms.push_back(cells[s][d].ms);
        }
        t += format(" %.1f |\n", median(ms));
    }

    t += "\nDifferences of mean PSNR (dB); the paper: Normalized beats Random and SLM beats Shifted, by "
         "1-3 dB, for every solver.\n\n";
    t += "| solver | Normalized - Random (SLM) | Normalized - Random (Shifted) | SLM - Shifted (Random) | "
         "SLM - Shifted (Normalized) |\n| --- | ---: | ---: | ---: | ---: |\n";
    auto gain = [&](size_t s, const Ordering& ord, int i) {
        return cells[s][ord.better[i]].psnr.mean - cells[s][ord.worse[i]].psnr.mean;
    };
    for (size_t s = 0; s < o.solvers.size(); s++) {
        t += "| " + o.solvers[s] + " |";
        for (const Ordering& ord : kOrderings)
            for (int i = 0; i < 2; i++)
                t += format(" %+.2f |", gain(s, ord, i));
        t += "\n";
    }
    t += "\n";
    for (size_t s = 0; s < o.solvers.size(); s++)
        for (const Ordering& ord : kOrderings) {
            std::string detail;
            bool holds = true;
            for (int i = 0; i < 2; i++) {
                const double d = gain(s, ord, i);
                holds = holds && d > 0;
                detail += format("%s%s %+.2f dB, %s", i ? "; " : "", ord.pairs[i], d, againstPaper(d));
            }
            t += format("%-8s %-20s %-5s (%s)\n", o.solvers[s].c_str(), ord.name, holds ? "holds" : "FAILS",
                        detail.c_str());
        }
    for (const Ordering& ord : kOrderings) {
        std::string failing;
        int holding = 0;
        for (size_t s = 0; s < o.solvers.size(); s++) {
            if (gain(s, ord, 0) > 0 && gain(s, ord, 1) > 0)
                holding++;
            else
                failing += (failing.empty() ? "" : ", ") + o.solvers[s];
        }
        const int n = (int)o.solvers.size();
        t += format("%s: ", ord.name) +
             (failing.empty() ? format("holds for all %d solvers in both cases", n)
                              : format("holds for %d of %d solvers in both cases; not for %s", holding, n,
                                       failing.c_str())) +
             "\n";
    }
    return t;
}

// ---- the plot ------------------------------------------------------------------------------------

// SLM designs blue and shifted ones orange; random the lighter shade of each, so that both factors read.
Scalar designColor(int design)
{
    const Scalar base = design < 2 ? kPalette[0] : kPalette[1];
    return isNormalized(design) ? base : 0.45 * base + 0.55 * Scalar(255, 255, 255);
}

Mat plotBars(const Options& o, const std::vector<std::vector<Cell>>& cells)
{
    const int groups = (int)o.solvers.size();
    const int width = std::max(1000, 140 + 150 * groups), height = 620;
    const int left = 90, right = 30, top = 100, bottom = 70;
    Mat img(height, width, CV_8UC3, Scalar(255, 255, 255));
    const Rect area(left, top, width - left - right, height - top - bottom);

    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const auto& row : cells)
        for (const Cell& c : row) {
            lo = std::min(lo, c.psnr.mean - c.psnr.spread);
            hi = std::max(hi, c.psnr.mean + c.psnr.spread);
        }
    // The bars start a little below the lowest one: from 0 dB, differences of 1 dB would not show.
    const LinearAxis axis = niceAxis(lo - 0.15 * (hi - lo) - 0.5, hi + 0.05 * (hi - lo), 2);
    drawYAxis(img, area, axis);

    const double groupWidth = (double)area.width / groups;
    const int barWidth = std::max(8, (int)(0.8 * groupWidth / kDesigns));
    for (int s = 0; s < groups; s++) {
        const int groupLeft = area.x + cvRound(s * groupWidth + 0.5 * (groupWidth - kDesigns * barWidth));
        for (int d = 0; d < kDesigns; d++) {
            const Cell& c = cells[s][d];
            const int x0 = groupLeft + d * barWidth, yTop = axisRow(area, axis, c.psnr.mean);
            rectangle(img, Rect(Point(x0 + 1, yTop), Point(x0 + barWidth - 1, area.y + area.height)),
                      designColor(d), FILLED);
            const int xc = x0 + barWidth / 2;
            if (c.psnr.spread > 0) {
                const int y0 = axisRow(area, axis, c.psnr.mean - c.psnr.spread),
                          y1 = axisRow(area, axis, c.psnr.mean + c.psnr.spread);
                line(img, Point(xc, y0), Point(xc, y1), kInk, 1, LINE_AA);
                line(img, Point(xc - 3, y0), Point(xc + 3, y0), kInk, 1);
                line(img, Point(xc - 3, y1), Point(xc + 3, y1), kInk, 1);
            }
            const int labelY = axisRow(area, axis, c.psnr.mean + c.psnr.spread) - 9;
            putTextCentered(img, format("%.1f", c.psnr.mean), Point(xc, labelY), 0.36, kDimInk);
        }
        putTextCentered(img, o.solvers[s],
                        Point(area.x + cvRound((s + 0.5) * groupWidth), area.y + area.height + 20), 0.6,
                        kInk);
    }
    rectangle(img, area, kInk, 1);

    putTextCentered(img,
                    format("mask designs: %s %dx%d, T = %d, P = %d (density %.2f), %d seed(s)",
                           o.scene.c_str(), o.size, o.size, o.T, o.P, (double)o.P / o.T, o.seeds),
                    Point(area.x + area.width / 2, 28), 0.65, kInk, 2);
    putTextCentered(img, "solver (bars: mean PSNR over the seeds; whiskers: +- one standard deviation)",
                    Point(area.x + area.width / 2, height - 22), 0.5, kInk);
    putVerticalLabel(img, "mean PSNR (dB)", area, 18);

    // The legend is a row above the plot, so that it never covers a bar.
    int x = area.x;
    for (int d = 0; d < kDesigns; d++) {
        rectangle(img, Rect(x, 58, 22, 16), designColor(d), FILLED);
        putText(img, kDesignNames[d], Point(x + 30, 72), FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, LINE_AA);
        int baseline = 0;
        x += 30 + getTextSize(kDesignNames[d], FONT_HERSHEY_SIMPLEX, 0.55, 1, &baseline).width + 30;
    }
    return img;
}

void writeFiles(const Options& o, const std::vector<Run>& runs, const std::vector<std::vector<Cell>>& cells,
                const std::string& table)
{
    {
        std::ofstream f = openFile(o.out + "/mask_study_runs.csv");
        f << "scene,T,P,solver,design,seed,density,psnr_db,iterations,ms_per_measurement\n";
        for (const Run& r : runs)
            f << csvField(o.scene) << ',' << o.T << ',' << o.P << ',' << o.solvers[r.solver] << ','
              << kDesignNames[r.design] << ',' << r.seed << ','
              << format("%.4f,%.4f,%.2f,%.3f", r.density, r.score.psnr, r.score.iterations, r.score.ms)
              << '\n';
    }
    {
        std::ofstream f = openFile(o.out + "/mask_study.csv");
        f << "scene,T,P,solver,design,seeds,mean_psnr_db,spread_db,ms_per_measurement\n";
        for (size_t s = 0; s < o.solvers.size(); s++)
            for (int d = 0; d < kDesigns; d++) {
                const Cell& c = cells[s][d];
                f << csvField(o.scene) << ',' << o.T << ',' << o.P << ',' << o.solvers[s] << ','
                  << kDesignNames[d] << ',' << o.seeds << ','
                  << format("%.4f,%.4f,%.3f", c.psnr.mean, c.psnr.spread, c.ms) << '\n';
            }
    }
    openFile(o.out + "/mask_study.md") << table;
    writePlot(o.out + "/mask_study.png", plotBars(o, cells));
}

}  // namespace

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about(
        "cacti_mask_study: the four mask designs of Koller et al. 2015 (Fig. 3(b)) against each other,\n"
        "for each solver, on a built-in scene. Prints the table and the paper's two orderings, and\n"
        "writes mask_study.csv, mask_study_runs.csv, mask_study.md and mask_study.png.\n"
        "  cacti_mask_study [--scene playing_card] [--size 256] [-T 10] [-P 4] [--solvers a,b]\n"
        "                   [--seeds 3] [--motion 15] [--measurements 2] [--iterations N] [--threads N]\n"
        "                   [--out DIR]\n"
        "Solvers: " +
        solverList());
    return runSample("cacti_mask_study", arguments, [&]() -> int {
        applyThreadsOption(parser);
        const Options o = readOptions(parser);
        makeDirectory(o.out);

        TickMeter total;
        total.start();
        std::vector<Mat> video;
        cacti::renderSyntheticScene(o.scene, Size(o.size, o.size), o.measurements * o.T, o.T, o.motion, 1,
                                    video);
        const double threshold = thresholdForDensity((double)o.P / o.T);
        std::vector<Ptr<cacti::Solver>> solvers;
        for (const std::string& name : o.solvers) {
            solvers.push_back(cacti::Solver::create(name));
            setStudyStop(parser, *solvers.back());
        }
        std::printf("threads: %d; %s %dx%d, %d measurement(s) of T = %d, motion %g px per exposure; P = %d, "
                    "threshold %s; %d seed(s); %s\n",
                    getNumThreads(), o.scene.c_str(), o.size, o.size, o.measurements, o.T, o.motion, o.P,
                    thresholdText(threshold).c_str(), o.seeds, sensorText(o.light).c_str());
        for (size_t s = 0; s < solvers.size(); s++)
            std::printf("  %-8s stop: %s\n", o.solvers[s].c_str(),
                        stopText(solvers[s]->getStopCriteria()).c_str());
        std::fflush(stdout);
        /* One solve each first: a solver's first call allocates, and a solver that cannot run here
           (omp without a dictionary for this T) fails now rather than after the others' runs. */
        for (const Ptr<cacti::Solver>& solver : solvers) {
            const cacti::Mask mask = cacti::Mask::slmNormalized(Size(o.size, o.size), o.T, o.P, 1);
            std::vector<Mat> warmup;
            solver->reconstruct(cacti::Scene::fromFrames(video, mask, o.scene).measurement(0), mask, warmup);
        }

        std::vector<Run> runs;
        double density[kDesigns] = {0, 0, 0, 0};
        for (int seed = 1; seed <= o.seeds; seed++)
            for (int d = 0; d < kDesigns; d++) {
                const cacti::Mask mask = cacti::Mask::design(d, Size(o.size, o.size), o.T,
                                                             isNormalized(d) ? o.P : threshold, seed);
                density[d] += mask.density() / o.seeds;
                const cacti::Scene scene = codeVideo(video, mask, o.scene, o.light, seed);
                std::printf("seed %d %-18s density %.3f:", seed, kDesignNames[d], mask.density());
                for (size_t s = 0; s < solvers.size(); s++) {
                    runs.push_back({(int)s, d, seed, mask.density(), scoreSolver(*solvers[s], scene)});
                    std::printf("  %s %.2f", o.solvers[s].c_str(), runs.back().score.psnr);
                    std::fflush(stdout);
                }
                std::printf("\n");
            }
        const std::vector<std::vector<Cell>> cells = summarise(runs, (int)o.solvers.size());
        const std::string table = report(o, cells, density);
        std::printf("\n%s\n", table.c_str());
        writeFiles(o, runs, cells, table);
        total.stop();
        std::printf("wrote %s/mask_study.csv, %s/mask_study_runs.csv, %s/mask_study.md and %s/mask_study.png "
                    "(%.1f s)\n",
                    o.out.c_str(), o.out.c_str(), o.out.c_str(), o.out.c_str(), total.getTimeSec());
        return 0;
    });
}
