// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "gap.hpp"
#include "iteration_monitor.hpp"
#include "parameters.hpp"
#include "tv.hpp"

namespace cv {
namespace cacti {

GAPTVSolver::Params::Params()
    : tvWeight(0.3), tvIterations(3), temporalWeight(0.5), accelerated(true), stop(15, 0.0, 0.0)
{
}

void GAPTVSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver gaptv");
    if (!node["tv_weight"].empty())
        node["tv_weight"] >> tvWeight;
    if (!node["tv_iterations"].empty())
        node["tv_iterations"] >> tvIterations;
    if (!node["temporal_weight"].empty())
        node["temporal_weight"] >> temporalWeight;
    if (!node["accelerated"].empty())
        accelerated = (int)node["accelerated"] != 0;
    cacti::read(node["stop"], stop, stop);
}

void GAPTVSolver::Params::write(FileStorage& fs) const
{
    fs << "tv_weight" << tvWeight << "tv_iterations" << tvIterations;
    fs << "temporal_weight" << temporalWeight << "accelerated" << (int)accelerated;
    fs << "stop" << stop;
}

namespace {

void checkParams(const GAPTVSolver::Params& p)
{
    CV_Check(p.tvWeight, p.tvWeight > 0 && std::isfinite(p.tvWeight),
             "GAP-TV tvWeight must be finite and > 0 (key tv_weight)");
    CV_CheckGE(p.tvIterations, 1, "GAP-TV tvIterations must be at least 1 (key tv_iterations)");
    CV_Check(p.temporalWeight, p.temporalWeight >= 0 && std::isfinite(p.temporalWeight),
             "GAP-TV temporalWeight must be finite and >= 0 (key temporal_weight)");
    detail::checkStopCriteria(p.stop);
}

class GAPTVSolverImpl CV_FINAL : public detail::ParametrizedSolver<GAPTVSolver, checkParams>
{
public:
    explicit GAPTVSolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         detail::Volume& x) { run<decltype(precision)>(y, used, monitor, x); });
    }

    String getName() const CV_OVERRIDE { return "gaptv"; }
    String getWeightKey() const CV_OVERRIDE { return "tv_weight"; }
    String getDefaultName() const CV_OVERRIDE { return "cacti_GAPTVSolver"; }

private:
    template <typename F>
    void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, detail::Volume& x)
    {
        const int T = mask.frames(), depth = y.depth();
        const detail::MaskSums& sums = maskSums();
        detail::MeasurementProjection<F> gap(y, mask, sums.squares);
        detail::Volume& next = workspace_.next;
        x.create(T, mask.size(), depth);
        detail::stillSceneEstimate(y, sums.open, x);
        const double weight = params_.tvWeight * gap.intensityScale(x);
        for (;;) {
            /* Each TV step starts its dual from zero, as in the reference GAP-TV. A few dual steps
               from zero are a milder, edge-keeping smoothing than the converged ROF a warm start
               tends to: on drop40, warm starts lost about 1 dB at any weight. */
            const Vec2d p = gap.projectAndDenoise(x, next, params_.accelerated, weight, params_.temporalWeight,
                                                  params_.tvIterations, workspace_.tv.get<F>());
            std::swap(x.data, next.data);
            if (!monitor.next(p[0], p[1], x))
                return;
        }
    }

    /* Kept between solves, so that at 1080p the second estimate (83 MB) and the TV stripes' arrays
       are not page-faulted in again for every coded image. */
    struct Workspace
    {
        detail::Volume next;
        detail::PerPrecision<detail::TVWorkspaces> tv;
    } workspace_;
};

}  // namespace

Ptr<GAPTVSolver> GAPTVSolver::create(const GAPTVSolver::Params& parameters)
{
    return makePtr<GAPTVSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
