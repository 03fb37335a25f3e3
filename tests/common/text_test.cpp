#include "pdm/common/text.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>

#include "pdm/common/motion_parameters.h"

namespace pdm {
namespace {

TEST(Text, FloatFormattingRoundTripsBitForBit) {
  for (float value : {0.1F, 1.0F / 3.0F, -200.0F, 1e-7F, 123456.789F}) {
    const auto parsed = parse_double(format_float(value));
    ASSERT_TRUE(parsed);
    const float back = static_cast<float>(*parsed);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(back), std::bit_cast<std::uint32_t>(value))
        << format_float(value);
  }
}

TEST(Text, StrictParsing) {
  EXPECT_EQ(parse_double(" 1.5e2 "), 150.0);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_EQ(parse_int("42"), 42);
  EXPECT_FALSE(parse_int("4.2"));
  EXPECT_EQ(format_fixed(-0.001, 2), "0.00");
}

TEST(Text, SplitWhitespace) {
  const auto parts = split_whitespace("  1\t2   3\r");
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[2], "3");
}

TEST(MotionParameters, PaperNormalisation) {
  // Half ranges of the paper's formula: 13.5, 19.5, 11.5, 0.85, 0.5.
  EXPECT_DOUBLE_EQ(kMotionParameters[0].half_range(), 13.5);
  EXPECT_DOUBLE_EQ(kMotionParameters[1].half_range(), 19.5);
  EXPECT_DOUBLE_EQ(kMotionParameters[2].half_range(), 11.5);
  EXPECT_DOUBLE_EQ(kMotionParameters[3].half_range(), 0.85);
  EXPECT_DOUBLE_EQ(kMotionParameters[4].half_range(), 0.5);
  const auto x = normalize_motion_parameters({3, 1, 1, 2.0, 2.2});
  EXPECT_DOUBLE_EQ(x[2], -2.0);
  EXPECT_DOUBLE_EQ(x[4], 1.6);
  const auto p = denormalize_motion_parameters(x);
  EXPECT_NEAR(p[3], 2.0, 1e-12);
}

}  // namespace
}  // namespace pdm
