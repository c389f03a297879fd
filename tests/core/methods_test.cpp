// The method tables (engine/core/methods.h): every value of each axis has
// one entry with a unique name, names and values map both ways, and the
// view's key cycling visits the implemented methods only.
#include "engine/core/methods.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

namespace cellproj {
namespace {

template <class Mode>
void expectTableIsConsistent(int enumerators) {
  std::set<std::string_view> names;
  std::set<int> values;
  for (const MethodEntry<Mode>& entry : Methods<Mode>::entries) {
    names.insert(entry.name);
    values.insert(int(entry.mode));
    EXPECT_FALSE(entry.description.empty()) << entry.name;
    ASSERT_NE(findMethod<Mode>(entry.name), nullptr) << entry.name;
    EXPECT_EQ(findMethod<Mode>(entry.name)->mode, entry.mode);
    EXPECT_EQ(methodName(entry.mode), entry.name);
  }
  EXPECT_EQ(int(names.size()), enumerators) << Methods<Mode>::key;
  EXPECT_EQ(int(values.size()), enumerators) << Methods<Mode>::key;
  EXPECT_EQ(findMethod<Mode>("no-such-method"), nullptr);
}

TEST(Methods, EveryValueHasOneEntry) {
  expectTableIsConsistent<SubdivideMode>(5);
  expectTableIsConsistent<SortMode>(4);
  expectTableIsConsistent<ColorMethod>(6);
}

TEST(Methods, CyclingVisitsEachImplementedMethodOnceInTableOrder) {
  std::vector<ColorMethod> visited;
  ColorMethod color = ColorMethod::Average;
  for (int step = 0; step < 6; ++step) visited.push_back(color = nextMethod(color));
  const std::vector<ColorMethod> expected = {ColorMethod::PixelExp,   ColorMethod::ThickExact, ColorMethod::Preintegrated,
                                             ColorMethod::PixelExact, ColorMethod::Auto,       ColorMethod::Average};
  EXPECT_EQ(visited, expected);
  EXPECT_EQ(nextMethod(SubdivideMode::Tets), SubdivideMode::Auto);
  EXPECT_EQ(nextMethod(SubdivideMode::Auto), SubdivideMode::None);
  EXPECT_EQ(nextMethod(SortMode::Mpvonc), SortMode::Sxmpvo);
}

TEST(Methods, NamesListAndStream) {
  EXPECT_EQ(methodNames<SubdivideMode>(false), "none, problem, faces, tets, auto");
  EXPECT_EQ(methodNames<SortMode>(true), "centroid, mpvo, mpvonc, sxmpvo");
  std::ostringstream out;
  out << ColorMethod::PixelExact << " " << SortMode::Sxmpvo;
  EXPECT_EQ(out.str(), "pixel-exact sxmpvo");
}

}  // namespace
}  // namespace cellproj
