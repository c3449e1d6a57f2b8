// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Performance harness (a program, not a test): the sensing operators, one iteration of every
// solver and whole solves, each against the memory bandwidth measured in the same run. See
// perf/README.md for how to run it and what the counters mean.

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/cacti.hpp>
#include <opencv2/core/utility.hpp>

namespace {

using namespace cv;

double median(std::vector<double> v)
{
    CV_Assert(!v.empty());
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double secondsSince(int64 start)
{
    return (double)(getTickCount() - start) / getTickFrequency();
}

/* Sustained bandwidth, bytes/s, of a parallel triad a = b + s·c over buffers far larger than any
   cache, counting 3 streams (the reads of b and c and the write of a; not the write-allocate read
   of a, which the solvers' stores pay too and the traffic model below does not count either). */
class Triad
{
public:
    explicit Triad(size_t floats) : a_(floats), b_(floats, 1.f), c_(floats, 2.f)
    {
        run();  // the thread pool's start-up is not bandwidth
    }
    //! The median of @p repeats runs.
    double bandwidth(int repeats)
    {
        std::vector<double> rates;
        for (int r = 0; r < repeats; r++) {
            const int64 t0 = getTickCount();
            run();
            rates.push_back(3.0 * a_.size() * sizeof(float) / secondsSince(t0));
        }
        return median(rates);
    }

private:
    void run()
    {
        const int chunks = 64;
        const size_t n = a_.size(), chunk = n / chunks;
        float* a = a_.data();
        const float *b = b_.data(), *c = c_.data();
        parallel_for_(Range(0, chunks), [&](const Range& r) {
            for (int k = r.start; k < r.end; k++)
                for (size_t i = k * chunk; i < (k + 1) * chunk; i++)
                    a[i] = b[i] + 1.5f * c[i];
        });
    }
    std::vector<float> a_, b_, c_;
};

// 256 MB per buffer, far beyond any cache; kept for the whole run.
Triad& triad()
{
    static Triad t(64u << 20);
    return t;
}

struct Shape
{
    Size size;
    int T;
    std::string label() const { return format("%dx%dx%d", size.width, size.height, T); }
    double voxels() const { return (double)size.area() * T; }
};

const Shape kSmall{Size(256, 256), 8}, kMedium{Size(640, 480), 10}, kLarge{Size(1920, 1080), 10};

/* The card scene through a Shifted-Normalized mask (P = 0.4·T, seed 7), rendered once per shape:
   at 1080p the rendering costs more than most of the cases that use it. */
struct Scene
{
    std::vector<Mat> video;
    cacti::Mask mask;
    Mat coded;
};

const Scene& scene(const Shape& s)
{
    static std::map<std::tuple<int, int, int>, std::unique_ptr<Scene>> cache;
    std::unique_ptr<Scene>& entry = cache[std::make_tuple(s.size.width, s.size.height, s.T)];
    if (!entry) {
        entry.reset(new Scene);
        cacti::renderPlayingCardScene(s.size, s.T, s.T, 15, 1, entry->video);
        entry->mask = cacti::Mask::shiftedNormalized(s.size, s.T, cacti::MaskDesign::defaultOpen(s.T),
                                                     cacti::MaskDesign::DEFAULT_SEED);
        cacti::sense(entry->video, entry->mask, entry->coded);
    }
    return *entry;
}

/* Bytes a pass over the mask reads: the buffers its T patterns live in, each once. A shifted mask
   holds one H×(W+T−1) pattern whose T frames are column offsets of it, so its row stays in cache
   across t and a pass costs about one image, not T of them. */
double maskBytes(const cacti::Mask& mask)
{
    std::vector<Mat> patterns;
    mask.patterns(patterns);
    std::vector<const uchar*> seen;
    double bytes = 0;
    for (const Mat& p : patterns)
        if (std::find(seen.begin(), seen.end(), p.datastart) == seen.end()) {
            seen.push_back(p.datastart);
            bytes += (double)(p.dataend - p.datastart);
        }
    return bytes;
}

/* Main-memory traffic of one pass of a solver, in whole T-frame float volumes, H×W float images
   and passes over the mask. Reads and writes count once each; a row that a loop revisits while it
   is still in cache (the T frames of one image row, the neighbour rows of a stencil) does not
   count again. */
struct Traffic
{
    double volumes = 0, images = 0, masks = 0;
    bool modelled = true;  // false: not a matter of streams (patch searches), no bytes reported

    Traffic& operator+=(const Traffic& o)
    {
        volumes += o.volumes;
        images += o.images;
        masks += o.masks;
        modelled = modelled && o.modelled;
        return *this;
    }
    double bytes(const Shape& s, double maskPass) const
    {
        const double image = (double)s.size.area() * sizeof(float);
        return volumes * image * s.T + images * image + masks * maskPass;
    }
};

Traffic traffic(double volumes, double images, double masks)
{
    Traffic t;
    t.volumes = volumes;
    t.images = images;
    t.masks = masks;
    return t;
}

Traffic notModelled()
{
    Traffic t;
    t.modelled = false;
    return t;
}

// ---- The per-solver traffic model: everything counted from modules/cacti/src, in one place. ----

/* denoiseTV (tv.cpp): each row stripe steps its rows (and the few it needs from its neighbours)
   in local arrays that stay in cache, so the volume is read once (f) and written once (u),
   whatever the number of steps. The steps are arithmetic, not traffic. */
Traffic tvDenoising()
{
    return traffic(2, 0, 0);
}

/* MeasurementProjection::project (gap.hpp): reads v, writes x; reads y and 1/(ΣM² + ρ); the
   accelerated form also reads and writes the accumulated target. */
Traffic gapProjection(bool accumulate)
{
    return traffic(2, accumulate ? 4 : 2, 1);
}

// MeasurementProjection::progress (gap.hpp): reads x and y, reads and overwrites the previous x.
Traffic gapProgress()
{
    return traffic(3, 1, 1);
}

/* One iteration of @p solver (iteration numbers start at 1, as in IterationInfo), with its current
   parameters, in a solve of @p of iterations (0: not the last). */
Traffic iterationTraffic(const cacti::Solver& solver, int iteration, int of = 0)
{
    const String name = solver.getName();
    if (name == "cls") {
        /* cls.cpp. An iteration is one pass (applyNormal with advance): it takes the last step on each
           row, reading x, r, the old direction and A·p and writing x and r, and makes the new
           direction and A·p over the old ones (8; the direction and A·p are written with
           non-temporal stores, x and r in place), reading y and the preconditioner's 1/(δ + ΣM²)
           (2 images). The first iteration also has the operator pass that makes the first direction
           (reads r, writes p and A·p: 3); the last one is update() alone (reads x, r, p and A·p,
           writes x and r: 6), since no further direction is needed. The 2 halo rows per side of each
           thread's share, recomputed and copied aside, and the aggregates' factors (a third of a
           volume per iteration at T = 10) are not counted. */
        const bool half = dynamic_cast<const cacti::CLSSolver&>(solver).getParams().workDepth == CV_16F;
        /* With r, p and A·p in float16, x moves in float32 and the other passes half as many bytes:
           a pass over k work vectors and x costs 1 + k/2 volumes for x read and written. */
        const double advancing = half ? 2 + 3 : 8, last = half ? 2 + 2 : 6, first = half ? 1.5 : 3;
        double volumes = iteration == of ? last : advancing;
        if (iteration == 1)
            volumes += first;
        return traffic(volumes, 2, 2);
    }
    if (name == "gaptv") {
        /* gaptv.cpp, MeasurementProjection::projectAndDenoise (gap.hpp): each TV stripe projects the
           rows of x it needs into its own array, denoises them and measures the rows it writes, so
           an iteration reads x and writes the next estimate (2 V), reads y and 1/ΣM², and with the
           accelerated form reads one accumulated target and writes the other (4 I). With momentum,
           from the second iteration on, the projection's rows are extrapolated from x and the
           previous estimate, which is read too (1 V). */
        const cacti::GAPTVSolver::Params p = dynamic_cast<const cacti::GAPTVSolver&>(solver).getParams();
        return traffic(p.momentum > 0 && iteration > 1 ? 3 : 2, p.accelerated ? 4 : 2, 1);
    }
    if (name == "admmtv") {
        /* admmtv.cpp, two passes: the last iteration's dual update with v = θ + b and the
           ρ-projection (reads θ, b and x, writes b and x: 5 V; reads y and 1/(ΣM² + ρ)), then the
           TV sweep of x − b, made in its input ring, whose rows are measured against θ and then
           overwrite it (reads x, b and θ, writes θ: 4 V; reads y). */
        return traffic(9, 3, 2);
    }
    if (name == "fista") {
        const cacti::FISTASolver::Params p = dynamic_cast<const cacti::FISTASolver&>(solver).getParams();
        if (p.dctMode == cacti::FISTASolver::DCT_BLOCKWISE) {
            /* fista.cpp, blockwiseStep: per block row, gradientRow reads x_k, x_{k−1}, Φx_k, Φx_{k−1}
               and y; the transforms work in the block row's own buffers (not counted) and write
               x_{k+1}; finishRow reads x_{k+1} and x_k again (a block row of T frames, 2.4 MB at
               1080p, is out of L2 by then), reads y and writes Φx_{k+1}. */
            return traffic(5, 5, 2);
        }
        /* framewiseStep: the gradient pass (reads x_k, x_{k−1}, writes x_{k+1}), cv::dct per frame
           both ways and the shrinking pass (each reads and writes x_{k+1}), the measuring pass
           (reads x_{k+1}, x_k); images as blockwise. */
        return traffic(11, 5, 2);
    }
    if (name == "pnp-tv" || name == "pnp-nlm") {
        /* pnp.cpp: the first tvIterations iterations are GAP-TV's (pnp.cpp's own TV settings, no
           momentum); after that, project, the denoiser on the projected frames, the copy of its
           output into x, progress. */
        const cacti::PnPGAPSolver::Params p = dynamic_cast<const cacti::PnPGAPSolver&>(solver).getParams();
        Traffic t = gapProjection(p.accelerated);
        if (iteration <= p.tvIterations) {
            t += tvDenoising();
        } else if (name == "pnp-tv") {
            /* denoiser.cpp, TVDenoiser (registered with its default parameters): copies the frames
               into a volume (1 read, 1 write), TV denoising, hands the volume out (1 read, 1
               write); then pnp.cpp copies that output into x (1 read, 1 write). */
            t += traffic(2, 0, 0);
            t += tvDenoising();
            t += traffic(2, 0, 0);
            t += traffic(2, 0, 0);
        } else {
            // nlm.cpp: bound by arithmetic, search² · temporal window patch distances per pixel.
            return notModelled();
        }
        t += gapProgress();
        return t;
    }
    /* l1ls.cpp: an iteration is a Newton step of up to cgIterations conjugate-gradient steps, each
       through Ψ and Φ both ways, in double; how many the step takes depends on the data.
       omp.cpp: an iteration is one row of patch pursuits, bound by arithmetic on small matrices. */
    return notModelled();
}

// ---- Cases. ----

/* The solvers the cases cover: each of Solver::names() that runs at its defaults (pnp-dnn's time is
   its network's), and the settings that change what an iteration moves, as "name:key=value"
   (setSolverParameters()). */
std::vector<String> solverCases()
{
    std::vector<String> cases;
    for (const String& name : cacti::Solver::names())
        if (cacti::Solver::create(name)->getMissingKey().empty())
            cases.push_back(name);
    cases.push_back("cls:work_depth=float16");
    return cases;
}

Ptr<cacti::Solver> createSolver(const String& label)
{
    const size_t colon = label.find(':');
    Ptr<cacti::Solver> solver = cacti::Solver::create(label.substr(0, colon));
    if (colon != String::npos)
        cacti::setSolverParameters(*solver, label.substr(colon + 1));
    return solver;
}

/* The counters every case reports, for one unit of it (an operator call, a solver iteration, a
   whole solve) that took @p seconds and moved @p bytes, @p iterations solver iterations of it. */
void setCounters(benchmark::State& state, const Shape& shape, double seconds, const Traffic& t, double bytes,
                 int iterations = 1)
{
    state.counters["voxels/s"] = shape.voxels() / seconds;
    if (t.modelled) {
        /* Against a triad run just after the case, not the one at start-up: on a shared machine the
           bandwidth moves between cases (on the development machine, 47 and 76 GB/s minutes apart),
           and the fraction should compare the case with the memory it ran on. */
        const double bandwidth = triad().bandwidth(5);
        state.counters["bytes/iter"] = bytes / iterations;
        state.counters["bw_fraction"] = bytes / seconds / bandwidth;
        state.counters["triad_GBps"] = bandwidth / 1e9;
    }
}

/* sense() reads the T frames and the mask and writes the coded image; senseAdjoint() reads the
   coded image and the mask and writes T frames. Both also stage the volume through an internal
   row-interleaved copy (toVolume / fromVolume in sensing.cpp), which the bytes leave out: that copy
   is overhead of the public entry points, not of the operator. */
void operatorCase(benchmark::State& state, const Shape& shape, bool adjoint)
{
    const Scene& s = scene(shape);
    std::vector<Mat> frames;
    Mat coded;
    double total = 0;
    for (auto _ : state) {
        const int64 t0 = getTickCount();
        if (adjoint)
            cacti::senseAdjoint(s.coded, s.mask, frames);
        else
            cacti::sense(s.video, s.mask, coded);
        const double seconds = secondsSince(t0);
        state.SetIterationTime(seconds);
        total += seconds;
    }
    const Traffic t = traffic(1, 1, 1);
    setCounters(state, shape, total / state.iterations(), t, t.bytes(shape, maskBytes(s.mask)));
}

/* Timed iterations per solve; the first iteration is never timed, since IterationInfo's clock
   includes the set-up before it. */
const int kTimedIterations = 4;

/* One iteration: the median of the differences between consecutive iterations' elapsedSeconds,
   over kTimedIterations of one solve, per benchmark iteration. The plug-and-play solvers start
   with GAP-TV iterations, so they are set to go straight to their denoiser here. */
void iterationCase(benchmark::State& state, const Shape& shape, const String& name)
{
    const Scene& s = scene(shape);
    Ptr<cacti::Solver> solver = createSolver(name);
    // Plug-and-play starts with GAP-TV iterations: the timed ones must be its own.
    if (auto* pnp = dynamic_cast<cacti::PnPGAPSolver*>(solver.get())) {
        cacti::PnPGAPSolver::Params p = pnp->getParams();
        p.tvIterations = 0;
        pnp->setParams(p);
    }
    /* No tolerance: a solve that stopped early would leave iterations untimed. One iteration more than
       is timed: a solver may make its last iteration differently (CLS skips the next direction). */
    solver->setStopCriteria(cacti::StopCriteria(kTimedIterations + 2, 0.0, 0.0));
    std::vector<double> stamps;
    solver->setIterationCallback([&](const cacti::IterationInfo& info) {
        stamps.push_back(info.elapsedSeconds);
        return true;
    });
    std::vector<Mat> frames;
    double total = 0;
    for (auto _ : state) {
        stamps.clear();
        solver->reconstruct(s.coded, s.mask, frames);
        if (stamps.size() < 3) {
            state.SkipWithError("the solve stopped before a third iteration");
            return;
        }
        std::vector<double> steps;
        for (size_t i = 1; i + 1 < stamps.size(); i++)
            steps.push_back(stamps[i] - stamps[i - 1]);
        const double m = median(steps);
        state.SetIterationTime(m);
        total += m;
    }
    const Traffic t = iterationTraffic(*solver, kTimedIterations + 1);
    setCounters(state, shape, total / state.iterations(), t, t.bytes(shape, maskBytes(s.mask)));
}

/* A whole solve with the solver's defaults, as reconstruct() returns it. The solver is kept across
   the runs Google Benchmark makes of a case, and solved once untimed first, so that the workspaces
   some solvers keep between calls are page-faulted in before the clock starts. bytes/iter is the
   mean over the solve's iterations; set-up and output copies are not counted, so bw_fraction
   understates what the whole solve moves. */
void solveCase(benchmark::State& state, const Shape& shape, const String& name)
{
    const Scene& s = scene(shape);
    static std::map<std::string, Ptr<cacti::Solver>> solvers;
    Ptr<cacti::Solver>& solver = solvers[name + "/" + shape.label()];
    std::vector<Mat> frames;
    if (!solver) {
        solver = createSolver(name);
        solver->reconstruct(s.coded, s.mask, frames);
    }
    double total = 0;
    for (auto _ : state) {
        const int64 t0 = getTickCount();
        solver->reconstruct(s.coded, s.mask, frames);
        const double seconds = secondsSince(t0);
        state.SetIterationTime(seconds);
        total += seconds;
    }
    const int iterations = std::max(1, solver->getLastReport().iterations);
    const double maskPass = maskBytes(s.mask);
    Traffic t;
    double bytes = 0;
    for (int k = 1; k <= iterations; k++) {
        const Traffic step = iterationTraffic(*solver, k, iterations);
        t += step;
        bytes += step.bytes(shape, maskPass);
    }
    setCounters(state, shape, total / state.iterations(), t, bytes, iterations);
    state.counters["iters"] = iterations;
    state.counters["psnr_dB"] = cacti::videoPSNR(s.video, frames);
}

//! A "Vm...:" line of /proc/self/status in bytes; -1 where there is none (not Linux).
double procStatusBytes(const std::string& key)
{
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.compare(0, key.size() + 1, key + ":") == 0)
            return 1024.0 * std::stod(line.substr(key.size() + 1));  // "VmHWM:   123456 kB"
    return -1;
}

/* The peak resident memory one solve adds: a fresh solver, the output frames allocated beforehand
   (the caller's), the heap trimmed and the kernel's high-water mark reset (writing 5 to
   /proc/self/clear_refs) just before it, so the peak is the solve's own. Counted in bytes and in
   volumes of T float frames; run once, its time is the solve's. */
void memoryCase(benchmark::State& state, const Shape& shape, const String& name)
{
    const Scene& s = scene(shape);
    for (auto _ : state) {
        Ptr<cacti::Solver> solver = createSolver(name);
        std::vector<Mat> frames(shape.T);
        for (Mat& f : frames)
            f = Mat::zeros(shape.size, CV_32F);
        malloc_trim(0);
        std::ofstream clear("/proc/self/clear_refs");
        clear << "5";
        clear.close();
        const double before = procStatusBytes("VmRSS");
        if (!clear || before < 0) {
            state.SkipWithError("needs Linux's /proc/self/clear_refs and VmHWM");
            return;
        }
        const int64 t0 = getTickCount();
        solver->reconstruct(s.coded, s.mask, frames);
        state.SetIterationTime(secondsSince(t0));
        const double peak = procStatusBytes("VmHWM") - before;
        state.counters["peak_MB"] = peak / 1e6;
        state.counters["volumes"] = peak / (shape.voxels() * sizeof(float));
    }
}

/* The solvers whose cost is not traffic (patch pursuits, NLM, Newton steps, patch groups) take minutes per solve at 1080p:
   they run at the two smaller shapes only, and their solves once per run. */
bool patchBound(const String& name)
{
    Ptr<cacti::Solver> solver = createSolver(name);
    if (auto* pnp = dynamic_cast<cacti::PnPGAPSolver*>(solver.get()))
        return !iterationTraffic(*solver, pnp->getParams().tvIterations + 1).modelled;
    return !iterationTraffic(*solver, 1).modelled;
}

template <typename Body> benchmark::internal::Benchmark* addCase(const std::string& name, Body body)
{
    return benchmark::RegisterBenchmark(name.c_str(), body)->UseManualTime()->Unit(benchmark::kMillisecond);
}

void registerCases()
{
    const Shape shapes[] = {kSmall, kMedium, kLarge};
    for (const Shape& shape : shapes)
        for (bool adjoint : {false, true})
            addCase((adjoint ? "senseAdjoint/" : "sense/") + shape.label(),
                    [shape, adjoint](benchmark::State& state) { operatorCase(state, shape, adjoint); });
    for (const String& name : solverCases())
        for (const Shape& shape : shapes)
            if (!(patchBound(name) && shape.size == kLarge.size))
                addCase("iteration/" + name + "/" + shape.label(),
                        [shape, name](benchmark::State& state) { iterationCase(state, shape, name); });
    for (const String& name : solverCases()) {
        const bool slow = patchBound(name);
        for (const Shape& shape : shapes) {
            if (slow && shape.size == kLarge.size)
                continue;
            benchmark::internal::Benchmark* b =
                addCase("solve/" + name + "/" + shape.label(),
                        [shape, name](benchmark::State& state) { solveCase(state, shape, name); });
            if (slow)
                b->Iterations(1);
        }
    }
    for (const String& name : solverCases())
        if (!patchBound(name))
            addCase("memory/" + name + "/" + kLarge.label(),
                    [name](benchmark::State& state) { memoryCase(state, kLarge, name); })
                ->Iterations(1);
}

}  // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    registerCases();
    const double bandwidth = triad().bandwidth(7);
    std::printf("threads: %d, triad bandwidth at start-up: %.2f GB/s (median of 7, 3 streams of 256 MB)\n",
                getNumThreads(), bandwidth / 1e9);
    std::fflush(stdout);
    benchmark::AddCustomContext("cacti_threads", std::to_string(getNumThreads()));
    benchmark::AddCustomContext("cacti_triad_bandwidth_GBps", format("%.2f", bandwidth / 1e9));
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
