// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_DENOISER_HPP
#define OPENCV_CACTI_DENOISER_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A video denoiser, the prior of a plug-and-play solver (PnPGAPSolver).

It denoises the T frames of one estimate at once, so that it may use temporal redundancy. Any
denoiser plugs in by deriving from this class: a deep or low-rank one needs no change to the solver.
*/
class CV_EXPORTS_W Denoiser : public Algorithm
{
public:
    /** @brief Denoises T frames.
    @param noisy T single-channel frames of one size, CV_32F (or CV_64F).
    @param clean T frames of the same size and depth.
    @param sigma the noise's standard deviation, in the frames' units; > 0.
    */
    CV_WRAP virtual void denoise(InputArrayOfArrays noisy, OutputArrayOfArrays clean, double sigma) = 0;

    /** @brief The key of this denoiser's parameters that must be set before denoise() can run
    ("model" for a DnnDenoiser without a network), or an empty string. */
    CV_WRAP virtual String getMissingKey() const { return String(); }
};

/** @brief Total-variation denoising (ROF), by Chambolle's dual projection:
\f$\min_u \tfrac12\|u - f\|^2 + w\,\mathrm{TV}(u)\f$ with \f$w\f$ = Params::weightPerSigma · σ.
*/
class CV_EXPORTS_W TVDenoiser : public Denoiser
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();
        //! TV weight w per unit of σ (> 0).
        CV_PROP_RW double weightPerSigma;
        //! Dual iterations per call (≥ 1).
        CV_PROP_RW int iterations;
        //! Weight of the time axis in the TV; 0 denoises each frame on its own (2-D TV).
        CV_PROP_RW double temporalWeight;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };
    CV_WRAP static Ptr<TVDenoiser> create(const TVDenoiser::Params& parameters = TVDenoiser::Params());
};

/** @brief Non-local means over neighbouring frames, in the frames' own float depth.

Each pixel becomes the weighted mean of the pixels in its search window, in the temporalWindow
frames centred on its own; a candidate weighs exp(−d / h²), d being the mean squared difference
of the templateWindow × templateWindow patches around the two, and h = hPerSigma·σ. This is the
weighting of cv::fastNlMeansDenoisingMulti, computed on the values as they are rather than on
8-bit copies, so the result scales with the input and a CV_64F call is a float64 reference for a
CV_32F one. Frames are extended by reflection (BORDER_REFLECT_101) at their edges, and the
temporal window narrows at the first and last frames so that it stays centred.
*/
class CV_EXPORTS_W NLMDenoiser : public Denoiser
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();
        //! Filter strength h per unit of σ (> 0).
        CV_PROP_RW double hPerSigma;
        //! Odd number of frames searched around each frame (1 = single-frame NLM).
        CV_PROP_RW int temporalWindow;
        //! Patch side in pixels (odd).
        CV_PROP_RW int templateWindow;
        //! Search window side in pixels (odd).
        CV_PROP_RW int searchWindow;

        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };
    CV_WRAP static Ptr<NLMDenoiser> create(const NLMDenoiser::Params& parameters = NLMDenoiser::Params());
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
