// The tests' precompiled header (ANTHRODYN_PCH, tests/CMakeLists.txt): what nearly every test
// file includes, parsed once per build. A wrapper, never included by a test itself: GCC 12
// forgets `#pragma once` of a header named directly in a precompiled header when a file then
// includes it by the same path (tests/util.hpp was parsed twice), but not of the headers that
// header includes.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/util.hpp"
