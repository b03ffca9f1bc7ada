// URDF loader: what the model makes of the reference robots, checked against numbers taken
// from the URDF text by this file's own tiny scanner (masses summed, joint origins composed by
// hand) or worked out by hand (fixed-joint lumping with the parallel-axis theorem, HyQ leg
// kinematics in closed form); and every bad input of issue 2 §2 giving a gaitlab::Error that
// names the file and the link or joint.
#include "plant/robot_model.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/expect_error.h"

#include "lib/config.h"
#include "plant/plant.h"

namespace gaitlab {
namespace {

using SimTK::Mat33;
using SimTK::Vec3;

const std::string kHyq = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/hyq/hyq.urdf";
const std::string kRobots = std::string(GAITLAB_SOURCE_DIR) + "/data/robots/";
const std::string kHyqSimple = kRobots + "hyq/hyq_simple.urdf";
const std::string kHyqFull = kRobots + "hyq/hyq_full.urdf";
const std::string kAnymal = kRobots + "anymal_b/anymal_b.urdf";
const std::string kSolo = kRobots + "solo12/solo12.urdf";

const double kPi = 3.14159265358979323846;
double Deg(double d) { return d * kPi / 180.0; }

// ---------------------------------------------------------------------------------------------
// A tiny, independent URDF text scanner (regular expressions on the comment-free text). It is
// deliberately not urdfdom, so the loader is checked against a second reading of the file.
// ---------------------------------------------------------------------------------------------
std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return std::regex_replace(ss.str(), std::regex("<!--[\\s\\S]*?-->"), "");
}

double SumOfMasses(const std::string& xml) {
  double m = 0;
  const std::regex re("<mass\\s+value=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator(); ++it)
    m += std::stod((*it)[1]);
  return m;
}

struct TextJoint {
  std::string name, type, block;
};

std::vector<TextJoint> JointsOf(const std::string& xml) {
  std::vector<TextJoint> out;
  const std::regex re("<joint\\s([^>]*)>([\\s\\S]*?)</joint>");
  const std::regex name_re("name=\"([^\"]+)\""), type_re("type=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[1];
    std::smatch n, t;
    if (!std::regex_search(attrs, n, name_re) || !std::regex_search(attrs, t, type_re)) continue;
    out.push_back({n[1], t[1], (*it)[2]});
  }
  return out;
}

TextJoint JointNamed(const std::string& xml, const std::string& name) {
  for (const auto& j : JointsOf(xml))
    if (j.name == name) return j;
  ADD_FAILURE() << "no joint " << name << " in the text";
  return {};
}

// Attribute `attr` of the first <tag> in `block`; `fallback` when absent.
std::string Attr(const std::string& block, const std::string& tag, const std::string& attr,
                 const std::string& fallback = "") {
  std::smatch m;
  const std::regex re("<" + tag + "\\b[^>]*\\b" + attr + "=\"([^\"]*)\"");
  return std::regex_search(block, m, re) ? std::string(m[1]) : fallback;
}

Vec3 Triple(const std::string& text) {
  std::istringstream in(text);
  Vec3 v(0);
  in >> v[0] >> v[1] >> v[2];
  return v;
}

// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), written out by hand.
Mat33 RotX(double a) { return Mat33(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)); }
Mat33 RotY(double a) { return Mat33(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)); }
Mat33 RotZ(double a) { return Mat33(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1); }
Mat33 Rpy(const Vec3& rpy) { return RotZ(rpy[2]) * RotY(rpy[1]) * RotX(rpy[0]); }

struct Pose {  // x_parent = R x_child + p
  Mat33 R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 p{0};
  Pose operator*(const Pose& o) const { return {R * o.R, p + R * o.p}; }
};

Pose OriginOf(const std::string& block) {
  return {Rpy(Triple(Attr(block, "origin", "rpy", "0 0 0"))), Triple(Attr(block, "origin", "xyz", "0 0 0"))};
}

// Pose of the child link of the last joint in the frame of the first joint's parent, at q = 0.
Pose ChainAtZero(const std::string& xml, const std::vector<std::string>& joints) {
  Pose X;
  for (const auto& j : joints) X = X * OriginOf(JointNamed(xml, j).block);
  return X;
}

// Home positions written as <gaitlab><home joint=".." position=".."/> in the text.
std::map<std::string, double> HomeOf(const std::string& xml) {
  std::map<std::string, double> out;
  const std::regex re("<home\\s+joint=\"([^\"]+)\"\\s+position=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = std::stod((*it)[2]);
  return out;
}

int CountMovingJoints(const std::string& xml) {
  int n = 0;
  for (const auto& j : JointsOf(xml)) n += j.type != "fixed";
  return n;
}

// ---------------------------------------------------------------------------------------------
std::shared_ptr<const RobotModel> Load(const std::string& path, ModelOptions opt = {}) {
  return std::make_shared<const RobotModel>(LoadUrdf(path, opt));
}

int Mobilities(const std::string& path, bool fixed_base) {
  ModelOptions opt;
  opt.fixed_base = fixed_base;
  Plant plant(Load(path, opt), PlantParams{});
  return plant.NumMobilities();
}

const BodySpec& BodyOfJoint(const RobotModel& m, const std::string& joint) {
  for (const auto& b : m.bodies)
    if (b.joint == joint) return b;
  ADD_FAILURE() << "no body for joint " << joint;
  return m.bodies[0];
}

int FootIndex(const RobotModel& m, const std::string& link) {
  for (size_t i = 0; i < m.feet.size(); ++i)
    if (m.feet[i].link == link) return static_cast<int>(i);
  ADD_FAILURE() << "no foot on link " << link;
  return 0;
}

void ExpectNear(const Vec3& a, const Vec3& b, double tol, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << what << " [" << i << "]: " << a << " vs " << b;
}
void ExpectNear(const Mat33& a, const Mat33& b, double tol, const std::string& what) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a(r, c), b(r, c), tol) << what << " (" << r << "," << c << ")";
}

// ---------------------------------------------------------------------------------------------
// HyQ
// ---------------------------------------------------------------------------------------------
TEST(Loader, HyqTotalMassIsTheSumOfTheUrdfMasses) {
  const auto model = Load(kHyq);
  const double from_text = SumOfMasses(ReadText(kHyq));
  EXPECT_NEAR(from_text, 84.756, 1e-9);  // 58.96 + 4 (2.93 + 2.638 + 0.881), data/robots/hyq/PROVENANCE.md
  EXPECT_NEAR(model->TotalMass(), from_text, 1e-9);
  Plant plant(model, PlantParams{});
  EXPECT_NEAR(plant.TotalMass(), 84.756, 1e-9);
  EXPECT_NEAR(plant.Weight(), 84.756 * 9.81, 1e-9);
}

TEST(Loader, HyqFloatsWith18MobilitiesAndHas12WhenTheBaseIsFixed) {
  EXPECT_EQ(Mobilities(kHyq, false), 18);
  EXPECT_EQ(Mobilities(kHyq, true), 12);
  const auto model = Load(kHyq);
  EXPECT_EQ(model->name, "hyq");
  EXPECT_EQ(model->bodies.size(), 13u);  // trunk + 4 x 3 leg bodies; feet lumped into the shanks
  EXPECT_EQ(model->bodies[0].link, "trunk");
  EXPECT_EQ(model->bodies[0].type, JointType::kFree);
  EXPECT_EQ(model->JointBodies().size(), 12u);
  ModelOptions fixed;
  fixed.fixed_base = true;
  EXPECT_EQ(LoadUrdf(kHyq, fixed).bodies[0].type, JointType::kWeld);
}

TEST(Loader, HyqJointLimitsAreThoseOfTheFile) {
  const std::string xml = ReadText(kHyq);
  const auto model = Load(kHyq);
  int checked = 0;
  for (const auto& tj : JointsOf(xml)) {
    if (tj.type == "fixed") continue;
    const BodySpec& b = BodyOfJoint(*model, tj.name);
    EXPECT_EQ(b.type, JointType::kRevolute) << tj.name;
    EXPECT_EQ(b.lower, std::stod(Attr(tj.block, "limit", "lower"))) << tj.name;
    EXPECT_EQ(b.upper, std::stod(Attr(tj.block, "limit", "upper"))) << tj.name;
    EXPECT_EQ(b.effort, std::stod(Attr(tj.block, "limit", "effort"))) << tj.name;
    EXPECT_EQ(b.velocity, std::stod(Attr(tj.block, "limit", "velocity"))) << tj.name;
    EXPECT_EQ(b.damping, std::stod(Attr(tj.block, "dynamics", "damping"))) << tj.name;
    ++checked;
  }
  EXPECT_EQ(checked, 12);
  // ... and those are the published HyQ ranges (hyq-description), 150 Nm, 12 rad/s, damping 0.1.
  for (const std::string leg : {"lf", "rf", "lh", "rh"}) {
    const bool front = leg[1] == 'f';
    const BodySpec& haa = BodyOfJoint(*model, leg + "_haa_joint");
    const BodySpec& hfe = BodyOfJoint(*model, leg + "_hfe_joint");
    const BodySpec& kfe = BodyOfJoint(*model, leg + "_kfe_joint");
    EXPECT_NEAR(haa.lower, Deg(-70), 1e-9);
    EXPECT_NEAR(haa.upper, Deg(25), 1e-9);
    EXPECT_NEAR(hfe.lower, Deg(front ? -50 : -70), 1e-9) << leg;
    EXPECT_NEAR(hfe.upper, Deg(front ? 70 : 50), 1e-9) << leg;
    EXPECT_NEAR(kfe.lower, Deg(front ? -140 : 20), 1e-9) << leg;
    EXPECT_NEAR(kfe.upper, Deg(front ? -20 : 140), 1e-9) << leg;
    for (const BodySpec* b : {&haa, &hfe, &kfe}) {
      EXPECT_EQ(b->effort, 150.0) << b->joint;
      EXPECT_EQ(b->velocity, 12.0) << b->joint;
      EXPECT_EQ(b->damping, 0.1) << b->joint;
    }
  }
}

TEST(Loader, HyqHasOneContactSphereOfRadius0_02175PerFoot) {
  const auto model = Load(kHyq);
  ASSERT_EQ(model->feet.size(), 4u);
  const std::vector<std::string> links = {"lf_foot", "rf_foot", "lh_foot", "rh_foot"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(model->feet[i].link, links[i]);
    EXPECT_EQ(model->feet[i].radius, 0.02175);
    // lumped into the lower leg, 0.341 m along its x axis
    EXPECT_EQ(model->bodies[model->feet[i].body].link, links[i].substr(0, 2) + "_lowerleg");
    ExpectNear(model->feet[i].p_BS, Vec3(0.341, 0, 0), 1e-12, links[i]);
  }
}

TEST(Loader, HyqFootAtTheZeroPoseIsTheUrdfChainWorkedByHand) {
  const std::string xml = ReadText(kHyq);
  const auto model = Load(kHyq);
  Plant plant(model, PlantParams{});  // base at the origin, level, all joints at 0
  for (const std::string leg : {"lf", "rf", "lh", "rh"}) {
    // Hand chain: hip at (±0.3735, ±0.207, 0); the HAA frame's x axis points down (rpy (0, π/2, ·)),
    // and the 0.08 + 0.35 + 0.341 m segments all lie along it: the leg hangs straight down.
    const double sx = leg[1] == 'f' ? 1 : -1, sy = leg[0] == 'l' ? 1 : -1;
    const Vec3 expected(sx * 0.3735, sy * 0.207, -(0.08 + 0.35 + 0.341));
    // The same from the joint origins in the text, composed with this file's own rpy code.
    const Pose X = ChainAtZero(xml, {leg + "_haa_joint", leg + "_hfe_joint", leg + "_kfe_joint", leg + "_foot_joint"});
    ExpectNear(X.p, expected, 1e-12, leg + " text chain");
    ExpectNear(plant.FootPosition(FootIndex(*model, leg + "_foot")), expected, 1e-12, leg + " plant");
  }
}

// Closed-form HyQ leg kinematics of the published hyq-description geometry: HAA turns about −x (left legs) or +x
// (right legs) through the hip; HFE and KFE turn about +y. With a = HAA, b = HFE, c = KFE:
//   sagittal (x, z) relative to the hip: x = −0.35 sin b − 0.341 sin(b+c), z = −0.08 − 0.35 cos b − 0.341 cos(b+c)
//   then rotated about the world x axis by −a (left) or +a (right).
Vec3 HyqFootByHand(const std::string& leg, double a, double b, double c) {
  const double sx = leg[1] == 'f' ? 1 : -1, sy = leg[0] == 'l' ? 1 : -1;
  const double xs = -0.35 * std::sin(b) - 0.341 * std::sin(b + c);
  const double zs = -0.08 - 0.35 * std::cos(b) - 0.341 * std::cos(b + c);
  const double th = leg[0] == 'l' ? -a : a;
  return Vec3(sx * 0.3735 + xs, sy * 0.207 - zs * std::sin(th), zs * std::cos(th));
}

TEST(Loader, HyqFootFollowsTheClosedFormLegKinematicsAtRandomPoses) {
  const auto model = Load(kHyq);
  Plant plant(model, PlantParams{});
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    SimTK::Vector q(plant.NumJoints());
    for (int j = 0; j < plant.NumJoints(); ++j) {
      const BodySpec& b = plant.JointSpec(j);
      q[j] = std::uniform_real_distribution<double>(b.lower, b.upper)(rng);
    }
    plant.SetJointPositions(q);
    for (const std::string leg : {"lf", "rf", "lh", "rh"}) {
      const Vec3 expected = HyqFootByHand(leg, q[plant.JointIndex(leg + "_haa_joint")],
                                          q[plant.JointIndex(leg + "_hfe_joint")],
                                          q[plant.JointIndex(leg + "_kfe_joint")]);
      ExpectNear(plant.FootPosition(FootIndex(*model, leg + "_foot")), expected, 1e-11, leg);
    }
  }
}

TEST(Loader, NegativeHaaMovesEveryHyqFootOutwardAndPositiveHfeMovesItBackward) {
  const auto model = Load(kHyq);
  Plant plant(model, PlantParams{});
  for (const std::string leg : {"lf", "rf", "lh", "rh"}) {
    const int foot = FootIndex(*model, leg + "_foot");
    const double sy = leg[0] == 'l' ? 1 : -1;
    SimTK::Vector q(plant.NumJoints(), 0.0);
    plant.SetJointPositions(q);
    const Vec3 p0 = plant.FootPosition(foot);
    q[plant.JointIndex(leg + "_haa_joint")] = -0.3;
    plant.SetJointPositions(q);
    EXPECT_NEAR(plant.FootPosition(foot)[1] - p0[1], sy * 0.771 * std::sin(0.3), 1e-12) << leg << " HAA";
    q = 0.0;
    q[plant.JointIndex(leg + "_hfe_joint")] = 0.3;
    plant.SetJointPositions(q);
    EXPECT_NEAR(plant.FootPosition(foot)[0] - p0[0], -0.691 * std::sin(0.3), 1e-12) << leg << " HFE";
  }
}

TEST(Loader, HyqHomePoseIsReadFromTheGaitlabElement) {
  const auto model = Load(kHyq);
  const std::map<std::string, double> home = HomeOf(ReadText(kHyq));
  ASSERT_EQ(home.size(), 12u);
  const std::vector<int> jb = model->JointBodies();
  ASSERT_EQ(model->home_pose.size(), jb.size());
  for (size_t j = 0; j < jb.size(); ++j) {
    const std::string& name = model->bodies[jb[j]].joint;
    ASSERT_TRUE(home.count(name)) << name;
    EXPECT_EQ(model->home_pose[j], home.at(name)) << name;
    // and those are HyQ's published standing pose
    const bool front = name[1] == 'f';
    const double published = name.find("haa") != std::string::npos   ? -0.2
                             : name.find("hfe") != std::string::npos ? (front ? 0.75 : -0.75)
                                                                     : (front ? -1.5 : 1.5);
    EXPECT_EQ(model->home_pose[j], published) << name;
  }
  // At that pose the LF foot is at (0.3674, 0.3233, -0.5739) in the trunk frame (§1.6).
  Plant plant(model, PlantParams{});
  SimTK::Vector q(plant.NumJoints());
  for (int j = 0; j < plant.NumJoints(); ++j) q[j] = model->home_pose[j];
  plant.SetJointPositions(q);
  ExpectNear(plant.FootPosition(FootIndex(*model, "lf_foot")), Vec3(0.3674, 0.3233, -0.5739), 5e-5, "lf home");
}

TEST(Loader, WithoutAGaitlabElementHomeIsZeroClampedIntoTheLimits) {
  const auto model = Load(kHyqSimple);  // the reference file has no <gaitlab> element
  const std::vector<int> jb = model->JointBodies();
  ASSERT_EQ(model->home_pose.size(), 12u);
  for (size_t j = 0; j < jb.size(); ++j) {
    const BodySpec& b = model->bodies[jb[j]];
    const double expected = b.joint.find("kfe") != std::string::npos
                                ? (b.joint[1] == 'f' ? Deg(-20) : Deg(20))  // KFE ranges exclude 0
                                : 0.0;
    EXPECT_NEAR(model->home_pose[j], expected, 1e-9) << b.joint;
  }
}

TEST(Loader, BuiltInHyqAndTheReferenceHyqSimpleGiveTheSameRobot) {
  const auto a = Load(kHyq), b = Load(kHyqSimple);
  ASSERT_EQ(a->bodies.size(), b->bodies.size());
  EXPECT_EQ(a->TotalMass(), b->TotalMass());
  for (size_t i = 0; i < a->bodies.size(); ++i) {
    const BodySpec &x = a->bodies[i], &y = b->bodies[i];
    const std::string who = x.link;
    EXPECT_EQ(x.link, y.link);
    EXPECT_EQ(x.joint, y.joint);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.type, y.type) << who;
    EXPECT_EQ(x.mass, y.mass) << who;
    ExpectNear(x.com_B, y.com_B, 1e-15, who + " com");
    ExpectNear(x.inertia_com_B, y.inertia_com_B, 1e-15, who + " inertia");
    ExpectNear(x.X_PJ.p(), y.X_PJ.p(), 1e-15, who + " joint origin");
    ExpectNear(x.X_PJ.R().asMat33(), y.X_PJ.R().asMat33(), 1e-15, who + " joint rotation");
    EXPECT_EQ(x.lower, y.lower) << who;
    EXPECT_EQ(x.upper, y.upper) << who;
    EXPECT_EQ(x.effort, y.effort) << who;
    EXPECT_EQ(x.velocity, y.velocity) << who;
    EXPECT_EQ(x.damping, y.damping) << who;
  }
  ASSERT_EQ(a->feet.size(), b->feet.size());
  Plant pa(a, PlantParams{}), pb(b, PlantParams{});
  SimTK::Vector q(pa.NumJoints());
  for (int j = 0; j < pa.NumJoints(); ++j) q[j] = a->home_pose[j];
  for (int pose = 0; pose < 2; ++pose) {
    if (pose == 1) {
      pa.SetJointPositions(q);
      pb.SetJointPositions(q);
    }
    for (size_t f = 0; f < a->feet.size(); ++f) {
      EXPECT_EQ(a->feet[f].link, b->feet[f].link);
      EXPECT_EQ(a->feet[f].radius, b->feet[f].radius);
      ExpectNear(pa.FootPosition(int(f)), pb.FootPosition(int(f)), 1e-14, a->feet[f].link);
    }
  }
}

TEST(Loader, ReferenceHyqWithSensorsLoadsWithItsMasslessBaseLinkAndAllItsMasses) {
  const std::string xml = ReadText(kHyqFull);
  const auto model = Load(kHyqFull);
  EXPECT_NEAR(model->TotalMass(), SumOfMasses(xml), 1e-9);
  EXPECT_EQ(model->bodies[0].link, "base_link");
  // every <collision><sphere> becomes a contact sphere: the 4 feet and 2 tiny sensor spheres
  int spheres = 0;
  const std::regex col("<collision\\b[\\s\\S]*?</collision>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), col); it != std::sregex_iterator(); ++it)
    spheres += it->str().find("<sphere") != std::string::npos;
  EXPECT_EQ(spheres, 6);
  EXPECT_EQ(static_cast<int>(model->feet.size()), spheres);
  Plant plant(model, PlantParams{});
  EXPECT_EQ(plant.NumMobilities(), 6 + CountMovingJoints(xml));
}

// ---------------------------------------------------------------------------------------------
// ANYmal B and Solo12
// ---------------------------------------------------------------------------------------------
TEST(Loader, AnymalBMassIsTheSumOfItsUrdfMassesWith18Mobilities) {
  const std::string xml = ReadText(kAnymal);
  const auto model = Load(kAnymal);
  const double from_text = SumOfMasses(xml);
  // 16.793507758 + 4 (1.42462064 + 1.634976467 + 0.207204302 + 0.140170767)
  EXPECT_NEAR(from_text, 16.793507758 + 4 * (1.42462064 + 1.634976467 + 0.207204302 + 0.140170767), 1e-12);
  EXPECT_NEAR(model->TotalMass(), from_text, 1e-9);
  EXPECT_EQ(Mobilities(kAnymal, false), 18);
  EXPECT_EQ(Mobilities(kAnymal, true), 12);
  EXPECT_EQ(model->bodies[0].link, "base");  // massless root, its mass comes from base_inertia
  EXPECT_NEAR(model->bodies[0].mass, 16.793507758, 1e-12);
  ASSERT_EQ(model->feet.size(), 4u);
  for (const auto& f : model->feet) EXPECT_EQ(f.radius, 0.031) << f.link;
  // The shank body carries the adapter (fixed) and the massless foot (fixed).
  const BodySpec& shank = BodyOfJoint(*model, "LF_KFE");
  EXPECT_NEAR(shank.mass, 0.207204302 + 0.140170767, 1e-12);
  for (const auto& tj : JointsOf(xml)) {
    if (tj.type == "fixed") continue;
    const BodySpec& b = BodyOfJoint(*model, tj.name);
    EXPECT_EQ(b.lower, -9.42) << tj.name;
    EXPECT_EQ(b.upper, 9.42) << tj.name;
    EXPECT_EQ(b.effort, 80.0) << tj.name;
  }
}

TEST(Loader, AnymalBFootAtTheZeroPoseIsTheUrdfChainWorkedByHand) {
  const std::string xml = ReadText(kAnymal);
  const auto model = Load(kAnymal);
  Plant plant(model, PlantParams{});
  // By hand from the joint origins (no rotations in the chain): HAA (0.277, 0.116, 0) + HFE
  // (0.0635, 0.041, 0) + KFE (0, 0.109, -0.25) + adapter (0.1, -0.02, 0) + foot (0, 0, -0.32125),
  // sphere centre 0.02325 above the foot frame: (0.4405, 0.246, -0.548).
  const Vec3 expected(0.4405, 0.246, -0.548);
  const Pose X = ChainAtZero(xml, {"LF_HAA", "LF_HFE", "LF_KFE", "LF_SHANK_TO_ADAPTER", "LF_ADAPTER_TO_FOOT"});
  ExpectNear(X.p + X.R * Vec3(0, 0, 0.02325), expected, 1e-12, "text chain");
  ExpectNear(plant.FootPosition(FootIndex(*model, "LF_FOOT")), expected, 1e-12, "plant");
  // Mirror images for the other legs.
  ExpectNear(plant.FootPosition(FootIndex(*model, "RF_FOOT")), Vec3(0.4405, -0.246, -0.548), 1e-12, "RF");
  ExpectNear(plant.FootPosition(FootIndex(*model, "LH_FOOT")), Vec3(-0.4405, 0.246, -0.548), 1e-12, "LH");
  ExpectNear(plant.FootPosition(FootIndex(*model, "RH_FOOT")), Vec3(-0.4405, -0.246, -0.548), 1e-12, "RH");
}

TEST(Loader, Solo12MassIsTheSumOfItsUrdfMassesWith18Mobilities) {
  const std::string xml = ReadText(kSolo);
  const auto model = Load(kSolo);
  EXPECT_NEAR(SumOfMasses(xml), 1.16115091 + 4 * (2 * 0.14853845 + 0.03070001 + 0.00693606), 1e-12);
  EXPECT_NEAR(model->TotalMass(), SumOfMasses(xml), 1e-9);
  EXPECT_EQ(Mobilities(kSolo, false), 18);
  EXPECT_EQ(Mobilities(kSolo, true), 12);
  EXPECT_TRUE(model->feet.empty());  // meshes only: no <sphere>
}

TEST(Loader, NamedFootLinksWithoutSpheresGetTheDefaultRadiusAtTheLinkOrigin) {
  const std::string xml = ReadText(kSolo);
  ModelOptions opt;
  opt.foot_links = {"HR_FOOT", "FL_FOOT"};  // order as named, not as in the file
  opt.foot_radius = 0.0175;
  const auto model = Load(kSolo, opt);
  ASSERT_EQ(model->feet.size(), 2u);
  EXPECT_EQ(model->feet[0].link, "HR_FOOT");
  EXPECT_EQ(model->feet[1].link, "FL_FOOT");
  for (const auto& f : model->feet) EXPECT_EQ(f.radius, 0.0175);
  Plant plant(model, PlantParams{});
  const Pose X = ChainAtZero(xml, {"FL_HAA", "FL_HFE", "FL_KFE", "FL_ANKLE"});
  ExpectNear(plant.FootPosition(1), X.p, 1e-12, "FL_FOOT");
  const Pose Y = ChainAtZero(xml, {"HR_HAA", "HR_HFE", "HR_KFE", "HR_ANKLE"});
  ExpectNear(plant.FootPosition(0), Y.p, 1e-12, "HR_FOOT");
}

// ---------------------------------------------------------------------------------------------
// Inline URDFs
// ---------------------------------------------------------------------------------------------
std::string Robot(const std::string& body) { return "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n" + body + "</robot>\n"; }

std::string Inertial(const std::string& mass, const std::string& xyz = "0 0 0", const std::string& rpy = "0 0 0",
                     const std::string& inertia = "ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") {
  return "<inertial><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><mass value=\"" + mass + "\"/><inertia " +
         inertia + "/></inertial>";
}
std::string Link(const std::string& name, const std::string& inner = Inertial("1")) {
  return "<link name=\"" + name + "\">" + inner + "</link>\n";
}
std::string Joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& extra = "<axis xyz=\"0 1 0\"/>") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/>" + extra + "</joint>\n";
}

TEST(Loader, FixedChildIsLumpedWithTheCombinedMassComAndInertia) {
  // body: 2 kg, COM (0.1, 0, 0), principal (0.01, 0.02, 0.025) in an inertial frame turned rpy (π/2,0,0)
  // payload: 3 kg, COM (0.2, 0, 0) in its frame, I = [0.004 0.001 0; 0.001 0.005 0; 0 0 0.006], welded
  // at (0, 0.5, 0) turned 90° about z.
  const std::string xml = Robot(
      Link("body", Inertial("2", "0.1 0 0", "1.5707963267948966 0 0",
                            "ixx=\"0.01\" iyy=\"0.02\" izz=\"0.025\" ixy=\"0\" ixz=\"0\" iyz=\"0\"")) +
      Link("payload", Inertial("3", "0.2 0 0", "0 0 0",
                               "ixx=\"0.004\" iyy=\"0.005\" izz=\"0.006\" ixy=\"0.001\" ixz=\"0\" iyz=\"0\"")) +
      Joint("mount", "fixed", "body", "payload", "<origin xyz=\"0 0.5 0\" rpy=\"0 0 1.5707963267948966\"/>"));
  const auto model = std::make_shared<const RobotModel>(ParseUrdf(xml, "lump.urdf"));
  ASSERT_EQ(model->bodies.size(), 1u);
  const BodySpec& b = model->bodies[0];
  EXPECT_EQ(b.lumped_links, std::vector<std::string>{"payload"});
  EXPECT_NEAR(b.mass, 5.0, 1e-15);
  // By hand: payload COM in body = (0, 0.5, 0) + Rz(90°)(0.2, 0, 0) = (0, 0.7, 0);
  // c = (2 (0.1, 0, 0) + 3 (0, 0.7, 0)) / 5 = (0.04, 0.42, 0).
  ExpectNear(b.com_B, Vec3(0.04, 0.42, 0), 1e-15, "com");
  // Rotated inertias: body Rx(90°) diag(.01,.02,.025) Rx^T = diag(.01,.025,.02);
  // payload Rz(90°) I Rz^T = [.005 -.001 0; -.001 .004 0; 0 0 .006].
  // Parallel axis to c: d1 = (0.06, -0.42, 0), |d1|² = 0.18; d2 = (-0.04, 0.28, 0), |d2|² = 0.08;
  //   m(|d|² 1 - d dᵀ): body xx .3528 yy .0072 zz .36 xy .0504; payload xx .2352 yy .0048 zz .24 xy .0336
  // Sum: xx .603, yy .041, zz .626, xy .083.
  const Mat33 I_c(0.603, 0.083, 0, 0.083, 0.041, 0, 0, 0, 0.626);
  ExpectNear(b.inertia_com_B, I_c, 1e-14, "inertia about the COM");
  const auto lf = model->LinkFrame("payload");
  EXPECT_EQ(lf.first, 0);
  ExpectNear(lf.second.p(), Vec3(0, 0.5, 0), 1e-15, "payload frame");
  ExpectNear(lf.second.R().asMat33(), RotZ(kPi / 2), 1e-15, "payload frame");

  // The plant's mass matrix of this free body at the identity pose (u = (w, v) in G):
  // [I_O, m[c]x; -m[c]x, m 1] with I_O = I_c + m(|c|² 1 - c cᵀ), |c|² = 0.178:
  // I_O xx = .603 + 5(.178 - .0016) = 1.485, yy = .041 + 5(.178 - .1764) = .049, zz = .626 + .89 = 1.516,
  // xy = .083 - 5(.04)(.42) = -.001.
  Plant plant(model, PlantParams{});
  const SimTK::Matrix M = plant.MassMatrix();
  ASSERT_EQ(M.nrow(), 6);
  const Mat33 I_O(1.485, -0.001, 0, -0.001, 0.049, 0, 0, 0, 1.516);
  const Mat33 mcx = 5.0 * SimTK::crossMat(Vec3(0.04, 0.42, 0));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(M(r, c), I_O(r, c), 1e-13) << r << "," << c;
      EXPECT_NEAR(M(r, c + 3), mcx(r, c), 1e-13) << r << "," << c;
      EXPECT_NEAR(M(r + 3, c), -mcx(r, c), 1e-13) << r << "," << c;
      EXPECT_NEAR(M(r + 3, c + 3), r == c ? 5.0 : 0.0, 1e-13) << r << "," << c;
    }
}

// Plant::ForwardDynamics realizes the state only to Velocity, but Simbody's forward dynamics reads
// the articulated-body inertias computed at Dynamics: on a freshly set state it throws (see
// Dynamics.ForwardDynamicsWorksRightAfterTheStateIsSet). Realize first until that is fixed.
SimTK::Vector ForwardDynamicsOf(const Plant& plant, const SimTK::Vector& tau) {
  plant.System().realize(plant.State(), SimTK::Stage::Dynamics);
  return plant.ForwardDynamics(tau);
}

TEST(Loader, MasslessRootLinkWithAWeldedInertiaLinkWorks) {
  const std::string xml = Robot(Link("base", "") + Link("base_inertia", Inertial("4", "0 0 0.05")) +
                                Joint("base_to_inertia", "fixed", "base", "base_inertia") +
                                Link("leg", Inertial("0.5", "0 0 -0.1")) +
                                Joint("hip", "revolute", "base", "leg",
                                      "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"5\"/>"));
  const auto model = std::make_shared<const RobotModel>(ParseUrdf(xml, "massless_root.urdf"));
  ASSERT_EQ(model->bodies.size(), 2u);
  EXPECT_EQ(model->bodies[0].link, "base");
  EXPECT_EQ(model->bodies[0].mass, 4.0);
  ExpectNear(model->bodies[0].com_B, Vec3(0, 0, 0.05), 1e-15, "root com");
  EXPECT_EQ(model->TotalMass(), 4.5);
  Plant plant(model, PlantParams{});
  EXPECT_EQ(plant.NumMobilities(), 7);
  const SimTK::Vector udot = ForwardDynamicsOf(plant, SimTK::Vector(7, 0.0));
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(std::isfinite(udot[i]));
  EXPECT_NEAR(udot[5], -9.81, 1e-12);  // free fall of the whole robot
}

TEST(Loader, MasslessRootLinkWithoutAnyMassIsAllowedWhenItHasMovingChildren) {
  // ANYmal style without the inertia link: the root carries nothing, its children carry the mass.
  const std::string xml = Robot(Link("base", "") + Link("a", Inertial("1", "0 0 -0.1")) +
                                Link("b", Inertial("1", "0 0 -0.1")) +
                                Joint("ja", "revolute", "base", "a", "<origin xyz=\"0.2 0 0\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") +
                                Joint("jb", "revolute", "base", "b", "<origin xyz=\"-0.2 0 0\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"));
  const auto model = std::make_shared<const RobotModel>(ParseUrdf(xml, "massless_root2.urdf"));
  EXPECT_EQ(model->bodies[0].mass, 0.0);
  Plant plant(model, PlantParams{});
  const SimTK::Vector udot = ForwardDynamicsOf(plant, SimTK::Vector(8, 0.0));
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(std::isfinite(udot[i])) << i;
  EXPECT_NEAR(udot[5], -9.81, 1e-9);
}

TEST(Loader, PrismaticJointSlidesAlongItsUrdfAxis) {
  const std::string xml =
      Robot(Link("base", Inertial("5")) + Link("carriage", Inertial("1") + "<collision><geometry><sphere radius=\"0.01\"/></geometry></collision>") +
            Joint("rail", "prismatic", "base", "carriage",
                  "<origin xyz=\"0 0 1\" rpy=\"0 0 0.5\"/><axis xyz=\"1 0 0\"/><limit lower=\"-0.5\" upper=\"0.5\" effort=\"100\" velocity=\"1\"/>"));
  ModelOptions opt;
  opt.fixed_base = true;
  const auto model = std::make_shared<const RobotModel>(ParseUrdf(xml, "slider.urdf", opt));
  EXPECT_EQ(model->bodies[1].type, JointType::kPrismatic);
  Plant plant(model, PlantParams{});
  ASSERT_EQ(plant.NumMobilities(), 1);
  SimTK::Vector q(1, 0.3);
  plant.SetJointPositions(q);
  // joint frame turned 0.5 rad about z: the slide direction is (cos 0.5, sin 0.5, 0)
  ExpectNear(plant.FootPosition(0), Vec3(0.3 * std::cos(0.5), 0.3 * std::sin(0.5), 1), 1e-14, "carriage");
}

TEST(Loader, ContinuousJointHasNoPositionLimitsButKeepsItsEffort) {
  const std::string xml = Robot(Link("base", Inertial("5")) + Link("wheel", Inertial("1")) +
                                Joint("axle", "continuous", "base", "wheel",
                                      "<axis xyz=\"0 0 1\"/><limit effort=\"7\" velocity=\"30\"/><dynamics damping=\"0.3\"/>"));
  const auto model = ParseUrdf(xml, "wheel.urdf");
  const BodySpec& b = model.bodies[1];
  EXPECT_EQ(b.type, JointType::kContinuous);
  EXPECT_EQ(b.lower, -SimTK::Infinity);
  EXPECT_EQ(b.upper, SimTK::Infinity);
  EXPECT_EQ(b.effort, 7.0);
  EXPECT_EQ(b.velocity, 30.0);
  EXPECT_EQ(b.damping, 0.3);
}

TEST(Loader, ModelOptionsAreAParameterGroup) {
  ModelOptions opt;
  ConfigSet set;
  set.Bind("model", &opt);
  set.ApplySet("model.fixed_base=true");
  set.ApplySet("model.foot_radius=0.03");
  EXPECT_TRUE(opt.fixed_base);
  EXPECT_EQ(opt.foot_radius, 0.03);
  try {
    set.ApplySet("model.foot_radius=-1");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("model.foot_radius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be > 0"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input: a gaitlab::Error naming the file and the culprit, never a crash.
// ---------------------------------------------------------------------------------------------
// Loader errors must also be one line, as the CLI prints them.
void ExpectErrorNaming(const std::function<void()>& f, const std::vector<std::string>& words) {
  test_util::ExpectErrorNaming(f, words, /*one_line=*/true);
}

void ExpectUrdfError(const std::string& xml, const std::vector<std::string>& words, const ModelOptions& opt = {}) {
  std::vector<std::string> all = words;
  all.push_back("case.urdf");
  ExpectErrorNaming([&] { ParseUrdf(xml, "case.urdf", opt); }, all);
}

const std::string kLimit = "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"5\"/>";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gaitlab_robot_model_" + std::to_string(::getpid()) + "_" + name;
}

TEST(LoaderErrors, MissingFileNamesTheFile) {
  const std::string path = TempPath("does_not_exist.urdf");
  ExpectErrorNaming([&] { LoadUrdf(path); }, {path});
}

TEST(LoaderErrors, MalformedXmlNamesTheFileAndTheLine) {
  const std::string path = TempPath("malformed.urdf");
  {
    std::ofstream out(path);
    out << "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"thigh\">\n</robot>\n";
  }
  ExpectErrorNaming([&] { LoadUrdf(path); }, {path, "line"});
  std::remove(path.c_str());
}

TEST(LoaderErrors, EmptyTextAndNoRobotElementAreErrors) {
  ExpectUrdfError("", {});
  ExpectUrdfError("<?xml version=\"1.0\"?><model name=\"x\"/>", {"robot"});
  ExpectUrdfError("<robot name=\"t\"></robot>", {});
}

TEST(LoaderErrors, NegativeMassNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("shin_link", Inertial("-1.5")) + Joint("knee", "revolute", "base", "shin_link", kLimit)),
                  {"shin_link", "negative mass"});
}

TEST(LoaderErrors, InertiaViolatingTheTriangleInequalityNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("shin_link", Inertial("1", "0 0 0", "0 0 0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"")) +
                        Joint("knee", "revolute", "base", "shin_link", kLimit)),
                  {"shin_link", "triangle"});
  // ... also when the violation only shows in the principal axes (off-diagonal terms).
  ExpectUrdfError(Robot(Link("base") + Link("shin_link", Inertial("1", "0 0 0", "0 0 0", "ixx=\"1\" iyy=\"1\" izz=\"0.2\" ixy=\"0.9\" ixz=\"0\" iyz=\"0\"")) +
                        Joint("knee", "revolute", "base", "shin_link", kLimit)),
                  {"shin_link"});
}

TEST(LoaderErrors, NegativePrincipalMomentNamesTheLink) {
  ExpectUrdfError(Robot(Link("base_link", Inertial("1", "0 0 0", "0 0 0", "ixx=\"-0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\""))),
                  {"base_link"});
}

TEST(LoaderErrors, ZeroMassWithNonzeroInertiaNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("ghost_link", Inertial("0")) + Link("shin", Inertial("1")) +
                        Joint("j1", "fixed", "base", "ghost_link") + Joint("knee", "revolute", "ghost_link", "shin", kLimit)),
                  {"ghost_link"});
}

TEST(LoaderErrors, LinkWithTwoParentsIsAKinematicLoopNamingTheLinkAndJoints) {
  ExpectUrdfError(Robot(Link("base") + Link("left") + Link("right") + Link("shared_link") +
                        Joint("jl", "revolute", "base", "left", kLimit) + Joint("jr", "revolute", "base", "right", kLimit) +
                        Joint("close_left", "revolute", "left", "shared_link", kLimit) +
                        Joint("close_right", "revolute", "right", "shared_link", kLimit)),
                  {"loop", "shared_link", "close_left", "close_right"});
}

TEST(LoaderErrors, CycleOfJointsIsAKinematicLoopNamingALink) {
  ExpectUrdfError(Robot(Link("base") + Link("ring_a") + Link("ring_b") + Link("ring_c") +
                        Joint("ab", "revolute", "ring_a", "ring_b", kLimit) + Joint("bc", "revolute", "ring_b", "ring_c", kLimit) +
                        Joint("ca", "revolute", "ring_c", "ring_a", kLimit)),
                  {"loop", "ring_"});
}

TEST(LoaderErrors, UnknownJointTypeNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("ankle_ball", "ball", "base", "shin", kLimit)),
                  {"ankle_ball", "ball"});
}

TEST(LoaderErrors, UnsupportedJointTypeBelowTheRootNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("slide_plane", "planar", "base", "shin", kLimit)),
                  {"slide_plane", "planar"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("free_float", "floating", "base", "shin")),
                  {"free_float", "floating"});
}

TEST(LoaderErrors, DuplicateLinkNameNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("twin_link") + Link("twin_link") + Joint("j", "revolute", "base", "twin_link", kLimit)),
                  {"duplicate", "twin_link"});
}

TEST(LoaderErrors, DuplicateJointNameNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("a") + Link("b") + Joint("twin_joint", "revolute", "base", "a", kLimit) +
                        Joint("twin_joint", "revolute", "base", "b", kLimit)),
                  {"duplicate", "twin_joint"});
}

TEST(LoaderErrors, UnknownFootLinkNamesTheLink) {
  ModelOptions opt;
  opt.foot_links = {"lf_foot", "left_toe"};
  ExpectErrorNaming([&] { LoadUrdf(kHyq, opt); }, {kHyq, "left_toe"});
}

TEST(LoaderErrors, JointReferencingAnUnknownLinkNamesTheJointAndTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee", "revolute", "base", "phantom_child", kLimit)),
                  {"knee", "phantom_child"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee", "revolute", "phantom_parent", "shin", kLimit)),
                  {"knee", "phantom_parent"});
}

TEST(LoaderErrors, MasslessTerminalBodyNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("empty_tip", "") + Joint("tip_joint", "revolute", "base", "empty_tip", kLimit)),
                  {"empty_tip", "massless"});
  // a massless chain end behind a fixed joint is equally massless
  ExpectUrdfError(Robot(Link("base") + Link("empty_tip", "") + Link("sensor", "") +
                        Joint("tip_joint", "revolute", "base", "empty_tip", kLimit) + Joint("mount", "fixed", "empty_tip", "sensor")),
                  {"empty_tip"});
}

TEST(LoaderErrors, FloatingRootWithoutAnyMassIsAnError) {
  ExpectUrdfError(Robot(Link("lonely_base", "")), {"lonely_base"});
}

// urdfdom 3.0 logs an error for an inertial it cannot parse but still returns a model, with the
// unparsed entries left at zero. The bad value sits on a root link with a massive moving child,
// so that a zeroed mass trips no other check: the error has to come from the value itself.
std::string RootWithInertial(const std::string& inertial) {
  return Robot(Link("base_link", inertial) + Link("shin", Inertial("1", "0 0 -0.1")) +
               Joint("knee", "revolute", "base_link", "shin", kLimit));
}

TEST(LoaderErrors, NonFiniteMassNamesTheLink) {
  for (const std::string v : {"nan", "inf", "-inf", "1e999"}) {
    SCOPED_TRACE("mass=\"" + v + "\"");
    ExpectUrdfError(RootWithInertial(Inertial(v)), {"base_link"});
  }
}

TEST(LoaderErrors, UnparsableOrIncompleteInertialNamesTheLink) {
  SCOPED_TRACE("mass=\"heavy\" / no <inertia> / no <mass>");
  ExpectUrdfError(RootWithInertial(Inertial("heavy")), {"base_link"});
  ExpectUrdfError(RootWithInertial("<inertial><mass value=\"2\"/></inertial>"), {"base_link"});  // no <inertia>
  ExpectUrdfError(RootWithInertial("<inertial><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>"),
                  {"base_link"});  // no <mass>
}

TEST(LoaderErrors, NonFiniteInertiaNamesTheLink) {
  for (const std::string v : {"nan", "inf"}) {
    SCOPED_TRACE("ixx=\"" + v + "\"");
    ExpectUrdfError(RootWithInertial(Inertial("1", "0 0 0", "0 0 0", "ixx=\"" + v + "\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"")),
                    {"base_link"});
  }
}

TEST(LoaderErrors, NonFiniteInertialOriginNamesTheLink) {
  SCOPED_TRACE("inertial origin xyz=\"0 nan 0\" / rpy=\"inf 0 0\"");
  ExpectUrdfError(RootWithInertial(Inertial("1", "0 nan 0")), {"base_link"});
  ExpectUrdfError(RootWithInertial(Inertial("1", "0 0 0", "inf 0 0")), {"base_link"});
}

TEST(LoaderErrors, NonFiniteJointOriginAxisOrLimitNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", "<origin xyz=\"nan 0 0\"/>" + kLimit)),
                  {"knee_joint"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", "<origin rpy=\"0 inf 0\"/>" + kLimit)),
                  {"knee_joint"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"nan 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>")),
                  {"knee_joint"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"0 1 0\"/><limit lower=\"nan\" upper=\"1\" effort=\"1\" velocity=\"1\"/>")),
                  {"knee_joint"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"inf\" velocity=\"1\"/>")),
                  {"knee_joint"});
}

TEST(LoaderErrors, ZeroAxisNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>")),
                  {"knee_joint"});
}

TEST(LoaderErrors, LowerLimitAboveUpperNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"0 1 0\"/><limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>")),
                  {"knee_joint"});
}

TEST(LoaderErrors, NegativeEffortOrDampingNamesTheJoint) {
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"-1\" velocity=\"1\"/>")),
                  {"knee_joint"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") +
                        Joint("knee_joint", "revolute", "base", "shin", kLimit + "<dynamics damping=\"-0.5\"/>")),
                  {"knee_joint"});
}

TEST(LoaderErrors, NonPositiveSphereRadiusNamesTheLink) {
  ExpectUrdfError(Robot(Link("base_link", Inertial("1") + "<collision><geometry><sphere radius=\"-0.02\"/></geometry></collision>")),
                  {"base_link"});
}

TEST(LoaderErrors, HomeOfAnUnknownJointOrOutsideTheLimitsNamesTheJoint) {
  const std::string body = Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", kLimit);
  ExpectUrdfError(Robot(body + "<gaitlab><home joint=\"elbow_joint\" position=\"0.1\"/></gaitlab>"), {"elbow_joint"});
  ExpectUrdfError(Robot(body + "<gaitlab><home joint=\"knee_joint\" position=\"2.5\"/></gaitlab>"), {"knee_joint"});
  ExpectUrdfError(Robot(body + "<gaitlab><home joint=\"knee_joint\" position=\"nan\"/></gaitlab>"), {"home"});
}

TEST(LoaderErrors, InvalidModelOptionsAreErrorsNamingTheField) {
  ModelOptions opt;
  opt.foot_radius = 0;
  ExpectErrorNaming([&] { LoadUrdf(kHyq, opt); }, {"model.foot_radius"});
}

// ---------------------------------------------------------------------------------------------
// Hostile input: bounded before it can crash or hang the parsers (each case of issue 9, §5).
// ---------------------------------------------------------------------------------------------
double SecondsOf(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A chain base - l1 - l2 - ... - l<n>, each joined by a revolute joint.
std::string Chain(int n) {
  std::string body = Link("l0");
  for (int i = 1; i <= n; ++i) {
    body += Link("l" + std::to_string(i));
    body += Joint("j" + std::to_string(i), "revolute", "l" + std::to_string(i - 1), "l" + std::to_string(i), kLimit);
  }
  return Robot(body);
}

TEST(LoaderHostile, FiftyThousandNestedElementsAreAnErrorNamingTheLineNotACrash) {
  // TinyXML parses recursively: this segfaulted (and 20,000 levels took 8 s).
  std::string xml = "<robot name=\"t\">\n";
  for (int i = 0; i < 50000; ++i) xml += "<a>";
  ExpectUrdfError(xml, {"line 2", "nest deeper than " + std::to_string(kMaxUrdfDepth)});
}

TEST(LoaderHostile, NestingUpToTheBoundIsLeftToTheParser) {
  // Depth kMaxUrdfDepth in an ignored element, comments, CDATA and quoted '>' do not count.
  std::string deep;
  for (int i = 2; i < kMaxUrdfDepth; ++i) deep += "<x a=\"1 > 0\">";
  for (int i = 2; i < kMaxUrdfDepth; ++i) deep += "</x>";
  const std::string xml = Robot("<!-- <a><b> --><![CDATA[<c><d>]]>" + deep + Link("base_link"));
  EXPECT_EQ(ParseUrdf(xml, "deep.urdf").bodies.size(), 1u);
}

TEST(LoaderHostile, A20000LinkChainLoadsInWellUnderAFewSeconds) {
  // The loop check walked to the root per link, building a message at every step: 36 s for
  // 10,000 links. Linear now; each body is the chain's next link.
  const std::string xml = Chain(20000);
  RobotModel m;
  const double s = SecondsOf([&] { m = ParseUrdf(xml, "chain.urdf"); });
  ASSERT_EQ(m.bodies.size(), 20001u);
  EXPECT_EQ(m.bodies[20000].link, "l20000");
  EXPECT_EQ(m.bodies[20000].parent, 19999);
  EXPECT_LT(s, 10.0);  // generous for sanitizer builds; it took > 60 s
}

TEST(LoaderHostile, ANameLongerThanTheBoundIsAnErrorAndQuick) {
  // A 50 MB robot name made every eagerly built message copy it: simulate ran > 60 s.
  const std::string huge(50u << 20, 'r');
  const std::string xml = "<robot name=\"" + huge + "\">" + Link("base_link") + "</robot>";
  const double s = SecondsOf([&] { ExpectUrdfError(xml, {"robot name", std::to_string(kMaxUrdfNameLength)}); });
  EXPECT_LT(s, 10.0);  // generous for sanitizer builds; it took > 60 s
  ExpectUrdfError(Robot(Link(std::string(kMaxUrdfNameLength + 1, 'l'))), {"link name"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint(std::string(kMaxUrdfNameLength + 1, 'j'), "revolute", "base", "shin", kLimit)),
                  {"joint name"});
  EXPECT_NO_THROW(ParseUrdf(Robot(Link(std::string(kMaxUrdfNameLength, 'l'))), "long.urdf"));
}

TEST(LoaderHostile, NamesThatAreNotUtf8AreErrors) {
  // nlohmann's dump throws on invalid UTF-8: `--json` printed a type error instead of the result.
  ExpectUrdfError("<robot name=\"bad\xff\xfe\">" + Link("base_link") + "</robot>", {"robot name", "UTF-8"});
  ExpectUrdfError(Robot(Link("base\xc0\xaf")), {"link name", "UTF-8"});  // overlong '/'
  ExpectUrdfError(Robot(Link("base\xed\xa0\x80")), {"link name", "UTF-8"});  // a surrogate
  const RobotModel m = ParseUrdf("<robot name=\"r\xc3\xb6\xe2\x82\xac\xf0\x9f\x90\x95\">" + Link("base_link") + "</robot>", "utf8.urdf");
  EXPECT_EQ(m.name, "r\xc3\xb6\xe2\x82\xac\xf0\x9f\x90\x95");
}

TEST(LoaderHostile, MassOutsideTheSaneRangeNamesTheLink) {
  // 1e308 and 3e-310 kg passed the loader and made Simbody throw a 3-line message naming no link.
  ExpectUrdfError(Robot(Link("base") + Link("heavy_link", Inertial("1e308")) + Joint("knee", "revolute", "base", "heavy_link", kLimit)),
                  {"heavy_link", "mass"});
  ExpectUrdfError(Robot(Link("base") + Link("tiny_link", Inertial("3e-310")) + Joint("knee", "revolute", "base", "tiny_link", kLimit)),
                  {"tiny_link", "mass"});
  ExpectUrdfError(Robot(Link("base") + Link("tiny_link", Inertial("5e-10")) + Joint("knee", "revolute", "base", "tiny_link", kLimit)),
                  {"tiny_link", "mass"});
  EXPECT_NO_THROW(ParseUrdf(Robot(Link("base") + Link("light", Inertial("1e-9", "0 0 0", "0 0 0", "ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"")) +
                                  Joint("knee", "revolute", "base", "light", kLimit)),
                            "light.urdf"));
}

TEST(LoaderHostile, HugeInertiaOrInertialOriginNamesTheLink) {
  ExpectUrdfError(Robot(Link("base") + Link("far_link", Inertial("1", "1e308 0 0")) + Joint("knee", "revolute", "base", "far_link", kLimit)),
                  {"far_link", "<inertial><origin>"});
  ExpectUrdfError(Robot(Link("base") + Link("wide_link", Inertial("1", "0 0 0", "0 0 0", "ixx=\"1e300\" iyy=\"1e300\" izz=\"1e300\" ixy=\"0\" ixz=\"0\" iyz=\"0\"")) +
                        Joint("knee", "revolute", "base", "wide_link", kLimit)),
                  {"wide_link", "inertia"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("far_joint", "revolute", "base", "shin", kLimit + "<origin xyz=\"0 0 -1e5\"/>")),
                  {"far_joint", "<origin>"});
}

TEST(LoaderHostile, RepeatedElementsAreErrorsNamingTheLinkOrJointAndTheLine) {
  // urdfdom reads the first and ignores the rest: a second <mass> was silently dropped.
  ExpectUrdfError(Robot(Link("base") + "<link name=\"shin_link\">\n<inertial><mass value=\"1\"/>\n<mass value=\"2\"/>"
                                       "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n" +
                        Joint("knee", "revolute", "base", "shin_link", kLimit)),
                  {"shin_link", "second <mass>", "line 6"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", kLimit + "<axis xyz=\"1 0 0\"/>")),
                  {"knee_joint", "second <axis>", "line 5"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", kLimit + kLimit.substr(kLimit.find("<limit")))),
                  {"knee_joint", "second <limit>"});
  ExpectUrdfError(Robot(Link("base") + Link("shin") + Joint("knee_joint", "revolute", "base", "shin", "<parent link=\"shin\"/>" + kLimit)),
                  {"knee_joint", "second <parent>"});
  ExpectUrdfError(Robot(Link("base", Inertial("1") + Inertial("2"))), {"base", "second <inertial>"});
}

TEST(LoaderHostile, ADoctypeIsAnErrorSayingItIsNotSupported) {
  // It used to say "no <robot> element".
  ExpectUrdfError("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY e \"x\">]>\n" + Robot(Link("base_link")),
                  {"line 2", "DOCTYPE"});
}

TEST(LoaderHostile, AnEndlessFileIsAnErrorNamingItWithinSeconds) {
  const double s = SecondsOf([] { ExpectErrorNaming([] { LoadUrdf("/dev/zero"); }, {"URDF file '/dev/zero'"}); });
  EXPECT_LT(s, 10.0);
}

}  // namespace
}  // namespace gaitlab
