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
    String getWeightKey() const CV_OVERRIDE { return "tv_weight"; }
    String getDefaultName() const CV_OVERRIDE { return "cacti_ADMMTVSolver"; }

private:
    template <typename F>
    void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, detail::Volume& theta)
    {
        const int T = mask.frames(), depth = y.depth();
        const Size size = mask.size();
        // ρ in units of the mask's gain squared, like diag(ΦΦᵀ): a mask in any unit acts alike.
        const detail::MaskSums& sums = maskSums();
        detail::MeasurementProjection<F> admm(y, mask, sums.squares, kept_.projection,
                                              params_.rho * sums.gain * sums.gain);
        detail::Volume &x = kept_.x, &dual = kept_.dual;
        x.create(T, size, depth);
        dual.create(T, size, depth);
        theta.create(T, size, depth);
        const double largest = detail::stillSceneEstimate(y, sums.open, theta);
        const double weight = params_.tvWeight * detail::intensityScale(largest);
        dual.setTo(0);
        for (int iteration = 0;; iteration++) {
            project<F>(admm, theta, dual, x, iteration > 0);
            // As in GAP-TV: where only the report needs the progress, it is taken once, at the end.
            const bool measure = monitor.wantsProgressOfNext();
            const Vec2d p = denoise<F>(admm, x, dual, theta, weight, measure);
            if (!monitor.next(p[0], p[1], theta)) {
                if (!measure)
                    monitor.setLastResidual(admm.residual(theta));
                return;
            }
        }
    }

    /* b ← b − (x − θ), the last iteration's dual update (none before the first), then
       x = v + Φᵀ((y − Φv) ⊘ (ΣM² + ρ)) with v = θ + b: one pass over θ, b and x. */
    template <typename F>
    void project(const detail::MeasurementProjection<F>& admm, const detail::Volume& theta, detail::Volume& dual,
                 detail::Volume& x, bool updateDual)
    {
        const int T = theta.frames, W = theta.size.width;
        detail::forEachStripe(theta.size.height, [&](int, const Range& rows) {
            std::vector<F> v((size_t)T * W), step(W);
            for (int r = rows.start; r < rows.end; r++) {
                for (int t = 0; t < T; t++) {
                    const F* th = theta.row<F>(t, r);
                    const F* xr = x.row<F>(t, r);
                    F* b = dual.row<F>(t, r);
                    F* vr = v.data() + (size_t)t * W;
                    for (int c = 0; c < W; c++) {
                        if (updateDual)
                            b[c] += th[c] - xr[c];
                        vr[c] = th[c] + b[c];
                    }
                }
                admm.projectRow(
                    r, [&](int t) { return (const F*)v.data() + (size_t)t * W; },
                    [&](int t) { return x.row<F>(t, r); }, nullptr, nullptr, step.data());
            }
        });
    }

    /* θ = denoiseTV(x − b) in place, x − b made row by row in the TV sweep's input ring, and the
       progress of θ against its last value taken from each row before it is overwritten; without
       @p measure the progress is not taken, and is returned as 0. */
    template <typename F>
    Vec2d denoise(const detail::MeasurementProjection<F>& admm, const detail::Volume& x, const detail::Volume& dual,
                  detail::Volume& theta, double weight, bool measure)
    {
        return params_.temporalWeight > 0 ? denoiseT<F, true>(admm, x, dual, theta, weight, measure)
                                          : denoiseT<F, false>(admm, x, dual, theta, weight, measure);
    }

    template <typename F, bool Temporal>
    Vec2d denoiseT(const detail::MeasurementProjection<F>& admm, const detail::Volume& x, const detail::Volume& dual,
                   detail::Volume& theta, double weight, bool measure)
    {
        const int T = theta.frames, H = theta.size.height;
        const size_t block = (size_t)T * theta.size.width;
        detail::TVWorkspaces<F>& work = kept_.tv.get<F>();
        std::vector<Vec3d> partial(H);  // one per row, added in row order: the same for any split
        detail::sweepTV<F, Temporal>(
            T, theta.size, params_.tvIterations, (F)weight, (F)params_.temporalWeight, work,
            [&](int, const Range&, int r, F* out) {
                const F* xr = x.row<F>(0, r);
                const F* b = dual.row<F>(0, r);
                for (size_t i = 0; i < block; i++)
                    out[i] = xr[i] - b[i];
            },
            [&](int w, int, int t) { return work[w].output.data() + (size_t)t * theta.size.width; },
            [&](int w, int r) {
                const F* row = work[w].output.data();
                if (measure)
                    partial[r] = admm.rowProgress(r, row, theta, work[w].scratch.data());
                std::copy(row, row + block, theta.row<F>(0, r));
            });
        if (!measure)
            return Vec2d();
        Vec3d total;
        for (const Vec3d& p : partial)
            total += p;
        return admm.progressOf(total);
    }

    // The volumes, images and TV rings of a solve, kept between solves so that none is page-faulted in again.
    struct Workspace
    {
        detail::Volume x, dual;
        detail::ProjectionBuffers projection;
        detail::PerPrecision<detail::TVWorkspaces> tv;
    } kept_;
};

}  // namespace

Ptr<ADMMTVSolver> ADMMTVSolver::create(const ADMMTVSolver::Params& parameters)
{
    return makePtr<ADMMTVSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
