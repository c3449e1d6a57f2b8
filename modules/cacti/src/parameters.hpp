// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Strict reading of parameter files: every Params::read checks its node here before it reads.

#ifndef OPENCV_CACTI_PARAMETERS_HPP
#define OPENCV_CACTI_PARAMETERS_HPP

#include "precomp.hpp"

namespace cv {
namespace cacti {
namespace detail {

/* Throws a cv::Exception naming the key when @p node has a key that @p known (what the same
   Params' write() gives) does not, or a value of the wrong kind: a word or a non-finite number
   where a number goes, a fraction where an integer goes, anything but 0 or 1 for a flag. Maps of
   scalars (the stop criteria) are checked member by member as "group.member"; other nested
   nodes (a dictionary) are left to their own readers, and so are the keys in @p nested, which
   write() leaves out when they hold their default. @p owner ("solver cls") starts the messages. */
void checkParameterNode(const FileNode& node, const FileNode& known, const String& owner,
                        const std::vector<String>& nested = std::vector<String>());

//! checkParameterNode() against the keys and kinds that @p params writes.
template <typename P>
void checkParameters(const FileNode& node, const P& params, const String& owner,
                     const std::vector<String>& nested = std::vector<String>())
{
    if (node.empty() || node.isNone())
        return;
    FileStorage written(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    params.write(written);
    FileStorage known(written.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    checkParameterNode(node, known.root(), owner, nested);
}

/* Reads the word under @p key of @p node, when there is one, into @p value as the value @p choices
   pairs with it. Any other word is an error that names @p owner ("CLS"), the key, the word and the
   words it takes. */
template <typename V>
void readChoice(const FileNode& node, const char* key, const char* owner,
                const std::vector<std::pair<String, V>>& choices, V& value)
{
    if (node[key].empty())
        return;
    String word;
    node[key] >> word;
    String expected;
    for (size_t i = 0; i < choices.size(); i++) {
        if (choices[i].first == word) {
            value = choices[i].second;
            return;
        }
        expected += (i == 0 ? "'" : i + 1 == choices.size() ? " or '" : ", '") + choices[i].first + "'";
    }
    CV_Error_(Error::StsParseError, ("%s '%s' is '%s'; expected %s", owner, key, word.c_str(), expected.c_str()));
}

}  // namespace detail
}  // namespace cacti
}  // namespace cv

#endif
