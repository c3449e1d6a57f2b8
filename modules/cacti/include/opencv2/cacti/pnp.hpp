// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_PNP_HPP
#define OPENCV_CACTI_PNP_HPP

#include <opencv2/cacti/denoiser.hpp>
#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Plug-and-play GAP: GAP's projection onto the measurements alternated with any Denoiser.

After Params::tvIterations iterations of GAP-TV, iteration k projects, \f$x \leftarrow x + \Phi^T((y_{acc} - \Phi x) \oslash \mathrm{diag}(\Phi\Phi^T))\f$
(accelerated: \f$y_{acc}\f$ accumulates the residual), then denoises x with noise level
\f$\sigma_k = s \cdot \max(\sigma_{end}, \sigma_{start} \cdot d^k)\f$, where s is the intensity
scale (the largest value of y / Σ_t M_t) and d = Params::sigmaDecay. Solver::create knows it as
`pnp-nlm` (NLMDenoiser), `pnp-tv` (TVDenoiser) and `pnp-dnn` (DnnDenoiser, which needs its network: denoiser.model).
*/
class CV_EXPORTS_W PnPGAPSolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        /** @brief The prior; by default an NLMDenoiser with its default parameters. Its own
        parameters are read and written under the key `denoiser` (in text `denoiser.KEY=value`),
        in the denoiser itself: every copy of these Params shares it. */
        CV_PROP_RW Ptr<Denoiser> denoiser;
        /** @brief Iterations of GAP-TV (TV weight 0.3, 3 dual steps, temporal weight 0.5, no
        momentum) before the denoiser takes over (≥ 0): TV removes the mask's imprint, which a
        patch-based denoiser would keep as texture. */
        CV_PROP_RW int tvIterations;
        //! σ of the first denoiser iteration, relative to the intensity scale (> 0).
        CV_PROP_RW double sigmaStart;
        //! The smallest σ, relative to the intensity scale (0 < sigmaEnd ≤ sigmaStart).
        CV_PROP_RW double sigmaEnd;
        //! Factor by which σ shrinks per iteration (0 < d ≤ 1).
        CV_PROP_RW double sigmaDecay;
        //! Accumulate the residual (accelerated GAP).
        CV_PROP_RW bool accelerated;
        CV_PROP_RW StopCriteria stop;

        /** @brief Reads and writes the schedule, the stop criteria and the denoiser's own keys
        (the denoiser itself is chosen in code). A rejected file changes nothing. */
        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<PnPGAPSolver> create(const PnPGAPSolver::Params& parameters = PnPGAPSolver::Params());
    CV_WRAP virtual PnPGAPSolver::Params getParams() const = 0;
    CV_WRAP virtual void setParams(const PnPGAPSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
