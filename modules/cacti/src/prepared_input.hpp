// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: what every solver does to its input before its own iterations (see solveChecked()).

#ifndef OPENCV_CACTI_PREPARED_INPUT_HPP
#define OPENCV_CACTI_PREPARED_INPUT_HPP

#include "precomp.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* Hot pixels: a coded pixel whose still-scene value |y| / Σ_t M_t is more than
   kHotPixelFactor times that of every sampled neighbour (8-connected) and more than
   kHotPixelFactor times the frame's 99th percentile. No scene seen through a lens gives that:
   light spreads over neighbours, and a moving object through the mask leaves at least a fraction
   on the neighbours open at the same instant. A defective or corrupted sample does. Such pixels
   are left out of the data (their mask closed, as for a pixel that is never open), so the prior
   fills them from their neighbours instead of the whole estimate bending towards one value. */
const double kHotPixelFactor = 16.0;

/* Returns how many pixels of @p coded are hot; @p open is the mask's Σ_t M_t (MaskSums). When there
   are any, @p codedOut and @p maskOut are copies with those pixels set to 0 and closed in every
   pattern; otherwise they are @p coded and @p mask themselves. @p scratch holds the still-scene
   values, (H+2)×(W+2) CV_32F; a caller that screens many images keeps it. */
int excludeHotPixels(const Mat& coded, const Mask& mask, const Mat& open, Mat& codedOut, Mask& maskOut,
                     Mat& scratch);

/* Whether the mask codes nothing in time: every pattern equal to the first, which is open (> 0)
   everywhere. T = 1 is the simplest case, P = T another. The coded image then holds the sum of
   the frames and nothing else, and x_t = y / Σ_t M_t (the temporal mean) is the exact, least-motion
   answer. */
bool codesNoTime(const Mask& mask);

/* Per-pixel sums over a mask's T patterns, from one pass over it: open = Σ_t M_t (what the
   still-scene estimate divides by) and squares = Σ_t M_t² (the diagonal of ΦΦᵀ), both H×W CV_32F,
   and the mask's gain Σ M² / Σ M over all pixels and patterns. The gain is 1 for any binary mask
   and a·g for the mask a·M, so parameters multiplied by its square (CLS's λ, ADMM's ρ) act the
   same on a mask in any unit. */
struct MaskSums
{
    Mat open, squares;
    double gain = 1.0;
    /* Nonzero when these are the sums of the mask a solver keeps (MaskMemo): within one solver the
       same id is the same mask, so what the solver derives from the mask may be kept as well.
       0 for a mask made for one solve only. */
    uint64 id = 0;
};

MaskSums maskSums(const Mask& mask);

/* Remembers one mask by its content, for a solver that keeps what it derives from the mask between
   solves: a camera codes every image with the same mask, and at small sizes deriving its sums (and
   CLS's coarse factors) again costs as much as a few iterations. By content, because a Mask's data
   can be written through the headers pattern() and data() hand out, so the same buffer is no proof
   of the same values. The content is kept as a 64-bit digest rather than a copy (a 1080p stack is
   83 MB): two different masks share a digest with a chance of about 2⁻⁶⁴. Hashing costs one read
   of the mask, less than any one thing derived from it. */
class MaskMemo
{
public:
    //! Whether @p mask equals the mask remembered; if not, remembers @p mask instead.
    bool holds(const Mask& mask);

private:
    bool remembered_ = false;
    uint64 digest_ = 0;
    int frames_ = 0;
    bool shifted_ = false;
};

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
