// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_DESCI_HPP
#define OPENCV_CACTI_DESCI_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Rank minimisation over groups of similar space-time patches (DeSCI: GAP with weighted
nuclear-norm minimisation), the slowest and most accurate solver.

The solve starts from Params::tvIterations iterations of GAP-TV at GAPTVSolver's default
parameters, which are its set-up, not its iterations. Each iteration takes GAP's projection onto
the measurements and then denoises the estimate patch group by patch group:

- the reference patches (Params::patchSize² pixels of one frame) lie on a grid of step
  Params::patchStep in every frame;
- each is grouped with the Params::groupSize patches most like it (least squared difference) within
  Params::searchRadius pixels, in any of the T frames; the groups are matched again every
  Params::matchPeriod iterations and reused in between;
- each group, less its mean patch, is shrunk to low rank by the closed-form weighted nuclear-norm
  estimate: a singular value s becomes (s + √(s² − 4C))/2 where s² > 4C, else 0, with
  C = 2√2 · √groupSize · σ²;
- every pixel becomes the mean of the estimates of the patches that cover it.

σ follows a schedule relative to the intensity scale s₀ (the largest value of y / Σ_t M_t):
\f$\sigma_k = s_0 \cdot \max(\sigma_{end}, \sigma_{start} \cdot d^k)\f$ at iteration k (from 0),
d = Params::sigmaDecay. Each iteration costs one eigendecomposition of a
patchSize²×patchSize² matrix per reference patch; see doc/solver_desci.md for what it costs and
gives. Solver::create knows it as `desci`.
*/
class CV_EXPORTS_W DeSCISolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        //! Iterations of GAP-TV (at GAPTVSolver's defaults) that make the start (≥ 0).
        CV_PROP_RW int tvIterations;
        //! Side of a patch in pixels, in [2, 16].
        CV_PROP_RW int patchSize;
        //! Patches in a group, the reference patch included, in [2, 512].
        CV_PROP_RW int groupSize;
        //! Step in pixels of the grid of reference patches, in [1, patchSize].
        CV_PROP_RW int patchStep;
        //! How far, in pixels along each axis, a group's patches may lie from its reference (≥ 1).
        CV_PROP_RW int searchRadius;
        //! Iterations between two matchings of the groups (≥ 1).
        CV_PROP_RW int matchPeriod;
        //! σ of the first iteration, relative to the intensity scale (> 0).
        CV_PROP_RW double sigmaStart;
        //! The smallest σ, relative to the intensity scale (0 < sigmaEnd ≤ sigmaStart).
        CV_PROP_RW double sigmaEnd;
        //! Factor by which σ shrinks per iteration (0 < d ≤ 1).
        CV_PROP_RW double sigmaDecay;
        //! Accumulate the residual in the projection (accelerated GAP).
        CV_PROP_RW bool accelerated;
        //! Counts denoising iterations; the GAP-TV start is not one.
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<DeSCISolver> create(const DeSCISolver::Params& parameters = DeSCISolver::Params());
    CV_WRAP virtual DeSCISolver::Params getParams() const = 0;
    //! Validates and sets all parameters; throws cv::Exception naming the bad one.
    CV_WRAP virtual void setParams(const DeSCISolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
