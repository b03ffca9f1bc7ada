// Robot profiles: parsing, errors naming the file and field, limits and home pose applied to a
// loaded model, and the JSON round trip.
#include "plant/robot_profile.h"

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include <map>

#include "test/expect_error.h"

namespace gaitlab {
namespace {

using test_util::ExpectErrorNaming;

const std::string kRobots = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/";
const std::string kSolo = kRobots + "solo12/solo12.urdf";

RobotModel LoadWith(const std::string& urdf, const RobotProfile& p) {
  RobotModel m = LoadUrdf(urdf, ProfileModelOptions(p));
  ApplyProfile(p, &m);
  return m;
}

const BodySpec& Joint(const RobotModel& m, const std::string& name) {
  for (int bi : m.JointBodies())
    if (m.bodies[bi].joint == name) return m.bodies[bi];
  ADD_FAILURE() << "no joint " << name;
  return m.bodies[0];
}

TEST(RobotProfile, ReadsEveryFieldAsWritten) {
  const RobotProfile p = ParseProfile(
      "feet: [B, A]\n"
      "foot_radius: 0.015\n"
      "limits:\n"
      "  source: a datasheet\n"
      "  joints:\n"
      "    - {match: '*', effort: 2.5, velocity: 30}\n"
      "    - {match: '*_HAA', lower: -1, upper: 1.5}\n"
      "home: {FL_KFE: -1.25}\n"
      "overrides: {sim.step: 1.0e-4, trot.ramp: 0.5, sim.integrator: rk3}\n",
      "p.yaml");
  EXPECT_EQ(p.source, "p.yaml");
  EXPECT_EQ(p.feet, (std::vector<std::string>{"B", "A"}));
  EXPECT_EQ(p.foot_radius, 0.015);
  EXPECT_EQ(p.limits_source, "a datasheet");
  ASSERT_EQ(p.limits.size(), 2u);
  EXPECT_EQ(p.limits[0].match, "*");
  EXPECT_EQ(p.limits[0].effort, 2.5);
  EXPECT_EQ(p.limits[0].velocity, 30.0);
  EXPECT_FALSE(p.limits[0].lower.has_value());
  EXPECT_EQ(p.limits[1].lower, -1.0);
  EXPECT_EQ(p.limits[1].upper, 1.5);
  EXPECT_FALSE(p.limits[1].effort.has_value());
  ASSERT_EQ(p.home.size(), 1u);
  EXPECT_EQ(p.home[0].first, "FL_KFE");
  EXPECT_EQ(p.home[0].second, -1.25);
  ASSERT_EQ(p.overrides.size(), 3u);
  std::map<std::string, std::string> overrides(p.overrides.begin(), p.overrides.end());
  EXPECT_EQ(std::strtod(overrides["sim.step"].c_str(), nullptr), 1.0e-4);  // the same double back
  EXPECT_EQ(std::strtod(overrides["trot.ramp"].c_str(), nullptr), 0.5);
  EXPECT_EQ(overrides["sim.integrator"], "rk3");
}

TEST(RobotProfile, AnEmptyOrCommentOnlyFileChangesNothing) {
  for (const std::string text : {"", "# only a comment\n", "{}"}) {
    const RobotProfile p = ParseProfile(text, "empty.yaml");
    EXPECT_EQ(p, RobotProfile{}) << "'" << text << "'";
    RobotModel plain = LoadUrdf(kRobots + "hyq/hyq.urdf");
    RobotModel patched = plain;
    EXPECT_TRUE(ApplyProfile(p, &patched).empty());
    EXPECT_EQ(patched.home_pose, plain.home_pose);
  }
}

TEST(RobotProfile, EachBadFieldIsOneErrorNamingTheFileAndField) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"fet: [A]\n", {"bad.yaml", "fet", "not a profile field"}},
      {"feet: A\n", {"bad.yaml", "feet", "list"}},
      {"feet: [A, A]\n", {"bad.yaml", "feet[1]", "repeats"}},
      {"feet: [3]\n", {"bad.yaml", "feet[0]", "string"}},
      {"foot_radius: -0.1\n", {"bad.yaml", "foot_radius", "> 0"}},
      {"limits: {joints: [{match: '*', effort: 1}]}\n", {"bad.yaml", "limits.source", "required"}},
      {"limits: {source: s, joints: [{match: '*', effort: 1}, {match: x, effort: -2}]}\n",
       {"bad.yaml", "limits.joints[1].effort", "> 0"}},
      {"limits: {source: s, joints: [{match: '*', lower: 1, upper: 0}]}\n", {"bad.yaml", "limits.joints[0]", "lower < upper"}},
      {"limits: {source: s, joints: [{effort: 1}]}\n", {"bad.yaml", "limits.joints[0]", "match"}},
      {"limits: {source: s, joints: [{match: '*', torque: 1}]}\n", {"bad.yaml", "limits.joints[0].torque"}},
      {"limits: {source: s, joints: [{match: '*'}]}\n", {"bad.yaml", "limits.joints[0]", "sets none"}},
      {"limits: {source: s, joints: [{match: '*', velocity: 1e300}]}\n", {"bad.yaml", "limits.joints[0].velocity"}},
      {"home: {FL_KFE: bent}\n", {"bad.yaml", "home.FL_KFE", "number"}},
      {"overrides: {step: 1}\n", {"bad.yaml", "overrides.step", "group.field"}},
      {"overrides: {sim.step: {a: 1}}\n", {"bad.yaml", "overrides.sim.step"}},
      {"[1, 2]\n", {"bad.yaml", "map"}},
      {"feet: [A\n", {"bad.yaml"}},
  };
  for (const auto& c : cases) {  // not a structured binding: the lambda captures the text
    const std::string& text = c.first;
    SCOPED_TRACE(text);
    ExpectErrorNaming([&] { ParseProfile(text, "bad.yaml"); }, c.second, true);
  }
  ExpectErrorNaming([&] { ParseProfile(std::string(kMaxProfileBytes + 1, '#'), "big.yaml"); }, {"big.yaml", "1 MiB"});
  ExpectErrorNaming([&] { LoadProfile("/nonexistent/profile.yaml"); }, {"/nonexistent/profile.yaml"});
}

TEST(RobotProfile, NamesTheFeetAndReplacesTheLimitsEntryByEntry) {
  const RobotProfile p = ParseProfile(
      "feet: [FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT]\nfoot_radius: 0.015\n"
      "limits:\n  source: test\n  joints:\n"
      "    - {match: '*', effort: 2, velocity: 40, lower: -3, upper: 3}\n"
      "    - {match: '*_HAA', effort: 3}\n"
      "    - {match: FL_KFE, upper: 2.5}\n",
      "p.yaml");
  RobotModel m = LoadUrdf(kSolo, ProfileModelOptions(p));
  const RobotModel before = m;
  const std::vector<ProfileChange> changes = ApplyProfile(p, &m);
  ASSERT_EQ(m.feet.size(), 4u);
  for (const FootSpec& f : m.feet) EXPECT_EQ(f.radius, 0.015);  // Solo12's feet have no sphere
  EXPECT_EQ(m.feet[2].link, "HL_FOOT");
  int n = 0;
  for (int bi : m.JointBodies()) {
    const BodySpec& b = m.bodies[bi];
    const bool haa = b.joint.size() > 4 && b.joint.compare(b.joint.size() - 4, 4, "_HAA") == 0;
    EXPECT_EQ(b.effort, haa ? 3.0 : 2.0) << b.joint;  // the later entry wins field by field
    EXPECT_EQ(b.velocity, 40.0) << b.joint;
    EXPECT_EQ(b.lower, -3.0) << b.joint;
    EXPECT_EQ(b.upper, b.joint == "FL_KFE" ? 2.5 : 3.0) << b.joint;
    ++n;
  }
  EXPECT_EQ(n, 12);
  // Every field of the 12 joints moved off the URDF's ±10 rad / 1000 Nm / 1000 rad/s; home stays 0.
  EXPECT_EQ(changes.size(), 12u * 4u);
  for (const ProfileChange& c : changes) {
    EXPECT_NE(c.field, "home");
    EXPECT_EQ(std::abs(c.before), c.field == "lower" || c.field == "upper" ? 10.0 : 1000.0) << c.joint << " " << c.field;
  }
  EXPECT_EQ(m.home_pose, before.home_pose);
}

TEST(RobotProfile, SetsTheHomePoseAndClampsItIntoNarrowedLimits) {
  const RobotProfile p = ParseProfile(
      "feet: [FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT]\n"
      "limits: {source: t, joints: [{match: 'H?_KFE', lower: 0.5, upper: 2}]}\n"
      "home: {FL_KFE: -0.75}\n",
      "h.yaml");
  const RobotModel m = LoadWith(kSolo, p);
  const std::vector<int> jb = m.JointBodies();
  for (size_t k = 0; k < jb.size(); ++k) {
    const std::string& name = m.bodies[jb[k]].joint;
    const double expected = name == "FL_KFE" ? -0.75 : (name == "HL_KFE" || name == "HR_KFE") ? 0.5 : 0.0;
    EXPECT_EQ(m.home_pose[k], expected) << name;
  }
}

TEST(RobotProfile, RefusesEntriesThatDoNotFitTheRobot) {
  const std::string feet = "feet: [FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT]\n";
  auto apply = [&](const std::string& text) { LoadWith(kSolo, ParseProfile(feet + text, "r.yaml")); };
  ExpectErrorNaming([&] { apply("limits: {source: t, joints: [{match: '*', effort: 1}, {match: 'FL_HIP*', effort: 2}]}\n"); },
                    {"r.yaml", "limits.joints[1]", "FL_HIP*", "no moving joint"}, true);
  ExpectErrorNaming([&] { apply("home: {FL_KNEE: 0.1}\n"); }, {"r.yaml", "home.FL_KNEE", "no moving joint"}, true);
  ExpectErrorNaming([&] { apply("home: {FL_KFE: 11}\n"); }, {"r.yaml", "home.FL_KFE", "outside"}, true);
  ExpectErrorNaming([&] { apply("limits: {source: t, joints: [{match: FL_KFE, lower: 20}]}\n"); },
                    {"r.yaml", "FL_KFE", "lower", "upper"}, true);
  ExpectErrorNaming([&] { LoadWith(kSolo, ParseProfile("feet: [FL_FOOT, FL_TOE]\n", "f.yaml")); }, {"FL_TOE"});
}

TEST(RobotProfile, CommandLineFeetWinOverTheProfile) {
  const RobotProfile p = ParseProfile("feet: [FL_FOOT, FR_FOOT]\nfoot_radius: 0.01\n", "p.yaml");
  ModelOptions cli;
  cli.foot_links = {"HL_FOOT"};
  const ModelOptions o = ProfileModelOptions(p, cli);
  EXPECT_EQ(o.foot_links, cli.foot_links);
  EXPECT_EQ(o.foot_radius, 0.01);
  EXPECT_EQ(ProfileModelOptions(p).foot_links, p.feet);
}

TEST(RobotProfile, JsonRoundTripIsExact) {
  const RobotProfile p = ParseProfile(
      "feet: [a, b]\nfoot_radius: 0.0123456789012345\n"
      "limits: {source: 'x: y', joints: [{match: '[ab]*', lower: -0.1, effort: 0.30000000000000004}]}\n"
      "home: {j1: 1e-17, j2: -2}\noverrides: {sim.step: 2.5e-4, learn.rollouts: 8}\n",
      "rt.yaml");
  EXPECT_EQ(ParseProfile(ProfileToJson(p).dump(), "rt.yaml"), p);
  EXPECT_EQ(ParseProfile(ProfileToJson(p).dump(2), "rt.yaml"), p);
  for (const std::string robot : {"solo12", "anymal_b", "hyq"}) {
    const RobotProfile shipped = LoadProfile(kRobots + robot + "/profile.yaml");
    EXPECT_EQ(ParseProfile(ProfileToJson(shipped).dump(), shipped.source), shipped) << robot;
  }
}

TEST(RobotProfile, ShippedSolo12LimitsAreThePublishedActuatorFigures) {
  const RobotProfile p = LoadProfile(kRobots + "solo12/profile.yaml");
  EXPECT_NE(p.limits_source.find("Grimminger"), std::string::npos);
  const RobotModel m = LoadWith(kSolo, p);
  ASSERT_EQ(m.feet.size(), 4u);
  const double peak = 0.025 * 12 * 9;  // k_t (Nm/A) x current (A) x gear ratio
  for (int bi : m.JointBodies()) {
    EXPECT_NEAR(m.bodies[bi].effort, peak, 1e-12) << m.bodies[bi].joint;
    EXPECT_LT(m.bodies[bi].upper, 3 * 3.14159265358979);  // no longer the ±10 rad placeholder
  }
}

TEST(RobotProfile, ShippedHyqAndAnymalProfilesLeaveTheirModelsUnchanged) {
  for (const std::string robot : {"hyq", "anymal_b"}) {
    const std::string urdf = kRobots + robot + "/" + robot + ".urdf";
    const RobotProfile p = LoadProfile(kRobots + robot + "/profile.yaml");
    const RobotModel plain = LoadUrdf(urdf);
    RobotModel patched = LoadUrdf(urdf, ProfileModelOptions(p));
    EXPECT_TRUE(ApplyProfile(p, &patched).empty()) << robot;
    EXPECT_EQ(patched.home_pose, plain.home_pose);
    ASSERT_EQ(patched.feet.size(), plain.feet.size());
    for (size_t i = 0; i < plain.feet.size(); ++i) EXPECT_EQ(patched.feet[i].radius, plain.feet[i].radius);
    for (int bi : plain.JointBodies()) {
      EXPECT_EQ(Joint(patched, plain.bodies[bi].joint).effort, plain.bodies[bi].effort);
      EXPECT_EQ(Joint(patched, plain.bodies[bi].joint).lower, plain.bodies[bi].lower);
    }
  }
}

}  // namespace
}  // namespace gaitlab
