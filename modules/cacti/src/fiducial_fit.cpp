// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#ifdef CACTI_HAVE_CERES
#include <ceres/ceres.h>
#endif

namespace cv {
namespace cacti {

namespace {

// Rotation and magnification act about the sensor's centre, as in projectMask().
Point2d sensorCentre(Size size)
{
    return Point2d((size.width - 1) / 2.0, (size.height - 1) / 2.0);
}

// The radial term's radius is in units of the half diagonal, so k1 reads as the corners' relative
// displacement whatever the sensor's size.
double halfDiagonal(Size size)
{
    return 0.5 * std::hypot((double)size.width, (double)size.height);
}

int guardOf(int spacing, int arm)
{
    return std::min(arm + 2, (spacing - 1) / 2);
}

double quantile(std::vector<float>& v, double q)
{
    const size_t k = std::min(v.size() - 1, (size_t)(q * (v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
}

/* The capture as transmission: about 0 where the mask is closed, 1 where it is open, whatever the
   gain, offset and depth of the capture. Pixel integration of a misregistered mask leaves many
   pixels between the two, but runs of closed cells leave enough dark ones for the 2% quantile, and
   among the pixels brighter than half way to the top, the fully open ones are the brightest tenth
   but for noise. Only the contrast checks use this scale; each mark's centroid takes its own dark
   level from its guard. */
Mat normalisedCapture(const Mat& capture)
{
    Mat f;
    capture.convertTo(f, CV_32F);
    std::vector<float> v(f.begin<float>(), f.end<float>());
    const double dark = quantile(v, 0.02), top = quantile(v, 0.999);
    std::vector<float> bright;
    for (float x : v)
        if (x > 0.5 * (dark + top))
            bright.push_back(x);
    const double white = bright.empty() ? dark : quantile(bright, 0.9);
    CV_Check(white - dark, white > dark,
             "the capture has no contrast: it should show the mask lit by a flat white scene");
    f.convertTo(f, CV_32F, 1.0 / (white - dark), -dark / (white - dark));
    return f;
}

/* The dark level around a mark: the median of its window's corners, which lie in the closed guard
   and clear of the cross and its blur. It follows uneven illumination and dark offsets, and the
   median ignores a speck. */
double localDark(const Mat& t, Point centre, int half)
{
    std::vector<float> v;
    for (int dy = -half; dy <= half; dy++)
        for (int dx = -half; dx <= half; dx++)
            if (std::abs(dx) >= 2 && std::abs(dy) >= 2)
                v.push_back(t.at<float>(centre.y + dy, centre.x + dx));
    return v.empty() ? 0.0 : quantile(v, 0.5);
}

// The printed cross in its guard square, as a template for the coarse search.
Mat crossTemplate(int arm, int guard)
{
    Mat t = Mat::zeros(2 * guard + 1, 2 * guard + 1, CV_32F);
    t(Range(guard, guard + 1), Range(guard - arm, guard + arm + 1)).setTo(1.f);
    t(Range(guard - arm, guard + arm + 1), Range(guard, guard + 1)).setTo(1.f);
    return t;
}

/* Centroid of the transmission inside a square window of half-width @p half centred on the current
   estimate, with edge pixels weighted by their overlap. Re-centring the window on its centroid
   converges to the centre of any symmetric mark, and the fractional edges keep the integer pixel
   grid from pulling it (pixel locking). The window lies inside the guard, where the mask is closed
   except for the cross, so noise is the only other content, and it averages to zero. */
bool refineCentroid(const Mat& t, double dark, Point2d& centre, double half, double& mass)
{
    for (int iteration = 0; iteration < 20; iteration++) {
        const int x0 = (int)std::floor(centre.x - half + 0.5), x1 = (int)std::ceil(centre.x + half - 0.5);
        const int y0 = (int)std::floor(centre.y - half + 0.5), y1 = (int)std::ceil(centre.y + half - 0.5);
        if (x0 < 0 || y0 < 0 || x1 >= t.cols || y1 >= t.rows)
            return false;
        auto overlap = [&](int pixel, double middle) {
            return std::max(0.0, std::min(pixel + 0.5, middle + half) - std::max(pixel - 0.5, middle - half));
        };
        double m = 0, mx = 0, my = 0;
        for (int y = y0; y <= y1; y++) {
            const double wy = overlap(y, centre.y);
            const float* row = t.ptr<float>(y);
            for (int x = x0; x <= x1; x++) {
                const double w = wy * overlap(x, centre.x) * (row[x] - dark);
                m += w;
                mx += w * x;
                my += w * y;
            }
        }
        if (!(m > 0))
            return false;
        const Point2d next(mx / m, my / m);
        const double step = std::hypot(next.x - centre.x, next.y - centre.y);
        centre = next;
        mass = m;
        if (step < 1e-5)
            break;
    }
    return true;
}

}  // namespace

Point2d mapMaskPoint(Point2d nominal, Size sensorSize, const MaskGeometry& geometry, double k1)
{
    const Point2d c = sensorCentre(sensorSize);
    const double theta = geometry.rotation * CV_PI / 180.0;
    const double ux = geometry.magnification.x * (nominal.x - c.x),
                 uy = geometry.magnification.y * (nominal.y - c.y);
    const double qx = std::cos(theta) * ux - std::sin(theta) * uy + geometry.shift.x;
    const double qy = std::sin(theta) * ux + std::cos(theta) * uy + geometry.shift.y;
    const double r = halfDiagonal(sensorSize);
    const double f = 1 + k1 * (qx * qx + qy * qy) / (r * r);
    return Point2d(c.x + qx * f, c.y + qy * f);
}

FiducialDetections detectFiducials(InputArray capture, const Mask& design, Point origin, int spacing, int arm,
                                   const MaskGeometry& initialGuess)
{
    CV_Check(capture.channels(), !capture.empty() && capture.channels() == 1,
             "the fiducial capture must be a non-empty single-channel image");
    CV_Check(design.frames(), !design.empty(), "the mask design is empty");
    CV_CheckGE(spacing, 4, "fiducial spacing must be at least 4 cells");
    CV_Check(arm, arm >= 0 && 2 * arm + 1 < spacing,
             "the fiducial cross arm must be >= 0 and shorter than the spacing");
    const Mat t = normalisedCapture(capture.getMat());
    const Size sensor = t.size();
    const Mat plane = design.isShifted() ? design.data() : design.pattern(0);
    const int guard = guardOf(spacing, arm);
    const Mat tmpl = crossTemplate(arm, guard);
    const double scale = std::max(initialGuess.magnification.x, initialGuess.magnification.y);
    // Nearer than half the spacing the right mark is the nearest one; the guard must fit as well.
    const int radius = std::max(1, (int)std::floor(spacing / 2.0 * std::min(1.0, scale)) - guard - 1);
    // Half the cross, half a pixel and a pixel of blur; the guard's edge is a pixel further out.
    const double half = (arm + 1.5) * scale;
    const double reach = (guard + 0.5) * scale + 1;  // the guard square's half size, with its blur
    // A clean mark gives the area of its cells; half of that means a partly covered mark.
    const double cells =
        (arm > 0 ? 4 * arm + 1 : 1) * initialGuess.magnification.x * initialGuess.magnification.y;

    FiducialDetections out;
    out.origin = origin;
    auto inside = [&](Point2d q, double margin) {
        return q.x - margin >= -0.5 && q.y - margin >= -0.5 && q.x + margin <= sensor.width - 0.5 &&
               q.y + margin <= sensor.height - 0.5;
    };
    for (int b = spacing / 2; b < plane.rows; b += spacing)
        for (int a = spacing / 2; a < plane.cols; a += spacing) {
            const Point2d cell(a, b);
            const Point2d predicted = mapMaskPoint(Point2d(a - origin.x, b - origin.y), sensor, initialGuess);
            if (!inside(predicted, 0))
                continue;
            out.expected++;
            if (!inside(predicted, reach)) {
                out.partial.push_back(cell);
                continue;
            }
            // Coarse: the best match of the printed cross near the prediction, to the pixel.
            const Point at((int)std::lround(predicted.x), (int)std::lround(predicted.y));
            const Rect area = Rect(at.x - radius - guard, at.y - radius - guard, 2 * (radius + guard) + 1,
                                   2 * (radius + guard) + 1) &
                              Rect(Point(0, 0), sensor);
            if (area.width < tmpl.cols || area.height < tmpl.rows) {
                out.partial.push_back(cell);
                continue;
            }
            Mat score;
            matchTemplate(t(area), tmpl, score, TM_CCOEFF_NORMED);
            double best = 0;
            Point peak;
            minMaxLoc(score, nullptr, &best, nullptr, &peak);
            Point2d centre(area.x + peak.x + guard, area.y + peak.y + guard);
            // Where nothing matches, the best place is meaningless: it says nothing about the border.
            if (best < 0.6) {
                out.lowContrast.push_back(cell);
                continue;
            }
            if (!inside(centre, reach)) {
                out.partial.push_back(cell);
                continue;
            }
            double mass = 0;
            const Point2d coarse = centre;
            const double dark = localDark(t, Point(centre), std::max(arm + 1, 2));
            const bool converged = refineCentroid(t, dark, centre, half, mass);
            // A mark that is dim, too bright (a defect or a bright speck in its guard) or that the
            // window walks off is not measured: a wrong position would only pull the fit.
            if (!converged || mass < 0.5 * cells || mass > 1.5 * cells ||
                std::hypot(centre.x - coarse.x, centre.y - coarse.y) > 1.5) {
                out.lowContrast.push_back(cell);
                continue;
            }
            out.positions.push_back(centre);
            out.design.push_back(cell);
        }
    out.report =
        format("%d fiducials expected in view, %d found; dropped %d partial at the border, %d missing, "
               "occluded or of low contrast",
               out.expected, (int)out.positions.size(), (int)out.partial.size(), (int)out.lowContrast.size());
    return out;
}

#ifdef CACTI_HAVE_CERES

namespace {

/* One mark's residual: where the model puts its design cell, minus where it was found, in pixels.
   Parameters: θ (radians), t (px), s, and k1, as in mapMaskPoint(). */
struct FiducialResidual
{
    FiducialResidual(Point2d nominal, Point2d observed, Point2d centre, double radius)
        : px(nominal.x - centre.x), py(nominal.y - centre.y), ox(observed.x - centre.x),
          oy(observed.y - centre.y), inverseRadius2(1.0 / (radius * radius))
    {
    }

    template <typename T>
    bool operator()(const T* theta, const T* shift, const T* scale, const T* k1, T* residual) const
    {
        const T ux = scale[0] * px, uy = scale[1] * py;
        const T c = cos(theta[0]), s = sin(theta[0]);
        const T qx = c * ux - s * uy + shift[0], qy = s * ux + c * uy + shift[1];
        const T f = T(1) + k1[0] * (qx * qx + qy * qy) * inverseRadius2;
        residual[0] = qx * f - ox;
        residual[1] = qy * f - oy;
        return true;
    }

    double px, py, ox, oy, inverseRadius2;
};

struct Parameters
{
    double theta[1] = {0}, shift[2] = {0, 0}, scale[2] = {1, 1}, k1[1] = {0};
};

double residualLength(const FiducialResidual& r, const Parameters& p)
{
    double e[2];
    r(p.theta, p.shift, p.scale, p.k1, e);
    return std::hypot(e[0], e[1]);
}

// Solves over the marks @p use with the loss @p loss (null: plain least squares); returns the summary.
ceres::Solver::Summary solve(const std::vector<FiducialResidual>& marks, const std::vector<uchar>& use,
                             Parameters& p, ceres::LossFunction* loss, const GeometryFitOptions& options,
                             ceres::Problem* keep = nullptr)
{
    ceres::Problem local;
    ceres::Problem& problem = keep ? *keep : local;
    for (size_t i = 0; i < marks.size(); i++) {
        if (!use[i])
            continue;
        auto* cost =
            new ceres::AutoDiffCostFunction<FiducialResidual, 2, 1, 2, 2, 1>(new FiducialResidual(marks[i]));
        // The problem owns the loss and deletes it once, however many blocks share it.
        problem.AddResidualBlock(cost, loss, p.theta, p.shift, p.scale, p.k1);
    }
    if (!options.radialDistortion)
        problem.SetParameterBlockConstant(p.k1);
    ceres::Solver::Options solverOptions;
    solverOptions.linear_solver_type = ceres::DENSE_QR;
    solverOptions.max_num_iterations = options.maxIterations;
    solverOptions.logging_type = ceres::SILENT;
    solverOptions.minimizer_progress_to_stdout = false;
    solverOptions.function_tolerance = 1e-12;
    solverOptions.parameter_tolerance = 1e-12;
    solverOptions.gradient_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions, &problem, &summary);
    return summary;
}

}  // namespace

GeometryFit fitMaskGeometry(const FiducialDetections& detections, Size sensorSize,
                            const GeometryFitOptions& options)
{
    CV_CheckEQ(detections.positions.size(), detections.design.size(),
               "each fiducial detection needs its design cell");
    CV_Check(sensorSize.width, sensorSize.width > 0 && sensorSize.height > 0,
             "the sensor size must be positive");
    CV_Check(options.lossScale, options.lossScale > 0, "the loss scale must be positive");
    CV_CheckGE(options.maxIterations, 1, "maxIterations must be at least 1");
    const int parameters = options.radialDistortion ? 6 : 5;
    const int n = (int)detections.positions.size();
    if (n < parameters)
        CV_Error_(
            Error::StsBadArg,
            ("the mask geometry has %d parameters but only %d fiducials were found: too few to fit them; "
             "check the capture, the fiducial spacing and the initial guess",
             parameters, n));

    const Point2d c = sensorCentre(sensorSize);
    std::vector<FiducialResidual> marks;
    for (int i = 0; i < n; i++) {
        const Point2d cell = detections.design[i];
        marks.emplace_back(Point2d(cell.x - detections.origin.x, cell.y - detections.origin.y),
                           detections.positions[i], c, halfDiagonal(sensorSize));
    }

    /* A convex start (Huber, wide) brings the parameters near the bulk of the marks from any start;
       the Cauchy loss then stops outliers from pulling; the outliers it exposes are left out of a
       last plain least-squares fit, whose Jacobian gives an honest covariance. */
    Parameters p;
    std::vector<uchar> use(n, 1);
    solve(marks, use, p, new ceres::HuberLoss(4 * options.lossScale), options);
    solve(marks, use, p, new ceres::CauchyLoss(options.lossScale), options);

    std::vector<double> lengths(n);
    for (int i = 0; i < n; i++)
        lengths[i] = residualLength(marks[i], p);
    double threshold = options.outlierThreshold;
    if (threshold <= 0) {
        std::vector<double> sorted = lengths;
        std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
        // The median length of an isotropic 2-D Gaussian residual is 1.1774 σ.
        threshold = std::max(0.05, 5 * sorted[n / 2] / 1.1774);
    }
    int inliers = 0;
    for (int i = 0; i < n; i++) {
        use[i] = lengths[i] <= threshold;
        inliers += use[i];
    }

    GeometryFit fit;
    fit.inliers = inliers;
    fit.outliers = n - inliers;
    std::vector<String> problems;
    if (inliers < parameters) {
        problems.push_back(
            format("only %d of %d fiducials agree within %.3g px, fewer than the %d parameters", inliers, n,
                   threshold, parameters));
    } else {
        ceres::Problem problem;
        const ceres::Solver::Summary summary = solve(marks, use, p, nullptr, options, &problem);
        fit.finalCost = summary.final_cost;
        if (!summary.IsSolutionUsable())
            problems.push_back("Ceres found no usable solution: " + summary.message);

        ceres::Covariance::Options covarianceOptions;
        // A handful of parameters: the dense SVD is cheap and says when they are not all determined.
        covarianceOptions.algorithm_type = ceres::DENSE_SVD;
        ceres::Covariance covariance(covarianceOptions);
        std::vector<std::pair<const double*, const double*>> blocks = {
            {p.theta, p.theta}, {p.shift, p.shift}, {p.scale, p.scale}};
        if (options.radialDistortion)
            blocks.emplace_back(p.k1, p.k1);
        // Ceres' covariance assumes unit residual variance; the inliers' own variance scales it.
        const double dof = 2.0 * inliers - parameters;
        const double variance = dof > 0 ? 2 * summary.final_cost / dof : 0;
        if (covariance.Compute(blocks, &problem)) {
            double theta[1], shift[4], scale[4], k1[1] = {0};
            covariance.GetCovarianceBlock(p.theta, p.theta, theta);
            covariance.GetCovarianceBlock(p.shift, p.shift, shift);
            covariance.GetCovarianceBlock(p.scale, p.scale, scale);
            if (options.radialDistortion)
                covariance.GetCovarianceBlock(p.k1, p.k1, k1);
            fit.sigmaRotation = std::sqrt(variance * theta[0]) * 180.0 / CV_PI;
            fit.sigmaShift = Point2d(std::sqrt(variance * shift[0]), std::sqrt(variance * shift[3]));
            fit.sigmaMagnification = Point2d(std::sqrt(variance * scale[0]), std::sqrt(variance * scale[3]));
            fit.sigmaK1 = std::sqrt(variance * k1[0]);
            const double all[] = {fit.sigmaRotation,        fit.sigmaShift.x,         fit.sigmaShift.y,
                                  fit.sigmaMagnification.x, fit.sigmaMagnification.y, fit.sigmaK1};
            for (double s : all)
                if (!std::isfinite(s)) {
                    problems.push_back("the covariance is not finite");
                    break;
                }
        } else {
            problems.push_back("the covariance could not be computed: the fiducials do not determine every "
                               "parameter (too few, or all on one line)");
        }
    }

    fit.geometry.rotation = p.theta[0] * 180.0 / CV_PI;
    fit.geometry.shift = Point2d(p.shift[0], p.shift[1]);
    fit.geometry.magnification = Point2d(p.scale[0], p.scale[1]);
    fit.k1 = p.k1[0];
    fit.residuals.resize(n);
    fit.inlierMask = use;
    double sum2 = 0;
    for (int i = 0; i < n; i++) {
        fit.residuals[i] = residualLength(marks[i], p);
        if (use[i])
            sum2 += fit.residuals[i] * fit.residuals[i];
    }
    fit.rmsResidual = inliers > 0 ? std::sqrt(sum2 / inliers) : 0;
    if (inliers >= parameters && fit.rmsResidual > options.maxRmsResidual)
        problems.push_back(
            format("the RMS residual %.3g px exceeds %.3g px", fit.rmsResidual, options.maxRmsResidual));
    if (fit.outliers * 2 > n)
        problems.push_back(format("%d of %d fiducials are outliers", fit.outliers, n));
    fit.usable = problems.empty();
    String message =
        format("%d inliers, %d outliers, RMS residual %.4f px", inliers, fit.outliers, fit.rmsResidual);
    for (const String& s : problems)
        message += "; " + s;
    fit.message = fit.usable ? "usable: " + message : "not usable: " + message;
    return fit;
}

#else

GeometryFit fitMaskGeometry(const FiducialDetections&, Size, const GeometryFitOptions&)
{
    CV_Error(Error::StsNotImplemented,
             "fitMaskGeometry needs Ceres, and this build of cv::cacti was made without it: install Ceres "
             "(Debian: libceres-dev) and rebuild");
}

#endif

Mask predictMasks(const Mask& design, Size sensorSize, Point origin, const GeometryFit& fit,
                  const StageMotion& motion, double edgeBlurSigma, int areaSamples)
{
    CV_Check(fit.usable, fit.usable, "the geometry fit is not usable; see its message");
    // At the corners the radial term moves a point by k1 half diagonals.
    const double cornerShift = std::abs(fit.k1) * halfDiagonal(sensorSize);
    CV_Check(cornerShift, cornerShift <= 0.05,
             "the fit's radial term moves the corners by more than 0.05 px, which projectMask cannot render");
    return projectMask(design, sensorSize, origin, fit.geometry, motion, edgeBlurSigma, areaSamples);
}

}  // namespace cacti
}  // namespace cv
