// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_DNN_DENOISER_HPP
#define OPENCV_CACTI_DNN_DENOISER_HPP

#include <opencv2/cacti/denoiser.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A trained network as the denoiser, run by OpenCV's dnn module (any file
cv::dnn::readNet reads: ONNX, and the other formats it knows).

All T frames go through the network in one batch. Its input is (T, C, H, W), and the C channels
of item t are, in order, the Params::window frames centred on frame t (reflected at the first and
last frames: t − 1 stands in for t + 1 beyond the last, as NLMDenoiser's window does) and then,
with Params::noiseMap, a map that holds σ at every pixel. Its output must be (T, 1, H, W): item
t is frame t denoised. A window of 1 with a map is FFDNet's layout for grey frames; a window of 5
with a map is FastDVDnet's.

Networks are trained on data in a fixed range, while a solver's frames come in whatever units
the measurements are in. The frames (and σ with them) are therefore multiplied by
Params::range / p before the network and divided by it after, p being the largest magnitude of
the T frames; a network trained on frames in 0..1 takes the default range 1. The network computes
in float32 whatever the frames' depth, and a network that returns a non-finite value is an error.
*/
class CV_EXPORTS_W DnnDenoiser : public Denoiser
{
public:
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();
        //! The network's file (key model). Empty: none yet, and denoise() says so.
        CV_PROP_RW String model;
        //! Frames per input, odd and at least 1 (key window).
        CV_PROP_RW int window;
        //! Whether a σ map follows the frames as the input's last channel (key noise_map).
        CV_PROP_RW bool noiseMap;
        //! The value the frames' largest magnitude is scaled to for the network, > 0 (key range).
        CV_PROP_RW double range;

        /* Strict: a key this class does not write, or a value of the wrong kind, throws naming it.
           Reading names a new model; it is loaded when the Params are given to the denoiser. */
        void read(const FileNode& node);
        void write(FileStorage& fs) const;
    };

    /** @brief Loads Params::model, if any. Throws cv::Exception naming the file when it cannot be
    read as a network, and for parameters out of range. */
    CV_WRAP static Ptr<DnnDenoiser> create(const DnnDenoiser::Params& parameters = DnnDenoiser::Params());

    CV_WRAP virtual DnnDenoiser::Params getParams() const = 0;
    //! Loads the new model when it names another file; on an exception the denoiser is unchanged.
    CV_WRAP virtual void setParams(const DnnDenoiser::Params& parameters) = 0;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
