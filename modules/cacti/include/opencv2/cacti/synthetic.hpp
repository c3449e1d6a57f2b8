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

/** @brief A built-in moving scene like the reference paper's capture of falling balls: five shaded,
textured balls falling fast across a textured background, blurred by their own motion within each
frame.

This is the large-motion case: the fastest ball falls @p pixelsPerExposure pixels over every group
of @p framesPerExposure frames (the paper's value is 60), the others at 0.6–0.9 of that speed, all
at constant speed and straight down. Each ball has its own vertical lane and a radius of up to a
tenth of the frame width, so balls never overlap; a ball that leaves at the bottom re-enters at the
top, which keeps the scene busy for any @p frameCount. The fastest ball starts near the top, so that
it crosses the frame during the first exposures.

At 60 px per exposure and T = 10 a ball moves about 6 px within one frame, and a real sensor
integrates while it does: every frame is the average of 8 sharp sub-frames spread evenly over its own
time interval (centred on the frame's time), so balls are smeared along their motion and stay sharp
across it. Positions are sub-pixel and outlines anti-aliased. Frames are CV_32F in 0..255, blurred by
the same 0.7 px Gaussian lens PSF as renderPlayingCardScene.
@param size frame size (at least 32×32).
@param frameCount how many frames to render.
@param framesPerExposure T, the sub-frames of one exposure.
@param pixelsPerExposure the fastest ball's fall over one exposure, pixels (0 gives a static scene).
@param seed the random seed of the textures, sizes, speeds and starting heights.
@param frames the rendered frames.
*/
CV_EXPORTS_W void renderFallingBallsScene(Size size, int frameCount, int framesPerExposure,
                                          double pixelsPerExposure, uint64 seed, OutputArrayOfArrays frames);

/** @brief A built-in moving scene of a deck of cards thrown apart: five different playing cards start
overlapping near the centre and fly outward in different directions, spinning as they go, over a
textured background.

Here the motion is neither a translation nor the same everywhere: each card has its own direction
(spread round the circle), speed (0.7–1 of the fastest) and spin (corner speed 0.5–1.2 of its centre
speed, either sense: a few degrees per frame at the default 30 px per exposure on 256×256), and all
of them slow down with drag, velocity ∝ exp(-t/τ). The fastest card moves @p pixelsPerExposure
pixels over the first exposure (frames 0 to @p framesPerExposure); τ is chosen so that its whole
flight stays within the part of the frame where a card is inside at any rotation, so the cards come
to rest inside the frame. Motions faster than about that reach within one exposure get the shortest
drag allowed (τ = T / ln 10), and then the cards do leave the frame. Cards are rotated by resampling a
premultiplied sprite with its alpha. Frames are CV_32F in 0..255, blurred by the same 0.7 px
Gaussian lens PSF as renderPlayingCardScene.
@param size frame size (at least 32×32).
@param frameCount how many frames to render.
@param framesPerExposure T, the sub-frames of one exposure.
@param pixelsPerExposure the fastest card's motion over the first exposure, pixels (0 gives a static
scene: no motion and no spin).
@param seed the random seed of the textures, directions, speeds and spins.
@param frames the rendered frames.
*/
CV_EXPORTS_W void renderThrownCardsScene(Size size, int frameCount, int framesPerExposure,
                                         double pixelsPerExposure, uint64 seed, OutputArrayOfArrays frames);

/** @brief Renders a built-in scene by name.

| name | what moves |
| --- | --- |
| `playing_card` | renderPlayingCardScene: a card on a metronome, translating (paper: ~15 px/exposure) |
| `falling_balls` | renderFallingBallsScene: fast falling balls (paper: ~60 px/exposure), blurred in a frame |
| `thrown_cards` | renderThrownCardsScene: a deck of cards thrown apart, turning, translating, slowing |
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
