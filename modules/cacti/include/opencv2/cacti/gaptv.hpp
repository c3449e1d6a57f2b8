// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_GAPTV_HPP
#define OPENCV_CACTI_GAPTV_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Generalized alternating projection with total variation (GAP-TV) @cite Yuan2016.

Each iteration projects the estimate onto the measurements, \f$x \leftarrow x + \Phi^T((y_{acc} -
\Phi x) \oslash \mathrm{diag}(\Phi\Phi^T))\f$, where the accelerated variant accumulates the
residual, \f$y_{acc} \leftarrow y_{acc} + (y - \Phi x)\f$, and then denoises it with a few dual
steps of TV (per-frame 2-D, or 3-D with Params::temporalWeight > 0), each time from a zero dual.
With Params::momentum \f$\beta > 0\f$ the projection starts from the estimate carried on along
its last step, \f$z_k + \beta (z_k - z_{k-1})\f$, rather than from \f$z_k\f$ itself (Nesterov's
extrapolation, as in FISTA): the first iterations gain the most, which is what a frame under a
time budget gets. Pixels that are never open are left to the TV step: they get no projection
update, and no division by zero.
*/
class CV_EXPORTS_W GAPTVSolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        /** @brief TV weight relative to the intensity scale, i.e. to the largest value of the
        still-scene estimate y / Σ_t M_t, so that it does not depend on the data's units (> 0). */
        CV_PROP_RW double tvWeight;
        //! TV dual steps per iteration (≥ 1).
        CV_PROP_RW int tvIterations;
        //! Weight of the time axis in the TV; 0 is per-frame 2-D TV.
        CV_PROP_RW double temporalWeight;
        //! Accumulate the residual (accelerated GAP); false is plain GAP.
        CV_PROP_RW bool accelerated;
        //! Extrapolation along the last step, β in [0, 1); 0 projects the estimate itself.
        CV_PROP_RW double momentum;
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<GAPTVSolver> create(const GAPTVSolver::Params& parameters = GAPTVSolver::Params());
    CV_WRAP virtual GAPTVSolver::Params getParams() const = 0;
    CV_WRAP virtual void setParams(const GAPTVSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
