// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: file names from printf patterns, image files and YAML strings, shared by the readers.

#ifndef OPENCV_CACTI_IO_HPP
#define OPENCV_CACTI_IO_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {
namespace detail {

/* Expands a user-supplied pattern such as "mask_%02d.png" with @p index. The pattern must hold
   exactly one integer conversion (%d, %i or %u with optional flags and width; %% is a literal %):
   passing it to printf unchecked would let a stray %s read arbitrary memory. */
String formatIndexed(const String& pattern, int index);

//! imread(IMREAD_UNCHANGED) that throws cv::Exception naming the file when it is missing or unreadable.
Mat readImage(const String& filename, const char* what);

//! imwrite that throws cv::Exception naming the file when it cannot be written.
void writeImage(const String& filename, const Mat& image);

/* Throws unless @p text can be saved and read back unchanged, so that a file read and written
   again means what it meant. OpenCV 4.6's FileStorage writes a string that ends in a space without
   quotes, and its reader then drops the space; it writes a string that begins and ends with the
   same quote (", ') as it stands, and its reader then takes those quotes for the file's own, or
   fails on the quotes inside. @p key is how the error names the value, e.g.
   "simulation description: 'source.path'". */
void checkStorableString(const String& text, const String& key);

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
