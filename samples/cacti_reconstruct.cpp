// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Reconstructs the T frames of each coded image of a scene folder, or of one coded image and its
// masks, and reports PSNR/SSIM against the ground truth when there is one.

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ?  |      | print this help}"
    "{scene           |      | scene folder, or a benchmark .mat file (see doc/scene_format.md), e.g. "
    "../shared/data/drop40}"
    "{coded           |      | one coded image instead of a scene (any single-channel image imread reads)}"
    "{masks           |      | with --coded: printf pattern of the T mask images, e.g. mask_%02d.png}"
    "{T frames        |      | with --masks: the number of sub-frames T}"
    "{mask-scale      | 255  | with --masks: the pixel value that means fully open}"
    "{mask            |      | with --scene: assume this mask (Mask YAML, e.g. the ideal_mask.yml cacti_simulate "
    "writes) instead of the scene's, to measure model mismatch}"
    "{calibration     |      | with --scene: assume the masks of this calibration file (cacti_calibrate's "
    "calibration.yml): its measured masks when it holds them, else those its fitted geometry predicts}"
    "{peak            | 255  | data range of the frames (PSNR peak, and the scale of written PNGs)}"
    "{solver          | cls  | reconstruction algorithm; one of the names Solver::names() lists}"
    "{iterations      |      | iteration limit (solver default if not given)}"
    "{tolerance       |      | stop when the estimate changes by less than this, relatively}"
    "{time-budget     |      | wall-clock budget per measurement in seconds}"
    "{lambda          |      | cls: regulariser weight (solver default if not given)}"
    "{temporal-weight |      | cls: weight of the time axis in the high-pass (solver default if not given)}"
    "{still-weight    |      | cls: weight of static content in the regulariser, 0..1 (solver default if not "
    "given)}"
    "{regularizer     |      | cls: laplacian or gradient (solver default if not given)}"
    "{params          |      | solver parameters: a .yml file, or key=value pairs, e.g. "
    "tv_weight=0.05,tv_iterations=2}"
    "{out             |      | write the reconstructed frames (frame_NNN.png) and strips here}"
    "{bit-depth       | 8    | with --out: 8 or 16, the depth of frame_NNN.png; 0..peak fills the depth's range}"
    "{threads         | -1   | worker threads (cv::setNumThreads; -1 = OpenCV's default)}";

static Ptr<cacti::Solver> makeSolver(const ArgumentParser& arguments, const CommandLineParser& parser)
{
    const String name = parser.get<String>("solver");
    Ptr<cacti::Solver> solver = cacti::Solver::create(name);
    /* Each option beside the parameter it sets: an option and --params that set the same one are
       refused, since --params would silently win over the option (or the option over --params). */
    static const char* const options[][2] = {{"lambda", "lambda"},
                                             {"temporal-weight", "temporal_weight"},
                                             {"still-weight", "still_weight"},
                                             {"regularizer", "regularizer"},
                                             {"iterations", "stop.max_iterations"},
                                             {"tolerance", "stop.tolerance"},
                                             {"time-budget", "stop.time_budget"}};
    if (parser.has("params")) {
        const std::vector<std::string> fromParams = solverParameterKeys(parser.get<String>("params"));
        for (const auto& o : options)
            if (std::find(fromParams.begin(), fromParams.end(), o[1]) != fromParams.end())
                arguments.forbid(o[0], format("and --params both set %s; give it once", o[1]));
    }
    if (name == "cls") {
        cacti::CLSSolver::Params p;
        if (parser.has("lambda"))
            p.lambda = option<double>(parser, "lambda");
        if (parser.has("temporal-weight"))
            p.temporalWeight = option<double>(parser, "temporal-weight");
        if (parser.has("still-weight"))
            p.stillWeight = option<double>(parser, "still-weight");
        if (parser.has("regularizer")) {
            const String r = parser.get<String>("regularizer");
            if (r == "laplacian")
                p.regularizer = cacti::CLSSolver::REGULARIZER_LAPLACIAN;
            else if (r == "gradient")
                p.regularizer = cacti::CLSSolver::REGULARIZER_GRADIENT;
            else
                CV_Error_(Error::StsBadArg,
                          ("--regularizer must be laplacian or gradient, not '%s'", r.c_str()));
        }
        solver = cacti::CLSSolver::create(p);
    } else {
        for (const char* k : {"lambda", "temporal-weight", "still-weight", "regularizer"})
            arguments.forbid(k, "applies to the cls solver only");
    }
    if (parser.has("params"))
        applySolverParams(*solver, parser.get<String>("params"));
    cacti::StopCriteria stop = solver->getStopCriteria();
    if (parser.has("iterations"))
        stop.maxIterations = option<int>(parser, "iterations");
    if (parser.has("tolerance"))
        stop.tolerance = option<double>(parser, "tolerance");
    if (parser.has("time-budget"))
        stop.timeBudget = option<double>(parser, "time-budget");
    solver->setStopCriteria(stop);
    return solver;
}

static cacti::Scene loadInput(const ArgumentParser& arguments, const CommandLineParser& parser)
{
    if (parser.has("scene")) {
        if (parser.has("coded") || parser.has("masks"))
            CV_Error(Error::StsBadArg, "give either --scene, or --coded with --masks, not both");
        // What a scene folder gives itself; the option would be ignored.
        arguments.forbid("T", "does not apply with --scene: the scene folder gives T");
        arguments.forbid("mask-scale", "does not apply with --scene: it scales the --masks images");
        arguments.forbid("peak", "does not apply with --scene: the scene folder gives the peak");
        if (parser.has("mask") && parser.has("calibration"))
            CV_Error(Error::StsBadArg, "give --mask or --calibration, not both");
        cacti::Scene scene = quietly([&] { return cacti::Scene::load(parser.get<String>("scene")); });
        if (parser.has("mask") || parser.has("calibration")) {
            const String file = parser.get<String>(parser.has("mask") ? "mask" : "calibration");
            cacti::Mask assumed;
            if (parser.has("mask")) {
                assumed = quietly([&] { return cacti::Mask::load(file); });
            } else {
                const cacti::MaskCalibration calibration =
                    quietly([&] { return cacti::MaskCalibration::load(file); });
                assumed = calibration.sensingMasks();
            }
            if (assumed.size() != scene.size() || assumed.frames() != scene.framesPerMeasurement())
                CV_Error_(Error::StsBadSize, ("--%s '%s' is %dx%d with T = %d, but the scene is %dx%d with T = %d",
                                              parser.has("mask") ? "mask" : "calibration", file.c_str(),
                                              assumed.size().width, assumed.size().height, assumed.frames(),
                                              scene.size().width, scene.size().height, scene.framesPerMeasurement()));
            scene.mask = assumed;
            scene.measurementMasks.clear();
        }
        return scene;
    }
    if (parser.has("mask") || parser.has("calibration"))
        CV_Error(Error::StsBadArg, "--mask and --calibration go with --scene; with --coded, give --masks");
    if (!parser.has("coded") || !parser.has("masks") || !parser.has("T"))
        CV_Error(Error::StsBadArg, "give --scene DIR, or --coded FILE --masks PATTERN -T N (see --help)");
    cacti::Scene scene;
    scene.name = parser.get<String>("coded");
    scene.peak = option<double>(parser, "peak");
    const int T = option<int>(parser, "T");
    const double maskScale = option<double>(parser, "mask-scale");
    scene.mask = quietly([&] { return cacti::Mask::loadImages(parser.get<String>("masks"), T, maskScale); });
    const String codedFile = parser.get<String>("coded");
    Mat coded = readImage(codedFile, IMREAD_UNCHANGED);
    if (coded.empty())
        CV_Error_(Error::StsObjectNotFound, ("cannot read the coded image '%s'", codedFile.c_str()));
    if (coded.channels() != 1)
        CV_Error_(Error::StsBadArg, ("the coded image '%s' must be single-channel", codedFile.c_str()));
    coded.convertTo(coded, CV_32F);
    scene.coded.push_back(coded);
    return scene;
}

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about("cacti_reconstruct: recover T high-speed frames from each coded image.\n"
                 "  cacti_reconstruct --scene DIR [--solver cls] [options] [--out DIR]\n"
                 "  cacti_reconstruct --coded FILE --masks PATTERN -T N [options] [--out DIR]\n"
                 "Solvers: " +
                 solverList());
    return runSample("cacti_reconstruct", arguments, [&]() -> int {
        applyThreadsOption(parser);
        const cacti::Scene scene = loadInput(arguments, parser);
        Ptr<cacti::Solver> solver = makeSolver(arguments, parser);
        const String outDir = parser.has("out") ? parser.get<String>("out") : String();
        if (outDir.empty())
            arguments.forbid("bit-depth", "applies to the frames --out writes; give --out DIR");
        const int bitDepth = option<int>(parser, "bit-depth");
        if (bitDepth != 8 && bitDepth != 16)
            CV_Error_(Error::StsBadArg, ("--bit-depth must be 8 or 16, not %d", bitDepth));
        if (!outDir.empty())
            makeDirectory(outDir);

        const int K = scene.measurements(), T = scene.framesPerMeasurement();
        std::printf("%s: %d measurement(s) of %dx%d, T = %d, solver %s\n", scene.name.c_str(), K,
                    scene.size().width, scene.size().height, T, solver->getName().c_str());
        std::vector<double> seconds, psnr, ssim;
        std::vector<Mat> allTruth, allEstimates;
        /* The frames are reused from one coded image to the next, as a streaming caller would: the
           time is the solve's, not the kernel's for handing fresh pages to a new output. */
        std::vector<Mat> frames;
        /* Under a time budget, a cold process's first solve would spend much of its budget on page
           faults and on starting threads, and stop early: one untimed solve first, as the
           benchmark does, so that every measurement is solved as a running camera's would be. */
        if (solver->getStopCriteria().timeBudget > 0) {
            solver->reconstruct(scene.measurement(0), scene.maskOf(0), frames);
            std::printf("warm-up: one untimed solve of measurement 1 (a time budget is set)\n");
        }
        for (int k = 0; k < K; k++) {
            TickMeter timer;
            timer.start();
            solver->reconstruct(scene.measurement(k), scene.maskOf(k), frames);
            timer.stop();
            seconds.push_back(timer.getTimeSec());
            const cacti::SolveReport report = solver->getLastReport();
            std::printf("measurement %d/%d: %.1f ms, %d iterations, residual %.2e", k + 1, K,
                        1e3 * timer.getTimeSec(), report.iterations, report.residual);
            std::vector<Mat> truth;
            if (scene.hasGroundTruth()) {
                truth = scene.groundTruth(k);
                psnr.push_back(cacti::videoPSNR(truth, frames, scene.peak));
                ssim.push_back(cacti::videoSSIM(truth, frames, scene.peak));
                std::printf(", PSNR %.2f dB, SSIM %.4f", psnr.back(), ssim.back());
                allTruth.insert(allTruth.end(), truth.begin(), truth.end());
            }
            std::printf("\n");
            std::fflush(stdout);
            for (const Mat& f : frames)
                allEstimates.push_back(f.clone());
            if (!outDir.empty()) {
                writeFrames(outDir, "frame_", frames, k * T, scene.peak, bitDepth == 16 ? CV_16U : CV_8U);
                writeImage(format("%s/strip_%02d.png", outDir.c_str(), k),
                           comparisonStrip(scene.measurement(k), truth, frames, scene.peak));
            }
        }
        // Means over all frames of all measurements, as the benchmark convention asks.
        const double meanPsnr =
            scene.hasGroundTruth() ? cacti::videoPSNR(allTruth, allEstimates, scene.peak) : 0;
        const double meanSsim =
            scene.hasGroundTruth() ? cacti::videoSSIM(allTruth, allEstimates, scene.peak) : 0;
        printSummary(scene.hasGroundTruth(), meanPsnr, meanSsim, 1e3 * median(seconds));
        return 0;
    });
}
