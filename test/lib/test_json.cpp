// lib/json.h: typed reads name the culprit, Eigen round trips are exact, sizes are bounded.
#include <gtest/gtest.h>

#include "lib/json.h"
#include "../expect_error.h"

namespace gaitlab {
namespace {
using test_util::ExpectErrorNaming;

TEST(JsonRead, EachGetterNamesThePathOfAMissingOrMistypedField) {
  const Json j = Json::parse(R"({"a": 1.5, "n": 3, "s": "x", "b": true, "v": [1, 2]})");
  EXPECT_EQ(JsonNumber(j, "a", "f.json"), 1.5);
  EXPECT_EQ(JsonInt(j, "n", "f.json"), 3);
  EXPECT_EQ(JsonString(j, "s", "f.json"), "x");
  EXPECT_TRUE(JsonBool(j, "b", "f.json"));
  EXPECT_EQ(JsonNumbers(j, "v", "f.json"), (std::vector<double>{1, 2}));
  ExpectErrorNaming([&] { JsonNumber(j, "missing", "f.json"); }, {"f.json.missing is missing"});
  ExpectErrorNaming([&] { JsonNumber(j, "s", "f.json"); }, {"f.json.s must be a number"});
  ExpectErrorNaming([&] { JsonInt(j, "a", "f.json"); }, {"f.json.a must be an integer"});
  ExpectErrorNaming([&] { JsonInt(j, "n", "f.json", 0, 2); }, {"f.json.n must be an integer in [0, 2]"});
  ExpectErrorNaming([&] { JsonBool(j, "n", "f.json"); }, {"f.json.n must be true or false"});
  ExpectErrorNaming([&] { JsonNumbers(j, "s", "f.json"); }, {"f.json.s must be a list"});
  ExpectErrorNaming([&] { JsonField(Json::array(), "k", "f.json.list"); }, {"f.json.list must be an object"});
}

TEST(JsonRead, IntegersOutsideTheIntRangeAreRefusedNotWrapped) {
  const Json j = Json::parse(R"({"big": 3000000000, "neg": -1, "huge": 18446744073709551615})");
  ExpectErrorNaming([&] { JsonInt(j, "big", "w"); }, {"w.big must be an integer in"});
  ExpectErrorNaming([&] { JsonInt(j, "huge", "w"); }, {"w.huge must be an integer in"});
  ExpectErrorNaming([&] { JsonInt(j, "neg", "w", 0); }, {"w.neg must be an integer in [0,"});
}

TEST(JsonRead, ListsLongerThanTheirBoundAreRefused) {
  const Json j = {{"v", std::vector<double>(11, 1.0)}};
  EXPECT_EQ(JsonNumbers(j, "v", "w", 11).size(), 11u);
  ExpectErrorNaming([&] { JsonNumbers(j, "v", "w", 10); }, {"w.v has 11 elements, at most 10"});
}

TEST(JsonEigen, VectorsAndMatricesRoundTripBitExactly) {
  Eigen::VectorXd v(3);
  v << 0.1, -1e-300, 6.02214076e23;
  Eigen::MatrixXd m(2, 3);
  m << 1.0 / 3, 2, 3, 4, 5, 1e308;
  const Json jv = Json::parse(ToJson(v).dump()), jm = Json::parse(ToJson(m).dump());
  EXPECT_EQ(JsonToVector(jv, "v"), v);
  EXPECT_EQ(JsonToMatrix(jm, "m"), m);
  ExpectErrorNaming([] { JsonToMatrix(Json::parse("[[1, 2], [3]]"), "m"); }, {"m has rows of different lengths"});
  ExpectErrorNaming([] { JsonToMatrix(Json::parse("[[1, 2], 3]"), "m"); }, {"m[1] must be a list of numbers"});
}

}  // namespace
}  // namespace gaitlab
