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
| `dust` | a speck on the cover glass | `at` [x, y] (fractions of the sensor), `sigma_px`, `opacity` |
| `vignetting` | the lens | `strength` (the fraction lost at the corners) |
| `shot_noise` | photons | none: Poisson in electrons |
| `saturation` | the pixel's well | none: clips at `sensor.full_well_e` |
| `read_noise` | the readout | `sigma_e` (e⁻ rms) |
| `dark_offset` | the readout's bias | `mean_e`, `spread_e` (a fixed pattern, uniform over the spread) |
| `quantization` | the ADC | none: `sensor.bit_depth` bits over the full well |

Randomness comes from `seed`: exposure k draws its noise and jitter from its own stream, so a
description and a seed reproduce every exposure exactly, in any order.

Copies share the description and what was derived from it (the masks), like cv::Mat; the methods
are safe to call from several threads.
*/
class CV_EXPORTS_W Simulation
{
public:
    /** @brief A description as fields, for building a simulation in code: each field is the key
    of doc/simulation.md named beside it. Simulation(params) checks the fields exactly as a
    description is checked, and its errors name the key. A field at its "default" value (given
    beside it) means what leaving the key out of a description means; getParams() returns every
    field resolved. Parameters of an effect apply only when the effect is in `effects`. */
    struct CV_EXPORTS_W_SIMPLE Params
    {
        //! The default description: the playing-card scene, no effects.
        CV_WRAP Params();

        CV_PROP_RW String name;    //!< `name`; empty: the source type
        CV_PROP_RW String source;  //!< `source.type`: a built-in scene, `video` or `scene_folder`
        //! `source.width`, `source.height`; empty: a video's or scene folder's own size
        CV_PROP_RW Size size;
        CV_PROP_RW double motionPx;  //!< `source.motion_px`; < 0: the built-in scene's own
        uint64 sourceSeed;           //!< `source.seed`
        CV_PROP_RW String path;      //!< `source.path` of a video or scene folder
        CV_PROP_RW int firstFrame;   //!< `source.first_frame`

        CV_PROP_RW int measurements;       //!< `measurements`, K
        CV_PROP_RW int framesPerExposure;  //!< `frames_per_exposure`, T
        CV_PROP_RW double exposureMs;      //!< `exposure_ms`
        CV_PROP_RW double peak;            //!< `peak`

        CV_PROP_RW String design;     //!< `mask.design`
        CV_PROP_RW int open;          //!< `mask.open`, P; 0: MaskDesign::defaultOpen(T)
        CV_PROP_RW double threshold;  //!< `mask.threshold` of the random designs
        uint64 maskSeed;              //!< `mask.seed`
        CV_PROP_RW int areaSamples;   //!< `mask.area_samples`
        CV_PROP_RW int margin;        //!< `mask.margin`; < 0: MaskDesign::defaultMargin()

        CV_PROP_RW double pixelPitchUm;  //!< `sensor.pixel_pitch_um`
        CV_PROP_RW int bitDepth;         //!< `sensor.bit_depth`
        CV_PROP_RW double fullWellE;     //!< `sensor.full_well_e`
        CV_PROP_RW double signalE;       //!< `sensor.signal_e`; 0: the full well

        uint64 seed;  //!< `seed` of the noise and the jitter

        //! `effects`: their names (Simulation::effectNames()), in any order.
        CV_PROP_RW std::vector<String> effects;
        CV_PROP_RW int fiducialEveryRows;         //!< `fiducials`: `every_rows`
        CV_PROP_RW int fiducialArm;               //!< `fiducials`: `arm`; < 0: the default that fits
        CV_PROP_RW double rotationDeg;            //!< `mask_misregistration`: `rotation_deg`
        CV_PROP_RW Point2d shiftUm;               //!< `mask_misregistration`: `shift_um`
        CV_PROP_RW Point2d magnification;         //!< `mask_misregistration`: `magnification`
        CV_PROP_RW double fabricationSigmaUm;     //!< `mask_fabrication_blur`: `sigma_um`
        CV_PROP_RW int motionSamplesPerSubframe;  //!< `mask_motion_blur`: `samples_per_subframe`
        CV_PROP_RW double jitterSigmaUs;          //!< `stage_jitter`: `sigma_us`
        CV_PROP_RW double readNoiseSigmaE;        //!< `read_noise`: `sigma_e`
        CV_PROP_RW Point2d dustAt;                //!< `dust`: `at`, fractions of the sensor's width and height
        CV_PROP_RW double dustSigmaPx;            //!< `dust`: `sigma_px`
        CV_PROP_RW double dustOpacity;            //!< `dust`: `opacity`
        CV_PROP_RW double vignettingStrength;     //!< `vignetting`: `strength`
        CV_PROP_RW double darkOffsetMeanE;        //!< `dark_offset`: `mean_e`
        CV_PROP_RW double darkOffsetSpreadE;      //!< `dark_offset`: `spread_e`
    };

    //! The default description: the playing-card scene, Shifted-Normalized(4, 10), no effects.
    CV_WRAP Simulation();
    //! The simulation @p params describe; throws cv::Exception naming the key of a field out of range.
    CV_WRAP explicit Simulation(const Simulation::Params& params);
    //! The description, every default resolved: Simulation(getParams()) reproduces this simulation.
    CV_WRAP Simulation::Params getParams() const;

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
    /** @brief The effects that act on the mask (its design, where it lands, how it moves): a mask
    given as it is, rather than one of the simulator's designs, can take only the others. */
    CV_WRAP static std::vector<String> maskEffectNames();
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
