// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Calibration files: FileStorage text through MaskCalibration::read(), the path of
// MaskCalibration::load(). A calibration that reads must write back to one that reads the same.

#include <cstdlib>

#include <opencv2/cacti/calibration_file.hpp>

#include "fuzz_common.hpp"

using namespace cv;
using namespace cv::cacti;

namespace {

String written(const MaskCalibration& c)
{
    return cacti_fuzz::writtenYaml([&](FileStorage& out) {
        out << "cacti_calibration" << "{";
        c.write(out);
        out << "}";
    });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::string text;
    if (!cacti_fuzz::readerInput(data, size, text))
        return -1;
    FileStorage fs;
    if (!cacti_fuzz::openInMemory(text, fs))
        return 0;
    MaskCalibration c;
    try {
        c.read(fs["cacti_calibration"]);
        // With measured masks this is a check of T and size, not a projection.
        if (!c.measured.empty()) {
            const Mask m = c.sensingMasks();
            if (m.size() != c.sensorSize || m.frames() != c.frames)
                std::abort();
        }
    } catch (const cv::Exception&) {
        return 0;
    }

    const String first = written(c);
    FileStorage in(first, FileStorage::READ | FileStorage::MEMORY);
    MaskCalibration again;
    again.read(in["cacti_calibration"]);  // an exception here escapes: it is a finding
    if (written(again) != first)
        std::abort();
    return 0;
}
