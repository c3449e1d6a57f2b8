// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "io.hpp"

namespace cv {
namespace cacti {

namespace {

// Keys are looked up through this so that every error names the full path of what is missing or
// wrong, which is what someone editing the file by hand needs.
struct Reader
{
    const FileNode& root;

    FileNode node(const String& path, const char* what = nullptr) const
    {
        FileNode n = root;
        size_t from = 0;
        while (true) {
            const size_t dot = path.find('.', from);
            n = n[path.substr(from, dot == String::npos ? String::npos : dot - from)];
            if (n.empty())
                CV_Error_(Error::StsParseError, ("missing key '%s'", path.c_str()));
            if (dot == String::npos)
                break;
            from = dot + 1;
        }
        if (what && !std::strcmp(what, "number") && !(n.isReal() || n.isInt()))
            CV_Error_(Error::StsParseError, ("key '%s' must be a number", path.c_str()));
        return n;
    }
    double number(const String& path) const
    {
        const double v = (double)node(path, "number");
        if (!std::isfinite(v))
            CV_Error_(Error::StsParseError, ("key '%s' must be finite", path.c_str()));
        return v;
    }
    int integer(const String& path) const
    {
        const FileNode n = node(path, "number");
        if (!n.isInt())
            CV_Error_(Error::StsParseError, ("key '%s' must be an integer", path.c_str()));
        return (int)n;
    }
    Point2d pair(const String& path) const
    {
        const FileNode n = node(path);
        if (!n.isSeq() || n.size() != 2 || !(n[0].isReal() || n[0].isInt()) ||
            !(n[1].isReal() || n[1].isInt()))
            CV_Error_(Error::StsParseError, ("key '%s' must be a pair of numbers [x, y]", path.c_str()));
        return Point2d((double)n[0], (double)n[1]);
    }
    String text(const String& path) const
    {
        const FileNode n = node(path);
        if (!n.isString())
            CV_Error_(Error::StsParseError, ("key '%s' must be a string", path.c_str()));
        const String value = (String)n;
        detail::checkStorableString(value, "key '" + path + "'");
        return value;
    }
    std::vector<double> numbers(const String& path) const
    {
        const FileNode n = node(path);
        if (!n.isSeq())
            CV_Error_(Error::StsParseError, ("key '%s' must be a sequence of numbers", path.c_str()));
        std::vector<double> v;
        for (const FileNode& e : n) {
            if (!(e.isReal() || e.isInt()))
                CV_Error_(Error::StsParseError, ("key '%s' must be a sequence of numbers", path.c_str()));
            v.push_back((double)e);
        }
        return v;
    }
    Mask mask(const String& path) const
    {
        Mask m;
        try {
            m.read(node(path));
        } catch (const cv::Exception& e) {
            CV_Error_(Error::StsParseError, ("key '%s': %s", path.c_str(), e.err.c_str()));
        }
        return m;
    }
};

void writePair(FileStorage& fs, const char* key, Point2d p)
{
    fs << key << "[:" << p.x << p.y << "]";
}

}  // namespace

Mask MaskCalibration::masks(const StageMotion& motion, double edgeBlurSigma, int areaSamples) const
{
    CV_Check(stageStep, stageStep == 1,
             "predicted masks need a stage that moves one mask cell per sub-frame");
    const Mask printed = design.empty() ? Mask::load(designFile) : design;
    CV_Check(printed.frames(), printed.frames() == frames, "the design's T differs from the calibration's T");
    return predictMasks(printed, sensorSize, origin, fit, motion, edgeBlurSigma, areaSamples);
}

Mask MaskCalibration::sensingMasks() const
{
    if (measured.empty())
        return masks();
    CV_Check(measured.frames(), measured.frames() == frames, "the measured masks' T differs from the calibration's T");
    CV_Check(measured.size(), measured.size() == sensorSize, "the measured masks' size differs from the sensor's");
    return measured;
}

void MaskCalibration::write(FileStorage& fs) const
{
    fs << "format"
       << "cacti_calibration 1";
    fs << "sensor_width" << sensorSize.width << "sensor_height" << sensorSize.height;
    fs << "frames" << frames << "stage_step" << stageStep;
    // Text goes through write(), not <<, which takes a leading '{', '[', '}' or ']' for structure.
    cv::write(fs, "design_file", designFile);
    fs << "origin" << origin;
    fs << "fiducial_spacing" << fiducialSpacing << "fiducial_arm" << fiducialArm << "pitch_um" << pitchUm;
    fs << "geometry"
       << "{";
    fs << "rotation_deg" << fit.geometry.rotation;
    writePair(fs, "shift_px", fit.geometry.shift);
    writePair(fs, "magnification", fit.geometry.magnification);
    fs << "k1" << fit.k1;
    fs << "}";
    fs << "sigma"
       << "{";
    fs << "rotation_deg" << fit.sigmaRotation;
    writePair(fs, "shift_px", fit.sigmaShift);
    writePair(fs, "magnification", fit.sigmaMagnification);
    fs << "k1" << fit.sigmaK1;
    fs << "}";
    fs << "fit"
       << "{";
    fs << "final_cost" << fit.finalCost << "rms_px" << fit.rmsResidual;
    fs << "inliers" << fit.inliers << "outliers" << fit.outliers;
    fs << "usable" << (int)fit.usable;
    cv::write(fs, "message", fit.message);
    fs << "residuals_px" << fit.residuals;
    fs << "inlier_mask" << std::vector<int>(fit.inlierMask.begin(), fit.inlierMask.end());
    fs << "}";
    if (!design.empty()) {
        fs << "design"
           << "{";
        design.write(fs);
        fs << "}";
    }
    if (!measured.empty()) {
        fs << "measured"
           << "{";
        measured.write(fs);
        fs << "}";
    }
}

void MaskCalibration::read(const FileNode& node)
{
    if (node.empty() || !node.isMap())
        CV_Error(Error::StsParseError, "missing key 'cacti_calibration' (a map)");
    const Reader r{node};
    if (r.text("format") != "cacti_calibration 1")
        CV_Error_(Error::StsParseError, ("key 'format' is '%s'; this reader knows 'cacti_calibration 1'",
                                         r.text("format").c_str()));
    MaskCalibration c;
    c.sensorSize = Size(r.integer("sensor_width"), r.integer("sensor_height"));
    if (c.sensorSize.width < 1 || c.sensorSize.height < 1)
        CV_Error(Error::StsParseError, "keys 'sensor_width' and 'sensor_height' must be at least 1");
    c.frames = r.integer("frames");
    if (c.frames < 1)
        CV_Error(Error::StsParseError, "key 'frames' must be at least 1");
    c.stageStep = r.number("stage_step");
    c.designFile = r.text("design_file");
    const Point2d o = r.pair("origin");
    // A cast of a non-integer, NaN or out-of-range double to int is undefined behaviour.
    for (double v : {o.x, o.y})
        if (!(v == std::floor(v) && std::abs(v) <= INT_MAX))
            CV_Error(Error::StsParseError, "key 'origin' must be a pair of integers [x, y]");
    c.origin = Point((int)o.x, (int)o.y);
    c.fiducialSpacing = r.integer("fiducial_spacing");
    c.fiducialArm = r.integer("fiducial_arm");
    c.pitchUm = r.number("pitch_um");
    GeometryFit& f = c.fit;
    f.geometry.rotation = r.number("geometry.rotation_deg");
    f.geometry.shift = r.pair("geometry.shift_px");
    f.geometry.magnification = r.pair("geometry.magnification");
    f.k1 = r.number("geometry.k1");
    f.sigmaRotation = r.number("sigma.rotation_deg");
    f.sigmaShift = r.pair("sigma.shift_px");
    f.sigmaMagnification = r.pair("sigma.magnification");
    f.sigmaK1 = r.number("sigma.k1");
    f.finalCost = r.number("fit.final_cost");
    f.rmsResidual = r.number("fit.rms_px");
    f.inliers = r.integer("fit.inliers");
    f.outliers = r.integer("fit.outliers");
    f.usable = r.integer("fit.usable") != 0;
    f.message = r.text("fit.message");
    // An empty sequence is written as [], which FileStorage reads back as an empty node.
    if (!node["fit"]["residuals_px"].empty())
        f.residuals = r.numbers("fit.residuals_px");
    if (!node["fit"]["inlier_mask"].empty())
        for (double v : r.numbers("fit.inlier_mask"))
            f.inlierMask.push_back(v != 0 ? 1 : 0);
    if (f.inlierMask.size() != f.residuals.size())
        CV_Error(Error::StsParseError, "keys 'fit.residuals_px' and 'fit.inlier_mask' differ in length");
    if (!node["design"].empty()) {
        c.design = r.mask("design");
        if (c.design.frames() != c.frames)
            CV_Error(Error::StsParseError, "key 'design': its T differs from 'frames'");
    }
    if (!node["measured"].empty()) {
        c.measured = r.mask("measured");
        if (c.measured.frames() != c.frames || c.measured.size() != c.sensorSize)
            CV_Error(Error::StsParseError, "key 'measured': not T masks of the sensor's size");
    }
    *this = c;
}

void MaskCalibration::save(const String& filename) const
{
    FileStorage fs(filename, FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error_(Error::StsError, ("cannot write calibration file '%s'", filename.c_str()));
    fs << "cacti_calibration"
       << "{";
    write(fs);
    fs << "}";
}

MaskCalibration MaskCalibration::load(const String& filename)
{
    MaskCalibration c;
    try {
        FileStorage fs(filename, FileStorage::READ);
        if (!fs.isOpened())
            CV_Error_(Error::StsObjectNotFound, ("cannot open calibration file '%s'", filename.c_str()));
        c.read(fs["cacti_calibration"]);
    } catch (const cv::Exception& e) {
        if (e.code == Error::StsObjectNotFound)
            throw;
        CV_Error_(Error::StsParseError,
                  ("cannot load a calibration from '%s': %s", filename.c_str(), e.err.c_str()));
    } catch (const std::length_error& e) {
        // OpenCV 4.6's YAML parser throws this, not a cv::Exception, for some malformed keys.
        CV_Error_(Error::StsParseError,
                  ("cannot load a calibration from '%s': %s", filename.c_str(), e.what()));
    }
    return c;
}

}  // namespace cacti
}  // namespace cv
