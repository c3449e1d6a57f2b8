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
        detail::Volume& next = workspace_.next;
        x.create(T, mask.size(), depth);
        const double largest = detail::stillSceneEstimate(y, sums.open, x);
        const double weight = params_.tvWeight * detail::intensityScale(largest);
        const bool momentum = params_.momentum > 0;
        detail::Volume& previous = workspace_.previous;  // z_{k-1}, for the extrapolation
        if (momentum) {
            const uchar* kept = previous.data.data;
            previous.create(T, mask.size(), depth);
            /* Touched now if new, so that its pages are faulted in by this solve, which has just
               allocated anyway, rather than by the next one, which may be under a time budget. */
            if (previous.data.data != kept)
                previous.setTo(0);
        }
        for (int iteration = 0;; iteration++) {
            /* The progress is taken in the fused pass, from each row while it is in cache, but it
               still costs a tenth of an iteration: where only the report needs it, it is taken in
               the iteration likely to be the last, or else once after it. */
            const bool measure = monitor.wantsProgressOfNext();
            /* Each TV step starts its dual from zero, as in the reference GAP-TV. A few dual steps
               from zero are a milder, edge-keeping smoothing than the converged ROF a warm start
               tends to: on drop40, warm starts lost about 1 dB at any weight. */
            const Vec2d p = gap.projectAndDenoise(x, next, params_.accelerated, weight, params_.temporalWeight,
                                                  params_.tvIterations, workspace_.tv.get<F>(),
                                                  momentum && iteration > 0 ? &previous : nullptr,
                                                  params_.momentum, measure);
            if (momentum)
                std::swap(previous.data, x.data);
            std::swap(x.data, next.data);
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
