// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/cacti/dnn_denoiser.hpp>
#include <opencv2/dnn.hpp>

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

/* The parameters of a denoiser whose public class has Params: kept, written, and read whole
   (a copy is read and checked before it replaces them). @p Check throws for a bad Params. */
template <class Interface, void (*Check)(const typename Interface::Params&)>
class ParametrizedDenoiser : public Interface
{
public:
    using Params = typename Interface::Params;

    explicit ParametrizedDenoiser(const Params& p) : params_(p) { Check(p); }

    void write(FileStorage& fs) const CV_OVERRIDE { params_.write(fs); }
    void read(const FileNode& node) CV_OVERRIDE
    {
        Params p = params_;
        p.read(node);
        Check(p);
        params_ = p;
    }

protected:
    Params params_;
};

void checkTV(const TVDenoiser::Params& p)
{
    CV_Check(p.weightPerSigma, p.weightPerSigma > 0 && std::isfinite(p.weightPerSigma),
             "TVDenoiser weightPerSigma must be finite and > 0 (key weight_per_sigma)");
    CV_CheckGE(p.iterations, 1, "TVDenoiser iterations must be at least 1");
    CV_Check(p.temporalWeight, p.temporalWeight >= 0 && std::isfinite(p.temporalWeight),
             "TVDenoiser temporalWeight must be finite and >= 0 (key temporal_weight)");
}

class TVDenoiserImpl CV_FINAL : public ParametrizedDenoiser<TVDenoiser, checkTV>
{
public:
    using ParametrizedDenoiser::ParametrizedDenoiser;

    void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) CV_OVERRIDE
    {
        checkSigma(sigma);
        const detail::Volume f = framesToVolume(noisy);
        detail::Volume u;
        detail::denoiseTV(f, u, params_.weightPerSigma * sigma, params_.temporalWeight, params_.iterations);
        detail::fromVolume(u, clean);
    }

    String getDefaultName() const CV_OVERRIDE { return "cacti_TVDenoiser"; }
};

void checkNLM(const NLMDenoiser::Params& p)
{
    CV_Check(p.hPerSigma, p.hPerSigma > 0 && std::isfinite(p.hPerSigma), "NLMDenoiser hPerSigma must be finite and > 0 (key h_per_sigma)");
    for (int w : {p.temporalWindow, p.templateWindow, p.searchWindow})
        CV_Check(w, w >= 1 && w % 2 == 1, "NLMDenoiser windows must be odd and >= 1 (keys temporal_window, template_window, search_window)");
}

class NLMDenoiserImpl CV_FINAL : public ParametrizedDenoiser<NLMDenoiser, checkNLM>
{
public:
    using ParametrizedDenoiser::ParametrizedDenoiser;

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
};

class DnnDenoiserImpl CV_FINAL : public DnnDenoiser
{
public:
    explicit DnnDenoiserImpl(const Params& p) { setParams(p); }

    void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) CV_OVERRIDE
    {
        checkSigma(sigma);
        if (net_.empty())
            CV_Error(Error::StsError, "DnnDenoiser has no network: set its model (key model)");
        const detail::Volume f = framesToVolume(noisy);
        const int T = f.frames, H = f.size.height, W = f.size.width, K = params_.window;
        const int channels = K + (params_.noiseMap ? 1 : 0);
        const double peak = norm(f.data, NORM_INF);
        if (!(peak > 0)) {  // nothing to scale to the range, and nothing to denoise
            detail::fromVolume(f, clean);
            return;
        }
        const double scale = params_.range / peak;

        const int inShape[] = {T, channels, H, W};
        Mat input(4, inShape, CV_32F);
        for (int t = 0; t < T; t++) {
            for (int k = 0; k < K; k++) {
                Mat plane(H, W, CV_32F, input.ptr<float>(t, k));
                f.frame(reflectedFrame(t + k - K / 2, T)).convertTo(plane, CV_32F, scale);
            }
            if (params_.noiseMap)
                Mat(H, W, CV_32F, input.ptr<float>(t, K)).setTo(Scalar::all(sigma * scale));
        }
        Mat output;
        try {
            net_.setInput(input);
            output = net_.forward();
        } catch (const cv::Exception& e) {
            CV_Error_(Error::StsError, ("DnnDenoiser: the network '%s' failed on an input (%d, %d, %d, %d) "
                                        "(window %d%s): %s",
                                        params_.model.c_str(), T, channels, H, W, K,
                                        params_.noiseMap ? " and a noise map" : ", no noise map", e.err.c_str()));
        }
        const bool shapeOk = output.dims == 4 && output.size[0] == T && output.size[1] == 1 && output.size[2] == H &&
                             output.size[3] == W && output.type() == CV_32F;
        if (!shapeOk) {
            String shape;
            for (int d = 0; d < output.dims; d++)
                shape += (d ? ", " : "") + std::to_string(output.size[d]);
            CV_Error_(Error::StsUnmatchedSizes,
                      ("DnnDenoiser: the network '%s' returned (%s) of type %s for an input (%d, %d, %d, %d); "
                       "it must return float (%d, 1, %d, %d)",
                       params_.model.c_str(), shape.c_str(), typeToString(output.type()).c_str(), T, channels, H, W,
                       T, H, W));
        }
        if (!checkRange(output, true))
            CV_Error_(Error::StsError, ("DnnDenoiser: the network '%s' returned NaN or Inf", params_.model.c_str()));
        clean.create(T, 1, f.depth());
        for (int t = 0; t < T; t++) {
            clean.create(H, W, f.depth(), t);
            Mat out = clean.getMat(t);
            Mat(H, W, CV_32F, (void*)output.ptr<float>(t, 0)).convertTo(out, f.depth(), 1.0 / scale);
        }
    }

    Params getParams() const CV_OVERRIDE { return params_; }

    String getMissingKey() const CV_OVERRIDE { return net_.empty() ? "model" : ""; }

    void setParams(const Params& p) CV_OVERRIDE
    {
        CV_Check(p.window, p.window >= 1 && p.window % 2 == 1, "DnnDenoiser window must be odd and >= 1 (key window)");
        CV_Check(p.range, p.range > 0 && std::isfinite(p.range), "DnnDenoiser range must be finite and > 0 (key range)");
        dnn::Net net = net_;
        if (p.model != params_.model || net.empty())
            net = p.model.empty() ? dnn::Net() : load(p.model);
        net_ = net;
        params_ = p;
    }

    void write(FileStorage& fs) const CV_OVERRIDE { params_.write(fs); }

    void read(const FileNode& node) CV_OVERRIDE
    {
        Params p = params_;
        p.read(node);
        setParams(p);
    }

    String getDefaultName() const CV_OVERRIDE { return "cacti_DnnDenoiser"; }

private:
    // Frame t of T, reflected at both ends (…, 2, 1, [0, 1, …, T − 1], T − 2, …), for any t.
    static int reflectedFrame(int t, int T)
    {
        if (T == 1)
            return 0;
        const int period = 2 * (T - 1);
        t %= period;
        if (t < 0)
            t += period;
        return t < T ? t : period - t;
    }

    static dnn::Net load(const String& model)
    {
        dnn::Net net;
        try {
            net = dnn::readNet(model);
        } catch (const cv::Exception& e) {
            CV_Error_(Error::StsError, ("DnnDenoiser cannot read the network '%s': %s", model.c_str(), e.err.c_str()));
        }
        if (net.empty())
            CV_Error_(Error::StsError, ("DnnDenoiser cannot read the network '%s'", model.c_str()));
        return net;
    }

    Params params_;
    dnn::Net net_;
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

DnnDenoiser::Params::Params() : window(1), noiseMap(true), range(1.0) {}

void DnnDenoiser::Params::read(const FileNode& node)
{
    detail::checkParameters(node, *this, "DnnDenoiser");
    if (!node["model"].empty())
        node["model"] >> model;
    if (!node["window"].empty())
        node["window"] >> window;
    if (!node["noise_map"].empty())
        noiseMap = (int)node["noise_map"] != 0;
    if (!node["range"].empty())
        node["range"] >> range;
}

void DnnDenoiser::Params::write(FileStorage& fs) const
{
    cv::write(fs, "model", model);
    fs << "window" << window << "noise_map" << (int)noiseMap << "range" << range;
}

Ptr<DnnDenoiser> DnnDenoiser::create(const DnnDenoiser::Params& parameters)
{
    return makePtr<DnnDenoiserImpl>(parameters);
}

}  // namespace cacti
}  // namespace cv
