// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Trains a patch dictionary for the OMP solver by K-SVD, on moving scenes the project renders
// itself (optionally also on a scene folder's ground truth or a sequence of image files), and
// writes it as YAML.

#include "sample_utils.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ? |                  | print this help}"
    "{T frames       | 8                | sub-frames per exposure: the frames an atom spans}"
    "{patch          | 7                | patch width and height in pixels}"
    "{atoms          | 0                | dictionary size K (atom 0 is the constant patch); 0: 1.3*w*h*T "
    "rounded up to 64}"
    "{sparsity       | 6                | atoms per training patch in the sparse coding}"
    "{iterations     | 15               | K-SVD iterations}"
    "{samples        | 30000            | training patches drawn from the video}"
    "{clips          | 96               | rendered card clips (0: none; then give --scene or --images)}"
    "{seed           | 1                | seed of the rendered clips, the patch positions and the atoms}"
    "{scene          |                  | also train on this scene folder's ground-truth frames}"
    "{images         |                  | also train on these image files in name order (a glob, e.g. "
    "'clip/*.png')}"
    "{text           |                  | store the atoms as text (default: base64, exact and 3x smaller)}"
    "{out            | dictionary.yml   | output file (FileStorage: .yml, .yml.gz, .xml, .json)}";

/* Clip k of the rendered training set: a card scene of its own seed, size and speed, turned by a
   random angle (the card swings horizontally; the dictionary must see motion in every direction)
   and cropped to the square inside the turned frame. Half the clips are played backwards. */
static std::vector<Mat> renderedClip(int k, int T, uint64 seed)
{
    RNG rng(seed * 7919 + (uint64)k);
    static const int sizes[] = {64, 96, 128, 160, 192};
    static const double speeds[] = {0, 1, 2, 3, 4, 6, 8, 10, 12, 16, 20, 24};
    const int size = sizes[rng.uniform(0, (int)(sizeof(sizes) / sizeof(sizes[0])))];
    const double speed = speeds[rng.uniform(0, (int)(sizeof(speeds) / sizeof(speeds[0])))];
    std::vector<Mat> frames;
    cacti::renderPlayingCardScene(Size(size, size), 2 * T, T, speed, seed * 1000003 + (uint64)k, frames);
    const double angle = rng.uniform(0.0, 360.0);
    const int side = (int)(size / std::sqrt(2.0)) - 2;
    const Matx23d turn = getRotationMatrix2D(Point2f(size / 2.f, size / 2.f), angle, 1.0);
    const Rect inner((size - side) / 2, (size - side) / 2, side, side);
    for (Mat& f : frames) {
        Mat turned;
        warpAffine(f, turned, turn, f.size(), INTER_LINEAR, BORDER_REFLECT);
        f = turned(inner).clone();
    }
    if (rng.uniform(0, 2) == 1)
        std::reverse(frames.begin(), frames.end());
    return frames;
}

// The frames of an image sequence, grey, in file-name order.
static std::vector<Mat> imageFrames(const String& pattern)
{
    std::vector<String> files;
    try {
        glob(pattern, files, false);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsObjectNotFound, ("--images '%s': %s", pattern.c_str(), errorText(e).c_str()));
    }
    if (files.empty())
        CV_Error_(Error::StsObjectNotFound, ("--images: no files match '%s'", pattern.c_str()));
    std::sort(files.begin(), files.end());
    std::vector<Mat> out;
    for (const String& file : files) {
        Mat image = readImage(file, IMREAD_GRAYSCALE | IMREAD_ANYDEPTH);
        if (image.empty())
            CV_Error_(Error::StsError, ("--images: cannot read '%s'", file.c_str()));
        image.convertTo(image, CV_32F);
        if (!out.empty() && image.size() != out[0].size())
            CV_Error_(Error::StsBadSize,
                      ("--images: '%s' is %dx%d, but '%s' is %dx%d", file.c_str(), image.cols, image.rows,
                       files[0].c_str(), out[0].cols, out[0].rows));
        out.push_back(image);
    }
    return out;
}

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys, {"help", "h", "usage", "?", "text"});
    CommandLineParser& parser = *arguments;
    parser.about("cacti_train_dictionary: learns a K-SVD patch dictionary for the OMP solver (--solver omp)\n"
                 "from rendered moving card scenes, and optionally a scene folder or image files.\n"
                 "  cacti_train_dictionary [-T 8] [--patch 7] [--atoms K] [--out dictionary.yml]\n"
                 "Use it with OMPSolver::Params::dictionary = cv::cacti::PatchDictionary::load(file).");
    return runSample("cacti_train_dictionary", arguments, [&]() -> int {
        const int T = integerOption(parser, "T", 1), patch = integerOption(parser, "patch", 1);
        const int sparsity = option<int>(parser, "sparsity");
        int atoms = integerOption(parser, "atoms", 0);  // 0: the default size
        const int iterations = option<int>(parser, "iterations"), samples = option<int>(parser, "samples");
        const int clips = integerOption(parser, "clips", 0);
        const uint64 seed = (uint64)option<int>(parser, "seed");
        const String out = parser.get<String>("out");
        if (atoms == 0)  // overcomplete by the same factor for every T
            atoms = (int)std::ceil(1.3 * patch * patch * T / 64.0) * 64;

        // Every source is cut into clips of 2T frames: no patch spans two clips, nor two sources.
        const int clipLength = 2 * T;
        String extraName;
        std::vector<std::vector<Mat>> extra;
        // A source shorter than one clip would add nothing to the training set, silently.
        auto checkLength = [&](const char* option, size_t frames) {
            if ((int)frames < clipLength)
                CV_Error_(Error::StsBadArg, ("--%s gives %d frames, fewer than one clip of 2T = %d", option,
                                             (int)frames, clipLength));
        };
        if (parser.has("scene")) {
            const cacti::Scene scene =
                quietly([&] { return cacti::Scene::load(parser.get<String>("scene")); });
            if (!scene.hasGroundTruth())
                CV_Error(Error::StsBadArg, "--scene: the scene folder has no ground-truth frames");
            checkLength("scene", scene.frames.size());
            extra.push_back(scene.frames);
            extraName = "scene " + scene.name;
        }
        if (parser.has("images")) {
            extra.push_back(imageFrames(parser.get<String>("images")));
            checkLength("images", extra.back().size());
            extraName +=
                (extraName.empty() ? "" : " and ") + String("images ") + parser.get<String>("images");
        }
        // Rendered after the sources are read, so that a source that cannot be used fails at once.
        std::vector<Mat> video;
        for (int k = 0; k < clips; k++) {
            const std::vector<Mat> c = renderedClip(k, T, seed);
            video.insert(video.end(), c.begin(), c.end());
        }
        int clipCount = clips;
        for (const std::vector<Mat>& source : extra)
            for (size_t i = 0; i + clipLength <= source.size(); i += clipLength, clipCount++)
                video.insert(video.end(), source.begin() + i, source.begin() + i + clipLength);
        if (video.empty())
            CV_Error(Error::StsBadArg,
                     "nothing to train on: give --clips > 0, --scene or --images (with >= 2T frames)");
        std::printf("training on %d clips of %d frames (%d rendered%s%s)\n", clipCount, clipLength, clips,
                    extraName.empty() ? "" : ", ", extraName.c_str());
        std::printf("K-SVD: %dx%dx%d patches, %d atoms, sparsity %d, %d iterations, %d samples\n", patch,
                    patch, T, atoms, sparsity, iterations, samples);
        std::fflush(stdout);

        TickMeter timer;
        timer.start();
        cacti::PatchDictionary dictionary =
            cacti::PatchDictionary::train(video, Size(patch, patch), T, atoms, sparsity, iterations, seed,
                                          samples, clipLength, [&](int iteration, double error) {
                                              timer.stop();
                                              std::printf("iteration %d/%d: relative error %.4f (%.1f s)\n",
                                                          iteration, iterations, error, timer.getTimeSec());
                                              std::fflush(stdout);
                                              timer.start();
                                          });
        timer.stop();
        String command;
        for (int i = 0; i < argc; i++)
            command += (i ? " " : "") + String(argv[i]);
        dictionary.note = format("K-SVD, %d rendered card clips%s%s, seed %d, %d samples, sparsity %d, "
                                 "%d iterations; command: %s",
                                 clips, extraName.empty() ? "" : " + ", extraName.c_str(), (int)seed, samples,
                                 sparsity, iterations, command.c_str());
        dictionary.save(parser.has("text") ? out : out + "?base64");
        std::printf("wrote %s (%s) in %.1f s\n", out.c_str(), dictionary.describe().c_str(),
                    timer.getTimeSec());
        return 0;
    });
}
