// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_OMP_HPP
#define OPENCV_CACTI_OMP_HPP

#include <opencv2/cacti/dictionary.hpp>
#include <opencv2/cacti/solver.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief Patch-wise sparse coding in a learned dictionary by orthogonal matching pursuit, as in
the reference paper @cite Koller2015.

The frames are covered by overlapping w×h patches (the dictionary's patch size) spanning all T
frames, Params::stride pixels apart. A patch x_p = D a_p is seen through its own mask,
\f$y_p = \Phi_p x_p\f$ with \f$(\Phi_p x)_i = \sum_t M_{t,i} x_{t,i}\f$, so OMP finds a sparse a_p
with \f$y_p \approx A_p a_p\f$, \f$A_p = \Phi_p D\f$ (columns normalised; columns that the mask
shuts out entirely are never chosen). Each pixel's estimate is the mean of the patches that cover
it.

One iteration is one row of patches: the time budget and the callback see an estimate after every
row, in which pixels that no finished patch covers hold the still-scene estimate
\f$y / \sum_t M_t\f$. Rows are solved coarse to fine: first every (h / stride)-th row and the
last, which together cover the frame, then the rows between them; a solve cut short after that
first pass (a third of the rows at the defaults) has a patch estimate everywhere. Having solved all
rows ends the solve with STOP_CONVERGED. The relative change of one row says nothing about the rows
still to come, so StopCriteria::tolerance is not used. See doc/solver_omp.md.
*/
class CV_EXPORTS_W OMPSolver : public Solver
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        /** @brief The patch dictionary; its patch size sets the patches' size, and its T must be the
        mask's. Empty (the default) uses PatchDictionary::shipped(T) for each mask's T.

        In a parameter file or text (setSolverParameters(), `--params`, cactidec's `parameters`)
        the key `dictionary` is a file that PatchDictionary::load() reads (what
        cacti_train_dictionary writes), e.g. `dictionary=my.yml`, or the dictionary itself as a
        map; an empty path means the shipped one. */
        CV_PROP_RW PatchDictionary dictionary;
        /** @brief The file `dictionary` was read from, which write() then refers to instead of
        copying the dictionary in; empty when it was not read from a file. */
        CV_PROP_RW String dictionaryFile;
        /** @brief Most atoms per patch (default 16), at least 1 and at most the dictionary's atom
        count. A 7×7 patch gives 49 measurements; more atoms fit finer detail, at linear cost. */
        CV_PROP_RW int sparsity;
        /** @brief A patch stops early once its residual ||y_p − A_p a_p|| is at most this fraction
        of ||y_p||, in [0, 1); 0 always uses Params::sparsity atoms. The default 0.01 lets flat
        patches stop after a few atoms while detailed ones use up to the sparsity. */
        CV_PROP_RW double tolerance;
        /** @brief Pixels between neighbouring patches (default 2), 1..patch size. The cost grows as
        1/stride²; stride 1 gained 0.4 dB on drop40 for four to six times the time. */
        CV_PROP_RW int stride;
        /** @brief Iteration limit (rows of patches) and time budget; the tolerance is not used. The
        default limit, INT_MAX, never binds, so a solve does one full pass. */
        CV_PROP_RW StopCriteria stop;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    CV_WRAP static Ptr<OMPSolver> create(const OMPSolver::Params& parameters = OMPSolver::Params());

    CV_WRAP virtual OMPSolver::Params getParams() const = 0;
    //! Validates and sets all parameters; throws cv::Exception naming the bad one.
    CV_WRAP virtual void setParams(const OMPSolver::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
