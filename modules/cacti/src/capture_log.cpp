// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "opencv2/cacti/capture_log.hpp"

namespace cv {
namespace cacti {

namespace {

const char* const kHeader = "index,frame_id,trigger_time_ns,exposure_ns,bit_depth,frames,sweep";
const int kFields = 7;

//! A whole decimal integer in [least, most], or an error naming the file, the line and the column.
long long integerField(const std::string& text, long long least, long long most, const String& file, int line,
                       const char* column)
{
    errno = 0;
    char* end = nullptr;
    const long long v = text.empty() ? 0 : std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE || v < least || v > most)
        CV_Error_(Error::StsParseError, ("capture log '%s' line %d: %s '%s' is not a whole number in [%lld, %lld]",
                                         file.c_str(), line, column, text.c_str(), least, most));
    return v;
}

uint64 frameIdField(const std::string& text, const String& file, int line)
{
    errno = 0;
    char* end = nullptr;
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    const unsigned long long v = digits ? std::strtoull(text.c_str(), &end, 10) : 0;
    if (!digits || errno == ERANGE)
        CV_Error_(Error::StsParseError, ("capture log '%s' line %d: frame_id '%s' is not a whole number >= 0",
                                         file.c_str(), line, text.c_str()));
    return (uint64)v;
}

}  // namespace

struct CaptureLogWriter::Impl
{
    FILE* file = nullptr;
    String name;
};

CaptureLogWriter::CaptureLogWriter() : impl_(makePtr<Impl>()) {}

CaptureLogWriter::~CaptureLogWriter()
{
    close();
}

void CaptureLogWriter::open(const String& filename)
{
    close();
    impl_->file = std::fopen(filename.c_str(), "w");
    if (!impl_->file)
        CV_Error_(Error::StsError, ("cannot create the capture log '%s': %s", filename.c_str(), std::strerror(errno)));
    impl_->name = filename;
    if (std::fprintf(impl_->file, "%s\n", kHeader) < 0 || std::fflush(impl_->file) != 0)
        CV_Error_(Error::StsError, ("cannot write the capture log '%s'", filename.c_str()));
}

bool CaptureLogWriter::isOpened() const
{
    return impl_->file != nullptr;
}

void CaptureLogWriter::write(const CaptureRecord& r)
{
    CV_Check(isOpened(), isOpened(), "the capture log is not open");
    CV_Check(r.bitDepth, r.bitDepth >= 1 && r.bitDepth <= 16, "a coded pixel has 1 to 16 significant bits");
    CV_Check(r.frames, r.frames >= 1, "a capture record needs T >= 1");
    if (r.index < 0)
        CV_Error_(Error::StsOutOfRange, ("a capture record's index is >= 0, not %lld", (long long)r.index));
    // One fprintf, then a flush: the line reaches the file whole or, if the process dies first,
    // not terminated, which the reader drops.
    if (std::fprintf(impl_->file, "%lld,%llu,%lld,%lld,%d,%d,%s\n", (long long)r.index, (unsigned long long)r.frameId,
                     (long long)r.triggerTimeNs, (long long)r.exposureNs, r.bitDepth, r.frames,
                     r.reverse ? "reverse" : "forward") < 0 ||
        std::fflush(impl_->file) != 0)
        CV_Error_(Error::StsError, ("cannot write the capture log '%s'", impl_->name.c_str()));
}

void CaptureLogWriter::close()
{
    if (impl_ && impl_->file) {
        std::fclose(impl_->file);
        impl_->file = nullptr;
    }
}

std::vector<CaptureRecord> readCaptureLog(const String& filename)
{
    std::ifstream in(filename.c_str(), std::ios::binary);
    if (!in)
        CV_Error_(Error::StsObjectNotFound, ("cannot open the capture log '%s'", filename.c_str()));
    std::stringstream whole;
    whole << in.rdbuf();
    const std::string text = whole.str();
    std::vector<std::string> lines;
    size_t start = 0;
    for (size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1)
        lines.push_back(text.substr(start, nl - start));
    // What follows the last newline is a line cut short; it is left out.
    if (lines.empty() || lines[0] != kHeader)
        CV_Error_(Error::StsParseError, ("'%s' is not a capture log: its first line must be \"%s\"", filename.c_str(),
                                         kHeader));
    std::vector<CaptureRecord> records;
    for (size_t i = 1; i < lines.size(); i++) {
        const int line = (int)i + 1;
        std::vector<std::string> f;
        std::stringstream fields(lines[i]);
        for (std::string item; std::getline(fields, item, ',');)
            f.push_back(item);
        if (!lines[i].empty() && lines[i].back() == ',')
            f.push_back(std::string());
        if ((int)f.size() != kFields)
            CV_Error_(Error::StsParseError, ("capture log '%s' line %d has %d fields, not %d", filename.c_str(), line,
                                             (int)f.size(), kFields));
        CaptureRecord r;
        r.index = integerField(f[0], 0, INT64_MAX, filename, line, "index");
        r.frameId = frameIdField(f[1], filename, line);
        r.triggerTimeNs = integerField(f[2], -1, INT64_MAX, filename, line, "trigger_time_ns");
        r.exposureNs = integerField(f[3], -1, INT64_MAX, filename, line, "exposure_ns");
        r.bitDepth = (int)integerField(f[4], 1, 16, filename, line, "bit_depth");
        r.frames = (int)integerField(f[5], 1, 1 << 20, filename, line, "frames");
        if (f[6] != "forward" && f[6] != "reverse")
            CV_Error_(Error::StsParseError, ("capture log '%s' line %d: sweep '%s' is neither forward nor reverse",
                                             filename.c_str(), line, f[6].c_str()));
        r.reverse = f[6] == "reverse";
        if (r.index != (int64)records.size())
            CV_Error_(Error::StsParseError, ("capture log '%s' line %d: index %lld where %d was due; the log must "
                                             "list every coded image in order",
                                             filename.c_str(), line, (long long)r.index, (int)records.size()));
        records.push_back(r);
    }
    return records;
}

}  // namespace cacti
}  // namespace cv
