// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <fstream>
#include <mutex>
#include <sstream>

#include <opencv2/videoio.hpp>

#include "io.hpp"
#include "mask_projection.hpp"

namespace cv {
namespace cacti {

namespace {

// ---- reading a description, with errors that name the key ------------------------------------

const char* const kWhat = "simulation description";

String keyPath(const String& where, const String& key)
{
    return where.empty() ? key : where + "." + key;
}

void checkKeys(const FileNode& map, const String& where, std::initializer_list<const char*> allowed)
{
    if (!map.isMap())
        CV_Error_(Error::StsParseError, ("%s: '%s' must be a map of keys", kWhat, where.c_str()));
    for (FileNodeIterator it = map.begin(); it != map.end(); ++it) {
        const String name = (*it).name();
        if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return name == a; }) == allowed.end()) {
            String known;
            for (const char* a : allowed)
                known += (known.empty() ? "" : ", ") + String(a);
            CV_Error_(Error::StsParseError, ("%s: unknown key '%s'; '%s' takes %s", kWhat,
                                             keyPath(where, name).c_str(), where.empty() ? "the top level" : where.c_str(),
                                             known.empty() ? "no keys" : known.c_str()));
        }
    }
}

double readNumber(const FileNode& map, const char* key, const String& where, double fallback)
{
    const FileNode n = map[key];
    if (n.empty() || n.isNone())
        return fallback;
    if (!n.isInt() && !n.isReal())
        CV_Error_(Error::StsParseError, ("%s: '%s' must be a number", kWhat, keyPath(where, key).c_str()));
    const double v = (double)n;
    if (!std::isfinite(v))
        CV_Error_(Error::StsParseError, ("%s: '%s' must be finite", kWhat, keyPath(where, key).c_str()));
    return v;
}

// A number in [lo, hi] (hi may be HUGE_VAL); lo itself is excluded when @p openBelow.
double readNumber(const FileNode& map, const char* key, const String& where, double fallback, double lo,
                  double hi, bool openBelow = false)
{
    const double v = readNumber(map, key, where, fallback);
    if (v < lo || v > hi || (openBelow && v == lo)) {
        const String range = hi == HUGE_VAL ? format(openBelow ? "> %g" : ">= %g", lo)
                                            : format(openBelow ? "in (%g, %g]" : "in [%g, %g]", lo, hi);
        CV_Error_(Error::StsOutOfRange,
                  ("%s: '%s' must be %s, not %g", kWhat, keyPath(where, key).c_str(), range.c_str(), v));
    }
    return v;
}

int readInteger(const FileNode& map, const char* key, const String& where, int fallback, int lo, int hi)
{
    const double v = readNumber(map, key, where, fallback, lo, hi);
    if (v != std::floor(v))
        CV_Error_(Error::StsParseError, ("%s: '%s' must be an integer, not %g", kWhat, keyPath(where, key).c_str(), v));
    return (int)v;
}

String readString(const FileNode& map, const char* key, const String& where, const String& fallback)
{
    const FileNode n = map[key];
    if (n.empty() || n.isNone())
        return fallback;
    if (!n.isString())
        CV_Error_(Error::StsParseError, ("%s: '%s' must be a string", kWhat, keyPath(where, key).c_str()));
    const String text = (String)n;
    detail::checkStorableString(text, format("%s: '%s'", kWhat, keyPath(where, key).c_str()));
    return text;
}

// [x, y], or one number for both.
Point2d readPair(const FileNode& map, const char* key, const String& where, Point2d fallback)
{
    const FileNode n = map[key];
    if (n.empty() || n.isNone())
        return fallback;
    if (n.isInt() || n.isReal()) {
        const double v = readNumber(map, key, where, 0);
        return Point2d(v, v);
    }
    if (!n.isSeq() || n.size() != 2 || !(n[0].isInt() || n[0].isReal()) || !(n[1].isInt() || n[1].isReal()))
        CV_Error_(Error::StsParseError, ("%s: '%s' must be a number or a pair [x, y]", kWhat, keyPath(where, key).c_str()));
    const Point2d p((double)n[0], (double)n[1]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
        CV_Error_(Error::StsParseError, ("%s: '%s' must be finite", kWhat, keyPath(where, key).c_str()));
    return p;
}

template <typename T> int indexOf(const std::vector<T>& list, const T& value)
{
    const auto it = std::find(list.begin(), list.end(), value);
    return it == list.end() ? -1 : (int)(it - list.begin());
}

String joined(const std::vector<String>& names)
{
    String s;
    for (const String& n : names)
        s += (s.empty() ? "" : ", ") + n;
    return s;
}

// ---- randomness --------------------------------------------------------------------------------

uint64 splitmix64(uint64 x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// Each exposure and each effect draws from its own stream, so that adding an effect, or simulating
// the exposures in another order, leaves every other draw as it was.
enum Stream { STREAM_JITTER = 1, STREAM_SHOT = 2, STREAM_READ = 3, STREAM_DARK = 4 };

RNG streamFor(uint64 seed, int exposure, Stream stream)
{
    const uint64 state = splitmix64(seed ^ splitmix64(((uint64)exposure << 8) | (uint64)stream));
    return RNG(state ? state : 1);  // cv::RNG treats 0 as "use the default state"
}

// Poisson(mean) draws, written here so that a seed gives the same image on every platform:
// multiplication of uniforms for small means, Hörmann's transformed rejection (PTRS) above.
double poisson(double mean, RNG& rng)
{
    if (mean <= 0)
        return 0;
    if (mean < 10) {
        const double limit = std::exp(-mean);
        double product = rng.uniform(0.0, 1.0);
        int k = 0;
        while (product > limit) {
            product *= rng.uniform(0.0, 1.0);
            k++;
        }
        return k;
    }
    const double root = std::sqrt(mean), logMean = std::log(mean);
    const double b = 0.931 + 2.53 * root, a = -0.059 + 0.02483 * b;
    const double inverseAlpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2);
    for (;;) {
        const double u = rng.uniform(0.0, 1.0) - 0.5, v = rng.uniform(0.0, 1.0);
        const double us = 0.5 - std::abs(u);
        const double k = std::floor((2 * a / us + b) * u + mean + 0.43);
        if (us >= 0.07 && v <= vr)
            return k;
        if (k < 0 || (us < 0.013 && v > us))
            continue;
        if (std::log(v) + std::log(inverseAlpha) - std::log(a / (us * us) + b) <=
            -mean + k * logMean - std::lgamma(k + 1))
            return k;
    }
}

// ---- the description ---------------------------------------------------------------------------

const std::vector<String>& builtinSources()
{
    static const std::vector<String> names = syntheticSceneNames();
    return names;
}

std::vector<String> sourceTypes()
{
    std::vector<String> types = builtinSources();
    types.push_back("video");
    types.push_back("scene_folder");
    return types;
}

const std::vector<String>& designNames()
{
    static const std::vector<String> names = MaskDesign::designNames();
    return names;
}

double defaultMotion(const String& source)
{
    if (source == "falling_balls")
        return 60;
    if (source == "thrown_cards")
        return 30;
    if (source == "playing_card")
        return 15;
    return 0;
}

// Listed effects, in the order they act.
enum Effect {
    FIDUCIALS,
    MASK_MISREGISTRATION,
    MASK_FABRICATION_BLUR,
    MASK_MOTION_BLUR,
    STAGE_JITTER,
    DUST,
    VIGNETTING,
    SHOT_NOISE,
    SATURATION,
    READ_NOISE,
    DARK_OFFSET,
    QUANTIZATION,
    EFFECT_COUNT
};

const std::vector<String>& effectList()
{
    static const std::vector<String> names = {"fiducials",         "mask_misregistration", "mask_fabrication_blur",
                                              "mask_motion_blur",  "stage_jitter",         "dust",
                                              "vignetting",        "shot_noise",           "saturation",
                                              "read_noise",        "dark_offset",          "quantization"};
    return names;
}

struct Description
{
    String name = "playing_card";
    String source = "playing_card";
    Size size = Size(256, 256);
    bool sizeGiven = true;
    double motion = 15;  // pixels per exposure, built-in scenes
    uint64 sourceSeed = 1;
    String path;
    int firstFrame = 0;

    int exposures = 4;
    int T = 10;
    double exposureMs = 13.456;
    double peak = 255;

    String design = "shifted_normalized";
    int open = MaskDesign::defaultOpen(10);
    double threshold = 0;
    uint64 maskSeed = MaskDesign::DEFAULT_SEED;
    int areaSamples = 4;

    double pixelPitchUm = 4.5;
    int bitDepth = 12;
    double fullWellE = 10000;
    double signalE = 10000;  // collected in one exposure by an always-open pixel that sees `peak`

    uint64 seed = 1;

    bool on[EFFECT_COUNT] = {};
    int fiducialSpacing = 32, fiducialArm = 2;
    double rotationDeg = 0.2;
    Point2d shiftUm = Point2d(2.0, -1.0);
    Point2d magnification = Point2d(1.004, 0.997);
    double fabricationSigmaUm = 1.0;
    int motionSamples = 8;
    double jitterSigmaUs = 30;
    double readSigmaE = 3;
    Point2d dustAt = Point2d(0.3, 0.6);  // fractions of the sensor's width and height
    double dustSigmaPx = 3, dustOpacity = 0.7;
    double vignettingStrength = 0.4;
    double darkMeanE = 100, darkSpreadE = 20;
    int margin = -1;  // cells printed around the sensor; < 0: MaskDesign::defaultMargin()

    bool any(std::initializer_list<Effect> effects) const
    {
        for (Effect e : effects)
            if (on[e])
                return true;
        return false;
    }
    bool projectsMask() const
    {
        return any({MASK_MISREGISTRATION, MASK_FABRICATION_BLUR, MASK_MOTION_BLUR, STAGE_JITTER, DUST});
    }
    bool touchesSignal() const
    {
        return any({VIGNETTING, SHOT_NOISE, SATURATION, READ_NOISE, DARK_OFFSET, QUANTIZATION});
    }
    bool builtin() const { return indexOf(builtinSources(), source) >= 0; }
};

uint64 readSeed(const FileNode& map, const char* key, const String& where, uint64 fallback)
{
    return (uint64)readNumber(map, key, where, (double)fallback, 0, 9007199254740992.0);  // 2^53
}

void readEffect(Description& d, const FileNode& item, int index)
{
    const String where = format("effects[%d]", index);
    String type;
    if (item.isString())
        type = (String)item;
    else if (item.isMap())
        type = readString(item, "type", where, "");
    else
        CV_Error_(Error::StsParseError,
                  ("%s: '%s' must be an effect name or a map with a 'type'", kWhat, where.c_str()));
    const int e = indexOf(effectList(), type);
    if (e < 0)
        CV_Error_(Error::StsParseError, ("%s: unknown effect '%s' in '%s.type'; the effects are %s", kWhat,
                                         type.c_str(), where.c_str(), joined(effectList()).c_str()));
    if (d.on[e])
        CV_Error_(Error::StsParseError, ("%s: effect '%s' is listed twice (again in '%s')", kWhat, type.c_str(), where.c_str()));
    d.on[e] = true;
    const FileNode p = item.isMap() ? item : FileNode();
    auto keys = [&](std::initializer_list<const char*> allowed) {
        if (item.isMap())
            checkKeys(item, where, allowed);
    };
    switch (e) {
    case FIDUCIALS:
        keys({"type", "every_rows", "arm"});
        d.fiducialSpacing = readInteger(p, "every_rows", where, d.fiducialSpacing, 4, 1 << 20);
        d.fiducialArm = readInteger(p, "arm", where, std::min(d.fiducialArm, (d.fiducialSpacing - 2) / 2), 0,
                                    (d.fiducialSpacing - 2) / 2);
        break;
    case MASK_MISREGISTRATION:
        keys({"type", "rotation_deg", "shift_um", "magnification"});
        d.rotationDeg = readNumber(p, "rotation_deg", where, d.rotationDeg, -45, 45);
        d.shiftUm = readPair(p, "shift_um", where, d.shiftUm);
        d.magnification = readPair(p, "magnification", where, d.magnification);
        if (d.magnification.x < 0.5 || d.magnification.x > 2 || d.magnification.y < 0.5 || d.magnification.y > 2)
            CV_Error_(Error::StsOutOfRange, ("%s: '%s.magnification' must be in [0.5, 2], not [%g, %g]", kWhat,
                                             where.c_str(), d.magnification.x, d.magnification.y));
        break;
    case MASK_FABRICATION_BLUR:
        keys({"type", "sigma_um"});
        d.fabricationSigmaUm = readNumber(p, "sigma_um", where, d.fabricationSigmaUm, 0, 1e3);
        break;
    case MASK_MOTION_BLUR:
        keys({"type", "samples_per_subframe"});
        d.motionSamples = readInteger(p, "samples_per_subframe", where, d.motionSamples, 1, 64);
        break;
    case STAGE_JITTER:
        keys({"type", "sigma_us"});
        d.jitterSigmaUs = readNumber(p, "sigma_us", where, d.jitterSigmaUs, 0, HUGE_VAL);
        break;
    case READ_NOISE:
        keys({"type", "sigma_e"});
        d.readSigmaE = readNumber(p, "sigma_e", where, d.readSigmaE, 0, HUGE_VAL);
        break;
    case DUST:
        keys({"type", "at", "sigma_px", "opacity"});
        d.dustAt = readPair(p, "at", where, d.dustAt);
        if (!(d.dustAt.x >= 0 && d.dustAt.x <= 1 && d.dustAt.y >= 0 && d.dustAt.y <= 1))
            CV_Error_(Error::StsOutOfRange, ("%s: '%s.at' must be fractions of the sensor in [0, 1], not [%g, %g]",
                                             kWhat, where.c_str(), d.dustAt.x, d.dustAt.y));
        d.dustSigmaPx = readNumber(p, "sigma_px", where, d.dustSigmaPx, 0, 1e4, true);
        d.dustOpacity = readNumber(p, "opacity", where, d.dustOpacity, 0, 1);
        break;
    case VIGNETTING:
        keys({"type", "strength"});
        d.vignettingStrength = readNumber(p, "strength", where, d.vignettingStrength, 0, 1);
        break;
    case DARK_OFFSET:
        keys({"type", "mean_e", "spread_e"});
        d.darkMeanE = readNumber(p, "mean_e", where, d.darkMeanE, 0, HUGE_VAL);
        d.darkSpreadE = readNumber(p, "spread_e", where, d.darkSpreadE, 0, HUGE_VAL);
        break;
    default:  // shot_noise, saturation and quantization take their parameters from `sensor`
        keys({"type"});
    }
}

Description parseDescription(const FileNode& root)
{
    Description d;
    if (root.empty() || root.isNone())
        return d;  // an empty description is the default one
    checkKeys(root, "", {"name", "source", "measurements", "frames_per_exposure", "exposure_ms", "peak", "mask",
                         "sensor", "seed", "effects"});
    const FileNode source = root["source"];
    if (!source.empty()) {
        checkKeys(source, "source", {"type", "width", "height", "motion_px", "seed", "path", "first_frame"});
        d.source = readString(source, "type", "source", d.source);
        if (indexOf(sourceTypes(), d.source) < 0)
            CV_Error_(Error::StsParseError, ("%s: unknown 'source.type' '%s'; the sources are %s", kWhat,
                                             d.source.c_str(), joined(sourceTypes()).c_str()));
        d.sizeGiven = d.builtin() || (!source["width"].empty() && !source["height"].empty());
        if (!d.builtin() && (source["width"].empty() != source["height"].empty()))
            CV_Error_(Error::StsParseError, ("%s: give both 'source.width' and 'source.height', or neither", kWhat));
        d.size.width = readInteger(source, "width", "source", d.size.width, d.builtin() ? 32 : 1, 1 << 15);
        d.size.height = readInteger(source, "height", "source", d.size.height, d.builtin() ? 32 : 1, 1 << 15);
        d.motion = readNumber(source, "motion_px", "source", defaultMotion(d.source), 0, 1e4);
        d.sourceSeed = readSeed(source, "seed", "source", d.sourceSeed);
        d.path = readString(source, "path", "source", "");
        d.firstFrame = readInteger(source, "first_frame", "source", 0, 0, 1 << 30);
        if (!d.builtin() && d.path.empty())
            CV_Error_(Error::StsParseError, ("%s: a '%s' source needs 'source.path'", kWhat, d.source.c_str()));
    }
    d.name = readString(root, "name", "", d.source);
    d.exposures = readInteger(root, "measurements", "", d.exposures, 1, 1 << 20);
    d.T = readInteger(root, "frames_per_exposure", "", d.T, 1, 1024);
    d.exposureMs = readNumber(root, "exposure_ms", "", d.exposureMs, 0, HUGE_VAL, true);
    d.peak = readNumber(root, "peak", "", d.peak, 0, HUGE_VAL, true);

    d.open = MaskDesign::defaultOpen(d.T);
    const FileNode mask = root["mask"];
    if (!mask.empty()) {
        checkKeys(mask, "mask", {"design", "open", "threshold", "seed", "area_samples", "margin"});
        d.design = readString(mask, "design", "mask", d.design);
        if (indexOf(designNames(), d.design) < 0)
            CV_Error_(Error::StsParseError, ("%s: unknown 'mask.design' '%s'; the designs are %s", kWhat,
                                             d.design.c_str(), joined(designNames()).c_str()));
        d.open = readInteger(mask, "open", "mask", d.open, 1, d.T);
        d.threshold = readNumber(mask, "threshold", "mask", d.threshold, -10, 10);
        d.maskSeed = readSeed(mask, "seed", "mask", d.maskSeed);
        d.areaSamples = readInteger(mask, "area_samples", "mask", d.areaSamples, 1, 16);
        d.margin = readInteger(mask, "margin", "mask", d.margin, -1, 1 << 15);
    }
    const FileNode sensor = root["sensor"];
    if (!sensor.empty()) {
        checkKeys(sensor, "sensor", {"pixel_pitch_um", "bit_depth", "full_well_e", "signal_e"});
        d.pixelPitchUm = readNumber(sensor, "pixel_pitch_um", "sensor", d.pixelPitchUm, 0, 1e3, true);
        d.bitDepth = readInteger(sensor, "bit_depth", "sensor", d.bitDepth, 1, 24);
        d.fullWellE = readNumber(sensor, "full_well_e", "sensor", d.fullWellE, 0, 1e9, true);
    }
    d.signalE = readNumber(sensor, "signal_e", "sensor", d.fullWellE, 0, 1e12, true);
    d.seed = readSeed(root, "seed", "", d.seed);

    const FileNode effects = root["effects"];
    if (!effects.empty() && !effects.isNone()) {
        if (!effects.isSeq())
            CV_Error_(Error::StsParseError, ("%s: 'effects' must be a list", kWhat));
        for (int i = 0; i < (int)effects.size(); i++)
            readEffect(d, effects[i], i);
    }
    if (d.on[MASK_MOTION_BLUR] && d.design.compare(0, 3, "slm") == 0)
        CV_Error_(Error::StsParseError, ("%s: effect 'mask_motion_blur' needs a translating mask, but 'mask.design' "
                                         "is '%s', an SLM, which switches patterns without moving",
                                         kWhat, d.design.c_str()));
    return d;
}

// FileStorage has no 64-bit integers: seeds that fit are written as int, the rest as exact doubles.
void writeSeed(FileStorage& fs, const char* key, uint64 seed)
{
    fs << key;
    if (seed <= (uint64)std::numeric_limits<int>::max())
        fs << (int)seed;
    else
        fs << (double)seed;
}

}  // namespace

// ---- the simulation ----------------------------------------------------------------------------

struct Simulation::Impl
{
    explicit Impl(const Description& description) : d(description) {}

    Description d;

    // Derived lazily, once; copies of a Simulation share them, so they are guarded.
    std::mutex lock;
    Size sourceSize;
    std::vector<Mat> folderFrames;  // a scene_folder source, read once for its size
    Mask ideal;
    Mask printed;  // the whole printed design, larger than the sensor
    Point origin;  // the printed cell under sensor pixel (0,0) in sub-frame 0
    Ptr<detail::MaskRenderer> renderer;
    Mask steadySeen;  // what the sensor sees without jitter

    Size size()
    {
        std::lock_guard<std::mutex> guard(lock);
        return sizeLocked();
    }

    Size sizeLocked()
    {
        if (d.sizeGiven)
            return d.size;
        if (sourceSize.empty()) {
            if (d.source == "video") {
                VideoCapture capture(d.path);
                Mat first;
                if (!capture.isOpened() || !capture.read(first) || first.empty())
                    CV_Error_(Error::StsObjectNotFound,
                              ("simulation source: cannot read a frame from video '%s'", d.path.c_str()));
                sourceSize = first.size();
            } else {
                folderFrames = Scene::load(d.path).frames;
                if (folderFrames.empty())
                    CV_Error_(Error::StsBadArg, ("simulation source: scene folder '%s' has no ground-truth frames",
                                                 d.path.c_str()));
                sourceSize = folderFrames[0].size();
            }
        }
        return sourceSize;
    }

    /* The printed mask is larger than the sensor, so that a misregistered or moving mask still
       covers it; the ideal mask is its part that sits on the sensor when everything is nominal. The
       design does not depend on which effects are listed, so that switching one on changes only
       what that effect changes. */
    void designMasksLocked()
    {
        if (!ideal.empty())
            return;
        MaskDesign design(sizeLocked());
        if (d.margin >= 0)
            design.margin = d.margin;
        design.kind = indexOf(designNames(), d.design);
        design.frames = d.T;
        design.open = d.open;
        design.threshold = d.threshold;
        design.seed = d.maskSeed;
        if (d.on[FIDUCIALS]) {
            design.fiducialSpacing = d.fiducialSpacing;
            design.fiducialArm = d.fiducialArm;
        }
        printed = design.printedMask();
        origin = design.origin();
        ideal = design.sensorMask(printed);
    }

    Mask idealMask()
    {
        std::lock_guard<std::mutex> guard(lock);
        designMasksLocked();
        return ideal;
    }

    StageMotion motionFor(int exposure) const
    {
        StageMotion motion;
        motion.continuous = d.on[MASK_MOTION_BLUR];
        motion.samplesPerSubframe = d.motionSamples;
        if (exposure >= 0 && d.on[STAGE_JITTER]) {
            const double subframeUs = d.exposureMs * 1e3 / d.T;
            RNG rng = streamFor(d.seed, exposure, STREAM_JITTER);
            for (int k = 0; k <= d.T; k++)
                motion.triggerDelays.push_back(rng.gaussian(d.jitterSigmaUs / subframeUs));
        }
        return motion;
    }

    // exposure < 0: the masks without jitter.
    Mask seenMask(int exposure)
    {
        std::lock_guard<std::mutex> guard(lock);
        designMasksLocked();
        if (!d.projectsMask())
            return ideal;
        if (!renderer) {
            MaskGeometry geometry;
            if (d.on[MASK_MISREGISTRATION]) {
                geometry.rotation = d.rotationDeg;
                geometry.shift = d.shiftUm / d.pixelPitchUm;
                geometry.magnification = d.magnification;
            }
            const double blur = d.on[MASK_FABRICATION_BLUR] ? d.fabricationSigmaUm / d.pixelPitchUm : 0.0;
            renderer = makePtr<detail::MaskRenderer>(printed, sizeLocked(), origin, geometry, blur, d.areaSamples);
        }
        if (exposure < 0 || !d.on[STAGE_JITTER]) {
            if (steadySeen.empty())
                steadySeen = underDust(renderer->expose(motionFor(-1)));
            return steadySeen;
        }
        return underDust(renderer->expose(motionFor(exposure)));
    }

    /* A speck on the cover glass in front of the mask: it stays where it is on the sensor while the
       mask moves, and takes up to `opacity` of the light through every pattern, in a Gaussian of
       σ = sigma_px around `at`. */
    Mask underDust(const Mask& seen) const
    {
        if (!d.on[DUST])
            return seen;
        const Size size = seen.size();
        const Point2d centre(d.dustAt.x * size.width, d.dustAt.y * size.height);
        Mat transmission(size, CV_32F);
        for (int r = 0; r < size.height; r++)
            for (int c = 0; c < size.width; c++) {
                const Point2d q = Point2d(c, r) - centre;
                transmission.at<float>(r, c) =
                    (float)(1 - d.dustOpacity * std::exp(-q.ddot(q) / (2 * d.dustSigmaPx * d.dustSigmaPx)));
            }
        std::vector<Mat> patterns(seen.frames());
        for (int t = 0; t < seen.frames(); t++)
            patterns[t] = seen.pattern(t).mul(transmission);
        return Mask::fromPatterns(patterns);
    }

    void renderFrames(std::vector<Mat>& frames)
    {
        std::lock_guard<std::mutex> guard(lock);
        const int count = d.exposures * d.T;
        const Size size = sizeLocked();
        if (d.builtin()) {
            renderSyntheticScene(d.source, size, count, d.T, d.motion, d.sourceSeed, frames);
            return;
        }
        frames.clear();
        if (d.source == "video") {
            // Any video or image sequence (a printf pattern such as frame_%04d.png) VideoCapture opens.
            VideoCapture capture(d.path);
            if (!capture.isOpened())
                CV_Error_(Error::StsObjectNotFound, ("simulation source: cannot open video '%s'", d.path.c_str()));
            Mat frame;
            for (int i = 0; i < d.firstFrame + count; i++) {
                if (!capture.read(frame) || frame.empty())
                    CV_Error_(Error::StsOutOfRange,
                              ("simulation source: video '%s' has %d frames, but frames %d..%d are needed "
                               "(source.first_frame + measurements x frames_per_exposure)",
                               d.path.c_str(), i, d.firstFrame, d.firstFrame + count - 1));
                if (i >= d.firstFrame)
                    frames.push_back(toGrayFloat(frame, size));
            }
            return;
        }
        if ((int)folderFrames.size() < d.firstFrame + count)  // sizeLocked() read them unless a size was given
            folderFrames = Scene::load(d.path).frames;
        if ((int)folderFrames.size() < d.firstFrame + count)
            CV_Error_(Error::StsOutOfRange, ("simulation source: scene folder '%s' has %d ground-truth frames, but "
                                             "frames %d..%d are needed",
                                             d.path.c_str(), (int)folderFrames.size(), d.firstFrame,
                                             d.firstFrame + count - 1));
        for (int i = 0; i < count; i++)
            frames.push_back(toGrayFloat(folderFrames[d.firstFrame + i], size));
    }

    static Mat toGrayFloat(const Mat& frame, Size size)
    {
        Mat gray = frame;
        if (frame.channels() == 3)
            cvtColor(frame, gray, COLOR_BGR2GRAY);
        else if (frame.channels() == 4)
            cvtColor(frame, gray, COLOR_BGRA2GRAY);
        Mat f;
        gray.convertTo(f, CV_32F);
        if (f.size() != size)
            resize(f, f, size, 0, 0, INTER_AREA);
        return f;
    }

    /* The sensor, in electrons: photons arrive as a Poisson process, the well holds at most
       full_well_e, the readout adds Gaussian noise, and the ADC maps the full well onto 2^bits codes.
       Only what is listed is computed; with nothing listed the coded image is left untouched. */
    void code(const std::vector<Mat>& frames, const Mask& seen, int exposure, Mat& coded) const
    {
        CV_CheckEQ((int)frames.size(), d.T, "capture() codes exactly T = frames_per_exposure frames");
        std::vector<Mat> input = frames;
        for (Mat& f : input)
            if (f.depth() != CV_32F)
                f.convertTo(f, CV_32F);
        sense(input, seen, coded);
        applySensor(coded, exposure);
    }

    void applySensor(Mat& coded, int exposure) const
    {
        if (!d.touchesSignal())
            return;
        const double electronsPerUnit = d.signalE / (d.T * d.peak);
        const double codes = std::ldexp(1.0, d.bitDepth) - 1;
        const double lsb = d.fullWellE / codes;
        RNG shot = streamFor(d.seed, exposure, STREAM_SHOT);
        RNG read = streamFor(d.seed, exposure, STREAM_READ);
        // The dark offset is a fixed pattern: the same stream for every exposure.
        RNG dark = streamFor(d.seed, 0, STREAM_DARK);
        const Point2d centre((coded.cols - 1) / 2.0, (coded.rows - 1) / 2.0);
        const double corner = std::max(centre.ddot(centre), 1e-12);
        for (int r = 0; r < coded.rows; r++) {
            float* row = coded.ptr<float>(r);
            for (int c = 0; c < coded.cols; c++) {
                double e = row[c] * electronsPerUnit;
                if (d.on[VIGNETTING]) {
                    // The lens's fall-off, 1 − strength·(r / r_corner)²: `strength` lost at the corners.
                    const Point2d q = Point2d(c, r) - centre;
                    e *= 1 - d.vignettingStrength * q.ddot(q) / corner;
                }
                if (d.on[SHOT_NOISE])
                    e = poisson(e, shot);
                if (d.on[SATURATION])
                    e = std::min(e, d.fullWellE);
                if (d.on[READ_NOISE])
                    e += read.gaussian(d.readSigmaE);
                if (d.on[DARK_OFFSET])
                    e += d.darkMeanE + d.darkSpreadE * (dark.uniform(0.0, 1.0) - 0.5);
                if (d.on[QUANTIZATION])
                    e = std::min(std::max(std::round(e / lsb), 0.0), codes) * lsb;
                row[c] = (float)(e / electronsPerUnit);
            }
        }
    }
};

Simulation::Simulation() : impl_(makePtr<Impl>(Description())) {}

namespace {

// Every field of @p p as @p d has it: the defaults of Params() are Description's.
void fillParams(const Description& d, Simulation::Params& p)
{
    p.name = d.name;
    p.source = d.source;
    p.size = d.sizeGiven ? d.size : Size();
    p.motionPx = d.motion;
    p.sourceSeed = d.sourceSeed;
    p.path = d.path;
    p.firstFrame = d.firstFrame;
    p.measurements = d.exposures;
    p.framesPerExposure = d.T;
    p.exposureMs = d.exposureMs;
    p.peak = d.peak;
    p.design = d.design;
    p.open = d.open;
    p.threshold = d.threshold;
    p.maskSeed = d.maskSeed;
    p.areaSamples = d.areaSamples;
    p.pixelPitchUm = d.pixelPitchUm;
    p.bitDepth = d.bitDepth;
    p.fullWellE = d.fullWellE;
    p.signalE = d.signalE;
    p.seed = d.seed;
    p.effects.clear();
    for (int e = 0; e < EFFECT_COUNT; e++)
        if (d.on[e])
            p.effects.push_back(effectList()[e]);
    p.fiducialEveryRows = d.fiducialSpacing;
    p.fiducialArm = d.fiducialArm;
    p.rotationDeg = d.rotationDeg;
    p.shiftUm = d.shiftUm;
    p.magnification = d.magnification;
    p.fabricationSigmaUm = d.fabricationSigmaUm;
    p.motionSamplesPerSubframe = d.motionSamples;
    p.jitterSigmaUs = d.jitterSigmaUs;
    p.readNoiseSigmaE = d.readSigmaE;
    p.dustAt = d.dustAt;
    p.dustSigmaPx = d.dustSigmaPx;
    p.dustOpacity = d.dustOpacity;
    p.vignettingStrength = d.vignettingStrength;
    p.darkOffsetMeanE = d.darkMeanE;
    p.darkOffsetSpreadE = d.darkSpreadE;
    p.margin = d.margin;
}

/* @p p as a description, keys at their "default" left out, for parseDescription() to check: the
   fields then get exactly the checks, and the messages, of a description's keys. Text goes through
   write(), not <<: `fs << value` takes a value that starts with '{', '[', '}' or ']' for the start
   or end of a structure, which corrupts the file. */
void writeParams(FileStorage& fs, const Simulation::Params& p)
{
    if (!p.name.empty())
        cv::write(fs, "name", p.name);
    fs << "source" << "{";
    cv::write(fs, "type", p.source);
    if (!p.size.empty())
        fs << "width" << p.size.width << "height" << p.size.height;
    if (indexOf(builtinSources(), p.source) >= 0) {
        if (p.motionPx >= 0)
            fs << "motion_px" << p.motionPx;
        writeSeed(fs, "seed", p.sourceSeed);
    } else {
        if (!p.path.empty())
            cv::write(fs, "path", p.path);
        fs << "first_frame" << p.firstFrame;
    }
    fs << "}";
    fs << "measurements" << p.measurements << "frames_per_exposure" << p.framesPerExposure << "exposure_ms"
       << p.exposureMs << "peak" << p.peak;
    fs << "mask" << "{";
    cv::write(fs, "design", p.design);
    if (p.open != 0)
        fs << "open" << p.open;
    fs << "threshold" << p.threshold;
    writeSeed(fs, "seed", p.maskSeed);
    fs << "area_samples" << p.areaSamples;
    if (p.margin >= 0)
        fs << "margin" << p.margin;
    fs << "}";
    fs << "sensor" << "{" << "pixel_pitch_um" << p.pixelPitchUm << "bit_depth" << p.bitDepth << "full_well_e"
       << p.fullWellE;
    if (p.signalE != 0)
        fs << "signal_e" << p.signalE;
    fs << "}";
    writeSeed(fs, "seed", p.seed);
    fs << "effects" << "[";
    for (const String& name : p.effects) {
        fs << "{";
        cv::write(fs, "type", name);
        switch (indexOf(effectList(), name)) {
        case FIDUCIALS:
            fs << "every_rows" << p.fiducialEveryRows;
            if (p.fiducialArm >= 0)
                fs << "arm" << p.fiducialArm;
            break;
        case MASK_MISREGISTRATION:
            fs << "rotation_deg" << p.rotationDeg << "shift_um" << std::vector<double>{p.shiftUm.x, p.shiftUm.y}
               << "magnification" << std::vector<double>{p.magnification.x, p.magnification.y};
            break;
        case MASK_FABRICATION_BLUR: fs << "sigma_um" << p.fabricationSigmaUm; break;
        case MASK_MOTION_BLUR: fs << "samples_per_subframe" << p.motionSamplesPerSubframe; break;
        case STAGE_JITTER: fs << "sigma_us" << p.jitterSigmaUs; break;
        case READ_NOISE: fs << "sigma_e" << p.readNoiseSigmaE; break;
        case DUST:
            fs << "at" << std::vector<double>{p.dustAt.x, p.dustAt.y} << "sigma_px" << p.dustSigmaPx << "opacity"
               << p.dustOpacity;
            break;
        case VIGNETTING: fs << "strength" << p.vignettingStrength; break;
        case DARK_OFFSET: fs << "mean_e" << p.darkOffsetMeanE << "spread_e" << p.darkOffsetSpreadE; break;
        default: break;  // an unknown name is for parseDescription() to name
        }
        fs << "}";
    }
    fs << "]";
}

// The description with every default filled in.
void writeDescription(FileStorage& fs, const Description& d)
{
    Simulation::Params p;
    fillParams(d, p);
    writeParams(fs, p);
}

}  // namespace

Simulation::Params::Params()
{
    fillParams(Description(), *this);
    // Left to follow T, the source and the fiducial spacing, as when a description omits them.
    name.clear();
    open = 0;
    motionPx = -1;
    signalE = 0;
    fiducialArm = -1;
}

Simulation::Simulation(const Params& params)
{
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    writeParams(fs, params);
    FileStorage text(fs.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    impl_ = makePtr<Impl>(parseDescription(text.root()));
}

Simulation::Params Simulation::getParams() const
{
    Params p;
    fillParams(impl_->d, p);
    return p;
}

namespace {

// FileStorage tells YAML from XML and JSON by the first characters and wants YAML to start with
// its "%YAML" header, which hand-written descriptions often leave out.
Simulation parseText(const String& text, const String& origin)
{
    const size_t first = text.find_first_not_of(" \t\r\n");
    const char lead = first == String::npos ? 0 : text[first];
    const bool headed = lead == '%' || lead == '<' || lead == '{';
    FileStorage fs;
    try {
        fs.open(headed ? text : "%YAML:1.0\n---\n" + text, FileStorage::READ | FileStorage::MEMORY);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsParseError, ("cannot parse %s: %s", origin.c_str(), e.err.c_str()));
    } catch (const std::length_error& e) {
        // OpenCV 4.6's YAML parser throws this, not a cv::Exception, for some malformed keys.
        CV_Error_(Error::StsParseError, ("cannot parse %s: %s", origin.c_str(), e.what()));
    }
    if (!fs.isOpened())
        CV_Error_(Error::StsParseError, ("cannot parse %s", origin.c_str()));
    Simulation s;
    s.read(fs.root());
    return s;
}

}  // namespace

Simulation Simulation::load(const String& filename)
{
    std::ifstream in(filename, std::ios::binary);
    if (!in)
        CV_Error_(Error::StsObjectNotFound, ("cannot open simulation description '%s'", filename.c_str()));
    std::ostringstream text;
    text << in.rdbuf();
    return parseText(text.str(), "simulation description '" + filename + "'");
}

Simulation Simulation::parse(const String& description)
{
    return parseText(description, "the simulation description");
}

void Simulation::read(const FileNode& node)
{
    impl_ = makePtr<Impl>(parseDescription(node));
}

void Simulation::write(FileStorage& fs) const
{
    writeDescription(fs, impl_->d);
}

void write(FileStorage& fs, const String& name, const Simulation& simulation)
{
    fs << name << "{";
    simulation.write(fs);
    fs << "}";
}

std::vector<String> Simulation::effectNames()
{
    return effectList();
}

std::vector<String> Simulation::maskEffectNames()
{
    std::vector<String> names;
    for (int e = FIDUCIALS; e <= DUST; e++)
        names.push_back(effectList()[e]);
    return names;
}

std::vector<String> Simulation::effects() const
{
    std::vector<String> listed;
    for (int e = 0; e < EFFECT_COUNT; e++)
        if (impl_->d.on[e])
            listed.push_back(effectList()[e]);
    return listed;
}

String Simulation::name() const
{
    return impl_->d.name;
}
Size Simulation::size() const
{
    return impl_->size();
}
int Simulation::framesPerExposure() const
{
    return impl_->d.T;
}
int Simulation::exposures() const
{
    return impl_->d.exposures;
}
double Simulation::peak() const
{
    return impl_->d.peak;
}

Mask Simulation::idealMask() const
{
    return impl_->idealMask();
}

Mask Simulation::seenMask(int exposure) const
{
    CV_CheckGE(exposure, 0, "the exposure index must be >= 0");
    return impl_->seenMask(exposure);
}

void Simulation::renderFrames(OutputArrayOfArrays frames) const
{
    CV_Check(frames.kind(), frames.isMatVector(), "frames are rendered into a std::vector<cv::Mat>");
    impl_->renderFrames(*static_cast<std::vector<Mat>*>(frames.getObj()));
}

void Simulation::capture(InputArrayOfArrays frames, int exposure, OutputArray coded) const
{
    CV_CheckGE(exposure, 0, "the exposure index must be >= 0");
    std::vector<Mat> input;
    frames.getMatVector(input);
    Mat y;
    impl_->code(input, impl_->seenMask(exposure), exposure, y);
    coded.assign(y);
}

void Simulation::readOut(InputArray noiseless, int exposure, OutputArray coded) const
{
    CV_CheckGE(exposure, 0, "the exposure index must be >= 0");
    CV_CheckEQ(noiseless.type(), CV_32FC1, "readOut() takes a CV_32F coded image, as sense() makes");
    Mat y = noiseless.getMat().clone();
    impl_->applySensor(y, exposure);
    coded.assign(y);
}

Scene Simulation::run() const
{
    std::vector<Mat> frames;
    renderFrames(frames);
    const int T = impl_->d.T;
    Scene scene;
    scene.name = impl_->d.name;
    const std::vector<String> listed = effects();
    scene.source = "simulated by cv::cacti::Simulation (" + impl_->d.source + "; effects: " +
                   (listed.empty() ? String("none") : joined(listed)) + ")";
    scene.peak = impl_->d.peak;
    scene.frames = frames;
    scene.mask = impl_->seenMask(-1);
    for (int k = 0; k < impl_->d.exposures; k++) {
        Mat coded;
        const std::vector<Mat> group(frames.begin() + k * T, frames.begin() + (k + 1) * T);
        const Mask seen = impl_->d.on[STAGE_JITTER] ? impl_->seenMask(k) : scene.mask;
        impl_->code(group, seen, k, coded);
        scene.coded.push_back(coded);
        if (impl_->d.on[STAGE_JITTER])
            scene.measurementMasks.push_back(seen);
    }
    return scene;
}

}  // namespace cacti
}  // namespace cv
