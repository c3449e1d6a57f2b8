// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// What is printed of a mask: its layers and the runs of open cells that cacti_design_mask draws as
// SVG rectangles and checks with --verify. The design itself, and design.yml, are cv::cacti::MaskDesign's.

#ifndef CACTI_MASK_DESIGN_FILE_HPP
#define CACTI_MASK_DESIGN_FILE_HPP

#include <string>
#include <vector>

#include "sample_utils.hpp"

namespace cacti_samples {

// The mask-plane layers to print: the native pattern of a shifted mask, each pattern of an SLM.
inline std::vector<cv::Mat> layers(const cv::cacti::Mask& mask)
{
    if (mask.isShifted())
        return {mask.data()};
    std::vector<cv::Mat> p;
    mask.patterns(p);
    return p;
}

struct Run
{
    int row, col, length;
};

// Horizontal runs of open cells: one SVG rectangle each, which keeps the file a few times smaller than
// a rectangle per cell.
inline std::vector<Run> openRuns(const cv::Mat& layer)
{
    std::vector<Run> runs;
    for (int r = 0; r < layer.rows; r++) {
        const float* row = layer.ptr<float>(r);
        for (int c = 0; c < layer.cols;) {
            if (row[c] < 0.5f) {
                c++;
                continue;
            }
            const int start = c;
            while (c < layer.cols && row[c] >= 0.5f)
                c++;
            runs.push_back({r, start, c - start});
        }
    }
    return runs;
}

//! What is printed of a mask: its layers, their open cells, and the open runs of the first.
struct PrintedLayout
{
    std::vector<cv::Mat> planes;
    size_t openCells = 0, cells = 0;
    std::vector<Run> runs;
};

inline PrintedLayout printedLayout(const cv::cacti::Mask& mask)
{
    PrintedLayout l;
    l.planes = layers(mask);
    for (const cv::Mat& p : l.planes) {
        l.openCells += (size_t)cv::countNonZero(p >= 0.5f);
        l.cells += p.total();
    }
    l.runs = openRuns(l.planes[0]);
    return l;
}

}  // namespace cacti_samples

#endif
