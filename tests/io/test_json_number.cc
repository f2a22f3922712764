// io::JsonIntegerFits: the one rule by which every JSON reader takes an integer field.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "shapetrack/io/json_number.h"

namespace {

using nlohmann::json;
using shapetrack::io::JsonIntegerFits;

TEST(JsonIntegerFits, IntegersFitTheirTypeUpToItsBounds) {
  EXPECT_TRUE(JsonIntegerFits<int>(json::parse("0")));
  EXPECT_TRUE(JsonIntegerFits<int>(json::parse("-2147483648")));
  EXPECT_TRUE(JsonIntegerFits<int>(json::parse("2147483647")));
  EXPECT_FALSE(JsonIntegerFits<int>(json::parse("2147483648")));
  EXPECT_FALSE(JsonIntegerFits<int>(json::parse("-2147483649")));
  EXPECT_FALSE(JsonIntegerFits<int>(json::parse("18446744073709551615")));  // stored unsigned

  EXPECT_TRUE(JsonIntegerFits<std::uint64_t>(json::parse("18446744073709551615")));
  EXPECT_FALSE(JsonIntegerFits<std::uint64_t>(json::parse("-1")));
  EXPECT_TRUE(JsonIntegerFits<std::uint16_t>(json::parse("65535")));
  EXPECT_FALSE(JsonIntegerFits<std::uint16_t>(json::parse("65536")));
  EXPECT_FALSE(JsonIntegerFits<std::uint16_t>(json::parse("-65536")));
  EXPECT_TRUE(JsonIntegerFits<std::int64_t>(json::parse("-9223372036854775808")));
  EXPECT_FALSE(JsonIntegerFits<std::int64_t>(json::parse("9223372036854775808")));
}

TEST(JsonIntegerFits, NonIntegersNeverFit) {
  // 91e99 and 2.5 would reach nlohmann's float-to-int cast (UB or silent truncation).
  for (const char* text : {"91e99", "2.5", "1.0", "-0.0", "\"3\"", "true", "null", "[1]", "{}"}) {
    EXPECT_FALSE(JsonIntegerFits<int>(json::parse(text))) << text;
    EXPECT_FALSE(JsonIntegerFits<std::uint64_t>(json::parse(text))) << text;
  }
  EXPECT_FALSE(JsonIntegerFits<int>(json(std::numeric_limits<double>::quiet_NaN())));
}

}  // namespace
