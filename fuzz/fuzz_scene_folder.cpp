// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Scene folders: the input is the manifest, written as scene.yml into one temporary folder that
// Scene::load() then reads. The folder's images are written once, at start-up, and are tiny: a
// 4x3 scene with T = 2 and 2 measurements in the names Scene::save() uses, plus a few that are
// wrong on purpose (three channels, another size, out-of-range values) under their own names so
// that manifests can point at them.

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <unistd.h>

#include <opencv2/cacti/scene.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgcodecs.hpp>

#define CACTI_FUZZ_OWN_INITIALIZE
#include "fuzz_common.hpp"

using namespace cv;
using namespace cv::cacti;

namespace {

std::string folder;

void removeFolder()
{
    if (!folder.empty())
        utils::fs::remove_all(folder);
}

void image(const char* name, int rows, int cols, int type, double value)
{
    Mat m(rows, cols, type);
    randu(m, Scalar::all(0), Scalar::all(value));
    if (!imwrite(folder + "/" + name, m))
        std::abort();
}

void writeImages()
{
    char name[64];
    for (int t = 0; t < 2; t++) {
        std::snprintf(name, sizeof(name), "mask_%02d.png", t);
        image(name, 3, 4, CV_8UC1, 256);
    }
    for (int i = 0; i < 4; i++) {
        std::snprintf(name, sizeof(name), "orig_%03d.png", i);
        image(name, 3, 4, CV_8UC1, 256);
        // 16-bit like Scene::save() writes them, in 0..255 so that one mask_scale fits all masks.
        std::snprintf(name, sizeof(name), "meas_mask_%04d.png", i);
        image(name, 3, 4, CV_16UC1, 256);
    }
    for (int k = 0; k < 2; k++) {
        std::snprintf(name, sizeof(name), "meas_%02d.png", k);
        image(name, 3, 4, CV_16UC1, 65536);
    }
    image("color_0.png", 3, 4, CV_8UC3, 256);
    image("small_0.png", 2, 2, CV_8UC1, 256);
    image("small_1.png", 2, 2, CV_8UC1, 256);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    cacti_fuzz::silenceOpenCV();
    char path[] = "/tmp/cacti_fuzz_scene_XXXXXX";
    if (!mkdtemp(path))
        std::abort();
    folder = path;
    std::atexit(removeFolder);
    writeImages();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size > cacti_fuzz::kMaxInput || !cacti_fuzz::isText(data, size))
        return -1;
    const std::string manifest = cacti_fuzz::text(data, size);
    // File patterns are paths relative to the folder, and "../" may leave it by design; a fuzzer
    // wandering the file system would find devices to block on, not bugs in the reader.
    if (manifest.find("..") != std::string::npos || cacti_fuzz::hangsOpenCVParser(manifest))
        return -1;
    {
        std::ofstream out(folder + "/scene.yml", std::ios::binary | std::ios::trunc);
        out.write(manifest.data(), (std::streamsize)manifest.size());
        if (!out)
            std::abort();
    }
    Scene s;
    try {
        s = Scene::load(folder);
    } catch (const cv::Exception&) {
        return 0;
    }
    // What loads must be a consistent scene.
    const int T = s.framesPerMeasurement();
    if (s.empty() || T < 1 || s.size().area() < 1 || !(s.peak > 0))
        std::abort();
    for (int k = 0; k < s.measurements(); k++) {
        if (s.measurement(k).size() != s.size() || s.maskOf(k).frames() != T ||
            s.maskOf(k).size() != s.size())
            std::abort();
        if (s.hasGroundTruth() && (int)s.groundTruth(k).size() != T)
            std::abort();
    }
    return 0;
}
