// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the stop criteria, time budget, callback and ground-truth PSNR that every iterative
// solver shares, so that each solver's loop only does its own arithmetic.

#ifndef OPENCV_CACTI_ITERATION_MONITOR_HPP
#define OPENCV_CACTI_ITERATION_MONITOR_HPP

#include "prepared_input.hpp"
#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

void checkStopCriteria(const StopCriteria& stop);

//! A plug-and-play GAP solver with @p denoiser, reporting @p name (pnp.cpp).
Ptr<Solver> createPnPSolver(const Ptr<Denoiser>& denoiser, const String& name);

class IterationMonitor
{
public:
    /* Starts the clock. @p groundTruth may be empty, or must hold T frames of the solve's size.
       The time spent on ground-truth PSNR and in the callback is not counted as solver time, so
       accuracy-against-time curves show the solver alone. */
    IterationMonitor(const StopCriteria& stop, const IterationCallback& callback,
                     const std::vector<Mat>& groundTruth, double peak);

    //! After an iteration: reports it, and returns false when the solve must stop.
    bool next(double residual, double change, const Volume& estimate);
    /* Whether next() may need the coming iteration's residual and change: always for the
       callback or the tolerance; otherwise only for the report, so only when the coming iteration
       is likely the last (the iteration limit, or a time budget that an iteration as long as the
       last one would cross). Where this says no, a solver may give next() 0 for both and, should
       next() say stop after all, the residual alone (setLastResidual()). */
    bool wantsProgressOfNext() const;
    /* Whether next() may need the coming iteration's residual: for the callback, or for the
       report where the coming iteration is likely the last. A tolerance compares the change
       alone. Where this says no, the same holds as for wantsProgressOfNext(). */
    bool wantsResidualOfNext() const;
    /* Whether the coming iteration is likely the last: the iteration limit, or a time budget that
       an iteration as long as the last one would cross. A tolerance or the callback may still stop
       earlier. */
    bool nextIsLikelyLast() const;
    //! Whether the coming iteration is the last that the iteration limit allows.
    bool nextIsLastByLimit() const;
    //! The last iteration's residual, for the report, where next() was given 0.
    void setLastResidual(double residual) { residual_ = residual; }
    //! The solver works on data divided by @p scale; the ground-truth PSNR must see it restored.
    void setOutputScale(double scale) { outputScale_ = scale; }
    //! Ends the solve early because the solver found an exact solution.
    void converged() { reason_ = STOP_CONVERGED; }
    //! How many coded pixels were left out as hot (see excludeHotPixels()), for the report.
    void setHotPixels(int count) { hotPixels_ = count; }
    SolveReport report() const;
    double elapsed() const;

private:
    StopCriteria stop_;
    const IterationCallback& callback_;
    const std::vector<Mat>& groundTruth_;
    double peak_;
    double outputScale_;
    int64 start_;
    int64 excluded_;
    int iteration_;
    double residual_;
    double lastEnd_ = 0, lastDuration_ = 0;  // seconds, as elapsed() counts them
    int reason_;
    int hotPixels_ = 0;
};

/* Holds what every Solver implementation shares: the callback, the ground truth and the last
   report. Interface is the solver's public class. */
template <class Interface> class SolverCommon : public Interface
{
public:
    void setIterationCallback(const IterationCallback& callback) CV_OVERRIDE { callback_ = callback; }

    void setGroundTruth(InputArrayOfArrays frames, double peak) CV_OVERRIDE
    {
        groundTruth_.clear();
        if (frames.empty())
            return;
        CV_Check(peak, peak > 0 && std::isfinite(peak), "the ground truth's peak must be positive");
        for (size_t i = 0; i < frames.total(); i++) {
            Mat f;
            frames.getMat((int)i).convertTo(f, CV_32F);
            groundTruth_.push_back(f);
        }
        peak_ = peak;
    }

    SolveReport getLastReport() const CV_OVERRIDE { return report_; }

protected:
    //! The ground truth if it fits this solve, else nothing.
    const std::vector<Mat>& groundTruthFor(const Mask& mask) const
    {
        static const std::vector<Mat> none;
        if ((int)groundTruth_.size() != mask.frames() || groundTruth_[0].size() != mask.size() ||
            groundTruth_[0].channels() != 1)
            return none;
        return groundTruth_;
    }

    IterationCallback callback_;
    std::vector<Mat> groundTruth_;
    double peak_ = 255.0;
    SolveReport report_ = SolveReport();
};

/* The parameter plumbing of a solver whose public class has a nested Params (with a `stop` member,
   read() and write()) and getParams/setParams: @p Check validates a whole Params and throws. */
template <class Interface, void (*Check)(const typename Interface::Params&)>
class ParametrizedSolver : public SolverCommon<Interface>
{
public:
    using Params = typename Interface::Params;

    StopCriteria getStopCriteria() const CV_OVERRIDE { return params_.stop; }
    void setStopCriteria(const StopCriteria& c) CV_OVERRIDE
    {
        checkStopCriteria(c);
        params_.stop = c;
    }
    Params getParams() const CV_OVERRIDE { return params_; }
    void setParams(const Params& p) CV_OVERRIDE
    {
        Check(p);
        params_ = p;
    }
    void write(FileStorage& fs) const CV_OVERRIDE
    {
        this->writeFormat(fs);
        fs << "name" << this->getDefaultName();
        params_.write(fs);
    }
    void read(const FileNode& fn) CV_OVERRIDE
    {
        Params p = params_;
        p.read(fn);
        setParams(p);
    }

protected:
    /* What every reconstruct() does around the solver's own work, so that each solver file holds
       only its own arithmetic:
       - validates the input;
       - sums the mask, unless it is the mask of the last solve (maskSums(), MaskMemo);
       - leaves hot pixels out (excludeHotPixels());
       - answers a mask that codes nothing in time with the exact temporal mean, without iterating;
       - divides y by its largest magnitude and multiplies the estimate back, so that float32
         neither overflows nor underflows in squared norms whatever the data's units (every solver
         is linear or 1-homogeneous in y);
       - calls body(F(), y, mask, monitor, x), F being float, or double for a CV_64F reference,
         where the body fills the Volume x;
       - keeps the report and hands the frames out.
       @p stop replaces the solver's stop criteria where given. */
    template <typename Body>
    void solveChecked(InputArray coded, const Mask& mask, OutputArrayOfArrays frames, const Body& body,
                      const StopCriteria* stop = nullptr)
    {
        const Mat input = coded.getMat();
        const double largest = checkCoded(input, mask);
        IterationMonitor monitor(stop ? *stop : params_.stop, this->callback_, this->groundTruthFor(mask),
                                 this->peak_);
        if (!memo_.holds(mask)) {
            keptSums_ = detail::maskSums(mask);
            keptSums_.id = ++maskGeneration_;
        }
        Mat y;
        Mask used;
        const int hot = excludeHotPixels(input, mask, keptSums_.open, y, used, stillScratch_);
        monitor.setHotPixels(hot);
        if (hot > 0)
            withoutHotSums_ = detail::maskSums(used);
        sums_ = hot > 0 ? &withoutHotSums_ : &keptSums_;
        Volume& x = estimate_;
        double outputScale = 1.0;
        if (codesNoTime(used)) {
            x.create(used.frames(), used.size(), y.depth());
            stillSceneEstimate(y, sums_->open, x);
            monitor.converged();
        } else {
            // A hot pixel left out may have been the largest value.
            const double scale = hot > 0 ? norm(y, NORM_INF) : largest;
            monitor.setOutputScale(scale > 0 ? scale : 1.0);
            Mat unit = y;
            if (scale > 0) {
                y.convertTo(unit_, -1, 1.0 / scale);
                unit = unit_;
            }
            if (y.depth() == CV_64F)
                body(double(), unit, used, monitor, x);
            else
                body(float(), unit, used, monitor, x);
            if (scale > 0)
                outputScale = scale;
        }
        sums_ = nullptr;
        this->report_ = monitor.report();
        fromVolume(x, frames, outputScale);
    }

    //! The sums of the mask that the solve in progress uses (hot pixels left out), for its body.
    const MaskSums& maskSums() const
    {
        CV_Assert(sums_);
        return *sums_;
    }

    Params params_;
    /* The estimate, kept between solves: at 1080p a fresh one is 83 MB to page-fault in for every
       coded image. Nothing outside a solve sees it; the frames handed out are copies. */
    Volume estimate_;

private:
    // The last mask solved with, and its sums: a camera's coded images share one mask.
    MaskMemo memo_;
    MaskSums keptSums_;
    MaskSums withoutHotSums_;  // this solve's, when it left hot pixels out (id 0: not kept)
    uint64 maskGeneration_ = 0;
    const MaskSums* sums_ = nullptr;
    /* The coded image in units of its largest value and the hot-pixel screen's scratch, kept so that
       a solve allocates nothing at the size of an image: a fresh buffer is page-faulted in every time,
       which at 256×256 cost about as much as the work done in it. */
    Mat unit_, stillScratch_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
