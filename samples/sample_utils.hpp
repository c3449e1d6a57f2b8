// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// What the sample programs share: writing frames, a comparison strip, medians, the summary lines.

#ifndef CACTI_SAMPLE_UTILS_HPP
#define CACTI_SAMPLE_UTILS_HPP

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/cacti.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace cacti_samples {

/* cv::CommandLineParser reads only "--key=value"; this also accepts the usual "--key value" by joining
   the two, for every key but the flags listed (and anything after a value that starts with '-'
   and is not a number). */
inline std::vector<std::string> joinOptionValues(int argc, char** argv, const std::vector<std::string>& flags)
{
    std::vector<std::string> out;
    for (int i = 0; i < argc; i++) {
        std::string a = argv[i];
        const bool option = i > 0 && a.size() > 1 && a[0] == '-' && a.find('=') == std::string::npos;
        if (option && i + 1 < argc) {
            const std::string name = a.substr(a.find_first_not_of('-'));
            const std::string next = argv[i + 1];
            const bool nextIsValue =
                !next.empty() &&
                (next[0] != '-' ||
                 (next.size() > 1 && (std::isdigit((unsigned char)next[1]) || next[1] == '.')));
            if (std::find(flags.begin(), flags.end(), name) == flags.end() && nextIsValue) {
                out.push_back(a + "=" + next);
                i++;
                continue;
            }
        }
        out.push_back(a);
    }
    return out;
}

//! A CommandLineParser over joinOptionValues' arguments (which it keeps alive).
class ArgumentParser
{
public:
    ArgumentParser(int argc, char** argv, const char* keys,
                   const std::vector<std::string>& flags = {"help", "h", "usage", "?"})
        : args_(joinOptionValues(argc, argv, flags))
    {
        for (std::string& a : args_)
            pointers_.push_back(&a[0]);
        parser_.reset(new cv::CommandLineParser((int)pointers_.size(), pointers_.data(), keys));
    }
    cv::CommandLineParser& operator*() { return *parser_; }
    cv::CommandLineParser* operator->() { return parser_.get(); }

private:
    std::vector<std::string> args_;
    std::vector<char*> pointers_;
    std::unique_ptr<cv::CommandLineParser> parser_;
};

/* Whether -key or --key (with or without =value) is on the command line. CommandLineParser::has() is
   true for every key with a default, so it cannot tell an option the user typed from its default. */
inline bool typedOption(int argc, char** argv, const std::string& key)
{
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        a = a.substr(0, a.find('='));
        if (a == "-" + key || a == "--" + key)
            return true;
    }
    return false;
}

/* parser.get<T>(name), but a value that does not parse (--iterations abc) is an error, not a silent
   0 that would be reported as some other problem later. */
template <typename T> T option(const cv::CommandLineParser& parser, const std::string& name)
{
    const T value = parser.get<T>(name);
    if (!parser.check())
        CV_Error_(cv::Error::StsBadArg,
                  ("--%s: '%s' is not a valid value", name.c_str(), parser.get<std::string>(name).c_str()));
    return value;
}

/* --params takes a FileStorage file (.yml, .yaml, .xml, .json) of the solver's parameters, as its
   write() produces, or inline "key=value,key=value" pairs with the same keys. */
inline void applySolverParams(cv::cacti::Solver& solver, const std::string& spec)
{
    const size_t dot = spec.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : spec.substr(dot);
    if (ext == ".yml" || ext == ".yaml" || ext == ".xml" || ext == ".json" || ext == ".gz") {
        cv::FileStorage fs(spec, cv::FileStorage::READ);
        if (!fs.isOpened())
            CV_Error_(cv::Error::StsObjectNotFound, ("cannot open the parameter file '%s'", spec.c_str()));
        solver.read(fs.root());
        return;
    }
    cv::cacti::setSolverParameters(solver, spec);
}

/* What every sample's main() does around its own work: --help prints the usage and returns 0; a
   cv::Exception or another std::exception from @p body is printed as "NAME: error: MESSAGE" on
   stderr, after what was already printed, and returns 1. Otherwise it returns what @p body returns. */
template <typename Body> int runSample(const char* name, cv::CommandLineParser& parser, Body body)
{
    if (parser.has("help")) {
        parser.printMessage();
        return 0;
    }
    try {
        return body();
    } catch (const cv::Exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: %s\n", name, e.err.c_str());
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: %s\n", name, e.what());
    }
    return 1;
}

//! --threads N: cv::setNumThreads(N), unless N is -1 (OpenCV's default).
inline void applyThreadsOption(const cv::CommandLineParser& parser)
{
    const int threads = option<int>(parser, "threads");
    if (threads >= 0)
        cv::setNumThreads(threads);
}

//! The names Solver::create knows, separated by spaces, for --help.
inline std::string solverList()
{
    std::string s;
    for (const cv::String& n : cv::cacti::Solver::names())
        s += n + " ";
    return s;
}

inline double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

//! An 8-bit view of a frame in 0..peak (clipped).
inline cv::Mat toDisplay(const cv::Mat& frame, double peak)
{
    cv::Mat out;
    frame.convertTo(out, CV_8U, 255.0 / peak);
    return out;
}

inline void writeImage(const std::string& path, const cv::Mat& image)
{
    if (!cv::imwrite(path, image))
        CV_Error_(cv::Error::StsError, ("cannot write '%s'", path.c_str()));
}

//! Writes frames as <dir>/<prefix>NNN.png, numbered from @p first.
inline void writeFrames(const std::string& dir, const std::string& prefix, const std::vector<cv::Mat>& frames,
                        int first, double peak)
{
    for (size_t i = 0; i < frames.size(); i++)
        writeImage(cv::format("%s/%s%03d.png", dir.c_str(), prefix.c_str(), first + (int)i),
                   toDisplay(frames[i], peak));
}

/* One measurement side by side: the coded image (scaled to its own maximum), then a row of ground
   truth frames (when given) above a row of reconstructed ones. */
inline cv::Mat comparisonStrip(const cv::Mat& coded, const std::vector<cv::Mat>& truth,
                               const std::vector<cv::Mat>& estimate, double peak)
{
    double maxCoded = 0;
    cv::minMaxLoc(coded, nullptr, &maxCoded);
    const cv::Mat codedView = toDisplay(coded, std::max(maxCoded, 1e-9));
    std::vector<cv::Mat> rows;
    for (const std::vector<cv::Mat>* set : {&truth, &estimate}) {
        if (set->empty())
            continue;
        std::vector<cv::Mat> tiles;
        for (const cv::Mat& f : *set)
            tiles.push_back(toDisplay(f, peak));
        cv::Mat row;
        cv::hconcat(tiles, row);
        rows.push_back(row);
    }
    cv::Mat frames;
    cv::vconcat(rows, frames);
    cv::Mat left(frames.rows, codedView.cols, CV_8U, cv::Scalar(0));
    codedView.copyTo(left.rowRange(0, std::min(codedView.rows, frames.rows)));
    cv::Mat strip;
    cv::hconcat(left, frames, strip);
    return strip;
}

/* The fixed summary that scripts parse: PSNR and SSIM lines only with ground truth. */
inline void printSummary(bool haveTruth, double psnr, double ssim, double msPerMeasurement)
{
    if (haveTruth) {
        std::printf("mean PSNR: %.2f dB\n", psnr);
        std::printf("mean SSIM: %.4f\n", ssim);
    }
    std::printf("time per measurement: %.1f ms (median)\n", msPerMeasurement);
}

inline void makeDirectory(const std::string& dir)
{
    if (!cv::utils::fs::createDirectories(dir))
        CV_Error_(cv::Error::StsError, ("cannot create the output folder '%s'", dir.c_str()));
}

}  // namespace cacti_samples

#endif
