// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SRC_MASK_PROJECTION_HPP
#define OPENCV_CACTI_SRC_MASK_PROJECTION_HPP

#include <map>

#include "precomp.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* Renders what the sensor sees of a printed mask at any stage position, and keeps each rendering:
   an exposure needs the same few positions for every sub-frame, and a simulation for every
   exposure, while one rendering is a warp of areaSamples² times the sensor's pixels. */
class MaskRenderer
{
public:
    MaskRenderer(const Mask& design, Size sensorSize, Point origin, const MaskGeometry& geometry,
                 double edgeBlurSigma, int areaSamples);

    /* The pattern at stage position @p position, in cells: sub-frame t's nominal position is t. A
       stack (an SLM) has no position between patterns; position k shows pattern k mod T, since the
       SLM cycles through its patterns exposure after exposure. */
    const Mat& at(double position);

    //! The T effective masks of one exposure under @p motion.
    Mask expose(const StageMotion& motion);

private:
    Mat render(double position) const;

    Mask design_;
    Size sensor_;
    Point origin_;
    MaskGeometry geometry_;
    double blur_;
    int samples_;
    std::map<long, Mat> cache_;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
