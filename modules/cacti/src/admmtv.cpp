// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "gap.hpp"
#include "iteration_monitor.hpp"
#include "parameters.hpp"
#include "prepared_input.hpp"
#include "tv.hpp"

namespace cv {
namespace cacti {

ADMMTVSolver::Params::Params()
    : tvWeight(0.3), tvIterations(3), temporalWeight(0.5), rho(0.01), stop(15, 0.0, 0.0)
{
}

void ADMMTVSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver admmtv");
    if (!node["tv_weight"].empty())
        node["tv_weight"] >> tvWeight;
    if (!node["tv_iterations"].empty())
        node["tv_iterations"] >> tvIterations;
    if (!node["temporal_weight"].empty())
        node["temporal_weight"] >> temporalWeight;
    if (!node["rho"].empty())
        node["rho"] >> rho;
    cacti::read(node["stop"], stop, stop);
}

void ADMMTVSolver::Params::write(FileStorage& fs) const
{
    fs << "tv_weight" << tvWeight << "tv_iterations" << tvIterations;
    fs << "temporal_weight" << temporalWeight << "rho" << rho;
    fs << "stop" << stop;
}

namespace {

void checkParams(const ADMMTVSolver::Params& p)
{
    CV_Check(p.tvWeight, p.tvWeight > 0 && std::isfinite(p.tvWeight),
             "ADMM-TV tvWeight must be finite and > 0 (key tv_weight)");
    CV_CheckGE(p.tvIterations, 1, "ADMM-TV tvIterations must be at least 1 (key tv_iterations)");
    CV_Check(p.temporalWeight, p.temporalWeight >= 0 && std::isfinite(p.temporalWeight),
             "ADMM-TV temporalWeight must be finite and >= 0 (key temporal_weight)");
    CV_Check(p.rho, p.rho > 0 && std::isfinite(p.rho), "ADMM-TV rho must be finite and > 0");
    detail::checkStopCriteria(p.stop);
}

// out = a + s·b, elementwise over two volumes.
template <typename F>
void addScaled(const detail::Volume& a, F s, const detail::Volume& b, detail::Volume& out)
{
    const int n = a.frames * a.size.width;
    detail::forEachStripe(a.size.height, [&](int, const Range& rows) {
        for (int r = rows.start; r < rows.end; r++) {
            const F* pa = a.data.ptr<F>(r);
            const F* pb = b.data.ptr<F>(r);
            F* po = out.data.ptr<F>(r);
            for (int i = 0; i < n; i++)
                po[i] = pa[i] + s * pb[i];
        }
    });
}

class ADMMTVSolverImpl CV_FINAL : public detail::ParametrizedSolver<ADMMTVSolver, checkParams>
{
public:
    explicit ADMMTVSolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         detail::Volume& theta) { run<decltype(precision)>(y, used, monitor, theta); });
    }

    String getName() const CV_OVERRIDE { return "admmtv"; }
    String getDefaultName() const CV_OVERRIDE { return "cacti_ADMMTVSolver"; }

private:
    template <typename F>
    void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, detail::Volume& theta)
    {
        const int T = mask.frames(), depth = y.depth();
        const Size size = mask.size();
        // ρ in units of the mask's gain squared, like diag(ΦΦᵀ): a mask in any unit acts alike.
        const double gain = detail::maskGain(mask);
        detail::MeasurementProjection<F> admm(y, mask, params_.rho * gain * gain);
        detail::Volume x(T, size, depth), dual(T, size, depth), f(T, size, depth);
        theta.create(T, size, depth);
        detail::stillSceneEstimate(y, detail::MaskRows(mask), theta);
        dual.setTo(0);
        const double weight = params_.tvWeight * admm.intensityScale(theta);
        admm.progress(theta);
        for (;;) {
            addScaled<F>(theta, 1, dual, x);  // v = θ + b
            admm.project(x, x, false);        // x = v + Φᵀ((y − Φv) ⊘ (ΣM² + ρ))
            addScaled<F>(x, -1, dual, f);     // f = x − b
            // As in GAP-TV: a few dual steps from zero smooth less than a converged ROF.
            detail::denoiseTV(f, theta, weight, params_.temporalWeight, params_.tvIterations);
            addScaled<F>(theta, -1, f, dual);  // b ← b − (x − θ) = θ − f
            const Vec2d p = admm.progress(theta);
            if (!monitor.next(p[0], p[1], theta))
                return;
        }
    }
};

}  // namespace

Ptr<ADMMTVSolver> ADMMTVSolver::create(const ADMMTVSolver::Params& parameters)
{
    return makePtr<ADMMTVSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
