// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "nlm.hpp"
#include "parameters.hpp"
#include "tv.hpp"

namespace cv {
namespace cacti {

namespace {

// T frames of one size and a float depth, as a Volume.
detail::Volume framesToVolume(InputArrayOfArrays frames)
{
    CV_Check(frames.kind(), frames.isMatVector() || frames.isVector(), "frames must be a std::vector<cv::Mat>");
    const int T = (int)frames.total();
    CV_CheckGE(T, 1, "the denoiser needs at least one frame");
    const Mat first = frames.getMat(0);
    CV_Check(first.type(), first.type() == CV_32FC1 || first.type() == CV_64FC1,
             "frames to denoise must be CV_32FC1 or CV_64FC1");
    detail::Volume v(T, first.size(), first.depth());
    for (int t = 0; t < T; t++) {
        const Mat f = frames.getMat(t);
        CV_CheckEQ(f.size(), first.size(), "all frames to denoise must have the same size");
        CV_CheckEQ(f.type(), first.type(), "all frames to denoise must have the same type");
        f.copyTo(v.frame(t));
    }
    return v;
}

void checkSigma(double sigma)
{
    CV_Check(sigma, sigma > 0 && std::isfinite(sigma), "the denoiser's sigma must be finite and > 0");
}

class TVDenoiserImpl CV_FINAL : public TVDenoiser
{
public:
    explicit TVDenoiserImpl(const Params& p) : params_(p)
    {
        CV_Check(p.weightPerSigma, p.weightPerSigma > 0 && std::isfinite(p.weightPerSigma),
                 "TVDenoiser weightPerSigma must be finite and > 0 (key weight_per_sigma)");
        CV_CheckGE(p.iterations, 1, "TVDenoiser iterations must be at least 1");
        CV_Check(p.temporalWeight, p.temporalWeight >= 0 && std::isfinite(p.temporalWeight),
                 "TVDenoiser temporalWeight must be finite and >= 0 (key temporal_weight)");
    }

    void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) CV_OVERRIDE
    {
        checkSigma(sigma);
        const detail::Volume f = framesToVolume(noisy);
        detail::Volume u;
        detail::denoiseTV(f, u, params_.weightPerSigma * sigma, params_.temporalWeight, params_.iterations);
        detail::fromVolume(u, clean);
    }

    String getDefaultName() const CV_OVERRIDE { return "cacti_TVDenoiser"; }

private:
    Params params_;
};

class NLMDenoiserImpl CV_FINAL : public NLMDenoiser
{
public:
    explicit NLMDenoiserImpl(const Params& p) : params_(p)
    {
        CV_Check(p.hPerSigma, p.hPerSigma > 0 && std::isfinite(p.hPerSigma), "NLMDenoiser hPerSigma must be finite and > 0 (key h_per_sigma)");
        for (int w : {p.temporalWindow, p.templateWindow, p.searchWindow})
            CV_Check(w, w >= 1 && w % 2 == 1, "NLMDenoiser windows must be odd and >= 1 (keys temporal_window, template_window, search_window)");
    }

    void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) CV_OVERRIDE
    {
        checkSigma(sigma);
        const detail::Volume f = framesToVolume(noisy);
        detail::Volume u;
        detail::nonLocalMeans(f, u, params_.hPerSigma * sigma, params_.temporalWindow, params_.templateWindow,
                              params_.searchWindow);
        detail::fromVolume(u, clean);
    }

    String getDefaultName() const CV_OVERRIDE { return "cacti_NLMDenoiser"; }

private:
    Params params_;
};

}  // namespace

TVDenoiser::Params::Params() : weightPerSigma(1.0), iterations(10), temporalWeight(0.5) {}

void TVDenoiser::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "TVDenoiser");
    if (!node["weight_per_sigma"].empty())
        node["weight_per_sigma"] >> weightPerSigma;
    if (!node["iterations"].empty())
        node["iterations"] >> iterations;
    if (!node["temporal_weight"].empty())
        node["temporal_weight"] >> temporalWeight;
}

void TVDenoiser::Params::write(FileStorage& fs) const
{
    fs << "weight_per_sigma" << weightPerSigma << "iterations" << iterations << "temporal_weight" << temporalWeight;
}

Ptr<TVDenoiser> TVDenoiser::create(const TVDenoiser::Params& parameters)
{
    return makePtr<TVDenoiserImpl>(parameters);
}

NLMDenoiser::Params::Params() : hPerSigma(1.0), temporalWindow(3), templateWindow(5), searchWindow(11) {}

void NLMDenoiser::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "NLMDenoiser");
    if (!node["h_per_sigma"].empty())
        node["h_per_sigma"] >> hPerSigma;
    if (!node["temporal_window"].empty())
        node["temporal_window"] >> temporalWindow;
    if (!node["template_window"].empty())
        node["template_window"] >> templateWindow;
    if (!node["search_window"].empty())
        node["search_window"] >> searchWindow;
}

void NLMDenoiser::Params::write(FileStorage& fs) const
{
    fs << "h_per_sigma" << hPerSigma << "temporal_window" << temporalWindow;
    fs << "template_window" << templateWindow << "search_window" << searchWindow;
}

Ptr<NLMDenoiser> NLMDenoiser::create(const NLMDenoiser::Params& parameters)
{
    return makePtr<NLMDenoiserImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
