// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/quality.hpp>

namespace cv {
namespace cacti {

namespace {

const double kMaxPSNR = 100.0;

template <typename Metric>
double meanOverFrames(InputArrayOfArrays reference, InputArrayOfArrays reconstruction, double peak,
                      OutputArray perFrame, const Metric& metric)
{
    CV_Check(peak, peak > 0 && std::isfinite(peak), "the quality peak (data range) must be positive");
    const int n = (int)reference.total();
    CV_CheckGT(n, 0, "the reference video has no frames");
    CV_CheckEQ((int)reconstruction.total(), n,
               "the reconstruction must have as many frames as the reference");
    Mat values(1, n, CV_64F);
    for (int i = 0; i < n; i++) {
        const Mat ref = reference.getMat(i), rec = reconstruction.getMat(i);
        CV_Check(ref.cols, !ref.empty(), "a reference frame is empty");
        CV_CheckEQ(ref.channels(), 1, "quality is computed on single-channel frames");
        CV_CheckEQ(rec.channels(), 1, "quality is computed on single-channel frames");
        CV_CheckEQ(rec.size(), ref.size(), "reconstructed frames must have the reference's size");
        Mat a, b;
        ref.convertTo(a, CV_32F);
        rec.convertTo(b, CV_32F);
        values.at<double>(i) = metric(a, b);
    }
    if (perFrame.needed())
        values.copyTo(perFrame);
    return mean(values)[0];
}

}  // namespace

double videoPSNR(InputArrayOfArrays reference, InputArrayOfArrays reconstruction, double peak,
                 OutputArray perFrame)
{
    return meanOverFrames(reference, reconstruction, peak, perFrame, [peak](const Mat& a, const Mat& b) {
        // cv::quality gives +Inf for identical frames; a cap keeps means and tables finite.
        return std::min(quality::QualityPSNR::compute(a, b, noArray(), peak)[0], kMaxPSNR);
    });
}

double videoSSIM(InputArrayOfArrays reference, InputArrayOfArrays reconstruction, double peak,
                 OutputArray perFrame)
{
    // QualitySSIM's constants assume a 0..255 range, so frames are brought to it first.
    const double toByteRange = 255.0 / peak;
    return meanOverFrames(
        reference, reconstruction, peak, perFrame, [toByteRange](const Mat& a, const Mat& b) {
            return quality::QualitySSIM::compute(a * toByteRange, b * toByteRange, noArray())[0];
        });
}

}  // namespace cacti
}  // namespace cv
