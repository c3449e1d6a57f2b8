// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Mask files: FileStorage text through Mask::read(), the path Mask::load() and every reader that
// embeds a mask (calibrations) take. A mask that reads must also be usable and write back to the
// same mask, since a reader that accepts what the rest of the module cannot handle only moves the
// crash elsewhere.

#include <cstdlib>

#include <opencv2/cacti/mask.hpp>

#include "fuzz_common.hpp"

using namespace cv;
using namespace cv::cacti;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::string text;
    if (!cacti_fuzz::readerInput(data, size, text))
        return -1;
    FileStorage fs;
    if (!cacti_fuzz::openInMemory(text, fs))
        return 0;
    Mask mask;
    try {
        // The free read() as a class member of another type would call it: empty node, default.
        read(fs["cacti_mask"], mask, Mask());
        if (mask.empty())
            return 0;
        const Size s = mask.size();
        if (s.width < 1 || s.height < 1 || mask.frames() < 1)
            std::abort();  // read() accepted a mask with no pixels
        std::vector<Mat> patterns;
        mask.patterns(patterns);
        for (const Mat& p : patterns)
            if (p.size() != s || p.type() != CV_32FC1)
                std::abort();
        const double density = mask.density();
        if (!(density >= -1e-6 && density <= 1 + 1e-6))
            std::abort();
    } catch (const cv::Exception&) {
        return 0;
    }

    // What read() accepted, write() must write so that read() gives it back unchanged.
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    write(out, "cacti_mask", mask);
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    Mask again;
    again.read(in["cacti_mask"]);  // an exception here escapes: it is a finding
    if (again.frames() != mask.frames() || again.isShifted() != mask.isShifted() ||
        norm(again.data(), mask.data(), NORM_INF) != 0)
        std::abort();
    return 0;
}
