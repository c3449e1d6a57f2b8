// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: non-local means over neighbouring frames, in the solver's own float depth.

#ifndef OPENCV_CACTI_NLM_HPP
#define OPENCV_CACTI_NLM_HPP

#include "volume.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* Each pixel of each frame becomes the weighted mean of the pixels within the search window
   (searchWindow² pixels, in the temporalWindow frames centred on its own), each weighted by
   exp(−d / h²), d being the mean squared difference of the templateWindow² patches around the two.
   The windows are odd; the temporal window narrows at the first and last frames so that it stays
   centred, and frames are extended by reflection (BORDER_REFLECT_101) at their edges.

   This is the weighting of OpenCV's fastNlMeansDenoisingMulti, computed in float or double on the
   values as they are, not on 8-bit copies: the result is continuous in its input and scales with
   it (h scaled alike), so float32 can be checked against float64. */
void nonLocalMeans(const Volume& in, Volume& out, double h, int temporalWindow, int templateWindow,
                   int searchWindow);

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
