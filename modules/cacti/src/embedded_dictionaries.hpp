// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Internal: the shipped dictionaries (modules/cacti/data/dictionary_WxHxT.yml), which CMake
// compiles into the library (cmake/embed_dictionaries.cmake) so that no data file has to be found
// at run time, from the build tree, an install or a test.

#ifndef OPENCV_CACTI_EMBEDDED_DICTIONARIES_HPP
#define OPENCV_CACTI_EMBEDDED_DICTIONARIES_HPP

#include <cstddef>

namespace cv {
namespace cacti {
namespace detail {

struct EmbeddedDictionary
{
    int frames;                 //!< T, from the file name
    const char* name;           //!< the file name, for messages
    const unsigned char* data;  //!< the file's bytes, NUL-terminated
    size_t size;                //!< without the NUL
};

extern const EmbeddedDictionary kEmbeddedDictionaries[];
extern const int kEmbeddedDictionaryCount;

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
