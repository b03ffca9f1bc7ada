// Robots nobody wrote by hand: scripts/make_quadruped.py draws plausible quadrupeds (1-150 kg,
// every knee layout, naming convention, axis-sign convention, rotated joint frames, massless
// roots, fixed-joint feet, with or without a home pose) and prints what it knows about each one:
// which leg is which, its joints and foot, where the foot and knee are at the home pose, the
// total mass. Those facts come from the generator's own geometry, not from the loader, so each
// robot checks the URDF reading (urdfdom, fixed-joint lumping, rotated frames), Legs (quadrants
// from geometry, not names) and LegKinematics (roles, knee direction) against an independent
// description. The forced cases cover every option; seeds 1-100 as drawn add mixtures.
// Robots with a broken leg must be refused with one error naming that leg's foot link.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <unistd.h>

#include <gtest/gtest.h>

#include "gait/leg_kinematics.h"
#include "lib/config.h"
#include "plant/plant.h"
#include "plant/scenarios.h"

namespace gaitlab {
namespace {

struct Generated {
  std::string urdf;  ///< path of the written URDF
  Json truth;        ///< the generator's --print-params
};

// Runs the generator for `seed` with extra options ("--knees X ..."); the files go to the
// test's temporary folder.
Generated Generate(int seed, const std::string& options) {
  std::string tag = std::to_string(seed);
  for (char c : options) tag += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  // The process id keeps tests that ctest runs side by side (each in its own process, some with
  // the same seeds) from writing one another's files.
  const std::string base = testing::TempDir() + "gen_robot_" + std::to_string(::getpid()) + "_" + tag;
  const std::string cmd = "python3 " GAITLAB_SOURCE_DIR "/scripts/make_quadruped.py --seed " + std::to_string(seed) +
                          " " + options + " --out " + base + ".urdf --print-params > " + base + ".json";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(base + ".json");
  Generated g{base + ".urdf", Json::parse(in)};
  return g;
}

Eigen::Vector3d Vec(const Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

// The generator's leg with role `role` ("LF"...).
const Json& TruthLeg(const Json& truth, const std::string& role) {
  for (const Json& leg : truth.at("legs"))
    if (leg.at("role") == role) return leg;
  ADD_FAILURE() << "generator wrote no leg " << role;
  return truth.at("legs").at(0);
}

// Every fact the generator knows, checked on the loaded model and its Legs.
void ExpectMatchesTruth(const Generated& g, const ModelOptions& options = {}) {
  SCOPED_TRACE(g.urdf);
  const auto model = std::make_shared<const RobotModel>(LoadUrdf(g.urdf, options));
  const Json& truth = g.truth;
  const double L = truth.at("leg_length").get<double>();
  EXPECT_NEAR(model->TotalMass(), truth.at("total_mass").get<double>(), 1e-9 * truth.at("total_mass").get<double>());
  EXPECT_EQ(model->bodies[0].link, truth.at("root_link").get<std::string>());
  const Legs legs(*model);
  for (int i = 0; i < kNumLegs; ++i) {
    const std::string role = LegName(i);
    SCOPED_TRACE(role);
    const Json& t = TruthLeg(truth, role);
    const LegKinematics& leg = legs.leg(i);
    EXPECT_EQ(leg.FootLink(), t.at("foot").get<std::string>());
    for (int k = 0; k < 3; ++k) EXPECT_EQ(leg.JointNames()[k], t.at("joints").at(k).get<std::string>()) << k;
    const Eigen::Vector3d q_home = Vec(t.at("home"));
    EXPECT_LE((leg.HomeJoints() - q_home).norm(), 1e-12);
    // The root link's frame is the generator's trunk frame T at q = 0 (the massless root sits at
    // its origin, unrotated): the home-pose foot must be where the generator put it.
    EXPECT_LE((leg.HomeFoot() - Vec(t.at("p_foot_home"))).norm(), 1e-9 * L);
    // The knee at the home pose: the q = 0 KFE origin turned about the HFE axis by the home HFE
    // angle (home HAA is 0 here), by Rodrigues' formula rather than by Fk.
    ASSERT_EQ(q_home[0], 0.0);
    const LegGeometry& geo = leg.Geometry();
    const Eigen::Vector3d p_knee =
        geo.p_BHfe + Eigen::AngleAxisd(q_home[1], geo.axis_hfe) * (geo.p_BKfe - geo.p_BHfe);
    EXPECT_LE((p_knee - Vec(t.at("p_knee_home"))).norm(), 1e-9 * L);
    // Knee direction of the layout: the knee ahead of (forward) or behind the hip-foot line,
    // which is vertical below the HFE axis at the generator's home pose.
    const double ahead = p_knee[0] - geo.p_BHfe[0];
    EXPECT_EQ(ahead > 0 ? "forward" : "backward", t.at("knee").get<std::string>());
    // The IK bends the knee the same way: the home foot gives back the home angles, while the
    // other knee solution is a different pose.
    Eigen::Vector3d q;
    EXPECT_TRUE(leg.Ik(leg.HomeFoot(), &q).ok());
    EXPECT_LE((q - q_home).norm(), 1e-9);
    const LegKinematics flipped(*model, leg.Foot(), -geo.knee);
    flipped.Ik(leg.HomeFoot(), &q);
    EXPECT_GT(std::abs(q[2] - q_home[2]), 0.1);
  }
}

// The robot held on its home pose by the plant's joint hold (plant/scenarios.h) for 2 s: no
// divergence, no tipping, no sagging, and the feet carry the weight.
void ExpectStands(const Generated& g) {
  SCOPED_TRACE(g.urdf);
  auto model = std::make_shared<const RobotModel>(LoadUrdf(g.urdf));
  Plant plant(model, PlantParams{});
  const JointHold hold = StandOnGround(plant, 0.0);
  const double z0 = plant.BasePose().p()[2];
  const double hip_height = g.truth.at("hip_height").get<double>();
  double max_tilt = 0, max_sag = 0;
  while (plant.Time() < 2.0) {
    const StepResult r = plant.Step(hold.Torques(plant));
    ASSERT_TRUE(r.ok()) << "at t = " << plant.Time();
    const Rpy rpy = plant.BaseRpy();
    max_tilt = std::max({max_tilt, std::abs(rpy.roll), std::abs(rpy.pitch)});
    max_sag = std::max(max_sag, z0 - plant.BasePose().p()[2]);
  }
  EXPECT_LT(max_tilt, 0.05);
  EXPECT_LT(max_sag, 0.05 * hip_height);
  double normal = 0;
  for (int f = 0; f < plant.NumFeet(); ++f) normal += plant.FootContact(f).normal_force;
  EXPECT_NEAR(normal, plant.Weight(), 0.02 * plant.Weight());
  EXPECT_LT(plant.BaseVelocity()[1].norm(), 0.02 * std::sqrt(9.81 * hip_height));
}

// Each option value at least once (seeds fixed; the rest of each robot as drawn).
struct Case {
  int seed;
  const char* options;
};
const Case kCases[] = {
    {101, "--knees backward --naming anymal --axes same --frames aligned --root trunk --feet sphere --home given --hip anymal"},
    {102, "--knees forward --naming unitree --axes mirror --frames quarter --root massless --feet fixed --home zero --hip hyq"},
    {103, "--knees X --naming words --axes random --frames random --root massless --feet sphere --home given --hip anymal"},
    {104, "--knees O --naming opaque --axes mirror --frames random --root trunk --feet fixed --home zero --hip hyq"},
    {105, "--knees X --naming anymal --axes mirror --frames quarter --root trunk --feet fixed --home given --hip anymal"},
    {106, "--knees O --naming unitree --axes random --frames aligned --root massless --feet sphere --home zero --hip anymal"},
    {107, "--knees backward --naming opaque --axes random --frames quarter --root massless --feet fixed --home given --hip hyq"},
    {108, "--knees forward --naming words --axes same --frames random --root trunk --feet fixed --home zero --hip anymal"},
    {109, "--knees backward --naming unitree --axes mirror --frames random --root massless --feet fixed --home zero --hip anymal"},
    {110, "--knees X --naming opaque --axes same --frames aligned --root trunk --feet sphere --home zero --hip hyq"},
};

TEST(GeneratedRobots, EveryOptionLoadsWithTheGeneratorsLegsKneesAndMass) {
  for (const Case& c : kCases) ExpectMatchesTruth(Generate(c.seed, c.options));
}

TEST(GeneratedRobots, EveryOptionStandsOnItsHomePoseHeldByThePlant) {
  for (const Case& c : kCases) ExpectStands(Generate(c.seed, c.options));
}

TEST(GeneratedRobots, HundredDrawnRobotsLoadWithTheGeneratorsLegsKneesAndMass) {
  const std::string dir = testing::TempDir() + "gen_robots_1_100_" + std::to_string(::getpid());
  const std::string cmd = "python3 " GAITLAB_SOURCE_DIR "/scripts/make_quadruped.py --count 100 --dir " + dir;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (int seed = 1; seed <= 100; ++seed) {
    const std::string base = dir + "/quadruped_" + std::to_string(seed);
    std::ifstream in(base + ".json");
    ExpectMatchesTruth({base + ".urdf", Json::parse(in)});
  }
}

TEST(GeneratedRobots, TheGeneratorIsDeterministicForASeed) {
  const Generated a = Generate(7, ""), b = Generate(7, "--first-seed 1");  // same robot, another file name
  std::ifstream fa(a.urdf), fb(b.urdf);
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  EXPECT_NE(sa.str(), [] {
    std::ifstream f(Generate(8, "").urdf);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }());
}

// Meshes only (no <sphere>, like Solo12): no feet by default; with ModelOptions::distal_feet the
// fixed-joint foot links become the feet, flagged as guessed, on the right legs.
TEST(GeneratedRobots, FootLinksWithoutSpheresAreTheFeetOnlyWhenAskedAndFlaggedAsGuessed) {
  for (int seed : {21, 22, 23}) {
    const Generated g = Generate(seed, "--bare-feet");
    EXPECT_TRUE(LoadUrdf(g.urdf).feet.empty());
    ModelOptions opt;
    opt.distal_feet = true;
    opt.foot_radius = g.truth.at("foot_radius").get<double>();
    const RobotModel model = LoadUrdf(g.urdf, opt);
    ASSERT_EQ(model.feet.size(), 4u);
    for (const FootSpec& f : model.feet) {
      EXPECT_TRUE(f.guessed) << f.link;
      EXPECT_EQ(f.radius, opt.foot_radius);
    }
    ExpectMatchesTruth(g, opt);
  }
  // Spheres in the file: distal_feet changes nothing.
  const Generated g = Generate(24, "--feet fixed");
  ModelOptions opt;
  opt.distal_feet = true;
  const RobotModel model = LoadUrdf(g.urdf, opt);
  ASSERT_EQ(model.feet.size(), 4u);
  for (const FootSpec& f : model.feet) {
    EXPECT_FALSE(f.guessed) << f.link;
    EXPECT_EQ(f.radius, g.truth.at("foot_radius").get<double>());
  }
}

// Solo12 ships meshes only: with distal_feet its four *_FOOT links are the feet of its four legs,
// each hanging from its own HAA-HFE-KFE chain (the names tell the legs apart here: FL, FR, HL, HR).
TEST(GeneratedRobots, Solo12sFootLinksAreItsDistalFeet) {
  ModelOptions opt;
  opt.distal_feet = true;
  const RobotModel model = LoadUrdf(GAITLAB_SOURCE_DIR "/data/robots/solo12/solo12.urdf", opt);
  const Legs legs(model);
  const char* const kSolo[kNumLegs] = {"FL", "FR", "HL", "HR"};  // LF, RF, LH, RH
  for (int i = 0; i < kNumLegs; ++i) {
    EXPECT_EQ(legs.leg(i).FootLink(), std::string(kSolo[i]) + "_FOOT");
    EXPECT_EQ(legs.leg(i).JointNames()[0], std::string(kSolo[i]) + "_HAA");
    EXPECT_EQ(legs.leg(i).JointNames()[2], std::string(kSolo[i]) + "_KFE");
  }
}

// A robot without four 3-DoF HAA-HFE-KFE legs: one Error that names the broken leg's foot link
// (and, where there is one, the joint that is wrong).
TEST(GeneratedRobots, ABrokenLegIsRefusedNamingItsLink) {
  struct Broken {
    const char* defect;
    std::vector<std::string> names;  // (roles of) what the message must name
  };
  const Broken kBroken[] = {{"three_legs", {"LF", "RF", "LH"}},
                            {"two_dof", {"RH_SHANK", "RH_HAA", "RH_HFE", "2 joint"}},
                            {"ankle", {"RH_FOOT", "RH_FOOT_JOINT", "4 joint"}},
                            {"parallel_haa", {"RH_SHANK", "RH_HAA", "not perpendicular"}},
                            {"hfe_first", {"RH_SHANK", "make 'RH_HFE' the HAA", "joint 2 from the trunk"}}};
  for (const Broken& b : kBroken) {
    SCOPED_TRACE(b.defect);
    const Generated g = Generate(3, std::string("--naming anymal --feet sphere --defect ") + b.defect);
    const RobotModel model = LoadUrdf(g.urdf);
    try {
      Legs legs(model);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      for (const auto& n : b.names) EXPECT_NE(what.find(n), std::string::npos) << n << " not in: " << what;
    }
  }
}

}  // namespace
}  // namespace gaitlab
