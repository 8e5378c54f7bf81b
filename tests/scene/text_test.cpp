// Number and string spelling shared by messages and the generated reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "scene/text.h"

namespace {

using rime::scene::formatFloat;
using rime::scene::formatInt;
using rime::scene::quoteString;

TEST(FormatFloat, PlainDigitsForEverydayValues) {
    EXPECT_EQ(formatFloat(0), "0");
    EXPECT_EQ(formatFloat(24), "24");
    EXPECT_EQ(formatFloat(0.05), "0.05");
    EXPECT_EQ(formatFloat(0.002), "0.002");
    EXPECT_EQ(formatFloat(-2), "-2");
    EXPECT_EQ(formatFloat(-0.1), "-0.1");
    EXPECT_EQ(formatFloat(1500), "1500");
    EXPECT_EQ(formatFloat(123.456), "123.456");
    EXPECT_EQ(formatFloat(0.0001), "0.0001");
}

TEST(FormatFloat, ExponentForRoundAndTinyValues) {
    EXPECT_EQ(formatFloat(1000), "1e3");
    EXPECT_EQ(formatFloat(-1000), "-1e3");
    EXPECT_EQ(formatFloat(25000), "2.5e4");
    EXPECT_EQ(formatFloat(1e8), "1e8");
    EXPECT_EQ(formatFloat(1e-5), "1e-5");
    EXPECT_EQ(formatFloat(2.5e-7), "2.5e-7");
}

TEST(FormatFloat, RoundTripsAndSpellsNonFiniteAsToml) {
    for (double v : {0.1, 1.0 / 3.0, 6.02214076e23, 1e-300, -123456.789}) {
        EXPECT_EQ(std::stod(formatFloat(v)), v) << formatFloat(v);
    }
    EXPECT_EQ(formatFloat(std::numeric_limits<double>::infinity()), "inf");
    EXPECT_EQ(formatFloat(-std::numeric_limits<double>::infinity()), "-inf");
    EXPECT_EQ(formatFloat(std::nan("")), "nan");
}

TEST(FormatInt, DigitsExceptTheInt64Limit) {
    EXPECT_EQ(formatInt(100000000), "100000000");
    EXPECT_EQ(formatInt(-5), "-5");
    EXPECT_EQ(formatInt(std::numeric_limits<int64_t>::max()), "2^63-1");
}

TEST(QuoteString, EscapesAndTruncates) {
    EXPECT_EQ(quoteString("many"), "\"many\"");
    EXPECT_EQ(quoteString("a\"b\\c\nd\te"), "\"a\\\"b\\\\c\\nd\\te\"");
    EXPECT_EQ(quoteString(std::string("\x01", 1)), "\"\\u0001\"");
    EXPECT_EQ(quoteString("abcdefgh", 4), "\"abcd...\"");
    // A cut never leaves half a UTF-8 character: "é" is two bytes.
    EXPECT_EQ(quoteString("ab\xc3\xa9z", 3), "\"ab...\"");
}

}  // namespace
