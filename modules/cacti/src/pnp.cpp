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

PnPGAPSolver::Params::Params()
    : denoiser(NLMDenoiser::create()), tvIterations(15), sigmaStart(0.05), sigmaEnd(0.01), sigmaDecay(0.7),
      accelerated(true), stop(20, 0.0, 0.0)
{
}

namespace {

void checkParams(const PnPGAPSolver::Params& p)
{
    CV_Check(p.denoiser.empty(), !p.denoiser.empty(), "PnP-GAP needs a denoiser");
    CV_CheckGE(p.tvIterations, 0, "PnP-GAP tvIterations must be >= 0 (key tv_iterations)");
    detail::checkSigmaSchedule(p.sigmaStart, p.sigmaEnd, p.sigmaDecay, "PnP-GAP");
    detail::checkStopCriteria(p.stop);
}

}  // namespace

void PnPGAPSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver pnp-nlm, pnp-tv or pnp-dnn");
    /* The solver's own keys are read into a copy and checked first, and the denoiser (which reads
       all of its keys or none) last: a rejected file then changes nothing, although the denoiser
       is shared with every copy of these Params. */
    Params next = *this;
    if (!node["tv_iterations"].empty())
        node["tv_iterations"] >> next.tvIterations;
    if (!node["sigma_start"].empty())
        node["sigma_start"] >> next.sigmaStart;
    if (!node["sigma_end"].empty())
        node["sigma_end"] >> next.sigmaEnd;
    if (!node["sigma_decay"].empty())
        node["sigma_decay"] >> next.sigmaDecay;
    if (!node["accelerated"].empty())
        next.accelerated = (int)node["accelerated"] != 0;
    cacti::read(node["stop"], next.stop, next.stop);
    checkParams(next);
    if (!node["denoiser"].empty())
        denoiser->read(node["denoiser"]);
    *this = next;
}

void PnPGAPSolver::Params::write(FileStorage& fs) const
{
    fs << "tv_iterations" << tvIterations;
    fs << "sigma_start" << sigmaStart << "sigma_end" << sigmaEnd << "sigma_decay" << sigmaDecay;
    fs << "accelerated" << (int)accelerated;
    fs << "stop" << stop;
    // The denoiser's own keys, e.g. denoiser.h_per_sigma for NLMDenoiser.
    if (!denoiser.empty()) {
        fs.startWriteStruct("denoiser", FileNode::MAP);
        denoiser->write(fs);
        fs.endWriteStruct();
    }
}

namespace {

/* The warm-up iterations' TV: plain accelerated GAP-TV, 3 dual steps from zero at weight 0.3 of
   the intensity scale, time weighted 0.5, without GAP-TV's momentum. The σ schedule that follows
   was tuned after exactly this start, so it keeps these rather than GAP-TV's defaults, which are
   set for the fastest rise of GAP-TV on its own. */
const double kWarmUpTVWeight = 0.3, kWarmUpTemporalWeight = 0.5;
const int kWarmUpTVSteps = 3;

class PnPGAPSolverImpl CV_FINAL : public detail::ParametrizedSolver<PnPGAPSolver, checkParams>
{
public:
    PnPGAPSolverImpl(const Params& p, const String& name) : name_(name) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        const String missing = getMissingKey();
        if (!missing.empty())
            CV_Error_(Error::StsError, ("solver %s needs %s to be set first (setSolverParameters, --params, cactidec parameters=)",
                                        name_.c_str(), missing.c_str()));
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         detail::Volume& x) { run<decltype(precision)>(y, used, monitor, x); });
    }

    String getName() const CV_OVERRIDE { return name_; }
    String getMissingKey() const CV_OVERRIDE
    {
        const String key = params_.denoiser->getMissingKey();
        return key.empty() ? key : "denoiser." + key;
    }
    /* The prior's strength per unit of σ is the Denoiser's (denoiser.weight_per_sigma for
       TVDenoiser, denoiser.h_per_sigma for NLMDenoiser, none for a network), and the solver's own
       keys are the σ schedule, none of them the weight on its own. */
    String getWeightKey() const CV_OVERRIDE { return String(); }
    String getDefaultName() const CV_OVERRIDE { return "cacti_PnPGAPSolver"; }

private:
    template <typename F>
    void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, detail::Volume& x)
    {
        const int T = mask.frames(), depth = y.depth();
        const detail::MaskSums& sums = maskSums();
        detail::MeasurementProjection<F> gap(y, mask, sums.squares, kept_.projection);
        detail::Volume& projected = kept_.projected;
        projected.create(T, mask.size(), depth);
        x.create(T, mask.size(), depth);
        const double scale = detail::intensityScale(detail::stillSceneEstimate(y, sums.open, x));
        gap.progress(x);
        /* The first iterations are GAP-TV's: TV removes the mask's imprint, which a patch-based
           denoiser would otherwise keep as texture. */
        std::vector<Mat> in(T), out(T);  // sized, so that denoisers may also assign() to it
        double sigma = params_.sigmaStart;
        for (int iteration = 0;; iteration++) {
            gap.project(x, projected, params_.accelerated);
            if (iteration < params_.tvIterations) {
                detail::denoiseTV(projected, x, kWarmUpTVWeight * scale, kWarmUpTemporalWeight,
                                  kWarmUpTVSteps);
                const Vec2d p = gap.progress(x);
                if (!monitor.next(p[0], p[1], x))
                    return;
                continue;
            }
            for (int t = 0; t < T; t++)
                in[t] = projected.frame(t);
            params_.denoiser->denoise(in, out, scale * std::max(sigma, params_.sigmaEnd));
            CV_CheckEQ((int)out.size(), T, "the denoiser must return as many frames as it was given");
            for (int t = 0; t < T; t++) {
                CV_CheckEQ(out[t].size(), mask.size(), "the denoiser must keep the frame size");
                out[t].convertTo(x.frame(t), depth);
            }
            sigma *= params_.sigmaDecay;
            const Vec2d p = gap.progress(x);
            if (!monitor.next(p[0], p[1], x))
                return;
        }
    }

    String name_;
    // Kept between solves so that no image or volume is page-faulted in again for each coded image.
    struct Workspace
    {
        detail::Volume projected;
        detail::ProjectionBuffers projection;
    } kept_;
};

}  // namespace

Ptr<PnPGAPSolver> PnPGAPSolver::create(const PnPGAPSolver::Params& parameters)
{
    return makePtr<PnPGAPSolverImpl>(parameters, "pnp");
}

namespace detail {

Ptr<Solver> createPnPSolver(const Ptr<Denoiser>& denoiser, const String& name)
{
    PnPGAPSolver::Params p;
    p.denoiser = denoiser;
    return makePtr<PnPGAPSolverImpl>(p, name);
}

}  // namespace detail

}  // namespace cacti
}  // namespace cv
