// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SYNTHETIC_HPP
#define OPENCV_CACTI_SYNTHETIC_HPP

#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A built-in moving scene like the reference paper's metronome capture: a textured playing
card swinging across a textured background.

The card's horizontal position follows a pendulum, A·sin(ω t): the amplitude A spans the free width
of the frame, and ω is chosen so that at the centre of the swing the card moves
@p pixelsPerExposure pixels over every group of @p framesPerExposure frames. Frames are CV_32F in
0..255, rendered with sub-pixel motion and blurred by a 0.7 px Gaussian lens PSF, since a real lens
never passes pixel-level detail at full contrast.
@param size frame size (at least 32×32).
@param frameCount how many frames to render.
@param framesPerExposure T, the sub-frames of one exposure.
@param pixelsPerExposure motion over one exposure at the fastest point (0 gives a static scene).
@param seed the texture's random seed.
@param frames the rendered frames.
*/
CV_EXPORTS_W void renderPlayingCardScene(Size size, int frameCount, int framesPerExposure,
                                         double pixelsPerExposure, uint64 seed, OutputArrayOfArrays frames);

/** @brief Renders a built-in scene by name.

| name | what moves |
| --- | --- |
| `playing_card` | renderPlayingCardScene: a card on a metronome, translation (paper: about 15 px per exposure) |
| `falling_balls` | renderFallingBallsScene: balls falling fast (about 60 px per exposure), blurred within a frame |
| `thrown_cards` | renderThrownCardsScene: a deck of cards thrown apart, rotating and translating |
| `static` | the playing-card scene with nothing moving (@p pixelsPerExposure is ignored) |

The other parameters are those of the scene functions. Throws cv::Exception listing the names when
@p name is none of them.
*/
CV_EXPORTS_W void renderSyntheticScene(const String& name, Size size, int frameCount, int framesPerExposure,
                                       double pixelsPerExposure, uint64 seed, OutputArrayOfArrays frames);

//! The names renderSyntheticScene accepts, in the order of its table.
CV_EXPORTS_W std::vector<String> syntheticSceneNames();

//! @}

}  // namespace cacti
}  // namespace cv

#endif
