#include "pdm/common/enum_names.h"

#include <gtest/gtest.h>

#include <string>

namespace {

enum class Colour { red, green, blue };

constexpr pdm::EnumNames<Colour, 3> kColours{
    {{{Colour::red, "red"}, {Colour::green, "green"}, {Colour::blue, "blue"}}}};

TEST(EnumNames, ReadsTheTableBothWays) {
  static_assert(kColours.name(Colour::green) == "green");
  static_assert(kColours.parse("blue") == Colour::blue);
  EXPECT_EQ(kColours.name(static_cast<Colour>(7)), "?");
  EXPECT_FALSE(kColours.parse("Red").has_value());
  EXPECT_EQ(kColours.choices(), "red|green|blue");
}

TEST(EnumNames, ParseOrThrowNamesTheFieldAndTheChoices) {
  EXPECT_EQ(kColours.parse_or_throw("red", "--colour"), Colour::red);
  try {
    (void)kColours.parse_or_throw("purple", "--colour");
    FAIL() << "purple was accepted";
  } catch (const pdm::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--colour: expected red|green|blue, got 'purple'");
  }
}

}  // namespace
