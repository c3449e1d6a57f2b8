// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Shared by the fuzz targets: quiet OpenCV, and text in FileStorage's memory mode.

#ifndef CACTI_FUZZ_COMMON_HPP
#define CACTI_FUZZ_COMMON_HPP

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

namespace cacti_fuzz {

// OpenCV logs every malformed file it is given; at tens of thousands of inputs a second that
// would drown libFuzzer's own report.
inline void silenceOpenCV()
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::redirectError([](int, const char*, const char*, const char*, int, void*) { return 0; });
}

/* Whether the input is text: no control characters but tab, CR and LF. OpenCV 4.6's parsers read
   their buffer as C strings, and a NUL inside one makes them crash or misread; no file the
   readers are meant for holds one, so such inputs would only find bugs in OpenCV. */
inline bool isText(const uint8_t* data, size_t size)
{
    for (size_t i = 0; i < size; i++)
        if (data[i] < 0x20 && data[i] != '\t' && data[i] != '\n' && data[i] != '\r')
            return false;
    return true;
}

/* Whether OpenCV 4.6's YAML parser may loop forever on this text, as it does when the first line
   of content (comments aside) is indented more than a later one, or a "---" marker has text after
   it or comes twice. Each such input costs a 10 s timeout inside OpenCV, not cacti, and no cacti
   file looks like that. fuzz/run.sh still sorts out any other hang inside OpenCV's parser. */
inline bool hangsOpenCVParser(const std::string& text)
{
    size_t firstIndent = std::string::npos;
    size_t start = 0;
    int markers = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos)
            end = text.size();
        const std::string line = text.substr(start, end - start);
        start = end + 1;
        const size_t indent = line.find_first_not_of(" \t\r");
        if (indent == std::string::npos || line[0] == '%' || line[indent] == '#')
            continue;
        if (line.compare(0, 3, "---") == 0) {
            if (line.find_first_not_of(" \t\r", 3) != std::string::npos || ++markers > 1)
                return true;
            continue;
        }
        if (firstIndent == std::string::npos)
            firstIndent = indent;
        else if (indent < firstIndent)
            return true;
    }
    return false;
}

inline std::string text(const uint8_t* data, size_t size)
{
    return std::string(reinterpret_cast<const char*>(data), size);
}

/* Opens @p text as a FileStorage in memory. Returns false for text FileStorage itself rejects:
   that is OpenCV's parser, not cacti's readers, which these targets are after. OpenCV 4.6's YAML
   parser throws std::length_error for some malformed keys instead of a cv::Exception; cacti's
   loaders turn that into a cv::Exception (test_fuzz_regressions.cpp checks it), so here it is a
   rejection too. */
inline bool openInMemory(const std::string& text, cv::FileStorage& fs)
{
    try {
        fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    } catch (const cv::Exception&) {
        return false;
    } catch (const std::length_error&) {
        return false;
    }
    return fs.isOpened();
}

// Inputs are capped so that a run spends its time on structure, not on parsing megabytes.
const size_t kMaxInput = 64 * 1024;

/* The text a reader target works on, or false when the input is not worth running: too long, not
   text, or one of the shapes that hang OpenCV's parser (the target then returns -1, which keeps it
   out of the corpus). */
inline bool readerInput(const uint8_t* data, size_t size, std::string& out)
{
    if (size > kMaxInput || !isText(data, size))
        return false;
    out = text(data, size);
    return !hangsOpenCVParser(out);
}

/* What @p write puts in an in-memory YAML file, for comparing a value written, read back and
   written again. */
template <typename Write> cv::String writtenYaml(const Write& write)
{
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    write(out);
    return out.releaseAndGetString();
}

}  // namespace cacti_fuzz

/* Every target starts with OpenCV quiet; one that needs more set-up defines
   CACTI_FUZZ_OWN_INITIALIZE and its own LLVMFuzzerInitialize. */
#ifndef CACTI_FUZZ_OWN_INITIALIZE
extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    cacti_fuzz::silenceOpenCV();
    return 0;
}
#endif

#endif
