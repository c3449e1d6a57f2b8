// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// design.yml, the file cacti_design_mask writes for a printed mask and cacti_calibrate reads: the
// mask (Mask::load reads it) and the parameters that reproduce it and place it on the sensor
// (doc/printing_a_mask.md). One writer and one reader, so that the two programs cannot drift apart.

#ifndef CACTI_MASK_DESIGN_FILE_HPP
#define CACTI_MASK_DESIGN_FILE_HPP

#include <string>
#include <vector>

#include "sample_utils.hpp"

namespace cacti_samples {

static const char* const kDesignNames[] = {"slm_random", "slm_normalized", "shifted_random", "shifted_normalized"};

inline int designIndex(const std::string& name)
{
    for (int i = 0; i < 4; i++)
        if (name == kDesignNames[i])
            return i;
    return -1;
}

inline bool isRandom(int kind)
{
    return kind == cv::cacti::Mask::SLM_RANDOM || kind == cv::cacti::Mask::SHIFTED_RANDOM;
}

inline bool isShiftedDesign(int kind)
{
    return kind == cv::cacti::Mask::SHIFTED_RANDOM || kind == cv::cacti::Mask::SHIFTED_NORMALIZED;
}

// Everything that determines the printed pattern, plus how it sits on the sensor.
struct Design
{
    std::string name;
    int kind = -1;
    cv::Size sensor;
    int T = 0;
    int open = 0;          // normalized designs
    double threshold = 0;  // random designs
    double seed = 7;       // an integer below 2^53, so that YAML (which has no 64-bit integers) keeps it
    int margin = 0;
    int spacing = 0;  // 0: no fiducials
    int arm = 0;
    double pitchUm = 0;

    cv::Size printedArea() const { return sensor + cv::Size(2 * margin, 2 * margin); }
    // The printed cell under sensor pixel (0, 0) at sub-frame 0, as the simulator places it.
    cv::Point origin() const
    {
        return isShiftedDesign(kind) ? cv::Point(margin + T - 1, margin) : cv::Point(margin, margin);
    }

    cv::cacti::Mask make() const
    {
        cv::cacti::Mask m =
            cv::cacti::Mask::design(kind, printedArea(), T, isRandom(kind) ? threshold : open, (uint64)seed);
        return spacing > 0 ? m.withFiducials(spacing, arm) : m;
    }
};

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

inline std::vector<int> fiducialPositions(int extent, int spacing)
{
    std::vector<int> at;
    if (spacing > 0)
        for (int i = spacing / 2; i < extent; i += spacing)
            at.push_back(i);
    return at;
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

//! Writes design.yml: the mask, under the key Mask::load reads, and the parameters of @p d.
inline void writeDesign(const std::string& path, const Design& d, const cv::cacti::Mask& mask,
                        const PrintedLayout& layout)
{
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error_(cv::Error::StsError, ("cannot write '%s'", path.c_str()));
    // Under the key Mask::load reads, so that every tool that takes a mask takes this file.
    fs << "cacti_mask"
       << "{";
    mask.write(fs);
    fs << "}";
    const cv::Mat& layer = layout.planes[0];
    fs << "cacti_mask_design"
       << "{";
    fs << "design" << d.name << "sensor_width" << d.sensor.width << "sensor_height" << d.sensor.height
       << "frames" << d.T;
    if (isRandom(d.kind))
        fs << "threshold" << d.threshold;
    else
        fs << "open" << d.open;
    fs << "seed" << d.seed << "margin" << d.margin;
    fs << "fiducial_spacing" << d.spacing << "fiducial_arm" << d.arm;
    fs << "fiducial_rows" << fiducialPositions(layer.rows, d.spacing);
    fs << "fiducial_columns" << fiducialPositions(layer.cols, d.spacing);
    fs << "pitch_um" << d.pitchUm;
    fs << "printed_width" << layer.cols << "printed_height" << layer.rows;
    fs << "physical_width_mm" << layer.cols * d.pitchUm / 1000 << "physical_height_mm"
       << layer.rows * d.pitchUm / 1000;
    fs << "origin" << d.origin();
    fs << "open_cells" << (int)layout.openCells << "open_runs" << (int)layout.runs.size();
    fs << "}";
}

//! Reads the parameters of a design.yml; the mask in it is Mask::load's.
inline Design readDesign(const std::string& path)
{
    cv::FileStorage fs;
    try {
        quietly([&] { fs.open(path, cv::FileStorage::READ); });
    } catch (const cv::Exception& e) {
        CV_Error_(cv::Error::StsParseError, ("cannot read '%s': %s", path.c_str(), errorText(e).c_str()));
    }
    if (!fs.isOpened())
        CV_Error_(cv::Error::StsObjectNotFound, ("cannot open '%s'", path.c_str()));
    const cv::FileNode n = fs["cacti_mask_design"];
    if (n.empty() || !n.isMap())
        CV_Error_(cv::Error::StsParseError, ("'%s' has no cacti_mask_design map (write it with cacti_design_mask)", path.c_str()));
    for (const char* key : {"design", "sensor_width", "sensor_height", "frames", "seed", "margin",
                            "fiducial_spacing", "fiducial_arm", "pitch_um"})
        if (n[key].empty())
            CV_Error_(cv::Error::StsParseError, ("'%s': cacti_mask_design lacks '%s'", path.c_str(), key));
    Design d;
    n["design"] >> d.name;
    d.kind = designIndex(d.name);
    if (d.kind < 0)
        CV_Error_(cv::Error::StsParseError, ("'%s': unknown design '%s'", path.c_str(), d.name.c_str()));
    n["sensor_width"] >> d.sensor.width;
    n["sensor_height"] >> d.sensor.height;
    n["frames"] >> d.T;
    n["open"] >> d.open;
    n["threshold"] >> d.threshold;
    n["seed"] >> d.seed;
    n["margin"] >> d.margin;
    n["fiducial_spacing"] >> d.spacing;
    n["fiducial_arm"] >> d.arm;
    n["pitch_um"] >> d.pitchUm;
    return d;
}

}  // namespace cacti_samples

#endif
