// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "dct_basis.hpp"
#include "iteration_monitor.hpp"
#include "parameters.hpp"

namespace cv {
namespace cacti {

L1LSSolver::Params::Params()
    : lambda(0.01), dctMode(FISTASolver::DCT_BLOCKWISE), blockSize(32), temporalDCT(true), cgIterations(50),
      stop(40, 1e-4, 0.0)
{
}

void L1LSSolver::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "solver l1ls");
    if (!node["lambda"].empty())
        node["lambda"] >> lambda;
    detail::readChoice<int>(node, "dct_mode", "L1_LS",
                            {{"blockwise", FISTASolver::DCT_BLOCKWISE}, {"framewise", FISTASolver::DCT_FRAMEWISE}},
                            dctMode);
    if (!node["block_size"].empty())
        node["block_size"] >> blockSize;
    if (!node["temporal_dct"].empty())
        temporalDCT = (int)node["temporal_dct"] != 0;
    if (!node["cg_iterations"].empty())
        node["cg_iterations"] >> cgIterations;
    cacti::read(node["stop"], stop, stop);
}

void L1LSSolver::Params::write(FileStorage& fs) const
{
    fs << "lambda" << lambda;
    fs << "dct_mode" << (dctMode == FISTASolver::DCT_FRAMEWISE ? "framewise" : "blockwise");
    fs << "block_size" << blockSize;
    fs << "temporal_dct" << (int)temporalDCT;
    fs << "cg_iterations" << cgIterations;
    fs << "stop" << stop;
}

namespace {

using detail::Volume;

void checkParams(const L1LSSolver::Params& p)
{
    CV_Check(p.lambda, p.lambda >= 0 && std::isfinite(p.lambda), "L1_LS lambda must be finite and >= 0");
    CV_Check(p.dctMode, p.dctMode == FISTASolver::DCT_BLOCKWISE || p.dctMode == FISTASolver::DCT_FRAMEWISE,
             "L1_LS dctMode must be DCT_BLOCKWISE or DCT_FRAMEWISE (key dct_mode)");
    CV_Check(p.blockSize, p.blockSize >= 2 && p.blockSize <= detail::kMaxBlockSize,
             "L1_LS blockSize must be in [2, 64] (key block_size)");
    CV_CheckGE(p.cgIterations, 1, "L1_LS cgIterations must be at least 1 (key cg_iterations)");
    detail::checkStopCriteria(p.stop);
}

/* L1_LS (Kim et al. 2007) on ½‖y − Aα‖² + λ‖α‖₁, A = ΦΨᵀ, in double. The barrier problem
       minimise  φ(α, u) = t (½‖Aα − y‖² + λ Σu) − Σ log(u + α) − Σ log(u − α)
   is taken by Newton steps: eliminating Δu leaves (t AᵀA + d₁ − d₂²/d₁) Δα = −g_α + (d₂/d₁) g_u,
   which PCG solves with the diagonal preconditioner t·τ + d₁ − d₂²/d₁, τ = mean M² standing in for
   diag(AᵀA) (ΦᵀΦ is M_t² on its diagonal, and an orthonormal Ψ spreads it evenly). A step of at
   least ½ raises t to min(2nμ/η, μt), η the duality gap of the dual point ν = s(Aα − y),
   s = min(λ / ‖Aᵀ(Aα − y)‖_∞, 1), which is feasible by construction: ‖Aᵀν‖_∞ ≤ λ. */
class L1LS
{
public:
    L1LS(const Mat& coded, const Mask& mask, const detail::MaskSums& sums, const L1LSSolver::Params& params)
        : m_(mask), open_(sums.open), T_(mask.frames()), size_(mask.size()), params_(params),
          basis_(size_, T_, params.dctMode == FISTASolver::DCT_BLOCKWISE, params.blockSize, params.temporalDCT)
    {
        coded.convertTo(y_, CV_64F);
        const detail::L1Scales scales(y_, sums);
        yNorm_ = scales.yNorm;
        lambda_ = params.lambda * scales.lipschitz * scales.intensity;
        tau_ = sum(scales.gram)[0] / ((double)size_.area() * T_);
    }

    void solve(detail::IterationMonitor& monitor, Volume& x)
    {
        x.create(T_, size_, CV_64F);
        // FISTA's start, and the λ = 0 answer.
        detail::stillSceneEstimate(y_, open_, x);
        // y = 0, a shut mask, or λ = 0 (the still scene fits y exactly): nothing to iterate.
        if (!(yNorm_ > 0) || !(tau_ > 0) || !(lambda_ > 0)) {
            if (!(yNorm_ > 0) || !(tau_ > 0))
                x.setTo(0);
            monitor.converged();
            return;
        }
        const double n = (double)T_ * size_.area(), mu = 2;
        Volume alpha = copy(x), u, step, stepU, grad, gradU, d1, d2, work;
        basis_.forward(alpha);
        u.create(T_, size_, CV_64F);
        {
            double largest = 0;
            minMaxLoc(abs(alpha.data), nullptr, &largest);
            u.data = abs(alpha.data) + std::max(0.1 * largest, 1e-12);
        }
        double t = std::min(std::max(1.0, 1.0 / lambda_), 2 * n / 1e-3), stepLength = 0;
        Mat residual, aStep;
        for (;;) {
            applyA(alpha, residual, x);  // x = Ψᵀα, the iterate's frames
            residual -= y_;
            applyAt(residual, grad);  // Aᵀ(Aα − y)
            double gradMax = 0;
            minMaxLoc(abs(grad.data), nullptr, &gradMax);
            const double s = gradMax > lambda_ ? lambda_ / gradMax : 1.0;
            const double rr = residual.dot(residual);
            const double primal = 0.5 * rr + lambda_ * norm(alpha.data, NORM_L1);
            const double dual = -0.5 * s * s * rr - s * residual.dot(y_);
            const double gap = primal - dual;
            const double relativeGap = gap / std::max(std::abs(dual), 1e-300);
            if (!monitor.next(std::sqrt(rr) / yNorm_, std::max(relativeGap, 0.0), x))
                return;
            if (stepLength >= 0.5)
                t = std::max(std::min(2 * n * mu / std::max(gap, 1e-300), mu * t), t);

            // The barrier's gradient and Hessian: q₁ = 1/(u + α), q₂ = 1/(u − α).
            Mat q1, q2;
            divide(1.0, u.data + alpha.data, q1);
            divide(1.0, u.data - alpha.data, q2);
            grad.data = t * grad.data - q1 + q2;
            gradU.data = t * lambda_ - q1 - q2;
            const Mat s1 = q1.mul(q1), s2 = q2.mul(q2);
            d1.data = s1 + s2;
            d2.data = s1 - s2;
            Mat ratio, reduced;
            divide(d2.data, d1.data, ratio);
            reduced = d1.data - d2.data.mul(ratio);  // d₁ − d₂²/d₁
            Mat rhs = -grad.data + ratio.mul(gradU.data);
            const double cgTolerance = std::min(0.1, 0.1 * relativeGap);
            conjugateGradients(rhs, reduced, t, cgTolerance, step, work);
            Mat du;
            divide(-(gradU.data + d2.data.mul(step.data)), d1.data, du);
            stepU.data = du;

            // Backtracking on φ along (Δα, Δu), inside |α| < u.
            applyA(step, aStep, work);
            const double slope = grad.data.dot(step.data) + gradU.data.dot(stepU.data);
            const double phi0 = barrierObjective(residual, Mat(), 0, alpha, u, step, stepU, t);
            stepLength = 1;
            for (int tries = 0;; tries++) {
                const Mat a = alpha.data + stepLength * step.data, b = u.data + stepLength * stepU.data;
                const bool inside = checkRange(b - abs(a), true, nullptr, 1e-300, DBL_MAX);
                if (inside && barrierObjective(residual, aStep, stepLength, alpha, u, step, stepU, t) <=
                                  phi0 + 0.01 * stepLength * slope)
                    break;
                if (tries > 60) {  // no descent left in double: the gap is at its floor
                    monitor.converged();
                    return;
                }
                stepLength *= 0.5;
            }
            alpha.data += stepLength * step.data;
            u.data += stepLength * stepU.data;
        }
    }

private:
    static Volume copy(const Volume& v)
    {
        Volume c(v.frames, v.size, v.depth());
        v.data.copyTo(c.data);
        return c;
    }

    // out = ΦΨᵀα; frames holds Ψᵀα.
    void applyA(const Volume& alpha, Mat& out, Volume& frames) const
    {
        frames.create(T_, size_, CV_64F);
        alpha.data.copyTo(frames.data);
        basis_.inverse(frames);
        detail::forward(frames, m_, out);
    }

    // out = ΨΦᵀr.
    void applyAt(const Mat& r, Volume& out) const
    {
        detail::adjoint(r, m_, out);
        basis_.forward(out);
    }

    // φ at (α + s·Δα, u + s·Δu), from the residual Aα − y and AΔα (empty with s = 0).
    double barrierObjective(const Mat& residual, const Mat& aStep, double s, const Volume& alpha, const Volume& u,
                            const Volume& step, const Volume& stepU, double t) const
    {
        const Mat r = s == 0 ? residual : Mat(residual + s * aStep);
        const Mat a = alpha.data + s * step.data, b = u.data + s * stepU.data;
        Mat barrier;
        log(b.mul(b) - a.mul(a), barrier);
        return t * (0.5 * r.dot(r) + lambda_ * sum(b)[0]) - sum(barrier)[0];
    }

    // (t AᵀA + diag(reduced)) x = rhs by preconditioned conjugate gradients, from x = 0.
    void conjugateGradients(const Mat& rhs, const Mat& reduced, double t, double tolerance, Volume& x,
                            Volume& scratch) const
    {
        x.create(T_, size_, CV_64F);
        x.setTo(0);
        Mat preconditioner;
        divide(1.0, reduced + t * tau_, preconditioner);
        Mat r = rhs.clone(), z = r.mul(preconditioner), p = z.clone();
        double rz = r.dot(z);
        const double rhsNorm = norm(rhs);
        if (!(rhsNorm > 0))
            return;
        Volume pv(T_, size_, CV_64F), hp;
        Mat ap;
        for (int k = 0; k < params_.cgIterations && norm(r) > tolerance * rhsNorm; k++) {
            p.copyTo(pv.data);
            applyA(pv, ap, scratch);
            applyAt(ap, hp);
            const Mat q = t * hp.data + reduced.mul(p);
            const double pq = p.dot(q);
            if (!(pq > 0))
                break;
            const double a = rz / pq;
            x.data += a * p;
            r -= a * q;
            z = r.mul(preconditioner);
            const double rzNext = r.dot(z);
            p = z + (rzNext / rz) * p;
            rz = rzNext;
        }
    }

    const detail::MaskRows m_;
    const Mat open_;  // Σ_t M_t
    const int T_;
    const Size size_;
    const L1LSSolver::Params params_;
    const detail::DCTBasis<double> basis_;
    Mat y_;  // CV_64F
    double yNorm_, lambda_, tau_;
};

class L1LSSolverImpl CV_FINAL : public detail::ParametrizedSolver<L1LSSolver, checkParams>
{
public:
    explicit L1LSSolverImpl(const Params& p) { setParams(p); }

    void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) CV_OVERRIDE
    {
        solveChecked(coded, mask, frames,
                     [&](auto, const Mat& y, const Mask& used, detail::IterationMonitor& monitor, Volume& x) {
                         Volume solved;
                         L1LS(y, used, maskSums(), params_).solve(monitor, solved);
                         x.create(solved.frames, solved.size, y.depth());
                         solved.data.convertTo(x.data, y.depth());
                     });
    }

    String getName() const CV_OVERRIDE { return "l1ls"; }
    String getWeightKey() const CV_OVERRIDE { return "lambda"; }
    String getDefaultName() const CV_OVERRIDE { return "cacti_L1LSSolver"; }
};

}  // namespace

Ptr<L1LSSolver> L1LSSolver::create(const L1LSSolver::Params& parameters)
{
    return makePtr<L1LSSolverImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
