// Uses the installed cv::cacti: codes a moving bar with a shifted mask, checks the adjoint identity
// <Φx, y> = <x, Φᵀy>, and reconstructs with GAP-TV, which must beat the normalized adjoint.
#include <opencv2/cacti.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

int main()
{
    using namespace cv;
    const Size size(48, 32);
    const int T = 6;
    const cacti::Mask mask = cacti::Mask::shiftedNormalized(size, T, 2, 7);
    std::vector<Mat> frames(T);
    for (int t = 0; t < T; t++) {
        frames[t] = Mat(size, CV_32F, Scalar(40));
        rectangle(frames[t], Rect(8 + 4 * t, 8, 10, 14), Scalar(220), FILLED);
    }
    Mat coded;
    cacti::sense(frames, mask, coded);

    RNG rng(1);
    std::vector<Mat> x(T);
    for (Mat& f : x) {
        f.create(size, CV_32F);
        rng.fill(f, RNG::UNIFORM, -1.0, 1.0);
    }
    Mat y(size, CV_32F), phiX;
    rng.fill(y, RNG::UNIFORM, -1.0, 1.0);
    std::vector<Mat> adjoint;
    cacti::sense(x, mask, phiX);
    cacti::senseAdjoint(y, mask, adjoint);
    double left = phiX.dot(y), right = 0;
    for (int t = 0; t < T; t++)
        right += x[t].dot(adjoint[t]);
    const double mismatch = std::abs(left - right) / std::max(std::abs(left), 1e-12);

    std::vector<Mat> baseline, solved;
    cacti::normalizedAdjoint(coded, mask, baseline);
    cacti::Solver::create("gaptv")->reconstruct(coded, mask, solved);
    const double psnrBaseline = cacti::videoPSNR(frames, baseline), psnr = cacti::videoPSNR(frames, solved);
    std::printf("solvers: %zu; adjoint mismatch %.2e; PSNR: normalized adjoint %.2f dB, gaptv %.2f dB\n",
                cacti::Solver::names().size(), mismatch, psnrBaseline, psnr);
    return mismatch < 1e-5 && psnr > psnrBaseline + 3 ? 0 : 1;
}
