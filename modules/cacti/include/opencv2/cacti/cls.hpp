// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_CLS_HPP
#define OPENCV_CACTI_CLS_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Constrained least squares with a spatio-temporal high-pass regulariser.

Minimises \f$\|y - \Phi x\|^2 + \lambda \|\Theta x\|^2\f$ by preconditioned conjugate gradients,
where Θ = D·Q: D is a discrete Laplacian (or gradient) over (rows, columns, time) with the time
axis weighted by Params::temporalWeight, and Q scales each pixel's temporal mean by
√Params::stillWeight and leaves the rest of its time series as it is.

The preconditioner has two parts. One inverts, per pixel, the T×T block \f$m m^T + \delta I\f$
(m: the pixel's mask values over t; δ = λ times the diagonal of ΘᵀΘ, at least 10⁻³ of the mean of
ΣM² so that λ = 0 works) by the Sherman-Morrison formula, at O(T) per pixel. The other (for
λ > 0) corrects the error that is smooth across pixels on 4×4 aggregates of pixels, whose T×T
blocks of the normal operator are factored once per solve. The iteration starts from the
still-scene estimate y / Σ_t M_t in every frame.

One iteration is one pass over the T frames, which takes the last step and makes the next
direction and its image under the operator (Φ, Φᵀ and both stencils), with β from a recurrence;
see doc/solver_cls.md.
*/
class CV_EXPORTS_W CLSSolver : public Solver
{
public:
    enum Regularizer {
        //! Θ = the spatio-temporal Laplacian: penalises curvature, keeps edges sharper.
        REGULARIZER_LAPLACIAN = 0,
        //! Θ = the spatio-temporal gradient (ΘᵀΘ = −Laplacian): one stencil per iteration, smoother.
        REGULARIZER_GRADIENT = 1
    };

    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        /** Weight λ ≥ 0 of the regulariser. Scale-free in x, since both terms are quadratic in it,
        and relative to the mask's gain squared (gain = ΣM² / ΣM, 1 for a binary mask), so that
        a mask in any unit gives the same estimate. */
        CV_PROP_RW double lambda;
        //! Weight ≥ 0 of the time axis in Θ relative to each spatial axis.
        CV_PROP_RW double temporalWeight;
        /** @brief Weight in [0, 1] of the still part of the scene (each pixel's temporal mean) in
        the regulariser, relative to its moving part. 1 (the default) is the plain
        spatio-temporal high-pass. A still pixel is seen through its whole mask sum, so the data
        pin it down and only motion needs the prior: below 1, static texture is smoothed less,
        at the price of slower convergence (doc/solver_cls.md). */
        CV_PROP_RW double stillWeight;
        //! A CLSSolver::Regularizer.
        CV_PROP_RW int regularizer;
        /** @brief Storage of the three work vectors of a float32 solve (the residual, the search
        direction and its image under the normal operator): CV_32F, or CV_16F to halve their
        memory traffic. The arithmetic is float32 either way, and a CV_16F row keeps its own
        power-of-two scale, so no value clips or falls into float16's subnormals; what it costs is
        float16's 11-bit rounding of those vectors (doc/solver_cls.md gives the measured PSNR).
        A float64 solve keeps float64 vectors. Key `work_depth`: `float32` or `float16`. */
        CV_PROP_RW int workDepth;
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<CLSSolver> create(const CLSSolver::Params& parameters = CLSSolver::Params());

    CV_WRAP virtual CLSSolver::Params getParams() const = 0;
    //! Validates and sets all parameters; throws cv::Exception naming the bad one.
    CV_WRAP virtual void setParams(const CLSSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
