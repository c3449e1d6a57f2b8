// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_ADMMTV_HPP
#define OPENCV_CACTI_ADMMTV_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief ADMM with total variation.

Splits \f$\min_x \tfrac12\|y - \Phi x\|^2 + w\,\mathrm{TV}(\theta)\f$ s.t. \f$x = \theta\f$ with the
scaled dual b. Each iteration is an exact x-update, which is cheap because ΦΦᵀ is diagonal,
\f$x = v + \Phi^T((y - \Phi v) \oslash (\mathrm{diag}(\Phi\Phi^T) + \rho))\f$ with \f$v = \theta + b\f$,
then a TV step \f$\theta = \mathrm{TV}_w(x - b)\f$ and the dual update \f$b \leftarrow b - (x -
\theta)\f$. The estimate returned is θ.
*/
class CV_EXPORTS_W ADMMTVSolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        //! TV weight relative to the intensity scale (the largest value of y / Σ_t M_t); > 0.
        CV_PROP_RW double tvWeight;
        //! TV dual steps per iteration (≥ 1).
        CV_PROP_RW int tvIterations;
        //! Weight of the time axis in the TV; 0 is per-frame 2-D TV.
        CV_PROP_RW double temporalWeight;
        /** ADMM penalty ρ > 0, relative to the mask's gain squared (gain = ΣM² / ΣM, 1 for a
        binary mask), so that a mask in any unit acts alike. */
        CV_PROP_RW double rho;
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<ADMMTVSolver> create(const ADMMTVSolver::Params& parameters = ADMMTVSolver::Params());
    CV_WRAP virtual ADMMTVSolver::Params getParams() const = 0;
    CV_WRAP virtual void setParams(const ADMMTVSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
