// Speed lists (--speeds) and per-speed folders.
#include "learn/speed_list.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/expect_error.h"

namespace gaitlab {
namespace {

using test_util::ExpectErrorNaming;

TEST(ParseSpeedList, ARangeIncludesLastWhenOnTheStep) {
  // Every value is an exact binary fraction, so the expected doubles are exact.
  EXPECT_EQ(ParseSpeedList("0.5:1.5:0.25", "--speeds"), (std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5}));
  EXPECT_EQ(ParseSpeedList("0.5:1.6:0.25", "--speeds"), (std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5}));
  EXPECT_EQ(ParseSpeedList("1:1:0.5", "--speeds"), (std::vector<double>{1.0}));
}

TEST(ParseSpeedList, ARangeIsRoundedToTheNanometrePerSecond) {
  // 0.1 * 3 is 0.30000000000000004 in doubles; the list holds the double nearest 0.3.
  const std::vector<double> v = ParseSpeedList("0:0.3:0.1", "--speeds");
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[3], 0.3);
}

TEST(ParseSpeedList, ACommaListIsTakenAsWritten) {
  EXPECT_EQ(ParseSpeedList("0.4,0.9,1.3", "--speeds"), (std::vector<double>{0.4, 0.9, 1.3}));
}

TEST(ParseSpeedList, ATinyStepIsRefusedNamingTheCountInsteadOfOverflowing) {
  // (3 - 0) / 1e-9 = 3e9 steps: more than an int holds; this once gave an empty list.
  ExpectErrorNaming([] { ParseSpeedList("0:3:1e-9", "--speeds"); }, {"--speeds", "1000", "3e+09"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0:3:1e-300", "--speeds"); }, {"--speeds", "1000"}, true);
}

TEST(ParseSpeedList, AtMostAThousandSpeeds) {
  // 0:2.997:0.003 is 1000 speeds; a comma list of 1001 is one too many.
  EXPECT_EQ(ParseSpeedList("0:2.997:0.003", "--speeds").size(), 1000u);
  ExpectErrorNaming([] { ParseSpeedList("0:3:0.003", "--speeds"); }, {"--speeds", "1000"}, true);
  std::string list = "0";
  for (int i = 1; i <= kMaxSpeeds; ++i) list += "," + std::to_string(i * 0.002);
  ExpectErrorNaming([&] { ParseSpeedList(list, "--speeds"); }, {"--speeds", "1000"}, true);
}

TEST(ParseSpeedList, MalformedListsNameTheOption) {
  ExpectErrorNaming([] { ParseSpeedList("1.0:0.5:0.25", "--speeds"); }, {"--speeds", "LAST must be"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0:1", "--speeds"); }, {"--speeds", "FIRST:LAST:STEP"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0:1:0", "--speeds"); }, {"--speeds", "STEP"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0.5,fast", "--speeds"); }, {"--speeds", "'fast'"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0.5,", "--speeds"); }, {"--speeds", "not a number"}, true);
  ExpectErrorNaming([] { ParseSpeedList("1.0,0.5", "--speeds"); }, {"--speeds", "ascending"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0.5,0.5", "--speeds"); }, {"--speeds", "distinct"}, true);
  ExpectErrorNaming([] { ParseSpeedList("0.5,3.5", "--speeds"); }, {"--speeds", "outside [0, 3]"}, true);
  ExpectErrorNaming([] { ParseSpeedList("nan", "--speeds"); }, {"--speeds", "not a number"}, true);
}

TEST(SpeedDir, NamesTheFolderByTheSpeedInHundredths) {
  EXPECT_EQ(SpeedDir("out/policies", 0.5), "out/policies/speed_0.50");
  EXPECT_EQ(SpeedDir("d", 1.25), "d/speed_1.25");
  EXPECT_EQ(SpeedDir("d", 2.0), "d/speed_2.00");
}

}  // namespace
}  // namespace gaitlab
