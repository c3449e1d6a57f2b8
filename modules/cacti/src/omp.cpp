// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "io.hpp"
#include "iteration_monitor.hpp"
#include "kernels.hpp"
#include "parameters.hpp"
#include "sparse_coding.hpp"

namespace cv {
namespace cacti {

OMPSolver::Params::Params()
    : sparsity(16), tolerance(0.01), stride(2), stop(std::numeric_limits<int>::max(), 0.0, 0.0)
{
}

void OMPSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver omp", {"dictionary"});
    if (!node["sparsity"].empty())
        node["sparsity"] >> sparsity;
    if (!node["tolerance"].empty())
        node["tolerance"] >> tolerance;
    if (!node["stride"].empty())
        node["stride"] >> stride;
    const FileNode d = node["dictionary"];
    if (d.isString()) {
        detail::checkStorableString((String)d, "solver omp: 'dictionary'");
        dictionaryFile = (String)d;
        dictionary = dictionaryFile.empty() ? PatchDictionary() : PatchDictionary::load(dictionaryFile);
    } else if (!d.empty()) {
        dictionary.read(d);
        dictionaryFile.clear();
    }
    cacti::read(node["stop"], stop, stop);
}

void OMPSolver::Params::write(FileStorage& fs) const
{
    fs << "sparsity" << sparsity;
    fs << "tolerance" << tolerance;
    fs << "stride" << stride;
    /* A file is referred to; a dictionary made in code is copied in. The shipped one is an empty
       path, so that text can name a file in its place. */
    if (!dictionaryFile.empty() || dictionary.empty()) {
        cv::write(fs, "dictionary", dictionaryFile);
    } else {
        fs << "dictionary"
           << "{";
        dictionary.write(fs);
        fs << "}";
    }
    fs << "stop" << stop;
}

namespace {

using detail::MaskRows;
using detail::Volume;

// What must hold between the parameters and a dictionary, given or shipped.
void checkAgainstDictionary(const OMPSolver::Params& p, const PatchDictionary& d)
{
    if (p.sparsity > d.atomCount())
        CV_Error_(Error::StsOutOfRange, ("OMP sparsity is %d, but the dictionary (%s) has only %d atoms",
                                         p.sparsity, d.describe().c_str(), d.atomCount()));
    const Size patch = d.patchSize();
    if (p.stride > std::min(patch.width, patch.height))
        CV_Error_(
            Error::StsOutOfRange,
            ("OMP stride is %d, larger than the dictionary's %dx%d patches: some pixels would be in none",
             p.stride, patch.width, patch.height));
}

void checkParams(const OMPSolver::Params& p)
{
    CV_CheckGE(p.sparsity, 1, "OMP sparsity (atoms per patch) must be at least 1");
    CV_Check(p.tolerance, p.tolerance >= 0 && p.tolerance < 1, "OMP tolerance must be in [0, 1)");
    CV_CheckGE(p.stride, 1, "OMP stride must be at least 1 pixel");
    detail::checkStopCriteria(p.stop);
    if (!p.dictionary.empty())
        checkAgainstDictionary(p, p.dictionary);
}

// The first corners of patches of length @p patch, @p stride apart, with the last one flush with the edge.
std::vector<int> patchOrigins(int length, int patch, int stride)
{
    std::vector<int> out;
    for (int o = 0; o + patch <= length; o += stride)
        out.push_back(o);
    if (out.back() + patch < length)
        out.push_back(length - patch);
    return out;
}

/* The rows of patches in the order they are solved: first every (h / stride)-th row and the last,
   which already tile the frame without gaps, then the rows between them, pass after pass. A solve cut
   short by the time budget then has a patch estimate everywhere as soon as the first pass is done
   (a third of the work at the defaults), instead of a finished top and a still-scene bottom. The
   final estimate is the same mean whatever the order. */
std::vector<int> coarseToFine(const std::vector<int>& origins, int patch, int stride)
{
    const int step = std::max(1, patch / stride), n = (int)origins.size();
    std::vector<int> out;
    for (int phase = 0; phase < step; phase++) {
        for (int i = phase; i < n; i += step)
            if (phase == 0 || i != n - 1)
                out.push_back(origins[i]);
        if (phase == 0 && (n - 1) % step != 0)
            out.push_back(origins[n - 1]);
    }
    return out;
}

/* out = Σ_j w[j]·rows[j] over K values. Four rows per pass over out load and store it a quarter
   as often, which is what bounds the two hot loops of a pursuit (building A_p and correlating with
   it) when each is only a few hundred values long. */
template <typename F> void weightedRowSum(const F* const* rows, const F* w, int n, int K, F* out)
{
    std::fill(out, out + K, F(0));
    int j = 0;
    for (; j + 4 <= n; j += 4) {
        const F *a = rows[j], *b = rows[j + 1], *c = rows[j + 2], *d = rows[j + 3];
        const F wa = w[j], wb = w[j + 1], wc = w[j + 2], wd = w[j + 3];
        for (int k = 0; k < K; k++)
            out[k] += (wa * a[k] + wb * b[k]) + (wc * c[k] + wd * d[k]);
    }
    for (; j < n; j++) {
        const F* a = rows[j];
        const F wa = w[j];
        for (int k = 0; k < K; k++)
            out[k] += wa * a[k];
    }
}

/* The first index of the largest of v[0..n) (all >= 0), or -1 when all are 0. The maximum is found
   in eight independent lanes, which vectorises; only then is it located. */
template <typename F> int argMax(const F* v, int n)
{
    F lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    detail::forEachInLanes(n, [&](int i, int k) { lane[k] = std::max(lane[k], v[i]); });
    F top = 0;
    for (int k = 0; k < 8; k++)
        top = std::max(top, lane[k]);
    if (!(top > 0))
        return -1;
    for (int i = 0; i < n; i++)
        if (v[i] == top)
            return i;
    return -1;
}

/* Scratch for the pursuits of one chunk of patches: A_p (w·h rows of K), its inverse column norms, the
   correlations, the chosen normalised columns, the residual and the small solve. */
template <typename F> struct PatchWorkspace
{
    std::vector<F> A, inverseNorm, corr, chosen, residual, y;
    std::vector<double> g, b, z, chosenScale;
    std::vector<int> support;
    std::vector<const F*> rows;   // the rows of A
    std::vector<const F*> terms;  // the dictionary rows and mask values that make one row of A
    std::vector<F> weights;
    detail::GramCholesky chol;

    PatchWorkspace(int pixels, int K, int sparsity, int T)
        : A((size_t)pixels * K), inverseNorm(K), corr(K), chosen((size_t)sparsity * pixels), residual(pixels),
          y(pixels), g(sparsity), b(sparsity), z(sparsity), chosenScale(sparsity), support(sparsity),
          rows(pixels), terms(T), weights(T), chol(sparsity)
    {
        for (int i = 0; i < pixels; i++)
            rows[i] = A.data() + (size_t)i * K;
    }
};

template <typename F> class PatchPursuit
{
public:
    PatchPursuit(const Mat& coded, const Mask& mask, const Mat& open, const PatchDictionary& dictionary,
                 const OMPSolver::Params& params)
        : y_(coded), m_(mask), open_(open), T_(mask.frames()), size_(mask.size()), patch_(dictionary.patchSize()),
          K_(dictionary.atomCount()), sparsity_(params.sparsity), tolerance_(params.tolerance)
    {
        const int depth = coded.depth();
        dictionary.atoms().convertTo(D_, depth);
        Dt_ = D_.t();
        rows_ = coarseToFine(patchOrigins(size_.height, patch_.height, params.stride), patch_.height,
                             params.stride);
        cols_ = patchOrigins(size_.width, patch_.width, params.stride);
        x_.create(T_, size_, depth);
        sum_.create(T_, size_, depth);
        sum_.setTo(0);
        count_.assign((size_t)size_.area(), 0);
        rowResidual_.assign(size_.height, 0.0);
        rowEnergy_.assign(size_.height, 0.0);
    }

    void solve(detail::IterationMonitor& monitor)
    {
        // Until a patch covers them, pixels hold the still-scene estimate, so that a solve cut short
        // by the time budget still returns the scene's static part everywhere.
        detail::stillSceneEstimate(y_, open_, x_);
        const double yNorm = norm(y_);
        if (!(yNorm > 0)) {
            monitor.converged();
            return;
        }
        refreshRows(0, size_.height);
        const int n = patch_.area() * T_, perRow = (int)cols_.size();
        std::vector<F> out((size_t)perRow * n);
        for (int r0 : rows_) {
            // Chunks of about eight patches, so that a workspace (A_p alone is w·h·K values) is
            // allocated per chunk rather than per patch.
            parallel_for_(
                Range(0, perRow),
                [&](const Range& range) {
                    PatchWorkspace<F> ws(patch_.area(), K_, sparsity_, T_);
                    for (int j = range.start; j < range.end; j++)
                        pursue(r0, cols_[j], ws, out.data() + (size_t)j * n);
                },
                std::max(1.0, perRow / 8.0));
            // Added in patch order, whatever the threads did: the sums do not depend on scheduling.
            for (int j = 0; j < perRow; j++)
                accumulate(r0, cols_[j], out.data() + (size_t)j * n);
            const double changed = refreshRows(r0, r0 + patch_.height);
            double residual = 0, energy = 0;
            for (int r = 0; r < size_.height; r++) {
                residual += rowResidual_[r];
                energy += rowEnergy_[r];
            }
            if (!monitor.next(std::sqrt(residual) / yNorm, energy > 0 ? std::sqrt(changed / energy) : 0.0,
                              x_))
                return;
        }
        monitor.converged();
    }

    const Volume& estimate() const { return x_; }

private:
    /* OMP for the patch at (r0, c0): out = D a with y_p ≈ A_p a, A_p = Φ_p D, at most sparsity_
       atoms. A_p is built once per patch, row by row: row i (pixel i) is Σ_t M_t,i · (row (t, i) of D),
       skipping shut sub-frames. */
    void pursue(int r0, int c0, PatchWorkspace<F>& ws, F* out) const
    {
        const int w = patch_.width, h = patch_.height, P = w * h, K = K_, n = P * T_;
        std::fill(out, out + n, F(0));
        double yy = 0;
        for (int r = 0; r < h; r++) {
            const F* yr = y_.ptr<F>(r0 + r) + c0;
            for (int c = 0; c < w; c++) {
                ws.y[r * w + c] = yr[c];
                yy += (double)yr[c] * yr[c];
            }
        }
        if (!(yy > 0))  // nothing seen, or a black patch: the zero patch explains it exactly
            return;
        F* A = ws.A.data();
        F* sq = ws.corr.data();  // the columns' squared norms, for now
        std::fill(sq, sq + K, F(0));
        const F** terms = ws.terms.data();
        F* weights = ws.weights.data();
        for (int r = 0; r < h; r++)
            for (int c = 0; c < w; c++) {
                const int i = r * w + c;
                int open = 0;
                for (int t = 0; t < T_; t++) {
                    const F mt = (F)m_.row(t, r0 + r)[c0 + c];
                    if (mt != 0) {
                        terms[open] = D_.ptr<F>((t * h + r) * w + c);
                        weights[open++] = mt;
                    }
                }
                F* Ai = A + (size_t)i * K;
                weightedRowSum(terms, weights, open, K, Ai);
                for (int k = 0; k < K; k++)
                    sq[k] += Ai[k] * Ai[k];
            }
        /* An atom that lives only where this patch's mask is shut has a (near) zero column: it cannot
           be seen, so it is never chosen rather than blown up by normalisation. */
        F largest = 0;
        for (int k = 0; k < K; k++)
            largest = std::max(largest, sq[k]);
        if (!(largest > 0))
            return;
        const F floor = largest * (F)1e-8;
        for (int k = 0; k < K; k++)
            ws.inverseNorm[k] = sq[k] > floor ? F(1) / std::sqrt(sq[k]) : F(0);

        std::copy(ws.y.begin(), ws.y.end(), ws.residual.begin());
        ws.chol.reset();
        const double stopEnergy = tolerance_ * tolerance_ * yy;
        int count = 0;
        while (count < sparsity_) {
            F* corr = ws.corr.data();
            weightedRowSum(ws.rows.data(), ws.residual.data(), P, K, corr);
            for (int k = 0; k < K; k++)
                corr[k] = std::abs(corr[k]) * ws.inverseNorm[k];
            const int best = argMax(corr, K);
            if (best < 0)
                break;
            F* col = ws.chosen.data() + (size_t)count * P;
            const F scale = ws.inverseNorm[best];
            double self = 0, toY = 0;
            for (int i = 0; i < P; i++) {
                col[i] = A[(size_t)i * K + best] * scale;
                self += (double)col[i] * col[i];
                toY += (double)col[i] * ws.y[i];
            }
            for (int j = 0; j < count; j++) {
                const F* cj = ws.chosen.data() + (size_t)j * P;
                double s = 0;
                for (int i = 0; i < P; i++)
                    s += (double)cj[i] * col[i];
                ws.g[j] = s;
            }
            ws.inverseNorm[best] = 0;  // chosen: not again
            if (!ws.chol.append(ws.g.data(), self))
                break;
            ws.support[count] = best;
            ws.chosenScale[count] = scale;
            ws.b[count] = toY;
            count++;
            ws.chol.solve(ws.b.data(), ws.z.data());
            double rr = 0;
            for (int i = 0; i < P; i++) {
                double e = ws.y[i];
                for (int j = 0; j < count; j++)
                    e -= ws.z[j] * ws.chosen[(size_t)j * P + i];
                ws.residual[i] = (F)e;
                rr += e * e;
            }
            if (rr <= stopEnergy)
                break;
        }
        // The coefficients are for normalised columns of A_p; the atoms themselves take z / ||A_p d_k||.
        for (int j = 0; j < count; j++) {
            const F a = (F)(ws.z[j] * ws.chosenScale[j]);
            const F* d = Dt_.ptr<F>(ws.support[j]);
            for (int p = 0; p < n; p++)
                out[p] += a * d[p];
        }
    }

    void accumulate(int r0, int c0, const F* patch)
    {
        const int w = patch_.width, h = patch_.height;
        for (int t = 0; t < T_; t++)
            for (int r = 0; r < h; r++) {
                F* s = sum_.row<F>(t, r0 + r) + c0;
                const F* p = patch + (size_t)(t * h + r) * w;
                for (int c = 0; c < w; c++)
                    s[c] += p[c];
            }
        for (int r = 0; r < h; r++) {
            int* k = &count_[(size_t)(r0 + r) * size_.width + c0];
            for (int c = 0; c < w; c++)
                k[c]++;
        }
    }

    /* Rows [begin, end) of the estimate become the mean of the patches over them (pixels no patch has
       reached keep theirs), and their data misfit and energy are recomputed. Returns ||Δx||² there. */
    double refreshRows(int begin, int end)
    {
        const int W = size_.width;
        double changed = 0;
        std::vector<F> coded(W);
        for (int r = begin; r < end; r++) {
            const int* k = &count_[(size_t)r * W];
            double energy = 0;
            for (int t = 0; t < T_; t++) {
                F* x = x_.row<F>(t, r);
                const F* s = sum_.row<F>(t, r);
                for (int c = 0; c < W; c++) {
                    if (k[c] > 0) {
                        const F v = s[c] / (F)k[c];
                        changed += (double)(v - x[c]) * (v - x[c]);
                        x[c] = v;
                    }
                    energy += (double)x[c] * x[c];
                }
            }
            detail::codedRow<F>(
                m_, T_, r, W, [&](int t) { return (const F*)x_.row<F>(t, r); }, coded.data());
            const F* yr = y_.ptr<F>(r);
            double residual = 0;
            for (int c = 0; c < W; c++)
                residual += (double)(yr[c] - coded[c]) * (yr[c] - coded[c]);
            rowResidual_[r] = residual;
            rowEnergy_[r] = energy;
        }
        return changed;
    }

    const Mat y_;
    const MaskRows m_;
    const Mat open_;  // Σ_t M_t
    const int T_;
    const Size size_, patch_;
    const int K_, sparsity_;
    const double tolerance_;
    Mat D_, Dt_;  // (w·h·T)×K and K×(w·h·T), in the solve's depth
    std::vector<int> rows_, cols_;
    Volume x_, sum_;
    std::vector<int> count_;
    std::vector<double> rowResidual_, rowEnergy_;
};

class OMPSolverImpl CV_FINAL : public detail::ParametrizedSolver<OMPSolver, checkParams>
{
public:
    explicit OMPSolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        // The tolerance would compare the change of one row of patches, which says nothing about the rest.
        StopCriteria stop = params_.stop;
        stop.tolerance = 0;
        solveChecked(
            coded, mask, frames,
            [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor, Volume& x) {
                // Only a solve that iterates needs a dictionary: T = 1 has an exact answer and none.
                const PatchDictionary dictionary =
                    params_.dictionary.empty() ? PatchDictionary::shipped(mask.frames()) : params_.dictionary;
                if (dictionary.frames() != mask.frames())
                    CV_Error_(Error::StsBadArg, ("the dictionary's atoms are %dx%dx%d but the mask has T=%d",
                                                 dictionary.patchSize().width, dictionary.patchSize().height,
                                                 dictionary.frames(), mask.frames()));
                const Size patch = dictionary.patchSize();
                if (mask.size().width < patch.width || mask.size().height < patch.height)
                    CV_Error_(Error::StsBadSize, ("the mask is %dx%d, smaller than the dictionary's %dx%d patches",
                                                  mask.size().width, mask.size().height, patch.width, patch.height));
                checkAgainstDictionary(params_, dictionary);
                PatchPursuit<decltype(precision)> pursuit(y, used, maskSums().open, dictionary, params_);
                pursuit.solve(monitor);
                x = pursuit.estimate();
            },
            &stop);
    }

    String getName() const CV_OVERRIDE { return "omp"; }
    // Its prior is a count of atoms per patch (sparsity), not a weight.
    String getWeightKey() const CV_OVERRIDE { return String(); }
    // Algorithm::save() uses it as a FileStorage key, which must not hold a dot.
    String getDefaultName() const CV_OVERRIDE { return "cacti_OMPSolver"; }
};

}  // namespace

Ptr<OMPSolver> OMPSolver::create(const OMPSolver::Params& parameters)
{
    return makePtr<OMPSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
