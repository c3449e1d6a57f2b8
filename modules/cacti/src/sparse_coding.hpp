// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: what orthogonal matching pursuit needs in both the dictionary trainer and OMPSolver.

#ifndef OPENCV_CACTI_SPARSE_CODING_HPP
#define OPENCV_CACTI_SPARSE_CODING_HPP

#include <cmath>
#include <vector>

namespace cv {
namespace cacti {
namespace detail {

/* The Cholesky factor L of the Gram matrix G = AᵀA of the atoms chosen so far, grown by one row
   per chosen atom, so that each OMP step costs O(s²) instead of a fresh O(s³) solve. Kept in
   double: it is small, and the float Gram entries of nearly parallel atoms would otherwise lose
   the little that separates them. */
class GramCholesky
{
public:
    explicit GramCholesky(int capacity) : L_((size_t)capacity * capacity), w_(capacity), cap_(capacity), n_(0)
    {
    }
    void reset() { n_ = 0; }
    int size() const { return n_; }

    /* Adds an atom with squared norm @p self and inner products @p g[0..size()) with the chosen
       ones. Returns false, changing nothing, when the atom is numerically a combination of them:
       its new direction keeps less than a 1e-6 fraction of its energy, which is below what
       float32 atoms resolve. */
    bool append(const double* g, double self)
    {
        if (n_ >= cap_)
            return false;
        double rest = self;
        for (int i = 0; i < n_; i++) {
            double s = g[i];
            const double* Li = &L_[(size_t)i * cap_];
            for (int j = 0; j < i; j++)
                s -= Li[j] * w_[j];
            w_[i] = s / Li[i];
            rest -= w_[i] * w_[i];
        }
        if (!(rest > 1e-6 * self))
            return false;
        double* Ln = &L_[(size_t)n_ * cap_];
        for (int j = 0; j < n_; j++)
            Ln[j] = w_[j];
        Ln[n_] = std::sqrt(rest);
        n_++;
        return true;
    }

    //! Solves L Lᵀ z = b for the chosen atoms' coefficients z (z may alias b).
    void solve(const double* b, double* z) const
    {
        for (int i = 0; i < n_; i++) {
            const double* Li = &L_[(size_t)i * cap_];
            double s = b[i];
            for (int j = 0; j < i; j++)
                s -= Li[j] * z[j];
            z[i] = s / Li[i];
        }
        for (int i = n_ - 1; i >= 0; i--) {
            double s = z[i];
            for (int j = i + 1; j < n_; j++)
                s -= L_[(size_t)j * cap_ + i] * z[j];
            z[i] = s / L_[(size_t)i * cap_ + i];
        }
    }

private:
    std::vector<double> L_, w_;
    int cap_, n_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
