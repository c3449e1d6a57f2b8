// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_MASK_DESIGN_HPP
#define OPENCV_CACTI_MASK_DESIGN_HPP

#include <vector>

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief A mask as it is printed: what determines its pattern, and how the print sits around the
sensor.

The print is larger than the sensor by a margin on every side, so that a mask that lands a little
off, or moves, still covers it; fiducial marks, when there are any, are printed on it for the
calibration to find. The design file, design.yml (doc/printing_a_mask.md), holds the printed mask
under the key Mask::load reads (`cacti_mask`) and these parameters (`cacti_mask_design`), which
reproduce it. cacti_design_mask writes it, cacti_calibrate reads it, and the simulator prints its
masks with the same defaults and layout.
*/
class CV_EXPORTS_W_SIMPLE MaskDesign
{
public:
    //! The seed of the default designs, in the simulator, the GStreamer elements and the samples.
    enum { DEFAULT_SEED = 7 };

    /** Shifted-Normalized, T = @p frames, P = defaultOpen(@p frames), seed DEFAULT_SEED, no fiducials,
    4.5 µm cells, for a sensor of @p sensor cells with a margin of defaultMargin(@p sensor). Its
    sensorMask() is the built-in mask: the one the GStreamer elements and the Python batch
    reconstruction use when no mask file is given. */
    CV_WRAP explicit MaskDesign(Size sensor = Size(), int frames = 10);

    //! P, the sub-frames each pixel is open in a normalized design when none is asked for: round(0.4 T), at least 1.
    CV_WRAP static int defaultOpen(int frames);
    //! The margin printed around a sensor of @p sensor cells: 8 + ⌈0.04·max(width, height)⌉ cells.
    CV_WRAP static int defaultMargin(Size sensor);
    //! The design's name in files and options, "slm_random" ... "shifted_normalized", by Mask::Design.
    CV_WRAP static String designName(int kind);
    //! The Mask::Design of a name designName() gives; throws cv::Exception listing the names.
    CV_WRAP static int designKind(const String& name);
    //! designName() of every Mask::Design, in its order.
    CV_WRAP static std::vector<String> designNames();

    CV_PROP_RW int kind;        //!< A Mask::Design.
    CV_PROP_RW Size sensor;     //!< The sensor area, in cells (one cell per pixel).
    CV_PROP_RW int frames;      //!< T.
    CV_PROP_RW int open;        //!< P of the normalized designs.
    CV_PROP_RW double threshold;  //!< The threshold of the random designs.
    uint64 seed;                //!< Below 2^53, so that design.yml (YAML has no 64-bit integers) keeps it.
    CV_PROP_RW int margin;      //!< Cells printed beyond the sensor on every side.
    CV_PROP_RW int fiducialSpacing;  //!< Rows between marks (Mask::withFiducials); 0: none.
    CV_PROP_RW int fiducialArm;      //!< Cells of each arm of a mark's cross.
    CV_PROP_RW double pitchUm;       //!< A cell's size on the print, in µm.

    //! Throws cv::Exception naming the field that is out of range.
    CV_WRAP void check() const;

    //! The printed area in cells: the sensor and the margin on every side.
    CV_WRAP Size printedArea() const;
    //! The printed cell under sensor pixel (0, 0) at sub-frame 0.
    CV_WRAP Point origin() const;
    //! The rows of the print (of its native pattern, for a shifted mask) that hold fiducial marks.
    CV_WRAP std::vector<int> fiducialRows() const;
    //! The columns of the print (of its native pattern, for a shifted mask) that hold fiducial marks.
    CV_WRAP std::vector<int> fiducialColumns() const;
    //! The whole printed mask, margin and marks included.
    CV_WRAP Mask printedMask() const;
    /** The sensor's part of printedMask() when the print sits exactly where it should: the mask a
    reconstruction assumes (cacti_simulate's ideal_mask.yml). */
    CV_WRAP Mask sensorMask() const;
    /** sensorMask() of @p printed, this design's printedMask() already made, for a caller that needs
    both and would otherwise design the print twice. */
    CV_WRAP Mask sensorMask(const Mask& printed) const;

    //! Writes the parameters, and the layout they give (rows and columns of the marks, sizes), as a map's keys.
    void write(FileStorage& fs) const;
    //! Reads what write() wrote, strictly: throws cv::Exception naming a missing, unknown or bad key.
    void read(const FileNode& node);

    //! Writes design.yml: printedMask() under `cacti_mask` and the parameters under `cacti_mask_design`.
    CV_WRAP void save(const String& filename) const;
    /** Reads a design.yml's parameters and checks that its `cacti_mask` is the mask they design;
    throws cv::Exception saying what is wrong. */
    CV_WRAP static MaskDesign load(const String& filename);

private:
    void writeParameters(FileStorage& fs, const Mask& printed) const;
};

//! @}

}  // namespace cacti
}  // namespace cv

#endif
