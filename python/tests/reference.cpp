// The C++ side of the Python round-trip test: the scene of test_cacti.py's moving_bar(), solved by
// each solver named on the command line, printing "name psnr iterations" with the PSNR to 1e-9 dB.
#include <opencv2/cacti.hpp>

#include <cstdio>

int main(int argc, char** argv)
{
    using namespace cv;
    const Size size(48, 32);
    const int T = 8;
    std::vector<Mat> frames(T);
    for (int t = 0; t < T; t++) {
        frames[t] = Mat(size, CV_32F, Scalar(40));
        frames[t](Rect(8 + 4 * t, 8, 10, 14)).setTo(220);
    }
    const cacti::Mask mask = cacti::Mask::shiftedNormalized(size, T, 2, 7);
    Mat coded;
    cacti::sense(frames, mask, coded);
    for (int i = 1; i < argc; i++) {
        Ptr<cacti::Solver> solver = cacti::Solver::create(argv[i]);
        std::vector<Mat> x;
        solver->reconstruct(coded, mask, x);
        std::printf("%s %.9f %d\n", argv[i], cacti::videoPSNR(frames, x), solver->getLastReport().iterations);
    }
    return 0;
}
