// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_MASK_HPP
#define OPENCV_CACTI_MASK_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief The T transmission patterns that code one exposure.

Pattern \f$M_t\f$ (float, 0 = opaque, 1 = fully open) weights sub-frame t, so a coded image is
\f$y = \sum_t M_t \odot x_t\f$. A mask has one of two layouts:

- **stack**: T independent H×W patterns (an SLM, or a measured calibration);
- **shifted**: one native pattern of H×(W+T-1) that translates one column to the right per
  sub-frame, as a printed mask on a piezo stage does. It is stored once, not as T copies:
  \f$M_t(r, c) = N(r, c + T - 1 - t)\f$, so \f$M_{t+1}\f$ is \f$M_t\f$ moved one column right.

Like cv::Mat, copies share their data.
*/
class CV_EXPORTS_W Mask
{
public:
    //! The designs of the reference paper (Koller et al., Opt. Express 23(12), 2015).
    enum Design {
        SLM_RANDOM = 0,         //!< T independent thresholded Gaussian patterns
        SLM_NORMALIZED = 1,     //!< each pixel open in exactly P of T sub-frames, chosen at random
        SHIFTED_RANDOM = 2,     //!< one thresholded Gaussian pattern, translated
        SHIFTED_NORMALIZED = 3  //!< one run-length pattern, translated; each pixel open exactly P of T
    };

    //! An empty mask.
    CV_WRAP Mask();

    /** @brief SLM-Random: pattern t is open where an independent N(0,1) draw exceeds @p threshold,
    so the expected density is 0.5·erfc(threshold/√2) (0 gives one half). */
    CV_WRAP static Mask slmRandom(Size size, int frames, double threshold = 0.0, uint64 seed = 0);

    //! SLM-Normalized: each pixel is open in exactly @p open of the @p frames sub-frames.
    CV_WRAP static Mask slmNormalized(Size size, int frames, int open, uint64 seed = 0);

    //! Shifted-Random: one thresholded N(0,1) pattern of H×(W+T-1), translated one column per sub-frame.
    CV_WRAP static Mask shiftedRandom(Size size, int frames, double threshold = 0.0, uint64 seed = 0);

    /** @brief Shifted-Normalized(P, T), the paper's design.

    A pixel sees T consecutive native columns during the exposure, so every pixel is open exactly
    @p open of @p frames times precisely when each native row repeats with period T. Each row is
    therefore a random arrangement of P open and T-P closed cells (random run lengths), repeated.
    */
    CV_WRAP static Mask shiftedNormalized(Size size, int frames, int open, uint64 seed = 0);

    //! One of the four designs by enum; @p parameter is the threshold (random) or P (normalized).
    CV_WRAP static Mask design(int design, Size size, int frames, double parameter, uint64 seed = 0);

    /** @brief A stack of T patterns, e.g. measured in calibration. Any depth: integer images are
    divided by @p scale, float ones too (use scale 1 for transmissions already in 0..1). The result
    is float and may be non-binary. When every pattern is the previous one moved one column right,
    the mask is stored in the shifted layout (isShifted() is then true). */
    CV_WRAP static Mask fromPatterns(InputArrayOfArrays patterns, double scale = 1.0);

    /** @brief This design with fiducial marks printed on it, for locating the mask on the sensor.

    Every @p spacing rows and columns (cells with r mod spacing = c mod spacing = spacing/2, native
    columns for a shifted mask) a cross of open cells is printed: a horizontal and a vertical bar of
    2·@p arm + 1 cells through that cell, inside a closed square guard of 2·(@p arm + 2) + 1 cells
    (clipped to spacing - 1). The guard keeps the random cells next to the cross from biasing its
    centroid, so a capture of a white scene locates each cross to a small fraction of a pixel, in both
    directions. The marks cost (2·arm + 5)² / spacing² of the coded cells.
    @param spacing rows (and columns) between marks, at least 4.
    @param arm half the length of a cross's bars, in cells; 0 gives a single open cell.
    */
    CV_WRAP Mask withFiducials(int spacing, int arm = 2) const;

    /** @brief The same T patterns in reverse order: pattern t of the result is pattern T-1-t of this
    mask. That is what the sensor sees while a piezo stage sweeps the mask back, so an exposure of a
    back sweep is reconstructed with reversed() and its frames still come out in time order. The
    result is a stack (isShifted() is false): it translates the other way. */
    CV_WRAP Mask reversed() const;

    //! A shifted mask from its native H×(W+T-1) pattern (float 0..1, or integer divided by @p scale).
    CV_WRAP static Mask fromNativePattern(InputArray native, int frames, double scale = 1.0);

    /** @brief Reads T images named by the printf pattern @p filePattern (index 0..T-1), dividing
    pixel values by @p scale. Throws cv::Exception naming the file that is missing or unreadable. */
    CV_WRAP static Mask loadImages(const String& filePattern, int frames, double scale = 255.0);

    //! Writes the T patterns as 8-bit (scale ≤ 255) or 16-bit PNGs: value = round(transmission·scale).
    CV_WRAP void saveImages(const String& filePattern, double scale = 255.0) const;

    //! Reads a mask written by save() (OpenCV FileStorage: YAML, XML or JSON).
    CV_WRAP static Mask load(const String& filename);
    CV_WRAP void save(const String& filename) const;

    void write(FileStorage& fs) const;
    void read(const FileNode& node);

    CV_WRAP bool empty() const;
    //! T, the number of sub-frames.
    CV_WRAP int frames() const;
    //! H×W, the size of a pattern and of the coded image.
    CV_WRAP Size size() const;
    CV_WRAP bool isShifted() const;

    //! Pattern t as an H×W CV_32F view (no copy; not continuous for a shifted mask).
    CV_WRAP Mat pattern(int t) const;
    //! All T patterns (views).
    CV_WRAP void patterns(OutputArrayOfArrays patterns) const;
    //! The stored data: the H×(W+T-1) native pattern of a shifted mask, or the (T·H)×W stack.
    CV_WRAP Mat data() const;

    //! Fraction of open transmission over all patterns (the mean of all M_t).
    CV_WRAP double density() const;

    /** @brief The largest number of sub-frames any pixel is open for: the maximum over pixels of
    sum_t M_t (0 for a mask shut everywhere). A coded image's full scale stands for it in the
    GStreamer elements and in recordings: a scene at its peak seen through the most open pixel just
    reaches it. */
    CV_WRAP double maxOpenFrames() const;

    /** @brief What a coded image's full scale stands for, in sub-frames of a scene at its peak:
    maxOpenFrames(), or 1 for a mask shut everywhere, which codes nothing (the scale stays finite).
    `cactienc`, `cactidec` and cacti.batch code and decode with it. */
    CV_WRAP double codedFullScale() const;

private:
    static Mask asShiftedIfTranslated(const Mask& stack);

    Mat data_;
    int frames_;
    bool shifted_;
};

CV_EXPORTS void write(FileStorage& fs, const String& name, const Mask& mask);
CV_EXPORTS void read(const FileNode& node, Mask& mask, const Mask& defaultValue = Mask());

//! @}

}  // namespace cacti
}  // namespace cv

#endif
