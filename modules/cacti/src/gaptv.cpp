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
    : tvWeight(1.0), tvIterations(1), temporalWeight(0.5), accelerated(true), momentum(0.8),
      stop(15, 0.0, 0.0)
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
    if (!node["momentum"].empty())
        node["momentum"] >> momentum;
    cacti::read(node["stop"], stop, stop);
}

void GAPTVSolver::Params::write(FileStorage& fs) const
{
    fs << "tv_weight" << tvWeight << "tv_iterations" << tvIterations;
    fs << "temporal_weight" << temporalWeight << "accelerated" << (int)accelerated << "momentum" << momentum;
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
    CV_Check(p.momentum, p.momentum >= 0 && p.momentum < 1,
             "GAP-TV momentum must be in [0, 1) (key momentum)");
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
        detail::MeasurementProjection<F> gap(y, mask, sums.squares, workspace_.projection);
        x.create(T, mask.size(), depth);
        const double largest = detail::stillSceneEstimate(y, sums.open, x);
        detail::GAPTVIterations<F> iterations(params_, detail::intensityScale(largest), gap, x, workspace_.next,
                                              workspace_.previous, workspace_.tv.get<F>());
        for (;;) {
            /* The progress is taken in the fused pass, from each row while it is in cache, but it
               still costs a tenth of an iteration: where only the report needs it, it is taken in
               the iteration likely to be the last, or else once after it. */
            const bool measure = monitor.wantsProgressOfNext();
            const Vec2d p = iterations.step(x, measure);
            if (!monitor.next(p[0], p[1], x)) {
                if (!measure)
                    monitor.setLastResidual(gap.residual(x));
                return;
            }
        }
    }

    /* Kept between solves, so that at 1080p the second estimate (83 MB) and the TV stripes' arrays
       are not page-faulted in again for every coded image. */
    struct Workspace
    {
        detail::Volume next, previous;
        detail::ProjectionBuffers projection;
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
