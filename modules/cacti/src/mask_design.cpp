// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

namespace cv {
namespace cacti {

namespace {

const char* const kWhat = "mask design";

// YAML has no 64-bit integers: a seed is written as a double, which holds every integer below 2^53.
const double kLargestSeed = 9007199254740992.0;

bool isRandom(int kind)
{
    return kind == Mask::SLM_RANDOM || kind == Mask::SHIFTED_RANDOM;
}

bool isShifted(int kind)
{
    return kind == Mask::SHIFTED_RANDOM || kind == Mask::SHIFTED_NORMALIZED;
}

std::vector<int> markPositions(int extent, int spacing)
{
    std::vector<int> at;
    if (spacing > 0)
        for (int i = spacing / 2; i < extent; i += spacing)
            at.push_back(i);
    return at;
}

}  // namespace

MaskDesign::MaskDesign(Size sensor_, int frames_)
    : kind(Mask::SHIFTED_NORMALIZED), sensor(sensor_), frames(frames_), open(defaultOpen(frames_)), threshold(0),
      seed(DEFAULT_SEED), margin(defaultMargin(sensor_)), fiducialSpacing(0), fiducialArm(0), pitchUm(4.5)
{
}

int MaskDesign::defaultOpen(int T)
{
    return std::max(1, (int)std::lround(0.4 * T));
}

int MaskDesign::defaultMargin(Size s)
{
    return 8 + (int)std::ceil(0.04 * std::max(s.width, s.height));
}

std::vector<String> MaskDesign::designNames()
{
    // In the order of Mask::Design.
    return {"slm_random", "slm_normalized", "shifted_random", "shifted_normalized"};
}

String MaskDesign::designName(int k)
{
    const std::vector<String> names = designNames();
    CV_Check(k, k >= 0 && k < (int)names.size(), "a mask design is one of Mask::Design");
    return names[k];
}

int MaskDesign::designKind(const String& name)
{
    const std::vector<String> names = designNames();
    for (size_t k = 0; k < names.size(); k++)
        if (names[k] == name)
            return (int)k;
    String known;
    for (const String& n : names)
        known += (known.empty() ? "" : ", ") + n;
    CV_Error_(Error::StsBadArg, ("unknown design '%s'; the designs are %s", name.c_str(), known.c_str()));
}

void MaskDesign::check() const
{
    if (kind < 0 || kind > Mask::SHIFTED_NORMALIZED)
        CV_Error_(Error::StsOutOfRange, ("%s: 'design' is %d, not one of Mask::Design", kWhat, kind));
    if (sensor.width < 1 || sensor.height < 1)
        CV_Error_(Error::StsOutOfRange,
                  ("%s: the sensor is %dx%d cells; it needs at least one", kWhat, sensor.width, sensor.height));
    if (frames < 1)
        CV_Error_(Error::StsOutOfRange, ("%s: 'frames' is %d; at least 1 sub-frame is needed", kWhat, frames));
    if (!std::isfinite(threshold))
        CV_Error_(Error::StsOutOfRange, ("%s: 'threshold' must be finite", kWhat));
    if ((double)seed > kLargestSeed)
        CV_Error_(Error::StsOutOfRange, ("%s: 'seed' must be at most 2^53, which design.yml keeps exactly", kWhat));
    if (margin < 0)
        CV_Error_(Error::StsOutOfRange, ("%s: 'margin' is %d cells; it must be >= 0", kWhat, margin));
    if (fiducialSpacing != 0 && fiducialSpacing < 4)
        CV_Error_(Error::StsOutOfRange,
                  ("%s: 'fiducial_spacing' is %d rows; it must be 0 (none) or at least 4", kWhat, fiducialSpacing));
    if (fiducialSpacing > 0 && (fiducialArm < 0 || 2 * fiducialArm + 1 >= fiducialSpacing))
        CV_Error_(Error::StsOutOfRange, ("%s: 'fiducial_arm' is %d; it must be >= 0 with 2 arm + 1 below the "
                                         "spacing %d",
                                         kWhat, fiducialArm, fiducialSpacing));
    if (!(pitchUm > 0) || !std::isfinite(pitchUm))
        CV_Error_(Error::StsOutOfRange, ("%s: 'pitch_um' is %g; a cell's size must be > 0", kWhat, pitchUm));
}

Size MaskDesign::printedArea() const
{
    return sensor + Size(2 * margin, 2 * margin);
}

Point MaskDesign::origin() const
{
    // A shifted mask's native pattern is T − 1 columns wider; sub-frame 0 sees its right end.
    return isShifted(kind) ? Point(margin + frames - 1, margin) : Point(margin, margin);
}

std::vector<int> MaskDesign::fiducialRows() const
{
    return markPositions(printedArea().height, fiducialSpacing);
}

std::vector<int> MaskDesign::fiducialColumns() const
{
    // A shifted mask's native pattern holds the T − 1 columns of its travel as well.
    return markPositions(printedArea().width + (isShifted(kind) ? frames - 1 : 0), fiducialSpacing);
}

Mask MaskDesign::printedMask() const
{
    check();
    const Mask m = Mask::design(kind, printedArea(), frames, isRandom(kind) ? threshold : open, seed);
    return fiducialSpacing > 0 ? m.withFiducials(fiducialSpacing, fiducialArm) : m;
}

Mask MaskDesign::sensorMask() const
{
    return sensorMask(printedMask());
}

Mask MaskDesign::sensorMask(const Mask& printed) const
{
    if (printed.size() != printedArea() || printed.frames() != frames || printed.isShifted() != isShifted(kind))
        CV_Error(Error::StsBadArg, "sensorMask(printed) takes this design's printedMask()");
    if (printed.isShifted())
        return Mask::fromNativePattern(printed.data()(Rect(margin, margin, sensor.width + frames - 1, sensor.height)),
                                       frames);
    std::vector<Mat> patterns;
    for (int t = 0; t < frames; t++)
        patterns.push_back(printed.pattern(t)(Rect(origin(), sensor)));
    return Mask::fromPatterns(patterns);
}

void MaskDesign::write(FileStorage& fs) const
{
    writeParameters(fs, printedMask());
}

// write(), for @p printed, the print already designed.
void MaskDesign::writeParameters(FileStorage& fs, const Mask& printed) const
{
    const Mat layer = printed.isShifted() ? printed.data() : printed.pattern(0);
    fs << "design" << designName(kind) << "sensor_width" << sensor.width << "sensor_height" << sensor.height
       << "frames" << frames;
    if (isRandom(kind))
        fs << "threshold" << threshold;
    else
        fs << "open" << open;
    fs << "seed" << (double)seed << "margin" << margin;
    fs << "fiducial_spacing" << fiducialSpacing << "fiducial_arm" << fiducialArm;
    fs << "fiducial_rows" << fiducialRows() << "fiducial_columns" << fiducialColumns();
    fs << "pitch_um" << pitchUm;
    fs << "printed_width" << layer.cols << "printed_height" << layer.rows;
    fs << "physical_width_mm" << layer.cols * pitchUm / 1000 << "physical_height_mm" << layer.rows * pitchUm / 1000;
    fs << "origin" << origin();
    int openCells = 0;
    for (int t = 0; t < (printed.isShifted() ? 1 : frames); t++)
        openCells += countNonZero((printed.isShifted() ? layer : printed.pattern(t)) >= 0.5f);
    fs << "open_cells" << openCells;
}

void MaskDesign::read(const FileNode& node)
{
    if (node.empty() || !node.isMap())
        CV_Error_(Error::StsParseError, ("%s: expected a map of its parameters", kWhat));
    static const char* const required[] = {"design", "sensor_width", "sensor_height", "frames", "seed", "margin",
                                           "fiducial_spacing", "fiducial_arm", "pitch_um"};
    static const char* const derived[] = {"open", "threshold", "fiducial_rows", "fiducial_columns", "printed_width",
                                          "printed_height", "physical_width_mm", "physical_height_mm", "origin",
                                          "open_cells"};
    for (FileNodeIterator it = node.begin(); it != node.end(); ++it) {
        const String key = (*it).name();
        bool known = false;
        for (const char* k : required)
            known = known || key == k;
        for (const char* k : derived)
            known = known || key == k;
        if (!known)
            CV_Error_(Error::StsParseError, ("%s: unknown key '%s'", kWhat, key.c_str()));
    }
    for (const char* key : required)
        if (node[key].empty())
            CV_Error_(Error::StsParseError, ("%s: the key '%s' is missing", kWhat, key));
    auto number = [&](const char* key) {
        const FileNode n = node[key];
        if (!n.isInt() && !n.isReal())
            CV_Error_(Error::StsParseError, ("%s: '%s' must be a number", kWhat, key));
        return (double)n;
    };
    auto integer = [&](const char* key) {
        const double v = number(key);
        if (v != std::floor(v) || std::abs(v) > (1 << 30))
            CV_Error_(Error::StsParseError, ("%s: '%s' must be an integer, not %g", kWhat, key, v));
        return (int)v;
    };
    MaskDesign d;
    if (!node["design"].isString())
        CV_Error_(Error::StsParseError, ("%s: 'design' must be a design's name", kWhat));
    d.kind = designKind((String)node["design"]);
    d.sensor = Size(integer("sensor_width"), integer("sensor_height"));
    d.frames = integer("frames");
    const char* parameter = isRandom(d.kind) ? "threshold" : "open";
    if (node[parameter].empty())
        CV_Error_(Error::StsParseError,
                  ("%s: a %s design needs '%s'", kWhat, designName(d.kind).c_str(), parameter));
    if (isRandom(d.kind))
        d.threshold = number("threshold");
    else
        d.open = integer("open");
    const double s = number("seed");
    if (!(s >= 0 && s <= kLargestSeed && s == std::floor(s)))
        CV_Error_(Error::StsParseError, ("%s: 'seed' must be an integer in [0, 2^53], not %g", kWhat, s));
    d.seed = (uint64)s;
    d.margin = integer("margin");
    d.fiducialSpacing = integer("fiducial_spacing");
    d.fiducialArm = integer("fiducial_arm");
    d.pitchUm = number("pitch_um");
    d.check();
    *this = d;
}

void MaskDesign::save(const String& filename) const
{
    check();
    FileStorage fs(filename, FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error_(Error::StsError, ("cannot write the mask design '%s'", filename.c_str()));
    // Under the key Mask::load reads, so that every tool that takes a mask takes this file.
    const Mask printed = printedMask();
    fs << "cacti_mask" << "{";
    printed.write(fs);
    fs << "}";
    fs << "cacti_mask_design" << "{";
    writeParameters(fs, printed);
    fs << "}";
}

MaskDesign MaskDesign::load(const String& filename)
{
    FileStorage fs;
    try {
        fs.open(filename, FileStorage::READ);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsParseError, ("cannot read the mask design '%s': %s", filename.c_str(), e.err.c_str()));
    }
    if (!fs.isOpened())
        CV_Error_(Error::StsObjectNotFound, ("cannot open the mask design '%s'", filename.c_str()));
    const FileNode n = fs["cacti_mask_design"];
    if (n.empty() || !n.isMap())
        CV_Error_(Error::StsParseError,
                  ("'%s' has no cacti_mask_design map (cacti_design_mask writes one)", filename.c_str()));
    MaskDesign d;
    try {
        d.read(n);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsParseError, ("'%s': %s", filename.c_str(), e.err.c_str()));
    }
    Mask stored;
    stored.read(fs["cacti_mask"]);
    const Mask designed = d.printedMask();
    if (stored.empty() || stored.isShifted() != designed.isShifted() || stored.frames() != designed.frames() ||
        stored.size() != designed.size())
        CV_Error_(Error::StsParseError,
                  ("'%s': its cacti_mask does not have the layout, T or size its parameters give", filename.c_str()));
    if (norm(stored.data(), designed.data(), NORM_INF) != 0)
        CV_Error_(Error::StsParseError,
                  ("'%s': its cacti_mask differs from the mask its parameters design", filename.c_str()));
    return d;
}

}  // namespace cacti
}  // namespace cv
