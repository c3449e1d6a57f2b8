// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "test_precomp.hpp"

// Inside an OpenCV build the test binary gets OpenCV's main; standalone, gtest_main supplies it.
#ifdef __OPENCV_BUILD
CV_TEST_MAIN("")
#endif
