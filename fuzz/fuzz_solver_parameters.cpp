// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// setSolverParameters() over every solver: the first byte picks the solver from Solver::names(),
// the rest is the "key=value,..." text. Parameters that are accepted must be the solver's: its
// write() must then read back into a fresh solver of the same name.

#include <cstdlib>

#include <opencv2/cacti/solver.hpp>

#include "fuzz_common.hpp"

using namespace cv;
using namespace cv::cacti;

namespace {

String written(const Solver& solver)
{
    return cacti_fuzz::writtenYaml([&](FileStorage& out) { solver.write(out); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size < 1 || size > 4096)
        return -1;
    static const std::vector<String> names = Solver::names();
    const String& name = names[data[0] % names.size()];
    // A fresh solver each time, so that one input's settings cannot change how the next one runs.
    const Ptr<Solver> solver = Solver::create(name);
    const String before = written(*solver);
    try {
        setSolverParameters(*solver, cacti_fuzz::text(data + 1, size - 1));
    } catch (const cv::Exception&) {
        // The documented promise: on an exception the parameters are as they were.
        if (written(*solver) != before)
            std::abort();
        return 0;
    }
    if (solver->getName() != name)
        std::abort();
    const String after = written(*solver);
    const Ptr<Solver> again = Solver::create(name);
    FileStorage in(after, FileStorage::READ | FileStorage::MEMORY);
    again->read(in.root());  // an exception here escapes: it is a finding
    if (written(*again) != after)
        std::abort();
    return 0;
}
