// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_L1LS_HPP
#define OPENCV_CACTI_L1LS_HPP

#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief FISTASolver's ℓ1 problem solved by L1_LS, a truncated-Newton interior-point method.

Minimises the same objective as FISTASolver, \f$\frac12\|y - \Phi x\|^2 + \lambda L s \|\Psi x\|_1\f$
with the same Ψ, L and s, in the DCT coefficients α = Ψx (Kim, Koh, Lustig, Boyd and Gorinevsky,
IEEE J. Sel. Topics Signal Process. 1(4), 2007): a log barrier on |α_i| ≤ u_i, Newton steps whose
systems preconditioned conjugate gradients solve, a backtracking line search, and a barrier weight
raised from the duality gap of a dual-feasible point. It reaches the minimiser to a duality gap
that FISTA's first-order steps approach only slowly, at a higher cost per iteration: the accuracy
end of the ℓ1 solvers. It computes in double whatever the input's depth.

An iteration is one Newton step. IterationInfo::change is the relative duality gap
(P − D) / |D| of that iterate, which StopCriteria::tolerance compares. See doc/solver_l1ls.md.
*/
class CV_EXPORTS_W L1LSSolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        //! ℓ1 weight, as FISTASolver::Params::lambda (default 0.01).
        CV_PROP_RW double lambda;
        //! Ψ, as FISTASolver::Params: dctMode (default FISTASolver::DCT_BLOCKWISE), blockSize (32)
        //! and temporalDCT (true).
        CV_PROP_RW int dctMode;
        CV_PROP_RW int blockSize;
        CV_PROP_RW bool temporalDCT;
        //! Most conjugate-gradient iterations per Newton step (default 50).
        CV_PROP_RW int cgIterations;
        //! Default: 40 Newton steps, relative duality gap 1e-4, no time budget.
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<L1LSSolver> create(const L1LSSolver::Params& parameters = L1LSSolver::Params());

    CV_WRAP virtual L1LSSolver::Params getParams() const = 0;
    //! Validates and sets all parameters; throws cv::Exception naming the bad one.
    CV_WRAP virtual void setParams(const L1LSSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
