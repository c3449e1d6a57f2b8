// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Benchmark (not a test): median CLS time per measurement at 256x256x8 and 1920x1080x10, with the
// time that memory bandwidth alone would need, measured in the same run.

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/cacti.hpp>
#include <opencv2/core/utility.hpp>

#include "sample_utils.hpp"

using namespace cv;

using cacti_samples::median;

// Sustained bandwidth of a parallel triad a = b + s·c over buffers far larger than the caches that
// matter, counting 3 streams (reads of b, c and the write of a).
static double triadBandwidth(size_t floats, int repeats)
{
    std::vector<float> a(floats), b(floats, 1.f), c(floats, 2.f);
    std::vector<double> gbps;
    for (int r = 0; r < repeats; r++) {
        const int64 t0 = getTickCount();
        parallel_for_(Range(0, 64), [&](const Range& rr) {
            const size_t chunk = floats / 64;
            for (int k = rr.start; k < rr.end; k++)
                for (size_t i = k * chunk; i < (k + 1) * chunk; i++)
                    a[i] = b[i] + 1.5f * c[i];
        });
        const double s = (double)(getTickCount() - t0) / getTickFrequency();
        gbps.push_back(3.0 * floats * sizeof(float) / s / 1e9);
    }
    return median(gbps);
}

struct Case
{
    Size size;
    int T;
    int repeats;
};

int main(int argc, char** argv)
{
    cacti_samples::ArgumentParser arguments(argc, argv,
                                            "{help h ||print this help}"
                                            "{repeats|0|runs per size (0: 15 at 256x256, 5 at 1080p)}"
                                            "{regularizer|laplacian|laplacian or gradient}");
    CommandLineParser& parser = *arguments;
    parser.about("cacti_perf: median CLS reconstruction time per coded image.");
    return cacti_samples::runSample("cacti_perf", arguments, [&]() -> int {
        const int repeats = cacti_samples::integerOption(parser, "repeats", 0);
        const String reg = parser.get<String>("regularizer");
        if (reg != "laplacian" && reg != "gradient")
            CV_Error_(Error::StsBadArg,
                      ("--regularizer must be laplacian or gradient, not '%s'", reg.c_str()));
        cacti::CLSSolver::Params params;
        params.regularizer = reg == "gradient" ? cacti::CLSSolver::REGULARIZER_GRADIENT
                                               : cacti::CLSSolver::REGULARIZER_LAPLACIAN;
        // Whole-volume reads + writes per CG iteration, see cls.cpp: the fused operator reads r and
        // the old direction and writes the new one and A·p (4); the update reads x, p, r, A·p and
        // writes x, r (6).
        const int streams = 10;

        const double bandwidth = triadBandwidth(64u << 20, 7);
        std::printf("threads: %d, triad bandwidth: %.1f GB/s (median of 7)\n", getNumThreads(), bandwidth);
        std::printf("CLS: regularizer %s, lambda %g, %d iterations max, tolerance %g\n", reg.c_str(),
                    params.lambda, params.stop.maxIterations, params.stop.tolerance);

        const Case cases[] = {{Size(256, 256), 8, 15}, {Size(1920, 1080), 10, 5}};
        for (const Case& c : cases) {
            std::vector<Mat> video;
            cacti::renderPlayingCardScene(c.size, c.T, c.T, 15, 1, video);
            const cacti::Mask mask =
                cacti::Mask::shiftedNormalized(c.size, c.T, std::max(1, c.T * 4 / 10), 7);
            Mat coded;
            cacti::sense(video, mask, coded);
            Ptr<cacti::CLSSolver> solver = cacti::CLSSolver::create(params);
            std::vector<Mat> frames;
            solver->reconstruct(coded, mask, frames);  // warm-up: page faults, thread pool start
            std::vector<double> seconds;
            const int n = repeats > 0 ? repeats : c.repeats;
            for (int r = 0; r < n; r++) {
                const int64 t0 = getTickCount();
                solver->reconstruct(coded, mask, frames);
                seconds.push_back((double)(getTickCount() - t0) / getTickFrequency());
            }
            const int iterations = solver->getLastReport().iterations;
            const double volumeBytes = (double)c.size.area() * c.T * sizeof(float);
            const double bound = iterations * streams * volumeBytes / (bandwidth * 1e9);
            std::printf("%dx%dx%d: median %.1f ms per measurement (min %.1f, max %.1f, %d runs), "
                        "%d iterations, PSNR %.2f dB; bandwidth bound %.1f ms (%.0f%% of it reached)\n",
                        c.size.width, c.size.height, c.T, 1e3 * median(seconds),
                        1e3 * *std::min_element(seconds.begin(), seconds.end()),
                        1e3 * *std::max_element(seconds.begin(), seconds.end()), n, iterations,
                        cacti::videoPSNR(video, frames), 1e3 * bound, 100.0 * bound / median(seconds));
            std::fflush(stdout);
        }
        return 0;
    });
}
