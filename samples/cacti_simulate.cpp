// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Simulates a coded-exposure camera from a scene description (doc/simulation.md) and writes a
// scene folder: the ground truth, the masks as the sensor saw them and the coded images, plus the
// ideal mask a reconstruction would assume, so that model mismatch is one cacti_reconstruct away.

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ?  |          | print this help}"
    "{description d   |          | scene description (OpenCV YAML, see doc/simulation.md); or the quick options below}"
    "{scene           | playing_card | quick: built-in scene (playing_card falling_balls thrown_cards static)}"
    "{size            | 256      | quick: frame width and height in pixels}"
    "{measurements    | 4        | quick: exposures to simulate}"
    "{T frames        | 10       | quick: sub-frames per exposure}"
    "{P open          |          | quick: sub-frames each pixel is open (default round(0.4 T))}"
    "{design          | shifted_normalized | quick: mask design (slm_random slm_normalized shifted_random "
    "shifted_normalized)}"
    "{motion          |          | quick: fastest motion per exposure in pixels (default: the scene's)}"
    "{effects         | none     | quick: comma-separated effects with their default parameters, or none}"
    "{seed            | 1        | quick: seed of the noise and jitter}"
    "{out             | cacti_simulation | output scene folder}"
    "{repeat          | 1        | time the coding this many times and report medians}"
    "{threads         | -1       | worker threads (cv::setNumThreads; -1 = OpenCV's default)}";

static cacti::Simulation::Params quickParams(const CommandLineParser& parser)
{
    cacti::Simulation::Params p;
    p.name = p.source = parser.get<String>("scene");
    p.size = Size(option<int>(parser, "size"), option<int>(parser, "size"));
    if (parser.has("motion"))
        p.motionPx = option<double>(parser, "motion");
    p.measurements = option<int>(parser, "measurements");
    p.framesPerExposure = option<int>(parser, "T");
    p.design = parser.get<String>("design");
    if (parser.has("P"))
        p.open = option<int>(parser, "P");
    const int seed = option<int>(parser, "seed");
    if (seed < 0)
        CV_Error_(Error::StsBadArg, ("--seed: %d; a seed is >= 0", seed));
    p.seed = (uint64)seed;
    const std::string effects = parser.get<String>("effects");
    if (effects != "none" && !effects.empty())
        for (const std::string& e : splitList(effects))
            p.effects.push_back(e);
    return p;
}

template <typename F> static double timed(F f)
{
    TickMeter timer;
    timer.start();
    f();
    timer.stop();
    return timer.getTimeSec();
}

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about("cacti_simulate: simulates a coded-exposure camera and writes a scene folder.\n"
                 "  cacti_simulate --description scene.yml --out DIR\n"
                 "  cacti_simulate --scene falling_balls --effects shot_noise,read_noise --out DIR\n"
                 "Effects: " +
                 [] {
                     std::string s;
                     for (const String& e : cacti::Simulation::effectNames())
                         s += e + " ";
                     return s;
                 }() +
                 "\nThen: cacti_reconstruct --scene DIR (true masks) or add --mask DIR/ideal_mask.yml "
                 "(the design, as an uncalibrated camera would assume).");
    return runSample("cacti_simulate", arguments, [&]() -> int {
        applyThreadsOption(parser);
        const int repeat = integerOption(parser, "repeat", 1);
        const bool quick = !parser.has("description");
        if (!quick)
            for (const char* k :
                 {"scene", "size", "measurements", "T", "P", "design", "motion", "effects", "seed"})
                arguments.forbid(k, "is a quick option; with --description, set it in the file");
        // A random design has a threshold, not an open count: the file's mask.open would be ignored.
        const String design = parser.get<String>("design");
        if (design == "slm_random" || design == "shifted_random")
            arguments.forbid("P", "applies to the normalized designs, not " + design);
        const cacti::Simulation sim =
            quick ? cacti::Simulation(quickParams(parser))
                  : quietly([&] { return cacti::Simulation::load(parser.get<String>("description")); });
        const String outDir = parser.get<String>("out");
        const std::vector<String> effects = sim.effects();
        std::string effectText;
        for (const String& e : effects)
            effectText += (effectText.empty() ? "" : ", ") + e;
        const Size size = sim.size();
        const int K = sim.exposures(), T = sim.framesPerExposure();
        std::printf("%s: %d exposure(s) of %dx%d, T = %d; effects: %s\n", sim.name().c_str(), K, size.width,
                    size.height, T, effects.empty() ? "none" : effectText.c_str());

        std::vector<Mat> frames;
        // A video source is read here: a missing file is an error of its own, not OpenCV's log.
        const double sourceSeconds = timed([&] { quietly([&] { sim.renderFrames(frames); }); });
        cacti::Mask ideal;
        std::vector<cacti::Mask> seen(K);
        const double maskSeconds = timed([&] {
            ideal = sim.idealMask();
            for (int k = 0; k < K; k++)
                seen[k] = sim.seenMask(k);
        });
        // The coding, and the bare sensing operator on the same frames and masks, alternately in
        // the same run, so that both see the same caches and the same machine load.
        std::vector<Mat> coded(K);
        std::vector<double> codingTimes, senseTimes;
        for (int i = 0; i < repeat; i++) {
            codingTimes.push_back(timed([&] {
                for (int k = 0; k < K; k++)
                    sim.capture(std::vector<Mat>(frames.begin() + k * T, frames.begin() + (k + 1) * T), k, coded[k]);
            }));
            senseTimes.push_back(timed([&] {
                Mat y;
                for (int k = 0; k < K; k++)
                    cacti::sense(std::vector<Mat>(frames.begin() + k * T, frames.begin() + (k + 1) * T), seen[k], y);
            }));
        }
        const double codingSeconds = median(codingTimes), senseSeconds = median(senseTimes);

        cacti::Scene scene;
        const double writeSeconds = timed([&] {
            scene = sim.run();
            makeDirectory(outDir);
            scene.save(outDir);
            ideal.save(outDir + "/ideal_mask.yml");
            FileStorage fs(outDir + "/description.yml", FileStorage::WRITE);
            sim.write(fs);
        });
        for (int k = 0; k < K; k++) {
            if (norm(scene.coded[k], coded[k], NORM_INF) != 0)
                CV_Error(Error::StsInternal, "run() and capture() disagree on a coded image");
            double maxCoded = 0;
            minMaxLoc(coded[k], nullptr, &maxCoded);
            writeImage(format("%s/preview_%02d.png", outDir.c_str(), k), toDisplay(coded[k], std::max(maxCoded, 1e-9)));
        }
        double lo, hi;
        minMaxLoc(scene.mask.data(), &lo, &hi);
        std::printf("ideal mask: %s, density %.3f; seen mask density %.3f, transmissions %.3f..%.3f%s\n",
                    ideal.isShifted() ? "shifted" : "stack", ideal.density(), scene.mask.density(), lo, hi,
                    scene.measurementMasks.empty() ? "" : " (changes every exposure)");
        std::printf("source: %.1f ms; masks: %.1f ms; coding: %.2f ms (bare sense(): %.2f ms, ratio %.2f); "
                    "run() + writing: %.1f ms\n",
                    1e3 * sourceSeconds, 1e3 * maskSeconds, 1e3 * codingSeconds, 1e3 * senseSeconds,
                    codingSeconds / std::max(senseSeconds, 1e-12), 1e3 * writeSeconds);
        std::printf("wrote the scene folder %s/ (scene.yml, orig_*, mask_* as seen, meas_*), ideal_mask.yml, "
                    "description.yml and preview_NN.png\n",
                    outDir.c_str());
        return 0;
    });
}
