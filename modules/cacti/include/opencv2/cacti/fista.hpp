// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_FISTA_HPP
#define OPENCV_CACTI_FISTA_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief ℓ1-regularised least squares with a DCT sparsity prior, solved by FISTA.

Minimises \f$\frac12\|y - \Phi x\|^2 + \lambda L s \|\Psi x\|_1\f$, where Ψ is an orthonormal
DCT-II (blockwise or over whole frames, optionally also over the T sub-frames of each pixel),
\f$L = \max_{pixels} \sum_t M_t^2\f$ is the largest eigenvalue of ΦᵀΦ (ΦΦᵀ is diagonal), and
\f$s = \|y\| / \|\sum_t M_t\|\f$ is the brightness of the uniform scene that the coded image
matches in energy. Each iteration takes a gradient step of 1/L on the data term and soft-thresholds
the DCT coefficients by λ·s, so Params::lambda is a fraction of the scene's intensity and the
result scales with the input.

The iteration starts from the still-scene estimate y / Σ_t M_t in every frame, with a threshold
50 times λ·s that shrinks by 15% per iteration until it reaches λ·s (continuation), which gets the
estimate to the minimiser in fewer iterations. See doc/solver_fista.md.
*/
class CV_EXPORTS_W FISTASolver : public Solver
{
public:
    enum DCTMode {
        //! Ψ is a DCT of every Params::blockSize × Params::blockSize block of each frame (as in JPEG).
        DCT_BLOCKWISE = 0,
        //! Ψ is a DCT of each whole frame (cv::dct).
        DCT_FRAMEWISE = 1
    };

    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        /** @brief ℓ1 weight λ ≥ 0 (default 0.01): each step soft-thresholds the orthonormal DCT
        coefficients by λ·s, s = ‖y‖ / ‖Σ_t M_t‖ (the objective's weight is λ·L·s). Scale-free: it is
        a fraction of the scene's intensity. 0 returns the still-scene start, which fits y exactly. */
        CV_PROP_RW double lambda;
        //! A FISTASolver::DCTMode; default DCT_BLOCKWISE.
        CV_PROP_RW int dctMode;
        /** @brief Side of the square blocks in [2, 64] for DCT_BLOCKWISE (default 32). Where the frame
        size is not a multiple, the last block of each row and column is widened to take the rest. */
        CV_PROP_RW int blockSize;
        //! Also a DCT over each pixel's T sub-frames (a 3-D DCT), so that still content is one
        //! coefficient per spatial frequency; default true.
        CV_PROP_RW bool temporalDCT;
        //! Default: 50 iterations, tolerance 1e-4, no time budget.
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<FISTASolver> create(const FISTASolver::Params& parameters = FISTASolver::Params());

    CV_WRAP virtual FISTASolver::Params getParams() const = 0;
    //! Validates and sets all parameters; throws cv::Exception naming the bad one.
    CV_WRAP virtual void setParams(const FISTASolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
