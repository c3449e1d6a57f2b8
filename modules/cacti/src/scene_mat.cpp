// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Scenes in the video-SCI benchmark's MATLAB files, through libmatio.

#include "precomp.hpp"

#include <memory>

#include <matio.h>

namespace cv {
namespace cacti {

namespace {

struct FileCloser
{
    void operator()(mat_t* f) const { Mat_Close(f); }
};
struct VariableFreer
{
    void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, FileCloser>;
using Variable = std::unique_ptr<matvar_t, VariableFreer>;

const char* className(matio_classes c)
{
    switch (c) {
    case MAT_C_CELL: return "a cell array";
    case MAT_C_STRUCT: return "a struct";
    case MAT_C_OBJECT: return "an object";
    case MAT_C_CHAR: return "a char array";
    case MAT_C_SPARSE: return "a sparse matrix";
    case MAT_C_FUNCTION: return "a function handle";
    case MAT_C_EMPTY: return "empty";
    default: return "of an unsupported class";
    }
}

// The OpenCV depth of a numeric MATLAB class; -1 for those OpenCV has no depth for.
int depthOf(matio_classes c)
{
    switch (c) {
    case MAT_C_DOUBLE: return CV_64F;
    case MAT_C_SINGLE: return CV_32F;
    case MAT_C_INT8: return CV_8S;
    case MAT_C_UINT8: return CV_8U;
    case MAT_C_INT16: return CV_16S;
    case MAT_C_UINT16: return CV_16U;
    case MAT_C_INT32: return CV_32S;
    default: return -1;
    }
}

/* Variable @p name of @p file as H×W frames, CV_32F, from a real H×W or H×W×N array; empty when it
   is absent and not @p required. MATLAB stores arrays column-major: element (r, c, n) is at
   r + H·(c + W·n), so frame n is the transpose of a W×H block. @p what says what it holds. */
std::vector<Mat> readFrames(mat_t* file, const String& path, const char* name, const char* what, bool required)
{
    Variable info(Mat_VarReadInfo(file, name));
    if (!info) {
        if (required)
            CV_Error_(Error::StsParseError,
                      ("'%s' has no variable '%s' (%s, an H×W×N array)", path.c_str(), name, what));
        return {};
    }
    if (info->isComplex)
        CV_Error_(Error::StsParseError, ("'%s': '%s' is complex; %s must be real", path.c_str(), name, what));
    const int depth = depthOf(info->class_type);
    if (depth < 0) {
        const bool numeric = info->class_type == MAT_C_UINT32 || info->class_type == MAT_C_INT64 ||
                             info->class_type == MAT_C_UINT64;
        CV_Error_(Error::StsParseError,
                  ("'%s': '%s' is %s; %s must be a real array of class double, single, logical or an integer "
                   "class of at most 32 bits",
                   path.c_str(), name, numeric ? "of a 64-bit or unsigned 32-bit integer class" : className(info->class_type),
                   what));
    }
    if (info->rank < 2 || info->rank > 3)
        CV_Error_(Error::StsParseError,
                  ("'%s': '%s' has %d dimensions; %s must be H×W or H×W×N", path.c_str(), name, info->rank, what));
    const size_t H = info->dims[0], W = info->dims[1], N = info->rank == 3 ? info->dims[2] : 1;
    if (H == 0 || W == 0 || N == 0 || H > (1u << 15) || W > (1u << 15) || N > (1u << 20))
        CV_Error_(Error::StsParseError, ("'%s': '%s' is %zu×%zu×%zu; %s needs 1 to 32768 rows and columns",
                                         path.c_str(), name, H, W, N, what));
    Variable v(Mat_VarRead(file, name));
    if (!v || !v->data)
        CV_Error_(Error::StsParseError, ("'%s': cannot read the data of '%s'", path.c_str(), name));
    std::vector<Mat> frames;
    const size_t bytes = CV_ELEM_SIZE1(depth) * H * W;
    for (size_t n = 0; n < N; n++) {
        const Mat columnMajor((int)W, (int)H, depth, (uchar*)v->data + n * bytes);
        Mat f;
        transpose(columnMajor, f);
        f.convertTo(f, CV_32F);
        if (!checkRange(f))
            CV_Error_(Error::StsParseError,
                      ("'%s': '%s' holds NaN or Inf (frame %zu); %s must be finite", path.c_str(), name, n + 1, what));
        frames.push_back(f);
    }
    return frames;
}

String stem(const String& path)
{
    const size_t slash = path.find_last_of('/');
    const String file = slash == String::npos ? path : path.substr(slash + 1);
    const size_t dot = file.find_last_of('.');
    return dot == String::npos ? file : file.substr(0, dot);
}

}  // namespace

Scene Scene::loadMat(const String& filename, double peak)
{
    CV_Check(peak, peak > 0 && std::isfinite(peak), "the scene's peak must be positive");
    MatFile file(Mat_Open(filename.c_str(), MAT_ACC_RDONLY));
    if (!file)
        CV_Error_(Error::StsObjectNotFound, ("cannot open the MAT-file '%s'", filename.c_str()));
    const std::vector<Mat> meas = readFrames(file.get(), filename, "meas", "the coded images", true);
    const std::vector<Mat> masks = readFrames(file.get(), filename, "mask", "the masks", true);
    const std::vector<Mat> orig = readFrames(file.get(), filename, "orig", "the ground truth", false);
    const Size size = meas[0].size();
    if (masks[0].size() != size)
        CV_Error_(Error::StsBadSize, ("'%s': 'mask' is %d×%d per sub-frame, but 'meas' is %d×%d", filename.c_str(),
                                      masks[0].rows, masks[0].cols, size.height, size.width));
    const int K = (int)meas.size(), T = (int)masks.size();
    if (!orig.empty() && (orig[0].size() != size || (int)orig.size() != K * T))
        CV_Error_(Error::StsBadSize,
                  ("'%s': 'orig' is %d×%d×%d, but 'meas' and 'mask' call for %d×%d×%d (K·T = %d·%d frames)",
                   filename.c_str(), orig[0].rows, orig[0].cols, (int)orig.size(), size.height, size.width, K * T,
                   K, T));
    Scene s;
    s.name = stem(filename);
    s.source = "MAT-file " + filename;
    s.peak = peak;
    try {
        s.mask = Mask::fromPatterns(masks);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsParseError, ("'%s': 'mask': %s", filename.c_str(), e.err.c_str()));
    }
    s.coded = meas;
    s.frames = orig;
    return s;
}

}  // namespace cacti
}  // namespace cv
