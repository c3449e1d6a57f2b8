// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Simulation descriptions: text through Simulation::parse(), which is Simulation::load() without
// the file (it also adds the YAML header that hand-written descriptions leave out), and so
// Simulation::read(). A description that parses must write back to one that parses the same.
// Nothing is simulated: that renders frames and masks of whatever size the text asks for.

#include <cstdlib>

#include <opencv2/cacti/simulation.hpp>

#include "fuzz_common.hpp"

using namespace cv;
using namespace cv::cacti;

namespace {

String written(const Simulation& s)
{
    return cacti_fuzz::writtenYaml([&](FileStorage& out) { s.write(out); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::string text;
    if (!cacti_fuzz::readerInput(data, size, text))
        return -1;
    Simulation s;
    try {
        s = Simulation::parse(text);
    } catch (const cv::Exception&) {
        return 0;
    }
    if (s.framesPerExposure() < 1 || s.exposures() < 1 || !(s.peak() > 0))
        std::abort();
    for (const String& e : s.effects()) {
        const std::vector<String> known = Simulation::effectNames();
        if (std::find(known.begin(), known.end(), e) == known.end())
            std::abort();
    }

    const String first = written(s);
    const Simulation again = Simulation::parse(first);  // an exception here escapes: it is a finding
    if (written(again) != first)
        std::abort();
    return 0;
}
