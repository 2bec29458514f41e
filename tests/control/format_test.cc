// control/format.h: printf-style text of any length (the old sim/format.h
// cut every detail at 511 characters without a word).
#include "control/format.h"

#include <gtest/gtest.h>

#include <string>

namespace safecell {
namespace {

TEST(Fmt, FormatsLikePrintf) {
  EXPECT_EQ(Fmt("f = %.3f <= f_min = %.3f (%s)", 2.5, 3.5, "scaling"), "f = 2.500 <= f_min = 3.500 (scaling)");
  EXPECT_EQ(Fmt("%d of %ld", 3, 10L), "3 of 10");
  EXPECT_EQ(Fmt("%s", ""), "");
}

TEST(Fmt, LongTextIsNeverCut) {
  const std::string name(5000, 'x');
  const std::string s = Fmt("contact %s <-> %s at t = %.2f s", name.c_str(), "chest", 12.5);
  EXPECT_EQ(s.size(), std::string("contact  <-> chest at t = 12.50 s").size() + name.size());
  EXPECT_EQ(s.substr(s.size() - 9), "= 12.50 s");
}

}  // namespace
}  // namespace safecell
