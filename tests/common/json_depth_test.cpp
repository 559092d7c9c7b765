// FindJsonNestingBeyond: the bracket scan every reader of outside JSON runs
// before parsing (results.json, rosbridge frames).

#include "waco/common/json_depth.hpp"

#include <gtest/gtest.h>

#include <string>

namespace waco::common {
namespace {

TEST(JsonDepth, AtTheLimitPassesOneDeeperIsFoundAtItsBracket) {
  const std::string at_limit = std::string(4, '[') + std::string(4, ']');
  EXPECT_FALSE(FindJsonNestingBeyond(at_limit, 4));
  const std::string deeper = "{\"a\":\n [[{\"b\": [1]}]]}";   // 5 levels: the '[' before 1 is the fifth
  const auto excess = FindJsonNestingBeyond(deeper, 4);
  ASSERT_TRUE(excess);
  EXPECT_EQ(excess->line, 2u);
  EXPECT_EQ(excess->byte, deeper.find("[1]"));
  EXPECT_FALSE(FindJsonNestingBeyond(deeper, 5));
}

TEST(JsonDepth, BracketsInStringsDoNotCount) {
  EXPECT_FALSE(FindJsonNestingBeyond(R"({"s": "[[[[{{{{", "t": "\"[[[[\\"})", 1));
  // An escaped backslash ends the escape: the quote after it closes the string.
  const std::string text = R"(["\\", [[]]])";
  ASSERT_TRUE(FindJsonNestingBeyond(text, 2));
  EXPECT_EQ(FindJsonNestingBeyond(text, 2)->byte, text.find("[]"));
}

TEST(JsonDepth, StrayClosersBuyNoExtraLevels) {
  const std::string text = std::string(10, ']') + std::string(3, '[');
  ASSERT_TRUE(FindJsonNestingBeyond(text, 2));
  EXPECT_EQ(FindJsonNestingBeyond(text, 2)->byte, 12u);
}

}  // namespace
}  // namespace waco::common
