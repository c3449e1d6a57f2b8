// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "io.hpp"

#include <cstdio>
#include <cstring>

#include <opencv2/imgcodecs.hpp>

namespace cv {
namespace cacti {
namespace detail {

String formatIndexed(const String& pattern, int index)
{
    int conversions = 0;
    for (size_t i = 0; i < pattern.size(); i++) {
        if (pattern[i] != '%')
            continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            i++;
            continue;
        }
        size_t j = i + 1;
        while (j < pattern.size() && std::strchr("0-+ #", pattern[j]))
            j++;
        while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9')
            j++;
        if (j >= pattern.size() || !std::strchr("diu", pattern[j]))
            CV_Error_(Error::StsBadArg,
                      ("file pattern '%s' has a conversion other than an integer one (%%d, %%02d, ...)",
                       pattern.c_str()));
        conversions++;
        i = j;
    }
    if (conversions != 1)
        CV_Error_(
            Error::StsBadArg,
            ("file pattern '%s' must hold exactly one integer conversion such as %%02d", pattern.c_str()));
    char buffer[4096];
    const int n = std::snprintf(buffer, sizeof(buffer), pattern.c_str(), index);
    CV_CheckGT(n, 0, "file pattern expands to nothing");
    CV_CheckLT(n, (int)sizeof(buffer), "file pattern expands to a name that is too long");
    return String(buffer);
}

Mat readImage(const String& filename, const char* what)
{
    Mat image = imread(filename, IMREAD_UNCHANGED);
    if (image.empty())
        CV_Error_(Error::StsObjectNotFound,
                  ("cannot read %s '%s' (missing, or not an image)", what, filename.c_str()));
    return image;
}

void writeImage(const String& filename, const Mat& image)
{
    bool ok = false;
    try {
        ok = imwrite(filename, image);
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsError, ("cannot write '%s': %s", filename.c_str(), e.err.c_str()));
    }
    if (!ok)
        CV_Error_(Error::StsError, ("cannot write '%s' (does its folder exist?)", filename.c_str()));
}

void checkStorableString(const String& text, const String& key)
{
    if (text.empty())
        return;
    if (text.back() == ' ')
        CV_Error_(Error::StsParseError,
                  ("%s ends in a space, which a YAML file cannot keep: \"%s\"", key.c_str(), text.c_str()));
    const char first = text.front();
    if ((first == '"' || first == '\'') && text.back() == first)
        CV_Error_(Error::StsParseError, ("%s begins and ends with %c, which a YAML file would take for its own "
                                         "quotes and drop: %s",
                                         key.c_str(), first, text.c_str()));
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv
