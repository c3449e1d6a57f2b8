// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SIMULATION_HPP
#define OPENCV_CACTI_SIMULATION_HPP

#include <vector>

#include <opencv2/cacti/scene.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A simulated coded-exposure camera looking at a scene, described in OpenCV YAML.

The description (doc/simulation.md lists every key) gives the scene source, the mask design, T,
the exposure, the sensor, and an `effects` list. Each physical effect is opt-in: one that is not
listed is never computed, so a description without effects codes exactly like cv::cacti::sense,
and one with only sensor noise never renders a mask. Listed effects apply in physical order,
whatever their order in the list:

| effect | acts on | parameters |
| --- | --- | --- |
| `fiducials` | the printed design | `every_rows` (cells), `arm` (cells) |
| `mask_misregistration` | where the mask lands | `rotation_deg`, `shift_um` [x, y], `magnification` [x, y] |
| `mask_fabrication_blur` | the printed edges | `sigma_um` (Gaussian PSF σ) |
| `mask_motion_blur` | the stage moves continuously | `samples_per_subframe` |
| `stage_jitter` | the stage's trigger pulses | `sigma_us` (rms timing error) |
| `shot_noise` | photons | none: Poisson in electrons |
| `saturation` | the pixel's well | none: clips at `sensor.full_well_e` |
| `read_noise` | the readout | `sigma_e` (e⁻ rms) |
| `quantization` | the ADC | none: `sensor.bit_depth` bits over the full well |

Randomness comes from `seed`: exposure k draws its noise and jitter from its own stream, so a
description and a seed reproduce every exposure exactly, in any order.

Copies share the description and what was derived from it (the masks), like cv::Mat; the methods
are safe to call from several threads.
*/
class CV_EXPORTS_W Simulation
{
public:
    //! The default description: the playing-card scene, Shifted-Normalized(4, 10), no effects.
    CV_WRAP Simulation();

    /** @brief Reads a description file (YAML, XML or JSON). Throws cv::Exception naming the key that
    is unknown, missing or out of range. */
    CV_WRAP static Simulation load(const String& filename);
    //! Parses a description held in a string.
    CV_WRAP static Simulation parse(const String& description);

    void read(const FileNode& node);
    //! Writes the description with every default filled in: it reproduces this simulation.
    void write(FileStorage& fs) const;

    //! Every effect a description may list.
    CV_WRAP static std::vector<String> effectNames();
    //! The effects this description lists, in the order they are applied.
    CV_WRAP std::vector<String> effects() const;

    CV_WRAP String name() const;
    CV_WRAP Size size() const;
    //! T, the sub-frames of one exposure.
    CV_WRAP int framesPerExposure() const;
    //! K, the exposures run() simulates.
    CV_WRAP int exposures() const;
    //! The data range of the frames.
    CV_WRAP double peak() const;

    //! The designed mask, the one a reconstruction would assume (it includes fiducials, if listed).
    CV_WRAP Mask idealMask() const;
    //! The masks as the sensor saw them in exposure @p exposure; idealMask() when no mask effect is listed.
    CV_WRAP Mask seenMask(int exposure) const;

    //! The source's K·T frames, CV_32F in 0..peak().
    CV_WRAP void renderFrames(OutputArrayOfArrays frames) const;

    /** @brief Codes T frames as exposure @p exposure: the seen masks, then the sensor effects.
    The coded image is CV_32F in the units of the frames, like cv::cacti::sense. */
    CV_WRAP void capture(InputArrayOfArrays frames, int exposure, OutputArray coded) const;

    /** @brief The sensor's part of capture(): the listed sensor effects (shot noise, saturation, read
    noise, quantization) applied to a noiseless coded image of exposure @p exposure, CV_32F in the
    units of the frames. With no sensor effect listed it is a copy. For coding with masks of one's
    own, as the mask studies do: sense(), then readOut(). */
    CV_WRAP void readOut(InputArray noiseless, int exposure, OutputArray coded) const;

    /** @brief The whole simulation: renderFrames(), then capture() of each exposure.
    The scene's mask is what the sensor saw; with stage jitter, which changes the masks from one
    exposure to the next, Scene::measurementMasks holds each exposure's and Scene::mask the seen
    masks without jitter. */
    CV_WRAP Scene run() const;

private:
    struct Impl;
    Ptr<Impl> impl_;
};

CV_EXPORTS void write(FileStorage& fs, const String& name, const Simulation& simulation);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
