// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <Eigen/Eigenvalues>

#include "gap.hpp"
#include "iteration_monitor.hpp"
#include "parameters.hpp"
#include "tv.hpp"

namespace cv {
namespace cacti {

/* The σ schedule runs from DeSCI's first noise level to its last, 100 to 6 on a 0–255 scale,
   in about 16 iterations; the rest of the default 20 stay at the last. */
DeSCISolver::Params::Params()
    : tvIterations(40), patchSize(6), groupSize(60), patchStep(3), searchRadius(12), matchPeriod(20),
      sigmaStart(100.0 / 255), sigmaEnd(6.0 / 255), sigmaDecay(0.84), accelerated(true), stop(20, 0.0, 0.0)
{
}

namespace {

void checkParams(const DeSCISolver::Params& p)
{
    CV_CheckGE(p.tvIterations, 0, "DeSCI tvIterations must be >= 0 (key tv_iterations)");
    CV_Check(p.patchSize, p.patchSize >= 2 && p.patchSize <= 16, "DeSCI patchSize must be in [2, 16] (key patch_size)");
    CV_Check(p.groupSize, p.groupSize >= 2 && p.groupSize <= 512, "DeSCI groupSize must be in [2, 512] (key group_size)");
    CV_Check(p.patchStep, p.patchStep >= 1 && p.patchStep <= p.patchSize,
             "DeSCI patchStep must be in [1, patchSize] (keys patch_step, patch_size)");
    CV_Check(p.searchRadius, p.searchRadius >= 1 && p.searchRadius <= 256,
             "DeSCI searchRadius must be in [1, 256] (key search_radius)");
    CV_CheckGE(p.matchPeriod, 1, "DeSCI matchPeriod must be >= 1 (key match_period)");
    detail::checkSigmaSchedule(p.sigmaStart, p.sigmaEnd, p.sigmaDecay, "DeSCI");
    detail::checkStopCriteria(p.stop);
}

}  // namespace

void DeSCISolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver desci");
    Params next = *this;
    auto readKey = [&](const char* key, auto& value) {
        if (!node[key].empty())
            node[key] >> value;
    };
    readKey("tv_iterations", next.tvIterations);
    readKey("patch_size", next.patchSize);
    readKey("group_size", next.groupSize);
    readKey("patch_step", next.patchStep);
    readKey("search_radius", next.searchRadius);
    readKey("match_period", next.matchPeriod);
    readKey("sigma_start", next.sigmaStart);
    readKey("sigma_end", next.sigmaEnd);
    readKey("sigma_decay", next.sigmaDecay);
    if (!node["accelerated"].empty())
        next.accelerated = (int)node["accelerated"] != 0;
    cacti::read(node["stop"], next.stop, next.stop);
    checkParams(next);
    *this = next;
}

void DeSCISolver::Params::write(FileStorage& fs) const
{
    fs << "tv_iterations" << tvIterations << "patch_size" << patchSize << "group_size" << groupSize;
    fs << "patch_step" << patchStep << "search_radius" << searchRadius << "match_period" << matchPeriod;
    fs << "sigma_start" << sigmaStart << "sigma_end" << sigmaEnd << "sigma_decay" << sigmaDecay;
    fs << "accelerated" << (int)accelerated;
    fs << "stop" << stop;
}

namespace {

using detail::Volume;

//! Starts 0, step, 2·step, ... of a patch of @p size along an axis of @p length, the last at the end.
std::vector<int> patchGrid(int length, int size, int step)
{
    std::vector<int> starts;
    for (int s = 0; s + size <= length; s += step)
        starts.push_back(s);
    if (starts.back() != length - size)
        starts.push_back(length - size);
    return starts;
}

/* How many eigenvalues of the symmetric tridiagonal matrix (diagonal @p d, off-diagonal @p e) are
   below @p x: the negative pivots of the LDLᵀ factorisation of T − xI (Sturm's count). */
template <typename F, typename Vector> int eigenvaluesBelow(const Vector& d, const Vector& e, F x, F tiny)
{
    const int n = (int)d.size();
    int count = 0;
    F q = 1;
    for (int i = 0; i < n; i++) {
        q = d(i) - x - (i > 0 ? e(i - 1) * e(i - 1) / q : F(0));
        if (std::abs(q) < tiny)
            q = -tiny;
        count += q < 0;
    }
    return count;
}

/* The eigenvalues of the tridiagonal matrix above @p threshold, largest first, into @p values (at
   most n), by bisection on Sturm counts; returns how many there are. Each costs about 30 counts of
   O(n), where the QR iteration for all n costs O(n²) however few are wanted, and most groups
   keep a few of n. */
template <typename F, typename Vector>
int eigenvaluesAbove(const Vector& d, const Vector& e, F threshold, F* values)
{
    const int n = (int)d.size();
    F lo = std::numeric_limits<F>::max(), hi = -lo;  // Gershgorin's bounds
    for (int i = 0; i < n; i++) {
        const F r = (i > 0 ? std::abs(e(i - 1)) : F(0)) + (i + 1 < n ? std::abs(e(i)) : F(0));
        lo = std::min(lo, d(i) - r);
        hi = std::max(hi, d(i) + r);
    }
    const F tiny = std::max(std::max(std::abs(lo), std::abs(hi)), std::numeric_limits<F>::min()) *
                   std::numeric_limits<F>::epsilon();
    if (threshold >= hi)
        return 0;
    const int kept = n - eigenvaluesBelow(d, e, threshold, tiny);
    const F precision = 4 * std::numeric_limits<F>::epsilon();
    for (int k = 0; k < kept; k++) {
        // The (n − 1 − k)-th smallest: the point with n − 1 − k eigenvalues below it.
        F a = threshold, b = hi + tiny;
        while (b - a > precision * std::max(std::abs(a), std::abs(b)) + tiny) {
            const F mid = a + (b - a) / 2;
            if (mid <= a || mid >= b)
                break;
            if (eigenvaluesBelow(d, e, mid, tiny) > n - 1 - k)
                b = mid;
            else
                a = mid;
        }
        values[k] = a + (b - a) / 2;
    }
    return kept;
}

/* The unit eigenvectors of the symmetric tridiagonal matrix (diagonal @p d, off-diagonal @p e) for
   the eigenvalues @p lambda, into the columns of @p V, by inverse iteration: Gaussian elimination
   with partial pivoting of T − λI (a zero pivot made tiny, as inverse iteration wants), three
   solves from a fixed start, each vector orthogonalised against those before it, which separates
   the vectors of close eigenvalues. O(n) per solve, against the O(n²) per rotation that the QR
   iteration pays to accumulate every eigenvector when only a few are wanted. */
template <typename F, typename Vector, typename Matrix>
void tridiagonalEigenvectors(const Vector& d, const Vector& e, const F* lambda, int count, Matrix& V)
{
    const int n = (int)d.size();
    V.resize(n, count);
    F scale = 0;
    for (int i = 0; i < n; i++)
        scale = std::max(scale, std::abs(d(i)) + (i > 0 ? std::abs(e(i - 1)) : F(0)) + (i + 1 < n ? std::abs(e(i)) : F(0)));
    const F tiny = std::max(scale, std::numeric_limits<F>::min()) * std::numeric_limits<F>::epsilon();
    std::vector<F> u0(n), u1(n), u2(n), m(n), x(n), b(n);
    std::vector<char> swapped(n);
    for (int k = 0; k < count; k++) {
        // U (three diagonals) and the multipliers of T − λI = P L U.
        F p0 = d(0) - lambda[k], p1 = n > 1 ? e(0) : F(0), p2 = 0;
        for (int i = 0; i + 1 < n; i++) {
            const F c = e(i), a = d(i + 1) - lambda[k], up = i + 2 < n ? e(i + 1) : F(0);
            swapped[i] = std::abs(c) > std::abs(p0);
            if (swapped[i]) {
                u0[i] = c, u1[i] = a, u2[i] = up;
                m[i] = p0 / c;
                p0 = p1 - m[i] * a, p1 = p2 - m[i] * up;
            } else {
                if (p0 == 0)
                    p0 = tiny;
                u0[i] = p0, u1[i] = p1, u2[i] = p2;
                m[i] = c / p0;
                p0 = a - m[i] * p1, p1 = up - m[i] * p2;
            }
            p2 = 0;
        }
        u0[n - 1] = p0 == 0 ? tiny : p0;
        for (int i = 0; i < n; i++)
            b[i] = F(1) + F(0.25) * (F)((i * 7) % 5);  // any start with a part along every vector
        for (int step = 0; step < 3; step++) {
            for (int i = 0; i + 1 < n; i++) {
                if (swapped[i])
                    std::swap(b[i], b[i + 1]);
                b[i + 1] -= m[i] * b[i];
            }
            for (int i = n - 1; i >= 0; i--) {
                F v = b[i];
                if (i + 1 < n)
                    v -= u1[i] * x[i + 1];
                if (i + 2 < n)
                    v -= u2[i] * x[i + 2];
                x[i] = v / u0[i];
            }
            for (int j = 0; j < k; j++) {
                F dot = 0;
                for (int i = 0; i < n; i++)
                    dot += V(i, j) * x[i];
                for (int i = 0; i < n; i++)
                    x[i] -= dot * V(i, j);
            }
            F norm = 0;
            for (int i = 0; i < n; i++)
                norm += x[i] * x[i];
            norm = std::sqrt(norm);
            for (int i = 0; i < n; i++)
                b[i] = norm > 0 ? x[i] / norm : F(i == k);
        }
        for (int i = 0; i < n; i++)
            V(i, k) = b[i];
    }
}

/* The patch-group denoiser. A patch is addressed by the offset of its top-left pixel in the
   volume's data (row-interleaved: row r of frame t starts at r·T·W + t·W), so that a group is a
   list of offsets and gathering it needs no arithmetic on positions. */
template <typename F> class PatchGroups
{
public:
    typedef Eigen::Matrix<F, Eigen::Dynamic, Eigen::Dynamic> Matrix;
    typedef Eigen::Matrix<F, Eigen::Dynamic, 1> Vector;

    /* A patch is at most the image's smaller side, and a group at most the number of patches
       that the search window holds around every reference, so that any image has groups. */
    PatchGroups(const DeSCISolver::Params& params, int T, Size size)
        : T_(T), size_(size), stride_((size_t)T * size.width),
          p_(std::min(params.patchSize, std::min(size.width, size.height))),
          step_(std::min(params.patchStep, p_)), radius_(params.searchRadius)
    {
        // Patches are addressed by int offsets into the volume.
        if ((int64)T * size.area() > std::numeric_limits<int>::max())
            CV_Error_(Error::StsOutOfRange, ("DeSCI needs T·width·height below 2^31, not %d·%d·%d", T, size.width,
                                             size.height));
        const int rows = std::min(radius_ + 1, size.height - p_ + 1), cols = std::min(radius_ + 1, size.width - p_ + 1);
        K_ = (int)std::min<int64>(params.groupSize, (int64)T * rows * cols);
        rowStarts_ = patchGrid(size.height, p_, step_);
        colStarts_ = patchGrid(size.width, p_, step_);
        /* References are taken in bands of rows, each band's groups one after another. A group
           reaches radius rows above its reference and radius + p − 1 below, so bands at least
           2·radius + p high that are two apart never touch the same pixel: the even bands are
           aggregated in parallel, then the odd ones, and every pixel's sum is made in the same
           order whatever the number of threads. */
        bandRows_ = 2 * radius_ + p_;
    }

    //! Groups each reference patch of @p v with the K − 1 patches most like it (and itself).
    void match(const Volume& v)
    {
        const int nr = (int)rowStarts_.size(), nc = (int)colStarts_.size();
        members_.resize((size_t)nr * nc * T_ * K_);
        const F* data = v.data.ptr<F>();
        parallel_for_(Range(0, nr), [&](const Range& range) {
            std::vector<std::pair<F, int>> candidates;
            std::vector<F> distance, patch(p_ * p_);
            for (int i = range.start; i < range.end; i++)
                for (int t = 0; t < T_; t++)
                    for (int j = 0; j < nc; j++)
                        matchOne(data, t, rowStarts_[i], colStarts_[j], patch, distance, candidates,
                                 &members_[((size_t)(i * T_ + t) * nc + j) * K_]);
        });
        /* How many group patches cover each pixel depends on the groups alone, so it is counted
           here, once per matching, not in every denoise(). Counts of whole numbers are exact in
           any order. */
        weight_.create(T_, size_, v.depth());
        weight_.setTo(0);
        F* weight = weight_.data.ptr<F>();
        for (int member : members_)
            for (int a = 0; a < p_; a++)
                for (int b = 0; b < p_; b++)
                    weight[member + a * stride_ + b] += F(1);
    }

    /* @p out = the mean, per pixel, of the low-rank estimates of the patches that cover it, with
       the groups of the last match() gathered from @p v. */
    void denoise(const Volume& v, Volume& out, double sigma)
    {
        sum_.create(T_, size_, v.depth());
        sum_.setTo(0);
        // The closed-form WNNM keeps a singular value s where s² > 4C, C = 2√2·√K·σ².
        const F fourC = (F)(4.0 * 2.0 * std::sqrt(2.0) * std::sqrt((double)K_) * sigma * sigma);
        const int bands = (size_.height + bandRows_ - 1) / bandRows_;
        for (int parity = 0; parity < 2; parity++) {
            const int count = (bands - parity + 1) / 2;
            parallel_for_(Range(0, count), [&](const Range& range) {
                Workspace w(p_ * p_, K_);
                for (int b = range.start; b < range.end; b++)
                    denoiseBand(v, 2 * b + parity, fourC, w);
            });
        }
        out.create(T_, size_, v.depth());
        detail::forEachStripe(size_.height, [&](int, const Range& rows) {
            for (int r = rows.start; r < rows.end; r++) {
                const F* s = sum_.data.ptr<F>(r);
                const F* w = weight_.data.ptr<F>(r);
                F* o = out.data.ptr<F>(r);
                for (size_t i = 0; i < stride_; i++)
                    o[i] = s[i] / w[i];  // every pixel lies in its own reference patch, so w ≥ 1
            }
        });
    }

private:
    struct Workspace
    {
        Workspace(int n, int K) : Y(n, K), G(n, n), mean(n), tridiagonal(n) {}
        Matrix Y, G, B, X, V, U;
        Vector mean, diagonal, offDiagonal;
        Eigen::Tridiagonalization<Matrix> tridiagonal;
    };

    void matchOne(const F* data, int t, int r, int c, std::vector<F>& patch, std::vector<F>& distance,
                  std::vector<std::pair<F, int>>& candidates, int* members) const
    {
        const int p = p_, W = size_.width;
        const size_t self = (size_t)r * stride_ + (size_t)t * W + c;
        for (int i = 0; i < p; i++)
            for (int j = 0; j < p; j++)
                patch[i * p + j] = data[self + i * stride_ + j];
        const int r0 = std::max(0, r - radius_), r1 = std::min(size_.height - p, r + radius_);
        const int c0 = std::max(0, c - radius_), c1 = std::min(W - p, c + radius_);
        const int n = c1 - c0 + 1;
        distance.resize(n);
        /* The K nearest under (distance, offset), so that ties go to the lower offset and the
           choice is a function of the data alone; kept as a heap whose top is the farthest, which
           most candidates need only be compared with. */
        auto nearer = [](const std::pair<F, int>& a, const std::pair<F, int>& b) {
            return a.first < b.first || (a.first == b.first && a.second < b.second);
        };
        candidates.clear();
        for (int s = 0; s < T_; s++)
            for (int q = r0; q <= r1; q++) {
                const size_t start = (size_t)q * stride_ + (size_t)s * W + c0;
                rowDistances(data + start, patch.data(), distance.data(), n);
                for (int k = 0; k < n; k++) {
                    const std::pair<F, int> candidate(distance[k], (int)(start + k));
                    if ((int)candidates.size() < K_) {
                        candidates.push_back(candidate);
                        std::push_heap(candidates.begin(), candidates.end(), nearer);
                    } else if (nearer(candidate, candidates.front())) {
                        std::pop_heap(candidates.begin(), candidates.end(), nearer);
                        candidates.back() = candidate;
                        std::push_heap(candidates.begin(), candidates.end(), nearer);
                    }
                }
            }
        bool hasSelf = false;
        for (int k = 0; k < K_; k++) {
            members[k] = candidates[k].second;
            hasSelf = hasSelf || members[k] == (int)self;
        }
        if (!hasSelf)  // only where K others are exact copies of it: it takes the farthest's place
            members[0] = (int)self;
        std::sort(members, members + K_);
    }

    /* distance[k] = the squared difference between @p patch and the patch whose top-left pixel is
       @p data + k, for k < n: the patches along one row at once, so the inner loop runs along it. */
    CACTI_ROW_KERNEL void rowDistances(const F* data, const F* patch, F* distance, int n) const
    {
        std::fill(distance, distance + n, F(0));
        for (int i = 0; i < p_; i++) {
            const F* row = data + i * stride_;
            for (int j = 0; j < p_; j++) {
                const F value = patch[i * p_ + j];
                const F* q = row + j;
                for (int k = 0; k < n; k++) {
                    const F e = value - q[k];
                    distance[k] += e * e;
                }
            }
        }
    }

    // The groups whose references start in rows [band·bandRows, (band + 1)·bandRows).
    void denoiseBand(const Volume& v, int band, F fourC, Workspace& w)
    {
        const int nc = (int)colStarts_.size(), n = p_ * p_;
        const F* data = v.data.ptr<F>();
        F* sum = sum_.data.ptr<F>();
        for (int i = 0; i < (int)rowStarts_.size(); i++) {
            if (rowStarts_[i] / bandRows_ != band)
                continue;
            for (int g = i * T_ * nc; g < (i + 1) * T_ * nc; g++) {
                const int* members = &members_[(size_t)g * K_];
                for (int m = 0; m < K_; m++)
                    for (int a = 0; a < p_; a++)
                        for (int b = 0; b < p_; b++)
                            w.Y(a * p_ + b, m) = data[members[m] + a * stride_ + b];
                w.mean = w.Y.rowwise().mean();
                w.Y.colwise() -= w.mean;
                w.G.setZero();
                w.G.template selfadjointView<Eigen::Lower>().rankUpdate(w.Y);
                /* Only the eigenpairs whose values survive the shrinkage are needed, a few of n in
                   most groups: they come from the tridiagonal form, the values by bisection and
                   the vectors by inverse iteration. The largest eigenvalue is at most ||G||_F, so
                   a group below the threshold by that bound (flat parts of the scene, and most
                   groups while σ is large) keeps nothing and needs no tridiagonal form. */
                F frobenius = 0;
                for (int j = 0; j < n; j++) {
                    frobenius += w.G(j, j) * w.G(j, j);
                    for (int i = j + 1; i < n; i++)
                        frobenius += 2 * w.G(i, j) * w.G(i, j);
                }
                // Largest first, so that the orthogonalisation keeps the best-separated vectors whole.
                F values[16 * 16];
                int kept = 0;
                if (frobenius > fourC * fourC) {
                    w.tridiagonal.compute(w.G);
                    w.diagonal = w.tridiagonal.diagonal();
                    w.offDiagonal = w.tridiagonal.subDiagonal();
                    kept = eigenvaluesAbove(w.diagonal, w.offDiagonal, fourC, values);
                }
                if (kept > 0) {
                    tridiagonalEigenvectors(w.diagonal, w.offDiagonal, values, kept, w.V);
                    w.U.noalias() = w.tridiagonal.matrixQ() * w.V;
                    w.B.noalias() = w.U.transpose() * w.Y;
                    for (int k = 0; k < kept; k++)
                        w.B.row(k) *= F(0.5) * (F(1) + std::sqrt(F(1) - fourC / values[k]));
                    w.X.noalias() = w.U * w.B;
                    w.X.colwise() += w.mean;
                } else {
                    w.X = w.mean.replicate(1, K_);
                }
                for (int m = 0; m < K_; m++)
                    for (int a = 0; a < p_; a++) {
                        const size_t start = members[m] + a * stride_;
                        for (int b = 0; b < p_; b++)
                            sum[start + b] += w.X(a * p_ + b, m);
                    }
            }
        }
    }

    const int T_;
    const Size size_;
    const size_t stride_;  // values per image row of the volume: T·W
    const int p_, step_, radius_;
    int K_, bandRows_;
    std::vector<int> rowStarts_, colStarts_;
    std::vector<int> members_;  // K per reference: rows of references, then frames, then columns
    Volume sum_, weight_;  // weight_: the group patches that cover each pixel, from match()
};

class DeSCISolverImpl CV_FINAL : public detail::ParametrizedSolver<DeSCISolver, checkParams>
{
public:
    explicit DeSCISolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto precision, const Mat& y, const Mask& used, detail::IterationMonitor& monitor,
                         detail::Volume& x) { run<decltype(precision)>(y, used, monitor, x); });
    }

    String getName() const CV_OVERRIDE { return "desci"; }
    // The prior's strength is the σ schedule, which no single key sets.
    String getWeightKey() const CV_OVERRIDE { return String(); }
    String getDefaultName() const CV_OVERRIDE { return "cacti_DeSCISolver"; }

private:
    template <typename F>
    void run(const Mat& y, const Mask& mask, detail::IterationMonitor& monitor, detail::Volume& x)
    {
        const int T = mask.frames(), depth = y.depth();
        const detail::MaskSums& sums = maskSums();
        detail::MeasurementProjection<F> gap(y, mask, sums.squares, kept_.projection);
        x.create(T, mask.size(), depth);
        const double scale = detail::intensityScale(detail::stillSceneEstimate(y, sums.open, x));
        detail::GAPTVIterations<F> warmStart(GAPTVSolver::Params(), scale, gap, x, kept_.next, kept_.previous,
                                             kept_.tv.get<F>());
        PatchGroups<F> groups(params_, T, mask.size());
        // The start is part of the set-up, as the still-scene estimate is of the other solvers: an
        // iteration, for the stop criteria and the callback, is one denoising.
        for (int i = 0; i < params_.tvIterations; i++)
            warmStart.step(x, false);
        detail::Volume& projected = kept_.next;
        gap.progress(x);  // the change of the first denoising is from the start
        double sigma = params_.sigmaStart;
        for (int iteration = 0;; iteration++) {
            gap.project(x, projected, params_.accelerated);
            if (iteration % params_.matchPeriod == 0)
                groups.match(projected);
            groups.denoise(projected, x, scale * std::max(sigma, params_.sigmaEnd));
            sigma *= params_.sigmaDecay;
            const Vec2d p = gap.progress(x);
            if (!monitor.next(p[0], p[1], x))
                return;
        }
    }

    // Kept between solves so that no volume is page-faulted in again for each coded image.
    struct Workspace
    {
        detail::Volume next, previous;
        detail::ProjectionBuffers projection;
        detail::PerPrecision<detail::TVWorkspaces> tv;
    } kept_;
};

}  // namespace

Ptr<DeSCISolver> DeSCISolver::create(const DeSCISolver::Params& parameters)
{
    return makePtr<DeSCISolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
