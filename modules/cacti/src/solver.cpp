// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "iteration_monitor.hpp"

namespace cv {
namespace cacti {

StopCriteria::StopCriteria(int maxIterations_, double tolerance_, double timeBudget_)
    : maxIterations(maxIterations_), tolerance(tolerance_), timeBudget(timeBudget_)
{
}

void StopCriteria::read(const FileNode& node)
{
    if (!node["max_iterations"].empty())
        node["max_iterations"] >> maxIterations;
    if (!node["tolerance"].empty())
        node["tolerance"] >> tolerance;
    if (!node["time_budget"].empty())
        node["time_budget"] >> timeBudget;
}

void StopCriteria::write(FileStorage& fs) const
{
    fs << "max_iterations" << maxIterations;
    fs << "tolerance" << tolerance;
    fs << "time_budget" << timeBudget;
}

void write(FileStorage& fs, const String& name, const StopCriteria& stop)
{
    fs.startWriteStruct(name, FileNode::MAP);
    stop.write(fs);
    fs.endWriteStruct();
}

void read(const FileNode& node, StopCriteria& stop, const StopCriteria& defaultValue)
{
    stop = defaultValue;
    if (!node.empty())
        stop.read(node);
}

namespace detail {

void checkStopCriteria(const StopCriteria& stop)
{
    CV_CheckGE(stop.maxIterations, 0, "StopCriteria::maxIterations must be >= 0 (0 = no limit)");
    CV_Check(stop.tolerance, stop.tolerance >= 0 && std::isfinite(stop.tolerance),
             "StopCriteria::tolerance must be finite and >= 0 (0 = off)");
    CV_Check(stop.timeBudget, stop.timeBudget >= 0 && std::isfinite(stop.timeBudget),
             "StopCriteria::timeBudget must be finite and >= 0 seconds (0 = none)");
    if (stop.maxIterations == 0 && stop.timeBudget == 0)
        CV_Error(Error::StsBadArg,
                 "StopCriteria: zero iterations with no time budget would never stop; set maxIterations "
                 "or timeBudget");
}

IterationMonitor::IterationMonitor(const StopCriteria& stop, const IterationCallback& callback,
                                   const std::vector<Mat>& groundTruth, double peak)
    : stop_(stop), callback_(callback), groundTruth_(groundTruth), peak_(peak), outputScale_(1.0),
      start_(getTickCount()), excluded_(0), iteration_(0), residual_(0.0), reason_(STOP_MAX_ITERATIONS)
{
}

double IterationMonitor::elapsed() const
{
    return (double)(getTickCount() - start_ - excluded_) / getTickFrequency();
}

bool IterationMonitor::next(double residual, double change, const Volume& estimate)
{
    iteration_++;
    residual_ = residual;
    const double seconds = elapsed();
    if (callback_) {
        const int64 pause = getTickCount();
        IterationInfo info;
        info.iteration = iteration_;
        info.elapsedSeconds = seconds;
        info.residual = residual;
        info.change = change;
        info.psnr = std::numeric_limits<double>::quiet_NaN();
        if (!groundTruth_.empty()) {
            std::vector<Mat> frames(estimate.frames);
            for (int t = 0; t < estimate.frames; t++)
                frames[t] = outputScale_ == 1.0 ? estimate.frame(t) : Mat(estimate.frame(t) * outputScale_);
            info.psnr = videoPSNR(groundTruth_, frames, peak_);
        }
        const bool goOn = callback_(info);
        excluded_ += getTickCount() - pause;
        if (!goOn) {
            reason_ = STOP_CALLBACK;
            return false;
        }
    }
    if (stop_.maxIterations > 0 && iteration_ >= stop_.maxIterations) {
        reason_ = STOP_MAX_ITERATIONS;
        return false;
    }
    if (stop_.tolerance > 0 && change < stop_.tolerance) {
        reason_ = STOP_TOLERANCE;
        return false;
    }
    if (stop_.timeBudget > 0 && seconds >= stop_.timeBudget) {
        reason_ = STOP_TIME_BUDGET;
        return false;
    }
    return true;
}

SolveReport IterationMonitor::report() const
{
    SolveReport r;
    r.iterations = iteration_;
    r.seconds = elapsed();
    r.residual = residual_;
    r.stopReason = reason_;
    return r;
}

}  // namespace detail

namespace {

// Every solver Solver::create knows, by its short lower-case name, in the order names() lists them.
struct RegisteredSolver
{
    const char* name;
    Ptr<Solver> (*create)();
};

const RegisteredSolver kSolvers[] = {
    {"cls", [] { return Ptr<Solver>(CLSSolver::create()); }},
    {"gaptv", [] { return Ptr<Solver>(GAPTVSolver::create()); }},
    {"admmtv", [] { return Ptr<Solver>(ADMMTVSolver::create()); }},
    {"fista", [] { return Ptr<Solver>(FISTASolver::create()); }},
    {"omp", [] { return Ptr<Solver>(OMPSolver::create()); }},
    {"pnp-nlm", [] { return detail::createPnPSolver(NLMDenoiser::create(), "pnp-nlm"); }},
    {"pnp-tv", [] { return detail::createPnPSolver(TVDenoiser::create(), "pnp-tv"); }},
};

}  // namespace

Ptr<Solver> Solver::create(const String& name)
{
    for (const RegisteredSolver& s : kSolvers)
        if (name == s.name)
            return s.create();
    String known;
    for (const String& n : names())
        known += (known.empty() ? "" : ", ") + n;
    CV_Error_(Error::StsBadArg, ("unknown solver '%s'; known solvers: %s", name.c_str(), known.c_str()));
}

void setSolverParameters(Solver& solver, const String& keyValues)
{
    // The solver's own write() is the list of keys it reads, so a typo is caught instead of ignored.
    FileStorage current(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver.write(current);
    FileStorage known(current.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    std::vector<String> keys;
    for (const String& k : known.root().keys())
        if (k != "format" && k != "name")  // what Algorithm::write adds about the file, not parameters
            keys.push_back(k);
    std::string yaml = "%YAML:1.0\n---\n";
    size_t start = 0;
    while (start < keyValues.size()) {
        const size_t end = std::min(keyValues.find(',', start), keyValues.size());
        const std::string pair = keyValues.substr(start, end - start);
        start = end + 1;
        const size_t eq = pair.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == pair.size())
            CV_Error_(Error::StsBadArg, ("solver parameters: '%s' is not key=value", pair.c_str()));
        const std::string key = pair.substr(0, eq);
        if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
            String list;
            for (const String& k : keys)
                list += (list.empty() ? "" : ", ") + k;
            CV_Error_(Error::StsBadArg, ("solver %s has no parameter '%s'; it has %s", solver.getName().c_str(),
                                         key.c_str(), list.c_str()));
        }
        yaml += key + ": " + pair.substr(eq + 1) + "\n";
    }
    FileStorage fs(yaml, FileStorage::READ | FileStorage::MEMORY);
    solver.read(fs.root());
}

std::vector<String> Solver::names()
{
    std::vector<String> out;
    for (const RegisteredSolver& s : kSolvers)
        out.push_back(s.name);
    return out;
}

}  // namespace cacti
}  // namespace cv
