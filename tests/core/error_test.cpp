#include <gtest/gtest.h>
#include "engine/core/error.h"
TEST(InputError, MessageNamesFilePlaceProblem) {
  cellproj::InputError e("a.vtk", "line 3", "bad");
  EXPECT_STREQ(e.what(), "a.vtk: line 3: bad");
  cellproj::InputError whole("a.vtk", "", "empty file");
  EXPECT_STREQ(whole.what(), "a.vtk: empty file");
}
