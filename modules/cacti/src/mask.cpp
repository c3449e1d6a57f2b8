// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include "io.hpp"

namespace cv {
namespace cacti {

namespace {

void checkDesignArguments(Size size, int frames)
{
    CV_CheckGT(size.width, 0, "mask width must be positive");
    CV_CheckGT(size.height, 0, "mask height must be positive");
    CV_CheckGE(frames, 1, "the number of sub-frames T must be at least 1");
}

void checkOpenCount(int open, int frames)
{
    CV_CheckGE(open, 1, "P, the number of open sub-frames per pixel, must be at least 1");
    CV_CheckLE(open, frames, "P, the number of open sub-frames per pixel, must not exceed T");
}

// Thresholded i.i.d. N(0,1) draws: 1 where the draw exceeds the threshold.
Mat thresholdedGaussian(int rows, int cols, double threshold, RNG& rng)
{
    CV_Check(threshold, std::isfinite(threshold), "the random mask threshold must be finite");
    Mat g(rows, cols, CV_32F);
    rng.fill(g, RNG::NORMAL, 0.0, 1.0);
    Mat open;
    cv::threshold(g, open, threshold, 1.0, THRESH_BINARY);
    return open;
}

// Writes 1 into @p open of the @p n slots of @p cells (stride apart), chosen uniformly at random.
void chooseOpenSlots(float* cells, size_t stride, int n, int open, RNG& rng, std::vector<int>& order)
{
    order.resize(n);
    for (int i = 0; i < n; i++)
        order[i] = i;
    for (int i = 0; i < open; i++) {  // partial Fisher-Yates: the first P of a random permutation
        const int j = i + rng.uniform(0, n - i);
        std::swap(order[i], order[j]);
    }
    for (int i = 0; i < n; i++)
        cells[(size_t)i * stride] = 0.f;
    for (int i = 0; i < open; i++)
        cells[(size_t)order[i] * stride] = 1.f;
}

Mat toTransmission(const Mat& image, double scale, const String& what)
{
    CV_CheckEQ(image.channels(), 1, "mask patterns must be single-channel");
    CV_Check(scale, scale > 0 && std::isfinite(scale), "the mask scale must be positive");
    Mat f;
    image.convertTo(f, CV_32F, 1.0 / scale);
    if (!checkRange(f, true, nullptr, -1e-6, 1.0 + 1e-6))
        CV_Error_(Error::StsOutOfRange,
                  ("%s has transmissions outside 0..1 after dividing by scale %g (or NaN/Inf)", what.c_str(),
                   scale));
    return f;
}

}  // namespace

/* A stack whose patterns are one pattern moved one column right per sub-frame (a printed mask on a
   stage, read back from files) is stored as that native pattern: T times less memory, and the
   structure survives a save/load round trip. */
Mask Mask::asShiftedIfTranslated(const Mask& stack)
{
    const int T = stack.frames_;
    const Size size = stack.size();
    if (T < 2 || size.width < 2)
        return stack;
    for (int t = 0; t + 1 < T; t++) {
        const Mat a = stack.pattern(t), b = stack.pattern(t + 1);
        if (norm(b.colRange(1, size.width), a.colRange(0, size.width - 1), NORM_INF) != 0)
            return stack;
    }
    // M_t(r, c) = N(r, c + T-1-t): the last pattern holds N's first W columns, and column W-1 of
    // the earlier patterns holds the rest, one column each.
    Mat native(size.height, size.width + T - 1, CV_32F);
    stack.pattern(T - 1).copyTo(native.colRange(0, size.width));
    for (int j = size.width; j < native.cols; j++)
        stack.pattern(size.width + T - 2 - j).col(size.width - 1).copyTo(native.col(j));
    return fromNativePattern(native, T);
}

Mask::Mask() : frames_(0), shifted_(false) {}

Mask Mask::slmRandom(Size size, int frames, double threshold, uint64 seed)
{
    checkDesignArguments(size, frames);
    RNG rng(seed);
    Mask m;
    m.data_ = thresholdedGaussian(frames * size.height, size.width, threshold, rng);
    m.frames_ = frames;
    m.shifted_ = false;
    return m;
}

Mask Mask::slmNormalized(Size size, int frames, int open, uint64 seed)
{
    checkDesignArguments(size, frames);
    checkOpenCount(open, frames);
    RNG rng(seed);
    Mask m;
    m.data_.create(frames * size.height, size.width, CV_32F);
    m.frames_ = frames;
    m.shifted_ = false;
    const size_t plane = (size_t)size.area();
    std::vector<int> order;
    float* base = m.data_.ptr<float>();
    for (size_t i = 0; i < plane; i++)
        chooseOpenSlots(base + i, plane, frames, open, rng, order);
    return m;
}

Mask Mask::shiftedRandom(Size size, int frames, double threshold, uint64 seed)
{
    checkDesignArguments(size, frames);
    RNG rng(seed);
    return fromNativePattern(thresholdedGaussian(size.height, size.width + frames - 1, threshold, rng),
                             frames);
}

Mask Mask::shiftedNormalized(Size size, int frames, int open, uint64 seed)
{
    checkDesignArguments(size, frames);
    checkOpenCount(open, frames);
    RNG rng(seed);
    const int nativeCols = size.width + frames - 1;
    Mat native(size.height, nativeCols, CV_32F);
    std::vector<float> period(frames);
    std::vector<int> order;
    for (int r = 0; r < size.height; r++) {
        chooseOpenSlots(period.data(), 1, frames, open, rng, order);
        float* row = native.ptr<float>(r);
        for (int j = 0; j < nativeCols; j++)
            row[j] = period[j % frames];
    }
    return fromNativePattern(native, frames);
}

Mask Mask::design(int design, Size size, int frames, double parameter, uint64 seed)
{
    switch (design) {
    case SLM_RANDOM:
        return slmRandom(size, frames, parameter, seed);
    case SHIFTED_RANDOM:
        return shiftedRandom(size, frames, parameter, seed);
    case SLM_NORMALIZED:
    case SHIFTED_NORMALIZED: {
        const int open = cvRound(parameter);
        CV_Check(parameter, std::fabs(parameter - open) < 1e-9, "P of a normalized mask must be an integer");
        return design == SLM_NORMALIZED ? slmNormalized(size, frames, open, seed)
                                        : shiftedNormalized(size, frames, open, seed);
    }
    default:
        CV_Error_(Error::StsBadArg, ("unknown mask design %d (expected a cv::cacti::Mask::Design)", design));
    }
}

Mask Mask::fromPatterns(InputArrayOfArrays patterns, double scale)
{
    CV_Check(patterns.kind(), patterns.isMatVector() || patterns.isUMatVector() || patterns.isVector(),
             "mask patterns must be given as an array of images");
    const int T = (int)patterns.total();
    CV_CheckGE(T, 1, "a mask needs at least one pattern");
    const Size size = patterns.size(0);
    CV_Check(size, !size.empty(), "mask patterns must not be empty");
    Mask m;
    m.data_.create(T * size.height, size.width, CV_32F);
    m.frames_ = T;
    m.shifted_ = false;
    for (int t = 0; t < T; t++) {
        const Mat p = patterns.getMat(t);
        CV_CheckEQ(p.size(), size, "all mask patterns must have the same size");
        toTransmission(p, scale, format("mask pattern %d", t)).copyTo(m.pattern(t));
    }
    return asShiftedIfTranslated(m);
}

Mask Mask::reversed() const
{
    CV_Check(frames_, !empty(), "cannot reverse an empty mask");
    Mask m;
    const Size size = this->size();
    m.data_.create(frames_ * size.height, size.width, CV_32F);
    m.frames_ = frames_;
    m.shifted_ = false;
    for (int t = 0; t < frames_; t++)
        pattern(frames_ - 1 - t).copyTo(m.pattern(t));
    return m;
}

Mask Mask::withFiducials(int spacing, int arm) const
{
    CV_Check(frames_, !empty(), "cannot add fiducials to an empty mask");
    CV_CheckGE(spacing, 4, "fiducial spacing must be at least 4 rows");
    CV_Check(arm, arm >= 0 && 2 * arm + 1 < spacing, "the fiducial cross arm must be >= 0 and shorter than the spacing");
    Mask marked = *this;
    marked.data_ = data_.clone();
    // A stack holds T patterns of H rows one above the other; mark each the same way.
    const int rows = size().height, planes = shifted_ ? 1 : frames_;
    const int cols = marked.data_.cols;
    for (int p = 0; p < planes; p++) {
        Mat plane = marked.data_.rowRange(p * rows, (p + 1) * rows);
        for (int r = spacing / 2; r < rows; r += spacing)
            for (int c = spacing / 2; c < cols; c += spacing) {
                auto span = [](int centre, int half, int end) {
                    return Range(std::max(0, centre - half), std::min(end, centre + half + 1));
                };
                // Neighbouring guards must not overlap, or one mark's guard would cut another's cross.
                const int guard = std::min(arm + 2, (spacing - 1) / 2);
                plane(span(r, guard, rows), span(c, guard, cols)).setTo(0.f);
                plane(Range(r, r + 1), span(c, arm, cols)).setTo(1.f);
                plane(span(r, arm, rows), Range(c, c + 1)).setTo(1.f);
            }
    }
    return marked;
}

Mask Mask::fromNativePattern(InputArray native, int frames, double scale)
{
    CV_CheckGE(frames, 1, "the number of sub-frames T must be at least 1");
    const Mat n = native.getMat();
    CV_Check(n.cols, !n.empty(), "the native mask pattern must not be empty");
    CV_CheckGT(n.cols, frames - 1, "the native pattern of a shifted mask must be wider than T-1 columns");
    Mask m;
    m.data_ = toTransmission(n, scale, "the native mask pattern");
    m.frames_ = frames;
    m.shifted_ = true;
    return m;
}

Mask Mask::loadImages(const String& filePattern, int frames, double scale)
{
    CV_CheckGE(frames, 1, "the number of sub-frames T must be at least 1");
    // Grown as the files are read: T comes from a manifest, and a huge one must fail at the first
    // missing file, not allocate T matrices up front.
    std::vector<Mat> patterns;
    for (int t = 0; t < frames; t++) {
        const String name = detail::formatIndexed(filePattern, t);
        patterns.push_back(detail::readImage(name, "mask pattern"));
        if (patterns[t].channels() != 1)
            CV_Error_(Error::StsBadArg, ("mask pattern '%s' has %d channels; masks are single-channel images",
                                         name.c_str(), patterns[t].channels()));
        if (t > 0 && patterns[t].size() != patterns[0].size())
            CV_Error_(Error::StsBadSize,
                      ("mask pattern '%s' is %dx%d, but the first one is %dx%d", name.c_str(),
                       patterns[t].cols, patterns[t].rows, patterns[0].cols, patterns[0].rows));
    }
    return fromPatterns(patterns, scale);
}

void Mask::saveImages(const String& filePattern, double scale) const
{
    CV_Check(frames_, !empty(), "cannot save an empty mask");
    CV_Check(scale, scale > 0 && scale <= 65535, "the mask scale must be in (0, 65535]");
    const int depth = scale <= 255 ? CV_8U : CV_16U;
    for (int t = 0; t < frames_; t++) {
        Mat out;
        pattern(t).convertTo(out, depth, scale);
        detail::writeImage(detail::formatIndexed(filePattern, t), out);
    }
}

void Mask::write(FileStorage& fs) const
{
    fs << "layout" << (shifted_ ? "shifted" : "stack");
    fs << "frames" << frames_;
    fs << "rows" << size().height;
    fs << "cols" << size().width;
    fs << "data" << data_;
}

void Mask::read(const FileNode& node)
{
    if (node.empty() || !node.isMap())
        CV_Error(Error::StsParseError,
                 "a mask node must be a map with keys layout, frames, rows, cols, data");
    for (const char* key : {"layout", "frames", "rows", "cols", "data"})
        if (node[key].empty())
            CV_Error_(Error::StsParseError, ("mask node is missing the key '%s'", key));
    String layout;
    int T = 0, rows = 0, cols = 0;
    Mat data;
    node["layout"] >> layout;
    node["frames"] >> T;
    node["rows"] >> rows;
    node["cols"] >> cols;
    CV_CheckGE(T, 1, "mask 'frames' must be at least 1");
    // Without these, a shifted mask of cols <= 0 (and a large T) would match its data and have no pixels.
    CV_CheckGE(rows, 1, "mask 'rows' must be at least 1");
    CV_CheckGE(cols, 1, "mask 'cols' must be at least 1");
    if (layout != "shifted" && layout != "stack")
        CV_Error_(Error::StsParseError,
                  ("mask 'layout' is '%s'; expected 'shifted' or 'stack'", layout.c_str()));
    const bool shifted = layout == "shifted";
    // In 64 bits: cols + T - 1 and rows * T overflow int for sizes a file can claim.
    const int64 expectedCols = shifted ? (int64)cols + T - 1 : cols;
    const int64 expectedRows = shifted ? rows : (int64)rows * T;
    /* OpenCV's matrix reader allocates rows x cols before it counts the values given, so a few bytes
       claiming a huge matrix would allocate gigabytes. A matrix of the expected size has at least
       that many values, so fewer is a malformed file, rejected before anything is allocated. */
    const FileNode dataNode = node["data"];
    const int dataRows = dataNode.isMap() ? (int)dataNode["rows"] : 0;
    const int dataCols = dataNode.isMap() ? (int)dataNode["cols"] : 0;
    if (dataCols != expectedCols || dataRows != expectedRows)
        CV_Error_(Error::StsParseError,
                  ("mask 'data' is %dx%d; a %s mask of %dx%d with T=%d needs %lldx%lld", dataCols, dataRows,
                   layout.c_str(), cols, rows, T, (long long)expectedCols, (long long)expectedRows));
    const int64 values = (int64)dataNode["data"].size();
    if (values < expectedCols * expectedRows)
        CV_Error_(Error::StsParseError,
                  ("mask 'data' is %dx%d but holds only %lld values", dataCols, dataRows, (long long)values));
    const Size expected(dataCols, dataRows);
    dataNode >> data;
    if (data.empty() || data.size() != expected || data.channels() != 1)
        CV_Error_(Error::StsParseError,
                  ("mask 'data' is %dx%d; a %s mask of %dx%d with T=%d needs %dx%d", data.cols, data.rows,
                   layout.c_str(), cols, rows, T, expected.width, expected.height));
    Mat f = toTransmission(data, 1.0, "mask 'data'");
    data_ = f;
    frames_ = T;
    shifted_ = shifted;
}

Mask Mask::load(const String& filename)
{
    Mask m;
    try {
        FileStorage fs(filename, FileStorage::READ);
        if (!fs.isOpened())
            CV_Error_(Error::StsObjectNotFound, ("cannot open mask file '%s'", filename.c_str()));
        m.read(fs["cacti_mask"]);
    } catch (const cv::Exception& e) {
        CV_Error_(e.code == Error::StsObjectNotFound ? e.code : Error::StsParseError,
                  ("cannot load a mask from '%s': %s", filename.c_str(), e.err.c_str()));
    } catch (const std::length_error& e) {
        // OpenCV 4.6's YAML parser throws this, not a cv::Exception, for some malformed keys.
        CV_Error_(Error::StsParseError, ("cannot load a mask from '%s': %s", filename.c_str(), e.what()));
    }
    return m;
}

void Mask::save(const String& filename) const
{
    CV_Check(frames_, !empty(), "cannot save an empty mask");
    FileStorage fs(filename, FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error_(Error::StsError, ("cannot write mask file '%s'", filename.c_str()));
    fs << "cacti_mask"
       << "{";
    write(fs);
    fs << "}";
}

bool Mask::empty() const
{
    return data_.empty();
}
int Mask::frames() const
{
    return frames_;
}
bool Mask::isShifted() const
{
    return shifted_;
}
Mat Mask::data() const
{
    return data_;
}

Size Mask::size() const
{
    if (empty())
        return Size();
    return shifted_ ? Size(data_.cols - frames_ + 1, data_.rows) : Size(data_.cols, data_.rows / frames_);
}

Mat Mask::pattern(int t) const
{
    CV_Check(t, t >= 0 && t < frames_, "mask pattern index out of range 0..T-1");
    const Size s = size();
    if (shifted_)
        return data_(Rect(frames_ - 1 - t, 0, s.width, s.height));
    return data_.rowRange(t * s.height, (t + 1) * s.height);
}

void Mask::patterns(OutputArrayOfArrays patterns) const
{
    CV_Check(patterns.kind(), patterns.isMatVector(), "patterns() fills a std::vector<cv::Mat>");
    std::vector<Mat>& out = *static_cast<std::vector<Mat>*>(patterns.getObj());
    out.resize(frames_);
    for (int t = 0; t < frames_; t++)
        out[t] = pattern(t);
}

double Mask::density() const
{
    if (empty())
        return 0.0;
    double total = 0.0;
    for (int t = 0; t < frames_; t++)
        total += sum(pattern(t))[0];
    return total / ((double)frames_ * size().area());
}

double Mask::maxOpenFrames() const
{
    if (empty())
        return 0.0;
    Mat total = Mat::zeros(size(), CV_32F);
    for (int t = 0; t < frames_; t++)
        add(total, pattern(t), total, noArray(), CV_32F);
    double most = 0;
    minMaxLoc(total, nullptr, &most);
    return most;
}

double Mask::codedFullScale() const
{
    const double most = maxOpenFrames();
    return most > 0 ? most : 1.0;
}

void write(FileStorage& fs, const String& name, const Mask& mask)
{
    // startWriteStruct, not `fs << name`: `fs << "key" << mask` has already consumed the name.
    fs.startWriteStruct(name, FileNode::MAP);
    mask.write(fs);
    fs.endWriteStruct();
}

void read(const FileNode& node, Mask& mask, const Mask& defaultValue)
{
    if (node.empty())
        mask = defaultValue;
    else
        mask.read(node);
}

}  // namespace cacti
}  // namespace cv
