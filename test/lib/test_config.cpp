// Parameter groups: JSON and YAML files into the bound groups, `--set group.field=value`
// overrides, every kind of bad value an error naming `group.field` (with IsValid's reason), and
// the ToJson / FromJson round trip.
#include "lib/config.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/expect_error.h"

namespace gaitlab {
namespace {

// A group with one field of every supported kind, written the way the project's groups are.
struct DemoParams {
  double gain = 1.5;                      ///< must be > 0
  int count = 3;                          ///< in [1, 100]
  bool enabled = true;
  std::string mode = "fast";              ///< fast | slow
  std::vector<double> weights{1.0, 2.0};  ///< each >= 0
  template <class V>
  void VisitFields(V& v) {
    v("gain", gain, "gain, > 0");
    v("count", count, "count in [1, 100]");
    v("enabled", enabled, "switch");
    v("mode", mode, "fast|slow");
    v("weights", weights, "non-negative weights");
  }
  bool IsValid(std::string* why) const {
    auto fail = [&](const std::string& w) {
      if (why) *why = w;
      return false;
    };
    if (!(gain > 0)) return fail("demo.gain must be > 0");
    if (count < 1 || count > 100) return fail("demo.count must be in [1, 100]");
    if (mode != "fast" && mode != "slow") return fail("demo.mode must be fast or slow");
    for (double w : weights)
      if (!(w >= 0)) return fail("demo.weights must be >= 0");
    return true;
  }
};

// A second group, with an integer field that IsValid does not bound.
struct OtherParams {
  double offset = 0.0;
  int seed = 7;
  template <class V>
  void VisitFields(V& v) {
    v("offset", offset, "m, any finite value");
    v("seed", seed, "any integer");
  }
  bool IsValid(std::string*) const { return true; }
};

struct Fixture {
  DemoParams demo;
  OtherParams other;
  ConfigSet set;
  Fixture() {
    set.Bind("demo", &demo);
    set.Bind("other", &other);
  }
};

std::string TempFile(const std::string& name, const std::string& contents) {
  const std::string path = ::testing::TempDir() + "/gaitlab_config_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream out(path);
  out << contents;
  return path;
}

using test_util::ExpectErrorNaming;

// ---------------------------------------------------------------------------------------------
TEST(Config, JsonFileLoadsIntoTheGroups) {
  Fixture fx;
  const std::string path = TempFile("a.json", R"({
    "demo": {"gain": 2.25, "count": 9, "enabled": false, "mode": "slow", "weights": [0.5, 0, 3]},
    "other": {"offset": -0.125}
  })");
  fx.set.LoadFile(path);
  EXPECT_EQ(fx.demo.gain, 2.25);
  EXPECT_EQ(fx.demo.count, 9);
  EXPECT_FALSE(fx.demo.enabled);
  EXPECT_EQ(fx.demo.mode, "slow");
  EXPECT_EQ(fx.demo.weights, (std::vector<double>{0.5, 0, 3}));
  EXPECT_EQ(fx.other.offset, -0.125);
  EXPECT_EQ(fx.other.seed, 7);  // untouched fields keep their defaults
  std::remove(path.c_str());
}

TEST(Config, YamlFileLoadsIntoTheGroups) {
  Fixture fx;
  const std::string path = TempFile("a.yaml",
                                    "demo:\n"
                                    "  gain: 2e-3\n"
                                    "  count: 12\n"
                                    "  enabled: false\n"
                                    "  mode: slow\n"
                                    "  weights: [1, 2.5, 0]\n"
                                    "other:\n"
                                    "  offset: 4     # an integer where a double is wanted\n"
                                    "  seed: -3\n");
  fx.set.LoadFile(path);
  EXPECT_EQ(fx.demo.gain, 2e-3);
  EXPECT_EQ(fx.demo.count, 12);
  EXPECT_FALSE(fx.demo.enabled);
  EXPECT_EQ(fx.demo.mode, "slow");
  EXPECT_EQ(fx.demo.weights, (std::vector<double>{1, 2.5, 0}));
  EXPECT_EQ(fx.other.offset, 4.0);
  EXPECT_EQ(fx.other.seed, -3);
  std::remove(path.c_str());
}

TEST(Config, YmlExtensionAndBlockListsAreYamlToo) {
  Fixture fx;
  const std::string path = TempFile("b.yml", "demo:\n  weights:\n    - 4\n    - 5\n");
  fx.set.LoadFile(path);
  EXPECT_EQ(fx.demo.weights, (std::vector<double>{4, 5}));
  std::remove(path.c_str());
}

TEST(Config, QuotedYamlScalarStaysAString) {
  Fixture fx;
  const std::string path = TempFile("c.yaml", "demo:\n  gain: \"2\"\n");
  ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"demo.gain", "number"});
  std::remove(path.c_str());
}

TEST(Config, SetOverridesOneFieldOfEveryKind) {
  Fixture fx;
  fx.set.ApplySet("demo.gain=2e6");
  fx.set.ApplySet("demo.count=42");
  fx.set.ApplySet("demo.enabled=false");
  fx.set.ApplySet("demo.mode=slow");
  fx.set.ApplySet("demo.weights=0.5,1.5,2");
  fx.set.ApplySet("other.offset=-0.001");
  EXPECT_EQ(fx.demo.gain, 2e6);
  EXPECT_EQ(fx.demo.count, 42);
  EXPECT_FALSE(fx.demo.enabled);
  EXPECT_EQ(fx.demo.mode, "slow");
  EXPECT_EQ(fx.demo.weights, (std::vector<double>{0.5, 1.5, 2}));
  EXPECT_EQ(fx.other.offset, -0.001);
  fx.set.ApplySet("demo.enabled=true");
  EXPECT_TRUE(fx.demo.enabled);
}

TEST(Config, SetAppliedAfterTheFileWins) {
  Fixture fx;
  const std::string path = TempFile("d.json", R"({"demo": {"gain": 3.0, "count": 5}})");
  fx.set.LoadFile(path);
  fx.set.ApplySet("demo.gain=4.5");
  EXPECT_EQ(fx.demo.gain, 4.5);
  EXPECT_EQ(fx.demo.count, 5);
  std::remove(path.c_str());
}

// ---- unknown names ----
TEST(Config, UnknownGroupInAFileIsAnErrorNamingTheGroupAndTheFile) {
  Fixture fx;
  const std::string path = TempFile("e.json", R"({"demo": {"gain": 2}, "contcat": {"stiffness": 1}})");
  ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"contcat", path});
  std::remove(path.c_str());
}

TEST(Config, UnknownFieldInAFileIsAnErrorNamingGroupDotField) {
  Fixture fx;
  const std::string path = TempFile("f.yaml", "demo:\n  gian: 2\n");
  ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"demo.gian"});
  std::remove(path.c_str());
}

TEST(Config, UnknownGroupOrFieldInSetIsAnErrorNamingIt) {
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.ApplySet("demoo.gain=1"); }, {"demoo"});
  ExpectErrorNaming([&] { fx.set.ApplySet("demo.gian=1"); }, {"demo.gian"});
}

TEST(Config, SetWithoutDotOrEqualsIsAnError) {
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.ApplySet("demo.gain"); }, {"demo.gain"});
  ExpectErrorNaming([&] { fx.set.ApplySet("gain=2"); }, {"gain=2"});
  ExpectErrorNaming([&] { fx.set.ApplySet(""); }, {"group.field=value"});
}

// ---- wrong types ----
TEST(Config, WrongTypesInJsonAreErrorsNamingGroupDotField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"gain": "fast"})", "demo.gain"},   {R"({"gain": true})", "demo.gain"},
      {R"({"count": 2.5})", "demo.count"},    {R"({"count": "3"})", "demo.count"},
      {R"({"enabled": 1})", "demo.enabled"},  {R"({"enabled": "true"})", "demo.enabled"},
      {R"({"mode": 3})", "demo.mode"},        {R"({"weights": 1})", "demo.weights"},
      {R"({"weights": [1, "x"]})", "demo.weights"}, {R"({"gain": null})", "demo.gain"},
      {R"({"gain": [1]})", "demo.gain"}};
  for (const auto& [text, field] : cases) {
    SCOPED_TRACE(text);
    DemoParams p;
    ExpectErrorNaming([&] { FromJson(Json::parse(text), "demo", &p); }, {field});
  }
}

TEST(Config, GroupThatIsNotAnObjectIsAnErrorNamingIt) {
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.Load(Json::parse(R"({"demo": 3})"), "inline"); }, {"demo"});
  ExpectErrorNaming([&] { fx.set.Load(Json::parse(R"([1, 2])"), "inline"); }, {"inline"});
}

TEST(Config, WrongTypesInSetAreErrorsNamingGroupDotField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"demo.gain=abc", "demo.gain"},      {"demo.gain=", "demo.gain"},          {"demo.gain=2x", "demo.gain"},
      {"demo.gain=2 ", "demo.gain"},       {"demo.count=2.5", "demo.count"},     {"demo.count=ten", "demo.count"},
      {"demo.count=", "demo.count"},       {"demo.enabled=maybe", "demo.enabled"}, {"demo.enabled=", "demo.enabled"},
      {"demo.weights=1,,2", "demo.weights"}, {"demo.weights=1;2", "demo.weights"}};
  for (const auto& [assignment, field] : cases) {
    SCOPED_TRACE(assignment);
    Fixture fx;
    ExpectErrorNaming([&] { fx.set.ApplySet(assignment); }, {field});
  }
}

// ---- NaN / inf ----
TEST(Config, NonFiniteValuesInSetAreErrorsNamingGroupDotField) {
  for (const std::string v : {"nan", "NaN", "inf", "-inf", "infinity", "1e999", "-1e999"}) {
    SCOPED_TRACE(v);
    Fixture fx;
    ExpectErrorNaming([&] { fx.set.ApplySet("other.offset=" + v); }, {"other.offset"});
    ExpectErrorNaming([&] { fx.set.ApplySet("demo.weights=1," + v); }, {"demo.weights"});
    EXPECT_EQ(fx.other.offset, 0.0);
  }
}

TEST(Config, NonFiniteValuesInJsonAreErrorsNamingGroupDotField) {
  for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    OtherParams p;
    Json j;
    j["offset"] = v;
    ExpectErrorNaming([&] { FromJson(j, "other", &p); }, {"other.offset"});
    DemoParams d;
    Json w;
    w["weights"] = Json::array({1.0, v});
    ExpectErrorNaming([&] { FromJson(w, "demo", &d); }, {"demo.weights"});
  }
}

TEST(Config, NonFiniteValuesInYamlAreErrorsNamingGroupDotField) {
  for (const std::string v : {"nan", ".nan", ".inf", "-.inf", "inf", "1e999"}) {
    SCOPED_TRACE(v);
    Fixture fx;
    const std::string path = TempFile("nan.yaml", "other:\n  offset: " + v + "\n");
    ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"other.offset"});
    std::remove(path.c_str());
  }
}

// ---- out of range: the reason from IsValid ----
TEST(Config, OutOfRangeValueInSetIsAnErrorWithTheFieldAndIsValidsReason) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"demo.gain=-2", {"demo.gain", "must be > 0"}},
      {"demo.gain=0", {"demo.gain", "must be > 0"}},
      {"demo.count=101", {"demo.count", "must be in [1, 100]"}},
      {"demo.count=0", {"demo.count", "must be in [1, 100]"}},
      {"demo.mode=medium", {"demo.mode", "must be fast or slow"}},
      {"demo.weights=1,-1", {"demo.weights", "must be >= 0"}}};
  for (const auto& [assignment, words] : cases) {
    SCOPED_TRACE(assignment);
    Fixture fx;  // a fresh, valid group each time
    ExpectErrorNaming([&] { fx.set.ApplySet(assignment); }, words);
  }
}

// A rejected value must not stay behind in the group: otherwise the group is left invalid, and
// the next, perfectly good --set is reported with the previous field's reason.
TEST(Config, RejectedSetLeavesTheGroupAsItWas) {
  Fixture fx;
  EXPECT_THROW(fx.set.ApplySet("demo.gain=-2"), Error);
  EXPECT_EQ(fx.demo.gain, 1.5);
  std::string why;
  EXPECT_TRUE(fx.demo.IsValid(&why)) << why;
  EXPECT_NO_THROW(fx.set.ApplySet("demo.count=5"));
}

TEST(Config, RejectedFileLeavesTheGroupAsItWas) {
  DemoParams p;
  EXPECT_THROW(FromJson(Json::parse(R"({"gain": 4.0, "count": 500})"), "demo", &p), Error);
  EXPECT_EQ(p.gain, 1.5);
  EXPECT_EQ(p.count, 3);
}

TEST(Config, OutOfRangeValueInAFileIsAnErrorWithTheFieldAndIsValidsReason) {
  Fixture fx;
  const std::string path = TempFile("g.json", R"({"demo": {"count": 0}})");
  ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"demo", "demo.count must be in [1, 100]"});
  std::remove(path.c_str());
}

TEST(Config, IntegerBeyondTheRangeOfIntIsAnErrorNotAWrappedValue) {
  // OtherParams::seed is an int that IsValid leaves unbounded: 2^32 + 5 must not become 5.
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.ApplySet("other.seed=4294967301"); }, {"other.seed"});
  EXPECT_EQ(fx.other.seed, 7);
  ExpectErrorNaming([&] { fx.set.ApplySet("other.seed=99999999999999999999"); }, {"other.seed"});
  OtherParams p;
  ExpectErrorNaming([&] { FromJson(Json::parse(R"({"seed": 4294967301})"), "other", &p); }, {"other.seed"});
  EXPECT_EQ(p.seed, 7);
}

// ---- files that cannot be read ----
TEST(Config, MissingOrMalformedFilesAreErrorsNamingTheFile) {
  Fixture fx;
  const std::string missing = ::testing::TempDir() + "/gaitlab_config_missing_" + std::to_string(::getpid()) + ".json";
  ExpectErrorNaming([&] { fx.set.LoadFile(missing); }, {missing});
  const std::string bad_json = TempFile("bad.json", R"({"demo": {"gain": 2,}})");
  ExpectErrorNaming([&] { fx.set.LoadFile(bad_json); }, {bad_json});
  const std::string bad_yaml = TempFile("bad.yaml", "demo:\n  gain: [1, 2\n");
  ExpectErrorNaming([&] { fx.set.LoadFile(bad_yaml); }, {bad_yaml});
  const std::string not_groups = TempFile("list.json", "[1, 2, 3]");
  ExpectErrorNaming([&] { fx.set.LoadFile(not_groups); }, {not_groups});
  std::remove(bad_json.c_str());
  std::remove(bad_yaml.c_str());
  std::remove(not_groups.c_str());
}

// ---- round trips ----
TEST(Config, ToJsonThenFromJsonGivesTheSameValuesBack) {
  DemoParams a;
  a.gain = 1.0 / 3.0;
  a.count = 77;
  a.enabled = false;
  a.mode = "slow";
  a.weights = {0.1, 1e-300, 12345.678901234567};
  const Json j = ToJson(a);
  EXPECT_EQ(j.size(), 5u);  // every field, defaults included
  DemoParams b;
  FromJson(j, "demo", &b);
  EXPECT_EQ(b.gain, a.gain);
  EXPECT_EQ(b.count, a.count);
  EXPECT_EQ(b.enabled, a.enabled);
  EXPECT_EQ(b.mode, a.mode);
  EXPECT_EQ(b.weights, a.weights);
  // ... also through the text form, bit for bit.
  DemoParams c;
  FromJson(Json::parse(j.dump()), "demo", &c);
  EXPECT_EQ(c.gain, a.gain);
  EXPECT_EQ(c.weights, a.weights);
}

TEST(Config, ConfigSetToJsonSavedAndLoadedGivesTheSameValuesBack) {
  Fixture a;
  a.set.ApplySet("demo.gain=0.7");
  a.set.ApplySet("demo.weights=3,4");
  a.set.ApplySet("other.seed=-12");
  const Json j = a.set.ToJson();
  EXPECT_TRUE(j.contains("demo"));
  EXPECT_TRUE(j.contains("other"));
  const std::string path = TempFile("round.json", j.dump(2));
  Fixture b;
  b.set.LoadFile(path);
  EXPECT_EQ(b.set.ToJson(), j);
  EXPECT_EQ(b.demo.gain, 0.7);
  EXPECT_EQ(b.demo.weights, (std::vector<double>{3, 4}));
  EXPECT_EQ(b.other.seed, -12);
  std::remove(path.c_str());
}

TEST(Config, DescribeListsEveryFieldWithItsDefaultAndDoc) {
  Fixture fx;
  const std::vector<std::string> lines = fx.set.Describe();
  EXPECT_EQ(lines.size(), 7u);
  bool found_gain = false;
  for (const auto& l : lines) found_gain |= l.rfind("demo.gain = 1.5", 0) == 0 && l.find("gain, > 0") != std::string::npos;
  EXPECT_TRUE(found_gain);
}

TEST(Config, RequireValidThrowsIsValidsReasonWithTheContext) {
  DemoParams p;
  p.gain = 0;
  ExpectErrorNaming([&] { RequireValid(p, "plant"); }, {"plant", "demo.gain must be > 0"});
  p.gain = 1;
  EXPECT_NO_THROW(RequireValid(p));
}

}  // namespace
}  // namespace gaitlab

namespace gaitlab {
namespace {

TEST(ConfigBounds, YamlAliasBombIsAnErrorNamingTheFileNotAnOutOfMemory) {
  // Nine levels of nine aliases: ~480 bytes that expand to 9^9 (387 million) nodes.
  std::string yaml = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string p = "*a" + std::to_string(i - 1);
    yaml += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + p + ", " + p + ", " + p + ", " + p + ", " +
            p + ", " + p + ", " + p + ", " + p + ", " + p + "]\n";
  }
  const std::string path = TempFile("bomb.yaml", yaml);
  ExpectErrorNaming([&] { ReadConfigFile(path); }, {path, "alias"}, true);
  std::remove(path.c_str());
}

TEST(ConfigBounds, YamlWithAliasesBelowTheBoundExpandsThemAsCopies) {
  const Json j = ParseConfigText("a: &x {k: 1}\nb: *x\n", "alias.yaml", true);
  EXPECT_EQ(j.at("b").at("k").get<int>(), 1);
  EXPECT_EQ(j.at("a"), j.at("b"));
}

TEST(ConfigBounds, NestingDeeperThanTheBoundIsAnErrorInJsonAndYaml) {
  const int deep = kMaxConfigDepth + 10;
  const std::string json = std::string(deep, '[') + std::string(deep, ']');
  ExpectErrorNaming([&] { ParseConfigText(json, "deep.json", false); }, {"deep.json", "nests deeper"}, true);
  ExpectErrorNaming([&] { ParseConfigText(json, "deep.yaml", true); }, {"deep.yaml", "nests deeper"}, true);
  // ... and a depth within the bound is read.
  const std::string ok = std::string(kMaxConfigDepth - 2, '[') + std::string(kMaxConfigDepth - 2, ']');
  EXPECT_NO_THROW(ParseConfigText(ok, "ok.json", false));
  EXPECT_NO_THROW(ParseConfigText(ok, "ok.yaml", true));
}

TEST(ConfigBounds, AnEndlessConfigFileIsAnErrorNamingIt) {
  ExpectErrorNaming([] { ReadConfigFile("/dev/zero"); }, {"config file '/dev/zero'"}, true);
}

TEST(ConfigBounds, YamlIntegerTooLongForLongIsNotClampedToLongMax) {
  // strtol clamps 99999999999999999999 to LONG_MAX; it must stay the number it is (a double).
  const Json j = ParseConfigText("x: 99999999999999999999\n", "big.yaml", true);
  ASSERT_TRUE(j.at("x").is_number_float());
  EXPECT_EQ(j.at("x").get<double>(), 1e20);
  Fixture fx;
  const std::string path = TempFile("bigint.yaml", "other:\n  seed: 99999999999999999999\n");
  ExpectErrorNaming([&] { fx.set.LoadFile(path); }, {"other.seed", "integer"}, true);
  std::remove(path.c_str());
}

TEST(ConfigBounds, SetIntegerBeyondLongIsAnErrorNamingTheField) {
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.ApplySet("other.seed=99999999999999999999"); }, {"other.seed", "range"}, true);
  ExpectErrorNaming([&] { fx.set.ApplySet("other.seed=1e300"); }, {"other.seed", "integer"}, true);
  ExpectErrorNaming([&] { fx.set.ApplySet("demo.gain=1e999"); }, {"demo.gain", "range"}, true);
  EXPECT_EQ(fx.other.seed, 7);
}

TEST(ConfigBounds, SetListWithATrailingCommaIsAnErrorNamingTheField) {
  Fixture fx;
  ExpectErrorNaming([&] { fx.set.ApplySet("demo.weights=1,2,"); }, {"demo.weights", "comma"}, true);
  EXPECT_EQ(fx.demo.weights, (std::vector<double>{1.0, 2.0}));
}

TEST(ConfigBounds, ApplySetIsApplySetsOfOneAssignment) {
  Fixture one, many;
  one.set.ApplySet("demo.count=42");
  many.set.ApplySets({"demo.count=42"});
  EXPECT_EQ(one.demo.count, 42);
  EXPECT_EQ(one.set.ToJson(), many.set.ToJson());
  ExpectErrorNaming([&] { one.set.ApplySet("demo.count=0"); }, {"demo", "demo.count must be in [1, 100]"}, true);
  EXPECT_EQ(one.demo.count, 42);
}

}  // namespace
}  // namespace gaitlab
