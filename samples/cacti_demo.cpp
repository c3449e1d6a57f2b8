// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The whole pipeline on a built-in scene: a textured playing card swinging like the reference
// paper's metronome capture is coded with the paper's Shifted-Normalized mask and reconstructed.

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ? |             | print this help}"
    "{size           | 256         | frame width and height in pixels}"
    "{T frames       | 10          | sub-frames per exposure}"
    "{P open         | 4           | sub-frames each pixel is open (Shifted-Normalized P of T)}"
    "{measurements   | 3           | coded images to simulate}"
    "{motion         | 15          | card motion over one exposure, in pixels}"
    "{seed           | 1           | seed of the scene texture and of the mask}"
    "{out            | cacti_demo  | output folder}";

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about("cacti_demo: codes a built-in moving scene with a Shifted-Normalized mask, reconstructs it\n"
                 "with CLS, and writes the coded images, the frames and side-by-side strips.");
    return runSample("cacti_demo", arguments, [&]() -> int {
        const int size = option<int>(parser, "size"), T = option<int>(parser, "T"),
                  P = option<int>(parser, "P");
        const int K = integerOption(parser, "measurements", 1);
        const double motion = option<double>(parser, "motion");
        const uint64 seed = (uint64)option<int>(parser, "seed");
        const String outDir = parser.get<String>("out");
        checkOpenCount(T, P);  // before anything is rendered or written
        makeDirectory(outDir);
        std::vector<Mat> video;
        cacti::renderPlayingCardScene(Size(size, size), K * T, T, motion, seed, video);
        const cacti::Mask mask = cacti::Mask::shiftedNormalized(Size(size, size), T, P, seed);
        const cacti::Scene scene = cacti::Scene::fromFrames(video, mask, "playing-card");
        std::printf("scene: playing card, %dx%d, %d measurement(s) of T = %d, %.0f px per exposure\n", size,
                    size, K, T, motion);
        scene.save(outDir + "/scene");
        std::printf("mask: Shifted-Normalized, P = %d of T = %d (density %.2f)\n", P, T, mask.density());

        Ptr<cacti::CLSSolver> solver = cacti::CLSSolver::create();
        std::vector<double> seconds;
        std::vector<Mat> estimates;
        for (int k = 0; k < K; k++) {
            std::vector<Mat> frames;
            TickMeter timer;
            timer.start();
            solver->reconstruct(scene.measurement(k), mask, frames);
            timer.stop();
            seconds.push_back(timer.getTimeSec());
            const std::vector<Mat> truth = scene.groundTruth(k);
            std::printf("measurement %d/%d: CLS %d iterations, %.1f ms, PSNR %.2f dB\n", k + 1, K,
                        solver->getLastReport().iterations, 1e3 * timer.getTimeSec(),
                        cacti::videoPSNR(truth, frames, scene.peak));
            std::fflush(stdout);

            double maxCoded = 0;
            minMaxLoc(scene.measurement(k), nullptr, &maxCoded);
            writeImage(format("%s/coded_%02d.png", outDir.c_str(), k),
                       toDisplay(scene.measurement(k), maxCoded));
            writeFrames(outDir, "frame_", frames, k * T, scene.peak);
            writeImage(format("%s/strip_%02d.png", outDir.c_str(), k),
                       comparisonStrip(scene.measurement(k), truth, frames, scene.peak));
            estimates.insert(estimates.end(), frames.begin(), frames.end());
        }
        std::printf("wrote coded_NN.png, frame_NNN.png and strip_NN.png (coded | truth over reconstruction) "
                    "to %s/,\nand the scene folder to %s/scene/ (try: cacti_reconstruct --scene %s/scene)\n",
                    outDir.c_str(), outDir.c_str(), outDir.c_str());
        printSummary(true, cacti::videoPSNR(scene.frames, estimates, scene.peak),
                     cacti::videoSSIM(scene.frames, estimates, scene.peak), 1e3 * median(seconds));
        return 0;
    });
}
